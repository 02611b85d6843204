//! Offline render jobs (the teacher endpoint): queued, run one at a time at low priority, with
//! progress, cancellation and persistence. The renderer is the OLAT teacher summed over the
//! envmap's grid lights (model "teacher", where shipped weights apply) or the light stage's
//! path tracer (model "reference", any subject).
//!
//! Low priority: the job thread is niced, renders with one core of its own, and before each
//! slice of work (a batch of lights, a band of rows) waits while the worker pool has real-time
//! frames queued or running ([`super::pool::Pool::wait_idle`], at most [`YIELD_MOST`]).
//!
//! Each job lives in `<job dir>/<id>/`: `request.pb` (the submitted request), `job.json`
//! (state, progress), `partial.bin` while a path-tracer job runs (the rows done so far,
//! rewritten at most every [`CHECKPOINT_EVERY`]) and, when done, `result.exr`; every file is
//! written atomically. On start, finished jobs are served again and queued or running ones
//! resume: a path-tracer job from its last checkpointed row (the tracer seeds each pixel by
//! its position, so the rows it renders after a resume are the rows it would have rendered),
//! a teacher job from its first light. Progress never goes backwards. At most
//! `max_jobs` are queued or running; finished and cancelled folders older than the
//! retention are removed.
//!
//! The rooms: this file holds the store and its worker; `render` the two renderers a job
//! runs; `checkpoint` the codecs of their checkpoints; `service` the gRPC face.

mod checkpoint;
mod render;
mod service;

pub use checkpoint::{read_teacher_partial, write_partial, write_teacher_partial};
pub use service::{JobService, FETCH_CHUNK};

use super::proto;
use super::refusal::Refusal;
use super::validate::{self, JobModel};
use crate::subject::Subject;
use prost::Message;

/// Why a job failed; its message is the job's `error`, its kind the metric label.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("request.pb: {0}")]
    Request(#[from] prost::DecodeError),
    /// The stored request no longer validates (the subject or a model went away).
    #[error("{0}")]
    Invalid(String),
    #[error("no teacher weights for this subject")]
    NoTeacher,
    #[error(transparent)]
    Nn(#[from] crate::nn::NnError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Encode(#[from] crate::encode::EncodeError),
}

impl JobError {
    pub fn kind(&self) -> &'static str {
        match self {
            JobError::Io { .. } => "io",
            JobError::Request(_) => "request",
            JobError::Invalid(_) => "invalid",
            JobError::NoTeacher => "no_teacher",
            JobError::Nn(e) => e.kind(),
            JobError::Gpu(e) => e.kind(),
            JobError::Encode(e) => e.kind(),
        }
    }

    /// What a client is told (`Job.error`): the error without server paths (a file is named
    /// by its name in the job's folder). The full error goes to the log.
    pub fn client_message(&self) -> String {
        match self {
            JobError::Io { path, source } => {
                let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                format!("{name}: {}", source.kind())
            }
            JobError::Encode(e) => format!("writing the result failed ({})", e.kind()),
            e => e.to_string(),
        }
    }

    fn io(path: &Path) -> impl FnOnce(std::io::Error) -> JobError + '_ {
        move |source| JobError::Io { path: path.to_path_buf(), source }
    }
}
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use tokio::sync::watch;
use tonic::Status;

const BAND_ROWS: usize = 8;
/// Most time between two checkpoints of a path-tracer job's rows.
pub const CHECKPOINT_EVERY: std::time::Duration = std::time::Duration::from_secs(2);
/// Longest a job slice waits for the real-time frames to drain.
pub const YIELD_MOST: std::time::Duration = std::time::Duration::from_millis(500);

