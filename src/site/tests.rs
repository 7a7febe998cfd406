//! `site init` on rasters written here through GDAL: a WorldCover-coded tile in EPSG:4326 over a
//! UTM DEM (coarser: nearest neighbour), a CORINE-coded one in EPSG:3035 finer than the DEM
//! (mode), and a road layer in WGS84. Expected values come from the source rasters read at the
//! DEM cells' centres (nearest) or counted per DEM cell (mode), not from the code under test.

use super::*;
use crate::config::SiteConfig;
use crate::io::geotiff::{Band, WriteOptions, read_band, write_bands};

/// A 2 m DEM, 300 × 200 cells, in EPSG:32633 near the demo site.
fn dem(dir: &Path, cell_m: f64, cols: usize, rows: usize) -> (PathBuf, GridSpec) {
    let g = GridSpec {
        min_x: 469_000.0,
        max_y: 5_216_800.0,
        cell_m,
        cols,
        rows,
        epsg: 32633,
    };
    let v: Vec<f32> = (0..cols * rows)
        .map(|i| 1200.0 + 0.05 * (i % cols) as f32)
        .collect();
    let p = dir.join("dem.tif");
    write_bands(
        &p,
        &g,
        &[Band {
            description: "dem",
            values: &v,
        }],
        &WriteOptions::default(),
    )
    .unwrap();
    (p, g)
}

fn job(dir: &Path, dem: PathBuf, lc: PathBuf, preset: Preset) -> SiteInit {
    SiteInit {
        dem,
        land_cover: lc,
        preset: Some(preset),
        mapping: None,
        ways: None,
        ways_mapping: None,
        way_field: "highway".into(),
        reproject: false,
        name: None,
        out: dir.join("site").join("site.toml"),
        force: false,
    }
}

#[test]
fn worldcover_in_wgs84_goes_onto_the_utm_dem_by_nearest_neighbour() {
    let dir = tempfile::tempdir().unwrap();
    let (dem_path, g) = dem(dir.path(), 2.0, 300, 200);
    // WorldCover-like tile: 0.0001° cells (≈ 7.6 × 11 m here) covering the DEM and more.
    let lc_grid = GridSpec {
        min_x: 14.590,
        max_y: 47.105,
        cell_m: 0.0001,
        cols: 200,
        rows: 150,
        epsg: 4326,
    };
    let code_at = |c: usize, r: usize| -> u8 {
        match (c / 20 + r / 20) % 4 {
            0 => 10,
            1 => 30,
            2 => 80,
            _ => 60,
        }
    };
    let lc: Vec<u8> = (0..lc_grid.cols * lc_grid.rows)
        .map(|i| code_at(i % lc_grid.cols, i / lc_grid.cols))
        .collect();
    let lc_path = dir.path().join("worldcover.tif");
    write_bands(
        &lc_path,
        &lc_grid,
        &[Band {
            description: "Map",
            values: &lc,
        }],
        &WriteOptions {
            nodata: Some(0.0),
            ..Default::default()
        },
    )
    .unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let r = init(&job(dir.path(), dem_path, lc_path, Preset::WorldCover)).unwrap();
    assert_eq!(r.resampling, "near");
    assert!(
        (r.land_cover_cell_m - 8.5).abs() < 1.5,
        "{}",
        r.land_cover_cell_m
    );
    let out = read_band::<u8>(&dir.path().join("site/land_cover.tif"), 1).unwrap();
    // Expected: the WorldCover cell under each DEM cell centre, recoded by the preset.
    let centres: Vec<(f64, f64)> = (0..g.cols * g.rows)
        .map(|i| g.cell_centre(i % g.cols, i / g.cols))
        .collect();
    let lonlat = crate::geo_crs::to_wgs84(32633, &centres).unwrap();
    let target = |wc: u8| match wc {
        10 => 1,  // NF
        30 => 8,  // LV
        80 => 12, // L
        60 => 7,  // DV
        _ => 0,
    };
    let wrong = lonlat
        .iter()
        .zip(&out.values)
        .filter(|((lon, lat), got)| {
            let (c, r) = lc_grid.cell_of(*lon, *lat).unwrap();
            target(code_at(c, r)) != **got
        })
        .count();
    // Cells whose centre falls within floating-point reach of a source cell edge may go either way.
    assert!(
        wrong * 1000 <= out.values.len(),
        "{wrong} of {} cells differ",
        out.values.len()
    );
    assert_eq!(r.no_land_cover, 0);
    let site = SiteConfig::load(&dir.path().join("site/site.toml")).unwrap();
    assert_eq!(site.site.crs, "EPSG:32633");
    crate::terrain::raster::SiteRasters::open(&site).unwrap();
    let mapping = std::fs::read_to_string(dir.path().join("site/land_cover_mapping.csv")).unwrap();
    assert!(
        mapping.starts_with("code,name,abbr\n10,Tree cover,NF\n"),
        "{mapping}"
    );
    // A second init over it is refused without --force.
    let again = init(&job(
        dir.path(),
        dir.path().join("dem.tif"),
        dir.path().join("worldcover.tif"),
        Preset::WorldCover,
    ));
    assert!(again.unwrap_err().to_string().contains("--force"));
}

