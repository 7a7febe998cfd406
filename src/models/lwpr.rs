//! Locally weighted projection regression (Vijayakumar, D'Souza & Schaal 2005, "Incremental
//! online learning in high dimensions", Neural Computation 17(12); Table 3–5 of the paper),
//! ported from the reference library the benchmark paper used through its Python bindings
//! (Klanke, Vijayakumar & Schaal 2008, "A library for locally weighted projection
//! regression", JMLR 9; C sources `lwpr.c`, `lwpr_aux.c`), in the library's default
//! configuration: Gaussian kernel, a diagonal distance metric D = MᵀM learned by the
//! stochastic leave-one-out gradient (`update_D`, no second-order meta-learning), w_gen 0.1,
//! w_prune 1, λ from 0.999 to 0.99999 at τ 0.9999, penalty 1e-6, add_threshold 0.5, and the
//! benchmark paper's LWPR⁺ parametrisation D_init = 10·I, α_init = 10.
//!
//! Each receptive field k (centre c_k, metric D_k) weighs a sample by w = exp(−½ (x−c)ᵀD(x−c))
//! and fits, on its own forgetting weighted statistics, a partial-least-squares regression:
//! projections u_r (the normalised Σ w x_res y_res), slopes β_r and regressions p_r of the
//! residual inputs; a projection is added when it lowers the leave-one-out error enough. A
//! sample no field weighs above w_gen founds a new field at it; when two fields weigh a sample
//! above w_prune, the wider one is pruned. Prediction is the w-weighted mean of the trustworthy
//! fields' local linear predictions; its sd is the library's confidence bound
//! √|Σ w σ²_k + Σ w ŷ_k² − (Σ w ŷ_k)²/Σ w| / Σ w, with σ²_k = the field's leave-one-out error
//! per effective sample × (1 + w Σ s_r²/SS_s²_r) — a bound that includes the noise (the library
//! has no latent/noise split).
//!
//! The descriptor is the one-hot land cover and the slope / 10°. Deviation: where no
//! trustworthy field gives a weight (the library answers 0 with a bound of 10²⁰) locomap
//! answers NaN, so a table keeps its ordinal fill there. The equality with the library is a
//! test on fixtures written by the library itself (`scripts/lwpr_fixtures.c`).

// The loops index like the library's C, so the port reads line by line beside it.
#![allow(clippy::needless_range_loop)]

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;

const SLOPE_UNIT_DEG: f64 = 10.0;

/// The library's settings, with the benchmark paper's D_init and α_init.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LwprParams {
    /// Initial distance metric D = d·I.
    pub init_d: f64,
    /// Initial learning rate of the metric α (every element).
    pub init_alpha: f64,
    /// A sample weighted at most this by every field founds a new one.
    pub w_gen: f64,
    /// Two fields weighing a sample above this: the wider is pruned.
    pub w_prune: f64,
    /// Forgetting factor λ: initial, final, and its rate τ.
    pub init_lambda: f64,
    /// Final λ.
    pub final_lambda: f64,
    /// τ: λ ← τλ + (1 − τ)λ_final per sample.
    pub tau_lambda: f64,
    /// Initial SS_s² of a projection.
    pub init_s2: f64,
    /// A projection is added when the leave-one-out error falls below this share.
    pub add_threshold: f64,
    /// Penalty on the metric's size (divided by the input dimension).
    pub penalty: f64,
}

impl LwprParams {
    /// The benchmark paper's LWPR⁺ (D_init = 10 I, α_init = 10) on the library's defaults.
    pub(crate) const BENCHMARK: LwprParams = LwprParams {
        init_d: 10.0,
        init_alpha: 10.0,
        w_gen: 0.1,
        w_prune: 1.0,
        init_lambda: 0.999,
        final_lambda: 0.99999,
        tau_lambda: 0.9999,
        init_s2: 1e-10,
        add_threshold: 0.5,
        penalty: 1e-6,
    };
}

