use super::gp::{Gp, Hyper, Kernel};
use super::*;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn obs(lc: usize, slope: f64, cost: f64) -> Observation {
    Observation {
        x: Descriptor {
            land_cover: lc,
            slope_deg: slope,
        },
        cost,
        elapsed_s: 0.0,
    }
}

/// scikit-learn's `GaussianProcessRegressor` (optimizer=None, normalize_y=False) on the
/// fixtures of `scripts/gp_fixtures.py`: means, latent sds and log marginal likelihoods to 1e-6.
/// The training rows of `scripts/lwpr_fixtures.c`'s generated cases ("cross", "four"): its
/// linear congruential sequence from the case's seed and the library example's cross function.
fn lwpr_generated(name: &str, seed: u64, n: usize) -> Vec<Vec<f64>> {
    let mut state: u64 = seed;
    let mut u = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / 9007199254740992.0
    };
    let cross = |x1: f64, x2: f64| {
        let (a, b) = ((-10.0 * x1 * x1).exp(), (-50.0 * x2 * x2).exp());
        let c = 1.25 * (-5.0 * (x1 * x1 + x2 * x2)).exp();
        let m = if a > b { a } else { b };
        if m > c { m } else { c }
    };
    (0..n)
        .map(|_| {
            if name == "cross" {
                let (x0, x1) = (2.0 * u() - 1.0, 2.0 * u() - 1.0);
                vec![x0, x1, cross(x0, x1) + 0.1 * (u() - 0.5)]
            } else {
                let x = [
                    2.0 * u() - 1.0,
                    2.0 * u() - 1.0,
                    0.05 * (2.0 * u() - 1.0),
                    0.0025 * (2.0 * u() - 1.0),
                ];
                let y = x[0] + 20.0 * x[2] + 200.0 * x[3] + 0.2 * x[1] * x[1] + 0.02 * (u() - 0.5);
                vec![x[0], x[1], x[2], x[3], y]
            }
        })
        .collect()
}

/// The LWPR port equals the reference C library (fixtures it wrote itself,
/// `scripts/lwpr_fixtures.sh`): on locomap's descriptor with the benchmark's LWPR⁺ settings,
/// and on the library's own 2-D example (two inputs varying in each field: the projections and
/// the metric learning at work), the same number of receptive fields and the same prediction
/// and confidence bound at every query, inside and outside the data (bit for bit here; 1e-9
/// allows another libm).
#[test]
fn lwpr_equals_the_reference_library() {
    use super::lwpr::{LwprParams, LwprRegressor};
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/models/lwpr_library.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let row = |r: &serde_json::Value| -> Vec<f64> {
        r.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for c in cases {
        let n = c["n_in"].as_u64().unwrap() as usize;
        let params = LwprParams {
            init_d: c["init_d"].as_f64().unwrap(),
            init_alpha: c["init_alpha"].as_f64().unwrap(),
            w_gen: c["w_gen"].as_f64().unwrap(),
            ..LwprParams::BENCHMARK
        };
        let name = c["name"].as_str().unwrap();
        let stored: Vec<Vec<f64>> = c["train"].as_array().unwrap().iter().map(row).collect();
        let n_train = c["n_train"].as_u64().unwrap() as usize;
        let train = if name == "descriptor" {
            stored.clone()
        } else {
            let t = lwpr_generated(name, c["seed"].as_u64().unwrap(), n_train);
            // The regenerated rows are the library's: first two and last two.
            let ends: Vec<Vec<f64>> = t[..2].iter().chain(&t[n_train - 2..]).cloned().collect();
            assert_eq!(ends, stored, "{name}: regenerated training rows");
            t
        };
        let mut m = LwprRegressor::new(n, params);
        for r in &train {
            m.update(&r[..n], r[n]);
        }
        assert_eq!(m.fields() as u64, c["fields"].as_u64().unwrap(), "{name}");
        if name == "four" {
            // Some field grew a third projection: the PLS addition is exercised too.
            assert!(
                m.projections()[3..].iter().sum::<usize>() > 0,
                "{:?}",
                m.projections()
            );
        }
        for r in c["predict"].as_array().unwrap() {
            let r = row(r);
            let (y, conf) = m.predict(&r[..n]).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-3);
            assert!(
                close(y, r[n]) && close(conf, r[n + 1]),
                "{name} at {:?}: ({y}, {conf}) vs ({}, {})",
                &r[..n],
                r[n],
                r[n + 1]
            );
        }
    }
}

