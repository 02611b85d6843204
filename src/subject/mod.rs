//! Subjects: skeleton, skinned meshes, UV atlas, material, primitive layout; the embedded
//! procedural default, glTF import and on-disk bundles.

pub mod atlas;
pub mod bundle;
pub mod gltf;

pub mod material;
pub mod mesh;
pub mod pose;
pub mod primitives;
pub mod procedural;
pub mod skeleton;

use crate::math::Side;
use material::Material;
use mesh::Mesh;
use sha2::Digest;
use skeleton::Skeleton;

/// One quality tier: primitive grid, voxels, UV resolution and light grid ([`Tier::spec`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    Tiny,
    Lite,
    Paper,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TierSpec {
    pub tier: Tier,
    /// Primitives per side of the UV grid (w).
    pub prims: usize,
    /// Voxels per primitive along x, y (tangent plane) and z (normal).
    pub voxels: [usize; 3],
    /// UV feature-map resolution (= prims · voxels[0]).
    pub uv_res: usize,
    /// Envmap light grid (rows, cols).
    pub env: [usize; 2],
}

impl Tier {
    pub const ALL: [Tier; 3] = [Tier::Tiny, Tier::Lite, Tier::Paper];
    pub fn spec(self) -> TierSpec {
        match self {
            Tier::Tiny => TierSpec { tier: self, prims: 8, voxels: [4, 4, 4], uv_res: 32, env: [8, 16] },
            // 32² primitives of 4×4×8 voxels, the voxel budget of 16² × 8³: smaller boxes follow
            // the bent fingers closer (silhouette IoU 0.97 against 0.94 for 16² × 8³ with the
            // same density ramp, `relit bench iou`), for ~4× the primitives to place and march.
            Tier::Lite => TierSpec { tier: self, prims: 32, voxels: [4, 4, 8], uv_res: 128, env: [16, 32] },
            Tier::Paper => TierSpec { tier: self, prims: 64, voxels: [16, 16, 8], uv_res: 1024, env: [16, 32] },
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Tier::Tiny => "tiny",
            Tier::Lite => "lite",
            Tier::Paper => "paper",
        }
    }
    pub fn parse(s: &str) -> Result<Tier, crate::error::InvalidValue> {
        Tier::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| crate::error::InvalidValue::new("tier", "one of tiny, lite, paper", s))
    }
}

/// One hand of a subject.
#[derive(Clone, Debug, PartialEq)]
pub struct HandModel {
    pub skeleton: Skeleton,
    /// Coarse skinned mesh: light features, primitive anchors, visibility.
    pub coarse: Mesh,
    /// Fine mesh (same UVs and skinning): opacity volumes and the reference renderer.
    pub fine: Mesh,
    pub material: Material,
}

impl HandModel {
    pub fn side(&self) -> Side {
        self.skeleton.side
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Subject {
    pub name: String,
    pub hands: Vec<HandModel>,
}

impl Subject {
    /// The embedded default subject: a right and a left hand, generated deterministically.
    pub fn default_subject() -> Subject {
        let right_sk = Skeleton::default_hand(Side::Right);
        let g = procedural::generate(&right_sk);
        let left = HandModel {
            skeleton: right_sk.mirrored(),
            coarse: procedural::mirror_mesh(&g.coarse),
            fine: procedural::mirror_mesh(&g.fine),
            material: g.material.clone(),
        };
        let right = HandModel { skeleton: right_sk, coarse: g.coarse, fine: g.fine, material: g.material };
        Subject { name: "default".into(), hands: vec![right, left] }
    }

    pub fn hand(&self, side: Side) -> Option<&HandModel> {
        self.hands.iter().find(|h| h.side() == side)
    }

    /// SHA-256 over every array of every hand: pins the generator's output bytes.
    pub fn content_hash(&self) -> String {
        let mut h = sha2::Sha256::new();
        h.update(self.name.as_bytes());
        for hand in &self.hands {
            h.update(hand.side().name().as_bytes());
            let sk = &hand.skeleton;
            h.update(bytemuck::cast_slice::<glam::Vec3, u8>(&sk.rest_position));
            h.update(bytemuck::cast_slice::<glam::Quat, u8>(&sk.rest_rotation));
            h.update(bytemuck::cast_slice::<f32, u8>(&sk.radius));
            hand.coarse.hash_into(&mut h);
            hand.fine.hash_into(&mut h);
            hand.material.hash_into(&mut h);
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}
