//! MediaPipe's BlazePose pipeline around the two models, as its published
//! graphs define it (google-ai-edge/mediapipe, `mediapipe/modules/`):
//!
//! - `pose_detection/pose_detection_cpu.pbtxt`: the frame letterboxed to
//!   224×224 (values in [−1, 1], zeros outside the frame), the detection
//!   model, its 2254 SSD anchors (5 layers, strides 8, 16, 32, 32, 32,
//!   scales 0.1484375–0.75, aspect ratio 1 and the interpolated one, fixed
//!   size), the boxes decoded (x, y, w, h and 4 keypoints, divided by 224),
//!   the scores through a sigmoid clipped at ±100, weighted non-maximum
//!   suppression at IoU 0.3, the letterbox removed;
//! - `pose_landmark/pose_detection_to_roi.pbtxt`: the person's region from
//!   the first detection's keypoints 0 (the hips' centre) and 1 (size and
//!   rotation): a square twice their distance, rotated so that the line
//!   between them points up (90°), then 1.25× larger on its long side;
//! - `pose_landmark/pose_landmark_by_roi_cpu.pbtxt` and
//!   `tensors_to_pose_landmarks_and_segmentation.pbtxt`: the region warped
//!   to 256×256 (values in [0, 1], the frame's edge replicated), the
//!   landmark model, the pose flag above 0.5, the 39 landmarks ÷ 256 with
//!   visibility and presence through a sigmoid, refined by the heatmap
//!   (a 7×7 window's sigmoid-weighted centre), the first 33 kept;
//! - `pose_landmarks_and_segmentation_inverse_projection.pbtxt`: the
//!   landmarks back through the region's rotation to the frame, the world
//!   landmarks rotated by it.
//!
//! [`BlazePose::pose`] is static-image mode, as the reference output in the
//! shared data was made: every frame detected afresh. Video mode, the next
//! frame's region from this frame's auxiliary landmarks
//! ([`landmarks_to_roi`]), is [`super::video`].

use super::Net;
use crate::{Error, Result};
use std::path::Path;

/// The detection model's input side.
const DETECT_SIZE: usize = 224;
/// The landmark model's input side.
const LANDMARK_SIZE: usize = 256;
/// Anchors of the detection model.
const NUM_ANCHORS: usize = 2254;
/// The detection model's values per anchor (box and 4 keypoints).
const NUM_COORDS: usize = 12;
/// A detection's least score (MediaPipe's `min_detection_confidence`, 0.5 by default).
pub const MIN_DETECTION_SCORE: f32 = 0.5;
/// How near the pixel a person is looked for (a detection's hips' centre),
/// as a fraction of the frame's longer side ([`BlazePose::pose_about`]).
pub const NEAR_RADIUS: f32 = 0.125;
/// The sides of the squares about the pixel searched in turn where the
/// whole frame gives no pose near it, the next where the last gave none, as
/// fractions of the frame's longer side: the person twice and four times as
/// large to the detector.
pub const NEAR_WINDOWS: [f32; 2] = [0.5, 0.25];
/// How near the pixel a detection's hips' centre must lie to be the person
/// there, besides [`NEAR_RADIUS`]: this fraction of its own whole-body
/// circle's radius (the detector's keypoint 0 to 1, about half a standing
/// person's height). A small figure's neighbour can stand within
/// [`NEAR_RADIUS`] of a frame's longer side; a body's own half-height
/// cannot reach past him.
pub const NEAR_BODY: f32 = 1.0;
/// How far a subject lost from view may have gone, in its whole-body
/// circle's radii per second (about a body's height a second, a brisk
/// walk): the distance the look about its last place allows grows by this
/// much while it is missing ([`BlazePose::pose_about`]).
pub const LOST_SPEED: f32 = 2.0;
/// The least pose flag (MediaPipe's `min_tracking_confidence` threshold, 0.5).
pub const MIN_POSE_FLAG: f32 = 0.5;
/// Weighted NMS: the IoU above which detections merge.
pub const NMS_IOU: f32 = 0.3;
/// The landmark model's landmarks (33 and 6 auxiliary).
const MODEL_LANDMARKS: usize = 39;
/// Landmarks reported.
pub const NUM_LANDMARKS: usize = 33;
/// The heatmap refinement's window side.
const HEATMAP_KERNEL: usize = 7;
/// The least heatmap confidence that refines a landmark.
const HEATMAP_MIN_CONFIDENCE: f32 = 0.5;

