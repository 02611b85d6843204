#![allow(clippy::needless_range_loop)]
//! Differential tests of the GPU passes against their CPU stages, on whatever adapter the
//! machine has (CI: llvmpipe through Vulkan). Inputs are random, never zeros; every output
//! buffer is poisoned with a NaN pattern before the run, so an element a pass fails to write
//! fails the comparison. A test skips, printing why, only when no adapter exists at all;
//! with `RELIT_REQUIRE_GPU=1` (set by `.ci/run`) that is a failure instead.
//!
//! Tolerances, from f32 order of operations (the shaders keep the CPU's loop order, but the
//! compiler may contract a·b + c into one fused multiply-add, which rounds once instead of
//! twice, and `sqrt`, `pow` are not correctly rounded on every device):
//! - shading: sums of up to 512 cells (× ns² sub-directions), each a few roundings → within
//!   2e-5 of the channel's largest value over the hand (512 × 2⁻²⁴ ≈ 3e-5 relative in the
//!   worst case, far less in practice); threshold tests (n·r > 0) flipping on a rounding
//!   move a term that is itself ~0, so they stay inside this bound;
//! - projection and physics colour: 3 products and 2 sums per value → 1e-6 relative;
//! - tone mapping: pow differs by a few ulps, so a byte may land one step off where the value
//!   sits on a rounding edge: ≤ 1 step everywhere, ≥ 99 % exact.

use crate::common::*;
use glam::Vec3A;
use relit::envmap::procedural;
use relit::features::visibility::{HandRays, Tracer, VisDirections, Visibility};
use relit::features::PLANES;
use relit::frame::{physics_colour, Knobs, Renderer};
use relit::gpu::backend::{GpuHand, Kernels, Vis};
use relit::gpu::visibility::{Occluders, SceneBins};
use relit::gpu::{Gpu, POISON};
use relit::math::{Rng, Side};
use relit::subject::mesh::{skin, Posed};
use relit::subject::pose::Pose;
use relit::subject::Tier;
use std::sync::{Arc, OnceLock};

fn gpu() -> Option<(Arc<Gpu>, &'static Arc<Kernels>)> {
    let g = match Gpu::shared() {
        Ok(g) => g,
        Err(e) => {
            if std::env::var("RELIT_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("RELIT_REQUIRE_GPU=1 but no GPU adapter opened: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            return None;
        }
    };
    static K: OnceLock<Arc<Kernels>> = OnceLock::new();
    let k = K.get_or_init(|| Arc::new(Kernels::new(&g).expect("the WGSL passes compile")));
    Some((g, k))
}

/// A hand's device frame with the scene bins its visibility pass reads (room for both
/// hands' triangles).
fn gpu_hand(g: &Gpu, k: &Kernels, p: &relit::frame::Prepared, i: usize) -> (SceneBins, GpuHand) {
    let max_tris = p.subject.hands.iter().map(|h| h.coarse.triangles.len()).sum();
    let bins = SceneBins::new(g, &k.visibility_bin, max_tris, relit::gpu::backend::MAX_CELLS, 512);
    let sharp = SceneBins::new(g, &k.visibility_bin, max_tris, 16, 16);
    let h = GpuHand::new(g, k, p, i, &bins, &sharp).unwrap();
    (bins, h)
}

/// A random pose of the right hand (the sampler's range: inside, at and near joint limits),
/// skinned on the CPU (the GPU frame uploads the CPU's posed mesh).
fn random_posed(seed: u64) -> Posed {
    let s = subject();
    let hand = s.hand(Side::Right).unwrap();
    let pose = Pose::sample(&mut Rng::new(seed), &hand.skeleton);
    posed_with(&hand.coarse, &pose.skinning_matrices(&hand.skeleton))
}

fn posed_with(mesh: &relit::subject::mesh::Mesh, m: &[glam::Affine3A]) -> Posed {
    let mut posed = Posed::default();
    skin(mesh, m, &mut posed);
    posed
}

fn random_vis(rng: &mut Rng, vertices: usize, dirs: &VisDirections) -> Visibility {
    let words = dirs.words();
    let mut v = Visibility { words, bits: Vec::new(), rays: 0 };
    // About 70 % visible, varying per vertex and direction.
    v.bits = (0..vertices * words).map(|_| rng.next_u64() | rng.next_u64()).collect();
    v
}

fn assert_close(what: &str, got: &[f32], want: &[f32], tol: impl Fn(usize) -> f32) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let mut worst = (0.0f32, 0usize);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g.is_finite(), "{what}[{i}] = {g} (unwritten or invalid; CPU {w})");
        let d = (g - w).abs();
        assert!(d <= tol(i), "{what}[{i}]: GPU {g} vs CPU {w} (|Δ| {d} > {})", tol(i));
        if d > worst.0 {
            worst = (d, i);
        }
    }
    eprintln!("{what}: {} values, largest |Δ| {:.3e} at {}", got.len(), worst.0, worst.1);
}

#[test]
fn adapter_is_described() {
    let Some((g, _)) = gpu() else { return };
    let d = g.describe();
    assert!(!g.info.name.is_empty() && d.contains(&g.info.name), "{d}");
    eprintln!("GPU tests run on {d}; software: {}", g.is_software());
}

/// A knob the device frame cannot take is refused as the CPU refuses it (the frame's knob
/// error, by field), not as a device failure.
#[test]
fn a_bad_knob_is_the_same_error_on_the_device() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let bad = Knobs { step: 9.0, ..Knobs::default() };
    let cpu = bad.validate().unwrap_err();
    let e = relit::gpu::backend::GpuFrame::new(g, (*k).clone(), p, bad, 64).err().expect("refused");
    let relit::gpu::GpuError::Frame(f) = &e else { panic!("{e:?}") };
    assert_eq!(f.to_string(), cpu.to_string());
    assert_eq!(e.kind(), cpu.kind());
}

#[test]
fn bad_adapter_choices_are_refused_by_name() {
    let e = relit::gpu::AdapterChoice::parse("x").unwrap_err().to_string();
    assert!(e.contains("`adapter`") && e.contains("\"x\""), "{e}");
    let e = Gpu::new(&relit::gpu::AdapterChoice::Named("no-such-gpu-anywhere".into())).unwrap_err().to_string();
    assert!(e.contains("no GPU adapter fits") && e.contains("no-such-gpu-anywhere"), "{e}");
    assert_eq!(relit::gpu::AdapterChoice::parse("Discrete").unwrap(), relit::gpu::AdapterChoice::Discrete);
}

