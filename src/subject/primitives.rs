//! The w×w grid of volumetric primitives laid over the UV atlas (MVP), with rest frames
//! from the coarse mesh and per-pose frames from the posed mesh.
//!
//! **Boxes that bend.** A box is placed rigidly by its anchor triangle, but the skin it
//! carries curves differently once a joint bends: at rest the patch continues straight, so on
//! the outside of a bent knuckle its far ends would stand off the posed surface (the spikes of
//! `relit bench iou`'s worst views). Each pose therefore also fits a height field over the
//! box, Δ(u, v) = the posed surface's height above the box's tangent plane minus the rest
//! surface's, at 25 points of the patch ([`PrimitiveSlot::bend_samples`]), as a quadratic in
//! the box's local (u, v) ([`PrimitivePose::bend`]). A point that slid over the box is
//! compared with the rest height carried along the rest surface's slope (the gradient of
//! [`PrimitiveSlot::rest_height`]), so Δ is zero at rest (to rounding). The marcher reads
//! a sample at local (u, v, w) from the rest voxels at (u, v, w − Δ(u, v)): the box's
//! content is sheared along its normal to follow the skin (`mvp::march::MarchPrim::local`).

use super::atlas::{TexelTable, NO_TRIANGLE};
use super::mesh::{Mesh, Posed};
use crate::math::{frame_from_normal_tangent, triangle_tangents};
use glam::{Mat3, Vec2, Vec3, Vec3A};
use rayon::prelude::*;

/// How much larger than its UV cell a primitive box is, so neighbours overlap and the
/// surface has no cracks between boxes (also across chart seams and at bent joints).
pub const OVERLAP: f32 = 1.45;

/// One active primitive: anchored to a coarse-mesh triangle at a UV point inside its cell.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveSlot {
    /// Cell index in the w×w grid (row-major, row = v).
    pub cell: u32,
    pub tri: u32,
    pub bary: [f32; 3],
    /// Cell centre minus anchor UV: the box centre sits this far along the surface tangents.
    pub duv: Vec2,
    pub rest_center: Vec3,
    pub rest_rotation: Mat3,
    pub rest_half: Vec3,
    /// |dP/du|, |dP/dv| at rest, to scale the box with the skin's stretch per pose.
    pub rest_stretch: Vec2,
    /// Surface points over the box's patch that each pose's bend is fitted to.
    pub bend_samples: Vec<BendSample>,
    /// The rest surface's height over the box's tangent plane, a quadratic in local (u, v)
    /// (see [`quadratic`]) fitted to `bend_samples`.
    pub rest_height: [f32; 6],
}

/// A point of the coarse surface over a primitive's patch: where it lies on the mesh and
/// where it sits at rest in the box's local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BendSample {
    pub tri: u32,
    pub bary: [f32; 3],
    pub rest: Vec3,
}

/// UV offsets (in cells, from the cell centre) of the bend samples: the patch a box carries
/// reaches ½ + `volumes::UV_MARGIN` cells from the centre.
const BEND_OFFSETS: [f32; 5] = [-0.7, -0.35, 0.0, 0.35, 0.7];

/// Largest |Δ| a bend may reach over a box's occupied part, in the box's local units (half its
/// thickness): a fit that would move the content further is scaled down to it.
pub const MAX_BEND: f32 = 1.0;

/// The quadratic c₀ + c₁u + c₂v + c₃u² + c₄uv + c₅v² at (u, v).
#[inline(always)]
pub fn quadratic(c: &[f32; 6], u: f32, v: f32) -> f32 {
    c[0] + u * (c[1] + c[3] * u + c[4] * v) + v * (c[2] + c[5] * v)
}

