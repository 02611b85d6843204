//! A soak under abuse: honest sessions beside clients that try to buy big costs with small
//! requests, against a `relit serve` of its own, with the server process sampled.
//!
//! The abusers are the probes of the service's hardening issue, run in loops at fixed
//! rates: decompression-bomb uploads, calls to unknown gRPC methods and web paths (metric
//! label floods), sessions that open at a near-zero frame rate and then send only empty
//! messages (the door-lockers), sessions that never read their replies, opens that ask for
//! a large procedural envmap each under a new spec (validation work), and job
//! submit-and-cancel pairs (the job store). Beside them: a health probe every 250 ms, the
//! metrics endpoint scraped every 30 s, and the honest sessions, reopened every
//! `segment_s` so that admission is exercised all along, not only at the start.
//!
//! What it reports: the honest sessions' latency against the same sessions alone on a
//! fresh server just before, the server's resident memory against a stated bound, whether
//! the process lived, the health probe's latency, the metric series count over time, the
//! job directory's size, and each abuser's outcomes by gRPC code.

use crate::{proc_sample, Config, ProcSample, Report, ServerOptions, Spawned, Tally};
use anyhow::Context;
use relit_client::proto::{self, relit_client::RelitClient, stream_request::Msg, StreamRequest};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

/// The abusers' rates and the run's bounds.
#[derive(Clone, Debug, Serialize)]
pub struct AbuseConfig {
    /// Length of the abuse phase (the honest sessions run alone for `lone_s` before it, on a
    /// fresh server of their own).
    pub seconds: f64,
    pub lone_s: f64,
    /// The honest sessions close and reopen this often.
    pub segment_s: f64,
    /// Each abuser at a period of 0 is left out.
    ///
    /// One decompression bomb (a 147 KiB PNG of 16384×8192 grey texels, each upload made
    /// distinct by a text chunk so the SHA-256 dedup does not absorb it) every this many s.
    pub bomb_every_s: f64,
    /// One call to an unknown gRPC method and one GET of an unknown web path every this
    /// many ms, each under a new name.
    pub unknown_every_ms: f64,
    /// Sessions held open at `fps` 0.001 that send only empty messages every 3 s; each is
    /// reopened when the server closes it.
    pub silent_sessions: usize,
    /// Sessions that send frames at 2 Hz (asking 1) and never read a reply (RAW replies, to
    /// fill the transport's window sooner); each reopened when closed.
    pub slow_readers: usize,
    /// The slow readers' view, pixels square (RAW replies of 4 bytes a pixel).
    pub slow_reader_size: u32,
    /// How long a slow reader reads nothing before it looks at what ended its stream (more
    /// than the server's idle timeout, which is what should end it).
    pub slow_read_s: f64,
    /// One open asking for a large procedural sky under a spec not asked before, every this
    /// many s: alternately `res=4096` (past the wire's bound) and `res=1024` (the largest it
    /// builds).
    pub preset_every_s: f64,
    /// One job submitted and at once cancelled every this many s.
    pub job_every_s: f64,
    /// The resident memory the server must stay under, MiB.
    pub rss_bound_mib: f64,
    /// The honest sessions' p99 may be at most this many times the lone run's.
    pub p99_bound: f64,
}

impl Default for AbuseConfig {
    fn default() -> Self {
        AbuseConfig {
            seconds: 600.0,
            lone_s: 30.0,
            segment_s: 60.0,
            bomb_every_s: 10.0,
            unknown_every_ms: 100.0,
            silent_sessions: 4,
            slow_readers: 1,
            slow_reader_size: 128,
            slow_read_s: 30.0,
            preset_every_s: 2.0,
            job_every_s: 1.0,
            rss_bound_mib: 1024.0,
            p99_bound: 1.5,
        }
    }
}