/// Shading, projection and colour of the same frame as the CPU renderer's stages, with
/// random visibility bits and random envmaps, for spec_sub 1 and 2.
#[test]
fn shading_projection_and_colour_match_cpu() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let i = p.hands.iter().position(|h| h.side == Side::Right).unwrap();
    let (_bins, mut h) = gpu_hand(&g, k, &p, i);
    let s = subject();
    let mesh = &s.hands[i].coarse;
    let mut rng = Rng::new(0x6e0);
    for (case, ns) in [(0u64, 1usize), (1, 2), (2, 2)] {
        let posed = random_posed(10 + case);
        let env = procedural::random(0x5eed + case, 64);
        let (lg, sg) = grid(&env, 30.0 * case as f32, ns);
        let dirs = VisDirections::new(&lg, 1);
        let vis = random_vis(&mut rng, posed.positions.len(), &dirs);
        let eye = Vec3A::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(0.3, 0.6));
        // CPU reference, stage by stage.
        let mut feats = Vec::new();
        relit::features::shading::shade(&posed, &sg, Some((&vis, &dirs)), eye, &mut feats);
        let mut planes = Vec::new();
        relit::features::projection::project(mesh, &p.hands[i].table, &feats, &mut planes);
        let plane = p.spec.uv_res * p.spec.uv_res;
        let mut colour = vec![[0.0f32; 3]; plane];
        physics_colour(&p.hands[i], &planes, &mut colour);
        // GPU, one submission.
        h.poison(&g);
        h.run(&g, k, &posed, &sg, Vis::Bits(&vis, &dirs), eye).unwrap();
        let gf: Vec<f32> = h.read_features(&g).unwrap().concat();
        let cf: Vec<f32> = feats.concat();
        let mut chan_max = [0.0f32; PLANES];
        for f in &feats {
            for c in 0..PLANES {
                chan_max[c] = chan_max[c].max(f[c].abs());
            }
        }
        assert!(chan_max.iter().all(|&m| m > 0.0), "every channel lit: {chan_max:?}");
        assert_close(&format!("features ns={ns}"), &gf, &cf, |j| 2e-5 * chan_max[j % PLANES]);
        // Projection and colour compared against the CPU applied to the GPU's own features,
        // so their tolerance is theirs alone.
        let gfeats: Vec<[f32; PLANES]> = h.read_features(&g).unwrap();
        let mut planes_g = Vec::new();
        relit::features::projection::project(mesh, &p.hands[i].table, &gfeats, &mut planes_g);
        let gp = h.read_planes(&g).unwrap();
        assert_close("uv planes", &gp, &planes_g, |j| 1e-6 * planes_g[j].abs() + 1e-30);
        let mut colour_g = vec![[0.0f32; 3]; plane];
        physics_colour(&p.hands[i], &gp, &mut colour_g);
        let gc: Vec<f32> = h.read_colour(&g).unwrap().iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
        let cc: Vec<f32> = colour_g.concat();
        assert_close("physics colour", &gc, &cc, |j| 1e-6 * cc[j].abs() + 1e-30);
        // And the end of the chain against the all-CPU colour.
        let c_all: Vec<f32> = colour.concat();
        let cmax = c_all.iter().fold(0.0f32, |a, b| a.max(b.abs()));
        assert_close("colour vs all-CPU", &gc, &c_all, |_| 5e-5 * cmax);
    }
}

/// The GPU chain inside a real frame: the renderer's own visibility and features for a
/// sampled pose, and its physics colour, against the GPU's.
#[test]
fn gpu_features_match_the_renderer_frame() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let sk = &s.hand(Side::Right).unwrap().skeleton;
    let pose = Pose::sample(&mut Rng::new(77), sk);
    let scene = relit::frame::scene::arrange(&s, &[(Side::Right, pose)], 20.0);
    let env = procedural::from_name("sky").unwrap();
    let (lg, sg) = grid(&env, 0.0, 2);
    let eye = Vec3A::new(0.05, 0.1, 0.45);
    let mut r = Renderer::new(p.clone(), Knobs::default());
    let mut t = relit::frame::Timings::default();
    let idx = r.features(&scene, &lg, &sg, eye, &mut t).unwrap().idx;
    let i = idx[0];
    let (_bins, mut h) = gpu_hand(&g, k, &p, i);
    let dirs = VisDirections::new(&lg, 1);
    h.poison(&g);
    h.run(&g, k, r.posed(i), &sg, Vis::Bits(r.visibility(i), &dirs), eye).unwrap();
    let plane = p.spec.uv_res * p.spec.uv_res;
    let mut colour = vec![[0.0f32; 3]; plane];
    physics_colour(&p.hands[i], r.uv_features(i), &mut colour);
    let gc: Vec<f32> = h.read_colour(&g).unwrap().iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
    let cc: Vec<f32> = colour.concat();
    let cmax = cc.iter().fold(0.0f32, |a, b| a.max(b.abs()));
    assert!(cmax > 0.0);
    assert_close("frame colour", &gc, &cc, |_| 5e-5 * cmax);
}

/// The sharp lights on the device (`sharp.rs`, `sharp.wgsl`): the texel points traced toward
/// the brightest cells against both hands by the visibility pass, shaded over those cells by
/// the path tracer's BRDF and added to the planes, for one and 2×2 specular sub-cells. The planes
/// are the CPU's within f32 rounding, and not the planes without sharp lights.
#[test]
fn sharp_lights_on_the_device_match_the_cpu() {
    use relit::frame::{Backend, FrameInput, VisMode};
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let scene = relit::frame::scene::arrange(
        &s,
        &[
            (Side::Right, Pose::preset("fist", Side::Right).unwrap()),
            (Side::Left, Pose::preset("relaxed", Side::Left).unwrap()),
        ],
        25.0,
    );
    let cam = relit::frame::scene::camera_preset("front", &s, &scene, 40, 32).unwrap();
    let env = procedural::from_name("sky:elev=35,azim=60,size=1,sun=8,sky=0.3").unwrap();
    let idx = p.hand_indices(&scene).unwrap();
    for spec_sub in [1, 2] {
        let (lg, sg) = grid(&env, 30.0, spec_sub);
        let planes = |knobs: Knobs| {
            let mut cpu = Renderer::new(p.clone(), knobs);
            let mut gpu =
                relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), knobs, 40 * 32).unwrap();
            gpu.poison();
            let input = FrameInput::single(&scene, &lg, &sg, &cam);
            Backend::render(&mut cpu, &input).unwrap();
            Backend::render(&mut gpu, &input).unwrap();
            idx.iter()
                .map(|&i| (cpu.uv_features(i).to_vec(), gpu.hands[i].read_planes(&g).unwrap()))
                .collect::<Vec<_>>()
        };
        let base = Knobs { visibility: VisMode::Grid(4), spec_sub, ..Knobs::default() };
        let sharp = planes(Knobs { sharp: 4, ..base });
        let plain = planes(base);
        for (h, ((c, d), (c0, _))) in sharp.iter().zip(&plain).enumerate() {
            let vmax = c.iter().fold(0.0f32, |a, b| a.max(b.abs()));
            assert!(vmax > 0.0);
            assert_close(&format!("sharp planes, spec_sub {spec_sub}, hand {h}"), d, c, |_| 2e-5 * vmax);
            let moved = c.iter().zip(c0).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            assert!(moved > 1e-2 * vmax, "spec_sub {spec_sub}, hand {h}: sharp lights moved the planes by {moved}");
        }
    }
}

#[test]
fn tone_mapping_matches_cpu_bytes() {
    let Some((g, k)) = gpu() else { return };
    let mut rng = Rng::new(0x70e);
    let n = 4096 + 37;
    let mut img = relit::mvp::march::Image::default();
    img.resize(n, 1);
    for (j, px) in img.rgba.iter_mut().enumerate() {
        let a = match j % 11 {
            0 => 0.0,
            1 => 1.0,
            2 => 1e-7,
            _ => rng.f32(),
        };
        let mut c = [0.0f32; 3];
        for v in &mut c {
            *v = a * rng.range(0.0, 4.0) * if j % 13 == 0 { 1e4 } else { 1.0 };
        }
        *px = [c[0], c[1], c[2], a];
    }
    // The extremes: NaN, ±Inf, negative, alpha out of range.
    let special = [
        [f32::NAN, 0.5, 0.5, 0.5],
        [f32::INFINITY, 0.1, 0.1, 1.0],
        [-1.0, 0.2, 0.3, 0.5],
        [0.5, 0.5, 0.5, f32::NAN],
        [0.5, 0.5, 0.5, 2.0],
        [0.5, 0.5, 0.5, -1.0],
        [f32::NEG_INFINITY, 1.0, 0.0, 0.9],
    ];
    img.rgba[..special.len()].copy_from_slice(&special);
    let input = g.upload("rgba", &img.rgba);
    let mut pass = relit::gpu::encode::TonePass::new(&g, &k.encode, n, &input);
    for tm in [
        relit::encode::ToneMap { exposure: 0.0, filmic: true },
        relit::encode::ToneMap { exposure: -2.5, filmic: false },
        relit::encode::ToneMap { exposure: 1.3, filmic: true },
    ] {
        let mut want = Vec::new();
        relit::encode::tonemap_rgba8(&img, tm, &mut want);
        g.fill(&pass.rgba8, POISON);
        pass.set(&g, tm, n);
        let mut enc = g.device.create_command_encoder(&Default::default());
        {
            let mut cp = enc.begin_compute_pass(&Default::default());
            pass.record(&k.encode, &mut cp);
        }
        g.queue.submit([enc.finish()]);
        let words: Vec<u32> = g.read(&pass.rgba8, n).unwrap();
        let got: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let mut exact = 0;
        for (j, (a, b)) in got.iter().zip(&want).enumerate() {
            let d = (*a as i32 - *b as i32).abs();
            assert!(d <= 1, "{tm:?}: byte {j} (pixel {}) GPU {a} vs CPU {b}", j / 4);
            if j < special.len() * 4 {
                assert_eq!(a, b, "{tm:?}: extreme pixel {} byte {}: GPU {a} vs CPU {b}", j / 4, j % 4);
            }
            exact += (d == 0) as usize;
        }
        assert!(exact as f64 >= 0.99 * got.len() as f64, "{tm:?}: only {exact} of {} bytes exact", got.len());
    }
}

