//! A reader of TensorFlow Lite models (`.tflite`, the FlatBuffers schema
//! `tensorflow/lite/schema/schema.fbs`), for the operators the BlazePose
//! models use. Constant tensors are decoded once at load: float16 weights
//! dequantised to float32, sparse ones densified (TFLite's sparsity: a
//! traversal order over the dimensions, each dense or compressed-sparse-row,
//! optionally in blocks), and every `DEQUANTIZE` or `DENSIFY` of a constant
//! folded away; what remains is a graph of float32 operators. Anything else
//! — a quantised activation, an operator not implemented here — is an error
//! naming it.

use super::flatbuf::{FbResult, Table};
use std::collections::HashMap;

/// A fused activation of a TFLite operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// None.
    None,
    /// max(x, 0).
    Relu,
    /// clamp(x, −1, 1).
    ReluN1To1,
    /// clamp(x, 0, 6).
    Relu6,
}

impl Activation {
    fn from_code(code: u8) -> FbResult<Activation> {
        Ok(match code {
            0 => Activation::None,
            1 => Activation::Relu,
            2 => Activation::ReluN1To1,
            3 => Activation::Relu6,
            c => return Err(format!("fused activation {c} is not supported")),
        })
    }

    /// Applies it to a value.
    #[inline]
    pub fn apply(self, x: f32) -> f32 {
        match self {
            Activation::None => x,
            Activation::Relu => x.max(0.0),
            Activation::ReluN1To1 => x.clamp(-1.0, 1.0),
            Activation::Relu6 => x.clamp(0.0, 6.0),
        }
    }
}

/// SAME or VALID padding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Padding {
    /// The output ⌈in / stride⌉, the input padded evenly (the extra at the end).
    Same,
    /// No padding.
    Valid,
}

/// A 2D window's geometry (convolutions and pooling).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// SAME or VALID.
    pub padding: Padding,
    /// Strides (height, width).
    pub stride: (usize, usize),
    /// Dilation (height, width).
    pub dilation: (usize, usize),
}

/// An operator of the float graph.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    /// CONV_2D: input NHWC, filter `[out, kh, kw, in]`, bias `[out]`.
    Conv2d { window: Window, act: Activation },
    /// DEPTHWISE_CONV_2D: filter [1, kh, kw, in × multiplier], bias.
    DepthwiseConv2d { window: Window, multiplier: usize, act: Activation },
    /// ADD of two tensors of one shape.
    Add { act: Activation },
    /// PAD with zeros, the paddings a constant [rank, 2].
    Pad,
    /// MAX_POOL_2D.
    MaxPool2d { window: Window, filter: (usize, usize), act: Activation },
    /// RESIZE_BILINEAR to the constant size [h, w].
    ResizeBilinear { align_corners: bool, half_pixel_centers: bool },
    /// DEPTH_TO_SPACE.
    DepthToSpace { block: usize },
    /// RESHAPE (the output tensor's shape; the data unchanged).
    Reshape,
    /// CONCATENATION along an axis.
    Concatenation { axis: usize, act: Activation },
    /// LOGISTIC (the sigmoid).
    Logistic,
}

impl Op {
    /// The operator's TFLite name.
    pub fn name(&self) -> &'static str {
        match self {
            Op::Conv2d { .. } => "CONV_2D",
            Op::DepthwiseConv2d { .. } => "DEPTHWISE_CONV_2D",
            Op::Add { .. } => "ADD",
            Op::Pad => "PAD",
            Op::MaxPool2d { .. } => "MAX_POOL_2D",
            Op::ResizeBilinear { .. } => "RESIZE_BILINEAR",
            Op::DepthToSpace { .. } => "DEPTH_TO_SPACE",
            Op::Reshape => "RESHAPE",
            Op::Concatenation { .. } => "CONCATENATION",
            Op::Logistic => "LOGISTIC",
        }
    }
}

/// A node of the graph: an operator, its input and output tensors.
#[derive(Debug, Clone)]
pub struct Node {
    /// The operator.
    pub op: Op,
    /// Input tensor indices.
    pub inputs: Vec<usize>,
    /// Output tensor indices.
    pub outputs: Vec<usize>,
}

