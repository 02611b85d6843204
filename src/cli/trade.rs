//! `relit bench trade`: every speed/accuracy knob, one at a time from the default and along
//! the presets, measured in one run. Each point gets frame latency (median and p90 over
//! cold frames of held-out poses) and error against the teacher and against the light
//! stage's path-traced ground truth (MSE, PSNR, SSIM on hand pixels; `nn::eval::metrics`),
//! on an evaluation set the command builds itself: held-out poses (the pose sampler, seeds
//! apart from training) × held-out envmaps (the test half of the fixed split), cameras
//! around the hand. Writes CSV and JSON and draws the Pareto front (latency against MSE
//! against ground truth, one series per knob) as SVG and PNG.

use crate::capture::reference::{EnvSampler, Light, RefScene, Renderer as PathTracer, Settings};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::frame::{Backend, ColourModel, FrameInput, Knobs, Output, Prepared, Renderer, SceneHand, VisMode, PRESETS};
use crate::math::{Rng, Side};
use crate::mvp::march::Image;
use crate::nn::eval::{metrics, Metrics};
use crate::subject::pose::Pose;
use crate::subject::{Subject, Tier};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args, Debug, Clone)]
pub struct TradeArgs {
    /// Directory for trade.csv, trade.json, trade.svg and trade.png.
    #[arg(long, default_value = "results/trade")]
    pub out: PathBuf,
    /// Held-out (pose, envmap, camera) cases.
    #[arg(long, default_value_t = 6)]
    pub cases: usize,
    /// Evaluation image size (every point is compared at this size).
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    /// Ground-truth samples per pixel.
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Timed passes over the cases per point (latency is the median and p90 of them all).
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    #[arg(long)]
    pub quiet: bool,
    /// Also time each point on the GPU path (the adapter `RELIT_ADAPTER` picks; on a
    /// software adapter a correctness run only). Points the GPU path does not take (moving
    /// hands, the teacher) get no GPU figure.
    #[arg(long)]
    pub gpu: bool,
    /// Measure nothing: redraw `out`'s trade.svg and trade.png from its trade.json.
    #[arg(long)]
    pub plot_only: bool,
}

/// One measured point.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct Point {
    pub knob: String,
    pub setting: String,
    /// What the point delivers ([`output_of`]): the Pareto front is drawn per output, since
    /// a texture, a stereo pair, a close-up or another image size is not what a 128² frame
    /// of the same view is.
    pub output: String,
    #[serde(deserialize_with = "f64_or_nan")]
    pub latency_ms_median: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub latency_ms_p90: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub mse_teacher: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub psnr_teacher: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub ssim_teacher: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub mse_gt: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub psnr_gt: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub ssim_gt: f64,
    /// No other point of the same output is both faster and closer to the ground truth.
    pub pareto: bool,
    /// Primitives left out by frustum culling, mean per frame.
    #[serde(deserialize_with = "f64_or_nan")]
    pub culled: f64,
    /// The march stage alone (volume fill and ray march), median per view.
    #[serde(deserialize_with = "f64_or_nan")]
    pub march_ms_median: f64,
    /// The frame on the GPU path (inputs queued to RGBA8 back), median; NaN where not run.
    #[serde(deserialize_with = "f64_or_nan")]
    pub gpu_ms_median: f64,
}

/// A number of trade.json, where JSON writes NaN (not measured) as null.
fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A renderer configuration to measure.
struct Config {
    knob: &'static str,
    setting: String,
    tier: Tier,
    knobs: Knobs,
    student: bool,
    size: u32,
    env: [usize; 2],
    /// Two views: Some(shared) (`shared`: features once at the centre eye), None: mono.
    stereo: Option<bool>,
    /// Frames of a moving hand rendered before the measured one (the update-rate and
    /// tolerance knobs reuse visibility across them); 0: every frame cold.
    approach: usize,
    /// Count the light grid's construction in the frame (no per-envmap cache).
    grid_per_frame: bool,
    /// Render the close-up view (part of the hand outside the frame) instead of the case's.
    close: bool,
    /// Another primitive layout of the tier: (primitives per side, voxels per primitive).
    layout: Option<(usize, [usize; 3])>,
}

/// The hand `j` frames before `scene` on an approach: 5 mm a frame along +x and a little
/// closer to a fist (a hand moving at ~0.36 m/s at 72 Hz).
fn approach_scene(scene: &[SceneHand], j: usize) -> Vec<SceneHand> {
    scene
        .iter()
        .map(|h| {
            let mut fist = Pose::preset("fist", h.side).expect("preset");
            fist.root = h.pose.root;
            let mut pose = h.pose.lerp(&fist, j as f32 / 24.0);
            pose.root.translation.x += 0.005 * j as f32;
            SceneHand { side: h.side, pose }
        })
        .collect()
}

struct Case {
    scene: Vec<SceneHand>,
    env: crate::envmap::Envmap,
    /// The camera at the evaluation size, by name (rebuilt at each point's size).
    camera: &'static str,
    /// Ground truth and teacher for the camera, then for its right eye (64 mm to its right).
    gt: [Image; 2],
    teacher: [Image; 2],
    /// The close-up view at the evaluation size, its ground truth and teacher.
    close: (crate::camera::Camera, Image, Image),
}

