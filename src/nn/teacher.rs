//! The OLAT teacher (Eq. 1-4): per light, per texel, colour per unit irradiance from the
//! local light and view directions, the shadow transmittance and the joint features; a scene
//! under many lights is the irradiance-weighted sum over its lights (Eq. 2), and an envmap is
//! its M grid cells as directional lights, optionally cut to a light budget.

use super::geom::FrameGeom;
use super::inputs::{light_input, light_physics, subsample, upsample, Light, JOINT_IN, TEACHER_IN};
use super::net::{Net, NetKind, NetSpec};
use crate::envmap::LightGrid;
use burn::tensor::{Device, Tensor};
use glam::Vec3A;

pub use super::net::{tensor4, to_vec};

/// The teacher's architecture for a tier with UV maps of `uv_res`: it runs at half that
/// resolution (camera images of the light stage resolve far less than a texel of the tier's
/// maps, and every light costs one pass) and its colour maps are upsampled bilinearly.
pub fn spec(uv_res: usize) -> NetSpec {
    NetSpec {
        kind: NetKind::Teacher,
        res: uv_res / 2,
        in_ch: TEACHER_IN,
        widths: vec![16, 32, 32, 48],
        joint_in: JOINT_IN,
        joint_ch: 8,
        tex_ch: 8,
        env_in: 0,
        env_hidden: 0,
        env_code: 0,
        physics_base: true,
        sharp: 0,
    }
}

/// The physics base of a teacher's lights on one hand (nets with `physics_base`).
pub struct LightsBase {
    /// Σ_l base_l · E_l at the tier's resolution: the frame's direct-light physics colour.
    pub full: Vec<[f32; 3]>,
    /// Per light, the base per unit irradiance at the teacher's grid texels ([L][r²]).
    pub low: Vec<Vec<[f32; 3]>>,
}

pub struct Teacher {
    pub spec: NetSpec,
    pub net: Net,
    pub dev: Device,
    /// Lights per forward pass (burn) and between progress calls.
    pub batch: usize,
    /// The same net as the CPU inference program (`super::infer`), which renders; burn stays
    /// the training path ([`Teacher::forward_lights`]). None only for nets it cannot compile.
    pub fast: Option<super::infer::FastStudent>,
}

/// Which grid cells a budget keeps: the brightest cells (by grey E_m ω_m) until they carry
/// `share` of the total; returns their indices and the share actually kept.
pub fn budget_cells(grid: &LightGrid, share: f32) -> (Vec<usize>, f32) {
    let e: Vec<f32> =
        grid.radiance.iter().zip(&grid.solid_angle).map(|(r, w)| (r[0] + r[1] + r[2]) / 3.0 * w).collect();
    let total: f32 = e.iter().sum();
    let mut order: Vec<usize> = (0..e.len()).filter(|&m| e[m] > 0.0).collect();
    order.sort_by(|&a, &b| e[b].total_cmp(&e[a]));
    if total <= 0.0 {
        return (Vec::new(), 1.0);
    }
    let mut kept = 0.0;
    let mut out = Vec::new();
    for m in order {
        if kept >= share * total && share < 1.0 {
            break;
        }
        kept += e[m];
        out.push(m);
    }
    (out, kept / total)
}

/// How the teacher lights an envmap, named for whatever keeps its renders or light sums
/// across runs (the students' target cache, teacher jobs' checkpoints): its lights sit at
/// their cells' energy centroids and its physics base shades each cell's parts, with each
/// texel's lobe widened by how far the normal turns over it. Renders or sums made another way
/// are not read as these.
pub const ENVMAP_LIGHTING: &str = "lights-at-centroids/base-over-cell-parts/footprint-roughness";

/// The key of a teacher's renders: the SHA-256 of its weight file and [`ENVMAP_LIGHTING`].
pub fn renders_key(weights: &[u8]) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(weights);
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("{hex}/{ENVMAP_LIGHTING}")
}

/// Directional lights of the kept grid cells, each from its cell's energy centroid
/// ([`LightGrid::centroids`]) with the cell's irradiance E_m ω_m, and its parts
/// ([`LightGrid::part_dirs`]) for the physics base. A grid built without parts gives lights
/// without them, which the base shades at the centroid (the teacher before the parts).
pub fn grid_lights(grid: &LightGrid, cells: &[usize]) -> Vec<Light> {
    use crate::envmap::grid::PARTS;
    cells
        .iter()
        .map(|&m| Light::Directional {
            direction: grid.centroids[m],
            irradiance: grid.radiance[m].map(|r| r * grid.solid_angle[m]),
            parts: (grid.part_dirs.len() == grid.len() * PARTS).then(|| {
                Box::new(super::inputs::CellParts {
                    dirs: std::array::from_fn(|k| grid.part_dirs[m * PARTS + k]),
                    irradiance: std::array::from_fn(|k| grid.part_irradiance[m * PARTS + k]),
                })
            }),
        })
        .collect()
}

