//! The built-in detector: the `.tflite` reader against bad files and
//! graphs it cannot run, the CPU operators against direct formulas, and
//! the whole BlazePose pipeline against MediaPipe's own output on the
//! bundled real footage.

mod common;

use common::{assert_clean_failure, field, sillywalk, summary_line, tmpdir};
use sillywalk::detect::blazepose::{BlazePose, RgbFrame};
use sillywalk::detect::ops::{self, ConvWeights, Hwc};
use sillywalk::detect::tflite::{Activation, Padding, Window};
use sillywalk::detect::Net;
use sillywalk::video::{FrameSelection, FrameSource};
use std::path::{Path, PathBuf};

fn models() -> (PathBuf, PathBuf) {
    sillywalk::assets::blazepose_models()
}

/// A small FlatBuffers writer for test models: objects laid out front to
/// back (every offset points forward, as the format allows), each table's
/// vtable just before it.
enum Obj {
    Table(Vec<(usize, Field)>),
    Tables(Vec<Obj>),
    I32s(Vec<i32>),
    Bytes(Vec<u8>),
}

enum Field {
    U8(u8),
    I32(i32),
    Obj(Obj),
}

fn align(buf: &mut Vec<u8>, n: usize) {
    while buf.len() % n != 0 {
        buf.push(0);
    }
}

/// Writes `o`; returns its position.
fn put(buf: &mut Vec<u8>, o: &Obj) -> usize {
    match o {
        Obj::Table(fields) => {
            // Inline layout: soffset, then 4 bytes per field.
            let max_id = fields.iter().map(|f| f.0).max().map_or(0, |m| m + 1);
            align(buf, 4);
            let vt = buf.len();
            let vt_len = 4 + 2 * max_id;
            buf.resize(vt + vt_len, 0);
            if vt_len % 4 != 0 {
                buf.extend([0, 0]);
            }
            let table = buf.len();
            buf.extend(((table - vt) as i32).to_le_bytes());
            let mut slots = Vec::new();
            for (k, (id, f)) in fields.iter().enumerate() {
                let at = buf.len();
                buf[vt + 4 + 2 * id..vt + 6 + 2 * id].copy_from_slice(&((at - table) as u16).to_le_bytes());
                match f {
                    Field::U8(v) => buf.extend([*v, 0, 0, 0]),
                    Field::I32(v) => buf.extend(v.to_le_bytes()),
                    Field::Obj(_) => {
                        buf.extend([0; 4]);
                        slots.push((k, at));
                    }
                }
            }
            let inline = buf.len() - table;
            buf[vt..vt + 2].copy_from_slice(&(vt_len as u16).to_le_bytes());
            buf[vt + 2..vt + 4].copy_from_slice(&(inline as u16).to_le_bytes());
            for (k, at) in slots {
                if let Field::Obj(child) = &fields[k].1 {
                    let c = put(buf, child);
                    buf[at..at + 4].copy_from_slice(&((c - at) as u32).to_le_bytes());
                }
            }
            table
        }
        Obj::Tables(items) => {
            align(buf, 4);
            let v = buf.len();
            buf.extend((items.len() as u32).to_le_bytes());
            let slots: Vec<usize> = items
                .iter()
                .map(|_| {
                    buf.extend([0; 4]);
                    buf.len() - 4
                })
                .collect();
            for (item, at) in items.iter().zip(slots) {
                let c = put(buf, item);
                buf[at..at + 4].copy_from_slice(&((c - at) as u32).to_le_bytes());
            }
            v
        }
        Obj::I32s(v) => {
            align(buf, 4);
            let p = buf.len();
            buf.extend((v.len() as u32).to_le_bytes());
            for x in v {
                buf.extend(x.to_le_bytes());
            }
            p
        }
        Obj::Bytes(b) => {
            align(buf, 4);
            let p = buf.len();
            buf.extend((b.len() as u32).to_le_bytes());
            buf.extend(b);
            p
        }
    }
}

/// A `.tflite` file of the model `root`.
fn tflite(root: Obj) -> Vec<u8> {
    let mut buf = vec![0u8; 8];
    buf[4..8].copy_from_slice(b"TFL3");
    let r = put(&mut buf, &root);
    buf[0..4].copy_from_slice(&(r as u32).to_le_bytes());
    buf
}

fn tensor(shape: &[i32], dtype: u8, buffer: i32, name: &str) -> Obj {
    Obj::Table(vec![
        (0, Field::Obj(Obj::I32s(shape.to_vec()))),
        (1, Field::U8(dtype)),
        (2, Field::I32(buffer)),
        (3, Field::Obj(Obj::Bytes(name.as_bytes().to_vec()))),
    ])
}

fn f16_bytes(v: &[f32]) -> Vec<u8> {
    // Exact for the small integers and halves used here.
    v.iter()
        .flat_map(|&x| {
            let bits = x.to_bits();
            let sign = ((bits >> 16) & 0x8000) as u16;
            let h = if x == 0.0 {
                sign
            } else {
                let e = ((bits >> 23) & 0xff) as i32 - 127 + 15;
                sign | ((e as u16) << 10) | ((bits >> 13) & 0x3ff) as u16
            };
            h.to_le_bytes()
        })
        .collect()
}

/// A model of `tensors`, constants in buffers 1…, the operators in order,
/// operator k of builtin code `codes[k]`.
fn model(
    tensors: Vec<Obj>,
    buffers: Vec<Vec<u8>>,
    ops: Vec<(Vec<i32>, Vec<i32>, Option<Obj>)>,
    io: (Vec<i32>, Vec<i32>),
    codes: Vec<i32>,
) -> Vec<u8> {
    let mut bufs = vec![Obj::Table(vec![])];
    bufs.extend(buffers.into_iter().map(|b| Obj::Table(vec![(0, Field::Obj(Obj::Bytes(b)))])));
    let operators = ops
        .into_iter()
        .enumerate()
        .map(|(k, (i, o, opts))| {
            let mut f = vec![(0, Field::I32(k as i32)), (1, Field::Obj(Obj::I32s(i))), (2, Field::Obj(Obj::I32s(o)))];
            if let Some(opts) = opts {
                f.push((4, Field::Obj(opts)));
            }
            Obj::Table(f)
        })
        .collect();
    let codes =
        codes.into_iter().map(|c| Obj::Table(vec![(0, Field::U8(c.min(127) as u8)), (3, Field::I32(c))])).collect();
    tflite(Obj::Table(vec![
        (0, Field::I32(3)),
        (1, Field::Obj(Obj::Tables(codes))),
        (
            2,
            Field::Obj(Obj::Tables(vec![Obj::Table(vec![
                (0, Field::Obj(Obj::Tables(tensors))),
                (1, Field::Obj(Obj::I32s(io.0))),
                (2, Field::Obj(Obj::I32s(io.1))),
                (3, Field::Obj(Obj::Tables(operators))),
            ])])),
        ),
        (4, Field::Obj(Obj::Tables(bufs))),
    ]))
}

