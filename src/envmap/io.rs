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
    #[error("envmap {path}: decoding it needs {need} bytes for {what}, more than the decode budget of {budget} bytes (a smaller map, or a larger budget: `relit serve --decode-budget-mib`)")]
    Budget { path: PathBuf, what: &'static str, need: usize, budget: usize },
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
            EnvmapError::Budget { .. } => "budget",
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

/// Rows converted at a time when an image decoder's buffer is turned into linear RGB.
const STRIP_ROWS: usize = 64;

/// Bytes a kept map of `w`×`h` needs while it is built (f64 sums) and once done (f32 RGB).
/// The EXR part `first_valid_layer` picks: the first flat one with R, G and B.
fn rgb_part<'m>(meta: &'m exr::meta::MetaData, path: &Path) -> Result<&'m exr::meta::header::Header, EnvmapError> {
    let has = |h: &exr::meta::header::Header, c: &str| h.channels.list.iter().any(|ch| ch.name.eq(c));
    meta.headers
        .iter()
        .find(|h| !h.deep && has(h, "R") && has(h, "G") && has(h, "B"))
        .ok_or_else(|| EnvmapError::Decode { path: path.into(), msg: "no flat part with R, G and B channels".into() })
}

fn kept_bytes(w: usize, h: usize) -> usize {
    w * h * (24 + 12)
}

/// What one envmap decode may allocate and what it keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Most bytes one decode may hold at once: the decoder's own pixel buffer (its native
    /// channels and depth, from the header) plus the map being kept. Checked before any
    /// pixel is allocated.
    pub budget_bytes: usize,
    /// Keep at most this many texels across (and half as many down): a larger input is
    /// area-averaged down while it is read. `None` keeps the input's resolution.
    pub max_kept_width: Option<usize>,
}

impl DecodeLimits {
    /// Local files named on the command line: the owner's own, kept at full resolution
    /// (a 16384×8192 map is 1.5 GiB kept), budget 6 GiB.
    pub const FILES: DecodeLimits = DecodeLimits { budget_bytes: 6 << 30, max_kept_width: None };
    /// Kept width of an uploaded map: 1024×512 holds every light grid the service accepts
    /// (up to 64×128, each cell an exact block of texels) and 0.35° texels for the path
    /// tracer, in 6 MiB.
    pub const UPLOAD_KEPT_WIDTH: usize = 1024;

    /// Uploads to the service: `budget_bytes` per decode, kept at most 1024×512.
    pub fn upload(budget_bytes: usize) -> DecodeLimits {
        DecodeLimits { budget_bytes, max_kept_width: Some(Self::UPLOAD_KEPT_WIDTH) }
    }

    /// The kept size of a `w`×`h` input (lat-long, checked).
    pub fn kept_size(&self, w: usize, h: usize) -> (usize, usize) {
        match self.max_kept_width {
            Some(m) if w > m => (m.max(2), (m / 2).max(1)),
            _ => (w, h),
        }
    }

    fn check(&self, path: &Path, need: usize, what: &'static str) -> Result<(), EnvmapError> {
        if need > self.budget_bytes {
            return Err(EnvmapError::Budget { path: path.into(), what, need, budget: self.budget_bytes });
        }
        Ok(())
    }
}

/// The kept map, built while the input's texels arrive (in any order): each input texel adds
/// to the one or two kept columns and rows it overlaps, weighted by the overlap (area
/// averaging; the identity, exactly, when the sizes match). Negative and non-finite values
/// are repaired and counted, and the first texel (in row-major order) above
/// [`MAX_RADIANCE`] is remembered, before averaging.
struct Shrink {
    src_w: usize,
    src_h: usize,
    w: usize,
    h: usize,
    acc: Vec<[f64; 3]>,
    /// Each input column's kept columns and weights (computed once).
    cols: Vec<[(usize, f64); 2]>,
    report: LoadReport,
    too_bright: Option<(usize, usize, f32)>,
}

impl Shrink {
    fn new(src_w: usize, src_h: usize, w: usize, h: usize) -> Shrink {
        let cols = (0..src_w).map(|x| Shrink::spans(x, src_w, w)).collect();
        Shrink { src_w, src_h, w, h, acc: vec![[0.0; 3]; w * h], cols, report: LoadReport::default(), too_bright: None }
    }

