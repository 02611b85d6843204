//! Sharp lights: the few brightest cells of the light grid lit per texel instead of per
//! vertex (the `sharp` knob).
//!
//! Visibility is traced at the coarse mesh's vertices and the features are interpolated over
//! its triangles, so a shadow edge that crosses a triangle is smeared over it: under a sun
//! that holds half of a map's energy, the one hand's shadow on the other loses its edge, and
//! so does every self-shadow terminator. With `sharp = K` the K cells of the largest E ω
//! leave the per-vertex sums ([`SharpLights::rest`]: their weight zero, the other cells'
//! terms unchanged and in the same order) and are shaded at each covered texel instead: its
//! point and normal interpolated over its coarse triangle ([`texel_points`]), its visibility
//! traced toward each cell's energy centroid by the same projection tracer, against every
//! hand of the scene ([`trace`]), and its terms added to the UV planes by the path tracer's
//! BRDF ([`texel_terms`]), in the planes' units: the physics colour of those terms is
//! `reflect_cos` of each cell. The Phong lobes of Eq. 9 stay the vertices' (the many dim
//! cells, where a lobe's shape matters little); a sun is where they fail: toward grazing
//! views E(μ, r) × lobe gives its highlight a sixth to a third of GGX's strength, and 45°
//! off the mirror direction a tenth. The view-cosine plane is the vertices' either way.

use super::shading::ShadingGrid;
use super::visibility::{Facing, HandRays, Tracer, VertexDedup, VisDirections, Visibility};
use super::{CHANNELS, VIEW_COS};
use crate::subject::atlas::{TexelTable, NO_TRIANGLE};
use crate::subject::material::{ggx_capped, schlick, SpecularAlbedo, SPECULAR_CAP};
use crate::subject::mesh::{Mesh, Posed};
use glam::Vec3A;

/// Most sharp lights (the knob's bound).
pub const MAX_SHARP: usize = 16;

/// The sharp cells of one light grid, and the grids the two halves shade with.
#[derive(Clone, Debug)]
pub struct SharpLights {
    /// The cells, brightest first (by the luminance of E ω; cells without light are never
    /// sharp, so there may be fewer than asked).
    pub cells: Vec<usize>,
    /// Those cells alone, in that order: what the texels shade with.
    pub grid: ShadingGrid,
    /// The whole grid with those cells' weight zero: what the vertices shade with.
    pub rest: ShadingGrid,
    /// One direction per sharp cell: where its light comes from (the cell's energy
    /// centroid, `ShadingGrid::dirs`), which the texels' rays are traced along.
    pub dirs: VisDirections,
}

fn luminance(w: &[f32; 3]) -> f32 {
    0.2126 * w[0] + 0.7152 * w[1] + 0.0722 * w[2]
}

impl SharpLights {
    /// The `k` brightest cells of `grid` (ties: the lower index first).
    pub fn new(grid: &ShadingGrid, k: usize) -> SharpLights {
        let mut cells: Vec<usize> = (0..grid.weight.len()).filter(|&m| luminance(&grid.weight[m]) > 0.0).collect();
        cells.sort_by(|&a, &b| luminance(&grid.weight[b]).total_cmp(&luminance(&grid.weight[a])).then(a.cmp(&b)));
        cells.truncate(k.min(MAX_SHARP));
        // A grid of one sample per cell has no sub-cells (empty `sub_dirs`).
        let ns2 = if grid.sub_dirs.is_empty() { 0 } else { grid.ns * grid.ns };
        let sub = ShadingGrid {
            dirs: cells.iter().map(|&m| grid.dirs[m]).collect(),
            weight: cells.iter().map(|&m| grid.weight[m]).collect(),
            ns: grid.ns,
            sub_dirs: cells.iter().flat_map(|&m| grid.sub_dirs[m * ns2..(m + 1) * ns2].to_vec()).collect(),
            sub_share: cells.iter().flat_map(|&m| grid.sub_share[m * ns2..(m + 1) * ns2].to_vec()).collect(),
            reach_cos: grid.reach_cos,
        };
        let mut rest = grid.clone();
        for &m in &cells {
            rest.weight[m] = [0.0; 3];
        }
        let dirs = VisDirections::of(sub.dirs.clone());
        SharpLights { cells, grid: sub, rest, dirs }
    }
}

