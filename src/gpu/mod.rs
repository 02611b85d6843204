//! The GPU path on wgpu: one context per device and one WGSL compute pass per CPU stage,
//! each in a file named like the stage, beside its driver here (`shading.wgsl` and
//! `shading.rs` mirror `features::shading`, `visibility.*` mirror `features::visibility`, and
//! so on); `frame` is the GPU [`crate::frame::Backend`]. The CPU stages are the reference: every pass has a differential test against its CPU stage on
//! whatever adapter the machine has (CI: Mesa's llvmpipe through Vulkan).
//!
//! Adapter choice: discrete > integrated > virtual > software (CPU) unless `--adapter` or
//! `RELIT_ADAPTER` says otherwise (`discrete`, `integrated`, `software`, or part of the
//! adapter's name); the backends are wgpu's (`WGPU_BACKEND=vulkan` narrows them).

pub mod backend;
pub mod encode;
pub mod infer;
pub mod march;
pub mod physics_colour;
pub mod projection;
pub mod shading;
pub mod sharp;
pub mod teacher;
pub mod visibility;

use std::sync::{Arc, OnceLock};
use wgpu::util::DeviceExt;

/// Features the GPU path needs: none beyond WebGPU's core. Timestamp queries are taken when
/// the adapter has them (per-stage timings), never required.
pub const REQUIRED_FEATURES: wgpu::Features = wgpu::Features::empty();
pub const OPTIONAL_FEATURES: wgpu::Features = wgpu::Features::TIMESTAMP_QUERY;

