//! Where the bundled data lives: `SILLYWALK_ASSETS`, or the crate's `assets/`.

use std::path::{Path, PathBuf};

/// The assets folder.
pub fn assets_dir() -> PathBuf {
    std::env::var_os("SILLYWALK_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"))
}

/// A bundled motion file, by its path under `assets/mocap/`.
pub fn mocap(rel: &str) -> PathBuf {
    assets_dir().join("mocap").join(rel)
}

/// The bundled motion priors (`assets/models/motion_priors.json`).
pub fn motion_priors() -> PathBuf {
    assets_dir().join("models/motion_priors.json")
}

/// The capture the bundled motion priors are learned from (README,
/// "Motion priors"): every clip, then the walking model's among them — the
/// five DeepMimic walker clips, and with them the CMU jumps for the smooth
/// and textural priors. The DeepMimic walk, which the demo tracks, is not
/// among them.
pub fn prior_capture() -> (Vec<PathBuf>, Vec<PathBuf>) {
    let walker: Vec<PathBuf> = ["0walk_forward", "turn_left0", "turn_left1", "turn_right0", "turn_right1"]
        .iter()
        .map(|c| mocap(&format!("deepmimic/walker/{c}.txt")))
        .collect();
    let mut all = walker.clone();
    all.push(mocap("cmu/01_01.amc"));
    (all, walker)
}

/// The bundled pose distribution of the lifting (`assets/models/pose_prior.json`).
pub fn pose_prior() -> PathBuf {
    assets_dir().join("models/pose_prior.json")
}

/// The bundled body parts' configurations the fit weighs hypotheses by (`assets/models/pose_parts.json`).
pub fn pose_parts() -> PathBuf {
    assets_dir().join("models/pose_parts.json")
}

/// The bundled likelihood model (`assets/models/likelihood.json`).
pub fn likelihood_model() -> PathBuf {
    assets_dir().join("models/likelihood.json")
}

/// The bundled photographs (`assets/images/`).
pub fn images_dir() -> PathBuf {
    assets_dir().join("images")
}

/// The bundled real footage (`assets/real/pose2sim/`: the Pose2Sim demo's cameras 1 and 2).
pub fn pose2sim(rel: &str) -> PathBuf {
    assets_dir().join("real/pose2sim").join(rel)
}

/// The bundled BlazePose models (`assets/models/pose_detection.tflite`, `pose_landmark_full.tflite`).
pub fn blazepose_models() -> (PathBuf, PathBuf) {
    let m = assets_dir().join("models");
    (m.join("pose_detection.tflite"), m.join("pose_landmark_full.tflite"))
}
