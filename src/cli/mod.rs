//! Command-line interface (clap). Every flag has an env fallback `RELIT_…`; the defaults run
//! the embedded subject with no files at all.

pub mod bench;
pub mod client;
pub mod gpu_bench;
pub mod iou;
pub mod scale;
pub mod texture;
pub mod trade;

use crate::envmap::{procedural, Envmap, LightGrid};
use crate::features::shading::ShadingGrid;
use crate::frame::scene::{arrange, camera_preset, Hands};
use crate::frame::{Prepared, Renderer, Timings};
use crate::math::Side;
use crate::subject::pose::{Pose, PoseFile};
use crate::subject::{Subject, Tier};
use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `println!` for reports: a closed stdout (`relit render … | head`) loses the report, never
/// the work (Rust's `println!` panics on a broken pipe). Files are written before reports.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

#[derive(Parser, Debug)]
#[command(name = "relit", version, about = "Neural relighting of articulated hands (RelightableHands)")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a relit hand to PNG (and optionally EXR / depth).
    Render(Box<RenderArgs>),
    /// Subject tools: import a skinned glTF hand, export the default one, describe a subject.
    #[command(subcommand)]
    Subject(SubjectCmd),
    /// Per-stage latency medians and knob errors (a benchmark, never a test).
    Bench(crate::cli::bench::BenchArgs),
    /// The synthetic light stage: write, inspect and extend captures.
    #[command(subcommand)]
    Capture(CaptureCmd),
    /// Serve relit hands over gRPC (health, reflection; Prometheus metrics on their own port).
    Serve(ServeArgs),
    /// Stream a moving hand to a server and save the frames it sends back.
    Client(ClientArgs),
    /// Train the networks: the OLAT teacher from a capture, the students from teacher renders.
    #[command(subcommand)]
    Train(TrainCmd),
    /// Table 2 and Figure 7: every method against the teacher and the ground truth.
    Eval(EvalArgs),
    /// The OLAT teacher: offline high-quality renders under an envmap (sum over its lights).
    #[command(subcommand)]
    Teacher(TeacherCmd),
    /// Write a procedural envmap as EXR.
    Envmap {
        /// Preset (sky, studio, random, uniform, black, with `:key=value,...`).
        #[arg(long, env = "RELIT_ENVMAP", default_value = "sky")]
        envmap: String,
        #[arg(long)]
        out: PathBuf,
    },
}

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
    },
}

#[derive(Subcommand, Debug)]
pub enum TeacherCmd {
    /// Render with the teacher (the render flags; `--weights` names teacher weights).
    Render {
        #[command(flatten)]
        render: Box<RenderArgs>,
        /// Light budget: keep the brightest grid cells up to this share of the envmap's energy.
        #[arg(long, default_value_t = 1.0)]
        share: f32,
        #[arg(long)]
        quiet: bool,
    },
}

fn run_teacher_render(a: &RenderArgs, share: f32, quiet: bool) -> Result<()> {
    use crate::nn::teacher;
    if !(share > 0.0 && share <= 1.0) {
        bail!("`share` must be in (0, 1], got {share}");
    }
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let hands = Hands::parse(&a.hands).map_err(anyhow::Error::msg)?;
    let mut posed = Vec::new();
    for side in hands.sides() {
        posed.push((side, load_pose(&a.pose, &subject, side)?));
    }
    let env = load_envmap(&a.envmap)?;
    let scene = arrange(&subject, &posed, 0.0);
    let camera = camera_preset(&a.camera, &subject, &scene, a.width, a.height)?;
    let prepared = Arc::new(Prepared::new(subject.clone(), tier));
    let t = match &a.weights {
        Some(p) => {
            let dev = burn::tensor::Device::default();
            let (spec, net) = crate::nn::weights::load(p, &dev)?;
            if spec.kind != crate::nn::net::NetKind::Teacher {
                bail!("{}: not teacher weights ({:?})", p.display(), spec.kind);
            }
            teacher::Teacher::new(spec, net, dev)
        }
        None => crate::nn::shipped::teacher(&prepared)
            .context("no shipped teacher for this subject and tier: pass --weights FILE (relit train teacher)")?,
    };
    let spec = prepared.spec;
    let grid = LightGrid::from_envmap(&env, spec.env[0], spec.env[1], a.yaw, 1);
    let pb = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(0) };
    pb.set_style(
        indicatif::ProgressStyle::with_template("teacher [{bar:30}] {pos}/{len} lights, {elapsed} elapsed, eta {eta}")
            .expect("template")
            .progress_chars("=> "),
    );
    let t0 = std::time::Instant::now();
    let mut image = crate::mvp::march::Image::default();
    let step = render_knobs(a)?.step;
    let mut progress = |d: usize, n: usize| {
        pb.set_length(n as u64);
        pb.set_position(d as u64);
        true
    };
    let device = crate::frame::DeviceChoice::parse(&a.device)?;
    let (r, on) = match crate::gpu::open(device)? {
        None => (
            teacher::render_image(&t, &prepared, &scene, &grid, share, &camera, step, &mut image, &mut progress)
                .map_err(anyhow::Error::from),
            "cpu".to_string(),
        ),
        Some((g, k)) => {
            let on = format!("gpu: {}", g.info.name);
            let px = (camera.width * camera.height) as usize;
            let mut gt = crate::gpu::teacher::GpuTeacher::new(Arc::new(g), Arc::new(k), prepared.clone(), &t, px)?;
            (
                gt.render_image(&scene, &grid, share, &camera, step, &mut image, &mut progress)
                    .map_err(anyhow::Error::from),
                on,
            )
        }
    };
    let r = r?.expect("never cancelled");
    pb.finish_and_clear();
    let wrote = write_outputs(a, &image)?;
    say!("device: {on}");
    say!(
        "teacher: {} lights of {} ({:.1}% of the envmap's energy), {} hand(s), {:.2} s",
        r.lights,
        r.cells,
        r.kept * 100.0,
        scene.len(),
        t0.elapsed().as_secs_f64()
    );
    say_wrote(&wrote);
    Ok(())
}

