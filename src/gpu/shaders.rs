//! The WGSL sources, embedded in the binary, and the one preprocessing step
//! they need: `// @include shared/NAME.wgsl` lines are replaced by that
//! file (once per kernel), since WGSL has no includes of its own.

use crate::body::{POSE_DIM, POSE_TABLE};
use crate::error::{Error, Result};

/// Every file under `shaders/`, by path relative to it.
pub const FILES: &[(&str, &str)] = &[
    ("detect/add.wgsl", include_str!("../../shaders/detect/add.wgsl")),
    ("detect/concat_part.wgsl", include_str!("../../shaders/detect/concat_part.wgsl")),
    ("detect/conv2d.wgsl", include_str!("../../shaders/detect/conv2d.wgsl")),
    ("detect/depth_to_space.wgsl", include_str!("../../shaders/detect/depth_to_space.wgsl")),
    ("detect/depthwise_conv2d.wgsl", include_str!("../../shaders/detect/depthwise_conv2d.wgsl")),
    ("detect/logistic.wgsl", include_str!("../../shaders/detect/logistic.wgsl")),
    ("detect/max_pool2d.wgsl", include_str!("../../shaders/detect/max_pool2d.wgsl")),
    ("detect/pad.wgsl", include_str!("../../shaders/detect/pad.wgsl")),
    ("detect/resize_bilinear.wgsl", include_str!("../../shaders/detect/resize_bilinear.wgsl")),
    ("forward_kinematics.wgsl", include_str!("../../shaders/forward_kinematics.wgsl")),
    ("likelihood.wgsl", include_str!("../../shaders/likelihood.wgsl")),
    ("shared/body.wgsl", include_str!("../../shaders/shared/body.wgsl")),
    ("shared/one_input.wgsl", include_str!("../../shaders/shared/one_input.wgsl")),
    ("shared/pose.wgsl", include_str!("../../shaders/shared/pose.wgsl")),
    ("shared/tensor.wgsl", include_str!("../../shaders/shared/tensor.wgsl")),
];

/// The kernels (files outside `shared/`), each with entry point `main`.
pub fn kernels() -> impl Iterator<Item = &'static str> {
    FILES.iter().map(|f| f.0).filter(|n| !n.starts_with("shared/"))
}

fn raw(name: &str) -> Result<&'static str> {
    FILES.iter().find(|f| f.0 == name).map(|f| f.1).ok_or_else(|| Error::Gpu(format!("no shader named {name}")))
}

/// The full source of a kernel with its includes resolved.
pub fn source(name: &str) -> Result<String> {
    let mut out = String::new();
    let mut seen = Vec::new();
    expand(name, &mut out, &mut seen)?;
    Ok(out)
}

fn expand(name: &str, out: &mut String, seen: &mut Vec<String>) -> Result<()> {
    if seen.iter().any(|s| s == name) {
        return Ok(());
    }
    seen.push(name.to_string());
    for line in raw(name)?.lines() {
        match line.trim().strip_prefix("// @include ") {
            Some(inc) => expand(inc.trim(), out, seen)?,
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    Ok(())
}

/// The WGSL constant block of the pose vector's indices, generated from
/// [`POSE_TABLE`]; `shaders/shared/pose.wgsl` must equal it (a test checks).
pub fn pose_constants_wgsl() -> String {
    let mut s = String::from(
        "// shared/pose.wgsl — indices of the pose vector. GENERATED from\n\
         // body::POSE_TABLE by gpu::shaders::pose_constants_wgsl(); a test fails\n\
         // when this file and the table disagree. Do not edit by hand.\n\n",
    );
    s.push_str(&format!("const POSE_DIM: u32 = {POSE_DIM}u;\n"));
    for (i, d) in POSE_TABLE.iter().enumerate() {
        s.push_str(&format!("const P_{}: u32 = {i}u;\n", d.name.to_uppercase()));
    }
    s
}

/// Parses and validates a kernel with naga, as wgpu would; the error
/// message carries naga's report with the source span.
pub fn validate(name: &str) -> Result<naga::Module> {
    let src = source(name)?;
    let module =
        naga::front::wgsl::parse_str(&src).map_err(|e| Error::Gpu(format!("{name}: {}", e.emit_to_string(&src))))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .map_err(|e| Error::Gpu(format!("{name}: {}", e.emit_to_string(&src))))?;
    Ok(module)
}
