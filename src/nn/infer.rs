//! The student decoder for inference, in plain Rust: the same architecture and weights as
//! the burn [`Net`], run as direct convolutions on channels-last (NHWC) activations with a
//! one-pixel zero border, so a 3×3 tap never branches on the image edge. Concatenations cost
//! nothing: each layer writes its output straight into the channel range of the buffer the
//! next layers read (the encoder's skip sits beside the upsampled decoder input). Buffers are
//! allocated once per scratch set and reused frame to frame.
//!
//! The kernels keep a tile of output pixels × output channels in registers and stream the
//! weights ([ky][kx][cin][cout], cout contiguous) once per tile. Layers of 16, 32, 48 or 64
//! output channels run explicit fused multiply-add kernels (AVX-512: 8 or 4 pixels × 1-4
//! zmm of channels; AVX2: 4 to 1 pixels × 2-8 ymm), each input value broadcast once per
//! tile; the rest (the 3-channel head, other widths, CPUs without FMA) run scalar tiles that
//! LLVM vectorises, compiled for AVX-512, AVX2 and baseline x86-64 and picked at run time.
//! The AVX-512 and AVX2 FMA kernels sum in the same order, so they give the same bits; the
//! baseline (no FMA) rounds differently, within the tolerance `tests/nn.rs` holds to burn.
//! `kernels_match_a_direct_convolution` runs every kernel this CPU has against an f64
//! reference. burn stays the training path and the reference this is tested against.

use super::inputs::{joint_input, JOINT_IN};
use super::net::to_vec;
use super::net::{Net, NetKind, NetSpec, SLOPE};
use burn::nn::conv::Conv2d;
use rayon::prelude::*;
use std::sync::Mutex;

/// One convolution: `k`×`k` (1 or 3, padding k/2), stride 1 or 2.
#[derive(Clone, Debug)]
pub struct Conv {
    pub cin: usize,
    pub cout: usize,
    pub k: usize,
    pub stride: usize,
    /// [ky][kx][cin][cout].
    pub(crate) w: Vec<f32>,
    pub(crate) b: Vec<f32>,
}

impl Conv {
    fn from_burn(c: &Conv2d) -> Conv {
        let [cout, cin, k, k2] = c.weight.val().dims();
        assert_eq!(k, k2, "square kernels");
        let src = to_vec(c.weight.val());
        let mut w = vec![0.0; src.len()];
        for o in 0..cout {
            for i in 0..cin {
                for ky in 0..k {
                    for kx in 0..k {
                        w[((ky * k + kx) * cin + i) * cout + o] = src[((o * cin + i) * k + ky) * k + kx];
                    }
                }
            }
        }
        let b = c.bias.as_ref().map_or_else(|| vec![0.0; cout], |b| to_vec(b.val()));
        Conv { cin, cout, k, stride: c.stride[0], w, b }
    }

    fn flops(&self, out_hw: usize) -> f64 {
        2.0 * (out_hw * self.cin * self.cout * self.k * self.k) as f64
    }
}

/// A channels-last activation of `h`×`w` pixels and `c` channels with a zero border.
#[derive(Clone, Debug, Default)]
pub struct Act {
    pub h: usize,
    pub w: usize,
    pub c: usize,
    data: Vec<f32>,
}

impl Act {
    fn new(h: usize, w: usize, c: usize) -> Act {
        Act { h, w, c, data: vec![0.0; (h + 2) * (w + 2) * c] }
    }
    /// Index of channel 0 of interior pixel (y, x).
    #[inline]
    fn at(&self, y: usize, x: usize) -> usize {
        ((y + 1) * (self.w + 2) + x + 1) * self.c
    }
}

/// Where a layer reads or writes: channels `off..off + n` of an activation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    pub(crate) act: usize,
    pub(crate) off: usize,
}

/// Instruction sets the kernels are compiled for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Isa {
    Avx512,
    Avx2,
    Base,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma") {
            return Isa::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            return Isa::Avx2;
        }
    }
    Isa::Base
}

/// What one output row of a convolution needs.
struct RowJob<'a> {
    l: &'a Conv,
    inp: &'a Act,
    in_off: usize,
    ow: usize,
    oc: usize,
    out_off: usize,
    leaky: bool,
}

/// Run `l` from `inp` (channels `in_off..in_off + l.cin`) into `out` (channels
/// `out_off..out_off + l.cout`), with leaky ReLU when `leaky`. Rows run in parallel.
fn conv(l: &Conv, inp: &Act, in_off: usize, out: &mut Act, out_off: usize, leaky: bool) {
    conv_on(isa(), true, l, inp, in_off, out, out_off, leaky)
}

