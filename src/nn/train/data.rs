//! The students' dataset: teacher renders (or path-traced images) under training envmaps,
//! their targets, and the disk cache that keeps them across runs.

use crate::capture::format::Capture;
use crate::error::InvalidValue;
use crate::frame::Prepared;
use crate::math::{Rng, Side};
use crate::nn::geom::{FrameGeom, Geoms};
use crate::nn::teacher::Teacher;
use crate::nn::NnError;
use glam::Vec3A;
use std::collections::HashMap;

/// One student training sample (one hand of one frame under one envmap from one eye), with
/// the inputs of every variant and the teacher's texel colours as the target.
pub struct StudentSample {
    pub side: crate::math::Side,
    /// The UV feature planes (`features::PLANES`) traced with and without visibility
    /// (unnormalised).
    pub uv_vis: Vec<f32>,
    pub uv_novis: Vec<f32>,
    /// Key of its scene in `StudentData::frames`: the capture frame, or `PAIR_KEY + sample`
    /// for a two-hand scene built from two of them.
    pub frame: usize,
    pub k: usize,
    pub eye: Vec3A,
    pub grid: crate::envmap::LightGrid,
    /// Teacher texel colours (teacher targets; empty for reference targets).
    pub target: Vec<[f32; 3]>,
    /// The capture camera `eye` sits at.
    pub camera: usize,
    /// Reference targets: the path tracer's image of the frame from `camera` (premultiplied
    /// RGBA, alpha its coverage) under the same rotated envmap; empty for teacher targets.
    pub image: Vec<[f32; 4]>,
}

/// What the students learn to match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Targets {
    /// The teacher's texel colours (the paper's protocol); the loss is in texel space.
    Teacher,
    /// The light stage's path tracer at `spp` samples per pixel; the loss is in image space
    /// through the linear march (as the teacher's), and frames must hold one hand.
    Reference { spp: u32 },
    /// Both sets side by side: the teacher's renders (two-hand scenes included) and the path
    /// tracer's images, every loss in image space; the held-out samples are the reference
    /// set's, so the run keeps its best point against the path tracer.
    Mixed { spp: u32 },
}

impl Targets {
    /// `teacher` or `reference` (with `spp`).
    pub fn parse(s: &str, spp: u32) -> Result<Targets, InvalidValue> {
        match s {
            "teacher" => Ok(Targets::Teacher),
            "reference" | "teacher+reference" if !(1..=4096).contains(&spp) => {
                Err(InvalidValue::new("spp", "in 1..=4096", spp))
            }
            "reference" => Ok(Targets::Reference { spp }),
            "teacher+reference" => Ok(Targets::Mixed { spp }),
            _ => Err(InvalidValue::new("targets", "teacher, reference or teacher+reference", s)),
        }
    }
    /// The part of the cache key these targets add (a mixed run keeps one cache per part,
    /// each under its own targets' key).
    pub fn key(self) -> String {
        match self {
            Targets::Teacher => String::new(),
            Targets::Reference { spp } | Targets::Mixed { spp } => format!("/reference/{spp}"),
        }
    }
}

/// Everything a student run draws on: posed frames, the samples.
pub struct StudentData {
    pub frames: HashMap<usize, (FrameGeom, Vec<crate::frame::SceneHand>)>,
    pub samples: Vec<StudentSample>,
    /// The last `heldout` samples are never trained on: test-split poses, whose loss the run
    /// logs beside the training loss (`NAME.heldout.csv`).
    pub heldout: usize,
    /// The capture's cameras (reference targets are images from them).
    pub cameras: Vec<crate::camera::Camera>,
    /// What the targets are: the cache key they were rendered under (`DataOptions::cache`),
    /// None for a set made without one. A student's checkpoints record it, and a run resumed
    /// on other targets restarts its held-out curve and best point.
    pub targets: Option<String>,
    /// The `sharp` knob the samples' features were computed with ([`DataOptions::sharp`]):
    /// the students trained on them record it in their weights (`NetSpec::sharp`).
    pub sharp: usize,
}

