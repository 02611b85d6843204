//! The gRPC service in-process on 127.0.0.1:0: streaming, health, bad input, overload, auth.

use relit::server::client::{default_open, moving_frame};
use relit::server::proto::{self, relit_client::RelitClient, stream_request::Msg, StreamRequest};
use relit::server::{serve_on, Config};
use relit::subject::{Subject, Tier};
use std::sync::Arc;
use tokio_stream::wrappers::ReceiverStream;
use tonic::Code;

struct Server {
    addr: String,
    _stop: tokio::sync::oneshot::Sender<()>,
}

async fn start(config: Config) -> Server {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = format!("http://{}", listener.local_addr().unwrap());
    let (stop, rx) = tokio::sync::oneshot::channel::<()>();
    let subjects = vec![Arc::new(Subject::default_subject())];
    tokio::spawn(async move {
        serve_on(listener, subjects, config, async {
            let _ = rx.await;
        })
        .await
        .unwrap();
    });
    // Wait for SERVING on the standard health service.
    let mut health = loop {
        if let Ok(ch) = tonic::transport::Channel::from_shared(addr.clone()).unwrap().connect().await {
            break tonic_health::pb::health_client::HealthClient::new(ch);
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    };
    for _ in 0..500 {
        let r = health.check(tonic_health::pb::HealthCheckRequest { service: "relit.v1.Relit".into() }).await.unwrap();
        if r.into_inner().status == tonic_health::pb::health_check_response::ServingStatus::Serving as i32 {
            return Server { addr, _stop: stop };
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
    panic!("server never reported SERVING");
}

fn config() -> Config {
    Config { warm_tiers: vec![Tier::Tiny], ..Config::default() }
}

fn open() -> proto::OpenSession {
    let mut o = default_open(32);
    o.tier = "tiny".into();
    o
}

/// Open a stream, send `frames`, return the replies (or the first error).
async fn session(
    addr: &str,
    open: proto::OpenSession,
    frames: Vec<proto::Frame>,
    token: Option<&str>,
) -> Result<Vec<proto::StreamReply>, tonic::Status> {
    let mut client = RelitClient::connect(addr.to_string()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(16);
    tx.send(StreamRequest { msg: Some(Msg::Open(open)) }).await.unwrap();
    let last = frames.last().map(|f| f.seq);
    for f in frames {
        tx.send(StreamRequest { msg: Some(Msg::Frame(f)) }).await.unwrap();
    }
    let mut req = tonic::Request::new(ReceiverStream::new(rx));
    if let Some(t) = token {
        req.metadata_mut().insert("authorization", format!("Bearer {t}").parse().unwrap());
    }
    let mut stream = client.stream(req).await?.into_inner();
    let mut out = Vec::new();
    while let Some(r) = stream.message().await? {
        let done = Some(r.seq) == last;
        out.push(r);
        if done {
            break;
        }
    }
    drop(tx);
    Ok(out)
}

/// Open a stream and send `frames` one at a time, each after the previous one's reply (so
/// none is superseded); the replies.
async fn lockstep(addr: &str, open: proto::OpenSession, frames: Vec<proto::Frame>) -> Vec<proto::StreamReply> {
    let mut client = RelitClient::connect(addr.to_string()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open)) }).await.unwrap();
    let mut stream = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    let mut out = Vec::new();
    for f in frames {
        tx.send(StreamRequest { msg: Some(Msg::Frame(f)) }).await.unwrap();
        out.push(stream.message().await.unwrap().expect("a reply"));
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn streams_frames_and_newest_wins() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let frames: Vec<_> = (0..6).map(|k| moving_frame(&subj, k)).collect();
    let replies = session(&s.addr, open(), frames, None).await.unwrap();
    assert!(!replies.is_empty());
    let last = replies.last().unwrap();
    assert_eq!(last.seq, 5, "the newest frame is always rendered");
    // Every frame was either rendered or counted as skipped.
    assert_eq!(replies.len() as u64 + last.skipped, 6);
    assert_eq!(last.model, "physics");
    let v = &last.views[0];
    let img = image::load_from_memory(&v.image).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (32, 32));
    assert!(img.pixels().any(|p| p[3] > 128), "no hand in the frame");
    assert!(last.timings.as_ref().unwrap().march_s > 0.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn encodings_and_depth() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    for enc in [proto::Encoding::Qoi, proto::Encoding::Raw, proto::Encoding::Jpeg] {
        let mut o = open();
        o.encoding = enc as i32;
        o.depth = true;
        let r = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap();
        let v = &r[0].views[0];
        assert_eq!(v.depth_mm.len(), 32 * 32 * 2);
        assert!(v.depth_mm.chunks(2).any(|d| u16::from_le_bytes([d[0], d[1]]) > 0));
        match enc {
            proto::Encoding::Raw => assert_eq!(v.image.len(), 32 * 32 * 4),
            proto::Encoding::Qoi => assert_eq!(qoi::decode_to_vec(&v.image).unwrap().0.width, 32),
            _ => assert_eq!(image::load_from_memory(&v.image).unwrap().width(), 32),
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_input_is_refused_naming_the_field() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    // A bad frame (a tracking glitch: a NaN quaternion; a short joint list) gets a reply
    // carrying its error, and the stream renders the next frame.
    let mut nan = moving_frame(&subj, 0);
    nan.hands[0].local[3].w = f32::NAN;
    let mut short = moving_frame(&subj, 1);
    short.hands[0].local.truncate(20);
    let r = lockstep(&s.addr, open(), vec![nan, short, moving_frame(&subj, 2)]).await;
    let err = |seq: u64| r.iter().find(|x| x.seq == seq).and_then(|x| x.error.clone()).expect("an error reply");
    let e0 = err(0);
    assert_eq!((e0.code.as_str(), e0.field.as_str()), ("INVALID_ARGUMENT", "frame.hands[0].local[3]"), "{e0:?}");
    assert!(e0.message.contains("finite"), "{e0:?}");
    assert!(err(1).message.contains("26"), "{:?}", err(1));
    assert!(r.iter().filter(|x| x.error.is_some()).all(|x| x.views.is_empty()));
    let last = r.last().unwrap();
    assert_eq!((last.seq, last.error.is_none(), last.views.len()), (2, true, 1), "the stream went on");
    let mut o = open();
    o.views[0].width = 100_000;
    let e = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(
        e.message().contains("views[0].width") && e.message().contains("16..=4096") && e.message().contains("100000"),
        "{}",
        e.message()
    );
    let mut o = open();
    o.subject = "nobody".into();
    let e = session(&s.addr, o, vec![], None).await.unwrap_err();
    assert_eq!(e.code(), Code::NotFound);
    let mut o = open();
    o.knobs = Some(proto::Knobs { visibility: "sometimes".into(), ..Default::default() });
    let e = session(&s.addr, o, vec![], None).await.unwrap_err();
    assert!(e.message().contains("visibility"), "{}", e.message());
    let mut o = open();
    o.envmap = Some(proto::Envmap {
        source: Some(proto::envmap::Source::Grid(proto::EnvGrid { rows: 4, cols: 8, rgb: vec![1.0; 10] })),
        yaw_deg: 0.0,
    });
    let e = session(&s.addr, o, vec![], None).await.unwrap_err();
    assert!(e.message().contains("envmap.grid.rgb"), "{}", e.message());
    // A frame as the first message.
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(2);
    tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, 0))) }).await.unwrap();
    drop(tx);
    let e = client.stream(ReceiverStream::new(rx)).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    // The server is still healthy for the next client.
    let ok = session(&s.addr, open(), vec![moving_frame(&subj, 1)], None).await.unwrap();
    assert_eq!(ok.len(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn overload_and_auth() {
    let s = start(Config { max_sessions: 1, token: Some("s3cret".into()), ..config() }).await;
    let subj = Subject::default_subject();
    let e = session(&s.addr, open(), vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::Unauthenticated);
    let e = session(&s.addr, open(), vec![moving_frame(&subj, 0)], Some("wrong")).await.unwrap_err();
    assert_eq!(e.code(), Code::Unauthenticated);
    // Hold one session open, then a second is refused.
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    let mut req = tonic::Request::new(ReceiverStream::new(rx));
    req.metadata_mut().insert("authorization", "Bearer s3cret".parse().unwrap());
    let _held = client.stream(req).await.unwrap();
    let e = session(&s.addr, open(), vec![moving_frame(&subj, 0)], Some("s3cret")).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    drop(tx);
}

/// One client (one peer address) may hold at most `max_sessions_per_client` sessions: the next
/// is refused RESOURCE_EXHAUSTED naming the flag, while the server has room for others; once
/// the client closes one, it may open another.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_client_holds_at_most_its_share_of_sessions() {
    let s = start(Config { max_sessions_per_client: 1, ..config() }).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    let held = client.stream(ReceiverStream::new(rx)).await.unwrap();
    let e = session(&s.addr, open(), vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    assert!(e.message().contains("--max-sessions-per-client") && e.message().contains("is 1"), "{}", e.message());
    let text = relit::server::metrics_handle().render();
    assert!(text.contains("reason=\"per_client\""), "the refusal is counted");
    // The unary Render counts against the same share.
    let e = client
        .render(proto::RenderRequest { open: Some(open()), frame: Some(moving_frame(&subj, 1)) })
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    // Closing the held session frees the client's share.
    drop(tx);
    drop(held);
    let mut ok = None;
    for _ in 0..100 {
        match session(&s.addr, open(), vec![moving_frame(&subj, 2)], None).await {
            Ok(r) => {
                ok = Some(r);
                break;
            }
            Err(e) => {
                assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
                tokio::time::sleep(std::time::Duration::from_millis(50)).await;
            }
        }
    }
    assert_eq!(ok.expect("admitted once the first session closed").len(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unary_render_and_subject_list() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let r = client
        .render(proto::RenderRequest { open: Some(open()), frame: Some(moving_frame(&subj, 3)) })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(r.seq, 3);
    assert_eq!(r.views.len(), 1);
    // Prometheus text: batch sizes in count buckets, frame latency in seconds.
    let text = relit::server::metrics_handle().render();
    assert!(text.contains("relit_batch_size_bucket{le=\"8\"}"), "batch size buckets are counts");
    assert!(text.contains("relit_frame_seconds_bucket{le=\"0.05\"}"));
    let l = client.list_subjects(proto::ListSubjectsRequest {}).await.unwrap().into_inner();
    assert_eq!(l.subjects.len(), 1);
    assert_eq!(l.subjects[0].name, "default");
    assert_eq!(l.subjects[0].hands.len(), 2);
    assert_eq!(l.subjects[0].sha256, subj.content_hash());
}

fn job_request(subj: &Subject, spp: u32) -> proto::SubmitJobRequest {
    proto::SubmitJobRequest {
        open: Some(open()),
        frame: Some(moving_frame(subj, 2)),
        spp,
        bounces: Some(1),
        ..Default::default()
    }
}

async fn wait_done(addr: &str, id: &str) -> proto::Job {
    let mut c = proto::jobs_client::JobsClient::connect(addr.to_string()).await.unwrap();
    let mut w = c.watch(proto::JobRef { id: id.into() }).await.unwrap().into_inner();
    let mut last = None;
    let mut progress = -1.0f32;
    while let Some(j) = w.message().await.unwrap() {
        assert!(j.progress >= progress, "progress went backwards");
        progress = j.progress;
        last = Some(j);
    }
    last.unwrap()
}

async fn fetch(addr: &str, id: &str) -> Vec<u8> {
    let mut c = proto::jobs_client::JobsClient::connect(addr.to_string()).await.unwrap();
    let mut s = c.fetch(proto::JobRef { id: id.into() }).await.unwrap().into_inner();
    let mut out = Vec::new();
    let mut total = None;
    while let Some(ch) = s.message().await.unwrap() {
        assert_eq!(ch.offset as usize, out.len());
        assert!(ch.data.len() <= relit::server::jobs::FETCH_CHUNK && !ch.data.is_empty(), "{} bytes", ch.data.len());
        assert_eq!(*total.get_or_insert(ch.total), ch.total, "every chunk names the same total");
        out.extend(ch.data);
    }
    assert_eq!(Some(out.len() as u64), total, "the chunks add up to the total");
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn render_jobs_persist_across_restarts() {
    let dir = std::env::temp_dir().join(format!("relit-jobs-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let subj = Subject::default_subject();
    let cfg = || Config { job_dir: Some(dir.clone()), ..config() };
    let s = start(cfg()).await;
    let mut c = proto::jobs_client::JobsClient::connect(s.addr.clone()).await.unwrap();
    let e = c.submit(job_request(&subj, 99_999)).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("`spp`"), "{}", e.message());
    let job = c.submit(job_request(&subj, 4)).await.unwrap().into_inner();
    let done = wait_done(&s.addr, &job.id).await;
    assert_eq!(done.state, proto::JobState::Done as i32, "{done:?}");
    assert_eq!(done.model, "reference");
    let exr = fetch(&s.addr, &job.id).await;
    assert_eq!(exr.len() as u64, done.result_bytes);
    assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "an OpenEXR file");
    // Cancel: a big job submitted behind another is cancelled before it runs or while running.
    let a = c.submit(job_request(&subj, 2048)).await.unwrap().into_inner();
    let b = c.submit(job_request(&subj, 2048)).await.unwrap().into_inner();
    // Cancel replies the state the job is in once the cancel took, not RUNNING.
    let rb = c.cancel(proto::JobRef { id: b.id.clone() }).await.unwrap().into_inner();
    let ra = c.cancel(proto::JobRef { id: a.id.clone() }).await.unwrap().into_inner();
    assert_eq!((ra.state, rb.state), (proto::JobState::Cancelled as i32, proto::JobState::Cancelled as i32));
    assert_eq!(wait_done(&s.addr, &a.id).await.state, proto::JobState::Cancelled as i32);
    assert_eq!(wait_done(&s.addr, &b.id).await.state, proto::JobState::Cancelled as i32);
    let e = c.fetch(proto::JobRef { id: b.id.clone() }).await.unwrap_err();
    assert_eq!(e.code(), Code::FailedPrecondition);
    assert_eq!(c.get(proto::JobRef { id: "nope".into() }).await.unwrap_err().code(), Code::NotFound);
    drop(c);
    drop(s);
    // A job that was running when the server was killed (state left as running on disk).
    let killed = dir.join("job-killed-0");
    std::fs::create_dir_all(&killed).unwrap();
    std::fs::write(killed.join("request.pb"), prost::Message::encode_to_vec(&job_request(&subj, 2))).unwrap();
    std::fs::write(
        killed.join("job.json"),
        r#"{"id":"job-killed-0","state":"running","progress":0.5,"error":"","created_ms":1,"result_bytes":0}"#,
    )
    .unwrap();
    // Its checkpoint: the first half of the rows, marked with a value no render produces.
    let mut half = relit::mvp::march::Image::default();
    half.resize(32, 32);
    half.rgba.iter_mut().for_each(|p| *p = [0.25, 0.5, 0.75, 1.0]);
    relit::server::jobs::write_partial(&killed.join("partial.bin"), &half, 16).unwrap();
    // Restart on the same directory: the finished job is still served, the killed one resumes.
    let s2 = start(cfg()).await;
    let mut c2 = proto::jobs_client::JobsClient::connect(s2.addr.clone()).await.unwrap();
    let again = c2.get(proto::JobRef { id: job.id.clone() }).await.unwrap().into_inner();
    assert_eq!(again.state, proto::JobState::Done as i32);
    assert_eq!(fetch(&s2.addr, &job.id).await, exr);
    // It resumes from its checkpoint: progress starts at 0.5 and never goes back, the
    // checkpointed rows are kept as they were and the rest are rendered.
    let resumed = wait_done(&s2.addr, "job-killed-0").await;
    assert_eq!(resumed.state, proto::JobState::Done as i32);
    let p = dir.join("killed.exr");
    std::fs::write(&p, fetch(&s2.addr, "job-killed-0").await).unwrap();
    let img = exr::prelude::read_first_rgba_layer_from_file(
        &p,
        |res, _| vec![[0.0f32; 4]; res.width() * res.height()],
        |px: &mut Vec<[f32; 4]>, pos, (r, g, b, a): (f32, f32, f32, f32)| px[pos.y() * 32 + pos.x()] = [r, g, b, a],
    )
    .unwrap();
    let px = &img.layer_data.channel_data.pixels;
    assert!(px[..16 * 32].iter().all(|p| *p == [0.25, 0.5, 0.75, 1.0]), "checkpointed rows kept");
    assert!(px[16 * 32..].iter().all(|p| *p != [0.25, 0.5, 0.75, 1.0]), "the other rows rendered");
    assert!(!dir.join("job-killed-0/partial.bin").exists(), "the checkpoint is removed when done");
    assert_eq!(
        c2.get(proto::JobRef { id: a.id.clone() }).await.unwrap().into_inner().state,
        proto::JobState::Cancelled as i32
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_ends_open_streams_with_unavailable() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, 0))) }).await.unwrap();
    let mut stream = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    assert!(stream.message().await.unwrap().is_some());
    drop(s); // stop the server while the stream is open
    let end = tokio::time::timeout(std::time::Duration::from_secs(10), stream.message()).await.expect("stream ended");
    let e = end.unwrap_err();
    assert_eq!(e.code(), Code::Unavailable, "{e}");
    drop(tx);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stereo_views_share_features_when_asked() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    for shared in [false, true] {
        let mut o = open();
        let mut right = o.views[0];
        right.pose.as_mut().unwrap().position.as_mut().unwrap().x += 0.032;
        o.views.push(right);
        o.knobs = Some(proto::Knobs { stereo_shared: shared, ..Default::default() });
        let r = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap();
        assert_eq!(r[0].views.len(), 2);
        for v in &r[0].views {
            assert!(image::load_from_memory(&v.image).unwrap().to_rgba8().pixels().any(|p| p[3] > 128));
        }
        assert_ne!(r[0].views[0].image, r[0].views[1].image, "the eyes see different images");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn uploaded_envmaps_are_content_addressed() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let dir = std::env::temp_dir().join(format!("relit-upload-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("e.exr");
    let mut env = relit::envmap::procedural::from_name("studio").unwrap();
    env.data[5] = [-0.5, 0.1, 0.1];
    env.write_exr(&p).unwrap();
    let bytes = std::fs::read(&p).unwrap();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let chunks: Vec<proto::EnvmapChunk> =
        bytes.chunks(10_000).map(|c| proto::EnvmapChunk { format: "exr".into(), data: c.to_vec() }).collect();
    let r = client.upload_envmap(tokio_stream::iter(chunks.clone())).await.unwrap().into_inner();
    assert_eq!((r.width, r.height), (256, 128));
    assert_eq!(r.clamped_negative, 1);
    let again = client.upload_envmap(tokio_stream::iter(chunks)).await.unwrap().into_inner();
    assert_eq!(again.sha256, r.sha256, "same bytes, same address");
    let mut o = open();
    o.envmap =
        Some(proto::Envmap { source: Some(proto::envmap::Source::UploadedSha256(r.sha256.clone())), yaw_deg: 30.0 });
    let replies = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap();
    assert_eq!(replies.len(), 1);
    let mut o = open();
    o.envmap =
        Some(proto::Envmap { source: Some(proto::envmap::Source::UploadedSha256("0".repeat(64))), yaw_deg: 0.0 });
    let e = session(&s.addr, o, vec![], None).await.unwrap_err();
    assert!(e.message().contains("uploaded_sha256"), "{}", e.message());
    let bad = vec![proto::EnvmapChunk { format: "exr".into(), data: b"not an exr".to_vec() }];
    assert_eq!(client.upload_envmap(tokio_stream::iter(bad)).await.unwrap_err().code(), Code::InvalidArgument);
    let bad = vec![proto::EnvmapChunk { format: "tiff".into(), data: bytes[..100].to_vec() }];
    assert_eq!(client.upload_envmap(tokio_stream::iter(bad)).await.unwrap_err().code(), Code::InvalidArgument);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tls_serves_clients_that_trust_the_certificate() {
    let cert = rcgen::generate_simple_self_signed(vec!["localhost".to_string()]).unwrap();
    let (cert_pem, key_pem) = (cert.cert.pem(), cert.signing_key.serialize_pem());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let port = listener.local_addr().unwrap().port();
    let (stop, rx) = tokio::sync::oneshot::channel::<()>();
    // The web viewer's listener serves TLS too when the service does.
    let web = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let web_port = web.local_addr().unwrap().port();
    let cfg = Config { tls: Some((cert_pem.clone().into_bytes(), key_pem.into_bytes())), ..config() };
    tokio::spawn(relit::server::serve_on_with_web(
        listener,
        Some(web),
        vec![Arc::new(Subject::default_subject())],
        cfg,
        async {
            let _ = rx.await;
        },
    ));
    for p in [port, web_port] {
        let tls = tonic::transport::ClientTlsConfig::new()
            .ca_certificate(tonic::transport::Certificate::from_pem(cert_pem.clone()))
            .domain_name("localhost");
        let endpoint =
            tonic::transport::Channel::from_shared(format!("https://127.0.0.1:{p}")).unwrap().tls_config(tls).unwrap();
        let mut channel = None;
        for _ in 0..100 {
            if let Ok(c) = endpoint.connect().await {
                channel = Some(c);
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(20)).await;
        }
        let mut client = RelitClient::new(channel.expect("TLS connection"));
        let l = client.list_subjects(proto::ListSubjectsRequest {}).await.unwrap().into_inner();
        assert_eq!(l.subjects[0].name, "default", "port {p}");
        // A plaintext client is refused.
        let plain = tonic::transport::Channel::from_shared(format!("http://127.0.0.1:{p}")).unwrap().connect().await;
        if let Ok(ch) = plain {
            assert!(RelitClient::new(ch).list_subjects(proto::ListSubjectsRequest {}).await.is_err(), "port {p}");
        }
    }
    // Over HTTP/2 the web listener checks `:authority` as it checks `Host` over HTTP/1.1.
    let tls = tonic::transport::ClientTlsConfig::new()
        .ca_certificate(tonic::transport::Certificate::from_pem(cert_pem.clone()))
        .domain_name("localhost");
    let rebound = tonic::transport::Channel::from_shared(format!("https://127.0.0.1:{web_port}"))
        .unwrap()
        .origin(format!("https://evil.example:{web_port}").parse().unwrap())
        .tls_config(tls)
        .unwrap()
        .connect()
        .await
        .unwrap();
    let e = RelitClient::new(rebound).list_subjects(proto::ListSubjectsRequest {}).await.unwrap_err();
    assert!(e.message().contains("421"), "{e:?}");
    drop(stop);
}

/// A session of the default subject at the lite tier (the shipped student decodes it).
fn lite_session(
    subj: &Arc<Subject>,
    prepared: &Arc<relit::frame::Prepared>,
    envmap: &str,
    size: u32,
) -> (relit::server::session::Session, relit::server::validate::ValidOpen) {
    lite_session_delivering(subj, prepared, envmap, size, proto::Delivery::Frames)
}

fn lite_session_delivering(
    subj: &Arc<Subject>,
    prepared: &Arc<relit::frame::Prepared>,
    envmap: &str,
    size: u32,
    delivery: proto::Delivery,
) -> (relit::server::session::Session, relit::server::validate::ValidOpen) {
    let mut o = default_open(size);
    o.delivery = delivery as i32;
    o.encoding = proto::Encoding::Raw as i32;
    o.knobs = Some(proto::Knobs { visibility: "grid/4".into(), ..Default::default() });
    o.envmap = Some(proto::Envmap { source: Some(proto::envmap::Source::Preset(envmap.into())), yaw_deg: 0.0 });
    let uploads = relit::server::validate::Uploads::default();
    let v = relit::server::validate::open(&o, std::slice::from_ref(subj), &uploads).unwrap();
    let model = relit::server::validate::colour_model(&v, prepared).unwrap();
    (relit::server::session::Session::new(prepared.clone(), v.clone(), model), v)
}

#[test]
fn batched_frames_equal_unbatched_ones() {
    use relit::server::pool::{Pool, PoolConfig};
    let subj = Arc::new(Subject::default_subject());
    let prepared = Arc::new(relit::frame::Prepared::new(subj.clone(), Tier::Lite));
    let uploads = relit::server::validate::Uploads::default();
    // Three sessions with different poses and lights, batched on one worker (a long queue
    // delay so all three join one batch), against each frame rendered alone.
    let pool = Pool::new(PoolConfig {
        max_batch: 4,
        max_queue_delay: std::time::Duration::from_millis(1000),
        ..PoolConfig::default()
    })
    .unwrap();
    let cases = [("sky", 3u64), ("studio", 17), ("random:seed=5", 30)];
    let seats: Vec<_> = cases.iter().map(|_| pool.seat()).collect();
    let mut expected = Vec::new();
    let mut rxs = Vec::new();
    for ((env, k), seat) in cases.iter().zip(&seats) {
        let (mut alone, v) = lite_session(&subj, &prepared, env, 48);
        let (f, _) = relit::server::validate::frame(&moving_frame(&subj, *k), &v, &subj, &uploads).unwrap();
        let want = alone.render(f.clone(), 0.0).unwrap();
        assert_eq!(want.model, "student", "the shipped student must colour these frames");
        expected.push(want);
        let (batched, _) = lite_session(&subj, &prepared, env, 48);
        rxs.push(pool.submit(seat, Box::new(batched), f, std::time::Instant::now()).map_err(|e| e.status).unwrap());
    }
    for (rx, want) in rxs.into_iter().zip(expected) {
        let got = rx.blocking_recv().unwrap().reply.unwrap();
        assert_eq!(got.batch, 3, "all three frames shared one batch");
        assert_eq!(want.batch, 1);
        assert_eq!(got.model, want.model);
        let (a, b) = (&got.views[0].image, &want.views[0].image);
        assert_eq!(a.len(), b.len());
        assert!(b.chunks(4).any(|p| p[3] > 128), "no hand in the frame");
        // The decoder's batch dimension may change the order of f32 sums inside its
        // convolutions; after tone mapping to 8 bits a pixel may differ by one step at most.
        let worst = a.iter().zip(b.iter()).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        assert!(worst <= 1, "batched differs from unbatched by {worst} / 255");
    }
}

/// The pool is an actor over bounded queues: a frame whose client left before its batch ran
/// (its reply receiver dropped) is dropped unrun and counted; the rest of the batch runs.
#[test]
fn frames_of_departed_clients_are_dropped_unrun() {
    use relit::server::pool::{Pool, PoolConfig};
    let subj = Arc::new(Subject::default_subject());
    let prepared = Arc::new(relit::frame::Prepared::new(subj.clone(), Tier::Lite));
    let uploads = relit::server::validate::Uploads::default();
    // Two seats and a long queue delay: the worker waits for the second frame, by which time
    // the first frame's client is gone.
    let pool = Pool::new(PoolConfig {
        max_batch: 4,
        max_queue_delay: std::time::Duration::from_millis(1000),
        ..PoolConfig::default()
    })
    .unwrap();
    let (a, b) = (pool.seat(), pool.seat());
    let submit = |seat, k| {
        let (s, v) = lite_session(&subj, &prepared, "sky", 32);
        let (f, _) = relit::server::validate::frame(&moving_frame(&subj, k), &v, &subj, &uploads).unwrap();
        pool.submit(seat, Box::new(s), f, std::time::Instant::now()).map_err(|e| e.status).unwrap()
    };
    drop(submit(&a, 1)); // the client left at once
    let kept = submit(&b, 2);
    let got = kept.blocking_recv().unwrap().reply.unwrap();
    assert_eq!(got.batch, 1, "the departed client's frame did not run");
    assert_eq!(pool.dropped_gone(), 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_refuses_unary_renders() {
    let mut cfg = config();
    cfg.pool.max_queue = 1;
    cfg.pool.max_queue_delay = std::time::Duration::ZERO;
    let s = start(cfg).await;
    let subj = Subject::default_subject();
    // Large frames keep the worker busy while the others arrive.
    let mut o = open();
    for v in &mut o.views {
        v.width = 1024;
        v.height = 1024;
    }
    let mut calls = Vec::new();
    for k in 0..6 {
        let addr = s.addr.clone();
        let req = proto::RenderRequest { open: Some(o.clone()), frame: Some(moving_frame(&subj, k)) };
        calls.push(tokio::spawn(async move { RelitClient::connect(addr).await.unwrap().render(req).await }));
    }
    let (mut ok, mut refused) = (0, 0);
    for c in calls {
        match c.await.unwrap() {
            Ok(_) => ok += 1,
            Err(e) => {
                assert_eq!(e.code(), Code::ResourceExhausted, "{e}");
                assert!(e.message().contains("`max_queue`"), "{}", e.message());
                refused += 1;
            }
        }
    }
    assert!(ok >= 1 && refused >= 1, "{ok} rendered, {refused} refused");
    // The pool drained: the next render goes through.
    let mut c = RelitClient::connect(s.addr.clone()).await.unwrap();
    c.render(proto::RenderRequest { open: Some(open()), frame: Some(moving_frame(&subj, 9)) }).await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn teacher_jobs_render_with_the_shipped_teacher() {
    let dir = std::env::temp_dir().join(format!("relit-teacher-jobs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = start(Config { job_dir: Some(dir.clone()), ..config() }).await;
    let subj = Subject::default_subject();
    let mut c = proto::jobs_client::JobsClient::connect(s.addr.clone()).await.unwrap();
    // No teacher weights for the tiny tier: refused, naming the field.
    let mut req = job_request(&subj, 0);
    req.model = "teacher".into();
    req.bounces = None; // a path-tracer field
    let e = c.submit(req.clone()).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("`model`"), "{}", e.message());
    let mut lite = default_open(24);
    lite.envmap = Some(proto::Envmap { source: Some(proto::envmap::Source::Preset("sky".into())), yaw_deg: 0.0 });
    req.open = Some(lite);
    req.share = 1.5;
    assert!(c.submit(req.clone()).await.unwrap_err().message().contains("`share` must be in (0, 1]"));
    // Fields the teacher would ignore are refused, not dropped.
    let mut with_spp = req.clone();
    (with_spp.share, with_spp.spp) = (0.5, 16);
    let e = c.submit(with_spp).await.unwrap_err();
    assert!(e.message().contains("`spp`") && e.message().contains("reference"), "{}", e.message());
    // The default subject at lite, half the sky's energy.
    req.share = 0.5;
    let job = c.submit(req).await.unwrap().into_inner();
    assert_eq!(job.model, "teacher");
    let done = wait_done(&s.addr, &job.id).await;
    assert_eq!(done.state, proto::JobState::Done as i32, "{done:?}");
    let exr = fetch(&s.addr, &job.id).await;
    let p = dir.join("fetched.exr");
    std::fs::write(&p, &exr).unwrap();
    let img = exr::prelude::read_first_rgba_layer_from_file(
        &p,
        |res, _| vec![[0.0f32; 4]; res.width() * res.height()],
        |px: &mut Vec<[f32; 4]>, pos, (r, g, b, a): (f32, f32, f32, f32)| px[pos.y() * 24 + pos.x()] = [r, g, b, a],
    )
    .unwrap();
    let px = &img.layer_data.channel_data.pixels;
    assert!(px.iter().all(|p| p.iter().all(|v| v.is_finite())));
    assert!(px.iter().any(|p| p[3] > 0.5 && p[0] > 0.0), "the teacher lit the hand");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn presets_are_named_in_replies_and_bad_ones_refused() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    for (knobs, want) in [
        (None, "default"),
        (Some(proto::Knobs { preset: "fast".into(), ..Default::default() }), "fast"),
        (Some(proto::Knobs { preset: "quality".into(), ..Default::default() }), "quality"),
        (Some(proto::Knobs { preset: "fast".into(), visibility: "full".into(), ..Default::default() }), "custom"),
    ] {
        let mut o = open();
        o.knobs = knobs;
        let r = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap();
        assert_eq!(r[0].preset, want);
    }
    let mut o = open();
    o.knobs = Some(proto::Knobs { preset: "ludicrous".into(), ..Default::default() });
    let e = session(&s.addr, o, vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("knobs.preset"), "{}", e.message());
}

/// A GPU worker (`device` gpu, on whatever adapter the machine has: llvmpipe in CI) batches
/// sessions into one submission, a texture session's among them; its frames and textures
/// equal the CPU's to one 8-bit step at nearly every pixel (the differential tests in
/// `tests/gpu.rs` bound the floats), and replies name the device and the device time. Skips,
/// saying why, only where no adapter exists at all.
#[test]
fn gpu_worker_frames_match_cpu_frames() {
    use relit::server::pool::{Pool, PoolConfig};
    if let Err(e) = relit::gpu::Gpu::shared() {
        assert!(std::env::var("RELIT_REQUIRE_GPU").map_or(true, |v| v != "1"), "RELIT_REQUIRE_GPU=1: {e}");
        eprintln!("skipping GPU worker test: {e}");
        return;
    }
    let subj = Arc::new(Subject::default_subject());
    let prepared = Arc::new(relit::frame::Prepared::new(subj.clone(), Tier::Lite));
    let uploads = relit::server::validate::Uploads::default();
    let pool = Pool::new(PoolConfig {
        max_batch: 4,
        max_queue_delay: std::time::Duration::from_millis(1000),
        device: "gpu".into(),
        ..PoolConfig::default()
    })
    .unwrap();
    assert!(pool.gpu.is_some(), "a GPU worker");
    let (frames, texture) = (proto::Delivery::Frames, proto::Delivery::Texture);
    let cases = [("sky", 5u64, frames), ("studio", 21, frames), ("sky", 9, texture)];
    let seats: Vec<_> = cases.iter().map(|_| pool.seat()).collect();
    let mut expected = Vec::new();
    let mut queued = Vec::new();
    for (env, k, delivery) in &cases {
        let (mut alone, v) = lite_session_delivering(&subj, &prepared, env, 40, *delivery);
        let (f, _) = relit::server::validate::frame(&moving_frame(&subj, *k), &v, &subj, &uploads).unwrap();
        expected.push(alone.render(f.clone(), 0.0).unwrap());
        queued.push((lite_session_delivering(&subj, &prepared, env, 40, *delivery).0, f));
    }
    // Submitted together, once every reference is rendered: one batch.
    let rxs: Vec<_> = queued
        .into_iter()
        .zip(&seats)
        .map(|((s, f), seat)| {
            pool.submit(seat, Box::new(s), f, std::time::Instant::now()).map_err(|e| e.status).unwrap()
        })
        .collect();
    for (rx, want) in rxs.into_iter().zip(expected) {
        let got = rx.blocking_recv().unwrap().reply.unwrap();
        assert!(got.device.starts_with("gpu: "), "device {:?}", got.device);
        assert_eq!(want.device, "cpu");
        assert_eq!(got.batch, 3, "the three frames shared one submission");
        assert_eq!(got.model, "student");
        assert!(got.timings.as_ref().unwrap().gpu_s > 0.0);
        let (a, b) = match (got.views.first(), want.views.first()) {
            (Some(a), Some(b)) => (&a.image, &b.image),
            _ => {
                assert!(got.views.is_empty() && want.views.is_empty(), "a texture session gets no views");
                assert_eq!((got.textures.len(), want.textures.len()), (1, 1), "one texture per hand");
                (&got.textures[0].image, &want.textures[0].image)
            }
        };
        assert_eq!(a.len(), b.len());
        assert!(b.chunks(4).any(|p| p[3] > 128), "no hand in the frame");
        let off = a.iter().zip(b.iter()).filter(|(x, y)| x.abs_diff(**y) > 1).count();
        assert!(off * 100 <= a.len(), "{off} of {} bytes differ by more than one step", a.len());
    }
}

/// A teacher job on a server with a GPU worker runs the teacher on the device; its EXR equals
/// the CPU server's to 1e-3 of the peak at ≥ 99.5 % of pixels (`tests/gpu.rs` bounds the
/// floats). Skips, saying why, only where no adapter exists at all.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn teacher_jobs_on_a_gpu_server_match_the_cpu_server() {
    if let Err(e) = relit::gpu::Gpu::shared() {
        assert!(std::env::var("RELIT_REQUIRE_GPU").map_or(true, |v| v != "1"), "RELIT_REQUIRE_GPU=1: {e}");
        eprintln!("skipping GPU teacher job test: {e}");
        return;
    }
    let subj = Subject::default_subject();
    let mut out = Vec::new();
    for device in ["cpu", "gpu"] {
        let dir = std::env::temp_dir().join(format!("relit-teacher-{device}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut cfg = Config { job_dir: Some(dir.clone()), ..config() };
        cfg.pool.device = device.into();
        let s = start(cfg).await;
        let mut c = proto::jobs_client::JobsClient::connect(s.addr.clone()).await.unwrap();
        let mut req = job_request(&subj, 0);
        req.model = "teacher".into();
        req.bounces = None;
        let mut lite = default_open(24);
        lite.envmap =
            Some(proto::Envmap { source: Some(proto::envmap::Source::Preset("studio".into())), yaw_deg: 0.0 });
        req.open = Some(lite);
        req.share = 0.5;
        let job = c.submit(req).await.unwrap().into_inner();
        let done = wait_done(&s.addr, &job.id).await;
        assert_eq!(done.state, proto::JobState::Done as i32, "{device}: {done:?}");
        let exr = fetch(&s.addr, &job.id).await;
        let p = dir.join("fetched.exr");
        std::fs::write(&p, &exr).unwrap();
        let img = exr::prelude::read_first_rgba_layer_from_file(
            &p,
            |res, _| vec![[0.0f32; 4]; res.width() * res.height()],
            |px: &mut Vec<[f32; 4]>, pos, (r, g, b, a): (f32, f32, f32, f32)| px[pos.y() * 24 + pos.x()] = [r, g, b, a],
        )
        .unwrap();
        out.push(img.layer_data.channel_data.pixels);
    }
    let (cpu, gpu) = (&out[0], &out[1]);
    let vmax = cpu.iter().flat_map(|p| p[..3].iter()).fold(0.0f32, |a, b| a.max(*b));
    assert!(vmax > 0.0 && cpu.iter().any(|p| p[3] > 0.5), "the teacher lit the hand");
    let off = cpu
        .iter()
        .zip(gpu)
        .filter(|(a, b)| {
            (0..4).any(|c| (a[c] - b[c]).abs() > 1e-3 * if c == 3 { 1.0 } else { vmax } || !b[c].is_finite())
        })
        .count();
    assert!(off * 200 <= cpu.len(), "{off} of {} pixels differ", cpu.len());
}

#[test]
fn pool_config_is_validated_naming_the_field() {
    use relit::server::pool::{Pool, PoolConfig};
    for (cfg, field) in [
        (PoolConfig { device: "tpu".into(), ..PoolConfig::default() }, "`device`"),
        (PoolConfig { workers: 0, ..PoolConfig::default() }, "`workers`"),
        (PoolConfig { max_batch: 0, ..PoolConfig::default() }, "`max_batch`"),
        (
            PoolConfig { max_queue_delay: std::time::Duration::from_secs(2), ..PoolConfig::default() },
            "`max_queue_delay`",
        ),
    ] {
        let e = Pool::new(cfg).err().expect("refused").to_string();
        assert!(e.contains(field), "{e}");
    }
}

/// An untracked hand is drawn at its last tracked pose (its pose fields are not read); a
/// stream whose hands were never tracked gets FAILED_PRECONDITION per frame and goes on.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn untracked_hands_hold_their_last_pose() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let lost = |seq: u64| {
        let mut f = moving_frame(&subj, seq);
        f.hands[0].untracked = true;
        f.hands[0].local[0].w = f32::NAN;
        f.hands[0].root = None;
        f
    };
    let r = lockstep(&s.addr, open(), vec![lost(0), moving_frame(&subj, 1), lost(2)]).await;
    let by = |seq: u64| r.iter().find(|x| x.seq == seq).expect("a reply per frame");
    let e = by(0).error.clone().expect("nothing to draw yet");
    assert_eq!((e.code.as_str(), e.field.as_str()), ("FAILED_PRECONDITION", "frame.hands"), "{e:?}");
    let (a, b) = (by(1), by(2));
    assert!(a.error.is_none() && b.error.is_none(), "{:?} {:?}", a.error, b.error);
    let img = |x: &proto::StreamReply| image::load_from_memory(&x.views[0].image).unwrap().to_rgba8();
    assert!(img(a).pixels().any(|p| p[3] > 128), "a hand in the tracked frame");
    assert_eq!(img(a), img(b), "the lost hand is drawn where it was last tracked");
}

/// A stream that goes quiet is closed after the idle timeout with DEADLINE_EXCEEDED, and its
/// slot is free for the next client.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idle_streams_expire_and_free_their_slot() {
    let idle = std::time::Duration::from_millis(400);
    let s = start(Config { max_sessions: 1, idle_timeout: idle, ..config() }).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    let t0 = std::time::Instant::now();
    let mut quiet = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    // While it holds the only slot, a second session is refused.
    let e = session(&s.addr, open(), vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    // Empty messages every idle/4 do not keep it open: only frames count.
    let chatter = {
        let tx = tx.clone();
        tokio::spawn(async move {
            while tx.send(StreamRequest { msg: None }).await.is_ok() {
                tokio::time::sleep(idle / 4).await;
            }
        })
    };
    let e = loop {
        match quiet.message().await {
            // Each empty message is answered with its error.
            Ok(Some(r)) => assert!(r.error.is_some(), "{r:?}"),
            Ok(None) => panic!("the stream ended without a status"),
            Err(e) => break e,
        }
    };
    chatter.abort();
    assert_eq!(e.code(), Code::DeadlineExceeded, "{}", e.message());
    assert!(e.message().contains("idle-timeout"), "{}", e.message());
    assert!(t0.elapsed() >= idle, "closed after the timeout, not before");
    assert!(t0.elapsed() < idle * 5, "closed near the timeout however much it chatters: {:?}", t0.elapsed());
    // The slot is free again (the session task lets go of it once the stream has closed).
    let mut ok = None;
    for _ in 0..50 {
        match session(&s.addr, open(), vec![moving_frame(&subj, 1)], None).await {
            Ok(r) => {
                ok = Some(r);
                break;
            }
            Err(e) if e.code() == Code::ResourceExhausted => tokio::time::sleep(idle / 10).await,
            Err(e) => panic!("{e}"),
        }
    }
    assert_eq!(ok.expect("the slot was freed").len(), 1);
    drop(tx);
}

/// `--max-jobs` refuses a job beyond the limit with RESOURCE_EXHAUSTED naming it; finished
/// and cancelled jobs' folders go once the retention has passed.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn job_limits_and_retention() {
    use relit::server::jobs::JobLimits;
    let dir = std::env::temp_dir().join(format!("relit-job-limits-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let subj = Subject::default_subject();
    let limits = JobLimits { max_jobs: 1, retention: std::time::Duration::from_millis(300), ..Default::default() };
    let s = start(Config { job_dir: Some(dir.clone()), job_limits: limits, ..config() }).await;
    let mut c = proto::jobs_client::JobsClient::connect(s.addr.clone()).await.unwrap();
    let a = c.submit(job_request(&subj, 4096)).await.unwrap().into_inner();
    let e = c.submit(job_request(&subj, 4)).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted);
    assert!(e.message().contains("--max-jobs 1"), "{}", e.message());
    let r = c.cancel(proto::JobRef { id: a.id.clone() }).await.unwrap().into_inner();
    assert_eq!(r.state, proto::JobState::Cancelled as i32);
    // Room again; this one finishes.
    let b = c.submit(job_request(&subj, 1)).await.unwrap().into_inner();
    assert_eq!(wait_done(&s.addr, &b.id).await.state, proto::JobState::Done as i32);
    // Both folders go after the retention.
    let mut gone = false;
    for _ in 0..100 {
        if !dir.join(&a.id).exists() && !dir.join(&b.id).exists() {
            gone = true;
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    assert!(gone, "expired job folders are removed");
    assert_eq!(c.get(proto::JobRef { id: b.id.clone() }).await.unwrap_err().code(), Code::NotFound);
}

/// A panic inside a worker batch (injected) answers that frame with an INTERNAL error reply;
/// the stream stays open, the next frame renders, and the panic is counted.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panicking_batch_costs_its_frame_not_the_worker() {
    use relit::server::pool::PoolConfig;
    let faults = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let pool = PoolConfig { inject_panics: Some(faults.clone()), ..PoolConfig::default() };
    let s = start(Config { pool, ..config() }).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    let mut stream = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    let panics = || {
        let text = relit::server::metrics_handle().render();
        text.lines()
            .find(|l| l.starts_with("relit_worker_panics_total "))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    let before = panics();
    let mut replies = Vec::new();
    for k in 0..3u64 {
        if k == 1 {
            faults.store(1, std::sync::atomic::Ordering::SeqCst);
        }
        tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, k))) }).await.unwrap();
        replies.push(stream.message().await.unwrap().expect("a reply"));
    }
    assert!(replies[0].error.is_none() && !replies[0].views.is_empty(), "{:?}", replies[0].error);
    let e = replies[1].error.as_ref().expect("the panicked frame's reply carries an error");
    assert_eq!(e.code, "INTERNAL", "{e:?}");
    assert!(e.message.contains("worker failed"), "{e:?}");
    assert!(
        replies[2].error.is_none() && !replies[2].views.is_empty(),
        "the next frame renders: {:?}",
        replies[2].error
    );
    assert!(panics() >= before + 1.0, "counted");
    drop(tx);
}

/// A panic in a worker's batching loop, outside a batch's guard (injected): the frame in hand
/// gets an INTERNAL reply and the loop restarts (the next frame renders); a worker that keeps
/// failing gives up after `MAX_RESTARTS`, its stream ends UNAVAILABLE instead of waiting on a
/// dead queue, and health turns NOT_SERVING once no worker runs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_failing_worker_restarts_and_health_says_when_none_is_left() {
    use relit::server::pool::{PoolConfig, MAX_RESTARTS};
    use tonic_health::pb::health_check_response::ServingStatus;
    let exits = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let pool = PoolConfig { inject_worker_exit: Some(exits.clone()), ..PoolConfig::default() };
    let s = start(Config { pool, ..config() }).await;
    let subj = Subject::default_subject();
    let ch = tonic::transport::Channel::from_shared(s.addr.clone()).unwrap().connect().await.unwrap();
    let mut health = tonic_health::pb::health_client::HealthClient::new(ch);
    let check = tonic_health::pb::HealthCheckRequest { service: "relit.v1.Relit".into() };
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(open())) }).await.unwrap();
    let mut stream = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    let restarts = || {
        let text = relit::server::metrics_handle().render();
        text.lines()
            .find(|l| l.starts_with("relit_worker_restarts_total "))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    let before = restarts();
    // One fault: that frame is lost, the loop restarts, the next frame renders.
    let mut codes = Vec::new();
    for k in 0..3u64 {
        if k == 1 {
            exits.store(1, std::sync::atomic::Ordering::SeqCst);
        }
        tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, k))) }).await.unwrap();
        let r = stream.message().await.unwrap().expect("a reply");
        codes.push(r.error.map(|e| e.code).unwrap_or_default());
    }
    assert_eq!(codes, ["", "INTERNAL", ""], "lost, then rendered again");
    assert!(restarts() >= before + 1.0, "the restart is counted");
    let r = health.check(check.clone()).await.unwrap().into_inner();
    assert_eq!(r.status, ServingStatus::Serving as i32, "a restarted worker still serves");
    // Faults past the restart budget: the worker gives up, the stream ends UNAVAILABLE.
    exits.store(MAX_RESTARTS + 1, std::sync::atomic::Ordering::SeqCst);
    let mut end = None;
    for k in 3..3 + 2 * MAX_RESTARTS as u64 + 4 {
        if tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, k))) }).await.is_err() {
            break;
        }
        match stream.message().await {
            Ok(Some(r)) => {
                let code = r.error.map(|e| e.code).unwrap_or_default();
                assert_eq!(code, "INTERNAL", "frame {k} rendered on a worker that is failing");
            }
            Ok(None) => {
                end = Some("end of stream".to_string());
                break;
            }
            Err(st) => {
                end = Some(format!("{:?}", st.code()));
                break;
            }
        }
    }
    assert_eq!(end.as_deref(), Some("Unavailable"), "the stream ends once no worker can run it");
    let mut serving = true;
    for _ in 0..40 {
        let r = health.check(check.clone()).await.unwrap().into_inner();
        if r.status == ServingStatus::NotServing as i32 {
            serving = false;
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
    assert!(!serving, "health still SERVING with no worker running");
    drop(tx);
}

/// A session whose replies could exceed the reply limit is refused at `open`, naming the
/// bytes and the flag; a stream that never sends `open` is closed after the idle timeout.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn replies_are_bounded_and_open_has_a_deadline() {
    let idle = std::time::Duration::from_millis(400);
    let s = start(Config { max_reply_bytes: 8 << 20, idle_timeout: idle, ..config() }).await;
    let subj = Subject::default_subject();
    let mut big = default_open(2048);
    big.tier = "tiny".into();
    big.encoding = proto::Encoding::Raw as i32;
    let e = session(&s.addr, big, vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    assert!(e.message().contains("--max-reply-mib") && e.message().contains("2048×2048"), "{}", e.message());
    // Within the limit it streams.
    assert_eq!(session(&s.addr, open(), vec![moving_frame(&subj, 1)], None).await.unwrap().len(), 1);
    // No `open` at all: DEADLINE_EXCEEDED after the idle timeout.
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel::<StreamRequest>(1);
    let t0 = std::time::Instant::now();
    let e = client.stream(ReceiverStream::new(rx)).await.unwrap_err();
    assert_eq!(e.code(), Code::DeadlineExceeded, "{}", e.message());
    assert!(e.message().contains("`open`") && t0.elapsed() >= idle, "{}", e.message());
    drop(tx);
}

/// A flood of submit-and-cancel pairs leaves at most `retention_count` ended jobs on disk;
/// a job.json whose id is not its folder's (or not one the store makes) is skipped at start,
/// and nothing outside the job directory is touched.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_job_store_is_bounded_and_trusts_no_id_on_disk() {
    use relit::server::jobs::{valid_id, JobLimits};
    let root = std::env::temp_dir().join(format!("relit-job-flood-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let dir = root.join("jobs");
    // A planted record naming a folder outside the store, already past any retention.
    let victim = root.join("victim");
    std::fs::create_dir_all(&victim).unwrap();
    std::fs::write(victim.join("keep.txt"), b"mine").unwrap();
    let planted = dir.join("job-1-1");
    std::fs::create_dir_all(&planted).unwrap();
    let rec = serde_json::json!({"id": "../victim", "state": "cancelled", "progress": 0.0, "error": "",
        "created_ms": 1, "result_bytes": 0, "model": "reference", "finished_ms": 1});
    std::fs::write(planted.join("job.json"), rec.to_string()).unwrap();
    assert!(!valid_id("../victim") && !valid_id("job-1/2") && valid_id("job-1-1"));
    let subj = Subject::default_subject();
    let limits = JobLimits { max_jobs: 4, retention_count: 3, ..Default::default() };
    let s = start(Config { job_dir: Some(dir.clone()), job_limits: limits, ..config() }).await;
    let mut c = proto::jobs_client::JobsClient::connect(s.addr.clone()).await.unwrap();
    for _ in 0..12 {
        let j = c.submit(job_request(&subj, 4096)).await.unwrap().into_inner();
        c.cancel(proto::JobRef { id: j.id }).await.unwrap();
    }
    let listed = || -> Vec<String> {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with("job-") && n != "job-1-1")
            .collect()
    };
    // The last cancelled job's worker may still be finishing it when its cancel returns (on
    // a loaded machine); the store is within its bound once the worker lets it go. A folder
    // that outlives that (re-created after its sweep, or never swept) fails here.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    let mut jobs = listed();
    while jobs.len() > 3 && std::time::Instant::now() < deadline {
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        jobs = listed();
    }
    assert!(jobs.len() <= 3, "{} jobs kept after 10 s: {jobs:?}", jobs.len());
    assert_eq!(std::fs::read(victim.join("keep.txt")).unwrap(), b"mine", "nothing outside the store is removed");
    let e = c.get(proto::JobRef { id: "../victim".into() }).await.unwrap_err();
    assert_eq!(e.code(), Code::NotFound);
    let _ = std::fs::remove_dir_all(&root);
}

/// The Prometheus text: every family has HELP from the start, refusals the handlers never
/// see (a missing token) are counted by method and code, and the process reports its RSS.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_describe_every_family_and_count_refusals() {
    let s = start(Config { token: Some("t0ken".into()), ..config() }).await;
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let e = client.list_subjects(proto::ListSubjectsRequest {}).await.unwrap_err();
    assert_eq!(e.code(), Code::Unauthenticated);
    relit::server::telemetry::sample_process();
    let text = relit::server::metrics_handle().render();
    for (name, _) in relit::server::telemetry::COUNTERS
        .iter()
        .chain(relit::server::telemetry::GAUGES)
        .chain(relit::server::telemetry::HISTOGRAMS)
    {
        if *name == "relit_decode_batch_hands" || name.ends_with("_seconds") || *name == "relit_batch_size" {
            continue; // histograms appear with their first sample
        }
        assert!(text.contains(&format!("# HELP {name} ")), "no HELP for {name}");
    }
    let refused = text
        .lines()
        .find(|l| {
            l.starts_with("relit_requests_refused_total{")
                && l.contains("method=\"Relit/ListSubjects\"")
                && l.contains("code=\"unauthenticated\"")
        })
        .unwrap_or_else(|| panic!("no refusal counted:\n{text}"));
    let n: f64 = refused.rsplit(' ').next().unwrap().parse().unwrap();
    assert!(n >= 1.0, "{refused}");
    let rss = text.lines().find(|l| l.starts_with("relit_process_resident_bytes ")).expect("rss");
    assert!(rss.rsplit(' ').next().unwrap().parse::<f64>().unwrap() > 1e6, "{rss}");
    // The same page over the metrics port, as a scraper reads it; nothing else is served.
    let l = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let at = l.local_addr().unwrap();
    tokio::spawn(relit::server::telemetry::serve_metrics(l));
    let (code, head, page) = http(at, "GET", "/metrics").await;
    assert_eq!(code, 200, "{head}");
    assert!(head.to_ascii_lowercase().contains("content-type: text/plain; version=0.0.4"), "{head}");
    assert!(page.contains("# HELP relit_frames_total ") && page.contains(refused.split(' ').next().unwrap()), "{page}");
    assert_eq!(http(at, "GET", "/").await.0, 404);
    assert_eq!(http(at, "POST", "/metrics").await.0, 405);
}

