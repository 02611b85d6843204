//! The networks as plain descriptions ([`NetSpec`]) and their burn modules.
//!
//! Every network is the same small U-Net family over the tier's UV maps (channels-first,
//! [batch, C, res, res]):
//!
//! ```text
//! input ─► enc0 (3×3, 3×3) ─► enc1 (3×3/2, 3×3) ─► … ─► encL ─► cat(extra) ─► fuse (3×3)
//!                                                                      │
//! head (1×1, 3 ch) ◄─ dec0 ◄─ up×2 ⊕ skip ◄─ dec1 ◄─ … ◄───────────────┘
//! ```
//!
//! Activations are leaky ReLU (slope 0.2); upsampling is bilinear (half-pixel centres);
//! `dec_i` is a 3×3 conv over cat(up(dec_{i+1}), enc_i). Joint features come from a
//! [`JointEncoder`] (1×1 then 3×3 conv over the per-texel pose encoding) and enter either at the
//! input (student, DRAM) or at the bottleneck, average-pooled (teacher, as in the authors'
//! code). The DRAM baseline adds an [`EnvEncoder`]: the whole light grid → MLP → one vector,
//! broadcast over the bottleneck. Weight names follow the module tree (`unet.enc.0.a.weight`),
//! so a WGSL executor can build the same network from the spec and the safetensors alone.

use burn::module::{Module, Param};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::leaky_relu;
use burn::tensor::module::{avg_pool2d, interpolate};
use burn::tensor::ops::{AvgPoolOptions, InterpolateMode, InterpolateOptions};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

pub const SLOPE: f64 = 0.2;

/// Which network a spec describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetKind {
    /// OLAT teacher: per-light inputs, joint features at the bottleneck.
    Teacher,
    /// Student: texel-aligned light features + joint features at the input.
    Student,
    /// DRAM-style baseline: joint features + view at the input, envmap code at the bottleneck.
    Dram,
}

/// A network as a plain description: enough to rebuild it in any executor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetSpec {
    pub kind: NetKind,
    /// UV map resolution the net runs at.
    pub res: usize,
    /// Per-texel input channels besides the joint features.
    pub in_ch: usize,
    /// Channels per U-Net level (level i runs at res / 2^i).
    pub widths: Vec<usize>,
    /// Per-texel pose encoding channels and the joint encoder's output channels.
    pub joint_in: usize,
    pub joint_ch: usize,
    /// Learned per-texel channels (a neural texture, the paper's untied biases in spirit)
    /// concatenated to the input: convolutions are translation-invariant, so without them a
    /// net cannot know which texel is nail, crease or palm.
    #[serde(default)]
    pub tex_ch: usize,
    /// DRAM: light grid cells × 3 in, hidden width, code width (0 otherwise).
    pub env_in: usize,
    pub env_hidden: usize,
    pub env_code: usize,
    /// Students: the output is a correction added to the physics-only colour of the inputs
    /// (per unit energy), so training starts from physics instead of from nothing. Weights
    /// written before this field existed have none.
    #[serde(default)]
    pub physics_base: bool,
    /// Students: the `sharp` knob its features were computed with at training (the light
    /// grid's brightest cells shaded per texel, [`crate::features::sharp`]), which every
    /// render with these weights uses unless told otherwise. Weights written before this
    /// field existed were trained without (0).
    #[serde(default)]
    pub sharp: usize,
}

impl NetSpec {
    /// Multiply-adds ×2 of one forward pass at batch 1 (convs only; the MLP is negligible).
    pub fn flops(&self) -> f64 {
        let mut f = 0.0;
        let conv = |hw: usize, cin: usize, cout: usize, k: usize| 2.0 * (hw * hw * cin * cout * k * k) as f64;
        let r = self.res;
        f += conv(r, self.joint_in, self.joint_ch, 1) + conv(r, self.joint_ch, self.joint_ch, 3);
        let joint_at_input = self.kind != NetKind::Teacher;
        let mut cin = self.in_ch + self.tex_ch + if joint_at_input { self.joint_ch } else { 0 };
        for (i, &w) in self.widths.iter().enumerate() {
            let hw = r >> i;
            f += conv(hw, cin, w, 3) + conv(hw, w, w, 3);
            cin = w;
        }
        let l = self.widths.len() - 1;
        let extra = self.bottleneck_extra();
        f += conv(r >> l, self.widths[l] + extra, self.widths[l], 3);
        for i in (0..l).rev() {
            f += conv(r >> i, self.widths[i + 1] + self.widths[i], self.widths[i], 3);
        }
        f + conv(r, self.widths[0], 3, 1)
    }