impl StudentData {
    /// One training set from a teacher-target set and a reference-target set of the same
    /// capture ([`Targets::Mixed`]): both training parts, then the reference set's held-out
    /// samples (the path tracer's images: the held-out loss, and the best point, are then
    /// against the truth Table 2 measures). Scenes of the same key are the same capture frame.
    pub fn mixed(teacher: StudentData, reference: StudentData) -> Result<StudentData, NnError> {
        if teacher.samples.iter().any(|s| !s.image.is_empty()) || reference.samples.iter().any(|s| s.image.is_empty()) {
            return Err(NnError::data("mixed targets: the first set needs teacher targets, the second reference ones"));
        }
        let (t_train, r_train) = (teacher.train_count(), reference.train_count());
        let mut frames = teacher.frames;
        for (key, f) in reference.frames {
            frames.entry(key).or_insert(f);
        }
        let mut samples = teacher.samples;
        samples.truncate(t_train);
        let mut r = reference.samples;
        let held = r.split_off(r_train);
        samples.extend(r);
        samples.extend(held);
        let targets = match (teacher.targets, reference.targets) {
            (Some(t), Some(r)) => Some(format!("{t}+{r}")),
            _ => None,
        };
        if teacher.sharp != reference.sharp {
            return Err(NnError::data(format!(
                "mixed targets: both sets' features need the same sharp lights, got {} and {}",
                teacher.sharp, reference.sharp
            )));
        }
        Ok(StudentData {
            frames,
            samples,
            heldout: reference.heldout,
            cameras: reference.cameras,
            targets,
            sharp: reference.sharp,
        })
    }

    /// Samples before the held-out ones.
    pub fn train_count(&self) -> usize {
        self.samples.len() - self.heldout.min(self.samples.len())
    }
}

/// Options of the teacher renders that make the students' training set.
#[derive(Clone, Debug)]
pub struct DataOptions {
    pub samples: usize,
    /// Held-out samples after them (test-split poses under the validation envmaps), logged,
    /// never trained on.
    pub heldout: usize,
    pub envmaps: usize,
    /// Teacher light budget (share of envmap energy kept).
    pub share: f32,
    /// With teacher targets, every `pair_every`-th training sample (0: none) is a two-hand
    /// scene: its right-hand frame beside the mirror image of a second train-split frame as
    /// the left hand, so that the students see one hand shadow and light the other (the
    /// light stage holds one hand).
    pub pair_every: usize,
    pub seed: u64,
    pub progress: bool,
    pub targets: Targets,
    /// Keep the teacher's renders in this file and reuse them when it matches (the teacher
    /// is ~95 % of the time): `key` names everything they depend on except the counts. A
    /// cache holding fewer samples than the run asks for serves as its prefix, and only the
    /// rest are rendered (each sample is drawn from its own index, so the prefix is the same
    /// samples); see [`Cached`].
    pub cache: Option<(std::path::PathBuf, String)>,
    /// The `sharp` knob of the samples' features (0: none; [`crate::features::sharp`]). The
    /// targets do not depend on it (a cache serves any value): the features are computed at
    /// every load.
    pub sharp: usize,
}

/// The cached targets of a student data set, in two parts: the training renders (indices
/// `0..train_samples`, `train_entries` hand renders: a two-hand scene has two), then the
/// held-out ones (indices `0..held_samples`). A JSON header line (key, values per entry,
/// the counts, channels) then little-endian f32 values per texel (teacher: RGB) or pixel
/// (reference: premultiplied RGBA) per entry. Each sample is drawn from its index and role
/// alone, so a cache serves any run as a prefix of both parts, and a run that asks for more
/// renders only the rest and writes the union back. A file with another key, layout or
/// channel count is not used.
struct Cached {
    train: Vec<Vec<[f32; 4]>>,
    train_samples: usize,
    held: Vec<Vec<[f32; 4]>>,
    held_samples: usize,
}

/// The cache layout's version, part of the key: v3 splits training and held-out renders
/// and draws held-out samples from their own index.
pub const CACHE_LAYOUT: &str = "/cache-v3";

fn read_cache(path: &std::path::Path, key: &str, channels: usize) -> Option<Cached> {
    let bytes = std::fs::read(path).ok()?;
    let nl = bytes.iter().position(|&b| b == b'\n')?;
    let head: serde_json::Value = serde_json::from_slice(&bytes[..nl]).ok()?;
    if head["key"].as_str()? != key || head["channels"].as_u64()? as usize != channels {
        return None;
    }
    let count = |k: &str| head[k].as_u64().map(|v| v as usize);
    let (n, train_entries, held_entries) = (count("texels")?, count("train_entries")?, count("held_entries")?);
    let (train_samples, held_samples) = (count("train_samples")?, count("held_samples")?);
    let body = &bytes[nl + 1..];
    if body.len() != n * (train_entries + held_entries) * 4 * channels {
        return None; // truncated or padded: not a file this code wrote whole
    }
    let f: Vec<f32> = body.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    if !f.iter().all(|v| v.is_finite()) {
        return None;
    }
    let px = |c: &[f32]| [c[0], c[1], c[2], if channels == 4 { c[3] } else { 1.0 }];
    let mut all: Vec<Vec<[f32; 4]>> =
        f.chunks_exact(channels * n).map(|s| s.chunks_exact(channels).map(px).collect()).collect();
    let held = all.split_off(train_entries);
    Some(Cached { train: all, train_samples, held, held_samples })
}

