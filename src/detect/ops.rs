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
/// Output channels a convolution's inner block holds in registers.
pub const CO_BLOCK: usize = 16;
/// Output pixels a convolution's inner block holds in registers.
pub const PX_BLOCK: usize = 4;

/// A convolution's weights rearranged for the CPU: `[kh][kw][in][out]`,
/// the outputs padded to a multiple of 16 (the register block), so that
/// one input value multiplies a contiguous block of outputs held in registers.
#[derive(Debug, Clone)]
pub struct ConvWeights {
    /// Kernel height and width.
    pub k: (usize, usize),
    /// Input channels.
    pub cin: usize,
    /// Output channels.
    pub cout: usize,
    /// Output channels padded to a multiple of [`CO_BLOCK`].
    cpad: usize,
    /// The weights, [kh][kw][in][cpad] (zeros past `cout`).
    w: Vec<f32>,
    /// The bias, [cpad].
    bias: Vec<f32>,
}

impl ConvWeights {
    /// From TFLite's `[out][kh][kw][in]` filter and its bias.
    pub fn from_ohwi(filter: &[f32], shape: &[usize], bias: &[f32]) -> ConvWeights {
        let (cout, kh, kw, cin) = (shape[0], shape[1], shape[2], shape[3]);
        let cpad = cout.div_ceil(CO_BLOCK) * CO_BLOCK;
        let mut w = vec![0.0; kh * kw * cin * cpad];
        for o in 0..cout {
            for y in 0..kh {
                for x in 0..kw {
                    for i in 0..cin {
                        w[((y * kw + x) * cin + i) * cpad + o] = filter[((o * kh + y) * kw + x) * cin + i];
                    }
                }
            }
        }
        let mut b = vec![0.0; cpad];
        b[..cout].copy_from_slice(bias);
        ConvWeights { k: (kh, kw), cin, cout, cpad, w, bias: b }
    }
}

/// One block: [`PX_BLOCK`] output pixels (their input pixels per tap in
/// `taps`, `None` outside the frame) × [`CO_BLOCK`] output channels from `co`.
#[inline(always)]
fn conv_block(taps: &[[Option<&[f32]>; PX_BLOCK]], wt: &ConvWeights, co: usize) -> [[f32; CO_BLOCK]; PX_BLOCK] {
    let b: &[f32; CO_BLOCK] = wt.bias[co..co + CO_BLOCK].try_into().unwrap();
    let mut acc = [*b; PX_BLOCK];
    let cin = wt.cin;
    for (t, px) in taps.iter().enumerate() {
        let wbase = t * cin * wt.cpad + co;
        match px {
            [Some(a), Some(b), Some(c), Some(d)] => {
                for ci in 0..cin {
                    let w: &[f32; CO_BLOCK] = wt.w[wbase + ci * wt.cpad..][..CO_BLOCK].try_into().unwrap();
                    let v = [a[ci], b[ci], c[ci], d[ci]];
                    for p in 0..PX_BLOCK {
                        for k in 0..CO_BLOCK {
                            acc[p][k] += v[p] * w[k];
                        }
                    }
                }
            }
            _ => {
                for (p, x) in px.iter().enumerate() {
                    let Some(x) = x else { continue };
                    for (ci, &v) in x.iter().enumerate() {
                        let w: &[f32; CO_BLOCK] = wt.w[wbase + ci * wt.cpad..][..CO_BLOCK].try_into().unwrap();
                        for k in 0..CO_BLOCK {
                            acc[p][k] += v * w[k];
                        }
                    }
                }
            }
        }
    }
    acc
}

/// What every row task of a convolution shares.
struct ConvJob<'a> {
    x: &'a [f32],
    xs: Hwc,
    wt: &'a ConvWeights,
    win: &'a Window,
    act: Activation,
    os: Hwc,
    /// The padding before the first row and column.
    pad: (usize, usize),
}