/// A tensor's description.
#[derive(Debug, Clone)]
pub struct TensorInfo {
    /// Its name in the file.
    pub name: String,
    /// Its shape.
    pub shape: Vec<usize>,
    /// Its TFLite type code (0: float32).
    pub dtype: u8,
}

impl TensorInfo {
    /// The number of elements.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether it has no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A constant tensor's values.
#[derive(Debug, Clone)]
pub enum Constant {
    /// Float values (float32, or float16 dequantised).
    F32(Vec<f32>),
    /// Integer values (shapes, paddings, sizes).
    I32(Vec<i32>),
}

/// A float graph read from a `.tflite` file.
#[derive(Debug, Clone)]
pub struct Model {
    /// Every tensor of the (first) subgraph.
    pub tensors: Vec<TensorInfo>,
    /// The constants by tensor index.
    pub constants: HashMap<usize, Constant>,
    /// The operators in execution order (constant folding done).
    pub nodes: Vec<Node>,
    /// The graph's inputs.
    pub inputs: Vec<usize>,
    /// The graph's outputs.
    pub outputs: Vec<usize>,
}

const OP_ADD: i32 = 0;
const OP_CONCATENATION: i32 = 2;
const OP_CONV_2D: i32 = 3;
const OP_DEPTHWISE_CONV_2D: i32 = 4;
const OP_DEPTH_TO_SPACE: i32 = 5;
const OP_DEQUANTIZE: i32 = 6;
const OP_LOGISTIC: i32 = 14;
const OP_MAX_POOL_2D: i32 = 17;
const OP_RESHAPE: i32 = 22;
const OP_RESIZE_BILINEAR: i32 = 23;
const OP_PAD: i32 = 34;
const OP_DENSIFY: i32 = 124;

/// A builtin operator's name for messages (those this reader knows of; others by number).
fn builtin_name(code: i32) -> String {
    let known = [
        (0, "ADD"),
        (1, "AVERAGE_POOL_2D"),
        (2, "CONCATENATION"),
        (3, "CONV_2D"),
        (4, "DEPTHWISE_CONV_2D"),
        (5, "DEPTH_TO_SPACE"),
        (6, "DEQUANTIZE"),
        (9, "FULLY_CONNECTED"),
        (14, "LOGISTIC"),
        (17, "MAX_POOL_2D"),
        (18, "MUL"),
        (19, "RELU"),
        (21, "RELU6"),
        (22, "RESHAPE"),
        (23, "RESIZE_BILINEAR"),
        (25, "SOFTMAX"),
        (28, "TANH"),
        (32, "CUSTOM"),
        (34, "PAD"),
        (39, "TRANSPOSE"),
        (40, "MEAN"),
        (41, "SUB"),
        (54, "PRELU"),
        (60, "PADV2"),
        (97, "RESIZE_NEAREST_NEIGHBOR"),
        (124, "DENSIFY"),
    ];
    known.iter().find(|(c, _)| *c == code).map_or(format!("builtin operator {code}"), |(_, n)| n.to_string())
}

/// The largest tensor this reader accepts, elements (a guard against a corrupt shape).
const MAX_TENSOR_ELEMENTS: usize = 1 << 28;

fn f16_to_f32(h: u16) -> f32 {
    let sign = ((h >> 15) as u32) << 31;
    let exp = ((h >> 10) & 0x1f) as u32;
    let frac = (h & 0x3ff) as u32;
    let bits = match (exp, frac) {
        (0, 0) => sign,
        (0, f) => {
            // Subnormal: normalise.
            let mut e = 127 - 15 + 1;
            let mut f = f;
            while f & 0x400 == 0 {
                f <<= 1;
                e -= 1;
            }
            sign | ((e as u32) << 23) | ((f & 0x3ff) << 13)
        }
        (0x1f, f) => sign | 0x7f80_0000 | (f << 13),
        (e, f) => sign | ((e + 127 - 15) << 23) | (f << 13),
    };
    f32::from_bits(bits)
}

/// A sparse constant as the file stores it.
struct Sparse {
    traversal_order: Vec<usize>,
    block_map: Vec<usize>,
    /// Per traversal level: `None` dense (with its size), or CSR segments and indices.
    levels: Vec<Level>,
}

enum Level {
    Dense(usize),
    Csr { segments: Vec<usize>, indices: Vec<usize> },
}

fn index_vector(t: Option<Table>, kind: u8) -> FbResult<Vec<usize>> {
    let t = t.ok_or("a sparse dimension without its index vector")?;
    let v = t.vector(0)?.ok_or("an empty sparse index vector")?;
    Ok(match kind {
        1 => v.i32s()?.into_iter().map(|x| x.max(0) as usize).collect(),
        2 => v.u16s()?.into_iter().map(|x| x as usize).collect(),
        3 => v.bytes()?.iter().map(|&x| x as usize).collect(),
        k => return Err(format!("sparse index vector type {k}")),
    })
}

fn read_sparsity(t: Table) -> FbResult<Sparse> {
    let to_usize = |v: Vec<i32>| -> FbResult<Vec<usize>> {
        v.into_iter().map(|x| usize::try_from(x).map_err(|_| format!("negative sparsity index {x}"))).collect()
    };
    let traversal_order = to_usize(t.i32s(0)?)?;
    let block_map = to_usize(t.i32s(1)?)?;
    let mut levels = Vec::new();
    for d in t.tables(2)? {
        let format = d.u8(0, 0)?;
        if format == 0 {
            levels.push(Level::Dense(d.i32(1, 0)?.max(0) as usize));
        } else {
            let segments = index_vector(d.table(3)?, d.u8(2, 0)?)?;
            let indices = index_vector(d.table(5)?, d.u8(4, 0)?)?;
            levels.push(Level::Csr { segments, indices });
        }
    }
    if levels.len() != traversal_order.len() {
        return Err("sparsity: the dimension metadata and the traversal order differ in length".into());
    }
    Ok(Sparse { traversal_order, block_map, levels })
}

/// Densifies `values` (stored in traversal order) into a tensor of `shape`.
fn densify<T: Copy + Default>(values: &[T], shape: &[usize], sp: &Sparse) -> FbResult<Vec<T>> {
    let rank = shape.len();
    let k = sp.block_map.len();
    if sp.traversal_order.len() != rank + k || sp.traversal_order.iter().any(|&d| d >= rank + k) {
        return Err("sparsity: a traversal order that does not fit the shape".into());
    }
    // The block size of each original dimension (1 where not blocked).
    let mut block = vec![1usize; rank];
    for (j, &d) in sp.block_map.iter().enumerate() {
        if d >= rank {
            return Err("sparsity: a block map past the shape".into());
        }
        let level = sp.traversal_order.iter().position(|&t| t == rank + j).unwrap();
        match sp.levels[level] {
            Level::Dense(n) if n > 0 => block[d] = n,
            _ => return Err("sparsity: a block dimension that is not dense".into()),
        }
    }
    let n: usize = shape.iter().product();
    let mut out = vec![T::default(); n];
    let mut idx = vec![0usize; rank + k];
    let mut next = 0usize;
    struct Walk<'a, T> {
        values: &'a [T],
        shape: &'a [usize],
        sp: &'a Sparse,
        block: &'a [usize],
        out: &'a mut [T],
    }
    fn walk<T: Copy>(w: &mut Walk<T>, idx: &mut [usize], level: usize, prev: usize, next: &mut usize) -> FbResult<()> {
        let rank = w.shape.len();
        if level == w.sp.levels.len() {
            let mut flat = 0usize;
            for d in 0..rank {
                let mut i = idx[d] * w.block[d];
                if let Some(j) = w.sp.block_map.iter().position(|&b| b == d) {
                    i += idx[rank + j];
                }
                if i >= w.shape[d] {
                    return Err("sparsity: an index past the shape".into());
                }
                flat = flat * w.shape[d] + i;
            }
            let v = *w.values.get(*next).ok_or("sparsity: fewer values than indices")?;
            w.out[flat] = v;
            *next += 1;
            return Ok(());
        }
        let dim = w.sp.traversal_order[level];
        match &w.sp.levels[level] {
            Level::Dense(size) => {
                for i in 0..*size {
                    idx[dim] = i;
                    walk(w, idx, level + 1, prev * size + i, next)?;
                }
            }
            Level::Csr { segments, indices } => {
                let (a, b) = match (segments.get(prev), segments.get(prev + 1)) {
                    (Some(&a), Some(&b)) if a <= b && b <= indices.len() => (a, b),
                    _ => return Err("sparsity: a segment past its indices".into()),
                };
                for (i, &ix) in indices.iter().enumerate().take(b).skip(a) {
                    idx[dim] = ix;
                    walk(w, idx, level + 1, i, next)?;
                }
            }
        }
        Ok(())
    }
    let mut w = Walk { values, shape, sp, block: &block, out: &mut out };
    walk(&mut w, &mut idx, 0, 0, &mut next)?;
    Ok(out)
}

