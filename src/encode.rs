//! Tone mapping and image output. Files are written atomically ([`crate::files`]): to a
//! temporary file in the same directory, flushed, then renamed over the target, so a crash
//! never leaves a half-written file under the final name.

use crate::math::linear_to_srgb;
use crate::mvp::march::Image;
use std::path::{Path, PathBuf};

/// Why an image was not encoded, decoded or written.
#[derive(Debug, thiserror::Error)]
pub enum EncodeError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// The codec refused the data (`format`: png, exr).
    #[error("{format}: {msg}")]
    Codec { format: &'static str, msg: String },
    /// A codec error while writing `path`.
    #[error("{}: {source}", path.display())]
    File { path: PathBuf, source: Box<EncodeError> },
}

impl EncodeError {
    pub fn kind(&self) -> &'static str {
        match self {
            EncodeError::Io { .. } => "io",
            EncodeError::Codec { .. } => "codec",
            EncodeError::File { source, .. } => source.kind(),
        }
    }

    fn codec(format: &'static str, e: impl std::fmt::Display) -> EncodeError {
        EncodeError::Codec { format, msg: e.to_string() }
    }

    fn io(path: &Path) -> impl FnOnce(std::io::Error) -> EncodeError + '_ {
        move |source| EncodeError::Io { path: path.to_path_buf(), source }
    }
}

pub use crate::files::write_atomic;

/// Let `write` produce the file at a temporary path, then rename it into place
/// ([`crate::files::write_atomic_with`]).
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<(), EncodeError>) -> Result<(), EncodeError> {
    crate::files::write_atomic_with(path, write, |source| EncodeError::Io { path: path.to_path_buf(), source })
}

/// Tone-mapping settings: exposure in stops and the curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneMap {
    pub exposure: f32,
    /// Filmic shoulder (ACES fit by Narkowicz) if true, plain clamp otherwise.
    pub filmic: bool,
}

impl Default for ToneMap {
    fn default() -> Self {
        ToneMap { exposure: 0.0, filmic: true }
    }
}

fn aces(x: f32) -> f32 {
    // The curve passes 1 near x = 5 and stays above it; past 1e3 its two x² terms would
    // overflow (from x ≈ 1e19) into inf / inf, a NaN that would draw the brightest pixels
    // black.
    if x >= 1e3 {
        return 1.0;
    }
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// One straight linear channel, already scaled by the exposure, → its sRGB byte.
fn tonemap_channel(lin: f32, tm: ToneMap) -> u8 {
    let v = if tm.filmic { aces(lin) } else { lin.clamp(0.0, 1.0) };
    // Only NaN is left (a NaN input): +inf saturated above, in either curve.
    let v = if v.is_nan() { 0.0 } else { v };
    (linear_to_srgb(v) * 255.0 + 0.5) as u8
}

/// Premultiplied linear RGBA → straight-alpha sRGB RGBA8 (rows of pixels in parallel; an
/// uncovered pixel's colour is the curve at 0, computed once).
pub fn tonemap_rgba8(img: &Image, tm: ToneMap, out: &mut Vec<u8>) {
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    let k = 2f32.powf(tm.exposure);
    let empty = tonemap_channel(0.0, tm);
    out.clear();
    out.resize(img.rgba.len() * 4, 0);
    out.par_chunks_mut(4 * CHUNK).zip(img.rgba.par_chunks(CHUNK)).for_each(|(o, px)| {
        for (q, p) in o.chunks_exact_mut(4).zip(px) {
            let a = p[3].clamp(0.0, 1.0);
            if a > 1e-6 {
                for c in 0..3 {
                    q[c] = tonemap_channel((p[c] / a).max(0.0) * k, tm);
                }
            } else {
                q[..3].fill(empty);
            }
            q[3] = (a * 255.0 + 0.5) as u8;
        }
    });
}

/// Linear texel colours (a surface's radiance, as the march reads them) → sRGB RGBA8 through
/// the same tone map as [`tonemap_rgba8`], alpha 255 where `covered` and 0 elsewhere.
pub fn tonemap_texels_rgba8(colour: &[[f32; 3]], covered: &[bool], tm: ToneMap, out: &mut Vec<u8>) {
    let k = 2f32.powf(tm.exposure);
    out.clear();
    out.reserve(colour.len() * 4);
    for (c, &on) in colour.iter().zip(covered) {
        for v in c {
            out.push(tonemap_channel(v.max(0.0) * k, tm));
        }
        out.push(if on { 255 } else { 0 });
    }
}

pub fn encode_png_rgba8(width: usize, height: usize, rgba: &[u8]) -> Result<Vec<u8>, EncodeError> {
    use image::ImageEncoder;
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf)
        .write_image(rgba, width as u32, height as u32, image::ExtendedColorType::Rgba8)
        .map_err(|e| EncodeError::codec("png", e))?;
    Ok(buf)
}

