//! Hand pose: local joint rotations + a root transform; presets, a seeded sampler, limits,
//! OpenXR joint-pose conversion and forward kinematics.
//!
//! `local[j]` is the rotation of joint j relative to its rest frame. In anatomical terms it is
//! `Rx(−flex) · Ry(side·abd) · Rz(side·twist)` (glam `EulerRot::XYZ`: flexion outermost, so
//! it may exceed 90° while abduction and twist stay small), so the same preset flexes both
//! hands the same way and a left pose is the mirror image of the right one.

use super::skeleton::{Skeleton, FINGERS, JOINT_COUNT, JOINT_NAMES, PARENTS, THUMB, WRIST};
use crate::math::{quat_is_valid, Rng, Side};
use glam::{Affine3A, EulerRot, Quat, Vec3};
use std::collections::BTreeMap;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PoseError {
    #[error("`{field}` must be a finite, non-zero quaternion, got {value:?}")]
    InvalidRotation { field: String, value: [f32; 4] },
    #[error("`{field}` must be finite, got {value:?}")]
    NonFinite { field: String, value: Vec<f32> },
    #[error("`{field}`: unknown joint name {name:?} (expected one of the 26 OpenXR joints)")]
    UnknownJoint { field: String, name: String },
    #[error("unknown pose preset {0:?} (expected one of open, relaxed, fist, point, pinch, thumbs_up)")]
    UnknownPreset(String),
    #[error("`openxr` must hold exactly {expected} joint poses, got {got}")]
    WrongJointCount { expected: usize, got: usize },
    #[error("pose file: {0}")]
    Parse(String),
}

impl PoseError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            PoseError::InvalidRotation { .. } => "invalid_rotation",
            PoseError::NonFinite { .. } => "non_finite",
            PoseError::UnknownJoint { .. } => "unknown_joint",
            PoseError::UnknownPreset { .. } => "unknown_preset",
            PoseError::WrongJointCount { .. } => "wrong_joint_count",
            PoseError::Parse { .. } => "parse",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    pub rotation: Quat,
    pub translation: Vec3,
}

impl Root {
    pub const IDENTITY: Root = Root { rotation: Quat::IDENTITY, translation: Vec3::ZERO };
    pub fn affine(&self) -> Affine3A {
        Affine3A::from_rotation_translation(self.rotation, self.translation)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub root: Root,
    pub local: [Quat; JOINT_COUNT],
}

/// One joint's anatomical angles in degrees (see module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Angles {
    #[serde(default)]
    pub flex: f32,
    #[serde(default)]
    pub abd: f32,
    #[serde(default)]
    pub twist: f32,
}

impl Angles {
    pub fn new(flex: f32, abd: f32, twist: f32) -> Self {
        Angles { flex, abd, twist }
    }
    pub fn to_quat(self, side: Side) -> Quat {
        let s = side.sign();
        Quat::from_euler(
            EulerRot::XYZ,
            (-self.flex).to_radians(),
            (s * self.abd).to_radians(),
            (s * self.twist).to_radians(),
        )
    }
    pub fn from_quat(q: Quat, side: Side) -> Self {
        let s = side.sign();
        let (x, y, z) = q.to_euler(EulerRot::XYZ);
        Angles { flex: -x.to_degrees(), abd: s * y.to_degrees(), twist: s * z.to_degrees() }
    }
}

pub const PRESETS: [&str; 6] = ["open", "relaxed", "fist", "point", "pinch", "thumbs_up"];

/// A joint whose rotation went past its limit and was clamped.
#[derive(Clone, Debug, PartialEq)]
pub struct Clamped {
    pub joint: &'static str,
    pub dof: &'static str,
    pub value: f32,
    pub bound: f32,
}

impl std::fmt::Display for Clamped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{} = {:.1}° clamped to {:.1}°", self.joint, self.dof, self.value, self.bound)
    }
}

impl Pose {
    pub fn rest() -> Pose {
        Pose { root: Root::IDENTITY, local: [Quat::IDENTITY; JOINT_COUNT] }
    }

