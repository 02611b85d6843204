// Voxel fill: each kept primitive's voxels get (colour of their surface texel, density);
// the GPU mirror of the fill in `frame::fill_march_scene`. One invocation per voxel of one
// hand's kept primitives, written at `dst` onwards in the frame's voxel buffer.

// Keep in sync with `FillParams` in march.rs.
struct Params {
    // Voxels to write (kept primitives × per).
    count: u32,
    per: u32,
    dst: u32,
    pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Index in the hand's layout of each kept primitive.
@group(0) @binding(1) var<storage, read> kept: array<u32>;
@group(0) @binding(2) var<storage, read> surface_texel: array<u32>;
@group(0) @binding(3) var<storage, read> density: array<f32>;
@group(0) @binding(4) var<storage, read> colour: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> voxels: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let g = id.x + id.y * nw.x * 64u;
    if g >= params.count {
        return;
    }
    let src = kept[g / params.per] * params.per + g % params.per;
    let c = colour[surface_texel[src]];
    voxels[params.dst + g] = vec4<f32>(c.xyz, density[src]);
}
