//! Per-texel network inputs, channels-first at the tier's UV resolution.
//!
//! * **Joint input** (9 ch): each texel's skinning-weighted anatomical angles (flex, abduction,
//!   twist; radians) of its joints, of their parents and of their first children. Angles are
//!   defined per side (`Angles::from_quat`), so a left hand in the mirror of a right pose gets
//!   the same numbers. The learned part is the net's `JointEncoder`.
//! * **Local frames**: a texel's directions are expressed in the frame of the primitive whose
//!   UV cell holds it (box axes: tangent u, n × u, normal). Left hands are mirrored right hands,
//!   and n × u flips under a mirror, so their local y is negated: mirrored scenes give equal
//!   inputs and one set of weights serves both hands.
//! * **Teacher, per light** (7 ch): local light direction, local view direction, and the
//!   transmittance to the light through the primitives' opacity (a deep-shadow march from
//!   the texel's surface point). The colour the teacher predicts is per unit irradiance at the
//!   texel; `irradiance` gives that irradiance for each light.
//! * **View** (3 ch): local view direction (the DRAM baseline's only view input).

use crate::envmap::grid::PARTS;
use crate::frame::HandTier;
use crate::math::Side;
use crate::mvp::march::{march_ray, MarchParams, MarchScene};
use crate::subject::atlas::NO_TRIANGLE;
use crate::subject::material::reflect_cos;
use crate::subject::mesh::{Mesh, Posed};
use crate::subject::pose::Pose;
use crate::subject::primitives::PrimitivePose;
use crate::subject::skeleton::{JOINT_COUNT, PARENTS};
use glam::{Mat3A, Vec3A};
use rayon::prelude::*;

pub const JOINT_IN: usize = 9;
pub const TEACHER_IN: usize = 7;
pub const VIEW_IN: usize = 3;

/// Texel-level data derived once per hand and tier.
pub struct TexelGeom {
    pub res: usize,
    pub side: Side,
    /// The primitive (layout slot) whose UV cell holds each texel, or `u32::MAX`.
    pub slot: Vec<u32>,
    /// Up to 4 (joint, weight) skinning influences per texel (weights sum to 1, or 0 off-chart):
    /// the joint input's, so each texel's are its `input` texel's.
    pub skin: Vec<[(u16, f32); 4]>,
    /// The texel whose inputs the networks read at each texel
    /// ([`TexelTable::input`](crate::subject::atlas::TexelTable::input)).
    pub input: Vec<u32>,
    /// Texels with a triangle (chart plus dilation ring).
    pub valid: Vec<bool>,
    /// Per texel: the material's linear albedo and specular lobe blends (the physics prior:
    /// see [`HandTier`]'s fields of the same names).
    pub albedo: Vec<[f32; 3]>,
    pub lobe: Vec<[f32; 3]>,
    pub spec_weight: Vec<[f32; 3]>,
    pub specular_albedo: std::sync::Arc<crate::subject::material::SpecularAlbedo>,
    /// Per texel: GGX roughness; the material's F0.
    pub roughness: Vec<f32>,
    pub f0: f32,
    /// Per texel: the roughness the teacher's physics base shades with, the material's
    /// widened by how far the normal turns over the texel
    /// ([`footprint_roughness`](crate::subject::material::footprint_roughness)).
    pub base_roughness: Vec<f32>,
}

impl TexelGeom {
    /// Planes as the networks read them: each texel takes its `input` texel's values, for
    /// every plane of `x` (channels-first, `res²` texels each).
    pub fn network_planes(&self, x: &mut [f32]) {
        let n = self.res * self.res;
        for plane in x.chunks_exact_mut(n) {
            let own = plane.to_vec();
            for (v, &k) in plane.iter_mut().zip(&self.input) {
                *v = own[k as usize];
            }
        }
    }

