//! Diffuse (Eq. 8) and normalised Phong specular (Eq. 9) per vertex:
//!
//! d_i = Σ_m E_m ω_m h_im max(n_i·r_m, 0)
//! s_i(α) = (α+1)/(2π) Σ_m E_m ω_m h_im max(r̂_i·r_m, 0)^α,  α ∈ {16, 32, 64}
//!
//! and a 13th value, the view cosine n_i·v_i ([`VIEW_COS`](super::VIEW_COS)).
//!
//! r̂ is the view direction reflected about n. The (α+1)/(2π) factor makes each lobe
//! integrate to 1 over the sphere, so a uniform envmap of radiance 1 gives d = π and s ≈ 1
//! where the lobe clears the horizon. Directions below the vertex's horizon (n·r ≤ 0) are
//! excluded from both sums. A 16×32 grid has cells ~11° wide, too coarse for the α = 64 lobe
//! (~7° wide): with `spec_sub = k` each cell near the lobe is sampled at k×k sub-directions
//! of equal solid angle; the error of each choice is measured in `relit bench`.

use super::visibility::{VisDirections, Visibility};
use super::{PLANES, SHININESS, VIEW_COS};
use crate::envmap::LightGrid;
use crate::subject::mesh::Posed;
use glam::Vec3A;
use rayon::prelude::*;

/// Cosine below which a cell cannot reach any lobe noticeably: the α = 16 lobe carries
/// < 0.1 % of its mass beyond 48°, plus the half-diagonal of a cell (≤ 12° for 16×32).
const LOBE_REACH_DEG: f32 = 48.0;

/// Per-grid data laid out for the shading loop (built once per envmap × grid).
#[derive(Clone, Debug)]
pub struct ShadingGrid {
    pub dirs: Vec<Vec3A>,
    /// E_m ω_m per channel.
    pub weight: Vec<[f32; 3]>,
    pub ns: usize,
    pub sub_dirs: Vec<Vec3A>,
    /// cos of the angle beyond which a cell is skipped for specular sub-sampling.
    pub reach_cos: f32,
}

impl ShadingGrid {
    pub fn new(grid: &LightGrid) -> ShadingGrid {
        let weight = grid.radiance.iter().zip(&grid.solid_angle).map(|(e, w)| e.map(|c| c * w)).collect();
        let cell_deg = 180.0 / grid.rows as f32;
        let reach = (LOBE_REACH_DEG + cell_deg * std::f32::consts::FRAC_1_SQRT_2 * 1.5).min(180.0);
        ShadingGrid {
            dirs: grid.dirs.clone(),
            weight,
            ns: grid.ns,
            sub_dirs: grid.sub_dirs.clone(),
            reach_cos: reach.to_radians().cos(),
        }
    }
}

#[inline(always)]
fn lobes(c: f32) -> [f32; 3] {
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let c16 = c8 * c8;
    let c32 = c16 * c16;
    [c16, c32, c32 * c32]
}

/// Shade every vertex for a viewer at `eye`. `vis = None` means visibility off (h = 1).
pub fn shade(
    posed: &Posed,
    grid: &ShadingGrid,
    vis: Option<(&Visibility, &VisDirections)>,
    eye: Vec3A,
    out: &mut Vec<[f32; PLANES]>,
) {
    let n = posed.positions.len();
    out.resize(n, [0.0; PLANES]);
    let norm = SHININESS.map(|a| (a + 1.0) / std::f32::consts::TAU);
    let ns2 = grid.ns * grid.ns;
    let sub_w = 1.0 / ns2 as f32;
    out.par_chunks_mut(128).enumerate().for_each(|(chunk, o)| {
        for (k, f) in o.iter_mut().enumerate() {
            let i = chunk * 128 + k;
            let p = posed.positions[i];
            let nrm = posed.normals[i];
            let v = (eye - p).normalize_or(nrm);
            let refl = nrm * (2.0 * nrm.dot(v)) - v;
            let mut d = [0.0f32; 3];
            let mut s = [[0.0f32; 3]; 3];
            for (m, dir) in grid.dirs.iter().enumerate() {
                let cn = nrm.dot(*dir);
                let h = match vis {
                    None => true,
                    Some((vb, vd)) => vb.get(i, vd.of_cell[m] as usize),
                };
                if !h {
                    continue;
                }
                let w = grid.weight[m];
                if cn > 0.0 {
                    for c in 0..3 {
                        d[c] += w[c] * cn;
                    }
                }
                if grid.ns == 1 {
                    let cr = refl.dot(*dir);
                    if cn > 0.0 && cr > 0.0 {
                        let l = lobes(cr);
                        for a in 0..3 {
                            for c in 0..3 {
                                s[a][c] += w[c] * l[a];
                            }
                        }
                    }
                } else if refl.dot(*dir) > grid.reach_cos {
                    let subs = &grid.sub_dirs[m * ns2..(m + 1) * ns2];
                    let mut acc = [0.0f32; 3];
                    for sd in subs {
                        let cr = refl.dot(*sd);
                        if cr > 0.0 && nrm.dot(*sd) > 0.0 {
                            let l = lobes(cr);
                            for a in 0..3 {
                                acc[a] += l[a];
                            }
                        }
                    }
                    for a in 0..3 {
                        for c in 0..3 {
                            s[a][c] += w[c] * acc[a] * sub_w;
                        }
                    }
                }
            }
            f[..3].copy_from_slice(&d);
            for a in 0..3 {
                for c in 0..3 {
                    f[3 + 3 * a + c] = s[a][c] * norm[a];
                }
            }
            f[VIEW_COS] = nrm.dot(v);
        }
    });
}
