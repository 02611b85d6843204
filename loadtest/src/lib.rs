//! N sessions streaming a moving hand at a set rate (default 72 Hz) against a relit server;
//! end-to-end latency percentiles (send → reply, hdrhistogram), frames skipped by the
//! server's newest-frame-wins policy, errors and throughput, as a JSON report. Request
//! loops are bounded in count and time and stop by themselves.
//!
//! A client of the wire only: it builds on `relit-client` (the generated code and the
//! recorded demo hand), not on the renderer. Runs that need a server of their own
//! ([`Spawned`]) start the `relit` binary as a child process, so resource samples are the
//! server's alone.

pub mod abuse;

use anyhow::{bail, Context};
use relit_client::demo;
use relit_client::proto::{relit_client::RelitClient, stream_request::Msg, StreamRequest};
use serde::Serialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct Config {
    pub server: String,
    pub sessions: usize,
    /// How often each session sends a pose.
    pub rate_hz: f64,
    /// The frame rate each session asks for at open (`OpenSession.fps`: what admission
    /// costs it by); None asks for `rate_hz`. An XR client sends poses at its display rate
    /// (72 Hz) and asks for the texture rate it needs (30 Hz, say).
    pub fps_hz: Option<f64>,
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
    /// Two views, the second eye [`IPD`] to the right of the first (frame delivery renders
    /// both; texture delivery lights for their centre).
    pub stereo: bool,
    /// With `stereo`: `Knobs.stereo_shared` (view-dependent features once, at the centre eye).
    pub stereo_shared: bool,
}

/// Distance between the eyes of a stereo session, metres.
pub const IPD: f32 = 0.064;

/// `pose` moved `d` metres along its own +x (its right).
fn right_of(pose: &relit_client::proto::Pose, d: f32) -> relit_client::proto::Pose {
    let mut p = *pose;
    let q = pose.orientation.unwrap_or(relit_client::proto::Quat { w: 1.0, ..Default::default() });
    // q · (d, 0, 0) · q⁻¹ for a unit q: the rotated x axis, scaled.
    let axis = [1.0 - 2.0 * (q.y * q.y + q.z * q.z), 2.0 * (q.x * q.y + q.z * q.w), 2.0 * (q.x * q.z - q.y * q.w)];
    let mut pos = p.position.unwrap_or_default();
    pos.x += d * axis[0];
    pos.y += d * axis[1];
    pos.z += d * axis[2];
    p.position = Some(pos);
    p
}

#[derive(Clone, Debug, Default, Serialize)]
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
    /// The message of the last refused open, if any.
    pub last_refusal: String,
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
    /// Rendered views per reply (2 for a stereo frame session, 0 for texture delivery).
    pub views_per_reply: f64,
}

struct SessionResult {
    refused: u64,
    last_refusal: String,
    admitted: bool,
    sent: u64,
    received: u64,
    skipped: u64,
    error: bool,
    latencies_us: Vec<u64>,
    batch_sum: u64,
    models: Vec<String>,
    bytes: u64,
    views: u64,
}

