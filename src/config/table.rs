//! The `[table]`, `[cost]` and `[map]` sections of a platform config: binning and filling, the
//! cost function (Eq. 6–7) and the layered map. Defaults from [`super::paper`].

use super::{Checks, FeatureName, paper};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How bins are aggregated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    /// Arithmetic mean of the bin (the paper).
    Mean,
    /// Median of the bin (robust to outliers).
    Median,
}

/// Which slope a sample (and a map cell, per heading) is classed by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlopeMode {
    /// The slope along the direction of travel, atan(∇z · ĥ): driving across a 20° slope is
    /// level (class 0). locomap's reading, the default.
    #[default]
    AlongHeading,
    /// The terrain's slope atan(|∇z|) with the sign of the motion (up or down the slope): the
    /// literal reading of the paper ("the positive or negative slope is used"); driving across a
    /// 20° slope is ±20°.
    TerrainSigned,
}

impl SlopeMode {
    /// The tangent a slope class is looked up by, from the gradient and the heading's unit
    /// vector (east, north).
    #[inline]
    pub fn tangent(self, (gx, gy): (f64, f64), (east, north): (f64, f64)) -> f64 {
        let along = gx * east + gy * north;
        match self {
            SlopeMode::AlongHeading => along,
            SlopeMode::TerrainSigned => {
                let t = gx.hypot(gy);
                if along < 0.0 { -t } else { t }
            }
        }
    }

    /// The slope [deg] a sample with this heading [deg clockwise from north] is classed by.
    pub fn slope_deg(self, gradient: (f64, f64), heading_deg: f64) -> f64 {
        let h = heading_deg.to_radians();
        self.tangent(gradient, (h.sin(), h.cos()))
            .atan()
            .to_degrees()
    }

    /// The name used in configs and files.
    pub fn as_str(self) -> &'static str {
        match self {
            SlopeMode::AlongHeading => "along_heading",
            SlopeMode::TerrainSigned => "terrain_signed",
        }
    }
}

impl std::str::FromStr for SlopeMode {
    type Err = String;

    /// The mode of a name ([`SlopeMode::as_str`]).
    fn from_str(s: &str) -> Result<Self, String> {
        [SlopeMode::AlongHeading, SlopeMode::TerrainSigned]
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| format!("`{s}`: expected `along_heading` or `terrain_signed`"))
    }
}

/// How features are scaled into [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// Min–max over the platform's training samples (the paper's "feature scaling").
    MinMax,
}

/// Cost table settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TableConfig {
    /// ε: a bin with fewer samples is "insufficient", default 6.
    pub min_samples: usize,
    /// How a bin's normalised features are aggregated.
    pub aggregate: Aggregate,
    /// How features are scaled into [0, 1].
    pub normalisation: Normalisation,
    /// Slope-class edges [deg], increasing; classes are numbered so that the class containing 0° is 0.
    pub slope_edges_deg: Vec<f64>,
    /// Extrapolate along the slope axis past the last known class, default true.
    pub extrapolate: bool,
    /// Cost of a class that stays unknown after filling, default 1.
    pub fallback_cost: f64,
    /// What fills the classes without ε samples: `"linear"` (the paper's ordinal filling, the
    /// default) or a learned cost model (`"gp"`, `"bcm"`; docs/method.md, "Learned cost
    /// models"), whose predictions carry provenance `predicted:<model>` and an sd.
    pub fill_model: ModelKind,
    /// Which slope classes a sample: along its heading (default) or the terrain's, signed.
    pub slope_mode: SlopeMode,
    /// Drop samples whose window starts or ends on another land cover than its centre
    /// (boundary windows mix two classes), default true (docs/method.md, "The cleaning rules").
    pub drop_mixed_land_cover: bool,
    /// Drop samples faster than 1.25 × `platform.max_speed_mps` (GNSS jumps), default false:
    /// on the demo it raised the held-out error (docs/method.md, "The cleaning rules").
    pub drop_implausible_speed: bool,
}

impl Default for TableConfig {
    fn default() -> Self {
        Self {
            min_samples: paper::MIN_SAMPLES,
            aggregate: Aggregate::Mean,
            normalisation: Normalisation::MinMax,
            slope_edges_deg: paper::slope_edges_deg(),
            extrapolate: true,
            fallback_cost: 1.0,
            fill_model: ModelKind::Linear,
            slope_mode: SlopeMode::AlongHeading,
            drop_mixed_land_cover: true,
            drop_implausible_speed: false,
        }
    }
}

