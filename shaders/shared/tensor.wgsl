// shared/tensor.wgsl — what the detector's operator kernels share: their
// parameters and the fused activations. One NHWC image a tensor, row-major.

// Host twin: `OpParams` in src/gpu/detect.rs.
struct OpParams {
    // The input's height, width, channels; the fourth: a second input's channels (unused by most).
    in_shape: vec4<u32>,
    // The output's height, width, channels, and its number of elements.
    out_shape: vec4<u32>,
    // Kernel height and width, stride along the height and the width.
    kernel: vec4<u32>,
    // Dilation along the height and the width, the padding before the first row and column.
    dilation_pad: vec4<u32>,
    // The fused activation, an operator's integer (depth multiplier, block size, offset), its flags, the channels padded before.
    extra: vec4<u32>,
    // The output groups per row of the dispatch (its x size × the workgroup), then unused.
    grid: vec4<u32>,
}

const ACT_NONE: u32 = 0u;
const ACT_RELU: u32 = 1u;
const ACT_RELU_N1_TO_1: u32 = 2u;
const ACT_RELU6: u32 = 3u;

// detect::tflite::Activation::apply
fn activate(x: f32, act: u32) -> f32 {
    switch act {
        case 1u: { return max(x, 0.0); }
        case 2u: { return clamp(x, -1.0, 1.0); }
        case 3u: { return clamp(x, 0.0, 6.0); }
        default: { return x; }
    }
}

// The flat index of this invocation's output element (dispatches are 2D when one row of groups is not enough).
fn element(gid: vec3<u32>, p: OpParams) -> u32 {
    return gid.x + gid.y * p.grid.x;
}

// An output element's row, column and channel.
fn coords(e: u32, p: OpParams) -> vec3<u32> {
    let c = p.out_shape.z;
    return vec3<u32>(e / (c * p.out_shape.y), (e / c) % p.out_shape.y, e % c);
}
