// The teacher's per-light inputs (Eq. 3-4); the GPU mirror of `nn::inputs::light_input`:
// per light and teacher texel, the light and view directions in the texel's frame and the
// shadow transmittance along the light (a march of the opacity volumes from just off the
// surface), plus the light's irradiance there. Appended to march.wgsl (its `march_ray`,
// with the camera uniform carrying only the march step and the voxel layout). One
// invocation per (light, texel); out[l · 13n + c · n + j]: c 0-2 light dir, 3-5 view dir,
// 6 transmittance, 7-9 irradiance, 10-12 the physics base per unit irradiance (the skin
// BRDF's direct reflection times the transmittance: what a teacher with a physics base adds
// its correction to).
//
// `physics_full` and `combine` are that base at the tier's texels
// (`nn::inputs::light_physics`): Σ_l base_l · E_l, with the transmittance interpolated from
// the teacher's grid, added to the upsampled correction and clamped at 0.

// Keep in sync with `ShadowParams` in teacher.rs.
struct ShadowParams {
    eye: vec4<f32>,
    // Teacher texels (r²), its side, the stride to the tier's texels and the tier's side.
    low: u32,
    r: u32,
    stride: u32,
    full: u32,
    lights: u32,
    voxel: f32,
    offset_voxels: f32,
    // 1 on a frame's first chunk of lights (`physics_full` assigns its sum, then adds).
    first: u32,
}

// Keep in sync with `GpuTexelFrame` in teacher.rs.
struct TexelFrame {
    // xyz; w: 1 where the texel is on the surface.
    pos: vec4<f32>,
    // xyz; w: the material's F0.
    nrm: vec4<f32>,
    // Columns of world → local.
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
    // Albedo (linear rgb) and GGX roughness.
    mat: vec4<f32>,
}

// Keep in sync with `GpuLight` in teacher.rs: w of `a` 0 directional (a: direction,
// b: irradiance; w of `b` 1 where the light has cell parts in `light_parts`), 1 point
// (a: position, b: intensity).
struct Light {
    a: vec4<f32>,
    b: vec4<f32>,
}

@group(0) @binding(8) var<uniform> shadow_params: ShadowParams;
@group(0) @binding(9) var<storage, read> texel_frames: array<TexelFrame>;
// A chunk of lights (`CHUNK` in teacher.rs); a uniform, so that `physics_full` stays within
// 8 storage buffers.
@group(0) @binding(10) var<uniform> light_list: array<Light, 32>;
@group(0) @binding(11) var<storage, read_write> light_planes: array<f32>;
@group(0) @binding(12) var<storage, read_write> phys: array<vec4<f32>>;
@group(0) @binding(13) var<storage, read_write> tex_colour: array<vec4<f32>>;
// The chunk's cell parts (`gpu_parts` in teacher.rs): per light l and part k, its direction
// at 2 (l · PARTS + k) and its irradiance at 2 (l · PARTS + k) + 1.
@group(0) @binding(14) var<uniform> light_parts: array<vec4<f32>, 1024>;

const PLANES: u32 = 13u;
// `envmap::grid::PARTS`.
const PARTS: u32 = 16u;
const INV_PI: f32 = 0.31830987;
// `subject::material::SPECULAR_CAP`.
const SPECULAR_CAP: f32 = 8.0;

fn schlick(f0: f32, c: f32) -> f32 {
    let m = 1.0 - clamp(c, 0.0, 1.0);
    return f0 + (1.0 - f0) * (m * m * m * m * m);
}

// `subject::material::reflect_cos`: diffuse (1 − F) · albedo / π plus GGX capped at
// SPECULAR_CAP / π, times cos θ, per unit irradiance from `wi`.
fn reflect_cos(n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>, albedo: vec3<f32>, rough: f32, f0: f32) -> vec3<f32> {
    let nl = dot(n, wi);
    if nl <= 0.0 {
        return vec3<f32>(0.0);
    }
    let fd = (1.0 - schlick(f0, nl)) * INV_PI;
    var fs = 0.0;
    let hs = wo + wi;
    let hl = dot(hs, hs);
    let nv = dot(n, wo);
    if hl > 0.0 && nv > 0.0 {
        let h = hs / sqrt(hl);
        let nh = dot(n, h);
        if nh > 0.0 {
            let a = max(rough * rough, 1e-3);
            let a2 = a * a;
            let dd = nh * nh * (a2 - 1.0) + 1.0;
            let d = a2 / (3.14159265 * dd * dd);
            let k = a * 0.5;
            let g = (nl / (nl * (1.0 - k) + k)) * (nv / (nv * (1.0 - k) + k));
            fs = d * g * schlick(f0, dot(wo, h)) / (4.0 * nl * nv);
            fs = min(fs, SPECULAR_CAP * INV_PI / max(nl, 1e-6));
        }
    }
    return (albedo * fd + vec3<f32>(fs)) * nl;
}

// `nn::inputs::Light::reflect`: `reflect_cos` for light l of the chunk at p, per unit of its
// irradiance; a light with cell parts sums them, Σ_k reflect_cos(d_k) E_k / E per channel.
fn reflect_light(l: u32, p: vec3<f32>, n: vec3<f32>, wo: vec3<f32>, albedo: vec3<f32>, rough: f32, f0: f32) -> vec3<f32> {
    let light = light_list[l];
    if light.b.w == 0.0 {
        let le = light_at(light, p);
        return reflect_cos(n, wo, le[0], albedo, rough, f0);
    }
    var acc = vec3<f32>(0.0);
    for (var k = 0u; k < PARTS; k++) {
        let at = 2u * (l * PARTS + k);
        acc += reflect_cos(n, wo, light_parts[at].xyz, albedo, rough, f0) * light_parts[at + 1u].xyz;
    }
    let e = light.b.xyz;
    return select(vec3<f32>(0.0), acc / max(e, vec3<f32>(1e-30)), e > vec3<f32>(0.0));
}