impl AbuseConfig {
    /// The abusers' names, as `only` takes them.
    pub const NAMES: [&'static str; 6] = ["bomb", "unknown", "silent", "slow", "preset", "job"];

    /// This configuration with only the named abusers left in (each of [`Self::NAMES`], or
    /// `none`: the honest load alone, twice).
    pub fn only(mut self, names: &[String]) -> anyhow::Result<AbuseConfig> {
        if let Some(bad) = names.iter().find(|n| *n != "none" && !Self::NAMES.contains(&n.as_str())) {
            anyhow::bail!("`abusers` must name only none or {}, got {bad:?}", Self::NAMES.join(", "));
        }
        let on = |n: &str| names.iter().any(|m| m == n);
        if !on("bomb") {
            self.bomb_every_s = 0.0;
        }
        if !on("unknown") {
            self.unknown_every_ms = 0.0;
        }
        if !on("silent") {
            self.silent_sessions = 0;
        }
        if !on("slow") {
            self.slow_readers = 0;
        }
        if !on("preset") {
            self.preset_every_s = 0.0;
        }
        if !on("job") {
            self.job_every_s = 0.0;
        }
        Ok(self)
    }
}

/// Outcomes of one abuser: each attempt counted under its gRPC code (or HTTP status, or
/// what else ended it).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Outcomes {
    pub attempts: u64,
    pub by_outcome: BTreeMap<String, u64>,
}

type Shared = Arc<Mutex<BTreeMap<&'static str, Outcomes>>>;

fn count(tally: &Shared, abuser: &'static str, outcome: impl Into<String>) {
    let mut t = tally.lock().unwrap();
    let o = t.entry(abuser).or_default();
    o.attempts += 1;
    *o.by_outcome.entry(outcome.into()).or_default() += 1;
}

fn code(s: &tonic::Status) -> String {
    format!("{:?}", s.code())
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Probe {
    pub probes: u64,
    pub failures: u64,
    pub latency_ms_p50: f64,
    pub latency_ms_p99: f64,
    pub latency_ms_max: f64,
}

#[derive(Debug, Serialize)]
pub struct AbuseReport {
    pub config: AbuseConfig,
    /// The honest sessions alone, on a fresh server.
    pub lone: Report,
    /// The same sessions under abuse, over every segment.
    pub honest: Report,
    pub p99_over_lone: f64,
    pub rss_max_mib: f64,
    pub rss_end_mib: f64,
    /// None: the server was still running at the end.
    pub server_exit: Option<String>,
    pub health: Probe,
    /// Series on /metrics at the start of the abuse, the most seen, and at the end.
    pub metric_series: [usize; 3],
    /// Entries in the job directory at the end.
    pub job_dir_entries: usize,
    /// Sessions the server refused, by its metric's reason (everyone's: honest and abusers).
    pub refused_by_reason: BTreeMap<String, u64>,
    pub abusers: BTreeMap<&'static str, Outcomes>,
    pub samples: Vec<ProcSample>,
    /// Every bound held: p99 within `p99_bound`, RSS under its bound, the server alive, no
    /// health probe failed, every abuser answered as the limits say.
    pub held: bool,
    /// What did not hold, in words.
    pub broken: Vec<String>,
}

/// A PNG of `w`×`h` 8-bit grey texels (all 0: deflate shrinks it ~1000×), with `tag` in a
/// text chunk after the header so that each upload hashes differently.
pub fn bomb_png(w: u32, h: u32) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, w, h);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Eight);
        e.set_compression(png::Compression::High);
        let mut wr = e.write_header()?;
        let mut sw = wr.stream_writer()?;
        let row = vec![0u8; w as usize];
        for _ in 0..h {
            std::io::Write::write_all(&mut sw, &row)?;
        }
        sw.finish()?;
    }
    Ok(out)
}

/// `png` with a tEXt chunk carrying `tag` after its IHDR chunk (8-byte signature, then IHDR
/// of 13 bytes data: 25 bytes in all).
fn tagged(png: &[u8], tag: u64) -> Vec<u8> {
    let mut data = b"Comment\0".to_vec();
    data.extend_from_slice(tag.to_string().as_bytes());
    let mut chunk = (data.len() as u32).to_be_bytes().to_vec();
    let mut typed = b"tEXt".to_vec();
    typed.extend_from_slice(&data);
    chunk.extend_from_slice(&typed);
    chunk.extend_from_slice(&crc32(&typed).to_be_bytes());
    let at = 8 + 25;
    [&png[..at], &chunk[..], &png[at..]].concat()
}