/// One HTTP/1.1 request with `Connection: close`: the status, the head and the body.
async fn http(at: std::net::SocketAddr, method: &str, path: &str) -> (u16, String, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(at).await.unwrap();
    let req = format!("{method} {path} HTTP/1.1\r\nHost: {at}\r\nConnection: close\r\nContent-Length: 0\r\n\r\n");
    s.write_all(req.as_bytes()).await.unwrap();
    let mut buf = Vec::new();
    tokio::time::timeout(std::time::Duration::from_secs(10), s.read_to_end(&mut buf)).await.unwrap().unwrap();
    let text = String::from_utf8(buf).unwrap();
    let (head, body) = text.split_once("\r\n\r\n").unwrap();
    let code = head.split_whitespace().nth(1).unwrap().parse().unwrap();
    (code, head.to_string(), body.to_string())
}

/// Reflection answers in v1alpha (Python's default client, older grpcurl) as in v1, and
/// health answers per service, relit.v1.Jobs included.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn reflection_in_both_versions_and_health_per_service() {
    use tonic_reflection::pb::{v1, v1alpha};
    let dir = std::env::temp_dir().join(format!("relit-reflect-{}", std::process::id()));
    let s = start(Config { job_dir: Some(dir.clone()), ..config() }).await;
    let ch = tonic::transport::Channel::from_shared(s.addr.clone()).unwrap().connect().await.unwrap();
    let mut a = v1alpha::server_reflection_client::ServerReflectionClient::new(ch.clone());
    let req = v1alpha::ServerReflectionRequest {
        host: String::new(),
        message_request: Some(v1alpha::server_reflection_request::MessageRequest::ListServices(String::new())),
    };
    let mut r = a.server_reflection_info(tokio_stream::iter(vec![req])).await.unwrap().into_inner();
    let Some(v1alpha::server_reflection_response::MessageResponse::ListServicesResponse(l)) =
        r.message().await.unwrap().unwrap().message_response
    else {
        panic!("not a service list")
    };
    let names: Vec<String> = l.service.into_iter().map(|s| s.name).collect();
    assert!(names.contains(&"relit.v1.Relit".to_string()) && names.contains(&"relit.v1.Jobs".to_string()), "{names:?}");
    let mut b = v1::server_reflection_client::ServerReflectionClient::new(ch.clone());
    let req = v1::ServerReflectionRequest {
        host: String::new(),
        message_request: Some(v1::server_reflection_request::MessageRequest::ListServices(String::new())),
    };
    assert!(b
        .server_reflection_info(tokio_stream::iter(vec![req]))
        .await
        .unwrap()
        .into_inner()
        .message()
        .await
        .is_ok());
    let mut health = tonic_health::pb::health_client::HealthClient::new(ch);
    for svc in ["", "relit.v1.Relit", "relit.v1.Jobs"] {
        let r = health.check(tonic_health::pb::HealthCheckRequest { service: svc.into() }).await.unwrap();
        assert_eq!(
            r.into_inner().status,
            tonic_health::pb::health_check_response::ServingStatus::Serving as i32,
            "{svc:?}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `OpenSession.model` chooses the colour stage through the model registry: physics on the
/// lite tier where the shipped student would run, the student where it applies, and a
/// refusal (FAILED_PRECONDITION) for a student at a tier that has none; an unknown name is
/// INVALID_ARGUMENT naming the field.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_names_its_colour_model() {
    let s = start(Config { warm_tiers: vec![Tier::Tiny, Tier::Lite], ..Config::default() }).await;
    let subj = Subject::default_subject();
    let mut c = RelitClient::connect(s.addr.clone()).await.unwrap();
    for (tier, model, want) in [
        ("lite", "physics", "physics"),
        ("lite", "", "student"),
        ("lite", "student", "student"),
        ("tiny", "", "physics"),
    ] {
        let mut o = default_open(32);
        o.tier = tier.into();
        o.model = model.into();
        let r = c
            .render(proto::RenderRequest { open: Some(o.clone()), frame: Some(moving_frame(&subj, 1)) })
            .await
            .unwrap()
            .into_inner();
        assert_eq!(r.model, want, "{tier}/{model:?}");
        let streamed = session(&s.addr, o, vec![moving_frame(&subj, 2)], None).await.unwrap();
        assert_eq!(streamed[0].model, want, "stream {tier}/{model:?}");
    }
    let mut o = open();
    o.model = "student".into();
    let e = session(&s.addr, o.clone(), vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::FailedPrecondition, "{}", e.message());
    assert!(e.message().contains("tiny"), "{}", e.message());
    let e = c.render(proto::RenderRequest { open: Some(o), frame: Some(moving_frame(&subj, 0)) }).await.unwrap_err();
    assert_eq!(e.code(), Code::FailedPrecondition);
    let mut o = open();
    o.model = "best".into();
    let e = session(&s.addr, o, vec![], None).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("`model`") && e.message().contains("best"), "{}", e.message());
}

