// likelihood.wgsl — the per-particle log-likelihood of steered filter
// responses. CPU mirror: src/gpu/mirror/likelihood.rs, which is the
// reference `likelihood::evaluate`; every function below has its twin
// there (named in its comment) and must mean the same.
//
// Work decomposition: the override LIMB_SPLIT chooses between one
// invocation per particle (false, the default) and one per (particle,
// limb) (true: invocation limb·count + particle, each writing its limb's
// sum for the host to add). Every invocation needs all ten limb views for
// the occlusion tests, so the split form repeats forward kinematics and
// the views ten times to spread the sample points wider; `sillywalk bench
// --both-decompositions` measures the two (README, "GPU"), and the default
// is the one that was faster where measured.

// @include shared/pose.wgsl
// @include shared/body.wgsl

const NUM_LIMBS: u32 = 10u;
const NEAR_M: f32 = 0.05;
const CUE_EDGE: u32 = 1u;
const CUE_RIDGE: u32 = 2u;
const CUE_MOTION: u32 = 4u;
const HAS_PREV: u32 = 8u;
const PER_LIMB: u32 = 16u;
const CUE_KEYPOINTS: u32 = 32u;
const NUM_JOINTS: u32 = 15u;
const KEYPOINT_FAR_PX: f32 = 10000.0;
// body::face_feet_points: the joints and limbs it hangs the nose, toes
// and heels on, and where, as fractions of the head and the shins.
const J_THORAX: u32 = 1u;
const J_L_ANKLE: u32 = 11u;
const J_R_ANKLE: u32 = 14u;
const LIMB_HEAD: u32 = 1u;
const LIMB_L_SHIN: u32 = 7u;
const LIMB_R_SHIN: u32 = 9u;
const NOSE_ALONG_HEAD: f32 = 0.5;
const NOSE_FORWARD_HEAD: f32 = 0.35;
const FOOT_BELOW_SHIN: f32 = 0.15;
const TOE_FORWARD_SHIN: f32 = 0.35;
const HEEL_BACK_SHIN: f32 = 0.12;

override LIMB_SPLIT: bool = false;

// The model, fixed when the pipeline is built (host: `model_constants`),
// so that the compiler can unroll the edge cue's loop over its scales and
// fold what depends on the model alone (the scales' logarithms, the
// occlusion mix's q, which ridge tables are one value): the same numbers
// as the parameter block's `n_edge_scales`, `edge_scales`, `spacing`,
// `max_points`, `q_visible`, `q_occluded`, `n_scales`, `scales` and
// `motion_scale` (which the CPU mirror reads) and `table_at[8 + s].z`.
// No defaults: the host gives every one (those past the model's scales
// are never read).
override N_EDGE_SCALES: u32;
override EDGE_SCALE_0: u32;
override EDGE_SCALE_1: u32;
override EDGE_SCALE_2: u32;
override EDGE_SCALE_3: u32;
override SPACING: f32;
override MAX_POINTS: u32;
override Q_VISIBLE: f32;
override Q_OCCLUDED: f32;
override N_SCALES: u32;
override SCALE_0: f32;
override SCALE_1: f32;
override SCALE_2: f32;
override SCALE_3: f32;
override SCALE_4: f32;
override SCALE_5: f32;
override SCALE_6: f32;
override SCALE_7: f32;
override MOTION_SCALE: u32;
// Bit s: ridge scale s's table is one value (likelihood::Table::constant).
override RIDGE_CONSTANT: u32;

