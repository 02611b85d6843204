//! Skin material: albedo map, roughness map and translucency parameters, in UV space.

use glam::{Vec2, Vec3, Vec3A};

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub res: usize,
    /// Linear diffuse albedo, row-major, row 0 at v = 0.
    pub albedo: Vec<[f32; 3]>,
    /// GGX roughness (perceptual), same layout.
    pub roughness: Vec<f32>,
    /// Colour that light takes on after scattering through thin parts (backlit fingers).
    pub subsurface_color: [f32; 3],
    /// Mean free path in metres for the translucency term.
    pub mean_free_path: f32,
    /// Specular reflectance at normal incidence (skin ≈ 0.028).
    pub f0: f32,
}

/// The default cap on the specular BRDF · cos θ: 8/π per steradian. GGX at skin's roughness
/// peaks near 0.15 at normal incidence, far below it; only the Fresnel-boosted peaks of
/// grazing views at silhouettes, up to ~90, reach it. Those lobes are far narrower than a
/// pixel's jitter, so at 64 spp one sample in thousands lands on one and makes a firefly
/// hundreds of times brighter than its neighbours (`tests/reference.rs` shows one). The cap
/// is a fixed change of the BRDF, not of the estimator: each light's term depends on that
/// light alone, so rendering stays exactly linear in the lights and equivariant in their
/// scale. What it removes is the rim sparkle of grazing highlights.
pub const SPECULAR_CAP: f32 = 8.0;

/// Base colours (linear): dorsal skin, palmar skin, nail plate.
const DORSAL: Vec3 = Vec3::new(0.56, 0.36, 0.28);
const PALMAR: Vec3 = Vec3::new(0.64, 0.40, 0.34);
const NAIL: Vec3 = Vec3::new(0.78, 0.62, 0.60);

impl Material {
    /// A uniform skin material (used for imported subjects without textures).
    pub fn uniform() -> Material {
        Material {
            res: 1,
            albedo: vec![DORSAL.to_array()],
            roughness: vec![0.45],
            subsurface_color: [0.9, 0.32, 0.22],
            mean_free_path: 0.004,
            f0: 0.028,
        }
    }

    /// Generate from a description of each UV point: (part, nail mask, fine displacement,
    /// sin of the angle around the part: +1 dorsal, −1 palmar), or None off the charts.
    pub fn generate(res: usize, f: impl Fn(Vec2) -> Option<(u8, f32, f32, f32)>) -> Material {
        let mut albedo = vec![[0.0; 3]; res * res];
        let mut roughness = vec![0.45; res * res];
        for y in 0..res {
            for x in 0..res {
                let uv = Vec2::new((x as f32 + 0.5) / res as f32, (y as f32 + 0.5) / res as f32);
                let i = y * res + x;
                let Some((_part, nail, disp, side)) = f(uv) else {
                    albedo[i] = DORSAL.to_array();
                    continue;
                };
                let skin = DORSAL.lerp(PALMAR, ((1.0 - side) * 0.5).clamp(0.0, 1.0));
                // Creases (negative displacement) are darker; a faint value noise breaks
                // up the flat colour.
                let crease = (1.0 + disp.min(0.0) * 600.0).clamp(0.7, 1.0);
                let noise = 1.0 + 0.04 * value_noise(uv * 40.0);
                let c = skin.lerp(NAIL, nail) * crease * noise;
                albedo[i] = c.to_array();
                roughness[i] = 0.45 + (0.15 - 0.45) * nail;
            }
        }
        Material { res, albedo, roughness, ..Material::uniform() }
    }

