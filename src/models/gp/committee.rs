//! The robust Bayesian committee machine of exact GP experts (Deisenroth & Ng 2015; the RBCM
//! paper's Eq. 7–9, written out in [`crate::models::bcm`]'s header), used by the `bcm` model and
//! by `gp` above [`super::MAX_EXACT`] samples.

use super::{Gp, Hyper};
use crate::error::Result;
use crate::models::{Descriptor, Observation, Prediction};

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
