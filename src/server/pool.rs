//! The worker pool (STYLE.md 5: actors that own their state and talk by messages).
//!
//! Each worker is one OS thread that owns a device (today: its own rayon pool with its share
//! of the CPU cores) and runs whole frames. A session is seated at the least-loaded worker
//! when it opens and sends its frames there. The worker takes the first waiting frame, then
//! gathers more until it holds `max_batch` frames or `max_queue_delay` has passed (it does
//! not wait when every session seated with it is already in the batch). It then runs the
//! batch stage by stage: the features of every frame in parallel, one decoder pass for every
//! hand of every frame that shares a model (the batch dimension of the student), then the
//! march and encoding in parallel. Batched frames equal unbatched ones (`tests/service.rs`).
//!
//! Offline jobs run at low priority: [`Pool::wait_idle`] holds a job's next slice while real-
//! time frames are queued or running, up to a bound so jobs are never starved outright.

use super::proto;
use super::refusal::Refusal;
pub use super::session::GpuDevice;
use super::session::{InFlight, Session};
use super::validate::{FrameError, ValidFrame};
use crate::frame::{Backend, BatchFrame, RenderError, Renderer, Timings};
use crate::gpu::backend::GpuFrame;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};
use tonic::Status;

/// Pool sizing and batching.
#[derive(Clone, Debug)]
pub struct PoolConfig {
    /// Worker threads (each a device with its own cores).
    pub workers: usize,
    /// CPU threads per worker; 0 shares the machine's cores evenly.
    pub threads_per_worker: usize,
    /// Most frames decoded together (1 turns batching off).
    pub max_batch: usize,
    /// Longest a frame waits for others to join its batch.
    pub max_queue_delay: Duration,
    /// Most frames queued across the pool before new ones are refused (RESOURCE_EXHAUSTED).
    pub max_queue: usize,
    /// `cpu`, `gpu` (a GPU worker per adapter, an error if none opens) or `auto` (a hardware
    /// GPU where one opens, CPU workers otherwise). The adapter comes from `RELIT_ADAPTER`.
    pub device: String,
    /// Fault injection for tests: while this holds n > 0, the next n batches panic inside
    /// the worker (each takes one off). Only in-process configuration can set it; the CLI
    /// never does.
    #[doc(hidden)]
    pub inject_panics: Option<Arc<AtomicUsize>>,
    /// Fault injection for tests: while this holds n > 0, the next n batches panic outside
    /// the batch's guard (what a bug in the batching itself would do): the worker's loop
    /// restarts, until [`MAX_RESTARTS`] within [`RESTART_WINDOW`] end its thread. In-process
    /// only, like `inject_panics`.
    #[doc(hidden)]
    pub inject_worker_exit: Option<Arc<AtomicUsize>>,
}

impl Default for PoolConfig {
    fn default() -> Self {
        PoolConfig {
            workers: 1,
            threads_per_worker: 0,
            max_batch: 8,
            max_queue_delay: Duration::from_millis(2),
            max_queue: 64,
            device: "cpu".into(),
            inject_panics: None,
            inject_worker_exit: None,
        }
    }
}