    /// The physics-only colour per unit energy of input planes `x` (channels-first, `in_ch`
    /// of them; the light planes × `x_scale` are per unit energy, the view-cosine plane is as
    /// it is) into `out` [texel][rgb]. The students add their output to this. By what a net
    /// reads: 13 planes, the tier's physics colour ([`physics_colour`](crate::frame::physics_colour):
    /// reflected-view lobes × E(n·v, r)); 12 light planes, the previous base (F0 ×
    /// half-vector blend); 3 = diffuse only.
    pub fn physics(&self, x: &[f32], in_ch: usize, x_scale: f32, out: &mut Vec<[f32; 3]>) {
        use crate::frame::tier::{physics_texel, texel_light};
        let n = self.res * self.res;
        out.resize(n, [0.0; 3]);
        for (k, c) in out.iter_mut().enumerate() {
            let col = if in_ch > crate::features::VIEW_COS {
                let (d, s) = texel_light(x, n, k);
                let mu = x[crate::features::VIEW_COS * n + k];
                physics_texel(self.albedo[k], d, s, self.lobe[k], self.specular_albedo.at(mu, self.roughness[k]))
            } else if in_ch >= crate::features::CHANNELS {
                let (d, s) = texel_light(x, n, k);
                physics_texel(self.albedo[k], d, s, self.spec_weight[k], 1.0)
            } else {
                let d = std::array::from_fn(|ch| x[ch * n + k]);
                physics_texel(self.albedo[k], d, [[0.0; 3]; 3], [0.0; 3], 0.0)
            };
            *c = col.map(|v| v * x_scale);
        }
    }
}

impl TexelGeom {
    pub fn new(ht: &HandTier, mesh: &Mesh) -> TexelGeom {
        let res = ht.table.res;
        let w = ht.layout.w;
        let s = res / w;
        let mut cell_slot = vec![u32::MAX; w * w];
        for (k, sl) in ht.layout.slots.iter().enumerate() {
            cell_slot[sl.cell as usize] = k as u32;
        }
        let mut slot = vec![u32::MAX; res * res];
        let mut skin = vec![[(0u16, 0.0f32); 4]; res * res];
        let mut valid = vec![false; res * res];
        for y in 0..res {
            for x in 0..res {
                let i = y * res + x;
                let t = ht.table.tri[i];
                if t == NO_TRIANGLE {
                    continue;
                }
                valid[i] = true;
                slot[i] = cell_slot[(y / s) * w + x / s];
                let tri = mesh.triangles[t as usize];
                let b = ht.table.bary[i];
                let mut acc: Vec<(u16, f32)> = Vec::with_capacity(12);
                for (c, &v) in tri.iter().enumerate() {
                    for k in 0..4 {
                        let (j, wt) = (mesh.joints[v as usize][k], mesh.weights[v as usize][k] * b[c]);
                        if wt <= 0.0 {
                            continue;
                        }
                        match acc.iter_mut().find(|e| e.0 == j) {
                            Some(e) => e.1 += wt,
                            None => acc.push((j, wt)),
                        }
                    }
                }
                acc.sort_by(|a, b| b.1.total_cmp(&a.1));
                acc.truncate(4);
                let sum: f32 = acc.iter().map(|e| e.1).sum();
                for (k, e) in acc.iter().enumerate() {
                    skin[i][k] = (e.0, e.1 / sum.max(1e-12));
                }
            }
        }
        // The joint input reads each texel's input texel, as the networks were trained.
        let skin = ht.table.input.iter().map(|&k| skin[k as usize]).collect();
        TexelGeom {
            res,
            side: ht.side,
            slot,
            skin,
            input: ht.table.input.clone(),
            valid,
            albedo: ht.albedo.clone(),
            lobe: ht.lobe.clone(),
            spec_weight: ht.spec_weight.clone(),
            specular_albedo: ht.specular_albedo.clone(),
            roughness: ht.roughness.clone(),
            f0: ht.f0,
            base_roughness: ht.lobe_roughness.clone(),
        }
    }
}

/// First child of each joint (none for tips).
/// Per joint: its (flex, abd, twist), its parent's and its first child's (zeros where there
/// is none); `joint_input` blends these by each texel's skinning weights.
pub fn joint_features(side: Side, pose: &Pose) -> Vec<[f32; JOINT_IN]> {
    let angles = pose.angles(side);
    let child = first_child();
    let enc = |j: Option<usize>| j.map_or([0.0; 3], |j| [angles[j].flex, angles[j].abd, angles[j].twist]);
    (0..JOINT_COUNT)
        .map(|j| {
            let (a, p, c) = (enc(Some(j)), enc(PARENTS[j]), enc(child[j]));
            [a[0], a[1], a[2], p[0], p[1], p[2], c[0], c[1], c[2]]
        })
        .collect()
}

