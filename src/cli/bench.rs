//! `relit bench`: per-stage medians for one and two hands at lite/256², visibility by
//! projection against obvhs rays on the same rays (time and bits), and each speed knob's
//! latency against its error. A benchmark, never a test: nothing here gates CI.

use crate::camera::Camera;
use crate::envmap::{procedural, LightGrid};
use crate::features::shading::ShadingGrid;
use crate::features::visibility::{SceneBvh, VisDirections};
use crate::frame::scene::{arrange, camera_preset};
use crate::frame::{Knobs, Prepared, Renderer, SceneHand, Timings, VisMode};
use crate::math::Side;
use crate::mvp::march::Image;
use crate::subject::pose::Pose;
use crate::subject::{Subject, Tier};
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// `trade`: the speed/accuracy sweep (`relit bench trade --help`).
    #[command(subcommand)]
    pub sub: Option<BenchCmd>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Timed frames per configuration (after 2 warm-up frames).
    #[arg(long, default_value_t = 15)]
    pub frames: usize,
    #[arg(long, default_value = "lite")]
    pub tier: String,
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// `cpu`: the CPU stages and networks; `gpu`: the GPU path per stage (timestamp queries)
    /// beside the CPU renderer in the same run; `auto`: `gpu` on a hardware adapter, else `cpu`.
    #[arg(long, default_value = "cpu")]
    pub device: String,
    /// With `--device gpu`: auto, discrete, integrated, software, or part of an adapter name.
    #[arg(long, env = "RELIT_ADAPTER", default_value = "auto")]
    pub adapter: String,
}

#[derive(Serialize, Default)]
struct StageRow {
    scene: String,
    median_ms: std::collections::BTreeMap<String, f64>,
    total_ms: f64,
    rays_per_frame: u64,
}

#[derive(Serialize)]
struct KnobRow {
    knob: String,
    setting: String,
    /// Median of the stages the knob affects (ms).
    latency_ms: f64,
    stages: String,
    /// Relative L2 error of the per-vertex features against the reference setting.
    feature_rel_l2: f64,
    /// PSNR (dB) of the tone-mapped frame on hand pixels against the reference setting.
    image_psnr_db: f64,
}

#[derive(Serialize)]
struct Report {
    machine_threads: usize,
    tier: String,
    size: u32,
    frames: usize,
    stages: Vec<StageRow>,
    /// Visibility by projection against obvhs rays, per mode and scene.
    visibility: Vec<VisRow>,
    /// The march by screen tiles against the BVH per pixel, per scene and step.
    march: Vec<MarchRow>,
    /// Whole frames (student colour, tone map) at the default knobs and each preset.
    whole: Vec<FrameRow>,
    knobs: Vec<KnobRow>,
    reference: Vec<RefRow>,
    networks: NetBench,
}

#[derive(Serialize, Default)]
struct NetBench {
    matmul_gflops: f64,
    student_gflop_per_hand: f64,
    /// (batch, median ms, GFLOP/s, share of the matmul rate)
    student_decode: Vec<(usize, f64, f64, f64)>,
    /// The same for the direct-convolution inference decoder (`nn::infer`) the renderer runs.
    student_fast_decode: Vec<(usize, f64, f64, f64)>,
    teacher_gflop_per_light: f64,
    /// (budget share, lights, seconds per frame: one hand, one view, relative L2 error of
    /// the texel colours against all lights; the shipped teacher where it applies)
    teacher_frame: Vec<(f32, usize, f64, f64)>,
    student_over_teacher: f64,
}

