//! A subject prepared for one tier: everything derived once per hand (texel table,
//! primitive layout, opacity volumes, materials per texel), and the physics-only colour stage
//! that reads those materials.

use crate::features::visibility::{self, Facing, VertexDedup};
use crate::features::VIEW_COS;
use crate::math::Side;
use crate::mvp::volumes::OpacityVolumes;
use crate::subject::atlas::TexelTable;
use crate::subject::material::SpecularAlbedo;
use crate::subject::primitives::Layout;
use crate::subject::{Subject, Tier, TierSpec};
use glam::Vec2;
use std::sync::Arc;

/// Everything derived once per hand and tier.
pub struct HandTier {
    pub side: Side,
    pub table: TexelTable,
    pub layout: Layout,
    pub volumes: OpacityVolumes,
    pub dedup: VertexDedup,
    /// Which faces of the coarse mesh can stop a visibility ray (closed meshes: the
    /// light-facing ones).
    pub facing: Facing,
    /// Per texel: linear albedo.
    pub albedo: Vec<[f32; 3]>,
    /// Per texel, the blend of the α = 16, 32, 64 lobes that is as wide about the reflected
    /// view as the skin's GGX lobe ([`reflected_lobe_weights`]); the specular base scales it
    /// by the lobe's directional albedo E(n·v, r) ([`physics_colour`]).
    pub lobe: Vec<[f32; 3]>,
    /// The previous base, which students trained on the 12 light planes alone add to: each
    /// lobe's weight F0 × [`lobe_weights`] (the half-vector exponent, no view dependence).
    pub spec_weight: Vec<[f32; 3]>,
    /// E(μ, r) of the material's capped specular lobe.
    pub specular_albedo: Arc<SpecularAlbedo>,
    /// Per texel: the GGX roughness; and the material's F0 (the teacher's physics base).
    pub roughness: Vec<f32>,
    /// Per texel: the roughness widened by how far the coarse mesh's normal turns across the
    /// texel ([`footprint_roughness`](crate::subject::material::footprint_roughness)), what a
    /// lobe shaded at one texel's normal uses (the teacher's base, the sharp lights): a texel
    /// whose centre mirrors a compact light would otherwise take a nail's glint at full
    /// strength where its square reflects a fraction of it.
    pub lobe_roughness: Vec<f32>,
    pub f0: f32,
    /// Visibility ray offset (metres).
    pub eps: f32,
}

/// A subject prepared for one tier.
pub struct Prepared {
    pub subject: Arc<Subject>,
    pub spec: TierSpec,
    pub hands: Vec<HandTier>,
    /// The subject's content hash, computed once (which trained weights apply is keyed by it).
    pub subject_hash: String,
}

/// Blend weights over the α = 16, 32, 64 lobes for a GGX roughness at its half-vector
/// (Blinn-Phong) exponent α ≈ 2/r⁴ − 2, interpolated in log2 α: the previous base's. The
/// lobes are about the reflected view direction, where that exponent is four times too
/// narrow (`relit eval --decompose` measures both).
pub fn lobe_weights(roughness: f32) -> [f32; 3] {
    lobe_blend(phong_exponent(roughness))
}

/// Blend weights over the α = 16, 32, 64 lobes as wide about the reflected view direction as
/// GGX's lobe of roughness r: the Phong exponent a quarter of the half-vector one (a lobe
/// about the reflection spreads twice the half-vector's angle). Skin (r = 0.45) lands on the
/// α = 16 lobe, nails (r = 0.15) on α = 64.
pub fn reflected_lobe_weights(roughness: f32) -> [f32; 3] {
    lobe_blend(phong_exponent(roughness) / 4.0)
}

/// The Beckmann-equivalent exponent 2/r⁴ − 2 of a GGX roughness. It is a half-vector
/// (Blinn-Phong) exponent; a lobe about the reflected view direction as wide as that one has
/// about a quarter of it.
pub fn phong_exponent(roughness: f32) -> f32 {
    let r = roughness.clamp(0.05, 1.0);
    (2.0 / r.powi(4) - 2.0).max(1.0)
}

/// Blend weights over the α = 16, 32, 64 lobes for exponent `alpha` (linear in log2 α,
/// clamped to the end lobes).
pub fn lobe_blend(alpha: f32) -> [f32; 3] {
    let t = (alpha.max(1.0).log2() - 4.0).clamp(0.0, 2.0);
    if t <= 1.0 {
        [1.0 - t, t, 0.0]
    } else {
        [0.0, 2.0 - t, t - 1.0]
    }
}

impl HandTier {
    /// What the sharp lights shade this hand's texels with ([`crate::features::sharp`]).
    pub fn sharp_material(&self) -> crate::features::sharp::SharpMaterial<'_> {
        crate::features::sharp::SharpMaterial {
            roughness: &self.roughness,
            lobe_roughness: &self.lobe_roughness,
            f0: self.f0,
            albedo: &self.specular_albedo,
        }
    }
}

impl Prepared {
    pub fn new(subject: Arc<Subject>, tier: Tier) -> Prepared {
        Prepared::with_spec(subject, tier.spec())
    }

