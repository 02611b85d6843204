//! Visibility bits h_im: does a ray from vertex i towards grid direction m escape every hand
//! in the scene? Rays are tested against the posed coarse meshes of all hands, so two hands
//! shadow each other. Only directions in the upper hemisphere of the vertex normal are
//! traced; the rest are marked visible (their cosine weight is zero anyway). Rays start
//! `eps` along the normal, eps = 0.2 % of the hand length (≈ 0.4 mm for the default hand),
//! enough to clear the vertex's own faces.
//!
//! **By projection, one direction at a time.** All rays of one grid direction d are parallel,
//! so each direction is solved at once, like a shadow map of the coarse mesh but exact: in
//! a frame (a, b, d) with a × b = d every scene vertex becomes (p·a, p·b, p·d), and the ray
//! from origin o along d hits triangle ABC iff o's (x, y) lies inside the projected
//! triangle and the triangle's depth there is at least o's. The rays' origins are binned in
//! a uniform 2D grid (cells [`CELL_EDGES`] mean edges wide), and each triangle that can stop
//! a ray is tested against the rays in the cells its bounds span. Each test is the
//! triangle's bounds, three edge functions relative to the origin and one weighted depth,
//! without a division; two triangles that share an edge evaluate it from the same two
//! products, so no ray slips between them. The bounds test makes the bits independent of
//! the binning: the GPU twin (`gpu/visibility.wgsl`) bins the triangles instead (one
//! workgroup per direction) and gets the same bits. With AVX2 the triangles of a direction
//! are set up eight at a time (facing, projected corners, bounds, cells: the scalar pass's
//! operations, in its order) and each tests its rays eight at a time (with AVX-512VL masks
//! where the CPU has them); the bits are the scalar pass's exactly (tested, every pass).
//!
//! **Light-facing faces suffice on closed meshes.** A ray that hits anything leaves the last
//! closed surface it crosses through a face whose outward normal faces along the ray (the
//! light), whether it started outside every solid or inside one (a finger's base inside the
//! palm). So for a hand whose coarse mesh is closed and consistently oriented ([`Facing`],
//! checked once per subject: each part of the default hand is a closed tube), only its
//! light-facing triangles are binned, half of them; an open mesh (an imported glTF) bins
//! both sides.
//!
//! Against one obvhs ray per vertex and direction ([`traced`], the reference `relit bench`
//! measures this against) the bits differ only where a ray grazes an edge; the bench prints
//! how many.

pub mod traced;

pub use traced::SceneBvh;

use crate::envmap::LightGrid;
use crate::subject::mesh::{Mesh, Posed};
use glam::{Quat, Vec3A};
use rayon::prelude::*;
use std::cell::RefCell;
use std::collections::HashMap;

/// Relative ray-origin offset (fraction of the hand length).
pub const EPS_REL: f32 = 0.002;

/// Width of a ray-binning cell in mean triangle edges: finer cells test fewer rays per
/// triangle but visit more cells (0.3-1 measured alike on the default hand).
pub const CELL_EDGES: f32 = 0.4;

/// Height of a ray-binning cell in widths: a triangle's rays then lie in few rows of cells
/// (each row a contiguous run of the sorted rays), each run narrow (2-4 measured alike).
pub const CELL_ROWS: f32 = 3.0;

/// Most cells along either axis of a direction's grid (bounds the counting-sort table).
pub const MAX_CELLS_AXIS: usize = 256;

/// Which directions visibility is traced along: the shading grid itself (factor 1) or a
/// grid `factor` times coarser in each axis, whose bit then serves all the fine cells inside.
/// Each direction points where its cells' light comes from: the energy centroid of the
/// cells it covers ([`LightGrid::centroids`], weighted by each cell's grey E ω), so a sun
/// anywhere in its cell casts its shadows from where it is, not from the cell's centre (up
/// to 8° away at 16×32); the cells' geometric centre where they hold no light.
#[derive(Clone, Debug)]
pub struct VisDirections {
    pub factor: usize,
    pub rows: usize,
    pub cols: usize,
    pub dirs: Vec<Vec3A>,
    /// For each direction d: the unit vectors a, b with a × b = d that span the plane its
    /// rays project onto (the same floats on the CPU and the GPU).
    pub frames: Vec<[Vec3A; 2]>,
    /// For each shading cell: its visibility direction.
    pub of_cell: Vec<u16>,
    /// For each shading cell: that direction and its 8 neighbours on this grid (φ wraps, θ
    /// clamps), for adaptive refinement.
    pub around: Vec<[u16; 9]>,
    /// A hash of `dirs`' bits: two tables with the same key trace the same rays.
    pub key: u64,
}

impl VisDirections {
    /// The directions of [`VisDirections`] for `grid` at `factor` (cheap: a pass over the
    /// cells), and their key.
    pub fn directions(grid: &LightGrid, factor: usize) -> (Vec<Vec3A>, u64) {
        let f = factor.max(1);
        let (rows, cols) = (grid.rows.div_ceil(f), grid.cols.div_ceil(f));
        let rot = Quat::from_rotation_y(grid.yaw);
        let mut dirs = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                let mut acc = glam::DVec3::ZERO;
                if grid.centroids.len() == grid.rows * grid.cols {
                    for fi in i * f..((i + 1) * f).min(grid.rows) {
                        for fj in j * f..((j + 1) * f).min(grid.cols) {
                            let m = fi * grid.cols + fj;
                            let e =
                                grid.radiance[m].iter().map(|&c| c as f64).sum::<f64>() * grid.solid_angle[m] as f64;
                            if e > 0.0 {
                                acc += grid.centroids[m].as_dvec3() * e;
                            }
                        }
                    }
                }
                let d = if acc.length() > 0.0 {
                    Vec3A::from(acc.normalize().as_vec3())
                } else {
                    let theta = std::f32::consts::PI * (i as f32 + 0.5) / rows as f32;
                    let phi = std::f32::consts::TAU * (j as f32 + 0.5) / cols as f32 - std::f32::consts::PI;
                    (rot * crate::envmap::direction(theta, phi)).into()
                };
                dirs.push(d);
            }
        }
        let mut key = 0xcbf2_9ce4_8422_2325u64 ^ (f as u64);
        for d in &dirs {
            for c in d.to_array() {
                key = (key ^ c.to_bits() as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
        (dirs, key)
    }

    pub fn new(grid: &LightGrid, factor: usize) -> VisDirections {
        let f = factor.max(1);
        let (rows, cols) = (grid.rows.div_ceil(f), grid.cols.div_ceil(f));
        let (dirs, key) = Self::directions(grid, f);
        let frames = dirs.iter().map(|&d| projection_frame(d)).collect();
        let of_cell: Vec<u16> =
            (0..grid.rows * grid.cols).map(|m| ((m / grid.cols) / f * cols + (m % grid.cols) / f) as u16).collect();
        let around = (0..grid.rows * grid.cols)
            .map(|m: usize| {
                let c = of_cell[m] as usize;
                let (i, j) = ((c / cols) as isize, (c % cols) as isize);
                let mut a = [0u16; 9];
                let mut k = 0;
                for di in -1..=1isize {
                    for dj in -1..=1isize {
                        let ii = (i + di).clamp(0, rows as isize - 1) as usize;
                        let jj = (j + dj).rem_euclid(cols as isize) as usize;
                        a[k] = (ii * cols + jj) as u16;
                        k += 1;
                    }
                }
                a
            })
            .collect();
        VisDirections { factor: f, rows, cols, dirs, frames, of_cell, around, key }
    }
    pub fn words(&self) -> usize {
        self.dirs.len().div_ceil(64)
    }

    /// A table of the given directions, each its own cell (one row of `dirs.len()`): the
    /// sharp lights' ([`super::sharp`]).
    pub fn of(dirs: Vec<Vec3A>) -> VisDirections {
        let mut key = 0xcbf2_9ce4_8422_2325u64 ^ 0x5a;
        for d in &dirs {
            for c in d.to_array() {
                key = (key ^ c.to_bits() as u64).wrapping_mul(0x0100_0000_01b3);
            }
        }
        let frames = dirs.iter().map(|&d| projection_frame(d)).collect();
        let n = dirs.len();
        VisDirections {
            factor: 1,
            rows: 1,
            cols: n,
            dirs,
            frames,
            of_cell: (0..n as u16).collect(),
            around: (0..n as u16).map(|c| [c; 9]).collect(),
            key,
        }
    }
}

/// Unit a, b perpendicular to the unit `d` with a × b = d.
pub fn projection_frame(d: Vec3A) -> [Vec3A; 2] {
    let up = if d.y.abs() < 0.9 { Vec3A::Y } else { Vec3A::X };
    let a = up.cross(d).normalize();
    [a, d.cross(a)]
}

/// Per-vertex visibility bitsets (bit set = light reaches the vertex).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Visibility {
    pub words: usize,
    pub bits: Vec<u64>,
    /// Rays traced for the last computation.
    pub rays: u64,
}

