//! The per-session frame state both backends plan frames with: it skins the hands once per
//! pose, decides when visibility is retraced (`visibility`, `vis_every`, `vis_tolerance`),
//! holds the visibility direction tables, and keys the feature and colour caches. A backend
//! asks [`FrameState::plan`] what this frame must compute, a list of stage operations
//! ([`Op`]) with their inputs, and executes exactly that; what the plan leaves out stays
//! valid in the backend's buffers (host memory on the CPU, resident device buffers on the
//! GPU). Every knob reaches the stages through the operations.

use super::{CacheStats, Knobs, Output, Prepared, RenderError, SceneHand, VisMode};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::features::sharp::SharpLights;
use crate::features::visibility::VisDirections;
use crate::subject::mesh::{skin, Posed};
use glam::Vec3A;
use std::sync::Arc;
use std::time::Instant;

/// (grid rows, grid cols, the directions' key, factor) a direction table was built for.
type DirsKey = (usize, usize, u64, usize);

const FNV: u64 = 0x100_0000_01b3;

/// What the visibility stage does in a planned frame (how [`FrameState::plan`] decides its
/// [`Op`]s).
#[derive(Clone, Debug)]
enum VisStep {
    /// Visibility off: every direction visible.
    Off,
    /// The bits traced in an earlier frame still hold (same hands, mode and visibility
    /// directions; the pose within the schedule); the shading reads them along `shade`.
    Reuse { shade: Arc<VisDirections> },
    /// Trace along `dirs` (refined to `fine` where coarse bits disagree, adaptive mode); the
    /// shading reads the result along `shade`.
    Trace { dirs: Arc<VisDirections>, fine: Option<Arc<VisDirections>>, shade: Arc<VisDirections> },
}

impl VisStep {
    /// The directions the shading reads visibility bits along (None: visibility off).
    fn shade_dirs(&self) -> Option<&Arc<VisDirections>> {
        match self {
            VisStep::Off => None,
            VisStep::Reuse { shade } | VisStep::Trace { shade, .. } => Some(shade),
        }
    }
}

/// One stage operation of a planned frame, with every input the plan decides (the knobs reach
/// the stages only through these). Both backends execute a plan's operations in order and
/// compute nothing else; what a frame leaves out, the backend's buffers still hold from the
/// frame that last computed it. The scene's hands are skinned by the plan itself (the CPU
/// does it for both backends: the occluders and the placement need the posed meshes there).
#[derive(Clone, Debug)]
pub enum Op {
    /// Visibility bits of every scene hand (each shadows the others) along `dirs`, refined
    /// to `fine` where neighbouring coarse bits disagree (adaptive mode). The bits are kept
    /// for the frames that reuse them.
    Trace { dirs: Arc<VisDirections>, fine: Option<Arc<VisDirections>> },
    /// Per-vertex diffuse and specular features for a viewer at `eye`, over the light grid's
    /// `spec_sub`² sub-cells per cell; the visibility bits are read along `vis` (those traced
    /// this frame, or kept from the last trace), every direction visible when `None`. With
    /// `sharp`, the vertices shade its `rest` (the sharp cells left out).
    Shade { vis: Option<Arc<VisDirections>>, eye: Vec3A, spec_sub: usize, sharp: Option<Arc<SharpLights>> },
    /// Each hand's per-vertex features into its UV feature planes.
    Project,
    /// The sharp lights at every texel (the `sharp` knob): each hand's texel points traced
    /// toward them against every hand of the scene, their terms for a viewer at `eye` added
    /// to the UV planes. Follows `Project` whenever the features are computed with sharp
    /// lights.
    Sharp { lights: Arc<SharpLights>, eye: Vec3A },
    /// Texel colours from the UV planes: the learned model's decode when `learned`, physics
    /// colour otherwise; `energy` is the light's energy s (the networks' normalisation).
    Colour { learned: bool, energy: f32 },
    /// Primitive placement (left out where outside every view, with `cull`) and the voxel
    /// fill from the texel colours.
    Fill { cull: bool },
    /// The ray march of each view: `step` voxels between samples, early termination below
    /// transmittance `t_min`.
    March { step: f32, t_min: f32 },
    /// The texel colours are the frame's output (texture delivery): no fill, no march.
    Texture,
}

