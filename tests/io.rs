#![allow(clippy::needless_range_loop)]
//! File formats and their errors: envmaps (EXR, HDR, PNG), subject bundles, glTF import,
//! and the deterministic default subject.

use crate::common::*;
use relit::envmap::{DecodeLimits, Envmap, EnvmapError};
use relit::math::Side;
use relit::subject::bundle::{self, BundleError};
use relit::subject::gltf::{self, GltfError};
use relit::subject::Subject;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("relit-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// SHA-256 of the generated default subject. Any change to the generator changes it: update
/// the constant deliberately, together with the golden image. (sin/cos/powf come from the
/// platform libm: a different libm may change the last bits and this hash.)
const DEFAULT_SUBJECT_SHA256: &str = "e2cc2ee4d90074c0fe41f423941e1cb977fbc4dc0bdf25335c6607dba7c1dd89";

#[test]
fn default_subject_is_deterministic() {
    let a = Subject::default_subject();
    let b = Subject::default_subject();
    assert_eq!(a.content_hash(), b.content_hash());
    assert_eq!(a.content_hash(), DEFAULT_SUBJECT_SHA256, "generator output changed");
    for h in &a.hands {
        h.coarse.check().unwrap();
        h.fine.check().unwrap();
        let v = h.coarse.vertex_count();
        assert!((1500..=3000).contains(&v), "coarse vertices {v}");
        assert!(h.fine.triangles.len() >= 4 * h.coarse.triangles.len());
        assert!(h
            .coarse
            .joints
            .iter()
            .zip(&h.coarse.weights)
            .all(|(_, w)| w.iter().filter(|x| **x > 0.0).count() <= 4));
    }
}

#[test]
fn exr_round_trip_and_clamping() {
    let d = tmp("exr");
    let mut e = Envmap::new(32, 16, [0.5, 0.25, 2.0]);
    e.data[3] = [-0.1, 0.2, 0.3];
    let p = d.join("a.exr");
    e.write_exr(&p).unwrap();
    let (back, rep) = Envmap::load(&p).unwrap();
    assert_eq!((back.width, back.height), (32, 16));
    assert_eq!(rep.clamped_negative, 1);
    assert_eq!(back.data[3][0], 0.0);
    assert!((back.data[5][2] - 2.0).abs() < 1e-6);
    // A non-lat-long EXR is refused with its size.
    let sq = Envmap::new(16, 16, [1.0; 3]);
    sq.write_exr(&d.join("sq.exr")).unwrap();
    let err = Envmap::load(&d.join("sq.exr")).unwrap_err();
    assert!(matches!(err, EnvmapError::NotLatLong { width: 16, height: 16, .. }), "{err}");
}

/// Patch the data and display windows of a small EXR to claim 2,000,000 × 1,000,000 pixels.
fn absurd_exr(path: &Path) -> Vec<u8> {
    Envmap::new(8, 4, [1.0; 3]).write_exr(path).unwrap();
    let mut b = std::fs::read(path).unwrap();
    for name in [&b"dataWindow\0box2i\0"[..], &b"displayWindow\0box2i\0"[..]] {
        let at = b.windows(name.len()).position(|w| w == name).expect("window attribute") + name.len() + 4;
        b[at + 8..at + 12].copy_from_slice(&1_999_999i32.to_le_bytes());
        b[at + 12..at + 16].copy_from_slice(&999_999i32.to_le_bytes());
    }
    b
}

#[test]
fn envmap_errors_name_the_problem() {
    let d = tmp("enverr");
    // Absurd header: refused before any pixel is allocated.
    let bytes = absurd_exr(&d.join("huge.exr"));
    let err = Envmap::from_exr_bytes(&bytes, Path::new("huge.exr")).unwrap_err();
    match &err {
        EnvmapError::Size { field, value, max, .. } => {
            assert!(*field == "width" && *value == 2_000_000 && *max == 16384, "{err}")
        }
        e => panic!("unexpected {e}"),
    }
    // Missing file, garbage, unknown extension.
    assert!(matches!(Envmap::load(&d.join("nope.exr")), Err(EnvmapError::Io { .. })));
    std::fs::write(d.join("junk.exr"), b"not an exr at all").unwrap();
    assert!(matches!(Envmap::load(&d.join("junk.exr")), Err(EnvmapError::Decode { .. })));
    std::fs::write(d.join("junk.hdr"), b"#?RADIANCE\ngarbage").unwrap();
    assert!(matches!(Envmap::load(&d.join("junk.hdr")), Err(EnvmapError::Decode { .. })));
    std::fs::write(d.join("a.txt"), b"x").unwrap();
    assert!(matches!(Envmap::load(&d.join("a.txt")), Err(EnvmapError::Format { .. })));
    // Truncated EXR.
    let good = d.join("good.exr");
    Envmap::new(64, 32, [1.0; 3]).write_exr(&good).unwrap();
    let b = std::fs::read(&good).unwrap();
    assert!(Envmap::from_exr_bytes(&b[..b.len() / 2], &good).is_err());
    // Writing into a missing directory.
    assert!(matches!(
        Envmap::new(8, 4, [0.0; 3]).write_exr(&d.join("no/such/dir.exr")),
        Err(EnvmapError::Write { .. })
    ));
    // A PNG that is not lat-long.
    let png = relit::encode::encode_png_rgba8(4, 4, &[128u8; 64]).unwrap();
    std::fs::write(d.join("sq.png"), png).unwrap();
    assert!(matches!(Envmap::load(&d.join("sq.png")), Err(EnvmapError::NotLatLong { .. })));
}

#[test]
fn ldr_and_hdr_files_load_as_linear() {
    let d = tmp("ldr");
    // sRGB 188 ≈ linear 0.5.
    let png = relit::encode::encode_png_rgba8(8, 4, &[188u8; 8 * 4 * 4]).unwrap();
    std::fs::write(d.join("a.png"), png).unwrap();
    let (e, _) = Envmap::load(&d.join("a.png")).unwrap();
    assert!((e.data[0][0] - 0.5).abs() < 0.01, "{:?}", e.data[0]);
    // Radiance HDR keeps values above 1.
    let px: Vec<image::Rgb<f32>> = (0..32).map(|_| image::Rgb([3.0f32, 0.5, 0.25])).collect();
    let mut buf = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut buf).encode(&px, 8, 4).unwrap();
    std::fs::write(d.join("a.hdr"), buf).unwrap();
    let (e, _) = Envmap::load(&d.join("a.hdr")).unwrap();
    assert!((e.data[7][0] - 3.0).abs() < 0.05, "{:?}", e.data[7]);
}