async fn one(cfg: Config, id: usize) -> SessionResult {
    let mut res = SessionResult {
        refused: 0,
        last_refusal: String::new(),
        admitted: false,
        sent: 0,
        received: 0,
        skipped: 0,
        error: false,
        latencies_us: Vec::new(),
        batch_sum: 0,
        models: Vec::new(),
        bytes: 0,
        views: 0,
    };
    let Ok(mut client) = RelitClient::connect(cfg.server.clone()).await else {
        res.error = true;
        return res;
    };
    let mut open = demo::open(cfg.size);
    open.tier = cfg.tier.clone();
    open.fps = cfg.fps_hz.unwrap_or(cfg.rate_hz) as f32;
    if !cfg.visibility.is_empty() || !cfg.preset.is_empty() || cfg.stereo_shared {
        open.knobs = Some(relit_client::proto::Knobs {
            visibility: cfg.visibility.clone(),
            preset: cfg.preset.clone(),
            stereo_shared: cfg.stereo && cfg.stereo_shared,
            ..Default::default()
        });
    }
    if cfg.stereo {
        let mut right = open.views[0];
        right.pose = right.pose.as_ref().map(|p| right_of(p, IPD));
        open.views.push(right);
    }
    if cfg.texture {
        open.delivery = relit_client::proto::Delivery::Texture as i32;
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
                res.last_refusal = s.message().to_string();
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
    let stereo = cfg.stereo;
    let sender = {
        let sent_at = sent_at.clone();
        tokio::spawn(async move {
            let t0 = tokio::time::Instant::now();
            let mut n = 0;
            for k in 0..frames {
                // Each session moves with its own phase.
                let phase = if static_pose { 0 } else { k };
                let mut f = relit_client::proto::Frame { seq: k, ..demo::frame(phase + 7 * id as u64) };
                if stereo && f.view_poses.len() == 1 {
                    let right = right_of(&f.view_poses[0], IPD);
                    f.view_poses.push(right);
                }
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
                res.views += r.views.len() as u64;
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
    let mut acc = Tally::new(cfg);
    acc.add(cfg).await;
    acc.report()
}

/// Sessions' results gathered over one or more runs of the same configuration (the soak
/// under abuse reopens its honest sessions every minute), and the report over all of them.
pub struct Tally {
    rep: Report,
    hist: hdrhistogram::Histogram<u64>,
    batch_sum: u64,
    bytes: u64,
    views: u64,
    /// Session-seconds of the runs: replies per session-second is the update rate.
    with_seconds: f64,
}

impl Tally {
    pub fn new(cfg: &Config) -> Tally {
        let rep = Report {
            sessions: cfg.sessions,
            rate_hz: cfg.rate_hz,
            delivery: if cfg.texture { "texture" } else { "frames" }.into(),
            ..Report::default()
        };
        let hist = hdrhistogram::Histogram::<u64>::new_with_bounds(1, 600_000_000, 3).expect("histogram");
        Tally { rep, hist, batch_sum: 0, bytes: 0, views: 0, with_seconds: 0.0 }
    }

    /// Run `cfg`'s sessions once (until `cfg.seconds` end) and add what they measured.
    pub async fn add(&mut self, cfg: &Config) {
        let t0 = Instant::now();
        let tasks: Vec<_> = (0..cfg.sessions).map(|i| tokio::spawn(one(cfg.clone(), i))).collect();
        let mut with = 0usize;
        for t in tasks {
            let r = t.await.unwrap_or(SessionResult {
                refused: 0,
                last_refusal: String::new(),
                admitted: false,
                sent: 0,
                received: 0,
                skipped: 0,
                error: true,
                latencies_us: Vec::new(),
                batch_sum: 0,
                models: Vec::new(),
                bytes: 0,
                views: 0,
            });
            with += (r.received > 0) as usize;
            self.take(r);
        }
        let dt = t0.elapsed().as_secs_f64();
        self.rep.seconds += dt;
        self.with_seconds += with as f64 * dt;
        // Sessions that got frames in any run, counted once per session slot.
        self.rep.sessions_with_frames = self.rep.sessions_with_frames.max(with);
    }

    fn take(&mut self, r: SessionResult) {
        let rep = &mut self.rep;
        self.batch_sum += r.batch_sum;
        self.bytes += r.bytes;
        self.views += r.views;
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
        if !r.last_refusal.is_empty() {
            rep.last_refusal = r.last_refusal;
        }
        rep.admitted += r.admitted as usize;
        for l in r.latencies_us {
            let _ = self.hist.record(l.max(1));
        }
    }

    pub fn report(&self) -> Report {
        let mut rep = self.rep.clone();
        let hist = &self.hist;
        rep.throughput_fps = rep.received as f64 / rep.seconds.max(1e-9);
        rep.mean_batch = self.batch_sum as f64 / rep.received.max(1) as f64;
        let session_s = self.with_seconds.max(1e-9);
        rep.bytes_per_s_per_session = self.bytes as f64 / session_s;
        rep.updates_per_s_per_session = rep.received as f64 / session_s;
        rep.views_per_reply = self.views as f64 / rep.received.max(1) as f64;
        let ms = |q: f64| hist.value_at_quantile(q) as f64 / 1000.0;
        rep.latency_ms_p50 = ms(0.5);
        rep.latency_ms_p90 = ms(0.9);
        rep.latency_ms_p99 = ms(0.99);
        rep.latency_ms_max = hist.max() as f64 / 1000.0;
        rep
    }
}

/// Wait until the server at `addr` reports SERVING on the standard health service.
pub async fn wait_serving(addr: &str, most: Duration) -> anyhow::Result<()> {
    let t0 = Instant::now();
    while t0.elapsed() < most {
        if let Ok(ch) = tonic::transport::Channel::from_shared(addr.to_string())?.connect().await {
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
    bail!("{addr} did not report SERVING within {most:?}")
}

/// The `relit serve` flags of a server the load test starts itself.
#[derive(Clone, Debug)]
pub struct ServerOptions {
    /// The `relit` binary: `RELIT_BIN`, else the `relit` beside this executable (cargo puts
    /// both in `target/<profile>/`), else `relit` on `PATH` ([`relit_bin`]).
    pub bin: PathBuf,
    pub workers: usize,
    /// Most frames per decoder batch.
    pub max_batch: usize,
    pub max_queue_delay_ms: f64,
    /// `--max-load` of the server (None: its default, 0.85). The service table's batching
    /// rows lift it so that every session is admitted and their frames can share batches.
    pub max_load: Option<f64>,
    /// Also serve Prometheus metrics and the web viewer, each on a free local port
    /// ([`Spawned::metrics_addr`], [`Spawned::web_addr`]); off otherwise.
    pub metrics_and_web: bool,
    /// Further `relit serve` flags, as given.
    pub extra: Vec<String>,
}

impl ServerOptions {
    pub fn new(workers: usize, max_batch: usize, max_queue_delay_ms: f64) -> anyhow::Result<Self> {
        if !(1..=64).contains(&workers) || !(1..=256).contains(&max_batch) {
            bail!("`workers` must be in 1..=64 and `max-batch` in 1..=256, got {workers} and {max_batch}");
        }
        if !(0.0..=1000.0).contains(&max_queue_delay_ms) {
            bail!("`max-queue-delay-ms` must be in 0..=1000, got {max_queue_delay_ms}");
        }
        Ok(ServerOptions {
            bin: relit_bin(),
            workers,
            max_batch,
            max_queue_delay_ms,
            max_load: None,
            metrics_and_web: false,
            extra: Vec::new(),
        })
    }
}

/// Where the `relit` binary is: see [`ServerOptions::bin`].
pub fn relit_bin() -> PathBuf {
    if let Some(p) = std::env::var_os("RELIT_BIN") {
        return p.into();
    }
    let exe = std::env::current_exe().ok();
    // A test binary sits one level down, in target/<profile>/deps/.
    let dirs = exe.iter().flat_map(|e| e.ancestors().skip(1).take(2));
    for d in dirs {
        let c = d.join(format!("relit{}", std::env::consts::EXE_SUFFIX));
        if c.is_file() {
            return c;
        }
    }
    "relit".into()
}

/// A `relit serve` child process on a free local port; killed when dropped.
pub struct Spawned {
    child: std::process::Child,
    pub addr: String,
    /// host:port of its metrics and web listeners, with [`ServerOptions::metrics_and_web`].
    pub metrics_addr: Option<String>,
    pub web_addr: Option<String>,
}

impl Spawned {
    /// Start the server and wait (up to 2 min: the first start prepares the lite tier) until
    /// it reports SERVING.
    pub async fn start(o: &ServerOptions) -> anyhow::Result<Spawned> {
        // A free port: bound, then released for the child (a race only with other binders).
        let free = || -> std::io::Result<String> {
            Ok(format!("127.0.0.1:{}", std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port()))
        };
        let listen = free()?;
        let (metrics_addr, web_addr) = if o.metrics_and_web { (Some(free()?), Some(free()?)) } else { (None, None) };
        let child = std::process::Command::new(&o.bin)
            .args(["serve", "--listen", &listen])
            .args(["--metrics-listen", metrics_addr.as_deref().unwrap_or("off")])
            .args(web_addr.iter().flat_map(|w| ["--web-listen", w.as_str()]))
            .args(["--workers", &o.workers.to_string(), "--max-batch", &o.max_batch.to_string()])
            .args(["--max-queue-delay-ms", &o.max_queue_delay_ms.to_string()])
            // Every simulated client connects from this host: the per-client share is the
            // server-wide cap here, so sessions are limited as distinct clients would be.
            .args(["--max-sessions-per-client", "16"])
            .args(o.max_load.map(|l| ["--max-load".to_string(), l.to_string()]).into_iter().flatten())
            .args(&o.extra)
            .env("RELIT_LOG", std::env::var("RELIT_LOG").unwrap_or_else(|_| "warn".into()))
            .stdin(std::process::Stdio::null())
            .spawn()
            .with_context(|| {
                format!("starting {} (set RELIT_BIN, or build it: cargo build --release)", o.bin.display())
            })?;
        let mut s = Spawned { child, addr: format!("http://{listen}"), metrics_addr, web_addr };
        let ready = wait_serving(&s.addr, Duration::from_secs(120)).await;
        if let Ok(Some(status)) = s.child.try_wait() {
            bail!("{} serve exited with {status}", o.bin.display());
        }
        ready.map(|()| s)
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// How the process ended, if it has.
    pub fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().ok().flatten()
    }
}

impl Drop for Spawned {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Run the load against a fresh server of its own (batching on and off compared on the same
/// machine in the same run).
pub async fn run_spawned(cfg: &Config, o: &ServerOptions) -> anyhow::Result<Report> {
    let server = Spawned::start(o).await?;
    Ok(run(&Config { server: server.addr.clone(), ..cfg.clone() }).await)
}

/// One sample of a process's resources (Linux /proc; zeros elsewhere).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct ProcSample {
    pub t_s: f64,
    pub rss_bytes: u64,
    pub open_fds: u64,
    pub threads: u64,
}

/// Process `pid`'s resident memory, open descriptors and threads now.
pub fn proc_sample(pid: u32, t_s: f64) -> ProcSample {
    let page = 4096u64;
    let dir = PathBuf::from(format!("/proc/{pid}"));
    let rss = std::fs::read_to_string(dir.join("statm"))
        .ok()
        .and_then(|s| s.split_whitespace().nth(1).and_then(|v| v.parse::<u64>().ok()))
        .map_or(0, |p| p * page);
    let fds = std::fs::read_dir(dir.join("fd")).map_or(0, |d| d.count() as u64);
    let threads = std::fs::read_to_string(dir.join("status"))
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("Threads:")).and_then(|l| l[8..].trim().parse().ok()))
        .unwrap_or(0);
    ProcSample { t_s, rss_bytes: rss, open_fds: fds, threads }
}

/// A soak run: the load against a server of its own while a sampler records the server
/// process's RSS, descriptors and threads every `every`.
pub async fn soak_spawned(
    cfg: &Config,
    o: &ServerOptions,
    every: Duration,
) -> anyhow::Result<(Report, Vec<ProcSample>)> {
    let server = Spawned::start(o).await?;
    let pid = server.pid();
    let t0 = Instant::now();
    let samples: Arc<Mutex<Vec<ProcSample>>> = Arc::default();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let sampler = {
        let (samples, stop) = (samples.clone(), stop.clone());
        tokio::spawn(async move {
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                samples.lock().unwrap().push(proc_sample(pid, t0.elapsed().as_secs_f64()));
                tokio::time::sleep(every).await;
            }
        })
    };
    let rep = run(&Config { server: server.addr.clone(), ..cfg.clone() }).await;
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    let _ = sampler.await;
    let s = samples.lock().unwrap().clone();
    Ok((rep, s))
}

/// Lines over time as an SVG, one panel per series (each on its own scale, its range
/// printed), for the soak's resource samples.
pub fn svg_panels(title: &str, series: &[(&str, &[(f64, f64)])]) -> String {
    svg_panels_over(title, "s", series)
}

/// [`svg_panels`] over another x quantity: `x_unit` names it in each panel's caption (the
/// x axis runs from 0 to the largest x).
pub fn svg_panels_over(title: &str, x_unit: &str, series: &[(&str, &[(f64, f64)])]) -> String {
    let (w, ph, pad) = (720.0, 150.0, 50.0);
    let h = pad + series.len() as f64 * (ph + 30.0);
    let t_end = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)).fold(1e-9, f64::max);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{pad}\" y=\"24\" font-size=\"15\">{title}</text>\n"
    );
    for (i, (name, pts)) in series.iter().enumerate() {
        let top = pad + i as f64 * (ph + 30.0);
        let (lo, hi) = pts.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let (lo, hi) = if pts.is_empty() { (0.0, 1.0) } else { (lo.min(0.0), hi.max(lo + 1e-9)) };
        let x = |t: f64| pad + t / t_end * (w - 2.0 * pad);
        let y = |v: f64| top + ph - (v - lo) / (hi - lo) * ph;
        let line: Vec<String> = pts.iter().map(|p| format!("{:.1},{:.1}", x(p.0), y(p.1))).collect();
        // A few points (a sweep, not a time series) get marks.
        if pts.len() <= 16 {
            for p in pts.iter() {
                svg.push_str(&format!(
                    "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"#b03030\"/>\n",
                    x(p.0),
                    y(p.1)
                ));
            }
        }
        svg.push_str(&format!(
            "<rect x=\"{pad}\" y=\"{top}\" width=\"{}\" height=\"{ph}\" fill=\"none\" stroke=\"#999\"/>\n<polyline fill=\"none\" stroke=\"#b03030\" stroke-width=\"1.5\" points=\"{}\"/>\n<text x=\"{}\" y=\"{}\">{name}: {lo:.0} to {hi:.0} (axis), over 0 to {t_end:.0} {x_unit}</text>\n",
            w - 2.0 * pad,
            line.join(" "),
            pad,
            top + ph + 16.0
        ));
    }
    svg.push_str("</svg>\n");
    svg
}

/// A soak run's JSON (as `--soak --json` writes it) as a Markdown paragraph and table: the
/// load, what the server held, and each resource's range and drift (its last minute's mean
/// over its second minute's).
pub fn soak_markdown(v: &serde_json::Value) -> String {
    let r = &v["report"];
    let f = |x: &serde_json::Value| x.as_f64().unwrap_or(f64::NAN);
    let samples = v["samples"].as_array().cloned().unwrap_or_default();
    let range = |k: &str, scale: f64| {
        let xs: Vec<f64> = samples.iter().map(|s| f(&s[k]) / scale).collect();
        let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let d = &v["drift_last_over_second_minute"];
    let mut md = format!(
        "Soak: `relit-loadtest --soak` against its own `relit serve` for {:.0} s, {} sessions offered at {} Hz ({} admitted, {} opens refused and retried every 200 ms), {:.2} frames/s, p50 / p99 {:.1} / {:.1} ms, {} errors. The server process sampled every 5 s ({} samples):\n\n| resource | min | max | last minute / second minute |\n|---|---|---|---|\n",
        f(&r["seconds"]),
        r["sessions"],
        r["rate_hz"],
        r["admitted"],
        r["refused_opens"],
        f(&r["throughput_fps"]),
        f(&r["latency_ms_p50"]),
        f(&r["latency_ms_p99"]),
        r["errors"],
        samples.len()
    );
    for (name, key, scale, drift) in [
        ("RSS, MiB", "rss_bytes", 1048576.0, "rss"),
        ("open descriptors", "open_fds", 1.0, "open_fds"),
        ("threads", "threads", 1.0, "threads"),
    ] {
        let (lo, hi) = range(key, scale);
        md.push_str(&format!("| {name} | {lo:.0} | {hi:.0} | {:.3}× |\n", f(&d[drift])));
    }
    md
}
