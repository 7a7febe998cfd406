//! `locomap terrain`: its bands, reprojection, and gdaldem's Horn slope as the reference.

use super::*;

#[test]
fn terrain_writes_four_named_bands() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("terrain.tif");
    ok(run_in_root(&[
        "terrain",
        "--dem",
        "rasters/seetal/dem.tif",
        "--out",
        out_path.to_str().unwrap(),
    ]));
    assert_eq!(
        locomap::io::geotiff::band_descriptions(&out_path).unwrap(),
        ["slope_deg", "aspect_deg", "dz_dx", "dz_dy"]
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