impl Visibility {
    #[inline]
    pub fn get(&self, v: usize, m: usize) -> bool {
        (self.bits[v * self.words + m / 64] >> (m % 64)) & 1 == 1
    }
    /// All directions visible (visibility off).
    pub fn all_visible(&mut self, vertices: usize, dirs: usize) {
        self.words = dirs.div_ceil(64);
        self.bits.clear();
        self.bits.resize(vertices * self.words, u64::MAX);
        self.rays = 0;
    }
}

/// Vertices that share a position (UV seams, cap poles) share visibility: trace the first.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexDedup {
    pub unique: Vec<u32>,
    /// For every vertex the index of its first occurrence (≤ itself).
    pub dup_of: Vec<u32>,
}

impl VertexDedup {
    pub fn new(mesh: &Mesh) -> VertexDedup {
        let mut first = HashMap::new();
        let mut dup_of = Vec::with_capacity(mesh.positions.len());
        let mut unique = Vec::new();
        for (i, p) in mesh.positions.iter().enumerate() {
            let key = p.to_array().map(f32::to_bits);
            let r = *first.entry(key).or_insert_with(|| {
                unique.push(i as u32);
                i as u32
            });
            dup_of.push(r);
        }
        VertexDedup { unique, dup_of }
    }
}

/// Which faces of a hand's coarse mesh can stop a ray (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Facing {
    /// Closed, triangles wound counter-clockwise seen from outside: only the faces whose
    /// outward normal faces the light are binned.
    Outward,
    /// Closed, wound the other way: the same faces, found by the opposite sign.
    Inward,
    /// Not closed (a border edge, an edge of three triangles, or inconsistent winding): every
    /// face, both sides.
    Open,
}

impl Facing {
    /// Classify `mesh`: closed when, over positions merged within 1e-5 of its size (seams
    /// and cap poles repeat a point up to rounding), every directed edge of its
    /// non-degenerate triangles appears once and its reverse once, but for holes of no
    /// area (the slivers mesh generation drops: each border loop encloses under 1e-3 of a
    /// mean triangle); then outward when the enclosed signed volume is positive.
    pub fn of(mesh: &Mesh) -> Facing {
        let id = merge_close(&mesh.positions, 1e-5);
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        let (mut volume, mut area) = (0.0f64, 0.0f64);
        let mut faces = 0usize;
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|v| id[v as usize]);
            if a == b || b == c || a == c {
                continue;
            }
            for e in [(a, b), (b, c), (c, a)] {
                *edges.entry(e).or_default() += 1;
            }
            let [p, q, r] = t.map(|i| mesh.positions[i as usize].as_dvec3());
            volume += p.dot(q.cross(r));
            area += 0.5 * (q - p).cross(r - p).length();
            faces += 1;
        }
        if faces == 0 || edges.values().any(|&n| n != 1) {
            return Facing::Open;
        }
        // Border edges, by their start: each border loop must enclose no area.
        let mut next: HashMap<u32, u32> = HashMap::new();
        for &(a, b) in edges.keys() {
            if !edges.contains_key(&(b, a)) && next.insert(a, b).is_some() {
                return Facing::Open; // two border edges leave one vertex: not a thin hole
            }
        }
        let at = |v: u32| mesh.positions[v as usize].as_dvec3();
        let tiny = 1e-3 * area / faces as f64;
        while let Some((&start, _)) = next.iter().next() {
            let (mut v, mut loop_area) = (start, glam::DVec3::ZERO);
            for _ in 0..=next.len() {
                let Some(w) = next.remove(&v) else { return Facing::Open };
                loop_area += at(v).cross(at(w));
                v = w;
                if v == start {
                    break;
                }
            }
            if v != start || 0.5 * loop_area.length() > tiny {
                return Facing::Open;
            }
        }
        if volume > 0.0 {
            Facing::Outward
        } else {
            Facing::Inward
        }
    }
}

/// For each point, the first point within `rel` of the points' extent of it (transitively):
/// union-find over a hash grid of that cell size.
fn merge_close(points: &[glam::Vec3], rel: f32) -> Vec<u32> {
    let (lo, hi) = points.iter().fold((glam::Vec3::MAX, glam::Vec3::MIN), |(l, h), p| (l.min(*p), h.max(*p)));
    let eps = (rel * (hi - lo).length()).max(f32::MIN_POSITIVE);
    let cell = |p: glam::Vec3| (p / eps).floor().as_ivec3();
    let mut grid: HashMap<glam::IVec3, Vec<u32>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell(*p)).or_default().push(i as u32);
    }
    let mut parent: Vec<u32> = (0..points.len() as u32).collect();
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for (i, p) in points.iter().enumerate() {
        let c = cell(*p);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    for &j in grid.get(&(c + glam::IVec3::new(dx, dy, dz))).into_iter().flatten() {
                        if j < i as u32 && points[j as usize].distance(*p) <= eps {
                            let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j));
                            // The smaller index is the root: each group's root is its first point.
                            parent[a.max(b) as usize] = a.min(b);
                        }
                    }
                }
            }
        }
    }
    (0..points.len() as u32).map(|i| find(&mut parent, i)).collect()
}

/// One hand of the scene as visibility sees it: its mesh and pose (occluders) and the rays
/// from its vertices.
#[derive(Clone, Copy)]
pub struct HandRays<'a> {
    pub mesh: &'a Mesh,
    pub posed: &'a Posed,
    pub dedup: &'a VertexDedup,
    pub facing: Facing,
    /// Ray-origin offset along the normal (metres).
    pub eps: f32,
}

/// Visibility of every hand of a scene, with the buffers reused from frame to frame.
#[derive(Default)]
pub struct Tracer {
    /// Every hand's posed vertices, concatenated (x, y, z apart, so projecting them
    /// vectorises).
    px: Vec<f32>,
    py: Vec<f32>,
    pz: Vec<f32>,
    /// Triangles indexing `pos`, hand after hand, and their (unnormalised) normals.
    tris: Vec<[u32; 3]>,
    normals: Vec<Vec3A>,
    /// The same apart (corner by corner, axis by axis), for the vector setup.
    ti: Vec<u32>,
    tj: Vec<u32>,
    tk: Vec<u32>,
    nx: Vec<f32>,
    ny: Vec<f32>,
    nz: Vec<f32>,
    /// Tests only: the widest pass a direction may take (`Simd::Avx512` allows every one the
    /// CPU has).
    #[cfg(test)]
    widest: Simd,
    /// Each hand's triangle range and facing.
    ranges: Vec<(std::ops::Range<usize>, Facing)>,
    /// Width of a binning cell (metres).
    cell: f32,
    /// Direction-major bits: per direction, each hand's vertices as 64-bit words.
    cols: Vec<u64>,
    /// Adaptive mode: the coarse directions' bits and which of them were traced.
    coarse: Vec<u64>,
    coarse_traced: Vec<u64>,
}

/// One direction's work (per thread, reused): the scene projected, and the rays to trace
/// binned by where their origins project.
#[derive(Default)]
struct DirScratch {
    /// Projected scene vertices (x, y, depth), and the cell (column, row) each lies in.
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    gx: Vec<u16>,
    gy: Vec<u16>,
    /// The rays, as gathered: projected origin and the bit they decide (word · 64 + bit of
    /// the direction's column).
    rays: Vec<([f32; 3], u32)>,
    /// The rays sorted by cell (x, y, depth apart), and whether a triangle stops each.
    sx: Vec<f32>,
    sy: Vec<f32>,
    sz: Vec<f32>,
    slot: Vec<u32>,
    /// Per sorted ray: all ones once a triangle stops it (u32 lanes for the vector test).
    hit: Vec<u32>,
    /// Counting sort: first ray of each cell (cells + 1).
    start: Vec<u32>,
    cell_of: Vec<u32>,
    /// Adaptive mode: the vertices a fine direction traces (direction-major words).
    refine: Vec<u64>,
    x0: f32,
    y0: f32,
    x1: f32,
    y1: f32,
    inv: f32,
    nx: usize,
    ny: usize,
}

thread_local! {
    static SCRATCH: RefCell<DirScratch> = RefCell::new(DirScratch::default());
}

#[inline(always)]
fn dot(p: Vec3A, a: Vec3A) -> f32 {
    // Spelled out (not glam's dot) so the sum runs in the order the WGSL twin uses.
    p.x * a.x + p.y * a.y + p.z * a.z
}

/// (b − a) × (c − a), spelled out in the order the WGSL twin uses.
#[inline(always)]
fn face_normal(a: Vec3A, b: Vec3A, c: Vec3A) -> Vec3A {
    let (u, v) = (b - a, c - a);
    Vec3A::new(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x)
}