pub fn write_png(path: &Path, img: &Image, tm: ToneMap) -> Result<(), EncodeError> {
    let mut px = Vec::new();
    tonemap_rgba8(img, tm, &mut px);
    let bytes = encode_png_rgba8(img.width, img.height, &px)?;
    write_atomic(path, &bytes).map_err(EncodeError::io(path))
}

/// Depth as a 16-bit greyscale PNG in millimetres (0 = no surface; saturates at 65.535 m).
pub fn write_depth_png(path: &Path, img: &Image) -> Result<(), EncodeError> {
    use image::ImageEncoder;
    let mut px = Vec::with_capacity(img.depth.len() * 2);
    for d in &img.depth {
        let mm = if d.is_finite() && *d > 0.0 { (d * 1000.0).round().clamp(1.0, 65535.0) as u16 } else { 0 };
        // `image` takes 16-bit samples in native byte order (it writes PNG's big-endian).
        px.extend_from_slice(&mm.to_ne_bytes());
    }
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf)
        .write_image(&px, img.width as u32, img.height as u32, image::ExtendedColorType::L16)
        .map_err(|e| EncodeError::codec("png", e))?;
    write_atomic(path, &buf).map_err(EncodeError::io(path))
}

/// Linear premultiplied RGBA as a float EXR (EXR's own convention is premultiplied).
pub fn write_exr(path: &Path, img: &Image) -> Result<(), EncodeError> {
    let w = img.width;
    write_atomic_with(path, |tmp| {
        exr::prelude::write_rgba_file(tmp, img.width, img.height, |x, y| {
            let p = img.rgba[y * w + x];
            (p[0], p[1], p[2], p[3])
        })
        .map_err(|e| EncodeError::codec("exr", e))
    })
    .map_err(|e| match e {
        EncodeError::Codec { .. } => EncodeError::File { path: path.to_path_buf(), source: Box::new(e) },
        e => e,
    })
}

/// Size of the first layer of an EXR held in memory, read from its header alone (nothing is
/// allocated for pixels), refusing deep data.
pub fn exr_size(bytes: &[u8]) -> Result<(usize, usize), EncodeError> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| EncodeError::codec("exr", e))?;
    let h = meta.headers.first().ok_or_else(|| EncodeError::codec("exr", "no image layer"))?;
    if h.deep {
        return Err(EncodeError::codec("exr", "deep data is not supported"));
    }
    Ok((h.layer_size.width(), h.layer_size.height()))
}

/// Decode the first RGBA layer of an EXR (alpha 1 where the file has none): (width, pixels).
/// Check `exr_size` first: this allocates the whole image.
pub fn decode_exr_rgba(bytes: &[u8]) -> Result<(usize, Vec<[f32; 4]>), EncodeError> {
    use exr::prelude::*;
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |res, _| (res.width(), vec![[0.0f32; 4]; res.width() * res.height()]),
            |px: &mut (usize, Vec<[f32; 4]>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
                px.1[pos.y() * px.0 + pos.x()] = [r, g, b, a];
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| EncodeError::codec("exr", e))?;
    Ok(img.layer_data.channel_data.pixels)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The depth PNG read back by a PNG decoder holds millimetres (0 where nothing was hit).
    #[test]
    fn depth_png_reads_back_as_millimetres() {
        let mut img = Image::default();
        img.resize(3, 1);
        img.depth = vec![0.4567, f32::INFINITY, 1.2345];
        let dir = std::env::temp_dir().join(format!("relit-depth-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("d.png");
        write_depth_png(&path, &img).unwrap();
        let back = image::open(&path).unwrap().into_luma16();
        assert_eq!(back.as_raw(), &vec![457u16, 0, 1235]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
