#![allow(clippy::needless_range_loop)]
//! Whole-frame checks of the physics-only render: linearity in light, finite output at the
//! extremes, coverage of the surface by primitives, and a golden image.

use crate::common::*;
use glam::{Quat, Vec3, Vec3A};
use relit::camera::Camera;
use relit::envmap::{procedural, Envmap};
use relit::frame::scene::{arrange, camera_preset};
use relit::frame::{Knobs, Renderer, SceneHand};
use relit::math::Side;
use relit::subject::pose::{Angles, Pose};
use relit::subject::skeleton::JOINT_COUNT;
use relit::subject::Tier;

fn render(tier: Tier, scene: &[SceneHand], env: &Envmap, cam: &Camera) -> relit::mvp::march::Image {
    let (g, s) = grid(env, 0.0, 2);
    let mut r = Renderer::new(prepared(tier), Knobs::default());
    r.render(scene, &g, &s, cam).unwrap();
    r.image.clone()
}

fn default_scene(preset: &str) -> Vec<SceneHand> {
    let s = subject();
    arrange(&s, &[(Side::Right, Pose::preset(preset, Side::Right).unwrap())], 0.0)
}

fn assert_finite(img: &relit::mvp::march::Image, what: &str) {
    for (i, p) in img.rgba.iter().enumerate() {
        assert!(p.iter().all(|c| c.is_finite()), "{what}: pixel {i} = {p:?}");
        assert!((0.0..=1.0).contains(&p[3]), "{what}: alpha {} at {i}", p[3]);
        assert!(p[..3].iter().all(|&c| c >= 0.0), "{what}: negative colour {p:?}");
    }
    assert!(img.depth.iter().all(|d| d.is_finite() && *d >= 0.0), "{what}: depth");
}

#[test]
fn physics_render_is_scale_equivariant() {
    let scene = default_scene("relaxed");
    let cam = camera_preset("front", &subject(), &scene, 48, 48).unwrap();
    let env = procedural::from_name("studio").unwrap();
    let base = render(Tier::Tiny, &scene, &env, &cam);
    let covered = base.rgba.iter().filter(|p| p[3] > 0.5).count();
    assert!(covered > 200, "hand covers {covered} pixels");
    for k in [1e-4f32, 1e-2, 10.0, 1e5] {
        let img = render(Tier::Tiny, &scene, &env.scaled(k), &cam);
        for (a, b) in base.rgba.iter().zip(&img.rgba) {
            assert!((a[3] - b[3]).abs() < 1e-6, "alpha must not depend on light");
            for c in 0..3 {
                let want = a[c] * k;
                assert!((b[c] - want).abs() <= 1e-5 * want.abs() + 1e-35, "k={k}: {} vs {want}", b[c]);
            }
        }
    }
}

#[test]
fn extremes_give_finite_output() {
    let s = subject();
    let sk = &s.hands[0].skeleton;
    // Every joint at its flexion limit, and far beyond it (clamped).
    let mut at = [Angles::default(); JOINT_COUNT];
    let mut beyond = [Angles::default(); JOINT_COUNT];
    for j in 0..JOINT_COUNT {
        let l = sk.limits[j];
        at[j] = Angles::new(l.flex[1], l.abd[1], l.twist[0]);
        beyond[j] = Angles::new(l.flex[1] + 120.0, l.abd[0] - 60.0, l.twist[1] + 90.0);
    }
    let mut p_at = Pose::from_angles(Side::Right, &at);
    assert!(p_at.clamp_to_limits(sk).is_empty());
    let mut p_beyond = Pose::from_angles(Side::Right, &beyond);
    assert!(!p_beyond.clamp_to_limits(sk).is_empty());
    let mut sun = Envmap::new(64, 32, [0.0; 3]);
    sun.data[10 * 64 + 20] = [1e5; 3];
    let cases: Vec<(&str, Pose, Envmap)> = vec![
        ("at limits", p_at, procedural::from_name("sky").unwrap()),
        ("beyond limits", p_beyond, procedural::from_name("random").unwrap()),
        ("black envmap", Pose::preset("fist", Side::Right).unwrap(), Envmap::new(64, 32, [0.0; 3])),
        ("1e5 sun texel", Pose::preset("open", Side::Right).unwrap(), sun),
    ];
    for (what, pose, env) in cases {
        let scene = arrange(&s, &[(Side::Right, pose)], 0.0);
        let cam = camera_preset("three-quarter", &s, &scene, 40, 40).unwrap();
        let img = render(Tier::Tiny, &scene, &env, &cam);
        assert_finite(&img, what);
        assert!(img.rgba.iter().any(|p| p[3] > 0.5), "{what}: empty image");
    }
    // A camera inside the palm, looking along the fingers.
    let scene = vec![hand(Side::Right, "relaxed", Quat::IDENTITY, Vec3::ZERO)];
    let cam =
        Camera::look_at(Vec3::new(0.004, -0.001, -0.05), Vec3::new(0.0, 0.0, -1.0), Vec3::Y, 90.0, 40, 40).unwrap();
    let img = render(Tier::Tiny, &scene, &procedural::from_name("sky").unwrap(), &cam);
    assert_finite(&img, "camera inside the hand");
}

