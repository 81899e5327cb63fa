//! The command line: summary lines and bad input (one-line error naming the
//! file, non-zero exit, no panic, no partial output).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sillywalk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sillywalk")).args(args).output().expect("runs")
}

fn asset(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap").join(p).to_string_lossy().into_owned()
}

/// A folder of the test's own: the tests run in parallel, and one checks
/// that a failed write left no temporary file beside its output.
fn tmpdir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sillywalk-cli-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn summary(out: &Output, prefix: &str) -> String {
    let s = String::from_utf8_lossy(&out.stdout);
    s.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no '{prefix}' line in:\n{s}")).to_string()
}

fn field(line: &str, key: &str) -> f64 {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key} in {line}"))
        .parse()
        .unwrap()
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
    let out_bvh = tmpdir("convert").join("conv.bvh");
    let o = sillywalk(&["mocap", "convert", &asset("cmu/01_01.amc"), "--out", out_bvh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = sillywalk(&["mocap", "info", out_bvh.to_str().unwrap()]);
    let l = summary(&back, "mocap:");
    assert_eq!(field(&l, "frames"), 2751.0);
    assert!(field(&l, "retarget_max_mm") < 1.0, "{l}");
}

/// A failure: non-zero exit, exactly one line on stderr that names `file`
/// and says `what`, no panic, and `out` not written.
fn assert_clean_failure(o: &Output, file: &str, what: &str, out: Option<&Path>) {
    assert!(!o.status.success());
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line of error, got:\n{err}");
    assert!(lines[0].contains(file), "error names {file}: {err}");
    assert!(lines[0].contains(what), "error says '{what}': {err}");
    assert!(!err.contains("panicked"));
    if let Some(p) = out {
        assert!(!p.exists(), "{} was written", p.display());
        let tmp_left = std::fs::read_dir(p.parent().unwrap())
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".tmp"));
        assert!(!tmp_left, "a temporary file was left behind");
    }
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
