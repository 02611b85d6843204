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
//! `relit bench`. r_m, in the diffuse sum and at k = 1, is the cell's energy centroid too
//! (the direction its visibility bit is traced along).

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
    /// Where each cell's light comes from: its energy centroid ([`LightGrid::centroids`];
    /// the cell's centre where it holds no light). The diffuse sum, the horizon test and, at
    /// `spec_sub = 1`, the lobes take the cell's light from here, as the visibility bits do
    /// ([`VisDirections`]): a sun up to 8° from its 16×32 cell's centre no longer lights a
    /// grazing face from the centre.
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
            dirs: if grid.centroids.len() == grid.dirs.len() { grid.centroids.clone() } else { grid.dirs.clone() },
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

/// Add cell `m`'s diffuse and specular terms for a vertex of normal `nrm` whose reflected
/// view is `refl` (the cell is visible from it).
#[inline(always)]
fn add_cell(grid: &ShadingGrid, m: usize, nrm: Vec3A, refl: Vec3A, d: &mut [f32; 3], s: &mut [[f32; 3]; 3]) {
    let ns2 = grid.ns * grid.ns;
    let dir = grid.dirs[m];
    let cn = nrm.dot(dir);
    let w = grid.weight[m];
    if cn > 0.0 {
        for c in 0..3 {
            d[c] += w[c] * cn;
        }
    }
    if grid.ns == 1 {
        let cr = refl.dot(dir);
        if cn > 0.0 && cr > 0.0 {
            let l = lobes(cr);
            for a in 0..3 {
                for c in 0..3 {
                    s[a][c] += w[c] * l[a];
                }
            }
        }
    } else if refl.dot(dir) > grid.reach_cos {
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
    let cells = grid.dirs.len();
    let words = cells.div_ceil(64);
    // The last word's bits that are cells (a grid need not fill it).
    let last = if cells.is_multiple_of(64) { u64::MAX } else { (1u64 << (cells % 64)) - 1 };
    // Where every cell is its own visibility direction the vertex's bits are its cell mask.
    let direct = vis.is_some_and(|(vb, vd)| {
        vb.words == words && vd.of_cell.len() == cells && vd.of_cell.iter().enumerate().all(|(m, &c)| c as usize == m)
    });
    out.par_chunks_mut(128).enumerate().for_each(|(chunk, o)| {
        // The cells each vertex sees (h = 1), one bit per cell: the sums below run over the
        // set bits only, in ascending order, so they add the same terms in the same order as
        // a pass over every cell that skips the hidden ones.
        let mut mask = vec![0u64; words];
        for (k, f) in o.iter_mut().enumerate() {
            let i = chunk * 128 + k;
            match vis {
                None => {
                    mask.fill(u64::MAX);
                    mask[words - 1] = last;
                }
                Some((vb, _)) if direct => {
                    mask.copy_from_slice(&vb.bits[i * words..(i + 1) * words]);
                    mask[words - 1] &= last;
                }
                Some((vb, vd)) => {
                    mask.fill(0);
                    for (m, &c) in vd.of_cell.iter().enumerate() {
                        mask[m / 64] |= (vb.get(i, c as usize) as u64) << (m % 64);
                    }
                }
            }
            let p = posed.positions[i];
            let nrm = posed.normals[i];
            let v = (eye - p).normalize_or(nrm);
            let refl = nrm * (2.0 * nrm.dot(v)) - v;
            let mut d = [0.0f32; 3];
            let mut s = [[0.0f32; 3]; 3];
            for (wi, &word) in mask.iter().enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let m = wi * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    add_cell(grid, m, nrm, refl, &mut d, &mut s);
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

    /// A sun off its cell's centre lights a vertex with its own cosine: a face that turns
    /// from the sun by 87° gets cos 87° of its light, also where its normal faces away from
    /// the cell's centre, and a face away from the sun is dark, at k = 1 and k = 2 alike.
    #[test]
    fn the_diffuse_sum_takes_a_cells_light_from_where_it_is() {
        let mut env = Envmap::new(256, 128, [0.0; 3]);
        env.data[37 * 256 + 201] = [500.0; 3];
        let sun = Vec3A::from(env.texel_direction(37, 201));
        for ns in [1, 2] {
            let g = LightGrid::from_envmap(&env, 16, 32, 0.0, ns);
            let grid = ShadingGrid::new(&g);
            let m = g.cell_of(sun.into());
            assert!(g.dirs[m].angle_between(sun).to_degrees() > 2.0, "the sun is off its cell's centre");
            let e = grid.weight[m][0];
            // Unit normals at 87° from the sun: one in the plane of the sun and the cell's
            // centre, on the far side from the centre, and one across that plane.
            let side = (g.dirs[m] - sun * sun.dot(g.dirs[m])).normalize();
            let (c, s) = (87f32.to_radians().cos(), 87f32.to_radians().sin());
            let away = (sun * c - side * s).normalize();
            let across = (sun * c + sun.cross(side) * s).normalize();
            assert!(away.dot(g.dirs[m]) < 0.0, "this face turns from the cell's centre");
            let posed = Posed { positions: vec![Vec3A::ZERO; 3], normals: vec![away, across, -sun] };
            let mut out = Vec::new();
            shade(&posed, &grid, None, Vec3A::new(0.0, 0.0, 1.0), &mut out);
            let want = e * c;
            for (i, name) in [(0, "away from the centre"), (1, "across")] {
                let rel = (out[i][0] - want).abs() / want;
                assert!(rel < 1e-3, "spec_sub {ns}, {name}: diffuse {} against {want}", out[i][0]);
            }
            assert_eq!(out[2][0], 0.0, "spec_sub {ns}: the face away from the sun is dark");
        }
    }

    /// The sums over a vertex's visible cells, taken from its visibility bits a word at a
    /// time, are the sums over every cell that skip the hidden ones, to the bit: on random
    /// bits, with each cell its own direction and with cells sharing directions (grid/2),
    /// with and without specular sub-cells, with visibility off, and on a grid whose cell
    /// count is not a multiple of 64 (whose last word has padding bits set).
    #[test]
    fn visible_cells_by_their_bits_add_what_every_cell_adds() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let env = procedural::from_name("studio").unwrap();
        let n = 300;
        let mut unit = || {
            let mut c = || (next() % 2001) as f32 / 1000.0 - 1.0;
            Vec3A::new(c(), c(), c()).normalize_or(Vec3A::Z)
        };
        let posed =
            Posed { positions: (0..n).map(|_| unit() * 0.05).collect(), normals: (0..n).map(|_| unit()).collect() };
        let eye = Vec3A::new(0.1, 0.2, 0.6);
        for (rows, cols, factor, ns) in [(16, 32, 1, 1), (16, 32, 1, 2), (16, 32, 2, 2), (10, 20, 1, 2), (10, 20, 2, 1)]
        {
            let g = LightGrid::from_envmap(&env, rows, cols, 0.3, ns);
            let grid = ShadingGrid::new(&g);
            let dirs = VisDirections::new(&g, factor);
            let words = dirs.dirs.len().div_ceil(64);
            let random = Visibility { words, bits: (0..n * words).map(|_| next() & next()).collect(), rays: 0 };
            let mut all = Visibility::default();
            all.all_visible(n, dirs.dirs.len());
            for vis in [Some(&random), Some(&all), None] {
                let mut got = Vec::new();
                shade(&posed, &grid, vis.map(|v| (v, &dirs)), eye, &mut got);
                let norm = SHININESS.map(|a| (a + 1.0) / std::f32::consts::TAU);
                for (i, f) in got.iter().enumerate() {
                    let (nrm, v) = (posed.normals[i], (eye - posed.positions[i]).normalize_or(posed.normals[i]));
                    let refl = nrm * (2.0 * nrm.dot(v)) - v;
                    let (mut d, mut s) = ([0.0f32; 3], [[0.0f32; 3]; 3]);
                    for m in 0..grid.dirs.len() {
                        if vis.is_none_or(|vb| vb.get(i, dirs.of_cell[m] as usize)) {
                            add_cell(&grid, m, nrm, refl, &mut d, &mut s);
                        }
                    }
                    let mut want = [0.0f32; PLANES];
                    want[..3].copy_from_slice(&d);
                    for a in 0..3 {
                        for c in 0..3 {
                            want[3 + 3 * a + c] = s[a][c] * norm[a];
                        }
                    }
                    want[VIEW_COS] = nrm.dot(v);
                    assert_eq!(
                        f.map(f32::to_bits),
                        want.map(f32::to_bits),
                        "{rows}×{cols}, grid/{factor}, {ns}×{ns}, vertex {i}"
                    );
                }
            }
        }
    }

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
