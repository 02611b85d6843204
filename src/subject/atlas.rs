//! Texel → (triangle, barycentrics) tables: how per-vertex features reach texel-aligned UV maps.
//!
//! A cap pole is one point on the surface but a row of the UV chart: the mesh's pole quads
//! keep one triangle each, and the other half of each quad (a triangle of no area, dropped by
//! mesh generation) is a hole in the chart whose two long sides are the same edge of the
//! surface. Those holes are *folds*: their texels interpolate along that edge, so bilinear
//! lookups anywhere near the pole read values the surface has, and a texture shows them.

use super::mesh::Mesh;
use crate::math::barycentric_2d;
use glam::Vec2;
use std::collections::{HashMap, HashSet};

pub const NO_TRIANGLE: u32 = u32::MAX;

/// For every texel of a res×res map: the triangle under its centre and the barycentric
/// weights of that centre. Texels off every chart take the entry of the nearest covered
/// texel within `dilate` texels (chart dilation), so bilinear lookups near chart borders
/// never read background; `covered` tells the true footprint. Texels of a fold (see the
/// module docs) take the point of the surface edge the fold collapses to: `tri` is a triangle
/// holding that edge and `bary` lies on it; `surface` is `covered` with the folds, what a
/// texture of the hand shows. Texels just off a seam (a chart's wrap-around edge, two charts
/// that meet) take the surface beyond it. `source` names, for every texel, the surface texel
/// whose colour a texture shows there (itself on the surface): a decoder's colours off the
/// surface are untrained, so a texture carries the surface's own there, and across a seam
/// that is the texel on the other side. `input` names, for every texel, the texel whose
/// inputs the networks read there ([`TexelTable::input`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TexelTable {
    pub res: usize,
    pub tri: Vec<u32>,
    pub bary: Vec<[f32; 3]>,
    pub covered: Vec<bool>,
    pub surface: Vec<bool>,
    pub source: Vec<u32>,
    /// For every texel, the texel whose network inputs (feature planes, joint features) it
    /// takes: itself where covered, elsewhere the covered texel the chart dilation copies
    /// (ring by ring from the footprint alone, without folds and gutters), and itself beyond
    /// the dilation. This is the table the shipped networks were trained on: their
    /// convolutions carry what lies off the footprint into the texels on it, so they read
    /// there what they were trained to, while the physics base (added at their output) and
    /// texture delivery read the surface points of `tri` and `bary`.
    pub input: Vec<u32>,
}

/// A hole of the UV chart that is no area on the surface: vertices `i`, `j`, `q` where `j`
/// and `q` are one point (a pole, repeated along its UV row) and the edges `i`–`j` and
/// `i`–`q` are both in the mesh. `tri` holds the edge `i`–`j`, at slots `si` and `sj`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fold {
    uv: [Vec2; 3],
    tri: u32,
    si: usize,
    sj: usize,
}

/// A triangle beyond a chart's border, laid out as the chart would continue across it: the
/// border edge at `uv[0]`, `uv[1]` where this side has it, the far corner at `uv[2]`.
/// `slots` are the triangle's vertex slots of those corners.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Gutter {
    uv: [Vec2; 3],
    tri: u32,
    slots: [usize; 3],
}

/// Quantised position: points within about 1e-6 m are one (as the normals merge them).
fn point_key(p: glam::Vec3) -> [i64; 3] {
    (p * 1e6).round().as_i64vec3().to_array()
}

