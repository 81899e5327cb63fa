//! The detector's WGSL kernels against their CPU mirrors (`detect::ops`) on
//! a real adapter (Mesa lavapipe here): every operator on random tensors,
//! and layers of the real BlazePose models on random inputs with their own
//! weights. Skips visibly without an adapter; fails with SILLYWALK_REQUIRE_GPU=1.

mod common;

use sillywalk::detect::tflite::{Activation, Constant, Model, Node, Op, Padding, TensorInfo, Window};
use sillywalk::detect::Net;
use sillywalk::gpu::context_or_skip;
use sillywalk::gpu::detect::GpuNet;
use std::collections::HashMap;
use std::path::Path;

fn rand(n: usize, seed: u64) -> Vec<f32> {
    common::random_values(n, seed)
}

/// The largest difference between the CPU and GPU outputs, relative to the outputs' range.
fn compare(ctx: &sillywalk::gpu::GpuContext, net: &Net, input: &[f32], what: &str) -> f32 {
    let cpu = net.run(input).unwrap();
    let gpu = GpuNet::new(ctx, net).unwrap_or_else(|e| panic!("{what}: {e}")).run(ctx, input).unwrap();
    let mut worst = 0f32;
    for (a, b) in cpu.iter().zip(&gpu) {
        assert_eq!(a.len(), b.len(), "{what}");
        assert!(!a.is_empty(), "{what}: an output computed");
        let range = a.iter().map(|v| v.abs()).fold(0f32, f32::max).max(1e-6);
        assert!(range > 1e-6, "{what}: a non-zero output");
        let d = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0f32, f32::max) / range;
        worst = worst.max(d);
    }
    worst
}

/// A one-node graph: input `x` of `xs`, constant inputs, output of `os`.
fn one_node(op: Op, xs: &[usize], consts: Vec<(Vec<usize>, Constant)>, os: &[usize]) -> Net {
    let mut tensors = vec![TensorInfo { name: "x".into(), shape: xs.to_vec(), dtype: 0 }];
    let mut constants = HashMap::new();
    let mut inputs = vec![0];
    for (k, (shape, c)) in consts.into_iter().enumerate() {
        let dtype = if matches!(c, Constant::I32(_)) { 2 } else { 0 };
        tensors.push(TensorInfo { name: format!("c{k}"), shape, dtype });
        constants.insert(tensors.len() - 1, c);
        inputs.push(tensors.len() - 1);
    }
    tensors.push(TensorInfo { name: "y".into(), shape: os.to_vec(), dtype: 0 });
    let out = tensors.len() - 1;
    let model = Model {
        tensors,
        constants,
        nodes: vec![Node { op, inputs, outputs: vec![out] }],
        inputs: vec![0],
        outputs: vec![out],
    };
    Net::new(model).unwrap_or_else(|e| panic!("a valid graph: {e}"))
}

