//! The lifting experiment behind the README's table: real capture,
//! projected (scaled orthographic or perspective, with pixel noise), lifted
//! back, and compared with the truth in the camera's axes.

use crate::body::{self, BodyShape, NUM_JOINTS};
use crate::camera::PinholeCamera;
use crate::error::Result;
use crate::lift::{self, Frame2d, LiftOptions, ScaleRule};
use crate::math::{procrustes_mpjpe, root_aligned_mpjpe};
use crate::mocap::{retarget, Clip};
use glam::{Mat3, Vec2, Vec3};
use rand::SeedableRng;

/// How the capture is seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// Lao et al. eq. 1 exactly: `s` pixels per metre, the view turned `yaw_deg` about the vertical.
    Orthographic { s: f32, yaw_deg: f32 },
    /// A pinhole camera `distance` m from the subject, at its pelvis height,
    /// turned `yaw_deg` around it, focal length chosen for a figure of `figure_px`.
    Perspective { distance: f32, yaw_deg: f32, figure_px: f32 },
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct LiftResult {
    pub frames: usize,
    pub rel_mpjpe_mm: f32,
    pub pa_mpjpe_mm: f32,
    /// Fraction of segments (with over 2 cm of depth between their ends) whose sign was right.
    pub sign_accuracy: f32,
    /// Per segment (index = child joint): frames whose sign was wrong, and frames counted.
    pub sign_wrong: [usize; NUM_JOINTS],
    pub sign_counted: [usize; NUM_JOINTS],
    pub ambiguous_frames: usize,
}

/// One row's setting.
#[derive(Debug, Clone)]
pub struct Setting {
    pub view: View,
    /// σ of the Gaussian pixel noise.
    pub noise_px: f32,
    /// The lengths to lift with (None: the subject's own, fitted).
    pub shape: Option<BodyShape>,
    /// Give the lifter the true depth signs.
    pub true_signs: bool,
    pub scale_rule: ScaleRule,
    /// Rounds of adapting the pose prior to the sequence (LiftOptions::adapt_rounds).
    pub adapt_rounds: usize,
}