/// A teacher job's checkpoint: the light sums of a render stopped partway (during its second
/// hand), written and read back as a job does, resume to an image bit for bit the straight
/// render's, and the progress it reports starts where the checkpoint left off. The lights
/// of 70 % of a sunny sky (41 cells, six batches a hand).
#[test]
fn teacher_renders_resume_from_checkpointed_light_sums() {
    use relit::math::Side;
    use relit::nn::teacher::{render_image_resume, HandSums};
    let p = Arc::new(relit::frame::Prepared::new(Arc::new(Subject::default_subject()), Tier::Lite));
    let t = relit::nn::shipped::teacher(&p).unwrap();
    let s = &p.subject;
    let hands = relit::frame::scene::arrange(
        s,
        &[
            (Side::Right, relit::subject::pose::Pose::preset("relaxed", Side::Right).unwrap()),
            (Side::Left, relit::subject::pose::Pose::preset("pinch", Side::Left).unwrap()),
        ],
        10.0,
    );
    let cam = relit::frame::scene::camera_preset("front", s, &hands, 24, 24).unwrap();
    let env = relit::envmap::procedural::from_name("sky:elev=30,azim=40").unwrap();
    let grid = relit::envmap::LightGrid::from_envmap(&env, p.spec.env[0], p.spec.env[1], 15.0, 1);
    let render = |sums: &mut Vec<HandSums>, stop_after: usize, seen: &mut Vec<usize>| {
        let mut img = relit::mvp::march::Image::default();
        let mut ckpt = None;
        let r = render_image_resume(&t, &p, &hands, &grid, 0.7, &cam, 0.5, &mut img, sums, &mut |d, n, before, cur| {
            seen.push(d);
            assert!(d <= n);
            if seen.len() == stop_after {
                ckpt = Some((before.to_vec(), cur.clone()));
                return false;
            }
            true
        })
        .unwrap();
        (r.is_some(), img, ckpt)
    };
    let (mut straight_seen, mut none) = (Vec::new(), Vec::new());
    let (done, straight, _) = render(&mut none, usize::MAX, &mut straight_seen);
    assert!(done);
    let batches = straight_seen.len();
    assert!(batches >= 4, "{batches} batches");
    // Stop in the second hand's batches, checkpoint through the job's file format, resume.
    let stop = batches / 2 + 1;
    let (done, _, ckpt) = render(&mut Vec::new(), stop, &mut Vec::new());
    assert!(!done);
    let (before, cur) = ckpt.unwrap();
    assert_eq!(before.len(), 1, "stopped in the second hand");
    let dir = std::env::temp_dir().join(format!("relit-teacher-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("partial.bin");
    let key = relit::nn::teacher::renders_key(relit::nn::shipped::TEACHER);
    relit::server::jobs::write_teacher_partial(&path, &key, &before, &cur).unwrap();
    // Another teacher's sums (other weights, or the same weights lighting envmaps another
    // way) are not resumed from.
    let other = relit::nn::teacher::renders_key(b"other weights");
    assert_ne!(other, key);
    assert!(relit::server::jobs::read_teacher_partial(&path, &other).is_none());
    let mut sums = relit::server::jobs::read_teacher_partial(&path, &key).unwrap();
    assert_eq!(sums[0], before[0]);
    let mut seen = Vec::new();
    let (done, resumed, _) = render(&mut sums, usize::MAX, &mut seen);
    assert!(done);
    assert_eq!(resumed.rgba, straight.rgba, "bit for bit the straight render");
    assert_eq!(seen.len(), batches - stop, "only the batches after the checkpoint ran");
    assert_eq!(seen[0], straight_seen[stop], "progress resumes where it stopped");
    // A truncated or foreign checkpoint is not read as one.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
    assert!(relit::server::jobs::read_teacher_partial(&path, &key).is_none());
    let mut img = relit::mvp::march::Image::default();
    img.resize(4, 4);
    relit::server::jobs::write_partial(&path, &img, 2).unwrap();
    assert!(relit::server::jobs::read_teacher_partial(&path, &key).is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

/// #16 item 3: streams are admitted by measured capacity. The first stream (nothing
/// measured) is admitted and teaches the cost; a second asking more than the pool has left
/// is refused with RESOURCE_EXHAUSTED naming the limit, while the first keeps streaming;
/// once the first closes, the second is admitted. A bad `fps` is INVALID_ARGUMENT.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn streams_are_admitted_by_measured_capacity() {
    let s = start(Config { max_load: 0.05, ..config() }).await;
    let subj = Subject::default_subject();
    let mut o = open();
    o.fps = 240.0;
    // The first stream, held open by lockstep frames (each after the previous reply).
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(StreamRequest { msg: Some(Msg::Open(o.clone())) }).await.unwrap();
    let mut first = client.stream(ReceiverStream::new(rx)).await.unwrap().into_inner();
    for k in 0..3 {
        tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, k))) }).await.unwrap();
        assert!(first.message().await.unwrap().unwrap().error.is_none());
    }
    let e = session(&s.addr, o.clone(), vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{}", e.message());
    assert!(e.message().contains("--max-load") && e.message().contains("240 fps"), "{}", e.message());
    // The admitted stream is unaffected.
    tx.send(StreamRequest { msg: Some(Msg::Frame(moving_frame(&subj, 9))) }).await.unwrap();
    assert_eq!(first.message().await.unwrap().unwrap().seq, 9);
    drop(tx);
    while let Ok(Some(_)) = first.message().await {}
    drop(first);
    // Its load is released when it closes (the server notices the closed stream).
    let mut admitted = None;
    for _ in 0..100 {
        match session(&s.addr, o.clone(), vec![moving_frame(&subj, 1)], None).await {
            Ok(r) => {
                admitted = Some(r);
                break;
            }
            Err(e) => {
                assert_eq!(e.code(), Code::ResourceExhausted);
                tokio::time::sleep(std::time::Duration::from_millis(50)).await;
            }
        }
    }
    assert_eq!(admitted.expect("admitted once the first stream closed")[0].seq, 1);
    let mut bad = open();
    bad.fps = 500.0;
    let e = session(&s.addr, bad, vec![], None).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("`fps`") && e.message().contains("0..=240"), "{}", e.message());
}