/// Cost function settings (Eq. 6–7).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostConfig {
    /// Which entry of `profiles` is used.
    pub profile: String,
    /// Safety limit ρ per feature: a class with any L ≥ ρ costs 1. Default 0.95 each.
    pub limits: BTreeMap<FeatureName, f64>,
    /// Weight profiles: name → feature → weight.
    pub profiles: BTreeMap<String, BTreeMap<FeatureName, f64>>,
}

impl Default for CostConfig {
    fn default() -> Self {
        Self {
            profile: "balanced".into(),
            limits: FeatureName::ALL
                .iter()
                .map(|f| (*f, paper::SAFETY_LIMIT))
                .collect(),
            profiles: default_profiles(),
        }
    }
}

impl CostConfig {
    /// The weights of the selected profile (missing features weigh 0).
    pub fn weights(&self) -> BTreeMap<FeatureName, f64> {
        self.profiles
            .get(&self.profile)
            .cloned()
            .unwrap_or_default()
    }
}

/// Layered cost-map settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// Number of heading layers: 4, 8 or 16, default 8.
    pub headings: usize,
    /// What a never-driven (fallback) class is on the map: `"impassable"` (the default) or a
    /// cost in [0, 1] that the map writes for it.
    pub unknown: UnknownCost,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            headings: 8,
            unknown: UnknownCost::Impassable,
        }
    }
}

/// The cost of never-driven classes on a map: `"impassable"` or a number.
///
/// ```
/// use locomap::config::UnknownCost;
/// assert_eq!("impassable".parse(), Ok(UnknownCost::Impassable));
/// assert_eq!("0.8".parse(), Ok(UnknownCost::Cost(0.8)));
/// assert!("1.5".parse::<UnknownCost>().unwrap_err().contains("a cost in [0, 1]"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum UnknownCost {
    /// Never entered (the default).
    #[default]
    Impassable,
    /// Drivable at this cost.
    Cost(f64),
}

impl std::str::FromStr for UnknownCost {
    type Err = String;

    /// `impassable` or a cost in [0, 1] (as `--unknown` and the config write it).
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "impassable" {
            return Ok(Self::Impassable);
        }
        s.parse::<f64>()
            .ok()
            .filter(|c| (0.0..=1.0).contains(c))
            .map(Self::Cost)
            .ok_or_else(|| format!("`{s}`: expected `impassable` or a cost in [0, 1]"))
    }
}

impl std::fmt::Display for UnknownCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Impassable => f.write_str("impassable"),
            Self::Cost(c) => write!(f, "{c}"),
        }
    }
}

impl Serialize for UnknownCost {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::Impassable => s.serialize_str("impassable"),
            Self::Cost(c) => s.serialize_f64(*c),
        }
    }
}

impl<'de> Deserialize<'de> for UnknownCost {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Word(String),
            Number(f64),
        }
        let bad = || {
            serde::de::Error::custom(
                "`unknown` (never-driven classes): expected \"impassable\" or a cost in [0, 1]",
            )
        };
        match Raw::deserialize(d)? {
            Raw::Word(w) => w.parse::<Self>().map_err(|_| bad()),
            Raw::Number(c) if (0.0..=1.0).contains(&c) => Ok(Self::Cost(c)),
            Raw::Number(_) => Err(bad()),
        }
    }
}

impl TableConfig {
    pub(super) fn check(&self, c: &mut Checks) {
        let t = self;
        if t.min_samples == 0 {
            c.fail("table.min_samples = 0: must be at least 1".into());
        }
        let e = &t.slope_edges_deg;
        if e.len() < 3 {
            c.fail(format!(
                "table.slope_edges_deg has {} edges: at least 3 are needed (two classes)",
                e.len()
            ));
        } else if !e.windows(2).all(|p| p[0] < p[1]) || e.iter().any(|v| !v.is_finite()) {
            c.fail(format!(
                "table.slope_edges_deg = {e:?}: edges must be finite and strictly increasing"
            ));
        } else if !(e[0] < 0.0 && e[e.len() - 1] > 0.0) || e[0] < -90.0 || e[e.len() - 1] > 90.0 {
            c.fail(format!(
                "table.slope_edges_deg = {e:?}: must span 0° and lie within [−90, 90]"
            ));
        }
        c.range("table.fallback_cost", t.fallback_cost, 0.0, 1.0);
    }
}

