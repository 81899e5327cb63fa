//! Frames in: a folder of images or a video file decoded by the `ffmpeg`
//! program as the frames are needed, with the same selection for both
//! (first frame, count, every K-th, resize).

mod ffmpeg;
mod frames;
mod source;

pub use ffmpeg::{probe, VideoInfo};
pub use frames::{check_frame_size, load_gray, read_frame_dir, GrayImage, MAX_FRAME_PIXELS};
pub use source::{FrameSelection, FrameSource, RgbFrames};
