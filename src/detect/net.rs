//! Runs a [`Model`]'s graph on the CPU: weights prepared once, every
//! tensor computed in order, each freed after its last reader.

use super::ops::{self, ConvWeights, Hwc};
use super::tflite::{Constant, Model, Op};
use crate::{Error, Result};
use std::path::Path;

/// What a node needs beyond its operator, prepared at load.
#[derive(Debug, Clone)]
enum Prepared {
    None,
    Conv(ConvWeights),
}

/// A model ready to run on the CPU.
#[derive(Debug, Clone)]
pub struct Net {
    /// The graph.
    pub model: Model,
    prepared: Vec<Prepared>,
    /// For each tensor, the last node that reads it (`usize::MAX`: an output or never read).
    last_use: Vec<usize>,
    /// Which nodes run (those some wanted output depends on).
    needed: Vec<bool>,
}

impl Net {
    /// Reads a `.tflite` file; an error names the file and what is wrong with it.
    pub fn load(path: &Path) -> Result<Net> {
        let bytes = std::fs::read(path).map_err(|e| Error::file(path, e.to_string()))?;
        Net::from_bytes(&bytes).map_err(|m| Error::file(path, m))
    }

    /// From the bytes of a `.tflite` file.
    pub fn from_bytes(bytes: &[u8]) -> std::result::Result<Net, String> {
        Net::new(Model::parse(bytes)?)
    }

    /// From a graph, checked as [`Model::parse`] checks it (e.g. one node of a real model's).
    pub fn new(model: Model) -> std::result::Result<Net, String> {
        model.check()?;
        let f32s = |i: usize| match model.constants.get(&i) {
            Some(Constant::F32(v)) => v.as_slice(),
            _ => &[],
        };
        let prepared = model
            .nodes
            .iter()
            .map(|n| match n.op {
                Op::Conv2d { .. } => Prepared::Conv(ConvWeights::from_ohwi(
                    f32s(n.inputs[1]),
                    &model.tensors[n.inputs[1]].shape,
                    f32s(n.inputs[2]),
                )),
                _ => Prepared::None,
            })
            .collect();
        let mut last_use = vec![usize::MAX; model.tensors.len()];
        for (k, n) in model.nodes.iter().enumerate() {
            for &i in &n.inputs {
                last_use[i] = k;
            }
        }
        for &o in &model.outputs {
            last_use[o] = usize::MAX;
        }
        let needed = vec![true; model.nodes.len()];
        Ok(Net { model, prepared, last_use, needed })
    }

    /// Computes only what the outputs but those numbered in `skip` need
    /// (e.g. the landmark model's segmentation mask); a skipped output comes back empty.
    pub fn skip_outputs(&mut self, skip: &[usize]) {
        let m = &self.model;
        let mut want = vec![false; m.tensors.len()];
        for (k, &o) in m.outputs.iter().enumerate() {
            want[o] = !skip.contains(&k);
        }
        for (k, n) in m.nodes.iter().enumerate().rev() {
            self.needed[k] = n.outputs.iter().any(|&o| want[o]);
            if self.needed[k] {
                for &i in &n.inputs {
                    want[i] = true;
                }
            }
        }
    }

    /// Which nodes run ([`Net::skip_outputs`]).
    pub fn needed(&self) -> &[bool] {
        &self.needed
    }

    /// The input's shape (NHWC).
    pub fn input_shape(&self) -> &[usize] {
        &self.model.tensors[self.model.inputs[0]].shape
    }

    /// Runs the graph on one input; the outputs in the model's order.
    pub fn run(&self, input: &[f32]) -> std::result::Result<Vec<Vec<f32>>, String> {
        let m = &self.model;
        let x0 = m.inputs[0];
        if input.len() != m.tensors[x0].len() {
            return Err(format!("an input of {} values where the model takes {:?}", input.len(), m.tensors[x0].shape));
        }
        let mut vals: Vec<Option<Vec<f32>>> = vec![None; m.tensors.len()];
        vals[x0] = Some(input.to_vec());
        for (k, n) in m.nodes.iter().enumerate() {
            if !self.needed[k] {
                continue;
            }
            let o = n.outputs[0];
            let os = &m.tensors[o].shape;
            let mut out = vec![0f32; m.tensors[o].len()];
            {
                let get = |i: usize| -> &[f32] {
                    match (&vals[i], m.constants.get(&i)) {
                        (Some(v), _) => v,
                        (None, Some(Constant::F32(v))) => v,
                        _ => &[],
                    }
                };
                let ints = |i: usize| -> &[i32] {
                    match m.constants.get(&i) {
                        Some(Constant::I32(v)) => v,
                        _ => &[],
                    }
                };
                let xs = &m.tensors[n.inputs[0]].shape;
                let x = get(n.inputs[0]);
                match (&n.op, &self.prepared[k]) {
                    (Op::Conv2d { window, act }, Prepared::Conv(w)) => {
                        ops::conv2d(x, Hwc::of(xs), w, window, *act, Hwc::of(os), &mut out)
                    }
                    (Op::DepthwiseConv2d { window, multiplier, act }, _) => {
                        let fs = &m.tensors[n.inputs[1]].shape;
                        ops::depthwise_conv2d(
                            x,
                            Hwc::of(xs),
                            get(n.inputs[1]),
                            (fs[1], fs[2]),
                            get(n.inputs[2]),
                            *multiplier,
                            window,
                            *act,
                            Hwc::of(os),
                            &mut out,
                        )
                    }
                    (Op::Add { act }, _) => ops::add(x, get(n.inputs[1]), *act, &mut out),
                    (Op::Pad, _) => ops::pad(x, Hwc::of(xs), ints(n.inputs[1]), Hwc::of(os), &mut out),
                    (Op::MaxPool2d { window, filter, act }, _) => {
                        ops::max_pool2d(x, Hwc::of(xs), *filter, window, *act, Hwc::of(os), &mut out)
                    }
                    (Op::ResizeBilinear { align_corners, half_pixel_centers }, _) => {
                        ops::resize_bilinear(x, Hwc::of(xs), *align_corners, *half_pixel_centers, Hwc::of(os), &mut out)
                    }
                    (Op::DepthToSpace { block }, _) => {
                        ops::depth_to_space(x, Hwc::of(xs), *block, Hwc::of(os), &mut out)
                    }
                    (Op::Reshape, _) => out.copy_from_slice(x),
                    (Op::Concatenation { axis, act }, _) => {
                        let ins: Vec<&[f32]> = n.inputs.iter().map(|&i| get(i)).collect();
                        let shapes: Vec<&[usize]> = n.inputs.iter().map(|&i| m.tensors[i].shape.as_slice()).collect();
                        ops::concatenation(&ins, &shapes, *axis, *act, &mut out)
                    }
                    (Op::Logistic, _) => ops::logistic(x, &mut out),
                    (op, _) => return Err(format!("{}: not prepared", op.name())),
                }
            }
            vals[o] = Some(out);
            for &i in &n.inputs {
                if self.last_use[i] == k {
                    vals[i] = None;
                }
            }
        }
        Ok(m.outputs.iter().map(|&o| vals[o].take().unwrap_or_default()).collect())
    }
}
