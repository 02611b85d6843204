#![allow(clippy::needless_range_loop)]
//! The light stage's reference renderer: furnace, inverse-square falloff, linearity in the
//! lights, envmap = sum of its grid cells as directional lights, convergence, determinism.

use crate::common::*;
use glam::Vec3;
use relit::camera::Camera;
use relit::capture::reference::{EnvSampler, Light, RefScene, Renderer, Settings};
use relit::envmap::{Envmap, LightGrid};
use relit::math::Side;
use relit::mvp::march::Image;
use relit::subject::pose::Pose;
use std::sync::Arc;

fn scene(preset: &str) -> RefScene {
    let s = subject();
    RefScene::new(&[(Arc::new(s.hands[0].clone()), Pose::preset(preset, Side::Right).unwrap())])
}

/// Looking down at the back of the hand (rest pose: back of the hand is +Y).
fn top_camera(res: u32) -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.45, -0.08), Vec3::new(0.0, 0.0, -0.08), Vec3::NEG_Z, 28.0, res, res).unwrap()
}

fn render(sc: &RefScene, lights: &[Light], cam: &Camera, settings: Settings) -> Image {
    let mut img = Image::default();
    Renderer { scene: sc, lights, settings }.render(cam, &mut img);
    img
}

#[test]
fn white_furnace() {
    // Albedo 1, no specular or translucency, uniform radiance 1, enough bounces: every
    // surface point reflects exactly what it receives, radiance 1.
    let sc = scene("open");
    let env = Arc::new(EnvSampler::new(Envmap::new(64, 32, [1.0; 3])));
    let settings = Settings {
        spp: 96,
        bounces: 6,
        specular: false,
        translucency: false,
        albedo_override: Some(1.0),
        ..Settings::default()
    };
    let img = render(&sc, &[Light::Env(env)], &top_camera(32), settings);
    let mut vals: Vec<f32> = img.rgba.iter().filter(|p| p[3] > 0.999).map(|p| p[0] / p[3]).collect();
    assert!(vals.len() > 100, "{} covered pixels", vals.len());
    vals.sort_by(f32::total_cmp);
    let median = vals[vals.len() / 2];
    assert!((median - 1.0).abs() < 0.02, "median radiance {median}");
    let within = vals.iter().filter(|v| (**v - 1.0).abs() < 0.1).count() as f32 / vals.len() as f32;
    assert!(within > 0.9, "only {:.0}% of pixels within 10% of 1", within * 100.0);
}

#[test]
fn point_light_falls_off_as_inverse_square() {
    let sc = scene("open");
    let cam = top_camera(24);
    let settings = Settings { spp: 4, bounces: 0, specular: false, translucency: false, ..Settings::default() };
    let at = |d: f32| {
        let img =
            render(&sc, &[Light::Point { position: Vec3::new(0.0, d, -0.05), intensity: [1.0; 3] }], &cam, settings);
        // The pixel at the centre of the back of the palm.
        let p = img.rgba[12 * 24 + 12];
        assert!(p[3] > 0.99);
        p[0]
    };
    let (a, b) = (at(0.5), at(1.0));
    // Irradiance ∝ 1/d² measured from the light to the surface (~1.3 cm above the origin).
    let y = 0.013f32;
    let expect = ((1.0 - y) / (0.5 - y)).powi(2);
    assert!((a / b / expect - 1.0).abs() < 0.03, "ratio {} vs {expect}", a / b);
}

#[test]
fn rendering_is_linear_in_the_lights() {
    let sc = scene("relaxed");
    let cam = top_camera(20);
    let a = vec![Light::Point { position: Vec3::new(0.3, 0.5, 0.2), intensity: [2.0, 1.0, 0.5] }];
    let env = relit::envmap::procedural::from_name("random:seed=3").unwrap();
    let b = vec![
        Light::Env(Arc::new(EnvSampler::new(env))),
        Light::Directional { towards: Vec3::new(-0.3, 1.0, 0.1), irradiance: [0.5; 3] },
    ];
    let s = Settings { spp: 4, bounces: 1, ..Settings::default() };
    let ia = render(&sc, &a, &cam, s);
    let ib = render(&sc, &b, &cam, s);
    let ab: Vec<Light> = a.iter().chain(&b).cloned().collect();
    let iab = render(&sc, &ab, &cam, s);
    for i in 0..iab.rgba.len() {
        for c in 0..3 {
            let sum = ia.rgba[i][c] + ib.rgba[i][c];
            assert!((iab.rgba[i][c] - sum).abs() <= 1e-4 * sum.abs() + 1e-6, "pixel {i}: {} vs {sum}", iab.rgba[i][c]);
        }
    }
}

