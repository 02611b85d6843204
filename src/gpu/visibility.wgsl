// Visibility bits h_im: does a ray from vertex i (offset eps along its normal) towards
// direction m escape every triangle of the scene? The GPU mirror of
// `features::visibility::compute`: the same Möller–Trumbore test and sign-bit rule as obvhs's
// `Triangle::intersect`, any-hit traversal of a binary BVH built on the CPU by obvhs
// (`Bvh2`: inner nodes point at their left child, the right one follows it). Directions
// below the vertex's horizon count as visible, untraced. Seam duplicates trace from their
// first vertex, which is what the CPU's copy gives. One invocation per (vertex, 32
// directions), writing one u32 word.

// Keep in sync with `VisParams` in visibility.rs.
struct Params {
    vertices: u32,
    dirs: u32,
    // u32 words per vertex (2 × the CPU's u64 words).
    stride: u32,
    eps: f32,
}

// obvhs `Bvh2Node` as uploaded (48 bytes, without obvhs's `small_bvh2_node` feature; the size
// is asserted in visibility.rs). Keep in sync with that struct.
struct Node {
    lo: vec4<f32>,
    hi: vec4<f32>,
    prim_count: u32,
    first_index: u32,
    meta1: u32,
    meta2: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> dup_of: array<u32>;
@group(0) @binding(4) var<storage, read> dirs: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> nodes: array<Node>;
// Triangles in BVH primitive order, three vec4 corners each.
@group(0) @binding(6) var<storage, read> tris: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> vis: array<u32>;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
}

// Entry distance of the ray into the box, or a huge value when it misses (obvhs
// `Aabb::intersect_ray`).
fn box_entry(n: Node, o: vec3<f32>, inv_d: vec3<f32>) -> bool {
    let t1 = (n.lo.xyz - o) * inv_d;
    let t2 = (n.hi.xyz - o) * inv_d;
    let tmin = min(t1, t2);
    let tmax = max(t1, t2);
    let tn = max(max(tmin.x, tmin.y), tmin.z);
    let tf = min(min(tmax.x, tmax.y), tmax.z);
    return tf >= tn && tf >= 0.0;
}

fn hits_triangle(k: u32, o: vec3<f32>, d: vec3<f32>) -> bool {
    let v0 = tris[3u * k].xyz;
    let v1 = tris[3u * k + 1u].xyz;
    let v2 = tris[3u * k + 2u].xyz;
    let e1 = v0 - v1;
    let e2 = v2 - v0;
    let n = cross3(e1, e2);
    let c = v0 - o;
    let r = cross3(d, c);
    let inv_det = 1.0 / dot3(n, d);
    let u = dot3(r, e2) * inv_det;
    let v = dot3(r, e1) * inv_det;
    let w = 1.0 - u - v;
    let signs = bitcast<u32>(u) | bitcast<u32>(v) | bitcast<u32>(w);
    if inv_det == 0.0 || (signs & 0x80000000u) != 0u {
        return false;
    }
    let t = dot3(n, c) * inv_det;
    // t ≤ +∞ fails only for NaN.
    return t >= 0.0 && t <= 3.4028235e38;
}

fn escapes(o: vec3<f32>, d: vec3<f32>) -> bool {
    let inv_d = 1.0 / d;
    var stack: array<u32, 96>;
    var sp = 0u;
    if !box_entry(nodes[0], o, inv_d) {
        return true;
    }
    stack[0] = 0u;
    sp = 1u;
    while sp > 0u {
        sp -= 1u;
        let n = nodes[stack[sp]];
        if n.prim_count > 0u {
            for (var k = n.first_index; k < n.first_index + n.prim_count; k++) {
                if hits_triangle(k, o, d) {
                    return false;
                }
            }
            continue;
        }
        let l = n.first_index;
        if box_entry(nodes[l], o, inv_d) && sp < 96u {
            stack[sp] = l;
            sp += 1u;
        }
        if box_entry(nodes[l + 1u], o, inv_d) && sp < 96u {
            stack[sp] = l + 1u;
            sp += 1u;
        }
    }
    return true;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let g = id.x + id.y * nw.x * 64u;
    if g >= params.vertices * params.stride {
        return;
    }
    let v = g / params.stride;
    let word = g % params.stride;
    let r = dup_of[v];
    let nrm = normals[r].xyz;
    let o = positions[r].xyz + nrm * params.eps;
    var bits = 0u;
    for (var b = 0u; b < 32u; b++) {
        let m = word * 32u + b;
        if m >= params.dirs {
            break;
        }
        let d = dirs[m].xyz;
        if dot3(nrm, d) <= 0.0 || escapes(o, d) {
            bits |= 1u << b;
        }
    }
    vis[g] = bits;
}
