//! The networks: the linear march and its transpose, weights files, scale equivariance,
//! mirror invariance, light budgets, and a short teacher/student training run that learns.

use crate::common::*;
use glam::{Quat, Vec3, Vec3A};
use relit::capture::format::{Capture, RenderParams};
use relit::capture::rig::RigSpec;
use relit::capture::synth::{olat_manifest, synth, OlatSpec, SynthOptions};
use relit::envmap::{procedural, LightGrid};
use relit::frame::{fill_march_scene, MarchBuffers, SceneHand};
use relit::math::{Rng, Side};
use relit::mvp::march::{march, MarchParams};
use relit::nn::geom::{FrameGeom, Geoms, LinearView};
use relit::nn::inputs::{joint_input, upsample, upsample_adjoint, Light, JOINT_IN};
use relit::nn::net::Net;
use relit::nn::student::{inputs, Student, Variant};
use relit::nn::teacher::budget_cells;
use relit::nn::train::{LossSpace, Targets};
use relit::nn::{teacher, weights};
use relit::subject::mesh::Posed;
use relit::subject::pose::{Pose, Root};
use relit::subject::Tier;

fn dev() -> burn::tensor::Device {
    burn::tensor::Device::default()
}

fn two_hands() -> Vec<SceneHand> {
    relit::frame::scene::arrange(
        &subject(),
        &[
            (Side::Right, Pose::preset("relaxed", Side::Right).unwrap()),
            (Side::Left, Pose::preset("point", Side::Left).unwrap()),
        ],
        0.0,
    )
}

fn random_colours(n: usize, seed: u64) -> Vec<[f32; 3]> {
    let mut rng = Rng::new(seed);
    (0..n).map(|_| [rng.f32(), rng.f32(), rng.f32()]).collect()
}

#[test]
fn linear_view_is_the_march_and_its_adjoint_is_its_transpose() {
    let p = prepared(Tier::Lite);
    let geoms = Geoms::new(&p);
    let scene = two_hands();
    let fg = FrameGeom::new(&p, &geoms, &scene).unwrap();
    let cam = relit::frame::scene::camera_preset("front", &subject(), &scene, 48, 48).unwrap();
    let lv = LinearView::build(&fg, &p, &cam, 0.5);
    let n = p.spec.uv_res * p.spec.uv_res;
    let colour = random_colours(2 * n, 7);
    let mut img = Vec::new();
    lv.apply(&colour, &mut img);
    // The ordinary march with the same colours.
    let mut buf = MarchBuffers::default();
    let posed: Vec<&Posed> = fg.posed.iter().collect();
    let cols: Vec<Option<&[[f32; 3]]>> = vec![Some(&colour[..n]), Some(&colour[n..])];
    let voxel = fill_march_scene(&p, &fg.hands, &posed, &cols, &[], &mut buf);
    let mut out = relit::mvp::march::Image::default();
    march(&buf.scene, &cam, &MarchParams { step: 0.5 * voxel, t_min: 1e-3 }, &mut out);
    let mut covered = 0;
    for (k, px) in out.rgba.iter().enumerate() {
        for c in 0..3 {
            assert!(
                (img[k][c] - px[c]).abs() <= 1e-4 * (1.0 + px[c].abs()),
                "pixel {k} ch {c}: {} vs {}",
                img[k][c],
                px[c]
            );
        }
        assert!((lv.alpha[k] - px[3]).abs() < 1e-5);
        covered += (px[3] > 0.5) as usize;
    }
    assert!(covered > 100, "the hands cover {covered} pixels");
    // <W c, g> = <c, Wᵀ g> for random g.
    let g = random_colours(48 * 48, 9);
    let mut wt = vec![[0.0f32; 3]; 2 * n];
    lv.adjoint(&g, &mut wt);
    let lhs: f64 = img.iter().zip(&g).map(|(a, b)| (0..3).map(|c| (a[c] * b[c]) as f64).sum::<f64>()).sum();
    let rhs: f64 = colour.iter().zip(&wt).map(|(a, b)| (0..3).map(|c| (a[c] * b[c]) as f64).sum::<f64>()).sum();
    assert!((lhs - rhs).abs() < 1e-4 * lhs.abs(), "{lhs} vs {rhs}");
}

#[test]
fn upsampling_adjoint_is_its_transpose() {
    let (res, stride) = (32, 2);
    let low = random_colours(16 * 16, 1);
    let mut full = vec![[0.0; 3]; res * res];
    upsample(&low, res, stride, &mut full);
    // Constant maps stay constant.
    let mut ones = vec![[0.0; 3]; res * res];
    upsample(&vec![[1.0; 3]; 256], res, stride, &mut ones);
    assert!(ones.iter().flatten().all(|v| (v - 1.0).abs() < 1e-6));
    let g = random_colours(res * res, 2);
    let mut back = vec![[0.0; 3]; 256];
    upsample_adjoint(&g, res, stride, &mut back);
    let dot = |a: &[[f32; 3]], b: &[[f32; 3]]| {
        a.iter().zip(b).map(|(x, y)| (0..3).map(|c| (x[c] * y[c]) as f64).sum::<f64>()).sum::<f64>()
    };
    assert!((dot(&full, &g) - dot(&low, &back)).abs() < 1e-3);
}

#[test]
fn weights_round_trip_and_refuse_mismatches_by_name() {
    let spec = teacher::spec(32);
    let net = Net::new(&spec, &dev());
    let bytes = weights::to_bytes(&spec, &net);
    let (back_spec, back) = weights::from_bytes(&bytes, "t.safetensors", &dev()).unwrap();
    assert_eq!(back_spec, spec);
    let a = weights::named_params(&net);
    let b = weights::named_params(&back);
    assert_eq!(a.len(), b.len());
    assert!(
        a.iter().any(|(n, _, _)| n == "unet.enc.0.a.weight"),
        "names mirror the module tree: {:?}",
        a.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((&x.0, &x.1, &x.2), (&y.0, &y.1, &y.2));
    }
    // A file for another architecture: the first mismatching tensor is named with both shapes.
    let mut other = spec.clone();
    other.widths[0] = 8;
    let wrong = weights::to_bytes(&other, &Net::new(&other, &dev()));
    let tampered = {
        // Same tensors, but the metadata claims the original spec.
        let st = safetensors::SafeTensors::deserialize(&wrong).unwrap();
        let views: Vec<(String, safetensors::tensor::TensorView)> = st.tensors();
        let mut meta = std::collections::HashMap::new();
        meta.insert("spec".to_string(), serde_json::to_string(&spec).unwrap());
        safetensors::serialize(views, Some(meta)).unwrap()
    };
    let e = weights::from_bytes(&tampered, "bad.safetensors", &dev()).unwrap_err().to_string();
    assert!(e.contains("bad.safetensors") && e.contains("has shape") && e.contains("unet.enc.0"), "{e}");
    // Missing tensor.
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let views: Vec<_> = st.tensors().into_iter().filter(|(n, _)| n != "unet.head.weight").collect();
    let mut meta = std::collections::HashMap::new();
    meta.insert("spec".to_string(), serde_json::to_string(&spec).unwrap());
    let missing = safetensors::serialize(views, Some(meta)).unwrap();
    let e = weights::from_bytes(&missing, "m.safetensors", &dev()).unwrap_err().to_string();
    assert!(e.contains("unet.head.weight") && e.contains("missing"), "{e}");
    // No spec, or garbage.
    let e = weights::from_bytes(b"not a file", "g.safetensors", &dev()).unwrap_err().to_string();
    assert!(e.contains("g.safetensors"), "{e}");
}