/// Why a pool did not start.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error(transparent)]
    Config(#[from] crate::error::InvalidValue),
    #[error(transparent)]
    Choice(#[from] crate::frame::RenderError),
    #[error("`device` gpu: {0}")]
    Device(#[from] crate::gpu::GpuError),
    #[error("worker {worker}: {source}")]
    Thread { worker: usize, source: std::io::Error },
    #[error("worker {worker}: {msg}")]
    Rayon { worker: usize, msg: String },
}

impl PoolError {
    pub fn kind(&self) -> &'static str {
        match self {
            PoolError::Config(e) => e.kind(),
            PoolError::Choice(_) => "invalid_value",
            PoolError::Device(e) => e.kind(),
            PoolError::Thread { .. } | PoolError::Rayon { .. } => "thread",
        }
    }
}

impl PoolConfig {
    pub fn validate(&self) -> Result<(), crate::error::InvalidValue> {
        use crate::error::InvalidValue;
        let bounds = [
            ("workers", self.workers, 1, 256),
            ("threads_per_worker", self.threads_per_worker, 0, 1024),
            ("max_batch", self.max_batch, 1, 256),
            ("max_queue", self.max_queue, 1, 1 << 20),
        ];
        for (name, v, lo, hi) in bounds {
            if !(lo..=hi).contains(&v) {
                return Err(InvalidValue::new(name, format!("in {lo}..={hi}"), v));
            }
        }
        if !["cpu", "gpu", "auto"].contains(&self.device.as_str()) {
            return Err(InvalidValue::new("device", "cpu, gpu or auto", &self.device));
        }
        if self.max_queue_delay > Duration::from_secs(1) {
            return Err(InvalidValue::new("max_queue_delay", "at most 1 s", self.max_queue_delay));
        }
        Ok(())
    }
}

/// What a worker hands back: the session (its state travels with its frames) and the reply.
pub struct Done {
    pub session: Box<Session>,
    pub reply: Result<proto::StreamReply, FrameError>,
    /// Worker time this frame took: its batch's wall time over the batch's frames (what
    /// admission costs a session by).
    pub service_s: f64,
}

/// A frame the pool would not queue, with the session and frame handed back.
pub struct Refused {
    pub session: Box<Session>,
    pub frame: ValidFrame,
    pub status: Status,
}

/// A frame in a batch: its session, its progress (or its error) and where the reply goes.
type Item = (Box<Session>, Result<InFlight, FrameError>, tokio::sync::oneshot::Sender<Done>);

struct Task {
    session: Box<Session>,
    frame: ValidFrame,
    arrived: Instant,
    reply: tokio::sync::oneshot::Sender<Done>,
}

struct Worker {
    /// Bounded by `max_queue`: a full channel refuses, it never grows.
    tx: mpsc::SyncSender<Task>,
    /// Sessions seated here (streams and in-flight unary renders).
    seated: Arc<AtomicUsize>,
    /// False once the worker's thread has ended (see [`Alive`]).
    alive: Arc<AtomicBool>,
}

/// Held by a worker's thread for as long as it runs: dropped, on any exit, unwinding
/// included, it marks the worker dead, so the pool seats no one there and health turns
/// NOT_SERVING when none is left.
struct Alive {
    worker: usize,
    flag: Arc<AtomicBool>,
    live: Arc<AtomicUsize>,
    /// The pool closed the queue (a shutdown, not a failure).
    closed: bool,
}

impl Drop for Alive {
    fn drop(&mut self) {
        self.flag.store(false, Ordering::SeqCst);
        let left = self.live.fetch_sub(1, Ordering::SeqCst) - 1;
        metrics::gauge!("relit_workers_live").set(left as f64);
        if self.closed {
            tracing::debug!(worker = self.worker, left, "a worker thread ended: its queue closed");
        } else {
            tracing::error!(worker = self.worker, left, "a worker thread ended");
        }
    }
}

/// Restarts of a worker's loop within [`RESTART_WINDOW`] after which it gives up.
pub const MAX_RESTARTS: usize = 5;
pub const RESTART_WINDOW: Duration = Duration::from_secs(60);

/// What a caught panic said.
fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a non-string panic".into())
}

/// Take one from a fault-injection counter (true when it held n > 0).
fn take_fault(c: &Option<Arc<AtomicUsize>>) -> bool {
    c.as_ref().is_some_and(|n| n.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |k| k.checked_sub(1)).is_ok())
}

/// Frames queued or running, with a condition variable for low-priority work to wait on.
#[derive(Default)]
struct Busy {
    n: Mutex<usize>,
    cv: Condvar,
}

impl Busy {
    fn add(&self, d: isize) {
        let mut n = self.n.lock().expect("lock");
        *n = n.saturating_add_signed(d);
        if *n == 0 {
            self.cv.notify_all();
        }
    }
}

