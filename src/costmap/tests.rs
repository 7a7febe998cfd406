use super::*;
use crate::io::geotiff::{Band, read_band, write_bands};
use crate::table::{FillRules, LandCover, Provenance, fill_partial};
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
    let known: BTreeMap<(u8, i32), (f64, Provenance)> = (-3..=3)
        .map(|c| ((1u8, c), (0.3 + 0.1 * c as f64, Provenance::Measured)))
        .collect();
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
            unknown: UnknownCost::Impassable,
            preview: true,
            progress: None,
            compress: Default::default(),
            threads: None,
            tile: None,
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
        (0..9).all(|k| matches!(reserved(band(k)[lake]), Some((Reserved::Impassable, _)))),
        "blocked land cover is impassable in every layer"
    );
    let hole = 51 * 600 + 101;
    assert!(
        (0..9).all(|k| band(k)[hole] == NODATA),
        "nodata stays nodata"
    );
    let around = 51 * 600 + 99; // its 3×3 window touches the hole: Horn replaces, not nodata
    assert!(e[around] != NODATA);
    let b8 = read_band::<u8>(&u8_out, 3).unwrap();
    assert_eq!(b8.values[i], (0.4f32 * 253.0).round() as u8);
    assert_eq!(b8.values[hole], NODATA_U8);
    assert_eq!(b8.values[lake], IMPASSABLE_U8);
    let meta = |k| crate::io::geotiff::metadata_item(&out, k).unwrap();
    assert_eq!(meta("LAYOUT").as_deref(), Some(LAYOUT));
    assert!(
        meta("IMPASSABLE_VALUES")
            .unwrap()
            .starts_with("2 + (land-cover code * 100")
    );
    assert_eq!(meta("LAND_COVERS").as_deref(), Some("1=forest;2=lake"));
    // The planner reads the mark: the lake is never entered, the forest is.
    let map = crate::plan::LayeredMap::read(&out, UnknownCost::Impassable).unwrap();
    assert_eq!(map.cost(2, lake), f32::INFINITY);
    assert!((map.cost(2, i) - 0.4).abs() < 1e-6);
    assert_eq!(b8.nodata, Some(255.0));
}

#[test]
fn lookup_compares_tangents_with_the_class_edges() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, t) = world(dir.path());
    let l = CostLookup::new(&t, UnknownCost::Impassable);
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
        reserved(l.cost(99, 0.0)),
        Some((Reserved::Impassable, (99, 3))),
        "a land cover the table does not know is impassable, class 0 (index 3 of −3…3)"
    );
}

/// Cost 1 is not impassable: a saturated class plans at 1, an over-limit or blocked one never,
/// a never-driven one is unknown unless `map.unknown` gives it a cost.
#[test]
fn passability_is_the_class_property_not_cost_1() {
    let lcs = [LandCover {
        code: 1,
        abbr: "M".into(),
        name: "meadow".into(),
        blocked: false,
    }];
    let known: BTreeMap<(u8, i32), (f64, Provenance)> = [
        ((1u8, 0), (0.4, Provenance::Measured)),
        ((1, 1), (1.0, Provenance::Saturated)),
        ((1, 2), (1.0, Provenance::OverLimit)),
    ]
    .into_iter()
    .collect();
    let rules = FillRules {
        extrapolate: false,
        fallback_cost: 1.0,
    };
    let edges = crate::config::paper::slope_edges_deg();
    let t = fill_partial(&lcs, &edges, &known, &BTreeSet::new(), rules);
    assert_eq!(t.cell(1, 1).unwrap().provenance, Provenance::Saturated);
    assert_eq!(t.cell(1, -3).unwrap().provenance, Provenance::Fallback);
    let at = |l: &CostLookup, deg: f64| l.cost(1, deg.to_radians().tan());
    let l = CostLookup::new(&t, UnknownCost::Impassable);
    assert_eq!(at(&l, 0.0), 0.4);
    assert_eq!(at(&l, 5.0), 1.0, "saturated: drivable at cost 1");
    // Reserved values carry the class: 12° is class +2 (index 5 of −3…3), −25° class −3
    // (index 0): 2 + (1 · 100 + 5) / 32768 and 1.5 + (1 · 100 + 0) / 65536.
    assert_eq!(at(&l, 12.0), 2.0 + 105.0 / 32768.0, "over its safety limit");
    assert_eq!(at(&l, -25.0), 1.5 + 100.0 / 65536.0, "never driven");
    assert_eq!(reserved(at(&l, 12.0)), Some((Reserved::Impassable, (1, 5))));
    assert_eq!(reserved(at(&l, -25.0)), Some((Reserved::Unknown, (1, 0))));
    assert_eq!(reserved(0.7), None);
    // The largest class of all still decodes: code 255, index 99.
    assert_eq!(
        reserved(impassable_value(255, 99)),
        Some((Reserved::Impassable, (255, 99)))
    );
    assert_eq!(
        reserved(unknown_value(255, 99)),
        Some((Reserved::Unknown, (255, 99)))
    );
    let priced = CostLookup::new(&t, UnknownCost::Cost(0.7));
    assert!((at(&priced, -25.0) - 0.7).abs() < 1e-6);
    assert_eq!(
        reserved(at(&priced, 12.0)),
        Some((Reserved::Impassable, (1, 5))),
        "a price for unknown is not one for over-limit"
    );
    assert_eq!(
        to_uint8(&[0.0, 1.0, at(&l, 12.0), at(&l, -25.0), NODATA]),
        [0, MAX_COST_U8, IMPASSABLE_U8, IMPASSABLE_U8, NODATA_U8]
    );
}

