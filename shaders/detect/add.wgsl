// detect/add.wgsl — ADD of two tensors of one shape. CPU mirror: detect::ops::add.

// @include shared/tensor.wgsl

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> a: array<f32>;
@group(0) @binding(2) var<storage, read> b: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    out[e] = activate(a[e] + b[e], p.extra.x);
}