// Host twin: `LkParams` in src/gpu/likelihood.rs.
struct LkParams {
    count: u32,
    flags: u32,
    n_scales: u32,
    max_points: u32,
    width: u32,
    height: u32,
    motion_scale: u32,
    n_edge_scales: u32,
    edge_scales: vec4<u32>,
    spacing: f32,
    q_visible: f32,
    q_occluded: f32,
    _pad0: f32,
    scales: array<vec4<f32>, 2>,
    // Cameras: (fx, fy, cx, cy), the rotation's rows, the centre.
    cam_k: vec4<f32>,
    cam_r: array<vec4<f32>, 3>,
    cam_c: vec4<f32>,
    prev_k: vec4<f32>,
    prev_r: array<vec4<f32>, 3>,
    prev_c: vec4<f32>,
    // Tables: edge per scale (0..7), ridge per scale (8..15), motion (16):
    // (lo, hi) and (bins, offset into `tables`, 1 where every bin holds one
    // value: likelihood::Table::constant, a response not read).
    table_range: array<vec4<f32>, 17>,
    table_at: array<vec4<u32>, 17>,
    // The texture layer of group g's scale s (0 edge, 1 ridge, 2 smooth) at
    // layers[2g + s/4][s % 4]: its rank among the group's computed scales.
    layers: array<vec4<u32>, 6>,
    // The frame's keypoints (u, v, confidence, 0) and the term's (σ px, ν,
    // weight, the nose's, toes' and heels' weight against a joint's).
    kp: array<vec4<f32>, 15>,
    kp_term: vec4<f32>,
    // The frame's nose, toes and heels (u, v, confidence, 0), in
    // FaceFeet::NAMES' order; confidence 0 where not seen.
    ff: array<vec4<f32>, 5>,
}

@group(0) @binding(0) var<uniform> params: LkParams;
@group(0) @binding(1) var<storage, read> body: Body;
// The tables, four floats a slot (a uniform block: on lavapipe a lane's
// read of it is a gather, where a storage buffer's is a loop over lanes).
@group(0) @binding(2) var<uniform> tables: array<vec4<f32>, 512>;
// The filter bank, a layer a scale that computes the group (`layer_of`;
// host: `cue_layers`):
// the edge cue's (fx, fy), the ridge cue's (fxx, fxy, fyy, 0), the
// smoothed frame, and the previous frame's smoothed frame. A texel's
// channels come in one fetch.
@group(0) @binding(3) var edge_now: texture_2d_array<f32>;
@group(0) @binding(4) var ridge_now: texture_2d_array<f32>;
@group(0) @binding(5) var smooth_now: texture_2d_array<f32>;
@group(0) @binding(6) var smooth_prev: texture_2d_array<f32>;
// Poses then previous poses, POSE_DIM floats each.
@group(0) @binding(7) var<storage, read> poses: array<f32>;
@group(0) @binding(8) var<storage, read_write> out_total: array<f32>;
@group(0) @binding(9) var<storage, read_write> out_limb: array<f32>;

fn layer_of(group: u32, scale: u32) -> u32 {
    return params.layers[2u * group + scale / 4u][scale % 4u];
}

fn table_at(k: u32) -> f32 {
    return tables[k / 4u][k % 4u];
}

// likelihood::Table::lookup
fn table_lookup(t: u32, f: f32) -> f32 {
    let lo = params.table_range[t].x;
    let hi = params.table_range[t].y;
    let n = params.table_at[t].x;
    let base = params.table_at[t].y;
    let x = clamp((f - lo) / (hi - lo) * f32(n) - 0.5, 0.0, f32(n - 1u));
    let i0 = min(u32(floor(x)), n - 2u);
    let w = x - f32(i0);
    let a = table_at(base + i0);
    let b = table_at(base + min(i0 + 1u, n - 1u));
    return a + w * (b - a);
}

// The ridge log-ratio of scale s at a point: its table's one value without
// a read where the table is constant (its planes are not computed).
fn ridge_lr(s: u32, p: vec2<f32>, dir: vec2<f32>) -> f32 {
    let t = 8u + s;
    if ((RIDGE_CONSTANT & (1u << s)) != 0u) {
        return table_at(params.table_at[t].y);
    }
    return table_lookup(t, ridge_response(s, p.x, p.y, dir));
}

// cues::bilinear_weights: the four texels and two weights of a read; all
// planes of a frame have one size. Callers only sample where border_fade >
// 0, i.e. inside; outside, the weights read 0.
struct Bilerp {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
    fx: f32,
    fy: f32,
    inside: bool,
}

fn bilerp(u: f32, v: f32) -> Bilerp {
    var b: Bilerp;
    let w = params.width;
    let h = params.height;
    let x = u - 0.5;
    let y = v - 0.5;
    b.inside = x >= 0.0 && y >= 0.0 && x <= f32(w - 1u) && y <= f32(h - 1u);
    if (!b.inside) {
        return b;
    }
    b.x0 = min(u32(floor(x)), w - 2u);
    b.y0 = min(u32(floor(y)), h - 2u);
    b.fx = x - f32(b.x0);
    b.fy = y - f32(b.y0);
    b.x1 = min(b.x0 + 1u, w - 1u);
    b.y1 = min(b.y0 + 1u, h - 1u);
    return b;
}

