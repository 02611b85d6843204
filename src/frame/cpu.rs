//! The CPU backend, the reference every GPU pass is tested against: one frame stage by stage
//! (docs/architecture.md, "Data flow"): LBS → BVH → visibility → diffuse/specular → UV
//! projection → colour (the student decoder, or physics colour without one) → voxel fill →
//! ray march. What a frame computes is planned by [`FrameState`]; the renderer owns the
//! host buffers that hold what the plan reuses.

use super::state::{FramePlan, FrameState, MarchInputs, Op};
use super::{
    fill_march_scene, physics_colour, Backend, CacheStats, ColourIn, ColourModel, FrameInput, Knobs, MarchBuffers,
    Prepared, RenderError, SceneHand, Timings,
};
use crate::camera::Camera;
use crate::envmap::LightGrid;
use crate::features::shading::{shade, ShadingGrid};
use crate::features::visibility::{HandRays, Tracer, VisDirections, Visibility};
use crate::features::{projection, PLANES};
use crate::mvp::march::{march, Image, MarchParams};
use crate::subject::mesh::Posed;
use std::sync::Arc;
use std::time::Instant;

/// Per-hand buffers reused frame to frame.
#[derive(Default)]
struct HandScratch {
    vis: Visibility,
    features: Vec<[f32; PLANES]>,
    uv: Vec<f32>,
    colour: Vec<[f32; 3]>,
}

/// Execute an [`Op::Trace`] on the CPU: the visibility of the scene's hands (prepared
/// indices `idx`; by projection, each shadows the others, `features::visibility`) along
/// `dirs`, refined to `fine` in adaptive mode, into `out[i]` per prepared hand; returns the
/// rays traced. The GPU backend calls this for adaptive visibility, which has no device
/// kernel.
#[allow(clippy::too_many_arguments)]
pub fn trace_visibility(
    state: &FrameState,
    idx: &[usize],
    dirs: &VisDirections,
    fine: Option<&VisDirections>,
    tracer: &mut Tracer,
    out: &mut [Visibility],
    t: &mut Timings,
) -> u64 {
    let p = &state.prepared;
    let s2 = Instant::now();
    let hands: Vec<HandRays> = idx
        .iter()
        .map(|&i| {
            let ht = &p.hands[i];
            HandRays {
                mesh: &p.subject.hands[i].coarse,
                posed: state.posed(i),
                dedup: &ht.dedup,
                facing: ht.facing,
                eps: ht.eps,
            }
        })
        .collect();
    // `out` is indexed by prepared hand; the tracer writes the scene's hands in order.
    let mut taken: Vec<Visibility> = idx.iter().map(|&i| std::mem::take(&mut out[i])).collect();
    let mut refs: Vec<&mut Visibility> = taken.iter_mut().collect();
    let rays = match fine {
        Some(fine) => tracer.compute_adaptive(&hands, dirs, fine, &mut refs),
        None => tracer.compute(&hands, dirs, &mut refs),
    };
    for (&i, v) in idx.iter().zip(taken) {
        out[i] = v;
    }
    t.bvh = 0.0;
    t.visibility = s2.elapsed().as_secs_f64();
    rays
}

/// Renders frames of one prepared subject; owns every per-frame buffer.
pub struct Renderer {
    pub prepared: Arc<Prepared>,
    /// The learned colour stage; physics-only colour when `None`.
    pub model: Option<Arc<dyn ColourModel>>,
    state: FrameState,
    scratch: Vec<HandScratch>,
    march: MarchBuffers,
    tracer: Tracer,
    colour_buf: Vec<Vec<[f32; 3]>>,
    /// The last marched view.
    pub image: Image,
    /// Views after the first of the last multi-view frame (the [`Backend`] path).
    more_views: Vec<Image>,
    /// Rays traced in the last frame.
    pub rays: u64,
}