pub struct Pool {
    workers: Vec<Worker>,
    /// The adapter GPU workers run on, if any.
    pub gpu: Option<String>,
    dev: Option<Arc<GpuDevice>>,
    config: PoolConfig,
    queued: Arc<AtomicUsize>,
    busy: Arc<Busy>,
    /// Woken whenever a worker takes frames off the queue: a session whose frame was refused
    /// for a full queue waits on it instead of polling.
    space: Arc<tokio::sync::Notify>,
    /// Frames dropped unrun because their client had gone (its reply receiver closed).
    gone: Arc<AtomicU64>,
    /// Worker threads still running.
    live: Arc<AtomicUsize>,
}

/// A session's place at one worker; dropping it frees the seat.
pub struct Seat {
    worker: usize,
    seated: Arc<AtomicUsize>,
}

impl Drop for Seat {
    fn drop(&mut self) {
        self.seated.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Pool {
    pub fn new(config: PoolConfig) -> Result<Pool, PoolError> {
        config.validate()?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads =
            if config.threads_per_worker > 0 { config.threads_per_worker } else { (cores / config.workers).max(1) };
        let queued = Arc::new(AtomicUsize::new(0));
        let space = Arc::new(tokio::sync::Notify::new());
        let busy = Arc::new(Busy::default());
        let gone = Arc::new(AtomicU64::new(0));
        let live = Arc::new(AtomicUsize::new(0));
        let mut workers = Vec::new();
        let choice = crate::frame::DeviceChoice::parse(&config.device)?;
        let dev = crate::gpu::open(choice)?.map(|(g, k)| Arc::new(GpuDevice::new(Arc::new(g), Arc::new(k))));
        let gpu_name = dev.as_ref().map(|d| d.gpu.describe());
        // One worker per adapter found (one is opened), else the configured CPU workers.
        let count = if dev.is_some() { 1 } else { config.workers };
        for w in 0..count {
            let (tx, rx) = mpsc::sync_channel::<Task>(config.max_queue);
            let seated = Arc::new(AtomicUsize::new(0));
            let alive = Arc::new(AtomicBool::new(true));
            let rayon = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(move |i| format!("relit-w{w}-{i}"))
                .build()
                .map_err(|e| PoolError::Rayon { worker: w, msg: e.to_string() })?;
            let ctx = WorkerCtx {
                rx,
                rayon,
                seated: seated.clone(),
                queued: queued.clone(),
                busy: busy.clone(),
                config: config.clone(),
                dev: dev.clone(),
                space: space.clone(),
                gone: gone.clone(),
                alive: Alive { worker: w, flag: alive.clone(), live: live.clone(), closed: false },
            };
            live.fetch_add(1, Ordering::SeqCst);
            std::thread::Builder::new()
                .name(format!("relit-worker-{w}"))
                .spawn(move || ctx.run())
                .map_err(|source| PoolError::Thread { worker: w, source })?;
            workers.push(Worker { tx, seated, alive });
        }
        metrics::gauge!("relit_workers_live").set(count as f64);
        tracing::info!(
            workers = count,
            threads,
            max_batch = config.max_batch,
            device = gpu_name.as_deref().unwrap_or("cpu"),
            "worker pool started"
        );
        Ok(Pool { workers, gpu: gpu_name, dev, config, queued, busy, space, gone, live })
    }

    /// The GPU the workers run on (teacher jobs use it too), if any.
    pub fn device(&self) -> Option<Arc<GpuDevice>> {
        self.dev.clone()
    }

    pub fn config(&self) -> &PoolConfig {
        &self.config
    }

    /// Frames the workers dropped unrun because their client had gone.
    pub fn dropped_gone(&self) -> u64 {
        self.gone.load(Ordering::SeqCst)
    }

    /// Worker threads running batches (one per GPU, else the configured CPU workers).
    pub fn workers(&self) -> usize {
        self.workers.len()
    }

    /// Worker threads still running (health is NOT_SERVING at 0).
    pub fn live_workers(&self) -> usize {
        self.live.load(Ordering::SeqCst)
    }

    /// Seat a session at the running worker with the fewest sessions (at a dead one only
    /// when none runs: its frames are then refused UNAVAILABLE).
    pub fn seat(&self) -> Seat {
        let (worker, w) = self
            .workers
            .iter()
            .enumerate()
            .min_by_key(|(_, w)| (!w.alive.load(Ordering::SeqCst), w.seated.load(Ordering::SeqCst)))
            .expect("workers");
        w.seated.fetch_add(1, Ordering::SeqCst);
        Seat { worker, seated: w.seated.clone() }
    }

    /// Queue a frame at the session's worker; RESOURCE_EXHAUSTED when the pool's queue is full.
    pub fn submit(
        &self,
        seat: &Seat,
        session: Box<Session>,
        frame: ValidFrame,
        arrived: Instant,
    ) -> Result<tokio::sync::oneshot::Receiver<Done>, Box<Refused>> {
        let q = self.queued.fetch_add(1, Ordering::SeqCst);
        if q >= self.config.max_queue {
            self.queued.fetch_sub(1, Ordering::SeqCst);
            metrics::counter!("relit_frames_dropped_total", "reason" => Refusal::QueueFull.label()).increment(1);
            let msg = format!("{q} frames are queued, the maximum (`max_queue`) is {}", self.config.max_queue);
            return Err(Box::new(Refused { session, frame, status: Refusal::QueueFull.status(msg) }));
        }
        metrics::gauge!("relit_queue_depth").set((q + 1) as f64);
        self.busy.add(1);
        let (reply, rx) = tokio::sync::oneshot::channel();
        let task = Task { session, frame, arrived, reply };
        if let Err(e) = self.workers[seat.worker].tx.try_send(task) {
            self.queued.fetch_sub(1, Ordering::SeqCst);
            self.busy.add(-1);
            let (t, status) = match e {
                mpsc::TrySendError::Full(t) => {
                    metrics::counter!("relit_frames_dropped_total", "reason" => Refusal::QueueFull.label())
                        .increment(1);
                    let msg =
                        format!("the worker's queue holds its maximum (`max_queue`) of {}", self.config.max_queue);
                    (t, Refusal::QueueFull.status(msg))
                }
                mpsc::TrySendError::Disconnected(t) => (t, Refusal::Unavailable.status("the worker stopped")),
            };
            return Err(Box::new(Refused { session: t.session, frame: t.frame, status }));
        }
        Ok(rx)
    }

    /// Wait until a worker has taken frames off the queue or the queue has room now. A
    /// session whose frame was refused for a full queue awaits this before it retries.
    pub async fn room(&self) {
        let woken = self.space.notified();
        tokio::pin!(woken);
        woken.as_mut().enable();
        if self.queued.load(Ordering::SeqCst) < self.config.max_queue {
            return;
        }
        woken.await;
    }

    /// Block (a low-priority job's thread) until no real-time frame is queued or running, or
    /// `most` has passed. Returns whether the pool was idle.
    pub fn wait_idle(&self, most: Duration) -> bool {
        let n = self.busy.n.lock().expect("lock");
        let (n, _) = self.busy.cv.wait_timeout_while(n, most, |n| *n > 0).expect("lock");
        *n == 0
    }
}

struct WorkerCtx {
    rx: mpsc::Receiver<Task>,
    rayon: rayon::ThreadPool,
    seated: Arc<AtomicUsize>,
    queued: Arc<AtomicUsize>,
    busy: Arc<Busy>,
    config: PoolConfig,
    dev: Option<Arc<GpuDevice>>,
    space: Arc<tokio::sync::Notify>,
    gone: Arc<AtomicU64>,
    /// Marks the worker dead when the thread ends, however it ends.
    alive: Alive,
}

impl WorkerCtx {
    /// The worker thread: [`WorkerCtx::serve`] under a supervisor. A panic outside a batch's
    /// own guard (in the batching itself) loses the frames in hand and restarts the loop on
    /// the same queue; after [`MAX_RESTARTS`] within [`RESTART_WINDOW`] the worker gives up
    /// and its thread ends (the pool then seats no one there, and health turns NOT_SERVING
    /// when no worker is left). Returns when the pool is dropped.
    fn run(mut self) {
        let mut restarts: std::collections::VecDeque<Instant> = std::collections::VecDeque::new();
        loop {
            let holding = std::cell::Cell::new(0usize);
            let Err(panic) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.serve(&holding))) else {
                self.alive.closed = true;
                return;
            };
            self.busy.add(-(holding.get() as isize));
            let now = Instant::now();
            restarts.retain(|t| now.duration_since(*t) < RESTART_WINDOW);
            let why = panic_text(&panic);
            if restarts.len() >= MAX_RESTARTS {
                tracing::error!(
                    "a worker loop panicked: {why}; {MAX_RESTARTS} restarts within {RESTART_WINDOW:?}, giving up"
                );
                return;
            }
            restarts.push_back(now);
            metrics::counter!("relit_worker_restarts_total").increment(1);
            tracing::error!("a worker loop panicked: {why}; restarted");
        }
    }

