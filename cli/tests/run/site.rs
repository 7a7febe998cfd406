//! `locomap site init` from WorldCover and CORINE with roads, then a run on the site.

use super::*;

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
