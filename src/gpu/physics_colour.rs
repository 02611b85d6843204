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

/// Keep in sync with `Material` in physics_colour.wgsl and infer.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TexelMaterial {
    /// Linear albedo; w: the GGX roughness.
    pub albedo: [f32; 4],
    /// The lobe blend; w: 1 where the blend is scaled by E(n·v, r) (the tier's base), 0 where
    /// it holds F0 already (the base of 12-plane students).
    pub spec_weight: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<TexelMaterial>() == 32);

/// The texel materials of a base: `view` the tier's ([`crate::frame::physics_colour`]),
/// otherwise the previous one (F0 × half-vector blend).
pub fn materials_of(
    albedo: &[[f32; 3]],
    roughness: &[f32],
    lobe: &[[f32; 3]],
    spec_weight: &[[f32; 3]],
    view: bool,
) -> Vec<TexelMaterial> {
    let w = if view { lobe } else { spec_weight };
    albedo
        .iter()
        .zip(roughness)
        .zip(w)
        .map(|((a, r), w)| TexelMaterial {
            albedo: [a[0], a[1], a[2], *r],
            spec_weight: [w[0], w[1], w[2], if view { 1.0 } else { 0.0 }],
        })
        .collect()
}

pub fn materials(ht: &HandTier) -> Vec<TexelMaterial> {
    materials_of(&ht.albedo, &ht.roughness, &ht.lobe, &ht.spec_weight, true)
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
        let lut = gpu.upload("specular albedo", ht.specular_albedo.table());
        let bind = kernel.bind(gpu, &[&params, &mats, planes, &colour, &lut]);
        ColourPass { texels, colour, bind }
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.texels, 64));
    }
}

pub const SOURCE: &str = include_str!("physics_colour.wgsl");
