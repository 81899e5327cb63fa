//! The arguments every command that reads real footage shares: where the
//! frames come from, the camera, the keypoints.

use super::{check_count, check_range, Printer};
use sillywalk::camera::PinholeCamera;
use sillywalk::formats::calib::Calibration;
use sillywalk::formats::keypoints::{self, KeypointFormat, Keypoints, PersonChoice};
use sillywalk::video::{FrameSelection, FrameSource};
use std::path::{Path, PathBuf};

/// Frames: a folder of PNGs or a video, and which of them.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct FrameArgs {
    /// Folder of frames (*.png)
    #[arg(long, conflicts_with = "video", required_unless_present = "video")]
    pub frames: Option<PathBuf>,
    /// A video file (mp4, mov, avi, mkv, webm: whatever ffmpeg decodes), decoded as needed
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// The first frame taken (0-based)
    #[arg(long, default_value_t = 0)]
    pub start: usize,
    /// How many frames (default: to the end)
    #[arg(long)]
    pub count: Option<usize>,
    /// Take every K-th frame
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// Resize the video's frames on decode by this factor (the camera and the keypoints follow)
    #[arg(long, default_value_t = 1.0)]
    pub scale: f32,
}

impl FrameArgs {
    pub fn source(&self) -> anyhow::Result<FrameSource> {
        check_count("every", self.every, 1..=10_000)?;
        check_range("scale", self.scale, 0.01..=4.0)?;
        if let Some(n) = self.count {
            check_count("count", n, 1..=10_000_000)?;
        }
        let sel = FrameSelection { start: self.start, count: self.count, every: self.every, scale: self.scale };
        Ok(match (&self.frames, &self.video) {
            (_, Some(v)) => FrameSource::video(v, &sel)?,
            (Some(d), None) => FrameSource::folder(d, &sel)?,
            (None, None) => anyhow::bail!("give --frames DIR or --video FILE"),
        })
    }
}

/// The camera: a calibration file, or a field of view.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CameraArgs {
    /// Calibration: Pose2Sim/OpenCV TOML or sillywalk's JSON (README, "Calibration")
    #[arg(long)]
    pub calib: Option<PathBuf>,
    /// The camera's name in a calibration file of several
    #[arg(long, requires = "calib")]
    pub cam: Option<String>,
    /// Without --calib: the horizontal field of view, degrees (default: focal 1.25 × width, 43.6°)
    #[arg(long, conflicts_with = "calib")]
    pub fov_deg: Option<f32>,
}

impl CameraArgs {
    pub fn calibration(&self) -> anyhow::Result<Option<Calibration>> {
        Ok(match &self.calib {
            Some(c) => Some(Calibration::read(c, self.cam.as_deref())?),
            None => None,
        })
    }

