//! The H×W light grid (16×32 for the paper): each cell a directional light with radiance E_m
//! and exact solid angle ω_m = (2π/W)(cos θ_top − cos θ_bottom), Σ ω_m = 4π, obtained by
//! area-weighted (solid-angle) box filtering of the source texels, never point sampling.

use super::{direction, Envmap};
use glam::{Quat, Vec3, Vec3A};
use std::f32::consts::{PI, TAU};

#[derive(Clone, Debug, PartialEq)]
pub struct LightGrid {
    pub rows: usize,
    pub cols: usize,
    /// Rotation of the environment about +Y, radians (lights move with it).
    pub yaw: f32,
    /// Cell-centre directions (rotated by yaw).
    pub dirs: Vec<Vec3A>,
    /// Each cell's radiance-weighted mean direction over its source texels (rotated by yaw),
    /// the cell centre where it has no energy or no texel centre: where a cell's light
    /// comes from. A sun is a point inside its cell, up to half a cell (5.6° at 16×32) from
    /// the centre along each axis; the teacher's directional lights sit here
    /// ([`crate::nn::teacher::grid_lights`]).
    pub centroids: Vec<Vec3A>,
    /// Each cell split [`PARTS_SIDE`]² ways (the same grid at that many times the rows and
    /// columns, whose cells nest in these): the parts' energy centroids and irradiances
    /// E ω, `part_dirs[m * PARTS + k]`, summing to the cell's E_m ω_m. Where a light's
    /// direction matters within a cell (a narrow lobe, a cell across a texel's horizon), the
    /// teacher's physics base sums these ([`crate::nn::inputs::Light::reflect`]). Empty on
    /// a grid built without them ([`LightGrid::from_envmap_without_parts`]).
    pub part_dirs: Vec<Vec3A>,
    pub part_irradiance: Vec<[f32; 3]>,
    pub solid_angle: Vec<f32>,
    pub radiance: Vec<[f32; 3]>,
    /// Sub-sampling of each cell for the narrow specular lobes of the student's features
    /// ([`crate::features::shading`]): the same grid at ns times the rows and columns, whose
    /// cells nest in these. `sub_dirs[m * ns² + k]` is sub-cell k's energy centroid, and
    /// `sub_share[m * ns² + k]` its share of the cell's grey irradiance (its share of the
    /// cell's solid angle where the cell is black): a softbox that fills part of a cell
    /// lights the lobes from where it is. Empty at ns = 1.
    pub ns: usize,
    pub sub_dirs: Vec<Vec3A>,
    pub sub_share: Vec<f32>,
}

/// Length of the overlap of intervals [a0, a1] and [b0, b1].
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Per cell, the grey-radiance × solid-angle weighted mean direction of the source texels
/// whose centres fall in it, rotated by `rot`; `centre[m]` where the weights sum to zero.
fn centroids(env: &Envmap, rows: usize, cols: usize, rot: Quat, centre: &[Vec3A]) -> Vec<Vec3A> {
    let (sw, sh) = (env.width, env.height);
    let mut acc = vec![glam::DVec3::ZERO; rows * cols];
    let col_sin_cos: Vec<(f64, f64)> = (0..sw)
        .map(|c| (std::f64::consts::TAU * (c as f64 + 0.5) / sw as f64 - std::f64::consts::PI).sin_cos())
        .collect();
    for r in 0..sh {
        let theta = PI as f64 * (r as f64 + 0.5) / sh as f64;
        // Solid angle of a texel in this row, up to the constant 2π/W.
        let w_row = (PI as f64 * r as f64 / sh as f64).cos() - (PI as f64 * (r + 1) as f64 / sh as f64).cos();
        let i = ((2 * r + 1) * rows / (2 * sh)).min(rows - 1);
        let (st, ct) = theta.sin_cos();
        for c in 0..sw {
            let e = env.data[r * sw + c];
            let grey = (e[0] as f64 + e[1] as f64 + e[2] as f64) / 3.0;
            if grey.is_nan() || grey <= 0.0 {
                continue;
            }
            let (sp, cp) = col_sin_cos[c];
            let m = ((2 * c + 1) * cols / (2 * sw)).min(cols - 1);
            acc[i * cols + m] += glam::DVec3::new(st * sp, ct, -st * cp) * (grey * w_row);
        }
    }
    acc.iter()
        .zip(centre)
        .map(|(a, &c)| if a.length() > 0.0 { (rot * a.normalize().as_vec3()).into() } else { c })
        .collect()
}

