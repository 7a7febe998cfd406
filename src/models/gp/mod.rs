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
//! consecutive chunks of at most [`MAX_EXACT`] samples takes over ([`Rbcm`], which the `bcm` model
//! uses too: [`super::bcm`]). Files: `kernel.rs` (kernel and hyper-parameters), `exact.rs` (the exact
//! GP and the marginal-likelihood grid), `committee.rs` (the robust BCM of exact GPs).

mod committee;
mod exact;
mod kernel;

pub use committee::Rbcm;
pub use exact::{Gp, HYPER_SUBSAMPLE, choose_hyper};
pub use kernel::{Hyper, Kernel};

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;

/// Above this many samples `gp` is the robust BCM of exact GPs of at most this many samples.
pub const MAX_EXACT: usize = 2000;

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
