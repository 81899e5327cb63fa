//! Host side of `shaders/detect/*.wgsl`: a [`Net`]'s graph on the GPU, one
//! kernel per operator (CPU mirrors: [`crate::detect::ops`]). The weights
//! are uploaded once, every tensor the graph computes has its buffer and
//! every node its bind group, built once; a run is one upload, one command
//! buffer of dispatches in the graph's order, one readback of the outputs.

use super::{read_buffer, GpuContext};
use crate::detect::ops::Hwc;
use crate::detect::tflite::{window_out, Activation, Constant, Op};
use crate::detect::Net;
use crate::error::{Error, Result};
use bytemuck::{Pod, Zeroable};
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// Output pixels a convolution invocation computes. WGSL twin: `CONV_PIXELS` in `shaders/detect/conv2d.wgsl`.
pub const CONV_PIXELS: usize = 4;

/// Elements a workgroup (`@workgroup_size` of every detector kernel).
pub const WORKGROUP_SIZE: u32 = 64;

/// The kernels' parameters. WGSL twin: `OpParams` in `shaders/shared/tensor.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct OpParams {
    /// Input height, width, channels; unused.
    pub in_shape: [u32; 4],
    /// Output height, width, channels, elements.
    pub out_shape: [u32; 4],
    /// Kernel height, width; stride along the height, the width.
    pub kernel: [u32; 4],
    /// Dilation along the height, the width; padding before the first row, column.
    pub dilation_pad: [u32; 4],
    /// Activation, the operator's integer, its flags, channels padded before.
    pub extra: [u32; 4],
    /// Groups' elements per dispatch row (x groups × [`WORKGROUP_SIZE`]).
    pub grid: [u32; 4],
}

/// The activation codes the kernels take. WGSL twins: `ACT_*` in `shaders/shared/tensor.wgsl`.
pub const ACT_NONE: u32 = 0;
/// max(x, 0).
pub const ACT_RELU: u32 = 1;
/// clamp(x, −1, 1).
pub const ACT_RELU_N1_TO_1: u32 = 2;
/// clamp(x, 0, 6).
pub const ACT_RELU6: u32 = 3;

fn act_code(a: Activation) -> u32 {
    match a {
        Activation::None => ACT_NONE,
        Activation::Relu => ACT_RELU,
        Activation::ReluN1To1 => ACT_RELU_N1_TO_1,
        Activation::Relu6 => ACT_RELU6,
    }
}

/// The kernel files, by operator.
const KERNELS: [&str; 9] = [
    "detect/conv2d.wgsl",
    "detect/depthwise_conv2d.wgsl",
    "detect/add.wgsl",
    "detect/pad.wgsl",
    "detect/max_pool2d.wgsl",
    "detect/resize_bilinear.wgsl",
    "detect/depth_to_space.wgsl",
    "detect/concat_part.wgsl",
    "detect/logistic.wgsl",
];

/// One step of a run.
enum Step {
    /// A dispatch of `groups` (x, y) with its bind group.
    Dispatch { kernel: usize, bind: wgpu::BindGroup, groups: (u32, u32) },
    /// A copy (RESHAPE): bytes from one tensor's buffer to another's.
    Copy { from: usize, to: usize, bytes: u64 },
}

/// A [`Net`] on the GPU.
pub struct GpuNet {
    pipelines: Vec<wgpu::ComputePipeline>,
    /// Each tensor's buffer (constants and computed ones), by tensor index.
    buffers: Vec<Option<wgpu::Buffer>>,
    steps: Vec<Step>,
    input: usize,
    /// The outputs: tensor index, elements, its readback buffer (`None`: skipped by the net).
    outputs: Vec<(usize, usize, Option<wgpu::Buffer>)>,
}

/// Dispatch groups for `n` elements: (x, y) within the per-dimension limit.
fn groups_for(n: usize, max: u32) -> (u32, u32) {
    let g = (n as u32).div_ceil(WORKGROUP_SIZE).max(1);
    if g <= max {
        (g, 1)
    } else {
        (max, g.div_ceil(max))
    }
}