/// `a.min(b)` and `a.max(b)` as one instruction each (the operands are finite: NaN
/// handling, which `f32::min` spends instructions on, is not needed).
#[inline(always)]
fn lo(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}
#[inline(always)]
fn hi(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// A triangle projected along a direction: corners (x, y, depth) × 3 counter-clockwise in
/// (a, b), its (x, y) bounds and its deepest corner.
struct Projected {
    c: [f32; 9],
    lo: [f32; 2],
    hi: [f32; 2],
    top: f32,
}

impl Projected {
    #[inline(always)]
    fn new(c: [f32; 9]) -> Projected {
        Projected {
            c,
            lo: [lo(lo(c[0], c[3]), c[6]), lo(lo(c[1], c[4]), c[7])],
            hi: [hi(hi(c[0], c[3]), c[6]), hi(hi(c[1], c[4]), c[7])],
            top: hi(hi(c[2], c[5]), c[8]),
        }
    }

    /// Does the ray from projected origin `o` (x, y, depth) hit the triangle? Its bounds
    /// first (a ray beyond its deepest corner or outside its (x, y) box cannot), so the
    /// answer cannot depend on how the caller binned; then three edge functions relative to
    /// the origin (two triangles sharing an edge compute it from the same two products,
    /// negated, so no ray slips between them) and the triangle's depth at o against o's, all
    /// without a division.
    #[inline(always)]
    fn hits(&self, ox: f32, oy: f32, oz: f32) -> bool {
        // Every comparison is evaluated (`&`, not `&&`): no branch to mispredict.
        let inside =
            (oz <= self.top) & (ox >= self.lo[0]) & (ox <= self.hi[0]) & (oy >= self.lo[1]) & (oy <= self.hi[1]);
        let t = &self.c;
        let (ax, ay, bx, by, cx, cy) = (t[0] - ox, t[1] - oy, t[3] - ox, t[4] - oy, t[6] - ox, t[7] - oy);
        let w0 = bx * cy - by * cx;
        let w1 = cx * ay - cy * ax;
        let w2 = ax * by - ay * bx;
        // The triangle's depth at o, less o's, times twice its area.
        let depth = w0 * (t[2] - oz) + w1 * (t[5] - oz) + w2 * (t[8] - oz);
        inside & (w0 >= 0.0) & (w1 >= 0.0) & (w2 >= 0.0) & (depth >= 0.0)
    }
}

impl DirScratch {
    /// Trace the gathered `rays` along `d` (frame `f`): bin them by their projected origins,
    /// then test every triangle that can stop a ray against the rays in the cells its
    /// bounds span. Afterwards `hit[k]` says whether sorted ray k (bit `slot[k]`) is stopped.
    fn trace(&mut self, tr: &Tracer, f: &[Vec3A; 2], d: Vec3A) {
        let n = self.rays.len();
        self.slot.clear();
        self.hit.clear();
        if n == 0 {
            return;
        }
        // The grid over the rays' origins: triangles beyond it stop nothing.
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for (o, _) in &self.rays {
            x0 = lo(x0, o[0]);
            x1 = hi(x1, o[0]);
            y0 = lo(y0, o[1]);
            y1 = hi(y1, o[1]);
        }
        let cell = tr.cell.max(1e-9);
        (self.x0, self.y0, self.x1, self.y1) = (x0, y0, x1, y1);
        // Cells CELL_ROWS times taller than wide (see there).
        let fit = |w: f32, inv: f32| {
            if w * inv >= MAX_CELLS_AXIS as f32 - 1.0 {
                (MAX_CELLS_AXIS as f32 - 1.0) / w
            } else {
                inv
            }
        };
        let inv = fit(x1 - x0, 1.0 / cell);
        let inv_y = fit(y1 - y0, 1.0 / (cell * CELL_ROWS));
        self.inv = inv;
        self.nx = ((x1 - x0) * inv) as usize + 1;
        self.ny = ((y1 - y0) * inv_y) as usize + 1;
        // Counting sort of the rays by cell: `start[c]` is cell c's first ray.
        let cells = self.nx * self.ny;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.cell_of.clear();
        for (o, _) in &self.rays {
            let (mx, my) = ((self.nx - 1) as f32, (self.ny - 1) as f32);
            let i = ((o[0] - x0) * inv).max(0.0).min(mx) as usize;
            let j = ((o[1] - y0) * inv_y).max(0.0).min(my) as usize;
            let c = j * self.nx + i;
            self.cell_of.push(c as u32);
            self.start[c] += 1;
        }
        let mut sum = 0;
        for s in &mut self.start {
            let here = *s;
            *s = sum;
            sum += here;
        }
        for v in [&mut self.sx, &mut self.sy, &mut self.sz] {
            v.clear();
            v.resize(n + PAD, f32::NAN);
        }
        self.slot.resize(n, 0);
        self.hit.resize(n + PAD, 0);
        // Fill each cell from its end down, with `start[c + 1]` as the cursor: it ends at cell
        // c's first ray, so the table is then `start` shifted by one.
        for (k, &c) in self.cell_of.iter().enumerate().rev() {
            let at = &mut self.start[c as usize + 1];
            *at -= 1;
            let (o, slot) = self.rays[k];
            let a = *at as usize;
            (self.sx[a], self.sy[a], self.sz[a], self.slot[a]) = (o[0], o[1], o[2], slot);
        }
        self.start.rotate_left(1);
        self.start[cells] = n as u32;
        // The scene projected, and in cells.
        let [a, b] = *f;
        let proj = |out: &mut Vec<f32>, u: Vec3A| {
            out.clear();
            out.extend(tr.px.iter().zip(&tr.py).zip(&tr.pz).map(|((x, y), z)| x * u.x + y * u.y + z * u.z));
        };
        proj(&mut self.x, a);
        proj(&mut self.y, b);
        proj(&mut self.z, d);
        // Each vertex's cell (clamped to the grid, then truncated: the same monotonic map as
        // the rays', so a triangle's cells are the bounds of its corners' cells).
        let (mx, my) = ((self.nx - 1) as f32, (self.ny - 1) as f32);
        self.gx.clear();
        self.gx.extend(self.x.iter().map(|x| ((x - x0) * inv).max(0.0).min(mx) as u16));
        self.gy.clear();
        self.gy.extend(self.y.iter().map(|y| ((y - y0) * inv_y).max(0.0).min(my) as u16));
        let splat = Splat {
            tr,
            d,
            xs: &self.x,
            ys: &self.y,
            zs: &self.z,
            gx: &self.gx,
            gy: &self.gy,
            sx: &self.sx,
            sy: &self.sy,
            sz: &self.sz,
            start: &self.start,
            nx: self.nx,
            ny: self.ny,
            inv,
            inv_y,
            bounds: [x0, x1, y0, y1],
        };
        #[cfg(test)]
        let widest = tr.widest;
        #[cfg(not(test))]
        let widest = Simd::Avx512;
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if widest >= Simd::Avx512 && has!("avx2") && has!("avx512f") && has!("avx512vl") {
                // SAFETY: the CPU has AVX2, AVX-512F and AVX-512VL (checked just above).
                unsafe { splat.run_avx512(&mut self.hit) };
                return;
            }
            if widest >= Simd::Avx2 && has!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                unsafe { splat.run_avx2(&mut self.hit) };
                return;
            }
        }
        splat.run::<Scalar>(&mut self.hit);
    }
}

/// One direction's triangle pass (see [`DirScratch::trace`]): its inputs, borrowed.
struct Splat<'a> {
    tr: &'a Tracer,
    d: Vec3A,
    xs: &'a [f32],
    ys: &'a [f32],
    zs: &'a [f32],
    gx: &'a [u16],
    gy: &'a [u16],
    /// The rays sorted by cell, padded with [`PAD`] NaNs (a whole vector past the last ray
    /// can be loaded).
    sx: &'a [f32],
    sy: &'a [f32],
    sz: &'a [f32],
    start: &'a [u32],
    /// The grid: cells along x and y, and cells per metre along each.
    nx: usize,
    ny: usize,
    inv: f32,
    inv_y: f32,
    /// The rays' (x, y) bounds: x0, x1, y0, y1.
    bounds: [f32; 4],
}

/// The triangle passes, narrowest first: each gives the same bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(not(test), allow(dead_code))]
enum Simd {
    Scalar,
    /// Triangles set up eight at a time, rays tested eight at a time.
    Avx2,
    /// The same, the ray tests with AVX-512VL masks (compares chained into one mask, the
    /// hits stored through it).
    #[default]
    Avx512,
}

/// Rays past the last one that the vector tests may load.
const PAD: usize = 8;

/// How a run of consecutive rays is tested against one triangle: the same operations in the
/// same order either way, so both give the same bits.
trait RowTest {
    /// `hit[q] |= t.hits(ray q)` for q in r0..r1 (`hit` and the rays padded by [`PAD`]).
    fn row(t: &Projected, sp: &Splat, hit: &mut [u32], r0: usize, r1: usize);
}

struct Scalar;

impl RowTest for Scalar {
    #[inline(always)]
    fn row(t: &Projected, sp: &Splat, hit: &mut [u32], r0: usize, r1: usize) {
        for q in r0..r1 {
            hit[q] |= u32::from(t.hits(sp.sx[q], sp.sy[q], sp.sz[q])).wrapping_neg();
        }
    }
}

#[cfg(target_arch = "x86_64")]
struct Avx2;