/// An 8-bit RGB frame, row-major.
#[derive(Debug, Clone)]
pub struct RgbFrame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// R, G, B per pixel.
    pub data: Vec<u8>,
}

impl RgbFrame {
    /// An error unless the frame has pixels and three bytes for each.
    fn check(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 || self.data.len() != self.width * self.height * 3 {
            return Err(Error::Invalid(format!(
                "an RGB frame of {}×{} needs {} bytes, not {}",
                self.width,
                self.height,
                self.width * self.height * 3,
                self.data.len()
            )));
        }
        Ok(())
    }
}

/// A rotated rectangle in pixels (MediaPipe's `NormalizedRect` × the frame's size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Centre, pixels.
    pub cx: f32,
    /// Centre, pixels.
    pub cy: f32,
    /// Width, pixels.
    pub w: f32,
    /// Height, pixels.
    pub h: f32,
    /// Rotation, radians (clockwise in the image, y down).
    pub rotation: f32,
}

/// How a warp fills what lies outside the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Border {
    Zero,
    Replicate,
}

/// A detection: the box (normalised to the frame), its 4 keypoints, its score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// xmin, ymin, xmax, ymax, normalised.
    pub bbox: [f32; 4],
    /// Keypoints, normalised (x, y).
    pub keypoints: [[f32; 2]; 4],
    /// Score in [0, 1].
    pub score: f32,
}

/// One frame's pose as BlazePose gives it.
#[derive(Debug, Clone)]
pub struct Landmarks {
    /// 33 landmarks: x, y in the frame's pixels (MediaPipe's: normalised × size), z (relative depth, frame-width units), visibility.
    pub image: [[f32; 4]; NUM_LANDMARKS],
    /// 33 world landmarks, metres, hip-centred, MediaPipe's axes (x right, y down, z away).
    pub world: [[f32; 3]; NUM_LANDMARKS],
    /// The pose flag.
    pub flag: f32,
    /// The region the landmarks were found in.
    pub roi: Rect,
    /// The two auxiliary landmarks (model landmarks 33 and 34: the body's
    /// centre and a point whose distance from it gives the body's size and
    /// rotation), pixels; where [`landmarks_to_roi`] puts the next frame's region.
    pub aux: [[f32; 2]; 2],
}

/// The two BlazePose models, run on the CPU or, after [`BlazePose::use_gpu`], the GPU.
pub struct BlazePose {
    detector: Net,
    landmarker: Net,
    anchors: Vec<[f32; 2]>,
    gpu: Option<Gpu>,
}

struct Gpu {
    ctx: std::sync::Arc<crate::gpu::GpuContext>,
    detector: crate::gpu::detect::GpuNet,
    landmarker: crate::gpu::detect::GpuNet,
}

