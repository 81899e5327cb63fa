//! The GPU/CPU contract checked by code: every constant a shader declares
//! has its Rust twin with the same value, every kernel's workgroup size is
//! the host's, and every Rust item a shader comment names as its twin exists.

use sillywalk::{body, cues, gpu, likelihood};
use std::path::Path;

fn shader_texts() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut out = Vec::new();
    let mut dirs = vec![root.clone()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "wgsl") {
                let name = p.strip_prefix(&root).unwrap().display().to_string();
                out.push((name, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    assert!(out.len() >= 4, "found {} shaders", out.len());
    out
}

/// The Rust value of every constant the shaders share with the host.
fn rust_twin(name: &str) -> Option<f64> {
    let v = match name {
        "POSE_DIM" => body::POSE_DIM as f64,
        "NUM_LIMBS" => body::NUM_LIMBS as f64,
        "NEAR_M" => likelihood::NEAR_M as f64,
        "CUE_EDGE" => gpu::likelihood::FLAG_EDGE as f64,
        "CUE_RIDGE" => gpu::likelihood::FLAG_RIDGE as f64,
        "CUE_MOTION" => gpu::likelihood::FLAG_MOTION as f64,
        "HAS_PREV" => gpu::likelihood::FLAG_HAS_PREV as f64,
        "PER_LIMB" => gpu::likelihood::FLAG_PER_LIMB as f64,
        "CUE_KEYPOINTS" => gpu::likelihood::FLAG_KEYPOINTS as f64,
        "NUM_JOINTS" => body::NUM_JOINTS as f64,
        "KEYPOINT_FAR_PX" => likelihood::KEYPOINT_FAR_PX as f64,
        "J_THORAX" => body::joint::THORAX as f64,
        "J_L_ANKLE" => body::joint::L_ANKLE as f64,
        "J_R_ANKLE" => body::joint::R_ANKLE as f64,
        "LIMB_HEAD" => body::limb::HEAD as f64,
        "LIMB_L_SHIN" => body::limb::L_SHIN as f64,
        "LIMB_R_SHIN" => body::limb::R_SHIN as f64,
        "NOSE_ALONG_HEAD" => body::NOSE_ALONG_HEAD as f64,
        "NOSE_FORWARD_HEAD" => body::NOSE_FORWARD_HEAD as f64,
        "FOOT_BELOW_SHIN" => body::FOOT_BELOW_SHIN as f64,
        "TOE_FORWARD_SHIN" => body::TOE_FORWARD_SHIN as f64,
        "HEEL_BACK_SHIN" => body::HEEL_BACK_SHIN as f64,
        "CH_FX" => cues::Channel::Fx as usize as f64,
        "CH_FY" => cues::Channel::Fy as usize as f64,
        "CH_FXX" => cues::Channel::Fxx as usize as f64,
        "CH_FXY" => cues::Channel::Fxy as usize as f64,
        "CH_FYY" => cues::Channel::Fyy as usize as f64,
        "CH_SMOOTH" => cues::Channel::Smooth as usize as f64,
        "NUM_CHANNELS" => cues::NUM_CHANNELS as f64,
        "ACT_NONE" => gpu::detect::ACT_NONE as f64,
        "CONV_PIXELS" => gpu::detect::CONV_PIXELS as f64,
        "ACT_RELU" => gpu::detect::ACT_RELU as f64,
        "ACT_RELU_N1_TO_1" => gpu::detect::ACT_RELU_N1_TO_1 as f64,
        "ACT_RELU6" => gpu::detect::ACT_RELU6 as f64,
        // The pose block: generated from POSE_TABLE (its own staleness test).
        p if p.starts_with("P_") => body::dof_index(&p[2..].to_ascii_lowercase())? as f64,
        _ => return None,
    };
    Some(v)
}

#[test]
fn every_shader_constant_has_its_rust_twin_with_the_same_value() {
    let mut checked = 0;
    for (file, text) in shader_texts() {
        for line in text.lines().map(str::trim).filter(|l| l.starts_with("const ")) {
            let (decl, value) = line.trim_end_matches(';').split_once('=').unwrap();
            let name = decl["const ".len()..].split(':').next().unwrap().trim();
            let value: f64 = value.trim().trim_end_matches('u').trim_end_matches('f').parse().unwrap();
            let twin = rust_twin(name).unwrap_or_else(|| panic!("{file}: const {name} has no Rust twin in this test"));
            assert!((twin - value).abs() <= 1e-7 * twin.abs().max(1.0), "{file}: {name} = {value}, Rust says {twin}");
            checked += 1;
        }
    }
    assert!(checked >= 40, "checked {checked} constants");
}

#[test]
fn every_kernel_runs_the_hosts_workgroup_size() {
    for (file, text) in shader_texts() {
        let Some(at) = text.find("@workgroup_size(") else { continue };
        let n: u32 = text[at + 16..].split(')').next().unwrap().trim().parse().unwrap();
        let host = match file.as_str() {
            "likelihood.wgsl" => gpu::likelihood::WORKGROUP_SIZE,
            "forward_kinematics.wgsl" => gpu::forward_kinematics::WORKGROUP_SIZE,
            d if d.starts_with("detect/") => gpu::detect::WORKGROUP_SIZE,
            other => panic!("{other}: a kernel with no host workgroup size in this test"),
        };
        assert_eq!(n, host, "{file}");
    }
}

#[test]
fn every_twin_a_shader_names_exists_in_the_rust_source() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut rust = String::new();
    let mut dirs = vec![src];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                rust.push_str(&std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    let defines = |item: &str| {
        ["fn ", "struct ", "enum ", "const "].iter().any(|k| rust.contains(&format!("{k}{item}")))
            || rust.contains(&format!("fn {item}<"))
    };
    let mut named = 0;
    for (file, text) in shader_texts() {
        for line in text.lines().map(str::trim).filter(|l| l.starts_with("//")) {
            // "Host twin: `Name`" and function comments that start with a Rust path ("// likelihood::border_fade").
            let mut items: Vec<String> = Vec::new();
            if let Some(at) = line.find("twin: `") {
                items.push(line[at + 7..].split('`').next().unwrap().to_string());
            }
            let first = line.trim_start_matches('/').split_whitespace().next().unwrap_or("");
            let first = first.trim_end_matches([',', ':', '.', ';']);
            if first.contains("::") && first.chars().all(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                items.push(first.rsplit("::").next().unwrap().to_string());
            }
            for item in items {
                assert!(defines(&item), "{file}: names `{item}` as its Rust twin, which is not defined in src/");
                named += 1;
            }
        }
    }
    assert!(named >= 15, "only {named} twins named");
}
