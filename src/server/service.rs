//! The service itself (`relit::server`'s items, re-exported there): its configuration and
//! state, sessions' streams, the unary render, uploads and subjects, and serving.

use super::{admission, jobs, pool, proto, refusal, session, telemetry, validate, web};
use crate::frame::Prepared;
use crate::subject::{Subject, Tier};
use proto::relit_server::{Relit, RelitServer};
use proto::stream_request::Msg;
use refusal::Refusal;
use std::collections::HashMap;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;
pub use telemetry::metrics_handle;
use tokio::sync::{mpsc, Notify, OnceCell};
use tokio_stream::Stream;
use tonic::{Request, Response, Status, Streaming};

/// Server configuration (flags with env fallbacks live in the CLI).
#[derive(Clone, Debug)]
pub struct Config {
    pub max_sessions: usize,
    /// Most sessions open at once from one client (its peer address: every token holder
    /// shares the one token, so the address is what tells clients apart).
    pub max_sessions_per_client: usize,
    /// Require `authorization: Bearer <token>` when set.
    pub token: Option<String>,
    /// Tiers prepared before the server reports SERVING.
    pub warm_tiers: Vec<Tier>,
    /// Where render jobs and their results persist; None disables the job service.
    pub job_dir: Option<std::path::PathBuf>,
    /// Most jobs queued or running, and how long finished ones are kept.
    pub job_limits: jobs::JobLimits,
    /// TLS: PEM certificate chain and private key; None serves plaintext (h2c).
    pub tls: Option<(Vec<u8>, Vec<u8>)>,
    /// Workers, batching and queue depth.
    pub pool: pool::PoolConfig,
    /// A stream that sends no message for this long is closed (DEADLINE_EXCEEDED) and its
    /// session slot freed.
    pub idle_timeout: std::time::Duration,
    /// Admission: streams are admitted while their frame rates × measured frame costs stay
    /// within this share of the pool's workers (`admission`).
    pub max_load: f64,
    /// Most bytes one envmap upload's decode may hold (`envmap::DecodeLimits`).
    pub decode_budget_bytes: usize,
    /// Envmap decodes at once.
    pub max_decodes: usize,
    /// Most bytes the kept uploads may hold.
    pub upload_cache_bytes: usize,
    /// Texels per second one client's envmap uploads may decode (a bucket that holds one
    /// largest map, 16384×8192, and refills at this rate); uploads already kept cost nothing.
    pub upload_texels_per_s: f64,
    /// Most bytes one reply may carry: a session whose views (or texture) could exceed it is
    /// refused at `open`.
    pub max_reply_bytes: usize,
    /// Transport: HTTP/2 streams per connection, connections at once (more wait in the
    /// listen backlog), keep-alive ping interval (a peer that does not answer within
    /// 20 s is dropped) and the deadline of a unary call.
    pub max_streams_per_connection: u32,
    pub max_connections: usize,
    pub keepalive: std::time::Duration,
    pub request_timeout: std::time::Duration,
    /// Host names (or host:port) the web listener answers to besides its own address.
    pub web_allowed_hosts: Vec<String>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            max_sessions: 16,
            max_sessions_per_client: 8,
            token: None,
            warm_tiers: vec![Tier::Lite],
            job_dir: None,
            job_limits: jobs::JobLimits::default(),
            tls: None,
            pool: pool::PoolConfig::default(),
            idle_timeout: std::time::Duration::from_secs(10),
            max_load: 0.85,
            decode_budget_bytes: 512 << 20,
            max_decodes: 2,
            upload_cache_bytes: 256 << 20,
            upload_texels_per_s: 1e6,
            max_reply_bytes: 64 << 20,
            max_streams_per_connection: 32,
            max_connections: 256,
            keepalive: std::time::Duration::from_secs(30),
            request_timeout: std::time::Duration::from_secs(60),
            web_allowed_hosts: Vec::new(),
        }
    }
}

/// The reply to an upload: the kept map's size and what loading repaired.
fn envmap_ref(sha256: String, env: &crate::envmap::Envmap, rep: &crate::envmap::LoadReport) -> proto::EnvmapRef {
    proto::EnvmapRef {
        sha256,
        width: env.width as u32,
        height: env.height as u32,
        clamped_negative: rep.clamped_negative as u64,
        non_finite: rep.non_finite as u64,
    }
}

type PreparedCell = Arc<OnceCell<Arc<Prepared>>>;

pub struct State {
    pub subjects: Vec<Arc<Subject>>,
    prepared: Mutex<HashMap<(String, Tier), PreparedCell>>,
    sessions: AtomicUsize,
    /// Open sessions per client address (entries leave at 0, so it holds at most
    /// `max_sessions` addresses).
    per_client: Mutex<HashMap<std::net::IpAddr, usize>>,
    config: Config,
    /// Becomes true when the server starts shutting down.
    stopping: tokio::sync::watch::Receiver<bool>,
    pub uploads: validate::Uploads,
    /// Turns for envmap decodes (`Config::max_decodes`).
    decodes: Arc<tokio::sync::Semaphore>,
    /// Each uploading client's decode allowance: (texels left, when), refilled at
    /// `Config::upload_texels_per_s` ([`State::charge_upload`]).
    upload_rate: Mutex<HashMap<std::net::IpAddr, (f64, Instant)>>,
    /// Turns for `open` validations ([`State::VALIDATIONS`]).
    validations: tokio::sync::Semaphore,
    /// Subscribed sessions' request channels by id (`Push` sends their frames there).
    pushed: Mutex<HashMap<String, mpsc::Sender<Result<proto::StreamRequest, Status>>>>,
    pub pool: Arc<pool::Pool>,
    pub admission: Arc<admission::Admission>,
}

impl State {
    pub fn new(
        subjects: Vec<Arc<Subject>>,
        config: Config,
        stopping: tokio::sync::watch::Receiver<bool>,
    ) -> Result<Arc<State>, pool::PoolError> {
        let pool = Arc::new(pool::Pool::new(config.pool.clone())?);
        let admission = admission::Admission::new(pool.workers(), config.max_load);
        let uploads = validate::Uploads::new(config.upload_cache_bytes);
        let decodes = Arc::new(tokio::sync::Semaphore::new(config.max_decodes));
        Ok(Arc::new(State {
            admission,
            subjects,
            prepared: Mutex::new(HashMap::new()),
            sessions: AtomicUsize::new(0),
            per_client: Default::default(),
            upload_rate: Default::default(),
            config,
            stopping,
            uploads,
            decodes,
            validations: tokio::sync::Semaphore::new(State::VALIDATIONS),
            pushed: Default::default(),
            pool,
        }))
    }

