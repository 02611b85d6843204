//! What operators scrape: every metric family described (HELP) and present from the start,
//! every call counted by method and status code at the transport (so refusals the handlers
//! never see, such as a missing token, are counted too), and the process's own resources.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};

/// Counters: (name, help). Each starts at 0 so that a server that has only refused calls
/// still exports every family.
pub const COUNTERS: &[(&str, &str)] = &[
    ("relit_frames_total", "Frames rendered and replied (streams and unary Render)."),
    ("relit_frame_errors_total", "Frames answered with an error instead of an image, by kind."),
    ("relit_frames_dropped_total", "Frames never rendered, by reason (superseded by a newer frame)."),
    ("relit_requests_invalid_total", "Stream messages refused as invalid (answered with a per-frame error)."),
    ("relit_requests_total", "gRPC calls by method and the status code they ended with at the transport."),
    ("relit_requests_refused_total", "gRPC calls refused (non-OK status) by method and code."),
    ("relit_sessions_refused_total", "Sessions refused at open, by reason (max_sessions, capacity)."),
    ("relit_sessions_expired_total", "Streams closed after the idle timeout without a valid frame."),
    ("relit_sessions_stalled_total", "Streams closed because their client read no reply for the idle timeout."),
    ("relit_worker_panics_total", "Worker batches that panicked (their frames answered INTERNAL; the worker goes on)."),
    (
        "relit_worker_restarts_total",
        "Worker loops restarted after a panic outside a batch (the frames in hand answered INTERNAL).",
    ),
    ("relit_envmap_uploads_total", "Envmap uploads by result (decoded, cached, busy, or the decode error's kind)."),
    ("relit_cache_lookups_total", "Per-session cache lookups by cache and result."),
    ("relit_teacher_jobs_total", "Job state changes, by the state entered."),
    (
        "relit_teacher_jobs_resumed_total",
        "Jobs (path tracer or CPU teacher) resumed from a checkpoint after a restart.",
    ),
    ("relit_teacher_jobs_expired_total", "Ended jobs removed after the retention."),
];

/// Gauges: (name, help).
pub const GAUGES: &[(&str, &str)] = &[
    ("relit_workers_live", "Worker threads running (health is NOT_SERVING at 0)."),
    ("relit_sessions_active", "Streams holding a session slot."),
    ("relit_queue_depth", "Frames queued on the worker pool."),
    ("relit_admitted_load", "Admitted streams' fps x measured frame cost, as a share of the workers."),
    ("relit_jobs", "Jobs by state (queued, running)."),
    ("relit_process_resident_bytes", "Resident set size of the server process."),
    ("relit_process_open_fds", "Open file descriptors of the server process."),
    ("relit_process_threads", "Threads of the server process."),
];

/// Histograms: (name, help).
pub const HISTOGRAMS: &[(&str, &str)] = &[
    ("relit_frame_seconds", "End to end per frame: receipt of the frame to its reply handed to the transport."),
    ("relit_queue_wait_seconds", "Time a frame waited for a worker."),
    ("relit_stage_seconds", "Per frame, seconds in each render stage (summed over its views)."),
    ("relit_batch_size", "Frames per worker batch."),
    ("relit_decode_batch_hands", "Hands per decoder pass."),
    ("relit_teacher_job_seconds", "Wall time of a job's run."),
];

/// Describe every family and give the unlabelled ones a zero sample.
pub fn describe() {
    for &(name, help) in COUNTERS {
        metrics::describe_counter!(name, help);
        metrics::counter!(name).increment(0);
    }
    for &(name, help) in GAUGES {
        metrics::describe_gauge!(name, help);
        if name != "relit_jobs" {
            metrics::gauge!(name).increment(0.0);
        }
    }
    for &(name, help) in HISTOGRAMS {
        metrics::describe_histogram!(name, help);
    }
    sample_process();
    for s in ["queued", "running"] {
        metrics::gauge!("relit_jobs", "state" => s).increment(0.0);
    }
}