// FrameCues::sample_channels: a group's channels (the texel's components)
// through a Bilerp, each channel as cues::bilinear reads it.
fn read_group(t: texture_2d_array<f32>, layer: u32, b: Bilerp) -> vec4<f32> {
    if (!b.inside) {
        return vec4<f32>(0.0);
    }
    let a = textureLoad(t, vec2<u32>(b.x0, b.y0), layer, 0);
    let c = textureLoad(t, vec2<u32>(b.x1, b.y0), layer, 0);
    let d = textureLoad(t, vec2<u32>(b.x0, b.y1), layer, 0);
    let e = textureLoad(t, vec2<u32>(b.x1, b.y1), layer, 0);
    let top = a + b.fx * (c - a);
    let bot = d + b.fx * (e - d);
    return top + b.fy * (bot - top);
}

// cues::steer_edge_dir, as |f_e|; dir = (cos θ, sin θ).
fn edge_response(scale: u32, u: f32, v: f32, dir: vec2<f32>) -> f32 {
    let f = read_group(edge_now, layer_of(0u, scale), bilerp(u, v));
    return abs(dir.y * f.x - dir.x * f.y);
}

// cues::steer_ridge_dir
fn ridge_response(scale: u32, u: f32, v: f32, dir: vec2<f32>) -> f32 {
    let f = read_group(ridge_now, layer_of(1u, scale), bilerp(u, v));
    let fxx = f.x;
    let fxy = f.y;
    let fyy = f.z;
    let s = dir.y;
    let c = dir.x;
    let across = s * s * fxx + c * c * fyy - 2.0 * s * c * fxy;
    let along = c * c * fxx + s * s * fyy + 2.0 * s * c * fxy;
    return abs(across) - abs(along);
}

struct Camera {
    k: vec4<f32>,
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
    c: vec3<f32>,
}

fn cam_now() -> Camera {
    return Camera(params.cam_k, params.cam_r[0].xyz, params.cam_r[1].xyz, params.cam_r[2].xyz, params.cam_c.xyz);
}

fn cam_prev() -> Camera {
    return Camera(params.prev_k, params.prev_r[0].xyz, params.prev_r[1].xyz, params.prev_r[2].xyz, params.prev_c.xyz);
}

// PinholeCamera::to_camera
fn to_camera(cam: Camera, p: vec3<f32>) -> vec3<f32> {
    let d = p - cam.c;
    return vec3<f32>(dot(cam.r0, d), dot(cam.r1, d), dot(cam.r2, d));
}

fn project(cam: Camera, p: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(cam.k.x * p.x / p.z + cam.k.z, cam.k.y * p.y / p.z + cam.k.w);
}

// glam's Vec3::any_orthonormal_vector (Duff et al., "Building an
// orthonormal basis, revisited"), which camera::silhouette uses.
fn any_orthonormal(v: vec3<f32>) -> vec3<f32> {
    let sgn = select(-1.0, 1.0, v.z >= 0.0);
    let a = -1.0 / (sgn + v.z);
    let b = v.x * v.y * a;
    return vec3<f32>(b, sgn + v.y * v.y * a, -v.y);
}

// likelihood::LimbView
struct LimbView {
    a: vec3<f32>,
    b: vec3<f32>,
    pa: vec2<f32>,
    pb: vec2<f32>,
    ra: f32,
    rb: f32,
    l0a: vec2<f32>,
    l0b: vec2<f32>,
    l1a: vec2<f32>,
    l1b: vec2<f32>,
    side: f32,
    valid: bool,
    reach_min: vec2<f32>,
    reach_max: vec2<f32>,
    z_min: f32,
}

// body::LIMB_JOINTS in closed form: limbs come in chains of two
// (torso–head, upper–lower arm, thigh–shin), limb l runs from joint
// 3·(l/2) + l%2 to the next joint.
fn limb_joint_a(l: u32) -> u32 {
    return 3u * (l / 2u) + (l % 2u);
}

fn limb_joint_b(l: u32) -> u32 {
    return limb_joint_a(l) + 1u;
}

fn limb_radius(l: u32, end: u32) -> f32 {
    let i = 2u * l + end;
    return body.radii[i / 4u][i % 4u];
}

