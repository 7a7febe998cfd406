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
    assert!(clean_dropped < 200, "{clean_dropped} clean samples dropped");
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
