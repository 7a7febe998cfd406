//! The `locomap` binary: exit codes and messages for bad configs and inputs, and each subcommand on the demo.

use std::process::Command;

fn locomap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
}

/// Runs `locomap check PATH`, asserts exit code 1 and returns stderr.
fn check_exit_1(path: &std::path::Path) -> String {
    let out = locomap()
        .args(["check", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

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

/// The repository root (the demo inputs live there).
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

#[test]
fn features_on_the_sample_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("samples.parquet");
    let out = locomap()
        .current_dir(ROOT)
        .args([
            "features",
            "--gnss",
            "recordings/sample/gnss.csv",
            "--imu",
            "recordings/sample/imu.parquet",
            "--platform",
            "platforms/tracked.toml",
            "--site",
            "rasters/seetal/site.toml",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("kept")
            && stdout.contains("of 119 samples")
            && stdout.contains("EPSG:32633"),
        "{stdout}"
    );
    let cols =
        locomap::io::columns::read_numeric_columns(&out_path, &["t", "x", "y", "speed_mps"], &[])
            .unwrap();
    assert_eq!(cols.required[0].len(), 119);
    // The sample drives in UTM 33N around 469 km E, 5216 km N.
    assert!(
        (cols.required[1][0] - 469_150.0).abs() < 2_000.0
            && (cols.required[2][0] - 5_215_700.0).abs() < 2_000.0
    );
}

#[test]
fn features_refuses_bad_input_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let gnss = std::fs::read_to_string(format!("{ROOT}/recordings/sample/gnss.csv")).unwrap();
    let mut lines: Vec<String> = gnss.lines().map(String::from).collect();
    lines[40] = lines[40].replacen(",47.", ",forty-seven.", 1);
    let bad = dir.path().join("gnss.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let out_path = dir.path().join("samples.csv");
    let out = locomap()
        .args([
            "features",
            "--gnss",
            bad.to_str().unwrap(),
            "--imu",
            &format!("{ROOT}/recordings/sample/imu.csv"),
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("gnss.csv") && err.contains("row 40 (line 41)") && err.contains("`lat`"),
        "{err}"
    );
    assert!(!out_path.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no partial files"
    );
}

#[test]
fn table_fill_completes_a_hand_edited_table() {
    // The paper's Table 6 LV column: −1 → 0.28 and 0 → 0.42 give −2 → 0.14 and −3 → 0.00.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("partial.csv");
    std::fs::write(
        &input,
        "land_cover,slope_class,cost\nLV,-1,0.28\nLV,0,0.42\nLV,1,\nL,0,\nNF,0,0.5\nNF,2,0.7\n",
    )
    .unwrap();
    let out_path = dir.path().join("filled.csv");
    let out = locomap()
        .current_dir(ROOT)
        .args([
            "table",
            "fill",
            "--in",
            input.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
            "--site",
            "rasters/seetal/site.toml",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&out_path).unwrap();
    let row = |lc: &str, sc: i32| -> String {
        text.lines()
            .find(|l| {
                l.starts_with(&format!("{lc},")) && l.split(',').nth(2) == Some(&sc.to_string())
            })
            .unwrap()
            .to_string()
    };
    assert!(
        row("LV", -2).contains(",0.1400,extrapolated,"),
        "{}",
        row("LV", -2)
    );
    assert!(
        row("LV", -3).contains(",0.0000,extrapolated,"),
        "{}",
        row("LV", -3)
    );
    assert!(row("LV", 0).contains(",0.4200,measured,"));
    assert!(row("NF", 1).contains(",0.6000,interpolated,"));
    assert!(
        row("L", 0).contains(",1.0000,blocked,"),
        "the site says the lake is blocked"
    );
    assert!(row("HV", 0).contains(",1.0000,fallback,"), "never measured");

    // A cost outside [0, 1] names the file, row and column.
    std::fs::write(&input, "land_cover,slope_class,cost\nLV,-1,1.8\n").unwrap();
    let out = locomap()
        .args([
            "table",
            "fill",
            "--in",
            input.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        err.contains("partial.csv") && err.contains("row 1 (line 2), column `cost`"),
        "{err}"
    );
}

#[test]
fn terrain_writes_four_named_bands() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("terrain.tif");
    let out = locomap()
        .current_dir(ROOT)
        .args([
            "terrain",
            "--dem",
            "rasters/seetal/dem.tif",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        locomap::io::geotiff::band_descriptions(&out_path).unwrap(),
        ["slope_deg", "aspect_deg", "dz_dx", "dz_dy"]
    );
}

#[test]
fn table_names_the_platforms_it_knows() {
    let out = locomap()
        .current_dir(ROOT)
        .args(["table", "--config", "demo.toml", "--platform", "hovercraft"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`hovercraft` is not in the run config")
            && err.contains("tracked, wheeled, legged, ackermann"),
        "{err}"
    );
}

#[test]
fn terrain_refuses_a_geographic_dem_unless_asked_to_reproject() {
    let dir = tempfile::tempdir().unwrap();
    let geo = dir.path().join("dem_wgs84.tif");
    let warp = Command::new("gdalwarp")
        .args([
            "-q",
            "-t_srs",
            "EPSG:4326",
            &format!("{ROOT}/rasters/seetal/dem.tif"),
        ])
        .arg(&geo)
        .status()
        .expect("gdalwarp (gdal-bin) is installed by scripts/setup.sh");
    assert!(warp.success());
    let out_path = dir.path().join("terrain.tif");
    let run = |extra: &[&str]| {
        let mut c = locomap();
        c.args([
            "terrain",
            "--dem",
            geo.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
        ]);
        c.args(extra);
        c.output().unwrap()
    };
    let refused = run(&[]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{err}");
    assert!(
        err.contains("dem_wgs84.tif") && err.contains("not in a projected CRS"),
        "{err}"
    );
    assert!(!out_path.exists());
    let warped = run(&["--reproject"]);
    assert!(
        warped.status.success(),
        "{}",
        String::from_utf8_lossy(&warped.stderr)
    );
    let slope = locomap::io::geotiff::read_band::<f32>(&out_path, 1).unwrap();
    assert_eq!(
        slope.grid.epsg, 32633,
        "warped into the UTM zone of the DEM's centre"
    );
}

#[test]
fn map_writes_heading_layers_and_a_preview() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("layers.tif");
    let out = locomap()
        .current_dir(ROOT)
        .args([
            "map",
            "--site",
            "rasters/seetal/site.toml",
            "--table",
            "cost_tables/legged/cost_table.csv",
            "--headings",
            "4",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        locomap::io::geotiff::band_descriptions(&out_path).unwrap(),
        ["N", "E", "S", "W", "max_uphill"]
    );
    assert!(dir.path().join("layers.png").is_file());
    let bad = locomap()
        .current_dir(ROOT)
        .args([
            "map",
            "--site",
            "rasters/seetal/site.toml",
            "--table",
            "cost_tables/legged/cost_table.json",
            "--headings",
            "6",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--headings: 6: expected 4, 8 or 16"));
}

#[test]
fn plan_and_compare_on_a_demo_map() {
    let dir = tempfile::tempdir().unwrap();
    let layers = dir.path().join("layers.tif");
    let run = |args: &[&str]| locomap().current_dir(ROOT).args(args).output().unwrap();
    let out = run(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        "cost_tables/wheeled/cost_table.json",
        "--out",
        layers.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let route = dir.path().join("route.geojson");
    let ll = dir.path().join("route_wgs84.geojson");
    let out = run(&[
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
    // No route is shorter than the straight line, 547.2 m (observed 776.3 m, 1.42 × it; bound
    // 1.8 ×), and none costs less than the table's cheapest class (0.45 per metre; observed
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
    let out = run(&[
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
    let self_row = text.lines().nth(2).unwrap();
    assert!(
        self_row.starts_with("route,") && self_row.ends_with(",0.0,0.00,0,0"),
        "{self_row}"
    );
    // A goal outside the map is a flag error; a start in the lake says where to go instead.
    let out = run(&[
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
    let out = run(&[&lake[..], &rest[..]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--from") && err.contains("impassable") && err.contains("--snap"),
        "{err}"
    );
    let out = run(&[&lake[..], &["--snap"], &rest[..]].concat());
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
    let out = run(&[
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
    let run = |args: &[&str]| locomap().current_dir(ROOT).args(args).output().unwrap();
    let ok = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    ok(run(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        "cost_tables/wheeled/cost_table.json",
        "--out",
        &d("layers.tif"),
    ]));
    for route in ["route.geojson", "route.gpkg", "route.gpx"] {
        ok(run(&[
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
    let stdout = ok(run(&args));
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

/// `locomap terrain` equals `gdaldem slope|aspect -alg Horn -compute_edges` (GDAL's own tool) on
/// a rough DEM with nodata holes: inside, on an edge, in a corner, and next to cells whose
/// neighbours are nodata; edges and corners included (aspect compared where the slope exceeds
/// 0.5°).
#[test]
fn terrain_equals_gdaldem_horn_with_edges() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (cols, rows) = (41usize, 33usize);
    // Relief plus deterministic roughness in [−1.5, 1.5) (a sine hash, no RNG needed).
    let rough = |i: usize| ((i as f64 * 12.9898).sin() * 43_758.545_3).fract() * 1.5;
    let mut z: Vec<f64> = (0..rows * cols)
        .map(|i| {
            let (c, r) = ((i % cols) as f64, (i / cols) as f64);
            30.0 + 3.0 * (c / 5.0).sin() * (r / 4.0).cos() + 0.8 * c - 0.5 * r + rough(i)
        })
        .collect();
    for (c, r) in [
        (10, 10),
        (11, 10),
        (20, 0),
        (0, 15),
        (40, 32),
        (0, 0),
        (25, 20),
    ] {
        z[r * cols + c] = -9999.0;
    }
    let mut asc = format!(
        "ncols {cols}\nnrows {rows}\nxllcorner 500000\nyllcorner 5200000\ncellsize 2\nNODATA_value -9999\n"
    );
    for r in 0..rows {
        let row: Vec<String> = (0..cols)
            .map(|c| format!("{:.4}", z[r * cols + c]))
            .collect();
        asc.push_str(&row.join(" "));
        asc.push('\n');
    }
    std::fs::write(d("dem.asc"), asc).unwrap();
    let tool = |prog: &str, args: &[&str]| {
        let out = Command::new(prog).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{prog} {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    tool(
        "gdal_translate",
        &[
            "-q",
            "-a_srs",
            "EPSG:32633",
            "-ot",
            "Float32",
            &d("dem.asc"),
            &d("dem.tif"),
        ],
    );
    for what in ["slope", "aspect"] {
        tool(
            "gdaldem",
            &[
                what,
                "-q",
                "-alg",
                "Horn",
                "-compute_edges",
                &d("dem.tif"),
                &d(&format!("g_{what}.tif")),
            ],
        );
    }
    let out = locomap()
        .args(["terrain", "--dem", &d("dem.tif"), "--out", &d("ours.tif")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let band = |f: &str, b: usize| {
        locomap::io::geotiff::read_band::<f32>(std::path::Path::new(&d(f)), b).unwrap()
    };
    let (gs, ga, os, oa) = (
        band("g_slope.tif", 1),
        band("g_aspect.tif", 1),
        band("ours.tif", 1),
        band("ours.tif", 2),
    );
    let nd = |b: &locomap::io::geotiff::RasterData<f32>, i: usize| {
        b.values[i].is_nan() || b.nodata.is_some_and(|n| b.values[i] == n as f32)
    };
    // Observed 7.4e-5° and 1.1e-3° (GDAL computes in single precision; at 900 m elevations
    // the same kernel differs by 2e-3° and 2e-2°, so the DEM sits near 30 m).
    const SLOPE_TOL: f32 = 1.5e-4;
    const ASPECT_TOL: f32 = 2.2e-3;
    let (mut worst_slope, mut worst_aspect) = (0.0f32, 0.0f32);
    for i in 0..rows * cols {
        assert_eq!(
            nd(&gs, i),
            nd(&os, i),
            "cell ({}, {}): nodata differs",
            i % cols,
            i / cols
        );
        if nd(&gs, i) {
            continue;
        }
        let ds = (gs.values[i] - os.values[i]).abs();
        worst_slope = worst_slope.max(ds);
        assert!(
            ds < SLOPE_TOL,
            "cell ({}, {}): slope {} vs gdaldem {}",
            i % cols,
            i / cols,
            os.values[i],
            gs.values[i]
        );
        if gs.values[i] > 0.5 {
            let da = (ga.values[i] - oa.values[i]).abs();
            let da = da.min(360.0 - da);
            worst_aspect = worst_aspect.max(da);
            assert!(
                da < ASPECT_TOL,
                "cell ({}, {}): aspect {} vs gdaldem {}",
                i % cols,
                i / cols,
                oa.values[i],
                ga.values[i]
            );
        }
    }
    println!("worst slope {worst_slope:e}°, aspect {worst_aspect:e}°");
}

/// `features` on every fixture bag writes the same samples, byte for byte (Parquet: full f64),
/// as on the CSV pair the fixture script wrote beside them; `ingest` writes recordings that read
/// back to the same samples, and a run config may name a bag directly.
#[test]
fn bags_give_the_samples_of_their_csv_pair() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let bags = format!("{root}/tests/fixtures/bags");
    let dir = tempfile::tempdir().unwrap();
    // 15 s of driving is too short for the GMM filter: the tracked platform without it.
    let platform = dir.path().join("tracked.toml");
    let text = std::fs::read_to_string(format!("{root}/platforms/tracked.toml")).unwrap();
    std::fs::write(&platform, text.replace("[gmm]", "[gmm]\nenabled = false")).unwrap();
    let features = |out: &str, inputs: &[String]| {
        let path = dir.path().join(out);
        let o = locomap()
            .arg("features")
            .args(inputs)
            .args(["--platform", platform.to_str().unwrap()])
            .args(["--out", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(path).unwrap()
    };
    let csv = features(
        "csv.parquet",
        &[
            "--gnss".into(),
            format!("{bags}/drive_gnss.csv"),
            "--imu".into(),
            format!("{bags}/drive_imu.csv"),
        ],
    );
    assert!(csv.len() > 1000);
    for bag in [
        "drive.bag",
        "drive_bz2.bag",
        "drive_lz4.bag",
        "drive_db3",
        "drive_mcap",
        "drive_mcap_zstd",
        "drive_lz4.mcap",
        "drive_db3_message_zstd",
        "drive_mcap_file_zstd",
    ] {
        let got = features(
            &format!("{bag}.parquet"),
            &["--bag".into(), format!("{bags}/{bag}")],
        );
        assert!(got == csv, "{bag}: samples differ from the CSV pair's");
    }
    let ingested = dir.path().join("ingested");
    let o = locomap()
        .args(["ingest", "--bag", &format!("{bags}/drive_mcap_zstd")])
        .args(["--out", ingested.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("/imu/data") && stdout.contains("1500"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("/fix_velocity"));
    let back = features(
        "ingested.parquet",
        &[
            "--gnss".into(),
            ingested.join("gnss.parquet").display().to_string(),
            "--imu".into(),
            ingested.join("imu.parquet").display().to_string(),
        ],
    );
    assert!(back == csv, "ingested recordings give other samples");
    let names: Vec<String> = std::fs::read_dir(&ingested)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    let run = dir.path().join("run.toml");
    std::fs::write(
        &run,
        format!(
            "site = \"{root}/rasters/seetal/site.toml\"\noutput = \"out\"\n[[platform]]\n\
             name = \"tracked\"\nconfig = \"{}\"\n[[platform.recording]]\nname = \"day1\"\n\
             bag = \"{bags}/drive_mcap\"\nimu_topic = \"/imu/data\"\n",
            platform.display()
        ),
    )
    .unwrap();
    let o = locomap()
        .args(["check", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The value of a raster at a point, read by GDAL's own `gdallocationinfo`.
fn gdal_value_at(raster: &std::path::Path, x: f64, y: f64) -> f64 {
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

#[test]
fn costdist_drain_and_corridor_agree_with_plan() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let run = |args: &[&str]| locomap().current_dir(ROOT).args(args).output().unwrap();
    let ok = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let layers = p("layers.tif");
    ok(run(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        "cost_tables/wheeled/cost_table.json",
        "--out",
        &layers,
    ]));
    let (a, b) = ((469163.0, 5215971.0), (469600.0, 5216300.0));
    let (sa, sb) = (format!("{},{}", a.0, a.1), format!("{},{}", b.0, b.1));
    let plan_cost = |from: &str, to: &str| -> f64 {
        let out = ok(run(&[
            "plan",
            "--map",
            &layers,
            "--from",
            from,
            "--to",
            to,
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
    ok(run(&[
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
    ok(run(&[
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
        ok(run(&[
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
    let wrong = run(&[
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
    ok(run(&[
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
    let mixed = run(&[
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
    let out = ok(run(&[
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

#[test]
fn no_route_names_the_classes_that_close_it_off_and_draws_them() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let run = |args: &[&str]| locomap().current_dir(ROOT).args(args).output().unwrap();
    let table = "cost_tables/ackermann/cost_table.csv";
    let out = run(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        table,
        "--out",
        &p("l.tif"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The demo route: the Ackermann platform never drove the classes around the pasture.
    let out = run(&[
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
    let run = |args: &[&str]| locomap().current_dir(ROOT).args(args).output().unwrap();
    let ok = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let layers = p("layers.tif");
    ok(run(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        "cost_tables/tracked/cost_table.json",
        "--out",
        &layers,
    ]));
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
        let out = ok(run(&[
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

/// `map --format cog`: GDAL's own gdalinfo reports a COG layout, overviews, the band names,
/// nodata and statistics; the pixels equal the tiled GeoTIFF's (gdallocationinfo on both); the
/// map is byte-identical whatever `--threads`; a QGIS style lies beside each map.
#[test]
fn map_as_cloud_optimised_geotiff_with_threads_and_styles() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let map = |out: &str, extra: &[&str]| {
        let r = locomap()
            .current_dir(ROOT)
            .args([
                "map",
                "--site",
                "rasters/seetal/site.toml",
                "--table",
                "cost_tables/tracked/cost_table.json",
                "--out",
                out,
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    };
    map(
        &p("t1.tif"),
        &["--threads", "1", "--uint8", &p("t1_u8.tif")],
    );
    map(&p("t2.tif"), &["--threads", "2"]);
    map(&p("cog.tif"), &["--format", "cog", "--compress", "zstd"]);
    assert_eq!(
        std::fs::read(p("t1.tif")).unwrap(),
        std::fs::read(p("t2.tif")).unwrap(),
        "1 and 2 threads write the same bytes"
    );
    let info = Command::new("gdalinfo").arg(p("cog.tif")).output().unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    for want in [
        "LAYOUT=COG",
        "COMPRESSION=ZSTD",
        "Overviews: 500x500",
        "Description = max_uphill",
        "Description = turn_cost",
        "NoData Value=-9999",
        "STATISTICS_MEAN=",
        "LAYOUT=locomap-layers-3",
    ] {
        assert!(info.contains(want), "gdalinfo lacks `{want}`:\n{info}");
    }
    for (x, y) in [
        (469163.0, 5215971.0),
        (470105.0, 5216601.0),
        (469600.0, 5216300.0),
    ] {
        for band in ["1", "5", "9", "10"] {
            let at = |raster: &str| -> String {
                let o = Command::new("gdallocationinfo")
                    .args(["-valonly", "-b", band, "-geoloc", raster])
                    .args([x.to_string(), y.to_string()])
                    .output()
                    .unwrap();
                String::from_utf8_lossy(&o.stdout).trim().to_string()
            };
            assert_eq!(
                at(&p("cog.tif")),
                at(&p("t1.tif")),
                "band {band} at ({x}, {y})"
            );
        }
    }
    for style in ["t1.qml", "t1_u8.qml", "cog.qml"] {
        let s = std::fs::read_to_string(p(style)).unwrap();
        assert!(s.contains("singlebandpseudocolor"), "{style}");
    }
    assert!(
        std::fs::read_to_string(p("t1.qml"))
            .unwrap()
            .contains("band=\"9\"")
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// The per-band checksums `gdalinfo -checksum` reports for a raster.
/// What `gdalinfo -json` says of a raster's bands (description, type, nodata) and its
/// dataset metadata (default domain), GDAL's reading, not locomap's.
fn gdal_header(raster: &str) -> serde_json::Value {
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

fn gdal_checksums(raster: &str) -> Vec<String> {
    let o = Command::new("gdalinfo")
        .args(["-checksum", raster])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| l.trim_start().starts_with("Checksum="))
        .map(|l| l.trim().to_string())
        .collect()
}

/// `map --tile I/N` and `mosaic` equal the single map pixel for pixel (GDAL's checksums of
/// every band) for N = 1, 4 and 7 on a 2000² site (8 block rows: 7 tiles of 1, 1, …, 2), and
/// so does deploy/local.sh (3 tiles, 2 at a time); the Slurm and Kubernetes recipes call the
/// same scripts (here bash -n and the YAML parsed; run on a real Slurm in slurm.rs, the image
/// and the schema in image.rs).
#[test]
fn tiles_and_their_mosaic_equal_the_single_map() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let root = std::path::Path::new(ROOT);
    for (name, resampling) in [("dem.tif", "bilinear"), ("land_cover.tif", "nearest")] {
        let o = Command::new("gdal_translate")
            .args(["-q", "-outsize", "200%", "200%", "-r", resampling])
            .arg(root.join("rasters/seetal").join(name))
            .arg(p(name))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::copy(root.join("rasters/seetal/site.toml"), p("site.toml")).unwrap();
    let map = |out: &str, extra: &[&str]| {
        let r = locomap()
            .current_dir(ROOT)
            .args(["-q", "map", "--site", &p("site.toml"), "--table"])
            .arg("cost_tables/tracked/cost_table.json")
            .args(["--out", out])
            .args(extra)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    };
    map(&p("whole.tif"), &[]);
    let whole = gdal_checksums(&p("whole.tif"));
    assert_eq!(whole.len(), 10);
    for n in [1, 4, 7] {
        let tiles: Vec<String> = (1..=n).map(|i| p(&format!("n{n}_tile{i}.tif"))).collect();
        for (i, t) in tiles.iter().enumerate() {
            map(t, &["--tile", &format!("{}/{n}", i + 1)]);
        }
        let out = p(&format!("n{n}.tif"));
        let r = locomap()
            .args(["-q", "mosaic", "--out", &out])
            .args(tiles.iter().rev())
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert_eq!(gdal_checksums(&out), whole, "{n} tiles");
        if n == 4 {
            // Band names, nodata and every metadata item as GDAL reads them, and a route
            // planned on the mosaic, equal the single map's.
            assert_eq!(gdal_header(&out), gdal_header(&p("whole.tif")), "4 tiles");
            let route = |map: &str| -> serde_json::Value {
                let r = locomap()
                    .current_dir(ROOT)
                    .args(["-q", "plan", "--map", map, "--from", "469163,5215971"])
                    .args(["--to", "470105,5216601", "--snap", "--json", "--out"])
                    .arg(p("r.geojson"))
                    .output()
                    .unwrap();
                assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
                let mut v: serde_json::Value =
                    serde_json::from_str(&std::fs::read_to_string(p("r.geojson")).unwrap())
                        .unwrap();
                v["features"][0]["properties"]
                    .as_object_mut()
                    .unwrap()
                    .remove("map");
                v
            };
            assert_eq!(route(&out), route(&p("whole.tif")), "route on the mosaic");
        }
        if n == 7 {
            // One tile missing: refused, naming how many are there.
            let r = locomap()
                .args(["-q", "mosaic", "--out", &p("missing.tif")])
                .args(&tiles[..6])
                .output()
                .unwrap();
            assert_eq!(r.status.code(), Some(1));
            let err = String::from_utf8_lossy(&r.stderr);
            assert!(err.contains("6 of 7 tiles given"), "{err}");
            assert!(!std::path::Path::new(&p("missing.tif")).exists());
        }
    }
    // A tile of another map is refused, naming it: another platform's table (its metadata), or
    // a crop of the site two columns narrower (its grid).
    std::fs::create_dir_all(p("crop")).unwrap();
    for name in ["dem.tif", "land_cover.tif"] {
        let o = Command::new("gdal_translate")
            .args(["-q", "-srcwin", "2", "0", "1998", "2000", &p(name)])
            .arg(p(&format!("crop/{name}")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::copy(p("site.toml"), p("crop/site.toml")).unwrap();
    let odd_tile = |site: &str, table: &str, name: &str| {
        let r = locomap()
            .current_dir(ROOT)
            .args(["-q", "map", "--site", site, "--table", table])
            .args(["--out", &p(name), "--tile", "2/4"])
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let r = locomap()
            .args(["-q", "mosaic", "--out", &p("odd.tif")])
            .args([&p("n4_tile1.tif"), &p(name)])
            .args([&p("n4_tile3.tif"), &p("n4_tile4.tif")])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(1), "{name}");
        assert!(!std::path::Path::new(&p("odd.tif")).exists());
        String::from_utf8_lossy(&r.stderr).into_owned()
    };
    let err = odd_tile(
        &p("site.toml"),
        "cost_tables/wheeled/cost_table.json",
        "wheeled_tile2.tif",
    );
    assert!(
        err.contains("wheeled_tile2.tif") && err.contains("tile of another map"),
        "{err}"
    );
    let err = odd_tile(
        &p("crop/site.toml"),
        "cost_tables/tracked/cost_table.json",
        "crop_tile2.tif",
    );
    assert!(
        err.contains("crop_tile2.tif") && err.contains("is not on the grid"),
        "{err}"
    );
    let local = Command::new("bash")
        .arg(root.join("deploy/local.sh"))
        .args(["3", "2", &p("site.toml")])
        .arg(root.join("cost_tables/tracked/cost_table.json"))
        .args([&p("tiles"), &p("local.tif")])
        .env("LOCOMAP", env!("CARGO_BIN_EXE_locomap"))
        .output()
        .unwrap();
    assert!(
        local.status.success(),
        "{}",
        String::from_utf8_lossy(&local.stderr)
    );
    assert_eq!(gdal_checksums(&p("local.tif")), whole, "deploy/local.sh");
    // The recipes, statically.
    for script in [
        "tile.sh",
        "mosaic.sh",
        "local.sh",
        "slurm.sbatch",
        "slurm-platforms.sbatch",
    ] {
        let o = Command::new("bash")
            .arg("-n")
            .arg(root.join("deploy").join(script))
            .output();
        assert!(o.unwrap().status.success(), "bash -n {script}");
    }
    let slurm = std::fs::read_to_string(root.join("deploy/slurm.sbatch")).unwrap();
    assert!(
        slurm.contains("#SBATCH --array=")
            && slurm.contains("deploy/tile.sh \"$SLURM_ARRAY_TASK_ID\"")
    );
    assert!(slurm.contains("deploy/mosaic.sh"));
    let yaml = std::fs::read_to_string(root.join("deploy/k8s-job.yaml")).unwrap();
    let docs: Vec<serde_yaml_ng::Value> = serde_yaml_ng::Deserializer::from_str(&yaml)
        .map(|d| serde::Deserialize::deserialize(d).unwrap())
        .collect();
    assert_eq!(docs.len(), 2);
    let tiles = &docs[0];
    assert_eq!(tiles["kind"], "Job");
    assert_eq!(tiles["spec"]["completionMode"], "Indexed");
    let n = tiles["spec"]["completions"].as_u64().unwrap();
    let args = tiles["spec"]["template"]["spec"]["containers"][0]["args"][0]
        .as_str()
        .unwrap();
    assert!(
        args.contains("deploy/tile.sh $((JOB_COMPLETION_INDEX + 1)) ")
            && args.contains(&format!(" {n} ")),
        "{args}"
    );
    let mosaic = docs[1]["spec"]["template"]["spec"]["containers"][0]["args"][0]
        .as_str()
        .unwrap();
    assert!(
        mosaic.contains(&format!("deploy/mosaic.sh {n} ")),
        "{mosaic}"
    );
}
