//! The per-platform cost table (METHOD.md §5–7): normalise the samples' features, bin them by
//! terrain class, cost every measured bin, fill the rest along the slope axis, with provenance.

pub mod bins;
pub mod cost;
pub mod fill;
pub mod io;
pub mod normalise;
pub mod state;
pub mod truth;
pub mod turns;

pub use bins::{Bin, Bins, bin_samples};
pub use cost::CostFunction;
pub use fill::{FillRules, Passability, Provenance, fill_column};
pub use normalise::{FeatureScale, Scaling};

use crate::config::{Aggregate, FeatureName, LegendEntry};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// A land cover as the table knows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LandCover {
    /// Code in the land-cover raster.
    pub code: u8,
    /// Abbreviation used in tables.
    pub abbr: String,
    /// Full name.
    pub name: String,
    /// Never traversable.
    pub blocked: bool,
}

impl From<&LegendEntry> for LandCover {
    fn from(l: &LegendEntry) -> Self {
        Self {
            code: l.code,
            abbr: l.abbr.clone(),
            name: l.name.clone(),
            blocked: l.blocked,
        }
    }
}

/// One class of the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableCell {
    /// Land-cover code.
    pub land_cover: u8,
    /// Slope class (0 holds 0°).
    pub slope_class: i32,
    /// Cost in [0, 1].
    pub cost: f64,
    /// Where the cost came from.
    pub provenance: Provenance,
    /// Training samples in the class (also when too few to be measured).
    pub n: usize,
    /// Aggregated normalised features (NaN-free: absent when there were no samples).
    pub l: Option<Vec<f64>>,
    /// σ of each normalised feature (measured cells).
    pub sd: Option<Vec<f64>>,
    /// Standard deviation of the cost, when a learned model filled the table: of a measured
    /// class the standard error of its samples' mean cost, of a predicted one the model's
    /// predictive sd (absent with the ordinal filling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost_sd: Option<f64>,
}

/// A platform's cost table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostTable {
    /// Platform name.
    pub platform: String,
    /// Slope classes, lowest first, and their edges [deg].
    pub slope_classes: Vec<i32>,
    /// Slope-class edges [deg].
    pub slope_edges_deg: Vec<f64>,
    /// The table's land covers (columns).
    pub land_covers: Vec<LandCover>,
    /// The features the cost is built from.
    pub features: Vec<FeatureName>,
    /// Land-cover major, slope classes in order.
    pub cells: Vec<TableCell>,
    /// The feature scaling the table was built with (reused by validation and updates).
    pub scaling: Option<Scaling>,
    /// The cost function.
    pub model: Option<CostFunction>,
    /// ε.
    pub min_samples: usize,
    /// How bins were aggregated.
    pub aggregate: Aggregate,
    /// Whether filling extrapolated.
    pub extrapolate: bool,
    /// The fallback cost.
    pub fallback_cost: f64,
    /// SHA-256 of the platform config, the site legend and the recordings' names.
    pub config_hash: String,
    /// Which slope its classes mean (maps must read the DEM the same way).
    #[serde(default)]
    pub slope_mode: crate::config::SlopeMode,
    /// The method that built it (`locomap` or `paper`).
    #[serde(default)]
    pub method: crate::config::Method,
    /// Turn costs per land cover, in legend order, when the drives were estimated for them
    /// ([`turns`]; empty for a hand-made table).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub turn_costs: Vec<turns::TurnCost>,
}

impl CostTable {
    /// The cell of a class.
    pub fn cell(&self, land_cover: u8, slope_class: i32) -> Option<&TableCell> {
        let lc = self.land_covers.iter().position(|l| l.code == land_cover)?;
        let k = self.slope_classes.iter().position(|&c| c == slope_class)?;
        self.cells.get(lc * self.slope_classes.len() + k)
    }

    /// Whether a class can be driven; impassable for a land cover the table does not know.
    /// Under the paper's method cost 1 "represents … not traversable" (§3.4): every class at
    /// cost 1 (saturated, filled to 1, the fallback) is impassable; locomap's reading keeps a
    /// saturated class drivable at cost 1 and a never-driven one unknown (docs/method.md, "What
    /// cost 1 means").
    pub fn passability(&self, land_cover: u8, slope_class: i32) -> Passability {
        self.cell(land_cover, slope_class)
            .map_or(Passability::Impassable, |c| {
                if self.method == crate::config::Method::Paper && c.cost >= 1.0 {
                    Passability::Impassable
                } else {
                    c.provenance.passability()
                }
            })
    }

