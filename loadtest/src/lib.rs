//! N sessions streaming a moving hand at a set rate (default 72 Hz) against a relit server;
//! end-to-end latency percentiles (send → reply, hdrhistogram), frames skipped by the
//! server's newest-frame-wins policy, errors and throughput, as a JSON report. Request
//! loops are bounded in count and time and stop by themselves.

use relit::server::client::{default_open, moving_frame};
use relit::server::proto::{relit_client::RelitClient, stream_request::Msg, StreamRequest};
use relit::subject::Subject;
use serde::Serialize;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct Config {
    pub server: String,
    pub sessions: usize,
    pub rate_hz: f64,
    pub seconds: f64,
    pub size: u32,
    pub tier: String,
    pub visibility: String,
    pub token: Option<String>,
    /// Send the same pose every frame (measures the per-session caches).
    pub static_pose: bool,
    /// Ask for relit textures (DELIVERY_TEXTURE) instead of frames.
    pub texture: bool,
    /// Knob preset for every session ("" for the defaults, "fast", "balanced", "quality").
    pub preset: String,
}

#[derive(Debug, Default, Serialize)]
pub struct Report {
    pub sessions: usize,
    pub rate_hz: f64,
    pub seconds: f64,
    pub sent: u64,
    pub received: u64,
    pub skipped_by_server: u64,
    pub errors: u64,
    /// Opens the server refused for capacity (RESOURCE_EXHAUSTED); each is retried after
    /// 200 ms until the run ends, as a client would.
    pub refused_opens: u64,
    /// Sessions the server admitted.
    pub admitted: usize,
    pub sessions_with_frames: usize,
    pub throughput_fps: f64,
    pub latency_ms_p50: f64,
    pub latency_ms_p90: f64,
    pub latency_ms_p99: f64,
    pub latency_ms_max: f64,
    /// Mean frames per decoder batch on the server (its replies' `batch`).
    pub mean_batch: f64,
    /// Which models coloured the frames.
    pub models: Vec<String>,
    /// "frames" or "texture".
    pub delivery: String,
    /// Encoded payload received (views' images or textures), bytes per second per session
    /// that got any.
    pub bytes_per_s_per_session: f64,
    /// Replies per second per session that got any.
    pub updates_per_s_per_session: f64,
}

struct SessionResult {
    refused: u64,
    admitted: bool,
    sent: u64,
    received: u64,
    skipped: u64,
    error: bool,
    latencies_us: Vec<u64>,
    batch_sum: u64,
    models: Vec<String>,
    bytes: u64,
}