    /// Bilinear sample at uv (clamped to the edge).
    pub fn sample(&self, uv: Vec2) -> ([f32; 3], f32) {
        let r = self.res as f32;
        let p = (uv * r - 0.5).clamp(Vec2::ZERO, Vec2::splat(r - 1.0));
        let (x0, y0) = (p.x.floor() as usize, p.y.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.res - 1), (y0 + 1).min(self.res - 1));
        let (fx, fy) = (p.x - x0 as f32, p.y - y0 as f32);
        let idx = |x: usize, y: usize| y * self.res + x;
        let w = [
            ((1.0 - fx) * (1.0 - fy), idx(x0, y0)),
            (fx * (1.0 - fy), idx(x1, y0)),
            ((1.0 - fx) * fy, idx(x0, y1)),
            (fx * fy, idx(x1, y1)),
        ];
        let mut a = [0.0f32; 3];
        let mut rough = 0.0;
        for (wt, i) in w {
            for c in 0..3 {
                a[c] += wt * self.albedo[i][c];
            }
            rough += wt * self.roughness[i];
        }
        (a, rough)
    }

    pub fn hash_into(&self, h: &mut impl sha2::Digest) {
        h.update((self.res as u64).to_le_bytes());
        h.update(bytemuck::cast_slice::<[f32; 3], u8>(&self.albedo));
        h.update(bytemuck::cast_slice::<f32, u8>(&self.roughness));
        h.update(bytemuck::cast_slice::<f32, u8>(&self.subsurface_color));
        h.update(self.mean_free_path.to_le_bytes());
        h.update(self.f0.to_le_bytes());
    }
}

/// Smooth deterministic value noise in [-1, 1].
fn value_noise(p: Vec2) -> f32 {
    let hash = |x: i32, y: i32| {
        let mut h = (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841);
        h = (h ^ (h >> 13)).wrapping_mul(0x85eb_ca6b);
        h ^= h >> 16;
        (h & 0xffff) as f32 / 32767.5 - 1.0
    };
    let (x0, y0) = (p.x.floor() as i32, p.y.floor() as i32);
    let f = p - Vec2::new(x0 as f32, y0 as f32);
    let s = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let a = hash(x0, y0) + (hash(x0 + 1, y0) - hash(x0, y0)) * s.x;
    let b = hash(x0, y0 + 1) + (hash(x0 + 1, y0 + 1) - hash(x0, y0 + 1)) * s.x;
    a + (b - a) * s.y
}

/// Schlick's Fresnel approximation at cos θ = `c`.
#[inline]
pub fn schlick(f0: f32, c: f32) -> f32 {
    f0 + (1.0 - f0) * (1.0 - c.clamp(0.0, 1.0)).powi(5)
}

/// The skin's GGX specular BRDF (Smith–Schlick G, Schlick F with `f0`; perceptual
/// `roughness`), F included; 0 below either horizon.
#[inline]
pub fn ggx(n: Vec3A, wo: Vec3A, wi: Vec3A, roughness: f32, f0: f32) -> f32 {
    let h = (wo + wi).normalize_or_zero();
    let (nl, nv, nh) = (n.dot(wi), n.dot(wo), n.dot(h));
    if nl <= 0.0 || nv <= 0.0 || nh <= 0.0 {
        return 0.0;
    }
    let a = (roughness * roughness).max(1e-3);
    let a2 = a * a;
    let dd = nh * nh * (a2 - 1.0) + 1.0;
    let d = a2 / (std::f32::consts::PI * dd * dd);
    let k = a * 0.5;
    let g = (nl / (nl * (1.0 - k) + k)) * (nv / (nv * (1.0 - k) + k));
    d * g * schlick(f0, wo.dot(h)) / (4.0 * nl * nv)
}

/// How much of a texel's normal spread ([`TexelTable::normal_spread`](super::atlas::TexelTable::normal_spread))
/// widens its lobe in [`footprint_roughness`], and the most it may add to α². The form is
/// geometric specular anti-aliasing's (Kaplanyan, Hoffman & Lambert, "Filtering distributions
/// of normals for shading antialiasing", HPG 2016; their clamp). The gain is measured: against
/// the mean over each texel's square of 8 × 8 point samples, on a patch turning 22.5° per texel
/// and on the lite hands' texels under the studio map, skin's error is least at 1.5 on both
/// (0.024 relative RMS on the hands, from 0.157 point-sampled; 2 gives 0.039, 1 gives 0.034).
pub const FOOTPRINT_GAIN: f32 = 1.5;
pub const FOOTPRINT_CLAMP: f32 = 0.18;

