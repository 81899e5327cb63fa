//! Separable Gaussian and Gaussian-derivative convolution with replicated
//! borders, the building block of the filter bank. Kernels are sampled
//! and then corrected so that they are exact on polynomials: the smoothing
//! kernel sums to 1, the first derivative of `x` is 1, the second
//! derivative of `x²/2` is 1. Rows are processed in parallel, and the loops
//! run over whole rows so that they vectorise.

use rayon::prelude::*;

/// Half-kernels (taps 0..=radius) of G, G' and G'' at one σ. The full
/// kernels are even (G, G'') or odd (G') about tap 0, used as correlation
/// `out[x] = Σ_j k[j] · in[x + j]`.
#[derive(Debug, Clone)]
pub struct Kernels {
    pub radius: usize,
    pub g: Vec<f32>,
    pub d: Vec<f32>,
    pub dd: Vec<f32>,
}

impl Kernels {
    /// The three kernels at σ, truncated at 4σ (relative tail below 4e-4).
    pub fn new(sigma: f32) -> Self {
        let radius = (4.0 * sigma).ceil().max(1.0) as usize;
        let s2 = (sigma * sigma) as f64;
        let g: Vec<f64> = (0..=radius).map(|j| (-((j * j) as f64) / (2.0 * s2)).exp()).collect();
        let sum_g = g[0] + 2.0 * g[1..].iter().sum::<f64>();
        let g: Vec<f64> = g.iter().map(|v| v / sum_g).collect();
        // G' (as correlation: +j/σ² g, odd), scaled so that Σ j·k[j] over the full kernel = 1.
        let d: Vec<f64> = (0..=radius).map(|j| j as f64 / s2 * g[j]).collect();
        let m1: f64 = 2.0 * (1..=radius).map(|j| j as f64 * d[j]).sum::<f64>();
        let d: Vec<f64> = d.iter().map(|v| v / m1).collect();
        // G'' (even): zero sum, and Σ j²/2 · k[j] = 1.
        let mut dd: Vec<f64> = (0..=radius).map(|j| ((j * j) as f64 / s2 - 1.0) / s2 * g[j]).collect();
        let sum_dd = dd[0] + 2.0 * dd[1..].iter().sum::<f64>();
        for (j, v) in dd.iter_mut().enumerate() {
            *v -= sum_dd * g[j]; // remove the DC part along the Gaussian
        }
        let m2: f64 = (1..=radius).map(|j| (j * j) as f64 * dd[j]).sum::<f64>(); // = Σ_full j²/2 k
        let dd: Vec<f64> = dd.iter().map(|v| v / m2).collect();
        let f = |v: Vec<f64>| v.into_iter().map(|x| x as f32).collect();
        Kernels { radius, g: f(g), d: f(d), dd: f(dd) }
    }

    /// The smoothing kernel alone.
    pub fn smoothing(sigma: f32) -> Vec<f32> {
        Kernels::new(sigma).g
    }
}

/// Which instructions the passes may use: the same arithmetic in the
/// same order either way (no fused multiply-adds, no reordered sums), so
/// the responses are equal to the bit; AVX2 only where the processor has it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// Baseline instructions, on every processor.
    pub const PORTABLE: Isa = Isa { avx2: false };

    /// The widest this processor has.
    pub fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa { avx2: true };
        }
        Isa::PORTABLE
    }

    /// Whether the passes use AVX2.
    pub fn avx2(self) -> bool {
        self.avx2
    }
}