/// One receptive field (the library's `LWPR_ReceptiveField`, diagonal metric).
#[derive(Debug, Clone)]
struct Field {
    /// Projections in use.
    n_reg: usize,
    c: Vec<f64>,
    /// Diagonal of D and of M (D = M²).
    d: Vec<f64>,
    m: Vec<f64>,
    alpha: Vec<f64>,
    mean_x: Vec<f64>,
    var_x: Vec<f64>,
    beta0: f64,
    // Per projection r (vectors of length n_in where noted).
    u: Vec<Vec<f64>>,
    p: Vec<Vec<f64>>,
    sxres_yres: Vec<Vec<f64>>,
    ss_xres: Vec<Vec<f64>>,
    beta: Vec<f64>,
    ss_s2: Vec<f64>,
    ss_yres: Vec<f64>,
    sum_w: Vec<f64>,
    n_data: Vec<f64>,
    lambda: Vec<f64>,
    sum_e_cv2: Vec<f64>,
    h_big: Vec<f64>,
    r: Vec<f64>,
    s: Vec<f64>,
    ss_p: f64,
    sum_e2: f64,
    trustworthy: bool,
}

impl Field {
    /// `lwpr_aux_init_rf`: a field at `xc` with initial output `y`, its metric, rates and
    /// number of projections from `template` when given.
    fn new(n_in: usize, p: &LwprParams, template: Option<&Field>, xc: &[f64], y: f64) -> Self {
        let (n_reg, d, m, alpha, beta0) = match template {
            Some(t) => (t.n_reg, t.d.clone(), t.m.clone(), t.alpha.clone(), t.beta0),
            None => (
                if n_in > 1 { 2 } else { 1 },
                vec![p.init_d; n_in],
                vec![p.init_d.sqrt(); n_in],
                vec![p.init_alpha; n_in],
                y,
            ),
        };
        let unit = |r: usize| (0..n_in).map(|i| if i == r { 1.0 } else { 0.0 }).collect();
        let zeros = |k: usize| vec![0.0; k];
        Field {
            n_reg,
            c: xc.to_vec(),
            d,
            m,
            alpha,
            mean_x: zeros(n_in),
            var_x: zeros(n_in),
            beta0,
            u: (0..n_reg).map(unit).collect(),
            p: (0..n_reg).map(unit).collect(),
            sxres_yres: vec![zeros(n_in); n_reg],
            ss_xres: vec![zeros(n_in); n_reg],
            beta: zeros(n_reg),
            ss_s2: vec![p.init_s2; n_reg],
            ss_yres: zeros(n_reg),
            sum_w: vec![1e-10; n_reg],
            n_data: vec![1e-10; n_reg],
            lambda: vec![p.init_lambda; n_reg],
            sum_e_cv2: zeros(n_reg),
            h_big: zeros(n_reg),
            r: zeros(n_reg),
            s: zeros(n_reg),
            ss_p: 0.0,
            sum_e2: 0.0,
            trustworthy: false,
        }
    }

    /// The field's weight of `x` (Gaussian kernel).
    fn weight(&self, x: &[f64]) -> f64 {
        let q: f64 = (0..x.len())
            .map(|i| {
                let v = x[i] - self.c[i];
                v * (self.d[i] * v)
            })
            .sum();
        (-0.5 * q).exp()
    }

    /// `lwpr_aux_update_means`: returns y − β₀ and writes x − mean into `xmz`.
    fn update_means(&mut self, x: &[f64], y: f64, w: f64, xmz: &mut [f64]) -> f64 {
        let swl = self.sum_w[0] * self.lambda[0];
        let inv = 1.0 / (swl + w);
        for i in 0..x.len() {
            let mx = (swl * self.mean_x[i] + w * x[i]) * inv;
            self.mean_x[i] = mx;
            let d = x[i] - mx;
            xmz[i] = d;
            self.var_x[i] = (swl * self.var_x[i] + w * d * d) * inv;
        }
        self.beta0 = (swl * self.beta0 + w * y) * inv;
        y - self.beta0
    }

