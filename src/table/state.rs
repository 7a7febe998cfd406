//! What a table keeps so that drives can be added without re-reading the old ones
//! (`locomap table update`, issue 19 §2), written beside it as `table_state.json`:
//!
//! - the frozen cleaning: the GMM filter's fitted mixtures and the primary hold-out's segments
//!   (new drives are filtered by the same mixtures; they hold nothing out);
//! - per terrain class, over its training samples, the count, mean, sum of squared deviations
//!   and extremes of every raw feature ([`RawStats`]; Welford's update and Chan et al.'s merge,
//!   the numerically stable form of count, sum and sum of squares). The min–max scaling is the
//!   extremes over all classes, and a bin's mean and σ of the normalised feature follow from
//!   the raw ones exactly (L is affine in the raw value inside the training range), so the
//!   table is rebuilt without a sample. The median is not a sufficient statistic: tables
//!   aggregated by median are refused by the update;
//! - the "attempted but not traversable" classes;
//! - the turn-cost estimator's inputs: per land cover the straight windows' count and summed
//!   speed, and every turning window's raw features (its cost depends on the scaling, which new
//!   drives may widen).

use crate::clean::gmm::MixtureParts;
use crate::config::{FeatureName, Method};
use crate::features::Sensor;
use crate::sample::{DropReason, Sample};
use crate::table::turns::TurnWindow;
use crate::table::{Bin, Bins, CostFunction, CostTable, FeatureScale, Passability, Scaling};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Version of the `table_state.json` layout.
pub const STATE_VERSION: u32 = 1;
/// File name of the state in a table folder.
pub(crate) const STATE_FILE: &str = "table_state.json";

/// Count, mean, sum of squared deviations and extremes of one raw feature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RawStats {
    /// Values seen.
    pub n: u64,
    /// Their mean.
    #[serde(with = "nullable")]
    pub mean: f64,
    /// Σ (v − mean)².
    #[serde(with = "nullable")]
    pub m2: f64,
    /// Smallest value.
    #[serde(with = "nullable")]
    pub min: f64,
    /// Largest value.
    #[serde(with = "nullable")]
    pub max: f64,
}

impl Default for RawStats {
    fn default() -> Self {
        Self {
            n: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl RawStats {
    /// Adds one value (Welford). Extremes skip non-finite values, as [`Scaling::fit`] does.
    pub fn add(&mut self, v: f64) {
        self.n += 1;
        let d = v - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (v - self.mean);
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        }
    }

    /// Both sets together (Chan, Golub & LeVeque's pairwise update).
    pub fn merge(&self, o: &RawStats) -> RawStats {
        if o.n == 0 {
            return *self;
        }
        if self.n == 0 {
            return *o;
        }
        let n = self.n + o.n;
        let d = o.mean - self.mean;
        RawStats {
            n,
            mean: self.mean + d * o.n as f64 / n as f64,
            m2: self.m2 + o.m2 + d * d * (self.n as f64 * o.n as f64 / n as f64),
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Population standard deviation.
    pub fn sd(&self) -> f64 {
        (self.m2 / self.n as f64).max(0.0).sqrt()
    }
}

/// The training samples of one terrain class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassStats {
    /// Land-cover code.
    pub land_cover: u8,
    /// Slope class.
    pub slope_class: i32,
    /// One per table feature, in table order.
    pub features: Vec<RawStats>,
}

/// Straight windows of one land cover (the turn estimator's straight speed v̄).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StraightSpeeds {
    /// Land-cover code.
    pub land_cover: u8,
    /// Straight windows seen.
    pub windows: usize,
    /// Σ of their speeds [m/s].
    pub speed_sum_mps: f64,
}

/// One window the turn estimator may use, before it is costed (its cost needs the scaling).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurnRecord {
    /// Land-cover code under the window.
    pub land_cover: u8,
    /// Its slope class (`None` for a turn in place: no heading, no class).
    pub slope_class: Option<i32>,
    /// Raw feature values, in table order.
    #[serde(with = "nullable_vec")]
    pub raw: Vec<f64>,
    /// Speed over ground [m/s].
    pub speed_mps: f64,
    /// Net heading change [deg].
    pub turn_deg: f64,
}

impl TurnRecord {
    /// The record of sample `s` when the estimator sees it: a kept or held-out classified
    /// sample, or a turn in place (`in_place_land_cover` of a `stationary` sample); None
    /// otherwise or without a finite turn and speed.
    pub fn of(
        s: &Sample,
        in_place_land_cover: Option<u8>,
        features: &[FeatureName],
    ) -> Option<Self> {
        let (land_cover, slope_class) = match (s.dropped, s.terrain) {
            (None | Some(DropReason::HeldOut), Some(t)) => (t.land_cover, Some(t.slope_class)),
            (Some(DropReason::Stationary), _) => (in_place_land_cover?, None),
            _ => return None,
        };
        (s.turn_deg.is_finite() && s.speed_mps().is_finite()).then(|| TurnRecord {
            land_cover,
            slope_class,
            raw: features.iter().map(|&f| s.value(f)).collect(),
            speed_mps: s.speed_mps(),
            turn_deg: s.turn_deg,
        })
    }

