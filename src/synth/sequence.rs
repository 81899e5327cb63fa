//! A rendered sequence written whole: frames and truth under temporary names, renamed into place at the end.

use super::{cameras, render, sample_motion, Motion, Setup, SynthParams};
use crate::body::{self, JOINT_NAMES, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::cues::GrayImage;
use crate::error::{Error, Result};
use crate::formats::truth::{Truth, TruthFrame};
use crate::mocap::{self};
use rand::SeedableRng;
use std::path::Path;

/// Renders a motion file into `out/frames/NNNNNN.png` and `out/truth.json`.
/// Everything is written under temporary names and renamed at the end, so
/// a failure leaves no half-written sequence. `progress` is called per frame.
pub fn synthesize(
    motion_file: &Path,
    out: &Path,
    params: &SynthParams,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Truth> {
    if params.width < 16 || params.height < 16 || params.width > 8192 || params.height > 8192 {
        return Err(Error::Invalid(format!(
            "frame size {}×{} must be 16..8192 pixels a side",
            params.width, params.height
        )));
    }
    if !(params.distance > 0.1)
        || !(params.noise >= 0.0)
        || !params.view_deg.is_finite()
        || !params.camera_height.is_finite()
    {
        return Err(Error::Invalid(
            "the camera distance must be over 0.1 m, the noise at least 0, angles and heights finite".into(),
        ));
    }
    let clip = mocap::load(motion_file, &Default::default())?;
    let motion = sample_motion(&clip, params)?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(params.seed);
    let setup = Setup::new(params, &mut rng)?;
    let cams = cameras(&motion, params);
    let (background, texs, actor, bg_path) = (&setup.background, &setup.textures, &setup.actor, &setup.background_path);

    std::fs::create_dir_all(out).map_err(|e| Error::file(out, format!("cannot create the output folder: {e}")))?;
    let tmp_frames = out.join(".frames.tmp");
    let _ = std::fs::remove_dir_all(&tmp_frames);
    std::fs::create_dir_all(&tmp_frames)
        .map_err(|e| Error::file(out, format!("cannot write into the output folder: {e}")))?;
    let result = render_all(&motion, &cams, background, texs, actor, params, &tmp_frames, &mut rng, progress);
    let frames = match result {
        Ok(f) => f,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp_frames);
            return Err(e);
        }
    };
    let truth = Truth {
        fps: motion.fps,
        width: params.width,
        height: params.height,
        camera: cams[0],
        joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        shape: motion.shape.clone(),
        motion: motion_file.display().to_string(),
        background: bg_path.display().to_string(),
        seed: params.seed,
        frames,
    };
    // The truth is checked and written beside its final name before the
    // frames replace the old ones, so that a failure leaves the old sequence.
    let truth_path = out.join("truth.json");
    let staged = out.join(".truth.json.staged");
    let written = truth.validate(&truth_path).and_then(|_| crate::formats::truth::write(&staged, &truth));
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&tmp_frames);
        return Err(e);
    }
    let final_frames = out.join("frames");
    let _ = std::fs::remove_dir_all(&final_frames);
    std::fs::rename(&tmp_frames, &final_frames).map_err(|e| Error::file(&final_frames, e.to_string()))?;
    std::fs::rename(&staged, &truth_path).map_err(|e| Error::file(&truth_path, e.to_string()))?;
    Ok(truth)
}

#[allow(clippy::too_many_arguments)]
fn render_all(
    motion: &Motion,
    cams: &[PinholeCamera],
    background: &GrayImage,
    texs: &[GrayImage],
    actor: &render::Actor,
    params: &SynthParams,
    dir: &Path,
    rng: &mut rand::rngs::StdRng,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<TruthFrame>> {
    let n = motion.frames.len();
    let mut truth = Vec::with_capacity(n);
    for (k, subs) in motion.frames.iter().enumerate() {
        let scene = render::Scene { camera: cams[k], background, textures: texs, actor };
        let mut img = vec![0.0f32; (params.width * params.height) as usize];
        let wgt = 1.0 / subs.len() as f32;
        for p in subs {
            let sk = body::forward_kinematics(&motion.shape, p);
            let parts = render::body_parts(&sk, &motion.shape, actor);
            render::render_into(&scene, &parts, &mut img, wgt);
        }
        // The truth is the frame's own time: the middle sub-frame.
        let pose = subs[subs.len() / 2];
        let sk = body::forward_kinematics(&motion.shape, &pose);
        let parts = render::body_parts(&sk, &motion.shape, actor);
        let vis = render::visibility(&cams[k], &parts, &sk.joints);
        let mut bytes = Vec::with_capacity(img.len());
        for v in &img {
            let g = v * 255.0 + params.noise * crate::random::normal(rng);
            bytes.push(g.round().clamp(0.0, 255.0) as u8);
        }
        let frame = image::GrayImage::from_raw(params.width, params.height, bytes).expect("sizes agree");
        let path = dir.join(format!("{k:06}.png"));
        frame.save(&path).map_err(|e| Error::file(&path, format!("cannot write the frame: {e}")))?;
        let mut j2d = [[0.0f32; 2]; NUM_JOINTS];
        for (j, p) in sk.joints.iter().enumerate() {
            let q = cams[k]
                .project(*p)
                .ok_or_else(|| Error::Invalid(format!("frame {k}: the {} is behind the camera", JOINT_NAMES[j])))?;
            j2d[j] = [q.x, q.y];
        }
        truth.push(TruthFrame {
            index: k,
            joints3d_mm: sk.joints.iter().map(|j| (*j * 1000.0).to_array()).collect(),
            joints2d_px: j2d.to_vec(),
            visible: vis.to_vec(),
            pose: pose.to_vec(),
            camera: cams[k],
        });
        progress(k + 1, n);
    }
    Ok(truth)
}
