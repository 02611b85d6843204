//! One hand's features on the device: skinning → shading → UV projection → physics colour,
//! recorded into one command buffer and one submission per frame, every buffer resident
//! between the passes (only the pose's joint transforms, the light grid and the visibility
//! bits go up; nothing comes back unless asked for).
//!
//! Visibility is traced on the device (`visibility.wgsl`, the scene BVH built on the CPU and
//! uploaded), or taken as bits the CPU traced, or off. The decoder and the marcher are the
//! GPU path's next passes.

use super::encode::TonePass;
use super::infer::GpuDecoder;
use super::march::{FillPass, GpuPrims, MarchPass};
use super::physics_colour::ColourPass;
use super::projection::ProjectPass;
use super::shading::{ShadeCell, ShadePass};
use super::skin::SkinPass;
use super::visibility::{GpuBvh, VisPass};
use super::{Gpu, GpuError, Kernel, Timer};
use crate::camera::Camera;
use crate::encode::ToneMap;
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::features::visibility::{VisDirections, Visibility};
use crate::features::CHANNELS;
use crate::nn::infer::FastStudentModel;
use crate::nn::inputs::joint_features;
use crate::render::{place_march_prims, Knobs, MarchBuffers, Prepared, SceneHand, VisMode};
use crate::subject::mesh::{skin, Posed};
use crate::subject::skeleton::JOINT_COUNT;
use glam::{Affine3A, Vec3A};
use std::sync::Arc;

type RecordFn<'a> = dyn Fn(&mut wgpu::ComputePass<'_>) + 'a;
type Vec4 = [f32; 4];

/// Most light-grid cells (64×64) and specular sub-directions per cell (8×8) a frame may use.
pub const MAX_CELLS: usize = 4096;
pub const MAX_SUB_PER_CELL: usize = 64;

/// Every pipeline of the GPU path, compiled once per device.
pub struct Kernels {
    pub skin: Kernel,
    pub shading: Kernel,
    pub projection: Kernel,
    pub physics_colour: Kernel,
    pub encode: Kernel,
    pub visibility: Kernel,
    pub fill: Kernel,
    pub march: Kernel,
    pub infer: super::infer::InferKernels,
}

/// Where a frame's visibility comes from.
pub enum Vis<'a> {
    /// Every direction visible.
    Off,
    /// Bits traced on the CPU.
    Bits(&'a Visibility, &'a VisDirections),
    /// Traced on the device against `bvh` along `dirs`, rays offset `eps` along the normal.
    Trace { bvh: &'a GpuBvh, dirs: &'a VisDirections, eps: f32 },
}

impl Kernels {
    pub fn new(gpu: &Gpu) -> Result<Kernels, GpuError> {
        gpu.checked(|| Kernels {
            skin: gpu.kernel("skin", super::skin::SOURCE),
            shading: gpu.kernel("shading", super::shading::SOURCE),
            projection: gpu.kernel("projection", super::projection::SOURCE),
            physics_colour: gpu.kernel("physics_colour", super::physics_colour::SOURCE),
            encode: gpu.kernel("encode", super::encode::SOURCE),
            visibility: gpu.kernel("visibility", super::visibility::SOURCE),
            fill: gpu.kernel("fill", super::march::FILL_SOURCE),
            march: gpu.kernel("march", super::march::SOURCE),
            infer: super::infer::InferKernels::new(gpu),
        })
    }
}

/// One hand of one tier, resident on the device.
pub struct GpuHand {
    pub hand: usize,
    pub vertices: usize,
    pub skin: SkinPass,
    pub shade: ShadePass,
    pub project: ProjectPass,
    pub colour: ColourPass,
    pub vis_pass: VisPass,
    /// Whether this frame traces visibility on the device.
    trace: bool,
    /// Whether the physics-colour pass runs (false when a decoder writes the colour).
    pub physics: bool,
    cells: wgpu::Buffer,
    sub_dirs: wgpu::Buffer,
    vis: wgpu::Buffer,
    vis_words_cap: usize,
    // Per-frame staging, reused.
    cols: Vec<[[f32; 4]; 4]>,
    cell_buf: Vec<ShadeCell>,
    sub_buf: Vec<[f32; 4]>,
    vis_buf: Vec<u32>,
}

