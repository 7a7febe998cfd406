//! The coverage against a closed form: a site whose DEM is one tilted plane, so every cell has
//! the same slope in each heading (atan of the gradient along the heading), three land covers
//! in stripes, and a cost table written by hand as JSON. The expected band values, class counts
//! and shares are worked out here from the plane, the paper's slope edges and the basis each
//! provenance has in docs/method.md — not from the code under test.

use super::*;
use crate::io::geotiff::{Band, GridSpec, read_band, write_bands};

/// 300 × 8 cells of 2 m: two blocks across (256 + 44 columns), so the band is written at an
/// offset too.
const COLS: usize = 300;
const ROWS: usize = 8;

/// The plane's gradient: dz/dx (east) 0.1, dz/dy (north) 0.2.
const GRADIENT: (f64, f64) = (0.1, 0.2);

/// Land cover of a cell: 1 west of column 150, 2 east of it; 9 (blocked, not in the table) in
/// rows 0–2 of columns 280–299 and at the four corners (where the Horn kernel repeats the
/// corner's column instead of extrapolating the plane, so their gradient is not the plane's:
/// a blocked cell's basis does not depend on it); 0 (the raster's nodata) at (100, 5).
fn land_cover(c: usize, r: usize) -> u8 {
    let corner = (c == 0 || c + 1 == COLS) && (r == 0 || r + 1 == ROWS);
    if (c, r) == (100, 5) {
        0
    } else if corner || (r < 3 && c >= 280) {
        9
    } else if c < 150 {
        1
    } else {
        2
    }
}

/// The DEM's own nodata cell, inside the blocked stripe (its neighbours' gradient, which the
/// kernel fills from the centre, cannot change a blocked cell's basis).
const DEM_HOLE: (usize, usize) = (290, 1);

/// The slope class of a slope [deg] under the paper's edges −45, −15, −10, −3, 3, 10, 15, 45
/// (classes −3 … 3; a class holds its lower edge).
fn class_of(deg: f64) -> i32 {
    let inner = [-15.0, -10.0, -3.0, 3.0, 10.0, 15.0];
    inner.iter().filter(|&&e| deg >= e).count() as i32 - 3
}

/// The slope [deg] driving along bearing `k · 45°` (clockwise from north) up the plane.
fn slope_in_heading(k: usize) -> f64 {
    let b = (45.0 * k as f64).to_radians();
    (GRADIENT.0 * b.sin() + GRADIENT.1 * b.cos())
        .atan()
        .to_degrees()
}

/// The table's provenance of (land cover, slope class); the classes the plane does not reach
/// are measured.
fn provenance(lc: u8, class: i32) -> &'static str {
    match (lc, class) {
        (1, -2) => "measured",
        (1, -1) => "saturated",
        (1, 1) => "interpolated",
        (1, 2) => "over_limit",
        (2, -2) => "not_traversable",
        (2, 1) => "measured",
        (2, 2) => "fallback",
        _ => "measured",
    }
}

/// docs/method.md's basis of a provenance, as `coverage.tif` codes it: blocked 1, measured 2,
/// marked 3, filled 4, unknown 5.
fn basis_code(provenance: &str) -> u8 {
    match provenance {
        "measured" | "saturated" | "over_limit" => 2,
        "not_traversable" => 3,
        "interpolated" | "extrapolated" => 4,
        "fallback" => 5,
        p => panic!("{p}"),
    }
}

fn write_site(dir: &Path) -> SiteConfig {
    write_site_sized(dir, (COLS, ROWS), land_cover)
}

