//! The GPU backend: one frame on the device in one command buffer and one submission, every
//! buffer resident between the passes and between frames. What a frame computes is planned
//! by the same [`FrameState`] as the CPU renderer's, so each knob means the same here:
//! visibility is traced on the device (grid modes), or on the CPU for adaptive mode (it has
//! no device kernel) and uploaded as bits, or the resident bits are reused (`vis_every`,
//! `vis_tolerance`); feature and colour passes run only when the plan's caches miss. The CPU
//! skins once (the BVH and the primitive placement need the posed meshes) and uploads the
//! posed vertices; per frame go up only those, the light grid, the occluders when visibility
//! is traced, the primitive boxes and each view's screen-tile bins of them; the RGBA8 image
//! comes down.

use super::encode::TonePass;
use super::infer::GpuDecoder;
use super::march::{FillPass, GpuPrims, MarchPass};
use super::physics_colour::ColourPass;
use super::projection::ProjectPass;
use super::shading::{ShadeCell, ShadePass};
use super::sharp::SharpPass;
use super::visibility::{Occluders, SceneBins, VisPass};
use super::{Gpu, GpuError, Kernel, Timer};
use crate::camera::Camera;
use crate::encode::ToneMap;
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::features::sharp::SharpLights;
use crate::features::visibility::Tracer;
use crate::features::visibility::{VisDirections, Visibility};
use crate::features::PLANES;
use crate::frame::cpu::trace_visibility;
use crate::frame::state::{march_inputs, MarchInputs, Op};
use crate::frame::{
    place_march_prims, Backend, BatchFrame, FrameInput, FrameState, Knobs, MarchBuffers, Output, Prepared, RenderError,
    SceneHand, Timings,
};
use crate::mvp::march::Image;
use crate::nn::infer::FastStudentModel;
use crate::nn::inputs::joint_features;
use crate::subject::mesh::Posed;
use glam::Vec3A;
use std::sync::Arc;

type Vec4 = [f32; 4];

/// Most light-grid cells (64×64) and specular sub-directions per cell (8×8) a frame may use.
pub const MAX_CELLS: usize = 4096;
/// Directions the sharp bins' entries are sized for (up to the knob's bound).
const MAX_SHARP_BINS: usize = crate::features::sharp::MAX_SHARP;
pub const MAX_SUB_PER_CELL: usize = 64;

/// Every pipeline of the GPU path, compiled once per device.
pub struct Kernels {
    pub shading: Kernel,
    pub projection: Kernel,
    pub physics_colour: Kernel,
    pub encode: Kernel,
    pub visibility: Kernel,
    /// The visibility pass's binning entry (`bin` in visibility.wgsl).
    pub visibility_bin: Kernel,
    pub fill: Kernel,
    pub march: Kernel,
    /// The sharp lights' addition to the UV planes (`sharp.wgsl`).
    pub sharp: Kernel,
    pub infer: super::infer::InferKernels,
    /// The batch decoders of the frames recorded together on this device
    /// ([`GpuFrame::render_batch`]), built on the first batch that needs one.
    pub batch: BatchDecoders,
}

/// Where a frame's visibility comes from.
pub enum Vis<'a> {
    /// Every direction visible.
    Off,
    /// Bits traced on the CPU.
    Bits(&'a Visibility, &'a VisDirections),
    /// Traced on the device against the scene's `bins` (set for this frame, along `dirs`),
    /// rays offset `eps` along the normal.
    Trace { bins: &'a SceneBins, dirs: &'a VisDirections, eps: f32 },
    /// The bits already resident (traced or uploaded in an earlier frame along `dirs`).
    Keep(&'a VisDirections),
}

impl Kernels {
    pub fn new(gpu: &Gpu) -> Result<Kernels, GpuError> {
        gpu.checked(|| Kernels {
            shading: gpu.kernel("shading", super::shading::SOURCE),
            projection: gpu.kernel("projection", super::projection::SOURCE),
            physics_colour: gpu.kernel("physics_colour", super::physics_colour::SOURCE),
            encode: gpu.kernel("encode", super::encode::SOURCE),
            visibility: gpu.kernel("visibility", super::visibility::SOURCE),
            visibility_bin: gpu.kernel_at("visibility bin", super::visibility::SOURCE, "bin"),
            fill: gpu.kernel("fill", super::march::FILL_SOURCE),
            march: gpu.kernel("march", super::march::SOURCE),
            sharp: gpu.kernel("sharp", super::sharp::SOURCE),
            infer: super::infer::InferKernels::new(gpu),
            batch: BatchDecoders::default(),
        })
    }
}

