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

impl std::str::FromStr for Method {
    type Err = String;

    /// The method of a name ([`Method::as_str`]).
    fn from_str(s: &str) -> Result<Self, String> {
        [Method::Locomap, Method::Paper]
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| format!("`{s}`: expected `locomap` or `paper`"))
    }
}

/// The weights of the features that weigh (a weight of 0 is a feature left out).
fn nonzero(w: BTreeMap<FeatureName, f64>) -> BTreeMap<FeatureName, f64> {
    w.into_iter().filter(|(_, v)| *v != 0.0).collect()
}

/// A setting the paper fixes, where a platform's config holds another value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperDifference {
    /// The config key, e.g. `features.sal_band_hz`.
    pub key: String,
    /// The config's value (JSON).
    pub value: String,
    /// The paper's value (JSON).
    pub paper: String,
}

impl std::fmt::Display for PaperDifference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {} (the paper: {})",
            self.key, self.value, self.paper
        )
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
        // §4.3: "Depending on the motion of the robot (up or down), the positive or negative
        // slope is used": the terrain's slope with the sign of the motion.
        self.table.slope_mode = super::SlopeMode::TerrainSigned;
        // §4.3: "up to nine path segments … with a length of up to 40 meters".
        self.validation.max_segments = paper::MAX_SEGMENTS;
        self.validation.max_length_m = paper::MAX_SEGMENT_LENGTH_M;
        // §4.4: the segments are described by Table 7's nine rows.
        self.validation.segments = super::table7_segments();
        self.table.extrapolate = true;
        self.table.fill_model = crate::config::ModelKind::Linear;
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

    /// The settings the paper fixes (those [`PlatformConfig::with_method`] sets) where this
    /// config holds another value, in the paper's order of the method: features, window,
    /// cleaning, table, cost. Under `method = "locomap"` they are the table's deviations from
    /// the paper; for a config run under `method = "paper"`, the keys the paper's values
    /// override. Values are written as JSON.
    pub fn paper_differences(&self) -> Vec<PaperDifference> {
        use serde_json::json;
        let p = self.clone().with_method(Method::Paper);
        type Value = fn(&PlatformConfig) -> serde_json::Value;
        let keys: [(&str, Value); 22] = [
            ("features.enabled", |c| json!(c.features.enabled)),
            ("features.velocity_estimator", |c| {
                json!(c.features.velocity_estimator)
            }),
            ("features.smoothness_method", |c| {
                json!(c.features.smoothness_method)
            }),
            ("features.sal_band_hz", |c| json!(c.features.sal_band_hz)),
            ("window.period_s", |c| json!(c.window.period_s)),
            ("window.before_s", |c| json!(c.window.before_s())),
            ("window.after_s", |c| json!(c.window.after_s())),
            ("window.min_speed_mps", |c| json!(c.window.min_speed_mps)),
            ("gmm.enabled", |c| json!(c.gmm.enabled)),
            ("gmm.components", |c| json!(c.gmm.components)),
            ("gmm.density_threshold", |c| json!(c.gmm.density_threshold)),
            ("table.min_samples", |c| json!(c.table.min_samples)),
            ("table.aggregate", |c| json!(c.table.aggregate)),
            ("table.slope_edges_deg", |c| json!(c.table.slope_edges_deg)),
            ("table.slope_mode", |c| json!(c.table.slope_mode)),
            ("table.extrapolate", |c| json!(c.table.extrapolate)),
            ("table.fill_model", |c| json!(c.table.fill_model)),
            ("cost.weights", |c| json!(nonzero(c.cost.weights()))),
            ("cost.limits", |c| json!(c.cost.limits)),
            ("validation.max_segments", |c| {
                json!(c.validation.max_segments)
            }),
            ("validation.max_length_m", |c| {
                json!(c.validation.max_length_m)
            }),
            ("validation.segment", |c| {
                json!(descriptions(&c.validation.segments))
            }),
        ];
        let pairs = keys.map(|(key, value)| (key, value(self), value(&p)));
        pairs
            .into_iter()
            .filter(|(_, a, b)| a != b)
            .map(|(key, value, paper)| PaperDifference {
                key: key.to_string(),
                value: value.to_string(),
                paper: paper.to_string(),
            })
            .collect()
    }

    /// Whether the cleaning rules beyond the paper run (implausible speed, standing still,
    /// windows across two land covers): never under `method = "paper"`, as configured otherwise.
    pub(crate) fn extra_cleaning(&self) -> bool {
        self.method == Method::Locomap
    }
}

