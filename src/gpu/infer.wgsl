// The student decoder; the GPU mirror of `nn::infer::FastStudent`: the same program of
// convolutions (k×k, stride 1 or 2, padding k/2, leaky ReLU), bilinear ×2 upsampling and
// concatenation by channel offset, over channels-last activations with a one-pixel zero
// border, all in one buffer. Sums run in the CPU's order (bias, then ky, kx, cin).
// Entry points: `input` (student planes × 1/energy, neural texture, joint planes),
// `conv`, `upsample`, `pool` (the teacher's joint features at its bottleneck), `output`
// (max(out + physics base, 0) · energy into the texel colour).

// Keep in sync with `InferOp` in infer.rs.
struct Op {
    // conv: k, stride, cin, cout; upsample: -, -, channels, -.
    k: u32,
    stride: u32,
    cin: u32,
    cout: u32,
    // Source activation: first float, interior size (square), channels, channel offset.
    in_base: u32,
    in_w: u32,
    in_c: u32,
    in_off: u32,
    out_base: u32,
    out_w: u32,
    out_c: u32,
    out_off: u32,
    w_off: u32,
    b_off: u32,
    leaky: u32,
    // Invocations of this op per slot (conv: CONV_BLOCK channels of a pixel each, in
    // groups of 64 pixels; the others: out pixels × channels).
    items: u32,
}

// Keep in sync with `InferFrame` in infer.rs.
struct Frame {
    res: u32,
    in_ch: u32,
    tex_ch: u32,
    physics_base: u32,
    x_scale: f32,
    energy: f32,
    // First float of the input, joint and output activations.
    input_base: u32,
    joint_base: u32,
    output_base: u32,
    input_c: u32,
    // Slots decoded by each dispatch (a batch of hands, each with its own activations,
    // planes and colour at these strides, in floats / texels).
    slots: u32,
    acts_stride: u32,
    planes_stride: u32,
    colour_stride: u32,
    // First float in `tex` of the hands' E(μ, r) tables (ALBEDO_RES² floats per hand).
    lut_base: u32,
    pad1: u32,
}

// Keep in sync with `InferSlot` in infer.rs: one hand of a batch.
struct Slot {
    x_scale: f32,
    energy: f32,
    // Which hand's materials and skin influences (texel offset hand · res²).
    hand: u32,
    pad: u32,
    // Its pose's per-joint features, 26 × 9.
    joint: array<f32, 236>,
}

// Keep in sync with `TexelMaterial` in physics_colour.rs (albedo.w: roughness; spec_weight.w:
// 1 where the blend is scaled by E(n·v, r)).
struct Material {
    albedo: vec4<f32>,
    spec_weight: vec4<f32>,
}