    /// `lwpr_aux_compute_projection` over the first `n_reg` projections.
    fn project(&self, x: &[f64], n_reg: usize, s: &mut [f64]) {
        let mut xu = x.to_vec();
        for j in 0..n_reg {
            s[j] = dot(&self.u[j], &xu);
            if j + 1 < n_reg {
                for (v, pj) in xu.iter_mut().zip(&self.p[j]) {
                    *v -= s[j] * pj;
                }
            }
        }
    }

    /// `lwpr_aux_update_regression`: returns (prediction, e_cv of the trusted projections, e).
    fn update_regression(&mut self, x: &[f64], y: f64, w: f64, n_in: usize) -> (f64, f64, f64) {
        let nr = self.n_reg;
        // Residual inputs and projections before the update.
        let mut xres = vec![x.to_vec()];
        for j in 0..nr {
            self.s[j] = dot(&self.u[j], &xres[j]);
            if j + 1 < nr {
                let next: Vec<f64> = xres[j]
                    .iter()
                    .zip(&self.p[j])
                    .map(|(v, p)| v - p * self.s[j])
                    .collect();
                xres.push(next);
            }
        }
        let mut yres = vec![0.0; nr];
        yres[0] = self.beta[0] * self.s[0];
        for i in 1..nr {
            yres[i] = self.beta[i] * self.s[i] + yres[i - 1];
        }
        let mut e_cv = vec![0.0; nr];
        for i in 0..nr {
            self.sum_w[i] = self.sum_w[i] * self.lambda[i] + w;
            e_cv[i] = y - yres[i];
        }
        let mut ytarget = vec![y; nr];
        ytarget[1..nr].copy_from_slice(&e_cv[..(nr - 1)]);
        let mut ws2_ss_s2 = 0.0;
        for j in 0..nr {
            let lambda_slow = 0.9 + 0.1 * self.lambda[j];
            let wytar = w * ytarget[j];
            let mut unorm = 0.0;
            for i in 0..n_in {
                let h = self.sxres_yres[j][i] * lambda_slow + wytar * xres[j][i];
                self.sxres_yres[j][i] = h;
                unorm += h * h;
            }
            if unorm > 1e-24 {
                let inv = 1.0 / unorm.sqrt();
                for i in 0..n_in {
                    self.u[j][i] = inv * self.sxres_yres[j][i];
                }
            }
            let wsj = w * self.s[j];
            self.ss_s2[j] = self.lambda[j] * self.ss_s2[j] + self.s[j] * wsj;
            self.ss_yres[j] = self.lambda[j] * self.ss_yres[j] + ytarget[j] * wsj;
            for i in 0..n_in {
                self.ss_xres[j][i] = self.lambda[j] * self.ss_xres[j][i] + wsj * xres[j][i];
            }
            let inv_ss_s2 = 1.0 / self.ss_s2[j];
            self.beta[j] = self.ss_yres[j] * inv_ss_s2;
            for i in 0..n_in {
                self.p[j][i] = inv_ss_s2 * self.ss_xres[j][i];
            }
            ws2_ss_s2 += wsj * wsj * inv_ss_s2;
        }
        self.ss_p = self.lambda[nr - 1] * self.ss_p + ws2_ss_s2;
        let mut s = std::mem::take(&mut self.s);
        self.project(x, nr, &mut s);
        self.s = s;
        let (used, e_cv_r) = if self.n_data[nr - 1] > 2.0 * n_in as f64 {
            (nr, e_cv[nr - 1])
        } else {
            (nr - 1, e_cv[nr - 2])
        };
        let ypred: f64 = (0..used).map(|j| self.beta[j] * self.s[j]).sum();
        let e = y - ypred;
        if self.n_data[0] * (1.0 - self.lambda[0]) > 0.1 {
            self.sum_e2 = self.sum_e2 * self.lambda[nr - 1] + w * e * e;
            for i in 0..nr {
                self.sum_e_cv2[i] = self.sum_e_cv2[i] * self.lambda[i] + w * e_cv[i] * e_cv[i];
            }
        }
        if self.n_data[0] > 2.0 * n_in as f64 {
            self.trustworthy = true;
        }
        (ypred + self.beta0, e_cv_r, e)
    }