/// Network timings: a 1024² matmul on the same backend for scale, the student decoder at
/// batch 1 and 8, the teacher per frame at full and budgeted light counts. Weights do not
/// change the time, so freshly initialised nets of the shipped architectures are timed.
fn net_bench(prepared: &Prepared, scene: &[SceneHand], frames: usize) -> anyhow::Result<NetBench> {
    use crate::nn::{
        geom::{FrameGeom, Geoms},
        net::Net,
        student::{Inputs, Student, Variant},
        teacher,
    };
    use burn::tensor::{Distribution, Tensor};
    let dev = burn::tensor::Device::default();
    let mut nb = NetBench::default();
    let n = 1024;
    let a = Tensor::<2>::random([n, n], Distribution::Normal(0.0, 1.0), &dev);
    let _ = a.clone().matmul(a.clone()).into_data();
    let mut mm: Vec<f64> = (0..5)
        .map(|_| {
            let t0 = Instant::now();
            let _ = a.clone().matmul(a.clone()).into_data();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    nb.matmul_gflops = 2.0 * (n * n * n) as f64 / median(&mut mm) / 1e9;
    let res = prepared.spec.uv_res;
    let [rows, cols] = prepared.spec.env;
    let spec = Variant::Ours.spec(res, rows * cols);
    nb.student_gflop_per_hand = spec.flops() / 1e9;
    let st = Student { variant: Variant::Ours, net: Net::new(&spec, &dev), spec: spec.clone(), dev: dev.clone() };
    let plane = res * res;
    let inp = Inputs {
        x: vec![0.1; spec.in_ch * plane],
        joint: vec![0.05; crate::nn::inputs::JOINT_IN * plane],
        env: Vec::new(),
        s: 1.0,
        base: vec![[0.05; 3]; plane],
    };
    for b in [1usize, 8] {
        let batch: Vec<&Inputs> = (0..b).map(|_| &inp).collect();
        let mut out = vec![Vec::new(); b];
        st.colour_batch(&batch, &mut out);
        let mut ts: Vec<f64> = (0..frames.max(3))
            .map(|_| {
                let t0 = Instant::now();
                st.colour_batch(&batch, &mut out);
                t0.elapsed().as_secs_f64()
            })
            .collect();
        let t = median(&mut ts);
        let gf = spec.flops() * b as f64 / t / 1e9;
        nb.student_decode.push((b, t * 1e3, gf, gf / nb.matmul_gflops));
    }
    let fast = crate::nn::infer::FastStudent::new(&spec, &st.net).map_err(anyhow::Error::msg)?;
    let base_planes = vec![[0.05f32; 3]; plane];
    let base = spec.physics_base.then_some(&base_planes[..]);
    let mut outs = vec![Vec::new(); 8];
    for b in [1usize, 8] {
        let run = |outs: &mut [Vec<[f32; 3]>]| {
            for o in outs.iter_mut().take(b) {
                fast.decode(&inp.x, 1.0, &inp.joint, base, 1.0, o);
            }
        };
        run(&mut outs);
        let mut ts: Vec<f64> = (0..frames.max(3))
            .map(|_| {
                let t0 = Instant::now();
                run(&mut outs);
                t0.elapsed().as_secs_f64()
            })
            .collect();
        let t = median(&mut ts);
        let gf = fast.flops() * b as f64 / t / 1e9;
        nb.student_fast_decode.push((b, t * 1e3, gf, gf / nb.matmul_gflops));
    }
    let tspec = teacher::spec(res);
    nb.teacher_gflop_per_light = tspec.flops() / 1e9;
    let t = crate::nn::shipped::teacher(prepared)
        .unwrap_or_else(|| teacher::Teacher::new(tspec.clone(), Net::new(&tspec, &dev), dev.clone()));
    let geoms = Geoms::new(prepared);
    let fg = FrameGeom::new(prepared, &geoms, scene).map_err(anyhow::Error::msg)?;
    let env = procedural::from_name("sky")?;
    let grid = LightGrid::from_envmap(&env, rows, cols, 0.0, 1);
    let eye = glam::Vec3A::new(0.0, 0.0, 0.6);
    let mut full: Vec<Vec<[f32; 3]>> = Vec::new();
    for share in [1.0f32, 0.99, 0.95, 0.9, 0.8] {
        let mut out = vec![Vec::new(); fg.hands.len()];
        let t0 = Instant::now();
        let (_, lights) = t.colour_env(&fg, &grid, share, eye, &mut out);
        let secs = t0.elapsed().as_secs_f64();
        if full.is_empty() {
            full = out.clone();
        }
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for (a, b) in out.iter().flatten().zip(full.iter().flatten()) {
            for c in 0..3 {
                num += ((a[c] - b[c]) as f64).powi(2);
                den += (b[c] as f64).powi(2);
            }
        }
        nb.teacher_frame.push((share, lights, secs, (num / den.max(1e-30)).sqrt()));
    }
    nb.student_over_teacher = nb.teacher_frame[0].2 / (nb.student_fast_decode[0].1 / 1e3);
    Ok(nb)
}

#[derive(Serialize)]
struct RefRow {
    lighting: String,
    size: u32,
    spp: u32,
    bounces: u32,
    seconds_per_image: f64,
    msamples_per_s: f64,
}

pub(crate) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        0.0
    } else {
        v[v.len() / 2]
    }
}

struct Setup {
    grid: LightGrid,
    sgrid: ShadingGrid,
}

fn setup(spec_sub: usize) -> Setup {
    let env = procedural::from_name("studio").expect("preset");
    let grid = LightGrid::from_envmap(&env, 16, 32, 0.0, spec_sub);
    let sgrid = ShadingGrid::new(&grid);
    Setup { grid, sgrid }
}

/// Time `frames` renders; returns per-stage medians, the last renderer, the most rays in a
/// frame and the mean (amortised) time of the visibility-bearing stages.
fn time_frames(
    prepared: &Arc<Prepared>,
    knobs: Knobs,
    scenes: &[Vec<SceneHand>],
    cam: &Camera,
    st: &Setup,
    frames: usize,
) -> (Timings, Renderer, u64, f64) {
    let mut r = Renderer::new(prepared.clone(), knobs);
    let mut all: Vec<Timings> = Vec::new();
    let mut rays = 0;
    for f in 0..frames + 2 {
        let scene = &scenes[f % scenes.len()];
        // Every frame cold (the per-session caches would skip most stages of a static scene),
        // except in update-rate runs, whose point is reuse across a moving sequence.
        if scenes.len() == 1 {
            r.clear_caches();
        }
        let t = r.render(scene, &st.grid, &st.sgrid, cam).expect("render");
        if f >= 2 {
            all.push(t);
            rays = rays.max(r.rays);
        }
    }
    let mut med = Timings::default();
    let pick = |get: fn(&Timings) -> f64| median(&mut all.iter().map(get).collect::<Vec<_>>());
    med.lbs = pick(|t| t.lbs);
    med.bvh = pick(|t| t.bvh);
    med.visibility = pick(|t| t.visibility);
    med.shading = pick(|t| t.shading);
    med.projection = pick(|t| t.projection);
    med.colour = pick(|t| t.colour);
    med.march = pick(|t| t.march);
    let mean = all.iter().map(|t| t.bvh + t.visibility + t.shading).sum::<f64>() / all.len() as f64;
    (med, r, rays, mean)
}

