//! The exact GP (Rasmussen & Williams Algorithm 2.1) and the hyper-parameter grid chosen by its
//! log marginal likelihood.

use super::{Hyper, Kernel};
use crate::error::{Error, Result};
use crate::models::{Descriptor, Observation, Prediction};
use nalgebra::{DMatrix, DVector};

/// The hyper-parameters are chosen on at most this many samples (every k-th in time order).
pub const HYPER_SUBSAMPLE: usize = 400;

/// A fitted exact GP.
#[derive(Debug, Clone)]
pub struct Gp {
    hyper: Hyper,
    prior_mean: f64,
    x: Vec<Descriptor>,
    /// Lower Cholesky factor of K + noise·I.
    l: DMatrix<f64>,
    alpha: DVector<f64>,
    /// y − m, kept for the marginal likelihood.
    centred: DVector<f64>,
}

impl Gp {
    /// Fits the GP to `obs` with fixed hyper-parameters and a constant prior mean.
    pub fn fit(obs: &[Observation], hyper: Hyper, prior_mean: f64) -> Result<Self> {
        let n = obs.len();
        let x: Vec<Descriptor> = obs.iter().map(|o| o.x).collect();
        let mut k = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..=i {
                let v = hyper.k(&x[i], &x[j]);
                k[(i, j)] = v;
                k[(j, i)] = v;
            }
            k[(i, i)] += hyper.noise;
        }
        let chol = k.cholesky().ok_or_else(|| {
            Error::Invalid(format!(
                "the GP's covariance of {n} samples is not positive definite (noise {})",
                hyper.noise
            ))
        })?;
        let centred = DVector::from_iterator(n, obs.iter().map(|o| o.cost - prior_mean));
        let alpha = chol.solve(&centred);
        Ok(Self {
            hyper,
            prior_mean,
            x,
            l: chol.unpack(),
            alpha,
            centred,
        })
    }

    /// The hyper-parameters.
    pub fn hyper(&self) -> &Hyper {
        &self.hyper
    }

    /// Training samples.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether it was fitted on nothing.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Bytes of its samples, Cholesky factor and weights.
    pub fn memory_bytes(&self) -> usize {
        self.x.len() * std::mem::size_of::<Descriptor>()
            + (self.l.len() + self.alpha.len() + self.centred.len()) * 8
    }

    /// Predictive mean and latent standard deviation at `x`.
    pub fn predict(&self, x: &Descriptor) -> Prediction {
        let ks = DVector::from_iterator(self.x.len(), self.x.iter().map(|xi| self.hyper.k(xi, x)));
        let mean = self.prior_mean + ks.dot(&self.alpha);
        let v = self
            .l
            .solve_lower_triangular(&ks)
            .unwrap_or_else(|| DVector::zeros(self.x.len()));
        let var = (self.hyper.amplitude - v.dot(&v)).max(0.0);
        Prediction {
            mean,
            sd: var.sqrt(),
        }
    }

    /// The predictive mean alone: m + k*ᵀα.
    pub(crate) fn predict_mean(&self, x: &Descriptor) -> f64 {
        self.prior_mean
            + self
                .x
                .iter()
                .zip(self.alpha.iter())
                .map(|(xi, a)| self.hyper.k(xi, x) * a)
                .sum::<f64>()
    }

    /// log p(y | X) = −½ (y−m)ᵀα − Σ log Lᵢᵢ − n/2 log 2π (Rasmussen & Williams Eq. 2.30).
    pub(crate) fn log_marginal_likelihood(&self) -> f64 {
        let n = self.x.len() as f64;
        -0.5 * self.centred.dot(&self.alpha)
            - self.l.diagonal().iter().map(|d| d.ln()).sum::<f64>()
            - 0.5 * n * (2.0 * std::f64::consts::PI).ln()
    }
}

/// Mean and (population) variance of the costs.
fn mean_and_variance(obs: &[Observation]) -> (f64, f64) {
    let y: Vec<f64> = obs.iter().map(|o| o.cost).collect();
    let (m, sd) = crate::stats::mean_and_population_sd(&y);
    (m, sd * sd)
}

/// Hyper-parameters of `kernel` by the largest log marginal likelihood over a grid (amplitude
/// = the costs' variance × {0.5, 1, 2}; length scale {0.25, 0.5, 1, 2, 4}; noise = the
/// variance × {0.02, 0.05, 0.1, 0.2, 0.4, 0.8}; slopes in units of 10°), on every k-th of `obs`
/// so that at most [`HYPER_SUBSAMPLE`] are used. Ties keep the first in that order.
pub fn choose_hyper(obs: &[Observation], kernel: Kernel) -> Result<(Hyper, f64)> {
    let step = obs.len().div_ceil(HYPER_SUBSAMPLE).max(1);
    let sub: Vec<Observation> = obs.iter().step_by(step).copied().collect();
    let (mean, var) = mean_and_variance(obs);
    // A constant target has no variance to explain: a small amplitude keeps the solve defined.
    let var = var.max(1e-6);
    let mut best: Option<(f64, Hyper)> = None;
    for a in [0.5, 1.0, 2.0] {
        for l in [0.25, 0.5, 1.0, 2.0, 4.0] {
            for nz in [0.02, 0.05, 0.1, 0.2, 0.4, 0.8] {
                let h = Hyper {
                    kernel,
                    amplitude: a * var,
                    length_scale: l,
                    noise: nz * var,
                    slope_unit_deg: 10.0,
                };
                let Ok(gp) = Gp::fit(&sub, h, mean) else {
                    continue;
                };
                let lml = gp.log_marginal_likelihood();
                if best.is_none_or(|(b, _)| lml > b) {
                    best = Some((lml, h));
                }
            }
        }
    }
    best.map(|(_, h)| (h, mean)).ok_or_else(|| {
        Error::Invalid("no GP hyper-parameters gave a positive-definite covariance".into())
    })
}
