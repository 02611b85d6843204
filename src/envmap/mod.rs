//! Environment maps: lat-long HDR images, their I/O, procedural generators and the
//! area-weighted light grid the features are computed from.
//!
//! Convention (world Y-up, right-handed; glTF/OpenXR): an equirectangular map of W×H texels,
//! row 0 at +Y. Texel (row, col) has its centre at polar angle θ = π (row + ½) / H from +Y and
//! azimuth φ = 2π (col + ½) / W − π, and looks along
//! d = (sin θ sin φ, cos θ, −sin θ cos φ): the centre column looks along −Z (forward for an
//! OpenXR camera), three quarters across along +X, the left/right edges along +Z.

pub mod grid;
pub mod io;
pub mod procedural;
pub mod sets;

pub use grid::LightGrid;
pub use io::{DecodeLimits, EnvmapError, LoadReport, MAX_RADIANCE};

use glam::Vec3;
use std::f32::consts::{PI, TAU};

/// A lat-long HDR environment map (linear RGB radiance).
#[derive(Clone, Debug, PartialEq)]
pub struct Envmap {
    pub width: usize,
    pub height: usize,
    /// Row-major, row 0 at +Y.
    pub data: Vec<[f32; 3]>,
}

/// Direction for continuous lat-long coordinates (θ, φ) in radians.
pub fn direction(theta: f32, phi: f32) -> Vec3 {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new(st * sp, ct, -st * cp)
}

/// (θ, φ) of a unit direction; φ in (−π, π].
pub fn angles(d: Vec3) -> (f32, f32) {
    (d.y.clamp(-1.0, 1.0).acos(), d.x.atan2(-d.z))
}

impl Envmap {
    pub fn new(width: usize, height: usize, fill: [f32; 3]) -> Envmap {
        Envmap { width, height, data: vec![fill; width * height] }
    }

    /// Centre direction of texel (row, col).
    pub fn texel_direction(&self, row: usize, col: usize) -> Vec3 {
        let theta = PI * (row as f32 + 0.5) / self.height as f32;
        let phi = TAU * (col as f32 + 0.5) / self.width as f32 - PI;
        direction(theta, phi)
    }

    /// The texel a direction falls in.
    pub fn texel_of(&self, d: Vec3) -> (usize, usize) {
        let (t, p) = angles(d.normalize());
        let row = ((t / PI * self.height as f32) as usize).min(self.height - 1);
        let col = (((p + PI) / TAU * self.width as f32) as usize) % self.width;
        (row, col)
    }

    /// Exact solid angle of a texel in `row`: (2π/W)(cos θ_top − cos θ_bottom).
    pub fn texel_solid_angle(&self, row: usize) -> f32 {
        let t0 = PI * row as f32 / self.height as f32;
        let t1 = PI * (row + 1) as f32 / self.height as f32;
        TAU / self.width as f32 * (t0.cos() - t1.cos())
    }

    /// ∫ E dω per channel (radiant energy density over the sphere).
    pub fn integral(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for r in 0..self.height {
            let w = self.texel_solid_angle(r) as f64;
            for c in 0..self.width {
                let e = self.data[r * self.width + c];
                for k in 0..3 {
                    s[k] += e[k] as f64 * w;
                }
            }
        }
        s
    }

    /// Mean radiance over the sphere (grey): the energy s that features are normalised by.
    pub fn energy(&self) -> f32 {
        let s = self.integral();
        ((s[0] + s[1] + s[2]) / 3.0 / (4.0 * std::f64::consts::PI)) as f32
    }

    pub fn scaled(&self, k: f32) -> Envmap {
        Envmap { data: self.data.iter().map(|e| e.map(|x| x * k)).collect(), ..self.clone() }
    }

    /// Rotate the environment by `deg` about +Y (right-handed, the same rotation as the light
    /// grid's yaw), resampled linearly in φ; rows are kept. A light that was at azimuth φ
    /// ends up at φ − deg (−Z turns towards −X).
    pub fn rotate_yaw(&self, deg: f32) -> Envmap {
        let shift = deg / 360.0 * self.width as f32;
        let mut out = self.clone();
        for r in 0..self.height {
            for c in 0..self.width {
                let src = (c as f32 + shift).rem_euclid(self.width as f32);
                let c0 = src.floor() as usize % self.width;
                let c1 = (c0 + 1) % self.width;
                let f = src - src.floor();
                let a = self.data[r * self.width + c0];
                let b = self.data[r * self.width + c1];
                out.data[r * self.width + c] = std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f);
            }
        }
        out
    }

    /// Content hash (cache key for the light grid).
    pub fn hash64(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64 ^ (self.width as u64) << 32 ^ self.height as u64;
        for b in bytemuck::cast_slice::<[f32; 3], u8>(&self.data) {
            h = (h ^ *b as u64).wrapping_mul(0x100_0000_01b3);
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_convention() {
        let e = Envmap::new(64, 32, [0.0; 3]);
        // Row 0 looks up, the last row down.
        assert!(e.texel_direction(0, 0).y > 0.99);
        assert!(e.texel_direction(31, 5).y < -0.99);
        // Centre of the middle row: -Z; three quarters across: +X; a quarter: -X.
        let (r, c) = (16, 32);
        let d = direction(PI / 2.0, TAU * (c as f32) / 64.0 - PI);
        assert!((d - Vec3::NEG_Z).length() < 1e-5);
        assert_eq!(e.texel_of(Vec3::X), (r, 48));
        assert_eq!(e.texel_of(Vec3::NEG_X), (r, 16));
        assert_eq!(e.texel_of(Vec3::new(0.0, 0.0, -1.0)), (r, 32));
        for (row, col) in [(3, 7), (20, 60), (31, 0)] {
            assert_eq!(e.texel_of(e.texel_direction(row, col)), (row, col));
        }
        let total: f32 = (0..32).map(|r| e.texel_solid_angle(r) * 64.0).sum();
        assert!((total - 4.0 * PI).abs() < 1e-3);
    }

    #[test]
    fn yaw_moves_a_light_in_azimuth() {
        let mut e = Envmap::new(64, 32, [0.0; 3]);
        let (r, c) = e.texel_of(Vec3::NEG_Z);
        e.data[r * 64 + c] = [1.0; 3];
        let rot = e.rotate_yaw(90.0);
        // +90° about +Y takes −Z to −X.
        let (r2, c2) = rot.texel_of(Vec3::NEG_X);
        assert!(rot.data[r2 * 64 + c2][0] > 0.99);
        // The light grid's yaw turns the same way: the path tracer (rotated envmap) and the
        // networks (grid with yaw) see the light in one direction.
        let bright = |g: &crate::envmap::LightGrid| {
            let m = (0..g.radiance.len()).max_by(|&a, &b| g.radiance[a][0].total_cmp(&g.radiance[b][0])).unwrap();
            g.dirs[m]
        };
        for yaw in [37.0f32, 90.0, 200.0] {
            let a = bright(&crate::envmap::LightGrid::from_envmap(&e.rotate_yaw(yaw), 16, 32, 0.0, 1));
            let b = bright(&crate::envmap::LightGrid::from_envmap(&e, 16, 32, yaw, 1));
            assert!(a.dot(b) > 0.98, "yaw {yaw}: {a:?} vs {b:?}");
        }
    }
}