/// The gutters of `mesh`: for every chart border edge (an edge of one triangle) whose points
/// are an edge of another triangle elsewhere in the atlas (a wrap-around seam, two charts
/// that meet), that other triangle laid across the border by the similarity that maps its
/// edge onto this one. Folds (the two sides share a vertex) are not seams.
fn gutters(mesh: &Mesh) -> Vec<Gutter> {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let key = |v: u32| point_key(mesh.positions[v as usize]);
    // Per edge of the surface (its two points): the border edges on it, (triangle, slots).
    type Sides = Vec<(u32, usize, usize)>;
    let mut border: HashMap<([i64; 3], [i64; 3]), Sides> = HashMap::new();
    for (ti, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (sa, sb) = (k, (k + 1) % 3);
            let (a, b) = (t[sa], t[sb]);
            if uses[&(a.min(b), a.max(b))] != 1 || key(a) == key(b) {
                continue;
            }
            let (ka, kb) = (key(a), key(b));
            border.entry(if ka < kb { (ka, kb) } else { (kb, ka) }).or_default().push((ti as u32, sa, sb));
        }
    }
    let mut out = Vec::new();
    for sides in border.values() {
        for &(t, sa, sb) in sides {
            let tv = mesh.triangles[t as usize];
            for &(o, oa, ob) in sides {
                let ov = mesh.triangles[o as usize];
                let (a, b) = (tv[sa], tv[sb]);
                if o == t || [ov[oa], ov[ob]].iter().any(|v| *v == a || *v == b) {
                    continue;
                }
                // The other side's slots of this side's a and b, and its far corner.
                let (oa, ob) = if key(ov[oa]) == key(a) { (oa, ob) } else { (ob, oa) };
                let oc = 3 - oa - ob;
                let uv = |v: u32| mesh.uvs[v as usize];
                let (p, q) = (uv(a), uv(b));
                let (p2, q2) = (uv(ov[oa]), uv(ov[ob]));
                let d2 = q2 - p2;
                if d2.length_squared() < 1e-20 {
                    continue;
                }
                // z ↦ p + (z − p2)·(q − p)/(q2 − p2), in complex numbers.
                let ratio = Vec2::new((q - p).x * d2.x + (q - p).y * d2.y, (q - p).y * d2.x - (q - p).x * d2.y)
                    / d2.length_squared();
                let z = uv(ov[oc]) - p2;
                let far = p + Vec2::new(z.x * ratio.x - z.y * ratio.y, z.x * ratio.y + z.y * ratio.x);
                out.push(Gutter { uv: [p, q, far], tri: o, slots: [oa, ob, oc] });
            }
        }
    }
    out
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(1e-30)).clamp(0.0, 1.0);
    p.distance(a + d * t)
}

/// The texels of the triangle `uv` (texel units), with the barycentrics of their centres,
/// where those are within it.
fn texels_of(uv: [Vec2; 3], res: usize, mut each: impl FnMut(usize, Vec2, glam::Vec3)) {
    let lo = uv[0].min(uv[1]).min(uv[2]);
    let hi = uv[0].max(uv[1]).max(uv[2]);
    let x0 = (lo.x - 0.5).ceil().max(0.0) as usize;
    let y0 = (lo.y - 0.5).ceil().max(0.0) as usize;
    let x1 = ((hi.x - 0.5).floor() as isize).min(res as isize - 1);
    let y1 = ((hi.y - 0.5).floor() as isize).min(res as isize - 1);
    for y in y0 as isize..=y1 {
        for x in x0 as isize..=x1 {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            if let Some(b) = barycentric_2d(p, uv[0], uv[1], uv[2]) {
                if b.min_element() >= -1e-5 {
                    each(y as usize * res + x as usize, p, b.max(glam::Vec3::ZERO));
                }
            }
        }
    }
}

/// The folds of `mesh`: for every triangle edge `i`–`j`, another vertex `q` at `j`'s position
/// (within 1e-6 m, as the normals merge points) joined to `i` by an edge of another triangle,
/// where the UV span `j`–`q` is no longer than the fold's other sides (a chart's wrap-around
/// seam joins points a whole chart apart and is no fold).
fn folds(mesh: &Mesh) -> Vec<Fold> {
    let key = point_key;
    let mut at: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (v, p) in mesh.positions.iter().enumerate() {
        at.entry(key(*p)).or_default().push(v as u32);
    }
    let mut edges: HashSet<(u32, u32)> = HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let mut seen: HashSet<[u32; 3]> = HashSet::new();
    let mut out = Vec::new();
    for (ti, t) in mesh.triangles.iter().enumerate() {
        for si in 0..3 {
            for sj in 0..3 {
                let (i, j) = (t[si], t[sj]);
                if si == sj {
                    continue;
                }
                for &q in &at[&key(mesh.positions[j as usize])] {
                    if q == j || t.contains(&q) || !edges.contains(&(i.min(q), i.max(q))) {
                        continue;
                    }
                    let uv = [i, j, q].map(|v| mesh.uvs[v as usize]);
                    let span = uv[1].distance(uv[2]);
                    if span > uv[0].distance(uv[1]).max(uv[0].distance(uv[2])) * 1.01 || span == 0.0 {
                        continue;
                    }
                    let mut id = [i, j, q];
                    id[1..].sort_unstable();
                    if seen.insert(id) {
                        out.push(Fold { uv, tri: ti as u32, si, sj });
                    }
                }
            }
        }
    }
    out
}