#[cfg(target_arch = "x86_64")]
impl RowTest for Avx2 {
    /// Eight rays at a time. No FMA: each product is rounded on its own, as in
    /// [`Projected::hits`], so the bits are the scalar test's.
    #[inline(always)]
    fn row(t: &Projected, sp: &Splat, hit: &mut [u32], r0: usize, r1: usize) {
        use std::arch::x86_64::*;
        assert!(r1 + PAD <= sp.sx.len() + 1 && r1 + PAD <= hit.len() + 1 && r0 <= r1);
        // SAFETY: only called from `run_avx2` (AVX2 present); every load and store stays
        // within the padded arrays (asserted above, r0 + 8 ≤ r1 + 7 < len + PAD).
        unsafe {
            let v = _mm256_set1_ps;
            let (top, lx, hx, ly, hy) = (v(t.top), v(t.lo[0]), v(t.hi[0]), v(t.lo[1]), v(t.hi[1]));
            let c = &t.c;
            let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            let zero = _mm256_setzero_ps();
            let mut q = r0;
            while q < r1 {
                let ox = _mm256_loadu_ps(sp.sx.as_ptr().add(q));
                let oy = _mm256_loadu_ps(sp.sy.as_ptr().add(q));
                let oz = _mm256_loadu_ps(sp.sz.as_ptr().add(q));
                let inside = _mm256_and_ps(
                    _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(oz, top), _mm256_cmp_ps::<_CMP_GE_OQ>(ox, lx)),
                    _mm256_and_ps(
                        _mm256_and_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(ox, hx), _mm256_cmp_ps::<_CMP_GE_OQ>(oy, ly)),
                        _mm256_cmp_ps::<_CMP_LE_OQ>(oy, hy),
                    ),
                );
                let (ax, ay) = (_mm256_sub_ps(v(c[0]), ox), _mm256_sub_ps(v(c[1]), oy));
                let (bx, by) = (_mm256_sub_ps(v(c[3]), ox), _mm256_sub_ps(v(c[4]), oy));
                let (cx, cy) = (_mm256_sub_ps(v(c[6]), ox), _mm256_sub_ps(v(c[7]), oy));
                let w0 = _mm256_sub_ps(_mm256_mul_ps(bx, cy), _mm256_mul_ps(by, cx));
                let w1 = _mm256_sub_ps(_mm256_mul_ps(cx, ay), _mm256_mul_ps(cy, ax));
                let w2 = _mm256_sub_ps(_mm256_mul_ps(ax, by), _mm256_mul_ps(ay, bx));
                let depth = _mm256_add_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(w0, _mm256_sub_ps(v(c[2]), oz)),
                        _mm256_mul_ps(w1, _mm256_sub_ps(v(c[5]), oz)),
                    ),
                    _mm256_mul_ps(w2, _mm256_sub_ps(v(c[8]), oz)),
                );
                let edges = _mm256_and_ps(
                    _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(w0, zero), _mm256_cmp_ps::<_CMP_GE_OQ>(w1, zero)),
                    _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(w2, zero), _mm256_cmp_ps::<_CMP_GE_OQ>(depth, zero)),
                );
                let valid = _mm256_cmpgt_epi32(_mm256_set1_epi32((r1 - q) as i32), lane);
                let m = _mm256_and_si256(_mm256_castps_si256(_mm256_and_ps(inside, edges)), valid);
                let h = hit.as_mut_ptr().add(q) as *mut __m256i;
                _mm256_storeu_si256(h, _mm256_or_si256(_mm256_loadu_si256(h), m));
                q += 8;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
struct Avx512;

#[cfg(target_arch = "x86_64")]
impl RowTest for Avx512 {
    /// Eight rays at a time, as [`Avx2`], each comparison narrowing one mask (the valid
    /// lanes first) and the hits stored through it: the same operations on the same lanes,
    /// so the same bits.
    #[inline(always)]
    fn row(t: &Projected, sp: &Splat, hit: &mut [u32], r0: usize, r1: usize) {
        use std::arch::x86_64::*;
        assert!(r1 <= sp.sx.len() && r1 <= sp.sy.len() && r1 <= sp.sz.len() && r1 <= hit.len() && r0 <= r1);
        // SAFETY: only called from `run_avx512` (AVX2, AVX-512F and VL present); the loads
        // and the store are masked to the lanes below r1, within every array (asserted).
        unsafe {
            let v = _mm256_set1_ps;
            let (top, lx, hx, ly, hy) = (v(t.top), v(t.lo[0]), v(t.hi[0]), v(t.lo[1]), v(t.hi[1]));
            let c = &t.c;
            let zero = _mm256_setzero_ps();
            let ones = _mm256_set1_epi32(-1);
            let mut q = r0;
            while q < r1 {
                let left = r1 - q;
                let valid: __mmask8 = if left >= 8 { 0xff } else { ((1u32 << left) - 1) as u8 };
                let ox = _mm256_maskz_loadu_ps(valid, sp.sx.as_ptr().add(q));
                let oy = _mm256_maskz_loadu_ps(valid, sp.sy.as_ptr().add(q));
                let oz = _mm256_maskz_loadu_ps(valid, sp.sz.as_ptr().add(q));
                let mut k = _mm256_mask_cmp_ps_mask::<_CMP_LE_OQ>(valid, oz, top);
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, ox, lx);
                k = _mm256_mask_cmp_ps_mask::<_CMP_LE_OQ>(k, ox, hx);
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, oy, ly);
                k = _mm256_mask_cmp_ps_mask::<_CMP_LE_OQ>(k, oy, hy);
                let (ax, ay) = (_mm256_sub_ps(v(c[0]), ox), _mm256_sub_ps(v(c[1]), oy));
                let (bx, by) = (_mm256_sub_ps(v(c[3]), ox), _mm256_sub_ps(v(c[4]), oy));
                let (cx, cy) = (_mm256_sub_ps(v(c[6]), ox), _mm256_sub_ps(v(c[7]), oy));
                let w0 = _mm256_sub_ps(_mm256_mul_ps(bx, cy), _mm256_mul_ps(by, cx));
                let w1 = _mm256_sub_ps(_mm256_mul_ps(cx, ay), _mm256_mul_ps(cy, ax));
                let w2 = _mm256_sub_ps(_mm256_mul_ps(ax, by), _mm256_mul_ps(ay, bx));
                let depth = _mm256_add_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(w0, _mm256_sub_ps(v(c[2]), oz)),
                        _mm256_mul_ps(w1, _mm256_sub_ps(v(c[5]), oz)),
                    ),
                    _mm256_mul_ps(w2, _mm256_sub_ps(v(c[8]), oz)),
                );
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, w0, zero);
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, w1, zero);
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, w2, zero);
                k = _mm256_mask_cmp_ps_mask::<_CMP_GE_OQ>(k, depth, zero);
                _mm256_mask_storeu_epi32(hit.as_mut_ptr().add(q) as *mut i32, k, ones);
                q += 8;
            }
        }
    }
}

