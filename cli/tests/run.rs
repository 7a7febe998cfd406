//! `locomap run` end to end on the demo: the report and summary, byte-identical reruns, and a
//! failing platform leaving every earlier output untouched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn locomap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
}

/// The seed-42 world with its full recordings (a fresh clone has only the committed samples),
/// generated once for the test binary. It lives in Cargo's folder for test files (a static is
/// never dropped, so a temporary folder would be left behind at every run) and is replaced at
/// the next run.
fn world() -> &'static Path {
    static W: OnceLock<PathBuf> = OnceLock::new();
    W.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("run-world");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        locomap_sim::simulate(&dir, 42, true).unwrap();
        dir
    })
}

/// The demo run config in `dir`, its paths pointed at the generated world, edited by `edit`.
fn run_config(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let w = world().display().to_string();
    let text = std::fs::read_to_string(world().join("demo.toml")).unwrap();
    let text = text
        .replace("\"rasters/", &format!("\"{w}/rasters/"))
        .replace("\"recordings/", &format!("\"{w}/recordings/"))
        .replace("\"platforms/", &format!("\"{w}/platforms/"));
    let cfg = dir.join("run.toml");
    std::fs::write(&cfg, edit(text)).unwrap();
    cfg
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// Runs `locomap args`, asserting success; its stdout.
fn ok(args: &[&str]) -> String {
    let out = locomap().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn run(cfg: &Path, out: &Path) -> std::process::Output {
    locomap()
        .args(["run", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .output()
        .unwrap()
}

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

/// The demo's land cover re-coded as ESA WorldCover (EPSG:4326, ≈ 4 × 6 m cells) and as CORINE
/// level-3 codes (EPSG:3035, 25 m), its roads given as a line layer in WGS84: `site init` puts
/// each back on the DEM grid and `run` goes through every stage on it.
#[test]
fn site_init_from_worldcover_and_corine_with_roads_runs_end_to_end() {
    use locomap::io::geotiff::{Band, WriteOptions, open_projected, read_band, write_bands};
    let w = world();
    let dir = tempfile::tempdir().unwrap();
    let lc_path = w.join("rasters/seetal/land_cover.tif");
    let (_, grid) = open_projected(&lc_path).unwrap();
    let lc = read_band::<u8>(&lc_path, 1).unwrap().values;
    // Paper classes (codes 1–17 of the demo legend) → product codes; roads become grass, the
    // road layer brings them back.
    let worldcover = [
        0u16, 10, 20, 30, 30, 30, 100, 60, 30, 40, 20, 80, 80, 50, 90, 60, 60, 30,
    ];
    let corine = [
        0u16, 312, 322, 231, 231, 231, 321, 333, 231, 211, 222, 511, 512, 111, 411, 332, 332, 231,
    ];
    // Road cells as row runs (a segment from the first to the last cell centre, 2 m wide).
    let mut features = Vec::new();
    for (code, value) in [(3u8, "track"), (4, "path"), (5, "paved")] {
        for r in 0..grid.rows {
            let mut c = 0;
            while c < grid.cols {
                if lc[r * grid.cols + c] != code {
                    c += 1;
                    continue;
                }
                let start = c;
                while c < grid.cols && lc[r * grid.cols + c] == code {
                    c += 1;
                }
                let ends = locomap::geo_crs::to_wgs84(
                    grid.epsg,
                    &[grid.cell_centre(start, r), grid.cell_centre(c - 1, r)],
                )
                .unwrap();
                features.push(format!(
                    r#"{{"type":"Feature","properties":{{"highway":"{value}"}},"geometry":{{"type":"LineString","coordinates":[[{:.9},{:.9}],[{:.9},{:.9}]]}}}}"#,
                    ends[0].0, ends[0].1, ends[1].0, ends[1].1
                ));
            }
        }
    }
    let ways = dir.path().join("ways.geojson");
    std::fs::write(
        &ways,
        format!(
            r#"{{"type":"FeatureCollection","features":[{}]}}"#,
            features.join(",")
        ),
    )
    .unwrap();
    let ways_mapping = dir.path().join("ways_mapping.csv");
    std::fs::write(
        &ways_mapping,
        "value,abbr,width_m\ntrack,DR,2\npath,P,2\npaved,RO,2\n",
    )
    .unwrap();
    for (preset, table, epsg, res) in [
        ("worldcover", worldcover, 4326, "0.00005"),
        ("corine", corine, 3035, "25"),
    ] {
        let recoded: Vec<u16> = lc.iter().map(|&c| table[c as usize]).collect();
        let utm = dir.path().join(format!("{preset}_utm.tif"));
        let opts = WriteOptions {
            nodata: Some(0.0),
            ..Default::default()
        };
        let band = Band {
            description: "lc",
            values: &recoded,
        };
        write_bands(&utm, &grid, &[band], &opts).unwrap();
        let product = dir.path().join(format!("{preset}.tif"));
        let o = Command::new("gdalwarp")
            .args([
                "-q",
                "-r",
                "near",
                "-t_srs",
                &format!("EPSG:{epsg}"),
                "-tr",
                res,
                res,
            ])
            .arg(&utm)
            .arg(&product)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let site = dir.path().join(preset).join("site.toml");
        std::fs::create_dir_all(site.parent().unwrap()).unwrap();
        let o = locomap()
            .args(["site", "init", "--preset", preset])
            .arg("--dem")
            .arg(w.join("rasters/seetal/dem.tif"))
            .arg("--land-cover")
            .arg(&product)
            .arg("--ways")
            .arg(&ways)
            .arg("--ways-mapping")
            .arg(&ways_mapping)
            .arg("--out")
            .arg(&site)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{preset}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(stdout.contains("ways RO"), "{stdout}");
        // Only the tracked platform, on the new site.
        let cfg = run_config(dir.path(), |t| {
            let t = t.replace(
                &format!("\"{}/rasters/seetal/site.toml\"", w.display()),
                &format!("{:?}", site.display().to_string()),
            );
            let second = t
                .match_indices("[[platform]]")
                .nth(1)
                .map_or(t.len(), |m| m.0);
            t[..second].to_string()
        });
        let out = dir.path().join(format!("out_{preset}"));
        let o = run(&cfg, &out);
        assert!(
            o.status.success(),
            "{preset}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(summary.contains("\"tracked\""), "{summary}");
        // Roads came back from the road layer and were driven: measured road classes.
        let table =
            std::fs::read_to_string(out.join("cost_tables/tracked/cost_table.csv")).unwrap();
        assert!(
            table
                .lines()
                .any(|l| l.starts_with("RO,") && l.contains("measured")),
            "{preset}: {table}"
        );
    }
}

/// GDAL's own slope and aspect (Horn) of the world's DEM: the oracle for directional slopes.
fn gdaldem_slope_aspect(dir: &Path) -> (Vec<f32>, Vec<f32>) {
    let dem = world().join("rasters/seetal/dem.tif");
    let mut out = Vec::new();
    for what in ["slope", "aspect"] {
        let f = dir.join(format!("{what}.tif"));
        let st = Command::new("gdaldem")
            .args([what, "-q", "-alg", "Horn", "-compute_edges"])
            .arg(&dem)
            .arg(&f)
            .status()
            .unwrap();
        assert!(st.success());
        out.push(
            locomap::io::geotiff::read_band::<f32>(&f, 1)
                .unwrap()
                .values,
        );
    }
    let aspect = out.pop().unwrap();
    (out.pop().unwrap(), aspect)
}

/// The directional slope [deg] for travel towards `bearing` from gdaldem's slope and aspect
/// (the aspect is the direction the slope faces, downhill; −9999 on flat cells).
fn directional_deg(slope: f32, aspect: f32, bearing: f64) -> f64 {
    if aspect < 0.0 {
        return 0.0;
    }
    let t = (slope as f64).to_radians().tan() * (bearing - aspect as f64).to_radians().cos();
    (-t).atan().to_degrees()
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

/// Two runs at once into the same folder: the second is refused at once, naming the first's
/// process; the first finishes as if alone, and its locks go with it (a third run succeeds).
#[test]
fn a_second_run_into_a_folder_being_written_is_refused_naming_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    let out_dir = dir.path().join("result");
    let mut first = locomap()
        .args(["-q", "run", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out_dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The first takes its locks as soon as its configs are read and runs for seconds.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let second = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains("being written by another locomap run")
            && err.contains(&format!("process {}", first.id())),
        "{err}"
    );
    let status = first.wait().unwrap();
    assert!(status.success(), "the first run failed");
    let third = run(&cfg, &out_dir);
    assert!(
        third.status.success(),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
}

/// A tmpfs of `size` mounted at `dir` for a fault test, unmounted when dropped; `None` (the
/// test is skipped, and says so) when this machine does not let the test mount (EPERM).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .ok()?;
        if !out.status.success() {
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains("ermission") || err.contains("not permitted") || err.contains("root"),
                "mount failed for another reason than EPERM: {err}"
            );
            eprintln!("skipped: mounting a tmpfs is not permitted here ({err})");
            return None;
        }
        Some(Tmpfs(dir.to_path_buf()))
    }

    fn remount_read_only(&self) {
        let st = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(st.success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A disk that fills up during a run: exit 4 naming the file that could not be written, the
/// previous run's outputs exactly as they were, no staging folder left behind; then a
/// read-only output folder: a clear error, again nothing lost.
#[test]
fn a_full_disk_or_a_read_only_folder_fails_cleanly_and_keeps_the_previous_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    // One run writes about 16 MB: room for it, not for a second one staged beside it.
    let Some(disk) = Tmpfs::mount(&dir.path().join("disk"), "24m") else {
        return;
    };
    let out_dir = disk.0.join("result");
    let first = run(&cfg, &out_dir);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = tree(&disk.0);

    let full = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(4), "{err}");
    assert!(
        err.contains(&disk.0.display().to_string()),
        "names the file: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        before == tree(&disk.0),
        "the previous outputs changed, or staging was left behind"
    );

    disk.remount_read_only();
    let ro = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&ro.stderr);
    assert_eq!(ro.status.code(), Some(4), "{err}");
    assert!(err.contains("result") && !err.contains("panicked"), "{err}");
    assert!(before == tree(&disk.0), "a read-only folder changed");
}

/// The files directly in `dir` (relative name → bytes), staging folders and subfolders left out.
fn folder_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

/// `locomap run` killed after each step of its commit (`LOCOMAP_ABORT_AFTER_COMMIT_STEPS=k`;
/// one platform: its table folder, its output folder and the report folder, then the removal
/// of the old folders): every folder holds exactly the previous run's files or the new run's,
/// and the next run succeeds, leaving the new run's files and no staging folder.
#[test]
fn a_run_killed_inside_its_commit_leaves_each_folder_one_runs_files() {
    let dir = tempfile::tempdir().unwrap();
    // One platform (tracked); the earlier run had only its first recording, so every folder's
    // files differ between the two.
    let one = |t: String| t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].to_string();
    let new_cfg = run_config(dir.path(), one);
    let text = std::fs::read_to_string(&new_cfg).unwrap();
    let route2 = text
        .find("[[platform.recording]]\nname = \"route2\"")
        .unwrap();
    let end = route2 + text[route2..].find("\n\n").unwrap() + 2;
    let old_cfg = dir.path().join("old.toml");
    std::fs::write(&old_cfg, format!("{}{}", &text[..route2], &text[end..])).unwrap();
    // Each case in its own folder, always `--out result` from there, so the reports (which
    // name their folders) of all cases are comparable byte for byte.
    let run_in = |base: &Path, cfg: &Path, abort: Option<u64>| {
        std::fs::create_dir_all(base).unwrap();
        let mut c = locomap();
        c.current_dir(base)
            .args(["run", "--config"])
            .arg(cfg)
            .args(["--out", "result"]);
        if let Some(k) = abort {
            c.env("LOCOMAP_ABORT_AFTER_COMMIT_STEPS", k.to_string());
        }
        c.output().unwrap()
    };
    let folders = ["", "tracked", "cost_tables/tracked"];
    let files_of = |base: &Path| -> Vec<BTreeMap<String, Vec<u8>>> {
        folders
            .iter()
            .map(|f| folder_files(&base.join("result").join(f)))
            .collect()
    };
    let reference = |cfg: &Path, name: &str| {
        let base = dir.path().join(name);
        let r = run_in(&base, cfg, None);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        files_of(&base)
    };
    let (old, new) = (reference(&old_cfg, "old"), reference(&new_cfg, "new"));
    assert!((0..3).all(|j| old[j] != new[j]));
    for k in 0..=4 {
        let base = dir.path().join(format!("k{k}"));
        assert!(run_in(&base, &old_cfg, None).status.success());
        let killed = run_in(&base, &new_cfg, Some(k));
        assert!(!killed.status.success(), "k = {k}: not killed");
        for (j, (got, f)) in files_of(&base).into_iter().zip(folders).enumerate() {
            assert!(
                got == old[j] || got == new[j],
                "k = {k}, folder `{f}`: neither the old nor the new run's files ({:?})",
                got.keys().collect::<Vec<_>>()
            );
        }
        if k == 2 || k == 4 {
            assert!(run_in(&base, &new_cfg, None).status.success(), "k = {k}");
            assert!(files_of(&base) == new, "k = {k}: after the next run");
            let stale: Vec<PathBuf> = tree(&base)
                .into_keys()
                .filter(|p| p.to_string_lossy().contains(".partial-"))
                .collect();
            assert!(stale.is_empty(), "k = {k}: {stale:?}");
        }
    }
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
}

/// `[table] fill_model = "bcm"` fills the tracked table's unmeasured classes with the committee
/// (provenance `predicted:bcm`, an sd column) and the map takes it; `locomap models` writes its
/// benchmark, the same bytes twice (timings apart), with the scores its per-class file implies.
#[test]
fn learned_models_fill_a_table_and_are_benchmarked_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let w = world().display().to_string();
    let platform = std::fs::read_to_string(world().join("platforms/tracked.toml")).unwrap();
    assert!(platform.contains("\nfallback_cost = 1.0\n"));
    let bcm_cfg = dir.path().join("tracked_bcm.toml");
    std::fs::write(
        &bcm_cfg,
        platform.replace(
            "\nfallback_cost = 1.0\n",
            "\nfallback_cost = 1.0\nfill_model = \"bcm\"\n",
        ),
    )
    .unwrap();
    let one = |t: String| {
        t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].replace(
            &format!("\"{w}/platforms/tracked.toml\""),
            &format!("\"{}\"", bcm_cfg.display()),
        )
    };
    let cfg = run_config(dir.path(), one);
    let d = |p: &str| dir.path().join(p).display().to_string();
    let cfg_s = cfg.display().to_string();
    let said = ok(&[
        "table",
        "--config",
        &cfg_s,
        "--platform",
        "tracked",
        "--out",
        &d("t"),
    ]);
    assert!(said.contains("predicted:bcm"), "{said}");
    let csv = std::fs::read_to_string(dir.path().join("t/cost_table.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (p, sd) = (
        header.iter().position(|h| *h == "provenance").unwrap(),
        header.iter().position(|h| *h == "cost_sd").unwrap(),
    );
    let mut predicted = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[p] == "predicted:bcm" {
            predicted += 1;
            let s: f64 = f[sd].parse().unwrap();
            assert!(s > 0.0 && s < 1.0, "{line}");
        }
    }
    assert!(predicted > 0, "{csv}");
    ok(&[
        "map",
        "--site",
        &format!("{w}/rasters/seetal/site.toml"),
        "--table",
        &d("t/cost_table.json"),
        "--out",
        &d("m.tif"),
    ]);
    // The confidence band: at cells across the map, one of the sds of the cell's land cover's
    // classes in cost_table.csv (land cover read by GDAL's own tool), or nodata.
    let lc_col = header.iter().position(|h| *h == "code").unwrap();
    let band = |b: usize, raster: &str, x: f64, y: f64| -> f64 {
        let out = std::process::Command::new("gdallocationinfo")
            .args(["-valonly", "-b", &b.to_string(), "-geoloc", raster])
            .args([x.to_string(), y.to_string()])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
    };
    let info = std::process::Command::new("gdalinfo")
        .arg(d("m.tif"))
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    let bands: Vec<&str> = info
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Description = "))
        .collect();
    let sd_band = bands
        .iter()
        .position(|b| *b == "cost_sd")
        .expect("a cost_sd band")
        + 1;
    assert_eq!(sd_band, bands.len(), "{bands:?}");
    let mut checked = 0;
    for i in 0..40 {
        let (x, y) = (468_700.0 + 48.0 * i as f64, 5_215_400.0 + 47.0 * i as f64);
        let code = band(1, &format!("{w}/rasters/seetal/land_cover.tif"), x, y);
        let v = band(sd_band, &d("m.tif"), x, y);
        if v == -9999.0 {
            continue;
        }
        let sds: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[lc_col].parse::<f64>().ok() == Some(code) && !f[sd].is_empty())
            .map(|f| f[sd].parse().unwrap())
            .collect();
        assert!(
            sds.iter().any(|s| (s - v).abs() < 1e-4),
            "({x}, {y}) land cover {code}: sd {v} not among {sds:?}"
        );
        checked += 1;
    }
    assert!(checked > 20, "{checked} cells checked");
    // plan --risk: K = 0 is the plain route, a larger K costs more; a map without the band is
    // refused naming it.
    let plan = |risk: Option<&str>, out: &str, map: &str| {
        let mut args = vec![
            "plan",
            "--map",
            map,
            "--from",
            "469163,5215971",
            "--to",
            "470105,5216601",
            "--snap",
            "--json",
            "--out",
        ];
        let o = d(out);
        args.push(&o);
        if let Some(k) = risk {
            args.extend(["--risk", k]);
        }
        locomap().args(&args).output().unwrap()
    };
    let cost_of = |o: &std::process::Output| -> f64 {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["cost"].as_f64().unwrap()
    };
    let plain = plan(None, "r0.geojson", &d("m.tif"));
    let zero = plan(Some("0"), "r1.geojson", &d("m.tif"));
    let risky = plan(Some("5"), "r2.geojson", &d("m.tif"));
    assert!(plain.status.success() && zero.status.success() && risky.status.success());
    assert_eq!(cost_of(&plain), cost_of(&zero));
    assert!(
        cost_of(&risky) > cost_of(&plain),
        "{} vs {}",
        cost_of(&risky),
        cost_of(&plain)
    );
    let bench = |out: &str| {
        ok(&[
            "models",
            "--config",
            &cfg_s,
            "--platform",
            "tracked",
            "--models",
            "linear,bcm",
            "--out",
            &d(out),
        ])
    };
    bench("b1");
    bench("b2");
    for f in ["models.csv", "models_classes.csv", "models_over_time.csv"] {
        let a = std::fs::read(dir.path().join("b1").join(f)).unwrap();
        assert_eq!(
            a,
            std::fs::read(dir.path().join("b2").join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(
        dir.path().join("b1/models.png").exists()
            && dir.path().join("b1/models_timing.csv").exists()
    );
    // models.csv's MAE and R are what models_classes.csv's rows add up to.
    let classes = std::fs::read_to_string(dir.path().join("b1/models_classes.csv")).unwrap();
    let models = std::fs::read_to_string(dir.path().join("b1/models.csv")).unwrap();
    for line in models.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let rows: Vec<Vec<f64>> = classes
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(3) == Some(f[0]))
            .map(|l| {
                l.split(',')
                    .skip(4)
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let n: f64 = classes
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(3) == Some(f[0]))
            .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
            .sum();
        let mae = rows.iter().map(|r| (r[1] - r[0]).abs()).sum::<f64>() / rows.len() as f64;
        let r = rows.iter().map(|r| r[3]).sum::<f64>() / n;
        let (got_mae, got_r): (f64, f64) = (f[2].parse().unwrap(), f[4].parse().unwrap());
        assert!(
            (got_mae - mae).abs() < 2e-4,
            "{}: MAE {got_mae} vs {mae}",
            f[0]
        );
        assert!(
            (got_r - r).abs() < 1e-4 && (0.0..=1.0).contains(&r),
            "{}: R {got_r} vs {r}",
            f[0]
        );
    }
}

/// Whether two JSON documents are equal, numbers to `rel` relative (absolute below 1); the
/// first difference's path otherwise.
fn json_close(
    a: &serde_json::Value,
    b: &serde_json::Value,
    rel: f64,
    path: &str,
) -> Result<(), String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0) {
                Ok(())
            } else {
                Err(format!("{path}: {x} vs {y}"))
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(k, (x, y))| json_close(x, y, rel, &format!("{path}[{k}]"))),
        (Value::Object(x), Value::Object(y)) if x.keys().eq(y.keys()) => x
            .iter()
            .try_for_each(|(k, v)| json_close(v, &y[k], rel, &format!("{path}.{k}"))),
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} vs {b}")),
    }
}

