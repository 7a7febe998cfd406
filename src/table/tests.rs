use super::*;
use crate::config::{CostConfig, FeatureName};
use crate::sample::{Sample, TerrainClass};
use proptest::prelude::*;

const F: [FeatureName; 3] = FeatureName::ALL;

fn model(w: [f64; 3], rho: f64) -> CostFunction {
    CostFunction {
        profile: "test".into(),
        features: F.to_vec(),
        weights: w.to_vec(),
        limits: vec![Some(rho); 3],
    }
}

fn sample(lc: u8, sc: i32, v: [f64; 3]) -> Sample {
    Sample {
        recording: 0,
        t: 0.0,
        x: 0.0,
        y: 0.0,
        heading_deg: 0.0,
        turn_deg: 0.0,
        values: v,
        dropped: None,
        terrain: Some(TerrainClass {
            land_cover: lc,
            slope_deg: 0.0,
            slope_class: sc,
        }),
        ends: [(0.0, 0.0); 2],
    }
}

#[test]
fn paper_weights_and_limits() {
    let m = CostFunction::from_config(&CostConfig::default(), &F).unwrap();
    assert_eq!(m.weights, vec![1.0, 0.5, 0.0]);
    assert!((m.cost(&[0.3, 0.2, 0.9]) - 0.4).abs() < 1e-12);
    assert_eq!(
        m.cost(&[0.3, 0.95, 0.0]),
        1.0,
        "a weighted feature at its limit makes the class 1"
    );
    // Stability weighs 0 in the paper's profile: at its limit it changes nothing.
    assert!((m.cost(&[0.3, 0.2, 0.95]) - 0.4).abs() < 1e-12);
    assert_eq!(m.cost(&[0.8, 0.9, 0.0]), 1.0, "F is capped at 1");
}

#[test]
fn scaling_inverts_where_lower_is_worse() {
    let s = vec![
        sample(1, 0, [0.5, -3.0, 0.01]),
        sample(1, 0, [1.5, -1.0, 0.03]),
    ];
    let sc = Scaling::fit(&s, &F).unwrap();
    assert_eq!(
        sc.normalise(FeatureName::Velocity, 1.5),
        0.0,
        "fast is good"
    );
    assert_eq!(sc.normalise(FeatureName::Velocity, 0.5), 1.0);
    assert_eq!(
        sc.normalise(FeatureName::Smoothness, -3.0),
        1.0,
        "jagged is bad"
    );
    assert_eq!(
        sc.normalise(FeatureName::Stability, 0.03),
        1.0,
        "rolling is bad"
    );
    assert_eq!(
        sc.normalise(FeatureName::Velocity, 9.0),
        0.0,
        "clamped outside the range"
    );
    let flat = vec![sample(1, 0, [1.0, -2.0, 0.01]); 3];
    let e = Scaling::fit(&flat, &F).unwrap_err().to_string();
    assert!(e.contains("`velocity`") && e.contains("no spread"), "{e}");
}

#[test]
fn bins_count_aggregate_and_marginals() {
    let mut s = Vec::new();
    // 1.0, 1.1, …, 1.8 and one fast outlier 5.0: mean 1.76, median 1.45, so the two
    // aggregates tell each other apart.
    for k in 0..10 {
        let v = if k == 9 { 5.0 } else { 1.0 + 0.1 * k as f64 };
        s.push(sample(1, 0, [v, -2.0, 0.01]));
    }
    s.push(sample(2, 1, [0.2, -2.5, 0.02]));
    s.push(sample(2, 1, [2.0, -1.5, 0.04]));
    let sc = Scaling::fit(&s, &F).unwrap();
    let b = bin_samples(&s, &sc, crate::config::Aggregate::Mean);
    assert_eq!(b.cells[&(1, 0)].n, 10);
    assert!((b.cells[&(1, 0)].raw[0] - 1.76).abs() < 1e-12);
    let mean_l = b.cells[&(1, 0)].l[0];
    assert!((mean_l - sc.normalise(FeatureName::Velocity, 1.76)).abs() < 1e-12);
    assert_eq!(b.by_land_cover[&2].n, 2);
    assert_eq!(b.by_slope_class[&0].n, 10);
    assert_eq!(b.overall.n, 12);
    let med = bin_samples(&s, &sc, crate::config::Aggregate::Median);
    let l = med.cells[&(1, 0)].l[0];
    assert!((l - sc.normalise(FeatureName::Velocity, 1.45)).abs() < 1e-12);
    assert!((l - mean_l).abs() > 0.05, "median {l} vs mean {mean_l}");
}

