//! Every shader passes naga's validation, the pose constant block matches
//! the pose table, and the host structs have the layout naga gives their
//! WGSL twins. None of this needs a GPU.

use sillywalk::gpu::forward_kinematics::{FkParams, FkPose, GpuBody};
use sillywalk::gpu::likelihood::LkParams;
use sillywalk::gpu::shaders;
use std::mem::{offset_of, size_of};
use std::path::Path;

fn shader_files_on_disk() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("shaders/ is readable") {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "wgsl") {
                out.push(p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_shader_validates() {
    let on_disk = shader_files_on_disk();
    assert!(!on_disk.is_empty(), "found no shaders under shaders/");
    for f in &on_disk {
        assert!(shaders::FILES.iter().any(|e| e.0 == f), "shaders/{f} is not embedded in gpu::shaders::FILES");
        let embedded = shaders::FILES.iter().find(|e| e.0 == f).unwrap().1;
        let disk = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders").join(f)).unwrap();
        assert_eq!(embedded, disk, "shaders/{f}: the binary embeds a stale copy; rebuild");
    }
    let kernels: Vec<_> = shaders::kernels().collect();
    assert!(!kernels.is_empty(), "no kernels");
    for k in kernels {
        let m = shaders::validate(k).unwrap_or_else(|e| panic!("{e}"));
        assert!(m.entry_points.iter().any(|e| e.name == "main"), "{k}: no entry point `main`");
    }
}

#[test]
fn a_broken_shader_is_caught() {
    // The validator is not a rubber stamp: a type error in a kernel fails.
    let src = shaders::source("forward_kinematics.wgsl").unwrap().replace("let i = gid.x;", "let i = gid;");
    let m = naga::front::wgsl::parse_str(&src);
    let failed = match m {
        Err(_) => true,
        Ok(m) => naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
            .validate(&m)
            .is_err(),
    };
    assert!(failed);
}

#[test]
fn pose_constant_block_matches_the_table() {
    let want = shaders::pose_constants_wgsl();
    let have = shaders::FILES.iter().find(|f| f.0 == "shared/pose.wgsl").unwrap().1;
    assert_eq!(have, want, "shaders/shared/pose.wgsl is stale; replace it with:\n{want}");
}

/// Size and member offsets of a WGSL struct as naga lays it out.
fn naga_layout(kernel: &str, name: &str) -> (u32, Vec<(String, u32)>) {
    let m = shaders::validate(kernel).unwrap();
    let ty = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("{kernel}: no struct {name}"));
    match &ty.1.inner {
        naga::TypeInner::Struct { members, span } => {
            (*span, members.iter().map(|mb| (mb.name.clone().unwrap_or_default(), mb.offset)).collect())
        }
        _ => panic!("{name} is not a struct"),
    }
}

fn check(kernel: &str, name: &str, size: usize, offsets: &[(&str, usize)]) {
    let (span, members) = naga_layout(kernel, name);
    assert_eq!(span as usize, size, "{name}: WGSL size {span}, Rust size {size}");
    assert_eq!(members.len(), offsets.len(), "{name}: member count differs");
    for ((wn, wo), (rn, ro)) in members.iter().zip(offsets) {
        assert_eq!(wn.trim_start_matches('_'), rn.trim_start_matches('_'), "{name}: member order");
        assert_eq!(*wo as usize, *ro, "{name}.{wn}: WGSL offset {wo}, Rust offset {ro}");
    }
}

#[test]
fn host_structs_match_naga_layouts() {
    let k = "forward_kinematics.wgsl";
    check(
        k,
        "Body",
        size_of::<GpuBody>(),
        &[
            ("lengths", offset_of!(GpuBody, lengths)),
            ("hip_offset", offset_of!(GpuBody, hip_offset)),
            ("shoulder_offset", offset_of!(GpuBody, shoulder_offset)),
            ("radii", offset_of!(GpuBody, radii)),
        ],
    );
    check(
        k,
        "FkPose",
        size_of::<FkPose>(),
        &[("joints", offset_of!(FkPose, joints)), ("frames", offset_of!(FkPose, frames))],
    );
    // FkParams: count then three pad words (one `_pad` array on the host).
    let (span, members) = naga_layout(k, "FkParams");
    assert_eq!(span as usize, size_of::<FkParams>());
    assert_eq!(members[0], ("count".to_string(), offset_of!(FkParams, count) as u32));
    assert_eq!(members[1].1 as usize, offset_of!(FkParams, _pad));
}

#[test]
fn likelihood_params_match_naga_layout() {
    macro_rules! fields {
        ($t:ty; $($f:ident),*) => { vec![$((stringify!($f), offset_of!($t, $f))),*] };
    }
    let f = fields!(LkParams; count, flags, n_scales, max_points, width, height, motion_scale, n_edge_scales, edge_scales,
        spacing, q_visible, q_occluded, _pad0, scales, cam_k, cam_r, cam_c, prev_k, prev_r, prev_c, table_range, table_at, layers, kp, kp_term, ff);
    check("likelihood.wgsl", "LkParams", size_of::<LkParams>(), &f);
    check(
        "likelihood.wgsl",
        "Body",
        size_of::<GpuBody>(),
        &[
            ("lengths", offset_of!(GpuBody, lengths)),
            ("hip_offset", offset_of!(GpuBody, hip_offset)),
            ("shoulder_offset", offset_of!(GpuBody, shoulder_offset)),
            ("radii", offset_of!(GpuBody, radii)),
        ],
    );
}

#[test]
fn detector_params_match_naga_layout() {
    use sillywalk::gpu::detect::OpParams;
    let f: Vec<(&str, usize)> = vec![
        ("in_shape", offset_of!(OpParams, in_shape)),
        ("out_shape", offset_of!(OpParams, out_shape)),
        ("kernel", offset_of!(OpParams, kernel)),
        ("dilation_pad", offset_of!(OpParams, dilation_pad)),
        ("extra", offset_of!(OpParams, extra)),
        ("grid", offset_of!(OpParams, grid)),
    ];
    for k in shaders::kernels().filter(|k| k.starts_with("detect/")) {
        check(k, "OpParams", size_of::<OpParams>(), &f);
    }
}