async fn one(cfg: Config, subject: Arc<Subject>, id: usize) -> SessionResult {
    let mut res = SessionResult {
        refused: 0,
        admitted: false,
        sent: 0,
        received: 0,
        skipped: 0,
        error: false,
        latencies_us: Vec::new(),
        batch_sum: 0,
        models: Vec::new(),
        bytes: 0,
    };
    let Ok(mut client) = RelitClient::connect(cfg.server.clone()).await else {
        res.error = true;
        return res;
    };
    let mut open = default_open(cfg.size);
    open.tier = cfg.tier.clone();
    open.fps = cfg.rate_hz as f32;
    if !cfg.visibility.is_empty() || !cfg.preset.is_empty() {
        open.knobs = Some(relit::server::proto::Knobs {
            visibility: cfg.visibility.clone(),
            preset: cfg.preset.clone(),
            ..Default::default()
        });
    }
    if cfg.texture {
        open.delivery = relit::server::proto::Delivery::Texture as i32;
    }
    let run_end = Instant::now() + Duration::from_secs_f64(cfg.seconds);
    // Open, retrying every 200 ms while the server refuses for capacity.
    let (tx, stream) = loop {
        let (tx, rx) = tokio::sync::mpsc::channel(16);
        if tx.send(StreamRequest { msg: Some(Msg::Open(open.clone())) }).await.is_err() {
            res.error = true;
            return res;
        }
        let mut req = tonic::Request::new(tokio_stream::wrappers::ReceiverStream::new(rx));
        if let Some(t) = &cfg.token {
            req.metadata_mut().insert("authorization", format!("Bearer {t}").parse().expect("token"));
        }
        match client.stream(req).await {
            Ok(resp) => break (tx, resp.into_inner()),
            Err(s) if s.code() == tonic::Code::ResourceExhausted && Instant::now() < run_end => {
                res.refused += 1;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(s) if s.code() == tonic::Code::ResourceExhausted => {
                res.refused += 1;
                return res;
            }
            Err(_) => {
                res.error = true;
                return res;
            }
        }
    };
    res.admitted = true;
    let sent_at: Arc<Mutex<HashMap<u64, Instant>>> = Arc::default();
    let period = Duration::from_secs_f64(1.0 / cfg.rate_hz.max(0.1));
    // An admitted session streams until the run ends.
    let left = run_end.saturating_duration_since(Instant::now()).as_secs_f64().max(0.2);
    let frames = (left * cfg.rate_hz).ceil().max(1.0) as u64;
    let static_pose = cfg.static_pose;
    let sender = {
        let sent_at = sent_at.clone();
        tokio::spawn(async move {
            let t0 = tokio::time::Instant::now();
            let mut n = 0;
            for k in 0..frames {
                // Each session moves with its own phase.
                let phase = if static_pose { 0 } else { k };
                let f = moving_frame(&subject, phase + 7 * id as u64);
                let f = relit::server::proto::Frame { seq: k, ..f };
                sent_at.lock().unwrap().insert(k, Instant::now());
                if tx.send(StreamRequest { msg: Some(Msg::Frame(f)) }).await.is_err() {
                    break;
                }
                n += 1;
                tokio::time::sleep_until(t0 + period * (k as u32 + 1)).await;
            }
            n
        })
    };
    let deadline = Instant::now() + Duration::from_secs_f64(left + 10.0);
    let mut stream = stream;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match tokio::time::timeout(left, stream.message()).await {
            Ok(Ok(Some(r))) => {
                res.received += 1;
                res.skipped = r.skipped;
                res.batch_sum += r.batch as u64;
                res.bytes += r.views.iter().map(|v| v.image.len() as u64).sum::<u64>()
                    + r.textures.iter().map(|t| t.image.len() as u64).sum::<u64>();
                if !res.models.contains(&r.model) {
                    res.models.push(r.model.clone());
                }
                if let Some(t) = sent_at.lock().unwrap().get(&r.seq) {
                    res.latencies_us.push(t.elapsed().as_micros() as u64);
                }
                if r.seq + 1 >= frames {
                    break;
                }
            }
            Ok(Ok(None)) => break,
            Ok(Err(_)) | Err(_) => {
                res.error = true;
                break;
            }
        }
    }
    res.sent = sender.await.unwrap_or(0);
    res
}

pub async fn run(cfg: &Config) -> Report {
    let subject = Arc::new(Subject::default_subject());
    let t0 = Instant::now();
    let tasks: Vec<_> = (0..cfg.sessions).map(|i| tokio::spawn(one(cfg.clone(), subject.clone(), i))).collect();
    let mut hist = hdrhistogram::Histogram::<u64>::new_with_bounds(1, 600_000_000, 3).expect("histogram");
    let mut rep = Report { sessions: cfg.sessions, rate_hz: cfg.rate_hz, ..Report::default() };
    let (mut batch_sum, mut bytes) = (0u64, 0u64);
    rep.delivery = if cfg.texture { "texture" } else { "frames" }.into();
    for t in tasks {
        let r = t.await.unwrap_or(SessionResult {
            refused: 0,
            admitted: false,
            sent: 0,
            received: 0,
            skipped: 0,
            error: true,
            latencies_us: Vec::new(),
            batch_sum: 0,
            models: Vec::new(),
            bytes: 0,
        });
        batch_sum += r.batch_sum;
        bytes += r.bytes;
        for m in r.models {
            if !rep.models.contains(&m) {
                rep.models.push(m);
            }
        }
        rep.sent += r.sent;
        rep.received += r.received;
        rep.skipped_by_server += r.skipped;
        rep.errors += r.error as u64;
        rep.refused_opens += r.refused;
        rep.admitted += r.admitted as usize;
        rep.sessions_with_frames += (r.received > 0) as usize;
        for l in r.latencies_us {
            let _ = hist.record(l.max(1));
        }
    }
    rep.seconds = t0.elapsed().as_secs_f64();
    rep.throughput_fps = rep.received as f64 / rep.seconds;
    rep.mean_batch = batch_sum as f64 / rep.received.max(1) as f64;
    let with = rep.sessions_with_frames.max(1) as f64;
    rep.bytes_per_s_per_session = bytes as f64 / rep.seconds / with;
    rep.updates_per_s_per_session = rep.received as f64 / rep.seconds / with;
    let ms = |q: f64| hist.value_at_quantile(q) as f64 / 1000.0;
    rep.latency_ms_p50 = ms(0.5);
    rep.latency_ms_p90 = ms(0.9);
    rep.latency_ms_p99 = ms(0.99);
    rep.latency_ms_max = hist.max() as f64 / 1000.0;
    rep
}

