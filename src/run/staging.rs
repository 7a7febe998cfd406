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

    /// Puts every staged folder in place of its final folder, one atomic exchange per folder
    /// (deepest first), so at any moment each final folder holds exactly one run's files: the
    /// previous run's or this one's. Before its exchange a staged folder receives, as hard
    /// links, everything of the final folder that this run does not write and that is not
    /// locomap's from an earlier run (a user's notes, subfolders such as the platform folders
    /// inside the report folder, already exchanged), and a manifest (`.locomap-manifest.json`)
    /// naming the files this run wrote. Files an earlier run wrote (its manifest lists them, or,
    /// in a folder without one, the families of [`is_generated`]) and this run did not are
    /// left behind with the old folder, which is removed after the exchange.
    pub fn commit(mut self) -> Result<()> {
        let mut dirs = std::mem::take(&mut self.dirs);
        dirs.sort_by_key(|(_, f)| std::cmp::Reverse(f.components().count()));
        let mut steps = Steps::from_env();
        for (dir, final_dir) in &dirs {
            let stage = dir.path();
            let written = file_names(stage)?;
            if final_dir.exists() {
                let earlier = read_manifest(final_dir);
                for n in file_names(final_dir)? {
                    let name = n.to_string_lossy();
                    let locomaps = match &earlier {
                        Some(m) => m.contains(&name.to_string()),
                        None => is_generated(&name),
                    };
                    if written.contains(&n)
                        || locomaps
                        || is_staging_name(&name)
                        || name == MANIFEST
                    {
                        continue;
                    }
                    link_tree(&final_dir.join(&n), &stage.join(&n))?;
                }
            }
            let manifest = serde_json::json!({
                "written_by": format!("locomap {}", env!("CARGO_PKG_VERSION")),
                "files": written.iter().map(|n| n.to_string_lossy()).collect::<Vec<_>>(),
            });
            crate::io::write_atomic(&stage.join(MANIFEST), format!("{manifest:#}\n").as_bytes())?;
            exchange(stage, final_dir)?;
            steps.step();
        }
        // The old folders now sit at the staging paths: the TempDirs remove them.
        drop(dirs);
        steps.step();
        self.created.clear();
        Ok(())
    }
}

/// The manifest a commit writes into each output folder: the files that run wrote.
pub(crate) const MANIFEST: &str = ".locomap-manifest.json";

/// Whether `name` is a staging folder's (`.<name>.partial-…`).
fn is_staging_name(name: &str) -> bool {
    name.starts_with('.') && name.contains(".partial-")
}

/// The names in a folder but the manifest, sorted.
fn file_names(dir: &Path) -> Result<Vec<std::ffi::OsString>> {
    let mut names = file_names_all(dir)?;
    names.retain(|n| n != MANIFEST);
    Ok(names)
}

/// The files an earlier run's manifest lists, if the folder has a readable one.
fn read_manifest(dir: &Path) -> Option<Vec<String>> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(
        v.get("files")?
            .as_array()?
            .iter()
            .filter_map(|f| f.as_str().map(str::to_string))
            .collect(),
    )
}

/// `from` recreated at `to` as hard links (folders made, files linked; no data copied).
fn link_tree(from: &Path, to: &Path) -> Result<()> {
    let meta = std::fs::symlink_metadata(from).map_err(|e| Error::io(from, e))?;
    if meta.is_dir() {
        std::fs::create_dir(to).map_err(|e| Error::io(to, e))?;
        for n in file_names_all(from)? {
            link_tree(&from.join(&n), &to.join(&n))?;
        }
        Ok(())
    } else if meta.file_type().is_symlink() {
        let target = std::fs::read_link(from).map_err(|e| Error::io(from, e))?;
        std::os::unix::fs::symlink(target, to).map_err(|e| Error::io(to, e))
    } else {
        std::fs::hard_link(from, to).map_err(|e| Error::io(to, e))
    }
}

/// Every name in a folder (the manifest included), sorted.
fn file_names_all(dir: &Path) -> Result<Vec<std::ffi::OsString>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut names: Vec<_> = entries
        .map(|e| e.map(|e| e.file_name()))
        .collect::<std::io::Result<_>>()
        .map_err(|e| Error::io(dir, e))?;
    names.sort();
    Ok(names)
}

