//! The incremental Gaussian mixture network (Heinen, Engel & Pinto 2011, "IGMN: An incremental
//! connectionist approach for concept formation, reinforcement learning and robotics"; the
//! update equations as in Pinto & Engel 2015, "A Fast Incremental Gaussian Mixture Model",
//! §2), with the benchmark paper's parameters: grace period v_min = 5, scaling factor δ = 0.1,
//! at most 100 components, minimal accumulated posterior sp_min = 3.
//!
//! Components are Gaussians over the joint vector x = (one-hot land cover, slope / 10°, cost).
//! For each sample: if no component is within the novelty bound, d²_M(x, j) ≤ χ²_D(0.9) (the
//! Wilson–Hilferty approximation of the quantile; Pinto & Engel's β = 0.1), and there is room,
//! a component is created at x with covariance diag(δ σ)², σ the per-dimension sd of the first
//! data fitted (floored at 0.05); otherwise every component is updated by its posterior
//! p(j|x): vⱼ += 1, spⱼ += p(j|x), ωⱼ = p(j|x)/spⱼ, Δμ = ωⱼ(x − μⱼ), μⱼ += Δμ,
//! Cⱼ = (1 − ωⱼ)Cⱼ + ωⱼ e*e*ᵀ − ΔμΔμᵀ with e* = x − μⱼ (new); components older than v_min with
//! spⱼ < sp_min are removed. Prediction conditions each component on the descriptor a:
//! cost_j = μ_t + C_ta C_aa⁻¹ (a − μ_a), var_j = C_tt − C_ta C_aa⁻¹ C_at, mixed by p(j|a); the sd
//! is the mixture's, √(Σ p(j|a)(var_j + cost_j²) − mean²), which holds the samples' spread too
//! (a mixture has no latent/noise split). A small jitter (1e-6) on the diagonal keeps one-hot
//! dimensions a component never varied in invertible.

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;
use nalgebra::{DMatrix, DVector};

const V_MIN: f64 = 5.0;
const DELTA: f64 = 0.1;
const MAX_COMPONENTS: usize = 100;
const SP_MIN: f64 = 3.0;
/// The standard normal's 0.9 quantile (β = 0.1).
const Z_09: f64 = 1.281_551_565_545;
const JITTER: f64 = 1e-6;
const SLOPE_UNIT_DEG: f64 = 10.0;

#[derive(Debug, Clone)]
struct Component {
    mean: DVector<f64>,
    cov: DMatrix<f64>,
    /// Accumulated posterior.
    sp: f64,
    /// Age (updates seen).
    v: f64,
}

/// The `igmn` model.
pub struct Igmn {
    land_covers: usize,
    /// Initial sd per dimension (from the first data fitted).
    sigma_ini: Option<DVector<f64>>,
    components: Vec<Component>,
}

/// The squared Mahalanobis distance of x to a component and the log-determinant of its
/// (jittered) covariance, from one Cholesky factorisation; `None` when it does not factorise.
fn mahalanobis2_and_log_det(x: &DVector<f64>, c: &Component) -> Option<(f64, f64)> {
    let d = x.len();
    let mut cov = c.cov.clone();
    for i in 0..d {
        cov[(i, i)] += JITTER;
    }
    let ch = cov.cholesky()?;
    let z = ch
        .l()
        .solve_lower_triangular(&(x - &c.mean))
        .unwrap_or_else(|| DVector::zeros(d));
    let log_det = 2.0 * ch.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
    Some((z.dot(&z), log_det))
}

/// χ²_D(0.9) by Wilson–Hilferty.
fn chi2_09(d: usize) -> f64 {
    let k = d as f64;
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + Z_09 * a.sqrt()).powi(3)
}

/// Posteriors from log-likelihoods and log-priors (log-sum-exp; uniform if all are −∞).
fn normalise(logs: &[f64]) -> Vec<f64> {
    let m = logs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return vec![1.0 / logs.len().max(1) as f64; logs.len()];
    }
    let w: Vec<f64> = logs.iter().map(|l| (l - m).exp()).collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|v| v / s).collect()
}

impl Igmn {
    /// An empty mixture over `land_covers` land covers.
    pub fn new(land_covers: usize) -> Self {
        Self {
            land_covers,
            sigma_ini: None,
            components: Vec::new(),
        }
    }

    /// Components in the mixture.
    pub fn components(&self) -> usize {
        self.components.len()
    }

    fn joint(&self, x: &Descriptor, cost: f64) -> DVector<f64> {
        let mut v = DVector::zeros(self.land_covers + 2);
        if x.land_cover < self.land_covers {
            v[x.land_cover] = 1.0;
        }
        v[self.land_covers] = x.slope_deg / SLOPE_UNIT_DEG;
        v[self.land_covers + 1] = cost;
        v
    }

