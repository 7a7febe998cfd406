//! The Gaussian mixture behind the outlier filter: one component fitted directly (sample mean
//! and covariance), more by linfa-clustering (seeded EM),
//! density evaluated here from the fitted weights, means and covariances with log-sum-exp
//! (linfa exposes no per-sample density). With `zscore`, features are standardised first and
//! the density (and λ) live in z units: for one Gaussian in 1-D, λ = 0.01 drops |z| > 2.715.

use crate::config::GmmConfig;
use crate::error::{Error, Result};
use linfa::prelude::*;
use linfa_clustering::GaussianMixtureModel;
use nalgebra::{DMatrix, DVector};
use ndarray::Array2;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256Plus;

/// One fitted mixture component in the (possibly z-scored) feature space.
#[derive(Debug, Clone)]
pub struct Component {
    /// Mixing weight (sums to 1 over the components).
    pub weight: f64,
    /// Mean (in the z-scored space when the filter z-scores).
    pub mean: DVector<f64>,
    /// Lower Cholesky factor of the covariance.
    chol_l: DMatrix<f64>,
    /// ln of the Gaussian's normalising constant: −½ (d ln 2π + ln |Σ|).
    log_norm: f64,
}

/// A fitted mixture with the standardisation it was fitted under.
#[derive(Debug, Clone)]
pub struct GaussianMixture {
    /// The fitted components.
    pub components: Vec<Component>,
    /// Per-feature (mean, sd) used for z-scoring; (0, 1) when z-scoring is off.
    pub scaling: Vec<(f64, f64)>,
}

impl Component {
    /// The covariance Σ = L Lᵀ.
    pub fn covariance(&self) -> DMatrix<f64> {
        &self.chol_l * self.chol_l.transpose()
    }
}

impl GaussianMixture {
    /// Mixture density of a raw feature vector (in z units when fitted z-scored).
    pub fn density(&self, raw: &[f64]) -> f64 {
        self.log_density(raw).exp()
    }

    /// ln of the mixture density, by log-sum-exp over the components.
    pub(crate) fn log_density(&self, raw: &[f64]) -> f64 {
        let d = raw.len();
        let z = DVector::from_iterator(
            d,
            raw.iter().zip(&self.scaling).map(|(v, (m, s))| (v - m) / s),
        );
        let logs: Vec<f64> = self
            .components
            .iter()
            .map(|c| {
                let diff = &z - &c.mean;
                let sol = c
                    .chol_l
                    .solve_lower_triangular(&diff)
                    .unwrap_or_else(|| DVector::from_element(d, f64::INFINITY));
                c.weight.ln() + c.log_norm - 0.5 * sol.norm_squared()
            })
            .collect();
        let max = logs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if !max.is_finite() {
            return f64::NEG_INFINITY;
        }
        max + logs.iter().map(|l| (l - max).exp()).sum::<f64>().ln()
    }
}

/// A mixture as plain numbers: what a table keeps so that later drives are filtered by the
/// same fit (`locomap table update`). The Cholesky factor is kept, not the covariance, so the
/// density of a read-back mixture is bit-for-bit the fitted one's.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MixtureParts {
    /// Per-feature (mean, sd) of the z-scoring ((0, 1) without).
    pub scaling: Vec<(f64, f64)>,
    /// The components.
    pub components: Vec<ComponentParts>,
}

/// One component as plain numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComponentParts {
    /// Mixing weight.
    pub weight: f64,
    /// Mean.
    pub mean: Vec<f64>,
    /// Lower Cholesky factor of the covariance, row by row (row i has i + 1 entries).
    pub cholesky_lower: Vec<Vec<f64>>,
    /// ln of the normalising constant.
    pub log_norm: f64,
}

impl GaussianMixture {
    /// The mixture as plain numbers.
    pub(crate) fn to_parts(&self) -> MixtureParts {
        MixtureParts {
            scaling: self.scaling.clone(),
            components: self
                .components
                .iter()
                .map(|c| ComponentParts {
                    weight: c.weight,
                    mean: c.mean.iter().copied().collect(),
                    cholesky_lower: (0..c.mean.len())
                        .map(|i| (0..=i).map(|j| c.chol_l[(i, j)]).collect())
                        .collect(),
                    log_norm: c.log_norm,
                })
                .collect(),
        }
    }

    /// A mixture from its parts; an error says which part does not fit the others.
    pub(crate) fn from_parts(p: &MixtureParts) -> std::result::Result<Self, String> {
        let d = p.scaling.len();
        let mut components = Vec::with_capacity(p.components.len());
        for (k, c) in p.components.iter().enumerate() {
            let rows_ok = c.cholesky_lower.len() == d
                && c.cholesky_lower
                    .iter()
                    .enumerate()
                    .all(|(i, r)| r.len() == i + 1);
            if c.mean.len() != d || !rows_ok {
                return Err(format!(
                    "component {k}: mean and Cholesky factor must have {d} features like the scaling"
                ));
            }
            components.push(Component {
                weight: c.weight,
                mean: DVector::from_column_slice(&c.mean),
                chol_l: DMatrix::from_fn(
                    d,
                    d,
                    |i, j| {
                        if j <= i { c.cholesky_lower[i][j] } else { 0.0 }
                    },
                ),
                log_norm: c.log_norm,
            });
        }
        if components.is_empty() {
            return Err("a mixture needs at least one component".into());
        }
        Ok(Self {
            components,
            scaling: p.scaling.clone(),
        })
    }
}

