//! Validation at the door (STYLE.md 4): requests become `Valid*` values before anything is
//! queued; every error names the field, the bound and the value given.

use super::proto;
use super::refusal::Refusal;
use crate::camera::{Camera, Fov};
use crate::envmap::Envmap;
use crate::frame::{KnobOverrides, Knobs, RenderError, SceneHand};
use crate::math::{quat_is_valid, Side};
use crate::subject::pose::{Pose, Root, XrJointPose};
use crate::subject::skeleton::JOINT_COUNT;
use crate::subject::{Subject, Tier};
use glam::{Quat, Vec3};
use tonic::Status;

pub const MIN_SIZE: u32 = 16;
/// `OpenSession.fps` bounds and the rate a session that names none is costed at.
pub const MAX_FPS: f32 = 240.0;
pub const DEFAULT_FPS: f64 = 30.0;
pub const MAX_SIZE: u32 = 4096;

#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub field: String,
    pub msg: String,
}

impl Invalid {
    pub fn new(field: impl Into<String>, msg: impl Into<String>) -> Invalid {
        Invalid { field: field.into(), msg: msg.into() }
    }

    /// The metric label of every request the validation refuses.
    pub fn kind(&self) -> &'static str {
        Refusal::InvalidArgument.label()
    }
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` {}", self.field, self.msg)
    }
}

impl std::error::Error for Invalid {}

impl From<Invalid> for Status {
    fn from(e: Invalid) -> Status {
        Refusal::InvalidArgument.status(e.to_string())
    }
}

/// Why a frame failed once it was accepted: the client's input (INVALID_ARGUMENT), or the
/// device that ran it (INTERNAL: nothing the client sent can fix it).
#[derive(Clone, Debug, thiserror::Error)]
pub enum FrameError {
    #[error(transparent)]
    Invalid(#[from] Invalid),
    #[error("the device failed: {0}")]
    Device(#[source] crate::frame::DeviceFailure),
    /// The worker lost the frame (its batch panicked); the session goes on.
    #[error("the worker failed on this frame: {0}")]
    Worker(String),
}

impl FrameError {
    /// Stable snake_case kind (the metric label, [`Refusal::label`]).
    pub fn kind(&self) -> &'static str {
        Refusal::from(self).label()
    }
}

#[cfg(feature = "render")]
impl From<crate::gpu::GpuError> for FrameError {
    fn from(e: crate::gpu::GpuError) -> FrameError {
        match e {
            crate::gpu::GpuError::Frame(e) => FrameError::from(e),
            e => FrameError::Device(e.into()),
        }
    }
}

impl From<crate::frame::RenderError> for FrameError {
    fn from(e: crate::frame::RenderError) -> FrameError {
        match e {
            crate::frame::RenderError::Device(m) => FrameError::Device(m),
            // The worker routes each frame to a backend that takes it: one that did not is ours.
            e @ crate::frame::RenderError::NotTaken { .. } => FrameError::Worker(e.to_string()),
            // The server built the light grid for its own knobs: a mismatch is ours (INTERNAL).
            e @ crate::frame::RenderError::GridMismatch { .. } => FrameError::Worker(e.to_string()),
            crate::frame::RenderError::Knob { field, bound, value } => {
                FrameError::Invalid(Invalid::new(format!("knobs.{field}"), format!("must be {bound}, got {value}")))
            }
            e => FrameError::Invalid(Invalid::new("frame", e.to_string())),
        }
    }
}

impl FrameError {
    /// The reply that carries this error for frame `seq` of a stream (no views).
    pub fn reply(&self, seq: u64, client_time_us: i64) -> super::proto::StreamReply {
        let (field, message) = match self {
            FrameError::Invalid(i) => (i.field.clone(), i.msg.clone()),
            e => (String::new(), e.to_string()),
        };
        let code = Refusal::from(self).code_name().into();
        let error = super::proto::FrameError { code, field, message };
        super::proto::StreamReply { seq, client_time_us, error: Some(error), ..Default::default() }
    }
}

impl From<FrameError> for Status {
    fn from(e: FrameError) -> Status {
        match e {
            FrameError::Invalid(i) => i.into(),
            e => Refusal::from(&e).status(e.to_string()),
        }
    }
}

/// A view as validated: its field of view, size and pose, and the camera they resolve to.
#[derive(Clone, Debug)]
pub struct ValidView {
    pub fov: Fov,
    pub width: u32,
    pub height: u32,
    pub pose: (Vec3, Quat),
    camera: Camera,
}

impl ValidView {
    /// Resolve a view; `field` names it in the error.
    fn new(field: &str, fov: Fov, width: u32, height: u32, pose: (Vec3, Quat)) -> Result<ValidView, Invalid> {
        let camera =
            Camera::from_openxr(pose.0, pose.1, fov, width, height).map_err(|e| Invalid::new(field, e.to_string()))?;
        Ok(ValidView { fov, width, height, pose, camera })
    }

    pub fn camera(&self) -> Camera {
        self.camera
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ValidEnv {
    Preset {
        spec: String,
        yaw_deg: f32,
    },
    Grid {
        env: Envmap,
        yaw_deg: f32,
    },
    /// An uploaded HDR, by its SHA-256.
    Uploaded {
        sha256: String,
        env: std::sync::Arc<Envmap>,
        yaw_deg: f32,
    },
}

impl ValidEnv {
    /// A cheap content key (the light-grid cache key).
    pub fn key(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |b: &[u8]| {
            for x in b {
                h = (h ^ *x as u64).wrapping_mul(0x100_0000_01b3);
            }
        };
        match self {
            ValidEnv::Preset { spec, yaw_deg } => {
                eat(b"preset");
                eat(spec.as_bytes());
                eat(&yaw_deg.to_le_bytes());
            }
            ValidEnv::Grid { env, yaw_deg } => {
                eat(b"grid");
                eat(&env.hash64().to_le_bytes());
                eat(&yaw_deg.to_le_bytes());
            }
            ValidEnv::Uploaded { sha256, yaw_deg, .. } => {
                eat(b"upload");
                eat(sha256.as_bytes());
                eat(&yaw_deg.to_le_bytes());
            }
        }
        h
    }

    /// The lat-long map and yaw (a preset is built once per spec and shared: [`preset`]).
    pub fn resolve(&self) -> Result<(std::sync::Arc<Envmap>, f32), Invalid> {
        match self {
            ValidEnv::Preset { spec, yaw_deg } => {
                preset(spec).map(|e| (e, *yaw_deg)).map_err(|e| Invalid::new("envmap.preset", e.to_string()))
            }
            ValidEnv::Grid { env, yaw_deg } => Ok((std::sync::Arc::new(env.clone()), *yaw_deg)),
            ValidEnv::Uploaded { env, yaw_deg, .. } => Ok((env.clone(), *yaw_deg)),
        }
    }
}

#[derive(Clone, Debug)]
pub struct ValidOpen {
    /// The loaded subject the open names (resolved once: nothing looks it up again).
    pub subject: std::sync::Arc<Subject>,
    pub sides: Vec<Side>,
    pub tier: Tier,
    pub knobs: Knobs,
    /// The preset the knobs are ("default", "fast", "balanced", "quality" or "custom").
    pub preset: String,
    /// Whether the open set `knobs.sharp`; where it did not, the colour model's own value
    /// applies ([`ValidOpen::for_model`]).
    pub sharp_set: bool,
    pub views: Vec<ValidView>,
    pub encoding: proto::Encoding,
    pub depth: bool,
    pub envmap: ValidEnv,
    pub exposure: f32,
    pub stereo_shared: bool,
    /// The colour stage asked for (resolved against the subject and tier by the registry).
    pub model: crate::nn::registry::Choice,
    /// The frame rate the client will stream at, Hz (admission costs the session by it).
    pub fps: f64,
    /// Relit textures instead of frames (`Delivery::Texture`).
    pub texture: bool,
}

impl ValidOpen {
    /// The knobs for the colour model the registry chose: a student trained on features
    /// with sharp lights is fed them unless the open said otherwise
    /// ([`KnobOverrides::resolve_for`]).
    pub fn for_model(&mut self, model: Option<&dyn crate::frame::ColourModel>) {
        if !self.sharp_set {
            self.knobs.sharp = model.map_or(0, |m| m.sharp());
        }
    }
}

#[derive(Clone, Debug)]
pub struct ValidFrame {
    pub seq: u64,
    pub client_time_us: i64,
    pub hands: Vec<SceneHand>,
    /// Hands the client marked untracked (their poses unread): the stream draws them at
    /// their last tracked pose, or leaves them out ([`hold_untracked`]).
    pub untracked: Vec<Side>,
    /// The open's views at the poses this frame moves them to, resolved (`frame.view_poses`).
    pub views: Option<Vec<ValidView>>,
    pub envmap: Option<ValidEnv>,
}

/// Resolve a frame's untracked hands against `last`, the last tracked pose of each side in
/// this session (updated from the frame's tracked hands): an untracked hand is drawn at its
/// last pose, or left out if it never had one. Err when nothing is left to draw.
pub fn hold_untracked(f: &mut ValidFrame, last: &mut Vec<SceneHand>) -> Result<(), Invalid> {
    for h in &f.hands {
        match last.iter_mut().find(|l| l.side == h.side) {
            Some(l) => *l = h.clone(),
            None => last.push(h.clone()),
        }
    }
    for s in std::mem::take(&mut f.untracked) {
        if let Some(l) = last.iter().find(|l| l.side == s) {
            f.hands.push(l.clone());
        }
    }
    if f.hands.is_empty() {
        return Err(Invalid::new("frame.hands", "every hand is untracked and none was tracked before in this session"));
    }
    Ok(())
}

fn finite(field: &str, v: f32) -> Result<f32, Invalid> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Invalid::new(field, format!("must be finite, got {v}")))
    }
}

fn vec3(field: &str, v: &Option<proto::Vec3>) -> Result<Vec3, Invalid> {
    let v = v.as_ref().ok_or_else(|| Invalid::new(field, "is required"))?;
    let p = Vec3::new(v.x, v.y, v.z);
    if !p.is_finite() {
        return Err(Invalid::new(field, format!("must be finite, got {p:?}")));
    }
    if p.abs().max_element() > 1e4 {
        return Err(Invalid::new(field, format!("must be within ±10 km, got {p:?}")));
    }
    Ok(p)
}

fn quat(field: &str, q: &Option<proto::Quat>) -> Result<Quat, Invalid> {
    let q = q.as_ref().ok_or_else(|| Invalid::new(field, "is required"))?;
    let v = Quat::from_xyzw(q.x, q.y, q.z, q.w);
    if !quat_is_valid(v) {
        return Err(Invalid::new(
            field,
            format!("must be a finite, non-zero quaternion, got [{}, {}, {}, {}]", q.x, q.y, q.z, q.w),
        ));
    }
    Ok(crate::math::normalize_quat(v).expect("valid"))
}

fn pose(field: &str, p: &Option<proto::Pose>) -> Result<(Vec3, Quat), Invalid> {
    let p = p.as_ref().ok_or_else(|| Invalid::new(field, "is required"))?;
    Ok((vec3(&format!("{field}.position"), &p.position)?, quat(&format!("{field}.orientation"), &p.orientation)?))
}

/// A side as the wire names it.
pub fn proto_side(s: Side) -> proto::Side {
    match s {
        Side::Right => proto::Side::Right,
        Side::Left => proto::Side::Left,
    }
}

fn side(field: &str, s: i32) -> Result<Side, Invalid> {
    match proto::Side::try_from(s) {
        Ok(proto::Side::Right) => Ok(Side::Right),
        Ok(proto::Side::Left) => Ok(Side::Left),
        _ => Err(Invalid::new(field, format!("must be SIDE_RIGHT or SIDE_LEFT, got {s}"))),
    }
}

/// A procedural envmap preset by its spec, built once and shared: the most recent
/// [`PRESET_CACHE`] specs within [`PRESET_CACHE_BYTES`] (a session, a frame and a job naming the same spec share one map;
/// a flood of distinct specs evicts the oldest).
pub fn preset(spec: &str) -> Result<std::sync::Arc<Envmap>, crate::envmap::EnvmapError> {
    type Cache = (std::collections::HashMap<String, std::sync::Arc<Envmap>>, std::collections::VecDeque<String>, usize);
    static CACHE: std::sync::OnceLock<std::sync::Mutex<Cache>> = std::sync::OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(e) = cache.lock().expect("lock").0.get(spec) {
        metrics::counter!("relit_cache_lookups_total", "cache" => "preset", "result" => "hit").increment(1);
        return Ok(e.clone());
    }
    metrics::counter!("relit_cache_lookups_total", "cache" => "preset", "result" => "miss").increment(1);
    let e = std::sync::Arc::new(crate::envmap::procedural::from_name(spec)?);
    let mut g = cache.lock().expect("lock");
    if g.0.insert(spec.to_string(), e.clone()).is_none() {
        g.1.push_back(spec.to_string());
        g.2 += map_bytes(&e);
        while g.1.len() > PRESET_CACHE || (g.2 > PRESET_CACHE_BYTES && g.1.len() > 1) {
            let Some(old) = g.1.pop_front() else { break };
            if let Some(m) = g.0.remove(&old) {
                g.2 -= map_bytes(&m);
            }
        }
    }
    Ok(e)
}

/// Presets kept by [`preset`]: at most this many, and this many bytes of texels.
pub const PRESET_CACHE: usize = 16;
pub const PRESET_CACHE_BYTES: usize = 256 << 20;

/// Uploaded envmaps by SHA-256: the most recent `CAPACITY`, and at most `max_bytes` of texels
/// (oldest evicted first; a session that resolved a map keeps its own reference).
pub struct Uploads {
    inner: std::sync::Mutex<UploadMap>,
    max_bytes: usize,
}

#[derive(Default)]
struct UploadMap {
    maps: std::collections::HashMap<String, (std::sync::Arc<Envmap>, crate::envmap::LoadReport)>,
    order: std::collections::VecDeque<String>,
    bytes: usize,
}

fn map_bytes(e: &Envmap) -> usize {
    e.data.len() * std::mem::size_of::<[f32; 3]>()
}

impl Default for Uploads {
    fn default() -> Self {
        Uploads::new(256 << 20)
    }
}

impl Uploads {
    pub const CAPACITY: usize = 64;

    pub fn new(max_bytes: usize) -> Uploads {
        Uploads { inner: Default::default(), max_bytes }
    }

    /// Keep `env` under `sha256`, evicting the oldest until both bounds hold (a map larger
    /// than the whole byte bound is kept alone).
    pub fn insert(&self, sha256: String, env: Envmap, report: crate::envmap::LoadReport) {
        let mut g = self.inner.lock().expect("lock");
        let n = map_bytes(&env);
        if g.maps.insert(sha256.clone(), (std::sync::Arc::new(env), report)).is_some() {
            return;
        }
        g.order.push_back(sha256);
        g.bytes += n;
        while g.order.len() > Self::CAPACITY || (g.bytes > self.max_bytes && g.order.len() > 1) {
            let Some(old) = g.order.pop_front() else { break };
            if let Some((e, _)) = g.maps.remove(&old) {
                g.bytes -= map_bytes(&e);
            }
        }
    }

    pub fn get(&self, sha256: &str) -> Option<std::sync::Arc<Envmap>> {
        self.get_with_report(sha256).map(|(e, _)| e)
    }

    /// The kept map and what its decode repaired.
    pub fn get_with_report(&self, sha256: &str) -> Option<(std::sync::Arc<Envmap>, crate::envmap::LoadReport)> {
        self.inner.lock().expect("lock").maps.get(sha256).cloned()
    }

    /// Maps kept and the bytes their texels hold.
    pub fn usage(&self) -> (usize, usize) {
        let g = self.inner.lock().expect("lock");
        (g.order.len(), g.bytes)
    }
}

fn envmap(field: &str, e: &proto::Envmap, uploads: &Uploads) -> Result<ValidEnv, Invalid> {
    let yaw_deg = finite(&format!("{field}.yaw_deg"), e.yaw_deg)?;
    if yaw_deg.abs() > 3600.0 {
        return Err(Invalid::new(format!("{field}.yaw_deg"), format!("must be within ±3600, got {yaw_deg}")));
    }
    match &e.source {
        None => Ok(ValidEnv::Preset { spec: "sky".into(), yaw_deg }),
        Some(proto::envmap::Source::Preset(s)) => {
            if s.len() > 256 {
                return Err(Invalid::new(
                    format!("{field}.preset"),
                    format!("must be at most 256 bytes, got {}", s.len()),
                ));
            }
            // Built no larger than uploads are kept: the light grids, the teacher and the
            // viewer read nothing finer, and a wider one costs a client one string.
            let most = crate::envmap::DecodeLimits::UPLOAD_KEPT_WIDTH;
            if let Some(w) = crate::envmap::procedural::width(s).filter(|&w| w > most) {
                return Err(Invalid::new(
                    format!("{field}.preset"),
                    format!("`res` must be at most {most} on the wire (the width uploads are kept at), got {w}"),
                ));
            }
            let v = ValidEnv::Preset { spec: s.clone(), yaw_deg };
            v.resolve().map_err(|e| Invalid::new(format!("{field}.preset"), e.msg))?;
            Ok(v)
        }
        Some(proto::envmap::Source::UploadedSha256(h)) => match uploads.get(h) {
            Some(env) => Ok(ValidEnv::Uploaded { sha256: h.clone(), env, yaw_deg }),
            None => Err(Invalid::new(
                format!("{field}.uploaded_sha256"),
                format!("{h:?} was not uploaded (or was evicted); send it with UploadEnvmap"),
            )),
        },
        Some(proto::envmap::Source::Grid(g)) => {
            if !(2..=64).contains(&g.rows) || g.cols != 2 * g.rows {
                return Err(Invalid::new(
                    format!("{field}.grid"),
                    format!("rows must be in 2..=64 and cols = 2 × rows, got {}×{}", g.rows, g.cols),
                ));
            }
            let n = (g.rows * g.cols * 3) as usize;
            if g.rgb.len() != n {
                return Err(Invalid::new(
                    format!("{field}.grid.rgb"),
                    format!("must hold rows × cols × 3 = {n} values, got {}", g.rgb.len()),
                ));
            }
            let max = crate::envmap::MAX_RADIANCE;
            if let Some((i, v)) = g.rgb.iter().enumerate().find(|(_, v)| !v.is_finite() || **v < 0.0 || **v > max) {
                return Err(Invalid::new(
                    format!("{field}.grid.rgb[{i}]"),
                    format!("must hold radiance in 0..={max:e}, got {v:e}"),
                ));
            }
            let data = g.rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
            Ok(ValidEnv::Grid { env: Envmap { width: g.cols as usize, height: g.rows as usize, data }, yaw_deg })
        }
    }
}

/// The knobs and the name of the preset they are ("custom" when overridden): the wire's
/// empty and zero fields keep the preset's value.
fn knobs(k: &Option<proto::Knobs>) -> Result<(Knobs, String), Invalid> {
    let Some(k) = k else { return Ok((Knobs::default(), "default".into())) };
    let set = |s: &str| (!s.is_empty()).then(|| s.to_string());
    KnobOverrides {
        preset: set(&k.preset),
        visibility: set(&k.visibility),
        vis_every: (k.vis_every != 0).then_some(k.vis_every),
        spec_sub: (k.spec_sub != 0).then_some(k.spec_sub as usize),
        step: (k.step != 0.0).then_some(k.step),
        vis_tolerance_mm: (k.vis_tolerance_mm != 0.0).then_some(k.vis_tolerance_mm),
        sharp: k.sharp.map(|n| n as usize),
    }
    .resolve()
    .map_err(|e| match e {
        RenderError::Knob { field, bound, value } => {
            Invalid::new(format!("knobs.{field}"), format!("must be {bound}, got {value}"))
        }
        e => Invalid::new("knobs", e.to_string()),
    })
}

/// Validate `open` against the loaded subjects; an unknown subject is NOT_FOUND.
pub fn open(
    o: &proto::OpenSession,
    subjects: &[std::sync::Arc<Subject>],
    uploads: &Uploads,
) -> Result<ValidOpen, Status> {
    let name = if o.subject.is_empty() { "default".to_string() } else { o.subject.clone() };
    let Some(subject) = subjects.iter().find(|s| s.name == name) else {
        return Err(Refusal::NotFound.status(format!("`subject` {name:?} is not loaded (see ListSubjects)")));
    };
    let tier = if o.tier.is_empty() {
        Tier::Lite
    } else {
        Tier::parse(&o.tier).map_err(|e| Refusal::InvalidArgument.status(e.to_string()))?
    };
    if o.hands.is_empty() || o.hands.len() > 2 {
        return Err(Invalid::new("hands", format!("must name 1 or 2 hands, got {}", o.hands.len())).into());
    }
    let mut sides = Vec::new();
    for (i, s) in o.hands.iter().enumerate() {
        let s = side(&format!("hands[{i}]"), *s)?;
        if sides.contains(&s) {
            return Err(Invalid::new(format!("hands[{i}]"), format!("names the {} hand twice", s.name())).into());
        }
        if subject.hand(s).is_none() {
            return Err(Refusal::NotFound.status(format!("`hands[{i}]`: subject {name:?} has no {} hand", s.name())));
        }
        sides.push(s);
    }
    if o.views.is_empty() || o.views.len() > 2 {
        return Err(Invalid::new("views", format!("must hold 1 or 2 views, got {}", o.views.len())).into());
    }
    let mut views = Vec::new();
    for (i, v) in o.views.iter().enumerate() {
        for (f, x) in [("width", v.width), ("height", v.height)] {
            if !(MIN_SIZE..=MAX_SIZE).contains(&x) {
                return Err(Invalid::new(
                    format!("views[{i}].{f}"),
                    format!("must be in {MIN_SIZE}..={MAX_SIZE}, got {x}"),
                )
                .into());
            }
        }
        let fov = v.fov.as_ref().ok_or_else(|| Invalid::new(format!("views[{i}].fov"), "is required"))?;
        let fov = Fov { left: fov.angle_left, right: fov.angle_right, up: fov.angle_up, down: fov.angle_down };
        let p = pose(&format!("views[{i}].pose"), &v.pose)?;
        views.push(ValidView::new(&format!("views[{i}]"), fov, v.width, v.height, p)?);
    }
    let encoding = proto::Encoding::try_from(o.encoding)
        .map_err(|_| Invalid::new("encoding", format!("unknown value {}", o.encoding)))?;
    let env = match &o.envmap {
        Some(e) => envmap("envmap", e, uploads)?,
        None => ValidEnv::Preset { spec: "sky".into(), yaw_deg: 0.0 },
    };
    let exposure = finite("exposure", o.exposure)?;
    if exposure.abs() > 20.0 {
        return Err(Invalid::new("exposure", format!("must be within ±20 stops, got {exposure}")).into());
    }
    let (kn, preset) = knobs(&o.knobs)?;
    let model = crate::nn::registry::Choice::parse(&o.model).map_err(|e| Invalid::new("model", e.to_string()))?;
    let fps = finite("fps", o.fps)?;
    if !(0.0..=MAX_FPS).contains(&fps) {
        return Err(Invalid::new("fps", format!("must be in 0..={MAX_FPS} Hz (0: {DEFAULT_FPS}), got {fps}")).into());
    }
    let fps = if fps == 0.0 { DEFAULT_FPS } else { fps as f64 };
    let delivery = proto::Delivery::try_from(o.delivery)
        .map_err(|_| Invalid::new("delivery", format!("unknown value {}", o.delivery)))?;
    let texture = delivery == proto::Delivery::Texture;
    if texture && o.depth {
        return Err(Invalid::new("depth", "must be false with DELIVERY_TEXTURE (textures have no depth)").into());
    }
    Ok(ValidOpen {
        subject: subject.clone(),
        sides,
        tier,
        knobs: kn,
        preset,
        sharp_set: o.knobs.as_ref().is_some_and(|k| k.sharp.is_some()),
        views,
        encoding,
        depth: o.depth,
        envmap: env,
        exposure,
        stereo_shared: o.knobs.as_ref().is_some_and(|k| k.stereo_shared),
        model,
        fps,
        texture,
    })
}

#[cfg(feature = "render")]
/// The colour model a validated open asks for, from the registry: FAILED_PRECONDITION for
/// `student` where no trained student applies, INTERNAL for weights that fail to load.
pub fn colour_model(
    open: &ValidOpen,
    prepared: &crate::frame::Prepared,
) -> Result<Option<std::sync::Arc<crate::nn::infer::FastStudentModel>>, Status> {
    use crate::nn::registry::{ModelError, Registry};
    Registry::global().colour(prepared, &open.model).map_err(|e| match e {
        ModelError::Unknown { .. } => Invalid::new("model", e.to_string()).into(),
        ModelError::NoStudent { .. } => Refusal::from(&e).status(format!("`model`: {e}")),
        ModelError::Load { .. } => {
            // The weights' path is the server's business: logged, not told.
            tracing::error!("{e}");
            Refusal::from(&e).status("the colour model's weights could not be loaded (see the server log)")
        }
    })
}

/// Validate a frame against its session: every hand named at open exactly once, 26 joints.
pub fn frame(
    f: &proto::Frame,
    open: &ValidOpen,
    subject: &Subject,
    uploads: &Uploads,
) -> Result<(ValidFrame, Vec<String>), Invalid> {
    if f.hands.len() != open.sides.len() {
        return Err(Invalid::new(
            "frame.hands",
            format!("must hold {} hand poses (as opened), got {}", open.sides.len(), f.hands.len()),
        ));
    }
    let mut hands = Vec::new();
    let mut untracked = Vec::new();
    let mut clamped = Vec::new();
    for (i, h) in f.hands.iter().enumerate() {
        let field = format!("frame.hands[{i}]");
        let s = side(&format!("{field}.side"), h.side)?;
        if !open.sides.contains(&s) || hands.iter().any(|x: &SceneHand| x.side == s) || untracked.contains(&s) {
            return Err(Invalid::new(
                format!("{field}.side"),
                format!("the {} hand was not opened or appears twice", s.name()),
            ));
        }
        if h.untracked {
            untracked.push(s);
            continue;
        }
        let sk = &subject.hand(s).expect("validated at open").skeleton;
        let mut p = match (h.local.len(), h.openxr.len()) {
            (JOINT_COUNT, 0) => {
                let mut p = Pose::rest();
                for (j, q) in h.local.iter().enumerate() {
                    p.local[j] = quat(&format!("{field}.local[{j}]"), &Some(*q))?;
                }
                let (t, r) = pose(&format!("{field}.root"), &h.root)?;
                p.root = Root { rotation: r, translation: t };
                p
            }
            (0, JOINT_COUNT) => {
                let mut joints = Vec::with_capacity(JOINT_COUNT);
                for (j, x) in h.openxr.iter().enumerate() {
                    let (t, r) = pose(&format!("{field}.openxr[{j}]"), &Some(*x))?;
                    joints.push(XrJointPose { position: t, orientation: r, radius: 0.0 });
                }
                Pose::from_openxr(&joints, sk).map_err(|e| Invalid::new(format!("{field}.openxr"), e.to_string()))?
            }
            (l, x) => {
                return Err(Invalid::new(
                    field,
                    format!("must carry exactly 26 `local` rotations or 26 `openxr` poses, got {l} and {x}"),
                ));
            }
        };
        for c in p.clamp_to_limits(sk) {
            clamped.push(format!("{} {c}", s.name()));
        }
        hands.push(SceneHand { side: s, pose: p });
    }
    let views = if f.view_poses.is_empty() {
        None
    } else {
        if f.view_poses.len() != open.views.len() {
            return Err(Invalid::new(
                "frame.view_poses",
                format!("must hold {} poses (as opened) or none, got {}", open.views.len(), f.view_poses.len()),
            ));
        }
        Some(
            f.view_poses
                .iter()
                .enumerate()
                .zip(&open.views)
                .map(|((i, p), v)| {
                    let field = format!("frame.view_poses[{i}]");
                    ValidView::new(&field, v.fov, v.width, v.height, pose(&field, &Some(*p))?)
                })
                .collect::<Result<_, _>>()?,
        )
    };
    let envmap = f.envmap.as_ref().map(|e| envmap("frame.envmap", e, uploads)).transpose()?;
    Ok((ValidFrame { seq: f.seq, client_time_us: f.client_time_us, hands, untracked, views, envmap }, clamped))
}

/// Which renderer a job runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobModel {
    Teacher,
    Reference,
}

impl JobModel {
    pub fn name(self) -> &'static str {
        match self {
            JobModel::Teacher => "teacher",
            JobModel::Reference => "reference",
        }
    }
}

/// A teacher-render job's request, validated as `SubmitJob` takes it: its open (one view),
/// its frame and the renderer it asks for.
#[derive(Clone, Debug)]
pub struct ValidJob {
    pub open: ValidOpen,
    pub frame: ValidFrame,
    pub model: JobModel,
}

/// Validate a `SubmitJob` request: the open and frame as a session's (preset or grid
/// envmaps only: jobs outlive the upload store), one view, and the model's own fields only.
pub fn job(req: &proto::SubmitJobRequest, subjects: &[std::sync::Arc<Subject>]) -> Result<ValidJob, Status> {
    let o = req.open.as_ref().ok_or_else(|| Refusal::InvalidArgument.status("`open` is required"))?;
    let fr = req.frame.as_ref().ok_or_else(|| Refusal::InvalidArgument.status("`frame` is required"))?;
    if req.spp > 4096 {
        return Err(Refusal::InvalidArgument.status(format!("`spp` must be in 1..=4096, got {}", req.spp)));
    }
    if let Some(b) = req.bounces.filter(|b| *b > 8) {
        return Err(Refusal::InvalidArgument.status(format!("`bounces` must be in 0..=8, got {b}")));
    }
    // Jobs outlive the in-memory upload store (they resume after restarts), so they take
    // preset or grid envmaps only.
    let none = Uploads::default();
    let v = open(o, subjects, &none)?;
    let subject = v.subject.clone();
    let (f, _) = frame(fr, &v, &subject, &none)?;
    let teacher_ok = crate::nn::shipped::applies_to(&subject, v.tier);
    let model = match req.model.as_str() {
        "" if teacher_ok => JobModel::Teacher,
        "" | "reference" => JobModel::Reference,
        "teacher" if teacher_ok => JobModel::Teacher,
        "teacher" => {
            return Err(Refusal::InvalidArgument.status(format!(
                "`model` \"teacher\" has weights for the default subject at the lite tier only, not {:?} at {}; use \"reference\"",
                v.subject.name,
                v.tier.name()
            )))
        }
        m => return Err(Refusal::InvalidArgument.status(format!("`model` must be \"teacher\" or \"reference\", got {m:?}"))),
    };
    // Fields the chosen model would ignore are refused, not dropped silently.
    if model == JobModel::Teacher && (req.spp != 0 || req.bounces.is_some()) {
        return Err(Refusal::InvalidArgument.status(
            "`spp` and `bounces` apply to model \"reference\" (the path tracer); a teacher job takes `share`",
        ));
    }
    if model == JobModel::Reference && req.share != 0.0 {
        return Err(
            Refusal::InvalidArgument.status("`share` applies to model \"teacher\"; a reference job takes `spp`")
        );
    }
    if v.views.len() != 1 {
        return Err(Refusal::InvalidArgument.status(format!(
            "`open.views` must hold exactly 1 view for a job (it renders one image), got {}",
            v.views.len()
        )));
    }
    if !(req.share == 0.0 || (req.share > 0.0 && req.share <= 1.0)) {
        return Err(Refusal::InvalidArgument.status(format!("`share` must be in (0, 1] (0: 1), got {}", req.share)));
    }
    Ok(ValidJob { open: v, frame: f, model })
}

#[cfg(test)]
#[cfg(feature = "render")]
mod frame_error_tests {
    use super::*;
    use crate::frame::RenderError;
    use tonic::Code;

    #[test]
    fn device_failures_are_internal_and_bad_input_invalid_argument() {
        let lost = crate::gpu::GpuError::Map(wgpu::BufferAsyncError);
        let dev: Status = FrameError::from(RenderError::Device(lost.into())).into();
        assert_eq!(dev.code(), Code::Internal);
        assert!(dev.message().contains("mapping a GPU readback failed"), "{}", dev.message());
        let gpu: FrameError = crate::gpu::GpuError::Map(wgpu::BufferAsyncError).into();
        assert_eq!(gpu.kind(), "device");
        // The device's error is kept as itself, its kind and source chain intact.
        let FrameError::Device(d) = &gpu else { panic!("{gpu:?}") };
        assert_eq!(d.kind, "readback");
        let source = std::error::Error::source(&gpu).and_then(|e| e.source()).expect("the GpuError");
        assert!(source.downcast_ref::<crate::gpu::GpuError>().is_some(), "{source}");
        assert_eq!(Status::from(gpu).code(), Code::Internal);
        // A frame error the GPU backend reports for the client's input stays INVALID_ARGUMENT.
        let hand: FrameError = crate::gpu::GpuError::Frame(RenderError::MissingHand("left")).into();
        assert_eq!(hand.kind(), "invalid_argument");
        let s = Status::from(hand);
        assert_eq!(s.code(), Code::InvalidArgument);
        assert!(s.message().contains("left"), "{}", s.message());
        let knob: Status =
            FrameError::from(RenderError::Knob { field: "step", bound: "in 0.05..=4 voxels", value: "9".into() })
                .into();
        assert!(knob.message().contains("`knobs.step` must be in 0.05..=4 voxels, got 9"), "{}", knob.message());
        // A knob the device frame refuses is the CPU's knob error, not a device failure.
        let bad = crate::frame::Knobs { step: 9.0, ..Default::default() }.validate().unwrap_err();
        let on_gpu = Status::from(FrameError::from(crate::gpu::GpuError::from(bad)));
        assert_eq!(on_gpu.code(), Code::InvalidArgument, "{}", on_gpu.message());
        assert!(on_gpu.message().contains("`knobs.step`"), "{}", on_gpu.message());
    }

    /// The wire's `sharp`: unset keeps the preset's (none), a value sets it, 0 included, and
    /// one past the bound is refused by field, bound and value.
    #[test]
    fn the_wires_sharp_knob_is_optional_and_bounded() {
        let wire = |sharp: Option<u32>| knobs(&Some(proto::Knobs { sharp, ..Default::default() }));
        assert_eq!(wire(None).unwrap().0.sharp, 0);
        let (k, name) = wire(Some(4)).unwrap();
        assert_eq!((k.sharp, name.as_str()), (4, "custom"));
        assert_eq!(wire(Some(0)).unwrap(), (Knobs::default(), "default".into()));
        let e = wire(Some(17)).unwrap_err();
        let s = Status::from(e);
        assert_eq!(s.code(), Code::InvalidArgument);
        assert!(
            s.message().contains("knobs.sharp") && s.message().contains("0..=16") && s.message().contains("17"),
            "{}",
            s.message()
        );
    }
}

#[cfg(test)]
mod view_tests {
    use super::*;

    /// A frame's view poses arrive as resolved views: the open's field of view and size at
    /// the new pose, its camera there; a pose that resolves to no camera is refused by field.
    #[test]
    fn a_frames_view_poses_resolve_to_cameras_at_those_poses() {
        let subject = std::sync::Arc::new(Subject::default_subject());
        let uploads = Uploads::default();
        let o = super::super::client::default_open(32);
        let v = open(&o, std::slice::from_ref(&subject), &uploads).unwrap();
        let mut f = super::super::client::moving_frame(&subject, 0);
        let mut moved = o.views[0].pose.unwrap();
        let at = moved.position.as_mut().unwrap();
        at.x += 0.25;
        f.view_poses = vec![moved];
        let (vf, _) = frame(&f, &v, &subject, &uploads).unwrap();
        let views = vf.views.expect("the frame moves its view");
        assert_eq!((views[0].width, views[0].height), (v.views[0].width, v.views[0].height));
        let (was, now) = (v.views[0].camera().position(), views[0].camera().position());
        assert!(((now - was).x - 0.25).abs() < 1e-5 && (now - was).y.abs() < 1e-6, "{was} -> {now}");
        // Without view poses the open's views stand.
        f.view_poses.clear();
        assert!(frame(&f, &v, &subject, &uploads).unwrap().0.views.is_none());
        // A pose that is not one is refused, naming the frame's field.
        let mut bad = moved;
        bad.orientation = Some(proto::Quat { x: 0.0, y: 0.0, z: 0.0, w: 0.0 });
        f.view_poses = vec![bad];
        let e = frame(&f, &v, &subject, &uploads).unwrap_err();
        assert!(e.field.starts_with("frame.view_poses[0]"), "{e}");
    }
    /// A colour model trained on features with sharp lights is fed them, unless the open set
    /// `knobs.sharp` (0 included); physics colour takes the open's value or none.
    #[test]
    fn a_session_feeds_its_student_the_sharp_lights_it_was_trained_on() {
        struct Trained(usize);
        impl crate::frame::ColourModel for Trained {
            fn name(&self) -> &'static str {
                "student"
            }
            fn colour(&self, _: &[crate::frame::ColourIn], _: &mut [Vec<[f32; 3]>]) {}
            fn sharp(&self) -> usize {
                self.0
            }
        }
        let subject = std::sync::Arc::new(Subject::default_subject());
        let uploads = Uploads::default();
        let mut o = super::super::client::default_open(32);
        let unset = open(&o, std::slice::from_ref(&subject), &uploads).unwrap();
        assert!(!unset.sharp_set);
        let mut v = unset.clone();
        v.for_model(Some(&Trained(4)));
        assert_eq!((v.knobs.sharp, v.preset.as_str()), (4, unset.preset.as_str()));
        v.for_model(None);
        assert_eq!(v.knobs.sharp, 0, "physics colour has no trained value");
        for set in [0, 2] {
            o.knobs.get_or_insert_with(Default::default).sharp = Some(set);
            let mut v = open(&o, std::slice::from_ref(&subject), &uploads).unwrap();
            assert!(v.sharp_set);
            v.for_model(Some(&Trained(4)));
            assert_eq!(v.knobs.sharp, set as usize, "the open's own value stands");
        }
    }
}

#[cfg(test)]
mod envmap_tests {
    use super::*;

    /// A preset is built once per spec and shared; the cache keeps its bounds.
    #[test]
    fn presets_are_built_once_and_bounded() {
        let a = preset("sky:res=64,elev=33").unwrap();
        let b = preset("sky:res=64,elev=33").unwrap();
        assert!(std::sync::Arc::ptr_eq(&a, &b), "one map per spec");
        for k in 0..PRESET_CACHE + 4 {
            preset(&format!("random:seed={k},res=16")).unwrap();
        }
        let c = preset("sky:res=64,elev=33").unwrap();
        assert!(!std::sync::Arc::ptr_eq(&a, &c), "evicted after PRESET_CACHE newer specs");
        assert_eq!(*a, *c, "and rebuilt the same");
        assert!(preset("sky:res=7").is_err());
    }

    /// A grid holds the envmap bound every other spelling holds: 1e-30 to 1e9 pass as
    /// given, 1e20 and 3e38 are refused naming the field, the bound and the value.
    #[test]
    fn grids_hold_the_envmap_radiance_bound() {
        let uploads = Uploads::default();
        for k in [1e-30f32, 1e-4, 1.0, 1e5, 1e9, 1e20, 3e38] {
            let e = proto::Envmap {
                source: Some(proto::envmap::Source::Grid(proto::EnvGrid { rows: 2, cols: 4, rgb: vec![k; 24] })),
                yaw_deg: 0.0,
            };
            match envmap("open.envmap", &e, &uploads) {
                Ok(ValidEnv::Grid { env, .. }) => {
                    assert!(k <= crate::envmap::MAX_RADIANCE, "{k:e} accepted");
                    assert!(env.data.iter().flatten().all(|v| *v == k));
                    env.check_radiance("grid").unwrap();
                }
                Ok(_) => unreachable!(),
                Err(i) => {
                    assert!(k > crate::envmap::MAX_RADIANCE, "{k:e} refused: {i:?}");
                    let s = Status::from(i);
                    assert!(s.message().contains("open.envmap.grid.rgb[0]"), "{}", s.message());
                    assert!(
                        s.message().contains("0..=1e9") && s.message().contains(&format!("{k:e}")),
                        "{}",
                        s.message()
                    );
                }
            }
        }
    }
}
