//! The frame: the stage boundary that every caller renders through (the CLI, the gRPC
//! sessions, `relit bench` and `relit bench trade`). It owns
//! - the knobs, their presets and validation ([`knobs`]);
//! - the subject prepared for a tier ([`tier`]) and the colour-model trait a learned colour
//!   stage implements ([`ColourModel`]);
//! - the per-frame inputs and the per-session caches that decide what a frame must compute
//!   ([`state::FrameState`]): hand indices, posed meshes, the visibility schedule
//!   (`vis_every`, `vis_tolerance`), visibility directions, feature and colour keys;
//! - primitive placement and voxel fill ([`place`]);
//! - the [`Backend`] trait, implemented by the CPU reference ([`cpu::Renderer`]) and by the
//!   GPU frame (`crate::gpu::backend::GpuFrame`).
//!
//! Both backends plan each frame with the same [`state::FrameState`], so every knob means
//! the same on both by construction; `docs/architecture.md` describes the data flow.

pub mod cpu;
pub mod knobs;
pub mod place;
pub mod raster;
pub mod scene;
pub mod state;
pub mod tier;

pub use cpu::Renderer;
pub use knobs::{preset, KnobOverrides, Knobs, Preset, VisMode, PRESETS};
pub use place::{fill_march_scene, occupied_world_bounds, place_march_prims, MarchBuffers};
pub use state::{FramePlan, FrameState};
pub use tier::{lobe_weights, physics_colour, HandTier, Prepared};

use crate::camera::Camera;
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::math::Side;
use crate::mvp::march::Image;
use crate::subject::pose::Pose;

/// One hand's input to a learned colour model: its UV feature planes (12 × res², unnormalised),
/// its pose and the envmap energy s.
pub struct ColourIn<'a> {
    pub hand: usize,
    pub side: crate::math::Side,
    pub uv: &'a [f32],
    pub pose: &'a Pose,
    pub energy: f32,
}

/// A learned colour stage (the student decoder): every hand of the frame in one batch.
/// Implemented in `nn`; the renderer only sees this trait (module dependencies run one way).
pub trait ColourModel: Send + Sync {
    /// Which model produced the colours (reported with every frame).
    fn name(&self) -> &'static str;
    /// Texel colours (res² RGB) for each input into `out[i]`.
    fn colour(&self, inputs: &[ColourIn], out: &mut [Vec<[f32; 3]>]);
    /// The `sharp` knob its inputs were computed with when it was trained (a student's
    /// `NetSpec::sharp`): the value a render with it takes where the caller set none
    /// ([`KnobOverrides::resolve_for`]).
    fn sharp(&self) -> usize {
        0
    }
}

/// One hand in a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneHand {
    pub side: Side,
    pub pose: Pose,
}

/// Wall time of each stage of the last frame, seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    pub lbs: f64,
    /// Visibility's scene set-up outside its stage: the GPU backend's occluder build for
    /// upload (the name, and the wire's `bvh_s`, are from when this built an obvhs BVH); 0 on
    /// the CPU, whose tracer sets up inside `visibility`.
    pub bvh: f64,
    pub visibility: f64,
    pub shading: f64,
    pub projection: f64,
    pub colour: f64,
    pub march: f64,
    /// The device's wall time for the frame's submission (the GPU backend; 0 on the CPU).
    /// Not a stage: the device runs the stages above it that the CPU did not.
    pub gpu: f64,
}

impl Timings {
    pub const STAGES: [&'static str; 7] = ["lbs", "bvh", "visibility", "shading", "projection", "colour", "march"];
    pub fn get(&self, stage: &str) -> f64 {
        match stage {
            "lbs" => self.lbs,
            "bvh" => self.bvh,
            "visibility" => self.visibility,
            "shading" => self.shading,
            "projection" => self.projection,
            "colour" => self.colour,
            "march" => self.march,
            _ => 0.0,
        }
    }
    pub fn total(&self) -> f64 {
        Self::STAGES.iter().map(|s| self.get(s)).sum::<f64>() + self.gpu
    }
}

/// Cache counters of one renderer (a session).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    pub pose_hits: u64,
    pub pose_misses: u64,
    pub feature_hits: u64,
    pub feature_misses: u64,
    /// The texel colours reused (same features, energy and model: no decode).
    pub colour_hits: u64,
    pub colour_misses: u64,
}

impl CacheStats {
    /// Both counts added (a session whose frames ran on both backends).
    pub fn plus(self, o: CacheStats) -> CacheStats {
        CacheStats {
            pose_hits: self.pose_hits + o.pose_hits,
            pose_misses: self.pose_misses + o.pose_misses,
            feature_hits: self.feature_hits + o.feature_hits,
            feature_misses: self.feature_misses + o.feature_misses,
            colour_hits: self.colour_hits + o.colour_hits,
            colour_misses: self.colour_misses + o.colour_misses,
        }
    }
}