impl GpuHand {
    /// Upload hand `hand` of `prepared` (rest mesh, texel table, materials).
    pub fn new(gpu: &Gpu, k: &Kernels, prepared: &Prepared, hand: usize) -> Result<GpuHand, GpuError> {
        gpu.checked(|| {
            let mesh = &prepared.subject.hands[hand].coarse;
            let ht = &prepared.hands[hand];
            let vertices = mesh.vertex_count();
            let skin = SkinPass::new(gpu, &k.skin, mesh, JOINT_COUNT);
            let cells = gpu.storage("light cells", (MAX_CELLS * 32) as u64);
            let sub_dirs = gpu.storage("sub directions", (MAX_CELLS * MAX_SUB_PER_CELL * 16) as u64);
            let vis_words_cap = MAX_CELLS.div_ceil(64) * 2;
            let vis = gpu.storage("visibility bits", (vertices * vis_words_cap * 4) as u64);
            let shade =
                ShadePass::new(gpu, &k.shading, vertices, &skin.positions, &skin.normals, &cells, &sub_dirs, &vis);
            // Room for both hands' triangles: the BVH is the scene's.
            let max_tris = prepared.subject.hands.iter().map(|h| h.coarse.triangles.len()).sum();
            let vis_pass = VisPass::new(
                gpu,
                &k.visibility,
                &skin.positions,
                &skin.normals,
                &ht.dedup.dup_of,
                &vis,
                max_tris,
                MAX_CELLS,
            );
            let project = ProjectPass::new(gpu, &k.projection, mesh, &ht.table, &shade.features);
            let colour = ColourPass::new(gpu, &k.physics_colour, ht, &project.planes);
            GpuHand {
                hand,
                vertices,
                skin,
                shade,
                project,
                colour,
                vis_pass,
                trace: false,
                physics: true,
                cells,
                sub_dirs,
                vis,
                vis_words_cap,
                cols: Vec::new(),
                cell_buf: Vec::new(),
                sub_buf: Vec::new(),
                vis_buf: Vec::new(),
            }
        })
    }

    /// Queue this frame's inputs: joint transforms, light grid, visibility (None: off) and eye.
    pub fn set_frame(
        &mut self,
        gpu: &Gpu,
        matrices: &[Affine3A],
        grid: &ShadingGrid,
        vis: Vis<'_>,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        let cells = grid.dirs.len();
        let ns2 = grid.ns * grid.ns;
        if cells > MAX_CELLS || ns2 > MAX_SUB_PER_CELL {
            return Err(GpuError::Validation(format!(
                "light grid of {cells} cells × {ns2} sub-directions; the GPU path holds at most {MAX_CELLS} × {MAX_SUB_PER_CELL}"
            )));
        }
        super::skin::matrix_columns(matrices, &mut self.cols);
        self.skin.set_matrices(gpu, &self.cols);
        let vdirs = match &vis {
            Vis::Off => None,
            Vis::Bits(_, d) | Vis::Trace { dirs: d, .. } => Some(*d),
        };
        super::shading::cells(grid, vdirs, &mut self.cell_buf);
        gpu.queue.write_buffer(&self.cells, 0, bytemuck::cast_slice(&self.cell_buf));
        if ns2 > 1 {
            self.sub_buf.clear();
            self.sub_buf.extend(grid.sub_dirs.iter().map(|d| [d.x, d.y, d.z, 0.0]));
            gpu.queue.write_buffer(&self.sub_dirs, 0, bytemuck::cast_slice(&self.sub_buf));
        }
        self.trace = false;
        let mut words = 0;
        if let Vis::Trace { bvh, dirs, eps } = &vis {
            if dirs.dirs.len() > MAX_CELLS {
                return Err(GpuError::Validation(format!(
                    "{} visibility directions; the GPU path holds at most {MAX_CELLS}",
                    dirs.dirs.len()
                )));
            }
            self.vis_pass.set(gpu, bvh, &dirs.dirs, *eps)?;
            self.trace = true;
            words = self.vis_pass.stride;
        }
        if let Vis::Bits(v, _) = &vis {
            words = 2 * v.words;
            if v.words * 2 > self.vis_words_cap || v.bits.len() != v.words * self.vertices {
                return Err(GpuError::Validation(format!(
                    "visibility of {} words for {} vertices; expected {} vertices and at most {} words",
                    v.words,
                    v.bits.len() / v.words.max(1),
                    self.vertices,
                    self.vis_words_cap / 2
                )));
            }
            super::shading::vis_words(v, &mut self.vis_buf);
            gpu.queue.write_buffer(&self.vis, 0, bytemuck::cast_slice(&self.vis_buf));
        }
        self.shade.set_params(gpu, &super::shading::params(grid, words, eye, self.vertices));
        Ok(())
    }

