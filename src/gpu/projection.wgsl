// Per-vertex features → texel-aligned UV planes by barycentric interpolation through the
// texel table; the GPU mirror of `features::projection::project`. One invocation per texel,
// writing all 13 planes of it: out[c · res² + texel].

// Keep in sync with `ProjectParams` in projection.rs.
struct Params {
    texels: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Keep in sync with `TexelEntry` in projection.rs.
struct Texel {
    // Triangle index, 0xffffffff where no triangle covers the texel.
    tri: u32,
    b0: f32,
    b1: f32,
    b2: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> table: array<Texel>;
@group(0) @binding(2) var<storage, read> triangles: array<u32>;
@group(0) @binding(3) var<storage, read> features: array<f32>;
@group(0) @binding(4) var<storage, read_write> planes: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = id.x + id.y * nw.x * 64u;
    if i >= params.texels {
        return;
    }
    let t = table[i];
    if t.tri == 0xffffffffu {
        for (var c = 0u; c < 13u; c++) {
            planes[c * params.texels + i] = 0.0;
        }
        return;
    }
    let a = triangles[3u * t.tri] * 13u;
    let b = triangles[3u * t.tri + 1u] * 13u;
    let d = triangles[3u * t.tri + 2u] * 13u;
    for (var c = 0u; c < 13u; c++) {
        planes[c * params.texels + i] = t.b0 * features[a + c] + t.b1 * features[b + c] + t.b2 * features[d + c];
    }
}