#[test]
fn a_written_model_reads_back_and_runs_with_half_float_sparse_weights() {
    // x [1,2,2,1] → DENSIFY(sparse f16 filter) → DEQUANTIZE → CONV_2D 1×1 → 2 channels.
    // The filter [2,1,1,1] = [3, 0] stored sparse: dims dense(2) then CSR over nothing.
    let sparsity = Obj::Table(vec![
        (0, Field::Obj(Obj::I32s(vec![0, 1, 2, 3]))),
        (
            2,
            Field::Obj(Obj::Tables(vec![
                Obj::Table(vec![
                    (0, Field::U8(1)),
                    (2, Field::U8(1)),
                    (3, Field::Obj(Obj::Table(vec![(0, Field::Obj(Obj::I32s(vec![0, 1])))]))),
                    (4, Field::U8(1)),
                    (5, Field::Obj(Obj::Table(vec![(0, Field::Obj(Obj::I32s(vec![0])))]))),
                ]),
                Obj::Table(vec![(0, Field::U8(0)), (1, Field::I32(1))]),
                Obj::Table(vec![(0, Field::U8(0)), (1, Field::I32(1))]),
                Obj::Table(vec![(0, Field::U8(0)), (1, Field::I32(1))]),
            ])),
        ),
    ]);
    let mut sparse_filter = tensor(&[2, 1, 1, 1], 1, 1, "filter_sparse");
    if let Obj::Table(f) = &mut sparse_filter {
        f.push((6, Field::Obj(sparsity)));
    }
    let tensors = vec![
        tensor(&[1, 2, 2, 1], 0, 0, "x"),
        sparse_filter,
        tensor(&[2, 1, 1, 1], 1, 0, "filter_f16"),
        tensor(&[2, 1, 1, 1], 0, 0, "filter"),
        tensor(&[2], 0, 2, "bias"),
        tensor(&[1, 2, 2, 2], 0, 0, "y"),
    ];
    let bias: Vec<u8> = [0.5f32, -1.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    let conv_opts = Obj::Table(vec![(0, Field::U8(1)), (1, Field::I32(1)), (2, Field::I32(1)), (3, Field::U8(1))]);
    let bytes = model(
        tensors,
        vec![f16_bytes(&[3.0]), bias],
        vec![(vec![1], vec![2], None), (vec![2], vec![3], None), (vec![0, 3, 4], vec![5], Some(conv_opts))],
        (vec![0], vec![5]),
        vec![124, 6, 3],
    );
    let net = Net::from_bytes(&bytes).expect("a valid model");
    assert_eq!(net.model.nodes.len(), 1, "DENSIFY and DEQUANTIZE folded away");
    let y = net.run(&[1.0, -2.0, 0.0, 4.0]).unwrap();
    // Channel 0: 3x + 0.5, ReLU; channel 1: 0·x − 1, ReLU → 0.
    assert_eq!(y[0], vec![3.5, 0.0, 0.0, 0.0, 0.5, 0.0, 12.5, 0.0]);
}

#[test]
fn an_operator_not_implemented_is_named() {
    // MUL (18) and PRELU (54) are not among the operators of the BlazePose models.
    for (code, name) in [(18, "MUL"), (54, "PRELU"), (60, "PADV2"), (200, "builtin operator 200")] {
        let tensors = vec![tensor(&[1, 2, 2, 1], 0, 0, "x"), tensor(&[1, 2, 2, 1], 0, 0, "y")];
        let bytes = model(tensors, vec![], vec![(vec![0, 0], vec![1], None)], (vec![0], vec![1]), vec![code]);
        let e = Net::from_bytes(&bytes).expect_err("not implemented");
        assert!(e.contains(name) && e.contains("not implemented"), "{e}");
    }
    // A quantised (uint8) activation: a type named, not computed.
    let tensors = vec![tensor(&[1, 2, 2, 1], 3, 0, "xq"), tensor(&[1, 2, 2, 1], 0, 0, "y")];
    let bytes = model(tensors, vec![], vec![(vec![0], vec![1], None)], (vec![0], vec![1]), vec![14]);
    let e = Net::from_bytes(&bytes).expect_err("uint8");
    assert!(e.contains("UINT8") && e.contains("xq"), "{e}");
}

#[test]
fn truncated_foreign_and_corrupted_model_files_are_errors_never_panics() {
    let (det, _) = models();
    let bytes = std::fs::read(&det).unwrap();
    assert!(Net::from_bytes(&bytes).is_ok());
    let n = bytes.len();
    // (The file's last bytes are padding: a cut there may leave a whole model.)
    for cut in [0, 3, 7, 8, 12, 64, 1000, 20_000, n / 3, n / 2, n - 1000] {
        match Net::from_bytes(&bytes[..cut]) {
            Ok(_) => panic!("truncated at {cut} of {n}: read as a model"),
            Err(e) => assert!(!e.is_empty()),
        }
    }
    let png = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo-frame.png")).unwrap();
    assert!(Net::from_bytes(&png).unwrap_err().contains("not a TensorFlow Lite model"));
    // Bytes flipped all over the flatbuffer's structure (its first 64 KB,
    // where the tables and vectors lie) and in the weights: an error or a
    // model that still checks, never a panic or an endless loop.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut refused, mut kept) = (0, 0);
    for k in 0..60 {
        let mut b = bytes.clone();
        for _ in 0..4 {
            let at = if k % 3 == 2 { next() as usize % n } else { next() as usize % 65_536 };
            b[at] ^= 1 << (next() % 8);
        }
        match Net::from_bytes(&b) {
            Ok(_) => kept += 1,
            Err(e) => {
                assert!(!e.is_empty());
                refused += 1
            }
        }
    }
    assert!(refused > 0 && refused + kept == 60, "{refused} refused, {kept} kept");
}

fn rand_tensor(n: usize, seed: u64) -> Vec<f32> {
    common::random_values(n, seed)
}

/// CONV_2D by its definition, on TFLite's [out][kh][kw][in] filter.
#[allow(clippy::too_many_arguments)]
fn conv_direct(
    x: &[f32],
    xs: Hwc,
    f: &[f32],
    k: (usize, usize),
    cout: usize,
    bias: &[f32],
    stride: usize,
    dil: usize,
    same: bool,
) -> (Vec<f32>, Hwc) {
    let eff = |k: usize| (k - 1) * dil + 1;
    let out = |n: usize, k: usize| if same { n.div_ceil(stride) } else { (n - eff(k)) / stride + 1 };
    let os = Hwc { h: out(xs.h, k.0), w: out(xs.w, k.1), c: cout };
    let pad = |n: usize, o: usize, k: usize| if same { ((o - 1) * stride + eff(k)).saturating_sub(n) / 2 } else { 0 };
    let (py, px) = (pad(xs.h, os.h, k.0), pad(xs.w, os.w, k.1));
    let mut y = vec![0f32; os.len()];
    for oy in 0..os.h {
        for ox in 0..os.w {
            for o in 0..cout {
                let mut a = bias[o];
                for ky in 0..k.0 {
                    for kx in 0..k.1 {
                        let iy = (oy * stride + ky * dil) as isize - py as isize;
                        let ix = (ox * stride + kx * dil) as isize - px as isize;
                        if iy < 0 || ix < 0 || iy >= xs.h as isize || ix >= xs.w as isize {
                            continue;
                        }
                        for i in 0..xs.c {
                            a += x[(iy as usize * xs.w + ix as usize) * xs.c + i]
                                * f[((o * k.0 + ky) * k.1 + kx) * xs.c + i];
                        }
                    }
                }
                y[(oy * os.w + ox) * cout + o] = a.clamp(0.0, 6.0);
            }
        }
    }
    (y, os)
}

#[test]
fn convolutions_match_their_definition() {
    for (case, &(h, w, cin, cout, k, stride, dil, same)) in [
        (9, 7, 3, 5, 3, 1, 1, true),
        (9, 7, 3, 5, 3, 2, 1, true),
        (10, 8, 4, 6, 3, 2, 1, false),
        (11, 9, 2, 3, 3, 1, 2, true),
        (8, 8, 16, 24, 1, 1, 1, true),
        (7, 6, 3, 4, 5, 2, 1, true),
    ]
    .iter()
    .enumerate()
    {
        let xs = Hwc { h, w, c: cin };
        let x = rand_tensor(xs.len(), case as u64 + 1);
        let f = rand_tensor(cout * k * k * cin, case as u64 + 100);
        let bias = rand_tensor(cout, case as u64 + 200);
        let (want, os) = conv_direct(&x, xs, &f, (k, k), cout, &bias, stride, dil, same);
        let wt = ConvWeights::from_ohwi(&f, &[cout, k, k, cin], &bias);
        let win = Window {
            padding: if same { Padding::Same } else { Padding::Valid },
            stride: (stride, stride),
            dilation: (dil, dil),
        };
        let mut got = vec![0f32; os.len()];
        ops::conv2d(&x, xs, &wt, &win, Activation::Relu6, os, &mut got);
        let d = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0f32, f32::max);
        assert!(d < 1e-5, "case {case}: max difference {d}");
        assert!(want.iter().any(|&v| v > 0.0 && v < 6.0), "case {case}: the activation's range is exercised");
    }
    // Depthwise, multiplier 1 and 2: each output channel its input channel's own convolution.
    for (case, &(mult, stride, same)) in [(1, 1, true), (1, 2, true), (2, 1, false)].iter().enumerate() {
        let (h, w, cin, k) = (9, 8, 3, 3);
        let xs = Hwc { h, w, c: cin };
        let c = cin * mult;
        let x = rand_tensor(xs.len(), case as u64 + 7);
        let f = rand_tensor(k * k * c, case as u64 + 70);
        let bias = rand_tensor(c, case as u64 + 700);
        let win = Window {
            padding: if same { Padding::Same } else { Padding::Valid },
            stride: (stride, stride),
            dilation: (1, 1),
        };
        let (_, os1) = conv_direct(&x[..h * w], Hwc { h, w, c: 1 }, &f[..k * k], (k, k), 1, &[0.0], stride, 1, same);
        let os = Hwc { c, ..os1 };
        let mut got = vec![0f32; os.len()];
        ops::depthwise_conv2d(&x, xs, &f, (k, k), &bias, mult, &win, Activation::None, os, &mut got);
        for oc in 0..c {
            let ic = oc / mult;
            let xi: Vec<f32> = (0..h * w).map(|p| x[p * cin + ic]).collect();
            let fi: Vec<f32> = (0..k * k).map(|t| f[t * c + oc]).collect();
            // conv_direct clamps to [0, 6]; compare through the same clamp.
            let (want, _) = conv_direct(&xi, Hwc { h, w, c: 1 }, &fi, (k, k), 1, &[bias[oc]], stride, 1, same);
            for p in 0..os.h * os.w {
                let g = got[p * c + oc].clamp(0.0, 6.0);
                assert!((g - want[p]).abs() < 1e-5, "depthwise case {case}, channel {oc}: {g} vs {}", want[p]);
            }
        }
    }
}

