//! The sharp lights on the device ([`crate::features::sharp`], the `sharp` knob): per hand,
//! its texel points (interpolated on the CPU, as the CPU backend does, and uploaded) traced
//! toward the sharp lights by the visibility pass against the frame's sharp bins, shaded over
//! the sharp cells alone by the shading pass, and added to the UV planes (`sharp.wgsl`).

use super::shading::{ShadeCell, ShadePass};
use super::visibility::{SceneBins, VisPass};
use super::{groups, Gpu, GpuError, Kernel};
use crate::features::sharp::{SharpLights, MAX_SHARP};
use crate::features::PLANES;
use crate::subject::mesh::Posed;
use glam::Vec3A;

/// Keep in sync with `Params` in sharp.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SharpParams {
    pub texels: u32,
    pub pad: [u32; 3],
}

/// One hand's sharp-light passes over its texels.
pub struct SharpPass {
    pub texels: usize,
    positions: wgpu::Buffer,
    normals: wgpu::Buffer,
    cells: wgpu::Buffer,
    sub_dirs: wgpu::Buffer,
    pub vis: wgpu::Buffer,
    vis_pass: VisPass,
    pub shade: ShadePass,
    bind: wgpu::BindGroup,
    staging: Vec<[f32; 4]>,
    cell_buf: Vec<ShadeCell>,
}

impl SharpPass {
    /// Buffers for `texels` texels whose terms go into `planes` (the projection pass's).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        kernels: (&Kernel, &Kernel, &Kernel),
        bins: &SceneBins,
        texels: usize,
        max_sub: usize,
        planes: &wgpu::Buffer,
    ) -> SharpPass {
        let (visibility, shading, add) = kernels;
        let positions = gpu.storage("texel points", (texels * 16) as u64);
        let normals = gpu.storage("texel normals", (texels * 16) as u64);
        let cells = gpu.storage("sharp cells", (MAX_SHARP * 32) as u64);
        let sub_dirs = gpu.storage("sharp sub-directions", (MAX_SHARP * max_sub * 16) as u64);
        // At most MAX_SHARP ≤ 64 directions: one u64 word, two u32 words per texel.
        let vis = gpu.storage("texel visibility", (texels * 2 * 4) as u64);
        let identity: Vec<u32> = (0..texels as u32).collect();
        let vis_pass = VisPass::new(gpu, visibility, bins, &positions, &normals, &identity, &vis);
        let shade = ShadePass::new(gpu, shading, texels, &positions, &normals, &cells, &sub_dirs, &vis);
        let params = gpu.uniform("sharp params", &SharpParams { texels: texels as u32, pad: [0; 3] });
        let bind = add.bind(gpu, &[&params, &shade.features, planes]);
        SharpPass {
            texels,
            positions,
            normals,
            cells,
            sub_dirs,
            vis,
            vis_pass,
            shade,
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
        if lights.grid.ns > 1 {
            let sub = super::shading::sub_dirs(&lights.grid);
            gpu.queue.write_buffer(&self.sub_dirs, 0, bytemuck::cast_slice(&sub));
        }
        self.vis_pass.set(gpu, bins, eps);
        let words = self.vis_pass.stride;
        self.shade.set_params(gpu, &super::shading::params(&lights.grid, words, eye, self.texels));
        Ok(())
    }

    /// Record the trace, the shading over the sharp cells and the addition to the planes.
    pub fn record(&self, kernels: (&Kernel, &Kernel, &Kernel), pass: &mut wgpu::ComputePass<'_>) {
        let (visibility, shading, add) = kernels;
        self.vis_pass.record(visibility, pass);
        self.shade.record(shading, pass);
        add.dispatch(pass, &self.bind, groups(self.texels, 64));
    }

    /// The texels' features over the sharp cells (tests).
    pub fn read_features(&self, gpu: &Gpu) -> Result<Vec<[f32; PLANES]>, GpuError> {
        gpu.read(&self.shade.features, self.texels)
    }
}

pub const SOURCE: &str = include_str!("sharp.wgsl");