fn default_model() -> String {
    JobModel::Reference.name().into()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl State {
    fn proto(self) -> proto::JobState {
        match self {
            State::Queued => proto::JobState::Queued,
            State::Running => proto::JobState::Running,
            State::Done => proto::JobState::Done,
            State::Failed => proto::JobState::Failed,
            State::Cancelled => proto::JobState::Cancelled,
        }
    }
    fn terminal(self) -> bool {
        matches!(self, State::Done | State::Failed | State::Cancelled)
    }
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    pub id: String,
    pub state: State,
    pub progress: f32,
    pub error: String,
    pub created_ms: u64,
    pub result_bytes: u64,
    /// "teacher" or "reference" (records from before the teacher existed are "reference").
    #[serde(default = "default_model")]
    pub model: String,
    /// When the job reached a terminal state (0: not yet); the retention counts from it.
    #[serde(default)]
    pub finished_ms: u64,
}

impl Record {
    fn proto(&self) -> proto::Job {
        proto::Job {
            id: self.id.clone(),
            state: self.state.proto() as i32,
            progress: self.progress,
            error: self.error.clone(),
            model: self.model.clone(),
            result_bytes: self.result_bytes,
        }
    }
}

struct Entry {
    tx: watch::Sender<Record>,
    cancel: Arc<AtomicBool>,
}

/// The job store and its worker.
pub struct Jobs {
    dir: PathBuf,
    subjects: Vec<Arc<Subject>>,
    entries: Mutex<HashMap<String, Arc<Entry>>>,
    queue: std::sync::mpsc::Sender<String>,
    counter: AtomicU64,
    /// The real-time pool jobs yield to (None: jobs run whenever they like).
    pool: Option<Arc<super::pool::Pool>>,
    limits: JobLimits,
}

/// How many jobs the store takes and how long it keeps finished ones.
#[derive(Clone, Copy, Debug)]
pub struct JobLimits {
    /// Most jobs queued or running at once (RESOURCE_EXHAUSTED beyond).
    pub max_jobs: usize,
    /// Finished, failed and cancelled jobs' folders are removed this long after they end.
    pub retention: std::time::Duration,
    /// At most this many ended jobs are kept (the oldest ended go first).
    pub retention_count: usize,
    /// ... and at most this many bytes of their results.
    pub retention_bytes: u64,
}

impl Default for JobLimits {
    fn default() -> Self {
        JobLimits {
            max_jobs: 64,
            retention: std::time::Duration::from_secs(7 * 24 * 3600),
            retention_count: 256,
            retention_bytes: 4 << 30,
        }
    }
}

/// Whether `id` may name a job folder: `job-` then 1 to 76 ASCII letters, digits, `_` or
/// `-` (what this store makes is `job-<ms>-<n>`): no separator, no dot, nothing a path could
/// climb out of the job directory with. The only ids whose folders the store reads, writes
/// or removes.
pub fn valid_id(id: &str) -> bool {
    id.strip_prefix("job-").is_some_and(|rest| {
        !rest.is_empty()
            && rest.len() <= 76
            && rest.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
    })
}

fn now_ms() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_millis() as u64).unwrap_or(0)
}

impl Jobs {
    /// Open (or create) the job directory, reload every job and start the worker.
    pub fn open(
        dir: &Path,
        subjects: Vec<Arc<Subject>>,
        pool: Option<Arc<super::pool::Pool>>,
        limits: JobLimits,
    ) -> std::io::Result<Arc<Jobs>> {
        std::fs::create_dir_all(dir)?;
        let (tx, rx) = std::sync::mpsc::channel::<String>();
        let jobs = Arc::new(Jobs {
            dir: dir.to_path_buf(),
            subjects,
            entries: Mutex::new(HashMap::new()),
            queue: tx,
            counter: AtomicU64::new(0),
            pool,
            limits,
        });
        let mut pending: Vec<Record> = Vec::new();
        for e in std::fs::read_dir(dir)? {
            let p = e?.path();
            let Ok(bytes) = std::fs::read(p.join("job.json")) else { continue };
            let Ok(mut rec) = serde_json::from_slice::<Record>(&bytes) else { continue };
            // The record's id names folders later written and removed: it must be one this
            // store makes and the folder it was found in.
            let folder = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if !valid_id(&rec.id) || rec.id != folder {
                tracing::warn!("skipping {}: its job.json names id {:?}", p.display(), rec.id);
                continue;
            }
            if rec.state == State::Done && !p.join("result.exr").is_file() {
                rec.state = State::Queued; // the result was lost: render again
            }
            if rec.state == State::Running {
                rec.state = State::Queued; // killed mid-render: resume (progress is kept)
            }
            if rec.state == State::Queued {
                pending.push(rec.clone());
            }
            jobs.insert(rec);
        }
        pending.sort_by_key(|r| r.created_ms);
        for r in pending {
            let _ = jobs.queue.send(r.id);
        }
        jobs.sweep();
        let worker = jobs.clone();
        std::thread::Builder::new().name("relit-jobs".into()).spawn(move || worker.work(rx))?;
        // Retention: sweep a few times per retention period (at least once a minute).
        let sweeper = Arc::downgrade(&jobs);
        let every =
            (limits.retention / 4).clamp(std::time::Duration::from_millis(50), std::time::Duration::from_secs(60));
        std::thread::Builder::new().name("relit-jobs-sweep".into()).spawn(move || loop {
            std::thread::sleep(every);
            match sweeper.upgrade() {
                Some(j) => j.sweep(),
                None => break,
            }
        })?;
        Ok(jobs)
    }