#[test]
fn build_table_costs_sufficient_bins_and_fills_the_rest() {
    let mut s = Vec::new();
    for k in 0..20 {
        s.push(sample(
            1,
            0,
            [1.0 + 0.01 * k as f64, -2.0 - 0.01 * k as f64, 0.01],
        ));
        s.push(sample(1, -1, [1.5, -1.5, 0.01]));
    }
    s.push(sample(1, 1, [0.2, -4.0, 0.05]));
    let sc = Scaling::fit(&s, &F).unwrap();
    let b = bin_samples(&s, &sc, crate::config::Aggregate::Mean);
    let lcs = vec![
        LandCover {
            code: 1,
            abbr: "NF".into(),
            name: "forest".into(),
            blocked: false,
        },
        LandCover {
            code: 9,
            abbr: "L".into(),
            name: "lake".into(),
            blocked: true,
        },
    ];
    let m = model([1.0, 0.5, 0.0], 0.95);
    let t = build_table(
        &b,
        &sc,
        &m,
        &TableInputs {
            platform: "p",
            land_covers: &lcs,
            slope_edges_deg: &crate::config::paper::slope_edges_deg(),
            min_samples: 6,
            aggregate: crate::config::Aggregate::Mean,
            rules: FillRules {
                extrapolate: true,
                fallback_cost: 1.0,
            },
            attempted: &Default::default(),
            config_hash: String::new(),
            slope_mode: crate::config::SlopeMode::AlongHeading,
            method: crate::config::Method::Locomap,
        },
    );
    let c0 = t.cell(1, 0).unwrap();
    assert_eq!(c0.provenance, Provenance::Measured);
    assert!((c0.cost - m.cost(&b.cells[&(1, 0)].l)).abs() < 1e-12);
    let c1 = t.cell(1, 1).unwrap();
    assert_eq!(
        (c1.n, c1.provenance),
        (1, Provenance::Extrapolated),
        "one sample is not enough"
    );
    assert!(
        t.cells
            .iter()
            .filter(|c| c.land_cover == 9)
            .all(|c| c.cost == 1.0 && c.provenance == Provenance::Blocked)
    );
    assert_eq!(t.cost(42, 0), 1.0, "unknown land covers cost 1");
}

proptest! {
    #[test]
    fn cost_in_unit_interval_and_monotone(l in proptest::collection::vec(0.0f64..=1.0, 3),
                                          w in proptest::collection::vec(0.0f64..=2.0, 3),
                                          k in 0usize..3, bump in 0.0f64..0.5) {
        let m = model([w[0], w[1], w[2]], 0.95);
        let c = m.cost(&l);
        prop_assert!((0.0..=1.0).contains(&c));
        let mut up = l.clone();
        up[k] = (up[k] + bump).min(1.0);
        prop_assert!(m.cost(&up) >= c - 1e-12);
    }
}

fn legend() -> Vec<LandCover> {
    ["NF", "DR"]
        .iter()
        .enumerate()
        .map(|(k, a)| LandCover {
            code: k as u8 + 1,
            abbr: a.to_string(),
            name: a.to_string(),
            blocked: false,
        })
        .collect()
}

#[test]
fn load_table_takes_the_slope_edges_from_the_table() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("t.csv");
    // Three classes with their own edges, not the paper's seven.
    std::fs::write(
        &p,
        "land_cover,slope_class,slope_min_deg,slope_max_deg,cost\n\
         NF,-1,-30,-5,0.2\nNF,0,-5,5,0.3\nNF,1,5,30,\nDR,0,-5,5,0.1\n",
    )
    .unwrap();
    let paper = crate::config::paper::slope_edges_deg();
    let t = io::load_table(&p, &legend(), &paper, "mine").unwrap();
    assert_eq!(t.slope_edges_deg, vec![-30.0, -5.0, 5.0, 30.0]);
    assert_eq!(t.platform, "mine");
    assert_eq!(t.cost(1, 0), 0.3);
    // NF +1 is extrapolated from −1 and 0: 0.3 + (0.3 − 0.2) = 0.4.
    assert!((t.cost(1, 1) - 0.4).abs() < 1e-12, "{}", t.cost(1, 1));
    // Without the edge columns the given default edges apply.
    std::fs::write(&p, "land_cover,slope_class,cost\nNF,0,0.3\nNF,3,0.9\n").unwrap();
    let t = io::load_table(&p, &legend(), &paper, "mine").unwrap();
    assert_eq!(t.slope_edges_deg, paper);
    // Intervals that contradict each other are refused, naming the columns.
    std::fs::write(
        &p,
        "land_cover,slope_class,slope_min_deg,slope_max_deg,cost\nNF,0,-5,5,0.3\nDR,0,-3,3,0.1\n",
    )
    .unwrap();
    let err = io::load_table(&p, &legend(), &paper, "mine")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("slope class 0 has two different intervals"),
        "{err}"
    );
}

