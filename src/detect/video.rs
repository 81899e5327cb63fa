//! MediaPipe's video mode (`pose_landmark/pose_landmark_cpu.pbtxt`): the
//! person detected once, then in each frame the landmarks found in the
//! region the previous frame's auxiliary landmarks give
//! ([`landmarks_to_roi`]), those landmarks first smoothed by a one-euro
//! filter (`pose_landmark_filtering.pbtxt`: min cutoff 0.01 Hz, β 10,
//! derivative cutoff 1 Hz, speeds divided by the body's size: twice the
//! auxiliary landmarks' distance) so that the region holds still on a still
//! person.
//!
//! The constants are those of the graphs compiled into the mediapipe 0.10.14
//! wheel, whose models are bundled (read from the serialized graph configs
//! in its `_framework_bindings` library): the published `.pbtxt` files
//! differ (`pose_landmarks_to_roi.pbtxt` scales the region 1.5×, the
//! filter's β is 1 there); the wheel's 1.25× and β 10 are what reproduce its
//! video-mode output (README, Detection). Where the pose flag drops the person is detected
//! afresh — in the same frame here, in the next one in MediaPipe — and the
//! filter starts again.
//!
//! The detector runs only when the region is lost, so a video takes about
//! half the time of static-image mode; and the landmark model sees a region
//! that follows the body through poses the detector's box misjudges.
//!
//! The landmarks themselves are reported as found (MediaPipe's
//! `smooth_landmarks=False`): the tracker downstream models the motion.

use super::blazepose::{landmarks_to_roi, BlazePose, Landmarks, Rect, RgbFrame};
use crate::Result;

/// The auxiliary landmarks' filter: the least cutoff frequency, Hz.
pub const AUX_MIN_CUTOFF: f64 = 0.01;
/// The auxiliary landmarks' filter: how fast the cutoff rises with speed.
pub const AUX_BETA: f64 = 10.0;
/// The auxiliary landmarks' filter: the speed estimate's cutoff, Hz.
pub const AUX_DERIVATIVE_CUTOFF: f64 = 1.0;

/// A one-euro filter (Casiez, Roussel & Vogel 2012) on one value, as
/// MediaPipe's `OneEuroFilter` computes it: an exponential smoother whose
/// cutoff rises with the smoothed speed, the speed scaled by `value_scale`.
#[derive(Debug, Clone, Default)]
pub struct OneEuro {
    /// The last raw value and the last output, once a value has come.
    last: Option<(f64, f64)>,
    /// The smoothed speed.
    speed: f64,
}

fn alpha(cutoff: f64, dt: f64) -> f64 {
    let tau = 1.0 / (std::f64::consts::TAU * cutoff);
    1.0 / (1.0 + tau / dt)
}

impl OneEuro {
    /// The filtered value of `value`, `dt` seconds after the last one.
    pub fn apply(&mut self, value: f64, dt: f64, value_scale: f64) -> f64 {
        let Some((raw, out)) = self.last else {
            self.last = Some((value, value));
            return value;
        };
        let speed = (value - raw) * value_scale / dt;
        let a = alpha(AUX_DERIVATIVE_CUTOFF, dt);
        self.speed = a * speed + (1.0 - a) * self.speed;
        let cutoff = AUX_MIN_CUTOFF + AUX_BETA * self.speed.abs();
        let a = alpha(cutoff, dt);
        let filtered = a * value + (1.0 - a) * out;
        self.last = Some((value, filtered));
        filtered
    }
}

/// How a frame's landmarks were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Found {
    /// In the region the previous frame's landmarks gave.
    Tracked,
    /// By the detector (the first frame, or where the region was lost).
    Detected,
    /// Not at all: nobody in the frame.
    Missing,
}

/// Video mode's state between frames.
#[derive(Debug, Clone, Default)]
pub struct VideoMode {
    /// The next frame's region, while the person is followed.
    roi: Option<Rect>,
    /// The auxiliary landmarks' filters (x and y of each).
    filters: [OneEuro; 4],
    /// Where the person is detected afresh near a pixel, whether squares
    /// about it are searched too ([`BlazePose::pose_about`]).
    pub look_closer: bool,
    /// Seconds since the person was last found (`None` before it first
    /// was): looking closer, someone farther from its last place than it
    /// can have gone is not taken for it ([`BlazePose::pose_about`]).
    lost_for: Option<f32>,
}

impl VideoMode {
    /// A fresh start: the first frame is detected.
    pub fn new() -> VideoMode {
        VideoMode::default()
    }

    /// The next frame's landmarks, `dt` seconds after the last frame; where
    /// the person is detected afresh, the one nearest `near` (pixels) if given.
    pub fn next(
        &mut self,
        bp: &BlazePose,
        frame: &RgbFrame,
        dt: f64,
        near: Option<[f32; 2]>,
    ) -> Result<(Option<Landmarks>, Found)> {
        if let Some(s) = &mut self.lost_for {
            *s += dt as f32;
        }
        let mut found = match self.roi {
            Some(roi) => bp.landmarks(frame, &roi)?.map(|l| (l, Found::Tracked)),
            None => None,
        };
        if found.is_none() {
            self.filters = Default::default();
            found = bp.pose_looking(frame, near, self.look_closer, self.lost_for)?.map(|l| (l, Found::Detected));
        }
        let Some((l, how)) = found else {
            self.roi = None;
            return Ok((None, Found::Missing));
        };
        self.lost_for = Some(0.0);
        self.roi = Some(landmarks_to_roi(&self.smooth(&l.aux, dt)));
        Ok((Some(l), how))
    }

    /// The auxiliary landmarks through their filters (speeds divided by the
    /// body's size, the side of the unscaled square they span).
    fn smooth(&mut self, aux: &[[f32; 2]; 2], dt: f64) -> [[f32; 2]; 2] {
        let (dx, dy) = (aux[1][0] - aux[0][0], aux[1][1] - aux[0][1]);
        let scale = 2.0 * (dx * dx + dy * dy).sqrt() as f64;
        if scale < 1e-6 {
            return *aux;
        }
        let dt = dt.max(1e-6);
        let mut out = *aux;
        for (k, f) in self.filters.iter_mut().enumerate() {
            out[k / 2][k % 2] = f.apply(aux[k / 2][k % 2] as f64, dt, 1.0 / scale) as f32;
        }
        out
    }
}
