//! Helpers the engine tests share (slurm.rs, image.rs): the binary, the repository root,
//! GDAL's checksums, and the rule for a test whose engine is missing on this machine.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The repository root.
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The locomap binary under test.
pub const LOCOMAP: &str = env!("CARGO_BIN_EXE_locomap");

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