/// Welford's update and Chan's merge against the textbook formulas on numbers by hand:
/// {1, 2, 4} has mean 7/3 and Σ(v − mean)² = 14/3; with {10} merged, mean 17/4 and
/// Σ(v − mean)² = 1 + 4 + 16 + 100 − 17²/4 = 48.75.
#[test]
fn raw_stats_follow_the_closed_form() {
    use state::RawStats;
    let mut a = RawStats::default();
    for v in [1.0, 2.0, 4.0] {
        a.add(v);
    }
    assert_eq!(a.n, 3);
    assert!((a.mean - 7.0 / 3.0).abs() < 1e-15);
    assert!((a.m2 - 14.0 / 3.0).abs() < 1e-14);
    assert_eq!((a.min, a.max), (1.0, 4.0));
    let mut b = RawStats::default();
    b.add(10.0);
    let m = a.merge(&b);
    assert_eq!(m.n, 4);
    assert!((m.mean - 4.25).abs() < 1e-15);
    assert!((m.m2 - 48.75).abs() < 1e-12);
    assert!((m.sd() - (48.75f64 / 4.0).sqrt()).abs() < 1e-14);
    assert_eq!((m.min, m.max), (1.0, 10.0));
    assert_eq!(RawStats::default().merge(&b), b);
}

/// A state's bins (from the kept statistics) are the per-sample bins of the same samples:
/// means and σ of the normalised features, raw means, counts, and the marginals.
#[test]
fn state_bins_equal_the_bins_of_the_samples() {
    let samples: Vec<Sample> = (0..60)
        .map(|k| {
            let x = k as f64;
            sample(
                1 + (k % 3) as u8,
                (k % 4) - 1,
                [
                    0.5 + (x * 0.37).sin().abs(),
                    -2.0 + (x * 0.11).cos(),
                    0.01 * (1.0 + (x * 0.7).sin()),
                ],
            )
        })
        .collect();
    let scaling = Scaling::fit(&samples, &F).unwrap();
    let direct = bin_samples(&samples, &scaling, crate::config::Aggregate::Mean);
    let mut st = state::TableState {
        version: state::STATE_VERSION,
        platform: "p".into(),
        method: crate::config::Method::Locomap,
        platform_config_sha256: String::new(),
        site_config_sha256: String::new(),
        recordings: vec![],
        epsg: 32633,
        window_s: 2.0,
        features: F.to_vec(),
        cleaning: state::FrozenCleaning {
            gmm: vec![],
            holdout: vec![],
            unmatched: vec![],
        },
        classes: vec![],
        attempted: vec![],
        straight: vec![],
        turning: vec![],
    };
    // In two parts, as an update adds them.
    st.add_samples(&samples[..25], &Default::default());
    st.add_samples(&samples[25..], &Default::default());
    assert_eq!(st.scaling().unwrap(), scaling);
    let from_state = st.bins(&scaling);
    let close = |a: &Bin, b: &Bin| {
        a.n == b.n
            && [(&a.l, &b.l), (&a.sd, &b.sd), (&a.raw, &b.raw)]
                .iter()
                .all(|(x, y)| x.iter().zip(y.iter()).all(|(x, y)| (x - y).abs() < 1e-12))
    };
    assert_eq!(from_state.cells.len(), direct.cells.len());
    for (k, b) in &direct.cells {
        assert!(
            close(&from_state.cells[k], b),
            "{k:?}: {:?} vs {b:?}",
            from_state.cells[k]
        );
    }
    for (k, b) in &direct.by_land_cover {
        assert!(close(&from_state.by_land_cover[k], b), "land cover {k}");
    }
    for (k, b) in &direct.by_slope_class {
        assert!(close(&from_state.by_slope_class[k], b), "slope class {k}");
    }
    assert!(close(&from_state.overall, &direct.overall));
    // Serialised and read back, the state is the same.
    let json = serde_json::to_string(&st).unwrap();
    assert_eq!(
        serde_json::from_str::<state::TableState>(&json).unwrap(),
        st
    );
}