impl Splat<'_> {
    /// Every triangle that can stop a ray, against the rays in the cells its bounds span.
    #[inline(always)]
    fn run<R: RowTest>(&self, hit: &mut [u32]) {
        for (range, facing) in &self.tr.ranges {
            for t in range.clone() {
                self.triangle::<R>(t, *facing, hit);
            }
        }
    }

    /// Triangle `t` (of a hand facing `facing`), if it can stop a ray, against the rays in
    /// the cells its bounds span.
    #[inline(always)]
    fn triangle<R: RowTest>(&self, t: usize, facing: Facing, hit: &mut [u32]) {
        let (xs, ys, zs, gx, gy) = (self.xs, self.ys, self.zs, self.gx, self.gy);
        let [x0, x1, y0, y1] = self.bounds;
        let s = dot(self.tr.normals[t], self.d);
        let keep = match facing {
            Facing::Outward => s > 0.0,
            Facing::Inward => s < 0.0,
            Facing::Open => s != 0.0,
        };
        if !keep {
            return;
        }
        let [i, j, k] = self.tr.tris[t].map(|v| v as usize);
        // Counter-clockwise in (a, b): the side the light sees first.
        let (j, k) = if s > 0.0 { (j, k) } else { (k, j) };
        let p = Projected::new([xs[i], ys[i], zs[i], xs[j], ys[j], zs[j], xs[k], ys[k], zs[k]]);
        if p.hi[0] < x0 || p.lo[0] > x1 || p.hi[1] < y0 || p.lo[1] > y1 {
            return;
        }
        let (i0, i1) = (gx[i].min(gx[j]).min(gx[k]) as usize, gx[i].max(gx[j]).max(gx[k]) as usize);
        let (j0, j1) = (gy[i].min(gy[j]).min(gy[k]) as usize, gy[i].max(gy[j]).max(gy[k]) as usize);
        self.rows::<R>(&p, [i0, i1, j0, j1], hit);
    }

    /// The rays of cells [i0, i1] × [j0, j1] against `p`.
    #[inline(always)]
    fn rows<R: RowTest>(&self, p: &Projected, [i0, i1, j0, j1]: [usize; 4], hit: &mut [u32]) {
        for cj in j0..=j1 {
            let row = cj * self.nx;
            let (r0, r1) = (self.start[row + i0] as usize, self.start[row + i1 + 1] as usize);
            R::row(p, self, hit, r0, r1);
        }
    }

    /// [`Splat::run`] compiled for AVX2: eight rays a test, and the triangles set up eight at
    /// a time (facing, projected corners, bounds and cells, the same operations in the same
    /// order as [`Splat::triangle`], so the same triangles reach the same rows).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, hit: &mut [u32]) {
        // SAFETY: AVX2 is present (the caller checked).
        unsafe { self.setup8::<Avx2>(hit) }
    }

    /// [`Splat::run_avx2`] with the ray tests of [`Avx512`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512vl")]
    unsafe fn run_avx512(&self, hit: &mut [u32]) {
        // SAFETY: AVX2, AVX-512F and VL are present (the caller checked).
        unsafe { self.setup8::<Avx512>(hit) }
    }

    /// The triangles eight at a time (see [`Splat::run_avx2`]), the rays tested by `R`; only
    /// inlined into a function compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn setup8<R: RowTest>(&self, hit: &mut [u32]) {
        use std::arch::x86_64::*;
        let tr = self.tr;
        let [x0, x1, y0, y1] = self.bounds;
        let (mx, my) = ((self.nx - 1) as f32, (self.ny - 1) as f32);
        let (inv, inv_y) = (self.inv, self.inv_y);
        // SAFETY: AVX2 is present (the caller checked); every gather reads an index of a
        // triangle corner, which `set_scene` made an index into the projected vertices, and
        // every plain load reads 8 triangles below `range.end` ≤ the SoA arrays' length.
        unsafe {
            let v = _mm256_set1_ps;
            let (dx, dy, dz) = (v(self.d.x), v(self.d.y), v(self.d.z));
            let zero = _mm256_setzero_ps();
            let (bx0, bx1, by0, by1) = (v(x0), v(x1), v(y0), v(y1));
            let (vinv, vinv_y, vmx, vmy) = (v(inv), v(inv_y), v(mx), v(my));
            let (xs, ys, zs) = (self.xs.as_ptr(), self.ys.as_ptr(), self.zs.as_ptr());
            let lane = |a: __m256| -> [f32; 8] { std::mem::transmute(a) };
            let ilane = |a: __m256i| -> [i32; 8] { std::mem::transmute(a) };
            for (range, facing) in &tr.ranges {
                let mut t = range.start;
                while t + 8 <= range.end {
                    let ld = |a: &[f32]| _mm256_loadu_ps(a.as_ptr().add(t));
                    let li = |a: &[u32]| _mm256_loadu_si256(a.as_ptr().add(t) as *const __m256i);
                    // s = n·d, as `dot` sums it.
                    let s = _mm256_add_ps(
                        _mm256_add_ps(_mm256_mul_ps(ld(&tr.nx), dx), _mm256_mul_ps(ld(&tr.ny), dy)),
                        _mm256_mul_ps(ld(&tr.nz), dz),
                    );
                    let pos = _mm256_cmp_ps::<_CMP_GT_OQ>(s, zero);
                    let keep = match facing {
                        Facing::Outward => pos,
                        Facing::Inward => _mm256_cmp_ps::<_CMP_LT_OQ>(s, zero),
                        Facing::Open => _mm256_cmp_ps::<_CMP_NEQ_UQ>(s, zero),
                    };
                    if _mm256_movemask_ps(keep) == 0 {
                        t += 8;
                        continue;
                    }
                    let (vi, vj0, vk0) = (li(&tr.ti), li(&tr.tj), li(&tr.tk));
                    // Counter-clockwise in (a, b): j and k swap where s ≤ 0.
                    let pm = _mm256_castps_si256(pos);
                    let vj = _mm256_blendv_epi8(vk0, vj0, pm);
                    let vk = _mm256_blendv_epi8(vj0, vk0, pm);
                    let g = |p: *const f32, ix: __m256i| _mm256_i32gather_ps::<4>(p, ix);
                    let (ax, ay, az) = (g(xs, vi), g(ys, vi), g(zs, vi));
                    let (bxv, byv, bzv) = (g(xs, vj), g(ys, vj), g(zs, vj));
                    let (cxv, cyv, czv) = (g(xs, vk), g(ys, vk), g(zs, vk));
                    // `Projected::new`: min and max as `lo` and `hi` take them.
                    let lx = _mm256_min_ps(_mm256_min_ps(ax, bxv), cxv);
                    let ly = _mm256_min_ps(_mm256_min_ps(ay, byv), cyv);
                    let hx = _mm256_max_ps(_mm256_max_ps(ax, bxv), cxv);
                    let hy = _mm256_max_ps(_mm256_max_ps(ay, byv), cyv);
                    let top = _mm256_max_ps(_mm256_max_ps(az, bzv), czv);
                    let out = _mm256_or_ps(
                        _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(hx, bx0), _mm256_cmp_ps::<_CMP_GT_OQ>(lx, bx1)),
                        _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(hy, by0), _mm256_cmp_ps::<_CMP_GT_OQ>(ly, by1)),
                    );
                    let mut live = _mm256_movemask_ps(_mm256_andnot_ps(out, keep)) as u32;
                    if live == 0 {
                        t += 8;
                        continue;
                    }
                    // Each corner's cell, as `trace` computes gx and gy.
                    let cell = |c: __m256, o: __m256, iv: __m256, m: __m256| {
                        _mm256_cvttps_epi32(_mm256_min_ps(
                            _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(c, o), iv), zero),
                            m,
                        ))
                    };
                    let (gxa, gxb, gxc) =
                        (cell(ax, bx0, vinv, vmx), cell(bxv, bx0, vinv, vmx), cell(cxv, bx0, vinv, vmx));
                    let (gya, gyb, gyc) =
                        (cell(ay, by0, vinv_y, vmy), cell(byv, by0, vinv_y, vmy), cell(cyv, by0, vinv_y, vmy));
                    let i0 = ilane(_mm256_min_epi32(_mm256_min_epi32(gxa, gxb), gxc));
                    let i1 = ilane(_mm256_max_epi32(_mm256_max_epi32(gxa, gxb), gxc));
                    let j0 = ilane(_mm256_min_epi32(_mm256_min_epi32(gya, gyb), gyc));
                    let j1 = ilane(_mm256_max_epi32(_mm256_max_epi32(gya, gyb), gyc));
                    let c = [ax, ay, az, bxv, byv, bzv, cxv, cyv, czv].map(lane);
                    let (lx, ly, hx, hy, top) = (lane(lx), lane(ly), lane(hx), lane(hy), lane(top));
                    while live != 0 {
                        let l = live.trailing_zeros() as usize;
                        live &= live - 1;
                        let p = Projected {
                            c: std::array::from_fn(|q| c[q][l]),
                            lo: [lx[l], ly[l]],
                            hi: [hx[l], hy[l]],
                            top: top[l],
                        };
                        let cells = [i0[l], i1[l], j0[l], j1[l]].map(|x| x as usize);
                        self.rows::<R>(&p, cells, hit);
                    }
                    t += 8;
                }
                for t in t..range.end {
                    self.triangle::<R>(t, *facing, hit);
                }
            }
        }
    }
}

impl Tracer {
    /// Take the scene's occluders for this frame.
    fn set_scene(&mut self, hands: &[HandRays]) {
        self.px.clear();
        self.py.clear();
        self.pz.clear();
        self.tris.clear();
        self.normals.clear();
        self.ranges.clear();
        for v in [&mut self.ti, &mut self.tj, &mut self.tk] {
            v.clear();
        }
        for v in [&mut self.nx, &mut self.ny, &mut self.nz] {
            v.clear();
        }
        let (mut edge_sum, mut edges) = (0.0f64, 0usize);
        for h in hands {
            let base = self.px.len() as u32;
            let first = self.tris.len();
            self.px.extend(h.posed.positions.iter().map(|p| p.x));
            self.py.extend(h.posed.positions.iter().map(|p| p.y));
            self.pz.extend(h.posed.positions.iter().map(|p| p.z));
            self.tris.extend(h.mesh.triangles.iter().map(|t| t.map(|v| v + base)));
            self.ranges.push((first..self.tris.len(), h.facing));
            for t in &self.tris[first..] {
                self.ti.push(t[0]);
                self.tj.push(t[1]);
                self.tk.push(t[2]);
            }
            for t in &h.mesh.triangles {
                let [p, q, r] = t.map(|v| h.posed.positions[v as usize]);
                self.normals.push(face_normal(p, q, r));
                edge_sum += (p.distance(q) + q.distance(r) + r.distance(p)) as f64;
                edges += 3;
            }
        }
        self.cell = CELL_EDGES * (edge_sum / edges.max(1) as f64) as f32;
        for n in &self.normals {
            self.nx.push(n.x);
            self.ny.push(n.y);
            self.nz.push(n.z);
        }
    }