/// Wait until the server at `addr` reports SERVING on the standard health service.
pub async fn wait_serving(addr: &str, most: Duration) -> Result<(), String> {
    let t0 = Instant::now();
    while t0.elapsed() < most {
        if let Ok(ch) =
            tonic::transport::Channel::from_shared(addr.to_string()).map_err(|e| e.to_string())?.connect().await
        {
            let mut h = tonic_health::pb::health_client::HealthClient::new(ch);
            let req = tonic_health::pb::HealthCheckRequest { service: "relit.v1.Relit".into() };
            if let Ok(r) = h.check(req).await {
                if r.into_inner().status == tonic_health::pb::health_check_response::ServingStatus::Serving as i32 {
                    return Ok(());
                }
            }
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    Err(format!("{addr} did not report SERVING within {most:?}"))
}

/// Run the load against a fresh in-process server with the given pool (batching on and off
/// compared on the same machine in the same run).
pub async fn run_in_process(cfg: &Config, pool: relit::server::pool::PoolConfig) -> Result<Report, String> {
    let tier = relit::subject::Tier::parse(&cfg.tier)?;
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.map_err(|e| e.to_string())?;
    let addr = format!("http://{}", listener.local_addr().map_err(|e| e.to_string())?);
    let (stop, rx) = tokio::sync::oneshot::channel::<()>();
    let server_cfg = relit::server::Config { warm_tiers: vec![tier], pool, ..Default::default() };
    let server = tokio::spawn(relit::server::serve_on(
        listener,
        vec![Arc::new(Subject::default_subject())],
        server_cfg,
        async {
            let _ = rx.await;
        },
    ));
    wait_serving(&addr, Duration::from_secs(120)).await?;
    let rep = run(&Config { server: addr, ..cfg.clone() }).await;
    let _ = stop.send(());
    let _ = server.await;
    Ok(rep)
}

/// One sample of this process's resources (Linux /proc; zeros elsewhere).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct ProcSample {
    pub t_s: f64,
    pub rss_bytes: u64,
    pub open_fds: u64,
    pub threads: u64,
}

/// This process's resident memory, open descriptors and threads now.
pub fn proc_sample(t_s: f64) -> ProcSample {
    let page = 4096u64;
    let rss = std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1).and_then(|v| v.parse::<u64>().ok()))
        .map_or(0, |p| p * page);
    let fds = std::fs::read_dir("/proc/self/fd").map_or(0, |d| d.count() as u64);
    let threads = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("Threads:")).and_then(|l| l[8..].trim().parse().ok()))
        .unwrap_or(0);
    ProcSample { t_s, rss_bytes: rss, open_fds: fds, threads }
}

/// A soak run: the load against an in-process server (so the samples are the server's
/// process) while a sampler records RSS, descriptors and threads every `every`.
pub async fn soak_in_process(
    cfg: &Config,
    pool: relit::server::pool::PoolConfig,
    every: Duration,
) -> Result<(Report, Vec<ProcSample>), String> {
    let t0 = Instant::now();
    let samples: Arc<Mutex<Vec<ProcSample>>> = Arc::default();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let sampler = {
        let (samples, stop) = (samples.clone(), stop.clone());
        tokio::spawn(async move {
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                samples.lock().unwrap().push(proc_sample(t0.elapsed().as_secs_f64()));
                tokio::time::sleep(every).await;
            }
        })
    };
    let rep = run_in_process(cfg, pool).await;
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    let _ = sampler.await;
    let s = samples.lock().unwrap().clone();
    Ok((rep?, s))
}
