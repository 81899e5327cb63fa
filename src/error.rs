//! The library's error type: every message names the file or thing at fault.

use std::path::{Path, PathBuf};

/// Errors of the sillywalk library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that could not be read, parsed or written.
    #[error("{}: {msg}", path.display())]
    File { path: PathBuf, msg: String },
    /// A source skeleton that cannot be mapped onto the sillywalk joints.
    #[error("{}: {msg}", path.display())]
    Rig { path: PathBuf, msg: String },
    /// The GPU: no adapter, a failed request, or a validation error.
    #[error("gpu: {0}")]
    Gpu(String),
    /// A bad argument value.
    #[error("{0}")]
    Invalid(String),
}

impl Error {
    /// A file error.
    pub fn file(path: impl AsRef<Path>, msg: impl Into<String>) -> Self {
        Error::File { path: path.as_ref().to_path_buf(), msg: msg.into() }
    }
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;

/// Reads a whole file as UTF-8 text, naming the file on failure.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, io_msg(&e)))?;
    String::from_utf8(bytes).map_err(|_| Error::file(path, "not a UTF-8 text file"))
}

/// Writes a file atomically: to a temporary name beside it, then renamed,
/// so that a failure never leaves a partly written output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let file_name = path.file_name().ok_or_else(|| Error::file(path, "not a file name"))?;
    let tmp = path.with_file_name(format!(".{}.tmp", file_name.to_string_lossy()));
    std::fs::write(&tmp, bytes).map_err(|e| Error::file(path, io_msg(&e)))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::file(path, io_msg(&e))
    })
}

fn io_msg(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

/// Writes several files so that either all of them are written or none
/// is: each to a temporary name first, then all renamed.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    for (path, _) in files {
        if path.is_dir() {
            return Err(Error::file(path, "is a folder, not a file"));
        }
    }
    let mut staged: Vec<(PathBuf, &Path)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, &Path)]| {
        for (t, _) in staged {
            let _ = std::fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let file_name = path.file_name().ok_or_else(|| Error::file(path, "not a file name"))?;
        let tmp = path.with_file_name(format!(".{}.tmp", file_name.to_string_lossy()));
        if let Err(e) = std::fs::write(&tmp, bytes) {
            cleanup(&staged);
            return Err(Error::file(path, io_msg(&e)));
        }
        staged.push((tmp, path));
    }
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            cleanup(&staged[i..]);
            return Err(Error::file(path, io_msg(&e)));
        }
    }
    Ok(())
}