/// Limits the GPU path needs, stated explicitly: WebGPU's defaults, except storage buffers
/// that hold a paper-tier frame (13 feature planes of 1024² f32 = 52 MiB; BVH and voxels
/// below that) and eight storage buffers per pass.
pub fn required_limits() -> wgpu::Limits {
    wgpu::Limits {
        max_storage_buffer_binding_size: 128 << 20,
        max_buffer_size: 256 << 20,
        max_storage_buffers_per_shader_stage: 8,
        max_compute_workgroup_size_x: 256,
        max_compute_invocations_per_workgroup: 256,
        ..wgpu::Limits::downlevel_defaults()
    }
}

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter fits `adapter` = {asked:?}; found: {found}")]
    NoAdapter { asked: String, found: String },
    #[error("`adapter` must be auto, discrete, integrated, software or part of an adapter's name, got {0:?}")]
    BadChoice(String),
    #[error("the adapter {adapter} cannot open a device with relit's limits: {source}")]
    Device {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// Waiting for the queue failed (a lost device, a timeout).
    #[error("waiting on the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// A readback buffer did not map.
    #[error("mapping a GPU readback failed: {0}")]
    Map(#[from] wgpu::BufferAsyncError),
    /// A mapped readback's range could not be viewed.
    #[error("reading a mapped GPU buffer failed: {0}")]
    MapRange(#[from] wgpu::MapRangeError),
    /// The device refused recorded work: an error scope caught wgpu's error (a validation
    /// error is a bug in relit's passes, never the client's input).
    #[error("the GPU refused the work: {0}")]
    Refused(#[source] wgpu::Error),
    /// An input larger than the device buffers were made for (the pass, the quantity, the
    /// most it holds and what came).
    #[error("{pass}: {what} {got}, but it holds at most {most}")]
    Capacity { pass: &'static str, what: &'static str, most: usize, got: usize },
    /// Two inputs that must agree do not (a mismatch in relit's own wiring between stages).
    #[error("{what}: {got}, expected {expected}")]
    Mismatch { what: &'static str, expected: usize, got: usize },
    /// A frame asked to keep the visibility of one before it, and none was traced yet.
    #[error("visibility kept before any was traced")]
    KeptUntraced,
    /// The frame itself is wrong (a hand the subject lacks, a bad knob): the same error the
    /// CPU backend gives.
    #[error(transparent)]
    Frame(#[from] crate::frame::RenderError),
    /// A network or frame input the GPU passes cannot take.
    #[error(transparent)]
    Nn(#[from] crate::nn::NnError),
    #[error(transparent)]
    Invalid(#[from] crate::error::InvalidValue),
    /// No process-wide device ([`Gpu::shared`]): why none opened, as it failed then.
    #[error("no GPU: {0}")]
    Unavailable(#[source] Arc<GpuError>),
}

/// A GPU error inside a frame's error, kept whole (`RenderError::Device`).
impl From<GpuError> for crate::frame::DeviceFailure {
    fn from(e: GpuError) -> Self {
        crate::frame::DeviceFailure::new(e.kind(), e)
    }
}

impl GpuError {
    pub fn kind(&self) -> &'static str {
        match self {
            GpuError::NoAdapter { .. } => "no_adapter",
            GpuError::BadChoice(_) => "bad_choice",
            GpuError::Device { .. } => "device",
            GpuError::Poll(_) => "poll",
            GpuError::Map(_) | GpuError::MapRange(_) => "readback",
            GpuError::Refused(_) => "refused",
            GpuError::Capacity { .. } => "capacity",
            GpuError::Mismatch { .. } => "mismatch",
            GpuError::KeptUntraced => "kept_untraced",
            GpuError::Frame(e) => e.kind(),
            GpuError::Nn(e) => e.kind(),
            GpuError::Invalid(e) => e.kind(),
            GpuError::Unavailable(_) => "unavailable",
        }
    }
}

/// The device `--device` asks for: `Ok(None)` means render on the CPU (`cpu`, or `auto` when
/// no hardware adapter opens: a software adapter is slower than the CPU path); `gpu` fails
/// when no adapter opens. The adapter is the one `RELIT_ADAPTER` picks.
pub fn open(choice: crate::frame::DeviceChoice) -> Result<Option<(Gpu, backend::Kernels)>, GpuError> {
    use crate::frame::DeviceChoice;
    if choice == DeviceChoice::Cpu {
        return Ok(None);
    }
    let opened =
        AdapterChoice::from_env().and_then(|c| Gpu::new(&c)).and_then(|g| backend::Kernels::new(&g).map(|k| (g, k)));
    match (choice, opened) {
        (DeviceChoice::Auto, Ok((g, _))) if g.is_software() => {
            tracing::info!(adapter = %g.describe(), "only a software GPU adapter: the CPU renders");
            Ok(None)
        }
        (_, Ok(gk)) => Ok(Some(gk)),
        (DeviceChoice::Auto, Err(e)) => {
            tracing::warn!(error = %e, "no GPU adapter opened: the CPU renders");
            Ok(None)
        }
        (_, Err(e)) => Err(e),
    }
}

/// Which adapter to open.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AdapterChoice {
    /// The best there is: discrete, then integrated, virtual, software.
    Auto,
    Discrete,
    Integrated,
    Software,
    /// The first adapter whose name contains this (case-insensitive).
    Named(String),
}

impl AdapterChoice {
    pub fn parse(s: &str) -> Result<AdapterChoice, GpuError> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "" | "auto" => AdapterChoice::Auto,
            "discrete" => AdapterChoice::Discrete,
            "integrated" => AdapterChoice::Integrated,
            "software" | "cpu" => AdapterChoice::Software,
            n if n.len() >= 2 => AdapterChoice::Named(n.to_string()),
            _ => return Err(GpuError::BadChoice(s.to_string())),
        })
    }

    /// From `RELIT_ADAPTER`, else auto.
    pub fn from_env() -> Result<AdapterChoice, GpuError> {
        std::env::var("RELIT_ADAPTER").map_or(Ok(AdapterChoice::Auto), |v| AdapterChoice::parse(&v))
    }

    fn rank(&self, info: &wgpu::AdapterInfo) -> Option<u32> {
        use wgpu::DeviceType as D;
        let kind = match info.device_type {
            D::DiscreteGpu => 0,
            D::IntegratedGpu => 1,
            D::VirtualGpu => 2,
            D::Cpu => 3,
            D::Other => 4,
        };
        match self {
            AdapterChoice::Auto => Some(kind),
            AdapterChoice::Discrete => (kind == 0).then_some(0),
            AdapterChoice::Integrated => (kind == 1).then_some(0),
            AdapterChoice::Software => (kind == 3).then_some(0),
            AdapterChoice::Named(n) => info.name.to_ascii_lowercase().contains(n.as_str()).then_some(kind),
        }
    }
}

/// One device: its queue, what it is, and whether it can time passes.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub timestamps: bool,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Gpu({})", self.describe())
    }
}

impl Gpu {
    /// Open the adapter `choice` picks; logs its name, backend and limits.
    pub fn new(choice: &AdapterChoice) -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::PRIMARY;
        let desc = desc.with_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let found: Vec<String> = adapters.iter().map(|a| describe_info(&a.get_info())).collect();
        let best = adapters
            .into_iter()
            .filter_map(|a| choice.rank(&a.get_info()).map(|r| (r, a)))
            .filter(|(_, a)| a.features().contains(REQUIRED_FEATURES) && fits(&a.limits()))
            .min_by_key(|(r, _)| *r);
        let Some((_, adapter)) = best else {
            return Err(GpuError::NoAdapter {
                asked: format!("{choice:?}").to_lowercase(),
                found: if found.is_empty() { "none".into() } else { found.join("; ") },
            });
        };
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(OPTIONAL_FEATURES);
        let features = REQUIRED_FEATURES | if timestamps { OPTIONAL_FEATURES } else { wgpu::Features::empty() };
        // The minimum is required; larger storage bindings are taken where the adapter has
        // them (a paper-tier frame's voxels need 128 MiB in one binding), up to 1 GiB.
        let al = adapter.limits();
        let mut limits = required_limits();
        limits.max_storage_buffer_binding_size =
            al.max_storage_buffer_binding_size.clamp(limits.max_storage_buffer_binding_size, 1 << 30);
        limits.max_buffer_size = al.max_buffer_size.clamp(limits.max_buffer_size, 1 << 30);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("relit"),
            required_features: features,
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|source| GpuError::Device { adapter: info.name.clone(), source })?;
        let gpu = Gpu { device, queue, info, limits, timestamps };
        tracing::info!(
            adapter = %gpu.describe(),
            max_storage_buffer_binding_size = gpu.limits.max_storage_buffer_binding_size,
            max_buffer_size = gpu.limits.max_buffer_size,
            timestamps,
            "GPU opened"
        );
        Ok(gpu)
    }

    /// "name (backend, device type)".
    pub fn describe(&self) -> String {
        describe_info(&self.info)
    }

    /// Whether this is a CPU implementation (llvmpipe, SwiftShader, WARP): correct, not fast.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// One process-wide device for tests and tools (the choice from `RELIT_ADAPTER`); None,
    /// with the reason, when no adapter exists at all.
    pub fn shared() -> Result<Arc<Gpu>, GpuError> {
        // Opened once per process; a failure is kept as itself.
        static GPU: OnceLock<Result<Arc<Gpu>, Arc<GpuError>>> = OnceLock::new();
        GPU.get_or_init(|| AdapterChoice::from_env().and_then(|c| Gpu::new(&c)).map(Arc::new).map_err(Arc::new))
            .clone()
            .map_err(GpuError::Unavailable)
    }

    /// A compute pipeline from WGSL source, entry point `main`, with the layout the shader
    /// implies (bind group 0).
    pub fn kernel(&self, label: &str, source: &str) -> Kernel {
        self.kernel_at(label, source, "main")
    }

    /// A compute pipeline for entry point `entry` of `source` (a pass with several entries).
    pub fn kernel_at(&self, label: &str, source: &str, entry: &str) -> Kernel {
        let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: None,
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
        Kernel { label: label.to_string(), pipeline }
    }

    /// A storage buffer holding `data` (copyable both ways).
    pub fn upload<T: bytemuck::Pod>(&self, label: &str, data: &[T]) -> wgpu::Buffer {
        // Zero-sized bindings are invalid: keep one element.
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let pad = [0u8; 16];
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: if bytes.is_empty() { &pad } else { bytes },
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
        })
    }

    /// A uniform buffer holding `value`.
    pub fn uniform<T: bytemuck::Pod>(&self, label: &str, value: &T) -> wgpu::Buffer {
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(value),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        })
    }

    /// A uniform buffer of `bytes` bytes, written per frame.
    pub fn storage_uniform(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.next_multiple_of(16),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// An uninitialised storage buffer of `bytes` bytes (at least 16).
    pub fn storage(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16).next_multiple_of(4),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    }

    /// Fill `buf` with the bit pattern `word` (tests poison outputs before a run, so elements
    /// a pass fails to write show up).
    pub fn fill(&self, buf: &wgpu::Buffer, word: u32) {
        let n = (buf.size() / 4) as usize;
        self.queue.write_buffer(buf, 0, bytemuck::cast_slice(&vec![word; n]));
    }

    /// Copy `buf` back to the host (waits for the queue).
    pub fn read<T: bytemuck::Pod>(&self, buf: &wgpu::Buffer, count: usize) -> Result<Vec<T>, GpuError> {
        self.read_at(buf, 0, count)
    }

    /// Copy `count` values of `buf` from byte `offset` (a multiple of 4) back to the host.
    pub fn read_at<T: bytemuck::Pod>(&self, buf: &wgpu::Buffer, offset: u64, count: usize) -> Result<Vec<T>, GpuError> {
        let bytes = (count * std::mem::size_of::<T>()) as u64;
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes.max(4).next_multiple_of(4),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buf, offset, &staging, 0, bytes.next_multiple_of(4).min(buf.size() - offset));
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely())?;
        // The callback has run once the wait returns; a dropped sender is a map that never ended.
        rx.recv().unwrap_or(Err(wgpu::BufferAsyncError))?;
        let out = {
            let view = staging.get_mapped_range(..)?;
            bytemuck::cast_slice::<u8, T>(&view[..bytes as usize]).to_vec()
        };
        staging.unmap();
        Ok(out)
    }

    /// Wait until the queue is idle (the submitted work has run).
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(())
    }

    /// Run `record` inside a validation error scope and report what it caught.
    pub fn checked<R>(&self, record: impl FnOnce() -> R) -> Result<R, GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let r = record();
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(GpuError::Refused(e)),
            None => Ok(r),
        }
    }
}

