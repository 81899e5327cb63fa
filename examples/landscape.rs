use sillywalk::cues::{self, FrameCues};
use sillywalk::likelihood::{evaluate, CueSet, FrameObs, LikelihoodModel};
use sillywalk::synth::Truth;
fn main() {
    let m = LikelihoodModel::bundled().unwrap();
    let t = Truth::read(std::path::Path::new("cache/eval/walk/truth.json")).unwrap();
    let p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string("cache/track/x/poses.json").unwrap()).unwrap();
    let frames = cues::read_frame_dir(std::path::Path::new("cache/eval/walk/frames")).unwrap();
    for k in [5usize, 10, 15, 25] {
        let now = FrameCues::compute(&cues::load_gray(&frames[k]).unwrap(), &m.cues);
        let prev = FrameCues::compute(&cues::load_gray(&frames[k - 1]).unwrap(), &m.cues);
        let obs = FrameObs { cues: &now, prev: Some(&prev), camera: t.frames[k].camera, prev_camera: t.frames[k - 1].camera };
        let tp: [f32; 28] = t.frames[k].pose.clone().try_into().unwrap();
        let tq: [f32; 28] = t.frames[k - 1].pose.clone().try_into().unwrap();
        let ep: Vec<f32> = serde_json::from_value(p["frames"][k]["map_pose"].clone()).unwrap();
        let eq: Vec<f32> = serde_json::from_value(p["frames"][k - 1]["map_pose"].clone()).unwrap();
        let ep: [f32; 28] = ep.try_into().unwrap();
        let eq: [f32; 28] = eq.try_into().unwrap();
        for (name, c) in [("edge", CueSet::EDGE), ("ridge", CueSet::RIDGE), ("motion", CueSet::MOTION)] {
            let a = evaluate(&m, &obs, &t.shape, &tp, &tq, c).total();
            let b = evaluate(&m, &obs, &t.shape, &ep, &eq, c).total();
            println!("frame {k} {name}: truth {a:.1} estimate {b:.1}");
        }
    }
}
