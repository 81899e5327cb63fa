//! One frame's filter bank: its channels at every scale in one buffer (those a tracker's cues read, or all), computed row-parallel.

use super::{bilinear_weights, gauss, Channel, ContrastNorm, CueParams, GrayImage, Isa, CHANNELS, NUM_CHANNELS};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Where one channel × scale image lies in [`FrameCues::data`]: pixel
/// (x, y) at `offset + (y·width + x)·stride`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlaneIndex {
    /// Offset in f32 elements.
    pub offset: u32,
    pub width: u32,
    pub height: u32,
    /// f32 elements from one pixel to the next.
    pub stride: u32,
}

/// One frame's responses in one contiguous f32 buffer, with an index of
/// (channel, scale) → offset, width, height, stride. A scale's channels are
/// kept in the groups a cue reads together (the edge's two, the ridge's
/// three, the smoothed frame), each group interleaved pixel by pixel (its
/// values of a pixel side by side), so that a read of a group at a point
/// touches the same few cache lines and none of another group's values;
/// only the channels computed ([`BankNeeds`]) have places (a scale's
/// others share its first one's: reading them is a bug that a build with
/// debug assertions stops at). These bytes are what the GPU samples.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameCues {
    /// Unique per computed frame (so a GPU upload can be reused while the frame stays).
    pub id: u64,
    pub width: u32,
    pub height: u32,
    pub scales: Vec<f32>,
    /// `index[scale * NUM_CHANNELS + channel]`.
    pub index: Vec<PlaneIndex>,
    /// The channels computed: the others have no places of their own.
    pub needs: BankNeeds,
    pub data: Vec<f32>,
}

/// Which of a bank's channels are computed, by group (a cue reads a
/// group's channels together) and scale: bit `s` of a mask for scale `s`,
/// a mask of every bit for every scale however many.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BankNeeds {
    /// `fx`, `fy`: the edge cue's.
    pub edge: u64,
    /// `fxx`, `fxy`, `fyy`: the ridge cue's.
    pub ridge: u64,
    /// The smoothed frame: the motion cue's.
    pub smooth: u64,
}

impl BankNeeds {
    /// Every channel at every scale.
    pub const ALL: BankNeeds = BankNeeds { edge: u64::MAX, ridge: u64::MAX, smooth: u64::MAX };
    /// None.
    pub const NONE: BankNeeds = BankNeeds { edge: 0, ridge: 0, smooth: 0 };

    /// Whether channel `c` of scale `s` is computed.
    #[inline(always)]
    pub fn has(&self, scale: usize, c: Channel) -> bool {
        let mask = match c {
            Channel::Fx | Channel::Fy => self.edge,
            Channel::Fxx | Channel::Fxy | Channel::Fyy => self.ridge,
            Channel::Smooth => self.smooth,
        };
        on(mask, scale)
    }

    /// Both sets' channels.
    pub fn union(self, other: BankNeeds) -> BankNeeds {
        BankNeeds { edge: self.edge | other.edge, ridge: self.ridge | other.ridge, smooth: self.smooth | other.smooth }
    }

    fn scale(&self, s: usize) -> ScaleNeeds {
        ScaleNeeds { edge: on(self.edge, s), ridge: on(self.ridge, s), smooth: on(self.smooth, s) }
    }
}

/// Whether bit `scale` of `mask` is set (past the last bit: whether all are).
fn on(mask: u64, scale: usize) -> bool {
    match u32::try_from(scale).ok().and_then(|s| mask.checked_shr(s)) {
        Some(m) => m & 1 == 1,
        None => mask == u64::MAX,
    }
}

/// Which channel groups of one scale are computed.
#[derive(Debug, Clone, Copy)]
struct ScaleNeeds {
    edge: bool,
    ridge: bool,
    smooth: bool,
}

impl ScaleNeeds {
    /// The channels computed, in channel order.
    fn channels(self) -> Vec<Channel> {
        self.groups().into_iter().flatten().copied().collect()
    }