#[test]
fn left_hands_in_the_mirror_get_the_right_hands_inputs() {
    let p = prepared(Tier::Lite);
    let geoms = Geoms::new(&p);
    let pose_r = Pose::preset("pinch", Side::Right).unwrap();
    let angles = pose_r.angles(Side::Right);
    let mut pose_l = Pose::from_angles(Side::Left, &angles);
    let rot = Quat::from_rotation_y(0.4) * Quat::from_rotation_x(-0.2);
    let m = glam::Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0));
    let mut pr = pose_r.clone();
    pr.root = Root { rotation: rot, translation: Vec3::new(0.05, 0.0, 0.0) };
    // The mirror image (x → −x) of the right hand's root transform.
    let mr = Quat::from_mat3(&(m * glam::Mat3::from_quat(rot) * m));
    pose_l.root = Root { rotation: mr, translation: Vec3::new(-0.05, 0.0, 0.0) };
    let fr = FrameGeom::new(&p, &geoms, &[SceneHand { side: Side::Right, pose: pr }]).unwrap();
    let fl = FrameGeom::new(&p, &geoms, &[SceneHand { side: Side::Left, pose: pose_l }]).unwrap();
    let n = p.spec.uv_res * p.spec.uv_res;
    for i in 0..JOINT_IN * n {
        assert!((fr.joint[0][i] - fl.joint[0][i]).abs() < 1e-4, "joint input {i}");
    }
    // Local directions of mirrored lights and eyes agree.
    let light_r =
        Light::Directional { direction: Vec3A::new(0.3, 0.8, 0.5).normalize(), irradiance: [1.0; 3], parts: None };
    let light_l =
        Light::Directional { direction: Vec3A::new(-0.3, 0.8, 0.5).normalize(), irradiance: [1.0; 3], parts: None };
    let (r, stride) = (p.spec.uv_res / 2, 2);
    let mut xr = vec![0.0; 7 * r * r];
    let mut xl = vec![0.0; 7 * r * r];
    let mut irr = vec![[0.0; 3]; r * r];
    let eye_r = Vec3A::new(0.2, 0.1, 0.6);
    let eye_l = Vec3A::new(-0.2, 0.1, 0.6);
    relit::nn::inputs::light_input(
        &fr.frames[0],
        p.spec.uv_res,
        stride,
        &light_r,
        eye_r,
        &fr.march.scene,
        fr.voxel,
        &mut xr,
        &mut irr,
    );
    relit::nn::inputs::light_input(
        &fl.frames[0],
        p.spec.uv_res,
        stride,
        &light_l,
        eye_l,
        &fl.march.scene,
        fl.voxel,
        &mut xl,
        &mut irr,
    );
    let mut worst = 0.0f32;
    for i in 0..6 * r * r {
        worst = worst.max((xr[i] - xl[i]).abs());
    }
    assert!(worst < 1e-3, "direction inputs differ by {worst}");
    let differing = (6 * r * r..7 * r * r).filter(|&i| (xr[i] - xl[i]).abs() > 0.05).count();
    assert!(differing * 100 < r * r, "{differing} shadow texels differ");
}

#[test]
fn light_budget_keeps_the_brightest_cells() {
    let env = procedural::from_name("sky").unwrap();
    let g = LightGrid::from_envmap(&env, 16, 32, 0.0, 1);
    let (all, kept) = budget_cells(&g, 1.0);
    assert_eq!(all.len(), 512);
    assert!((kept - 1.0).abs() < 1e-5);
    let mut last = 0;
    for share in [0.5, 0.8, 0.9, 0.95, 0.99] {
        let (cells, kept) = budget_cells(&g, share);
        assert!(kept >= share - 1e-4 && cells.len() >= last, "share {share}: kept {kept}, {} cells", cells.len());
        last = cells.len();
    }
    assert!(budget_cells(&g, 0.5).0.len() < 64, "the sun carries most of the sky's energy");
}

