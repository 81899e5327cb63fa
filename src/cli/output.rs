//! What the command prints: a `Printer` (quiet, progress bars, detail
//! lines) and the one summary line every command ends with.

use std::fmt::Display;

/// Where a command's output goes. With `quiet`, only the summary line (and
/// errors) are printed; progress bars draw only when stderr is a terminal.
/// Notes wait until the command has work to show (a progress bar, a line,
/// a warning) or succeeds, so that a command that fails while setting up
/// prints its one error line and nothing else.
#[derive(Debug, Default)]
pub struct Printer {
    pub quiet: bool,
    pending: std::cell::RefCell<Vec<String>>,
}

impl Printer {
    pub fn new(quiet: bool) -> Printer {
        Printer { quiet, pending: Default::default() }
    }

    /// Prints the notes held back so far.
    pub fn flush(&self) {
        for n in self.pending.borrow_mut().drain(..) {
            eprintln!("{n}");
        }
    }

    /// A line of the command's product on stdout (a table row), not printed with `--quiet`.
    pub fn line(&self, s: impl Display) {
        if !self.quiet {
            self.flush();
            println!("{s}");
        }
    }

    /// A line of commentary on stderr (what is being done, a fallback taken), not printed with `--quiet`.
    pub fn note(&self, s: impl Display) {
        if !self.quiet {
            self.pending.borrow_mut().push(s.to_string());
        }
    }

    /// A warning on stderr, printed even with `--quiet`.
    pub fn warn(&self, s: impl Display) {
        self.flush();
        eprintln!("{s}");
    }

    /// A progress bar of `n` steps labelled `what` (hidden with `--quiet`).
    pub fn progress(&self, n: u64, what: &str) -> indicatif::ProgressBar {
        self.flush();
        if self.quiet {
            return indicatif::ProgressBar::hidden();
        }
        // indicatif draws only when stderr is a terminal.
        let pb = indicatif::ProgressBar::new(n);
        pb.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{what} {{bar:40}} {{pos}}/{{len}} {{per_sec}} eta {{eta}}"
            ))
            .expect("a valid template"),
        );
        pb
    }
}

/// The summary line of DESIGN.md: the command's name, a colon, then
/// `key=value` pairs. Commands return it and `main` prints it last, so there
/// is exactly one and nothing follows it.
#[derive(Debug, Clone)]
pub struct Summary {
    name: &'static str,
    pairs: Vec<(&'static str, String)>,
    not_finite: Vec<&'static str>,
}

impl Summary {
    /// A summary line for command `name`.
    pub fn new(name: &'static str) -> Summary {
        Summary { name, pairs: Vec::new(), not_finite: Vec::new() }
    }

    fn push(mut self, key: &'static str, value: String) -> Summary {
        debug_assert!(key.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'), "key {key}");
        self.pairs.push((key, value));
        self
    }

    /// An integer or word value (a word with spaces or quotes is quoted).
    pub fn val(self, key: &'static str, v: impl Display) -> Summary {
        let s = v.to_string();
        let needs_quotes = s.is_empty() || s.chars().any(|c| c.is_whitespace() || c == '"' || c.is_control());
        let s = if needs_quotes { format!("{s:?}") } else { s };
        self.push(key, s)
    }

    /// A path value (quoted when it holds spaces or control characters).
    pub fn path(self, key: &'static str, p: &std::path::Path) -> Summary {
        self.val(key, p.display())
    }

    /// A measured number with `digits` decimals; a non-finite one makes the
    /// command fail (`finish`) rather than print a figure that is no figure.
    pub fn num(mut self, key: &'static str, v: impl Into<f64>, digits: usize) -> Summary {
        let v = v.into();
        if !v.is_finite() {
            self.not_finite.push(key);
        }
        self.push(key, format!("{v:.digits$}"))
    }

    /// A number in scientific notation with `digits` decimals.
    pub fn sci(mut self, key: &'static str, v: impl Into<f64>, digits: usize) -> Summary {
        let v = v.into();
        if !v.is_finite() {
            self.not_finite.push(key);
        }
        self.push(key, format!("{v:.digits$e}"))
    }

    /// A number that may be absent (a path not run): `none` then.
    pub fn opt_num(self, key: &'static str, v: Option<f64>, digits: usize) -> Summary {
        match v {
            Some(v) => self.num(key, v, digits),
            None => self.push(key, "none".into()),
        }
    }

    /// The finished line, or an error naming the figures that are not finite.
    pub fn finish(&self) -> anyhow::Result<String> {
        if !self.not_finite.is_empty() {
            anyhow::bail!("{}: the result is not a finite number ({})", self.name, self.not_finite.join(", "));
        }
        let kv: Vec<String> = self.pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        Ok(format!("{}: {}", self.name, kv.join(" ")))
    }
}
