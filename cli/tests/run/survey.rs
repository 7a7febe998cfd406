//! `locomap survey` and the demo's survey loop.

use super::*;

/// A survey with an ample budget on the demo's Ackermann platform: every target the map can
/// reach is driven; each target stretch lies on its class (land cover from the raster, the
/// directional slope in the class's range, from gdaldem) within the platform's declared
/// max_slope_deg; no step of the route enters a cell the map marks impassable in the step's
/// heading or steeper than that limit.
#[test]
fn a_survey_drives_its_targets_on_their_class_within_the_limits_and_never_an_impassable_cell() {
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("result");
    let r = res.display().to_string();
    let cfg = run_config(dir.path(), |t| {
        t.replace("output = \"out/demo\"", &format!("output = \"{r}\""))
            .replace(
                "cost_tables = \"cost_tables\"",
                &format!("cost_tables = \"{r}/cost_tables\""),
            )
    });
    let first = run(&cfg, &res);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let route = dir.path().join("s.geojson");
    let out = locomap()
        .args(["survey", "--config"])
        .arg(&cfg)
        .args([
            "--platform",
            "ackermann",
            "--from",
            "469163,5215971",
            "--budget-m",
            "100000",
        ])
        .arg("--out")
        .arg(&route)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let classes = std::fs::read_to_string(dir.path().join("s_classes.csv")).unwrap();
    let status: Vec<&str> = classes
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap())
        .collect();
    assert!(
        status.iter().filter(|s| **s == "target: driven").count() >= 20,
        "{classes}"
    );
    assert!(!status.iter().any(|s| s.contains("budget")), "{classes}");
    let code_of: BTreeMap<String, u8> = classes
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[1].parse().unwrap())
        })
        .collect();

    let (slope, aspect) = gdaldem_slope_aspect(dir.path());
    let lc =
        locomap::io::geotiff::read_band::<u8>(&world().join("rasters/seetal/land_cover.tif"), 1)
            .unwrap();
    let layers = res.join("ackermann/layers.tif");
    let bands: Vec<locomap::io::geotiff::RasterData<f32>> = (1..=8)
        .map(|b| locomap::io::geotiff::read_band::<f32>(&layers, b).unwrap())
        .collect();
    let g = bands[0].grid;
    const MAX_SLOPE_DEG: f64 = 20.0; // platforms/ackermann.toml
    const TOL_DEG: f64 = 0.1; // our Horn vs gdaldem's single precision at 900 m: ≤ 2e-3°
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&route).unwrap()).unwrap();
    let (mut steps, mut targets) = (0, 0);
    for f in doc["features"].as_array().unwrap() {
        let cells: Vec<(usize, usize)> = f["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                g.cell_of(p[0].as_f64().unwrap(), p[1].as_f64().unwrap())
                    .unwrap()
            })
            .collect();
        let props = &f["properties"];
        for w in cells.windows(2) {
            let (dc, dr) = (w[1].0 as f64 - w[0].0 as f64, w[1].1 as f64 - w[0].1 as f64);
            let bearing = dc.atan2(-dr).to_degrees().rem_euclid(360.0);
            let k = ((bearing / 45.0).round() as usize) % 8;
            let i = w[1].1 * g.cols + w[1].0;
            let v = bands[k].values[i];
            assert!(
                !matches!(
                    locomap::costmap::reserved(v),
                    Some((locomap::costmap::Reserved::Impassable, _))
                ) && v != locomap::costmap::NODATA,
                "a step enters cell {:?} heading {bearing}: map value {v}",
                w[1]
            );
            let s = directional_deg(slope[i], aspect[i], bearing);
            assert!(
                s.abs() <= MAX_SLOPE_DEG + TOL_DEG,
                "cell {:?} at {bearing}°: {s}°",
                w[1]
            );
            steps += 1;
        }
        if props["kind"] == "target" {
            targets += 1;
            let code = code_of[props["land_cover"].as_str().unwrap()];
            let range = props["slope_deg"].as_array().unwrap();
            let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
            let names = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];
            let k = names.iter().position(|n| props["heading"] == *n).unwrap();
            for &(c, r) in &cells {
                let i = r * g.cols + c;
                assert_eq!(lc.values[i], code, "{props}: cell ({c}, {r})");
                let s = directional_deg(slope[i], aspect[i], 45.0 * k as f64);
                assert!(
                    s >= lo - TOL_DEG && s <= hi + TOL_DEG && s.abs() <= MAX_SLOPE_DEG + TOL_DEG,
                    "{props}: cell ({c}, {r}) at {s}°"
                );
            }
        }
    }
    assert!(
        targets >= 20 && steps > 1000,
        "{targets} targets, {steps} steps"
    );
}

