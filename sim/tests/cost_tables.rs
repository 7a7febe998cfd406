//! The method end to end on the simulated demo: recordings → features → cleaning → terrain
//! classes → cost table, checked against the simulator's ground truth.

use locomap::config::{FeatureName, RunConfig, SiteConfig};
use locomap::pipeline::{self, PlatformTable};
use locomap::table::truth::compare_with_truth;
use locomap::table::{Provenance, truth::TruthComparison};
use std::sync::OnceLock;

struct Demo {
    run: RunConfig,
    site: SiteConfig,
    tables: Vec<(PlatformTable, TruthComparison)>,
}

/// The seed-42 world with full recordings, and every platform's table (built once).
fn demo() -> &'static Demo {
    static D: OnceLock<Demo> = OnceLock::new();
    D.get_or_init(|| {
        // In Cargo's folder for test files, replaced at the next run (a static is never
        // dropped: a temporary folder would be left behind at every run).
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cost-tables-world");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        locomap_sim::simulate(&dir, 42, true).unwrap();
        let run = RunConfig::load(&dir.join("demo.toml")).unwrap();
        let site = SiteConfig::load(&run.resolve(&run.site)).unwrap();
        let mut rasters = locomap::terrain::raster::SiteRasters::open(&site).unwrap();
        let tables = run
            .platforms
            .iter()
            .map(|p| {
                let data = pipeline::platform_samples(&run, &site, &mut rasters, &p.name).unwrap();
                let t = pipeline::platform_table(data, &site).unwrap();
                let truth = run.resolve(p.truth.as_ref().unwrap());
                let c = compare_with_truth(&t.table, &truth).unwrap();
                (t, c)
            })
            .collect();
        Demo { run, site, tables }
    })
}

#[test]
fn recovered_tables_match_the_truth_on_measured_classes() {
    let d = demo();
    let (mut worst, mut worst_filled) = (0.0f64, 0.0f64);
    for (t, c) in &d.tables {
        println!(
            "{:<10} measured MAE {:.3} over {} classes; filled MAE {:.3} over {}",
            t.table.platform, c.measured_mae, c.measured_n, c.filled_mae, c.filled_n
        );
        assert!(
            c.measured_n >= 10,
            "{}: only {} measured classes",
            t.table.platform,
            c.measured_n
        );
        // A NaN must fail, not vanish in a max().
        assert!(
            c.measured_mae.is_finite() && c.filled_mae.is_finite(),
            "{}: MAE {} / {}",
            t.table.platform,
            c.measured_mae,
            c.filled_mae
        );
        worst = worst.max(c.measured_mae);
        worst_filled = worst_filled.max(c.filled_mae);
    }
    // Observed (seed 42): measured 0.036 (tracked), filled 0.122 (legged); tolerances below
    // twice that.
    assert!(worst <= 0.05, "measured-class MAE {worst:.3} > 0.05");
    assert!(
        worst_filled <= 0.24,
        "filled-class MAE {worst_filled:.3} > 0.24"
    );
}

#[test]
fn tables_follow_the_rules() {
    for (t, _) in &demo().tables {
        let table = &t.table;
        for cell in &table.cells {
            assert!((0.0..=1.0).contains(&cell.cost));
            let lc = table
                .land_covers
                .iter()
                .find(|l| l.code == cell.land_cover)
                .unwrap();
            if lc.blocked {
                assert_eq!(cell.provenance, Provenance::Blocked);
                assert_eq!(cell.cost, 1.0);
            } else if cell.n >= table.min_samples {
                assert!(cell.provenance.is_measured(), "{cell:?}");
            } else {
                assert!(!cell.provenance.is_measured(), "{cell:?}");
            }
        }
        // The scaling maps the training range onto [0, 1]: every measured L lies inside.
        for cell in table.cells.iter().filter(|c| c.provenance.is_measured()) {
            assert!(
                cell.l
                    .as_ref()
                    .unwrap()
                    .iter()
                    .all(|l| (0.0..=1.0).contains(l))
            );
        }
    }
}