/// `CostLookup` (tangents against precomputed edge tangents) agrees with the class found the
/// slow way, `slope_class` of the directional slope in degrees (atan written out here), on
/// random gradients for 4, 8 and 16 headings.
#[test]
fn lookup_agrees_with_the_class_of_the_directional_slope() {
    use rand::{Rng, SeedableRng};
    let dir = tempfile::tempdir().unwrap();
    let (_, _, t) = world(dir.path());
    let l = CostLookup::new(&t, UnknownCost::Impassable);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(41);
    for n in [4usize, 8, 16] {
        for _ in 0..5_000 {
            let (gx, gy): (f64, f64) = (rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5));
            let k = rng.gen_range(0..n);
            let h = (360.0 * k as f64 / n as f64).to_radians();
            let tan = gx * h.sin() + gy * h.cos();
            let deg = tan.atan().to_degrees();
            let class = crate::terrain::slope_class(deg, &t.slope_edges_deg);
            let want = t.cost(1, class) as f32;
            // Within 1e-9° of an edge the two roundings may disagree; skip those.
            if t.slope_edges_deg.iter().any(|e| (e - deg).abs() < 1e-9) {
                continue;
            }
            assert_eq!(l.cost(1, tan), want, "{n} headings, {deg}° → class {class}");
        }
    }
}

/// On a rough DEM spanning several 256-cell blocks, cells on both sides of the block
/// boundaries get the cost of the Horn gradient computed here from their 3×3 window.
#[test]
fn cells_on_block_boundaries_match_an_independent_horn() {
    use rand::{Rng, SeedableRng};
    let dir = tempfile::tempdir().unwrap();
    let (_, lp, t) = world(dir.path());
    let g = crate::io::geotiff::read_band::<u8>(&lp, 1).unwrap().grid;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(43);
    let dem: Vec<f32> = (0..g.cols * g.rows)
        .map(|_| rng.gen_range(0.0..1.5f32))
        .collect();
    let dp = dir.path().join("rough.tif");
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
    let out = dir.path().join("layers.tif");
    write_layers(
        &dp,
        &lp,
        &[2],
        &t,
        &out,
        &MapOptions {
            headings: 8,
            uint8: None,
            unknown: UnknownCost::Impassable,
            preview: false,
            progress: None,
            compress: Default::default(),
            threads: None,
            tile: None,
        },
    )
    .unwrap();
    let bands: Vec<Vec<f32>> = (1..=8)
        .map(|b| read_band::<f32>(&out, b).unwrap().values)
        .collect();
    let z = |c: usize, r: usize| dem[r * g.cols + c] as f64;
    let mut checked = 0;
    for r in [1, 100, 254, 255, 256, 257, 298] {
        for c in [1, 254, 255, 256, 257, 298] {
            // a b c / d e f / g h i, the top row to the north.
            let (a, b, cc) = (z(c - 1, r - 1), z(c, r - 1), z(c + 1, r - 1));
            let (d, f) = (z(c - 1, r), z(c + 1, r));
            let (gg, h, i) = (z(c - 1, r + 1), z(c, r + 1), z(c + 1, r + 1));
            let dzdx = ((cc + 2.0 * f + i) - (a + 2.0 * d + gg)) / (8.0 * g.cell_m);
            let dzdy = ((a + 2.0 * b + cc) - (gg + 2.0 * h + i)) / (8.0 * g.cell_m);
            for (k, band) in bands.iter().enumerate() {
                let hd = (45.0 * k as f64).to_radians();
                let deg = (dzdx * hd.sin() + dzdy * hd.cos()).atan().to_degrees();
                if t.slope_edges_deg.iter().any(|e| (e - deg).abs() < 1e-3) {
                    continue; // f32 DEM: too close to an edge to tell
                }
                let v = band[r * g.cols + c];
                if c >= 300 {
                    // The lake: impassable, carrying its land cover (2).
                    assert!(
                        matches!(reserved(v), Some((Reserved::Impassable, (2, _)))),
                        "cell ({c}, {r}) heading {k}: {v}"
                    );
                } else {
                    let want = t.cost(1, crate::terrain::slope_class(deg, &t.slope_edges_deg));
                    assert_eq!(v, want as f32, "cell ({c}, {r}) heading {k}: {deg}°");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 300, "{checked} cell-headings checked");
}
