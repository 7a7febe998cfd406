//! The exact Gaussian process (Rasmussen & Williams 2006, "Gaussian Processes for Machine
//! Learning", Algorithm 2.1: Cholesky of K + σ²I, α = K⁻¹(y − m), mean m + k*ᵀα, latent variance
//! k(x*, x*) − vᵀv with v = L⁻¹k*; log marginal likelihood Eq. 2.30), the regressor the RBCM
//! paper's experts and the benchmark paper's reference models are made of.
//!
//! Inputs: a descriptor is the one-hot vector of its land cover followed by its slope in units
//! of [`Hyper::slope_unit_deg`], so the squared distance of two descriptors is 2 between land
//! covers plus the squared slope difference in those units (computed without building the
//! vectors). Kernel: `amplitude · k(r)`, r = distance / length scale (`Kernel`), plus `noise` on
//! the training diagonal — scikit-learn's `ConstantKernel * RBF + WhiteKernel`. The prior mean is
//! a constant (`GpModel` uses the training mean; scikit-learn's `normalize_y=False` is mean 0).
//!
//! [`GpModel`] (the `gp` model) fits the hyper-parameters by the log marginal likelihood over a
//! grid on at most [`HYPER_SUBSAMPLE`] samples, then the exact GP on all samples; above
//! [`MAX_EXACT`] samples the exact solve is too slow (O(n³)) and the robust BCM of exact GPs on
//! consecutive chunks of at most [`MAX_EXACT`] samples takes over ([`super::bcm`]).

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction, bcm::Rbcm};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Above this many samples `gp` is the robust BCM of exact GPs of at most this many samples.
pub const MAX_EXACT: usize = 2000;
/// The hyper-parameters are chosen on at most this many samples (every k-th in time order).
pub const HYPER_SUBSAMPLE: usize = 400;

/// The kernel's shape k(r), r = distance / length scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// Squared exponential, exp(−r²/2).
    Rbf,
    /// Exponential (Matérn ½), exp(−r).
    Exponential,
}

/// Kernel hyper-parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hyper {
    /// The kernel's shape.
    pub kernel: Kernel,
    /// Signal variance (scikit-learn's `ConstantKernel` value).
    pub amplitude: f64,
    /// Length scale, in descriptor units.
    pub length_scale: f64,
    /// Observation-noise variance (scikit-learn's `WhiteKernel` noise level).
    pub noise: f64,
    /// Degrees of slope per descriptor unit.
    pub slope_unit_deg: f64,
}

impl Hyper {
    /// The covariance of two descriptors (without noise).
    pub fn k(&self, a: &Descriptor, b: &Descriptor) -> f64 {
        let ds = (a.slope_deg - b.slope_deg) / self.slope_unit_deg;
        let d2 = if a.land_cover == b.land_cover {
            0.0
        } else {
            2.0
        } + ds * ds;
        let r2 = d2 / (self.length_scale * self.length_scale);
        self.amplitude
            * match self.kernel {
                Kernel::Rbf => (-0.5 * r2).exp(),
                Kernel::Exponential => (-r2.sqrt()).exp(),
            }
    }
}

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
    pub fn predict_mean(&self, x: &Descriptor) -> f64 {
        self.prior_mean
            + self
                .x
                .iter()
                .zip(self.alpha.iter())
                .map(|(xi, a)| self.hyper.k(xi, x) * a)
                .sum::<f64>()
    }

    /// log p(y | X) = −½ (y−m)ᵀα − Σ log Lᵢᵢ − n/2 log 2π (Rasmussen & Williams Eq. 2.30).
    pub fn log_marginal_likelihood(&self) -> f64 {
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

/// The `gp` model: hyper-parameters from the marginal likelihood, the exact GP on all samples
/// (the robust BCM of exact GPs above [`MAX_EXACT`]).
pub struct GpModel {
    seen: Vec<Observation>,
    fitted: Option<Fitted>,
}

enum Fitted {
    Exact(Gp),
    Committee(Rbcm),
}

impl GpModel {
    /// An unfitted model.
    pub fn new() -> Self {
        Self {
            seen: Vec::new(),
            fitted: None,
        }
    }

    /// The fitted hyper-parameters.
    pub fn hyper(&self) -> Option<Hyper> {
        match &self.fitted {
            Some(Fitted::Exact(g)) => Some(*g.hyper()),
            Some(Fitted::Committee(c)) => Some(c.hyper()),
            None => None,
        }
    }

    fn refit(&mut self) -> Result<()> {
        if self.seen.is_empty() {
            return Err(super::no_data(ModelKind::Gp));
        }
        let (hyper, mean) = choose_hyper(&self.seen, Kernel::Rbf)?;
        self.fitted = Some(if self.seen.len() <= MAX_EXACT {
            Fitted::Exact(Gp::fit(&self.seen, hyper, mean)?)
        } else {
            let chunks = self.seen.len().div_ceil(MAX_EXACT);
            let size = self.seen.len().div_ceil(chunks);
            Fitted::Committee(Rbcm::fit(&self.seen, hyper, mean, size, 1)?)
        });
        Ok(())
    }
}

impl Default for GpModel {
    fn default() -> Self {
        Self::new()
    }
}

impl CostModel for GpModel {
    fn kind(&self) -> ModelKind {
        ModelKind::Gp
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        self.seen = obs.to_vec();
        self.refit()
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        self.seen.extend_from_slice(obs);
        self.refit()
    }

    fn memory_bytes(&self) -> usize {
        self.seen.len() * std::mem::size_of::<Observation>()
            + match &self.fitted {
                Some(Fitted::Exact(g)) => g.memory_bytes(),
                Some(Fitted::Committee(c)) => c.memory_bytes(),
                None => 0,
            }
    }

    fn predict_mean(&self, x: &Descriptor) -> f64 {
        match &self.fitted {
            Some(Fitted::Exact(g)) => g.predict_mean(x),
            Some(Fitted::Committee(c)) => c.predict(x).mean,
            None => f64::NAN,
        }
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        match &self.fitted {
            Some(Fitted::Exact(g)) => g.predict(x),
            Some(Fitted::Committee(c)) => c.predict(x),
            None => Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            },
        }
    }
}