/// The plane on `cols × rows` cells of 2 m with land cover `lc(c, r)`, [`DEM_HOLE`] its DEM's
/// nodata, and the site file naming both.
fn write_site_sized(
    dir: &Path,
    (cols, rows): (usize, usize),
    lc_of: fn(usize, usize) -> u8,
) -> SiteConfig {
    let height = 2.0 * rows as f64;
    let grid = GridSpec {
        min_x: 600_000.0,
        max_y: 5_100_000.0 + height,
        cell_m: 2.0,
        cols,
        rows,
        epsg: 32632,
    };
    let (mut z, mut lc) = (Vec::new(), Vec::new());
    for r in 0..rows {
        for c in 0..cols {
            let (x, y) = (2.0 * c as f64 + 1.0, height - 2.0 * r as f64 - 1.0);
            let hole = (c, r) == DEM_HOLE;
            z.push(if hole {
                -9999.0
            } else {
                (GRADIENT.0 * x + GRADIENT.1 * y + 300.0) as f32
            });
            lc.push(lc_of(c, r));
        }
    }
    let nodata = |v: f64| crate::io::geotiff::WriteOptions {
        nodata: Some(v),
        ..Default::default()
    };
    let dem = [Band {
        description: "elevation_m",
        values: &z,
    }];
    write_bands(&dir.join("dem.tif"), &grid, &dem, &nodata(-9999.0)).unwrap();
    let land = [Band {
        description: "land_cover",
        values: &lc,
    }];
    write_bands(&dir.join("lc.tif"), &grid, &land, &nodata(0.0)).unwrap();
    let toml = r##"
[site]
name = "plane"
dem = "dem.tif"
land_cover = "lc.tif"
crs = "EPSG:32632"

[[legend]]
code = 1
abbr = "A"
name = "A"
color = "#00aa00"

[[legend]]
code = 2
abbr = "B"
name = "B"
color = "#aaaa00"

[[legend]]
code = 9
abbr = "W"
name = "Water"
blocked = true
color = "#0000ff"
"##;
    std::fs::write(dir.join("site.toml"), toml).unwrap();
    SiteConfig::load(&dir.join("site.toml")).unwrap()
}

/// The table as JSON text: land covers 1 and 2, the paper's seven slope classes.
fn table() -> CostTable {
    let mut cells = Vec::new();
    for lc in [1u8, 2] {
        for class in -3..=3 {
            cells.push(format!(
                r#"{{"land_cover": {lc}, "slope_class": {class}, "cost": 0.5,
                    "provenance": "{}", "n": 7, "l": null, "sd": null}}"#,
                provenance(lc, class)
            ));
        }
    }
    let json = format!(
        r#"{{"platform": "p", "slope_classes": [-3, -2, -1, 0, 1, 2, 3],
            "slope_edges_deg": [-45, -15, -10, -3, 3, 10, 15, 45],
            "land_covers": [{{"code": 1, "abbr": "A", "name": "A", "blocked": false}},
                            {{"code": 2, "abbr": "B", "name": "B", "blocked": false}}],
            "features": [], "cells": [{}], "scaling": null, "model": null, "min_samples": 6,
            "aggregate": "mean", "extrapolate": true, "fallback_cost": 1.0,
            "config_hash": "h"}}"#,
        cells.join(",")
    );
    serde_json::from_str(&json).unwrap()
}

/// Per heading, the basis code of land cover `lc` on the plane.
fn heading_codes(lc: u8) -> Vec<u8> {
    (0..8)
        .map(|k| basis_code(provenance(lc, class_of(slope_in_heading(k)))))
        .collect()
}

