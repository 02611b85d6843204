//! Training: the teacher from a light-stage capture through the linear march, the students
//! from teacher renders (or path-traced images) under training envmaps. Seeded (each step
//! draws from `seed ^ step`), resumable (a checkpoint holds the weights, the step and Adam's
//! moments, so a resumed run equals an uninterrupted one), with a progress bar, a loss CSV and
//! a loss PNG beside the weights.

use super::geom::{FrameGeom, Geoms, LinearView};
use super::inputs::{upsample, upsample_adjoint, Light};
use super::net::{tensor4, to_vec};
use super::net::{Net, NetSpec};
use super::teacher::Teacher;
use super::weights;
use super::NnError;
use crate::capture::format::{Capture, Lit};
use crate::error::InvalidValue;
use crate::frame::Prepared;
use crate::math::{Rng, Side};
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use glam::Vec3A;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a run is asked to do.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    pub steps: usize,
    pub lr: f64,
    pub seed: u64,
    /// Output directory: `<name>.safetensors`, `<name>.ckpt.safetensors`, `<name>.loss.csv`,
    /// `<name>.loss.png`.
    pub out: PathBuf,
    pub name: String,
    pub checkpoint_every: usize,
    pub progress: bool,
    /// Stop after this step with a checkpoint (a run in slices: the same command with a later
    /// or no `stop_at` goes on from there, as if it had never stopped).
    pub stop_at: Option<usize>,
    /// Students' image-space losses: a sample whose loss exceeds this gets the gradient of
    /// `cap·(1 + ln(loss/cap))` instead (its gradient scaled by cap/loss), so the few samples
    /// no student fits (targets under a sun-like envmap that the physics base is far from)
    /// cannot take over a batch and Adam's moments. `None`: every sample at full weight.
    pub sample_cap: Option<f64>,
}

impl TrainOptions {
    pub fn path(&self, suffix: &str) -> PathBuf {
        self.out.join(format!("{}{suffix}", self.name))
    }
}

/// A checkpoint is the weights with the step and every parameter's id in the metadata
/// (`NAME.ckpt.safetensors`, written last), Adam's moments keyed by those ids
/// (`NAME.ckpt.adam`: the step as 8 little-endian bytes, then burn's record), and the step
/// again in `NAME.ckpt.step` for people. Each file is written atomically. A resume restores
/// Adam only when its step is the weights' step, so a kill between the writes restarts the
/// moments (and says so) rather than pairing the wrong ones.
/// Write `bytes` to `path` atomically.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), NnError> {
    crate::encode::write_atomic(path, bytes).map_err(NnError::io(path))
}

/// (step, loss) points of a run.
type Curve = Vec<(f64, f64)>;

type Optim = burn::optim::ModuleOptimizer;

/// The (step, loss) points of a CSV written by [`checkpoint`] before `step`.
fn read_curve(path: &Path, step: usize) -> Curve {
    let mut curve = Vec::new();
    if let Ok(text) = std::fs::read_to_string(path) {
        for l in text.lines().skip(1) {
            let mut it = l.split(',');
            if let (Some(a), Some(b)) = (it.next(), it.next()) {
                if let (Ok(a), Ok(b)) = (a.parse::<f64>(), b.parse::<f64>()) {
                    if (a as usize) < step {
                        curve.push((a, b));
                    }
                }
            }
        }
    }
    curve
}

/// Train and held-out curves of a run.
#[derive(Default)]
struct Curves {
    train: Curve,
    /// Loss on samples the run never trains on, at each checkpoint.
    held: Curve,
}

fn resume(opts: &TrainOptions, spec: &NetSpec, dev: &Device) -> Result<(Net, usize, Curves, Optim), NnError> {
    let ck = opts.path(".ckpt.safetensors");
    let step_file = opts.path(".ckpt.step");
    let csv = opts.path(".loss.csv");
    let fresh = AdamConfig::new().init();
    if ck.exists() {
        let bytes = std::fs::read(&ck).map_err(NnError::io(&ck))?;
        let (s, net) = weights::from_bytes(&bytes, &ck.display().to_string(), dev)?;
        if &s != spec {
            return Err(NnError::Checkpoint {
                path: ck.clone(),
                msg: "was trained with a different architecture; remove it to start over".into(),
            });
        }
        // The step rides in the weights' metadata; checkpoints written before it did have
        // only the sidecar.
        let step_text = match weights::meta_field(&bytes, "step") {
            Some(t) => t,
            None => std::fs::read_to_string(&step_file).map_err(NnError::io(&step_file))?,
        };
        let step: usize = step_text
            .trim()
            .parse()
            .map_err(|e| NnError::Checkpoint { path: ck.clone(), msg: format!("step: {e}") })?;
        // Held-out points are taken at checkpoints, after the step's update.
        let curve = Curves { train: read_curve(&csv, step), held: read_curve(&opts.path(".heldout.csv"), step + 1) };
        let adam = opts.path(".ckpt.adam");
        let optim = match std::fs::read(&adam) {
            Ok(b) if b.len() > 8 && u64::from_le_bytes(b[..8].try_into().expect("8 bytes")) == step as u64 => {
                let rec = burn::tensor::Bytes::from_bytes_vec(b[8..].to_vec());
                fresh.from_bytes(rec).map_err(|e| NnError::Checkpoint { path: adam.clone(), msg: format!("{e:?}") })?
            }
            Ok(_) => {
                eprintln!("{}: not from step {step}; Adam's moments restart", adam.display());
                AdamConfig::new().init()
            }
            Err(_) => {
                if weights::meta_field(&bytes, "step").is_some() {
                    eprintln!("{}: missing; Adam's moments restart", adam.display());
                }
                fresh
            }
        };
        Ok((net, step, curve, optim))
    } else {
        dev.seed(opts.seed);
        Ok((Net::new(spec, dev), 0, Curves::default(), fresh))
    }
}