    /// Record the passes; with a timer, each in its own timed compute pass.
    pub fn record(&self, k: &Kernels, enc: &mut wgpu::CommandEncoder, timer: Option<&mut Timer>) {
        let all: [(&'static str, &RecordFn); 5] = [
            ("lbs", &|p| self.skin.record(&k.skin, p)),
            ("visibility", &|p| self.vis_pass.record(&k.visibility, p)),
            ("shading", &|p| self.shade.record(&k.shading, p)),
            ("projection", &|p| self.project.record(&k.projection, p)),
            ("colour", &|p| self.colour.record(&k.physics_colour, p)),
        ];
        let stages = all.iter().filter(|(n, _)| (self.trace || *n != "visibility") && (self.physics || *n != "colour"));
        match timer {
            Some(t) => {
                for &(name, f) in stages {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(name),
                        timestamp_writes: t.pass(name),
                    });
                    f(&mut pass);
                }
            }
            None => {
                // One pass: wgpu orders the dispatches by their buffer dependencies.
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("features"),
                    timestamp_writes: None,
                });
                for (_, f) in stages {
                    f(&mut pass);
                }
            }
        }
    }

    /// One frame in one submission (see [`GpuHand::set_frame`] for the inputs).
    pub fn run(
        &mut self,
        gpu: &Gpu,
        k: &Kernels,
        matrices: &[Affine3A],
        grid: &ShadingGrid,
        vis: Vis<'_>,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        self.set_frame(gpu, matrices, grid, vis, eye)?;
        let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.record(k, &mut enc, None);
        gpu.queue.submit([enc.finish()]);
        Ok(())
    }

    /// Posed positions and normals (xyz of each vec4).
    pub fn read_posed(&self, gpu: &Gpu) -> Result<(Vec<Vec4>, Vec<Vec4>), GpuError> {
        Ok((gpu.read(&self.skin.positions, self.vertices)?, gpu.read(&self.skin.normals, self.vertices)?))
    }

    pub fn read_features(&self, gpu: &Gpu) -> Result<Vec<[f32; CHANNELS]>, GpuError> {
        gpu.read(&self.shade.features, self.vertices)
    }

    pub fn read_planes(&self, gpu: &Gpu) -> Result<Vec<f32>, GpuError> {
        gpu.read(&self.project.planes, self.project.texels * CHANNELS)
    }

    pub fn read_colour(&self, gpu: &Gpu) -> Result<Vec<[f32; 4]>, GpuError> {
        gpu.read(&self.colour.colour, self.colour.texels)
    }

    /// The visibility words (2 × the CPU's u64 words per vertex, low half first).
    pub fn read_vis(&self, gpu: &Gpu) -> Result<Vec<u32>, GpuError> {
        gpu.read(&self.vis, self.vertices * self.vis_pass.stride)
    }

    /// Poison every output buffer (tests: unwritten elements then fail).
    pub fn poison(&self, gpu: &Gpu) {
        gpu.fill(&self.vis, super::POISON);
        for b in
            [&self.skin.positions, &self.skin.normals, &self.shade.features, &self.project.planes, &self.colour.colour]
        {
            gpu.fill(b, super::POISON);
        }
    }
}