#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Ground-truth captures (`relit capture envgt`) as NAME=DIR, e.g. right=gt-r,left=gt-l,both=gt-b.
    #[arg(long, value_delimiter = ',', required = true)]
    pub captures: Vec<String>,
    /// Directory with teacher.safetensors and the students' weights.
    #[arg(long, default_value = "models/default/lite")]
    pub models: PathBuf,
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    #[arg(long, default_value = "lite")]
    pub tier: String,
    /// Cameras per (pose, envmap).
    #[arg(long, default_value_t = 4)]
    pub cameras: usize,
    /// Teacher light budget (share of envmap energy kept).
    #[arg(long, default_value_t = 1.0)]
    pub share: f32,
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
    /// Also score the teacher's direct-light physics shadowed by the coarse meshes (a ray per
    /// texel and light; slower): with the "direct light" and "physics only" rows it splits the
    /// students' physics gap into shading and shadowing.
    #[arg(long)]
    pub decompose: bool,
}

fn run_eval(a: &EvalArgs) -> Result<()> {
    use crate::nn::student::{Student, Variant};
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    if a.cameras == 0 || !(a.share > 0.0 && a.share <= 1.0) {
        bail!("`cameras` must be > 0 and `share` in (0, 1], got {} and {}", a.cameras, a.share);
    }
    let mut caps = Vec::new();
    for c in &a.captures {
        let Some((name, dir)) = c.split_once('=') else { bail!("`captures` entries are NAME=DIR, got {c:?}") };
        caps.push((name.to_string(), crate::capture::format::Capture::open(Path::new(dir))?));
    }
    let prepared = Arc::new(Prepared::new(subject, tier));
    let dev = burn::tensor::Device::default();
    let (tspec, tnet) = crate::nn::weights::load(&a.models.join("teacher.safetensors"), &dev)?;
    let teacher = crate::nn::teacher::Teacher::new(tspec, tnet, dev.clone());
    let mut students = Vec::new();
    for v in Variant::ALL {
        let p = a.models.join(format!("{}.safetensors", v.name()));
        if p.exists() {
            let (spec, net) = crate::nn::weights::load(&p, &dev)?;
            students.push(Student { variant: v, spec, net, dev: dev.clone() });
        } else {
            eprintln!("skipping {}: {} not found", v.label(), p.display());
        }
    }
    std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
    let opts =
        crate::nn::eval::EvalOptions { cameras: a.cameras, share: a.share, progress: !a.quiet, decompose: a.decompose };
    let t0 = std::time::Instant::now();
    let table =
        crate::nn::eval::evaluate(&prepared, &caps, &teacher, &students, &opts, &a.out).map_err(anyhow::Error::msg)?;
    let md = format!(
        "# Table 2 (relit, {} tier)\n\n{} images: held-out poses × held-out envmaps × {} cameras; teacher with {:.0} lights per envmap on average (budget {}).\n{}",
        a.tier,
        table.images,
        a.cameras,
        table.teacher_lights.0 as f64 / table.teacher_lights.1.max(1) as f64,
        a.share,
        table.markdown()
    );
    crate::encode::write_atomic(&a.out.join("table2.md"), md.as_bytes())?;
    crate::encode::write_atomic(&a.out.join("table2.csv"), table.csv().as_bytes())?;
    let bd =
        format!("# Where the error sits ({} tier, the images of table2.md)\n\n{}", a.tier, table.breakdown_markdown());
    crate::encode::write_atomic(&a.out.join("error_breakdown.md"), bd.as_bytes())?;
    crate::encode::write_atomic(&a.out.join("per_image.csv"), table.per_image_csv().as_bytes())?;
    say!("{md}\n{bd}");
    eprintln!(
        "eval: {:.1} s; wrote {}/table2.md, table2.csv, error_breakdown.md, per_image.csv, figure7_*.png",
        t0.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(())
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
    (targets, space, sample_losses): (crate::nn::train::Targets, crate::nn::train::LossSpace, bool),
) -> Result<()> {
    use crate::nn::student::Variant;
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let (steps, lr) = a.schedule(STUDENT_STEPS)?;
    let samples = samples.unwrap_or(if a.preset == "quick" { 4 } else { STUDENT_SAMPLES });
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
            say!(
                "{}: held-out loss (texel / seen texels / image): physics {:.4e} / {:.4e} / {:.4e}, trained \
                 {:.4e} / {:.4e} / {:.4e} ({:.2}x / {:.2}x / {:.2}x physics)",
                v.name(),
                p.texel,
                p.seen,
                p.image,
                t.texel,
                t.seen,
                t.image,
                t.texel / p.texel,
                t.seen / p.seen,
                t.image / p.image
            );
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

#[derive(Args, Debug, Clone)]
pub struct ServeArgs {
    #[arg(long, env = "RELIT_LISTEN", default_value = "127.0.0.1:50051")]
    pub listen: std::net::SocketAddr,
    /// Prometheus metrics address ("off" to disable).
    #[arg(long, env = "RELIT_METRICS_LISTEN", default_value = "127.0.0.1:9464")]
    pub metrics_listen: String,
    /// Serve the browser viewer here: its page at http://ADDR/ and the same services over
    /// gRPC-Web (README, "See it in a browser"). Off unless given.
    #[arg(long, env = "RELIT_WEB_LISTEN")]
    pub web_listen: Option<std::net::SocketAddr>,
    /// A `Host` name (or host:port) the web listener answers to besides its own address
    /// (repeatable; requests naming any other are refused, against DNS rebinding).
    #[arg(long)]
    pub web_allowed_host: Vec<String>,
    #[arg(long, env = "RELIT_MAX_SESSIONS", default_value_t = 16)]
    pub max_sessions: usize,
    /// Most sessions one client (peer address) may hold open at once; more are refused
    /// RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_SESSIONS_PER_CLIENT", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub max_sessions_per_client: u32,
    /// Close a stream that sends no message for this many seconds (DEADLINE_EXCEEDED),
    /// freeing its session slot.
    #[arg(long, env = "RELIT_IDLE_TIMEOUT_S", default_value_t = 10.0)]
    pub idle_timeout_s: f64,
    /// Admit streams while their frame rates (OpenSession.fps) × measured worker time per
    /// frame fit this share of the workers; beyond it `open` gets RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_LOAD", default_value_t = 0.85)]
    pub max_load: f64,
    /// Most memory one envmap upload's decode may hold (the decoder's buffer plus the kept
    /// map, checked from the header before anything is allocated), MiB.
    #[arg(long, env = "RELIT_DECODE_BUDGET_MIB", default_value_t = 512)]
    pub decode_budget_mib: usize,
    /// Envmap decodes running at once; more uploads wait up to 10 s for a turn, then get
    /// RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_DECODES", default_value_t = 2)]
    pub max_decodes: usize,
    /// Most memory the uploaded envmaps kept for sessions may hold (oldest evicted first), MiB.
    #[arg(long, env = "RELIT_UPLOAD_CACHE_MIB", default_value_t = 256)]
    pub upload_cache_mib: usize,
    /// Texels per second one client's envmap uploads may decode: each client may decode one
    /// largest map (16384×8192) at once, then this many texels a second (a map already kept
    /// costs nothing); beyond it an upload gets RESOURCE_EXHAUSTED saying when to retry.
    #[arg(long, env = "RELIT_UPLOAD_TEXELS_PER_S", default_value_t = 1e6)]
    pub upload_texels_per_s: f64,
    /// Most MiB one reply may carry: a session whose views (or texture) could exceed it is
    /// refused at `open` with RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_REPLY_MIB", default_value_t = 64)]
    pub max_reply_mib: usize,
    /// Concurrent HTTP/2 streams per connection.
    #[arg(long, env = "RELIT_MAX_STREAMS_PER_CONNECTION", default_value_t = 32)]
    pub max_streams_per_connection: u32,
    /// Connections open at once per listener (more wait in the listen backlog).
    #[arg(long, env = "RELIT_MAX_CONNECTIONS", default_value_t = 256)]
    pub max_connections: usize,
    /// HTTP/2 and TCP keep-alive interval, seconds (a peer that does not answer a ping
    /// within 20 s is dropped).
    #[arg(long, env = "RELIT_KEEPALIVE_S", default_value_t = 30.0)]
    pub keepalive_s: f64,
    /// Deadline of a call's handler (a unary call's whole run; a stream's open), seconds.
    #[arg(long, env = "RELIT_REQUEST_TIMEOUT_S", default_value_t = 60.0)]
    pub request_timeout_s: f64,
    /// Subject bundles to serve besides the embedded default (directories).
    #[arg(long)]
    pub subject: Vec<PathBuf>,
    /// A directory whose every sub-directory is a subject bundle to serve.
    #[arg(long, env = "RELIT_SUBJECTS_DIR")]
    pub subjects_dir: Option<PathBuf>,
    /// Require `authorization: Bearer TOKEN`.
    #[arg(long, env = "RELIT_TOKEN")]
    pub token: Option<String>,
    /// Serve without a token on a non-loopback address (refused otherwise: anyone who can
    /// reach the port could use the service).
    #[arg(long, env = "RELIT_ALLOW_UNAUTHENTICATED")]
    pub allow_unauthenticated: bool,
    /// Where render jobs and results persist (default: <temp dir>/relit-jobs).
    #[arg(long, env = "RELIT_JOB_DIR")]
    pub job_dir: Option<PathBuf>,
    /// Most teacher/reference jobs queued or running at once (RESOURCE_EXHAUSTED beyond).
    #[arg(long, env = "RELIT_MAX_JOBS", default_value_t = 64)]
    pub max_jobs: usize,
    /// Remove finished, failed and cancelled jobs' folders this long after they end.
    #[arg(long, env = "RELIT_JOB_RETENTION_S", default_value_t = 604_800.0)]
    pub job_retention_s: f64,
    /// Keep at most this many ended jobs (the oldest ended are removed first).
    #[arg(long, env = "RELIT_JOB_RETENTION_COUNT", default_value_t = 256)]
    pub job_retention_count: usize,
    /// Keep at most this many MiB of ended jobs' results (the oldest ended are removed first).
    #[arg(long, env = "RELIT_JOB_RETENTION_MIB", default_value_t = 4096)]
    pub job_retention_mib: u64,
    /// TLS certificate chain (PEM); with --tls-key the server speaks TLS (on the gRPC
    /// listener and the web viewer's).
    #[arg(long, env = "RELIT_TLS_CERT", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// TLS private key (PEM).
    #[arg(long, env = "RELIT_TLS_KEY", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// CPU worker threads, each with its own share of the cores (with `--device gpu`, or
    /// `auto` on a hardware adapter, one GPU worker serves instead).
    #[arg(long, env = "RELIT_WORKERS", default_value_t = 1)]
    pub workers: usize,
    /// CPU threads per worker (0: the cores shared evenly).
    #[arg(long, env = "RELIT_THREADS_PER_WORKER", default_value_t = 0)]
    pub threads_per_worker: usize,
    /// Most frames batched through the decoder together (1: no batching).
    #[arg(long, env = "RELIT_MAX_BATCH", default_value_t = 8)]
    pub max_batch: usize,
    /// Longest a frame waits for others to join its batch, milliseconds.
    #[arg(long, env = "RELIT_MAX_QUEUE_DELAY_MS", default_value_t = 2.0)]
    pub max_queue_delay_ms: f64,
    /// Most frames queued in the pool; unary renders past it get RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_QUEUE", default_value_t = 64)]
    pub max_queue: usize,
    /// cpu, gpu (a GPU worker on the adapter `RELIT_ADAPTER` picks; fails if none opens)
    /// or auto (a hardware GPU if one opens, CPU workers otherwise: a software adapter is
    /// slower than the CPU path).
    #[arg(long, env = "RELIT_DEVICE", default_value = "auto")]
    pub device: String,
}

#[derive(Args, Debug, Clone)]
pub struct ClientArgs {
    #[arg(long, env = "RELIT_SERVER", default_value = "http://127.0.0.1:50051")]
    pub server: String,
    #[arg(long, default_value_t = 30)]
    pub frames: u64,
    /// Frames per second to send.
    #[arg(long, default_value_t = 72.0)]
    pub rate: f64,
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Directory for the received frames (PNG); none = do not save.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long, env = "RELIT_TOKEN")]
    pub token: Option<String>,
    /// Speak TLS, trusting this CA certificate (PEM); use an https:// server address.
    #[arg(long, env = "RELIT_CA_CERT")]
    pub ca_cert: Option<PathBuf>,
    /// Server name to verify the certificate against (default: the address's host).
    #[arg(long)]
    pub tls_domain: Option<String>,
}