/// `locomap demo` closes the survey loop: survey recordings land under the output folder only,
/// the second run's summary carries the loop, every platform reaches the alpine pasture, or the
/// simulator's truth (read only here) says it cannot, and a second demo gives the same bytes.
#[test]
fn the_demo_closes_the_survey_loop_and_every_platform_reaches_the_pasture_or_cannot() {
    let before = tree(&world().join("recordings"));
    let out = locomap()
        .args(["demo", "--json", "--root"])
        .arg(world())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let checked = marked_numbers_are_what_the_summary_says(&s, "demo");
    assert!(checked >= 10, "{checked} numbers marked for the demo");
    let surveys = s["survey_loop"]["surveys"].as_array().unwrap();
    assert!(
        surveys.iter().any(|v| v["platform"] == "ackermann"),
        "{surveys:?}"
    );
    for v in surveys {
        let p = v["platform"].as_str().unwrap();
        let d = world().join("out/demo/survey").join(p);
        for f in [
            "survey.geojson",
            "survey_classes.csv",
            "survey.png",
            "survey1_gnss.parquet",
            "survey1_imu.parquet",
        ] {
            assert!(d.join(f).is_file(), "{p}: {f}");
        }
        assert!(v["drive_m"].as_f64().unwrap() > 1000.0, "{v}");
    }
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        tree(&world().join("recordings")).keys().collect::<Vec<_>>(),
        "nothing is written into recordings/"
    );
    for p in s["platforms"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if !p["routes"][0]["planned"].is_object() {
            let truth =
                locomap_sim::truth_route_m(42, name, (469163.0, 5215971.0), (470105.0, 5216601.0))
                    .unwrap();
            assert!(
                truth.is_none(),
                "{name} finds no route, yet the truth has one of {truth:?} m"
            );
        }
    }
    let ack = s["platforms"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "ackermann")
        .unwrap();
    assert!(
        ack["routes"][0]["planned"].is_object(),
        "the surveyed Ackermann plans its route"
    );
    let html = std::fs::read_to_string(world().join("out/demo_surveyed/report.html")).unwrap();
    assert!(html.contains("id=\"survey-loop\"") && html.contains("id=\"survey-ackermann\""));

    // Again, over the first loop's files: the same bytes, file for file (a figure read from
    // the previous run's folder instead of this run's would show here).
    let files = tree(&world().join("out"));
    let again = locomap()
        .args(["demo", "-q", "--root"])
        .arg(world())
        .output()
        .unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let second = tree(&world().join("out"));
    assert_eq!(
        files.keys().collect::<Vec<_>>(),
        second.keys().collect::<Vec<_>>()
    );
    for (k, v) in &files {
        assert!(
            v == &second[k],
            "{} differs between two demo runs",
            k.display()
        );
    }

    // `demo --out DIR` with no run in the config's folders: every path follows DIR (the survey
    // loop reads DIR's maps and tables), nothing lands in the config's `out/`.
    std::fs::remove_dir_all(world().join("out")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("mine");
    let moved = locomap()
        .args(["demo", "-q", "--root"])
        .arg(world())
        .arg("--out")
        .arg(&mine)
        .output()
        .unwrap();
    assert!(
        moved.status.success(),
        "{}",
        String::from_utf8_lossy(&moved.stderr)
    );
    assert!(mine.join("survey/ackermann/survey.geojson").is_file());
    assert!(dir.path().join("mine_surveyed/report.html").is_file());
    assert!(dir.path().join("mine_surveyed.toml").is_file());
    assert!(
        !world().join("out").exists(),
        "nothing in the config's out/"
    );
}
