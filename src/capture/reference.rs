//! The reference renderer of the synthetic light stage: Monte Carlo path tracing of the posed
//! *fine* meshes (obvhs CwBvh, closest hit) with the skin material:
//!
//! * diffuse reflection, albedo from the albedo map, weighted by 1 − F;
//! * GGX microfacet specular (Smith–Schlick G, Schlick F with the material's F0), roughness
//!   from the roughness map (nails are glossier);
//! * diffuse transmission through thin parts: light reaching the far side of a part, found by
//!   a thickness ray along −n, passes with per-channel transmittance exp(−t / (ℓ · k_c)),
//!   ℓ the mean free path and k the subsurface colour, so backlit fingers glow red;
//! * next-event estimation of every light at every vertex of the path (hard shadows from
//!   point and directional lights, soft ones from the importance-sampled envmap), and
//!   `bounces` diffuse inter-reflection bounces (cosine-sampled).
//!
//! Paths never depend on the lights (bounce directions use only the pixel's random stream),
//! so rendering is exactly linear in the lights: render(A ∪ B) = render(A) + render(B).
//! Output: premultiplied linear RGBA (alpha = share of samples that hit the hand), and the
//! view depth of the pixel-centre ray. Deterministic for a seed at any thread count.

use crate::camera::Camera;
use crate::envmap::Envmap;
use crate::math::Rng;
use crate::mvp::march::Image;
use crate::subject::material::{ggx_capped, schlick, Material};
use crate::subject::mesh::{skin, Mesh, Posed};
use crate::subject::pose::Pose;
use crate::subject::HandModel;
use glam::{Vec2, Vec3, Vec3A};
use obvhs::{cwbvh::CwBvh, ray::Ray, ray::RayHit, triangle::Triangle, BvhBuildParams};
use rayon::prelude::*;
use std::f32::consts::{FRAC_1_PI, PI, TAU};
use std::sync::Arc;

/// A light of the stage or of the environment.
#[derive(Clone, Debug)]
pub enum Light {
    /// Isotropic point light: radiant intensity per channel (W/sr-like units); irradiance at
    /// distance d is I / d².
    Point { position: Vec3, intensity: [f32; 3] },
    /// Light from direction `towards` (unit, pointing at the light), irradiance E on a
    /// surface facing it.
    Directional { towards: Vec3, irradiance: [f32; 3] },
    /// A lat-long environment, importance-sampled by texel power.
    Env(Arc<EnvSampler>),
}

/// Importance sampling of an envmap: texel probability ∝ max channel × solid angle.
#[derive(Debug)]
pub struct EnvSampler {
    pub env: Envmap,
    /// Content hash: seeds this light's random stream.
    pub id: u64,
    row_cdf: Vec<f32>,
    col_cdf: Vec<f32>,
    /// Probability of each texel.
    texel_p: Vec<f32>,
}

impl EnvSampler {
    pub fn new(env: Envmap) -> EnvSampler {
        let (w, h) = (env.width, env.height);
        let mut texel_p = vec![0.0f32; w * h];
        let mut total = 0.0f64;
        for r in 0..h {
            let sa = env.texel_solid_angle(r);
            for c in 0..w {
                let e = env.data[r * w + c];
                let p = e[0].max(e[1]).max(e[2]).max(0.0) * sa;
                texel_p[r * w + c] = p;
                total += p as f64;
            }
        }
        if total > 0.0 {
            texel_p.iter_mut().for_each(|p| *p = (*p as f64 / total) as f32);
        }
        let mut row_cdf = Vec::with_capacity(h);
        let mut col_cdf = Vec::with_capacity(w * h);
        let mut acc = 0.0f32;
        for r in 0..h {
            let row: f32 = texel_p[r * w..(r + 1) * w].iter().sum();
            let mut racc = 0.0f32;
            for c in 0..w {
                racc += texel_p[r * w + c];
                col_cdf.push(if row > 0.0 { racc / row } else { (c + 1) as f32 / w as f32 });
            }
            acc += row;
            row_cdf.push(acc);
        }
        EnvSampler { id: env.hash64(), env, row_cdf, col_cdf, texel_p }
    }