/// A front view from half the framing distance: the fingertips and wrist leave the image,
/// so frustum culling has primitives to leave out.
fn close_up(subject: &Subject, scene: &[SceneHand], size: u32) -> Result<crate::camera::Camera> {
    let mut cam = crate::frame::scene::camera_preset("front", subject, scene, size, size)?;
    let (lo, hi) = crate::frame::scene::posed_bounds(subject, &scene[0]);
    let centre = glam::Vec3A::from((lo + hi) * 0.5);
    let fwd = -cam.world_from_cam.matrix3.z_axis;
    cam.world_from_cam.translation += fwd * (0.5 * cam.view_depth(centre));
    Ok(cam)
}

/// The right eye of a stereo pair whose left eye is `cam` (interpupillary 64 mm).
fn right_eye(cam: &crate::camera::Camera) -> crate::camera::Camera {
    let mut c = *cam;
    c.world_from_cam.translation += c.world_from_cam.matrix3.x_axis * 0.064;
    c
}

/// The frames (views, and the eye their features are shaded for) that render what one
/// measurement sees: `cam` alone; a stereo pair as one frame per eye (`Some(false)`); or one
/// frame of both eyes sharing the features at the centre eye (`Some(true)`). The CPU and the
/// GPU columns render the same frames, through [`Backend::render`].
fn passes(cam: &crate::camera::Camera, stereo: Option<bool>) -> Vec<(Vec<crate::camera::Camera>, glam::Vec3A)> {
    let right = right_eye(cam);
    match stereo {
        None => vec![(vec![*cam], cam.position())],
        Some(false) => vec![(vec![*cam], cam.position()), (vec![right], right.position())],
        Some(true) => vec![(vec![*cam, right], (cam.position() + right.position()) * 0.5)],
    }
}

const CAMERAS: [&str; 3] = ["front", "three-quarter", "side"];