fn first_child() -> [Option<usize>; JOINT_COUNT] {
    let mut c = [None; JOINT_COUNT];
    for j in (0..JOINT_COUNT).rev() {
        if let Some(p) = PARENTS[j] {
            c[p] = Some(j);
        }
    }
    c
}

/// The 9-channel joint input of one pose into `out` ([9][res][res]).
pub fn joint_input(geom: &TexelGeom, pose: &Pose, out: &mut [f32]) {
    let n = geom.res * geom.res;
    assert_eq!(out.len(), JOINT_IN * n);
    let per_joint = joint_features(geom.side, pose);
    for i in 0..n {
        let mut v = [0.0f32; 9];
        for &(j, w) in &geom.skin[i] {
            if w > 0.0 {
                for c in 0..9 {
                    v[c] += w * per_joint[j as usize][c];
                }
            }
        }
        for c in 0..9 {
            out[c * n + i] = v[c];
        }
    }
}

/// World position, normal and world→local rotation of every texel for one pose.
#[derive(Default, Clone)]
pub struct TexelFrames {
    pub pos: Vec<Vec3A>,
    pub nrm: Vec<Vec3A>,
    pub to_local: Vec<Mat3A>,
    pub ok: Vec<bool>,
    /// The material per texel (albedo, the GGX roughness of [`TexelGeom::base_roughness`])
    /// and its F0: the teacher's physics base.
    pub albedo: Vec<[f32; 3]>,
    pub roughness: Vec<f32>,
    pub f0: f32,
}

pub fn texel_frames(
    geom: &TexelGeom,
    ht: &HandTier,
    mesh: &Mesh,
    posed: &Posed,
    prims: &[PrimitivePose],
    out: &mut TexelFrames,
) {
    let n = geom.res * geom.res;
    out.pos.resize(n, Vec3A::ZERO);
    out.nrm.resize(n, Vec3A::Z);
    out.to_local.resize(n, Mat3A::IDENTITY);
    out.ok.resize(n, false);
    out.albedo.clone_from(&geom.albedo);
    out.roughness.clone_from(&geom.base_roughness);
    out.f0 = geom.f0;
    let flip =
        if geom.side == Side::Left { Mat3A::from_diagonal(glam::Vec3::new(1.0, -1.0, 1.0)) } else { Mat3A::IDENTITY };
    for i in 0..n {
        let t = ht.table.tri[i];
        let sl = geom.slot[i];
        if t == NO_TRIANGLE || sl == u32::MAX {
            out.ok[i] = false;
            continue;
        }
        let tri = mesh.triangles[t as usize];
        let b = ht.table.bary[i];
        out.pos[i] = tri.iter().zip(b).map(|(&v, w)| posed.positions[v as usize] * w).sum();
        out.nrm[i] =
            tri.iter().zip(b).map(|(&v, w)| posed.normals[v as usize] * w).sum::<Vec3A>().normalize_or(Vec3A::Z);
        out.to_local[i] = flip * Mat3A::from(prims[sl as usize].rotation).transpose();
        out.ok[i] = true;
    }
}

/// Local view directions toward `eye` into `out` ([3][res][res]).
pub fn view_input(fr: &TexelFrames, eye: Vec3A, out: &mut [f32]) {
    let n = fr.pos.len();
    for i in 0..n {
        let v = if fr.ok[i] { fr.to_local[i] * (eye - fr.pos[i]).normalize_or_zero() } else { Vec3A::ZERO };
        for c in 0..3 {
            out[c * n + i] = v[c];
        }
    }
}

/// One light of the teacher: a point light (radiant intensity, W/sr per channel) or a
/// directional light (irradiance on a surface facing it: E_m ω_m for an envmap cell). An
/// envmap cell's light also carries its parts ([`CellParts`]), which the physics base
/// shades one by one.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    Point { position: Vec3A, intensity: [f32; 3] },
    Directional { direction: Vec3A, irradiance: [f32; 3], parts: Option<Box<CellParts>> },
}

/// An envmap cell's light split [`PARTS`] ways ([`crate::envmap::LightGrid::part_dirs`]):
/// each part's direction and irradiance, summing to the light's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellParts {
    pub dirs: [Vec3A; PARTS],
    pub irradiance: [[f32; 3]; PARTS],
}