    /// The groups computed, each the channels a cue reads together (in
    /// channel order): each is interleaved apart.
    fn groups(self) -> Vec<&'static [Channel]> {
        const EDGE: [Channel; 2] = [Channel::Fx, Channel::Fy];
        const RIDGE: [Channel; 3] = [Channel::Fxx, Channel::Fxy, Channel::Fyy];
        const SMOOTH: [Channel; 1] = [Channel::Smooth];
        [(self.edge, &EDGE[..]), (self.ridge, &RIDGE[..]), (self.smooth, &SMOOTH[..])]
            .into_iter()
            .filter_map(|(on, g)| on.then_some(g))
            .collect()
    }
}

impl FrameCues {
    /// Runs the filter bank on a grayscale frame (grey levels 0..1), using all cores.
    pub fn compute(img: &GrayImage, params: &CueParams) -> FrameCues {
        FrameCues::compute_reusing(img, params, None)
    }

    /// [`Self::compute`] into the buffer of a frame no longer needed
    /// (`spare`), where there is one: a tracker keeps two frames' banks, and
    /// a fresh buffer a frame (tens of megabytes on real frames) cost its
    /// zeroing and a page fault every 4 KiB. The responses are the same to
    /// the bit: every element is written.
    pub fn compute_reusing(img: &GrayImage, params: &CueParams, spare: Option<FrameCues>) -> FrameCues {
        FrameCues::compute_with(img, params, BankNeeds::ALL, spare, Isa::best())
    }

    /// [`Self::compute_reusing`] of the channels `needs` names alone (the
    /// others have no places; those it computes are the same to the bit),
    /// with the instructions `isa` names (the responses are the same to
    /// the bit with any).
    pub fn compute_with(
        img: &GrayImage,
        params: &CueParams,
        needs: BankNeeds,
        spare: Option<FrameCues>,
        isa: Isa,
    ) -> FrameCues {
        let (w, h) = (img.width as usize, img.height as usize);
        let plane = w * h;
        let (index, len) = layout(img.width, img.height, params.scales.len(), needs);
        let mut data = spare.map(|f| f.data).unwrap_or_default();
        if data.len() != len {
            data = vec![0.0f32; len];
        }
        // Each scale's part of the buffer: its channel groups' places.
        let mut parts = Vec::with_capacity(params.scales.len());
        let mut rest = &mut data[..];
        for s in 0..params.scales.len() {
            let (part, tail) = rest.split_at_mut(needs.scale(s).channels().len() * plane);
            parts.push(part);
            rest = tail;
        }
        parts.into_par_iter().zip(params.scales.par_iter()).enumerate().for_each(|(s, (out, &sigma))| {
            scale_planes(isa, img, sigma, params, needs.scale(s), out);
        });
        let scales = params.scales.clone();
        FrameCues { id: next_id(), width: img.width, height: img.height, scales, index, needs, data }
    }

    /// A frame whose responses no cue reads: the layout of [`Self::compute_with`]'s
    /// of `needs` (its scales and index, so that it stands beside frames
    /// computed with them) without the responses (`data` one zero), at no cost.
    pub fn unread(width: u32, height: u32, params: &CueParams, needs: BankNeeds) -> FrameCues {
        let (index, _) = layout(width, height, params.scales.len(), needs);
        FrameCues {
            id: next_id(),
            width,
            height,
            scales: params.scales.clone(),
            index,
            needs: BankNeeds::NONE,
            data: vec![0.0],
        }
    }

    /// A bank of zeros laid out for `needs` (its computed channels' places
    /// 0, to be filled): what a reader of another layout rebuilds a bank in.
    pub fn zeroed(width: u32, height: u32, scales: &[f32], needs: BankNeeds) -> FrameCues {
        let (index, len) = layout(width, height, scales.len(), needs);
        FrameCues { id: next_id(), width, height, scales: scales.to_vec(), index, needs, data: vec![0.0; len.max(1)] }
    }

    /// The image of one channel at one scale (by scale index), row by row.
    pub fn plane(&self, channel: Channel, scale: usize) -> (Vec<f32>, PlaneIndex) {
        let ix = self.index[scale * NUM_CHANNELS + channel as usize];
        let (o, s) = (ix.offset as usize, ix.stride as usize);
        ((0..(ix.width * ix.height) as usize).map(|i| self.data[o + i * s]).collect(), ix)
    }

