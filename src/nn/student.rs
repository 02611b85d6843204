//! The student (Eq. 7-9) and its baselines. All share the decoder family of [`super::net`]:
//!
//! | variant | per-texel input | bottleneck |
//! |---|---|---|
//! | `ours` | diffuse + 3 specular features (12 ch, visibility-aware) / s, joint features | — |
//! | `no_vis` | the same features traced without visibility | — |
//! | `no_spec` | the diffuse features only (3 ch) | — |
//! | `dram` | local view direction (3 ch), joint features | MLP(light grid / s, root rotation) |
//!
//! s is the envmap energy (mean grey radiance): inputs are divided by it and the predicted
//! colour multiplied by it, so render(k·E) = k·render(E) by construction. Left hands are
//! mirrored right hands: the features are mirror-invariant scalars, the joint angles are
//! defined per side, and DRAM sees the light grid and root rotation mirrored too, so one set
//! of weights serves both hands.

use super::geom::FrameGeom;
use super::inputs::{view_input, JOINT_IN, VIEW_IN};
use super::net::{tensor4, to_vec};
use super::net::{Net, NetKind, NetSpec};
use crate::envmap::LightGrid;
use crate::math::Side;
use crate::subject::pose::Pose;
use burn::tensor::{Device, Tensor, TensorData};
use glam::{Mat3, Vec3A};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    Ours,
    NoVis,
    NoSpec,
    Dram,
}

impl Variant {
    pub const ALL: [Variant; 4] = [Variant::Ours, Variant::NoSpec, Variant::NoVis, Variant::Dram];
    pub fn name(self) -> &'static str {
        match self {
            Variant::Ours => "student",
            Variant::NoVis => "no_vis",
            Variant::NoSpec => "no_spec",
            Variant::Dram => "dram",
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            Variant::Ours => "ours",
            Variant::NoVis => "w/o visibility",
            Variant::NoSpec => "w/o specular",
            Variant::Dram => "DRAM (bottleneck)",
        }
    }
    pub fn parse(s: &str) -> Result<Variant, crate::error::InvalidValue> {
        Variant::ALL
            .into_iter()
            .find(|v| v.name() == s || (s == "ours" && *v == Variant::Ours))
            .ok_or_else(|| crate::error::InvalidValue::new("variant", "one of student, no_spec, no_vis, dram", s))
    }
    /// Whether its features are traced with visibility.
    pub fn visibility(self) -> bool {
        self != Variant::NoVis
    }

    pub fn in_ch(self) -> usize {
        match self {
            Variant::Ours | Variant::NoVis => crate::features::PLANES,
            Variant::NoSpec => 3,
            Variant::Dram => VIEW_IN,
        }
    }

    pub fn spec(self, res: usize, grid_cells: usize) -> NetSpec {
        let dram = self == Variant::Dram;
        NetSpec {
            kind: if dram { NetKind::Dram } else { NetKind::Student },
            res,
            in_ch: self.in_ch(),
            widths: vec![16, 32, 48, 64],
            joint_in: JOINT_IN,
            joint_ch: 16,
            tex_ch: 8,
            env_in: if dram { grid_cells * 3 + 9 } else { 0 },
            env_hidden: if dram { 256 } else { 0 },
            env_code: if dram { 64 } else { 0 },
            physics_base: !dram,
            sharp: 0,
        }
    }
}

/// Inputs of one hand for one frame, already divided by the energy s.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// [in_ch][res²]
    pub x: Vec<f32>,
    /// [9][res²]
    pub joint: Vec<f32>,
    /// DRAM only: light grid / s (mirrored for left hands) and the root rotation.
    pub env: Vec<f32>,
    pub s: f32,
    /// Physics-only colour of `x` per unit energy, [texel][rgb] (empty for DRAM, which has
    /// no features); added to the output of nets with `physics_base`.
    pub base: Vec<[f32; 3]>,
}

/// Mirror x for left hands: M R M with M = diag(−1, 1, 1).
fn mirrored_root(r: Mat3, side: Side) -> Mat3 {
    if side == Side::Left {
        let m = Mat3::from_diagonal(glam::Vec3::new(-1.0, 1.0, 1.0));
        m * r * m
    } else {
        r
    }
}

