//! The student decoder on the device (`infer.wgsl`), mirroring [`crate::nn::infer::FastStudent`]:
//! its program (layers, activation shapes, channel offsets) and weights are taken from the
//! CPU decoder, so both read the same safetensors. One [`GpuDecoder`] per hand decodes that
//! hand's UV planes into its texel-colour buffer, where the voxel fill reads it.

use super::{groups, Gpu, GpuError};
use crate::nn::infer::{FastStudent, Op, INPUT, JOINT, OUTPUT};
use crate::nn::inputs::{TexelGeom, JOINT_IN};

/// Planes per light of the teacher's shadow pass output (`gpu::teacher`): light dir, view
/// dir, transmittance, irradiance, physics base.
pub const PLANES: usize = 13;

/// One op of the program. Keep in sync with `Op` in infer.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct InferOp {
    pub k: u32,
    pub stride: u32,
    pub cin: u32,
    pub cout: u32,
    pub in_base: u32,
    pub in_w: u32,
    pub in_c: u32,
    pub in_off: u32,
    pub out_base: u32,
    pub out_w: u32,
    pub out_c: u32,
    pub out_off: u32,
    pub w_off: u32,
    pub b_off: u32,
    pub leaky: u32,
    pub items: u32,
}
const _: () = assert!(std::mem::size_of::<InferOp>() == 64);

/// Keep in sync with `Frame` in infer.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct InferFrame {
    pub res: u32,
    pub in_ch: u32,
    pub tex_ch: u32,
    pub physics_base: u32,
    pub x_scale: f32,
    pub energy: f32,
    pub input_base: u32,
    pub joint_base: u32,
    pub output_base: u32,
    pub input_c: u32,
    pub slots: u32,
    pub acts_stride: u32,
    pub planes_stride: u32,
    pub colour_stride: u32,
    /// Float offset in `tex` of the hands' E(μ, r) tables (after the neural texture; one
    /// `ALBEDO_RES`² table per hand).
    pub lut_base: u32,
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<InferFrame>() == 64);

/// One hand of a decode batch. Keep in sync with `Slot` in infer.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct InferSlot {
    pub x_scale: f32,
    pub energy: f32,
    /// Which prepared hand (its materials and influences).
    pub hand: u32,
    pub pad: u32,
    /// Per-joint features, 26 × 9 (the rest zero).
    pub joint: [f32; 236],
}
const _: () = assert!(std::mem::size_of::<InferSlot>() == 960);

impl InferSlot {
    /// A hand under light of total `energy` with per-joint features `joint`.
    pub fn new(hand: usize, energy: f32, joint: &[[f32; JOINT_IN]]) -> InferSlot {
        let mut j = [0.0f32; 236];
        for (d, v) in j.iter_mut().zip(joint.iter().flatten()) {
            *d = *v;
        }
        InferSlot {
            x_scale: if energy > 0.0 { 1.0 / energy } else { 0.0 },
            energy,
            hand: hand as u32,
            pad: 0,
            joint: j,
        }
    }
}

/// Per-texel skinning influences for the joint planes, and the texel whose planes the
/// network reads there (`TexelGeom::input`). Keep in sync with `Influence`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Influence {
    pub joint: [u32; 4],
    pub weight: [f32; 4],
    pub input: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<Influence>() == 48);

/// A hand's geometry (its materials), per-texel skin influences and input texels at the
/// network's resolution.
type HandInputs<'a> = (&'a TexelGeom, &'a [[(u16, f32); 4]], &'a [u32]);

/// Output channels one `conv` invocation sums (`CONV_BLOCK` in infer.wgsl).
const CONV_BLOCK: usize = 8;

/// Stride of the ops in their uniform buffer (the dynamic-offset alignment).
const OP_STRIDE: u64 = 256;

