//! Output folders under faults: a second run, a full or read-only disk, a run killed in its commit.

use super::*;

/// Two runs at once into the same folder: the second is refused at once, naming the first's
/// process; the first finishes as if alone, and its locks go with it (a third run succeeds).
#[test]
fn a_second_run_into_a_folder_being_written_is_refused_naming_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    let out_dir = dir.path().join("result");
    let mut first = locomap()
        .args(["-q", "run", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out_dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first takes its locks as soon as its configs are read and runs for seconds.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let second = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains("being written by another locomap run")
            && err.contains(&format!("process {}", first.id())),
        "{err}"
    );
    let status = first.wait().unwrap();
    assert!(status.success(), "the first run failed");
    let third = run(&cfg, &out_dir);
    assert!(
        third.status.success(),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
}

/// A tmpfs of `size` mounted at `dir` for a fault test, unmounted when dropped; `None` (the
/// test is skipped, and says so) when this machine does not let the test mount (EPERM).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .ok()?;
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains("ermission") || err.contains("not permitted") || err.contains("root"),
                "mount failed for another reason than EPERM: {err}"
            );
            eprintln!("skipped: mounting a tmpfs is not permitted here ({err})");
            return None;
        }
        Some(Tmpfs(dir.to_path_buf()))
    }

    fn remount_read_only(&self) {
        let st = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(st.success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A disk that fills up during a run: exit 4 naming the file that could not be written, the
/// previous run's outputs exactly as they were, no staging folder left behind; then a
/// read-only output folder: a clear error, again nothing lost.
#[test]
fn a_full_disk_or_a_read_only_folder_fails_cleanly_and_keeps_the_previous_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    // One run writes about 16 MB: room for it, not for a second one staged beside it.
    let Some(disk) = Tmpfs::mount(&dir.path().join("disk"), "24m") else {
        return;
    };
    let out_dir = disk.0.join("result");
    let first = run(&cfg, &out_dir);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = tree(&disk.0);

    let full = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(4), "{err}");
    assert!(
        err.contains(&disk.0.display().to_string()),
        "names the file: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        before == tree(&disk.0),
        "the previous outputs changed, or staging was left behind"
    );

    disk.remount_read_only();
    let ro = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&ro.stderr);
    assert_eq!(ro.status.code(), Some(4), "{err}");
    assert!(err.contains("result") && !err.contains("panicked"), "{err}");
    assert!(before == tree(&disk.0), "a read-only folder changed");
}

/// The files directly in `dir` (relative name → bytes), staging folders and subfolders left out.
fn folder_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// `locomap run` killed after each step of its commit (`LOCOMAP_ABORT_AFTER_COMMIT_STEPS=k`;
/// one platform: its table folder, its output folder and the report folder, then the removal
/// of the old folders): every folder holds exactly the previous run's files or the new run's,
/// and the next run succeeds, leaving the new run's files and no staging folder.
#[test]
fn a_run_killed_inside_its_commit_leaves_each_folder_one_runs_files() {
    let dir = tempfile::tempdir().unwrap();
    // One platform (tracked); the earlier run had only its first recording, so every folder's
    // files differ between the two.
    let one = |t: String| t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].to_string();
    let new_cfg = run_config(dir.path(), one);
    let text = std::fs::read_to_string(&new_cfg).unwrap();
    let route2 = text
        .find("[[platform.recording]]\nname = \"route2\"")
        .unwrap();
    let end = route2 + text[route2..].find("\n\n").unwrap() + 2;
    let old_cfg = dir.path().join("old.toml");
    std::fs::write(&old_cfg, format!("{}{}", &text[..route2], &text[end..])).unwrap();
    // Each case in its own folder, always `--out result` from there, so the reports (which
    // name their folders) of all cases are comparable byte for byte.
    let run_in = |base: &Path, cfg: &Path, abort: Option<u64>| {
        std::fs::create_dir_all(base).unwrap();
        let mut c = locomap();
        c.current_dir(base)
            .args(["run", "--config"])
            .arg(cfg)
            .args(["--out", "result"]);
        if let Some(k) = abort {
            c.env("LOCOMAP_ABORT_AFTER_COMMIT_STEPS", k.to_string());
        }
        c.output().unwrap()
    };
    let folders = ["", "tracked", "cost_tables/tracked"];
    let files_of = |base: &Path| -> Vec<BTreeMap<String, Vec<u8>>> {
        folders
            .iter()
            .map(|f| folder_files(&base.join("result").join(f)))
            .collect()
    };
    let reference = |cfg: &Path, name: &str| {
        let base = dir.path().join(name);
        let r = run_in(&base, cfg, None);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        files_of(&base)
    };
    let (old, new) = (reference(&old_cfg, "old"), reference(&new_cfg, "new"));
    assert!((0..3).all(|j| old[j] != new[j]));
    for k in 0..=4 {
        let base = dir.path().join(format!("k{k}"));
        assert!(run_in(&base, &old_cfg, None).status.success());
        let killed = run_in(&base, &new_cfg, Some(k));
        assert!(!killed.status.success(), "k = {k}: not killed");
        for (j, (got, f)) in files_of(&base).into_iter().zip(folders).enumerate() {
            assert!(
                got == old[j] || got == new[j],
                "k = {k}, folder `{f}`: neither the old nor the new run's files ({:?})",
                got.keys().collect::<Vec<_>>()
            );
        }
        if k == 2 || k == 4 {
            assert!(run_in(&base, &new_cfg, None).status.success(), "k = {k}");
            assert!(files_of(&base) == new, "k = {k}: after the next run");
            let stale: Vec<PathBuf> = tree(&base)
                .into_keys()
                .filter(|p| p.to_string_lossy().contains(".partial-"))
                .collect();
            assert!(stale.is_empty(), "k = {k}: {stale:?}");
        }
    }
}