    /// Remove the folders (and entries) of jobs that ended more than the retention ago, and
    /// of the oldest ended jobs beyond the retention count or bytes.
    fn sweep(&self) {
        self.sweep_ending(None)
    }

    /// [`Self::sweep`], counting `ending` (a job about to be published as ended) as ended
    /// already: whoever waits on its end (a cancel's reply) hears of it only once the store
    /// is back within its bounds.
    fn sweep_ending(&self, ending: Option<&Record>) {
        let now = now_ms();
        let keep = self.limits.retention.as_millis() as u64;
        let old: Vec<String> = {
            let entries = self.entries.lock().expect("lock");
            // Ended jobs, newest first: (finished, id, result bytes).
            let mut ended: Vec<(u64, String, u64)> = entries
                .iter()
                .filter_map(|(id, e)| {
                    if let Some(r) = ending.filter(|r| &r.id == id) {
                        return Some((r.finished_ms, id.clone(), r.result_bytes));
                    }
                    let r = e.tx.borrow();
                    r.state.terminal().then(|| (r.finished_ms, id.clone(), r.result_bytes))
                })
                .collect();
            ended.sort_unstable_by(|a, b| b.cmp(a));
            let mut bytes = 0u64;
            ended
                .into_iter()
                .enumerate()
                .filter_map(|(i, (finished, id, b))| {
                    bytes = bytes.saturating_add(b);
                    let expired = finished > 0 && now.saturating_sub(finished) >= keep;
                    let over = i >= self.limits.retention_count || bytes > self.limits.retention_bytes;
                    (expired || over).then_some(id)
                })
                .collect()
        };
        for id in old {
            self.entries.lock().expect("lock").remove(&id);
            if let Err(e) = std::fs::remove_dir_all(self.job_dir(&id)) {
                tracing::warn!("removing expired job {id}: {e}");
            }
            metrics::counter!("relit_teacher_jobs_expired_total").increment(1);
        }
    }

    fn active(&self) -> usize {
        self.entries.lock().expect("lock").values().filter(|e| !e.tx.borrow().state.terminal()).count()
    }

    fn insert(&self, rec: Record) -> Arc<Entry> {
        let e = Arc::new(Entry { tx: watch::channel(rec.clone()).0, cancel: Arc::new(AtomicBool::new(false)) });
        self.entries.lock().expect("lock").insert(rec.id.clone(), e.clone());
        e
    }

    fn entry(&self, id: &str) -> Result<Arc<Entry>, Status> {
        self.entries
            .lock()
            .expect("lock")
            .get(id)
            .cloned()
            .ok_or_else(|| Refusal::NotFound.status(format!("job {id:?}")))
    }

    fn job_dir(&self, id: &str) -> PathBuf {
        self.dir.join(id)
    }

    /// Persist and publish a record.
    fn update(&self, e: &Entry, f: impl FnOnce(&mut Record)) {
        let mut rec = e.tx.borrow().clone();
        let progress = rec.progress;
        f(&mut rec);
        // Progress never goes backwards (a resumed teacher job starts its lights over).
        rec.progress = rec.progress.max(progress);
        if rec.state.terminal() && rec.finished_ms == 0 {
            rec.finished_ms = now_ms();
        }
        let path = self.job_dir(&rec.id).join("job.json");
        if let Err(err) = crate::encode::write_atomic(&path, &serde_json::to_vec_pretty(&rec).expect("record")) {
            tracing::error!("persisting {}: {err}", path.display());
        }
        metrics::counter!("relit_teacher_jobs_total", "state" => format!("{:?}", rec.state).to_lowercase())
            .increment(1);
        if rec.state.terminal() {
            self.sweep_ending(Some(&rec));
        }
        e.tx.send_replace(rec);
        let (mut queued, mut running) = (0, 0);
        for e in self.entries.lock().expect("lock").values() {
            match e.tx.borrow().state {
                State::Queued => queued += 1,
                State::Running => running += 1,
                _ => {}
            }
        }
        metrics::gauge!("relit_jobs", "state" => "queued").set(queued as f64);
        metrics::gauge!("relit_jobs", "state" => "running").set(running as f64);
    }