#[test]
fn primitives_cover_the_surface() {
    // Every pixel where a ray hits the posed coarse mesh should be (nearly) opaque.
    for preset in ["relaxed", "pinch"] {
        let scene = default_scene(preset);
        let s = subject();
        let cam = camera_preset("front", &s, &scene, 96, 96).unwrap();
        let img = render(Tier::Lite, &scene, &procedural::from_name("sky").unwrap(), &cam);
        let h = s.hand(Side::Right).unwrap();
        let mut posed = relit::subject::mesh::Posed::default();
        relit::subject::mesh::skin(&h.coarse, &scene[0].pose.skinning_matrices(&h.skeleton), &mut posed);
        let bvh = relit::features::visibility::SceneBvh::build(&[(&h.coarse, &posed)]);
        let (mut hit, mut covered) = (0, 0);
        for y in 0..96 {
            for x in 0..96 {
                let (o, d) = cam.ray(x as f32 + 0.5, y as f32 + 0.5);
                if !bvh.escapes(o, d) {
                    hit += 1;
                    if img.rgba[y * 96 + x][3] > 0.5 {
                        covered += 1;
                    }
                }
            }
        }
        let share = covered as f32 / hit as f32;
        assert!(hit > 1000, "{preset}: mesh covers {hit} pixels");
        assert!(share > 0.97, "{preset}: only {:.1}% of mesh pixels are opaque", share * 100.0);
    }
}

#[test]
fn two_hands_render_and_depth_is_in_front_of_the_camera() {
    let s = subject();
    let scene = arrange(
        &s,
        &[
            (Side::Right, Pose::preset("point", Side::Right).unwrap()),
            (Side::Left, Pose::preset("pinch", Side::Left).unwrap()),
        ],
        15.0,
    );
    let cam = camera_preset("front", &s, &scene, 64, 48).unwrap();
    let img = render(Tier::Tiny, &scene, &procedural::from_name("sky").unwrap(), &cam);
    assert_finite(&img, "two hands");
    let centre = Vec3A::ZERO;
    let dist = cam.view_depth(centre);
    for (p, d) in img.rgba.iter().zip(&img.depth) {
        if p[3] > 0.9 {
            assert!(*d > dist - 0.15 && *d < dist + 0.15, "depth {d} vs centre {dist}");
        }
    }
    // Left half and right half both show a hand.
    let w = 64;
    let left = img.rgba.iter().enumerate().filter(|(i, p)| i % w < w / 2 && p[3] > 0.5).count();
    let right = img.rgba.iter().enumerate().filter(|(i, p)| i % w >= w / 2 && p[3] > 0.5).count();
    assert!(left > 50 && right > 50, "{left} {right}");
}

/// Golden image of the default render (lite, 128², front camera, relaxed right hand, sky).
/// Tolerance: mean absolute difference ≤ 1.0 and at most 1 % of pixels off by more than 16
/// (8-bit RGBA), which absorbs f32 summation-order differences across machines. Regenerate
/// with RELIT_UPDATE_GOLDEN=1.
#[test]
fn golden_default_render() {
    let scene = default_scene("relaxed");
    let s = subject();
    let cam = camera_preset("front", &s, &scene, 128, 128).unwrap();
    let img = render(Tier::Lite, &scene, &procedural::from_name("sky").unwrap(), &cam);
    let mut px = Vec::new();
    relit::encode::tonemap_rgba8(&img, relit::encode::ToneMap::default(), &mut px);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/default_lite_128.png");
    if std::env::var("RELIT_UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        std::fs::write(&path, relit::encode::encode_png_rgba8(128, 128, &px).unwrap()).unwrap();
        eprintln!("regenerated {}", path.display());
        return;
    }
    let golden = image::open(&path).expect("golden image missing: run with RELIT_UPDATE_GOLDEN=1").to_rgba8();
    assert_eq!(golden.dimensions(), (128, 128));
    let g = golden.as_raw();
    let mut sum = 0u64;
    let mut big = 0usize;
    for (a, b) in px.iter().zip(g) {
        let d = (*a as i32 - *b as i32).unsigned_abs();
        sum += d as u64;
        if d > 16 {
            big += 1;
        }
    }
    let mean = sum as f64 / px.len() as f64;
    assert!(mean <= 1.0, "mean abs difference {mean}");
    assert!(big <= px.len() / 100, "{big} values differ by more than 16");
}

