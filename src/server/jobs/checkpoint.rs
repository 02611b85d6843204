//! Job checkpoints: a teacher job's per-hand light sums and a path-tracer job's rows, each a
//! JSON header line then little-endian f32s, written atomically and read back only when
//! whole and this build's.

use crate::mvp::march::Image;
use std::path::Path;

/// A teacher job's checkpoint: a JSON header line {"teacher": [{"lights", "low", "base"}, …],
/// "key"} (per hand: lights summed, then the lengths of its sums; `key` the teacher's
/// [`crate::nn::teacher::renders_key`]), then little-endian f32 RGB of each hand's
/// low-resolution sum and base sum in turn (written atomically).
pub fn write_teacher_partial(
    path: &Path,
    key: &str,
    finished: &[crate::nn::teacher::HandSums],
    current: &crate::nn::teacher::HandSums,
) -> std::io::Result<()> {
    let hands: Vec<&crate::nn::teacher::HandSums> = finished.iter().chain([current]).collect();
    let head: Vec<serde_json::Value> = hands
        .iter()
        .map(|h| serde_json::json!({ "lights": h.lights, "low": h.low.len(), "base": h.base.len() }))
        .collect();
    let mut bytes = serde_json::to_vec(&serde_json::json!({ "teacher": head, "key": key })).expect("header");
    bytes.push(b'\n');
    for h in hands {
        for v in h.low.iter().chain(&h.base).flatten() {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    crate::encode::write_atomic(path, &bytes)
}

/// A teacher checkpoint's per-hand sums; None when there is none, it is not one whole file
/// this code wrote, or another teacher's (another `key`): then the job starts over.
pub fn read_teacher_partial(path: &Path, key: &str) -> Option<Vec<crate::nn::teacher::HandSums>> {
    let bytes = std::fs::read(path).ok()?;
    let nl = bytes.iter().position(|&b| b == b'\n')?;
    let head: serde_json::Value = serde_json::from_slice(&bytes[..nl]).ok()?;
    if head["key"].as_str() != Some(key) {
        return None;
    }
    let mut body = bytes[nl + 1..].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
    let want: usize = head["teacher"]
        .as_array()?
        .iter()
        .map(|h| 12 * (h["low"].as_u64().unwrap_or(0) + h["base"].as_u64().unwrap_or(0)) as usize)
        .sum();
    if bytes.len() - nl - 1 != want {
        return None;
    }
    let mut take =
        |n: usize| -> Vec<[f32; 3]> { (0..n).map(|_| [0; 3].map(|_| body.next().unwrap_or(f32::NAN))).collect() };
    let mut out = Vec::new();
    for h in head["teacher"].as_array()? {
        let (lights, low, base) =
            (h["lights"].as_u64()? as usize, h["low"].as_u64()? as usize, h["base"].as_u64()? as usize);
        out.push(crate::nn::teacher::HandSums { lights, low: take(low), base: take(base) });
    }
    out.iter().all(|h| h.low.iter().chain(&h.base).flatten().all(|v| v.is_finite())).then_some(out)
}

/// A path-tracer job's checkpoint: a JSON header line {"rows", "width", "height"}, then
/// little-endian f32 RGBA and depth of rows 0..rows (written atomically).
pub fn write_partial(path: &Path, img: &Image, rows: usize) -> std::io::Result<()> {
    let head = serde_json::json!({ "rows": rows, "width": img.width, "height": img.height });
    let mut bytes = serde_json::to_vec(&head).expect("header");
    bytes.push(b'\n');
    let n = rows * img.width;
    for p in &img.rgba[..n] {
        for v in p {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    for d in &img.depth[..n] {
        bytes.extend_from_slice(&d.to_le_bytes());
    }
    crate::encode::write_atomic(path, &bytes)
}

/// Load a checkpoint into `img` (already sized); the rows it holds, or None when there is
/// none or it does not match the image (then the job starts over).
pub(super) fn read_partial(path: &Path, img: &mut Image) -> Option<usize> {
    let bytes = std::fs::read(path).ok()?;
    let nl = bytes.iter().position(|&b| b == b'\n')?;
    let head: serde_json::Value = serde_json::from_slice(&bytes[..nl]).ok()?;
    let (rows, w, h) =
        (head["rows"].as_u64()? as usize, head["width"].as_u64()? as usize, head["height"].as_u64()? as usize);
    if w != img.width || h != img.height || rows > h {
        return None;
    }
    let n = rows * w;
    let body = &bytes[nl + 1..];
    if body.len() != n * 20 {
        return None;
    }
    let f = |i: usize| f32::from_le_bytes(body[4 * i..4 * i + 4].try_into().expect("4 bytes"));
    for k in 0..n {
        img.rgba[k] = [f(4 * k), f(4 * k + 1), f(4 * k + 2), f(4 * k + 3)];
        img.depth[k] = f(4 * n + k);
    }
    Some(rows)
}