/// [`TexelTable::input`]: the footprint grown `dilate` rings, each texel off it copying the
/// source of its first covered neighbour in the ring order below.
fn dilated_inputs(covered: &[bool], res: usize, dilate: usize) -> Vec<u32> {
    let mut src: Vec<u32> = (0..res * res).map(|i| if covered[i] { i as u32 } else { NO_TRIANGLE }).collect();
    for _ in 0..dilate {
        let prev = src.clone();
        for y in 0..res {
            for x in 0..res {
                let i = y * res + x;
                if prev[i] != NO_TRIANGLE {
                    continue;
                }
                let nb = [(0i32, -1i32), (-1, 0), (1, 0), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)];
                for (dx, dy) in nb {
                    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                    if nx < 0 || ny < 0 || nx >= res as i32 || ny >= res as i32 {
                        continue;
                    }
                    let j = ny as usize * res + nx as usize;
                    if prev[j] != NO_TRIANGLE {
                        src[i] = prev[j];
                        break;
                    }
                }
            }
        }
    }
    src.iter().enumerate().map(|(i, &s)| if s == NO_TRIANGLE { i as u32 } else { s }).collect()
}

impl TexelTable {
    pub fn build(mesh: &Mesh, res: usize, dilate: usize) -> TexelTable {
        let n = res * res;
        let mut tri = vec![NO_TRIANGLE; n];
        let mut bary = vec![[0.0f32; 3]; n];
        let r = res as f32;
        for (t, idx) in mesh.triangles.iter().enumerate() {
            texels_of(idx.map(|i| mesh.uvs[i as usize] * r), res, |i, _, b| {
                if tri[i] == NO_TRIANGLE {
                    tri[i] = t as u32;
                    bary[i] = b.to_array();
                }
            });
        }
        let covered: Vec<bool> = tri.iter().map(|&t| t != NO_TRIANGLE).collect();
        let input = dilated_inputs(&covered, res, dilate);
        // Folds: their texels take the point of the surface edge they collapse to.
        for f in folds(mesh) {
            texels_of(f.uv.map(|p| p * r), res, |i, _, b| {
                if tri[i] == NO_TRIANGLE {
                    let mut w = [0.0f32; 3];
                    w[f.si] = b.x;
                    w[f.sj] = b.y + b.z;
                    tri[i] = f.tri;
                    bary[i] = w;
                }
            });
        }
        let surface: Vec<bool> = tri.iter().map(|&t| t != NO_TRIANGLE).collect();
        // Gutters: a texel just off a seam takes the surface beyond it (the nearest seam's
        // side where two reach it), so lookups at the seam read the surface on both sides.
        let mut near = vec![f32::INFINITY; n];
        for g in gutters(mesh) {
            let uv = g.uv.map(|p| p * r);
            texels_of(uv, res, |i, p, b| {
                let d = segment_distance(p, uv[0], uv[1]);
                if !surface[i] && d < near[i] {
                    near[i] = d;
                    let mut w = [0.0f32; 3];
                    for (k, &s) in g.slots.iter().enumerate() {
                        w[s] = b[k];
                    }
                    tri[i] = g.tri;
                    bary[i] = w;
                }
            });
        }
        // Dilation: grow the footprint one ring at a time, copying a covered neighbour.
        for _ in 0..dilate {
            let prev_tri = tri.clone();
            let prev_bary = bary.clone();
            for y in 0..res {
                for x in 0..res {
                    let i = y * res + x;
                    if prev_tri[i] != NO_TRIANGLE {
                        continue;
                    }
                    let nb = [(0i32, -1i32), (-1, 0), (1, 0), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)];
                    for (dx, dy) in nb {
                        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                        if nx < 0 || ny < 0 || nx >= res as i32 || ny >= res as i32 {
                            continue;
                        }
                        let j = ny as usize * res + nx as usize;
                        if prev_tri[j] != NO_TRIANGLE {
                            tri[i] = prev_tri[j];
                            bary[i] = prev_bary[j];
                            break;
                        }
                    }
                }
            }
        }
        // Each texel's surface texel: the one nearest where its point of the surface lies.
        let nearest = nearest_surface(&surface, res);
        let charts = super::gltf::chart_rects(mesh);
        let source = (0..n)
            .map(|i| {
                if surface[i] || tri[i] == NO_TRIANGLE {
                    return nearest[i];
                }
                let idx = mesh.triangles[tri[i] as usize];
                let uv = (0..3).map(|k| mesh.uvs[idx[k] as usize] * bary[i][k]).sum::<Vec2>() * r;
                // Half a texel inside the point's chart, as lookups are kept.
                let c = charts[idx[0] as usize].map(|e| e * r);
                let x = uv.x.clamp(c[0] + 0.5, (c[2] - 0.5).max(c[0] + 0.5)).floor().clamp(0.0, r - 1.0);
                let y = uv.y.clamp(c[1] + 0.5, (c[3] - 0.5).max(c[1] + 0.5)).floor().clamp(0.0, r - 1.0);
                nearest[y as usize * res + x as usize]
            })
            .collect();
        TexelTable { res, tri, bary, covered, surface, source, input }
    }

    /// Share of texels that lie on a chart.
    pub fn coverage(&self) -> f32 {
        self.covered.iter().filter(|&&c| c).count() as f32 / self.covered.len() as f32
    }

    /// Per texel: how far the surface normal turns across the texel, as the variance of its
    /// direction over the texel's square (rad², both axes summed; 0 where the texel has no
    /// triangle). The normal is the one `mesh`'s vertex normals interpolate over the texel's
    /// triangle, whose gradient in UV is constant; a linear change of `g` radians across a
    /// texel has variance `g² / 12`. On a fingertip at this atlas's resolution the normal turns
    /// 20-30° from one texel to the next, more than a nail's specular lobe is wide, so a
    /// texel's centre alone is no measure of the light its square reflects.
    pub fn normal_spread(&self, mesh: &Mesh) -> Vec<f32> {
        let r = self.res as f32;
        self.tri
            .iter()
            .zip(&self.bary)
            .map(|(&t, b)| {
                if t == NO_TRIANGLE {
                    return 0.0;
                }
                let idx = mesh.triangles[t as usize];
                let [u0, u1, u2] = idx.map(|i| mesh.uvs[i as usize] * r);
                let (e1, e2) = (u1 - u0, u2 - u0);
                let det = e1.perp_dot(e2);
                if det.abs() < 1e-12 {
                    return 0.0;
                }
                // ∂b/∂x and ∂b/∂y (texel units) of the barycentrics, then of the normal.
                let db1 = Vec2::new(e2.y, -e2.x) / det;
                let db2 = Vec2::new(-e1.y, e1.x) / det;
                let db = [-(db1 + db2), db1, db2];
                let nv = idx.map(|i| mesh.normals[i as usize]);
                let m: glam::Vec3 = nv.iter().zip(b).map(|(n, w)| *n * *w).sum();
                let len = m.length();
                if len < 1e-6 {
                    return 0.0;
                }
                let u = m / len;
                let turn = |d: glam::Vec3| (d - u * u.dot(d)) / len;
                let dx: glam::Vec3 = nv.iter().zip(&db).map(|(n, g)| *n * g.x).sum();
                let dy: glam::Vec3 = nv.iter().zip(&db).map(|(n, g)| *n * g.y).sum();
                (turn(dx).length_squared() + turn(dy).length_squared()) / 12.0
            })
            .collect()
    }
}

