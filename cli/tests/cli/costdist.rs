//! `locomap costdist`, `drain` and `corridor` against `plan` and GDAL.

use super::*;

#[test]
fn costdist_drain_and_corridor_agree_with_plan() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let layers = p("layers.tif");
    demo_map(
        "cost_tables/wheeled/cost_table.json",
        std::path::Path::new(&layers),
    );
    let (a, b) = ((469163.0, 5215971.0), (469600.0, 5216300.0));
    let (sa, sb) = (format!("{},{}", a.0, a.1), format!("{},{}", b.0, b.1));
    let plan_cost = |from: &str, to: &str| -> f64 {
        let out = ok(run_in_root(&[
            "plan",
            "--map",
            &layers,
            "--from",
            from,
            "--to",
            to,
            "--grid",
            "--json",
            "--out",
            &p("r.geojson"),
        ]));
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        v["cost"].as_f64().unwrap()
    };
    let (ab, ba) = (plan_cost(&sa, &sb), plan_cost(&sb, &sa));
    assert!(
        (ab - ba).abs() > 1.0,
        "A→B {ab} and B→A {ba} should differ on a layered map"
    );
    // Surfaces from A and to A, read at B by GDAL: the two route costs.
    ok(run_in_root(&[
        "costdist",
        "--map",
        &layers,
        "--from",
        &sa,
        "--out",
        &p("from_a.tif"),
        "--backlink",
        &p("from_a_dir.tif"),
    ]));
    ok(run_in_root(&[
        "costdist",
        "--map",
        &layers,
        "--to",
        &sa,
        "--out",
        &p("to_a.tif"),
        "--backlink",
        &p("to_a_dir.tif"),
    ]));
    let at_b = gdal_value_at(dir.path().join("from_a.tif").as_path(), b.0, b.1);
    let from_b = gdal_value_at(dir.path().join("to_a.tif").as_path(), b.0, b.1);
    assert!(
        (at_b - ab).abs() < 0.01 * ab.max(1.0) / 100.0,
        "surface {at_b} vs plan {ab}"
    );
    assert!(
        (from_b - ba).abs() < 0.01 * ba.max(1.0) / 100.0,
        "surface {from_b} vs plan {ba}"
    );
    // Drained routes cost the same as planned ones, each way.
    let drained = |cum: &str, dir_: &str, flag: &str, at: &str| -> serde_json::Value {
        ok(run_in_root(&[
            "drain",
            "--cum",
            cum,
            "--backlink",
            dir_,
            flag,
            at,
            "--out",
            &p("d.geojson"),
        ]));
        serde_json::from_str(&std::fs::read_to_string(p("d.geojson")).unwrap()).unwrap()
    };
    let d = drained(&p("from_a.tif"), &p("from_a_dir.tif"), "--to", &sb);
    assert!((d["features"][0]["properties"]["cost"].as_f64().unwrap() - ab).abs() < 0.01);
    let first = &d["features"][0]["geometry"]["coordinates"][0];
    assert!(
        (first[0].as_f64().unwrap() - a.0).abs() <= 1.0,
        "starts at A: {first}"
    );
    let d = drained(&p("to_a.tif"), &p("to_a_dir.tif"), "--from", &sb);
    assert!((d["features"][0]["properties"]["cost"].as_f64().unwrap() - ba).abs() < 0.01);
    let last = d["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .last()
        .unwrap();
    assert!(
        (last[0].as_f64().unwrap() - a.0).abs() <= 1.0,
        "ends at A: {last}"
    );
    // Draining a --to surface towards a point is refused, naming the flag to use.
    let wrong = run_in_root(&[
        "drain",
        "--cum",
        &p("to_a.tif"),
        "--backlink",
        &p("to_a_dir.tif"),
        "--to",
        &sb,
        "--out",
        &p("x.geojson"),
    ]);
    assert_eq!(wrong.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("drain takes --from"));
    assert!(!dir.path().join("x.geojson").exists());
    // A surface and the backlinks of another run (from B instead of A) are refused, naming the
    // metadata item that differs: their route's cost would belong to neither.
    ok(run_in_root(&[
        "costdist",
        "--map",
        &layers,
        "--from",
        &sb,
        "--out",
        &p("from_b.tif"),
        "--backlink",
        &p("from_b_dir.tif"),
    ]));
    let mixed = run_in_root(&[
        "drain",
        "--cum",
        &p("from_a.tif"),
        "--backlink",
        &p("from_b_dir.tif"),
        "--to",
        "469400,5216100",
        "--out",
        &p("x.geojson"),
    ]);
    assert_eq!(mixed.status.code(), Some(1));
    let err = String::from_utf8_lossy(&mixed.stderr);
    assert!(
        err.contains("from_b_dir.tif")
            && err.contains("COSTDIST_SOURCES")
            && err.contains("different `locomap costdist` runs"),
        "{err}"
    );
    assert!(!dir.path().join("x.geojson").exists());
    // The corridor holds the planned route (excess 0) and nothing dearer than the slack, as
    // GDAL's own statistics read it.
    let out = ok(run_in_root(&[
        "corridor",
        "--map",
        &layers,
        "--from",
        &sa,
        "--to",
        &sb,
        "--slack",
        "0.05",
        "--png",
        &p("corridor.png"),
        "--out",
        &p("corridor.tif"),
    ]));
    assert!(out.contains("within 5.0 %"), "{out}");
    assert!(dir.path().join("corridor.png").is_file());
    let info = Command::new("gdalinfo")
        .args(["-stats", &p("corridor.tif")])
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    let stat = |key: &str| -> f64 {
        let line = info
            .lines()
            .find(|l| l.contains(key))
            .unwrap_or_else(|| panic!("{info}"));
        line.split('=').nth(1).unwrap().trim().parse().unwrap()
    };
    assert!(stat("STATISTICS_MINIMUM") >= 0.0 && stat("STATISTICS_MINIMUM") < 1e-4);
    assert!(stat("STATISTICS_MAXIMUM") <= 0.05 + 1e-4, "{info}");
    assert!(gdal_value_at(dir.path().join("corridor.tif").as_path(), b.0, b.1) < 1e-4);
}
