//! Learned cost models (issue 19, METHOD.md §7 "beyond"): regressors from a sample's terrain
//! descriptor (land cover, directional slope in degrees) to its own cost, each with a predictive
//! standard deviation, behind one trait ([`CostModel`]) so the ordinal filling of the table
//! (`linear`) and the hexapod papers' learners can be compared on the same samples.
//!
//! - [`linear`]: the table's own filling (bins by class, linear along the slope axis), the
//!   baseline;
//! - [`gp`]: an exact Gaussian process (RBF × amplitude + noise, nalgebra Cholesky);
//! - [`bcm`]: the robust Bayesian committee machine of GP experts (the RBCM paper, Eq. 7–9);
//! - [`igmn`]: the incremental Gaussian mixture network (the benchmark paper's best);
//! - [`gng`]: growing neural gas (the GNG paper);
//! - [`lwpr`]: locally weighted projection regression (the benchmark paper's LWPR⁺, a port of
//!   the reference library).
//!
//! [`fill`] fills a table's unmeasured classes with one of them (`[table] fill_model`);
//! [`benchmark`] scores them all on a platform's samples (`locomap models`).
//!
//! The target of every model is a sample's own cost: the cost function (Eq. 6) on its
//! normalised features, as validation's "actual" cost ([`observations`]).

pub mod bcm;
pub mod benchmark;
pub mod fill;
pub mod gng;
pub mod gp;
pub mod igmn;
pub mod linear;
pub mod lwpr;

pub use crate::config::ModelKind;
use crate::error::{Error, Result};
use crate::sample::Sample;
use crate::table::{CostFunction, Scaling};

/// Where a cost is asked for: a land cover (its index in the table's land covers) and a
/// directional slope [deg], positive uphill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Descriptor {
    /// Index of the land cover in the table's (legend's) land covers.
    pub land_cover: usize,
    /// Directional slope [deg].
    pub slope_deg: f64,
}

/// One training pair: a sample's descriptor and its own cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Where the sample was.
    pub x: Descriptor,
    /// Its cost (Eq. 6 on its normalised features), in [0, 1].
    pub cost: f64,
    /// Driving time before it [s]: the recordings in the run config's order, each from its
    /// first sample (for adding the drives in time order).
    pub elapsed_s: f64,
}

/// A model's answer: the predictive mean of the cost and the standard deviation of the latent
/// cost (without observation noise; NaN where the model gives none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Predictive mean.
    pub mean: f64,
    /// Predictive standard deviation of the latent cost.
    pub sd: f64,
}

/// A cost model over descriptors.
pub trait CostModel: Send + Sync {
    /// Which model it is.
    fn kind(&self) -> ModelKind;
    /// Fits the model to `obs` (replacing what it had learned).
    fn fit(&mut self, obs: &[Observation]) -> Result<()>;
    /// Adds `obs` to what the model has learned: incrementally where the algorithm is, by a
    /// refit over everything seen otherwise.
    fn update(&mut self, obs: &[Observation]) -> Result<()>;
    /// The prediction at `x`.
    fn predict(&self, x: &Descriptor) -> Prediction;
    /// The predictive mean alone (cheaper for a GP: no triangular solve).
    fn predict_mean(&self, x: &Descriptor) -> f64 {
        self.predict(x).mean
    }
    /// Bytes the fitted model holds (its matrices and stored samples, approximately).
    fn memory_bytes(&self) -> usize;
}

/// Builds a model of a kind (the kind is configuration, [`crate::config::ModelKind`]; the models
/// layer builds from it, so `config` does not depend on the models).
impl ModelKind {
    /// A new, unfitted model for a table of `land_covers` land covers and these slope-class
    /// edges and ε (the baseline's binning).
    pub fn build(
        self,
        land_covers: usize,
        slope_edges_deg: &[f64],
        min_samples: usize,
    ) -> Box<dyn CostModel> {
        match self {
            ModelKind::Linear => Box::new(linear::Linear::new(
                land_covers,
                slope_edges_deg,
                min_samples,
            )),
            ModelKind::Gp => Box::new(gp::GpModel::new()),
            ModelKind::Bcm => Box::new(bcm::BcmModel::new()),
            ModelKind::Igmn => Box::new(igmn::Igmn::new(land_covers)),
            ModelKind::Gng => Box::new(gng::Gng::new(land_covers)),
            ModelKind::Lwpr => Box::new(lwpr::Lwpr::new(land_covers)),
        }
    }
}

/// The training observations of a platform: every kept, classified sample, its land cover as an
/// index into `land_covers` (codes), its directional slope, and its cost from `cost_fn` on its
/// features normalised by `scaling`.
pub fn observations(
    samples: &[Sample],
    land_covers: &[u8],
    scaling: &Scaling,
    cost_fn: &CostFunction,
) -> Vec<Observation> {
    // Each recording's first time and the driving time of the recordings before it.
    let mut spans: Vec<(f64, f64)> = Vec::new();
    for s in samples {
        if spans.len() <= s.recording {
            spans.resize(s.recording + 1, (f64::INFINITY, f64::NEG_INFINITY));
        }
        let sp = &mut spans[s.recording];
        *sp = (sp.0.min(s.t), sp.1.max(s.t));
    }
    let mut offset = Vec::with_capacity(spans.len());
    let mut total = 0.0;
    for &(a, b) in &spans {
        offset.push(total);
        if a.is_finite() {
            total += b - a;
        }
    }
    samples
        .iter()
        .filter(|s| s.kept())
        .filter_map(|s| {
            let t = s.terrain?;
            let lc = land_covers.iter().position(|&c| c == t.land_cover)?;
            Some(Observation {
                x: Descriptor {
                    land_cover: lc,
                    slope_deg: t.slope_deg,
                },
                cost: cost_fn.cost(&scaling.normalise_sample(s)),
                elapsed_s: offset[s.recording] + s.t - spans[s.recording].0,
            })
        })
        .collect()
}

/// The slope [deg] a slope class stands for when a model predicts the class as a whole: the
/// middle of its edges.
pub fn class_slope_deg(slope_edges_deg: &[f64], slope_class: i32) -> f64 {
    let k = (slope_class + crate::terrain::zero_class_index(slope_edges_deg) as i32) as usize;
    0.5 * (slope_edges_deg[k] + slope_edges_deg[k + 1])
}

/// The error of a model that was given no observations.
pub(crate) fn no_data(kind: ModelKind) -> Error {
    Error::Invalid(format!(
        "the {kind} cost model has no samples to learn from"
    ))
}

#[cfg(test)]
mod tests;
