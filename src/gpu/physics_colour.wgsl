// Physics-only texel colour from the UV feature planes: albedo · d / π plus the
// roughness-blended specular lobes; the GPU mirror of `frame::physics_colour`. One
// invocation per texel; colour as vec4 (rgb, 0).

// Keep in sync with `ColourParams` in physics_colour.rs.
struct Params {
    texels: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Keep in sync with `TexelMaterial` in physics_colour.rs.
struct Material {
    albedo: vec4<f32>,
    spec_weight: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
@group(0) @binding(2) var<storage, read> planes: array<f32>;
@group(0) @binding(3) var<storage, read_write> colour: array<vec4<f32>>;

const FRAC_1_PI: f32 = 0.31830987;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let k = id.x + id.y * nw.x * 64u;
    let n = params.texels;
    if k >= n {
        return;
    }
    let m = materials[k];
    let w = m.spec_weight;
    var c = vec3<f32>(0.0);
    for (var ch = 0u; ch < 3u; ch++) {
        let d = planes[ch * n + k];
        let s = w.x * planes[(3u + ch) * n + k] + w.y * planes[(6u + ch) * n + k] + w.z * planes[(9u + ch) * n + k];
        c[ch] = m.albedo[ch] * d * FRAC_1_PI + s;
    }
    colour[k] = vec4<f32>(c, 0.0);
}