// likelihood::limb_views for one limb (with camera::silhouette, w = a, r0 = ra).
fn limb_view(sk: Skeleton, cam: Camera, l: u32) -> LimbView {
    var v: LimbView;
    v.a = to_camera(cam, sk.joints[limb_joint_a(l)]);
    v.b = to_camera(cam, sk.joints[limb_joint_b(l)]);
    v.ra = limb_radius(l, 0u);
    v.rb = limb_radius(l, 1u);
    v.valid = v.a.z > NEAR_M && v.b.z > NEAR_M;
    v.side = 0.0;
    v.l0a = vec2<f32>(0.0);
    v.l0b = vec2<f32>(0.0);
    v.l1a = vec2<f32>(0.0);
    v.l1b = vec2<f32>(0.0);
    v.reach_min = vec2<f32>(0.0);
    v.reach_max = vec2<f32>(0.0);
    v.z_min = 0.0;
    if (!v.valid) {
        v.pa = vec2<f32>(0.0);
        v.pb = vec2<f32>(0.0);
        return v;
    }
    v.pa = project(cam, v.a);
    v.pb = project(cam, v.b);
    v.z_min = min(v.a.z, v.b.z);
    let grow = vec2<f32>(max(v.ra, v.rb) * cam.k.x / v.z_min + 0.5);
    v.reach_min = min(v.pa, v.pb) - grow;
    v.reach_max = max(v.pa, v.pb) + grow;
    let axis_v = v.b - v.a;
    let len = length(axis_v);
    var c = 1.0;
    if (len >= 1e-9) {
        let axis = axis_v / len;
        let k = (v.rb - v.ra) / len;
        let e1 = any_orthonormal(axis);
        let e2 = cross(axis, e1);
        let w1 = dot(v.a, e1);
        let w2 = dot(v.a, e2);
        let rho = sqrt(w1 * w1 + w2 * w2);
        if (rho >= 1e-9) {
            c = (k * dot(axis, v.a) - v.ra) / rho;
            if (abs(c) < 1.0) {
                // camera::silhouette: φ = β ± δ without transcendentals.
                let cb = w1 / rho;
                let sb = w2 / rho;
                let sd = sqrt(max(1.0 - c * c, 0.0));
                let ep = e1 * (cb * c - sb * sd) + e2 * (sb * c + cb * sd);
                let em = e1 * (cb * c + sb * sd) + e2 * (sb * c - cb * sd);
                let g0a = v.a + ep * v.ra;
                let g0b = v.b + ep * v.rb;
                let g1a = v.a + em * v.ra;
                let g1b = v.b + em * v.rb;
                if (g0a.z > NEAR_M && g0b.z > NEAR_M && g1a.z > NEAR_M && g1b.z > NEAR_M) {
                    v.l0a = project(cam, g0a);
                    v.l0b = project(cam, g0b);
                    v.l1a = project(cam, g1a);
                    v.l1b = project(cam, g1b);
                }
            } else {
                c = clamp(c, -1.0, 1.0);
            }
        }
    }
    v.side = sqrt(max(1.0 - c * c, 0.0));
    return v;
}

// likelihood::line_samples: how many points, their spacing, and the
// fractional weight of the last.
struct Samples {
    full: u32,
    frac: f32,
    s: f32,
}

fn line_samples(len: f32) -> Samples {
    var r: Samples;
    r.full = 0u;
    r.frac = 0.0;
    r.s = 1.0;
    if (!(len > 1e-6)) {
        return r;
    }
    let mp = MAX_POINTS;
    r.s = max(SPACING, len / f32(mp));
    let n = len / r.s;
    r.full = min(u32(floor(n)), mp);
    r.frac = max(n - f32(r.full), 0.0);
    if (r.full >= mp) {
        r.frac = 0.0;
    }
    return r;
}

// Point i of a line: (fraction along it, weight).
fn sample_point(sm: Samples, len: f32, i: u32) -> vec2<f32> {
    if (i < sm.full) {
        return vec2<f32>((f32(i) + 0.5) * sm.s / len, 1.0);
    }
    return vec2<f32>((f32(sm.full) + 0.5 * sm.frac) * sm.s / len, sm.frac);
}

fn point_count(sm: Samples) -> u32 {
    return sm.full + select(0u, 1u, sm.frac > 0.0);
}