#[test]
fn every_detector_kernel_matches_its_cpu_mirror_on_random_tensors() {
    let Some(ctx) = context_or_skip() else { return };
    let f = |shape: &[usize], seed: u64| (shape.to_vec(), Constant::F32(rand(shape.iter().product(), seed)));
    let win = |padding, s: usize, d: usize| Window { padding, stride: (s, s), dilation: (d, d) };
    let cases: Vec<(&str, Net, usize)> = vec![
        (
            "conv 3×3 stride 2 SAME relu6",
            one_node(
                Op::Conv2d { window: win(Padding::Same, 2, 1), act: Activation::Relu6 },
                &[1, 9, 7, 5],
                vec![f(&[6, 3, 3, 5], 1), f(&[6], 2)],
                &[1, 5, 4, 6],
            ),
            9 * 7 * 5,
        ),
        (
            "conv 1×1 VALID, 20 channels out",
            one_node(
                Op::Conv2d { window: win(Padding::Valid, 1, 1), act: Activation::None },
                &[1, 4, 5, 8],
                vec![f(&[20, 1, 1, 8], 3), f(&[20], 4)],
                &[1, 4, 5, 20],
            ),
            4 * 5 * 8,
        ),
        (
            "conv 3×3 dilation 2 relu",
            one_node(
                Op::Conv2d { window: win(Padding::Same, 1, 2), act: Activation::Relu },
                &[1, 8, 8, 3],
                vec![f(&[4, 3, 3, 3], 5), f(&[4], 6)],
                &[1, 8, 8, 4],
            ),
            8 * 8 * 3,
        ),
        (
            "depthwise 5×5 stride 2",
            one_node(
                Op::DepthwiseConv2d { window: win(Padding::Same, 2, 1), multiplier: 1, act: Activation::Relu6 },
                &[1, 9, 9, 6],
                vec![f(&[1, 5, 5, 6], 7), f(&[6], 8)],
                &[1, 5, 5, 6],
            ),
            9 * 9 * 6,
        ),
        (
            "depthwise multiplier 2 VALID",
            one_node(
                Op::DepthwiseConv2d { window: win(Padding::Valid, 1, 1), multiplier: 2, act: Activation::None },
                &[1, 6, 5, 3],
                vec![f(&[1, 3, 3, 6], 9), f(&[6], 10)],
                &[1, 4, 3, 6],
            ),
            6 * 5 * 3,
        ),
        (
            "add relu_n1_to_1",
            one_node(Op::Add { act: Activation::ReluN1To1 }, &[1, 3, 4, 5], vec![f(&[1, 3, 4, 5], 11)], &[1, 3, 4, 5]),
            60,
        ),
        (
            "pad",
            one_node(
                Op::Pad,
                &[1, 3, 4, 2],
                vec![(vec![4, 2], Constant::I32(vec![0, 0, 1, 2, 0, 1, 3, 1]))],
                &[1, 6, 5, 6],
            ),
            24,
        ),
        (
            "max pool 2×2 stride 2 SAME",
            one_node(
                Op::MaxPool2d { window: win(Padding::Same, 2, 1), filter: (2, 2), act: Activation::None },
                &[1, 5, 7, 3],
                vec![],
                &[1, 3, 4, 3],
            ),
            105,
        ),
        (
            "resize half-pixel",
            one_node(
                Op::ResizeBilinear { align_corners: false, half_pixel_centers: true },
                &[1, 4, 3, 2],
                vec![(vec![2], Constant::I32(vec![8, 7]))],
                &[1, 8, 7, 2],
            ),
            24,
        ),
        (
            "resize align corners",
            one_node(
                Op::ResizeBilinear { align_corners: true, half_pixel_centers: false },
                &[1, 4, 3, 2],
                vec![(vec![2], Constant::I32(vec![7, 5]))],
                &[1, 7, 5, 2],
            ),
            24,
        ),
        (
            "resize plain",
            one_node(
                Op::ResizeBilinear { align_corners: false, half_pixel_centers: false },
                &[1, 3, 3, 1],
                vec![(vec![2], Constant::I32(vec![6, 6]))],
                &[1, 6, 6, 1],
            ),
            9,
        ),
        ("depth to space", one_node(Op::DepthToSpace { block: 2 }, &[1, 3, 2, 12], vec![], &[1, 6, 4, 3]), 72),
        (
            "concatenation, last axis",
            one_node(
                Op::Concatenation { axis: 3, act: Activation::None },
                &[1, 2, 3, 4],
                vec![f(&[1, 2, 3, 5], 12)],
                &[1, 2, 3, 9],
            ),
            24,
        ),
        (
            "concatenation, axis 1",
            one_node(
                Op::Concatenation { axis: 1, act: Activation::Relu },
                &[1, 2, 3],
                vec![f(&[1, 4, 3], 13)],
                &[1, 6, 3],
            ),
            6,
        ),
        ("logistic", one_node(Op::Logistic, &[1, 4, 4, 3], vec![], &[1, 4, 4, 3]), 48),
        ("reshape", one_node(Op::Reshape, &[1, 4, 4, 3], vec![], &[1, 48]), 48),
    ];
    for (k, (what, net, n)) in cases.iter().enumerate() {
        let d = compare(&ctx, net, &rand(*n, 100 + k as u64), what);
        assert!(d <= 1e-5, "{what}: GPU and CPU differ by {d:e} of the output's range");
    }
}