impl Renderer {
    pub fn new(prepared: Arc<Prepared>, knobs: Knobs) -> Renderer {
        let n = prepared.hands.len();
        Renderer {
            state: FrameState::new(prepared.clone(), knobs),
            prepared,
            model: None,
            scratch: (0..n).map(|_| HandScratch::default()).collect(),
            march: MarchBuffers::default(),
            tracer: Tracer::default(),
            colour_buf: (0..n).map(|_| Vec::new()).collect(),
            image: Image::default(),
            more_views: Vec::new(),
            rays: 0,
        }
    }

    pub fn knobs(&self) -> Knobs {
        self.state.knobs
    }

    /// Hits and misses of the per-renderer caches.
    pub fn cache(&self) -> CacheStats {
        self.state.cache
    }

    fn model_id(&self) -> u64 {
        self.model.as_ref().map_or(0, |m| Arc::as_ptr(m) as *const () as u64)
    }

    /// Plan a frame and execute its feature operations (visibility → shading → projection;
    /// the hands skinned by the plan), without colour or marching; the UV planes are then in
    /// `uv_features(i)`. Returns the plan.
    pub fn features(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        eye: glam::Vec3A,
        t: &mut Timings,
    ) -> Result<FramePlan, RenderError> {
        let plan = self.state.plan(scene, grid, sgrid, eye, self.model_id())?;
        t.lbs = plan.lbs_s;
        self.rays = 0;
        for op in &plan.ops {
            match op {
                Op::Trace { dirs, fine } => {
                    let mut vis: Vec<Visibility> =
                        self.scratch.iter_mut().map(|s| std::mem::take(&mut s.vis)).collect();
                    self.rays =
                        trace_visibility(&self.state, &plan.idx, dirs, fine.as_deref(), &mut self.tracer, &mut vis, t);
                    for (s, v) in self.scratch.iter_mut().zip(vis) {
                        s.vis = v;
                    }
                }
                // The plan checked that `sgrid` holds the `spec_sub` sub-cells it names.
                Op::Shade { vis, eye, spec_sub: _ } => {
                    let s3 = Instant::now();
                    for &i in &plan.idx {
                        let sc = &mut self.scratch[i];
                        let bits = vis.as_ref().map(|d| (&sc.vis, &**d));
                        shade(self.state.posed(i), sgrid, bits, *eye, &mut sc.features);
                    }
                    t.shading = s3.elapsed().as_secs_f64();
                }
                Op::Project => {
                    let s4 = Instant::now();
                    for &i in &plan.idx {
                        let sc = &mut self.scratch[i];
                        projection::project(
                            &self.prepared.subject.hands[i].coarse,
                            &self.prepared.hands[i].table,
                            &sc.features,
                            &mut sc.uv,
                        );
                    }
                    t.projection = s4.elapsed().as_secs_f64();
                }
                // The colour and the march halves: `stage_features`, the decode, `stage_march`.
                Op::Colour { .. } | Op::Fill { .. } | Op::March { .. } => {}
            }
        }
        Ok(plan)
    }

    /// Forget the cached pose, visibility and features: the next frame computes everything
    /// (benchmarks measure that cold cost).
    pub fn clear_caches(&mut self) {
        self.state.clear_caches();
    }

    /// Channels-first UV feature planes of hand `i` from the last `features` call.
    pub fn uv_features(&self, i: usize) -> &[f32] {
        &self.scratch[i].uv
    }
    /// Per-vertex features of hand `i` from the last call.
    pub fn vertex_features(&self, i: usize) -> &[[f32; PLANES]] {
        &self.scratch[i].features
    }
    pub fn visibility(&self, i: usize) -> &Visibility {
        &self.scratch[i].vis
    }
    pub fn posed(&self, i: usize) -> &Posed {
        self.state.posed(i)
    }

    /// Primitives the last frame's frustum culling left out.
    pub fn culled(&self) -> usize {
        self.march.culled
    }

