//! The motion to render: a clip sampled at the output rate, sub-frames for motion blur, looped clips carried on by a cycle's travel.

use super::SynthParams;
use crate::body::{BodyShape, Pose, NUM_JOINTS};
use crate::error::{Error, Result};
use crate::mocap::{retarget, Clip};
use glam::Vec3;

/// The source joints at fractional source frame `s`; a looped clip repeats,
/// each cycle moved on by one cycle's horizontal travel.
fn joints_at(src: &[[Vec3; NUM_JOINTS]], looped: bool, s: f32) -> Option<[Vec3; NUM_JOINTS]> {
    let n = src.len();
    let k = s.floor() as usize;
    let frac = s - k as f32;
    let fetch = |i: usize| -> Option<[Vec3; NUM_JOINTS]> {
        if !looped {
            return src.get(i).copied();
        }
        let period = n - 1;
        let (cycle, idx) = (i / period, i % period);
        let mut travel = src[period][0] - src[0][0];
        travel.y = 0.0;
        let mut j = src[idx];
        for p in j.iter_mut() {
            *p += travel * cycle as f32;
        }
        Some(j)
    };
    let a = fetch(k)?;
    if frac < 1e-6 {
        return Some(a);
    }
    let b = fetch(k + 1)?;
    let mut out = a;
    for (o, q) in out.iter_mut().zip(b.iter()) {
        *o = o.lerp(*q, frac);
    }
    Some(out)
}

/// The poses to render: per output frame, the poses of its sub-frames
/// (one without blur), in sillywalk's body fitted to the subject.
pub struct Motion {
    pub fps: f32,
    pub shape: BodyShape,
    pub frames: Vec<Vec<Pose>>,
}

/// Samples a clip at the output rate from `start`; checks the clip is long enough.
pub(crate) fn sample_motion(clip: &Clip, params: &SynthParams) -> Result<Motion> {
    let rt = retarget::retarget(clip, None)?;
    let fps = params.fps.unwrap_or(clip.fps);
    if !(fps > 0.0) {
        return Err(Error::Invalid(format!("the output frame rate must be positive, got {fps}")));
    }
    let n_src = clip.frames.len();
    if params.start >= n_src {
        return Err(Error::file(
            &clip.path,
            format!("start frame {} is beyond the clip's {n_src} frames", params.start),
        ));
    }
    let step = clip.fps / fps;
    let available =
        if clip.looped { usize::MAX } else { ((n_src - 1 - params.start) as f32 / step).floor() as usize + 1 };
    let default_frames = if clip.looped { (((n_src - 1) as f32) / step).round().max(1.0) as usize } else { available };
    let frames = params.frames.unwrap_or(default_frames);
    if frames == 0 {
        return Err(Error::Invalid("a sequence needs at least 1 frame".into()));
    }
    if frames > available {
        return Err(Error::file(
            &clip.path,
            format!(
                "{frames} frames at {fps} fps from frame {} run past the clip's end (at most {available})",
                params.start
            ),
        ));
    }
    let subs = params.blur_samples.max(1);
    let mut solver = retarget::Retargeter::default();
    let mut out = Vec::with_capacity(frames);
    for k in 0..frames {
        let mut poses = Vec::with_capacity(subs);
        for s in 0..subs {
            // Sub-frames spread over the shutter interval, centred on the frame time.
            let dt = if subs == 1 { 0.0 } else { (s as f32 + 0.5) / subs as f32 - 0.5 };
            let t = (params.start as f32 + (k as f32 + dt * 0.5) * step).clamp(0.0, f32::MAX);
            let t = if clip.looped { t } else { t.min((n_src - 1) as f32) };
            let j = joints_at(&rt.source, clip.looped, t).expect("checked against the clip's length");
            poses.push(solver.solve(&j));
        }
        out.push(poses);
    }
    Ok(Motion { fps, shape: rt.shape, frames: out })
}
