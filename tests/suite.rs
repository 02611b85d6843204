//! The integration tests, one binary: each file beside this one is a module (`cargo test
//! --release --test suite gpu::` runs one, `suite service::` another). One binary links the
//! library once instead of fourteen times, compiles the tonic, tokio and burn code the files
//! share once, and lets a test that waits on a server or a browser overlap one that computes.

mod common;

mod browser;
mod capture;
mod cli;
mod client_demo;
mod deploy;
mod features;
mod gpu;
mod io;
mod nn;
mod readme;
mod reference;
mod render;
mod service;
mod stability;