#[test]
fn exact_gp_equals_scikit_learn() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/models/gp_sklearn.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for c in cases {
        let f = |k: &str| c[k].as_f64().unwrap();
        let hyper = Hyper {
            kernel: match c["kernel"].as_str().unwrap() {
                "rbf" => Kernel::Rbf,
                _ => Kernel::Exponential,
            },
            amplitude: f("amplitude"),
            length_scale: f("length_scale"),
            noise: f("noise"),
            slope_unit_deg: f("slope_unit_deg"),
        };
        let train: Vec<Observation> = c["train"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                obs(
                    r[0].as_u64().unwrap() as usize,
                    r[1].as_f64().unwrap(),
                    r[2].as_f64().unwrap(),
                )
            })
            .collect();
        let gp = Gp::fit(&train, hyper, f("prior_mean")).unwrap();
        let name = c["name"].as_str().unwrap();
        let lml = gp.log_marginal_likelihood();
        assert!(
            (lml - f("log_marginal_likelihood")).abs() < 1e-6,
            "{name}: log marginal likelihood {lml} vs {}",
            f("log_marginal_likelihood")
        );
        for (i, t) in c["test"].as_array().unwrap().iter().enumerate() {
            let x = Descriptor {
                land_cover: t[0].as_u64().unwrap() as usize,
                slope_deg: t[1].as_f64().unwrap(),
            };
            let p = gp.predict(&x);
            let (m, s) = (
                c["mean"][i].as_f64().unwrap(),
                c["latent_sd"][i].as_f64().unwrap(),
            );
            assert!(
                (p.mean - m).abs() < 1e-6,
                "{name} #{i}: mean {} vs {m}",
                p.mean
            );
            assert!((p.sd - s).abs() < 1e-6, "{name} #{i}: sd {} vs {s}", p.sd);
        }
    }
}

/// The robust BCM of two one-sample experts against Eq. 7–9 worked by hand: a GP on one sample
/// (x₁, y₁) has mean m + k(x*, x₁)(y₁ − m)/(C + σ²) and variance C − k(x*, x₁)²/(C + σ²).
#[test]
fn robust_bcm_of_two_experts_is_the_papers_formula() {
    let hyper = Hyper {
        kernel: Kernel::Rbf,
        amplitude: 0.05,
        length_scale: 1.0,
        noise: 0.004,
        slope_unit_deg: 10.0,
    };
    let m = 0.3;
    let (a, b) = (obs(0, -5.0, 0.2), obs(0, 12.0, 0.6));
    let experts = vec![
        Gp::fit(&[a], hyper, m).unwrap(),
        Gp::fit(&[b], hyper, m).unwrap(),
    ];
    let committee = super::gp::Rbcm::of_experts(experts, hyper, m);
    for slope in [-20.0, -5.0, 0.0, 4.0, 12.0, 30.0] {
        let x = Descriptor {
            land_cover: 0,
            slope_deg: slope,
        };
        let c = 0.05;
        let k = |s: f64| c * (-0.5 * ((slope - s) / 10.0).powi(2)).exp();
        let one = |s: f64, y: f64| {
            let mean = m + k(s) * (y - m) / (c + 0.004);
            let var = c - k(s) * k(s) / (c + 0.004);
            (mean, var)
        };
        let ((m1, v1), (m2, v2)) = (one(-5.0, 0.2), one(12.0, 0.6));
        let (b1, b2) = (0.5 * (c.ln() - v1.ln()), 0.5 * (c.ln() - v2.ln()));
        let precision = (1.0 - b1 - b2) / c + b1 / v1 + b2 / v2;
        let var = 1.0 / precision;
        let mean = var * (b1 * m1 / v1 + b2 * m2 / v2 + (1.0 - b1 - b2) * m / c);
        let p = committee.predict(&x);
        assert!(
            (p.mean - mean).abs() < 1e-12,
            "{slope}: {} vs {mean}",
            p.mean
        );
        assert!(
            (p.sd - var.sqrt()).abs() < 1e-12,
            "{slope}: {} vs {}",
            p.sd,
            var.sqrt()
        );
    }
}

/// A noise-free cost curve in [0, 1] over slope, one land cover, 200 samples.
fn curve(slope: f64) -> f64 {
    0.35 + 0.25 * (slope / 18.0).sin() + 0.0001 * slope * slope
}

