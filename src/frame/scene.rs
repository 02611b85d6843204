//! Default scene arrangement: where hands stand in the world and where presets put the camera.

use crate::camera::{Camera, CameraError};
use crate::frame::SceneHand;
use crate::math::Side;
use crate::subject::pose::{upright_palm_forward, Pose, Root};
use crate::subject::Subject;
use glam::{Quat, Vec3};

/// Which hands a scene shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hands {
    Right,
    Left,
    Both,
}

impl Hands {
    pub fn parse(s: &str) -> Result<Hands, crate::error::InvalidValue> {
        match s {
            "right" => Ok(Hands::Right),
            "left" => Ok(Hands::Left),
            "both" => Ok(Hands::Both),
            _ => Err(crate::error::InvalidValue::new("hands", "right, left or both", s)),
        }
    }
    pub fn sides(self) -> Vec<Side> {
        match self {
            Hands::Right => vec![Side::Right],
            Hands::Left => vec![Side::Left],
            Hands::Both => vec![Side::Right, Side::Left],
        }
    }
}

/// World-space bounds of a posed hand's coarse mesh.
pub fn posed_bounds(subject: &Subject, h: &SceneHand) -> (Vec3, Vec3) {
    let hand = subject.hand(h.side).expect("hand exists");
    let m = h.pose.skinning_matrices(&hand.skeleton);
    let mut posed = crate::subject::mesh::Posed::default();
    crate::subject::mesh::skin(&hand.coarse, &m, &mut posed);
    posed.positions.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| {
        (lo.min((*p).into()), hi.max((*p).into()))
    })
}

/// Hands held up in front of a viewer on +Z, palms towards it, side by side when both, the
/// whole group centred at the origin. `yaw_deg` turns the group about +Y.
pub fn arrange(subject: &Subject, hands: &[(Side, Pose)], yaw_deg: f32) -> Vec<SceneHand> {
    let mut out: Vec<SceneHand> = hands
        .iter()
        .map(|(side, pose)| {
            let mut p = pose.clone();
            p.root = Root { rotation: upright_palm_forward(), translation: Vec3::ZERO };
            SceneHand { side: *side, pose: p }
        })
        .collect();
    // Centre each hand, then spread them apart along X (right hand on the viewer's left).
    let mut widths = Vec::new();
    for h in &mut out {
        let (lo, hi) = posed_bounds(subject, h);
        h.pose.root.translation = -(lo + hi) * 0.5;
        widths.push(hi.x - lo.x);
    }
    if out.len() == 2 {
        let gap = 0.01;
        let dx = 0.5 * (widths[0] + widths[1]) * 0.5 + gap;
        for h in &mut out {
            h.pose.root.translation.x += if h.side == Side::Right { -dx } else { dx };
        }
    }
    let yaw = Quat::from_rotation_y(yaw_deg.to_radians());
    for h in &mut out {
        h.pose.root.rotation = yaw * h.pose.root.rotation;
        h.pose.root.translation = yaw * h.pose.root.translation;
    }
    out
}

pub const CAMERA_PRESETS: [&str; 5] = ["front", "back", "side", "top", "three-quarter"];

/// A camera preset framing the scene's bounds with a 30° vertical field of view.
pub fn camera_preset(
    name: &str,
    subject: &Subject,
    scene: &[SceneHand],
    width: u32,
    height: u32,
) -> Result<Camera, CameraError> {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for h in scene {
        let (a, b) = posed_bounds(subject, h);
        lo = lo.min(a);
        hi = hi.max(b);
    }
    if scene.is_empty() {
        (lo, hi) = (Vec3::splat(-0.1), Vec3::splat(0.1));
    }
    let centre = (lo + hi) * 0.5;
    let radius = (hi - lo).length() * 0.5;
    let vfov: f32 = 30.0;
    let aspect = (width as f32 / height as f32).min(1.0);
    let dist = radius * 1.1 / ((vfov.to_radians() * 0.5).tan() * aspect);
    let (dir, up) = match name {
        "front" => (Vec3::Z, Vec3::Y),
        "back" => (Vec3::NEG_Z, Vec3::Y),
        "side" => (Vec3::X, Vec3::Y),
        "top" => (Vec3::Y, Vec3::NEG_Z),
        "three-quarter" => (Vec3::new(0.45, 0.3, 0.84).normalize(), Vec3::Y),
        _ => {
            return Err(CameraError::Bound {
                field: "camera",
                bound: "one of front, back, side, top, three-quarter",
                value: name.to_string(),
            });
        }
    };
    Camera::look_at(centre + dir * dist, centre, up, vfov, width, height)
}