    /// Bilinear sample of a channel at image point (u, v) (pixel centres at
    /// +0.5). `None` outside the image: beyond the outermost pixel centres
    /// no sample is made up.
    #[inline(always)]
    pub fn sample(&self, channel: Channel, scale: usize, u: f32, v: f32) -> Option<f32> {
        self.sample_channels([channel], scale, u, v).map(|[s]| s)
    }

    /// Several channels of one scale at one point, sharing the bilinear
    /// weights (all planes of a frame have one size). `None` outside.
    #[inline(always)]
    pub fn sample_channels<const N: usize>(
        &self,
        channels: [Channel; N],
        scale: usize,
        u: f32,
        v: f32,
    ) -> Option<[f32; N]> {
        debug_assert!(
            channels.iter().all(|&c| self.needs.has(scale, c)),
            "{channels:?} of scale {scale}: not computed"
        );
        // The channels of one call are of one group: they share its stride.
        let first = self.index[scale * NUM_CHANNELS + channels[0] as usize];
        let (i00, i01, i10, i11, fx, fy) = bilinear_weights(first.width, first.height, u, v)?;
        let s = first.stride as usize;
        let (i00, i01, i10, i11) = (i00 * s, i01 * s, i10 * s, i11 * s);
        let mut out = [0.0f32; N];
        for (o, c) in out.iter_mut().zip(channels) {
            let p = &self.data[self.index[scale * NUM_CHANNELS + c as usize].offset as usize..];
            let top = p[i00] + fx * (p[i01] - p[i00]);
            let bot = p[i10] + fx * (p[i11] - p[i10]);
            *o = top + fy * (bot - top);
        }
        Some(out)
    }

    /// `[fx, fy]` at a point (the edge cue's basis).
    #[inline(always)]
    pub fn edge_basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 2]> {
        self.sample_channels([Channel::Fx, Channel::Fy], scale, u, v)
    }

    /// `[fxx, fxy, fyy]` at a point (the ridge cue's basis).
    #[inline(always)]
    pub fn ridge_basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 3]> {
        self.sample_channels([Channel::Fxx, Channel::Fxy, Channel::Fyy], scale, u, v)
    }

    /// The five basis responses at a point, `[fx, fy, fxx, fxy, fyy]`.
    pub fn basis(&self, scale: usize, u: f32, v: f32) -> Option<[f32; 5]> {
        let mut b = [0.0; 5];
        for (k, c) in CHANNELS[..5].iter().enumerate() {
            b[k] = self.sample(*c, scale, u, v)?;
        }
        Some(b)
    }
}

/// The index of a frame's planes and the buffer's length: scale after
/// scale, and within a scale each computed group of channels that a cue
/// reads together ([`ScaleNeeds::groups`]: the edge's two, the ridge's
/// three, the smoothed frame) interleaved pixel by pixel, so that a read
/// touches the cache lines of its own channels only; a channel not
/// computed shares the place of its scale's first (every channel carries
/// its plane's size and its group's stride).
fn layout(width: u32, height: u32, scales: usize, needs: BankNeeds) -> (Vec<PlaneIndex>, usize) {
    let plane = width * height;
    let mut index = Vec::with_capacity(scales * NUM_CHANNELS);
    let mut base = 0u32;
    for s in 0..scales {
        let mut at = [None; NUM_CHANNELS];
        for group in needs.scale(s).groups() {
            let stride = group.len() as u32;
            for (k, &c) in group.iter().enumerate() {
                at[c as usize] = Some(PlaneIndex { offset: base + k as u32, width, height, stride });
            }
            base += stride * plane;
        }
        let first =
            at.iter().flatten().next().copied().unwrap_or(PlaneIndex { offset: base, width, height, stride: 0 });
        index.extend(at.map(|a| a.unwrap_or(first)));
    }
    (index, base as usize)
}