#[test]
fn render_errors_name_the_problem() {
    let s = subject();
    let scene = default_scene("relaxed");
    let cam = camera_preset("front", &s, &scene, 16, 16).unwrap();
    let (g, sg) = grid(&procedural::from_name("sky").unwrap(), 0.0, 2);
    let p = prepared(Tier::Tiny);
    // The light grid must be built with the knobs' specular sub-cells.
    let (g1, sg1) = grid(&procedural::from_name("sky").unwrap(), 0.0, 1);
    let e = Renderer::new(p.clone(), Knobs::default()).render(&scene, &g1, &sg1, &cam).unwrap_err();
    assert_eq!(e, relit::frame::RenderError::GridMismatch { knob: 2, grid: 1, shading: 1 });
    assert!(e.to_string().contains("`knobs.spec_sub` is 2, but the light grid was built with 1"), "{e}");
    let twice = vec![scene[0].clone(), scene[0].clone()];
    let e = Renderer::new(p.clone(), Knobs::default()).render(&twice, &g, &sg, &cam).unwrap_err();
    assert_eq!(e, relit::frame::RenderError::DuplicateHand("right"));
    for (knobs, field) in [
        (Knobs { visibility: relit::frame::VisMode::Grid(0), ..Knobs::default() }, "visibility"),
        (Knobs { vis_every: 0, ..Knobs::default() }, "vis_every"),
        (Knobs { spec_sub: 9, ..Knobs::default() }, "spec_sub"),
        (Knobs { step: f32::NAN, ..Knobs::default() }, "step"),
        (Knobs { t_min: 0.7, ..Knobs::default() }, "t_min"),
    ] {
        let e = Renderer::new(p.clone(), knobs).render(&scene, &g, &sg, &cam).unwrap_err();
        assert!(e.to_string().contains(&format!("`knobs.{field}` must be")), "{e}");
    }
    // A subject with only a right hand refuses a left one.
    let right_only = relit::subject::Subject { name: "r".into(), hands: vec![s.hands[0].clone()] };
    let p1 = std::sync::Arc::new(relit::frame::Prepared::new(std::sync::Arc::new(right_only), Tier::Tiny));
    let left = vec![hand(Side::Left, "open", Quat::IDENTITY, Vec3::ZERO)];
    let e = Renderer::new(p1, Knobs::default()).render(&left, &g, &sg, &cam).unwrap_err();
    assert_eq!(e, relit::frame::RenderError::MissingHand("left"));
}

#[test]
fn caches_reuse_work_only_while_the_scene_is_unchanged() {
    let s = subject();
    let scene = default_scene("relaxed");
    let cam = camera_preset("front", &s, &scene, 24, 24).unwrap();
    let (g, sg) = grid(&procedural::from_name("sky").unwrap(), 0.0, 2);
    let mut r = Renderer::new(prepared(Tier::Tiny), Knobs::default());
    r.render(&scene, &g, &sg, &cam).unwrap();
    let first = r.image.clone();
    let t = r.render(&scene, &g, &sg, &cam).unwrap();
    assert_eq!(
        r.cache(),
        relit::frame::CacheStats {
            pose_hits: 1,
            pose_misses: 1,
            feature_hits: 1,
            feature_misses: 1,
            colour_hits: 1,
            colour_misses: 1
        }
    );
    assert_eq!(t.visibility, 0.0, "a static pose traces no rays");
    assert_eq!(r.image, first);
    // A new light invalidates the features but not the pose.
    let (g2, sg2) = grid(&procedural::from_name("studio").unwrap(), 0.0, 2);
    r.render(&scene, &g2, &sg2, &cam).unwrap();
    assert_eq!((r.cache().pose_hits, r.cache().feature_misses), (2, 2));
    // Its light sits elsewhere in the cells, so visibility looks along other directions.
    assert!(r.rays > 0, "a new envmap's visibility directions are traced");
    // A moved hand invalidates both, and the result matches a fresh renderer.
    let moved = default_scene("fist");
    r.render(&moved, &g2, &sg2, &cam).unwrap();
    assert_eq!((r.cache().pose_misses, r.cache().feature_misses), (2, 3));
    let mut fresh = Renderer::new(prepared(Tier::Tiny), Knobs::default());
    fresh.render(&moved, &g2, &sg2, &cam).unwrap();
    assert_eq!(r.image, fresh.image);
}