/// A whole frame on the device: per hand skinning → visibility → shading → projection →
/// colour (physics, or the student decoder after [`GpuFrame::set_student`]) → voxel fill,
/// then per view (one, or a stereo pair sharing the features) the march and the tone map,
/// all in one command buffer. The CPU skins too (obvhs builds both BVHs from the posed
/// meshes) and places the primitives; what goes up per frame is the joint transforms, the
/// light grid, the two BVHs and the primitive boxes; what comes down is the RGBA8 image.
///
/// Adaptive visibility traces the full light grid here (the exact answer it approximates).
pub struct GpuFrame {
    pub gpu: Arc<Gpu>,
    pub kernels: Arc<Kernels>,
    pub prepared: Arc<Prepared>,
    pub knobs: Knobs,
    pub hands: Vec<GpuHand>,
    /// The student decoder per hand, when one is set (physics colour otherwise).
    decoders: Vec<Option<GpuDecoder>>,
    fills: Vec<FillPass>,
    pub march: MarchPass,
    /// Tone map per view.
    pub tones: Vec<TonePass>,
    posed: Vec<Posed>,
    buf: MarchBuffers,
    /// Prepared-hand indices of the frame being recorded.
    idx: Vec<usize>,
    /// Per hand of the prepared frame: (prepared hand, light energy, per-joint features), the
    /// decoder's inputs besides the UV planes (a batch decoder reads them from here).
    decode_in: Vec<(usize, f32, Vec<[f32; crate::nn::inputs::JOINT_IN]>)>,
    /// Primitives the last frame culled.
    pub culled: usize,
}

impl GpuFrame {
    /// Resident buffers for every hand of `prepared` and images up to `max_pixels` per view.
    pub fn new(
        gpu: Arc<Gpu>,
        kernels: Arc<Kernels>,
        prepared: Arc<Prepared>,
        knobs: Knobs,
        max_pixels: usize,
    ) -> Result<GpuFrame, GpuError> {
        knobs.validate().map_err(|e| GpuError::Validation(e.to_string()))?;
        let mut hands = Vec::new();
        for i in 0..prepared.hands.len() {
            hands.push(GpuHand::new(&gpu, &kernels, &prepared, i)?);
        }
        let per = prepared.hands[0].volumes.per_prim();
        let hand_prims: Vec<usize> = prepared.hands.iter().map(|h| h.layout.slots.len()).collect();
        let (march, fills, tones) = gpu.checked(|| {
            let march = MarchPass::new(&gpu, &kernels.march, &hand_prims, per, max_pixels);
            let fills = prepared
                .hands
                .iter()
                .zip(&hands)
                .enumerate()
                .map(|(i, (ht, h))| FillPass::new(&gpu, &kernels.fill, ht, &h.colour.colour, &march.voxels[i]))
                .collect();
            let tones = march.views.iter().map(|v| TonePass::new(&gpu, &kernels.encode, max_pixels, &v.rgba)).collect();
            (march, fills, tones)
        })?;
        Ok(GpuFrame {
            gpu,
            kernels,
            prepared,
            knobs,
            decoders: (0..hands.len()).map(|_| None).collect(),
            hands,
            fills,
            march,
            tones,
            posed: Vec::new(),
            buf: MarchBuffers::default(),
            idx: Vec::new(),
            decode_in: Vec::new(),
            culled: 0,
        })
    }

    /// Colour with the student `model` (its decoder on the device for every hand it has a
    /// geometry for), or with physics colour when None.
    pub fn set_student(&mut self, model: Option<&FastStudentModel>) -> Result<(), GpuError> {
        for (i, h) in self.hands.iter_mut().enumerate() {
            self.decoders[i] = match model {
                Some(m) => Some(GpuDecoder::new(
                    &self.gpu,
                    &self.kernels.infer,
                    &m.fast,
                    &m.geoms.hands[i],
                    &h.project.planes,
                    &h.colour.colour,
                )?),
                None => None,
            };
            h.physics = self.decoders[i].is_none();
        }
        Ok(())
    }

