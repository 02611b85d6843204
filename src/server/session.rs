//! One client session: its renderer (per-session buffers and visibility cache), the light
//! grid cached by envmap content, its views; renders a frame and encodes each view.

use super::proto;
use super::validate::{FrameError, ValidEnv, ValidFrame, ValidOpen};
use crate::encode::ToneMap;
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::frame::{Backend, BatchFrame, FrameInput, Output, Prepared, Renderer, Timings};
use crate::gpu::backend::GpuFrame;
use std::sync::Arc;
use std::time::Instant;

/// A GPU worker's device: the context and every compiled pass (its batch decoders with
/// them).
pub struct GpuDevice {
    pub gpu: Arc<crate::gpu::Gpu>,
    pub kernels: Arc<crate::gpu::backend::Kernels>,
}

impl GpuDevice {
    pub fn new(gpu: Arc<crate::gpu::Gpu>, kernels: Arc<crate::gpu::backend::Kernels>) -> GpuDevice {
        GpuDevice { gpu, kernels }
    }
}

pub struct Session {
    pub open: ValidOpen,
    renderer: Renderer,
    /// The student colouring this session's frames (None: physics colour), on either device.
    student: Option<Arc<crate::nn::infer::FastStudentModel>>,
    /// This session's frame on a GPU worker's device (created there on its first frame).
    gpu: Option<GpuFrame>,
    device: String,
    env: ValidEnv,
    grid: Option<(u64, LightGrid, ShadingGrid)>,
    /// The views' cameras at this frame's view poses.
    cameras: Vec<crate::camera::Camera>,
    out: Out,
    cache_seen: crate::frame::CacheStats,
}

/// A session's buffers for reading a frame back and encoding it.
#[derive(Default)]
struct Out {
    pixels: Vec<u8>,
    depth: Vec<f32>,
    colours: Vec<[f32; 3]>,
    texels: Vec<[f32; 3]>,
}

impl Session {
    /// A session colouring with `model` (None: physics colour), which the registry chose for
    /// `open.model` (`validate::colour_model`).
    pub fn new(
        prepared: Arc<Prepared>,
        open: ValidOpen,
        model: Option<Arc<crate::nn::infer::FastStudentModel>>,
    ) -> Session {
        let env = open.envmap.clone();
        let mut renderer = Renderer::new(prepared.clone(), open.knobs);
        renderer.model = model.clone().map(|m| m as Arc<dyn crate::frame::ColourModel>);
        Session {
            student: model,
            renderer,
            gpu: None,
            device: "cpu".into(),
            env,
            grid: None,
            cameras: Vec::new(),
            open,
            out: Out::default(),
            cache_seen: Default::default(),
        }
    }

    /// Render and encode one frame on the calling thread (unbatched, on the CPU); `queued`
    /// is how long it waited.
    pub fn render(&mut self, f: ValidFrame, queued: f64) -> Result<proto::StreamReply, FrameError> {
        let fl = self.start(f, queued, 1)?;
        let mut one = [self.cpu(&fl)];
        Renderer::render_batch(&mut one);
        let [done] = one;
        let r = done.result;
        self.done(fl, r, false)
    }

    /// The learned colour stage, if this session has one.
    pub fn model(&self) -> Option<Arc<dyn crate::frame::ColourModel>> {
        self.renderer.model.clone()
    }

    /// Begin a frame: apply its envmap and view updates, rebuild the light grid only when the
    /// envmap's content changed. `batch` is how many frames share its batch.
    pub fn start(&mut self, f: ValidFrame, queued: f64, batch: usize) -> Result<InFlight, FrameError> {
        let span = tracing::debug_span!("frame", seq = f.seq, hands = f.hands.len(), views = self.open.views.len());
        let _e = span.enter();
        if let Some(e) = &f.envmap {
            self.env = e.clone();
        }
        if let Some(views) = &f.views {
            self.open.views.clone_from(views);
        }
        self.cameras.clear();
        self.cameras.extend(self.open.views.iter().map(|v| v.camera()));
        let key = self.env.key();
        let spec = self.renderer.prepared.spec;
        let hit = self.grid.as_ref().is_some_and(|(k, ..)| *k == key);
        metrics::counter!("relit_cache_lookups_total", "cache" => "envmap", "result" => if hit { "hit" } else { "miss" }).increment(1);
        if !hit {
            let (env, yaw) = self.env.resolve()?;
            let g = LightGrid::from_envmap_without_parts(&env, spec.env[0], spec.env[1], yaw, self.open.knobs.spec_sub);
            let s = ShadingGrid::new(&g);
            self.grid = Some((key, g, s));
        }
        let centre = self.open.views.iter().map(|v| v.pose.0).sum::<glam::Vec3>() / self.open.views.len() as f32;
        Ok(InFlight { span: span.clone(), frame: f, queued, batch, centre })
    }