// likelihood::border_fade
fn border_fade(u: f32, v: f32) -> f32 {
    let m = min(min(u - 0.5, v - 0.5), min(f32(params.width) - 0.5 - u, f32(params.height) - 0.5 - v));
    return clamp(m * 0.5, 0.0, 1.0);
}

// likelihood::occluders: of the limbs sharing no joint with limb l (those
// of another chain, l/2 != m/2, which a test checks against
// body::LIMB_JOINTS), those that may hide some point of it (bit m for
// limb m), from the bounding box of its outline and axis and its depth
// range, with a margin (1 px, 1 cm) beyond any rounding of a point.
fn occluders(views: ptr<function, array<LimbView, 10>>, l: u32) -> u32 {
    let v = (*views)[l];
    let lo = min(min(min(v.pa, v.pb), min(v.l0a, v.l0b)), min(v.l1a, v.l1b)) - vec2<f32>(1.0);
    let hi = max(max(max(v.pa, v.pb), max(v.l0a, v.l0b)), max(v.l1a, v.l1b)) + vec2<f32>(1.0);
    let z_far = max(v.a.z, v.b.z) + 0.01;
    var mask = 0u;
    for (var m = 0u; m < NUM_LIMBS; m++) {
        let o = (*views)[m];
        let apart = m / 2u == l / 2u || !o.valid || o.z_min >= z_far || hi.x < o.reach_min.x || hi.y < o.reach_min.y
            || lo.x > o.reach_max.x || lo.y > o.reach_max.y;
        if (!apart) {
            mask |= 1u << m;
        }
    }
    return mask;
}

// likelihood::occlusion_among: how hidden a point is behind the limbs of
// `mask` (occluders' bits).
fn occlusion(views: ptr<function, array<LimbView, 10>>, mask: u32, p: vec2<f32>, z: f32, fx: f32) -> f32 {
    var occ = 0.0;
    var bits = mask;
    while (bits != 0u) {
        let m = firstTrailingBit(bits);
        bits &= bits - 1u;
        let v = (*views)[m];
        // likelihood::occlusion's exact early outs.
        if (v.z_min >= z || p.x < v.reach_min.x || p.y < v.reach_min.y || p.x > v.reach_max.x || p.y > v.reach_max.y) {
            continue;
        }
        let d = v.pb - v.pa;
        let dd = dot(d, d);
        var t = 0.0;
        if (dd > 1e-9) {
            t = clamp(dot(p - v.pa, d) / dd, 0.0, 1.0);
        }
        let q = v.pa + d * t;
        let dist = distance(p, q);
        let zm = v.a.z + t * (v.b.z - v.a.z);
        let r_px = (v.ra + t * (v.rb - v.ra)) * fx / zm;
        let inside = clamp(r_px - dist + 0.5, 0.0, 1.0);
        let front = clamp((z - zm) / 0.03, 0.0, 1.0);
        occ = max(occ, inside * front);
    }
    return occ;
}

// likelihood::mix_term
fn mix_term(lr: f32, hidden: f32) -> f32 {
    let q = Q_VISIBLE + (Q_OCCLUDED - Q_VISIBLE) * hidden;
    return log(q * exp(lr) + 1.0 - q);
}

// (In closed form, not a function-local array, which lavapipe indexes
// through memory.)
fn edge_scale(e: u32) -> u32 {
    switch e {
        case 0u: { return EDGE_SCALE_0; }
        case 1u: { return EDGE_SCALE_1; }
        case 2u: { return EDGE_SCALE_2; }
        default: { return EDGE_SCALE_3; }
    }
}

fn scale_sigma(k: u32) -> f32 {
    switch k {
        case 0u: { return SCALE_0; }
        case 1u: { return SCALE_1; }
        case 2u: { return SCALE_2; }
        case 3u: { return SCALE_3; }
        case 4u: { return SCALE_4; }
        case 5u: { return SCALE_5; }
        case 6u: { return SCALE_6; }
        default: { return SCALE_7; }
    }
}

// likelihood::ridge_scales: (s0, s1) and the blend weight.
struct RidgeScales {
    s0: u32,
    s1: u32,
    w: f32,
}