/// What one frame must compute (from [`FrameState::plan`]): the scene's hands and the
/// operations, in order.
#[derive(Clone, Debug)]
pub struct FramePlan {
    /// Prepared-hand index of each scene hand, in scene order.
    pub idx: Vec<usize>,
    /// The hands were re-skinned this frame (the posed meshes changed).
    pub posed_changed: bool,
    pub ops: Vec<Op>,
    /// Wall time of the skinning, seconds.
    pub lbs_s: f64,
}

impl FramePlan {
    /// The frame's visibility trace, if it has one.
    pub fn trace(&self) -> Option<(&Arc<VisDirections>, Option<&Arc<VisDirections>>)> {
        self.ops.iter().find_map(|op| match op {
            Op::Trace { dirs, fine } => Some((dirs, fine.as_ref())),
            _ => None,
        })
    }
    /// The light's energy of the frame's colour operation (None: the colours are kept).
    pub fn colour(&self) -> Option<f32> {
        self.ops.iter().find_map(|op| match op {
            Op::Colour { energy, .. } => Some(*energy),
            _ => None,
        })
    }
    /// The march half's inputs, read off its operations (None: a texture frame).
    pub fn march(&self) -> Option<MarchInputs> {
        march_inputs(&self.ops)
    }
}

/// What the fill and the march of a frame read (from its [`Op::Fill`] and [`Op::March`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchInputs {
    pub cull: bool,
    /// Voxels between samples.
    pub step: f32,
    pub t_min: f32,
}

/// The march inputs of `ops`: None unless they hold both the fill and the march.
pub fn march_inputs(ops: &[Op]) -> Option<MarchInputs> {
    let cull = ops.iter().find_map(|op| match op {
        Op::Fill { cull } => Some(*cull),
        _ => None,
    })?;
    let (step, t_min) = ops.iter().find_map(|op| match op {
        Op::March { step, t_min } => Some((*step, *t_min)),
        _ => None,
    })?;
    Some(MarchInputs { cull, step, t_min })
}

/// Per-session state shared by the CPU and the GPU backend: posed meshes and the keys of
/// every cache. See the module docs.
pub struct FrameState {
    pub prepared: Arc<Prepared>,
    pub knobs: Knobs,
    posed: Vec<Posed>,
    /// Vertex positions of each prepared hand when its visibility was last traced.
    vis_positions: Vec<Vec<Vec3A>>,
    /// Frames whose pose changed, this one included (the `vis_every` schedule counts these).
    moves: u64,
    last_pose: Option<u64>,
    /// (hand indices, mode, the directions' key) the cached visibility was traced for: a
    /// new yaw or envmap whose light sits elsewhere in its cells traces again.
    vis_key: Option<(Vec<usize>, VisMode, u64)>,
    vis_pose: Option<u64>,
    last_features: Option<u64>,
    colour_key: Option<u64>,
    dirs: Vec<(DirsKey, Arc<VisDirections>)>,
    pub cache: CacheStats,
}

impl FrameState {
    pub fn new(prepared: Arc<Prepared>, knobs: Knobs) -> FrameState {
        let n = prepared.hands.len();
        FrameState {
            prepared,
            knobs,
            posed: (0..n).map(|_| Posed::default()).collect(),
            vis_positions: vec![Vec::new(); n],
            moves: 0,
            last_pose: None,
            vis_key: None,
            vis_pose: None,
            last_features: None,
            colour_key: None,
            dirs: Vec::new(),
            cache: CacheStats::default(),
        }
    }

    /// The posed coarse mesh of prepared hand `i` (as of the last frame it was in).
    pub fn posed(&self, i: usize) -> &Posed {
        &self.posed[i]
    }

