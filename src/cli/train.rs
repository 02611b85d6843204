//! `relit train`: the OLAT teacher from a light-stage capture, the students from teacher
//! renders or the path tracer's.

use super::load_subject;
use crate::frame::Prepared;
use crate::subject::Tier;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Subcommand, Debug)]
pub enum TrainCmd {
    /// The OLAT teacher, from the grouped-light frames of a light-stage capture.
    Teacher(TrainArgs),
    /// The student and its baselines, from teacher renders under training envmaps.
    Student {
        #[command(flatten)]
        common: TrainArgs,
        /// Which variants: all, or a comma list of student, no_spec, no_vis, dram.
        #[arg(long, default_value = "all")]
        variant: String,
        /// Teacher renders in the training set (one pose, envmap and eye each).
        #[arg(long)]
        samples: Option<usize>,
        /// Training envmaps (the fixed split's train half).
        #[arg(long, default_value_t = 24)]
        envmaps: usize,
        /// Teacher light budget: share of each envmap's energy kept. 1 (every grid light)
        /// gives targets that hold all of the envmap's light; below it, a texel lit only by
        /// the dropped cells gets nothing.
        #[arg(long, default_value_t = 1.0)]
        share: f32,
        /// Every N-th training sample is a two-hand scene (a right hand beside a mirrored
        /// train-split left hand); 0: one hand only. Teacher targets only.
        #[arg(long, default_value_t = 4)]
        pair_every: usize,
        /// What the students match: `teacher` renders (the paper's protocol), the light
        /// stage's `reference` path tracer (image loss through the march; one-hand
        /// captures), or `teacher+reference`: both sets (each cached on its own), every loss
        /// in image space, held out against the path tracer. Use another `--out` for weights
        /// not trained on the teacher alone.
        #[arg(long, default_value = "teacher")]
        targets: String,
        /// Samples per pixel of reference targets.
        #[arg(long, default_value_t = 16)]
        spp: u32,
        /// Where the loss against teacher targets is taken: `texel` (every chart texel alike,
        /// the paper's protocol), `seen` (the chart texels the sample's camera sees: the
        /// teacher's colour for the others is unchecked extrapolation) or `image` (teacher and
        /// student texels rendered through the sample's march, so texels count by how much of
        /// the picture they make; the shipped students' recipe: Table 2 measures pictures,
        /// and the teacher's texels are only constrained through them) or `exposure` (the
        /// image loss with each picture scaled by its target's 99th percentile, as `relit
        /// eval` scales every picture, instead of by the envmap's energy). Reference
        /// targets are always image-space (`image` unless `exposure`). Use another `--out`
        /// per choice: a checkpoint resumes whatever the directory holds.
        #[arg(long, default_value = "image")]
        loss: String,
        /// Also write `NAME.samples.csv`: every training and held-out sample's loss (in the
        /// run's loss space) under its physics base and under the trained weights, with
        /// what drew it (frame, hand, camera, envmap yaw and energy), worst first: which
        /// samples a run cannot fit.
        #[arg(long)]
        sample_losses: bool,
        /// The features' sharp lights (the `sharp` knob, 0..=16): the light grid's K
        /// brightest cells shaded per texel. The weights record it, and every render with
        /// them uses it unless its knobs say otherwise. The cached targets serve any value.
        #[arg(long, default_value_t = 0)]
        sharp: usize,
    },
}