/// The SSD anchors' centres (fixed size: width and height 1), as
/// `SsdAnchorsCalculator` lays them out for the detection graph's options.
pub fn ssd_anchors() -> Vec<[f32; 2]> {
    // (The layers' scales, 0.1484375-0.75, size anchors the model does not use: fixed_anchor_size.)
    let strides = [8usize, 16, 32, 32, 32];
    let n = strides.len();
    let mut out = Vec::with_capacity(NUM_ANCHORS);
    let mut layer = 0;
    while layer < n {
        let mut per_cell = 0;
        let mut last = layer;
        while last < n && strides[last] == strides[layer] {
            // Per layer one anchor of aspect ratio 1 and one of the interpolated scale.
            per_cell += 2;
            last += 1;
        }
        let fm = DETECT_SIZE.div_ceil(strides[layer]);
        for y in 0..fm {
            for x in 0..fm {
                for _ in 0..per_cell {
                    out.push([(x as f32 + 0.5) / fm as f32, (y as f32 + 0.5) / fm as f32]);
                }
            }
        }
        layer = last;
    }
    out
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Warps `rect` of `frame` onto a `size`×`size` tensor of RGB values mapped
/// from [0, 255] to [lo, hi], as MediaPipe's OpenCV image-to-tensor
/// converter does: output pixel (u, v) samples the frame at
/// centre + R(rotation)·((u/size − ½)·w, (v/size − ½)·h) in OpenCV's
/// convention (integers at pixel centres), bilinearly, rounded to 8 bits.
fn warp(frame: &RgbFrame, rect: &Rect, size: usize, lo: f32, hi: f32, border: Border) -> Vec<f32> {
    let (c, s) = (rect.rotation.cos(), rect.rotation.sin());
    let mut out = vec![0f32; size * size * 3];
    let scale = (hi - lo) / 255.0;
    let (fw, fh) = (frame.width as isize, frame.height as isize);
    let px = |x: isize, y: isize, k: usize| -> f32 {
        let (x, y) = match border {
            Border::Replicate => (x.clamp(0, fw - 1), y.clamp(0, fh - 1)),
            Border::Zero => {
                if x < 0 || y < 0 || x >= fw || y >= fh {
                    return 0.0;
                }
                (x, y)
            }
        };
        frame.data[(y as usize * frame.width + x as usize) * 3 + k] as f32
    };
    for v in 0..size {
        for u in 0..size {
            let lx = (u as f32 / size as f32 - 0.5) * rect.w;
            let ly = (v as f32 / size as f32 - 0.5) * rect.h;
            let sx = rect.cx + c * lx - s * ly;
            let sy = rect.cy + s * lx + c * ly;
            let (x0, y0) = (sx.floor(), sy.floor());
            let (dx, dy) = (sx - x0, sy - y0);
            let (x0, y0) = (x0 as isize, y0 as isize);
            for k in 0..3 {
                let val = px(x0, y0, k) * (1.0 - dx) * (1.0 - dy)
                    + px(x0 + 1, y0, k) * dx * (1.0 - dy)
                    + px(x0, y0 + 1, k) * (1.0 - dx) * dy
                    + px(x0 + 1, y0 + 1, k) * dx * dy;
                out[(v * size + u) * 3 + k] = val.round() * scale + lo;
            }
        }
    }
    out
}

fn iou(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let ix = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let iy = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let inter = ix * iy;
    let union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
    if union <= 0.0 {
        0.0
    } else {
        inter / union
    }
}

/// MediaPipe's weighted non-maximum suppression: the best detection left,
/// its box and keypoints averaged (by score) over every detection above
/// [`NMS_IOU`] with it, those removed, again.
pub fn weighted_nms(mut dets: Vec<Detection>) -> Vec<Detection> {
    dets.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut out = Vec::new();
    while let Some(top) = dets.first().copied() {
        let (group, rest): (Vec<Detection>, Vec<Detection>) =
            dets.into_iter().partition(|d| iou(&d.bbox, &top.bbox) > NMS_IOU);
        if group.is_empty() {
            break; // a degenerate box overlaps nothing, not even itself
        }
        let total: f32 = group.iter().map(|d| d.score).sum();
        let mut merged = top;
        if total > 0.0 {
            merged.bbox = std::array::from_fn(|k| group.iter().map(|d| d.bbox[k] * d.score).sum::<f32>() / total);
            merged.keypoints = std::array::from_fn(|k| {
                std::array::from_fn(|j| group.iter().map(|d| d.keypoints[k][j] * d.score).sum::<f32>() / total)
            });
        }
        out.push(merged);
        dets = rest;
    }
    out
}

fn normalize_radians(a: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    a - tau * ((a + std::f32::consts::PI) / tau).floor()
}

/// The person's region from a detection (`pose_detection_to_roi.pbtxt`).
pub fn detection_to_roi(d: &Detection, width: usize, height: usize) -> Rect {
    let (w, h) = (width as f32, height as f32);
    let (x0, y0) = (d.keypoints[0][0] * w, d.keypoints[0][1] * h);
    let (x1, y1) = (d.keypoints[1][0] * w, d.keypoints[1][1] * h);
    let size = 2.0 * ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
    let rotation = normalize_radians(std::f32::consts::FRAC_PI_2 - (-(y1 - y0)).atan2(x1 - x0));
    // RectTransformation: square on the long side, then 1.25×.
    let side = size * 1.25;
    Rect { cx: x0, cy: y0, w: side, h: side, rotation }
}

/// The next frame's region from a frame's auxiliary landmarks
/// (`pose_landmark/pose_landmarks_to_roi.pbtxt`): centred on the first, a
/// square twice its distance to the second, rotated so that the line between
/// them points up, then 1.25× larger on its long side (as in the graph the
/// mediapipe 0.10.14 wheel runs; the published file says 1.5, see
/// [`super::video`]).
pub fn landmarks_to_roi(aux: &[[f32; 2]; 2]) -> Rect {
    let ([x0, y0], [x1, y1]) = (aux[0], aux[1]);
    let size = 2.0 * ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
    let rotation = normalize_radians(std::f32::consts::FRAC_PI_2 - (-(y1 - y0)).atan2(x1 - x0));
    let side = size * 1.25;
    Rect { cx: x0, cy: y0, w: side, h: side, rotation }
}

impl BlazePose {
    /// Loads the detection and landmark models.
    pub fn load(detector: &Path, landmarker: &Path) -> Result<BlazePose> {
        let d = Net::load(detector)?;
        let mut l = Net::load(landmarker)?;
        let expect = |net: &Net, path: &Path, input: usize, outputs: &[usize]| -> Result<()> {
            let shape = net.input_shape();
            let outs: Vec<usize> = net.model.outputs.iter().map(|&o| net.model.tensors[o].len()).collect();
            if shape != [1, input, input, 3]
                || outs.len() < outputs.len()
                || outs.iter().zip(outputs).any(|(a, b)| a != b)
            {
                return Err(Error::file(
                    path,
                    format!("not the BlazePose model expected (input {shape:?}, outputs of {outs:?} values)"),
                ));
            }
            Ok(())
        };
        expect(&d, detector, DETECT_SIZE, &[NUM_ANCHORS * NUM_COORDS, NUM_ANCHORS])?;
        expect(
            &l,
            landmarker,
            LANDMARK_SIZE,
            &[MODEL_LANDMARKS * 5, 1, LANDMARK_SIZE * LANDMARK_SIZE, 64 * 64 * MODEL_LANDMARKS, MODEL_LANDMARKS * 3],
        )?;
        // The segmentation mask (output 2) is not used: its branch is not computed.
        l.skip_outputs(&[2]);
        Ok(BlazePose { detector: d, landmarker: l, anchors: ssd_anchors(), gpu: None })
    }

    /// Runs both models on the GPU from now on (the kernels of `shaders/detect/`).
    pub fn use_gpu(&mut self, ctx: std::sync::Arc<crate::gpu::GpuContext>) -> Result<()> {
        let detector = crate::gpu::detect::GpuNet::new(&ctx, &self.detector)?;
        let landmarker = crate::gpu::detect::GpuNet::new(&ctx, &self.landmarker)?;
        self.gpu = Some(Gpu { ctx, detector, landmarker });
        Ok(())
    }

    /// The adapter the models run on, `None` on the CPU.
    pub fn adapter(&self) -> Option<String> {
        self.gpu.as_ref().map(|g| g.ctx.adapter_name().to_string())
    }

    fn run(&self, landmarks: bool, input: &[f32]) -> Result<Vec<Vec<f32>>> {
        match (&self.gpu, landmarks) {
            (Some(g), false) => g.detector.run(&g.ctx, input),
            (Some(g), true) => g.landmarker.run(&g.ctx, input),
            (None, false) => self.detector.run(input).map_err(Error::Invalid),
            (None, true) => self.landmarker.run(input).map_err(Error::Invalid),
        }
    }

    /// The bundled models (`assets/models/pose_detection.tflite`, `pose_landmark_full.tflite`).
    pub fn bundled() -> Result<BlazePose> {
        let (d, l) = crate::assets::blazepose_models();
        BlazePose::load(&d, &l)
    }

    /// The people detected in a frame, best first (boxes and keypoints normalised to the frame).
    pub fn detect(&self, frame: &RgbFrame) -> Result<Vec<Detection>> {
        let (w, h) = (frame.width as f32, frame.height as f32);
        let side = w.max(h);
        self.detect_in(frame, [0.5 * w, 0.5 * h], side)
    }

    /// The people detected in the square of `side` pixels centred at
    /// `centre` (the frame's pixels, zero outside it), scaled to the
    /// detector's input, best first; boxes and keypoints normalised to the
    /// frame. The whole frame's square is [`BlazePose::detect`]; a smaller
    /// one finds a person too small for it in the whole frame.
    pub fn detect_in(&self, frame: &RgbFrame, centre: [f32; 2], side: f32) -> Result<Vec<Detection>> {
        frame.check()?;
        let (w, h) = (frame.width as f32, frame.height as f32);
        let roi = Rect { cx: centre[0], cy: centre[1], w: side, h: side, rotation: 0.0 };
        let input = warp(frame, &roi, DETECT_SIZE, -1.0, 1.0, Border::Zero);
        let outs = self.run(false, &input)?;
        let (boxes, scores) = (&outs[0], &outs[1]);
        // From the square's normalised coordinates to the frame's: the
        // padding of a square centred on the frame taken off, then the
        // square's offset from the frame's centre (0 for the whole frame's).
        let (pad_x, pad_y) = (0.5 * (1.0 - w / side), 0.5 * (1.0 - h / side));
        let (off_x, off_y) = ((centre[0] - 0.5 * w) / w, (centre[1] - 0.5 * h) / h);
        let to_frame =
            |x: f32, y: f32| [(x - pad_x) / (1.0 - 2.0 * pad_x) + off_x, (y - pad_y) / (1.0 - 2.0 * pad_y) + off_y];
        let s = DETECT_SIZE as f32;
        let mut dets = Vec::new();
        for (i, a) in self.anchors.iter().enumerate() {
            let score = sigmoid(scores[i].clamp(-100.0, 100.0));
            if score < MIN_DETECTION_SCORE {
                continue;
            }
            let r = &boxes[i * NUM_COORDS..][..NUM_COORDS];
            let (xc, yc, bw, bh) = (r[0] / s + a[0], r[1] / s + a[1], r[2] / s, r[3] / s);
            let lo = to_frame(xc - 0.5 * bw, yc - 0.5 * bh);
            let hi = to_frame(xc + 0.5 * bw, yc + 0.5 * bh);
            let keypoints = std::array::from_fn(|k| to_frame(r[4 + 2 * k] / s + a[0], r[5 + 2 * k] / s + a[1]));
            dets.push(Detection { bbox: [lo[0], lo[1], hi[0], hi[1]], keypoints, score });
        }
        Ok(weighted_nms(dets))
    }

    /// The landmarks in a region, `None` where the pose flag says nobody is there.
    pub fn landmarks(&self, frame: &RgbFrame, roi: &Rect) -> Result<Option<Landmarks>> {
        frame.check()?;
        let input = warp(frame, roi, LANDMARK_SIZE, 0.0, 1.0, Border::Replicate);
        let outs = self.run(true, &input)?;
        let flag = outs[1][0];
        if flag < MIN_POSE_FLAG {
            return Ok(None);
        }
        let raw = &outs[0];
        let heat = &outs[3];
        let s = LANDMARK_SIZE as f32;
        let (c, sn) = (roi.rotation.cos(), roi.rotation.sin());
        let mut image = [[0f32; 4]; NUM_LANDMARKS + 2];
        for (j, lm) in image.iter_mut().enumerate() {
            let r = &raw[j * 5..][..5];
            let (mut x, mut y) = (r[0] / s, r[1] / s);
            if let Some((rx, ry)) = refine_from_heatmap(heat, j, x, y) {
                x = rx;
                y = ry;
            }
            let (lx, ly) = (x - 0.5, y - 0.5);
            lm[0] = (c * lx - sn * ly) * roi.w + roi.cx;
            lm[1] = (sn * lx + c * ly) * roi.h + roi.cy;
            lm[2] = r[2] / s * roi.w / frame.width as f32;
            lm[3] = sigmoid(r[3]);
        }
        let wr = &outs[4];
        let world = std::array::from_fn(|j| {
            let (x, y, z) = (wr[3 * j], wr[3 * j + 1], wr[3 * j + 2]);
            [c * x - sn * y, sn * x + c * y, z]
        });
        let aux = [[image[33][0], image[33][1]], [image[34][0], image[34][1]]];
        let image = std::array::from_fn(|j| image[j]);
        Ok(Some(Landmarks { image, world, flag, roi: *roi, aux }))
    }

    /// A frame's pose in static-image mode: detection, then the landmarks in
    /// the first detection's region; `None` where nobody is found.
    pub fn pose(&self, frame: &RgbFrame) -> Result<Option<Landmarks>> {
        self.pose_near(frame, None)
    }

    /// As [`BlazePose::pose`], but where `near` (pixels) is given, the person
    /// whose hips' centre (the detection's keypoint 0) lies nearest it among
    /// those detected — the subject followed from frame to frame past a
    /// bystander a single frame might score higher — rather than the best
    /// scored (MediaPipe's choice).
    pub fn pose_near(&self, frame: &RgbFrame, near: Option<[f32; 2]>) -> Result<Option<Landmarks>> {
        let dets = self.detect(frame)?;
        self.landmarks_of_nearest(frame, &dets, near)
    }

    /// As [`BlazePose::pose_near`], but where the whole frame detects nobody
    /// near `near` (within [`NEAR_RADIUS`] of the frame's longer side and
    /// [`NEAR_BODY`] of the detection's own size), or the landmark model
    /// finds no pose in the region of the one nearest it, the squares of
    /// [`NEAR_WINDOWS`] about it are searched in turn
    /// ([`BlazePose::detect_in`]): a person too small for the detector in
    /// the whole frame (a figure of 90 px in a 360 px frame, or of 60 px in
    /// a 576 px one) is found there. Where someone was seen near at some
    /// scale but gave no pose, nobody; where nobody was seen near at any,
    /// on the first look (`lost_for` `None`: the pixel the user points at,
    /// before the subject was first found) the whole frame's nearest within
    /// [`NEAR_RADIUS`] alone (a rough pointer), else nobody. Else
    /// `near` is the subject's last place, `lost_for` seconds ago: near
    /// allows [`LOST_SPEED`] more for each second, and where nobody is near,
    /// nobody (someone farther off is someone else). For a subject the user
    /// points at (`detect --person-at`).
    pub fn pose_about(&self, frame: &RgbFrame, near: [f32; 2], lost_for: Option<f32>) -> Result<Option<Landmarks>> {
        let dets = self.detect(frame)?;
        let longer = frame.width.max(frame.height) as f32;
        let radius = NEAR_RADIUS * longer;
        let gone = LOST_SPEED * lost_for.unwrap_or(0.0);
        let is_near = |d: &Detection| {
            let r = body_radius(d, frame);
            hips_distance(d, frame, near) <= radius.min(NEAR_BODY * r) + gone * r
        };
        let mut seen_near = dets.iter().any(is_near);
        if seen_near {
            if let Some(l) = self.landmarks_of_nearest(frame, &dets, Some(near))? {
                return Ok(Some(l));
            }
        }
        for window in NEAR_WINDOWS {
            let closer: Vec<Detection> =
                self.detect_in(frame, near, window * longer)?.into_iter().filter(|d| is_near(d)).collect();
            if !closer.is_empty() {
                seen_near = true;
                if let Some(l) = self.landmarks_of_nearest(frame, &closer, Some(near))? {
                    return Ok(Some(l));
                }
            }
        }
        if seen_near || lost_for.is_some() {
            return Ok(None);
        }
        let within: Vec<Detection> = dets.into_iter().filter(|d| hips_distance(d, frame, near) <= radius).collect();
        self.landmarks_of_nearest(frame, &within, Some(near))
    }

    /// [`BlazePose::pose_about`] (`lost_for` passed on) where there is a
    /// place to look about and `closer` says to, else [`BlazePose::pose_near`].
    pub fn pose_looking(
        &self,
        frame: &RgbFrame,
        near: Option<[f32; 2]>,
        closer: bool,
        lost_for: Option<f32>,
    ) -> Result<Option<Landmarks>> {
        match near {
            Some(p) if closer => self.pose_about(frame, p, lost_for),
            _ => self.pose_near(frame, near),
        }
    }

    /// The landmarks of the detection nearest `near` (the best scored without it), `None` where there is none.
    fn landmarks_of_nearest(
        &self,
        frame: &RgbFrame,
        dets: &[Detection],
        near: Option<[f32; 2]>,
    ) -> Result<Option<Landmarks>> {
        let chosen = match near {
            None => dets.first(),
            Some(p) => dets.iter().min_by(|a, b| hips_distance(a, frame, p).total_cmp(&hips_distance(b, frame, p))),
        };
        match chosen {
            Some(d) => self.landmarks(frame, &detection_to_roi(d, frame.width, frame.height)),
            None => Ok(None),
        }
    }
}

/// The radius of a detection's whole-body circle (its keypoint 0 to 1), pixels.
fn body_radius(d: &Detection, frame: &RgbFrame) -> f32 {
    ((d.keypoints[1][0] - d.keypoints[0][0]) * frame.width as f32)
        .hypot((d.keypoints[1][1] - d.keypoints[0][1]) * frame.height as f32)
}

/// How far a detection's hips' centre (its keypoint 0) lies from a pixel of the frame, pixels.
fn hips_distance(d: &Detection, frame: &RgbFrame, [x, y]: [f32; 2]) -> f32 {
    (d.keypoints[0][0] * frame.width as f32 - x).hypot(d.keypoints[0][1] * frame.height as f32 - y)
}

/// The hips' centre of a frame's landmarks, pixels (where [`BlazePose::pose_near`] looks next).
pub fn hips_centre(l: &Landmarks) -> [f32; 2] {
    [0.5 * (l.image[23][0] + l.image[24][0]), 0.5 * (l.image[23][1] + l.image[24][1])]
}

/// The heatmap's refinement of landmark `j` at (x, y) in the crop's
/// normalised coordinates: the sigmoid-weighted mean position over the
/// 7×7 cells about it, where the window's highest confidence reaches
/// [`HEATMAP_MIN_CONFIDENCE`].
fn refine_from_heatmap(heat: &[f32], j: usize, x: f32, y: f32) -> Option<(f32, f32)> {
    let (hw, hh, ch) = (64usize, 64usize, MODEL_LANDMARKS);
    let col = (x * hw as f32) as isize;
    let row = (y * hh as f32) as isize;
    if col < 0 || row < 0 || col >= hw as isize || row >= hh as isize {
        return None;
    }
    let off = (HEATMAP_KERNEL as isize - 1) / 2;
    let (mut sum, mut wc, mut wr, mut best) = (0f32, 0f32, 0f32, 0f32);
    for r in (row - off).max(0)..(row + off + 1).min(hh as isize) {
        for cc in (col - off).max(0)..(col + off + 1).min(hw as isize) {
            let conf = sigmoid(heat[(r as usize * hw + cc as usize) * ch + j]);
            sum += conf;
            best = best.max(conf);
            wc += cc as f32 * conf;
            wr += r as f32 * conf;
        }
    }
    (best >= HEATMAP_MIN_CONFIDENCE && sum > 0.0).then(|| (wc / sum / hw as f32, wr / sum / hh as f32))
}
