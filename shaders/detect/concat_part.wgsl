// detect/concat_part.wgsl — one input of a CONCATENATION: its `outer` rows
// (in_shape.x) of in_shape.y values into the output's rows of out_shape.y
// values at offset extra.y. CPU mirror: detect::ops::concatenation.

// @include shared/tensor.wgsl

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> out: array<f32>;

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
