use super::*;
use crate::recording::Intervention;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

fn sample(t: f64, v: f64, sal: f64, stab: f64) -> Sample {
    Sample {
        recording: 0,
        t,
        x: 0.0,
        y: 0.0,
        heading_deg: 0.0,
        turn_deg: 0.0,
        values: [v, sal, stab],
        dropped: None,
        terrain: None,
        ends: [(0.0, 0.0); 2],
    }
}

const ALL: [FeatureName; 3] = FeatureName::ALL;

#[test]
fn one_gaussian_drops_beyond_2_71_sigma() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let n = Normal::new(1.0, 0.2).unwrap();
    let mut s: Vec<Sample> = (0..20_000)
        .map(|i| sample(i as f64, n.sample(&mut rng), -1.5, 0.01))
        .collect();
    let rows: Vec<Vec<f64>> = s.iter().map(|s| vec![s.values[0]]).collect();
    let m = fit_mixture(&rows, &["velocity"], &GmmConfig::default()).unwrap();
    // Density 0.01 in z units ⇔ |z| = sqrt(2 ln(0.3989/0.01)) = 2.7152.
    let z = (2.0 * (1.0 / (0.01 * std::f64::consts::TAU.sqrt())).ln()).sqrt();
    assert!((z - 2.7152).abs() < 1e-3);
    let (mu, sd) = m.scaling[0];
    assert!((m.density(&[mu + z * sd]) - 0.01).abs() < 2e-4);
    let report = gmm_filter(&mut s, &[FeatureName::Velocity], &GmmConfig::default()).unwrap();
    let share = report[0].dropped as f64 / 20_000.0;
    assert!((share - 0.0067).abs() < 0.002, "dropped {share}");
}

#[test]
fn finds_planted_outliers_per_sensor() {
    // 2 000 clean samples and 20 planted outliers: 10 GNSS jumps (speed 9 m/s) and 10 IMU
    // spikes (SAL −12). Each sensor's filter catches its own.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(6);
    let g = Normal::new(0.0, 1.0).unwrap();
    let mut s: Vec<Sample> = (0..2_000)
        .map(|i| {
            let e = [g.sample(&mut rng), g.sample(&mut rng), g.sample(&mut rng)];
            sample(
                i as f64,
                1.0 + 0.1 * e[0],
                -2.0 + 0.2 * e[1],
                0.02 + 0.002 * e[2],
            )
        })
        .collect();
    for k in 0..10 {
        s[100 + k * 150].values[0] = 9.0;
        s[150 + k * 150].values[1] = -12.0;
    }
    let reports = gmm_filter(&mut s, &ALL, &GmmConfig::default()).unwrap();
    assert_eq!(reports.len(), 2);
    for k in 0..10 {
        assert_eq!(s[100 + k * 150].dropped, Some(DropReason::GmmGnss));
        assert_eq!(s[150 + k * 150].dropped, Some(DropReason::GmmImu));
    }
    let clean_dropped = s.iter().filter(|x| !x.kept()).count() - 20;
    // Observed 39 of 2 000 (λ = 0.01 drops ~0.7 % per 1-D sensor, more in 2-D); bound twice that.
    assert!(clean_dropped < 80, "{clean_dropped} clean samples dropped");
}

#[test]
fn two_components_fit_two_terrains() {
    // Two terrains (speed 0.5 and 1.5 m/s) and outliers in between: with G = 2 the modes stay.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let g = Normal::new(0.0, 0.05).unwrap();
    let mut s: Vec<Sample> = (0..4_000)
        .map(|i| {
            sample(
                i as f64,
                if i % 2 == 0 { 0.5 } else { 1.5 } + g.sample(&mut rng),
                -2.0,
                0.02,
            )
        })
        .collect();
    s[7].values[0] = 1.0;
    let cfg = GmmConfig {
        components: 2,
        ..Default::default()
    };
    gmm_filter(&mut s, &[FeatureName::Velocity], &cfg).unwrap();
    assert_eq!(
        s[7].dropped,
        Some(DropReason::GmmGnss),
        "the gap between the modes is rare"
    );
    assert!(s.iter().filter(|x| x.kept()).count() > 3_800);
}

