//! Errors. Each layer has its own `thiserror` enum: `CameraError`, `PoseError`, `GltfError`,
//! `BundleError`, `EnvmapError`, `CaptureError`, `RenderError`, `GpuError`, `EncodeError`,
//! `WeightsError`, `ModelError`, `NnError`, `PoolError` and the service's `FrameError`. Every
//! variant has a stable `kind()`, a snake_case label that metrics use and that the service
//! maps to a gRPC status in one place (`server::refusal`). `anyhow` is for `main` and the
//! command line only.

/// A value outside what a field accepts: the field, what it accepts, and the value given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{field}` must be {expected}, got {value}")]
pub struct InvalidValue {
    pub field: &'static str,
    pub expected: String,
    /// The value as given (`Debug`-formatted, so strings show their quotes).
    pub value: String,
}

impl InvalidValue {
    pub fn new(field: &'static str, expected: impl Into<String>, value: impl std::fmt::Debug) -> InvalidValue {
        InvalidValue { field, expected: expected.into(), value: format!("{value:?}") }
    }

    pub fn kind(&self) -> &'static str {
        "invalid_value"
    }
}