    /// Words per direction in `cols`: each hand's vertices rounded up to 64.
    fn col_words(hands: &[HandRays]) -> (Vec<usize>, usize) {
        let mut off = Vec::with_capacity(hands.len());
        let mut w = 0;
        for h in hands {
            off.push(w);
            w += h.posed.positions.len().div_ceil(64);
        }
        (off, w)
    }

    /// Visibility of every hand along `dirs` into `out[i]` (hand i); returns rays traced.
    pub fn compute(&mut self, hands: &[HandRays], dirs: &VisDirections, out: &mut [&mut Visibility]) -> u64 {
        self.set_scene(hands);
        let (off, stride) = Self::col_words(hands);
        let mut cols = std::mem::take(&mut self.cols);
        cols.clear();
        cols.resize(dirs.dirs.len() * stride, 0);
        let this = &*self;
        let rays = cols
            .par_chunks_mut(stride)
            .enumerate()
            .fold(
                || vec![0u64; hands.len()],
                |mut rays, (m, col)| {
                    SCRATCH.with_borrow_mut(|s| this.trace_direction(s, hands, &off, dirs, m, None, col, &mut rays));
                    rays
                },
            )
            .reduce(|| vec![0u64; hands.len()], sum_counts);
        scatter(&cols, stride, &off, hands, dirs.dirs.len(), out, &rays);
        self.cols = cols;
        rays.iter().sum()
    }

    /// Adaptive visibility: trace the coarse grid `coarse` first, then a fine (shading-grid)
    /// direction only where the coarse bits around it disagree, i.e. near a shadow boundary
    /// or the horizon; elsewhere the fine bit copies the coarse one. The result has the fine
    /// grid's layout. It can miss an occluder that falls entirely between coarse directions
    /// and is surrounded by agreeing ones; `relit bench` measures what that costs. Coarse
    /// directions below a vertex's horizon were not traced there and do not vote; a fine
    /// direction with no traced neighbour is traced. Returns rays traced.
    pub fn compute_adaptive(
        &mut self,
        hands: &[HandRays],
        coarse: &VisDirections,
        fine: &VisDirections,
        out: &mut [&mut Visibility],
    ) -> u64 {
        self.set_scene(hands);
        let (off, stride) = Self::col_words(hands);
        let mut cb = std::mem::take(&mut self.coarse);
        let mut ct = std::mem::take(&mut self.coarse_traced);
        let mut cols = std::mem::take(&mut self.cols);
        for (buf, n) in [(&mut cb, coarse.dirs.len()), (&mut ct, coarse.dirs.len()), (&mut cols, fine.dirs.len())] {
            buf.clear();
            buf.resize(n * stride, 0);
        }
        let this = &*self;
        let zero = || vec![0u64; hands.len()];
        let coarse_rays = cb
            .par_chunks_mut(stride)
            .zip(ct.par_chunks_mut(stride))
            .enumerate()
            .fold(zero, |mut rays, (m, (col, traced))| {
                SCRATCH
                    .with_borrow_mut(|s| this.trace_direction(s, hands, &off, coarse, m, Some(traced), col, &mut rays));
                rays
            })
            .reduce(zero, sum_counts);
        let vote = Votes { cb: &cb, ct: &ct, stride, around: &coarse.around };
        let fine_rays = cols
            .par_chunks_mut(stride)
            .enumerate()
            .fold(zero, |mut rays, (m, col)| {
                SCRATCH.with_borrow_mut(|s| this.refine_direction(s, hands, &off, fine, m, &vote, col, &mut rays));
                rays
            })
            .reduce(zero, sum_counts);
        let rays = sum_counts(coarse_rays, fine_rays);
        scatter(&cols, stride, &off, hands, fine.dirs.len(), out, &rays);
        self.cols = cols;
        self.coarse = cb;
        self.coarse_traced = ct;
        rays.iter().sum()
    }

    /// One direction for every unique vertex: `col` gets each hand's bits (1: visible;
    /// below the horizon counts as visible) and, with `traced`, which vertices were traced;
    /// `rays[h]` counts hand h's rays.
    #[allow(clippy::too_many_arguments)]
    fn trace_direction(
        &self,
        s: &mut DirScratch,
        hands: &[HandRays],
        off: &[usize],
        dirs: &VisDirections,
        m: usize,
        mut traced: Option<&mut [u64]>,
        col: &mut [u64],
        rays: &mut [u64],
    ) {
        let d = dirs.dirs[m];
        let f = &dirs.frames[m];
        s.rays.clear();
        for ((h, &o), r) in hands.iter().zip(off).zip(rays.iter_mut()) {
            let before = s.rays.len();
            for &v in &h.dedup.unique {
                let v = v as usize;
                let n = h.posed.normals[v];
                let (w, bit) = (o + v / 64, 1u64 << (v % 64));
                if dot(n, d) <= 0.0 {
                    col[w] |= bit;
                    continue;
                }
                if let Some(t) = traced.as_deref_mut() {
                    t[w] |= bit;
                }
                let p = h.posed.positions[v] + n * h.eps;
                s.rays.push(([dot(p, f[0]), dot(p, f[1]), dot(p, d)], (w * 64 + v % 64) as u32));
            }
            *r += (s.rays.len() - before) as u64;
        }
        s.trace(self, f, d);
        for (&slot, &hit) in s.slot.iter().zip(&s.hit) {
            if hit == 0 {
                col[slot as usize / 64] |= 1 << (slot % 64);
            }
        }
    }

    /// One fine direction of adaptive visibility (see [`Tracer::compute_adaptive`]): the
    /// vote of the traced coarse neighbours where they agree, a ray where they do not.
    #[allow(clippy::too_many_arguments)]
    fn refine_direction(
        &self,
        s: &mut DirScratch,
        hands: &[HandRays],
        off: &[usize],
        fine: &VisDirections,
        m: usize,
        vote: &Votes,
        col: &mut [u64],
        rays: &mut [u64],
    ) {
        let d = fine.dirs[m];
        let around = &vote.around[m];
        // Above-horizon unique vertices first, into `col`.
        for (h, &o) in hands.iter().zip(off) {
            for &v in &h.dedup.unique {
                let v = v as usize;
                if dot(h.posed.normals[v], d) > 0.0 {
                    col[o + v / 64] |= 1 << (v % 64);
                }
            }
        }
        s.refine.clear();
        for (w, c) in col.iter_mut().enumerate() {
            let (vis, decided) = vote.word(around, w);
            let above = *c;
            s.refine.push(above & !decided);
            // Below the horizon: visible; decided: the vote; refined: traced below.
            *c = !above | (decided & vis);
        }
        let f = &fine.frames[m];
        s.rays.clear();
        for ((h, &o), r) in hands.iter().zip(off).zip(rays.iter_mut()) {
            let before = s.rays.len();
            for &v in &h.dedup.unique {
                let v = v as usize;
                let w = o + v / 64;
                if s.refine[w] & (1u64 << (v % 64)) == 0 {
                    continue;
                }
                let n = h.posed.normals[v];
                let p = h.posed.positions[v] + n * h.eps;
                s.rays.push(([dot(p, f[0]), dot(p, f[1]), dot(p, d)], (w * 64 + v % 64) as u32));
            }
            *r += (s.rays.len() - before) as u64;
        }
        s.trace(self, f, d);
        for (&slot, &hit) in s.slot.iter().zip(&s.hit) {
            if hit == 0 {
                col[slot as usize / 64] |= 1 << (slot % 64);
            }
        }
    }
}

/// The coarse pass of adaptive visibility, as votes for the fine directions.
struct Votes<'a> {
    /// Per coarse direction and word: visible bits, and which vertices were traced.
    cb: &'a [u64],
    ct: &'a [u64],
    stride: usize,
    /// Per fine direction: its coarse direction and that one's 8 neighbours.
    around: &'a [[u16; 9]],
}

impl Votes<'_> {
    /// For word `w` of a fine direction with coarse neighbourhood `around`: the agreed bit
    /// (1: visible) and where the traced neighbours agree at all (none traced: undecided).
    #[inline]
    fn word(&self, around: &[u16; 9], w: usize) -> (u64, u64) {
        let (mut all_vis, mut all_occ, mut any) = (!0u64, !0u64, 0u64);
        for &c in around {
            let i = c as usize * self.stride + w;
            let (b, t) = (self.cb[i], self.ct[i]);
            all_vis &= b | !t;
            all_occ &= !b | !t;
            any |= t;
        }
        (all_vis, any & (all_vis | all_occ))
    }
}

fn sum_counts(mut a: Vec<u64>, b: Vec<u64>) -> Vec<u64> {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
    a
}