fn ridge_scales(w_px: f32) -> RidgeScales {
    let goal = log(max(w_px / sqrt(6.0), 1e-3));
    let n = N_SCALES;
    if (n == 1u || goal <= log(scale_sigma(0u))) {
        return RidgeScales(0u, 0u, 0.0);
    }
    for (var k = 0u; k < n - 1u; k++) {
        let a = log(scale_sigma(k));
        let b = log(scale_sigma(k + 1u));
        if (goal <= b) {
            return RidgeScales(k, k + 1u, (goal - a) / (b - a));
        }
    }
    return RidgeScales(n - 1u, n - 1u, 0.0);
}

fn edge_line(views: ptr<function, array<LimbView, 10>>, l: u32, occ_mask: u32, p0: vec2<f32>, p1: vec2<f32>, fx: f32) -> f32 {
    let v = (*views)[l];
    let d = p1 - p0;
    let len = length(d);
    let sm = line_samples(len);
    let n = point_count(sm);
    let dir = d / max(len, 1e-30);
    var acc = 0.0;
    for (var i = 0u; i < n; i++) {
        let tw = sample_point(sm, len, i);
        let p = p0 + d * tw.x;
        let fade = border_fade(p.x, p.y);
        if (fade <= 0.0) {
            continue;
        }
        let z = v.a.z + tw.x * (v.b.z - v.a.z);
        let hidden = 1.0 - (1.0 - occlusion(views, occ_mask, p, z, fx)) * v.side;
        for (var e = 0u; e < N_EDGE_SCALES; e++) {
            let s = edge_scale(e);
            let lr = table_lookup(s, edge_response(s, p.x, p.y, dir));
            acc += tw.y * fade * mix_term(lr, hidden);
        }
    }
    return acc;
}

// body::face_feet_points: the nose in front of the head segment's middle,
// each toe in front of and below its ankle, each heel behind it.
fn face_feet_point(sk: Skeleton, i: u32) -> vec3<f32> {
    if (i == 0u) {
        let head = limb_length(body, LIMB_HEAD);
        return sk.joints[J_THORAX] + sk.frames[LIMB_HEAD] * vec3<f32>(0.0, NOSE_ALONG_HEAD * head, NOSE_FORWARD_HEAD * head);
    }
    // Toe, heel of the left foot, then of the right.
    let left = i < 3u;
    let limb = select(LIMB_R_SHIN, LIMB_L_SHIN, left);
    let ankle = select(J_R_ANKLE, J_L_ANKLE, left);
    let along = select(-HEEL_BACK_SHIN, TOE_FORWARD_SHIN, i == 1u || i == 3u);
    return sk.joints[ankle] + sk.frames[limb] * (limb_length(body, limb) * vec3<f32>(0.0, -FOOT_BELOW_SHIN, along));
}

// How far a point misses its keypoint, squared px (a point behind the camera: far).
fn keypoint_miss(cam: Camera, p: vec3<f32>, seen: vec2<f32>) -> f32 {
    let xc = to_camera(cam, p);
    if (xc.z < NEAR_M) {
        return KEYPOINT_FAR_PX * KEYPOINT_FAR_PX;
    }
    let d = project(cam, xc) - seen;
    return dot(d, d);
}

