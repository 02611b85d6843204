#![allow(clippy::needless_range_loop)]
//! The capture format: round trip, refusals naming the field, resumption byte for byte.

use crate::common::*;
use relit::capture::format::{image_name, mask_name, Capture, CaptureError, Lit, Manifest, RenderParams};
use relit::capture::rig::RigSpec;
use relit::capture::synth::{envgt_manifest, olat_manifest, synth, OlatSpec, SynthOptions};
use relit::math::Side;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relit-cap-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small() -> OlatSpec {
    OlatSpec {
        rig: RigSpec { lights: 40, cameras: 2, width: 16, height: 16, ..RigSpec::default() },
        sides: vec![Side::Right],
        segments: 5,
        frames_per_segment: 1,
        group_size: 5,
        render: RenderParams { spp: 2, bounces: 1, seed: 3, light_samples: 4 },
        seed: 2,
    }
}

fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["", "images", "masks"] {
        let mut names: Vec<_> =
            std::fs::read_dir(dir.join(sub)).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
        names.sort();
        for p in names {
            out.push((p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
        }
    }
    out
}

#[test]
fn capture_round_trips_through_writer_and_reader() {
    let s = subject();
    let m = olat_manifest(&s, &small());
    assert_eq!(m.frames.len(), 5);
    assert!(matches!(m.frames[2].lit, Lit::Full { .. }));
    assert!(matches!(m.frames[0].lit, Lit::Group { .. }));
    assert_eq!(m.frames[4].split, relit::capture::sequence::Split::Test);
    let dir = tmp("rt");
    let rep = synth(&dir, &m, &s, SynthOptions::default()).unwrap();
    assert_eq!((rep.rendered, rep.skipped), (10, 0));
    let c = Capture::open(&dir).unwrap();
    assert_eq!(c.manifest, m);
    c.check_complete().unwrap();
    for f in 0..m.frames.len() {
        let hands = c.frame_hands(f);
        assert_eq!(hands.len(), 1);
        for k in 0..2 {
            let img = c.read_image(f, k).unwrap();
            assert_eq!((img.width, img.height), (16, 16));
            assert!(img.rgba.iter().any(|p| p[3] > 0.5), "frame {f} camera {k} shows no hand");
        }
    }
    // Cameras come back as the same calibrated cameras.
    let cam = m.cameras[1].camera().unwrap();
    let (k, r, t) = cam.to_opencv();
    let back = relit::camera::Camera::from_opencv(k, r, t, 16, 16).unwrap();
    assert!((back.position() - cam.position()).length() < 1e-5);
    // Rerunning finds everything done.
    let again = synth(&dir, &m, &s, SynthOptions::default()).unwrap();
    assert_eq!((again.rendered, again.skipped), (0, 10));
}

#[test]
fn resuming_an_interrupted_capture_gives_identical_bytes() {
    let s = subject();
    let m = olat_manifest(&s, &small());
    let whole = tmp("whole");
    synth(&whole, &m, &s, SynthOptions::default()).unwrap();
    let part = tmp("part");
    let r = synth(&part, &m, &s, SynthOptions { max_images: Some(3), ..SynthOptions::default() }).unwrap();
    assert_eq!(r.rendered, 3);
    // A kill mid-write leaves a temporary file (and maybe a mask without its image).
    std::fs::write(part.join("images/.00003_00.exr.tmp-999"), b"half an exr").unwrap();
    std::fs::copy(whole.join(mask_name(3, 1)), part.join(mask_name(3, 1))).unwrap();
    let c = Capture::open(&part).unwrap();
    assert!(matches!(c.check_complete(), Err(CaptureError::Missing { .. })));
    let r = synth(&part, &m, &s, SynthOptions::default()).unwrap();
    assert_eq!(r.rendered, 7);
    std::fs::remove_file(part.join("images/.00003_00.exr.tmp-999")).unwrap();
    assert_eq!(tree(&part), tree(&whole), "resumed capture differs from an uninterrupted one");
    // Shards of a bulk job together write the same capture.
    let sharded = tmp("sharded");
    for i in 0..3 {
        synth(&sharded, &m, &s, SynthOptions { shard: Some((i, 3)), ..SynthOptions::default() }).unwrap();
    }
    assert_eq!(tree(&sharded), tree(&whole));
}

#[test]
fn broken_captures_are_refused_naming_the_field() {
    let s = subject();
    let m = olat_manifest(&s, &small());
    let dir = tmp("broken");
    synth(&dir, &m, &s, SynthOptions::default()).unwrap();
    let man = dir.join("capture.json");
    let good = std::fs::read_to_string(&man).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
        f(&mut v);
        std::fs::write(&man, serde_json::to_string(&v).unwrap()).unwrap();
        match Capture::open(&dir) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted a broken capture"),
        }
    };
    assert!(edit(&|v| v["version"] = 2.into()).contains("`version`"));
    assert!(edit(&|v| v["frames"][1]["lit"]["group"] = 999.into()).contains("frames[1].lit.group"));
    assert!(edit(&|v| v["frames"][0]["hands"][0]["joints"].as_array_mut().unwrap().truncate(20))
        .contains("frames[0].hands[0].joints"));
    assert!(edit(&|v| v["frames"][3]["index"] = 7.into()).contains("frames[3].index"));
    assert!(edit(&|v| v["cameras"][0]["width"] = 0.into()).contains("cameras[0]"));
    assert!(edit(&|v| v["groups"][0][0] = 4000.into()).contains("groups[0]"));
    std::fs::write(&man, &good[..good.len() / 2]).unwrap();
    assert!(matches!(Capture::open(&dir), Err(CaptureError::Manifest { .. })));
    std::fs::write(&man, &good).unwrap();
    // A truncated image is refused by path.
    let img = dir.join(image_name(2, 1));
    let b = std::fs::read(&img).unwrap();
    std::fs::write(&img, &b[..b.len() / 3]).unwrap();
    let c = Capture::open(&dir).unwrap();
    let e = c.read_image(2, 1).unwrap_err().to_string();
    assert!(e.contains("00002_01.exr"), "{e}");
    // A missing image makes the capture incomplete, named.
    std::fs::remove_file(dir.join(mask_name(4, 0))).unwrap();
    let e = c.check_complete().unwrap_err().to_string();
    assert!(e.contains("00004_00.png") && e.contains("of 10"), "{e}");
    // Writing a different capture into the same directory is refused.
    let other: Manifest = olat_manifest(&s, &OlatSpec { seed: 9, ..small() });
    assert!(matches!(synth(&dir, &other, &s, SynthOptions::default()), Err(CaptureError::Mismatch { .. })));
}

#[test]
fn envgt_renders_held_out_poses_under_held_out_envmaps() {
    let s = subject();
    let spec = small();
    let (_, test) = relit::envmap::sets::train_test(1, 0, 2);
    let m = envgt_manifest(&s, &spec, 1, test);
    assert_eq!(m.frames.len(), 2);
    let olat = olat_manifest(&s, &spec);
    let held_out: Vec<_> =
        olat.frames.iter().filter(|f| f.split == relit::capture::sequence::Split::Test).map(|f| &f.hands).collect();
    for f in &m.frames {
        assert!(held_out.contains(&&f.hands), "envgt poses must come from the test split");
    }
    let dir = tmp("envgt");
    synth(&dir, &m, &s, SynthOptions::default()).unwrap();
    let c = Capture::open(&dir).unwrap();
    c.check_complete().unwrap();
    assert!(c.read_image(1, 0).unwrap().rgba.iter().any(|p| p[3] > 0.5 && p[0] > 0.0));
}
