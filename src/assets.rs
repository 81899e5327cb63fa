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