#[test]
fn corine_finer_than_the_dem_takes_the_mode_and_roads_are_burnt_in() {
    let dir = tempfile::tempdir().unwrap();
    // A 20 m DEM, 40 × 30 cells; CORINE grid codes at 5 m in EPSG:3035.
    let (dem_path, g) = dem(dir.path(), 20.0, 40, 30);
    let corners = crate::geo_crs::transform(
        32633,
        3035,
        &[
            (g.min_x - 200.0, g.max_y + 200.0),
            (g.min_x + 1000.0, g.max_y - 800.0),
        ],
    )
    .unwrap();
    let lc_grid = GridSpec {
        min_x: corners[0].0.floor(),
        max_y: corners[0].1.ceil(),
        cell_m: 5.0,
        cols: 320,
        rows: 300,
        epsg: 3035,
    };
    // Stripes 3 cells of 23 (coniferous forest) then 1 of 18 (pastures): a DEM cell holds ~16 of
    // them, so its mode is 23 everywhere, never 18.
    let lc: Vec<u8> = (0..lc_grid.cols * lc_grid.rows)
        .map(|i| if (i % lc_grid.cols) % 4 == 3 { 18 } else { 24 })
        .collect();
    let lc_path = dir.path().join("clc.tif");
    write_bands(
        &lc_path,
        &lc_grid,
        &[Band {
            description: "clc",
            values: &lc,
        }],
        &WriteOptions {
            nodata: Some(48.0),
            ..Default::default()
        },
    )
    .unwrap();
    // Two ways in WGS84 GeoJSON: a track along the DEM's row 10 and a primary road along column 30,
    // and one proposed road that is not burnt.
    let ll = |x: f64, y: f64| crate::geo_crs::to_wgs84(32633, &[(x, y)]).unwrap()[0];
    let y10 = g.cell_centre(0, 10).1;
    let x30 = g.cell_centre(30, 0).0;
    let track = [ll(g.min_x, y10), ll(g.min_x + 800.0, y10)];
    let primary = [ll(x30, g.max_y), ll(x30, g.max_y - 600.0)];
    let line = |pts: &[(f64, f64)], hw: &str| {
        format!(
            r#"{{"type":"Feature","properties":{{"highway":"{hw}"}},"geometry":{{"type":"LineString","coordinates":[[{},{}],[{},{}]]}}}}"#,
            pts[0].0, pts[0].1, pts[1].0, pts[1].1
        )
    };
    let ways = dir.path().join("ways.geojson");
    std::fs::write(
        &ways,
        format!(
            r#"{{"type":"FeatureCollection","features":[{},{},{}]}}"#,
            line(&track, "track"),
            line(&primary, "primary"),
            line(&track, "proposed")
        ),
    )
    .unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let mut j = job(dir.path(), dem_path, lc_path, Preset::Corine);
    j.ways = Some(ways);
    let r = init(&j).unwrap();
    assert_eq!(r.resampling, "mode");
    let out = read_band::<u8>(&dir.path().join("site/land_cover.tif"), 1)
        .unwrap()
        .values;
    let at = |c: usize, r: usize| out[r * g.cols + c];
    // Grid code 24 is 312 coniferous forest → NF (1); track → DR (3); primary (9 m) → RO (5).
    assert_eq!(at(5, 20), 1);
    assert_eq!(at(5, 10), 3);
    assert_eq!(at(30, 20), 5);
    assert_eq!(at(30, 10), 5, "the road is burnt after the track");
    assert!(!out.contains(&8), "pastures never win the mode");
    assert_eq!(r.ways_skipped, vec![("proposed".to_string(), 1)]);
    let dr = r.ways.iter().find(|w| w.0 == "DR").unwrap();
    assert_eq!((dr.1, dr.2), (1, 40));
    let site = SiteConfig::load(&dir.path().join("site/site.toml")).unwrap();
    crate::terrain::raster::SiteRasters::open(&site).unwrap();
}