#[test]
fn the_other_operators_match_their_definition() {
    // RESIZE_BILINEAR ×2, half-pixel centres: the centre of the output's first
    // pixel maps to −0.25, clamped to the first input pixel.
    let xs = Hwc { h: 2, w: 2, c: 1 };
    let x = [0.0, 1.0, 2.0, 3.0];
    let os = Hwc { h: 4, w: 4, c: 1 };
    let mut y = vec![0f32; 16];
    ops::resize_bilinear(&x, xs, false, true, os, &mut y);
    assert_eq!(&y[..4], &[0.0, 0.25, 0.75, 1.0]);
    assert_eq!(&y[12..], &[2.0, 2.25, 2.75, 3.0]);
    ops::resize_bilinear(&x, xs, true, false, os, &mut y);
    assert!((y[1] - 1.0 / 3.0).abs() < 1e-6 && y[15] == 3.0, "{y:?}");
    ops::resize_bilinear(&x, xs, false, false, os, &mut y);
    assert_eq!(&y[..4], &[0.0, 0.5, 1.0, 1.0]);
    // DEPTH_TO_SPACE, block 2: the four channels of a pixel become a 2×2 patch.
    let x: Vec<f32> = (0..8).map(|v| v as f32).collect(); // [1, 1, 2, 4]
    let mut y = vec![0f32; 8];
    ops::depth_to_space(&x, Hwc { h: 1, w: 2, c: 4 }, 2, Hwc { h: 2, w: 4, c: 1 }, &mut y);
    assert_eq!(y, vec![0.0, 1.0, 4.0, 5.0, 2.0, 3.0, 6.0, 7.0]);
    // PAD: one row above, two columns right, one channel after.
    let x = [1.0, 2.0];
    let mut y = vec![9f32; 2 * 4 * 2];
    ops::pad(&x, Hwc { h: 1, w: 2, c: 1 }, &[0, 0, 1, 0, 0, 2, 0, 1], Hwc { h: 2, w: 4, c: 2 }, &mut y);
    assert_eq!(y, vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // MAX_POOL_2D 2×2 stride 2, SAME on an odd size: the edge window is the pixels it has.
    let x: Vec<f32> = (0..9).map(|v| -(v as f32)).collect();
    let mut y = vec![0f32; 4];
    let win = Window { padding: Padding::Same, stride: (2, 2), dilation: (1, 1) };
    ops::max_pool2d(&x, Hwc { h: 3, w: 3, c: 1 }, (2, 2), &win, Activation::None, Hwc { h: 2, w: 2, c: 1 }, &mut y);
    assert_eq!(y, vec![0.0, -2.0, -6.0, -8.0]);
    // CONCATENATION on the last axis.
    let (a, b) = ([1.0, 2.0, 3.0, 4.0], [5.0, 6.0]);
    let mut y = vec![0f32; 6];
    ops::concatenation(&[&a, &b], &[&[1, 2, 2], &[1, 2, 1]], 2, Activation::None, &mut y);
    assert_eq!(y, vec![1.0, 2.0, 5.0, 3.0, 4.0, 6.0]);
    let mut y = vec![0f32; 2];
    ops::logistic(&[0.0, 100.0], &mut y);
    assert_eq!(y, vec![0.5, 1.0]);
}

/// MediaPipe's landmarks and world landmarks of a frame in the bundled reference.
fn reference(cam: &str) -> serde_json::Value {
    let p = sillywalk::assets::pose2sim(&format!("mediapipe/cam{cam}.json"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn blazepose_matches_mediapipe_on_the_real_footage() {
    let bp = BlazePose::bundled().expect("the bundled models");
    for cam in ["01", "02"] {
        let r = reference(cam);
        let sel = FrameSelection { start: 10, count: Some(3), every: 20, scale: 1.0 };
        let src = FrameSource::video(&sillywalk::assets::pose2sim(&format!("videos/cam{cam}.mp4")), &sel).unwrap();
        let (w, h) = src.size();
        let (mut px, mut mm) = (Vec::new(), Vec::new());
        for (k, data) in src.rgb_frames().unwrap().enumerate() {
            let f = RgbFrame { width: w as usize, height: h as usize, data: data.unwrap() };
            let l = bp.pose(&f).unwrap().expect("the man is found");
            let rf = &r["frames"][src.indices()[k]];
            for j in 0..33 {
                let q = |a: usize| rf["landmarks_px"][j][a].as_f64().unwrap() as f32;
                px.push(((l.image[j][0] - q(0)).powi(2) + (l.image[j][1] - q(1)).powi(2)).sqrt());
                let wq = |a: usize| rf["world_m"][j][a].as_f64().unwrap() as f32;
                mm.push(1000.0 * (0..3).map(|a| (l.world[j][a] - wq(a)).powi(2)).sum::<f32>().sqrt());
            }
        }
        px.sort_by(f32::total_cmp);
        mm.sort_by(f32::total_cmp);
        let (mpx, mmm) = (px[px.len() / 2], mm[mm.len() / 2]);
        // Issue 18's goal: within a median of 3 px and 10 mm of MediaPipe's own output.
        assert!(mpx < 3.0 && mmm < 10.0, "cam {cam}: median {mpx:.2} px, {mmm:.1} mm from MediaPipe");
    }
}

#[test]
fn a_frame_with_nobody_is_missing_and_the_command_says_so() {
    let bp = BlazePose::bundled().unwrap();
    let blank = RgbFrame { width: 320, height: 240, data: vec![128; 320 * 240 * 3] };
    assert!(bp.pose(&blank).unwrap().is_none(), "nobody in a grey frame");
    // `detect` on a folder: one real frame (the demo's rendered walker) and one blank.
    let dir = tmpdir("detect-blank");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let demo = image::open(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo-frame.png")).unwrap().to_rgb8();
    demo.save(frames.join("000000.png")).unwrap();
    image::RgbImage::from_pixel(demo.width(), demo.height(), image::Rgb([128, 128, 128]))
        .save(frames.join("000001.png"))
        .unwrap();
    let out = dir.join("det.json");
    let o = sillywalk(&["detect", "--frames", frames.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l = summary_line(&o, "detect");
    assert_eq!(field(&l, "frames"), 2.0);
    assert_eq!(field(&l, "missing") + field(&l, "found"), 2.0);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(v["frames"][1]["landmarks_px"].is_null(), "the blank frame is missing");
    assert_eq!(v["frames"][1]["missing"], "no person");
}

#[test]
fn detect_refuses_a_bad_model_in_one_line() {
    let dir = tmpdir("detect-bad-model");
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    image::RgbImage::from_pixel(64, 48, image::Rgb([10, 20, 30])).save(frames.join("000000.png")).unwrap();
    let (det, _) = models();
    let bytes = std::fs::read(&det).unwrap();
    let cut = dir.join("cut.tflite");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let foreign = dir.join("foreign.tflite");
    std::fs::write(&foreign, b"{\"not\": \"a model\"}").unwrap();
    let out = dir.join("det.json");
    for (model, what) in [(&cut, "truncated"), (&foreign, "not a TensorFlow Lite model")] {
        let o = sillywalk(&[
            "detect",
            "--frames",
            frames.to_str().unwrap(),
            "--detector",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_clean_failure(&o, model.to_str().unwrap(), what, Some(&out));
    }
    // A graph with an operator sillywalk lacks: named, in one line.
    let tensors = vec![tensor(&[1, 2, 2, 1], 0, 0, "x"), tensor(&[1, 2, 2, 1], 0, 0, "y")];
    let mul = dir.join("mul.tflite");
    std::fs::write(&mul, model(tensors, vec![], vec![(vec![0, 0], vec![1], None)], (vec![0], vec![1]), vec![18]))
        .unwrap();
    let o = sillywalk(&[
        "detect",
        "--frames",
        frames.to_str().unwrap(),
        "--detector",
        mul.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, mul.to_str().unwrap(), "the operator MUL is not implemented", Some(&out));
    // The landmark model where the detector goes: a different model, named.
    let (_, lmk) = models();
    let o = sillywalk(&[
        "detect",
        "--frames",
        frames.to_str().unwrap(),
        "--detector",
        lmk.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_clean_failure(&o, lmk.to_str().unwrap(), "not the BlazePose model expected", Some(&out));
}

#[test]
fn track_with_a_bare_video_detects_first() {
    let dir = tmpdir("track-bare-video");
    let out = dir.join("track");
    let r = |p: &str| sillywalk::assets::pose2sim(p).to_string_lossy().into_owned();
    let o = sillywalk(&[
        "track",
        "--video",
        &r("videos/cam01.mp4"),
        "--calib",
        &r("calibration/Calib.toml"),
        "--cam",
        "cam_01",
        "--count",
        "3",
        "--every",
        "2",
        "--scale",
        "0.5",
        "--particles",
        "200",
        "--backend",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l = summary_line(&o, "track");
    assert_eq!(field(&l, "frames"), 3.0);
    assert!(String::from_utf8_lossy(&o.stderr).contains("the built-in detector found them"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("detections.json")).unwrap()).unwrap();
    let f = v["frames"].as_array().unwrap();
    // Frames 0, 2, 4 detected; 1 and 3 (not asked for) null, so that the file's frames follow on.
    assert_eq!(f.len(), 5);
    assert!(f[0]["landmarks_px"].is_array() && f[1]["landmarks_px"].is_null() && f[4]["landmarks_px"].is_array());
}

#[test]
fn bench_times_the_detector() {
    let dir = tmpdir("bench-detect");
    let json = dir.join("bench.json");
    let o = sillywalk(&["bench", "--detect", "2", "--cpu", "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l = summary_line(&o, "bench");
    assert!(l.contains("kind=detect") && l.contains("size=1080x1920"), "{l}");
    assert!(field(&l, "cpu_frames_per_s") > 0.0 && field(&l, "detect_ms") > 0.0 && field(&l, "landmarks_ms") > 0.0);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["rows"][0]["device"], "cpu");
    let o = sillywalk(&["bench", "--detect", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

/// A person whose left landmarks lie at x ≈ 100 and right at x ≈ 300, moving right 2 px a frame.
fn walking_landmarks(t: usize) -> sillywalk::detect::blazepose::Landmarks {
    use sillywalk::detect::sides::MIRROR;
    let mut image = [[0f32; 4]; 33];
    for (j, p) in image.iter_mut().enumerate() {
        let left = MIRROR[j] > j; // 1, 2, 3, 7, 9, 11, 13, … are the left ones
        let x = if j == 0 {
            200.0
        } else if left {
            100.0 + j as f32
        } else {
            300.0 - j as f32
        };
        *p = [x + 2.0 * t as f32, 100.0 + 10.0 * j as f32, 0.0, 1.0];
    }
    sillywalk::detect::blazepose::Landmarks {
        image,
        world: [[0.0; 3]; 33],
        flag: 1.0,
        roi: sillywalk::detect::blazepose::Rect { cx: 0.0, cy: 0.0, w: 1.0, h: 1.0, rotation: 0.0 },
        aux: [[200.0, 300.0], [200.0, 100.0]],
    }
}

#[test]
fn left_and_right_are_kept_consistent_over_the_sequence() {
    use sillywalk::detect::sides::{make_consistent, swapped};
    let clean: Vec<_> = (0..40).map(|t| (t, Some(walking_landmarks(t)))).collect();
    let mut none_wrong = clean.clone();
    assert!(make_consistent(&mut none_wrong).is_empty(), "a consistent sequence is left as detected");
    // A run of 12 frames and two single frames labelled the other way round, one frame missing.
    let wrong: Vec<usize> = (10..22).chain([3, 30]).collect();
    let mut seq = clean.clone();
    for &k in &wrong {
        seq[k].1 = Some(swapped(seq[k].1.as_ref().unwrap()));
    }
    seq[25].1 = None;
    let mut fixed = seq.clone();
    let mut relabelled = make_consistent(&mut fixed);
    relabelled.sort();
    let mut want = wrong.clone();
    want.sort();
    assert_eq!(relabelled, want);
    for (a, b) in fixed.iter().zip(&clean) {
        match (&a.1, &b.1) {
            (Some(a), Some(b)) => assert_eq!(a.image, b.image),
            (None, _) => assert_eq!(a.0, 25),
            _ => unreachable!(),
        }
    }
    // Most frames the other way round: the labels follow the majority.
    let mut most: Vec<_> =
        clean.iter().map(|(t, l)| (*t, l.as_ref().map(|l| if *t < 30 { swapped(l) } else { l.clone() }))).collect();
    assert_eq!(make_consistent(&mut most), (30..40).collect::<Vec<_>>());
}

#[test]
fn the_subject_is_the_person_nearest_where_it_was() {
    // Camera 1's first frame twice, side by side: two men, equally sure.
    let src = FrameSource::video(
        &sillywalk::assets::pose2sim("videos/cam01.mp4"),
        &FrameSelection { count: Some(1), ..Default::default() },
    )
    .unwrap();
    let (w, h) = (src.size().0 as usize, src.size().1 as usize);
    let one = src.rgb_frames().unwrap().next().unwrap().unwrap();
    let mut two = vec![0u8; 2 * w * h * 3];
    for y in 0..h {
        let row = &one[y * w * 3..(y + 1) * w * 3];
        two[y * 2 * w * 3..][..w * 3].copy_from_slice(row);
        two[(y * 2 * w + w) * 3..][..w * 3].copy_from_slice(row);
    }
    let f = RgbFrame { width: 2 * w, height: h, data: two };
    let bp = BlazePose::bundled().unwrap();
    assert!(bp.detect(&f).unwrap().len() >= 2, "both men detected");
    for (near, right) in [([420.0, 732.0], false), ([420.0 + w as f32, 732.0], true)] {
        let l = bp.pose_near(&f, Some(near)).unwrap().expect("a man found");
        let nose = l.image[0][0];
        assert_eq!(nose > w as f32, right, "the man nearest {near:?}: nose at x = {nose}");
    }
    let o = sillywalk(&[
        "detect",
        "--video",
        &sillywalk::assets::pose2sim("videos/cam01.mp4").to_string_lossy(),
        "--count",
        "1",
        "--person-at",
        "12",
        "--out",
        "/tmp/never.json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--person-at wants X,Y"));
    assert!(!Path::new("/tmp/never.json").exists());
}

/// Camera 1's first frame at `scale` of its size, pasted at (`x0`, `y0`)
/// into a grey frame of 2000×1500; `at` is his picture's centre.
struct SmallMan {
    frame: RgbFrame,
    at: [f32; 2],
    x: std::ops::Range<f32>,
    y: std::ops::Range<f32>,
}

fn small_man(scale: f32, x0: usize, y0: usize) -> SmallMan {
    let src = FrameSource::video(
        &sillywalk::assets::pose2sim("videos/cam01.mp4"),
        &FrameSelection { count: Some(1), scale, ..Default::default() },
    )
    .unwrap();
    let (sw, sh) = (src.size().0 as usize, src.size().1 as usize);
    let small = src.rgb_frames().unwrap().next().unwrap().unwrap();
    let (w, h) = (2000usize, 1500usize);
    let mut data = vec![128u8; w * h * 3];
    for y in 0..sh {
        data[((y0 + y) * w + x0) * 3..][..sw * 3].copy_from_slice(&small[y * sw * 3..(y + 1) * sw * 3]);
    }
    SmallMan {
        frame: RgbFrame { width: w, height: h, data },
        at: [(x0 + sw / 2) as f32, (y0 + sh / 2) as f32],
        x: x0 as f32..(x0 + sw) as f32,
        y: y0 as f32..(y0 + sh) as f32,
    }
}

impl SmallMan {
    /// Whether a detection's hips' centre lies within `radius` of his picture's centre.
    fn near(&self, d: &sillywalk::detect::blazepose::Detection, radius: f32) -> bool {
        let (w, h) = (self.frame.width as f32, self.frame.height as f32);
        (d.keypoints[0][0] * w - self.at[0]).hypot(d.keypoints[0][1] * h - self.at[1]) <= radius
    }

    /// His nose, hips and ankles within his picture.
    fn assert_holds(&self, l: &sillywalk::detect::blazepose::Landmarks) {
        for j in [0, 23, 24, 27, 28] {
            let p = l.image[j];
            assert!(self.x.contains(&p[0]) && self.y.contains(&p[1]), "landmark {j} at {p:?}");
        }
    }
}

#[test]
fn a_person_too_small_for_the_whole_frame_is_found_about_the_pixel_given() {
    // Camera 1's first frame at a quarter of its size (the man about 150 px
    // from nose to ankles) in a grey frame of 2000×1500: to the detector,
    // which sees the whole frame at 224 px, he is some 17 px so and not
    // found. Looked for about where he stands, he is.
    let (x0, y0) = (1300usize, 700usize);
    let man = small_man(0.25, x0, y0);
    let (f, at, (w, h)) = (&man.frame, man.at, (man.frame.width, man.frame.height));
    let bp = BlazePose::bundled().unwrap();
    assert!(!bp.detect(f).unwrap().iter().any(|d| man.near(d, 250.0)), "the whole frame's detection misses him");
    assert!(bp.pose(f).unwrap().is_none_or(|l| l.image[0][0] < x0 as f32), "without a pixel, not him");
    assert!(bp.pose_near(f, Some(at)).unwrap().is_none(), "the whole frame's nearest: nobody");
    let l = bp.pose_about(f, at, None).unwrap().expect("found about the pixel");
    man.assert_holds(&l);
    // The command: `detect --person-at` looks about the pixel, `detect` alone does not.
    let dir = tmpdir("detect-small");
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    image::RgbImage::from_raw(w as u32, h as u32, f.data.clone()).unwrap().save(dir.join("frames/000000.png")).unwrap();
    let run = |extra: &[&str]| {
        let out = dir.join("det.json");
        let frames = dir.join("frames");
        let mut args = vec!["detect", "--frames", frames.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = sillywalk(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        v["frames"][0]["landmarks_px"][0][0].as_f64()
    };
    let at_arg = format!("{},{}", at[0], at[1]);
    assert!(run(&[]).is_none_or(|x| x < x0 as f64), "detect alone: not him");
    let nose = run(&["--person-at", &at_arg]).expect("detect --person-at finds him");
    assert!(man.x.contains(&(nose as f32)), "nose at x = {nose}");
    // `track` on the bare frames with --person-at: its detector looks about the pixel too.
    let track = dir.join("track");
    let frames = dir.join("frames");
    let o = sillywalk(&[
        "track",
        "--frames",
        frames.to_str().unwrap(),
        "--person-at",
        &at_arg,
        "--particles",
        "50",
        "--backend",
        "cpu",
        "--out",
        track.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(track.join("detections.json")).unwrap()).unwrap();
    let nose = v["frames"][0]["landmarks_px"][0][0].as_f64().expect("track's detector finds him");
    assert!(man.x.contains(&(nose as f32)), "track's detection: nose at x = {nose}");
    // Where nothing takes the pixel (a truth to start from, no keypoints), an error, not ignored.
    let o = sillywalk(&[
        "track",
        "--frames",
        frames.to_str().unwrap(),
        "--truth",
        "/nonexistent/truth.json",
        "--person-at",
        &at_arg,
        "--out",
        dir.join("never").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--person-at picks a person of the --keypoints file"));
    assert!(!dir.join("never").exists());
    // And near a quarter of where MediaPipe puts them on the full frame:
    // the nose and ankles within a sixth of his height (nose to ankles,
    // about 150 px here), the hips, the least sure at this size (a fifth of
    // it off), within a quarter.
    let r = reference("01");
    let q = |j: usize, a: usize| r["frames"][0]["landmarks_px"][j][a].as_f64().unwrap() as f32 * 0.25;
    let height = 0.5 * (q(27, 1) + q(28, 1)) - q(0, 1);
    assert!(height > 100.0, "his height at a quarter: {height}");
    for j in [0, 23, 24, 27, 28] {
        let d = (l.image[j][0] - x0 as f32 - q(j, 0)).hypot(l.image[j][1] - y0 as f32 - q(j, 1));
        let tol = if j == 23 || j == 24 { height / 4.0 } else { height / 6.0 };
        assert!(d < tol, "landmark {j}: {d:.1} px from a quarter of MediaPipe's (his height {height:.0} px)");
    }
}

#[test]
fn a_person_too_small_for_the_first_square_about_the_pixel_is_found_in_the_smaller() {
    use sillywalk::detect::blazepose::{NEAR_RADIUS, NEAR_WINDOWS};
    // Camera 1's first frame at an eighth of its size (the man about 75 px
    // from nose to ankles) in a grey frame of 2000×1500: in the first
    // square about him (half the frame's longer side) he is some 17 px to
    // the detector and not found; in the next, half as large, he is.
    let man = small_man(0.125, 700, 900);
    let (f, at) = (&man.frame, man.at);
    let bp = BlazePose::bundled().unwrap();
    let radius = NEAR_RADIUS * f.width as f32;
    let found_in =
        |window: f32| bp.detect_in(f, at, window * f.width as f32).unwrap().iter().any(|d| man.near(d, radius));
    assert!(!bp.detect(f).unwrap().iter().any(|d| man.near(d, radius)), "the whole frame misses him");
    assert!(!found_in(NEAR_WINDOWS[0]), "the first square misses him");
    assert!(found_in(NEAR_WINDOWS[1]), "the smaller square finds him");
    let l = bp.pose_about(f, at, None).unwrap().expect("found about the pixel");
    man.assert_holds(&l);
}

#[test]
fn a_frame_of_the_wrong_size_is_an_error() {
    let bp = BlazePose::bundled().unwrap();
    let short = RgbFrame { width: 64, height: 48, data: vec![0; 64 * 48] };
    assert!(bp.detect(&short).unwrap_err().to_string().contains("needs 9216 bytes, not 3072"));
    let empty = RgbFrame { width: 0, height: 0, data: vec![] };
    assert!(bp.pose(&empty).is_err());
}

#[test]
fn the_one_euro_filter_holds_still_and_lags_less_the_faster_a_value_moves() {
    use sillywalk::detect::video::OneEuro;
    let mut f = OneEuro::default();
    for _ in 0..5 {
        assert_eq!(f.apply(3.0, 1.0 / 30.0, 1.0), 3.0, "a still value is passed as it is");
    }
    // A step: the output moves part of the way, then on towards it.
    let (mut slow, mut fast) = (OneEuro::default(), OneEuro::default());
    slow.apply(0.0, 1.0 / 30.0, 1.0);
    fast.apply(0.0, 1.0 / 30.0, 1.0);
    let (s1, f1) = (slow.apply(1.0, 1.0 / 30.0, 1.0), fast.apply(100.0, 1.0 / 30.0, 1.0) / 100.0);
    assert!(s1 > 0.0 && s1 < 1.0, "{s1}");
    assert!(f1 > s1, "a faster change is followed more closely: {f1} vs {s1}");
    let s2 = slow.apply(1.0, 1.0 / 30.0, 1.0);
    assert!(s2 > s1 && s2 < 1.0, "{s1} then {s2}");
}

#[test]
fn video_mode_follows_the_region_agrees_with_mediapipe_and_detects_again_where_it_is_lost() {
    use sillywalk::detect::blazepose::detection_to_roi;
    use sillywalk::detect::video::{Found, VideoMode};
    let video = sillywalk::assets::pose2sim("videos/cam01.mp4");
    let src = FrameSource::video(&video, &FrameSelection { count: Some(8), ..Default::default() }).unwrap();
    let (w, h) = (src.size().0 as usize, src.size().1 as usize);
    let frames: Vec<RgbFrame> =
        src.rgb_frames().unwrap().map(|d| RgbFrame { width: w, height: h, data: d.unwrap() }).collect();
    let reference = {
        let p = sillywalk::assets::pose2sim("mediapipe/cam01-video.json");
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let bp = BlazePose::bundled().unwrap();
    let first = detection_to_roi(&bp.detect(&frames[0]).unwrap()[0], w, h);
    let mut vm = VideoMode::new();
    let mut px = Vec::new();
    for (k, f) in frames.iter().enumerate() {
        // 1/30 s apart, as MediaPipe's Python solution made the reference.
        let (l, how) = vm.next(&bp, f, 1.0 / 30.0, None).unwrap();
        assert_eq!(how, if k == 0 { Found::Detected } else { Found::Tracked }, "frame {k}");
        let l = l.expect("the man is followed");
        // The region keeps the body's size (scaled from the landmarks by the
        // published graph's 1.5 it grew 5-10% a frame here).
        let grow = l.roi.w / first.w;
        assert!((0.95..1.05).contains(&grow), "frame {k}: region {grow:.3}× the detection's");
        let rf = &reference["frames"][k]["landmarks_px"];
        for j in 0..33 {
            let q = |a: usize| rf[j][a].as_f64().unwrap() as f32;
            px.push(((l.image[j][0] - q(0)).powi(2) + (l.image[j][1] - q(1)).powi(2)).sqrt());
        }
    }
    px.sort_by(f32::total_cmp);
    let median = px[px.len() / 2];
    assert!(median < 3.0, "median {median:.2} px from MediaPipe's video mode");
    // Nobody in a frame: the region is lost, and the next frame is detected afresh.
    let grey = RgbFrame { width: w, height: h, data: vec![128; w * h * 3] };
    let (l, how) = vm.next(&bp, &grey, 1.0 / 30.0, None).unwrap();
    assert!(l.is_none() && how == Found::Missing);
    let (l, how) = vm.next(&bp, &frames[7], 1.0 / 30.0, None).unwrap();
    assert!(l.is_some() && how == Found::Detected, "{how:?}");
}

#[test]
fn detect_runs_in_video_mode_or_static_image_mode() {
    let dir = tmpdir("detect-modes");
    let video = sillywalk::assets::pose2sim("videos/cam01.mp4");
    let out = dir.join("det.json");
    let run = |extra: &[&str]| {
        let mut args =
            vec!["detect", "--video", video.to_str().unwrap(), "--count", "3", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        sillywalk(&args)
    };
    let o = run(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l = summary_line(&o, "detect");
    assert!(l.contains("mode=video"), "{l}");
    assert_eq!((field(&l, "detected_frames"), field(&l, "tracked_frames")), (1.0, 2.0), "{l}");
    let o = run(&["--mode", "image"]);
    let l = summary_line(&o, "detect");
    assert_eq!((field(&l, "detected_frames"), field(&l, "tracked_frames")), (3.0, 0.0), "{l}");
    std::fs::remove_file(&out).unwrap();
    let o = run(&["--fps", "0"]);
    assert_clean_failure(&o, "--fps 0", "must be a positive frame rate", Some(&out));
}

#[test]
fn a_subject_lost_is_not_taken_for_someone_far_from_where_he_was() {
    // Frame 0: camera 1's man at a quarter size, pointed at (`--person-at`),
    // found about the pixel. Frame 1: he has gone, and the same man at
    // three quarters stands a thousand pixels away, where the whole frame
    // finds him. Someone that far from the subject's last place is someone
    // else: frame 1 has nobody (before, the whole frame's nearest however far).
    let small = small_man(0.25, 1300, 700);
    let big = small_man(0.75, 0, 30);
    let bp = BlazePose::bundled().unwrap();
    // Pointed at, the larger man is found; a thousand pixels from the
    // pixel, neither the first look (a rough pointer is within an eighth of
    // the frame's longer side) nor the look for a subject lost a tenth of a
    // second or a second before takes him.
    big.assert_holds(&bp.pose_about(&big.frame, big.at, None).unwrap().expect("pointed at, him"));
    for lost_for in [None, Some(0.1), Some(1.0)] {
        assert!(bp.pose_about(&big.frame, small.at, lost_for).unwrap().is_none(), "{lost_for:?}: nobody");
    }
    let dir = tmpdir("detect-gone");
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    for (k, m) in [&small, &big].iter().enumerate() {
        let (w, h) = (m.frame.width as u32, m.frame.height as u32);
        let img = image::RgbImage::from_raw(w, h, m.frame.data.clone()).unwrap();
        img.save(dir.join(format!("frames/{k:06}.png"))).unwrap();
    }
    let at_arg = format!("{},{}", small.at[0], small.at[1]);
    for mode in ["video", "image"] {
        let out = dir.join(format!("{mode}.json"));
        let frames = dir.join("frames");
        let o = sillywalk(&[
            "detect",
            "--frames",
            frames.to_str().unwrap(),
            "--person-at",
            &at_arg,
            "--mode",
            mode,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let nose = v["frames"][0]["landmarks_px"][0][0].as_f64().expect("frame 0: him");
        assert!(small.x.contains(&(nose as f32)), "{mode}: frame 0's nose at x = {nose}");
        assert!(v["frames"][1]["landmarks_px"].is_null(), "{mode}: frame 1 {}", v["frames"][1]);
        let summary = String::from_utf8_lossy(&o.stdout);
        assert!(summary.contains("found=1 missing=1"), "{mode}: {summary}");
    }
    // Lost a while, a subject may be found farther off: the larger man,
    // 600 px from where he was two frames before, is someone else a
    // fifteenth of a second on (30 frames/s) and himself two seconds on
    // (1 frame/s).
    let moved = small_man(0.75, 600, 30);
    let grey = RgbFrame { width: 2000, height: 1500, data: vec![128u8; 2000 * 1500 * 3] };
    let dir = tmpdir("detect-moved");
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    for (k, f) in [&big.frame, &grey, &moved.frame].iter().enumerate() {
        let img = image::RgbImage::from_raw(f.width as u32, f.height as u32, f.data.clone()).unwrap();
        img.save(dir.join(format!("frames/{k:06}.png"))).unwrap();
    }
    let at_big = format!("{},{}", big.at[0], big.at[1]);
    for (fps, found) in [("30", false), ("1", true)] {
        let out = dir.join(format!("{fps}.json"));
        let frames = dir.join("frames");
        let args = ["detect", "--frames", frames.to_str().unwrap(), "--person-at", &at_big, "--fps", fps];
        let o = sillywalk(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let nose0 = v["frames"][0]["landmarks_px"][0][0].as_f64().expect("frame 0: him");
        assert!(big.x.contains(&(nose0 as f32)), "{fps} frames/s: frame 0's nose at x = {nose0}");
        assert!(v["frames"][1]["landmarks_px"].is_null(), "{fps} frames/s: frame 1 is grey");
        let nose = v["frames"][2]["landmarks_px"][0][0].as_f64();
        assert_eq!(nose.is_some(), found, "{fps} frames/s: frame 2 {nose:?}");
        if let Some(x) = nose {
            assert!(moved.x.contains(&(x as f32)), "{fps} frames/s: frame 2's nose at x = {x}");
        }
    }
}