    /// Render `scene` seen by `camera` (specular for a viewer at `eye`) into the device's
    /// RGBA and RGBA8 buffers, in one submission; `timer` times each pass.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        camera: &Camera,
        eye: Vec3A,
        tm: ToneMap,
        mut timer: Option<&mut Timer>,
    ) -> Result<(), GpuError> {
        self.prepare(scene, grid, sgrid, std::slice::from_ref(camera), eye, tm)?;
        let gpu = self.gpu.clone();
        gpu.checked(|| {
            let mut enc =
                gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("gpu frame") });
            self.record(&mut enc, timer.as_deref_mut())?;
            if let Some(t) = timer {
                t.resolve(&mut enc);
            }
            gpu.queue.submit([enc.finish()]);
            Ok(())
        })?
    }

    /// Queue a frame's inputs: the scene, the light, one view or a stereo pair (`cameras`,
    /// features once for a viewer at `eye`) and the tone map. Then [`GpuFrame::record`].
    pub fn prepare(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        cameras: &[Camera],
        eye: Vec3A,
        tm: ToneMap,
    ) -> Result<(), GpuError> {
        let p = self.prepared.clone();
        let gpu = self.gpu.clone();
        let mut idx = Vec::with_capacity(scene.len());
        for h in scene {
            let i = p.hands.iter().position(|t| t.side == h.side).ok_or_else(|| {
                GpuError::Validation(crate::render::RenderError::MissingHand(h.side.name()).to_string())
            })?;
            if idx.contains(&i) {
                return Err(GpuError::Validation(crate::render::RenderError::DuplicateHand(h.side.name()).to_string()));
            }
            idx.push(i);
        }
        self.posed.resize_with(idx.len(), Posed::default);
        let mut mats = Vec::with_capacity(idx.len());
        for (k2, (h, &i)) in scene.iter().zip(&idx).enumerate() {
            let m = h.pose.skinning_matrices(&p.subject.hands[i].skeleton);
            skin(&p.subject.hands[i].coarse, &m, &mut self.posed[k2]);
            mats.push(m);
        }
        let meshes: Vec<_> = idx.iter().zip(&self.posed).map(|(&i, q)| (&p.subject.hands[i].coarse, q)).collect();
        let factor = match self.knobs.visibility {
            VisMode::Off => None,
            VisMode::Grid(f) => Some(f),
            VisMode::Adaptive(_) => Some(1),
        };
        let bvh = factor.map(|_| GpuBvh::build(&meshes));
        let mut decode_in = Vec::new();
        let dirs = factor.map(|f| VisDirections::new(grid, f));
        for (k2, &i) in idx.iter().enumerate() {
            let vis = match (&bvh, &dirs) {
                (Some(b), Some(d)) => Vis::Trace { bvh: b, dirs: d, eps: p.hands[i].eps },
                _ => Vis::Off,
            };
            self.hands[i].set_frame(&gpu, &mats[k2], sgrid, vis, eye)?;
            if let Some(d) = &mut self.decoders[i] {
                let jf = joint_features(p.hands[i].side, &scene[k2].pose);
                d.set(&gpu, grid.energy(), &jf);
                decode_in.push((i, grid.energy(), jf));
            }
        }
        self.idx = idx;
        self.decode_in = decode_in;
        self.prepare_march(cameras, tm)
    }

    /// The prepared frame's decoder inputs per hand: (prepared hand, energy, per-joint
    /// features); empty with physics colour.
    pub fn decode_inputs(&self) -> &[(usize, f32, Vec<[f32; crate::nn::inputs::JOINT_IN]>)] {
        &self.decode_in
    }

    /// Queue the march half of a frame whose hands are skinned (`self.posed`, `self.idx`)
    /// and whose colour buffers will be written before the fill.
    fn prepare_march(&mut self, cameras: &[Camera], tm: ToneMap) -> Result<(), GpuError> {
        let p = self.prepared.clone();
        let gpu = self.gpu.clone();
        let idx = self.idx.clone();
        let posed_refs: Vec<&Posed> = self.posed.iter().collect();
        let views: &[Camera] = if self.knobs.cull { cameras } else { &[] };
        let voxel_size = place_march_prims(&p, &idx, &posed_refs, views, &mut self.buf);
        self.culled = self.buf.culled;
        let prims = GpuPrims::build(&self.buf, &idx);
        let per = p.hands[0].volumes.per_prim();
        for (k2, &i) in idx.iter().enumerate() {
            self.fills[i].set(&gpu, &prims.kept[k2], per, 0);
        }
        self.march.set(&gpu, &prims, cameras, self.knobs.step * voxel_size, self.knobs.t_min, p.spec.voxels)?;
        for (t, c) in self.tones.iter_mut().zip(cameras) {
            t.set(&gpu, tm, c.width as usize * c.height as usize);
        }
        Ok(())
    }

    /// For colour computed elsewhere on the device (the teacher): skin `scene` on the CPU for
    /// the primitives' placement and queue the fill, march and tone map; the hands' colour
    /// buffers must be written before [`GpuFrame::record_tail`].
    pub fn prepare_colour_given(
        &mut self,
        scene: &[SceneHand],
        cameras: &[Camera],
        tm: ToneMap,
    ) -> Result<(), GpuError> {
        let p = self.prepared.clone();
        let mut idx = Vec::new();
        for h in scene {
            let i = p.hands.iter().position(|t| t.side == h.side).ok_or_else(|| {
                GpuError::Validation(crate::render::RenderError::MissingHand(h.side.name()).to_string())
            })?;
            idx.push(i);
        }
        self.posed.resize_with(idx.len(), Posed::default);
        for (k2, (h, &i)) in scene.iter().zip(&idx).enumerate() {
            let m = h.pose.skinning_matrices(&p.subject.hands[i].skeleton);
            skin(&p.subject.hands[i].coarse, &m, &mut self.posed[k2]);
        }
        self.idx = idx;
        self.prepare_march(cameras, tm)
    }

    /// Record the prepared frame into `enc` (several frames may share one encoder: a batch
    /// of sessions in one submission). The caller resolves `timer` after the last frame.
    pub fn record(&self, enc: &mut wgpu::CommandEncoder, mut timer: Option<&mut Timer>) -> Result<(), GpuError> {
        self.record_features(enc, timer.as_deref_mut(), true);
        self.record_tail(enc, timer)
    }

    /// Record the hands' passes up to their colour; `decode`: run their own decoders too
    /// (false when a batch decoder colours them, between this and [`GpuFrame::record_tail`]).
    pub fn record_features(&self, enc: &mut wgpu::CommandEncoder, mut timer: Option<&mut Timer>, decode: bool) {
        let k = &self.kernels;
        for &i in &self.idx {
            self.hands[i].record(k, enc, timer.as_deref_mut());
            if let (true, Some(d)) = (decode, &self.decoders[i]) {
                let writes = timer.as_deref_mut().and_then(|t| t.pass("colour"));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("decoder"),
                    timestamp_writes: writes,
                });
                d.record(&k.infer, &mut pass);
            }
        }
    }

    /// Record the fill, march and tone map of the prepared frame.
    pub fn record_tail(&self, enc: &mut wgpu::CommandEncoder, mut timer: Option<&mut Timer>) -> Result<(), GpuError> {
        let k = &self.kernels;
        {
            let writes = timer.as_deref_mut().and_then(|t| t.pass("fill"));
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("fill"), timestamp_writes: writes });
            for &i in &self.idx {
                self.fills[i].record(&k.fill, &mut pass);
            }
        }
        for v in 0..self.march.active {
            let writes = timer.as_deref_mut().and_then(|t| t.pass("march"));
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("march"), timestamp_writes: writes });
            self.march.record(&k.march, &mut pass, v);
            drop(pass);
            let writes = timer.as_deref_mut().and_then(|t| t.pass("encode"));
            let mut pass = enc
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("encode"), timestamp_writes: writes });
            self.tones[v].record(&k.encode, &mut pass);
        }
        Ok(())
    }

    fn pixels(&self, v: usize) -> usize {
        let s = self.march.views[v].size;
        (s.0 * s.1) as usize
    }

    /// The last frame's premultiplied linear RGBA (view 0).
    pub fn read_rgba(&self) -> Result<Vec<[f32; 4]>, GpuError> {
        self.read_rgba_view(0)
    }

    pub fn read_rgba_view(&self, v: usize) -> Result<Vec<[f32; 4]>, GpuError> {
        self.gpu.read(&self.march.views[v].rgba, self.pixels(v))
    }

    /// The last frame's view depth (0 where nothing was hit; view 0).
    pub fn read_depth(&self) -> Result<Vec<f32>, GpuError> {
        self.read_depth_view(0)
    }

    pub fn read_depth_view(&self, v: usize) -> Result<Vec<f32>, GpuError> {
        self.gpu.read(&self.march.views[v].depth, self.pixels(v))
    }

    /// The last frame, tone-mapped: straight-alpha sRGB RGBA8 (encode-ready; view 0).
    pub fn read_rgba8(&self) -> Result<Vec<u8>, GpuError> {
        self.read_rgba8_view(0)
    }

    pub fn read_rgba8_view(&self, v: usize) -> Result<Vec<u8>, GpuError> {
        let words: Vec<u32> = self.gpu.read(&self.tones[v].rgba8, self.tones[v].pixels)?;
        Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
    }

    /// Poison every output of every pass (tests).
    pub fn poison(&self) {
        for h in &self.hands {
            h.poison(&self.gpu);
        }
        for b in &self.march.voxels {
            self.gpu.fill(b, super::POISON);
        }
        for (v, t) in self.march.views.iter().zip(&self.tones) {
            for b in [&v.rgba, &v.depth, &t.rgba8] {
                self.gpu.fill(b, super::POISON);
            }
        }
    }
}