    fn learn(&mut self, x: DVector<f64>) {
        let d = x.len();
        let sigma = self.sigma_ini.clone().expect("σ_ini set at fit");
        // One factorisation per component serves the novelty test and the posteriors.
        let terms: Vec<Option<(f64, f64)>> = self
            .components
            .iter()
            .map(|c| mahalanobis2_and_log_det(&x, c))
            .collect();
        let novel = terms
            .iter()
            .all(|t| t.is_none_or(|(d2, _)| d2 > chi2_09(d)));
        if novel && self.components.len() < MAX_COMPONENTS {
            let cov = DMatrix::from_diagonal(&sigma.map(|s| (DELTA * s).powi(2)));
            self.components.push(Component {
                mean: x,
                cov,
                sp: 1.0,
                v: 1.0,
            });
        } else {
            let sp_total: f64 = self.components.iter().map(|c| c.sp).sum();
            let log_2pi = d as f64 * (2.0 * std::f64::consts::PI).ln();
            let logs: Vec<f64> = self
                .components
                .iter()
                .zip(&terms)
                .map(|(c, t)| match t {
                    Some((d2, log_det)) => -0.5 * (d2 + log_det + log_2pi) + (c.sp / sp_total).ln(),
                    None => f64::NEG_INFINITY,
                })
                .collect();
            let post = normalise(&logs);
            for (c, p) in self.components.iter_mut().zip(post) {
                c.v += 1.0;
                c.sp += p;
                let w = p / c.sp;
                let e = &x - &c.mean;
                let dm = &e * w;
                c.mean += &dm;
                let e_new = &x - &c.mean;
                c.cov =
                    &c.cov * (1.0 - w) + (&e_new * e_new.transpose()) * w - &dm * dm.transpose();
            }
        }
        self.components.retain(|c| !(c.v > V_MIN && c.sp < SP_MIN));
    }
}

impl CostModel for Igmn {
    fn kind(&self) -> ModelKind {
        ModelKind::Igmn
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        if obs.is_empty() {
            return Err(super::no_data(ModelKind::Igmn));
        }
        self.components.clear();
        let d = self.land_covers + 2;
        let n = obs.len() as f64;
        let xs: Vec<DVector<f64>> = obs.iter().map(|o| self.joint(&o.x, o.cost)).collect();
        let mean = xs.iter().fold(DVector::zeros(d), |a, x| a + x) / n;
        let var = xs
            .iter()
            .fold(DVector::zeros(d), |a, x| a + (x - &mean).map(|v| v * v))
            / n;
        self.sigma_ini = Some(var.map(|v| v.sqrt().max(0.05)));
        for x in xs {
            self.learn(x);
        }
        Ok(())
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        if self.sigma_ini.is_none() {
            return self.fit(obs);
        }
        for o in obs {
            let x = self.joint(&o.x, o.cost);
            self.learn(x);
        }
        Ok(())
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        if self.components.is_empty() {
            return Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            };
        }
        let q = self.joint(x, 0.0);
        let na = self.land_covers + 1;
        let a = q.rows(0, na).into_owned();
        let sp_total: f64 = self.components.iter().map(|c| c.sp).sum();
        let mut logs = Vec::with_capacity(self.components.len());
        let mut conditional = Vec::with_capacity(self.components.len());
        for c in &self.components {
            let mut caa = c.cov.view((0, 0), (na, na)).into_owned();
            for i in 0..na {
                caa[(i, i)] += JITTER;
            }
            let cta = c.cov.view((na, 0), (1, na)).transpose();
            let ctt = c.cov[(na, na)];
            let ma = c.mean.rows(0, na).into_owned();
            let Some(ch) = caa.clone().cholesky() else {
                logs.push(f64::NEG_INFINITY);
                conditional.push((c.mean[na], ctt.max(0.0)));
                continue;
            };
            let e = &a - &ma;
            let z = ch
                .l()
                .solve_lower_triangular(&e)
                .unwrap_or_else(|| DVector::zeros(na));
            let log_det = 2.0 * ch.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
            logs.push(
                -0.5 * (z.dot(&z) + log_det + na as f64 * (2.0 * std::f64::consts::PI).ln())
                    + (c.sp / sp_total).ln(),
            );
            let k = ch.solve(&cta);
            conditional.push((c.mean[na] + k.dot(&e), (ctt - k.dot(&cta)).max(0.0)));
        }
        let post = normalise(&logs);
        let mean: f64 = post.iter().zip(&conditional).map(|(p, (m, _))| p * m).sum();
        let second: f64 = post
            .iter()
            .zip(&conditional)
            .map(|(p, (m, v))| p * (v + m * m))
            .sum();
        Prediction {
            mean,
            sd: (second - mean * mean).max(0.0).sqrt(),
        }
    }

    fn memory_bytes(&self) -> usize {
        let d = self.land_covers + 2;
        self.components.len() * (d * d + d + 2) * 8
    }
}
