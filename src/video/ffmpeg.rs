//! The `ffmpeg` and `ffprobe` programs as child processes: the stream's
//! size, rate and frame count, and its frames as raw 8-bit grey, streamed
//! through a pipe one at a time (never the whole video in memory).

use super::frames::check_frame_size;
use super::frames::GrayImage;
use crate::error::{Error, Result};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};

/// What `ffprobe` says of a video's first video stream.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoInfo {
    pub width: u32,
    pub height: u32,
    /// Frames per second (the stream's nominal rate).
    pub fps: f32,
    /// Frames in the stream, counted by reading its packets.
    pub frames: usize,
}

fn missing_program(path: &Path, program: &str, e: &std::io::Error) -> Error {
    if e.kind() == std::io::ErrorKind::NotFound {
        Error::file(path, format!("cannot decode: the `{program}` program is not installed (apt-get install ffmpeg)"))
    } else {
        Error::file(path, format!("cannot run `{program}`: {e}"))
    }
}

fn first_line(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let l = s.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("no message").to_string();
    // The file's own path adds nothing after the path the error already names.
    l.chars().take(200).collect()
}

/// Size, rate and frame count of a video, or a one-line error naming it.
pub fn probe(path: &Path) -> Result<VideoInfo> {
    if !path.is_file() {
        return Err(Error::file(path, "no such video file"));
    }
    let out = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_packets"])
        .args(["-show_entries", "stream=width,height,r_frame_rate,nb_read_packets", "-of", "json"])
        .arg(path)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| missing_program(path, "ffprobe", &e))?;
    if !out.status.success() {
        return Err(Error::file(path, format!("not a video ffprobe can read ({})", first_line(&out.stderr))));
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| Error::file(path, format!("ffprobe's answer is not JSON: {e}")))?;
    let s = v["streams"].get(0).ok_or_else(|| Error::file(path, "not a video: it has no video stream"))?;
    let dim = |k: &str| s[k].as_u64().filter(|&d| d > 0 && d <= u32::MAX as u64).map(|d| d as u32);
    let (Some(width), Some(height)) = (dim("width"), dim("height")) else {
        return Err(Error::file(path, "not a video: its stream has no frame size"));
    };
    let fps = s["r_frame_rate"]
        .as_str()
        .and_then(|r| {
            let (a, b) = r.split_once('/')?;
            let (a, b) = (a.parse::<f64>().ok()?, b.parse::<f64>().ok()?);
            (b > 0.0).then(|| (a / b) as f32)
        })
        .filter(|f| f.is_finite() && *f > 0.0 && *f <= 10_000.0)
        .ok_or_else(|| Error::file(path, "not a video: its stream has no frame rate"))?;
    let frames = s["nb_read_packets"].as_str().and_then(|n| n.parse::<usize>().ok()).unwrap_or(0);
    if frames == 0 {
        return Err(Error::file(path, "the video has no frames"));
    }
    check_frame_size(path, width, height)?;
    Ok(VideoInfo { width, height, fps, frames })
}

/// A running decoder: frames `start, start + every, …` (`count` of them),
/// scaled to `width × height`, read one at a time.
pub(crate) struct Decoder {
    path: PathBuf,
    child: Child,
    stdout: ChildStdout,
    /// Drains ffmpeg's messages so that a chatty decoder never blocks on a full pipe.
    stderr: Option<std::thread::JoinHandle<Vec<u8>>>,
    width: u32,
    height: u32,
    /// Bytes a pixel: 1 (grey) or 3 (RGB).
    channels: usize,
    left: usize,
}

impl Decoder {
    /// Starts decoding frames `start, start + every, …` (`count` of them) at `size`, as 8-bit grey, or RGB where `rgb`.
    pub(crate) fn start_as(
        path: &Path,
        info: &VideoInfo,
        (start, every, count): (usize, usize, usize),
        size: (u32, u32),
        rgb: bool,
    ) -> Result<Decoder> {
        let last = start + every * count.saturating_sub(1);
        let mut filter = format!("select='between(n,{start},{last})*not(mod(n-{start},{every}))'");
        if size != (info.width, info.height) {
            filter.push_str(&format!(",scale={}:{}:flags=area", size.0, size.1));
        }
        let mut child = Command::new("ffmpeg")
            .args(["-v", "error", "-nostdin", "-noautorotate", "-i"])
            .arg(path)
            .args(["-vf", &filter, "-fps_mode", "passthrough", "-frames:v", &count.to_string()])
            .args(["-f", "rawvideo", "-pix_fmt", if rgb { "rgb24" } else { "gray" }, "-"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| missing_program(path, "ffmpeg", &e))?;
        let stdout = child.stdout.take().ok_or_else(|| Error::file(path, "ffmpeg gave no output pipe"))?;
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut v = Vec::new();
                let _ = s.read_to_end(&mut v);
                v
            })
        });
        let channels = if rgb { 3 } else { 1 };
        Ok(Decoder {
            path: path.to_path_buf(),
            child,
            stdout,
            stderr,
            width: size.0,
            height: size.1,
            channels,
            left: count,
        })
    }

    /// The next frame; `None` after the last one asked for.
    pub(crate) fn next_frame(&mut self) -> Option<Result<GrayImage>> {
        let buf = match self.next_bytes()? {
            Ok(b) => b,
            Err(e) => return Some(Err(e)),
        };
        let img = image::GrayImage::from_raw(self.width, self.height, buf).expect("the buffer is one frame");
        Some(Ok(GrayImage::from_luma8(&img)))
    }

    /// The next frame's raw bytes (grey or RGB, row-major).
    pub(crate) fn next_bytes(&mut self) -> Option<Result<Vec<u8>>> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let mut buf = vec![0u8; self.width as usize * self.height as usize * self.channels];
        if let Err(e) = self.stdout.read_exact(&mut buf) {
            let _ = self.child.wait();
            let err = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
            self.left = 0;
            let why = if err.is_empty() { e.to_string() } else { first_line(&err) };
            return Some(Err(Error::file(&self.path, format!("decoding stopped before the frames asked for ({why})"))));
        }
        Some(Ok(buf))
    }
}

impl Drop for Decoder {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
