// The sharp lights' terms into a hand's UV planes: the GPU mirror of the addition in
// `features::sharp::add_to_planes`. Their features at each texel (13 floats per texel, from
// the shading pass over the texel points) add their 12 light channels to the planes
// (channels-first, `texels` per plane); the view-cosine plane is the vertices'.

// Keep in sync with `SharpParams` in sharp.rs.
struct Params {
    texels: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> features: array<f32>;
@group(0) @binding(2) var<storage, read_write> planes: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let t = id.x + id.y * nw.x * 64u;
    let n = params.texels;
    if t >= n {
        return;
    }
    for (var c = 0u; c < 12u; c++) {
        planes[c * n + t] = planes[c * n + t] + features[t * 13u + c];
    }
}