/// Parts per side of a cell ([`LightGrid::part_dirs`]): at 16×32, parts 2.8° wide.
pub const PARTS_SIDE: usize = 4;
/// Parts per cell.
pub const PARTS: usize = PARTS_SIDE * PARTS_SIDE;

impl LightGrid {
    /// Area-weighted downsampling of `env` to rows × cols, rotated by `yaw_deg` about +Y,
    /// with ns × ns specular sub-samples per cell and each cell's [`PARTS`].
    pub fn from_envmap(env: &Envmap, rows: usize, cols: usize, yaw_deg: f32, ns: usize) -> LightGrid {
        let mut g = LightGrid::from_envmap_without_parts(env, rows, cols, yaw_deg, ns);
        let fine = LightGrid::downsample(env, rows * PARTS_SIDE, cols * PARTS_SIDE, yaw_deg);
        g.part_dirs = Vec::with_capacity(rows * cols * PARTS);
        g.part_irradiance = Vec::with_capacity(rows * cols * PARTS);
        let fc = cols * PARTS_SIDE;
        for i in 0..rows {
            for m in 0..cols {
                for a in 0..PARTS_SIDE {
                    for b in 0..PARTS_SIDE {
                        let f = (i * PARTS_SIDE + a) * fc + m * PARTS_SIDE + b;
                        g.part_dirs.push(fine.centroids[f]);
                        g.part_irradiance.push(fine.radiance[f].map(|r| r * fine.solid_angle[f]));
                    }
                }
            }
        }
        g
    }

    /// [`LightGrid::from_envmap`] without the parts (`part_dirs` empty), for the student's
    /// frame path, which never reads them: a session's envmap or yaw change builds only this
    /// grid. The teacher needs the parts ([`crate::nn::teacher::grid_lights`]).
    pub fn from_envmap_without_parts(env: &Envmap, rows: usize, cols: usize, yaw_deg: f32, ns: usize) -> LightGrid {
        let mut g = LightGrid::downsample(env, rows, cols, yaw_deg);
        let ns = ns.max(1);
        g.ns = ns;
        if ns > 1 {
            let fine = LightGrid::downsample(env, rows * ns, cols * ns, yaw_deg);
            let fc = cols * ns;
            let grey = |e: [f32; 3], w: f32| (e[0] as f64 + e[1] as f64 + e[2] as f64) * w as f64;
            for i in 0..rows {
                for m in 0..cols {
                    let subs = (0..ns).flat_map(|a| (0..ns).map(move |b| (i * ns + a) * fc + m * ns + b));
                    let total: f64 = subs.clone().map(|f| grey(fine.radiance[f], fine.solid_angle[f])).sum();
                    let omega: f64 = subs.clone().map(|f| fine.solid_angle[f] as f64).sum();
                    for f in subs {
                        g.sub_dirs.push(fine.centroids[f]);
                        g.sub_share.push(if total > 0.0 {
                            (grey(fine.radiance[f], fine.solid_angle[f]) / total) as f32
                        } else {
                            (fine.solid_angle[f] as f64 / omega) as f32
                        });
                    }
                }
            }
        }
        g
    }

