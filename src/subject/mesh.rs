//! Skinned triangle meshes and linear blend skinning.

use glam::{Affine3A, Vec2, Vec3, Vec3A};
use rayon::prelude::*;
use std::collections::HashMap;

/// A skinned mesh with a UV atlas. Triangles carry a part id (the chart they belong to), so
/// that overlapping parts (fingers over the palm) can be treated as a union of solids.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    /// Up to 4 joint influences per vertex (indices into the 26 OpenXR joints).
    pub joints: Vec<[u16; 4]>,
    /// Skinning weights, summing to 1.
    pub weights: Vec<[f32; 4]>,
    pub triangles: Vec<[u32; 3]>,
    pub tri_part: Vec<u8>,
}

/// A mesh that is not internally consistent: the first problem found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct MeshError(pub String);

impl MeshError {
    pub fn kind(&self) -> &'static str {
        "mesh"
    }
}

impl Mesh {
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Area-weighted vertex normals, averaged across vertices that share a position (UV seams,
    /// cap poles) so that the surface shades smoothly across seams.
    pub fn compute_normals(&mut self) {
        let mut n = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let f = (b - a).cross(c - a);
            for &i in t {
                n[i as usize] += f;
            }
        }
        let mut groups: HashMap<[i64; 3], Vec3> = HashMap::new();
        let key = |p: Vec3| (p * 1e6).round().as_i64vec3().to_array();
        for (i, p) in self.positions.iter().enumerate() {
            *groups.entry(key(*p)).or_default() += n[i];
        }
        self.normals = self.positions.iter().map(|p| groups[&key(*p)].normalize_or(Vec3::Y)).collect();
    }

    /// Check internal consistency; returns the first problem found.
    pub fn check(&self) -> Result<(), MeshError> {
        let v = self.positions.len();
        if v == 0 || self.triangles.is_empty() {
            return Err(MeshError("mesh has no vertices or no triangles".into()));
        }
        for (name, len) in [
            ("normals", self.normals.len()),
            ("uvs", self.uvs.len()),
            ("joints", self.joints.len()),
            ("weights", self.weights.len()),
        ] {
            if len != v {
                return Err(MeshError(format!("`{name}` has {len} entries, expected {v} (one per vertex)")));
            }
        }
        if self.tri_part.len() != self.triangles.len() {
            return Err(MeshError(format!(
                "`tri_part` has {} entries, expected {}",
                self.tri_part.len(),
                self.triangles.len()
            )));
        }
        if let Some((i, t)) = self.triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&x| x as usize >= v)) {
            return Err(MeshError(format!("triangle {i} indexes {t:?}, beyond {v} vertices")));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError(format!("vertex {i} position is not finite")));
        }
        if let Some(i) = self.uvs.iter().position(|u| !u.is_finite() || u.min_element() < 0.0 || u.max_element() > 1.0)
        {
            return Err(MeshError(format!("vertex {i} uv {:?} outside [0,1]", self.uvs[i])));
        }
        for (i, (j, w)) in self.joints.iter().zip(&self.weights).enumerate() {
            if let Some(&bad) = j.iter().find(|&&x| x as usize >= super::skeleton::JOINT_COUNT) {
                return Err(MeshError(format!("vertex {i} joint index {bad} beyond 26 joints")));
            }
            let s: f32 = w.iter().sum();
            if !s.is_finite() || (s - 1.0).abs() > 1e-3 || w.iter().any(|&x| x < 0.0) {
                return Err(MeshError(format!("vertex {i} skin weights {w:?} do not sum to 1")));
            }
        }
        Ok(())
    }

    /// Bytes of every array, in a fixed order: the input of the subject hash.
    pub fn hash_into(&self, h: &mut impl sha2::Digest) {
        h.update(bytemuck::cast_slice::<Vec3, u8>(&self.positions));
        h.update(bytemuck::cast_slice::<Vec3, u8>(&self.normals));
        h.update(bytemuck::cast_slice::<Vec2, u8>(&self.uvs));
        h.update(bytemuck::cast_slice::<[u16; 4], u8>(&self.joints));
        h.update(bytemuck::cast_slice::<[f32; 4], u8>(&self.weights));
        h.update(bytemuck::cast_slice::<[u32; 3], u8>(&self.triangles));
        h.update(&self.tri_part);
    }
}

