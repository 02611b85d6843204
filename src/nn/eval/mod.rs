//! `relit eval`: Table 2 of the paper on held-out poses × held-out envmaps, for right, left
//! and both hands, each method against the teacher (the paper's protocol) and against the
//! reference renderer's ground truth (which the paper never had); plus Figure-7-style grids.
//!
//! Metrics are on hand pixels (against the teacher: the march's alpha > ½; against the ground
//! truth: pixels both the ground truth and the march cover by more than ½, so silhouette
//! differences of the MVP geometry, shared by every method, are reported apart as the
//! silhouette IoU), on premultiplied linear RGB scaled
//! so the reference's 99th-percentile hand pixel is 1 (envmaps differ by orders of magnitude
//! in brightness; this keeps every image's error on one scale). MSE is reported ×10³, PSNR
//! against a peak of 1, SSIM on luminance with 7×7 box windows centred on hand pixels.

pub mod silhouette;

use super::geom::{FrameGeom, Geoms, LinearView};
use super::student::{inputs, Student, Variant};
use super::teacher::Teacher;
use crate::capture::format::{Capture, Lit};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::frame::tier::physics_colour_f0;
use crate::frame::{physics_colour, HandTier, Knobs, Prepared, Renderer, Timings, VisMode};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    pub mse: f64,
    pub psnr: f64,
    pub ssim: f64,
}

/// Compare `img` with `reference` (premultiplied RGB) on the pixels of `mask`.
pub fn metrics(img: &[[f32; 3]], reference: &[[f32; 3]], mask: &[bool], w: usize, h: usize) -> Option<Metrics> {
    let mut vals: Vec<f32> = (0..w * h).filter(|&p| mask[p]).flat_map(|p| reference[p]).collect();
    if vals.is_empty() {
        return None;
    }
    let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
    let peak = *vals.select_nth_unstable_by(k, f32::total_cmp).1;
    let scale = if peak > 0.0 { 1.0 / peak } else { 1.0 };
    let (mut se, mut cnt) = (0.0f64, 0usize);
    for p in 0..w * h {
        if mask[p] {
            for c in 0..3 {
                let d = ((img[p][c] - reference[p][c]) * scale) as f64;
                se += d * d;
            }
            cnt += 3;
        }
    }
    let mse = se / cnt as f64;
    let lum = |v: &[f32; 3]| (0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]) * scale;
    let a: Vec<f32> = img.iter().map(lum).collect();
    let b: Vec<f32> = reference.iter().map(lum).collect();
    let (c1, c2) = (0.01f64 * 0.01, 0.03f64 * 0.03);
    let (mut ssim, mut nw) = (0.0f64, 0usize);
    for y in 3..h.saturating_sub(3) {
        for x in 3..w.saturating_sub(3) {
            if !mask[y * w + x] {
                continue;
            }
            let (mut sa, mut sb, mut saa, mut sbb, mut sab) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
            for dy in 0..7 {
                for dx in 0..7 {
                    let q = (y + dy - 3) * w + x + dx - 3;
                    let (u, v) = (a[q] as f64, b[q] as f64);
                    sa += u;
                    sb += v;
                    saa += u * u;
                    sbb += v * v;
                    sab += u * v;
                }
            }
            let n = 49.0;
            let (ma, mb) = (sa / n, sb / n);
            let (va, vb, cov) = (saa / n - ma * ma, sbb / n - mb * mb, sab / n - ma * mb);
            ssim += ((2.0 * ma * mb + c1) * (2.0 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            nw += 1;
        }
    }
    Some(Metrics { mse, psnr: -10.0 * mse.max(1e-12).log10(), ssim: if nw > 0 { ssim / nw as f64 } else { 1.0 } })
}

/// Where an image's error against the ground truth sits (on the same scale as [`metrics`]:
/// the reference's 99th-percentile hand pixel is 1). Pixels are the union of the march's and
/// the ground truth's silhouettes, so coverage the geometry misses or adds counts as error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Breakdown {
    /// Mean squared error per channel over the silhouette band (pixels where the two masks
    /// disagree or within 2 px of either boundary) and over the rest of the union.
    pub mse_band: f64,
    pub mse_interior: f64,
    /// Share of the union's squared error in the band, and the band's share of its pixels.
    pub band_share: f64,
    pub band_pixels: f64,
    /// Best per-channel gain g (least squares of g · image against the ground truth, over
    /// pixels both cover) and the interior MSE left after applying it.
    pub gain: [f64; 3],
    pub mse_interior_after_gain: f64,
    /// Share of the union's squared error in its 0.1 % worst pixels (outliers, e.g. a firefly
    /// in the reference).
    pub outlier_share: f64,
    /// The image's light in the band over the truth's (sums of grey radiance over the band's
    /// pixels): near 1 with a large band MSE, the rim's light is there but misplaced (the
    /// silhouettes differ by a pixel); well under 1, the method misses light the truth has
    /// at the rim (a grazing highlight, light through thin skin).
    pub band_light: f64,
}