    /// Resolve the scene's hands and skin them unless the pose is the last frame's. Returns
    /// the hand indices, the pose key and whether the meshes changed.
    pub fn pose(&mut self, scene: &[SceneHand]) -> Result<(Vec<usize>, u64, bool), RenderError> {
        let idx = self.prepared.hand_indices(scene)?;
        let mut key = 0xcbf2_9ce4_8422_2325u64;
        for (h, &i) in scene.iter().zip(&idx) {
            key = (key ^ h.pose.hash64() ^ (i as u64) << 56).wrapping_mul(FNV);
        }
        let same = self.last_pose == Some(key);
        if same {
            self.cache.pose_hits += 1;
        } else {
            self.cache.pose_misses += 1;
            self.moves += 1;
            for (h, &i) in scene.iter().zip(&idx) {
                let hand = &self.prepared.subject.hands[i];
                let m = h.pose.skinning_matrices(&hand.skeleton);
                skin(&hand.coarse, &m, &mut self.posed[i]);
            }
        }
        self.last_pose = Some(key);
        Ok((idx, key, !same))
    }

    /// Plan a frame: skin, decide the visibility step and which caches hold. The state then
    /// assumes the backend computes what the plan asks; a backend that fails part-way calls
    /// [`FrameState::clear_caches`]. `model_id` tells colour models apart (0: physics);
    /// `output` says whether the plan ends in the fill and the march, or in the texels.
    pub fn plan(
        &mut self,
        scene: &[SceneHand],
        grid: &LightGrid,
        sgrid: &ShadingGrid,
        eye: Vec3A,
        model_id: u64,
        output: Output,
    ) -> Result<FramePlan, RenderError> {
        self.knobs.validate()?;
        // The shading reads the sub-cells the light grid was built with: the knob is the
        // grid's, so a grid built for another spec_sub is refused, not shaded silently.
        if grid.ns != self.knobs.spec_sub || sgrid.ns != grid.ns {
            return Err(RenderError::GridMismatch { knob: self.knobs.spec_sub, grid: grid.ns, shading: sgrid.ns });
        }
        let s0 = Instant::now();
        let (idx, pose_key, posed_changed) = self.pose(scene)?;
        let lbs_s = s0.elapsed().as_secs_f64();
        let vis = self.plan_visibility(&idx, grid, pose_key, posed_changed);
        // Features depend on pose, visibility, light and eye.
        let mut fkey = (pose_key ^ self.vis_pose.unwrap_or(0).rotate_left(7)).wrapping_mul(FNV);
        for v in eye.to_array().iter().chain(&[grid.yaw]) {
            fkey = (fkey ^ v.to_bits() as u64).wrapping_mul(FNV);
        }
        for w in &sgrid.weight {
            for c in w {
                fkey = (fkey ^ c.to_bits() as u64).wrapping_mul(FNV);
            }
        }
        // Where each cell's light sits within it: two envmaps whose cells hold the same light
        // can place it differently.
        for (d, s) in sgrid.sub_dirs.iter().zip(&sgrid.sub_share) {
            for v in [d.x, d.y, d.z, *s] {
                fkey = (fkey ^ v.to_bits() as u64).wrapping_mul(FNV);
            }
        }
        for d in &sgrid.dirs {
            for v in [d.x, d.y, d.z] {
                fkey = (fkey ^ v.to_bits() as u64).wrapping_mul(FNV);
            }
        }
        fkey ^= (sgrid.ns as u64) << 40 ^ (self.knobs.visibility.shading_factor().unwrap_or(0) as u64) << 48;
        fkey = (fkey ^ self.knobs.sharp as u64).wrapping_mul(FNV);
        // Bits traced this frame are shaded this frame (a retrace at the same pose, after the
        // mode changed, keys the same features).
        let features = self.last_features != Some(fkey) || matches!(vis, VisStep::Trace { .. });
        if features {
            self.cache.feature_misses += 1;
        } else {
            self.cache.feature_hits += 1;
        }
        self.last_features = Some(fkey);
        // Colour depends on the features, the energy and the model.
        let energy = grid.energy();
        let ckey = (fkey ^ (energy.to_bits() as u64) << 20 ^ model_id.rotate_left(32)).wrapping_mul(FNV);
        let colour = self.colour_key != Some(ckey);
        if colour {
            self.cache.colour_misses += 1;
        } else {
            self.cache.colour_hits += 1;
        }
        self.colour_key = Some(ckey);
        let k = self.knobs;
        let mut ops = Vec::with_capacity(6);
        if let VisStep::Trace { dirs, fine, .. } = &vis {
            ops.push(Op::Trace { dirs: dirs.clone(), fine: fine.clone() });
        }
        if features {
            // Sharp lights need visibility: without it nothing is shadowed to sharpen.
            let sharp = (k.sharp > 0 && vis.shade_dirs().is_some())
                .then(|| Arc::new(SharpLights::new(sgrid, k.sharp)))
                .filter(|s| !s.cells.is_empty());
            ops.push(Op::Shade { vis: vis.shade_dirs().cloned(), eye, spec_sub: k.spec_sub, sharp: sharp.clone() });
            ops.push(Op::Project);
            if let Some(lights) = sharp {
                ops.push(Op::Sharp { lights, eye });
            }
        }
        if colour {
            ops.push(Op::Colour { learned: model_id != 0, energy });
        }
        match output {
            Output::Views => ops.extend(self.march_ops()),
            Output::Textures => ops.push(Op::Texture),
        }
        Ok(FramePlan { idx, posed_changed, ops, lbs_s })
    }

