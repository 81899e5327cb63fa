//! The learned model: log-ratio tables per cue, the cue set, and the model file (read, validated, written).

use crate::cues::{BankNeeds, CueParams};
use crate::error::{read_text, write_atomic, Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the model file format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// A learned log-ratio `ln p_on(f) − ln p_off(f)` at the centres of equal bins on `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub lo: f32,
    pub hi: f32,
    pub log_ratio: Vec<f32>,
}

impl Table {
    /// Linear interpolation between bin centres, constant beyond the outer ones.
    pub fn lookup(&self, f: f32) -> f32 {
        let n = self.log_ratio.len();
        let x = ((f - self.lo) / (self.hi - self.lo) * n as f32 - 0.5).clamp(0.0, (n - 1) as f32);
        // x ≥ 0 here, so the cast is its floor (without a call to floorf).
        let i0 = (x as usize).min(n.saturating_sub(2));
        let t = x - i0 as f32;
        let a = self.log_ratio[i0];
        let b = self.log_ratio[(i0 + 1).min(n - 1)];
        a + t * (b - a)
    }

    /// The table's one value where every bin has it (a cue that tells
    /// nothing at this scale, as where training saw no limb this fine):
    /// [`Self::lookup`] of any finite response is then that value, to the
    /// bit, and the response need not be read.
    pub fn constant(&self) -> Option<f32> {
        let first = *self.log_ratio.first()?;
        (first.is_finite() && self.log_ratio.iter().all(|v| v.to_bits() == first.to_bits())).then_some(first)
    }
}

/// Which cues take part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CueSet {
    pub edge: bool,
    pub ridge: bool,
    pub motion: bool,
    /// The frame's 2D keypoints, where it has them (neutral where it does not).
    pub keypoints: bool,
}

impl CueSet {
    /// Every cue, the keypoints too.
    pub const ALL: CueSet = CueSet { edge: true, ridge: true, motion: true, keypoints: true };
    /// The image cues: edges, ridges, motion.
    pub const IMAGE: CueSet = CueSet { edge: true, ridge: true, motion: true, keypoints: false };
    pub const EDGE: CueSet = CueSet { edge: true, ridge: false, motion: false, keypoints: false };
    pub const RIDGE: CueSet = CueSet { edge: false, ridge: true, motion: false, keypoints: false };
    pub const MOTION: CueSet = CueSet { edge: false, ridge: false, motion: true, keypoints: false };
    pub const KEYPOINTS: CueSet = CueSet { edge: false, ridge: false, motion: false, keypoints: true };

    /// The cues weighed on a frame: these, less the image's where the
    /// frame leaves it to its keypoints ([`FrameObs::image_cues`](super::FrameObs::image_cues)).
    pub fn on(self, frame: &super::FrameObs) -> CueSet {
        let img = frame.image_cues;
        CueSet { edge: self.edge && img, ridge: self.ridge && img, motion: self.motion && img, ..self }
    }

    /// Whether any image cue (edge, ridge, motion) takes part.
    pub fn any_image(self) -> bool {
        self.edge || self.ridge || self.motion
    }

    /// The cues of either.
    pub fn union(self, other: CueSet) -> CueSet {
        CueSet {
            edge: self.edge || other.edge,
            ridge: self.ridge || other.ridge,
            motion: self.motion || other.motion,
            keypoints: self.keypoints || other.keypoints,
        }
    }

    /// Parses `edge,ridge,motion,keypoints` (any subset) or `all`.
    pub fn parse(s: &str) -> Result<CueSet> {
        if s == "all" {
            return Ok(CueSet::ALL);
        }
        let mut c = CueSet { edge: false, ridge: false, motion: false, keypoints: false };
        for part in s.split(',') {
            match part.trim() {
                "edge" | "edges" => c.edge = true,
                "ridge" | "ridges" => c.ridge = true,
                "motion" => c.motion = true,
                "keypoints" => c.keypoints = true,
                other => {
                    return Err(Error::Invalid(format!("unknown cue '{other}' (edge, ridge, motion, keypoints, all)")))
                }
            }
        }
        Ok(c)
    }
}

/// A trained likelihood model (`assets/models/likelihood.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LikelihoodModel {
    pub format_version: u32,
    /// The filter bank the tables were learned under (contrast normalisation fitted).
    pub cues: CueParams,
    /// Spacing of sample points along lines, pixels.
    pub spacing_px: f32,
    /// At most this many points a line; longer lines space them wider.
    pub max_points: u32,
    /// q of a point the model says is seen, and of one it says is hidden.
    pub q_visible: f32,
    pub q_occluded: f32,
    /// Scale indices the edge cue reads (one term per scale).
    pub edge_scales: Vec<u32>,
    /// Scale index of the smoothed frames the motion cue compares.
    pub motion_scale: u32,
    /// Edge log-ratio of |steered edge response|, one table per scale of `cues.scales`.
    pub edge: Vec<Table>,
    /// Ridge log-ratio of the steered ridge response, one table per scale.
    pub ridge: Vec<Table>,
    /// Motion log-ratio of the brightness difference I_t(x_t) − I_{t−1}(x_{t−1}).
    pub motion: Table,
    /// How it was trained, for the record.
    pub notes: serde_json::Value,
    /// The keypoint term (absent from older files: the defaults).
    #[serde(default)]
    pub keypoints: KeypointTerm,
}

