//! GPU physics-only texel colour (`physics_colour.wgsl`), mirroring
//! [`crate::frame::physics_colour`].

use super::{groups, Gpu, Kernel};
use crate::frame::HandTier;

/// Keep in sync with `Params` in physics_colour.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ColourParams {
    pub texels: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<ColourParams>() == 16);

/// Keep in sync with `Material` in physics_colour.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TexelMaterial {
    pub albedo: [f32; 4],
    pub spec_weight: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<TexelMaterial>() == 32);

pub fn materials(ht: &HandTier) -> Vec<TexelMaterial> {
    ht.albedo
        .iter()
        .zip(&ht.spec_weight)
        .map(|(a, w)| TexelMaterial { albedo: [a[0], a[1], a[2], 0.0], spec_weight: [w[0], w[1], w[2], 0.0] })
        .collect()
}

/// The colour pass of one hand: materials resident, colour out (vec4 per texel).
pub struct ColourPass {
    pub texels: usize,
    pub colour: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl ColourPass {
    pub fn new(gpu: &Gpu, kernel: &Kernel, ht: &HandTier, planes: &wgpu::Buffer) -> ColourPass {
        let texels = ht.albedo.len();
        let params = gpu.uniform("colour params", &ColourParams { texels: texels as u32, pad: [0; 3] });
        let mats = gpu.upload("texel materials", &materials(ht));
        let colour = gpu.storage("texel colour", (texels * 16) as u64);
        let bind = kernel.bind(gpu, &[&params, &mats, planes, &colour]);
        ColourPass { texels, colour, bind }
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.texels, 64));
    }
}

pub const SOURCE: &str = include_str!("physics_colour.wgsl");