#[test]
fn a_table_updated_with_a_new_drive_equals_the_batch_build_with_the_same_frozen_cleaning() {
    let dir = tempfile::tempdir().unwrap();
    let d = |p: &str| dir.path().join(p).display().to_string();
    // One platform (tracked), with both routes, and with route1 only.
    let tracked = |t: String| t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].to_string();
    std::fs::create_dir_all(dir.path().join("all")).unwrap();
    std::fs::create_dir_all(dir.path().join("first")).unwrap();
    let all = run_config(&dir.path().join("all"), tracked);
    let first = run_config(&dir.path().join("first"), |t| {
        let t = tracked(t);
        let a = t.find("[[platform.recording]]\nname = \"route2\"").unwrap();
        let b = a + t[a..].find("\n\n").unwrap() + 2;
        format!("{}{}", &t[..a], &t[b..])
    });
    let (all_s, first_s) = (all.display().to_string(), first.display().to_string());
    let table = |cfg: &str, out: &str, frozen: Option<&str>| {
        let mut args = vec![
            "table",
            "--config",
            cfg,
            "--platform",
            "tracked",
            "--out",
            out,
        ];
        if let Some(f) = frozen {
            args.extend(["--frozen-cleaning", f]);
        }
        ok(&args)
    };
    table(&first_s, &d("first_table"), None);
    // Update a copy in place; the original stays as the frozen cleaning's source.
    std::fs::create_dir_all(dir.path().join("updated")).unwrap();
    for e in std::fs::read_dir(dir.path().join("first_table")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.path().join("updated").join(p.file_name().unwrap())).unwrap();
    }
    let updated = d("updated");
    let update_args = [
        "table",
        "update",
        "--table",
        &updated,
        "--config",
        &all_s,
        "--platform",
        "tracked",
        "--recordings",
        "route2",
    ];
    let said = ok(&update_args);
    assert!(
        said.contains("added route2") && said.contains("velocity.png"),
        "{said}"
    );
    assert!(!dir.path().join("updated/velocity.png").exists());
    table(&all_s, &d("batch"), Some(&d("first_table")));
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.path().join(p)).unwrap()).unwrap()
    };
    let (updated, batch, before) = (
        read("updated/cost_table.json"),
        read("batch/cost_table.json"),
        read("first_table/cost_table.json"),
    );
    if let Err(e) = json_close(&updated, &batch, 1e-9, "cost_table") {
        panic!("updated and frozen batch tables differ at {e}");
    }
    // The update did add the drive: more training samples than before, and a changed table.
    let n = |v: &serde_json::Value| -> u64 {
        v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["n"].as_u64().unwrap())
            .sum()
    };
    assert!(
        n(&updated) > n(&before) + 100,
        "{} vs {}",
        n(&updated),
        n(&before)
    );
    assert!(json_close(&updated, &before, 1e-9, "").is_err());
    // The frozen batch's own state continues like the updated one: the same classes, counts
    // and turn windows.
    let (su, sb) = (
        read("updated/table_state.json"),
        read("batch/table_state.json"),
    );
    if let Err(e) = json_close(&su, &sb, 1e-9, "table_state") {
        panic!("states differ at {e}");
    }
    // Adding the same drive twice is refused, naming it.
    let out = locomap().args(update_args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("`route2` is already in the table"),
        "{err}"
    );
}