/// CRC-32 (IEEE), as PNG chunks carry it.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

/// One HTTP/1.1 request on a fresh connection; the status code and the body.
async fn http(addr: &str, method: &str, path: &str) -> std::io::Result<(u16, String)> {
    let mut s = tokio::net::TcpStream::connect(addr).await?;
    let req = format!("{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Length: 0\r\n\r\n");
    s.write_all(req.as_bytes()).await?;
    let mut buf = Vec::new();
    tokio::time::timeout(Duration::from_secs(10), s.read_to_end(&mut buf)).await??;
    let text = String::from_utf8_lossy(&buf).into_owned();
    let status = text.split_whitespace().nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = text.split_once("\r\n\r\n").map_or(String::new(), |(_, b)| b.to_string());
    Ok((status, body))
}

/// Series on a Prometheus text page: its sample lines.
pub fn series(page: &str) -> usize {
    page.lines().filter(|l| !l.is_empty() && !l.starts_with('#')).count()
}

async fn scrape(metrics: &str) -> Option<usize> {
    page(metrics).await.map(|p| series(&p))
}

async fn page(metrics: &str) -> Option<String> {
    match http(metrics, "GET", "/metrics").await {
        Ok((200, body)) => Some(body),
        _ => None,
    }
}

/// `relit_sessions_refused_total` by reason, from a metrics page.
pub fn refusals(page: &str) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for l in page.lines().filter(|l| l.starts_with("relit_sessions_refused_total{")) {
        let reason = l.split("reason=\"").nth(1).and_then(|r| r.split('"').next());
        let n = l.rsplit(' ').next().and_then(|v| v.parse::<f64>().ok());
        if let (Some(r), Some(n)) = (reason, n) {
            *out.entry(r.to_string()).or_default() += n as u64;
        }
    }
    out
}

async fn every(period: Duration, end: Instant, mut f: impl FnMut(u64) -> tokio::task::JoinHandle<()>) {
    let t0 = tokio::time::Instant::now();
    let mut k = 0u64;
    let mut running = Vec::new();
    while Instant::now() < end {
        running.push(f(k));
        k += 1;
        tokio::time::sleep_until(t0 + period * k as u32).await;
        running.retain(|h: &tokio::task::JoinHandle<()>| !h.is_finished());
    }
    for h in running {
        let _ = h.await;
    }
}

fn open_request(
    open: proto::OpenSession,
) -> (tokio::sync::mpsc::Sender<StreamRequest>, tonic::Request<tokio_stream::wrappers::ReceiverStream<StreamRequest>>) {
    let (tx, rx) = tokio::sync::mpsc::channel(16);
    tx.try_send(StreamRequest { msg: Some(Msg::Open(open)) }).expect("a fresh channel has room");
    (tx, tonic::Request::new(tokio_stream::wrappers::ReceiverStream::new(rx)))
}

/// Read a stream to its end; what ended it.
async fn drain(mut s: tonic::Streaming<proto::StreamReply>, most: Duration) -> String {
    let end = tokio::time::Instant::now() + most;
    loop {
        match tokio::time::timeout_at(end, s.message()).await {
            Ok(Ok(Some(_))) => {}
            Ok(Ok(None)) => return "ended".into(),
            Ok(Err(st)) => return code(&st),
            Err(_) => return "still open".into(),
        }
    }
}