/// Split the error of `img` against `reference` (premultiplied RGB) by region and by gain;
/// None when neither mask covers a pixel.
pub fn breakdown(
    img: &[[f32; 3]],
    reference: &[[f32; 3]],
    march: &[bool],
    truth: &[bool],
    w: usize,
    h: usize,
) -> Option<Breakdown> {
    let union: Vec<bool> = march.iter().zip(truth).map(|(a, b)| *a || *b).collect();
    let both: Vec<bool> = march.iter().zip(truth).map(|(a, b)| *a && *b).collect();
    let mut vals: Vec<f32> = (0..w * h).filter(|&p| truth[p]).flat_map(|p| reference[p]).collect();
    if vals.is_empty() || !union.iter().any(|u| *u) {
        return None;
    }
    let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
    let peak = *vals.select_nth_unstable_by(k, f32::total_cmp).1;
    let s = if peak > 0.0 { 1.0 / peak as f64 } else { 1.0 };
    let band = silhouette::band(march, truth, w, h, 2);
    // Gain per channel over pixels both cover.
    let mut gain = [1.0f64; 3];
    for (c, g) in gain.iter_mut().enumerate() {
        let (mut xy, mut xx) = (0.0f64, 0.0f64);
        for p in 0..w * h {
            if both[p] {
                let (x, y) = (img[p][c] as f64, reference[p][c] as f64);
                xy += x * y;
                xx += x * x;
            }
        }
        if xx > 0.0 {
            *g = xy / xx;
        }
    }
    let (mut se_b, mut n_b, mut se_i, mut n_i, mut se_ig) = (0.0f64, 0usize, 0.0f64, 0usize, 0.0f64);
    let (mut light_img, mut light_ref) = (0.0f64, 0.0f64);
    let mut per_pixel = Vec::new();
    for p in 0..w * h {
        if !union[p] {
            continue;
        }
        let mut e = 0.0f64;
        let mut eg = 0.0f64;
        for c in 0..3 {
            let d = (img[p][c] as f64 - reference[p][c] as f64) * s;
            e += d * d;
            let dg = (gain[c] * img[p][c] as f64 - reference[p][c] as f64) * s;
            eg += dg * dg;
        }
        per_pixel.push(e);
        if band[p] {
            se_b += e;
            n_b += 3;
            light_img += img[p].iter().map(|&v| v as f64).sum::<f64>();
            light_ref += reference[p].iter().map(|&v| v as f64).sum::<f64>();
        } else {
            se_i += e;
            se_ig += eg;
            n_i += 3;
        }
    }
    let total = se_b + se_i;
    per_pixel.sort_by(|a, b| b.total_cmp(a));
    let top = per_pixel.len().div_ceil(1000);
    let outliers: f64 = per_pixel[..top].iter().sum();
    let frac = |a: f64| if total > 0.0 { a / total } else { 0.0 };
    Some(Breakdown {
        mse_band: if n_b > 0 { se_b / n_b as f64 } else { 0.0 },
        mse_interior: if n_i > 0 { se_i / n_i as f64 } else { 0.0 },
        band_share: frac(se_b),
        band_pixels: n_b as f64 / (n_b + n_i) as f64,
        gain,
        mse_interior_after_gain: if n_i > 0 { se_ig / n_i as f64 } else { 0.0 },
        outlier_share: frac(outliers),
        band_light: if light_ref > 0.0 { light_img / light_ref } else { 0.0 },
    })
}

/// Table 2's row for the teacher's physics base alone (no network).
pub const DIRECT: &str = "direct light (the teacher's base)";
/// The `decompose` row: the same physics shadowed by the students' coarse meshes.
pub const DIRECT_MESH: &str = "direct light, coarse-mesh shadows";
/// `decompose` rows: the physics base of students trained on the 12 light planes alone (F0 ×
/// the half-vector blend, [`physics_colour_f0`]), and that base with the reflected view's
/// lobe widths alone (F0, no view cosine): with "physics only" (widths and E(n·v, r)) they
/// split the base's change into its two parts.
pub const PHYSICS_F0: &str = "physics, previous base (F0, half-vector widths)";
pub const PHYSICS_F0_WIDE: &str = "physics, F0, reflected-view widths";

/// The physics colour of one hand with F0 as the specular weight and the reflected view's
/// lobe blend: the tier's base without its view dependence.
fn physics_f0_wide(ht: &HandTier, uv: &[f32], out: &mut [[f32; 3]]) {
    use crate::frame::tier::{physics_texel, texel_light};
    let n = out.len();
    for (k, c) in out.iter_mut().enumerate() {
        let (d, s) = texel_light(uv, n, k);
        *c = physics_texel(ht.albedo[k], d, s, ht.lobe[k], ht.f0);
    }
}

#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Cameras per (pose, envmap), evenly spread over the rig.
    pub cameras: usize,
    /// Teacher light budget for its renders (share of envmap energy).
    pub share: f32,
    pub progress: bool,
    /// Also score the direct-light physics with the students' coarse-mesh shadows
    /// ([`direct_light_mesh_shadows`]): it splits the gap between the students' physics and
    /// the teacher's base into shading and shadowing (slow: a ray per texel and light); and
    /// the students' physics base in its parts ([`PHYSICS_F0`], [`PHYSICS_F0_WIDE`]).
    pub decompose: bool,
    /// Where to write one sheet per image (`CONFIG_fFRAME_cCAMERA.png`): the ground truth,
    /// the teacher, ours and physics only, each on the metric's scale (the truth's
    /// 99th-percentile hand pixel is white), above each one's signed error against the truth
    /// (red brighter, blue darker, full at ±0.5 on that scale) with the silhouette band grey.
    pub images: Option<std::path::PathBuf>,
    /// The `sharp` knob of the students' feature pass (0: none): how many of the brightest
    /// cells are lit per texel ([`crate::features::sharp`]). `None`: each student's own
    /// (`NetSpec::sharp`, what it was trained on), and physics only with ours'.
    pub sharp: Option<usize>,
}