    /// Decode an uploaded envmap (`format`: exr, hdr, png or jpg) off the async threads,
    /// within the decode budget and at most `max_decodes` at once, and keep it (at most
    /// 1024×512, area-averaged) under the SHA-256 of its bytes. Bytes already kept are not
    /// decoded again.
    pub async fn upload(
        &self,
        format: String,
        bytes: Vec<u8>,
        client: Option<std::net::IpAddr>,
    ) -> Result<proto::EnvmapRef, Status> {
        let format = match format.as_str() {
            "exr" | "hdr" | "png" | "jpg" | "jpeg" => format,
            f => {
                return Err(Refusal::InvalidArgument.status(format!("`format` must be exr, hdr, png or jpg, got {f:?}")))
            }
        };
        let sha: String = sha2::Digest::finalize(<sha2::Sha256 as sha2::Digest>::new_with_prefix(&bytes))
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        if let Some((env, rep)) = self.uploads.get_with_report(&sha) {
            metrics::counter!("relit_envmap_uploads_total", "result" => "cached").increment(1);
            return Ok(envmap_ref(sha, &env, &rep));
        }
        let name = std::path::PathBuf::from(format!("upload.{format}"));
        let (texels, bytes, format) = {
            let name = name.clone();
            background("reading the envmap's header", move || {
                (crate::envmap::Envmap::header_texels(&bytes, &format, &name), bytes, format)
            })
            .await?
        };
        let texels = texels.map_err(|e| {
            metrics::counter!("relit_envmap_uploads_total", "result" => e.kind()).increment(1);
            Refusal::InvalidArgument.status(e.to_string())
        })?;
        self.charge_upload(client, texels)?;
        const WAIT: std::time::Duration = std::time::Duration::from_secs(10);
        let Ok(Ok(turn)) = tokio::time::timeout(WAIT, self.decodes.clone().acquire_owned()).await else {
            metrics::counter!("relit_envmap_uploads_total", "result" => Refusal::DecodeBusy.label()).increment(1);
            return Err(Refusal::DecodeBusy.status(format!(
                "{} envmap decodes are running (the limit, `--max-decodes`) and none finished within {} s",
                self.config.max_decodes,
                WAIT.as_secs()
            )));
        };
        // The same bytes may have been decoded while this one waited for its turn.
        if let Some((env, rep)) = self.uploads.get_with_report(&sha) {
            metrics::counter!("relit_envmap_uploads_total", "result" => "cached").increment(1);
            return Ok(envmap_ref(sha, &env, &rep));
        }
        let limits = crate::envmap::DecodeLimits::upload(self.config.decode_budget_bytes);
        let decoded = background("the envmap decode", move || {
            let _turn = turn;
            match format.as_str() {
                "exr" => crate::envmap::Envmap::from_exr_bytes_within(&bytes, &name, &limits),
                _ => crate::envmap::Envmap::from_image_bytes_within(&bytes, &name, &limits),
            }
        })
        .await?;
        let (env, rep) = match decoded {
            Ok(d) => d,
            Err(e) => {
                metrics::counter!("relit_envmap_uploads_total", "result" => e.kind()).increment(1);
                return Err(Refusal::from(&e).status(e.to_string()));
            }
        };
        metrics::counter!("relit_envmap_uploads_total", "result" => "decoded").increment(1);
        let reply = envmap_ref(sha.clone(), &env, &rep);
        self.uploads.insert(sha, env, rep);
        Ok(reply)
    }

    /// Charge an upload's decode of `texels` to `client`'s allowance
    /// (`Config::upload_texels_per_s`); RESOURCE_EXHAUSTED when it has not that many left.
    /// Without a peer address (the transport did not say) nothing is charged.
    fn charge_upload(&self, client: Option<std::net::IpAddr>, texels: usize) -> Result<(), Status> {
        const MOST_CLIENTS: usize = 65_536;
        let Some(ip) = client else { return Ok(()) };
        let (rate, full) = (self.config.upload_texels_per_s, UPLOAD_BURST_TEXELS as f64);
        let now = Instant::now();
        let left = |(t, at): (f64, Instant)| (t + rate * now.duration_since(at).as_secs_f64()).min(full);
        let mut m = self.upload_rate.lock().expect("lock");
        if m.len() >= MOST_CLIENTS / 2 {
            // A client whose allowance has refilled is as one never seen.
            m.retain(|_, e| left(*e) < full);
        }
        if m.len() >= MOST_CLIENTS && !m.contains_key(&ip) {
            metrics::counter!("relit_envmap_uploads_total", "result" => Refusal::UploadRate.label()).increment(1);
            return Err(Refusal::UploadRate.status(format!(
                "{MOST_CLIENTS} clients have spent their upload allowance (--upload-texels-per-s); retry in a moment"
            )));
        }
        let have = m.get(&ip).map_or(full, |e| left(*e));
        let need = texels as f64;
        if need > have {
            metrics::counter!("relit_envmap_uploads_total", "result" => Refusal::UploadRate.label()).increment(1);
            return Err(Refusal::UploadRate.status(format!(
                "this client's uploads may decode at most {rate} texels/s (--upload-texels-per-s; bursts up to \
                 {UPLOAD_BURST_TEXELS}), this one has {texels}: allowed again in {:.1} s",
                (need - have) / rate
            )));
        }
        m.insert(ip, (have - need, now));
        Ok(())
    }

    /// [`validate::open`] off the async threads at low priority ([`background`]), at most
    /// [`State::VALIDATIONS`] at once (an `open` may name a procedural envmap preset that
    /// takes a while to build the first time), so health checks and streams stay fast.
    pub async fn validate_open(self: &Arc<Self>, open: &proto::OpenSession) -> Result<validate::ValidOpen, Status> {
        let _turn =
            self.validations.acquire().await.map_err(|_| Refusal::Unavailable.status("the server is stopping"))?;
        let (state, open) = (self.clone(), open.clone());
        background("validating `open`", move || validate::open(&open, &state.subjects, &state.uploads)).await?
    }