#[test]
fn codes_outside_the_mapping_are_named_with_their_cells() {
    let dir = tempfile::tempdir().unwrap();
    let (dem_path, g) = dem(dir.path(), 10.0, 20, 20);
    let lc: Vec<u8> = (0..400).map(|i| if i < 10 { 77 } else { 10 }).collect();
    let lc_path = dir.path().join("lc.tif");
    write_bands(
        &lc_path,
        &g,
        &[Band {
            description: "lc",
            values: &lc,
        }],
        &WriteOptions::default(),
    )
    .unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let e = init(&job(dir.path(), dem_path, lc_path, Preset::WorldCover))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("lc.tif") && e.contains("77 (10 cells)") && e.contains("--mapping"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path().join("site")).unwrap().count(),
        0
    );
}

#[test]
fn a_geographic_dem_is_warped_to_utm_only_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let g = GridSpec {
        min_x: 14.59,
        max_y: 47.105,
        cell_m: 0.0001,
        cols: 100,
        rows: 80,
        epsg: 4326,
    };
    let dem_values: Vec<f32> = (0..g.cols * g.rows)
        .map(|i| 1000.0 + i as f32 * 0.01)
        .collect();
    let lc: Vec<u8> = vec![10; g.cols * g.rows];
    let (dem_path, lc_path) = (dir.path().join("dem_wgs84.tif"), dir.path().join("wc.tif"));
    let dem_band = Band {
        description: "dem",
        values: &dem_values,
    };
    write_bands(&dem_path, &g, &[dem_band], &WriteOptions::default()).unwrap();
    let lc_band = Band {
        description: "lc",
        values: &lc,
    };
    write_bands(&lc_path, &g, &[lc_band], &WriteOptions::default()).unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let mut j = job(dir.path(), dem_path, lc_path, Preset::WorldCover);
    let e = init(&j).unwrap_err().to_string();
    assert!(
        e.contains("dem_wgs84.tif") && e.contains("geographic"),
        "{e}"
    );
    j.reproject = true;
    let r = init(&j).unwrap();
    assert_eq!(r.grid.epsg, 32633);
    let site = SiteConfig::load(&dir.path().join("site/site.toml")).unwrap();
    assert_eq!(site.site.dem, PathBuf::from("dem_utm.tif"));
    crate::terrain::raster::SiteRasters::open(&site).unwrap();
    let out = read_band::<u8>(&dir.path().join("site/land_cover.tif"), 1)
        .unwrap()
        .values;
    // Tree cover everywhere inside the warped DEM's footprint; the UTM grid's corners lie
    // outside the lon/lat rectangle and have no land cover.
    assert!(out.iter().all(|&c| c == 1 || c == 0));
    assert!(out.iter().filter(|&&c| c == 1).count() * 10 > out.len() * 8);
}