fn curve_samples(rng: &mut Xoshiro256PlusPlus) -> Vec<Observation> {
    (0..200)
        .map(|_| {
            let s: f64 = rng.gen_range(-40.0..40.0);
            obs(0, s, curve(s))
        })
        .collect()
}

fn rmse(model: &dyn CostModel) -> f64 {
    let grid: Vec<f64> = (0..=80).map(|k| -40.0 + k as f64).collect();
    let se: f64 = grid
        .iter()
        .map(|&s| {
            let p = model.predict(&Descriptor {
                land_cover: 0,
                slope_deg: s,
            });
            (p.mean - curve(s)).powi(2)
        })
        .sum();
    (se / grid.len() as f64).sqrt()
}

/// Each model recovers the curve: GP, BCM, IGMN, GNG and LWPR within RMSE 0.05 (LWPR measured
/// 0.003); the linear baseline is
/// piecewise constant over the paper's slope classes (up to 30° wide), its documented limit
/// is the RMSE of the class means themselves, 0.12.
#[test]
fn every_model_recovers_a_smooth_cost_curve() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let data = curve_samples(&mut rng);
    let edges = crate::config::paper::slope_edges_deg();
    for (kind, limit) in [
        (ModelKind::Linear, 0.12),
        (ModelKind::Gp, 0.05),
        (ModelKind::Bcm, 0.05),
        (ModelKind::Igmn, 0.05),
        (ModelKind::Gng, 0.05),
        (ModelKind::Lwpr, 0.05),
    ] {
        let mut m = kind.build(1, &edges, 6);
        m.fit(&data).unwrap();
        let e = rmse(m.as_ref());
        eprintln!("{kind}: RMSE {e}");
        assert!(e <= limit, "{kind}: RMSE {e} > {limit}");
    }
}

/// The learners predict the same whatever the order of the samples, within what each allows:
/// linear and gp exactly (to rounding), the committee within 0.02 (its experts are other
/// subsets; measured ≤ 0.002), GNG within 0.05 (measured ≤ 0.033), LWPR within 0.02 (its
/// fields are founded where the first samples fall; measured ≤ 0.012); the IGMN is order-sensitive
/// on these descriptors — its components form where the early samples fall — and moves by up
/// to 0.27 (tolerance 0.3; docs/method.md, "Learned cost models").
#[test]
fn predictions_do_not_depend_on_the_order_of_the_samples() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut data: Vec<Observation> = (0..400)
        .map(|_| {
            let lc = rng.gen_range(0..2usize);
            let s: f64 = rng.gen_range(-30.0..30.0);
            let noise: f64 = rng.gen_range(-0.03..0.03);
            obs(lc, s, curve(s) + 0.1 * lc as f64 + noise)
        })
        .collect();
    let edges = crate::config::paper::slope_edges_deg();
    let probe: Vec<Descriptor> = (0..2)
        .flat_map(|lc| {
            [-25.0, -8.0, 0.0, 7.0, 22.0].map(|s| Descriptor {
                land_cover: lc,
                slope_deg: s,
            })
        })
        .collect();
    for (kind, tol) in [
        (ModelKind::Linear, 1e-12),
        (ModelKind::Gp, 1e-9),
        (ModelKind::Bcm, 0.02),
        (ModelKind::Igmn, 0.3),
        (ModelKind::Gng, 0.05),
        (ModelKind::Lwpr, 0.02),
    ] {
        let mut first: Option<Vec<f64>> = None;
        for _ in 0..5 {
            data.shuffle(&mut rng);
            let mut m = kind.build(2, &edges, 6);
            m.fit(&data).unwrap();
            let p: Vec<f64> = probe.iter().map(|x| m.predict(x).mean).collect();
            match &first {
                None => first = Some(p),
                Some(f) => {
                    let worst = f
                        .iter()
                        .zip(&p)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    eprintln!("{kind}: worst change after a shuffle {worst}");
                    for (a, b) in f.iter().zip(&p) {
                        assert!((a - b).abs() <= tol, "{kind}: {a} vs {b} after a shuffle");
                    }
                }
            }
        }
    }
}