/// Batch decoders of the shipped student, one per prepared subject and tier (keyed by its
/// address): frames recorded together share one decoder dispatch per layer.
#[derive(Default)]
pub struct BatchDecoders(std::sync::Mutex<Vec<(usize, GpuDecoder)>>);

impl BatchDecoders {
    /// Record `frames` (each prepared) into `enc`: hands, then one batched decode of every
    /// frame that shares the first decoding frame's subject and tier (their UV planes copied
    /// into the batch's slots, the colours copied back; two hands at least, else each frame
    /// decodes alone), then every frame's fill, march and tone map. Returns the hands decoded
    /// in the batch (0 when none was).
    pub fn record(
        &self,
        gpu: &Gpu,
        kernels: &Kernels,
        frames: &[&GpuFrame],
        enc: &mut wgpu::CommandEncoder,
        mut timer: Option<&mut Timer>,
    ) -> Result<usize, GpuError> {
        let key = |f: &GpuFrame| Arc::as_ptr(&f.prepared) as usize;
        let decoding = |f: &&&GpuFrame| !f.decode_inputs().is_empty();
        let group: Vec<&GpuFrame> = match frames.iter().find(decoding) {
            Some(first) => frames.iter().filter(decoding).filter(|f| key(f) == key(first)).copied().collect(),
            None => Vec::new(),
        };
        let hands: usize = group.iter().map(|f| f.decode_inputs().len()).sum();
        let model = group.first().and_then(|f| crate::nn::shipped::student(&f.prepared));
        let batched = hands >= 2 && model.is_some();
        for f in frames {
            let in_group = batched && group.iter().any(|g| std::ptr::eq(*g, *f));
            f.record_features(enc, timer.as_deref_mut(), !in_group);
        }
        if let (true, Some(model)) = (batched, model) {
            let p = group[0].prepared.clone();
            let mut all = self.0.lock().expect("lock");
            let pos = match all.iter().position(|(k, d)| *k == key(group[0]) && d.capacity >= hands) {
                Some(i) => i,
                None => {
                    let d = GpuDecoder::new_batch(
                        gpu,
                        &kernels.infer,
                        &model.fast,
                        &model.geoms.hands,
                        hands.next_power_of_two().max(8),
                    )?;
                    all.retain(|(k, _)| *k != key(group[0]));
                    all.push((key(group[0]), d));
                    all.len() - 1
                }
            };
            let dec = &mut all[pos].1;
            let (planes, colour) = dec.batch_io.as_ref().map(|(a, b)| (a.clone(), b.clone())).expect("a batch decoder");
            let n = p.spec.uv_res * p.spec.uv_res;
            let plane_bytes = (CHANNELS * n * 4) as u64;
            let colour_bytes = (n * 16) as u64;
            let mut slots = Vec::with_capacity(hands);
            let mut placed = Vec::with_capacity(hands);
            for f in &group {
                for (i, energy, jf) in f.decode_inputs() {
                    let slot = slots.len() as u64;
                    enc.copy_buffer_to_buffer(&f.hands[*i].project.planes, 0, &planes, slot * plane_bytes, plane_bytes);
                    slots.push(super::infer::InferSlot::new(*i, *energy, jf));
                    placed.push((*f, *i, slot));
                }
            }
            dec.set_slots(gpu, &slots);
            {
                let writes = timer.as_deref_mut().and_then(|t| t.pass("colour"));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("batch decoder"),
                    timestamp_writes: writes,
                });
                dec.record(&kernels.infer, &mut pass);
            }
            for (f, i, slot) in placed {
                enc.copy_buffer_to_buffer(&colour, slot * colour_bytes, &f.hands[i].colour.colour, 0, colour_bytes);
            }
        }
        for f in frames {
            f.record_tail(enc, timer.as_deref_mut())?;
        }
        Ok(if batched { hands } else { 0 })
    }
}
