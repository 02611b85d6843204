//! The client crate's recorded demo hand (`relit_client::demo`) is the one relit's own
//! tests stream (`server::client::demo_recording`). `RELIT_UPDATE_DEMO=1` rewrites it.

use relit::server::proto;

/// Every float of a recording, in order, and the rest of it with the floats zeroed.
fn split(open: &proto::OpenSession, frames: &[proto::Frame]) -> (Vec<f32>, String) {
    let mut f = Vec::new();
    let (mut open, mut frames) = (open.clone(), frames.to_vec());
    let mut take = |v: &mut f32| {
        f.push(*v);
        *v = 0.0;
    };
    let pose = |p: &mut Option<proto::Pose>, take: &mut dyn FnMut(&mut f32)| {
        if let Some(p) = p {
            if let Some(v) = &mut p.position {
                [&mut v.x, &mut v.y, &mut v.z].into_iter().for_each(&mut *take);
            }
            if let Some(q) = &mut p.orientation {
                [&mut q.x, &mut q.y, &mut q.z, &mut q.w].into_iter().for_each(&mut *take);
            }
        }
    };
    for v in &mut open.views {
        pose(&mut v.pose, &mut take);
        if let Some(a) = &mut v.fov {
            [&mut a.angle_left, &mut a.angle_right, &mut a.angle_up, &mut a.angle_down].into_iter().for_each(&mut take);
        }
    }
    for fr in &mut frames {
        for h in &mut fr.hands {
            pose(&mut h.root, &mut take);
            for q in &mut h.local {
                [&mut q.x, &mut q.y, &mut q.z, &mut q.w].into_iter().for_each(&mut take);
            }
        }
    }
    (f, format!("{open:?} {frames:?}"))
}

#[test]
fn the_client_crates_recording_is_current() {
    let (open, frames) = relit::server::client::demo_recording();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("client/demo/wave.bin");
    if std::env::var("RELIT_UPDATE_DEMO").as_deref() == Ok("1") {
        relit::encode::write_atomic(&path, &relit_client::demo::encode(&open, &frames)).unwrap();
        return;
    }
    let (o, f) = relit_client::demo::decode(relit_client::demo::RECORDING).unwrap_or_else(|e| {
        panic!("{e}: rewrite it with RELIT_UPDATE_DEMO=1 cargo test --release --test suite client_demo::")
    });
    let ((want, want_rest), (got, got_rest)) = (split(&open, &frames), split(&o, &f));
    assert_eq!(
        got_rest, want_rest,
        "the recording is stale: RELIT_UPDATE_DEMO=1 cargo test --release --test suite client_demo::"
    );
    assert_eq!(got.len(), want.len());
    let worst = got.iter().zip(&want).fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst <= 1e-6, "the recording is {worst} away from relit's: RELIT_UPDATE_DEMO=1 rewrites it");
    // What a client gets from the crate is relit's open and frames.
    assert_eq!(relit_client::demo::open(256), o);
    assert_eq!(relit_client::demo::frame(61).hands, f[1].hands);
}