fn tonemapped(img: &Image) -> Vec<u8> {
    let mut px = Vec::new();
    crate::encode::tonemap_rgba8(img, crate::encode::ToneMap::default(), &mut px);
    px
}

/// PSNR over pixels where either image has coverage, on tone-mapped premultiplied values.
fn psnr(a: &Image, b: &Image) -> f64 {
    let (pa, pb) = (tonemapped(a), tonemapped(b));
    let (mut se, mut n) = (0.0f64, 0usize);
    for i in 0..a.rgba.len() {
        if a.rgba[i][3] > 0.01 || b.rgba[i][3] > 0.01 {
            for c in 0..3 {
                let x = pa[4 * i + c] as f64 * pa[4 * i + 3] as f64 / (255.0 * 255.0);
                let y = pb[4 * i + c] as f64 * pb[4 * i + 3] as f64 / (255.0 * 255.0);
                se += (x - y).powi(2);
                n += 1;
            }
        }
    }
    if n == 0 || se == 0.0 {
        return f64::INFINITY;
    }
    10.0 * (1.0 / (se / n as f64)).log10()
}

fn feature_err(a: &Renderer, b: &Renderer, hands: usize) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..hands {
        for (x, y) in a.vertex_features(i).iter().zip(b.vertex_features(i)) {
            for c in 0..12 {
                num += ((x[c] - y[c]) as f64).powi(2);
                den += (x[c] as f64).powi(2);
            }
        }
    }
    (num / den.max(1e-30)).sqrt()
}

/// A whole frame as a session renders it: the shipped student's colour and the tone map,
/// on a moving hand (8 frames from relaxed towards a fist, as the update-rate rows), so
/// `vis_every` counts.
#[derive(Serialize)]
struct FrameRow {
    scene: String,
    knobs: String,
    /// "mono", "stereo" (each eye shaded at its own position, a feature pass per eye, as a
    /// session without `stereo_shared` renders) or "stereo, shared" (one feature pass at the
    /// centre eye for both).
    views: String,
    /// Mean per frame over the sequence (ms): all stages, the decode and the tone map, every
    /// view.
    frame_ms: f64,
    /// The slowest frame of the sequence (ms).
    max_ms: f64,
    /// Mean visibility (and its scene set-up) per frame (ms).
    visibility_ms: f64,
    decode_ms: f64,
    /// Mean PNG encoding of the frame's views per frame (ms): what a session's reply adds at
    /// its default encoding, outside `frame_ms`.
    png_ms: f64,
}

/// The right eye of a stereo pair whose left eye is `cam` (64 mm to its right).
fn right_eye(cam: &Camera) -> Camera {
    let mut c = *cam;
    c.world_from_cam.translation += c.world_from_cam.matrix3.x_axis * 0.064;
    c
}

/// Whole frames of `seq` through the [`crate::frame::Backend`] a session renders with: one
/// view (`stereo` None), or a stereo pair with the right eye 64 mm beside `cam`, shaded at
/// each eye (`Some(false)`) or at their centre (`Some(true)`).
fn frame_row(
    prepared: &Arc<Prepared>,
    name: &str,
    knobs: Knobs,
    seq: &[Vec<SceneHand>],
    cam: &Camera,
    stereo: Option<bool>,
) -> FrameRow {
    use crate::frame::{Backend, FrameInput, Output};
    let st = setup(knobs.spec_sub);
    let mut r = Renderer::new(prepared.clone(), knobs);
    r.model = crate::nn::shipped::student(prepared).map(|m| m as Arc<dyn crate::frame::ColourModel>);
    let views: Vec<Camera> = if stereo.is_some() { vec![*cam, right_eye(cam)] } else { vec![*cam] };
    let centre = views.iter().map(|c| c.position()).sum::<glam::Vec3A>() / views.len() as f32;
    let tone = crate::encode::ToneMap::default();
    let mut px = Vec::new();
    // One pass to warm up, then the timed one.
    let (mut total, mut max, mut vis, mut dec, mut png) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for pass in 0..2 {
        r.clear_caches();
        for scene in seq {
            let t0 = Instant::now();
            // Shared: one frame of both views at the centre; otherwise a frame per view, each
            // shaded at its own eye (the frame plan's `eye: None`).
            let mut t = crate::frame::Timings::default();
            let mut render = |vs: &[Camera], eye: Option<glam::Vec3A>, r: &mut Renderer| {
                let input =
                    FrameInput { scene, grid: &st.grid, sgrid: &st.sgrid, views: vs, eye, output: Output::Views, tone };
                let s = Backend::render(r, &input).expect("render");
                for v in 0..vs.len() {
                    r.read_rgba8(v, &mut px).expect("view");
                }
                s
            };
            if stereo == Some(true) {
                t = render(&views, Some(centre), &mut r);
            } else {
                for v in &views {
                    let s = render(std::slice::from_ref(v), None, &mut r);
                    (t.bvh, t.visibility, t.colour) = (t.bvh + s.bvh, t.visibility + s.visibility, t.colour + s.colour);
                }
            }
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            let e0 = Instant::now();
            for _ in &views {
                let (w, h) = (cam.width as usize, cam.height as usize);
                std::hint::black_box(crate::encode::encode_png_rgba8(w, h, &px).expect("png"));
            }
            let png_ms = e0.elapsed().as_secs_f64() * 1e3;
            if pass == 1 {
                total += ms;
                max = max.max(ms);
                vis += (t.bvh + t.visibility) * 1e3;
                dec += t.colour * 1e3;
                png += png_ms;
            }
        }
    }
    let n = seq.len() as f64;
    FrameRow {
        scene: if seq[0].len() == 1 { "one hand".into() } else { "two hands".into() },
        knobs: name.into(),
        views: match stereo {
            None => "mono".into(),
            Some(false) => "stereo".into(),
            Some(true) => "stereo, shared".into(),
        },
        frame_ms: total / n,
        max_ms: max,
        visibility_ms: vis / n,
        decode_ms: dec / n,
        png_ms: png / n,
    }
}

