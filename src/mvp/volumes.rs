//! Opacity volumes, derived once per subject and tier from the fine mesh: every voxel of every
//! primitive, placed at rest, takes its signed distance to the fine surface of the part the
//! primitive is anchored on (parts overlap; the ray marcher sums densities, which makes the
//! union). Density σ = σ_max · clamp(a − sdf / h_r, 0, 1): a one-voxel ramp that starts
//! `RAMP_START` = a voxels from the surface, and σ_max = 20 / h (h the smallest voxel side)
//! makes one voxel of solid skin opaque (e^−20). The ramp's voxel h_r is h, except where the
//! grid has fewer voxels along the box's normal axis than across it (paper's 16×16×8): there
//! it is the voxel along that axis, the one trilinear filtering spreads the surface by. With
//! h there, paper's silhouette sat a voxel outside the mesh (worst view IoU 0.962, `relit
//! bench iou`; 0.981 with h_r). At lite (4×4×8) the normal-axis voxel moved the silhouette
//! in as well (worst view 0.959 → 0.970) but made every method's error against the truth
//! worse (Table 2's right-hand images, MSE ×10³: ours 4.23 → 4.40, physics 5.46 → 5.91), so
//! lite keeps h.
//! The ramp starts inside the surface (a < 0) so that the
//! march's half-opacity surface, trilinear filtering and grazing rays included, lands on the
//! mesh (see `RAMP_START`).
//! A voxel whose nearest surface point lies outside its primitive's UV cell (grown by
//! `UV_MARGIN` cells) is left empty: the box must carry only its own patch of skin, or a box
//! near a knuckle would carry the straight rest-pose continuation of the next phalanx and
//! show it as a stub once the finger bends.
//! Each voxel also records the texel (at the tier's UV resolution) of its nearest surface
//! point: the physics-only colour reads its colour there.

use crate::math::closest_point_on_triangle;
use crate::subject::mesh::Mesh;
use crate::subject::primitives::Layout;
use glam::{Vec3, Vec3A};
use rayon::prelude::*;

/// How far (in cells) beyond its UV cell a primitive still carries surface.
pub const UV_MARGIN: f32 = 0.2;

/// Density of solid skin in units of 1/voxel size.
pub const SIGMA_VOXELS: f32 = 20.0;

/// Where the density ramp starts, in voxels along the signed distance (negative: inside).
/// Measured with `relit bench iou` (256², 10 held-out poses × 3 cameras, lite): a ramp
/// centred on the surface (a = ½, the earlier choice) put the half-opacity surface 2.3 mm in
/// front of the mesh and covered 20 % more pixels than the hand (IoU 0.84); a = −½ leaves it
/// 0.7 mm behind at normal incidence and puts the silhouette, where rays cross the ramp at a
/// grazing angle and gather optical depth over a long path, on the mesh's (3 % extra, 0.1 %
/// missed). a = −¾ buys 0.005 IoU for twice the inset (rigid boxes; with bending boxes it
/// trades lite's surplus for 1.3 % missed pixels).
pub const RAMP_START: f32 = -0.5;

#[derive(Clone, Debug, PartialEq)]
pub struct OpacityVolumes {
    pub voxels: [usize; 3],
    /// Per primitive, per voxel (x fastest, then y, then z): density in 1/m at rest scale.
    pub density: Vec<f32>,
    /// Per voxel: texel index (y · res + x) of the nearest fine-surface point.
    pub surface_texel: Vec<u32>,
    /// Per primitive: the sub-box (local coordinates in [−1, 1]³) holding every voxel with
    /// density, grown by one voxel for trilinear filtering; the marcher skips the rest.
    pub occupied: Vec<[Vec3A; 2]>,
}

impl OpacityVolumes {
    pub fn per_prim(&self) -> usize {
        self.voxels[0] * self.voxels[1] * self.voxels[2]
    }