/// `fn $name(isa, args)`: `$body(args)` compiled twice, for the baseline
/// and for AVX2, and the one `isa` names run.
macro_rules! dispatched {
    ($(#[$doc:meta])* fn $name:ident = $body:ident($($a:ident: $t:ty),* $(,)?)) => {
        $(#[$doc])*
        #[allow(clippy::too_many_arguments)]
        fn $name(isa: $crate::cues::gauss::Isa, $($a: $t),*) {
            #[cfg(target_arch = "x86_64")]
            if isa.avx2() {
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                fn avx2($($a: $t),*) {
                    $body($($a),*)
                }
                // SAFETY: an Isa with avx2 set is only made by Isa::best, where the processor has AVX2.
                return unsafe { avx2($($a),*) };
            }
            let _ = isa;
            $body($($a),*)
        }
    };
}
pub(crate) use dispatched;

/// Pixels of a block whose sums stay in registers through all the taps.
const LANES: usize = 16;

/// Up to three correlations of one line of pixels with the half-kernels
/// `ks` (even, or odd where `odd[m]`): `out[m][x] = scale[m] · (k[0]·c[x]
/// plus Σ_j k[j]·(a ± b))`, an odd kernel's sum without its tap 0, where
/// `tap(j)` is the line `j` taps away (`a = tap(j)`, `b = tap(−j)`), block
/// by block of [`LANES`] pixels. Each pixel's sum runs over the taps in
/// order, as one pixel after another would.
#[inline(always)]
fn correlate<'s, const M: usize>(
    tap: impl Fn(isize) -> &'s [f32],
    odd: [bool; M],
    ks: [&[f32]; M],
    scale: [f32; M],
    out: [&mut [f32]; M],
) {
    let w = out[0].len();
    let mut out = out;
    let mut x0 = 0;
    while x0 < w {
        let n = LANES.min(w - x0);
        if n == LANES {
            block(&tap, &odd, &ks, &scale, &mut out, x0, LANES);
        } else {
            block(&tap, &odd, &ks, &scale, &mut out, x0, n);
        }
        x0 += LANES;
    }

    /// The pixels `x0..x0 + n`, their sums in registers.
    #[inline(always)]
    fn block<'s, const M: usize>(
        tap: &impl Fn(isize) -> &'s [f32],
        odd: &[bool; M],
        ks: &[&[f32]; M],
        scale: &[f32; M],
        out: &mut [&mut [f32]; M],
        x0: usize,
        n: usize,
    ) {
        let r = ks[0].len() - 1;
        let mut acc = [[0.0f32; LANES]; M];
        let c = &tap(0)[x0..x0 + n];
        for m in 0..M {
            if !odd[m] {
                for (s, &v) in acc[m][..n].iter_mut().zip(c) {
                    *s = ks[m][0] * v;
                }
            }
        }
        for j in 1..=r {
            let a = &tap(j as isize)[x0..x0 + n];
            let b = &tap(-(j as isize))[x0..x0 + n];
            for m in 0..M {
                let kj = ks[m][j];
                let s = &mut acc[m][..n];
                if odd[m] {
                    for ((s, &a), &b) in s.iter_mut().zip(a).zip(b) {
                        *s += kj * (a - b);
                    }
                } else {
                    for ((s, &a), &b) in s.iter_mut().zip(a).zip(b) {
                        *s += kj * (a + b);
                    }
                }
            }
        }
        for m in 0..M {
            for (o, &s) in out[m][x0..x0 + n].iter_mut().zip(&acc[m][..n]) {
                *o = s * scale[m];
            }
        }
    }
}

fn padded_row(src: &[f32], r: usize, buf: &mut Vec<f32>) {
    let w = src.len();
    buf.clear();
    buf.extend(std::iter::repeat_n(src[0], r));
    buf.extend_from_slice(src);
    buf.extend(std::iter::repeat_n(src[w - 1], r));
}

#[inline(always)]
fn correlate_row<const M: usize>(p: &[f32], odd: [bool; M], ks: [&[f32]; M], scale: [f32; M], out: [&mut [f32]; M]) {
    let r = ks[0].len() - 1;
    correlate(|j| &p[(r as isize + j) as usize..], odd, ks, scale, out)
}

/// One of a vertical pass's outputs: its half-kernel, whether it is odd,
/// the factor its sums are multiplied by.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tap<'k> {
    pub k: &'k [f32],
    pub odd: bool,
    pub scale: f32,
}