    /// The frame's input to a backend: a texture session's textures are lit for the views'
    /// centre, a shared stereo pair is shaded there, other views each at their own eye.
    fn input<'a>(
        open: &ValidOpen,
        grid: &'a Option<(u64, LightGrid, ShadingGrid)>,
        cameras: &'a [crate::camera::Camera],
        fl: &'a InFlight,
    ) -> FrameInput<'a> {
        let (_, grid, sgrid) = grid.as_ref().expect("start built the grid");
        let shared = open.stereo_shared || open.texture;
        FrameInput {
            scene: &fl.frame.hands,
            grid,
            sgrid,
            views: cameras,
            eye: shared.then_some(fl.centre.into()),
            output: if open.texture { Output::Textures } else { Output::Views },
            tone: ToneMap { exposure: open.exposure, filmic: true },
        }
    }

    /// This started frame on the session's CPU renderer, for [`Backend::render_batch`].
    pub fn cpu<'a>(&'a mut self, fl: &'a InFlight) -> BatchFrame<'a, Renderer> {
        let input = Self::input(&self.open, &self.grid, &self.cameras, fl);
        BatchFrame::new(&mut self.renderer, input)
    }

    /// This started frame on a GPU worker's device (the session's device frame is made there
    /// on its first frame); None when the GPU backend does not take it
    /// ([`Backend::takes`]): the worker then renders it on the CPU.
    pub fn gpu<'a>(
        &'a mut self,
        fl: &'a InFlight,
        dev: &GpuDevice,
    ) -> Result<Option<BatchFrame<'a, GpuFrame>>, FrameError> {
        if self.gpu.is_none() {
            let p = self.renderer.prepared.clone();
            let max_pixels = self.cameras.iter().map(|c| (c.width * c.height) as usize).max().unwrap_or(1);
            let mut f = GpuFrame::new(dev.gpu.clone(), dev.kernels.clone(), p, self.open.knobs, max_pixels)
                .map_err(FrameError::from)?;
            f.set_student(self.student.clone()).map_err(FrameError::from)?;
            self.gpu = Some(f);
        }
        let input = Self::input(&self.open, &self.grid, &self.cameras, fl);
        let f = self.gpu.as_mut().expect("made above");
        Ok(f.takes(&input).then(|| BatchFrame::new(f, input)))
    }

    /// After the batch: read the rendered frame back from the backend that rendered it
    /// (`on_gpu`), encode each view or each hand's texture, reply.
    pub fn done(
        &mut self,
        fl: InFlight,
        result: Result<Timings, crate::frame::RenderError>,
        on_gpu: bool,
    ) -> Result<proto::StreamReply, FrameError> {
        let span = fl.span.clone();
        let _e = span.enter();
        let total = result.map_err(FrameError::from)?;
        let e0 = Instant::now();
        let mut views = Vec::new();
        let mut textures = Vec::new();
        {
            let backend: &dyn Backend = match (&self.gpu, on_gpu) {
                (Some(g), true) => g,
                _ => &self.renderer,
            };
            if on_gpu {
                self.device = backend.device();
            } else {
                self.device = "cpu".into();
            }
            let o = &mut self.out;
            if self.open.texture {
                let prepared = &self.renderer.prepared;
                o.textures(backend, prepared, &self.open, &fl, &mut textures).map_err(FrameError::from)?;
            } else {
                for (v, view) in self.open.views.iter().enumerate() {
                    backend.read_rgba8(v, &mut o.pixels).map_err(FrameError::from)?;
                    if self.open.depth {
                        backend.read_depth(v, &mut o.depth).map_err(FrameError::from)?;
                    }
                    let depth = self.open.depth.then_some(&o.depth[..]);
                    views.push(encode_view(self.open.encoding, view.width, view.height, &o.pixels, depth));
                }
            }
        }
        let encode_s = e0.elapsed().as_secs_f64();
        if total.gpu > 0.0 {
            metrics::histogram!("relit_stage_seconds", "stage" => "gpu").record(total.gpu);
        }
        Ok(self.finish(fl, total, views, textures, encode_s))
    }

    /// The reply for a finished frame.
    fn finish(
        &mut self,
        fl: InFlight,
        total: Timings,
        views: Vec<proto::EncodedView>,
        textures: Vec<proto::HandTexture>,
        encode_s: f64,
    ) -> proto::StreamReply {
        // One sample per stage per frame, summed over its views (a stereo pair's second eye
        // reuses the first eye's visibility: a per-view sample would be a ~0 ms outlier).
        if total.gpu == 0.0 {
            for s in Timings::STAGES {
                metrics::histogram!("relit_stage_seconds", "stage" => s).record(total.get(s));
            }
        }
        metrics::histogram!("relit_stage_seconds", "stage" => "encode").record(encode_s);
        let gpu = self.gpu.as_ref().map(|f| f.state.cache).unwrap_or_default();
        let (c, p) = (self.renderer.cache().plus(gpu), self.cache_seen);
        for (cache, result, n) in [
            ("pose", "hit", c.pose_hits - p.pose_hits),
            ("pose", "miss", c.pose_misses - p.pose_misses),
            ("features", "hit", c.feature_hits - p.feature_hits),
            ("features", "miss", c.feature_misses - p.feature_misses),
            ("colour", "hit", c.colour_hits - p.colour_hits),
            ("colour", "miss", c.colour_misses - p.colour_misses),
        ] {
            metrics::counter!("relit_cache_lookups_total", "cache" => cache, "result" => result).increment(n);
        }
        self.cache_seen = c;
        proto::StreamReply {
            seq: fl.frame.seq,
            client_time_us: fl.frame.client_time_us,
            views,
            timings: Some(proto::StageTimings {
                lbs_s: total.lbs,
                bvh_s: total.bvh,
                visibility_s: total.visibility,
                shading_s: total.shading,
                projection_s: total.projection,
                colour_s: total.colour,
                march_s: total.march,
                encode_s,
                queue_s: fl.queued,
                gpu_s: total.gpu,
            }),
            model: self.renderer.model_name().into(),
            skipped: 0,
            batch: fl.batch as u32,
            preset: self.open.preset.clone(),
            device: self.device.clone(),
            error: None,
            textures,
        }
    }
}