    /// `lwpr_aux_update_distance_metric`, diagonal metric without meta-learning: one gradient
    /// step of the penalised leave-one-out cost on M.
    fn update_metric(&mut self, w: f64, dwdq: f64, e_cv: f64, e: f64, x: &[f64], p: &LwprParams) {
        let n_in = x.len();
        let nr = self.n_reg;
        let penalty = p.penalty / n_in as f64;
        let deriv_ok: Vec<bool> = (0..nr)
            .map(|i| self.n_data[i] * (1.0 - self.lambda[0]) > 0.1)
            .collect();
        if !deriv_ok[0] {
            return;
        }
        let e_cv2 = e_cv * e_cv;
        let mut h = 0.0;
        for i in 0..nr {
            if deriv_ok[i] {
                h += self.s[i] * self.s[i] / self.ss_s2[i];
            }
        }
        h *= w;
        let big_w = self.sum_w[0];
        let big_e = if nr == 1 {
            self.sum_e_cv2[0]
        } else if self.n_data[nr - 1] > 2.0 * n_in as f64 {
            self.sum_e_cv2[nr - 1]
        } else {
            self.sum_e_cv2[nr - 2]
        };
        let trans_mul = (self.sum_e2 / (big_e + 1e-10)).powi(2).powi(2).min(1.0);
        let mut dj1dw = -big_e / big_w + e_cv2;
        for i in 0..nr {
            if deriv_ok[i] {
                let ps = self.s[i] / self.ss_s2[i];
                let pse = e * ps;
                dj1dw -= 2.0 * pse * self.h_big[i] + 2.0 * ps * ps * self.r[i];
            }
        }
        dj1dw /= big_w;
        let w_w = w / big_w;
        let penalty2 = penalty + penalty;
        let max_m = self.m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for j in 0..n_in {
            let dx = x[j] - self.c[j];
            let aux = 2.0 * self.m[j];
            let dwdm = dx * dx * aux * dwdq;
            let dj2dm = penalty2 * self.d[j] * aux;
            let djdm = w_w * dj2dm + dwdm * dj1dw;
            let delta = self.alpha[j] * trans_mul * djdm;
            if delta > 0.1 * max_m {
                self.alpha[j] *= 0.5;
            } else {
                self.m[j] -= delta;
            }
        }
        for j in 0..n_in {
            self.d[j] = self.m[j] * self.m[j];
        }
        for i in 0..nr {
            if deriv_ok[i] {
                self.h_big[i] =
                    self.lambda[i] * self.h_big[i] + (w / (1.0 - h)) * self.s[i] * e_cv * trans_mul;
                self.r[i] = self.lambda[i] * self.r[i]
                    + (w * w * e_cv2 / (1.0 - h)) * self.s[i] * self.s[i] * trans_mul;
            }
        }
    }