    /// The kept cells input index `i` of `n` falls into, out of `m`, with their weights
    /// (the second weight 0 where it falls into one).
    #[inline]
    fn spans(i: usize, n: usize, m: usize) -> [(usize, f64); 2] {
        if n == m {
            return [(i, 1.0), (i, 0.0)];
        }
        // Input texel i covers [i, i + 1) · m / n in kept units.
        let s = m as f64 / n as f64;
        let (a, b) = (i as f64 * s, (i + 1) as f64 * s);
        let j = (a.floor() as usize).min(m - 1);
        let edge = (j + 1) as f64;
        if b <= edge || j + 1 == m {
            [(j, b - a), (j, 0.0)]
        } else {
            [(j, edge - a), (j + 1, b - edge)]
        }
    }

    /// Repair one value in place (counted) and remember it if it is too bright.
    #[inline]
    fn repair(&mut self, row: usize, col: usize, t: &mut [f32; 3]) {
        for c in t.iter_mut() {
            if !c.is_finite() {
                *c = 0.0;
                self.report.non_finite += 1;
            } else if *c < 0.0 {
                *c = 0.0;
                self.report.clamped_negative += 1;
            } else if *c > MAX_RADIANCE && self.too_bright.is_none_or(|(r, k, _)| (row, col) < (r, k)) {
                self.too_bright = Some((row, col, *c));
            }
        }
    }

    /// One input texel, in any order.
    #[inline]
    fn add(&mut self, row: usize, col: usize, mut t: [f32; 3]) {
        if row >= self.src_h || col >= self.src_w {
            return;
        }
        self.repair(row, col, &mut t);
        let xs = self.cols[col];
        for (y, wy) in Shrink::spans(row, self.src_h, self.h) {
            if wy == 0.0 {
                continue;
            }
            for (x, wx) in xs {
                if wx == 0.0 {
                    continue;
                }
                let a = &mut self.acc[y * self.w + x];
                let k = wx * wy;
                for c in 0..3 {
                    a[c] += k * t[c] as f64;
                }
            }
        }
    }

    /// A whole input row, left to right (at most the input's width is read): averaged
    /// across into a row of kept width first, then added to the one or two kept rows it
    /// overlaps.
    fn add_row(&mut self, row: usize, texels: impl Iterator<Item = [f32; 3]>, across: &mut Vec<[f64; 3]>) {
        if row >= self.src_h {
            return;
        }
        across.clear();
        across.resize(self.w, [0.0; 3]);
        for (col, mut t) in texels.enumerate().take(self.src_w) {
            if t.iter().any(|c| !(c.is_finite() && (0.0..=MAX_RADIANCE).contains(c))) {
                self.repair(row, col, &mut t);
            }
            let [(x0, w0), (x1, w1)] = self.cols[col];
            let a = &mut across[x0];
            a[0] += w0 * t[0] as f64;
            a[1] += w0 * t[1] as f64;
            a[2] += w0 * t[2] as f64;
            if w1 != 0.0 {
                let a = &mut across[x1];
                a[0] += w1 * t[0] as f64;
                a[1] += w1 * t[1] as f64;
                a[2] += w1 * t[2] as f64;
            }
        }
        for (y, wy) in Shrink::spans(row, self.src_h, self.h) {
            if wy == 0.0 {
                continue;
            }
            for (a, r) in self.acc[y * self.w..(y + 1) * self.w].iter_mut().zip(across.iter()) {
                a[0] += wy * r[0];
                a[1] += wy * r[1];
                a[2] += wy * r[2];
            }
        }
    }

    fn finish(self, name: &str) -> Result<(Envmap, LoadReport), EnvmapError> {
        if let Some((row, col, value)) = self.too_bright {
            return Err(EnvmapError::Radiance { name: name.into(), row, col, value });
        }
        let data = self.acc.iter().map(|a| a.map(|c| c as f32)).collect();
        Ok((Envmap { width: self.w, height: self.h, data }, self.report))
    }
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

    /// Load by extension (.exr, .hdr, .png, .jpg, .jpeg) at the file's resolution, within
    /// [`DecodeLimits::FILES`].
    pub fn load(path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        Envmap::load_within(path, &DecodeLimits::FILES)
    }

