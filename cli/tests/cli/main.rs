//! The `locomap` binary: exit codes and messages for bad configs and inputs, and each subcommand on
//! the demo, one file per subcommand (`configs.rs` for `check` and config errors). The helpers
//! below run the binary and ask GDAL's own tools about rasters.

#[path = "../common/mod.rs"]
mod common;
mod configs;
mod costdist;
mod features;
mod map;
mod plan;
mod table;
mod terrain;

use std::process::Command;

pub(crate) use common::{ROOT, demo_map, fails_with, locomap, ok, run_in_root};

/// Runs `locomap check PATH`, asserts exit code 1 and returns stderr.
pub(crate) fn check_exit_1(path: &std::path::Path) -> String {
    fails_with(run_in_root(&["check", path.to_str().unwrap()]), 1)
}

/// The value of a raster at a point, read by GDAL's own `gdallocationinfo`.
pub(crate) fn gdal_value_at(raster: &std::path::Path, x: f64, y: f64) -> f64 {
    let out = Command::new("gdallocationinfo")
        .args(["-valonly", "-geoloc", raster.to_str().unwrap()])
        .args([x.to_string(), y.to_string()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
}

/// What `gdalinfo -json` says of a raster's bands (description, type, nodata) and its
/// dataset metadata (default domain), GDAL's reading, not locomap's.
pub(crate) fn gdal_header(raster: &str) -> serde_json::Value {
    let o = Command::new("gdalinfo")
        .args(["-json", raster])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let bands: Vec<serde_json::Value> = v["bands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| serde_json::json!([b["description"], b["type"], b["noDataValue"]]))
        .collect();
    serde_json::json!({
        "bands": bands,
        "metadata": v["metadata"][""],
        "size": v["size"],
        "geoTransform": v["geoTransform"],
    })
}

/// The per-band checksums `gdalinfo -checksum` reports for a raster.
pub(crate) fn gdal_checksums(raster: &str) -> Vec<String> {
    common::checksums(std::path::Path::new(raster))
}
