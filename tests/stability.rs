//! Stability at the extremes, as property tests with a fixed seed: random poses inside, at
//! and beyond the joint limits, one hand or two interpenetrating, envmaps from black to a
//! single 1e5 sun texel, 1e-6 dim and colour-saturated, views grazing, inside the hand, very
//! near and far, fields of view from 1° to 170°. Every frame must come out finite, with
//! alpha in [0, 1] and no negative colour, and nothing may panic: physics colour at the tiny
//! tier, and the shipped student at lite.

use crate::common::*;
use glam::{Quat, Vec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use relit::camera::Camera;
use relit::envmap::{procedural, Envmap, LightGrid};
use relit::features::shading::ShadingGrid;
use relit::frame::{Knobs, Renderer, SceneHand};
use relit::math::Side;
use relit::subject::pose::{Angles, Pose};
use relit::subject::skeleton::JOINT_COUNT;
use relit::subject::Tier;

/// One random scene.
#[derive(Clone, Debug)]
struct Case {
    /// Per joint (flex, abd, twist) as a fraction of its range: <0 or >1 is beyond a limit.
    angles: Vec<f32>,
    root_axis: [f32; 3],
    root_angle: f32,
    /// A left hand too, its root this far from the right's (interpenetrating when small).
    second: Option<[f32; 3]>,
    envmap: usize,
    view_dir: [f32; 3],
    distance: usize,
    fov: usize,
    size: u32,
}

const DISTANCES: [f32; 6] = [0.0, 0.01, 0.05, 0.3, 3.0, 80.0];
const FOVS: [f32; 5] = [1.0, 20.0, 60.0, 120.0, 170.0];

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::vec(-0.6f32..1.6, JOINT_COUNT * 3),
        prop::array::uniform3(-1.0f32..1.0),
        -3.2f32..3.2,
        prop::option::of(prop::array::uniform3(-0.04f32..0.04)),
        0usize..6,
        prop::array::uniform3(-1.0f32..1.0),
        0usize..DISTANCES.len(),
        0usize..FOVS.len(),
        8u32..32,
    )
        .prop_map(|(angles, root_axis, root_angle, second, envmap, view_dir, distance, fov, size)| Case {
            angles,
            root_axis,
            root_angle,
            second,
            envmap,
            view_dir,
            distance,
            fov,
            size,
        })
}

fn envmap(kind: usize) -> (&'static str, Envmap) {
    match kind {
        0 => ("black", Envmap::new(64, 32, [0.0; 3])),
        1 => {
            let mut e = Envmap::new(64, 32, [0.0; 3]);
            e.data[9 * 64 + 41] = [1e5; 3];
            ("one 1e5 sun texel", e)
        }
        2 => ("1e-6 dim", Envmap::new(64, 32, [1e-6; 3])),
        3 => ("saturated red", Envmap::new(64, 32, [40.0, 0.0, 0.0])),
        4 => ("random", procedural::from_name("random:seed=11").unwrap()),
        _ => ("sky", procedural::from_name("sky").unwrap()),
    }
}

fn scene(c: &Case) -> Vec<SceneHand> {
    let s = subject();
    let pose = |side: Side| {
        let sk = &s.hand(side).unwrap().skeleton;
        let mut a = [Angles::default(); JOINT_COUNT];
        for (j, aj) in a.iter_mut().enumerate() {
            let l = sk.limits[j];
            let lerp = |r: [f32; 2], u: f32| r[0] + u * (r[1] - r[0]);
            *aj = Angles::new(
                lerp(l.flex, c.angles[3 * j]),
                lerp(l.abd, c.angles[3 * j + 1]),
                lerp(l.twist, c.angles[3 * j + 2]),
            );
        }
        Pose::from_angles(side, &a)
    };
    let axis = Vec3::from(c.root_axis).normalize_or(Vec3::Y);
    let mut right = pose(Side::Right);
    right.root.rotation = Quat::from_axis_angle(axis, c.root_angle);
    let mut hands = vec![SceneHand { side: Side::Right, pose: right }];
    if let Some(off) = c.second {
        let mut left = pose(Side::Left);
        left.root.rotation = Quat::from_axis_angle(axis, -c.root_angle);
        left.root.translation = Vec3::from(off);
        hands.push(SceneHand { side: Side::Left, pose: left });
    }
    hands
}