/// Raw constant data of a tensor, before folding.
enum Raw {
    F32(Vec<f32>),
    F16(Vec<u16>),
    I32(Vec<i32>),
}

impl Model {
    /// Reads a model from the bytes of a `.tflite` file.
    pub fn parse(bytes: &[u8]) -> FbResult<Model> {
        if bytes.len() < 8 || &bytes[4..8] != b"TFL3" {
            return Err("not a TensorFlow Lite model (no TFL3 identifier)".into());
        }
        let root = Table::root(bytes)?;
        let codes: Vec<i32> =
            root.tables(1)?.iter().map(|c| Ok((c.u8(0, 0)? as i32).max(c.i32(3, 0)?))).collect::<FbResult<_>>()?;
        let buffers = root.tables(4)?;
        let subgraphs = root.tables(2)?;
        let g = subgraphs.first().ok_or("the model has no subgraph")?;
        let mut tensors = Vec::new();
        let mut raw: HashMap<usize, Raw> = HashMap::new();
        let mut sparse: HashMap<usize, Sparse> = HashMap::new();
        for (i, t) in g.tables(0)?.iter().enumerate() {
            let name = t.string(3)?.unwrap_or_default();
            let shape: Vec<usize> = t
                .i32s(0)?
                .into_iter()
                .map(|d| usize::try_from(d).map_err(|_| format!("tensor {name}: a dimension of {d}")))
                .collect::<FbResult<_>>()?;
            let n = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).filter(|&n| n <= MAX_TENSOR_ELEMENTS);
            let n = n.ok_or_else(|| format!("tensor {name}: a shape of {shape:?} is too large"))?;
            let dtype = t.u8(1, 0)?;
            let buf = t.u32(2, 0)? as usize;
            let data: &[u8] = if buf == 0 {
                &[]
            } else {
                let b = buffers.get(buf).ok_or_else(|| format!("tensor {name}: buffer {buf} does not exist"))?;
                match b.vector(0)? {
                    Some(v) => v.bytes()?,
                    None => {
                        let (off, size) = (b.u64(1, 0)? as usize, b.u64(2, 0)? as usize);
                        if off > 1 {
                            off.checked_add(size)
                                .and_then(|e| bytes.get(off..e))
                                .ok_or_else(|| format!("tensor {name}: its data lies past the end of the file"))?
                        } else {
                            &[]
                        }
                    }
                }
            };
            let sp = t.table(6)?.map(read_sparsity).transpose()?;
            if !data.is_empty() {
                let count = if sp.is_some() { None } else { Some(n) };
                let r = match dtype {
                    0 => Raw::F32(
                        le_words(data, 4, count, &name)?.map(|w| f32::from_le_bytes(w.try_into().unwrap())).collect(),
                    ),
                    1 => Raw::F16(
                        le_words(data, 2, count, &name)?.map(|w| u16::from_le_bytes(w.try_into().unwrap())).collect(),
                    ),
                    2 => Raw::I32(
                        le_words(data, 4, count, &name)?.map(|w| i32::from_le_bytes(w.try_into().unwrap())).collect(),
                    ),
                    d => return Err(format!("tensor {name}: type {} is not supported", dtype_name(d))),
                };
                raw.insert(i, r);
            }
            if let Some(s) = sp {
                sparse.insert(i, s);
            }
            tensors.push(TensorInfo { name, shape, dtype });
        }
        let index = |v: Vec<i32>, what: &str| -> FbResult<Vec<usize>> {
            v.into_iter()
                .map(|x| {
                    usize::try_from(x)
                        .ok()
                        .filter(|&x| x < tensors.len())
                        .ok_or(format!("{what}: tensor {x} does not exist"))
                })
                .collect()
        };
        let inputs = index(g.i32s(1)?, "the graph's inputs")?;
        let outputs = index(g.i32s(2)?, "the graph's outputs")?;
        let mut constants: HashMap<usize, Constant> = HashMap::new();
        let mut nodes = Vec::new();
        // The constants as they are (sparse ones densified where they are not folded below).
        let mut folded: HashMap<usize, Raw> = HashMap::new();
        for (i, r) in raw {
            let r = match sparse.get(&i) {
                Some(sp) => {
                    let shape = &tensors[i].shape;
                    match r {
                        Raw::F32(v) => Raw::F32(densify(&v, shape, sp)?),
                        Raw::F16(v) => Raw::F16(densify(&v, shape, sp)?),
                        Raw::I32(v) => Raw::I32(densify(&v, shape, sp)?),
                    }
                }
                None => r,
            };
            folded.insert(i, r);
        }
        for op in g.tables(3)? {
            let ci = op.u32(0, 0)? as usize;
            let code = *codes
                .get(ci)
                .ok_or_else(|| format!("an operator with code index {ci}, past the {} codes", codes.len()))?;
            let ins = op.i32s(1)?;
            let ins: Vec<usize> = ins
                .into_iter()
                .filter(|&x| x >= 0)
                .map(|x| {
                    usize::try_from(x)
                        .ok()
                        .filter(|&x| x < tensors.len())
                        .ok_or(format!("{}: tensor {x} does not exist", builtin_name(code)))
                })
                .collect::<FbResult<_>>()?;
            let outs = index(op.i32s(2)?, &builtin_name(code))?;
            let opts = op.table(4)?;
            let o = |id: usize, d: i32| -> FbResult<i32> { opts.map_or(Ok(d), |t| t.i32(id, d)) };
            let ob = |id: usize| -> FbResult<u8> { opts.map_or(Ok(0), |t| t.u8(id, 0)) };
            let pos = |v: i32, what: &str| -> FbResult<usize> {
                usize::try_from(v)
                    .ok()
                    .filter(|&v| (1..=64).contains(&v))
                    .ok_or(format!("{}: a {what} of {v}", builtin_name(code)))
            };
            let padding =
                |id: usize| -> FbResult<Padding> { Ok(if ob(id)? == 1 { Padding::Valid } else { Padding::Same }) };
            let node_op = match code {
                OP_DEQUANTIZE | OP_DENSIFY => {
                    // Constant folding: float16 to float32, sparse to dense (done above).
                    let (&i, &o) = match (ins.first(), outs.first()) {
                        (Some(i), Some(o)) => (i, o),
                        _ => return Err(format!("{}: without its tensors", builtin_name(code))),
                    };
                    let v = folded.get(&i).ok_or_else(|| {
                        format!("{} of a computed tensor ({}) is not supported", builtin_name(code), tensors[i].name)
                    })?;
                    let v = match (code, v) {
                        (OP_DEQUANTIZE, Raw::F16(h)) => Raw::F32(h.iter().map(|&h| f16_to_f32(h)).collect()),
                        (OP_DEQUANTIZE, Raw::F32(f)) => Raw::F32(f.clone()),
                        (OP_DENSIFY, Raw::F16(h)) => Raw::F16(h.clone()),
                        (OP_DENSIFY, Raw::F32(f)) => Raw::F32(f.clone()),
                        _ => return Err(format!("{} of an integer tensor is not supported", builtin_name(code))),
                    };
                    folded.insert(o, v);
                    continue;
                }
                OP_CONV_2D => Op::Conv2d {
                    window: Window {
                        padding: padding(0)?,
                        stride: (pos(o(2, 1)?, "stride")?, pos(o(1, 1)?, "stride")?),
                        dilation: (pos(o(5, 1)?, "dilation")?, pos(o(4, 1)?, "dilation")?),
                    },
                    act: Activation::from_code(ob(3)?)?,
                },
                OP_DEPTHWISE_CONV_2D => Op::DepthwiseConv2d {
                    window: Window {
                        padding: padding(0)?,
                        stride: (pos(o(2, 1)?, "stride")?, pos(o(1, 1)?, "stride")?),
                        dilation: (pos(o(6, 1)?, "dilation")?, pos(o(5, 1)?, "dilation")?),
                    },
                    multiplier: pos(o(3, 1)?.max(1), "depth multiplier")?,
                    act: Activation::from_code(ob(4)?)?,
                },
                OP_ADD => Op::Add { act: Activation::from_code(ob(0)?)? },
                OP_PAD => Op::Pad,
                OP_MAX_POOL_2D => Op::MaxPool2d {
                    window: Window {
                        padding: padding(0)?,
                        stride: (pos(o(2, 1)?, "stride")?, pos(o(1, 1)?, "stride")?),
                        dilation: (1, 1),
                    },
                    filter: (pos(o(4, 1)?, "filter size")?, pos(o(3, 1)?, "filter size")?),
                    act: Activation::from_code(ob(5)?)?,
                },
                OP_RESIZE_BILINEAR => {
                    Op::ResizeBilinear { align_corners: ob(2)? != 0, half_pixel_centers: ob(3)? != 0 }
                }
                OP_DEPTH_TO_SPACE => Op::DepthToSpace { block: pos(o(0, 0)?, "block size")? },
                OP_RESHAPE => Op::Reshape,
                OP_CONCATENATION => {
                    let rank = outs.first().map_or(0, |&o| tensors[o].shape.len()) as i32;
                    let a = o(0, 0)?;
                    let axis = if a < 0 { a + rank } else { a };
                    if axis < 0 || axis >= rank.max(1) {
                        return Err(format!("CONCATENATION: an axis of {a} for rank {rank}"));
                    }
                    Op::Concatenation { axis: axis as usize, act: Activation::from_code(ob(1)?)? }
                }
                OP_LOGISTIC => Op::Logistic,
                c => return Err(format!("the operator {} is not implemented", builtin_name(c))),
            };
            nodes.push(Node { op: node_op, inputs: ins, outputs: outs });
        }
        for (i, r) in folded {
            constants.insert(
                i,
                match r {
                    Raw::F32(v) => Constant::F32(v),
                    Raw::F16(h) => Constant::F32(h.iter().map(|&h| f16_to_f32(h)).collect()),
                    Raw::I32(v) => Constant::I32(v),
                },
            );
        }
        let model = Model { tensors, constants, nodes, inputs, outputs };
        model.check()?;
        Ok(model)
    }

    /// Checks every node's tensors: constants where the operator needs
    /// them, shapes that fit, every input computed before it is read.
    pub fn check(&self) -> FbResult<()> {
        let mut ready: Vec<bool> = (0..self.tensors.len()).map(|i| self.constants.contains_key(&i)).collect();
        for &i in &self.inputs {
            ready[i] = true;
        }
        for n in &self.nodes {
            let name = n.op.name();
            let t = |k: usize| -> FbResult<&TensorInfo> {
                n.inputs.get(k).map(|&i| &self.tensors[i]).ok_or(format!("{name}: input {k} missing"))
            };
            let f = |k: usize| -> FbResult<&[f32]> {
                match n.inputs.get(k).and_then(|i| self.constants.get(i)) {
                    Some(Constant::F32(v)) => Ok(v),
                    _ => Err(format!("{name}: input {k} must be a float constant")),
                }
            };
            let int = |k: usize| -> FbResult<&[i32]> {
                match n.inputs.get(k).and_then(|i| self.constants.get(i)) {
                    Some(Constant::I32(v)) => Ok(v),
                    _ => Err(format!("{name}: input {k} must be an integer constant")),
                }
            };
            let out = n.outputs.first().map(|&o| &self.tensors[o]).ok_or(format!("{name}: no output"))?;
            for &i in n.inputs.iter().chain(&n.outputs) {
                let ti = &self.tensors[i];
                if !ready[i] && n.inputs.contains(&i) {
                    return Err(format!("{name}: reads tensor {} before it is computed", ti.name));
                }
                if !self.constants.contains_key(&i) && ti.dtype != 0 {
                    return Err(format!(
                        "{name}: tensor {} of type {} (only float32 is computed)",
                        ti.name,
                        dtype_name(ti.dtype)
                    ));
                }
            }
            let x = t(0)?;
            let rank4 = |s: &TensorInfo| -> FbResult<()> {
                if s.shape.len() == 4 && s.shape[0] == 1 {
                    Ok(())
                } else {
                    Err(format!("{name}: tensor {} of shape {:?} (one NHWC image expected)", s.name, s.shape))
                }
            };
            match &n.op {
                Op::Conv2d { window, .. } => {
                    rank4(x)?;
                    rank4(out)?;
                    let w = t(1)?;
                    if w.shape.len() != 4 || w.shape[3] != x.shape[3] || w.shape[0] != out.shape[3] {
                        return Err(format!(
                            "{name}: a filter of shape {:?} for {:?} → {:?}",
                            w.shape, x.shape, out.shape
                        ));
                    }
                    if f(1)?.len() != w.len() || f(2)?.len() != w.shape[0] {
                        return Err(format!("{name}: filter or bias of the wrong size"));
                    }
                    check_window(name, x, out, window, (w.shape[1], w.shape[2]))?;
                }
                Op::DepthwiseConv2d { window, multiplier, .. } => {
                    rank4(x)?;
                    rank4(out)?;
                    let w = t(1)?;
                    if w.shape.len() != 4 || w.shape[3] != x.shape[3] * multiplier || out.shape[3] != w.shape[3] {
                        return Err(format!(
                            "{name}: a filter of shape {:?} for {:?} → {:?}",
                            w.shape, x.shape, out.shape
                        ));
                    }
                    if f(1)?.len() != w.len() || f(2)?.len() != w.shape[3] {
                        return Err(format!("{name}: filter or bias of the wrong size"));
                    }
                    check_window(name, x, out, window, (w.shape[1], w.shape[2]))?;
                }
                Op::Add { .. } => {
                    let y = t(1)?;
                    if x.shape != y.shape || x.shape != out.shape {
                        return Err(format!(
                            "{name}: shapes {:?} + {:?} → {:?} (broadcasting is not supported)",
                            x.shape, y.shape, out.shape
                        ));
                    }
                }
                Op::Pad => {
                    rank4(x)?;
                    let p = int(1)?;
                    if p.len() != 8 || p.iter().any(|&v| v < 0) {
                        return Err(format!("{name}: paddings {p:?}"));
                    }
                    let want: Vec<usize> =
                        (0..4).map(|d| x.shape[d] + p[2 * d] as usize + p[2 * d + 1] as usize).collect();
                    if want != out.shape || p[0] != 0 || p[1] != 0 {
                        return Err(format!("{name}: {:?} padded by {p:?} is not {:?}", x.shape, out.shape));
                    }
                }
                Op::MaxPool2d { window, filter, .. } => {
                    rank4(x)?;
                    rank4(out)?;
                    if x.shape[3] != out.shape[3] {
                        return Err(format!("{name}: channels {:?} → {:?}", x.shape, out.shape));
                    }
                    check_window(name, x, out, window, *filter)?;
                }
                Op::ResizeBilinear { .. } => {
                    rank4(x)?;
                    let s = int(1)?;
                    if s.len() != 2 || out.shape != [1, s[0].max(0) as usize, s[1].max(0) as usize, x.shape[3]] {
                        return Err(format!("{name}: size {s:?} for {:?} → {:?}", x.shape, out.shape));
                    }
                }
                Op::DepthToSpace { block } => {
                    rank4(x)?;
                    let b = *block;
                    if x.shape[3] % (b * b) != 0
                        || out.shape != [1, x.shape[1] * b, x.shape[2] * b, x.shape[3] / (b * b)]
                    {
                        return Err(format!("{name}: block {b} for {:?} → {:?}", x.shape, out.shape));
                    }
                }
                Op::Reshape => {
                    if x.len() != out.len() {
                        return Err(format!("{name}: {:?} → {:?}", x.shape, out.shape));
                    }
                }
                Op::Concatenation { axis, .. } => {
                    let mut total = 0;
                    for k in 0..n.inputs.len() {
                        let s = t(k)?;
                        let same = s.shape.len() == out.shape.len()
                            && (0..s.shape.len()).all(|d| d == *axis || s.shape[d] == out.shape[d]);
                        if !same {
                            return Err(format!(
                                "{name}: {:?} does not fit {:?} along axis {axis}",
                                s.shape, out.shape
                            ));
                        }
                        total += s.shape[*axis];
                    }
                    if total != out.shape[*axis] {
                        return Err(format!(
                            "{name}: inputs add up to {total} along axis {axis}, the output has {}",
                            out.shape[*axis]
                        ));
                    }
                }
                Op::Logistic => {
                    if x.len() != out.len() {
                        return Err(format!("{name}: {:?} → {:?}", x.shape, out.shape));
                    }
                }
            }
            for &o in &n.outputs {
                ready[o] = true;
            }
        }
        for &o in &self.outputs {
            if !ready[o] {
                return Err(format!("the graph's output {} is never computed", self.tensors[o].name));
            }
        }
        Ok(())
    }
}

