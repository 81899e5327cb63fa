// forward_kinematics.wgsl — forward kinematics for a batch of poses.
// CPU mirror: src/gpu/mirror/forward_kinematics.rs (same name, same bytes).
//
// One invocation per pose: a pose's kinematic chain is short and strictly
// sequential (each joint needs its parent's frame), so there is nothing to
// split inside a pose; 64 poses a workgroup keeps lavapipe's 8-wide and a
// real GPU's 32/64-wide subgroups full.

// @include shared/pose.wgsl
// @include shared/body.wgsl

// Host twin: `FkParams` in src/gpu/forward_kinematics.rs.
struct FkParams {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// One pose's result. Host twin: `FkPose` in src/gpu/forward_kinematics.rs.
struct FkPose {
    // Joint positions (xyz, w = 1), HumanEva order.
    joints: array<vec4<f32>, 15>,
    // Limb frames in limb order: the x, y and z axes (w = 0) of each.
    frames: array<vec4<f32>, 30>,
}

@group(0) @binding(0) var<uniform> params: FkParams;
@group(0) @binding(1) var<storage, read> body: Body;
@group(0) @binding(2) var<storage, read> poses: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<FkPose>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    var p: array<f32, POSE_DIM>;
    for (var k = 0u; k < POSE_DIM; k++) {
        p[k] = poses[i * POSE_DIM + k];
    }
    let sk = forward_kinematics(body, p);
    var r: FkPose;
    for (var j = 0u; j < 15u; j++) {
        r.joints[j] = vec4<f32>(sk.joints[j], 1.0);
    }
    for (var l = 0u; l < 10u; l++) {
        r.frames[3u * l] = vec4<f32>(sk.frames[l][0], 0.0);
        r.frames[3u * l + 1u] = vec4<f32>(sk.frames[l][1], 0.0);
        r.frames[3u * l + 2u] = vec4<f32>(sk.frames[l][2], 0.0);
    }
    out[i] = r;
}