/// Visibility on the device against the CPU's (`features::visibility`): the same projection,
/// triangle test and face rule in other bins, so the bits should agree exactly; a bit may
/// differ only where the device's arithmetic rounds a projected coordinate differently (a
/// ray within rounding of an edge). At most 1e-5 of the bits, for one hand and for two
/// hands shadowing each other (directions at factor 1 and 2).
#[test]
fn visibility_matches_cpu() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let sk = &s.hand(Side::Right).unwrap().skeleton;
    let env = procedural::from_name("studio").unwrap();
    let (lg, sg) = grid(&env, 15.0, 1);
    for (case, sides) in [(0u64, vec![Side::Right]), (1, vec![Side::Right, Side::Left])] {
        let hands: Vec<_> = sides
            .iter()
            .map(|&side| {
                let sk = &s.hand(side).unwrap().skeleton;
                (side, Pose::sample(&mut Rng::new(400 + case * 7 + side as u64), sk))
            })
            .collect();
        let _ = sk;
        let scene = relit::frame::scene::arrange(&s, &hands, 0.0);
        // Interpenetrating when two: pull them together.
        let mut scene = scene;
        if scene.len() == 2 {
            for h in &mut scene {
                h.pose.root.translation.x *= 0.3;
            }
        }
        let idx: Vec<usize> = scene.iter().map(|h| p.hands.iter().position(|t| t.side == h.side).unwrap()).collect();
        let posed: Vec<Posed> = scene
            .iter()
            .zip(&idx)
            .map(|(h, &i)| {
                let mut out = Posed::default();
                skin(&s.hands[i].coarse, &h.pose.skinning_matrices(&s.hands[i].skeleton), &mut out);
                out
            })
            .collect();
        let rays: Vec<HandRays> = idx
            .iter()
            .zip(&posed)
            .map(|(&i, q)| HandRays {
                mesh: &s.hands[i].coarse,
                posed: q,
                dedup: &p.hands[i].dedup,
                facing: p.hands[i].facing,
                eps: p.hands[i].eps,
            })
            .collect();
        let occ = Occluders::build(&rays.iter().map(|r| (r.mesh, r.posed, r.facing)).collect::<Vec<_>>());
        for factor in [1usize, 2] {
            let dirs = VisDirections::new(&lg, factor);
            let mut cpu_all: Vec<Visibility> = rays.iter().map(|_| Visibility::default()).collect();
            Tracer::default().compute(&rays, &dirs, &mut cpu_all.iter_mut().collect::<Vec<_>>());
            for (j, &i) in idx.iter().enumerate() {
                let ht = &p.hands[i];
                let cpu = &cpu_all[j];
                let (mut bins, mut h) = gpu_hand(&g, k, &p, i);
                bins.set(&g, &occ, &dirs).unwrap();
                h.poison(&g);
                h.run(&g, k, &posed[j], &sg, Vis::Trace { bins: &bins, dirs: &dirs, eps: ht.eps }, Vec3A::Z).unwrap();
                let words = h.read_vis(&g).unwrap();
                let mut want = Vec::new();
                relit::gpu::shading::vis_words(cpu, &mut want);
                assert_eq!(words.len(), want.len());
                let dirs_n = dirs.dirs.len();
                let per = want.len() / posed[j].positions.len();
                let (mut differ, mut total, mut shadowed) = (0u64, 0u64, 0u64);
                for (wi, (a, b)) in words.iter().zip(&want).enumerate() {
                    assert_ne!(*a, POISON, "word {wi} unwritten");
                    // Only bits of real directions count (padding bits are 0 on both).
                    let base = (wi % per) * 32;
                    let valid = if base >= dirs_n {
                        0
                    } else if dirs_n - base >= 32 {
                        u32::MAX
                    } else {
                        (1u32 << (dirs_n - base)) - 1
                    };
                    differ += ((a ^ b) & valid).count_ones() as u64;
                    shadowed += (!b & valid).count_ones() as u64;
                    total += valid.count_ones() as u64;
                }
                eprintln!(
                    "visibility, {} hand(s), factor {factor}, hand {j}: {differ} of {total} bits differ, {shadowed} shadowed",
                    scene.len()
                );
                assert!(shadowed > total / 50, "the pose must shadow itself: {shadowed} of {total}");
                assert!(differ * 100_000 <= total, "{differ} of {total} bits differ");
            }
        }
    }
}

/// A whole frame's colour with everything from pose to colour on the device (visibility
/// traced there too) against the CPU renderer's.
#[test]
fn whole_frame_colour_with_gpu_visibility_matches_cpu() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let sk = &s.hand(Side::Right).unwrap().skeleton;
    let pose = Pose::sample(&mut Rng::new(91), sk);
    let scene = relit::frame::scene::arrange(&s, &[(Side::Right, pose)], -30.0);
    let env = procedural::random(0xf00d, 64);
    let (lg, sg) = grid(&env, 0.0, 2);
    let eye = Vec3A::new(-0.1, 0.05, 0.5);
    let mut r = Renderer::new(p.clone(), Knobs::default());
    let mut t = relit::frame::Timings::default();
    let i = r.features(&scene, &lg, &sg, eye, &mut t).unwrap().idx[0];
    let plane = p.spec.uv_res * p.spec.uv_res;
    let mut colour = vec![[0.0f32; 3]; plane];
    physics_colour(&p.hands[i], r.uv_features(i), &mut colour);
    let occ = Occluders::build(&[(&s.hands[i].coarse, r.posed(i), p.hands[i].facing)]);
    let dirs = VisDirections::new(&lg, 1);
    let (mut bins, mut h) = gpu_hand(&g, k, &p, i);
    bins.set(&g, &occ, &dirs).unwrap();
    h.poison(&g);
    h.run(&g, k, r.posed(i), &sg, Vis::Trace { bins: &bins, dirs: &dirs, eps: p.hands[i].eps }, eye).unwrap();
    let gc: Vec<f32> = h.read_colour(&g).unwrap().iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
    let cc: Vec<f32> = colour.concat();
    let cmax = cc.iter().fold(0.0f32, |a, b| a.max(b.abs()));
    // A differing visibility bit moves one cell's light at one vertex: allow a few texels
    // to differ by up to one cell's share, and the mean to agree closely.
    let mut big = 0;
    let mut sum = 0.0f64;
    for (a, b) in gc.iter().zip(&cc) {
        assert!(a.is_finite(), "unwritten colour");
        let d = (a - b).abs();
        sum += d as f64;
        if d > 5e-5 * cmax {
            big += 1;
        }
    }
    let mean = sum / cc.len() as f64;
    eprintln!("whole frame: {big} of {} values beyond 5e-5·max, mean |Δ| {mean:.3e} (max {cmax})", cc.len());
    assert!(big * 200 <= cc.len(), "{big} of {} colour values differ", cc.len());
    assert!(mean <= 1e-4 * cmax as f64, "mean |Δ| {mean}");
}

