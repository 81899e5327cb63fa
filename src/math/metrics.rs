//! Error measures over the 15 joints: MPJPE, root-aligned and
//! Procrustes-aligned MPJPE (Horn's quaternion method). Skeletons are
//! slices of corresponding points; the first is the root (the pelvis).

use super::linalg::sym_eigen;
use glam::{DMat3, DVec3, Vec3};

/// Mean distance between corresponding joints.
pub fn mpjpe(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter().zip(b).map(|(p, q)| p.distance(*q)).sum::<f32>() / a.len().max(1) as f32
}

/// MPJPE after moving `a`'s pelvis onto `b`'s.
pub fn root_aligned_mpjpe(a: &[Vec3], b: &[Vec3]) -> f32 {
    let d = match (a.first(), b.first()) {
        (Some(p), Some(q)) => *q - *p,
        _ => Vec3::ZERO,
    };
    a.iter().zip(b).map(|(p, q)| (*p + d).distance(*q)).sum::<f32>() / a.len().max(1) as f32
}

/// The similarity (scale, rotation, translation) that best maps `a` onto
/// `b` in least squares (Horn's quaternion method, 1987), applied to `a`.
pub fn procrustes_align(a: &[Vec3], b: &[Vec3]) -> Vec<Vec3> {
    let ca: DVec3 = a.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / a.len().max(1) as f64;
    let cb: DVec3 = b.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / a.len().max(1) as f64;
    let mut s = [[0.0f64; 3]; 3];
    let mut na = 0.0;
    for (p, q) in a.iter().zip(b) {
        let (x, y) = (p.as_dvec3() - ca, q.as_dvec3() - cb);
        na += x.length_squared();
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
    // The rotation is the quaternion of N's largest eigenvalue.
    let flat: Vec<f64> = n.iter().flatten().copied().collect();
    let (_, vecs) = sym_eigen(&flat, 4);
    let q = &vecs[0];
    let rot = DMat3::from_quat(glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize());
    // Scale: Σ y·R x / Σ |x|².
    let mut num = 0.0;
    for (p, qb) in a.iter().zip(b) {
        num += (qb.as_dvec3() - cb).dot(rot * (p.as_dvec3() - ca));
    }
    let scale = if na > 0.0 { num / na } else { 1.0 };
    a.iter().map(|p| (cb + rot * (p.as_dvec3() - ca) * scale).as_vec3()).collect()
}

/// MPJPE after the best similarity alignment.
pub fn procrustes_mpjpe(a: &[Vec3], b: &[Vec3]) -> f32 {
    mpjpe(&procrustes_align(a, b), b)
}

/// The upper median (the middle value, the upper of the two middle ones
/// for an even count), `None` of no values.
pub fn median(mut v: Vec<f32>) -> Option<f32> {
    v.sort_by(f32::total_cmp);
    (!v.is_empty()).then(|| v[v.len() / 2])
}
