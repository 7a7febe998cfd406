//! Velocity [m/s] of a window from its GNSS fixes (METHOD.md §2), by the configured estimator:
//! the path length over the duration (the paper's), the speed of a least-squares line through
//! the fixes, which white GNSS noise does not inflate, the receiver's own speed where the
//! recording has it (the default; the line fit where it has not), or the wheels' speed (wheel
//! odometry; on request only, as slip makes it overstate the speed over ground). Lower is worse;
//! the table inverts it at normalisation.

use super::{Feature, Sensor, Window};
use crate::config::{FeatureName, VelocityEstimator};

/// Speed over ground [m/s].
pub struct Velocity(pub VelocityEstimator);

impl Feature for Velocity {
    fn name(&self) -> FeatureName {
        FeatureName::Velocity
    }
    fn sensor(&self) -> Sensor {
        Sensor::Gnss
    }
    fn compute(&mut self, w: &Window) -> f64 {
        match self.0 {
            VelocityEstimator::PathLength => path_length_speed(w.gnss_t, w.x, w.y),
            VelocityEstimator::LineFit => line_fit_speed(w.gnss_t, w.x, w.y),
            VelocityEstimator::Receiver => match w.receiver_speed {
                Some(s) => s.iter().sum::<f64>() / s.len() as f64,
                None => line_fit_speed(w.gnss_t, w.x, w.y),
            },
            // A recording without wheel speeds is refused before features are computed
            // (`pipeline::reading`); NaN here would only be a window without fixes.
            VelocityEstimator::Wheel => w
                .wheel_speed
                .map_or(f64::NAN, |s| s.iter().sum::<f64>() / s.len() as f64),
        }
    }
}

/// Σ |p_k − p_{k−1}| / (t_last − t_first); NaN for a window without duration.
pub(crate) fn path_length_speed(t: &[f64], x: &[f64], y: &[f64]) -> f64 {
    let duration = t[t.len() - 1] - t[0];
    if duration <= 0.0 {
        return f64::NAN;
    }
    let length: f64 = (1..t.len())
        .map(|k| (x[k] - x[k - 1]).hypot(y[k] - y[k - 1]))
        .sum();
    length / duration
}

