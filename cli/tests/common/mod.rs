//! Helpers every CLI test binary shares (ripgrep's `tests/util.rs` is the model): the binary
//! and the repository root, running it and expecting success or an exit code, the demo maps
//! made once per test binary, GDAL's checksums, and the rule for a test whose engine is
//! missing on this machine.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// The repository root.
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The locomap binary under test.
pub const LOCOMAP: &str = env!("CARGO_BIN_EXE_locomap");

/// The binary as a command.
pub fn locomap() -> Command {
    Command::new(LOCOMAP)
}

/// Runs `locomap ARGS` from the repository root (the demo's relative paths hold there).
pub fn run_in_root(args: &[&str]) -> Output {
    locomap().current_dir(ROOT).args(args).output().unwrap()
}

/// Asserts that a run succeeded (showing its stderr if not); its stdout.
pub fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Asserts that a run exited with `code`; its stderr.
pub fn fails_with(out: Output, code: i32) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    stderr
}

/// `locomap map` of the demo site with `table` (a path from the repository root, e.g.
/// `cost_tables/wheeled/cost_table.json`), made once per test binary and copied to `to`, so
/// each test has its own map beside its own outputs.
pub fn demo_map(table: &str, to: &Path) {
    static MADE: Mutex<BTreeMap<String, PathBuf>> = Mutex::new(BTreeMap::new());
    let mut made = MADE.lock().unwrap_or_else(|e| e.into_inner());
    // In Cargo's folder for test files (a static is never dropped, so a temporary folder
    // would be left behind at every run), emptied by the first map of each run.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("demo_maps");
    if made.is_empty() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let cached = made.entry(table.to_string()).or_insert_with(|| {
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join(table.replace('/', "_")).with_extension("tif");
        ok(run_in_root(&[
            "map",
            "--site",
            "rasters/seetal/site.toml",
            "--table",
            table,
            "--out",
            out.to_str().unwrap(),
        ]));
        out
    });
    std::fs::copy(&*cached, to).unwrap();
}

/// `gdalinfo -checksum` of every band of `raster`, in band order.
pub fn checksums(raster: &Path) -> Vec<String> {
    let o = Command::new("gdalinfo")
        .arg("-checksum")
        .arg(raster)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| l.trim_start().starts_with("Checksum="))
        .map(|l| l.trim().to_string())
        .collect()
}

/// Band descriptions and the default-domain metadata of `raster`, by `gdalinfo -json`.
pub fn bands_and_metadata(raster: &Path) -> (Vec<String>, serde_json::Value) {
    let o = Command::new("gdalinfo")
        .arg("-json")
        .arg(raster)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let bands = info["bands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["description"].as_str().unwrap_or("").to_string())
        .collect();
    (bands, info["metadata"][""].clone())
}

/// Whether this process runs as root (the one-node Slurm and buildah need it).
pub fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false)
}

/// Whether `program` is on the PATH.
pub fn on_path(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// An engine test cannot run here: with `LOCOMAP_REQUIRE_ENGINES` set (as `.ci/run` does) that
/// fails the test; otherwise it says so on stderr and the caller returns.
pub fn skip(test: &str, why: &str) {
    assert!(
        std::env::var_os("LOCOMAP_REQUIRE_ENGINES").is_none(),
        "{test}: {why}, and LOCOMAP_REQUIRE_ENGINES is set (run ./scripts/setup.sh --test as root)"
    );
    eprintln!("{test}: SKIPPED: {why} (./scripts/setup.sh --test as root installs it)");
}
