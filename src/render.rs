//! One student-path frame on the CPU, stage by stage (DESIGN.md "Data flow"): LBS → BVH →
//! visibility → diffuse/specular → UV projection → colour volumes → ray march. Until the
//! networks exist the colour stage is the physics-only baseline: albedo · d / π plus the
//! specular lobes weighted by the material's roughness and F0.

use crate::camera::Camera;
use crate::envmap::LightGrid;
use crate::features::shading::{shade, ShadingGrid};
use crate::features::visibility::{self, SceneBvh, VertexDedup, VisDirections, Visibility};
use crate::features::{projection, CHANNELS};
use crate::math::Side;
use crate::mvp::march::{march, Image, MarchParams, MarchScene};
use crate::mvp::volumes::OpacityVolumes;
use crate::subject::atlas::TexelTable;
use crate::subject::mesh::{skin, Posed};
use crate::subject::pose::Pose;
use crate::subject::primitives::{Layout, PrimitivePose};
use crate::subject::{Subject, Tier, TierSpec};
use glam::Vec2;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Visibility knob.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VisMode {
    /// No visibility: h = 1 everywhere (no shadows in the features).
    Off,
    /// Traced on a grid f× coarser per axis than the light grid (1 = exact); each fine cell
    /// takes the bit of the coarse direction it lies in.
    Grid(usize),
    /// Traced on a grid f× coarser, then refined to the light grid where neighbouring coarse
    /// bits disagree (shadow boundaries).
    Adaptive(usize),
}

impl VisMode {
    pub fn factor(self) -> Option<usize> {
        match self {
            VisMode::Off => None,
            VisMode::Grid(f) | VisMode::Adaptive(f) => Some(f),
        }
    }
    /// Factor of the bit layout the shading reads (adaptive output is at full resolution).
    fn shading_factor(self) -> Option<usize> {
        match self {
            VisMode::Off => None,
            VisMode::Grid(f) => Some(f),
            VisMode::Adaptive(_) => Some(1),
        }
    }
    /// Parse `off`, `full`, `grid/F` or `adaptive/F`.
    pub fn parse(s: &str) -> Result<VisMode, String> {
        let bad = || format!("`visibility` must be off, full, grid/F or adaptive/F with F in 1..=8, got {s:?}");
        let factor = |f: &str| f.parse::<usize>().ok().filter(|f| (1..=8).contains(f)).ok_or_else(bad);
        match s {
            "off" => Ok(VisMode::Off),
            "full" => Ok(VisMode::Grid(1)),
            _ => match s.split_once('/') {
                Some(("grid", f)) => Ok(VisMode::Grid(factor(f)?)),
                Some(("adaptive", f)) => Ok(VisMode::Adaptive(factor(f)?)),
                _ => Err(bad()),
            },
        }
    }
    pub fn name(self) -> String {
        match self {
            VisMode::Off => "off".into(),
            VisMode::Grid(1) => "full".into(),
            VisMode::Grid(f) => format!("grid/{f}"),
            VisMode::Adaptive(f) => format!("adaptive/{f}"),
        }
    }
}

/// Per-frame knobs that trade speed for accuracy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knobs {
    /// How visibility is traced.
    pub visibility: VisMode,
    /// Recompute visibility every N frames (reused in between; 1 = every frame).
    pub vis_every: u32,
    /// Specular sub-samples per cell axis (1 = cell centres only).
    pub spec_sub: usize,
    /// Ray-march step as a fraction of the voxel size.
    pub step: f32,
    /// Early-termination transmittance.
    pub t_min: f32,
    /// Reuse the traced visibility while no vertex of any hand has moved more than this many
    /// metres since it was traced (0 = retrace whenever the pose changes).
    pub vis_tolerance: f32,
    /// Leave out primitives outside the view frustum (the image is the same either way; off
    /// only to measure the saving).
    pub cull: bool,
}