#[test]
fn degenerate_data_is_an_error_with_advice() {
    let mut s: Vec<Sample> = (0..100)
        .map(|i| sample(i as f64, 1.0, -2.0 + i as f64 * 0.01, 0.02))
        .collect();
    let e = gmm_filter(&mut s, &[FeatureName::Velocity], &GmmConfig::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`velocity` is constant") && e.contains("enabled = false"),
        "{e}"
    );
    let mut few: Vec<Sample> = (0..5)
        .map(|i| sample(i as f64, i as f64, -2.0, 0.02))
        .collect();
    let e = gmm_filter(&mut few, &[FeatureName::Velocity], &GmmConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("5 usable samples"), "{e}");
}

#[test]
fn interventions_mask_overlapping_windows() {
    let mut s: Vec<Sample> = (0..20).map(|i| sample(i as f64, 1.0, -2.0, 0.02)).collect();
    let iv = [Intervention {
        t_start: 5.2,
        t_end: 7.9,
        reason: "operator".into(),
    }];
    mask_interventions(&mut s, 0, &iv, 0.5, 0.5);
    let masked: Vec<f64> = s.iter().filter(|x| !x.kept()).map(|x| x.t).collect();
    // Windows [t − 0.5, t + 0.5] overlapping [5.2, 7.9]: t = 5, 6, 7, 8.
    assert_eq!(masked, vec![5.0, 6.0, 7.0, 8.0]);
    assert!(
        s.iter()
            .filter(|x| !x.kept())
            .all(|x| x.dropped == Some(DropReason::Intervention))
    );
    // Another recording's interventions do not touch these samples.
    let mut other = s.clone();
    mask_interventions(
        &mut other,
        1,
        &[Intervention {
            t_start: 0.0,
            t_end: 20.0,
            reason: String::new(),
        }],
        0.5,
        0.5,
    );
    assert_eq!(other, s);
}

/// Closed-form oracles for the mixture, not sharing its code: with one component EM's answer is
/// the sample mean and (biased) covariance, so the density must equal the bivariate normal pdf
/// written out here; with two well-separated components the means, covariances and weights of
/// the generating mixture come back.
#[test]
fn mixture_density_is_the_closed_form_bivariate_normal() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let g = Normal::new(0.0, 1.0).unwrap();
    // x = 1 + 0.3 e1, y = −2 + 0.2 (0.6 e1 + 0.8 e2): correlated, ρ = 0.6.
    let rows: Vec<Vec<f64>> = (0..5_000)
        .map(|_| {
            let (a, b) = (g.sample(&mut rng), g.sample(&mut rng));
            vec![1.0 + 0.3 * a, -2.0 + 0.2 * (0.6 * a + 0.8 * b)]
        })
        .collect();
    let cfg = GmmConfig {
        zscore: false,
        ..Default::default()
    };
    let m = fit_mixture(&rows, &["a", "b"], &cfg).unwrap();
    let n = rows.len() as f64;
    let (mx, my) = (
        rows.iter().map(|r| r[0]).sum::<f64>() / n,
        rows.iter().map(|r| r[1]).sum::<f64>() / n,
    );
    let c = |i: usize, j: usize, mi: f64, mj: f64| {
        rows.iter().map(|r| (r[i] - mi) * (r[j] - mj)).sum::<f64>() / n
    };
    // linfa regularises the covariance by 1e-6 on the diagonal.
    let (sxx, syy, sxy) = (
        c(0, 0, mx, mx) + 1e-6,
        c(1, 1, my, my) + 1e-6,
        c(0, 1, mx, my),
    );
    let pdf = |x: f64, y: f64| {
        let det = sxx * syy - sxy * sxy;
        let (dx, dy) = (x - mx, y - my);
        let q = (syy * dx * dx - 2.0 * sxy * dx * dy + sxx * dy * dy) / det;
        (-0.5 * q).exp() / (std::f64::consts::TAU * det.sqrt())
    };
    for (x, y) in [
        (1.0, -2.0),
        (1.3, -1.9),
        (0.5, -2.3),
        (1.6, -2.4),
        (2.0, -1.0),
    ] {
        let (got, want) = (m.density(&[x, y]), pdf(x, y));
        // Observed agreement ~1e-9 relative (EM's convergence); tolerance 1e-6.
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "({x}, {y}): mixture {got} vs closed form {want}"
        );
    }
    // Two components: 30 % at (0, 0) with sd (0.1, 0.2), 70 % at (3, 1) with sd (0.3, 0.1).
    let rows: Vec<Vec<f64>> = (0..6_000)
        .map(|i| {
            let (a, b) = (g.sample(&mut rng), g.sample(&mut rng));
            if i % 10 < 3 {
                vec![0.1 * a, 0.2 * b]
            } else {
                vec![3.0 + 0.3 * a, 1.0 + 0.1 * b]
            }
        })
        .collect();
    let m = fit_mixture(
        &rows,
        &["a", "b"],
        &GmmConfig {
            components: 2,
            zscore: false,
            ..Default::default()
        },
    )
    .unwrap();
    let mut comps: Vec<&gmm::Component> = m.components.iter().collect();
    comps.sort_by(|a, b| a.mean[0].total_cmp(&b.mean[0]));
    let truth = [(0.3, [0.0, 0.0], [0.1, 0.2]), (0.7, [3.0, 1.0], [0.3, 0.1])];
    for (c, (w, mean, sd)) in comps.iter().zip(truth) {
        let cov = c.covariance();
        // Sampling error at n ≈ 1 800–4 200: mean ± 3 sd/√n < 0.02, sd within ~5 %.
        assert!((c.weight - w).abs() < 0.02, "weight {} vs {w}", c.weight);
        for k in 0..2 {
            assert!(
                (c.mean[k] - mean[k]).abs() < 0.02,
                "mean {} vs {}",
                c.mean[k],
                mean[k]
            );
            assert!(
                (cov[(k, k)].sqrt() / sd[k] - 1.0).abs() < 0.05,
                "sd {} vs {}",
                cov[(k, k)].sqrt(),
                sd[k]
            );
        }
        assert!(
            cov[(0, 1)].abs() < 0.003,
            "independent axes: {}",
            cov[(0, 1)]
        );
    }
}