/// The whole frame, pose to RGBA8, on the device against the CPU renderer (physics colour):
/// one and two hands, culling on and off, an image size that is not a multiple of the
/// workgroup. Tolerance: the colours agree to ~1e-7 relative (tests above) and `exp` is not
/// correctly rounded on every device, so premultiplied RGBA within 1e-4 of the image's
/// largest value at nearly every pixel; a few pixels may take a different sample where a
/// step lands on a box boundary within rounding, so ≤ 0.2 % of pixels beyond that, none
/// beyond 0.05; alpha likewise; RGBA8 within one step at ≥ 99 % of bytes.
#[test]
fn whole_frame_on_the_device_matches_the_cpu_render() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let env = procedural::random(0xbeef, 64);
    let (lg, sg) = grid(&env, 10.0, 2);
    for (case, sides, cull, cam_name) in [
        (0u64, vec![Side::Right], true, "three-quarter"),
        (1, vec![Side::Right, Side::Left], true, "front"),
        (2, vec![Side::Left], false, "side"),
    ] {
        let hands: Vec<_> = sides
            .iter()
            .map(|&side| {
                (side, Pose::sample(&mut Rng::new(900 + case * 3 + side as u64), &s.hand(side).unwrap().skeleton))
            })
            .collect();
        let scene = relit::frame::scene::arrange(&s, &hands, 0.0);
        let cam = relit::frame::scene::camera_preset(cam_name, &s, &scene, 83, 61).unwrap();
        let knobs = Knobs { cull, ..Knobs::default() };
        let mut r = Renderer::new(p.clone(), knobs);
        r.render(&scene, &lg, &sg, &cam).unwrap();
        let want = r.image.clone();
        let mut f = relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), knobs, 128 * 128).unwrap();
        f.poison();
        let tm = relit::encode::ToneMap::default();
        f.render(&scene, &lg, &sg, &cam, cam.position(), tm, None).unwrap();
        let got = f.read_rgba().unwrap();
        let depth = f.read_depth().unwrap();
        assert_eq!(got.len(), want.rgba.len());
        let vmax = want.rgba.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
        let covered = want.rgba.iter().filter(|p| p[3] > 0.5).count();
        assert!(covered > 300, "case {case}: the hand covers {covered} pixels");
        let (mut off, mut worst) = (0usize, 0.0f32);
        for (i, (a, b)) in got.iter().zip(&want.rgba).enumerate() {
            assert!(a.iter().all(|c| c.is_finite()), "case {case}: pixel {i} = {a:?} (unwritten?)");
            assert!(depth[i].is_finite() && depth[i] >= 0.0, "case {case}: depth {i} = {}", depth[i]);
            let d = (0..4).map(|c| (a[c] - b[c]).abs() / if c == 3 { 1.0 } else { vmax }).fold(0.0f32, f32::max);
            worst = worst.max(d);
            if d > 1e-4 {
                off += 1;
            }
            assert!(d <= 0.05, "case {case}: pixel {i}: GPU {a:?} vs CPU {b:?}");
        }
        eprintln!(
            "whole frame case {case} ({} hands, cull {cull}, {} culled): {off} of {} pixels beyond 1e-4, worst {worst:.2e}",
            scene.len(),
            f.culled,
            got.len()
        );
        assert!(off * 500 <= got.len(), "case {case}: {off} of {} pixels differ", got.len());
        let mut want8 = Vec::new();
        relit::encode::tonemap_rgba8(&want, tm, &mut want8);
        let got8 = f.read_rgba8().unwrap();
        assert_eq!(got8.len(), want8.len());
        let near = got8.iter().zip(&want8).filter(|(a, b)| (**a as i32 - **b as i32).abs() <= 1).count();
        assert!(
            near as f64 >= 0.99 * want8.len() as f64,
            "case {case}: {near} of {} bytes within one step",
            want8.len()
        );
    }
}

/// The device's camera march takes each pixel's boxes from its screen tile's list, the CPU
/// march's own bins (`mvp::march::ViewBins`): with visibility off (so no traced bit can
/// differ) every pixel of the device's frame equals the CPU's within 1e-3 of the image's
/// peak, colour and alpha, at sizes that are no whole number of tiles, for two hands, and
/// for a camera inside the hand, whose boxes reach behind it and so cover every tile. (A
/// march that dropped the last box of each tile's list is 4e-2 off.)
#[test]
fn the_device_march_takes_each_tiles_boxes() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let env = procedural::random(0x71e5, 64);
    let (lg, sg) = grid(&env, 30.0, 2);
    let knobs = Knobs { visibility: relit::frame::VisMode::Off, ..Knobs::default() };
    for (case, sides, cam_name) in [
        (0u64, vec![Side::Right], "three-quarter"),
        (1, vec![Side::Right, Side::Left], "front"),
        (2, vec![Side::Right], "inside"),
    ] {
        let hands: Vec<_> = sides
            .iter()
            .map(|&side| {
                (side, Pose::sample(&mut Rng::new(40 + case * 3 + side as u64), &s.hand(side).unwrap().skeleton))
            })
            .collect();
        let scene = relit::frame::scene::arrange(&s, &hands, 0.0);
        let cam = if cam_name == "inside" {
            // From the middle of the hand's bounds towards the fingers' side, 100° wide.
            let (lo, hi) = relit::frame::scene::posed_bounds(&s, &scene[0]);
            let c = (lo + hi) * 0.5;
            relit::camera::Camera::look_at(c, c + glam::Vec3::new(0.3, 1.0, 0.2), glam::Vec3::Z, 100.0, 71, 53).unwrap()
        } else {
            relit::frame::scene::camera_preset(cam_name, &s, &scene, 83, 61).unwrap()
        };
        let mut r = Renderer::new(p.clone(), knobs);
        r.render(&scene, &lg, &sg, &cam).unwrap();
        let want = r.image.clone();
        let mut f = relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), knobs, 128 * 128).unwrap();
        f.poison();
        f.render(&scene, &lg, &sg, &cam, cam.position(), relit::encode::ToneMap::default(), None).unwrap();
        let got = f.read_rgba().unwrap();
        assert_eq!(got.len(), want.rgba.len());
        let vmax = want.rgba.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
        let covered = want.rgba.iter().filter(|p| p[3] > 0.5).count();
        assert!(covered > 200 && vmax > 0.0, "case {case}: the hand covers {covered} pixels");
        let mut worst = 0.0f32;
        for (i, (a, b)) in got.iter().zip(&want.rgba).enumerate() {
            let d = (0..4).map(|c| (a[c] - b[c]).abs() / if c == 3 { 1.0 } else { vmax }).fold(0.0f32, f32::max);
            assert!(d <= 1e-3, "case {case}: pixel {i}: GPU {a:?} vs CPU {b:?}");
            worst = worst.max(d);
        }
        eprintln!("device march case {case} ({cam_name}): {covered} pixels covered, worst {worst:.2e}");
    }
}

/// Both frames of one input agree: at most 1 pixel in 500 beyond 1e-4 of the image's peak,
/// none beyond 0.05 (the march's `exp` and a rare differing visibility bit; see the whole-
/// frame test above), and every pixel finite.
fn assert_frames_agree(what: &str, got: &relit::mvp::march::Image, want: &relit::mvp::march::Image) {
    assert_eq!((got.width, got.height), (want.width, want.height), "{what}: size");
    let vmax = want.rgba.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
    assert!(vmax > 0.0, "{what}: a black frame");
    let mut off = 0;
    for (i, (a, b)) in got.rgba.iter().zip(&want.rgba).enumerate() {
        assert!(a.iter().all(|c| c.is_finite()), "{what}: pixel {i} = {a:?}");
        let d = (0..4).map(|c| (a[c] - b[c]).abs() / if c == 3 { 1.0 } else { vmax }).fold(0.0f32, f32::max);
        assert!(d <= 0.05, "{what}: pixel {i}: GPU {a:?} vs CPU {b:?}");
        off += (d > 1e-4) as usize;
    }
    assert!(off * 500 <= got.rgba.len(), "{what}: {off} of {} pixels differ", got.rgba.len());
}

