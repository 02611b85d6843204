// Per-vertex diffuse (Eq. 8) and normalised Phong specular (Eq. 9) over the light grid; the
// GPU mirror of `features::shading::shade`, with the same loop order so sums agree to f32
// rounding. One invocation per vertex; output 13 floats per vertex (d rgb, then s(16), s(32),
// s(64) rgb, then the view cosine n·v).

// Keep in sync with `ShadeParams` in shading.rs.
struct Params {
    eye: vec4<f32>,
    // (α+1)/(2π) per lobe; w unused.
    norm: vec4<f32>,
    count: u32,
    cells: u32,
    ns: u32,
    // u32 words of visibility per vertex; 0: visibility off (every direction visible).
    vis_words: u32,
    reach_cos: f32,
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
@group(0) @binding(6) var<storage, read_write> features: array<f32>;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

fn lobes(c: f32) -> vec3<f32> {
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let c16 = c8 * c8;
    let c32 = c16 * c16;
    return vec3<f32>(c16, c32, c32 * c32);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = id.x + id.y * nw.x * 64u;
    if i >= params.count {
        return;
    }
    let p = positions[i].xyz;
    let nrm = normals[i].xyz;
    // normalize_or(nrm): the eye direction, or the normal when the eye sits on the vertex.
    let e = params.eye.xyz - p;
    let l2 = dot3(e, e);
    var v = nrm;
    if l2 > 0.0 && l2 < 3.0e38 {
        v = e * (1.0 / sqrt(l2));
    }
    let refl = nrm * (2.0 * dot3(nrm, v)) - v;
    var d = vec3<f32>(0.0);
    var s0 = vec3<f32>(0.0);
    var s1 = vec3<f32>(0.0);
    var s2 = vec3<f32>(0.0);
    let ns2 = params.ns * params.ns;
    for (var m = 0u; m < params.cells; m++) {
        let cell = cells[m];
        let dir = cell.dir.xyz;
        let cn = dot3(nrm, dir);
        if params.vis_words > 0u {
            let vd = bitcast<u32>(cell.weight.w);
            let word = vis[i * params.vis_words + vd / 32u];
            if ((word >> (vd % 32u)) & 1u) == 0u {
                continue;
            }
        }
        let w = cell.weight.xyz;
        if cn > 0.0 {
            d += w * cn;
        }
        if params.ns == 1u {
            let cr = dot3(refl, dir);
            if cn > 0.0 && cr > 0.0 {
                let l = lobes(cr);
                s0 += w * l.x;
                s1 += w * l.y;
                s2 += w * l.z;
            }
        } else if dot3(refl, dir) > params.reach_cos {
            var acc = vec3<f32>(0.0);
            for (var k = 0u; k < ns2; k++) {
                // xyz: the sub-cell's energy centroid; w: its share of the cell's light.
                let sub = sub_dirs[m * ns2 + k];
                let sd = sub.xyz;
                let cr = dot3(refl, sd);
                if cr > 0.0 && dot3(nrm, sd) > 0.0 {
                    acc += lobes(cr) * sub.w;
                }
            }
            s0 += w * acc.x;
            s1 += w * acc.y;
            s2 += w * acc.z;
        }
    }
    let o = i * 13u;
    features[o] = d.x;
    features[o + 1u] = d.y;
    features[o + 2u] = d.z;
    let t0 = s0 * params.norm.x;
    let t1 = s1 * params.norm.y;
    let t2 = s2 * params.norm.z;
    features[o + 3u] = t0.x;
    features[o + 4u] = t0.y;
    features[o + 5u] = t0.z;
    features[o + 6u] = t1.x;
    features[o + 7u] = t1.y;
    features[o + 8u] = t1.z;
    features[o + 9u] = t2.x;
    features[o + 10u] = t2.y;
    features[o + 11u] = t2.z;
    features[o + 12u] = dot3(nrm, v);
}
