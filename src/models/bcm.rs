//! The robust Bayesian committee machine of GP experts (Deisenroth & Ng 2015, "Distributed
//! Gaussian Processes"; as used for traversal cost in the RBCM paper, Prágr et al., Eq. 7–9):
//! experts are exact GPs ([`super::gp::Gp`]) on consecutive chunks of at most `m_max`
//! observations (time order, so each holds neighbouring terrain); an expert takes part once it
//! has `m_min`. At x*, with prior variance C = k(x*, x*) and expert i's latent mean μᵢ and
//! variance σᵢ²:
//!
//! - βᵢ = ½ (log C − log σᵢ²)                                   (Eq. 9)
//! - σ⁻² = (1 − Σβᵢ) C⁻¹ + Σ βᵢ σᵢ⁻²                              (Eq. 8)
//! - μ = σ² (Σ βᵢ σᵢ⁻² μᵢ + (1 − Σβᵢ) C⁻¹ m)                      (Eq. 8, with a prior mean m;
//!   the paper's m = 0 drops the last term)
//!
//! The `bcm` model uses the RBCM paper's best setting: exponential kernel, `m_max` = 50,
//! `m_min` = 25, one set of hyper-parameters for all experts (fitted once on the first data
//! by the marginal likelihood, [`super::gp::choose_hyper`]; the paper optimised each expert).
//! Updates are incremental: new observations fill the last expert, then start new ones; only
//! the last expert is refitted.

use super::gp::{Kernel, Rbcm, choose_hyper};
use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;

/// The RBCM paper's expert size.
pub(crate) const M_MAX: usize = 50;
/// The RBCM paper's smallest expert taking part in a prediction.
pub(crate) const M_MIN: usize = 25;

/// The `bcm` model.
pub struct BcmModel {
    committee: Option<Rbcm>,
}

impl BcmModel {
    /// An unfitted model.
    pub fn new() -> Self {
        Self { committee: None }
    }
}

impl BcmModel {
    /// Experts in the committee (0 before fitting).
    pub fn experts(&self) -> usize {
        self.committee.as_ref().map_or(0, Rbcm::experts)
    }
}

impl Default for BcmModel {
    fn default() -> Self {
        Self::new()
    }
}

impl CostModel for BcmModel {
    fn kind(&self) -> ModelKind {
        ModelKind::Bcm
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        if obs.is_empty() {
            return Err(super::no_data(ModelKind::Bcm));
        }
        let (hyper, mean) = choose_hyper(obs, Kernel::Exponential)?;
        self.committee = Some(Rbcm::fit(obs, hyper, mean, M_MAX, M_MIN)?);
        Ok(())
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        match self.committee.as_mut() {
            Some(c) => c.add(obs),
            None => self.fit(obs),
        }
    }

    fn memory_bytes(&self) -> usize {
        self.committee.as_ref().map_or(0, Rbcm::memory_bytes)
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        match &self.committee {
            Some(c) => c.predict(x),
            None => Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            },
        }
    }
}
