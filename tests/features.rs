#![allow(clippy::needless_range_loop)]
//! Analytic checks of the light features (docs/architecture.md, "Conventions").

use crate::common::*;
use glam::{Quat, Vec3, Vec3A};
use relit::envmap::{procedural, Envmap};
use relit::frame::{Knobs, VisMode};
use relit::math::Side;
use std::f32::consts::PI;

const NO_VIS: Knobs = Knobs {
    visibility: VisMode::Off,
    vis_every: 1,
    spec_sub: 2,
    step: 0.5,
    t_min: 1e-3,
    vis_tolerance: 0.0,
    cull: true,
    sharp: 0,
};

fn normals(side: Side, preset: &str, rot: Quat, t: Vec3) -> Vec<Vec3A> {
    let s = subject();
    let h = s.hand(side).unwrap();
    let mut p = relit::subject::pose::Pose::preset(preset, side).unwrap();
    p.root = relit::subject::pose::Root { rotation: rot, translation: t };
    let mut posed = relit::subject::mesh::Posed::default();
    relit::subject::mesh::skin(&h.coarse, &p.skinning_matrices(&h.skeleton), &mut posed);
    posed.normals
}

#[test]
fn white_furnace_diffuse_is_pi() {
    let env = Envmap::new(128, 64, [1.0; 3]);
    let scene = [hand(Side::Right, "relaxed", Quat::IDENTITY, Vec3::ZERO)];
    let f = &features(&scene, &env, 0.0, Vec3A::new(0.0, 0.3, 0.5), NO_VIS)[0];
    let mut worst = 0.0f32;
    for v in f {
        for c in 0..3 {
            worst = worst.max((v[c] - PI).abs() / PI);
        }
    }
    assert!(worst < 0.01, "worst relative diffuse error {worst}");
}

