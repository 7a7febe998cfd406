//! The method end to end on the simulated demo: recordings → features → cleaning → terrain
//! classes → cost table, checked against the simulator's ground truth.

use locomap::config::{FeatureName, RunConfig, SiteConfig};
use locomap::pipeline::{self, PlatformTable};
use locomap::table::truth::compare_with_truth;
use locomap::table::{Provenance, truth::TruthComparison};
use std::sync::OnceLock;

struct Demo {
    _dir: tempfile::TempDir,
    run: RunConfig,
    site: SiteConfig,
    tables: Vec<(PlatformTable, TruthComparison)>,
}

/// The seed-42 world with full recordings, and every platform's table (built once).
fn demo() -> &'static Demo {
    static D: OnceLock<Demo> = OnceLock::new();
    D.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        locomap::simulate::simulate(dir.path(), 42, true).unwrap();
        let run = RunConfig::load(&dir.path().join("demo.toml")).unwrap();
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
        Demo {
            _dir: dir,
            run,
            site,
            tables,
        }
    })
}

#[test]
fn recovered_tables_match_the_truth_on_measured_classes() {
    let d = demo();
    let mut worst = 0.0f64;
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
        worst = worst.max(c.measured_mae);
    }
    assert!(worst <= 0.05, "measured-class MAE {worst:.3} > 0.05");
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
                assert_eq!(cell.provenance, Provenance::Measured, "{cell:?}");
            } else {
                assert_ne!(cell.provenance, Provenance::Measured);
            }
        }
        // The scaling maps the training range onto [0, 1]: every measured L lies inside.
        for cell in table
            .cells
            .iter()
            .filter(|c| c.provenance == Provenance::Measured)
        {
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
    pipeline::write_table_files(out.path(), t).unwrap();
    pipeline::write_table_files(&out.path().join("again"), t).unwrap();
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