/// The value at `path` in `v`: `.`-separated keys, each optionally `key[i]` (an index) or
/// `key[name]` (the element whose `name` or `platform` is `name`).
fn at_path<'a>(v: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    let mut cur = v;
    for seg in path.split('.') {
        let (key, pick) = match seg.split_once('[') {
            Some((k, rest)) => (k, Some(rest.trim_end_matches(']'))),
            None => (seg, None),
        };
        cur = &cur[key];
        if let Some(p) = pick {
            cur = match p.parse::<usize>() {
                Ok(i) => &cur[i],
                Err(_) => cur
                    .as_array()
                    .unwrap_or_else(|| panic!("{path}: `{key}` is no list"))
                    .iter()
                    .find(|e| e["name"] == p || e["platform"] == p)
                    .unwrap_or_else(|| panic!("{path}: no `{p}` in `{key}`")),
            };
        }
        assert!(!cur.is_null(), "{path}: `{seg}` not in the summary");
    }
    cur
}

/// Every number README.md and docs/*.md mark with `<!-- check NS: PATH = VALUE -->` for the
/// namespace `ns` (`run`: the demo config's run; `demo`: `locomap demo`, survey loop included)
/// equals the summary's value at PATH written with VALUE's decimals (a string at PATH must
/// contain VALUE), and VALUE stands in the text just before the marker (so the number a reader
/// sees is the one checked). A change that moves a number fails here until the docs say it.
fn marked_numbers_are_what_the_summary_says(summary: &serde_json::Value, ns: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    let (mut checked, mut wrong) = (0, Vec::new());
    let tag = format!("<!-- check {ns}: ");
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let mut from = 0;
        while let Some(at) = text[from..].find(&tag) {
            let start = from + at;
            let end = start + text[start..].find("-->").unwrap();
            let body = text[start + tag.len()..end].trim();
            let (path, value) = body.split_once(" = ").expect("PATH = VALUE");
            let before = &text[start.saturating_sub(1500)..start];
            let shown = before.contains(value);
            let v = at_path(summary, path.trim());
            let ok = match v {
                serde_json::Value::String(s) => s.contains(value),
                _ => {
                    let x = v.as_f64().unwrap_or_else(|| panic!("{path}: {v}"));
                    let decimals = value.split_once('.').map_or(0, |(_, d)| d.len());
                    format!("{x:.decimals$}") == value
                }
            };
            if !(ok && shown) {
                wrong.push(format!(
                    "{}: {path} = {value} (summary: {v}{})",
                    f.display(),
                    if shown {
                        ""
                    } else {
                        "; not in the text before it"
                    }
                ));
            }
            checked += 1;
            from = end;
        }
    }
    assert!(
        wrong.is_empty(),
        "marked numbers differ:\n{}",
        wrong.join("\n")
    );
    checked
}
