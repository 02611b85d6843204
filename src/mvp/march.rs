//! Front-to-back ray marching of the posed primitives (MVP). Candidate primitives along each
//! ray come from a BVH over their world bounds (obvhs CwBvh, any-hit traversal), refined by
//! an exact ray/box slab test in each primitive's frame. Samples are taken at a fixed world
//! step, shortened to land exactly on box boundaries; at each sample the densities of all
//! boxes containing it add up (union of overlapping primitives) and colour is their
//! density-weighted mean. Compositing stops once transmittance falls below `t_min`.
//! Output: premultiplied linear RGBA and the view depth where opacity first reaches ½.

use crate::camera::Camera;
use crate::subject::primitives::PrimitivePose;
use glam::{Mat3A, Vec3A};
use obvhs::{aabb::Aabb, cwbvh::CwBvh, ray::Ray, BvhBuildParams};
use rayon::prelude::*;
use std::time::Duration;

/// Most boxes one ray may cross; the rest (farthest by entry) are ignored and counted.
pub const MAX_INTERVALS: usize = 48;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchParams {
    /// World step in metres.
    pub step: f32,
    /// Stop once transmittance falls below this.
    pub t_min: f32,
}

/// A primitive ready for marching: world→local transform and where its voxels live.
#[derive(Clone, Copy, Debug, Default)]
pub struct MarchPrim {
    pub center: Vec3A,
    /// Rows of Rᵀ scaled by 1/half: local = inv · (p − center) ∈ [−1, 1]³.
    pub inv: Mat3A,
    /// Offset of its first voxel in the voxel array.
    pub offset: u32,
    /// Occupied sub-box in local coordinates (empty space skipping).
    pub lo: Vec3A,
    pub hi: Vec3A,
}

impl MarchPrim {
    /// The marcher's view of a posed primitive whose voxels start at `offset` and whose
    /// occupied part is the local box [lo, hi], with that part's world bounds.
    pub fn from_pose(p: &PrimitivePose, offset: u32, lo: Vec3A, hi: Vec3A) -> (MarchPrim, Aabb) {
        let r = Mat3A::from(p.rotation);
        let inv = Mat3A::from_cols(r.x_axis / p.half.x, r.y_axis / p.half.y, r.z_axis / p.half.z).transpose();
        // World bounds of the occupied part of the oriented box.
        let cl = (lo + hi) * 0.5 * p.half;
        let hl = (hi - lo) * 0.5 * p.half;
        let c = p.center + r * cl;
        let e = r.x_axis.abs() * hl.x + r.y_axis.abs() * hl.y + r.z_axis.abs() * hl.z;
        (MarchPrim { center: p.center, inv, offset, lo, hi }, Aabb::new(c - e, c + e))
    }
}

/// Everything the marcher reads for one frame.
#[derive(Default)]
pub struct MarchScene {
    pub voxels: [usize; 3],
    pub prims: Vec<MarchPrim>,
    /// (r, g, b, σ) per voxel, σ in 1/m of world space.
    pub data: Vec<[f32; 4]>,
    pub bvh: Option<CwBvh>,
    aabbs: Vec<Aabb>,
}

impl MarchScene {
    pub fn new(voxels: [usize; 3]) -> MarchScene {
        MarchScene { voxels, prims: Vec::new(), data: Vec::new(), bvh: None, aabbs: Vec::new() }
    }

    /// Set the primitives (poses, voxel offsets, occupied local bounds) and build the BVH
    /// over their occupied world bounds.
    pub fn set_prims(&mut self, poses: impl Iterator<Item = (PrimitivePose, u32, [Vec3A; 2])>) {
        self.prims.clear();
        self.aabbs.clear();
        for (p, offset, [lo, hi]) in poses {
            let (m, aabb) = MarchPrim::from_pose(&p, offset, lo, hi);
            self.prims.push(m);
            self.aabbs.push(aabb);
        }
        self.bvh = if self.aabbs.is_empty() {
            None
        } else {
            let mut dt = Duration::ZERO;
            Some(obvhs::cwbvh::builder::build_cwbvh(&self.aabbs, BvhBuildParams::very_fast_build(), &mut dt))
        };
    }