/// The camera, or None where the request is out of bounds (refused with a clear error).
fn camera(c: &Case) -> Option<Camera> {
    let dir = Vec3::from(c.view_dir).normalize_or(Vec3::Z);
    // Distance 0 puts the eye at the root joint: inside the hand.
    let eye = dir * DISTANCES[c.distance] + Vec3::new(1e-4, 2e-4, 3e-4);
    let up = if dir.cross(Vec3::Y).length() < 1e-3 { Vec3::X } else { Vec3::Y };
    match Camera::look_at(eye, Vec3::ZERO, up, FOVS[c.fov], c.size, c.size) {
        Ok(cam) => Some(cam),
        Err(e) => {
            assert!(e.to_string().contains("vfov") || e.to_string().contains("width"), "{e}");
            None
        }
    }
}

fn check(r: &Renderer, what: &str) -> Result<(), TestCaseError> {
    for (i, p) in r.image.rgba.iter().enumerate() {
        prop_assert!(p.iter().all(|v| v.is_finite()), "{}: pixel {} = {:?}", what, i, p);
        prop_assert!((0.0..=1.0).contains(&p[3]), "{}: alpha {} at {}", what, p[3], i);
        prop_assert!(p[..3].iter().all(|&v| v >= 0.0), "{}: negative colour {:?}", what, p);
    }
    prop_assert!(r.image.depth.iter().all(|d| d.is_finite() && *d >= 0.0), "{}: depth", what);
    Ok(())
}

fn runner(cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[0x5e; 32]))
}

fn run(tier: Tier, student: bool, cases: u32) {
    let p = prepared(tier);
    let model = student.then(|| relit::nn::shipped::student(&p).expect("shipped student at lite"));
    let mut r = Renderer::new(p.clone(), Knobs { visibility: relit::frame::VisMode::Grid(4), ..Knobs::default() });
    r.model = model.map(|m| m as std::sync::Arc<dyn relit::frame::ColourModel>);
    // The runner takes an `Fn`: the renderer and counters live in cells.
    let r = std::cell::RefCell::new(r);
    let seen = std::cell::Cell::new([0usize; 2]);
    runner(cases)
        .run(&case(), |c| {
            let (name, env) = envmap(c.envmap);
            let g = LightGrid::from_envmap(&env, p.spec.env[0], p.spec.env[1], 0.0, 2);
            let sg = ShadingGrid::new(&g);
            let hands = scene(&c);
            let Some(cam) = camera(&c) else { return Ok(()) };
            let mut r = r.borrow_mut();
            r.render(&hands, &g, &sg, &cam).map_err(|e| TestCaseError::fail(format!("render refused: {e}")))?;
            let mut n = seen.get();
            n[c.second.is_some() as usize] += 1;
            seen.set(n);
            check(&r, &format!("{name}, {} hand(s), {c:?}", hands.len()))
        })
        .unwrap();
    let seen = seen.get();
    assert!(seen[0] > 0 && seen[1] > 0, "one- and two-hand scenes both ran: {seen:?}");
}

#[test]
fn physics_frames_stay_finite_at_the_extremes() {
    run(Tier::Tiny, false, 64);
    // The check itself fails on a bad frame.
    let mut r = Renderer::new(prepared(Tier::Tiny), Knobs::default());
    r.image.resize(2, 2);
    assert!(check(&r, "clean").is_ok());
    r.image.rgba[3] = [0.1, f32::NAN, 0.0, 0.5];
    assert!(check(&r, "poisoned").is_err());
    r.image.rgba[3] = [0.1, 0.1, 0.1, 1.5];
    assert!(check(&r, "alpha > 1").is_err());
}

