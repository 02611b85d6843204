//! `relit client`: opens a stream, sends a hand that waves from open to fist at a set rate,
//! and saves what comes back. Also the building block of the tests and the load test.

use super::proto::{self, relit_client::RelitClient};
use crate::math::Side;
use crate::scene::{arrange, camera_preset};
use crate::subject::pose::Pose;
use crate::subject::Subject;
use glam::{Quat, Vec3};
use std::time::{Duration, Instant};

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

pub async fn run(a: &crate::cli::ClientArgs) -> anyhow::Result<()> {
    let mut endpoint = tonic::transport::Channel::from_shared(a.server.clone())?;
    if let Some(ca) = &a.ca_cert {
        // TLS against a server certificate signed by (or equal to) this CA certificate.
        let pem = std::fs::read(ca).map_err(|e| anyhow::anyhow!("`ca-cert` {}: {e}", ca.display()))?;
        let mut tls =
            tonic::transport::ClientTlsConfig::new().ca_certificate(tonic::transport::Certificate::from_pem(pem));
        if let Some(d) = &a.tls_domain {
            tls = tls.domain_name(d.clone());
        }
        endpoint = endpoint.tls_config(tls)?;
    }
    let mut client = RelitClient::new(endpoint.connect().await?);
    let subject = Subject::default_subject();
    let (tx, rx) = tokio::sync::mpsc::channel(8);
    tx.send(proto::StreamRequest { msg: Some(proto::stream_request::Msg::Open(default_open(a.size))) }).await?;
    let frames = a.frames;
    let period = Duration::from_secs_f64(1.0 / a.rate.max(0.1));
    let subj = subject.clone();
    tokio::spawn(async move {
        let t0 = Instant::now();
        for k in 0..frames {
            let mut f = moving_frame(&subj, k);
            f.client_time_us = t0.elapsed().as_micros() as i64;
            if tx.send(proto::StreamRequest { msg: Some(proto::stream_request::Msg::Frame(f)) }).await.is_err() {
                break;
            }
            tokio::time::sleep_until(tokio::time::Instant::from_std(t0 + period * (k as u32 + 1))).await;
        }
    });
    let mut req = tonic::Request::new(tokio_stream::wrappers::ReceiverStream::new(rx));
    if let Some(t) = &a.token {
        req.metadata_mut().insert("authorization", format!("Bearer {t}").parse()?);
    }
    let mut replies = client.stream(req).await?.into_inner();
    if let Some(d) = &a.out {
        std::fs::create_dir_all(d)?;
    }
    let (mut n, mut last_skipped) = (0u64, 0u64);
    let t0 = Instant::now();
    while let Some(r) = replies.message().await? {
        n += 1;
        last_skipped = r.skipped;
        if let (Some(d), Some(v)) = (&a.out, r.views.first()) {
            crate::encode::write_atomic(&d.join(format!("frame{:05}.png", r.seq)), &v.image)?;
        }
        if r.seq + 1 >= frames {
            break;
        }
    }
    println!(
        "received {n} frames in {:.2} s ({} skipped by the server as superseded)",
        t0.elapsed().as_secs_f64(),
        last_skipped
    );
    Ok(())
}