    /// Solid-angle density of `sample` at direction d.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let (r, c) = self.env.texel_of(d);
        self.texel_p[r * self.env.width + c] / self.env.texel_solid_angle(r)
    }

    pub fn radiance(&self, d: Vec3) -> [f32; 3] {
        let (r, c) = self.env.texel_of(d);
        self.env.data[r * self.env.width + c]
    }

    pub fn is_black(&self) -> bool {
        self.row_cdf.last().is_none_or(|&t| t <= 0.0)
    }

    /// Sample a direction; returns (direction, radiance / pdf).
    pub fn sample(&self, rng: &mut Rng) -> (Vec3, [f32; 3]) {
        let (w, h) = (self.env.width, self.env.height);
        let total = *self.row_cdf.last().unwrap();
        let u = rng.f32() * total;
        let r = self.row_cdf.partition_point(|&c| c < u).min(h - 1);
        let v = rng.f32();
        let row = &self.col_cdf[r * w..(r + 1) * w];
        let c = row.partition_point(|&x| x < v).min(w - 1);
        // Uniform in solid angle within the texel: uniform in φ and cos θ.
        let c0 = (PI * r as f32 / h as f32).cos();
        let c1 = (PI * (r + 1) as f32 / h as f32).cos();
        let cz = c0 + (c1 - c0) * rng.f32();
        let phi = TAU * (c as f32 + rng.f32()) / w as f32 - PI;
        let d = crate::envmap::direction(cz.clamp(-1.0, 1.0).acos(), phi);
        let p = self.texel_p[r * w + c] / self.env.texel_solid_angle(r);
        let e = self.env.data[r * w + c];
        (d, if p > 0.0 { e.map(|x| x / p) } else { [0.0; 3] })
    }
}

/// Renderer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub spp: u32,
    /// Diffuse inter-reflection bounces after the first hit (≥ 1 for the light stage).
    pub bounces: u32,
    pub seed: u64,
    /// Envmap samples per shading point.
    pub env_samples: u32,
    pub specular: bool,
    pub translucency: bool,
    /// Replace the albedo map by a constant (the furnace test uses 1).
    pub albedo_override: Option<f32>,
    /// With many point/directional lights (a fully-lit dome), sample this many of them per
    /// shading point (uniformly, weighted N/k; unbiased, but no longer exactly linear).
    pub light_samples: Option<u32>,
    /// Most the specular BRDF times cos θ may reach, in units of a white Lambertian's 1/π
    /// (None: unclamped). See [`SPECULAR_CAP`].
    pub specular_cap: Option<f32>,
}

/// The default cap on the specular BRDF · cos θ (the material model owns it).
pub use crate::subject::material::SPECULAR_CAP;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            spp: 16,
            bounces: 1,
            seed: 1,
            env_samples: 2,
            specular: true,
            translucency: true,
            albedo_override: None,
            light_samples: None,
            specular_cap: Some(SPECULAR_CAP),
        }
    }
}

/// The posed hands as a ray-tracing scene.
pub struct RefScene {
    hands: Vec<(Arc<HandModel>, Posed)>,
    bvh: CwBvh,
    tris: Vec<Triangle>,
    /// For each BVH-ordered triangle: (hand, triangle index).
    tri_of: Vec<(u16, u32)>,
    /// Ray offset (metres).
    eps: f32,
}

struct Hit {
    p: Vec3A,
    n: Vec3A,
    uv: Vec2,
    hand: usize,
    t: f32,
}

