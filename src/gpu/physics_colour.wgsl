// Physics-only texel colour from the UV feature planes: albedo · d / π plus the
// roughness-blended specular lobes × E(n·v, r); the GPU mirror of `frame::physics_colour`.
// One invocation per texel; colour as vec4 (rgb, 0).

// Keep in sync with `ColourParams` in physics_colour.rs.
struct Params {
    texels: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Keep in sync with `TexelMaterial` in physics_colour.rs (albedo.w: roughness; spec_weight.w:
// 1 where the blend is scaled by E(n·v, r)).
struct Material {
    albedo: vec4<f32>,
    spec_weight: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var<storage, read> planes: array<f32>;
@group(0) @binding(3) var<storage, read_write> colour: array<vec4<f32>>;
// E(μ, r), `subject::material::SpecularAlbedo`'s table: [r][μ], ALBEDO_RES² entries.
@group(0) @binding(4) var<storage, read> lut: array<f32>;

const FRAC_1_PI: f32 = 0.31830987;
// Keep in sync with `features::VIEW_COS` and `subject::material::ALBEDO_RES`.
const VIEW_COS: u32 = 12u;
const ALBEDO_RES: u32 = 32u;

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
    let k = id.x + id.y * nw.x * 64u;
    let n = params.texels;
    if k >= n {
        return;
    }
    let m = materials[k];
    let w = m.spec_weight;
    var scale = 1.0;
    if w.w != 0.0 {
        scale = specular_albedo(planes[VIEW_COS * n + k], m.albedo.w);
    }
    var c = vec3<f32>(0.0);
    for (var ch = 0u; ch < 3u; ch++) {
        let d = planes[ch * n + k];
        let s = w.x * planes[(3u + ch) * n + k] + w.y * planes[(6u + ch) * n + k] + w.z * planes[(9u + ch) * n + k];
        c[ch] = m.albedo[ch] * d * FRAC_1_PI + scale * s;
    }
    colour[k] = vec4<f32>(c, 0.0);
}