    pub fn build(layout: &Layout, coarse: &Mesh, fine: &Mesh, voxels: [usize; 3], uv_res: usize) -> OpacityVolumes {
        let parts: Vec<u8> = {
            let mut p = fine.tri_part.clone();
            p.sort_unstable();
            p.dedup();
            p
        };
        let trees: Vec<(u8, ClosestBvh)> =
            parts.iter().map(|&part| (part, ClosestBvh::build(fine, |t| fine.tri_part[t] == part))).collect();
        let per = voxels[0] * voxels[1] * voxels[2];
        let mut density = vec![0.0f32; layout.slots.len() * per];
        let mut surface_texel = vec![0u32; layout.slots.len() * per];
        density.par_chunks_mut(per).zip(surface_texel.par_chunks_mut(per)).zip(layout.slots.par_iter()).for_each(
            |((dens, tex), slot)| {
                let part = coarse.tri_part[slot.tri as usize];
                let tree = &trees.iter().find(|(p, _)| *p == part).expect("part has fine triangles").1;
                let h = (0..3).map(|a| 2.0 * slot.rest_half[a] / voxels[a] as f32).fold(f32::INFINITY, f32::min);
                let sigma_max = SIGMA_VOXELS / h;
                // The ramp's unit: the voxel along the box's normal axis where the grid has
                // fewer voxels along it than across (paper's 16×16×8, whose normal voxels are
                // twice its tangential ones), else the smallest voxel side (see module docs).
                let h_ramp =
                    if voxels[2] < voxels[0].min(voxels[1]) { 2.0 * slot.rest_half[2] / voxels[2] as f32 } else { h };
                let w = layout.w as f32;
                let cell =
                    glam::Vec2::new((slot.cell as usize % layout.w) as f32, (slot.cell as usize / layout.w) as f32);
                let cell_lo = cell / w;
                let cell_hi = (cell + 1.0) / w;
                for z in 0..voxels[2] {
                    for y in 0..voxels[1] {
                        for x in 0..voxels[0] {
                            let l = Vec3::new(
                                (x as f32 + 0.5) / voxels[0] as f32 * 2.0 - 1.0,
                                (y as f32 + 0.5) / voxels[1] as f32 * 2.0 - 1.0,
                                (z as f32 + 0.5) / voxels[2] as f32 * 2.0 - 1.0,
                            );
                            let p = slot.rest_center + slot.rest_rotation * (l * slot.rest_half);
                            let (sdf, tri, bary) = tree.signed_distance(fine, p);
                            let i = (z * voxels[1] + y) * voxels[0] + x;
                            let t = fine.triangles[tri as usize];
                            let uv = fine.uvs[t[0] as usize] * bary.x
                                + fine.uvs[t[1] as usize] * bary.y
                                + fine.uvs[t[2] as usize] * bary.z;
                            // Distance outside the cell in cells; density fades to 0 at the margin
                            // so that neighbouring boxes blend where they overlap.
                            let out = ((cell_lo - uv).max(uv - cell_hi)).max(glam::Vec2::ZERO) * w;
                            let keep = 1.0 - crate::math::smoothstep(0.0, UV_MARGIN, out.max_element());
                            dens[i] = keep * sigma_max * (RAMP_START - sdf / h_ramp).clamp(0.0, 1.0);
                            let tx = ((uv.x * uv_res as f32) as usize).min(uv_res - 1);
                            let ty = ((uv.y * uv_res as f32) as usize).min(uv_res - 1);
                            tex[i] = (ty * uv_res + tx) as u32;
                        }
                    }
                }
            },
        );
        let occupied = density.chunks(per).map(|d| occupied_bounds(d, voxels)).collect();
        OpacityVolumes { voxels, density, surface_texel, occupied }
    }
}

/// Local bounds of the voxels with density, grown by one voxel (empty: a zero-size box).
pub fn occupied_bounds(d: &[f32], voxels: [usize; 3]) -> [Vec3A; 2] {
    let (mut lo, mut hi) = ([usize::MAX; 3], [0usize; 3]);
    for z in 0..voxels[2] {
        for y in 0..voxels[1] {
            for x in 0..voxels[0] {
                if d[(z * voxels[1] + y) * voxels[0] + x] > 0.0 {
                    for (a, v) in [x, y, z].into_iter().enumerate() {
                        lo[a] = lo[a].min(v);
                        hi[a] = hi[a].max(v);
                    }
                }
            }
        }
    }
    if lo[0] == usize::MAX {
        return [Vec3A::ZERO, Vec3A::ZERO];
    }
    // Voxel v's centre is at (v + ½)/S·2 − 1; its trilinear support reaches one voxel further.
    let to_local = |v: f32, a: usize| (v / voxels[a] as f32 * 2.0 - 1.0).clamp(-1.0, 1.0);
    [
        Vec3A::new(to_local(lo[0] as f32 - 0.5, 0), to_local(lo[1] as f32 - 0.5, 1), to_local(lo[2] as f32 - 0.5, 2)),
        Vec3A::new(to_local(hi[0] as f32 + 1.5, 0), to_local(hi[1] as f32 + 1.5, 1), to_local(hi[2] as f32 + 1.5, 2)),
    ]
}

/// A binary AABB tree over a subset of a mesh's triangles, for closest-point queries.
pub struct ClosestBvh {
    nodes: Vec<Node>,
    tris: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Node {
    min: Vec3A,
    max: Vec3A,
    /// Leaf: first triangle; inner: index of the left child (right = left + 1).
    start: u32,
    /// Leaf: triangle count (> 0); inner: 0.
    count: u32,
}

impl ClosestBvh {
    pub fn build(mesh: &Mesh, keep: impl Fn(usize) -> bool) -> ClosestBvh {
        let mut tris: Vec<u32> = (0..mesh.triangles.len()).filter(|&t| keep(t)).map(|t| t as u32).collect();
        let cent: Vec<Vec3A> = mesh
            .triangles
            .iter()
            .map(|t| {
                (Vec3A::from(mesh.positions[t[0] as usize])
                    + Vec3A::from(mesh.positions[t[1] as usize])
                    + Vec3A::from(mesh.positions[t[2] as usize]))
                    / 3.0
            })
            .collect();
        let mut nodes = vec![Node { min: Vec3A::ZERO, max: Vec3A::ZERO, start: 0, count: 0 }];
        let n = tris.len();
        Self::split(mesh, &cent, &mut tris, &mut nodes, 0, 0, n);
        ClosestBvh { nodes, tris }
    }