impl Teacher {
    pub fn new(spec: NetSpec, net: Net, dev: Device) -> Teacher {
        let fast = super::infer::FastStudent::new(&spec, &net).ok();
        Teacher { spec, net, dev, batch: 8, fast }
    }

    /// Raw network outputs for `lights` on scene hand `k` ([L][3][r²], before the ReLU; the
    /// correction to the physics base for nets with one), the irradiance of each light at
    /// each grid texel ([L][r²]), and the physics base (nets with `physics_base`).
    pub fn forward_lights(
        &self,
        fg: &FrameGeom,
        k: usize,
        lights: &[Light],
        eye: Vec3A,
    ) -> (Tensor<4>, Vec<Vec<[f32; 3]>>, Option<LightsBase>) {
        let r = self.spec.res;
        let n = r * r;
        let (full, stride) = self.full_res(fg);
        let mut x = vec![0.0f32; lights.len() * TEACHER_IN * n];
        let mut irr = vec![vec![[0.0f32; 3]; n]; lights.len()];
        let mut base = self
            .spec
            .physics_base
            .then(|| LightsBase { full: vec![[0.0; 3]; full * full], low: vec![vec![[0.0; 3]; n]; lights.len()] });
        for (l, light) in lights.iter().enumerate() {
            let xl = &mut x[l * TEACHER_IN * n..(l + 1) * TEACHER_IN * n];
            let f = &fg.frames[k];
            light_input(f, full, stride, light, eye, &fg.march.scene, fg.voxel, xl, &mut irr[l]);
            if let Some(b) = &mut base {
                let trans = &xl[6 * n..7 * n];
                light_physics(
                    f,
                    full,
                    stride,
                    light,
                    eye,
                    trans,
                    &fg.march.scene,
                    fg.voxel,
                    &mut b.full,
                    &mut b.low[l],
                );
            }
        }
        let xt = tensor4(x, [lights.len(), TEACHER_IN, r, r], &self.dev);
        let jt = tensor4(subsample(&fg.joint[k], full, stride), [1, JOINT_IN, r, r], &self.dev);
        (self.net.forward(&self.spec, xt, jt, None), irr, base)
    }

    /// (full UV resolution, stride of the teacher's grid) for a frame.
    pub fn full_res(&self, fg: &FrameGeom) -> (usize, usize) {
        let full = (fg.frames[0].pos.len() as f64).sqrt() as usize;
        (full, full / self.spec.res)
    }

    /// Texel colours of scene hand `k` under `lights` at the tier's resolution:
    /// upsample(Σ_l max(out_l, 0) · E_l) (Eq. 2). A net with a physics base predicts a
    /// correction c_l to each light's base b_l (direct-light physics, [`light_physics`]): the
    /// colour is then max(0, Σ_l b_l E_l + upsample(Σ_l (max(c_l + b_l, 0) − b_l) E_l)), the
    /// base at full resolution and the correction at the teacher's grid.
    pub fn colour(&self, fg: &FrameGeom, k: usize, lights: &[Light], eye: Vec3A, out: &mut Vec<[f32; 3]>) {
        self.colour_progress(fg, k, lights, eye, out, &mut |_| true);
    }

    /// [`Teacher::colour`], calling `done(lights)` after each batch of lights; stops early
    /// (returning false, `out` then unfinished) when `done` returns false.
    pub fn colour_progress(
        &self,
        fg: &FrameGeom,
        k: usize,
        lights: &[Light],
        eye: Vec3A,
        out: &mut Vec<[f32; 3]>,
        done: &mut dyn FnMut(usize) -> bool,
    ) -> bool {
        self.colour_resume(fg, k, lights, eye, out, &mut HandSums::default(), &mut |n, _| done(n))
    }