    /// [`validate::frame`] for a stream's frame: on the calling task when the frame keeps
    /// the session's envmap (cheap), in the [`background`] with the `open` validations' turns
    /// when it carries one (a preset's first build takes a while).
    async fn validate_frame(
        self: &Arc<Self>,
        f: &proto::Frame,
        open: &validate::ValidOpen,
        subject: &Arc<Subject>,
    ) -> Result<(validate::ValidFrame, Vec<String>), validate::Invalid> {
        if f.envmap.is_none() {
            return validate::frame(f, open, subject, &self.uploads);
        }
        let stopping = || validate::Invalid::new("frame", "was not validated: the server is stopping");
        let _turn = self.validations.acquire().await.map_err(|_| stopping())?;
        let (state, f, open, subject) = (self.clone(), f.clone(), open.clone(), subject.clone());
        background("validating a frame", move || validate::frame(&f, &open, &subject, &state.uploads))
            .await
            .map_err(|_| stopping())?
    }

    /// Validations of `open` running at once.
    pub const VALIDATIONS: usize = 2;

    /// The subject prepared for a tier, built once (off the async threads) and shared.
    pub async fn prepared(&self, subject: &Arc<Subject>, tier: Tier) -> Result<Arc<Prepared>, Status> {
        let s = subject.clone();
        let subject = subject.name.as_str();
        let cell = self.prepared.lock().expect("lock").entry((subject.to_string(), tier)).or_default().clone();
        cell.get_or_try_init(|| async move {
            tokio::task::spawn_blocking(move || Arc::new(Prepared::new(s, tier)))
                .await
                .map_err(|e| Refusal::Internal.status(e.to_string()))
        })
        .await
        .cloned()
    }

    /// A session slot for a client at `peer` (None: the transport did not say, and only the
    /// server-wide cap applies): within `max_sessions` and `max_sessions_per_client`.
    fn acquire(self: &Arc<Self>, peer: Option<std::net::IpAddr>) -> Result<SessionPermit, Status> {
        if let Some(ip) = peer {
            let mut per = self.per_client.lock().expect("lock");
            let n = per.entry(ip).or_insert(0);
            if *n >= self.config.max_sessions_per_client {
                let open = *n;
                if open == 0 {
                    per.remove(&ip);
                }
                metrics::counter!("relit_sessions_refused_total", "reason" => Refusal::PerClient.label()).increment(1);
                return Err(Refusal::PerClient.status(format!(
                    "{open} sessions are open from this client ({ip}), the most one client may hold \
                     (--max-sessions-per-client) is {}",
                    self.config.max_sessions_per_client
                )));
            }
            *n += 1;
        }
        let release = |state: &State| {
            if let Some(ip) = peer {
                state.release_client(ip);
            }
        };
        let n = self.sessions.fetch_add(1, Ordering::SeqCst);
        if n >= self.config.max_sessions {
            self.sessions.fetch_sub(1, Ordering::SeqCst);
            release(self);
            metrics::counter!("relit_sessions_refused_total", "reason" => Refusal::MaxSessions.label()).increment(1);
            return Err(Refusal::MaxSessions
                .status(format!("{} sessions are open, the maximum is {}", n, self.config.max_sessions)));
        }
        metrics::gauge!("relit_sessions_active").set((n + 1) as f64);
        Ok(SessionPermit(self.clone(), peer))
    }

    fn release_client(&self, ip: std::net::IpAddr) {
        let mut per = self.per_client.lock().expect("lock");
        if let Some(n) = per.get_mut(&ip) {
            *n = n.saturating_sub(1);
            if *n == 0 {
                per.remove(&ip);
            }
        }
    }
}

/// Counts an open session (and its client's); dropping it closes the session.
struct SessionPermit(Arc<State>, Option<std::net::IpAddr>);

impl Drop for SessionPermit {
    fn drop(&mut self) {
        let n = self.0.sessions.fetch_sub(1, Ordering::SeqCst) - 1;
        metrics::gauge!("relit_sessions_active").set(n as f64);
        if let Some(ip) = self.1 {
            self.0.release_client(ip);
        }
    }
}

pub struct Service {
    pub state: Arc<State>,
}

/// Lower the calling thread's scheduling priority (Linux nice is per thread).
pub(crate) fn nice() {
    #[cfg(target_os = "linux")]
    // SAFETY: setpriority with `who` = 0 changes only the calling thread; no memory involved.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 10);
    }
}

/// Run `f`, work no frame waits for (an envmap upload's decode, a procedural envmap built for
/// `open`), on a thread of its own at lower priority (nice 10, as the job renders run), so
/// that under a flood of such requests the render workers keep the cores; the callers bound
/// how many run at once. `what` names the work in the error should `f` panic.
async fn background<T: Send + 'static>(
    what: &'static str,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Status> {
    let (tx, rx) = tokio::sync::oneshot::channel();
    std::thread::Builder::new()
        .name("relit-background".into())
        .spawn(move || {
            nice();
            let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
        })
        .map_err(|e| Refusal::Unavailable.status(format!("{what}: no thread to run it on ({e}); retry")))?;
    match rx.await {
        Ok(Ok(v)) => Ok(v),
        _ => Err(Refusal::Internal.status(format!("{what} stopped"))),
    }
}

/// The most texels one client's uploads may decode at once before the rate applies: one
/// largest map.
pub const UPLOAD_BURST_TEXELS: usize = crate::envmap::io::MAX_WIDTH * crate::envmap::io::MAX_HEIGHT;

/// How long the reason a stalled stream was closed waits behind its unread replies.
const STALLED_STATUS_WAIT: std::time::Duration = std::time::Duration::from_secs(60);

type ReplyStream = Pin<Box<dyn Stream<Item = Result<proto::StreamReply, Status>> + Send>>;