/// The light grid as DRAM sees it: radiance / s, columns reversed for left hands (the
/// column of direction φ holds −φ: x is mirrored), then the root rotation (9 values).
pub fn env_vector(grid: &LightGrid, s: f32, side: Side, pose: &Pose) -> Vec<f32> {
    let mut v = Vec::with_capacity(grid.rows * grid.cols * 3 + 9);
    let inv = if s > 0.0 { 1.0 / s } else { 0.0 };
    for r in 0..grid.rows {
        for c in 0..grid.cols {
            let cc = if side == Side::Left { grid.cols - 1 - c } else { c };
            let e = grid.radiance[r * grid.cols + cc];
            v.extend(e.map(|x| x * inv));
        }
    }
    let m = mirrored_root(Mat3::from_quat(pose.root.rotation), side);
    v.extend(m.to_cols_array());
    v
}

/// Build one hand's inputs for a net reading `in_ch` planes. `uv` are the renderer's
/// [`PLANES`](crate::features::PLANES) UV feature planes for this hand (traced with or
/// without visibility as the variant wants).
#[allow(clippy::too_many_arguments)]
pub fn inputs(
    variant: Variant,
    geom: &super::inputs::TexelGeom,
    uv: &[f32],
    fg: &FrameGeom,
    k: usize,
    side: Side,
    pose: &Pose,
    grid: &LightGrid,
    eye: Vec3A,
    in_ch: usize,
) -> Inputs {
    let s = grid.energy();
    let inv = if s > 0.0 { 1.0 / s } else { 0.0 };
    let n = fg.frames[k].pos.len();
    let x = match variant {
        Variant::Ours | Variant::NoVis | Variant::NoSpec => scaled_planes(uv, in_ch, n, inv),
        Variant::Dram => {
            let mut x = vec![0.0; VIEW_IN * n];
            view_input(&fg.frames[k], eye, &mut x);
            x
        }
    };
    let env = if variant == Variant::Dram { env_vector(grid, s, side, pose) } else { Vec::new() };
    let mut base = Vec::new();
    if variant != Variant::Dram {
        geom.physics(&x, in_ch, 1.0, &mut base);
    }
    // The base is the surface's; the net reads its input texels.
    let mut x = x;
    geom.network_planes(&mut x);
    Inputs { x, joint: fg.joint[k].clone(), env, s, base }
}

/// The first `in_ch` of a hand's UV planes (`n` texels each), the light planes × `inv` (per
/// unit energy) and the view-cosine plane as it is.
pub fn scaled_planes(uv: &[f32], in_ch: usize, n: usize, inv: f32) -> Vec<f32> {
    let mut x: Vec<f32> = uv[..in_ch * n].iter().map(|v| v * inv).collect();
    if in_ch > crate::features::VIEW_COS {
        let at = crate::features::VIEW_COS * n;
        x[at..at + n].copy_from_slice(&uv[at..at + n]);
    }
    x
}

pub struct Student {
    pub variant: Variant,
    pub spec: NetSpec,
    pub net: Net,
    pub dev: Device,
}

impl Student {
    /// Stack a batch into tensors.
    /// The physics base of a batch as [B, 3, r, r] (None when the net has none).
    pub fn base_tensor(&self, batch: &[&Inputs]) -> Option<Tensor<4>> {
        if !self.spec.physics_base {
            return None;
        }
        let r = self.spec.res;
        let n = r * r;
        let mut v = vec![0.0f32; batch.len() * 3 * n];
        for (b, inp) in batch.iter().enumerate() {
            assert_eq!(inp.base.len(), n, "inputs without the physics base");
            for (t, c) in inp.base.iter().enumerate() {
                for ch in 0..3 {
                    v[(b * 3 + ch) * n + t] = c[ch];
                }
            }
        }
        Some(tensor4(v, [batch.len(), 3, r, r], &self.dev))
    }

    pub fn batch_tensors(&self, batch: &[&Inputs]) -> (Tensor<4>, Tensor<4>, Option<Tensor<2>>) {
        let r = self.spec.res;
        let b = batch.len();
        let x: Vec<f32> = batch.iter().flat_map(|i| i.x.iter().copied()).collect();
        let j: Vec<f32> = batch.iter().flat_map(|i| i.joint.iter().copied()).collect();
        let xt = tensor4(x, [b, self.spec.in_ch, r, r], &self.dev);
        let jt = tensor4(j, [b, JOINT_IN, r, r], &self.dev);
        let et = (self.spec.kind == NetKind::Dram).then(|| {
            let e: Vec<f32> = batch.iter().flat_map(|i| i.env.iter().copied()).collect();
            Tensor::<2>::from_data(TensorData::new(e, [b, self.spec.env_in]), &self.dev)
        });
        (xt, jt, et)
    }

