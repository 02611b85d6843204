//! GPU voxel fill (`fill.wgsl`) and ray marching (`march.wgsl`), mirroring
//! [`crate::frame::fill_march_scene`] and [`crate::mvp::march::march`]. Primitive placement
//! and each view's screen-tile bins of the boxes ([`ViewBins`], the CPU march's own) are
//! built on the CPU and uploaded; the voxels never leave the device. (Rays from anywhere,
//! the GPU teacher's shadow rays, traverse a BVH instead, as on the CPU: `march_ray` in
//! march.wgsl.)

use super::{bind_entry, groups, Gpu, GpuError, Kernel};
use crate::camera::Camera;
use crate::frame::{HandTier, MarchBuffers};
use crate::mvp::march::{MarchPrim, ViewBins};

/// Keep in sync with `Prim` in march.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuPrim {
    /// The box's centre, then in `w` u₀ ([`MarchPrim::bend_box`]).
    pub center: [f32; 4],
    /// The world→local columns, then in `w` u₁, v₀ and v₁.
    pub cols: [[f32; 4]; 3],
    /// Occupied local box; `lo[3]` holds the first voxel's index in its hand's voxel buffer
    /// and `hi[3]` that buffer (0 or 1), as u32 bits.
    pub lo: [f32; 4],
    pub hi: [f32; 4],
    /// The bend's coefficients c₀…c₃, then c₄, c₅ and the rest voxels' occupied z range
    /// ([`MarchPrim::bend`], [`MarchPrim::rest_z`]).
    pub bend: [[f32; 4]; 2],
}
const _: () = assert!(std::mem::size_of::<GpuPrim>() == 128);

impl GpuPrim {
    /// `m.offset` already local to voxel buffer `hand`.
    pub fn new(m: &MarchPrim, hand: u32) -> GpuPrim {
        let v = |a: glam::Vec3A| [a.x, a.y, a.z, 0.0];
        let mut lo = v(m.lo);
        lo[3] = f32::from_bits(m.offset);
        let mut hi = v(m.hi);
        hi[3] = f32::from_bits(hand);
        let (c, [u0, u1, v0, v1]) = (m.bend, m.bend_box);
        let w = |a: glam::Vec3A, w: f32| [a.x, a.y, a.z, w];
        GpuPrim {
            center: w(m.center, u0),
            cols: [w(m.inv.x_axis, u1), w(m.inv.y_axis, v0), w(m.inv.z_axis, v1)],
            lo,
            hi,
            bend: [[c[0], c[1], c[2], c[3]], [c[4], c[5], m.rest_z[0], m.rest_z[1]]],
        }
    }
}

/// Keep in sync with `Camera` in march.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MarchCamera {
    pub origin: [f32; 4],
    pub axes: [[f32; 4]; 3],
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub width: u32,
    pub height: u32,
    pub step: f32,
    pub t_min: f32,
    pub voxels: [u32; 3],
    /// Whether the BVH (`march_ray`'s) holds any box.
    pub has_prims: u32,
    /// Screen tiles per row of the view's bins (the camera march's).
    pub tiles_x: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<MarchCamera>() == 128);

/// Keep in sync with `Params` in fill.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FillParams {
    pub count: u32,
    pub per: u32,
    pub dst: u32,
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<FillParams>() == 16);

/// The frame's primitives for the device: kept primitives (as uploaded, and as the CPU's
/// march sees them, which the views' tiles are binned from), and per hand the kept layout
/// indices (in voxel order).
#[derive(Default)]
pub struct GpuPrims {
    pub prims: Vec<GpuPrim>,
    pub march: Vec<MarchPrim>,
    pub kept: Vec<Vec<u32>>,
}

impl GpuPrims {
    /// From a placement ([`crate::frame::place_march_prims`]) of the prepared hands
    /// `hands` (scene order); each hand's voxels go to buffer `hands[k]`.
    pub fn build(buf: &MarchBuffers, hands: &[usize]) -> GpuPrims {
        let mut march = Vec::with_capacity(buf.poses.len());
        let mut prims = Vec::with_capacity(buf.poses.len());
        for ((p, offset, [lo, hi]), &(k, _)) in buf.poses.iter().zip(&buf.kept) {
            let local = *offset - buf.offsets[k as usize] as u32;
            let (m, _) = MarchPrim::from_pose(p, local, *lo, *hi);
            prims.push(GpuPrim::new(&m, hands[k as usize] as u32));
            march.push(m);
        }
        let mut kept = vec![Vec::new(); hands.len()];
        for &(k, j) in &buf.kept {
            kept[k as usize].push(j);
        }
        GpuPrims { prims, march, kept }
    }
}