impl Service {
    /// A session from its `open` and the rest of its requests (a gRPC stream's, or the
    /// frames `Push` forwards): validation, the slot, admission, then a task that renders
    /// the newest frame; the replies.
    async fn session(
        &self,
        open: proto::OpenSession,
        peer: Option<std::net::IpAddr>,
        mut inbound: impl Stream<Item = Result<proto::StreamRequest, Status>> + Send + Unpin + 'static,
    ) -> Result<mpsc::Receiver<Result<proto::StreamReply, Status>>, Status> {
        let mut valid = self.state.validate_open(&open).await?;
        check_reply_size(&valid, self.state.config.max_reply_bytes)?;
        let permit = self.state.acquire(peer)?;
        let prepared = self.state.prepared(&valid.subject, valid.tier).await?;
        // Loaded once per (subject, tier, weights) per process; later sessions share it.
        let model = validate::colour_model(&valid, &prepared)?;
        valid.for_model(model.as_deref().map(|m| m as &dyn crate::frame::ColourModel));
        let kind = admission::Kind {
            tier: valid.tier.name(),
            model: model.as_ref().map_or("physics", |m| crate::frame::ColourModel::name(&**m)).into(),
            knobs: format!("{:?}/{}", valid.knobs, valid.stereo_shared),
            views: valid.views.len(),
            pixels: valid.views.iter().map(|v| v.width as u64 * v.height as u64).sum(),
            hands: valid.sides.len(),
        };
        let ticket = self.state.admission.admit(kind, valid.fps).map_err(|r| {
            metrics::counter!("relit_sessions_refused_total", "reason" => Refusal::Capacity.label()).increment(1);
            Refusal::Capacity.status(r.to_string())
        })?;
        let subject = prepared.subject.clone();
        let (tx, rx) = mpsc::channel::<Result<proto::StreamReply, Status>>(4);
        // Newest pending frame wins.
        let latest: Arc<Mutex<Option<(validate::ValidFrame, Instant)>>> = Arc::new(Mutex::new(None));
        let notify = Arc::new(Notify::new());
        let skipped = Arc::new(AtomicU64::new(0));
        let closed = Arc::new(std::sync::atomic::AtomicBool::new(false));
        {
            let (latest, notify, skipped, closed, tx) =
                (latest.clone(), notify.clone(), skipped.clone(), closed.clone(), tx.clone());
            let open = valid.clone();
            let state = self.state.clone();
            let idle = self.state.config.idle_timeout;
            tokio::spawn(async move {
                // The last tracked pose of each hand (untracked hands are drawn there).
                let mut last: Vec<crate::frame::SceneHand> = Vec::new();
                // Only a valid frame keeps the session open: empty or invalid messages do not
                // move the deadline.
                let mut deadline = tokio::time::Instant::now() + idle;
                loop {
                    let msg = match tokio::time::timeout_at(deadline, tokio_stream::StreamExt::next(&mut inbound)).await
                    {
                        Ok(Some(Ok(m))) => m,
                        Ok(None | Some(Err(_))) => break,
                        Err(_) => {
                            metrics::counter!("relit_sessions_expired_total").increment(1);
                            let why = format!(
                                "no valid frame for {:.1} s (the server's --idle-timeout-s; other messages do not count): the session is closed and its slot freed",
                                idle.as_secs_f64()
                            );
                            let _ = tx.send(Err(Refusal::Idle.status(why))).await;
                            break;
                        }
                    };
                    // A bad frame gets a reply carrying its error; the stream goes on.
                    let res = match msg.msg {
                        Some(Msg::Frame(f)) => match state.validate_frame(&f, &open, &subject).await {
                            Ok((mut vf, clamped)) => {
                                if !clamped.is_empty() {
                                    tracing::debug!(seq = vf.seq, "clamped: {}", clamped.join("; "));
                                }
                                match validate::hold_untracked(&mut vf, &mut last) {
                                    Ok(()) => Ok(vf),
                                    Err(i) => {
                                        let mut r = validate::FrameError::from(i).reply(f.seq, f.client_time_us);
                                        if let Some(e) = &mut r.error {
                                            e.code = "FAILED_PRECONDITION".into();
                                        }
                                        Err(r)
                                    }
                                }
                            }
                            Err(i) => Err(validate::FrameError::from(i).reply(f.seq, f.client_time_us)),
                        },
                        Some(Msg::Open(_)) => {
                            let i = validate::Invalid::new("open", "may only be the first message");
                            Err(validate::FrameError::from(i).reply(0, 0))
                        }
                        None => {
                            let i = validate::Invalid::new("msg", "is empty: set `frame`");
                            Err(validate::FrameError::from(i).reply(0, 0))
                        }
                    };
                    match res {
                        Ok(vf) => {
                            deadline = tokio::time::Instant::now() + idle;
                            if latest.lock().expect("lock").replace((vf, Instant::now())).is_some() {
                                skipped.fetch_add(1, Ordering::Relaxed);
                                metrics::counter!("relit_frames_dropped_total", "reason" => "superseded").increment(1);
                            }
                            notify.notify_one();
                        }
                        Err(reply) => {
                            metrics::counter!("relit_requests_invalid_total").increment(1);
                            metrics::counter!("relit_frame_errors_total", "kind" => Refusal::InvalidArgument.label())
                                .increment(1);
                            if tx.send(Ok(reply)).await.is_err() {
                                break;
                            }
                        }
                    }
                }
                closed.store(true, Ordering::SeqCst);
                notify.notify_one();
            });
        }
        let mut stopping = self.state.stopping.clone();
        let state = self.state.clone();
        tokio::spawn(async move {
            let _permit = permit;
            let ticket = ticket;
            let seat = state.pool.seat();
            let fresh = (prepared.clone(), valid.clone(), model.clone());
            let mut session = Some(Box::new(session::Session::new(prepared, valid, model)));
            loop {
                if *stopping.borrow() {
                    let _ = tx.send(Err(Refusal::Unavailable.status("the server is shutting down; reconnect"))).await;
                    break;
                }
                let item = latest.lock().expect("lock").take();
                let Some((frame, arrived)) = item else {
                    if closed.load(Ordering::SeqCst) {
                        break;
                    }
                    tokio::select! {
                        _ = notify.notified() => {}
                        _ = stopping.changed() => {}
                    }
                    continue;
                };
                let s = session.take().expect("session");
                let (seq, client_time_us) = (frame.seq, frame.client_time_us);
                ticket.submitted();
                let done = match state.pool.submit(&seat, s, frame, arrived) {
                    Ok(rx) => rx.await,
                    Err(refused) => {
                        // The pool's queue is full: wait for a worker to take frames off it
                        // (or for shutdown), then try again with the newest frame. A stopped
                        // worker ends the stream instead.
                        let pool::Refused { session: s, frame, status } = *refused;
                        if status.code() == tonic::Code::Unavailable {
                            // The session's worker has stopped: no retry can render it.
                            let _ = tx.send(Err(status)).await;
                            break;
                        }
                        session = Some(s);
                        tracing::debug!("{}", status.message());
                        {
                            let mut l = latest.lock().expect("lock");
                            if l.is_none() {
                                *l = Some((frame, arrived));
                            } else {
                                skipped.fetch_add(1, Ordering::Relaxed);
                            }
                        }
                        tokio::select! {
                            _ = state.pool.room() => {}
                            _ = stopping.changed() => {}
                        }
                        continue;
                    }
                };
                let (s, reply) = match done {
                    Ok(d) => {
                        ticket.observe(d.service_s);
                        (d.session, d.reply)
                    }
                    Err(_) => {
                        // The worker lost this frame (its batch panicked, counted in
                        // relit_worker_panics_total) and the session state with it: the frame
                        // gets an INTERNAL reply and the session starts afresh.
                        session =
                            Some(Box::new(session::Session::new(fresh.0.clone(), fresh.1.clone(), fresh.2.clone())));
                        let e = validate::FrameError::Worker("its batch panicked; the session goes on".into());
                        metrics::counter!("relit_frame_errors_total", "kind" => e.kind()).increment(1);
                        let reply = e.reply(seq, client_time_us);
                        if tx.send(Ok(reply)).await.is_err() {
                            break;
                        }
                        continue;
                    }
                };
                session = Some(s);
                let reply = reply.map(|mut r| {
                    r.skipped = skipped.load(Ordering::Relaxed);
                    r
                });
                // A frame that fails to render gets a reply carrying its error; the next
                // frame renders as usual.
                let reply = match reply {
                    Ok(r) => {
                        metrics::counter!("relit_frames_total").increment(1);
                        r
                    }
                    Err(e) => {
                        metrics::counter!("relit_frame_errors_total", "kind" => e.kind()).increment(1);
                        e.reply(seq, client_time_us)
                    }
                };
                // A client that stops reading its replies is closed after the idle timeout
                // (its unread replies fill the stream's buffer and then the transport's window).
                match tokio::time::timeout(state.config.idle_timeout, tx.send(Ok(reply))).await {
                    Ok(Ok(())) => {}
                    Ok(Err(_)) => break, // the client left
                    Err(_) => {
                        metrics::counter!("relit_sessions_stalled_total").increment(1);
                        let idle = state.config.idle_timeout.as_secs_f64();
                        tracing::info!("closed a session whose client read no reply for {idle:.1} s");
                        // The session's slot and worker are freed now; the reason waits
                        // behind the unread replies for a client that reads again, for
                        // STALLED_STATUS_WAIT at most (then the stream ends without it).
                        let status = Refusal::Idle.status(format!(
                            "no reply was read for {idle:.1} s (the server's --idle-timeout-s): the session is closed and its slot freed"
                        ));
                        tokio::spawn(async move {
                            let _ = tokio::time::timeout(STALLED_STATUS_WAIT, tx.send(Err(status))).await;
                        });
                        break;
                    }
                }
                // End to end: receipt of the frame to its reply handed to the transport.
                metrics::histogram!("relit_frame_seconds").record(arrived.elapsed().as_secs_f64());
            }
        });
        Ok(rx)
    }
}

