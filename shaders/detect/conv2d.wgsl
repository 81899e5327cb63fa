// detect/conv2d.wgsl — CONV_2D: one invocation per output element.
// CPU mirror: detect::ops::conv2d (the same sum, tap by tap, channel by channel, from the bias).
// The weights [kh][kw][in][out] (TFLite's [out][kh][kw][in] rearranged by the host), so that the
// invocations of a workgroup, neighbouring output channels of one pixel, read neighbouring weights.

// @include shared/tensor.wgsl

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> weights: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let e = element(gid, p);
    if (e >= p.out_shape.w) {
        return;
    }
    let co = p.out_shape.z;
    let o = e % co;
    let ox = (e / co) % p.out_shape.y;
    let oy = e / (co * p.out_shape.y);
    let cin = p.in_shape.z;
    var acc = bias[o];
    for (var ky = 0u; ky < p.kernel.x; ky++) {
        let iy = i32(oy * p.kernel.z + ky * p.dilation_pad.x) - i32(p.dilation_pad.z);
        if (iy < 0 || iy >= i32(p.in_shape.x)) {
            continue;
        }
        for (var kx = 0u; kx < p.kernel.y; kx++) {
            let ix = i32(ox * p.kernel.w + kx * p.dilation_pad.y) - i32(p.dilation_pad.w);
            if (ix < 0 || ix >= i32(p.in_shape.y)) {
                continue;
            }
            let xb = (u32(iy) * p.in_shape.y + u32(ix)) * cin;
            let wb = (ky * p.kernel.y + kx) * cin;
            for (var ci = 0u; ci < cin; ci++) {
                acc += x[xb + ci] * weights[(wb + ci) * co + o];
            }
        }
    }
    out[e] = activate(acc, p.extra.x);
}
