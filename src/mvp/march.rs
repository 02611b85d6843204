//! Front-to-back ray marching of the posed primitives (MVP). Candidate primitives along a
//! ray are refined by an exact ray/box slab test in each primitive's frame. Samples are taken
//! at a fixed world step, shortened to land exactly on box boundaries; at each sample the
//! densities of all boxes containing it add up (union of overlapping primitives) and colour
//! is their density-weighted mean. Compositing stops once transmittance falls below `t_min`.
//! Output: premultiplied linear RGBA and the view depth where opacity first reaches ½.
//!
//! **Where the candidates come from.** A ray from anywhere ([`march_ray`], [`march_with`]:
//! shadow rays, training's linear maps) asks a BVH over the boxes' world bounds (obvhs CwBvh,
//! any-hit traversal). A camera's image ([`march`]) shares one origin across its pixels, so
//! each box is projected once per view instead: its eight corners give the screen rectangle
//! it can cover, the boxes are binned into [`TILE`]² pixel tiles, and a pixel tests the boxes
//! of its tile. The slab test's ray-independent half (the camera in the box's frame) is
//! computed once per box. Both give a ray the same intervals, kept and ordered by (entry,
//! primitive), so a pixel of [`march`] equals [`march_ray`] on its ray to the bit (tested);
//! at 256² the tiles take the candidate search from most of the march's time to a small part
//! of it (`relit bench`, the march stage).
//!
//! **Bent boxes.** A box's content may be sheared along its z axis by its pose's bend
//! Δ(u, v) (`subject::primitives`): a sample at local (u, v, w) reads the rest voxels at
//! (u, v, w − Δ(u, v)) ([`MarchPrim::local`]), and sees nothing where that leaves the
//! occupied voxels. The slab test, the tiles and the BVH use the occupied box grown along z by
//! Δ's range over it, so they still find every box a ray can meet.

use crate::camera::Camera;
use crate::subject::primitives::{quadratic, quadratic_range, PrimitivePose, MAX_BEND};
use glam::{Mat3A, Vec3A};
use obvhs::{aabb::Aabb, cwbvh::CwBvh, ray::Ray, BvhBuildParams};
use rayon::prelude::*;
use std::sync::OnceLock;
use std::time::Duration;

/// Most boxes one ray may cross; beyond it the farthest by (entry, primitive) are ignored.
pub const MAX_INTERVALS: usize = 48;

/// Pixels per side of the screen tiles a camera's march bins the boxes into.
pub const TILE: usize = 8;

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
    /// Occupied sub-box in local coordinates (empty space skipping), grown along z by the
    /// bend's range: where the ray can meet the sheared content.
    pub lo: Vec3A,
    pub hi: Vec3A,
    /// The pose's bend Δ(u, v) ([`crate::subject::primitives::quadratic`]), zero when rigid.
    pub bend: [f32; 6],
    /// The occupied z range of the rest voxels, which a sheared sample must fall in.
    pub rest_z: [f32; 2],
    /// The (u₀, u₁, v₀, v₁) rectangle Δ is read in ([`PrimitivePose::bend_box`]).
    pub bend_box: [f32; 4],
    /// Whether `bend` is not zero.
    pub bent: bool,
}