/// A tiny capture: 20 grouped/full frames from 3 cameras at 24².
fn tiny_capture() -> (std::path::PathBuf, Capture) {
    let dir = std::env::temp_dir().join(format!("relit-nn-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let spec = OlatSpec {
        rig: RigSpec { lights: 60, cameras: 3, width: 24, height: 24, ..RigSpec::default() },
        sides: vec![Side::Right],
        segments: 5,
        frames_per_segment: 3,
        group_size: 5,
        render: RenderParams { spp: 4, bounces: 1, seed: 5, light_samples: 4 },
        seed: 3,
    };
    let s = subject();
    let m = olat_manifest(&s, &spec);
    synth(&dir, &m, &s, SynthOptions::default()).unwrap();
    let cap = Capture::open(&dir).unwrap();
    (dir, cap)
}

#[test]
fn teacher_and_student_learn_and_are_scale_equivariant() {
    let p = prepared(Tier::Tiny);
    let (dir, cap) = tiny_capture();
    let opts = relit::nn::train::TrainOptions {
        steps: 60,
        lr: 3e-3,
        seed: 1,
        out: dir.join("models"),
        name: "teacher".into(),
        checkpoint_every: 30,
        progress: false,
        stop_at: None,
        sample_cap: None,
        init: None,
    };
    // From scratch (no physics base) the net itself must learn fast; the run mechanics below
    // (resume, slices) are checked on this teacher.
    let scratch = relit::nn::net::NetSpec { physics_base: false, ..teacher::spec(p.spec.uv_res) };
    let t = relit::nn::train::train_teacher(&p, &cap, scratch.clone(), &opts, &dev()).unwrap();
    let text = std::fs::read_to_string(opts.path(".loss.csv")).unwrap();
    let loss: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(loss.len(), 60);
    let early: f64 = loss[..10].iter().sum::<f64>() / 10.0;
    let late: f64 = loss[50..].iter().sum::<f64>() / 10.0;
    assert!(late < 0.7 * early, "teacher loss {early:.3e} → {late:.3e}");
    assert!(opts.path(".loss.png").exists() && opts.path(".safetensors").exists());
    // With the physics base (the shipped teacher's spec) it starts at physics, far lower, and
    // still improves on it.
    let based = relit::nn::train::TrainOptions { name: "teacher_base".into(), ..opts.clone() };
    relit::nn::train::train_teacher(&p, &cap, teacher::spec(p.spec.uv_res), &based, &dev()).unwrap();
    let text = std::fs::read_to_string(based.path(".loss.csv")).unwrap();
    let lb: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    let (eb, lt) = (lb[..10].iter().sum::<f64>() / 10.0, lb[50..].iter().sum::<f64>() / 10.0);
    assert!(eb < early, "the physics base starts lower than a random net: {eb:.3e} vs {early:.3e}");
    assert!(lt < 0.95 * eb, "the physics-base teacher improves on physics: {eb:.3e} → {lt:.3e}");
    // Resuming a finished run does nothing and gives the same weights.
    let again = relit::nn::train::train_teacher(&p, &cap, scratch.clone(), &opts, &dev()).unwrap();
    assert_eq!(weights::named_params(&again.net)[0].2, weights::named_params(&t.net)[0].2);
    // A run in slices (stopped at step 25, then resumed) ends where the straight run did:
    // the checkpoint carries Adam's moments. Without them (the .adam file removed) it does not.
    let spec = || scratch.clone();
    let worst = |a: &relit::nn::teacher::Teacher| {
        let (x, y) = (weights::named_params(&a.net), weights::named_params(&t.net));
        x.iter().zip(&y).flat_map(|(a, b)| a.2.iter().zip(&b.2)).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()))
    };
    let mut diffs = Vec::new();
    for keep_adam in [true, false] {
        let o =
            relit::nn::train::TrainOptions { name: format!("sliced_{keep_adam}"), stop_at: Some(25), ..opts.clone() };
        relit::nn::train::train_teacher(&p, &cap, spec(), &o, &dev()).unwrap();
        assert!(!o.path(".safetensors").exists(), "a stopped run leaves only its checkpoint");
        assert_eq!(std::fs::read_to_string(o.path(".ckpt.step")).unwrap(), "25");
        if !keep_adam {
            std::fs::remove_file(o.path(".ckpt.adam")).unwrap();
        }
        let o = relit::nn::train::TrainOptions { stop_at: None, ..o };
        let done = relit::nn::train::train_teacher(&p, &cap, spec(), &o, &dev()).unwrap();
        assert!(o.path(".safetensors").exists());
        let text = std::fs::read_to_string(o.path(".loss.csv")).unwrap();
        assert_eq!(text.lines().count(), 61, "one loss per step across the slices");
        diffs.push(worst(&done));
    }
    let scale = weights::named_params(&t.net).iter().flat_map(|p| p.2.iter()).fold(0.0f32, |m, v| m.max(v.abs()));
    eprintln!("sliced vs straight: with Adam {:.3e}, without {:.3e} (weights up to {scale:.3})", diffs[0], diffs[1]);
    assert!(diffs[0] <= 1e-5 * scale, "resumed with Adam: {} off the straight run", diffs[0]);
    assert!(diffs[1] > 100.0 * diffs[0].max(1e-7 * scale), "restarting Adam changes the run: {diffs:?}");
    // Teacher: linear in light intensity (Eq. 2).
    let geoms = Geoms::new(&p);
    let fg = FrameGeom::new(&p, &geoms, &cap.frame_hands(0)).unwrap();
    let eye = Vec3A::new(0.0, 0.1, 0.6);
    let light = |k: f32| Light::Directional {
        direction: Vec3A::new(0.2, 0.9, 0.3).normalize(),
        irradiance: [k, 0.5 * k, 0.25 * k],
        parts: None,
    };
    let mut base = Vec::new();
    t.colour(&fg, 0, &[light(1.0)], eye, &mut base);
    assert!(base.iter().flatten().any(|v| *v > 0.0));
    for k in [1e-4f32, 1e5] {
        let mut c = Vec::new();
        t.colour(&fg, 0, &[light(k)], eye, &mut c);
        for (a, b) in c.iter().flatten().zip(base.iter().flatten()) {
            assert!((a - k * b).abs() <= 1e-5 * (k * b).abs() + 1e-30, "k={k}: {a} vs {}", k * b);
        }
    }
    // The teacher renders through the CPU inference program; burn (its training path) gives
    // the same colours under several lights.
    assert!(t.fast.is_some(), "the teacher compiles to the inference program");
    let on_burn = relit::nn::teacher::Teacher {
        spec: t.spec.clone(),
        net: t.net.clone(),
        dev: t.dev.clone(),
        batch: 2,
        fast: None,
    };
    let three = [
        light(1.0),
        light(0.3),
        Light::Directional {
            direction: Vec3A::new(-0.5, 0.2, 0.8).normalize(),
            irradiance: [0.2, 0.9, 0.4],
            parts: None,
        },
    ];
    let (mut fast_c, mut burn_c) = (Vec::new(), Vec::new());
    t.colour(&fg, 0, &three, eye, &mut fast_c);
    on_burn.colour(&fg, 0, &three, eye, &mut burn_c);
    let peak = burn_c.iter().flatten().fold(0.0f32, |m, v| m.max(*v));
    assert!(peak > 0.0 && fast_c.len() == burn_c.len());
    let worst = fast_c.iter().flatten().zip(burn_c.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    // f32 sums in another order through the teacher's 13 layers, then three lights.
    assert!(worst <= 1e-4 * peak, "fast teacher colours vs burn: {worst} (peak {peak})");
    // Students: a short run on teacher renders, then scale equivariance from 1e-4 to 1e5.
    let data = relit::nn::train::student_data(
        &p,
        &cap,
        Some(&t),
        &relit::nn::train::DataOptions {
            samples: 3,
            heldout: 0,
            envmaps: 2,
            share: 0.9,
            pair_every: 2,
            seed: 1,
            progress: false,
            targets: Targets::Teacher,
            cache: None,
            sharp: 0,
        },
    )
    .unwrap();
    // Sample 1 is a two-hand scene: the drawn right hand beside a mirrored left, one
    // training sample per hand, each with the teacher's (finite, lit) colours.
    assert_eq!(data.samples.len(), 4);
    let pair: Vec<_> = data.samples.iter().filter(|s| s.frame >= relit::nn::train::PAIR_KEY).collect();
    assert_eq!(pair.len(), 2);
    let (fg, hands) = &data.frames[&pair[0].frame];
    assert_eq!(fg.hands.len(), 2);
    assert_eq!(hands.iter().map(|h| h.side).collect::<Vec<_>>(), [Side::Right, Side::Left]);
    assert!(hands[1].pose.root.translation.x > hands[0].pose.root.translation.x, "left hand on +x");
    for s in &pair {
        assert!(s.target.iter().flatten().all(|v| v.is_finite()) && s.target.iter().any(|c| c[0] > 0.0));
    }
    // The teacher's renders cache to disk under a key: a second run reads the same targets,
    // a different key or a damaged file renders again.
    let cache = std::env::temp_dir().join(format!("relit-student-data-{}.bin", std::process::id()));
    let _ = std::fs::remove_file(&cache);
    let with = |key: &str| relit::nn::train::DataOptions {
        samples: 3,
        heldout: 0,
        envmaps: 2,
        share: 0.9,
        pair_every: 2,
        seed: 1,
        progress: false,
        targets: Targets::Teacher,
        cache: Some((cache.clone(), key.into())),
        sharp: 0,
    };
    let first = relit::nn::train::student_data(&p, &cap, Some(&t), &with("a")).unwrap();
    let bytes = std::fs::read(&cache).unwrap();
    let again = relit::nn::train::student_data(&p, &cap, Some(&t), &with("a")).unwrap();
    for (x, y) in first.samples.iter().zip(&again.samples).chain(first.samples.iter().zip(&data.samples)) {
        assert_eq!(x.target, y.target);
    }
    assert_eq!(std::fs::read(&cache).unwrap(), bytes, "a hit does not rewrite the cache");
    std::fs::write(&cache, &bytes[..bytes.len() - 5]).unwrap(); // truncated: ignored, rewritten
    relit::nn::train::student_data(&p, &cap, Some(&t), &with("a")).unwrap();
    assert_eq!(std::fs::read(&cache).unwrap(), bytes);
    relit::nn::train::student_data(&p, &cap, Some(&t), &with("b")).unwrap();
    assert_ne!(std::fs::read(&cache).unwrap(), bytes, "another key renders and rewrites");
    // The counts are not part of the key: a run that asks for more samples takes the cached
    // ones as its prefix and renders only the rest. A mark put into the cached first texel
    // shows which were read.
    let _ = std::fs::remove_file(&cache);
    let fewer = relit::nn::train::DataOptions { samples: 2, ..with("c") };
    relit::nn::train::student_data(&p, &cap, Some(&t), &fewer).unwrap();
    let mut marked = std::fs::read(&cache).unwrap();
    let body = marked.iter().position(|&b| b == b'\n').unwrap() + 1;
    marked[body..body + 4].copy_from_slice(&0.5f32.to_le_bytes());
    std::fs::write(&cache, &marked).unwrap();
    let more = relit::nn::train::student_data(&p, &cap, Some(&t), &with("c")).unwrap();
    assert_eq!(more.samples.len(), data.samples.len());
    assert_ne!(more.samples[0].target[0], data.samples[0].target[0], "the first sample came from the cache");
    assert_eq!(more.samples[0].target[1..], data.samples[0].target[1..]);
    for (x, y) in more.samples.iter().zip(&data.samples).skip(1) {
        assert_eq!(x.target, y.target, "cached and rendered samples are the uncached run's");
    }
    let grown = std::fs::read(&cache).unwrap();
    assert!(grown.len() > marked.len(), "the union is written back");
    relit::nn::train::student_data(&p, &cap, Some(&t), &fewer).unwrap();
    assert_eq!(std::fs::read(&cache).unwrap(), grown, "a run inside the cache leaves it as it is");
    let _ = std::fs::remove_file(&cache);
    // #14's check in small: a student trained on a few teacher renders ends below physics on
    // held-out samples (test-split poses under validation envmaps). A fresh student *is*
    // physics (zero head, physics base), so the held-out curve's first point is physics' loss.
    let held = relit::nn::train::student_data(
        &p,
        &cap,
        Some(&t),
        &relit::nn::train::DataOptions { samples: 8, heldout: 3, cache: None, ..with("unused") },
    )
    .unwrap();
    assert_eq!((held.samples.len() - held.heldout, held.heldout), (12, 3), "8 draws, 4 of them two-hand scenes");
    let o = relit::nn::train::TrainOptions {
        steps: 40,
        checkpoint_every: 20,
        name: "student_heldout".into(),
        ..opts.clone()
    };
    relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Texel, &o, &dev()).unwrap();
    let text = std::fs::read_to_string(o.path(".heldout.csv")).unwrap();
    let h: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(h.len(), 3, "{text}");
    eprintln!("student held-out loss: physics {:.4e} → {:.4e} → {:.4e}", h[0], h[1], h[2]);
    assert!(h[2] < h[0], "held-out: physics {:.4e}, trained {:.4e}", h[0], h[2]);
    // Resumed under another loss, the run goes on from its weights with a held-out curve
    // (and a best point) that starts again at the resumed step, since losses on another
    // scale cannot be compared.
    let on = relit::nn::train::TrainOptions { steps: 50, checkpoint_every: 10, ..o.clone() };
    relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Exposure, &on, &dev()).unwrap();
    let text = std::fs::read_to_string(on.path(".heldout.csv")).unwrap();
    let steps: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(steps, ["40", "50"], "{text}");
    let best = std::fs::read(on.path(".best.safetensors")).unwrap();
    let at: usize = relit::nn::weights::meta_field(&best, "step").unwrap().parse().unwrap();
    assert!(at >= 40, "the best point is from the resumed part, got step {at}");
    let ck = std::fs::read(on.path(".ckpt.safetensors")).unwrap();
    assert_eq!(relit::nn::weights::meta_field(&ck, "loss").as_deref(), Some("exposure"));
    // Resumed on other targets (a teacher that renders differently: another cache key), the
    // held-out curve and best point restart too; resumed on the same targets they go on.
    let mut held = held;
    let tk = relit::nn::train::TrainOptions { steps: 60, name: "student_targets".into(), ..on.clone() };
    for f in [".ckpt.safetensors", ".ckpt.adam", ".ckpt.step", ".loss.csv", ".heldout.csv"] {
        std::fs::copy(on.path(f), tk.path(f)).unwrap();
    }
    let held_steps = |o: &relit::nn::train::TrainOptions| -> Vec<String> {
        let text = std::fs::read_to_string(o.path(".heldout.csv")).unwrap();
        text.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect()
    };
    held.targets = Some("renders-a".into());
    relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Exposure, &tk, &dev()).unwrap();
    assert_eq!(held_steps(&tk), ["50", "60"], "other targets restart the held-out curve");
    let ck = std::fs::read(tk.path(".ckpt.safetensors")).unwrap();
    assert_eq!(relit::nn::weights::meta_field(&ck, "targets").as_deref(), Some("renders-a"));
    let tk2 = relit::nn::train::TrainOptions { steps: 70, ..tk.clone() };
    relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Exposure, &tk2, &dev()).unwrap();
    assert_eq!(held_steps(&tk2), ["50", "60", "70"], "the same targets go on");
    held.targets = None;
    // Sharp lights: a student trained on features with K of them records K in its weights.
    // `init` starts a run from other weights (here the 40-step student, trained without),
    // so the new run's first held-out point is those weights on the new features, not
    // physics; a checkpoint of another K does not resume silently.
    let sharp = relit::nn::train::student_data(
        &p,
        &cap,
        Some(&t),
        &relit::nn::train::DataOptions { samples: 8, heldout: 3, cache: None, sharp: 2, ..with("unused") },
    )
    .unwrap();
    assert_eq!(sharp.sharp, 2);
    for (a, b) in sharp.samples.iter().zip(&held.samples) {
        assert_eq!(a.target, b.target, "the targets do not depend on the features' sharp lights");
    }
    assert!(
        sharp.samples.iter().zip(&held.samples).any(|(a, b)| a.uv_vis != b.uv_vis),
        "two sharp cells change the features"
    );
    let init = relit::nn::train::TrainOptions {
        steps: 10,
        checkpoint_every: 10,
        name: "student_sharp".into(),
        init: Some(o.path(".safetensors")),
        ..o.clone()
    };
    let tuned = relit::nn::train::train_student(&p, &sharp, Variant::Ours, LossSpace::Texel, &init, &dev()).unwrap();
    assert_eq!(tuned.spec.sharp, 2);
    let (spec, _) = relit::nn::weights::load(&init.path(".safetensors"), &dev()).unwrap();
    assert_eq!(spec.sharp, 2, "the weights on disk record the sharp lights");
    let (from_spec, from_net) = relit::nn::weights::load(&o.path(".safetensors"), &dev()).unwrap();
    assert_eq!(from_spec.sharp, 0);
    let from = relit::nn::student::Student {
        variant: Variant::Ours,
        spec: relit::nn::net::NetSpec { sharp: 2, ..from_spec },
        net: from_net,
        dev: dev(),
    };
    let at_init =
        relit::nn::train::heldout_losses(&p, &sharp, &from).unwrap().texel.expect("teacher targets have a texel loss");
    let text = std::fs::read_to_string(init.path(".heldout.csv")).unwrap();
    let h0: f64 = text.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap();
    assert!((h0 - at_init).abs() <= 1e-4 * at_init, "first held-out point {h0:.6e}, the init weights' {at_init:.6e}");
    assert!((h0 - h[0]).abs() > 1e-3 * h[0], "the run started from the init weights, not from physics ({h0:.6e})");
    // Resumed on features without sharp lights, the checkpoint names what differs.
    let on_plain = relit::nn::train::TrainOptions { steps: 20, ..init.clone() };
    let err =
        relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Texel, &on_plain, &dev()).err().unwrap();
    assert_eq!(err.kind(), "checkpoint");
    assert!(err.to_string().contains("2 sharp lights") && err.to_string().contains("computes 0"), "{err}");
    // Weights of another architecture cannot start a student.
    let wrong = relit::nn::train::TrainOptions {
        name: "student_wrong_init".into(),
        init: Some(dir.join("models").join("teacher.safetensors")),
        ..init.clone()
    };
    let err =
        relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Texel, &wrong, &dev()).err().unwrap();
    assert!(err.to_string().contains("architecture"), "{err}");
    // A per-sample cap on the image loss: a cap no sample reaches changes nothing, one
    // every sample exceeds changes the update but not the loss the run reports (the sample's
    // own). It bounds image losses only, and must be a positive number.
    // Each run goes on from the same checkpoint (the run above, at step 50), so the runs
    // start from one set of weights and moments: fresh weights come from the device's
    // global seed, which tests running beside this one also draw from.
    let capped = |name: &str, cap: Option<f64>| {
        let c = relit::nn::train::TrainOptions { steps: 53, name: name.into(), sample_cap: cap, ..o.clone() };
        for f in [".ckpt.safetensors", ".ckpt.adam", ".ckpt.step"] {
            std::fs::copy(on.path(f), c.path(f)).unwrap();
        }
        relit::nn::train::train_student(&p, &held, Variant::Ours, LossSpace::Image, &c, &dev()).unwrap();
        let csv = std::fs::read_to_string(c.path(".loss.csv")).unwrap();
        // The last step's weights (a finished run ships its best held-out point).
        // (The parameters, not the file: its metadata's order is a hash map's.)
        let (_, net) = relit::nn::weights::load(&c.path(".ckpt.safetensors"), &dev()).unwrap();
        (relit::nn::weights::named_params(&net), csv)
    };
    let (free, free_csv) = capped("cap_none", None);
    let (high, high_csv) = capped("cap_high", Some(1e30));
    assert_eq!(free_csv, high_csv, "a cap no sample reaches is no cap");
    assert!(free == high, "a cap no sample reaches is no cap");
    let (low, low_csv) = capped("cap_low", Some(1e-12));
    assert_ne!(low, free, "a cap every sample exceeds reweights them");
    let first = |csv: &str| csv.lines().nth(1).unwrap().to_string();
    assert!(first(&free_csv).starts_with("50,"), "{free_csv}");
    assert_eq!(first(&low_csv), first(&free_csv), "the first step's loss is reported unbounded");
    let bad = |cap: f64, space: LossSpace| {
        let c = relit::nn::train::TrainOptions { steps: 1, name: "cap_bad".into(), sample_cap: Some(cap), ..o.clone() };
        relit::nn::train::train_student(&p, &held, Variant::Ours, space, &c, &dev()).err().unwrap().to_string()
    };
    assert!(bad(0.01, LossSpace::Texel).contains("sample_cap"), "{}", bad(0.01, LossSpace::Texel));
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = bad(v, LossSpace::Image);
        assert!(e.contains("sample_cap") && e.contains("> 0"), "{e}");
    }
    // Per-sample losses: a row per sample, worst first, and the held-out rows' mean under
    // the physics base is the held-out image loss of a fresh student.
    let trained = relit::nn::train::train_student(
        &p,
        &held,
        Variant::Ours,
        LossSpace::Image,
        &relit::nn::train::TrainOptions { steps: 3, name: "per_sample".into(), ..o.clone() },
        &dev(),
    )
    .unwrap();
    let fresh = Student {
        variant: Variant::Ours,
        net: relit::nn::net::Net::new(&trained.spec, &dev()),
        spec: trained.spec.clone(),
        dev: dev(),
    };
    let csv = relit::nn::train::sample_losses_csv(&p, &held, &fresh, &trained, LossSpace::Image);
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), held.samples.len());
    let col = |r: &Vec<&str>, k: usize| -> f64 { r[k].parse().unwrap() };
    assert!(rows.windows(2).all(|w| col(&w[0], 11) >= col(&w[1], 11)), "worst first:\n{csv}");
    let hp: Vec<f64> = rows.iter().filter(|r| r[1] == "heldout").map(|r| col(r, 10)).collect();
    assert_eq!(hp.len(), held.heldout);
    let physics = relit::nn::train::heldout_losses(&p, &held, &fresh).unwrap().image;
    let mean = hp.iter().sum::<f64>() / hp.len() as f64;
    assert!((mean - physics).abs() <= 1e-4 * physics, "held-out rows {mean:.6e} vs held-out loss {physics:.6e}");
    for v in [Variant::Ours, Variant::Dram] {
        let o = relit::nn::train::TrainOptions { steps: 4, name: v.name().into(), ..opts.clone() };
        let s: Student = relit::nn::train::train_student(&p, &data, v, LossSpace::Texel, &o, &dev()).unwrap();
        let smp = &data.samples[0];
        let (fg, hands) = &data.frames[&smp.frame];
        // `run(k, view)`: the sample's light × k, its view-cosine plane kept or zeroed.
        let run = |k: f32, view: bool| {
            let mut g = smp.grid.clone();
            for r in &mut g.radiance {
                *r = r.map(|x| x * k);
            }
            // Light planes scale with the envmap; the view cosine is geometry and does not.
            let light = relit::features::CHANNELS * (smp.uv_vis.len() / relit::features::PLANES);
            let uv: Vec<f32> = smp
                .uv_vis
                .iter()
                .enumerate()
                .map(|(i, x)| {
                    if i < light {
                        x * k
                    } else if view {
                        *x
                    } else {
                        0.0
                    }
                })
                .collect();
            let inp = inputs(
                v,
                &geoms.hands[fg.hands[smp.k]],
                &uv,
                fg,
                smp.k,
                smp.side,
                &hands[smp.k].pose,
                &g,
                smp.eye,
                s.spec.in_ch,
            );
            let mut out = vec![Vec::new()];
            s.colour_batch(&[&inp], &mut out);
            out.pop().unwrap()
        };
        // Relative to the image's largest value: ours to 1e-5; DRAM's MLP sums 1.5k normalised
        // radiances, whose rounding (~1e-7 each) it amplifies, so the baseline gets 5e-5.
        let tol = if v == Variant::Ours { 1e-5 } else { 5e-5 };
        let one = run(1.0, true);
        assert!(one.iter().flatten().all(|x| x.is_finite()));
        let peak = one.iter().flatten().fold(0.0f32, |m, x| m.max(x.abs()));
        assert!(peak > 0.0);
        for k in [1e-4f32, 1e-2, 10.0, 1e5] {
            let c = run(k, true);
            let worst = c.iter().flatten().zip(one.iter().flatten()).fold(0.0f32, |m, (a, b)| m.max((a - k * b).abs()));
            assert!(worst <= tol * k * peak, "{}: k={k}: error {worst} against peak {}", v.name(), k * peak);
        }
        if v == Variant::Ours {
            // A new student reads the view cosine: zeroing that plane changes its colours.
            assert_eq!(s.spec.in_ch, relit::features::PLANES, "new students read the view-cosine plane");
            let blind = run(1.0, false);
            let moved = blind.iter().flatten().zip(one.iter().flatten()).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
            assert!(moved > 1e-4 * peak, "the view-cosine plane moves the colour by {moved} (peak {peak})");
        }
    }
    // Reference targets: path-traced images of each sample's frame from its camera, learned
    // through the march; no teacher needed, and teacher targets without one are refused.
    let ropts = |targets| relit::nn::train::DataOptions {
        samples: 3,
        heldout: 0,
        envmaps: 2,
        share: 0.9,
        pair_every: 2,
        seed: 1,
        progress: false,
        targets,
        cache: None,
        sharp: 0,
    };
    let err = relit::nn::train::student_data(&p, &cap, None, &ropts(Targets::Teacher)).err().unwrap();
    assert_eq!(err.kind(), "data");
    assert!(err.to_string().contains("teacher"), "{err}");
    let rdata = relit::nn::train::student_data(&p, &cap, None, &ropts(Targets::Reference { spp: 4 })).unwrap();
    assert_eq!(rdata.samples.len(), 3);
    for s in &rdata.samples {
        let cam = &rdata.cameras[s.camera];
        assert!(s.target.is_empty() && s.image.len() == cam.width as usize * cam.height as usize);
        assert!(s.image.iter().any(|p| p[0] > 0.0) && s.image.iter().flatten().all(|v| v.is_finite()));
        assert_eq!(s.eye, cam.position());
    }
    // Learning is measured on one sample, drawn by every step: with several, each step's loss
    // is mostly which samples it drew (their losses differ by 3×), not how far training got.
    let one = relit::nn::train::DataOptions { samples: 1, ..ropts(Targets::Reference { spp: 4 }) };
    let rdata = relit::nn::train::student_data(&p, &cap, None, &one).unwrap();
    let o = relit::nn::train::TrainOptions { steps: 30, name: "student_ref".into(), ..opts.clone() };
    relit::nn::train::train_student(&p, &rdata, Variant::Ours, LossSpace::Image, &o, &dev()).unwrap();
    let text = std::fs::read_to_string(o.path(".loss.csv")).unwrap();
    let loss: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(loss.len(), 30);
    let (early, late) = (loss[..5].iter().sum::<f64>() / 5.0, loss[25..].iter().sum::<f64>() / 5.0);
    assert!(loss.iter().all(|l| l.is_finite() && *l > 0.0));
    assert!(late < early, "reference-target image loss {early:.3e} → {late:.3e}");
    // Both kinds side by side (`--targets teacher+reference`): the teacher set's training
    // samples (its two-hand scene too), the reference set's, then the reference set's held-out
    // ones; a mixed run trains on them in image space. A set of the wrong kind is refused, and
    // so is asking one set for both kinds.
    let held = |targets| relit::nn::train::DataOptions { heldout: 1, ..ropts(targets) };
    let tset = relit::nn::train::student_data(&p, &cap, Some(&t), &held(Targets::Teacher)).unwrap();
    let rset = relit::nn::train::student_data(&p, &cap, None, &held(Targets::Reference { spp: 4 })).unwrap();
    let (t_train, r_train) = (tset.train_count(), rset.train_count());
    assert_eq!((t_train, r_train, tset.heldout, rset.heldout), (4, 3, 1, 1));
    let err = relit::nn::train::student_data(&p, &cap, Some(&t), &held(Targets::Mixed { spp: 4 })).err().unwrap();
    assert_eq!(err.kind(), "data");
    let again = relit::nn::train::student_data(&p, &cap, None, &held(Targets::Reference { spp: 4 })).unwrap();
    let err = relit::nn::train::StudentData::mixed(again, tset).err().unwrap();
    assert_eq!(err.kind(), "data");
    let tset = relit::nn::train::student_data(&p, &cap, Some(&t), &held(Targets::Teacher)).unwrap();
    let mixed = relit::nn::train::StudentData::mixed(tset, rset).unwrap();
    assert_eq!((mixed.samples.len(), mixed.heldout), (t_train + r_train + 1, 1));
    assert!(mixed.samples[..t_train].iter().all(|s| s.image.is_empty() && !s.target.is_empty()));
    assert!(mixed.samples[t_train..].iter().all(|s| !s.image.is_empty() && s.target.is_empty()));
    assert!(mixed.samples.iter().any(|s| s.frame >= relit::nn::train::PAIR_KEY), "the two-hand scene stays");
    for s in &mixed.samples {
        assert!(mixed.frames.contains_key(&s.frame), "every sample's scene is in the set");
    }
    let o = relit::nn::train::TrainOptions { steps: 4, name: "student_mixed".into(), ..opts.clone() };
    let s = relit::nn::train::train_student(&p, &mixed, Variant::Ours, LossSpace::Texel, &o, &dev()).unwrap();
    // Held out on path-traced images: an image loss, and no texel loss to report.
    let h = relit::nn::train::heldout_losses(&p, &mixed, &s).unwrap();
    assert!(h.texel.is_none() && h.seen.is_none() && h.image.is_finite() && h.image > 0.0, "{h:?}");
    let text = std::fs::read_to_string(o.path(".heldout.csv")).unwrap();
    let held_loss: Vec<f64> = text.lines().skip(1).map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert!(!held_loss.is_empty() && held_loss.iter().all(|l| l.is_finite() && *l > 0.0));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn joint_input_follows_the_pose() {
    let p = prepared(Tier::Tiny);
    let geoms = Geoms::new(&p);
    let n = p.spec.uv_res * p.spec.uv_res;
    let mut a = vec![0.0; JOINT_IN * n];
    let mut b = vec![0.0; JOINT_IN * n];
    joint_input(&geoms.hands[0], &Pose::rest(), &mut a);
    assert!(a.iter().all(|v| v.abs() < 1e-6), "the rest pose encodes as zeros");
    joint_input(&geoms.hands[0], &Pose::preset("fist", Side::Right).unwrap(), &mut b);
    assert!(b.iter().any(|v| v.abs() > 0.3), "a fist flexes");
    assert!(b.iter().all(|v| v.is_finite()));
}