/// The GGX roughness whose lobe at a texel's centre reflects about what the lobe of
/// `roughness` reflects on average over the texel, where the normal turns over the texel
/// with variance `spread` (rad²): α'² = α² + min(1.5 · spread, 0.18), α = roughness². Where the
/// normal turns by more than the lobe is wide (a nail on a fingertip), a point sample at the
/// centre catches a small light's glint at full strength or misses it, by chance; the widened
/// lobe reflects the light the texel's square does. Smooth skin keeps its roughness.
#[inline]
pub fn footprint_roughness(roughness: f32, spread: f32) -> f32 {
    let a = roughness * roughness;
    (a * a + (FOOTPRINT_GAIN * spread.max(0.0)).min(FOOTPRINT_CLAMP)).sqrt().sqrt()
}

/// The specular lobe as the path tracer shades it: [`ggx`], with BRDF · cos θ capped at
/// `cap` / π where `cap` is set ([`SPECULAR_CAP`]).
#[inline]
pub fn ggx_capped(n: Vec3A, wo: Vec3A, wi: Vec3A, roughness: f32, f0: f32, cap: Option<f32>) -> f32 {
    let fs = ggx(n, wo, wi, roughness, f0);
    match cap {
        Some(cap) => fs.min(cap * std::f32::consts::FRAC_1_PI / n.dot(wi).max(1e-6)),
        None => fs,
    }
}

/// Light reflected toward `wo` per unit irradiance arriving from `wi` (a surface facing the
/// light receives that irradiance), by the skin BRDF the path tracer uses: diffuse (1 − F) ·
/// albedo / π plus the capped specular lobe, times cos θ. No shadowing, translucency or
/// inter-reflection: this is the direct-light physics a network's correction starts from.
#[inline]
pub fn reflect_cos(n: Vec3A, wo: Vec3A, wi: Vec3A, albedo: [f32; 3], roughness: f32, f0: f32) -> [f32; 3] {
    let cos = n.dot(wi);
    if cos <= 0.0 {
        return [0.0; 3];
    }
    let fd = (1.0 - schlick(f0, cos)) * std::f32::consts::FRAC_1_PI;
    let fs = ggx_capped(n, wo, wi, roughness, f0, Some(SPECULAR_CAP));
    albedo.map(|a| (a * fd + fs) * cos)
}

/// The directional albedo of the skin's capped specular lobe, E(μ, r) = ∫ [`ggx_capped`] ·
/// cos θ_l dω_l for a viewer at cos θ_v = μ: the share of light from a smooth surround that
/// the lobe reflects toward the eye, Fresnel and masking included. Tabulated once per F0 over
/// μ ∈ [0, 1] and r ∈ [0, 1] by a deterministic quadrature (GGX importance sampling of the
/// half-vector on a Hammersley set, 1024 points per entry), read bilinearly. At normal view it
/// is about F0; toward grazing the Fresnel term lifts it many times over.
#[derive(Clone, Debug)]
pub struct SpecularAlbedo {
    /// [roughness][μ], `ALBEDO_RES` × `ALBEDO_RES`.
    table: Vec<f32>,
}

/// Entries per axis of a [`SpecularAlbedo`] table.
pub const ALBEDO_RES: usize = 32;
const ALBEDO_SAMPLES: u32 = 1024;