    fn bottleneck_extra(&self) -> usize {
        match self.kind {
            NetKind::Teacher => self.joint_ch,
            NetKind::Student => 0,
            NetKind::Dram => self.env_code,
        }
    }

    pub fn validate(&self) -> Result<(), super::NnError> {
        use super::NnError::Spec;
        if self.widths.is_empty() || self.widths.len() > 6 {
            return Err(Spec(format!("widths: 1 to 6 levels, got {}", self.widths.len())));
        }
        if !self.res.is_multiple_of(1 << (self.widths.len() - 1)) {
            return Err(Spec(format!("res {} is not divisible by 2^{}", self.res, self.widths.len() - 1)));
        }
        if self.kind == NetKind::Dram && (self.env_in == 0 || self.env_code == 0) {
            return Err(Spec("dram: env_in and env_code must be > 0".into()));
        }
        Ok(())
    }
}

/// A rank-4 tensor from row-major `data`.
pub fn tensor4(data: Vec<f32>, shape: [usize; 4], dev: &Device) -> Tensor<4> {
    Tensor::from_data(burn::tensor::TensorData::new(data, shape), dev)
}

/// A tensor's values, row-major.
pub fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 tensor")
}

fn conv(cin: usize, cout: usize, k: usize, stride: usize, dev: &Device) -> Conv2d {
    let pad = if k == 1 { PaddingConfig2d::Valid } else { PaddingConfig2d::Explicit(k / 2, k / 2, k / 2, k / 2) };
    Conv2dConfig::new([cin, cout], [k, k]).with_stride([stride, stride]).with_padding(pad).init(dev)
}

fn act<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    leaky_relu(x, SLOPE)
}

#[derive(Module, Debug)]
pub struct Block {
    pub a: Conv2d,
    pub b: Conv2d,
}

impl Block {
    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        act(self.b.forward(act(self.a.forward(x))))
    }
}

#[derive(Module, Debug)]
pub struct UNet {
    pub enc: Vec<Block>,
    pub fuse: Conv2d,
    pub dec: Vec<Conv2d>,
    pub head: Conv2d,
}

pub fn upsample2(x: Tensor<4>) -> Tensor<4> {
    let [_, _, h, w] = x.dims();
    interpolate(
        x,
        InterpolateOptions::new(InterpolateMode::Bilinear).with_align_corners(false).with_output_size([h * 2, w * 2]),
    )
}

impl UNet {
    /// `zero_head`: the 1×1 head starts at zero, so the net's first output is exactly zero.
    fn new(cin: usize, widths: &[usize], extra: usize, zero_head: bool, dev: &Device) -> UNet {
        let mut enc = Vec::new();
        let mut c = cin;
        for (i, &w) in widths.iter().enumerate() {
            enc.push(Block { a: conv(c, w, 3, if i == 0 { 1 } else { 2 }, dev), b: conv(w, w, 3, 1, dev) });
            c = w;
        }
        let l = widths.len() - 1;
        let fuse = conv(widths[l] + extra, widths[l], 3, 1, dev);
        let dec = (0..l).map(|i| conv(widths[i + 1] + widths[i], widths[i], 3, 1, dev)).collect();
        let head = if zero_head {
            Conv2dConfig::new([widths[0], 3], [1, 1]).with_initializer(burn::nn::Initializer::Zeros).init(dev)
        } else {
            conv(widths[0], 3, 1, 1, dev)
        };
        UNet { enc, fuse, dec, head }
    }

    /// `extra` (if any) is concatenated at the bottleneck; it must have the bottleneck's size.
    pub fn forward(&self, x: Tensor<4>, extra: Option<Tensor<4>>) -> Tensor<4> {
        let mut skips = Vec::with_capacity(self.enc.len());
        let mut h = x;
        for b in &self.enc {
            h = b.forward(h);
            skips.push(h.clone());
        }
        let mut h = skips.pop().expect("at least one level");
        if let Some(e) = extra {
            h = Tensor::cat(vec![h, e], 1);
        }
        h = act(self.fuse.forward(h));
        for i in (0..self.dec.len()).rev() {
            let up = upsample2(h);
            h = act(self.dec[i].forward(Tensor::cat(vec![up, skips[i].clone()], 1)));
        }
        self.head.forward(h)
    }
}

