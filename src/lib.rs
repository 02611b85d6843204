//! relit: neural relighting of articulated hand models (after RelightableHands, CVPR 2023).
//!
//! Module dependencies run one way (`docs/architecture.md` has the table):
//! `math`, `camera` → `subject`, `envmap` → `features`, `mvp` → `frame` → `nn` → `encode` →
//! `server`, `cli`; `gpu` mirrors the stages (it reads their data types). Errors: one enum
//! per layer, each variant with a stable kind (`error`).

// Numeric kernels index several parallel arrays by the same loop variable; iterator chains
// would hide that, so this lint is off crate-wide.
#![allow(clippy::needless_range_loop)]

pub mod camera;
pub mod capture;
pub mod cli;
pub mod encode;
pub mod envmap;
pub mod error;
pub mod features;
pub mod frame;
#[cfg(any(test, feature = "fuzzing"))]
pub mod fuzzing;
pub mod gpu;
pub mod math;
pub mod mvp;
pub mod nn;
pub mod server;
pub mod subject;
