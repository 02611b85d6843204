//! GPU diffuse and specular shading (`shading.wgsl`), mirroring
//! [`crate::features::shading::shade`].

use super::{groups, Gpu, Kernel};
use crate::features::shading::ShadingGrid;
use crate::features::visibility::{VisDirections, Visibility};
use crate::features::{PLANES, SHININESS};

/// Keep in sync with `Params` in shading.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadeParams {
    pub eye: [f32; 4],
    pub norm: [f32; 4],
    pub count: u32,
    pub cells: u32,
    pub ns: u32,
    pub vis_words: u32,
    pub reach_cos: f32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<ShadeParams>() == 64);

/// One light-grid cell. Keep in sync with `Cell` in shading.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadeCell {
    pub dir: [f32; 4],
    /// E_m ω_m rgb; the fourth float holds the cell's visibility direction as u32 bits.
    pub weight: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<ShadeCell>() == 32);

/// The grid's cells in the shader's layout; `vis` maps each cell to its visibility direction.
pub fn cells(grid: &ShadingGrid, vis: Option<&VisDirections>, out: &mut Vec<ShadeCell>) {
    out.clear();
    out.extend(grid.dirs.iter().zip(&grid.weight).enumerate().map(|(m, (d, w))| {
        let vd = vis.map_or(0, |v| v.of_cell[m] as u32);
        ShadeCell { dir: [d.x, d.y, d.z, 0.0], weight: [w[0], w[1], w[2], f32::from_bits(vd)] }
    }));
}

/// The grid's specular sub-directions as vec4s, each with its share of its cell's light in w.
pub fn sub_dirs(grid: &ShadingGrid) -> Vec<[f32; 4]> {
    grid.sub_dirs.iter().zip(&grid.sub_share).map(|(d, s)| [d.x, d.y, d.z, *s]).collect()
}

/// Visibility bits as u32 words (each u64 word as its low, then high half).
pub fn vis_words(vis: &Visibility, out: &mut Vec<u32>) {
    out.clear();
    out.extend(vis.bits.iter().flat_map(|w| [*w as u32, (*w >> 32) as u32]));
}

/// `vis_words`: u32 visibility words per vertex (0: visibility off).
pub fn params(grid: &ShadingGrid, vis_words: usize, eye: glam::Vec3A, count: usize) -> ShadeParams {
    let norm = SHININESS.map(|a| (a + 1.0) / std::f32::consts::TAU);
    ShadeParams {
        eye: [eye.x, eye.y, eye.z, 0.0],
        norm: [norm[0], norm[1], norm[2], 0.0],
        count: count as u32,
        cells: grid.dirs.len() as u32,
        ns: grid.ns as u32,
        vis_words: vis_words as u32,
        reach_cos: grid.reach_cos,
        pad: [0; 3],
    }
}

/// The shading pass over one hand's posed vertices, writing `PLANES` floats per vertex.
pub struct ShadePass {
    pub count: usize,
    pub params: wgpu::Buffer,
    pub features: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl ShadePass {
    /// `cells`, `sub_dirs` and `vis` are shared per frame (see [`cells`], [`sub_dirs`],
    /// [`vis_words`]); positions and normals come from the skinning pass.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        kernel: &Kernel,
        count: usize,
        positions: &wgpu::Buffer,
        normals: &wgpu::Buffer,
        cells: &wgpu::Buffer,
        sub_dirs: &wgpu::Buffer,
        vis: &wgpu::Buffer,
    ) -> ShadePass {
        let params = gpu.storage_uniform("shade params", std::mem::size_of::<ShadeParams>() as u64);
        let features = gpu.storage("vertex features", (count * PLANES * 4) as u64);
        let bind = kernel.bind(gpu, &[&params, positions, normals, cells, sub_dirs, vis, &features]);
        ShadePass { count, params, features, bind }
    }

    pub fn set_params(&self, gpu: &Gpu, p: &ShadeParams) {
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(p));
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.count, 64));
    }
}

pub const SOURCE: &str = include_str!("shading.wgsl");