    /// Decode a batch (one pass for every hand of every session in it): texel colours,
    /// max(out, 0) · s, into `out[i]`.
    pub fn colour_batch(&self, batch: &[&Inputs], out: &mut [Vec<[f32; 3]>]) {
        let n = self.spec.res * self.spec.res;
        let (x, j, e) = self.batch_tensors(batch);
        let mut o = self.net.forward(&self.spec, x, j, e);
        if let Some(b) = self.base_tensor(batch) {
            o = o + b;
        }
        let v = to_vec(o);
        for (b, inp) in batch.iter().enumerate() {
            let o = &mut out[b];
            o.resize(n, [0.0; 3]);
            let base = b * 3 * n;
            for t in 0..n {
                for c in 0..3 {
                    o[t][c] = v[base + c * n + t].max(0.0) * inp.s;
                }
            }
        }
    }
}

/// The student as the renderer's colour stage (`frame::ColourModel`): joint inputs from the
/// subject's texel geometry, every hand of a frame decoded in one batch.
pub struct StudentModel {
    pub student: Student,
    pub geoms: super::geom::Geoms,
}

impl StudentModel {
    pub fn new(student: Student, prepared: &crate::frame::Prepared) -> Result<StudentModel, super::NnError> {
        Self::check(&student, prepared)?;
        Ok(StudentModel { student, geoms: super::geom::Geoms::new(prepared) })
    }

    /// Whether `student` can colour `prepared`'s frames: a variant that needs only the
    /// features, trained for the tier's UV resolution.
    pub fn check(student: &Student, prepared: &crate::frame::Prepared) -> Result<(), super::NnError> {
        if student.variant != Variant::Ours && student.variant != Variant::NoVis && student.variant != Variant::NoSpec {
            return Err(super::NnError::Spec(format!(
                "{} cannot run as the renderer's colour stage (it needs the light grid)",
                student.variant.label()
            )));
        }
        let ch = student.spec.in_ch;
        if ch != 3 && ch != crate::features::CHANNELS && ch != crate::features::PLANES {
            return Err(super::NnError::Spec(format!(
                "student weights read {ch} input planes; the renderer gives 3 (diffuse), {} (light) or {} (light and \
                 view cosine)",
                crate::features::CHANNELS,
                crate::features::PLANES
            )));
        }
        if student.spec.sharp > crate::features::sharp::MAX_SHARP {
            return Err(super::NnError::Spec(format!(
                "student weights record {} sharp lights; the renderer shades at most {}",
                student.spec.sharp,
                crate::features::sharp::MAX_SHARP
            )));
        }
        if student.spec.res != prepared.spec.uv_res {
            return Err(super::NnError::Spec(format!(
                "student weights are for UV maps of {}², the {} tier uses {}²",
                student.spec.res,
                prepared.spec.tier.name(),
                prepared.spec.uv_res
            )));
        }
        Ok(())
    }
}

impl crate::frame::ColourModel for StudentModel {
    fn name(&self) -> &'static str {
        self.student.variant.name()
    }
    fn sharp(&self) -> usize {
        self.student.spec.sharp
    }
    fn colour(&self, ins: &[crate::frame::ColourIn], out: &mut [Vec<[f32; 3]>]) {
        let n = self.student.spec.res * self.student.spec.res;
        let inputs: Vec<Inputs> = ins
            .iter()
            .map(|c| {
                let inv = if c.energy > 0.0 { 1.0 / c.energy } else { 0.0 };
                let ch = self.student.spec.in_ch;
                let mut joint = vec![0.0; JOINT_IN * n];
                let geom = &self.geoms.hands[c.hand];
                super::inputs::joint_input(geom, c.pose, &mut joint);
                let mut x = scaled_planes(c.uv, ch, n, inv);
                let mut base = Vec::new();
                geom.physics(&x, ch, 1.0, &mut base);
                geom.network_planes(&mut x);
                Inputs { x, joint, env: Vec::new(), s: c.energy, base }
            })
            .collect();
        let refs: Vec<&Inputs> = inputs.iter().collect();
        self.student.colour_batch(&refs, out);
    }
}