    /// Validate and queue a request; returns the new job.
    pub fn submit(&self, req: proto::SubmitJobRequest) -> Result<proto::Job, Status> {
        let model = validate::job(&req, &self.subjects)?.model;
        let active = self.active();
        if active >= self.limits.max_jobs {
            return Err(Refusal::JobsFull.status(format!(
                "{active} jobs are queued or running, the most the server takes (--max-jobs {}); retry later",
                self.limits.max_jobs
            )));
        }
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let id = format!("job-{}-{n}", now_ms());
        let dir = self.job_dir(&id);
        // A submit that fails leaves nothing behind (and names no server path).
        let made = std::fs::create_dir(&dir)
            .and_then(|()| crate::encode::write_atomic(&dir.join("request.pb"), &req.encode_to_vec()));
        if let Err(e) = made {
            let _ = std::fs::remove_dir_all(&dir);
            tracing::error!("creating job {id} in {}: {e}", dir.display());
            return Err(Refusal::Internal.status(format!("the job store could not take the job: {}", e.kind())));
        }
        let rec = Record {
            id: id.clone(),
            state: State::Queued,
            progress: 0.0,
            error: String::new(),
            created_ms: now_ms(),
            result_bytes: 0,
            model: model.name().into(),
            finished_ms: 0,
        };
        let e = self.insert(rec.clone());
        self.update(&e, |_| {});
        self.queue.send(id).map_err(|_| Refusal::Unavailable.status("the job worker stopped"))?;
        Ok(rec.proto())
    }

    pub fn get(&self, id: &str) -> Result<proto::Job, Status> {
        Ok(self.entry(id)?.tx.borrow().proto())
    }

    /// Cancel a job and reply with the state it is in once the cancel took: CANCELLED (or
    /// DONE / FAILED when it ended first). A running job stops at its next slice, within
    /// `wait`; only if it has not by then does the reply say RUNNING.
    pub async fn cancel(self: &Arc<Self>, id: &str, wait: std::time::Duration) -> Result<proto::Job, Status> {
        let e = self.entry(id)?;
        e.cancel.store(true, Ordering::SeqCst);
        if e.tx.borrow().state == State::Queued {
            // The record's write is fsynced: on the blocking pool.
            let (me, e) = (self.clone(), e.clone());
            tokio::task::spawn_blocking(move || me.update(&e, |r| r.state = State::Cancelled))
                .await
                .map_err(|_| Refusal::Internal.status("the job store's cancel stopped"))?;
        }
        let mut rx = e.tx.subscribe();
        let _ = tokio::time::timeout(wait, async {
            while !rx.borrow_and_update().state.terminal() {
                if rx.changed().await.is_err() {
                    break;
                }
            }
        })
        .await;
        let job = e.tx.borrow().proto();
        Ok(job)
    }

    pub fn watch(&self, id: &str) -> Result<watch::Receiver<Record>, Status> {
        Ok(self.entry(id)?.tx.subscribe())
    }

    pub fn result_path(&self, id: &str) -> Result<PathBuf, Status> {
        let e = self.entry(id)?;
        let rec = e.tx.borrow().clone();
        if rec.state != State::Done {
            return Err(
                Refusal::FailedPrecondition.status(format!("job {id:?} is {:?}, not done", rec.state).to_lowercase())
            );
        }
        Ok(self.job_dir(id).join("result.exr"))
    }

    fn work(self: Arc<Self>, rx: std::sync::mpsc::Receiver<String>) {
        // Low priority: one niced thread of our own, apart from the pool the sessions use.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .thread_name(|_| "relit-job-render".into())
            .start_handler(|_| super::service::nice())
            .build()
            .expect("pool");
        super::service::nice();
        while let Ok(id) = rx.recv() {
            let Ok(e) = self.entry(&id) else { continue };
            if e.tx.borrow().state != State::Queued || e.cancel.load(Ordering::SeqCst) {
                continue;
            }
            self.update(&e, |r| r.state = State::Running);
            let t0 = std::time::Instant::now();
            let res = pool.install(|| self.run(&id, &e));
            metrics::histogram!("relit_teacher_job_seconds").record(t0.elapsed().as_secs_f64());
            match res {
                Ok(Some(bytes)) => self.update(&e, |r| {
                    r.state = State::Done;
                    r.progress = 1.0;
                    r.result_bytes = bytes;
                }),
                Ok(None) => self.update(&e, |r| r.state = State::Cancelled),
                Err(err) => {
                    tracing::warn!(job = %id, kind = err.kind(), "job failed: {err}");
                    self.update(&e, |r| {
                        r.state = State::Failed;
                        r.error = err.client_message();
                    })
                }
            }
        }
    }

    /// Before each slice: wait for the real-time frames; false when the job was cancelled.
    fn slice(&self, e: &Entry) -> bool {
        if let Some(p) = &self.pool {
            p.wait_idle(YIELD_MOST);
        }
        !e.cancel.load(Ordering::SeqCst)
    }
}