#[test]
fn layers_of_the_real_models_match_on_the_gpu() {
    let Some(ctx) = context_or_skip() else { return };
    let (det, lmk) = sillywalk::assets::blazepose_models();
    let mut checked: HashMap<&'static str, usize> = HashMap::new();
    for path in [det, lmk] {
        let real = Net::load(Path::new(&path)).unwrap().model;
        // Up to three nodes of every operator, each fed a random input of
        // its own shape (made a constant), with the model's own weights,
        // in one graph.
        let mut m = Model { nodes: Vec::new(), outputs: Vec::new(), ..real.clone() };
        let mut per: HashMap<&'static str, usize> = HashMap::new();
        for (k, n) in real.nodes.iter().enumerate() {
            let c = per.entry(n.op.name()).or_default();
            if *c >= 3 || n.inputs.iter().any(|i| m.tensors[*i].len() > 1 << 20) {
                continue;
            }
            *c += 1;
            for (j, &i) in n.inputs.iter().enumerate() {
                if !real.constants.contains_key(&i) {
                    m.constants.insert(i, Constant::F32(rand(real.tensors[i].len(), (k * 10 + j) as u64)));
                }
            }
            m.nodes.push(n.clone());
            m.outputs.push(n.outputs[0]);
        }
        // The graph's input (the first convolution's) random too.
        let net = Net::new(m).unwrap();
        let n_in: usize = net.input_shape().iter().product();
        let d = compare(&ctx, &net, &rand(n_in, 7), &path.display().to_string());
        assert!(d <= 1e-5, "{}: GPU and CPU differ by {d:e} of an output's range", path.display());
        for (k, v) in per {
            *checked.entry(k).or_default() += v;
        }
    }
    for op in [
        "CONV_2D",
        "DEPTHWISE_CONV_2D",
        "ADD",
        "PAD",
        "MAX_POOL_2D",
        "RESIZE_BILINEAR",
        "DEPTH_TO_SPACE",
        "RESHAPE",
        "CONCATENATION",
        "LOGISTIC",
    ] {
        assert!(checked.get(op).copied().unwrap_or(0) > 0, "{op}: no layer of the real models checked");
    }
}

#[test]
fn detect_on_the_gpu_finds_the_landmarks_the_cpu_finds() {
    let Some(_ctx) = context_or_skip() else { return };
    let dir = std::env::temp_dir().join(format!("sillywalk-gpu-detect-{}", std::process::id()));
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    // One real frame of camera 1 (the BlazePose models take 224×224 and 256×256 crops whatever the frame's size).
    let src = sillywalk::video::FrameSource::video(
        &sillywalk::assets::pose2sim("videos/cam01.mp4"),
        &sillywalk::video::FrameSelection { count: Some(1), ..Default::default() },
    )
    .unwrap();
    let (w, h) = src.size();
    let data = src.rgb_frames().unwrap().next().unwrap().unwrap();
    image::RgbImage::from_raw(w, h, data).unwrap().save(frames.join("000000.png")).unwrap();
    let run = |backend: &str| -> serde_json::Value {
        let out = dir.join(format!("{backend}.json"));
        // Headless, as CI is: without a display server's runtime folder
        // Mesa's device-select layer would print `error: XDG_RUNTIME_DIR …`
        // on every GPU start, which sillywalk switches off (src/main.rs).
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_sillywalk"))
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("NODEVICE_SELECT")
            .args([
                "detect",
                "--frames",
                frames.to_str().unwrap(),
                "--backend",
                backend,
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{stderr}");
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("backend={backend}")));
        assert!(!stderr.contains("error"), "{backend}: a successful run printed an error: {stderr}");
        serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
    };
    let (g, c) = (run("gpu"), run("cpu"));
    let (g, c) = (&g["frames"][0]["landmarks_px"], &c["frames"][0]["landmarks_px"]);
    assert!(c.is_array(), "the man is found");
    for j in 0..33 {
        for k in 0..2 {
            let d = (g[j][k].as_f64().unwrap() - c[j][k].as_f64().unwrap()).abs();
            assert!(d <= 0.02, "landmark {j}: GPU and CPU {d} px apart");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
