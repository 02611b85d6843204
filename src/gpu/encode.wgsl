// Tone mapping: premultiplied linear RGBA → straight-alpha sRGB RGBA8 (exposure, then the
// ACES fit or a clamp, then the sRGB curve); the GPU mirror of `encode::tonemap_rgba8`. One
// invocation per pixel, writing one u32 (r in the low byte).

// Keep in sync with `ToneParams` in encode.rs.
struct Params {
    pixels: u32,
    filmic: u32,
    // 2^exposure.
    scale: f32,
    pad0: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> rgba: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> out: array<u32>;

fn aces(x: f32) -> f32 {
    // As `encode::aces`: saturate past 1e3, where the x² terms would overflow to inf / inf.
    if x >= 1e3 {
        return 1.0;
    }
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

fn linear_to_srgb(v: f32) -> f32 {
    let c = clamp(v, 0.0, 1.0);
    if c <= 0.0031308 {
        return c * 12.92;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) nw: vec3<u32>) {
    let i = id.x + id.y * nw.x * 64u;
    if i >= params.pixels {
        return;
    }
    let p = rgba[i];
    var a = clamp(p.w, 0.0, 1.0);
    if is_nan(p.w) {
        // A NaN alpha ends as 0 on the CPU too (f32::clamp keeps NaN, `as u8` makes it 0).
        a = 0.0;
    }
    var word = u32(a * 255.0 + 0.5) << 24u;
    for (var c = 0u; c < 3u; c++) {
        var lin = 0.0;
        if a > 1e-6 {
            lin = p[c] / a;
            // f32::max(NaN, 0) is 0 on the CPU.
            if is_nan(lin) {
                lin = 0.0;
            }
            lin = max(lin, 0.0) * params.scale;
        }
        var v = clamp(lin, 0.0, 1.0);
        if params.filmic != 0u {
            v = aces(lin);
        }
        // Only NaN is left here (as on the CPU): +inf saturated above, in either curve.
        if is_nan(v) {
            v = 0.0;
        }
        word |= u32(linear_to_srgb(v) * 255.0 + 0.5) << (8u * c);
    }
    out[i] = word;
}