#[inline(always)]
fn column_row<const M: usize>(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; M], out: [&mut [f32]; M]) {
    correlate(|j| row(src, w, h, y as isize + j), taps.map(|t| t.odd), taps.map(|t| t.k), taps.map(|t| t.scale), out)
}

#[inline(always)]
fn h3_row(p: &[f32], k: &Kernels, g: &mut [f32], d: &mut [f32], dd: &mut [f32]) {
    correlate_row(p, [false, true, false], [&k.g, &k.d, &k.dd], [1.0; 3], [g, d, dd])
}

#[inline(always)]
fn h1_row(p: &[f32], k: &[f32], o: &mut [f32]) {
    correlate_row(p, [false], [k], [1.0], [o])
}

#[inline(always)]
fn column_row1(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 1], out: [&mut [f32]; 1]) {
    column_row(src, w, h, y, taps, out)
}

#[inline(always)]
fn column_row2(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 2], out: [&mut [f32]; 2]) {
    column_row(src, w, h, y, taps, out)
}

#[inline(always)]
fn column_row3(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 3], out: [&mut [f32]; 3]) {
    column_row(src, w, h, y, taps, out)
}

dispatched!(fn h3_row_isa = h3_row(p: &[f32], k: &Kernels, g: &mut [f32], d: &mut [f32], dd: &mut [f32]));
dispatched!(fn h1_row_isa = h1_row(p: &[f32], k: &[f32], o: &mut [f32]));
dispatched!(fn column_row1_isa = column_row1(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 1], out: [&mut [f32]; 1]));
dispatched!(fn column_row2_isa = column_row2(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 2], out: [&mut [f32]; 2]));
dispatched!(fn column_row3_isa = column_row3(src: &[f32], w: usize, h: usize, y: usize, taps: [Tap; 3], out: [&mut [f32]; 3]));

/// Horizontal passes of G, G' and G'' over every row at once.
#[allow(clippy::too_many_arguments)]
pub(crate) fn horizontal3(
    isa: Isa,
    src: &[f32],
    w: usize,
    _h: usize,
    k: &Kernels,
    og: &mut [f32],
    od: &mut [f32],
    odd: &mut [f32],
) {
    let r = k.radius;
    og.par_chunks_mut(w).zip(od.par_chunks_mut(w)).zip(odd.par_chunks_mut(w)).zip(src.par_chunks(w)).for_each_init(
        Vec::new,
        |buf, (((g, d), dd), row)| {
            padded_row(row, r, buf);
            h3_row_isa(isa, buf, k, g, d, dd);
        },
    );
}

fn row(src: &[f32], w: usize, h: usize, y: isize) -> &[f32] {
    let y = y.clamp(0, h as isize - 1) as usize;
    &src[y * w..(y + 1) * w]
}

/// Vertical passes of one image, one to three outputs (`taps` and `out`
/// alike long), rows in parallel.
pub(crate) fn vertical(isa: Isa, src: &[f32], w: usize, h: usize, taps: &[Tap], out: Vec<&mut [f32]>) {
    fn rows<const M: usize>(out: Vec<&mut [f32]>, w: usize, h: usize) -> Vec<[&mut [f32]; M]> {
        let mut planes: Vec<std::slice::ChunksMut<f32>> = out.into_iter().map(|o| o.chunks_mut(w)).collect();
        (0..h).map(|_| std::array::from_fn(|m| planes[m].next().expect("a row"))).collect()
    }
    assert_eq!(taps.len(), out.len(), "one output a tap");
    match *taps {
        [a] => rows::<1>(out, w, h)
            .into_par_iter()
            .enumerate()
            .for_each(|(y, o)| column_row1_isa(isa, src, w, h, y, [a], o)),
        [a, b] => rows::<2>(out, w, h)
            .into_par_iter()
            .enumerate()
            .for_each(|(y, o)| column_row2_isa(isa, src, w, h, y, [a, b], o)),
        [a, b, c] => rows::<3>(out, w, h)
            .into_par_iter()
            .enumerate()
            .for_each(|(y, o)| column_row3_isa(isa, src, w, h, y, [a, b, c], o)),
        _ => panic!("one to three outputs"),
    }
}