/// The march of one view by screen tiles (the frame's) against each pixel asking the BVH,
/// on the same filled scene.
#[derive(Serialize)]
struct MarchRow {
    scene: String,
    /// Step in voxels.
    step: f32,
    /// Pixels that see a box.
    covered: usize,
    /// Median ms of the frame's march (tiles).
    tiles_ms: f64,
    /// Median ms with each pixel's candidates from the BVH.
    bvh_ms: f64,
    /// Pixels whose RGBA or depth differ between the two (bits).
    pixels_differ: usize,
    pixels: usize,
}

/// Time [`crate::mvp::march::march`] against [`crate::mvp::march::march_by_bvh`] on the
/// scene `r` marched last, at `step` voxels (`base` is the step it was filled at).
fn march_against_bvh(label: &str, r: &Renderer, cam: &Camera, base: f32, step: f32, frames: usize) -> MarchRow {
    use crate::mvp::march::{march, march_by_bvh, MarchParams};
    let (scene, p) = r.march_scene();
    let params = MarchParams { step: p.step / base * step, t_min: p.t_min };
    let (mut a, mut b) = (Image::default(), Image::default());
    let time = |f: &dyn Fn(&mut Image), img: &mut Image| {
        let mut ts: Vec<f64> = (0..frames + 1)
            .map(|_| {
                let t0 = Instant::now();
                f(img);
                t0.elapsed().as_secs_f64() * 1e3
            })
            .skip(1)
            .collect();
        median(&mut ts)
    };
    let tiles_ms = time(&|img| march(scene, cam, &params, img), &mut a);
    let bvh_ms = time(&|img| march_by_bvh(scene, cam, &params, img), &mut b);
    let same = |i: usize| {
        a.rgba[i].map(f32::to_bits) == b.rgba[i].map(f32::to_bits) && a.depth[i].to_bits() == b.depth[i].to_bits()
    };
    MarchRow {
        scene: label.into(),
        step,
        covered: a.rgba.iter().filter(|c| c[3] > 0.0).count(),
        tiles_ms,
        bvh_ms,
        pixels_differ: (0..a.rgba.len()).filter(|&i| !same(i)).count(),
        pixels: a.rgba.len(),
    }
}

/// One visibility mode computed by projection (the frame's method) and ray by ray with
/// obvhs (the reference), on the same scene and rays.
#[derive(Serialize)]
struct VisRow {
    scene: String,
    mode: String,
    rays: u64,
    /// Median ms of the frame's visibility (projection, both hands at once).
    ours_ms: f64,
    /// Best-of-5 ms of obvhs tracing the same rule ray by ray (`features::visibility::traced`).
    traced_ms: f64,
    /// Bits of ours that differ from the ray-traced ones.
    bits_differ: u64,
    bits: u64,
}