impl RefScene {
    pub fn new(hands: &[(Arc<HandModel>, Pose)]) -> RefScene {
        let mut posed_hands = Vec::new();
        let mut tris = Vec::new();
        let mut tri_of = Vec::new();
        for (k, (h, pose)) in hands.iter().enumerate() {
            let mut posed = Posed::default();
            skin(&h.fine, &pose.skinning_matrices(&h.skeleton), &mut posed);
            for (t, idx) in h.fine.triangles.iter().enumerate() {
                tris.push(Triangle {
                    v0: posed.positions[idx[0] as usize],
                    v1: posed.positions[idx[1] as usize],
                    v2: posed.positions[idx[2] as usize],
                });
                tri_of.push((k as u16, t as u32));
            }
            posed_hands.push((h.clone(), posed));
        }
        let mut dt = std::time::Duration::ZERO;
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut dt);
        let tris: Vec<Triangle> = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
        let tri_of = bvh.primitive_indices.iter().map(|&i| tri_of[i as usize]).collect();
        let len = hands.first().map(|(h, _)| h.skeleton.length()).unwrap_or(0.19);
        RefScene { hands: posed_hands, bvh, tris, tri_of, eps: 2e-4 * len / 0.19 }
    }

    fn mesh(&self, hand: usize) -> &Mesh {
        &self.hands[hand].0.fine
    }
    fn material(&self, hand: usize) -> &Material {
        &self.hands[hand].0.material
    }

    fn intersect(&self, o: Vec3A, d: Vec3A, tmax: f32) -> Option<Hit> {
        let ray = Ray::new(o, d, 0.0, tmax);
        let mut hit = RayHit::none();
        if !self.bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
            return None;
        }
        let id = hit.primitive_id as usize;
        let (hand, t) = self.tri_of[id];
        let hand = hand as usize;
        let tri = &self.tris[id];
        let p = o + d * hit.t;
        // Barycentrics of p in the triangle.
        let (e0, e1, e2) = (tri.v1 - tri.v0, tri.v2 - tri.v0, p - tri.v0);
        let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
        let (d20, d21) = (e2.dot(e0), e2.dot(e1));
        let den = (d00 * d11 - d01 * d01).max(1e-30);
        let b1 = (d11 * d20 - d01 * d21) / den;
        let b2 = (d00 * d21 - d01 * d20) / den;
        let b0 = 1.0 - b1 - b2;
        let mesh = self.mesh(hand);
        let idx = mesh.triangles[t as usize];
        let posed = &self.hands[hand].1;
        let mut n = (posed.normals[idx[0] as usize] * b0
            + posed.normals[idx[1] as usize] * b1
            + posed.normals[idx[2] as usize] * b2)
            .normalize_or(e0.cross(e1).normalize_or(Vec3A::Y));
        if n.dot(d) > 0.0 {
            n = -n; // seen from inside (overlapping parts): shade the side facing the ray
        }
        let uv = mesh.uvs[idx[0] as usize] * b0 + mesh.uvs[idx[1] as usize] * b1 + mesh.uvs[idx[2] as usize] * b2;
        Some(Hit { p, n, uv, hand, t: hit.t })
    }

    /// Share of `sub`×`sub` stratified rays through each pixel of `cam` that hit a hand:
    /// the true silhouette (row-major, one value per pixel).
    pub fn coverage(&self, cam: &Camera, sub: usize) -> Vec<f32> {
        let (w, h) = (cam.width as usize, cam.height as usize);
        let sub = sub.max(1);
        (0..w * h)
            .into_par_iter()
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                let mut hits = 0;
                for sy in 0..sub {
                    for sx in 0..sub {
                        let (u, v) = ((sx as f32 + 0.5) / sub as f32, (sy as f32 + 0.5) / sub as f32);
                        let (o, d) = cam.ray(x + u, y + v);
                        hits += self.occluded(o, d, f32::INFINITY) as usize;
                    }
                }
                hits as f32 / (sub * sub) as f32
            })
            .collect()
    }

    /// View depth of the first surface along each pixel's centre ray (0: no hit).
    pub fn depth(&self, cam: &Camera) -> Vec<f32> {
        let w = cam.width as usize;
        (0..w * cam.height as usize)
            .into_par_iter()
            .map(|i| {
                let (o, d) = cam.ray((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                self.intersect(o, d, f32::INFINITY).map_or(0.0, |h| cam.view_depth(o + d * h.t))
            })
            .collect()
    }

    fn occluded(&self, o: Vec3A, d: Vec3A, tmax: f32) -> bool {
        let ray = Ray::new(o, d, 0.0, tmax);
        !self.bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
    }
}

/// Orthonormal basis around n.
fn basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let t = Vec3A::from(Vec3::from(n).any_orthonormal_vector());
    (t, n.cross(t))
}

pub struct Renderer<'a> {
    pub scene: &'a RefScene,
    pub lights: &'a [Light],
    pub settings: Settings,
}