    /// Trilinear corners of primitive `p` at local coordinates l ∈ [−1, 1]³: voxel indices
    /// and weights (summing to 1).
    #[inline(always)]
    fn corners(&self, p: &MarchPrim, l: Vec3A) -> ([u32; 8], [f32; 8]) {
        let [sx, sy, sz] = self.voxels;
        let g = (l * 0.5 + 0.5) * Vec3A::new(sx as f32, sy as f32, sz as f32) - 0.5;
        let g = g.clamp(Vec3A::ZERO, Vec3A::new(sx as f32 - 1.0, sy as f32 - 1.0, sz as f32 - 1.0));
        let (x0, y0, z0) = (g.x as usize, g.y as usize, g.z as usize);
        let (x1, y1, z1) = ((x0 + 1).min(sx - 1), (y0 + 1).min(sy - 1), (z0 + 1).min(sz - 1));
        let f = g - Vec3A::new(x0 as f32, y0 as f32, z0 as f32);
        let base = p.offset as usize;
        let at = |x: usize, y: usize, z: usize| (base + (z * sy + y) * sx + x) as u32;
        let (gx, gy, gz) = (1.0 - f.x, 1.0 - f.y, 1.0 - f.z);
        (
            [
                at(x0, y0, z0),
                at(x1, y0, z0),
                at(x0, y1, z0),
                at(x1, y1, z0),
                at(x0, y0, z1),
                at(x1, y0, z1),
                at(x0, y1, z1),
                at(x1, y1, z1),
            ],
            [
                gx * gy * gz,
                f.x * gy * gz,
                gx * f.y * gz,
                f.x * f.y * gz,
                gx * gy * f.z,
                f.x * gy * f.z,
                gx * f.y * f.z,
                f.x * f.y * f.z,
            ],
        )
    }
}

/// What one ray accumulates: the marcher finds the samples and their compositing weights;
/// a `Shader` turns a primitive's sample into density plus something to accumulate.
pub trait Shader {
    type Sample: Copy + Default;
    /// Density (1/m) and the per-primitive payload at local coordinates `l` of `p`.
    fn sample(&self, scene: &MarchScene, p: &MarchPrim, l: Vec3A) -> (f32, Self::Sample);
    /// Add `w · payload`, where `w` = transmittance · alpha · σ_p / Σσ (density-weighted mean
    /// of the overlapping boxes' colours, composited front to back).
    fn accumulate(&mut self, w: f32, s: &Self::Sample);
}

/// Trilinear RGB: the ordinary colour march.
struct Rgb([f32; 3]);

impl Shader for Rgb {
    type Sample = [f32; 3];
    #[inline(always)]
    fn sample(&self, scene: &MarchScene, p: &MarchPrim, l: Vec3A) -> (f32, [f32; 3]) {
        let (idx, w) = scene.corners(p, l);
        let mut acc = [0.0f32; 4];
        for k in 0..8 {
            let v = scene.data[idx[k] as usize];
            for c in 0..4 {
                acc[c] += w[k] * v[c];
            }
        }
        (acc[3], [acc[0], acc[1], acc[2]])
    }
    #[inline(always)]
    fn accumulate(&mut self, w: f32, s: &[f32; 3]) {
        for c in 0..3 {
            self.0[c] += w * s[c];
        }
    }
}

/// Linear colour weights: rgb = Σ w_v · colour[v] over voxels v (geometry fixed, so a march
/// is a linear map from colour volumes to pixels; training uses it and its transpose).
pub struct Weights<'a> {
    pub out: &'a mut Vec<(u32, f32)>,
}

impl Shader for Weights<'_> {
    type Sample = ([u32; 8], [f32; 8]);
    #[inline(always)]
    fn sample(&self, scene: &MarchScene, p: &MarchPrim, l: Vec3A) -> (f32, Self::Sample) {
        let (idx, w) = scene.corners(p, l);
        let mut sig = 0.0;
        for k in 0..8 {
            sig += w[k] * scene.data[idx[k] as usize][3];
        }
        (sig, (idx, w))
    }
    #[inline(always)]
    fn accumulate(&mut self, w: f32, s: &Self::Sample) {
        for k in 0..8 {
            if s.1[k] > 0.0 {
                self.out.push((s.0[k], w * s.1[k]));
            }
        }
    }
}