    /// Name of the model that colours frames: the learned model's, or "physics".
    pub fn model_name(&self) -> &'static str {
        self.model.as_ref().map_or("physics", |m| m.name())
    }

    /// Render one frame (colour from `model`, physics-only without one).
    pub fn render(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        camera: &Camera,
    ) -> Result<Timings, RenderError> {
        self.render_with_eye(scene, grid, sgrid, camera, camera.position())
    }

    /// Render with the view-dependent features computed for `eye` instead of the camera's
    /// position: stereo views share one feature computation at the centre eye (the second
    /// view then hits the feature cache and only marches).
    pub fn render_with_eye(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        camera: &Camera,
        eye: glam::Vec3A,
    ) -> Result<Timings, RenderError> {
        let mut st = self.stage_features(scene, grid, sgrid, eye)?;
        self.decode(&mut st, scene);
        Ok(self.stage_march(st, camera))
    }

    /// Decode a staged frame's colours on this thread if it needs the decoder (the worker
    /// pool instead batches many sessions' decodes).
    pub fn decode(&mut self, st: &mut Staged, scene: &[SceneHand]) {
        if !st.needs_decode() {
            return;
        }
        let s5 = Instant::now();
        let model = self.model.clone().expect("needs_decode implies a model");
        let mut outs = self.take_colour_buffers(st);
        model.colour(&self.colour_inputs(st, scene), &mut outs);
        self.put_colours(st, outs, s5.elapsed().as_secs_f64());
    }

    /// First half of a frame: the features, and the colour too when it needs no decoder
    /// (physics-only, or the colour cache holds this frame's colours). The worker pool batches
    /// the decode of many sessions' staged frames between this and [`Renderer::stage_march`].
    pub fn stage_features(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        eye: glam::Vec3A,
    ) -> Result<Staged, RenderError> {
        let mut t = Timings::default();
        let plan = self.features(scene, grid, sgrid, eye, &mut t)?;
        let march = plan.march();
        let mut st = Staged { idx: plan.idx.clone(), t, energy: 0.0, decode: false, march };
        for op in &plan.ops {
            let Op::Colour { learned, energy } = op else { continue };
            st.energy = *energy;
            if *learned {
                // The decoder runs here (`decode`) or in the worker pool's batch.
                st.decode = true;
            } else {
                let s5 = Instant::now();
                let plane = self.prepared.spec.uv_res * self.prepared.spec.uv_res;
                for &i in &st.idx {
                    let sc = &mut self.scratch[i];
                    sc.colour.resize(plane, [0.0; 3]);
                    physics_colour(&self.prepared.hands[i], &sc.uv, &mut sc.colour);
                }
                st.t.colour = s5.elapsed().as_secs_f64();
            }
        }
        Ok(st)
    }

    /// The decoder's inputs for a staged frame, one per hand (`scene` as given to
    /// [`Renderer::stage_features`]).
    pub fn colour_inputs<'a>(&'a self, st: &Staged, scene: &'a [SceneHand]) -> Vec<ColourIn<'a>> {
        st.idx
            .iter()
            .zip(scene)
            .map(|(&i, h)| ColourIn {
                hand: i,
                side: h.side,
                uv: &self.scratch[i].uv,
                pose: &h.pose,
                energy: st.energy,
            })
            .collect()
    }

    /// A staged frame's texel colours once decoded, per scene hand: its prepared hand index
    /// and `uv_res²` linear colours (what the march samples).
    pub fn staged_colours(&self, st: &Staged) -> Vec<(usize, &[[f32; 3]])> {
        assert!(!st.decode, "staged_colours before the staged frame's colours were decoded");
        st.idx.iter().map(|&i| (i, &self.scratch[i].colour[..])).collect()
    }

    /// The reusable output buffers for a staged frame's decode, one per hand.
    pub fn take_colour_buffers(&mut self, st: &Staged) -> Vec<Vec<[f32; 3]>> {
        st.idx.iter().map(|&i| std::mem::take(&mut self.colour_buf[i])).collect()
    }

    /// Hand the decoded colours (from [`Renderer::take_colour_buffers`]) back; `seconds` is the
    /// decode's wall time charged to this frame.
    pub fn put_colours(&mut self, st: &mut Staged, outs: Vec<Vec<[f32; 3]>>, seconds: f64) {
        for (&i, o) in st.idx.iter().zip(outs) {
            self.colour_buf[i] = o;
            std::mem::swap(&mut self.scratch[i].colour, &mut self.colour_buf[i]);
        }
        st.decode = false;
        st.t.colour = seconds;
    }

    /// Second half of a frame: march the coloured primitives into `image`.
    pub fn stage_march(&mut self, st: Staged, camera: &Camera) -> Timings {
        let mut image = std::mem::take(&mut self.image);
        let t = self.march_view(&st, camera, &mut image);
        self.image = image;
        t
    }

    /// March the staged frame seen by `camera` into `out` (the stage timings, march included).
    fn march_view(&mut self, st: &Staged, camera: &Camera, out: &mut Image) -> Timings {
        assert!(!st.decode, "stage_march before the staged frame's colours were decoded");
        let mut t = st.t;
        let m = st.march;
        let s6 = Instant::now();
        let posed: Vec<&Posed> = st.idx.iter().map(|&i| self.state.posed(i)).collect();
        let colour: Vec<Option<&[[f32; 3]]>> = st.idx.iter().map(|&i| Some(&self.scratch[i].colour[..])).collect();
        let views: &[Camera] = if m.cull { std::slice::from_ref(camera) } else { &[] };
        let voxel_size = fill_march_scene(&self.prepared, &st.idx, &posed, &colour, views, &mut self.march);
        let params = MarchParams { step: m.step * voxel_size, t_min: m.t_min };
        march(&self.march.scene, camera, &params, out);
        t.march = s6.elapsed().as_secs_f64();
        t
    }
}