// Direction toward a light from p and its irradiance there (facing it, unshadowed).
fn light_at(light: Light, p: vec3<f32>) -> array<vec3<f32>, 2> {
    if light.a.w != 0.0 {
        let d = light.a.xyz - p;
        let r2 = max(dot(d, d), 1e-8);
        return array<vec3<f32>, 2>(d / sqrt(r2), light.b.xyz / r2);
    }
    return array<vec3<f32>, 2>(light.a.xyz, light.b.xyz);
}

fn view_dir(p: vec3<f32>) -> vec3<f32> {
    let ev = shadow_params.eye.xyz - p;
    let l2 = dot(ev, ev);
    let rl = 1.0 / sqrt(l2);
    if l2 > 0.0 && rl < 3.0e38 {
        return ev * rl;
    }
    return vec3<f32>(0.0);
}

fn local(f: TexelFrame, v: vec3<f32>) -> vec3<f32> {
    return f.c0.xyz * v.x + f.c1.xyz * v.y + f.c2.xyz * v.z;
}

@compute @workgroup_size(64)
fn shadow(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let sp = shadow_params;
    let g = id.x + id.y * nw.x * 64u;
    if g >= sp.lights * sp.low {
        return;
    }
    let l = g / sp.low;
    let j = g % sp.low;
    let i = (j / sp.r) * sp.stride * sp.full + (j % sp.r) * sp.stride;
    let f = texel_frames[i];
    let base = l * PLANES * sp.low + j;
    if f.pos.w == 0.0 {
        for (var c = 0u; c < PLANES; c++) {
            light_planes[base + c * sp.low] = 0.0;
        }
        return;
    }
    let p = f.pos.xyz;
    let le = light_at(light_list[l], p);
    let ldir = le[0];
    let e = le[1];
    let o = p + (f.nrm.xyz * 0.5 + ldir * sp.offset_voxels) * sp.voxel;
    let m = march_ray(o, ldir);
    let trans = 1.0 - m.rgba.w;
    let vdir = view_dir(p);
    let lv = local(f, ldir);
    let vv = local(f, vdir);
    let b = reflect_light(l, p, f.nrm.xyz, vdir, f.mat.xyz, f.mat.w, f.nrm.w) * trans;
    light_planes[base] = lv.x;
    light_planes[base + sp.low] = lv.y;
    light_planes[base + 2u * sp.low] = lv.z;
    light_planes[base + 3u * sp.low] = vv.x;
    light_planes[base + 4u * sp.low] = vv.y;
    light_planes[base + 5u * sp.low] = vv.z;
    light_planes[base + 6u * sp.low] = trans;
    light_planes[base + 7u * sp.low] = e.x;
    light_planes[base + 8u * sp.low] = e.y;
    light_planes[base + 9u * sp.low] = e.z;
    light_planes[base + 10u * sp.low] = b.x;
    light_planes[base + 11u * sp.low] = b.y;
    light_planes[base + 12u * sp.low] = b.z;
}

// One invocation per texel of the tier: Σ over this chunk's lights of the physics base
// times the irradiance into `phys` (assigned on the first chunk, added after).
@compute @workgroup_size(64)
fn physics_full(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let sp = shadow_params;
    let i = id.x + id.y * nw.x * 64u;
    let res = sp.full;
    if i >= res * res {
        return;
    }
    let f = texel_frames[i];
    var acc = vec3<f32>(0.0);
    if f.pos.w != 0.0 {
        let p = f.pos.xyz;
        let vdir = view_dir(p);
        // The bilinear taps of `nn::inputs::upsample_taps`.
        let r = sp.r;
        let st = f32(sp.stride);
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
        for (var k = 0u; k < 4u; k++) {
            let j = taps[k];
            let jf = (j / r) * sp.stride * res + (j % r) * sp.stride;
            if texel_frames[jf].pos.w == 0.0 {
                ws[k] = 0.0;
            }
        }
        let wsum = ws[0] + ws[1] + ws[2] + ws[3];
        for (var l = 0u; l < sp.lights; l++) {
            let le = light_at(light_list[l], p);
            let fr = reflect_light(l, p, f.nrm.xyz, vdir, f.mat.xyz, f.mat.w, f.nrm.w);
            if all(fr == vec3<f32>(0.0)) {
                continue;
            }
            var t = 0.0;
            if wsum > 1e-6 {
                for (var k = 0u; k < 4u; k++) {
                    if ws[k] > 0.0 {
                        t += ws[k] * light_planes[l * PLANES * sp.low + 6u * sp.low + taps[k]];
                    }
                }
                t = t / wsum;
            } else {
                let o = p + (f.nrm.xyz * 0.5 + le[0] * sp.offset_voxels) * sp.voxel;
                t = 1.0 - march_ray(o, le[0]).rgba.w;
            }
            acc += fr * t * le[1];
        }
    }
    if sp.first != 0u {
        phys[i] = vec4<f32>(acc, 0.0);
    } else {
        phys[i] = phys[i] + vec4<f32>(acc, 0.0);
    }
}

// After the last chunk's upsampling: colour = max(upsampled correction + physics, 0).
@compute @workgroup_size(64)
fn combine(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = id.x + id.y * nw.x * 64u;
    if i >= shadow_params.full * shadow_params.full {
        return;
    }
    let c = tex_colour[i];
    tex_colour[i] = vec4<f32>(max(c.xyz + phys[i].xyz, vec3<f32>(0.0)), c.w);
}