/// The per-hand passes of a frame, in recording order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HandPass {
    Visibility,
    Shading,
    Projection,
    /// The sharp lights at the texels (trace, shading, addition to the planes).
    Sharp,
    Colour,
}

impl HandPass {
    const ALL: [HandPass; 5] =
        [HandPass::Visibility, HandPass::Shading, HandPass::Projection, HandPass::Sharp, HandPass::Colour];
    /// The stage's name (its timer's label, `Timings`' field).
    fn name(self) -> &'static str {
        match self {
            HandPass::Visibility => "visibility",
            HandPass::Shading => "shading",
            HandPass::Projection => "projection",
            HandPass::Sharp => "shading",
            HandPass::Colour => "colour",
        }
    }
}

/// One hand of one tier, resident on the device.
pub struct GpuHand {
    pub hand: usize,
    pub vertices: usize,
    /// Posed positions and normals (vec4 each), skinned on the CPU and uploaded.
    pub positions: wgpu::Buffer,
    pub normals: wgpu::Buffer,
    pub shade: ShadePass,
    pub project: ProjectPass,
    pub colour: ColourPass,
    pub vis_pass: VisPass,
    /// The sharp lights' passes over the texels ([`SharpPass`]).
    pub sharp: SharpPass,
    /// Whether this frame runs them.
    sharp_due: bool,
    /// Whether this frame traces visibility on the device.
    trace: bool,
    /// Whether this frame runs the feature passes (false: the resident features hold).
    features: bool,
    /// Whether this frame's colour is computed (false: the resident colours hold).
    colour_due: bool,
    /// Whether the physics-colour pass runs (false when a decoder writes the colour).
    pub physics: bool,
    /// u32 words per vertex of the resident visibility bits (0: none yet).
    vis_words: usize,
    cells: wgpu::Buffer,
    sub_dirs: wgpu::Buffer,
    vis: wgpu::Buffer,
    vis_words_cap: usize,
    // Per-frame staging, reused.
    staging: Vec<[f32; 4]>,
    cell_buf: Vec<ShadeCell>,
    sub_buf: Vec<[f32; 4]>,
    vis_buf: Vec<u32>,
}

impl GpuHand {
    /// Upload hand `hand` of `prepared` (rest mesh, texel table, materials); its visibility
    /// pass reads the scene's `bins`.
    pub fn new(
        gpu: &Gpu,
        k: &Kernels,
        prepared: &Prepared,
        hand: usize,
        bins: &SceneBins,
        sharp_bins: &SceneBins,
    ) -> Result<GpuHand, GpuError> {
        gpu.checked(|| {
            let mesh = &prepared.subject.hands[hand].coarse;
            let ht = &prepared.hands[hand];
            let vertices = mesh.vertex_count();
            let positions = gpu.storage("posed positions", (vertices * 16) as u64);
            let normals = gpu.storage("posed normals", (vertices * 16) as u64);
            let cells = gpu.storage("light cells", (MAX_CELLS * 32) as u64);
            let sub_dirs = gpu.storage("sub directions", (MAX_CELLS * MAX_SUB_PER_CELL * 16) as u64);
            let vis_words_cap = MAX_CELLS.div_ceil(64) * 2;
            let vis = gpu.storage("visibility bits", (vertices * vis_words_cap * 4) as u64);
            let shade = ShadePass::new(gpu, &k.shading, vertices, &positions, &normals, &cells, &sub_dirs, &vis);
            let vis_pass = VisPass::new(gpu, &k.visibility, bins, &positions, &normals, &ht.dedup.dup_of, &vis);
            let project = ProjectPass::new(gpu, &k.projection, mesh, &ht.table, &shade.features);
            let colour = ColourPass::new(gpu, &k.physics_colour, ht, &project.planes);
            let kernels = (&k.visibility, &k.sharp);
            let sharp = SharpPass::new(gpu, kernels, sharp_bins, ht, MAX_SUB_PER_CELL, &project.planes);
            GpuHand {
                hand,
                vertices,
                positions,
                normals,
                shade,
                project,
                colour,
                vis_pass,
                sharp,
                sharp_due: false,
                trace: false,
                features: true,
                colour_due: true,
                physics: true,
                vis_words: 0,
                cells,
                sub_dirs,
                vis,
                vis_words_cap,
                staging: Vec::new(),
                cell_buf: Vec::new(),
                sub_buf: Vec::new(),
                vis_buf: Vec::new(),
            }
        })
    }