#[test]
fn coverage_of_a_plane_is_its_closed_form() {
    // The plane's classes per heading N, NE, … NW (11.3°, 12.0°, 5.7°, −4.0°, −11.3°, −12.0°,
    // −5.7°, 4.0°): none within 1° of an edge, so rounding cannot move one.
    let classes: Vec<i32> = (0..8).map(|k| class_of(slope_in_heading(k))).collect();
    assert_eq!(classes, [2, 2, 1, -1, -2, -2, -1, 1]);
    let dir = tempfile::tempdir().unwrap();
    let site = write_site(dir.path());
    let table = table();
    let tif = dir.path().join("coverage.tif");
    let cov = coverage(&site, None, &table, 8, Some(&tif)).unwrap();

    let (basis, measured) = (
        read_band::<u8>(&tif, 1).unwrap().values,
        read_band::<u8>(&tif, 2).unwrap().values,
    );
    let mut cells_of = [0u64; 256];
    for r in 0..ROWS {
        for c in 0..COLS {
            let (i, lc) = (r * COLS + c, land_cover(c, r));
            let expected = if lc == 0 || (c, r) == DEM_HOLE {
                (255, 255)
            } else if lc == 9 {
                (1, 0)
            } else {
                let codes = heading_codes(lc);
                let m = codes.iter().filter(|&&b| b == 2).count() as u8;
                (*codes.iter().max().unwrap(), m)
            };
            assert_eq!(
                (basis[i], measured[i]),
                expected,
                "cell ({c}, {r}), land cover {lc}"
            );
            if expected.0 != 255 {
                cells_of[lc as usize] += 1;
            }
        }
    }
    // By hand: land cover 1's weakest is "filled" (its class 1, NE… NW), 6 headings measured;
    // land cover 2's is "unknown" (class 2 is the fallback), 4 measured.
    assert_eq!(heading_codes(1), [2, 2, 4, 2, 2, 2, 2, 4]);
    assert_eq!(heading_codes(2), [5, 5, 2, 2, 3, 3, 2, 2]);

    let data = cells_of[1] + cells_of[2] + cells_of[9];
    assert_eq!(cov.data_cells, data);
    assert_eq!(cov.headings, ["N", "NE", "E", "SE", "S", "SW", "W", "NW"]);
    for class in &cov.classes {
        let (lc, k) = (class.land_cover, class.slope_class);
        let per: Vec<u64> = (0..8)
            .map(|h| {
                if classes[h] == k {
                    cells_of[lc as usize]
                } else {
                    0
                }
            })
            .collect();
        assert_eq!(class.per_heading, per, "class ({lc}, {k})");
        assert_eq!(class.cell_headings, per.iter().sum::<u64>());
        assert_eq!(class.basis as u8 + 1, basis_code(provenance(lc, k)));
        let share = 100.0 * class.cell_headings as f64 / (8 * data) as f64;
        assert!(
            (cov.class_pct(class) - share).abs() < 1e-12,
            "class ({lc}, {k})"
        );
    }
    // Cell-headings per basis: blocked 8 per water cell; measured 6 + 4, filled 2, marked 2,
    // unknown 2 per cell of land cover 1 and 2.
    let (a, b, w) = (cells_of[1] as f64, cells_of[2] as f64, cells_of[9] as f64);
    let total = 8.0 * data as f64;
    let expected = [
        (Basis::Blocked, 8.0 * w),
        (Basis::Measured, 6.0 * a + 4.0 * b),
        (Basis::Marked, 2.0 * b),
        (Basis::Filled, 2.0 * a),
        (Basis::Unknown, 2.0 * b),
    ];
    for (basis, n) in expected {
        let pct = 100.0 * n / total;
        assert!(
            (cov.pct(basis) - pct).abs() < 1e-12,
            "{basis:?}: {}",
            cov.pct(basis)
        );
    }
}

/// The data cells of each land cover on the 300 × 8 plane (not the raster's nodata, not the
/// DEM's hole), counted from [`land_cover`].
fn data_cells_per_land_cover() -> [u64; 256] {
    let mut cells_of = [0u64; 256];
    for r in 0..ROWS {
        for c in 0..COLS {
            let lc = land_cover(c, r);
            if lc != 0 && (c, r) != DEM_HOLE {
                cells_of[lc as usize] += 1;
            }
        }
    }
    cells_of
}

/// The basis names `coverage.csv` writes, from the codes of docs/method.md.
fn basis_name(code: u8) -> &'static str {
    ["", "blocked", "measured", "marked", "filled", "unknown"][code as usize]
}

