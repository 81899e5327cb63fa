//! The command line: summary lines and bad input (one-line error naming the
//! file, non-zero exit, no panic, no partial output).

mod common;

use common::{assert_clean_failure, asset, field, sillywalk, summary_line, tmpdir};
use std::path::{Path, PathBuf};

/// The summary line named `prefix` (`"mocap:"`), checked to be the one summary line and the last.
fn summary(out: &std::process::Output, prefix: &str) -> String {
    summary_line(out, prefix.trim_end_matches(':'))
}

#[test]
fn mocap_info_reports_the_bundled_clips() {
    let out = sillywalk(&["mocap", "info", &asset("deepmimic/humanoid3d_walk.txt")]);
    assert!(out.status.success());
    let l = summary(&out, "mocap:");
    assert_eq!(field(&l, "frames"), 39.0);
    assert_eq!(field(&l, "fps"), 30.0);
    assert!(field(&l, "retarget_mean_mm") <= 10.0, "{l}");

    let out = sillywalk(&["mocap", "info", &asset("cmu/01_01.amc")]);
    let l = summary(&out, "mocap:");
    assert_eq!(field(&l, "frames"), 2751.0);
    assert_eq!(field(&l, "fps"), 120.0);
    assert!(field(&l, "retarget_mean_mm") <= 10.0, "{l}");
}

