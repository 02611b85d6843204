//! A recorded demo hand: the default subject's right hand closing from relaxed to a fist and
//! opening again while it turns by up to 10°, one period of [`PERIOD`] frames, with the front
//! view that frames it. `relit` makes the recording (`relit::server::client::demo_recording`)
//! and its tests check that this copy is current, so a client built on this crate alone
//! streams exactly the hand the server's own tests stream.

use crate::proto::{self, stream_request::Msg, StreamRequest};
use prost::Message;
use std::sync::OnceLock;

/// Frames in one period of the wave; frame `k` repeats frame `k % PERIOD`.
pub const PERIOD: u64 = 60;

/// The recording: length-delimited `StreamRequest`s, an `open` then [`PERIOD`] frames.
pub const RECORDING: &[u8] = include_bytes!("../demo/wave.bin");

/// Why bytes are not a recording.
#[derive(Debug)]
pub enum RecordingError {
    Decode(prost::DecodeError),
    /// The messages are not an `open` followed by [`PERIOD`] frames.
    Shape(String),
}

impl std::fmt::Display for RecordingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecordingError::Decode(e) => write!(f, "demo recording: {e}"),
            RecordingError::Shape(s) => write!(f, "demo recording: {s}"),
        }
    }
}

impl std::error::Error for RecordingError {}

/// An `open` and the frames after it, as [`RECORDING`] holds them.
pub fn encode(open: &proto::OpenSession, frames: &[proto::Frame]) -> Vec<u8> {
    let mut out = Vec::new();
    let msgs = std::iter::once(Msg::Open(open.clone())).chain(frames.iter().cloned().map(Msg::Frame));
    for m in msgs {
        StreamRequest { msg: Some(m) }.encode_length_delimited(&mut out).expect("a Vec grows");
    }
    out
}

/// The `open` and the [`PERIOD`] frames of a recording.
pub fn decode(mut bytes: &[u8]) -> Result<(proto::OpenSession, Vec<proto::Frame>), RecordingError> {
    let mut open = None;
    let mut frames = Vec::new();
    while !bytes.is_empty() {
        let r = StreamRequest::decode_length_delimited(&mut bytes).map_err(RecordingError::Decode)?;
        match (r.msg, open.is_some()) {
            (Some(Msg::Open(o)), false) => open = Some(o),
            (Some(Msg::Frame(f)), true) => frames.push(f),
            (m, _) => return Err(RecordingError::Shape(format!("unexpected message {m:?}"))),
        }
    }
    let open = open.ok_or_else(|| RecordingError::Shape("no open message".into()))?;
    if frames.len() as u64 != PERIOD {
        return Err(RecordingError::Shape(format!("{} frames, not {PERIOD}", frames.len())));
    }
    Ok((open, frames))
}

fn recording() -> &'static (proto::OpenSession, Vec<proto::Frame>) {
    static R: OnceLock<(proto::OpenSession, Vec<proto::Frame>)> = OnceLock::new();
    R.get_or_init(|| decode(RECORDING).expect("the recording this crate ships decodes"))
}

/// `open` for the demo hand in one square view of `size`² pixels (the recorded view's pose
/// and field of view), PNG frames, the server's default tier and knobs.
pub fn open(size: u32) -> proto::OpenSession {
    let mut o = recording().0.clone();
    for v in &mut o.views {
        v.width = size;
        v.height = size;
    }
    o
}

/// Frame `k` of the wave (the recording's frame `k % PERIOD`), with `seq` `k`.
pub fn frame(k: u64) -> proto::Frame {
    proto::Frame { seq: k, ..recording().1[(k % PERIOD) as usize].clone() }
}

/// `open(size)`, then frames `0..n`: a whole stream's requests.
pub fn requests(size: u32, n: u64) -> Vec<StreamRequest> {
    std::iter::once(Msg::Open(open(size)))
        .chain((0..n).map(|k| Msg::Frame(frame(k))))
        .map(|m| StreamRequest { msg: Some(m) })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recording_round_trips_and_loops() {
        let (o, f) = decode(RECORDING).unwrap();
        assert_eq!(encode(&o, &f), RECORDING);
        assert_eq!(frame(PERIOD + 3).hands, frame(3).hands);
        assert_eq!(frame(PERIOD + 3).seq, PERIOD + 3);
        assert_ne!(frame(0).hands, frame(PERIOD / 2).hands, "the hand moves");
        assert_eq!(open(64).views[0].width, 64);
        let r = requests(32, 5);
        assert_eq!(r.len(), 6);
        assert!(matches!(r[0].msg, Some(Msg::Open(_))));
        assert!(matches!(decode(&RECORDING[..RECORDING.len() - 3]), Err(RecordingError::Decode(_))));
        assert!(matches!(decode(&encode(&o, &f[..3])), Err(RecordingError::Shape(_))));
    }
}
