//! CPU mirror of `shaders/likelihood.wgsl`: the same bytes in (`LkParams`,
//! `GpuBody`, the flattened tables, the two banks' texture layers, poses
//! then previous poses), the same numbers out (each particle's total and its
//! per-limb sums), through the one CPU reference, [`crate::likelihood::evaluate`].

use crate::body::{Pose, NUM_LIMBS, POSE_DIM};
use crate::camera::PinholeCamera;
use crate::cues::{BankNeeds, CueParams, FrameCues, NUM_CHANNELS};
use crate::formats::keypoints::FaceFeet;
use crate::formats::Frame2d;
use crate::gpu::forward_kinematics::GpuBody;
use crate::gpu::likelihood::{CueLayer, LkParams, FLAG_EDGE, FLAG_HAS_PREV, FLAG_KEYPOINTS, FLAG_MOTION, FLAG_RIDGE};
use crate::likelihood::{evaluate, CueSet, FrameObs, KeypointTerm, LikelihoodModel, Table, FORMAT_VERSION};
use rayon::prelude::*;

fn camera(k: [f32; 4], r: [[f32; 4]; 3], c: [f32; 4], w: u32, h: u32) -> PinholeCamera {
    PinholeCamera {
        fx: k[0],
        fy: k[1],
        cx: k[2],
        cy: k[3],
        rotation: [[r[0][0], r[0][1], r[0][2]], [r[1][0], r[1][1], r[1][2]], [r[2][0], r[2][1], r[2][2]]],
        center: [c[0], c[1], c[2]],
        width: w,
        height: h,
    }
}

/// The log-likelihoods the kernel computes: (totals, per-limb sums).
pub fn likelihood(
    p: &LkParams,
    body: &GpuBody,
    tables: &[f32],
    cues_now: &[CueLayer],
    cues_prev: &[CueLayer],
    poses: &[f32],
) -> (Vec<f32>, Vec<f32>) {
    let n_scales = p.n_scales as usize;
    let scales: Vec<f32> = (0..n_scales).map(|k| p.scales[k / 4][k % 4]).collect();
    let table = |slot: usize| {
        let (n, off) = (p.table_at[slot][0] as usize, p.table_at[slot][1] as usize);
        Table { lo: p.table_range[slot][0], hi: p.table_range[slot][1], log_ratio: tables[off..off + n].to_vec() }
    };
    let model = LikelihoodModel {
        format_version: FORMAT_VERSION,
        cues: CueParams { scales: scales.clone(), ..Default::default() },
        spacing_px: p.spacing,
        max_points: p.max_points,
        q_visible: p.q_visible,
        q_occluded: p.q_occluded,
        edge_scales: p.edge_scales[..p.n_edge_scales as usize].to_vec(),
        motion_scale: p.motion_scale,
        edge: (0..n_scales).map(table).collect(),
        ridge: (0..n_scales).map(|k| table(8 + k)).collect(),
        motion: table(16),
        notes: serde_json::Value::Null,
        keypoints: KeypointTerm {
            sigma_px: p.kp_term[0],
            nu: p.kp_term[1],
            weight: p.kp_term[2],
            face_feet_weight: p.kp_term[3],
        },
    };
    let keypoints = Frame2d {
        joints: std::array::from_fn(|j| glam::Vec2::new(p.kp[j][0], p.kp[j][1])),
        confidence: std::array::from_fn(|j| p.kp[j][2]),
    };
    // The bank the layers came from, rebuilt in the bank's own layout.
    let frame = |layers: &[CueLayer]| {
        let mut masks = [0u64; 3];
        for l in layers {
            masks[l.group as usize] |= 1 << l.scale;
        }
        let needs = BankNeeds { edge: masks[0], ridge: masks[1], smooth: masks[2] };
        let mut f = FrameCues::zeroed(p.width, p.height, &scales, needs);
        for l in layers {
            let tf = l.group.texel_floats();
            for (k, &c) in l.group.channels().iter().enumerate() {
                let ix = f.index[l.scale * NUM_CHANNELS + c as usize];
                let (o, s) = (ix.offset as usize, ix.stride as usize);
                for (px, texel) in l.texels.chunks_exact(tf).enumerate() {
                    f.data[o + px * s] = texel[k];
                }
            }
        }
        f
    };
    let now = frame(cues_now);
    let prev = if p.flags & FLAG_HAS_PREV != 0 { Some(frame(cues_prev)) } else { None };
    let face_feet = FaceFeet {
        points: std::array::from_fn(|i| glam::Vec2::new(p.ff[i][0], p.ff[i][1])),
        confidence: std::array::from_fn(|i| p.ff[i][2]),
    };
    let obs = FrameObs {
        cues: &now,
        keypoints: (p.flags & FLAG_KEYPOINTS != 0).then_some(&keypoints),
        face_feet: (p.flags & FLAG_KEYPOINTS != 0).then_some(&face_feet),
        prev: prev.as_ref(),
        camera: camera(p.cam_k, p.cam_r, p.cam_c, p.width, p.height),
        prev_camera: camera(p.prev_k, p.prev_r, p.prev_c, p.width, p.height),
        image_cues: true,
    };
    let cues = CueSet {
        edge: p.flags & FLAG_EDGE != 0,
        ridge: p.flags & FLAG_RIDGE != 0,
        motion: p.flags & FLAG_MOTION != 0,
        keypoints: p.flags & FLAG_KEYPOINTS != 0,
    };
    let shape = body.to_shape();
    let n = p.count as usize;
    let per: Vec<[f32; NUM_LIMBS]> = (0..n)
        .into_par_iter()
        .map(|i| {
            let pose: Pose = poses[i * POSE_DIM..(i + 1) * POSE_DIM].try_into().expect("POSE_DIM values");
            let before: Pose = poses[(n + i) * POSE_DIM..(n + i + 1) * POSE_DIM].try_into().expect("POSE_DIM values");
            let b = evaluate(&model, &obs, &shape, &pose, &before, cues);
            std::array::from_fn(|l| b.limb(l))
        })
        .collect();
    let totals = per.iter().map(|l| l.iter().sum()).collect();
    (totals, per.into_iter().flatten().collect())
}