/// A fresh frame id (never 0).
pub(crate) fn next_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Planes of scratch a scale needs: its six planar channels before
/// interleaving, the three horizontal passes, and the contrast
/// normalisation's two energies and their box filter's scratch.
const SCRATCH_PLANES: usize = NUM_CHANNELS + 6;

/// The six channels of one scale into `out`, group by group, each group
/// interleaved pixel by pixel ([`layout`]):
/// derivatives by separable convolution with sampled Gaussian-derivative
/// kernels (3 horizontal passes, up to 6 vertical: those of the channels
/// `need` names, planar), then scale normalisation and contrast
/// normalisation, the last pass writing them interleaved, with each
/// group's contrast factor alone.
fn scale_planes(isa: Isa, img: &GrayImage, sigma: f32, params: &CueParams, need: ScaleNeeds, out: &mut [f32]) {
    // The scratch planes: a thread's buffer kept from frame to frame (a
    // fresh one a frame cost its zeroing and a page fault every 4 KiB), a
    // fresh one where the thread's is in use (rayon may start another
    // scale on this thread while it waits).
    thread_local! {
        static SCRATCH: std::cell::RefCell<Vec<f32>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let n = SCRATCH_PLANES * img.width as usize * img.height as usize;
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut kept) => {
            kept.resize(n, 0.0);
            scale_planes_in(isa, img, sigma, params, need, &mut kept, out)
        }
        Err(_) => scale_planes_in(isa, img, sigma, params, need, &mut vec![0.0; n], out),
    })
}