/// Updating with the second half equals fitting on all for the baseline; the committee's
/// update only adds experts.
#[test]
fn updates_add_to_what_was_learned() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let data = curve_samples(&mut rng);
    let edges = crate::config::paper::slope_edges_deg();
    let mut all = ModelKind::Linear.build(1, &edges, 6);
    all.fit(&data).unwrap();
    let mut inc = ModelKind::Linear.build(1, &edges, 6);
    inc.fit(&data[..100]).unwrap();
    inc.update(&data[100..]).unwrap();
    for s in [-30.0, -12.0, 0.0, 5.0, 20.0] {
        let x = Descriptor {
            land_cover: 0,
            slope_deg: s,
        };
        assert_eq!(all.predict(&x), inc.predict(&x));
    }
    let mut bcm = super::bcm::BcmModel::new();
    bcm.fit(&data[..120]).unwrap();
    bcm.update(&data[120..]).unwrap();
    // 120 samples are experts of 50, 50, 20; the update fills the third to 50, then adds one.
    assert_eq!(bcm.experts(), 4);
    let e = rmse(&bcm);
    assert!(e <= 0.05, "updated committee RMSE {e}");
}

/// `[table] fill_model = "gp"`: the classes the ordinal filling interpolated, extrapolated or
/// left to the fallback get the GP's prediction at their mid slope and its sd; measured
/// classes keep their cost and get the standard error of their samples' mean; a blocked land
/// cover and one never measured stay as they were.
#[test]
fn a_learned_model_fills_the_unmeasured_classes_of_a_table() {
    use crate::table::{FillRules, LandCover, Provenance, fill_partial};
    let edges = crate::config::paper::slope_edges_deg();
    let lc = |code: u8, blocked: bool| LandCover {
        code,
        abbr: format!("L{code}"),
        name: format!("land cover {code}"),
        blocked,
    };
    let land_covers = [lc(1, false), lc(2, false), lc(3, true)];
    // Land cover 1 driven on classes −1, 0, 1 (the cost rises with slope); 2 never.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let truth = |s: f64| 0.3 + 0.01 * s;
    let data: Vec<Observation> = (0..300)
        .map(|_| {
            let s: f64 = rng.gen_range(-9.9..9.9);
            obs(0, s, truth(s) + rng.gen_range(-0.02..0.02))
        })
        .collect();
    let mut known = std::collections::BTreeMap::new();
    for sc in [-1, 0, 1] {
        let se = super::fill::standard_error(&data, 0, sc, &edges);
        assert!(se > 0.0 && se < 0.01, "class {sc}: standard error {se}");
        let mean = data
            .iter()
            .filter(|o| crate::terrain::slope_class(o.x.slope_deg, &edges) == sc)
            .map(|o| o.cost)
            .sum::<f64>()
            / data
                .iter()
                .filter(|o| crate::terrain::slope_class(o.x.slope_deg, &edges) == sc)
                .count() as f64;
        known.insert((1u8, sc), (mean, Provenance::Measured));
    }
    let rules = FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };
    let mut table = fill_partial(&land_covers, &edges, &known, &Default::default(), rules);
    let before = table.clone();
    super::fill::fill_with_model(&mut table, ModelKind::Gp, &data).unwrap();
    for (a, b) in before.cells.iter().zip(&table.cells) {
        match (a.land_cover, a.provenance) {
            (1, Provenance::Measured) => {
                assert_eq!(a.cost, b.cost);
                assert_eq!(b.provenance, Provenance::Measured);
                assert!(b.cost_sd.is_some_and(|s| s > 0.0 && s < 0.01));
            }
            (1, p) => {
                assert!(p.is_filled());
                assert_eq!(b.provenance, Provenance::Predicted(ModelKind::Gp));
                let sd = b.cost_sd.unwrap();
                assert!(sd > 0.0, "class {}: sd {sd}", a.slope_class);
                // Next to the data the GP follows the trend; far from it, it returns towards
                // its prior mean with a larger sd.
                if a.slope_class == 2 {
                    assert!((b.cost - truth(12.5)).abs() < 0.05, "class 2: {}", b.cost);
                }
            }
            _ => assert_eq!(a, b, "land cover {} changed", a.land_cover),
        }
    }
    let sd_of = |sc: i32| table.cell(1, sc).unwrap().cost_sd.unwrap();
    assert!(sd_of(3) > sd_of(2) && sd_of(2) > sd_of(1));
    // The ordinal filling is the table's own: `linear` changes nothing.
    let mut same = before.clone();
    super::fill::fill_with_model(&mut same, ModelKind::Linear, &data).unwrap();
    assert_eq!(same, before);
}