    /// Take batches off the queue and run them until the pool drops its sender. `holding`:
    /// the frames taken and counted busy, for the supervisor to release after a panic.
    fn serve(&self, holding: &std::cell::Cell<usize>) {
        let mut batch: Vec<Task> = Vec::with_capacity(self.config.max_batch);
        while let Ok(first) = self.rx.recv() {
            batch.push(first);
            let deadline = Instant::now() + self.config.max_queue_delay;
            while batch.len() < self.config.max_batch {
                // Everyone seated here is in the batch already: nobody else can join it.
                if batch.len() >= self.seated.load(Ordering::SeqCst) {
                    match self.rx.try_recv() {
                        Ok(t) => {
                            batch.push(t);
                            continue;
                        }
                        Err(_) => break,
                    }
                }
                let left = deadline.saturating_duration_since(Instant::now());
                match self.rx.recv_timeout(left) {
                    Ok(t) => batch.push(t),
                    Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => break,
                }
            }
            let taken = batch.len();
            self.queued.fetch_sub(taken, Ordering::SeqCst);
            holding.set(taken);
            self.space.notify_waiters();
            // A frame whose client has gone (its stream ended, its receiver dropped) is not
            // worth rendering: dropped here and counted.
            batch.retain(|t| !t.reply.is_closed());
            let gone = taken - batch.len();
            if gone > 0 {
                self.gone.fetch_add(gone as u64, Ordering::SeqCst);
                metrics::counter!("relit_frames_dropped_total", "reason" => "client_gone").increment(gone as u64);
            }
            let n = batch.len();
            if n == 0 {
                self.busy.add(-(taken as isize));
                holding.set(0);
                continue;
            }
            metrics::gauge!("relit_queue_depth").set(self.queued.load(Ordering::SeqCst) as f64);
            metrics::histogram!("relit_batch_size").record(n as f64);
            let start = Instant::now();
            for t in &batch {
                metrics::histogram!("relit_queue_wait_seconds").record((start - t.arrived).as_secs_f64());
            }
            if take_fault(&self.config.inject_worker_exit) {
                panic!("injected worker exit (PoolConfig::inject_worker_exit)");
            }
            let tasks = std::mem::take(&mut batch);
            let inject = take_fault(&self.config.inject_panics);
            let dev = &self.dev;
            // A panic in a batch loses that batch's frames (their reply senders drop, and
            // each session answers its frame with INTERNAL and goes on), never the worker.
            let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                self.rayon.install(|| {
                    if inject {
                        panic!("injected fault (PoolConfig::inject_panics)");
                    }
                    match dev {
                        Some(d) => run_batch_gpu(tasks, start, d),
                        None => run_batch(tasks, start),
                    }
                })
            }));
            let done = match run {
                Ok(done) => done,
                Err(panic) => {
                    let why = panic_text(&panic);
                    tracing::error!(frames = n, "a worker batch panicked: {why}; the worker goes on");
                    metrics::counter!("relit_worker_panics_total").increment(1);
                    self.busy.add(-(taken as isize));
                    holding.set(0);
                    continue;
                }
            };
            let per_frame = start.elapsed().as_secs_f64() / n.max(1) as f64;
            for (reply, mut d) in done {
                d.service_s = per_frame;
                let _ = reply.send(d); // a session that left drops its receiver
            }
            self.busy.add(-(taken as isize));
            holding.set(0);
        }
    }
}