/// The transport limits every listener gets (`Config::max_streams_per_connection`, keep-alive,
/// request timeout).
/// Every listener's transport: its limits, and TLS when the server has a certificate (the
/// gRPC listener and the web viewer's alike).
fn transport(config: &Config) -> Result<tonic::transport::Server, tonic::transport::Error> {
    let builder = tonic::transport::Server::builder()
        .max_concurrent_streams(Some(config.max_streams_per_connection))
        .http2_keepalive_interval(Some(config.keepalive))
        .http2_keepalive_timeout(Some(std::time::Duration::from_secs(20)))
        .tcp_keepalive(Some(config.keepalive))
        .timeout(config.request_timeout);
    match &config.tls {
        Some((cert, key)) => {
            let identity = tonic::transport::Identity::from_pem(cert, key);
            builder.tls_config(tonic::transport::ServerTlsConfig::new().identity(identity))
        }
        None => Ok(builder),
    }
}

/// Accepted connections, at most `max` open at once: the next is not accepted (it waits in
/// the listen backlog) until one closes.
fn capped(
    listener: tokio::net::TcpListener,
    max: usize,
) -> impl Stream<Item = std::io::Result<CappedConn>> + Send + 'static {
    let turns = Arc::new(tokio::sync::Semaphore::new(max.max(1)));
    let (tx, rx) = mpsc::channel(1);
    tokio::spawn(async move {
        loop {
            let Ok(permit) = turns.clone().acquire_owned().await else { break };
            let r = listener.accept().await.map(|(tcp, _)| {
                let _ = tcp.set_nodelay(true);
                CappedConn { tcp, _permit: permit }
            });
            if tx.send(r).await.is_err() {
                break; // the server stopped
            }
        }
    });
    tokio_stream::wrappers::ReceiverStream::new(rx)
}

/// A connection holding one of the listener's turns until it closes.
pub struct CappedConn {
    tcp: tokio::net::TcpStream,
    _permit: tokio::sync::OwnedSemaphorePermit,
}

impl tonic::transport::server::Connected for CappedConn {
    type ConnectInfo = tonic::transport::server::TcpConnectInfo;
    fn connect_info(&self) -> Self::ConnectInfo {
        self.tcp.connect_info()
    }
}

impl tokio::io::AsyncRead for CappedConn {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &mut tokio::io::ReadBuf<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        Pin::new(&mut self.tcp).poll_read(cx, buf)
    }
}

impl tokio::io::AsyncWrite for CappedConn {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &[u8],
    ) -> std::task::Poll<std::io::Result<usize>> {
        Pin::new(&mut self.tcp).poll_write(cx, buf)
    }
    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut std::task::Context<'_>) -> std::task::Poll<std::io::Result<()>> {
        Pin::new(&mut self.tcp).poll_flush(cx)
    }
    fn poll_shutdown(
        mut self: Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        Pin::new(&mut self.tcp).poll_shutdown(cx)
    }
    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        bufs: &[std::io::IoSlice<'_>],
    ) -> std::task::Poll<std::io::Result<usize>> {
        Pin::new(&mut self.tcp).poll_write_vectored(cx, bufs)
    }
    fn is_write_vectored(&self) -> bool {
        self.tcp.is_write_vectored()
    }
}

/// The most bytes one reply of a session opened as `v` can carry: per view RGBA8 (PNG and
/// QOI at worst a little over the raw bytes) plus 16-bit depth when asked, or a texture per
/// hand; 64 KiB for the rest of the message.
pub fn reply_bytes(v: &validate::ValidOpen) -> usize {
    let image = |w: usize, h: usize| w * h * 4 + (w * h * 4) / 64 + 1024;
    let body: usize = if v.texture {
        let r = v.tier.spec().uv_res;
        v.sides.len() * image(r, r)
    } else {
        v.views
            .iter()
            .map(|x| {
                let (w, h) = (x.width as usize, x.height as usize);
                image(w, h) + if v.depth { w * h * 2 } else { 0 }
            })
            .sum()
    };
    body + (64 << 10)
}