/// The paper against itself: Table 6 (Husky's costs) from Table 5 (Husky's L) by Eq. 6–7 as the
/// paper states them, w = (1, 0.5), ρ = 0.95, on the transcriptions in tests/fixtures/paper/
/// (closed form here, not locomap's cost function; `scripts/paper_tables.py` prints the same).
/// 5 of the 55 measured cells come closer than 0.02 (HV +1 misses by exactly 0.02); NF −3, +1,
/// +3 and AM −2 are printed 1.00 though no L reaches ρ; a least-squares fit over the 51 cells
/// printed below 1.00 gives 1.24 L_v + 0.53 L_s.
#[test]
fn paper_table_6_does_not_follow_from_table_5() {
    let rows = |text: &'static str| -> Vec<Vec<&'static str>> {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect()
    };
    let t5 = rows(include_str!("../../tests/fixtures/paper/husky_table5.csv"));
    let t6 = rows(include_str!("../../tests/fixtures/paper/husky_table6.csv"));
    let printed = |k: &str, lc: &str| -> f64 {
        t6.iter()
            .find(|r| r[0] == k && r[1] == lc)
            .map(|r| r[2].parse().unwrap())
            .unwrap()
    };
    assert_eq!(t5.len(), 55);
    let (mut close, mut edge, mut ones) = (Vec::new(), Vec::new(), Vec::new());
    let (mut svv, mut sss, mut svs, mut svy, mut ssy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for r in &t5 {
        let (lv, ls): (f64, f64) = (r[2].parse().unwrap(), r[3].parse().unwrap());
        let c = if lv.max(ls) >= 0.95 {
            1.0
        } else {
            (lv + 0.5 * ls).min(1.0)
        };
        let p = printed(r[0], r[1]);
        let d = (c - p).abs();
        if d < 0.02 - 1e-9 {
            close.push(format!("{} {}", r[1], r[0]));
        } else if d <= 0.02 + 1e-9 {
            edge.push(format!("{} {}", r[1], r[0]));
        }
        if p == 1.0 && lv.max(ls) < 0.95 {
            ones.push(format!("{} {}", r[1], r[0]));
        }
        if p < 1.0 {
            (svv, sss, svs, svy, ssy) = (
                svv + lv * lv,
                sss + ls * ls,
                svs + lv * ls,
                svy + lv * p,
                ssy + ls * p,
            );
        }
    }
    assert_eq!(close.len(), 5, "{close:?}");
    assert_eq!(edge, ["HV 1"]);
    assert_eq!(ones, ["NF -3", "AM -2", "NF 1", "NF 3"]);
    let det = svv * sss - svs * svs;
    let (a, b) = ((svy * sss - ssy * svs) / det, (ssy * svv - svy * svs) / det);
    assert!(
        (a - 1.24).abs() < 0.005 && (b - 0.53).abs() < 0.005,
        "{a} L_v + {b} L_s"
    );
}

/// What 1 means: under the paper's method every class at cost 1 is not traversable (§3.4), a
/// saturated one and the never-driven fallback too; under locomap's the saturated class is
/// drivable at 1 and the fallback unknown. Classes below 1 are drivable either way.
#[test]
fn under_the_paper_cost_1_is_not_traversable() {
    use crate::table::{FillRules, LandCover, Passability, Provenance};
    let lcs = [LandCover {
        code: 1,
        abbr: "M".into(),
        name: "meadow".into(),
        blocked: false,
    }];
    let known = [
        ((1u8, 0i32), (1.0, Provenance::Saturated)),
        ((1u8, 1i32), (0.4, Provenance::Measured)),
    ]
    .into_iter()
    .collect();
    let mut table = crate::table::fill_partial(
        &lcs,
        &crate::config::paper::slope_edges_deg(),
        &known,
        &Default::default(),
        FillRules {
            extrapolate: false,
            fallback_cost: 1.0,
        },
    );
    assert_eq!(table.passability(1, 0), Passability::Passable);
    assert_eq!(table.passability(1, 1), Passability::Passable);
    assert_eq!(table.passability(1, 3), Passability::Unknown);
    table.method = crate::config::Method::Paper;
    assert_eq!(table.passability(1, 0), Passability::Impassable);
    assert_eq!(table.passability(1, 1), Passability::Passable);
    assert_eq!(table.passability(1, 3), Passability::Impassable);
}
