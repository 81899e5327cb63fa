//! Metrics over the HumanEva 15 joints: MPJPE, root-aligned and
//! Procrustes-aligned MPJPE, 2D pixel error, PCK.

use crate::body::{joint as J, NUM_JOINTS};
use glam::{DMat3, DVec3, Vec3};

/// Mean distance between corresponding joints.
pub fn mpjpe(a: &[Vec3; NUM_JOINTS], b: &[Vec3; NUM_JOINTS]) -> f32 {
    a.iter().zip(b).map(|(p, q)| p.distance(*q)).sum::<f32>() / NUM_JOINTS as f32
}

/// MPJPE after moving `a`'s pelvis onto `b`'s.
pub fn root_aligned_mpjpe(a: &[Vec3; NUM_JOINTS], b: &[Vec3; NUM_JOINTS]) -> f32 {
    let d = b[J::PELVIS] - a[J::PELVIS];
    a.iter().zip(b).map(|(p, q)| (*p + d).distance(*q)).sum::<f32>() / NUM_JOINTS as f32
}

/// Eigenvector of the largest eigenvalue of a symmetric 4×4 matrix (Jacobi rotations).
fn top_eigenvector(mut m: [[f64; 4]; 4]) -> [f64; 4] {
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..64 {
        let mut off = 0.0;
        for p in 0..4 {
            for q in p + 1..4 {
                off += m[p][q] * m[p][q];
            }
        }
        if off < 1e-24 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if m[p][q].abs() < 1e-30 {
                    continue;
                }
                let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let (mkp, mkq) = (m[k][p], m[k][q]);
                    m[k][p] = c * mkp - s * mkq;
                    m[k][q] = s * mkp + c * mkq;
                }
                for k in 0..4 {
                    let (mpk, mqk) = (m[p][k], m[q][k]);
                    m[p][k] = c * mpk - s * mqk;
                    m[q][k] = s * mpk + c * mqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let best = (0..4).max_by(|&a, &b| m[a][a].total_cmp(&m[b][b])).unwrap();
    [v[0][best], v[1][best], v[2][best], v[3][best]]
}

/// The similarity (scale, rotation, translation) that best maps `a` onto
/// `b` in least squares (Horn's quaternion method, 1987), applied to `a`.
pub fn procrustes_align(a: &[Vec3; NUM_JOINTS], b: &[Vec3; NUM_JOINTS]) -> [Vec3; NUM_JOINTS] {
    let ca: DVec3 = a.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / NUM_JOINTS as f64;
    let cb: DVec3 = b.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / NUM_JOINTS as f64;
    let mut s = [[0.0f64; 3]; 3];
    let (mut na, mut nb) = (0.0, 0.0);
    for (p, q) in a.iter().zip(b) {
        let (x, y) = (p.as_dvec3() - ca, q.as_dvec3() - cb);
        na += x.length_squared();
        nb += y.length_squared();
        let (xa, ya) = (x.to_array(), y.to_array());
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += xa[i] * ya[j];
            }
        }
    }
    let (sxx, sxy, sxz, syx, syy, syz, szx, szy, szz) =
        (s[0][0], s[0][1], s[0][2], s[1][0], s[1][1], s[1][2], s[2][0], s[2][1], s[2][2]);
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = top_eigenvector(n);
    let rot = DMat3::from_quat(glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize());
    // Scale: Σ y·R x / Σ |x|².
    let mut num = 0.0;
    for (p, qb) in a.iter().zip(b) {
        num += (qb.as_dvec3() - cb).dot(rot * (p.as_dvec3() - ca));
    }
    let scale = if na > 0.0 { num / na } else { 1.0 };
    let _ = nb;
    a.map(|p| (cb + rot * (p.as_dvec3() - ca) * scale).as_vec3())
}

/// MPJPE after the best similarity alignment.
pub fn procrustes_mpjpe(a: &[Vec3; NUM_JOINTS], b: &[Vec3; NUM_JOINTS]) -> f32 {
    mpjpe(&procrustes_align(a, b), b)
}
pub mod agreement;
pub mod lift_experiment;
pub mod sequence;
