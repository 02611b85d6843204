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
//! (~7° wide): with `spec_sub = k` each cell near the lobe is sampled at its k×k sub-cells
//! (the grid at k times the rows and columns), each at its energy centroid and weighted by
//! its share of the cell's light, so a bright source that fills part of a cell (a softbox, a
//! sun) reaches the lobes from where it is; the error of each choice is measured in
//! `relit bench`.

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
    /// Each sub-direction's share of its cell's light ([`LightGrid::sub_share`]).
    pub sub_share: Vec<f32>,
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
            sub_share: grid.sub_share.clone(),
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
                    let shares = &grid.sub_share[m * ns2..(m + 1) * ns2];
                    let mut acc = [0.0f32; 3];
                    for (sd, &share) in subs.iter().zip(shares) {
                        let cr = refl.dot(*sd);
                        if cr > 0.0 && nrm.dot(*sd) > 0.0 {
                            let l = lobes(cr);
                            for a in 0..3 {
                                acc[a] += l[a] * share;
                            }
                        }
                    }
                    for a in 0..3 {
                        for c in 0..3 {
                            s[a][c] += w[c] * acc[a];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envmap::{procedural, Envmap};

    /// s(α) of one vertex at the origin summed over every envmap texel: the value the grid's
    /// sums approximate.
    fn envmap_lobe(env: &Envmap, n: Vec3A, refl: Vec3A, alpha: f32) -> f64 {
        let mut s = 0.0f64;
        for r in 0..env.height {
            let dw = env.texel_solid_angle(r) as f64;
            for c in 0..env.width {
                let wi = Vec3A::from(env.texel_direction(r, c));
                let cr = refl.dot(wi);
                if cr > 0.0 && n.dot(wi) > 0.0 {
                    s += (cr as f64).powf(alpha as f64) * env.data[r * env.width + c][1] as f64 * dw;
                }
            }
        }
        s * (alpha as f64 + 1.0) / std::f64::consts::TAU
    }

    /// The α = 64 lobe (~7° wide) under a 6° sun and a studio's softboxes, at views whose
    /// reflection is near the brightest texel: sub-cells weighted by their share of the
    /// cell's light match the envmap to a few per cent, where the same sub-cells lit evenly
    /// (the cell's light spread over its solid angle, as before) miss by tens of per cent.
    #[test]
    fn sub_cells_light_a_narrow_lobe_from_where_the_light_is() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 1_000_000) as f32 / 1e6 - 0.5
        };
        for (name, env) in
            [("sky", procedural::sky(40.0, 30.0, 6.0, 300.0, 0.3, 512)), ("studio", procedural::studio(3, 20.0, 512))]
        {
            let ns = 2;
            let g = LightGrid::from_envmap_without_parts(&env, 16, 32, 0.0, ns);
            let shares = ShadingGrid::new(&g);
            // The even split: each sub-cell at its centre, with its share of the solid angle.
            let fine = LightGrid::from_envmap_without_parts(&env, 16 * ns, 32 * ns, 0.0, 1);
            let mut even = shares.clone();
            even.sub_dirs.clear();
            even.sub_share.clear();
            for i in 0..16 {
                for m in 0..32 {
                    let subs: Vec<usize> =
                        (0..ns).flat_map(|a| (0..ns).map(move |b| (i * ns + a) * 32 * ns + m * ns + b)).collect();
                    let omega: f32 = subs.iter().map(|&f| fine.solid_angle[f]).sum();
                    for f in subs {
                        even.sub_dirs.push(fine.dirs[f]);
                        even.sub_share.push(fine.solid_angle[f] / omega);
                    }
                }
            }
            let brightest = (0..env.data.len()).max_by(|&a, &b| env.data[a][1].total_cmp(&env.data[b][1])).unwrap();
            let src = Vec3A::from(env.texel_direction(brightest / env.width, brightest % env.width));
            let (mut t2, mut e_share, mut e_even) = (0.0f64, 0.0f64, 0.0f64);
            let mut k = 0;
            while k < 100 {
                let v = Vec3A::new(rnd(), rnd(), rnd()).normalize_or_zero();
                let n = ((v + src).normalize_or_zero() + Vec3A::new(rnd(), rnd(), rnd()) * 0.15).normalize_or_zero();
                if n.dot(v) < 0.2 || n.dot(src) < 0.2 {
                    continue;
                }
                k += 1;
                let refl = n * (2.0 * n.dot(v)) - v;
                let truth = envmap_lobe(&env, n, refl, SHININESS[2]);
                let posed = Posed { positions: vec![Vec3A::ZERO], normals: vec![n] };
                let mut out = Vec::new();
                let mut s64 = |grid: &ShadingGrid| {
                    shade(&posed, grid, None, v * 3.0, &mut out);
                    out[0][3 + 6 + 1] as f64
                };
                let (a, b) = (s64(&shares), s64(&even));
                t2 += truth * truth;
                e_share += (a - truth).powi(2);
                e_even += (b - truth).powi(2);
            }
            let (share, even) = ((e_share / t2).sqrt(), (e_even / t2).sqrt());
            eprintln!("{name}: relative RMS error of s(64), shares {share:.3}, even {even:.3}");
            // Measured: shares 0.022 / 0.015, even 0.051 / 0.067 (sky / studio).
            assert!(share < 0.1 && share < 0.5 * even, "{name}: shares {share:.3}, even {even:.3}");
        }
    }
}