/// The least and greatest value of [`quadratic`] over the rectangle [lo, hi]: at a corner,
/// where an edge's derivative vanishes, or at the interior stationary point.
pub fn quadratic_range(c: &[f32; 6], lo: Vec2, hi: Vec2) -> (f32, f32) {
    let mut r = (f32::INFINITY, f32::NEG_INFINITY);
    let mut at = |u: f32, v: f32| {
        let q = quadratic(c, u, v);
        r = (r.0.min(q), r.1.max(q));
    };
    for (u, v) in [(lo.x, lo.y), (hi.x, lo.y), (lo.x, hi.y), (hi.x, hi.y)] {
        at(u, v);
    }
    let inside = |x: f32, a: f32, b: f32| x.is_finite() && x > a && x < b;
    if c[5] != 0.0 {
        for u in [lo.x, hi.x] {
            let v = -(c[2] + c[4] * u) / (2.0 * c[5]);
            if inside(v, lo.y, hi.y) {
                at(u, v);
            }
        }
    }
    if c[3] != 0.0 {
        for v in [lo.y, hi.y] {
            let u = -(c[1] + c[4] * v) / (2.0 * c[3]);
            if inside(u, lo.x, hi.x) {
                at(u, v);
            }
        }
    }
    let det = 4.0 * c[3] * c[5] - c[4] * c[4];
    if det != 0.0 {
        let u = (-2.0 * c[5] * c[1] + c[4] * c[2]) / det;
        let v = (-2.0 * c[3] * c[2] + c[4] * c[1]) / det;
        if inside(u, lo.x, hi.x) && inside(v, lo.y, hi.y) {
            at(u, v);
        }
    }
    r
}

/// Least-squares [`quadratic`] through points (u, v, value), pulled toward zero by a small
/// ridge so that too few or collinear points give a small, not a wild, surface.
pub fn fit_quadratic(points: impl Iterator<Item = (f32, f32, f32)>) -> [f32; 6] {
    let mut a = [[0.0f64; 6]; 6];
    let mut b = [0.0f64; 6];
    for (u, v, y) in points {
        let (u, v) = (u as f64, v as f64);
        let basis = [1.0, u, v, u * u, u * v, v * v];
        for i in 0..6 {
            b[i] += basis[i] * y as f64;
            for j in 0..6 {
                a[i][j] += basis[i] * basis[j];
            }
        }
    }
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += 1e-2;
    }
    // Gaussian elimination with partial pivoting (the matrix is symmetric positive definite).
    for col in 0..6 {
        let piv = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            for k in col..6 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0f64; 6];
    for i in (0..6).rev() {
        let s: f64 = (i + 1..6).map(|k| a[i][k] * x[k]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x.map(|v| if v.is_finite() { v as f32 } else { 0.0 })
}

#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub w: usize,
    pub slots: Vec<PrimitiveSlot>,
}

/// A primitive placed in the world for one pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrimitivePose {
    pub center: Vec3A,
    /// Columns: box axes in world space.
    pub rotation: Mat3,
    pub half: Vec3A,
    /// Δ(u, v), the skin's height change over the box's tangent plane in its local units
    /// ([`quadratic`]'s coefficients; zero: the box is rigid).
    pub bend: [f32; 6],
    /// The local (u₀, u₁, v₀, v₁) rectangle of the points the bend was fitted to: Δ is read
    /// at (u, v) clamped to it, never extrapolated past the skin it was fitted on.
    pub bend_box: [f32; 4],
}

