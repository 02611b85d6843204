//! The OLAT teacher on the device (`teacher.wgsl` for its per-light inputs and shadow
//! transmittance, `infer.wgsl` for its network), mirroring [`crate::nn::teacher::render_image`]:
//! per light and texel the light/view directions and transmittance, the network, the
//! irradiance-weighted sum over the lights (Eq. 2), upsampled to the tier's texels, then the
//! same fill, march and tone map as a student frame. The scene's opacity volumes and the
//! texel frames are built on the CPU (`nn::geom::FrameGeom`) and uploaded once per render;
//! lights go in chunks, one submission each, so a job can report progress and yield.

use super::backend::{GpuFrame, Kernels};
use super::infer::GpuDecoder;
use super::march::{GpuPrim, MarchCamera};
use super::{bind_entry as e, groups, Gpu, GpuError};
use crate::camera::Camera;
use crate::envmap::grid::PARTS;
use crate::envmap::LightGrid;
use crate::frame::{Knobs, Prepared, SceneHand};
use crate::mvp::march::{Image, MarchPrim};
use crate::nn::geom::{FrameGeom, Geoms};
use crate::nn::infer::FastStudent;
use crate::nn::inputs::{joint_features, Light, SHADOW_OFFSET_VOXELS};
use crate::nn::teacher::{budget_cells, grid_lights, Teacher, TeacherRender};
use obvhs::BvhBuildParams;
use std::sync::Arc;
use std::time::Duration;

/// Keep in sync with `ShadowParams` in teacher.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShadowParams {
    pub eye: [f32; 4],
    pub low: u32,
    pub r: u32,
    pub stride: u32,
    pub full: u32,
    pub lights: u32,
    pub voxel: f32,
    pub offset_voxels: f32,
    /// 1 on a frame's first chunk of lights (`physics_full` assigns its sum, then adds).
    pub first: u32,
}
const _: () = assert!(std::mem::size_of::<ShadowParams>() == 48);

pub use super::infer::PLANES;

/// Keep in sync with `TexelFrame` in teacher.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuTexelFrame {
    pub pos: [f32; 4],
    pub nrm: [f32; 4],
    pub cols: [[f32; 4]; 3],
    /// Albedo and GGX roughness.
    pub mat: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuTexelFrame>() == 96);

/// Keep in sync with `Light` in teacher.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuLight {
    pub a: [f32; 4],
    pub b: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuLight>() == 32);

impl GpuLight {
    pub fn new(l: &Light) -> GpuLight {
        match *l {
            Light::Directional { direction: d, irradiance: e, ref parts } => {
                GpuLight { a: [d.x, d.y, d.z, 0.0], b: [e[0], e[1], e[2], f32::from(u8::from(parts.is_some()))] }
            }
            Light::Point { position: p, intensity: i } => {
                GpuLight { a: [p.x, p.y, p.z, 1.0], b: [i[0], i[1], i[2], 0.0] }
            }
        }
    }
}

/// A chunk's cell parts as `light_parts` in teacher.wgsl holds them: per light and part, its
/// direction and its irradiance (zeros for a light without parts).
pub fn gpu_parts(lights: &[Light]) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(lights.len() * PARTS * 2);
    for l in lights {
        match l {
            Light::Directional { parts: Some(p), .. } => {
                for (d, e) in p.dirs.iter().zip(&p.irradiance) {
                    out.push([d.x, d.y, d.z, 0.0]);
                    out.push([e[0], e[1], e[2], 0.0]);
                }
            }
            _ => out.extend(std::iter::repeat_n([0.0; 4], PARTS * 2)),
        }
    }
    out
}

/// Lights per submission at most (`light_list`'s length in teacher.wgsl), and the default: a
/// chunk is also a job's checkpoint step ([`GpuTeacher::set_chunk`] makes it finer).
pub const CHUNK: usize = 32;
const _: () = assert!(CHUNK * PARTS * 32 <= 16 << 10, "light_parts fits a downlevel uniform binding");