    /// Build from anatomical angles per joint.
    pub fn from_angles(side: Side, angles: &[Angles; JOINT_COUNT]) -> Pose {
        let mut p = Pose::rest();
        for j in 0..JOINT_COUNT {
            p.local[j] = angles[j].to_quat(side);
        }
        p
    }

    pub fn angles(&self, side: Side) -> [Angles; JOINT_COUNT] {
        std::array::from_fn(|j| Angles::from_quat(self.local[j], side))
    }

    /// A named preset (`open`, `relaxed`, `fist`, `point`, `pinch`, `thumbs_up`).
    pub fn preset(name: &str, side: Side) -> Result<Pose, PoseError> {
        let a = preset_angles(name).ok_or_else(|| PoseError::UnknownPreset(name.to_string()))?;
        Ok(Pose::from_angles(side, &a))
    }

    /// A plausible random pose within limits: per-finger curl with coupled joints, spread and
    /// wrist motion, all drawn from a seeded generator.
    pub fn sample(rng: &mut Rng, skeleton: &Skeleton) -> Pose {
        let mut a = [Angles::default(); JOINT_COUNT];
        a[WRIST] = Angles::new(rng.range(-35.0, 45.0), rng.range(-15.0, 10.0), 0.0);
        let spread = rng.range(-0.3, 1.0);
        let base_curl = rng.f32();
        for (f, &b) in FINGERS.iter().enumerate() {
            let c = (base_curl + rng.range(-0.35, 0.35)).clamp(0.0, 1.0);
            a[b] = Angles::new(c * [2.0, 3.0, 8.0, 15.0][f], 0.0, 0.0);
            a[b + 1] = Angles::new(
                c * 85.0 + rng.range(-10.0, 5.0),
                spread * [10.0, 1.0, -8.0, -16.0][f] + rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            );
            a[b + 2] = Angles::new(c * 100.0 + rng.range(-5.0, 5.0), 0.0, 0.0);
            a[b + 3] = Angles::new(c * 65.0 + rng.range(-5.0, 8.0), 0.0, 0.0);
        }
        let t = rng.f32();
        a[THUMB] = Angles::new(t * 40.0, rng.range(0.0, 45.0), t * 30.0);
        a[THUMB + 1] = Angles::new(rng.range(0.0, 50.0), 0.0, 0.0);
        a[THUMB + 2] = Angles::new(rng.range(-10.0, 60.0), 0.0, 0.0);
        let mut p = Pose::from_angles(skeleton.side, &a);
        p.clamp_to_limits(skeleton);
        p
    }

    /// Normalise rotations; reject NaN, infinite or zero quaternions with the joint named.
    pub fn validate(&mut self) -> Result<(), PoseError> {
        for j in 0..JOINT_COUNT {
            let q = self.local[j];
            if !quat_is_valid(q) {
                return Err(PoseError::InvalidRotation {
                    field: format!("joints.{}.rotation", JOINT_NAMES[j]),
                    value: q.to_array(),
                });
            }
            self.local[j] = crate::math::normalize_quat(q).expect("valid");
        }
        if !quat_is_valid(self.root.rotation) {
            return Err(PoseError::InvalidRotation {
                field: "root.rotation".into(),
                value: self.root.rotation.to_array(),
            });
        }
        self.root.rotation = crate::math::normalize_quat(self.root.rotation).expect("valid");
        if !self.root.translation.is_finite() {
            return Err(PoseError::NonFinite {
                field: "root.translation".into(),
                value: self.root.translation.to_array().to_vec(),
            });
        }
        Ok(())
    }

    /// Clamp each joint's anatomical angles to the skeleton's limits; returns what was clamped.
    pub fn clamp_to_limits(&mut self, skeleton: &Skeleton) -> Vec<Clamped> {
        let mut out = Vec::new();
        for j in 0..JOINT_COUNT {
            let lim = skeleton.limits[j];
            let a = Angles::from_quat(self.local[j], skeleton.side);
            let mut c = a;
            for (dof, v, r) in
                [("flex", &mut c.flex, lim.flex), ("abd", &mut c.abd, lim.abd), ("twist", &mut c.twist, lim.twist)]
            {
                // 0.01° of slack so that a pose at its limit survives the Euler round trip.
                let bound = v.clamp(r[0], r[1]);
                if (*v - bound).abs() > 1e-2 {
                    out.push(Clamped { joint: JOINT_NAMES[j], dof, value: *v, bound });
                }
                *v = bound;
            }
            if c != a {
                self.local[j] = c.to_quat(skeleton.side);
            }
        }
        out
    }

