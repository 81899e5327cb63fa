//! How to render a sequence: the parameters and the bundled photographs.

/// Bundled photographs (in `assets/images/`), by name.
pub(crate) const BUNDLED_IMAGES: [&str; 8] =
    ["motorcycle_left", "coffee", "rocket", "chelsea", "astronaut", "brick", "grass", "gravel"];

/// How to render a sequence.
#[derive(Debug, Clone)]
pub struct SynthParams {
    pub width: u32,
    pub height: u32,
    /// First source frame (in the clip's own frames).
    pub start: usize,
    /// Frames to render (default: to the end of the clip, one cycle of a looped clip).
    pub frames: Option<usize>,
    /// Output frame rate (default: the clip's).
    pub fps: Option<f32>,
    pub view_deg: f32,
    /// Horizontal distance from the camera to the person's mean position, metres.
    pub distance: f32,
    /// Height of the camera above the ground, metres.
    pub camera_height: f32,
    /// Downward tilt in degrees (default: look at the person's mean pelvis).
    pub tilt_deg: Option<f32>,
    /// Focal length in pixels (default 1.25 × width).
    pub focal_px: Option<f32>,
    /// A bundled image name, or an image file.
    pub background: String,
    /// A different bundled background, chosen by the seed, instead of `background`.
    pub random_background: bool,
    /// Sensor noise σ in grey levels (0..255).
    pub noise: f32,
    /// Motion blur: sub-frame renders averaged per frame (1 = none).
    pub blur_samples: usize,
    /// Pan to follow the person and dolly in and out over the sequence.
    pub moving_camera: bool,
    pub seed: u64,
}

impl Default for SynthParams {
    fn default() -> Self {
        SynthParams {
            width: 640,
            height: 480,
            start: 0,
            frames: None,
            fps: None,
            view_deg: 45.0,
            distance: 4.0,
            camera_height: 1.3,
            tilt_deg: None,
            focal_px: None,
            background: "motorcycle_left".into(),
            random_background: false,
            noise: 4.0,
            blur_samples: 1,
            moving_camera: false,
            seed: 1,
        }
    }
}
