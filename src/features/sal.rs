//! Smoothness from the spectrum of a window: the spectral arc length over a fixed band (SAL,
//! the paper's choice, METHOD.md §2) and the reference SPARC with its adaptive cut-off
//! (Balasubramanian et al. 2015, "On the analysis of movement smoothness").
//!
//! FFT plans and buffers are kept in the struct and reused, so a window costs no allocation
//! once the largest FFT size has been seen.

use realfft::{RealFftPlanner, RealToComplex};
use std::collections::HashMap;
use std::sync::Arc;

/// Reusable spectral-arc-length calculator.
pub struct SpectralArcLength {
    planner: RealFftPlanner<f64>,
    plans: HashMap<usize, Arc<dyn RealToComplex<f64>>>,
    input: Vec<f64>,
    spectrum: Vec<realfft::num_complex::Complex<f64>>,
    scratch: Vec<realfft::num_complex::Complex<f64>>,
    magnitude: Vec<f64>,
    /// Zero padding: FFT length 2^(ceil(log2 N) + padlevel).
    pub padlevel: u32,
}

impl Default for SpectralArcLength {
    fn default() -> Self {
        Self::new(4)
    }
}

impl SpectralArcLength {
    /// A calculator with the given zero-padding level (4 in the paper and the SPARC reference).
    pub fn new(padlevel: u32) -> Self {
        Self {
            planner: RealFftPlanner::new(),
            plans: HashMap::new(),
            input: Vec::new(),
            spectrum: Vec::new(),
            scratch: Vec::new(),
            magnitude: Vec::new(),
            padlevel,
        }
    }

    /// Normalised magnitude spectrum of `x` (mean removed if `demean`) into `self.magnitude`;
    /// returns the bin width in Hz, or `None` if the spectrum is all zero.
    fn normalised_spectrum(&mut self, x: &[f64], fs_hz: f64, demean: bool) -> Option<f64> {
        let n = x.len().max(1);
        let nfft = 1usize << ((n as f64).log2().ceil() as u32 + self.padlevel);
        let plan = self
            .plans
            .entry(nfft)
            .or_insert_with(|| self.planner.plan_fft_forward(nfft))
            .clone();
        let mean = if demean {
            x.iter().sum::<f64>() / n as f64
        } else {
            0.0
        };
        self.input.clear();
        self.input.extend(x.iter().map(|v| v - mean));
        self.input.resize(nfft, 0.0);
        self.spectrum.resize(nfft / 2 + 1, Default::default());
        self.scratch
            .resize(plan.get_scratch_len(), Default::default());
        plan.process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch)
            .ok()?;
        self.magnitude.clear();
        self.magnitude
            .extend(self.spectrum.iter().map(|c| c.norm()));
        let max = self.magnitude.iter().cloned().fold(0.0, f64::max);
        if max.is_nan() || max <= 0.0 {
            return None;
        }
        self.magnitude.iter_mut().for_each(|m| *m /= max);
        Some(fs_hz / nfft as f64)
    }

    /// SAL of one signal over the band [lo, hi] Hz: −Σ sqrt((Δf/(hi−lo))² + ΔM²).
    /// A window with no variation returns −1 (a flat spectrum's arc length).
    pub fn sal(&mut self, x: &[f64], fs_hz: f64, band_hz: [f64; 2]) -> f64 {
        let Some(df) = self.normalised_spectrum(x, fs_hz, true) else {
            return -1.0;
        };
        let [lo, hi] = band_hz;
        let k0 = (lo / df).ceil() as usize;
        let k1 = ((hi / df).floor() as usize).min(self.magnitude.len() - 1);
        if k1 <= k0 {
            return -1.0;
        }
        let step = df / (hi - lo);
        let m = &self.magnitude[k0..=k1];
        -m.windows(2).map(|w| step.hypot(w[1] - w[0])).sum::<f64>()
    }

    /// The reference SPARC: spectrum up to `cutoff_hz`, trimmed to where it exceeds
    /// `amplitude_threshold`, arc length with Δf normalised by the trimmed band.
    pub fn sparc(
        &mut self,
        x: &[f64],
        fs_hz: f64,
        cutoff_hz: f64,
        amplitude_threshold: f64,
    ) -> f64 {
        let Some(df) = self.normalised_spectrum(x, fs_hz, false) else {
            return -1.0;
        };
        let kc = ((cutoff_hz / df).floor() as usize).min(self.magnitude.len() - 1);
        let sel = &self.magnitude[..=kc];
        let first = sel.iter().position(|&m| m >= amplitude_threshold);
        let last = sel.iter().rposition(|&m| m >= amplitude_threshold);
        let (Some(a), Some(b)) = (first, last) else {
            return -1.0;
        };
        if b <= a {
            return -1.0;
        }
        let step = 1.0 / (b - a) as f64;
        -sel[a..=b]
            .windows(2)
            .map(|w| step.hypot(w[1] - w[0]))
            .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparc_reference_vector() {
        let x: Vec<f64> = (0..200)
            .map(|i| {
                let t = -1.0 + i as f64 * 0.01;
                (-5.0 * t * t).exp()
            })
            .collect();
        let v = SpectralArcLength::new(4).sparc(&x, 100.0, 10.0, 0.05);
        assert!((v - -1.41403).abs() < 5e-5, "{v}");
    }

    #[test]
    fn sinusoid_in_band_is_less_smooth_than_outside() {
        let mut s = SpectralArcLength::new(4);
        let sig = |f: f64| {
            (0..100)
                .map(|i| (std::f64::consts::TAU * f * i as f64 / 100.0).sin())
                .collect::<Vec<_>>()
        };
        let inside = s.sal(&sig(27.0), 100.0, [20.0, 35.0]);
        let outside = s.sal(&sig(5.0), 100.0, [20.0, 35.0]);
        assert!(inside < outside - 0.5, "inside {inside} outside {outside}");
        assert!(outside <= -1.0 + 1e-9 && outside > -1.1, "{outside}");
    }

    #[test]
    fn constant_window_is_flat() {
        assert_eq!(
            SpectralArcLength::new(4).sal(&[3.0; 100], 100.0, [20.0, 35.0]),
            -1.0
        );
    }

    /// Against an independent numpy implementation (`scripts/sal_reference.py`, committed with
    /// its output): white noise, a chirp, two tones and IMU-like windows at 100, 200 and 400 Hz,
    /// even and odd lengths, two SAL bands and two SPARC settings. Observed agreement ~1e-13;
    /// tolerance 1e-9.
    #[test]
    fn matches_the_numpy_reference() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/sal_reference.json"
        );
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let cases = doc["cases"].as_array().unwrap();
        assert_eq!(cases.len(), 24);
        let mut s = SpectralArcLength::new(4);
        let mut worst = 0.0f64;
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let fs = c["fs_hz"].as_f64().unwrap();
            let x: Vec<f64> = c["signal"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let got = [
                ("sal_20_35", s.sal(&x, fs, [20.0, 35.0])),
                ("sal_10_45", s.sal(&x, fs, [10.0, 45.0])),
                ("sparc_10_005", s.sparc(&x, fs, 10.0, 0.05)),
                ("sparc_40_01", s.sparc(&x, fs, 40.0, 0.1)),
            ];
            for (key, v) in got {
                let want = c[key].as_f64().unwrap();
                worst = worst.max((v - want).abs());
                assert!((v - want).abs() < 1e-9, "{name} {key}: {v} vs numpy {want}");
            }
        }
        println!("largest difference to numpy: {worst:e}");
    }
}