    /// [`Teacher::colour_progress`] from the sums `acc` holds (the first `acc.lights` lights
    /// already summed; empty: none), which it keeps up to date and passes to `done` after each
    /// batch, so that a caller can checkpoint them. Resumed at any batch boundary, the sums
    /// are bit for bit those of a straight run (the same additions in the same order). The
    /// burn path (teachers without the inference program) always starts over. A finished
    /// render leaves its sums in `acc`: with a physics base, `acc.base` is the direct-light
    /// physics alone at the tier's texels (what `relit eval` reports as "direct light").
    #[allow(clippy::too_many_arguments)]
    pub fn colour_resume(
        &self,
        fg: &FrameGeom,
        k: usize,
        lights: &[Light],
        eye: Vec3A,
        out: &mut Vec<[f32; 3]>,
        acc: &mut HandSums,
        done: &mut dyn FnMut(usize, &HandSums) -> bool,
    ) -> bool {
        let n = self.spec.res * self.spec.res;
        let (full, stride) = self.full_res(fg);
        let with_base = self.spec.physics_base;
        let fits = acc.low.len() == n && acc.base.len() == if with_base { full * full } else { 0 };
        let boundary = acc.lights.is_multiple_of(self.batch.max(1)) || acc.lights == lights.len();
        if !fits || acc.lights > lights.len() || self.fast.is_none() || !boundary {
            *acc = HandSums {
                lights: 0,
                low: vec![[0.0; 3]; n],
                base: vec![[0.0; 3]; if with_base { full * full } else { 0 }],
            };
        }
        let mut low = std::mem::take(&mut acc.low);
        if let Some(fast) = &self.fast {
            // Per light: inputs, one decode (max(out, 0) at its output), the weighted sum.
            let (mut x, mut irr, mut o) = (vec![0.0f32; TEACHER_IN * n], vec![[0.0f32; 3]; n], Vec::new());
            let mut base_full = std::mem::take(&mut acc.base);
            let mut base_low = vec![[0.0f32; 3]; if with_base { n } else { 0 }];
            let joint = subsample(&fg.joint[k], full, stride);
            for chunk in lights[acc.lights..].chunks(self.batch.max(1)) {
                for light in chunk {
                    let f = &fg.frames[k];
                    light_input(f, full, stride, light, eye, &fg.march.scene, fg.voxel, &mut x, &mut irr);
                    if with_base {
                        let trans = &x[6 * n..7 * n];
                        let (sc, vx) = (&fg.march.scene, fg.voxel);
                        light_physics(f, full, stride, light, eye, trans, sc, vx, &mut base_full, &mut base_low);
                    }
                    fast.decode(&x, 1.0, &joint, with_base.then_some(&base_low[..]), 1.0, &mut o);
                    for (t, (l, v)) in low.iter_mut().zip(&o).enumerate() {
                        let b = if with_base { base_low[t] } else { [0.0; 3] };
                        for c in 0..3 {
                            l[c] += (v[c] - b[c]) * irr[t][c];
                        }
                    }
                }
                // The sums go back into `acc` for `done` to see (and keep, on a stop).
                acc.lights += chunk.len();
                acc.low = low;
                acc.base = base_full;
                if !done(chunk.len(), acc) {
                    return false;
                }
                low = std::mem::take(&mut acc.low);
                base_full = std::mem::take(&mut acc.base);
            }
            finish_colour(&low, full, stride, with_base.then_some(&base_full[..]), out);
            acc.low = low;
            acc.base = base_full;
            return true;
        }
        let mut base_full = self.spec.physics_base.then(|| vec![[0.0f32; 3]; full * full]);
        for chunk in lights.chunks(self.batch.max(1)) {
            let (o, irr, lb) = self.forward_lights(fg, k, chunk, eye);
            let v = to_vec(o);
            for (l, e) in irr.iter().enumerate() {
                let at = l * 3 * n;
                for t in 0..n {
                    let b = lb.as_ref().map_or([0.0; 3], |lb| lb.low[l][t]);
                    for c in 0..3 {
                        low[t][c] += ((v[at + c * n + t] + b[c]).max(0.0) - b[c]) * e[t][c];
                    }
                }
            }
            if let (Some(acc), Some(lb)) = (&mut base_full, &lb) {
                for (a, b) in acc.iter_mut().zip(&lb.full) {
                    for c in 0..3 {
                        a[c] += b[c];
                    }
                }
            }
            acc.lights += chunk.len();
            if !done(chunk.len(), acc) {
                return false;
            }
        }
        finish_colour(&low, full, stride, base_full.as_deref(), out);
        acc.low = low;
        acc.base = base_full.unwrap_or_default();
        true
    }

    /// Texel colours of every scene hand under an envmap's light grid, keeping the cells that
    /// carry `share` of its energy (1 = all M cells). Returns the share kept and light count.
    pub fn colour_env(
        &self,
        fg: &FrameGeom,
        grid: &LightGrid,
        share: f32,
        eye: Vec3A,
        out: &mut [Vec<[f32; 3]>],
    ) -> (f32, usize) {
        let (cells, kept) = budget_cells(grid, share);
        let lights = grid_lights(grid, &cells);
        for k in 0..fg.hands.len() {
            self.colour(fg, k, &lights, eye, &mut out[k]);
        }
        (kept, lights.len())
    }
}