/// A table without a measured class has nothing to hold out: the benchmark says so instead of
/// scoring nothing as 0.
#[test]
fn a_benchmark_without_measured_classes_is_refused() {
    use crate::table::{FillRules, LandCover, fill_partial};
    let edges = crate::config::paper::slope_edges_deg();
    let lc = LandCover {
        code: 1,
        abbr: "NF".into(),
        name: "natural floor".into(),
        blocked: false,
    };
    let rules = FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };
    let table = fill_partial(
        &[lc],
        &edges,
        &Default::default(),
        &Default::default(),
        rules,
    );
    let data = vec![obs(0, 0.0, 0.3); 3];
    let e = super::benchmark::run(&table, &data, &ModelKind::ALL)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("no measured class"), "{e}");
}

/// The benchmark's leave-one-class-out by hand, with the `linear` model (the table's own
/// filling over the samples' means) on one land cover whose classes −1 … 3 were driven at
/// 0.2, 0.3, 0.4, 0.5 and 1.0, four equal samples each. Holding a class out, the model fills
/// it from the others: −1 extrapolates 0.3 − 0.1 = 0.2, 0 interpolates (0.2 + 0.4)/2 = 0.3,
/// 1 interpolates 0.4, 2 interpolates (0.4 + 1.0)/2 = 0.7 (0.2 off), 3 extrapolates
/// 0.5 + 0.1 = 0.6 (0.4 off). So MAE = (0.2 + 0.4)/5 = 0.12 and RMSE = √((0.04 + 0.16)/5) = 0.2;
/// every sample of the first three classes is correct (0 off, within any 2σ > 0), none of the
/// last two (a reference fitted on four equal costs has 2σ far below 0.2): R = 12/20 = 0.6
/// over 20 descriptors. The held-out class has no training sample, so its sd is NaN.
#[test]
fn the_benchmark_scores_a_leave_one_class_out_by_hand() {
    use crate::table::{FillRules, LandCover, Provenance, fill_partial};
    let edges = crate::config::paper::slope_edges_deg();
    let lc = LandCover {
        code: 7,
        abbr: "G".into(),
        name: "grass".into(),
        blocked: false,
    };
    // A slope inside each class: −1 is [−10, −3), 0 [−3, 3), 1 [3, 10), 2 [10, 15), 3 [15, 45).
    let classes = [
        (-1, -5.0, 0.2),
        (0, 0.0, 0.3),
        (1, 5.0, 0.4),
        (2, 12.0, 0.5),
        (3, 20.0, 1.0),
    ];
    let mut known = std::collections::BTreeMap::new();
    let mut data = Vec::new();
    for &(sc, slope, cost) in &classes {
        known.insert((7u8, sc), (cost, Provenance::Measured));
        data.extend(std::iter::repeat_n(obs(0, slope, cost), 4));
    }
    let rules = FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };
    let table = fill_partial(&[lc], &edges, &known, &Default::default(), rules);
    let b = super::benchmark::run(&table, &data, &[ModelKind::Linear]).unwrap();
    let predicted: Vec<(i32, f64, usize, usize)> = b
        .classes
        .iter()
        .map(|c| (c.slope_class, c.predicted[0].0, c.predicted[0].2, c.n))
        .collect();
    let expected = [
        (-1, 0.2, 4),
        (0, 0.3, 4),
        (1, 0.4, 4),
        (2, 0.7, 0),
        (3, 0.6, 0),
    ];
    assert_eq!(predicted.len(), expected.len(), "{predicted:?}");
    for (p, e) in predicted.iter().zip(&expected) {
        assert_eq!((p.0, p.2, p.3), (e.0, e.2, 4), "{predicted:?}");
        assert!((p.1 - e.1).abs() < 1e-12, "{predicted:?}");
    }
    assert!(b.classes.iter().all(|c| c.predicted[0].1.is_nan()));
    for (c, &(_, _, cost)) in b.classes.iter().zip(&classes) {
        assert_eq!((c.land_cover, c.measured), (7, cost));
    }
    let s = &b.scores[0];
    assert_eq!(
        (s.model, s.classes, s.descriptors),
        (ModelKind::Linear, 5, 20)
    );
    assert!((s.mae - 0.12).abs() < 1e-12, "{s:?}");
    assert!((s.rmse - 0.2).abs() < 1e-12, "{s:?}");
    assert!((s.correctness_ratio - 0.6).abs() < 1e-12, "{s:?}");
}
