//! A short load run against an in-process server: nothing errors and every session gets
//! frames. Not a latency gate (CI never gates on time).

use relit::server::{serve_on, Config};
use relit::subject::{Subject, Tier};
use std::sync::Arc;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn short_load_run() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = format!("http://{}", listener.local_addr().unwrap());
    let (stop, rx) = tokio::sync::oneshot::channel::<()>();
    // Admission far above the pool (16 workers' worth): this run checks the load generator
    // and the streams, not capacity (`--admission` measures that); on a busy machine three
    // 30 Hz sessions can measure above one worker.
    let cfg = Config { warm_tiers: vec![Tier::Tiny], max_load: 16.0, ..Config::default() };
    tokio::spawn(serve_on(listener, vec![Arc::new(Subject::default_subject())], cfg, async {
        let _ = rx.await;
    }));
    relit_loadtest::wait_serving(&addr, std::time::Duration::from_secs(60)).await.unwrap();
    let rep_addr = addr.clone();
    let rep = relit_loadtest::run(&relit_loadtest::Config {
        server: addr,
        sessions: 3,
        rate_hz: 30.0,
        fps_hz: None,
        seconds: 1.5,
        size: 32,
        tier: "tiny".into(),
        visibility: String::new(),
        token: None,
        static_pose: false,
        texture: false,
        preset: String::new(),
        stereo: false,
        stereo_shared: false,
    })
    .await;
    assert_eq!(rep.errors, 0, "{rep:?}");
    assert_eq!(rep.sessions_with_frames, 3, "{rep:?}");
    assert!(rep.received > 0 && rep.received + rep.skipped_by_server <= rep.sent, "{rep:?}");
    assert!(rep.latency_ms_p50 > 0.0 && rep.latency_ms_p50 <= rep.latency_ms_max);
    assert!(rep.mean_batch >= 1.0, "every reply names its batch: {rep:?}");
    assert_eq!(rep.models, ["physics"], "the tiny tier has no shipped student");
    assert!(rep.bytes_per_s_per_session > 0.0, "{rep:?}");
    // Texture delivery: replies carry textures, counted the same way.
    let tex = relit_loadtest::run(&relit_loadtest::Config {
        server: rep_addr.clone(),
        sessions: 2,
        rate_hz: 30.0,
        fps_hz: None,
        seconds: 1.0,
        size: 32,
        tier: "tiny".into(),
        visibility: String::new(),
        token: None,
        static_pose: false,
        texture: true,
        preset: "fast".into(),
        stereo: false,
        stereo_shared: false,
    })
    .await;
    assert_eq!((tex.errors, tex.sessions_with_frames, tex.delivery.as_str()), (0, 2, "texture"), "{tex:?}");
    assert!(tex.updates_per_s_per_session > 0.0 && tex.bytes_per_s_per_session > 0.0, "{tex:?}");
    assert_eq!(tex.views_per_reply, 0.0, "texture replies carry no views: {tex:?}");
    assert_eq!(rep.views_per_reply, 1.0, "{rep:?}");
    // Stereo frames: every reply carries both eyes.
    let stereo = relit_loadtest::run(&relit_loadtest::Config {
        server: rep_addr.clone(),
        sessions: 1,
        rate_hz: 30.0,
        fps_hz: None,
        seconds: 1.0,
        size: 32,
        tier: "tiny".into(),
        visibility: String::new(),
        token: None,
        static_pose: false,
        texture: false,
        preset: "balanced".into(),
        stereo: true,
        stereo_shared: false,
    })
    .await;
    assert_eq!((stereo.errors, stereo.sessions_with_frames), (0, 1), "{stereo:?}");
    assert_eq!(stereo.views_per_reply, 2.0, "{stereo:?}");
    drop(stop);
}

