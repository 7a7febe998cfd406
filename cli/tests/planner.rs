//! The planner's routes as a user gets them (issue 34): `plan --any-angle` on the demo's maps
//! writes a route of straight segments whose own properties say it is no costlier than the grid
//! route and turns less, and whose vertices are cell centres of the map.

mod common;

use common::{LOCOMAP, ROOT};
use std::process::Command;

/// The platform's map from its committed cost table on the demo site, written to `out`.
fn write_map(platform: &str, out: &std::path::Path) {
    let table = format!("cost_tables/{platform}/cost_table.json");
    let o = Command::new(LOCOMAP)
        .current_dir(ROOT)
        .args([
            "-q",
            "map",
            "--site",
            "rasters/seetal/site.toml",
            "--table",
            &table,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn an_any_angle_route_is_no_costlier_than_the_grid_route_and_turns_less() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("route.geojson");
    // The committed tracked table's map, written here.
    let map = dir.path().join("layers.tif");
    write_map("tracked", &map);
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
    let grid = plan(&["--grid"], &dir.path().join("grid.geojson"));
    let any = plan(&[], &out);
    // The default is the taut route; --any-angle says so explicitly and writes the same.
    let explicit = plan(&["--any-angle"], &dir.path().join("explicit.geojson"));
    assert_eq!(any, explicit);
    // --paper: the paper's A*, the grid route searched forward only.
    let paper = plan(&["--paper"], &dir.path().join("paper.geojson"));
    let one_way = plan(
        &["--grid", "--one-way"],
        &dir.path().join("one_way.geojson"),
    );
    assert_eq!(paper, one_way);
    assert_eq!(paper["cost"], grid["cost"]);
    let refused = Command::new(LOCOMAP)
        .args(["plan", "--paper", "--any-angle", "--map"])
        .arg(&map)
        .args(["--from", "469163,5215971", "--to", "470105,5216601"])
        .arg("--out")
        .arg(dir.path().join("refused.geojson"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--paper") && err.contains("--any-angle"),
        "{err}"
    );
    assert!(!dir.path().join("refused.geojson").exists());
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

/// `plan --routes` on the map read once: every route equals `locomap plan`'s for the same
/// endpoints (cost, length, nodes expanded, vertices), a CSV and a GeoJSON of lines give the same
/// batch, a route that cannot be planned is a summary row with its reason and exit 2, and the
/// routes file is never overwritten.
#[test]
fn a_batch_of_routes_equals_the_routes_planned_one_by_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = d.join("layers.tif");
    write_map("tracked", &map);
    let legs = [
        ("up", (469163.0, 5215971.0), (470105.0, 5216601.0)),
        ("down", (470105.0, 5216601.0), (469163.0, 5215971.0)),
        ("short", (469500.0, 5216000.0), (469600.0, 5216100.0)),
    ];
    let mut csv = String::from("name,from_x,from_y,to_x,to_y\n");
    let mut lines = Vec::new();
    for (name, a, b) in legs {
        csv += &format!("{name},{},{},{},{}\n", a.0, a.1, b.0, b.1);
        lines.push(format!(
            r#"{{"type":"Feature","properties":{{"name":"{name}"}},"geometry":{{"type":"LineString","coordinates":[[{},{}],[{},{}]]}}}}"#,
            a.0, a.1, b.0, b.1
        ));
    }
    std::fs::write(d.join("legs.csv"), csv).unwrap();
    std::fs::write(
        d.join("legs.geojson"),
        format!(
            r#"{{"type":"FeatureCollection","crs":{{"type":"name","properties":{{"name":"urn:ogc:def:crs:EPSG::32633"}}}},"features":[{}]}}"#,
            lines.join(",")
        ),
    )
    .unwrap();
    let run = |args: &[&str]| {
        Command::new(LOCOMAP)
            .arg("plan")
            .arg("--map")
            .arg(&map)
            .args(["--snap", "--any-angle"])
            .args(args)
            .output()
            .unwrap()
    };
    let path = |n: &str| d.join(n).display().to_string();
    let o = run(&[
        "--routes",
        &path("legs.csv"),
        "--out",
        &path("batch.geojson"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let batch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("batch.geojson")).unwrap()).unwrap();
    let features = batch["features"].as_array().unwrap();
    assert_eq!(features.len(), 3);
    for ((name, a, b), f) in legs.iter().zip(features) {
        let one = path(&format!("{name}.geojson"));
        let o = run(&[
            "--from",
            &format!("{},{}", a.0, a.1),
            "--to",
            &format!("{},{}", b.0, b.1),
            "--out",
            &one,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let single: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&one).unwrap()).unwrap();
        let s = &single["features"][0];
        assert_eq!(f["properties"]["name"], *name);
        for k in [
            "cost",
            "length_m",
            "expanded_nodes",
            "bearing_changes",
            "grid_cost",
        ] {
            assert_eq!(f["properties"][k], s["properties"][k], "{name}: {k}");
        }
        assert_eq!(f["geometry"], s["geometry"], "{name}");
    }
    let summary = std::fs::read_to_string(d.join("batch_summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 4, "{summary}");
    assert!(
        summary.lines().skip(1).all(|l| l.contains(",ok,")),
        "{summary}"
    );

    // The same legs as GeoJSON lines: the same routes file.
    let o = run(&[
        "--routes",
        &path("legs.geojson"),
        "--out",
        &path("batch2.geojson"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(d.join("batch2.geojson")).unwrap(),
        std::fs::read(d.join("batch.geojson")).unwrap()
    );

    // The Ackermann platform's map (its pasture is closed off: no route up): that row says
    // why, the route it can drive is written, exit 2.
    let ackermann = d.join("ackermann.tif");
    write_map("ackermann", &ackermann);
    std::fs::write(
        d.join("wet.csv"),
        "name,from_x,from_y,to_x,to_y\nup,469163,5215971,470105,5216601\nvillage,469163,5215971,469250,5215900\n",
    )
    .unwrap();
    let o = Command::new(LOCOMAP)
        .args(["plan", "--snap", "--map"])
        .arg(&ackermann)
        .args(["--routes", &path("wet.csv"), "--out", &path("wet.geojson")])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = std::fs::read_to_string(d.join("wet_summary.csv")).unwrap();
    assert!(summary.contains("\"up\",failed,\"no route\""), "{summary}");
    assert!(summary.contains("\"village\",ok,"), "{summary}");
    let wet: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("wet.geojson")).unwrap()).unwrap();
    assert_eq!(wet["features"].as_array().unwrap().len(), 1);

    // Writing over the routes file is refused, the file unchanged.
    let before = std::fs::read(d.join("legs.geojson")).unwrap();
    let o = run(&[
        "--routes",
        &path("legs.geojson"),
        "--out",
        &path("legs.geojson"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("would overwrite the routes file"));
    assert_eq!(std::fs::read(d.join("legs.geojson")).unwrap(), before);
}

#[test]
fn landmarks_prune_a_batch_and_keep_its_costs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = d.join("layers.tif");
    write_map("tracked", &map);
    std::fs::write(
        d.join("legs.csv"),
        "name,from_x,from_y,to_x,to_y\nup,469163,5215971,470105,5216601\n\
         down,470105,5216601,469163,5215971\nacross,468800,5216000,470500,5216500\n\
         diagonal,470400,5215600,469000,5217100\n",
    )
    .unwrap();
    let path = |n: &str| d.join(n).display().to_string();
    let run = |landmarks: &str, out: &str, extra: &[&str]| {
        Command::new(LOCOMAP)
            .arg("plan")
            .arg("--map")
            .arg(&map)
            .args(["--snap", "--routes", &path("legs.csv"), "--out", &path(out)])
            .args(["--landmarks", landmarks, "--grid"])
            .args(extra)
            .output()
            .unwrap()
    };
    let summary = |out: &str| -> Vec<(f64, u64)> {
        let text = std::fs::read_to_string(d.join(out)).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                assert_eq!(f[1], "ok", "{l}");
                (f[8].parse().unwrap(), f[9].parse().unwrap())
            })
            .collect()
    };
    let o = run("0", "plain.geojson", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("landmarks chosen"));
    let o = run("3", "alt.geojson", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(", 3 landmarks chosen in "), "{err}");
    let (plain, alt) = (summary("plain_summary.csv"), summary("alt_summary.csv"));
    for (i, (p, a)) in plain.iter().zip(&alt).enumerate() {
        // Costs are written to 3 decimals; an equal-cost twin may round the other way.
        assert!((p.0 - a.0).abs() <= 0.0015, "leg {i}: {} vs {}", p.0, a.0);
        assert!(
            a.1 < p.1,
            "leg {i}: {} nodes with landmarks, {} without",
            a.1,
            p.1
        );
    }

    // Out of range, and with turn costs: refused naming the flag, nothing written.
    for (n, extra, says) in [
        ("65", &[][..], "--landmarks: 65: at most 64"),
        (
            "2",
            &["--turn-cost", "2"][..],
            "--landmarks: 2: landmarks bound searches over cells",
        ),
    ] {
        let o = run(n, "refused.geojson", extra);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{err}");
        assert!(!d.join("refused.geojson").exists());
    }
}
