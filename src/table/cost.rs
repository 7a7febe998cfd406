//! The cost function (Eq. 6–7): `F = Σ w_l L_l`; `C = 1` if any `L_l ≥ ρ_l`, else `min(F, 1)`.

use super::Provenance;
use crate::config::{CostConfig, FeatureName};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Weights and safety limits of one cost profile, over the table's features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostFunction {
    /// The weight profile's name.
    pub profile: String,
    /// The features, in table order.
    pub features: Vec<FeatureName>,
    /// Their weights w_l.
    pub weights: Vec<f64>,
    /// ρ per feature (`None` where none is set).
    pub limits: Vec<Option<f64>>,
}

impl CostFunction {
    /// The selected profile of a platform config, over `features`.
    pub(crate) fn from_config(cfg: &CostConfig, features: &[FeatureName]) -> Result<Self> {
        let Some(profile) = cfg.profiles.get(&cfg.profile) else {
            return Err(Error::Invalid(format!(
                "cost profile `{}` is not defined (have: {})",
                cfg.profile,
                cfg.profiles.keys().cloned().collect::<Vec<_>>().join(", ")
            )));
        };
        Ok(Self {
            profile: cfg.profile.clone(),
            features: features.to_vec(),
            weights: features
                .iter()
                .map(|f| profile.get(f).copied().unwrap_or(0.0))
                .collect(),
            // A safety limit applies only to a feature that carries weight: a feature the cost
            // does not use cannot make a class impassable.
            limits: features
                .iter()
                .map(|f| {
                    let weighted = profile.get(f).is_some_and(|&w| w > 0.0);
                    cfg.limits.get(f).copied().filter(|_| weighted)
                })
                .collect(),
        })
    }

    /// Cost of normalised feature values `l` (in `self.features` order).
    pub fn cost(&self, l: &[f64]) -> f64 {
        self.evaluate(l).0
    }

    /// Cost of `l` and which case of Eq. 6 gave it: [`Provenance::OverLimit`] (a feature at or
    /// above its ρ: cost 1, impassable), [`Provenance::Saturated`] (F ≥ 1 capped to 1,
    /// traversable) or [`Provenance::Measured`] (F < 1).
    pub(crate) fn evaluate(&self, l: &[f64]) -> (f64, Provenance) {
        if l.iter()
            .zip(&self.limits)
            .any(|(v, rho)| rho.is_some_and(|r| *v >= r))
        {
            return (1.0, Provenance::OverLimit);
        }
        let f: f64 = l.iter().zip(&self.weights).map(|(v, w)| v * w).sum();
        if f >= 1.0 {
            (1.0, Provenance::Saturated)
        } else {
            (f.max(0.0), Provenance::Measured)
        }
    }
}