fn describe_info(i: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
}

fn fits(l: &wgpu::Limits) -> bool {
    let r = required_limits();
    l.max_storage_buffer_binding_size >= r.max_storage_buffer_binding_size
        && l.max_buffer_size >= r.max_buffer_size
        && l.max_storage_buffers_per_shader_stage >= r.max_storage_buffers_per_shader_stage
        && l.max_compute_invocations_per_workgroup >= r.max_compute_invocations_per_workgroup
}

/// A compiled compute pass.
pub struct Kernel {
    pub label: String,
    pub pipeline: wgpu::ComputePipeline,
}

impl Kernel {
    /// A bind group of `buffers` at bindings 0, 1, … of group 0.
    pub fn bind(&self, gpu: &Gpu, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        })
    }

    /// Record one dispatch of `groups` workgroups.
    pub fn dispatch(&self, pass: &mut wgpu::ComputePass<'_>, bind: &wgpu::BindGroup, groups: [u32; 3]) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
    }
}

/// A bind-group entry for the whole of `buf` at `binding`.
pub fn bind_entry(binding: u32, buf: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: buf.as_entire_binding() }
}

/// Workgroups of `size` covering `n` items in x (more in y past the 65535 limit).
pub fn groups(n: usize, size: usize) -> [u32; 3] {
    let g = n.div_ceil(size).max(1);
    if g <= 65535 {
        [g as u32, 1, 1]
    } else {
        [65535, g.div_ceil(65535) as u32, 1]
    }
}

