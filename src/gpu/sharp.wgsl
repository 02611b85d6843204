// The sharp lights' terms into a hand's UV planes: the GPU mirror of
// `features::sharp::texel_terms` and `add_to_planes`. One invocation per texel: at its point
// and normal (interpolated on the CPU), over the sharp cells its bits reach, the path
// tracer's BRDF: diffuse (1 − F(n·l)) n·l into the diffuse channels, the capped GGX lobe
// × n·l over E(μ, r) into each lobe's channels (μ: the view-cosine plane, the vertices').

// Keep in sync with `SharpParams` in sharp.rs.
struct Params {
    eye: vec4<f32>,
    texels: u32,
    cells: u32,
    ns: u32,
    // u32 words of visibility per texel.
    vis_words: u32,
    f0: f32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Keep in sync with `ShadeCell` in shading.rs.
struct Cell {
    dir: vec4<f32>,
    // E_m ω_m rgb; w: the cell's visibility direction (as u32 bits).
    weight: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> cells: array<Cell>;
@group(0) @binding(4) var<storage, read> sub_dirs: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> vis: array<u32>;
// Per texel, two values: the roughness E(μ, r) is read at, then the lobe's.
@group(0) @binding(6) var<storage, read> roughness: array<f32>;
// E(μ, r), `subject::material::SpecularAlbedo`'s table: [r][μ], ALBEDO_RES² entries.
@group(0) @binding(7) var<storage, read> lut: array<f32>;
@group(0) @binding(8) var<storage, read_write> planes: array<f32>;

const PI: f32 = 3.14159265;
const INV_PI: f32 = 0.31830987;
// Keep in sync with `features::VIEW_COS`, `subject::material::ALBEDO_RES` and
// `subject::material::SPECULAR_CAP`.
const VIEW_COS: u32 = 12u;
const ALBEDO_RES: u32 = 32u;
const SPECULAR_CAP: f32 = 8.0;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn schlick(f0: f32, c: f32) -> f32 {
    let m = 1.0 - clamp(c, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

// `subject::material::ggx_capped` times n·l; 0 below either horizon.
fn lobe_cos(n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>, rough: f32, f0: f32) -> f32 {
    let nl = dot3(n, wi);
    if nl <= 0.0 {
        return 0.0;
    }
    let hs = wo + wi;
    let hl = dot3(hs, hs);
    if hl <= 0.0 {
        return 0.0;
    }
    let h = hs * (1.0 / sqrt(hl));
    let nv = dot3(n, wo);
    let nh = dot3(n, h);
    if nv <= 0.0 || nh <= 0.0 {
        return 0.0;
    }
    let a = max(rough * rough, 1e-3);
    let a2 = a * a;
    let dd = nh * nh * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * dd * dd);
    let k = a * 0.5;
    let g = (nl / (nl * (1.0 - k) + k)) * (nv / (nv * (1.0 - k) + k));
    let fs = d * g * schlick(f0, dot3(wo, h)) / (4.0 * nl * nv);
    return min(fs, SPECULAR_CAP * INV_PI / max(nl, 1e-6)) * nl;
}

// SpecularAlbedo::at: bilinear in (μ, r), both clamped to [0, 1].
fn specular_albedo(mu: f32, r: f32) -> f32 {
    let m = f32(ALBEDO_RES - 1u);
    let x = clamp(mu, 0.0, 1.0) * m;
    let y = clamp(r, 0.0, 1.0) * m;
    let x0 = min(u32(x), ALBEDO_RES - 2u);
    let y0 = min(u32(y), ALBEDO_RES - 2u);
    let fx = x - f32(x0);
    let fy = y - f32(y0);
    let i = y0 * ALBEDO_RES + x0;
    let top = lut[i] + (lut[i + 1u] - lut[i]) * fx;
    let bot = lut[i + ALBEDO_RES] + (lut[i + ALBEDO_RES + 1u] - lut[i + ALBEDO_RES]) * fx;
    return top + (bot - top) * fy;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let t = id.x + id.y * nw.x * 64u;
    let n = params.texels;
    if t >= n {
        return;
    }
    let nrm = normals[t].xyz;
    if nrm.x == 0.0 && nrm.y == 0.0 && nrm.z == 0.0 {
        return;
    }
    let p = positions[t].xyz;
    // normalize_or(nrm): the eye direction, or the normal when the eye sits on the texel.
    let e = params.eye.xyz - p;
    let l2 = dot3(e, e);
    var v = nrm;
    if l2 > 0.0 && l2 < 3.0e38 {
        v = e * (1.0 / sqrt(l2));
    }
    // The roughness E(μ, r) is read at (the physics colour's), and the lobe's: widened by
    // the texel's normal spread, as the teacher's base.
    let r = roughness[2u * t];
    let rl = roughness[2u * t + 1u];
    let f0 = params.f0;
    let ns2 = params.ns * params.ns;
    var d = vec3<f32>(0.0);
    var s = vec3<f32>(0.0);
    for (var m = 0u; m < params.cells; m++) {
        let cell = cells[m];
        let vd = bitcast<u32>(cell.weight.w);
        let word = vis[t * params.vis_words + vd / 32u];
        if ((word >> (vd % 32u)) & 1u) == 0u {
            continue;
        }
        let dir = cell.dir.xyz;
        let w = cell.weight.xyz;
        let c = dot3(nrm, dir);
        if c > 0.0 {
            d += w * ((1.0 - schlick(f0, c)) * c);
        }
        var fs = 0.0;
        if params.ns > 1u {
            for (var k = 0u; k < ns2; k++) {
                // xyz: the sub-cell's energy centroid; w: its share of the cell's light.
                let sub = sub_dirs[m * ns2 + k];
                fs += sub.w * lobe_cos(nrm, v, sub.xyz, rl, f0);
            }
        } else {
            fs = lobe_cos(nrm, v, dir, rl, f0);
        }
        s += w * fs;
    }
    let ea = max(specular_albedo(planes[VIEW_COS * n + t], r), 1e-6);
    let sl = s / ea;
    for (var ch = 0u; ch < 3u; ch++) {
        planes[ch * n + t] = planes[ch * n + t] + d[ch];
        for (var a = 0u; a < 3u; a++) {
            let i = (3u + 3u * a + ch) * n + t;
            planes[i] = planes[i] + sl[ch];
        }
    }
}