impl SpecularAlbedo {
    pub fn new(f0: f32) -> SpecularAlbedo {
        let mut table = vec![0.0f32; ALBEDO_RES * ALBEDO_RES];
        let n = Vec3A::Z;
        for (ri, row) in table.chunks_mut(ALBEDO_RES).enumerate() {
            let r = (ri as f32 / (ALBEDO_RES - 1) as f32).max(0.02);
            let a = (r * r).max(1e-3);
            for (mi, e) in row.iter_mut().enumerate() {
                let mu = (mi as f32 / (ALBEDO_RES - 1) as f32).max(1e-3);
                let wo = Vec3A::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
                let mut acc = 0.0f64;
                for k in 0..ALBEDO_SAMPLES {
                    // Hammersley point (k / N, radical inverse of k).
                    let u1 = (k as f32 + 0.5) / ALBEDO_SAMPLES as f32;
                    let u2 = k.reverse_bits() as f32 / 4_294_967_296.0;
                    // GGX half-vector with pdf_h = D(h) (n·h).
                    let cos_h = ((1.0 - u1) / (1.0 + (a * a - 1.0) * u1)).max(0.0).sqrt();
                    let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
                    let phi = std::f32::consts::TAU * u2;
                    let h = Vec3A::new(sin_h * phi.cos(), sin_h * phi.sin(), cos_h);
                    let vh = wo.dot(h);
                    if vh <= 0.0 {
                        continue;
                    }
                    let wi = h * (2.0 * vh) - wo;
                    let nl = wi.z;
                    if nl <= 0.0 {
                        continue;
                    }
                    let a2 = a * a;
                    let dd = cos_h * cos_h * (a2 - 1.0) + 1.0;
                    let d = a2 / (std::f32::consts::PI * dd * dd);
                    let pdf = d * cos_h / (4.0 * vh);
                    if pdf <= 0.0 {
                        continue;
                    }
                    let f = ggx_capped(n, wo, wi, r, f0, Some(SPECULAR_CAP));
                    acc += (f * nl / pdf) as f64;
                }
                *e = (acc / ALBEDO_SAMPLES as f64) as f32;
            }
        }
        SpecularAlbedo { table }
    }

    /// The table, [roughness][μ] row-major (`ALBEDO_RES`² entries; the GPU passes read it).
    pub fn table(&self) -> &[f32] {
        &self.table
    }

