//! End-to-end tests of the embedded demo world: determinism, golden rasters, site statistics,
//! georeferencing, recordings and truth tables.

use locomap::config::{PlatformConfig, RunConfig, SiteConfig};
use locomap::io::geotiff::read_band;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One world generated for the whole test binary (seed 42, no full recordings).
/// In Cargo's folder for test files, replaced at the next run (a static is never dropped: a
/// temporary folder would be left behind at every run).
fn world() -> &'static (PathBuf, locomap_sim::WorldSummary) {
    static W: OnceLock<(PathBuf, locomap_sim::WorldSummary)> = OnceLock::new();
    W.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("demo-world");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let s = locomap_sim::simulate(&dir, 42, false).unwrap();
        (dir, s)
    })
}

fn files_under(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p)
            } else {
                out.push(p.strip_prefix(root).unwrap().to_path_buf())
            }
        }
    }
    out.sort();
    out
}

#[test]
fn same_seed_gives_byte_identical_files() {
    let (a, _) = world();
    let b = tempfile::tempdir().unwrap();
    locomap_sim::simulate(b.path(), 42, false).unwrap();
    let fa = files_under(a.as_path());
    assert_eq!(fa, files_under(b.path()));
    assert!(fa.len() > 30, "{fa:?}");
    for f in &fa {
        assert!(
            std::fs::read(a.as_path().join(f)).unwrap() == std::fs::read(b.path().join(f)).unwrap(),
            "{} differs",
            f.display()
        );
    }
}

#[test]
fn committed_demo_data_is_what_the_simulator_makes() {
    let (a, _) = world();
    for f in files_under(a.as_path()) {
        if f.starts_with("previews") {
            continue;
        }
        let committed = repo().join(&f);
        assert!(committed.is_file(), "{} is not committed", f.display());
        assert!(
            std::fs::read(&committed).unwrap() == std::fs::read(a.as_path().join(&f)).unwrap(),
            "{} is stale: run `locomap simulate --out . --seed 42`",
            f.display()
        );
    }
}

#[test]
fn site_statistics_match_an_alpine_slope() {
    let (_dir, s) = world();
    assert!(
        (15.0..=25.0).contains(&s.mean_slope_deg),
        "mean slope {}",
        s.mean_slope_deg
    );
    assert!(s.share_steeper_15 >= 0.30, "{}", s.share_steeper_15);
    let share = |a: &str| s.land_cover_share.iter().find(|(k, _)| k == a).unwrap().1;
    for (abbr, target) in [("NF", 0.21), ("HV", 0.18), ("AM", 0.13), ("LV", 0.13)] {
        assert!(
            (share(abbr) - target).abs() < 0.02,
            "{abbr} {}",
            share(abbr)
        );
    }
    for (abbr, _) in &s.land_cover_share {
        assert!(share(abbr) > 0.0, "{abbr} missing");
    }
}

/// Graded ways blend into the hillside: 99.5 % of the cells at most 45°, and steeper than 50°
/// only on cliffs (C) and building walls, apart from a handful of cells (< 0.05 %).
#[test]
fn slopes_stay_below_50_degrees_outside_cliffs() {
    let (dir, _) = world();
    let site = SiteConfig::load(&dir.as_path().join("rasters/seetal/site.toml")).unwrap();
    let dem = read_band::<f32>(&site.dem_path(), 1).unwrap();
    let lc = read_band::<u8>(&site.land_cover_path(), 1).unwrap();
    let g = locomap::terrain::horn_gradient(
        &dem.values,
        dem.grid.cols,
        dem.grid.rows,
        dem.grid.cell_m,
        dem.nodata.map(|v| v as f32),
    );
    let code = |abbr: &str| site.legend.iter().find(|l| l.abbr == abbr).unwrap().code;
    let (cliff, building) = (code("C"), code("B"));
    let mut slopes: Vec<f32> = (0..dem.values.len()).map(|i| g.slope_deg(i)).collect();
    let odd = (0..dem.values.len())
        .filter(|&i| slopes[i] > 50.0 && lc.values[i] != cliff && lc.values[i] != building)
        .count();
    slopes.sort_by(f32::total_cmp);
    let p995 = slopes[slopes.len() * 995 / 1000];
    assert!((35.0..=45.0).contains(&p995), "p99.5 slope {p995}");
    assert!(
        (odd as f64) < 0.0005 * slopes.len() as f64,
        "{odd} non-cliff cells steeper than 50°"
    );
}

#[test]
fn every_platform_drives_both_routes() {
    let (_, s) = world();
    for r in &s.recordings {
        assert!(
            r.length_m > 1_500.0 && r.length_m < 4_000.0,
            "{} {}: {:.0} m",
            r.platform,
            r.route,
            r.length_m
        );
    }
}

