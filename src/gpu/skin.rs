//! GPU linear blend skinning (`skin.wgsl`), mirroring [`crate::subject::mesh::skin`].

use super::{groups, Gpu, Kernel};
use crate::subject::mesh::Mesh;
use glam::Affine3A;

/// One rest vertex as the shader reads it. Keep in sync with `SkinVertex` in skin.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SkinVertex {
    pub position: [f32; 4],
    pub normal: [f32; 4],
    pub joints: [u32; 4],
    pub weights: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<SkinVertex>() == 64);

/// Keep in sync with `Params` in skin.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SkinParams {
    pub count: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<SkinParams>() == 16);

/// The rest vertices of `mesh` in the shader's layout.
pub fn rest_vertices(mesh: &Mesh) -> Vec<SkinVertex> {
    (0..mesh.vertex_count())
        .map(|i| {
            let p = mesh.positions[i];
            let n = mesh.normals[i];
            SkinVertex {
                position: [p.x, p.y, p.z, 1.0],
                normal: [n.x, n.y, n.z, 0.0],
                joints: mesh.joints[i].map(u32::from),
                weights: mesh.weights[i],
            }
        })
        .collect()
}

/// Joint transforms as the shader's 4×4 columns (3×3 part, then translation).
pub fn matrix_columns(m: &[Affine3A], out: &mut Vec<[[f32; 4]; 4]>) {
    out.clear();
    out.extend(m.iter().map(|a| {
        let c = |v: glam::Vec3A, w: f32| [v.x, v.y, v.z, w];
        [c(a.matrix3.x_axis, 0.0), c(a.matrix3.y_axis, 0.0), c(a.matrix3.z_axis, 0.0), c(a.translation, 1.0)]
    }));
}

/// The skinning pass of one mesh: its rest vertices resident, posed positions and normals
/// (vec4 each) written to `positions` and `normals`.
pub struct SkinPass {
    pub count: usize,
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub matrices: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl SkinPass {
    pub fn new(gpu: &Gpu, kernel: &Kernel, mesh: &Mesh, joints: usize) -> SkinPass {
        let count = mesh.vertex_count();
        let rest = gpu.upload("skin rest", &rest_vertices(mesh));
        let params = gpu.uniform("skin params", &SkinParams { count: count as u32, pad: [0; 3] });
        let matrices = gpu.storage("skin matrices", (joints * 64) as u64);
        let positions = gpu.storage("posed positions", (count * 16) as u64);
        let normals = gpu.storage("posed normals", (count * 16) as u64);
        let bind = kernel.bind(gpu, &[&params, &rest, &matrices, &positions, &normals]);
        SkinPass { count, positions, normals, matrices, bind }
    }

    /// Queue this frame's joint transforms (columns from [`matrix_columns`]).
    pub fn set_matrices(&self, gpu: &Gpu, cols: &[[[f32; 4]; 4]]) {
        gpu.queue.write_buffer(&self.matrices, 0, bytemuck::cast_slice(cols));
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.count, 64));
    }
}

pub const SOURCE: &str = include_str!("skin.wgsl");