impl Renderer<'_> {
    /// Radiance leaving hit `h` towards `wo` from direct lighting (all lights).
    /// `stream` seeds the light-sampling random numbers, separate from the path's own, so
    /// that paths do not depend on which lights are present (exact linearity).
    fn direct(&self, h: &Hit, wo: Vec3A, stream: u64) -> [f32; 3] {
        let s = &self.settings;
        let mat = self.scene.material(h.hand);
        let (albedo, rough) = mat.sample(h.uv);
        let albedo = s.albedo_override.map(|a| [a; 3]).unwrap_or(albedo);
        let f0 = if s.specular { mat.f0 } else { 0.0 };
        let eps = self.scene.eps;
        // Thickness along −n for translucency, traced lazily once per shading point.
        let mut back: Option<Option<(Vec3A, [f32; 3])>> = None;
        let mut out = [0.0f32; 3];
        // `wd` weights the diffuse-reflection term (MIS against the path's cosine sample).
        let mut add = |wi: Vec3A, li: [f32; 3], dist: f32, wd: f32, back: &mut Option<Option<(Vec3A, [f32; 3])>>| {
            let cos = h.n.dot(wi);
            if cos > 0.0 {
                if self.scene.occluded(h.p + h.n * eps, wi, dist) {
                    return;
                }
                let fd = if s.specular { (1.0 - schlick(f0, cos)) * FRAC_1_PI } else { FRAC_1_PI };
                let fs = if s.specular { ggx_capped(h.n, wo, wi, rough, f0, s.specular_cap) } else { 0.0 };
                for c in 0..3 {
                    out[c] += (albedo[c] * fd * wd + fs) * li[c] * cos;
                }
            } else if s.translucency {
                let b = back.get_or_insert_with(|| {
                    let o = h.p - h.n * eps;
                    let thick = self.scene.intersect(o, -h.n, 0.05).map(|x| x.t).unwrap_or(0.05);
                    let k = mat.subsurface_color;
                    let tr = std::array::from_fn(|c| (-thick / (mat.mean_free_path * k[c].max(1e-3))).exp());
                    (thick < 0.05).then_some((h.p - h.n * (thick + eps), tr))
                });
                if let Some((pb, tr)) = b {
                    if self.scene.occluded(*pb - h.n * eps, wi, dist) {
                        return;
                    }
                    for c in 0..3 {
                        out[c] += albedo[c] * tr[c] * FRAC_1_PI * li[c] * (-cos);
                    }
                }
            }
        };
        let n_local = self.lights.iter().filter(|l| !matches!(l, Light::Env(_))).count();
        let pick = s.light_samples.filter(|&k| (k as usize) < n_local);
        let mut lrng = Rng::new(stream ^ 0x9E6C_63D0_676A_9A99);
        let mut local = |l: &Light, weight: f32, back: &mut Option<Option<(Vec3A, [f32; 3])>>| match l {
            Light::Point { position, intensity } => {
                let to = Vec3A::from(*position) - h.p;
                let d2 = to.length_squared();
                let d = d2.sqrt();
                add(to / d, intensity.map(|i| weight * i / d2), d - eps, 1.0, back);
            }
            Light::Directional { towards, irradiance } => {
                add(Vec3A::from(*towards).normalize(), irradiance.map(|e| weight * e), f32::INFINITY, 1.0, back);
            }
            Light::Env(_) => {}
        };
        match pick {
            Some(k) => {
                let w = n_local as f32 / k as f32;
                for _ in 0..k {
                    let i = (lrng.next_u64() % n_local as u64) as usize;
                    let l = if n_local == self.lights.len() {
                        &self.lights[i]
                    } else {
                        self.lights.iter().filter(|l| !matches!(l, Light::Env(_))).nth(i).expect("i < n_local")
                    };
                    local(l, w, &mut back);
                }
            }
            None => self.lights.iter().for_each(|l| local(l, 1.0, &mut back)),
        }
        for l in self.lights {
            if let Light::Env(es) = l {
                if es.is_black() {
                    continue;
                }
                let n = s.env_samples.max(1);
                // The stream depends on the light's content, not its position in the list.
                let mut rng = Rng::new(stream ^ es.id);
                for _ in 0..n {
                    let (d, l) = es.sample(&mut rng);
                    let dv = Vec3A::from(d);
                    // Power heuristic: n light samples against one cosine sample.
                    let pl = n as f32 * es.pdf(d);
                    let pb = h.n.dot(dv).max(0.0) * FRAC_1_PI;
                    let wd = if pl > 0.0 { pl * pl / (pl * pl + pb * pb) } else { 0.0 };
                    add(dv, l.map(|x| x / n as f32), f32::INFINITY, wd, &mut back);
                }
            }
        }
        out
    }

    /// One path through pixel coordinates (u, v): (radiance, hit?).
    fn path(&self, cam: &Camera, u: f32, v: f32, rng: &mut Rng) -> Option<[f32; 3]> {
        let (o, d) = cam.ray(u, v);
        let mut hit = self.scene.intersect(o, d, f32::INFINITY)?;
        let mut wo = -d;
        let mut l = [0.0f32; 3];
        let mut thr = [1.0f32; 3];
        for bounce in 0..=self.settings.bounces {
            let dl = self.direct(&hit, wo, rng.next_u64());
            for c in 0..3 {
                l[c] += thr[c] * dl[c];
            }
            // Cosine-weighted diffuse sample: it carries the next bounce and, where it escapes,
            // the environment's diffuse light (MIS with the light samples of `direct`).
            let (t, b) = basis(hit.n);
            let (r1, r2) = (rng.f32(), rng.f32());
            let r = r1.sqrt();
            let phi = TAU * r2;
            let wi = (t * (r * phi.cos()) + b * (r * phi.sin()) + hit.n * (1.0 - r1).max(0.0).sqrt()).normalize();
            let (albedo, _) = self.scene.material(hit.hand).sample(hit.uv);
            let albedo = self.settings.albedo_override.map(|a| [a; 3]).unwrap_or(albedo);
            let cos = hit.n.dot(wi).max(0.0);
            let fresnel =
                if self.settings.specular { 1.0 - schlick(self.scene.material(hit.hand).f0, cos) } else { 1.0 };
            match self.scene.intersect(hit.p + hit.n * self.scene.eps, wi, f32::INFINITY) {
                Some(h) => {
                    if bounce == self.settings.bounces {
                        break;
                    }
                    for c in 0..3 {
                        thr[c] *= albedo[c];
                    }
                    wo = -wi;
                    hit = h;
                }
                None => {
                    let pb = cos * FRAC_1_PI;
                    for light in self.lights {
                        if let Light::Env(es) = light {
                            let pl = self.settings.env_samples.max(1) as f32 * es.pdf(wi.into());
                            let w = pb * pb / (pb * pb + pl * pl);
                            let e = es.radiance(wi.into());
                            for c in 0..3 {
                                l[c] += thr[c] * albedo[c] * fresnel * e[c] * w;
                            }
                        }
                    }
                    break;
                }
            }
        }
        Some(l)
    }

    /// Render `cam` into `out`: premultiplied RGBA and view depth.
    pub fn render(&self, cam: &Camera, out: &mut Image) {
        out.resize(cam.width as usize, cam.height as usize);
        self.render_rows(cam, out, 0..cam.height as usize);
    }

    /// Render only rows `rows` of `out` (already sized for `cam`): lets long renders report
    /// progress and stop between bands. Each pixel's result does not depend on the banding.
    pub fn render_rows(&self, cam: &Camera, out: &mut Image, rows: std::ops::Range<usize>) {
        let w = cam.width as usize;
        let spp = self.settings.spp.max(1);
        let seed = self.settings.seed;
        let (r0, r1) = (rows.start * w, rows.end * w);
        out.rgba[r0..r1].par_chunks_mut(w).zip(out.depth[r0..r1].par_chunks_mut(w)).enumerate().for_each(
            |(k, (row, drow))| {
                let y = rows.start + k;
                for x in 0..w {
                    let mut rng = Rng::new(seed ^ ((y * w + x) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                    let mut acc = [0.0f32; 4];
                    for _ in 0..spp {
                        let (jx, jy) = (rng.f32(), rng.f32());
                        if let Some(l) = self.path(cam, x as f32 + jx, y as f32 + jy, &mut rng) {
                            for c in 0..3 {
                                acc[c] += l[c];
                            }
                            acc[3] += 1.0;
                        }
                    }
                    row[x] = acc.map(|a| a / spp as f32);
                    let (o, d) = cam.ray(x as f32 + 0.5, y as f32 + 0.5);
                    drow[x] =
                        self.scene.intersect(o, d, f32::INFINITY).map(|hh| cam.view_depth(o + d * hh.t)).unwrap_or(0.0);
                }
            },
        );
    }
}
