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

use super::gp::{Gp, Hyper, Kernel, choose_hyper};
use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;

/// The RBCM paper's expert size.
pub const M_MAX: usize = 50;
/// The RBCM paper's smallest expert taking part in a prediction.
pub const M_MIN: usize = 25;

/// A fitted committee.
#[derive(Debug, Clone)]
pub struct Rbcm {
    hyper: Hyper,
    prior_mean: f64,
    m_max: usize,
    m_min: usize,
    experts: Vec<Gp>,
    /// The observations of the last expert (it grows until `m_max`).
    last: Vec<Observation>,
}

impl Rbcm {
    /// Experts of at most `m_max` consecutive observations, each taking part from `m_min`.
    pub fn fit(
        obs: &[Observation],
        hyper: Hyper,
        prior_mean: f64,
        m_max: usize,
        m_min: usize,
    ) -> Result<Self> {
        let mut c = Self {
            hyper,
            prior_mean,
            m_max: m_max.max(1),
            m_min: m_min.max(1),
            experts: Vec::new(),
            last: Vec::new(),
        };
        c.add(obs)?;
        Ok(c)
    }

    /// The committee of given experts (for checking the combination by hand).
    pub fn of_experts(experts: Vec<Gp>, hyper: Hyper, prior_mean: f64) -> Self {
        Self {
            hyper,
            prior_mean,
            m_max: usize::MAX,
            m_min: 1,
            experts,
            last: Vec::new(),
        }
    }

    /// The shared hyper-parameters.
    pub fn hyper(&self) -> Hyper {
        self.hyper
    }

    /// Experts (the last one possibly still growing).
    pub fn experts(&self) -> usize {
        self.experts.len()
    }

    /// Adds observations: they fill the last expert up to `m_max`, then start new experts.
    pub fn add(&mut self, obs: &[Observation]) -> Result<()> {
        let mut rest = obs;
        while !rest.is_empty() {
            let start_new = self.experts.is_empty() || self.last.len() >= self.m_max;
            if start_new {
                self.last.clear();
            }
            let take = (self.m_max - self.last.len()).min(rest.len());
            self.last.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            let gp = Gp::fit(&self.last, self.hyper, self.prior_mean)?;
            match self.experts.last_mut() {
                Some(e) if !start_new => *e = gp,
                _ => self.experts.push(gp),
            }
        }
        Ok(())
    }

    /// Bytes of its experts and of the growing expert's samples.
    pub fn memory_bytes(&self) -> usize {
        self.experts.iter().map(Gp::memory_bytes).sum::<usize>()
            + self.last.len() * std::mem::size_of::<Observation>()
    }

    /// The committee's prediction at `x` (Eq. 8–9).
    pub fn predict(&self, x: &Descriptor) -> Prediction {
        let prior = self.hyper.k(x, x);
        let (mut precision, mut weighted, mut beta_sum) = (0.0, 0.0, 0.0);
        for e in self.experts.iter().filter(|e| e.len() >= self.m_min) {
            let p = e.predict(x);
            // The latent variance never exceeds the prior's; a tiny floor keeps log finite.
            let var = (p.sd * p.sd).clamp(prior * 1e-12, prior);
            let beta = 0.5 * (prior.ln() - var.ln());
            precision += beta / var;
            weighted += beta * p.mean / var;
            beta_sum += beta;
        }
        precision += (1.0 - beta_sum) / prior;
        weighted += (1.0 - beta_sum) * self.prior_mean / prior;
        let var = 1.0 / precision;
        Prediction {
            mean: var * weighted,
            sd: var.sqrt(),
        }
    }
}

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