/// Every knob means the same on both backends (the one frame path): for each setting, both
/// render the same moving sequence through the [`Backend`] trait (a repeated frame hits the
/// feature and colour caches, small steps stay inside `vis_tolerance`, `vis_every` reuses
/// visibility between traces), the images agree frame by frame, and the caches hit and miss
/// alike. Each setting must also change the picture or the work against the base, so a
/// backend that ignored it would fail. The base is the defaults at grid/4 visibility: full
/// and grid/2 visibility are settings, and every other knob varies from a base whose device
/// trace is a sixteenth of the directions (on llvmpipe a full trace of the two hands costs
/// seconds a frame; the knobs act on the stages after it alike at any grid).
#[test]
fn every_knob_means_the_same_on_both_backends() {
    use relit::frame::{Backend, FrameInput, VisMode};
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let env = procedural::random(0x6a0b, 64);
    let base = Knobs { visibility: VisMode::Grid(4), ..Knobs::default() };
    let settings: [(&str, Knobs); 13] = [
        ("base (grid/4)", base),
        ("visibility off", Knobs { visibility: VisMode::Off, ..base }),
        ("visibility full", Knobs { visibility: VisMode::Grid(1), ..base }),
        ("visibility grid/2", Knobs { visibility: VisMode::Grid(2), ..base }),
        ("visibility adaptive/2", Knobs { visibility: VisMode::Adaptive(2), ..base }),
        ("spec_sub 1", Knobs { spec_sub: 1, ..base }),
        ("spec_sub 3", Knobs { spec_sub: 3, ..base }),
        ("step 1", Knobs { step: 1.0, ..base }),
        ("t_min 0.2", Knobs { t_min: 0.2, ..base }),
        ("vis_every 3", Knobs { vis_every: 3, ..base }),
        ("vis_tolerance 2 mm", Knobs { vis_tolerance: 0.002, ..base }),
        ("cull off", Knobs { cull: false, ..base }),
        ("sharp 3", Knobs { sharp: 3, ..base }),
    ];
    // Every knob is varied by some setting. The pattern names every field (no `..`), so a new
    // knob does not compile here until it has a setting above and a line below.
    let varied = |k: &Knobs| -> [(&str, bool); 8] {
        let Knobs { visibility, vis_every, spec_sub, step, t_min, vis_tolerance, cull, sharp } = *k;
        [
            ("visibility", visibility != base.visibility),
            ("vis_every", vis_every != base.vis_every),
            ("spec_sub", spec_sub != base.spec_sub),
            ("step", step != base.step),
            ("t_min", t_min != base.t_min),
            ("vis_tolerance", vis_tolerance != base.vis_tolerance),
            ("cull", cull != base.cull),
            ("sharp", sharp != base.sharp),
        ]
    };
    for (f, _) in varied(&base) {
        let by = settings.iter().filter(|(_, k)| varied(k).contains(&(f, true))).count();
        assert!(by > 0, "no setting varies knob {f}");
    }
    let hands = [
        (Side::Right, Pose::sample(&mut Rng::new(4242), &s.hand(Side::Right).unwrap().skeleton)),
        (Side::Left, Pose::sample(&mut Rng::new(4243), &s.hand(Side::Left).unwrap().skeleton)),
    ];
    let start = relit::frame::scene::arrange(&s, &hands, 15.0);
    let cam = relit::frame::scene::camera_preset("front", &s, &start, 72, 56).unwrap();
    // Frames: a start, a repeat (caches hit), then the right hand turning by small steps
    // (≤ ~1 mm at the fingertips each) and one large one; the left hand slides. Turning
    // changes the shadows against the fixed light; sliding alone would not.
    let turns = [0.0f32, 0.0, 0.006, 0.012, 0.018, 0.08];
    // The small steps are what the reuse knobs (vis_every, vis_tolerance) tell apart; a
    // visibility mode is compared on the start, the repeat and the large turn, since each of
    // its frames retraces (full visibility on llvmpipe costs seconds a frame).
    let frames_of = |k: &Knobs| -> Vec<usize> {
        if k.visibility != base.visibility {
            vec![0, 1, 5]
        } else {
            (0..turns.len()).collect()
        }
    };
    let mut reference: Vec<relit::mvp::march::Image> = Vec::new();
    let base_name = settings[0].0;
    for (name, knobs) in settings {
        let (lg, sg) = grid(&env, 20.0, knobs.spec_sub);
        let mut cpu = Renderer::new(p.clone(), knobs);
        let mut gpu = relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), knobs, 72 * 56).unwrap();
        gpu.poison();
        let (mut a, mut b) = (relit::mvp::march::Image::default(), relit::mvp::march::Image::default());
        let mut changed = false;
        let frames = frames_of(&knobs);
        for &j in &frames {
            let turn = turns[j];
            let mut scene = start.clone();
            let r = &mut scene[0].pose.root;
            r.rotation = glam::Quat::from_rotation_y(turn) * r.rotation;
            scene[1].pose.root.translation.x += 0.1 * turn;
            let input = FrameInput::single(&scene, &lg, &sg, &cam);
            let backends: [&mut dyn Backend; 2] = [&mut cpu, &mut gpu];
            for (bk, out) in backends.into_iter().zip([&mut a, &mut b]) {
                bk.render(&input).unwrap_or_else(|e| panic!("{name}, frame {j}: {e}"));
                bk.read_view(0, out).unwrap();
            }
            assert_frames_agree(&format!("{name}, frame {j}"), &b, &a);
            if name == base_name {
                reference.push(a.clone());
            } else {
                changed |= a.rgba != reference[j].rgba;
            }
        }
        assert_eq!(Backend::cache(&cpu), Backend::cache(&gpu), "{name}: the caches hit and miss alike");
        let c = Backend::cache(&cpu);
        assert_eq!((c.pose_hits, c.feature_hits, c.colour_hits), (1, 1, 1), "{name}: the repeat hits every cache");
        // cull only saves work (its image is the same by design); the rest change the picture.
        assert!(changed || name == base_name || name == "cull off", "{name}: the knob changed nothing");
        eprintln!("{name}: both backends agree over {} frames", frames.len());
    }
}

/// The GPU frame reuses visibility exactly when the CPU one does: under `vis_every` a frame
/// that keeps the old bits is far closer to the CPU frame that kept them than to a GPU frame
/// that retraced (so the reuse is real on the device, not a retrace within tolerance). At
/// grid/2 visibility, as the schedule is the same at any grid (a full trace of every frame
/// on llvmpipe costs seconds).
#[test]
fn gpu_visibility_reuse_follows_the_schedule() {
    use relit::frame::{Backend, FrameInput, VisMode};
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let (lg, sg) = grid(&procedural::from_name("sky").unwrap(), 0.0, 2);
    let hands = [(Side::Right, Pose::preset("fist", Side::Right).unwrap())];
    let start = relit::frame::scene::arrange(&s, &hands, 0.0);
    let cam = relit::frame::scene::camera_preset("three-quarter", &s, &start, 64, 64).unwrap();
    let every = Knobs { visibility: VisMode::Grid(2), ..Knobs::default() };
    let knobs = Knobs { vis_every: 4, ..every };
    let new_gpu =
        |knobs| relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), knobs, 64 * 64).unwrap();
    let mut cpu = Renderer::new(p.clone(), knobs);
    let (mut gpu, mut exact) = (new_gpu(knobs), new_gpu(every));
    let (mut a, mut b, mut e) = Default::default();
    let diff = |x: &relit::mvp::march::Image, y: &relit::mvp::march::Image| -> f64 {
        x.rgba.iter().zip(&y.rgba).map(|(p, q)| (0..3).map(|c| (p[c] - q[c]).abs() as f64).sum::<f64>()).sum()
    };
    let mut reused = 0;
    for j in 0..5 {
        // A turn of the hand moves its shadows against the fixed light.
        let mut scene = start.clone();
        scene[0].pose.root.rotation = glam::Quat::from_rotation_y(0.15 * j as f32) * scene[0].pose.root.rotation;
        let input = FrameInput::single(&scene, &lg, &sg, &cam);
        cpu.render(&scene, &lg, &sg, &cam).unwrap();
        let traced = cpu.rays > 0;
        Backend::read_view(&cpu, 0, &mut a).unwrap();
        for (f, out) in [(&mut gpu, &mut b), (&mut exact, &mut e)] {
            Backend::render(f, &input).unwrap();
            f.read_view(0, out).unwrap();
        }
        assert_frames_agree(&format!("frame {j}"), &b, &a);
        if !traced {
            reused += 1;
            let (near, far) = (diff(&b, &a), diff(&b, &e));
            assert!(near * 10.0 < far, "frame {j}: GPU vs CPU reuse {near:.3e}, vs GPU retrace {far:.3e}");
        }
    }
    assert_eq!(reused, 3, "vis_every 4: traced on the first frame and the fourth move only");
}