    /// The window as the estimator sees it under `table`'s scaling, cost function and class
    /// costs (a class cost only where the class is passable).
    pub fn window(
        &self,
        scaling: &Scaling,
        model: &CostFunction,
        table: &CostTable,
        duration_s: f64,
    ) -> TurnWindow {
        let l: Vec<f64> = scaling
            .features
            .iter()
            .zip(&self.raw)
            .map(|(fs, &v)| fs.normalise(v))
            .collect();
        TurnWindow {
            land_cover: self.land_cover,
            class_cost: self.slope_class.and_then(|c| {
                (table.passability(self.land_cover, c) == Passability::Passable)
                    .then(|| table.cost(self.land_cover, c))
            }),
            cost: model.cost(&l),
            speed_mps: self.speed_mps,
            duration_s,
            turn_deg: self.turn_deg,
            in_place: self.slope_class.is_none(),
        }
    }

    /// Whether the window drove straight or turned (the only ones the estimator uses).
    fn kind(&self, duration_s: f64) -> (bool, bool) {
        let w = TurnWindow {
            land_cover: self.land_cover,
            class_cost: None,
            cost: f64::NAN,
            speed_mps: self.speed_mps,
            duration_s,
            turn_deg: self.turn_deg,
            in_place: self.slope_class.is_none(),
        };
        (w.is_straight(), w.is_turning())
    }
}

/// The GMM filter of one sensor, as fitted at the first build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrozenFilter {
    /// The sensor.
    pub sensor: Sensor,
    /// Its features, in the fitted order.
    pub features: Vec<FeatureName>,
    /// The fitted mixture.
    pub mixture: MixtureParts,
}

/// One segment of the primary hold-out, by recording name and time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldOutSegment {
    /// The recording's name in the run config.
    pub recording: String,
    /// Index into the platform's validation descriptions.
    pub description: usize,
    /// Time of its first sample [s].
    pub t_first: f64,
    /// Time of its last sample [s].
    pub t_last: f64,
    /// Samples in it (consecutive grid times).
    pub samples: usize,
    /// Length along the samples [m].
    pub length_m: f64,
}

/// The cleaning a table was built with, applied unchanged to later drives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrozenCleaning {
    /// One fitted mixture per sensor (empty when the GMM filter is off).
    pub gmm: Vec<FrozenFilter>,
    /// The primary hold-out's segments.
    pub holdout: Vec<HeldOutSegment>,
    /// Descriptions no stretch of the drives satisfied.
    pub unmatched: Vec<usize>,
}

/// Everything a table keeps for `locomap table update`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableState {
    /// Layout version ([`STATE_VERSION`]).
    pub version: u32,
    /// Platform name.
    pub platform: String,
    /// The method the table was built by.
    pub method: Method,
    /// SHA-256 of the platform config file the table was built with.
    pub platform_config_sha256: String,
    /// SHA-256 of the site config file.
    pub site_config_sha256: String,
    /// The recordings in the table, in the order they were added.
    pub recordings: Vec<String>,
    /// CRS of the sample positions.
    pub epsg: u32,
    /// Duration of one feature window [s].
    pub window_s: f64,
    /// The table's features, in order.
    pub features: Vec<FeatureName>,
    /// The cleaning, frozen.
    pub cleaning: FrozenCleaning,
    /// Training samples per terrain class, in class order.
    pub classes: Vec<ClassStats>,
    /// Classes marked "attempted but not traversable".
    pub attempted: Vec<(u8, i32)>,
    /// Straight windows per land cover.
    pub straight: Vec<StraightSpeeds>,
    /// Every turning window, in sample order.
    pub turning: Vec<TurnRecord>,
}

impl TableState {
    /// Adds samples (cleaned and classified, held-out ones marked): the kept ones to their
    /// class, the estimator's windows to the turn records. `in_place` gives the land cover of
    /// each `stationary` sample that turned in place (by index into `samples`).
    pub(crate) fn add_samples(&mut self, samples: &[Sample], in_place: &BTreeMap<usize, u8>) {
        let dims = self.features.len();
        let mut classes: BTreeMap<(u8, i32), Vec<RawStats>> = self
            .classes
            .drain(..)
            .map(|c| ((c.land_cover, c.slope_class), c.features))
            .collect();
        let mut straight: BTreeMap<u8, StraightSpeeds> =
            self.straight.drain(..).map(|s| (s.land_cover, s)).collect();
        for (i, s) in samples.iter().enumerate() {
            if let (true, Some(t)) = (s.kept(), s.terrain) {
                let stats = classes
                    .entry((t.land_cover, t.slope_class))
                    .or_insert_with(|| vec![RawStats::default(); dims]);
                for (st, &f) in stats.iter_mut().zip(&self.features) {
                    st.add(s.value(f));
                }
            }
            let Some(r) = TurnRecord::of(s, in_place.get(&i).copied(), &self.features) else {
                continue;
            };
            let (is_straight, is_turning) = r.kind(self.window_s);
            if is_straight {
                let e = straight.entry(r.land_cover).or_insert(StraightSpeeds {
                    land_cover: r.land_cover,
                    windows: 0,
                    speed_sum_mps: 0.0,
                });
                e.windows += 1;
                e.speed_sum_mps += r.speed_mps;
            }
            if is_turning {
                self.turning.push(r);
            }
        }
        self.classes = classes
            .into_iter()
            .map(|((land_cover, slope_class), features)| ClassStats {
                land_cover,
                slope_class,
                features,
            })
            .collect();
        self.straight = straight.into_values().collect();
    }

