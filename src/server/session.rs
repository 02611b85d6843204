//! One client session: its renderer (per-session buffers and visibility cache), the light
//! grid cached by envmap content, its views; renders a frame and encodes each view.

use super::proto;
use super::validate::{FrameError, ValidEnv, ValidFrame, ValidOpen};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::frame::{Prepared, Renderer, Staged, Timings};
use std::sync::Arc;
use std::time::Instant;

/// A GPU worker's device: the context and every compiled pass.
pub struct GpuDevice {
    pub gpu: Arc<crate::gpu::Gpu>,
    pub kernels: Arc<crate::gpu::backend::Kernels>,
    /// Batch decoders of the shipped student, built on the first batch that needs one.
    pub(super) batch: crate::gpu::backend::BatchDecoders,
}

impl GpuDevice {
    pub fn new(gpu: Arc<crate::gpu::Gpu>, kernels: Arc<crate::gpu::backend::Kernels>) -> GpuDevice {
        GpuDevice { gpu, kernels, batch: Default::default() }
    }
}

pub struct Session {
    pub open: ValidOpen,
    renderer: Renderer,
    /// The student colouring this session's frames (None: physics colour), on either device.
    student: Option<Arc<crate::nn::infer::FastStudentModel>>,
    /// This session's frame on a GPU worker's device (created there on its first frame).
    gpu: Option<crate::gpu::backend::GpuFrame>,
    device: String,
    env: ValidEnv,
    grid: Option<(u64, LightGrid, ShadingGrid)>,
    pixels: Vec<u8>,
    cache_seen: crate::frame::CacheStats,
    /// Texture sessions: per prepared hand, each texel's nearest chart texel (off-chart
    /// texels take its colour; the colour stage leaves them unconstrained), built on first use.
    fill: Vec<Vec<u32>>,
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
            open,
            pixels: Vec::new(),
            cache_seen: Default::default(),
            fill: Vec::new(),
            texels: Vec::new(),
        }
    }

    /// Render and encode one frame on the calling thread (unbatched); `queued` is how long
    /// it waited.
    pub fn render(&mut self, f: ValidFrame, queued: f64) -> Result<proto::StreamReply, FrameError> {
        let mut fl = self.start(f, queued, 1)?;
        for v in 0..self.view_count() {
            self.stage(&mut fl, v)?;
            if fl.needs_decode() {
                let t0 = Instant::now();
                let model = self.model().expect("needs_decode implies a model");
                let mut outs = self.take_colour_buffers(&fl);
                model.colour(&self.colour_inputs(&fl), &mut outs);
                self.put_colours(&mut fl, outs, t0.elapsed().as_secs_f64(), 1);
            }
            self.finish_view(&mut fl, v);
        }
        Ok(self.finish(fl))
    }

    /// The feature passes a frame takes: one per view, or one for a texture session (its
    /// textures are lit for the views' centre).
    pub fn view_count(&self) -> usize {
        if self.open.texture {
            1
        } else {
            self.open.views.len()
        }
    }

    /// The learned colour stage, if this session has one.
    pub fn model(&self) -> Option<Arc<dyn crate::frame::ColourModel>> {
        self.renderer.model.clone()
    }

    /// Begin a frame: apply its envmap and view updates, rebuild the light grid only when the
    /// envmap's content changed. `batch` is how many frames share its decode pass.
    pub fn start(&mut self, f: ValidFrame, queued: f64, batch: usize) -> Result<InFlight, FrameError> {
        let span = tracing::debug_span!("frame", seq = f.seq, hands = f.hands.len(), views = self.open.views.len());
        let _e = span.enter();
        if let Some(e) = &f.envmap {
            self.env = e.clone();
        }
        if let Some(poses) = &f.view_poses {
            for (v, p) in self.open.views.iter_mut().zip(poses) {
                v.pose = *p;
            }
        }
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
        Ok(InFlight {
            span: span.clone(),
            frame: f,
            queued,
            batch,
            total: Timings::default(),
            views: Vec::with_capacity(self.open.views.len()),
            textures: Vec::new(),
            encode_s: 0.0,
            staged: None,
            centre,
            gpu_s: 0.0,
        })
    }

    /// Features of view `v` (and its colour unless that needs the decoder).
    pub fn stage(&mut self, fl: &mut InFlight, v: usize) -> Result<(), FrameError> {
        let _e = fl.span.enter();
        let view = &self.open.views[v];
        let cam = view.camera();
        let eye = if self.open.stereo_shared || self.open.texture { fl.centre.into() } else { cam.position() };
        let (_, grid, sgrid) = self.grid.as_ref().expect("start built the grid");
        let st = self.renderer.stage_features(&fl.frame.hands, grid, sgrid, eye).map_err(FrameError::from)?;
        fl.staged = Some(st);
        Ok(())
    }

    pub fn take_colour_buffers(&mut self, fl: &InFlight) -> Vec<Vec<[f32; 3]>> {
        self.renderer.take_colour_buffers(fl.staged.as_ref().expect("staged"))
    }

    pub fn colour_inputs<'a>(&'a self, fl: &'a InFlight) -> Vec<crate::frame::ColourIn<'a>> {
        self.renderer.colour_inputs(fl.staged.as_ref().expect("staged"), &fl.frame.hands)
    }

    /// Take the decoded colours; `secs` is the decode pass's wall time, `frames` how many
    /// frames it served.
    pub fn put_colours(&mut self, fl: &mut InFlight, outs: Vec<Vec<[f32; 3]>>, secs: f64, frames: usize) {
        self.renderer.put_colours(fl.staged.as_mut().expect("staged"), outs, secs);
        fl.batch = fl.batch.max(frames);
    }

    /// March view `v` and encode it; for a texture session, encode each hand's texture.
    pub fn finish_view(&mut self, fl: &mut InFlight, v: usize) {
        if self.open.texture {
            let span = fl.span.clone();
            let _e = span.enter();
            self.finish_textures(fl);
            return;
        }
        let _e = fl.span.enter();
        let view = self.open.views[v].clone();
        let st = fl.staged.take().expect("staged");
        let t = self.renderer.stage_march(st, &view.camera());
        let total = &mut fl.total;
        total.lbs += t.lbs;
        total.bvh += t.bvh;
        total.visibility += t.visibility;
        total.shading += t.shading;
        total.projection += t.projection;
        total.colour += t.colour;
        total.march += t.march;
        let e0 = Instant::now();
        fl.views.push(self.encode(view.width, view.height));
        fl.encode_s += e0.elapsed().as_secs_f64();
    }

    /// A texture session's frame: every hand's decoded texel colours, tone-mapped as the
    /// frames' pixels would be and encoded (no march).
    fn finish_textures(&mut self, fl: &mut InFlight) {
        let st = fl.staged.take().expect("staged");
        let t = st.timings();
        let total = &mut fl.total;
        total.lbs += t.lbs;
        total.bvh += t.bvh;
        total.visibility += t.visibility;
        total.shading += t.shading;
        total.projection += t.projection;
        total.colour += t.colour;
        let e0 = Instant::now();
        let tm = crate::encode::ToneMap { exposure: self.open.exposure, filmic: true };
        let res = self.renderer.prepared.spec.uv_res as u32;
        let mut px = std::mem::take(&mut self.pixels);
        if self.fill.is_empty() {
            self.fill = self.renderer.prepared.hands.iter().map(|h| h.table.nearest_covered()).collect();
        }
        for (i, colour) in self.renderer.staged_colours(&st) {
            let prepared = &self.renderer.prepared;
            self.texels.clear();
            self.texels.extend(self.fill[i].iter().map(|&t| colour[t as usize]));
            crate::encode::tonemap_texels_rgba8(&self.texels, &prepared.hands[i].table.covered, tm, &mut px);
            let (encoding, image) = encode_rgba8(self.open.encoding, res, res, &px);
            let side = super::validate::proto_side(prepared.subject.hands[i].side());
            fl.textures.push(proto::HandTexture {
                side: side as i32,
                encoding: encoding as i32,
                width: res,
                height: res,
                image,
                exposure: self.open.exposure,
                color_space: "srgb".into(),
                seq: fl.frame.seq,
            });
        }
        self.pixels = px;
        fl.encode_s += e0.elapsed().as_secs_f64();
    }

    /// Finish the remaining views of a started frame on the CPU (the unbatched path).
    pub fn render_in_flight(&mut self, mut fl: InFlight) -> Result<proto::StreamReply, FrameError> {
        for v in 0..self.view_count() {
            self.stage(&mut fl, v)?;
            if fl.needs_decode() {
                let t0 = Instant::now();
                let model = self.model().expect("needs_decode implies a model");
                let mut outs = self.take_colour_buffers(&fl);
                model.colour(&self.colour_inputs(&fl), &mut outs);
                self.put_colours(&mut fl, outs, t0.elapsed().as_secs_f64(), 1);
            }
            self.finish_view(&mut fl, v);
        }
        Ok(self.finish(fl))
    }

    /// On a GPU worker: queue this frame's inputs on the device (its buffers stay resident
    /// with the session). False when the GPU path cannot take it (more views than a stereo
    /// pair, or a pair shaded per eye): the worker then renders it on the CPU.
    pub fn gpu_prepare(&mut self, fl: &mut InFlight, dev: &GpuDevice) -> Result<bool, FrameError> {
        let views: Vec<crate::camera::Camera> = self.open.views.iter().map(|v| v.camera()).collect();
        if views.len() > crate::gpu::march::MAX_VIEWS
            || (views.len() == 2 && !self.open.stereo_shared)
            || self.open.texture
        {
            return Ok(false); // texture sessions run on the worker's CPU threads
        }
        if self.gpu.is_none() {
            let p = self.renderer.prepared.clone();
            let max_pixels = views.iter().map(|c| (c.width * c.height) as usize).max().unwrap_or(1);
            let mut f = crate::gpu::backend::GpuFrame::new(
                dev.gpu.clone(),
                dev.kernels.clone(),
                p.clone(),
                self.open.knobs,
                max_pixels,
            )
            .map_err(FrameError::from)?;
            f.set_student(self.student.clone()).map_err(FrameError::from)?;
            self.gpu = Some(f);
            self.device = format!("gpu: {}", dev.gpu.info.name);
        }
        // A stereo pair shares its features (one feature pass for the centre eye); a pair
        // shaded per eye is a CPU-path feature.
        let eye: glam::Vec3A = match views.len() {
            1 if !self.open.stereo_shared => views[0].position(),
            _ => fl.centre.into(),
        };
        let (_, grid, sgrid) = self.grid.as_ref().expect("start built the grid");
        let tm = crate::encode::ToneMap { exposure: self.open.exposure, filmic: true };
        let f = self.gpu.as_mut().expect("made above");
        f.prepare(&fl.frame.hands, grid, sgrid, &views, eye, tm).map_err(FrameError::from)?;
        Ok(true)
    }

    /// This session's device frame (after [`Session::gpu_prepare`]), and its subject/tier.
    pub fn gpu_frame(&self) -> Option<&crate::gpu::backend::GpuFrame> {
        self.gpu.as_ref()
    }

    /// After the batch's submission: read the images back, encode them, reply. `gpu_s` is
    /// the batch's device time, `frames` its size.
    pub fn gpu_finish(
        &mut self,
        mut fl: InFlight,
        gpu_s: f64,
        frames: usize,
    ) -> Result<proto::StreamReply, FrameError> {
        let f = self.gpu.as_ref().expect("gpu_prepare first");
        let e0 = Instant::now();
        for (v, view) in self.open.views.clone().iter().enumerate() {
            let f = self.gpu.as_ref().expect("gpu_prepare first");
            self.pixels = f.read_rgba8_view(v).map_err(FrameError::from)?;
            let depth = if self.open.depth { Some(f.read_depth_view(v).map_err(FrameError::from)?) } else { None };
            fl.views.push(self.encode_pixels(view.width, view.height, depth.as_deref()));
        }
        let _ = f;
        fl.encode_s += e0.elapsed().as_secs_f64();
        fl.gpu_s = gpu_s;
        fl.batch = fl.batch.max(frames);
        metrics::histogram!("relit_stage_seconds", "stage" => "gpu").record(gpu_s);
        Ok(self.finish(fl))
    }

    /// The reply for a finished frame.
    pub fn finish(&mut self, fl: InFlight) -> proto::StreamReply {
        // One sample per stage per frame, summed over its views (a stereo pair's second eye
        // reuses the first eye's visibility: a per-view sample would be a ~0 ms outlier).
        if fl.gpu_s == 0.0 {
            for s in Timings::STAGES {
                metrics::histogram!("relit_stage_seconds", "stage" => s).record(fl.total.get(s));
            }
        }
        metrics::histogram!("relit_stage_seconds", "stage" => "encode").record(fl.encode_s);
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
        let total = fl.total;
        proto::StreamReply {
            seq: fl.frame.seq,
            client_time_us: fl.frame.client_time_us,
            views: fl.views,
            timings: Some(proto::StageTimings {
                lbs_s: total.lbs,
                bvh_s: total.bvh,
                visibility_s: total.visibility,
                shading_s: total.shading,
                projection_s: total.projection,
                colour_s: total.colour,
                march_s: total.march,
                encode_s: fl.encode_s,
                queue_s: fl.queued,
                gpu_s: fl.gpu_s,
            }),
            model: self.renderer.model_name().into(),
            skipped: 0,
            batch: fl.batch as u32,
            preset: self.open.preset.clone(),
            device: self.device.clone(),
            error: None,
            textures: fl.textures,
        }
    }

    fn encode(&mut self, w: u32, h: u32) -> proto::EncodedView {
        crate::encode::tonemap_rgba8(
            &self.renderer.image,
            crate::encode::ToneMap { exposure: self.open.exposure, filmic: true },
            &mut self.pixels,
        );
        let depth = std::mem::take(&mut self.renderer.image.depth);
        let out = self.encode_pixels(w, h, self.open.depth.then_some(&depth[..]));
        self.renderer.image.depth = depth;
        out
    }

    /// Encode `self.pixels` (straight-alpha sRGB RGBA8) and the view depth if given.
    fn encode_pixels(&self, w: u32, h: u32, depth: Option<&[f32]>) -> proto::EncodedView {
        let (encoding, image) = encode_rgba8(self.open.encoding, w, h, &self.pixels);
        let depth_mm = if let Some(depth) = depth {
            depth
                .iter()
                .flat_map(|d| {
                    (if d.is_finite() && *d > 0.0 { (d * 1000.0).round().clamp(1.0, 65535.0) as u16 } else { 0 })
                        .to_le_bytes()
                })
                .collect()
        } else {
            Vec::new()
        };
        proto::EncodedView { encoding: encoding as i32, width: w, height: h, image, depth_mm }
    }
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

/// A frame between its stages (the pool runs them; `server/pool.rs`).
pub struct InFlight {
    span: tracing::Span,
    frame: ValidFrame,
    queued: f64,
    batch: usize,
    total: Timings,
    views: Vec<proto::EncodedView>,
    /// A texture session's textures, one per hand.
    textures: Vec<proto::HandTexture>,
    encode_s: f64,
    staged: Option<Staged>,
    centre: glam::Vec3,
    gpu_s: f64,
}

impl InFlight {
    /// Whether the staged view still needs the decoder.
    pub fn needs_decode(&self) -> bool {
        self.staged.as_ref().is_some_and(|s| s.needs_decode())
    }
}
