// Visibility bits h_im by projection, the GPU twin of `features::visibility` (its module docs
// give the method): all rays of direction m are parallel, so the scene's triangles are
// projected onto the plane (a, b) perpendicular to d = a × b and binned once per direction
// (`bin`, one workgroup per direction); then a ray from vertex i's offset origin along d
// tests only the triangles of its cell (`main`, one invocation per vertex and 32
// directions, writing one u32 word). The per-triangle test is the CPU's, operation for
// operation: light-facing faces only on closed hands (the face normal against d; the first
// corner's w: 1 outward, -1 inward, 0 open: both sides), counter-clockwise order, the
// deepest corner and (x, y) bounds, three edge functions relative to the origin, the
// weighted depth. The grid here is the projected
// bounding sphere in at most 32 × 32 cells (workgroup memory), not the CPU's; the bounds
// test makes the bits independent of the cells. Directions below the vertex's horizon
// count as visible, untraced. Seam duplicates trace from their first vertex.

// Keep in sync with `VisParams` in visibility.rs.
struct Params {
    // Bounding sphere of the scene's posed vertices.
    centre: vec3<f32>,
    radius: f32,
    // Binning cell width wanted (metres); the grid holds at most G_MAX per axis.
    cell: f32,
    tris: u32,
    dirs: u32,
    // Entries per direction in `entries`; a direction that needs more tests every triangle.
    cap: u32,
    vertices: u32,
    // u32 words per vertex (2 × the CPU's u64 words).
    stride: u32,
    eps: f32,
    pad: u32,
}

const G_MAX: u32 = 32u;
const CELLS: u32 = 1024u;
const OVERFLOW: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> params: Params;
// Per direction: a, b, d (xyz of three vec4s).
@group(0) @binding(1) var<storage, read> dirs: array<vec4<f32>>;
// Three corners per scene triangle (xyz; the first corner's w is the hand's facing).
@group(0) @binding(2) var<storage, read> corners: array<vec4<f32>>;
// Per direction: CELLS + 1 entry offsets (the last: the total, or OVERFLOW).
@group(0) @binding(3) var<storage, read_write> start: array<u32>;
// Per direction: `cap` triangle indices, cell after cell.
@group(0) @binding(4) var<storage, read_write> entries: array<u32>;
@group(0) @binding(5) var<storage, read> positions: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> dup_of: array<u32>;
@group(0) @binding(8) var<storage, read_write> vis: array<u32>;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

struct Grid {
    x0: f32,
    y0: f32,
    inv: f32,
    g: i32,
}

fn grid_of(m: u32) -> Grid {
    let a = dirs[3u * m].xyz;
    let b = dirs[3u * m + 1u].xyz;
    let r = max(params.radius, 1e-6);
    let g = clamp(i32(ceil(2.0 * r / max(params.cell, 1e-9))), 1, i32(G_MAX));
    return Grid(dot3(params.centre, a) - r, dot3(params.centre, b) - r, f32(g) / (2.0 * r), g);
}

fn cell_of(gr: Grid, x: f32, y: f32) -> vec2<u32> {
    let i = clamp(i32((x - gr.x0) * gr.inv), 0, gr.g - 1);
    let j = clamp(i32((y - gr.y0) * gr.inv), 0, gr.g - 1);
    return vec2<u32>(u32(i), u32(j));
}

// Triangle t projected along direction m: corners counter-clockwise in (a, b) as (x, y,
// depth), and whether it can stop a ray (`kept`).
struct Projected {
    p0: vec3<f32>,
    p1: vec3<f32>,
    p2: vec3<f32>,
    kept: bool,
}

// Direction m's frame: a, b and d = a × b.
struct DirFrame {
    a: vec3<f32>,
    b: vec3<f32>,
    d: vec3<f32>,
}

fn frame_of(m: u32) -> DirFrame {
    return DirFrame(dirs[3u * m].xyz, dirs[3u * m + 1u].xyz, dirs[3u * m + 2u].xyz);
}

