//! The students' training: the loss per sample through its views, held-out losses per
//! sample, and the training loop.

use super::data::{StudentData, StudentSample, PAIR_KEY};
use super::loss::{exposure_weight, image_loss, neg_weight, silhouette_agreement, LossSpace};
use super::run::{bar, checkpoint, end_step, finish, lr_at, report_held, resume, smooth, TrainOptions};
use crate::frame::Prepared;
use crate::math::Rng;
use crate::nn::geom::{Geoms, LinearView};
use crate::nn::net::Net;
use crate::nn::net::{tensor4, to_vec};
use crate::nn::weights;
use crate::nn::NnError;
use burn::optim::GradientsParams;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use std::collections::HashMap;
use std::time::Instant;

/// The loss of `student` on `chosen` samples (a batch) and its value: texel MSE of colour / s
/// against teacher targets over the texels on a chart, or the image loss through each
/// sample's linear march for reference targets; plus `lam` × the negative-colour penalty.
#[allow(clippy::too_many_arguments)]
fn student_loss(
    prepared: &Prepared,
    data: &StudentData,
    geoms: &Geoms,
    student: &crate::nn::student::Student,
    chosen: &[&StudentSample],
    space: LossSpace,
    lam: f64,
    cap: Option<f64>,
    views: &mut HashMap<(usize, usize), LinearView>,
) -> (Tensor<1>, f64) {
    let image_space = space.is_image();
    use crate::nn::student::inputs;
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
    let refs: Vec<&crate::nn::student::Inputs> = batch.iter().collect();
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
    student: &crate::nn::student::Student,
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
    physics: &crate::nn::student::Student,
    trained: &crate::nn::student::Student,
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

/// A student's held-out loss in each space; the texel spaces are None for reference targets
/// (images only: there are no target texels to compare).
#[derive(Clone, Copy, Debug)]
pub struct HeldOut {
    pub texel: Option<f64>,
    pub seen: Option<f64>,
    pub image: f64,
}

/// The loss of `student` on `data`'s held-out samples in each space. A fresh student is its
/// physics base, so this also measures physics (what the training logs at step 0).
pub fn heldout_losses(
    prepared: &Prepared,
    data: &StudentData,
    student: &crate::nn::student::Student,
) -> Result<HeldOut, NnError> {
    let held: Vec<&StudentSample> =
        data.samples[data.samples.len() - data.heldout.min(data.samples.len())..].iter().collect();
    if held.is_empty() {
        return Err(NnError::data("student data: no held-out samples"));
    }
    let geoms = Geoms::new(prepared);
    let mut views = HashMap::new();
    let mut texel =
        |space| held[0].image.is_empty().then(|| mean_loss(prepared, data, &geoms, student, &held, space, &mut views));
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
    variant: crate::nn::student::Variant,
    space: LossSpace,
    opts: &TrainOptions,
    dev: &Device,
) -> Result<crate::nn::student::Student, NnError> {
    use crate::nn::student::Student;
    let [rows, cols] = prepared.spec.env;
    let mut spec = variant.spec(prepared.spec.uv_res, rows * cols);
    // The weights record the sharp lights of the features they learn from, so that every
    // render with them computes the same (DRAM has no features; without visibility there
    // is nothing to sharpen).
    if variant.visibility() && spec.physics_base {
        spec.sharp = data.sharp;
    }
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