/// Posed vertex buffers, reused frame to frame (no per-frame allocation).
#[derive(Clone, Debug, Default)]
pub struct Posed {
    pub positions: Vec<Vec3A>,
    pub normals: Vec<Vec3A>,
}

/// Linear blend skinning of positions and normals: v' = Σ w_j M_j v, n' = normalise(Σ w_j R_j n).
pub fn skin(mesh: &Mesh, matrices: &[Affine3A], out: &mut Posed) {
    let n = mesh.positions.len();
    out.positions.resize(n, Vec3A::ZERO);
    out.normals.resize(n, Vec3A::ZERO);
    out.positions.par_chunks_mut(256).zip(out.normals.par_chunks_mut(256)).enumerate().for_each(|(c, (pos, nor))| {
        for k in 0..pos.len() {
            let i = c * 256 + k;
            let p = Vec3A::from(mesh.positions[i]);
            let nn = Vec3A::from(mesh.normals[i]);
            let (mut sp, mut sn) = (Vec3A::ZERO, Vec3A::ZERO);
            for (&j, &w) in mesh.joints[i].iter().zip(&mesh.weights[i]) {
                if w > 0.0 {
                    let m = &matrices[j as usize];
                    sp += w * m.transform_point3a(p);
                    sn += w * m.transform_vector3a(nn);
                }
            }
            pos[k] = sp;
            nor[k] = sn.normalize_or(Vec3A::Y);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Side;
    use crate::subject::pose::{Pose, Root};
    use crate::subject::Subject;
    use glam::Quat;

    #[test]
    fn lbs_is_identity_at_rest_and_rigid_under_the_root() {
        let s = Subject::default_subject();
        let h = s.hand(Side::Right).unwrap();
        for mesh in [&h.coarse, &h.fine] {
            let mut out = Posed::default();
            skin(mesh, &Pose::rest().skinning_matrices(&h.skeleton), &mut out);
            for (a, b) in mesh.positions.iter().zip(&out.positions) {
                assert!(a.distance(Vec3::from(*b)) < 1e-6);
            }
            let mut p = Pose::rest();
            p.root = Root { rotation: Quat::from_rotation_z(1.0), translation: Vec3::new(0.2, 0.0, 0.1) };
            skin(mesh, &p.skinning_matrices(&h.skeleton), &mut out);
            let r = p.root.affine();
            for (i, (a, b)) in mesh.positions.iter().zip(&out.positions).enumerate() {
                assert!(r.transform_point3(*a).distance(Vec3::from(*b)) < 1e-5);
                assert!(r.transform_vector3(mesh.normals[i]).distance(Vec3::from(out.normals[i])) < 1e-4);
            }
        }
    }

    #[test]
    fn flexing_a_finger_moves_only_that_finger() {
        let s = Subject::default_subject();
        let h = s.hand(Side::Right).unwrap();
        let mut a = [crate::subject::pose::Angles::default(); 26];
        a[13] = crate::subject::pose::Angles::new(90.0, 0.0, 0.0); // middle intermediate (PIP)
        let p = Pose::from_angles(Side::Right, &a);
        let mut out = Posed::default();
        skin(&h.coarse, &p.skinning_matrices(&h.skeleton), &mut out);
        let pip = h.skeleton.rest_position[13];
        let mut part = vec![u8::MAX; h.coarse.vertex_count()];
        for (t, tri) in h.coarse.triangles.iter().enumerate() {
            for &v in tri {
                part[v as usize] = h.coarse.tri_part[t];
            }
        }
        let middle = crate::subject::procedural::PART_THUMB + 2;
        for (i, (r, q)) in h.coarse.positions.iter().zip(&out.positions).enumerate() {
            let moved = r.distance(Vec3::from(*q)) > 1e-4;
            if part[i] == middle && r.z < pip.z - 0.012 {
                assert!(moved, "vertex {i} past the middle PIP did not move");
                // Flexion curls towards the palm (−Y in subject space).
                assert!(q.y < r.y, "vertex {i} went the wrong way");
            }
            if part[i] != middle && part[i] != u8::MAX {
                assert!(!moved, "vertex {i} of part {} moved", part[i]);
            }
        }
    }
}