/// Every texel's point and unit normal on the posed coarse mesh (`table`'s triangle and
/// barycentrics), as a [`Posed`] of `res²` entries; zero where no triangle covers the texel
/// (its normal faces no light, so nothing is traced or added there).
pub fn texel_points(mesh: &Mesh, table: &TexelTable, posed: &Posed, out: &mut Posed) {
    let n = table.res * table.res;
    out.positions.clear();
    out.normals.clear();
    out.positions.resize(n, Vec3A::ZERO);
    out.normals.resize(n, Vec3A::ZERO);
    for i in 0..n {
        let t = table.tri[i];
        if t == NO_TRIANGLE {
            continue;
        }
        let tri = mesh.triangles[t as usize];
        let b = table.bary[i];
        let (mut p, mut nrm) = (Vec3A::ZERO, Vec3A::ZERO);
        for c in 0..3 {
            p += posed.positions[tri[c] as usize] * b[c];
            nrm += posed.normals[tri[c] as usize] * b[c];
        }
        out.positions[i] = p;
        out.normals[i] = nrm.normalize_or_zero();
    }
}

/// Each hand's texels' visibility along the sharp lights' directions: `occluders` are the
/// scene's hands (their vertices cast no rays here), `texels[k]` hand k's [`texel_points`]
/// with its ray offset `eps[k]`; `out[k]` gets one bit per texel and direction. Returns the
/// rays traced.
pub fn trace(
    tracer: &mut Tracer,
    occluders: &[HandRays],
    texels: &[&Posed],
    eps: &[f32],
    dirs: &VisDirections,
    out: &mut [Visibility],
) -> u64 {
    let none: Vec<VertexDedup> = occluders
        .iter()
        .map(|h| VertexDedup { unique: Vec::new(), dup_of: (0..h.posed.positions.len() as u32).collect() })
        .collect();
    let all: Vec<VertexDedup> = texels
        .iter()
        .map(|t| {
            let ids: Vec<u32> = (0..t.positions.len() as u32).collect();
            VertexDedup { unique: ids.clone(), dup_of: ids }
        })
        .collect();
    let no_triangles = Mesh::default();
    let mut hands: Vec<HandRays> = occluders.iter().zip(&none).map(|(h, d)| HandRays { dedup: d, ..*h }).collect();
    hands.extend(texels.iter().zip(&all).zip(eps).map(|((t, d), &e)| HandRays {
        mesh: &no_triangles,
        posed: t,
        dedup: d,
        facing: Facing::Open,
        eps: e,
    }));
    let mut vis: Vec<Visibility> = (0..hands.len()).map(|_| Visibility::default()).collect();
    let rays = tracer.compute(&hands, dirs, &mut vis.iter_mut().collect::<Vec<_>>());
    for (o, v) in out.iter_mut().zip(vis.drain(occluders.len()..)) {
        *o = v;
    }
    rays
}

/// What the sharp texels are shaded with: the skin's GGX roughness per texel (the physics
/// colour's, `HandTier::roughness`, which E(μ, r) is read at), the same widened by the
/// texel's normal spread (`HandTier::lobe_roughness`, the teacher's base's, which the GGX
/// lobe is evaluated at), its F0, and the table of its capped lobe's directional albedo
/// E(μ, r) that the physics colour scales the lobe planes by.
#[derive(Clone, Copy)]
pub struct SharpMaterial<'a> {
    pub roughness: &'a [f32],
    pub lobe_roughness: &'a [f32],
    pub f0: f32,
    pub albedo: &'a SpecularAlbedo,
}

