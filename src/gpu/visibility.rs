//! GPU visibility (`visibility.wgsl`), mirroring [`crate::features::visibility::compute`]:
//! the scene's binary BVH is built on the CPU with obvhs and uploaded as Pod arrays, the
//! traversal is ours, in WGSL.

use super::{groups, Gpu, Kernel};
use crate::subject::mesh::{Mesh, Posed};
use obvhs::bvh2::node::Bvh2Node;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

/// Keep in sync with `Params` in visibility.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VisParams {
    pub vertices: u32,
    pub dirs: u32,
    pub stride: u32,
    pub eps: f32,
}
const _: () = assert!(std::mem::size_of::<VisParams>() == 16);

/// obvhs's node as the shader reads it (`Node` in visibility.wgsl): box min and max as
/// vec4s, then prim_count, first_index and two words obvhs keeps for itself.
const _: () = assert!(std::mem::size_of::<Bvh2Node>() == 48);

/// The scene's triangles in a binary BVH, ready to upload.
#[derive(Default)]
pub struct GpuBvh {
    pub nodes: Vec<Bvh2Node>,
    /// Corners (xyz, 0) of each triangle in BVH primitive order.
    pub corners: Vec<[f32; 4]>,
}

impl GpuBvh {
    /// Build over the posed coarse meshes of every hand in the scene (as `SceneBvh::build`).
    pub fn build(hands: &[(&Mesh, &Posed)]) -> GpuBvh {
        let mut tris = Vec::new();
        for (mesh, posed) in hands {
            tris.extend(mesh.triangles.iter().map(|t| Triangle {
                v0: posed.positions[t[0] as usize],
                v1: posed.positions[t[1] as usize],
                v2: posed.positions[t[2] as usize],
            }));
        }
        let mut dt = Duration::ZERO;
        let bvh = obvhs::bvh2::builder::build_bvh2_from_tris(&tris, BvhBuildParams::very_fast_build(), &mut dt);
        let c = |v: glam::Vec3A| [v.x, v.y, v.z, 0.0];
        let corners = bvh
            .primitive_indices
            .iter()
            .flat_map(|&i| {
                let t = &tris[i as usize];
                [c(t.v0), c(t.v1), c(t.v2)]
            })
            .collect();
        GpuBvh { nodes: bvh.nodes, corners }
    }
}

/// The visibility pass of one hand: writes `stride` u32 words per vertex into the shading
/// pass's visibility buffer.
pub struct VisPass {
    pub vertices: usize,
    pub params: wgpu::Buffer,
    pub dirs: wgpu::Buffer,
    pub nodes: wgpu::Buffer,
    pub corners: wgpu::Buffer,
    pub stride: usize,
    bind: wgpu::BindGroup,
    max_nodes: usize,
    max_tris: usize,
}

impl VisPass {
    /// `max_tris`: the most scene triangles a frame may hold (all hands); `max_dirs`: the
    /// most visibility directions.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        kernel: &Kernel,
        positions: &wgpu::Buffer,
        normals: &wgpu::Buffer,
        dup_of: &[u32],
        vis: &wgpu::Buffer,
        max_tris: usize,
        max_dirs: usize,
    ) -> VisPass {
        let vertices = dup_of.len();
        let params = gpu.storage_uniform("vis params", 16);
        let dup = gpu.upload("dup_of", dup_of);
        let dirs = gpu.storage("vis directions", (max_dirs * 16) as u64);
        // A pre-split build may reference a triangle from several leaves: room for twice.
        let max_nodes = 4 * max_tris;
        let nodes = gpu.storage("bvh nodes", (max_nodes * 48) as u64);
        let corners = gpu.storage("bvh triangles", (2 * max_tris * 48) as u64);
        let bind = kernel.bind(gpu, &[&params, positions, normals, &dup, &dirs, &nodes, &corners, vis]);
        VisPass { vertices, params, dirs, nodes, corners, stride: 0, bind, max_nodes, max_tris: 2 * max_tris }
    }

    /// Queue the frame's BVH, directions and ray offset.
    pub fn set(&mut self, gpu: &Gpu, bvh: &GpuBvh, dirs: &[glam::Vec3A], eps: f32) -> Result<(), super::GpuError> {
        if bvh.nodes.len() > self.max_nodes || bvh.corners.len() / 3 > self.max_tris || bvh.nodes.is_empty() {
            return Err(super::GpuError::Validation(format!(
                "a BVH of {} nodes and {} triangles; the visibility pass holds 1..={} and {}",
                bvh.nodes.len(),
                bvh.corners.len() / 3,
                self.max_nodes,
                self.max_tris
            )));
        }
        self.stride = dirs.len().div_ceil(64) * 2;
        let p = VisParams { vertices: self.vertices as u32, dirs: dirs.len() as u32, stride: self.stride as u32, eps };
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        let d: Vec<[f32; 4]> = dirs.iter().map(|d| [d.x, d.y, d.z, 0.0]).collect();
        gpu.queue.write_buffer(&self.dirs, 0, bytemuck::cast_slice(&d));
        gpu.queue.write_buffer(&self.nodes, 0, bytemuck::cast_slice(&bvh.nodes));
        gpu.queue.write_buffer(&self.corners, 0, bytemuck::cast_slice(&bvh.corners));
        Ok(())
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.vertices * self.stride, 64));
    }
}

pub const SOURCE: &str = include_str!("visibility.wgsl");
