//! Envmap files: EXR (every standard compression via `exr`, including lossy DWAA/DWAB),
//! Radiance `.hdr`, PNG/JPEG (sRGB → linear); EXR output. Headers are checked before any
//! pixel is allocated, so a hostile file cannot make us allocate gigabytes.

use super::Envmap;
use crate::math::srgb_to_linear;
use std::path::{Path, PathBuf};

/// Largest accepted envmap: 16384×8192 texels.
pub const MAX_WIDTH: usize = 16384;
pub const MAX_HEIGHT: usize = 8192;

#[derive(Debug, thiserror::Error)]
pub enum EnvmapError {
    #[error("cannot read envmap {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("envmap {path}: {msg}")]
    Decode { path: PathBuf, msg: String },
    #[error("envmap {path}: `{field}` must be in 1..={max}, got {value}")]
    Size { path: PathBuf, field: &'static str, max: usize, value: usize },
    #[error("envmap {path}: must be lat-long (width = 2 × height), got {width}×{height}")]
    NotLatLong { path: PathBuf, width: usize, height: usize },
    #[error("envmap {path}: unsupported file type (expected .exr, .hdr, .png, .jpg or .jpeg)")]
    Format { path: PathBuf },
    #[error("unknown envmap preset {0:?} (expected uniform, black, sky, studio or random, or a file path)")]
    UnknownPreset(String),
    #[error("envmap preset `{field}` must be {bound}, got {value:?}")]
    Param { field: String, bound: &'static str, value: String },
    #[error("cannot write envmap {path}: {msg}")]
    Write { path: PathBuf, msg: String },
    #[error("envmap {name}: texel (row {row}, col {col}) must hold radiance in 0..={MAX_RADIANCE:e}, got {value:e}")]
    Radiance { name: String, row: usize, col: usize, value: f32 },
}

impl EnvmapError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            EnvmapError::Io { .. } => "io",
            EnvmapError::Decode { .. } => "decode",
            EnvmapError::Size { .. } => "size",
            EnvmapError::NotLatLong { .. } => "not_lat_long",
            EnvmapError::Format { .. } => "format",
            EnvmapError::UnknownPreset { .. } => "unknown_preset",
            EnvmapError::Param { .. } => "param",
            EnvmapError::Write { .. } => "write",
            EnvmapError::Radiance { .. } => "radiance",
        }
    }
}

/// The most radiance any envmap input may hold, per texel and channel, in whatever unit the
/// input uses: presets, grids, files and uploads are all held to it (`Envmap::check_radiance`).
/// Real HDR captures stay below ~1e6 even for an unclipped sun. The bound keeps every sum the
/// frame makes in f32 (features over 512 cells and their sub-samples, colours times the
/// energy, the tone map's exposure up to 2^20) at least 10^11 away from overflow, so an
/// accepted envmap's image scales with it; beyond it, an input is refused rather than drawn
/// as infinities or, after the tone map, a black hand.
pub const MAX_RADIANCE: f32 = 1e9;

/// What loading had to repair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// Negative texels clamped to 0 (lossy DWAA/DWAB ringing).
    pub clamped_negative: usize,
    /// NaN or infinite texels set to 0.
    pub non_finite: usize,
}

impl LoadReport {
    pub fn is_clean(&self) -> bool {
        self.clamped_negative == 0 && self.non_finite == 0
    }
}

fn check_size(path: &Path, w: usize, h: usize) -> Result<(), EnvmapError> {
    if w == 0 || w > MAX_WIDTH {
        return Err(EnvmapError::Size { path: path.into(), field: "width", max: MAX_WIDTH, value: w });
    }
    if h == 0 || h > MAX_HEIGHT {
        return Err(EnvmapError::Size { path: path.into(), field: "height", max: MAX_HEIGHT, value: h });
    }
    if w != 2 * h {
        return Err(EnvmapError::NotLatLong { path: path.into(), width: w, height: h });
    }
    Ok(())
}

/// Clamp negatives and non-finite texels to 0 and count them.
fn sanitize(data: &mut [[f32; 3]]) -> LoadReport {
    let mut rep = LoadReport::default();
    for t in data.iter_mut() {
        for c in t.iter_mut() {
            if !c.is_finite() {
                *c = 0.0;
                rep.non_finite += 1;
            } else if *c < 0.0 {
                *c = 0.0;
                rep.clamped_negative += 1;
            }
        }
    }
    rep
}