/// Fits a G-component mixture to `rows` (one feature vector per sample, features `names`).
/// Degenerate input is an error with advice, never a NaN.
pub fn fit_mixture(rows: &[Vec<f64>], names: &[&str], cfg: &GmmConfig) -> Result<GaussianMixture> {
    let (n, d, g) = (rows.len(), names.len(), cfg.components);
    let need = (10 * g * d).max(20);
    if n < need {
        return Err(Error::NoResult(format!(
            "GMM filter ({}): {n} usable samples, at least {need} needed for {g} component(s) \
             over {d} feature(s); record more, lower [gmm] components, or set [gmm] enabled = false",
            names.join(", ")
        )));
    }
    let mut scaling = Vec::with_capacity(d);
    for (j, name) in names.iter().enumerate() {
        let col = rows.iter().map(|r| r[j]);
        let mean = col.clone().sum::<f64>() / n as f64;
        let var = crate::stats::population_variance_about(col, mean, n);
        // Constant up to rounding (sd below a millionth of the mean's size): z-scoring would
        // blow the rounding up to unit variance and the fit would fail on it.
        if var.is_nan() || var <= 1e-12 * mean.abs().max(1e-6).powi(2) {
            return Err(Error::NoResult(format!(
                "GMM filter: feature `{name}` is constant ({mean}) over all {n} samples, so no \
                 mixture can be fitted; check the recording or set [gmm] enabled = false"
            )));
        }
        scaling.push(if cfg.zscore {
            (mean, var.sqrt())
        } else {
            (0.0, 1.0)
        });
    }
    let data = Array2::from_shape_fn((n, d), |(i, j)| (rows[i][j] - scaling[j].0) / scaling[j].1);
    if g == 1 {
        return Ok(GaussianMixture {
            components: vec![single_gaussian(&data, names)?],
            scaling,
        });
    }
    let dataset = DatasetBase::from(data);
    let rng = Xoshiro256Plus::seed_from_u64(cfg.seed);
    let model = GaussianMixtureModel::params_with_rng(g, rng)
        .n_runs(1)
        .tolerance(1e-6)
        .max_n_iterations(500)
        .reg_covariance(REG_COVARIANCE)
        .fit(&dataset)
        .map_err(|e| {
            Error::NoResult(format!(
                "GMM filter ({}): the mixture fit failed: {e}; try fewer [gmm] components",
                names.join(", ")
            ))
        })?;
    let (weights, means, covs) = (model.weights(), model.means(), model.covariances());
    let mut components = Vec::with_capacity(g);
    for k in 0..g {
        let cov = DMatrix::from_fn(d, d, |a, b| covs[[k, a, b]]);
        let mean = DVector::from_fn(d, |a, _| means[[k, a]]);
        components.push(component(weights[k], mean, cov, k, names)?);
    }
    Ok(GaussianMixture {
        components,
        scaling,
    })
}

/// Covariance regularisation added to the diagonal (linfa's `reg_covariance`, used for one
/// component too, so G = 1 and G > 1 fits regularise alike).
const REG_COVARIANCE: f64 = 1e-6;

/// A one-component mixture is a Gaussian: its maximum-likelihood fit is the sample mean and the
/// (population) covariance, computed directly rather than by EM (what EM converges to; linfa's
/// EM fails with "Undefined ordering" on a feature with one far outlier among near-equal values,
/// as a receiver's quantised speed gives).
fn single_gaussian(data: &Array2<f64>, names: &[&str]) -> Result<Component> {
    let (n, d) = data.dim();
    let mean = DVector::from_fn(d, |a, _| data.column(a).sum() / n as f64);
    let mut cov = DMatrix::from_fn(d, d, |a, b| {
        data.rows()
            .into_iter()
            .map(|r| (r[a] - mean[a]) * (r[b] - mean[b]))
            .sum::<f64>()
            / n as f64
    });
    for a in 0..d {
        cov[(a, a)] += REG_COVARIANCE;
    }
    component(1.0, mean, cov, 0, names)
}

/// A component from its weight, mean and covariance (Cholesky-factored for the density).
fn component(
    weight: f64,
    mean: DVector<f64>,
    cov: DMatrix<f64>,
    k: usize,
    names: &[&str],
) -> Result<Component> {
    let d = mean.len();
    let chol = cov.cholesky().ok_or_else(|| {
        Error::NoResult(format!(
            "GMM filter ({}): component {k} has a singular covariance; try fewer components",
            names.join(", ")
        ))
    })?;
    let l = chol.l();
    let log_det: f64 = 2.0 * (0..d).map(|i| l[(i, i)].ln()).sum::<f64>();
    Ok(Component {
        weight,
        mean,
        chol_l: l,
        log_norm: -0.5 * (d as f64 * std::f64::consts::TAU.ln() + log_det),
    })
}
