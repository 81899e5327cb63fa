//! The operators of the float graph on the CPU, NHWC tensors of one image,
//! in TFLite's reference semantics (the WGSL kernels mirror these).

use super::tflite::{window_out, Activation, Window};
use rayon::prelude::*;

/// A tensor's shape as (height, width, channels) of one NHWC image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hwc {
    /// Height.
    pub h: usize,
    /// Width.
    pub w: usize,
    /// Channels.
    pub c: usize,
}

impl Hwc {
    /// From an NHWC shape `[1, h, w, c]`.
    pub fn of(shape: &[usize]) -> Hwc {
        Hwc { h: shape[1], w: shape[2], c: shape[3] }
    }

    /// The number of elements.
    pub fn len(&self) -> usize {
        self.h * self.w * self.c
    }

    /// Whether it has no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Output rows computed per parallel task.
const ROWS_PER_TASK: usize = 2;

/// A convolution's weights rearranged for the CPU: [kh][kw][in][out], so
/// that one input value multiplies a contiguous row of outputs.
#[derive(Debug, Clone)]
pub struct ConvWeights {
    /// Kernel height and width.
    pub k: (usize, usize),
    /// Input and output channels.
    pub cin: usize,
    /// Output channels.
    pub cout: usize,
    /// The weights, [kh][kw][in][out].
    pub w: Vec<f32>,
    /// The bias, [out].
    pub bias: Vec<f32>,
}

impl ConvWeights {
    /// From TFLite's [out][kh][kw][in] filter and its bias.
    pub fn from_ohwi(filter: &[f32], shape: &[usize], bias: &[f32]) -> ConvWeights {
        let (cout, kh, kw, cin) = (shape[0], shape[1], shape[2], shape[3]);
        let mut w = vec![0.0; filter.len()];
        for o in 0..cout {
            for y in 0..kh {
                for x in 0..kw {
                    for i in 0..cin {
                        w[((y * kw + x) * cin + i) * cout + o] = filter[((o * kh + y) * kw + x) * cin + i];
                    }
                }
            }
        }
        ConvWeights { k: (kh, kw), cin, cout, w, bias: bias.to_vec() }
    }
}

/// CONV_2D.
pub fn conv2d(x: &[f32], xs: Hwc, wt: &ConvWeights, win: &Window, act: Activation, os: Hwc, out: &mut [f32]) {
    let (_, pad_y) = window_out(xs.h, wt.k.0, win.stride.0, win.dilation.0, win.padding);
    let (_, pad_x) = window_out(xs.w, wt.k.1, win.stride.1, win.dilation.1, win.padding);
    let (cin, cout) = (wt.cin, wt.cout);
    out.par_chunks_mut(os.w * cout * ROWS_PER_TASK).enumerate().for_each(|(task, rows)| {
        let mut acc = vec![0f32; cout];
        for (r, row) in rows.chunks_mut(os.w * cout).enumerate() {
            let oy = task * ROWS_PER_TASK + r;
            for ox in 0..os.w {
                acc.copy_from_slice(&wt.bias);
                for ky in 0..wt.k.0 {
                    let iy = (oy * win.stride.0 + ky * win.dilation.0) as isize - pad_y as isize;
                    if iy < 0 || iy >= xs.h as isize {
                        continue;
                    }
                    for kx in 0..wt.k.1 {
                        let ix = (ox * win.stride.1 + kx * win.dilation.1) as isize - pad_x as isize;
                        if ix < 0 || ix >= xs.w as isize {
                            continue;
                        }
                        let px = &x[(iy as usize * xs.w + ix as usize) * cin..][..cin];
                        let base = (ky * wt.k.1 + kx) * cin * cout;
                        for (ci, &v) in px.iter().enumerate() {
                            if v == 0.0 {
                                continue;
                            }
                            let wrow = &wt.w[base + ci * cout..][..cout];
                            for (a, &w) in acc.iter_mut().zip(wrow) {
                                *a += v * w;
                            }
                        }
                    }
                }
                for (o, &a) in row[ox * cout..][..cout].iter_mut().zip(&acc) {
                    *o = act.apply(a);
                }
            }
        }
    });
}

/// DEPTHWISE_CONV_2D: filter [kh][kw][in × multiplier] as TFLite stores it.
#[allow(clippy::too_many_arguments)]
pub fn depthwise_conv2d(
    x: &[f32],
    xs: Hwc,
    filter: &[f32],
    k: (usize, usize),
    bias: &[f32],
    multiplier: usize,
    win: &Window,
    act: Activation,
    os: Hwc,
    out: &mut [f32],
) {
    let (_, pad_y) = window_out(xs.h, k.0, win.stride.0, win.dilation.0, win.padding);
    let (_, pad_x) = window_out(xs.w, k.1, win.stride.1, win.dilation.1, win.padding);
    let c = os.c;
    out.par_chunks_mut(os.w * c * ROWS_PER_TASK).enumerate().for_each(|(task, rows)| {
        let mut acc = vec![0f32; c];
        for (r, row) in rows.chunks_mut(os.w * c).enumerate() {
            let oy = task * ROWS_PER_TASK + r;
            for ox in 0..os.w {
                acc.copy_from_slice(bias);
                for ky in 0..k.0 {
                    let iy = (oy * win.stride.0 + ky * win.dilation.0) as isize - pad_y as isize;
                    if iy < 0 || iy >= xs.h as isize {
                        continue;
                    }
                    for kx in 0..k.1 {
                        let ix = (ox * win.stride.1 + kx * win.dilation.1) as isize - pad_x as isize;
                        if ix < 0 || ix >= xs.w as isize {
                            continue;
                        }
                        let px = &x[(iy as usize * xs.w + ix as usize) * xs.c..][..xs.c];
                        let wk = &filter[(ky * k.1 + kx) * c..][..c];
                        if multiplier == 1 {
                            for ((a, &v), &w) in acc.iter_mut().zip(px).zip(wk) {
                                *a += v * w;
                            }
                        } else {
                            for (oc, (a, &w)) in acc.iter_mut().zip(wk).enumerate() {
                                *a += px[oc / multiplier] * w;
                            }
                        }
                    }
                }
                for (o, &a) in row[ox * c..][..c].iter_mut().zip(&acc) {
                    *o = act.apply(a);
                }
            }
        }
    });
}

/// MAX_POOL_2D (padding never wins: out-of-image taps are skipped).
pub fn max_pool2d(x: &[f32], xs: Hwc, filter: (usize, usize), win: &Window, act: Activation, os: Hwc, out: &mut [f32]) {
    let (_, pad_y) = window_out(xs.h, filter.0, win.stride.0, 1, win.padding);
    let (_, pad_x) = window_out(xs.w, filter.1, win.stride.1, 1, win.padding);
    let c = xs.c;
    for oy in 0..os.h {
        for ox in 0..os.w {
            let o = &mut out[(oy * os.w + ox) * c..][..c];
            o.fill(f32::NEG_INFINITY);
            for ky in 0..filter.0 {
                let iy = (oy * win.stride.0 + ky) as isize - pad_y as isize;
                if iy < 0 || iy >= xs.h as isize {
                    continue;
                }
                for kx in 0..filter.1 {
                    let ix = (ox * win.stride.1 + kx) as isize - pad_x as isize;
                    if ix < 0 || ix >= xs.w as isize {
                        continue;
                    }
                    let px = &x[(iy as usize * xs.w + ix as usize) * c..][..c];
                    for (a, &v) in o.iter_mut().zip(px) {
                        *a = a.max(v);
                    }
                }
            }
            for a in o.iter_mut() {
                *a = act.apply(*a);
            }
        }
    }
}

/// ADD of two tensors of one shape.
pub fn add(a: &[f32], b: &[f32], act: Activation, out: &mut [f32]) {
    for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
        *o = act.apply(x + y);
    }
}

