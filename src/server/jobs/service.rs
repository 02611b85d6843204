//! The gRPC face of the job store: submit, get, cancel, watch and a chunked fetch of results.

use super::Jobs;
use crate::server::proto;
use crate::server::refusal::Refusal;
use std::path::Path;
use std::sync::Arc;
use tonic::{Request, Response, Status};

/// The gRPC face of the job store.
pub struct JobService {
    pub jobs: Arc<Jobs>,
}

type JobStream = std::pin::Pin<Box<dyn tokio_stream::Stream<Item = Result<proto::Job, Status>> + Send>>;
/// Bytes per Fetch chunk.
pub const FETCH_CHUNK: usize = 64 * 1024;

type ChunkStream = std::pin::Pin<Box<dyn tokio_stream::Stream<Item = Result<proto::ResultChunk, Status>> + Send>>;

#[tonic::async_trait]
impl proto::jobs_server::Jobs for JobService {
    type WatchStream = JobStream;
    type FetchStream = ChunkStream;

    async fn submit(&self, req: Request<proto::SubmitJobRequest>) -> Result<Response<proto::Job>, Status> {
        // The store's writes are fsynced: on the blocking pool, not the async threads that
        // carry every stream's frames.
        let (jobs, req) = (self.jobs.clone(), req.into_inner());
        let job = tokio::task::spawn_blocking(move || jobs.submit(req))
            .await
            .map_err(|_| Refusal::Internal.status("the job store's submit stopped"))??;
        Ok(Response::new(job))
    }
    async fn get(&self, req: Request<proto::JobRef>) -> Result<Response<proto::Job>, Status> {
        Ok(Response::new(self.jobs.get(&req.into_inner().id)?))
    }
    async fn cancel(&self, req: Request<proto::JobRef>) -> Result<Response<proto::Job>, Status> {
        Ok(Response::new(self.jobs.cancel(&req.into_inner().id, std::time::Duration::from_secs(10)).await?))
    }
    async fn watch(&self, req: Request<proto::JobRef>) -> Result<Response<JobStream>, Status> {
        let mut rx = self.jobs.watch(&req.into_inner().id)?;
        let (tx, out) = tokio::sync::mpsc::channel(8);
        tokio::spawn(async move {
            loop {
                let rec = rx.borrow_and_update().clone();
                if tx.send(Ok(rec.proto())).await.is_err() || rec.state.terminal() {
                    break;
                }
                if rx.changed().await.is_err() {
                    break;
                }
            }
        });
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(out))))
    }
    /// The result, streamed from disk in chunks of [`FETCH_CHUNK`] bytes: at most a few
    /// chunks are in memory per call (the channel's capacity), however large the result. The
    /// open file stays readable if the job is swept meanwhile (results are replaced by
    /// rename, never rewritten in place).
    async fn fetch(&self, req: Request<proto::JobRef>) -> Result<Response<ChunkStream>, Status> {
        let path = self.jobs.result_path(&req.into_inner().id)?;
        let unreadable = |path: &Path, e: std::io::Error| {
            tracing::error!("reading {}: {e}", path.display());
            Refusal::Internal.status(format!("the job's result could not be read: {}", e.kind()))
        };
        let p = path.clone();
        let opened = tokio::task::spawn_blocking(move || {
            let f = std::fs::File::open(&p)?;
            let total = f.metadata()?.len();
            Ok::<_, std::io::Error>((f, total))
        })
        .await
        .map_err(|e| Refusal::Internal.status(e.to_string()))?;
        let (file, total) = opened.map_err(|e| unreadable(&path, e))?;
        let (tx, rx) = tokio::sync::mpsc::channel::<Result<proto::ResultChunk, Status>>(4);
        tokio::spawn(async move {
            let mut file = Some(file);
            let mut offset = 0u64;
            while offset < total {
                let want = FETCH_CHUNK.min((total - offset) as usize);
                // Each chunk read on the blocking pool; no thread waits on a slow client.
                let mut f = file.take().expect("the file is handed back after each read");
                let read = tokio::task::spawn_blocking(move || {
                    let mut data = vec![0u8; want];
                    let r = std::io::Read::read_exact(&mut f, &mut data);
                    (f, r.map(|_| data))
                })
                .await;
                let chunk = match read {
                    Ok((f, Ok(data))) => {
                        file = Some(f);
                        Ok(proto::ResultChunk { offset, total, data })
                    }
                    Ok((_, Err(e))) => Err(unreadable(&path, e)),
                    Err(e) => Err(Refusal::Internal.status(e.to_string())),
                };
                let failed = chunk.is_err();
                if tx.send(chunk).await.is_err() || failed {
                    return; // the client left, or the read failed (and was sent)
                }
                offset += want as u64;
            }
        });
        Ok(Response::new(Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))))
    }
}