/// A DELIVERY_TEXTURE session replies with one relit UV map per hand and no views: the
/// bytes are the CPU renderer's texel colours for the frame, tone-mapped as frames are, with
/// alpha marking the charts. GetSubject serves the mesh they map onto.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn texture_sessions_stream_uv_maps_that_get_subject_meshes_take() {
    use relit::envmap::LightGrid;
    use relit::features::shading::ShadingGrid;
    let s = start(config()).await;
    let subj = Arc::new(Subject::default_subject());
    let mut o = open();
    o.delivery = proto::Delivery::Texture as i32;
    let frames: Vec<_> = (0..2).map(|k| moving_frame(&subj, 20 * k)).collect();
    let replies = lockstep(&s.addr, o.clone(), frames.clone()).await;
    // The reference: the same frame's features and physics colour (no student at tiny), lit
    // for the single view's eye.
    let uploads = relit::server::validate::Uploads::default();
    let v = relit::server::validate::open(&o, std::slice::from_ref(&subj), &uploads).unwrap();
    let prepared = Arc::new(relit::frame::Prepared::new(subj.clone(), Tier::Tiny));
    let mut r = relit::frame::Renderer::new(prepared.clone(), v.knobs);
    let (env, yaw) = v.envmap.resolve().unwrap();
    let [rows, cols] = prepared.spec.env;
    let grid = LightGrid::from_envmap(&env, rows, cols, yaw, v.knobs.spec_sub);
    let sgrid = ShadingGrid::new(&grid);
    let eye = v.views[0].camera().position();
    let covered = &prepared.hands[0].table.surface;
    for (reply, f) in replies.iter().zip(&frames) {
        assert!(reply.error.is_none(), "{:?}", reply.error);
        assert!(reply.views.is_empty(), "a texture session gets no views");
        assert_eq!(reply.textures.len(), 1);
        let t = &reply.textures[0];
        assert_eq!((t.side, t.seq, t.width, t.height), (proto::Side::Right as i32, f.seq, 32, 32));
        assert_eq!((t.color_space.as_str(), t.encoding), ("srgb", proto::Encoding::Png as i32));
        assert_eq!(reply.timings.as_ref().unwrap().march_s, 0.0, "no march for textures");
        let img = image::load_from_memory(&t.image).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (32, 32));
        let (vf, _) = relit::server::validate::frame(f, &v, &subj, &uploads).unwrap();
        let cam = v.views[0].camera();
        let input = relit::frame::FrameInput {
            eye: Some(eye),
            output: relit::frame::Output::Textures,
            ..relit::frame::FrameInput::single(&vf.hands, &grid, &sgrid, &cam)
        };
        let t = relit::frame::Backend::render(&mut r, &input).unwrap();
        assert_eq!(t.march, 0.0, "a texture frame marches nothing");
        let mut texels = Vec::new();
        relit::frame::Backend::read_texture(&r, 0, &mut texels).unwrap();
        // Off-surface texels take their source texel's colour, a surface texel.
        let near = &prepared.hands[0].table.source;
        assert!(near.iter().enumerate().all(|(t, &c)| covered[c as usize] && (covered[t] == (c as usize == t))));
        let filled: Vec<[f32; 3]> = near.iter().map(|&c| texels[c as usize]).collect();
        let mut want = Vec::new();
        relit::encode::tonemap_texels_rgba8(&filled, covered, relit::encode::ToneMap::default(), &mut want);
        assert_eq!(img.as_raw(), &want, "frame {}: the texture is not the renderer's texels", f.seq);
        let on = img.pixels().filter(|p| p[3] == 255).count();
        assert_eq!(on, covered.iter().filter(|&&c| c).count());
        assert!(img.pixels().filter(|p| p[3] == 255).any(|p| p[0] > 40), "an unlit texture");
    }
    assert_ne!(replies[0].textures[0].image, replies[1].textures[0].image, "a new pose relights the texture");
    // Textures have no depth: asking for both is refused at open, naming the field.
    let mut bad = o.clone();
    bad.depth = true;
    let e = session(&s.addr, bad, vec![moving_frame(&subj, 0)], None).await.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("depth"), "{}", e.message());
    // GetSubject: each hand's skinned mesh, whose UVs the textures use.
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let asset = client.get_subject(proto::GetSubjectRequest::default()).await.unwrap().into_inner();
    assert_eq!((asset.name.as_str(), asset.sha256.clone()), ("default", subj.content_hash()));
    assert_eq!(asset.hands.len(), 2);
    for h in &asset.hands {
        assert_eq!(h.texture_size, 128, "lite unless asked");
        let side = if h.side == proto::Side::Right as i32 { relit::math::Side::Right } else { relit::math::Side::Left };
        let imp = relit::subject::gltf::import_bytes(&h.glb, None, Some(side)).unwrap();
        let want = subj.hand(side).unwrap();
        assert_eq!(imp.hands[0].coarse.uvs, want.coarse.uvs);
        assert_eq!(imp.hands[0].coarse.triangles, want.coarse.triangles);
    }
    let tiny = proto::GetSubjectRequest { subject: String::new(), tier: "tiny".into() };
    assert_eq!(client.get_subject(tiny).await.unwrap().into_inner().hands[0].texture_size, 32);
    let e = client.get_subject(proto::GetSubjectRequest { subject: "nobody".into(), tier: String::new() }).await;
    assert_eq!(e.unwrap_err().code(), Code::NotFound);
    let e = client.get_subject(proto::GetSubjectRequest { subject: String::new(), tier: "huge".into() }).await;
    let e = e.unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("tier"), "{}", e.message());
}