/// PAD with zeros; `pads` as TFLite's [[before, after]; 4] flattened.
pub fn pad(x: &[f32], xs: Hwc, pads: &[i32], os: Hwc, out: &mut [f32]) {
    out.fill(0.0);
    let (py, px, pc) = (pads[2] as usize, pads[4] as usize, pads[6] as usize);
    for y in 0..xs.h {
        for xx in 0..xs.w {
            let src = &x[(y * xs.w + xx) * xs.c..][..xs.c];
            let dst = &mut out[((y + py) * os.w + xx + px) * os.c + pc..][..xs.c];
            dst.copy_from_slice(src);
        }
    }
}

/// TFLite's source coordinate of a resize: its lower and upper sample and the value.
fn resize_coord(
    out: usize,
    in_size: usize,
    out_size: usize,
    align_corners: bool,
    half_pixel: bool,
) -> (usize, usize, f32) {
    let scale = if align_corners && out_size > 1 {
        (in_size - 1) as f32 / (out_size - 1) as f32
    } else {
        in_size as f32 / out_size as f32
    };
    let v = if half_pixel { (out as f32 + 0.5) * scale - 0.5 } else { out as f32 * scale };
    let lo = (v.floor() as isize).max(0) as usize;
    let hi = (v.ceil() as isize).min(in_size as isize - 1).max(0) as usize;
    (lo.min(in_size - 1), hi, v)
}