    /// The min–max scaling over every training sample (the classes' extremes), with
    /// [`Scaling::fit`]'s error when a feature has no spread.
    pub fn scaling(&self) -> crate::Result<Scaling> {
        let mut out = Vec::with_capacity(self.features.len());
        for (j, &f) in self.features.iter().enumerate() {
            let (lo, hi) = self
                .classes
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(c.features[j].min), hi.max(c.features[j].max))
                });
            out.push(FeatureScale::of_extremes(f, lo, hi)?);
        }
        Ok(Scaling { features: out })
    }

    /// The bins (mean aggregation) under `scaling`, marginals merged from the classes.
    pub fn bins(&self, scaling: &Scaling) -> Bins {
        let bin = |stats: &[RawStats]| -> Bin {
            let n = stats.first().map_or(0, |s| s.n as usize);
            Bin {
                n,
                l: stats
                    .iter()
                    .zip(&scaling.features)
                    .map(|(s, fs)| fs.normalise(s.mean))
                    .collect(),
                sd: stats
                    .iter()
                    .zip(&scaling.features)
                    .map(|(s, fs)| s.sd() / (fs.max - fs.min))
                    .collect(),
                raw: stats.iter().map(|s| s.mean).collect(),
            }
        };
        let merge = |acc: &mut Vec<RawStats>, add: &[RawStats]| {
            if acc.is_empty() {
                *acc = add.to_vec();
            } else {
                for (a, b) in acc.iter_mut().zip(add) {
                    *a = a.merge(b);
                }
            }
        };
        let mut by_lc: BTreeMap<u8, Vec<RawStats>> = BTreeMap::new();
        let mut by_sc: BTreeMap<i32, Vec<RawStats>> = BTreeMap::new();
        let mut all = Vec::new();
        for c in &self.classes {
            merge(by_lc.entry(c.land_cover).or_default(), &c.features);
            merge(by_sc.entry(c.slope_class).or_default(), &c.features);
            merge(&mut all, &c.features);
        }
        let nan_bin = || Bin {
            n: 0,
            l: vec![f64::NAN; self.features.len()],
            sd: vec![f64::NAN; self.features.len()],
            raw: vec![f64::NAN; self.features.len()],
        };
        Bins {
            cells: self
                .classes
                .iter()
                .map(|c| ((c.land_cover, c.slope_class), bin(&c.features)))
                .collect(),
            by_land_cover: by_lc.iter().map(|(k, s)| (*k, bin(s))).collect(),
            by_slope_class: by_sc.iter().map(|(k, s)| (*k, bin(s))).collect(),
            overall: if all.is_empty() { nan_bin() } else { bin(&all) },
        }
    }

    /// Checks a state read from a file: one statistic per feature in every class, one raw
    /// value per feature in every turning window, finite window length. The error names the
    /// field.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let d = self.features.len();
        if !(self.window_s.is_finite() && self.window_s > 0.0) {
            return Err((
                "window_s".into(),
                format!("{} is not a window length", self.window_s),
            ));
        }
        for (k, c) in self.classes.iter().enumerate() {
            if c.features.len() != d {
                return Err((
                    format!("classes[{k}].features"),
                    format!("{} statistics for {d} features", c.features.len()),
                ));
            }
            if c.features.windows(2).any(|w| w[0].n != w[1].n) {
                return Err((
                    format!("classes[{k}].features"),
                    "the features' counts n differ".into(),
                ));
            }
        }
        for (k, t) in self.turning.iter().enumerate() {
            if t.raw.len() != d {
                return Err((
                    format!("turning[{k}].raw"),
                    format!("{} values for {d} features", t.raw.len()),
                ));
            }
        }
        Ok(())
    }

    /// The straight speeds by land cover (the estimator's v̄ inputs).
    pub(crate) fn straight_speeds(&self) -> BTreeMap<u8, (usize, f64)> {
        self.straight
            .iter()
            .map(|s| (s.land_cover, (s.windows, s.speed_sum_mps)))
            .collect()
    }
}

/// `f64` fields that may be NaN: JSON has no NaN, so it is written as `null` and read back.
mod nullable {
    use serde::{Deserialize, Deserializer, Serializer};
    pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_f64(*v)
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// `Vec<f64>` fields whose entries may be NaN (see [`nullable`]).
mod nullable_vec {
    use serde::{Deserialize, Deserializer, Serializer};
    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| (!x.is_nan()).then_some(*x)))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?
            .into_iter()
            .map(|x| x.unwrap_or(f64::NAN))
            .collect())
    }
}