/// A teacher's texel colours from its grid sum `low`: upsampled to `full`², plus the
/// full-resolution physics base where the net has one, then max(·, 0).
fn finish_colour(low: &[[f32; 3]], full: usize, stride: usize, base: Option<&[[f32; 3]]>, out: &mut Vec<[f32; 3]>) {
    out.clear();
    out.resize(full * full, [0.0; 3]);
    upsample(low, full, stride, out);
    if let Some(base) = base {
        for (o, b) in out.iter_mut().zip(base) {
            for c in 0..3 {
                o[c] = (o[c] + b[c]).max(0.0);
            }
        }
    }
}

/// A teacher render's running sums for one hand: the lights summed so far, the grid-resolution
/// colour sum and, with a physics base, the full-resolution base sum. What a job checkpoints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HandSums {
    pub lights: usize,
    pub low: Vec<[f32; 3]>,
    pub base: Vec<[f32; 3]>,
}

/// What [`render_image`] did.
#[derive(Clone, Copy, Debug)]
pub struct TeacherRender {
    /// Share of the envmap's energy the kept lights carry.
    pub kept: f32,
    /// Lights kept, of `cells` grid cells.
    pub lights: usize,
    pub cells: usize,
}

/// A teacher render of a scene into `image`: the grid lights carrying `share` of the energy,
/// every hand, then the march at `step` voxels. `progress(done, total)` is called after each
/// batch of lights (light × hand passes); returning false cancels (Ok(None)).
#[allow(clippy::too_many_arguments)]
pub fn render_image(
    teacher: &Teacher,
    prepared: &crate::frame::Prepared,
    scene: &[crate::frame::SceneHand],
    grid: &LightGrid,
    share: f32,
    camera: &crate::camera::Camera,
    step: f32,
    image: &mut crate::mvp::march::Image,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Option<TeacherRender>, super::NnError> {
    let mut sums = Vec::new();
    render_image_resume(teacher, prepared, scene, grid, share, camera, step, image, &mut sums, &mut |d, n, _, _| {
        progress(d, n)
    })
}

/// `progress(done, total, finished hands' sums, the current hand's sums)` → go on.
pub type ResumeProgress<'a> = dyn FnMut(usize, usize, &[HandSums], &HandSums) -> bool + 'a;

/// [`render_image`] from per-hand sums (`sums[k]`: hand k's lights summed so far; missing or
/// mismatched sums start that hand over). `progress(done, total, finished, current)` gets
/// the sums of the hands already finished and of the one in progress after each batch, what
/// a job checkpoints; done counts the resumed lights, so progress never goes backwards.
#[allow(clippy::too_many_arguments)]
pub fn render_image_resume(
    teacher: &Teacher,
    prepared: &crate::frame::Prepared,
    scene: &[crate::frame::SceneHand],
    grid: &LightGrid,
    share: f32,
    camera: &crate::camera::Camera,
    step: f32,
    image: &mut crate::mvp::march::Image,
    sums: &mut Vec<HandSums>,
    progress: &mut ResumeProgress,
) -> Result<Option<TeacherRender>, super::NnError> {
    if !(share > 0.0 && share <= 1.0) {
        return Err(crate::error::InvalidValue::new("share", "in (0, 1]", share).into());
    }
    let (cells, kept) = budget_cells(grid, share);
    let lights = grid_lights(grid, &cells);
    let geoms = super::geom::Geoms::new(prepared);
    let fg = FrameGeom::new(prepared, &geoms, scene)?;
    let total = lights.len() * fg.hands.len();
    sums.resize(fg.hands.len(), HandSums::default());
    let mut done: usize = sums.iter().map(|s| s.lights.min(lights.len())).sum();
    let eye = camera.position();
    let mut colours = vec![Vec::new(); fg.hands.len()];
    for (k, c) in colours.iter_mut().enumerate() {
        let (before, rest) = sums.split_at_mut(k);
        let acc = &mut rest[0];
        // A hand that resumes over from zero gives back the lights it had counted.
        let had = acc.lights.min(lights.len());
        let mut first = true;
        let go = teacher.colour_resume(&fg, k, &lights, eye, c, acc, &mut |n, a| {
            if first {
                done = done - had + (a.lights - n);
                first = false;
            }
            done += n;
            progress(done, total, before, a)
        });
        if !go {
            return Ok(None);
        }
    }
    let posed: Vec<&crate::subject::mesh::Posed> = fg.posed.iter().collect();
    let cols: Vec<Option<&[[f32; 3]]>> = colours.iter().map(|c| Some(&c[..])).collect();
    let mut buf = crate::frame::MarchBuffers::default();
    let voxel =
        crate::frame::fill_march_scene(prepared, &fg.hands, &posed, &cols, std::slice::from_ref(camera), &mut buf);
    let params = crate::mvp::march::MarchParams { step: step * voxel, t_min: 1e-3 };
    crate::mvp::march::march(&buf.scene, camera, &params, image);
    Ok(Some(TeacherRender { kept, lights: lights.len(), cells: grid.dirs.len() }))
}