fn project(t: u32, f: DirFrame) -> Projected {
    let a = f.a;
    let b = f.b;
    let d = f.d;
    let c0 = corners[3u * t];
    let c1 = corners[3u * t + 1u].xyz;
    let c2 = corners[3u * t + 2u].xyz;
    // The face normal (b − a) × (c − a) against d, spelled out as the CPU's `face_normal`.
    let u = c1 - c0.xyz;
    let v = c2 - c0.xyz;
    let n = vec3<f32>(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
    let s = dot3(n, d);
    var kept = s != 0.0;
    if c0.w > 0.5 {
        kept = s > 0.0;
    } else if c0.w < -0.5 {
        kept = s < 0.0;
    }
    let p0 = vec3<f32>(dot3(c0.xyz, a), dot3(c0.xyz, b), dot3(c0.xyz, d));
    let p1 = vec3<f32>(dot3(c1, a), dot3(c1, b), dot3(c1, d));
    let p2 = vec3<f32>(dot3(c2, a), dot3(c2, b), dot3(c2, d));
    if s > 0.0 {
        return Projected(p0, p1, p2, kept);
    }
    return Projected(p0, p2, p1, kept);
}

var<workgroup> count: array<atomic<u32>, 1024>;
var<workgroup> part: array<u32, 256>;

// Bin every kept triangle of the scene for direction m into the cells its bounds span:
// count, prefix-sum, fill. Within a cell the order is the atomics', which the any-hit
// result does not depend on.
@compute @workgroup_size(256)
fn bin(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) nw: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    let m = wg.x + wg.y * nw.x;
    if m >= params.dirs {
        return;
    }
    let gr = grid_of(m);
    let fr = frame_of(m);
    for (var c = li; c < CELLS; c += 256u) {
        atomicStore(&count[c], 0u);
    }
    workgroupBarrier();
    for (var t = li; t < params.tris; t += 256u) {
        let p = project(t, fr);
        if !p.kept {
            continue;
        }
        let lo = cell_of(gr, min(min(p.p0.x, p.p1.x), p.p2.x), min(min(p.p0.y, p.p1.y), p.p2.y));
        let hi = cell_of(gr, max(max(p.p0.x, p.p1.x), p.p2.x), max(max(p.p0.y, p.p1.y), p.p2.y));
        for (var j = lo.y; j <= hi.y; j++) {
            for (var i = lo.x; i <= hi.x; i++) {
                atomicAdd(&count[j * u32(gr.g) + i], 1u);
            }
        }
    }
    workgroupBarrier();
    // Exclusive prefix over the cells: four per invocation, then a scan of the 256 sums.
    let base = li * 4u;
    var own = array<u32, 4>(0u, 0u, 0u, 0u);
    var sum = 0u;
    for (var k = 0u; k < 4u; k++) {
        own[k] = atomicLoad(&count[base + k]);
        sum += own[k];
    }
    part[li] = sum;
    workgroupBarrier();
    for (var off = 1u; off < 256u; off *= 2u) {
        var v = 0u;
        if li >= off {
            v = part[li - off];
        }
        workgroupBarrier();
        part[li] += v;
        workgroupBarrier();
    }
    let total = workgroupUniformLoad(&part[255]);
    let row = m * (CELLS + 1u);
    var run = part[li] - sum;
    for (var k = 0u; k < 4u; k++) {
        start[row + base + k] = run;
        atomicStore(&count[base + k], run);
        run += own[k];
    }
    if li == 0u {
        start[row + CELLS] = select(total, OVERFLOW, total > params.cap);
    }
    if total > params.cap {
        return;
    }
    workgroupBarrier();
    for (var t = li; t < params.tris; t += 256u) {
        let p = project(t, fr);
        if !p.kept {
            continue;
        }
        let lo = cell_of(gr, min(min(p.p0.x, p.p1.x), p.p2.x), min(min(p.p0.y, p.p1.y), p.p2.y));
        let hi = cell_of(gr, max(max(p.p0.x, p.p1.x), p.p2.x), max(max(p.p0.y, p.p1.y), p.p2.y));
        for (var j = lo.y; j <= hi.y; j++) {
            for (var i = lo.x; i <= hi.x; i++) {
                let slot = atomicAdd(&count[j * u32(gr.g) + i], 1u);
                entries[m * params.cap + slot] = t;
            }
        }
    }
}

// Does the ray from o (projected: x, y, depth) along direction m hit triangle t?
fn hits(t: u32, f: DirFrame, o: vec3<f32>) -> bool {
    let p = project(t, f);
    if !p.kept {
        return false;
    }
    let lo = min(min(p.p0.xy, p.p1.xy), p.p2.xy);
    let hi = max(max(p.p0.xy, p.p1.xy), p.p2.xy);
    let top = max(max(p.p0.z, p.p1.z), p.p2.z);
    if o.z > top || o.x < lo.x || o.x > hi.x || o.y < lo.y || o.y > hi.y {
        return false;
    }
    let ax = p.p0.x - o.x;
    let ay = p.p0.y - o.y;
    let bx = p.p1.x - o.x;
    let by = p.p1.y - o.y;
    let cx = p.p2.x - o.x;
    let cy = p.p2.y - o.y;
    let w0 = bx * cy - by * cx;
    let w1 = cx * ay - cy * ax;
    let w2 = ax * by - ay * bx;
    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
        return false;
    }
    return w0 * (p.p0.z - o.z) + w1 * (p.p1.z - o.z) + w2 * (p.p2.z - o.z) >= 0.0;
}

fn escapes(m: u32, origin: vec3<f32>) -> bool {
    // The direction's frame is read once here, not once per triangle tested.
    let fr = frame_of(m);
    let o = vec3<f32>(dot3(origin, fr.a), dot3(origin, fr.b), dot3(origin, fr.d));
    let row = m * (CELLS + 1u);
    if start[row + CELLS] == OVERFLOW {
        for (var t = 0u; t < params.tris; t++) {
            if hits(t, fr, o) {
                return false;
            }
        }
        return true;
    }
    let gr = grid_of(m);
    let c = cell_of(gr, o.x, o.y);
    let cell = c.y * u32(gr.g) + c.x;
    for (var e = start[row + cell]; e < start[row + cell + 1u]; e++) {
        if hits(entries[m * params.cap + e], fr, o) {
            return false;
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
        if dot3(nrm, dirs[3u * m + 2u].xyz) <= 0.0 || escapes(m, o) {
            bits |= 1u << b;
        }
    }
    vis[g] = bits;
}