/// The decoder's four pipelines and their shared layout, once per device.
pub struct InferKernels {
    pub input: wgpu::ComputePipeline,
    pub conv: wgpu::ComputePipeline,
    pub upsample: wgpu::ComputePipeline,
    pub output: wgpu::ComputePipeline,
    pub pool: wgpu::ComputePipeline,
    pub accumulate: wgpu::ComputePipeline,
    pub upsample_full: wgpu::ComputePipeline,
    layout0: wgpu::BindGroupLayout,
    layout1: wgpu::BindGroupLayout,
}

fn entry(binding: u32, ty: wgpu::BufferBindingType, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: dynamic, min_binding_size: None },
        count: None,
    }
}

impl InferKernels {
    pub fn new(gpu: &Gpu) -> InferKernels {
        let ro = wgpu::BufferBindingType::Storage { read_only: true };
        let rw = wgpu::BufferBindingType::Storage { read_only: false };
        let un = wgpu::BufferBindingType::Uniform;
        let layout0 = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("infer 0"),
            entries: &[
                entry(0, un, true),
                entry(1, un, false),
                entry(2, ro, false),
                entry(3, rw, false),
                entry(4, ro, false),
                entry(5, rw, false),
                entry(6, ro, false),
                entry(7, ro, false),
            ],
        });
        let layout1 = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("infer 1"),
            entries: &[entry(0, ro, false), entry(1, ro, false)],
        });
        let pl = gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("infer"),
            bind_group_layouts: &[Some(&layout0), Some(&layout1)],
            immediate_size: 0,
        });
        let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("infer"),
            source: wgpu::ShaderSource::Wgsl(SOURCE.into()),
        });
        let make = |e: &str| {
            gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(e),
                layout: Some(&pl),
                module: &module,
                entry_point: Some(e),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        InferKernels {
            input: make("input"),
            conv: make("conv"),
            upsample: make("upsample"),
            output: make("output"),
            pool: make("pool"),
            accumulate: make("accumulate"),
            upsample_full: make("upsample_full"),
            layout0,
            layout1,
        }
    }
}

/// One hand's decoder: weights, activations and program resident.
pub struct GpuDecoder {
    pub acts: wgpu::Buffer,
    opbuf: wgpu::Buffer,
    /// The network's ops (without input and output), for the teacher's per-light programs.
    program: Vec<(u8, InferOp)>,
    /// Float offset in `acts` of the teacher's r×r light sum (rgb per texel).
    low_base: usize,
    /// Most ops the op buffer holds.
    op_cap: usize,
    frame: wgpu::Buffer,
    slot_buf: wgpu::Buffer,
    /// Most slots (hands) one dispatch decodes.
    pub capacity: usize,
    /// A batch decoder's own input planes and output colour (slot-strided), which the caller
    /// copies each hand's planes into and its colour out of.
    pub batch_io: Option<(wgpu::Buffer, wgpu::Buffer)>,
    bind0: wgpu::BindGroup,
    bind1: wgpu::BindGroup,
    /// (pipeline kind, work items) per op; 0 input, 1 conv, 2 upsample, 3 output, 4 pool,
    /// 5 the teacher's accumulation, 6 its upsampling.
    steps: Vec<(u8, usize)>,
    frame_data: InferFrame,
    flops: f64,
}

impl GpuDecoder {
    /// The student's decoder. `planes`: the hand's UV feature planes; `colour`: its
    /// texel-colour buffer (vec4).
    pub fn new(
        gpu: &Gpu,
        k: &InferKernels,
        fast: &FastStudent,
        geom: &TexelGeom,
        planes: &wgpu::Buffer,
        colour: &wgpu::Buffer,
    ) -> Result<GpuDecoder, GpuError> {
        if geom.res != fast.spec.res {
            return Err(GpuError::Mismatch {
                what: "decoder res against the hand's UV res",
                expected: geom.res,
                got: fast.spec.res,
            });
        }
        Self::build(gpu, k, fast, &[(geom, &geom.skin, &geom.input)], Some((planes, colour)), 1, 0)
    }