#[test]
fn coverage_csv_and_tif_metadata_are_the_plane_s_shares_and_the_codes_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let site = write_site(dir.path());
    let table = table();
    let tif = dir.path().join("coverage.tif");
    let cov = coverage(&site, None, &table, 8, Some(&tif)).unwrap();
    let csv = dir.path().join("coverage.csv");
    write_coverage_csv(&csv, &cov, &table).unwrap();

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 14, "one row per class of the table");
    let classes: Vec<i32> = (0..8).map(|k| class_of(slope_in_heading(k))).collect();
    let cells_of = data_cells_per_land_cover();
    let data = (cells_of[1] + cells_of[2] + cells_of[9]) as f64;
    let names = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];
    let number = |row: &[&str], name: &str| row[col(name)].parse::<f64>().unwrap();
    for (i, row) in rows.iter().enumerate() {
        let (lc, k) = (1 + i as u8 / 7, i as i32 % 7 - 3);
        assert_eq!(row[col("code")], lc.to_string());
        assert_eq!(row[col("slope_class")], k.to_string());
        assert_eq!(row[col("n")], "7");
        assert_eq!(row[col("provenance")], provenance(lc, k));
        assert_eq!(row[col("basis")], basis_name(basis_code(provenance(lc, k))));
        let headings_in_class = classes.iter().filter(|&&c| c == k).count() as f64;
        let share = 100.0 * headings_in_class * cells_of[lc as usize] as f64 / (8.0 * data);
        // Written with 3 decimals: within half a unit of the last.
        assert!(
            (number(row, "map_share_pct") - share).abs() <= 5e-4 + 1e-12,
            "row {i}"
        );
        for (h, name) in names.iter().enumerate() {
            let per = if classes[h] == k {
                cells_of[lc as usize] as f64
            } else {
                0.0
            };
            let got = number(row, &format!("share_{name}_pct"));
            assert!(
                (got - 100.0 * per / data).abs() <= 5e-4 + 1e-12,
                "row {i}, {name}"
            );
        }
    }

    let mut items = crate::io::geotiff::metadata_items(&tif).unwrap();
    items.retain(|(k, _)| {
        ["PLATFORM", "CONFIG_HASH", "BASIS_CODES", "HEADINGS"].contains(&k.as_str())
    });
    items.sort();
    let expected = [
        (
            "BASIS_CODES",
            "1=blocked,2=measured,3=marked,4=filled,5=unknown",
        ),
        ("CONFIG_HASH", "h"),
        ("HEADINGS", "8"),
        ("PLATFORM", "p"),
    ];
    let expected: Vec<(String, String)> = expected
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    assert_eq!(items, expected);
    let bands = crate::io::geotiff::band_descriptions(&tif).unwrap();
    assert_eq!(bands, ["basis", "measured_headings"]);
    for band in [1, 2] {
        let nodata = read_band::<u8>(&tif, band).unwrap().nodata;
        assert_eq!(nodata, Some(255.0), "band {band}'s nodata");
    }
}

/// 1300 × 7 cells: the preview keeps every 3rd cell (⌈1300 / 600⌉) of each 3rd row.
fn wide_land_cover(c: usize, r: usize) -> u8 {
    if (c, r) == (99, 3) {
        0
    } else if r == 3 && c.is_multiple_of(5) {
        9
    } else if c % 11 < 5 {
        1
    } else {
        2
    }
}

#[test]
fn the_preview_is_every_third_cell_of_the_basis_band_on_a_site_1300_cells_wide() {
    let dir = tempfile::tempdir().unwrap();
    let (cols, rows) = (1300, 7);
    let site = write_site_sized(dir.path(), (cols, rows), wide_land_cover);
    let tif = dir.path().join("coverage.tif");
    let cov = coverage(&site, None, &table(), 8, Some(&tif)).unwrap();
    let basis = read_band::<u8>(&tif, 1).unwrap().values;
    // ⌈1300 / 3⌉ = 434 columns, ⌈7 / 3⌉ = 3 rows, of 3 · 2 m.
    assert_eq!(cov.preview_size, (434, 3, 6.0));
    assert_eq!(cov.preview.len(), 434 * 3);
    let mut seen = std::collections::BTreeSet::new();
    for (i, &p) in cov.preview.iter().enumerate() {
        let (r, c) = (3 * (i / 434), 3 * (i % 434));
        assert_eq!(
            p,
            basis[r * cols + c],
            "preview cell {i}: band cell ({c}, {r})"
        );
        seen.insert(p);
    }
    // Blocked water, land cover 1's filled, land cover 2's unknown, nodata, and measured on
    // the raster's edge (where the Horn kernel repeats the edge cells, so the gradient across
    // the edge is half the plane's and its slopes fall in measured classes).
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), [1, 2, 4, 5, 255]);
}