#[test]
fn rasters_are_georeferenced_in_utm33_around_the_seetal_alps() {
    let (dir, s) = world();
    let site = SiteConfig::load(&dir.as_path().join("rasters/seetal/site.toml")).unwrap();
    assert_eq!(site.legend.len(), 17);
    assert_eq!(site.legend.iter().filter(|l| l.blocked).count(), 7);
    let dem = read_band::<f32>(&site.dem_path(), 1).unwrap();
    let lc = read_band::<u8>(&site.land_cover_path(), 1).unwrap();
    assert_eq!(dem.grid, s.grid);
    assert_eq!(lc.grid, s.grid);
    assert_eq!(dem.grid.epsg, 32633);
    assert!(dem.grid.cols as f64 * dem.grid.cell_m >= 2000.0 && dem.grid.cell_m <= 2.0);
    let (cx, cy) = (dem.grid.min_x + 1000.0, dem.grid.max_y - 1000.0);
    let ll = locomap::geo_crs::to_wgs84(32633, &[(cx, cy)]).unwrap()[0];
    assert!(
        (ll.0 - 14.6).abs() < 0.01 && (ll.1 - 47.1).abs() < 0.01,
        "{ll:?}"
    );
    assert!(
        lc.values.iter().all(|&c| site.by_code(c).is_some()),
        "every code is in the legend"
    );
}

#[test]
fn demo_configs_load_and_validate() {
    let (dir, _) = world();
    let run = RunConfig::load(&dir.as_path().join("demo.toml")).unwrap();
    assert_eq!(run.platforms.len(), 4);
    for p in &run.platforms {
        let cfg = PlatformConfig::load(&run.resolve(&p.config)).unwrap();
        assert_eq!(cfg.platform.name, p.name);
        assert_eq!(cfg.platform.max_speed_mps, 2.0);
        assert_eq!(p.recordings.len(), 2);
        let r = &p.routes[0];
        assert!((r.from[0] - r.to[0]).hypot(r.from[1] - r.to[1]) >= 600.0);
        assert_eq!(r.experts.len(), 3);
        for e in &r.experts {
            let text = std::fs::read_to_string(run.resolve(e)).unwrap();
            let gj: geojson::GeoJson = text.parse().unwrap();
            let geojson::GeoJson::FeatureCollection(fc) = gj else {
                panic!("not a collection")
            };
            let geom = fc.features[0].geometry.as_ref().unwrap();
            let geojson::GeometryValue::LineString {
                coordinates: coords,
            } = &geom.value
            else {
                panic!("not a line")
            };
            assert!(coords.len() >= 5, "{} vertices", coords.len());
        }
    }
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    (
        head,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}

#[test]
fn sample_recording_has_the_promised_rates_and_columns() {
    let (dir, _) = world();
    let (gh, g) = read_csv(&dir.as_path().join("recordings/sample/gnss.csv"));
    let (ih, imu) = read_csv(&dir.as_path().join("recordings/sample/imu.csv"));
    assert_eq!(gh, ["t", "lat", "lon", "alt"]);
    assert_eq!(ih, ["t", "gx", "gy", "gz", "ax", "ay", "az"]);
    let t = |rows: &Vec<Vec<String>>, k: usize| rows[k][0].parse::<f64>().unwrap();
    let span = t(&imu, imu.len() - 1) - t(&imu, 0);
    assert!((imu.len() as f64 / span - 100.0).abs() < 1.0);
    let gspan = t(&g, g.len() - 1) - t(&g, 0);
    assert!(
        g.len() as f64 / gspan <= 20.5 && g.len() as f64 / gspan > 15.0,
        "GNSS dropouts are allowed, not a higher rate"
    );
    for r in &g {
        let (lat, lon): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        assert!((lat - 47.1).abs() < 0.02 && (lon - 14.6).abs() < 0.02);
    }
}

#[test]
fn truth_tables_follow_the_behaviour_models() {
    let (dir, _) = world();
    let get = |platform: &str| {
        read_csv(
            &dir.as_path()
                .join(format!("recordings/{platform}/truth.csv")),
        )
        .1
    };
    let find = |rows: &Vec<Vec<String>>, lc: &str, k: &str| {
        rows.iter()
            .find(|r| r[0] == lc && r[1] == k)
            .unwrap()
            .clone()
    };
    for p in ["tracked", "wheeled", "legged", "ackermann"] {
        let rows = get(p);
        assert_eq!(rows.len(), 70, "10 land covers x 7 slope classes");
        let ro = find(&rows, "RO", "0");
        let speed_ro: f64 = ro[3].parse().unwrap();
        assert!(speed_ro > 0.9 && speed_ro <= 2.0, "{p}: {speed_ro}");
        let sal_ro: f64 = ro[4].parse().unwrap();
        assert!(sal_ro <= -1.0, "SAL is at most -1");
    }
    // Hard limits: the Ackermann platform cannot enter forest, the legged one high vegetation.
    assert_eq!(find(&get("ackermann"), "NF", "0")[2], "false");
    assert_eq!(find(&get("legged"), "HV", "0")[2], "false");
    assert_eq!(find(&get("tracked"), "NF", "2")[2], "true");
    // The wheeled platform is shaken more off-road than on the road: SAL more negative.
    let w = get("wheeled");
    let sal = |lc: &str| find(&w, lc, "0")[4].parse::<f64>().unwrap();
    assert!(
        sal("NF") < sal("RO") - 0.3,
        "NF {} RO {}",
        sal("NF"),
        sal("RO")
    );
}
