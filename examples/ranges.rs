use sillywalk::body::POSE_TABLE;
use sillywalk::mocap::{self, retarget};
fn main() {
    for f in ["assets/mocap/deepmimic/humanoid3d_walk.txt", "assets/mocap/cmu/01_01.amc", "assets/mocap/deepmimic/walker/turn_left0.txt", "cache/lafan1/walk.bvh"] {
        let clip = mocap::load(std::path::Path::new(f), &Default::default()).unwrap();
        let rt = retarget::retarget(&clip, None).unwrap();
        print!("{f}:");
        for k in 6..28 {
            let (lo, hi) = rt.poses.iter().fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p[k]), b.max(p[k])));
            print!(" {}[{:.2},{:.2}]", POSE_TABLE[k].name, lo, hi);
        }
        println!();
    }
}
