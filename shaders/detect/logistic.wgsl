// detect/logistic.wgsl — LOGISTIC. CPU mirror: detect::ops::logistic.

// @include shared/tensor.wgsl
// @include shared/one_input.wgsl

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    out[e] = 1.0 / (1.0 + exp(-x[e]));
}
