//! GPU UV projection (`projection.wgsl`), mirroring [`crate::features::projection::project`].

use super::{groups, Gpu, Kernel};
use crate::features::PLANES;
use crate::subject::atlas::TexelTable;
use crate::subject::mesh::Mesh;

/// Keep in sync with `Params` in projection.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ProjectParams {
    pub texels: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<ProjectParams>() == 16);

/// One texel of the table. Keep in sync with `Texel` in projection.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TexelEntry {
    pub tri: u32,
    pub bary: [f32; 3],
}
const _: () = assert!(std::mem::size_of::<TexelEntry>() == 16);

pub fn table_entries(table: &TexelTable) -> Vec<TexelEntry> {
    table.tri.iter().zip(&table.bary).map(|(&tri, &bary)| TexelEntry { tri, bary }).collect()
}

/// The projection pass of one hand: table and triangles resident, planes out
/// ([`PLANES`] × res² f32).
pub struct ProjectPass {
    pub texels: usize,
    pub planes: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl ProjectPass {
    pub fn new(gpu: &Gpu, kernel: &Kernel, mesh: &Mesh, table: &TexelTable, features: &wgpu::Buffer) -> ProjectPass {
        let texels = table.res * table.res;
        let params = gpu.uniform("project params", &ProjectParams { texels: texels as u32, pad: [0; 3] });
        let entries = gpu.upload("texel table", &table_entries(table));
        let tris: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let triangles = gpu.upload("triangles", &tris);
        let planes = gpu.storage("uv planes", (texels * PLANES * 4) as u64);
        let bind = kernel.bind(gpu, &[&params, &entries, &triangles, features, &planes]);
        ProjectPass { texels, planes, bind }
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.texels, 64));
    }
}

pub const SOURCE: &str = include_str!("projection.wgsl");