/// Direction-major columns into each hand's vertex-major bitsets (64×64 bit transposes),
/// then seam duplicates take the bits of their first vertex.
fn scatter(
    cols: &[u64],
    stride: usize,
    off: &[usize],
    hands: &[HandRays],
    dirs: usize,
    out: &mut [&mut Visibility],
    rays: &[u64],
) {
    let words = dirs.div_ceil(64);
    for (((h, &o), vis), &r) in hands.iter().zip(off).zip(out.iter_mut()).zip(rays) {
        let n = h.posed.positions.len();
        vis.words = words;
        vis.bits.clear();
        vis.bits.resize(n * words, 0);
        let mut block = [0u64; 64];
        for w in 0..words {
            for vb in 0..n.div_ceil(64) {
                for (b, x) in block.iter_mut().enumerate() {
                    let m = w * 64 + b;
                    *x = if m < dirs { cols[m * stride + o + vb] } else { 0 };
                }
                transpose64(&mut block);
                for (j, &x) in block.iter().enumerate().take(n - vb * 64) {
                    vis.bits[(vb * 64 + j) * words + w] = x;
                }
            }
        }
        copy_to_duplicates(vis, &h.dedup.dup_of);
        vis.rays = r;
    }
}

/// Transpose a 64×64 bit matrix in place: afterwards bit c of row r is what bit r of row c
/// was (rows are u64s, bit 0 the least significant).
fn transpose64(a: &mut [u64; 64]) {
    let mut j = 32;
    let mut m: u64 = 0x0000_0000_FFFF_FFFF;
    while j != 0 {
        let mut k = 0;
        while k < 64 {
            let t = ((a[k] >> j) ^ a[k + j]) & m;
            a[k] ^= t << j;
            a[k + j] ^= t;
            k = (k + j + 1) & !j;
        }
        j >>= 1;
        m ^= m << j;
    }
}