/// Vertical pass of one even kernel, multiplied by `scale`.
pub(crate) fn vertical1(isa: Isa, src: &[f32], w: usize, h: usize, k: &[f32], scale: f32, out: &mut [f32]) {
    vertical(isa, src, w, h, &[Tap { k, odd: false, scale }], vec![out])
}

/// Horizontal pass of one even kernel.
fn horizontal1(isa: Isa, src: &[f32], w: usize, k: &[f32], out: &mut [f32]) {
    let r = k.len() - 1;
    out.par_chunks_mut(w).zip(src.par_chunks(w)).for_each_init(Vec::new, |buf, (o, row)| {
        padded_row(row, r, buf);
        h1_row_isa(isa, buf, k, o);
    });
}

/// Smooths an image in place with an even kernel (`tmp` is scratch of the same size).
pub fn smooth(img: &mut [f32], w: usize, h: usize, k: &[f32], tmp: &mut [f32]) {
    let isa = Isa::best();
    horizontal1(isa, img, w, k, tmp);
    vertical1(isa, tmp, w, h, k, 1.0, img);
}

/// Radius of each of three box passes approximating G_σ (Wells 1986: three
/// boxes of width `w` have variance `3·(w² − 1)/12`, so `w = √(4σ² + 1)`).
pub(crate) fn box_radius(sigma: f32) -> usize {
    let w = (4.0 * sigma * sigma + 1.0).sqrt();
    (((w - 1.0) / 2.0).round() as usize).max(1)
}

/// Rows of a box pass run side by side, so that their running sums (each
/// a chain of dependent additions) overlap in the processor.
const BOX_ROWS: usize = 8;

/// Pixels of a strip of columns that one task of a box pass sums.
const BOX_STRIP: usize = 64;

/// One box pass along rows `src` into `dst` (whole rows, up to
/// [`BOX_ROWS`] of them): a running sum along each row with replicated
/// borders, the rows side by side so that their sums (each a chain of
/// dependent additions) overlap in the processor.
#[inline(always)]
fn box_rows(src: &[f32], dst: &mut [f32], w: usize, r: usize, inv: f32, bufs: &mut [Vec<f32>; BOX_ROWS]) {
    if dst.len() == w * BOX_ROWS {
        box_rows_n::<BOX_ROWS>(src, dst, w, r, inv, bufs);
    } else {
        for (s, d) in src.chunks_exact(w).zip(dst.chunks_exact_mut(w)) {
            box_rows_n::<1>(s, d, w, r, inv, bufs);
        }
    }
}

/// [`box_rows`] of `N` rows.
#[inline(always)]
fn box_rows_n<const N: usize>(
    src: &[f32],
    dst: &mut [f32],
    w: usize,
    r: usize,
    inv: f32,
    bufs: &mut [Vec<f32>; BOX_ROWS],
) {
    let mut acc = [0.0f32; N];
    for ((a, buf), row) in acc.iter_mut().zip(bufs.iter_mut()).zip(src.chunks_exact(w)) {
        padded_row(row, r + 1, buf);
        *a = buf[1..2 * r + 2].iter().sum();
    }
    let add: [&[f32]; N] = std::array::from_fn(|k| &bufs[k][2 * r + 2..2 * r + 2 + w]);
    let sub: [&[f32]; N] = std::array::from_fn(|k| &bufs[k][1..1 + w]);
    let mut rows = dst.chunks_exact_mut(w);
    let out: [&mut [f32]; N] = std::array::from_fn(|_| rows.next().expect("N rows"));
    for x in 0..w {
        for k in 0..N {
            out[k][x] = acc[k] * inv;
            acc[k] += add[k][x] - sub[k][x];
        }
    }
}