    /// Queue this frame's inputs: the posed mesh (skinned on the CPU), the light grid, the
    /// visibility and the eye; the feature and colour passes then run in [`GpuHand::record`].
    pub fn set_frame(
        &mut self,
        gpu: &Gpu,
        posed: &Posed,
        grid: &ShadingGrid,
        vis: Vis<'_>,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        let cells = grid.dirs.len();
        let ns2 = grid.ns * grid.ns;
        if cells > MAX_CELLS {
            return Err(GpuError::Capacity { pass: "shading", what: "light grid cells", most: MAX_CELLS, got: cells });
        }
        if ns2 > MAX_SUB_PER_CELL {
            let what = "sub-directions per cell";
            return Err(GpuError::Capacity { pass: "shading", what, most: MAX_SUB_PER_CELL, got: ns2 });
        }
        if posed.positions.len() != self.vertices {
            let got = posed.positions.len();
            return Err(GpuError::Mismatch { what: "posed mesh vertices", expected: self.vertices, got });
        }
        for (buf, v, w) in [(&self.positions, &posed.positions, 1.0), (&self.normals, &posed.normals, 0.0)] {
            self.staging.clear();
            self.staging.extend(v.iter().map(|p| [p.x, p.y, p.z, w]));
            gpu.queue.write_buffer(buf, 0, bytemuck::cast_slice(&self.staging));
        }
        let vdirs = match &vis {
            Vis::Off => None,
            Vis::Bits(_, d) | Vis::Trace { dirs: d, .. } | Vis::Keep(d) => Some(*d),
        };
        super::shading::cells(grid, vdirs, &mut self.cell_buf);
        gpu.queue.write_buffer(&self.cells, 0, bytemuck::cast_slice(&self.cell_buf));
        if ns2 > 1 {
            self.sub_buf.clear();
            self.sub_buf.extend(grid.sub_dirs.iter().zip(&grid.sub_share).map(|(d, s)| [d.x, d.y, d.z, *s]));
            gpu.queue.write_buffer(&self.sub_dirs, 0, bytemuck::cast_slice(&self.sub_buf));
        }
        self.trace = false;
        self.sharp_due = false;
        self.features = true;
        self.colour_due = true;
        let mut words = 0;
        if let Vis::Trace { bins, dirs, eps } = &vis {
            if dirs.dirs.len() != bins.scene.dirs as usize {
                let (expected, got) = (bins.scene.dirs as usize, dirs.dirs.len());
                return Err(GpuError::Mismatch { what: "visibility directions against the bins'", expected, got });
            }
            self.vis_pass.set(gpu, bins, *eps);
            self.trace = true;
            words = self.vis_pass.stride;
        }
        if let Vis::Bits(v, _) = &vis {
            words = 2 * v.words;
            if v.words * 2 > self.vis_words_cap {
                let most = self.vis_words_cap / 2;
                return Err(GpuError::Capacity { pass: "shading", what: "visibility words", most, got: v.words });
            }
            if v.bits.len() != v.words * self.vertices {
                let expected = v.words * self.vertices;
                return Err(GpuError::Mismatch { what: "visibility bits", expected, got: v.bits.len() });
            }
            super::shading::vis_words(v, &mut self.vis_buf);
            gpu.queue.write_buffer(&self.vis, 0, bytemuck::cast_slice(&self.vis_buf));
        }
        if let Vis::Keep(_) = &vis {
            if self.vis_words == 0 {
                return Err(GpuError::KeptUntraced);
            }
            words = self.vis_words;
        }
        self.vis_words = words;
        self.shade.set_params(gpu, &super::shading::params(grid, words, eye, self.vertices));
        Ok(())
    }

    /// Keep this frame's features (and, unless `colour`, its colours) from the last frame
    /// that computed them: nothing of this hand's is recorded but what `colour` asks.
    pub fn keep_features(&mut self, colour: bool) {
        self.trace = false;
        self.sharp_due = false;
        self.features = false;
        self.colour_due = colour;
    }

    /// Whether the colour stage runs this frame (a decoder's too).
    pub fn colour_due(&self) -> bool {
        self.colour_due
    }

    /// Whether this frame runs `pass` of this hand (what [`GpuHand::set_frame`] or
    /// [`GpuHand::keep_features`] queued from the plan).
    fn due(&self, pass: HandPass) -> bool {
        match pass {
            HandPass::Visibility => self.trace && self.features,
            HandPass::Shading | HandPass::Projection => self.features,
            HandPass::Sharp => self.features && self.sharp_due,
            HandPass::Colour => self.physics && self.colour_due,
        }
    }

