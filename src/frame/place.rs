//! Primitive placement and voxel fill: the posed primitives of every hand in a frame, the
//! frustum culling, and the march scene's voxels (colour of each voxel's surface texel and its
//! density). The CPU march reads the filled scene; the GPU path uploads the placement.

use super::Prepared;
use crate::camera::Camera;
use crate::mvp::march::MarchScene;
use crate::subject::mesh::Posed;
use crate::subject::primitives::PrimitivePose;
use rayon::prelude::*;

/// Buffers of one frame's march scene, reused frame to frame.
#[derive(Default)]
pub struct MarchBuffers {
    pub scene: MarchScene,
    /// Primitive poses per hand of the last fill (in the order of `hands`), culled ones too.
    pub prims: Vec<Vec<PrimitivePose>>,
    /// Voxel offset of each hand's first primitive (meaningful when nothing was culled).
    pub offsets: Vec<usize>,
    /// Primitives of the last fill outside every view: neither filled nor marched.
    pub culled: usize,
    /// Kept primitives: pose, first voxel, occupied local box.
    pub poses: Vec<(PrimitivePose, u32, [glam::Vec3A; 2])>,
    /// (hand k, primitive j) of each kept primitive, in voxel order.
    pub kept: Vec<(u32, u32)>,
    sizes: Vec<f32>,
}

/// World bounds of the occupied local box [lo, hi] ⊂ [−1, 1]³ of a posed primitive.
pub fn occupied_world_bounds(p: &PrimitivePose, lo: glam::Vec3A, hi: glam::Vec3A) -> (glam::Vec3A, glam::Vec3A) {
    let (_, aabb) = crate::mvp::march::MarchPrim::from_pose(p, 0, lo, hi);
    (aabb.min, aabb.max)
}

/// Place the hands' primitives (from their posed meshes) and fill every voxel with
/// (colour of its surface texel, density); `colour[k] = None` leaves colour 0 (opacity-only
/// scenes, e.g. for shadow rays). With `views` given, primitives outside every one of those
/// cameras' frusta are left out (not filled, not in the BVH; `buf.culled` counts them); an
/// empty `views` keeps all (shadow rays start anywhere). Returns the median voxel size
/// (metres) over all primitives, culled or not, the march step unit: boxes at cap poles are
/// far smaller than the rest and would otherwise force a tiny step.
pub fn fill_march_scene(
    prepared: &Prepared,
    hands: &[usize],
    posed: &[&Posed],
    colour: &[Option<&[[f32; 3]]>],
    views: &[Camera],
    buf: &mut MarchBuffers,
) -> f32 {
    let voxel_size = place_march_prims(prepared, hands, posed, views, buf);
    let per = prepared.hands[0].volumes.per_prim();
    if buf.scene.voxels != prepared.spec.voxels {
        buf.scene = MarchScene::new(prepared.spec.voxels);
    }
    buf.scene.data.resize(buf.kept.len() * per, [0.0; 4]);
    let kept = &buf.kept;
    buf.scene.data.par_chunks_mut(per).zip(kept.par_iter()).for_each(|(dst, &(k, j))| {
        let ht = &prepared.hands[hands[k as usize]];
        let col = colour[k as usize];
        let v0 = j as usize * per;
        let texel = &ht.volumes.surface_texel[v0..v0 + per];
        let density = &ht.volumes.density[v0..v0 + per];
        for ((d, &t), &s) in dst.iter_mut().zip(texel).zip(density) {
            let c = col.map_or([0.0; 3], |c| c[t as usize]);
            *d = [c[0], c[1], c[2], s];
        }
    });
    buf.scene.set_prims(buf.poses.iter().copied());
    voxel_size
}

/// The placement half of [`fill_march_scene`]: pose every primitive, keep those inside some
/// view (all when `views` is empty) in `buf.kept` and `buf.poses` (with their voxel offsets
/// in kept order), and return the median voxel size over all primitives.
pub fn place_march_prims(
    prepared: &Prepared,
    hands: &[usize],
    posed: &[&Posed],
    views: &[Camera],
    buf: &mut MarchBuffers,
) -> f32 {
    let subject = &prepared.subject;
    let per = prepared.hands[0].volumes.per_prim();
    buf.prims.resize_with(hands.len(), Vec::new);
    buf.offsets.clear();
    buf.kept.clear();
    buf.sizes.clear();
    for (k, &i) in hands.iter().enumerate() {
        let ht = &prepared.hands[i];
        ht.layout.pose(&subject.hands[i].coarse, posed[k], &mut buf.prims[k]);
        buf.offsets.push(buf.kept.len() * per);
        for (j, p) in buf.prims[k].iter().enumerate() {
            buf.sizes
                .push((0..3).map(|a| 2.0 * p.half[a] / prepared.spec.voxels[a] as f32).fold(f32::INFINITY, f32::min));
            let [lo, hi] = ht.volumes.occupied[j];
            let (wlo, whi) = occupied_world_bounds(p, lo, hi);
            if views.is_empty() || views.iter().any(|c| c.sees_box(wlo, whi)) {
                buf.kept.push((k as u32, j as u32));
            }
        }
    }
    let total_prims = buf.sizes.len();
    buf.culled = total_prims - buf.kept.len();
    buf.poses.clear();
    for (n, &(k, j)) in buf.kept.iter().enumerate() {
        let ht = &prepared.hands[hands[k as usize]];
        buf.poses.push((buf.prims[k as usize][j as usize], (n * per) as u32, ht.volumes.occupied[j as usize]));
    }
    let mid = total_prims / 2;
    if total_prims == 0 {
        1.0
    } else {
        *buf.sizes.select_nth_unstable_by(mid, f32::total_cmp).1
    }
}
