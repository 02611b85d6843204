// Linear blend skinning of positions and normals; the GPU mirror of `subject::mesh::skin`:
// v' = Σ w_j M_j v, n' = normalise(Σ w_j R_j n) (fallback +Y). One invocation per vertex.

// Keep in sync with `SkinVertex` in skin.rs.
struct SkinVertex {
    position: vec4<f32>,
    normal: vec4<f32>,
    joints: vec4<u32>,
    weights: vec4<f32>,
}

// Keep in sync with `SkinParams` in skin.rs.
struct Params {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rest: array<SkinVertex>;
// Affine joint transforms as 4 columns: the 3×3 part, then the translation.
@group(0) @binding(2) var<storage, read> matrices: array<mat4x4<f32>>;
@group(0) @binding(3) var<storage, read_write> positions: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> normals: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = id.x + id.y * nw.x * 64u;
    if i >= params.count {
        return;
    }
    let v = rest[i];
    let p = v.position.xyz;
    let n = v.normal.xyz;
    var sp = vec3<f32>(0.0);
    var sn = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let w = v.weights[k];
        if w > 0.0 {
            let m = matrices[v.joints[k]];
            let tp = m[0].xyz * p.x + m[1].xyz * p.y + m[2].xyz * p.z + m[3].xyz;
            let tn = m[0].xyz * n.x + m[1].xyz * n.y + m[2].xyz * n.z;
            sp += w * tp;
            sn += w * tn;
        }
    }
    positions[i] = vec4<f32>(sp, 1.0);
    let len2 = dot(sn, sn);
    var nn = vec3<f32>(0.0, 1.0, 0.0);
    if len2 > 0.0 && len2 < 3.0e38 {
        nn = sn * (1.0 / sqrt(len2));
    }
    normals[i] = vec4<f32>(nn, 0.0);
}