/// Refuse at `open` a session whose replies could exceed `max` bytes.
fn check_reply_size(v: &validate::ValidOpen, max: usize) -> Result<(), Status> {
    let need = reply_bytes(v);
    if need > max {
        metrics::counter!("relit_sessions_refused_total", "reason" => Refusal::ReplySize.label()).increment(1);
        return Err(Refusal::ReplySize.status(format!(
            "`views`: a reply could carry {need} bytes ({} view(s), {}, depth {}), more than the server's \
             limit of {max} (`relit serve --max-reply-mib`); ask smaller views, or the server for more",
            v.views.len(),
            v.views.iter().map(|x| format!("{}×{}", x.width, x.height)).collect::<Vec<_>>().join(" + "),
            v.depth
        )));
    }
    Ok(())
}

/// Whether an `authorization` header value is `Bearer <token>`, compared in time that does
/// not depend on where the two differ: both sides are hashed (SHA-256) and the digests
/// compared with every byte read, so neither the token's length nor a matching prefix shows
/// in the timing.
pub fn bearer_matches(header: &[u8], token: &str) -> bool {
    use sha2::Digest;
    let want = sha2::Sha256::new().chain_update(b"Bearer ").chain_update(token.as_bytes()).finalize();
    let got = sha2::Sha256::digest(header);
    want.iter().zip(got.iter()).fold(0u8, |d, (a, b)| d | (a ^ b)) == 0
}

/// A fresh id for a subscribed session: 128 bits hashed from the process's random hash
/// keys (seeded by the OS), a counter and the clock, in hex.
fn web_session_id() -> String {
    use std::hash::BuildHasher;
    static N: AtomicU64 = AtomicU64::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let a = std::collections::hash_map::RandomState::new().hash_one((n, t));
    let b = std::collections::hash_map::RandomState::new().hash_one((t, n, a));
    format!("{a:016x}{b:016x}")
}

/// Removes a subscribed session's id from the push table when its reply stream is dropped.
struct PushedGuard {
    state: Arc<State>,
    id: String,
}

impl Drop for PushedGuard {
    fn drop(&mut self) {
        self.state.pushed.lock().expect("lock").remove(&self.id);
    }
}

#[tonic::async_trait]
impl Relit for Service {
    type StreamStream = ReplyStream;

    async fn stream(&self, req: Request<Streaming<proto::StreamRequest>>) -> Result<Response<ReplyStream>, Status> {
        let peer = req.remote_addr().map(|a| a.ip());
        let mut inbound = req.into_inner();
        // The first message must come within the idle timeout too.
        let idle = self.state.config.idle_timeout;
        let first = tokio::time::timeout(idle, inbound.message())
            .await
            .map_err(|_| {
                metrics::counter!("relit_sessions_expired_total").increment(1);
                Refusal::Idle.status(format!(
                    "no `open` within {:.1} s of the stream's start (the server's --idle-timeout-s)",
                    idle.as_secs_f64()
                ))
            })??
            .ok_or_else(|| Refusal::InvalidArgument.status("the stream closed before `open`"))?;
        let Some(Msg::Open(open)) = first.msg else {
            return Err(Refusal::InvalidArgument.status("the first message must be `open`"));
        };
        let rx = self.session(open, peer, inbound).await?;
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))))
    }

    type SubscribeStream = ReplyStream;

    async fn subscribe(&self, req: Request<proto::OpenSession>) -> Result<Response<ReplyStream>, Status> {
        let (tx, rx) = mpsc::channel::<Result<proto::StreamRequest, Status>>(8);
        let peer = req.remote_addr().map(|a| a.ip());
        let replies = self.session(req.into_inner(), peer, tokio_stream::wrappers::ReceiverStream::new(rx)).await?;
        let id = web_session_id();
        self.state.pushed.lock().expect("lock").insert(id.clone(), tx);
        // The id leaves the table when the reply stream is dropped (the session's end).
        let guard = PushedGuard { state: self.state.clone(), id: id.clone() };
        let stream = tokio_stream::StreamExt::map(tokio_stream::wrappers::ReceiverStream::new(replies), move |r| {
            let _ = &guard;
            r
        });
        let mut resp = Response::new(Box::pin(stream) as ReplyStream);
        resp.metadata_mut().insert("relit-session", id.parse().expect("hex is a valid header value"));
        Ok(resp)
    }

    async fn push(&self, req: Request<proto::PushRequest>) -> Result<Response<proto::PushReply>, Status> {
        let r = req.into_inner();
        let frame = r.frame.ok_or_else(|| Refusal::InvalidArgument.status("`frame` is required"))?;
        let tx = self.state.pushed.lock().expect("lock").get(&r.session).cloned();
        let tx = tx.ok_or_else(|| {
            Refusal::NotFound.status(format!("`session` {:?} is not open (see Subscribe)", r.session))
        })?;
        tx.send(Ok(proto::StreamRequest { msg: Some(Msg::Frame(frame)) }))
            .await
            .map_err(|_| Refusal::NotFound.status(format!("`session` {:?} has ended", r.session)))?;
        Ok(Response::new(proto::PushReply {}))
    }
    async fn render(&self, req: Request<proto::RenderRequest>) -> Result<Response<proto::StreamReply>, Status> {
        let peer = req.remote_addr().map(|a| a.ip());
        let r = req.into_inner();
        let open = r.open.ok_or_else(|| Refusal::InvalidArgument.status("`open` is required"))?;
        let frame = r.frame.ok_or_else(|| Refusal::InvalidArgument.status("`frame` is required"))?;
        let mut valid = self.state.validate_open(&open).await?;
        check_reply_size(&valid, self.state.config.max_reply_bytes)?;
        let _permit = self.state.acquire(peer)?;
        let prepared = self.state.prepared(&valid.subject, valid.tier).await?;
        let (vf, _) = validate::frame(&frame, &valid, &prepared.subject, &self.state.uploads)?;
        let model = validate::colour_model(&valid, &prepared)?;
        valid.for_model(model.as_deref().map(|m| m as &dyn crate::frame::ColourModel));
        let seat = self.state.pool.seat();
        let session = Box::new(session::Session::new(prepared, valid, model));
        let arrived = Instant::now();
        let rx = self.state.pool.submit(&seat, session, vf, arrived).map_err(|r| r.status)?;
        let done = rx.await.map_err(|e| Refusal::Internal.status(format!("the worker dropped the frame: {e}")))?;
        metrics::histogram!("relit_frame_seconds").record(arrived.elapsed().as_secs_f64());
        Ok(Response::new(done.reply?))
    }

    async fn upload_envmap(
        &self,
        req: Request<Streaming<proto::EnvmapChunk>>,
    ) -> Result<Response<proto::EnvmapRef>, Status> {
        const MAX: usize = 64 << 20;
        let peer = req.remote_addr().map(|a| a.ip());
        let mut inbound = req.into_inner();
        let mut bytes = Vec::new();
        let mut format = String::new();
        while let Some(c) = inbound.message().await? {
            if format.is_empty() {
                format = c.format.to_ascii_lowercase();
            }
            if bytes.len() + c.data.len() > MAX {
                return Err(Refusal::InvalidArgument.status(format!(
                    "the envmap must be at most {MAX} bytes, got more than {}",
                    bytes.len() + c.data.len()
                )));
            }
            bytes.extend_from_slice(&c.data);
        }
        Ok(Response::new(self.state.upload(format, bytes, peer).await?))
    }

    async fn list_subjects(
        &self,
        _: Request<proto::ListSubjectsRequest>,
    ) -> Result<Response<proto::ListSubjectsReply>, Status> {
        let subjects = self
            .state
            .subjects
            .iter()
            .map(|s| proto::SubjectInfo {
                name: s.name.clone(),
                hands: s.hands.iter().map(|h| validate::proto_side(h.side()) as i32).collect(),
                tiers: Tier::ALL.iter().map(|t| t.name().to_string()).collect(),
                sha256: s.content_hash(),
            })
            .collect();
        Ok(Response::new(proto::ListSubjectsReply { subjects }))
    }

    async fn get_subject(
        &self,
        req: Request<proto::GetSubjectRequest>,
    ) -> Result<Response<proto::SubjectAsset>, Status> {
        let r = req.into_inner();
        let name = if r.subject.is_empty() { "default" } else { &r.subject };
        let tier = if r.tier.is_empty() {
            Tier::Lite
        } else {
            Tier::parse(&r.tier).map_err(|e| Refusal::InvalidArgument.status(format!("`tier`: {e}")))?
        };
        let Some(s) = self.state.subjects.iter().find(|s| s.name == name).cloned() else {
            return Err(Refusal::NotFound.status(format!("`subject` {name:?} is not loaded (see ListSubjects)")));
        };
        let size = tier.spec().uv_res as u32;
        // A few hundred kB per hand: built off the async threads.
        let asset = tokio::task::spawn_blocking(move || proto::SubjectAsset {
            name: s.name.clone(),
            sha256: s.content_hash(),
            hands: s
                .hands
                .iter()
                .map(|h| proto::HandAsset {
                    side: validate::proto_side(h.side()) as i32,
                    glb: crate::subject::gltf::export_glb(h),
                    texture_size: size,
                })
                .collect(),
        })
        .await
        .map_err(|e| Refusal::Internal.status(e.to_string()))?;
        Ok(Response::new(asset))
    }
}