    /// The march half of every plan, from the knobs: the fill and the march. (A caller that
    /// colours the texels itself, the teacher, marches with these too.)
    pub fn march_ops(&self) -> [Op; 2] {
        [Op::Fill { cull: self.knobs.cull }, Op::March { step: self.knobs.step, t_min: self.knobs.t_min }]
    }

    /// Visibility is traced when the hands, the mode or the visibility directions (the grid's yaw, where its light sits) changed,
    /// or when the pose moved (beyond `vis_tolerance` of where it was traced) on a frame the
    /// `vis_every` schedule picks: counting the frames whose pose changed from 0, every N-th
    /// (0, N, 2N, …). Reused otherwise.
    fn plan_visibility(&mut self, idx: &[usize], grid: &LightGrid, pose_key: u64, moved_pose: bool) -> VisStep {
        let mode = self.knobs.visibility;
        let (Some(f), Some(sf)) = (mode.factor(), mode.shading_factor()) else { return VisStep::Off };
        let key = (idx.to_vec(), mode, VisDirections::directions(grid, f).1);
        let stale = self.vis_key.as_ref() != Some(&key) || self.vis_pose.is_none();
        let tol = self.knobs.vis_tolerance;
        let moved = moved_pose
            && (tol == 0.0
                || idx.iter().any(|&i| {
                    let (now, then) = (&self.posed[i].positions, &self.vis_positions[i]);
                    now.len() != then.len() || now.iter().zip(then).any(|(a, b)| a.distance_squared(*b) > tol * tol)
                }));
        let shade = self.vis_dirs(grid, sf);
        // `moves` counts this frame: the first is move 1, so moves − 1 frames have passed.
        if !(stale || (moved && (self.moves - 1).is_multiple_of(self.knobs.vis_every as u64))) {
            return VisStep::Reuse { shade };
        }
        for &i in idx {
            self.vis_positions[i].clone_from(&self.posed[i].positions);
        }
        self.vis_key = Some(key);
        self.vis_pose = Some(pose_key);
        let dirs = self.vis_dirs(grid, f);
        let fine = matches!(mode, VisMode::Adaptive(_)).then(|| self.vis_dirs(grid, 1));
        VisStep::Trace { dirs, fine, shade }
    }

    /// Visibility directions for this grid and factor, built once per (grid shape, factor,
    /// directions: they follow the yaw and where the cells' light is).
    pub fn vis_dirs(&mut self, grid: &LightGrid, f: usize) -> Arc<VisDirections> {
        let key = (grid.rows, grid.cols, VisDirections::directions(grid, f).1, f);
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

    /// Forget the cached pose, visibility, features and colours: the next frame computes
    /// everything (benchmarks measure that cold cost; a backend calls it after a failure).
    pub fn clear_caches(&mut self) {
        self.last_pose = None;
        self.vis_pose = None;
        self.last_features = None;
        self.colour_key = None;
        self.vis_key = None;
    }
}
