//! Per-vertex features → texel-aligned UV maps by barycentric interpolation through the
//! subject's precomputed texel table. Output: channels-first f32 planes [C][res][res].

use crate::subject::atlas::{TexelTable, NO_TRIANGLE};
use crate::subject::mesh::Mesh;
use rayon::prelude::*;

pub fn project<const C: usize>(mesh: &Mesh, table: &TexelTable, per_vertex: &[[f32; C]], out: &mut Vec<f32>) {
    let res = table.res;
    out.resize(C * res * res, 0.0);
    // One task per (channel, row): rows of every plane are independent.
    out.par_chunks_mut(res).enumerate().for_each(|(k, row)| {
        let (c, y) = (k / res, k % res);
        for (x, o) in row.iter_mut().enumerate() {
            let i = y * res + x;
            let t = table.tri[i];
            *o = if t == NO_TRIANGLE {
                0.0
            } else {
                let tri = mesh.triangles[t as usize];
                let b = table.bary[i];
                b[0] * per_vertex[tri[0] as usize][c]
                    + b[1] * per_vertex[tri[1] as usize][c]
                    + b[2] * per_vertex[tri[2] as usize][c]
            };
        }
    });
}