impl Envmap {
    /// Refuse texels above [`MAX_RADIANCE`] (`name` names the input in the error). Negative
    /// and non-finite texels are repaired on load (`LoadReport`), not here.
    pub fn check_radiance(&self, name: &str) -> Result<(), EnvmapError> {
        match self.data.iter().enumerate().find_map(|(i, t)| t.iter().find(|v| **v > MAX_RADIANCE).map(|v| (i, *v))) {
            None => Ok(()),
            Some((i, value)) => Err(EnvmapError::Radiance {
                name: name.into(),
                row: i / self.width.max(1),
                col: i % self.width.max(1),
                value,
            }),
        }
    }

    /// Load by extension (.exr, .hdr, .png, .jpg, .jpeg).
    pub fn load(path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let bytes = std::fs::read(path).map_err(|source| EnvmapError::Io { path: path.into(), source })?;
        match ext.as_str() {
            "exr" => Envmap::from_exr_bytes(&bytes, path),
            "hdr" | "png" | "jpg" | "jpeg" => Envmap::from_image_bytes(&bytes, path),
            _ => Err(EnvmapError::Format { path: path.into() }),
        }
    }

    /// Decode an EXR held in memory (`path` only names it in errors).
    pub fn from_exr_bytes(bytes: &[u8], path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        let dec = |msg: String| EnvmapError::Decode { path: path.into(), msg };
        let (w, h) = crate::encode::exr_size(bytes).map_err(|e| dec(e.to_string()))?;
        check_size(path, w, h)?;
        let (w, px) = crate::encode::decode_exr_rgba(bytes).map_err(|e| dec(e.to_string()))?;
        let mut data: Vec<[f32; 3]> = px.iter().map(|p| [p[0], p[1], p[2]]).collect();
        let h = data.len() / w.max(1);
        check_size(path, w, h)?;
        let rep = sanitize(&mut data);
        let env = Envmap { width: w, height: h, data };
        env.check_radiance(&path.display().to_string())?;
        Ok((env, rep))
    }

    /// Decode Radiance HDR (linear) or PNG/JPEG (sRGB, converted to linear).
    pub fn from_image_bytes(bytes: &[u8], path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        let dec = |e: image::ImageError| EnvmapError::Decode { path: path.into(), msg: e.to_string() };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|source| EnvmapError::Io { path: path.into(), source })?;
        let (w, h) = reader.into_dimensions().map_err(dec)?;
        check_size(path, w as usize, h as usize)?;
        reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|source| EnvmapError::Io { path: path.into(), source })?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_WIDTH as u32);
        limits.max_image_height = Some(MAX_HEIGHT as u32);
        reader.limits(limits);
        let linear_input = reader.format() == Some(image::ImageFormat::Hdr);
        let img = reader.decode().map_err(dec)?;
        let (w, h) = (img.width() as usize, img.height() as usize);
        let mut data: Vec<[f32; 3]> = if linear_input {
            img.to_rgb32f().pixels().map(|p| p.0).collect()
        } else {
            img.to_rgb16().pixels().map(|p| p.0.map(|c| srgb_to_linear(c as f32 / 65535.0))).collect()
        };
        let rep = sanitize(&mut data);
        let env = Envmap { width: w, height: h, data };
        env.check_radiance(&path.display().to_string())?;
        Ok((env, rep))
    }

    /// Write as an RGB float EXR, atomically (temp file + rename).
    pub fn write_exr(&self, path: &Path) -> Result<(), EnvmapError> {
        let w = self.width;
        crate::encode::write_atomic_with(path, |tmp| {
            exr::prelude::write_rgb_file(tmp, self.width, self.height, |x, y| {
                let p = self.data[y * w + x];
                (p[0], p[1], p[2])
            })
            .map_err(|e| crate::encode::EncodeError::Codec { format: "exr", msg: e.to_string() })
        })
        .map_err(|e| EnvmapError::Write { path: path.into(), msg: e.to_string() })
    }
}
