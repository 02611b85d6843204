//! GPU tone mapping (`encode.wgsl`), mirroring [`crate::encode::tonemap_rgba8`]: the frame
//! leaves the device as encode-ready RGBA8.

use super::{groups, Gpu, Kernel};
use crate::encode::ToneMap;

/// Keep in sync with `Params` in encode.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ToneParams {
    pub pixels: u32,
    pub filmic: u32,
    pub scale: f32,
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<ToneParams>() == 16);

pub fn params(tm: ToneMap, pixels: usize) -> ToneParams {
    ToneParams { pixels: pixels as u32, filmic: tm.filmic as u32, scale: 2f32.powf(tm.exposure), pad: 0 }
}

/// The tone-mapping pass over an image of `pixels` premultiplied RGBA f32 (vec4 each).
pub struct TonePass {
    pub pixels: usize,
    capacity: usize,
    pub params: wgpu::Buffer,
    pub rgba8: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

impl TonePass {
    pub fn new(gpu: &Gpu, kernel: &Kernel, pixels: usize, rgba: &wgpu::Buffer) -> TonePass {
        let params = gpu.storage_uniform("tone params", 16);
        let rgba8 = gpu.storage("rgba8", (pixels * 4) as u64);
        let bind = kernel.bind(gpu, &[&params, rgba, &rgba8]);
        TonePass { pixels, capacity: pixels, params, rgba8, bind }
    }

    /// Queue the tone map for an image of `pixels` (at most the pass's capacity).
    pub fn set(&mut self, gpu: &Gpu, tm: ToneMap, pixels: usize) {
        self.pixels = pixels.min(self.capacity);
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&params(tm, self.pixels)));
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.pixels, 64));
    }
}

pub const SOURCE: &str = include_str!("encode.wgsl");