/// Write targets as [`read_cache`] reads them, the first `channels` of each value.
fn write_cache(path: &std::path::Path, key: &str, c: &Cached, channels: usize) -> std::io::Result<()> {
    let n = c.train.first().or(c.held.first()).map_or(0, |t| t.len());
    let head = serde_json::json!({
        "key": key, "texels": n, "channels": channels,
        "train_samples": c.train_samples, "train_entries": c.train.len(),
        "held_samples": c.held_samples, "held_entries": c.held.len(),
    });
    let mut bytes = serde_json::to_vec(&head).expect("header");
    bytes.push(b'\n');
    for t in c.train.iter().chain(&c.held) {
        for px in t.iter() {
            for v in &px[..channels] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    crate::encode::write_atomic(path, &bytes)
}

/// Keys of two-hand training scenes in `StudentData::frames` start here (above any capture
/// frame index).
pub const PAIR_KEY: usize = 1 << 40;
/// Each hand of a two-hand training scene sits this far from the rig centre along x, metres
/// (the capture sequence's own two-hand spread).
const PAIR_SPREAD: f32 = 0.06;

/// Validation envmaps the held-out samples are drawn under (`envmap::sets::validation`).
pub const VALIDATION_ENVMAPS: usize = 8;

/// Render the students' training set: train-split poses of `cap`, training envmaps (the
/// fixed split's train half) at random yaw, eyes at the capture's cameras; targets from the
/// teacher (which `teacher` must then be) or the path tracer (`opts.targets`).
pub fn student_data(
    prepared: &Prepared,
    cap: &Capture,
    teacher: Option<&Teacher>,
    opts: &DataOptions,
) -> Result<StudentData, NnError> {
    use crate::envmap::{sets, LightGrid};
    use crate::features::shading::ShadingGrid;
    use crate::frame::{Knobs, Renderer, Timings, VisMode};
    if matches!(opts.targets, Targets::Mixed { .. }) {
        return Err(NnError::data("targets: a mixed set is two sets, one per kind (StudentData::mixed)"));
    }
    let geoms = Geoms::new(prepared);
    let (train_envs, _) = sets::train_test(cap.manifest.render.seed, opts.envmaps, 0);
    let load = |set: &[sets::EnvEntry]| -> Result<Vec<crate::envmap::Envmap>, NnError> {
        set.iter().map(|e| sets::from_spec(&e.spec).map(|(m, _)| m).map_err(NnError::from)).collect()
    };
    let envs = load(&train_envs)?;
    // Held-out samples: test-split poses under validation envmaps (neither the training nor
    // Table 2's test envmaps), so the held-out loss is the condition Table 2 measures.
    let val_envs = load(&sets::validation(cap.manifest.render.seed, VALIDATION_ENVMAPS))?;
    let split = |sp: crate::capture::sequence::Split| -> Vec<usize> {
        cap.manifest.frames.iter().filter(|f| f.split == sp).map(|f| f.index).collect()
    };
    let (poses, test_poses) =
        (split(crate::capture::sequence::Split::Train), split(crate::capture::sequence::Split::Test));
    let heldout = if test_poses.is_empty() { 0 } else { opts.heldout };
    let shared = std::sync::Arc::new(Prepared::new(prepared.subject.clone(), prepared.spec.tier));
    if opts.sharp > crate::features::sharp::MAX_SHARP {
        return Err(NnError::data(format!(
            "sharp: must be in 0..={}, got {}",
            crate::features::sharp::MAX_SHARP,
            opts.sharp
        )));
    }
    let mut vis = Renderer::new(shared.clone(), Knobs { sharp: opts.sharp, ..Knobs::default() });
    let mut novis = Renderer::new(shared, Knobs { visibility: VisMode::Off, ..Knobs::default() });
    let [rows, cols] = prepared.spec.env;
    let pb = if opts.progress {
        indicatif::ProgressBar::new((opts.samples + heldout) as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "training targets [{bar:30}] {pos}/{len}, {elapsed} elapsed, eta {eta}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    let cameras = cap.manifest.cameras.iter().map(|c| c.camera().map_err(NnError::from)).collect::<Result<_, _>>()?;
    let targets = opts.cache.as_ref().map(|(_, key)| key.clone());
    let mut data =
        StudentData { frames: HashMap::new(), samples: Vec::new(), heldout: 0, cameras, targets, sharp: opts.sharp };
    let mut colour = Vec::new();
    // Teacher texels are RGB; reference pixels RGBA (the image loss keeps the pixels where
    // the march's silhouette and the path tracer's agree).
    let channels = if opts.targets == Targets::Teacher { 3 } else { 4 };
    let cached = opts.cache.as_ref().and_then(|(p, key)| read_cache(p, key, channels));
    if cached.is_some() {
        pb.set_message("teacher renders from the cache");
    }
    // Where the next cached entry of each part is.
    let (mut next_train, mut next_held) = (0, 0);
    // The renders as rendered (teacher RGB with alpha 1, reference RGBA), per part, for the
    // cache.
    let mut raw_train: Vec<Vec<[f32; 4]>> = Vec::new();
    let mut raw_held: Vec<Vec<[f32; 4]>> = Vec::new();
    for i in 0..opts.samples + heldout {
        // A training sample is drawn from its index, a held-out one from its own (with another
        // salt), so neither set depends on the other's size.
        let mut rng = if i < opts.samples {
            Rng::new(opts.seed ^ 0x5eed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15))
        } else {
            Rng::new(opts.seed ^ 0x4e1d ^ ((i - opts.samples) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15))
        };
        let from = if i < opts.samples { &poses } else { &test_poses };
        let f = from[(rng.next_u64() % from.len() as u64) as usize];
        let c = (rng.next_u64() % cap.manifest.cameras.len() as u64) as usize;
        let set = if i < opts.samples { &envs } else { &val_envs };
        let env = &set[(rng.next_u64() % set.len() as u64) as usize];
        let yaw = rng.range(0.0, 360.0);
        let grid = LightGrid::from_envmap(env, rows, cols, yaw, 2);
        let sgrid = ShadingGrid::new(&grid);
        let eye = cap.manifest.cameras[c].camera()?.position();
        let mut hands = cap.frame_hands(f);
        let pair = opts.pair_every > 0
            && i < opts.samples
            && i % opts.pair_every == opts.pair_every - 1
            && opts.targets == Targets::Teacher
            && hands.len() == 1
            && hands[0].side == Side::Right
            && prepared.subject.hand(Side::Left).is_some();
        let key = if pair {
            let f2 = from[(rng.next_u64() % from.len() as u64) as usize];
            let mut left = cap.frame_hands(f2).swap_remove(0);
            // The mirror image in x of a right hand is the left hand with the same local
            // rotations and the root conjugated by M = diag(−1, 1, 1).
            let (q, t) = (left.pose.root.rotation, left.pose.root.translation);
            left.side = Side::Left;
            left.pose.root.rotation = glam::Quat::from_xyzw(q.x, -q.y, -q.z, q.w);
            left.pose.root.translation = glam::Vec3::new(-t.x + PAIR_SPREAD, t.y, t.z);
            hands[0].pose.root.translation.x -= PAIR_SPREAD;
            hands.push(left);
            PAIR_KEY + i
        } else {
            f
        };
        if let std::collections::hash_map::Entry::Vacant(v) = data.frames.entry(key) {
            v.insert((FrameGeom::new(prepared, &geoms, &hands)?, hands.clone()));
        }
        let fg = &data.frames[&key].0;
        let mut t = Timings::default();
        let idx_v = vis.features(&hands, &grid, &sgrid, eye, &mut t)?.idx;
        let idx_n = novis.features(&hands, &grid, &sgrid, eye, &mut t)?.idx;
        let mut out = vec![Vec::new(); fg.hands.len()];
        let mut image = Vec::new();
        // This sample's part of the cache, and where its entries start, if it holds them.
        let held_out = i >= opts.samples;
        let cached_here = cached.as_ref().and_then(|c| {
            let (part, n, next) =
                if held_out { (&c.held, c.held_samples, next_held) } else { (&c.train, c.train_samples, next_train) };
            let index = if held_out { i - opts.samples } else { i };
            (index < n && next + fg.hands.len() <= part.len()).then(|| &part[next..next + fg.hands.len()])
        });
        if cached_here.is_some() {
            *(if held_out { &mut next_held } else { &mut next_train }) += fg.hands.len();
        }
        match (cached_here, opts.targets) {
            (Some(c), Targets::Teacher) => {
                for (o, e) in out.iter_mut().zip(c) {
                    *o = e.iter().map(|p| [p[0], p[1], p[2]]).collect();
                }
            }
            (_, Targets::Teacher) => {
                let t = teacher.ok_or_else(|| NnError::data("targets: teacher targets need the teacher's weights"))?;
                t.colour_env(fg, &grid, opts.share, eye, &mut out);
            }
            (_, Targets::Reference { spp } | Targets::Mixed { spp }) => {
                if fg.hands.len() != 1 {
                    return Err(NnError::data(format!(
                        "targets: reference targets need one-hand frames, frame {f} has {}",
                        fg.hands.len()
                    )));
                }
                image = match cached_here {
                    Some(c) => c[0].clone(),
                    None => reference_image(prepared, &hands, &data.cameras[c], env, yaw, spp, opts.seed ^ i as u64)?,
                };
            }
        }
        // A budgeted teacher render holds only the kept share of the envmap's energy, while
        // the student's inputs and outputs are normalised by all of it: the targets are
        // scaled back to the whole energy (the dropped cells are the dimmest ones, whose
        // light is broad), or the student learns to be darker by that share. The cache keeps
        // the renders as rendered.
        let kept =
            if opts.targets == Targets::Teacher { crate::nn::teacher::budget_cells(&grid, opts.share).1 } else { 1.0 };
        let gain = if kept > 0.0 { 1.0 / kept } else { 1.0 };
        for k in 0..fg.hands.len() {
            let raw = if held_out { &mut raw_held } else { &mut raw_train };
            raw.push(match opts.targets {
                Targets::Teacher => out[k].iter().map(|p| [p[0], p[1], p[2], 1.0]).collect(),
                Targets::Reference { .. } | Targets::Mixed { .. } => image.clone(),
            });
            colour.clone_from(&out[k]);
            for c in colour.iter_mut() {
                for v in c.iter_mut() {
                    *v *= gain;
                }
            }
            data.samples.push(StudentSample {
                side: hands[k].side,
                uv_vis: vis.uv_features(idx_v[k]).to_vec(),
                uv_novis: novis.uv_features(idx_n[k]).to_vec(),
                frame: key,
                k,
                eye,
                grid: grid.clone(),
                target: colour.clone(),
                camera: c,
                image: image.clone(),
            });
            if i >= opts.samples {
                data.heldout += 1;
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    if let Some((p, key)) = &opts.cache {
        // The union of the cache and this run: per part, the longer of the two (the shorter
        // is its prefix).
        let old = cached.unwrap_or(Cached { train: Vec::new(), train_samples: 0, held: Vec::new(), held_samples: 0 });
        if opts.samples > old.train_samples || heldout > old.held_samples {
            let (train, train_samples) = if opts.samples >= old.train_samples {
                (raw_train, opts.samples)
            } else {
                (old.train, old.train_samples)
            };
            let (held, held_samples) =
                if heldout >= old.held_samples { (raw_held, heldout) } else { (old.held, old.held_samples) };
            let union = Cached { train, train_samples, held, held_samples };
            write_cache(p, key, &union, channels).map_err(NnError::io(p))?;
        }
    }
    Ok(data)
}

/// The path tracer's image of `hands` from a capture camera under `env` turned by `yaw`
/// degrees (the light grid's convention: `Envmap::rotate_yaw`), as premultiplied RGBA.
fn reference_image(
    prepared: &Prepared,
    hands: &[crate::frame::SceneHand],
    cam: &crate::camera::Camera,
    env: &crate::envmap::Envmap,
    yaw: f32,
    spp: u32,
    seed: u64,
) -> Result<Vec<[f32; 4]>, NnError> {
    use crate::capture::reference::{EnvSampler, Light as RefLight, RefScene, Renderer, Settings};
    let models: Vec<_> = hands
        .iter()
        .map(|h| {
            let m = prepared
                .subject
                .hand(h.side)
                .ok_or_else(|| NnError::data(format!("subject has no {:?} hand", h.side)))?;
            Ok((std::sync::Arc::new(m.clone()), h.pose.clone()))
        })
        .collect::<Result<_, NnError>>()?;
    let scene = RefScene::new(&models);
    let lights = [RefLight::Env(std::sync::Arc::new(EnvSampler::new(env.rotate_yaw(yaw))))];
    let settings = Settings { spp, seed, ..Settings::default() };
    let mut img = crate::mvp::march::Image::default();
    Renderer { scene: &scene, lights: &lights, settings }.render(cam, &mut img);
    Ok(img.rgba)
}