    /// Record the passes this frame needs; with a timer, each in its own timed compute pass.
    pub fn record(&self, k: &Kernels, enc: &mut wgpu::CommandEncoder, timer: Option<&mut Timer>) {
        let record = |pass: HandPass, p: &mut wgpu::ComputePass<'_>| match pass {
            HandPass::Visibility => self.vis_pass.record(&k.visibility, p),
            HandPass::Shading => self.shade.record(&k.shading, p),
            HandPass::Projection => self.project.record(&k.projection, p),
            HandPass::Sharp => self.sharp.record((&k.visibility, &k.sharp), p),
            HandPass::Colour => self.colour.record(&k.physics_colour, p),
        };
        let stages = HandPass::ALL.into_iter().filter(|&p| self.due(p));
        match timer {
            Some(t) => {
                for pass_of in stages {
                    let name = pass_of.name();
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some(name),
                        timestamp_writes: t.pass(name),
                    });
                    record(pass_of, &mut pass);
                }
            }
            None => {
                // One pass: wgpu orders the dispatches by their buffer dependencies.
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("features"),
                    timestamp_writes: None,
                });
                for pass_of in stages {
                    record(pass_of, &mut pass);
                }
            }
        }
    }

    /// One frame in one submission (see [`GpuHand::set_frame`] for the inputs).
    pub fn run(
        &mut self,
        gpu: &Gpu,
        k: &Kernels,
        posed: &Posed,
        grid: &ShadingGrid,
        vis: Vis<'_>,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        let bins = if let Vis::Trace { bins, .. } = &vis { Some(*bins) } else { None };
        self.set_frame(gpu, posed, grid, vis, eye)?;
        let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        if let Some(b) = bins {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("bin"), timestamp_writes: None });
            b.record(&k.visibility_bin, &mut pass);
        }
        self.record(k, &mut enc, None);
        gpu.queue.submit([enc.finish()]);
        Ok(())
    }

    /// Queue this frame's sharp lights (after [`GpuHand::set_frame`]): the hand's texel
    /// points, traced against `bins` (set along `lights.dirs`), their terms added to the
    /// planes after the projection.
    pub fn set_sharp(
        &mut self,
        gpu: &Gpu,
        lights: &SharpLights,
        texels: &Posed,
        bins: &SceneBins,
        eps: f32,
        eye: Vec3A,
    ) -> Result<(), GpuError> {
        self.sharp.set(gpu, lights, texels, bins, eps, eye)?;
        self.sharp_due = true;
        Ok(())
    }

    /// Posed positions and normals (xyz of each vec4).
    pub fn read_posed(&self, gpu: &Gpu) -> Result<(Vec<Vec4>, Vec<Vec4>), GpuError> {
        Ok((gpu.read(&self.positions, self.vertices)?, gpu.read(&self.normals, self.vertices)?))
    }

    pub fn read_features(&self, gpu: &Gpu) -> Result<Vec<[f32; PLANES]>, GpuError> {
        gpu.read(&self.shade.features, self.vertices)
    }

    pub fn read_planes(&self, gpu: &Gpu) -> Result<Vec<f32>, GpuError> {
        gpu.read(&self.project.planes, self.project.texels * PLANES)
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
        for b in [&self.positions, &self.normals, &self.shade.features, &self.project.planes, &self.colour.colour] {
            gpu.fill(b, super::POISON);
        }
    }
}

