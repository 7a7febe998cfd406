//! The batch run: report, summary, byte-identical reruns, a failing platform, platforms as separate jobs, and `coverage.tif` against gdaldem.

use super::*;

#[test]
fn run_writes_report_summary_and_every_platform_and_reruns_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    let out_dir = dir.path().join("result");
    let first = run(&cfg, &out_dir);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    let platforms = summary["platforms"].as_array().unwrap();
    assert_eq!(platforms.len(), 4);
    for p in platforms {
        let name = p["name"].as_str().unwrap();
        assert!(p["kept"].as_u64().unwrap() > 1000, "{name}");
        assert!(p["samples"].as_u64() > p["kept"].as_u64(), "{name}");
        assert!(p["validation"]["segments"].as_u64().unwrap() >= 3, "{name}");
        assert!(
            // Observed 0.017–0.036 (seed 42).
            p["truth"]["measured_mae"].as_f64().unwrap() < 0.05,
            "{name}"
        );
        for f in [
            "cost_table.csv",
            "cost_table.json",
            "features.csv",
            "validation.csv",
        ] {
            assert!(
                out_dir.join("cost_tables").join(name).join(f).is_file(),
                "{name}/{f}"
            );
        }
        assert!(out_dir.join(name).join("layers.tif").is_file(), "{name}");
        let route = &p["routes"][0];
        // Tracked, wheeled and legged plan; Ackermann's roads and paths on slopes were never
        // driven (fallback cost 1) and its measured costs off the dirt road saturate, so it
        // reports why there is no route (docs/method.md).
        if name == "ackermann" {
            assert!(
                route["planned"].is_null() && route["problem"].is_string(),
                "{name}: expected the reason there is no route, got {route}"
            );
        } else {
            assert!(
                route["planned"].is_object(),
                "{name}: expected a route, got {route}"
            );
        }
    }
    let files = tree(&out_dir);
    assert!(
        files[Path::new("summary.json")].trim_ascii_end() == first.stdout.trim_ascii_end(),
        "summary.json is what --json printed"
    );

    // The HTML embeds every figure; the Markdown links to files that exist.
    let html = String::from_utf8(files[Path::new("report.html")].clone()).unwrap();
    for p in platforms {
        assert!(html.contains(&format!("id=\"p-{}\"", p["name"].as_str().unwrap())));
    }
    assert!(html.contains("Table 5") && html.contains("Table 6") && html.contains("Table 7"));
    assert!(html.contains("Tables 8–9") && html.contains("Fig. 6"));
    assert!(
        !html.contains("src=\"tracked/"),
        "no figure linked instead of embedded"
    );
    let figures = html.matches("data:image/png;base64,").count();
    assert!(figures >= 4 * 5, "{figures} figures embedded");
    let md = String::from_utf8(files[Path::new("report.md")].clone()).unwrap();
    let mut links = 0;
    for part in md.split("](").skip(1) {
        let link = &part[..part.find(')').unwrap()];
        if link.starts_with('#') {
            continue;
        }
        links += 1;
        assert!(out_dir.join(link).is_file(), "report.md links {link}");
    }
    assert!(links >= 4 * 5, "{links} figures linked");

    // `locomap map` and `locomap plan --snap` on the run's table write the run's files, byte for
    // byte: the run calls the same map writer and planner (the route names its map `layers.tif`,
    // as it lies beside the route file, in both).
    let single = dir.path().join("single");
    std::fs::create_dir_all(&single).unwrap();
    let site = world().join("rasters/seetal/site.toml");
    let table = out_dir.join("cost_tables/tracked/cost_table.json");
    let layers = single.join("layers.tif");
    ok(&[
        "-q",
        "map",
        "--site",
        site.to_str().unwrap(),
        "--table",
        table.to_str().unwrap(),
        "--out",
        layers.to_str().unwrap(),
    ]);
    let route = "route_village-to-alpine-pasture.geojson";
    ok(&[
        "-q",
        "plan",
        "--map",
        layers.to_str().unwrap(),
        "--from",
        "469163,5215971",
        "--to",
        "470105,5216601",
        "--snap",
        "--out",
        single.join(route).to_str().unwrap(),
    ]);
    for f in ["layers.tif", "layers.qml", "layers.png", route] {
        assert!(
            std::fs::read(single.join(f)).unwrap() == files[&Path::new("tracked").join(f)],
            "{f}: `locomap map`/`plan` and `locomap run` differ"
        );
    }

    coverage_is_what_gdaldem_and_the_table_say(dir.path(), &out_dir.join("tracked"), &table);
    let checked = marked_numbers_are_what_the_summary_says(&summary, "run");
    assert!(checked >= 16, "{checked} numbers marked for the run");

    // The same run again, verbose: a line per stage, then the summary table (not JSON), and the
    // same bytes, file for file.
    let second = locomap()
        .args(["-v", "run", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(second.status.success());
    let text = String::from_utf8_lossy(&second.stdout);
    for p in platforms {
        let name = p["name"].as_str().unwrap();
        assert!(text.contains(&format!("{name}: cost table:")), "{text}");
        assert!(text.contains(&format!("{name}: layered map:")), "{text}");
    }
    assert!(
        text.contains("report: ") && text.contains("validation   "),
        "{text}"
    );
    let again = tree(&out_dir);
    assert_eq!(
        files.keys().collect::<Vec<_>>(),
        again.keys().collect::<Vec<_>>()
    );
    for (k, v) in &files {
        assert!(v == &again[k], "{} differs between two runs", k.display());
    }
}

#[test]
fn a_failing_platform_leaves_earlier_outputs_untouched_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // Only the last platform's file is missing: the others run (in parallel) and must not land.
    let cfg = run_config(dir.path(), |t| {
        t.replace(
            "ackermann/route2_imu.parquet",
            "ackermann/route2_imu_missing.parquet",
        )
    });
    let out_dir = dir.path().join("result");
    std::fs::create_dir_all(out_dir.join("tracked")).unwrap();
    std::fs::write(out_dir.join("tracked/layers.tif"), b"an earlier run").unwrap();
    std::fs::write(out_dir.join("notes.txt"), b"the user's own file").unwrap();
    let before = tree(dir.path());
    let out = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(err.contains("route2_imu_missing.parquet"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        before,
        tree(dir.path()),
        "nothing created, changed or left behind"
    );
}

/// `coverage.tif` cell by cell against an independent reading: per cell and heading the class
/// from gdaldem's slope and aspect (the directional slope, the paper's slope edges) and the
/// land cover under it, its basis from the table's provenance as docs/method.md defines it
/// (blocked 1, measured/saturated/over-limit 2, not traversable 3, filled 4, never driven 5),
/// the band `basis` the weakest over the 8 headings and `measured_headings` the count of
/// measured ones. Cells within 0.001° of a slope edge in some heading are left out (gdaldem's
/// and locomap's rounding may put them either side); they must be rare.
fn coverage_is_what_gdaldem_and_the_table_say(work: &Path, platform_dir: &Path, table: &Path) {
    use locomap::io::geotiff::read_band;
    let (slope, aspect) = gdaldem_slope_aspect(work);
    let lc = read_band::<u8>(&world().join("rasters/seetal/land_cover.tif"), 1).unwrap();
    let cov = platform_dir.join("coverage.tif");
    let (basis, measured) = (
        read_band::<u8>(&cov, 1).unwrap().values,
        read_band::<u8>(&cov, 2).unwrap().values,
    );
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(table).unwrap()).unwrap();
    let edges = [-45.0, -15.0, -10.0, -3.0, 3.0, 10.0, 15.0, 45.0];
    let code_of = |provenance: &str| -> u8 {
        match provenance {
            "blocked" => 1,
            "measured" | "saturated" | "over_limit" => 2,
            "not_traversable" => 3,
            "interpolated" | "extrapolated" => 4,
            p if p.starts_with("predicted:") => 4,
            "fallback" => 5,
            p => panic!("provenance {p}"),
        }
    };
    let mut basis_of = std::collections::HashMap::new();
    for c in t["cells"].as_array().unwrap() {
        basis_of.insert(
            (
                c["land_cover"].as_u64().unwrap() as u8,
                c["slope_class"].as_i64().unwrap(),
            ),
            code_of(c["provenance"].as_str().unwrap()),
        );
    }
    let (mut compared, mut skipped, mut wrong) = (0usize, 0usize, Vec::new());
    for i in 0..slope.len() {
        if slope[i] < 0.0 {
            assert_eq!(basis[i], 255, "cell {i}: DEM nodata is coverage nodata");
            continue;
        }
        let dirs: Vec<f64> = (0..8)
            .map(|k| directional_deg(slope[i], aspect[i], 45.0 * k as f64))
            .collect();
        if dirs
            .iter()
            .any(|d| edges.iter().any(|e| (d - e).abs() < 1e-3))
        {
            skipped += 1;
            continue;
        }
        let codes: Vec<u8> = dirs
            .iter()
            .map(|&d| {
                let k = edges[1..7].iter().filter(|&&e| d >= e).count() as i64 - 3;
                *basis_of.get(&(lc.values[i], k)).unwrap_or(&1)
            })
            .collect();
        let weakest = *codes.iter().max().unwrap();
        let m = codes.iter().filter(|&&c| c == 2).count() as u8;
        compared += 1;
        if (basis[i], measured[i]) != (weakest, m) {
            wrong.push((i, basis[i], measured[i], weakest, m));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {compared} cells differ (cell, basis, measured_headings, expected both): {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(10)]
    );
    assert!(
        compared > 900_000 && skipped < 1000,
        "{compared} compared, {skipped} skipped"
    );
}

/// Platforms as separate jobs: `run --platform` for each, then `run --report-only`, give the
/// same files as one `run` (every platform folder and the report, byte for byte); a report
/// asked for before every platform finished is refused, naming the platform to run.
#[test]
fn platforms_as_separate_jobs_then_the_report_equal_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let two = |t: String| t[..t.find("[[platform]]\nname = \"legged\"").unwrap()].to_string();
    let cfg = run_config(dir.path(), two);
    let run_in = |base: &Path, extra: &[&str]| {
        std::fs::create_dir_all(base).unwrap();
        locomap()
            .current_dir(base)
            .args(["run", "--config"])
            .arg(&cfg)
            .args(["--out", "result"])
            .args(extra)
            .output()
            .unwrap()
    };
    let (whole, jobs) = (dir.path().join("whole"), dir.path().join("jobs"));
    let r = run_in(&whole, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = run_in(&jobs, &["--platform", "wheeled"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(!jobs.join("result/report.html").exists());
    let early = run_in(&jobs, &["--report-only"]);
    assert_eq!(early.status.code(), Some(1));
    let err = String::from_utf8_lossy(&early.stderr);
    assert!(
        err.contains("platform `tracked` has no finished outputs")
            && err.contains("--platform tracked"),
        "{err}"
    );
    let r = run_in(&jobs, &["--platform", "tracked"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = run_in(&jobs, &["--report-only"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (a, b) = (tree(&whole.join("result")), tree(&jobs.join("result")));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (k, v) in &a {
        assert!(b[k] == *v, "{} differs", k.display());
    }
    // The report comes from the platforms' serialised results (report_tables.json), not from
    // their CSV files: without any CSV it is the same.
    let mut removed = 0;
    for (k, _) in b
        .iter()
        .filter(|(k, _)| k.extension().is_some_and(|e| e == "csv"))
    {
        std::fs::remove_file(jobs.join("result").join(k)).unwrap();
        removed += 1;
    }
    assert!(removed >= 8, "{removed} CSV files");
    let r = run_in(&jobs, &["--report-only"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for name in ["report.html", "report.md", "summary.json"] {
        let again = std::fs::read(jobs.join("result").join(name)).unwrap();
        assert!(
            a[Path::new(name)] == again,
            "{name} differs without the CSV files"
        );
    }
}