impl EvalOptions {
    /// The sharp lights of `student`'s features in this evaluation.
    pub fn sharp_of(&self, student: &Student) -> usize {
        self.sharp.unwrap_or(student.spec.sharp)
    }

    /// The sharp lights of physics only (and of the physics base's parts): the override, or
    /// the features ours is fed (none without ours).
    pub fn physics_sharp(&self, students: &[Student]) -> usize {
        self.sharp.unwrap_or_else(|| students.iter().find(|s| s.variant == Variant::Ours).map_or(0, |s| s.spec.sharp))
    }
}

/// The direct-light physics of every scene hand's texels under `lights` (the path tracer's
/// skin BRDF per texel, [`reflect_cos`](crate::subject::material::reflect_cos)), shadowed by
/// the coarse meshes the students' visibility traces (one ray per texel and light, from the
/// texel's surface point offset as the visibility stage offsets vertices) rather than by the
/// primitives' opacity as the teacher's base is. Per unit irradiance of the lights, hands laid
/// end to end.
pub fn direct_light_mesh_shadows(
    prepared: &Prepared,
    fg: &FrameGeom,
    lights: &[super::inputs::Light],
    eye: glam::Vec3A,
) -> Vec<[f32; 3]> {
    use crate::features::visibility::SceneBvh;
    use rayon::prelude::*;
    let meshes: Vec<_> = fg.hands.iter().zip(&fg.posed).map(|(&i, p)| (&prepared.subject.hands[i].coarse, p)).collect();
    let bvh = SceneBvh::build(&meshes);
    let mut out = Vec::new();
    for (k, fr) in fg.frames.iter().enumerate() {
        let eps = prepared.hands[fg.hands[k]].eps;
        let colour: Vec<[f32; 3]> = (0..fr.pos.len())
            .into_par_iter()
            .map(|i| {
                let mut c = [0.0f32; 3];
                if !fr.ok[i] {
                    return c;
                }
                let v = (eye - fr.pos[i]).normalize_or_zero();
                for light in lights {
                    let (l, e) = light.at(fr.pos[i]);
                    let f = light.reflect(fr.pos[i], fr.nrm[i], v, fr.albedo[i], fr.roughness[i], fr.f0);
                    if f != [0.0; 3] && bvh.escapes(fr.pos[i] + fr.nrm[i] * eps, l) {
                        for ch in 0..3 {
                            c[ch] += f[ch] * e[ch];
                        }
                    }
                }
                c
            })
            .collect();
        out.extend(colour);
    }
    out
}

/// Mean metrics per (config, method, reference).
#[derive(Default, Debug)]
pub struct Table {
    /// (config, method, "teacher" | "gt") → (sum, count)
    pub cells: BTreeMap<(String, String, String), (Metrics, usize)>,
    pub configs: Vec<String>,
    pub methods: Vec<String>,
    pub images: usize,
    pub teacher_lights: (usize, usize),
    /// Per config: (Σ silhouette IoU of the march against the ground truth, images).
    pub iou: BTreeMap<String, (f64, usize)>,
    /// (config, method) → (Σ error breakdown against the ground truth, images).
    pub breakdowns: BTreeMap<(String, String), (Breakdown, usize)>,
    /// Every image's scores, in the order they were taken (`per_image.csv`): the means above
    /// hide which envmap or pose an error comes from.
    pub per_image: Vec<ImageRow>,
}

