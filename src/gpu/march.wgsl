// Front-to-back ray marching of the posed primitives; the GPU mirror of `mvp::march::march`
// with the trilinear RGB shader. A camera's pixel (`main`) takes its candidate primitives
// from its screen tile's list (`mvp::march::ViewBins`, binned on the CPU and uploaded), as
// the CPU's march does; a ray from anywhere (`march_ray`: the GPU teacher's shadow rays)
// from a binary BVH over their occupied world bounds (obvhs, uploaded), as the CPU's
// `march_with` does. Either way the candidates are refined by the exact slab test in each
// primitive's frame and kept in the CPU's order; then the same fixed-step walk as the CPU:
// steps shortened to land on box boundaries, densities of overlapping boxes added, colour
// their density-weighted mean, early exit below `t_min`. One invocation per pixel.

const MAX_INTERVALS: u32 = 48u;

// Keep in sync with `MarchCamera` in march.rs.
struct Camera {
    origin: vec4<f32>,
    // world_from_cam's 3×3 columns.
    x_axis: vec4<f32>,
    y_axis: vec4<f32>,
    z_axis: vec4<f32>,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    width: u32,
    height: u32,
    step: f32,
    t_min: f32,
    // Voxels per primitive along x, y, z.
    vx: u32,
    vy: u32,
    vz: u32,
    // Whether the BVH holds any box (`march_ray`).
    has_prims: u32,
    // Screen tiles per row of `tile_start` (`main`).
    tiles_x: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// Keep in sync with `GpuPrim` in march.rs.
struct Prim {
    // The centre; w: u0 of the rectangle the bend is read in (`MarchPrim::bend_box`), whose
    // u1, v0 and v1 are c0.w, c1.w and c2.w.
    center: vec4<f32>,
    // Columns of the world→local matrix (rows of Rᵀ scaled by 1/half).
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
    // Occupied local box; lo.w holds the first voxel's index in its hand's voxels, hi.w
    // that hand (0 or 1), both as u32 bits.
    lo: vec4<f32>,
    hi: vec4<f32>,
    // The bend Δ(u, v) = c0 + c1 u + c2 v + c3 u² + c4 uv + c5 v²: bend0 = c0…c3,
    // bend1 = (c4, c5, the rest voxels' occupied z range).
    bend0: vec4<f32>,
    bend1: vec4<f32>,
}

struct Node {
    lo: vec4<f32>,
    hi: vec4<f32>,
    prim_count: u32,
    first_index: u32,
    meta1: u32,
    meta2: u32,
}

@group(0) @binding(0) var<uniform> cam: Camera;
@group(0) @binding(1) var<storage, read> prims: array<Prim>;
@group(0) @binding(2) var<storage, read> nodes: array<Node>;
// BVH primitive order → primitive index.
@group(0) @binding(3) var<storage, read> leaf_prims: array<u32>;
// (r, g, b, σ) per voxel, one buffer per hand (a paper-tier hand fills a 128 MiB binding).
@group(0) @binding(4) var<storage, read> voxels0: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> voxels1: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> rgba: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> depth: array<f32>;
// The view's tiles (`mvp::march::ViewBins`): tile t's boxes are
// tile_items[tile_start[t] .. tile_start[t + 1]], ascending. (8-14 are the teacher's.)
@group(0) @binding(15) var<storage, read> tile_start: array<u32>;
@group(0) @binding(16) var<storage, read> tile_items: array<u32>;

fn voxel(hand: u32, i: u32) -> vec4<f32> {
    if hand == 0u {
        return voxels0[i];
    }
    return voxels1[i];
}

fn mul3(p: Prim, v: vec3<f32>) -> vec3<f32> {
    return p.c0.xyz * v.x + p.c1.xyz * v.y + p.c2.xyz * v.z;
}

fn box_hit(n: Node, o: vec3<f32>, inv_d: vec3<f32>) -> bool {
    let t1 = (n.lo.xyz - o) * inv_d;
    let t2 = (n.hi.xyz - o) * inv_d;
    let tmin = min(t1, t2);
    let tmax = max(t1, t2);
    let tn = max(max(tmin.x, tmin.y), tmin.z);
    let tf = min(min(tmax.x, tmax.y), tmax.z);
    return tf >= tn && tf >= 0.0;
}

// Whether p's content is sheared (`MarchPrim::local`).
fn bent(p: Prim) -> bool {
    return any(p.bend0 != vec4<f32>(0.0)) || p.bend1.x != 0.0 || p.bend1.y != 0.0;
}

// Trilinear (colour, σ) of primitive p at local coordinates l ∈ [−1, 1]³.
fn sample(p: Prim, l: vec3<f32>) -> vec4<f32> {
    let size = vec3<f32>(f32(cam.vx), f32(cam.vy), f32(cam.vz));
    var g = (l * 0.5 + 0.5) * size - 0.5;
    g = clamp(g, vec3<f32>(0.0), size - 1.0);
    let x0 = u32(g.x);
    let y0 = u32(g.y);
    let z0 = u32(g.z);
    let x1 = min(x0 + 1u, cam.vx - 1u);
    let y1 = min(y0 + 1u, cam.vy - 1u);
    let z1 = min(z0 + 1u, cam.vz - 1u);
    let f = g - vec3<f32>(f32(x0), f32(y0), f32(z0));
    let base = bitcast<u32>(p.lo.w);
    let hand = bitcast<u32>(p.hi.w);
    let sx = cam.vx;
    let sy = cam.vy;
    let gx = 1.0 - f.x;
    let gy = 1.0 - f.y;
    let gz = 1.0 - f.z;
    var acc = vec4<f32>(0.0);
    acc += gx * gy * gz * voxel(hand, base + (z0 * sy + y0) * sx + x0);
    acc += f.x * gy * gz * voxel(hand, base + (z0 * sy + y0) * sx + x1);
    acc += gx * f.y * gz * voxel(hand, base + (z0 * sy + y1) * sx + x0);
    acc += f.x * f.y * gz * voxel(hand, base + (z0 * sy + y1) * sx + x1);
    acc += gx * gy * f.z * voxel(hand, base + (z1 * sy + y0) * sx + x0);
    acc += f.x * gy * f.z * voxel(hand, base + (z1 * sy + y0) * sx + x1);
    acc += gx * f.y * f.z * voxel(hand, base + (z1 * sy + y1) * sx + x0);
    acc += f.x * f.y * f.z * voxel(hand, base + (z1 * sy + y1) * sx + x1);
    return acc;
}

// Whether the interval entered at `ta` of primitive `ia` comes before the one entered at `tb`
// of `ib`: by entry, then by primitive (`mvp::march::before`).
fn before(ta: f32, ia: u32, tb: f32, ib: u32) -> bool {
    return ta < tb || (ta == tb && ia < ib);
}

// What one ray gathers: premultiplied colour and alpha, and the distance where opacity
// reached ½ (0 if it never did).
struct MarchOut {
    rgba: vec4<f32>,
    t_half: f32,
}

// The intervals one ray crosses, kept as the CPU keeps them (`mvp::march::keep`): at most
// MAX_INTERVALS, ordered by (entry, primitive), a full list dropping its last interval for
// a nearer one.
struct Intervals {
    t0s: array<f32, 48>,
    t1s: array<f32, 48>,
    ids: array<u32, 48>,
    n: u32,
}

// The slab test of primitive `pi` (`mvp::march::slab`); keeps its interval if the ray
// crosses its occupied part ahead of the origin.
fn test_box(iv: ptr<function, Intervals>, pi: u32, origin: vec3<f32>, dir: vec3<f32>) {
    let p = prims[pi];
    let o = mul3(p, origin - p.center.xyz);
    let d = mul3(p, dir);
    let id_ = 1.0 / d;
    let a = (p.lo.xyz - o) * id_;
    let b = (p.hi.xyz - o) * id_;
    let mn = min(a, b);
    let mx = max(a, b);
    let t0 = max(max(max(mn.x, mn.y), mn.z), 0.0);
    let t1 = min(min(mx.x, mx.y), mx.z);
    var take = t1 > t0;
    var n = (*iv).n;
    if take && n == MAX_INTERVALS {
        take = before(t0, pi, (*iv).t0s[n - 1u], (*iv).ids[n - 1u]);
        if take {
            n -= 1u;
        }
    }
    if take {
        var j = n;
        while j > 0u && before(t0, pi, (*iv).t0s[j - 1u], (*iv).ids[j - 1u]) {
            (*iv).t0s[j] = (*iv).t0s[j - 1u];
            (*iv).t1s[j] = (*iv).t1s[j - 1u];
            (*iv).ids[j] = (*iv).ids[j - 1u];
            j -= 1u;
        }
        (*iv).t0s[j] = t0;
        (*iv).t1s[j] = t1;
        (*iv).ids[j] = pi;
        n += 1u;
    }
    (*iv).n = n;
}

// March one ray from anywhere (`mvp::march::march_with`): boxes from the BVH, then the walk.
fn march_ray(origin: vec3<f32>, dir: vec3<f32>) -> MarchOut {
    var iv: Intervals;
    iv.n = 0u;
    var stack: array<u32, 96>;
    let inv_d = 1.0 / dir;
    var sp = 0u;
    if cam.has_prims != 0u && box_hit(nodes[0], origin, inv_d) {
        stack[0] = 0u;
        sp = 1u;
    }
    while sp > 0u {
        sp -= 1u;
        let node = nodes[stack[sp]];
        if node.prim_count > 0u {
            for (var k = node.first_index; k < node.first_index + node.prim_count; k++) {
                test_box(&iv, leaf_prims[k], origin, dir);
            }
            continue;
        }
        let l = node.first_index;
        if box_hit(nodes[l], origin, inv_d) && sp < 96u {
            stack[sp] = l;
            sp += 1u;
        }
        if box_hit(nodes[l + 1u], origin, inv_d) && sp < 96u {
            stack[sp] = l + 1u;
            sp += 1u;
        }
    }
    return walk(&iv, origin, dir);
}

// The fixed-step walk through the gathered intervals (`mvp::march::walk`).
fn walk(iv: ptr<function, Intervals>, origin: vec3<f32>, dir: vec3<f32>) -> MarchOut {
    var out: MarchOut;
    out.rgba = vec4<f32>(0.0);
    out.t_half = 0.0;
    let n = (*iv).n;
    if n == 0u {
        return out;
    }
    var t = (*iv).t0s[0];
    var trans = 1.0;
    var dep = 0.0;
    var first = 0u;
    var rgb = vec3<f32>(0.0);
    var ssig: array<f32, 48>;
    var scol: array<vec3<f32>, 48>;
    loop {
        while first < n && (*iv).t1s[first] <= t {
            first += 1u;
        }
        if first == n {
            break;
        }
        var next = t + cam.step;
        var any_active = false;
        for (var k = first; k < n; k++) {
            if (*iv).t0s[k] > t {
                next = min(next, (*iv).t0s[k]);
                break;
            }
            if (*iv).t1s[k] > t {
                any_active = true;
                next = min(next, (*iv).t1s[k]);
            }
        }
        if !any_active {
            // Gap between boxes: jump to the next entry.
            var found = false;
            var tn = 0.0;
            for (var k = first; k < n; k++) {
                if (*iv).t0s[k] > t {
                    if !found || (*iv).t0s[k] < tn {
                        tn = (*iv).t0s[k];
                    }
                    found = true;
                }
            }
            if !found {
                break;
            }
            t = tn;
            continue;
        }
        let dt = next - t;
        let tm = t + 0.5 * dt;
        let pos = origin + dir * tm;
        var sig = 0.0;
        var ns = 0u;
        for (var k = first; k < n; k++) {
            if (*iv).t0s[k] > tm {
                break;
            }
            if (*iv).t1s[k] <= tm {
                continue;
            }
            let p = prims[(*iv).ids[k]];
            // Rest-voxel coordinates: the bend undone (`MarchPrim::local`).
            var l = mul3(p, pos - p.center.xyz);
            if bent(p) {
                let c = p.bend0;
                let u = clamp(l.x, p.center.w, p.c0.w);
                let v = clamp(l.y, p.c1.w, p.c2.w);
                l.z -= c.x + u * (c.y + c.w * u + p.bend1.x * v) + v * (c.z + p.bend1.y * v);
                if !(l.z >= p.bend1.z && l.z <= p.bend1.w) {
                    continue;
                }
            }
            let s = sample(p, l);
            if s.w > 0.0 {
                sig += s.w;
                ssig[ns] = s.w;
                scol[ns] = s.xyz;
                ns += 1u;
            }
        }
        if sig > 0.0 {
            let alpha = 1.0 - exp(-sig * dt);
            let w = trans * alpha / sig;
            for (var k = 0u; k < ns; k++) {
                rgb += (w * ssig[k]) * scol[k];
            }
            let before = trans;
            trans *= 1.0 - alpha;
            if before > 0.5 && trans <= 0.5 {
                dep = tm;
            }
            if trans < cam.t_min {
                break;
            }
        }
        t = next;
    }
    out.rgba = vec4<f32>(rgb, 1.0 - trans);
    out.t_half = dep;
    return out;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= cam.width || id.y >= cam.height {
        return;
    }
    let pix = id.y * cam.width + id.x;
    rgba[pix] = vec4<f32>(0.0);
    depth[pix] = 0.0;
    // Camera ray through the pixel centre (Camera::ray).
    let u = f32(id.x) + 0.5;
    let v = f32(id.y) + 0.5;
    let dc = vec3<f32>((u - cam.cx) / cam.fx, -(v - cam.cy) / cam.fy, -1.0);
    let dw = cam.x_axis.xyz * dc.x + cam.y_axis.xyz * dc.y + cam.z_axis.xyz * dc.z;
    let dir = dw * (1.0 / sqrt(dot(dw, dw)));
    // The boxes of this pixel's tile (`mvp::march::march`).
    var iv: Intervals;
    iv.n = 0u;
    let t = (id.y / 8u) * cam.tiles_x + id.x / 8u;
    for (var k = tile_start[t]; k < tile_start[t + 1u]; k++) {
        test_box(&iv, tile_items[k], cam.origin.xyz, dir);
    }
    let m = walk(&iv, cam.origin.xyz, dir);
    rgba[pix] = m.rgba;
    let fwd = -cam.z_axis.xyz;
    if m.t_half > 0.0 {
        depth[pix] = m.t_half * dot(dir, fwd);
    }
}