impl GpuNet {
    /// Builds the pipelines, uploads the weights and lays out every tensor and step.
    pub fn new(ctx: &GpuContext, net: &Net) -> Result<GpuNet> {
        let dev = &ctx.device;
        let m = &net.model;
        ctx.scoped("building the detector's kernels", || -> Result<GpuNet> {
            let mut pipelines = Vec::new();
            let mut layouts = Vec::new();
            for k in KERNELS {
                let (p, l) = super::compute_pipeline(dev, k, &[])?;
                pipelines.push(p);
                layouts.push(l);
            }
            let needed = net.needed();
            let used: Vec<bool> = {
                let mut u = vec![false; m.tensors.len()];
                for (_, n) in m.nodes.iter().enumerate().filter(|(k, _)| needed[*k]) {
                    for &i in n.inputs.iter().chain(&n.outputs) {
                        u[i] = true;
                    }
                }
                for &i in &m.inputs {
                    u[i] = true;
                }
                u
            };
            // The convolutions' filters as the kernel reads them, [kh][kw][in][out in fours], and their biases in fours.
            let mut rearranged: HashMap<usize, Vec<f32>> = HashMap::new();
            for n in m.nodes.iter().filter(|n| matches!(n.op, Op::Conv2d { .. })) {
                if let (Some(Constant::F32(f)), Some(Constant::F32(b))) =
                    (m.constants.get(&n.inputs[1]), m.constants.get(&n.inputs[2]))
                {
                    let s = &m.tensors[n.inputs[1]].shape;
                    let (co, kh, kw, ci) = (s[0], s[1], s[2], s[3]);
                    let c4 = co.div_ceil(4) * 4;
                    let mut w = vec![0f32; kh * kw * ci * c4];
                    for o in 0..co {
                        for t in 0..kh * kw {
                            for i in 0..ci {
                                w[(t * ci + i) * c4 + o] = f[(o * kh * kw + t) * ci + i];
                            }
                        }
                    }
                    rearranged.insert(n.inputs[1], w);
                    let mut bb = vec![0f32; c4];
                    bb[..co].copy_from_slice(b);
                    rearranged.insert(n.inputs[2], bb);
                }
            }
            let mut buffers: Vec<Option<wgpu::Buffer>> = Vec::with_capacity(m.tensors.len());
            for (i, t) in m.tensors.iter().enumerate() {
                if !used[i] {
                    buffers.push(None);
                    continue;
                }
                let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
                let b = match m.constants.get(&i) {
                    Some(Constant::F32(v)) => {
                        let v = rearranged.get(&i).unwrap_or(v);
                        dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some(&t.name),
                            contents: bytemuck::cast_slice(if v.is_empty() { &[0f32][..] } else { v }),
                            usage,
                        })
                    }
                    Some(Constant::I32(_)) => {
                        // Shapes, paddings and sizes: read by the host, never by a kernel.
                        buffers.push(None);
                        continue;
                    }
                    None => dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(&t.name),
                        size: (t.len().max(1) * 4) as u64,
                        usage,
                        mapped_at_creation: false,
                    }),
                };
                buffers.push(Some(b));
            }
            let max = dev.limits().max_compute_workgroups_per_dimension;
            let buf = |i: usize| -> Result<&wgpu::Buffer> {
                buffers[i].as_ref().ok_or_else(|| Error::Gpu(format!("tensor {} has no buffer", m.tensors[i].name)))
            };
            let mut steps = Vec::new();
            for (k, n) in m.nodes.iter().enumerate() {
                if !needed[k] {
                    continue;
                }
                let o = n.outputs[0];
                let os = &m.tensors[o].shape;
                let xs = &m.tensors[n.inputs[0]].shape;
                let count = m.tensors[o].len();
                let hwc =
                    |s: &[usize]| if s.len() == 4 { Hwc::of(s) } else { Hwc { h: 1, w: 1, c: s.iter().product() } };
                let (xi, oi) = (hwc(xs), hwc(os));
                let mut p = OpParams::zeroed();
                p.in_shape = [xi.h as u32, xi.w as u32, xi.c as u32, 0];
                p.out_shape = [oi.h as u32, oi.w as u32, oi.c as u32, count as u32];
                let ints = |j: usize| match m.constants.get(&n.inputs[j]) {
                    Some(Constant::I32(v)) => v.clone(),
                    _ => Vec::new(),
                };
                // A dispatch of one invocation per `out_shape[3]` element (or block), its grid derived from that.
                let bind = |kernel: usize, p: &OpParams, ins: &[usize], out: usize| -> Result<Step> {
                    let groups = groups_for(p.out_shape[3] as usize, max);
                    let p = OpParams { grid: [groups.0 * WORKGROUP_SIZE, 0, 0, 0], ..*p };
                    let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("op params"),
                        contents: bytemuck::bytes_of(&p),
                        usage: wgpu::BufferUsages::UNIFORM,
                    });
                    let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() }];
                    for (j, &i) in ins.iter().enumerate() {
                        entries.push(wgpu::BindGroupEntry {
                            binding: 1 + j as u32,
                            resource: buf(i)?.as_entire_binding(),
                        });
                    }
                    entries.push(wgpu::BindGroupEntry {
                        binding: 1 + ins.len() as u32,
                        resource: buf(out)?.as_entire_binding(),
                    });
                    let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some(KERNELS[kernel]),
                        layout: &layouts[kernel],
                        entries: &entries,
                    });
                    Ok(Step::Dispatch { kernel, bind, groups })
                };
                let window = |w: &crate::detect::tflite::Window, k: (usize, usize), p: &mut OpParams| {
                    let (_, py) = window_out(xi.h, k.0, w.stride.0, w.dilation.0, w.padding);
                    let (_, px) = window_out(xi.w, k.1, w.stride.1, w.dilation.1, w.padding);
                    p.kernel = [k.0 as u32, k.1 as u32, w.stride.0 as u32, w.stride.1 as u32];
                    p.dilation_pad = [w.dilation.0 as u32, w.dilation.1 as u32, py as u32, px as u32];
                };
                match &n.op {
                    Op::Conv2d { window: w, act } => {
                        let fs = &m.tensors[n.inputs[1]].shape;
                        window(w, (fs[1], fs[2]), &mut p);
                        let c4 = oi.c.div_ceil(4);
                        let nb = oi.w.div_ceil(CONV_PIXELS);
                        p.extra = [act_code(*act), c4 as u32, nb as u32, 0];
                        // One invocation per CONV_PIXELS pixels of a row and four channels.
                        let quads = oi.h * nb * c4;
                        let mut q = p;
                        q.out_shape[3] = quads as u32;
                        steps.push(bind(0, &q, &n.inputs[..3], o)?);
                    }
                    Op::DepthwiseConv2d { window: w, multiplier, act } => {
                        let fs = &m.tensors[n.inputs[1]].shape;
                        window(w, (fs[1], fs[2]), &mut p);
                        p.extra = [act_code(*act), *multiplier as u32, 0, 0];
                        steps.push(bind(1, &p, &n.inputs[..3], o)?);
                    }
                    Op::Add { act } => {
                        p.extra[0] = act_code(*act);
                        steps.push(bind(2, &p, &n.inputs[..2], o)?);
                    }
                    Op::Pad => {
                        let pads = ints(1);
                        p.dilation_pad = [1, 1, pads[2] as u32, pads[4] as u32];
                        p.extra[3] = pads[6] as u32;
                        steps.push(bind(3, &p, &n.inputs[..1], o)?);
                    }
                    Op::MaxPool2d { window: w, filter, act } => {
                        window(w, *filter, &mut p);
                        p.extra[0] = act_code(*act);
                        steps.push(bind(4, &p, &n.inputs[..1], o)?);
                    }
                    Op::ResizeBilinear { align_corners, half_pixel_centers } => {
                        p.extra[2] = *align_corners as u32 | ((*half_pixel_centers as u32) << 1);
                        steps.push(bind(5, &p, &n.inputs[..1], o)?);
                    }
                    Op::DepthToSpace { block } => {
                        p.extra[1] = *block as u32;
                        steps.push(bind(6, &p, &n.inputs[..1], o)?);
                    }
                    Op::Reshape => steps.push(Step::Copy { from: n.inputs[0], to: o, bytes: (count * 4) as u64 }),
                    Op::Concatenation { axis, act } => {
                        let inner: usize = os[axis + 1..].iter().product();
                        let outer: usize = os[..*axis].iter().product();
                        let total = os[*axis] * inner;
                        let mut off = 0;
                        for &i in &n.inputs {
                            let len = m.tensors[i].shape[*axis] * inner;
                            let mut q = p;
                            q.in_shape = [outer as u32, len as u32, 0, 0];
                            q.out_shape = [0, total as u32, 0, (outer * len) as u32];
                            q.extra = [act_code(*act), off as u32, 0, 0];
                            steps.push(bind(7, &q, &[i], o)?);
                            off += len;
                        }
                    }
                    Op::Logistic => steps.push(bind(8, &p, &n.inputs[..1], o)?),
                }
            }
            let outputs = m
                .outputs
                .iter()
                .map(|&o| {
                    let n = m.tensors[o].len();
                    let rb = buffers[o].as_ref().map(|_| {
                        dev.create_buffer(&wgpu::BufferDescriptor {
                            label: Some("detector readback"),
                            size: (n.max(1) * 4) as u64,
                            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                            mapped_at_creation: false,
                        })
                    });
                    (o, n, rb)
                })
                .collect();
            Ok(GpuNet { pipelines, buffers, steps, input: m.inputs[0], outputs })
        })?
    }

    /// Runs the graph on one input; the outputs in the model's order (an output the net skips comes back empty).
    pub fn run(&self, ctx: &GpuContext, input: &[f32]) -> Result<Vec<Vec<f32>>> {
        let inb = self.buffers[self.input].as_ref().ok_or_else(|| Error::Gpu("the input has no buffer".into()))?;
        if (input.len() * 4) as u64 != inb.size() {
            return Err(Error::Gpu(format!(
                "an input of {} values where the model takes {}",
                input.len(),
                inb.size() / 4
            )));
        }
        ctx.scoped("the detector's dispatches", || {
            ctx.queue.write_buffer(inb, 0, bytemuck::cast_slice(input));
            let mut enc =
                ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("detector") });
            for s in &self.steps {
                match s {
                    Step::Dispatch { kernel, bind, groups } => {
                        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                            label: Some(KERNELS[*kernel]),
                            timestamp_writes: None,
                        });
                        pass.set_pipeline(&self.pipelines[*kernel]);
                        pass.set_bind_group(0, bind, &[]);
                        pass.dispatch_workgroups(groups.0, groups.1, 1);
                    }
                    Step::Copy { from, to, bytes } => {
                        if let (Some(a), Some(b)) = (&self.buffers[*from], &self.buffers[*to]) {
                            enc.copy_buffer_to_buffer(a, 0, b, 0, *bytes);
                        }
                    }
                }
            }
            for (o, n, rb) in &self.outputs {
                if let (Some(src), Some(rb)) = (&self.buffers[*o], rb) {
                    enc.copy_buffer_to_buffer(src, 0, rb, 0, (*n * 4) as u64);
                }
            }
            ctx.queue.submit([enc.finish()]);
        })?;
        self.outputs
            .iter()
            .map(|(_, n, rb)| match rb {
                Some(rb) => read_buffer::<f32>(ctx, rb, *n),
                None => Ok(Vec::new()),
            })
            .collect()
    }
}