/// The student decoder on the device against the CPU decoder (`FastStudent`), on the UV
/// planes of a real frame (random pose and envmap): the shipped weights, and weights that
/// read the 12 light planes alone (`tests/fixtures/student-12-planes.safetensors`, the
/// path-tracer-trained student from before the view-cosine plane), whose physics base is the
/// previous one. Tolerance: each
/// output sums ~10⁵ products through 13 layers in the CPU's order; without fused
/// multiply-adds the bits agree, with them each layer rounds differently: within 1e-4 of
/// the largest colour.
#[test]
fn decoder_matches_the_cpu_decoder() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let Some(shipped) = relit::nn::shipped::student(&p) else {
        panic!("the shipped lite student must load");
    };
    let dev = burn::tensor::Device::default();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/student-12-planes.safetensors");
    let (spec, net) = relit::nn::weights::load(std::path::Path::new(path), &dev).unwrap();
    let legacy = relit::nn::student::Student { variant: relit::nn::student::Variant::Ours, spec, net, dev };
    let legacy = Arc::new(relit::nn::infer::FastStudentModel::new(&legacy, &p).unwrap());
    let mut planes_read: Vec<usize> = [&shipped, &legacy].iter().map(|m| m.fast.spec.in_ch).collect();
    planes_read.sort();
    planes_read.dedup();
    assert!(planes_read.contains(&12), "one of the two reads the 12 light planes alone: {planes_read:?}");
    for student in [shipped, legacy] {
        decoder_case(&g, k, &p, &student);
    }
}

fn decoder_case(
    g: &Arc<Gpu>,
    k: &Arc<Kernels>,
    p: &Arc<relit::frame::Prepared>,
    student: &relit::nn::infer::FastStudentModel,
) {
    let s = subject();
    let i = p.hands.iter().position(|h| h.side == Side::Right).unwrap();
    let sk = &s.hands[i].skeleton;
    let pose = Pose::sample(&mut Rng::new(5150), sk);
    let env = procedural::random(0xdec0, 64);
    let (lg, sg) = grid(&env, 0.0, 2);
    let posed = posed_with(&s.hands[i].coarse, &pose.skinning_matrices(sk));
    let (_bins, mut h) = gpu_hand(g, k, p, i);
    h.poison(g);
    h.run(g, k, &posed, &sg, Vis::Off, Vec3A::new(0.0, 0.1, 0.5)).unwrap();
    let planes = h.read_planes(g).unwrap();
    let geom = &student.geoms.hands[i];
    let energy = lg.energy();
    assert!(energy > 0.0);
    let ik = relit::gpu::infer::InferKernels::new(g);
    let mut dec =
        relit::gpu::infer::GpuDecoder::new(g, &ik, &student.fast, geom, &h.project.planes, &h.colour.colour).unwrap();
    g.fill(&h.colour.colour, POISON);
    dec.set(g, energy, &relit::nn::inputs::joint_features(Side::Right, &pose));
    let mut enc = g.device.create_command_encoder(&Default::default());
    {
        let mut cp = enc.begin_compute_pass(&Default::default());
        dec.record(&ik, &mut cp);
    }
    g.queue.submit([enc.finish()]);
    let got: Vec<f32> = h.read_colour(g).unwrap().iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
    // CPU.
    let n = p.spec.uv_res * p.spec.uv_res;
    let mut joint = vec![0.0; relit::nn::inputs::JOINT_IN * n];
    relit::nn::inputs::joint_input(geom, &pose, &mut joint);
    let inv = 1.0 / energy;
    let mut base = Vec::new();
    let fast = &student.fast;
    if fast.spec.physics_base {
        geom.physics(&planes, fast.spec.in_ch, inv, &mut base);
    }
    // The net reads each texel's input texel's planes; the base is the surface's.
    let mut read = planes.clone();
    geom.network_planes(&mut read);
    let mut want = Vec::new();
    fast.decode(&read, inv, &joint, fast.spec.physics_base.then_some(&base[..]), energy, &mut want);
    let want: Vec<f32> = want.concat();
    let vmax = want.iter().fold(0.0f32, |a, b| a.max(*b));
    assert!(vmax > 0.0, "the decoder lights the hand");
    assert_close(&format!("decoded colour ({} planes)", fast.spec.in_ch), &got, &want, |_| 1e-4 * vmax);
}

/// The whole student frame on the device (decoder included) against the CPU renderer with
/// the same shipped student, two hands; the tolerance of the physics frame above.
#[test]
fn whole_student_frame_on_the_device_matches_the_cpu_render() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let student = relit::nn::shipped::student(&p).expect("the shipped lite student");
    let s = subject();
    let env = procedural::random(0xcafe, 64);
    let (lg, sg) = grid(&env, -20.0, 2);
    let hands: Vec<_> = [Side::Right, Side::Left]
        .iter()
        .map(|&side| (side, Pose::sample(&mut Rng::new(1234 + side as u64), &s.hand(side).unwrap().skeleton)))
        .collect();
    let scene = relit::frame::scene::arrange(&s, &hands, 15.0);
    let cam = relit::frame::scene::camera_preset("front", &s, &scene, 72, 72).unwrap();
    let mut r = Renderer::new(p.clone(), Knobs::default());
    r.model = Some(student.clone() as Arc<dyn relit::frame::ColourModel>);
    r.render(&scene, &lg, &sg, &cam).unwrap();
    let mut f =
        relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), Knobs::default(), 72 * 72).unwrap();
    f.set_student(Some(student.clone())).unwrap();
    f.poison();
    f.render(&scene, &lg, &sg, &cam, cam.position(), relit::encode::ToneMap::default(), None).unwrap();
    let got = f.read_rgba().unwrap();
    let want = &r.image.rgba;
    let vmax = want.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
    assert!(want.iter().filter(|p| p[3] > 0.5).count() > 300 && vmax > 0.0);
    let mut off = 0;
    for (i, (a, b)) in got.iter().zip(want).enumerate() {
        assert!(a.iter().all(|c| c.is_finite()), "pixel {i} = {a:?}");
        let d = (0..4).map(|c| (a[c] - b[c]).abs() / if c == 3 { 1.0 } else { vmax }).fold(0.0f32, f32::max);
        assert!(d <= 0.05, "pixel {i}: GPU {a:?} vs CPU {b:?}");
        off += (d > 1e-4) as usize;
    }
    eprintln!("student frame: {off} of {} pixels beyond 1e-4", got.len());
    assert!(off * 500 <= got.len(), "{off} of {} pixels differ", got.len());
}

