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
    pub fn check(&self) -> Result<(), String> {
        let v = self.positions.len();
        if v == 0 || self.triangles.is_empty() {
            return Err("mesh has no vertices or no triangles".into());
        }
        for (name, len) in [
            ("normals", self.normals.len()),
            ("uvs", self.uvs.len()),
            ("joints", self.joints.len()),
            ("weights", self.weights.len()),
        ] {
            if len != v {
                return Err(format!("`{name}` has {len} entries, expected {v} (one per vertex)"));
            }
        }
        if self.tri_part.len() != self.triangles.len() {
            return Err(format!("`tri_part` has {} entries, expected {}", self.tri_part.len(), self.triangles.len()));
        }
        if let Some((i, t)) = self.triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&x| x as usize >= v)) {
            return Err(format!("triangle {i} indexes {t:?}, beyond {v} vertices"));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {i} position is not finite"));
        }
        if let Some(i) = self.uvs.iter().position(|u| !u.is_finite() || u.min_element() < 0.0 || u.max_element() > 1.0)
        {
            return Err(format!("vertex {i} uv {:?} outside [0,1]", self.uvs[i]));
        }
        for (i, (j, w)) in self.joints.iter().zip(&self.weights).enumerate() {
            if let Some(&bad) = j.iter().find(|&&x| x as usize >= super::skeleton::JOINT_COUNT) {
                return Err(format!("vertex {i} joint index {bad} beyond 26 joints"));
            }
            let s: f32 = w.iter().sum();
            if !s.is_finite() || (s - 1.0).abs() > 1e-3 || w.iter().any(|&x| x < 0.0) {
                return Err(format!("vertex {i} skin weights {w:?} do not sum to 1"));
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