/// [`scale_planes`] with its [`SCRATCH_PLANES`] planes of scratch (every
/// element written before read). The channel groups `need` leaves out
/// are not computed, nor have places in `out`.
fn scale_planes_in(
    isa: Isa,
    img: &GrayImage,
    sigma: f32,
    params: &CueParams,
    need: ScaleNeeds,
    scratch: &mut [f32],
    out: &mut [f32],
) {
    let (w, h) = (img.width as usize, img.height as usize);
    let present = need.channels();
    if present.is_empty() {
        return;
    }
    let plane = w * h;
    let k = gauss::Kernels::new(sigma);
    let (planes, rest) = scratch.split_at_mut(NUM_CHANNELS * plane);
    let (hg, rest) = rest.split_at_mut(plane);
    let (hd, rest) = rest.split_at_mut(plane);
    let (hdd, rest) = rest.split_at_mut(plane);
    let (e2, rest) = rest.split_at_mut(plane);
    let (r2, tmp) = rest.split_at_mut(plane);
    gauss::horizontal3(isa, &img.data, w, h, &k, hg, hd, hdd);
    let (fx, rest) = planes.split_at_mut(plane);
    let (fy, rest) = rest.split_at_mut(plane);
    let (fxx, rest) = rest.split_at_mut(plane);
    let (fxy, rest) = rest.split_at_mut(plane);
    let (fyy, smooth) = rest.split_at_mut(plane);
    // Scale normalisation (σ^γe the first derivatives, σ^2γr the second)
    // as the vertical passes write them.
    let se = sigma.powf(params.edge_gamma);
    let sr = sigma.powf(2.0 * params.ridge_gamma);
    fn tap(k: &[f32], odd: bool, scale: f32) -> gauss::Tap<'_> {
        gauss::Tap { k, odd, scale }
    }
    // Each horizontal pass's vertical passes, those of the channels needed.
    type Output<'a> = (bool, gauss::Tap<'a>, &'a mut [f32]);
    let passes: [(&[f32], Vec<Output>); 3] = [
        (
            hg,
            vec![
                (need.smooth, tap(&k.g, false, 1.0), smooth),
                (need.edge, tap(&k.d, true, se), fy),
                (need.ridge, tap(&k.dd, false, sr), fyy),
            ],
        ),
        (hd, vec![(need.edge, tap(&k.g, false, se), fx), (need.ridge, tap(&k.d, true, sr), fxy)]),
        (hdd, vec![(need.ridge, tap(&k.g, false, sr), fxx)]),
    ];
    for (src, outs) in passes {
        let (taps, outs): (Vec<gauss::Tap>, Vec<&mut [f32]>) =
            outs.into_iter().filter(|(needed, ..)| *needed).map(|(_, t, o)| (t, o)).unzip();
        if !taps.is_empty() {
            gauss::vertical(isa, src, w, h, &taps, outs);
        }
    }
    let (fx, fy, fxx, fxy, fyy, smooth) = (&*fx, &*fy, &*fxx, &*fxy, &*fyy, &*smooth);
    // The contrast normalisation's factors (edges, ridges) per pixel, or none.
    let factors = params.norm.map(|norm| {
        // Local contrast: windowed RMS of the gradient (edges) and of the
        // Hessian's Frobenius norm (ridges), at this scale. The window is
        // wide (2σ by default: 129 taps at σ = 8), so it is smoothed by
        // three box passes, whose cost does not grow with σ.
        let window = norm.window * sigma;
        if need.edge {
            e2.par_chunks_mut(w).enumerate().for_each(|(y, e)| {
                let o = y * w;
                edge_energy_isa(isa, &fx[o..o + w], &fy[o..o + w], e);
            });
            gauss::box_smooth_isa(isa, e2, w, h, window, tmp);
        }
        if need.ridge {
            r2.par_chunks_mut(w).enumerate().for_each(|(y, r)| {
                let o = y * w;
                ridge_energy_isa(isa, &fxx[o..o + w], &fxy[o..o + w], &fyy[o..o + w], r);
            });
            gauss::box_smooth_isa(isa, r2, w, h, window, tmp);
        }
        (norm, need.edge.then_some(&*e2), need.ridge.then_some(&*r2))
    });
    let plane_of = |c: Channel| match c {
        Channel::Fx => fx,
        Channel::Fy => fy,
        Channel::Fxx => fxx,
        Channel::Fxy => fxy,
        Channel::Fyy => fyy,
        Channel::Smooth => smooth,
    };
    let mut rest = out;
    for group in need.groups() {
        let n = group.len();
        let (part, tail) = std::mem::take(&mut rest).split_at_mut(n * plane);
        rest = tail;
        part.par_chunks_mut(n * w).enumerate().for_each_init(Vec::new, |scratch, (y, row)| {
            let o = y * w;
            let mut planes: [(&[f32], Factor); NUM_CHANNELS] = [(&[], Factor::One); NUM_CHANNELS];
            for (slot, &c) in planes.iter_mut().zip(group) {
                let factor = match c {
                    Channel::Fx | Channel::Fy => Factor::Edge,
                    Channel::Fxx | Channel::Fxy | Channel::Fyy => Factor::Ridge,
                    Channel::Smooth => Factor::One,
                };
                *slot = (&plane_of(c)[o..o + w], factor);
            }
            let planes = &planes[..n];
            match &factors {
                Some((norm, e2, r2)) => {
                    // Only the group's own factor is computed.
                    let edge = planes[0].1 == Factor::Edge;
                    let ridge = planes[0].1 == Factor::Ridge;
                    let e2 = e2.filter(|_| edge).map(|e| &e[o..o + w]);
                    let r2 = r2.filter(|_| ridge).map(|r| &r[o..o + w]);
                    interleave_normalised_isa(isa, planes, norm, e2, r2, scratch, row)
                }
                None => interleave_isa(isa, planes, row),
            }
        });
    }
}

/// Which contrast normalisation factor a channel takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Factor {
    Edge,
    Ridge,
    /// None: the smoothed frame.
    One,
}

/// One row's edge contrast energy `fx² + fy²`.
#[inline(always)]
fn edge_energy(fx: &[f32], fy: &[f32], e: &mut [f32]) {
    for (e, (&fx, &fy)) in e.iter_mut().zip(fx.iter().zip(fy)) {
        *e = fx * fx + fy * fy;
    }
}

/// One row's ridge contrast energy `fxx² + 2fxy² + fyy²`.
#[inline(always)]
fn ridge_energy(fxx: &[f32], fxy: &[f32], fyy: &[f32], r: &mut [f32]) {
    for (r, ((&fxx, &fxy), &fyy)) in r.iter_mut().zip(fxx.iter().zip(fxy).zip(fyy)) {
        *r = fxx * fxx + 2.0 * fxy * fxy + fyy * fyy;
    }
}