impl MarchPrim {
    /// The marcher's view of a posed primitive whose voxels start at `offset` and whose
    /// occupied part is the local box [lo, hi], with that part's world bounds.
    pub fn from_pose(p: &PrimitivePose, offset: u32, lo: Vec3A, hi: Vec3A) -> (MarchPrim, Aabb) {
        let r = Mat3A::from(p.rotation);
        let inv = Mat3A::from_cols(r.x_axis / p.half.x, r.y_axis / p.half.y, r.z_axis / p.half.z).transpose();
        let rest_z = [lo.z, hi.z];
        let (mut bend, (mut dlo, mut dhi)) = (p.bend, (0.0, 0.0));
        let [u0, u1, v0, v1] = p.bend_box;
        if bend != [0.0; 6] && hi.x > lo.x && hi.y > lo.y && u0 <= u1 && v0 <= v1 {
            // Δ's range over the occupied part, read with (u, v) clamped to the fit's box.
            let (a, b) = (glam::Vec2::new(u0, v0), glam::Vec2::new(u1, v1));
            let (rlo, rhi) = (lo.truncate().clamp(a, b), hi.truncate().clamp(a, b));
            (dlo, dhi) = quadratic_range(&bend, rlo, rhi);
            let reach = dlo.abs().max(dhi.abs());
            if reach.is_nan() || reach > MAX_BEND {
                let f = if reach.is_finite() { MAX_BEND / reach } else { 0.0 };
                bend = bend.map(|c| c * f);
                (dlo, dhi) = (dlo * f, dhi * f);
            }
        } else {
            bend = [0.0; 6];
        }
        let lo = Vec3A::new(lo.x, lo.y, lo.z + dlo);
        let hi = Vec3A::new(hi.x, hi.y, hi.z + dhi);
        // World bounds of the occupied part of the oriented box.
        let cl = (lo + hi) * 0.5 * p.half;
        let hl = (hi - lo) * 0.5 * p.half;
        let c = p.center + r * cl;
        let e = r.x_axis.abs() * hl.x + r.y_axis.abs() * hl.y + r.z_axis.abs() * hl.z;
        let bend_box = if bend == [0.0; 6] { [0.0; 4] } else { p.bend_box };
        let bent = bend != [0.0; 6];
        (MarchPrim { center: p.center, inv, offset, lo, hi, bend, rest_z, bend_box, bent }, Aabb::new(c - e, c + e))
    }

    /// The rest-voxel coordinates of world point `pos`: its local coordinates with the bend
    /// undone (w − Δ(u, v)); `None` where the shear takes it off the occupied voxels.
    #[inline(always)]
    pub fn local(&self, pos: Vec3A) -> Option<Vec3A> {
        let mut l = self.inv * (pos - self.center);
        if self.bent {
            let [u0, u1, v0, v1] = self.bend_box;
            l.z -= quadratic(&self.bend, l.x.clamp(u0, u1), l.y.clamp(v0, v1));
            if !(l.z >= self.rest_z[0] && l.z <= self.rest_z[1]) {
                return None;
            }
        }
        Some(l)
    }
}

/// Everything the marcher reads for one frame.
#[derive(Default)]
pub struct MarchScene {
    pub voxels: [usize; 3],
    pub prims: Vec<MarchPrim>,
    /// (r, g, b, σ) per voxel, σ in 1/m of world space.
    pub data: Vec<[f32; 4]>,
    /// The BVH over `aabbs`, built when a ray from anywhere first asks for it (a camera's
    /// march uses screen tiles instead and never does).
    bvh: OnceLock<Option<CwBvh>>,
    aabbs: Vec<Aabb>,
}

impl MarchScene {
    pub fn new(voxels: [usize; 3]) -> MarchScene {
        MarchScene { voxels, prims: Vec::new(), data: Vec::new(), bvh: OnceLock::new(), aabbs: Vec::new() }
    }

    /// Set the primitives (poses, voxel offsets, occupied local bounds) and their occupied
    /// world bounds (the BVH over them is built when first needed).
    pub fn set_prims(&mut self, poses: impl Iterator<Item = (PrimitivePose, u32, [Vec3A; 2])>) {
        self.prims.clear();
        self.aabbs.clear();
        for (p, offset, [lo, hi]) in poses {
            let (m, aabb) = MarchPrim::from_pose(&p, offset, lo, hi);
            self.prims.push(m);
            self.aabbs.push(aabb);
        }
        self.bvh = OnceLock::new();
    }