#[test]
fn envmap_render_equals_its_grid_cells_as_directional_lights() {
    let sc = scene("relaxed");
    let cam = top_camera(16);
    // A smooth environment, held constant over each 8×16 cell, so the two renders light
    // the scene the same way up to the cells' angular size.
    let src = relit::envmap::procedural::from_name("random:seed=11").unwrap();
    let g = LightGrid::from_envmap(&src, 8, 16, 0.0, 1);
    let mut cells = Envmap::new(64, 32, [0.0; 3]);
    for r in 0..32 {
        for c in 0..64 {
            cells.data[r * 64 + c] = g.radiance[(r / 4) * 16 + c / 4];
        }
    }
    let s = Settings { spp: 64, bounces: 1, env_samples: 4, ..Settings::default() };
    let ie = render(&sc, &[Light::Env(Arc::new(EnvSampler::new(cells)))], &cam, s);
    let dirs: Vec<Light> = (0..g.len())
        .map(|m| Light::Directional {
            towards: g.dirs[m].into(),
            irradiance: g.radiance[m].map(|e| e * g.solid_angle[m]),
        })
        .collect();
    let id = render(&sc, &dirs, &cam, Settings { spp: 16, ..s });
    let (mut se, mut sd, mut n) = (0.0f64, 0.0f64, 0);
    for i in 0..ie.rgba.len() {
        if ie.rgba[i][3] > 0.99 {
            for c in 0..3 {
                se += ie.rgba[i][c] as f64;
                sd += id.rgba[i][c] as f64;
            }
            n += 1;
        }
    }
    assert!(n > 30);
    let rel = (se - sd).abs() / sd;
    assert!(rel < 0.03, "mean radiance differs by {:.2}% ({se} vs {sd})", rel * 100.0);
}

#[test]
fn error_falls_as_one_over_sqrt_spp_and_seeds_reproduce() {
    let sc = scene("relaxed");
    let cam = top_camera(12);
    let env = Arc::new(EnvSampler::new(relit::envmap::procedural::from_name("sky").unwrap()));
    let lights = [Light::Env(env)];
    let reference = render(&sc, &lights, &cam, Settings { spp: 1024, seed: 99, ..Settings::default() });
    let rmse = |spp: u32, seed: u64| {
        let img = render(&sc, &lights, &cam, Settings { spp, seed, ..Settings::default() });
        let (mut e, mut n) = (0.0f64, 0);
        for (a, b) in img.rgba.iter().zip(&reference.rgba) {
            for c in 0..3 {
                e += ((a[c] - b[c]) as f64).powi(2);
                n += 1;
            }
        }
        (e / n as f64).sqrt()
    };
    let (e4, e64) = ((rmse(4, 1) + rmse(4, 2)) / 2.0, (rmse(64, 1) + rmse(64, 2)) / 2.0);
    let ratio = e4 / e64;
    // 16× the samples: 4× less error for an unbiased estimator (edge pixels add a little).
    assert!((2.8..5.5).contains(&ratio), "rmse(4 spp) / rmse(64 spp) = {ratio}");
    let a = render(&sc, &lights, &cam, Settings { spp: 4, seed: 5, ..Settings::default() });
    let b = render(&sc, &lights, &cam, Settings { spp: 4, seed: 5, ..Settings::default() });
    assert_eq!(a, b, "same seed, same image");
}

#[test]
fn backlit_fingers_glow_red() {
    let sc = scene("open");
    // Camera looks at the palm side from below; a light behind (above) the hand.
    let cam =
        Camera::look_at(Vec3::new(0.0, -0.45, -0.1), Vec3::new(0.0, 0.0, -0.1), Vec3::NEG_Z, 40.0, 32, 32).unwrap();
    let light = [Light::Point { position: Vec3::new(0.0, 0.6, -0.12), intensity: [50.0; 3] }];
    let s = Settings { spp: 8, bounces: 0, specular: false, ..Settings::default() };
    let lit = render(&sc, &light, &cam, s);
    let dark = render(&sc, &light, &cam, Settings { translucency: false, ..s });
    // What translucency adds is light through the fingers: red.
    let (mut r, mut g, mut n) = (0.0, 0.0, 0);
    for (a, b) in lit.rgba.iter().zip(&dark.rgba) {
        if a[3] > 0.99 {
            r += a[0] - b[0];
            g += a[1] - b[1];
            n += 1;
        }
    }
    assert!(n > 50 && r > 0.0, "{n} {r}");
    assert!(r > 5.0 * g, "transmitted light should be red: r {r} g {g}");
}

/// A sky with a one-texel sun of 5e4 (an HDRI's), low behind the hands as the camera sees
/// them: backlit rims, where grazing GGX peaks live.
fn backlit_sun() -> Arc<EnvSampler> {
    let mut env = Envmap::new(512, 256, [1.0; 3]);
    for p in &mut env.data[128 * 512..] {
        *p = [0.2; 3];
    }
    env.data[120 * 512 + 256] = [5e4, 4.5e4, 4e4];
    Arc::new(EnvSampler::new(env))
}