/// One row's planar channels interleaved pixel by pixel into `row`.
#[inline(always)]
fn interleave(planes: &[(&[f32], Factor)], row: &mut [f32]) {
    for (x, o) in row.chunks_exact_mut(planes.len()).enumerate() {
        for (o, (p, _)) in o.iter_mut().zip(planes) {
            *o = p[x];
        }
    }
}

/// [`interleave`] with the contrast normalisation's factors, from the
/// row's smoothed energies `e2` (edges) and `r2` (ridges), where the
/// planes take them: the steps of [`ContrastNorm::factor`] one after the
/// other over the whole row (into `scratch`, five times its width), so
/// that all but the exponentials run in vectors.
#[inline(always)]
fn interleave_normalised(
    planes: &[(&[f32], Factor)],
    norm: &ContrastNorm,
    e2: Option<&[f32]>,
    r2: Option<&[f32]>,
    scratch: &mut Vec<f32>,
    row: &mut [f32],
) {
    let w = planes[0].0.len();
    scratch.resize(5 * w, 0.0);
    let (c, f) = scratch.split_at_mut(2 * w);
    for ((c, f), e) in c.chunks_exact_mut(w).zip(f.chunks_exact_mut(w)).zip([e2, r2]) {
        let Some(e) = e else {
            f.fill(f32::NAN);
            continue;
        };
        for (c, &e) in c.iter_mut().zip(e) {
            *c = e.max(0.0).sqrt();
        }
        for (f, &c) in f.iter_mut().zip(c.iter()) {
            *f = norm.exponent(c);
        }
        for f in f.iter_mut() {
            *f = f.exp();
        }
        for (f, &c) in f.iter_mut().zip(c.iter()) {
            *f = ContrastNorm::factor_of(c, *f);
        }
    }
    let (fe, rest) = f.split_at_mut(w);
    let (fr, ones) = rest.split_at_mut(w);
    ones.fill(1.0);
    let mut by = [(&[][..], &[][..]); NUM_CHANNELS];
    for (b, &(p, factor)) in by.iter_mut().zip(planes) {
        *b = (
            p,
            match factor {
                Factor::Edge => &*fe,
                Factor::Ridge => &*fr,
                // (v·1 is v, to the bit.)
                Factor::One => &*ones,
            },
        );
    }
    scaled(&by[..planes.len()], row);
}

/// `row[n·x + k] = p_k[x] · m_k[x]` for the `n` pairs `(p_k, m_k)`.
#[inline(always)]
fn scaled(by: &[(&[f32], &[f32])], row: &mut [f32]) {
    #[inline(always)]
    fn of<const N: usize>(by: &[(&[f32], &[f32])], row: &mut [f32]) {
        let by: [(&[f32], &[f32]); N] = std::array::from_fn(|k| by[k]);
        let w = row.len() / N;
        let by = by.map(|(p, m)| (&p[..w], &m[..w]));
        for (x, o) in row.chunks_exact_mut(N).enumerate() {
            for k in 0..N {
                o[k] = by[k].0[x] * by[k].1[x];
            }
        }
    }
    match by.len() {
        1 => of::<1>(by, row),
        2 => of::<2>(by, row),
        3 => of::<3>(by, row),
        4 => of::<4>(by, row),
        5 => of::<5>(by, row),
        _ => of::<6>(by, row),
    }
}

gauss::dispatched!(fn edge_energy_isa = edge_energy(fx: &[f32], fy: &[f32], e: &mut [f32]));
gauss::dispatched!(fn ridge_energy_isa = ridge_energy(fxx: &[f32], fxy: &[f32], fyy: &[f32], r: &mut [f32]));
gauss::dispatched!(fn interleave_isa = interleave(planes: &[(&[f32], Factor)], row: &mut [f32]));
gauss::dispatched!(fn interleave_normalised_isa = interleave_normalised(planes: &[(&[f32], Factor)], norm: &ContrastNorm, e2: Option<&[f32]>, r2: Option<&[f32]>, scratch: &mut Vec<f32>, row: &mut [f32]));