/// `meta`: fields besides the step and the parameter ids (a student's loss, for one).
fn checkpoint(
    opts: &TrainOptions,
    spec: &NetSpec,
    net: &Net,
    optim: &Optim,
    step: usize,
    curves: &Curves,
    meta: &[(&str, String)],
) -> Result<(), NnError> {
    let curve = &curves.train[..];
    std::fs::create_dir_all(&opts.out).map_err(NnError::io(&opts.out))?;
    let adam = opts.path(".ckpt.adam");
    let mut rec = (step as u64).to_le_bytes().to_vec();
    rec.extend_from_slice(
        &optim.into_bytes().map_err(|e| NnError::Checkpoint { path: adam.clone(), msg: format!("{e:?}") })?,
    );
    write_file(&adam, &rec)?;
    let ids = serde_json::to_string(&weights::param_ids(net)).expect("ids serialise");
    let mut fields = vec![("step", step.to_string()), ("param_ids", ids)];
    fields.extend(meta.iter().cloned());
    let bytes = weights::to_bytes_with(spec, net, &fields);
    write_file(&opts.path(".ckpt.safetensors"), &bytes)?;
    write_file(&opts.path(".ckpt.step"), step.to_string().as_bytes())?;
    let mut csv = String::from("step,loss\n");
    for (s, l) in curve {
        csv.push_str(&format!("{s},{l}\n"));
    }
    write_file(&opts.path(".loss.csv"), csv.as_bytes())?;
    let mut held = String::from("step,heldout_loss\n");
    for (s, l) in &curves.held {
        held.push_str(&format!("{s},{l}\n"));
    }
    write_file(&opts.path(".heldout.csv"), held.as_bytes())?;
    let smooth = smooth(curve, 25);
    let png = opts.path(".loss.png");
    super::plot::loss_png(
        &png,
        &[
            ("loss", [200, 200, 255], curve),
            ("mean of 25", [20, 40, 200], &smooth),
            ("held-out", [220, 40, 30], &curves.held),
        ],
    )
    .map_err(NnError::io(&png))
}

/// The weights a run ends with, on the plain backend: a finished run writes
/// `NAME.safetensors`; a run stopped early (`stop_at`) leaves only its checkpoint, so nothing
/// unfinished is ever read as trained weights.
fn finish(opts: &TrainOptions, spec: &NetSpec, net: &Net, end: usize, dev: &Device) -> Result<(NetSpec, Net), NnError> {
    let path = if end >= opts.steps {
        let p = opts.path(".safetensors");
        weights::save(&p, spec, net).map_err(NnError::io(&p))?;
        opts.path(".safetensors")
    } else {
        opts.path(".ckpt.safetensors")
    };
    weights::load(&path, dev).map_err(NnError::from)
}

/// Print the held-out loss at the run's first and last checkpoints.
fn report_held(opts: &TrainOptions, curves: &Curves) {
    if let (Some(first), Some(last)) = (curves.held.first(), curves.held.last()) {
        eprintln!(
            "{}: held-out loss {:.4e} at step {} → {:.4e} at step {}",
            opts.name, first.1, first.0, last.1, last.0
        );
    }
}

/// The last step this invocation runs (exclusive).
fn end_step(opts: &TrainOptions) -> usize {
    opts.stop_at.map_or(opts.steps, |s| s.min(opts.steps))
}

fn smooth(c: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
    c.chunks(k.max(1)).map(|w| (w[w.len() / 2].0, w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64)).collect()
}

fn bar(opts: &TrainOptions, total: usize, start: usize) -> indicatif::ProgressBar {
    let pb = if opts.progress { indicatif::ProgressBar::new(total as u64) } else { indicatif::ProgressBar::hidden() };
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} steps, {elapsed} elapsed, eta {eta}")
            .expect("template")
            .progress_chars("=> "),
    );
    pb.set_position(start as u64);
    pb.set_message(opts.name.clone());
    pb
}

/// Weight of the negative-colour penalty (Eq. 6) at `step` of `total`: strong early, while
/// the outputs settle, then down to a tenth.
pub fn neg_weight(step: usize, total: usize) -> f64 {
    let t = step as f64 / total.max(1) as f64;
    1.0 - 0.9 * t.min(1.0)
}

/// Weight of the image-gradient term that stands in for the paper's VGG loss (no pretrained
/// weights can be fetched here): squared differences of horizontal and vertical pixel
/// differences, which keeps edges and shadow boundaries sharp.
pub const GRAD_WEIGHT: f32 = 0.5;

/// Which pixels the image loss may use: those where the march's silhouette (its alpha > ½)
/// and the target's (alpha > ½) agree. Where they disagree, no texel colour can make the
/// pixel right (the geometry covers a pixel the hand does not, or misses one it does), and a
/// loss there would only push the texels darker or brighter to explain the geometry's error.
pub fn silhouette_agreement(march_alpha: &[f32], target: &[[f32; 4]]) -> Vec<bool> {
    march_alpha.iter().zip(target).map(|(a, t)| (*a > 0.5) == (t[3] > 0.5)).collect()
}

/// Pixel gradient of the image loss: (1/N) Σ |r|² + λ (1/N) Σ |D r|², r = pred − target on
/// the pixels `agree` keeps (see [`silhouette_agreement`]) and D the differences between kept
/// neighbours, N the image's pixels; returns the loss and writes the gradient per pixel.
pub fn image_loss(
    pred: &[[f32; 3]],
    target: &[[f32; 4]],
    agree: &[bool],
    w: usize,
    h: usize,
    grad: &mut Vec<[f32; 3]>,
) -> f64 {
    let n = w * h;
    grad.clear();
    grad.resize(n, [0.0; 3]);
    let r: Vec<[f32; 3]> =
        (0..n).map(|p| if agree[p] { std::array::from_fn(|c| pred[p][c] - target[p][c]) } else { [0.0; 3] }).collect();
    let count = n as f32;
    let mut loss = 0.0f64;
    for p in 0..n {
        for c in 0..3 {
            loss += (r[p][c] * r[p][c]) as f64;
            grad[p][c] += 2.0 * r[p][c] / count;
        }
    }
    let lam = GRAD_WEIGHT;
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            for (q, ok) in [(p + 1, x + 1 < w), (p + w, y + 1 < h)] {
                // Differences only between pixels both kept.
                if !ok || !agree[p] || !agree[q] {
                    continue;
                }
                for c in 0..3 {
                    let d = r[q][c] - r[p][c];
                    loss += (lam * d * d) as f64;
                    let g = 2.0 * lam * d / count;
                    grad[q][c] += g;
                    grad[p][c] -= g;
                }
            }
        }
    }
    loss / count as f64
}

/// The light-stage frames a teacher learns from: grouped-light frames of the train split.
pub fn teacher_frames(cap: &Capture) -> Vec<usize> {
    cap.manifest
        .frames
        .iter()
        .filter(|f| f.split == crate::capture::sequence::Split::Train && matches!(f.lit, Lit::Group { .. }))
        .map(|f| f.index)
        .collect()
}

