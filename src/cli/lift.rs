//! `sillywalk lift`: 2D joints to a 3D skeleton (Lao, Han & de With).

use super::inputs::{CameraArgs, KeypointArgs};
use super::{check_count, check_range, Printer, Summary};
use sillywalk::body::BodyShape;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The keypoints of every frame (as `track --keypoints`; `--joints2d` is another name)
    #[command(flatten)]
    keypoints: KeypointArgs,
    /// A calibration: the keypoints are undistorted through it
    #[command(flatten)]
    camera_args: CameraArgs,
    /// A truth.json whose cameras (one per frame) the keypoints were seen by (a rendered sequence's), instead of --calib
    #[arg(long, conflicts_with_all = ["calib", "fov_deg"])]
    camera: Option<PathBuf>,
    /// poses.json to write
    #[arg(long)]
    out: PathBuf,
    /// Also write the poses as BVH
    #[arg(long)]
    bvh: Option<PathBuf>,
    /// Key frames every K frames, eq. 5 between them
    #[arg(long, default_value_t = 1)]
    keyframe_step: usize,
    /// Stature of the generic body whose segment lengths are used, metres
    #[arg(long, default_value_t = 1.75)]
    stature: f32,
    /// Frame rate written to poses.json and the BVH
    #[arg(long, default_value_t = 30.0)]
    fps: f32,
    /// Trajectory smoothing half-width in frames (0: none)
    #[arg(long, default_value_t = 0)]
    smooth: usize,
    /// With a camera (`fit`): the body parts' configurations the fit weighs its hypotheses by (default: assets/models/pose_parts.json)
    #[arg(long, conflicts_with = "no_pose_parts")]
    pose_parts: Option<PathBuf>,
    /// With a camera (`fit`): weigh the hypotheses by their keypoints and motion alone
    #[arg(long)]
    no_pose_parts: bool,
    /// With a camera (`fit`): no ground under the feet (else, where the camera's place in the world shows one, the lower ankle stands on the ground the sequence's feet give)
    #[arg(long)]
    no_ground: bool,
    /// With --method fit: a landmark file of MediaPipe's layout (`sillywalk detect`'s, MediaPipe's own) whose 3D world landmarks each limb's depth signs are weighed by (default: the keypoint file's own, where it has them)
    #[arg(long, conflicts_with = "no_depth_hints")]
    depth_hints: Option<std::path::PathBuf>,
    /// With --method fit: no depth hints
    #[arg(long)]
    no_depth_hints: bool,
    /// How surely the depth hints are taken: the nats between a segment's two depth signs where it and its hint lie wholly in depth
    #[arg(long, default_value_t = sillywalk::lift::DEPTH_HINT_NATS)]
    depth_hint_nats: f32,
    /// Pose distribution to choose depth signs by (default: assets/models/pose_prior.json)
    #[arg(long)]
    pose_prior: Option<PathBuf>,
    /// How: `lao` (scaled orthographic, Lao et al.), `rays` (lao's signs and scale, then each joint on its pixel's ray; needs --calib), `fit` (the sequence fitted in the camera; needs --calib). Default: fit with --calib, else lao
    #[arg(long)]
    method: Option<Method>,
    /// The generic body of --stature instead of the subject's own (which `fit` measures from the keypoints and the ground, where the calibration places the camera in the world or, without extrinsics, the keypoints place it)
    #[arg(long)]
    generic_body: bool,
    /// With --method fit: the body of a truth file (its actor's lengths and widths) instead of one measured or the generic one — a yardstick of what the lengths cost, which no user has
    #[arg(long, conflicts_with = "generic_body")]
    body_of: Option<PathBuf>,
    /// With --body-of: what of the truth's body is taken (`lengths`: all of it; `proportions`: its proportions at the stature the keypoints measure; `stature`: the measured proportions at its stature)
    #[arg(long, requires = "body_of", default_value = "lengths")]
    body_of_part: BodyPart,
    /// Rounds of adapting the pose prior to the sequence's own clear frames (0: the learned prior as it is)
    #[arg(long, default_value_t = 5)]
    adapt_rounds: usize,
    /// With --method fit: the smoothing's pull of each joint towards its neighbours along the camera's ray (its depth), pixels per metre at a focal length of 1000 px
    #[arg(long, default_value_t = sillywalk::lift::FitOptions::default().smooth_px_per_m)]
    smooth_depth_px_per_m: f32,
    /// With --method fit: the same pull across the ray, where the keypoints see the motion
    #[arg(long, default_value_t = sillywalk::lift::FitOptions::default().smooth_across_px_per_m)]
    smooth_across_px_per_m: f32,
    /// With --method fit: the weight of the nose, big toes and heels (where the keypoint file has them) against a joint's, on each residual (0: not fitted)
    #[arg(long, default_value_t = sillywalk::lift::FitOptions::default().face_feet_weight)]
    face_feet_weight: f32,
}

