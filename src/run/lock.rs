//! One run at a time per output folder: an OS file lock (`flock`) per folder a run writes (the
//! report folder, each platform's output and cost-table folders), held until the run ends. A
//! second run into a folder that is being written is refused, naming the first run's process;
//! a killed run's locks go with its process, so none is ever stale. The lock files live in the
//! system's temporary folder (`locomap-locks/`, one per folder, named by a hash of its absolute
//! path), so the output folders hold only outputs.

use crate::error::{Error, Result};
use sha2::{Digest, Sha256};
use std::fs::{File, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Component, Path, PathBuf};

/// A held lock on an output folder; released when dropped (or when the process ends).
#[derive(Debug)]
pub(crate) struct FolderLock {
    _file: File,
}

/// `dir` made absolute with `.` and `..` taken out lexically (the folder need not exist yet).
fn normalised(dir: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(dir).map_err(|e| Error::io(dir, e))?;
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    Ok(out)
}

/// The lock file of output folder `dir`.
pub(crate) fn lock_file_of(dir: &Path) -> Result<PathBuf> {
    let key = normalised(dir)?;
    let hash = Sha256::digest(key.to_string_lossy().as_bytes());
    let name: String = hash[..12].iter().map(|b| format!("{b:02x}")).collect();
    Ok(std::env::temp_dir()
        .join("locomap-locks")
        .join(format!("{name}.lock")))
}

/// Locks output folder `dir` for this process, or refuses when another run holds it.
pub(crate) fn lock_folder(dir: &Path) -> Result<FolderLock> {
    let path = lock_file_of(dir)?;
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    let mut file = File::options()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| Error::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let pid = holder
                .lines()
                .find_map(|l| l.strip_prefix("pid "))
                .map_or_else(|| "another process".to_string(), |p| format!("process {p}"));
            return Err(Error::Invalid(format!(
                "{} is being written by another locomap run ({pid}; lock {}); wait for it to \
                 finish, or write elsewhere (run --out DIR)",
                dir.display(),
                path.display()
            )));
        }
        Err(TryLockError::Error(e)) => return Err(Error::io(&path, e)),
    }
    // Name this run for a second one to report; the content is informative only.
    let _ = file.set_len(0);
    let _ = file.rewind();
    let _ = writeln!(
        file,
        "pid {}\nfolder {}",
        std::process::id(),
        normalised(dir)?.display()
    );
    Ok(FolderLock { _file: file })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_folder_is_refused_and_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = lock_folder(&out).unwrap();
        // The same folder spelled another way is the same lock.
        let err = lock_folder(&dir.path().join("x/../out/."))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("being written by another locomap run"),
            "{err}"
        );
        assert!(
            err.contains(&format!("process {}", std::process::id())),
            "{err}"
        );
        // Another folder is not blocked.
        let _other = lock_folder(&dir.path().join("elsewhere")).unwrap();
        drop(first);
        let _again = lock_folder(&out).unwrap();
    }
}