/// The sharp cells' terms at one texel, in the planes' units, by the path tracer's BRDF
/// ([`reflect_cos`](crate::subject::material::reflect_cos)) rather than by the Phong lobes of
/// Eq. 9, whose split product E(μ, r) × lobe a bright cell shows up (module docs).
///
/// - Diffuse: Σ E ω (1 − F(n·l)) n·l, so that `albedo · d / π` is the BRDF's diffuse term.
/// - Specular: Σ E ω f_s(n, v, l) n·l (capped as the path tracer caps it; at the cell's
///   sub-cells, each with its share, where the grid has them), divided by E(`mu`, r) and added
///   to each of the three lobe planes alike: the physics colour blends the lobes with weights
///   that sum to one and scales the blend by E(μ, r), which gives the BRDF's term back.
///
/// `mu` is the texel's view-cosine plane (the vertices', which the physics colour reads),
/// `roughness` the texel's (E(μ, r) is read at it, as the physics colour reads it) and
/// `lobe_roughness` its footprint-widened one (the GGX lobe's), `visible(j)` whether sharp
/// cell j reaches the texel.
#[allow(clippy::too_many_arguments)]
pub fn texel_terms(
    grid: &ShadingGrid,
    p: Vec3A,
    nrm: Vec3A,
    eye: Vec3A,
    mu: f32,
    (roughness, lobe_roughness): (f32, f32),
    mat: &SharpMaterial,
    visible: impl Fn(usize) -> bool,
) -> [f32; CHANNELS] {
    let mut f = [0.0f32; CHANNELS];
    if nrm == Vec3A::ZERO {
        return f;
    }
    let v = (eye - p).normalize_or(nrm);
    let ns2 = if grid.sub_dirs.is_empty() { 0 } else { grid.ns * grid.ns };
    let spec = |l: Vec3A| {
        let c = nrm.dot(l);
        if c <= 0.0 {
            return 0.0;
        }
        ggx_capped(nrm, v, l, lobe_roughness, mat.f0, Some(SPECULAR_CAP)) * c
    };
    let (mut d, mut s) = ([0.0f32; 3], [0.0f32; 3]);
    for (j, (&dir, w)) in grid.dirs.iter().zip(&grid.weight).enumerate() {
        if !visible(j) {
            continue;
        }
        let c = nrm.dot(dir);
        if c > 0.0 {
            let fd = (1.0 - schlick(mat.f0, c)) * c;
            for ch in 0..3 {
                d[ch] += w[ch] * fd;
            }
        }
        let fs = if ns2 <= 1 {
            spec(dir)
        } else {
            let subs = &grid.sub_dirs[j * ns2..(j + 1) * ns2];
            let shares = &grid.sub_share[j * ns2..(j + 1) * ns2];
            subs.iter().zip(shares).map(|(&sd, &share)| share * spec(sd)).sum()
        };
        for ch in 0..3 {
            s[ch] += w[ch] * fs;
        }
    }
    let e = mat.albedo.at(mu, roughness).max(1e-6);
    f[..3].copy_from_slice(&d);
    for a in 0..3 {
        for ch in 0..3 {
            f[3 + 3 * a + ch] = s[ch] / e;
        }
    }
    f
}

/// Add the sharp lights' terms at every texel to a hand's UV planes (channels-first, `PLANES`
/// planes of `texels.positions.len()` texels): [`texel_terms`] over the sharp cells alone, at
/// the texels' points and normals, with their traced bits and the view-cosine plane already
/// in `planes`. `scratch` holds the per-texel terms between calls.
pub fn add_to_planes(
    lights: &SharpLights,
    texels: &Posed,
    vis: &Visibility,
    eye: Vec3A,
    mat: &SharpMaterial,
    scratch: &mut Vec<[f32; CHANNELS]>,
    planes: &mut [f32],
) {
    use rayon::prelude::*;
    let n = texels.positions.len();
    let mu = &planes[VIEW_COS * n..(VIEW_COS + 1) * n];
    let of_cell = &lights.dirs.of_cell;
    scratch.clear();
    scratch.par_extend((0..n).into_par_iter().map(|t| {
        let (p, nrm) = (texels.positions[t], texels.normals[t]);
        let r = (mat.roughness[t], mat.lobe_roughness[t]);
        texel_terms(&lights.grid, p, nrm, eye, mu[t], r, mat, |j| vis.get(t, of_cell[j] as usize))
    }));
    for (t, f) in scratch.iter().enumerate() {
        for (c, v) in f.iter().enumerate() {
            planes[c * n + t] += v;
        }
    }
}