fn two_hands_three_quarter(size: u32) -> (RefScene, Camera) {
    let s = subject();
    let hands: Vec<(Side, Pose)> = [Side::Right, Side::Left]
        .iter()
        .map(|&sd| (sd, Pose::sample(&mut relit::math::Rng::new(70 + sd as u64), &s.hand(sd).unwrap().skeleton)))
        .collect();
    let scene = relit::frame::scene::arrange(&s, &hands, 0.0);
    let cam = relit::frame::scene::camera_preset("three-quarter", &s, &scene, size, size).unwrap();
    let rh: Vec<_> = scene.iter().map(|h| (Arc::new(s.hand(h.side).unwrap().clone()), h.pose.clone())).collect();
    (RefScene::new(&rh), cam)
}

/// (brightest hand pixel, 99th-percentile hand pixel) by mean of RGB.
fn peak_and_p99(img: &Image) -> (f32, f32) {
    let mut lum: Vec<f32> = img.rgba.iter().filter(|p| p[3] > 0.5).map(|p| (p[0] + p[1] + p[2]) / 3.0).collect();
    assert!(lum.len() > 500, "{} hand pixels", lum.len());
    lum.sort_by(f32::total_cmp);
    (*lum.last().unwrap(), lum[lum.len() * 99 / 100])
}

/// The firefly the specular cap removes: at 64 spp, uncapped, one sample in thousands lands
/// on a grazing GGX peak and one pixel comes out 24× the 99th percentile (seeded, so the
/// same pixel every run); capped, the brightest pixel stays within 5× and the mean moves by
/// under 5 %.
#[test]
fn the_specular_cap_removes_grazing_fireflies() {
    let (sc, cam) = two_hands_three_quarter(128);
    let lights = [Light::Env(backlit_sun())];
    let s = Settings { spp: 64, ..Settings::default() };
    let raw = render(&sc, &lights, &cam, Settings { specular_cap: None, ..s });
    let capped = render(&sc, &lights, &cam, s);
    let (peak_raw, p99_raw) = peak_and_p99(&raw);
    let (peak, p99) = peak_and_p99(&capped);
    assert!(peak_raw > 10.0 * p99_raw, "uncapped: peak {peak_raw} vs p99 {p99_raw} (the firefly is gone?)");
    assert!(peak < 5.0 * p99, "capped: peak {peak} vs p99 {p99}");
    let mean = |img: &Image| img.rgba.iter().map(|p| (p[0] + p[1] + p[2]) as f64).sum::<f64>();
    let (a, b) = (mean(&raw), mean(&capped));
    assert!(b <= a && (a - b) < 0.05 * a, "the cap removes {:.2}% of the light", (a - b) / a * 100.0);
}

/// Ground truth converges: the pixels inside two hands under a sky with a sun (full coverage
/// at 1024 spp, so jittered coverage adds no noise) at 64 spp against 1024 spp. Measured:
/// worst 0.23 and RMSE 0.052 of the 1024-spp 99th percentile. A firefly would put the worst
/// pixel beyond 1; the RMSE is the noise floor 64-spp ground truth adds to every MSE against
/// it (0.052² ≈ 2.7 × 10⁻³ on Table 2's scale).
#[test]
fn ground_truth_at_64_spp_converges_to_1024() {
    let (sc, cam) = two_hands_three_quarter(32);
    let env = relit::envmap::procedural::from_name("sky:elev=25,azim=170").unwrap();
    let lights = [Light::Env(Arc::new(EnvSampler::new(env)))];
    let reference = render(&sc, &lights, &cam, Settings { spp: 1024, seed: 77, ..Settings::default() });
    let img = render(&sc, &lights, &cam, Settings { spp: 64, seed: 3, ..Settings::default() });
    let mut lum: Vec<f32> = reference.rgba.iter().filter(|p| p[3] > 0.5).map(|p| (p[0] + p[1] + p[2]) / 3.0).collect();
    assert!(lum.len() > 40, "{} hand pixels", lum.len());
    lum.sort_by(f32::total_cmp);
    let p99 = lum[lum.len() * 99 / 100];
    let (mut worst, mut se, mut n) = (0.0f32, 0.0f64, 0usize);
    for (a, b) in img.rgba.iter().zip(&reference.rgba) {
        if b[3] > 0.999 {
            for c in 0..3 {
                let d = (a[c] - b[c]).abs();
                worst = worst.max(d);
                se += (d as f64).powi(2);
                n += 1;
            }
        }
    }
    let rmse = (se / n as f64).sqrt() as f32;
    eprintln!("64 vs 1024 spp: worst {:.3} and RMSE {:.4} of the p99 {p99:.3}", worst / p99, rmse / p99);
    assert!(n > 120, "{} interior values", n);
    assert!(worst < 0.35 * p99, "worst pixel off by {worst} (p99 {p99})");
    assert!(rmse < 0.07 * p99, "rmse {rmse} (p99 {p99})");
}