#[test]
fn platforms_differ_the_way_their_behaviour_models_say() {
    // For every pair of platforms and every class both measured with ≥ 30 samples where the
    // truth speeds differ by more than 25 %, the recordings order the two platforms the same way.
    let d = demo();
    let speed = |t: &PlatformTable, lc: u8, sc: i32| {
        let b = t.bins.cells.get(&(lc, sc))?;
        let j = t
            .table
            .features
            .iter()
            .position(|f| *f == FeatureName::Velocity)?;
        (b.n >= 30).then_some(b.raw[j])
    };
    let truth_speed = |name: &str, abbr: &str, sc: i32| -> Option<f64> {
        let p = d.run.platforms.iter().find(|p| p.name == name)?;
        let text = std::fs::read_to_string(d.run.resolve(p.truth.as_ref()?)).ok()?;
        text.lines().skip(1).find_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0] == abbr && f[1] == sc.to_string() && f[2] == "true").then(|| f[3].parse().ok())?
        })
    };
    let mut compared = 0;
    for (i, (a, _)) in d.tables.iter().enumerate() {
        for (b, _) in d.tables.iter().skip(i + 1) {
            for lc in d.site.legend.iter().filter(|l| !l.blocked) {
                for sc in -3..=3 {
                    let (Some(sa), Some(sb)) = (speed(a, lc.code, sc), speed(b, lc.code, sc))
                    else {
                        continue;
                    };
                    let (Some(ta), Some(tb)) = (
                        truth_speed(&a.table.platform, &lc.abbr, sc),
                        truth_speed(&b.table.platform, &lc.abbr, sc),
                    ) else {
                        continue;
                    };
                    if (ta / tb - 1.0).abs() > 0.25 {
                        compared += 1;
                        assert_eq!(
                            sa > sb,
                            ta > tb,
                            "{} vs {} on {} {sc:+}: recorded {sa:.2} / {sb:.2}, truth {ta:.2} / {tb:.2}",
                            a.table.platform,
                            b.table.platform,
                            lc.abbr
                        );
                    }
                }
            }
        }
    }
    assert!(compared >= 10, "only {compared} comparisons");
}

#[test]
fn table_files_are_written_and_deterministic() {
    let d = demo();
    let out = tempfile::tempdir().unwrap();
    let (t, _) = &d.tables[0];
    for dir in [out.path().to_path_buf(), out.path().join("again")] {
        pipeline::write_table_files(&dir, t).unwrap();
        locomap::report::figures::write_table_figures(&dir, &t.table, &t.data.samples, t.data.epsg)
            .unwrap();
    }
    for f in [
        "features.csv",
        "cost_table.csv",
        "cost_table.json",
        "cost_table.md",
        "cost_table.png",
    ] {
        let a = std::fs::read(out.path().join(f)).unwrap();
        let b = std::fs::read(out.path().join("again").join(f)).unwrap();
        assert!(!a.is_empty() && a == b, "{f}");
    }
    let back =
        locomap::table::io::read_cost_table_json(&out.path().join("cost_table.json")).unwrap();
    assert!(
        back == t.table,
        "cost_table.json does not read back to the same table"
    );
    let csv = std::fs::read_to_string(out.path().join("cost_table.csv")).unwrap();
    assert!(csv.starts_with(
        "land_cover,code,slope_class,slope_min_deg,slope_max_deg,cost,provenance,n,velocity_L"
    ));
}

