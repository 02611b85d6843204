//! The CPU backend, the reference every GPU pass is tested against: one frame stage by stage
//! (docs/architecture.md, "Data flow"): LBS → BVH → visibility → diffuse/specular → UV
//! projection → colour (the student decoder, or physics colour without one) → voxel fill →
//! ray march. What a frame computes is planned by [`FrameState`]; the renderer owns the
//! host buffers that hold what the plan reuses.

use super::state::{FramePlan, FrameState, MarchInputs, Op};
use super::{
    fill_march_scene, physics_colour, Backend, BatchFrame, CacheStats, ColourIn, ColourModel, FrameInput, Knobs,
    MarchBuffers, Output, Prepared, RenderError, SceneHand, Timings,
};
use crate::camera::Camera;
use crate::envmap::LightGrid;
use crate::features::shading::{shade, ShadingGrid};
use crate::features::sharp::{self, SharpLights};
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
    /// The sharp lights' pass ([`Op::Sharp`]): texel points, their bits, their features.
    texels: Posed,
    texel_vis: Visibility,
    texel_features: Vec<[f32; crate::features::CHANNELS]>,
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
    /// Views after the first of the last multi-view frame.
    more_views: Vec<Image>,
    /// How many views the last frame marched (0 for a texture frame).
    views_marched: usize,
    /// The last frame's prepared hands in scene order, and its tone map.
    last_idx: Vec<usize>,
    tone: crate::encode::ToneMap,
    /// Rays traced in the last frame.
    pub rays: u64,
    /// The last marched view's march parameters (its scene is `march.scene`).
    march_params: MarchParams,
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
            views_marched: 0,
            last_idx: Vec::new(),
            tone: Default::default(),
            rays: 0,
            march_params: MarchParams { step: 0.0, t_min: 0.0 },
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
        self.plan_features(scene, grid, sgrid, eye, Output::Views, t)
    }

    fn plan_features(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        eye: glam::Vec3A,
        output: Output,
        t: &mut Timings,
    ) -> Result<FramePlan, RenderError> {
        let plan = self.state.plan(scene, grid, sgrid, eye, self.model_id(), output)?;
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
                Op::Shade { vis, eye, spec_sub: _, sharp } => {
                    let s3 = Instant::now();
                    let g = sharp.as_ref().map_or(sgrid, |s| &s.rest);
                    for &i in &plan.idx {
                        let sc = &mut self.scratch[i];
                        let bits = vis.as_ref().map(|d| (&sc.vis, &**d));
                        shade(self.state.posed(i), g, bits, *eye, &mut sc.features);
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
                Op::Sharp { lights, eye } => {
                    let s5 = Instant::now();
                    self.rays += self.sharp(&plan.idx, lights);
                    t.visibility += s5.elapsed().as_secs_f64();
                    let s6 = Instant::now();
                    for &i in &plan.idx {
                        let sc = &mut self.scratch[i];
                        let ht = &self.prepared.hands[i];
                        let mat = ht.sharp_material();
                        sharp::add_to_planes(
                            lights,
                            &sc.texels,
                            &sc.texel_vis,
                            *eye,
                            &mat,
                            &mut sc.texel_features,
                            &mut sc.uv,
                        );
                    }
                    t.shading += s6.elapsed().as_secs_f64();
                }
                // The colour and the march halves: `stage`, the decode, `finish`.
                Op::Colour { .. } | Op::Fill { .. } | Op::March { .. } | Op::Texture => {}
            }
        }
        Ok(plan)
    }

    /// The texel points of the scene's hands (prepared indices `idx`) and their bits toward
    /// the sharp lights; returns the rays traced.
    fn sharp(&mut self, idx: &[usize], lights: &SharpLights) -> u64 {
        let p = &self.prepared;
        for &i in idx {
            let sc = &mut self.scratch[i];
            sharp::texel_points(&p.subject.hands[i].coarse, &p.hands[i].table, self.state.posed(i), &mut sc.texels);
        }
        let occluders: Vec<HandRays> = idx
            .iter()
            .map(|&i| {
                let ht = &p.hands[i];
                HandRays {
                    mesh: &p.subject.hands[i].coarse,
                    posed: self.state.posed(i),
                    dedup: &ht.dedup,
                    facing: ht.facing,
                    eps: ht.eps,
                }
            })
            .collect();
        let texels: Vec<&Posed> = idx.iter().map(|&i| &self.scratch[i].texels).collect();
        let eps: Vec<f32> = idx.iter().map(|&i| p.hands[i].eps).collect();
        let mut vis: Vec<Visibility> = idx.iter().map(|_| Visibility::default()).collect();
        let rays = sharp::trace(&mut self.tracer, &occluders, &texels, &eps, &lights.dirs, &mut vis);
        for (&i, v) in idx.iter().zip(vis) {
            self.scratch[i].texel_vis = v;
        }
        rays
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

    /// Render one frame (colour from `model`, physics-only without one): [`Backend::render`]
    /// of one view.
    pub fn render(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        camera: &Camera,
    ) -> Result<Timings, RenderError> {
        Backend::render(self, &FrameInput::single(scene, grid, sgrid, camera))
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
        let input = FrameInput { eye: Some(eye), ..FrameInput::single(scene, grid, sgrid, camera) };
        Backend::render(self, &input)
    }

    /// Decode a staged frame's colours on this thread if it needs the decoder.
    fn decode(&mut self, st: &mut Staged, scene: &[SceneHand]) {
        if !st.decode {
            return;
        }
        let s5 = Instant::now();
        let model = self.model.clone().expect("a learned colour op implies a model");
        let mut outs = self.take_colour_buffers(st);
        model.colour(&self.colour_inputs(st, scene), &mut outs);
        self.put_colours(st, outs, s5.elapsed().as_secs_f64());
    }

    /// Feature pass `k` of `input` ([`FrameInput::passes`]): the plan's features, and the
    /// colour too when it needs no decoder (physics-only, or the colour cache holds this
    /// frame's colours).
    fn stage(&mut self, input: &FrameInput, k: usize) -> Result<Staged, RenderError> {
        let mut t = Timings::default();
        let eye = input.pass_eye(k);
        let plan = self.plan_features(input.scene, input.grid, input.sgrid, eye, input.output, &mut t)?;
        let march = plan.march();
        let mut st = Staged { idx: plan.idx.clone(), t, energy: 0.0, decode: false, march };
        for op in &plan.ops {
            let Op::Colour { learned, energy } = op else { continue };
            st.energy = *energy;
            if *learned {
                // The decoder runs in `decode`, or once for a whole batch (`render_batch`).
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

    /// The decoder's inputs for a staged frame, one per hand.
    fn colour_inputs<'a>(&'a self, st: &Staged, scene: &'a [SceneHand]) -> Vec<ColourIn<'a>> {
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

    /// The reusable output buffers for a staged frame's decode, one per hand.
    fn take_colour_buffers(&mut self, st: &Staged) -> Vec<Vec<[f32; 3]>> {
        st.idx.iter().map(|&i| std::mem::take(&mut self.colour_buf[i])).collect()
    }

    /// Hand the decoded colours (from `take_colour_buffers`) back; `seconds` is the decode's
    /// wall time charged to this frame.
    fn put_colours(&mut self, st: &mut Staged, outs: Vec<Vec<[f32; 3]>>, seconds: f64) {
        for (&i, o) in st.idx.iter().zip(outs) {
            self.colour_buf[i] = o;
            std::mem::swap(&mut self.scratch[i].colour, &mut self.colour_buf[i]);
        }
        st.decode = false;
        st.t.colour = seconds;
    }

    /// The rest of feature pass `k`: march its views ([`FrameInput::pass_views`]); the
    /// pass's stage times are added to `total`.
    fn finish(&mut self, st: &Staged, input: &FrameInput, k: usize, total: &mut Timings) {
        assert!(!st.decode, "finish before the staged frame's colours were decoded");
        let t = st.t;
        total.lbs += t.lbs;
        total.visibility += t.visibility;
        total.shading += t.shading;
        total.projection += t.projection;
        total.colour += t.colour;
        self.last_idx.clone_from(&st.idx);
        self.tone = input.tone;
        let Some(m) = st.march else { return };
        if k == 0 {
            self.views_marched = 0;
        }
        let views = input.pass_views(k);
        self.more_views.resize_with(input.views.len().saturating_sub(1), Image::default);
        for v in views {
            let s6 = Instant::now();
            let mut out =
                if v == 0 { std::mem::take(&mut self.image) } else { std::mem::take(&mut self.more_views[v - 1]) };
            let camera = &input.views[v];
            let posed: Vec<&Posed> = st.idx.iter().map(|&i| self.state.posed(i)).collect();
            let colour: Vec<Option<&[[f32; 3]]>> = st.idx.iter().map(|&i| Some(&self.scratch[i].colour[..])).collect();
            let cull: &[Camera] = if m.cull { std::slice::from_ref(camera) } else { &[] };
            let voxel_size = fill_march_scene(&self.prepared, &st.idx, &posed, &colour, cull, &mut self.march);
            let params = MarchParams { step: m.step * voxel_size, t_min: m.t_min };
            march(&self.march.scene, camera, &params, &mut out);
            self.march_params = params;
            if v == 0 {
                self.image = out;
            } else {
                self.more_views[v - 1] = out;
            }
            self.views_marched = self.views_marched.max(v + 1);
            total.march += s6.elapsed().as_secs_f64();
        }
    }

    /// The last marched view's filled scene and march parameters (`relit bench` times the
    /// march on them alone).
    pub fn march_scene(&self) -> (&crate::mvp::march::MarchScene, MarchParams) {
        (&self.march.scene, self.march_params)
    }

    /// The marched image of view `v` of the last frame.
    fn view(&self, v: usize) -> Result<&Image, RenderError> {
        let img = if v == 0 { Some(&self.image) } else { self.more_views.get(v - 1) };
        match img {
            Some(img) if v < self.views_marched => Ok(img),
            _ => Err(RenderError::NoView { view: v, views: self.views_marched }),
        }
    }
}

/// One decoder pass per distinct model over every staged frame of `frames` that needs it
/// (their hands in one batch); each frame is charged the pass's wall time.
fn decode_shared(frames: &mut [BatchFrame<'_, Renderer>], staged: &mut [Option<Staged>]) {
    loop {
        let Some(model) = frames.iter().zip(staged.iter()).find_map(|(f, st)| match st {
            Some(st) if st.decode => f.backend.model.clone(),
            _ => None,
        }) else {
            return;
        };
        let members: Vec<usize> = (0..frames.len())
            .filter(|&i| {
                staged[i].as_ref().is_some_and(|st| st.decode)
                    && frames[i].backend.model.as_ref().is_some_and(|m| Arc::ptr_eq(m, &model))
            })
            .collect();
        let t0 = Instant::now();
        let mut outs: Vec<Vec<[f32; 3]>> = Vec::new();
        let mut counts = Vec::with_capacity(members.len());
        for &i in &members {
            let o = frames[i].backend.take_colour_buffers(staged[i].as_ref().expect("a member"));
            counts.push(o.len());
            outs.extend(o);
        }
        {
            let ins: Vec<ColourIn> = members
                .iter()
                .flat_map(|&i| {
                    let f = &frames[i];
                    f.backend.colour_inputs(staged[i].as_ref().expect("a member"), f.input.scene)
                })
                .collect();
            model.colour(&ins, &mut outs);
        }
        let secs = t0.elapsed().as_secs_f64();
        metrics::histogram!("relit_decode_batch_hands").record(outs.len() as f64);
        let mut rest = outs.into_iter();
        for (&i, c) in members.iter().zip(counts) {
            let st = staged[i].as_mut().expect("a member");
            frames[i].backend.put_colours(st, rest.by_ref().take(c).collect(), secs);
        }
    }
}

impl Backend for Renderer {
    fn device(&self) -> String {
        "cpu".into()
    }

    fn model_name(&self) -> &'static str {
        Renderer::model_name(self)
    }

    /// Each feature pass ([`FrameInput::passes`]), its decode, and its views marched.
    fn render(&mut self, input: &FrameInput) -> Result<Timings, RenderError> {
        let mut total = Timings::default();
        for k in 0..input.passes() {
            let mut st = self.stage(input, k)?;
            self.decode(&mut st, input.scene);
            self.finish(&st, input, k, &mut total);
        }
        Ok(total)
    }

    /// Pass by pass: every frame's features in parallel, one decode per model over all of
    /// them, every frame's views marched in parallel.
    fn render_batch(frames: &mut [BatchFrame<'_, Self>]) {
        use rayon::prelude::*;
        let mut staged: Vec<Option<Staged>> = frames.iter().map(|_| None).collect();
        for f in frames.iter_mut() {
            f.result = Ok(Timings::default());
        }
        let rounds = frames.iter().map(|f| f.input.passes()).max().unwrap_or(0);
        for k in 0..rounds {
            frames.par_iter_mut().zip(staged.par_iter_mut()).for_each(|(f, st)| {
                *st = None;
                if f.result.is_ok() && k < f.input.passes() {
                    match f.backend.stage(&f.input, k) {
                        Ok(s) => *st = Some(s),
                        Err(e) => f.result = Err(e),
                    }
                }
            });
            decode_shared(frames, &mut staged);
            frames.par_iter_mut().zip(staged.par_iter_mut()).for_each(|(f, st)| {
                if let (Some(s), Ok(total)) = (st.take(), &mut f.result) {
                    let input = f.input;
                    f.backend.finish(&s, &input, k, total);
                }
            });
        }
    }

    fn read_view(&self, v: usize, out: &mut Image) -> Result<(), RenderError> {
        out.clone_from(self.view(v)?);
        Ok(())
    }

    fn read_rgba8(&self, v: usize, out: &mut Vec<u8>) -> Result<(), RenderError> {
        crate::encode::tonemap_rgba8(self.view(v)?, self.tone, out);
        Ok(())
    }

    fn read_depth(&self, v: usize, out: &mut Vec<f32>) -> Result<(), RenderError> {
        out.clone_from(&self.view(v)?.depth);
        Ok(())
    }

    fn read_texture(&self, k: usize, out: &mut Vec<[f32; 3]>) -> Result<(), RenderError> {
        let &i = self.last_idx.get(k).ok_or(RenderError::NoView { view: k, views: self.last_idx.len() })?;
        out.clone_from(&self.scratch[i].colour);
        Ok(())
    }

    fn state(&self) -> &FrameState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut FrameState {
        &mut self.state
    }
}

/// A feature pass between its features and its march: the hands, the stage times so far,
/// and whether the colours still need the decoder.
#[derive(Debug)]
struct Staged {
    idx: Vec<usize>,
    t: Timings,
    energy: f32,
    decode: bool,
    /// The plan's fill and march (None: a texture frame).
    march: Option<MarchInputs>,
}