/// |(b_x, b_y)| for the least-squares lines x = a_x + b_x t and y = a_y + b_y t through the
/// fixes; NaN for fewer than two distinct times. On a curve of radius r it reads the chord
/// speed, v · sin(θ/2)/(θ/2) with θ = v·T/r (−0.7 % at 2 m/s, r = 5 m, T = 1 s).
pub(crate) fn line_fit_speed(t: &[f64], x: &[f64], y: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (tm, xm, ym) = (
        t.iter().sum::<f64>() / n,
        x.iter().sum::<f64>() / n,
        y.iter().sum::<f64>() / n,
    );
    let (mut stt, mut stx, mut sty) = (0.0, 0.0, 0.0);
    for k in 0..t.len() {
        let dt = t[k] - tm;
        stt += dt * dt;
        stx += dt * (x[k] - xm);
        sty += dt * (y[k] - ym);
    }
    if stt <= 0.0 {
        return f64::NAN;
    }
    (stx / stt).hypot(sty / stt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use rand_xoshiro::Xoshiro256PlusPlus;

    const RATE_HZ: f64 = 20.0;

    /// A 20 Hz track `pos(t)` with noise `noise(rng)` added per axis, cut into 1 s windows
    /// (21 fixes, a = b = 0.5 s) every second; the estimator's speed per window.
    fn speeds(
        seconds: usize,
        pos: impl Fn(f64) -> (f64, f64),
        mut noise: impl FnMut(&mut Xoshiro256PlusPlus) -> (f64, f64),
        estimate: fn(&[f64], &[f64], &[f64]) -> f64,
    ) -> Vec<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let n = seconds * RATE_HZ as usize + 1;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / RATE_HZ).collect();
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for &ti in &t {
            let (px, py) = pos(ti);
            let (ex, ey) = noise(&mut rng);
            x.push(px + ex);
            y.push(py + ey);
        }
        (1..seconds)
            .map(|s| {
                let (a, b) = ((s - 1) * 20 + 10, s * 20 + 10); // [s − 0.5, s + 0.5]
                estimate(&t[a..=b], &x[a..=b], &y[a..=b])
            })
            .collect()
    }

    fn median(mut v: Vec<f64>) -> f64 {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }

    fn white(sigma: f64) -> impl FnMut(&mut Xoshiro256PlusPlus) -> (f64, f64) {
        let d = Normal::new(0.0, sigma).unwrap();
        move |r| (d.sample(r), d.sample(r))
    }

    #[test]
    fn line_fit_meets_the_rtk_bias_targets() {
        for sigma in [0.02, 0.05] {
            for (v, tol) in [(0.3, 0.03), (1.0, 0.01), (2.0, 0.01)] {
                // A straight line heading 30° east of north.
                let (e, nth) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
                let m = median(speeds(
                    2000,
                    |t| (v * t * e, v * t * nth),
                    white(sigma),
                    line_fit_speed,
                ));
                assert!(
                    (m / v - 1.0).abs() < tol,
                    "line, σ {sigma}, {v} m/s: median {m}"
                );
                // A circle of radius 5 m.
                let r = 5.0;
                let m = median(speeds(
                    2000,
                    |t| (r * (v * t / r).cos(), r * (v * t / r).sin()),
                    white(sigma),
                    line_fit_speed,
                ));
                assert!(
                    (m / v - 1.0).abs() < tol,
                    "r = 5 m, σ {sigma}, {v} m/s: median {m}"
                );
            }
        }
    }

    #[test]
    fn path_length_is_inflated_by_white_noise() {
        // The paper's estimator on a straight 1.5 m/s drive with σ = 2 cm: about +7 %.
        let m = median(speeds(
            2000,
            |t| (1.5 * t, 0.0),
            white(0.02),
            path_length_speed,
        ));
        assert!(m / 1.5 > 1.04 && m / 1.5 < 1.10, "median {m}");
        let m = median(speeds(
            2000,
            |t| (1.5 * t, 0.0),
            white(0.02),
            line_fit_speed,
        ));
        assert!((m / 1.5 - 1.0).abs() < 0.01, "line fit median {m}");
    }

    #[test]
    fn path_length_is_the_polyline_length_over_the_window_duration_by_hand() {
        // A window late in a recording (t from 100 s): steps of 5 m (3-4-5) and 4 m (a turn
        // back south), 9 m in 2 s. A quotient of the times, t_last / t_first, or the one-axis
        // sum |dx| + |dy| would give 8.82 and 5.5 m/s (cargo-mutants found the first surviving).
        // No coordinate is 0, so a sum y_k + y_{k−1} in place of the difference gives 6.35
        // (with y = 0, 4, 0 it gave 4.5 as well: the second mutant found surviving). The
        // duration is not 1 s, so length × duration (18) is not length / duration either (the
        // third survivor, when the window lasted 1 s).
        let t = [100.0, 100.5, 102.0];
        let (x, y) = ([2.0, 5.0, 5.0], [1.0, 5.0, 1.0]);
        assert!((path_length_speed(&t, &x, &y) - 4.5).abs() < 1e-12);
        assert!(path_length_speed(&[5.0, 5.0], &[0.0, 1.0], &[0.0, 0.0]).is_nan());
    }

    #[test]
    fn a_speed_step_is_followed_within_two_windows() {
        // 1 m/s, then 2 m/s from t = 10 s.
        let pos = |t: f64| (if t < 10.0 { t } else { 10.0 + 2.0 * (t - 10.0) }, 0.0);
        let v = speeds(20, pos, |_| (0.0, 0.0), line_fit_speed);
        // Window k is centred on t = k + 1; the window centred on 11 s is after the step.
        assert!((v[8] - 1.0).abs() < 1e-9, "before the step: {}", v[8]);
        assert!((v[10] - 2.0).abs() < 1e-9, "one window after it: {}", v[10]);
        assert!(v[9] > 1.2 && v[9] < 1.8, "the window across it: {}", v[9]);
    }

    #[test]
    fn ordinary_receiver_noise_biases_walking_speeds() {
        // AR(1) noise, σ = 0.5 m, τ = 3 s (an ordinary receiver): no window-local estimator is
        // unbiased at walking speeds. Measured median bias of the line fit (seed 7, 4000 windows):
        // 0.3 m/s: +81.8 %, 1 m/s: +8.3 %, 2 m/s: +2.0 % (docs/method.md); asserted within a
        // factor of two either way. A recording's own receiver speed is the way out (open).
        let rho = (-1.0 / (RATE_HZ * 3.0)).exp();
        let innov = Normal::new(0.0, 0.5 * (1.0 - rho * rho).sqrt()).unwrap();
        for (v, measured) in [(0.3, 0.818), (1.0, 0.083), (2.0, 0.020)] {
            let mut state = (0.0f64, 0.0f64);
            let ar1 = |r: &mut Xoshiro256PlusPlus| {
                state = (
                    rho * state.0 + innov.sample(r),
                    rho * state.1 + innov.sample(r),
                );
                state
            };
            let m = median(speeds(4000, |t| (v * t, 0.0), ar1, line_fit_speed));
            let bias = m / v - 1.0;
            assert!(
                bias > 0.5 * measured && bias < 2.0 * measured,
                "{v} m/s: bias {bias:.3} (documented {measured})"
            );
            println!(
                "AR(1) σ 0.5 m τ 3 s, {v} m/s: median bias {:+.1} %",
                100.0 * bias
            );
        }
    }

    /// An accelerating receiver (1 → 3 m/s over the window) with uneven noise: the window's
    /// value is the mean of its 21 speeds, by hand Σ(1 + 0.1 k) = 42 and Σ noise = 0.01 · 40 −
    /// 21 · 0.02 = −0.02, so (42 − 0.02) / 21 = 1.999047619…; a median (2.0 + noise of the
    /// middle fix), the first or last speed, or the line fit of the positions would differ. The
    /// wheel estimator takes the wheels' speeds the same way.
    #[test]
    fn receiver_and_wheel_speeds_average_a_changing_speed() {
        let t: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.5 * t).collect();
        let y = vec![0.0; t.len()];
        let speed: Vec<f64> = (0..=20)
            .map(|k| 1.0 + 0.1 * k as f64 + 0.01 * ((k * 7) % 5) as f64 - 0.02)
            .collect();
        let expected = (42.0 - 0.02) / 21.0;
        fn win<'a>(
            t: &'a [f64],
            x: &'a [f64],
            y: &'a [f64],
            receiver: Option<&'a [f64]>,
            wheel: Option<&'a [f64]>,
        ) -> Window<'a> {
            Window {
                gnss_t: t,
                x,
                y,
                receiver_speed: receiver,
                wheel_speed: wheel,
                imu_t: t,
                gyro: [t, t, t],
                roll: None,
                imu_rate_hz: 20.0,
            }
        }
        let receiver =
            Velocity(VelocityEstimator::Receiver).compute(&win(&t, &x, &y, Some(&speed), None));
        assert!(
            (receiver - expected).abs() < 1e-12,
            "{receiver} vs {expected}"
        );
        let wheel =
            Velocity(VelocityEstimator::Wheel).compute(&win(&t, &x, &y, None, Some(&speed)));
        assert!((wheel - expected).abs() < 1e-12, "{wheel} vs {expected}");
        // The receiver estimator never reads the wheels.
        let only_wheels =
            Velocity(VelocityEstimator::Receiver).compute(&win(&t, &x, &y, None, Some(&speed)));
        assert!(
            (only_wheels - 0.5).abs() < 1e-9,
            "the line fit's 0.5 m/s: {only_wheels}"
        );
    }

    #[test]
    fn receiver_speed_wins_where_recorded() {
        let t: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
        let x: Vec<f64> = t.iter().map(|t| 2.0 * t).collect();
        let y = vec![0.0; t.len()];
        let speed = vec![0.5; t.len()];
        let w = |receiver: Option<&[f64]>| -> f64 {
            let g = [&t[..], &t[..], &t[..]];
            let win = Window {
                gnss_t: &t,
                x: &x,
                y: &y,
                receiver_speed: receiver,
                wheel_speed: None,
                imu_t: &t,
                gyro: g,
                roll: None,
                imu_rate_hz: 20.0,
            };
            Velocity(VelocityEstimator::Receiver).compute(&win)
        };
        assert!(
            (w(Some(&speed)) - 0.5).abs() < 1e-12,
            "the receiver's 0.5 m/s"
        );
        assert!(
            (w(None) - 2.0).abs() < 1e-9,
            "no receiver speed: the line fit's 2 m/s"
        );
    }
}