/// A DEM whose CRS was assigned as a PROJ string (as some national products are written) is
/// read as the EPSG CRS it equals.
#[test]
fn a_crs_given_as_a_proj_string_is_read_as_its_epsg_code() {
    let dir = tempfile::tempdir().unwrap();
    let (dem_path, _) = dem(dir.path(), 10.0, 20, 20);
    let bare = dir.path().join("dem_proj.tif");
    let o = std::process::Command::new("gdal_translate")
        .args([
            "-q",
            "-a_srs",
            "+proj=utm +zone=33 +datum=WGS84 +units=m +no_defs",
        ])
        .arg(&dem_path)
        .arg(&bare)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        crate::io::geotiff::open_projected(&bare).unwrap().1.epsg,
        32633
    );
}

/// Without a preset or a mapping, the raster's own category names and colours are the legend.
#[test]
fn a_raster_with_category_names_brings_its_own_legend() {
    let dir = tempfile::tempdir().unwrap();
    let (dem_path, g) = dem(dir.path(), 10.0, 20, 20);
    let lc: Vec<u8> = (0..400).map(|i| if i % 20 < 10 { 1 } else { 2 }).collect();
    let lc_path = dir.path().join("lc.tif");
    let pal = [(1u8, 10u8, 120u8, 30u8), (2, 200, 200, 40)];
    let band = Band {
        description: "lc",
        values: &lc,
    };
    let opts = WriteOptions {
        nodata: Some(0.0),
        palette: Some(&pal),
        ..Default::default()
    };
    write_bands(&lc_path, &g, &[band], &opts).unwrap();
    std::fs::write(
        dir.path().join("lc.tif.aux.xml"),
        "<PAMDataset><PAMRasterBand band=\"1\"><CategoryNames><Category></Category>\
         <Category>Spruce forest</Category><Category>Hay meadow</Category></CategoryNames>\
         </PAMRasterBand></PAMDataset>",
    )
    .unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let mut j = job(dir.path(), dem_path, lc_path, Preset::WorldCover);
    j.preset = None;
    init(&j).unwrap();
    let site = SiteConfig::load(&dir.path().join("site/site.toml")).unwrap();
    let got: Vec<(u8, &str, &str, &str)> = site
        .legend
        .iter()
        .map(|e| (e.code, e.abbr.as_str(), e.name.as_str(), e.color.as_str()))
        .collect();
    assert_eq!(
        got,
        [
            (1, "SF", "Spruce forest", "#0a781e"),
            (2, "HM", "Hay meadow", "#c8c828")
        ]
    );
    let out = read_band::<u8>(&dir.path().join("site/land_cover.tif"), 1)
        .unwrap()
        .values;
    assert_eq!(out, lc);
    assert!(!dir.path().join("site/land_cover_mapping.csv").exists());
}

/// The demo site through an identity mapping on its own grid comes back pixel for pixel: GDAL's
/// own checksum of the written land cover equals the original's.
#[test]
fn an_identity_mapping_on_the_dem_grid_returns_the_land_cover_unchanged() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("rasters/seetal");
    let dir = tempfile::tempdir().unwrap();
    let mapping = dir.path().join("identity.csv");
    let rows: String = presets::target_legend()
        .iter()
        .take(17)
        .map(|e| format!("{},{},{}\n", e.code, e.name, e.abbr))
        .collect();
    std::fs::write(&mapping, format!("code,name,abbr\n{rows}")).unwrap();
    std::fs::create_dir_all(dir.path().join("site")).unwrap();
    let mut j = job(
        dir.path(),
        root.join("dem.tif"),
        root.join("land_cover.tif"),
        Preset::WorldCover,
    );
    j.preset = None;
    j.mapping = Some(mapping);
    let r = init(&j).unwrap();
    assert_eq!(r.resampling, "near");
    let checksum = |p: &Path| {
        let o = std::process::Command::new("gdalinfo")
            .arg("-checksum")
            .arg(p)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        text.lines()
            .find_map(|l| l.trim().strip_prefix("Checksum=").map(str::to_string))
            .unwrap()
    };
    assert_eq!(
        checksum(&dir.path().join("site/land_cover.tif")),
        checksum(&root.join("land_cover.tif"))
    );
}