// likelihood::keypoint_term: each joint against its keypoint, then the
// nose, toes and heels against theirs, through a 2D Student-t error, a
// missing keypoint (confidence 0) neutral.
fn keypoint_term(sk: Skeleton, cam: Camera) -> f32 {
    let sigma = params.kp_term.x;
    let nu = params.kp_term.y;
    let inv = 1.0 / (nu * sigma * sigma);
    var acc = 0.0;
    for (var j = 0u; j < NUM_JOINTS; j++) {
        let k = params.kp[j];
        if (k.z > 0.0) {
            acc += k.z * log(1.0 + keypoint_miss(cam, sk.joints[j], k.xy) * inv);
        }
    }
    for (var i = 0u; i < 5u; i++) {
        let k = params.ff[i];
        let c = k.z * params.kp_term.w;
        if (c > 0.0) {
            acc += c * log(1.0 + keypoint_miss(cam, face_feet_point(sk, i), k.xy) * inv);
        }
    }
    return -params.kp_term.z * 0.5 * (nu + 2.0) * acc;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    var i = gid.x;
    var l_first = 0u;
    var l_end = NUM_LIMBS;
    if (LIMB_SPLIT) {
        // Limb-major: neighbouring invocations weigh one limb of
        // neighbouring particles, so a SIMD group reads one region.
        i = gid.x % max(params.count, 1u);
        l_first = gid.x / max(params.count, 1u);
        l_end = l_first + 1u;
        if (l_first >= NUM_LIMBS) {
            return;
        }
    }
    if (i >= params.count) {
        return;
    }
    var p: array<f32, POSE_DIM>;
    var q: array<f32, POSE_DIM>;
    for (var k = 0u; k < POSE_DIM; k++) {
        p[k] = poses[i * POSE_DIM + k];
        q[k] = poses[(params.count + i) * POSE_DIM + k];
    }
    let cam = cam_now();
    let fx = cam.k.x;
    let sk = forward_kinematics(body, p);
    var views: array<LimbView, 10>;
    for (var l = 0u; l < NUM_LIMBS; l++) {
        views[l] = limb_view(sk, cam, l);
    }
    let use_motion = (params.flags & CUE_MOTION) != 0u && (params.flags & HAS_PREV) != 0u;
    var pviews: array<LimbView, 10>;
    if (use_motion) {
        let pcam = cam_prev();
        let psk = forward_kinematics(body, q);
        for (var l = l_first; l < l_end; l++) {
            pviews[l] = limb_view(psk, pcam, l);
        }
    }
    var total = 0.0;
    for (var l = l_first; l < l_end; l++) {
        let v = views[l];
        var limb_sum = 0.0;
        if (v.valid) {
            let occ_mask = occluders(&views, l);
            if ((params.flags & CUE_EDGE) != 0u && v.side > 0.0) {
                limb_sum += edge_line(&views, l, occ_mask, v.l0a, v.l0b, fx);
                limb_sum += edge_line(&views, l, occ_mask, v.l1a, v.l1b, fx);
            }
            let use_ridge = (params.flags & CUE_RIDGE) != 0u;
            if (use_ridge || use_motion) {
                let d = v.pb - v.pa;
                let len = length(d);
                let sm = line_samples(len);
                let n = point_count(sm);
                var dir = vec2<f32>(1.0, 0.0);
                if (len > 1e-6) {
                    dir = d / len;
                }
                let zmid = 0.5 * (v.a.z + v.b.z);
                let w_px = (v.ra + v.rb) * fx / zmid;
                let rs = ridge_scales(w_px);
                var racc = 0.0;
                var macc = 0.0;
                for (var k = 0u; k < n; k++) {
                    let tw = sample_point(sm, len, k);
                    let pt = v.pa + d * tw.x;
                    let fade = border_fade(pt.x, pt.y);
                    if (fade <= 0.0) {
                        continue;
                    }
                    let z = v.a.z + tw.x * (v.b.z - v.a.z);
                    let hidden = occlusion(&views, occ_mask, pt, z, fx);
                    if (use_ridge) {
                        let lr0 = ridge_lr(rs.s0, pt, dir);
                        let lr1 = ridge_lr(rs.s1, pt, dir);
                        racc += tw.y * fade * mix_term(lr0 + rs.w * (lr1 - lr0), hidden);
                    }
                    if (use_motion) {
                        let pvl = pviews[l];
                        if (!pvl.valid) {
                            continue;
                        }
                        let xc = mix(v.a, v.b, tw.x);
                        let xp = mix(pvl.a, pvl.b, tw.x);
                        let pc = project(cam, xc);
                        let pp = project(cam_prev(), xp);
                        let fade2 = min(fade, min(border_fade(pc.x, pc.y), border_fade(pp.x, pp.y)));
                        if (fade2 <= 0.0) {
                            continue;
                        }
                        let ms = MOTION_SCALE;
                        let now = read_group(smooth_now, layer_of(2u, ms), bilerp(pc.x, pc.y)).x;
                        let then = read_group(smooth_prev, layer_of(2u, ms), bilerp(pp.x, pp.y)).x;
                        macc += tw.y * fade2 * mix_term(table_lookup(16u, now - then), hidden);
                    }
                }
                limb_sum += racc + macc;
            }
        }
        // The keypoint term is the whole body's, carried by limb 0.
        if (l == 0u && (params.flags & CUE_KEYPOINTS) != 0u) {
            limb_sum += keypoint_term(sk, cam);
        }
        if (LIMB_SPLIT || (params.flags & PER_LIMB) != 0u) {
            out_limb[i * NUM_LIMBS + l] = limb_sum;
        }
        total += limb_sum;
    }
    if (!LIMB_SPLIT) {
        out_total[i] = total;
    }
}