#[test]
fn bundle_round_trip_and_refusals() {
    let d = tmp("bundle");
    let s = subject();
    let dir = d.join("default");
    bundle::write(&s, &dir).unwrap();
    let back = bundle::load(&dir).unwrap();
    assert!(back == *s, "bundle round trip changed the subject");
    assert!(matches!(bundle::write(&s, &dir), Err(BundleError::Exists { .. })));
    // A flipped byte is caught by the hash.
    let f = dir.join("right.fine.safetensors");
    let mut b = std::fs::read(&f).unwrap();
    let n = b.len();
    b[n - 5] ^= 0x40;
    std::fs::write(&f, &b).unwrap();
    let err = bundle::load(&dir).unwrap_err();
    assert!(matches!(err, BundleError::Hash { .. }), "{err}");
    b[n - 5] ^= 0x40;
    std::fs::write(&f, &b).unwrap();
    bundle::load(&dir).unwrap();
    // A missing file, a wrong version, a bad manifest.
    let man = dir.join("subject.json");
    let text = std::fs::read_to_string(&man).unwrap();
    std::fs::write(&man, text.replace("\"version\": 1", "\"version\": 7")).unwrap();
    let err = bundle::load(&dir).unwrap_err().to_string();
    assert!(err.contains("`version` must be 1, got 7"), "{err}");
    std::fs::write(&man, "{").unwrap();
    assert!(matches!(bundle::load(&dir), Err(BundleError::Manifest { .. })));
    std::fs::write(&man, &text).unwrap();
    std::fs::remove_file(dir.join("left.coarse.safetensors")).unwrap();
    assert!(matches!(bundle::load(&dir), Err(BundleError::Io { .. })));
}

