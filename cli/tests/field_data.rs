//! Field data as it comes (issue 33): rasters whose units, datums and extents are not the demo's,
//! written by GDAL's own tools (never by locomap), and what every reader does with them: DEMs in
//! feet are refused with the way out, CRSs in feet are refused or reprojected, a CRS without an
//! EPSG code is matched against the EPSG database, a land cover off the DEM is refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn locomap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
}

fn run(args: &[&str]) -> Output {
    locomap().current_dir(ROOT).args(args).output().unwrap()
}

/// Runs a GDAL tool, asserting success.
fn gdal(tool: &str, args: &[&str]) {
    let o = Command::new(tool).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{tool} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// stderr of a run that must fail with exit 1 and leave `not_written` absent.
fn refused(args: &[&str], not_written: &Path) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!not_written.exists(), "{} written", not_written.display());
    err
}

fn demo(name: &str) -> String {
    Path::new(ROOT)
        .join("rasters/seetal")
        .join(name)
        .display()
        .to_string()
}

/// A copy of `src` whose band 1 declares the unit type `unit`, through a VRT (GDAL writes a
/// VRT band's `<UnitType>` into the GeoTIFF it translates it to).
fn with_unit(dir: &Path, src: &str, unit: &str, name: &str) -> PathBuf {
    let vrt = dir.join(format!("{name}.vrt"));
    gdal(
        "gdal_translate",
        &["-q", "-of", "VRT", src, vrt.to_str().unwrap()],
    );
    let text = std::fs::read_to_string(&vrt).unwrap();
    let at = text.find("<VRTRasterBand").unwrap();
    let end = at + text[at..].find('>').unwrap() + 1;
    let edited = format!(
        "{}<UnitType>{unit}</UnitType>{}",
        &text[..end],
        &text[end..]
    );
    std::fs::write(&vrt, edited).unwrap();
    let out = dir.join(name);
    gdal(
        "gdal_translate",
        &["-q", vrt.to_str().unwrap(), out.to_str().unwrap()],
    );
    out
}

/// A WorldCover-like land cover on `dem`'s grid: every cell code 10 (tree cover).
fn tree_cover(dem: &str, out: &Path) {
    gdal(
        "gdal_translate",
        &[
            "-q",
            "-ot",
            "Byte",
            "-scale",
            "-100000",
            "100000",
            "10",
            "10",
            "-a_nodata",
            "none",
            dem,
            out.to_str().unwrap(),
        ],
    );
}

