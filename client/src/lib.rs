//! The relit wire, for clients: the generated prost messages and tonic stubs of `relit.v1`
//! (`proto/relit/v1/relit.proto`, whose comments are the contract: units, axes, limits and
//! status codes), the encoded descriptor set that the server registers for reflection, and a
//! recorded demo hand ([`demo`]) that a test client can stream without the renderer.
//!
//! A client that streams the demo hand and counts the frames that come back:
//!
//! ```no_run
//! # async fn f() -> Result<(), Box<dyn std::error::Error>> {
//! use relit_client::{demo, proto::relit_client::RelitClient};
//! let mut client = RelitClient::connect("http://127.0.0.1:50051").await?;
//! let requests = demo::requests(256, 120); // `open`, then 120 frames
//! let mut replies = client.stream(tokio_stream::iter(requests)).await?.into_inner();
//! while let Some(reply) = replies.message().await? {
//!     if let Some(e) = &reply.error {
//!         eprintln!("frame {}: {} ({})", reply.seq, e.message, e.field); // the stream goes on
//!     }
//! }
//! # Ok(()) }
//! ```
//!
//! The server's own crate (`relit`) re-exports [`proto`] as `relit::server::proto`, so both
//! sides compile the one contract.

pub mod demo;

/// The generated code of `relit.v1`: messages, `relit_client`/`jobs_client` stubs, and the
/// server traits that `relit` implements.
pub mod proto {
    tonic::include_proto!("relit.v1");
    /// Encoded descriptor set of `relit.v1`, for server reflection.
    pub const DESCRIPTOR: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/relit_descriptor.bin"));
}
