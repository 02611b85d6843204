//! `relit serve`: the flags, their bounds, and the service they start.

use super::load_subject;
use crate::subject::Subject;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args, Debug, Clone)]
pub struct ServeArgs {
    #[arg(long, env = "RELIT_LISTEN", default_value = "127.0.0.1:50051")]
    pub listen: std::net::SocketAddr,
    /// Prometheus metrics address ("off" to disable).
    #[arg(long, env = "RELIT_METRICS_LISTEN", default_value = "127.0.0.1:9464")]
    pub metrics_listen: String,
    /// Serve the browser viewer here: its page at http://ADDR/ and the same services over
    /// gRPC-Web (README, "See it in a browser"). Off unless given.
    #[arg(long, env = "RELIT_WEB_LISTEN")]
    pub web_listen: Option<std::net::SocketAddr>,
    /// A `Host` name (or host:port) the web listener answers to besides its own address
    /// (repeatable; requests naming any other are refused, against DNS rebinding).
    #[arg(long)]
    pub web_allowed_host: Vec<String>,
    #[arg(long, env = "RELIT_MAX_SESSIONS", default_value_t = 16)]
    pub max_sessions: usize,
    /// Most sessions one client (peer address) may hold open at once; more are refused
    /// RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_SESSIONS_PER_CLIENT", default_value_t = 8,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub max_sessions_per_client: u32,
    /// Close a stream that sends no message for this many seconds (DEADLINE_EXCEEDED),
    /// freeing its session slot.
    #[arg(long, env = "RELIT_IDLE_TIMEOUT_S", default_value_t = 10.0)]
    pub idle_timeout_s: f64,
    /// Admit streams while their frame rates (OpenSession.fps) × measured worker time per
    /// frame fit this share of the workers; beyond it `open` gets RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_LOAD", default_value_t = 0.85)]
    pub max_load: f64,
    /// Most memory one envmap upload's decode may hold (the decoder's buffer plus the kept
    /// map, checked from the header before anything is allocated), MiB.
    #[arg(long, env = "RELIT_DECODE_BUDGET_MIB", default_value_t = 512)]
    pub decode_budget_mib: usize,
    /// Envmap decodes running at once; more uploads wait up to 10 s for a turn, then get
    /// RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_DECODES", default_value_t = 2)]
    pub max_decodes: usize,
    /// Most memory the uploaded envmaps kept for sessions may hold (oldest evicted first), MiB.
    #[arg(long, env = "RELIT_UPLOAD_CACHE_MIB", default_value_t = 256)]
    pub upload_cache_mib: usize,
    /// Texels per second one client's envmap uploads may decode: each client may decode one
    /// largest map (16384×8192) at once, then this many texels a second (a map already kept
    /// costs nothing); beyond it an upload gets RESOURCE_EXHAUSTED saying when to retry.
    #[arg(long, env = "RELIT_UPLOAD_TEXELS_PER_S", default_value_t = 1e6)]
    pub upload_texels_per_s: f64,
    /// Most MiB one reply may carry: a session whose views (or texture) could exceed it is
    /// refused at `open` with RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_REPLY_MIB", default_value_t = 64)]
    pub max_reply_mib: usize,
    /// Concurrent HTTP/2 streams per connection.
    #[arg(long, env = "RELIT_MAX_STREAMS_PER_CONNECTION", default_value_t = 32)]
    pub max_streams_per_connection: u32,
    /// Connections open at once per listener (more wait in the listen backlog).
    #[arg(long, env = "RELIT_MAX_CONNECTIONS", default_value_t = 256)]
    pub max_connections: usize,
    /// HTTP/2 and TCP keep-alive interval, seconds (a peer that does not answer a ping
    /// within 20 s is dropped).
    #[arg(long, env = "RELIT_KEEPALIVE_S", default_value_t = 30.0)]
    pub keepalive_s: f64,
    /// Deadline of a call's handler (a unary call's whole run; a stream's open), seconds.
    #[arg(long, env = "RELIT_REQUEST_TIMEOUT_S", default_value_t = 60.0)]
    pub request_timeout_s: f64,
    /// Subject bundles to serve besides the embedded default (directories).
    #[arg(long)]
    pub subject: Vec<PathBuf>,
    /// A directory whose every sub-directory is a subject bundle to serve.
    #[arg(long, env = "RELIT_SUBJECTS_DIR")]
    pub subjects_dir: Option<PathBuf>,
    /// Require `authorization: Bearer TOKEN`.
    #[arg(long, env = "RELIT_TOKEN")]
    pub token: Option<String>,
    /// Serve without a token on a non-loopback address (refused otherwise: anyone who can
    /// reach the port could use the service).
    #[arg(long, env = "RELIT_ALLOW_UNAUTHENTICATED")]
    pub allow_unauthenticated: bool,
    /// Where render jobs and results persist (default: <temp dir>/relit-jobs).
    #[arg(long, env = "RELIT_JOB_DIR")]
    pub job_dir: Option<PathBuf>,
    /// Most teacher/reference jobs queued or running at once (RESOURCE_EXHAUSTED beyond).
    #[arg(long, env = "RELIT_MAX_JOBS", default_value_t = 64)]
    pub max_jobs: usize,
    /// Remove finished, failed and cancelled jobs' folders this long after they end.
    #[arg(long, env = "RELIT_JOB_RETENTION_S", default_value_t = 604_800.0)]
    pub job_retention_s: f64,
    /// Keep at most this many ended jobs (the oldest ended are removed first).
    #[arg(long, env = "RELIT_JOB_RETENTION_COUNT", default_value_t = 256)]
    pub job_retention_count: usize,
    /// Keep at most this many MiB of ended jobs' results (the oldest ended are removed first).
    #[arg(long, env = "RELIT_JOB_RETENTION_MIB", default_value_t = 4096)]
    pub job_retention_mib: u64,
    /// TLS certificate chain (PEM); with --tls-key the server speaks TLS (on the gRPC
    /// listener and the web viewer's).
    #[arg(long, env = "RELIT_TLS_CERT", requires = "tls_key")]
    pub tls_cert: Option<PathBuf>,
    /// TLS private key (PEM).
    #[arg(long, env = "RELIT_TLS_KEY", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// CPU worker threads, each with its own share of the cores (with `--device gpu`, or
    /// `auto` on a hardware adapter, one GPU worker serves instead).
    #[arg(long, env = "RELIT_WORKERS", default_value_t = 1)]
    pub workers: usize,
    /// CPU threads per worker (0: the cores shared evenly).
    #[arg(long, env = "RELIT_THREADS_PER_WORKER", default_value_t = 0)]
    pub threads_per_worker: usize,
    /// Most frames batched through the decoder together (1: no batching).
    #[arg(long, env = "RELIT_MAX_BATCH", default_value_t = 8)]
    pub max_batch: usize,
    /// Longest a frame waits for others to join its batch, milliseconds.
    #[arg(long, env = "RELIT_MAX_QUEUE_DELAY_MS", default_value_t = 2.0)]
    pub max_queue_delay_ms: f64,
    /// Most frames queued in the pool; unary renders past it get RESOURCE_EXHAUSTED.
    #[arg(long, env = "RELIT_MAX_QUEUE", default_value_t = 64)]
    pub max_queue: usize,
    /// cpu, gpu (a GPU worker on the adapter `RELIT_ADAPTER` picks; fails if none opens)
    /// or auto (a hardware GPU if one opens, CPU workers otherwise: a software adapter is
    /// slower than the CPU path).
    #[arg(long, env = "RELIT_DEVICE", default_value = "auto")]
    pub device: String,
}

