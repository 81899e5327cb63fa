//! Reading the bank where the likelihood looks: bilinear reads with explicit borders, and the edge and ridge responses steered to a limb's orientation.

/// The four pixel indices and two weights of a bilinear read at (u, v):
/// inside the square of the outermost pixel centres `[0.5, w − 0.5] ×
/// [0.5, h − 0.5]` only, else `None`.
#[inline(always)]
pub(crate) fn bilinear_weights(w: u32, h: u32, u: f32, v: f32) -> Option<(usize, usize, usize, usize, f32, f32)> {
    let x = u - 0.5;
    let y = v - 0.5;
    let (wf, hf) = ((w - 1) as f32, (h - 1) as f32);
    if !(x >= 0.0 && y >= 0.0 && x <= wf && y <= hf) {
        return None;
    }
    // The last row/column: step back one so that x1 stays inside, with fx = 1.
    // x, y ≥ 0 here, so the casts are their floors (without calls to floorf).
    let x0 = (x as u32).min(w.saturating_sub(2));
    let y0 = (y as u32).min(h.saturating_sub(2));
    let fx = x - x0 as f32;
    let fy = y - y0 as f32;
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let at = |xx: u32, yy: u32| (yy * w + xx) as usize;
    Some((at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1), fx, fy))
}

/// Bilinear interpolation with explicit borders (see [`bilinear_weights`]).
pub(crate) fn bilinear(p: &[f32], w: u32, h: u32, u: f32, v: f32) -> Option<f32> {
    let (i00, i01, i10, i11, fx, fy) = bilinear_weights(w, h, u, v)?;
    let top = p[i00] + fx * (p[i01] - p[i00]);
    let bot = p[i10] + fx * (p[i11] - p[i10]);
    Some(top + fy * (bot - top))
}

/// The edge response steered to orientation θ (seed talk, "Edge filters"):
/// `f_e = sin θ · fx − cos θ · fy`, the derivative along the normal
/// `n = (sin θ, −cos θ)`: largest for θ along an edge, zero across it.
pub fn steer_edge(b: &[f32; 5], theta: f32) -> f32 {
    let (s, c) = theta.sin_cos();
    steer_edge_dir(b, c, s)
}

/// [`steer_edge`] for the direction `(cos θ, sin θ)` given as a unit
/// vector, from `[fx, fy]` (the first two basis responses).
pub(crate) fn steer_edge_dir(b: &[f32], c: f32, s: f32) -> f32 {
    s * b[0] - c * b[1]
}

/// The ridge response steered to θ (seed talk, "Ridge Features"):
/// `f_r = |sin²θ fxx + cos²θ fyy − 2 sinθ cosθ fxy| − |cos²θ fxx + sin²θ fyy + 2 sinθ cosθ fxy|`,
/// i.e. |second derivative across (along n)| − |second derivative along d|,
/// with the signs that follow from n = (sin θ, −cos θ), d = (cos θ, sin θ)
/// in u-right, v-down axes.
pub fn steer_ridge(b: &[f32; 5], theta: f32) -> f32 {
    let (s, c) = theta.sin_cos();
    steer_ridge_dir(&b[2..], c, s)
}

/// [`steer_ridge`] for the direction `(cos θ, sin θ)` given as a unit
/// vector, from `[fxx, fxy, fyy]`.
pub(crate) fn steer_ridge_dir(h: &[f32], c: f32, s: f32) -> f32 {
    let (fxx, fxy, fyy) = (h[0], h[1], h[2]);
    let across = s * s * fxx + c * c * fyy - 2.0 * s * c * fxy;
    let along = c * c * fxx + s * s * fyy + 2.0 * s * c * fxy;
    across.abs() - along.abs()
}
