// detect/concat_part.wgsl — one input of a CONCATENATION: its `outer` rows
// (in_shape.x) of in_shape.y values into the output's rows of out_shape.y
// values at offset extra.y. CPU mirror: detect::ops::concatenation.

// @include shared/tensor.wgsl
// @include shared/one_input.wgsl

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    let n = p.in_shape.y;
    if (e >= p.in_shape.x * n) {
        return;
    }
    let row = e / n;
    out[row * p.out_shape.y + p.extra.y + e % n] = activate(x[e], p.extra.x);
}