    /// Cost of a class; 1 for a land cover the table does not know.
    pub fn cost(&self, land_cover: u8, slope_class: i32) -> f64 {
        self.cell(land_cover, slope_class)
            .map(|c| c.cost)
            .unwrap_or(1.0)
    }

    /// Checks a table read from a file (a hand-edited `cost_table.json`): slope edges increasing
    /// with one class per interval, one cell per land cover and class in order, every cost a
    /// number in [0, 1]. The error names the cell.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let e = &self.slope_edges_deg;
        // All finite first, so `w[0] >= w[1]` catches every non-increasing pair.
        if e.len() < 2 || e.iter().any(|v| !v.is_finite()) || e.windows(2).any(|w| w[0] >= w[1]) {
            return Err((
                "slope_edges_deg".into(),
                format!("{e:?}: must be at least two finite, strictly increasing edges"),
            ));
        }
        if self.slope_classes != crate::terrain::slope_classes(e) {
            return Err((
                "slope_classes".into(),
                format!(
                    "{:?} do not match the edges (expected {:?})",
                    self.slope_classes,
                    crate::terrain::slope_classes(e)
                ),
            ));
        }
        let n = self.slope_classes.len();
        if self.cells.len() != self.land_covers.len() * n {
            return Err((
                "cells".into(),
                format!(
                    "{} cells for {} land covers × {n} slope classes",
                    self.cells.len(),
                    self.land_covers.len()
                ),
            ));
        }
        for (k, c) in self.cells.iter().enumerate() {
            let (lc, class) = (&self.land_covers[k / n], self.slope_classes[k % n]);
            let place = format!("cells[{k}] ({} {class:+})", lc.abbr);
            if c.land_cover != lc.code || c.slope_class != class {
                return Err((
                    place,
                    format!(
                        "is land cover {} class {}: cells must run land cover by land cover, classes in order",
                        c.land_cover, c.slope_class
                    ),
                ));
            }
            if !(0.0..=1.0).contains(&c.cost) {
                return Err((place, format!("cost {} is outside [0, 1]", c.cost)));
            }
        }
        Ok(())
    }

    /// Cells per provenance, in [`Provenance::all`] order.
    pub fn provenance_counts(&self) -> Vec<(Provenance, usize)> {
        Provenance::all()
            .map(|p| (p, self.cells.iter().filter(|c| c.provenance == p).count()))
            .collect()
    }
}

/// Everything a table is built from besides the bins.
pub(crate) struct TableInputs<'a> {
    /// Platform name.
    pub platform: &'a str,
    /// Land covers (columns).
    pub land_covers: &'a [LandCover],
    /// Slope-class edges [deg].
    pub slope_edges_deg: &'a [f64],
    /// ε.
    pub min_samples: usize,
    /// How bins are aggregated.
    pub aggregate: Aggregate,
    /// Filling rules.
    pub rules: FillRules,
    /// Classes marked "attempted but not traversable".
    pub attempted: &'a BTreeSet<(u8, i32)>,
    /// Hash of the configs and recordings the table came from.
    pub config_hash: String,
    /// Which slope the samples were classed by.
    pub slope_mode: crate::config::SlopeMode,
    /// The method the samples were processed by.
    pub method: crate::config::Method,
}