/// The output size of a window along one axis, and the padding before it.
pub fn window_out(input: usize, k: usize, stride: usize, dilation: usize, padding: Padding) -> (usize, usize) {
    let eff = (k - 1) * dilation + 1;
    match padding {
        Padding::Same => {
            let out = input.div_ceil(stride);
            let total = ((out - 1) * stride + eff).saturating_sub(input);
            (out, total / 2)
        }
        Padding::Valid => ((input.saturating_sub(eff)) / stride + 1, 0),
    }
}

fn check_window(name: &str, x: &TensorInfo, out: &TensorInfo, w: &Window, k: (usize, usize)) -> FbResult<()> {
    let (oh, _) = window_out(x.shape[1], k.0, w.stride.0, w.dilation.0, w.padding);
    let (ow, _) = window_out(x.shape[2], k.1, w.stride.1, w.dilation.1, w.padding);
    if w.padding == Padding::Valid
        && (x.shape[1] < (k.0 - 1) * w.dilation.0 + 1 || x.shape[2] < (k.1 - 1) * w.dilation.1 + 1)
    {
        return Err(format!("{name}: a {k:?} window larger than its input {:?}", x.shape));
    }
    if (oh, ow) != (out.shape[1], out.shape[2]) {
        return Err(format!("{name}: {:?} through a {k:?} window is {oh}×{ow}, not {:?}", x.shape, out.shape));
    }
    Ok(())
}