/// Output image: premultiplied linear RGBA and view depth (0 where nothing was hit).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<[f32; 4]>,
    pub depth: Vec<f32>,
}

impl Image {
    pub fn resize(&mut self, width: usize, height: usize) {
        self.width = width;
        self.height = height;
        self.rgba.resize(width * height, [0.0; 4]);
        self.depth.resize(width * height, 0.0);
    }
}

#[derive(Clone, Copy)]
struct Interval {
    t0: f32,
    t1: f32,
    prim: u32,
}

/// March one ray; returns (premultiplied rgba, distance along the ray where opacity
/// reached ½ or 0).
pub fn march_ray(scene: &MarchScene, origin: Vec3A, dir: Vec3A, params: &MarchParams) -> ([f32; 4], f32) {
    let mut rgb = Rgb([0.0; 3]);
    let (alpha, depth) = march_with(scene, origin, dir, params, &mut rgb);
    ([rgb.0[0], rgb.0[1], rgb.0[2], alpha], depth)
}

/// The marcher proper: finds the samples along the ray and hands each, with its compositing
/// weight, to `shader`; returns (alpha, distance where opacity reached ½ or 0).
pub fn march_with<S: Shader>(
    scene: &MarchScene,
    origin: Vec3A,
    dir: Vec3A,
    params: &MarchParams,
    shader: &mut S,
) -> (f32, f32) {
    let Some(bvh) = &scene.bvh else {
        return (0.0, 0.0);
    };
    let mut iv = [Interval { t0: 0.0, t1: 0.0, prim: 0 }; MAX_INTERVALS];
    let mut n = 0usize;
    let ray = Ray::new(origin, dir, 0.0, f32::INFINITY);
    bvh.ray_traverse_anyhit(ray, |_, id| {
        let pi = bvh.primitive_indices[id];
        let p = &scene.prims[pi as usize];
        let o = p.inv * (origin - p.center);
        let d = p.inv * dir;
        // Slab test against the occupied part of [−1, 1]³ in local space.
        let inv_d = d.recip();
        let a = (p.lo - o) * inv_d;
        let b = (p.hi - o) * inv_d;
        let t0 = a.min(b).max_element().max(0.0);
        let t1 = a.max(b).min_element();
        if t1 > t0 && n < MAX_INTERVALS {
            iv[n] = Interval { t0, t1, prim: pi };
            n += 1;
        }
    });
    if n == 0 {
        return (0.0, 0.0);
    }
    let iv = &mut iv[..n];
    iv.sort_unstable_by(|a, b| a.t0.total_cmp(&b.t0));
    let mut t = iv[0].t0;
    let mut trans = 1.0f32;
    let mut depth = 0.0f32;
    let mut first = 0usize; // intervals before this have ended
    let mut samples = [(0.0f32, S::Sample::default()); MAX_INTERVALS];
    loop {
        while first < n && iv[first].t1 <= t {
            first += 1;
        }
        if first == n {
            break;
        }
        // Next event: end of an active box or start of an inactive one.
        let mut next = t + params.step;
        let mut any_active = false;
        for it in &iv[first..] {
            if it.t0 > t {
                next = next.min(it.t0);
                break;
            }
            if it.t1 > t {
                any_active = true;
                next = next.min(it.t1);
            }
        }
        if !any_active {
            // Gap between boxes: jump to the next entry.
            match iv[first..].iter().filter(|it| it.t0 > t).map(|it| it.t0).reduce(f32::min) {
                Some(t0) => {
                    t = t0;
                    continue;
                }
                None => break,
            }
        }
        let dt = next - t;
        let tm = t + 0.5 * dt;
        let pos = origin + dir * tm;
        let mut sig = 0.0f32;
        let mut ns = 0usize;
        for it in &iv[first..] {
            if it.t0 > tm {
                break;
            }
            if it.t1 <= tm {
                continue;
            }
            let p = &scene.prims[it.prim as usize];
            let (sp, payload) = shader.sample(scene, p, p.inv * (pos - p.center));
            if sp > 0.0 {
                sig += sp;
                samples[ns] = (sp, payload);
                ns += 1;
            }
        }
        if sig > 0.0 {
            let alpha = 1.0 - (-sig * dt).exp();
            let w = trans * alpha / sig;
            for (sp, payload) in &samples[..ns] {
                shader.accumulate(w * sp, payload);
            }
            let before = trans;
            trans *= 1.0 - alpha;
            if before > 0.5 && trans <= 0.5 {
                depth = tm;
            }
            if trans < params.t_min {
                break;
            }
        }
        t = next;
    }
    (1.0 - trans, depth)
}