/// The process's resident memory, open descriptors and threads, from /proc (Linux); call
/// before each scrape.
pub fn sample_process() {
    if let Ok(statm) = std::fs::read_to_string("/proc/self/statm") {
        if let Some(pages) = statm.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()) {
            // SAFETY: sysconf has no memory effects.
            let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(1) as f64;
            metrics::gauge!("relit_process_resident_bytes").set(pages * page);
        }
    }
    if let Ok(d) = std::fs::read_dir("/proc/self/fd") {
        metrics::gauge!("relit_process_open_fds").set(d.count() as f64);
    }
    if let Ok(status) = std::fs::read_to_string("/proc/self/status") {
        if let Some(n) =
            status.lines().find_map(|l| l.strip_prefix("Threads:")).and_then(|v| v.trim().parse::<f64>().ok())
        {
            metrics::gauge!("relit_process_threads").set(n);
        }
    }
}

/// The snake_case name of a gRPC status code number.
pub fn code_name(code: i32) -> &'static str {
    match code {
        0 => "ok",
        1 => "cancelled",
        2 => "unknown",
        3 => "invalid_argument",
        4 => "deadline_exceeded",
        5 => "not_found",
        6 => "already_exists",
        7 => "permission_denied",
        8 => "resource_exhausted",
        9 => "failed_precondition",
        10 => "aborted",
        11 => "out_of_range",
        12 => "unimplemented",
        13 => "internal",
        14 => "unavailable",
        15 => "data_loss",
        16 => "unauthenticated",
        _ => "other",
    }
}

/// Label of every call to a path no service or page route answers: one series however many
/// unknown paths clients try (no label value comes from a client string).
pub const UNKNOWN_METHOD: &str = "unknown";

/// The method label of a request path: "/relit.v1.Relit/Stream" → "Relit/Stream" for every
/// method the served descriptor sets declare (relit.v1, health, reflection v1 and v1alpha),
/// "web/…" for the viewer's own routes, and [`UNKNOWN_METHOD`] for anything else.
pub fn method_name(path: &str) -> &'static str {
    known_methods().get(path).copied().unwrap_or_else(|| match path {
        "/" => "web/index",
        "/viewer.js" => "web/viewer.js",
        "/scene.json" => "web/scene.json",
        p if super::web::MODULES.iter().any(|(m, _)| *m == p) => "web/module",
        p if p.strip_prefix("/envmap/").is_some_and(|f| !f.is_empty() && !f.contains('/')) => "web/envmap",
        _ => UNKNOWN_METHOD,
    })
}

/// "/pkg.Service/Method" → "Service/Method" for every method of the descriptor sets the
/// server registers with reflection, built once.
fn known_methods() -> &'static std::collections::HashMap<String, &'static str> {
    use prost::Message;
    static KNOWN: std::sync::OnceLock<std::collections::HashMap<String, &'static str>> = std::sync::OnceLock::new();
    KNOWN.get_or_init(|| {
        let sets = [
            super::proto::DESCRIPTOR,
            tonic_health::pb::FILE_DESCRIPTOR_SET,
            tonic_reflection::pb::v1::FILE_DESCRIPTOR_SET,
            tonic_reflection::pb::v1alpha::FILE_DESCRIPTOR_SET,
        ];
        let mut known = std::collections::HashMap::new();
        for bytes in sets {
            // The sets are compiled into the binary; one that does not decode declares nothing.
            let Ok(set) = prost_types::FileDescriptorSet::decode(bytes) else { continue };
            for file in &set.file {
                let pkg = file.package();
                for svc in &file.service {
                    for m in &svc.method {
                        let full =
                            if pkg.is_empty() { svc.name().to_string() } else { format!("{pkg}.{}", svc.name()) };
                        let label: &'static str = Box::leak(format!("{}/{}", svc.name(), m.name()).into_boxed_str());
                        known.insert(format!("/{full}/{}", m.name()), label);
                    }
                }
            }
        }
        known
    })
}

/// Count one call: `grpc_status` from the response headers (a call refused before any
/// message carries its status there; a stream that started counts as OK here, and its end
/// is counted where it ends).
pub fn count(method: &'static str, grpc_status: Option<i32>) {
    let code = code_name(grpc_status.unwrap_or(0));
    metrics::counter!("relit_requests_total", "method" => method, "code" => code).increment(1);
    if code != "ok" {
        metrics::counter!("relit_requests_refused_total", "method" => method, "code" => code).increment(1);
    }
}

/// The transport layer that counts every call ([`count`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct CountLayer;

impl<S> tower_layer::Layer<S> for CountLayer {
    type Service = Counted<S>;
    fn layer(&self, inner: S) -> Counted<S> {
        Counted { inner }
    }
}

#[derive(Clone, Debug)]
pub struct Counted<S> {
    inner: S,
}