/// The keypoint term: each detected joint `j` with confidence `c_j`
/// compared with the particle's projected joint through a 2D Student-t
/// error of scale `sigma_px` and `nu` degrees of freedom (heavy-tailed: a
/// detector is sometimes wildly wrong),
/// `weight · Σ_j c_j · −(ν + 2)/2 · ln(1 + d_j² / (ν σ²))`, and the same of
/// the nose, toes and heels where the frame has them (where
/// [`crate::body::face_feet_points`] puts them), each `c` scaled by
/// `face_feet_weight`; a missing keypoint (c = 0) adds nothing, a point
/// behind the camera counts as [`KEYPOINT_FAR_PX`] away.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeypointTerm {
    pub sigma_px: f32,
    pub nu: f32,
    pub weight: f32,
    /// The nose's, toes' and heels' weight against a joint's (absent from
    /// older files: the fit's, [`crate::lift::FACE_FEET_WEIGHT`]).
    #[serde(default = "face_feet_weight")]
    pub face_feet_weight: f32,
}

fn face_feet_weight() -> f32 {
    crate::lift::FACE_FEET_WEIGHT
}

impl Default for KeypointTerm {
    fn default() -> Self {
        KeypointTerm {
            sigma_px: KEYPOINT_SIGMA_PX,
            nu: KEYPOINT_NU,
            weight: KEYPOINT_WEIGHT,
            face_feet_weight: face_feet_weight(),
        }
    }
}

/// The keypoint error's scale at the frames' resolution, pixels: OpenPose
/// against the triangulation on the bundled camera 1, median 13.6 px at full
/// resolution, about 6 px at half (README, "Real footage").
pub const KEYPOINT_SIGMA_PX: f32 = 6.0;
/// Its degrees of freedom.
pub const KEYPOINT_NU: f32 = 3.0;
/// Its weight against the image cues: the best of 1, 3, 10, 30 on the
/// bundled camera 1 (`assets/keypoint-figures.sh`; README, "Real footage").
pub const KEYPOINT_WEIGHT: f32 = 30.0;
/// How far a joint behind the camera counts as from its keypoint, pixels.
pub const KEYPOINT_FAR_PX: f32 = 10_000.0;

impl LikelihoodModel {
    /// The channels of a frame's filter bank that `cues` read through this
    /// model: the edges at its edge scales, the smoothed frame at its
    /// motion scale, the ridges at every scale a limb's width may choose
    /// but those whose table is [`Table::constant`] (the bundled model's
    /// at σ = 1 and 2: its training saw no limb that thin). The keypoints read none.
    pub fn bank_needs(&self, cues: CueSet) -> BankNeeds {
        let mask =
            |on: bool, scales: &mut dyn Iterator<Item = u32>| if on { scales.fold(0u64, |m, s| m | 1 << s) } else { 0 };
        let informative = (0..self.cues.scales.len() as u32)
            .filter(|&s| self.ridge.get(s as usize).is_none_or(|t| t.constant().is_none()));
        BankNeeds {
            edge: mask(cues.edge, &mut self.edge_scales.iter().copied()),
            ridge: mask(cues.ridge, &mut informative.into_iter()),
            smooth: mask(cues.motion, &mut std::iter::once(self.motion_scale)),
        }
    }

    /// Reads a model, checking its version.
    pub fn read(path: &Path) -> Result<LikelihoodModel> {
        let text = read_text(path)?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::file(path, format!("not a likelihood model (JSON): {e}")))?;
        match v.get("format_version").and_then(|x| x.as_u64()) {
            Some(n) if n == FORMAT_VERSION as u64 => {}
            Some(n) => {
                return Err(Error::file(
                    path,
                    format!("likelihood model format_version {n}, this build reads {FORMAT_VERSION}"),
                ))
            }
            None => return Err(Error::file(path, "not a likelihood model: no format_version")),
        }
        let m: LikelihoodModel =
            serde_json::from_value(v).map_err(|e| Error::file(path, format!("malformed likelihood model: {e}")))?;
        m.check().map_err(|e| Error::file(path, e))?;
        Ok(m)
    }

    fn check(&self) -> std::result::Result<(), String> {
        let n = self.cues.scales.len();
        if n == 0 || self.edge.len() != n || self.ridge.len() != n {
            return Err(format!("tables for {} / {} scales, the bank has {n}", self.edge.len(), self.ridge.len()));
        }
        if self.edge_scales.iter().any(|&s| s as usize >= n) || self.motion_scale as usize >= n {
            return Err("a scale index is out of range".into());
        }
        let tables = self.edge.iter().chain(self.ridge.iter()).chain(std::iter::once(&self.motion));
        for t in tables {
            if t.log_ratio.len() < 2 || !(t.hi > t.lo) || t.log_ratio.iter().any(|v| !v.is_finite()) {
                return Err("a table is empty, inverted or not finite".into());
            }
        }
        if !(self.spacing_px > 0.0 && self.spacing_px <= 1000.0) || self.max_points == 0 || self.max_points > 100_000 {
            return Err("spacing_px must be 0 to 1000 pixels and max_points 1 to 100 000".into());
        }
        let k = &self.keypoints;
        if !(k.sigma_px >= 0.1
            && k.sigma_px <= 1000.0
            && k.nu >= 0.1
            && k.nu <= 1000.0
            && k.weight >= 0.0
            && k.weight <= 1000.0)
        {
            return Err("keypoints: sigma_px 0.1 to 1000, nu 0.1 to 1000, weight 0 to 1000".into());
        }
        self.cues.validate()
    }

    /// Writes the model as JSON (atomically).
    pub fn write(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self).map_err(|e| Error::Invalid(e.to_string()))?;
        write_atomic(path, s.as_bytes())
    }

    /// The bundled model.
    pub fn bundled() -> Result<LikelihoodModel> {
        LikelihoodModel::read(&crate::assets::likelihood_model())
    }
}