fn dtype_name(d: u8) -> &'static str {
    match d {
        0 => "FLOAT32",
        1 => "FLOAT16",
        2 => "INT32",
        3 => "UINT8",
        4 => "INT64",
        5 => "STRING",
        6 => "BOOL",
        7 => "INT16",
        8 => "COMPLEX64",
        9 => "INT8",
        _ => "unknown",
    }
}

fn le_words<'a>(
    data: &'a [u8],
    size: usize,
    count: Option<usize>,
    name: &str,
) -> FbResult<std::slice::ChunksExact<'a, u8>> {
    if data.len() % size != 0 || count.is_some_and(|n| n * size != data.len()) {
        return Err(format!("tensor {name}: {} bytes of data do not fit its shape", data.len()));
    }
    Ok(data.chunks_exact(size))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_floats_convert_exactly() {
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x7bff), 65504.0);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        assert!(f16_to_f32(0x7c00).is_infinite());
    }

    #[test]
    fn a_csr_matrix_densifies() {
        // [[1, 0, 2], [0, 0, 3]]: rows dense, columns CSR.
        let sp = Sparse {
            traversal_order: vec![0, 1],
            block_map: vec![],
            levels: vec![Level::Dense(2), Level::Csr { segments: vec![0, 2, 3], indices: vec![0, 2, 2] }],
        };
        assert_eq!(densify(&[1, 2, 3], &[2, 3], &sp).unwrap(), vec![1, 0, 2, 0, 0, 3]);
        // Blocks of 1×2 along the columns: [[1, 2, 0, 0], [0, 0, 3, 4]].
        let sp = Sparse {
            traversal_order: vec![0, 1, 2],
            block_map: vec![1],
            levels: vec![Level::Dense(2), Level::Csr { segments: vec![0, 1, 2], indices: vec![0, 1] }, Level::Dense(2)],
        };
        assert_eq!(densify(&[1, 2, 3, 4], &[2, 4], &sp).unwrap(), vec![1, 2, 0, 0, 0, 0, 3, 4]);
        // Indices past the shape are an error, not a panic.
        let sp = Sparse {
            traversal_order: vec![0, 1],
            block_map: vec![],
            levels: vec![Level::Dense(2), Level::Csr { segments: vec![0, 1, 2], indices: vec![0, 7] }],
        };
        assert!(densify(&[1, 2], &[2, 3], &sp).is_err());
    }
}