    /// Forward kinematics: world transform of every joint frame.
    pub fn joint_transforms(&self, skeleton: &Skeleton) -> [Affine3A; JOINT_COUNT] {
        let mut g = [Affine3A::IDENTITY; JOINT_COUNT];
        // PARENTS is ordered so that a parent precedes its children except the palm (0),
        // whose parent is the wrist (1): compute the wrist first.
        let order = std::iter::once(WRIST).chain((0..JOINT_COUNT).filter(|&j| j != WRIST));
        for j in order {
            let (rq, rt) = skeleton.rest_local(j);
            let local = Affine3A::from_rotation_translation(rq * self.local[j], rt);
            g[j] = match PARENTS[j] {
                None => self.root.affine() * local,
                Some(p) => g[p] * local,
            };
        }
        g
    }

    /// Skinning matrices G_j · G_j,rest⁻¹.
    pub fn skinning_matrices(&self, skeleton: &Skeleton) -> [Affine3A; JOINT_COUNT] {
        let g = self.joint_transforms(skeleton);
        std::array::from_fn(|j| {
            let rest = Affine3A::from_rotation_translation(skeleton.rest_rotation[j], skeleton.rest_position[j]);
            g[j] * rest.inverse()
        })
    }

    /// The 26 OpenXR joint poses (world position and orientation) for this pose.
    pub fn to_openxr(&self, skeleton: &Skeleton) -> [XrJointPose; JOINT_COUNT] {
        let g = self.joint_transforms(skeleton);
        std::array::from_fn(|j| {
            let (_, r, t) = g[j].to_scale_rotation_translation();
            XrJointPose { position: t, orientation: r.normalize(), radius: skeleton.radius[j] }
        })
    }

    /// Recover a pose from 26 OpenXR joint poses. Only orientations and the wrist position
    /// are used (bone lengths are the subject's own). The wrist's own local rotation is folded
    /// into the root.
    pub fn from_openxr(xr: &[XrJointPose], skeleton: &Skeleton) -> Result<Pose, PoseError> {
        if xr.len() != JOINT_COUNT {
            return Err(PoseError::WrongJointCount { expected: JOINT_COUNT, got: xr.len() });
        }
        for (j, x) in xr.iter().enumerate() {
            if !quat_is_valid(x.orientation) {
                return Err(PoseError::InvalidRotation {
                    field: format!("openxr[{j}].orientation ({})", JOINT_NAMES[j]),
                    value: x.orientation.to_array(),
                });
            }
            if !x.position.is_finite() {
                return Err(PoseError::NonFinite {
                    field: format!("openxr[{j}].position ({})", JOINT_NAMES[j]),
                    value: x.position.to_array().to_vec(),
                });
            }
        }
        let rot: Vec<Quat> = xr.iter().map(|x| crate::math::normalize_quat(x.orientation).expect("valid")).collect();
        let mut p = Pose::rest();
        let root_rot = (rot[WRIST] * skeleton.rest_rotation[WRIST].inverse()).normalize();
        p.root =
            Root { rotation: root_rot, translation: xr[WRIST].position - root_rot * skeleton.rest_position[WRIST] };
        for j in 0..JOINT_COUNT {
            if let Some(par) = PARENTS[j] {
                let (rq, _) = skeleton.rest_local(j);
                p.local[j] = (rq.inverse() * rot[par].inverse() * rot[j]).normalize();
            }
        }
        Ok(p)
    }

    /// Linear blend of two poses (slerp per joint), used for pose sequences.
    pub fn lerp(&self, other: &Pose, t: f32) -> Pose {
        Pose {
            root: Root {
                rotation: self.root.rotation.slerp(other.root.rotation, t),
                translation: self.root.translation.lerp(other.root.translation, t),
            },
            local: std::array::from_fn(|j| self.local[j].slerp(other.local[j], t)),
        }
    }

