//! The sharp lights on the device ([`crate::features::sharp`], the `sharp` knob): per hand,
//! its texel points (interpolated on the CPU, as the CPU backend does, and uploaded) traced
//! toward the sharp lights by the visibility pass against the frame's sharp bins, then shaded
//! by the path tracer's BRDF over the sharp cells and added to the UV planes (`sharp.wgsl`).

use super::shading::ShadeCell;
use super::visibility::{SceneBins, VisPass};
use super::{groups, Gpu, GpuError, Kernel};
use crate::features::sharp::{SharpLights, MAX_SHARP};
use crate::frame::HandTier;
use crate::subject::mesh::Posed;
use glam::Vec3A;

/// Keep in sync with `Params` in sharp.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SharpParams {
    pub eye: [f32; 4],
    pub texels: u32,
    pub cells: u32,
    pub ns: u32,
    pub vis_words: u32,
    pub f0: f32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<SharpParams>() == 48);

/// One hand's sharp-light passes over its texels.
pub struct SharpPass {
    pub texels: usize,
    f0: f32,
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    cells: wgpu::Buffer,
    sub_dirs: wgpu::Buffer,
    pub vis: wgpu::Buffer,
    vis_pass: VisPass,
    params: wgpu::Buffer,
    bind: wgpu::BindGroup,
    staging: Vec<[f32; 4]>,
    cell_buf: Vec<ShadeCell>,
}

impl SharpPass {
    /// Buffers for the texels of `ht` whose terms go into `planes` (the projection pass's).
    pub fn new(
        gpu: &Gpu,
        kernels: (&Kernel, &Kernel),
        bins: &SceneBins,
        ht: &HandTier,
        max_sub: usize,
        planes: &wgpu::Buffer,
    ) -> SharpPass {
        let (visibility, shade) = kernels;
        let texels = ht.table.res * ht.table.res;
        let positions = gpu.storage("texel points", (texels * 16) as u64);
        let normals = gpu.storage("texel normals", (texels * 16) as u64);
        let cells = gpu.storage("sharp cells", (MAX_SHARP * 32) as u64);
        let sub_dirs = gpu.storage("sharp sub-directions", (MAX_SHARP * max_sub * 16) as u64);
        // At most MAX_SHARP ≤ 64 directions: one u64 word, two u32 words per texel.
        let vis = gpu.storage("texel visibility", (texels * 2 * 4) as u64);
        let identity: Vec<u32> = (0..texels as u32).collect();
        let vis_pass = VisPass::new(gpu, visibility, bins, &positions, &normals, &identity, &vis);
        let params = gpu.storage_uniform("sharp params", std::mem::size_of::<SharpParams>() as u64);
        // Per texel: the roughness E(μ, r) is read at, then the lobe's (footprint-widened).
        let roughness: Vec<f32> = ht.roughness.iter().zip(&ht.lobe_roughness).flat_map(|(&r, &l)| [r, l]).collect();
        let roughness = gpu.upload("texel roughness", &roughness);
        let lut = gpu.upload("specular albedo", ht.specular_albedo.table());
        let bind = shade.bind(gpu, &[&params, &positions, &normals, &cells, &sub_dirs, &vis, &roughness, &lut, planes]);
        SharpPass {
            texels,
            f0: ht.f0,
            positions,
            normals,
            cells,
            sub_dirs,
            vis,
            vis_pass,
            params,
            bind,
            staging: Vec::new(),
            cell_buf: Vec::new(),
        }
    }

    /// Queue a frame's sharp lights: the texel points (`texels`, from
    /// [`crate::features::sharp::texel_points`]), the cells and the eye; `bins` must be set
    /// along `lights.dirs`.
    pub fn set(
        &mut self,
        gpu: &Gpu,
        lights: &SharpLights,
        texels: &Posed,
        bins: &SceneBins,
        eps: f32,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        if texels.positions.len() != self.texels {
            let got = texels.positions.len();
            return Err(GpuError::Mismatch { what: "texel points", expected: self.texels, got });
        }
        if lights.dirs.dirs.len() != bins.scene.dirs as usize {
            let (expected, got) = (bins.scene.dirs as usize, lights.dirs.dirs.len());
            return Err(GpuError::Mismatch { what: "sharp directions against the bins'", expected, got });
        }
        for (buf, v, w) in [(&self.positions, &texels.positions, 1.0), (&self.normals, &texels.normals, 0.0)] {
            self.staging.clear();
            self.staging.extend(v.iter().map(|p| [p.x, p.y, p.z, w]));
            gpu.queue.write_buffer(buf, 0, bytemuck::cast_slice(&self.staging));
        }
        super::shading::cells(&lights.grid, Some(&lights.dirs), &mut self.cell_buf);
        gpu.queue.write_buffer(&self.cells, 0, bytemuck::cast_slice(&self.cell_buf));
        let ns = if lights.grid.sub_dirs.is_empty() { 1 } else { lights.grid.ns };
        if ns > 1 {
            let sub = super::shading::sub_dirs(&lights.grid);
            gpu.queue.write_buffer(&self.sub_dirs, 0, bytemuck::cast_slice(&sub));
        }
        self.vis_pass.set(gpu, bins, eps);
        let p = SharpParams {
            eye: [eye.x, eye.y, eye.z, 0.0],
            texels: self.texels as u32,
            cells: lights.grid.dirs.len() as u32,
            ns: ns as u32,
            vis_words: self.vis_pass.stride as u32,
            f0: self.f0,
            pad: [0; 3],
        };
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        Ok(())
    }

    /// Record the trace, then the shading over the sharp cells into the planes.
    pub fn record(&self, kernels: (&Kernel, &Kernel), pass: &mut wgpu::ComputePass<'_>) {
        let (visibility, shade) = kernels;
        self.vis_pass.record(visibility, pass);
        shade.dispatch(pass, &self.bind, groups(self.texels, 64));
    }
}

pub const SOURCE: &str = include_str!("sharp.wgsl");