/// The shipped teacher, resident on one device.
pub struct GpuTeacher {
    pub frame: GpuFrame,
    gpu: Arc<Gpu>,
    kernels: Arc<Kernels>,
    geoms: Geoms,
    shadow: wgpu::ComputePipeline,
    /// The physics base at the tier's texels (`physics_full`, `combine`), for teachers with one.
    physics: Option<(wgpu::ComputePipeline, wgpu::ComputePipeline)>,
    decoders: Vec<GpuDecoder>,
    camera: wgpu::Buffer,
    prims: wgpu::Buffer,
    nodes: wgpu::Buffer,
    leaf_prims: wgpu::Buffer,
    voxels: wgpu::Buffer,
    params: wgpu::Buffer,
    lights: wgpu::Buffer,
    /// The chunk's cell parts ([`gpu_parts`]).
    parts: wgpu::Buffer,
    /// Per prepared hand: its texel frames and the shadow pass's bind group over them.
    frames: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    /// Per prepared hand, for teachers with a physics base: the bind groups of
    /// `physics_full` and `combine` (over its physics sum and colour).
    physics_binds: Vec<(wgpu::BindGroup, wgpu::BindGroup)>,
    /// Per prepared hand, for teachers with a physics base: its physics sum (4 floats per
    /// tier texel).
    phys: Vec<wgpu::Buffer>,
    res: usize,
    full: usize,
    /// Lights per submission (1..=[`CHUNK`]).
    chunk: usize,
}

/// The device teacher's light sums part way through a frame, per frame hand: what a job
/// checkpoints. A resume restores them and runs the remaining chunks, so the sum is the
/// straight run's bit for bit (the same additions in the same order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GpuSums {
    /// Chunks of lights summed so far, of `total`.
    pub chunks: usize,
    pub total: usize,
    /// Lights per chunk ([`GpuTeacher::set_chunk`]): a resume at another chunk starts over.
    pub chunk: usize,
    /// Per frame hand: its low-resolution light sum and its physics sum (empty for a teacher
    /// without a physics base).
    pub hands: Vec<(Vec<f32>, Vec<f32>)>,
}