/// A whole frame on the device (the GPU [`Backend`]): per hand visibility → shading →
/// projection → colour (physics, or the student decoder after [`GpuFrame::set_student`]) →
/// voxel fill, then per view (one, or a stereo pair sharing the features) the march and the
/// tone map, all in one command buffer, each pass only when this frame's plan needs it (see
/// the module docs). The CPU skins and places the primitives.
pub struct GpuFrame {
    pub gpu: Arc<Gpu>,
    pub kernels: Arc<Kernels>,
    pub prepared: Arc<Prepared>,
    /// The plan and caches, shared in kind with the CPU renderer (its knobs included).
    pub state: FrameState,
    pub hands: Vec<GpuHand>,
    /// The student decoder per hand, when one is set (physics colour otherwise).
    decoders: Vec<Option<GpuDecoder>>,
    fills: Vec<FillPass>,
    pub march: MarchPass,
    /// Tone map per view.
    pub tones: Vec<TonePass>,
    /// The scene's binned triangles for visibility on the device, shared by the hands.
    bins: SceneBins,
    /// Whether this frame bins (some hand traces visibility on the device).
    bin_due: bool,
    /// The scene binned along the sharp lights' directions, and whether this frame bins it.
    sharp_bins: SceneBins,
    sharp_bin_due: bool,
    /// Each prepared hand's texel points for the sharp lights (interpolated on the CPU).
    texel_points: Vec<Posed>,
    /// Visibility traced on the CPU (adaptive mode), per prepared hand, and its tracer.
    cpu_vis: Vec<Visibility>,
    tracer: Tracer,
    /// Which decoder colours frames (0 without one; keys the colour cache).
    model_id: u64,
    /// The student set by [`GpuFrame::set_student`] (batched decodes use its weights).
    student: Option<Arc<FastStudentModel>>,
    model_name: &'static str,
    /// CPU-side stage times of the prepared frame (skinning, BVH, CPU visibility).
    timings: Timings,
    buf: MarchBuffers,
    /// Prepared-hand indices of the frame being recorded.
    idx: Vec<usize>,
    /// Per hand of the prepared frame: (prepared hand, light energy, per-joint features), the
    /// decoder's inputs besides the UV planes (a batch decoder reads them from here).
    decode_in: Vec<(usize, f32, Vec<[f32; crate::nn::inputs::JOINT_IN]>)>,
    /// Primitives the last frame culled.
    pub culled: usize,
    /// Whether the prepared frame fills and marches (false: a texture frame, the texel
    /// colours are its output).
    marching: bool,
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
        knobs.validate()?;
        // Room for every hand's triangles (the scene's) along the tier's light grid; a
        // larger grid still fits, with less room per direction.
        let max_tris = prepared.subject.hands.iter().map(|h| h.coarse.triangles.len()).sum();
        let bins = gpu.checked(|| {
            SceneBins::new(
                &gpu,
                &kernels.visibility_bin,
                max_tris,
                MAX_CELLS,
                prepared.spec.env[0] * prepared.spec.env[1],
            )
        })?;
        let sharp_bins = gpu.checked(|| {
            SceneBins::new(&gpu, &kernels.visibility_bin, max_tris, crate::features::sharp::MAX_SHARP, MAX_SHARP_BINS)
        })?;
        let mut hands = Vec::new();
        for i in 0..prepared.hands.len() {
            hands.push(GpuHand::new(&gpu, &kernels, &prepared, i, &bins, &sharp_bins)?);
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
            state: FrameState::new(prepared.clone(), knobs),
            cpu_vis: (0..hands.len()).map(|_| Visibility::default()).collect(),
            tracer: Tracer::default(),
            bins,
            bin_due: false,
            sharp_bins,
            sharp_bin_due: false,
            texel_points: (0..prepared.hands.len()).map(|_| Posed::default()).collect(),
            prepared,
            decoders: (0..hands.len()).map(|_| None).collect(),
            hands,
            fills,
            march,
            tones,
            model_id: 0,
            student: None,
            model_name: "physics",
            timings: Timings::default(),
            buf: MarchBuffers::default(),
            idx: Vec::new(),
            decode_in: Vec::new(),
            culled: 0,
            marching: false,
        })
    }

    /// Colour with the student `model` (its decoder on the device for every hand it has a
    /// geometry for), or with physics colour when None.
    pub fn set_student(&mut self, model: Option<Arc<FastStudentModel>>) -> Result<(), GpuError> {
        for (i, h) in self.hands.iter_mut().enumerate() {
            self.decoders[i] = match model.as_deref() {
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
        self.model_id = model.as_ref().map_or(0, |m| Arc::as_ptr(m) as u64);
        self.model_name = model.as_deref().map_or("physics", crate::frame::ColourModel::name);
        self.student = model;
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
        self.prepare_output(scene, grid, sgrid, cameras, eye, tm, Output::Views)
    }

    /// [`GpuFrame::prepare`] for either output: a texture frame ends at the texel colours.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare_output(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        cameras: &[Camera],
        eye: Vec3A,
        tm: ToneMap,
        output: Output,
    ) -> Result<(), GpuError> {
        let r = self.prepare_planned(scene, grid, sgrid, cameras, eye, tm, output);
        if r.is_err() {
            // The plan assumed this frame's passes would run: recompute everything next time.
            self.state.clear_caches();
        }
        r
    }

    #[allow(clippy::too_many_arguments)]
    fn prepare_planned(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        cameras: &[Camera],
        eye: Vec3A,
        tm: ToneMap,
        output: Output,
    ) -> Result<(), GpuError> {
        let p = self.prepared.clone();
        let gpu = self.gpu.clone();
        let plan = self.state.plan(scene, grid, sgrid, eye, self.model_id, output)?;
        let mut t = Timings { lbs: plan.lbs_s, ..Timings::default() };
        self.bin_due = false;
        self.sharp_bin_due = false;
        // Where this frame's bits come from: traced on the device along these directions,
        // traced on the CPU (adaptive), or, with neither, the resident ones.
        let mut device_trace: Option<Arc<VisDirections>> = None;
        let mut cpu_trace = false;
        let mut shaded = false;
        let mut colour = false;
        let mut decode_in = Vec::new();
        for op in &plan.ops {
            match op {
                // Grid modes trace on the device: the scene binned once per direction, each
                // hand's rays against the bins (recorded with the hands' passes).
                Op::Trace { dirs, fine: None } => {
                    let s1 = std::time::Instant::now();
                    let scene: Vec<_> = plan
                        .idx
                        .iter()
                        .map(|&i| (&p.subject.hands[i].coarse, self.state.posed(i), p.hands[i].facing))
                        .collect();
                    let occ = Occluders::build(&scene);
                    self.bins.set(&gpu, &occ, dirs)?;
                    self.bin_due = true;
                    device_trace = Some(dirs.clone());
                    t.bvh = s1.elapsed().as_secs_f64();
                }
                // Adaptive refinement has no device kernel: traced on the CPU, the bits go up.
                Op::Trace { dirs, fine: Some(fine) } => {
                    trace_visibility(
                        &self.state,
                        &plan.idx,
                        dirs,
                        Some(fine),
                        &mut self.tracer,
                        &mut self.cpu_vis,
                        &mut t,
                    );
                    cpu_trace = true;
                }
                // The plan checked that `sgrid` holds the `spec_sub` sub-cells it names. The
                // shading and projection passes are queued together (`GpuHand::set_frame`).
                Op::Shade { vis, eye, spec_sub: _, sharp } => {
                    let g = sharp.as_ref().map_or(sgrid, |s| &s.rest);
                    for &i in &plan.idx {
                        let v = match (vis, &device_trace) {
                            (None, _) => Vis::Off,
                            (Some(_), Some(dirs)) => Vis::Trace { bins: &self.bins, dirs, eps: p.hands[i].eps },
                            (Some(d), None) if cpu_trace => Vis::Bits(&self.cpu_vis[i], d),
                            (Some(d), None) => Vis::Keep(d),
                        };
                        self.hands[i].set_frame(&gpu, self.state.posed(i), g, v, *eye)?;
                    }
                    shaded = true;
                }
                Op::Project => {}
                // The texel points on the CPU (as the CPU backend's), the scene binned along
                // the sharp directions; each hand's passes follow its projection.
                Op::Sharp { lights, eye } => {
                    let s1 = std::time::Instant::now();
                    let scene: Vec<_> = plan
                        .idx
                        .iter()
                        .map(|&i| (&p.subject.hands[i].coarse, self.state.posed(i), p.hands[i].facing))
                        .collect();
                    let occ = Occluders::build(&scene);
                    self.sharp_bins.set(&gpu, &occ, &lights.dirs)?;
                    self.sharp_bin_due = true;
                    for &i in &plan.idx {
                        let ht = &p.hands[i];
                        let pts = &mut self.texel_points[i];
                        crate::features::sharp::texel_points(
                            &p.subject.hands[i].coarse,
                            &ht.table,
                            self.state.posed(i),
                            pts,
                        );
                        self.hands[i].set_sharp(&gpu, lights, pts, &self.sharp_bins, ht.eps, *eye)?;
                    }
                    t.bvh += s1.elapsed().as_secs_f64();
                }
                Op::Colour { learned: _, energy } => {
                    colour = true;
                    // With a student the decoders colour the texels, else the physics pass.
                    for (k2, &i) in plan.idx.iter().enumerate() {
                        if let Some(d) = &mut self.decoders[i] {
                            let jf = joint_features(p.hands[i].side, &scene[k2].pose);
                            d.set(&gpu, *energy, &jf);
                            decode_in.push((i, *energy, jf));
                        }
                    }
                }
                // The march half: `prepare_march`; a texture frame has none.
                Op::Fill { .. } | Op::March { .. } | Op::Texture => {}
            }
        }
        if !shaded {
            for &i in &plan.idx {
                self.hands[i].keep_features(colour);
            }
        }
        let march = plan.march();
        self.idx = plan.idx;
        self.decode_in = decode_in;
        self.timings = t;
        self.marching = march.is_some();
        match march {
            Some(m) => self.prepare_march(cameras, tm, m),
            None => Ok(()),
        }
    }

    /// The prepared frame's decoder inputs per hand: (prepared hand, energy, per-joint
    /// features); empty with physics colour.
    pub fn decode_inputs(&self) -> &[(usize, f32, Vec<[f32; crate::nn::inputs::JOINT_IN]>)] {
        &self.decode_in
    }

    /// Queue the march half of a frame whose hands are skinned (`self.posed`, `self.idx`)
    /// and whose colour buffers will be written before the fill.
    fn prepare_march(&mut self, cameras: &[Camera], tm: ToneMap, m: MarchInputs) -> Result<(), GpuError> {
        let p = self.prepared.clone();
        let gpu = self.gpu.clone();
        let idx = self.idx.clone();
        let posed_refs: Vec<&Posed> = idx.iter().map(|&i| self.state.posed(i)).collect();
        let views: &[Camera] = if m.cull { cameras } else { &[] };
        let voxel_size = place_march_prims(&p, &idx, &posed_refs, views, &mut self.buf);
        self.culled = self.buf.culled;
        let prims = GpuPrims::build(&self.buf, &idx);
        let per = p.hands[0].volumes.per_prim();
        for (k2, &i) in idx.iter().enumerate() {
            self.fills[i].set(&gpu, &prims.kept[k2], per, 0);
        }
        self.march.set(&gpu, &prims, cameras, m.step * voxel_size, m.t_min, p.spec.voxels)?;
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
        let (idx, _, _) = self.state.pose(scene)?;
        self.idx = idx;
        self.marching = true;
        let march = march_inputs(&self.state.march_ops()).expect("march_ops holds the fill and the march");
        self.prepare_march(cameras, tm, march)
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
        if self.bin_due {
            let writes = timer.as_deref_mut().and_then(|t| t.pass("visibility"));
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("bin"), timestamp_writes: writes });
            self.bins.record(&k.visibility_bin, &mut pass);
        }
        if self.sharp_bin_due {
            let writes = timer.as_deref_mut().and_then(|t| t.pass("visibility"));
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sharp bin"),
                timestamp_writes: writes,
            });
            self.sharp_bins.record(&k.visibility_bin, &mut pass);
        }
        for &i in &self.idx {
            self.hands[i].record(k, enc, timer.as_deref_mut());
            if let (true, true, Some(d)) = (decode, self.hands[i].colour_due(), &self.decoders[i]) {
                let writes = timer.as_deref_mut().and_then(|t| t.pass("colour"));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("decoder"),
                    timestamp_writes: writes,
                });
                d.record(&k.infer, &mut pass);
            }
        }
    }

    /// Record the fill, march and tone map of the prepared frame (none for a texture frame).
    pub fn record_tail(&self, enc: &mut wgpu::CommandEncoder, mut timer: Option<&mut Timer>) -> Result<(), GpuError> {
        let k = &self.kernels;
        if !self.marching {
            return Ok(());
        }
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

/// A device failure as the frame's error (a frame error the plan found stays itself).
fn device_error(e: GpuError) -> RenderError {
    match e {
        GpuError::Frame(e) => e,
        e => RenderError::Device(e.into()),
    }
}

impl GpuFrame {
    /// Render `frames` (all on one device) in one submission: each prepared, then recorded
    /// with their student decodes sharing one dispatch per layer ([`BatchDecoders`]); `timer`
    /// times each pass (the caller resolves and reads it). Each frame's `gpu` time is the
    /// submission's wall time; a frame whose inputs the device refused gets that error and
    /// is left out of the submission.
    pub fn render_batch_timed(frames: &mut [BatchFrame<'_, GpuFrame>], mut timer: Option<&mut Timer>) {
        let Some(first) = frames.first() else { return };
        let (gpu, kernels) = (first.backend.gpu.clone(), first.backend.kernels.clone());
        for f in frames.iter_mut() {
            f.result = if !Arc::ptr_eq(&f.backend.gpu, &gpu) {
                Err(RenderError::NotTaken { backend: "gpu", what: "a batch whose frames are on another device".into() })
            } else if !f.backend.takes(&f.input) {
                Err(RenderError::NotTaken {
                    backend: "gpu",
                    what: format!(
                        "{} views{} (at most {}, shaded at one eye)",
                        f.input.views.len(),
                        if f.input.eye.is_none() { " each at its own eye" } else { "" },
                        super::march::MAX_VIEWS
                    ),
                })
            } else {
                let i = f.input;
                f.backend
                    .prepare_output(i.scene, i.grid, i.sgrid, i.views, i.pass_eye(0), i.tone, i.output)
                    .map(|()| f.backend.timings)
                    .map_err(device_error)
            };
        }
        let t0 = std::time::Instant::now();
        let run = gpu.checked(|| {
            let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("batch") });
            let refs: Vec<&GpuFrame> = frames.iter().filter(|f| f.result.is_ok()).map(|f| &*f.backend).collect();
            let hands = kernels.batch.record(&gpu, &kernels, &refs, &mut enc, timer.as_deref_mut())?;
            if let Some(t) = timer {
                t.resolve(&mut enc);
            }
            gpu.queue.submit([enc.finish()]);
            gpu.wait()?;
            Ok::<usize, GpuError>(hands)
        });
        let secs = t0.elapsed().as_secs_f64();
        match run.and_then(|r| r).map_err(|e| RenderError::Device(e.into())) {
            Ok(hands) => {
                if hands > 0 {
                    metrics::histogram!("relit_decode_batch_hands").record(hands as f64);
                }
                for f in frames.iter_mut() {
                    if let Ok(t) = &mut f.result {
                        t.gpu = secs;
                    }
                }
            }
            Err(e) => {
                for f in frames.iter_mut() {
                    if f.result.is_ok() {
                        // The plan assumed the passes ran: recompute everything next time.
                        f.backend.state.clear_caches();
                        f.result = Err(e.clone());
                    }
                }
            }
        }
    }
}

