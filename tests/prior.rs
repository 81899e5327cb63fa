//! The motion priors: cycle finding, the Fourier-domain SVD with missing
//! data, the walking and textural priors against the smooth one on held-out
//! capture, the silly-walk generator, limits and seeds.

mod common;
use rand::{RngExt, SeedableRng};
use sillywalk::body::{self, Pose};
use sillywalk::mocap;
use sillywalk::prior::fourier_svd::{self, CycleCurve};
use sillywalk::prior::walking::{find_cycles, WalkingOptions};
use sillywalk::prior::{self, one_step_error, poses_at, LearnInput, MotionModels, MotionPrior, Particle};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn asset(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap").join(p)
}

fn load(p: &str) -> mocap::Clip {
    mocap::load(&asset(p), &Default::default()).unwrap()
}

const WALKERS: [&str; 5] = [
    "deepmimic/walker/0walk_forward.txt",
    "deepmimic/walker/turn_left0.txt",
    "deepmimic/walker/turn_left1.txt",
    "deepmimic/walker/turn_right0.txt",
    "deepmimic/walker/turn_right1.txt",
];

/// Models learned from four walker clips and the CMU jumps; the fifth
/// walker clip is held out.
fn four_walker_models() -> &'static MotionModels {
    static M: OnceLock<MotionModels> = OnceLock::new();
    M.get_or_init(|| {
        let mut clips: Vec<mocap::Clip> = WALKERS[..4].iter().map(|p| load(p)).collect();
        clips.push(load("cmu/01_01.amc"));
        MotionModels::learn(&LearnInput { clips: &clips, walking: &[0, 1, 2, 3], walking_optional: false }, 30.0, 1.5)
            .unwrap()
    })
}

#[test]
fn the_looped_deepmimic_walk_has_its_cycle_length() {
    let clip = load("deepmimic/humanoid3d_walk.txt");
    let (_, poses) = poses_at(&clip, 30.0).unwrap();
    assert_eq!(poses.len(), 39);
    let cc = find_cycles(&poses, true, 30.0, WalkingOptions::default().period_s);
    let p = cc.period.expect("a period").frames;
    assert!((p - 39.0).abs() <= 1.0, "found a cycle of {p} frames, the clip has 39");
    assert!(cc.cycles.len() >= 2 && cc.cycles.iter().all(|c| (c.frames as f32 - p).abs() <= 2.0), "{:?}", cc.cycles);
}

#[test]
fn jumps_are_not_a_walk_at_the_walking_model_scale() {
    // The CMU clip repeats its jumps (about 2 s apart): the cycles found
    // there are jump cycles, longer than any walking cycle of the walkers.
    let clip = load("cmu/01_01.amc");
    let (_, poses) = poses_at(&clip, 30.0).unwrap();
    let cc = find_cycles(&poses, false, 30.0, WalkingOptions::default().period_s);
    // The comment above says what is found: a period, and a long one. (A
    // broken period search finding nothing would not pass.)
    let p = cc.period.expect("the jumps repeat: a period is found");
    assert!(p.frames > 45.0, "jump period {}", p.frames);
}

#[test]
fn real_capture_with_many_cycles_is_cut_into_them() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cache/lafan1/walk.bvh");
    if !path.exists() {
        // Straight to stderr, past the test harness's capture, so the skip shows.
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "skipped: {} is not fetched (bash assets/fetch-lafan1.sh)", path.display());
        return;
    }
    let clip = mocap::load(&path, &Default::default()).unwrap();
    let (_, poses) = poses_at(&clip, 30.0).unwrap();
    let cc = find_cycles(&poses, false, 30.0, WalkingOptions::default().period_s);
    let p = cc.period.expect("LaFAN1's walk has a period");
    assert!(p.frames > 24.0 && p.frames < 45.0, "period {} frames", p.frames);
    assert!(cc.cycles.len() >= 10, "{} cycles", cc.cycles.len());
    for w in cc.cycles.windows(2) {
        assert!(w[1].start >= w[0].start + w[0].frames, "cycles overlap: {:?}", w);
    }
}