    /// A subject prepared for a tier's layout other than its own (`relit bench trade`'s
    /// geometry rows: the same UV resolution, so the same networks, in other primitives).
    pub fn with_spec(subject: Arc<Subject>, spec: TierSpec) -> Prepared {
        let hands = subject
            .hands
            .iter()
            .map(|h| {
                let table = TexelTable::build(&h.coarse, spec.uv_res, 4);
                let dedup = VertexDedup::new(&h.coarse);
                let layout = Layout::build(&h.coarse, &table, spec.prims);
                let volumes = OpacityVolumes::build(&layout, &h.coarse, &h.fine, spec.voxels, spec.uv_res);
                let n = spec.uv_res * spec.uv_res;
                let mut albedo = Vec::with_capacity(n);
                let mut spec_weight = Vec::with_capacity(n);
                let mut lobe = Vec::with_capacity(n);
                let mut roughness = Vec::with_capacity(n);
                for y in 0..spec.uv_res {
                    for x in 0..spec.uv_res {
                        let uv = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / spec.uv_res as f32;
                        let (a, rough) = h.material.sample(uv);
                        albedo.push(a);
                        spec_weight.push(lobe_weights(rough).map(|w| w * h.material.f0));
                        lobe.push(reflected_lobe_weights(rough));
                        roughness.push(rough);
                    }
                }
                let lobe_roughness = table
                    .normal_spread(&h.coarse)
                    .iter()
                    .zip(&roughness)
                    .map(|(&s, &r)| crate::subject::material::footprint_roughness(r, s))
                    .collect();
                HandTier {
                    side: h.side(),
                    table,
                    layout,
                    volumes,
                    facing: Facing::of(&h.coarse),
                    dedup,
                    albedo,
                    lobe,
                    spec_weight,
                    specular_albedo: albedo_table(h.material.f0),
                    roughness,
                    lobe_roughness,
                    f0: h.material.f0,
                    eps: visibility::EPS_REL * h.skeleton.length(),
                }
            })
            .collect();
        let subject_hash = subject.content_hash();
        Prepared { subject, spec, hands, subject_hash }
    }

    /// The prepared hand of each scene hand, in scene order: a side the subject lacks, or
    /// one named twice, is an error.
    pub fn hand_indices(&self, scene: &[super::SceneHand]) -> Result<Vec<usize>, super::RenderError> {
        let mut idx = Vec::with_capacity(scene.len());
        for h in scene {
            let i = self
                .hands
                .iter()
                .position(|t| t.side == h.side)
                .ok_or(super::RenderError::MissingHand(h.side.name()))?;
            if idx.contains(&i) {
                return Err(super::RenderError::DuplicateHand(h.side.name()));
            }
            idx.push(i);
        }
        Ok(idx)
    }
}

/// E(μ, r) tables are a quadrature each (~1 ms); hands and tiers of one F0 share one.
fn albedo_table(f0: f32) -> Arc<SpecularAlbedo> {
    static TABLES: std::sync::Mutex<Vec<(u32, Arc<SpecularAlbedo>)>> = std::sync::Mutex::new(Vec::new());
    let mut t = TABLES.lock().expect("albedo tables");
    if let Some((_, a)) = t.iter().find(|(k, _)| *k == f0.to_bits()) {
        return a.clone();
    }
    let a = Arc::new(SpecularAlbedo::new(f0));
    t.push((f0.to_bits(), a.clone()));
    a
}

/// The physics colour of one texel per unit of its planes' light: albedo · d / π plus the
/// specular lobes `s` (three lobes × rgb) blended by `w`, times `scale` (E(n·v, r), or 1
/// where `w` holds F0 already).
#[inline]
pub fn physics_texel(albedo: [f32; 3], d: [f32; 3], s: [[f32; 3]; 3], w: [f32; 3], scale: f32) -> [f32; 3] {
    std::array::from_fn(|ch| {
        albedo[ch] * d[ch] * std::f32::consts::FRAC_1_PI + scale * (w[0] * s[0][ch] + w[1] * s[1][ch] + w[2] * s[2][ch])
    })
}

/// Texel `k`'s diffuse and lobe planes of channels-first planes with `n` texels each.
#[inline]
pub fn texel_light(uv: &[f32], n: usize, k: usize) -> ([f32; 3], [[f32; 3]; 3]) {
    let d = std::array::from_fn(|ch| uv[ch * n + k]);
    let s = std::array::from_fn(|a| std::array::from_fn(|ch| uv[(3 + 3 * a + ch) * n + k]));
    (d, s)
}

/// Physics-only colour of one hand's texels from its UV feature planes: albedo · d / π plus
/// the specular lobes in the reflected view's blend ([`reflected_lobe_weights`]), scaled by
/// the capped GGX lobe's directional albedo at the texel's view cosine and roughness
/// (Fresnel and masking: about F0 at normal view, many times it toward grazing).
pub fn physics_colour(ht: &HandTier, uv: &[f32], out: &mut [[f32; 3]]) {
    let n = out.len();
    let mu = &uv[VIEW_COS * n..(VIEW_COS + 1) * n];
    for (k, c) in out.iter_mut().enumerate() {
        let (d, s) = texel_light(uv, n, k);
        *c = physics_texel(ht.albedo[k], d, s, ht.lobe[k], ht.specular_albedo.at(mu[k], ht.roughness[k]));
    }
}

/// The previous physics colour (F0 × half-vector blend, no view cosine): the base of
/// students trained on the 12 light planes alone.
pub fn physics_colour_f0(ht: &HandTier, uv: &[f32], out: &mut [[f32; 3]]) {
    let n = out.len();
    for (k, c) in out.iter_mut().enumerate() {
        let (d, s) = texel_light(uv, n, k);
        *c = physics_texel(ht.albedo[k], d, s, ht.spec_weight[k], 1.0);
    }
}
