//! Staging folders: a run writes into hidden folders beside its final places and moves the
//! files in only when everything succeeded, so a failed run leaves earlier outputs untouched.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Output folders filled in staging folders beside them and moved into place by [`commit`].
/// Dropped without a commit, it removes the staging folders and any parent it created.
///
/// [`commit`]: Staging::commit
#[derive(Default)]
pub struct Staging {
    dirs: Vec<(tempfile::TempDir, PathBuf)>,
    created: Vec<PathBuf>,
}

impl Staging {
    /// A fresh staging folder whose files will end up in `final_dir`.
    pub fn stage(&mut self, final_dir: &Path) -> Result<PathBuf> {
        let parent = match final_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut missing = Vec::new();
        let mut p = parent.as_path();
        while !p.exists() {
            missing.push(p.to_path_buf());
            match p.parent() {
                Some(q) if !q.as_os_str().is_empty() => p = q,
                _ => break,
            }
        }
        for m in missing.into_iter().rev() {
            std::fs::create_dir(&m).map_err(|e| Error::io(&m, e))?;
            self.created.push(m);
        }
        let name = final_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let dir = tempfile::Builder::new()
            .prefix(&format!(".{name}.partial-"))
            .tempdir_in(&parent)
            .map_err(|e| Error::io(&parent, e))?;
        let path = dir.path().to_path_buf();
        self.dirs.push((dir, final_dir.to_path_buf()));
        Ok(path)
    }

    /// Moves every staged file into its final folder (each move atomic; files of earlier runs
    /// that this run did not produce stay).
    pub fn commit(mut self) -> Result<()> {
        for (dir, final_dir) in &self.dirs {
            std::fs::create_dir_all(final_dir).map_err(|e| Error::io(final_dir, e))?;
            let entries = std::fs::read_dir(dir.path()).map_err(|e| Error::io(dir.path(), e))?;
            let mut names: Vec<_> = entries
                .map(|e| e.map(|e| e.file_name()))
                .collect::<std::io::Result<_>>()
                .map_err(|e| Error::io(dir.path(), e))?;
            names.sort();
            for n in names {
                let to = final_dir.join(&n);
                std::fs::rename(dir.path().join(&n), &to).map_err(|e| Error::io(&to, e))?;
            }
        }
        self.created.clear();
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        self.dirs.clear();
        for d in self.created.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}