    /// A decoder of up to `capacity` hands per dispatch (one per layer for the whole batch),
    /// for every hand geometry of the model (`geoms[i]` is prepared hand i). Its own
    /// slot-strided planes and colour are in `batch_io`.
    pub fn new_batch(
        gpu: &Gpu,
        k: &InferKernels,
        fast: &FastStudent,
        geoms: &[TexelGeom],
        capacity: usize,
    ) -> Result<GpuDecoder, GpuError> {
        if let Some(g) = geoms.iter().find(|g| g.res != fast.spec.res) {
            return Err(GpuError::Mismatch {
                what: "decoder res against a hand's UV res",
                expected: g.res,
                got: fast.spec.res,
            });
        }
        let hands: Vec<HandInputs> = geoms.iter().map(|g| (g, &g.skin[..], &g.input[..])).collect();
        Self::build(gpu, k, fast, &hands, None, capacity.max(1), 0)
    }

    /// The teacher's network for one hand: its inputs are the per-light planes the shadow
    /// pass writes into `planes` (`PLANES` planes of the teacher's r² texels per
    /// light: 7 inputs, the irradiance, then the physics base), at most `max_lights` per submission; its sum is upsampled into
    /// `colour` (vec4 per texel of the tier).
    pub fn new_teacher(
        gpu: &Gpu,
        k: &InferKernels,
        fast: &FastStudent,
        geom: &TexelGeom,
        planes: &wgpu::Buffer,
        colour: &wgpu::Buffer,
        max_lights: usize,
    ) -> Result<GpuDecoder, GpuError> {
        let r = fast.spec.res;
        if r == 0 || !geom.res.is_multiple_of(r) {
            let divides = format!("a divisor of the UV res {}", geom.res);
            return Err(crate::error::InvalidValue::new("teacher res", divides, r).into());
        }
        let stride = geom.res / r;
        // The teacher reads every stride-th texel's joint features (`nn::inputs::subsample`).
        let inf: Vec<[(u16, f32); 4]> =
            (0..r * r).map(|j| geom.skin[(j / r) * stride * geom.res + (j % r) * stride]).collect();
        // Its per-light planes are its own texels' (the shadow pass writes them).
        let own: Vec<u32> = (0..(r * r) as u32).collect();
        Self::build(gpu, k, fast, &[(geom, &inf, &own)], Some((planes, colour)), 1, max_lights)
    }