impl Backend for GpuFrame {
    fn device(&self) -> String {
        format!("gpu: {}", self.gpu.info.name)
    }

    fn model_name(&self) -> &'static str {
        self.model_name
    }

    /// One submission for every view; the device's wall time (submission to idle) is `gpu`.
    fn render(&mut self, input: &FrameInput) -> Result<Timings, RenderError> {
        let mut one = [BatchFrame::new(self, *input)];
        Self::render_batch(&mut one);
        let [f] = one;
        f.result
    }

    /// At most a stereo pair, shaded at one eye (a single view at its own).
    fn takes(&self, input: &FrameInput) -> bool {
        input.views.len() <= super::march::MAX_VIEWS && (input.eye.is_some() || input.views.len() <= 1)
    }

    fn render_batch(frames: &mut [BatchFrame<'_, Self>]) {
        Self::render_batch_timed(frames, None);
    }

    fn read_view(&self, v: usize, out: &mut Image) -> Result<(), RenderError> {
        self.check_view(v)?;
        let dev = |e: GpuError| RenderError::Device(e.into());
        let (w, h) = self.march.views[v].size;
        out.width = w as usize;
        out.height = h as usize;
        out.rgba = self.read_rgba_view(v).map_err(dev)?;
        out.depth = self.read_depth_view(v).map_err(dev)?;
        Ok(())
    }

    fn read_rgba8(&self, v: usize, out: &mut Vec<u8>) -> Result<(), RenderError> {
        self.check_view(v)?;
        *out = self.read_rgba8_view(v).map_err(|e| RenderError::Device(e.into()))?;
        Ok(())
    }

    fn read_depth(&self, v: usize, out: &mut Vec<f32>) -> Result<(), RenderError> {
        self.check_view(v)?;
        *out = self.read_depth_view(v).map_err(|e| RenderError::Device(e.into()))?;
        Ok(())
    }

    fn read_texture(&self, k: usize, out: &mut Vec<[f32; 3]>) -> Result<(), RenderError> {
        let &i = self.idx.get(k).ok_or(RenderError::NoView { view: k, views: self.idx.len() })?;
        let c = self.hands[i].read_colour(&self.gpu).map_err(|e| RenderError::Device(e.into()))?;
        out.clear();
        out.extend(c.iter().map(|c| [c[0], c[1], c[2]]));
        Ok(())
    }

    fn state(&self) -> &FrameState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut FrameState {
        &mut self.state
    }
}