/// A platform limited to 2 m/s: samples faster than 1.25 × 2 = 2.5 m/s are implausible (2.5
/// itself is not), a sample dropped earlier keeps its first reason and is not counted.
#[test]
fn implausible_speed_marks_only_what_exceeds_the_margin() {
    let speeds = [1.0, 2.4, 2.5, 2.500_001, 3.0, 9.0];
    let mut s: Vec<Sample> = speeds
        .iter()
        .enumerate()
        .map(|(i, &v)| sample(i as f64, v, -2.0, 0.02))
        .collect();
    s[5].drop_for(DropReason::Gap);
    assert_eq!(mask_implausible_speed(&mut s, 2.0), 2);
    let reasons: Vec<Option<DropReason>> = s.iter().map(|x| x.dropped).collect();
    use DropReason::{Gap, ImplausibleSpeed as Fast};
    assert_eq!(
        reasons,
        [None, None, None, Some(Fast), Some(Fast), Some(Gap)]
    );
}

/// A receiver's quantised speed: near-equal values and one far outlier (linfa's EM failed on it
/// with "Undefined ordering"). One component is fitted directly; its density is the normal
/// density of the z-score with the sample variance (+ the 1e-6 regularisation), computed here
/// by hand.
#[test]
fn one_component_is_the_sample_gaussian_even_with_a_far_outlier() {
    let mut rows: Vec<Vec<f64>> = (0..3000)
        .map(|i| vec![0.9974 + 0.0001 * (i % 40) as f64])
        .collect();
    rows.push(vec![0.765]);
    let cfg = GmmConfig::default();
    let m = super::fit_mixture(&rows, &["velocity"], &cfg).unwrap();
    let n = rows.len() as f64;
    let mean = rows.iter().map(|r| r[0]).sum::<f64>() / n;
    let sd = (rows.iter().map(|r| (r[0] - mean).powi(2)).sum::<f64>() / n).sqrt();
    // z-scored data have mean 0 and variance 1; the fit adds 1e-6.
    let var = 1.0 + 1e-6;
    for x in [0.765, 0.998, 1.0013] {
        let z = (x - mean) / sd;
        let pdf = (-0.5 * z * z / var).exp() / (std::f64::consts::TAU * var).sqrt();
        let got = m.density(&[x]);
        assert!(
            (got - pdf).abs() <= 1e-9 * pdf.max(1e-300),
            "x {x}: {got} vs {pdf}"
        );
    }
}