/// Lifts a clip as `setting` says.
pub fn lift_setting(
    clip: &Clip,
    setting: &Setting,
    pose_prior: Option<&crate::prior::PosePrior>,
    seed: u64,
) -> Result<LiftResult> {
    let Setting { view, noise_px, ref shape, true_signs, scale_rule, adapt_rounds } = *setting;
    let rt = retarget::retarget(clip, None)?;
    // The truth: the subject's fitted skeleton moving as captured.
    let truth_world: Vec<[Vec3; NUM_JOINTS]> =
        rt.poses.iter().map(|p| body::forward_kinematics(&rt.shape, p).joints).collect();
    let mean: Vec3 = truth_world.iter().map(|j| j[0]).sum::<Vec3>() / truth_world.len() as f32;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut noise = || Vec2::new(crate::random::normal(&mut rng), crate::random::normal(&mut rng)) * noise_px;
    // Truth in camera axes (x right, y up, z toward the camera) and the 2D joints.
    let mut truth = Vec::new();
    let mut frames = Vec::new();
    for j in &truth_world {
        let (cam3, px): (Vec<Vec3>, Vec<Vec2>) = match view {
            View::Orthographic { s, yaw_deg } => {
                let r = Mat3::from_rotation_y(yaw_deg.to_radians());
                j.iter()
                    .map(|p| {
                        let q = r * (*p - mean);
                        (q, Vec2::new(s * q.x + 320.0, -s * q.y + 240.0))
                    })
                    .unzip()
            }
            View::Perspective { distance, yaw_deg, figure_px } => {
                let dir = Mat3::from_rotation_y(yaw_deg.to_radians()) * Vec3::Z;
                let cam = PinholeCamera::look_at(
                    mean + dir * distance,
                    mean,
                    figure_px * distance / rt.shape.stature(),
                    640,
                    480,
                );
                j.iter()
                    .map(|p| {
                        let c = cam.to_camera(*p);
                        (Vec3::new(c.x, -c.y, -c.z), cam.project(*p).unwrap_or(Vec2::ZERO))
                    })
                    .unzip()
            }
        };
        let mut f = Frame2d { joints: [Vec2::ZERO; NUM_JOINTS], confidence: [1.0; NUM_JOINTS] };
        for k in 0..NUM_JOINTS {
            f.joints[k] = px[k] + noise();
        }
        frames.push(f);
        truth.push(<[Vec3; NUM_JOINTS]>::try_from(cam3).expect("15 joints"));
    }
    let hint = if true_signs { Some(truth.iter().map(lift::true_signs).collect()) } else { None };
    let opts = LiftOptions {
        shape: shape.clone().unwrap_or_else(|| rt.shape.clone()),
        scale_rule,
        sign_hint: hint,
        pose_prior: pose_prior.cloned(),
        adapt_rounds,
        ..Default::default()
    };
    let lifted = lift::lift(&frames, &opts);
    let n = truth.len();
    let (mut rel, mut pa) = (0.0f64, 0.0f64);
    let (mut right, mut counted) = (0usize, 0usize);
    let (mut sign_wrong, mut sign_counted) = ([0usize; NUM_JOINTS], [0usize; NUM_JOINTS]);
    for k in 0..n {
        rel += root_aligned_mpjpe(&lifted.joints[k], &truth[k]) as f64;
        pa += procrustes_mpjpe(&lifted.joints[k], &truth[k]) as f64;
        let ts = lift::true_signs(&truth[k]);
        for q in 1..NUM_JOINTS {
            let p = body::JOINT_PARENT[q].unwrap();
            if (truth[k][q].z - truth[k][p].z).abs() > 0.02 {
                counted += 1;
                sign_counted[q] += 1;
                if lifted.signs[k][q] == ts[q] {
                    right += 1;
                } else {
                    sign_wrong[q] += 1;
                }
            }
        }
    }
    Ok(LiftResult {
        frames: n,
        rel_mpjpe_mm: (rel / n as f64 * 1000.0) as f32,
        pa_mpjpe_mm: (pa / n as f64 * 1000.0) as f32,
        sign_accuracy: right as f32 / counted.max(1) as f32,
        sign_wrong,
        sign_counted,
        ambiguous_frames: lifted.ambiguous.iter().filter(|a| **a).count(),
    })
}

/// The table's header rows (Markdown).
pub const TABLE_HEADER: [&str; 2] = [
    "| clip | camera | lengths | signs | noise px | rel. MPJPE mm | PA-MPJPE mm | signs right | ambiguous frames |",
    "| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: |",
];

/// The clips a clip's pose prior is learned from (all bundled ones but itself).
pub(crate) const PRIOR_CLIPS: [&str; 7] = [
    "deepmimic/walker/0walk_forward.txt",
    "deepmimic/walker/turn_left0.txt",
    "deepmimic/walker/turn_left1.txt",
    "deepmimic/walker/turn_right0.txt",
    "deepmimic/walker/turn_right1.txt",
    "deepmimic/humanoid3d_walk.txt",
    "cmu/01_01.amc",
];

/// The pixel noise levels of the perspective rows.
pub(crate) const NOISE_PX: [f32; 4] = [0.0, 1.0, 2.0, 4.0];

/// The lifting experiment's table and its worst cases.
#[derive(Debug, Clone, Default)]
pub struct LiftTable {
    /// Markdown rows, one per clip and setting.
    pub rows: Vec<String>,
    /// Markdown rows: per clip and adaptation, the segments whose automatic
    /// signs are wrong in over 10% of their frames.
    pub sign_notes: Vec<String>,
    pub worst_true_sign_mm: f32,
    pub worst_sign_accuracy: f32,
    pub worst_unadapted_accuracy: f32,
}