/// One hand's voxel fill into the frame's voxel buffer.
pub struct FillPass {
    pub params: wgpu::Buffer,
    pub kept: wgpu::Buffer,
    count: usize,
    bind: wgpu::BindGroup,
}

impl FillPass {
    pub fn new(gpu: &Gpu, kernel: &Kernel, ht: &HandTier, colour: &wgpu::Buffer, voxels: &wgpu::Buffer) -> FillPass {
        let prims = ht.layout.slots.len();
        let params = gpu.storage_uniform("fill params", 16);
        let kept = gpu.storage("kept primitives", (prims * 4) as u64);
        let texel = gpu.upload("surface texels", &ht.volumes.surface_texel);
        let density = gpu.upload("densities", &ht.volumes.density);
        let bind = kernel.bind(gpu, &[&params, &kept, &texel, &density, colour, voxels]);
        FillPass { params, kept, count: 0, bind }
    }

    /// Queue this hand's kept primitives, written from voxel `dst` of its buffer on.
    pub fn set(&mut self, gpu: &Gpu, kept: &[u32], per: usize, dst: usize) {
        self.count = kept.len() * per;
        let p = FillParams { count: self.count as u32, per: per as u32, dst: dst as u32, pad: 0 };
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        if !kept.is_empty() {
            gpu.queue.write_buffer(&self.kept, 0, bytemuck::cast_slice(kept));
        }
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        if self.count > 0 {
            kernel.dispatch(pass, &self.bind, groups(self.count, 64));
        }
    }
}

/// Most views one frame marches (a stereo pair).
pub const MAX_VIEWS: usize = 2;

/// One view's camera, its tile bins and its output.
pub struct View {
    pub camera: wgpu::Buffer,
    /// [`ViewBins::start`] and [`ViewBins::items`]; grown when a view needs more.
    pub tile_start: wgpu::Buffer,
    pub tile_items: wgpu::Buffer,
    pub rgba: wgpu::Buffer,
    pub depth: wgpu::Buffer,
    pub size: (u32, u32),
    bind: wgpu::BindGroup,
}

/// The march of up to [`MAX_VIEWS`] views of one frame's primitives into premultiplied RGBA
/// (vec4) and depth per view.
pub struct MarchPass {
    pub prims: wgpu::Buffer,
    /// One voxel buffer per prepared hand (two at most).
    pub voxels: [wgpu::Buffer; 2],
    pub views: Vec<View>,
    /// Views the last frame set.
    pub active: usize,
    layout: wgpu::BindGroupLayout,
    max_prims: usize,
    max_pixels: usize,
}

impl MarchPass {
    /// Room for the primitives of each prepared hand (`hand_prims`, at most two hands) of
    /// `per` voxels, and images of `max_pixels` per view.
    pub fn new(gpu: &Gpu, kernel: &Kernel, hand_prims: &[usize], per: usize, max_pixels: usize) -> MarchPass {
        assert!(hand_prims.len() <= 2, "the march reads at most two hands' voxels");
        let max_prims: usize = hand_prims.iter().sum();
        let prims = gpu.storage("march prims", (max_prims * std::mem::size_of::<GpuPrim>()) as u64);
        let vox = |h: usize| gpu.storage("voxels", (hand_prims.get(h).copied().unwrap_or(0) * per * 16) as u64);
        let voxels = [vox(0), vox(1)];
        let layout = kernel.pipeline.get_bind_group_layout(0);
        let views = (0..MAX_VIEWS)
            .map(|_| {
                let camera = gpu.storage_uniform("march camera", std::mem::size_of::<MarchCamera>() as u64);
                // Sized by the first frame's bins (`set` grows them).
                let tile_start = gpu.storage("march tile starts", 16);
                let tile_items = gpu.storage("march tile boxes", 16);
                let rgba = gpu.storage("rgba", (max_pixels * 16) as u64);
                let depth = gpu.storage("depth", (max_pixels * 4) as u64);
                let bind = Self::bind(gpu, &layout, &camera, &prims, &voxels, &tile_start, &tile_items, &rgba, &depth);
                View { camera, tile_start, tile_items, rgba, depth, size: (0, 0), bind }
            })
            .collect();
        MarchPass { prims, voxels, views, active: 0, layout, max_prims, max_pixels }
    }