/// The rows of a convolution from `task` on (see [`conv2d`]).
#[inline(always)]
fn conv_rows(j: &ConvJob, task: usize, rows: &mut [f32]) {
    let ConvJob { x, xs, wt, win, act, os, pad } = *j;
    let (cin, cout) = (wt.cin, wt.cout);
    let ntaps = wt.k.0 * wt.k.1;
    let mut taps: Vec<[Option<&[f32]>; PX_BLOCK]> = vec![[None; PX_BLOCK]; ntaps];
    for (r, row) in rows.chunks_mut(os.w * cout).enumerate() {
        let oy = task * ROWS_PER_TASK + r;
        for ox0 in (0..os.w).step_by(PX_BLOCK) {
            let n = PX_BLOCK.min(os.w - ox0);
            for ky in 0..wt.k.0 {
                let iy = (oy * win.stride.0 + ky * win.dilation.0) as isize - pad.0 as isize;
                for kx in 0..wt.k.1 {
                    let t = &mut taps[ky * wt.k.1 + kx];
                    for (p, slot) in t.iter_mut().enumerate() {
                        let ix = ((ox0 + p.min(n - 1)) * win.stride.1 + kx * win.dilation.1) as isize - pad.1 as isize;
                        *slot = (iy >= 0 && iy < xs.h as isize && ix >= 0 && ix < xs.w as isize)
                            .then(|| &x[(iy as usize * xs.w + ix as usize) * cin..][..cin]);
                    }
                }
            }
            for co in (0..cout).step_by(CO_BLOCK) {
                let acc = conv_block(&taps, wt, co);
                let m = CO_BLOCK.min(cout - co);
                for (p, a) in acc.iter().enumerate().take(n) {
                    for (o, &v) in row[(ox0 + p) * cout + co..][..m].iter_mut().zip(a) {
                        *o = act.apply(v);
                    }
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn conv_rows_avx2(j: &ConvJob, task: usize, rows: &mut [f32]) {
    conv_rows(j, task, rows)
}

/// CONV_2D: blocks of [`PX_BLOCK`] pixels × [`CO_BLOCK`] channels
/// accumulated in registers (with AVX2 and FMA where the processor has
/// them: the same sums, fused), rows in parallel.
pub fn conv2d(x: &[f32], xs: Hwc, wt: &ConvWeights, win: &Window, act: Activation, os: Hwc, out: &mut [f32]) {
    let (_, pad_y) = window_out(xs.h, wt.k.0, win.stride.0, win.dilation.0, win.padding);
    let (_, pad_x) = window_out(xs.w, wt.k.1, win.stride.1, win.dilation.1, win.padding);
    #[cfg(target_arch = "x86_64")]
    let fast = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
    let job = ConvJob { x, xs, wt, win, act, os, pad: (pad_y, pad_x) };
    out.par_chunks_mut(os.w * wt.cout * ROWS_PER_TASK).enumerate().for_each(|(task, rows)| {
        #[cfg(target_arch = "x86_64")]
        if fast {
            // SAFETY: the processor has AVX2 and FMA (checked above).
            unsafe { conv_rows_avx2(&job, task, rows) };
            return;
        }
        conv_rows(&job, task, rows)
    });
}

/// DEPTHWISE_CONV_2D: filter `[kh][kw][in × multiplier]` as TFLite stores it.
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
    const CHUNK: usize = 1 << 14;
    out.par_chunks_mut(CHUNK).enumerate().for_each(|(k, o)| {
        for ((o, &x), &y) in o.iter_mut().zip(&a[k * CHUNK..]).zip(&b[k * CHUNK..]) {
            *o = act.apply(x + y);
        }
    });
}

/// PAD with zeros; `pads` as TFLite's [[before, after]; 4] flattened.
pub fn pad(x: &[f32], xs: Hwc, pads: &[i32], os: Hwc, out: &mut [f32]) {
    let (py, px, pc) = (pads[2] as usize, pads[4] as usize, pads[6] as usize);
    out.par_chunks_mut(os.w * os.c).enumerate().for_each(|(oy, row)| {
        row.fill(0.0);
        if oy < py || oy - py >= xs.h {
            return;
        }
        let y = oy - py;
        for xx in 0..xs.w {
            let src = &x[(y * xs.w + xx) * xs.c..][..xs.c];
            row[(xx + px) * os.c + pc..][..xs.c].copy_from_slice(src);
        }
    });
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
    out.par_chunks_mut(os.w * c).enumerate().for_each(|(oy, row)| {
        let (y0, y1, fy) = resize_coord(oy, xs.h, os.h, align_corners, half_pixel);
        let dy = fy - y0 as f32;
        for ox in 0..os.w {
            let (x0, x1, fx) = resize_coord(ox, xs.w, os.w, align_corners, half_pixel);
            let dx = fx - x0 as f32;
            let at = |y: usize, xx: usize| &x[(y * xs.w + xx) * c..][..c];
            let (a, b, cc, d) = (at(y0, x0), at(y0, x1), at(y1, x0), at(y1, x1));
            let o = &mut row[ox * c..][..c];
            for k in 0..c {
                o[k] =
                    a[k] * (1.0 - dy) * (1.0 - dx) + b[k] * (1.0 - dy) * dx + cc[k] * dy * (1.0 - dx) + d[k] * dy * dx;
            }
        }
    });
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