    /// E(μ, r), μ and r clamped to [0, 1].
    pub fn at(&self, mu: f32, roughness: f32) -> f32 {
        let m = (ALBEDO_RES - 1) as f32;
        let (x, y) = (mu.clamp(0.0, 1.0) * m, roughness.clamp(0.0, 1.0) * m);
        let (x0, y0) = ((x as usize).min(ALBEDO_RES - 2), (y as usize).min(ALBEDO_RES - 2));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let t = |r: usize, c: usize| self.table[r * ALBEDO_RES + c];
        let top = t(y0, x0) + (t(y0, x0 + 1) - t(y0, x0)) * fx;
        let bot = t(y0 + 1, x0) + (t(y0 + 1, x0 + 1) - t(y0 + 1, x0)) * fx;
        top + (bot - top) * fy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A patch of texels whose normal turns 22.5° from one texel to the next along both axes,
    /// as a fingertip's does in the lite atlas, a distant viewer, and a distant light at 81
    /// directions a degree and a half apart (so the glint falls anywhere within a texel),
    /// shaded by the skin's specular lobe. A nail's lobe (roughness 0.15) is a glint a few
    /// degrees wide: point samples at texel centres miss the texels' mean (8 × 8 samples over
    /// each texel's square) by more than it is, the footprint roughness by a fraction of that;
    /// skin (0.45), whose lobe is wider than a texel's turn, is left about as it was.
    #[test]
    fn the_footprint_roughness_reflects_a_texels_mean_light() {
        let (f0, turn) = (0.028f32, 22.5f32.to_radians());
        let spread = 2.0 * turn * turn / 12.0;
        let normal = |x: f32, y: f32| Vec3A::new((x * turn).sin(), (y * turn).sin(), 1.0).normalize();
        let wo = Vec3A::new(0.2, -0.1, 1.0).normalize();
        // Measured: nails 8.6 point-sampled, 0.51 widened; skin 0.45 and 0.14. The widening is
        // isotropic: where the normal turns along one axis only (a cylinder), it spreads the
        // lobe across the other too.
        for (rough, point_over, widened_under) in [(0.15f32, 5.0, 0.6), (0.45, 0.3, 0.17)] {
            let (mut t2, mut ep, mut ew) = (0.0f64, 0.0f64, 0.0f64);
            for (a, b) in (0..81).map(|k| (k % 9, k / 9)) {
                // Light directions whose mirror normals sweep the patch's middle texels.
                let m = normal(-0.5 + a as f32 * 0.066, -0.5 + b as f32 * 0.066);
                let wi = (2.0 * m.dot(wo) * m - wo).normalize();
                let shade = |n: Vec3A, r: f32| reflect_cos(n, wo, wi, [0.0; 3], r, f0)[0] as f64;
                for (x, y) in (0..25).map(|t| ((t % 5) as f32 - 2.0, (t / 5) as f32 - 2.0)) {
                    let mut mean = 0.0f64;
                    for (i, j) in (0..64).map(|s| ((s % 8) as f32, (s / 8) as f32)) {
                        mean += shade(normal(x + (i + 0.5) / 8.0 - 0.5, y + (j + 0.5) / 8.0 - 0.5), rough) / 64.0;
                    }
                    let point = shade(normal(x, y), rough);
                    let widened = shade(normal(x, y), footprint_roughness(rough, spread));
                    t2 += mean * mean;
                    ep += (point - mean).powi(2);
                    ew += (widened - mean).powi(2);
                }
            }
            let (ep, ew) = ((ep / t2).sqrt(), (ew / t2).sqrt());
            assert!(ep > point_over, "roughness {rough}: point samples {ep:.3} from the texels' mean");
            assert!(ew < widened_under, "roughness {rough}: widened {ew:.3}, point samples {ep:.3}");
        }
        assert_eq!(footprint_roughness(0.3, 0.0), 0.3, "a flat texel keeps its roughness");
        assert!(footprint_roughness(0.15, 10.0) < 0.66, "the widening is bounded");
    }

    /// E(μ, r) by brute force: a midpoint grid over the hemisphere in (cos θ, φ), fine enough
    /// for a broad lobe.
    fn brute(mu: f32, r: f32, f0: f32) -> f64 {
        let wo = Vec3A::new((1.0 - mu * mu).sqrt(), 0.0, mu);
        let (nc, np) = (800, 800);
        let mut acc = 0.0f64;
        for i in 0..nc {
            let c = (i as f32 + 0.5) / nc as f32;
            let s = (1.0 - c * c).sqrt();
            for j in 0..np {
                let phi = std::f32::consts::TAU * (j as f32 + 0.5) / np as f32;
                let wi = Vec3A::new(s * phi.cos(), s * phi.sin(), c);
                acc += (ggx_capped(Vec3A::Z, wo, wi, r, f0, Some(SPECULAR_CAP)) * c) as f64;
            }
        }
        acc * std::f64::consts::TAU / (nc * np) as f64
    }

    #[test]
    fn specular_albedo_matches_brute_force_and_rises_at_grazing() {
        let f0 = 0.028;
        let e = SpecularAlbedo::new(f0);
        for (mu, r) in [(1.0, 0.6), (0.5, 0.6), (0.15, 0.6), (1.0, 0.45), (0.3, 0.45)] {
            let (got, want) = (e.at(mu, r) as f64, brute(mu, r, f0));
            assert!((got - want).abs() < 0.03 * want, "E({mu}, {r}) = {got} against {want}");
        }
        // Skin at normal view reflects about F0; at grazing the Fresnel term lifts it.
        let normal = e.at(1.0, 0.45);
        assert!(normal > 0.8 * f0 && normal < 1.05 * f0, "E(1, 0.45) = {normal}, F0 {f0}");
        assert!(e.at(0.1, 0.45) > 4.0 * normal, "E(0.1, 0.45) = {} against {normal}", e.at(0.1, 0.45));
        assert!((0..=10).all(|k| e.at(k as f32 / 10.0, 0.45).is_finite()));
    }
}
