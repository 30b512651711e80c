//! Atomic file output: write to a temporary sibling, then rename over the target.

use std::ffi::OsString;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::VizError;

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// `<stem>.<ext>` without touching any dot already in the stem (`with_extension` would
/// replace e.g. the `.5` of `run_0.5`).
pub(crate) fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// A unique hidden temporary path in the same directory as `target` (so the final rename
/// stays on one file system and is atomic). `keep_ext` is appended last because some
/// encoders (the PNG writer) pick the format from the extension.
pub(crate) fn temp_path_for(target: &Path, keep_ext: Option<&str>) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tmp = format!(".{name}.tmp-{}-{n}", std::process::id());
    if let Some(ext) = keep_ext {
        tmp.push('.');
        tmp.push_str(ext);
    }
    match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Fails early, with the directory named, if the parent directory of `target` does not exist.
pub(crate) fn check_parent(target: &Path) -> Result<(), VizError> {
    if let Some(dir) = target.parent()
        && !dir.as_os_str().is_empty()
        && !dir.is_dir()
    {
        return Err(VizError::Io {
            path: dir.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "directory does not exist"),
        });
    }
    Ok(())
}

/// Renames `tmp` over `target`; on failure removes `tmp` and reports `target`.
pub(crate) fn commit(tmp: &Path, target: &Path) -> Result<(), VizError> {
    fs::rename(tmp, target).map_err(|source| {
        let _ = fs::remove_file(tmp);
        VizError::Io {
            path: target.to_path_buf(),
            source,
        }
    })
}

/// Writes `bytes` to `target` atomically.
pub(crate) fn atomic_write(target: &Path, bytes: &[u8]) -> Result<(), VizError> {
    check_parent(target)?;
    let tmp = temp_path_for(target, None);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(source) = result {
        let _ = fs::remove_file(&tmp);
        return Err(VizError::Io {
            path: target.to_path_buf(),
            source,
        });
    }
    commit(&tmp, target)
}