/// One method's scores on one ground-truth image.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageRow {
    pub config: String,
    pub frame: usize,
    pub camera: usize,
    /// The capture's envmap spec (a preset string or a file path).
    pub envmap: String,
    pub method: String,
    /// Against the ground truth on the pixels both masks cover (Table 2's metric).
    pub mse_gt: f64,
    /// Against the teacher on the march's pixels; None for the teacher itself.
    pub mse_teacher: Option<f64>,
    /// The breakdown's band and interior MSE against the ground truth.
    pub mse_band: f64,
    pub mse_interior: f64,
    /// The breakdown's band light against the truth's ([`Breakdown::band_light`]).
    pub band_light: f64,
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Table {
    fn add(&mut self, config: &str, method: &str, against: &str, m: Metrics) {
        let e = self.cells.entry((config.into(), method.into(), against.into())).or_default();
        e.0.mse += m.mse;
        e.0.psnr += m.psnr;
        e.0.ssim += m.ssim;
        e.1 += 1;
        if !self.methods.iter().any(|x| x == method) {
            self.methods.push(method.into());
        }
    }
    pub fn mean(&self, config: &str, method: &str, against: &str) -> Option<Metrics> {
        self.cells.get(&(config.into(), method.into(), against.into())).map(|(s, n)| {
            let n = *n as f64;
            Metrics { mse: s.mse / n, psnr: s.psnr / n, ssim: s.ssim / n }
        })
    }

    fn add_breakdown(&mut self, config: &str, method: &str, b: Breakdown) {
        let e = self.breakdowns.entry((config.into(), method.into())).or_default();
        let s = &mut e.0;
        s.mse_band += b.mse_band;
        s.mse_interior += b.mse_interior;
        s.band_share += b.band_share;
        s.band_pixels += b.band_pixels;
        for c in 0..3 {
            s.gain[c] += b.gain[c];
        }
        s.mse_interior_after_gain += b.mse_interior_after_gain;
        s.outlier_share += b.outlier_share;
        s.band_light += b.band_light;
        e.1 += 1;
    }

    /// Where each method's error against the ground truth sits (means over images).
    pub fn breakdown_markdown(&self) -> String {
        let mut s = String::from(
            "Error against the ground truth, split (MSE ×10³ on the union of the two silhouettes; band: \
             pixels where the march and the ground truth disagree or within 2 px of either boundary; \
             gain: the per-channel least-squares gain over pixels both cover, and the interior MSE left \
             after it; outliers: the share of the squared error in the 0.1 % worst pixels; band light: \
             the method's light summed over the band against the truth's, near 1 where the rim's light \
             is there but a pixel off, under 1 where the method misses it).\n\n\
             | config | method | band MSE | interior MSE | band share of error | band share of pixels | gain R / G / B | interior MSE after gain | outliers | band light |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
        );
        for c in &self.configs {
            for m in &self.methods {
                let Some((b, n)) = self.breakdowns.get(&(c.clone(), m.clone())) else { continue };
                let n = *n as f64;
                s.push_str(&format!(
                    "| {c} | {m} | {:.2} | {:.2} | {:.0}% | {:.0}% | {:.2} / {:.2} / {:.2} | {:.2} | {:.1}% | {:.2} |\n",
                    b.mse_band / n * 1e3,
                    b.mse_interior / n * 1e3,
                    b.band_share / n * 100.0,
                    b.band_pixels / n * 100.0,
                    b.gain[0] / n,
                    b.gain[1] / n,
                    b.gain[2] / n,
                    b.mse_interior_after_gain / n * 1e3,
                    b.outlier_share / n * 100.0,
                    b.band_light / n,
                ));
            }
        }
        s
    }

    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "\nSilhouette IoU of the MVP march against the ground truth (geometry, shared by every method):",
        );
        for c in &self.configs {
            if let Some((sum, n)) = self.iou.get(c) {
                s.push_str(&format!(" {c} {:.3};", sum / *n as f64));
            }
        }
        s.push('\n');
        for (against, title) in
            [("teacher", "against the teacher (the paper's protocol)"), ("gt", "against the reference ground truth")]
        {
            s.push_str(&format!("\n**{title}** — MSE ×10³ ↓ / PSNR dB ↑ / SSIM ↑\n\n| method |"));
            for c in &self.configs {
                s.push_str(&format!(" {c} MSE | {c} PSNR | {c} SSIM |"));
            }
            s.push_str("\n|---|");
            for _ in &self.configs {
                s.push_str("---|---|---|");
            }
            s.push('\n');
            for m in &self.methods {
                if against == "teacher" && m == "teacher" {
                    continue;
                }
                s.push_str(&format!("| {m} |"));
                for c in &self.configs {
                    match self.mean(c, m, against) {
                        Some(v) => s.push_str(&format!(" {:.3} | {:.2} | {:.4} |", v.mse * 1e3, v.psnr, v.ssim)),
                        None => s.push_str(" – | – | – |"),
                    }
                }
                s.push('\n');
            }
        }
        s
    }

    /// Table 2 against the ground truth split by envmap (a file's stem or a preset's spec):
    /// the mean over each envmap's images of the teacher, ours and physics only, and ours'
    /// band and interior (the breakdown's), so one map whose light the methods get wrong
    /// (a small sun) shows as its own line instead of moving every mean a little.
    pub fn per_envmap_markdown(&self) -> String {
        let shown = ["teacher", "ours", "physics only"];
        let label = |spec: &str| {
            let p = Path::new(spec);
            // A file as `from_spec` tells one (a preset's "size=0.5" has no extension).
            match p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
                Some("exr" | "hdr" | "png" | "jpg" | "jpeg") => {
                    p.file_stem().and_then(|s| s.to_str()).unwrap_or(spec).to_string()
                }
                _ => spec.to_string(),
            }
        };
        let mut envs: Vec<&str> = Vec::new();
        for r in &self.per_image {
            if !envs.contains(&r.envmap.as_str()) {
                envs.push(&r.envmap);
            }
        }
        let mut s = String::from(
            "\n**against the reference ground truth, per envmap** — MSE ×10³ ↓ (means over each envmap's \
             images; band and interior as in error_breakdown.md)\n\n\
             | envmap | config | images | teacher | ours | physics only | ours / physics | ours band | ours interior |\n\
             |---|---|---|---|---|---|---|---|---|\n",
        );
        for e in envs {
            for c in &self.configs {
                let rows = |m: &str| -> Vec<&ImageRow> {
                    self.per_image.iter().filter(|r| r.envmap == e && &r.config == c && r.method == m).collect()
                };
                let mean = |m: &str, f: fn(&ImageRow) -> f64| {
                    let r = rows(m);
                    (!r.is_empty()).then(|| r.iter().map(|r| f(r)).sum::<f64>() / r.len() as f64)
                };
                let n = rows("ours").len().max(rows("teacher").len());
                if n == 0 {
                    continue;
                }
                let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.2}", v * 1e3));
                let [t, o, p] = shown.map(|m| mean(m, |r| r.mse_gt));
                let ratio = match (o, p) {
                    (Some(o), Some(p)) if p > 0.0 => format!("{:.2}", o / p),
                    _ => "–".into(),
                };
                s.push_str(&format!(
                    "| {} | {c} | {n} | {} | {} | {} | {ratio} | {} | {} |\n",
                    label(e),
                    cell(t),
                    cell(o),
                    cell(p),
                    cell(mean("ours", |r| r.mse_band)),
                    cell(mean("ours", |r| r.mse_interior)),
                ));
            }
        }
        s
    }

    /// Every image's scores: one row per (config, frame, camera, method).
    pub fn per_image_csv(&self) -> String {
        let mut s =
            String::from("config,frame,camera,envmap,method,mse_gt,mse_teacher,mse_band,mse_interior,band_light\n");
        for r in &self.per_image {
            let t = r.mse_teacher.map_or(String::new(), |v| format!("{v:.6e}"));
            s.push_str(&format!(
                "{},{},{},{},{},{:.6e},{t},{:.6e},{:.6e},{:.4}\n",
                csv_field(&r.config),
                r.frame,
                r.camera,
                csv_field(&r.envmap),
                csv_field(&r.method),
                r.mse_gt,
                r.mse_band,
                r.mse_interior,
                r.band_light
            ));
        }
        s
    }

    pub fn csv(&self) -> String {
        let mut s = String::from("config,method,against,mse,psnr,ssim,images\n");
        for ((c, m, a), (_, n)) in &self.cells {
            let v = self.mean(c, m, a).expect("present");
            s.push_str(&format!("{c},{m},{a},{:.6e},{:.4},{:.5},{n}\n", v.mse, v.psnr, v.ssim));
        }
        s
    }
}