#[test]
fn student_frames_stay_finite_at_the_extremes() {
    run(Tier::Lite, true, 12);
}

#[test]
fn non_finite_and_negative_envmap_texels_are_clamped_and_counted() {
    let dir = std::env::temp_dir().join(format!("relit-stability-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.exr");
    let mut e = procedural::from_name("studio").unwrap();
    e.data[3] = [f32::NAN, 1.0, 1.0];
    e.data[4] = [f32::INFINITY, 0.0, 0.0];
    e.data[5] = [-2.0, 0.5, 0.5];
    e.write_exr(&path).unwrap();
    let (env, rep) = Envmap::from_exr_bytes(&std::fs::read(&path).unwrap(), &path).unwrap();
    assert_eq!((rep.non_finite, rep.clamped_negative), (2, 1), "{rep:?}");
    assert!(env.data.iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
    let p = prepared(Tier::Tiny);
    let g = LightGrid::from_envmap(&env, p.spec.env[0], p.spec.env[1], 0.0, 2);
    let sg = ShadingGrid::new(&g);
    let s = subject();
    let hands = relit::frame::scene::arrange(&s, &[(Side::Right, Pose::preset("open", Side::Right).unwrap())], 0.0);
    let cam = relit::frame::scene::camera_preset("front", &s, &hands, 24, 24).unwrap();
    let mut r = Renderer::new(p, Knobs::default());
    r.render(&hands, &g, &sg, &cam).unwrap();
    assert!(r.image.rgba.iter().flatten().all(|v| v.is_finite()));
}

/// render(k·E) = k·render(E) for whole frames, relative to the image's peak, k from 1e-4 to
/// 1e5: the shipped student through the renderer's decoder, and the shipped teacher.
#[test]
fn shipped_networks_are_scale_equivariant_in_whole_frames() {
    let p = prepared(Tier::Lite);
    let s = subject();
    let hands = relit::frame::scene::arrange(&s, &[(Side::Right, Pose::preset("relaxed", Side::Right).unwrap())], 0.0);
    let cam = relit::frame::scene::camera_preset("three-quarter", &s, &hands, 32, 32).unwrap();
    let env = procedural::from_name("sky:elev=25,azim=200").unwrap();
    let teacher = relit::nn::shipped::teacher(&p).unwrap();
    let mut r = Renderer::new(p.clone(), Knobs { visibility: relit::frame::VisMode::Grid(2), ..Knobs::default() });
    r.model = Some(relit::nn::shipped::student(&p).unwrap() as std::sync::Arc<dyn relit::frame::ColourModel>);
    let frame = |k: f32, r: &mut Renderer| {
        let g = LightGrid::from_envmap(&env.scaled(k), p.spec.env[0], p.spec.env[1], 0.0, 2);
        let sg = ShadingGrid::new(&g);
        r.render(&hands, &g, &sg, &cam).unwrap();
        let student = r.image.clone();
        let g1 = LightGrid::from_envmap(&env.scaled(k), p.spec.env[0], p.spec.env[1], 0.0, 1);
        let mut t = relit::mvp::march::Image::default();
        relit::nn::teacher::render_image(&teacher, &p, &hands, &g1, 0.5, &cam, 0.5, &mut t, &mut |_, _| true)
            .unwrap()
            .unwrap();
        (student, t)
    };
    let (s1, t1) = frame(1.0, &mut r);
    for (name, img) in [("student", &s1), ("teacher", &t1)] {
        assert!(img.rgba.iter().any(|p| p[3] > 0.5 && p[0] > 0.0), "{name}: no lit hand");
    }
    for k in [1e-4f32, 1e-2, 10.0, 1e5] {
        let (sk, tk) = frame(k, &mut r);
        for (name, base, img) in [("student", &s1, &sk), ("teacher", &t1, &tk)] {
            let peak = base.rgba.iter().flat_map(|p| &p[..3]).fold(0.0f32, |m, v| m.max(*v));
            for (a, b) in base.rgba.iter().zip(&img.rgba) {
                assert!((a[3] - b[3]).abs() < 1e-6, "{name}: alpha must not depend on light");
                for c in 0..3 {
                    let err = (b[c] - a[c] * k).abs();
                    assert!(err <= 1e-5 * peak * k, "{name}, k = {k}: {} vs {} (peak {peak})", b[c], a[c] * k);
                }
            }
        }
    }
}

/// One envmap input at scale k through each spelling a user has: a preset's value, an EXR
/// file and a Radiance .hdr file (the CLI's `--envmap` and gRPC uploads decode these bytes),
/// and a grid of radiances (gRPC's `EnvGrid`, validated in `server::validate`).
fn spell(path: &str, k: f32, dir: &std::path::Path) -> Result<Envmap, String> {
    let base = procedural::from_name("studio:res=32").unwrap();
    match path {
        "preset" => procedural::from_name(&format!("uniform:{k:e}")).map_err(|e| e.to_string()),
        "exr" => {
            let f = dir.join(format!("k{k:e}.exr"));
            base.scaled(k).write_exr(&f).unwrap();
            Envmap::from_exr_bytes(&std::fs::read(&f).unwrap(), &f).map(|(e, _)| e).map_err(|e| e.to_string())
        }
        "hdr" => {
            let env = base.scaled(k);
            let px: Vec<image::Rgb<f32>> = env.data.iter().map(|p| image::Rgb(*p)).collect();
            let mut bytes = Vec::new();
            image::codecs::hdr::HdrEncoder::new(&mut bytes).encode(&px, env.width, env.height).unwrap();
            let f = dir.join(format!("k{k:e}.hdr"));
            Envmap::from_image_bytes(&bytes, &f).map(|(e, _)| e).map_err(|e| e.to_string())
        }
        _ => unreachable!(),
    }
}

/// #16's extremes: envmaps from 1e-30 to 3e38 on every input path. Each is either refused
/// with the bound (beyond `MAX_RADIANCE`), or renders an image k times the unit one: physics
/// colour and the shipped student, never a dark or non-finite hand; the 8-bit tone map
/// saturates bright frames instead of turning them black.
#[test]
fn envmaps_scale_or_are_refused_from_1e_minus_30_to_3e38() {
    let dir = std::env::temp_dir().join(format!("relit-extremes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = prepared(Tier::Lite);
    let s = subject();
    let hands = relit::frame::scene::arrange(&s, &[(Side::Right, Pose::preset("relaxed", Side::Right).unwrap())], 0.0);
    let cam = relit::frame::scene::camera_preset("front", &s, &hands, 24, 24).unwrap();
    let mut phys = Renderer::new(p.clone(), Knobs { visibility: relit::frame::VisMode::Grid(4), ..Knobs::default() });
    let mut student =
        Renderer::new(p.clone(), Knobs { visibility: relit::frame::VisMode::Grid(4), ..Knobs::default() });
    student.model = Some(relit::nn::shipped::student(&p).unwrap() as std::sync::Arc<dyn relit::frame::ColourModel>);
    let render = |r: &mut Renderer, env: &Envmap| {
        let g = LightGrid::from_envmap(env, p.spec.env[0], p.spec.env[1], 0.0, 2);
        r.render(&hands, &g, &ShadingGrid::new(&g), &cam).unwrap();
        r.image.clone()
    };
    let max = relit::envmap::MAX_RADIANCE;
    for path in ["preset", "exr", "hdr"] {
        let one = spell(path, 1.0, &dir).unwrap();
        let base = [render(&mut phys, &one), render(&mut student, &one)];
        for (b, name) in base.iter().zip(["physics", "student"]) {
            assert!(b.rgba.iter().any(|q| q[3] > 0.5 && q[0] > 0.0), "{path}/{name}: no lit hand at 1");
        }
        for k in [1e-30f32, 1e-4, 1.0, 1e5, 1e9, 1e20, 3e38] {
            // The largest texel of the input at this scale (the studio map peaks above 1).
            let peak_in =
                if path == "preset" { k } else { one.data.iter().flatten().fold(0.0f32, |m, v| m.max(*v)) * k };
            match spell(path, k, &dir) {
                Err(e) => {
                    assert!(peak_in > max * 0.99, "{path}: k = {k:e} refused below the bound: {e}");
                    assert!(e.contains("1e9") && e.contains("radiance"), "{path}: k = {k:e}: {e}");
                }
                Ok(env) => {
                    assert!(peak_in <= max * 1.01, "{path}: k = {k:e} (texels up to {peak_in:e}) accepted");
                    // RGBE keeps 8 bits of mantissa per texel, rounded differently at each
                    // scale: the .hdr path is held to 2 %, the exact ones to 1e-4.
                    let tol = if path == "hdr" { 2e-2 } else { 1e-4 };
                    for (b, (name, r)) in base.iter().zip([("physics", &mut phys), ("student", &mut student)]) {
                        let img = render(r, &env);
                        let peak = b.rgba.iter().flat_map(|q| &q[..3]).fold(0.0f32, |m, v| m.max(*v));
                        for (a, q) in b.rgba.iter().zip(&img.rgba) {
                            assert!((a[3] - q[3]).abs() < 1e-6, "{path}/{name} k = {k:e}: alpha");
                            for c in 0..3 {
                                assert!(q[c].is_finite(), "{path}/{name} k = {k:e}: {q:?}");
                                let err = (q[c] as f64 - a[c] as f64 * k as f64).abs();
                                assert!(
                                    err <= tol * peak as f64 * k as f64,
                                    "{path}/{name} k = {k:e}: {} vs {} (peak {peak})",
                                    q[c],
                                    a[c] * k
                                );
                            }
                        }
                        // 8-bit: a bright frame saturates inside the hand, the darkest is black.
                        let mut px = Vec::new();
                        relit::encode::tonemap_rgba8(&img, relit::encode::ToneMap::default(), &mut px);
                        let inside: Vec<&[u8]> =
                            px.chunks(4).zip(&img.rgba).filter(|(_, q)| q[3] > 0.99).map(|(c, _)| c).collect();
                        assert!(!inside.is_empty());
                        if k >= 1e5 {
                            // Never darker than at k = 1, and saturated but for deep shadow.
                            let mut px1 = Vec::new();
                            relit::encode::tonemap_rgba8(b, relit::encode::ToneMap::default(), &mut px1);
                            let one: Vec<&[u8]> =
                                px1.chunks(4).zip(&img.rgba).filter(|(_, q)| q[3] > 0.99).map(|(c, _)| c).collect();
                            assert!(inside.iter().zip(&one).all(|(a, b)| (0..3).all(|c| a[c] >= b[c])));
                            let white = inside.iter().filter(|c| c[..3] == [255, 255, 255]).count();
                            assert!(
                                white * 10 >= inside.len() * 9,
                                "{path}/{name} k = {k:e}: {white}/{}",
                                inside.len()
                            );
                        }
                        if k <= 1e-4 {
                            assert!(inside.iter().all(|c| c[0] <= 1), "{path}/{name} k = {k:e}");
                        }
                    }
                }
            }
        }
    }
    // The tone map at the exposure bound (+20 stops) on the brightest accepted radiance.
    let img = relit::mvp::march::Image { width: 1, height: 1, rgba: vec![[max, max, 3e38, 1.0]], depth: vec![0.0] };
    let mut px = Vec::new();
    for filmic in [true, false] {
        relit::encode::tonemap_rgba8(&img, relit::encode::ToneMap { exposure: 20.0, filmic }, &mut px);
        assert_eq!(px, [255, 255, 255, 255], "filmic {filmic}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