/// Worst |s − 1| per lobe over vertices whose reflected view lies within ~18° of the normal.
fn specular_furnace_error(spec_sub: usize) -> [f32; 3] {
    let env = Envmap::new(128, 64, [1.0; 3]);
    let scene = [hand(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO)];
    let eye = Vec3A::new(0.0, 2.0, -0.05);
    let f = &features(&scene, &env, 0.0, eye, Knobs { spec_sub, ..NO_VIS })[0];
    let n = normals(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO);
    let s = subject();
    let pos = &s.hands[0].coarse.positions;
    let mut worst = [0.0f32; 3];
    let mut checked = 0;
    for (i, v) in f.iter().enumerate() {
        let view = (eye - Vec3A::from(pos[i])).normalize();
        if n[i].dot(view) > 0.95 {
            for lobe in 0..3 {
                worst[lobe] = worst[lobe].max((v[3 + 3 * lobe] - 1.0).abs());
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} vertices face the viewer");
    worst
}

#[test]
fn white_furnace_specular_is_one_where_the_lobe_clears_the_horizon() {
    // 4×4 sub-samples per cell resolve even the α = 64 lobe to 1.5 %.
    let e4 = specular_furnace_error(4);
    assert!(e4.iter().all(|&e| e < 0.015), "{e4:?}");
    // Cell centres alone under-resolve the narrow lobes; sub-sampling converges.
    let e1 = specular_furnace_error(1);
    let e2 = specular_furnace_error(2);
    for l in 0..3 {
        assert!(e1[l] > e2[l] && e2[l] > e4[l], "lobe {l}: {e1:?} {e2:?} {e4:?}");
    }
    assert!(e1[2] > 0.05, "α = 64 at cell centres should be visibly off: {e1:?}");
}

/// In a white furnace (radiance 1 everywhere, no shadows) the path tracer's specular term
/// at a surface point is the capped lobe's directional albedo E(n·v, r), and the physics
/// base's is E(n·v, r) times the blended lobes, each ≈ 1 where it clears the horizon: the
/// base's specular matches the truth's energy at every view angle, where F0 alone (the
/// previous base) falls short toward grazing. Lobe blends: skin on the α = 16 lobe, nails
/// on α = 64.
#[test]
fn in_a_white_furnace_the_physics_specular_is_the_lobe_albedo() {
    use relit::frame::tier::{physics_colour, reflected_lobe_weights};
    assert_eq!(reflected_lobe_weights(0.45), [1.0, 0.0, 0.0]);
    assert_eq!(reflected_lobe_weights(0.15), [0.0, 0.0, 1.0]);
    let env = Envmap::new(128, 64, [1.0; 3]);
    let scene = [hand(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO)];
    let eye = Vec3A::new(0.0, 2.0, -0.05);
    let (g, sg) = grid(&env, 0.0, 4);
    let p = prepared(relit::subject::Tier::Lite);
    let mut r = relit::frame::Renderer::new(p.clone(), Knobs { spec_sub: 4, ..NO_VIS });
    let mut t = relit::frame::Timings::default();
    let i = r.features(&scene, &g, &sg, eye, &mut t).unwrap().idx[0];
    let ht = &p.hands[i];
    let n = p.spec.uv_res * p.spec.uv_res;
    let uv = r.uv_features(i);
    let mut colour = vec![[0.0f32; 3]; n];
    physics_colour(ht, uv, &mut colour);
    let v = relit::features::VIEW_COS;
    let (mut worst, mut checked, mut grazing) = (0.0f32, 0, 0);
    for k in (0..n).filter(|&k| ht.table.covered[k]) {
        let mu = uv[v * n + k];
        // Where the diffuse plane is the full π (not a texel interpolated across a silhouette).
        if mu < 0.3 || (uv[k] - std::f32::consts::PI).abs() > 1e-2 {
            continue;
        }
        let e = ht.specular_albedo.at(mu, ht.roughness[k]);
        let spec = colour[k][0] - ht.albedo[k][0] * uv[k] / std::f32::consts::PI;
        // Toward grazing the lobes dip below the horizon, whose light the features leave
        // out (1.4 % at n·v 0.7 here, 12 % on average at 0.3): the energy check is above 0.7.
        if mu > 0.7 {
            worst = worst.max((spec - e).abs() / e);
            checked += 1;
        }
        if mu < 0.4 {
            grazing += 1;
            assert!(e > 1.4 * ht.f0, "texel {k}: E({mu}) = {e} is not above F0 {} toward grazing", ht.f0);
        }
    }
    assert!(checked > 200 && grazing > 10, "{checked} texels checked, {grazing} toward grazing");
    assert!(worst < 0.02, "specular against E(n·v, r): worst relative error {worst}");
}

#[test]
fn a_sun_at_a_known_pixel_lights_the_side_facing_it() {
    // The texel (row 32, col 96) of a 128×64 map looks along +X (see envmap docs).
    let mut env = Envmap::new(128, 64, [0.0; 3]);
    assert!((env.texel_direction(32, 96) - Vec3::X).length() < 0.05);
    let sun = env.texel_direction(32, 96);
    procedural::add_disc(&mut env, sun, 0.5, [10.0; 3]);
    let scene = [hand(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO)];
    let f = &features(&scene, &env, 0.0, Vec3A::new(0.0, 0.5, 0.0), NO_VIS)[0];
    let n = normals(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO);
    let (mut lit, mut nlit) = (0.0, 0);
    for (i, v) in f.iter().enumerate() {
        if n[i].x > 0.7 {
            lit += v[0];
            nlit += 1;
        }
        if n[i].x < -0.2 {
            assert_eq!(v[0], 0.0, "vertex {i} faces away from the sun but is lit");
        }
    }
    let mean = lit / nlit as f32;
    assert!(mean > 5.0, "mean diffuse facing the sun {mean} (sun power 10)");
}

#[test]
fn yawing_hand_and_envmap_together_leaves_features_unchanged() {
    let env = procedural::from_name("random:seed=9").unwrap();
    let eye = Vec3A::new(0.1, 0.2, 0.5);
    let knobs = Knobs::default();
    let base = &features(&[hand(Side::Right, "pinch", Quat::IDENTITY, Vec3::ZERO)], &env, 0.0, eye, knobs)[0];
    let yaw = 37.0f32;
    let q = Quat::from_rotation_y(yaw.to_radians());
    let rot =
        &features(&[hand(Side::Right, "pinch", q, Vec3::ZERO)], &env, yaw, Vec3A::from(q * Vec3::from(eye)), knobs)[0];
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (a, b) in base.iter().zip(rot) {
        for c in 0..relit::features::PLANES {
            num += ((a[c] - b[c]) as f64).powi(2);
            den += (a[c] as f64).powi(2);
        }
    }
    let rel = (num / den).sqrt();
    assert!(rel < 0.01, "relative L2 difference {rel}");
}

fn palm_diffuse(preset: &str) -> f32 {
    let env = Envmap::new(64, 32, [1.0; 3]);
    let scene = [hand(Side::Right, preset, Quat::IDENTITY, Vec3::ZERO)];
    let f = &features(&scene, &env, 0.0, Vec3A::new(0.0, -0.5, 0.0), Knobs::default())[0];
    let s = subject();
    let m = &s.hands[0].coarse;
    // Palmar vertices of the palm part at rest (normal −Y, within the knuckle line).
    let mut sum = 0.0;
    let mut n = 0;
    for (t, tri) in m.triangles.iter().enumerate() {
        if m.tri_part[t] != relit::subject::procedural::PART_PALM {
            continue;
        }
        for &v in tri {
            let v = v as usize;
            if m.normals[v].y < -0.8 && m.positions[v].z < -0.04 {
                sum += f[v][0];
                n += 1;
            }
        }
    }
    sum / n as f32
}

#[test]
fn a_fist_shadows_its_palm() {
    let open = palm_diffuse("open");
    let fist = palm_diffuse("fist");
    assert!(open > 2.5, "open palm under a uniform sky: {open}");
    assert!(fist < 0.6 * open, "fist {fist} vs open {open}");
}

#[test]
fn a_hand_held_above_another_shadows_it() {
    let mut env = Envmap::new(128, 64, [0.0; 3]);
    procedural::add_disc(&mut env, Vec3::Y, 3.0, [10.0; 3]);
    let eye = Vec3A::new(0.0, 1.0, 0.3);
    let alone =
        &features(&[hand(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO)], &env, 0.0, eye, Knobs::default())[0];
    let both = features(
        &[
            hand(Side::Right, "open", Quat::IDENTITY, Vec3::ZERO),
            hand(Side::Left, "open", Quat::IDENTITY, Vec3::new(0.0, 0.06, 0.0)),
        ],
        &env,
        0.0,
        eye,
        Knobs::default(),
    );
    let s = subject();
    let m = &s.hands[0].coarse;
    let (mut a, mut b, mut n) = (0.0, 0.0, 0);
    for (v, nrm) in m.normals.iter().enumerate() {
        // Back of the palm, under the other hand.
        if nrm.y > 0.8 && m.positions[v].z < -0.03 && m.positions[v].z > -0.08 && m.positions[v].x.abs() < 0.02 {
            a += alone[v][0];
            b += both[0][v][0];
            n += 1;
        }
    }
    assert!(n > 10);
    assert!(a / n as f32 > 5.0, "back of the hand alone under an overhead sun: {}", a / n as f32);
    assert!(b < 0.1 * a, "shadowed {b} vs alone {a}");
}

#[test]
fn features_are_scale_equivariant() {
    let env = procedural::from_name("sky").unwrap();
    let scene = [hand(Side::Right, "relaxed", Quat::IDENTITY, Vec3::ZERO)];
    let eye = Vec3A::new(0.0, 0.2, 0.5);
    let base = &features(&scene, &env, 0.0, eye, Knobs::default())[0];
    for k in [1e-4f32, 1e-2, 1e3, 1e5] {
        let f = &features(&scene, &env.scaled(k), 0.0, eye, Knobs::default())[0];
        for (a, b) in base.iter().zip(f) {
            for c in 0..relit::features::CHANNELS {
                let want = a[c] * k;
                assert!((b[c] - want).abs() <= 1e-5 * want.abs() + 1e-30, "k={k}: {} vs {want}", b[c]);
            }
            // The view cosine is geometry: the envmap's scale leaves it as it was.
            let v = relit::features::VIEW_COS;
            assert_eq!(b[v], a[v], "k={k}: view cosine");
        }
    }
}

/// The view-cosine plane holds n·v of each posed vertex toward the eye: the palm of a
/// relaxed hand seen from in front of it faces the eye, the back faces away, and the plane
/// projects to the texels by the same barycentric interpolation as the light planes.
#[test]
fn the_view_cosine_plane_is_n_dot_v() {
    let env = procedural::from_name("sky").unwrap();
    let scene = [hand(Side::Right, "relaxed", Quat::IDENTITY, Vec3::ZERO)];
    let eye = Vec3A::new(0.05, 0.25, 0.45);
    let (g, sg) = grid(&env, 0.0, 2);
    let mut r = relit::frame::Renderer::new(prepared(relit::subject::Tier::Lite), Knobs::default());
    let mut t = relit::frame::Timings::default();
    let i = r.features(&scene, &g, &sg, eye, &mut t).unwrap().idx[0];
    let posed = r.posed(i);
    let v = relit::features::VIEW_COS;
    let (mut front, mut back) = (0, 0);
    for (k, f) in r.vertex_features(i).iter().enumerate() {
        let want = posed.normals[k].dot((eye - posed.positions[k]).normalize());
        assert!((f[v] - want).abs() < 1e-6, "vertex {k}: {} against n·v {want}", f[v]);
        assert!((-1.0..=1.0).contains(&f[v]), "vertex {k}: view cosine {}", f[v]);
        if f[v] > 0.0 {
            front += 1;
        } else {
            back += 1;
        }
    }
    assert!(front > 100 && back > 100, "{front} vertices face the eye, {back} face away");
    let p = prepared(relit::subject::Tier::Lite);
    let n = p.spec.uv_res * p.spec.uv_res;
    let uv = r.uv_features(i);
    assert_eq!(uv.len(), relit::features::PLANES * n);
    let mesh = &subject().hands[i].coarse;
    let table = &p.hands[i].table;
    let mut checked = 0;
    for k in (0..n).filter(|&k| table.tri[k] != relit::subject::atlas::NO_TRIANGLE) {
        let tri = mesh.triangles[table.tri[k] as usize];
        let b = table.bary[k];
        let f = r.vertex_features(i);
        let want: f32 = (0..3).map(|c| b[c] * f[tri[c] as usize][v]).sum();
        assert!((uv[v * n + k] - want).abs() < 1e-6, "texel {k}: {} against {want}", uv[v * n + k]);
        checked += 1;
    }
    assert!(checked > n / 4, "{checked} texels on the charts");
}

#[test]
fn visibility_knobs_order_by_accuracy() {
    let env = procedural::from_name("studio").unwrap();
    let scene = [hand(Side::Right, "fist", Quat::IDENTITY, Vec3::ZERO)];
    let eye = Vec3A::new(0.0, 0.2, 0.5);
    let full = &features(&scene, &env, 0.0, eye, Knobs::default())[0];
    let err = |mode: VisMode| {
        let x = &features(&scene, &env, 0.0, eye, Knobs { visibility: mode, ..Knobs::default() })[0];
        let (mut n, mut d) = (0.0f64, 0.0f64);
        for (a, b) in full.iter().zip(x) {
            n += ((a[0] - b[0]) as f64).powi(2);
            d += (a[0] as f64).powi(2);
        }
        (n / d).sqrt()
    };
    let (ad2, g2, g4, off) =
        (err(VisMode::Adaptive(2)), err(VisMode::Grid(2)), err(VisMode::Grid(4)), err(VisMode::Off));
    assert!(ad2 < 0.03, "adaptive/2 should stay within 3 % of full: {ad2}");
    assert!(ad2 < g2 && g2 < g4 && g4 < off, "adaptive/2 {ad2}, grid/2 {g2}, grid/4 {g4}, off {off}");
    assert!(err(VisMode::Grid(1)) == 0.0);
}

#[test]
fn visibility_mode_parses() {
    assert_eq!(VisMode::parse("adaptive/2"), Ok(VisMode::Adaptive(2)));
    assert_eq!(VisMode::parse("full"), Ok(VisMode::Grid(1)));
    let e = VisMode::parse("grid/0").unwrap_err().to_string();
    assert!(e.contains("`knobs.visibility`") && e.contains("grid/0"), "{e}");
}

/// Sharp lights: the brightest cells leave the vertices' sums and are traced and shaded at
/// each texel. The texels' bits are the rays' (one obvhs ray per texel and light, against
/// both hands), a shadow edge now splits coarse triangles (texels of one triangle lit and
/// shadowed), and the planes are the vertices' without those cells plus the texels' terms.
#[test]
fn sharp_lights_shadow_each_texel() {
    use relit::features::sharp::{texel_points, SharpLights};
    use relit::features::visibility::{HandRays, SceneBvh, Tracer, Visibility};
    use relit::subject::mesh::Posed;
    let p = prepared(relit::subject::Tier::Lite);
    let s = subject();
    let env = procedural::from_name("sky:elev=35,azim=60,size=1,sun=8,sky=0.3").unwrap();
    let (_, sg) = grid(&env, 0.0, 2);
    let lights = SharpLights::new(&sg, 3);
    // The brightest cells, brightest first; the rest is the grid without them.
    let lum = |w: &[f32; 3]| 0.2126 * w[0] + 0.7152 * w[1] + 0.0722 * w[2];
    let top = (0..sg.weight.len()).max_by(|&a, &b| lum(&sg.weight[a]).total_cmp(&lum(&sg.weight[b]))).unwrap();
    assert_eq!(lights.cells.len(), 3);
    assert_eq!(lights.cells[0], top);
    for m in 0..sg.weight.len() {
        let want = if lights.cells.contains(&m) { [0.0; 3] } else { sg.weight[m] };
        assert_eq!(lights.rest.weight[m], want, "cell {m}");
    }
    assert_eq!(lights.grid.sub_dirs.len(), 3 * 4);
    // A fist with a relaxed hand in front of it: self-shadows and the one hand's on the other.
    let scene = [
        hand(Side::Right, "fist", Quat::from_rotation_x(0.4), Vec3::ZERO),
        hand(Side::Left, "relaxed", Quat::from_rotation_y(0.5), Vec3::new(0.03, 0.05, 0.04)),
    ];
    let idx = p.hand_indices(&scene).unwrap();
    let posed: Vec<Posed> = scene
        .iter()
        .zip(&idx)
        .map(|(h, &i)| {
            let hd = &s.hands[i];
            let mut out = Posed::default();
            relit::subject::mesh::skin(&hd.coarse, &h.pose.skinning_matrices(&hd.skeleton), &mut out);
            out
        })
        .collect();
    let occluders: Vec<HandRays> = idx
        .iter()
        .zip(&posed)
        .map(|(&i, ps)| {
            let ht = &p.hands[i];
            HandRays { mesh: &s.hands[i].coarse, posed: ps, dedup: &ht.dedup, facing: ht.facing, eps: ht.eps }
        })
        .collect();
    let texels: Vec<Posed> = idx
        .iter()
        .zip(&posed)
        .map(|(&i, ps)| {
            let mut t = Posed::default();
            texel_points(&s.hands[i].coarse, &p.hands[i].table, ps, &mut t);
            t
        })
        .collect();
    let refs: Vec<&Posed> = texels.iter().collect();
    let eps: Vec<f32> = idx.iter().map(|&i| p.hands[i].eps).collect();
    let mut vis = vec![Visibility::default(), Visibility::default()];
    let rays = relit::features::sharp::trace(&mut Tracer::default(), &occluders, &refs, &eps, &lights.dirs, &mut vis);
    let meshes: Vec<_> = idx.iter().zip(&posed).map(|(&i, ps)| (&s.hands[i].coarse, ps)).collect();
    let bvh = SceneBvh::build(&meshes);
    let (mut traced, mut differ, mut split) = (0u64, 0u64, 0usize);
    for (k, &i) in idx.iter().enumerate() {
        let table = &p.hands[i].table;
        let mut lit_of: std::collections::HashMap<u32, [bool; 2]> = Default::default();
        for t in 0..texels[k].positions.len() {
            let n = texels[k].normals[t];
            for (m, &d) in lights.dirs.dirs.iter().enumerate() {
                if n.dot(d) <= 0.0 {
                    continue;
                }
                traced += 1;
                let want = bvh.escapes(texels[k].positions[t] + n * eps[k], d);
                differ += (vis[k].get(t, m) != want) as u64;
                if m == 0 {
                    lit_of.entry(table.tri[t]).or_default()[want as usize] = true;
                }
            }
        }
        split += lit_of.values().filter(|b| b[0] && b[1]).count();
    }
    eprintln!("sharp lights: {traced} texel rays, {differ} bits differ from obvhs', {split} triangles split");
    assert_eq!(rays, traced, "a ray per texel facing each light");
    assert!(traced > 40_000, "{traced} texel rays");
    assert!((differ as f64) <= 1e-4 * traced as f64, "{differ} of {traced} texel bits differ from the rays'");
    assert!(split > 50, "the sun's shadow edge splits only {split} coarse triangles");
    // Through the renderer: the planes are the vertices' without the sharp cells, plus the
    // texels' terms over them alone.
    let (g, _) = grid(&env, 0.0, 2);
    let eye = Vec3A::new(0.05, 0.1, 0.5);
    let knobs = Knobs { visibility: VisMode::Grid(1), sharp: 3, ..NO_VIS };
    let mut r = relit::frame::Renderer::new(p.clone(), knobs);
    let mut tm = relit::frame::Timings::default();
    r.features(&scene, &g, &sg, eye, &mut tm).unwrap();
    for (k, &i) in idx.iter().enumerate() {
        let bits = r.visibility(i);
        let dirs = relit::features::visibility::VisDirections::new(&g, 1);
        let mut f = Vec::new();
        relit::features::shading::shade(&posed[k], &lights.rest, Some((bits, &dirs)), eye, &mut f);
        let mut want = Vec::new();
        relit::features::projection::project(&s.hands[i].coarse, &p.hands[i].table, &f, &mut want);
        let mut scratch = Vec::new();
        let mat = p.hands[i].sharp_material();
        relit::features::sharp::add_to_planes(&lights, &texels[k], &vis[k], eye, &mat, &mut scratch, &mut want);
        let got = r.uv_features(i);
        let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let scale = want.iter().fold(0.0f32, |a, b| a.max(b.abs()));
        assert!(worst <= 1e-6 * scale, "hand {k}: planes {worst} from the vertices' rest plus the texels' terms");
    }
}

/// The sharp cells are shaded by the path tracer's BRDF: a texel's terms, read back through
/// the physics colour (albedo · d / π plus the lobe blend × E(μ, r)), are `reflect_cos` of
/// each visible cell times its E ω, at one sample per cell and at 2×2 sub-cells (each with
/// its share of the specular), for views from normal to grazing and three roughnesses; a
/// hidden cell adds nothing.
#[test]
fn sharp_lights_shade_by_the_path_tracers_brdf() {
    use relit::features::sharp::{texel_terms, SharpLights, SharpMaterial};
    use relit::frame::tier::{physics_texel, reflected_lobe_weights};
    use relit::subject::material::{reflect_cos, schlick, SpecularAlbedo};
    let albedo_table = SpecularAlbedo::new(0.028);
    let env = procedural::from_name("sky:elev=20,azim=30,size=2,sun=12,sky=0.2").unwrap();
    let albedo = [0.56, 0.36, 0.28];
    let nrm = Vec3A::new(0.1, 0.2, 1.0).normalize();
    let p = Vec3A::new(0.01, -0.02, 0.03);
    for ns in [1, 2] {
        let (_, sg) = grid(&env, 0.0, ns);
        let lights = SharpLights::new(&sg, 3);
        let g = &lights.grid;
        for rough in [0.15f32, 0.45, 0.8] {
            let rs = vec![rough];
            let mat = SharpMaterial { roughness: &rs, lobe_roughness: &rs, f0: 0.028, albedo: &albedo_table };
            // Views from the normal through the sun's mirror direction out to grazing.
            let sun = g.dirs[0];
            let mirror = nrm * (2.0 * nrm.dot(sun)) - sun;
            let tilt = (mirror - nrm * nrm.dot(mirror)).normalize();
            for k in 0..12 {
                let t = k as f32 / 11.0;
                let wo = (nrm * (1.0 - 0.97 * t) + tilt * t).normalize();
                let eye = p + wo * 0.4;
                let mu = nrm.dot(wo);
                for hidden in [None, Some(0)] {
                    let f = texel_terms(g, p, nrm, eye, mu, (rough, rough), &mat, |j| Some(j) != hidden);
                    let d = [f[0], f[1], f[2]];
                    let s: [[f32; 3]; 3] = std::array::from_fn(|a| [f[3 + 3 * a], f[4 + 3 * a], f[5 + 3 * a]]);
                    let got = physics_texel(albedo, d, s, reflected_lobe_weights(rough), albedo_table.at(mu, rough));
                    let mut want = [0.0f64; 3];
                    for (j, (&dir, w)) in g.dirs.iter().zip(&g.weight).enumerate() {
                        if Some(j) == hidden {
                            continue;
                        }
                        if ns == 1 {
                            let r = reflect_cos(nrm, wo, dir, albedo, rough, 0.028);
                            for c in 0..3 {
                                want[c] += (w[c] * r[c]) as f64;
                            }
                        } else {
                            // Diffuse from the cell's centroid, specular from its sub-cells.
                            let c0 = nrm.dot(dir).max(0.0);
                            let fd = (1.0 - schlick(0.028, c0)) * c0 / PI;
                            for c in 0..3 {
                                want[c] += (w[c] * albedo[c] * fd) as f64;
                            }
                            for q in 0..4 {
                                let sd = g.sub_dirs[j * 4 + q];
                                let sp = reflect_cos(nrm, wo, sd, [0.0; 3], rough, 0.028);
                                for c in 0..3 {
                                    want[c] += (w[c] * g.sub_share[j * 4 + q] * sp[c]) as f64;
                                }
                            }
                        }
                    }
                    for c in 0..3 {
                        let err = (got[c] as f64 - want[c]).abs();
                        assert!(
                            err <= 1e-4 * want[c].abs().max(1e-3),
                            "ns {ns}, r {rough}, view {k}, hidden {hidden:?}, ch {c}: {} against reflect_cos {}",
                            got[c],
                            want[c]
                        );
                    }
                }
            }
        }
    }

    // Why the texels do not use the lobes: a sun seen in its mirror direction, from the
    // normal and toward grazing, through the Phong lobes × E(μ, r) against the BRDF.
    let (_, sg) = grid(&env, 0.0, 1);
    let lights = SharpLights::new(&sg, 1);
    let sun = lights.grid.dirs[0];
    let perp = sun.cross(Vec3A::new(0.3, 0.9, 0.1)).normalize();
    let rough = 0.45;
    let rs = vec![rough];
    let mat = SharpMaterial { roughness: &rs, lobe_roughness: &rs, f0: 0.028, albedo: &albedo_table };
    let w = reflected_lobe_weights(rough);
    let ratio = |deg: f32| {
        let t = deg.to_radians();
        let nrm = sun * t.cos() + perp * t.sin();
        let wo = nrm * (2.0 * nrm.dot(sun)) - sun;
        let (eye, mu) = (p + wo * 0.4, nrm.dot(wo));
        let e = albedo_table.at(mu, rough);
        let f = texel_terms(&lights.grid, p, nrm, eye, mu, (rough, rough), &mat, |_| true);
        let posed = relit::subject::mesh::Posed { positions: vec![p], normals: vec![nrm] };
        let mut lobes = Vec::new();
        relit::features::shading::shade(&posed, &lights.grid, None, eye, &mut lobes);
        let spec =
            |f: &[f32]| physics_texel([0.0; 3], [0.0; 3], std::array::from_fn(|a| [0.0, f[4 + 3 * a], 0.0]), w, e)[1];
        spec(&lobes[0]) / spec(&f)
    };
    let (head_on, grazing) = (ratio(0.0), ratio(80.0));
    eprintln!("the lobes' highlight of a sun against GGX's: {head_on:.2}x head-on, {grazing:.2}x at 80°");
    assert!((0.7..1.5).contains(&head_on), "head-on: the lobes give {head_on}x GGX's highlight");
    assert!(grazing < 0.5, "at 80°: the lobes give {grazing}x GGX's highlight");
}