#[test]
fn held_out_segments_obey_their_descriptions_and_never_reach_a_bin() {
    use locomap::config::SlopeSign;
    use locomap::sample::DropReason;
    let d = demo();
    let mut segments = 0;
    for (t, _) in &d.tables {
        let cfg = &t.data.platform.validation;
        for seg in &t.holdout.segments {
            segments += 1;
            let desc = &cfg.segments[seg.description];
            assert!(
                seg.length_m <= cfg.max_length_m + 1e-9,
                "{}: {} m",
                desc.description,
                seg.length_m
            );
            let mut lcs = Vec::new();
            for w in seg.samples.windows(2) {
                let (a, b) = (&t.samples[w[0]], &t.samples[w[1]]);
                assert_eq!(w[1], w[0] + 1);
                assert_eq!(a.recording, b.recording);
                assert!((b.t - a.t - 1.0).abs() < 1e-9, "consecutive grid times");
            }
            for &j in &seg.samples {
                let s = &t.samples[j];
                assert!(matches!(
                    s.dropped,
                    Some(DropReason::HeldOut) | Some(DropReason::MixedLandCover)
                ));
                let tc = s.terrain.unwrap();
                let abbr = &d.site.by_code(tc.land_cover).unwrap().abbr;
                assert!(
                    desc.land_covers.contains(abbr),
                    "{}: {abbr}",
                    desc.description
                );
                match desc.slope {
                    SlopeSign::Positive => assert!(tc.slope_class > 0),
                    SlopeSign::Negative => assert!(tc.slope_class < 0),
                    SlopeSign::None => assert_eq!(tc.slope_class, 0),
                    SlopeSign::Any => {}
                }
                lcs.push(tc.land_cover);
            }
            lcs.sort_unstable();
            lcs.dedup();
            assert!(lcs.len() >= desc.min_classes);
        }
        // The bins saw exactly the kept samples, none of the held-out ones.
        let binned: usize = t.bins.cells.values().map(|b| b.n).sum();
        assert_eq!(binned, t.samples.iter().filter(|s| s.kept()).count());
        // Same seed, same segments; another seed, other segments.
        let again =
            locomap::validate::select_segments(&t.data.samples, cfg, &d.site, 1.0, cfg.seed);
        assert_eq!(again, t.holdout);
        let other =
            locomap::validate::select_segments(&t.data.samples, cfg, &d.site, 1.0, cfg.seed + 1);
        assert_ne!(other.segments, t.holdout.segments);
    }
    assert!(
        segments >= 15,
        "{segments} segments over the four platforms"
    );
}

#[test]
fn validation_scores_every_segment_and_repeats() {
    let d = demo();
    for (t, _) in &d.tables {
        let v = pipeline::validate_platform(t, &d.site, &|| {}).unwrap();
        assert_eq!(v.scores.len(), t.holdout.segments.len());
        assert_eq!(v.repeats.len(), t.data.platform.validation.repeats);
        let (m, sd) = locomap::stats::finite_mean_and_sample_sd(
            v.repeats.iter().map(|r| r.error_vs_predicted),
        );
        println!(
            "{:<10} {} segments, combined error {:.1} % of C_p; {} repeats {:.1} ± {:.1} %",
            t.table.platform,
            v.scores.len(),
            100.0 * locomap::validate::combined(&v.scores).vs_predicted,
            v.repeats.len(),
            100.0 * m,
            100.0 * sd
        );
        for s in &v.scores {
            assert!(s.actual > 0.0 && s.predicted > 0.0);
            let last = s.profile.last().unwrap();
            assert!((last.along_m - s.length_m).abs() < 1e-9);
        }
        // Observed (seed 42): mean combined errors 3.9–6.3 % over the repeats; tolerance
        // about twice the largest.
        assert!(m < 0.13, "{}: mean combined error {m}", t.table.platform);
    }
}

#[test]
fn committed_cost_tables_are_what_the_pipeline_makes() {
    // Golden files: `locomap demo` rewrites cost_tables/; after a change to any stage, run it
    // and commit the result (the diff shows what the change did to every table).
    let d = demo();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cost_tables");
    for (t, _) in &d.tables {
        let out = tempfile::tempdir().unwrap();
        pipeline::write_table_files(out.path(), t).unwrap();
        for f in [
            "features.csv",
            "cost_table.csv",
            "cost_table.json",
            "cost_table.md",
            "table_state.json",
        ] {
            let fresh = std::fs::read_to_string(out.path().join(f)).unwrap();
            let committed = std::fs::read_to_string(root.join(&t.table.platform).join(f)).unwrap();
            assert!(
                fresh == committed,
                "cost_tables/{}/{f} differs from a fresh run: run `locomap demo` and commit",
                t.table.platform
            );
        }
    }
}