/// One box pass along columns of `src` into the strip's pieces of
/// `dst`'s rows (`out[y]`, the columns from `x0`): a running sum of whole
/// rows with replicated borders.
#[inline(always)]
fn box_columns(src: &[f32], w: usize, h: usize, r: usize, inv: f32, x0: usize, out: &mut [&mut [f32]]) {
    let n = out[0].len();
    let mut acc = [0.0f32; BOX_STRIP];
    let acc = &mut acc[..n];
    for j in -(r as isize)..=(r as isize) {
        for (a, &s) in acc.iter_mut().zip(&row(src, w, h, j)[x0..x0 + n]) {
            *a += s;
        }
    }
    for (y, o) in out.iter_mut().enumerate() {
        let y = y as isize;
        for (o, &a) in o.iter_mut().zip(acc.iter()) {
            *o = a * inv;
        }
        let (add, sub) = (&row(src, w, h, y + r as isize + 1)[x0..x0 + n], &row(src, w, h, y - r as isize)[x0..x0 + n]);
        for ((a, &p), &m) in acc.iter_mut().zip(add).zip(sub) {
            *a += p - m;
        }
    }
}

dispatched!(fn box_rows_isa = box_rows(src: &[f32], dst: &mut [f32], w: usize, r: usize, inv: f32, bufs: &mut [Vec<f32>; BOX_ROWS]));
dispatched!(fn box_columns_isa = box_columns(src: &[f32], w: usize, h: usize, r: usize, inv: f32, x0: usize, out: &mut [&mut [f32]]));

/// Smooths in place by three box passes each way: an approximation of G_σ
/// whose cost does not grow with σ, used for the wide contrast windows
/// (`tmp` is scratch of the same size).
pub fn box_smooth(img: &mut [f32], w: usize, h: usize, sigma: f32, tmp: &mut [f32]) {
    box_smooth_isa(Isa::best(), img, w, h, sigma, tmp)
}