impl Light {
    /// Unit direction from `p` toward the light and the irradiance it delivers at `p` on a
    /// surface facing it (unshadowed).
    #[inline]
    pub fn at(&self, p: Vec3A) -> (Vec3A, [f32; 3]) {
        match *self {
            Light::Point { position, intensity } => {
                let d = position - p;
                let r2 = d.length_squared().max(1e-8);
                (d / r2.sqrt(), intensity.map(|i| i / r2))
            }
            Light::Directional { direction, irradiance, .. } => (direction, irradiance),
        }
    }

    /// [`reflect_cos`] at `p` for this light, per unit of its irradiance there: for a cell
    /// with parts, Σ_k reflect_cos(d_k) E_k / E per channel. A lobe narrower than a cell (the
    /// nails') or a cell across the horizon is shaded by where the cell's light comes from,
    /// not by its centroid alone.
    #[inline]
    pub fn reflect(&self, p: Vec3A, n: Vec3A, wo: Vec3A, albedo: [f32; 3], roughness: f32, f0: f32) -> [f32; 3] {
        match self {
            Light::Directional { irradiance, parts: Some(parts), .. } => {
                let mut acc = [0.0f32; 3];
                for (d, e) in parts.dirs.iter().zip(&parts.irradiance) {
                    let f = reflect_cos(n, wo, *d, albedo, roughness, f0);
                    for c in 0..3 {
                        acc[c] += f[c] * e[c];
                    }
                }
                std::array::from_fn(|c| if irradiance[c] > 0.0 { acc[c] / irradiance[c] } else { 0.0 })
            }
            _ => reflect_cos(n, wo, self.at(p).0, albedo, roughness, f0),
        }
    }
}

/// How far shadow rays start from the surface, in voxels (the opacity around the surface is
/// the hand's own; starting inside it would shadow every texel).
pub const SHADOW_OFFSET_VOXELS: f32 = 1.5;

/// Teacher inputs for one light into `x` ([7][r²]) and the per-texel irradiance into `irr`
/// ([r²] RGB), at every `stride`-th texel of the full-resolution frames (the teacher runs at
/// a coarser UV grid than the tier's maps; r = res / stride). `scene` holds the opacity of
/// every hand in the scene (cross-hand shadows); `voxel` is its voxel size (metres).
#[allow(clippy::too_many_arguments)]
pub fn light_input(
    fr: &TexelFrames,
    res: usize,
    stride: usize,
    light: &Light,
    eye: Vec3A,
    scene: &MarchScene,
    voxel: f32,
    x: &mut [f32],
    irr: &mut [[f32; 3]],
) {
    let r = res / stride;
    let n = r * r;
    let full = |i: usize| (i / r) * stride * res + (i % r) * stride;
    let params = MarchParams { step: 0.5 * voxel, t_min: 1e-3 };
    let (xs, rest) = x.split_at_mut(6 * n);
    let trans = &mut rest[..n];
    // Per texel: shadow transmittance (the costly part) in parallel.
    trans.par_chunks_mut(64).zip(irr.par_chunks_mut(64)).enumerate().for_each(|(c, (tr, ir))| {
        for k in 0..tr.len() {
            let i = full(c * 64 + k);
            if !fr.ok[i] {
                tr[k] = 0.0;
                ir[k] = [0.0; 3];
                continue;
            }
            let (l, e) = light.at(fr.pos[i]);
            ir[k] = e;
            let o = fr.pos[i] + (fr.nrm[i] * 0.5 + l * SHADOW_OFFSET_VOXELS) * voxel;
            let (c4, _) = march_ray(scene, o, l, &params);
            tr[k] = 1.0 - c4[3];
        }
    });
    for j in 0..n {
        let i = full(j);
        let (l, v) = if fr.ok[i] {
            let (l, _) = light.at(fr.pos[i]);
            (fr.to_local[i] * l, fr.to_local[i] * (eye - fr.pos[i]).normalize_or_zero())
        } else {
            (Vec3A::ZERO, Vec3A::ZERO)
        };
        for c in 0..3 {
            xs[c * n + j] = l[c];
            xs[(3 + c) * n + j] = v[c];
        }
    }
}