/// RESIZE_BILINEAR.
pub fn resize_bilinear(x: &[f32], xs: Hwc, align_corners: bool, half_pixel: bool, os: Hwc, out: &mut [f32]) {
    let c = xs.c;
    for oy in 0..os.h {
        let (y0, y1, fy) = resize_coord(oy, xs.h, os.h, align_corners, half_pixel);
        let dy = fy - y0 as f32;
        for ox in 0..os.w {
            let (x0, x1, fx) = resize_coord(ox, xs.w, os.w, align_corners, half_pixel);
            let dx = fx - x0 as f32;
            let at = |y: usize, xx: usize| &x[(y * xs.w + xx) * c..][..c];
            let (a, b, cc, d) = (at(y0, x0), at(y0, x1), at(y1, x0), at(y1, x1));
            let o = &mut out[(oy * os.w + ox) * c..][..c];
            for k in 0..c {
                o[k] =
                    a[k] * (1.0 - dy) * (1.0 - dx) + b[k] * (1.0 - dy) * dx + cc[k] * dy * (1.0 - dx) + d[k] * dy * dx;
            }
        }
    }
}

/// DEPTH_TO_SPACE: out[y·b + i, x·b + j, c] = in[y, x, (i·b + j)·C + c].
pub fn depth_to_space(x: &[f32], xs: Hwc, block: usize, os: Hwc, out: &mut [f32]) {
    for y in 0..xs.h {
        for xx in 0..xs.w {
            for i in 0..block {
                for j in 0..block {
                    let src = &x[(y * xs.w + xx) * xs.c + (i * block + j) * os.c..][..os.c];
                    out[((y * block + i) * os.w + xx * block + j) * os.c..][..os.c].copy_from_slice(src);
                }
            }
        }
    }
}

/// CONCATENATION along `axis` of tensors of `shapes` into `out`.
pub fn concatenation(inputs: &[&[f32]], shapes: &[&[usize]], axis: usize, act: Activation, out: &mut [f32]) {
    let outer: usize = shapes[0][..axis].iter().product();
    let inner: usize = shapes[0][axis + 1..].iter().product();
    let total: usize = shapes.iter().map(|s| s[axis]).sum();
    let mut off = 0;
    for (x, s) in inputs.iter().zip(shapes) {
        let n = s[axis] * inner;
        for o in 0..outer {
            let dst = &mut out[o * total * inner + off..][..n];
            dst.copy_from_slice(&x[o * n..][..n]);
        }
        off += n;
    }
    if act != Activation::None {
        for v in out.iter_mut() {
            *v = act.apply(*v);
        }
    }
}

/// LOGISTIC.
pub fn logistic(x: &[f32], out: &mut [f32]) {
    for (o, &v) in out.iter_mut().zip(x) {
        *o = 1.0 / (1.0 + (-v).exp());
    }
}