/// [`box_smooth`] with the instructions `isa` names.
pub(crate) fn box_smooth_isa(isa: Isa, img: &mut [f32], w: usize, h: usize, sigma: f32, tmp: &mut [f32]) {
    let r = box_radius(sigma);
    let inv = 1.0 / (2 * r + 1) as f32;
    for _ in 0..3 {
        // Rows, from the image into the scratch.
        tmp.par_chunks_mut(w * BOX_ROWS)
            .zip(img.par_chunks(w * BOX_ROWS))
            .for_each_init(Default::default, |bufs, (dst, src)| box_rows_isa(isa, src, dst, w, r, inv, bufs));
        // Columns, from the scratch back into the image, strip by strip.
        let mut strips: Vec<Vec<&mut [f32]>> = (0..w.div_ceil(BOX_STRIP)).map(|_| Vec::with_capacity(h)).collect();
        for row in img.chunks_mut(w) {
            for (strip, piece) in strips.iter_mut().zip(row.chunks_mut(BOX_STRIP)) {
                strip.push(piece);
            }
        }
        let src = &*tmp;
        strips.into_par_iter().enumerate().for_each(|(s, mut out)| {
            box_columns_isa(isa, src, w, h, r, inv, s * BOX_STRIP, &mut out);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An image of `w × h` with structure at every scale (a deterministic hash).
    fn image(w: usize, h: usize) -> Vec<f32> {
        (0..w * h).map(|i| ((i as u32).wrapping_mul(2_654_435_761) >> 8) as f32 / (1u32 << 24) as f32).collect()
    }

    /// `Σ_j k[j]·(a ± b)` at one pixel, tap after tap: the sum as one pixel
    /// at a time computes it, which the blocked passes must equal to the bit.
    fn reference(k: &[f32], odd: bool, at: impl Fn(isize) -> f32) -> f32 {
        let mut s = if odd { 0.0 } else { k[0] * at(0) };
        for (j, &kj) in k.iter().enumerate().skip(1) {
            let (a, b) = (at(j as isize), at(-(j as isize)));
            s += kj * if odd { a - b } else { a + b };
        }
        s
    }

    fn isas() -> Vec<Isa> {
        let best = Isa::best();
        if !best.avx2() {
            eprintln!("SKIPPED the AVX2 passes: this processor has no AVX2 (the baseline passes are checked)");
        }
        vec![Isa::PORTABLE, best]
    }

    fn same_bits(a: &[f32], b: &[f32]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn the_blocked_passes_sum_each_pixel_as_one_pixel_at_a_time_does() {
        // Widths around the block of 16 and kernels wider than the image.
        for (w, h, sigma) in [(37, 23, 1.0), (16, 9, 2.5), (5, 40, 3.0), (70, 3, 0.7)] {
            let img = image(w, h);
            let k = Kernels::new(sigma);
            let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
            let at = |x: usize, y: usize, dx: isize, dy: isize| {
                img[clamp(y as isize + dy, h) * w + clamp(x as isize + dx, w)]
            };
            let kernels = [(&k.g, false), (&k.d, true), (&k.dd, false)];
            for isa in isas() {
                let mut hz = [vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]];
                let [g, d, dd] = &mut hz;
                horizontal3(isa, &img, w, h, &k, g, d, dd);
                let mut vt = [vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]];
                let scale = [1.0, 0.5, 3.0];
                let [g, d, dd] = &mut vt;
                let taps: Vec<Tap> = [(&k.g, false), (&k.d, true), (&k.dd, false)]
                    .iter()
                    .zip(scale)
                    .map(|(&(k, odd), scale)| Tap { k, odd, scale })
                    .collect();
                vertical(isa, &img, w, h, &taps, vec![g, d, dd]);
                for (m, &(kern, odd)) in kernels.iter().enumerate() {
                    let want_h: Vec<f32> =
                        (0..w * h).map(|i| reference(kern, odd, |j| at(i % w, i / w, j, 0))).collect();
                    let want_v: Vec<f32> =
                        (0..w * h).map(|i| reference(kern, odd, |j| at(i % w, i / w, 0, j)) * scale[m]).collect();
                    assert!(same_bits(&hz[m], &want_h), "{isa:?} {w}×{h} σ={sigma}: horizontal pass {m}");
                    assert!(same_bits(&vt[m], &want_v), "{isa:?} {w}×{h} σ={sigma}: vertical pass {m}");
                }
            }
        }
    }

    #[test]
    fn the_box_passes_sum_as_a_running_sum_along_each_row_and_column_does() {
        for (w, h, sigma) in [(37, 23, 2.0), (130, 17, 6.0), (9, 50, 10.0)] {
            let img = image(w, h);
            let r = box_radius(sigma);
            let inv = 1.0 / (2 * r + 1) as f32;
            // Three passes each way, each a running sum with replicated borders.
            let mut want = img.clone();
            for _ in 0..3 {
                let mut rows = want.clone();
                for y in 0..h {
                    let at = |x: isize| want[y * w + x.clamp(0, w as isize - 1) as usize];
                    let mut acc: f32 = (-(r as isize)..=r as isize).map(at).sum();
                    for x in 0..w {
                        rows[y * w + x] = acc * inv;
                        acc += at(x as isize + r as isize + 1) - at(x as isize - r as isize);
                    }
                }
                for x in 0..w {
                    let at = |y: isize| rows[y.clamp(0, h as isize - 1) as usize * w + x];
                    let mut acc = 0.0f32;
                    for j in -(r as isize)..=r as isize {
                        acc += at(j);
                    }
                    for y in 0..h {
                        want[y * w + x] = acc * inv;
                        acc += at(y as isize + r as isize + 1) - at(y as isize - r as isize);
                    }
                }
            }
            for isa in isas() {
                let (mut got, mut tmp) = (img.clone(), vec![0.0; w * h]);
                box_smooth_isa(isa, &mut got, w, h, sigma, &mut tmp);
                assert!(same_bits(&got, &want), "{isa:?} {w}×{h} σ={sigma}");
            }
        }
    }
}