struct Influence {
    joint: vec4<u32>,
    weight: vec4<f32>,
    // The texel whose planes the network reads here (TexelGeom::input).
    input: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> op: Op;
@group(0) @binding(1) var<uniform> frame: Frame;
@group(0) @binding(2) var<storage, read> weights: array<f32>;
@group(0) @binding(3) var<storage, read_write> acts: array<f32>;
// input: the UV feature planes; output: the texel colour.
@group(0) @binding(4) var<storage, read> planes: array<f32>;
@group(0) @binding(5) var<storage, read_write> colour: array<vec4<f32>>;
// Neural texture [texel][tex_ch], then per-texel materials and skin influences, then the
// frame's per-joint features (26 × 9), all in `aux` at the offsets below.
@group(0) @binding(6) var<storage, read> tex: array<f32>;
@group(0) @binding(7) var<storage, read> texel: array<Material>;
@group(1) @binding(0) var<storage, read> influences: array<Influence>;
@group(1) @binding(1) var<storage, read> slots: array<Slot>;

const SLOPE: f32 = 0.2;

fn item(id: vec3<u32>, nw: vec3<u32>) -> u32 {
    return id.x + id.y * nw.x * 64u;
}

fn at(base: u32, w: u32, c: u32, y: u32, x: u32) -> u32 {
    return base + ((y + 1u) * (w + 2u) + x + 1u) * c;
}

// The slot of work item g of an op with `per` items per slot, and the item within it.
fn split(g: u32, per: u32) -> vec2<u32> {
    return vec2<u32>(g / per, g % per);
}

// Keep in sync with `features::VIEW_COS`.
const VIEW_COS: u32 = 12u;

@compute @workgroup_size(64)
fn input(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let r = frame.res;
    let n = r * r;
    let st = split(item(id, nw), n);
    let t = st.y;
    if st.x >= frame.slots {
        return;
    }
    let sd = &slots[st.x];
    let ab = st.x * frame.acts_stride;
    let pb = st.x * frame.planes_stride + op.in_base;
    let y = t / r;
    let x = t % r;
    let a = at(ab + frame.input_base, r, frame.input_c, y, x);
    let xs = (*sd).x_scale;
    let inf = influences[(*sd).hand * n + t];
    for (var c = 0u; c < frame.in_ch; c++) {
        // The view-cosine plane (features::VIEW_COS) is geometry, not light: unscaled.
        var k = xs;
        if c == VIEW_COS {
            k = 1.0;
        }
        acts[a + c] = planes[pb + c * n + inf.input] * k;
    }
    for (var c = 0u; c < frame.tex_ch; c++) {
        acts[a + frame.in_ch + c] = tex[t * frame.tex_ch + c];
    }
    let j = at(ab + frame.joint_base, r, 9u, y, x);
    for (var c = 0u; c < 9u; c++) {
        var v = 0.0;
        for (var k = 0u; k < 4u; k++) {
            let w = inf.weight[k];
            if w > 0.0 {
                v += w * (*sd).joint[inf.joint[k] * 9u + c];
            }
        }
        acts[j + c] = v;
    }
}

// Output channels of one `conv` invocation; keep in sync with `CONV_BLOCK` in infer.rs.
const CONV_BLOCK: u32 = 8u;

// One workgroup: 64 output pixels × one block of CONV_BLOCK output channels of one slot
// (`op.items` = blocks × pixel groups × 64 invocations per slot, slot-major, then block,
// then pixel group). Every weight a step reads is the same for the whole group, and each
// activation read feeds eight sums; each sum still runs bias, then ky, kx, cin.
@compute @workgroup_size(64)
fn conv(
    @builtin(local_invocation_index) li: u32,
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nw: vec3<u32>,
) {
    let npx = op.out_w * op.out_w;
    let groups = (npx + 63u) / 64u;
    let per = op.items / 64u;
    let w = wid.x + wid.y * nw.x;
    let slot = w / per;
    let r = w % per;
    let px = (r % groups) * 64u + li;
    if slot >= frame.slots || px >= npx {
        return;
    }
    let o0 = (r / groups) * CONV_BLOCK;
    let ab = slot * frame.acts_stride;
    let y = px / op.out_w;
    let x = px % op.out_w;
    // A 1×1 kernel reads the interior pixel; a 3×3 starts one up and left of it.
    var shift = 0u;
    if op.k == 1u {
        shift = 1u;
    }
    let iw2 = op.in_w + 2u;
    // Channels of the block past cout (the head's last five) repeat its last channel and are
    // not written.
    let last = op.cout - 1u;
    let c0 = vec4<u32>(min(o0, last), min(o0 + 1u, last), min(o0 + 2u, last), min(o0 + 3u, last));
    let c1 = vec4<u32>(min(o0 + 4u, last), min(o0 + 5u, last), min(o0 + 6u, last), min(o0 + 7u, last));
    var acc0 = vec4<f32>(weights[op.b_off + c0.x], weights[op.b_off + c0.y], weights[op.b_off + c0.z], weights[op.b_off + c0.w]);
    var acc1 = vec4<f32>(weights[op.b_off + c1.x], weights[op.b_off + c1.y], weights[op.b_off + c1.z], weights[op.b_off + c1.w]);
    for (var ky = 0u; ky < op.k; ky++) {
        for (var kx = 0u; kx < op.k; kx++) {
            let base = ab + op.in_base + ((y * op.stride + ky + shift) * iw2 + x * op.stride + kx + shift) * op.in_c + op.in_off;
            var wk = op.w_off + (ky * op.k + kx) * op.cin * op.cout;
            for (var ci = 0u; ci < op.cin; ci++) {
                let a = acts[base + ci];
                acc0 += a * vec4<f32>(weights[wk + c0.x], weights[wk + c0.y], weights[wk + c0.z], weights[wk + c0.w]);
                acc1 += a * vec4<f32>(weights[wk + c1.x], weights[wk + c1.y], weights[wk + c1.z], weights[wk + c1.w]);
                wk += op.cout;
            }
        }
    }
    if op.leaky != 0u {
        acc0 = select(acc0, acc0 * SLOPE, acc0 < vec4<f32>(0.0));
        acc1 = select(acc1, acc1 * SLOPE, acc1 < vec4<f32>(0.0));
    }
    let out = at(ab + op.out_base, op.out_w, op.out_c, y, x) + op.out_off + o0;
    let n = min(op.cout - o0, CONV_BLOCK);
    for (var j = 0u; j < n; j++) {
        if j < 4u {
            acts[out + j] = acc0[j];
        } else {
            acts[out + j] = acc1[j - 4u];
        }
    }
}

fn src_index(o: u32, n: u32) -> vec2<f32> {
    let s = max((f32(o) + 0.5) * 0.5 - 0.5, 0.0);
    let i0 = min(u32(s), n - 1u);
    return vec2<f32>(f32(i0), s - f32(i0));
}

@compute @workgroup_size(64)
fn upsample(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let st = split(item(id, nw), op.items);
    let g = st.y;
    if st.x >= frame.slots {
        return;
    }
    let ab = st.x * frame.acts_stride;
    let c = op.cin;
    let ch = g % c;
    let px = g / c;
    let y = px / op.out_w;
    let x = px % op.out_w;
    let n = op.in_w;
    let sy = src_index(y, n);
    let sx = src_index(x, n);
    let y0 = u32(sy.x);
    let x0 = u32(sx.x);
    let y1 = min(y0 + 1u, n - 1u);
    let x1 = min(x0 + 1u, n - 1u);
    let fy = sy.y;
    let fx = sx.y;
    let a = acts[at(ab + op.in_base, n, op.in_c, y0, x0) + op.in_off + ch];
    let b = acts[at(ab + op.in_base, n, op.in_c, y0, x1) + op.in_off + ch];
    let cc = acts[at(ab + op.in_base, n, op.in_c, y1, x0) + op.in_off + ch];
    let d = acts[at(ab + op.in_base, n, op.in_c, y1, x1) + op.in_off + ch];
    let top = a * (1.0 - fx) + b * fx;
    let bot = cc * (1.0 - fx) + d * fx;
    acts[at(ab + op.out_base, op.out_w, op.out_c, y, x) + op.out_off + ch] = top * (1.0 - fy) + bot * fy;
}

@compute @workgroup_size(64)
fn pool(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let st = split(item(id, nw), op.items);
    let g = st.y;
    if st.x >= frame.slots {
        return;
    }
    let ab = st.x * frame.acts_stride;
    let ch = g % op.cin;
    let px = g / op.cin;
    let y = px / op.out_w;
    let x = px % op.out_w;
    var acc = 0.0;
    for (var ky = 0u; ky < op.k; ky++) {
        for (var kx = 0u; kx < op.k; kx++) {
            acc += acts[at(ab + op.in_base, op.in_w, op.in_c, y * op.k + ky, x * op.k + kx) + op.in_off + ch];
        }
    }
    acts[at(ab + op.out_base, op.out_w, op.out_c, y, x) + op.out_off + ch] = acc * (1.0 / f32(op.k * op.k));
}

// The teacher (Eq. 2): low[t] (+)= max(out[t], 0) · E_l[t], the light's irradiance planes
// at `op.in_base` of `planes`, the sum at `op.out_base` of `acts` (rgb per texel, no
// border); `op.k` = 1 on a frame's first light (assign), 0 after (add). With a physics
// base b (the three planes after the irradiance), the net's output is a correction and the
// sum takes (max(out + b, 0) − b) · E_l: the base itself is added at the tier's texels.
@compute @workgroup_size(64)
fn accumulate(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let t = item(id, nw);
    let r = frame.res;
    let n = r * r;
    if t >= n {
        return;
    }
    let o = at(frame.output_base, r, 3u, t / r, t % r);
    for (var c = 0u; c < 3u; c++) {
        var b = 0.0;
        if frame.physics_base != 0u {
            b = planes[op.in_base + (3u + c) * n + t];
        }
        let v = (max(acts[o + c] + b, 0.0) - b) * planes[op.in_base + c * n + t];
        let dst = op.out_base + 3u * t + c;
        if op.k == 1u {
            acts[dst] = v;
        } else {
            acts[dst] = acts[dst] + v;
        }
    }
}

// Bilinear ×stride upsampling of the teacher's r×r sum to the tier's texels
// (`nn::inputs::upsample`): `op.in_w` = r, `op.out_w` = full side, `op.stride`.
@compute @workgroup_size(64)
fn upsample_full(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = item(id, nw);
    if i >= op.items {
        return;
    }
    let r = op.in_w;
    let res = op.out_w;
    let st = f32(op.stride);
    let ux = f32(i % res) / st;
    let uy = f32(i / res) / st;
    let x0 = min(u32(floor(ux)), r - 1u);
    let y0 = min(u32(floor(uy)), r - 1u);
    let x1 = min(x0 + 1u, r - 1u);
    let y1 = min(y0 + 1u, r - 1u);
    let fx = ux - f32(x0);
    let fy = uy - f32(y0);
    var taps = array<u32, 4>(y0 * r + x0, y0 * r + x1, y1 * r + x0, y1 * r + x1);
    var ws = array<f32, 4>((1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy);
    var acc = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let b = op.in_base + 3u * taps[k];
        acc += ws[k] * vec3<f32>(acts[b], acts[b + 1u], acts[b + 2u]);
    }
    colour[i] = vec4<f32>(acc, 0.0);
}

const FRAC_1_PI: f32 = 0.31830987;
// Keep in sync with `subject::material::ALBEDO_RES`.
const ALBEDO_RES: u32 = 32u;

// SpecularAlbedo::at of hand `hand`'s table: bilinear in (μ, r), both clamped to [0, 1].
fn specular_albedo(hand: u32, mu: f32, r: f32) -> f32 {
    let m = f32(ALBEDO_RES - 1u);
    let x = clamp(mu, 0.0, 1.0) * m;
    let y = clamp(r, 0.0, 1.0) * m;
    let x0 = min(u32(x), ALBEDO_RES - 2u);
    let y0 = min(u32(y), ALBEDO_RES - 2u);
    let fx = x - f32(x0);
    let fy = y - f32(y0);
    let i = frame.lut_base + hand * ALBEDO_RES * ALBEDO_RES + y0 * ALBEDO_RES + x0;
    let top = tex[i] + (tex[i + 1u] - tex[i]) * fx;
    let bot = tex[i + ALBEDO_RES] + (tex[i + ALBEDO_RES + 1u] - tex[i + ALBEDO_RES]) * fx;
    return top + (bot - top) * fy;
}

@compute @workgroup_size(64)
fn output(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let r = frame.res;
    let n = r * r;
    let st = split(item(id, nw), n);
    let t = st.y;
    if st.x >= frame.slots {
        return;
    }
    let sd = &slots[st.x];
    let pb = st.x * frame.planes_stride;
    let o = at(st.x * frame.acts_stride + frame.output_base, r, 3u, t / r, t % r);
    var base = vec3<f32>(0.0);
    if frame.physics_base != 0u {
        let m = texel[(*sd).hand * n + t];
        // Nets reading the view-cosine plane add to the tier's base (× E(n·v, r)); 12-plane
        // nets to the previous one (F0 in the blend); diffuse-only nets to the diffuse term.
        var scale = 1.0;
        if frame.in_ch > VIEW_COS && m.spec_weight.w != 0.0 {
            scale = specular_albedo((*sd).hand, planes[pb + VIEW_COS * n + t], m.albedo.w);
        }
        for (var ch = 0u; ch < 3u; ch++) {
            let d = planes[pb + ch * n + t];
            var s = 0.0;
            if frame.in_ch >= 12u {
                s = m.spec_weight.x * planes[pb + (3u + ch) * n + t] + m.spec_weight.y * planes[pb + (6u + ch) * n + t]
                    + m.spec_weight.z * planes[pb + (9u + ch) * n + t];
            }
            base[ch] = (m.albedo[ch] * d * FRAC_1_PI + scale * s) * (*sd).x_scale;
        }
    }
    var c = vec3<f32>(0.0);
    for (var ch = 0u; ch < 3u; ch++) {
        c[ch] = max(acts[o + ch] + base[ch], 0.0) * (*sd).energy;
    }
    colour[st.x * frame.colour_stride + t] = vec4<f32>(c, 0.0);
}
