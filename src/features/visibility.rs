//! Visibility bits h_im: does a ray from vertex i towards grid direction m escape every hand
//! in the scene? Traced with obvhs (CwBvh, `ray_traverse_miss`) against the posed coarse
//! meshes of all hands, so two hands shadow each other. Only directions in the upper
//! hemisphere of the vertex normal are traced; the rest are marked visible (their cosine
//! weight is zero anyway). Rays start `eps` along the normal, eps = 0.2 % of the hand length
//! (≈ 0.4 mm for the default hand), enough to clear the vertex's own faces.

use crate::envmap::LightGrid;
use crate::subject::mesh::{Mesh, Posed};
use glam::{Quat, Vec3A};
use obvhs::{cwbvh::CwBvh, ray::Ray, triangle::Triangle, BvhBuildParams};
use rayon::prelude::*;
use std::time::Duration;

/// Relative ray-origin offset (fraction of the hand length).
pub const EPS_REL: f32 = 0.002;

/// BVH over the posed coarse triangles of every hand in the scene.
pub struct SceneBvh {
    pub bvh: CwBvh,
    /// Triangles in BVH leaf order (direct indexing in traversal).
    pub tris: Vec<Triangle>,
}

impl SceneBvh {
    pub fn build(hands: &[(&Mesh, &Posed)]) -> SceneBvh {
        let mut tris = Vec::new();
        for (mesh, posed) in hands {
            tris.extend(mesh.triangles.iter().map(|t| Triangle {
                v0: posed.positions[t[0] as usize],
                v1: posed.positions[t[1] as usize],
                v2: posed.positions[t[2] as usize],
            }));
        }
        let mut dt = Duration::ZERO;
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(&tris, BvhBuildParams::very_fast_build(), &mut dt);
        let tris = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
        SceneBvh { bvh, tris }
    }

    /// True if the ray reaches infinity without hitting a triangle.
    #[inline]
    pub fn escapes(&self, origin: Vec3A, dir: Vec3A) -> bool {
        let ray = Ray::new(origin, dir, 0.0, f32::INFINITY);
        self.bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
    }
}

/// Which grid directions visibility is traced along: the shading grid itself (factor 1) or a
/// grid `factor` times coarser in each axis, whose bit then serves all the fine cells inside.
#[derive(Clone, Debug)]
pub struct VisDirections {
    pub factor: usize,
    pub rows: usize,
    pub cols: usize,
    pub dirs: Vec<Vec3A>,
    /// For each shading cell: its visibility direction.
    pub of_cell: Vec<u16>,
    /// For each shading cell: that direction and its 8 neighbours on this grid (φ wraps, θ
    /// clamps), for adaptive refinement.
    pub around: Vec<[u16; 9]>,
}

impl VisDirections {
    pub fn new(grid: &LightGrid, factor: usize) -> VisDirections {
        let f = factor.max(1);
        let (rows, cols) = (grid.rows.div_ceil(f), grid.cols.div_ceil(f));
        let rot = Quat::from_rotation_y(grid.yaw);
        let mut dirs = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                let theta = std::f32::consts::PI * (i as f32 + 0.5) / rows as f32;
                let phi = std::f32::consts::TAU * (j as f32 + 0.5) / cols as f32 - std::f32::consts::PI;
                dirs.push((rot * crate::envmap::direction(theta, phi)).into());
            }
        }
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
        VisDirections { factor: f, rows, cols, dirs, of_cell, around }
    }
    pub fn words(&self) -> usize {
        self.dirs.len().div_ceil(64)
    }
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

/// Trace visibility for every vertex of `posed` that is the first of its position
/// (`dup_of`, see `VertexDedup`); duplicates copy its bits.
pub fn compute(bvh: &SceneBvh, posed: &Posed, dup_of: &[u32], dirs: &VisDirections, eps: f32, out: &mut Visibility) {
    let words = dirs.words();
    let n = posed.positions.len();
    out.words = words;
    out.bits.resize(n * words, 0);
    let rays: u64 = out
        .bits
        .par_chunks_mut(words)
        .enumerate()
        .map(|(v, w)| {
            if dup_of[v] != v as u32 {
                return 0;
            }
            let nrm = posed.normals[v];
            trace_into(bvh, posed.positions[v] + nrm * eps, nrm, &dirs.dirs, w, None)
        })
        .sum();
    copy_to_duplicates(out, dup_of);
    out.rays = rays;
}