/// One batch on the CPU: every frame started, rendered through the CPU backend's batch
/// ([`Backend::render_batch`]: stages in parallel, one decode per model), then read back and
/// encoded. Frames of different models, tiers or view counts are fine together.
fn run_batch(tasks: Vec<Task>, start: Instant) -> Vec<(tokio::sync::oneshot::Sender<Done>, Done)> {
    run_batch_on(tasks, start, None)
}

/// One batch on a GPU worker: the frames the device takes ([`Backend::takes`]) in one
/// submission, their student decodes sharing one dispatch per layer; the others (texture
/// sessions, per-eye pairs) through the CPU backend's batch on the worker's threads.
fn run_batch_gpu(tasks: Vec<Task>, start: Instant, dev: &GpuDevice) -> Vec<(tokio::sync::oneshot::Sender<Done>, Done)> {
    run_batch_on(tasks, start, Some(dev))
}

fn run_batch_on(
    tasks: Vec<Task>,
    start: Instant,
    dev: Option<&GpuDevice>,
) -> Vec<(tokio::sync::oneshot::Sender<Done>, Done)> {
    let n = tasks.len();
    let mut items: Vec<Item> = tasks
        .into_iter()
        .map(|t| {
            let queued = (start - t.arrived).as_secs_f64();
            let mut s = t.session;
            let fl = s.start(t.frame, queued, n);
            (s, fl, t.reply)
        })
        .collect();
    // Which backend renders each started frame, and what came of it.
    let mut results: Vec<Option<(Result<Timings, RenderError>, bool)>> = items.iter().map(|_| None).collect();
    {
        let mut cpu: Vec<(usize, BatchFrame<'_, Renderer>)> = Vec::new();
        let mut gpu: Vec<(usize, BatchFrame<'_, GpuFrame>)> = Vec::new();
        let mut refused: Vec<(usize, FrameError)> = Vec::new();
        for (k, (s, fl, _)) in items.iter_mut().enumerate() {
            let Ok(f) = fl else { continue };
            let Some(d) = dev else {
                cpu.push((k, s.cpu(f)));
                continue;
            };
            // Borrowck: try the device, and fall back to the CPU when it does not take it.
            let s: &mut Session = s;
            let takes = match s.gpu(f, d) {
                Ok(Some(_)) => true,
                Ok(None) => false,
                Err(e) => {
                    refused.push((k, e));
                    continue;
                }
            };
            if takes {
                let Ok(Some(b)) = s.gpu(f, d) else { unreachable!("the device took it above") };
                gpu.push((k, b));
            } else {
                cpu.push((k, s.cpu(f)));
            }
        }
        if !gpu.is_empty() {
            let mut frames: Vec<BatchFrame<'_, GpuFrame>> = Vec::with_capacity(gpu.len());
            let mut at = Vec::with_capacity(gpu.len());
            for (k, b) in gpu {
                at.push(k);
                frames.push(b);
            }
            GpuFrame::render_batch(&mut frames);
            for (k, f) in at.into_iter().zip(frames) {
                results[k] = Some((f.result, true));
            }
        }
        if !cpu.is_empty() {
            let mut frames: Vec<BatchFrame<'_, Renderer>> = Vec::with_capacity(cpu.len());
            let mut at = Vec::with_capacity(cpu.len());
            for (k, b) in cpu {
                at.push(k);
                frames.push(b);
            }
            Renderer::render_batch(&mut frames);
            for (k, f) in at.into_iter().zip(frames) {
                results[k] = Some((f.result, false));
            }
        }
        for (k, e) in refused {
            items[k].1 = Err(e);
        }
    }
    items
        .into_par_iter()
        .zip(results)
        .map(|((mut s, fl, reply), r)| {
            let r = match (fl, r) {
                (Ok(f), Some((t, on_gpu))) => s.done(f, t, on_gpu),
                (Ok(_), None) => unreachable!("every started frame was rendered"),
                (Err(e), _) => Err(e),
            };
            (reply, Done { session: s, reply: r, service_s: 0.0 })
        })
        .collect()
}