/// Why a frame could not be rendered.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    #[error("the subject has no {0} hand")]
    MissingHand(&'static str),
    #[error("`hands` must name each hand at most once, got {0} twice")]
    DuplicateHand(&'static str),
    #[error("`knobs.{field}` must be {bound}, got {value}")]
    Knob { field: &'static str, bound: &'static str, value: String },
    /// The light grid (or its shading layout) was built for other specular sub-cells than
    /// the knobs ask: the caller must build it with `knobs.spec_sub`.
    #[error(
        "`knobs.spec_sub` is {knob}, but the light grid was built with {grid} sub-cells per axis \
         (its shading layout with {shading}); build both with the knobs' spec_sub"
    )]
    GridMismatch { knob: usize, grid: usize, shading: usize },
    /// A view the last frame did not render.
    #[error("`view` must be below the last frame's {views} views, got {view}")]
    NoView { view: usize, views: usize },
    /// The device failed or cannot hold the frame: the GPU backend's own error, kept as
    /// itself (its type erased: the frame sits below `gpu` in the module order).
    #[error("device: {0}")]
    Device(#[source] DeviceFailure),
    /// This backend does not render such a frame ([`Backend::takes`]); another can.
    #[error("the {backend} backend does not render {what}")]
    NotTaken { backend: &'static str, what: String },
}

/// A device's error as a [`RenderError`] carries it: the error itself (shared, so the frame's
/// error stays `Clone`), its `kind()` label, and its source chain intact.
#[derive(Clone, Debug)]
pub struct DeviceFailure {
    pub kind: &'static str,
    pub error: std::sync::Arc<dyn std::error::Error + Send + Sync>,
}

impl DeviceFailure {
    pub fn new(kind: &'static str, error: impl std::error::Error + Send + Sync + 'static) -> DeviceFailure {
        DeviceFailure { kind, error: std::sync::Arc::new(error) }
    }
}

impl std::fmt::Display for DeviceFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for DeviceFailure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.error)
    }
}

/// Two failures are the same failure (the one error, shared).
impl PartialEq for DeviceFailure {
    fn eq(&self, o: &DeviceFailure) -> bool {
        std::sync::Arc::ptr_eq(&self.error, &o.error)
    }
}

impl RenderError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            RenderError::MissingHand { .. } => "missing_hand",
            RenderError::DuplicateHand { .. } => "duplicate_hand",
            RenderError::Knob { .. } => "knob",
            RenderError::GridMismatch { .. } => "grid_mismatch",
            RenderError::NoView { .. } => "no_view",
            RenderError::Device { .. } => "device",
            RenderError::NotTaken { .. } => "not_taken",
        }
    }
}

/// Where frames render: `--device` on every rendering command and `RELIT_DEVICE`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceChoice {
    /// The CPU reference.
    Cpu,
    /// A GPU adapter (`RELIT_ADAPTER` picks one); an error when none opens.
    Gpu,
    /// A hardware GPU when one opens, else the CPU (a software adapter is not taken).
    Auto,
}

impl DeviceChoice {
    pub fn parse(s: &str) -> Result<DeviceChoice, RenderError> {
        match s {
            "cpu" => Ok(DeviceChoice::Cpu),
            "gpu" => Ok(DeviceChoice::Gpu),
            "auto" => Ok(DeviceChoice::Auto),
            _ => Err(RenderError::Knob { field: "device", bound: "cpu, gpu or auto", value: format!("{s:?}") }),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            DeviceChoice::Cpu => "cpu",
            DeviceChoice::Gpu => "gpu",
            DeviceChoice::Auto => "auto",
        }
    }
}

/// What a frame delivers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Output {
    /// Each view marched (premultiplied linear RGBA and depth, and tone-mapped RGBA8).
    #[default]
    Views,
    /// Each hand's relit texture: the texel colours the march would sample, no fill and no
    /// march (texture delivery; the client draws the mesh).
    Textures,
}

/// One frame's inputs: the hands, the light, the views, where the view-dependent features
/// are computed, what the frame delivers and its tone map.
#[derive(Clone, Copy)]
pub struct FrameInput<'a> {
    pub scene: &'a [SceneHand],
    pub grid: &'a LightGrid,
    pub sgrid: &'a ShadingGrid,
    pub views: &'a [Camera],
    /// The viewer the features are shaded for: one feature pass serves every view (a stereo
    /// pair shaded at the centre eye, a texture lit for the views' centre). `None`: each view
    /// shaded at its own position, a feature pass per view.
    pub eye: Option<glam::Vec3A>,
    pub output: Output,
    /// How [`Backend::read_rgba8`] maps the views to display pixels.
    pub tone: crate::encode::ToneMap,
}