    /// `lwpr_aux_check_add_projection`.
    fn check_add_projection(&mut self, n_in: usize, p: &LwprParams) {
        let nr = self.n_reg;
        if nr >= n_in {
            return;
        }
        let mse_n = self.sum_e_cv2[nr - 1] / self.sum_w[nr - 1] + 1e-10;
        let mse_n1 = self.sum_e_cv2[nr - 2] / self.sum_w[nr - 2] + 1e-10;
        if mse_n < p.add_threshold * mse_n1
            && self.n_data[nr - 1] > 0.99 * self.n_data[0]
            && self.n_data[nr - 1] * (1.0 - self.lambda[nr - 1]) > 0.5
        {
            let unit: Vec<f64> = (0..n_in).map(|i| if i == nr { 1.0 } else { 0.0 }).collect();
            self.u.push(unit.clone());
            self.p.push(unit);
            self.sxres_yres.push(vec![0.0; n_in]);
            self.ss_xres.push(vec![0.0; n_in]);
            self.beta.push(0.0);
            self.ss_s2.push(p.init_s2);
            self.ss_yres.push(0.0);
            self.sum_w.push(1e-10);
            self.n_data.push(0.0);
            self.lambda.push(p.init_lambda);
            self.sum_e_cv2.push(0.0);
            self.h_big.push(0.0);
            self.r.push(0.0);
            self.s.push(0.0);
            self.n_reg = nr + 1;
            self.ss_p = 0.0;
        }
    }
}

/// `lwpr_math_dot_product`, in the library's summation order (blocks of four, then the rest
/// from the last element down), so that a port and the library round alike.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let mut dp = 0.0;
    let mut k = 0;
    while n - k >= 4 {
        dp += b[k] * a[k];
        dp += b[k + 1] * a[k + 1];
        dp += b[k + 2] * a[k + 2];
        dp += b[k + 3] * a[k + 3];
        k += 4;
    }
    for i in (k..n).rev() {
        dp += b[i] * a[i];
    }
    dp
}

/// An LWPR model of one output (the library's `LWPR_Model` with one sub-model).
#[derive(Debug, Clone)]
pub struct LwprRegressor {
    params: LwprParams,
    n_in: usize,
    fields: Vec<Field>,
}

impl LwprRegressor {
    /// An empty model over `n_in` inputs.
    pub fn new(n_in: usize, params: LwprParams) -> Self {
        Self {
            params,
            n_in,
            fields: Vec::new(),
        }
    }

    /// Receptive fields in the model.
    pub fn fields(&self) -> usize {
        self.fields.len()
    }

    /// Fields by number of projections (index = projections).
    pub fn projections(&self) -> Vec<usize> {
        let mut out = vec![0; self.n_in + 1];
        for f in &self.fields {
            out[f.n_reg] += 1;
        }
        out
    }

    /// `lwpr_update` for one sample (`lwpr_aux_update_one_T`, then add or prune).
    pub fn update(&mut self, x: &[f64], y: f64) {
        let p = self.params;
        let n_in = self.n_in;
        let (mut w_max, mut w_sec) = (0.0f64, 0.0f64);
        let (mut ind_max, mut ind_sec): (Option<usize>, Option<usize>) = (None, None);
        let mut xmz = vec![0.0; n_in];
        for (n, f) in self.fields.iter_mut().enumerate() {
            let w = f.weight(x);
            let dwdq = -0.5 * w;
            if w > w_sec {
                if w > w_max {
                    ind_sec = ind_max;
                    w_sec = w_max;
                    ind_max = Some(n);
                    w_max = w;
                } else {
                    ind_sec = Some(n);
                    w_sec = w;
                }
            }
            if w > 0.001 {
                let ymz = f.update_means(x, y, w, &mut xmz);
                let (_, e_cv, e) = f.update_regression(&xmz, ymz, w, n_in);
                f.update_metric(w, dwdq, e_cv, e, x, &p);
                f.check_add_projection(n_in, &p);
                for i in 0..f.n_reg {
                    f.n_data[i] = f.n_data[i] * f.lambda[i] + 1.0;
                    f.lambda[i] =
                        p.tau_lambda * f.lambda[i] + p.final_lambda * (1.0 - p.tau_lambda);
                }
            }
        }
        if w_max <= p.w_gen {
            let template = ind_max
                .filter(|&k| w_max > 0.1 * p.w_gen && self.fields[k].trustworthy)
                .map(|k| self.fields[k].clone());
            self.fields
                .push(Field::new(n_in, &p, template.as_ref(), x, y));
            return;
        }
        if w_sec > p.w_prune {
            let (a, b) = (
                ind_max.expect("w_max > w_prune"),
                ind_sec.expect("w_sec > w_prune"),
            );
            let trace = |k: usize| self.fields[k].d.iter().sum::<f64>();
            let prune = if trace(a) < trace(b) { a } else { b };
            // The library fills the gap with the last field.
            self.fields.swap_remove(prune);
        }
    }