#[test]
fn planned_routes_differ_between_platforms_the_way_their_tables_say() {
    use locomap::costmap::{MapOptions, write_layers};
    use locomap::plan::{LayeredMap, PlanOptions, astar, compare::frechet_m};
    let d = demo();
    let dir = tempfile::tempdir().unwrap();
    let blocked = d.site.blocked_codes();
    let lc = locomap::io::geotiff::read_band::<u8>(&d.site.land_cover_path(), 1).unwrap();
    let hv = d.site.by_abbr("HV").unwrap().code;
    let mut routes = Vec::new();
    for (t, _) in d
        .tables
        .iter()
        .filter(|(t, _)| t.table.platform != "ackermann")
    {
        let out = dir.path().join(format!("{}.tif", t.table.platform));
        write_layers(
            &d.site.dem_path(),
            &d.site.land_cover_path(),
            &blocked,
            &t.table,
            &out,
            &MapOptions {
                headings: 8,
                uint8: None,
                unknown: locomap::config::UnknownCost::Impassable,
                preview: false,
                progress: None,
                compress: Default::default(),
                threads: None,
                tile: None,
            },
        )
        .unwrap();
        let map = LayeredMap::read(&out, locomap::config::UnknownCost::Impassable).unwrap();
        let r = &d.run.platforms[0].routes[0];
        let cell = |xy: [f64; 2]| {
            let (c, row) = map.grid.cell_of(xy[0], xy[1]).unwrap();
            locomap::plan::nearest_passable(&map, row * map.grid.cols + c, f64::INFINITY, 50)
                .unwrap()
        };
        let route =
            astar(&map, cell(r.from), cell(r.to), &PlanOptions::default()).expect("a route");
        let on_hv = route.cells.iter().filter(|&&i| lc.values[i] == hv).count();
        let hv_cost = t.table.cost(hv, 0);
        if t.table.platform == "legged" {
            // The legged platform cannot enter high vegetation: its table says 1, its route avoids it.
            assert_eq!(hv_cost, 1.0);
            assert_eq!(on_hv, 0);
        }
        let line: Vec<(f64, f64)> = route
            .cells
            .iter()
            .map(|&i| map.grid.cell_centre(i % map.grid.cols, i / map.grid.cols))
            .collect();
        routes.push((t.table.platform.clone(), line));
    }
    for i in 0..routes.len() {
        for j in i + 1..routes.len() {
            let f = frechet_m(&routes[i].1, &routes[j].1, 1.0);
            println!("Fréchet {} vs {}: {f:.0} m", routes[i].0, routes[j].0);
            assert!(
                f > 10.0,
                "{} and {} plan (almost) the same route",
                routes[i].0,
                routes[j].0
            );
        }
    }
}

/// Every demo table rebuilt from its own state (`table_state.json`: the kept statistics and
/// turn windows, no samples) is the table the samples gave, to rounding: what `table update`
/// continues from.
#[test]
fn every_table_rebuilt_from_its_state_is_the_table() {
    let d = demo();
    for (t, _) in &d.tables {
        let state = pipeline::table_state(t);
        let (_, rebuilt) = pipeline::table_from_state(
            &state,
            &t.data.platform,
            &d.site,
            t.table.config_hash.clone(),
        )
        .unwrap();
        let (a, b) = (&t.table, &rebuilt);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0);
        let vec_close = |x: &Option<Vec<f64>>, y: &Option<Vec<f64>>| match (x, y) {
            (Some(x), Some(y)) => x.iter().zip(y).all(|(x, y)| close(*x, *y)),
            (None, None) => true,
            _ => false,
        };
        assert_eq!(a.cells.len(), b.cells.len());
        for (x, y) in a.cells.iter().zip(&b.cells) {
            assert!(
                x.provenance == y.provenance
                    && x.n == y.n
                    && close(x.cost, y.cost)
                    && vec_close(&x.l, &y.l)
                    && vec_close(&x.sd, &y.sd),
                "{}: {x:?} vs {y:?}",
                a.platform
            );
        }
        assert_eq!(a.scaling, b.scaling, "{}", a.platform);
        assert_eq!(a.turn_costs.len(), b.turn_costs.len());
        for (x, y) in a.turn_costs.iter().zip(&b.turn_costs) {
            assert!(
                x.provenance == y.provenance
                    && x.turning_windows == y.turning_windows
                    && x.straight_windows == y.straight_windows
                    && close(x.turn_cost, y.turn_cost),
                "{}: {x:?} vs {y:?}",
                a.platform
            );
        }
    }
}