impl CostConfig {
    pub(super) fn check(&self, c: &mut Checks, enabled: &[FeatureName]) {
        let k = self;
        if !k.profiles.contains_key(&k.profile) {
            c.fail(format!(
                "cost.profile = {:?}: no such profile; defined are {:?}",
                k.profile,
                k.profiles.keys().collect::<Vec<_>>()
            ));
        }
        for (name, weights) in &k.profiles {
            for (feat, wv) in weights {
                c.range(
                    &format!("cost.profiles.{name}.{}", feat.as_str()),
                    *wv,
                    0.0,
                    10.0,
                );
                if !enabled.contains(feat) && *wv > 0.0 && *name == k.profile {
                    c.fail(format!(
                        "cost.profiles.{name}.{} has weight {wv} but the feature is not in features.enabled",
                        feat.as_str()
                    ));
                }
            }
        }
        for (feat, lim) in &k.limits {
            c.range(&format!("cost.limits.{}", feat.as_str()), *lim, 0.0, 1.0);
        }
    }
}

impl MapConfig {
    pub(super) fn check(&self, c: &mut Checks) {
        if ![4, 8, 16].contains(&self.headings) {
            c.fail(format!(
                "map.headings = {}: must be 4, 8 or 16",
                self.headings
            ));
        }
    }
}

/// The weight profiles: `balanced` (the paper's w = (1, 0.5)), `fast` and `smooth`.
fn default_profiles() -> BTreeMap<String, BTreeMap<FeatureName, f64>> {
    use FeatureName::*;
    let mk = |v: f64, s: f64, st: f64| {
        [(Velocity, v), (Smoothness, s), (Stability, st)]
            .into_iter()
            .collect()
    };
    [
        (
            "balanced".to_string(),
            mk(paper::W_VELOCITY, paper::W_SMOOTHNESS, 0.0),
        ),
        ("fast".to_string(), mk(1.0, 0.1, 0.0)),
        ("smooth".to_string(), mk(0.3, 1.0, 0.2)),
    ]
    .into_iter()
    .collect()
}

/// The models, by the name used in configs and files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// Today's ordinal filling (the baseline).
    Linear,
    /// Exact Gaussian process (the robust BCM of GP experts above [`crate::models::gp::MAX_EXACT`] samples).
    Gp,
    /// Robust Bayesian committee machine of GP experts.
    Bcm,
    /// Incremental Gaussian mixture network.
    Igmn,
    /// Growing neural gas.
    Gng,
    /// Locally weighted projection regression.
    Lwpr,
}

impl ModelKind {
    /// Every model, in benchmark order.
    pub const ALL: [ModelKind; 6] = [
        ModelKind::Linear,
        ModelKind::Gp,
        ModelKind::Bcm,
        ModelKind::Igmn,
        ModelKind::Gng,
        ModelKind::Lwpr,
    ];

    /// The name used in configs and files.
    pub fn as_str(self) -> &'static str {
        match self {
            ModelKind::Linear => "linear",
            ModelKind::Gp => "gp",
            ModelKind::Bcm => "bcm",
            ModelKind::Igmn => "igmn",
            ModelKind::Gng => "gng",
            ModelKind::Lwpr => "lwpr",
        }
    }

    /// The provenance name of a class this model filled.
    pub(crate) fn provenance_str(self) -> &'static str {
        match self {
            ModelKind::Linear => "predicted:linear",
            ModelKind::Gp => "predicted:gp",
            ModelKind::Bcm => "predicted:bcm",
            ModelKind::Igmn => "predicted:igmn",
            ModelKind::Gng => "predicted:gng",
            ModelKind::Lwpr => "predicted:lwpr",
        }
    }
}

impl std::str::FromStr for ModelKind {
    type Err = String;

    /// The model of a name ([`ModelKind::as_str`]).
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|m| m.as_str()).collect();
                format!("`{s}`: expected one of {}", names.join(", "))
            })
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
