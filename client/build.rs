//! Code generation for the gRPC contract in the repository's `proto/` with protox (no system
//! protoc) and tonic-prost-build; the encoded descriptor set is written for server reflection.

use prost::Message;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?).join("../proto");
    println!("cargo:rerun-if-changed={}", root.display());
    let fds = protox::compile(["relit/v1/relit.proto"], [&root])?;
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR")?);
    // prost-build ignores file_descriptor_set_path with compile_fds: write it ourselves.
    std::fs::write(out.join("relit_descriptor.bin"), fds.encode_to_vec())?;
    tonic_prost_build::configure().build_client(true).build_server(true).compile_fds(fds)?;
    Ok(())
}
