//! The two renderers a job runs: the OLAT teacher over the envmap's grid lights (on the
//! worker pool's device when it has one) and the light stage's path tracer, each resuming
//! from its checkpoint and yielding to the real-time frames before every slice.

use super::checkpoint::{read_partial, read_teacher_partial, write_partial, write_teacher_partial};
use super::{Entry, JobError, Jobs, BAND_ROWS, CHECKPOINT_EVERY};
use crate::capture::reference::{EnvSampler, Light, RefScene, Renderer as PathTracer, Settings};
use crate::mvp::march::Image;
use crate::server::proto;
use crate::server::validate::{self, JobModel};
use prost::Message;
use std::sync::Arc;

impl Jobs {
    /// Render job `id` into its `result.exr`; the result's size, or None when cancelled.
    pub(super) fn run(&self, id: &str, e: &Entry) -> Result<Option<u64>, JobError> {
        let dir = self.job_dir(id);
        let request = dir.join("request.pb");
        let bytes = std::fs::read(&request).map_err(JobError::io(&request))?;
        let req = proto::SubmitJobRequest::decode(bytes.as_slice())?;
        let valid = validate::job(&req, &self.subjects).map_err(|s| JobError::Invalid(s.message().to_string()))?;
        let job = Job { id, entry: e, dir: &dir, req: &req, valid: &valid };
        let mut img = Image::default();
        let finished = match valid.model {
            JobModel::Teacher => self.teacher(&job, &mut img)?,
            JobModel::Reference => self.reference(&job, &mut img)?,
        };
        if !finished {
            return Ok(None);
        }
        let path = dir.join("result.exr");
        crate::encode::write_exr(&path, &img)?;
        let _ = std::fs::remove_file(dir.join("partial.bin"));
        Ok(Some(std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0)))
    }

    /// The OLAT teacher summed over the envmap's grid lights, on the pool's device when it
    /// has one; false when cancelled. Its light sums are checkpointed (every
    /// [`CHECKPOINT_EVERY`] at most) and restored on resume: the straight run's sums, bit for
    /// bit.
    fn teacher(&self, job: &Job, img: &mut Image) -> Result<bool, JobError> {
        let Job { id, entry: e, dir, req, valid } = *job;
        let (open, frame) = (&valid.open, &valid.frame);
        let subject = &open.subject;
        let cam = open.views[0].camera();
        let prepared = crate::frame::Prepared::new(subject.clone(), open.tier);
        let teacher = crate::nn::shipped::teacher(&prepared).ok_or(JobError::NoTeacher)?;
        let (env, yaw) = open.envmap.resolve().map_err(|e| JobError::Invalid(e.to_string()))?;
        let spec = prepared.spec;
        let grid = crate::envmap::LightGrid::from_envmap(&env, spec.env[0], spec.env[1], yaw, 1);
        let share = if req.share == 0.0 { 1.0 } else { req.share };
        let mut last = std::time::Instant::now();
        let mut progress = |d: usize, n: usize| {
            if last.elapsed().as_secs_f64() > 0.2 || d == n {
                // Monotone: a resumed job reports from its checkpoint on.
                self.update(e, |r| r.progress = r.progress.max(d as f32 / n.max(1) as f32 * 0.99));
                last = std::time::Instant::now();
            }
            self.slice(e)
        };
        let partial = dir.join("partial.bin");
        // A checkpoint holds light sums of this teacher only: its weights and how it lights
        // envmaps (a job killed under another build starts over).
        let key = crate::nn::teacher::renders_key(crate::nn::shipped::TEACHER);
        // With a GPU worker, the teacher's per-light network and shadows run there too.
        let r = match self.pool.as_ref().and_then(|p| p.device()) {
            Some(dev) => {
                let px = (cam.width * cam.height) as usize;
                let mut gt = crate::gpu::teacher::GpuTeacher::new(
                    dev.gpu.clone(),
                    dev.kernels.clone(),
                    Arc::new(prepared),
                    &teacher,
                    px,
                )?;
                // The device's light sums are checkpointed per chunk (every 2 s at most)
                // and restored on resume: the straight run's sums, bit for bit.
                let resume =
                    std::fs::read(&partial).ok().and_then(|b| crate::gpu::teacher::GpuSums::from_bytes(&b, &key));
                if let Some(s) = &resume {
                    metrics::counter!("relit_teacher_jobs_resumed_total").increment(1);
                    tracing::info!("job {id} resumes its device teacher sums at chunk {} of {}", s.chunks, s.total);
                }
                let mut saved = std::time::Instant::now();
                let mut failed = None;
                let r = gt.render_image_resume(
                    &frame.hands,
                    &grid,
                    share,
                    &cam,
                    open.knobs.step,
                    img,
                    resume.as_ref(),
                    &mut |d, n, sums| {
                        if d < n && saved.elapsed() >= CHECKPOINT_EVERY {
                            let w = sums().map_err(JobError::from).and_then(|s| {
                                crate::encode::write_atomic(&partial, &s.to_bytes(&key)).map_err(JobError::io(&partial))
                            });
                            if let Err(e) = w {
                                failed = Some(e);
                                return false;
                            }
                            saved = std::time::Instant::now();
                        }
                        progress(d, n)
                    },
                )?;
                if let Some(f) = failed {
                    return Err(f);
                }
                r
            }
            None => {
                // The CPU teacher checkpoints its light sums per hand (every 2 s at most)
                // and resumes from them: bit for bit the straight run's sums.
                let mut sums = read_teacher_partial(&partial, &key).unwrap_or_default();
                if sums.iter().any(|s| s.lights > 0) {
                    metrics::counter!("relit_teacher_jobs_resumed_total").increment(1);
                    let done: usize = sums.iter().map(|s| s.lights).sum();
                    tracing::info!("job {id} resumes its teacher sums at {done} light passes");
                }
                let mut saved = std::time::Instant::now();
                let mut failed = None;
                let r = crate::nn::teacher::render_image_resume(
                    &teacher,
                    &prepared,
                    &frame.hands,
                    &grid,
                    share,
                    &cam,
                    open.knobs.step,
                    img,
                    &mut sums,
                    &mut |d, n, before, cur| {
                        if saved.elapsed() >= CHECKPOINT_EVERY {
                            if let Err(err) = write_teacher_partial(&partial, &key, before, cur) {
                                failed = Some(JobError::Io { path: partial.clone(), source: err });
                                return false;
                            }
                            saved = std::time::Instant::now();
                        }
                        progress(d, n)
                    },
                )?;
                if let Some(f) = failed {
                    return Err(f);
                }
                r
            }
        };
        Ok(r.is_some())
    }

    /// The light stage's path tracer, band by band of [`BAND_ROWS`] rows, its rows
    /// checkpointed (every [`CHECKPOINT_EVERY`] at most) and resumed from; false when
    /// cancelled. It seeds each pixel by its position, so the rows it renders after a resume
    /// are the rows it would have rendered.
    fn reference(&self, job: &Job, img: &mut Image) -> Result<bool, JobError> {
        let Job { id, entry: e, dir, req, valid } = *job;
        let (open, frame) = (&valid.open, &valid.frame);
        let subject = &open.subject;
        let cam = open.views[0].camera();
        let hands: Vec<_> = frame
            .hands
            .iter()
            .map(|h| (Arc::new(subject.hand(h.side).expect("validated").clone()), h.pose.clone()))
            .collect();
        let scene = RefScene::new(&hands);
        let (env, yaw) = open.envmap.resolve().map_err(|e| JobError::Invalid(e.to_string()))?;
        let env = if yaw != 0.0 { env.rotate_yaw(yaw) } else { (*env).clone() };
        let lights = [Light::Env(Arc::new(EnvSampler::new(env)))];
        let settings = Settings {
            spp: if req.spp == 0 { 64 } else { req.spp },
            bounces: req.bounces.unwrap_or(1),
            ..Settings::default()
        };
        let tracer = PathTracer { scene: &scene, lights: &lights, settings };
        img.resize(cam.width as usize, cam.height as usize);
        let h = cam.height as usize;
        let partial = dir.join("partial.bin");
        let mut y = read_partial(&partial, img).unwrap_or(0);
        if y > 0 {
            metrics::counter!("relit_teacher_jobs_resumed_total").increment(1);
            tracing::info!("job {id} resumes at row {y} of {h}");
        }
        let mut saved = std::time::Instant::now();
        while y < h {
            if !self.slice(e) {
                return Ok(false);
            }
            let y1 = (y + BAND_ROWS).min(h);
            tracer.render_rows(&cam, img, y..y1);
            y = y1;
            if y < h && saved.elapsed() >= CHECKPOINT_EVERY {
                write_partial(&partial, img, y).map_err(JobError::io(&partial))?;
                saved = std::time::Instant::now();
            }
            self.update(e, |r| r.progress = y as f32 / h as f32);
        }
        Ok(true)
    }
}

/// What a job's renderer reads: its id and store entry, its folder, the request and what
/// validation resolved from it.
#[derive(Clone, Copy)]
struct Job<'a> {
    id: &'a str,
    entry: &'a Entry,
    dir: &'a std::path::Path,
    req: &'a proto::SubmitJobRequest,
    valid: &'a validate::ValidJob,
}
