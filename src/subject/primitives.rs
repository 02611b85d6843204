//! The w×w grid of volumetric primitives laid over the UV atlas (MVP), with rest frames
//! from the coarse mesh and per-pose frames from the posed mesh.

use super::atlas::{TexelTable, NO_TRIANGLE};
use super::mesh::{Mesh, Posed};
use crate::math::{frame_from_normal_tangent, triangle_tangents};
use glam::{Mat3, Vec2, Vec3, Vec3A};

/// How much larger than its UV cell a primitive box is, so neighbours overlap and the
/// surface has no cracks between boxes (also across chart seams and at bent joints).
pub const OVERLAP: f32 = 1.45;

/// One active primitive: anchored to a coarse-mesh triangle at a UV point inside its cell.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveSlot {
    /// Cell index in the w×w grid (row-major, row = v).
    pub cell: u32,
    pub tri: u32,
    pub bary: [f32; 3],
    /// Cell centre minus anchor UV: the box centre sits this far along the surface tangents.
    pub duv: Vec2,
    pub rest_center: Vec3,
    pub rest_rotation: Mat3,
    pub rest_half: Vec3,
    /// |dP/du|, |dP/dv| at rest, to scale the box with the skin's stretch per pose.
    pub rest_stretch: Vec2,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub w: usize,
    pub slots: Vec<PrimitiveSlot>,
}

/// A primitive placed in the world for one pose.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrimitivePose {
    pub center: Vec3A,
    /// Columns: box axes in world space.
    pub rotation: Mat3,
    pub half: Vec3A,
}

impl Layout {
    /// `table` is the texel table at the tier's UV resolution (w · S texels per side).
    pub fn build(mesh: &Mesh, table: &TexelTable, w: usize) -> Layout {
        let s = table.res / w;
        let mut slots = Vec::new();
        let cell_uv = 1.0 / w as f32;
        for cy in 0..w {
            for cx in 0..w {
                let centre = Vec2::new((cx as f32 + 0.5) * cell_uv, (cy as f32 + 0.5) * cell_uv);
                // Anchor: the covered texel of this cell nearest its centre.
                let mut best: Option<(f32, usize)> = None;
                for y in cy * s..(cy + 1) * s {
                    for x in cx * s..(cx + 1) * s {
                        let i = y * table.res + x;
                        if !table.covered[i] {
                            continue;
                        }
                        let uv = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / table.res as f32;
                        let d = uv.distance_squared(centre);
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, i));
                        }
                    }
                }
                let Some((_, i)) = best else { continue };
                let tri = table.tri[i];
                debug_assert_ne!(tri, NO_TRIANGLE);
                let bary = table.bary[i];
                let idx = mesh.triangles[tri as usize];
                let p = idx.map(|k| mesh.positions[k as usize]);
                let uv = idx.map(|k| mesh.uvs[k as usize]);
                let nrm = idx.map(|k| mesh.normals[k as usize]);
                let anchor_uv = uv[0] * bary[0] + uv[1] * bary[1] + uv[2] * bary[2];
                let pos = p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2];
                let n = (nrm[0] * bary[0] + nrm[1] * bary[1] + nrm[2] * bary[2]).normalize();
                let (tu, tv) = triangle_tangents(p, uv);
                let duv = centre - anchor_uv;
                let rot = frame_from_normal_tangent(n, tu);
                let stretch = Vec2::new(tu.length(), tv.length());
                let hx = 0.5 * cell_uv * stretch.x * OVERLAP;
                let hy = 0.5 * cell_uv * stretch.y * OVERLAP;
                slots.push(PrimitiveSlot {
                    cell: (cy * w + cx) as u32,
                    tri,
                    bary,
                    duv,
                    rest_center: pos + tu * duv.x + tv * duv.y,
                    rest_rotation: rot,
                    rest_half: Vec3::new(hx, hy, 0.5 * (hx + hy)),
                    rest_stretch: stretch,
                });
            }
        }
        Layout { w, slots }
    }

    /// Share of the w×w grid that carries a primitive.
    pub fn active_share(&self) -> f32 {
        self.slots.len() as f32 / (self.w * self.w) as f32
    }

    /// Place every primitive on the posed mesh.
    pub fn pose(&self, mesh: &Mesh, posed: &Posed, out: &mut Vec<PrimitivePose>) {
        out.clear();
        out.extend(self.slots.iter().map(|s| {
            let idx = mesh.triangles[s.tri as usize];
            let p = idx.map(|k| Vec3::from(posed.positions[k as usize]));
            let uv = idx.map(|k| mesh.uvs[k as usize]);
            let nrm = idx.map(|k| Vec3::from(posed.normals[k as usize]));
            let b = s.bary;
            let pos = p[0] * b[0] + p[1] * b[1] + p[2] * b[2];
            let n = (nrm[0] * b[0] + nrm[1] * b[1] + nrm[2] * b[2]).normalize_or(Vec3::Y);
            let (tu, tv) = triangle_tangents(p, uv);
            let rot = frame_from_normal_tangent(n, tu);
            let sx = (tu.length() / s.rest_stretch.x.max(1e-12)).clamp(0.5, 2.0);
            let sy = (tv.length() / s.rest_stretch.y.max(1e-12)).clamp(0.5, 2.0);
            PrimitivePose {
                center: (pos + tu * s.duv.x + tv * s.duv.y).into(),
                rotation: rot,
                half: Vec3A::new(s.rest_half.x * sx, s.rest_half.y * sy, s.rest_half.z),
            }
        }));
    }
}