impl Backend for Renderer {
    fn device(&self) -> String {
        "cpu".into()
    }

    fn model_name(&self) -> &'static str {
        Renderer::model_name(self)
    }

    /// Features once for `input.eye`, then each view marched (its march time added).
    fn render(&mut self, input: &FrameInput) -> Result<Timings, RenderError> {
        let mut st = self.stage_features(input.scene, input.grid, input.sgrid, input.eye)?;
        self.decode(&mut st, input.scene);
        self.more_views.resize_with(input.views.len().saturating_sub(1), Image::default);
        let mut total = st.t;
        for (v, cam) in input.views.iter().enumerate() {
            let mut out =
                if v == 0 { std::mem::take(&mut self.image) } else { std::mem::take(&mut self.more_views[v - 1]) };
            let t = self.march_view(&st, cam, &mut out);
            total.march += t.march;
            if v == 0 {
                self.image = out;
            } else {
                self.more_views[v - 1] = out;
            }
        }
        Ok(total)
    }

    fn read_view(&self, v: usize, out: &mut Image) -> Result<(), RenderError> {
        let img = if v == 0 { Some(&self.image) } else { self.more_views.get(v - 1) };
        let img = img.ok_or(RenderError::NoView { view: v, views: 1 + self.more_views.len() })?;
        out.clone_from(img);
        Ok(())
    }

    fn state(&self) -> &FrameState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut FrameState {
        &mut self.state
    }
}

/// A frame between [`Renderer::stage_features`] and [`Renderer::stage_march`].
#[derive(Debug)]
pub struct Staged {
    idx: Vec<usize>,
    t: Timings,
    energy: f32,
    decode: bool,
    /// The plan's fill and march.
    march: MarchInputs,
}

impl Staged {
    /// The stage timings so far (no march yet).
    pub fn timings(&self) -> Timings {
        self.t
    }
    /// Whether the colours still need the decoder (no colour-cache hit, a model present).
    pub fn needs_decode(&self) -> bool {
        self.decode
    }
    /// Hands in this frame (the decoder's batch grows by this many).
    pub fn hands(&self) -> usize {
        self.idx.len()
    }
}