/// Tone-mapped tile (sRGB, scaled by `scale`) into a grid image at column `col`, row `row`.
fn put_tile(grid: &mut image::RgbImage, img: &[[f32; 3]], w: usize, h: usize, scale: f32, col: usize, row: usize) {
    for y in 0..h {
        for x in 0..w {
            let p = img[y * w + x];
            let px =
                image::Rgb(p.map(|v| (crate::math::linear_to_srgb((v * scale).clamp(0.0, 1.0)) * 255.0 + 0.5) as u8));
            grid.put_pixel((col * w + x) as u32, (row * h + y) as u32, px);
        }
    }
}

/// One image's sheet (see [`EvalOptions::images`]): the truth then `methods` along the top
/// row, on the metric's scale; below each method its signed error against the truth (red
/// brighter, blue darker; the silhouette band grey where the error is small).
fn write_sheet(
    path: &Path,
    truth: &[[f32; 3]],
    truth_mask: &[bool],
    methods: &[&[[f32; 3]]],
    band: &[bool],
    w: usize,
    h: usize,
) -> Result<(), super::NnError> {
    let mut vals: Vec<f32> = (0..w * h).filter(|&p| truth_mask[p]).flat_map(|p| truth[p]).collect();
    let scale = if vals.is_empty() {
        1.0
    } else {
        let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
        1.0 / vals.select_nth_unstable_by(k, f32::total_cmp).1.max(1e-9)
    };
    let mut g = image::RgbImage::from_pixel((w * (methods.len() + 1)) as u32, (2 * h) as u32, image::Rgb([24, 24, 24]));
    put_tile(&mut g, truth, w, h, scale, 0, 0);
    for (i, img) in methods.iter().enumerate() {
        put_tile(&mut g, img, w, h, scale, i + 1, 0);
        for p in 0..w * h {
            // Signed: red where the method is brighter than the truth, blue where darker,
            // full at ±0.5 on the metric's scale (square root, so small errors show).
            let d: f32 = (0..3).map(|c| (img[p][c] - truth[p][c]) * scale).sum::<f32>() / 3.0;
            let v = (d.abs() / 0.5).sqrt().min(1.0) * 255.0;
            let base = if band[p] { 48.0 } else { 0.0 };
            let px = if d > 0.0 { [v.max(base), base, base] } else { [base, base, v.max(base)] };
            g.put_pixel(((i + 1) * w + p % w) as u32, (h + p / w) as u32, image::Rgb(px.map(|c| c as u8)));
        }
    }
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgb8(g)
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| crate::encode::EncodeError::Codec { format: "png", msg: e.to_string() })?;
    crate::encode::write_atomic(path, &bytes).map_err(super::NnError::io(path))
}

