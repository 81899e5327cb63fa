use sillywalk::body::{self, NUM_JOINTS, JOINT_NAMES};
use sillywalk::lift::{self, Frame2d, LiftOptions};
use sillywalk::mocap::{self, retarget};
use glam::{Mat3, Vec2, Vec3};
fn main() {
    let clip = mocap::load(std::path::Path::new("assets/mocap/deepmimic/humanoid3d_walk.txt"), &Default::default()).unwrap();
    let rt = retarget::retarget(&clip, None).unwrap();
    let r = Mat3::from_rotation_y(30f32.to_radians());
    let mut frames = vec![]; let mut truth = vec![];
    for p in &rt.poses {
        let j = body::forward_kinematics(&rt.shape, p).joints;
        let t: [Vec3; NUM_JOINTS] = j.map(|q| r * q);
        let mut f = Frame2d { joints: [Vec2::ZERO; NUM_JOINTS], confidence: [1.0; NUM_JOINTS] };
        for k in 0..NUM_JOINTS { f.joints[k] = Vec2::new(200.0 * t[k].x, -200.0 * t[k].y); }
        frames.push(f); truth.push(t);
    }
    let l = lift::lift(&frames, &LiftOptions { shape: rt.shape.clone(), ..Default::default() });
    for k in 0..frames.len() {
        let ts = lift::true_signs(&truth[k]);
        let mut wrong = vec![];
        for q in 1..NUM_JOINTS {
            let p = body::JOINT_PARENT[q].unwrap();
            if (truth[k][q].z - truth[k][p].z).abs() > 0.02 && l.signs[k][q] != ts[q] { wrong.push(JOINT_NAMES[q]); }
        }
        println!("{k}: amb={} wrong={:?}", l.ambiguous[k], wrong);
        if k == 12 {
            let ts = lift::true_signs(&truth[k]);
            let len = lift::segment_lengths(&rt.shape);
            let (dz, _) = lift::relative_depths(&frames[k], &len, l.scale[k]);
            println!("scale {} true-scale 200", l.scale[k]);
            for st in 0..4 {
                let mut sg = ts;
                sg[7] = if st & 1 == 1 { -ts[7] } else { ts[7] };
                sg[8] = if st & 2 == 2 { -ts[8] } else { ts[8] };
                let j = lift::build(&frames[k], l.scale[k], &dz, &sg);
                let pose = sillywalk::mocap::retarget::Retargeter::default().solve(&j);
                println!("flip {st}: dz7 {:.3} dz8 {:.3} r_sh {:?} viol {:?}", dz[7], dz[8], &pose[16..20], body::check_limits(&pose).iter().map(|v| v.dof).collect::<Vec<_>>());
            }
        }
    }
}
// (appended) cost breakdown, called from main via env