impl GpuFrame {
    /// View `v` was marched by the last frame.
    fn check_view(&self, v: usize) -> Result<(), RenderError> {
        let views = if self.marching { self.march.active } else { 0 };
        if v >= views {
            return Err(RenderError::NoView { view: v, views });
        }
        Ok(())
    }
}

/// Batch decoders, one per (prepared subject and tier, student), keyed by their addresses:
/// frames recorded together share one decoder dispatch per layer.
#[derive(Default)]
pub struct BatchDecoders(std::sync::Mutex<Vec<((usize, usize), GpuDecoder)>>);

impl BatchDecoders {
    /// Record `frames` (each prepared) into `enc`: hands, then one batched decode of every
    /// frame that shares the first decoding frame's subject, tier and student (their UV planes copied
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
        let key = |f: &GpuFrame| (Arc::as_ptr(&f.prepared) as usize, f.model_id as usize);
        let decoding = |f: &&&GpuFrame| !f.decode_inputs().is_empty();
        let group: Vec<&GpuFrame> = match frames.iter().find(decoding) {
            Some(first) => frames.iter().filter(decoding).filter(|f| key(f) == key(first)).copied().collect(),
            None => Vec::new(),
        };
        let hands: usize = group.iter().map(|f| f.decode_inputs().len()).sum();
        let model = group.first().and_then(|f| f.student.clone());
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
            let plane_bytes = (PLANES * n * 4) as u64;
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