/// Timestamp queries around each pass of a frame: per-stage GPU milliseconds.
pub struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    pub names: Vec<&'static str>,
    capacity: u32,
}

impl Timer {
    pub fn new(gpu: &Gpu, passes: u32) -> Option<Timer> {
        if !gpu.timestamps {
            return None;
        }
        let count = passes * 2;
        let set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("stage timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: count as u64 * 8,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        Some(Timer { set, resolve, names: Vec::new(), capacity: passes })
    }

    /// Timestamp writes for the next pass, called `name`.
    pub fn pass(&mut self, name: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let i = self.names.len() as u32;
        if i >= self.capacity {
            return None;
        }
        self.names.push(name);
        Some(wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Resolve after the frame's passes.
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        let n = self.names.len() as u32 * 2;
        if n > 0 {
            enc.resolve_query_set(&self.set, 0..n, &self.resolve, 0);
        }
    }

    /// (stage, milliseconds) per pass, after the frame's submission.
    pub fn read(&mut self, gpu: &Gpu) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let ticks: Vec<u64> = gpu.read(&self.resolve, self.names.len() * 2)?;
        let period = gpu.queue.get_timestamp_period() as f64 * 1e-6;
        let out = self
            .names
            .iter()
            .enumerate()
            .map(|(i, n)| (*n, ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period))
            .collect();
        self.names.clear();
        Ok(out)
    }
}

/// Shared by the differential tests: a GPU to test on, or the printed reason there is none.
pub fn test_gpu() -> Option<Arc<Gpu>> {
    match Gpu::shared() {
        Ok(g) => Some(g),
        Err(e) => {
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// Poison word for outputs in tests: a NaN no pass writes.
pub const POISON: u32 = 0x7fc0_dead;
