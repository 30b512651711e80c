//! Atomic file output, the one mechanism of the workspace: a [`tempfile::NamedTempFile`] in the
//! target's own folder (so that the final rename stays on one file system and is atomic), persisted
//! over the target only once it is complete. A failed or interrupted write leaves the old target
//! untouched, and the temporary file is removed when it is dropped.

use std::ffi::OsString;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::VizError;

/// `<stem>.<ext>` without touching any dot already in the stem (`with_extension` would
/// replace e.g. the `.5` of `run_0.5`).
pub(crate) fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn io_error(path: &Path, source: std::io::Error) -> VizError {
    VizError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The folder `target` lives in (`.` for a bare file name).
fn parent_dir(target: &Path) -> &Path {
    match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Fails early, with the directory named, if the parent directory of `target` does not exist.
pub(crate) fn check_parent(target: &Path) -> Result<(), VizError> {
    let dir = parent_dir(target);
    if !dir.is_dir() {
        return Err(io_error(
            dir,
            std::io::Error::new(std::io::ErrorKind::NotFound, "directory does not exist"),
        ));
    }
    Ok(())
}

/// A hidden temporary file beside `target`, named after it, ending in `suffix` (some encoders,
/// such as the PNG writer, pick the format from the extension). It is deleted when dropped unless
/// [`persist`]ed.
pub fn temp_beside(target: &Path, suffix: &str) -> Result<NamedTempFile, VizError> {
    check_parent(target)?;
    let name = target
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(suffix);
    // Created as an ordinary file would be (0666 less the umask), not private: the rename keeps
    // the mode, and results on a shared file system should be as readable as the user intends.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(parent_dir(target))
        .map_err(|e| io_error(target, e))
}

/// Syncs `tmp` to disk and renames it over `target`; on failure the temporary file is removed
/// and `target` is left as it was.
pub fn persist(tmp: NamedTempFile, target: &Path) -> Result<(), VizError> {
    tmp.as_file().sync_all().map_err(|e| io_error(target, e))?;
    tmp.persist(target).map_err(|e| io_error(target, e.error))?;
    Ok(())
}

/// Writes `bytes` to `target` atomically.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<(), VizError> {
    let mut tmp = temp_beside(target, ".tmp")?;
    tmp.write_all(bytes).map_err(|e| io_error(target, e))?;
    persist(tmp, target)
}

/// A file written piece by piece that appears at its target only on [`AtomicFile::finish`];
/// dropped unfinished, it disappears and the target keeps its old contents.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    out: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts writing `target` (its folder must exist).
    pub fn create(target: &Path) -> Result<Self, VizError> {
        Ok(Self {
            target: target.to_path_buf(),
            out: BufWriter::new(temp_beside(target, ".tmp")?),
        })
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Appends `s`.
    pub fn write_str(&mut self, s: &str) -> Result<(), VizError> {
        self.out
            .write_all(s.as_bytes())
            .map_err(|e| io_error(&self.target, e))
    }

    /// Flushes, syncs and renames the file over its target; returns the target.
    pub fn finish(self) -> Result<PathBuf, VizError> {
        let tmp = self
            .out
            .into_inner()
            .map_err(|e| io_error(&self.target, e.into_error()))?;
        persist(tmp, &self.target)?;
        Ok(self.target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unfinished_file_leaves_the_old_target_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.txt");
        write_atomic(&target, b"good").unwrap();
        {
            let mut f = AtomicFile::create(&target).unwrap();
            f.write_str("partial").unwrap();
        }
        assert_eq!(std::fs::read(&target).unwrap(), b"good");
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_str("new").unwrap();
        assert_eq!(f.finish().unwrap(), target);
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the target remains: {names:?}");
    }

    #[test]
    fn missing_folder_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("nope").join("out.txt");
        let err = write_atomic(&target, b"x").unwrap_err().to_string();
        assert!(err.contains("nope"), "{err}");
    }
}