impl Layout {
    /// `table` is the texel table at the tier's UV resolution (w · S texels per side).
    pub fn build(mesh: &Mesh, table: &TexelTable, w: usize) -> Layout {
        let s = table.res / w;
        let mut slots = Vec::new();
        let cell_uv = 1.0 / w as f32;
        for cy in 0..w {
            for cx in 0..w {
                let centre = Vec2::new((cx as f32 + 0.5) * cell_uv, (cy as f32 + 0.5) * cell_uv);
                // Anchor: the covered texel of this cell nearest its centre.
                let mut best: Option<(f32, usize)> = None;
                for y in cy * s..(cy + 1) * s {
                    for x in cx * s..(cx + 1) * s {
                        let i = y * table.res + x;
                        if !table.covered[i] {
                            continue;
                        }
                        let uv = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / table.res as f32;
                        let d = uv.distance_squared(centre);
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, i));
                        }
                    }
                }
                let Some((_, i)) = best else { continue };
                let tri = table.tri[i];
                debug_assert_ne!(tri, NO_TRIANGLE);
                let bary = table.bary[i];
                let idx = mesh.triangles[tri as usize];
                let p = idx.map(|k| mesh.positions[k as usize]);
                let uv = idx.map(|k| mesh.uvs[k as usize]);
                let nrm = idx.map(|k| mesh.normals[k as usize]);
                let anchor_uv = uv[0] * bary[0] + uv[1] * bary[1] + uv[2] * bary[2];
                let pos = p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2];
                let n = (nrm[0] * bary[0] + nrm[1] * bary[1] + nrm[2] * bary[2]).normalize();
                let (tu, tv) = triangle_tangents(p, uv);
                let duv = centre - anchor_uv;
                let rot = frame_from_normal_tangent(n, tu);
                let stretch = Vec2::new(tu.length(), tv.length());
                let hx = 0.5 * cell_uv * stretch.x * OVERLAP;
                let hy = 0.5 * cell_uv * stretch.y * OVERLAP;
                let rest_center = pos + tu * duv.x + tv * duv.y;
                let rest_half = Vec3::new(hx, hy, 0.5 * (hx + hy));
                // The patch's surface points, in the box's rest frame: same part as the anchor,
                // and near the box (a UV neighbour across a chart seam lies elsewhere).
                let part = mesh.tri_part[tri as usize];
                let mut bend_samples = Vec::new();
                for oy in BEND_OFFSETS {
                    for ox in BEND_OFFSETS {
                        let uv = centre + Vec2::new(ox, oy) * cell_uv;
                        if !(uv.x >= 0.0 && uv.x < 1.0 && uv.y >= 0.0 && uv.y < 1.0) {
                            continue;
                        }
                        let tx = ((uv.x * table.res as f32) as usize).min(table.res - 1);
                        let ty = ((uv.y * table.res as f32) as usize).min(table.res - 1);
                        let i = ty * table.res + tx;
                        if !table.covered[i] || mesh.tri_part[table.tri[i] as usize] != part {
                            continue;
                        }
                        let (t, b) = (table.tri[i], table.bary[i]);
                        let q = mesh.triangles[t as usize].map(|k| mesh.positions[k as usize]);
                        let at = q[0] * b[0] + q[1] * b[1] + q[2] * b[2];
                        let rest = rot.transpose() * (at - rest_center) / rest_half;
                        if rest.x.abs() <= 1.5 && rest.y.abs() <= 1.5 && rest.z.abs() <= 2.0 {
                            bend_samples.push(BendSample { tri: t, bary: b, rest });
                        }
                    }
                }
                let rest_height = fit_quadratic(bend_samples.iter().map(|s| (s.rest.x, s.rest.y, s.rest.z)));
                slots.push(PrimitiveSlot {
                    cell: (cy * w + cx) as u32,
                    tri,
                    bary,
                    duv,
                    rest_center,
                    rest_rotation: rot,
                    rest_half,
                    rest_stretch: stretch,
                    bend_samples,
                    rest_height,
                });
            }
        }
        Layout { w, slots }
    }

    /// Share of the w×w grid that carries a primitive.
    pub fn active_share(&self) -> f32 {
        self.slots.len() as f32 / (self.w * self.w) as f32
    }

    /// Place every primitive on the posed mesh.
    pub fn pose(&self, mesh: &Mesh, posed: &Posed, out: &mut Vec<PrimitivePose>) {
        out.clear();
        // Slots in parallel (each fits its bend to its own points), in slot order.
        out.par_extend(self.slots.par_iter().map(|s| {
            let idx = mesh.triangles[s.tri as usize];
            let p = idx.map(|k| Vec3::from(posed.positions[k as usize]));
            let uv = idx.map(|k| mesh.uvs[k as usize]);
            let nrm = idx.map(|k| Vec3::from(posed.normals[k as usize]));
            let b = s.bary;
            let pos = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
            let n = (nrm[0] * b[0] + nrm[1] * b[1] + nrm[2] * b[2]).normalize_or(Vec3::Y);
            let (tu, tv) = triangle_tangents(p, uv);
            let rot = frame_from_normal_tangent(n, tu);
            let sx = (tu.length() / s.rest_stretch.x.max(1e-12)).clamp(0.5, 2.0);
            let sy = (tv.length() / s.rest_stretch.y.max(1e-12)).clamp(0.5, 2.0);
            let center = pos + tu * s.duv.x + tv * s.duv.y;
            let half = Vec3::new(s.rest_half.x * sx, s.rest_half.y * sy, s.rest_half.z);
            // Δ at each sample: its posed height minus the rest surface's at the same (u, v).
            let mut bend_box = [f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY];
            let bend = fit_quadratic(s.bend_samples.iter().map(|b| {
                let q = mesh.triangles[b.tri as usize].map(|k| Vec3::from(posed.positions[k as usize]));
                let at = q[0] * b.bary[0] + q[1] * b.bary[1] + q[2] * b.bary[2];
                let l = rot.transpose() * (at - center) / half;
                bend_box = [bend_box[0].min(l.x), bend_box[1].max(l.x), bend_box[2].min(l.y), bend_box[3].max(l.y)];
                // The rest surface at the sample's posed (u, v): its rest height carried
                // along the rest slope by how far the sample slid over the box.
                let c = &s.rest_height;
                let (du, dv) = (l.x - b.rest.x, l.y - b.rest.y);
                // Slopes past 45° are held at it: a shear is a poor model of a steep surface.
                let cap = 1.0f32;
                let slope_u = (c[1] + 2.0 * c[3] * b.rest.x + c[4] * b.rest.y).clamp(-cap, cap);
                let slope_v = (c[2] + c[4] * b.rest.x + 2.0 * c[5] * b.rest.y).clamp(-cap, cap);
                (l.x, l.y, l.z - (b.rest.z + slope_u * du + slope_v * dv))
            }));
            let (bend, bend_box) = if s.bend_samples.is_empty() { ([0.0; 6], [0.0; 4]) } else { (bend, bend_box) };
            PrimitivePose { center: center.into(), rotation: rot, half: half.into(), bend, bend_box }
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Rng, Side};
    use crate::subject::mesh::skin;
    use crate::subject::pose::Pose;
    use crate::subject::Subject;

    #[test]
    fn the_quadratic_range_is_its_least_and_greatest_value() {
        let mut rng = Rng::new(11);
        for case in 0..200 {
            let c: [f32; 6] = std::array::from_fn(|_| rng.range(-1.0, 1.0));
            let lo = Vec2::new(rng.range(-1.0, 0.0), rng.range(-1.0, 0.0));
            let hi = lo + Vec2::new(rng.range(0.1, 1.0), rng.range(0.1, 1.0));
            let (qmin, qmax) = quadratic_range(&c, lo, hi);
            let (mut gmin, mut gmax) = (f32::INFINITY, f32::NEG_INFINITY);
            let n = 200;
            for i in 0..=n {
                for j in 0..=n {
                    let u = lo.x + (hi.x - lo.x) * i as f32 / n as f32;
                    let v = lo.y + (hi.y - lo.y) * j as f32 / n as f32;
                    let q = quadratic(&c, u, v);
                    (gmin, gmax) = (gmin.min(q), gmax.max(q));
                }
            }
            // Bounds every value and is reached: a grid of 201² points comes within 1e-3.
            assert!(qmin <= gmin + 1e-5 && qmax >= gmax - 1e-5, "case {case}: {qmin} {qmax} vs {gmin} {gmax}");
            assert!(gmin - qmin < 1e-3 && qmax - gmax < 1e-3, "case {case}: {qmin} {qmax} vs {gmin} {gmax}");
        }
    }

    #[test]
    fn the_fit_recovers_a_quadratic_and_stays_small_without_data() {
        let c = [0.1, -0.2, 0.3, 0.4, -0.5, 0.25];
        let pts: Vec<(f32, f32, f32)> = (0..25)
            .map(|k| {
                let (u, v) = ((k % 5) as f32 * 0.5 - 1.0, (k / 5) as f32 * 0.5 - 1.0);
                (u, v, quadratic(&c, u, v))
            })
            .collect();
        let f = fit_quadratic(pts.iter().copied());
        for (a, b) in f.iter().zip(&c) {
            assert!((a - b).abs() < 0.01, "{f:?} vs {c:?}");
        }
        // Collinear points (v = 0 only) leave the v terms at zero instead of wild.
        let line = fit_quadratic((0..5).map(|k| (k as f32 * 0.5 - 1.0, 0.0, 1.0)));
        assert!(line[2].abs() < 1e-6 && line[4].abs() < 1e-6 && line[5].abs() < 1e-6, "{line:?}");
        assert_eq!(fit_quadratic(std::iter::empty()), [0.0; 6]);
    }

    /// At rest the boxes do not bend; in a fist the bend takes each box's samples of the skin
    /// back onto their rest height (what the march's shear relies on), where the rigid box
    /// leaves them off it.
    #[test]
    fn boxes_bend_with_the_skin() {
        let s = Subject::default_subject();
        let h = s.hand(Side::Right).unwrap();
        let table = TexelTable::build(&h.coarse, 128, 4);
        let layout = Layout::build(&h.coarse, &table, 32);
        let with_samples = layout.slots.iter().filter(|s| s.bend_samples.len() >= 9).count();
        assert!(with_samples * 10 >= layout.slots.len() * 9, "{with_samples} of {}", layout.slots.len());
        let mut posed = Posed::default();
        let mut prims = Vec::new();
        let unit = (Vec2::NEG_ONE, Vec2::ONE);
        skin(&h.coarse, &Pose::rest().skinning_matrices(&h.skeleton), &mut posed);
        layout.pose(&h.coarse, &posed, &mut prims);
        let rest_reach = prims
            .iter()
            .map(|p| {
                let (a, b) = quadratic_range(&p.bend, unit.0, unit.1);
                a.abs().max(b.abs())
            })
            .fold(0.0f32, f32::max);
        assert!(rest_reach < 1e-4, "a box bends by {rest_reach} at rest");

        let fist = Pose::preset("fist", Side::Right).unwrap();
        skin(&h.coarse, &fist.skinning_matrices(&h.skeleton), &mut posed);
        layout.pose(&h.coarse, &posed, &mut prims);
        let (mut rigid, mut bent, mut reach) = (0.0f64, 0.0f64, 0.0f32);
        for (slot, p) in layout.slots.iter().zip(&prims) {
            for b in &slot.bend_samples {
                let q = h.coarse.triangles[b.tri as usize].map(|k| Vec3::from(posed.positions[k as usize]));
                let at = q[0] * b.bary[0] + q[1] * b.bary[1] + q[2] * b.bary[2];
                let l = p.rotation.transpose() * (at - Vec3::from(p.center)) / Vec3::from(p.half);
                let off = l.z - quadratic(&slot.rest_height, l.x, l.y);
                rigid += off.abs() as f64;
                bent += (off - quadratic(&p.bend, l.x, l.y)).abs() as f64;
            }
            let (a, b) = quadratic_range(&p.bend, unit.0, unit.1);
            reach = reach.max(a.abs().max(b.abs()));
        }
        assert!(reach > 0.1, "no box bends in a fist (largest {reach})");
        assert!(bent < 0.5 * rigid, "bent boxes leave the skin {bent:.3} off, rigid ones {rigid:.3}");
    }
}
