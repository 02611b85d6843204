//! One client session: its renderer (per-session buffers and visibility cache), the light
//! grid cached by envmap content, its views; renders a frame and encodes each view.

use super::proto;
use super::validate::{Invalid, ValidEnv, ValidFrame, ValidOpen};
use crate::envmap::LightGrid;
use crate::features::shading::ShadingGrid;
use crate::render::{Prepared, Renderer, Timings};
use std::sync::Arc;
use std::time::Instant;

pub struct Session {
    pub open: ValidOpen,
    renderer: Renderer,
    env: ValidEnv,
    grid: Option<(u64, LightGrid, ShadingGrid)>,
    pixels: Vec<u8>,
    cache_seen: crate::render::CacheStats,
}

impl Session {
    pub fn new(prepared: Arc<Prepared>, open: ValidOpen) -> Session {
        let env = open.envmap.clone();
        let mut renderer = Renderer::new(prepared.clone(), open.knobs);
        // The shipped student colours the default subject at lite; physics colours the rest.
        renderer.model = crate::nn::shipped::student(&prepared).map(|m| m as Arc<dyn crate::render::ColourModel>);
        Session { renderer, env, grid: None, open, pixels: Vec::new(), cache_seen: Default::default() }
    }

    /// Render and encode one frame; `queued` is how long it waited.
    pub fn render(&mut self, f: ValidFrame, queued: f64) -> Result<proto::StreamReply, Invalid> {
        let _span =
            tracing::debug_span!("frame", seq = f.seq, hands = f.hands.len(), views = self.open.views.len()).entered();
        if let Some(e) = f.envmap {
            self.env = e;
        }
        if let Some(poses) = &f.view_poses {
            for (v, p) in self.open.views.iter_mut().zip(poses) {
                v.pose = *p;
            }
        }
        // Light grid: rebuilt (and the envmap resolved) only when its content key changes.
        let key = self.env.key();
        let spec = self.renderer.prepared.spec;
        let hit = self.grid.as_ref().is_some_and(|(k, ..)| *k == key);
        metrics::counter!("relit_cache_lookups_total", "cache" => "envmap", "result" => if hit { "hit" } else { "miss" }).increment(1);
        if !hit {
            let (env, yaw) = self.env.resolve()?;
            let g = LightGrid::from_envmap(&env, spec.env[0], spec.env[1], yaw, self.open.knobs.spec_sub);
            let s = ShadingGrid::new(&g);
            self.grid = Some((key, g, s));
        }
        let (key, grid, sgrid) = self.grid.take().expect("set");
        let mut total = Timings::default();
        let mut views = Vec::new();
        let mut encode_s = 0.0;
        let centre = self.open.views.iter().map(|v| v.pose.0).sum::<glam::Vec3>() / self.open.views.len() as f32;
        for v in self.open.views.clone() {
            let cam = v.camera();
            let eye = if self.open.stereo_shared { centre.into() } else { cam.position() };
            let t = match self.renderer.render_with_eye(&f.hands, &grid, &sgrid, &cam, eye) {
                Ok(t) => t,
                Err(e) => {
                    self.grid = Some((key, grid, sgrid));
                    return Err(Invalid::new("frame", e.to_string()));
                }
            };
            for s in Timings::STAGES {
                metrics::histogram!("relit_stage_seconds", "stage" => s).record(t.get(s));
            }
            total.lbs += t.lbs;
            total.bvh += t.bvh;
            total.visibility += t.visibility;
            total.shading += t.shading;
            total.projection += t.projection;
            total.colour += t.colour;
            total.march += t.march;
            let e0 = Instant::now();
            views.push(self.encode(v.width, v.height));
            encode_s += e0.elapsed().as_secs_f64();
        }
        self.grid = Some((key, grid, sgrid));
        metrics::histogram!("relit_stage_seconds", "stage" => "encode").record(encode_s);
        let (c, p) = (self.renderer.cache, self.cache_seen);
        for (cache, result, n) in [
            ("pose", "hit", c.pose_hits - p.pose_hits),
            ("pose", "miss", c.pose_misses - p.pose_misses),
            ("features", "hit", c.feature_hits - p.feature_hits),
            ("features", "miss", c.feature_misses - p.feature_misses),
        ] {
            metrics::counter!("relit_cache_lookups_total", "cache" => cache, "result" => result).increment(n);
        }
        self.cache_seen = c;
        Ok(proto::StreamReply {
            seq: f.seq,
            client_time_us: f.client_time_us,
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
                queue_s: queued,
            }),
            model: self.renderer.model_name().into(),
            skipped: 0,
        })
    }

    fn encode(&mut self, w: u32, h: u32) -> proto::EncodedView {
        let img = &self.renderer.image;
        crate::encode::tonemap_rgba8(
            img,
            crate::encode::ToneMap { exposure: self.open.exposure, filmic: true },
            &mut self.pixels,
        );
        let enc = self.open.encoding;
        let image = match enc {
            proto::Encoding::Raw => self.pixels.clone(),
            proto::Encoding::Qoi => qoi::encode_to_vec(&self.pixels, w, h).unwrap_or_default(),
            proto::Encoding::Jpeg => {
                let rgb: Vec<u8> = self.pixels.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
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
                crate::encode::encode_png_rgba8(w as usize, h as usize, &self.pixels).unwrap_or_default()
            }
        };
        let depth_mm = if self.open.depth {
            img.depth
                .iter()
                .flat_map(|d| {
                    (if d.is_finite() && *d > 0.0 { (d * 1000.0).round().clamp(1.0, 65535.0) as u16 } else { 0 })
                        .to_le_bytes()
                })
                .collect()
        } else {
            Vec::new()
        };
        let encoding = if enc == proto::Encoding::Unspecified { proto::Encoding::Png } else { enc };
        proto::EncodedView { encoding: encoding as i32, width: w, height: h, image, depth_mm }
    }
}