    /// Load by extension within `limits`.
    pub fn load_within(path: &Path, limits: &DecodeLimits) -> Result<(Envmap, LoadReport), EnvmapError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let bytes = std::fs::read(path).map_err(|source| EnvmapError::Io { path: path.into(), source })?;
        match ext.as_str() {
            "exr" => Envmap::from_exr_bytes_within(&bytes, path, limits),
            "hdr" | "png" | "jpg" | "jpeg" => Envmap::from_image_bytes_within(&bytes, path, limits),
            _ => Err(EnvmapError::Format { path: path.into() }),
        }
    }

    /// The texels the decode of `bytes` (an upload in `format`: exr, hdr, png or jpg) will
    /// read, from its header alone: the part an EXR decode picks, the whole image otherwise.
    /// What a decode costs in time grows with this (the service rates uploads by it).
    pub fn header_texels(bytes: &[u8], format: &str, path: &Path) -> Result<usize, EnvmapError> {
        let dec = |msg: String| EnvmapError::Decode { path: path.into(), msg };
        let (w, h) = if format == "exr" {
            let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
                .map_err(|e| dec(e.to_string()))?;
            let part = rgb_part(&meta, path)?;
            (part.layer_size.width(), part.layer_size.height())
        } else {
            let (w, h) = image::ImageReader::new(std::io::Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|source| EnvmapError::Io { path: path.into(), source })?
                .into_dimensions()
                .map_err(|e| dec(e.to_string()))?;
            (w as usize, h as usize)
        };
        check_size(path, w, h)?;
        Ok(w * h)
    }

    /// Decode an EXR held in memory (`path` only names it in errors), within
    /// [`DecodeLimits::FILES`].
    pub fn from_exr_bytes(bytes: &[u8], path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        Envmap::from_exr_bytes_within(bytes, path, &DecodeLimits::FILES)
    }

    /// Decode the first RGB(A) part of an EXR within `limits`. The part that will be decoded
    /// is found and sized from the headers first; its pixels go straight into the kept map
    /// (area-averaged while they are read), so no full-resolution buffer is ever allocated.
    pub fn from_exr_bytes_within(
        bytes: &[u8],
        path: &Path,
        limits: &DecodeLimits,
    ) -> Result<(Envmap, LoadReport), EnvmapError> {
        use exr::prelude::*;
        let dec = |msg: String| EnvmapError::Decode { path: path.into(), msg };
        let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
            .map_err(|e| dec(e.to_string()))?;
        let part = rgb_part(&meta, path)?;
        let (w, h) = (part.layer_size.width(), part.layer_size.height());
        check_size(path, w, h)?;
        let (kw, kh) = limits.kept_size(w, h);
        limits.check(path, kept_bytes(kw, kh), "the kept map")?;
        let img = read()
            .no_deep_data()
            .largest_resolution_level()
            .rgba_channels(
                |res, _| Shrink::new(res.width(), res.height(), kw, kh),
                |s: &mut Shrink, pos, (r, g, b, _a): (f32, f32, f32, f32)| s.add(pos.y(), pos.x(), [r, g, b]),
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .map_err(|e| dec(e.to_string()))?;
        let shrink = img.layer_data.channel_data.pixels;
        if (shrink.src_w, shrink.src_h) != (w, h) {
            return Err(dec(format!("the decoded part is {}×{}, its header said {w}×{h}", shrink.src_w, shrink.src_h)));
        }
        shrink.finish(&path.display().to_string())
    }

    /// Decode Radiance HDR (linear) or PNG/JPEG (sRGB, converted to linear), within
    /// [`DecodeLimits::FILES`].
    pub fn from_image_bytes(bytes: &[u8], path: &Path) -> Result<(Envmap, LoadReport), EnvmapError> {
        Envmap::from_image_bytes_within(bytes, path, &DecodeLimits::FILES)
    }

    /// Decode Radiance HDR, PNG or JPEG within `limits`: the decoder's buffer (its own
    /// channels and depth, read from the header) plus the kept map must fit the budget, and
    /// pixels are converted a strip of rows at a time (no full-size channel expansion).
    pub fn from_image_bytes_within(
        bytes: &[u8],
        path: &Path,
        limits: &DecodeLimits,
    ) -> Result<(Envmap, LoadReport), EnvmapError> {
        use image::ImageDecoder;
        let dec = |e: image::ImageError| EnvmapError::Decode { path: path.into(), msg: e.to_string() };
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|source| EnvmapError::Io { path: path.into(), source })?;
        let mut il = image::Limits::default();
        il.max_image_width = Some(MAX_WIDTH as u32);
        il.max_image_height = Some(MAX_HEIGHT as u32);
        il.max_alloc = Some(limits.budget_bytes as u64);
        reader.limits(il);
        let linear_input = reader.format() == Some(image::ImageFormat::Hdr);
        let decoder = reader.into_decoder().map_err(dec)?;
        let (w, h) = decoder.dimensions();
        let (w, h) = (w as usize, h as usize);
        check_size(path, w, h)?;
        let (kw, kh) = limits.kept_size(w, h);
        let strip = STRIP_ROWS.min(h) * w * 12;
        let need = (decoder.total_bytes() as usize).saturating_add(strip).saturating_add(kept_bytes(kw, kh));
        limits.check(path, need, "the decoder's buffer and the kept map")?;
        let img = image::DynamicImage::from_decoder(decoder).map_err(dec)?;
        if (img.width() as usize, img.height() as usize) != (w, h) {
            return Err(EnvmapError::Decode {
                path: path.into(),
                msg: format!("decoded {}×{}, the header said {w}×{h}", img.width(), img.height()),
            });
        }
        let mut shrink = Shrink::new(w, h, kw, kh);
        // Texels are read from the decoder's own buffer: grey is drawn as equal RGB and alpha
        // is dropped (as a conversion to RGB does); sRGB → linear through a table of every
        // 8- or 16-bit code (the same values as converting each texel at 16 bits).
        let lut16: Vec<f32> = if linear_input {
            Vec::new()
        } else {
            (0..=65535u32).map(|c| srgb_to_linear(c as f32 / 65535.0)).collect()
        };
        let lut8: Vec<f32> = if linear_input { Vec::new() } else { (0..=255usize).map(|c| lut16[c * 257]).collect() };
        let mut across = Vec::new();
        let grey_or_rgb = |p: &[f32], n: usize| if n < 3 { [p[0]; 3] } else { [p[0], p[1], p[2]] };
        use image::DynamicImage as D;
        match &img {
            D::ImageLuma8(_) | D::ImageLumaA8(_) | D::ImageRgb8(_) | D::ImageRgba8(_) if !linear_input => {
                let n = img.color().channel_count() as usize;
                for (y, r) in img.as_bytes().chunks_exact(w * n).enumerate() {
                    let t = r.chunks_exact(n).map(|p| {
                        let g = |i: usize| lut8[p[i] as usize];
                        if n < 3 {
                            [g(0); 3]
                        } else {
                            [g(0), g(1), g(2)]
                        }
                    });
                    shrink.add_row(y, t, &mut across);
                }
            }
            D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_) if !linear_input => {
                let n = img.color().channel_count() as usize;
                let raw: &[u16] = match &img {
                    D::ImageLuma16(b) => b.as_raw(),
                    D::ImageLumaA16(b) => b.as_raw(),
                    D::ImageRgb16(b) => b.as_raw(),
                    D::ImageRgba16(b) => b.as_raw(),
                    _ => unreachable!("matched above"),
                };
                for (y, r) in raw.chunks_exact(w * n).enumerate() {
                    let t = r.chunks_exact(n).map(|p| {
                        let g = |i: usize| lut16[p[i] as usize];
                        if n < 3 {
                            [g(0); 3]
                        } else {
                            [g(0), g(1), g(2)]
                        }
                    });
                    shrink.add_row(y, t, &mut across);
                }
            }
            D::ImageRgb32F(b) if linear_input => {
                for (y, r) in b.as_raw().chunks_exact(w * 3).enumerate() {
                    shrink.add_row(y, r.chunks_exact(3).map(|p| grey_or_rgb(p, 3)), &mut across);
                }
            }
            D::ImageRgba32F(b) if linear_input => {
                for (y, r) in b.as_raw().chunks_exact(w * 4).enumerate() {
                    shrink.add_row(y, r.chunks_exact(4).map(|p| grey_or_rgb(p, 4)), &mut across);
                }
            }
            // Anything else (a float PNG, should a decoder make one): a strip at a time.
            _ => {
                for y0 in (0..h).step_by(STRIP_ROWS) {
                    let part = img.crop_imm(0, y0 as u32, w as u32, STRIP_ROWS.min(h - y0) as u32);
                    if linear_input {
                        for (dy, r) in part.to_rgb32f().rows().enumerate() {
                            shrink.add_row(y0 + dy, r.map(|p| p.0), &mut across);
                        }
                    } else {
                        for (dy, r) in part.to_rgb16().rows().enumerate() {
                            shrink.add_row(y0 + dy, r.map(|p| p.0.map(|c| lut16[c as usize])), &mut across);
                        }
                    }
                }
            }
        }
        shrink.finish(&path.display().to_string())
    }

    /// Write as an RGB float EXR, atomically (temp file + rename).
    pub fn write_exr(&self, path: &Path) -> Result<(), EnvmapError> {
        let w = self.width;
        let failed = |msg: String| EnvmapError::Write { path: path.into(), msg };
        crate::files::write_atomic_with(
            path,
            |tmp| {
                exr::prelude::write_rgb_file(tmp, self.width, self.height, |x, y| {
                    let p = self.data[y * w + x];
                    (p[0], p[1], p[2])
                })
                .map_err(|e| failed(format!("exr: {e}")))
            },
            |e| failed(e.to_string()),
        )
    }
}
