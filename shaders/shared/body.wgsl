// shared/body.wgsl — the body model on the GPU: rotations, swing-twist and
// forward kinematics. CPU twin: src/body.rs (`forward_kinematics`), which
// this file must match in meaning; change both in one commit.
// Needs shared/pose.wgsl (the P_* indices of the pose vector).

// Body shape as the kernels read it. Host twin: `GpuBody` in
// src/gpu/forward_kinematics.rs.
struct Body {
    // Limb lengths in limb order (torso, head, l_upper_arm, l_lower_arm,
    // r_upper_arm, r_lower_arm, l_thigh, l_shin, r_thigh, r_shin), 4 a vec4.
    lengths: array<vec4<f32>, 3>,
    // Hip joint centres in the pelvis frame (xyz; w unused): left, right.
    hip_offset: array<vec4<f32>, 2>,
    // Shoulder joint centres in the thorax frame: left, right.
    shoulder_offset: array<vec4<f32>, 2>,
    // Cone radii, (proximal, distal) per limb, two limbs a vec4.
    radii: array<vec4<f32>, 5>,
}

fn limb_length(body: Body, limb: u32) -> f32 {
    return body.lengths[limb / 4u][limb % 4u];
}

fn rot_x(a: f32) -> mat3x3<f32> {
    let c = cos(a);
    let s = sin(a);
    return mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, c, s), vec3<f32>(0.0, -s, c));
}

fn rot_y(a: f32) -> mat3x3<f32> {
    let c = cos(a);
    let s = sin(a);
    return mat3x3<f32>(vec3<f32>(c, 0.0, -s), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(s, 0.0, c));
}

fn rot_z(a: f32) -> mat3x3<f32> {
    let c = cos(a);
    let s = sin(a);
    return mat3x3<f32>(vec3<f32>(c, s, 0.0), vec3<f32>(-s, c, 0.0), vec3<f32>(0.0, 0.0, 1.0));
}

// Swing as the rotation vector (sx, 0, sz), Rodrigues' formula with the
// unnormalised vector, Taylor series near zero (as body::swing).
fn swing(sx: f32, sz: f32) -> mat3x3<f32> {
    let a2 = sx * sx + sz * sz;
    var s: f32;
    var c: f32;
    if (a2 < 1e-8) {
        s = 1.0 - a2 / 6.0;
        c = 0.5 - a2 / 24.0;
    } else {
        let a = sqrt(a2);
        s = sin(a) / a;
        c = (1.0 - cos(a)) / a2;
    }
    let k = mat3x3<f32>(vec3<f32>(0.0, sz, 0.0), vec3<f32>(-sz, 0.0, sx), vec3<f32>(0.0, -sx, 0.0));
    let i = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    return i + k * s + (k * k) * c;
}

fn swing_twist(sx: f32, sz: f32, twist: f32) -> mat3x3<f32> {
    return swing(sx, sz) * rot_y(twist);
}

// Joints in HumanEva order and limb frames in limb order (body.rs `Skeleton`).
struct Skeleton {
    joints: array<vec3<f32>, 15>,
    frames: array<mat3x3<f32>, 10>,
    root: mat3x3<f32>,
}

// Forward kinematics of one pose (body::forward_kinematics).
fn forward_kinematics(body: Body, p: array<f32, POSE_DIM>) -> Skeleton {
    var sk: Skeleton;
    let pelvis = vec3<f32>(p[P_ROOT_TX], p[P_ROOT_TY], p[P_ROOT_TZ]);
    let root = rot_y(p[P_ROOT_YAW]) * rot_x(p[P_ROOT_PITCH]) * rot_z(p[P_ROOT_ROLL]);
    let torso = root * swing_twist(p[P_TORSO_SWING_X], p[P_TORSO_SWING_Z], p[P_TORSO_TWIST]);
    let thorax = pelvis + torso * vec3<f32>(0.0, limb_length(body, 0u), 0.0);
    let neck = torso * swing_twist(p[P_NECK_SWING_X], p[P_NECK_SWING_Z], p[P_NECK_TWIST]);
    let head = thorax + neck * vec3<f32>(0.0, limb_length(body, 1u), 0.0);
    sk.joints[0] = pelvis;
    sk.joints[1] = thorax;
    sk.joints[2] = head;
    sk.frames[0] = torso;
    sk.frames[1] = neck;
    sk.root = root;

    // Arms (side 0 left, 1 right): the elbow bends forward, about the upper arm's −x.
    for (var side = 0u; side < 2u; side++) {
        let base = P_L_SHOULDER_SWING_X + side * (P_R_SHOULDER_SWING_X - P_L_SHOULDER_SWING_X);
        let shoulder = thorax + torso * body.shoulder_offset[side].xyz;
        let upper = torso * swing_twist(p[base], p[base + 1u], p[base + 2u]);
        let elbow = shoulder + upper * vec3<f32>(0.0, -limb_length(body, 2u + 2u * side), 0.0);
        let lower = upper * rot_x(-p[base + 3u]);
        let wrist = elbow + lower * vec3<f32>(0.0, -limb_length(body, 3u + 2u * side), 0.0);
        sk.joints[3u + 3u * side] = shoulder;
        sk.joints[4u + 3u * side] = elbow;
        sk.joints[5u + 3u * side] = wrist;
        sk.frames[2u + 2u * side] = upper;
        sk.frames[3u + 2u * side] = lower;
    }
    // Legs: the knee bends backward, about the thigh's +x.
    for (var side = 0u; side < 2u; side++) {
        let base = P_L_HIP_SWING_X + side * (P_R_HIP_SWING_X - P_L_HIP_SWING_X);
        let hip = pelvis + root * body.hip_offset[side].xyz;
        let upper = root * swing_twist(p[base], p[base + 1u], p[base + 2u]);
        let knee = hip + upper * vec3<f32>(0.0, -limb_length(body, 6u + 2u * side), 0.0);
        let lower = upper * rot_x(p[base + 3u]);
        let ankle = knee + lower * vec3<f32>(0.0, -limb_length(body, 7u + 2u * side), 0.0);
        sk.joints[9u + 3u * side] = hip;
        sk.joints[10u + 3u * side] = knee;
        sk.joints[11u + 3u * side] = ankle;
        sk.frames[6u + 2u * side] = upper;
        sk.frames[7u + 2u * side] = lower;
    }
    return sk;
}