fn split_glb(b: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let jl = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&b[20..20 + jl]).unwrap();
    let bin = b[20 + jl + 8..].to_vec();
    (json, bin)
}

fn join_glb(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(json).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(js);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

#[test]
fn gltf_round_trip() {
    let s = subject();
    for side in [Side::Right, Side::Left] {
        let h = s.hand(side).unwrap();
        let glb = gltf::export_glb(h);
        let imp = gltf::import_bytes(&glb, None, Some(side)).unwrap();
        let g = &imp.hands[0];
        assert_eq!(g.side(), side);
        assert_eq!(g.coarse.vertex_count(), h.coarse.vertex_count());
        assert_eq!(g.coarse.triangles, h.coarse.triangles);
        assert_eq!(g.coarse.uvs, h.coarse.uvs);
        assert_eq!(g.coarse.joints, h.coarse.joints);
        // Moved into subject space by a rigid transform: edge lengths are kept.
        for t in h.coarse.triangles.iter().step_by(7) {
            let e = |m: &relit::subject::mesh::Mesh| m.positions[t[0] as usize].distance(m.positions[t[1] as usize]);
            assert!((e(&h.coarse) - e(&g.coarse)).abs() < 1e-5);
        }
        assert!((g.skeleton.length() - h.skeleton.length()).abs() < 1e-5);
        // The wrist lands at the origin, fingers towards −Z.
        assert!(g.skeleton.rest_position[1].length() < 1e-5);
        assert!(g.skeleton.rest_position[15].z < -0.15);
    }
    // Through a file and a bundle, then rendered.
    let d = tmp("gltf");
    let f = d.join("hand.glb");
    std::fs::write(&f, gltf::export_glb(&s.hands[0])).unwrap();
    let imp = gltf::import(&f, None).unwrap();
    bundle::write(&imp, &d.join("imported")).unwrap();
    let back = bundle::load(&d.join("imported")).unwrap();
    let prepared =
        std::sync::Arc::new(relit::frame::Prepared::new(std::sync::Arc::new(back), relit::subject::Tier::Tiny));
    let scene = relit::frame::scene::arrange(
        &prepared.subject,
        &[(Side::Right, relit::subject::pose::Pose::preset("relaxed", Side::Right).unwrap())],
        0.0,
    );
    let cam = relit::frame::scene::camera_preset("front", &prepared.subject, &scene, 32, 32).unwrap();
    let (g, sg) = grid(&relit::envmap::procedural::from_name("sky").unwrap(), 0.0, 2);
    let mut r = relit::frame::Renderer::new(prepared, relit::frame::Knobs::default());
    r.render(&scene, &g, &sg, &cam).unwrap();
    assert!(r.image.rgba.iter().filter(|p| p[3] > 0.5).count() > 50);
}

#[test]
fn gltf_errors_name_the_problem() {
    let s = subject();
    let glb = gltf::export_glb(&s.hands[0]);
    assert!(matches!(gltf::import_bytes(b"garbage", None, None), Err(GltfError::Parse(_))));
    assert!(matches!(gltf::import(Path::new("/nonexistent/hand.glb"), None), Err(GltfError::Io { .. })));
    let (json, bin) = split_glb(&glb);
    // Missing NORMAL.
    let mut j = json.clone();
    j["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove("NORMAL");
    let err = gltf::import_bytes(&join_glb(&j, &bin), None, None).unwrap_err();
    assert!(matches!(err, GltfError::MissingAttribute { attribute: "NORMAL", .. }), "{err}");
    for attr in ["TEXCOORD_0", "JOINTS_0", "WEIGHTS_0", "POSITION"] {
        let mut j = json.clone();
        j["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove(attr);
        assert!(gltf::import_bytes(&join_glb(&j, &bin), None, None).is_err(), "{attr}");
    }
    // A joint that no longer names a hand joint.
    let mut j = json.clone();
    j["nodes"][8]["name"] = "elbow".into();
    let err = gltf::import_bytes(&join_glb(&j, &bin), None, None).unwrap_err();
    match err {
        GltfError::MissingJoints(m) => assert_eq!(m, vec!["index_proximal"]),
        e => panic!("{e}"),
    }
    // No skin.
    let mut j = json.clone();
    j["nodes"][0].as_object_mut().unwrap().remove("skin");
    assert!(matches!(gltf::import_bytes(&join_glb(&j, &bin), None, None), Err(GltfError::Invalid(_))));
    // Points instead of triangles.
    let mut j = json.clone();
    j["meshes"][0]["primitives"][0]["mode"] = 0.into();
    assert!(matches!(gltf::import_bytes(&join_glb(&j, &bin), None, None), Err(GltfError::Invalid(_))));
    // Accessors a reader would trust: checked first, each refusal naming what is wrong.
    let pos = j_index(&json, "POSITION");
    let ibm = json["skins"][0]["inverseBindMatrices"].as_u64().unwrap() as usize;
    let view_of = |j: &serde_json::Value, a: usize| j["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(move |j| j["accessors"][pos]["count"] = 0.into()), "count must be at least 1"),
        (Box::new(move |j| j["accessors"][pos]["count"] = 1_000_000_000u64.into()), "do not fit"),
        (
            Box::new(move |j| {
                let v = view_of(j, pos);
                j["bufferViews"][v]["byteStride"] = 4.into();
            }),
            "byteStride must be at least its element size 12",
        ),
        (Box::new(move |j| j["accessors"][ibm]["type"] = "MAT3".into()), "skin inverseBindMatrices"),
        (
            Box::new(move |j| {
                j["accessors"][pos]["sparse"] = serde_json::json!({"count": 1,
                    "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 0}})
            }),
            "sparse",
        ),
    ];
    for (edit, want) in cases {
        let mut j = json.clone();
        edit(&mut j);
        match gltf::import_bytes(&join_glb(&j, &bin), None, None) {
            Err(GltfError::Invalid(m)) => assert!(m.contains(want), "{m} (wanted {want:?})"),
            Err(e) => assert!(e.to_string().contains(want), "{e} (wanted {want:?})"),
            Ok(_) => panic!("imported with {want:?}"),
        }
    }
    // WebXR names import too (no palm joint: it is synthesised).
    let mut j = json;
    let webxr = ["wrist", "thumb-metacarpal", "thumb-phalanx-proximal", "thumb-phalanx-distal", "thumb-tip"];
    for (k, n) in webxr.iter().enumerate() {
        j["nodes"][2 + k]["name"] = (*n).into();
    }
    j["nodes"][1]["name"] = "something-else".into();
    gltf::import_bytes(&join_glb(&j, &bin), None, None).unwrap();
}

/// The accessor index of the first primitive's `attr`.
fn j_index(json: &serde_json::Value, attr: &str) -> usize {
    json["meshes"][0]["primitives"][0]["attributes"][attr].as_u64().unwrap() as usize
}

/// Replace a bundle file and fix its hash in the manifest, so the content checks are reached.
fn replace_in_bundle(dir: &Path, file: &str, bytes: &[u8]) {
    use sha2::Digest;
    let old = std::fs::read(dir.join(file)).unwrap();
    let hex = |d: &[u8]| sha2::Sha256::digest(d).iter().map(|b| format!("{b:02x}")).collect::<String>();
    std::fs::write(dir.join(file), bytes).unwrap();
    let man = dir.join("subject.json");
    let text = std::fs::read_to_string(&man).unwrap().replace(&hex(&old), &hex(bytes));
    std::fs::write(man, text).unwrap();
}

#[test]
fn bundle_content_is_checked_beyond_hashes() {
    let d = tmp("bundle2");
    let s = subject();
    let dir = d.join("b");
    bundle::write(&s, &dir).unwrap();
    // A material file where a mesh belongs: tensors missing.
    let mat = std::fs::read(dir.join("right.material.safetensors")).unwrap();
    replace_in_bundle(&dir, "right.coarse.safetensors", &mat);
    let err = bundle::load(&dir).unwrap_err();
    assert!(matches!(err, BundleError::Tensor { ref tensor, .. } if tensor == "positions"), "{err}");
    // A triangle that indexes beyond the vertices.
    let mut m = s.hands[0].coarse.clone();
    m.triangles[5][1] = 1_000_000;
    let views = [
        (
            "positions",
            bytemuck::cast_slice::<glam::Vec3, u8>(&m.positions).to_vec(),
            vec![m.positions.len(), 3],
            safetensors::Dtype::F32,
        ),
        (
            "normals",
            bytemuck::cast_slice::<glam::Vec3, u8>(&m.normals).to_vec(),
            vec![m.positions.len(), 3],
            safetensors::Dtype::F32,
        ),
        (
            "uvs",
            bytemuck::cast_slice::<glam::Vec2, u8>(&m.uvs).to_vec(),
            vec![m.positions.len(), 2],
            safetensors::Dtype::F32,
        ),
        (
            "joints",
            bytemuck::cast_slice::<[u16; 4], u8>(&m.joints).to_vec(),
            vec![m.positions.len(), 4],
            safetensors::Dtype::U16,
        ),
        (
            "weights",
            bytemuck::cast_slice::<[f32; 4], u8>(&m.weights).to_vec(),
            vec![m.positions.len(), 4],
            safetensors::Dtype::F32,
        ),
        (
            "triangles",
            bytemuck::cast_slice::<[u32; 3], u8>(&m.triangles).to_vec(),
            vec![m.triangles.len(), 3],
            safetensors::Dtype::U32,
        ),
        ("tri_part", m.tri_part.clone(), vec![m.triangles.len()], safetensors::Dtype::U8),
    ];
    let tv: Vec<(String, safetensors::tensor::TensorView)> = views
        .iter()
        .map(|(n, b, sh, dt)| (n.to_string(), safetensors::tensor::TensorView::new(*dt, sh.clone(), b).unwrap()))
        .collect();
    let bytes = safetensors::serialize(tv, None).unwrap();
    replace_in_bundle(&dir, "right.coarse.safetensors", &bytes);
    let err = bundle::load(&dir).unwrap_err();
    assert!(err.to_string().contains("triangle 5 indexes"), "{err}");
}

/// A legal 16384×8192 greyscale PNG (a decompression bomb: a few hundred KiB on the wire)
/// decodes within the upload budget to a 1024×512 map, holding the decoder's 128 MiB and
/// never the 1.5 GiB a full-size RGB float copy would take; a budget below the decoder's
/// buffer is refused before decoding, naming both numbers.
#[test]
fn a_huge_upload_is_kept_small_and_refused_past_the_budget() {
    let (w, h) = (16384u32, 8192u32);
    let grey = image::GrayImage::from_fn(w, h, |x, _| image::Luma([if x < w / 2 { 188 } else { 0 }]));
    let mut png = Vec::new();
    grey.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    drop(grey);
    assert!(png.len() < 4 << 20, "the bomb is {} bytes", png.len());
    let limits = DecodeLimits::upload(512 << 20);
    let (e, rep) = Envmap::from_image_bytes_within(&png, Path::new("bomb.png"), &limits).unwrap();
    assert!(rep.is_clean());
    assert_eq!((e.width, e.height), (1024, 512));
    // Each kept texel averages a 16×16 block: the left half sRGB 188 (≈ 0.5 linear), the right 0.
    let v = relit::math::srgb_to_linear(188.0 / 255.0);
    assert!((e.data[0][0] - v).abs() < 1e-6 && e.data[1023][1] == 0.0, "{:?} {:?}", e.data[0], e.data[1023]);
    // 128 MiB of decoder buffer does not fit 100 MiB: refused from the header.
    let err =
        Envmap::from_image_bytes_within(&png, Path::new("bomb.png"), &DecodeLimits::upload(100 << 20)).unwrap_err();
    match &err {
        EnvmapError::Budget { need, budget, .. } => {
            assert!(*need >= (w * h) as usize && *budget == 100 << 20, "{err}")
        }
        e => panic!("unexpected {e}"),
    }
    assert!(err.to_string().contains("decode budget"), "{err}");
}

/// Area averaging keeps every light grid's cell means (the kept size divides them) and the
/// map's energy at a ratio that is not an integer, and is the identity at the kept size.
#[test]
fn kept_maps_average_areas_and_keep_the_energy() {
    let d = tmp("shrink");
    let mut rng = 1u64;
    let mut next = || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (rng >> 40) as f32 / (1u64 << 24) as f32 * 4.0
    };
    for (w, kept) in [(2048usize, 1024usize), (1500, 1024), (1024, 1024), (512, 512)] {
        let mut e = Envmap::new(w, w / 2, [0.0; 3]);
        for t in e.data.iter_mut() {
            *t = [next(), next(), next()];
        }
        let p = d.join(format!("m{w}.exr"));
        e.write_exr(&p).unwrap();
        let (k, _) = Envmap::load_within(&p, &DecodeLimits::upload(512 << 20)).unwrap();
        assert_eq!((k.width, k.height), (kept, kept / 2), "{w}");
        if w == kept {
            assert_eq!(k.data, e.data, "the identity at {w}");
            continue;
        }
        // The mean over the map (in lat-long parameter space, what averaging keeps).
        let mean = |m: &Envmap| m.data.iter().map(|t| t[0] as f64).sum::<f64>() / m.data.len() as f64;
        assert!((mean(&k) - mean(&e)).abs() < 1e-5 * mean(&e), "{w}: {} vs {}", mean(&k), mean(&e));
        if w % kept == 0 {
            let f = w / kept;
            for (r, c) in [(0usize, 0usize), (100, 777), (511, 1023)] {
                let mut s = 0.0f64;
                for y in 0..f {
                    for x in 0..f {
                        s += e.data[(r * f + y) * w + c * f + x][2] as f64;
                    }
                }
                let want = (s / (f * f) as f64) as f32;
                assert!((k.data[r * kept + c][2] - want).abs() < 1e-5, "{w} ({r}, {c})");
            }
        }
    }
}

/// A multi-part EXR whose first part is tiny and has no RGB: the size and budget checks are
/// made on the part that will be decoded (the first with R, G and B), not the first.
#[test]
fn multi_part_exr_is_checked_on_the_part_decoded() {
    use exr::prelude::*;
    let d = tmp("multipart");
    let small = Layer::new(
        (2, 1),
        LayerAttributes::named("mask"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(vec![AnyChannel::new("Y", FlatSamples::F32(vec![1.0, 2.0]))])),
    );
    let (w, h) = (2048usize, 1024usize);
    let big = Layer::new(
        (w, h),
        LayerAttributes::named("beauty"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(vec![
            AnyChannel::new("R", FlatSamples::F32(vec![0.5; w * h])),
            AnyChannel::new("G", FlatSamples::F32(vec![0.25; w * h])),
            AnyChannel::new("B", FlatSamples::F32(vec![2.0; w * h])),
        ])),
    );
    let p = d.join("two.exr");
    Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((w, h))),
        SmallVec::from_vec(vec![small, big]),
    )
    .write()
    .to_file(&p)
    .unwrap();
    let bytes = std::fs::read(&p).unwrap();
    // Full resolution kept: 2048×1024 × 36 bytes is more than 16 MiB.
    let tight = DecodeLimits { budget_bytes: 16 << 20, max_kept_width: None };
    let err = Envmap::from_exr_bytes_within(&bytes, &p, &tight).unwrap_err();
    assert!(matches!(err, EnvmapError::Budget { need, .. } if need == w * h * 36), "{err}");
    // Within the upload limits it decodes the RGB part, kept at 1024×512.
    let (e, _) = Envmap::from_exr_bytes_within(&bytes, &p, &DecodeLimits::upload(64 << 20)).unwrap();
    assert_eq!((e.width, e.height), (1024, 512));
    assert_eq!(e.data[77], [0.5, 0.25, 2.0]);
}