/// For every texel, the nearest surface texel (itself where on the surface), by breadth-first
/// growth over the 8-neighbourhood: filling a texture's off-chart texels from it gives
/// bilinear filtering and mipmaps chart colours to blend at every chart border.
fn nearest_surface(surface: &[bool], res: usize) -> Vec<u32> {
    let n = res * res;
    let mut near = vec![u32::MAX; n];
    let mut front: Vec<usize> = (0..n).filter(|&i| surface[i]).collect();
    for &i in &front {
        near[i] = i as u32;
    }
    while !front.is_empty() {
        let mut next = Vec::new();
        for &i in &front {
            let (x, y) = ((i % res) as i32, (i / res) as i32);
            for (dx, dy) in [(0i32, -1i32), (-1, 0), (1, 0), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= res as i32 || ny >= res as i32 {
                    continue;
                }
                let j = ny as usize * res + nx as usize;
                if near[j] == u32::MAX {
                    near[j] = near[i];
                    next.push(j);
                }
            }
        }
        front = next;
    }
    near
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use std::f32::consts::TAU;

    /// A cylinder around z, `segments` quads around, its chart u = `width` · angle / 2π and
    /// v ∈ [0.25, 0.75], of radius `width` (z = 2π v, so texels are square on the surface),
    /// with radial vertex normals.
    fn cylinder(segments: usize, width: f32) -> Mesh {
        let (mut positions, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
        for v in [0.25f32, 0.75] {
            for j in 0..=segments {
                let a = j as f32 / segments as f32;
                let (s, c) = (a * TAU).sin_cos();
                positions.push(Vec3::new(c * width, s * width, v * TAU));
                normals.push(Vec3::new(c, s, 0.0));
                uvs.push(Vec2::new(a * width, v));
            }
        }
        let row = segments as u32 + 1;
        let triangles =
            (0..segments as u32).flat_map(|j| [[j, j + 1, j + 1 + row], [j, j + 1 + row, j + row]]).collect();
        Mesh { positions, normals, uvs, triangles, ..Mesh::default() }
    }

    /// The networks' input texels are the old chart dilation's: every texel's input entry is
    /// the (triangle, barycentrics) a ring-by-ring dilation of the footprint alone copies
    /// there (covered texels their own), while folds and gutters keep their surface points.
    #[test]
    fn the_networks_read_the_dilated_footprint() {
        let mesh = crate::subject::procedural::generate(&crate::subject::skeleton::Skeleton::default_hand(
            crate::math::Side::Right,
        ))
        .coarse;
        let (res, dilate) = (128, 4);
        let t = TexelTable::build(&mesh, res, dilate);
        // The dilation as the networks' training tables made it, on the footprint's entries.
        let mut tri: Vec<u32> = (0..res * res).map(|i| if t.covered[i] { t.tri[i] } else { NO_TRIANGLE }).collect();
        let mut bary = t.bary.clone();
        for _ in 0..dilate {
            let (pt, pb) = (tri.clone(), bary.clone());
            for y in 0..res {
                for x in 0..res {
                    let i = y * res + x;
                    if pt[i] != NO_TRIANGLE {
                        continue;
                    }
                    for (dx, dy) in [(0i32, -1i32), (-1, 0), (1, 0), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)] {
                        let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                        if nx >= 0 && ny >= 0 && nx < res as i32 && ny < res as i32 {
                            let j = ny as usize * res + nx as usize;
                            if pt[j] != NO_TRIANGLE {
                                (tri[i], bary[i]) = (pt[j], pb[j]);
                                break;
                            }
                        }
                    }
                }
            }
        }
        let mut differ = 0;
        for i in 0..res * res {
            let s = t.input[i] as usize;
            if t.covered[i] {
                assert_eq!(s, i, "a covered texel reads itself");
            } else if tri[i] != NO_TRIANGLE {
                assert!(t.covered[s], "texel {i} reads {s}, off the footprint");
                assert_eq!((t.tri[s], t.bary[s]), (tri[i], bary[i]), "texel {i}");
            }
            // Where the surface table has its own point (a fold, a gutter), it differs.
            differ += (t.surface[i] && !t.covered[i]) as usize;
        }
        assert!(differ > 0, "the hand's atlas has folds");
    }

    /// Around a cylinder the normal turns 2π over the map's width, so 2π / res radians per
    /// texel across it and none along it: a variance of (2π / res)² / 12 at every texel.
    #[test]
    fn the_normal_spread_of_a_cylinder_is_its_turn_per_texel() {
        let (res, mesh) = (64, cylinder(24, 1.0));
        let table = TexelTable::build(&mesh, res, 2);
        let spread = table.normal_spread(&mesh);
        let expect = (TAU / res as f32).powi(2) / 12.0;
        let mut seen = 0;
        for (i, s) in spread.iter().enumerate() {
            if table.covered[i] {
                seen += 1;
                // The chord between vertex normals turns a little faster mid-segment.
                assert!((s / expect - 1.0).abs() < 0.03, "texel {i}: {s:.3e} against {expect:.3e}");
            }
        }
        assert!(seen > res * res / 3, "{seen} covered texels");
    }
}
