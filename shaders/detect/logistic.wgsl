// detect/logistic.wgsl — LOGISTIC. CPU mirror: detect::ops::logistic.

// @include shared/tensor.wgsl

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    out[e] = 1.0 / (1.0 + exp(-x[e]));
}