/// `--spawn`, `--admission`, `--soak` and `--delivery-table` start `relit serve` as a child:
/// it serves the load, its process is what the soak samples, and dropping it stops it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_spawned_server_serves_and_its_process_is_sampled() {
    let o = relit_loadtest::ServerOptions::new(1, 8, 2.0).unwrap();
    assert!(o.bin.is_file(), "{}: no relit binary (the workspace's tests build it; or set RELIT_BIN)", o.bin.display());
    let server = relit_loadtest::Spawned::start(&o).await.unwrap();
    let s = relit_loadtest::proc_sample(server.pid(), 0.0);
    assert!(s.rss_bytes > 1 << 20 && s.threads > 1 && s.open_fds > 2, "{s:?}");
    let rep = relit_loadtest::run(&relit_loadtest::Config {
        server: server.addr.clone(),
        sessions: 1,
        rate_hz: 30.0,
        fps_hz: None,
        seconds: 1.0,
        size: 32,
        tier: "tiny".into(),
        visibility: String::new(),
        token: None,
        static_pose: false,
        texture: false,
        preset: String::new(),
        stereo: false,
        stereo_shared: false,
    })
    .await;
    assert_eq!((rep.errors, rep.sessions_with_frames), (0, 1), "{rep:?}");
    let addr = server.addr.clone();
    drop(server);
    assert!(relit_loadtest::wait_serving(&addr, std::time::Duration::from_millis(500)).await.is_err(), "stopped");
    assert_eq!(relit_loadtest::proc_sample(u32::MAX, 0.0).rss_bytes, 0, "no such process: zeros");
    let svg = relit_loadtest::svg_panels("t", &[("rss", &[(0.0, 1.0), (5.0, 2.0)])]);
    assert!(svg.starts_with("<svg") && svg.contains("<polyline") && svg.trim_end().ends_with("</svg>"));
    // A sweep (a few points over another quantity) is marked and captioned in its unit.
    let sweep = relit_loadtest::svg_panels_over("t", "sessions", &[("updates/s", &[(1.0, 20.0), (8.0, 3.0)])]);
    assert_eq!(sweep.matches("<circle").count(), 2, "{sweep}");
    assert!(sweep.contains("over 0 to 8 sessions"), "{sweep}");
}

/// `--abuse`, shortened: every abuser runs against a spawned server beside an honest
/// session, and each is answered as the limits say (bombs kept small, unknown names
/// UNIMPLEMENTED / 404, silent sessions and non-readers closed DEADLINE_EXCEEDED by the idle
/// timeout, jobs submitted and cancelled); the server lives, its memory stays bounded, no
/// health probe fails, the honest session gets frames. Latency is reported, not gated.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn abuse_is_answered_as_the_limits_say() {
    use relit_loadtest::abuse::{abuse_spawned, markdown, refusals, series, AbuseConfig};
    let mut o = relit_loadtest::ServerOptions::new(1, 8, 2.0).unwrap();
    o.extra = vec!["--idle-timeout-s".into(), "2".into()];
    let honest = relit_loadtest::Config {
        server: String::new(),
        sessions: 1,
        rate_hz: 20.0,
        fps_hz: None,
        seconds: 0.0,
        size: 32,
        tier: "tiny".into(),
        visibility: String::new(),
        token: None,
        static_pose: false,
        texture: false,
        preset: "fast".into(),
        stereo: false,
        stereo_shared: false,
    };
    let a = AbuseConfig {
        seconds: 14.0,
        lone_s: 2.0,
        segment_s: 4.0,
        bomb_every_s: 8.0,
        unknown_every_ms: 250.0,
        silent_sessions: 2,
        slow_read_s: 9.0,
        slow_reader_size: 256,
        preset_every_s: 3.0,
        job_every_s: 2.0,
        ..AbuseConfig::default()
    };
    let r = abuse_spawned(&honest, &o, &a).await.unwrap();
    let md = markdown(&r, &honest);
    let timing = |b: &String| b.starts_with("honest p99");
    let broken: Vec<&String> = r.broken.iter().filter(|b| !timing(b)).collect();
    assert!(broken.is_empty(), "{broken:?}\n{md}");
    for name in ["bomb upload", "unknown gRPC method", "silent session", "slow reader", "job submit + cancel"] {
        assert!(r.abusers[name].attempts > 0, "{name}: {md}");
    }
    assert!(r.abusers["silent session"].by_outcome.contains_key("DeadlineExceeded"), "{md}");
    assert!(r.abusers["slow reader"].by_outcome.contains_key("DeadlineExceeded"), "{md}");
    assert!(r.metric_series[0] > 0 && r.samples.len() >= 2 && r.honest.received > 0, "{md}");
    assert!(md.contains("| bomb upload |") && md.contains("health p50"), "{md}");
    assert_eq!(series("# HELP a b\n# TYPE a counter\na{x=\"1\"} 2\na{x=\"2\"} 3\n\n"), 2);
    let page =
        "relit_sessions_refused_total{reason=\"capacity\"} 3\nrelit_sessions_refused_total{reason=\"per_client\"} 1\n";
    assert_eq!(refusals(page).into_iter().collect::<Vec<_>>(), [("capacity".into(), 3), ("per_client".into(), 1)]);
}