/// One batch through each backend's `render_batch` (one submission on the device): a stereo
/// pair shaded once at the centre eye, a second session's frame of the left hand, and a third
/// session's textures (no march), each against the CPU backend's batch of the same inputs.
/// The device's texture frame leaves its views unread (`read_view` refuses them).
#[test]
fn stereo_texture_and_batched_frames_match_the_cpu() {
    use relit::frame::{Backend, BatchFrame, FrameInput, Output};
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let s = subject();
    let env = procedural::random(0x57e0, 64);
    let (lg, sg) = grid(&env, 0.0, 2);
    let pose = Pose::sample(&mut Rng::new(31), &s.hand(Side::Right).unwrap().skeleton);
    let scene = relit::frame::scene::arrange(&s, &[(Side::Right, pose)], 0.0);
    let left = relit::frame::scene::camera_preset("three-quarter", &s, &scene, 48, 40).unwrap();
    let mut right = left;
    right.world_from_cam.translation += right.world_from_cam.matrix3.x_axis * 0.064;
    let eye = (left.position() + right.position()) * 0.5;
    let pose2 = Pose::sample(&mut Rng::new(32), &s.hand(Side::Left).unwrap().skeleton);
    let scene2 = relit::frame::scene::arrange(&s, &[(Side::Left, pose2)], 0.0);
    let cam2 = relit::frame::scene::camera_preset("front", &s, &scene2, 40, 48).unwrap();
    let pair = [left, right];
    let inputs = [
        FrameInput { views: &pair, eye: Some(eye), ..FrameInput::single(&scene, &lg, &sg, &left) },
        FrameInput::single(&scene2, &lg, &sg, &cam2),
        FrameInput { output: Output::Textures, ..FrameInput::single(&scene, &lg, &sg, &cam2) },
    ];
    let mut gpus: Vec<relit::gpu::backend::GpuFrame> = (0..3)
        .map(|_| {
            relit::gpu::backend::GpuFrame::new(g.clone(), (*k).clone(), p.clone(), Knobs::default(), 48 * 40).unwrap()
        })
        .collect();
    let mut cpus: Vec<Renderer> = (0..3).map(|_| Renderer::new(p.clone(), Knobs::default())).collect();
    for f in &gpus {
        f.poison();
        assert!(f.takes(&inputs[0]) && f.takes(&inputs[2]));
        assert!(!f.takes(&FrameInput { eye: None, ..inputs[0] }), "a pair shaded per eye is the CPU's");
    }
    {
        let mut batch: Vec<BatchFrame<'_, _>> =
            gpus.iter_mut().zip(inputs).map(|(f, i)| BatchFrame::new(f, i)).collect();
        relit::gpu::backend::GpuFrame::render_batch(&mut batch);
        for f in batch {
            assert!(f.result.unwrap().gpu > 0.0, "the device's wall time");
        }
        let mut batch: Vec<BatchFrame<'_, _>> =
            cpus.iter_mut().zip(inputs).map(|(f, i)| BatchFrame::new(f, i)).collect();
        Renderer::render_batch(&mut batch);
        for f in batch {
            f.result.unwrap();
        }
    }
    let check = |got: &[[f32; 4]], want: &[[f32; 4]], what: &str| {
        let vmax = want.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
        assert!(vmax > 0.0 && want.iter().filter(|p| p[3] > 0.5).count() > 100, "{what}: the hand is in view");
        assert_eq!(got.len(), want.len(), "{what}");
        let mut off = 0;
        for (i, (a, b)) in got.iter().zip(want).enumerate() {
            let d = (0..4).map(|c| (a[c] - b[c]).abs() / if c == 3 { 1.0 } else { vmax }).fold(0.0f32, f32::max);
            assert!(d.is_finite() && d <= 0.05, "{what}: {i}: GPU {a:?} vs CPU {b:?}");
            off += (d > 1e-4) as usize;
        }
        assert!(off * 500 <= got.len(), "{what}: {off} of {} differ", got.len());
    };
    let (mut a, mut b) = (relit::mvp::march::Image::default(), relit::mvp::march::Image::default());
    for (f, v, what) in [(0, 0, "left eye"), (0, 1, "right eye"), (1, 0, "batched second session")] {
        gpus[f].read_view(v, &mut a).unwrap();
        cpus[f].read_view(v, &mut b).unwrap();
        check(&a.rgba, &b.rgba, what);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        Backend::read_rgba8(&gpus[f], v, &mut x).unwrap();
        Backend::read_rgba8(&cpus[f], v, &mut y).unwrap();
        assert_eq!(x.len(), y.len(), "{what}: RGBA8");
    }
    assert!(gpus[2].read_view(0, &mut a).is_err() && cpus[2].read_view(0, &mut b).is_err(), "textures only");
    let (mut x, mut y) = (Vec::new(), Vec::new());
    gpus[2].read_texture(0, &mut x).unwrap();
    cpus[2].read_texture(0, &mut y).unwrap();
    // The texture is the colours the march samples: those of the stereo frame's hand at the
    // same pose, light and eye (the second camera's position).
    let rgba = |t: &[[f32; 3]]| -> Vec<[f32; 4]> { t.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect() };
    let (gx, cy) = (rgba(&x), rgba(&y));
    let covered = &p.hands[p.hand_indices(&scene).unwrap()[0]].table.covered;
    let on =
        |v: &[[f32; 4]]| -> Vec<[f32; 4]> { v.iter().zip(covered).filter(|(_, c)| **c).map(|(t, _)| *t).collect() };
    check(&on(&gx), &on(&cy), "texture");
}

