//! Smoothness: spectral arc length of each gyro axis in the window, averaged over the three axes
//! (METHOD.md §2), by the paper's fixed-band SAL or the reference SPARC. More negative is worse;
//! the table negates it at normalisation.

use super::{Feature, Sensor, Window};
use crate::config::{FeatureConfig, FeatureName, SmoothnessMethod};
use crate::features::SpectralArcLength;

/// Mean SAL (or SPARC) of the three gyro axes.
pub struct Smoothness {
    calc: SpectralArcLength,
    method: SmoothnessMethod,
    band_hz: [f64; 2],
    cutoff_hz: f64,
    amplitude_threshold: f64,
}

impl Smoothness {
    /// A smoothness feature with its FFT plan and scratch buffers.
    pub fn new(cfg: &FeatureConfig) -> Self {
        Self {
            calc: SpectralArcLength::new(cfg.padlevel),
            method: cfg.smoothness_method,
            band_hz: cfg.sal_band_hz,
            cutoff_hz: cfg.sparc_cutoff_hz,
            amplitude_threshold: cfg.sparc_amplitude_threshold,
        }
    }
}

impl Feature for Smoothness {
    fn name(&self) -> FeatureName {
        FeatureName::Smoothness
    }
    fn sensor(&self) -> Sensor {
        Sensor::Imu
    }
    fn compute(&mut self, w: &Window) -> f64 {
        let fs = w.imu_rate_hz;
        let mut sum = 0.0;
        for axis in w.gyro {
            sum += match self.method {
                SmoothnessMethod::Sal => self.calc.sal(axis, fs, self.band_hz),
                SmoothnessMethod::Sparc => {
                    self.calc
                        .sparc(axis, fs, self.cutoff_hz, self.amplitude_threshold)
                }
            };
        }
        sum / 3.0
    }
}