#[test]
fn mocap_convert_reads_back() {
    let dir = tmpdir("convert");
    let out_bvh = dir.join("conv.bvh");
    let o = sillywalk(&["mocap", "convert", &asset("cmu/01_01.amc"), "--out", out_bvh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = sillywalk(&["mocap", "info", out_bvh.to_str().unwrap()]);
    let l = summary(&back, "mocap:");
    assert_eq!(field(&l, "frames"), 2751.0);
    assert!(field(&l, "retarget_max_mm") < 1.0, "{l}");
}

#[test]
fn bad_input_fails_cleanly() {
    let d = tmpdir("bad-input");
    let out = d.join("never.bvh");
    let o = out.to_str().unwrap();

    // Missing file.
    let missing = d.join("nope.bvh");
    let r = sillywalk(&["mocap", "convert", missing.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "nope.bvh", "no such file", Some(&out));

    // Truncated BVH: cut our own output in the middle of the motion.
    let good = d.join("good.bvh");
    assert!(sillywalk(&["mocap", "convert", &asset("deepmimic/humanoid3d_walk.txt"), "--out", good.to_str().unwrap()])
        .status
        .success());
    let text = std::fs::read_to_string(&good).unwrap();
    let cut = d.join("cut.bvh");
    std::fs::write(&cut, &text[..text.len() * 2 / 3]).unwrap();
    let r = sillywalk(&["mocap", "convert", cut.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "cut.bvh", "truncated", Some(&out));

    // Truncated AMC: cut mid-frame (with its ASF beside it).
    let amc_text = std::fs::read_to_string(asset("cmu/01_01.amc")).unwrap();
    std::fs::copy(asset("cmu/01.asf"), d.join("01.asf")).unwrap();
    let cut_amc = d.join("01_99.amc");
    let at = amc_text[..amc_text.len() / 2].rfind("\nrfemur").unwrap();
    std::fs::write(&cut_amc, &amc_text[..at]).unwrap();
    let r = sillywalk(&["mocap", "convert", cut_amc.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "01_99.amc", "truncated", Some(&out));

    // Garbled: a number replaced by text, and a file that is none of the formats.
    let garbled = d.join("garbled.bvh");
    std::fs::write(&garbled, text.replacen("OFFSET 0.0", "OFFSET zebra", 1)).unwrap();
    let r = sillywalk(&["mocap", "convert", garbled.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "garbled.bvh", "expected a number", Some(&out));
    let junk = d.join("junk.txt");
    std::fs::write(&junk, "this is not motion capture").unwrap();
    let r = sillywalk(&["mocap", "info", junk.to_str().unwrap()]);
    assert_clean_failure(&r, "junk.txt", "not a motion file", None);
    let short = d.join("short.txt");
    std::fs::write(&short, "{\"Frames\": [[0.0333, 1, 2, 3]]}").unwrap();
    let r = sillywalk(&["mocap", "info", short.to_str().unwrap()]);
    assert_clean_failure(&r, "short.txt", "44", None);

    // An unknown joint name in a joint map.
    let map = d.join("map.json");
    std::fs::write(&map, r#"{"l_pinky": "LeftHandPinky1"}"#).unwrap();
    let r = sillywalk(&["mocap", "convert", good.to_str().unwrap(), "--joint-map", map.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "map.json", "unknown sillywalk joint 'l_pinky'", Some(&out));

    // A source rig without the joints sillywalk needs.
    let renamed = d.join("renamed.bvh");
    std::fs::write(&renamed, text.replace("JOINT l_wrist", "JOINT paw")).unwrap();
    let r = sillywalk(&["mocap", "convert", renamed.to_str().unwrap(), "--out", o]);
    assert_clean_failure(&r, "renamed.bvh", "l_wrist", Some(&out));
}

/// DESIGN.md's convention, command by command: exactly one `name: key=value …`
/// line, and it is the last line printed.
#[test]
fn every_command_ends_with_its_one_summary_line() {
    let d = tmpdir("summaries");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let walk = asset("deepmimic/humanoid3d_walk.txt");
    let seq = d.join("seq");
    let o =
        sillywalk(&["synth", "--motion", &walk, "--out", &s(&seq), "--frames", "3", "--width", "64", "--height", "48"]);
    summary_line(&o, "synth");
    let j2d = d.join("j2d.json");
    let truth = sillywalk::formats::truth::read(&seq.join("truth.json")).unwrap();
    let frames: Vec<[glam::Vec2; 15]> =
        truth.frames.iter().map(|f| std::array::from_fn(|j| glam::Vec2::from(f.joints2d_px[j]))).collect();
    std::fs::write(&j2d, sillywalk::formats::joints2d::to_json(&frames)).unwrap();
    let lifted = d.join("lifted.json");
    let l = summary_line(&sillywalk(&["lift", "--joints2d", &s(&j2d), "--out", &s(&lifted)]), "lift");
    assert_eq!(field(&l, "frames"), 3.0);
    let e = summary_line(&sillywalk(&["eval", "--truth", &s(&seq.join("truth.json")), "--poses", &s(&lifted)]), "eval");
    assert!(field(&e, "pa_mpjpe_mm") < 200.0, "{e}");
    let c = summary_line(&sillywalk(&["eval", "--poses", &s(&lifted), "--against", &s(&lifted)]), "eval");
    assert_eq!(field(&c, "mean_mm"), 0.0);
    summary_line(&sillywalk(&["mocap", "info", &walk]), "mocap");
    summary_line(&sillywalk(&["mocap", "cycles", &walk]), "mocap");
    summary_line(&sillywalk(&["mocap", "convert", &walk, "--out", &s(&d.join("w.bvh"))]), "mocap");
    let w = summary_line(&sillywalk(&["walk", "--frames", "30", "--out", &s(&d.join("walk.bvh"))]), "walk");
    assert_eq!(field(&w, "frames"), 30.0);
    let pp = d.join("pp.json");
    summary_line(&sillywalk(&["learn", "pose-prior", "--motion", &walk, "--out", &s(&pp)]), "learn");
    let parts = d.join("parts.json");
    let run = asset("deepmimic/humanoid3d_run.txt");
    let l = summary_line(&sillywalk(&["learn", "pose-parts", "--motion", &walk, &run, "--out", &s(&parts)]), "learn");
    assert_eq!(field(&l, "clips"), 2.0);
    assert!(field(&l, "l_arm_scale") > 0.0 && sillywalk::prior::PoseParts::read(&parts).is_ok(), "{l}");
    let held = asset("deepmimic/walker/0walk_forward.txt");
    let o = sillywalk(&["learn", "prior", "--motion", &walk, "--out", &s(&d.join("mp.json")), "--holdout", &held]);
    let l = summary_line(&o, "learn");
    assert_eq!(field(&l, "holdout_clips"), 1.0);
    // --quiet: the summary line alone.
    let q = sillywalk(&["--quiet", "mocap", "info", &walk]);
    assert_eq!(String::from_utf8_lossy(&q.stdout).lines().count(), 1);
}

#[test]
fn bench_writes_a_row_per_device_and_the_filter_banks_time() {
    let dir = tmpdir("bench-json");
    let json = dir.join("bench.json");
    let o = sillywalk(&["bench", "--cpu", "--particles", "16,32", "--rounds", "2", "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let l = summary(&o, "bench:");
    assert_eq!((field(&l, "particles"), field(&l, "rounds")), (32.0, 2.0));
    assert!(field(&l, "cpu_per_s") > 0.0 && field(&l, "cue_bank_ms") > 0.0, "{l}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = r["rows"].as_array().unwrap();
    // --cpu: one device, a row per particle count.
    assert_eq!(rows.len(), 2, "{rows:?}");
    for (row, n) in rows.iter().zip([16, 32]) {
        assert!(row["device"].as_str().unwrap().starts_with("cpu ("), "{row}");
        // The processor named where Linux says which it is.
        if let Some(name) = sillywalk::lab::likelihood_bench::processor_name() {
            assert!(row["device"].as_str().unwrap().contains(&name), "{row} names {name}");
        }
        assert_eq!((row["path"].as_str(), row["particles"].as_u64()), (Some("cpu"), Some(n)));
        // The median of the rounds, between the slowest and the fastest.
        let (lo, mid, hi) =
            (row["per_s_min"].as_f64().unwrap(), row["per_s"].as_f64().unwrap(), row["per_s_max"].as_f64().unwrap());
        assert!(row["rounds"].as_u64() == Some(2) && 0.0 < lo && lo <= mid && mid <= hi, "{row}");
    }
    let (lo, hi) = (r["cue_bank_ms_min"].as_f64().unwrap(), r["cue_bank_ms_max"].as_f64().unwrap());
    assert!(0.0 < lo && lo <= r["cue_bank_ms"].as_f64().unwrap() && r["cue_bank_ms"].as_f64().unwrap() <= hi, "{r}");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("2 rounds: each cell the median"), "{table}");
    assert!(r["cue_bank_ms"].as_f64().unwrap() > 0.0);
    for (args, flag) in [(["--particles", "0"], "--particles"), (["--rounds", "0"], "--rounds")] {
        let bad = sillywalk(&[&["bench", "--cpu"][..], &args[..]].concat());
        assert!(!bad.status.success());
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(err.contains(flag) && err.trim().lines().count() == 1, "{err}");
    }
}

/// An 8-frame rendered walk in `d/seq`: its keypoints' and truth's paths.
fn short_walk(d: &Path) -> (String, String) {
    let seq = d.join("seq");
    let walk = asset("deepmimic/humanoid3d_walk.txt");
    summary_line(&sillywalk(&["synth", "--motion", &walk, "--out", seq.to_str().unwrap(), "--frames", "8"]), "synth");
    let s = |p: PathBuf| p.to_str().unwrap().to_string();
    (s(seq.join("keypoints.json")), s(seq.join("truth.json")))
}

/// `lift --smooth-depth-px-per-m / --smooth-across-px-per-m /
/// --face-feet-weight` reach the fit (another weight, other poses; the
/// defaults spelt out, the same ones) and a weight out of range is refused
/// in one line naming it, with nothing written.
#[test]
fn lifts_fit_weights_reach_the_fit_and_bad_ones_are_refused() {
    let d = tmpdir("lift-smoothing");
    let (kp, truth) = short_walk(&d);
    let lift = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut args = vec!["lift", "--keypoints", &kp, "--camera", &truth, "--no-depth-hints"];
        args.extend_from_slice(extra);
        let o = out.to_str().unwrap().to_string();
        args.extend(["--out", &o]);
        (sillywalk(&args), out)
    };
    let poses =
        |p: &Path| sillywalk::formats::poses::read(p).unwrap().frames.into_iter().map(|f| f.pose).collect::<Vec<_>>();
    let (o, default) = lift("default.json", &[]);
    summary_line(&o, "lift");
    let (o, spelt) = lift(
        "spelt.json",
        &["--smooth-depth-px-per-m", "300", "--smooth-across-px-per-m", "150", "--face-feet-weight", "1"],
    );
    summary_line(&o, "lift");
    let (o, isotropic) = lift("isotropic.json", &["--smooth-across-px-per-m", "300"]);
    summary_line(&o, "lift");
    let (o, light_feet) = lift("light-feet.json", &["--face-feet-weight", "0.5"]);
    summary_line(&o, "lift");
    assert_eq!(poses(&default), poses(&spelt));
    assert_ne!(poses(&default), poses(&isotropic));
    assert_ne!(poses(&default), poses(&light_feet));
    for (name, arg) in
        [("smooth-across-px-per-m", "--smooth-across-px-per-m=-1"), ("face-feet-weight", "--face-feet-weight=-1")]
    {
        let (bad, out) = lift("bad.json", &[arg]);
        assert!(!bad.status.success());
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(err.contains(name) && err.trim().lines().count() == 1, "{err}");
        assert!(!out.exists());
    }
}

/// `learn likelihood --edge-sigmas` learns the edge tables at the scales
/// asked for (and the model reads edges there only), the bundled model's
/// by default; a scale the bank has not, or one given twice, is refused in
/// one line naming the option, with nothing written.
#[test]
fn learn_likelihood_takes_its_edge_scales_and_refuses_bad_ones() {
    let d = tmpdir("learn-edges");
    let (_, truth) = short_walk(&d);
    let seq = Path::new(&truth).parent().unwrap().to_str().unwrap().to_string();
    let learn = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let o = out.to_str().unwrap().to_string();
        let mut args = vec!["learn", "likelihood", "--train", &seq, "--frames-per-seq", "2"];
        args.extend_from_slice(extra);
        args.extend(["--out", &o]);
        (sillywalk(&args), out)
    };
    let scales = |p: &Path| sillywalk::likelihood::LikelihoodModel::read(p).unwrap().edge_scales;
    let (o, default) = learn("default.json", &[]);
    summary_line(&o, "learn");
    assert_eq!(scales(&default), sillywalk::likelihood::train::EDGE_SCALES.to_vec());
    let (o, fine) = learn("fine.json", &["--edge-sigmas", "1,2"]);
    summary_line(&o, "learn");
    let m = sillywalk::likelihood::LikelihoodModel::read(&fine).unwrap();
    // σ = 1 and 2 are the bank's scales 0 and 1: their tables were learned, no other's.
    assert_eq!(m.edge_scales, vec![0, 1]);
    let samples =
        m.notes["samples"]["edge_on"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect::<Vec<_>>();
    assert!(samples[0] > 0 && samples[1] > 0 && samples[2] == 0 && samples[3] == 0, "{samples:?}");
    for (bad, what) in [("3", "not a scale of the filter bank"), ("2,2", "given twice")] {
        let (o, out) = learn("bad.json", &["--edge-sigmas", bad]);
        assert_clean_failure(&o, "--edge-sigmas", what, Some(&out));
    }
}

/// `lift --body-of TRUTH` fits with the truth's body (all of it, its
/// proportions at the measured stature, or the measured proportions at its
/// stature), says so on its summary line, and refuses a truth file it
/// cannot read in one line naming it, with nothing written.
#[test]
fn lift_takes_a_truths_body_where_asked() {
    let d = tmpdir("lift-body-of");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let (kp, truth) = short_walk(&d);
    let lift = |name: &str, extra: &[&str]| {
        let out = s(&d.join(name));
        let mut args = vec!["lift", "--keypoints", &kp, "--camera", &truth, "--no-depth-hints", "--out", &out];
        args.extend_from_slice(extra);
        let o = sillywalk(&args);
        (o, sillywalk::formats::poses::read(Path::new(&out)).ok().and_then(|f| f.shape))
    };
    let actor = sillywalk::formats::truth::read(Path::new(&truth)).unwrap().shape;
    let (o, own) = lift("own.json", &[]);
    assert!(summary_line(&o, "lift").contains("body=own"));
    let own = own.unwrap();
    let (o, whole) = lift("whole.json", &["--body-of", &truth]);
    assert!(summary_line(&o, "lift").contains("body=truth "));
    assert_eq!(whole.unwrap(), actor);
    let (o, props) = lift("props.json", &["--body-of", &truth, "--body-of-part", "proportions"]);
    assert!(summary_line(&o, "lift").contains("body=truth_proportions"));
    let props = props.unwrap();
    assert!((props.stature() - own.stature()).abs() < 1e-4, "{} {}", props.stature(), own.stature());
    assert!((props.shin[0] / props.thigh[0] - actor.shin[0] / actor.thigh[0]).abs() < 1e-5);
    let (o, tall) = lift("tall.json", &["--body-of", &truth, "--body-of-part", "stature"]);
    assert!(summary_line(&o, "lift").contains("body=truth_stature"));
    let tall = tall.unwrap();
    assert!((tall.stature() - actor.stature()).abs() < 1e-4, "{} {}", tall.stature(), actor.stature());
    assert!((tall.head / tall.torso - own.head / own.torso).abs() < 1e-5);
    // The own body differs from the actor's, or the test says nothing.
    assert!((own.stature() - actor.stature()).abs() > 1e-3 && (own.shin[0] - actor.shin[0]).abs() > 1e-3);
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{").unwrap();
    let out = d.join("bad-out.json");
    let o = sillywalk(&["lift", "--keypoints", &kp, "--camera", &truth, "--body-of", &s(&bad), "--out", &s(&out)]);
    assert_clean_failure(&o, "bad.json", "not a truth.json", Some(&out));
}

#[test]
fn eval_measures_a_track_against_keypoints_in_pixels() {
    // Exact keypoints of a rendered walk, lifted in its camera: the lifting
    // reprojects onto them within a pixel or two; the same keypoints moved
    // 10 px to the right are 10 px off.
    let d = tmpdir("eval-keypoints");
    let s = |p: &Path| p.to_string_lossy().into_owned();
    let seq = d.join("seq");
    let o = sillywalk(&[
        "synth",
        "--motion",
        &asset("deepmimic/humanoid3d_walk.txt"),
        "--frames",
        "4",
        "--width",
        "320",
        "--height",
        "240",
        "--keypoint-noise-px",
        "0",
        "--keypoint-drop",
        "0",
        "--keypoint-swap",
        "0",
        "--quiet",
        "--out",
        &s(&seq),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (kp, truth, lift) = (seq.join("keypoints.json"), seq.join("truth.json"), d.join("lift.json"));
    let o = sillywalk(&["lift", "--keypoints", &s(&kp), "--camera", &s(&truth), "--quiet", "--out", &s(&lift)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let eval = |k: &Path| {
        let o = sillywalk(&["eval", "--poses", &s(&lift), "--keypoints", &s(k)]);
        let l = summary_line(&o, "eval");
        (field(&l, "frames"), field(&l, "err2d_px"), field(&l, "last_third_px"), field(&l, "worst_px"))
    };
    let (frames, err, last, worst) = eval(&kp);
    assert_eq!(frames, 4.0);
    assert!(err < 2.5 && last < 2.5 && worst >= err, "{err} {last} {worst}");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&kp).unwrap()).unwrap();
    for f in v["frames"].as_array_mut().unwrap() {
        for j in f["joints2d_px"].as_array_mut().unwrap() {
            j[0] = (j[0].as_f64().unwrap() + 10.0).into();
        }
    }
    let moved = d.join("moved.json");
    std::fs::write(&moved, serde_json::to_vec(&v).unwrap()).unwrap();
    let (_, err_moved, _, _) = eval(&moved);
    assert!((err_moved - 10.0).abs() < err + 0.5, "{err_moved} against {err}");
    // A file that is no keypoints: one line naming it, exit 1.
    let bad = d.join("bad.json");
    std::fs::write(&bad, b"{\"frames\": 3}").unwrap();
    let o = sillywalk(&["eval", "--poses", &s(&lift), "--keypoints", &s(&bad)]);
    assert_clean_failure(&o, "bad.json", "", None);
}
