//! Stability: the square root of the roll-angle variance over a window (the hexapod papers'
//! cost), with the roll angle integrated from the roll rate, or taken from a `roll` attitude
//! column when the IMU file has one. Higher is worse.

use super::{Feature, Sensor, Window};
use crate::config::FeatureName;

/// sqrt(var(roll angle)) over the window [rad].
pub struct Stability;

impl Feature for Stability {
    fn name(&self) -> FeatureName {
        FeatureName::Stability
    }
    fn sensor(&self) -> Sensor {
        Sensor::Imu
    }
    fn compute(&mut self, w: &Window) -> f64 {
        match w.roll {
            Some(roll) => crate::stats::population_sd(roll),
            None => roll_stability(w.gyro[0], w.imu_rate_hz),
        }
    }
}

/// sqrt(var(roll angle)) [rad] of a window of roll rates [rad/s] sampled at `fs_hz`.
/// The angle is integrated with the trapezoid rule from 0; its mean is removed by the variance.
pub fn roll_stability(roll_rate: &[f64], fs_hz: f64) -> f64 {
    if roll_rate.len() < 2 {
        return 0.0;
    }
    let dt = 1.0 / fs_hz;
    let (mut angle, mut sum, mut sum2) = (0.0f64, 0.0f64, 0.0f64);
    let n = roll_rate.len() as f64;
    for (i, &w) in roll_rate.iter().enumerate() {
        if i > 0 {
            angle += 0.5 * (w + roll_rate[i - 1]) * dt;
        }
        sum += angle;
        sum2 += angle * angle;
    }
    let mean = sum / n;
    (sum2 / n - mean * mean).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sinusoidal_roll_has_known_spread() {
        // roll angle = A sin(ωt) → rate = Aω cos(ωt); sd of a sinusoid over whole periods = A/√2.
        let (a, f, fs) = (0.05, 2.0, 1000.0);
        let w = std::f64::consts::TAU * f;
        let rate: Vec<f64> = (0..1000)
            .map(|i| a * w * (w * i as f64 / fs).cos())
            .collect();
        let s = roll_stability(&rate, fs);
        assert!((s - a / 2f64.sqrt()).abs() < 1e-3, "{s}");
        assert_eq!(roll_stability(&[0.0; 50], fs), 0.0);
    }
}
