//! The demo client's messages: an `open` for the default right hand and the frames of a hand
//! that waves from relaxed to fist (`relit client`, the tests, the fuzz corpora and the
//! `relit-client` crate's recording are built from them).

use super::proto;
use crate::frame::scene::{arrange, camera_preset};
use crate::math::Side;
use crate::subject::pose::Pose;
use crate::subject::Subject;
use glam::{Quat, Vec3};

fn v3(v: Vec3) -> proto::Vec3 {
    proto::Vec3 { x: v.x, y: v.y, z: v.z }
}
fn q4(q: Quat) -> proto::Quat {
    proto::Quat { x: q.x, y: q.y, z: q.z, w: q.w }
}

/// An `open` message for the default right hand seen by one view of `size`².
pub fn default_open(size: u32) -> proto::OpenSession {
    let s = Subject::default_subject();
    let scene = arrange(&s, &[(Side::Right, Pose::preset("relaxed", Side::Right).expect("preset"))], 0.0);
    let cam = camera_preset("front", &s, &scene, size, size).expect("camera");
    let (_, rot, pos) = cam.world_from_cam.to_scale_rotation_translation();
    let tx = (size as f32 * 0.5) / cam.fx;
    proto::OpenSession {
        subject: String::new(),
        hands: vec![proto::Side::Right as i32],
        tier: "lite".into(),
        knobs: None,
        views: vec![proto::View {
            pose: Some(proto::Pose { position: Some(v3(pos)), orientation: Some(q4(rot)) }),
            fov: Some(proto::Fov {
                angle_left: -tx.atan(),
                angle_right: tx.atan(),
                angle_up: tx.atan(),
                angle_down: -tx.atan(),
            }),
            width: size,
            height: size,
        }],
        encoding: proto::Encoding::Png as i32,
        depth: false,
        envmap: None,
        exposure: 0.0,
        model: String::new(),
        fps: 0.0,
        delivery: proto::Delivery::Frames as i32,
    }
}

/// Frame `k` of a hand moving from relaxed to fist and back (period 60 frames).
pub fn moving_frame(subject: &Subject, k: u64) -> proto::Frame {
    let t = 0.5 - 0.5 * (k as f32 / 60.0 * std::f32::consts::TAU).cos();
    let p = Pose::preset("relaxed", Side::Right)
        .expect("preset")
        .lerp(&Pose::preset("fist", Side::Right).expect("preset"), t);
    let scene = arrange(subject, &[(Side::Right, p)], 10.0 * t);
    let h = &scene[0];
    proto::Frame {
        seq: k,
        client_time_us: 0,
        hands: vec![proto::HandPose {
            side: proto::Side::Right as i32,
            root: Some(proto::Pose {
                position: Some(v3(h.pose.root.translation)),
                orientation: Some(q4(h.pose.root.rotation)),
            }),
            local: h.pose.local.iter().map(|q| q4(*q)).collect(),
            openxr: Vec::new(),
            untracked: false,
        }],
        view_poses: Vec::new(),
        envmap: None,
    }
}

/// The client crate's demo hand (`relit_client::demo`): the front view at 256² and one
/// period of [`moving_frame`] for the default subject. `tests/client_demo.rs` checks the
/// crate's copy against this (and rewrites it with `RELIT_UPDATE_DEMO=1`).
pub fn demo_recording() -> (proto::OpenSession, Vec<proto::Frame>) {
    let s = Subject::default_subject();
    (default_open(256), (0..relit_client::demo::PERIOD).map(|k| moving_frame(&s, k)).collect())
}
