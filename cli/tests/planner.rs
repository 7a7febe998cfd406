//! The planner's routes as a user gets them (issue 34): `plan --any-angle` on the demo's maps
//! writes a route of straight segments whose own properties say it is no costlier than the grid
//! route and turns less, and whose vertices are cell centres of the map.

mod common;

use common::{LOCOMAP, ROOT};
use std::process::Command;

#[test]
fn an_any_angle_route_is_no_costlier_than_the_grid_route_and_turns_less() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("route.geojson");
    // The committed tracked table's map, written here.
    let map = dir.path().join("layers.tif");
    let o = Command::new(LOCOMAP)
        .current_dir(ROOT)
        .args(["-q", "map", "--site", "rasters/seetal/site.toml"])
        .args(["--table", "cost_tables/tracked/cost_table.json", "--out"])
        .arg(&map)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = |extra: &[&str], out: &std::path::Path| {
        let o = Command::new(LOCOMAP)
            .args(["plan", "--map"])
            .arg(&map)
            .args([
                "--from",
                "469163,5215971",
                "--to",
                "470105,5216601",
                "--snap",
                "--json",
            ])
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let grid = plan(&[], &dir.path().join("grid.geojson"));
    let any = plan(&["--any-angle"], &out);
    let num = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    assert_eq!(num(&any, "grid_cost"), num(&grid, "cost"));
    assert_eq!(num(&any, "grid_length_m"), num(&grid, "length_m"));
    assert!(num(&any, "cost") <= num(&grid, "cost"), "{any}");
    assert!(num(&any, "length_m") < num(&grid, "length_m"), "{any}");
    assert!(
        num(&any, "bearing_changes") < num(&any, "grid_bearing_changes") / 2.0,
        "{any}"
    );
    // The file: a LineString of bearing_changes + 2 vertices, each a cell centre (2 m cells of
    // a grid whose corners lie on whole metres: centres at odd metres).
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let coords = file["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap();
    assert_eq!(coords.len() as f64, num(&any, "bearing_changes") + 2.0);
    for c in coords {
        for v in c.as_array().unwrap() {
            let v = v.as_f64().unwrap();
            assert!(
                (v.rem_euclid(2.0) - 1.0).abs() < 1e-6,
                "{v} is not a cell centre"
            );
        }
    }
    assert_eq!(file["features"][0]["properties"]["any_angle"], true);
}
