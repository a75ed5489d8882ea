//! Outputs all or nothing: files are written whole under a partial name
//! (`summary.json.partial`) and given their final names together once
//! every one is complete, so a run that fails or is killed never leaves a
//! file that looks finished.

use std::path::{Path, PathBuf};

/// Writes via a temporary name and a rename, so a crash never leaves a
/// half-written file under the final name.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    write_atomic_bytes(path, text.as_bytes())
}

/// [`write_atomic`] for bytes.
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = write_partial_bytes(path, bytes)?;
    commit_outputs(&[(tmp, path.to_path_buf())])
}

/// `path` with `.partial` after its whole name (`summary.json.partial`).
pub fn partial_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `text` whole under `path`'s partial name and returns that name.
pub fn write_partial(path: &Path, text: &str) -> Result<PathBuf, String> {
    write_partial_bytes(path, text.as_bytes())
}

fn write_partial_bytes(path: &Path, bytes: &[u8]) -> Result<PathBuf, String> {
    let tmp = partial_name(path);
    write_fresh(&tmp, bytes).and_then(|f| f.sync_all()).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    Ok(tmp)
}

/// `bytes` as a new file at `path` ([`create_fresh`]: never through a
/// link planted there), returned open (to sync it, where that is wanted).
pub fn write_fresh(path: &Path, bytes: &[u8]) -> std::io::Result<std::fs::File> {
    let mut f = create_fresh(path)?;
    std::io::Write::write_all(&mut f, bytes)?;
    Ok(f)
}

/// A new, empty file at `path`, never through a link: whatever stands at
/// `path` (a stale partial file, or a symlink planted there to send the
/// output elsewhere) is removed first, and the file is created exclusively
/// (`O_CREAT | O_EXCL`, which does not follow a symlink), so an entry that
/// appears in between is an error rather than a redirection.
pub fn create_fresh(path: &Path) -> std::io::Result<std::fs::File> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => {
            return Err(std::io::Error::new(std::io::ErrorKind::AlreadyExists, "a folder stands at that name"));
        }
        Ok(_) => std::fs::remove_file(path)?,
        Err(_) => {}
    }
    std::fs::OpenOptions::new().write(true).create_new(true).open(path)
}

/// Gives complete outputs their final names, all of them in one go once
/// every one is written: a run that fails before this leaves none of them
/// under a final name.
pub fn commit_outputs(files: &[(PathBuf, PathBuf)]) -> Result<(), String> {
    for (k, (partial, target)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(partial, target) {
            // Those already renamed go back to their partial names.
            for (p, t) in files[..k].iter().rev() {
                let _ = std::fs::rename(t, p);
            }
            return Err(format!("cannot rename {} to {}: {e}", partial.display(), target.display()));
        }
    }
    Ok(())
}