impl Out {
    /// A texture session's frame: every hand's texel colours, each off-surface texel taking
    /// its source texel's (`TexelTable::source`: across a seam, the other side's; the colour
    /// stage leaves texels off the surface unconstrained), tone-mapped as the frames' pixels
    /// would be and encoded.
    fn textures(
        &mut self,
        backend: &dyn Backend,
        prepared: &Prepared,
        open: &ValidOpen,
        fl: &InFlight,
        out: &mut Vec<proto::HandTexture>,
    ) -> Result<(), crate::frame::RenderError> {
        let tm = ToneMap { exposure: open.exposure, filmic: true };
        let res = prepared.spec.uv_res as u32;
        let idx = prepared.hand_indices(&fl.frame.hands)?;
        for (k, &i) in idx.iter().enumerate() {
            backend.read_texture(k, &mut self.colours)?;
            self.texels.clear();
            self.texels.extend(prepared.hands[i].table.source.iter().map(|&t| self.colours[t as usize]));
            crate::encode::tonemap_texels_rgba8(&self.texels, &prepared.hands[i].table.surface, tm, &mut self.pixels);
            let (encoding, image) = encode_rgba8(open.encoding, res, res, &self.pixels);
            let side = super::validate::proto_side(prepared.subject.hands[i].side());
            out.push(proto::HandTexture {
                side: side as i32,
                encoding: encoding as i32,
                width: res,
                height: res,
                image,
                exposure: open.exposure,
                color_space: "srgb".into(),
                seq: fl.frame.seq,
            });
        }
        Ok(())
    }
}

/// One view: `px` (straight-alpha sRGB RGBA8) in `enc`, and its depth in millimetres if given.
fn encode_view(enc: proto::Encoding, w: u32, h: u32, px: &[u8], depth: Option<&[f32]>) -> proto::EncodedView {
    let (encoding, image) = encode_rgba8(enc, w, h, px);
    let depth_mm = match depth {
        Some(depth) => depth
            .iter()
            .flat_map(|d| {
                (if d.is_finite() && *d > 0.0 { (d * 1000.0).round().clamp(1.0, 65535.0) as u16 } else { 0 })
                    .to_le_bytes()
            })
            .collect(),
        None => Vec::new(),
    };
    proto::EncodedView { encoding: encoding as i32, width: w, height: h, image, depth_mm }
}

/// Straight-alpha sRGB RGBA8 pixels in `enc` (unspecified: PNG), and the encoding used.
fn encode_rgba8(enc: proto::Encoding, w: u32, h: u32, px: &[u8]) -> (proto::Encoding, Vec<u8>) {
    let image = match enc {
        proto::Encoding::Raw => px.to_vec(),
        proto::Encoding::Qoi => qoi::encode_to_vec(px, w, h).unwrap_or_default(),
        proto::Encoding::Jpeg => {
            let rgb: Vec<u8> = px.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            let mut buf = Vec::new();
            let _ = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, 90).encode(
                &rgb,
                w,
                h,
                image::ExtendedColorType::Rgb8,
            );
            buf
        }
        proto::Encoding::Png | proto::Encoding::Unspecified => {
            crate::encode::encode_png_rgba8(w as usize, h as usize, px).unwrap_or_default()
        }
    };
    (if enc == proto::Encoding::Unspecified { proto::Encoding::Png } else { enc }, image)
}

/// A started frame: its input and where it was shaded, between [`Session::start`] and
/// [`Session::done`] (the pool batches what lies between; `server/pool.rs`).
pub struct InFlight {
    span: tracing::Span,
    frame: ValidFrame,
    queued: f64,
    batch: usize,
    centre: glam::Vec3,
}