/// Run the service on `listener` until `shutdown` resolves: prepares the warm tiers, then
/// reports SERVING on the standard health service.
pub async fn serve_on(
    listener: tokio::net::TcpListener,
    subjects: Vec<Arc<Subject>>,
    config: Config,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    serve_on_with_web(listener, None, subjects, config, shutdown).await
}

/// [`serve_on`], and where `web` is given the browser viewer on it: its page, and the same
/// services over gRPC-Web (HTTP/1.1), sharing this server's sessions, pool and uploads.
pub async fn serve_on_with_web(
    listener: tokio::net::TcpListener,
    web: Option<tokio::net::TcpListener>,
    subjects: Vec<Arc<Subject>>,
    config: Config,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let _ = metrics_handle();
    telemetry::describe();
    let (reporter, health) = tonic_health::server::health_reporter();
    reporter.set_not_serving::<RelitServer<Service>>().await;
    // One shutdown signal for tonic and for the sessions (which end with UNAVAILABLE).
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    tokio::spawn(async move {
        shutdown.await;
        let _ = stop_tx.send(true);
    });
    let state = State::new(subjects, config.clone(), stop_rx.clone())?;
    // Reflection in both versions: v1alpha is what Python's default client and older
    // grpcurl ask for.
    let reflection = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(proto::DESCRIPTOR)
        .build_v1()?;
    let reflection_alpha = tonic_reflection::server::Builder::configure()
        .register_encoded_file_descriptor_set(proto::DESCRIPTOR)
        .build_v1alpha()?;
    let token = config.token.clone();
    let auth = move |req: Request<()>| {
        if let Some(t) = &token {
            let ok = req.metadata().get("authorization").is_some_and(|v| bearer_matches(v.as_bytes(), t));
            if !ok {
                return Err(Refusal::Unauthenticated.status("missing or wrong `authorization: Bearer` token"));
            }
        }
        Ok(req)
    };
    let svc = tonic::service::interceptor::InterceptedService::new(
        RelitServer::new(Service { state: state.clone() }).max_encoding_message_size(config.max_reply_bytes),
        auth.clone(),
    );
    let job_svc = match &config.job_dir {
        Some(d) => Some(proto::jobs_server::JobsServer::with_interceptor(
            jobs::JobService {
                jobs: jobs::Jobs::open(d, state.subjects.clone(), Some(state.pool.clone()), config.job_limits)?,
            },
            auth,
        )),
        None => None,
    };
    // Health per service: relit.v1.Relit, and relit.v1.Jobs where the job service runs.
    let jobs_on = job_svc.is_some();
    if jobs_on {
        reporter.set_not_serving::<proto::jobs_server::JobsServer<jobs::JobService>>().await;
    }
    {
        let state = state.clone();
        let tiers = config.warm_tiers.clone();
        let stop = stop_rx.clone();
        tokio::spawn(async move {
            for s in state.subjects.clone() {
                for &t in &tiers {
                    if state.prepared(&s, t).await.is_err() {
                        return;
                    }
                }
            }
            if jobs_on {
                reporter.set_serving::<proto::jobs_server::JobsServer<jobs::JobService>>().await;
            }
            reporter.set_serving::<RelitServer<Service>>().await;
            tracing::info!("subjects loaded: serving");
            // Every worker thread gone (a fault outside a batch's guard): frames can no
            // longer render, so health says so instead of SERVING over a dead queue.
            let mut stop = stop;
            let mut tick = tokio::time::interval(std::time::Duration::from_millis(250));
            loop {
                tokio::select! {
                    _ = tick.tick() => {}
                    _ = stop.changed() => return,
                }
                if state.pool.live_workers() == 0 {
                    tracing::error!("no worker thread runs: health NOT_SERVING");
                    reporter.set_not_serving::<RelitServer<Service>>().await;
                    return;
                }
            }
        });
    }
    if let Some(web) = web {
        // gRPC-Web per service (tonic-web refuses every other HTTP/1.1 request, so it may
        // not wrap the page's routes).
        use tower_layer::Layer;
        let gw = tonic_web::GrpcWebLayer::new();
        let mut routes = tonic::service::Routes::new(gw.layer(health.clone())).add_service(gw.layer(svc.clone()));
        if let Some(j) = &job_svc {
            routes = routes.add_service(gw.layer(j.clone()));
        }
        let hosts = web::allowed_hosts(web.local_addr()?, &config.web_allowed_hosts);
        let routes = web::routes(routes, state.clone(), config.token.clone(), hosts);
        let (web_transport, web_connections) = (transport(&config)?, config.max_connections);
        let stop = stop_rx.clone();
        tokio::spawn(async move {
            let incoming = capped(web, web_connections);
            let r = web_transport
                .accept_http1(true)
                .layer(telemetry::CountLayer)
                .add_routes(routes)
                .serve_with_incoming_shutdown(incoming, async move {
                    let mut rx = stop;
                    let _ = rx.wait_for(|s| *s).await;
                })
                .await;
            if let Err(e) = r {
                tracing::error!("the web viewer's server stopped: {e}");
            }
        });
    }
    let incoming = capped(listener, config.max_connections);
    transport(&config)?
        .layer(telemetry::CountLayer)
        .add_service(health)
        .add_service(reflection)
        .add_service(reflection_alpha)
        .add_service(svc)
        .add_optional_service(job_svc)
        .serve_with_incoming_shutdown(incoming, async move {
            let mut rx = stop_rx;
            let _ = rx.wait_for(|s| *s).await;
        })
        .await?;
    Ok(())
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM (what Kubernetes sends).
async fn terminate() {
    #[cfg(unix)]
    {
        let mut term = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(t) => t,
            Err(_) => return std::future::pending().await,
        };
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

/// Why `serve` stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("{what} {addr}: {source}")]
    Bind { what: &'static str, addr: SocketAddr, source: std::io::Error },
    #[error("server: {0}")]
    Server(Box<dyn std::error::Error + Send + Sync>),
    #[error("server task: {0}")]
    Task(#[from] tokio::task::JoinError),
}

impl ServeError {
    pub fn kind(&self) -> &'static str {
        match self {
            ServeError::Bind { .. } => "bind",
            ServeError::Server(_) => "server",
            ServeError::Task(_) => "task",
        }
    }
}

async fn bind(what: &'static str, addr: SocketAddr) -> Result<(tokio::net::TcpListener, SocketAddr), ServeError> {
    let err = |source| ServeError::Bind { what, addr, source };
    let l = tokio::net::TcpListener::bind(addr).await.map_err(err)?;
    let at = l.local_addr().map_err(err)?;
    Ok((l, at))
}

/// Bind and serve (the `relit serve` entry point).
pub async fn serve(
    addr: SocketAddr,
    metrics_addr: Option<SocketAddr>,
    web_addr: Option<SocketAddr>,
    subjects: Vec<Arc<Subject>>,
    config: Config,
) -> Result<(), ServeError> {
    let (listener, at) = bind("listen", addr).await?;
    println!("relit serving on {at} (gRPC; health per service, reflection v1 and v1alpha)");
    if let Some(m) = metrics_addr {
        let (ml, at) = bind("metrics-listen", m).await?;
        println!("metrics on http://{at}/metrics");
        tokio::spawn(telemetry::serve_metrics(ml));
    }
    // Graceful shutdown within a bound: on SIGINT or SIGTERM stop accepting, let open streams
    // finish for `grace`, then close them.
    let grace = std::time::Duration::from_secs(5);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let web = match web_addr {
        Some(a) => {
            let (l, at) = bind("web-listen", a).await?;
            let scheme = if config.tls.is_some() { "https" } else { "http" };
            println!("browser viewer on {scheme}://{at}/ (gRPC-Web beside it)");
            Some(l)
        }
        None => None,
    };
    let mut server = tokio::spawn(serve_on_with_web(listener, web, subjects, config, async {
        let _ = stopped.await;
    }));
    tokio::select! {
        r = &mut server => return r?.map_err(ServeError::Server),
        _ = terminate() => {}
    }
    println!("shutting down: open streams have {} s to finish", grace.as_secs());
    let _ = stop.send(());
    match tokio::time::timeout(grace, server).await {
        Ok(r) => r?.map_err(ServeError::Server),
        Err(_) => {
            println!("grace period over: closing the remaining streams");
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{bearer_matches, Config, State, UPLOAD_BURST_TEXELS};
    use std::net::IpAddr;

    /// Each client decodes one largest map at once, then at the configured rate; another
    /// client is not charged for it.
    #[test]
    fn a_client_that_spent_its_upload_allowance_waits_for_it() {
        let (_stop, stopping) = tokio::sync::watch::channel(false);
        let state = State::new(Vec::new(), Config { upload_texels_per_s: 1e4, ..Config::default() }, stopping).unwrap();
        let (a, b): (IpAddr, IpAddr) = ("10.0.0.1".parse().unwrap(), "10.0.0.2".parse().unwrap());
        state.charge_upload(Some(a), UPLOAD_BURST_TEXELS).unwrap();
        // 2048×1024 texels need 210 s of the rate: refused, naming the flag, the rate, the
        // upload's texels and the wait.
        let e = state.charge_upload(Some(a), 2048 * 1024).unwrap_err();
        assert_eq!(e.code(), tonic::Code::ResourceExhausted);
        for part in ["--upload-texels-per-s", "10000 texels/s", "this one has 2097152", "allowed again in 209."] {
            assert!(e.message().contains(part), "{part:?} in {}", e.message());
        }
        state.charge_upload(Some(b), 2048 * 1024).unwrap();
        // A transport that names no peer: only the server-wide limits apply.
        state.charge_upload(None, UPLOAD_BURST_TEXELS).unwrap();
        // The allowance refills: 200 ms hold 2000 texels.
        std::thread::sleep(std::time::Duration::from_millis(200));
        state.charge_upload(Some(a), 1500).unwrap();
        assert!(state.charge_upload(Some(a), 10_000).is_err(), "1 s of the rate is not back yet");
    }

    #[test]
    fn bearer_tokens_match_exactly() {
        assert!(bearer_matches(b"Bearer s3cret", "s3cret"));
        for wrong in [&b"Bearer s3cre"[..], b"Bearer s3cret ", b"bearer s3cret", b"s3cret", b"", b"Bearer S3cret"] {
            assert!(!bearer_matches(wrong, "s3cret"), "{:?}", String::from_utf8_lossy(wrong));
        }
    }
}