impl Default for Knobs {
    fn default() -> Self {
        Knobs {
            visibility: VisMode::Grid(1),
            vis_every: 1,
            spec_sub: 2,
            step: 0.5,
            t_min: 1e-3,
            vis_tolerance: 0.0,
            cull: true,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RenderError {
    #[error("the subject has no {0} hand")]
    MissingHand(&'static str),
    #[error("`hands` must name each hand at most once, got {0} twice")]
    DuplicateHand(&'static str),
    #[error("`knobs.{field}` must be {bound}, got {value}")]
    Knob { field: &'static str, bound: &'static str, value: String },
}

impl Knobs {
    pub fn validate(&self) -> Result<(), RenderError> {
        if let Some(f) = self.visibility.factor() {
            if !(1..=8).contains(&f) {
                return Err(RenderError::Knob { field: "visibility", bound: "in 1..=8", value: f.to_string() });
            }
        }
        if self.vis_every == 0 || self.vis_every > 1000 {
            return Err(RenderError::Knob {
                field: "vis_every",
                bound: "in 1..=1000",
                value: self.vis_every.to_string(),
            });
        }
        if !(1..=8).contains(&self.spec_sub) {
            return Err(RenderError::Knob { field: "spec_sub", bound: "in 1..=8", value: self.spec_sub.to_string() });
        }
        if !(self.step.is_finite() && (0.05..=4.0).contains(&self.step)) {
            return Err(RenderError::Knob { field: "step", bound: "in 0.05..=4 voxels", value: self.step.to_string() });
        }
        if !(self.vis_tolerance.is_finite() && (0.0..=0.05).contains(&self.vis_tolerance)) {
            return Err(RenderError::Knob {
                field: "vis_tolerance",
                bound: "in 0..=0.05 m",
                value: self.vis_tolerance.to_string(),
            });
        }
        if !(self.t_min.is_finite() && (0.0..0.5).contains(&self.t_min)) {
            return Err(RenderError::Knob { field: "t_min", bound: "in 0..0.5", value: self.t_min.to_string() });
        }
        Ok(())
    }
}

/// Everything derived once per hand and tier.
pub struct HandTier {
    pub side: Side,
    pub table: TexelTable,
    pub layout: Layout,
    pub volumes: OpacityVolumes,
    pub dedup: VertexDedup,
    /// Per texel: linear albedo and the specular weight of each lobe (F0 included).
    pub albedo: Vec<[f32; 3]>,
    pub spec_weight: Vec<[f32; 3]>,
    /// Visibility ray offset (metres).
    pub eps: f32,
}

/// A subject prepared for one tier.
pub struct Prepared {
    pub subject: Arc<Subject>,
    pub spec: TierSpec,
    pub hands: Vec<HandTier>,
}

/// Blend weights over the α = 16, 32, 64 lobes for a GGX roughness (Beckmann-equivalent
/// Phong exponent α ≈ 2/r⁴ − 2, interpolated in log2 α).
pub fn lobe_weights(roughness: f32) -> [f32; 3] {
    let r = roughness.clamp(0.05, 1.0);
    let alpha = (2.0 / r.powi(4) - 2.0).max(1.0);
    let t = (alpha.log2() - 4.0).clamp(0.0, 2.0);
    if t <= 1.0 {
        [1.0 - t, t, 0.0]
    } else {
        [0.0, 2.0 - t, t - 1.0]
    }
}

impl Prepared {
    pub fn new(subject: Arc<Subject>, tier: Tier) -> Prepared {
        let spec = tier.spec();
        let hands = subject
            .hands
            .iter()
            .map(|h| {
                let table = TexelTable::build(&h.coarse, spec.uv_res, 4);
                let layout = Layout::build(&h.coarse, &table, spec.prims);
                let volumes = OpacityVolumes::build(&layout, &h.coarse, &h.fine, spec.voxels, spec.uv_res);
                let n = spec.uv_res * spec.uv_res;
                let mut albedo = Vec::with_capacity(n);
                let mut spec_weight = Vec::with_capacity(n);
                for y in 0..spec.uv_res {
                    for x in 0..spec.uv_res {
                        let uv = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / spec.uv_res as f32;
                        let (a, rough) = h.material.sample(uv);
                        albedo.push(a);
                        spec_weight.push(lobe_weights(rough).map(|w| w * h.material.f0));
                    }
                }
                HandTier {
                    side: h.side(),
                    table,
                    layout,
                    volumes,
                    dedup: VertexDedup::new(&h.coarse),
                    albedo,
                    spec_weight,
                    eps: visibility::EPS_REL * h.skeleton.length(),
                }
            })
            .collect();
        Prepared { subject, spec, hands }
    }
}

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
    pub bvh: f64,
    pub visibility: f64,
    pub shading: f64,
    pub projection: f64,
    pub colour: f64,
    pub march: f64,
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
        Self::STAGES.iter().map(|s| self.get(s)).sum()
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

/// Per-hand buffers reused frame to frame.
#[derive(Default)]
struct HandScratch {
    posed: Posed,
    /// Vertex positions when the visibility was last traced (the tolerance knob).
    vis_positions: Vec<glam::Vec3A>,
    vis: Visibility,
    features: Vec<[f32; CHANNELS]>,
    uv: Vec<f32>,
    colour: Vec<[f32; 3]>,
}

/// (grid rows, grid cols, yaw bits, factor) a direction table was built for.
type DirsKey = (usize, usize, u32, usize);

/// Renders frames of one prepared subject; owns every per-frame buffer.
pub struct Renderer {
    pub prepared: Arc<Prepared>,
    pub knobs: Knobs,
    /// The learned colour stage; physics-only colour when `None`.
    pub model: Option<Arc<dyn ColourModel>>,
    scratch: Vec<HandScratch>,
    march: MarchBuffers,
    colour_buf: Vec<Vec<[f32; 3]>>,
    pub image: Image,
    frame: u64,
    /// (hand indices, factor, yaw) the cached visibility was traced for.
    vis_key: Option<(Vec<usize>, VisMode, u32)>,
    /// Rays traced in the last frame.
    pub rays: u64,
    dirs: Vec<(DirsKey, Arc<VisDirections>)>,
    last_pose: Option<u64>,
    vis_pose: Option<u64>,
    last_features: Option<u64>,
    /// Key of the colours now in the scratch buffers.
    colour_key: Option<u64>,
    /// Hits and misses of the per-renderer caches.
    pub cache: CacheStats,
}

impl Renderer {
    pub fn new(prepared: Arc<Prepared>, knobs: Knobs) -> Renderer {
        let n = prepared.hands.len();
        Renderer {
            prepared,
            knobs,
            model: None,
            scratch: (0..n).map(|_| HandScratch::default()).collect(),
            march: MarchBuffers::default(),
            colour_buf: (0..n).map(|_| Vec::new()).collect(),
            image: Image::default(),
            frame: 0,
            vis_key: None,
            rays: 0,
            dirs: Vec::new(),
            last_pose: None,
            vis_pose: None,
            last_features: None,
            colour_key: None,
            cache: CacheStats::default(),
        }
    }

    fn hand_indices(&self, scene: &[SceneHand]) -> Result<Vec<usize>, RenderError> {
        let mut idx = Vec::new();
        for h in scene {
            let i = self
                .prepared
                .hands
                .iter()
                .position(|t| t.side == h.side)
                .ok_or(RenderError::MissingHand(h.side.name()))?;
            if idx.contains(&i) {
                return Err(RenderError::DuplicateHand(h.side.name()));
            }
            idx.push(i);
        }
        Ok(idx)
    }

    /// Features of one frame (LBS → visibility → shading → projection) without colour or
    /// marching; the UV planes are then in `uv_features(i)`.
    pub fn features(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        eye: glam::Vec3A,
        t: &mut Timings,
    ) -> Result<Vec<usize>, RenderError> {
        self.knobs.validate()?;
        let idx = self.hand_indices(scene)?;
        let prepared = self.prepared.clone();
        let subject = &prepared.subject;
        // Per-session caches keyed by content: the posed meshes and visibility are reused
        // while the pose is unchanged; the features while pose, light and eye are.
        let mut pose_key = 0xcbf2_9ce4_8422_2325u64;
        for (h, &i) in scene.iter().zip(&idx) {
            pose_key = (pose_key ^ h.pose.hash64() ^ (i as u64) << 56).wrapping_mul(0x100_0000_01b3);
        }
        let same_pose = self.last_pose == Some(pose_key);
        if same_pose {
            self.cache.pose_hits += 1;
        } else {
            self.cache.pose_misses += 1;
        }
        let s0 = Instant::now();
        if !same_pose {
            for (h, &i) in scene.iter().zip(&idx) {
                let hand = &subject.hands[i];
                let m = h.pose.skinning_matrices(&hand.skeleton);
                skin(&hand.coarse, &m, &mut self.scratch[i].posed);
            }
        }
        self.last_pose = Some(pose_key);
        t.lbs = s0.elapsed().as_secs_f64();
        // Visibility: traced when the pose moved and the update rate says so, or when the
        // light grid's orientation or the mode changed; reused otherwise.
        let mut rays = 0;
        let mode = self.knobs.visibility;
        if let Some(f) = mode.factor() {
            let key = (idx.clone(), mode, grid.yaw.to_bits());
            let stale = self.vis_key.as_ref() != Some(&key);
            let tol = self.knobs.vis_tolerance;
            let moved = !same_pose
                && (tol == 0.0
                    || idx.iter().any(|&i| {
                        let sc = &self.scratch[i];
                        sc.vis_positions.len() != sc.posed.positions.len()
                            || sc
                                .posed
                                .positions
                                .iter()
                                .zip(&sc.vis_positions)
                                .any(|(a, b)| a.distance_squared(*b) > tol * tol)
                    }));
            let due =
                stale || (moved && self.frame.is_multiple_of(self.knobs.vis_every as u64)) || self.vis_pose.is_none();
            if due {
                let s1 = Instant::now();
                let meshes: Vec<_> = idx.iter().map(|&i| (&subject.hands[i].coarse, &self.scratch[i].posed)).collect();
                let bvh = SceneBvh::build(&meshes);
                t.bvh = s1.elapsed().as_secs_f64();
                let s2 = Instant::now();
                let dirs = self.vis_dirs(grid, f);
                let fine = self.vis_dirs(grid, 1);
                for &i in &idx {
                    let ht = &prepared.hands[i];
                    let sc = &mut self.scratch[i];
                    match mode {
                        VisMode::Adaptive(_) => visibility::compute_adaptive(
                            &bvh,
                            &sc.posed,
                            &ht.dedup.dup_of,
                            &dirs,
                            &fine,
                            ht.eps,
                            &mut sc.vis,
                        ),
                        _ => visibility::compute(&bvh, &sc.posed, &ht.dedup.dup_of, &dirs, ht.eps, &mut sc.vis),
                    }
                    rays += sc.vis.rays;
                    sc.vis_positions.clear();
                    sc.vis_positions.extend_from_slice(&sc.posed.positions);
                }
                t.visibility = s2.elapsed().as_secs_f64();
                self.vis_key = Some(key);
                self.vis_pose = Some(pose_key);
            }
        }
        self.rays = rays;
        // Features depend on pose, visibility, light and eye.
        let mut fkey = (pose_key ^ self.vis_pose.unwrap_or(0).rotate_left(7)).wrapping_mul(0x100_0000_01b3);
        for v in eye.to_array().iter().chain(&[grid.yaw]) {
            fkey = (fkey ^ v.to_bits() as u64).wrapping_mul(0x100_0000_01b3);
        }
        for w in &sgrid.weight {
            for c in w {
                fkey = (fkey ^ c.to_bits() as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
        fkey ^= (sgrid.ns as u64) << 40 ^ (mode.shading_factor().unwrap_or(0) as u64) << 48;
        if self.last_features == Some(fkey) {
            self.cache.feature_hits += 1;
            return Ok(idx);
        }
        self.cache.feature_misses += 1;
        self.last_features = Some(fkey);
        let s3 = Instant::now();
        let dirs = mode.shading_factor().map(|f| self.vis_dirs(grid, f));
        for &i in &idx {
            let sc = &mut self.scratch[i];
            let vis = dirs.as_deref().map(|d| (&sc.vis, d));
            shade(&sc.posed, sgrid, vis, eye, &mut sc.features);
        }
        t.shading = s3.elapsed().as_secs_f64();
        let s4 = Instant::now();
        for &i in &idx {
            let sc = &mut self.scratch[i];
            projection::project(&subject.hands[i].coarse, &prepared.hands[i].table, &sc.features, &mut sc.uv);
        }
        t.projection = s4.elapsed().as_secs_f64();
        Ok(idx)
    }

    /// Forget the cached pose, visibility and features: the next frame computes everything
    /// (benchmarks measure that cold cost).
    pub fn clear_caches(&mut self) {
        self.last_pose = None;
        self.vis_pose = None;
        self.last_features = None;
        self.colour_key = None;
        self.vis_key = None;
    }

    /// Visibility directions for this grid and factor, built once per (grid, yaw, factor).
    fn vis_dirs(&mut self, grid: &LightGrid, f: usize) -> Arc<VisDirections> {
        let key = (grid.rows, grid.cols, grid.yaw.to_bits(), f);
        if let Some((_, d)) = self.dirs.iter().find(|(k, _)| *k == key) {
            return d.clone();
        }
        if self.dirs.len() >= 8 {
            self.dirs.remove(0);
        }
        let d = Arc::new(VisDirections::new(grid, f));
        self.dirs.push((key, d.clone()));
        d
    }

    /// Channels-first UV feature planes of hand `i` from the last `features` call.
    pub fn uv_features(&self, i: usize) -> &[f32] {
        &self.scratch[i].uv
    }
    /// Per-vertex features of hand `i` from the last call.
    pub fn vertex_features(&self, i: usize) -> &[[f32; CHANNELS]] {
        &self.scratch[i].features
    }
    pub fn visibility(&self, i: usize) -> &Visibility {
        &self.scratch[i].vis
    }
    pub fn posed(&self, i: usize) -> &Posed {
        &self.scratch[i].posed
    }

    /// Name of the model that colours frames: the learned model's, or "physics".
    /// Primitives the last frame's frustum culling left out.
    pub fn culled(&self) -> usize {
        self.march.culled
    }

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
        if st.needs_decode() {
            let s5 = Instant::now();
            let model = self.model.clone().expect("needs_decode implies a model");
            let mut outs = self.take_colour_buffers(&st);
            model.colour(&self.colour_inputs(&st, scene), &mut outs);
            self.put_colours(&mut st, outs, s5.elapsed().as_secs_f64());
        }
        Ok(self.stage_march(st, camera))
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
        let idx = self.features(scene, grid, sgrid, eye, &mut t)?;
        let energy = grid.energy();
        // Colour depends on the features (pose, light, eye), the energy and the model.
        let model_id = self.model.as_ref().map_or(0, |m| Arc::as_ptr(m) as *const () as u64);
        let key = (self.last_features.unwrap_or(0) ^ (energy.to_bits() as u64) << 20 ^ model_id.rotate_left(32))
            .wrapping_mul(0x100_0000_01b3);
        let mut st = Staged { idx, t, energy, decode: false };
        if self.colour_key == Some(key) {
            self.cache.colour_hits += 1;
            return Ok(st);
        }
        self.cache.colour_misses += 1;
        self.colour_key = Some(key);
        if self.model.is_some() {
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
        assert!(!st.decode, "stage_march before the staged frame's colours were decoded");
        let mut t = st.t;
        let prepared = self.prepared.clone();
        let s6 = Instant::now();
        let posed: Vec<&Posed> = st.idx.iter().map(|&i| &self.scratch[i].posed).collect();
        let colour: Vec<Option<&[[f32; 3]]>> = st.idx.iter().map(|&i| Some(&self.scratch[i].colour[..])).collect();
        let views: &[Camera] = if self.knobs.cull { std::slice::from_ref(camera) } else { &[] };
        let voxel_size = fill_march_scene(&prepared, &st.idx, &posed, &colour, views, &mut self.march);
        let params = MarchParams { step: self.knobs.step * voxel_size, t_min: self.knobs.t_min };
        march(&self.march.scene, camera, &params, &mut self.image);
        t.march = s6.elapsed().as_secs_f64();
        self.frame += 1;
        t
    }
}

/// A frame between [`Renderer::stage_features`] and [`Renderer::stage_march`].
#[derive(Debug)]
pub struct Staged {
    idx: Vec<usize>,
    t: Timings,
    energy: f32,
    decode: bool,
}

impl Staged {
    /// Whether the colours still need the decoder (no colour-cache hit, a model present).
    pub fn needs_decode(&self) -> bool {
        self.decode
    }
    /// Hands in this frame (the decoder's batch grows by this many).
    pub fn hands(&self) -> usize {
        self.idx.len()
    }
}

/// Physics-only colour of one hand's texels from its UV feature planes: albedo · d / π plus
/// the roughness-blended specular lobes.
pub fn physics_colour(ht: &HandTier, uv: &[f32], out: &mut [[f32; 3]]) {
    let plane = out.len();
    for (k, c) in out.iter_mut().enumerate() {
        let a = ht.albedo[k];
        let w = ht.spec_weight[k];
        for ch in 0..3 {
            let d = uv[ch * plane + k];
            let s = w[0] * uv[(3 + ch) * plane + k] + w[1] * uv[(6 + ch) * plane + k] + w[2] * uv[(9 + ch) * plane + k];
            c[ch] = a[ch] * d * std::f32::consts::FRAC_1_PI + s;
        }
    }
}

/// Buffers of one frame's march scene, reused frame to frame.
#[derive(Default)]
pub struct MarchBuffers {
    pub scene: MarchScene,
    /// Primitive poses per hand of the last fill (in the order of `hands`), culled ones too.
    pub prims: Vec<Vec<PrimitivePose>>,
    /// Voxel offset of each hand's first primitive (meaningful when nothing was culled).
    pub offsets: Vec<usize>,
    /// Primitives of the last fill outside every view: neither filled nor marched.
    pub culled: usize,
    /// Kept primitives: pose, first voxel, occupied local box.
    pub poses: Vec<(PrimitivePose, u32, [glam::Vec3A; 2])>,
    /// (hand k, primitive j) of each kept primitive, in voxel order.
    pub kept: Vec<(u32, u32)>,
    sizes: Vec<f32>,
}

/// World bounds of the occupied local box [lo, hi] ⊂ [−1, 1]³ of a posed primitive.
pub fn occupied_world_bounds(p: &PrimitivePose, lo: glam::Vec3A, hi: glam::Vec3A) -> (glam::Vec3A, glam::Vec3A) {
    let (_, aabb) = crate::mvp::march::MarchPrim::from_pose(p, 0, lo, hi);
    (aabb.min, aabb.max)
}

/// Place the hands' primitives (from their posed meshes) and fill every voxel with
/// (colour of its surface texel, density); `colour[k] = None` leaves colour 0 (opacity-only
/// scenes, e.g. for shadow rays). With `views` given, primitives outside every one of those
/// cameras' frusta are left out (not filled, not in the BVH; `buf.culled` counts them); an
/// empty `views` keeps all (shadow rays start anywhere). Returns the median voxel size
/// (metres) over all primitives, culled or not, the march step unit: boxes at cap poles are
/// far smaller than the rest and would otherwise force a tiny step.
pub fn fill_march_scene(
    prepared: &Prepared,
    hands: &[usize],
    posed: &[&Posed],
    colour: &[Option<&[[f32; 3]]>],
    views: &[Camera],
    buf: &mut MarchBuffers,
) -> f32 {
    let voxel_size = place_march_prims(prepared, hands, posed, views, buf);
    let per = prepared.hands[0].volumes.per_prim();
    if buf.scene.voxels != prepared.spec.voxels {
        buf.scene = MarchScene::new(prepared.spec.voxels);
    }
    buf.scene.data.resize(buf.kept.len() * per, [0.0; 4]);
    let kept = &buf.kept;
    buf.scene.data.par_chunks_mut(per).zip(kept.par_iter()).for_each(|(dst, &(k, j))| {
        let ht = &prepared.hands[hands[k as usize]];
        let col = colour[k as usize];
        let v0 = j as usize * per;
        let texel = &ht.volumes.surface_texel[v0..v0 + per];
        let density = &ht.volumes.density[v0..v0 + per];
        for ((d, &t), &s) in dst.iter_mut().zip(texel).zip(density) {
            let c = col.map_or([0.0; 3], |c| c[t as usize]);
            *d = [c[0], c[1], c[2], s];
        }
    });
    buf.scene.set_prims(buf.poses.iter().copied());
    voxel_size
}

/// The placement half of [`fill_march_scene`]: pose every primitive, keep those inside some
/// view (all when `views` is empty) in `buf.kept` and `buf.poses` (with their voxel offsets
/// in kept order), and return the median voxel size over all primitives.
pub fn place_march_prims(
    prepared: &Prepared,
    hands: &[usize],
    posed: &[&Posed],
    views: &[Camera],
    buf: &mut MarchBuffers,
) -> f32 {
    let subject = &prepared.subject;
    let per = prepared.hands[0].volumes.per_prim();
    buf.prims.resize_with(hands.len(), Vec::new);
    buf.offsets.clear();
    buf.kept.clear();
    buf.sizes.clear();
    for (k, &i) in hands.iter().enumerate() {
        let ht = &prepared.hands[i];
        ht.layout.pose(&subject.hands[i].coarse, posed[k], &mut buf.prims[k]);
        buf.offsets.push(buf.kept.len() * per);
        for (j, p) in buf.prims[k].iter().enumerate() {
            buf.sizes
                .push((0..3).map(|a| 2.0 * p.half[a] / prepared.spec.voxels[a] as f32).fold(f32::INFINITY, f32::min));
            let [lo, hi] = ht.volumes.occupied[j];
            let (wlo, whi) = occupied_world_bounds(p, lo, hi);
            if views.is_empty() || views.iter().any(|c| c.sees_box(wlo, whi)) {
                buf.kept.push((k as u32, j as u32));
            }
        }
    }
    let total_prims = buf.sizes.len();
    buf.culled = total_prims - buf.kept.len();
    buf.poses.clear();
    for (n, &(k, j)) in buf.kept.iter().enumerate() {
        let ht = &prepared.hands[hands[k as usize]];
        buf.poses.push((buf.prims[k as usize][j as usize], (n * per) as u32, ht.volumes.occupied[j as usize]));
    }
    let mid = total_prims / 2;
    if total_prims == 0 {
        1.0
    } else {
        *buf.sizes.select_nth_unstable_by(mid, f32::total_cmp).1
    }
}
