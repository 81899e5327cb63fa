// detect/depthwise_conv2d.wgsl — DEPTHWISE_CONV_2D: one invocation per output element.
// CPU mirror: detect::ops::depthwise_conv2d. The weights [1][kh][kw][in × multiplier];
// output channel c reads input channel c / multiplier (extra.y).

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
    let c = p.out_shape.z;
    let at = coords(e, p);
    let oy = at.x;
    let ox = at.y;
    let o = at.z;
    let ic = o / p.extra.y;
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
            acc += x[(u32(iy) * p.in_shape.y + u32(ix)) * p.in_shape.z + ic] * weights[(ky * p.kernel.y + kx) * c + o];
        }
    }
    out[e] = activate(acc, p.extra.x);
}