/// Swaps `stage` and `final_dir` in one step (`renameat2(RENAME_EXCHANGE)`), or renames
/// `stage` to `final_dir` when there is none yet. On a file system without the exchange, two
/// renames (the final folder aside, the staged one in), which leave a moment without it.
fn exchange(stage: &Path, final_dir: &Path) -> Result<()> {
    if !final_dir.exists() {
        return std::fs::rename(stage, final_dir).map_err(|e| Error::io(final_dir, e));
    }
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).ok();
        if let (Some(a), Some(b)) = (c(stage), c(final_dir)) {
            // SAFETY: both are valid NUL-terminated paths; AT_FDCWD resolves them as given.
            let rc = unsafe {
                libc::renameat2(
                    libc::AT_FDCWD,
                    a.as_ptr(),
                    libc::AT_FDCWD,
                    b.as_ptr(),
                    libc::RENAME_EXCHANGE,
                )
            };
            if rc == 0 {
                return Ok(());
            }
            let err = std::io::Error::last_os_error();
            if !matches!(err.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS)) {
                return Err(Error::io(final_dir, err));
            }
        }
    }
    let mut aside = stage.as_os_str().to_owned();
    aside.push("-old");
    let aside = std::path::PathBuf::from(aside);
    std::fs::rename(final_dir, &aside).map_err(|e| Error::io(final_dir, e))?;
    std::fs::rename(stage, final_dir).map_err(|e| Error::io(final_dir, e))?;
    std::fs::rename(&aside, stage).map_err(|e| Error::io(stage, e))
}

/// The fault-test hook: with `LOCOMAP_ABORT_AFTER_COMMIT_STEPS=k` the process aborts after the
/// k-th step of a commit (each folder's exchange is a step, removing the old folders the
/// last; k = 0 aborts before the first), as a kill would.
struct Steps {
    limit: Option<u64>,
    done: u64,
}

impl Steps {
    fn from_env() -> Self {
        let s = Self {
            limit: std::env::var("LOCOMAP_ABORT_AFTER_COMMIT_STEPS")
                .ok()
                .and_then(|v| v.parse().ok()),
            done: 0,
        };
        if s.limit == Some(0) {
            std::process::abort();
        }
        s
    }

    fn step(&mut self) {
        self.done += 1;
        if self.limit == Some(self.done) {
            std::process::abort();
        }
    }
}

/// Removes the staging folders (`.<name>.partial-…`) that killed runs left beside `final_dir`:
/// only those of this folder, which the caller holds the lock of.
pub(crate) fn remove_stale(final_dir: &Path) -> Result<()> {
    let (Some(parent), Some(name)) = (final_dir.parent(), final_dir.file_name()) else {
        return Ok(());
    };
    let parent = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    let prefix = format!(".{}.partial-", name.to_string_lossy());
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(&prefix) {
            let p = e.path();
            std::fs::remove_dir_all(&p).map_err(|err| Error::io(&p, err))?;
        }
    }
    Ok(())
}

