# Multi-stage build of the relit service. The runtime image carries the Vulkan loader and
# Mesa's software Vulkan (llvmpipe) as a fallback for nodes without a GPU driver; on GPU
# nodes the NVIDIA container toolkit mounts the vendor ICD.
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock rustfmt.toml ./
COPY proto proto
COPY client client
COPY src src
# The shipped networks are built into the binary (include_bytes!).
COPY models models
COPY loadtest loadtest
COPY tests tests
RUN cargo build --release --bin relit

FROM debian:bookworm-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends libvulkan1 mesa-vulkan-drivers ca-certificates \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/target/release/relit /usr/local/bin/relit
RUN useradd --system --uid 10001 relit
USER 10001
EXPOSE 50051 9464
# Serving 0.0.0.0 needs RELIT_TOKEN (or RELIT_ALLOW_UNAUTHENTICATED=true, for a trusted network).
ENV RELIT_LISTEN=0.0.0.0:50051 RELIT_METRICS_LISTEN=0.0.0.0:9464
ENTRYPOINT ["relit"]
CMD ["serve"]