/// Run the abuse: `honest` alone on a fresh server for `a.lone_s`, then on another fresh
/// server for `a.seconds` beside the abusers.
pub async fn abuse_spawned(honest: &Config, o: &ServerOptions, a: &AbuseConfig) -> anyhow::Result<AbuseReport> {
    let lone = {
        let s = Spawned::start(o).await?;
        crate::run(&Config { server: s.addr.clone(), seconds: a.lone_s, ..honest.clone() }).await
    };
    let jobs = std::env::temp_dir().join(format!("relit-abuse-jobs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&jobs);
    let mut o = o.clone();
    o.metrics_and_web = true;
    o.extra.extend(["--job-dir".into(), jobs.display().to_string()]);
    let mut server = Spawned::start(&o).await?;
    let (addr, pid) = (server.addr.clone(), server.pid());
    let metrics = server.metrics_addr.clone().context("metrics listener")?;
    let web = server.web_addr.clone().context("web listener")?;
    let ch = tonic::transport::Channel::from_shared(addr.clone())?.connect().await?;
    let t0 = Instant::now();
    let end = t0 + Duration::from_secs_f64(a.seconds);
    let tally: Shared = Arc::default();
    let series0 = scrape(&metrics).await.unwrap_or(0);
    let series_max = Arc::new(Mutex::new(series0));

    let mut tasks = Vec::new();
    // Resources every 5 s.
    let samples: Arc<Mutex<Vec<ProcSample>>> = Arc::default();
    tasks.push(tokio::spawn({
        let samples = samples.clone();
        every(Duration::from_secs(5), end, move |_| {
            samples.lock().unwrap().push(proc_sample(pid, t0.elapsed().as_secs_f64()));
            tokio::spawn(async {})
        })
    }));
    // Metric series every 30 s.
    tasks.push(tokio::spawn({
        let (metrics, series_max) = (metrics.clone(), series_max.clone());
        every(Duration::from_secs(30), end, move |_| {
            let (metrics, series_max) = (metrics.clone(), series_max.clone());
            tokio::spawn(async move {
                if let Some(n) = scrape(&metrics).await {
                    let mut m = series_max.lock().unwrap();
                    *m = (*m).max(n);
                }
            })
        })
    }));
    // Health every 250 ms, on a channel of its own.
    let health: Arc<Mutex<(hdrhistogram::Histogram<u64>, u64)>> =
        Arc::new(Mutex::new((hdrhistogram::Histogram::new_with_bounds(1, 600_000_000, 3)?, 0)));
    tasks.push(tokio::spawn({
        let (health, hch) = (health.clone(), tonic::transport::Channel::from_shared(addr.clone())?.connect().await?);
        every(Duration::from_millis(250), end, move |_| {
            let (health, hch) = (health.clone(), hch.clone());
            tokio::spawn(async move {
                let mut h = tonic_health::pb::health_client::HealthClient::new(hch);
                let t = Instant::now();
                let req = tonic_health::pb::HealthCheckRequest { service: "relit.v1.Relit".into() };
                let ok = matches!(
                    tokio::time::timeout(Duration::from_secs(5), h.check(req)).await,
                    Ok(Ok(r)) if r.get_ref().status == tonic_health::pb::health_check_response::ServingStatus::Serving as i32
                );
                let mut g = health.lock().unwrap();
                if ok {
                    let _ = g.0.record(t.elapsed().as_micros().max(1) as u64);
                } else {
                    g.1 += 1;
                }
            })
        })
    }));
    // Decompression bombs.
    if a.bomb_every_s > 0.0 {
        let bomb = Arc::new(bomb_png(16384, 8192)?);
        tasks.push(tokio::spawn({
            let (ch, tally, bomb) = (ch.clone(), tally.clone(), bomb.clone());
            every(Duration::from_secs_f64(a.bomb_every_s), end, move |k| {
                let (ch, tally, bomb) = (ch.clone(), tally.clone(), bomb.clone());
                tokio::spawn(async move {
                    let png = tagged(&bomb, k);
                    let chunks: Vec<proto::EnvmapChunk> = png
                        .chunks(64 << 10)
                        .enumerate()
                        .map(|(i, c)| proto::EnvmapChunk {
                            format: if i == 0 { "png".into() } else { String::new() },
                            data: c.to_vec(),
                        })
                        .collect();
                    let r = RelitClient::new(ch).upload_envmap(tokio_stream::iter(chunks)).await;
                    let outcome = match r {
                        Ok(r) if r.get_ref().width <= 1024 && r.get_ref().height <= 512 => {
                            "OK, kept ≤ 1024×512".to_string()
                        }
                        Ok(r) => format!("OK, kept {}×{}", r.get_ref().width, r.get_ref().height),
                        Err(s) => code(&s),
                    };
                    count(&tally, "bomb upload", outcome);
                })
            })
        }));
    }
    // Unknown gRPC methods and web paths, each under a new name.
    if a.unknown_every_ms > 0.0 {
        tasks.push(tokio::spawn({
        let (ch, tally, web) = (ch.clone(), tally.clone(), web.clone());
        every(Duration::from_secs_f64(a.unknown_every_ms / 1000.0), end, move |k| {
            let (ch, tally, web) = (ch.clone(), tally.clone(), web.clone());
            tokio::spawn(async move {
                let mut g = tonic::client::Grpc::new(ch);
                let outcome = match g.ready().await {
                    Ok(()) => {
                        let path = tonic::codegen::http::uri::PathAndQuery::from_maybe_shared(format!(
                            "/abuse.n{k}.Service{k}/Method{k}"
                        ))
                        .expect("a path");
                        let req = tonic::Request::new(proto::ListSubjectsRequest::default());
                        let codec = tonic_prost::ProstCodec::<proto::ListSubjectsRequest, proto::ListSubjectsReply>::default();
                        match g.unary(req, path, codec).await {
                            Ok(_) => "OK".into(),
                            Err(s) => code(&s),
                        }
                    }
                    Err(e) => format!("transport: {e}"),
                };
                count(&tally, "unknown gRPC method", outcome);
                let outcome = match http(&web, "GET", &format!("/unknown-{k}/x{k}")).await {
                    Ok((s, _)) => format!("HTTP {s}"),
                    Err(e) => format!("io: {}", e.kind()),
                };
                count(&tally, "unknown web path", outcome);
            })
        })
    }));
    }
    // Door-lockers: open at fps 0.001, then only empty messages every 3 s.
    for id in 0..a.silent_sessions {
        let (ch, tally, size) = (ch.clone(), tally.clone(), honest.size);
        tasks.push(tokio::spawn(async move {
            while Instant::now() < end {
                let mut open = relit_client::demo::open(size);
                open.fps = 0.001;
                let (tx, req) = open_request(open);
                let outcome = match RelitClient::new(ch.clone()).stream(req).await {
                    Ok(r) => {
                        let pinger = tokio::spawn(async move {
                            while tx.send(StreamRequest { msg: None }).await.is_ok() && Instant::now() < end {
                                tokio::time::sleep(Duration::from_secs(3)).await;
                            }
                        });
                        let left = end.saturating_duration_since(Instant::now()) + Duration::from_secs(1);
                        let o = drain(r.into_inner(), left).await;
                        pinger.abort();
                        o
                    }
                    Err(s) => {
                        tokio::time::sleep(Duration::from_millis(500)).await;
                        format!("open: {}", code(&s))
                    }
                };
                count(&tally, "silent session", outcome);
                let _ = id;
            }
        }));
    }
    // Clients that never read their replies, on a connection of their own with small
    // HTTP/2 windows so that a few unread replies fill them.
    let small = tonic::transport::Channel::from_shared(addr.clone())?
        .initial_stream_window_size(Some(16 << 10))
        .initial_connection_window_size(Some(64 << 10))
        .connect()
        .await?;
    for id in 0..a.slow_readers {
        // RAW replies (64 KiB each at 128²): the transport's buffers fill after a few.
        let (ch, tally, size, tier) = (small.clone(), tally.clone(), a.slow_reader_size, honest.tier.clone());
        let wait = Duration::from_secs_f64(a.slow_read_s);
        tasks.push(tokio::spawn(async move {
            while Instant::now() + wait < end {
                // Asks 1 fps, sends 2, reads nothing.
                let mut open = relit_client::demo::open(size);
                open.tier = tier.clone();
                open.encoding = proto::Encoding::Raw as i32;
                open.fps = 1.0;
                let (tx, req) = open_request(open);
                let outcome = match RelitClient::new(ch.clone()).stream(req).await {
                    Ok(r) => {
                        let sender = tokio::spawn(async move {
                            for k in 0.. {
                                let f = proto::Frame { seq: k, ..relit_client::demo::frame(k + 100 * id as u64) };
                                if tx.send(StreamRequest { msg: Some(Msg::Frame(f)) }).await.is_err() {
                                    break;
                                }
                                tokio::time::sleep(Duration::from_millis(500)).await;
                            }
                        });
                        // Read nothing for a while, then see what ended it.
                        tokio::time::sleep(wait).await;
                        sender.abort();
                        drain(r.into_inner(), Duration::from_secs(5)).await
                    }
                    Err(s) => {
                        tokio::time::sleep(Duration::from_millis(200)).await;
                        format!("open: {}", code(&s))
                    }
                };
                count(&tally, "slow reader", outcome);
            }
        }));
    }
    // Opens asking for a large procedural envmap, a new spec each time.
    if a.preset_every_s > 0.0 {
        tasks.push(tokio::spawn({
            let (ch, tally, size) = (ch.clone(), tally.clone(), honest.size);
            every(Duration::from_secs_f64(a.preset_every_s), end, move |k| {
                let (ch, tally) = (ch.clone(), tally.clone());
                tokio::spawn(async move {
                    let res = if k % 2 == 0 { 4096 } else { 1024 };
                    let mut open = relit_client::demo::open(size);
                    open.envmap = Some(proto::Envmap {
                        source: Some(proto::envmap::Source::Preset(format!(
                            "sky:res={res},elev={:.3}",
                            (k % 90_000) as f64 / 1000.0
                        ))),
                        yaw_deg: 0.0,
                    });
                    let (tx, req) = open_request(open);
                    let outcome = match RelitClient::new(ch).stream(req).await {
                        Ok(_) => format!("res={res}: OK"),
                        Err(s) => format!("res={res}: {}", code(&s)),
                    };
                    drop(tx);
                    count(&tally, "large preset open", outcome);
                })
            })
        }));
    }
    // Jobs submitted and cancelled at once.
    if a.job_every_s > 0.0 {
        tasks.push(tokio::spawn({
            let (ch, tally) = (ch.clone(), tally.clone());
            every(Duration::from_secs_f64(a.job_every_s), end, move |_| {
                let (ch, tally) = (ch.clone(), tally.clone());
                tokio::spawn(async move {
                    let mut jobs = proto::jobs_client::JobsClient::new(ch);
                    let req = proto::SubmitJobRequest {
                        open: Some(relit_client::demo::open(16)),
                        frame: Some(relit_client::demo::frame(0)),
                        spp: 1,
                        model: "reference".into(),
                        ..Default::default()
                    };
                    let outcome = match jobs.submit(req).await {
                        Ok(j) => match jobs.cancel(proto::JobRef { id: j.into_inner().id }).await {
                            Ok(_) => "submitted, cancelled".to_string(),
                            Err(s) => format!("submitted, cancel {}", code(&s)),
                        },
                        Err(s) => format!("submit {}", code(&s)),
                    };
                    count(&tally, "job submit + cancel", outcome);
                })
            })
        }));
    }
    // The honest sessions, reopened every segment.
    let mut hon = Tally::new(honest);
    while Instant::now() + Duration::from_secs(1) < end {
        let left = end.saturating_duration_since(Instant::now()).as_secs_f64();
        let seg = Config { server: addr.clone(), seconds: a.segment_s.min(left), ..honest.clone() };
        hon.add(&seg).await;
    }
    for t in tasks {
        let _ = t.await;
    }
    let last = page(&metrics).await.unwrap_or_default();
    let (series_end, refused_by_reason) = (series(&last), refusals(&last));
    let mut samples = samples.lock().unwrap().clone();
    samples.push(proc_sample(pid, t0.elapsed().as_secs_f64()));
    let server_exit = server.exited().map(|s| s.to_string());
    drop(server);
    let job_dir_entries = std::fs::read_dir(&jobs).map_or(0, |d| d.count());
    let _ = std::fs::remove_dir_all(&jobs);

    let honest = hon.report();
    let p99_over_lone = honest.latency_ms_p99 / lone.latency_ms_p99.max(1e-9);
    let mib = |b: u64| b as f64 / 1048576.0;
    let rss_max_mib = samples.iter().map(|s| mib(s.rss_bytes)).fold(0.0, f64::max);
    let rss_end_mib = samples.last().map_or(0.0, |s| mib(s.rss_bytes));
    let health = {
        let g = health.lock().unwrap();
        let ms = |q: f64| g.0.value_at_quantile(q) as f64 / 1000.0;
        Probe {
            probes: g.0.len() + g.1,
            failures: g.1,
            latency_ms_p50: ms(0.5),
            latency_ms_p99: ms(0.99),
            latency_ms_max: g.0.max() as f64 / 1000.0,
        }
    };
    let abusers = tally.lock().unwrap().clone();
    let smax = *series_max.lock().unwrap();
    let mut broken = Vec::new();
    if p99_over_lone > a.p99_bound {
        broken.push(format!(
            "honest p99 {:.1} ms is {p99_over_lone:.2}× the lone {:.1} ms (bound {}×)",
            honest.latency_ms_p99, lone.latency_ms_p99, a.p99_bound
        ));
    }
    if rss_max_mib > a.rss_bound_mib {
        broken.push(format!("RSS peaked at {rss_max_mib:.0} MiB (bound {} MiB)", a.rss_bound_mib));
    }
    if let Some(e) = &server_exit {
        broken.push(format!("the server exited: {e}"));
    }
    if health.failures > 0 {
        broken.push(format!("{} of {} health probes failed or took over 5 s", health.failures, health.probes));
    }
    if honest.errors > 0 || honest.sessions_with_frames < honest.sessions {
        broken.push(format!(
            "honest sessions: {} errors, {} of {} got frames",
            honest.errors, honest.sessions_with_frames, honest.sessions
        ));
    }
    let expect: [(&str, bool, &[&str]); 7] = [
        ("bomb upload", a.bomb_every_s > 0.0, &["OK, kept ≤ 1024×512", "ResourceExhausted"]),
        ("unknown gRPC method", a.unknown_every_ms > 0.0, &["Unimplemented"]),
        ("unknown web path", a.unknown_every_ms > 0.0, &["HTTP 404"]),
        ("silent session", a.silent_sessions > 0, &["DeadlineExceeded", "open: ResourceExhausted", "still open"]),
        ("slow reader", a.slow_readers > 0, &["DeadlineExceeded", "open: ResourceExhausted"]),
        (
            "large preset open",
            a.preset_every_s > 0.0,
            &["res=4096: InvalidArgument", "res=1024: OK", "res=1024: ResourceExhausted"],
        ),
        ("job submit + cancel", a.job_every_s > 0.0, &["submitted, cancelled", "submit ResourceExhausted"]),
    ];
    for (name, on, ok) in expect {
        match abusers.get(name) {
            None if on => broken.push(format!("{name}: never ran")),
            None => {}
            Some(o) => {
                for (k, n) in &o.by_outcome {
                    if !ok.contains(&k.as_str()) {
                        broken.push(format!("{name}: {n}× {k:?} (expected one of {ok:?})"));
                    }
                }
            }
        }
    }
    Ok(AbuseReport {
        config: a.clone(),
        lone,
        honest,
        p99_over_lone,
        rss_max_mib,
        rss_end_mib,
        server_exit,
        health,
        metric_series: [series0, smax, series_end],
        job_dir_entries,
        refused_by_reason,
        abusers,
        samples,
        held: broken.is_empty(),
        broken,
    })
}

/// The report as a Markdown paragraph and tables.
pub fn markdown(r: &AbuseReport, honest: &Config) -> String {
    let a = &r.config;
    let mut beside = Vec::new();
    if a.bomb_every_s > 0.0 {
        beside.push(format!("a decompression-bomb upload every {} s", a.bomb_every_s));
    }
    if a.unknown_every_ms > 0.0 {
        beside.push(format!("an unknown gRPC method and an unknown web path every {} ms", a.unknown_every_ms));
    }
    if a.silent_sessions > 0 {
        beside.push(format!("{} sessions at fps 0.001 sending only empty messages", a.silent_sessions));
    }
    if a.slow_readers > 0 {
        beside.push(format!("{} client(s) that never read", a.slow_readers));
    }
    if a.preset_every_s > 0.0 {
        beside.push(format!("an open asking for a new sky, 4096 and 1024 wide in turn, every {} s", a.preset_every_s));
    }
    if a.job_every_s > 0.0 {
        beside.push(format!("a job submitted and cancelled every {} s", a.job_every_s));
    }
    let beside =
        if beside.is_empty() { "no abuser (the honest load alone, twice)".to_string() } else { beside.join(", ") };
    let mut md = format!(
        "Soak under abuse: `relit-loadtest --abuse` against its own `relit serve` (clients and server share the machine's cores) for {:.0} s. Honest load: {} session(s), {} tier, `{}` knobs, {}², poses at {} Hz, {} delivery, reopened every {:.0} s. Beside it: {beside}; health checked every 250 ms.\n\n| measure | alone | under abuse | bound |\n|---|---|---|---|\n",
        r.honest.seconds,
        honest.sessions,
        honest.tier,
        if honest.preset.is_empty() { "default" } else { &honest.preset },
        honest.size,
        honest.rate_hz,
        if honest.texture { "texture" } else { "frame" },
        a.segment_s,
    );
    md.push_str(&format!(
        "| honest p50 / p99 | {:.1} / {:.1} ms | {:.1} / {:.1} ms ({:.2}×) | p99 ≤ {}× alone |\n",
        r.lone.latency_ms_p50,
        r.lone.latency_ms_p99,
        r.honest.latency_ms_p50,
        r.honest.latency_ms_p99,
        r.p99_over_lone,
        a.p99_bound
    ));
    md.push_str(&format!(
        "| honest updates/s per session | {:.1} | {:.1} | |\n| honest opens refused, errors | {}, {} | {}, {} | |\n",
        r.lone.updates_per_s_per_session,
        r.honest.updates_per_s_per_session,
        r.lone.refused_opens,
        r.lone.errors,
        r.honest.refused_opens,
        r.honest.errors
    ));
    md.push_str(&format!(
        "| server RSS, peak / end | | {:.0} / {:.0} MiB | {} MiB |\n| server exited | | {} | no |\n| health p50 / p99 / max, failures | | {:.1} / {:.1} / {:.1} ms, {} of {} | none fail |\n| /metrics series: start, most, end | | {} / {} / {} | |\n| job directory entries at the end | | {} | |\n| sessions refused, by reason (all clients) | | {} | |\n\n",
        r.rss_max_mib,
        r.rss_end_mib,
        a.rss_bound_mib,
        r.server_exit.as_deref().unwrap_or("no"),
        r.health.latency_ms_p50,
        r.health.latency_ms_p99,
        r.health.latency_ms_max,
        r.health.failures,
        r.health.probes,
        r.metric_series[0],
        r.metric_series[1],
        r.metric_series[2],
        r.job_dir_entries,
        r.refused_by_reason.iter().map(|(k, n)| format!("{k}: {n}")).collect::<Vec<_>>().join(", ")
    ));
    md.push_str("| abuser | attempts | outcomes |\n|---|---|---|\n");
    for (name, o) in &r.abusers {
        let outs: Vec<String> = o.by_outcome.iter().map(|(k, n)| format!("{k}: {n}")).collect();
        md.push_str(&format!("| {name} | {} | {} |\n", o.attempts, outs.join(", ")));
    }
    if !r.honest.last_refusal.is_empty() {
        md.push_str(&format!("\nThe last refusal an honest session got: \"{}\"\n", r.honest.last_refusal));
    }
    if r.held {
        md.push_str("\nEvery bound held.\n");
    } else {
        md.push_str(&format!("\nNot held: {}.\n", r.broken.join("; ")));
    }
    md
}