/// Runs every setting on every clip, each with a pose prior learned from
/// the other bundled clips (never the one lifted).
pub fn lift_table(files: &[std::path::PathBuf], seed: u64) -> Result<LiftTable> {
    let mut t = LiftTable { worst_sign_accuracy: 1.0, worst_unadapted_accuracy: 1.0, ..Default::default() };
    let bundled: Vec<std::path::PathBuf> = PRIOR_CLIPS.iter().map(|p| crate::assets::mocap(p)).collect();
    let rounds = LiftOptions::default().adapt_rounds;
    let ortho = View::Orthographic { s: 200.0, yaw_deg: 30.0 };
    let persp = View::Perspective { distance: 4.0, yaw_deg: 30.0, figure_px: 400.0 };
    let set = |view, noise_px, shape, true_signs, scale_rule, adapt_rounds| Setting {
        view,
        noise_px,
        shape,
        true_signs,
        scale_rule,
        adapt_rounds,
    };
    for f in files {
        let clip = crate::mocap::load(f, &Default::default())?;
        let name = f.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let others = bundled
            .iter()
            .filter(|b| b.file_name() != f.file_name())
            .map(|b| crate::mocap::load(b, &Default::default()))
            .collect::<Result<Vec<_>>>()?;
        let pp = crate::prior::PosePrior::learn(&others)?;
        let pp = Some(&pp);
        let mut row = |camera: &str, lengths: &str, signs: &str, noise: f32, r: &LiftResult| {
            t.rows.push(format!(
                "| {name} | {camera} | {lengths} | {signs} | {noise} | {:.1} | {:.1} | {:.3} | {} |",
                r.rel_mpjpe_mm, r.pa_mpjpe_mm, r.sign_accuracy, r.ambiguous_frames
            ));
        };
        let r = lift_setting(&clip, &set(ortho, 0.0, None, true, ScaleRule::Max, rounds), pp, seed)?;
        let worst_true = r.rel_mpjpe_mm;
        row("orthographic", "fitted", "true", 0.0, &r);
        let mut notes = Vec::new();
        let mut accuracies = Vec::new();
        for (signs, adapt) in [("auto", rounds), ("auto, prior as learned", 0)] {
            let r = lift_setting(&clip, &set(ortho, 0.0, None, false, ScaleRule::Max, adapt), pp, seed)?;
            accuracies.push((adapt, r.sign_accuracy));
            let worst: Vec<String> = (1..body::NUM_JOINTS)
                .filter(|&q| r.sign_counted[q] > 0 && r.sign_wrong[q] * 10 > r.sign_counted[q])
                .map(|q| format!("{}={}/{}", body::JOINT_NAMES[q], r.sign_wrong[q], r.sign_counted[q]))
                .collect();
            let worst = if worst.is_empty() { "none".to_string() } else { worst.join(" ") };
            notes.push(format!("| {name} | {adapt} | {:.3} | {worst} |", r.sign_accuracy));
            row("orthographic", "fitted", signs, 0.0, &r);
        }
        let r = lift_setting(&clip, &set(ortho, 0.0, None, true, ScaleRule::Median, rounds), pp, seed)?;
        row("orthographic, eq. 4 median scale", "fitted", "true", 0.0, &r);
        for noise in NOISE_PX {
            for (signs, adapt) in [("auto", rounds), ("auto, prior as learned", 0)] {
                let s = set(persp, noise, Some(BodyShape::default()), false, ScaleRule::Max, adapt);
                let r = lift_setting(&clip, &s, pp, seed)?;
                row("perspective 4 m", "generic 1.75 m", signs, noise, &r);
            }
        }
        t.worst_true_sign_mm = t.worst_true_sign_mm.max(worst_true);
        for (adapt, acc) in accuracies {
            if adapt > 0 {
                t.worst_sign_accuracy = t.worst_sign_accuracy.min(acc);
            } else {
                t.worst_unadapted_accuracy = t.worst_unadapted_accuracy.min(acc);
            }
        }
        t.sign_notes.extend(notes);
    }
    Ok(t)
}