/// Visibility of `scene` in `mode` by projection and by obvhs rays: time and bit agreement.
fn vis_against_rays(
    prepared: &Prepared,
    scene: &[SceneHand],
    grid: &LightGrid,
    mode: VisMode,
    frames: usize,
) -> VisRow {
    use crate::features::visibility::{traced, HandRays, Tracer, Visibility};
    let subject = &prepared.subject;
    let idx = prepared.hand_indices(scene).expect("hands");
    let posed: Vec<crate::subject::mesh::Posed> = scene
        .iter()
        .zip(&idx)
        .map(|(h, &i)| {
            let mut p = crate::subject::mesh::Posed::default();
            let hand = &subject.hands[i];
            crate::subject::mesh::skin(&hand.coarse, &h.pose.skinning_matrices(&hand.skeleton), &mut p);
            p
        })
        .collect();
    let hands: Vec<HandRays> = idx
        .iter()
        .zip(&posed)
        .map(|(&i, p)| HandRays {
            mesh: &subject.hands[i].coarse,
            posed: p,
            dedup: &prepared.hands[i].dedup,
            facing: prepared.hands[i].facing,
            eps: prepared.hands[i].eps,
        })
        .collect();
    let f = mode.factor().expect("a traced mode");
    let dirs = VisDirections::new(grid, f);
    let fine = VisDirections::new(grid, 1);
    let adaptive = matches!(mode, VisMode::Adaptive(_));
    let mut tracer = Tracer::default();
    let mut ours: Vec<Visibility> = hands.iter().map(|_| Visibility::default()).collect();
    let mut rays = 0;
    let mut ts: Vec<f64> = (0..frames.max(3) + 1)
        .map(|_| {
            let mut refs: Vec<&mut Visibility> = ours.iter_mut().collect();
            let t0 = Instant::now();
            rays = if adaptive {
                tracer.compute_adaptive(&hands, &dirs, &fine, &mut refs)
            } else {
                tracer.compute(&hands, &dirs, &mut refs)
            };
            t0.elapsed().as_secs_f64()
        })
        .skip(1)
        .collect();
    let ours_ms = median(&mut ts) * 1e3;
    let meshes: Vec<_> = hands.iter().map(|h| (h.mesh, h.posed)).collect();
    let bvh = SceneBvh::build(&meshes);
    let mut refv: Vec<Visibility> = hands.iter().map(|_| Visibility::default()).collect();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t0 = Instant::now();
        for (h, v) in hands.iter().zip(refv.iter_mut()) {
            if adaptive {
                traced::compute_adaptive(&bvh, h.posed, &h.dedup.dup_of, &dirs, &fine, h.eps, v);
            } else {
                traced::compute(&bvh, h.posed, &h.dedup.dup_of, &dirs, h.eps, v);
            }
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let (mut differ, mut bits) = (0u64, 0u64);
    for (a, b) in ours.iter().zip(&refv) {
        differ += a.bits.iter().zip(&b.bits).map(|(x, y)| (x ^ y).count_ones() as u64).sum::<u64>();
        bits += b.rays;
    }
    VisRow {
        scene: if scene.len() == 1 { "one hand".into() } else { "two hands".into() },
        mode: mode.name(),
        rays,
        ours_ms,
        traced_ms: best * 1e3,
        bits_differ: differ,
        bits,
    }
}

#[derive(clap::Subcommand, Debug)]
pub enum BenchCmd {
    /// Every speed/accuracy knob: latency against error vs the teacher and ground truth,
    /// as CSV, JSON and a Pareto plot.
    Trade(crate::cli::trade::TradeArgs),
    /// Silhouette IoU of the primitives against the true hand, per tier and hands, on held-out
    /// poses (the presets, extreme ones included, and seeded random poses).
    Iou(crate::cli::iou::IouArgs),
    /// A cold frame's time per stage against resolution, hands, envmap grid and tier, one axis
    /// at a time, as a table and a stacked-bar plot.
    Scale(crate::cli::scale::ScaleArgs),
    /// Texture delivery's draw against ground truth and the frame on every pose preset, the
    /// atlas texels that differ most from the frame, and close-ups (fingertips, a fist's knuckles, a pinch, two hands).
    Texture(crate::cli::texture::TextureArgs),
}

pub fn run(a: &BenchArgs) -> anyhow::Result<()> {
    match &a.sub {
        Some(BenchCmd::Trade(t)) => return crate::cli::trade::run(t),
        Some(BenchCmd::Iou(i)) => return crate::cli::iou::run(i),
        Some(BenchCmd::Texture(t)) => return crate::cli::texture::run(t),
        Some(BenchCmd::Scale(s)) => return crate::cli::scale::run(s),
        None => {}
    }
    let on_gpu = match crate::frame::DeviceChoice::parse(&a.device)? {
        crate::frame::DeviceChoice::Cpu => false,
        crate::frame::DeviceChoice::Gpu => true,
        // A hardware adapter if one opens (a software one measures nothing useful).
        crate::frame::DeviceChoice::Auto => crate::gpu::open(crate::frame::DeviceChoice::Auto)?.is_some(),
    };
    if on_gpu {
        let choice = crate::gpu::AdapterChoice::parse(&a.adapter)?;
        return crate::cli::gpu_bench::run(&choice, a.frames, a.size, a.json);
    }
    let tier = Tier::parse(&a.tier).map_err(anyhow::Error::msg)?;
    let subject = Arc::new(Subject::default_subject());
    let prepared = Arc::new(Prepared::new(subject.clone(), tier));
    let frames = a.frames.max(3);
    let one = arrange(&subject, &[(Side::Right, Pose::preset("relaxed", Side::Right)?)], 0.0);
    let two = arrange(
        &subject,
        &[(Side::Right, Pose::preset("relaxed", Side::Right)?), (Side::Left, Pose::preset("pinch", Side::Left)?)],
        0.0,
    );
    let cam1 = camera_preset("front", &subject, &one, a.size, a.size)?;
    let cam2 = camera_preset("front", &subject, &two, a.size, a.size)?;
    let st = setup(Knobs::default().spec_sub);
    let mut report = Report {
        machine_threads: rayon::current_num_threads(),
        tier: tier.name().into(),
        size: a.size,
        frames,
        stages: Vec::new(),
        visibility: Vec::new(),
        march: Vec::new(),
        whole: Vec::new(),
        knobs: Vec::new(),
        reference: Vec::new(),
        networks: NetBench::default(),
    };
    for (label, scene, cam) in [("one hand", &one, &cam1), ("two hands", &two, &cam2)] {
        let (t, r, rays, _) = time_frames(&prepared, Knobs::default(), std::slice::from_ref(scene), cam, &st, frames);
        let mut row =
            StageRow { scene: label.into(), total_ms: t.total() * 1e3, rays_per_frame: rays, ..Default::default() };
        for s in Timings::STAGES {
            row.median_ms.insert(s.into(), t.get(s) * 1e3);
        }
        // Tone map (exposure, filmic curve, sRGB, straight alpha → RGBA8) of the last frame.
        let mut px = Vec::with_capacity(r.image.rgba.len() * 4);
        let mut tm: Vec<f64> = (0..frames)
            .map(|_| {
                let t0 = Instant::now();
                crate::encode::tonemap_rgba8(&r.image, crate::encode::ToneMap::default(), &mut px);
                t0.elapsed().as_secs_f64()
            })
            .collect();
        let tone = median(&mut tm);
        row.median_ms.insert("tonemap".into(), tone * 1e3);
        row.total_ms += tone * 1e3;
        report.stages.push(row);
        for step in [0.5, 1.0] {
            report.march.push(march_against_bvh(label, &r, cam, Knobs::default().step, step, frames));
        }
    }
    // The same scene with the per-session caches on: a static hand re-marches only.
    {
        let mut r = Renderer::new(prepared.clone(), Knobs::default());
        let mut totals: Vec<f64> = (0..frames + 1)
            .map(|_| {
                let t0 = Instant::now();
                r.render(&one, &st.grid, &st.sgrid, &cam1).expect("render");
                t0.elapsed().as_secs_f64()
            })
            .skip(1)
            .collect();
        let mut row =
            StageRow { scene: "one, cached".into(), total_ms: median(&mut totals) * 1e3, ..Default::default() };
        for s in Timings::STAGES {
            row.median_ms.insert(s.into(), f64::NAN);
        }
        row.median_ms.insert("tonemap".into(), f64::NAN);
        report.stages.push(row);
    }
    for mode in [VisMode::Grid(1), VisMode::Adaptive(2), VisMode::Grid(2)] {
        for scene in [&one, &two] {
            report.visibility.push(vis_against_rays(&prepared, scene, &st.grid, mode, frames));
        }
    }
    // Whole frames at the default knobs and the presets, on a moving hand (one and two).
    let moving = |base: &[SceneHand]| -> Vec<Vec<SceneHand>> {
        (0..8)
            .map(|k| {
                base.iter()
                    .map(|h| {
                        let fist = Pose::preset("fist", h.side).expect("preset");
                        let mut pose = h.pose.lerp(&fist, k as f32 / 24.0);
                        pose.root = h.pose.root;
                        SceneHand { side: h.side, pose }
                    })
                    .collect()
            })
            .collect()
    };
    let (seq1, seq2) = (moving(&one), moving(&two));
    let mut points = vec![("default", Knobs::default())];
    points.extend(crate::frame::PRESETS.iter().map(|p| (p.name, p.knobs)));
    // What the sharp lights cost: four cells per texel, at the default and at `quality`.
    let quality = crate::frame::preset("quality").map_err(anyhow::Error::msg)?.knobs;
    points.push(("default+sharp4", Knobs { sharp: 4, ..Knobs::default() }));
    points.push(("quality+sharp4", Knobs { sharp: 4, ..quality }));
    for (seq, cam) in [(&seq1, &cam1), (&seq2, &cam2)] {
        for (name, knobs) in &points {
            report.whole.push(frame_row(&prepared, name, *knobs, seq, cam, None));
        }
    }
    // A stereo pair of the one hand at `balanced`, each eye shaded at its own position and
    // both at their centre (#32's stereo sessions).
    let balanced = crate::frame::preset("balanced").map_err(anyhow::Error::msg)?.knobs;
    for shared in [false, true] {
        report.whole.push(frame_row(&prepared, "balanced", balanced, &seq1, &cam1, Some(shared)));
    }

    // Knobs, one at a time from the default, on the one-hand scene.
    let (_, reference, _, _) = time_frames(
        &prepared,
        Knobs { spec_sub: 4, step: 0.25, ..Knobs::default() },
        std::slice::from_ref(&one),
        &cam1,
        &setup(4),
        1,
    );
    let mut knob_rows = Vec::new();
    let mut add = |knob: &str,
                   setting: String,
                   knobs: Knobs,
                   st: &Setup,
                   stages: &[&str],
                   scenes: &[Vec<SceneHand>],
                   refr: &Renderer| {
        let (t, r, _, _) = time_frames(&prepared, knobs, scenes, &cam1, st, frames);
        let lat: f64 = stages.iter().map(|s| t.get(s)).sum::<f64>() * 1e3;
        knob_rows.push(KnobRow {
            knob: knob.into(),
            setting,
            latency_ms: lat,
            stages: stages.join("+"),
            feature_rel_l2: feature_err(refr, &r, 1),
            image_psnr_db: psnr(&refr.image, &r.image),
        });
    };
    let vs = ["bvh", "visibility", "shading"];
    for vis in [
        VisMode::Grid(1),
        VisMode::Adaptive(2),
        VisMode::Adaptive(4),
        VisMode::Grid(2),
        VisMode::Grid(3),
        VisMode::Grid(4),
        VisMode::Off,
    ] {
        add(
            "visibility",
            vis.name(),
            Knobs { visibility: vis, ..Knobs::default() },
            &st,
            &vs,
            std::slice::from_ref(&one),
            &reference,
        );
    }
    for ns in [1usize, 2, 3, 4] {
        add(
            "spec_sub",
            format!("{ns}×{ns}"),
            Knobs { spec_sub: ns, ..Knobs::default() },
            &setup(ns),
            &["shading"],
            std::slice::from_ref(&one),
            &reference,
        );
    }
    for step in [0.25f32, 0.5, 1.0, 2.0] {
        add(
            "march_step",
            format!("{step} voxel"),
            Knobs { step, ..Knobs::default() },
            &st,
            &["march"],
            std::slice::from_ref(&one),
            &reference,
        );
    }
    // Update rate on a moving hand: frame k reuses the visibility of frame k − (k mod N).
    let seq: Vec<Vec<SceneHand>> = (0..8)
        .map(|k| {
            let p = Pose::preset("relaxed", Side::Right)
                .unwrap()
                .lerp(&Pose::preset("fist", Side::Right).unwrap(), k as f32 / 24.0);
            arrange(&subject, &[(Side::Right, p)], 0.0)
        })
        .collect();
    for (every, vis, tol_mm) in [
        (1u32, VisMode::Grid(1), 0.0f32),
        (2, VisMode::Grid(1), 0.0),
        (4, VisMode::Grid(1), 0.0),
        (2, VisMode::Adaptive(2), 0.0),
        (4, VisMode::Adaptive(2), 0.0),
        (4, VisMode::Grid(2), 0.0),
        (1, VisMode::Grid(1), 2.0),
        (1, VisMode::Grid(1), 5.0),
        (1, VisMode::Grid(1), 10.0),
    ] {
        let knobs = Knobs { vis_every: every, visibility: vis, vis_tolerance: tol_mm / 1000.0, ..Knobs::default() };
        let (_, _, _, mean) = time_frames(&prepared, knobs, &seq, &cam1, &st, 8);
        // Error averaged over the sequence, against fresh full visibility on every frame.
        let mut fresh = Renderer::new(prepared.clone(), Knobs::default());
        let mut test = Renderer::new(prepared.clone(), knobs);
        let (mut fe, mut ps) = (0.0, 0.0);
        for scene in &seq {
            fresh.render(scene, &st.grid, &st.sgrid, &cam1)?;
            test.render(scene, &st.grid, &st.sgrid, &cam1)?;
            fe += feature_err(&fresh, &test, 1) / seq.len() as f64;
            ps += psnr(&fresh.image, &test.image).min(99.0) / seq.len() as f64;
        }
        knob_rows.push(KnobRow {
            knob: if tol_mm > 0.0 { "vis_tol".into() } else { "vis_every".into() },
            setting: if tol_mm > 0.0 {
                format!("{}, {tol_mm} mm", vis.name())
            } else {
                format!("{}, every {every}", vis.name())
            },
            latency_ms: mean * 1e3,
            stages: "bvh+visibility+shading, mean (moving)".into(),
            feature_rel_l2: fe,
            image_psnr_db: ps,
        });
    }
    report.knobs = knob_rows;

    // The light stage's reference renderer at the training settings (capture synth defaults).
    {
        use crate::capture::reference::{EnvSampler, Light, RefScene, Renderer as PathTracer, Settings};
        use crate::capture::rig;
        let spec = rig::RigSpec { width: 256, height: 256, ..rig::RigSpec::default() };
        let lights = rig::dome(&spec);
        let group: Vec<Light> = rig::groups(&lights, 5)[10]
            .iter()
            .map(|&k| {
                let l = &lights[k as usize];
                Light::Point { position: glam::Vec3::from_array(l.position), intensity: l.intensity }
            })
            .collect();
        let env = vec![Light::Env(Arc::new(EnvSampler::new(procedural::from_name("sky")?)))];
        let hands: Vec<_> =
            one.iter().map(|h| (Arc::new(subject.hand(h.side).expect("hand").clone()), h.pose.clone())).collect();
        let scene = RefScene::new(&hands);
        let cam = camera_preset("front", &subject, &one, 256, 256)?;
        for (name, lights) in [("group of 5 point lights", &group), ("envmap (sky)", &env)] {
            let settings = Settings { spp: 16, bounces: 1, ..Settings::default() };
            let mut img = Image::default();
            let mut times: Vec<f64> = (0..3)
                .map(|_| {
                    let t0 = Instant::now();
                    PathTracer { scene: &scene, lights, settings }.render(&cam, &mut img);
                    t0.elapsed().as_secs_f64()
                })
                .collect();
            let t = median(&mut times);
            report.reference.push(RefRow {
                lighting: name.into(),
                size: 256,
                spp: 16,
                bounces: 1,
                seconds_per_image: t,
                msamples_per_s: 256.0 * 256.0 * 16.0 / t / 1e6,
            });
        }
    }

    report.networks = net_bench(&prepared, &one, frames)?;

    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "relit bench: {} tier, {}², {} timed frames, {} threads",
        report.tier, a.size, frames, report.machine_threads
    );
    println!("\nper-stage medians (ms):");
    print!("{:<10}", "scene");
    for s in Timings::STAGES.iter().chain(&["tonemap"]) {
        print!("{s:>11}");
    }
    println!("{:>9}{:>12}", "total", "rays");
    for r in &report.stages {
        print!("{:<10}", r.scene);
        for s in Timings::STAGES.iter().chain(&["tonemap"]) {
            let v = r.median_ms[*s];
            if v.is_nan() {
                print!("{:>11}", "-");
            } else {
                print!("{v:>11.2}");
            }
        }
        println!("{:>9.2}{:>12}", r.total_ms, r.rays_per_frame);
    }
    println!("\nvisibility by projection (the frame's) against one obvhs ray per vertex and direction, same rays:");
    println!(
        "{:<11}{:<12}{:>10}{:>11}{:>11}{:>9}{:>11}{:>10}",
        "scene", "mode", "rays", "ours ms", "Mrays/s", "obvhs ms", "obvhs/ours", "bits diff"
    );
    for v in &report.visibility {
        println!(
            "{:<11}{:<12}{:>10}{:>11.2}{:>11.1}{:>9.2}{:>11.1}{:>10}",
            v.scene,
            v.mode,
            v.rays,
            v.ours_ms,
            v.rays as f64 / v.ours_ms / 1e3,
            v.traced_ms,
            v.traced_ms / v.ours_ms,
            format!("{}/{}", v.bits_differ, v.bits)
        );
    }
    println!("\nthe march by screen tiles (the frame's) against each pixel asking the BVH, same scene and rays:");
    println!(
        "{:<11}{:>7}{:>9}{:>10}{:>9}{:>10}{:>15}",
        "scene", "step", "covered", "tiles ms", "bvh ms", "bvh/tiles", "pixels diff"
    );
    for m in &report.march {
        println!(
            "{:<11}{:>7}{:>9}{:>10.2}{:>9.2}{:>10.1}{:>15}",
            m.scene,
            m.step,
            m.covered,
            m.tiles_ms,
            m.bvh_ms,
            m.bvh_ms / m.tiles_ms,
            format!("{}/{}", m.pixels_differ, m.pixels)
        );
    }
    println!(
        "\nwhole frames, shipped student, {}², a moving hand (mean of 8 frames; visibility and decode within it, each view tone-mapped; png: encoding the views, apart):",
        a.size
    );
    println!(
        "{:<11}{:<16}{:<16}{:>10}{:>10}{:>14}{:>8}{:>11}{:>9}",
        "scene", "knobs", "views", "frame ms", "max ms", "visibility ms", "share", "decode ms", "png ms"
    );
    for f in &report.whole {
        println!(
            "{:<11}{:<16}{:<16}{:>10.1}{:>10.1}{:>14.1}{:>7.0}%{:>11.1}{:>9.1}",
            f.scene,
            f.knobs,
            f.views,
            f.frame_ms,
            f.max_ms,
            f.visibility_ms,
            100.0 * f.visibility_ms / f.frame_ms,
            f.decode_ms,
            f.png_ms
        );
    }
    println!("\nknobs (one hand; error against full visibility, 4×4 specular, 0.25-voxel step):");
    println!(
        "{:<12}{:<16}{:>12}  {:<34}{:>14}{:>12}",
        "knob", "setting", "latency ms", "stages", "feature err", "PSNR dB"
    );
    for k in &report.knobs {
        println!(
            "{:<12}{:<16}{:>12.2}  {:<34}{:>14.4}{:>12.1}",
            k.knob, k.setting, k.latency_ms, k.stages, k.feature_rel_l2, k.image_psnr_db
        );
    }
    let nb = &report.networks;
    println!("\nnetworks (burn flex on the CPU; matmul 1024² in the same run: {:.1} GFLOP/s):", nb.matmul_gflops);
    for (b, ms, gf, share) in &nb.student_decode {
        println!(
            "  student decode, batch {b}: {ms:.2} ms ({:.2} GFLOP per hand, {gf:.1} GFLOP/s = {:.0}% of matmul)",
            nb.student_gflop_per_hand,
            share * 100.0
        );
    }
    for (b, ms, gf, share) in &nb.student_fast_decode {
        println!(
            "  student decode, direct conv (the renderer's), batch {b}: {ms:.2} ms ({gf:.1} GFLOP/s = {:.0}% of matmul)",
            share * 100.0
        );
    }
    for (share, lights, secs, err) in &nb.teacher_frame {
        println!(
            "  teacher, one hand, sky, budget {:>3.0}% of envmap energy: {lights:>3} lights, {secs:.2} s per frame, colour error {:.2}% ({:.3} GFLOP per light)",
            share * 100.0,
            err * 100.0,
            nb.teacher_gflop_per_light
        );
    }
    println!(
        "  student/teacher speed ratio (direct-conv decode at batch 1 vs the teacher with all 512 lights): {:.0}×",
        nb.student_over_teacher
    );
    println!("\nreference renderer (light stage, fine mesh, path traced):");
    for r in &report.reference {
        println!(
            "  {:<26} {}², {} spp, {} bounce: {:.2} s per image, {:.2} Msamples/s",
            r.lighting, r.size, r.spp, r.bounces, r.seconds_per_image, r.msamples_per_s
        );
    }
    Ok(())
}