#[test]
fn a_dem_in_feet_is_refused_by_every_reader_with_the_conversion() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    // The demo DEM × 3.28084, its unit type `ft` (as USGS and county DEMs declare it).
    let scaled = p("scaled.tif");
    gdal(
        "gdal_translate",
        &[
            "-q",
            "-ot",
            "Float32",
            "-scale",
            "0",
            "1",
            "0",
            "3.28084",
            &demo("dem.tif"),
            scaled.to_str().unwrap(),
        ],
    );
    let dem_ft = with_unit(dir.path(), scaled.to_str().unwrap(), "ft", "dem_ft.tif");
    let ft = dem_ft.to_str().unwrap();
    let err = refused(
        &[
            "terrain",
            "--dem",
            ft,
            "--out",
            p("t.tif").to_str().unwrap(),
        ],
        &p("t.tif"),
    );
    assert!(
        err.contains("dem_ft.tif")
            && err.contains("elevations are in `ft`, not metres")
            && err.contains("A*0.3048")
            && err.contains("gdal_edit.py -units m"),
        "{err}"
    );
    // A site on it: map, site init.
    tree_cover(&demo("dem.tif"), &p("lc.tif"));
    let err = refused(
        &[
            "site",
            "init",
            "--dem",
            ft,
            "--land-cover",
            p("lc.tif").to_str().unwrap(),
            "--preset",
            "worldcover",
            "--out",
            p("s/site.toml").to_str().unwrap(),
        ],
        &p("s/site.toml"),
    );
    assert!(err.contains("`ft`, not metres"), "{err}");
    let site = std::fs::read_to_string(demo("site.toml"))
        .unwrap()
        .replace("dem = \"dem.tif\"", &format!("dem = \"{ft}\""))
        .replace(
            "land_cover = \"land_cover.tif\"",
            &format!("land_cover = \"{}\"", demo("land_cover.tif")),
        );
    std::fs::write(p("site.toml"), site).unwrap();
    let err = refused(
        &[
            "map",
            "--site",
            p("site.toml").to_str().unwrap(),
            "--table",
            "cost_tables/tracked/cost_table.json",
            "--out",
            p("m.tif").to_str().unwrap(),
        ],
        &p("m.tif"),
    );
    assert!(err.contains("dem_ft.tif") && err.contains("`ft`"), "{err}");
    // A unit type of metres passes (the same values, declared `metre`).
    let dem_m = with_unit(dir.path(), &demo("dem.tif"), "metre", "dem_m.tif");
    let o = run(&[
        "-q",
        "terrain",
        "--dem",
        dem_m.to_str().unwrap(),
        "--out",
        p("t_m.tif").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_crs_in_feet_is_refused_and_site_init_reprojects_it_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    // The demo DEM warped to UTM 33N measured in US survey feet (no EPSG code has that).
    let dem = p("dem_usft.tif");
    gdal(
        "gdalwarp",
        &[
            "-q",
            "-t_srs",
            "+proj=utm +zone=33 +datum=WGS84 +units=us-ft +no_defs",
            "-r",
            "bilinear",
            &demo("dem.tif"),
            dem.to_str().unwrap(),
        ],
    );
    let d = dem.to_str().unwrap();
    let err = refused(
        &["terrain", "--dem", d, "--out", p("t.tif").to_str().unwrap()],
        &p("t.tif"),
    );
    assert!(
        err.contains("dem_usft.tif") && err.contains("foot") && err.contains("--reproject"),
        "{err}"
    );
    tree_cover(&demo("dem.tif"), &p("lc.tif"));
    let lc = p("lc.tif");
    let base = [
        "site",
        "init",
        "--dem",
        d,
        "--land-cover",
        lc.to_str().unwrap(),
        "--preset",
        "worldcover",
    ];
    let init = |extra: &[String]| -> Vec<String> {
        base.iter()
            .map(|a| a.to_string())
            .chain(extra.iter().cloned())
            .collect()
    };
    let out = p("new/site.toml");
    let o_s = out.display().to_string();
    let args = init(&["--out".into(), o_s.clone()]);
    let err = refused(&args.iter().map(String::as_str).collect::<Vec<_>>(), &out);
    assert!(err.contains("foot") && err.contains("--reproject"), "{err}");
    // With --reproject: warped to EPSG:32633 in metres, into a folder that did not exist.
    let args = init(&["--reproject".into(), "--out".into(), o_s]);
    let o = run(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("crs = \"EPSG:32633\""), "{text}");
    let o = run(&["check", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// NAD27 / UTM zone 10N as an ESRI `.prj` writes it: no authority code anywhere.
const ESRI_NAD27_UTM10: &str = r#"PROJCS["NAD_1927_UTM_Zone_10N",GEOGCS["GCS_North_American_1927",DATUM["D_North_American_1927",SPHEROID["Clarke_1866",6378206.4,294.9786982]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",-123.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#;

#[test]
fn a_crs_without_an_epsg_code_is_matched_or_refused_naming_gdalsrsinfo() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    // The demo DEM placed in NAD27 / UTM 10N, its CRS given as the WKT `srs` written into the
    // VRT as it is (GDAL's `-a_srs` would add the authority codes on writing).
    let place = |srs: &str, name: &str| -> PathBuf {
        let out = p(name);
        gdal(
            "gdal_translate",
            &[
                "-q",
                "-of",
                "VRT",
                "-a_ullr",
                "500000",
                "4200000",
                "502000",
                "4198000",
                &demo("dem.tif"),
                out.to_str().unwrap(),
            ],
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let (a, b) = (text.find("<SRS").unwrap(), text.find("</SRS>").unwrap());
        let text = format!("{}<SRS>{srs}</SRS>{}", &text[..a], &text[b + 6..]);
        std::fs::write(&out, text).unwrap();
        out
    };
    let dem = place(ESRI_NAD27_UTM10, "dem_esri.vrt");
    let vrt = std::fs::read_to_string(&dem).unwrap();
    assert!(
        !vrt.contains("AUTHORITY") && !vrt.contains("26710"),
        "{vrt}"
    );
    tree_cover(dem.to_str().unwrap(), &p("lc.tif"));
    let out = p("site/site.toml");
    let o = run(&[
        "site",
        "init",
        "--dem",
        dem.to_str().unwrap(),
        "--land-cover",
        p("lc.tif").to_str().unwrap(),
        "--preset",
        "worldcover",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("matched EPSG:26710") && stdout.contains("confidence"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("crs = \"EPSG:26710\""), "{text}");
    // GDAL's own identification agrees.
    let o = Command::new("gdalsrsinfo")
        .args(["-e", dem.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("EPSG:26710"));
    // A transverse Mercator no EPSG code defines: refused, naming gdalsrsinfo.
    let custom = place(
        r#"PROJCS["custom",GEOGCS["GCS_North_American_1927",DATUM["D_North_American_1927",SPHEROID["Clarke_1866",6378206.4,294.9786982]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",0.0],PARAMETER["Central_Meridian",-122.77],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#,
        "dem_custom.vrt",
    );
    let err = refused(
        &[
            "terrain",
            "--dem",
            custom.to_str().unwrap(),
            "--out",
            p("t.tif").to_str().unwrap(),
        ],
        &p("t.tif"),
    );
    assert!(
        err.contains("dem_custom.vrt")
            && err.contains("matches no EPSG code")
            && err.contains("gdalsrsinfo -e"),
        "{err}"
    );
}

#[test]
fn a_land_cover_off_the_dem_is_refused_and_one_on_part_of_it_warned() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    // The demo DEM spans x 468650–470650 (EPSG:32633): a land cover 100 km east, and one 1 km
    // east (half of it on the DEM).
    let shifted = |dx: f64, name: &str| -> PathBuf {
        let full = p(&format!("{name}.full.tif"));
        tree_cover(&demo("dem.tif"), &full);
        let out = p(name);
        let (x0, y0) = (468650.0 + dx, 5217350.0);
        gdal(
            "gdal_translate",
            &[
                "-q",
                "-a_ullr",
                &x0.to_string(),
                &y0.to_string(),
                &(x0 + 2000.0).to_string(),
                &(y0 - 2000.0).to_string(),
                full.to_str().unwrap(),
                out.to_str().unwrap(),
            ],
        );
        out
    };
    let (_, grid) = locomap::io::geotiff::open_projected(Path::new(&demo("dem.tif"))).unwrap();
    assert_eq!(
        (grid.min_x, grid.max_y),
        (468650.0, 5217350.0),
        "demo DEM moved"
    );
    let far = shifted(100_000.0, "far.tif");
    let out = p("s/site.toml");
    let err = refused(
        &[
            "site",
            "init",
            "--dem",
            &demo("dem.tif"),
            "--land-cover",
            far.to_str().unwrap(),
            "--preset",
            "worldcover",
            "--out",
            out.to_str().unwrap(),
        ],
        &out,
    );
    assert!(
        err.contains("far.tif")
            && err.contains("no land-cover cell falls on the DEM")
            && err.contains("x 568650–570650")
            && err.contains("x 468650–470650"),
        "{err}"
    );
    let half = shifted(1000.0, "half.tif");
    let o = run(&[
        "site",
        "init",
        "--dem",
        &demo("dem.tif"),
        "--land-cover",
        half.to_str().unwrap(),
        "--preset",
        "worldcover",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning") && err.contains("(50.0 %) have no land cover"),
        "{err}"
    );
}

/// The sample recording's IMU rewritten as an automotive/PX4 IMU writes it (x forward, y right,
/// z down: y and z of the rates and accelerations negated, as text), read with `--imu-axes frd`,
/// gives the ROS recording's samples byte for byte; read as ROS it does not (its turns flip).
#[test]
fn an_imu_in_another_frame_is_read_as_declared() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    let text = std::fs::read_to_string(Path::new(ROOT).join("recordings/sample/imu.csv")).unwrap();
    // The sign flipped as text (zeros too: -0 read back negated is +0, as in the original).
    let neg = |v: &str| match v.strip_prefix('-') {
        Some(rest) => rest.to_string(),
        None => format!("-{v}"),
    };
    let mut frd = String::new();
    for (k, line) in text.lines().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let row: Vec<String> = if k == 0 {
            cells.iter().map(|c| c.to_string()).collect()
        } else {
            cells
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    if [2, 3, 5, 6].contains(&j) {
                        neg(c)
                    } else {
                        c.to_string()
                    }
                })
                .collect()
        };
        frd.push_str(&row.join(","));
        frd.push('\n');
    }
    std::fs::write(p("imu_frd.csv"), frd).unwrap();
    let features = |imu: &str, extra: &[&str], out: &str| {
        let mut args = vec![
            "-q",
            "features",
            "--gnss",
            "recordings/sample/gnss.csv",
            "--imu",
            imu,
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let ros = features("recordings/sample/imu.csv", &[], &p("ros.csv"));
    let declared = features(&p("imu_frd.csv"), &["--imu-axes", "frd"], &p("frd.csv"));
    assert!(
        ros == declared,
        "frd read as declared differs from the ROS recording"
    );
    let misread = features(&p("imu_frd.csv"), &[], &p("misread.csv"));
    assert!(ros != misread, "the frame must matter (turns change sign)");
    // A mount that is no frame is refused, naming the flag.
    let o = run(&[
        "features",
        "--gnss",
        "recordings/sample/gnss.csv",
        "--imu",
        "recordings/sample/imu.csv",
        "--imu-axes",
        "x,x,z",
        "--out",
        &p("bad.csv"),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--imu-axes") && err.contains("x,x,z"), "{err}");
}

/// A Husky's bag (written by rosbags: scripts/odometry_bag.py) with wheel odometry
/// (`nav_msgs/Odometry`) and no GNSS velocity: named on `--velocity-topic`, the odometry's speed
/// becomes the wheel speed, bit for bit what rosbags wrote, never the receiver's speed; the
/// `wheel` estimator averages it over each window (by hand below), and refuses a recording
/// without it.
#[test]
fn wheel_odometry_is_the_wheel_speed_never_the_receiver_speed() {
    use locomap::io::columns::read_numeric_columns;
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let bag = "tests/fixtures/bags/husky_odom.bag";
    let odom = "/husky_velocity_controller/odom";
    let o = run(&[
        "-q",
        "ingest",
        "--bag",
        bag,
        "--velocity-topic",
        odom,
        "--out",
        p("named").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expected = read_numeric_columns(
        &Path::new(ROOT).join("tests/fixtures/bags/husky_odom_speed.csv"),
        &["t", "wheel_speed_mps"],
        &[],
    )
    .unwrap()
    .required;
    let gnss = p("named/gnss.parquet");
    let read = read_numeric_columns(&gnss, &["t", "wheel_speed_mps"], &["speed_mps"]).unwrap();
    assert_eq!(
        read.required, expected,
        "the odometry's sqrt(vx² + vy²), bit for bit"
    );
    assert!(read.optional[0].is_none(), "no receiver speed from wheels");
    // Not named: odometry is no receiver velocity, so it is not chosen by itself.
    let o = run(&[
        "-q",
        "ingest",
        "--bag",
        bag,
        "--out",
        p("plain").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = read_numeric_columns(
        &p("plain/gnss.parquet"),
        &["t"],
        &["speed_mps", "wheel_speed_mps"],
    )
    .unwrap();
    assert!(read.optional.iter().all(Option::is_none));
    // The wheel estimator: the mean wheel speed of the fixes in [t − 0.5, t + 0.5] s.
    let cfg = std::fs::read_to_string(Path::new(ROOT).join("platforms/wheeled.toml"))
        .unwrap()
        .replace(
            "smoothness_method = \"sal\"",
            "smoothness_method = \"sal\"\nvelocity_estimator = \"wheel\"",
        )
        .replace("seed = 12", "seed = 12\nenabled = false")
        .replace("min_speed_mps = 0.1 ", "min_speed_mps = 0.0 ");
    std::fs::write(p("wheel.toml"), cfg).unwrap();
    let features = |gnss: &Path, out: &Path| {
        run(&[
            "-q",
            "features",
            "--gnss",
            gnss.to_str().unwrap(),
            "--imu",
            p("named/imu.parquet").to_str().unwrap(),
            "--platform",
            p("wheel.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let o = features(&gnss, &p("samples.csv"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let samples = read_numeric_columns(&p("samples.csv"), &["t", "speed_mps"], &[])
        .unwrap()
        .required;
    assert!(!samples[0].is_empty());
    for (t, v) in samples[0].iter().zip(&samples[1]) {
        let inside: Vec<f64> = expected[0]
            .iter()
            .zip(&expected[1])
            .filter(|(ft, _)| **ft >= t - 0.5 && **ft <= t + 0.5)
            .map(|(_, s)| *s)
            .collect();
        let mean = inside.iter().sum::<f64>() / inside.len() as f64;
        assert!(
            (v - mean).abs() < 6e-5,
            "t {t}: {v} vs the fixes' mean {mean}"
        );
    }
    // A recording without wheel speeds is refused under the wheel estimator.
    let o = features(&p("plain/gnss.parquet"), &p("none.csv"));
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("gnss.parquet") && err.contains("wheel_speed_mps") && err.contains("Odometry"),
        "{err}"
    );
}