/// What of a truth's body `lift --body-of` takes.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BodyPart {
    Lengths,
    Proportions,
    Stature,
}

/// How `lift` lifts.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    Lao,
    Rays,
    Fit,
}

pub fn run(a: &Args, p: &Printer) -> anyhow::Result<Summary> {
    check_range("stature", a.stature, 0.5..=3.0)?;
    check_range("fps", a.fps, 1.0..=1000.0)?;
    check_count("keyframe-step", a.keyframe_step, 1..=10_000)?;
    check_count("smooth", a.smooth, 0..=sillywalk::lift::MAX_SMOOTH)?;
    check_count("adapt-rounds", a.adapt_rounds, 0..=100)?;
    check_range("smooth-depth-px-per-m", a.smooth_depth_px_per_m, 0.0..=1e5)?;
    check_range("smooth-across-px-per-m", a.smooth_across_px_per_m, 0.0..=1e5)?;
    check_range("face-feet-weight", a.face_feet_weight, 0.0..=10.0)?;
    let calib = a.camera_args.calibration()?;
    let kp = a
        .keypoints
        .read(calib.as_ref(), 1.0, calib.as_ref().map(|c| ((c.width, c.height), "the calibration's image")), p)?
        .ok_or_else(|| anyhow::anyhow!("give --keypoints PATH"))?;
    let frames = &kp.frames;
    let pp_path = a.pose_prior.clone().unwrap_or_else(sillywalk::assets::pose_prior);
    let pose_prior = sillywalk::prior::PosePrior::read(&pp_path)?;
    let opts = sillywalk::lift::LiftOptions {
        shape: BodyShape::from_stature(a.stature),
        keyframe_step: a.keyframe_step,
        smooth: a.smooth,
        pose_prior: Some(pose_prior),
        adapt_rounds: a.adapt_rounds,
        ..Default::default()
    };
    // The cameras: the calibration's, or a truth's (one per keypoint frame, matched by index).
    let mut cams: Option<Vec<sillywalk::camera::PinholeCamera>> = match (&calib, &a.camera) {
        (Some(c), _) => Some(vec![c.camera(c.width, c.height, 1.0)]),
        (None, Some(t)) => {
            let truth = sillywalk::formats::truth::read(t)?;
            let cams = (0..frames.len())
                .map(|k| {
                    let i = k + kp.first_index;
                    truth.frames.iter().find(|f| f.index == i).map(|f| f.camera).ok_or_else(|| {
                        sillywalk::error::Error::file(t, format!("has no frame {i}, which the keypoints have"))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Some(cams)
        }
        (None, None) => None,
    };
    let method = a.method.unwrap_or(if cams.is_some() { Method::Fit } else { Method::Lao });
    if method != Method::Lao && cams.is_none() {
        anyhow::bail!("--method rays and fit need --calib or --camera (the camera the keypoints were seen by)");
    }
    // A truth's body, read before any lifting work so that a bad file stops it at once.
    let body_of = match &a.body_of {
        Some(_) if method != Method::Fit => anyhow::bail!("--body-of needs --method fit (a camera)"),
        Some(t) => Some(sillywalk::formats::truth::read(t)?.shape),
        None => None,
    };
    let mut opts = opts;
    let mut body = "generic";
    // A calibration without extrinsics leaves the camera's place in the
    // world unknown: the fit places it from the keypoints, for the ground
    // and the own body.
    let unplaced = calib.as_ref().is_some_and(|c| c.extrinsics.is_none());
    let mut camera = match (unplaced, calib.is_some() || a.camera.is_some()) {
        (true, _) => "unplaced",
        (false, true) => "given",
        (false, false) => "none",
    };
    // The fit's options but the ground: its body parts, depth hints and smoothing.
    let fit_opts = if method == Method::Fit {
        let parts = super::inputs::pose_parts_path(&a.pose_parts, a.no_pose_parts)
            .map(|f| sillywalk::prior::PoseParts::read(&f))
            .transpose()?;
        super::check_range("depth-hint-nats", a.depth_hint_nats, 0.0..=100.0)?;
        let hints = if a.no_depth_hints {
            None
        } else if let Some(f) = &a.depth_hints {
            Some(sillywalk::detect::file::read_depth_hints(f)?)
        } else {
            a.keypoints
                .keypoints
                .as_ref()
                .filter(|k| k.is_file())
                .and_then(|k| sillywalk::detect::file::read_world_joints(k).ok().flatten())
        };
        let depth_hints = hints.map(|h| {
            let indices: Vec<usize> = (0..frames.len()).map(|k| k + kp.first_index).collect();
            std::sync::Arc::new(sillywalk::lift::DepthHints::at(&h, &indices, frames, a.depth_hint_nats))
        });
        sillywalk::lift::FitOptions {
            pose_parts: parts.map(std::sync::Arc::new),
            depth_hints,
            smooth_px_per_m: a.smooth_depth_px_per_m,
            smooth_across_px_per_m: a.smooth_across_px_per_m,
            face_feet_weight: a.face_feet_weight,
            ..sillywalk::lift::FitOptions::at_fps(a.fps)
        }
    } else {
        sillywalk::lift::FitOptions::at_fps(a.fps)
    };
    let mut placement = None;
    if method == Method::Fit && unplaced && !(a.no_ground && a.generic_body) {
        let cam = cams.as_ref().ok_or_else(|| anyhow::anyhow!("--method fit needs a camera"))?[0];
        if let Some(pl) = sillywalk::lift::place_camera(frames, &kp.face_feet, &opts.shape, &cam, &fit_opts) {
            p.note(format!("lift: {}", pl.describe()));
            cams = Some(vec![pl.camera]);
            camera = "placed";
            placement = Some(pl);
        } else {
            p.note("lift: the camera's place in the world is unknown and the keypoints could not place it: no ground, the generic body");
        }
    }
    if method == Method::Fit && !a.generic_body {
        let cams = cams.as_ref().ok_or_else(|| anyhow::anyhow!("--method fit needs a camera"))?;
        if let Some(own) = sillywalk::lift::own_body(frames, cams, &opts.shape) {
            opts.shape = own;
            body = "own";
        } else {
            p.note("the subject's own body needs the camera's place in the world and the ankles seen in 5 frames: the generic body is used");
        }
    }
    if let Some(truth) = body_of {
        (opts.shape, body) = match a.body_of_part {
            BodyPart::Lengths => (truth, "truth"),
            BodyPart::Proportions => (truth.scaled(opts.shape.stature() / truth.stature()), "truth_proportions"),
            BodyPart::Stature => (opts.shape.scaled(truth.stature() / opts.shape.stature()), "truth_stature"),
        };
    }
    if method == Method::Fit {
        let cams = cams.as_ref().ok_or_else(|| anyhow::anyhow!("--method fit needs a camera"))?;
        let cam = |k: usize| cams[k.min(cams.len() - 1)];
        let fit = sillywalk::lift::fit_sequence(
            frames,
            &kp.face_feet,
            &opts.shape,
            cams,
            &sillywalk::lift::FitOptions {
                ground: sillywalk::lift::Ground::where_seen(!a.no_ground, frames, cams, opts.shape.stature()),
                ..fit_opts
            },
        );
        let file = sillywalk::formats::PosesFile {
            fps: a.fps,
            joint_names: sillywalk::body::JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            backend: "lift".into(),
            particles: 0,
            shape: Some(opts.shape.clone()),
            frames: fit
                .poses
                .iter()
                .enumerate()
                .map(|(k, pose)| {
                    sillywalk::formats::PoseFrame::of_pose(k + kp.first_index, &opts.shape, pose, |j| {
                        cam(k).project(j).map(|p| [p.x, p.y])
                    })
                })
                .collect(),
        };
        file.validate(&a.out)?;
        write_outputs(a, &file, &opts.shape, &fit.poses)?;
        return Ok(Summary::new("lift")
            .val("frames", fit.poses.len())
            .val("method", "fit")
            .val("camera", camera)
            .val("camera_height_m", placement.map_or("none".to_string(), |c| format!("{:.2}", c.height_m)))
            .val("camera_tilt_deg", placement.map_or("none".to_string(), |c| format!("{:.1}", c.tilt_deg)))
            .val("body", body)
            .val("stature_m", format!("{:.2}", opts.shape.stature()))
            .val("ground_m", sillywalk::lift::Ground::describe(fit.ground))
            .val(
                "sign_flips",
                sillywalk::filter::sequence::sign_flips(
                    &fit.joints.iter().enumerate().map(|(k, j)| j.map(|p| cam(k).to_camera(p))).collect::<Vec<_>>(),
                ),
            )
            .path("out", &a.out));
    }
    let mut lifted = sillywalk::lift::lift(frames, &opts);
    if method == Method::Rays {
        let cam = cams.as_ref().map(|c| c[0]).ok_or_else(|| anyhow::anyhow!("--method rays needs a camera"))?;
        lifted = sillywalk::lift::in_camera(&lifted, frames, &sillywalk::lift::segment_lengths(&opts.shape), &cam);
    }
    let mut file = lifted.to_poses_file(frames, &opts.shape, a.fps);
    for f in &mut file.frames {
        f.index += kp.first_index;
    }
    write_outputs(a, &file, &opts.shape, &lifted.poses)?;
    Ok(Summary::new("lift")
        .val("frames", lifted.joints.len())
        .val("method", if method == Method::Rays { "rays" } else { "lao" })
        .val("ambiguous_signs", lifted.ambiguous.iter().filter(|a| **a).count())
        .val("clamped_segments", lifted.clamped)
        .val("prior_adapt_rounds", lifted.adapt_rounds)
        .path("out", &a.out))
}

/// Writes poses.json and, where asked, the BVH: everything made and
/// checked before anything is written, so that a failure leaves neither file.
fn write_outputs(
    a: &Args,
    file: &sillywalk::formats::PosesFile,
    shape: &BodyShape,
    poses: &[sillywalk::body::Pose],
) -> anyhow::Result<()> {
    let json = file.to_json(&a.out)?;
    let bvh = match &a.bvh {
        Some(b) => Some((b, sillywalk::mocap::bvh::to_string(b, shape, poses, a.fps)?)),
        None => None,
    };
    sillywalk::error::write_all_atomic(
        &std::iter::once((a.out.as_path(), json.as_bytes()))
            .chain(bvh.iter().map(|(p, t)| (p.as_path(), t.as_bytes())))
            .collect::<Vec<_>>(),
    )?;
    Ok(())
}