impl<'a> FrameInput<'a> {
    /// One view, shaded for its own eye, marched.
    pub fn single(scene: &'a [SceneHand], grid: &'a LightGrid, sgrid: &'a ShadingGrid, view: &'a Camera) -> Self {
        FrameInput {
            scene,
            grid,
            sgrid,
            views: std::slice::from_ref(view),
            eye: Some(view.position()),
            output: Output::Views,
            tone: Default::default(),
        }
    }

    /// The feature passes this frame takes: one per view when each is shaded at its own
    /// eye, else one.
    pub fn passes(&self) -> usize {
        match self.eye {
            None => self.views.len().max(1),
            Some(_) => 1,
        }
    }

    /// The eye of feature pass `k` (see [`FrameInput::passes`]).
    pub fn pass_eye(&self, k: usize) -> glam::Vec3A {
        match self.eye {
            Some(e) => e,
            None => self.views[k].position(),
        }
    }

    /// The views marched after feature pass `k`.
    pub fn pass_views(&self, k: usize) -> std::ops::Range<usize> {
        match (self.output, self.eye) {
            (Output::Textures, _) => 0..0,
            (Output::Views, None) => k..k + 1,
            (Output::Views, Some(_)) => 0..self.views.len(),
        }
    }
}

/// One frame of a batch ([`Backend::render_batch`]): a session's backend, its input, and
/// what came of it.
pub struct BatchFrame<'a, B> {
    pub backend: &'a mut B,
    pub input: FrameInput<'a>,
    pub result: Result<Timings, RenderError>,
}

impl<'a, B> BatchFrame<'a, B> {
    pub fn new(backend: &'a mut B, input: FrameInput<'a>) -> Self {
        BatchFrame { backend, input, result: Ok(Timings::default()) }
    }
}

/// A frame backend: the CPU reference or the GPU. Both plan frames with a
/// [`state::FrameState`] built from the same [`Knobs`], cache what that plan says may be
/// reused, and produce the same images (tested on a software adapter, `tests/gpu.rs`).
/// Batching is the backend's: the server, `relit bench` and the CLI render one frame with
/// [`Backend::render`], many sessions' frames with [`Backend::render_batch`].
pub trait Backend {
    /// Where frames run ("cpu", or "gpu: ADAPTER").
    fn device(&self) -> String;
    /// Which colour stage colours frames ("physics", or the model's name).
    fn model_name(&self) -> &'static str;
    /// Render `input`; the stages' wall time (on the GPU, what the CPU spent planning, and
    /// the submission's wall time in `gpu`).
    fn render(&mut self, input: &FrameInput) -> Result<Timings, RenderError>;
    /// Whether this backend renders `input` (the GPU marches at most a stereo pair and
    /// shades a pair at one eye); a caller renders the others elsewhere.
    fn takes(&self, input: &FrameInput) -> bool {
        let _ = input;
        true
    }
    /// View `v` of the last frame: premultiplied linear RGBA and depth into `out`.
    fn read_view(&self, v: usize, out: &mut Image) -> Result<(), RenderError>;
    /// View `v` of the last frame, tone-mapped with its input's `tone`: straight-alpha sRGB
    /// RGBA8 into `out`.
    fn read_rgba8(&self, v: usize, out: &mut Vec<u8>) -> Result<(), RenderError>;
    /// View `v`'s depth along each pixel's ray, metres (0 where nothing was hit).
    fn read_depth(&self, v: usize, out: &mut Vec<f32>) -> Result<(), RenderError>;
    /// Linear texel colours (`uv_res²`) of scene hand `k` of the last frame (either output).
    fn read_texture(&self, k: usize, out: &mut Vec<[f32; 3]>) -> Result<(), RenderError>;
    /// The plan and caches this backend renders with.
    fn state(&self) -> &FrameState;
    fn state_mut(&mut self) -> &mut FrameState;

    /// Render a batch of frames, each on its own backend (a session's caches), sharing what
    /// the device can share among them: on the CPU every frame's stages run in parallel and
    /// the learned decode is one pass per model over every hand; on the GPU every frame is
    /// recorded into one submission, the decode one dispatch per layer. Each frame's result
    /// goes into its `result`.
    fn render_batch(frames: &mut [BatchFrame<'_, Self>])
    where
        Self: Sized,
    {
        for f in frames {
            f.result = f.backend.render(&f.input);
        }
    }

    /// The knobs frames are planned with.
    fn knobs(&self) -> Knobs {
        self.state().knobs
    }
    /// The per-session caches' hit and miss counts.
    fn cache(&self) -> CacheStats {
        self.state().cache
    }
    /// Forget every cached result: the next frame computes everything (benchmarks).
    fn clear_caches(&mut self) {
        self.state_mut().clear_caches();
    }
}