/// A planted signal: mean curve plus two basis curves of low harmonics,
/// 30 cycles with random coefficients.
fn planted(n: usize, m: usize, d: usize, rng: &mut rand::rngs::StdRng) -> Vec<Vec<f64>> {
    let harm = |rng: &mut rand::rngs::StdRng| -> Vec<(usize, f64, f64)> {
        (0..d * 3).map(|i| (i % 3 + 1, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)).collect()
    };
    let curves: Vec<Vec<(usize, f64, f64)>> = (0..3).map(|_| harm(rng)).collect();
    let value = |c: &[(usize, f64, f64)], j: usize, k: usize| -> f64 {
        let psi = j as f64 / m as f64;
        c[k * 3..k * 3 + 3]
            .iter()
            .map(|&(h, a, b)| {
                a * (std::f64::consts::TAU * h as f64 * psi).cos() + b * (std::f64::consts::TAU * h as f64 * psi).sin()
            })
            .sum()
    };
    (0..n)
        .map(|_| {
            let (a1, a2) = (2.0 * (rng.random::<f64>() - 0.5), 2.0 * (rng.random::<f64>() - 0.5));
            (0..m * d)
                .map(|e| {
                    value(&curves[0], e / d, e % d)
                        + a1 * value(&curves[1], e / d, e % d)
                        + a2 * value(&curves[2], e / d, e % d)
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_fourier_svd_recovers_a_planted_periodic_signal_with_a_fifth_missing() {
    let (n, m, d) = (30, 32, 5);
    let mut rng = rand::rngs::StdRng::seed_from_u64(4);
    let truth = planted(n, m, d, &mut rng);
    // A missing entry holds a wild value, which the SVD must not use.
    let cycles: Vec<CycleCurve> = truth
        .iter()
        .map(|c| {
            let observed: Vec<bool> = (0..m * d).map(|_| rng.random::<f32>() >= 0.2).collect();
            let values = c.iter().zip(&observed).map(|(v, o)| if *o { *v } else { 1e3 }).collect();
            CycleCurve { values, observed }
        })
        .collect();
    let missing: usize = cycles.iter().map(|c| c.observed.iter().filter(|o| !**o).count()).sum();
    assert!((missing as f64 / (n * m * d) as f64 - 0.2).abs() < 0.02);
    let b = fourier_svd::iterative_svd(&cycles, m, d, 4, 2, 1e-9, 500);
    let rms = |f: &dyn Fn(usize, usize) -> f64| -> f64 {
        let mut s = 0.0;
        let mut k = 0;
        for i in 0..n {
            for e in 0..m * d {
                if !cycles[i].observed[e] {
                    s += f(i, e).powi(2);
                    k += 1;
                }
            }
        }
        (s / k as f64).sqrt()
    };
    let signal = rms(&|i, e| truth[i][e]);
    let err = rms(&|i, e| b.completed[i][e] - truth[i][e]);
    assert!(err < 1e-3 * signal, "imputed entries off by {err} (signal {signal}) after {} iterations", b.iterations);
    assert_eq!(b.components.len(), 2);
    // The start values (a phase's mean over the cycles) were far worse.
    assert!(b.iterations > 5);
}

#[test]
fn walking_and_textural_priors_predict_held_out_walking_better_than_smooth() {
    let models = four_walker_models();
    for held in [WALKERS[4], "deepmimic/humanoid3d_walk.txt"] {
        let clip = load(held);
        let (rt, poses) = poses_at(&clip, 30.0).unwrap();
        let poses = prior::cycles::unroll_loop(&poses, 2);
        let err =
            |name: &str| one_step_error(models.prior(name).unwrap().as_ref(), &rt.shape, &poses).unwrap() * 1000.0;
        let (s, w, t) = (err("smooth"), err("walking"), err("textural"));
        assert!(w < s && t < s, "{held}: smooth {s:.1} mm, walking {w:.1} mm, textural {t:.1} mm");
    }
}

fn run_prior(p: &dyn MotionPrior, start: &[Pose], steps: usize, seed: u64, spread: f32) -> Vec<Pose> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut part = Particle::new(start[1], start[0]);
    p.init(&mut part, &mut rng);
    let mut out = Vec::new();
    for _ in 0..steps {
        part = p.propose(&part, spread, &mut rng);
        out.push(part.pose);
    }
    out
}

#[test]
fn every_sampled_pose_is_within_the_limits_and_seeds_repeat() {
    let models = four_walker_models();
    let clip = load(WALKERS[4]);
    let (_, poses) = poses_at(&clip, 30.0).unwrap();
    for name in ["smooth", "walking", "textural"] {
        let p = models.prior(name).unwrap();
        for spread in [1.0, 5.0] {
            let a = run_prior(p.as_ref(), &poses, 60, 9, spread);
            assert!(
                a.iter().all(body::is_valid),
                "{name} at spread {spread} left the limits: {:?}",
                a.iter().find(|q| !body::is_valid(q)).map(body::check_limits)
            );
            assert_eq!(a, run_prior(p.as_ref(), &poses, 60, 9, spread), "{name}: the same seed gave other samples");
            assert_ne!(a, run_prior(p.as_ref(), &poses, 60, 10, spread), "{name}: another seed gave the same samples");
        }
    }
}

#[test]
fn the_textural_prior_handles_a_short_history() {
    let models = four_walker_models();
    let clip = load(WALKERS[4]);
    let (_, poses) = poses_at(&clip, 30.0).unwrap();
    let p = models.prior("textural").unwrap();
    for len in 1..=4 {
        let next = p.predict(&poses[..len]);
        assert!(next.iter().all(|v| v.is_finite()) && body::is_valid(&next), "history of {len}");
    }
}

#[test]
fn the_mean_walker_and_silly_walkers() {
    let w = four_walker_models().walking.as_ref().unwrap();
    let mean_a = w.generate(0.0, 80, &mut rand::rngs::StdRng::seed_from_u64(1));
    let mean_b = w.generate(0.0, 80, &mut rand::rngs::StdRng::seed_from_u64(2));
    assert_eq!(mean_a, mean_b, "ε = 0 is the mean walker whatever the seed");
    // The mean walker's pose at phase ψ is the mean curve there.
    let g = w.curve(10.0 / w.period_frames, &[]);
    for k in 6..body::POSE_DIM {
        assert!((mean_a[10][k] - g[k].clamp(body::POSE_TABLE[k].lower, body::POSE_TABLE[k].upper)).abs() < 1e-4);
    }
    // It walks: a metre or more in 80 frames, forward.
    let travel = (mean_a[79][2] - mean_a[0][2]).hypot(mean_a[79][0] - mean_a[0][0]);
    assert!(travel > 1.0, "the mean walker went {travel} m");
    let silly = w.generate(6.0, 80, &mut rand::rngs::StdRng::seed_from_u64(1));
    assert!(silly.iter().all(body::is_valid));
    let dev = |a: &[Pose]| -> f32 {
        a.iter().zip(&mean_a).map(|(p, q)| (6..body::POSE_DIM).map(|k| (p[k] - q[k]).abs()).sum::<f32>()).sum::<f32>()
    };
    let typical = w.generate(1.0, 80, &mut rand::rngs::StdRng::seed_from_u64(1));
    assert!(dev(&silly) > 2.0 * dev(&typical), "ε = 6 should be sillier than ε = 1");
    assert_eq!(silly, w.generate(6.0, 80, &mut rand::rngs::StdRng::seed_from_u64(1)));
}

#[test]
fn the_walk_command_writes_bvh_that_reads_back() {
    let dir = common::tmpdir("walk");
    let out = dir.join("silly.bvh");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_sillywalk"))
        .args(["--quiet", "walk", "--epsilon", "3", "--frames", "50", "--seed", "5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let clip = mocap::load(&out, &Default::default()).unwrap();
    assert_eq!(clip.frames.len(), 50);
    let rt = mocap::retarget::retarget(&clip, None).unwrap();
    assert!(rt.mean_error < 0.005, "read back {} m off", rt.mean_error);
    // And it renders.
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_sillywalk"))
        .args(["--quiet", "synth", "--frames", "2", "--width", "160", "--height", "120", "--motion"])
        .arg(&out)
        .arg("--out")
        .arg(dir.join("render"))
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(dir.join("render/frames/000001.png").exists());
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_sillywalk"))
        .args(["walk", "--epsilon", "-1", "--out"])
        .arg(dir.join("x.bvh"))
        .output()
        .unwrap();
    assert!(!bad.status.success() && !dir.join("x.bvh").exists());
}

#[test]
fn a_broken_model_file_is_one_line_naming_it() {
    let dir = common::tmpdir("prior");
    let f = dir.join("bad.json");
    std::fs::write(&f, "{\"format_version\": 2}").unwrap();
    let e = MotionModels::read(&f).unwrap_err().to_string();
    assert!(e.contains("bad.json") && !e.contains('\n'), "{e}");
}

#[test]
fn the_bundled_models_load() {
    let m = MotionModels::bundled().unwrap();
    assert!(m.walking.as_ref().unwrap().cycles.len() >= 5);
    // The demo's walk is never trained on: its track measures a held-out clip.
    assert!(
        m.trained_on.iter().chain(&m.walking_trained_on).all(|c| !c.contains("humanoid3d_walk")),
        "{:?}",
        m.trained_on
    );
    for name in ["smooth", "walking", "textural"] {
        assert_eq!(m.prior(name).unwrap().name(), name);
    }
}

#[test]
fn the_bundled_priors_are_their_capture_learned_and_learn_at_other_rates() {
    // The capture `track` learns the priors from at a video's own rate is
    // the bundled file's: learned at its rate, it is the same model.
    let bundled = MotionModels::bundled().unwrap();
    let again = MotionModels::learn_bundled(bundled.fps).unwrap();
    // The file names its clips by their paths from the crate's root.
    let root = format!("{}/", env!("CARGO_MANIFEST_DIR"));
    let json = |m: &MotionModels| serde_json::to_string(m).unwrap().replace(&root, "");
    assert!(
        json(&again) == json(&bundled),
        "the bundled capture learned at {} fps is not the bundled file",
        bundled.fps
    );
    // At a third of the rate a cycle is a third as many frames.
    let slow = MotionModels::learn_bundled(bundled.fps / 3.0).unwrap();
    let (p30, p10) = (bundled.walking.as_ref().unwrap().period_frames, slow.walking.as_ref().unwrap().period_frames);
    assert!((p10 * 3.0 / p30 - 1.0).abs() < 0.05, "{p30} frames at {} fps, {p10} at a third of it", bundled.fps);
    // The walker's random walks spread as far in a second at either rate.
    let (w30, w10) = (bundled.walking.as_ref().unwrap(), slow.walking.as_ref().unwrap());
    let per_second = |x: f32, fps: f32| x * fps.sqrt();
    for (a, b) in [(w30.sigma_coeff, w10.sigma_coeff), (w30.sigma_phase, w10.sigma_phase)] {
        assert!(
            (per_second(a, w30.fps) / per_second(b, w10.fps) - 1.0).abs() < 1e-4,
            "{a} at {}, {b} at {}",
            w30.fps,
            w10.fps
        );
    }
    let relative_rate = |w: &prior::walking::WalkingModel| w.sigma_rate * w.period_frames * w.fps.sqrt();
    assert!((relative_rate(w30) / relative_rate(w10) - 1.0).abs() < 1e-4);
}

#[test]
fn a_walker_keeps_its_own_level() {
    // Where the camera is not placed the walker's height says where the
    // camera is, not how it walks: the same walk two metres lower is fitted
    // to the same state at the same cost, and carried on two metres lower.
    let m = MotionModels::bundled().unwrap();
    let w = m.walking.as_ref().unwrap();
    let walk = w.generate(1.0, 30, &mut rand::rngs::StdRng::seed_from_u64(3));
    let ty = body::Dof::RootTy as usize;
    let lower: Vec<Pose> = walk
        .iter()
        .map(|p| {
            let mut q = *p;
            q[ty] -= 2.0;
            q
        })
        .collect();
    for n in [1, 2, 8] {
        let (a, ca) = w.fit_state_cost(&walk[20..20 + n]);
        let (b, cb) = w.fit_state_cost(&lower[20..20 + n]);
        assert!((a.phase - b.phase).abs() < 1e-4 && (a.rate - b.rate).abs() < 1e-6, "{n} frames: {a:?} against {b:?}");
        assert!((ca - cb).abs() <= 1e-3 * (1.0 + ca.abs()), "{n} frames: cost {ca} against {cb}");
        let (pa, pb) = (w.predict(&walk[20..20 + n]), w.predict(&lower[20..20 + n]));
        for k in 0..pa.len() {
            let want = if k == ty { pa[k] - 2.0 } else { pa[k] };
            assert!((pb[k] - want).abs() < 1e-3, "{n} frames, entry {k}: {} against {want}", pb[k]);
        }
    }
}

/// The bundled walking model and a 30-frame walk it generates (seeded).
fn bundled_walker_and_walk() -> (prior::walking::WalkingModel, Vec<Pose>) {
    let w = MotionModels::bundled().unwrap().walking.unwrap();
    let walk = w.generate(1.0, 30, &mut rand::rngs::StdRng::seed_from_u64(5));
    (w, walk)
}

#[test]
fn on_a_ground_not_seen_a_climbing_walker_keeps_climbing() {
    // A camera not placed sees the ground tilted: a walker walking away
    // climbs in its axes. Where the track says the ground is unseen, the
    // height's last step past the curve's carries on as the forward step's
    // does; where the ground is the world's, the walker stays level.
    let (mut w, walk) = bundled_walker_and_walk();
    let ty = body::Dof::RootTy as usize;
    let climbing: Vec<Pose> = walk
        .iter()
        .enumerate()
        .map(|(t, p)| {
            let mut q = *p;
            q[ty] += 0.02 * t as f32;
            q
        })
        .collect();
    let hist = &climbing[20..28];
    let rise = |w: &prior::walking::WalkingModel| w.predict(hist)[ty] - walk[28][ty] - 0.02 * 27.0;
    let level = rise(&w);
    w.ground_unseen = true;
    let climb = rise(&w);
    assert!(level.abs() < 0.005, "on the world's ground the climb stops: {level}");
    assert!((climb - 0.02 * w.rho[body::Dof::RootTx as usize]).abs() < 0.005, "unseen ground: {climb}");
}

#[test]
fn on_a_ground_not_seen_a_walker_follows_its_slope_in_depth() {
    // Where the camera is not placed, each particle guesses the ground's
    // slope in the camera's axes (its tilt), and its height follows that
    // slope over its steps in depth: a walker on a ground rising b metres a
    // metre of depth stays on it. Rolled out without noise from one state,
    // with and without the slope: the heights differ by b × the depth,
    // frame by frame, the rest alike.
    let (mut w, walk) = bundled_walker_and_walk();
    let (ty, tz) = (body::Dof::RootTy as usize, body::Dof::RootTz as usize);
    let b = 0.6;
    let roll = |w: &prior::walking::WalkingModel, slope: f32| {
        let hist: Vec<Pose> = walk[20..28]
            .iter()
            .map(|p| {
                let mut q = *p;
                q[ty] += slope * q[tz];
                q
            })
            .collect();
        let mut st = w.fit_state(&walk[20..28]);
        st.slope = slope;
        let (mut prev, mut pose) = (hist[hist.len() - 2], hist[hist.len() - 1]);
        let mut out = Vec::new();
        for _ in 0..30 {
            let (next, s) = w.advance(&pose, Some(&prev), &st, None);
            out.push(next);
            (prev, pose, st) = (pose, next, s);
        }
        out
    };
    w.ground_unseen = true;
    let (level, sloped) = (roll(&w, 0.0), roll(&w, b));
    let depth = sloped[29][tz] - walk[27][tz];
    assert!(b * depth.abs() > 0.2, "the walk goes {depth} m in depth: too little to tell");
    for (t, (l, s)) in level.iter().zip(&sloped).enumerate() {
        assert!((s[tz] - l[tz]).abs() < 1e-4, "frame {t}: the slope moved the walker in depth");
        let want = l[ty] + b * s[tz];
        assert!((s[ty] - want).abs() < 1e-3, "frame {t}: height {} against {want} on the slope", s[ty]);
    }
    // Where the ground is the world's the walker stays level: no slope is
    // drawn, and one given is not followed.
    w.ground_unseen = false;
    let seen = roll(&w, b);
    let seen_level = roll(&w, 0.0);
    for (s, l) in seen.iter().zip(&seen_level) {
        assert!(
            (s[ty] - (l[ty] + b * walk[27][tz])).abs() < 1e-3,
            "on the world's ground the height kept the history's offset only"
        );
    }
    // The guesses: where the ground is unseen, spread over the tilts'
    // range; where it is seen, none.
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let slopes = |w: &prior::walking::WalkingModel, rng: &mut rand::rngs::StdRng| -> Vec<f32> {
        (0..200)
            .map(|_| {
                let mut p = Particle::new(walk[20], walk[19]);
                w.init(&mut p, rng);
                prior::walking::WalkState::from_array(&p.state).slope
            })
            .collect()
    };
    assert!(slopes(&w, &mut rng).iter().all(|&s| s == 0.0), "a ground seen has no slope");
    w.ground_unseen = true;
    let got = slopes(&w, &mut rng);
    let (lo, hi) = prior::walking::UNPLACED_TILT_DEG;
    let (lo, hi) = (lo.to_radians().tan(), hi.to_radians().tan());
    assert!(got.iter().all(|&s| (lo..=hi).contains(&s)), "slopes outside tan of the tilts' range");
    let spread = got.iter().cloned().fold(f32::MIN, f32::max) - got.iter().cloned().fold(f32::MAX, f32::min);
    assert!(spread > 0.8 * (hi - lo), "the slopes' guesses span {spread} of {}", hi - lo);
}

#[test]
fn on_a_ground_not_seen_a_crabbing_walker_keeps_its_course() {
    // Where the camera is not placed, a walker's sideways step past the
    // curve's (a course off its facing) carries on with a time constant of
    // seconds; where the ground is the world's, as learned from capture,
    // within a fraction of a second. Rolled out without noise from a walk
    // that steps 2 cm a frame sideways as well.
    let (mut w, walk) = bundled_walker_and_walk();
    let yaw = body::Dof::RootYaw as usize;
    let side_of = |a: &Pose, b: &Pose| a[yaw].cos() * (b[0] - a[0]) - a[yaw].sin() * (b[2] - a[2]);
    let mut crab = walk.clone();
    for t in 1..crab.len() {
        let (c, s) = (crab[t - 1][yaw].cos(), crab[t - 1][yaw].sin());
        let (dx, dz) = (walk[t][0] - walk[t - 1][0], walk[t][2] - walk[t - 1][2]);
        crab[t][0] = crab[t - 1][0] + dx + 0.02 * c;
        crab[t][2] = crab[t - 1][2] + dz - 0.02 * s;
    }
    let sideways = |w: &prior::walking::WalkingModel, hist: &[Pose]| {
        let mut st = w.fit_state(hist);
        let (mut prev, mut pose) = (hist[hist.len() - 2], hist[hist.len() - 1]);
        let mut total = 0.0;
        for _ in 0..30 {
            let (next, s) = w.advance(&pose, Some(&prev), &st, None);
            total += side_of(&pose, &next);
            (prev, pose, st) = (pose, next, s);
        }
        total
    };
    let carried = |w: &prior::walking::WalkingModel| sideways(w, &crab[20..28]) - sideways(w, &walk[20..28]);
    let expected = |rho: f32| (1..=30).map(|k| 0.02 * rho.powi(k)).sum::<f32>();
    let k = body::Dof::RootTz as usize;
    let world = carried(&w);
    let want_world = expected(w.rho[k]);
    w.ground_unseen = true;
    let unseen = carried(&w);
    let want_unseen = expected(w.step_persistence(k));
    eprintln!("sideways over 30 frames: {world:.3} m on the world's ground (persistence {want_world:.3}), {unseen:.3} unseen ({want_unseen:.3})");
    // The state fit takes a share of the sidestep into the curve's own, the
    // same share on either ground: the difference is the persistence's.
    assert!(want_unseen > 2.0 * want_world, "{want_unseen} against {want_world}");
    assert!(unseen > 2.0 * world, "{unseen} against {world}");
    let (got, want) = (unseen - world, want_unseen - want_world);
    assert!((got - want).abs() < 0.15 * want, "the unseen ground's extra {got} m against {want}");
}
