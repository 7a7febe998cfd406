//! `locomap plan` and `compare`: routes, vector formats, turn costs, and why there is no route.

use super::*;

#[test]
fn plan_and_compare_on_a_demo_map() {
    let dir = tempfile::tempdir().unwrap();
    let layers = dir.path().join("layers.tif");
    demo_map("cost_tables/wheeled/cost_table.json", &layers);
    let route = dir.path().join("route.geojson");
    let ll = dir.path().join("route_wgs84.geojson");
    let out = run_in_root(&[
        "plan",
        "--map",
        layers.to_str().unwrap(),
        "--from",
        "469163,5215971",
        "--to",
        "469600,5216300",
        "--wgs84",
        ll.to_str().unwrap(),
        "--json",
        "--out",
        route.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let (length, cost) = (
        summary["length_m"].as_f64().unwrap(),
        summary["cost"].as_f64().unwrap(),
    );
    // No route is shorter than the straight line, 547.2 m (observed 764.5 m, 1.40 × it, taut;
    // the grid route 776.3 m; bound 1.8 ×), and none costs less than the table's cheapest class (0.45 per metre; observed
    // 0.66) or more than 1 per metre.
    let straight = (469_600.0f64 - 469_163.0).hypot(5_216_300.0 - 5_215_971.0);
    assert!(
        length >= straight && length < 1.8 * straight,
        "length {length}"
    );
    assert!(cost > 0.45 * length && cost < length, "cost {cost}");
    use locomap::io::vector::read_line_on;
    let grid = locomap::plan::LayeredMap::read(&layers, locomap::config::UnknownCost::Impassable)
        .unwrap()
        .grid;
    let line = read_line_on(&route, &grid).unwrap();
    assert_eq!(line.reprojected_from, None);
    let line = line.points;
    assert!((line[0].0 - 469163.0).abs() < 2.0 && (line[0].1 - 5215971.0).abs() < 2.0);
    let raw: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&ll).unwrap()).unwrap();
    let first = &raw["features"][0]["geometry"]["coordinates"][0];
    assert!((first[0].as_f64().unwrap() - 14.6).abs() < 0.05);
    assert!((first[1].as_f64().unwrap() - 47.1).abs() < 0.05);
    // The lon/lat copy read onto the map comes back to the same place.
    let back = read_line_on(&ll, &grid).unwrap();
    assert_eq!(back.reprojected_from, Some(4326));
    assert!(
        (back.points[0].0 - line[0].0).abs() < 0.5 && (back.points[0].1 - line[0].1).abs() < 0.5
    );
    // Compare the route with itself and an expert: zero Fréchet and APE for itself.
    let table = dir.path().join("routes.csv");
    let out = run_in_root(&[
        "compare",
        "--map",
        layers.to_str().unwrap(),
        "--planned",
        route.to_str().unwrap(),
        "--experts",
        route.to_str().unwrap(),
        "recordings/wheeled/experts/expert_1.geojson",
        "--png",
        dir.path().join("routes.png").to_str().unwrap(),
        "--out",
        table.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("routes.png").is_file());
    let text = std::fs::read_to_string(&table).unwrap();
    // The exact column (last) is the planner's cost of the route (to its 2 decimals).
    let planned_row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(planned_row[7], format!("{cost:.2}"), "{text}");
    let self_row = text.lines().nth(2).unwrap();
    assert!(
        self_row.starts_with("route,") && self_row.contains(",0.0,0.00,0,0,"),
        "{self_row}"
    );
    // A goal outside the map is a flag error; a start in the lake says where to go instead.
    let out = run_in_root(&[
        "plan",
        "--map",
        layers.to_str().unwrap(),
        "--from",
        "469163,5215971",
        "--to",
        "0,0",
        "--out",
        route.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--to: (0.0, 0.0) is outside the map"));
    // The lake (469030, 5216990): without --snap the error says where the nearest passable cell
    // is; with it the start moves there and says so.
    let lake = [
        "plan",
        "--map",
        layers.to_str().unwrap(),
        "--from",
        "469030,5216990",
    ];
    let rest = ["--to", "469600,5216300", "--out", route.to_str().unwrap()];
    let out = run_in_root(&[&lake[..], &rest[..]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--from") && err.contains("impassable") && err.contains("--snap"),
        "{err}"
    );
    let out = run_in_root(&[&lake[..], &["--snap"], &rest[..]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.contains("moved to the nearest passable cell"),
        "{err}"
    );
    // Fréchet against a path that is the route shifted 10 m east: exactly 10 m.
    let pts = read_line_on(&ll, &grid).unwrap().points;
    let shifted: Vec<[f64; 2]> = pts.iter().map(|p| [p.0 + 10.0, p.1]).collect();
    let shifted_path = dir.path().join("shifted.geojson");
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}},
        "features": [{"type": "Feature", "properties": {},
            "geometry": {"type": "LineString", "coordinates": shifted}}]
    });
    std::fs::write(&shifted_path, doc.to_string()).unwrap();
    let out = run_in_root(&[
        "compare",
        "--map",
        layers.to_str().unwrap(),
        "--planned",
        ll.to_str().unwrap(),
        "--experts",
        shifted_path.to_str().unwrap(),
        "--out",
        table.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&table).unwrap();
    let row: Vec<&str> = text.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(row[0], "shifted");
    assert!(
        (row[3].parse::<f64>().unwrap() - 10.0).abs() < 0.05,
        "{text}"
    );
}

/// Expert paths from GPX (route and track), KML, GeoPackage and Shapefile, written by GDAL's
/// own ogr2ogr from the GeoJSON, compare exactly like the GeoJSON; a GPX track of two segments
/// that join end to end is one path, a MultiLineString whose parts do not join is two; a route
/// is written as GeoPackage and GPX by extension.
#[test]
fn paths_in_any_vector_format_compare_alike() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    demo_map(
        "cost_tables/wheeled/cost_table.json",
        std::path::Path::new(&d("layers.tif")),
    );
    for route in ["route.geojson", "route.gpkg", "route.gpx"] {
        ok(run_in_root(&[
            "plan",
            "--map",
            &d("layers.tif"),
            "--from",
            "469163,5215971",
            "--to",
            "469600,5216300",
            "--out",
            &d(route),
        ]));
    }
    let expert = format!("{ROOT}/recordings/wheeled/experts/expert_1.geojson");
    let ogr = |args: &[&str]| {
        let out = std::process::Command::new("ogr2ogr")
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "ogr2ogr {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    ogr(&[
        "-f",
        "GPX",
        &d("rte.gpx"),
        &expert,
        "-t_srs",
        "EPSG:4326",
        "-dsco",
        "GPX_USE_EXTENSIONS=YES",
    ]);
    ogr(&[
        "-f",
        "GPX",
        &d("trk.gpx"),
        &expert,
        "-t_srs",
        "EPSG:4326",
        "-lco",
        "FORCE_GPX_TRACK=YES",
        "-dsco",
        "GPX_USE_EXTENSIONS=YES",
    ]);
    ogr(&["-f", "KML", &d("expert.kml"), &expert]);
    ogr(&["-f", "GPKG", &d("expert.gpkg"), &expert]);
    ogr(&["-f", "ESRI Shapefile", &d("expert.shp"), &expert]);
    // The same path as a MultiLineString of two parts sharing a vertex, and of two that do not.
    let raw: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&expert).unwrap()).unwrap();
    let coords = raw["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .clone();
    let half = coords.len() / 2;
    let multi = |a: &[serde_json::Value], b: &[serde_json::Value]| {
        serde_json::json!({
            "type": "FeatureCollection",
            "crs": raw["crs"],
            "features": [{"type": "Feature", "properties": {},
                "geometry": {"type": "MultiLineString", "coordinates": [a, b]}}]
        })
        .to_string()
    };
    std::fs::write(
        d("joined.geojson"),
        multi(&coords[..=half], &coords[half..]),
    )
    .unwrap();
    std::fs::write(
        d("apart.geojson"),
        multi(&coords[..half], &coords[half + 1..]),
    )
    .unwrap();
    ogr(&[
        "-f",
        "GPX",
        &d("segments.gpx"),
        &d("joined.geojson"),
        "-t_srs",
        "EPSG:4326",
        "-lco",
        "FORCE_GPX_TRACK=YES",
    ]);
    let files = [
        &expert,
        &d("rte.gpx"),
        &d("trk.gpx"),
        &d("expert.kml"),
        &d("expert.gpkg"),
        &d("expert.shp"),
        &d("joined.geojson"),
        &d("segments.gpx"),
        &d("apart.geojson"),
    ];
    let (layers, planned_gpkg, csv_out) = (d("layers.tif"), d("route.gpkg"), d("routes.csv"));
    let mut args = vec![
        "compare",
        "--map",
        &layers,
        "--planned",
        &planned_gpkg,
        "--experts",
    ];
    args.extend(files.iter().map(|s| s.as_str()));
    args.extend(["--out", &csv_out]);
    let stdout = ok(run_in_root(&args));
    assert!(stdout.contains("apart.geojson: holds 2 paths"), "{stdout}");
    assert!(
        stdout.contains("joined.geojson: 2 parts joined end to end"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&csv_out).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let num = |r: &[String], k: usize| r[k].parse::<f64>().unwrap();
    // Row 0 is the planned route (read back from the GeoPackage), row 1 the GeoJSON expert.
    let reference = &rows[1];
    for r in &rows[2..9] {
        for (k, what) in [(1, "length"), (2, "cost"), (3, "Fréchet")] {
            assert!(
                (num(r, k) - num(reference, k)).abs() <= 0.1,
                "{} {what}: {} vs GeoJSON {}",
                r[0],
                r[k],
                reference[k]
            );
        }
    }
    assert_eq!(
        rows.len(),
        11,
        "planned, 8 single paths, 2 from apart.geojson: {text}"
    );
    assert!(
        rows[9][0].contains("part 1 of 2") && rows[10][0].contains("part 2 of 2"),
        "{text}"
    );
    // The GPX and GeoPackage routes are the GeoJSON route.
    let grid = locomap::plan::LayeredMap::read(
        &dir.path().join("layers.tif"),
        locomap::config::UnknownCost::Impassable,
    )
    .unwrap()
    .grid;
    let read = |f: &str| locomap::io::vector::read_line_on(&dir.path().join(f), &grid).unwrap();
    let (a, b, c) = (read("route.geojson"), read("route.gpkg"), read("route.gpx"));
    assert_eq!(a.points.len(), b.points.len());
    for ((p, q), r) in a.points.iter().zip(&b.points).zip(&c.points) {
        assert!((p.0 - q.0).abs() < 0.01 && (p.1 - q.1).abs() < 0.01);
        assert!(
            (p.0 - r.0).abs() < 0.05 && (p.1 - r.1).abs() < 0.05,
            "GPX {r:?} vs {p:?}"
        );
    }
    assert_eq!(c.reprojected_from, Some(4326));
}

#[test]
fn no_route_names_the_classes_that_close_it_off_and_draws_them() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let table = "cost_tables/ackermann/cost_table.csv";
    demo_map(table, std::path::Path::new(&p("l.tif")));
    // The demo route: the Ackermann platform never drove the classes around the pasture.
    let out = run_in_root(&[
        "plan",
        "--map",
        &p("l.tif"),
        "--from",
        "469163,5215971",
        "--to",
        "470105,5216601",
        "--snap",
        "--out",
        &p("route.geojson"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(err.contains("the goal is reached from only"), "{err}");
    assert!(
        err.contains("never driven") && err.contains("route_blocked.png"),
        "{err}"
    );
    assert!(!dir.path().join("route.geojson").exists());
    assert!(dir.path().join("route_blocked.png").is_file());
    // Every class named as never driven is a fallback class of the table (read as CSV here).
    let csv = std::fs::read_to_string(std::path::Path::new(ROOT).join(table)).unwrap();
    // (code, class, slope_min_deg, slope_max_deg) of each fallback class.
    let fallback: Vec<(String, String, f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[6] == "fallback")
        .map(|f| {
            (
                f[1].to_string(),
                f[2].to_string(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap(),
            )
        })
        .collect();
    let mut named = 0;
    for part in err.split("; ") {
        let Some(code) = part
            .split("(code ")
            .nth(1)
            .and_then(|s| s.split(')').next())
        else {
            continue;
        };
        let class = part
            .split("class ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap();
        let class = class.trim_start_matches('+').to_string();
        let range = part.split('[').nth(1).unwrap().split(')').next().unwrap();
        let (lo, hi) = range.split_once(", ").unwrap();
        let deg = |s: &str| -> f64 { s.trim_end_matches('°').parse().unwrap() };
        if part.contains("never driven") {
            let row = (code.to_string(), class.clone(), deg(lo), deg(hi));
            assert!(
                fallback.contains(&row),
                "{part}: {row:?} is not a fallback class"
            );
            named += 1;
        }
    }
    assert!(named >= 3, "{err}");
}

/// `plan --turn-cost table` reads the map's `turn_cost` band, which holds the turn cost of each
/// cell's land cover from `turn_costs.csv` (checked at points with gdallocationinfo on the map
/// and on the land-cover raster), and pays for its turning.
#[test]
fn plan_with_the_turn_costs_of_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let layers = p("layers.tif");
    demo_map(
        "cost_tables/tracked/cost_table.json",
        std::path::Path::new(&layers),
    );
    // turn_costs.csv: code → turn cost per 45°.
    let csv = std::fs::read_to_string(
        std::path::Path::new(ROOT).join("cost_tables/tracked/turn_costs.csv"),
    )
    .unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let by_code: std::collections::BTreeMap<i64, f64> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[col("code")].parse().unwrap(),
                f[col("turn_cost_per_45deg")].parse().unwrap(),
            )
        })
        .collect();
    assert!(by_code.values().any(|&v| v > 0.0), "{csv}");
    let band_value = |raster: &str, band: &str, x: f64, y: f64| -> f64 {
        let out = Command::new("gdallocationinfo")
            .args(["-valonly", "-b", band, "-geoloc", raster])
            .args([x.to_string(), y.to_string()])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
    };
    let land_cover = std::path::Path::new(ROOT).join("rasters/seetal/land_cover.tif");
    let mut seen = std::collections::BTreeSet::new();
    for k in 0..40 {
        let (x, y) = (
            468_700.0 + 37.0 * k as f64,
            5_215_800.0 + 23.0 * (k % 17) as f64,
        );
        let code = band_value(land_cover.to_str().unwrap(), "1", x, y) as i64;
        let turn = band_value(&layers, "10", x, y);
        assert!(
            (turn - by_code[&code]).abs() < 1e-4,
            "({x}, {y}): land cover {code}, band {turn}, table {}",
            by_code[&code]
        );
        seen.insert(code);
    }
    assert!(seen.len() >= 3, "{seen:?}");
    let plan = |turn: &str| -> serde_json::Value {
        let out = ok(run_in_root(&[
            "plan",
            "--map",
            &layers,
            "--from",
            "469163,5215971",
            "--to",
            "470105,5216601",
            "--snap",
            "--turn-cost",
            turn,
            "--json",
            "--out",
            &p("r.geojson"),
        ]));
        serde_json::from_str(out.trim()).unwrap()
    };
    let (none, table) = (plan("none"), plan("table"));
    assert_eq!(table["turn_cost_per_45deg"], "table");
    let penalty = table["turn_penalty"].as_f64().unwrap();
    assert!(penalty > 0.0, "{table}");
    assert!(table["cost"].as_f64().unwrap() > none["cost"].as_f64().unwrap());
    assert!(none.get("turn_penalty").is_none());
}
