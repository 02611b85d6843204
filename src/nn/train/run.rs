//! A run's infrastructure: its options, checkpoints that resume it exactly (weights, step,
//! Adam's moments, loss curves), its progress bar, learning-rate schedule and files.

use crate::nn::net::{Net, NetSpec};
use crate::nn::weights;
use crate::nn::NnError;
use burn::optim::AdamConfig;
use burn::tensor::Device;
use std::path::{Path, PathBuf};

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
    /// Start from these weights instead of fresh ones (a fine-tune: step 0 of this run's
    /// schedule, Adam's moments fresh) when the run has no checkpoint yet; a checkpoint
    /// resumes as always. They must be of the run's architecture; what they were trained on
    /// (`NetSpec::sharp`) may differ.
    pub init: Option<PathBuf>,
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
pub(super) struct Curves {
    pub(super) train: Curve,
    /// Loss on samples the run never trains on, at each checkpoint.
    pub(super) held: Curve,
}

pub(super) fn resume(
    opts: &TrainOptions,
    spec: &NetSpec,
    dev: &Device,
) -> Result<(Net, usize, Curves, Optim), NnError> {
    let ck = opts.path(".ckpt.safetensors");
    let step_file = opts.path(".ckpt.step");
    let csv = opts.path(".loss.csv");
    let fresh = AdamConfig::new().init();
    if ck.exists() {
        let bytes = std::fs::read(&ck).map_err(NnError::io(&ck))?;
        let (s, net) = weights::from_bytes(&bytes, &ck.display().to_string(), dev)?;
        if (NetSpec { sharp: spec.sharp, ..s.clone() }) == *spec && s.sharp != spec.sharp {
            return Err(NnError::Checkpoint {
                path: ck.clone(),
                msg: format!(
                    "was trained on features with {} sharp lights, this run computes {}; remove it to start over",
                    s.sharp, spec.sharp
                ),
            });
        }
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
    } else if let Some(init) = &opts.init {
        let bytes = std::fs::read(init).map_err(NnError::io(init))?;
        let (s, net) = weights::from_bytes(&bytes, &init.display().to_string(), dev)?;
        if (NetSpec { sharp: spec.sharp, ..s }) != *spec {
            return Err(NnError::Checkpoint {
                path: init.clone(),
                msg: "init: these weights are of another architecture than the run's".into(),
            });
        }
        Ok((net, 0, Curves::default(), fresh))
    } else {
        dev.seed(opts.seed);
        Ok((Net::new(spec, dev), 0, Curves::default(), fresh))
    }
}

/// `meta`: fields besides the step and the parameter ids (a student's loss, for one).
pub(super) fn checkpoint(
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
    crate::nn::plot::loss_png(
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
pub(super) fn finish(
    opts: &TrainOptions,
    spec: &NetSpec,
    net: &Net,
    end: usize,
    dev: &Device,
) -> Result<(NetSpec, Net), NnError> {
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
pub(super) fn report_held(opts: &TrainOptions, curves: &Curves) {
    if let (Some(first), Some(last)) = (curves.held.first(), curves.held.last()) {
        eprintln!(
            "{}: held-out loss {:.4e} at step {} → {:.4e} at step {}",
            opts.name, first.1, first.0, last.1, last.0
        );
    }
}

/// The last step this invocation runs (exclusive).
pub(super) fn end_step(opts: &TrainOptions) -> usize {
    opts.stop_at.map_or(opts.steps, |s| s.min(opts.steps))
}

pub(super) fn smooth(c: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
    c.chunks(k.max(1)).map(|w| (w[w.len() / 2].0, w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64)).collect()
}

pub(super) fn bar(opts: &TrainOptions, total: usize, start: usize) -> indicatif::ProgressBar {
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

/// Cosine decay to a tenth of `lr`.
pub fn lr_at(lr: f64, step: usize, total: usize) -> f64 {
    let t = (step as f64 / total.max(1) as f64).min(1.0);
    lr * (0.1 + 0.9 * 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
}

/// The default output directory of trained weights for a subject tier.
pub fn weights_dir(root: &Path, tier: &str) -> PathBuf {
    root.join(tier)
}
