//! Replays the committed fuzz corpora (`fuzz/corpus/TARGET/`) through the fuzz targets'
//! bodies (`relit::fuzzing`) on stable Rust, so that an input a fuzzer once crashed on, saved
//! into the corpus, stays fixed. `RELIT_WRITE_FUZZ_SEEDS=1` (re)writes the seed inputs.

use prost::Message;
use relit::server::proto;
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
    use relit::envmap::procedural;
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
    for (fmt, name) in [(image::ImageFormat::Png, "seed-studio.png"), (image::ImageFormat::Jpeg, "seed-studio.jpg")] {
        let mut b = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut b), fmt).unwrap();
        put("envmap", name, &b);
    }
    // A skinned hand cut to its first 48 triangles (the full export is 219 kB).
    let s = relit::subject::Subject::default_subject();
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
    put("gltf", "seed-hand48.glb", &relit::subject::gltf::export_glb(&hand));
    // Requests: the type byte, then the message.
    let open = relit::server::client::default_open(32);
    let frame = relit::server::client::moving_frame(&s, 3);
    let msg = |k: u8, body: Vec<u8>| [vec![k], body].concat();
    put("request", "seed-open", &msg(0, open.encode_to_vec()));
    put("request", "seed-frame", &msg(1, frame.encode_to_vec()));
    let render = proto::RenderRequest { open: Some(open.clone()), frame: Some(frame.clone()) };
    put("request", "seed-render", &msg(2, render.encode_to_vec()));
    let job = proto::SubmitJobRequest { open: Some(open.clone()), frame: Some(frame), spp: 4, ..Default::default() };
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
    replay("envmap", relit::fuzzing::envmap);
    replay("gltf", relit::fuzzing::gltf);
    replay("request", relit::fuzzing::request);
}