    /// `hands`: per hand its geometry (materials) and per-texel skin influences at the
    /// network's resolution; `io`: the planes and colour to use, or None for the batch's own.
    fn build(
        gpu: &Gpu,
        k: &InferKernels,
        fast: &FastStudent,
        hands: &[HandInputs],
        io: Option<(&wgpu::Buffer, &wgpu::Buffer)>,
        capacity: usize,
        max_lights: usize,
    ) -> Result<GpuDecoder, GpuError> {
        let spec = &fast.spec;
        let r = spec.res;
        let full = hands[0].0.res;
        // Activations back to back, each with its zero border.
        let mut bases = Vec::new();
        let mut total = 0usize;
        for &(h, c) in &fast.shapes {
            bases.push(total);
            total += (h + 2) * (h + 2) * c;
        }
        let low_base = total;
        total += 3 * r * r;
        let mut wts = Vec::new();
        let mut offs = Vec::new();
        for l in &fast.layers {
            let w_off = wts.len();
            wts.extend_from_slice(&l.w);
            let b_off = wts.len();
            wts.extend_from_slice(&l.b);
            offs.push((w_off, b_off));
        }
        let mut ops = vec![InferOp::default()];
        let mut steps = vec![(0u8, r * r)];
        for op in &fast.program {
            let (kind, o) = match *op {
                Op::Conv { layer, from, to, leaky } => {
                    let l = &fast.layers[layer];
                    let (ih, ic) = fast.shapes[from.act];
                    let (oh, oc) = fast.shapes[to.act];
                    // CONV_BLOCK output channels per invocation, 64-pixel workgroups.
                    let items = l.cout.div_ceil(CONV_BLOCK) * (oh * oh).div_ceil(64) * 64;
                    (
                        1u8,
                        InferOp {
                            k: l.k as u32,
                            stride: l.stride as u32,
                            cin: l.cin as u32,
                            cout: l.cout as u32,
                            in_base: bases[from.act] as u32,
                            in_w: ih as u32,
                            in_c: ic as u32,
                            in_off: from.off as u32,
                            out_base: bases[to.act] as u32,
                            out_w: oh as u32,
                            out_c: oc as u32,
                            out_off: to.off as u32,
                            w_off: offs[layer].0 as u32,
                            b_off: offs[layer].1 as u32,
                            leaky: leaky as u32,
                            items: items as u32,
                        },
                    )
                }
                Op::Up { from, c, to } => {
                    let (ih, ic) = fast.shapes[from.act];
                    let (oh, oc) = fast.shapes[to.act];
                    (
                        2u8,
                        InferOp {
                            cin: c as u32,
                            in_base: bases[from.act] as u32,
                            in_w: ih as u32,
                            in_c: ic as u32,
                            in_off: from.off as u32,
                            out_base: bases[to.act] as u32,
                            out_w: oh as u32,
                            out_c: oc as u32,
                            out_off: to.off as u32,
                            items: (oh * oh * c) as u32,
                            ..Default::default()
                        },
                    )
                }
                Op::Pool { from, c, k, to } => {
                    let (ih, ic) = fast.shapes[from.act];
                    let (oh, oc) = fast.shapes[to.act];
                    (
                        4u8,
                        InferOp {
                            k: k as u32,
                            cin: c as u32,
                            in_base: bases[from.act] as u32,
                            in_w: ih as u32,
                            in_c: ic as u32,
                            in_off: from.off as u32,
                            out_base: bases[to.act] as u32,
                            out_w: oh as u32,
                            out_c: oc as u32,
                            out_off: to.off as u32,
                            items: (oh * oh * c) as u32,
                            ..Default::default()
                        },
                    )
                }
            };
            steps.push((kind, o.items as usize));
            ops.push(o);
        }
        let program: Vec<(u8, InferOp)> = steps[1..].iter().map(|s| s.0).zip(ops[1..].iter().copied()).collect();
        ops.push(InferOp::default());
        steps.push((3, r * r));
        // The teacher: per light input, program, accumulate; then one upsampling.
        let op_cap = ops.len().max(max_lights * (program.len() + 2) + 1);
        let mut op_bytes = vec![0u8; op_cap * OP_STRIDE as usize];
        for (i, o) in ops.iter().enumerate() {
            op_bytes[i * OP_STRIDE as usize..][..64].copy_from_slice(bytemuck::bytes_of(o));
        }
        let frame_data = InferFrame {
            res: r as u32,
            in_ch: spec.in_ch as u32,
            tex_ch: spec.tex_ch as u32,
            physics_base: spec.physics_base as u32,
            x_scale: 1.0,
            energy: 1.0,
            input_base: bases[INPUT] as u32,
            joint_base: bases[JOINT] as u32,
            output_base: bases[OUTPUT] as u32,
            input_c: fast.shapes[INPUT].1 as u32,
            slots: 1,
            acts_stride: total as u32,
            // The student reads the first `in_ch` feature planes of the tier's UV map.
            planes_stride: (crate::features::PLANES * full * full) as u32,
            colour_stride: (full * full) as u32,
            lut_base: fast.tex.len() as u32,
            pad: 0,
        };
        if fast.shapes[JOINT].1 != JOINT_IN {
            return Err(GpuError::Mismatch {
                what: "decoder joint channels",
                expected: JOINT_IN,
                got: fast.shapes[JOINT].1,
            });
        }
        if fast.shapes[OUTPUT].1 != 3 {
            return Err(GpuError::Mismatch {
                what: "decoder output channels",
                expected: 3,
                got: fast.shapes[OUTPUT].1,
            });
        }
        gpu.checked(|| {
            let opbuf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("infer ops"),
                size: op_bytes.len() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            gpu.queue.write_buffer(&opbuf, 0, &op_bytes);
            let frame = gpu.uniform("infer frame", &frame_data);
            let weights = gpu.upload("decoder weights", &wts);
            // Created zeroed: the borders stay zero (no pass writes them).
            let acts = gpu.storage("activations", (capacity * total * 4) as u64);
            gpu.queue.write_buffer(&acts, 0, bytemuck::cast_slice(&vec![0f32; capacity * total]));
            // The neural texture, then each hand's E(μ, r) table (the physics base of nets
            // that read the view-cosine plane).
            let mut tex_lut = fast.tex.clone();
            for (geom, _, _) in hands {
                tex_lut.extend_from_slice(geom.specular_albedo.table());
            }
            let tex = gpu.upload("neural texture", &tex_lut);
            // Materials and influences of every hand, back to back (slot `hand` picks); the
            // base the net was trained on (`TexelGeom::physics`).
            let view = fast.spec.in_ch > crate::features::VIEW_COS;
            let mats: Vec<super::physics_colour::TexelMaterial> = hands
                .iter()
                .flat_map(|(geom, _, _)| {
                    super::physics_colour::materials_of(
                        &geom.albedo,
                        &geom.roughness,
                        &geom.lobe,
                        &geom.spec_weight,
                        view,
                    )
                })
                .collect();
            let texel = gpu.upload("decoder materials", &mats);
            let inf: Vec<Influence> = hands
                .iter()
                .flat_map(|(_, skin, input)| {
                    skin.iter().zip(input.iter()).map(|(s, &input)| Influence {
                        joint: s.map(|(j, _)| j as u32),
                        weight: s.map(|(_, w)| w),
                        input,
                        pad: [0; 3],
                    })
                })
                .collect();
            let influences = gpu.upload("texel influences", &inf);
            let slot_buf = gpu.storage("decoder slots", (capacity * 960) as u64);
            let own = if io.is_none() {
                let n = full * full;
                Some((
                    gpu.storage("batch planes", (capacity * crate::features::PLANES * n * 4) as u64),
                    gpu.storage("batch colour", (capacity * n * 16) as u64),
                ))
            } else {
                None
            };
            let (planes, colour) = match (&io, &own) {
                (Some((p, c)), _) => (*p, *c),
                (None, Some((p, c))) => (p, c),
                (None, None) => unreachable!("one of the two"),
            };
            fn b(i: u32, buf: &wgpu::Buffer, size: Option<u64>) -> wgpu::BindGroupEntry<'_> {
                wgpu::BindGroupEntry {
                    binding: i,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: buf,
                        offset: 0,
                        size: size.and_then(wgpu::BufferSize::new),
                    }),
                }
            }
            let bind0 = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("infer 0"),
                layout: &k.layout0,
                entries: &[
                    b(0, &opbuf, Some(64)),
                    b(1, &frame, None),
                    b(2, &weights, None),
                    b(3, &acts, None),
                    b(4, planes, None),
                    b(5, colour, None),
                    b(6, &tex, None),
                    b(7, &texel, None),
                ],
            });
            let bind1 = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("infer 1"),
                layout: &k.layout1,
                entries: &[b(0, &influences, None), b(1, &slot_buf, None)],
            });
            GpuDecoder {
                acts,
                opbuf,
                program,
                low_base,
                op_cap,
                frame,
                slot_buf,
                capacity,
                batch_io: own,
                bind0,
                bind1,
                steps,
                frame_data,
                flops: fast.flops(),
            }
        })
    }

    /// Multiply-adds ×2 per decode.
    pub fn flops(&self) -> f64 {
        self.flops
    }

    /// Queue this frame's energy and pose (per-joint features).
    pub fn set(&mut self, gpu: &Gpu, energy: f32, joint_feats: &[[f32; JOINT_IN]]) {
        self.set_slots(gpu, &[InferSlot::new(0, energy, joint_feats)]);
    }

    /// Queue a batch: one slot per hand, in the order of the batch planes (at most
    /// `capacity`).
    pub fn set_slots(&mut self, gpu: &Gpu, slots: &[InferSlot]) {
        assert!(!slots.is_empty() && slots.len() <= self.capacity, "{} slots, room for {}", slots.len(), self.capacity);
        self.frame_data.slots = slots.len() as u32;
        gpu.queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(&self.frame_data));
        gpu.queue.write_buffer(&self.slot_buf, 0, bytemuck::cast_slice(slots));
    }

    /// The teacher's frame: its inputs are per unit irradiance (scale 1), its joint features
    /// this pose's.
    /// Where in `acts` the teacher's light sum sits and how long it is (floats): what a
    /// checkpoint saves and a resume restores.
    pub fn teacher_sum(&self) -> (usize, usize) {
        let r = self.frame_data.res as usize;
        (self.low_base, 3 * r * r)
    }

    pub fn set_teacher_frame(&mut self, gpu: &Gpu, joint_feats: &[[f32; JOINT_IN]]) {
        let mut s = InferSlot::new(0, 1.0, joint_feats);
        s.x_scale = 1.0;
        self.set_slots(gpu, &[s]);
    }

    /// The teacher: queue the program for `lights` lights of a frame (their planes at light
    /// slots 0.. of the shadow pass's output); `first` starts the sum, `last` upsamples it into
    /// the colour buffer. `full`: the tier's UV side.
    pub fn set_teacher_lights(&mut self, gpu: &Gpu, lights: usize, first: bool, last: bool, full: usize) {
        let r = self.frame_data.res as usize;
        let n = r * r;
        let mut ops = Vec::new();
        let mut steps = Vec::new();
        for l in 0..lights {
            ops.push(InferOp { in_base: (l * PLANES * n) as u32, ..Default::default() });
            steps.push((0u8, n));
            for &(kind, o) in &self.program {
                ops.push(o);
                steps.push((kind, o.items as usize));
            }
            ops.push(InferOp {
                in_base: (l * PLANES * n + 7 * n) as u32,
                out_base: self.low_base as u32,
                k: (first && l == 0) as u32,
                ..Default::default()
            });
            steps.push((5, n));
        }
        if last {
            ops.push(InferOp {
                in_base: self.low_base as u32,
                in_w: r as u32,
                out_w: full as u32,
                stride: (full / r) as u32,
                items: (full * full) as u32,
                ..Default::default()
            });
            steps.push((6, full * full));
        }
        assert!(ops.len() <= self.op_cap, "{} ops, room for {}", ops.len(), self.op_cap);
        let mut bytes = vec![0u8; ops.len() * OP_STRIDE as usize];
        for (i, o) in ops.iter().enumerate() {
            bytes[i * OP_STRIDE as usize..][..64].copy_from_slice(bytemuck::bytes_of(o));
        }
        gpu.queue.write_buffer(&self.opbuf, 0, &bytes);
        self.steps = steps;
    }

    pub fn record(&self, k: &InferKernels, pass: &mut wgpu::ComputePass<'_>) {
        pass.set_bind_group(1, &self.bind1, &[]);
        for (i, &(kind, items)) in self.steps.iter().enumerate() {
            let p = match kind {
                0 => &k.input,
                1 => &k.conv,
                2 => &k.upsample,
                4 => &k.pool,
                5 => &k.accumulate,
                6 => &k.upsample_full,
                _ => &k.output,
            };
            pass.set_pipeline(p);
            pass.set_bind_group(0, &self.bind0, &[(i as u64 * OP_STRIDE) as u32]);
            // Every slot of the batch in one dispatch (the teacher's sum: one slot).
            let slots = if kind >= 5 { 1 } else { self.frame_data.slots as usize };
            let g = groups(items * slots, 64);
            pass.dispatch_workgroups(g[0], g[1], g[2]);
        }
    }
}

pub const SOURCE: &str = include_str!("infer.wgsl");

#[cfg(test)]
mod tests {
    #[test]
    fn the_shader_blocks_as_many_output_channels_as_the_dispatch_counts() {
        let line = format!("const CONV_BLOCK: u32 = {}u;", super::CONV_BLOCK);
        assert!(super::SOURCE.contains(&line), "infer.wgsl must declare `{line}`");
    }
}