    /// `lwpr_predict` with confidence bounds (cutoff 0, the Python bindings' default): the
    /// prediction and its bound, or None where no trustworthy field weighs `x` above 0.
    pub fn predict(&self, x: &[f64]) -> Option<(f64, f64)> {
        let n_in = self.n_in;
        let (mut sum_w, mut sum_wy, mut sum_wyy, mut sum_conf) = (0.0, 0.0, 0.0, 0.0);
        let mut s = vec![0.0; n_in];
        for f in &self.fields {
            let w = f.weight(x);
            if !(w > 0.0 && f.trustworthy) {
                continue;
            }
            let mut nr = f.n_reg;
            if f.n_data[nr - 1] <= 2.0 * n_in as f64 {
                nr -= 1;
            }
            let xc: Vec<f64> = x.iter().zip(&f.mean_x).map(|(a, m)| a - m).collect();
            f.project(&xc, nr, &mut s);
            let mut yp = f.beta0;
            let mut sigma2 = 0.0;
            for i in 0..nr {
                yp += s[i] * f.beta[i];
                sigma2 += s[i] * s[i] / f.ss_s2[i];
            }
            let sigma2 = f.sum_e_cv2[nr - 1] / (f.sum_w[nr - 1] - f.ss_p) * (1.0 + w * sigma2);
            sum_wyy += w * yp * yp;
            sum_conf += w * sigma2;
            sum_wy += w * yp;
            sum_w += w;
        }
        (sum_w > 0.0).then(|| {
            let y = sum_wy / sum_w;
            (y, (sum_conf + sum_wyy - sum_wy * y).abs().sqrt() / sum_w)
        })
    }
}

/// The `lwpr` cost model.
pub(crate) struct Lwpr {
    land_covers: usize,
    model: LwprRegressor,
}

impl Lwpr {
    /// An unfitted model for `land_covers` land covers.
    pub fn new(land_covers: usize) -> Self {
        Self {
            land_covers,
            model: LwprRegressor::new(land_covers + 1, LwprParams::BENCHMARK),
        }
    }

    fn input(&self, x: &Descriptor) -> Vec<f64> {
        let mut v = vec![0.0; self.land_covers + 1];
        if x.land_cover < self.land_covers {
            v[x.land_cover] = 1.0;
        }
        v[self.land_covers] = x.slope_deg / SLOPE_UNIT_DEG;
        v
    }
}

impl CostModel for Lwpr {
    fn kind(&self) -> ModelKind {
        ModelKind::Lwpr
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        if obs.is_empty() {
            return Err(super::no_data(ModelKind::Lwpr));
        }
        self.model = LwprRegressor::new(self.land_covers + 1, LwprParams::BENCHMARK);
        self.update(obs)
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        for o in obs {
            let x = self.input(&o.x);
            self.model.update(&x, o.cost);
        }
        Ok(())
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        match self.model.predict(&self.input(x)) {
            Some((mean, sd)) => Prediction { mean, sd },
            None => Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            },
        }
    }

    fn memory_bytes(&self) -> usize {
        let n = self.land_covers + 1;
        // Per field: 6 vectors over the inputs, and per projection 4 input vectors + 12 numbers.
        self.model
            .fields
            .iter()
            .map(|f| 8 * (6 * n + f.n_reg * (4 * n + 12)))
            .sum()
    }
}