#[test]
fn visibility_is_reused_within_the_movement_tolerance() {
    let s = subject();
    let cam = camera_preset("front", &s, &default_scene("relaxed"), 24, 24).unwrap();
    let (g, sg) = grid(&procedural::from_name("sky").unwrap(), 0.0, 2);
    let knobs = Knobs { vis_tolerance: 0.005, ..Knobs::default() };
    let mut r = Renderer::new(prepared(Tier::Tiny), knobs);
    let at = |dx: f32| vec![hand(Side::Right, "relaxed", Quat::IDENTITY, Vec3::new(dx, 0.0, 0.0))];
    let t = r.render(&at(0.0), &g, &sg, &cam).unwrap();
    assert!(t.visibility > 0.0 && r.rays > 0, "the first frame traces");
    // 1 mm: within 5 mm, the visibility is reused (but the features follow the new pose).
    let t = r.render(&at(0.001), &g, &sg, &cam).unwrap();
    assert_eq!((t.visibility, r.rays), (0.0, 0), "reused within the tolerance");
    assert!(t.shading > 0.0, "features follow the pose");
    // Another 3 mm is 4 mm from the traced pose: still reused. Then 8 mm: traced again.
    r.render(&at(0.004), &g, &sg, &cam).unwrap();
    assert_eq!(r.rays, 0);
    r.render(&at(0.008), &g, &sg, &cam).unwrap();
    assert!(r.rays > 0, "moved beyond the tolerance");
    // Without a tolerance every move traces.
    let mut exact = Renderer::new(prepared(Tier::Tiny), Knobs::default());
    exact.render(&at(0.0), &g, &sg, &cam).unwrap();
    exact.render(&at(0.001), &g, &sg, &cam).unwrap();
    assert!(exact.rays > 0);
    let e = Renderer::new(prepared(Tier::Tiny), Knobs { vis_tolerance: -1.0, ..Knobs::default() })
        .render(&at(0.0), &g, &sg, &cam)
        .unwrap_err();
    assert!(e.to_string().contains("`knobs.vis_tolerance` must be"), "{e}");
}

#[test]
fn frustum_culling_leaves_out_unseen_primitives_and_changes_nothing_seen() {
    let scene = default_scene("open");
    let s = subject();
    let mut cam = camera_preset("front", &s, &scene, 64, 64).unwrap();
    // 70% of the way in: fingers and wrist leave the image.
    let fwd = -cam.world_from_cam.matrix3.z_axis;
    cam.world_from_cam.translation += fwd * (0.7 * cam.view_depth(Vec3A::ZERO));
    let env = procedural::from_name("studio").unwrap();
    let (g, sg) = grid(&env, 0.0, 2);
    let mut on = Renderer::new(prepared(Tier::Tiny), Knobs::default());
    on.render(&scene, &g, &sg, &cam).unwrap();
    let mut off = Renderer::new(prepared(Tier::Tiny), Knobs { cull: false, ..Knobs::default() });
    off.render(&scene, &g, &sg, &cam).unwrap();
    assert_eq!(off.culled(), 0);
    let total = prepared(Tier::Tiny).hands[0].layout.slots.len();
    assert!(on.culled() > total / 10 && on.culled() < total, "culled {} of {total}", on.culled());
    let covered = on.image.rgba.iter().filter(|p| p[3] > 0.5).count();
    assert!(covered > 64 * 64 / 3, "the close-up must fill the view, covers {covered}");
    for (i, (a, b)) in on.image.rgba.iter().zip(&off.image.rgba).enumerate() {
        for c in 0..4 {
            assert!((a[c] - b[c]).abs() <= 1e-5 * b[c].abs().max(1e-3), "pixel {i}: {a:?} vs {b:?}");
        }
    }
    // The whole hand in view: nothing is culled.
    let full = camera_preset("front", &s, &scene, 64, 64).unwrap();
    on.render(&scene, &g, &sg, &full).unwrap();
    assert_eq!(on.culled(), 0);
    // Looking away: everything is culled and the frame is empty.
    let away = Camera::look_at(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.0, 0.0, 1.0), Vec3::Y, 30.0, 64, 64).unwrap();
    on.render(&scene, &g, &sg, &away).unwrap();
    assert_eq!(on.culled(), total);
    assert!(on.image.rgba.iter().all(|p| p[3] == 0.0));
}