impl<S, B, R> tower_service::Service<http::Request<B>> for Counted<S>
where
    S: tower_service::Service<http::Request<B>, Response = http::Response<R>>,
    S::Future: Send + 'static,
{
    type Response = S::Response;
    type Error = S::Error;
    type Future = Pin<Box<dyn Future<Output = Result<S::Response, S::Error>> + Send>>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, req: http::Request<B>) -> Self::Future {
        let method = method_name(req.uri().path());
        let fut = self.inner.call(req);
        Box::pin(async move {
            let res = fut.await;
            if let Ok(r) = &res {
                let status = r.headers().get("grpc-status").and_then(|v| v.to_str().ok()).and_then(|v| v.parse().ok());
                count(method, status);
            }
            res
        })
    }
}

/// Install the Prometheus recorder once per process (buckets in seconds) and return it.
pub fn metrics_handle() -> metrics_exporter_prometheus::PrometheusHandle {
    static H: std::sync::OnceLock<metrics_exporter_prometheus::PrometheusHandle> = std::sync::OnceLock::new();
    H.get_or_init(|| {
        let buckets = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.033, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0];
        // Counts (frames per batch, hands per decoder pass) get count buckets, not seconds.
        let counts = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0, 64.0];
        let count_metric = |name: &str| metrics_exporter_prometheus::Matcher::Full(name.to_string());
        let recorder = metrics_exporter_prometheus::PrometheusBuilder::new()
            .set_buckets(&buckets)
            .expect("buckets")
            .set_buckets_for_metric(count_metric("relit_batch_size"), &counts)
            .expect("buckets")
            .set_buckets_for_metric(count_metric("relit_decode_batch_hands"), &counts)
            .expect("buckets")
            .build_recorder();
        let handle = recorder.handle();
        let _ = metrics::set_global_recorder(recorder);
        handle
    })
    .clone()
}

/// The metrics port's routes: `GET /metrics` (and HEAD) answers the Prometheus text
/// exposition, sampling the process's own resources first; any other path is 404 and any
/// other method 405.
pub fn metrics_routes() -> axum::Router {
    use axum::http::header;
    let handle = metrics_handle();
    axum::Router::new().route(
        "/metrics",
        axum::routing::get(move || {
            let handle = handle.clone();
            async move {
                sample_process();
                ([(header::CONTENT_TYPE, "text/plain; version=0.0.4")], handle.render())
            }
        }),
    )
}

/// Serve [`metrics_routes`] on `listener` (`relit serve --metrics-listen`) over HTTP/1.1, on
/// the same transport as the service and the viewer's port (tonic's, which runs an axum
/// router), until the process ends.
pub async fn serve_metrics(listener: tokio::net::TcpListener) {
    let r = tonic::transport::Server::builder()
        .accept_http1(true)
        .timeout(std::time::Duration::from_secs(10))
        .add_routes(tonic::service::Routes::from(metrics_routes()))
        .serve_with_incoming(tonic::transport::server::TcpIncoming::from(listener))
        .await;
    if let Err(e) = r {
        tracing::error!("the metrics server stopped: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_and_codes_are_named() {
        assert_eq!(method_name("/relit.v1.Relit/Stream"), "Relit/Stream");
        assert_eq!(method_name("/grpc.health.v1.Health/Check"), "Health/Check");
        assert_eq!(method_name("/relit.v1.Jobs/Submit"), "Jobs/Submit");
        assert_eq!(
            method_name("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"),
            "ServerReflection/ServerReflectionInfo"
        );
        assert_eq!(method_name("/envmap/png"), "web/envmap");
        assert_eq!(method_name("/viewer.js"), "web/viewer.js");
        assert_eq!(method_name("/vendor/three/three.module.js"), "web/module");
        assert_eq!(method_name("/vendor/three/no-such.js"), UNKNOWN_METHOD);
        // Whatever a client makes up shares one label.
        for p in ["/relit.v1.Relit/Nope", "/x.y/z", "/envmap/a/b", "/..", "", "/Relit/Stream", "/relit.v1.Relit"] {
            assert_eq!(method_name(p), UNKNOWN_METHOD, "{p:?}");
        }
        assert_eq!(code_name(8), "resource_exhausted");
        assert_eq!(code_name(16), "unauthenticated");
        assert_eq!(code_name(99), "other");
    }
}
