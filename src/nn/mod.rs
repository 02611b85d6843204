//! Networks (Section 4 of the paper): the OLAT teacher, the student, the DRAM-style bottleneck
//! baseline, their inputs, weights, training and evaluation. See [`net`] for the architecture.
//!
//! Without the `render` feature only what validation reads is here: the model choice
//! ([`registry::Choice`], [`registry::ModelError`]) and whether the shipped weights apply
//! ([`shipped::applies_to`]).

#[cfg(feature = "render")]
pub mod eval;
#[cfg(feature = "render")]
pub mod geom;
#[cfg(feature = "render")]
pub mod infer;
#[cfg(feature = "render")]
pub mod inputs;
#[cfg(feature = "render")]
pub mod net;
#[cfg(feature = "render")]
pub mod plot;
pub mod registry;
pub mod shipped;
#[cfg(feature = "render")]
pub mod student;
#[cfg(feature = "render")]
pub mod teacher;
#[cfg(feature = "render")]
pub mod train;
#[cfg(feature = "render")]
pub mod weights;

#[cfg(feature = "render")]
use std::path::{Path, PathBuf};

/// Errors of the networks' layer: loading and checking weights, building inputs, training
/// and evaluating. `kind()` is stable (metrics, statuses).
#[cfg(feature = "render")]
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    #[error(transparent)]
    Weights(#[from] weights::WeightsError),
    #[error(transparent)]
    Invalid(#[from] crate::error::InvalidValue),
    #[error(transparent)]
    Render(#[from] crate::frame::RenderError),
    #[error(transparent)]
    Camera(#[from] crate::camera::CameraError),
    #[error(transparent)]
    Capture(#[from] crate::capture::format::CaptureError),
    #[error(transparent)]
    Envmap(#[from] crate::envmap::EnvmapError),
    #[error(transparent)]
    Encode(#[from] crate::encode::EncodeError),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// A network spec or weights this code cannot run (layout, sizes).
    #[error("network: {0}")]
    Spec(String),
    /// A data set, capture or scene a run cannot use (no samples, a missing hand).
    #[error("{0}")]
    Data(String),
    /// A checkpoint that does not resume (optimiser state, step).
    #[error("{}: {msg}", path.display())]
    Checkpoint { path: PathBuf, msg: String },
    /// A plot that could not be drawn (font, backend).
    #[error("plot: {0}")]
    Plot(String),
}

#[cfg(feature = "render")]
impl NnError {
    pub fn kind(&self) -> &'static str {
        match self {
            NnError::Weights(e) => e.kind(),
            NnError::Invalid(e) => e.kind(),
            NnError::Render(e) => e.kind(),
            NnError::Camera(e) => e.kind(),
            NnError::Capture(e) => e.kind(),
            NnError::Envmap(e) => e.kind(),
            NnError::Encode(e) => e.kind(),
            NnError::Io { .. } => "io",
            NnError::Spec(_) => "spec",
            NnError::Data(_) => "data",
            NnError::Checkpoint { .. } => "checkpoint",
            NnError::Plot(_) => "plot",
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl FnOnce(std::io::Error) -> NnError + '_ {
        move |source| NnError::Io { path: path.to_path_buf(), source }
    }

    pub fn data(msg: impl Into<String>) -> NnError {
        NnError::Data(msg.into())
    }
}