/// Letters only, lower case: the products' labels and ours differ in commas ("Beaches, dunes,
/// sands") and nothing else.
fn label_key(s: &str) -> String {
    s.chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect()
}

/// (code, label) rows of a legend CSV transcribed from a product's documentation, the label in
/// column `label` (a quoted label may hold commas).
fn legend_rows(text: &str, code: usize, label: usize) -> Vec<(u16, String)> {
    text.lines()
        .skip(1)
        .map(|l| {
            let mut cells = Vec::new();
            let mut cell = String::new();
            let mut quoted = false;
            for ch in l.chars() {
                match ch {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cell)),
                    c => cell.push(c),
                }
            }
            cells.push(cell);
            (cells[code].parse().unwrap(), cells[label].clone())
        })
        .collect()
}

/// A preset's name is the spelling the README and docs/formats.md give `--preset`
/// (`worldcover|corine`); `site init` names its mapping's source by it. (cargo-mutants found
/// `Preset::name` returning "" or "xyzzy" surviving.)
#[test]
fn preset_names_are_their_documented_command_line_spellings() {
    assert_eq!(Preset::WorldCover.name(), "worldcover");
    assert_eq!(Preset::Corine.name(), "corine");
}

/// Every code of each product names the class the product's own legend gives it
/// (tests/fixtures/legends/, transcribed from the EEA's clc_legend.csv and the WorldCover
/// manual): CORINE's 44 level-3 codes, its 1–44 grid codes (a grid code shifted by one names
/// the neighbouring class and fails here), WorldCover's 11 codes; the product's nodata codes
/// are the preset's.
#[test]
fn every_product_code_maps_as_its_published_legend_says() {
    let clc = legend_rows(
        include_str!("../../tests/fixtures/legends/clc_legend.csv"),
        0,
        2,
    );
    let level3 = legend_rows(
        include_str!("../../tests/fixtures/legends/clc_legend.csv"),
        1,
        2,
    );
    let (classes, nodata): (Vec<_>, Vec<_>) = clc.iter().partition(|(g, _)| *g <= 44);
    assert_eq!(classes.len(), 44);
    let name_of = |rows: &[MappingRow], code: u16| {
        rows.iter()
            .find(|r| r.code == code)
            .map(|r| label_key(&r.name))
    };
    let grid: Vec<u16> = classes.iter().map(|(g, _)| *g).collect();
    let by_grid = Preset::Corine.mapping(&grid);
    assert_eq!(by_grid.len(), 44);
    for (g, label) in &classes {
        assert_eq!(
            name_of(&by_grid, *g),
            Some(label_key(label)),
            "grid code {g}"
        );
    }
    let l3: Vec<u16> = level3
        .iter()
        .filter(|(c, _)| *c < 900)
        .map(|(c, _)| *c)
        .collect();
    let by_level3 = Preset::Corine.mapping(&l3);
    for (c, label) in level3.iter().filter(|(c, _)| *c < 900) {
        assert_eq!(
            name_of(&by_level3, *c),
            Some(label_key(label)),
            "CLC code {c}"
        );
    }
    for (g, label) in &nodata {
        assert_eq!(label, "NODATA");
        assert!(
            Preset::Corine.nodata_codes(true).contains(g),
            "grid code {g}"
        );
    }
    assert!(Preset::Corine.nodata_codes(false).contains(&999));
    let wc = legend_rows(
        include_str!("../../tests/fixtures/legends/worldcover_legend.csv"),
        0,
        1,
    );
    assert_eq!(wc.len(), 11);
    let codes: Vec<u16> = wc.iter().map(|(c, _)| *c).collect();
    let mapping = Preset::WorldCover.mapping(&codes);
    assert_eq!(mapping.len(), 11, "no code the product lacks");
    for (c, label) in &wc {
        assert_eq!(
            name_of(&mapping, *c),
            Some(label_key(label)),
            "WorldCover {c}"
        );
    }
}
