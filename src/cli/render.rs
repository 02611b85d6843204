//! `relit render` and `relit teacher render`: one relit frame to files, by the student's
//! frame path, the path tracer or the OLAT teacher.

use super::{load_envmap, load_pose, load_subject, print_timings};
use crate::envmap::{Envmap, LightGrid};
use crate::features::shading::ShadingGrid;
use crate::frame::scene::{arrange, camera_preset, Hands};
use crate::frame::{Prepared, Renderer};
use crate::subject::{Subject, Tier};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

pub fn run_teacher_render(a: &RenderArgs, share: f32, quiet: bool) -> Result<()> {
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
    let step = render_knobs(a, 0)?.step;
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
    /// Sharp lights: shade the light grid's N brightest cells at every texel, shadows traced
    /// from each texel (0..=16; 0: none).
    #[arg(long)]
    pub sharp: Option<usize>,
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

/// The knobs of a render: the preset's (or the defaults, with the colour model's sharp
/// lights), then the explicit flags.
fn render_knobs(a: &RenderArgs, model_sharp: usize) -> Result<crate::frame::Knobs> {
    let (k, _) = crate::frame::KnobOverrides {
        preset: a.preset.clone(),
        visibility: a.visibility.clone(),
        vis_every: a.vis_every,
        spec_sub: a.spec_sub,
        step: a.step,
        vis_tolerance_mm: a.vis_tolerance_mm,
        sharp: a.sharp,
    }
    .resolve_for(model_sharp)?;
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
    let model = colour_model(&a.model, a.weights.as_deref(), &prepared)?;
    let knobs = render_knobs(a, model.as_ref().map_or(0, |m| crate::frame::ColourModel::sharp(&**m)))?;
    let grid = LightGrid::from_envmap(&env, spec.env[0], spec.env[1], a.yaw, knobs.spec_sub);
    let sgrid = ShadingGrid::new(&grid);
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
