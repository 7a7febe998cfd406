//! `locomap check` and config errors: file, key and exit code.

use super::*;

#[test]
fn bad_platform_config_names_file_and_key_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let pdir = dir.path().join("platforms");
    std::fs::create_dir_all(&pdir).unwrap();
    let text = std::fs::read_to_string(concat!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/.."),
        "/platforms/tracked.toml"
    ))
    .unwrap();
    let bad = text.replace(
        "velocity = 1.0\nsmoothness = 0.5",
        "velocity = 12.0\nsmoothness = 0.5",
    );
    let path = pdir.join("tracked.toml");
    std::fs::write(&path, bad).unwrap();
    let err = check_exit_1(&path);
    assert!(
        err.contains("tracked.toml") && err.contains("cost.profiles.balanced.velocity = 12"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn unknown_key_in_site_config_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("site.toml");
    std::fs::write(&path, "[site]\nname = \"x\"\ndem = \"d.tif\"\nland_cover = \"l.tif\"\ncrs = \"EPSG:32633\"\nresolution = 2\n").unwrap();
    let err = check_exit_1(&path);
    assert!(
        err.contains("site.toml") && err.contains("resolution") && err.contains("line 6"),
        "{err}"
    );
}

#[test]
fn committed_configs_are_valid() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let out = locomap()
        .current_dir(root)
        .args(["check", "demo.toml"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn run_refuses_a_config_whose_recording_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../demo.toml"))
        .unwrap()
        .replace("route1_gnss.parquet", "route1_gnss_missing.parquet");
    // Paths in a run config are relative to it: point them back at the repository.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let text = text
        .replace("\"rasters/", &format!("\"{root}/rasters/"))
        .replace("\"recordings/", &format!("\"{root}/recordings/"))
        .replace("\"platforms/", &format!("\"{root}/platforms/"));
    let cfg = dir.path().join("run.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = locomap()
        .args(["run", "--config", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("route1_gnss_missing.parquet"), "{err}");
    assert!(!dir.path().join("out").exists(), "nothing written");
}

#[test]
fn missing_config_file_is_an_io_error_naming_it() {
    let out = locomap()
        .args(["check", "/nonexistent/platforms/x.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/platforms/x.toml"));
}
