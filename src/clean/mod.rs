//! Cleaning (METHOD.md §3): drop samples whose window overlaps an operator intervention, then
//! the per-sensor GMM outlier filter. A sample survives only if every sensor's features did;
//! each dropped sample keeps its reason.

pub mod gmm;

use crate::Result;
use crate::config::{FeatureName, GmmConfig};
use crate::features::{Sensor, sensor_of};
use crate::recording::Intervention;
use crate::sample::{DropReason, Sample};

pub use gmm::{GaussianMixture, fit_mixture};

/// Marks `intervention` on samples whose window `[t − before_s, t + after_s]` overlaps any
/// interval of `interventions` (of the sample's recording).
pub(crate) fn mask_interventions(
    samples: &mut [Sample],
    recording: usize,
    interventions: &[Intervention],
    before_s: f64,
    after_s: f64,
) {
    for s in samples.iter_mut().filter(|s| s.recording == recording) {
        let (lo, hi) = (s.t - before_s, s.t + after_s);
        if interventions
            .iter()
            .any(|iv| iv.t_start <= hi && iv.t_end >= lo)
        {
            s.drop_for(DropReason::Intervention);
        }
    }
}

/// Margin over the platform's speed limit before a sample's speed is implausible.
pub const SPEED_MARGIN: f64 = 1.25;

/// Marks `implausible_speed` on samples faster than `SPEED_MARGIN × max_speed_mps` (GNSS jumps:
/// a platform limited to 2 m/s did not drive 3 m/s). Returns how many were marked.
pub(crate) fn mask_implausible_speed(samples: &mut [Sample], max_speed_mps: f64) -> usize {
    let limit = SPEED_MARGIN * max_speed_mps;
    let mut n = 0;
    for s in samples.iter_mut().filter(|s| s.kept()) {
        if s.value(FeatureName::Velocity) > limit {
            s.drop_for(DropReason::ImplausibleSpeed);
            n += 1;
        }
    }
    n
}

/// What the GMM filter did for one sensor.
#[derive(Debug, Clone)]
pub struct SensorFilter {
    /// The sensor whose features were filtered.
    pub sensor: Sensor,
    /// Its features, in the fitted order.
    pub features: Vec<FeatureName>,
    /// Samples the mixture was fitted to.
    pub fitted: usize,
    /// Of those, below the density threshold.
    pub dropped: usize,
    /// The fitted mixture.
    pub mixture: GaussianMixture,
}

/// The per-sensor GMM filter over the samples still kept; `features` are the enabled ones.
/// Returns one report per sensor that has features.
pub fn gmm_filter(
    samples: &mut [Sample],
    features: &[FeatureName],
    cfg: &GmmConfig,
) -> Result<Vec<SensorFilter>> {
    if !cfg.enabled {
        return Ok(Vec::new());
    }
    let candidates = candidates(samples);
    let mut fitted = Vec::new();
    for (sensor, fs) in sensor_features(features) {
        let data = rows(samples, &candidates, &fs);
        let names: Vec<&str> = fs.iter().map(|f| f.as_str()).collect();
        let mixture = fit_mixture(&data, &names, cfg)?;
        fitted.push((sensor, fs, mixture));
    }
    Ok(apply_mixtures(samples, fitted, cfg.density_threshold))
}

/// The GMM filter with mixtures fitted before (a table's frozen cleaning): every kept sample
/// below `density_threshold` under its sensor's mixture is dropped, as [`gmm_filter`] drops
/// them under a fresh fit. Reports count the samples the mixtures were applied to.
pub(crate) fn apply_mixtures(
    samples: &mut [Sample],
    mixtures: Vec<(Sensor, Vec<FeatureName>, GaussianMixture)>,
    density_threshold: f64,
) -> Vec<SensorFilter> {
    let candidates = candidates(samples);
    let mut reports = Vec::new();
    // Each sensor is filtered on the same candidate set (Eq. 5 defines the sets per sensor);
    // a sample is then dropped if any sensor rejected it.
    let mut rejected: Vec<(usize, DropReason)> = Vec::new();
    for (sensor, fs, mixture) in mixtures {
        let reason = match sensor {
            Sensor::Gnss => DropReason::GmmGnss,
            Sensor::Imu => DropReason::GmmImu,
        };
        let mut dropped = 0;
        for (row, &i) in rows(samples, &candidates, &fs).iter().zip(&candidates) {
            if mixture.density(row) < density_threshold {
                rejected.push((i, reason));
                dropped += 1;
            }
        }
        reports.push(SensorFilter {
            sensor,
            features: fs,
            fitted: candidates.len(),
            dropped,
            mixture,
        });
    }
    for (i, reason) in rejected {
        samples[i].drop_for(reason);
    }
    reports
}

/// Indices of the samples still kept (what the filter sees).
fn candidates(samples: &[Sample]) -> Vec<usize> {
    (0..samples.len()).filter(|&i| samples[i].kept()).collect()
}

/// The sensors with enabled features, GNSS first, each with its features in enabled order.
fn sensor_features(features: &[FeatureName]) -> Vec<(Sensor, Vec<FeatureName>)> {
    [Sensor::Gnss, Sensor::Imu]
        .into_iter()
        .map(|sensor| {
            let fs: Vec<FeatureName> = features
                .iter()
                .copied()
                .filter(|&f| sensor_of(f) == sensor)
                .collect();
            (sensor, fs)
        })
        .filter(|(_, fs)| !fs.is_empty())
        .collect()
}

/// One feature vector per candidate.
fn rows(samples: &[Sample], candidates: &[usize], fs: &[FeatureName]) -> Vec<Vec<f64>> {
    candidates
        .iter()
        .map(|&i| fs.iter().map(|&f| samples[i].value(f)).collect())
        .collect()
}

#[cfg(test)]
mod tests;