/// Whether `name` is one of the families of files a run writes per segment or per route:
/// `validation_<k>.png`, `route_<name>.geojson`, `route_<name>_blocked.png` (no route),
/// `routes_<name>.csv`, `routes_<name>.png`, `turn_costs.csv` (written only when the table
/// has turn costs) and `layers_sd.png` (only when a learned model filled it).
pub fn is_generated(name: &str) -> bool {
    let numbered = name
        .strip_prefix("validation_")
        .and_then(|r| r.strip_suffix(".png"))
        .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()));
    let route = (name.starts_with("route_")
        && (name.ends_with(".geojson") || name.ends_with("_blocked.png")))
        || (name.starts_with("routes_") && (name.ends_with(".csv") || name.ends_with(".png")));
    numbered || route || name == "turn_costs.csv" || name == "layers_sd.png"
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
    use std::collections::BTreeMap;

    /// One run's files per folder (name → content), relative to a root: the report folder
    /// `out`, a platform folder inside it `out/p`, and a table folder `tables/p`.
    fn run_files(new: bool) -> Vec<(&'static str, BTreeMap<String, String>)> {
        let v = if new { "new" } else { "old" };
        let files = |names: &[&str]| -> BTreeMap<String, String> {
            names
                .iter()
                .map(|n| (n.to_string(), v.to_string()))
                .collect()
        };
        if new {
            vec![
                ("out/p", files(&["a.csv", "validation_1.png"])),
                ("tables/p", files(&["cost_table.csv", "turn_costs.csv"])),
                ("out", files(&["report.html", "summary.json"])),
            ]
        } else {
            vec![
                (
                    "out/p",
                    files(&["a.csv", "validation_1.png", "validation_2.png"]),
                ),
                ("tables/p", files(&["cost_table.csv", "features.csv"])),
                (
                    "out",
                    files(&["report.html", "routes_x.csv", "summary.json"]),
                ),
            ]
        }
    }

    /// Stages and commits one run's files under `root` (removing stale staging folders first,
    /// as `run` does).
    fn commit_run(root: &Path, new: bool) {
        let mut s = Staging::default();
        for (dir, files) in run_files(new) {
            remove_stale(&root.join(dir)).unwrap();
            let stage = s.stage(&root.join(dir)).unwrap();
            for (n, c) in files {
                std::fs::write(stage.join(n), c).unwrap();
            }
        }
        s.commit().unwrap();
    }

    /// The regular files of a folder other than the manifest and the user's notes, and the
    /// manifest's list.
    fn folder_state(dir: &Path) -> (BTreeMap<String, String>, Vec<String>) {
        let mut files = BTreeMap::new();
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if e.path().is_file() && n != MANIFEST && n != "notes.txt" {
                files.insert(n, std::fs::read_to_string(e.path()).unwrap());
            }
        }
        let mut listed = read_manifest(dir).unwrap_or_default();
        listed.sort();
        (files, listed)
    }

    /// The child of [`a_commit_killed_after_any_step_leaves_one_runs_files_per_folder`]: commits
    /// the new run under `LOCOMAP_TEST_COMMIT_ROOT` (and aborts where the hook says).
    #[test]
    fn commit_child() {
        if let Ok(root) = std::env::var("LOCOMAP_TEST_COMMIT_ROOT") {
            commit_run(Path::new(&root), true);
        }
    }

    /// Killed after each step of its commit (three exchanges and the removal of the old
    /// folders), a run leaves every folder with exactly the previous run's files or its own, as
    /// its manifest lists them, the user's notes in place; the next run then succeeds, leaves no
    /// staging folder and no file of an earlier run.
    #[test]
    fn a_commit_killed_after_any_step_leaves_one_runs_files_per_folder() {
        let exe = std::env::current_exe().unwrap();
        let mut outcomes = std::collections::BTreeSet::new();
        for k in 0..=4u64 {
            let root = tempfile::tempdir().unwrap();
            commit_run(root.path(), false);
            for d in ["out", "out/p"] {
                std::fs::write(root.path().join(d).join("notes.txt"), "user").unwrap();
            }
            let status = std::process::Command::new(&exe)
                .args([
                    "--exact",
                    "run::staging::tests::commit_child",
                    "--test-threads",
                    "1",
                ])
                .env("LOCOMAP_TEST_COMMIT_ROOT", root.path())
                .env("LOCOMAP_ABORT_AFTER_COMMIT_STEPS", k.to_string())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()
                .unwrap();
            assert!(!status.success(), "k = {k}: the child was not killed");
            let mut which = Vec::new();
            for ((dir, old), (_, new)) in run_files(false).into_iter().zip(run_files(true)) {
                let (files, listed) = folder_state(&root.path().join(dir));
                let keys = |m: &BTreeMap<String, String>| m.keys().cloned().collect::<Vec<_>>();
                let is_old = files == old && listed == keys(&old);
                let is_new = files == new && listed == keys(&new);
                assert!(
                    is_old || is_new,
                    "k = {k}, {dir}: {files:?}, manifest {listed:?}"
                );
                which.push(if is_new { 'n' } else { 'o' });
                if dir != "tables/p" {
                    let notes = root.path().join(dir).join("notes.txt");
                    assert_eq!(std::fs::read_to_string(notes).unwrap(), "user", "k = {k}");
                }
            }
            outcomes.insert(which.into_iter().collect::<String>());
            commit_run(root.path(), true);
            for ((dir, new), _) in run_files(true).into_iter().zip(0..) {
                let (files, listed) = folder_state(&root.path().join(dir));
                assert_eq!(files, new, "k = {k}, {dir} after the next run");
                assert_eq!(listed, new.keys().cloned().collect::<Vec<_>>());
            }
            let stale: Vec<_> = walk(root.path())
                .into_iter()
                .filter(|p| p.to_string_lossy().contains(".partial-"))
                .collect();
            assert!(stale.is_empty(), "k = {k}: {stale:?}");
        }
        // Killed before, between and after the exchanges: every mix of old and new folders
        // (deepest first) was seen.
        assert_eq!(
            outcomes.into_iter().collect::<Vec<_>>(),
            ["nnn", "nno", "noo", "ooo"]
        );
    }

    /// Every path under `dir`.
    fn walk(dir: &Path) -> Vec<PathBuf> {
        let mut out = Vec::new();
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            out.push(e.path());
            if e.path().is_dir() {
                out.extend(walk(&e.path()));
            }
        }
        out
    }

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
        assert_eq!(
            left,
            [MANIFEST, "cost_table.csv", "notes.txt", "validation_1.png"]
        );
        assert_eq!(
            std::fs::read_to_string(out.join("validation_1.png")).unwrap(),
            "new"
        );
        assert!(is_generated("validation_12.png") && !is_generated("validation_x.png"));
        assert!(is_generated("route_a-to-b_blocked.png") && !is_generated("route_notes.png"));
    }
}