    /// Stable content hash of the pose (used as a cache key).
    pub fn hash64(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |f: f32| {
            for b in f.to_bits().to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        };
        for q in self.local.iter().chain([&self.root.rotation]) {
            q.to_array().into_iter().for_each(&mut eat);
        }
        self.root.translation.to_array().into_iter().for_each(eat);
        h
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct XrJointPose {
    pub position: Vec3,
    pub orientation: Quat,
    pub radius: f32,
}

fn preset_angles(name: &str) -> Option<[Angles; JOINT_COUNT]> {
    let mut a = [Angles::default(); JOINT_COUNT];
    let finger = |a: &mut [Angles; JOINT_COUNT], f: usize, mcp: f32, pip: f32, dip: f32, abd: f32| {
        let b = FINGERS[f];
        a[b + 1] = Angles::new(mcp, abd, 0.0);
        a[b + 2] = Angles::new(pip, 0.0, 0.0);
        a[b + 3] = Angles::new(dip, 0.0, 0.0);
    };
    let thumb = |a: &mut [Angles; JOINT_COUNT], cmc: Angles, mcp: f32, ip: f32| {
        a[THUMB] = cmc;
        a[THUMB + 1] = Angles::new(mcp, 0.0, 0.0);
        a[THUMB + 2] = Angles::new(ip, 0.0, 0.0);
    };
    let fist = |a: &mut [Angles; JOINT_COUNT], from: usize| {
        for f in from..4 {
            finger(a, f, 85.0, 100.0, 60.0, 0.0);
            a[FINGERS[f]] = Angles::new([2.0, 3.0, 8.0, 15.0][f], 0.0, 0.0);
        }
    };
    match name.replace('-', "_").as_str() {
        "open" => {
            for (f, abd) in [8.0, 0.0, -6.0, -14.0].into_iter().enumerate() {
                finger(&mut a, f, 0.0, 0.0, 0.0, abd);
            }
            thumb(&mut a, Angles::new(0.0, 30.0, 0.0), 0.0, 0.0);
        }
        "relaxed" => {
            for (f, k) in [0.8, 1.0, 1.15, 1.3].into_iter().enumerate() {
                finger(&mut a, f, 18.0 * k, 30.0 * k, 15.0 * k, [4.0, 0.0, -3.0, -7.0][f]);
            }
            thumb(&mut a, Angles::new(10.0, 22.0, 8.0), 15.0, 10.0);
        }
        "fist" => {
            fist(&mut a, 0);
            thumb(&mut a, Angles::new(38.0, 18.0, 25.0), 45.0, 35.0);
        }
        "point" => {
            fist(&mut a, 1);
            finger(&mut a, 0, 0.0, 0.0, 0.0, 3.0);
            thumb(&mut a, Angles::new(35.0, 15.0, 25.0), 40.0, 25.0);
        }
        "pinch" => {
            finger(&mut a, 0, 38.0, 48.0, 22.0, 2.0);
            for (f, k) in [1.0, 1.15, 1.3].into_iter().enumerate() {
                finger(&mut a, f + 1, 25.0 * k, 35.0 * k, 18.0 * k, [0.0, -4.0, -9.0][f]);
            }
            thumb(&mut a, Angles::new(30.0, 38.0, 28.0), 22.0, 15.0);
        }
        "thumbs_up" => {
            fist(&mut a, 0);
            thumb(&mut a, Angles::new(-10.0, 12.0, 0.0), 0.0, -5.0);
        }
        _ => return None,
    }
    Some(a)
}

/// The JSON pose file: an optional preset to start from, per-joint overrides (anatomical
/// degrees or a quaternion `[x, y, z, w]`), an optional root, or 26 OpenXR joint poses.
#[derive(Debug, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PoseFile {
    #[serde(default)]
    pub preset: Option<String>,
    #[serde(default)]
    pub root: Option<RootJson>,
    #[serde(default)]
    pub joints: BTreeMap<String, JointJson>,
    #[serde(default)]
    pub openxr: Option<Vec<XrJointJson>>,
}

#[derive(Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RootJson {
    #[serde(default = "quat_identity")]
    pub rotation: [f32; 4],
    #[serde(default)]
    pub translation: [f32; 3],
}

