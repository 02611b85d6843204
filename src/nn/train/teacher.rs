//! The OLAT teacher's training: light-stage frames and their lights, cached frame geometry,
//! the per-light forward pass, held-out pairs and the training loop.

use super::loss::{image_loss, neg_weight, silhouette_agreement};
use super::run::{bar, checkpoint, end_step, finish, lr_at, report_held, resume, smooth, TrainOptions};
use crate::capture::format::{Capture, Lit};
use crate::frame::Prepared;
use crate::math::Rng;
use crate::nn::geom::{FrameGeom, Geoms, LinearView};
use crate::nn::inputs::{upsample, upsample_adjoint, Light};
use crate::nn::net::NetSpec;
use crate::nn::net::{tensor4, to_vec};
use crate::nn::teacher::Teacher;
use crate::nn::NnError;
use burn::optim::GradientsParams;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use glam::Vec3A;
use std::collections::HashMap;
use std::time::Instant;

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
    bases: Vec<Option<crate::nn::teacher::LightsBase>>,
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