/// Evaluate every method on each (name, envgt capture).
pub fn evaluate(
    prepared: &Arc<Prepared>,
    captures: &[(String, Capture)],
    teacher: &Teacher,
    students: &[Student],
    opts: &EvalOptions,
    out_dir: &Path,
) -> Result<Table, super::NnError> {
    let geoms = Geoms::new(prepared);
    // One renderer per distinct sharp-light count of the visibility features (the students'
    // own, and physics only's).
    let phys_sharp = opts.physics_sharp(students);
    let mut vis: BTreeMap<usize, Renderer> = BTreeMap::new();
    for k in students.iter().filter(|s| s.variant.visibility()).map(|s| opts.sharp_of(s)).chain([phys_sharp]) {
        let knobs = Knobs { sharp: k, ..Knobs::default() };
        knobs.validate().map_err(|e| super::NnError::data(e.to_string()))?;
        vis.entry(k).or_insert_with(|| Renderer::new(prepared.clone(), knobs));
    }
    let mut novis = Renderer::new(prepared.clone(), Knobs { visibility: VisMode::Off, ..Knobs::default() });
    let [rows, cols] = prepared.spec.env;
    let mut table = Table::default();
    let total: usize =
        captures.iter().map(|(_, c)| c.manifest.frames.len() * opts.cameras.min(c.manifest.cameras.len())).sum();
    let pb = if opts.progress { indicatif::ProgressBar::new(total as u64) } else { indicatif::ProgressBar::hidden() };
    for (name, cap) in captures {
        table.configs.push(name.clone());
        let ncam = cap.manifest.cameras.len();
        let cams: Vec<usize> = (0..opts.cameras.min(ncam)).map(|i| i * ncam / opts.cameras.min(ncam)).collect();
        let mut envs: BTreeMap<usize, LightGrid> = BTreeMap::new();
        let mut fig: Vec<(String, Vec<[f32; 3]>)> = Vec::new();
        let mut fig_size = (0, 0);
        for f in 0..cap.manifest.frames.len() {
            let Lit::Env { envmap } = cap.manifest.frames[f].lit else {
                return Err(super::NnError::data(format!(
                    "{name}: frame {f} is not an envmap frame (use an envgt capture)"
                )));
            };
            let e = envmap as usize;
            let env_spec = &cap.manifest.envmaps[e].spec;
            if let std::collections::btree_map::Entry::Vacant(v) = envs.entry(e) {
                let (env, _) = crate::envmap::sets::from_spec(&cap.manifest.envmaps[e].spec)?;
                v.insert(LightGrid::from_envmap(&env, rows, cols, 0.0, 2));
            }
            let grid = &envs[&e];
            let sgrid = ShadingGrid::new(grid);
            let hands = cap.frame_hands(f);
            let fg = FrameGeom::new(prepared, &geoms, &hands)?;
            for &c in &cams {
                let camera = cap.manifest.cameras[c].camera()?;
                let eye = camera.position();
                let gt = cap.read_image(f, c)?;
                let lv = LinearView::build(&fg, prepared, &camera, 0.5);
                let mut t = Timings::default();
                let mut iv: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
                for (&k, r) in vis.iter_mut() {
                    iv.insert(k, r.features(&hands, grid, &sgrid, eye, &mut t)?.idx);
                }
                let vis_uv = |sharp: usize, k: usize| vis[&sharp].uv_features(iv[&sharp][k]);
                let inv = novis.features(&hands, grid, &sgrid, eye, &mut t)?.idx;
                let n = prepared.spec.uv_res * prepared.spec.uv_res;
                let nh = fg.hands.len();
                let mut method_colour: Vec<(String, Vec<[f32; 3]>)> = Vec::new();
                // Teacher, and its physics base alone from the same sums: the direct light
                // through the primitives that its network corrects.
                let (cells, _) = super::teacher::budget_cells(grid, opts.share);
                let lights = super::teacher::grid_lights(grid, &cells);
                let mut tc = vec![Vec::new(); nh];
                let mut direct = Vec::with_capacity(nh * n);
                for (k, c) in tc.iter_mut().enumerate() {
                    let mut sums = super::teacher::HandSums::default();
                    teacher.colour_resume(&fg, k, &lights, eye, c, &mut sums, &mut |_, _| true);
                    direct.extend(sums.base);
                }
                table.teacher_lights = (table.teacher_lights.0 + lights.len(), table.teacher_lights.1 + 1);
                method_colour.push(("teacher".into(), tc.concat()));
                if direct.len() == nh * n {
                    method_colour.push((DIRECT.into(), direct));
                }
                if opts.decompose {
                    method_colour.push((DIRECT_MESH.into(), direct_light_mesh_shadows(prepared, &fg, &lights, eye)));
                }
                for s in students {
                    let mut all = vec![[0.0f32; 3]; nh * n];
                    for k in 0..nh {
                        let uv = if s.variant.visibility() {
                            vis_uv(opts.sharp_of(s), k)
                        } else {
                            novis.uv_features(inv[k])
                        };
                        let inp = inputs(
                            s.variant,
                            &geoms.hands[fg.hands[k]],
                            uv,
                            &fg,
                            k,
                            hands[k].side,
                            &hands[k].pose,
                            grid,
                            eye,
                            s.spec.in_ch,
                        );
                        let mut o = vec![Vec::new()];
                        s.colour_batch(&[&inp], &mut o);
                        all[k * n..(k + 1) * n].copy_from_slice(&o[0]);
                    }
                    let label =
                        if s.variant == Variant::Ours { "ours".to_string() } else { s.variant.label().to_string() };
                    method_colour.push((label, all));
                }
                let mut phys = vec![[0.0f32; 3]; nh * n];
                for k in 0..nh {
                    physics_colour(&prepared.hands[fg.hands[k]], vis_uv(phys_sharp, k), &mut phys[k * n..(k + 1) * n]);
                }
                method_colour.push(("physics only".into(), phys));
                if opts.decompose {
                    type Base = fn(&HandTier, &[f32], &mut [[f32; 3]]);
                    for (label, base) in [(PHYSICS_F0, physics_colour_f0 as Base), (PHYSICS_F0_WIDE, physics_f0_wide)] {
                        let mut c = vec![[0.0f32; 3]; nh * n];
                        for k in 0..nh {
                            base(&prepared.hands[fg.hands[k]], vis_uv(phys_sharp, k), &mut c[k * n..(k + 1) * n]);
                        }
                        method_colour.push((label.into(), c));
                    }
                }
                // Images through the same linear march.
                let mut images = Vec::new();
                for (m, col) in &method_colour {
                    let mut img = Vec::new();
                    lv.apply(col, &mut img);
                    images.push((m.clone(), img));
                }
                let gt_rgb: Vec<[f32; 3]> = gt.rgba.iter().map(|p| [p[0], p[1], p[2]]).collect();
                let march_mask: Vec<bool> = lv.alpha.iter().map(|&a| a > 0.5).collect();
                let gt_mask: Vec<bool> = gt.rgba.iter().map(|p| p[3] > 0.5).collect();
                let both: Vec<bool> = gt_mask.iter().zip(&march_mask).map(|(a, b)| *a && *b).collect();
                let union = gt_mask.iter().zip(&march_mask).filter(|(a, b)| **a || **b).count();
                let e = table.iou.entry(name.clone()).or_default();
                e.0 += both.iter().filter(|b| **b).count() as f64 / union.max(1) as f64;
                e.1 += 1;
                let teacher_img = images[0].1.clone();
                for (m, img) in &images {
                    let gt_m = metrics(img, &gt_rgb, &both, lv.width, lv.height);
                    if let Some(v) = gt_m {
                        table.add(name, m, "gt", v);
                    }
                    let bd = breakdown(img, &gt_rgb, &march_mask, &gt_mask, lv.width, lv.height);
                    if let Some(b) = bd {
                        table.add_breakdown(name, m, b);
                    }
                    let mut t_mse = None;
                    if m != "teacher" {
                        if let Some(v) = metrics(img, &teacher_img, &march_mask, lv.width, lv.height) {
                            t_mse = Some(v.mse);
                            table.add(name, m, "teacher", v);
                        }
                    }
                    if let (Some(g), Some(b)) = (gt_m, bd) {
                        table.per_image.push(ImageRow {
                            config: name.clone(),
                            frame: f,
                            camera: c,
                            envmap: env_spec.clone(),
                            method: m.clone(),
                            mse_gt: g.mse,
                            mse_teacher: t_mse,
                            mse_band: b.mse_band,
                            mse_interior: b.mse_interior,
                            band_light: b.band_light,
                        });
                    }
                }
                if let Some(dir) = &opts.images {
                    let path = dir.join(format!("{name}_f{f}_c{c}.png"));
                    let band = silhouette::band(&march_mask, &gt_mask, lv.width, lv.height, 2);
                    let shown: Vec<&[[f32; 3]]> = ["teacher", "ours", "physics only"]
                        .iter()
                        .filter_map(|m| images.iter().find(|(n, _)| n == m).map(|(_, i)| i.as_slice()))
                        .collect();
                    write_sheet(&path, &gt_rgb, &gt_mask, &shown, &band, lv.width, lv.height)?;
                }
                table.images += 1;
                if fig.is_empty() {
                    fig.push(("ground truth".into(), gt_rgb));
                    // The paper's columns: the diagnostic physics rows stay out of the figure.
                    fig.extend(
                        images
                            .into_iter()
                            .filter(|(m, _)| ![DIRECT, DIRECT_MESH, PHYSICS_F0, PHYSICS_F0_WIDE].contains(&m.as_str())),
                    );
                    fig_size = (lv.width, lv.height);
                }
                pb.inc(1);
            }
        }
        // Figure 7: one row per config, columns GT | teacher | methods, each tile cropped to
        // the box around every pixel any of them lights (plus a 3-pixel margin).
        if !fig.is_empty() {
            let (fw, fh) = fig_size;
            let (mut x0, mut y0, mut x1, mut y1) = (fw, fh, 0, 0);
            for (_, img) in &fig {
                for (p, v) in img.iter().enumerate() {
                    if v.iter().any(|c| *c > 0.0) {
                        let (x, y) = (p % fw, p / fw);
                        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
                    }
                }
            }
            if x1 <= x0 || y1 <= y0 {
                (x0, y0, x1, y1) = (0, 0, fw, fh);
            }
            let (x0, y0) = (x0.saturating_sub(3), y0.saturating_sub(3));
            let (x1, y1) = ((x1 + 3).min(fw), (y1 + 3).min(fh));
            let (w, h) = (x1 - x0, y1 - y0);
            for (_, img) in fig.iter_mut() {
                *img = (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).map(|(x, y)| img[y * fw + x]).collect();
            }
            let mut g = image::RgbImage::from_pixel((w * fig.len()) as u32, h as u32, image::Rgb([24, 24, 24]));
            let mut vals: Vec<f32> = fig[0].1.iter().flatten().copied().filter(|v| *v > 0.0).collect();
            let scale = if vals.is_empty() {
                1.0
            } else {
                let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
                1.0 / vals.select_nth_unstable_by(k, f32::total_cmp).1.max(1e-9)
            };
            for (i, (_, img)) in fig.iter().enumerate() {
                put_tile(&mut g, img, w, h, scale, i, 0);
            }
            let mut bytes = Vec::new();
            image::DynamicImage::ImageRgb8(g)
                .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
                .map_err(|e| crate::encode::EncodeError::Codec { format: "png", msg: e.to_string() })?;
            let path = out_dir.join(format!("figure7_{name}.png"));
            crate::encode::write_atomic(&path, &bytes).map_err(super::NnError::io(&path))?;
        }
    }
    pb.finish_and_clear();
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20×20 image: a 12×12 true square; the march covers it shifted by one column. The
    /// method's colour is the truth × 0.5 in red, exact in green and blue.
    #[test]
    fn per_image_rows_are_one_csv_line_each() {
        let row = |method: &str, envmap: &str, teacher: Option<f64>| ImageRow {
            config: "both".into(),
            frame: 3,
            camera: 1,
            envmap: envmap.into(),
            method: method.into(),
            mse_gt: 2.5e-3,
            mse_teacher: teacher,
            mse_band: 1.0e-2,
            mse_interior: 1.25e-3,
            band_light: 0.75,
        };
        let t = Table {
            per_image: vec![row("teacher", "/hdri/studio.exr", None), row("ours", "/a,b/\"x\".exr", Some(5e-4))],
            ..Table::default()
        };
        let csv = t.per_image_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "config,frame,camera,envmap,method,mse_gt,mse_teacher,mse_band,mse_interior,band_light");
        // The teacher has no score against itself: an empty field, not a zero.
        assert_eq!(lines[1], "both,3,1,/hdri/studio.exr,teacher,2.500000e-3,,1.000000e-2,1.250000e-3,0.7500");
        // A path with a comma or a quote is one quoted field.
        assert_eq!(
            lines[2],
            "both,3,1,\"/a,b/\"\"x\"\".exr\",ours,2.500000e-3,5.000000e-4,1.000000e-2,1.250000e-3,0.7500"
        );
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn each_envmap_gets_its_own_line() {
        let row = |envmap: &str, method: &str, mse: f64| ImageRow {
            config: "right".into(),
            frame: 0,
            camera: 0,
            envmap: envmap.into(),
            method: method.into(),
            mse_gt: mse,
            mse_teacher: None,
            mse_band: 4.0 * mse,
            mse_interior: mse / 2.0,
            band_light: 1.0,
        };
        let t = Table {
            configs: vec!["right".into()],
            per_image: vec![
                row("/maps/park.exr", "ours", 0.02),
                row("/maps/park.exr", "ours", 0.04),
                row("/maps/park.exr", "physics only", 0.06),
                row("/maps/park.exr", "teacher", 0.01),
                row("sky:elev=12,size=0.5", "ours", 0.005),
                row("sky:elev=12,size=0.5", "physics only", 0.004),
            ],
            ..Table::default()
        };
        let md = t.per_envmap_markdown();
        let lines: Vec<&str> = md.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| envmap")).collect();
        // The file by its stem, two images of ours averaged; the preset by its spec, no teacher.
        assert_eq!(
            lines,
            [
                "| park | right | 2 | 10.00 | 30.00 | 60.00 | 0.50 | 120.00 | 15.00 |",
                "| sky:elev=12,size=0.5 | right | 1 | – | 5.00 | 4.00 | 1.25 | 20.00 | 2.50 |",
            ]
        );
    }

    #[test]
    fn breakdown_splits_band_interior_and_gain() {
        let (w, h) = (20, 20);
        let sq = |x0: usize| {
            (0..w * h).map(|i| (x0..x0 + 12).contains(&(i % w)) && (4..16).contains(&(i / w))).collect::<Vec<bool>>()
        };
        let (truth, march) = (sq(4), sq(5));
        let reference: Vec<[f32; 3]> = truth.iter().map(|&t| if t { [1.0, 1.0, 1.0] } else { [0.0; 3] }).collect();
        let img: Vec<[f32; 3]> = march.iter().map(|&m| if m { [0.5, 1.0, 1.0] } else { [0.0; 3] }).collect();
        let b = breakdown(&img, &reference, &march, &truth, w, h).unwrap();
        // Red at half: the gain fit finds 2 for red and 1 for the others, and removes the
        // interior error entirely (the interior is red-only error).
        assert!((b.gain[0] - 2.0).abs() < 1e-9 && (b.gain[1] - 1.0).abs() < 1e-9, "{:?}", b.gain);
        assert!(b.mse_interior > 0.0 && b.mse_interior_after_gain < 1e-12, "{b:?}");
        // The missed column (full error 3 per pixel) and the extra one lie in the band, which
        // then holds most of the error.
        assert!(b.mse_band > b.mse_interior, "{b:?}");
        assert!(b.band_share > 0.5 && b.band_share < 1.0 && b.band_pixels < 1.0, "{b:?}");
        assert!(b.outlier_share > 0.0 && b.outlier_share < 0.05, "{b:?}");
        // The band is all but the 5×6 core: the truth has 114 white pixels there (3 each),
        // the march 114 at 0.5 + 1 + 1, so 5/6 of the truth's light.
        assert!((b.band_light - 5.0 / 6.0).abs() < 1e-9, "{b:?}");
        // An exact image has no error anywhere.
        let z = breakdown(&reference, &reference, &truth, &truth, w, h).unwrap();
        assert_eq!((z.mse_band, z.mse_interior, z.band_share, z.band_light), (0.0, 0.0, 0.0, 1.0));
    }
}