#[derive(Args, Debug, Clone)]
pub struct TrainArgs {
    /// Light-stage capture directory (`relit capture synth`).
    #[arg(long, env = "RELIT_CAPTURE")]
    pub capture: PathBuf,
    /// Where weights, checkpoints and loss curves go.
    #[arg(long, default_value = "models/default/lite")]
    pub out: PathBuf,
    #[arg(long, default_value = "lite")]
    pub tier: String,
    /// `quick` (a smoke run) or `default` (the shipped weights' recipe).
    #[arg(long, default_value = "default")]
    pub preset: String,
    /// Override the preset's step count.
    #[arg(long)]
    pub steps: Option<usize>,
    /// Stop after this step with a checkpoint (train in slices); the same command without it,
    /// or with a later one, goes on exactly where it stopped (weights, Adam, schedule).
    #[arg(long)]
    pub stop_at: Option<usize>,
    #[arg(long)]
    pub lr: Option<f64>,
    /// Students' image-space losses: bound each sample's pull on the weights at this loss
    /// (its gradient scaled by cap/loss beyond it; see `--sample-losses` for what a run's
    /// samples score). Unset: every sample at full weight.
    #[arg(long)]
    pub sample_cap: Option<f64>,
    /// Start from these weights (a fine-tune: this run's schedule from step 0, Adam fresh)
    /// when `--out` holds no checkpoint of the run yet. Same architecture; the students'
    /// sharp lights may differ.
    #[arg(long)]
    pub init: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl TrainArgs {
    /// (steps, learning rate) of the preset, with overrides.
    pub fn schedule(&self, default_steps: usize) -> Result<(usize, f64)> {
        let (steps, lr) = match self.preset.as_str() {
            "quick" => (20, 1e-3),
            "default" => (default_steps, 1e-3),
            p => bail!("`preset` must be quick or default, got {p:?}"),
        };
        let steps = self.steps.unwrap_or(steps);
        if steps == 0 || steps > 1_000_000 {
            bail!("`steps` must be in 1..=1000000, got {steps}");
        }
        if let Some(s) = self.stop_at {
            if s == 0 || s > steps {
                bail!("`stop_at` must be in 1..={steps} (the run's steps), got {s}");
            }
        }
        let lr = self.lr.unwrap_or(lr);
        if !(lr > 0.0 && lr < 1.0) {
            bail!("`lr` must be in (0, 1), got {lr}");
        }
        Ok((steps, lr))
    }
}

fn run_train_teacher(a: &TrainArgs) -> Result<()> {
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let (steps, lr) = a.schedule(TEACHER_STEPS)?;
    let cap = crate::capture::format::Capture::open(&a.capture)?;
    if cap.manifest.subject.sha256 != subject.content_hash() {
        bail!(
            "capture {} was rendered from subject {} ({}), not this one",
            a.capture.display(),
            cap.manifest.subject.name,
            cap.manifest.subject.sha256
        );
    }
    let prepared = Prepared::new(subject, tier);
    let spec = crate::nn::teacher::spec(prepared.spec.uv_res);
    let opts = crate::nn::train::TrainOptions {
        steps,
        lr,
        seed: a.seed,
        out: a.out.clone(),
        name: "teacher".into(),
        checkpoint_every: 50,
        progress: !a.quiet,
        stop_at: a.stop_at,
        sample_cap: None,
        init: a.init.clone(),
    };
    if let Some(c) = a.sample_cap {
        bail!("`sample-cap` bounds the students' image losses; the teacher trains on texels (got {c})");
    }
    let dev = burn::tensor::Device::default();
    crate::nn::train::train_teacher(&prepared, &cap, spec, &opts, &dev).map_err(anyhow::Error::msg)?;
    report_trained(&opts);
    Ok(())
}

fn run_train_student(
    a: &TrainArgs,
    variant: &str,
    samples: Option<usize>,
    envmaps: usize,
    share: f32,
    pair_every: usize,
    (targets, space, sample_losses, sharp): (crate::nn::train::Targets, crate::nn::train::LossSpace, bool, usize),
) -> Result<()> {
    use crate::nn::student::Variant;
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let (steps, lr) = a.schedule(STUDENT_STEPS)?;
    let samples = samples.unwrap_or(if a.preset == "quick" { 4 } else { STUDENT_SAMPLES });
    if sharp > crate::features::sharp::MAX_SHARP {
        bail!("`sharp` must be in 0..={}, got {sharp}", crate::features::sharp::MAX_SHARP);
    }
    if samples == 0 || envmaps == 0 || !(share > 0.0 && share <= 1.0) {
        bail!("`samples` and `envmaps` must be > 0 and `share` in (0, 1], got {samples}, {envmaps}, {share}");
    }
    let variants: Vec<Variant> = if variant == "all" {
        Variant::ALL.to_vec()
    } else {
        variant.split(',').map(Variant::parse).collect::<Result<_, _>>().map_err(anyhow::Error::msg)?
    };
    let cap = crate::capture::format::Capture::open(&a.capture)?;
    let prepared = Prepared::new(subject, tier);
    let dev = burn::tensor::Device::default();
    let tpath = a.out.join("teacher.safetensors");
    use crate::nn::train::Targets;
    let teacher = if matches!(targets, Targets::Teacher | Targets::Mixed { .. }) {
        let (tspec, tnet) =
            crate::nn::weights::load(&tpath, &dev).with_context(|| "train the teacher first (relit train teacher)")?;
        Some(crate::nn::teacher::Teacher::new(tspec, tnet, dev.clone()))
    } else {
        None
    };
    let t0 = std::time::Instant::now();
    // The targets are cached beside the weights, keyed by everything they depend on.
    let teacher_bytes = if teacher.is_some() { std::fs::read(&tpath)? } else { Vec::new() };
    let manifest = std::fs::read(a.capture.join("capture.json")).unwrap_or_default();
    // A tenth as many held-out samples (test-split poses), logged and never trained on.
    let heldout = (samples / 10).max(1);
    let key = |targets: Targets| -> String {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        if targets == Targets::Teacher {
            h.update(&teacher_bytes);
            // How the teacher lights envmaps (its lights at the cells' energy centroids, its
            // base over each cell's parts; neither before): renders made otherwise differ.
            h.update(b"/");
            h.update(crate::nn::teacher::ENVMAP_LIGHTING.as_bytes());
        }
        h.update(&manifest);
        // Not the counts: each sample is drawn from its index and role, so a cache made
        // with fewer samples is a prefix of this run's set (`nn::train::Cached`).
        h.update(format!("{envmaps}/{share}/{}/{}{}", a.seed, tier.name(), targets.key()).as_bytes());
        if pair_every > 0 {
            h.update(format!("/pairs/{pair_every}").as_bytes());
        }
        // The envmap sets' generator: studios gained an azimuth (v2).
        h.update(b"/sets-v2");
        h.update(crate::nn::train::CACHE_LAYOUT.as_bytes());
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    };
    let set = |targets: Targets, file: &str| {
        let dopts = crate::nn::train::DataOptions {
            samples,
            heldout,
            envmaps,
            share,
            pair_every,
            seed: a.seed,
            progress: !a.quiet,
            targets,
            cache: Some((a.out.join(file), key(targets))),
            sharp,
        };
        crate::nn::train::student_data(&prepared, &cap, teacher.as_ref(), &dopts).map_err(anyhow::Error::msg)
    };
    // A mixed run keeps each part's cache where a run of that kind alone keeps it, the
    // reference part under another name (`--out` holds one run's weights, so a directory
    // that held a reference-only run has its images in student_data.bin).
    let data = match targets {
        Targets::Mixed { spp } => crate::nn::train::StudentData::mixed(
            set(Targets::Teacher, "student_data.bin")?,
            set(Targets::Reference { spp }, "student_data.reference.bin")?,
        )
        .map_err(anyhow::Error::msg)?,
        t => set(t, "student_data.bin")?,
    };
    eprintln!("training set: {} samples ({targets:?}) in {:.1} s", data.samples.len(), t0.elapsed().as_secs_f64());
    for v in variants {
        let opts = crate::nn::train::TrainOptions {
            steps,
            lr,
            seed: a.seed,
            out: a.out.clone(),
            name: v.name().into(),
            checkpoint_every: 50,
            progress: !a.quiet,
            stop_at: a.stop_at,
            sample_cap: a.sample_cap,
            init: a.init.clone(),
        };
        let trained =
            crate::nn::train::train_student(&prepared, &data, v, space, &opts, &dev).map_err(anyhow::Error::msg)?;
        report_trained(&opts);
        if data.heldout > 0 {
            // Held-out loss in both spaces, for physics (a fresh net: its physics base) and
            // the trained net: the texel loss can fall while the pictures get worse.
            let spec = trained.spec.clone();
            let fresh = crate::nn::student::Student {
                variant: v,
                net: crate::nn::net::Net::new(&spec, &dev),
                spec,
                dev: dev.clone(),
            };
            let p = crate::nn::train::heldout_losses(&prepared, &data, &fresh).map_err(anyhow::Error::msg)?;
            let t = crate::nn::train::heldout_losses(&prepared, &data, &trained).map_err(anyhow::Error::msg)?;
            if sample_losses {
                let path = opts.path(".samples.csv");
                let csv = crate::nn::train::sample_losses_csv(&prepared, &data, &fresh, &trained, space);
                crate::encode::write_atomic(&path, csv.as_bytes())?;
                eprintln!("wrote {}", path.display());
            }
            match (p.texel.zip(t.texel), p.seen.zip(t.seen)) {
                (Some((pt, tt)), Some((ps, ts))) => say!(
                    "{}: held-out loss (texel / seen texels / image): physics {pt:.4e} / {ps:.4e} / {:.4e}, \
                     trained {tt:.4e} / {ts:.4e} / {:.4e} ({:.2}x / {:.2}x / {:.2}x physics)",
                    v.name(),
                    p.image,
                    t.image,
                    tt / pt,
                    ts / ps,
                    t.image / p.image
                ),
                // Reference held-out samples are images: there is no texel loss to report.
                _ => say!(
                    "{}: held-out image loss against the path tracer: physics {:.4e}, trained {:.4e} ({:.2}x physics)",
                    v.name(),
                    p.image,
                    t.image,
                    t.image / p.image
                ),
            }
        }
    }
    Ok(())
}

fn report_trained(opts: &crate::nn::train::TrainOptions) {
    match opts.stop_at.filter(|&s| s < opts.steps) {
        Some(s) => say!(
            "{}: stopped at step {s} of {} (checkpoint {}); run the same command to go on",
            opts.name,
            opts.steps,
            opts.path(".ckpt.safetensors").display()
        ),
        None => say!("wrote {}", opts.path(".safetensors").display()),
    }
}

/// Steps and teacher renders of the shipped students' recipe.
pub const STUDENT_STEPS: usize = 500;
pub const STUDENT_SAMPLES: usize = 320;

/// Steps of the shipped teacher's recipe.
pub const TEACHER_STEPS: usize = 2000;

pub fn run(cmd: TrainCmd) -> Result<()> {
    match cmd {
        TrainCmd::Teacher(a) => run_train_teacher(&a),
        TrainCmd::Student {
            common,
            variant,
            samples,
            envmaps,
            share,
            pair_every,
            targets,
            spp,
            loss,
            sample_losses,
            sharp,
        } => {
            let targets = crate::nn::train::Targets::parse(&targets, spp).map_err(anyhow::Error::msg)?;
            let space = crate::nn::train::LossSpace::parse(&loss).map_err(anyhow::Error::msg)?;
            run_train_student(
                &common,
                &variant,
                samples,
                envmaps,
                share,
                pair_every,
                (targets, space, sample_losses, sharp),
            )
        }
    }
}