fn quat_identity() -> [f32; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

#[derive(Debug, serde::Deserialize, serde::Serialize)]
#[serde(untagged)]
pub enum JointJson {
    Rotation { rotation: [f32; 4] },
    Angles(Angles),
}

#[derive(Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct XrJointJson {
    pub position: [f32; 3],
    pub orientation: [f32; 4],
}

impl PoseFile {
    pub fn parse(text: &str) -> Result<PoseFile, PoseError> {
        serde_json::from_str(text).map_err(|e| PoseError::Parse(e.to_string()))
    }

    /// Resolve into a validated pose; the caller clamps to limits and reports.
    pub fn to_pose(&self, skeleton: &Skeleton) -> Result<Pose, PoseError> {
        let side = skeleton.side;
        if let Some(xr) = &self.openxr {
            let joints: Vec<XrJointPose> = xr
                .iter()
                .map(|j| XrJointPose {
                    position: Vec3::from_array(j.position),
                    orientation: Quat::from_array(j.orientation),
                    radius: 0.0,
                })
                .collect();
            return Pose::from_openxr(&joints, skeleton);
        }
        let mut p = match &self.preset {
            Some(n) => Pose::preset(n, side)?,
            None => Pose::rest(),
        };
        for (name, j) in &self.joints {
            let idx = super::skeleton::joint_by_name(name)
                .ok_or_else(|| PoseError::UnknownJoint { field: format!("joints.{name}"), name: name.clone() })?;
            p.local[idx] = match j {
                JointJson::Rotation { rotation } => Quat::from_array(*rotation),
                JointJson::Angles(a) => {
                    let v = [a.flex, a.abd, a.twist];
                    if v.iter().any(|x| !x.is_finite()) {
                        return Err(PoseError::NonFinite { field: format!("joints.{name}"), value: v.to_vec() });
                    }
                    a.to_quat(side)
                }
            };
        }
        if let Some(r) = &self.root {
            p.root = Root { rotation: Quat::from_array(r.rotation), translation: Vec3::from_array(r.translation) };
        }
        p.validate()?;
        Ok(p)
    }
}