#[test]
fn shipped_networks_colour_the_default_subject() {
    let p = prepared(Tier::Lite);
    assert!(relit::nn::shipped::teacher(&prepared(Tier::Tiny)).is_none(), "the shipped weights are for the lite tier");
    let t = relit::nn::shipped::teacher(&p).expect("shipped teacher");
    assert_eq!(t.spec, teacher::spec(p.spec.uv_res));
    let model = relit::nn::shipped::student(&p).expect("shipped student");
    let scene =
        relit::frame::scene::arrange(&subject(), &[(Side::Right, Pose::preset("relaxed", Side::Right).unwrap())], 0.0);
    let cam = relit::frame::scene::camera_preset("front", &subject(), &scene, 64, 64).unwrap();
    let env = procedural::from_name("sky").unwrap();
    let (g, sg) = grid(&env, 0.0, 2);
    let mut phys = relit::frame::Renderer::new(p.clone(), relit::frame::Knobs::default());
    let mut stud = relit::frame::Renderer::new(p.clone(), relit::frame::Knobs::default());
    stud.model = Some(model);
    assert_eq!((phys.model_name(), stud.model_name()), ("physics", "student"));
    phys.render(&scene, &g, &sg, &cam).unwrap();
    stud.render(&scene, &g, &sg, &cam).unwrap();
    let (mut sp, mut ss, mut diff) = (0.0f64, 0.0f64, 0.0f64);
    for (a, b) in phys.image.rgba.iter().zip(&stud.image.rgba) {
        assert!(b.iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!((a[3] - b[3]).abs() < 1e-6, "the student changes colour, not coverage");
        sp += a[0] as f64 + a[1] as f64 + a[2] as f64;
        ss += b[0] as f64 + b[1] as f64 + b[2] as f64;
        diff += (0..3).map(|c| (a[c] - b[c]).abs() as f64).sum::<f64>();
    }
    // Same light, same hand: brightness within a factor of 2 of physics, but not its copy.
    assert!(ss > 0.5 * sp && ss < 2.0 * sp, "student {ss:.2} vs physics {sp:.2}");
    assert!(diff > 1e-3 * sp, "the student's colours are its own");
}

#[test]
fn fast_decoder_matches_burn() {
    use relit::frame::ColourModel;
    let p = prepared(Tier::Lite);
    // Real inputs: both hands' features under a sky, one pose each.
    let scene = relit::frame::scene::arrange(
        &subject(),
        &[
            (Side::Right, Pose::preset("relaxed", Side::Right).unwrap()),
            (Side::Left, Pose::preset("fist", Side::Left).unwrap()),
        ],
        0.0,
    );
    let env = procedural::from_name("sky:elev=30,azim=60").unwrap();
    let (g, sg) = grid(&env, 0.0, 2);
    let mut r = relit::frame::Renderer::new(p.clone(), relit::frame::Knobs::default());
    let mut t = relit::frame::Timings::default();
    let eye = glam::Vec3A::new(0.1, 0.3, 0.6);
    let idx = r.features(&scene, &g, &sg, eye, &mut t).unwrap().idx;
    let ins: Vec<relit::frame::ColourIn> = idx
        .iter()
        .zip(&scene)
        .map(|(&i, h)| relit::frame::ColourIn {
            hand: i,
            side: h.side,
            uv: r.uv_features(i),
            pose: &h.pose,
            energy: g.energy(),
        })
        .collect();
    // The shipped net, and the same weights as a physics-based student (output added to
    // the physics colour of its inputs).
    for physics_base in [false, true] {
        let mut net = relit::nn::shipped::student_net(&p).expect("shipped student");
        net.spec.physics_base = physics_base;
        let fast = relit::nn::infer::FastStudentModel::new(&net, &p).unwrap();
        let burn_model = relit::nn::student::StudentModel::new(net, &p).unwrap();
        let mut want = vec![Vec::new(); ins.len()];
        let mut got = vec![vec![[f32::NAN; 3]; 7]; ins.len()]; // poisoned, wrong size: must be rewritten
        burn_model.colour(&ins, &mut want);
        fast.colour(&ins, &mut got);
        for (w, g) in want.iter().zip(&got) {
            assert_eq!(w.len(), g.len());
            let peak = w.iter().flatten().fold(0.0f32, |m, v| m.max(*v));
            assert!(peak > 0.0);
            let worst = w.iter().flatten().zip(g.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            // f32 sums in a different order through 15 layers.
            assert!(worst <= 1e-4 * peak, "fast decoder off by {worst} (peak {peak}, base {physics_base})");
        }
        // Run twice on reused scratch: the same answer.
        let mut again = vec![Vec::new(); ins.len()];
        fast.colour(&ins, &mut again);
        assert_eq!(again, got);
    }
}

/// The teacher's network compiled for inference (joint features pooled into its bottleneck)
/// against burn's forward pass of the shipped teacher, on random inputs.
#[test]
fn fast_teacher_matches_burn() {
    use burn::tensor::Tensor;
    let p = prepared(Tier::Lite);
    let t = relit::nn::shipped::teacher(&p).expect("shipped teacher");
    let fast = relit::nn::infer::FastStudent::new(&t.spec, &t.net).unwrap();
    let r = t.spec.res;
    let n = r * r;
    let mut rng = relit::math::Rng::new(0x7eac);
    let x: Vec<f32> = (0..t.spec.in_ch * n).map(|_| rng.range(-1.0, 1.0)).collect();
    let joint: Vec<f32> = (0..relit::nn::inputs::JOINT_IN * n).map(|_| rng.range(-1.5, 1.5)).collect();
    let dev = burn::tensor::Device::default();
    let xt = relit::nn::teacher::tensor4(x.clone(), [1, t.spec.in_ch, r, r], &dev);
    let jt = relit::nn::teacher::tensor4(joint.clone(), [1, relit::nn::inputs::JOINT_IN, r, r], &dev);
    let out: Tensor<4> = t.net.forward(&t.spec, xt, jt, None);
    let want = relit::nn::teacher::to_vec(out);
    // A teacher with a physics base decodes max(out + base, 0).
    let base: Vec<[f32; 3]> = (0..n).map(|_| [rng.range(0.0, 0.2), rng.range(0.0, 0.2), rng.range(0.0, 0.2)]).collect();
    let b = t.spec.physics_base.then_some(&base[..]);
    let mut got = Vec::new();
    fast.decode(&x, 1.0, &joint, b, 1.0, &mut got);
    assert_eq!(got.len(), n);
    let scale = want.iter().fold(0.0f32, |a, b| a.max(b.abs()));
    assert!(scale > 0.0);
    let mut worst = 0.0f32;
    for tx in 0..n {
        for c in 0..3 {
            let w = (want[c * n + tx] + b.map_or(0.0, |b| b[tx][c])).max(0.0);
            worst = worst.max((got[tx][c] - w).abs());
        }
    }
    assert!(worst <= 1e-4 * scale, "fast teacher vs burn: {worst} (scale {scale})");
}

/// A fresh teacher (zero head, zero neural texture) is exactly its physics base: the skin
/// BRDF's direct reflection times the shadow transmittance, summed over the lights; on the
/// inference program and on burn alike; dark where every light is behind the surface.
#[test]
fn a_fresh_teacher_is_direct_light_physics() {
    let p = prepared(Tier::Lite);
    let spec = teacher::spec(p.spec.uv_res);
    assert!(spec.physics_base);
    let net = Net::new(&spec, &dev());
    let fast = teacher::Teacher::new(spec.clone(), net.clone(), dev());
    let mut slow = teacher::Teacher::new(spec, net, dev());
    slow.fast = None;
    let geoms = Geoms::new(&p);
    let scene = two_hands();
    let fg = FrameGeom::new(&p, &geoms, &scene).unwrap();
    let lights = [
        Light::Directional {
            direction: Vec3A::new(0.3, 0.8, 0.52).normalize(),
            irradiance: [1.0, 0.9, 0.8],
            parts: None,
        },
        Light::Point { position: Vec3A::new(0.2, -0.3, 0.4), intensity: [0.05, 0.05, 0.06] },
    ];
    let eye = Vec3A::new(0.0, 0.1, 0.6);
    let (full, stride) = fast.full_res(&fg);
    for k in 0..fg.hands.len() {
        // The base alone, light by light.
        let r = full / stride;
        let mut want = vec![[0.0f32; 3]; full * full];
        for l in &lights {
            let mut x = vec![0.0; relit::nn::inputs::TEACHER_IN * r * r];
            let mut irr = vec![[0.0; 3]; r * r];
            let f = &fg.frames[k];
            relit::nn::inputs::light_input(f, full, stride, l, eye, &fg.march.scene, fg.voxel, &mut x, &mut irr);
            let mut low = vec![[0.0; 3]; r * r];
            let trans = &x[6 * r * r..];
            relit::nn::inputs::light_physics(
                f,
                full,
                stride,
                l,
                eye,
                trans,
                &fg.march.scene,
                fg.voxel,
                &mut want,
                &mut low,
            );
        }
        let lit = want.iter().filter(|c| c.iter().any(|&v| v > 1e-4)).count();
        let on = fg.frames[k].ok.iter().filter(|&&o| o).count();
        assert!(lit > on / 4 && lit < on, "some texels lit, some dark: {lit} of {on}");
        for (name, t) in [("inference program", &fast), ("burn", &slow)] {
            let mut got = Vec::new();
            t.colour(&fg, k, &lights, eye, &mut got);
            let worst =
                got.iter().zip(&want).flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs())).fold(0.0, f32::max);
            assert!(worst < 1e-6, "{name}, hand {k}: a fresh teacher is its physics base (worst {worst})");
            // A finished render leaves the base alone in its sums (`relit eval`'s "direct
            // light" row), on either path.
            let mut sums = teacher::HandSums::default();
            let mut again = Vec::new();
            assert!(t.colour_resume(&fg, k, &lights, eye, &mut again, &mut sums, &mut |_, _| true));
            assert_eq!(sums.base.len(), want.len(), "{name}: the sums hold the full-resolution base");
            let worst = sums
                .base
                .iter()
                .zip(&want)
                .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
                .fold(0.0, f32::max);
            assert!(worst < 1e-6, "{name}, hand {k}: the sums' base is the physics base (worst {worst})");
        }
    }
    // The same physics shadowed by the coarse meshes instead of the primitives' opacity: never
    // brighter than unshadowed, dark where the primitives shadow, and the two shadow models
    // agree on most lit texels.
    let mesh = relit::nn::eval::direct_light_mesh_shadows(&p, &fg, &lights, eye);
    let n = full * full;
    assert_eq!(mesh.len(), fg.hands.len() * n);
    let (mut agree, mut lit_any, mut shadowed) = (0, 0, 0);
    for k in 0..fg.hands.len() {
        let mut sums = teacher::HandSums::default();
        let mut c = Vec::new();
        fast.colour_resume(&fg, k, &lights, eye, &mut c, &mut sums, &mut |_, _| true);
        let fr = &fg.frames[k];
        for i in 0..n {
            if !fr.ok[i] {
                assert_eq!(mesh[k * n + i], [0.0; 3], "texels off the charts stay black");
                continue;
            }
            let v = (eye - fr.pos[i]).normalize_or_zero();
            let mut open = [0.0f32; 3];
            for l in &lights {
                let e = l.at(fr.pos[i]).1;
                let f = l.reflect(fr.pos[i], fr.nrm[i], v, fr.albedo[i], fr.roughness[i], fr.f0);
                for ch in 0..3 {
                    open[ch] += f[ch] * e[ch];
                }
            }
            let m = mesh[k * n + i];
            assert!(
                (0..3).all(|ch| m[ch] <= open[ch] * (1.0 + 1e-5) + 1e-7),
                "texel {i}: {m:?} above unshadowed {open:?}"
            );
            let b = sums.base[i];
            if open[1] > 1e-4 {
                lit_any += 1;
                shadowed += usize::from(m[1] < 0.99 * open[1]);
                agree += usize::from((m[1] - b[1]).abs() <= 0.1 * open[1]);
            }
        }
    }
    assert!(shadowed > lit_any / 50, "the meshes shadow some lit texels: {shadowed} of {lit_any}");
    assert!(agree * 10 > lit_any * 7, "mesh and primitive shadows agree on most lit texels: {agree} of {lit_any}");
}
