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

    /// Moves every staged file into its final folder (each move atomic), then removes the files
    /// of earlier runs that belong to a numbered or named family this run writes but did not
    /// write this time ([`is_generated`]: a validation figure of a segment that no longer exists,
    /// the files of a route no longer in the config). Other files stay.
    pub fn commit(mut self) -> Result<()> {
        for (dir, final_dir) in &self.dirs {
            std::fs::create_dir_all(final_dir).map_err(|e| Error::io(final_dir, e))?;
            let entries = std::fs::read_dir(dir.path()).map_err(|e| Error::io(dir.path(), e))?;
            let mut names: Vec<_> = entries
                .map(|e| e.map(|e| e.file_name()))
                .collect::<std::io::Result<_>>()
                .map_err(|e| Error::io(dir.path(), e))?;
            names.sort();
            for n in &names {
                let to = final_dir.join(n);
                std::fs::rename(dir.path().join(n), &to).map_err(|e| Error::io(&to, e))?;
            }
            let existing = std::fs::read_dir(final_dir).map_err(|e| Error::io(final_dir, e))?;
            for e in existing.flatten() {
                let n = e.file_name();
                if is_generated(&n.to_string_lossy()) && !names.contains(&n) {
                    let p = e.path();
                    std::fs::remove_file(&p).map_err(|err| Error::io(&p, err))?;
                }
            }
        }
        self.created.clear();
        Ok(())
    }
}

/// Whether `name` is one of the families of files a run writes per segment or per route:
/// `validation_<k>.png`, `route_<name>.geojson`, `route_<name>_blocked.png` (no route),
/// `routes_<name>.csv`, `routes_<name>.png`, and `turn_costs.csv` (written only when the table
/// has turn costs).
pub fn is_generated(name: &str) -> bool {
    let numbered = name
        .strip_prefix("validation_")
        .and_then(|r| r.strip_suffix(".png"))
        .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()));
    let route = (name.starts_with("route_")
        && (name.ends_with(".geojson") || name.ends_with("_blocked.png")))
        || (name.starts_with("routes_") && (name.ends_with(".csv") || name.ends_with(".png")));
    numbered || route || name == "turn_costs.csv"
}

impl Drop for Staging {
    fn drop(&mut self) {
        self.dirs.clear();
        for d in self.created.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run that writes fewer validation figures than the last one leaves none of the old ones
    /// behind; files it does not generate stay.
    #[test]
    fn commit_removes_stale_generated_files_only() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("tables");
        std::fs::create_dir_all(&out).unwrap();
        for f in [
            "validation_1.png",
            "validation_7.png",
            "routes_old.csv",
            "notes.txt",
        ] {
            std::fs::write(out.join(f), "old").unwrap();
        }
        let mut s = Staging::default();
        let dir = s.stage(&out).unwrap();
        std::fs::write(dir.join("validation_1.png"), "new").unwrap();
        std::fs::write(dir.join("cost_table.csv"), "new").unwrap();
        s.commit().unwrap();
        let mut left: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["cost_table.csv", "notes.txt", "validation_1.png"]);
        assert_eq!(
            std::fs::read_to_string(out.join("validation_1.png")).unwrap(),
            "new"
        );
        assert!(is_generated("validation_12.png") && !is_generated("validation_x.png"));
        assert!(is_generated("route_a-to-b_blocked.png") && !is_generated("route_notes.png"));
    }
}
