//! relit: neural relighting of articulated hand models (after RelightableHands, CVPR 2023).
//!
//! Module dependencies run one way (STYLE.md 1):
//! `math`, `camera` → `subject`, `envmap` → `features`, `mvp` → `render` → `encode` → `cli`;
//! `gpu` mirrors the stages (it reads their data types) and nothing below depends on it.

// Numeric kernels index several parallel arrays by the same loop variable; iterator chains
// would hide that, so this lint is off crate-wide.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod camera;
pub mod capture;
pub mod cli;
pub mod encode;
pub mod envmap;
pub mod features;
pub mod frame;
pub mod fuzzing;
pub mod gpu;
pub mod math;
pub mod mvp;
pub mod nn;
pub mod scene;
pub mod server;
pub mod silhouette;
pub mod subject;
pub mod trade;