pub fn run(a: &TradeArgs) -> Result<()> {
    if a.plot_only {
        let path = a.out.join("trade.json");
        let text =
            std::fs::read_to_string(&path).with_context(|| format!("`out` {}: no trade.json", a.out.display()))?;
        let json: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
        let points: Vec<Point> = serde_json::from_value(json["points"].clone())
            .with_context(|| format!("{}: `points` is not a trade run's", path.display()))?;
        plot(&points, &a.out).map_err(|e| anyhow::anyhow!("{e}"))?;
        println!("redrew {}/trade.{{svg,png}} from trade.json", a.out.display());
        return Ok(());
    }
    if a.cases == 0 || a.repeats == 0 || a.spp == 0 || !(32..=1024).contains(&a.size) {
        anyhow::bail!(
            "`cases`, `repeats` and `spp` must be > 0 and `size` in 32..=1024, got {}, {}, {}, {}",
            a.cases,
            a.repeats,
            a.spp,
            a.size
        );
    }
    let subject = Arc::new(Subject::default_subject());
    let lite = Arc::new(Prepared::new(subject.clone(), Tier::Lite));
    let tiny = Arc::new(Prepared::new(subject.clone(), Tier::Tiny));
    let teacher = crate::nn::shipped::teacher(&lite).context("the shipped teacher")?;
    let student = crate::nn::shipped::student(&lite).context("the shipped student")?;
    let pb = if a.quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(a.cases as u64) };
    pb.set_message("ground truth and teacher");
    // The evaluation set: held-out envmaps, poses from seeds far from training's.
    let (_, test) = crate::envmap::sets::train_test(1, 0, a.cases);
    let sk = &subject.hand(Side::Right).context("right hand")?.skeleton;
    let mut cases = Vec::new();
    let s = a.size as usize;
    for (i, e) in test.iter().enumerate() {
        let (env, _) = crate::envmap::sets::from_spec(&e.spec)?;
        let pose = Pose::sample(&mut Rng::new(0x7a4d_e000 + i as u64), sk);
        let scene = crate::frame::scene::arrange(&subject, &[(Side::Right, pose.clone())], 0.0);
        let camera = CAMERAS[i % CAMERAS.len()];
        let cam = crate::frame::scene::camera_preset(camera, &subject, &scene, a.size, a.size)?;
        let hands = [(Arc::new(subject.hand(Side::Right).expect("right").clone()), scene[0].pose.clone())];
        let rs = RefScene::new(&hands);
        let lights = [Light::Env(Arc::new(EnvSampler::new(env.clone())))];
        let grid = LightGrid::from_envmap(&env, lite.spec.env[0], lite.spec.env[1], 0.0, 1);
        let close = close_up(&subject, &scene, a.size)?;
        let mut gt: [Image; 3] = Default::default();
        let mut teach: [Image; 3] = Default::default();
        for (eye, c) in [cam, right_eye(&cam), close].iter().enumerate() {
            let settings =
                Settings { spp: a.spp, bounces: 1, seed: 0x6e7 + 2 * i as u64 + eye as u64, ..Settings::default() };
            gt[eye].resize(s, s);
            PathTracer { scene: &rs, lights: &lights, settings }.render_rows(c, &mut gt[eye], 0..s);
            crate::nn::teacher::render_image(
                &teacher,
                &lite,
                &scene,
                &grid,
                1.0,
                c,
                0.5,
                &mut teach[eye],
                &mut |_, _| true,
            )
            .map_err(anyhow::Error::msg)?;
        }
        let [g0, g1, g2] = gt;
        let [t0, t1, t2] = teach;
        cases.push(Case { scene, env, camera, gt: [g0, g1], teacher: [t0, t1], close: (close, g2, t2) });
        pb.inc(1);
    }
    pb.finish_and_clear();

    let d = Knobs::default();
    let lite_env = lite.spec.env;
    let base = |knob: &'static str, setting: &str| Config {
        knob,
        setting: setting.into(),
        tier: Tier::Lite,
        knobs: d,
        student: true,
        size: a.size,
        env: lite_env,
        stereo: None,
        approach: 0,
        grid_per_frame: false,
        close: false,
        layout: None,
    };
    let mut configs = vec![base("default", "lite, student, full visibility")];
    for v in ["adaptive/2", "adaptive/4", "grid/2", "grid/3", "grid/4", "off"] {
        let mut c = base("visibility", v);
        c.knobs.visibility = VisMode::parse(v).map_err(anyhow::Error::msg)?;
        configs.push(c);
    }
    for ns in [1usize, 3] {
        let mut c = base("spec_sub", &format!("{ns}×{ns}"));
        c.knobs.spec_sub = ns;
        configs.push(c);
    }
    for st in [0.25f32, 1.0, 2.0] {
        let mut c = base("march_step", &format!("{st} voxel"));
        c.knobs.step = st;
        configs.push(c);
    }
    for sz in [a.size / 2, a.size * 2] {
        let mut c = base("resolution", &format!("{sz}²"));
        c.size = sz;
        configs.push(c);
    }
    // Sharp lights: the brightest cells lit and shadowed per texel, for the student (its
    // weights trained without them) and for physics colour.
    for (k, student) in [(2usize, true), (4, true), (8, true), (4, false)] {
        let mut c = base("sharp", &format!("{k} cells{}", if student { "" } else { ", physics" }));
        c.knobs.sharp = k;
        c.student = student;
        configs.push(c);
    }
    {
        let mut c = base("env_grid", "8×16");
        c.env = [8, 16];
        configs.push(c);
    }
    {
        let mut c = base("colour", "physics");
        c.student = false;
        configs.push(c);
    }
    {
        let mut c = base("tier", "tiny, physics");
        c.tier = Tier::Tiny;
        c.student = false;
        c.env = tiny.spec.env;
        configs.push(c);
    }
    for (shared, name) in [(false, "two eyes"), (true, "two eyes, shared features")] {
        let mut c = base("stereo", name);
        c.stereo = Some(shared);
        configs.push(c);
    }
    {
        let mut c = base("envmap_cache", "light grid rebuilt every frame");
        c.grid_per_frame = true;
        configs.push(c);
    }
    // A moving hand: 3 approach frames, then the measured one.
    for (every, tol_mm, knob, setting) in [
        (1u32, 0.0f32, "update_rate", "every frame (moving)"),
        (2, 0.0, "update_rate", "every 2nd frame"),
        (4, 0.0, "update_rate", "every 4th frame"),
        (1, 5.0, "vis_tolerance", "5 mm"),
        (1, 10.0, "vis_tolerance", "10 mm"),
    ] {
        let mut c = base(knob, setting);
        c.knobs.vis_every = every;
        c.knobs.vis_tolerance = tol_mm / 1000.0;
        c.approach = 3;
        configs.push(c);
    }
    // The close-up view, with and without frustum culling (the image is the same).
    // At the paper tier (4096 primitives of 2048 voxels, physics colour) the fill of culled
    // primitives' voxels is what culling saves.
    for (tier, cull, setting) in [
        (Tier::Lite, true, "lite, close-up, culled"),
        (Tier::Lite, false, "lite, close-up, not culled"),
        (Tier::Paper, true, "paper, physics, close-up, culled"),
        (Tier::Paper, false, "paper, physics, close-up, not culled"),
    ] {
        let mut c = base("frustum_cull", setting);
        c.knobs.cull = cull;
        c.close = true;
        c.tier = tier;
        c.student = tier == Tier::Lite;
        configs.push(c);
    }
    // The geometry's cost: lite's earlier layout (16² primitives of 8³ voxels, the same voxel
    // budget and UV map) against today's 32² × 4×4×8, with either colour.
    for (student, setting) in [(true, "16² × 8³ primitives (earlier lite), student"), (false, "16² × 8³, physics")]
    {
        let mut c = base("geometry", setting);
        c.layout = Some((16, [8, 8, 8]));
        c.student = student;
        configs.push(c);
    }
    // Operating points the presets were picked from (presets are for sessions: a moving hand,
    // so the update rate counts, as in the update_rate rows).
    for (setting, vis, spec_sub, step, every) in [
        ("grid/2, 1×1, 1 voxel", "grid/2", 1usize, 1.0f32, 1u32),
        ("grid/2, 1×1, 1 voxel, every 2nd frame", "grid/2", 1, 1.0, 2),
        ("grid/2, 1×1, 1 voxel, every 4th frame", "grid/2", 1, 1.0, 4),
        ("grid/2, every 2nd frame", "grid/2", 2, 0.5, 2),
        ("grid/2, 1 voxel, every 2nd frame", "grid/2", 2, 1.0, 2),
        ("grid/2, 1 voxel, every 4th frame", "grid/2", 2, 1.0, 4),
        ("grid/4, 1 voxel, every 2nd frame", "grid/4", 2, 1.0, 2),
        ("grid/4, 1×1, 1 voxel, every 4th frame", "grid/4", 1, 1.0, 4),
        ("full, 1 voxel, every 2nd frame", "full", 2, 1.0, 2),
        ("full, every 3rd frame", "full", 2, 0.5, 3),
    ] {
        let mut c = base("candidate", setting);
        c.knobs = Knobs {
            visibility: VisMode::parse(vis).map_err(anyhow::Error::msg)?,
            spec_sub,
            step,
            vis_every: every,
            ..d
        };
        c.approach = 3;
        configs.push(c);
    }
    for p in PRESETS {
        let mut c = base("preset", p.name);
        c.knobs = p.knobs;
        c.approach = 3;
        configs.push(c);
    }

    let pb = if a.quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(configs.len() as u64) };
    let mut points = Vec::new();
    let mut paper: Option<Arc<Prepared>> = None;
    let gpu = if a.gpu {
        let g = Arc::new(crate::gpu::Gpu::new(&crate::gpu::AdapterChoice::from_env()?)?);
        let k = Arc::new(crate::gpu::backend::Kernels::new(&g)?);
        if !a.quiet {
            eprintln!(
                "GPU column on {}{}",
                g.describe(),
                if g.is_software() { " (software: not a speed figure)" } else { "" }
            );
        }
        Some((g, k))
    } else {
        None
    };
    for c in &configs {
        pb.set_message(format!("{} {}", c.knob, c.setting));
        let prepared = match (c.tier, c.layout) {
            (Tier::Lite, Some((prims, voxels))) => {
                let spec = crate::subject::TierSpec { prims, voxels, ..lite.spec };
                Arc::new(Prepared::with_spec(subject.clone(), spec))
            }
            (Tier::Tiny, _) => tiny.clone(),
            (Tier::Lite, None) => lite.clone(),
            (Tier::Paper, _) => {
                paper.get_or_insert_with(|| Arc::new(Prepared::new(subject.clone(), Tier::Paper))).clone()
            }
        };
        let mut r = Renderer::new(prepared, c.knobs);
        if c.student {
            r.model = Some(student.clone() as Arc<dyn ColourModel>);
        }
        let mut lat = Vec::new();
        let (mut mt, mut mg) = (Vec::new(), Vec::new());
        let mut culled = 0.0f64;
        let mut march = Vec::new();
        let mut view_img = Image::default();
        // With an update rate of N, the measured frame is traced or reuses bits 1..N−1
        // frames old depending on where it falls in the schedule: every such phase is run
        // (approaches of `approach` to `approach + N − 1` frames), and errors and latencies
        // are their means.
        let phases = if c.approach > 0 { c.knobs.vis_every.max(1) as usize } else { 1 };
        for rep in 0..a.repeats + 1 {
            for (case, phase) in cases.iter().flat_map(|k| (0..phases).map(move |p| (k, p))) {
                let approach = if c.approach > 0 { c.approach + phase } else { 0 };
                let cam = if c.close {
                    case.close.0
                } else {
                    crate::frame::scene::camera_preset(case.camera, &subject, &case.scene, c.size, c.size)?
                };
                let tg = Instant::now();
                let grid = LightGrid::from_envmap(&case.env, c.env[0], c.env[1], 0.0, c.knobs.spec_sub);
                let sgrid = ShadingGrid::new(&grid);
                let grid_ms = tg.elapsed().as_secs_f64() * 1e3;
                let mut ms = if c.grid_per_frame { grid_ms } else { 0.0 };
                r.clear_caches();
                if approach > 0 {
                    // A fresh renderer per case and phase, so the update rate's phase is set.
                    let model = r.model.take();
                    r = Renderer::new(r.prepared.clone(), c.knobs);
                    r.model = model;
                    for j in (1..=approach).rev() {
                        let t0 = Instant::now();
                        r.render(&approach_scene(&case.scene, j), &grid, &sgrid, &cam)?;
                        ms += t0.elapsed().as_secs_f64() * 1e3;
                    }
                }
                let frames = passes(&cam, c.stereo);
                let mut v = 0;
                for (views, eye) in &frames {
                    let input = FrameInput {
                        scene: &case.scene,
                        grid: &grid,
                        sgrid: &sgrid,
                        views,
                        eye: Some(*eye),
                        output: Output::Views,
                        tone: Default::default(),
                    };
                    let t0 = Instant::now();
                    let tm = Backend::render(&mut r, &input)?;
                    ms += t0.elapsed().as_secs_f64() * 1e3;
                    if rep > 0 {
                        march.push(tm.march * 1e3 / views.len() as f64);
                    }
                    if rep == 0 {
                        // The first pass warms up and measures the error.
                        culled += r.culled() as f64 / (cases.len() * phases * frames.len()) as f64;
                        for k in 0..views.len() {
                            Backend::read_view(&r, k, &mut view_img)?;
                            let img = resample(&view_img, s);
                            let (teacher, gt) =
                                if c.close { (&case.close.2, &case.close.1) } else { (&case.teacher[v], &case.gt[v]) };
                            mt.push(compare(&img, teacher, s, false));
                            mg.push(compare(&img, gt, s, true));
                            v += 1;
                        }
                    }
                }
                if rep > 0 {
                    // Per frame: the approach frames and the measured one share the cost.
                    lat.push(ms / (approach + 1) as f64);
                }
            }
        }
        let mut pt = point(c.knob, &c.setting, &mut lat, &mt, &mg);
        if let Some((g, k)) = &gpu {
            if c.approach == 0 {
                pt.gpu_ms_median = gpu_latency(g, k, c, &r.prepared, Some(&student), &cases, &subject, a.repeats)?;
            }
        }
        pt.culled = culled;
        march.sort_by(f64::total_cmp);
        pt.march_ms_median = march[march.len() / 2];
        points.push(pt);
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Texture delivery (`OpenSession.delivery`): the server's work per update is the features
    // and the decode, and the client draws the posed coarse mesh with the texture. Latency is
    // the server's part; the error is of the client's draw (`frame::raster`, its CPU
    // reference) against the teacher and GT, and against the full frame at the same pose.
    let charts: Vec<Vec<[f32; 4]>> =
        lite.subject.hands.iter().map(|h| crate::subject::gltf::chart_rects(&h.coarse)).collect();
    let fills: Vec<&[u32]> = lite.hands.iter().map(|h| &h.table.source[..]).collect();
    let fast = PRESETS.iter().find(|p| p.name == "fast").context("the fast preset")?.knobs;
    for (name, knobs) in [("texture, default knobs", d), ("texture, fast preset", fast)] {
        let mut r = Renderer::new(lite.clone(), knobs);
        r.model = Some(student.clone() as Arc<dyn ColourModel>);
        let (mut lat, mut mt, mut mg, mut frame_mse) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut texels = Vec::new();
        for rep in 0..a.repeats + 1 {
            for case in &cases {
                let cam = crate::frame::scene::camera_preset(case.camera, &subject, &case.scene, a.size, a.size)?;
                let grid = LightGrid::from_envmap(&case.env, lite_env[0], lite_env[1], 0.0, knobs.spec_sub);
                let sgrid = ShadingGrid::new(&grid);
                r.clear_caches();
                let t0 = Instant::now();
                let input =
                    FrameInput { output: Output::Textures, ..FrameInput::single(&case.scene, &grid, &sgrid, &cam) };
                Backend::render(&mut r, &input)?;
                let idx = lite.hand_indices(&case.scene)?;
                let mut textures: Vec<(usize, Vec<[f32; 3]>)> = Vec::with_capacity(idx.len());
                for (k, &i) in idx.iter().enumerate() {
                    Backend::read_texture(&r, k, &mut texels)?;
                    textures.push((i, fills[i].iter().map(|&t| texels[t as usize]).collect()));
                }
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                if rep > 0 {
                    lat.push(ms);
                    continue;
                }
                let meshes: Vec<crate::frame::raster::Textured> = textures
                    .iter()
                    .map(|(i, tex)| crate::frame::raster::Textured {
                        mesh: &lite.subject.hands[*i].coarse,
                        posed: r.posed(*i),
                        charts: &charts[*i],
                        texture: tex,
                        res: lite.spec.uv_res,
                    })
                    .collect();
                let mut img = Image::default();
                crate::frame::raster::raster(&meshes, &cam, &mut img);
                let img = resample(&img, s);
                mt.push(compare(&img, &case.teacher[0], s, false));
                mg.push(compare(&img, &case.gt[0], s, true));
                r.render_with_eye(&case.scene, &grid, &sgrid, &cam, cam.position())?;
                frame_mse.push(compare(&img, &resample(&r.image, s), s, false));
            }
        }
        let m: Vec<f64> = frame_mse.iter().flatten().map(|m| m.mse).collect();
        let vs_frame = m.iter().sum::<f64>() / m.len().max(1) as f64;
        let setting = format!("{name} (client raster; {:.2} MSE×10³ vs the frame)", vs_frame * 1e3);
        points.push(point("delivery", &setting, &mut lat, &mt, &mg));
    }
    // The teacher's light budget: seconds per frame, error against the full teacher and GT.
    for share in [0.95f32, 0.8] {
        let mut lat = Vec::new();
        let (mut mt, mut mg) = (Vec::new(), Vec::new());
        for case in &cases {
            let cam = crate::frame::scene::camera_preset(case.camera, &subject, &case.scene, a.size, a.size)?;
            let grid = LightGrid::from_envmap(&case.env, lite.spec.env[0], lite.spec.env[1], 0.0, 1);
            let mut img = Image::default();
            let t0 = Instant::now();
            crate::nn::teacher::render_image(
                &teacher,
                &lite,
                &case.scene,
                &grid,
                share,
                &cam,
                0.5,
                &mut img,
                &mut |_, _| true,
            )
            .map_err(anyhow::Error::msg)?;
            lat.push(t0.elapsed().as_secs_f64() * 1e3);
            mt.push(compare(&img, &case.teacher[0], s, false));
            mg.push(compare(&img, &case.gt[0], s, true));
        }
        points.push(point("teacher_budget", &format!("{:.0}% energy", share * 100.0), &mut lat, &mt, &mg));
    }
    for p in &mut points {
        p.output = output_of(&p.knob, &p.setting, a.size);
    }
    mark_pareto(&mut points);
    std::fs::create_dir_all(&a.out).with_context(|| format!("`out` {}", a.out.display()))?;
    let mut csv = String::from(
        "knob,setting,output,latency_ms_median,latency_ms_p90,mse_teacher,psnr_teacher,ssim_teacher,mse_gt,psnr_gt,ssim_gt,pareto,culled,march_ms_median,gpu_ms_median\n",
    );
    for p in &points {
        let q = |f: &str| format!("\"{}\"", f.replace('"', "\"\""));
        csv += &format!(
            "{},{},{},{:.3},{:.3},{:.6},{:.3},{:.4},{:.6},{:.3},{:.4},{},{:.1},{:.3},{:.3}\n",
            q(&p.knob),
            q(&p.setting),
            q(&p.output),
            p.latency_ms_median,
            p.latency_ms_p90,
            p.mse_teacher,
            p.psnr_teacher,
            p.ssim_teacher,
            p.mse_gt,
            p.psnr_gt,
            p.ssim_gt,
            p.pareto,
            p.culled,
            p.march_ms_median,
            p.gpu_ms_median
        );
    }
    crate::encode::write_atomic(&a.out.join("trade.csv"), csv.as_bytes())?;
    crate::encode::write_atomic(&a.out.join("trade.md"), markdown(&points).as_bytes())?;
    let json = serde_json::json!({
        "cases": a.cases, "size": a.size, "spp": a.spp, "repeats": a.repeats,
        "threads": rayon::current_num_threads(), "points": points,
    });
    crate::encode::write_atomic(&a.out.join("trade.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    let plotted = plot(&points, &a.out);
    println!(
        "relit bench trade: {} cases at {}², {} timed passes, {} threads",
        a.cases,
        a.size,
        a.repeats,
        rayon::current_num_threads()
    );
    println!(
        "{:<15}{:<32}{:>10}{:>10}{:>10}{:>13}{:>10}{:>13}{:>10}  front{}",
        "knob",
        "setting",
        "p50 ms",
        "p90 ms",
        "march ms",
        "MSE×10³ T",
        "PSNR T",
        "MSE×10³ GT",
        "PSNR GT",
        if a.gpu { "    GPU ms" } else { "" }
    );
    for p in &points {
        println!(
            "{:<15}{:<32}{:>10.1}{:>10.1}{:>10.1}{:>13.2}{:>10.2}{:>13.2}{:>10.2}  {:<5}{}",
            p.knob,
            p.setting,
            p.latency_ms_median,
            p.latency_ms_p90,
            p.march_ms_median,
            p.mse_teacher * 1e3,
            p.psnr_teacher,
            p.mse_gt * 1e3,
            p.psnr_gt,
            if p.pareto { "*" } else { "" },
            if a.gpu { format!("{:>10.1}", p.gpu_ms_median) } else { String::new() }
        );
    }
    match plotted {
        Ok(()) => println!("wrote {}/trade.{{csv,json,md,svg,png}}", a.out.display()),
        Err(e) => println!("wrote {}/trade.{{csv,json,md}}; no plot: {e}", a.out.display()),
    }
    Ok(())
}

/// The trade table as Markdown (the README includes `trade.md`); ★ marks the Pareto front
/// against the ground truth among the points of the same output.
pub fn markdown(points: &[Point]) -> String {
    let mut s = String::from(
        "| knob | setting | output | p50 ms | p90 ms | march ms | MSE×10³ vs teacher | PSNR vs teacher | MSE×10³ vs GT | PSNR vs GT | SSIM vs GT | front of its output |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let ms = |v: f64| if v.is_finite() { format!("{v:.1}") } else { "–".into() };
    for p in points {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {} |\n",
            p.knob,
            p.setting,
            p.output,
            ms(p.latency_ms_median),
            ms(p.latency_ms_p90),
            ms(p.march_ms_median),
            p.mse_teacher * 1e3,
            p.psnr_teacher,
            p.mse_gt * 1e3,
            p.psnr_gt,
            p.ssim_gt,
            if p.pareto { "★" } else { "" }
        ));
    }
    s
}

fn compare(img: &Image, reference: &Image, s: usize, both: bool) -> Option<Metrics> {
    let mask: Vec<bool> = (0..s * s)
        .map(|p| reference.rgba[p][3] > 0.5 && (!both || img.rgba[p][3] > 0.5) && (both || img.rgba[p][3] > 0.0))
        .collect();
    let rgb = |i: &Image| i.rgba.iter().map(|p| [p[0], p[1], p[2]]).collect::<Vec<_>>();
    metrics(&rgb(img), &rgb(reference), &mask, s, s)
}

fn point(knob: &str, setting: &str, lat: &mut [f64], mt: &[Option<Metrics>], mg: &[Option<Metrics>]) -> Point {
    lat.sort_by(f64::total_cmp);
    let q = |f: f64| lat[((lat.len() - 1) as f64 * f).round() as usize];
    let mean = |m: &[Option<Metrics>], g: fn(&Metrics) -> f64| {
        let v: Vec<f64> = m.iter().flatten().map(g).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    Point {
        knob: knob.into(),
        setting: setting.into(),
        output: String::new(),
        latency_ms_median: q(0.5),
        latency_ms_p90: q(0.9),
        mse_teacher: mean(mt, |m| m.mse),
        psnr_teacher: mean(mt, |m| m.psnr),
        ssim_teacher: mean(mt, |m| m.ssim),
        mse_gt: mean(mg, |m| m.mse),
        psnr_gt: mean(mg, |m| m.psnr),
        ssim_gt: mean(mg, |m| m.ssim),
        pareto: false,
        culled: 0.0,
        march_ms_median: f64::NAN,
        gpu_ms_median: f64::NAN,
    }
}

/// Median frame time of configuration `c` on the GPU path over the cases (`repeats` passes
/// after one warm-up).
#[allow(clippy::too_many_arguments)]
fn gpu_latency(
    g: &Arc<crate::gpu::Gpu>,
    k: &Arc<crate::gpu::backend::Kernels>,
    c: &Config,
    prepared: &Arc<Prepared>,
    student: Option<&Arc<crate::nn::infer::FastStudentModel>>,
    cases: &[Case],
    subject: &Subject,
    repeats: usize,
) -> Result<f64> {
    let px = (c.size * c.size) as usize;
    let mut f = crate::gpu::backend::GpuFrame::new(g.clone(), k.clone(), prepared.clone(), c.knobs, px)?;
    if c.student {
        f.set_student(student.cloned())?;
    }
    let mut lat = Vec::new();
    for rep in 0..repeats + 1 {
        for case in cases {
            let cam = if c.close {
                case.close.0
            } else {
                crate::frame::scene::camera_preset(case.camera, subject, &case.scene, c.size, c.size)?
            };
            let t0 = Instant::now();
            let grid = LightGrid::from_envmap(&case.env, c.env[0], c.env[1], 0.0, c.knobs.spec_sub);
            let sgrid = ShadingGrid::new(&grid);
            for (views, eye) in passes(&cam, c.stereo) {
                let input = FrameInput {
                    scene: &case.scene,
                    grid: &grid,
                    sgrid: &sgrid,
                    views: &views,
                    eye: Some(eye),
                    output: Output::Views,
                    tone: Default::default(),
                };
                Backend::render(&mut f, &input)?;
                for v in 0..views.len() {
                    f.read_rgba8_view(v)?;
                }
            }
            if rep > 0 {
                lat.push(t0.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    lat.sort_by(f64::total_cmp);
    Ok(lat[lat.len() / 2])
}

/// The output a knob's row delivers: a frame of the held-out views at the run's size (every
/// row that only changes how that frame is made, the teacher's included), or another thing:
/// a stereo pair, a texture drawn by the client, a close-up (another view), an image of
/// another size.
pub fn output_of(knob: &str, setting: &str, size: u32) -> String {
    match knob {
        "stereo" => format!("stereo pair {size}²"),
        "delivery" => format!("texture, drawn {size}²"),
        "frustum_cull" => format!("close-up {size}²"),
        "resolution" => format!("frame {setting}"),
        _ => format!("frame {size}²"),
    }
}

/// Mark each point that no other point of its output dominates (as fast or faster and as
/// close or closer to the ground truth, strictly one of them).
fn mark_pareto(points: &mut [Point]) {
    let snapshot: Vec<(f64, f64, String)> =
        points.iter().map(|p| (p.latency_ms_median, p.mse_gt, p.output.clone())).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (l, e, out) = &snapshot[i];
        p.pareto = !snapshot
            .iter()
            .enumerate()
            .any(|(j, (l2, e2, o2))| j != i && o2 == out && l2 <= l && e2 <= e && (l2 < l || e2 < e));
    }
}

/// Bilinear resampling of a premultiplied image to `s`×`s` (the identity at the same size).
fn resample(img: &Image, s: usize) -> Image {
    if img.width == s && img.height == s {
        return img.clone();
    }
    let mut out = Image::default();
    out.resize(s, s);
    let (w, h) = (img.width, img.height);
    for y in 0..s {
        for x in 0..s {
            let fx = ((x as f32 + 0.5) * w as f32 / s as f32 - 0.5).clamp(0.0, (w - 1) as f32);
            let fy = ((y as f32 + 0.5) * h as f32 / s as f32 - 0.5).clamp(0.0, (h - 1) as f32);
            let (x0, y0) = (fx as usize, fy as usize);
            let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
            let (ax, ay) = (fx - x0 as f32, fy - y0 as f32);
            let px = |xx: usize, yy: usize| img.rgba[yy * w + xx];
            let mut v = [0.0f32; 4];
            for (c, vc) in v.iter_mut().enumerate() {
                let top = px(x0, y0)[c] * (1.0 - ax) + px(x1, y0)[c] * ax;
                let bot = px(x0, y1)[c] * (1.0 - ax) + px(x1, y1)[c] * ax;
                *vc = top * (1.0 - ay) + bot * ay;
            }
            out.rgba[y * s + x] = v;
        }
    }
    out
}

/// Why the trade plot was not drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: {source}", path.display())]
    Io { path: std::path::PathBuf, source: std::io::Error },
    #[error("plot: {0}")]
    Plot(String),
}

impl PlotError {
    fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PlotError + '_ {
        move |source| PlotError::Io { path: path.to_path_buf(), source }
    }
}

/// Where `plot` looks for a TrueType font (plotters' ab_glyph text needs one); the
/// `RELIT_FONT` environment variable overrides.
const FONTS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

pub(crate) fn register_font() -> Result<(), PlotError> {
    use std::sync::OnceLock;
    // Registered once per process; a failure is remembered as its message.
    static DONE: OnceLock<Option<String>> = OnceLock::new();
    let failed = DONE.get_or_init(|| {
        let candidates: Vec<String> = std::env::var("RELIT_FONT").into_iter().chain(FONTS.map(String::from)).collect();
        let Some(path) = candidates.iter().find(|p| Path::new(p).is_file()) else {
            return Some(format!("no TrueType font at {candidates:?} (set RELIT_FONT)"));
        };
        let bytes: &'static [u8] = match std::fs::read(path) {
            Ok(b) => Box::leak(b.into_boxed_slice()),
            Err(e) => return Some(format!("{path}: {e}")),
        };
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
            .err()
            .map(|_| format!("{path}: not a usable font"))
    });
    failed.clone().map_or(Ok(()), |m| Err(PlotError::Plot(m)))
}

/// The speed/accuracy trade: latency (log axis) against MSE vs ground truth, one series per
/// knob, the Pareto front as a line; `trade.svg` and `trade.png` in `dir` (atomic writes).
pub fn plot(points: &[Point], dir: &Path) -> Result<(), PlotError> {
    register_font()?;
    let mut svg = String::new();
    draw_trade(plotters::backend::SVGBackend::with_string(&mut svg, (900, 560)), points)?;
    let svg_path = dir.join("trade.svg");
    crate::encode::write_atomic(&svg_path, svg.as_bytes()).map_err(PlotError::io(&svg_path))?;
    let (w, h) = (1200u32, 750u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw_trade(plotters::backend::BitMapBackend::with_buffer(&mut buf, (w, h)), points)?;
    let img = image::RgbImage::from_raw(w, h, buf).ok_or_else(|| PlotError::Plot("plot buffer size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| PlotError::Plot(e.to_string()))?;
    let png_path = dir.join("trade.png");
    crate::encode::write_atomic(&png_path, &png).map_err(PlotError::io(&png_path))
}

fn draw_trade<DB: plotters::prelude::DrawingBackend>(backend: DB, points: &[Point]) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| PlotError::Plot(e.to_string());
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let pts: Vec<&Point> =
        points.iter().filter(|p| p.latency_ms_median > 0.0 && p.mse_gt.is_finite() && p.mse_gt > 0.0).collect();
    if pts.is_empty() {
        return Err(PlotError::Plot("no finite points".into()));
    }
    let (lo_x, hi_x) =
        pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.latency_ms_median), b.max(p.latency_ms_median)));
    let (lo_y, hi_y) =
        pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.mse_gt * 1e3), b.max(p.mse_gt * 1e3)));
    let mut chart = ChartBuilder::on(&root)
        .caption("relit: latency against error (lower left is better)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d((lo_x * 0.7..hi_x * 1.4).log_scale(), (lo_y * 0.9..hi_y * 1.1).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("frame latency, median ms (log)")
        .y_desc("MSE × 10³ against ground truth (log)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let mut knobs: Vec<&str> = pts.iter().map(|p| p.knob.as_str()).collect();
    knobs.dedup();
    knobs.sort();
    knobs.dedup();
    for (i, k) in knobs.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let series: Vec<(f64, f64)> =
            pts.iter().filter(|p| p.knob == *k).map(|p| (p.latency_ms_median, p.mse_gt * 1e3)).collect();
        chart
            .draw_series(series.iter().map(|&(x, y)| Circle::new((x, y), 5, colour.filled())))
            .map_err(err)?
            .label(*k)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    // One front per output: the frames' in black, each other output's (texture, stereo,
    // close-up) dashed in the colour of the knob whose rows make it.
    let mut outputs: Vec<&str> = Vec::new();
    for p in pts.iter().filter(|p| p.pareto) {
        if !outputs.contains(&p.output.as_str()) {
            outputs.push(&p.output);
        }
    }
    outputs.sort_by_key(|o| !o.starts_with("frame") as u8);
    for (i, o) in outputs.iter().enumerate() {
        let on: Vec<&&Point> = pts.iter().filter(|p| p.pareto && p.output == *o).collect();
        if on.len() < 2 {
            continue;
        }
        let mut front: Vec<(f64, f64)> = on.iter().map(|p| (p.latency_ms_median, p.mse_gt * 1e3)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let label = format!("Pareto front: {o}");
        if i == 0 {
            chart
                .draw_series(LineSeries::new(front, BLACK.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(|(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], BLACK.stroke_width(2)));
        } else {
            let k = knobs.iter().position(|k| *k == on[0].knob).unwrap_or(0);
            let colour = Palette99::pick(k).to_rgba();
            chart
                .draw_series(DashedLineSeries::new(front, 6, 4, colour.stroke_width(2)))
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], colour.stroke_width(2)));
        }
    }
    let frame_output = outputs.first().copied().unwrap_or("");
    for p in pts.iter().filter(|p| (p.pareto && p.output == frame_output) || p.knob == "preset") {
        chart
            .draw_series(std::iter::once(Text::new(
                p.setting.clone(),
                (p.latency_ms_median * 1.04, p.mse_gt * 1e3),
                ("sans-serif", 12),
            )))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(l: f64, e: f64) -> Point {
        Point {
            knob: "k".into(),
            setting: "s".into(),
            output: "frame 128²".into(),
            latency_ms_median: l,
            latency_ms_p90: l,
            mse_teacher: e,
            psnr_teacher: 0.0,
            ssim_teacher: 0.0,
            mse_gt: e,
            psnr_gt: 0.0,
            ssim_gt: 0.0,
            pareto: false,
            culled: 0.0,
            march_ms_median: 0.0,
            gpu_ms_median: f64::NAN,
        }
    }

    /// trade.json reads back (`--plot-only`), unmeasured figures (NaN, null in JSON) included.
    #[test]
    fn points_read_back_from_their_json() {
        let mut p = pt(10.0, 5.0);
        p.march_ms_median = 3.5;
        let json = serde_json::json!({ "points": [p.clone()] });
        let back: Vec<Point> = serde_json::from_value(json["points"].clone()).unwrap();
        assert!(back[0].gpu_ms_median.is_nan(), "null reads as NaN");
        assert_eq!((back[0].latency_ms_median, back[0].march_ms_median, &back[0].output), (10.0, 3.5, &p.output));
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let mut p = vec![
            pt(10.0, 5.0),
            pt(20.0, 3.0),
            pt(30.0, 4.0),
            pt(5.0, 9.0),
            pt(20.0, 3.0),
            pt(1.0, 3.0),
            pt(40.0, 2.0),
            pt(50.0, 2.5),
        ];
        for q in &mut p[5..] {
            q.output = output_of("delivery", "texture", 128);
        }
        mark_pareto(&mut p);
        let front: Vec<bool> = p.iter().map(|x| x.pareto).collect();
        // (30, 4) is dominated by (20, 3); equal points do not dominate each other; another
        // output's (1, 3) dominates none of the frames (it would dominate three) and has a
        // front of its own, on which (50, 2.5) is dominated by (40, 2).
        assert_eq!(front, [true, true, false, true, true, true, true, false]);
        assert_eq!(output_of("resolution", "64²", 128), "frame 64²");
        assert_eq!(output_of("preset", "fast", 128), output_of("default", "lite", 128));
    }
}