#[derive(Subcommand, Debug)]
pub enum CaptureCmd {
    /// Render a light-stage capture (groups of 5 lights, every third frame fully lit).
    /// Resumable: rerun the same command to finish an interrupted capture.
    Synth {
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        spec: CaptureArgs,
    },
    /// Ground truth under held-out envmaps for held-out poses (the same rig and sequence seed).
    Envgt {
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        spec: CaptureArgs,
        /// Held-out poses to render.
        #[arg(long, default_value_t = 4)]
        poses: usize,
        /// Held-out procedural envmaps (the test half of the fixed split).
        #[arg(long, default_value_t = 4)]
        envmaps: usize,
        /// Extra envmap files (.exr/.hdr/.png/.jpg) to include: repeat the flag or separate
        /// them with commas. Each is loaded before anything is written.
        #[arg(long, value_delimiter = ',')]
        envmap_file: Vec<String>,
    },
    /// Summarise a capture and check that it is complete and readable.
    Info { dir: PathBuf },
}

#[derive(Args, Debug, Clone)]
pub struct CaptureArgs {
    #[arg(long, default_value_t = 460)]
    pub lights: usize,
    #[arg(long, default_value_t = 12)]
    pub cameras: usize,
    /// Image width and height.
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    #[arg(long, default_value_t = 20)]
    pub segments: usize,
    #[arg(long, default_value_t = 6)]
    pub frames_per_segment: usize,
    /// right, left or both.
    #[arg(long, default_value = "right")]
    pub hands: String,
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    #[arg(long, default_value_t = 1)]
    pub bounces: u32,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Render only this worker's share: `i/n` renders frames f with f % n == i.
    #[arg(long)]
    pub shard: Option<String>,
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("`shard` must be i/n with 0 <= i < n, got {s:?}");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

impl CaptureArgs {
    pub fn spec(&self) -> Result<crate::capture::synth::OlatSpec> {
        use crate::capture::synth::OlatSpec;
        let d = OlatSpec::default();
        if self.size == 0 || self.size > 4096 {
            bail!("`size` must be in 1..=4096, got {}", self.size);
        }
        if self.cameras == 0 || self.segments == 0 || self.frames_per_segment == 0 || self.spp == 0 {
            bail!("`cameras`, `segments`, `frames-per-segment` and `spp` must be ≥ 1");
        }
        Ok(OlatSpec {
            rig: crate::capture::rig::RigSpec {
                lights: self.lights,
                cameras: self.cameras,
                width: self.size,
                height: self.size,
                seed: self.seed,
                ..d.rig
            },
            sides: Hands::parse(&self.hands).map_err(anyhow::Error::msg)?.sides(),
            segments: self.segments,
            frames_per_segment: self.frames_per_segment,
            render: crate::capture::format::RenderParams {
                spp: self.spp,
                bounces: self.bounces,
                seed: self.seed,
                ..d.render
            },
            seed: self.seed,
            ..d
        })
    }
}

fn run_synth(
    out: &Path,
    manifest: &crate::capture::format::Manifest,
    subject: &Subject,
    spec: &CaptureArgs,
) -> Result<()> {
    use crate::capture::synth::{synth, SynthOptions};
    let shard = spec.shard.as_deref().map(parse_shard).transpose()?;
    let rep = synth(out, manifest, subject, SynthOptions { progress: !spec.quiet, max_images: None, shard })?;
    say!(
        "{}: rendered {} images, skipped {} already done, {:.1} s ({:.2} Msamples/s)",
        out.display(),
        rep.rendered,
        rep.skipped,
        rep.seconds,
        if rep.seconds > 0.0 { rep.samples as f64 / rep.seconds / 1e6 } else { 0.0 }
    );
    Ok(())
}

fn capture_info(dir: &Path) -> Result<()> {
    use crate::capture::format::{Capture, Lit};
    use crate::capture::sequence::Split;
    let c = Capture::open(dir)?;
    let m = &c.manifest;
    let full = m.frames.iter().filter(|f| matches!(f.lit, Lit::Full { .. })).count();
    let test = m.frames.iter().filter(|f| f.split == Split::Test).count();
    say!(
        "{} ({:?}, format v{}), subject {} ({}…)",
        dir.display(),
        m.kind,
        m.version,
        m.subject.name,
        &m.subject.sha256[..12]
    );
    say!(
        "  {} lights in {} groups, {} cameras ({}×{}), {} envmaps",
        m.lights.len(),
        m.groups.len(),
        m.cameras.len(),
        m.cameras[0].width,
        m.cameras[0].height,
        m.envmaps.len()
    );
    say!(
        "  {} frames ({} train / {} test, {} fully lit), {} spp, {} bounce(s)",
        m.frames.len(),
        m.frames.len() - test,
        test,
        full,
        m.render.spp,
        m.render.bounces
    );
    let done = c.done();
    say!("  images: {done} of {} present", m.images());
    c.check_complete()?;
    // Read every image back: sizes and values are checked.
    for f in 0..m.frames.len() {
        for k in 0..m.cameras.len() {
            c.read_image(f, k)?;
        }
    }
    say!("  complete; every image reads back");
    Ok(())
}

#[derive(Subcommand, Debug)]
pub enum SubjectCmd {
    /// Import a skinned glTF 2.0 hand (.glb/.gltf) into a subject bundle directory.
    Import {
        file: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Which hand the file holds (default: from joint names, else right).
        #[arg(long)]
        side: Option<String>,
    },
    /// Export a hand of the default subject as a skinned .glb.
    Export {
        #[arg(long, default_value = "right")]
        side: String,
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the default subject as a bundle directory.
    Write {
        #[arg(long)]
        out: PathBuf,
    },
    /// Describe a subject (the default, or a bundle).
    Info {
        #[arg(long, env = "RELIT_SUBJECT")]
        subject: Option<PathBuf>,
    },
}

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// Colour stage: auto (the shipped student where it applies, else physics), physics, student.
    #[arg(long, env = "RELIT_MODEL", default_value = "auto")]
    pub model: String,
    /// Student weights (safetensors from `relit train student`) instead of the shipped ones.
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// right, left or both.
    #[arg(long, env = "RELIT_HANDS", default_value = "right")]
    pub hands: String,
    /// Pose preset (open, relaxed, fist, point, pinch, thumbs_up) or a pose JSON file.
    #[arg(long, env = "RELIT_POSE", default_value = "relaxed")]
    pub pose: String,
    /// Envmap preset (sky, studio, random, uniform, black; `name:key=value,...`) or a file
    /// (.exr, .hdr, .png, .jpg).
    #[arg(long, env = "RELIT_ENVMAP", default_value = "sky")]
    pub envmap: String,
    /// Rotate the envmap about +Y, degrees.
    #[arg(long, env = "RELIT_YAW", default_value_t = 0.0, allow_negative_numbers = true)]
    pub yaw: f32,
    /// front, back, side, top, three-quarter.
    #[arg(long, env = "RELIT_CAMERA", default_value = "front")]
    pub camera: String,
    #[arg(long, env = "RELIT_WIDTH", default_value_t = 512)]
    pub width: u32,
    #[arg(long, env = "RELIT_HEIGHT", default_value_t = 512)]
    pub height: u32,
    /// tiny, lite or paper.
    #[arg(long, env = "RELIT_TIER", default_value = "lite")]
    pub tier: String,
    #[arg(long, env = "RELIT_OUT", default_value = "relit.png")]
    pub out: PathBuf,
    /// Also write linear premultiplied HDR RGBA as EXR.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Also write depth as a 16-bit PNG in millimetres.
    #[arg(long)]
    pub depth: Option<PathBuf>,
    /// A subject bundle directory (from `relit subject import`); default: the embedded one.
    #[arg(long, env = "RELIT_SUBJECT")]
    pub subject: Option<PathBuf>,
    /// Exposure in stops.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Speed/accuracy preset: fast, balanced or quality (README, "Speed against accuracy");
    /// the knobs below override its values. Default: full visibility, 2×2 specular, 0.5 step.
    #[arg(long, env = "RELIT_PRESET")]
    pub preset: Option<String>,
    /// Visibility: full, off, grid/F (traced F× coarser per axis) or adaptive/F (coarse, then
    /// refined at shadow boundaries).
    #[arg(long, env = "RELIT_VISIBILITY")]
    pub visibility: Option<String>,
    /// Specular sub-samples per cell axis.
    #[arg(long)]
    pub spec_sub: Option<usize>,
    /// Ray-march step in voxels.
    #[arg(long)]
    pub step: Option<f32>,
    /// Reuse visibility while no vertex moved more than this, millimetres (0: exact).
    #[arg(long)]
    pub vis_tolerance_mm: Option<f32>,
    /// Retrace visibility on every N-th frame whose pose changed (1..=1000).
    #[arg(long)]
    pub vis_every: Option<u32>,
    /// cpu (the reference), gpu (the adapter `RELIT_ADAPTER` picks; fails if none opens) or
    /// auto (a hardware GPU if one opens, else the CPU).
    #[arg(long, env = "RELIT_DEVICE", default_value = "cpu")]
    pub device: String,
    /// Render with the light stage's path-traced reference renderer (fine mesh) instead.
    #[arg(long)]
    pub reference: bool,
    /// Samples per pixel for --reference.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Diffuse bounces for --reference.
    #[arg(long, default_value_t = 1)]
    pub bounces: u32,
}

/// The default subject, or the one in `dir` (registered with the model registry, so that
/// student weights stored beside it, `DIR/models/TIER/student.safetensors`, serve it).
pub fn load_subject(dir: Option<&Path>) -> Result<Subject> {
    match dir {
        None => Ok(Subject::default_subject()),
        Some(d) => {
            let s = crate::subject::bundle::load(d).with_context(|| format!("loading subject {}", d.display()))?;
            crate::nn::registry::Registry::global().add_subject_dir(&s.content_hash(), d);
            Ok(s)
        }
    }
}

/// An envmap from a preset name or a file path.
pub fn load_envmap(spec: &str) -> Result<Envmap> {
    let p = Path::new(spec);
    let is_file = p.extension().is_some() && (p.exists() || spec.contains('/'));
    if is_file {
        let (env, rep) = Envmap::load(p)?;
        if !rep.is_clean() {
            eprintln!(
                "envmap {}: clamped {} negative and {} non-finite texel values to 0",
                p.display(),
                rep.clamped_negative,
                rep.non_finite
            );
        }
        Ok(env)
    } else {
        Ok(procedural::from_name(spec)?)
    }
}

pub fn load_pose(spec: &str, subject: &Subject, side: Side) -> Result<Pose> {
    let sk = &subject.hand(side).with_context(|| format!("subject has no {} hand", side.name()))?.skeleton;
    let mut pose = if spec.ends_with(".json") {
        let text = std::fs::read_to_string(spec).with_context(|| format!("reading pose {spec}"))?;
        PoseFile::parse(&text)?.to_pose(sk)?
    } else {
        Pose::preset(spec, side)?
    };
    for c in pose.clamp_to_limits(sk) {
        eprintln!("pose ({}): {c}", side.name());
    }
    Ok(pose)
}

pub fn print_timings(label: &str, t: &Timings) {
    let mut parts: Vec<String> = Timings::STAGES.iter().map(|s| format!("{s} {:.2}", t.get(s) * 1e3)).collect();
    if t.gpu > 0.0 {
        parts.push(format!("device {:.2}", t.gpu * 1e3));
    }
    say!("{label}: {} | total {:.2} ms", parts.join(", "), t.total() * 1e3);
}

/// The colour stage a render asks for: `auto` (trained weights where some apply, else
/// physics), `physics`, or `student` (`--weights FILE`, else the weights that apply), chosen
/// through the model registry as a session's `OpenSession.model` is.
pub fn colour_model(
    model: &str,
    weights: Option<&Path>,
    prepared: &Prepared,
) -> Result<Option<Arc<crate::nn::infer::FastStudentModel>>> {
    use crate::nn::registry::{Choice, Registry};
    let choice = match (Choice::parse(model)?, weights) {
        (Choice::Physics, _) => Choice::Physics,
        (_, Some(p)) => Choice::File(p.to_path_buf()),
        (c, None) => c,
    };
    Ok(Registry::global().colour(prepared, &choice)?)
}

/// The knobs of a render: the preset's (or the defaults), then the explicit flags.
fn render_knobs(a: &RenderArgs) -> Result<crate::frame::Knobs> {
    let (k, _) = crate::frame::KnobOverrides {
        preset: a.preset.clone(),
        visibility: a.visibility.clone(),
        vis_every: a.vis_every,
        spec_sub: a.spec_sub,
        step: a.step,
        vis_tolerance_mm: a.vis_tolerance_mm,
    }
    .resolve()?;
    Ok(k)
}

pub fn run_render(a: &RenderArgs) -> Result<()> {
    let subject = Arc::new(load_subject(a.subject.as_deref())?);
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let hands = Hands::parse(&a.hands).map_err(anyhow::Error::msg)?;
    let mut posed = Vec::new();
    for side in hands.sides() {
        posed.push((side, load_pose(&a.pose, &subject, side)?));
    }
    let env = load_envmap(&a.envmap)?;
    let scene = arrange(&subject, &posed, 0.0);
    let camera = camera_preset(&a.camera, &subject, &scene, a.width, a.height)?;
    if a.out.as_os_str().is_empty() {
        bail!("`--out` must name a file");
    }
    if a.reference {
        return run_reference(a, &subject, &scene, &camera, env);
    }
    let t0 = std::time::Instant::now();
    let prepared = Arc::new(Prepared::new(subject.clone(), tier));
    let prep = t0.elapsed();
    let spec = prepared.spec;
    let knobs = render_knobs(a)?;
    let grid = LightGrid::from_envmap(&env, spec.env[0], spec.env[1], a.yaw, knobs.spec_sub);
    let sgrid = ShadingGrid::new(&grid);
    let model = colour_model(&a.model, a.weights.as_deref(), &prepared)?;
    let device = crate::frame::DeviceChoice::parse(&a.device)?;
    let mut backend: Box<dyn crate::frame::Backend> = match crate::gpu::open(device)? {
        None => {
            let mut r = Renderer::new(prepared.clone(), knobs);
            r.model = model.map(|m| m as Arc<dyn crate::frame::ColourModel>);
            Box::new(r)
        }
        Some((g, k)) => {
            let px = (a.width * a.height) as usize;
            let mut f = crate::gpu::backend::GpuFrame::new(Arc::new(g), Arc::new(k), prepared.clone(), knobs, px)?;
            f.set_student(model.clone())?;
            Box::new(f)
        }
    };
    let t = backend.render(&crate::frame::FrameInput::single(&scene, &grid, &sgrid, &camera))?;
    let mut image = crate::mvp::march::Image::default();
    backend.read_view(0, &mut image)?;
    let wrote = write_outputs(a, &image)?;
    say!("device: {}", backend.device());
    say!("colour: {}", backend.model_name());
    say!(
        "subject {} ({} tier: {}×{} primitives, {:.1}% active, prepared in {:.0} ms)",
        subject.name,
        tier.name(),
        spec.prims,
        spec.prims,
        prepared.hands[0].layout.active_share() * 100.0,
        prep.as_secs_f64() * 1e3
    );
    print_timings("stages (ms)", &t);
    say_wrote(&wrote);
    Ok(())
}

/// Write the PNG, and the EXR and depth PNG where asked, before any report is printed;
/// returns the paths written.
fn write_outputs(a: &RenderArgs, image: &crate::mvp::march::Image) -> Result<Vec<PathBuf>> {
    let tm = crate::encode::ToneMap { exposure: a.exposure, filmic: true };
    crate::encode::write_png(&a.out, image, tm).map_err(anyhow::Error::msg)?;
    let mut wrote = vec![a.out.clone()];
    if let Some(p) = &a.exr {
        crate::encode::write_exr(p, image).map_err(anyhow::Error::msg)?;
        wrote.push(p.clone());
    }
    if let Some(p) = &a.depth {
        crate::encode::write_depth_png(p, image).map_err(anyhow::Error::msg)?;
        wrote.push(p.clone());
    }
    Ok(wrote)
}

fn say_wrote(paths: &[PathBuf]) {
    for p in paths {
        say!("wrote {}", p.display());
    }
}

fn run_reference(
    a: &RenderArgs,
    subject: &Subject,
    scene: &[crate::frame::SceneHand],
    camera: &crate::camera::Camera,
    env: Envmap,
) -> Result<()> {
    use crate::capture::reference::{EnvSampler, Light, RefScene, Renderer as PathTracer, Settings};
    let hands: Vec<_> =
        scene.iter().map(|h| (Arc::new(subject.hand(h.side).expect("hand").clone()), h.pose.clone())).collect();
    let env = if a.yaw != 0.0 { env.rotate_yaw(a.yaw) } else { env };
    let t0 = std::time::Instant::now();
    let rs = RefScene::new(&hands);
    let lights = [Light::Env(Arc::new(EnvSampler::new(env)))];
    let settings = Settings { spp: a.spp.max(1), bounces: a.bounces, ..Settings::default() };
    let mut img = crate::mvp::march::Image::default();
    PathTracer { scene: &rs, lights: &lights, settings }.render(camera, &mut img);
    let secs = t0.elapsed().as_secs_f64();
    let samples = camera.width as f64 * camera.height as f64 * settings.spp as f64;
    let wrote = write_outputs(a, &img)?;
    say!(
        "reference: {} spp, {} bounce(s), {:.2} s ({:.2} Msamples/s)",
        settings.spp,
        settings.bounces,
        secs,
        samples / secs / 1e6
    );
    say_wrote(&wrote);
    Ok(())
}

fn parse_side(s: &str) -> Result<Side> {
    match s {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        _ => bail!("`side` must be right or left, got {s:?}"),
    }
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(a) => run_render(&a),
        Command::Train(TrainCmd::Teacher(a)) => run_train_teacher(&a),
        Command::Eval(a) => run_eval(&a),
        Command::Teacher(TeacherCmd::Render { render, share, quiet }) => run_teacher_render(&render, share, quiet),
        Command::Train(TrainCmd::Student {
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
        }) => {
            let targets = crate::nn::train::Targets::parse(&targets, spp).map_err(anyhow::Error::msg)?;
            let space = crate::nn::train::LossSpace::parse(&loss).map_err(anyhow::Error::msg)?;
            run_train_student(&common, &variant, samples, envmaps, share, pair_every, (targets, space, sample_losses))
        }
        Command::Bench(b) => crate::cli::bench::run(&b),
        Command::Capture(CaptureCmd::Synth { out, spec }) => {
            let subject = load_subject(spec.subject.as_deref())?;
            let m = crate::capture::synth::olat_manifest(&subject, &spec.spec()?);
            run_synth(&out, &m, &subject, &spec)
        }
        Command::Capture(CaptureCmd::Envgt { out, spec, poses, envmaps, envmap_file }) => {
            let subject = load_subject(spec.subject.as_deref())?;
            let (_, mut test) = crate::envmap::sets::train_test(spec.seed, 0, envmaps);
            for (i, f) in envmap_file.iter().enumerate() {
                // A file that does not load is refused here, before the manifest is written,
                // so a failed capture leaves no capture.json behind.
                crate::envmap::Envmap::load(Path::new(f)).with_context(|| format!("`envmap-file` {f:?}"))?;
                test.push(crate::envmap::sets::EnvEntry { name: format!("file{i:02}"), spec: f.clone() });
            }
            let m = crate::capture::synth::envgt_manifest(&subject, &spec.spec()?, poses, test);
            run_synth(&out, &m, &subject, &spec)
        }
        Command::Capture(CaptureCmd::Info { dir }) => capture_info(&dir),
        Command::Serve(a) => {
            // Logs (tracing) on stderr, filtered by RELIT_LOG (default: info).
            let filter = tracing_subscriber::EnvFilter::try_from_env("RELIT_LOG").unwrap_or_else(|_| "info".into());
            let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
            let mut dirs = a.subject.clone();
            if let Some(root) = &a.subjects_dir {
                let mut found: Vec<PathBuf> = std::fs::read_dir(root)
                    .with_context(|| format!("`subjects-dir` {}", root.display()))?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.join("subject.json").is_file())
                    .collect();
                found.sort();
                dirs.extend(found);
            }
            let mut subjects = vec![Arc::new(Subject::default_subject())];
            for d in &dirs {
                let s = load_subject(Some(d))?;
                if subjects.iter().any(|x| x.name == s.name) {
                    bail!("subject {} ({}) has the same name as one already loaded", s.name, d.display());
                }
                subjects.push(Arc::new(s));
            }
            let metrics = if a.metrics_listen == "off" {
                None
            } else {
                Some(a.metrics_listen.parse().context("`metrics-listen`")?)
            };
            if !(0.0..=1000.0).contains(&a.max_queue_delay_ms) {
                bail!("`max-queue-delay-ms` must be in 0..=1000, got {}", a.max_queue_delay_ms);
            }
            let tls = match (&a.tls_cert, &a.tls_key) {
                (Some(c), Some(k)) => Some((
                    std::fs::read(c).with_context(|| format!("`tls-cert` {}", c.display()))?,
                    std::fs::read(k).with_context(|| format!("`tls-key` {}", k.display()))?,
                )),
                _ => None,
            };
            let job_dir = a.job_dir.clone().unwrap_or_else(|| std::env::temp_dir().join("relit-jobs"));
            if a.max_jobs == 0 || !(a.job_retention_s >= 0.0 && a.job_retention_s <= 3.2e7) {
                bail!(
                    "`max-jobs` must be > 0 and `job-retention-s` in 0..=3.2e7, got {} and {}",
                    a.max_jobs,
                    a.job_retention_s
                );
            }
            if !(a.idle_timeout_s > 0.0 && a.idle_timeout_s <= 86_400.0) {
                bail!("`idle-timeout-s` must be in (0, 86400], got {}", a.idle_timeout_s);
            }
            if !(a.max_load > 0.0 && a.max_load <= 16.0) {
                bail!("`max-load` must be in (0, 16] (a share of the workers), got {}", a.max_load);
            }
            if a.token.as_deref().is_none_or(str::is_empty) && !a.allow_unauthenticated {
                let open = [("listen", Some(a.listen)), ("web-listen", a.web_listen)];
                if let Some((field, addr)) =
                    open.iter().find_map(|(f, x)| x.filter(|x| !x.ip().is_loopback()).map(|x| (f, x)))
                {
                    bail!(
                        "`{field}` {addr} is not a loopback address and no `--token` (RELIT_TOKEN) is set: anyone who \
                         reaches it could use the service; set a token, or pass --allow-unauthenticated \
                         (RELIT_ALLOW_UNAUTHENTICATED=true) to serve without one"
                    );
                }
            }
            if !(1..=65_536).contains(&a.decode_budget_mib) {
                bail!("`decode-budget-mib` must be in 1..=65536, got {}", a.decode_budget_mib);
            }
            if !(1..=64).contains(&a.max_decodes) {
                bail!("`max-decodes` must be in 1..=64, got {}", a.max_decodes);
            }
            if !(1..=65_536).contains(&a.upload_cache_mib) {
                bail!("`upload-cache-mib` must be in 1..=65536, got {}", a.upload_cache_mib);
            }
            if !(1e3..=1e12).contains(&a.upload_texels_per_s) {
                bail!("`upload-texels-per-s` must be in 1e3..=1e12, got {}", a.upload_texels_per_s);
            }
            if !(1..=4096).contains(&a.max_reply_mib) {
                bail!("`max-reply-mib` must be in 1..=4096, got {}", a.max_reply_mib);
            }
            if !(1..=10_000).contains(&a.max_streams_per_connection) || !(1..=100_000).contains(&a.max_connections) {
                bail!(
                    "`max-streams-per-connection` must be in 1..=10000 and `max-connections` in 1..=100000, got {} and {}",
                    a.max_streams_per_connection,
                    a.max_connections
                );
            }
            for (field, v) in [("keepalive-s", a.keepalive_s), ("request-timeout-s", a.request_timeout_s)] {
                if !(1.0..=86_400.0).contains(&v) {
                    bail!("`{field}` must be in 1..=86400 seconds, got {v}");
                }
            }
            let config = crate::server::Config {
                web_allowed_hosts: a.web_allowed_host.clone(),
                max_reply_bytes: a.max_reply_mib << 20,
                max_streams_per_connection: a.max_streams_per_connection,
                max_connections: a.max_connections,
                keepalive: std::time::Duration::from_secs_f64(a.keepalive_s),
                request_timeout: std::time::Duration::from_secs_f64(a.request_timeout_s),
                decode_budget_bytes: a.decode_budget_mib << 20,
                max_decodes: a.max_decodes,
                upload_cache_bytes: a.upload_cache_mib << 20,
                upload_texels_per_s: a.upload_texels_per_s,
                idle_timeout: std::time::Duration::from_secs_f64(a.idle_timeout_s),
                max_load: a.max_load,
                max_sessions: a.max_sessions,
                max_sessions_per_client: a.max_sessions_per_client as usize,
                token: a.token.clone(),
                job_dir: Some(job_dir),
                job_limits: crate::server::jobs::JobLimits {
                    max_jobs: a.max_jobs,
                    retention: std::time::Duration::from_secs_f64(a.job_retention_s),
                    retention_count: a.job_retention_count,
                    retention_bytes: a.job_retention_mib << 20,
                },
                tls,
                pool: crate::server::pool::PoolConfig {
                    workers: a.workers,
                    threads_per_worker: a.threads_per_worker,
                    max_batch: a.max_batch,
                    max_queue_delay: std::time::Duration::from_secs_f64(a.max_queue_delay_ms / 1000.0),
                    max_queue: a.max_queue,
                    device: a.device.clone(),
                    inject_panics: None,
                    inject_worker_exit: None,
                },
                ..Default::default()
            };
            config.pool.validate().map_err(anyhow::Error::msg)?;
            let rt = tokio::runtime::Runtime::new()?;
            Ok(rt.block_on(crate::server::serve(a.listen, metrics, a.web_listen, subjects, config))?)
        }
        Command::Client(a) => {
            let rt = tokio::runtime::Runtime::new()?;
            rt.block_on(client::run(&a))
        }
        Command::Envmap { envmap, out } => {
            let env = load_envmap(&envmap)?;
            env.write_exr(&out)?;
            say!("wrote {} ({}×{}, energy {:.4})", out.display(), env.width, env.height, env.energy());
            Ok(())
        }
        Command::Subject(SubjectCmd::Import { file, out, side }) => {
            let side = side.as_deref().map(parse_side).transpose()?;
            let mut subject = crate::subject::gltf::import(&file, side)?;
            // The bundle's directory names the subject (what clients ask for).
            if let Some(n) = out.file_name().and_then(|n| n.to_str()) {
                subject.name = n.to_string();
            }
            crate::subject::bundle::write(&subject, &out)?;
            let h = &subject.hands[0];
            say!(
                "imported {} hand: {} vertices, {} triangles → {}",
                h.side().name(),
                h.coarse.vertex_count(),
                h.coarse.triangles.len(),
                out.display()
            );
            Ok(())
        }
        Command::Subject(SubjectCmd::Export { side, out }) => {
            let s = Subject::default_subject();
            let side = parse_side(&side)?;
            let hand = s.hand(side).context("no such hand")?;
            let bytes = crate::subject::gltf::export_glb(hand);
            crate::encode::write_atomic(&out, &bytes)?;
            say!("wrote {} ({} bytes)", out.display(), bytes.len());
            Ok(())
        }
        Command::Subject(SubjectCmd::Write { out }) => {
            crate::subject::bundle::write(&Subject::default_subject(), &out)?;
            say!("wrote {}", out.display());
            Ok(())
        }
        Command::Subject(SubjectCmd::Info { subject }) => {
            let s = load_subject(subject.as_deref())?;
            say!("subject {} (sha256 {})", s.name, s.content_hash());
            for h in &s.hands {
                say!(
                    "  {} hand: length {:.1} cm, coarse {} vertices / {} triangles, fine {} / {}",
                    h.side().name(),
                    h.skeleton.length() * 100.0,
                    h.coarse.vertex_count(),
                    h.coarse.triangles.len(),
                    h.fine.vertex_count(),
                    h.fine.triangles.len()
                );
            }
            for tier in Tier::ALL {
                let spec = tier.spec();
                let table = crate::subject::atlas::TexelTable::build(&s.hands[0].coarse, spec.uv_res, 4);
                let layout = crate::subject::primitives::Layout::build(&s.hands[0].coarse, &table, spec.prims);
                say!(
                    "  tier {}: {}×{} primitives of {:?} voxels, UV {}², envmap {}×{}: {:.1}% of texels on charts, {} active primitives ({:.1}%)",
                    tier.name(),
                    spec.prims,
                    spec.prims,
                    spec.voxels,
                    spec.uv_res,
                    spec.env[0],
                    spec.env[1],
                    table.coverage() * 100.0,
                    layout.slots.len(),
                    layout.active_share() * 100.0
                );
            }
            Ok(())
        }
    }
}