    /// A view's bindings (march.wgsl's `main`: the BVH's 2 and 3 are the teacher's).
    #[allow(clippy::too_many_arguments)]
    fn bind(
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        camera: &wgpu::Buffer,
        prims: &wgpu::Buffer,
        voxels: &[wgpu::Buffer; 2],
        tile_start: &wgpu::Buffer,
        tile_items: &wgpu::Buffer,
        rgba: &wgpu::Buffer,
        depth: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("march"),
            layout,
            entries: &[
                bind_entry(0, camera),
                bind_entry(1, prims),
                bind_entry(4, &voxels[0]),
                bind_entry(5, &voxels[1]),
                bind_entry(6, rgba),
                bind_entry(7, depth),
                bind_entry(15, tile_start),
                bind_entry(16, tile_items),
            ],
        })
    }

    /// Queue the frame's primitives and its views.
    pub fn set(
        &mut self,
        gpu: &Gpu,
        prims: &GpuPrims,
        cameras: &[Camera],
        step: f32,
        t_min: f32,
        voxels: [usize; 3],
    ) -> Result<(), GpuError> {
        if cameras.is_empty() || cameras.len() > MAX_VIEWS {
            return Err(crate::error::InvalidValue::new("views", format!("1..={MAX_VIEWS}"), cameras.len()).into());
        }
        if prims.prims.len() > self.max_prims {
            return Err(GpuError::Capacity {
                pass: "march",
                what: "primitives",
                most: self.max_prims,
                got: prims.prims.len(),
            });
        }
        for camera in cameras {
            let pixels = camera.width as usize * camera.height as usize;
            if pixels > self.max_pixels {
                return Err(GpuError::Capacity { pass: "march", what: "pixels", most: self.max_pixels, got: pixels });
            }
        }
        for (view, camera) in self.views.iter_mut().zip(cameras) {
            let bins = ViewBins::new(&prims.march, camera);
            // Room for this view's bins: the buffers double until they hold them.
            let (start_bytes, item_bytes) = ((bins.start.len() * 4) as u64, (bins.items.len() * 4) as u64);
            if start_bytes > view.tile_start.size() || item_bytes > view.tile_items.size() {
                let grow = |b: &wgpu::Buffer, need: u64, label| {
                    if need > b.size() {
                        gpu.storage(label, need.next_power_of_two())
                    } else {
                        b.clone()
                    }
                };
                view.tile_start = grow(&view.tile_start, start_bytes, "march tile starts");
                view.tile_items = grow(&view.tile_items, item_bytes, "march tile boxes");
                view.bind = Self::bind(
                    gpu,
                    &self.layout,
                    &view.camera,
                    &self.prims,
                    &self.voxels,
                    &view.tile_start,
                    &view.tile_items,
                    &view.rgba,
                    &view.depth,
                );
            }
            gpu.queue.write_buffer(&view.tile_start, 0, bytemuck::cast_slice(&bins.start));
            if !bins.items.is_empty() {
                gpu.queue.write_buffer(&view.tile_items, 0, bytemuck::cast_slice(&bins.items));
            }
            let m = camera.world_from_cam.matrix3;
            let v = |a: glam::Vec3A| [a.x, a.y, a.z, 0.0];
            let cam = MarchCamera {
                origin: v(camera.world_from_cam.translation),
                axes: [v(m.x_axis), v(m.y_axis), v(m.z_axis)],
                fx: camera.fx,
                fy: camera.fy,
                cx: camera.cx,
                cy: camera.cy,
                width: camera.width,
                height: camera.height,
                step,
                t_min,
                voxels: voxels.map(|x| x as u32),
                has_prims: 0,
                tiles_x: bins.tiles_x as u32,
                pad: [0; 3],
            };
            gpu.queue.write_buffer(&view.camera, 0, bytemuck::bytes_of(&cam));
            view.size = (camera.width, camera.height);
        }
        self.active = cameras.len();
        if !prims.prims.is_empty() {
            gpu.queue.write_buffer(&self.prims, 0, bytemuck::cast_slice(&prims.prims));
        }
        Ok(())
    }

    /// Record the march of view `v`.
    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>, v: usize) {
        let view = &self.views[v];
        pass.set_pipeline(&kernel.pipeline);
        pass.set_bind_group(0, &view.bind, &[]);
        pass.dispatch_workgroups(view.size.0.div_ceil(8), view.size.1.div_ceil(8), 1);
    }
}

pub const FILL_SOURCE: &str = include_str!("fill.wgsl");
pub const SOURCE: &str = include_str!("march.wgsl");
