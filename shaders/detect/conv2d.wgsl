// detect/conv2d.wgsl — CONV_2D: one invocation per CONV_PIXELS output pixels of a row and
// four neighbouring output channels (a vec4 of weights per input channel).
// CPU mirror: detect::ops::conv2d (the same sum, tap by tap, channel by channel, from the bias).
// The weights [kh][kw][in][out padded to a multiple of 4] (TFLite's [out][kh][kw][in]
// rearranged by the host), the bias padded alike.

// @include shared/tensor.wgsl

@group(0) @binding(0) var<uniform> p: OpParams;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> weights: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> bias: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

// Output pixels an invocation computes, side by side along a row.
const CONV_PIXELS: u32 = 4u;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    // extra.y: the output channels in fours; extra.z: a row's pixels in blocks of CONV_PIXELS.
    let e = element(gid, p);
    let c4 = p.extra.y;
    let nb = p.extra.z;
    if (e >= p.out_shape.x * nb * c4) {
        return;
    }
    let o4 = e % c4;
    let ox0 = ((e / c4) % nb) * CONV_PIXELS;
    let oy = e / (c4 * nb);
    let cin = p.in_shape.z;
    let b = bias[o4];
    var acc = array<vec4<f32>, 4>(b, b, b, b);
    for (var ky = 0u; ky < p.kernel.x; ky++) {
        let iy = i32(oy * p.kernel.z + ky * p.dilation_pad.x) - i32(p.dilation_pad.z);
        if (iy < 0 || iy >= i32(p.in_shape.x)) {
            continue;
        }
        for (var kx = 0u; kx < p.kernel.y; kx++) {
            let wb = (ky * p.kernel.y + kx) * cin;
            for (var q = 0u; q < CONV_PIXELS; q++) {
                let ix = i32((ox0 + q) * p.kernel.w + kx * p.dilation_pad.y) - i32(p.dilation_pad.w);
                if (ox0 + q >= p.out_shape.y || ix < 0 || ix >= i32(p.in_shape.y)) {
                    continue;
                }
                let xb = (u32(iy) * p.in_shape.y + u32(ix)) * cin;
                var a = acc[q];
                for (var ci = 0u; ci < cin; ci++) {
                    a += x[xb + ci] * weights[(wb + ci) * c4 + o4];
                }
                acc[q] = a;
            }
        }
    }
    let co = p.out_shape.z;
    for (var q = 0u; q < CONV_PIXELS; q++) {
        if (ox0 + q >= p.out_shape.y) {
            break;
        }
        let base = (oy * p.out_shape.y + ox0 + q) * co + 4u * o4;
        for (var k = 0u; k < 4u; k++) {
            if (4u * o4 + k < co) {
                out[base + k] = activate(acc[q][k], p.extra.x);
            }
        }
    }
}