/// Rotation taking subject space (fingers -Z, back of hand +Y) to a hand held up in front of
/// a viewer on +Z: fingers up (+Y), palm facing +Z.
pub fn upright_palm_forward() -> Quat {
    // Fingers -Z → +Y is a +90° turn about X; that leaves the back of the hand facing +Z, so
    // turn 180° about Y to show the palm. The same turn serves both hands (mirror images).
    Quat::from_rotation_y(std::f32::consts::PI) * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sk() -> Skeleton {
        Skeleton::default_hand(Side::Right)
    }

    #[test]
    fn presets_are_within_limits() {
        let s = sk();
        for name in PRESETS {
            for side in [Side::Right, Side::Left] {
                let sk = if side == Side::Right { s.clone() } else { s.mirrored() };
                let mut p = Pose::preset(name, side).unwrap();
                let c = p.clamp_to_limits(&sk);
                assert!(c.is_empty(), "{name}: {c:?}");
            }
        }
        assert!(matches!(Pose::preset("wave", Side::Right), Err(PoseError::UnknownPreset(_))));
    }

    #[test]
    fn beyond_limits_are_clamped_and_reported() {
        let s = sk();
        let mut a = [Angles::default(); JOINT_COUNT];
        a[8] = Angles::new(170.0, 0.0, 0.0);
        a[7] = Angles::new(90.0, 0.0, 0.0); // exactly at the limit: kept
        let mut p = Pose::from_angles(Side::Right, &a);
        let c = p.clamp_to_limits(&s);
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!(c[0].joint, "index_intermediate");
        assert_eq!(c[0].bound, 110.0);
        let got = Angles::from_quat(p.local[8], Side::Right);
        assert!((got.flex - 110.0).abs() < 0.01);
        let got = Angles::from_quat(p.local[7], Side::Right);
        assert!((got.flex - 90.0).abs() < 0.01);
    }

    #[test]
    fn nan_and_zero_quaternions_are_rejected() {
        let mut p = Pose::rest();
        p.local[9] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
        let e = p.validate().unwrap_err();
        assert!(e.to_string().contains("joints.index_distal.rotation"), "{e}");
        let mut p = Pose::rest();
        p.local[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        assert!(matches!(p.validate(), Err(PoseError::InvalidRotation { .. })));
        let mut p = Pose::rest();
        p.root.translation = Vec3::new(0.0, f32::INFINITY, 0.0);
        assert!(matches!(p.validate(), Err(PoseError::NonFinite { .. })));
    }

    #[test]
    fn openxr_round_trip() {
        for side in [Side::Right, Side::Left] {
            let s = Skeleton::default_hand(side);
            let mut rng = Rng::new(7);
            for _ in 0..20 {
                let mut p = Pose::sample(&mut rng, &s);
                p.root = Root {
                    rotation: Quat::from_euler(EulerRot::XYZ, 0.3, -1.2, 2.0),
                    translation: Vec3::new(0.1, 1.2, -0.4),
                };
                let xr = p.to_openxr(&s);
                let q = Pose::from_openxr(&xr, &s).unwrap();
                let xr2 = q.to_openxr(&s);
                for j in 0..JOINT_COUNT {
                    assert!(xr[j].position.distance(xr2[j].position) < 1e-5, "{side:?} joint {j}");
                    assert!(xr[j].orientation.angle_between(xr2[j].orientation) < 1e-3);
                }
            }
        }
        let e = Pose::from_openxr(&[], &sk()).unwrap_err();
        assert_eq!(e, PoseError::WrongJointCount { expected: 26, got: 0 });
    }

    #[test]
    fn left_pose_mirrors_right() {
        let r = Skeleton::default_hand(Side::Right);
        let l = Skeleton::default_hand(Side::Left);
        let pr = Pose::preset("pinch", Side::Right).unwrap().to_openxr(&r);
        let pl = Pose::preset("pinch", Side::Left).unwrap().to_openxr(&l);
        for j in 0..JOINT_COUNT {
            let m = pr[j].position * Vec3::new(-1.0, 1.0, 1.0);
            assert!(m.distance(pl[j].position) < 1e-5, "joint {j}");
        }
    }

    #[test]
    fn sampler_is_seeded_and_within_limits() {
        let s = sk();
        let a = Pose::sample(&mut Rng::new(3), &s);
        let b = Pose::sample(&mut Rng::new(3), &s);
        assert_eq!(a, b);
        let mut rng = Rng::new(11);
        for _ in 0..50 {
            let mut p = Pose::sample(&mut rng, &s);
            assert!(p.clamp_to_limits(&s).is_empty());
        }
    }

    #[test]
    fn pose_file_parses_and_rejects() {
        let s = sk();
        let f = PoseFile::parse(
            r#"{"preset":"relaxed","joints":{"index-finger-phalanx-proximal":{"flex":40},
               "XR_HAND_JOINT_RING_DISTAL_EXT":{"rotation":[0,0,0,1]}}}"#,
        )
        .unwrap();
        let p = f.to_pose(&s).unwrap();
        assert!((Angles::from_quat(p.local[7], Side::Right).flex - 40.0).abs() < 1e-3);
        let f = PoseFile::parse(r#"{"joints":{"elbow":{"flex":1}}}"#).unwrap();
        assert!(matches!(f.to_pose(&s), Err(PoseError::UnknownJoint { .. })));
        let f = PoseFile::parse(r#"{"joints":{"wrist":{"rotation":[0,0,0,0]}}}"#).unwrap();
        assert!(matches!(f.to_pose(&s), Err(PoseError::InvalidRotation { .. })));
        assert!(matches!(PoseFile::parse("{"), Err(PoseError::Parse(_))));
        assert!(matches!(PoseFile::parse(r#"{"bogus":1}"#), Err(PoseError::Parse(_))));
    }
}