pub fn frame_lights(cap: &Capture, frame: usize) -> Vec<Light> {
    let m = &cap.manifest;
    let idx: Vec<u32> = match &m.frames[frame].lit {
        Lit::Group { group, .. } => m.groups[*group as usize].clone(),
        Lit::Full { .. } => (0..m.lights.len() as u32).collect(),
        Lit::Env { .. } => Vec::new(),
    };
    let scale = match &m.frames[frame].lit {
        Lit::Full { scale } => *scale,
        _ => 1.0,
    };
    idx.iter()
        .map(|&i| {
            let l = &m.lights[i as usize];
            Light::Point {
                position: Vec3A::from(glam::Vec3::from(l.position)),
                intensity: l.intensity.map(|v| v * scale),
            }
        })
        .collect()
}

/// Caches of posed frames and linear views, built on first use.
pub struct FrameCache<'a> {
    pub prepared: &'a Prepared,
    pub geoms: &'a Geoms,
    pub cap: &'a Capture,
    frames: HashMap<usize, FrameGeom>,
    views: HashMap<(usize, usize), LinearView>,
    pub step: f32,
}

impl<'a> FrameCache<'a> {
    pub fn new(prepared: &'a Prepared, geoms: &'a Geoms, cap: &'a Capture) -> Self {
        FrameCache { prepared, geoms, cap, frames: HashMap::new(), views: HashMap::new(), step: 0.5 }
    }
    pub fn frame(&mut self, f: usize) -> Result<&FrameGeom, NnError> {
        if !self.frames.contains_key(&f) {
            let fg = FrameGeom::new(self.prepared, self.geoms, &self.cap.frame_hands(f))?;
            self.frames.insert(f, fg);
        }
        Ok(&self.frames[&f])
    }
    pub fn view(&mut self, f: usize, c: usize) -> Result<(&FrameGeom, &LinearView), NnError> {
        self.frame(f)?;
        if !self.views.contains_key(&(f, c)) {
            let cam = self.cap.manifest.cameras[c].camera()?;
            let lv = LinearView::build(&self.frames[&f], self.prepared, &cam, self.step);
            self.views.insert((f, c), lv);
        }
        Ok((&self.frames[&f], &self.views[&(f, c)]))
    }
}

/// One teacher forward pass over every hand of a frame: the texel colours (hands end to end,
/// as the linear view lays them out; no per-light max, so the colour is linear in the
/// outputs), and what the backward pass needs.
struct TeacherForward {
    colour: Vec<[f32; 3]>,
    outs: Vec<Tensor<4>>,
    irrs: Vec<Vec<Vec<[f32; 3]>>>,
    bases: Vec<Option<super::teacher::LightsBase>>,
}

fn teacher_forward(teacher: &Teacher, fg: &FrameGeom, lights: &[Light], eye: Vec3A) -> TeacherForward {
    let n = teacher.spec.res * teacher.spec.res;
    let nh = fg.hands.len();
    let (full, stride) = teacher.full_res(fg);
    let nf = full * full;
    // Forward every hand; their texel maps lie end to end in the linear view.
    let mut outs = Vec::with_capacity(nh);
    let mut irrs = Vec::with_capacity(nh);
    let mut bases = Vec::with_capacity(nh);
    let mut colour = vec![[0.0f32; 3]; nh * nf];
    for k in 0..nh {
        let (o, irr, base) = teacher.forward_lights(fg, k, lights, eye);
        let v = to_vec(o.clone());
        let mut low = vec![[0.0f32; 3]; n];
        for (l, e) in irr.iter().enumerate() {
            for t in 0..n {
                for ch in 0..3 {
                    low[t][ch] += v[l * 3 * n + ch * n + t] * e[t][ch];
                }
            }
        }
        let ck = &mut colour[k * nf..(k + 1) * nf];
        upsample(&low, full, stride, ck);
        // A physics base is a constant of the net's parameters: it adds to the colour,
        // and the gradient through the correction is unchanged.
        if let Some(b) = &base {
            for (c, p) in ck.iter_mut().zip(&b.full) {
                for ch in 0..3 {
                    c[ch] += p[ch];
                }
            }
        }
        outs.push(o);
        irrs.push(irr);
        bases.push(base);
    }
    TeacherForward { colour, outs, irrs, bases }
}

/// The teacher's held-out set: up to 8 (frame, camera) pairs of the test split's
/// grouped-light frames, fixed for a capture.
pub fn teacher_heldout(cap: &Capture) -> Vec<(usize, usize)> {
    let frames: Vec<usize> = cap
        .manifest
        .frames
        .iter()
        .filter(|f| f.split == crate::capture::sequence::Split::Test && matches!(f.lit, Lit::Group { .. }))
        .map(|f| f.index)
        .collect();
    let ncam = cap.manifest.cameras.len().max(1);
    let step = (frames.len() / 8).max(1);
    frames.iter().step_by(step).take(8).enumerate().map(|(i, &f)| (f, (i * 5) % ncam)).collect()
}

/// Mean image loss (the training loss without the negative-colour term) of `teacher` on
/// `pairs`.
fn teacher_eval(teacher: &Teacher, cache: &mut FrameCache, pairs: &[(usize, usize)]) -> Result<f64, NnError> {
    let (mut pred, mut grad) = (Vec::new(), Vec::new());
    let mut total = 0.0;
    for &(f, c) in pairs {
        let img = cache.cap.read_image(f, c)?;
        let lights = frame_lights(cache.cap, f);
        let eye = cache.cap.manifest.cameras[c].camera()?.position();
        let (fg, lv) = cache.view(f, c)?;
        let fw = teacher_forward(teacher, fg, &lights, eye);
        lv.apply(&fw.colour, &mut pred);
        let agree = silhouette_agreement(&lv.alpha, &img.rgba);
        total += image_loss(&pred, &img.rgba, &agree, lv.width, lv.height, &mut grad);
    }
    Ok(total / pairs.len().max(1) as f64)
}