    /// The camera of frames `w × h` read at `scale` of the recording, checked against a calibration.
    pub fn camera(
        &self,
        calib: Option<&Calibration>,
        origin: &Path,
        (w, h): (u32, u32),
        scale: f32,
        p: &Printer,
    ) -> anyhow::Result<PinholeCamera> {
        if let Some(c) = calib {
            if let Some(note) = c.check_frames(origin, w, h, scale)? {
                p.note(note);
            }
            return Ok(c.camera(w, h, scale));
        }
        let focal = match self.fov_deg {
            Some(d) => {
                check_range("fov-deg", d, 1.0..=170.0)?;
                0.5 * w as f32 / (0.5 * d.to_radians()).tan()
            }
            None => sillywalk::filter::sequence::DEFAULT_FOCAL_PER_WIDTH * w as f32,
        };
        let mut cam = PinholeCamera::look_at(glam::Vec3::ZERO, glam::Vec3::Z, focal, w, h);
        cam.cx = 0.5 * w as f32;
        cam.cy = 0.5 * h as f32;
        Ok(cam)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    Body25,
    Body25b,
    Coco18,
    Coco17,
    Halpe26,
    Wholebody133,
    Mediapipe33,
    Joints2d,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum PersonArg {
    #[default]
    Auto,
}

/// Keypoints of every frame, and whose.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct KeypointArgs {
    /// Keypoints: an OpenPose folder (BODY_25, BODY_25B, COCO-18; COCO-17, Halpe-26, COCO-WholeBody-133), MMPose's predictions (RTMPose's), Ultralytics' pose labels (YOLO-pose: a folder of .txt), a MediaPipe landmark file, COCO-style results (COCO-17, AlphaPose's Halpe-26, COCO-WholeBody-133) or joints2d.json
    #[arg(long, aliases = ["init", "joints2d"])]
    pub keypoints: Option<PathBuf>,
    /// The keypoints' layout, where the file cannot tell (BODY_25 and BODY_25B look alike)
    #[arg(long, value_enum, requires = "keypoints")]
    pub keypoint_format: Option<FormatArg>,
    /// The subject: `auto`, the largest, most confident person of the first frame
    #[arg(long, value_enum, default_value_t = PersonArg::Auto)]
    pub person: PersonArg,
    /// The subject: instead, the person of the first frame nearest this pixel, "X,Y" (with --keypoints; `track` without: the person the built-in detector follows)
    #[arg(long)]
    pub person_at: Option<String>,
}

impl KeypointArgs {
    /// The subject's keypoints in the pixels of frames read at `scale`
    /// (undistorted through the calibration where there is one), checked
    /// to lie in frames of `size` at `scale` (named by `frame`) where it is known.
    pub fn read(
        &self,
        calib: Option<&Calibration>,
        scale: f32,
        size: Option<((u32, u32), &str)>,
        p: &Printer,
    ) -> anyhow::Result<Option<Keypoints>> {
        let Some(path) = &self.keypoints else {
            self.check_person_at()?;
            return Ok(None);
        };
        let format = self.keypoint_format.map(|f| match f {
            FormatArg::Body25 => KeypointFormat::Body25,
            FormatArg::Body25b => KeypointFormat::Body25B,
            FormatArg::Coco18 => KeypointFormat::Coco18,
            FormatArg::Coco17 => KeypointFormat::Coco17,
            FormatArg::Halpe26 => KeypointFormat::Halpe26,
            FormatArg::Wholebody133 => KeypointFormat::WholeBody133,
            FormatArg::Mediapipe33 => KeypointFormat::MediaPipe33,
            FormatArg::Joints2d => KeypointFormat::Joints2d,
        });
        let person = match &self.person_at {
            None => PersonChoice::Auto,
            Some(s) => PersonChoice::At(parse_person_at(s)?),
        };
        // The recording's size, as the detector saw it: the frames' at scale
        // 1, else the calibration's (for keypoints in fractions of the frame).
        let full = |d: u32| (d as f32 / scale).round() as u32;
        let recording = match (size, calib) {
            (Some(((w, h), _)), _) => Some((full(w), full(h))),
            (None, Some(c)) => Some((c.width, c.height)),
            (None, None) => None,
        };
        let mut kp = keypoints::read_sized(path, format, person, recording)?;
        if let Some(n) = &kp.format_note {
            p.note(n);
        }
        if kp.max_people > 1 {
            p.note(format!(
                "{} people in some frames: following one, missing in {} of {} frames",
                kp.max_people,
                kp.missing_frames,
                kp.frames.len()
            ));
        }
        // In the file's pixels, those of the recording (undistortion bends
        // points far past the frame back towards it).
        if let (Some((_, frame)), Some((w, h))) = (size, recording) {
            if let Some(note) = kp.check_within(path, w, h, frame)? {
                p.note(note);
            }
        }
        kp.to_frame_pixels(calib, scale);
        Ok(Some(kp))
    }

    /// `--person-at` picks a person of `--keypoints`' file: without one,
    /// where nothing else takes the pixel (`track`'s built-in detector
    /// does), it is an error rather than ignored.
    pub fn check_person_at(&self) -> anyhow::Result<()> {
        if self.keypoints.is_none() && self.person_at.is_some() {
            anyhow::bail!("--person-at picks a person of the --keypoints file; there is none");
        }
        Ok(())
    }
}

/// `--person-at`'s pixel, "X,Y".
pub fn parse_person_at(s: &str) -> anyhow::Result<glam::Vec2> {
    let xy: Vec<f32> = s.split(',').filter_map(|v| v.trim().parse().ok()).collect();
    if xy.len() != 2 || xy.iter().any(|v| !v.is_finite()) {
        anyhow::bail!("--person-at wants X,Y in pixels, got '{s}'");
    }
    Ok(glam::Vec2::new(xy[0], xy[1]))
}

/// The pose-parts file that `--pose-parts FILE` and `--no-pose-parts` choose:
/// the given one, else the bundled one, or none.
pub fn pose_parts_path(file: &Option<PathBuf>, none: bool) -> Option<PathBuf> {
    (!none).then(|| file.clone().unwrap_or_else(sillywalk::assets::pose_parts))
}
