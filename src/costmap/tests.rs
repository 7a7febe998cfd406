use super::*;
use crate::io::geotiff::{Band, read_band, write_bands};
use crate::table::{FillRules, LandCover, fill_partial};
use std::collections::{BTreeMap, BTreeSet};

/// A plane rising 0.14 m/m to the east (8.0°), forest west of column 300, lake east of it, a
/// nodata hole; 600 × 300 cells so the map spans several blocks.
fn world(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf, CostTable) {
    let g = GridSpec {
        min_x: 500_000.0,
        max_y: 5_200_000.0,
        cell_m: 2.0,
        cols: 600,
        rows: 300,
        epsg: 32633,
    };
    let dem: Vec<f32> = (0..g.cols * g.rows)
        .map(|i| {
            let (c, r) = (i % g.cols, i / g.cols);
            if (100..104).contains(&c) && (50..54).contains(&r) {
                NODATA
            } else {
                0.28 * c as f32
            }
        })
        .collect();
    let lc: Vec<u8> = (0..g.cols * g.rows)
        .map(|i| if i % g.cols < 300 { 1 } else { 2 })
        .collect();
    let (dp, lp) = (dir.join("dem.tif"), dir.join("lc.tif"));
    write_bands(
        &dp,
        &g,
        &[Band {
            description: "z",
            values: &dem,
        }],
        &WriteOptions {
            nodata: Some(NODATA as f64),
            ..Default::default()
        },
    )
    .unwrap();
    write_bands(
        &lp,
        &g,
        &[Band {
            description: "lc",
            values: &lc,
        }],
        &Default::default(),
    )
    .unwrap();
    let lcs = vec![
        LandCover {
            code: 1,
            abbr: "NF".into(),
            name: "forest".into(),
            blocked: false,
        },
        LandCover {
            code: 2,
            abbr: "L".into(),
            name: "lake".into(),
            blocked: true,
        },
    ];
    let known: BTreeMap<(u8, i32), f64> =
        (-3..=3).map(|c| ((1u8, c), 0.3 + 0.1 * c as f64)).collect();
    let t = fill_partial(
        &lcs,
        &crate::config::paper::slope_edges_deg(),
        &known,
        &BTreeSet::new(),
        FillRules {
            extrapolate: true,
            fallback_cost: 1.0,
        },
    );
    (dp, lp, t)
}

#[test]
fn layers_follow_the_heading_and_the_rules() {
    let dir = tempfile::tempdir().unwrap();
    let (dp, lp, t) = world(dir.path());
    let out = dir.path().join("layers.tif");
    let u8_out = dir.path().join("layers_u8.tif");
    let s = write_layers(
        &dp,
        &lp,
        &[2],
        &t,
        &out,
        &MapOptions {
            headings: 8,
            uint8: Some(&u8_out),
            preview: true,
            progress: None,
        },
    )
    .unwrap();
    assert_eq!(s.headings, 8);
    let names = crate::io::geotiff::band_descriptions(&out).unwrap();
    assert_eq!(
        names,
        ["N", "NE", "E", "SE", "S", "SW", "W", "NW", "max_uphill"]
    );
    let band = |k: usize| read_band::<f32>(&out, k + 1).unwrap().values;
    let (n, e, w, up) = (band(0), band(2), band(6), band(8));
    let i = 150 * 600 + 200; // forest, interior
    assert!(
        (e[i] - 0.4).abs() < 1e-6,
        "east climbs 8°: class +1, {}",
        e[i]
    );
    assert!(
        (w[i] - 0.2).abs() < 1e-6,
        "west descends: class −1, {}",
        w[i]
    );
    assert!(
        (n[i] - 0.3).abs() < 1e-6,
        "north is level: class 0, {}",
        n[i]
    );
    assert!(
        (up[i] - 0.4).abs() < 1e-6,
        "display: max over uphill headings"
    );
    let lake = 150 * 600 + 450;
    assert!(
        (0..9).all(|k| band(k)[lake] == 1.0),
        "blocked land cover costs 1 in every layer"
    );
    let hole = 51 * 600 + 101;
    assert!(
        (0..9).all(|k| band(k)[hole] == NODATA),
        "nodata stays nodata"
    );
    let around = 51 * 600 + 99; // its 3×3 window touches the hole: Horn replaces, not nodata
    assert!(e[around] != NODATA);
    let b8 = read_band::<u8>(&u8_out, 3).unwrap();
    assert_eq!(b8.values[i], (0.4f32 * 254.0).round() as u8);
    assert_eq!(b8.values[hole], NODATA_U8);
    assert_eq!(b8.nodata, Some(255.0));
}

#[test]
fn lookup_compares_tangents_with_the_class_edges() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, t) = world(dir.path());
    let l = CostLookup::new(&t);
    let at = |deg: f64| l.cost(1, deg.to_radians().tan());
    assert!((at(0.0) - 0.3).abs() < 1e-6);
    assert!((at(3.0) - 0.4).abs() < 1e-6, "closed-open: 3° is class +1");
    assert!((at(2.999) - 0.3).abs() < 1e-6);
    assert!((at(-15.0) - 0.1).abs() < 1e-6, "−15° is class −2");
    assert!(
        (at(-50.0) - 0.0).abs() < 1e-6,
        "beyond the outer edge: outer class"
    );
    assert!((at(60.0) - 0.6).abs() < 1e-6);
    assert_eq!(
        l.cost(99, 0.0),
        1.0,
        "a land cover the table does not know costs 1"
    );
}
