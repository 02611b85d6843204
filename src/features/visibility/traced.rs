//! The ray-traced reference for visibility: one obvhs occlusion ray (CwBvh,
//! `ray_traverse_miss`) per vertex and direction against the posed coarse meshes of every
//! hand. The frame computes the same bits by projection ([`super::compute`]); this tracer is
//! what `relit bench` measures that against (bits and time), and a general occlusion query
//! for evaluation (`nn::eval`) and tests.

use super::{copy_to_duplicates, VisDirections, Visibility};
use crate::subject::mesh::{Mesh, Posed};
use glam::Vec3A;
use obvhs::{cwbvh::CwBvh, ray::Ray, triangle::Triangle, BvhBuildParams};
use rayon::prelude::*;
use std::time::Duration;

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

/// Trace visibility for every vertex of `posed` that is the first of its position
/// (`dup_of`, see [`super::VertexDedup`]); duplicates copy its bits.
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

/// Adaptive visibility by rays: [`super::compute_adaptive`]'s rule, each ray traced alone.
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