/// Check every flag against its bound (naming the flag and the value), load the subjects and
/// serve until stopped.
pub fn run(a: &ServeArgs) -> Result<()> {
    // Logs (tracing) on stderr, filtered by RELIT_LOG (default: info).
    let filter = tracing_subscriber::EnvFilter::try_from_env("RELIT_LOG").unwrap_or_else(|_| "info".into());
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
    let mut dirs = a.subject.clone();
    if let Some(root) = &a.subjects_dir {
        let mut found: Vec<PathBuf> = std::fs::read_dir(root)
            .with_context(|| format!("`subjects-dir` {}", root.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("subject.json").is_file())
            .collect();
        found.sort();
        dirs.extend(found);
    }
    let mut subjects = vec![Arc::new(Subject::default_subject())];
    for d in &dirs {
        let s = load_subject(Some(d))?;
        if subjects.iter().any(|x| x.name == s.name) {
            bail!("subject {} ({}) has the same name as one already loaded", s.name, d.display());
        }
        subjects.push(Arc::new(s));
    }
    let metrics =
        if a.metrics_listen == "off" { None } else { Some(a.metrics_listen.parse().context("`metrics-listen`")?) };
    if !(0.0..=1000.0).contains(&a.max_queue_delay_ms) {
        bail!("`max-queue-delay-ms` must be in 0..=1000, got {}", a.max_queue_delay_ms);
    }
    let tls = match (&a.tls_cert, &a.tls_key) {
        (Some(c), Some(k)) => Some((
            std::fs::read(c).with_context(|| format!("`tls-cert` {}", c.display()))?,
            std::fs::read(k).with_context(|| format!("`tls-key` {}", k.display()))?,
        )),
        _ => None,
    };
    let job_dir = a.job_dir.clone().unwrap_or_else(|| std::env::temp_dir().join("relit-jobs"));
    if a.max_jobs == 0 || !(a.job_retention_s >= 0.0 && a.job_retention_s <= 3.2e7) {
        bail!(
            "`max-jobs` must be > 0 and `job-retention-s` in 0..=3.2e7, got {} and {}",
            a.max_jobs,
            a.job_retention_s
        );
    }
    if !(a.idle_timeout_s > 0.0 && a.idle_timeout_s <= 86_400.0) {
        bail!("`idle-timeout-s` must be in (0, 86400], got {}", a.idle_timeout_s);
    }
    if !(a.max_load > 0.0 && a.max_load <= 16.0) {
        bail!("`max-load` must be in (0, 16] (a share of the workers), got {}", a.max_load);
    }
    if a.token.as_deref().is_none_or(str::is_empty) && !a.allow_unauthenticated {
        let open = [("listen", Some(a.listen)), ("web-listen", a.web_listen)];
        if let Some((field, addr)) = open.iter().find_map(|(f, x)| x.filter(|x| !x.ip().is_loopback()).map(|x| (f, x)))
        {
            bail!(
                "`{field}` {addr} is not a loopback address and no `--token` (RELIT_TOKEN) is set: anyone who \
                 reaches it could use the service; set a token, or pass --allow-unauthenticated \
                 (RELIT_ALLOW_UNAUTHENTICATED=true) to serve without one"
            );
        }
    }
    if !(1..=65_536).contains(&a.decode_budget_mib) {
        bail!("`decode-budget-mib` must be in 1..=65536, got {}", a.decode_budget_mib);
    }
    if !(1..=64).contains(&a.max_decodes) {
        bail!("`max-decodes` must be in 1..=64, got {}", a.max_decodes);
    }
    if !(1..=65_536).contains(&a.upload_cache_mib) {
        bail!("`upload-cache-mib` must be in 1..=65536, got {}", a.upload_cache_mib);
    }
    if !(1e3..=1e12).contains(&a.upload_texels_per_s) {
        bail!("`upload-texels-per-s` must be in 1e3..=1e12, got {}", a.upload_texels_per_s);
    }
    if !(1..=4096).contains(&a.max_reply_mib) {
        bail!("`max-reply-mib` must be in 1..=4096, got {}", a.max_reply_mib);
    }
    if !(1..=10_000).contains(&a.max_streams_per_connection) || !(1..=100_000).contains(&a.max_connections) {
        bail!(
            "`max-streams-per-connection` must be in 1..=10000 and `max-connections` in 1..=100000, got {} and {}",
            a.max_streams_per_connection,
            a.max_connections
        );
    }
    for (field, v) in [("keepalive-s", a.keepalive_s), ("request-timeout-s", a.request_timeout_s)] {
        if !(1.0..=86_400.0).contains(&v) {
            bail!("`{field}` must be in 1..=86400 seconds, got {v}");
        }
    }
    let config = crate::server::Config {
        web_allowed_hosts: a.web_allowed_host.clone(),
        max_reply_bytes: a.max_reply_mib << 20,
        max_streams_per_connection: a.max_streams_per_connection,
        max_connections: a.max_connections,
        keepalive: std::time::Duration::from_secs_f64(a.keepalive_s),
        request_timeout: std::time::Duration::from_secs_f64(a.request_timeout_s),
        decode_budget_bytes: a.decode_budget_mib << 20,
        max_decodes: a.max_decodes,
        upload_cache_bytes: a.upload_cache_mib << 20,
        upload_texels_per_s: a.upload_texels_per_s,
        idle_timeout: std::time::Duration::from_secs_f64(a.idle_timeout_s),
        max_load: a.max_load,
        max_sessions: a.max_sessions,
        max_sessions_per_client: a.max_sessions_per_client as usize,
        token: a.token.clone(),
        job_dir: Some(job_dir),
        job_limits: crate::server::jobs::JobLimits {
            max_jobs: a.max_jobs,
            retention: std::time::Duration::from_secs_f64(a.job_retention_s),
            retention_count: a.job_retention_count,
            retention_bytes: a.job_retention_mib << 20,
        },
        tls,
        pool: crate::server::pool::PoolConfig {
            workers: a.workers,
            threads_per_worker: a.threads_per_worker,
            max_batch: a.max_batch,
            max_queue_delay: std::time::Duration::from_secs_f64(a.max_queue_delay_ms / 1000.0),
            max_queue: a.max_queue,
            device: a.device.clone(),
            inject_panics: None,
            inject_worker_exit: None,
        },
        ..Default::default()
    };
    config.pool.validate().map_err(anyhow::Error::msg)?;
    let rt = tokio::runtime::Runtime::new()?;
    Ok(rt.block_on(crate::server::serve(a.listen, metrics, a.web_listen, subjects, config))?)
}
