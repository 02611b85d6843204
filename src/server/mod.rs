//! The gRPC service (tonic): real-time streams of relit hands, a unary render, subject
//! listing, standard health (NOT_SERVING until subjects are loaded) and reflection, and
//! Prometheus metrics on their own port.
//!
//! Frames run on the worker pool (`pool`), which batches the decoder across sessions;
//! offline jobs (`jobs`) run the teacher or the path tracer at low priority.

// Validation, the error table and the demo client's open build without `render` (what the
// request fuzz target needs); the service around them needs the networks and the device.
#[cfg(feature = "render")]
pub mod admission;
pub mod client;
#[cfg(feature = "render")]
pub mod jobs;
#[cfg(feature = "render")]
pub mod pool;
pub mod refusal;
#[cfg(feature = "render")]
mod service;
#[cfg(feature = "render")]
pub mod session;
#[cfg(feature = "render")]
pub mod telemetry;
pub mod validate;
#[cfg(feature = "render")]
pub mod web;

/// The wire, generated in the `relit-client` crate (`client/`) so that clients build it
/// without the renderer.
pub use relit_client::proto;

#[cfg(feature = "render")]
pub use service::*;