/// March every pixel of `camera` into `out` (rows in parallel).
pub fn march(scene: &MarchScene, camera: &Camera, params: &MarchParams, out: &mut Image) {
    let (w, h) = (camera.width as usize, camera.height as usize);
    out.resize(w, h);
    let fwd = -camera.world_from_cam.matrix3.z_axis;
    out.rgba.par_chunks_mut(w).zip(out.depth.par_chunks_mut(w)).enumerate().for_each(|(y, (rgba, depth))| {
        for x in 0..w {
            let (o, d) = camera.ray(x as f32 + 0.5, y as f32 + 0.5);
            let (c, t) = march_ray(scene, o, d, params);
            rgba[x] = c;
            depth[x] = if t > 0.0 { t * d.dot(fwd) } else { 0.0 };
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    fn slab_scene(sigma: f32, half_z: f32) -> MarchScene {
        let mut s = MarchScene::new([4, 4, 4]);
        s.data = vec![[0.5, 0.25, 1.0, sigma]; 64];
        s.set_prims(std::iter::once((
            PrimitivePose { center: Vec3A::ZERO, rotation: Mat3::IDENTITY, half: Vec3A::new(1.0, 1.0, half_z) },
            0,
            [Vec3A::NEG_ONE, Vec3A::ONE],
        )));
        s
    }

    #[test]
    fn slab_transmittance_matches_beer_lambert() {
        for (sigma, d) in [(5.0f32, 0.2f32), (40.0, 0.05), (1.0, 1.0), (200.0, 0.01)] {
            let s = slab_scene(sigma, d / 2.0);
            let (c, t) =
                march_ray(&s, Vec3A::new(0.1, -0.2, 5.0), Vec3A::NEG_Z, &MarchParams { step: 0.0037, t_min: 1e-6 });
            let expect = 1.0 - (-sigma * d).exp();
            assert!((c[3] - expect).abs() <= 0.01 * expect, "σ={sigma} d={d}: {} vs {expect}", c[3]);
            // Premultiplied colour = alpha × voxel colour.
            assert!((c[0] - 0.5 * c[3]).abs() < 1e-4 && (c[2] - c[3]).abs() < 1e-4);
            if expect > 0.5 {
                let t_half = 5.0 - d / 2.0 + (2.0f32).ln() / sigma;
                assert!((t - t_half).abs() < 0.0037, "depth {t} vs {t_half}");
            }
        }
    }

    #[test]
    fn rays_that_miss_are_empty() {
        let s = slab_scene(10.0, 0.1);
        let (c, t) = march_ray(&s, Vec3A::new(3.0, 0.0, 5.0), Vec3A::NEG_Z, &MarchParams { step: 0.01, t_min: 1e-3 });
        assert_eq!((c, t), ([0.0; 4], 0.0));
    }

    #[test]
    fn overlapping_boxes_add_density() {
        let mut s = MarchScene::new([2, 2, 2]);
        s.data = vec![[1.0, 0.0, 0.0, 3.0]; 8];
        s.data.extend(vec![[0.0, 0.0, 1.0, 1.0]; 8]);
        let pose = PrimitivePose { center: Vec3A::ZERO, rotation: Mat3::IDENTITY, half: Vec3A::splat(0.5) };
        let b = [Vec3A::NEG_ONE, Vec3A::ONE];
        s.set_prims([(pose, 0, b), (pose, 8, b)].into_iter());
        let (c, _) = march_ray(&s, Vec3A::new(0.0, 0.0, 2.0), Vec3A::NEG_Z, &MarchParams { step: 0.01, t_min: 1e-6 });
        let expect = 1.0 - (-4.0f32).exp();
        assert!((c[3] - expect).abs() < 1e-3);
        assert!((c[0] / c[3] - 0.75).abs() < 1e-3 && (c[2] / c[3] - 0.25).abs() < 1e-3);
    }
}