/// Segment descriptions as compared with the paper's: every field, one line each.
fn descriptions(segments: &[super::SegmentDescription]) -> Vec<String> {
    segments
        .iter()
        .map(|s| {
            format!(
                "{} = {:?} {:?} ≥{}",
                s.description, s.land_covers, s.slope, s.min_classes
            )
        })
        .collect()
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
        assert_eq!(q.table.slope_mode, super::super::SlopeMode::TerrainSigned);
        // §4.3: up to nine segments of up to 40 m.
        assert_eq!(
            (q.validation.max_segments, q.validation.max_length_m),
            (9, 40.0)
        );
        // §4.4: Table 7's nine rows, in its order (its labels, "Ways" and "Vegetations" named
        // with their land covers).
        let labels: Vec<&str> = q
            .validation
            .segments
            .iter()
            .map(|s| s.description.as_str())
            .collect();
        assert_eq!(labels.len(), 9);
        for (ours, table7) in labels.iter().zip([
            "NF, no slope",
            "DR, negative slope",
            "RO, positive slope",
            "LV, various slopes",
            "AM, RO, positive slope",
            "AM, RO, negative slope",
            "RO, SL, LV, various slopes",
            "Ways",
            "Vegetation",
        ]) {
            assert!(ours.starts_with(table7), "{ours} vs {table7}");
        }
        assert!(
            p.paper_differences()
                .iter()
                .any(|d| d.key == "validation.segment")
        );
        // `locomap` leaves the config as written.
        let r = p.clone().with_method(Method::Locomap);
        assert_eq!(r.table.min_samples, 20);
        assert!(r.extra_cleaning());
    }

    /// Every key of a platform config, dotted (maps such as `cost.profiles` as one key).
    fn keys(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        const LEAF_MAPS: [&str; 3] = ["cost.profiles", "cost.limits", "cost.turn_costs"];
        match v {
            serde_json::Value::Object(m) if !LEAF_MAPS.contains(&prefix) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    keys(v, &key, out);
                }
            }
            _ => out.push(prefix.to_string()),
        }
    }

    /// Every setting of a platform config is either fixed by the paper's method (and then
    /// reported by `paper_differences` when a config holds another value) or named here as
    /// one the paper leaves open, with why: a new option fails this test until it is one or
    /// the other, so it cannot slip past `--paper` unnoticed.
    #[test]
    fn every_setting_is_fixed_by_the_paper_or_named_as_left_open() {
        let mut all = Vec::new();
        keys(
            &serde_json::to_value(PlatformConfig::generic()).unwrap(),
            "",
            &mut all,
        );
        // Fixed by the paper: `with_method` sets them (§3.1, §4.2–4.3, Eq. 5–8).
        let fixed = [
            "features.enabled",
            "features.velocity_estimator",
            "features.smoothness_method",
            "features.sal_band_hz",
            "window.period_s",
            "window.before_s",
            "window.after_s",
            "window.min_speed_mps",
            "gmm.enabled",
            "gmm.components",
            "gmm.density_threshold",
            "table.min_samples",
            "table.aggregate",
            "table.slope_edges_deg",
            "table.slope_mode",
            "table.extrapolate",
            "table.fill_model",
            "cost.profile",
            "cost.profiles",
            "cost.limits",
            "validation.max_segments",
            "validation.max_length_m",
            "validation.segment",
        ];
        // Left open by the paper (or locomap's own, switched off or without effect under it).
        let open = [
            "method",                             // what selects the paper
            "platform.name",                      // the platform's own
            "platform.description",               // the platform's own
            "platform.locomotion",                // the platform's own
            "platform.mass_kg",                   // the platform's own
            "platform.length_m",                  // the platform's own
            "platform.width_m",                   // the platform's own
            "platform.height_m",                  // the platform's own
            "platform.max_speed_mps",             // only the extra cleaning, off under paper
            "platform.max_slope_deg",             // survey planning, beyond the paper
            "window.gap_periods",                 // gaps: the paper is silent
            "features.sparc_cutoff_hz",           // SPARC, not computed under paper (SAL)
            "features.sparc_amplitude_threshold", // SPARC, as above
            "features.padlevel",                  // zero padding: SPARC's reference value 4
            "gmm.zscore",                         // the paper is silent on scaling for the GMM
            "gmm.seed",                           // the fit's seed
            "table.normalisation",                // min-max, the only one (§3.2)
            "table.drop_implausible_speed",       // extra cleaning, off under paper
            "table.drop_mixed_land_cover",        // extra cleaning, off under paper
            "table.fallback_cost",                // never-driven classes: the paper is silent
            "map.headings",                       // the paper's maps have 8; left to the user
            "map.unknown",                        // what never-driven classes are on the map
            "validation.repeats",
            "validation.seed",
        ];
        let missing: Vec<&&str> = fixed
            .iter()
            .chain(&open)
            .filter(|k| !all.iter().any(|a| a == *k))
            .collect();
        assert!(missing.is_empty(), "named but no such setting: {missing:?}");
        let unknown: Vec<&String> = all
            .iter()
            .filter(|k| !fixed.contains(&k.as_str()) && !open.contains(&k.as_str()))
            .collect();
        assert!(
            unknown.is_empty(),
            "settings neither fixed by the paper's method nor named as left open: {unknown:?}"
        );
        // Each fixed setting that differs from the paper in a config is reported.
        let mut p = PlatformConfig::generic();
        p.features.sal_band_hz = [10.0, 20.0];
        p.table.slope_mode = super::super::SlopeMode::AlongHeading;
        let d = p.paper_differences();
        assert!(
            d.iter()
                .any(|d| d.key == "features.sal_band_hz" && d.value == "[10.0,20.0]"),
            "{d:?}"
        );
        assert!(d.iter().any(|d| d.key == "table.slope_mode"), "{d:?}");
        assert!(p.with_method(Method::Paper).paper_differences().is_empty());
    }
}
