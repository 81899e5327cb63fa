// detect/depth_to_space.wgsl — DEPTH_TO_SPACE, block extra.y:
// out[y·b + i, x·b + j, c] = in[y, x, (i·b + j)·C + c]. CPU mirror: detect::ops::depth_to_space.

// @include shared/tensor.wgsl
// @include shared/one_input.wgsl

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    let b = p.extra.y;
    let at = coords(e, p);
    let oy = at.x;
    let ox = at.y;
    let c = at.z;
    let src = ((oy / b) * p.in_shape.y + ox / b) * p.in_shape.z + ((oy % b) * b + ox % b) * p.out_shape.z + c;
    out[e] = x[src];
}
