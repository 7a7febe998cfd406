//! `locomap map` (GeoTIFF, COG, tiles) and `locomap mosaic`.

use super::*;

#[test]
fn map_writes_heading_layers_and_a_preview() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("layers.tif");
    ok(run_in_root(&[
        "map",
        "--site",
        "rasters/seetal/site.toml",
        "--table",
        "cost_tables/legged/cost_table.csv",
        "--headings",
        "4",
        "--out",
        out_path.to_str().unwrap(),
    ]));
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
            // Band names, nodata and every metadata item as GDAL reads them, the QGIS style
            // beside it, and a route planned on the mosaic, equal the single map's.
            assert_eq!(gdal_header(&out), gdal_header(&p("whole.tif")), "4 tiles");
            let style = |name: &str| std::fs::read_to_string(p(name)).unwrap();
            assert_eq!(
                style("n4.qml"),
                style("whole.qml"),
                "the QGIS style beside each"
            );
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
    // The same tile in another CRS (labelled EPSG:32632, one UTM zone west; its cells, origin
    // and metadata as they were): another grid, though nothing else differs.
    let o = Command::new("gdal_translate")
        .args([
            "-q",
            "-a_srs",
            "EPSG:32632",
            &p("n4_tile2.tif"),
            &p("zone_tile2.tif"),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let refused = |tiles: &[String]| -> String {
        let r = locomap()
            .args(["-q", "mosaic", "--out", &p("refused.tif")])
            .args(tiles)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr).into_owned();
        assert_eq!(r.status.code(), Some(1), "{err}");
        assert!(!std::path::Path::new(&p("refused.tif")).exists());
        err
    };
    let zone = [
        "n4_tile1.tif",
        "zone_tile2.tif",
        "n4_tile3.tif",
        "n4_tile4.tif",
    ]
    .map(p);
    let err = refused(&zone);
    assert!(
        err.contains("zone_tile2.tif") && err.contains("EPSG:32632"),
        "{err}"
    );
    // A tile of the site cut into 3 among the 4 (the same rows, another N): refused, naming
    // both counts. The last of the 7 tiles relabelled to end 10 rows short (every tile there,
    // the rows not all covered): refused, naming the rows covered.
    map(&p("n3_tile2.tif"), &["--tile", "2/3"]);
    let mixed = [
        "n4_tile1.tif",
        "n3_tile2.tif",
        "n4_tile3.tif",
        "n4_tile4.tif",
    ]
    .map(p);
    let err = refused(&mixed);
    assert!(
        err.contains("n3_tile2.tif")
            && err.contains("tile 2/3 of a map of 2000 rows, the others are of 4 tiles"),
        "{err}"
    );
    let last = p("n7_tile7.tif");
    let rows = locomap::io::geotiff::metadata_item(std::path::Path::new(&last), "TILE_ROWS")
        .unwrap()
        .unwrap();
    let (first_row, end) = rows.split_once(',').unwrap();
    assert_eq!(end, "2000", "the last tile ends at the last row");
    let o = Command::new("gdal_translate")
        .args(["-q", "-mo", &format!("TILE_ROWS={first_row},1990"), &last])
        .arg(p("short_tile7.tif"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut short: Vec<String> = (1..=6).map(|i| p(&format!("n7_tile{i}.tif"))).collect();
    short.push(p("short_tile7.tif"));
    let err = refused(&short);
    assert!(
        err.contains("7 of 7 tiles given, covering rows 0–1990 of 2000"),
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
