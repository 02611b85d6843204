// The teacher's per-light inputs (Eq. 3-4); the GPU mirror of `nn::inputs::light_input`:
// per light and teacher texel, the light and view directions in the texel's frame and the
// shadow transmittance along the light (a march of the opacity volumes from just off the
// surface), plus the light's irradiance there. Appended to march.wgsl (its `march_ray`,
// with the camera uniform carrying only the march step and the voxel layout). One
// invocation per (light, texel); out[l · 10n + c · n + j]: c 0-2 light dir, 3-5 view dir,
// 6 transmittance, 7-9 irradiance.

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
    pad: u32,
}

// Keep in sync with `GpuTexelFrame` in teacher.rs.
struct TexelFrame {
    // xyz; w: 1 where the texel is on the surface.
    pos: vec4<f32>,
    nrm: vec4<f32>,
    // Columns of world → local.
    c0: vec4<f32>,
    c1: vec4<f32>,
    c2: vec4<f32>,
}

// Keep in sync with `GpuLight` in teacher.rs: w of `a` 0 directional (a: direction,
// b: irradiance), 1 point (a: position, b: intensity).
struct Light {
    a: vec4<f32>,
    b: vec4<f32>,
}

@group(0) @binding(8) var<uniform> shadow_params: ShadowParams;
@group(0) @binding(9) var<storage, read> texel_frames: array<TexelFrame>;
@group(0) @binding(10) var<storage, read> light_list: array<Light>;
@group(0) @binding(11) var<storage, read_write> light_planes: array<f32>;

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
    let base = l * 10u * sp.low + j;
    if f.pos.w == 0.0 {
        for (var c = 0u; c < 10u; c++) {
            light_planes[base + c * sp.low] = 0.0;
        }
        return;
    }
    let p = f.pos.xyz;
    let light = light_list[l];
    var ldir = light.a.xyz;
    var e = light.b.xyz;
    if light.a.w != 0.0 {
        let d = light.a.xyz - p;
        let r2 = max(dot(d, d), 1e-8);
        ldir = d / sqrt(r2);
        e = light.b.xyz / r2;
    }
    let o = p + (f.nrm.xyz * 0.5 + ldir * sp.offset_voxels) * sp.voxel;
    let m = march_ray(o, ldir);
    let trans = 1.0 - m.rgba.w;
    let ev = sp.eye.xyz - p;
    let l2 = dot(ev, ev);
    var vdir = vec3<f32>(0.0);
    let rl = 1.0 / sqrt(l2);
    if l2 > 0.0 && rl < 3.0e38 {
        vdir = ev * rl;
    }
    let lv = local(f, ldir);
    let vv = local(f, vdir);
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
}