/// The teacher's physics base for one light: at every full-resolution texel, the light the
/// skin BRDF reflects toward `eye` by direct lighting ([`reflect_cos`], the path tracer's
/// diffuse and capped GGX terms) times the shadow transmittance, per unit irradiance.
///
/// The transmittance is the teacher grid's (`trans`, channel 6 of [`light_input`]'s planes),
/// interpolated bilinearly over the grid texels on a chart; a texel with none on a chart
/// around it marches its own shadow ray. Adds base · irradiance into `acc` ([res²]) and writes
/// the base at the grid's texels into `low` ([r²], per unit irradiance: what the teacher's
/// correction is added to before its per-light max(·, 0)).
#[allow(clippy::too_many_arguments)]
pub fn light_physics(
    fr: &TexelFrames,
    res: usize,
    stride: usize,
    light: &Light,
    eye: Vec3A,
    trans: &[f32],
    scene: &MarchScene,
    voxel: f32,
    acc: &mut [[f32; 3]],
    low: &mut [[f32; 3]],
) {
    let r = res / stride;
    let params = MarchParams { step: 0.5 * voxel, t_min: 1e-3 };
    acc.par_chunks_mut(res).enumerate().for_each(|(y, row)| {
        for (x, a) in row.iter_mut().enumerate() {
            let i = y * res + x;
            if !fr.ok[i] {
                continue;
            }
            let (l, e) = light.at(fr.pos[i]);
            let wo = (eye - fr.pos[i]).normalize_or_zero();
            let f = light.reflect(fr.pos[i], fr.nrm[i], wo, fr.albedo[i], fr.roughness[i], fr.f0);
            if f == [0.0; 3] {
                continue;
            }
            let (mut t, mut wsum) = (0.0, 0.0);
            for (j, w) in upsample_taps(i, res, stride) {
                let jf = (j / r) * stride * res + (j % r) * stride;
                if w > 0.0 && fr.ok[jf] {
                    t += w * trans[j];
                    wsum += w;
                }
            }
            let t = if wsum > 1e-6 {
                t / wsum
            } else {
                let o = fr.pos[i] + (fr.nrm[i] * 0.5 + l * SHADOW_OFFSET_VOXELS) * voxel;
                1.0 - march_ray(scene, o, l, &params).0[3]
            };
            for c in 0..3 {
                a[c] += f[c] * t * e[c];
            }
        }
    });
    for (j, b) in low.iter_mut().enumerate() {
        let i = (j / r) * stride * res + (j % r) * stride;
        *b = if fr.ok[i] {
            let wo = (eye - fr.pos[i]).normalize_or_zero();
            let f = light.reflect(fr.pos[i], fr.nrm[i], wo, fr.albedo[i], fr.roughness[i], fr.f0);
            f.map(|v| v * trans[j])
        } else {
            [0.0; 3]
        };
    }
}

/// Every `stride`-th texel of channels-first planes ([C][res²] → [C][(res/stride)²]).
pub fn subsample(planes: &[f32], res: usize, stride: usize) -> Vec<f32> {
    let r = res / stride;
    let c = planes.len() / (res * res);
    let mut out = Vec::with_capacity(c * r * r);
    for ch in 0..c {
        for y in 0..r {
            for x in 0..r {
                out.push(planes[ch * res * res + y * stride * res + x * stride]);
            }
        }
    }
    out
}

/// Bilinear ×`stride` upsampling taps of full-resolution texel i from an r×r map whose texel
/// j sits at full-resolution texel (j·stride): (low texel, weight) × 4.
#[inline]
pub fn upsample_taps(i: usize, res: usize, stride: usize) -> [(usize, f32); 4] {
    let r = res / stride;
    let (x, y) = (i % res, i / res);
    let tap = |p: usize| {
        let u = p as f32 / stride as f32;
        let p0 = (u.floor() as usize).min(r - 1);
        let p1 = (p0 + 1).min(r - 1);
        (p0, p1, u - p0 as f32)
    };
    let (x0, x1, fx) = tap(x);
    let (y0, y1, fy) = tap(y);
    [
        (y0 * r + x0, (1.0 - fx) * (1.0 - fy)),
        (y0 * r + x1, fx * (1.0 - fy)),
        (y1 * r + x0, (1.0 - fx) * fy),
        (y1 * r + x1, fx * fy),
    ]
}