/// [`conv`] with the kernels of `isa` (which the CPU must have), the FMA ones when `fma`.
#[allow(clippy::too_many_arguments)]
fn conv_on(isa: Isa, fma: bool, l: &Conv, inp: &Act, in_off: usize, out: &mut Act, out_off: usize, leaky: bool) {
    assert!(in_off + l.cin <= inp.c && out_off + l.cout <= out.c, "conv channel ranges");
    assert_eq!((inp.h / l.stride, inp.w / l.stride), (out.h, out.w), "conv sizes");
    let job = RowJob { l, inp, in_off, ow: out.w, oc: out.c, out_off, leaky };
    let h = out.h;
    let kernel = fma_kernel(isa, l.cout).filter(|_| fma).unwrap_or_else(|| kernel(isa, l.cout));
    out.data.par_chunks_mut((out.w + 2) * out.c).enumerate().skip(1).take(h).for_each(|(yp, row)| {
        // SAFETY: `kernel` returned a copy compiled for features `isa` found on this CPU.
        unsafe { kernel(&job, yp - 1, row) }
    });
}

type Kernel = unsafe fn(&RowJob, usize, &mut [f32]);

/// One function per (instruction set, output channels, pixels per tile): each is a small
/// `#[target_feature]` wrapper that `conv_row` is inlined into, so every instance is really
/// compiled for its instruction set.
macro_rules! kernels {
    ($($co:literal, $p:literal => $k512:ident, $k2:ident, $kb:ident);* $(;)?) => {
        $(
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx2,fma")]
            unsafe fn $k512(j: &RowJob, y: usize, row: &mut [f32]) {
                conv_row::<$co, $p>(j, y, row)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            unsafe fn $k2(j: &RowJob, y: usize, row: &mut [f32]) {
                conv_row::<$co, $p>(j, y, row)
            }
            unsafe fn $kb(j: &RowJob, y: usize, row: &mut [f32]) {
                conv_row::<$co, $p>(j, y, row)
            }
        )*
        fn kernel(isa: Isa, cout: usize) -> Kernel {
            match cout {
                $(
                    $co => match isa {
                        #[cfg(target_arch = "x86_64")]
                        Isa::Avx512 => $k512,
                        #[cfg(target_arch = "x86_64")]
                        Isa::Avx2 => $k2,
                        _ => $kb,
                    },
                )*
                _ => generic_kernel,
            }
        }
    };
}

// Output channels, pixels per tile. Measured on this 2-core AVX-512 Xeon (lite student,
// AVX-512 copies): 16 × 2 and 32 × 1 ran at 62-69 GFLOP/s, while 16 × 4 or 8 and 32 × 2, 4
// or 8 fell to 10-15; 48 × 4 and 64 × 2 ran at 100-165.
kernels! {
    3, 4 => k3_512, k3_2, k3_b;
    8, 4 => k8_512, k8_2, k8_b;
    16, 2 => k16_512, k16_2, k16_b;
    32, 1 => k32_512, k32_2, k32_b;
    48, 4 => k48_512, k48_2, k48_b;
    64, 2 => k64_512, k64_2, k64_b;
}

/// SIMD lanes the fused multiply-add kernels are written over.
#[cfg(target_arch = "x86_64")]
trait Lanes {
    type V: Copy;
    const N: usize;
    unsafe fn zero() -> Self::V;
    unsafe fn load(p: *const f32) -> Self::V;
    unsafe fn splat(v: f32) -> Self::V;
    /// a·b + c, one rounding.
    unsafe fn fma(a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// x where x ≥ 0 or NaN, x·slope where x < 0 (as the scalar kernels).
    unsafe fn leaky(x: Self::V, slope: Self::V) -> Self::V;
    unsafe fn store(p: *mut f32, v: Self::V);
}

#[cfg(target_arch = "x86_64")]
struct Zmm;
#[cfg(target_arch = "x86_64")]
struct Ymm;

#[cfg(target_arch = "x86_64")]
impl Lanes for Zmm {
    type V = std::arch::x86_64::__m512;
    const N: usize = 16;
    #[inline(always)]
    unsafe fn zero() -> Self::V {
        std::arch::x86_64::_mm512_setzero_ps()
    }
    #[inline(always)]
    unsafe fn load(p: *const f32) -> Self::V {
        unsafe { std::arch::x86_64::_mm512_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn splat(v: f32) -> Self::V {
        std::arch::x86_64::_mm512_set1_ps(v)
    }
    #[inline(always)]
    unsafe fn fma(a: Self::V, b: Self::V, c: Self::V) -> Self::V {
        std::arch::x86_64::_mm512_fmadd_ps(a, b, c)
    }
    #[inline(always)]
    unsafe fn leaky(x: Self::V, slope: Self::V) -> Self::V {
        use std::arch::x86_64::*;
        let neg = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(x, _mm512_setzero_ps());
        _mm512_mask_mul_ps(x, neg, x, slope)
    }
    #[inline(always)]
    unsafe fn store(p: *mut f32, v: Self::V) {
        unsafe { std::arch::x86_64::_mm512_storeu_ps(p, v) }
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for Ymm {
    type V = std::arch::x86_64::__m256;
    const N: usize = 8;
    #[inline(always)]
    unsafe fn zero() -> Self::V {
        std::arch::x86_64::_mm256_setzero_ps()
    }
    #[inline(always)]
    unsafe fn load(p: *const f32) -> Self::V {
        unsafe { std::arch::x86_64::_mm256_loadu_ps(p) }
    }
    #[inline(always)]
    unsafe fn splat(v: f32) -> Self::V {
        std::arch::x86_64::_mm256_set1_ps(v)
    }
    #[inline(always)]
    unsafe fn fma(a: Self::V, b: Self::V, c: Self::V) -> Self::V {
        std::arch::x86_64::_mm256_fmadd_ps(a, b, c)
    }
    #[inline(always)]
    unsafe fn leaky(x: Self::V, slope: Self::V) -> Self::V {
        use std::arch::x86_64::*;
        let neg = _mm256_cmp_ps::<_CMP_LT_OQ>(x, _mm256_setzero_ps());
        _mm256_blendv_ps(x, _mm256_mul_ps(x, slope), neg)
    }
    #[inline(always)]
    unsafe fn store(p: *mut f32, v: Self::V) {
        unsafe { std::arch::x86_64::_mm256_storeu_ps(p, v) }
    }
}

/// One output row with fused multiply-adds: `V` vectors of output channels (cout = V·N) ×
/// `P` pixels held in registers, the input broadcast one channel at a time. Pixels past the
/// last whole tile go to the scalar kernel.
///
/// # Safety
/// The CPU must have the instructions of `L` (the caller is compiled for them).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn conv_row_fma<L: Lanes, const V: usize, const P: usize>(j: &RowJob, y: usize, row: &mut [f32]) {
    let (l, inp) = (j.l, j.inp);
    let (w, s, k, cin) = (j.ow, l.stride, l.k, l.cin);
    let co = V * L::N;
    assert!(l.cout == co && l.w.len() == k * k * cin * co && l.b.len() == co, "conv layer shape");
    assert!(j.out_off + co <= j.oc && row.len() >= (w + 2) * j.oc, "conv output row");
    let shift = if k == 1 { 1 } else { 0 };
    let (ic, iw2) = (inp.c, inp.w + 2);
    let tiles = w / P;
    if tiles > 0 {
        // The farthest element any tap of this row reads.
        let last = ((y * s + k - 1 + shift) * iw2 + (tiles * P - 1) * s + k - 1 + shift) * ic + j.in_off + cin;
        assert!(last <= inp.data.len(), "conv input row in bounds");
    }
    // SAFETY (whole block): every input index is at most `last`, every weight index below
    // k·k·cin·co, every output index below (w + 1)·oc + out_off + co ≤ row.len(), all
    // asserted above; the instructions are the caller's.
    unsafe {
        let (src, wp, dst) = (inp.data.as_ptr(), l.w.as_ptr(), row.as_mut_ptr());
        let mut bias = [L::zero(); V];
        for (v, b) in bias.iter_mut().enumerate() {
            *b = L::load(l.b.as_ptr().add(v * L::N));
        }
        let slope = L::splat(SLOPE as f32);
        for t in 0..tiles {
            let x0 = t * P;
            let mut acc = [bias; P];
            for ky in 0..k {
                for kx in 0..k {
                    let wk = wp.add((ky * k + kx) * cin * co);
                    let mut base = [src; P];
                    for (p, b) in base.iter_mut().enumerate() {
                        *b = src.add(((y * s + ky + shift) * iw2 + (x0 + p) * s + kx + shift) * ic + j.in_off);
                    }
                    for ci in 0..cin {
                        let mut wv = [L::zero(); V];
                        for (v, x) in wv.iter_mut().enumerate() {
                            *x = L::load(wk.add(ci * co + v * L::N));
                        }
                        for p in 0..P {
                            let a = L::splat(*base[p].add(ci));
                            for v in 0..V {
                                acc[p][v] = L::fma(a, wv[v], acc[p][v]);
                            }
                        }
                    }
                }
            }
            for (p, a) in acc.iter().enumerate() {
                let d = dst.add((x0 + p + 1) * j.oc + j.out_off);
                for (v, &x) in a.iter().enumerate() {
                    L::store(d.add(v * L::N), if j.leaky { L::leaky(x, slope) } else { x });
                }
            }
        }
    }
    if tiles * P < w {
        conv_row_generic_from(j, y, row, tiles * P);
    }
}

/// The fused multiply-add kernels: one per (lanes, output vectors, pixels per tile), each a
/// `#[target_feature]` wrapper `conv_row_fma` is inlined into.
macro_rules! fma_kernels {
    ($($lanes:ident, $feat:literal, $co:literal, $v:literal, $p:literal => $name:ident);* $(;)?) => {
        $(
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = $feat)]
            unsafe fn $name(j: &RowJob, y: usize, row: &mut [f32]) {
                // SAFETY: compiled for the features `fma_kernel` checked for.
                unsafe { conv_row_fma::<$lanes, $v, $p>(j, y, row) }
            }
        )*
        /// The FMA kernel for `cout` output channels on `isa`, if one is tuned for it.
        fn fma_kernel(isa: Isa, cout: usize) -> Option<Kernel> {
            #[cfg(target_arch = "x86_64")]
            {
                let want = match isa { Isa::Avx512 => "avx512f,avx2,fma", Isa::Avx2 => "avx2,fma", Isa::Base => "" };
                $(
                    if $feat == want && cout == $co {
                        return Some($name);
                    }
                )*
            }
            let _ = (isa, cout);
            None
        }
    };
}

// Lanes, features, output channels, vectors, pixels per tile. Accumulators (vectors ×
// pixels) fill about half the register file: 32 zmm on AVX-512, 16 ymm on AVX2.
fma_kernels! {
    Zmm, "avx512f,avx2,fma", 16, 1, 8 => f16_512;
    Zmm, "avx512f,avx2,fma", 32, 2, 8 => f32_512;
    Zmm, "avx512f,avx2,fma", 48, 3, 4 => f48_512;
    Zmm, "avx512f,avx2,fma", 64, 4, 4 => f64_512;
    Ymm, "avx2,fma", 16, 2, 4 => f16_2;
    Ymm, "avx2,fma", 32, 4, 2 => f32_2;
    Ymm, "avx2,fma", 48, 6, 2 => f48_2;
    Ymm, "avx2,fma", 64, 8, 1 => f64_2;
}

unsafe fn generic_kernel(j: &RowJob, y: usize, row: &mut [f32]) {
    conv_row_generic(j, y, row)
}

#[inline(always)]
fn conv_row<const CO: usize, const P: usize>(j: &RowJob, y: usize, row: &mut [f32]) {
    let (l, inp) = (j.l, j.inp);
    let (w, s, k, cin) = (j.ow, l.stride, l.k, l.cin);
    if !w.is_multiple_of(P) {
        return conv_row_generic(j, y, row);
    }
    // A 1×1 kernel reads the interior pixel; a 3×3 starts one pixel up and left of it.
    let shift = if k == 1 { 1 } else { 0 };
    let (ic, iw2) = (inp.c, inp.w + 2);
    let bias: [f32; CO] = l.b[..CO].try_into().expect("bias");
    let slope = SLOPE as f32;
    for x0 in (0..w).step_by(P) {
        let mut acc = [bias; P];
        for ky in 0..k {
            for kx in 0..k {
                let wk = &l.w[(ky * k + kx) * cin * CO..][..cin * CO];
                let mut base = [0usize; P];
                for (p, b) in base.iter_mut().enumerate() {
                    *b = ((y * s + ky + shift) * iw2 + (x0 + p) * s + kx + shift) * ic + j.in_off;
                    assert!(*b + cin <= inp.data.len(), "conv input tile in bounds");
                }
                for (ci, wrow) in wk.chunks_exact(CO).enumerate() {
                    let wrow: &[f32; CO] = wrow.try_into().expect("row");
                    let mut a = [0.0f32; P];
                    for p in 0..P {
                        // SAFETY: base[p] + ci < base[p] + cin <= len, asserted above.
                        a[p] = unsafe { *inp.data.get_unchecked(base[p] + ci) };
                    }
                    for p in 0..P {
                        for o in 0..CO {
                            acc[p][o] += a[p] * wrow[o];
                        }
                    }
                }
            }
        }
        for (p, a) in acc.iter().enumerate() {
            let dst = &mut row[(x0 + p + 1) * j.oc + j.out_off..][..CO];
            for o in 0..CO {
                let v = a[o];
                dst[o] = if j.leaky && v < 0.0 { v * slope } else { v };
            }
        }
    }
}

/// Most output channels of the generic kernel.
const GENERIC_MAX: usize = 256;

/// Any channel count up to [`GENERIC_MAX`], one pixel at a time (layers no tuned instance
/// covers).
fn conv_row_generic(j: &RowJob, y: usize, row: &mut [f32]) {
    conv_row_generic_from(j, y, row, 0)
}

/// [`conv_row_generic`] for the pixels `x0..` of the row.
fn conv_row_generic_from(j: &RowJob, y: usize, row: &mut [f32], x0: usize) {
    let (l, inp) = (j.l, j.inp);
    let (s, k, cin, co) = (l.stride, l.k, l.cin, l.cout);
    assert!(co <= GENERIC_MAX, "at most {GENERIC_MAX} output channels, got {co}");
    let shift = if k == 1 { 1 } else { 0 };
    let (ic, iw2) = (inp.c, inp.w + 2);
    let slope = SLOPE as f32;
    let mut buf = [0.0f32; GENERIC_MAX];
    let acc = &mut buf[..co];
    for x in x0..j.ow {
        acc.copy_from_slice(&l.b);
        for ky in 0..k {
            for kx in 0..k {
                let base = ((y * s + ky + shift) * iw2 + x * s + kx + shift) * ic + j.in_off;
                let px = &inp.data[base..base + cin];
                let wk = &l.w[(ky * k + kx) * cin * co..][..cin * co];
                for (ci, wrow) in wk.chunks_exact(co).enumerate() {
                    for o in 0..co {
                        acc[o] += px[ci] * wrow[o];
                    }
                }
            }
        }
        let dst = &mut row[(x + 1) * j.oc + j.out_off..][..co];
        for o in 0..co {
            dst[o] = if j.leaky && acc[o] < 0.0 { acc[o] * slope } else { acc[o] };
        }
    }
}

/// Bilinear ×2 upsampling (align_corners = false, edges clamped) of channels
/// `in_off..in_off + c` into channels `out_off..` of an activation twice the size.
fn upsample2(inp: &Act, in_off: usize, c: usize, out: &mut Act, out_off: usize) {
    assert_eq!((inp.h * 2, inp.w * 2), (out.h, out.w), "upsample sizes");
    let (ih, iw, oc) = (inp.h, inp.w, out.c);
    let src = |o: usize, n: usize| {
        let s = ((o as f32 + 0.5) * 0.5 - 0.5).max(0.0);
        let i0 = (s as usize).min(n - 1);
        let i1 = (i0 + 1).min(n - 1);
        (i0, i1, s - i0 as f32)
    };
    out.data.par_chunks_mut((out.w + 2) * oc).enumerate().skip(1).take(out.h).for_each(|(yp, row)| {
        let (y0, y1, fy) = src(yp - 1, ih);
        for x in 0..out.w {
            let (x0, x1, fx) = src(x, iw);
            let (a, b) = (inp.at(y0, x0) + in_off, inp.at(y0, x1) + in_off);
            let (cc, d) = (inp.at(y1, x0) + in_off, inp.at(y1, x1) + in_off);
            let dst = &mut row[(x + 1) * oc + out_off..][..c];
            // Slices of length c first, so the channel loop has no bounds checks and vectorises.
            let (pa, pb) = (&inp.data[a..a + c], &inp.data[b..b + c]);
            let (pc, pd) = (&inp.data[cc..cc + c], &inp.data[d..d + c]);
            for ch in 0..c {
                let top = pa[ch] * (1.0 - fx) + pb[ch] * fx;
                let bot = pc[ch] * (1.0 - fx) + pd[ch] * fx;
                dst[ch] = top * (1.0 - fy) + bot * fy;
            }
        }
    });
}

/// k×k average pooling, stride k, of channels `in_off..in_off + c` into channels `out_off..`
/// of an activation k times smaller: the sum in (ky, kx) order times 1/k².
fn avg_pool(inp: &Act, in_off: usize, c: usize, k: usize, out: &mut Act, out_off: usize) {
    assert_eq!((inp.h / k, inp.w / k), (out.h, out.w), "pool sizes");
    let inv = 1.0 / (k * k) as f32;
    let oc = out.c;
    let ow = out.w;
    out.data.par_chunks_mut((ow + 2) * oc).enumerate().skip(1).take(out.h).for_each(|(yp, row)| {
        let y = yp - 1;
        for x in 0..ow {
            let dst = &mut row[(x + 1) * oc + out_off..][..c];
            for (ch, v) in dst.iter_mut().enumerate() {
                let mut acc = 0.0f32;
                for ky in 0..k {
                    for kx in 0..k {
                        acc += inp.data[inp.at(y * k + ky, x * k + kx) + in_off + ch];
                    }
                }
                *v = acc * inv;
            }
        }
    });
}

/// One step of the decoder's program.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op {
    Conv {
        layer: usize,
        from: Slot,
        to: Slot,
        leaky: bool,
    },
    Up {
        from: Slot,
        c: usize,
        to: Slot,
    },
    /// k×k average pooling (stride k) of `c` channels: the teacher's joint features at
    /// its bottleneck.
    Pool {
        from: Slot,
        c: usize,
        k: usize,
        to: Slot,
    },
}

/// The student decoder compiled for inference (ours, without visibility, without specular;
/// not the teacher or DRAM, which condition at the bottleneck).
pub struct FastStudent {
    pub spec: NetSpec,
    pub(crate) layers: Vec<Conv>,
    /// (h, c) of each activation in the program (square maps).
    pub(crate) shapes: Vec<(usize, usize)>,
    pub(crate) program: Vec<Op>,
    /// Neural texture, [texel][tex_ch].
    pub(crate) tex: Vec<f32>,
    scratch: Mutex<Vec<Scratch>>,
    flops: f64,
}

/// Activations and input planes of one decode (reused).
struct Scratch {
    acts: Vec<Act>,
    joint: Vec<f32>,
    base: Vec<[f32; 3]>,
}

/// Activation indices of the fixed buffers.
pub(crate) const INPUT: usize = 0;
pub(crate) const JOINT: usize = 1;
pub(crate) const JOINT_MID: usize = 2;
pub(crate) const OUTPUT: usize = 3;

impl FastStudent {
    pub fn new(spec: &NetSpec, net: &Net) -> Result<FastStudent, super::NnError> {
        if !matches!(spec.kind, NetKind::Student | NetKind::Teacher) {
            return Err(super::NnError::Spec(format!(
                "the fast decoder runs student and teacher networks, not {:?}",
                spec.kind
            )));
        }
        spec.validate()?;
        let teacher = spec.kind == NetKind::Teacher;
        let r = spec.res;
        let l = spec.widths.len() - 1;
        let w = &spec.widths;
        let mut layers = Vec::new();
        // The student's joint features join its input; the teacher's its bottleneck.
        let in_c = spec.in_ch + spec.tex_ch + if teacher { 0 } else { spec.joint_ch };
        let mut shapes = vec![(r, in_c), (r, JOINT_IN), (r, spec.joint_ch), (r, 3)];
        let mut program = Vec::new();
        let add = |shapes: &mut Vec<(usize, usize)>, h: usize, c: usize| {
            shapes.push((h, c));
            shapes.len() - 1
        };
        let conv_op = |layers: &mut Vec<Conv>, c: &Conv2d, from: Slot, to: Slot, leaky: bool| {
            layers.push(Conv::from_burn(c));
            Op::Conv { layer: layers.len() - 1, from, to, leaky }
        };
        // Joint encoder: 1×1 then 3×3, into the input's last channels.
        let s = |act, off| Slot { act, off };
        program.push(conv_op(&mut layers, &net.joint.a, s(JOINT, 0), s(JOINT_MID, 0), true));
        let joint_out =
            if teacher { s(add(&mut shapes, r, spec.joint_ch), 0) } else { s(INPUT, spec.in_ch + spec.tex_ch) };
        program.push(conv_op(&mut layers, &net.joint.b, s(JOINT_MID, 0), joint_out, true));
        // Encoder: level i's output is the skip in decoder buffer D_i (after the upsampled
        // channels of level i + 1); the bottleneck's goes to B.
        let mut dec_bufs = Vec::new();
        for i in 0..l {
            dec_bufs.push(add(&mut shapes, r >> i, w[i + 1] + w[i]));
        }
        let mut from = s(INPUT, 0);
        for (i, blk) in net.unet.enc.iter().enumerate() {
            let mid = add(&mut shapes, r >> i, w[i]);
            program.push(conv_op(&mut layers, &blk.a, from, s(mid, 0), true));
            let extra = if teacher { spec.joint_ch } else { 0 };
            let to = if i < l { s(dec_bufs[i], w[i + 1]) } else { s(add(&mut shapes, r >> l, w[l] + extra), 0) };
            program.push(conv_op(&mut layers, &blk.b, s(mid, 0), to, true));
            from = to;
        }
        if teacher {
            program.push(Op::Pool { from: joint_out, c: spec.joint_ch, k: 1 << l, to: s(from.act, w[l]) });
        }
        let fused = add(&mut shapes, r >> l, w[l]);
        program.push(conv_op(&mut layers, &net.unet.fuse, from, s(fused, 0), true));
        let mut h = s(fused, 0);
        for i in (0..l).rev() {
            program.push(Op::Up { from: h, c: w[i + 1], to: s(dec_bufs[i], 0) });
            let o = add(&mut shapes, r >> i, w[i]);
            program.push(conv_op(&mut layers, &net.unet.dec[i], s(dec_bufs[i], 0), s(o, 0), true));
            h = s(o, 0);
        }
        program.push(conv_op(&mut layers, &net.unet.head, h, s(OUTPUT, 0), false));
        let n = r * r;
        let tex = match &net.tex {
            Some(t) => {
                let v = to_vec(t.val());
                let mut out = vec![0.0; n * spec.tex_ch];
                for c in 0..spec.tex_ch {
                    for t in 0..n {
                        out[t * spec.tex_ch + c] = v[c * n + t];
                    }
                }
                out
            }
            None => Vec::new(),
        };
        let mut flops = 0.0;
        for op in &program {
            if let Op::Conv { layer, to, .. } = op {
                let hh = shapes[to.act].0;
                flops += layers[*layer].flops(hh * hh);
            }
        }
        Ok(FastStudent { spec: spec.clone(), layers, shapes, program, tex, scratch: Mutex::new(Vec::new()), flops })
    }

    /// Multiply-adds ×2 per decode of one hand.
    pub fn flops(&self) -> f64 {
        self.flops
    }

    fn scratch(&self) -> Scratch {
        self.scratch.lock().expect("lock").pop().unwrap_or_else(|| Scratch {
            acts: self.shapes.iter().map(|&(h, c)| Act::new(h, h, c)).collect(),
            joint: vec![0.0; JOINT_IN * self.spec.res * self.spec.res],
            base: Vec::new(),
        })
    }

    /// Decode one hand: `x` the student's input planes (channels-first; × `x_scale` gives
    /// the light planes per unit energy, the view-cosine plane is read as is), `joint` the joint-input planes (channels-first), `base` the
    /// physics colour per unit energy for nets with `physics_base`; texel colours
    /// max(out + base, 0) · `energy` into `out`.
    pub fn decode(
        &self,
        x: &[f32],
        x_scale: f32,
        joint: &[f32],
        base: Option<&[[f32; 3]]>,
        energy: f32,
        out: &mut Vec<[f32; 3]>,
    ) {
        let mut sc = self.scratch();
        self.decode_with(&mut sc, x, x_scale, joint, None, base, energy, out);
        self.scratch.lock().expect("lock").push(sc);
    }

    #[allow(clippy::too_many_arguments)]
    fn decode_with(
        &self,
        sc: &mut Scratch,
        x: &[f32],
        x_scale: f32,
        joint: &[f32],
        input: Option<&[u32]>,
        base: Option<&[[f32; 3]]>,
        energy: f32,
        out: &mut Vec<[f32; 3]>,
    ) {
        assert_eq!(base.is_some(), self.spec.physics_base, "the physics base goes with nets trained on it");
        let r = self.spec.res;
        let n = r * r;
        let (ci, ct) = (self.spec.in_ch, self.spec.tex_ch);
        assert!(x.len() >= ci * n && joint.len() >= JOINT_IN * n, "decoder input sizes");
        {
            let inp = &mut sc.acts[INPUT];
            for t in 0..n {
                let at = inp.at(t / r, t % r);
                let px = &mut inp.data[at..at + ci + ct];
                // The planes at the texel's input texel (the physics base stays its own).
                let s = input.map_or(t, |m| m[t] as usize);
                for c in 0..ci {
                    let k = if c == crate::features::VIEW_COS { 1.0 } else { x_scale };
                    px[c] = x[c * n + s] * k;
                }
                px[ci..].copy_from_slice(&self.tex[t * ct..(t + 1) * ct]);
            }
            let j = &mut sc.acts[JOINT];
            for t in 0..n {
                let at = j.at(t / r, t % r);
                for c in 0..JOINT_IN {
                    j.data[at + c] = joint[c * n + t];
                }
            }
        }
        for op in &self.program {
            match *op {
                Op::Conv { layer, from, to, leaky } => {
                    let (src, dst) = two(&mut sc.acts, from.act, to.act);
                    conv(&self.layers[layer], src, from.off, dst, to.off, leaky);
                }
                Op::Up { from, c, to } => {
                    let (src, dst) = two(&mut sc.acts, from.act, to.act);
                    upsample2(src, from.off, c, dst, to.off);
                }
                Op::Pool { from, c, k, to } => {
                    let (src, dst) = two(&mut sc.acts, from.act, to.act);
                    avg_pool(src, from.off, c, k, dst, to.off);
                }
            }
        }
        let o = &sc.acts[OUTPUT];
        out.resize(n, [0.0; 3]);
        for (t, px) in out.iter_mut().enumerate() {
            let at = o.at(t / r, t % r);
            let b = base.map_or([0.0; 3], |b| b[t]);
            for c in 0..3 {
                px[c] = (o.data[at + c] + b[c]).max(0.0) * energy;
            }
        }
    }
}

/// Borrow two different activations, one shared and one mutable.
fn two(acts: &mut [Act], a: usize, b: usize) -> (&Act, &mut Act) {
    assert_ne!(a, b, "a layer cannot read and write one buffer");
    if a < b {
        let (lo, hi) = acts.split_at_mut(b);
        (&lo[a], &mut hi[0])
    } else {
        let (lo, hi) = acts.split_at_mut(a);
        (&hi[0], &mut lo[b])
    }
}

/// The fast decoder as the renderer's colour stage.
pub struct FastStudentModel {
    pub fast: FastStudent,
    pub name: &'static str,
    pub geoms: super::geom::Geoms,
}

impl FastStudentModel {
    pub fn new(
        student: &super::student::Student,
        prepared: &crate::frame::Prepared,
    ) -> Result<FastStudentModel, super::NnError> {
        // The same checks as the burn model (variant, resolution).
        super::student::StudentModel::check(student, prepared)?;
        Ok(FastStudentModel {
            fast: FastStudent::new(&student.spec, &student.net)?,
            name: student.variant.name(),
            geoms: super::geom::Geoms::new(prepared),
        })
    }
}

impl crate::frame::ColourModel for FastStudentModel {
    fn name(&self) -> &'static str {
        self.name
    }
    fn sharp(&self) -> usize {
        self.fast.spec.sharp
    }
    fn colour(&self, ins: &[crate::frame::ColourIn], out: &mut [Vec<[f32; 3]>]) {
        let mut sc = self.fast.scratch();
        for (c, o) in ins.iter().zip(out.iter_mut()) {
            let inv = if c.energy > 0.0 { 1.0 / c.energy } else { 0.0 };
            let geom = &self.geoms.hands[c.hand];
            joint_input(geom, c.pose, &mut sc.joint);
            let joint = std::mem::take(&mut sc.joint);
            let mut base = std::mem::take(&mut sc.base);
            let with_base = self.fast.spec.physics_base;
            if with_base {
                geom.physics(c.uv, self.fast.spec.in_ch, inv, &mut base);
            }
            let input = Some(&geom.input[..]);
            self.fast.decode_with(&mut sc, c.uv, inv, &joint, input, with_base.then_some(&base[..]), c.energy, o);
            sc.joint = joint;
            sc.base = base;
        }
        self.fast.scratch.lock().expect("lock").push(sc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng(seed: &mut u64) -> f32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    /// Every kernel this CPU can run (FMA tiles, scalar tiles, the generic one) against an
    /// f64 direct convolution: each tuned channel count, 1×1 and 3×3, stride 1 and 2, rows
    /// that are and are not a whole number of tiles, channel offsets on both sides.
    #[test]
    fn kernels_match_a_direct_convolution() {
        let mut isas = vec![Isa::Base];
        if isa() != Isa::Base {
            isas.push(Isa::Avx2);
        }
        if isa() == Isa::Avx512 {
            isas.push(Isa::Avx512);
        }
        let mut seed = 7u64;
        let mut checked = 0;
        for &cout in &[3usize, 8, 16, 32, 48, 64, 24] {
            for &(k, stride) in &[(1usize, 1usize), (3, 1), (3, 2)] {
                for &w in &[16usize, 10] {
                    let cin = 13;
                    let (in_off, out_off) = (2, 1);
                    let mut inp = Act::new(w * stride, w * stride, cin + 3);
                    for y in 0..inp.h {
                        for x in 0..inp.w {
                            let at = inp.at(y, x);
                            for c in 0..inp.c {
                                inp.data[at + c] = rng(&mut seed);
                            }
                        }
                    }
                    let l = Conv {
                        cin,
                        cout,
                        k,
                        stride,
                        w: (0..k * k * cin * cout).map(|_| rng(&mut seed)).collect(),
                        b: (0..cout).map(|_| rng(&mut seed)).collect(),
                    };
                    for leaky in [false, true] {
                        let mut want = vec![0.0f64; w * w * cout];
                        let pad = k / 2;
                        for y in 0..w {
                            for x in 0..w {
                                for o in 0..cout {
                                    let mut a = l.b[o] as f64;
                                    for ky in 0..k {
                                        for kx in 0..k {
                                            let (iy, ix) = (
                                                (y * stride + ky) as isize - pad as isize,
                                                (x * stride + kx) as isize - pad as isize,
                                            );
                                            if iy < 0 || ix < 0 || iy >= inp.h as isize || ix >= inp.w as isize {
                                                continue;
                                            }
                                            let at = inp.at(iy as usize, ix as usize) + in_off;
                                            for i in 0..cin {
                                                a += inp.data[at + i] as f64
                                                    * l.w[((ky * k + kx) * cin + i) * cout + o] as f64;
                                            }
                                        }
                                    }
                                    want[(y * w + x) * cout + o] = if leaky && a < 0.0 { a * SLOPE } else { a };
                                }
                            }
                        }
                        for &i in &isas {
                            for fma in [false, true] {
                                let mut out = Act::new(w, w, cout + 2);
                                out.data.fill(f32::NAN);
                                conv_on(i, fma, &l, &inp, in_off, &mut out, out_off, leaky);
                                for y in 0..w {
                                    for x in 0..w {
                                        let at = out.at(y, x);
                                        for o in 0..cout {
                                            let (g, e) =
                                                (out.data[at + out_off + o] as f64, want[(y * w + x) * cout + o]);
                                            // 117 products of values in [-1, 1] summed in f32.
                                            assert!(
                                                (g - e).abs() <= 1e-5 * (1.0 + e.abs()) * 10.0,
                                                "{i:?} fma {fma}: cout {cout} k {k} stride {stride} w {w} leaky {leaky}: ({y}, {x}, {o}) {g} vs {e}"
                                            );
                                        }
                                        // Channels outside the output range are left alone.
                                        assert!(out.data[at].is_nan() && out.data[at + out_off + cout].is_nan());
                                    }
                                }
                                checked += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(checked >= 7 * 3 * 2 * 2 * 2);
    }
}