impl GpuSums {
    /// A JSON header line (`chunks`, `total`, `chunk`, each hand's two lengths, and `key`, the
    /// teacher's [`crate::nn::teacher::renders_key`]), then the floats.
    pub fn to_bytes(&self, key: &str) -> Vec<u8> {
        let lens: Vec<[usize; 2]> = self.hands.iter().map(|(l, p)| [l.len(), p.len()]).collect();
        let head = serde_json::json!({
            "gpu_teacher": { "chunks": self.chunks, "total": self.total, "chunk": self.chunk, "hands": lens },
            "key": key,
        });
        let mut out = serde_json::to_vec(&head).expect("header");
        out.push(b'\n');
        for (l, p) in &self.hands {
            for v in l.iter().chain(p) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// What [`GpuSums::to_bytes`] wrote with this `key`; None for anything else (truncated,
    /// non-finite, another teacher's).
    pub fn from_bytes(bytes: &[u8], key: &str) -> Option<GpuSums> {
        let nl = bytes.iter().position(|&b| b == b'\n')?;
        let head: serde_json::Value = serde_json::from_slice(&bytes[..nl]).ok()?;
        if head["key"].as_str() != Some(key) {
            return None;
        }
        let h = &head["gpu_teacher"];
        let (chunks, total) = (h["chunks"].as_u64()? as usize, h["total"].as_u64()? as usize);
        // Checkpoints from before the chunk was recorded were made at the default.
        let chunk = h.get("chunk").map_or(Some(CHUNK as u64), |c| c.as_u64())? as usize;
        let mut f = bytes[nl + 1..].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
        let mut hands = Vec::new();
        let mut want = 0usize;
        for l in h["hands"].as_array()? {
            let (a, b) = (l[0].as_u64()? as usize, l[1].as_u64()? as usize);
            want += a + b;
            hands.push(((&mut f).take(a).collect::<Vec<f32>>(), (&mut f).take(b).collect::<Vec<f32>>()));
        }
        let ok = bytes.len() - nl - 1 == 4 * want
            && hands.iter().all(|(l, p)| l.iter().chain(p).all(|v| v.is_finite()))
            && chunks < total
            && (1..=CHUNK).contains(&chunk);
        ok.then_some(GpuSums { chunks, total, chunk, hands })
    }
}

/// `progress(done, total, sums)` → go on; `sums()` reads the light sums so far back from the
/// device (only when called: a readback costs a queue wait).
pub type GpuResumeProgress<'a> = dyn FnMut(usize, usize, &dyn Fn() -> Result<GpuSums, GpuError>) -> bool + 'a;

impl GpuTeacher {
    /// `teacher` for `prepared` (its network compiled for inference, weights uploaded),
    /// images up to `max_pixels`.
    pub fn new(
        gpu: Arc<Gpu>,
        kernels: Arc<Kernels>,
        prepared: Arc<Prepared>,
        teacher: &Teacher,
        max_pixels: usize,
    ) -> Result<GpuTeacher, GpuError> {
        let fast = FastStudent::new(&teacher.spec, &teacher.net)?;
        let geoms = Geoms::new(&prepared);
        let frame = GpuFrame::new(gpu.clone(), kernels.clone(), prepared.clone(), Knobs::default(), max_pixels)?;
        let r = teacher.spec.res;
        let full = prepared.spec.uv_res;
        let n = r * r;
        let per = prepared.hands[0].volumes.per_prim();
        let max_prims: usize = prepared.hands.iter().map(|h| h.layout.slots.len()).sum();
        gpu.checked(|| {
            let src = format!("{}\n{}", super::march::SOURCE, SOURCE);
            let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("teacher shadow"),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
            let pipeline = |entry: &str| {
                gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            };
            let shadow = pipeline("shadow");
            let physics = teacher.spec.physics_base.then(|| (pipeline("physics_full"), pipeline("combine")));
            let camera = gpu.storage_uniform("shadow march", std::mem::size_of::<MarchCamera>() as u64);
            let prims = gpu.storage("shadow prims", (max_prims * std::mem::size_of::<GpuPrim>()) as u64);
            let nodes = gpu.storage("shadow bvh", (2 * max_prims * 48) as u64);
            let leaf_prims = gpu.storage("shadow leaves", (max_prims * 4) as u64);
            let voxels = gpu.storage("opacity voxels", (max_prims * per * 16) as u64);
            let dummy = gpu.storage("unused voxels", 16);
            let params = gpu.storage_uniform("shadow params", 48);
            let lights = gpu.storage_uniform("lights", (CHUNK * 32) as u64);
            let parts = gpu.storage_uniform("light parts", (CHUNK * PARTS * 32) as u64);
            let planes = gpu.storage("light planes", (CHUNK * PLANES * n * 4) as u64);
            let layout = shadow.get_bind_group_layout(0);
            let mut frames = Vec::new();
            let mut decoders = Vec::new();
            let mut physics_binds = Vec::new();
            let mut phys_sums = Vec::new();
            for (i, h) in frame.hands.iter().enumerate() {
                let fb = gpu.storage("texel frames", (full * full * 96) as u64);
                let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("teacher shadow"),
                    layout: &layout,
                    entries: &[
                        e(0, &camera),
                        e(1, &prims),
                        e(2, &nodes),
                        e(3, &leaf_prims),
                        e(4, &voxels),
                        e(5, &dummy),
                        e(8, &params),
                        e(9, &fb),
                        e(10, &lights),
                        e(11, &planes),
                        e(14, &parts),
                    ],
                });
                if let Some((pf, comb)) = &physics {
                    let phys = gpu.storage("teacher physics", (full * full * 16) as u64);
                    let bind = |p: &wgpu::ComputePipeline, entries: &[wgpu::BindGroupEntry]| {
                        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("teacher physics"),
                            layout: &p.get_bind_group_layout(0),
                            entries,
                        })
                    };
                    let full_bind = bind(
                        pf,
                        &[
                            e(0, &camera),
                            e(1, &prims),
                            e(2, &nodes),
                            e(3, &leaf_prims),
                            e(4, &voxels),
                            e(5, &dummy),
                            e(8, &params),
                            e(9, &fb),
                            e(10, &lights),
                            e(11, &planes),
                            e(12, &phys),
                            e(14, &parts),
                        ],
                    );
                    let comb_bind = bind(comb, &[e(8, &params), e(12, &phys), e(13, &h.colour.colour)]);
                    physics_binds.push((full_bind, comb_bind));
                    phys_sums.push(phys);
                }
                frames.push((fb, bind));
                decoders.push(GpuDecoder::new_teacher(
                    &gpu,
                    &kernels.infer,
                    &fast,
                    &geoms.hands[i],
                    &planes,
                    &h.colour.colour,
                    CHUNK,
                )?);
            }
            Ok(GpuTeacher {
                frame,
                gpu: gpu.clone(),
                kernels: kernels.clone(),
                geoms,
                shadow,
                physics,
                decoders,
                camera,
                prims,
                nodes,
                leaf_prims,
                voxels,
                params,
                lights,
                parts,
                frames,
                physics_binds,
                phys: phys_sums,
                res: r,
                full,
                chunk: CHUNK,
            })
        })?
    }

    /// Lights per submission, and so per checkpoint offered to a render's progress: 1 to
    /// [`CHUNK`] (the default). The sums are those of the same lights in the same order at
    /// any chunk; a resume continues at the chunk its sums were saved with.
    pub fn set_chunk(&mut self, lights: usize) -> Result<(), GpuError> {
        if !(1..=CHUNK).contains(&lights) {
            return Err(crate::error::InvalidValue::new("chunk", format!("1 to {CHUNK} lights"), lights).into());
        }
        self.chunk = lights;
        Ok(())
    }

    /// Lights per submission ([`GpuTeacher::set_chunk`]).
    pub fn chunk(&self) -> usize {
        self.chunk
    }

    /// The texel colours of every scene hand under the lights carrying `share` of `grid`'s
    /// energy, left in the frame's colour buffers; `progress(done, total)` after each chunk
    /// (false cancels: Ok(None)).
    pub fn colour(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        share: f32,
        eye: glam::Vec3A,
        progress: &mut dyn FnMut(usize, usize) -> bool,
    ) -> Result<Option<TeacherRender>, GpuError> {
        self.colour_resume(scene, grid, share, eye, None, &mut |d, n, _| progress(d, n))
    }

    /// The light sums of the frame hands `hands` (prepared indices) after `chunks` of `total`.
    fn sums(&self, hands: &[usize], chunks: usize, total: usize) -> Result<GpuSums, GpuError> {
        let mut out = GpuSums { chunks, total, chunk: self.chunk, hands: Vec::new() };
        for &i in hands {
            let (at, len) = self.decoders[i].teacher_sum();
            let low = self.gpu.read_at::<f32>(&self.decoders[i].acts, (at * 4) as u64, len)?;
            let phys = match self.phys.get(i) {
                Some(b) => self.gpu.read::<f32>(b, self.full * self.full * 4)?,
                None => Vec::new(),
            };
            out.hands.push((low, phys));
        }
        Ok(out)
    }

    /// [`GpuTeacher::colour`] from light sums saved part way (`resume`; sums of another
    /// light set or scene shape start over), offering the sums after each chunk to
    /// `progress`, whose done count includes the resumed lights (progress never goes back).
    #[allow(clippy::too_many_arguments)]
    pub fn colour_resume(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        share: f32,
        eye: glam::Vec3A,
        resume: Option<&GpuSums>,
        progress: &mut GpuResumeProgress,
    ) -> Result<Option<TeacherRender>, GpuError> {
        if !(share > 0.0 && share <= 1.0) {
            return Err(crate::error::InvalidValue::new("share", "in (0, 1]", share).into());
        }
        let prepared = self.frame.prepared.clone();
        let (cells, kept) = budget_cells(grid, share);
        let lights = grid_lights(grid, &cells);
        let fg = FrameGeom::new(&prepared, &self.geoms, scene)?;
        let gpu = self.gpu.clone();
        // The opacity scene (every primitive, one voxel buffer).
        let mut aabbs = Vec::new();
        let mut prims = Vec::new();
        for (p, offset, [lo, hi]) in &fg.march.poses {
            let (m, aabb) = MarchPrim::from_pose(p, *offset, *lo, *hi);
            prims.push(GpuPrim::new(&m, 0));
            aabbs.push(aabb);
        }
        if aabbs.is_empty() {
            return Err(crate::error::InvalidValue::new("hands", "at least one", 0).into());
        }
        let mut dt = Duration::ZERO;
        let bvh = obvhs::bvh2::builder::build_bvh2(&aabbs, BvhBuildParams::very_fast_build(), &mut dt);
        gpu.queue.write_buffer(&self.prims, 0, bytemuck::cast_slice(&prims));
        gpu.queue.write_buffer(&self.nodes, 0, bytemuck::cast_slice(&bvh.nodes));
        gpu.queue.write_buffer(&self.leaf_prims, 0, bytemuck::cast_slice(&bvh.primitive_indices));
        gpu.queue.write_buffer(&self.voxels, 0, bytemuck::cast_slice(&fg.march.scene.data));
        let cam = MarchCamera {
            origin: [0.0; 4],
            axes: [[0.0; 4]; 3],
            fx: 1.0,
            fy: 1.0,
            cx: 0.0,
            cy: 0.0,
            width: 0,
            height: 0,
            step: 0.5 * fg.voxel,
            t_min: 1e-3,
            voxels: prepared.spec.voxels.map(|x| x as u32),
            has_prims: 1,
            tiles_x: 0,
            pad: [0; 3],
        };
        gpu.queue.write_buffer(&self.camera, 0, bytemuck::bytes_of(&cam));
        for (k, &i) in fg.hands.iter().enumerate() {
            let fr = &fg.frames[k];
            let v = |a: glam::Vec3A, w: f32| [a.x, a.y, a.z, w];
            let data: Vec<GpuTexelFrame> = (0..fr.pos.len())
                .map(|t| {
                    let m = fr.to_local[t];
                    GpuTexelFrame {
                        pos: v(fr.pos[t], fr.ok[t] as u32 as f32),
                        nrm: v(fr.nrm[t], fr.f0),
                        cols: [v(m.x_axis, 0.0), v(m.y_axis, 0.0), v(m.z_axis, 0.0)],
                        mat: [fr.albedo[t][0], fr.albedo[t][1], fr.albedo[t][2], fr.roughness[t]],
                    }
                })
                .collect();
            gpu.queue.write_buffer(&self.frames[i].0, 0, bytemuck::cast_slice(&data));
            self.decoders[i].set_teacher_frame(&gpu, &joint_features(prepared.hands[i].side, &scene[k].pose));
        }
        let n = self.res * self.res;
        let total = lights.len() * fg.hands.len();
        let mut done = 0;
        let chunks: Vec<&[Light]> = lights.chunks(self.chunk).collect();
        // Resume: the saved sums go back where the light loop keeps them.
        let fits = |s: &GpuSums| {
            s.total == chunks.len()
                && s.chunk == self.chunk
                && s.chunks > 0
                && s.chunks < chunks.len()
                && s.hands.len() == fg.hands.len()
                && fg.hands.iter().zip(&s.hands).all(|(&i, (l, p))| {
                    l.len() == self.decoders[i].teacher_sum().1
                        && p.len() == self.phys.get(i).map_or(0, |_| self.full * self.full * 4)
                })
        };
        let start = match resume {
            Some(s) if fits(s) => {
                for (&i, (l, p)) in fg.hands.iter().zip(&s.hands) {
                    let at = self.decoders[i].teacher_sum().0;
                    gpu.queue.write_buffer(&self.decoders[i].acts, (at * 4) as u64, bytemuck::cast_slice(l));
                    if let Some(b) = self.phys.get(i) {
                        gpu.queue.write_buffer(b, 0, bytemuck::cast_slice(p));
                    }
                }
                done = chunks[..s.chunks].iter().map(|c| c.len()).sum::<usize>() * fg.hands.len();
                s.chunks
            }
            _ => 0,
        };
        for (c, chunk) in chunks.iter().enumerate().skip(start) {
            let gl: Vec<GpuLight> = chunk.iter().map(GpuLight::new).collect();
            gpu.queue.write_buffer(&self.lights, 0, bytemuck::cast_slice(&gl));
            gpu.queue.write_buffer(&self.parts, 0, bytemuck::cast_slice(&gpu_parts(chunk)));
            let p = ShadowParams {
                eye: [eye.x, eye.y, eye.z, 0.0],
                low: n as u32,
                r: self.res as u32,
                stride: (self.full / self.res) as u32,
                full: self.full as u32,
                lights: chunk.len() as u32,
                voxel: fg.voxel,
                offset_voxels: SHADOW_OFFSET_VOXELS,
                first: (c == 0) as u32,
            };
            gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
            for &i in &fg.hands {
                self.decoders[i].set_teacher_lights(&gpu, chunk.len(), c == 0, c + 1 == chunks.len(), self.full);
            }
            gpu.checked(|| {
                let mut enc = gpu.device.create_command_encoder(&Default::default());
                for &i in &fg.hands {
                    // Hands run one after the other: they share the light planes.
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(&self.shadow);
                    pass.set_bind_group(0, &self.frames[i].1, &[]);
                    let g = groups(chunk.len() * n, 64);
                    pass.dispatch_workgroups(g[0], g[1], g[2]);
                    drop(pass);
                    if let Some((pf, _)) = &self.physics {
                        let mut pass = enc.begin_compute_pass(&Default::default());
                        pass.set_pipeline(pf);
                        pass.set_bind_group(0, &self.physics_binds[i].0, &[]);
                        let g = groups(self.full * self.full, 64);
                        pass.dispatch_workgroups(g[0], g[1], g[2]);
                    }
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    self.decoders[i].record(&self.kernels.infer, &mut pass);
                    drop(pass);
                    if let (Some((_, comb)), true) = (&self.physics, c + 1 == chunks.len()) {
                        let mut pass = enc.begin_compute_pass(&Default::default());
                        pass.set_pipeline(comb);
                        pass.set_bind_group(0, &self.physics_binds[i].1, &[]);
                        let g = groups(self.full * self.full, 64);
                        pass.dispatch_workgroups(g[0], g[1], g[2]);
                    }
                }
                gpu.queue.submit([enc.finish()]);
            })?;
            gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
            done += chunk.len() * fg.hands.len();
            let sums = || self.sums(&fg.hands, c + 1, chunks.len());
            if !progress(done, total, &sums) {
                return Ok(None);
            }
        }
        Ok(Some(TeacherRender { kept, lights: lights.len(), cells: grid.dirs.len() }))
    }

    /// A teacher render into `image` (as [`crate::nn::teacher::render_image`]).
    #[allow(clippy::too_many_arguments)]
    pub fn render_image(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        share: f32,
        camera: &Camera,
        step: f32,
        image: &mut Image,
        progress: &mut dyn FnMut(usize, usize) -> bool,
    ) -> Result<Option<TeacherRender>, GpuError> {
        self.render_image_resume(scene, grid, share, camera, step, image, None, &mut |d, n, _| progress(d, n))
    }

    /// [`GpuTeacher::render_image`] from saved light sums (as [`GpuTeacher::colour_resume`]).
    #[allow(clippy::too_many_arguments)]
    pub fn render_image_resume(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        share: f32,
        camera: &Camera,
        step: f32,
        image: &mut Image,
        resume: Option<&GpuSums>,
        progress: &mut GpuResumeProgress,
    ) -> Result<Option<TeacherRender>, GpuError> {
        let Some(r) = self.colour_resume(scene, grid, share, camera.position(), resume, progress)? else {
            return Ok(None);
        };
        self.frame.state.knobs.step = step;
        self.frame.prepare_colour_given(scene, std::slice::from_ref(camera), crate::encode::ToneMap::default())?;
        let gpu = self.gpu.clone();
        gpu.checked(|| {
            let mut enc = gpu.device.create_command_encoder(&Default::default());
            self.frame.record_tail(&mut enc, None)?;
            gpu.queue.submit([enc.finish()]);
            Ok::<(), GpuError>(())
        })??;
        image.resize(camera.width as usize, camera.height as usize);
        image.rgba = self.frame.read_rgba()?;
        image.depth = self.frame.read_depth()?;
        Ok(Some(r))
    }

    /// Texel colours of prepared hand `i` after [`GpuTeacher::colour`].
    pub fn read_colour(&self, i: usize) -> Result<Vec<[f32; 4]>, GpuError> {
        self.frame.hands[i].read_colour(&self.gpu)
    }
}

pub const SOURCE: &str = include_str!("teacher.wgsl");