/// The teacher on the device (per-light inputs with shadow transmittance, its network, the
/// sum over lights, the upsampling, then the march) against the CPU teacher (burn) on the
/// shipped weights, two hands shadowing each other. Tolerance: the CPU network is burn's
/// (other summation order than the inference program, ~1e-5 relative) and the light sum
/// adds that over the lights: texel colours within 1e-3 of the largest; the image within
/// 1e-3 of its peak at ≥ 99.5 % of pixels.
#[test]
fn teacher_on_the_device_matches_the_cpu_teacher() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let teacher = relit::nn::shipped::teacher(&p).expect("the shipped teacher");
    let s = subject();
    let hands: Vec<_> = [Side::Right, Side::Left]
        .iter()
        .map(|&side| (side, Pose::sample(&mut Rng::new(77 + side as u64), &s.hand(side).unwrap().skeleton)))
        .collect();
    let mut scene = relit::frame::scene::arrange(&s, &hands, 0.0);
    for h in &mut scene {
        h.pose.root.translation.x *= 0.5;
    }
    // A uniform sky: a budget of 1.4 % of it is 5 lights, three chunks of two (first, middle
    // and a short last submission; on llvmpipe each light costs a second or more).
    let env = procedural::uniform([0.5, 0.55, 0.6], 64);
    let lg = relit::envmap::LightGrid::from_envmap(&env, p.spec.env[0], p.spec.env[1], 0.0, 1);
    let cam = relit::frame::scene::camera_preset("front", &s, &scene, 48, 48).unwrap();
    let share = 0.014;
    let mut gt = relit::gpu::teacher::GpuTeacher::new(g.clone(), (*k).clone(), p.clone(), &teacher, 48 * 48).unwrap();
    assert_eq!(gt.chunk(), relit::gpu::teacher::CHUNK);
    for bad in [0, relit::gpu::teacher::CHUNK + 1] {
        let e = gt.set_chunk(bad).expect_err("a chunk out of range").to_string();
        assert!(e.contains("chunk") && e.contains(&bad.to_string()), "{e}");
    }
    let chunk = 2;
    gt.set_chunk(chunk).unwrap();
    gt.frame.poison();
    let mut img = relit::mvp::march::Image::default();
    let r = gt.render_image(&scene, &lg, share, &cam, 0.5, &mut img, &mut |_, _| true).unwrap().unwrap();
    assert!(
        r.lights > 2 * chunk && r.lights < r.cells,
        "a budgeted light set over at least three chunks: {} of {}",
        r.lights,
        r.cells
    );
    // CPU: texel colours and the image.
    let geoms = relit::nn::geom::Geoms::new(&p);
    let fg = relit::nn::geom::FrameGeom::new(&p, &geoms, &scene).unwrap();
    let (cells, _) = relit::nn::teacher::budget_cells(&lg, share);
    let lights = relit::nn::teacher::grid_lights(&lg, &cells);
    for (kk, &i) in fg.hands.iter().enumerate() {
        let mut want = Vec::new();
        teacher.colour(&fg, kk, &lights, cam.position(), &mut want);
        let got: Vec<f32> = gt.read_colour(i).unwrap().iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
        let want: Vec<f32> = want.concat();
        let vmax = want.iter().fold(0.0f32, |a, b| a.max(*b));
        assert!(vmax > 0.0);
        assert_close(&format!("teacher colour, hand {kk}"), &got, &want, |_| 1e-3 * vmax);
    }
    let mut want = relit::mvp::march::Image::default();
    relit::nn::teacher::render_image(&teacher, &p, &scene, &lg, share, &cam, 0.5, &mut want, &mut |_, _| true)
        .unwrap()
        .unwrap();
    let vmax = want.rgba.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
    let off = img
        .rgba
        .iter()
        .zip(&want.rgba)
        .filter(|(a, b)| {
            (0..4).any(|c| {
                (a[c] - b[c]).abs().partial_cmp(&(1e-3 * if c == 3 { 1.0 } else { vmax }))
                    != Some(std::cmp::Ordering::Less)
            })
        })
        .count();
    eprintln!("teacher image: {off} of {} pixels beyond 1e-3, {} lights", img.rgba.len(), r.lights);
    assert!(off * 200 <= img.rgba.len(), "{off} of {} pixels differ", img.rgba.len());
    // A teacher job's checkpoint on the device: a render stopped after its first chunk of
    // lights resumes from the sums read back then, and ends where the straight run does, bit
    // for bit (the same additions in the same order).
    use relit::gpu::teacher::GpuSums;
    let straight: Vec<Vec<[f32; 4]>> = fg.hands.iter().map(|&i| gt.read_colour(i).unwrap()).collect();
    let mut saved = None;
    let stopped = gt
        .colour_resume(&scene, &lg, share, cam.position(), None, &mut |_, _, sums| {
            saved = Some(sums().unwrap());
            false
        })
        .unwrap();
    assert!(stopped.is_none(), "cancelled after the first chunk");
    let saved = saved.unwrap();
    let chunks = r.lights.div_ceil(chunk);
    assert_eq!((saved.chunks, saved.total, saved.chunk, saved.hands.len()), (1, chunks, chunk, 2));
    let key = relit::nn::teacher::renders_key(b"these weights");
    let bytes = saved.to_bytes(&key);
    assert_eq!(GpuSums::from_bytes(&bytes, &key).as_ref(), Some(&saved));
    assert!(GpuSums::from_bytes(&bytes[..bytes.len() - 4], &key).is_none(), "a truncated checkpoint is not read");
    let other = relit::nn::teacher::renders_key(b"other weights");
    assert!(GpuSums::from_bytes(&bytes, &other).is_none(), "another teacher's checkpoint is not read");
    let mut seen = Vec::new();
    gt.colour_resume(&scene, &lg, share, cam.position(), Some(&saved), &mut |d, n, _| {
        seen.push((d, n));
        true
    })
    .unwrap()
    .unwrap();
    assert_eq!(seen.len(), chunks - 1, "only the remaining chunks run");
    assert_eq!(seen[0].0, 2 * chunk * 2, "done counts the resumed lights: {seen:?}");
    assert_eq!(seen.last().map(|s| s.0 == s.1), Some(true));
    for (kk, &i) in fg.hands.iter().enumerate() {
        assert_eq!(gt.read_colour(i).unwrap(), straight[kk], "hand {kk}: resumed against straight");
    }
    // Sums saved at another chunk are not resumed: the render starts over (its first
    // submission is the new chunk's first lights, not the rest after the saved ones).
    gt.set_chunk(chunk + 1).unwrap();
    let mut first = None;
    gt.colour_resume(&scene, &lg, share, cam.position(), Some(&saved), &mut |d, _, _| {
        first = Some(d);
        false
    })
    .unwrap();
    assert_eq!(first, Some((chunk + 1) * 2), "a checkpoint of {chunk}-light chunks resumed at {}", chunk + 1);
}

/// Three hands (both sides, different poses and light) decoded in one dispatch per layer
/// against the CPU decoder run on each alone.
#[test]
fn batched_decoder_matches_the_cpu_decoder_per_hand() {
    let Some((g, k)) = gpu() else { return };
    let p = prepared(Tier::Lite);
    let student = relit::nn::shipped::student(&p).expect("the shipped lite student");
    let s = subject();
    let mut dec =
        relit::gpu::infer::GpuDecoder::new_batch(&g, &k.infer, &student.fast, &student.geoms.hands, 4).unwrap();
    let (planes_b, colour_b) = dec.batch_io.as_ref().map(|(a, b)| (a.clone(), b.clone())).unwrap();
    g.fill(&colour_b, POISON);
    let n = p.spec.uv_res * p.spec.uv_res;
    let plane_bytes = (relit::features::PLANES * n * 4) as u64;
    let mut slots = Vec::new();
    let mut want = Vec::new();
    let mut hands_gpu = Vec::new();
    for (slot, (side, seed, env_seed)) in
        [(Side::Right, 1u64, 11u64), (Side::Left, 2, 12), (Side::Right, 3, 13)].into_iter().enumerate()
    {
        let i = p.hands.iter().position(|h| h.side == side).unwrap();
        let sk = &s.hands[i].skeleton;
        let pose = Pose::sample(&mut Rng::new(seed), sk);
        let (lg, sg) = grid(&procedural::random(env_seed, 64), 0.0, 2);
        let (_bins, mut h) = gpu_hand(&g, k, &p, i);
        let posed = posed_with(&s.hands[i].coarse, &pose.skinning_matrices(sk));
        h.run(&g, k, &posed, &sg, Vis::Off, Vec3A::new(0.0, 0.1, 0.5)).unwrap();
        let planes = h.read_planes(&g).unwrap();
        let mut enc = g.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&h.project.planes, 0, &planes_b, slot as u64 * plane_bytes, plane_bytes);
        g.queue.submit([enc.finish()]);
        let energy = lg.energy();
        slots.push(relit::gpu::infer::InferSlot::new(i, energy, &relit::nn::inputs::joint_features(side, &pose)));
        let geom = &student.geoms.hands[i];
        let mut joint = vec![0.0; relit::nn::inputs::JOINT_IN * n];
        relit::nn::inputs::joint_input(geom, &pose, &mut joint);
        let mut base = Vec::new();
        geom.physics(&planes, student.fast.spec.in_ch, 1.0 / energy, &mut base);
        let mut out = Vec::new();
        let b = student.fast.spec.physics_base.then_some(&base[..]);
        let mut read = planes.clone();
        geom.network_planes(&mut read);
        student.fast.decode(&read, 1.0 / energy, &joint, b, energy, &mut out);
        want.push(out);
        hands_gpu.push(h);
    }
    dec.set_slots(&g, &slots);
    let mut enc = g.device.create_command_encoder(&Default::default());
    {
        let mut cp = enc.begin_compute_pass(&Default::default());
        dec.record(&k.infer, &mut cp);
    }
    g.queue.submit([enc.finish()]);
    let got: Vec<[f32; 4]> = g.read(&colour_b, 3 * n).unwrap();
    for (slot, w) in want.iter().enumerate() {
        let gs: Vec<f32> = got[slot * n..(slot + 1) * n].iter().flat_map(|c| [c[0], c[1], c[2]]).collect();
        let ws: Vec<f32> = w.concat();
        let vmax = ws.iter().fold(0.0f32, |a, b| a.max(*b));
        assert!(vmax > 0.0);
        assert_close(&format!("batched decode, slot {slot}"), &gs, &ws, |_| 1e-4 * vmax);
    }
}
