use super::*;
use crate::recording::stream_stats;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

fn track(t: Vec<f64>, x: Vec<f64>, y: Vec<f64>) -> Track {
    let stats = stream_stats(&t, t.len(), 0, 3.0);
    Track {
        t,
        x,
        y,
        speed_mps: None,
        wheel_speed_mps: None,
        stats,
    }
}

fn imu(t: Vec<f64>, gx: Vec<f64>, gy: Vec<f64>, gz: Vec<f64>) -> Imu {
    let n = t.len();
    let stats = stream_stats(&t, n, 0, 3.0);
    Imu {
        path: "imu.csv".into(),
        t,
        gx,
        gy,
        gz,
        ax: vec![0.0; n],
        ay: vec![0.0; n],
        az: vec![9.81; n],
        roll: None,
        stats,
    }
}

fn quiet_imu(t0: f64, secs: f64) -> Imu {
    let t: Vec<f64> = (0..(secs * 100.0) as usize)
        .map(|k| t0 + k as f64 * 0.01)
        .collect();
    let n = t.len();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let mut g = || (0..n).map(|_| noise.sample(&mut rng)).collect::<Vec<f64>>();
    let (a, b, c) = (g(), g(), g());
    imu(t, a, b, c)
}

fn run(track: &Track, imu: &Imu) -> Vec<Sample> {
    extract(
        track,
        imu,
        &WindowConfig::default(),
        &FeatureConfig::default(),
        0,
    )
}

#[test]
fn straight_line_at_constant_speed() {
    // 1.2 m/s towards 60° (ENE) for 60 s, 20 Hz, with 3 mm position noise.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.003).unwrap();
    let h = 60f64.to_radians();
    let t: Vec<f64> = (0..1200).map(|k| 100.0 + k as f64 * 0.05).collect();
    let x = t
        .iter()
        .map(|&t| 1.2 * (t - 100.0) * h.sin() + noise.sample(&mut rng))
        .collect();
    let y = t
        .iter()
        .map(|&t| 1.2 * (t - 100.0) * h.cos() + noise.sample(&mut rng))
        .collect();
    let samples = run(&track(t, x, y), &quiet_imu(100.0, 60.0));
    assert_eq!(samples.len(), 59, "grid 101..=159 s");
    assert_eq!(samples[0].t, 101.0);
    for s in &samples {
        assert!(s.kept());
        assert!((s.speed_mps() - 1.2).abs() < 0.03, "{}", s.speed_mps());
        assert!((s.heading_deg - 60.0).abs() < 1.0, "{}", s.heading_deg);
        let along = 1.2 * (s.t - 100.0);
        assert!((s.x - along * h.sin()).abs() < 0.02 && (s.y - along * h.cos()).abs() < 0.02);
    }
}

#[test]
fn heading_follows_a_circle() {
    // Counter-clockwise circle of radius 20 m at 1 m/s: heading = bearing of the tangent.
    let (r, w) = (20.0, 1.0 / 20.0);
    let t: Vec<f64> = (0..2400).map(|k| k as f64 * 0.05).collect();
    let x = t.iter().map(|&t| r * (w * t).cos()).collect();
    let y = t.iter().map(|&t| r * (w * t).sin()).collect();
    let samples = run(&track(t, x, y), &quiet_imu(0.0, 120.0));
    for s in &samples {
        // Velocity (−sin, cos) of the angle wt → bearing atan2(−sin, cos) = −wt (+360).
        let expect = (-(w * s.t).to_degrees()).rem_euclid(360.0);
        let diff = (s.heading_deg - expect + 540.0).rem_euclid(360.0) - 180.0;
        assert!(
            diff.abs() < 0.5,
            "t {} heading {} expected {}",
            s.t,
            s.heading_deg,
            expect
        );
        assert!((s.speed_mps() - 1.0).abs() < 0.01);
    }
}

fn sal_of(signal: impl Fn(f64) -> f64) -> f64 {
    let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
    let g: Vec<f64> = t.iter().map(|&t| signal(t)).collect();
    let i = imu(t.clone(), g.clone(), g.clone(), g);
    let tr = track(
        t.iter().step_by(5).copied().collect(),
        (0..200).map(|k| k as f64 * 0.05).collect(),
        vec![0.0; 200],
    );
    let samples = run(&tr, &i);
    samples
        .iter()
        .map(|s| s.value(FeatureName::Smoothness))
        .sum::<f64>()
        / samples.len() as f64
}

#[test]
fn sal_sees_vibration_inside_the_band_only() {
    let inside = sal_of(|t| (std::f64::consts::TAU * 27.0 * t).sin());
    let outside = sal_of(|t| (std::f64::consts::TAU * 4.0 * t).sin());
    assert!(inside < -2.0, "27 Hz tone: {inside}");
    assert!(outside > -1.1 && outside <= -1.0, "4 Hz tone: {outside}");
}

#[test]
fn sal_ignores_amplitude_and_stability_grows_with_it() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let white: Vec<f64> = (0..1000)
        .map(|_| Normal::new(0.0, 1.0).unwrap().sample(&mut rng))
        .collect();
    let small = sal_of(|t| 0.01 * white[(t * 100.0).round() as usize % 1000]);
    let large = sal_of(|t| 1.0 * white[(t * 100.0).round() as usize % 1000]);
    assert!((small - large).abs() < 1e-9, "{small} vs {large}");
    assert!(small < -3.0, "white noise is jagged: {small}");
    let stab = |amp: f64| {
        let mut calc = Xoshiro256PlusPlus::seed_from_u64(4);
        let rate: Vec<f64> = (0..100)
            .map(|_| amp * Normal::new(0.0, 1.0).unwrap().sample(&mut calc))
            .collect();
        roll_stability(&rate, 100.0)
    };
    let (s1, s2) = (stab(0.1), stab(0.4));
    assert!(
        (s2 / s1 - 4.0).abs() < 1e-9,
        "stability is linear in amplitude: {s1} {s2}"
    );
}

#[test]
fn windows_never_span_a_gap() {
    // GNSS missing between 20 s and 25 s: samples whose window touches the hole are `gap`.
    let t: Vec<f64> = (0..800)
        .map(|k| k as f64 * 0.05)
        .filter(|&t| !(20.0..25.0).contains(&t))
        .collect();
    let x: Vec<f64> = t.clone();
    let tr = track(t, x, vec![0.0; 700]);
    let samples = run(&tr, &quiet_imu(0.0, 40.0));
    for s in &samples {
        let touches = s.t + 0.5 > 19.95 && s.t - 0.5 < 25.0;
        assert_eq!(s.dropped == Some(DropReason::Gap), touches, "t = {}", s.t);
        if s.kept() {
            assert!((s.speed_mps() - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn standing_still_is_stationary() {
    // 10 s still (2 cm of GNSS jitter), then 10 s at 1 m/s north.
    let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.05).collect();
    let y: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            if t < 10.0 {
                0.02 * ((k % 2) as f64)
            } else {
                t - 10.0
            }
        })
        .collect();
    let samples = run(&track(t, vec![0.0; 400], y), &quiet_imu(0.0, 20.0));
    for s in &samples {
        if s.t <= 9.0 {
            assert_eq!(s.dropped, Some(DropReason::Stationary), "t = {}", s.t);
            assert!(s.heading_deg.is_nan());
        } else if s.t >= 11.0 {
            assert!(s.kept() && s.heading_deg.abs() < 1e-6, "t = {}", s.t);
        }
    }
}
