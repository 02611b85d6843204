//! The bodies of the cargo-fuzz targets in `fuzz/` (#16 item 8), kept in the library so that
//! its tests replay each committed corpus on stable Rust (`corpus` below): a crash the fuzzer
//! found stays fixed. Built for the library's tests and behind the `fuzzing` feature (which
//! `fuzz/` turns on), not into the service.
//!
//! Each body takes arbitrary bytes and must neither panic nor accept input that breaks the
//! invariants the rest of the pipeline relies on; those are asserted here, so a violation is a
//! crash the fuzzer reports like any other.
//!
//! They need only the formats and the service's validation: `fuzz/` builds them on the
//! library without its `render` feature (no burn, no wgpu, no service around validation).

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
                let _ = validate::job(&r, subjects);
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

/// Replays the committed fuzz corpora (`fuzz/corpus/TARGET/`) through the bodies above, so
/// that an input a fuzzer once crashed on, saved into the corpus, stays fixed.
/// `RELIT_WRITE_FUZZ_SEEDS=1` (re)writes the seed inputs.
#[cfg(test)]
mod corpus {
    use crate::server::proto;
    use prost::Message;
    use std::path::{Path, PathBuf};

    fn corpus(target: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join("corpus").join(target)
    }

    fn replay(target: &str, body: fn(&[u8])) {
        let dir = corpus(target);
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        assert!(!files.is_empty(), "{}: empty corpus", dir.display());
        for f in &files {
            let data = std::fs::read(f).unwrap();
            let r = std::panic::catch_unwind(|| body(&data));
            assert!(r.is_ok(), "{target}: {} crashes", f.display());
        }
        eprintln!("{target}: {} inputs replayed", files.len());
    }

    /// Seeds: one valid input of each kind the target reads, small enough to mutate quickly.
    fn write_seeds() {
        use crate::envmap::procedural;
        let put = |target: &str, name: &str, bytes: &[u8]| {
            let d = corpus(target);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join(name), bytes).unwrap();
        };
        let env = procedural::from_name("studio:res=16").unwrap();
        let tmp = std::env::temp_dir().join(format!("relit-seed-{}.exr", std::process::id()));
        env.write_exr(&tmp).unwrap();
        put("envmap", "seed-studio.exr", &std::fs::read(&tmp).unwrap());
        let _ = std::fs::remove_file(&tmp);
        let px: Vec<image::Rgb<f32>> = env.data.iter().map(|p| image::Rgb(*p)).collect();
        let mut hdr = Vec::new();
        image::codecs::hdr::HdrEncoder::new(&mut hdr).encode(&px, env.width, env.height).unwrap();
        put("envmap", "seed-studio.hdr", &hdr);
        let rgb: Vec<u8> = env.data.iter().flat_map(|p| p.map(|v| (v.clamp(0.0, 1.0) * 255.0) as u8)).collect();
        let img = image::RgbImage::from_raw(env.width as u32, env.height as u32, rgb).unwrap();
        for (fmt, name) in [(image::ImageFormat::Png, "seed-studio.png"), (image::ImageFormat::Jpeg, "seed-studio.jpg")]
        {
            let mut b = Vec::new();
            img.write_to(&mut std::io::Cursor::new(&mut b), fmt).unwrap();
            put("envmap", name, &b);
        }
        // A skinned hand cut to its first 48 triangles (the full export is 219 kB).
        let s = crate::subject::Subject::default_subject();
        let mut hand = s.hands[0].clone();
        let m = &hand.coarse;
        let tris: Vec<[u32; 3]> = m.triangles[..48].to_vec();
        let mut used: Vec<u32> = tris.iter().flatten().copied().collect();
        used.sort();
        used.dedup();
        let remap = |i: u32| used.binary_search(&i).unwrap() as u32;
        let pick = |v: usize| used.iter().map(|&i| i as usize).take(v);
        let n = used.len();
        let mut small = m.clone();
        small.positions = pick(n).map(|i| m.positions[i]).collect();
        small.normals = pick(n).map(|i| m.normals[i]).collect();
        small.uvs = pick(n).map(|i| m.uvs[i]).collect();
        small.joints = pick(n).map(|i| m.joints[i]).collect();
        small.weights = pick(n).map(|i| m.weights[i]).collect();
        small.triangles = tris.iter().map(|t| t.map(remap)).collect();
        small.tri_part = m.tri_part[..48].to_vec();
        hand.coarse = small.clone();
        hand.fine = small;
        put("gltf", "seed-hand48.glb", &crate::subject::gltf::export_glb(&hand));
        // Requests: the type byte, then the message.
        let open = crate::server::client::default_open(32);
        let frame = crate::server::client::moving_frame(&s, 3);
        let msg = |k: u8, body: Vec<u8>| [vec![k], body].concat();
        put("request", "seed-open", &msg(0, open.encode_to_vec()));
        put("request", "seed-frame", &msg(1, frame.encode_to_vec()));
        let render = proto::RenderRequest { open: Some(open.clone()), frame: Some(frame.clone()) };
        put("request", "seed-render", &msg(2, render.encode_to_vec()));
        let job =
            proto::SubmitJobRequest { open: Some(open.clone()), frame: Some(frame), spp: 4, ..Default::default() };
        put("request", "seed-job", &msg(3, job.encode_to_vec()));
        let mut grid = open.clone();
        grid.envmap = Some(proto::Envmap {
            source: Some(proto::envmap::Source::Grid(proto::EnvGrid { rows: 2, cols: 4, rgb: vec![0.5; 24] })),
            yaw_deg: 30.0,
        });
        let stream = proto::StreamRequest { msg: Some(proto::stream_request::Msg::Open(grid)) };
        put("request", "seed-stream-open", &msg(4, stream.encode_to_vec()));
    }

    #[test]
    fn fuzz_corpora_replay_without_crashing() {
        if std::env::var_os("RELIT_WRITE_FUZZ_SEEDS").is_some() {
            write_seeds();
        }
        replay("envmap", super::envmap);
        replay("gltf", super::gltf);
        replay("request", super::request);
    }
}
