//! The capture format (documented in `docs/capture-format.md`): a directory with a versioned
//! manifest `capture.json` and, per (frame, camera), a linear float EXR (RGB radiance +
//! A coverage) and an 8-bit PNG mask. The reader validates everything it is given and refuses
//! a broken capture naming the field or file; images are written atomically, so a file under
//! its final name is always complete.

use super::rig::{RigCamera, RigLight};
use super::sequence::Split;
use crate::envmap::sets::EnvEntry;
use crate::frame::SceneHand;
use crate::math::{quat_is_valid, Side};
use crate::mvp::march::Image;
use crate::subject::pose::{Pose, Root};
use crate::subject::skeleton::JOINT_COUNT;
use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "relit-capture";
pub const VERSION: u32 = 1;
pub const MANIFEST: &str = "capture.json";

#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("capture.json: `{field}`: {msg}")]
    Manifest { field: String, msg: String },
    #[error("{path}: {msg}")]
    Image { path: PathBuf, msg: String },
    #[error("{path} is missing (capture incomplete: {done} of {total} images)")]
    Missing { path: PathBuf, done: usize, total: usize },
    #[error("{dir} already holds a different capture (capture.json differs); choose a new directory")]
    Mismatch { dir: PathBuf },
}

impl CaptureError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            CaptureError::Io { .. } => "io",
            CaptureError::Manifest { .. } => "manifest",
            CaptureError::Image { .. } => "image",
            CaptureError::Missing { .. } => "missing",
            CaptureError::Mismatch { .. } => "mismatch",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Light-stage frames: groups of point lights and fully-lit frames.
    Olat,
    /// Ground truth under environment maps (evaluation).
    Envgt,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubjectRef {
    pub name: String,
    pub sha256: String,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderParams {
    pub spp: u32,
    pub bounces: u32,
    pub seed: u64,
    /// Lights sampled per shading point in fully-lit frames (all lights are far too many).
    pub light_samples: u32,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandPose {
    pub side: Side,
    pub root_rotation: [f32; 4],
    pub root_translation: [f32; 3],
    /// Local joint rotations, OpenXR order, quaternions [x, y, z, w].
    pub joints: Vec<[f32; 4]>,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Lit {
    /// One group of neighbouring lights (indices into `lights`).
    Group { group: u32, lights: Vec<u32> },
    /// Every light of the dome at once, each at `scale` times its calibrated intensity (a
    /// stage dims its LEDs for these tracking frames; we keep the total near one group's).
    Full { scale: f32 },
    /// The environment map `envmaps[envmap]`.
    Env { envmap: u32 },
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameEntry {
    pub index: usize,
    pub segment: usize,
    pub split: Split,
    pub hands: Vec<HandPose>,
    pub lit: Lit,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub version: u32,
    pub kind: Kind,
    pub subject: SubjectRef,
    pub render: RenderParams,
    pub lights: Vec<RigLight>,
    pub groups: Vec<Vec<u32>>,
    pub cameras: Vec<RigCamera>,
    pub envmaps: Vec<EnvEntry>,
    pub frames: Vec<FrameEntry>,
}

pub fn image_name(frame: usize, camera: usize) -> String {
    format!("images/{frame:05}_{camera:02}.exr")
}
pub fn mask_name(frame: usize, camera: usize) -> String {
    format!("masks/{frame:05}_{camera:02}.png")
}

impl HandPose {
    pub fn from_scene(h: &SceneHand) -> HandPose {
        HandPose {
            side: h.side,
            root_rotation: h.pose.root.rotation.to_array(),
            root_translation: h.pose.root.translation.to_array(),
            joints: h.pose.local.iter().map(|q| q.to_array()).collect(),
        }
    }
    pub fn to_scene(&self) -> SceneHand {
        let mut pose = Pose::rest();
        for (j, q) in self.joints.iter().enumerate() {
            pose.local[j] = Quat::from_array(*q).normalize();
        }
        pose.root = Root {
            rotation: Quat::from_array(self.root_rotation).normalize(),
            translation: Vec3::from_array(self.root_translation),
        };
        SceneHand { side: self.side, pose }
    }
}

impl Manifest {
    /// Check every field; the first problem is returned with its path in the manifest.
    pub fn validate(&self) -> Result<(), CaptureError> {
        let bad = |field: String, msg: String| Err(CaptureError::Manifest { field, msg });
        if self.format != FORMAT {
            return bad("format".into(), format!("must be {FORMAT:?}, got {:?}", self.format));
        }
        if self.version != VERSION {
            return bad("version".into(), format!("must be {VERSION}, got {}", self.version));
        }
        if self.render.spp == 0 || self.render.light_samples == 0 {
            return bad("render".into(), "spp and light_samples must be ≥ 1".into());
        }
        if self.cameras.is_empty() {
            return bad("cameras".into(), "must hold at least one camera".into());
        }
        for (i, c) in self.cameras.iter().enumerate() {
            if let Err(e) = c.camera() {
                return bad(format!("cameras[{i}]"), e.to_string());
            }
        }
        for (i, l) in self.lights.iter().enumerate() {
            if l.position.iter().chain(&l.intensity).any(|x| !x.is_finite()) || l.intensity.iter().any(|x| *x < 0.0) {
                return bad(format!("lights[{i}]"), "position and intensity must be finite, intensity ≥ 0".into());
            }
        }
        for (g, grp) in self.groups.iter().enumerate() {
            if let Some(&k) = grp.iter().find(|&&k| k as usize >= self.lights.len()) {
                return bad(format!("groups[{g}]"), format!("light {k} out of range ({} lights)", self.lights.len()));
            }
        }
        if self.frames.is_empty() {
            return bad("frames".into(), "must hold at least one frame".into());
        }
        for (i, f) in self.frames.iter().enumerate() {
            if f.index != i {
                return bad(format!("frames[{i}].index"), format!("must be {i}, got {}", f.index));
            }
            if f.hands.is_empty() || f.hands.len() > 2 {
                return bad(format!("frames[{i}].hands"), format!("must hold 1 or 2 hands, got {}", f.hands.len()));
            }
            for (h, hp) in f.hands.iter().enumerate() {
                if hp.joints.len() != JOINT_COUNT {
                    return bad(
                        format!("frames[{i}].hands[{h}].joints"),
                        format!("must hold {JOINT_COUNT} rotations, got {}", hp.joints.len()),
                    );
                }
                let quats = hp.joints.iter().chain(std::iter::once(&hp.root_rotation));
                if quats.map(|q| Quat::from_array(*q)).any(|q| !quat_is_valid(q))
                    || !Vec3::from_array(hp.root_translation).is_finite()
                {
                    return bad(
                        format!("frames[{i}].hands[{h}]"),
                        "rotations must be finite non-zero quaternions and the translation finite".into(),
                    );
                }
            }
            match &f.lit {
                Lit::Group { group, lights } => {
                    match self.groups.get(*group as usize) {
                        None => {
                            return bad(
                                format!("frames[{i}].lit.group"),
                                format!("{group} out of range ({} groups)", self.groups.len()),
                            )
                        }
                        Some(g) if g != lights => {
                            return bad(format!("frames[{i}].lit.lights"), format!("must equal groups[{group}]"))
                        }
                        _ => {}
                    }
                    if self.kind != Kind::Olat {
                        return bad(format!("frames[{i}].lit"), "light groups belong to olat captures".into());
                    }
                }
                Lit::Full { .. } if self.kind != Kind::Olat => {
                    return bad(format!("frames[{i}].lit"), "fully-lit frames belong to olat captures".into())
                }
                Lit::Full { scale } if !(scale.is_finite() && *scale > 0.0) => {
                    return bad(format!("frames[{i}].lit.scale"), format!("must be finite and > 0, got {scale}"));
                }
                Lit::Env { envmap } if *envmap as usize >= self.envmaps.len() => {
                    return bad(
                        format!("frames[{i}].lit.envmap"),
                        format!("{envmap} out of range ({} envmaps)", self.envmaps.len()),
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }

    pub fn images(&self) -> usize {
        self.frames.len() * self.cameras.len()
    }
}

/// A capture opened for reading.
pub struct Capture {
    pub dir: PathBuf,
    pub manifest: Manifest,
}

impl Capture {
    pub fn open(dir: &Path) -> Result<Capture, CaptureError> {
        let p = dir.join(MANIFEST);
        let bytes = std::fs::read(&p).map_err(|source| CaptureError::Io { path: p.clone(), source })?;
        let manifest: Manifest = serde_json::from_slice(&bytes)
            .map_err(|e| CaptureError::Manifest { field: "(parse)".into(), msg: e.to_string() })?;
        manifest.validate()?;
        Ok(Capture { dir: dir.to_path_buf(), manifest })
    }

    /// Whether the image and mask of (frame, camera) are present.
    pub fn has(&self, frame: usize, camera: usize) -> bool {
        self.dir.join(image_name(frame, camera)).is_file() && self.dir.join(mask_name(frame, camera)).is_file()
    }

    pub fn done(&self) -> usize {
        (0..self.manifest.frames.len())
            .map(|f| (0..self.manifest.cameras.len()).filter(|&c| self.has(f, c)).count())
            .sum()
    }

    /// Refuse an incomplete capture, naming the first missing file.
    pub fn check_complete(&self) -> Result<(), CaptureError> {
        let total = self.manifest.images();
        for f in 0..self.manifest.frames.len() {
            for c in 0..self.manifest.cameras.len() {
                for name in [image_name(f, c), mask_name(f, c)] {
                    let path = self.dir.join(&name);
                    if !path.is_file() {
                        return Err(CaptureError::Missing { path, done: self.done(), total });
                    }
                }
            }
        }
        Ok(())
    }

    /// Read the image of (frame, camera): premultiplied RGBA, checked against the camera size.
    pub fn read_image(&self, frame: usize, camera: usize) -> Result<Image, CaptureError> {
        let path = self.dir.join(image_name(frame, camera));
        let cam = &self.manifest.cameras[camera];
        let err = |msg: String| CaptureError::Image { path: path.clone(), msg };
        let bytes = std::fs::read(&path).map_err(|source| CaptureError::Io { path: path.clone(), source })?;
        let (width, height) = crate::encode::exr_size(&bytes).map_err(|e| err(e.to_string()))?;
        if (width, height) != (cam.width as usize, cam.height as usize) {
            return Err(err(format!("is {width}×{height}, camera {} is {}×{}", cam.name, cam.width, cam.height)));
        }
        let (w, rgba) = crate::encode::decode_exr_rgba(&bytes).map_err(|e| err(e.to_string()))?;
        if rgba.iter().flatten().any(|x| !x.is_finite()) {
            return Err(err("holds non-finite values".into()));
        }
        let h = rgba.len() / w;
        Ok(crate::mvp::march::Image { width: w, height: h, rgba, depth: vec![0.0; w * h] })
    }

    /// The hands of a frame, as posed scene hands.
    pub fn frame_hands(&self, frame: usize) -> Vec<SceneHand> {
        self.manifest.frames[frame].hands.iter().map(HandPose::to_scene).collect()
    }
}