/// Costs the bins with at least ε samples and fills the rest.
pub(crate) fn build_table(
    bins: &Bins,
    scaling: &Scaling,
    model: &CostFunction,
    inputs: &TableInputs,
) -> CostTable {
    let classes = crate::terrain::slope_classes(inputs.slope_edges_deg);
    let mut cells = Vec::with_capacity(inputs.land_covers.len() * classes.len());
    for lc in inputs.land_covers {
        let bins_here: Vec<Option<&Bin>> = classes
            .iter()
            .map(|&c| bins.cells.get(&(lc.code, c)))
            .collect();
        let evaluated: Vec<Option<(f64, Provenance)>> = bins_here
            .iter()
            .map(|b| {
                b.filter(|b| b.n >= inputs.min_samples)
                    .map(|b| model.evaluate(&b.l))
            })
            .collect();
        let known: Vec<Option<f64>> = evaluated.iter().map(|e| e.map(|e| e.0)).collect();
        let attempted: Vec<bool> = classes
            .iter()
            .map(|&c| inputs.attempted.contains(&(lc.code, c)))
            .collect();
        let filled = with_measured_kinds(
            fill_column(&classes, &known, &attempted, lc.blocked, inputs.rules),
            &evaluated,
        );
        for (k, &c) in classes.iter().enumerate() {
            let b = bins_here[k];
            cells.push(TableCell {
                land_cover: lc.code,
                slope_class: c,
                cost: filled[k].0,
                provenance: filled[k].1,
                n: b.map(|b| b.n).unwrap_or(0),
                l: b.map(|b| b.l.clone()),
                sd: b.map(|b| b.sd.clone()),
                cost_sd: None,
            });
        }
    }
    CostTable {
        platform: inputs.platform.to_string(),
        slope_classes: classes,
        slope_edges_deg: inputs.slope_edges_deg.to_vec(),
        land_covers: inputs.land_covers.to_vec(),
        features: scaling.features.iter().map(|f| f.feature).collect(),
        cells,
        scaling: Some(scaling.clone()),
        model: Some(model.clone()),
        min_samples: inputs.min_samples,
        aggregate: inputs.aggregate,
        extrapolate: inputs.rules.extrapolate,
        fallback_cost: inputs.rules.fallback_cost,
        config_hash: inputs.config_hash.clone(),
        slope_mode: inputs.slope_mode,
        method: inputs.method,
        turn_costs: Vec::new(),
    }
}

/// The filled column with each measured class's own case of Eq. 6 (`evaluated`) as its
/// provenance: filling sees saturated and over-limit classes as known costs of 1, the map must
/// tell them apart.
fn with_measured_kinds(
    mut filled: Vec<(f64, Provenance)>,
    evaluated: &[Option<(f64, Provenance)>],
) -> Vec<(f64, Provenance)> {
    for (f, e) in filled.iter_mut().zip(evaluated) {
        if let (Some(e), Provenance::Measured) = (e, f.1) {
            *f = *e;
        }
    }
    filled
}

/// Fills a hand-edited table: `known` costs per (land cover, class) with their provenance
/// (measured, saturated or over-limit), everything else unknown. Known cells keep their cost;
/// the same rules fill the rest.
pub(crate) fn fill_partial(
    land_covers: &[LandCover],
    slope_edges_deg: &[f64],
    known: &std::collections::BTreeMap<(u8, i32), (f64, Provenance)>,
    attempted: &BTreeSet<(u8, i32)>,
    rules: FillRules,
) -> CostTable {
    let classes = crate::terrain::slope_classes(slope_edges_deg);
    let mut cells = Vec::new();
    for lc in land_covers {
        let evaluated: Vec<Option<(f64, Provenance)>> = classes
            .iter()
            .map(|&c| known.get(&(lc.code, c)).copied())
            .collect();
        let k: Vec<Option<f64>> = evaluated.iter().map(|e| e.map(|e| e.0)).collect();
        let a: Vec<bool> = classes
            .iter()
            .map(|&c| attempted.contains(&(lc.code, c)))
            .collect();
        let filled =
            with_measured_kinds(fill_column(&classes, &k, &a, lc.blocked, rules), &evaluated);
        for (i, &c) in classes.iter().enumerate() {
            cells.push(TableCell {
                land_cover: lc.code,
                slope_class: c,
                cost: filled[i].0,
                provenance: filled[i].1,
                n: 0,
                l: None,
                sd: None,
                cost_sd: None,
            });
        }
    }
    CostTable {
        platform: String::new(),
        slope_classes: classes,
        slope_edges_deg: slope_edges_deg.to_vec(),
        land_covers: land_covers.to_vec(),
        features: Vec::new(),
        cells,
        scaling: None,
        model: None,
        min_samples: 0,
        aggregate: Aggregate::Mean,
        extrapolate: rules.extrapolate,
        fallback_cost: rules.fallback_cost,
        config_hash: String::new(),
        slope_mode: crate::config::SlopeMode::AlongHeading,
        method: crate::config::Method::Locomap,
        turn_costs: Vec::new(),
    }
}

#[cfg(test)]
mod tests;