    /// The BVH over the occupied world bounds (built on first use; `None` without boxes).
    fn bvh(&self) -> Option<&CwBvh> {
        self.bvh
            .get_or_init(|| {
                (!self.aabbs.is_empty()).then(|| {
                    let mut dt = Duration::ZERO;
                    obvhs::cwbvh::builder::build_cwbvh(&self.aabbs, BvhBuildParams::very_fast_build(), &mut dt)
                })
            })
            .as_ref()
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
    let Some(bvh) = scene.bvh() else {
        return (0.0, 0.0);
    };
    let mut iv = [Interval { t0: 0.0, t1: 0.0, prim: 0 }; MAX_INTERVALS];
    let mut n = 0usize;
    let ray = Ray::new(origin, dir, 0.0, f32::INFINITY);
    bvh.ray_traverse_anyhit(ray, |_, id| {
        let pi = bvh.primitive_indices[id];
        let p = &scene.prims[pi as usize];
        let o = p.inv * (origin - p.center);
        if let Some((t0, t1)) = slab(p, p.lo - o, p.hi - o, dir) {
            keep(&mut iv, &mut n, Interval { t0, t1, prim: pi });
        }
    });
    walk(scene, origin, dir, params, &mut iv[..n], shader)
}

/// The slab test against the occupied part of a box in its local frame, given that part's
/// corners relative to the ray's origin there (`lo − o`, `hi − o`): the ray's (entry, exit)
/// distances if it crosses that part ahead of its origin.
#[inline(always)]
fn slab(p: &MarchPrim, lo_o: Vec3A, hi_o: Vec3A, dir: Vec3A) -> Option<(f32, f32)> {
    let d = p.inv * dir;
    let inv_d = d.recip();
    let a = lo_o * inv_d;
    let b = hi_o * inv_d;
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element();
    (t1 > t0).then_some((t0, t1))
}

/// Whether interval `a` comes before `b`: by entry, then by primitive (the order the walk
/// takes them in, whatever order they were found in).
#[inline(always)]
fn before(a: &Interval, b: &Interval) -> bool {
    a.t0 < b.t0 || (a.t0 == b.t0 && a.prim < b.prim)
}

/// Add `it` to the `n` intervals found so far, keeping the [`MAX_INTERVALS`] first by
/// [`before`] (a full list drops its last one for a nearer interval).
#[inline(always)]
fn keep(iv: &mut [Interval; MAX_INTERVALS], n: &mut usize, it: Interval) {
    if *n < MAX_INTERVALS {
        iv[*n] = it;
        *n += 1;
        return;
    }
    let mut last = 0;
    for k in 1..MAX_INTERVALS {
        if before(&iv[last], &iv[k]) {
            last = k;
        }
    }
    if before(&it, &iv[last]) {
        iv[last] = it;
    }
}

/// The walk along one ray through its intervals (in any order; sorted here).
fn walk<S: Shader>(
    scene: &MarchScene,
    origin: Vec3A,
    dir: Vec3A,
    params: &MarchParams,
    iv: &mut [Interval],
    shader: &mut S,
) -> (f32, f32) {
    let n = iv.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    iv.sort_unstable_by(|a, b| a.t0.total_cmp(&b.t0).then(a.prim.cmp(&b.prim)));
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
            let Some(l) = p.local(pos) else { continue };
            let (sp, payload) = shader.sample(scene, p, l);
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

/// [`march`] with each pixel's candidates from the BVH ([`march_ray`]) instead of the view's
/// tiles: the same image, to the bit; `relit bench` times the two against each other.
pub fn march_by_bvh(scene: &MarchScene, camera: &Camera, params: &MarchParams, out: &mut Image) {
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

/// The boxes of one view binned by the screen tiles they can cover (see the module docs).
/// The GPU's camera march (`gpu/march.wgsl`) reads the same bins, uploaded.
pub struct ViewBins {
    /// Tiles per row: [`TILE`]-pixel tiles cover the image, the last row and column partly.
    pub tiles_x: usize,
    /// Per tile (row-major), its boxes' range in `items`; tiles + 1 entries.
    pub start: Vec<u32>,
    /// Box indices, ascending within each tile.
    pub items: Vec<u32>,
    /// Per box, the occupied part's corners relative to the camera in the box's frame.
    rel: Vec<[Vec3A; 2]>,
}

impl ViewBins {
    /// Bin `prims` (a [`MarchScene`]'s boxes, in its order) by the tiles of `camera`.
    pub fn new(prims: &[MarchPrim], camera: &Camera) -> ViewBins {
        let (w, h) = (camera.width as usize, camera.height as usize);
        let (tiles_x, tiles_y) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let origin = camera.world_from_cam.translation;
        let cam_from_world = camera.world_from_cam.inverse();
        let mut rel = Vec::with_capacity(prims.len());
        // Each box's tile rectangle [x0, x1] × [y0, y1] (inclusive).
        let mut rects = Vec::with_capacity(prims.len());
        for p in prims {
            let o = p.inv * (origin - p.center);
            rel.push([p.lo - o, p.hi - o]);
            rects.push(tile_rect(p, camera, &cam_from_world, tiles_x, tiles_y));
        }
        let tiles = tiles_x * tiles_y;
        let mut start = vec![0u32; tiles + 1];
        for &[x0, x1, y0, y1] in &rects {
            for ty in y0..=y1 {
                for tx in x0..=x1 {
                    start[ty * tiles_x + tx + 1] += 1;
                }
            }
        }
        for t in 0..tiles {
            start[t + 1] += start[t];
        }
        let mut at: Vec<u32> = start[..tiles].to_vec();
        let mut items = vec![0u32; start[tiles] as usize];
        for (pi, &[x0, x1, y0, y1]) in rects.iter().enumerate() {
            for ty in y0..=y1 {
                for tx in x0..=x1 {
                    let c = &mut at[ty * tiles_x + tx];
                    items[*c as usize] = pi as u32;
                    *c += 1;
                }
            }
        }
        ViewBins { tiles_x, start, items, rel }
    }
}

/// The tiles (x0, x1, y0, y1, inclusive) whose pixel centres' rays can cross the occupied
/// part of `p`: the bounds of its eight corners projected, widened by a pixel; every tile
/// where a corner lies at or behind the camera's plane.
fn tile_rect(p: &MarchPrim, camera: &Camera, cam_from_world: &glam::Affine3A, tx: usize, ty: usize) -> [usize; 4] {
    let all = [0, tx - 1, 0, ty - 1];
    let local_to_world = p.inv.inverse();
    let (mut u0, mut u1, mut v0, mut v1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
    for k in 0..8 {
        let l = Vec3A::new(
            if k & 1 == 0 { p.lo.x } else { p.hi.x },
            if k & 2 == 0 { p.lo.y } else { p.hi.y },
            if k & 4 == 0 { p.lo.z } else { p.hi.z },
        );
        let c = cam_from_world.transform_point3a(p.center + local_to_world * l);
        // At or behind the camera's plane (or not a number): the box may cover any pixel.
        if c.z.is_nan() || c.z >= -1e-6 {
            return all;
        }
        let (u, v) = (camera.cx + camera.fx * c.x / -c.z, camera.cy - camera.fy * c.y / -c.z);
        (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
    }
    if !(u0.is_finite() && u1.is_finite() && v0.is_finite() && v1.is_finite()) {
        return all;
    }
    // Pixel x's centre is x + 0.5: the pixels within a pixel of [u0, u1].
    let (w, h) = (camera.width as f32, camera.height as f32);
    if u1 < -1.0 || v1 < -1.0 || u0 > w + 1.0 || v0 > h + 1.0 {
        return [1, 0, 1, 0]; // an empty range: no tile
    }
    let px = |u: f32, n: f32| (u - 0.5).clamp(0.0, n - 1.0) as usize;
    let (x0, x1) = (px(u0 - 1.0, w) / TILE, px(u1 + 1.0, w) / TILE);
    let (y0, y1) = (px(v0 - 1.0, h) / TILE, px(v1 + 1.0, h) / TILE);
    [x0, x1.min(tx - 1), y0, y1.min(ty - 1)]
}

/// March every pixel of `camera` into `out` (rows in parallel), the candidates from the
/// view's tiles (see the module docs).
pub fn march(scene: &MarchScene, camera: &Camera, params: &MarchParams, out: &mut Image) {
    let (w, h) = (camera.width as usize, camera.height as usize);
    out.resize(w, h);
    let fwd = -camera.world_from_cam.matrix3.z_axis;
    let bins = ViewBins::new(&scene.prims, camera);
    out.rgba.par_chunks_mut(w).zip(out.depth.par_chunks_mut(w)).enumerate().for_each(|(y, (rgba, depth))| {
        let mut iv = [Interval { t0: 0.0, t1: 0.0, prim: 0 }; MAX_INTERVALS];
        let row = (y / TILE) * bins.tiles_x;
        for x in 0..w {
            let (o, d) = camera.ray(x as f32 + 0.5, y as f32 + 0.5);
            let t = row + x / TILE;
            let mut n = 0usize;
            for &pi in &bins.items[bins.start[t] as usize..bins.start[t + 1] as usize] {
                let [lo_o, hi_o] = bins.rel[pi as usize];
                if let Some((t0, t1)) = slab(&scene.prims[pi as usize], lo_o, hi_o, d) {
                    keep(&mut iv, &mut n, Interval { t0, t1, prim: pi });
                }
            }
            let mut rgb = Rgb([0.0; 3]);
            let (alpha, t) = walk(scene, o, d, params, &mut iv[..n], &mut rgb);
            rgba[x] = [rgb.0[0], rgb.0[1], rgb.0[2], alpha];
            depth[x] = if t > 0.0 { t * d.dot(fwd) } else { 0.0 };
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    fn slab_scene(sigma: f32, half_z: f32) -> MarchScene {
        bent_slab(sigma, half_z, [0.0; 6])
    }

    /// A uniform slab of half thickness `half_z` whose content is sheared by `bend`, read
    /// over the whole box.
    fn bent_slab(sigma: f32, half_z: f32, bend: [f32; 6]) -> MarchScene {
        let mut s = MarchScene::new([4, 4, 4]);
        s.data = vec![[0.5, 0.25, 1.0, sigma]; 64];
        s.set_prims(std::iter::once((
            PrimitivePose {
                center: Vec3A::ZERO,
                rotation: Mat3::IDENTITY,
                half: Vec3A::new(1.0, 1.0, half_z),
                bend,
                bend_box: [-1.0, 1.0, -1.0, 1.0],
            },
            0,
            [Vec3A::NEG_ONE, Vec3A::ONE],
        )));
        s
    }

    /// A bent slab's surface follows its bend: a constant Δ moves it along the box's z by
    /// Δ · half, a curved one lifts it by c₃u² at u; a sample the shear takes off the rest
    /// voxels sees nothing (no smear of the edge voxels).
    #[test]
    fn a_bent_slab_follows_its_bend() {
        let (sigma, half_z) = (400.0f32, 0.05f32);
        let params = MarchParams { step: 0.0005, t_min: 1e-6 };
        let bent = |bend: [f32; 6]| bent_slab(sigma, half_z, bend);
        let front = |s: &MarchScene, x: f32| {
            let (c, t) = march_ray(s, Vec3A::new(x, 0.1, 5.0), Vec3A::NEG_Z, &params);
            assert!(c[3] > 0.99, "x = {x}: alpha {}", c[3]);
            5.0 - t + (2.0f32).ln() / sigma
        };
        let flat = bent([0.0; 6]);
        assert!((front(&flat, 0.3) - half_z).abs() < 1e-3, "{}", front(&flat, 0.3));
        let lifted = bent([0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((front(&lifted, 0.3) - 1.5 * half_z).abs() < 1e-3, "{}", front(&lifted, 0.3));
        // The box grew to hold it: its occupied z range reaches 1.5.
        assert!((lifted.prims[0].hi.z - 1.5).abs() < 1e-6 && (lifted.prims[0].lo.z + 0.5).abs() < 1e-6);
        let curved = bent([0.0, 0.0, 0.0, -0.8, 0.0, 0.0]);
        for x in [0.0f32, 0.5, -0.9] {
            let want = half_z * (1.0 - 0.8 * x * x);
            assert!((front(&curved, x) - want).abs() < 1e-3, "x = {x}: {} vs {want}", front(&curved, x));
        }
        // Through the lifted slab from below: the back face moved up too, the rest voxels'
        // bottom edge is not stretched down to the grown box's floor.
        let (c, t) = march_ray(&lifted, Vec3A::new(0.3, 0.1, -5.0), Vec3A::Z, &params);
        assert!(c[3] > 0.99);
        let back = t - 5.0 - (2.0f32).ln() / sigma;
        assert!((back + 0.5 * half_z).abs() < 1e-3, "{back}");
        // A bend beyond MAX_BEND over the box is scaled down to it.
        let far = bent([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((far.prims[0].bend[0] - MAX_BEND).abs() < 1e-6);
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

    /// A small deterministic generator (xorshift), values in [0, 1).
    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn range(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * self.f()
        }
    }

    /// Random rotated boxes with random voxels (a quarter of them empty) and random occupied
    /// sub-boxes; then `stack` boxes threaded on the z axis (more than a ray may keep), and a
    /// large box around the point (0, 0, 0.3).
    fn random_scene(rng: &mut Rng, boxes: usize, stack: usize) -> (MarchScene, Vec<(PrimitivePose, u32, [Vec3A; 2])>) {
        let voxels = [4usize, 4, 4];
        let per = 64;
        let mut s = MarchScene::new(voxels);
        let mut poses = Vec::new();
        let mut push = |rng: &mut Rng, s: &mut MarchScene, center: Vec3A, half: Vec3A, sub: bool| {
            let axis =
                Vec3A::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize_or(Vec3A::Z);
            let rotation = Mat3::from_axis_angle(axis.into(), rng.range(0.0, std::f32::consts::TAU));
            let (lo, hi) = if sub {
                let a = Vec3A::new(rng.range(-1.0, 0.0), rng.range(-1.0, 0.0), rng.range(-1.0, 0.0));
                (a, a + Vec3A::new(rng.range(0.3, 1.0), rng.range(0.3, 1.0), rng.range(0.3, 1.0)))
            } else {
                (Vec3A::NEG_ONE, Vec3A::ONE)
            };
            let offset = (poses.len() * per) as u32;
            // Half the sub-boxes bend (the slab test then meets their grown z range).
            let bend = if sub && rng.f() < 0.5 { std::array::from_fn(|_| rng.range(-0.3, 0.3)) } else { [0.0; 6] };
            poses.push((
                PrimitivePose { center, rotation, half, bend, bend_box: [-0.8, 0.9, -1.0, 0.7] },
                offset,
                [lo, hi],
            ));
            for _ in 0..per {
                let sigma = if rng.f() < 0.25 { 0.0 } else { rng.range(0.0, 300.0) };
                s.data.push([rng.f(), rng.f(), rng.f(), sigma]);
            }
        };
        for _ in 0..boxes {
            let c = Vec3A::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
            let h = Vec3A::new(rng.range(0.004, 0.04), rng.range(0.004, 0.04), rng.range(0.002, 0.02));
            push(rng, &mut s, c, h, true);
        }
        for k in 0..stack {
            let c =
                Vec3A::new(rng.range(-0.002, 0.002), rng.range(-0.002, 0.002), -0.1 + 0.2 * k as f32 / stack as f32);
            push(rng, &mut s, c, Vec3A::new(0.01, 0.01, 0.003), false);
        }
        push(rng, &mut s, Vec3A::new(0.0, 0.0, 0.3), Vec3A::splat(0.05), false);
        s.set_prims(poses.clone().into_iter());
        (s, poses)
    }

    /// A camera's march (candidates from its screen tiles) equals `march_ray` (candidates from
    /// the BVH) on every pixel's ray, to the bit: views from outside, from the side, from
    /// inside a box and with boxes behind the camera, at a size that is not a whole number
    /// of tiles, with pixels that cross more boxes than a ray keeps.
    #[test]
    fn tiles_find_the_boxes_the_bvh_finds() {
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let (scene, _) = random_scene(&mut rng, 300, 60);
        let params = MarchParams { step: 0.002, t_min: 1e-3 };
        let eyes = [(0.0, 0.0, 0.6), (0.4, 0.2, 0.3), (-0.05, 0.45, -0.2), (0.0, 0.01, 0.3), (0.0, 0.0, 0.05)];
        let mut crowded = 0;
        for (k, e) in eyes.into_iter().enumerate() {
            let eye = glam::Vec3::from(e);
            let target = if k == 3 { glam::Vec3::new(0.0, 0.0, -1.0) } else { glam::Vec3::ZERO };
            let cam = Camera::look_at(eye, target, glam::Vec3::Y, 50.0, 61, 44).unwrap();
            let mut img = Image::default();
            march(&scene, &cam, &params, &mut img);
            let fwd = -cam.world_from_cam.matrix3.z_axis;
            let mut hit = 0;
            for y in 0..44 {
                for x in 0..61 {
                    let (o, d) = cam.ray(x as f32 + 0.5, y as f32 + 0.5);
                    let (c, t) = march_ray(&scene, o, d, &params);
                    let depth = if t > 0.0 { t * d.dot(fwd) } else { 0.0 };
                    let i = y * 61 + x;
                    assert_eq!(img.rgba[i].map(f32::to_bits), c.map(f32::to_bits), "view {k} pixel ({x}, {y})");
                    assert_eq!(img.depth[i].to_bits(), depth.to_bits(), "view {k} pixel ({x}, {y}) depth");
                    hit += usize::from(c[3] > 0.0);
                    let boxes = scene
                        .prims
                        .iter()
                        .filter(|p| {
                            let l = p.inv * (o - p.center);
                            slab(p, p.lo - l, p.hi - l, d).is_some()
                        })
                        .count();
                    crowded += usize::from(boxes > MAX_INTERVALS);
                }
            }
            assert!(hit > 100, "view {k}: only {hit} pixels see a box");
        }
        assert!(crowded > 0, "no ray crossed more than {MAX_INTERVALS} boxes");
    }

    /// A ray that crosses more boxes than it keeps marches the nearest [`MAX_INTERVALS`] by
    /// entry: the same as a scene of only those boxes.
    #[test]
    fn a_crowded_ray_keeps_its_nearest_boxes() {
        let mut rng = Rng(7);
        let (scene, poses) = random_scene(&mut rng, 0, 70);
        let params = MarchParams { step: 0.001, t_min: 0.0 };
        let (o, d) = (Vec3A::new(0.0, 0.0, 0.2), Vec3A::NEG_Z);
        let mut entries: Vec<(f32, usize)> = scene
            .prims
            .iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let l = p.inv * (o - p.center);
                slab(p, p.lo - l, p.hi - l, d).map(|(t0, _)| (t0, i))
            })
            .collect();
        assert!(entries.len() > MAX_INTERVALS + 10, "{} boxes on the ray", entries.len());
        entries.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut kept: Vec<usize> = entries[..MAX_INTERVALS].iter().map(|e| e.1).collect();
        kept.sort();
        let mut near = MarchScene::new(scene.voxels);
        let mut sub = Vec::new();
        for &i in &kept {
            let (pose, offset, b) = poses[i];
            sub.push((pose, near.data.len() as u32, b));
            near.data.extend_from_slice(&scene.data[offset as usize..offset as usize + 64]);
        }
        near.set_prims(sub.into_iter());
        let all = march_ray(&scene, o, d, &params);
        assert!(all.0[3] > 0.0);
        assert_eq!(all, march_ray(&near, o, d, &params));
    }

    #[test]
    fn overlapping_boxes_add_density() {
        let mut s = MarchScene::new([2, 2, 2]);
        s.data = vec![[1.0, 0.0, 0.0, 3.0]; 8];
        s.data.extend(vec![[0.0, 0.0, 1.0, 1.0]; 8]);
        let pose = PrimitivePose {
            center: Vec3A::ZERO,
            rotation: Mat3::IDENTITY,
            half: Vec3A::splat(0.5),
            ..Default::default()
        };
        let b = [Vec3A::NEG_ONE, Vec3A::ONE];
        s.set_prims([(pose, 0, b), (pose, 8, b)].into_iter());
        let (c, _) = march_ray(&s, Vec3A::new(0.0, 0.0, 2.0), Vec3A::NEG_Z, &MarchParams { step: 0.01, t_min: 1e-6 });
        let expect = 1.0 - (-4.0f32).exp();
        assert!((c[3] - expect).abs() < 1e-3);
        assert!((c[0] / c[3] - 0.75).abs() < 1e-3 && (c[2] / c[3] - 0.25).abs() < 1e-3);
    }
}