/// Seam duplicates take the bits of the first vertex at their position.
fn copy_to_duplicates(out: &mut Visibility, dup_of: &[u32]) {
    let words = out.words;
    for (v, &r) in dup_of.iter().enumerate() {
        let r = r as usize;
        if r != v {
            out.bits.copy_within(r * words..(r + 1) * words, v * words);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envmap::Envmap;
    use crate::math::Side;
    use crate::subject::mesh::skin;
    use crate::subject::pose::Pose;
    use crate::subject::Subject;
    use glam::Vec3;

    fn grid(yaw_deg: f32) -> LightGrid {
        LightGrid::from_envmap_without_parts(&Envmap::new(64, 32, [1.0; 3]), 16, 32, yaw_deg, 1)
    }

    #[test]
    fn visibility_looks_where_the_light_is() {
        // One bright texel (a sun) off its cell's centre, on a dim uniform sky.
        let sunlit = |col: usize| {
            let mut env = Envmap::new(256, 128, [0.01; 3]);
            env.data[37 * 256 + col] = [500.0; 3];
            (env.texel_direction(37, col), env)
        };
        let (sun, env) = sunlit(201);
        for yaw in [0.0f32, 73.0] {
            let g = LightGrid::from_envmap_without_parts(&env, 16, 32, yaw, 1);
            let to_sun = Quat::from_rotation_y(yaw.to_radians()) * sun;
            let m = g.cell_of(to_sun);
            assert!(Vec3::from(g.dirs[m]).angle_between(to_sun).to_degrees() > 2.0, "the sun is off its cell's centre");
            // Each factor's direction over the sun's cell points at the sun: the sky around it
            // holds 1/800 of its light per cell.
            for (f, most) in [(1, 0.05f32), (2, 0.2), (4, 0.8)] {
                let d = VisDirections::new(&g, f);
                let at = Vec3::from(d.dirs[d.of_cell[m] as usize]).angle_between(to_sun).to_degrees();
                assert!(at < most, "factor {f}, yaw {yaw}: traced {at}° from the sun");
                assert!(d.dirs.iter().all(|v| v.is_normalized()));
            }
            // The uniform sky's cells keep a direction inside themselves.
            let d = VisDirections::new(&g, 1);
            for k in (0..g.len()).filter(|&k| k != m) {
                assert_eq!(g.cell_of(d.dirs[k].into()), k, "cell {k}");
            }
        }
        // Moving the sun by one texel inside its cell changes the directions and their key;
        // the same envmap gives the same key.
        let g = |env: &Envmap| LightGrid::from_envmap_without_parts(env, 16, 32, 0.0, 1);
        let (a, b) = (VisDirections::new(&g(&env), 1), VisDirections::new(&g(&sunlit(202).1), 1));
        assert_ne!(a.key, b.key);
        assert_eq!(a.key, VisDirections::new(&g(&env), 1).key);
        // Where there is no light the cells' centres are traced, as the shading grid has them.
        let black = LightGrid::from_envmap_without_parts(&Envmap::new(64, 32, [0.0; 3]), 16, 32, 30.0, 1);
        assert_eq!(VisDirections::new(&black, 1).dirs, black.dirs);
    }

    /// The scene of `poses` (the right hand, then the left beside it when two are given).
    fn scene(s: &Subject, poses: &[&str]) -> (Vec<Posed>, Vec<VertexDedup>, Vec<Facing>) {
        let mut out = (Vec::new(), Vec::new(), Vec::new());
        for (k, name) in poses.iter().enumerate() {
            let side = if k == 0 { Side::Right } else { Side::Left };
            let h = s.hand(side).unwrap();
            let mut pose = Pose::preset(name, side).unwrap();
            // The second hand faces the first, a little in front of it, so they shadow each other.
            if k == 1 {
                pose.root.translation += Vec3::new(0.03, 0.04, 0.02);
            }
            let mut posed = Posed::default();
            skin(&h.coarse, &pose.skinning_matrices(&h.skeleton), &mut posed);
            let dedup = VertexDedup::new(&h.coarse);
            out.2.push(Facing::of(&h.coarse));
            out.0.push(posed);
            out.1.push(dedup);
        }
        out
    }

    fn rays<'a>(s: &'a Subject, posed: &'a [Posed], dedup: &'a [VertexDedup], facing: &[Facing]) -> Vec<HandRays<'a>> {
        (0..posed.len())
            .map(|k| {
                let h = &s.hands[k];
                HandRays {
                    mesh: &h.coarse,
                    posed: &posed[k],
                    dedup: &dedup[k],
                    facing: facing[k],
                    eps: EPS_REL * h.skeleton.length(),
                }
            })
            .collect()
    }

    #[test]
    fn transpose64_transposes() {
        let mut a = [0u64; 64];
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for r in a.iter_mut() {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            *r = x;
        }
        let before = a;
        transpose64(&mut a);
        for r in 0..64 {
            for c in 0..64 {
                assert_eq!((a[r] >> c) & 1, (before[c] >> r) & 1, "({r}, {c})");
            }
        }
    }

    #[test]
    fn default_hands_are_closed_and_outward() {
        let s = Subject::default_subject();
        for h in &s.hands {
            assert_eq!(Facing::of(&h.coarse), Facing::Outward, "{:?}", h.side());
        }
        // Reversing every triangle turns it inward; dropping one opens it.
        let mut m = s.hands[0].coarse.clone();
        let d = VertexDedup::new(&m);
        m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        assert_eq!(Facing::of(&m), Facing::Inward);
        let keep = m
            .triangles
            .iter()
            .position(|t| t.iter().map(|&v| d.dup_of[v as usize]).collect::<std::collections::HashSet<_>>().len() == 3)
            .unwrap();
        m.triangles.remove(keep);
        assert_eq!(Facing::of(&m), Facing::Open);
    }

    /// Bits traced by projection against bits traced ray by ray with obvhs: (differing
    /// traced bits, traced bits).
    fn against_rays(poses: &[&str], factor: usize, yaw: f32) -> (usize, usize) {
        let s = Subject::default_subject();
        let (posed, dedup, facing) = scene(&s, poses);
        let hands = rays(&s, &posed, &dedup, &facing);
        let dirs = VisDirections::new(&grid(yaw), factor);
        let mut ours: Vec<Visibility> = (0..hands.len()).map(|_| Visibility::default()).collect();
        let rays = Tracer::default().compute(&hands, &dirs, &mut ours.iter_mut().collect::<Vec<_>>());
        let meshes: Vec<_> = hands.iter().map(|h| (h.mesh, h.posed)).collect();
        let bvh = SceneBvh::build(&meshes);
        let (mut diff, mut traced) = (0, 0);
        for (k, h) in hands.iter().enumerate() {
            let mut reference = Visibility::default();
            traced::compute(&bvh, h.posed, &h.dedup.dup_of, &dirs, h.eps, &mut reference);
            assert_eq!(ours[k].words, reference.words);
            assert_eq!(ours[k].rays, reference.rays, "the same rays are traced");
            traced += reference.rays as usize;
            for v in 0..h.posed.positions.len() {
                for m in 0..dirs.dirs.len() {
                    if ours[k].get(v, m) != reference.get(v, m) {
                        assert!(h.posed.normals[v].dot(dirs.dirs[m]) > 0.0, "an untraced bit differs");
                        diff += 1;
                    }
                }
            }
        }
        assert_eq!(rays as usize, traced);
        (diff, traced)
    }

    // The two tracers round differently only where a ray passes within float rounding of a
    // triangle's edge: a few bits in a million at most (none on these scenes). More than 1e-5 of the bits would be a
    // systematic difference (a missed face class, a wrong depth test), not rounding.
    #[test]
    fn projection_gives_the_rays_bits() {
        for (poses, factor, yaw) in [
            (&["fist"][..], 1, 0.0),
            (&["pinch"][..], 1, 37.0),
            (&["relaxed", "open"][..], 1, 0.0),
            (&["point"][..], 2, 0.0),
        ] {
            let (diff, traced) = against_rays(poses, factor, yaw);
            eprintln!("{poses:?}, factor {factor}: {diff} of {traced} bits differ from the rays'");
            assert!(traced > 100_000 / factor / factor, "{poses:?}: {traced} rays");
            assert!((diff as f64) <= 1e-5 * traced as f64, "{poses:?}/{factor}: {diff} of {traced} bits differ");
        }
    }

    /// The vector passes (triangles set up eight at a time, rays tested eight at a time with
    /// AVX2, or with AVX-512VL masks) give the scalar pass's bits exactly: every facing
    /// rule, one and two hands, grid and adaptive directions. (A pass the CPU lacks falls
    /// back to the next narrower one.)
    #[test]
    fn the_vector_pass_gives_the_scalar_bits() {
        let s = Subject::default_subject();
        let g = grid(23.0);
        let (full, coarse) = (VisDirections::new(&g, 1), VisDirections::new(&g, 2));
        for (poses, rule) in [
            (&["fist"][..], None),
            (&["relaxed", "open"][..], None),
            (&["pinch"][..], Some(Facing::Open)),
            (&["point"][..], Some(Facing::Inward)),
        ] {
            let (posed, dedup, mut facing) = scene(&s, poses);
            if let Some(r) = rule {
                facing.iter_mut().for_each(|f| *f = r);
            }
            let hands = rays(&s, &posed, &dedup, &facing);
            let run = |widest: Simd, adaptive: bool| {
                let mut out: Vec<Visibility> = (0..hands.len()).map(|_| Visibility::default()).collect();
                let mut t = Tracer { widest, ..Tracer::default() };
                let mut refs: Vec<&mut Visibility> = out.iter_mut().collect();
                if adaptive {
                    t.compute_adaptive(&hands, &coarse, &full, &mut refs);
                } else {
                    t.compute(&hands, &full, &mut refs);
                }
                out
            };
            for adaptive in [false, true] {
                let b = run(Simd::Scalar, adaptive);
                let blocked: usize =
                    b.iter().map(|v| v.bits.iter().map(|w| w.count_zeros() as usize).sum::<usize>()).sum();
                assert!(blocked > 1000, "{poses:?}: only {blocked} rays blocked");
                for pass in [Simd::Avx2, Simd::Avx512] {
                    let a = run(pass, adaptive);
                    assert_eq!(
                        a, b,
                        "{poses:?} ({rule:?}, adaptive {adaptive}): {pass:?} differs from the scalar pass"
                    );
                }
            }
        }
    }

    #[test]
    fn adaptive_by_projection_follows_the_ray_traced_rule() {
        let s = Subject::default_subject();
        let (posed, dedup, facing) = scene(&s, &["relaxed", "fist"]);
        let hands = rays(&s, &posed, &dedup, &facing);
        let g = grid(0.0);
        let (coarse, fine) = (VisDirections::new(&g, 2), VisDirections::new(&g, 1));
        let mut ours: Vec<Visibility> = (0..hands.len()).map(|_| Visibility::default()).collect();
        Tracer::default().compute_adaptive(&hands, &coarse, &fine, &mut ours.iter_mut().collect::<Vec<_>>());
        let meshes: Vec<_> = hands.iter().map(|h| (h.mesh, h.posed)).collect();
        let bvh = SceneBvh::build(&meshes);
        for (k, h) in hands.iter().enumerate() {
            let mut reference = Visibility::default();
            traced::compute_adaptive(&bvh, h.posed, &h.dedup.dup_of, &coarse, &fine, h.eps, &mut reference);
            let diff = ours[k].bits.iter().zip(&reference.bits).map(|(a, b)| (a ^ b).count_ones() as u64).sum::<u64>();
            // A coarse bit that rounds the other way changes which fine rays are traced, so
            // allow a few more than the grid modes' rounding.
            assert!(diff * 5_000 < reference.rays, "hand {k}: {diff} bits differ over {} rays", reference.rays);
            let r = ours[k].rays as f64 / reference.rays as f64;
            assert!((0.99..1.01).contains(&r), "hand {k}: {} rays against {}", ours[k].rays, reference.rays);
        }
    }

    /// A unit square (two triangles) at height 1 above the origin, facing up or down.
    fn square(up: bool) -> Mesh {
        let mut m = Mesh {
            positions: vec![
                Vec3::new(-1.0, 1.0, -1.0),
                Vec3::new(1.0, 1.0, -1.0),
                Vec3::new(1.0, 1.0, 1.0),
                Vec3::new(-1.0, 1.0, 1.0),
            ],
            triangles: if up { vec![[0, 2, 1], [0, 3, 2]] } else { vec![[0, 1, 2], [0, 2, 3]] },
            ..Mesh::default()
        };
        m.normals = vec![Vec3::Y; 4];
        m
    }

    fn one_vertex(p: Vec3, n: Vec3) -> (Mesh, Posed) {
        let m = Mesh { positions: vec![p], normals: vec![n], ..Mesh::default() };
        let posed = Posed { positions: vec![p.into()], normals: vec![n.into()] };
        (m, posed)
    }

    #[test]
    fn an_open_sheet_shadows_from_either_side() {
        let g = grid(0.0);
        let dirs = VisDirections::new(&g, 1);
        let up = dirs.dirs.iter().position(|d| d.y > 0.99).unwrap();
        for facing_up in [true, false] {
            let sheet = square(facing_up);
            let d = VertexDedup::new(&sheet);
            assert_eq!(Facing::of(&sheet), Facing::Open);
            let sp = Posed {
                positions: sheet.positions.iter().map(|&p| p.into()).collect(),
                normals: sheet.normals.iter().map(|&p| p.into()).collect(),
            };
            let (vm, vp) = one_vertex(Vec3::ZERO, Vec3::Y);
            let vd = VertexDedup::new(&vm);
            let hands = [
                HandRays { mesh: &vm, posed: &vp, dedup: &vd, facing: Facing::Open, eps: 1e-3 },
                HandRays { mesh: &sheet, posed: &sp, dedup: &d, facing: Facing::Open, eps: 1e-3 },
            ];
            let mut out = [Visibility::default(), Visibility::default()];
            let [a, b] = &mut out;
            Tracer::default().compute(&hands, &dirs, &mut [a, b]);
            assert!(
                !out[0].get(0, up),
                "the sheet above (facing {}) casts no shadow",
                if facing_up { "up" } else { "down" }
            );
            // Near the horizon the ray passes beside the sheet.
            let low = dirs.dirs.iter().position(|d| d.y > 0.0 && d.y < 0.2).unwrap();
            assert!(out[0].get(0, low));
        }
    }

    #[test]
    fn a_point_inside_a_closed_solid_sees_nothing() {
        // A box (the default hand's palm would do; a box keeps the test readable) around a
        // vertex: every direction above its horizon is blocked, by light-facing faces alone.
        let mut m = Mesh::default();
        let c = [-1.0f32, 1.0];
        for x in c {
            for y in c {
                for z in c {
                    m.positions.push(Vec3::new(x, y, z) * 0.05);
                }
            }
        }
        // Faces of the cube, counter-clockwise seen from outside.
        let quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
        for q in quads {
            m.triangles.push([q[0], q[1], q[2]]);
            m.triangles.push([q[0], q[2], q[3]]);
        }
        m.normals = m.positions.iter().map(|p| p.normalize()).collect();
        let d = VertexDedup::new(&m);
        assert_eq!(Facing::of(&m), Facing::Outward);
        let bp = Posed {
            positions: m.positions.iter().map(|&p| p.into()).collect(),
            normals: m.normals.iter().map(|&p| p.into()).collect(),
        };
        let (vm, vp) = one_vertex(Vec3::new(0.01, -0.02, 0.005), Vec3::new(0.3, 0.9, 0.1).normalize());
        let vd = VertexDedup::new(&vm);
        let dirs = VisDirections::new(&grid(10.0), 1);
        let hands = [
            HandRays { mesh: &vm, posed: &vp, dedup: &vd, facing: Facing::Open, eps: 1e-4 },
            HandRays { mesh: &m, posed: &bp, dedup: &d, facing: Facing::Outward, eps: 1e-4 },
        ];
        let mut out = [Visibility::default(), Visibility::default()];
        let [a, b] = &mut out;
        let traced = Tracer::default().compute(&hands, &dirs, &mut [a, b]);
        assert!(traced > 0);
        let n: Vec3A = vp.normals[0];
        for (m, d) in dirs.dirs.iter().enumerate() {
            assert_eq!(out[0].get(0, m), n.dot(*d) <= 0.0, "direction {m}");
        }
        // A corner of the box sees out of it over its whole upper hemisphere (its normal is
        // the diagonal, and any such direction leaves the box's octant).
        assert!((0..dirs.dirs.len()).all(|k| out[1].get(7, k)), "corner (+, +, +) is shadowed somewhere");
    }
}
