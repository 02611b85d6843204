//! Texel → (triangle, barycentrics) tables: how per-vertex features reach texel-aligned UV maps.

use super::mesh::Mesh;
use crate::math::barycentric_2d;
use glam::Vec2;

pub const NO_TRIANGLE: u32 = u32::MAX;

/// For every texel of a res×res map: the triangle under its centre and the barycentric
/// weights of that centre. Texels off every chart take the entry of the nearest covered
/// texel within `dilate` texels (chart dilation), so bilinear lookups near chart borders
/// never read background; `covered` tells the true footprint.
#[derive(Clone, Debug, PartialEq)]
pub struct TexelTable {
    pub res: usize,
    pub tri: Vec<u32>,
    pub bary: Vec<[f32; 3]>,
    pub covered: Vec<bool>,
}

impl TexelTable {
    pub fn build(mesh: &Mesh, res: usize, dilate: usize) -> TexelTable {
        let n = res * res;
        let mut tri = vec![NO_TRIANGLE; n];
        let mut bary = vec![[0.0f32; 3]; n];
        let r = res as f32;
        for (t, idx) in mesh.triangles.iter().enumerate() {
            let uv = idx.map(|i| mesh.uvs[i as usize] * r);
            let lo = uv[0].min(uv[1]).min(uv[2]);
            let hi = uv[0].max(uv[1]).max(uv[2]);
            let x0 = (lo.x - 0.5).ceil().max(0.0) as usize;
            let y0 = (lo.y - 0.5).ceil().max(0.0) as usize;
            let x1 = ((hi.x - 0.5).floor() as isize).min(res as isize - 1);
            let y1 = ((hi.y - 0.5).floor() as isize).min(res as isize - 1);
            for y in y0 as isize..=y1 {
                for x in x0 as isize..=x1 {
                    let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let Some(b) = barycentric_2d(p, uv[0], uv[1], uv[2]) else {
                        continue;
                    };
                    if b.min_element() >= -1e-5 {
                        let i = y as usize * res + x as usize;
                        if tri[i] == NO_TRIANGLE {
                            tri[i] = t as u32;
                            bary[i] = b.max(glam::Vec3::ZERO).to_array();
                        }
                    }
                }
            }
        }
        let covered: Vec<bool> = tri.iter().map(|&t| t != NO_TRIANGLE).collect();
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
        TexelTable { res, tri, bary, covered }
    }

    /// Share of texels that lie on a chart.
    /// For every texel, the nearest covered texel (itself where covered), by breadth-first
    /// growth over the 8-neighbourhood: filling a texture's off-chart texels from it gives
    /// bilinear filtering and mipmaps chart colours to blend at every chart border.
    pub fn nearest_covered(&self) -> Vec<u32> {
        let (res, n) = (self.res, self.res * self.res);
        let mut near = vec![u32::MAX; n];
        let mut front: Vec<usize> = (0..n).filter(|&i| self.covered[i]).collect();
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

    pub fn coverage(&self) -> f32 {
        self.covered.iter().filter(|&&c| c).count() as f32 / self.covered.len() as f32
    }
}