/// Upsample an r×r RGB map to res×res (see [`upsample_taps`]).
pub fn upsample(low: &[[f32; 3]], res: usize, stride: usize, out: &mut [[f32; 3]]) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = [0.0f32; 3];
        for (j, w) in upsample_taps(i, res, stride) {
            for c in 0..3 {
                acc[c] += w * low[j][c];
            }
        }
        *o = acc;
    }
}

/// The transpose of [`upsample`]: full-resolution gradients back onto the r×r map.
pub fn upsample_adjoint(full: &[[f32; 3]], res: usize, stride: usize, low: &mut [[f32; 3]]) {
    for (i, g) in full.iter().enumerate() {
        for (j, w) in upsample_taps(i, res, stride) {
            for c in 0..3 {
                low[j][c] += w * g[c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envmap::{procedural, LightGrid};

    /// The physics base's specular term for an envmap's cell lights against the same BRDF
    /// summed over every envmap texel, at views and normals that reflect the brightest texel
    /// (a 6° sun, a softbox): the cells' parts get it within a few per cent, where one light
    /// per cell at its centroid misses a narrow lobe by a factor.
    #[test]
    fn cell_parts_shade_a_narrow_lobe_as_the_envmap_does() {
        let f0 = 0.028;
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 1_000_000) as f32 / 1e6 - 0.5
        };
        for (name, env) in
            [("sky", procedural::sky(40.0, 30.0, 6.0, 300.0, 0.3, 512)), ("studio", procedural::studio(3, 20.0, 512))]
        {
            let g = LightGrid::from_envmap(&env, 16, 32, 0.0, 1);
            let cells: Vec<usize> = (0..g.len()).collect();
            let lights = crate::nn::teacher::grid_lights(&g, &cells);
            let whole: Vec<Light> = lights
                .iter()
                .map(|l| match *l {
                    Light::Point { .. } => l.clone(),
                    Light::Directional { direction, irradiance, .. } => {
                        Light::Directional { direction, irradiance, parts: None }
                    }
                })
                .collect();
            let brightest = (0..env.data.len()).max_by(|&a, &b| env.data[a][1].total_cmp(&env.data[b][1])).unwrap();
            let src = Vec3A::from(env.texel_direction(brightest / env.width, brightest % env.width));
            for rough in [0.15f32, 0.45] {
                let (mut t2, mut e_parts, mut e_whole) = (0.0f64, 0.0f64, 0.0f64);
                let mut k = 0;
                while k < 120 {
                    let wo = Vec3A::new(rnd(), rnd(), rnd()).normalize_or_zero();
                    let n =
                        ((wo + src).normalize_or_zero() + Vec3A::new(rnd(), rnd(), rnd()) * 0.3).normalize_or_zero();
                    if n.dot(wo) < 0.05 {
                        continue;
                    }
                    k += 1;
                    let mut truth = 0.0f64;
                    for r in 0..env.height {
                        let dw = env.texel_solid_angle(r) as f64;
                        for c in 0..env.width {
                            let wi = Vec3A::from(env.texel_direction(r, c));
                            if n.dot(wi) > 0.0 {
                                let f = reflect_cos(n, wo, wi, [0.0; 3], rough, f0)[1] as f64;
                                truth += f * env.data[r * env.width + c][1] as f64 * dw;
                            }
                        }
                    }
                    let sum = |ls: &[Light]| -> f64 {
                        ls.iter()
                            .map(|l| {
                                (l.reflect(Vec3A::ZERO, n, wo, [0.0; 3], rough, f0)[1] * l.at(Vec3A::ZERO).1[1]) as f64
                            })
                            .sum()
                    };
                    t2 += truth * truth;
                    e_parts += (sum(&lights) - truth).powi(2);
                    e_whole += (sum(&whole) - truth).powi(2);
                }
                let (parts, whole) = ((e_parts / t2).sqrt(), (e_whole / t2).sqrt());
                // Measured: parts 0.041 / 0.042 on the nails (roughness 0.15), 0.016 / 0.008 on
                // the skin; whole cells 0.83 / 0.85 and 0.39 / 0.23 (sky / studio). A sun much
                // smaller than a part is one light either way (its cell's centroid is the sun).
                let bound = if rough < 0.2 { 0.12 } else { 0.05 };
                assert!(
                    parts < bound && parts < 0.35 * whole,
                    "{name}, roughness {rough}: parts {parts:.3}, whole cells {whole:.3}"
                );
            }
        }
    }
}