    fn split(mesh: &Mesh, cent: &[Vec3A], tris: &mut [u32], nodes: &mut Vec<Node>, node: usize, lo: usize, hi: usize) {
        let (mut mn, mut mx) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
        for &t in &tris[lo..hi] {
            for &v in &mesh.triangles[t as usize] {
                let p = Vec3A::from(mesh.positions[v as usize]);
                mn = mn.min(p);
                mx = mx.max(p);
            }
        }
        nodes[node].min = mn;
        nodes[node].max = mx;
        if hi - lo <= 4 {
            nodes[node].start = lo as u32;
            nodes[node].count = (hi - lo) as u32;
            return;
        }
        let ext = mx - mn;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = (lo + hi) / 2;
        tris[lo..hi]
            .select_nth_unstable_by(mid - lo, |a, b| cent[*a as usize][axis].total_cmp(&cent[*b as usize][axis]));
        let left = nodes.len();
        nodes.push(Node { min: mn, max: mx, start: 0, count: 0 });
        nodes.push(Node { min: mn, max: mx, start: 0, count: 0 });
        nodes[node].start = left as u32;
        nodes[node].count = 0;
        Self::split(mesh, cent, tris, nodes, left, lo, mid);
        Self::split(mesh, cent, tris, nodes, left + 1, mid, hi);
    }

    fn box_dist2(n: &Node, p: Vec3A) -> f32 {
        let d = (n.min - p).max(p - n.max).max(Vec3A::ZERO);
        d.length_squared()
    }

    /// Signed distance from p to the surface (negative inside, by the interpolated normal at
    /// the closest point), the closest triangle and its barycentric weights.
    pub fn signed_distance(&self, mesh: &Mesh, p: Vec3) -> (f32, u32, Vec3) {
        let pa = Vec3A::from(p);
        let mut best = (f32::INFINITY, 0u32, Vec3::X);
        let mut stack = [0u32; 64];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            if Self::box_dist2(n, pa) >= best.0 {
                continue;
            }
            if n.count > 0 {
                for &t in &self.tris[n.start as usize..(n.start + n.count) as usize] {
                    let tri = mesh.triangles[t as usize];
                    let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
                    let w = closest_point_on_triangle(p, a, b, c);
                    let q = a * w.x + b * w.y + c * w.z;
                    let d2 = q.distance_squared(p);
                    if d2 < best.0 {
                        best = (d2, t, w);
                    }
                }
            } else {
                let (l, r) = (n.start, n.start + 1);
                let dl = Self::box_dist2(&self.nodes[l as usize], pa);
                let dr = Self::box_dist2(&self.nodes[r as usize], pa);
                // Push the farther first so the nearer is popped next.
                let (far, near) = if dl < dr { (r, l) } else { (l, r) };
                stack[sp] = far;
                stack[sp + 1] = near;
                sp += 2;
            }
        }
        let (d2, t, w) = best;
        let tri = mesh.triangles[t as usize];
        let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
        let q = a * w.x + b * w.y + c * w.z;
        let nrm = mesh.normals[tri[0] as usize] * w.x
            + mesh.normals[tri[1] as usize] * w.y
            + mesh.normals[tri[2] as usize] * w.z;
        let face = (b - a).cross(c - a);
        let nrm = if nrm.length_squared() > 1e-12 { nrm } else { face };
        let sign = if (p - q).dot(nrm) < 0.0 { -1.0 } else { 1.0 };
        (sign * d2.sqrt(), t, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subject::Subject;

    #[test]
    fn signed_distance_on_the_default_hand() {
        let s = Subject::default_subject();
        let fine = &s.hands[0].fine;
        let tree = ClosestBvh::build(fine, |t| fine.tri_part[t] == crate::subject::procedural::PART_PALM);
        // A point well inside the palm and one well above its back.
        let (d_in, ..) = tree.signed_distance(fine, Vec3::new(0.004, -0.001, -0.05));
        let (d_out, ..) = tree.signed_distance(fine, Vec3::new(0.004, 0.05, -0.05));
        assert!(d_in < -0.005, "{d_in}");
        assert!(d_out > 0.03 && d_out < 0.04, "{d_out}");
        // Brute force agrees on the magnitude.
        let p = Vec3::new(0.01, 0.02, -0.03);
        let (d, ..) = tree.signed_distance(fine, p);
        let brute = fine
            .triangles
            .iter()
            .enumerate()
            .filter(|(t, _)| fine.tri_part[*t] == 0)
            .map(|(_, t)| {
                let [a, b, c] = t.map(|i| fine.positions[i as usize]);
                let w = closest_point_on_triangle(p, a, b, c);
                (a * w.x + b * w.y + c * w.z).distance(p)
            })
            .fold(f32::INFINITY, f32::min);
        assert!((d.abs() - brute).abs() < 1e-6, "{d} vs {brute}");
    }
}