/// Train the OLAT teacher on `cap` (grouped-light frames of the train split, all cameras).
pub fn train_teacher(
    prepared: &Prepared,
    cap: &Capture,
    spec: NetSpec,
    opts: &TrainOptions,
    dev: &Device,
) -> Result<Teacher, NnError> {
    let geoms = Geoms::new(prepared);
    let frames = teacher_frames(cap);
    if frames.is_empty() {
        return Err(NnError::data("capture: no grouped-light frames in the train split"));
    }
    let ncam = cap.manifest.cameras.len();
    let (mut net, start, mut curve, mut optim) = resume(opts, &spec, &dev.clone().autodiff())?;
    let mut cache = FrameCache::new(prepared, &geoms, cap);
    let held = teacher_heldout(cap);
    if start == 0 && !held.is_empty() {
        let t = Teacher::new(spec.clone(), net.clone(), dev.clone().autodiff());
        curve.held.push((0.0, teacher_eval(&t, &mut cache, &held)?));
    }
    let r = spec.res;
    let n = r * r;
    let pb = bar(opts, opts.steps, start);
    let mut grad_px = Vec::new();
    let mut pred = Vec::new();
    let t0 = Instant::now();
    let end = end_step(opts);
    for step in start..end {
        let mut rng = Rng::new(opts.seed ^ (step as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let f = frames[(rng.next_u64() % frames.len() as u64) as usize];
        let c = (rng.next_u64() % ncam as u64) as usize;
        let img = cap.read_image(f, c)?;
        let lights = frame_lights(cap, f);
        let eye = cap.manifest.cameras[c].camera()?.position();
        let (fg, lv) = cache.view(f, c)?;
        let teacher = Teacher::new(spec.clone(), net, dev.clone().autodiff());
        let nh = fg.hands.len();
        let (full, stride) = teacher.full_res(fg);
        let nf = full * full;
        let TeacherForward { colour, outs, irrs, bases } = teacher_forward(&teacher, fg, &lights, eye);
        lv.apply(&colour, &mut pred);
        let agree = silhouette_agreement(&lv.alpha, &img.rgba);
        let loss = image_loss(&pred, &img.rgba, &agree, lv.width, lv.height, &mut grad_px);
        let mut gt = vec![[0.0f32; 3]; nh * nf];
        lv.adjoint(&grad_px, &mut gt);
        let lam = neg_weight(step, opts.steps);
        let mut surrogate = None;
        for k in 0..nh {
            let mut glow = vec![[0.0f32; 3]; n];
            upsample_adjoint(&gt[k * nf..(k + 1) * nf], full, stride, &mut glow);
            let nl = lights.len();
            let mut g = vec![0.0f32; nl * 3 * n];
            for l in 0..nl {
                for t in 0..n {
                    for ch in 0..3 {
                        g[l * 3 * n + ch * n + t] = glow[t][ch] * irrs[k][l][t][ch];
                    }
                }
            }
            let gt4 = tensor4(g, [nl, 3, r, r], &teacher.dev);
            let o = outs[k].clone();
            // Eq. 6 penalises negative colour: the correction plus its base, per light.
            let total = match &bases[k] {
                Some(b) => {
                    let mut bl = vec![0.0f32; nl * 3 * n];
                    for l in 0..nl {
                        for t in 0..n {
                            for ch in 0..3 {
                                bl[l * 3 * n + ch * n + t] = b.low[l][t][ch];
                            }
                        }
                    }
                    o.clone() + tensor4(bl, [nl, 3, r, r], &teacher.dev)
                }
                None => o.clone(),
            };
            let neg = relu(total.neg());
            let term = (o * gt4).sum() + (neg.clone() * neg).mean().mul_scalar(lam);
            surrogate = Some(match surrogate {
                None => term,
                Some(s) => s + term,
            });
        }
        let grads = surrogate.expect("one hand").backward();
        let grads = GradientsParams::from_grads(grads, &teacher.net);
        net = optim.step(lr_at(opts.lr, step, opts.steps), teacher.net, grads);
        curve.train.push((step as f64, loss));
        pb.inc(1);
        if step % 10 == 0 {
            pb.set_message(format!(
                "{} loss {:.3e}",
                opts.name,
                smooth(&curve.train[curve.train.len().saturating_sub(50)..], 50)[0].1
            ));
        }
        if (step + 1) % opts.checkpoint_every == 0 || step + 1 == end {
            if !held.is_empty() {
                let t = Teacher::new(spec.clone(), net.clone(), dev.clone().autodiff());
                curve.held.push(((step + 1) as f64, teacher_eval(&t, &mut cache, &held)?));
            }
            checkpoint(opts, &spec, &net, &optim, step + 1, &curve, &[])?;
        }
    }
    pb.finish_and_clear();
    if start < end {
        eprintln!("{}: {} steps in {:.1} s", opts.name, end - start, t0.elapsed().as_secs_f64());
    }
    report_held(opts, &curve);
    let (spec, net) = finish(opts, &spec, &net, end, dev)?;
    Ok(Teacher::new(spec, net, dev.clone()))
}

/// Cosine decay to a tenth of `lr`.
pub fn lr_at(lr: f64, step: usize, total: usize) -> f64 {
    let t = (step as f64 / total.max(1) as f64).min(1.0);
    lr * (0.1 + 0.9 * 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
}

/// The default output directory of trained weights for a subject tier.
pub fn weights_dir(root: &Path, tier: &str) -> PathBuf {
    root.join(tier)
}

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

/// Where a student's loss against teacher targets is taken (reference targets are images,
/// so their loss is always in image space: `image` or `exposure`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LossSpace {
    /// Texel MSE of colour / s over every texel on a chart, seen or not (the paper's
    /// protocol): a texel on the back of the hand weighs as much as one the camera sees.
    Texel,
    /// The teacher's texels and the student's rendered through the linear march of the
    /// sample's frame from its camera, compared by [`image_loss`]: texels count by how much
    /// of the picture they make, which is what Table 2 measures.
    Image,
    /// Texel MSE over the chart texels the sample's camera sees ([`seen_texels`]): the
    /// teacher learnt from images, so its colour for a texel its eye cannot see is an
    /// extrapolation no picture checked, and the student should not copy it.
    Seen,
    /// The image loss with each sample's picture scaled by its target's exposure (the 99th
    /// percentile of the target's values inside its silhouette, [`exposure_weight`]) instead
    /// of by the envmap's energy alone. `relit eval` scores every picture after that
    /// scaling, so here a backlit hand counts as much as a sunlit one, where per unit energy
    /// the sunlit hand's highlights outweigh it many times.
    Exposure,
}

impl LossSpace {
    /// `texel`, `image`, `seen` or `exposure`.
    pub fn parse(s: &str) -> Result<LossSpace, InvalidValue> {
        match s {
            "texel" => Ok(LossSpace::Texel),
            "image" => Ok(LossSpace::Image),
            "seen" => Ok(LossSpace::Seen),
            "exposure" => Ok(LossSpace::Exposure),
            _ => Err(InvalidValue::new("loss", "texel, image, seen or exposure", s)),
        }
    }

    /// The name [`parse`](Self::parse) reads.
    pub fn name(self) -> &'static str {
        match self {
            LossSpace::Texel => "texel",
            LossSpace::Image => "image",
            LossSpace::Seen => "seen",
            LossSpace::Exposure => "exposure",
        }
    }

    /// Whether the loss is taken on pictures (through each sample's march).
    pub fn is_image(self) -> bool {
        matches!(self, LossSpace::Image | LossSpace::Exposure)
    }
}

/// Lowest exposure [`exposure_weight`] divides by, per unit envmap energy: a target this dark
/// (a hand in full shadow) is scaled as if it were this bright, so that its weight stays
/// bounded.
pub const EXPOSURE_FLOOR: f32 = 1e-3;

/// The weight that puts a sample's image loss on `relit eval`'s scale: 1 / p², p the 99th
/// percentile of the target's RGB values over its silhouette (alpha > ½), as
/// [`eval::metrics`](super::eval::metrics) scales each picture by its reference's, floored at
/// [`EXPOSURE_FLOOR`]. An empty silhouette weighs as the floor.
pub fn exposure_weight(target: &[[f32; 4]]) -> f32 {
    let mut vals: Vec<f32> = target.iter().filter(|p| p[3] > 0.5).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let p = if vals.is_empty() {
        0.0
    } else {
        let k = ((vals.len() as f32 * 0.99) as usize).min(vals.len() - 1);
        *vals.select_nth_unstable_by(k, f32::total_cmp).1
    };
    let p = p.max(EXPOSURE_FLOOR);
    1.0 / (p * p)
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
        Ok(StudentData { frames, samples, heldout: reference.heldout, cameras: reference.cameras, targets })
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
    let mut vis = Renderer::new(shared.clone(), Knobs::default());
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
    let mut data = StudentData { frames: HashMap::new(), samples: Vec::new(), heldout: 0, cameras, targets };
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
            if opts.targets == Targets::Teacher { super::teacher::budget_cells(&grid, opts.share).1 } else { 1.0 };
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

/// The loss of `student` on `chosen` samples (a batch) and its value: texel MSE of colour / s
/// against teacher targets over the texels on a chart, or the image loss through each
/// sample's linear march for reference targets; plus `lam` × the negative-colour penalty.
#[allow(clippy::too_many_arguments)]
fn student_loss(
    prepared: &Prepared,
    data: &StudentData,
    geoms: &Geoms,
    student: &super::student::Student,
    chosen: &[&StudentSample],
    space: LossSpace,
    lam: f64,
    cap: Option<f64>,
    views: &mut HashMap<(usize, usize), LinearView>,
) -> (Tensor<1>, f64) {
    let image_space = space.is_image();
    use super::student::inputs;
    let (variant, spec) = (student.variant, &student.spec);
    let r = spec.res;
    let n = r * r;
    let nb = chosen.len();
    let (mut pred, mut grad_px, mut gtex) = (Vec::new(), Vec::new(), Vec::new());
    let mut batch = Vec::with_capacity(nb);
    let mut picked = Vec::with_capacity(nb);
    let mut target = Vec::with_capacity(nb * 3 * n);
    let mut mask = Vec::with_capacity(nb * 3 * n);
    for &smp in chosen {
        picked.push(smp);
        let (fg, hands) = &data.frames[&smp.frame];
        let uv = if variant.visibility() { &smp.uv_vis } else { &smp.uv_novis };
        let hand = fg.hands[smp.k];
        let inp = inputs(
            variant,
            &geoms.hands[hand],
            uv,
            fg,
            smp.k,
            smp.side,
            &hands[smp.k].pose,
            &smp.grid,
            smp.eye,
            spec.in_ch,
        );
        let inv = if inp.s > 0.0 { 1.0 / inp.s } else { 0.0 };
        let seen = (space == LossSpace::Seen).then(|| {
            let lview = views.entry((smp.frame, smp.camera)).or_insert_with(|| {
                LinearView::build(&data.frames[&smp.frame].0, prepared, &data.cameras[smp.camera], 0.5)
            });
            seen_texels(lview, smp.k, r)
        });
        for c in 0..3 {
            if image_space {
                break; // the image is the target
            }
            for t in 0..n {
                target.push(smp.target[t][c] * inv);
                let ok = prepared.hands[hand].table.covered[t]
                    && geoms.hands[hand].slot[t] != u32::MAX
                    && seen.as_ref().is_none_or(|v| v[t]);
                mask.push(if ok { 1.0 } else { 0.0 });
            }
        }
        batch.push(inp);
    }
    let refs: Vec<&super::student::Inputs> = batch.iter().collect();
    let (x, j, e) = student.batch_tensors(&refs);
    let mut out = student.net.forward(spec, x, j, e);
    if let Some(b) = student.base_tensor(&refs) {
        out = out + b;
    }
    if image_space {
        // Image loss through the march of each sample's frame and camera (per unit
        // energy, like the texel loss), back through the net as the surrogate Σ out·g.
        let v = to_vec(out.clone());
        let mut g = vec![0.0f32; nb * 3 * n];
        let mut total = 0.0;
        let (mut colour, mut timg) = (Vec::new(), Vec::new());
        for (b, (smp, inp)) in picked.iter().zip(&batch).enumerate() {
            let inv = if inp.s > 0.0 { 1.0 / inp.s } else { 0.0 };
            if let std::collections::hash_map::Entry::Vacant(e) = views.entry((smp.frame, smp.camera)) {
                let cam = &data.cameras[smp.camera];
                e.insert(LinearView::build(&data.frames[&smp.frame].0, prepared, cam, 0.5));
            }
            let lview = &views[&(smp.frame, smp.camera)];
            // Every hand of the frame, laid end to end: this sample's hand as predicted, the
            // others at their own teacher targets (a two-hand scene's samples share its
            // envmap, so its energy s), so only this hand's error reaches the pixels.
            let hands = data.frames[&smp.frame].0.hands.len();
            colour.clear();
            colour.resize(hands * n, [0.0; 3]);
            for t in 0..n {
                colour[smp.k * n + t] = std::array::from_fn(|c| v[(b * 3 + c) * n + t]);
            }
            let img: Vec<[f32; 4]> = if smp.image.is_empty() {
                // Teacher targets: the teacher's texels through the same march, whose
                // silhouette is then the march's own.
                let mut target = colour.clone();
                for o in data.samples.iter().filter(|o| o.frame == smp.frame && o.camera == smp.camera) {
                    if o.k != smp.k || std::ptr::eq(o, *smp) {
                        for t in 0..n {
                            target[o.k * n + t] = o.target[t].map(|x| x * inv);
                        }
                    }
                    if o.k != smp.k {
                        for t in 0..n {
                            colour[o.k * n + t] = o.target[t].map(|x| x * inv);
                        }
                    }
                }
                lview.apply(&target, &mut timg);
                timg.iter().zip(&lview.alpha).map(|(p, &a)| [p[0], p[1], p[2], a]).collect()
            } else {
                smp.image.iter().map(|p| [p[0] * inv, p[1] * inv, p[2] * inv, p[3]]).collect()
            };
            lview.apply(&colour, &mut pred);
            let agree = silhouette_agreement(&lview.alpha, &img);
            let w = if space == LossSpace::Exposure { exposure_weight(&img) } else { 1.0 };
            let l = w as f64 * image_loss(&pred, &img, &agree, lview.width, lview.height, &mut grad_px);
            total += l / nb as f64;
            // The reported loss stays the sample's own; only its pull is bounded.
            let w = w * cap.filter(|&c| l > c).map_or(1.0, |c| (c / l) as f32);
            if w != 1.0 {
                for g in grad_px.iter_mut() {
                    *g = g.map(|v| v * w);
                }
            }
            gtex.clear();
            gtex.resize(hands * n, [0.0; 3]);
            lview.adjoint(&grad_px, &mut gtex);
            for t in 0..n {
                for c in 0..3 {
                    g[(b * 3 + c) * n + t] = gtex[smp.k * n + t][c] / nb as f32;
                }
            }
        }
        let gt4 = tensor4(g, [nb, 3, r, r], &student.dev);
        let neg = relu(out.clone().neg());
        ((out * gt4).sum() + (neg.clone() * neg).mean().mul_scalar(lam), total)
    } else {
        let tt = tensor4(target, [nb, 3, r, r], &student.dev);
        let mt = tensor4(mask, [nb, 3, r, r], &student.dev);
        let count = mt.clone().sum();
        let d = (out.clone() - tt) * mt;
        let neg = relu(out.neg());
        let loss = (d.clone() * d).sum() / count + (neg.clone() * neg).mean().mul_scalar(lam);
        let lv = to_vec(loss.clone())[0] as f64;
        (loss, lv)
    }
}

/// The texels of scene hand `k` (an `r`×`r` map) that `view` sees: those any pixel's march
/// samples, grown by one texel, since a camera's pixels are coarser than the texels and
/// land on a subset of the ones it sees.
pub fn seen_texels(view: &LinearView, k: usize, r: usize) -> Vec<bool> {
    let n = r * r;
    let mut hit = vec![false; n];
    for &(t, w) in &view.entries {
        let t = t as usize;
        if w > 0.0 && t / n == k {
            hit[t % n] = true;
        }
    }
    let mut seen = hit.clone();
    for y in 0..r {
        for x in 0..r {
            if hit[y * r + x] {
                for (dx, dy) in [(-1i32, 0i32), (1, 0), (0, -1), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
                    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                    if nx >= 0 && ny >= 0 && (nx as usize) < r && (ny as usize) < r {
                        seen[ny as usize * r + nx as usize] = true;
                    }
                }
            }
        }
    }
    seen
}

/// The mean loss (without the negative-colour term) of `student` over `samples`.
fn mean_loss(
    prepared: &Prepared,
    data: &StudentData,
    geoms: &Geoms,
    student: &super::student::Student,
    samples: &[&StudentSample],
    space: LossSpace,
    views: &mut HashMap<(usize, usize), LinearView>,
) -> f64 {
    let mut total = 0.0;
    for chunk in samples.chunks(4) {
        total += student_loss(prepared, data, geoms, student, chunk, space, 0.0, None, views).1 * chunk.len() as f64;
    }
    total / samples.len().max(1) as f64
}

/// Every sample's loss (in `space`, without the negative-colour term) under `physics` (a
/// fresh student: its physics base) and `trained`, as CSV rows worst first (by the trained
/// loss): the sample's index and part (`train` or `heldout`), its scene (`frame` the capture
/// frame, or `pair` for a two-hand scene built from two), hand, side and camera, and the
/// envmap's yaw, energy s and brightest cell's share of it. `relit train student
/// --sample-losses` writes it: the samples a run cannot fit, and whether training moved them.
pub fn sample_losses_csv(
    prepared: &Prepared,
    data: &StudentData,
    physics: &super::student::Student,
    trained: &super::student::Student,
    space: LossSpace,
) -> String {
    let geoms = Geoms::new(prepared);
    let mut views = HashMap::new();
    let train_count = data.train_count();
    let mut rows: Vec<(f64, String)> = data
        .samples
        .iter()
        .enumerate()
        .map(|(i, smp)| {
            let one = [smp];
            let p = mean_loss(prepared, data, &geoms, physics, &one, space, &mut views);
            let t = mean_loss(prepared, data, &geoms, trained, &one, space, &mut views);
            let g = &smp.grid;
            let cell = |m: usize| (0..3).map(|c| g.radiance[m][c] * g.solid_angle[m]).sum::<f32>();
            let total: f32 = (0..g.len()).map(cell).sum();
            let peak = (0..g.len()).map(cell).fold(0.0f32, f32::max);
            let (kind, frame) =
                if smp.frame >= PAIR_KEY { ("pair", smp.frame - PAIR_KEY) } else { ("frame", smp.frame) };
            let row = format!(
                "{i},{},{kind},{frame},{},{:?},{},{:.1},{:.6e},{:.4},{p:.6e},{t:.6e}",
                if i < train_count { "train" } else { "heldout" },
                smp.k,
                smp.side,
                smp.camera,
                g.yaw.to_degrees(),
                g.energy(),
                if total > 0.0 { peak / total } else { 0.0 },
            );
            (t, row)
        })
        .collect();
    rows.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut csv = String::from(
        "sample,part,scene,scene_index,hand,side,camera,yaw_deg,energy,peak_cell_share,physics_loss,trained_loss\n",
    );
    for (_, r) in rows {
        csv.push_str(&r);
        csv.push('\n');
    }
    csv
}

/// A student's held-out loss in each space (texel ones NaN for reference targets).
#[derive(Clone, Copy, Debug)]
pub struct HeldOut {
    pub texel: f64,
    pub seen: f64,
    pub image: f64,
}

/// The loss of `student` on `data`'s held-out samples in each space. A fresh student is its
/// physics base, so this also measures physics (what the training logs at step 0).
pub fn heldout_losses(
    prepared: &Prepared,
    data: &StudentData,
    student: &super::student::Student,
) -> Result<HeldOut, NnError> {
    let held: Vec<&StudentSample> =
        data.samples[data.samples.len() - data.heldout.min(data.samples.len())..].iter().collect();
    if held.is_empty() {
        return Err(NnError::data("student data: no held-out samples"));
    }
    let geoms = Geoms::new(prepared);
    let mut views = HashMap::new();
    let mut texel = |space| {
        if held[0].image.is_empty() {
            mean_loss(prepared, data, &geoms, student, &held, space, &mut views)
        } else {
            f64::NAN // reference targets are images only
        }
    };
    let (t, seen) = (texel(LossSpace::Texel), texel(LossSpace::Seen));
    Ok(HeldOut {
        texel: t,
        seen,
        image: mean_loss(prepared, data, &geoms, student, &held, LossSpace::Image, &mut views),
    })
}

/// Train one student variant on `data`: against teacher renders in `space` (texel MSE of
/// colour / s over the texels on a chart, or the image loss through each sample's march);
/// against reference images always in image space.
pub fn train_student(
    prepared: &Prepared,
    data: &StudentData,
    variant: super::student::Variant,
    space: LossSpace,
    opts: &TrainOptions,
    dev: &Device,
) -> Result<super::student::Student, NnError> {
    use super::student::Student;
    let [rows, cols] = prepared.spec.env;
    let spec = variant.spec(prepared.spec.uv_res, rows * cols);
    let ad = dev.clone().autodiff();
    let (mut net, start, mut curve, mut optim) = resume(opts, &spec, &ad)?;
    let geoms = Geoms::new(prepared);
    let pb = bar(opts, opts.steps, start);
    let t0 = Instant::now();
    const BATCH: usize = 4;
    // Reference images (alone or beside teacher renders, `Targets::Mixed`) are compared in
    // image space, and so then is everything else.
    let reference = data.samples.iter().any(|s| !s.image.is_empty());
    let space = if reference && !space.is_image() { LossSpace::Image } else { space };
    if let Some(c) = opts.sample_cap {
        if !space.is_image() {
            return Err(NnError::data(format!(
                "sample_cap: bounds image-space losses (image, exposure), the loss is {}",
                space.name()
            )));
        }
        if !(c.is_finite() && c > 0.0) {
            return Err(NnError::data(format!("sample_cap: must be finite and > 0, got {c}")));
        }
    }
    // Reference targets: the linear march of each (frame, camera), built on first use.
    let mut views: HashMap<(usize, usize), LinearView> = HashMap::new();
    let end = end_step(opts);
    let train_count = data.samples.len() - data.heldout.min(data.samples.len());
    if train_count == 0 {
        return Err(NnError::data("student data: no training samples"));
    }
    let held: Vec<&StudentSample> = data.samples[train_count..].iter().collect();
    let held_loss = |net: &Net, views: &mut HashMap<(usize, usize), LinearView>| {
        let student = Student { variant, spec: spec.clone(), net: net.clone(), dev: ad.clone() };
        mean_loss(prepared, data, &geoms, &student, &held, space, views)
    };
    // The weights with the lowest held-out loss so far (`NAME.best.safetensors`, the step
    // in its metadata): a finished run ships those, so a run whose held-out loss turns up
    // late (over-fitting a small set) ends at its best point, not its last.
    let best_path = opts.path(".best.safetensors");
    let save_best = |net: &Net, step: usize| -> Result<(), NnError> {
        let bytes = weights::to_bytes_with(&spec, net, &[("step", step.to_string())]);
        crate::encode::write_atomic(&best_path, &bytes).map_err(NnError::io(&best_path))
    };
    // A run resumed under another loss (`--loss exposure` on from an `image` checkpoint)
    // or on other targets (a teacher that renders differently: another cache key) goes on
    // from the weights, but its held-out losses so far are against something else: its
    // held-out curve and best point start again at the resumed step.
    let ck_bytes = if start > 0 { std::fs::read(opts.path(".ckpt.safetensors")).ok() } else { None };
    let other_loss = ck_bytes.as_ref().is_some_and(|b| {
        // Checkpoints written before the field was recorded come from runs before
        // `exposure` existed.
        match weights::meta_field(b, "loss") {
            Some(w) => w != space.name(),
            None => space == LossSpace::Exposure,
        }
    });
    // A checkpoint from before the field was recorded cannot vouch for its targets: it
    // counts as other targets wherever this run's are known.
    let other_targets =
        ck_bytes.as_ref().is_some_and(|b| weights::meta_field(b, "targets").as_deref() != data.targets.as_deref());
    if other_loss || other_targets {
        let why = if other_loss {
            format!("under another loss; the held-out curve and best point restart there under `{}`", space.name())
        } else {
            "on other targets; the held-out curve and best point restart there".to_string()
        };
        eprintln!("{}: the checkpoint at step {start} was trained {why}", opts.name);
        curve.held.clear();
    }
    let restart = other_loss || other_targets;
    if (start == 0 || restart) && !held.is_empty() {
        curve.held.push((start as f64, held_loss(&net, &mut views)));
        save_best(&net, start)?;
    }
    for step in start..end {
        let mut rng = Rng::new(opts.seed ^ 0x57d ^ (step as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let chosen: Vec<&StudentSample> =
            (0..BATCH).map(|_| &data.samples[(rng.next_u64() % train_count as u64) as usize]).collect();
        let student = Student { variant, spec: spec.clone(), net, dev: ad.clone() };
        let lam = neg_weight(step, opts.steps);
        let (loss, lv) =
            student_loss(prepared, data, &geoms, &student, &chosen, space, lam, opts.sample_cap, &mut views);
        let grads = GradientsParams::from_grads(loss.backward(), &student.net);
        net = optim.step(lr_at(opts.lr, step, opts.steps), student.net, grads);
        curve.train.push((step as f64, lv));
        pb.inc(1);
        if step % 10 == 0 {
            pb.set_message(format!(
                "{} loss {:.3e}",
                opts.name,
                smooth(&curve.train[curve.train.len().saturating_sub(50)..], 50)[0].1
            ));
        }
        if (step + 1) % opts.checkpoint_every == 0 || step + 1 == end {
            if !held.is_empty() {
                let h = held_loss(&net, &mut views);
                if curve.held.iter().all(|&(_, b)| h < b) || !best_path.exists() {
                    save_best(&net, step + 1)?;
                }
                curve.held.push(((step + 1) as f64, h));
            }
            let mut meta = vec![("loss", space.name().to_string())];
            meta.extend(data.targets.clone().map(|t| ("targets", t)));
            checkpoint(opts, &spec, &net, &optim, step + 1, &curve, &meta)?;
        }
    }
    pb.finish_and_clear();
    if start < end {
        eprintln!("{}: {} steps in {:.1} s", opts.name, end - start, t0.elapsed().as_secs_f64());
    }
    report_held(opts, &curve);
    let (spec, net) = if held.is_empty() || end < opts.steps {
        finish(opts, &spec, &net, end, dev)?
    } else {
        // Ship the best held-out point.
        let bytes = std::fs::read(&best_path).map_err(NnError::io(&best_path))?;
        let (s, n) = weights::from_bytes(&bytes, &best_path.display().to_string(), dev)?;
        let at = weights::meta_field(&bytes, "step").unwrap_or_default();
        eprintln!("{}: the lowest held-out loss was at step {at}; its weights are the run's", opts.name);
        let p = opts.path(".safetensors");
        weights::save(&p, &s, &n).map_err(NnError::io(&p))?;
        (s, n)
    };
    Ok(Student { variant, spec, net, dev: dev.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_keeps_pixels_both_silhouettes_cover_or_both_leave() {
        let march = [0.9, 0.9, 0.1, 0.1];
        let target = [[0.0, 0.0, 0.0, 1.0], [0.0; 4], [0.0, 0.0, 0.0, 1.0], [0.0; 4]];
        assert_eq!(silhouette_agreement(&march, &target), [true, false, false, true]);
    }

    /// On a 4×3 image with two disagreeing pixels: their prediction changes neither the loss
    /// nor gets a gradient, and the gradient elsewhere matches central differences.
    #[test]
    fn image_loss_ignores_disagreeing_pixels_and_its_gradient_is_exact() {
        let (w, h) = (4, 3);
        let mut rng = crate::math::Rng::new(0x1a55);
        let pred: Vec<[f32; 3]> = (0..w * h).map(|_| std::array::from_fn(|_| rng.f32())).collect();
        let target: Vec<[f32; 4]> = (0..w * h).map(|_| [rng.f32(), rng.f32(), rng.f32(), 1.0]).collect();
        let mut agree = vec![true; w * h];
        agree[5] = false;
        agree[10] = false;
        let mut grad = Vec::new();
        let base = image_loss(&pred, &target, &agree, w, h, &mut grad);
        assert!(base > 0.0);
        for p in [5, 10] {
            assert_eq!(grad[p], [0.0; 3], "pixel {p} gets no gradient");
            let mut moved = pred.clone();
            moved[p] = [9.0; 3];
            let mut g2 = Vec::new();
            assert_eq!(image_loss(&moved, &target, &agree, w, h, &mut g2), base, "pixel {p} moves the loss");
        }
        let eps = 1e-3f32;
        for p in [0, 3, 6, 11] {
            for c in 0..3 {
                let (mut up, mut down) = (pred.clone(), pred.clone());
                up[p][c] += eps;
                down[p][c] -= eps;
                let mut g = Vec::new();
                let fd = (image_loss(&up, &target, &agree, w, h, &mut g)
                    - image_loss(&down, &target, &agree, w, h, &mut g))
                    / (2.0 * eps as f64);
                assert!(
                    (fd - grad[p][c] as f64).abs() < 1e-3 * (1.0 + fd.abs()),
                    "pixel {p} ch {c}: {fd} vs {}",
                    grad[p][c]
                );
            }
        }
    }

    /// The exposure weight reads only the silhouette, puts an image and the same image k×
    /// brighter on one scale (the loss of prediction and target both × k is unchanged), and
    /// floors a dark target.
    #[test]
    fn exposure_weight_is_the_metric_scale() {
        let (w, h) = (20, 10);
        let target: Vec<[f32; 4]> = (0..w * h)
            .map(|p| {
                let v = 0.01 * (p % 100) as f32;
                // Outside the silhouette the values are far brighter: they must not count.
                if p < 100 {
                    [v, v, v, 1.0]
                } else {
                    [50.0, 50.0, 50.0, 0.0]
                }
            })
            .collect();
        // Inside: 0.00 .. 0.99, each thrice; the 99th percentile of 300 values is 0.99.
        let wt = exposure_weight(&target);
        assert!((wt - 1.0 / (0.99f32 * 0.99)).abs() < 1e-3, "{wt}");
        let pred: Vec<[f32; 3]> = target.iter().map(|p| [p[0] * 1.1, p[1] * 0.9, p[2] + 0.02]).collect();
        let agree =
            silhouette_agreement(&vec![1.0; 100].into_iter().chain(vec![0.0; 100]).collect::<Vec<_>>(), &target);
        let mut g = Vec::new();
        let base = wt as f64 * image_loss(&pred, &target, &agree, w, h, &mut g);
        for k in [0.01f32, 7.0, 300.0] {
            let tk: Vec<[f32; 4]> = target.iter().map(|p| [p[0] * k, p[1] * k, p[2] * k, p[3]]).collect();
            let pk: Vec<[f32; 3]> = pred.iter().map(|p| p.map(|v| v * k)).collect();
            let lk = exposure_weight(&tk) as f64 * image_loss(&pk, &tk, &agree, w, h, &mut g);
            assert!((lk / base - 1.0).abs() < 1e-3, "k {k}: {lk} vs {base}");
        }
        let dark: Vec<[f32; 4]> = target.iter().map(|p| [0.0, 0.0, 0.0, p[3]]).collect();
        assert_eq!(exposure_weight(&dark), 1.0 / (EXPOSURE_FLOOR * EXPOSURE_FLOOR));
        let empty: Vec<[f32; 4]> = target.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
        assert_eq!(exposure_weight(&empty), 1.0 / (EXPOSURE_FLOOR * EXPOSURE_FLOOR));
        assert_eq!(LossSpace::parse("exposure"), Ok(LossSpace::Exposure));
        assert!(LossSpace::parse("exposed").unwrap_err().to_string().contains("exposure"));
    }
}