    /// The area-weighted rows × cols grid, its centroids, and no sub-cells or parts.
    fn downsample(env: &Envmap, rows: usize, cols: usize, yaw_deg: f32) -> LightGrid {
        let (sw, sh) = (env.width, env.height);
        // Horizontal pass: mean over each target column's φ range, per source row.
        let mut tmp = vec![[0.0f64; 3]; sh * cols];
        for m in 0..cols {
            let (b0, b1) = (m as f64 / cols as f64, (m + 1) as f64 / cols as f64);
            let c0 = (b0 * sw as f64).floor() as usize;
            let c1 = ((b1 * sw as f64).ceil() as usize).min(sw);
            for r in 0..sh {
                let mut acc = [0.0f64; 3];
                for c in c0..c1 {
                    let w = overlap(c as f64 / sw as f64, (c + 1) as f64 / sw as f64, b0, b1);
                    let e = env.data[r * sw + c];
                    for k in 0..3 {
                        acc[k] += w * e[k] as f64;
                    }
                }
                tmp[r * cols + m] = acc.map(|a| a / (b1 - b0));
            }
        }
        // Vertical pass: weight source rows by their overlap in cos θ (solid angle).
        let ct = |t: f64| (std::f64::consts::PI * t).cos();
        let mut radiance = vec![[0.0f32; 3]; rows * cols];
        let mut solid_angle = vec![0.0f32; rows * cols];
        let mut dirs = vec![Vec3A::ZERO; rows * cols];
        let rot = Quat::from_rotation_y(yaw_deg.to_radians());
        for i in 0..rows {
            let (b0, b1) = (i as f64 / rows as f64, (i + 1) as f64 / rows as f64);
            let r0 = (b0 * sh as f64).floor() as usize;
            let r1 = ((b1 * sh as f64).ceil() as usize).min(sh);
            let omega_cos = ct(b0) - ct(b1);
            for m in 0..cols {
                let mut acc = [0.0f64; 3];
                for r in r0..r1 {
                    let (a0, a1) = (r as f64 / sh as f64, (r + 1) as f64 / sh as f64);
                    let lo = a0.max(b0);
                    let hi = a1.min(b1);
                    if hi <= lo {
                        continue;
                    }
                    let w = ct(lo) - ct(hi);
                    let e = tmp[r * cols + m];
                    for k in 0..3 {
                        acc[k] += w * e[k];
                    }
                }
                let idx = i * cols + m;
                radiance[idx] = acc.map(|a| (a / omega_cos) as f32);
                solid_angle[idx] = (TAU as f64 / cols as f64 * omega_cos) as f32;
                let theta = PI * (i as f32 + 0.5) / rows as f32;
                let phi = TAU * (m as f32 + 0.5) / cols as f32 - PI;
                dirs[idx] = (rot * direction(theta, phi)).into();
            }
        }
        let centroids = centroids(env, rows, cols, rot, &dirs);
        LightGrid {
            rows,
            cols,
            yaw: yaw_deg.to_radians(),
            dirs,
            centroids,
            part_dirs: Vec::new(),
            part_irradiance: Vec::new(),
            solid_angle,
            radiance,
            ns: 1,
            sub_dirs: Vec::new(),
            sub_share: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.dirs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }

    /// ∫ E dω per channel.
    pub fn integral(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for (e, w) in self.radiance.iter().zip(&self.solid_angle) {
            for k in 0..3 {
                s[k] += (e[k] * w) as f64;
            }
        }
        s
    }

    /// Mean grey radiance over the sphere: the energy s the networks normalise by
    /// (docs/architecture.md, "Conventions").
    pub fn energy(&self) -> f32 {
        let s = self.integral();
        ((s[0] + s[1] + s[2]) / 3.0 / (4.0 * std::f64::consts::PI)) as f32
    }

    /// Cell of a (world) direction.
    pub fn cell_of(&self, d: Vec3) -> usize {
        let local = Quat::from_rotation_y(-self.yaw) * d;
        let (t, p) = super::angles(local.normalize());
        let row = ((t / PI * self.rows as f32) as usize).min(self.rows - 1);
        let col = (((p + PI) / TAU * self.cols as f32) as usize) % self.cols;
        row * self.cols + col
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_angles_sum_to_4pi_and_energy_is_kept() {
        let env = super::super::procedural::random(5, 256);
        for (r, c) in [(16, 32), (8, 16), (5, 7), (4, 8)] {
            let g = LightGrid::from_envmap(&env, r, c, 0.0, 1);
            let total: f32 = g.solid_angle.iter().sum();
            assert!((total - 4.0 * PI).abs() < 1e-4, "{total}");
            let a = env.integral();
            let b = g.integral();
            for k in 0..3 {
                assert!(((a[k] - b[k]) / a[k]).abs() < 0.005, "{r}x{c} channel {k}: {} vs {}", a[k], b[k]);
            }
        }
    }

    #[test]
    fn uniform_stays_uniform() {
        let env = Envmap::new(100, 50, [2.0, 1.0, 0.5]);
        let g = LightGrid::from_envmap(&env, 16, 32, 0.0, 1);
        for e in &g.radiance {
            assert!((e[0] - 2.0).abs() < 1e-4 && (e[2] - 0.5).abs() < 1e-4);
        }
        assert!((g.energy() - 3.5 / 3.0).abs() < 1e-4);
    }

    #[test]
    fn a_cell_light_sits_at_its_energy_centroid() {
        // One bright texel (a sun) off its cell's centre, on a dim uniform sky.
        let mut env = Envmap::new(256, 128, [0.01; 3]);
        let (row, col) = (37, 201);
        env.data[row * 256 + col] = [500.0; 3];
        let sun = env.texel_direction(row, col);
        for yaw in [0.0f32, 73.0] {
            let g = LightGrid::from_envmap(&env, 16, 32, yaw, 1);
            let rot = Quat::from_rotation_y(yaw.to_radians());
            let m = g.cell_of(rot * sun);
            let off_centre = Vec3::from(g.dirs[m]).angle_between(rot * sun).to_degrees();
            let at = Vec3::from(g.centroids[m]).angle_between(rot * sun).to_degrees();
            assert!(off_centre > 2.0, "the sun is {off_centre}° from its cell's centre");
            assert!(at < 0.05, "yaw {yaw}: the sun's cell light is {at}° from the sun");
            // The other cells hold the uniform sky: their centroids stay within their cells.
            for k in (0..g.len()).filter(|&k| k != m) {
                assert_eq!(g.cell_of(g.centroids[k].into()), k, "cell {k}");
                assert!(Vec3::from(g.centroids[k]).is_normalized());
            }
        }
        // A black envmap keeps the cell centres.
        let g = LightGrid::from_envmap(&Envmap::new(64, 32, [0.0; 3]), 16, 32, 0.0, 1);
        assert_eq!(g.centroids, g.dirs);
    }

    #[test]
    fn a_cells_parts_nest_in_it_and_sum_to_it() {
        let mut env = super::super::procedural::random(3, 512);
        let (row, col) = (70, 301);
        env.data[row * 512 + col] = [900.0; 3];
        let sun = env.texel_direction(row, col);
        for yaw in [0.0f32, 40.0] {
            let g = LightGrid::from_envmap(&env, 16, 32, yaw, 1);
            assert_eq!(g.part_dirs.len(), g.len() * PARTS);
            for m in 0..g.len() {
                let e = g.radiance[m].map(|r| r * g.solid_angle[m]);
                let mut sum = [0.0f32; 3];
                for k in 0..PARTS {
                    assert_eq!(g.cell_of(g.part_dirs[m * PARTS + k].into()), m, "cell {m} part {k}");
                    for c in 0..3 {
                        sum[c] += g.part_irradiance[m * PARTS + k][c];
                    }
                }
                for c in 0..3 {
                    assert!((sum[c] - e[c]).abs() <= 1e-4 * e[c], "cell {m}: parts {sum:?} against {e:?}");
                }
            }
            // The sun's energy sits in one part, at the sun.
            let rot = Quat::from_rotation_y(yaw.to_radians());
            let m = g.cell_of(rot * sun);
            let k = (0..PARTS)
                .max_by(|&a, &b| g.part_irradiance[m * PARTS + a][1].total_cmp(&g.part_irradiance[m * PARTS + b][1]))
                .unwrap();
            let at = Vec3::from(g.part_dirs[m * PARTS + k]).angle_between(rot * sun).to_degrees();
            assert!(at < 0.05, "yaw {yaw}: the sun's part is {at}° from the sun");
        }
    }

    #[test]
    fn subsamples_cover_their_cell_and_share_its_light() {
        let env = Envmap::new(64, 32, [1.0; 3]);
        let g = LightGrid::from_envmap(&env, 16, 32, 30.0, 3);
        assert_eq!(g.sub_dirs.len(), 16 * 32 * 9);
        assert_eq!(g.sub_share.len(), 16 * 32 * 9);
        for m in (0..g.len()).step_by(37) {
            let sum: f32 = g.sub_share[m * 9..(m + 1) * 9].iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "cell {m}: shares sum to {sum}");
            for k in 0..9 {
                assert_eq!(g.cell_of(g.sub_dirs[m * 9 + k].into()), m);
            }
        }
        // A sun off its cell's centre: its sub-cell holds nearly all the cell's light, and
        // that sub-cell's direction is the sun's.
        let mut env = Envmap::new(512, 256, [0.01; 3]);
        let (row, col) = (75, 403);
        env.data[row * 512 + col] = [800.0; 3];
        let sun = Vec3A::from(env.texel_direction(row, col));
        let g = LightGrid::from_envmap_without_parts(&env, 16, 32, 0.0, 2);
        let m = g.cell_of(sun.into());
        let k = (0..4).max_by(|&a, &b| g.sub_share[m * 4 + a].total_cmp(&g.sub_share[m * 4 + b])).unwrap();
        assert!(g.sub_share[m * 4 + k] > 0.95, "{:?}", &g.sub_share[m * 4..m * 4 + 4]);
        assert!(g.sub_dirs[m * 4 + k].angle_between(sun).to_degrees() < 0.1);
        // Without sub-sampling there are no sub-cells.
        let g = LightGrid::from_envmap_without_parts(&env, 16, 32, 0.0, 1);
        assert!(g.sub_dirs.is_empty() && g.sub_share.is_empty());
    }
}
