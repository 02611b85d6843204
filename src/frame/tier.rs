//! A subject prepared for one tier: everything derived once per hand (texel table,
//! primitive layout, opacity volumes, materials per texel), and the physics-only colour stage
//! that reads those materials.

use crate::features::visibility::{self, VertexDedup};
use crate::math::Side;
use crate::mvp::volumes::OpacityVolumes;
use crate::subject::atlas::TexelTable;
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
    /// Per texel: linear albedo and the specular weight of each lobe (F0 included).
    pub albedo: Vec<[f32; 3]>,
    pub spec_weight: Vec<[f32; 3]>,
    /// Per texel: the GGX roughness; and the material's F0 (the teacher's physics base).
    pub roughness: Vec<f32>,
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

/// Blend weights over the α = 16, 32, 64 lobes for a GGX roughness (Beckmann-equivalent
/// Phong exponent α ≈ 2/r⁴ − 2, interpolated in log2 α).
pub fn lobe_weights(roughness: f32) -> [f32; 3] {
    lobe_blend(phong_exponent(roughness))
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
                let layout = Layout::build(&h.coarse, &table, spec.prims);
                let volumes = OpacityVolumes::build(&layout, &h.coarse, &h.fine, spec.voxels, spec.uv_res);
                let n = spec.uv_res * spec.uv_res;
                let mut albedo = Vec::with_capacity(n);
                let mut spec_weight = Vec::with_capacity(n);
                let mut roughness = Vec::with_capacity(n);
                for y in 0..spec.uv_res {
                    for x in 0..spec.uv_res {
                        let uv = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / spec.uv_res as f32;
                        let (a, rough) = h.material.sample(uv);
                        albedo.push(a);
                        spec_weight.push(lobe_weights(rough).map(|w| w * h.material.f0));
                        roughness.push(rough);
                    }
                }
                HandTier {
                    side: h.side(),
                    table,
                    layout,
                    volumes,
                    dedup: VertexDedup::new(&h.coarse),
                    albedo,
                    spec_weight,
                    roughness,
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

/// Physics-only colour of one hand's texels from its UV feature planes: albedo · d / π plus
/// the roughness-blended specular lobes.
pub fn physics_colour(ht: &HandTier, uv: &[f32], out: &mut [[f32; 3]]) {
    let plane = out.len();
    for (k, c) in out.iter_mut().enumerate() {
        let a = ht.albedo[k];
        let w = ht.spec_weight[k];
        for ch in 0..3 {
            let d = uv[ch * plane + k];
            let s = w[0] * uv[(3 + ch) * plane + k] + w[1] * uv[(6 + ch) * plane + k] + w[2] * uv[(9 + ch) * plane + k];
            c[ch] = a[ch] * d * std::f32::consts::FRAC_1_PI + s;
        }
    }
}
