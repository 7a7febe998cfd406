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
    let grid = GridSpec {
        min_x: 600_000.0,
        max_y: 5_100_016.0,
        cell_m: 2.0,
        cols: COLS,
        rows: ROWS,
        epsg: 32632,
    };
    let (mut z, mut lc) = (Vec::new(), Vec::new());
    for r in 0..ROWS {
        for c in 0..COLS {
            let (x, y) = (2.0 * c as f64 + 1.0, 16.0 - 2.0 * r as f64 - 1.0);
            let hole = (c, r) == DEM_HOLE;
            z.push(if hole {
                -9999.0
            } else {
                (GRADIENT.0 * x + GRADIENT.1 * y + 300.0) as f32
            });
            lc.push(land_cover(c, r));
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
