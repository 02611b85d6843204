//! The bodies of the cargo-fuzz targets in `fuzz/` (#16 item 8), kept in the library so that
//! the test suite replays each committed corpus on stable Rust (`tests/fuzz_corpus.rs`): a
//! crash the fuzzer found stays fixed.
//!
//! Each body takes arbitrary bytes and must neither panic nor accept input that breaks the
//! invariants the rest of the pipeline relies on; those are asserted here, so a violation is a
//! crash the fuzzer reports like any other.

use crate::envmap::{Envmap, MAX_RADIANCE};
use crate::server::proto;
use crate::subject::Subject;
use prost::Message;
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// Envmap decoding as the service decodes uploads (its default budget and kept size): the
/// bytes as EXR (any part layout), and as an image (Radiance .hdr, PNG, JPEG, chosen by their
/// magic bytes as the upload path chooses by name). A decoded map is lat-long, at most the
/// kept size, and every texel finite, non-negative and within the radiance bound.
pub fn envmap(data: &[u8]) {
    let limits = crate::envmap::DecodeLimits::upload(512 << 20);
    let check = |e: &Envmap| {
        assert!(e.width == 2 * e.height && e.width > 0, "{}×{} accepted", e.width, e.height);
        assert!(e.width <= crate::envmap::DecodeLimits::UPLOAD_KEPT_WIDTH, "kept at {}×{}", e.width, e.height);
        assert_eq!(e.data.len(), e.width * e.height);
        assert!(e.data.iter().flatten().all(|v| v.is_finite() && (0.0..=MAX_RADIANCE).contains(v)));
    };
    if let Ok((e, _)) = Envmap::from_exr_bytes_within(data, Path::new("fuzz.exr"), &limits) {
        check(&e);
    }
    if let Ok((e, _)) = Envmap::from_image_bytes_within(data, Path::new("fuzz.img"), &limits) {
        check(&e);
    }
}

/// glTF import (binary .glb or JSON .gltf with embedded buffers): an imported subject's
/// meshes index only their own vertices, with finite positions and skinning weights over
/// the 26 joints.
pub fn gltf(data: &[u8]) {
    let Ok(s) = crate::subject::gltf::import_bytes(data, None, None) else { return };
    for h in &s.hands {
        for m in [&h.coarse, &h.fine] {
            let n = m.positions.len();
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n), "index out of range");
            assert!(m.positions.iter().all(|p| p.is_finite()));
            assert_eq!(m.weights.len(), n);
            assert!(m.weights.iter().flatten().all(|w| w.is_finite()));
            assert!(m.joints.iter().flatten().all(|&j| (j as usize) < crate::subject::skeleton::JOINT_COUNT));
        }
    }
}

fn subjects() -> &'static [Arc<Subject>] {
    static S: OnceLock<Vec<Arc<Subject>>> = OnceLock::new();
    S.get_or_init(|| vec![Arc::new(Subject::default_subject())])
}

/// Request validation: the first byte picks a message type, the rest is decoded as it and
/// validated as the service would (`open`, `frame` against a valid session, a unary render,
/// a job submission, an upload chunk's format). An accepted open's views are within the
/// size bounds; an accepted frame has exactly the hands the session named.
pub fn request(data: &[u8]) {
    use crate::server::validate;
    let Some((&which, body)) = data.split_first() else { return };
    let subjects = subjects();
    let uploads = validate::Uploads::default();
    let session = || {
        let o = crate::server::client::default_open(32);
        validate::open(&o, subjects, &uploads).expect("the default open is valid")
    };
    let check_open = |v: &validate::ValidOpen| {
        assert!(!v.views.is_empty() && v.views.len() <= 2);
        assert!(v.views.iter().all(|w| (validate::MIN_SIZE..=validate::MAX_SIZE).contains(&w.width)
            && (validate::MIN_SIZE..=validate::MAX_SIZE).contains(&w.height)));
        assert!(!v.sides.is_empty() && v.sides.len() <= 2 && v.exposure.abs() <= 20.0);
    };
    let check_frame = |open: &validate::ValidOpen, f: &proto::Frame| {
        if let Ok((vf, _)) = validate::frame(f, open, &subjects[0], &uploads) {
            assert_eq!(vf.hands.len() + vf.untracked.len(), open.sides.len());
            for h in &vf.hands {
                for q in h.pose.local.iter().chain([&h.pose.root.rotation]) {
                    assert!(q.is_finite() && q.is_normalized(), "accepted rotation {q:?} ({f:?})");
                }
            }
        }
    };
    match which % 5 {
        0 => {
            if let Ok(o) = proto::OpenSession::decode(body) {
                if let Ok(v) = validate::open(&o, subjects, &uploads) {
                    check_open(&v);
                }
            }
        }
        1 => {
            if let Ok(f) = proto::Frame::decode(body) {
                check_frame(&session(), &f);
            }
        }
        2 => {
            if let Ok(r) = proto::RenderRequest::decode(body) {
                if let Some(o) = &r.open {
                    if let Ok(v) = validate::open(o, subjects, &uploads) {
                        check_open(&v);
                        if let Some(f) = &r.frame {
                            check_frame(&v, f);
                        }
                    }
                }
            }
        }
        3 => {
            if let Ok(r) = proto::SubmitJobRequest::decode(body) {
                let _ = crate::server::jobs::validate_request(&r, subjects);
            }
        }
        _ => {
            if let Ok(r) = proto::StreamRequest::decode(body) {
                match r.msg {
                    Some(proto::stream_request::Msg::Open(o)) => {
                        if let Ok(v) = validate::open(&o, subjects, &uploads) {
                            check_open(&v);
                        }
                    }
                    Some(proto::stream_request::Msg::Frame(f)) => check_frame(&session(), &f),
                    None => {}
                }
            }
        }
    }
}
