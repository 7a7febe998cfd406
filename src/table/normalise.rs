//! Feature scaling (METHOD.md §5): min–max per platform over its training samples, inverted
//! where lower raw values are worse (velocity, SAL), so every L ∈ [0, 1] and higher is worse.
//! The scaling is saved with the table; validation and later updates reuse it.

use crate::config::FeatureName;
use crate::error::{Error, Result};
use crate::sample::Sample;
use serde::{Deserialize, Serialize};

/// Min–max scaling of one feature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FeatureScale {
    /// The feature.
    pub feature: FeatureName,
    /// Smallest and largest raw value over the training samples.
    pub min: f64,
    /// Largest raw value over the training samples.
    pub max: f64,
    /// L = (max − v)/(max − min) instead of (v − min)/(max − min).
    pub inverted: bool,
}

impl FeatureScale {
    /// Normalised value in [0, 1] (values outside the training range are clamped).
    pub fn normalise(&self, raw: f64) -> f64 {
        let span = self.max - self.min;
        let l = if self.inverted {
            (self.max - raw) / span
        } else {
            (raw - self.min) / span
        };
        l.clamp(0.0, 1.0)
    }
}

impl FeatureScale {
    /// The scaling of `f` between the training samples' extremes `lo` and `hi`; an error when
    /// they do not spread.
    pub(crate) fn of_extremes(f: FeatureName, lo: f64, hi: f64) -> Result<Self> {
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::NoResult(format!(
                "feature `{}`: no spread over the training samples (min {lo}, max {hi}); \
                 a cost cannot be scaled from it — check the recordings or disable the feature",
                f.as_str()
            )));
        }
        Ok(FeatureScale {
            feature: f,
            min: lo,
            max: hi,
            inverted: lower_is_worse(f),
        })
    }
}

/// Whether lower raw values of a feature are worse (then it is inverted).
pub(crate) fn lower_is_worse(f: FeatureName) -> bool {
    matches!(f, FeatureName::Velocity | FeatureName::Smoothness)
}

/// The scaling of every feature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    /// One scale per feature, in table order.
    pub features: Vec<FeatureScale>,
}

impl Scaling {
    /// Fits min–max scaling over the kept, classified samples.
    pub fn fit(samples: &[Sample], features: &[FeatureName]) -> Result<Self> {
        let mut out = Vec::with_capacity(features.len());
        for &f in features {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for s in samples.iter().filter(|s| s.kept() && s.terrain.is_some()) {
                let v = s.value(f);
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            out.push(FeatureScale::of_extremes(f, lo, hi)?);
        }
        Ok(Self { features: out })
    }

    /// Normalised values of a sample's features, in `self.features` order.
    pub(crate) fn normalise_sample(&self, s: &Sample) -> Vec<f64> {
        self.features
            .iter()
            .map(|fs| fs.normalise(s.value(fs.feature)))
            .collect()
    }

    /// Normalised value of one raw value of `f` (NaN if the feature is not scaled).
    pub fn normalise(&self, f: FeatureName, raw: f64) -> f64 {
        self.features
            .iter()
            .find(|fs| fs.feature == f)
            .map(|fs| fs.normalise(raw))
            .unwrap_or(f64::NAN)
    }
}