/// Adaptive visibility: trace the coarse grid `coarse` first, then a fine (shading-grid)
/// direction only where the coarse bits around it disagree, i.e. near a shadow boundary or
/// the horizon; elsewhere the fine bit copies the coarse one. The result has the fine grid's
/// layout. It can miss an occluder that falls entirely between coarse directions and is
/// surrounded by agreeing ones; `relit bench` measures what that costs.
pub fn compute_adaptive(
    bvh: &SceneBvh,
    posed: &Posed,
    dup_of: &[u32],
    coarse: &VisDirections,
    fine: &VisDirections,
    eps: f32,
    out: &mut Visibility,
) {
    let words = fine.words();
    let n = posed.positions.len();
    out.words = words;
    out.bits.resize(n * words, 0);
    assert!(coarse.dirs.len() <= 512, "adaptive visibility keeps the coarse bits on the stack");
    let rays: u64 = out
        .bits
        .par_chunks_mut(words)
        .enumerate()
        .map(|(v, w)| {
            if dup_of[v] != v as u32 {
                return 0;
            }
            let p = posed.positions[v];
            let nrm = posed.normals[v];
            let o = p + nrm * eps;
            let mut cb = [0u64; 8];
            let mut traced = [0u64; 8];
            let cw = coarse.words();
            let mut count = trace_into(bvh, o, nrm, &coarse.dirs, &mut cb[..cw], Some(&mut traced[..cw]));
            let bit = |c: u16| (cb[c as usize / 64] >> (c % 64)) & 1 == 1;
            // Coarse directions below the horizon were not traced: they do not vote.
            let was_traced = |c: u16| (traced[c as usize / 64] >> (c % 64)) & 1 == 1;
            w.fill(0);
            for (m, d) in fine.dirs.iter().enumerate() {
                let visible = if nrm.dot(*d) <= 0.0 {
                    true
                } else {
                    let a = &coarse.around[m];
                    let mut votes = a.iter().filter(|&&c| was_traced(c)).map(|&c| bit(c));
                    let first = votes.next();
                    if let Some(b0) = first.filter(|&b0| votes.all(|b| b == b0)) {
                        b0
                    } else {
                        count += 1;
                        bvh.escapes(o, *d)
                    }
                };
                if visible {
                    w[m / 64] |= 1 << (m % 64);
                }
            }
            count
        })
        .sum();
    copy_to_duplicates(out, dup_of);
    out.rays = rays;
}

/// Trace `dirs` from origin `o` (normal `nrm`) into `bits`; directions below the horizon are
/// not traced and count as visible (their bit in `traced` stays clear). Returns rays traced.
fn trace_into(
    bvh: &SceneBvh,
    o: Vec3A,
    nrm: Vec3A,
    dirs: &[Vec3A],
    bits: &mut [u64],
    mut traced: Option<&mut [u64]>,
) -> u64 {
    let mut count = 0;
    bits.fill(0);
    if let Some(t) = traced.as_deref_mut() {
        t.fill(0);
    }
    for (m, d) in dirs.iter().enumerate() {
        let visible = if nrm.dot(*d) <= 0.0 {
            true
        } else {
            count += 1;
            if let Some(t) = traced.as_deref_mut() {
                t[m / 64] |= 1 << (m % 64);
            }
            bvh.escapes(o, *d)
        };
        if visible {
            bits[m / 64] |= 1 << (m % 64);
        }
    }
    count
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

/// Vertices that share a position (UV seams, cap poles) share visibility: trace the first.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexDedup {
    pub unique: Vec<u32>,
    /// For every vertex the index of its first occurrence (≤ itself).
    pub dup_of: Vec<u32>,
}

impl VertexDedup {
    pub fn new(mesh: &Mesh) -> VertexDedup {
        let mut first = std::collections::HashMap::new();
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
