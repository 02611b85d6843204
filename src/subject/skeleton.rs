//! The OpenXR XR_EXT_hand_tracking skeleton (26 joints) with per-DOF joint limits.
//!
//! Subject space (right hand, rest pose): wrist at the origin, fingers along -Z, back of the
//! hand +Y, thumb on -X, metres. Each joint frame follows OpenXR: +Z points from the finger
//! tip back towards the wrist along the bone, +Y out of the back of the finger (the nail side),
//! +X = Y × Z. The left hand is the mirror image in X with frames re-made right-handed.

use crate::math::Side;
use glam::{Mat3, Quat, Vec3};

pub const JOINT_COUNT: usize = 26;

/// OpenXR joint order (XrHandJointEXT). Names are snake case without prefix.
pub const JOINT_NAMES: [&str; JOINT_COUNT] = [
    "palm",
    "wrist",
    "thumb_metacarpal",
    "thumb_proximal",
    "thumb_distal",
    "thumb_tip",
    "index_metacarpal",
    "index_proximal",
    "index_intermediate",
    "index_distal",
    "index_tip",
    "middle_metacarpal",
    "middle_proximal",
    "middle_intermediate",
    "middle_distal",
    "middle_tip",
    "ring_metacarpal",
    "ring_proximal",
    "ring_intermediate",
    "ring_distal",
    "ring_tip",
    "little_metacarpal",
    "little_proximal",
    "little_intermediate",
    "little_distal",
    "little_tip",
];

pub const PALM: usize = 0;
pub const WRIST: usize = 1;
pub const THUMB: usize = 2;
/// First joint (metacarpal) of index, middle, ring, little.
pub const FINGERS: [usize; 4] = [6, 11, 16, 21];

/// Parent of each joint (the wrist is the root).
pub const PARENTS: [Option<usize>; JOINT_COUNT] = {
    let mut p = [None; JOINT_COUNT];
    p[PALM] = Some(WRIST);
    p[THUMB] = Some(WRIST);
    p[THUMB + 1] = Some(THUMB);
    p[THUMB + 2] = Some(THUMB + 1);
    p[THUMB + 3] = Some(THUMB + 2);
    let mut f = 0;
    while f < 4 {
        let b = 6 + 5 * f;
        p[b] = Some(WRIST);
        p[b + 1] = Some(b);
        p[b + 2] = Some(b + 1);
        p[b + 3] = Some(b + 2);
        p[b + 4] = Some(b + 3);
        f += 1;
    }
    p
};

/// Index of a joint by name. Accepts OpenXR (`XR_HAND_JOINT_INDEX_PROXIMAL_EXT`), WebXR
/// (`index-finger-phalanx-proximal`) and our snake case, with optional side prefixes.
pub fn joint_by_name(name: &str) -> Option<usize> {
    let mut n = name.trim().to_ascii_lowercase().replace(['-', ' ', '.'], "_");
    for pre in ["xr_hand_joint_", "hand_", "left_", "right_", "l_", "r_", "mixamorig:"] {
        if let Some(s) = n.strip_prefix(pre) {
            n = s.to_string();
        }
    }
    if let Some(s) = n.strip_suffix("_ext") {
        n = s.to_string();
    }
    for suf in ["_left", "_right", "_l", "_r"] {
        if let Some(s) = n.strip_suffix(suf) {
            n = s.to_string();
        }
    }
    let n = n.replace("pinky", "little").replace("_finger", "").replace("phalanx_", "");
    JOINT_NAMES.iter().position(|&j| j == n)
}

/// Anatomical range of one joint, degrees. `flex` > 0 curls towards the palm; `abd` > 0 moves
/// towards the thumb (radial); `twist` > 0 rotates about the bone, thumb-side up.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLimits {
    pub flex: [f32; 2],
    pub abd: [f32; 2],
    pub twist: [f32; 2],
}

impl JointLimits {
    pub const FIXED: JointLimits = JointLimits { flex: [0.0, 0.0], abd: [0.0, 0.0], twist: [0.0, 0.0] };
    pub fn is_fixed(&self) -> bool {
        *self == Self::FIXED
    }
}