#[derive(Module, Debug)]
pub struct JointEncoder {
    pub a: Conv2d,
    pub b: Conv2d,
}

impl JointEncoder {
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        act(self.b.forward(act(self.a.forward(x))))
    }
}

#[derive(Module, Debug)]
pub struct EnvEncoder {
    pub a: Linear,
    pub b: Linear,
}

/// One network of the family.
#[derive(Module, Debug)]
pub struct Net {
    /// [1, tex_ch, res, res] learned per-texel inputs (absent when tex_ch = 0).
    pub tex: Option<Param<Tensor<4>>>,
    pub joint: JointEncoder,
    pub env: Option<EnvEncoder>,
    pub unet: UNet,
}

impl Net {
    pub fn new(spec: &NetSpec, dev: &Device) -> Net {
        let joint = JointEncoder {
            a: conv(spec.joint_in, spec.joint_ch, 1, 1, dev),
            b: conv(spec.joint_ch, spec.joint_ch, 3, 1, dev),
        };
        let env = (spec.kind == NetKind::Dram).then(|| EnvEncoder {
            a: LinearConfig::new(spec.env_in, spec.env_hidden).init(dev),
            b: LinearConfig::new(spec.env_hidden, spec.env_code).init(dev),
        });
        let cin = spec.in_ch + spec.tex_ch + if spec.kind == NetKind::Teacher { 0 } else { spec.joint_ch };
        // A net with a physics base starts as physics-only colour: a zero head (its first
        // output is zero) and a zero neural texture (random per-texel inputs reached the
        // output as texel-sized speckle that 500 steps did not train away).
        let zero = spec.physics_base;
        let unet = UNet::new(cin, &spec.widths, spec.bottleneck_extra(), zero, dev);
        let tex = (spec.tex_ch > 0).then(|| {
            let shape = [1, spec.tex_ch, spec.res, spec.res];
            Param::from_tensor(if zero {
                Tensor::<4>::zeros(shape, dev)
            } else {
                Tensor::<4>::random(shape, burn::tensor::Distribution::Normal(0.0, 0.1), dev)
            })
        });
        Net { tex, joint, env, unet }
    }

    /// Forward pass. `x`: [B, in_ch, r, r]; `joint_in`: [1 or B, joint_in, r, r] (one pose
    /// shared by the batch is broadcast); `env`: [B, env_in] (DRAM only). Output [B, 3, r, r].
    pub fn forward(&self, spec: &NetSpec, x: Tensor<4>, joint_in: Tensor<4>, env: Option<Tensor<2>>) -> Tensor<4> {
        let [b, _, r, _] = x.dims();
        let x = match &self.tex {
            Some(t) => Tensor::cat(vec![x, t.val().repeat_dim(0, b)], 1),
            None => x,
        };
        let mut j = self.joint.forward(joint_in);
        if j.dims()[0] != b {
            j = j.repeat_dim(0, b);
        }
        let l = spec.widths.len() - 1;
        let rb = r >> l;
        match spec.kind {
            NetKind::Teacher => {
                let k = 1 << l;
                let jb = if k > 1 {
                    avg_pool2d(
                        j,
                        AvgPoolOptions {
                            kernel_size: [k, k],
                            stride: [k, k],
                            padding: [(0, 0); 2],
                            count_include_pad: true,
                            ceil_mode: false,
                        },
                    )
                } else {
                    j
                };
                self.unet.forward(x, Some(jb))
            }
            NetKind::Student => self.unet.forward(Tensor::cat(vec![x, j], 1), None),
            NetKind::Dram => {
                let e = self.env.as_ref().expect("dram has an env encoder");
                let code = act(e.b.forward(act(e.a.forward(env.expect("dram needs the light grid")))));
                let c = code.dims()[1];
                let code = code.reshape([b, c, 1, 1]).repeat_dim(2, rb).repeat_dim(3, rb);
                self.unet.forward(Tensor::cat(vec![x, j], 1), Some(code))
            }
        }
    }
}
