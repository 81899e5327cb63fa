//! Helpers the integration tests share: the binary, temporary folders, the
//! one-line-error check, deterministic mutations of a file's text.
#![allow(dead_code)] // each test file uses its own part of these helpers

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `sillywalk` binary.
pub fn sillywalk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sillywalk")).args(args).output().expect("runs")
}

/// A bundled motion file's path.
pub fn asset(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/mocap").join(p).to_string_lossy().into_owned()
}

/// A fresh folder of the test's own (the tests run in parallel), removed
/// again when dropped — unless the test is failing, so that what it wrote
/// can be looked at.
pub fn tmpdir(test: &str) -> TmpDir {
    let d = std::env::temp_dir().join(format!("sillywalk-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TmpDir(d)
}

/// A test's temporary folder ([`tmpdir`]): a path, removed on drop.
pub struct TmpDir(PathBuf);

impl std::ops::Deref for TmpDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TmpDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TmpDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A failure: exit status 1, exactly one line on stderr that names `file`
/// and says `what`, no panic, and `out` not written (no temporary left).
pub fn assert_clean_failure(o: &Output, file: &str, what: &str, out: Option<&Path>) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "exit status 1, got {:?}: {err}", o.status.code());
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line of error, got:\n{err}");
    assert!(lines[0].starts_with("error: "), "{err}");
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

/// The summary line: the last line of stdout, `name: key=value …`, and the only line of that form.
pub fn summary_line(o: &Output, name: &str) -> String {
    let s = String::from_utf8_lossy(&o.stdout);
    let is_summary = |l: &str| {
        l.split_once(": ").is_some_and(|(n, rest)| {
            !n.is_empty()
                && n.bytes().all(|b| b.is_ascii_lowercase() || b == b'_')
                && !rest.is_empty()
                && rest.split(' ').all(|kv| kv.contains('=') || kv.ends_with('"'))
        })
    };
    let lines: Vec<&str> = s.lines().filter(|l| is_summary(l)).collect();
    assert_eq!(lines.len(), 1, "exactly one summary line in:\n{s}");
    let last = s.lines().last().unwrap_or("");
    assert_eq!(last, lines[0], "the summary line is the last line of:\n{s}");
    assert!(last.starts_with(&format!("{name}: ")), "'{name}:' summary, got {last}");
    last.to_string()
}

/// A `key=value` figure of a summary line.
pub fn field(line: &str, key: &str) -> f64 {
    line.split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key} in {line}"))
        .parse()
        .unwrap()
}

/// Deterministic mutations of a text file, each with a name: truncations,
/// byte flips, numbers replaced by NaN / inf / huge / negative / zero,
/// keys removed, array entries dropped. At most `per_kind` of each kind,
/// spread over the text.
pub fn mutations(text: &str, per_kind: usize) -> Vec<(String, Vec<u8>)> {
    let b = text.as_bytes();
    let mut out: Vec<(String, Vec<u8>)> = Vec::new();
    let spread = |n: usize| -> Vec<usize> { (1..=per_kind).map(|i| i * n / (per_kind + 1)).collect() };
    for at in spread(b.len()) {
        out.push((format!("truncated at {at}"), b[..at].to_vec()));
    }
    for at in spread(b.len()) {
        let mut m = b.to_vec();
        m[at] ^= 0x5a;
        out.push((format!("byte {at} flipped"), m));
    }
    // Numbers: maximal runs of digits, '.', '-', 'e', '+' that parse.
    let mut numbers = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"-.eE+".contains(&b[i])) {
                i += 1;
            }
            if text[s..i].parse::<f64>().is_ok() && (s == 0 || !b[s - 1].is_ascii_alphabetic()) {
                numbers.push((s, i));
            }
        } else {
            i += 1;
        }
    }
    let replacements = ["NaN", "1e39", "-1e308", "1e30", "-1", "0", "18446744073709551615", "3.4e38"];
    for (k, idx) in spread(numbers.len()).into_iter().enumerate() {
        let Some(&(s, e)) = numbers.get(idx) else { continue };
        for r in replacements.iter().skip(k % 2).step_by(2) {
            let mut m = b[..s].to_vec();
            m.extend_from_slice(r.as_bytes());
            m.extend_from_slice(&b[e..]);
            out.push((format!("number at {s} replaced by {r}"), m));
        }
    }
    // JSON keys removed ("key": value up to the next comma at the same depth, roughly), and array entries dropped.
    let keys: Vec<usize> = text.match_indices("\":").map(|(i, _)| i).collect();
    for idx in spread(keys.len()) {
        let Some(&colon) = keys.get(idx) else { continue };
        let Some(start) = text[..colon].rfind('"') else { continue };
        let end = text[colon..].find(',').map(|e| colon + e + 1).unwrap_or(text.len());
        let mut m = b[..start].to_vec();
        m.extend_from_slice(&b[end..]);
        out.push((format!("key at {start} removed"), m));
    }
    let commas: Vec<usize> = text.match_indices(',').map(|(i, _)| i).collect();
    for idx in spread(commas.len()) {
        let Some(&c) = commas.get(idx) else { continue };
        let next = text[c + 1..].find([',', ']', '}']).map(|e| c + 1 + e).unwrap_or(text.len());
        let mut m = b[..c].to_vec();
        m.extend_from_slice(&b[next..]);
        out.push((format!("array entry after {c} dropped"), m));
    }
    out
}

/// Deterministic values in [−1, 1] (xorshift from `seed`), for random tensors.
pub fn random_values(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2001) as f32 / 1000.0 - 1.0
        })
        .collect()
}