/// Adult joint limits (degrees), from standard goniometry tables, rounded.
pub fn default_limits() -> [JointLimits; JOINT_COUNT] {
    let l = |f: [f32; 2], a: [f32; 2], t: [f32; 2]| JointLimits { flex: f, abd: a, twist: t };
    let mut lim = [JointLimits::FIXED; JOINT_COUNT];
    lim[WRIST] = l([-70.0, 80.0], [-30.0, 20.0], [0.0, 0.0]);
    lim[THUMB] = l([-15.0, 45.0], [-10.0, 50.0], [-20.0, 35.0]);
    lim[THUMB + 1] = l([-10.0, 60.0], [-10.0, 10.0], [-5.0, 5.0]);
    lim[THUMB + 2] = l([-20.0, 80.0], [-3.0, 3.0], [-3.0, 3.0]);
    let cup = [5.0, 5.0, 10.0, 20.0];
    for (f, &b) in FINGERS.iter().enumerate() {
        lim[b] = l([-5.0, cup[f]], [-3.0, 3.0], [-2.0, 2.0]);
        lim[b + 1] = l([-25.0, 90.0], [-20.0, 20.0], [-5.0, 5.0]);
        lim[b + 2] = l([-5.0, 110.0], [-2.0, 2.0], [-2.0, 2.0]);
        lim[b + 3] = l([-10.0, 80.0], [-2.0, 2.0], [-2.0, 2.0]);
    }
    lim
}

/// A hand skeleton in its rest pose, in subject space.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Skeleton {
    pub side: Side,
    /// Rest position of each joint in subject space.
    pub rest_position: Vec<Vec3>,
    /// Rest orientation of each joint frame in subject space (OpenXR axes).
    pub rest_rotation: Vec<Quat>,
    /// OpenXR joint radius (metres), used for display and the default geometry.
    pub radius: Vec<f32>,
    pub limits: Vec<JointLimits>,
}

impl Skeleton {
    /// Rest transform of joint j relative to its parent: (rotation, translation in parent frame).
    pub fn rest_local(&self, j: usize) -> (Quat, Vec3) {
        match PARENTS[j] {
            None => (self.rest_rotation[j], self.rest_position[j]),
            Some(p) => {
                let inv = self.rest_rotation[p].inverse();
                ((inv * self.rest_rotation[j]).normalize(), inv * (self.rest_position[j] - self.rest_position[p]))
            }
        }
    }

    /// Hand length: wrist to middle finger tip (metres).
    pub fn length(&self) -> f32 {
        self.rest_position[WRIST].distance(self.rest_position[FINGERS[1] + 4])
    }

    /// The default adult right-hand skeleton (~19 cm wrist to middle tip); the left is mirrored.
    pub fn default_hand(side: Side) -> Skeleton {
        let mut pos = [Vec3::ZERO; JOINT_COUNT];
        let mut radius = [0.0f32; JOINT_COUNT];
        pos[WRIST] = Vec3::ZERO;
        radius[WRIST] = 0.028;
        // Thumb: carpometacarpal joint inside the thenar eminence, then three bones.
        let tdirs = [
            Vec3::new(-0.55, -0.16, -0.82).normalize(),
            Vec3::new(-0.42, -0.10, -0.90).normalize(),
            Vec3::new(-0.32, -0.06, -0.95).normalize(),
        ];
        let tlen = [0.043, 0.032, 0.027];
        pos[THUMB] = Vec3::new(-0.017, -0.009, -0.020);
        for k in 0..3 {
            pos[THUMB + k + 1] = pos[THUMB + k] + tdirs[k] * tlen[k];
        }
        let tr = [0.0150, 0.0115, 0.0102, 0.0090];
        radius[THUMB..THUMB + 4].copy_from_slice(&tr);
        // Fingers: metacarpal base, MCP knuckle, phalanx lengths, radii at MCP/PIP/DIP/tip.
        let base = [
            Vec3::new(-0.010, 0.002, -0.012),
            Vec3::new(0.000, 0.002, -0.012),
            Vec3::new(0.010, 0.002, -0.012),
            Vec3::new(0.018, 0.000, -0.014),
        ];
        let mcp = [
            Vec3::new(-0.024, 0.000, -0.088),
            Vec3::new(-0.004, 0.001, -0.092),
            Vec3::new(0.015, 0.000, -0.088),
            Vec3::new(0.032, -0.003, -0.078),
        ];
        let lens = [[0.044, 0.026, 0.022], [0.048, 0.030, 0.023], [0.045, 0.028, 0.022], [0.034, 0.021, 0.020]];
        let radii = [
            [0.0100, 0.0090, 0.0080, 0.0072],
            [0.0102, 0.0092, 0.0082, 0.0074],
            [0.0096, 0.0086, 0.0077, 0.0069],
            [0.0085, 0.0076, 0.0069, 0.0062],
        ];
        for f in 0..4 {
            let b = FINGERS[f];
            pos[b] = base[f];
            pos[b + 1] = mcp[f];
            let meta = (mcp[f] - base[f]).normalize();
            let dir = (Vec3::NEG_Z + meta).with_y(0.0).normalize();
            for k in 0..3 {
                pos[b + 2 + k] = pos[b + 1 + k] + dir * lens[f][k];
            }
            radius[b] = radii[f][0] * 1.1;
            radius[b + 1..b + 5].copy_from_slice(&radii[f]);
        }
        pos[PALM] = (pos[FINGERS[1]] + pos[FINGERS[1] + 1]) * 0.5;
        radius[PALM] = 0.03;

        let rot = rest_frames(&pos, Side::Right);
        let mut sk = Skeleton {
            side: Side::Right,
            rest_position: pos.to_vec(),
            rest_rotation: rot.to_vec(),
            radius: radius.to_vec(),
            limits: default_limits().to_vec(),
        };
        if side == Side::Left {
            sk = sk.mirrored();
        }
        sk
    }

