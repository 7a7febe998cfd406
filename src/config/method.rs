//! Which method a platform's table is built by: `paper`, exactly the configuration of Eder et al.
//! (2023), or `locomap`, the default with the deviations documented in `docs/method.md`. A
//! platform config selects it with `method = "paper"`; a run config's `method` or `--paper`
//! overrides every platform of a run.

use super::{FeatureName, PlatformConfig, SmoothnessMethod, paper};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The method a table is built by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The config as written, with locomap's defaults where it is silent.
    #[default]
    Locomap,
    /// The paper's configuration, whatever else the config says: velocity and SAL, w = (1, 0.5),
    /// ρ = 0.95, G = 1, λ = 0.01, ε = 6, T = 1 s (a = b = T/2), the paper's slope classes,
    /// mean aggregation, and no cleaning beyond interventions and the GMM filter.
    Paper,
}

impl Method {
    /// The name used in configs, the report and `summary.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Locomap => "locomap",
            Method::Paper => "paper",
        }
    }
}

/// Name of the weight profile `method = "paper"` selects.
pub const PAPER_PROFILE: &str = "paper";

impl PlatformConfig {
    /// This config under `method`: unchanged for `locomap`; for `paper` every setting the paper
    /// fixes is set to the paper's value (what it leaves open, such as the validation segments,
    /// the map's headings or the GMM seed, stays as configured).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        if method == Method::Locomap {
            return self;
        }
        self.features.enabled = vec![FeatureName::Velocity, FeatureName::Smoothness];
        self.features.smoothness_method = SmoothnessMethod::Sal;
        self.features.velocity_estimator = super::VelocityEstimator::PathLength;
        self.features.sal_band_hz = paper::SAL_BAND_HZ;
        self.window.period_s = paper::PERIOD_S;
        self.window.before = None;
        self.window.after = None;
        // No `stationary` rule: only a window without any displacement (no heading, so no
        // directional slope) is dropped.
        self.window.min_speed_mps = 0.0;
        self.gmm.components = paper::GMM_COMPONENTS;
        self.gmm.density_threshold = paper::GMM_DENSITY_THRESHOLD;
        self.gmm.enabled = true;
        self.table.min_samples = paper::MIN_SAMPLES;
        self.table.aggregate = super::Aggregate::Mean;
        self.table.slope_edges_deg = paper::slope_edges_deg();
        self.table.extrapolate = true;
        self.table.fill_model = crate::models::ModelKind::Linear;
        self.cost.profiles.insert(
            PAPER_PROFILE.into(),
            BTreeMap::from([
                (FeatureName::Velocity, paper::W_VELOCITY),
                (FeatureName::Smoothness, paper::W_SMOOTHNESS),
            ]),
        );
        self.cost.profile = PAPER_PROFILE.into();
        self.cost.limits = BTreeMap::from([
            (FeatureName::Velocity, paper::SAFETY_LIMIT),
            (FeatureName::Smoothness, paper::SAFETY_LIMIT),
        ]);
        self
    }

    /// Whether the cleaning rules beyond the paper run (implausible speed, standing still,
    /// windows across two land covers): never under `method = "paper"`, as configured otherwise.
    pub fn extra_cleaning(&self) -> bool {
        self.method == Method::Locomap
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_method_overrides_what_the_paper_fixes() {
        let mut p = PlatformConfig::generic();
        p.features.enabled.push(FeatureName::Stability);
        p.cost.limits.insert(FeatureName::Stability, 0.5);
        p.table.min_samples = 20;
        p.window.period_s = 2.0;
        p.validation.max_segments = 3;
        let q = p.clone().with_method(Method::Paper);
        assert_eq!(
            q.features.enabled,
            [FeatureName::Velocity, FeatureName::Smoothness]
        );
        assert_eq!(q.table.min_samples, 6);
        assert_eq!((q.window.period_s, q.window.before_s()), (1.0, 0.5));
        let w = q.cost.weights();
        assert_eq!(
            (w[&FeatureName::Velocity], w[&FeatureName::Smoothness]),
            (1.0, 0.5)
        );
        assert!(!q.cost.limits.contains_key(&FeatureName::Stability));
        assert!(!q.extra_cleaning());
        // What the paper leaves open stays.
        assert_eq!(q.validation.max_segments, 3);
        // `locomap` leaves the config as written.
        let r = p.clone().with_method(Method::Locomap);
        assert_eq!(r.table.min_samples, 20);
        assert!(r.extra_cleaning());
    }
}