/// Subscribe + Push, the browser's session: the reply stream's headers name the session,
/// pushed frames render into it (bad ones get error replies), an unknown id is NOT_FOUND, and
/// the id is gone once the reply stream is dropped.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn subscribed_sessions_take_pushed_frames() {
    let s = start(config()).await;
    let subj = Subject::default_subject();
    let mut client = RelitClient::connect(s.addr.clone()).await.unwrap();
    let resp = client.subscribe(open()).await.unwrap();
    let id = resp.metadata().get("relit-session").expect("a relit-session header").to_str().unwrap().to_string();
    assert_eq!(id.len(), 32);
    let mut replies = resp.into_inner();
    let push = |frame: proto::Frame| proto::PushRequest { session: id.clone(), frame: Some(frame) };
    client.push(push(moving_frame(&subj, 3))).await.unwrap();
    let r = replies.message().await.unwrap().expect("a reply");
    assert_eq!(r.seq, 3);
    assert!(r.error.is_none() && !r.views.is_empty());
    let mut bad = moving_frame(&subj, 4);
    bad.hands[0].local[2] = proto::Quat { x: f32::NAN, y: 0.0, z: 0.0, w: 1.0 };
    client.push(push(bad)).await.unwrap();
    let r = replies.message().await.unwrap().expect("a reply");
    assert_eq!((r.seq, r.error.as_ref().map(|e| e.code.as_str())), (4, Some("INVALID_ARGUMENT")));
    client.push(push(moving_frame(&subj, 5))).await.unwrap();
    assert_eq!(replies.message().await.unwrap().expect("a reply").seq, 5, "the session goes on");
    let e = client.push(proto::PushRequest { session: "nope".into(), frame: Some(moving_frame(&subj, 1)) }).await;
    assert_eq!(e.unwrap_err().code(), Code::NotFound);
    drop(replies);
    // The server notices the dropped stream when it next tries to send; give it a moment.
    let mut gone = false;
    for _ in 0..50 {
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        if let Err(e) = client.push(push(moving_frame(&subj, 6))).await {
            assert_eq!(e.code(), Code::NotFound);
            gone = true;
            break;
        }
    }
    assert!(gone, "a dropped subscription's id still takes frames");
}