    /// The mirror image in X (right ↔ left), with joint frames kept right-handed.
    pub fn mirrored(&self) -> Skeleton {
        let m = Vec3::new(-1.0, 1.0, 1.0);
        let rest_rotation = self
            .rest_rotation
            .iter()
            .map(|q| {
                let r = Mat3::from_quat(*q);
                frame_quat(r.z_axis * m, r.y_axis * m)
            })
            .collect();
        Skeleton {
            side: match self.side {
                Side::Right => Side::Left,
                Side::Left => Side::Right,
            },
            rest_position: self.rest_position.iter().map(|p| *p * m).collect(),
            rest_rotation,
            radius: self.radius.clone(),
            limits: self.limits.clone(),
        }
    }
}

/// Joint frames from joint positions: +Z back along the bone towards the wrist, +Y dorsal
/// (for the thumb, the thumbnail's side).
pub fn rest_frames(pos: &[Vec3; JOINT_COUNT], side: Side) -> [Quat; JOINT_COUNT] {
    let mut rot = [Quat::IDENTITY; JOINT_COUNT];
    for j in 0..JOINT_COUNT {
        let child = (0..JOINT_COUNT).find(|&c| PARENTS[c] == Some(j) && c != PALM);
        let bone = match (j, child) {
            (WRIST, _) | (PALM, _) => (pos[FINGERS[1] + 1] - pos[WRIST]).normalize(),
            (_, Some(c)) => (pos[c] - pos[j]).normalize(),
            (_, None) => (pos[j] - pos[PARENTS[j].unwrap()]).normalize(),
        };
        let dorsal_hint = if (THUMB..THUMB + 4).contains(&j) {
            Vec3::new(-0.75 * side.sign(), 0.66, 0.0).normalize()
        } else {
            Vec3::Y
        };
        rot[j] = frame_quat(-bone, dorsal_hint);
    }
    rot
}

/// Rotation whose +Z is `z` and whose +Y is `y_hint` made orthogonal to it.
pub fn frame_quat(z: Vec3, y_hint: Vec3) -> Quat {
    let z = z.normalize();
    let y = (y_hint - z * z.dot(y_hint)).normalize();
    let x = y.cross(z);
    Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_map_from_openxr_and_webxr() {
        assert_eq!(joint_by_name("XR_HAND_JOINT_INDEX_PROXIMAL_EXT"), Some(7));
        assert_eq!(joint_by_name("index-finger-phalanx-proximal"), Some(7));
        assert_eq!(joint_by_name("pinky-finger-tip"), Some(25));
        assert_eq!(joint_by_name("thumb-phalanx-distal"), Some(4));
        assert_eq!(joint_by_name("left_wrist"), Some(1));
        assert_eq!(joint_by_name("elbow"), None);
    }

    #[test]
    fn adult_proportions_and_frames() {
        let s = Skeleton::default_hand(Side::Right);
        let len = s.length();
        assert!((0.18..0.20).contains(&len), "hand length {len}");
        for j in 0..JOINT_COUNT {
            let r = Mat3::from_quat(s.rest_rotation[j]);
            assert!((r.determinant() - 1.0).abs() < 1e-4);
        }
        // Index proximal bone runs along -Z of its frame.
        let b = (s.rest_position[8] - s.rest_position[7]).normalize();
        assert!((Mat3::from_quat(s.rest_rotation[7]).z_axis + b).length() < 1e-4);
        let l = s.mirrored();
        assert_eq!(l.side, Side::Left);
        assert!((l.rest_position[5].x + s.rest_position[5].x).abs() < 1e-7);
        assert!((Mat3::from_quat(l.rest_rotation[9]).determinant() - 1.0).abs() < 1e-4);
    }
}
