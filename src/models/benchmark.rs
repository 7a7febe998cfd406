//! `locomap models`: every cost model on one platform's samples, scored as the benchmark paper
//! does (Prágr et al., "Benchmarking incremental regressors in traversal cost assessment").
//!
//! - **Leave one class out**: each measured class (≥ ε samples, measured or saturated; over-limit
//!   classes are impassable and have no cost to predict) is held out, the model is fitted on
//!   all other observations, and the class's prediction — the mean of the model's predictions
//!   at the class's own samples' descriptors — is compared with its cost in the table: MAE and
//!   RMSE over the classes.
//! - **Correctness ratio R** (Eq. 3–4): a prediction at a held-out descriptor is correct when it
//!   lies within 2σ of a reference model's mean there. The reference is a GP fitted on the
//!   held-out class's own samples (the paper's references are per-terrain GPs learned on each
//!   terrain's own trail), so no model is scored against itself; σ is the reference's full
//!   predictive sd (latent and noise: the paper's GPy `predict` includes the likelihood).
//!   R = correct descriptors / all held-out descriptors.
//! - **R over time** (the paper's Figs. 2–5): the drives are added in time order in chunks of
//!   [`CHUNK_S`] driving time (by each model's `update`), and after each chunk R is computed over
//!   every measured class's samples (every k-th, about [`OVER_TIME_DESCRIPTORS`] in all) against
//!   per-class references fitted on all their samples.
//!
//! Timings and memory are measured (wall clock, so they differ between runs and machines) and
//! kept apart from the scores, which are deterministic.

use super::gp::{Gp, Kernel, choose_hyper};
use super::{CostModel, ModelKind, Observation};
use crate::error::Result;
use crate::table::CostTable;
use rayon::prelude::*;
use std::time::Instant;

/// Driving time per chunk of R over time [s] (the 10 minutes).
pub const CHUNK_S: f64 = 600.0;
/// R over time is scored at about this many descriptors (every k-th sample of each class).
pub const OVER_TIME_DESCRIPTORS: usize = 1000;

/// One model's scores.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScore {
    /// The model.
    pub model: ModelKind,
    /// Classes held out.
    pub classes: usize,
    /// Mean absolute error of the held-out classes' costs.
    pub mae: f64,
    /// Root-mean-square error of the held-out classes' costs.
    pub rmse: f64,
    /// Correctness ratio over the held-out descriptors (Eq. 4).
    pub correctness_ratio: f64,
    /// Descriptors R was computed over.
    pub descriptors: usize,
}

/// One held-out class and every model's prediction of it.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOutClass {
    /// Land-cover code.
    pub land_cover: u8,
    /// Slope class.
    pub slope_class: i32,
    /// Its samples.
    pub n: usize,
    /// Its cost in the table.
    pub measured: f64,
    /// Per model (in [`Benchmark::scores`] order): the mean predicted cost over the class's
    /// samples, the predictive sd at the class's mid slope, and how many samples were correct
    /// (Eq. 3).
    pub predicted: Vec<(f64, f64, usize)>,
}

/// R after each chunk of driving time.
#[derive(Debug, Clone, PartialEq)]
pub struct OverTime {
    /// Driving time learned from [min].
    pub minutes: f64,
    /// Observations learned from.
    pub samples: usize,
    /// R per model (in [`Benchmark::scores`] order).
    pub r: Vec<f64>,
}

/// Measured cost of fitting and using one model (not deterministic).
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// The model.
    pub model: ModelKind,
    /// Fit on all observations [s].
    pub fit_s: f64,
    /// Update with the last chunk, per observation [s].
    pub update_s_per_sample: f64,
    /// Prediction of one class at its mid slope, per class [s].
    pub predict_s_per_class: f64,
    /// Bytes held by the model fitted on all observations.
    pub memory_bytes: usize,
}

/// Everything `locomap models` computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Benchmark {
    /// Per model.
    pub scores: Vec<ModelScore>,
    /// Per held-out class.
    pub classes: Vec<HeldOutClass>,
    /// R over driving time.
    pub over_time: Vec<OverTime>,
    /// Per model.
    pub timings: Vec<Timing>,
}

/// A measured class and its observations.
struct MeasuredClass {
    /// Index of its land cover in the table's.
    land_cover: usize,
    /// Its land-cover code.
    code: u8,
    slope_class: i32,
    /// Its cost in the table.
    cost: f64,
    /// Indices of its observations.
    samples: Vec<usize>,
}

/// The measured classes and their observations.
fn measured_classes(table: &CostTable, obs: &[Observation]) -> Vec<MeasuredClass> {
    use crate::table::Provenance;
    let mut out = Vec::new();
    for (li, lc) in table.land_covers.iter().enumerate() {
        for &sc in &table.slope_classes {
            let Some(cell) = table.cell(lc.code, sc) else {
                continue;
            };
            if !matches!(
                cell.provenance,
                Provenance::Measured | Provenance::Saturated
            ) {
                continue;
            }
            let idx: Vec<usize> = obs
                .iter()
                .enumerate()
                .filter(|(_, o)| {
                    o.x.land_cover == li
                        && crate::terrain::slope_class(o.x.slope_deg, &table.slope_edges_deg) == sc
                })
                .map(|(i, _)| i)
                .collect();
            if !idx.is_empty() {
                out.push(MeasuredClass {
                    land_cover: li,
                    code: lc.code,
                    slope_class: sc,
                    cost: cell.cost,
                    samples: idx,
                });
            }
        }
    }
    out
}

/// A reference GP on one class's observations (RBF, hyper-parameters by the marginal
/// likelihood, prior mean the class's mean cost).
fn reference(obs: &[Observation]) -> Result<Gp> {
    let (hyper, mean) = choose_hyper(obs, Kernel::Rbf)?;
    Gp::fit(obs, hyper, mean)
}

/// Whether `model`'s prediction at `o` is within 2σ of the reference there (Eq. 3).
fn correct(model: &dyn CostModel, reference: &Gp, o: &Observation) -> bool {
    let r = reference.predict(&o.x);
    let sd = (r.sd * r.sd + reference.hyper().noise).sqrt();
    (model.predict_mean(&o.x) - r.mean).abs() < 2.0 * sd
}

/// Runs the benchmark of `kinds` on a platform's training observations and its table.
///
/// Long: leave-one-class-out over the classes in parallel, then the per-model scores, in one fixed order the deterministic outputs depend on.
pub fn run(table: &CostTable, obs: &[Observation], kinds: &[ModelKind]) -> Result<Benchmark> {
    let build = |k: ModelKind| {
        k.build(
            table.land_covers.len(),
            &table.slope_edges_deg,
            table.min_samples,
        )
    };
    let classes = measured_classes(table, obs);
    if classes.is_empty() {
        return Err(crate::Error::Invalid(format!(
            "{}: no measured class (≥ ε = {} samples) to hold out, so the models cannot be \
             scored; drive more (`locomap survey`) or lower `[table] min_samples`",
            table.platform, table.min_samples
        )));
    }
    // Leave one class out, classes in parallel.
    let folds: Vec<Result<HeldOutClass>> = classes
        .par_iter()
        .map(|c| {
            let held: Vec<Observation> = c.samples.iter().map(|&i| obs[i]).collect();
            let mut keep = vec![true; obs.len()];
            for &i in &c.samples {
                keep[i] = false;
            }
            let train: Vec<Observation> = obs
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(o, _)| *o)
                .collect();
            let reference = reference(&held)?;
            let mut predicted = Vec::with_capacity(kinds.len());
            for &k in kinds {
                let mut m = build(k);
                m.fit(&train)?;
                let (mut mean, mut ok) = (0.0, 0);
                for o in &held {
                    mean += m.predict_mean(&o.x);
                    ok += correct(m.as_ref(), &reference, o) as usize;
                }
                let mid = super::Descriptor {
                    land_cover: c.land_cover,
                    slope_deg: super::class_slope_deg(&table.slope_edges_deg, c.slope_class),
                };
                predicted.push((mean / held.len() as f64, m.predict(&mid).sd, ok));
            }
            Ok(HeldOutClass {
                land_cover: c.code,
                slope_class: c.slope_class,
                n: held.len(),
                measured: c.cost,
                predicted,
            })
        })
        .collect();
    let classes_out: Vec<HeldOutClass> = folds.into_iter().collect::<Result<_>>()?;
    let descriptors: usize = classes_out.iter().map(|c| c.n).sum();
    let scores = kinds
        .iter()
        .enumerate()
        .map(|(j, &k)| {
            let n = classes_out.len().max(1) as f64;
            let errs: Vec<f64> = classes_out
                .iter()
                .map(|c| c.predicted[j].0 - c.measured)
                .collect();
            ModelScore {
                model: k,
                classes: classes_out.len(),
                mae: errs.iter().map(|e| e.abs()).sum::<f64>() / n,
                rmse: (errs.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
                correctness_ratio: classes_out.iter().map(|c| c.predicted[j].2).sum::<usize>()
                    as f64
                    / descriptors.max(1) as f64,
                descriptors,
            }
        })
        .collect();
    let (over_time, timings) = over_time(&classes, obs, kinds, &build)?;
    Ok(Benchmark {
        scores,
        classes: classes_out,
        over_time,
        timings,
    })
}

type Build<'a> = dyn Fn(ModelKind) -> Box<dyn CostModel> + Sync + 'a;

/// R after each chunk of driving time, and the timings.
///
/// Long: the chunking of the observations by driving time and the scoring after each chunk share the sample order R depends on.
fn over_time(
    classes: &[MeasuredClass],
    obs: &[Observation],
    kinds: &[ModelKind],
    build: &Build,
) -> Result<(Vec<OverTime>, Vec<Timing>)> {
    let references: Vec<Gp> = classes
        .par_iter()
        .map(|c| reference(&c.samples.iter().map(|&i| obs[i]).collect::<Vec<_>>()))
        .collect::<Result<_>>()?;
    // The descriptors R is scored at after each chunk: every k-th sample of each class, at
    // most about OVER_TIME_DESCRIPTORS in all (a committee's prediction costs O(m²) per expert).
    let total: usize = classes.iter().map(|c| c.samples.len()).sum();
    let k = total.div_ceil(OVER_TIME_DESCRIPTORS).max(1);
    let probe: Vec<(usize, usize)> = classes
        .iter()
        .enumerate()
        .flat_map(|(ci, c)| c.samples.iter().step_by(k).map(move |&i| (ci, i)))
        .collect();
    let ratio = |m: &dyn CostModel| {
        let ok: usize = probe
            .par_iter()
            .map(|&(ci, i)| correct(m, &references[ci], &obs[i]) as usize)
            .sum();
        ok as f64 / probe.len().max(1) as f64
    };
    // Observations in time order, cut at every CHUNK_S of driving time.
    let mut order: Vec<usize> = (0..obs.len()).collect();
    order.sort_by(|&a, &b| obs[a].elapsed_s.total_cmp(&obs[b].elapsed_s));
    let sorted: Vec<Observation> = order.iter().map(|&i| obs[i]).collect();
    let mut cuts = Vec::new();
    let mut next = CHUNK_S;
    for (i, o) in sorted.iter().enumerate() {
        while o.elapsed_s >= next {
            if cuts.last() != Some(&i) && i > 0 {
                cuts.push(i);
            }
            next += CHUNK_S;
        }
    }
    cuts.push(sorted.len());
    let per_model: Vec<Result<(Vec<f64>, Timing)>> = kinds
        .par_iter()
        .map(|&k| {
            let mut m = build(k);
            let mut rs = Vec::with_capacity(cuts.len());
            let (mut start, mut update_s, mut updated) = (0, 0.0, 0);
            for (c, &end) in cuts.iter().enumerate() {
                let t = Instant::now();
                if c == 0 {
                    m.fit(&sorted[start..end])?;
                } else {
                    m.update(&sorted[start..end])?;
                    if c + 1 == cuts.len() {
                        update_s = t.elapsed().as_secs_f64();
                        updated = end - start;
                    }
                }
                start = end;
                rs.push(ratio(m.as_ref()));
            }
            let mut full = build(k);
            let t = Instant::now();
            full.fit(obs)?;
            let fit_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            for c in classes {
                let _ = std::hint::black_box(full.predict(&obs[c.samples[0]].x));
            }
            let predict_s = t.elapsed().as_secs_f64() / classes.len().max(1) as f64;
            Ok((
                rs,
                Timing {
                    model: k,
                    fit_s,
                    update_s_per_sample: update_s / updated.max(1) as f64,
                    predict_s_per_class: predict_s,
                    memory_bytes: full.memory_bytes(),
                },
            ))
        })
        .collect();
    let per_model: Vec<(Vec<f64>, Timing)> = per_model.into_iter().collect::<Result<_>>()?;
    let over = cuts
        .iter()
        .enumerate()
        .map(|(c, &end)| OverTime {
            minutes: sorted[end - 1].elapsed_s / 60.0,
            samples: end,
            r: per_model.iter().map(|(rs, _)| rs[c]).collect(),
        })
        .collect();
    Ok((over, per_model.into_iter().map(|(_, t)| t).collect()))
}

/// The columns of `models.csv`, one row per model (the report takes the same).
pub(crate) fn score_columns(b: &Benchmark) -> Vec<crate::io::table::TableColumn> {
    use crate::io::table::TableColumn;
    let s = &b.scores;
    vec![
        TableColumn::text("model", s.iter().map(|m| m.model.to_string()).collect()),
        TableColumn::int(
            "held_out_classes",
            s.iter().map(|m| m.classes as i64).collect(),
        ),
        TableColumn::f64("loco_mae", s.iter().map(|m| m.mae).collect(), 4),
        TableColumn::f64("loco_rmse", s.iter().map(|m| m.rmse).collect(), 4),
        TableColumn::f64(
            "correctness_ratio",
            s.iter().map(|m| m.correctness_ratio).collect(),
            4,
        ),
        TableColumn::int(
            "descriptors",
            s.iter().map(|m| m.descriptors as i64).collect(),
        ),
    ]
}

/// Writes `models.csv` (per model: classes, MAE, RMSE, R), `models_classes.csv` (per held-out
/// class and model: measured, predicted, sd, correct), `models_over_time.csv` (R after each
/// chunk) — all deterministic — and `models_timing.csv` (fit, update, prediction, memory:
/// measured, so not byte-identical between runs).
///
/// Long: four CSV files from one pass over the results, each file's columns in their documented order (docs/formats.md).
pub(crate) fn write_files(dir: &std::path::Path, b: &Benchmark, table: &CostTable) -> Result<()> {
    use crate::io::table::{TableColumn, write_table};
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    let s = &b.scores;
    write_table(&dir.join("models.csv"), &score_columns(b))?;
    let abbr = |code: u8| {
        table
            .land_covers
            .iter()
            .find(|l| l.code == code)
            .map(|l| l.abbr.clone())
            .unwrap_or_else(|| code.to_string())
    };
    let rows: Vec<(&HeldOutClass, usize)> = b
        .classes
        .iter()
        .flat_map(|c| (0..s.len()).map(move |j| (c, j)))
        .collect();
    write_table(
        &dir.join("models_classes.csv"),
        &[
            TableColumn::text(
                "land_cover",
                rows.iter().map(|(c, _)| abbr(c.land_cover)).collect(),
            ),
            TableColumn::int(
                "slope_class",
                rows.iter().map(|(c, _)| c.slope_class as i64).collect(),
            ),
            TableColumn::int("n", rows.iter().map(|(c, _)| c.n as i64).collect()),
            TableColumn::text(
                "model",
                rows.iter().map(|(_, j)| s[*j].model.to_string()).collect(),
            ),
            TableColumn::f64(
                "measured",
                rows.iter().map(|(c, _)| c.measured).collect(),
                4,
            ),
            TableColumn::f64(
                "predicted",
                rows.iter().map(|(c, j)| c.predicted[*j].0).collect(),
                4,
            ),
            TableColumn::f64(
                "predicted_sd",
                rows.iter().map(|(c, j)| c.predicted[*j].1).collect(),
                4,
            ),
            TableColumn::int(
                "correct",
                rows.iter().map(|(c, j)| c.predicted[*j].2 as i64).collect(),
            ),
        ],
    )?;
    let t: Vec<(&OverTime, usize)> = b
        .over_time
        .iter()
        .flat_map(|o| (0..s.len()).map(move |j| (o, j)))
        .collect();
    write_table(
        &dir.join("models_over_time.csv"),
        &[
            TableColumn::f64("minutes", t.iter().map(|(o, _)| o.minutes).collect(), 2),
            TableColumn::int("samples", t.iter().map(|(o, _)| o.samples as i64).collect()),
            TableColumn::text(
                "model",
                t.iter().map(|(_, j)| s[*j].model.to_string()).collect(),
            ),
            TableColumn::f64(
                "correctness_ratio",
                t.iter().map(|(o, j)| o.r[*j]).collect(),
                4,
            ),
        ],
    )?;
    let m = &b.timings;
    write_table(
        &dir.join("models_timing.csv"),
        &[
            TableColumn::text("model", m.iter().map(|t| t.model.to_string()).collect()),
            TableColumn::f64("fit_s", m.iter().map(|t| t.fit_s).collect(), 4),
            TableColumn::f64(
                "update_ms_per_sample",
                m.iter().map(|t| 1e3 * t.update_s_per_sample).collect(),
                4,
            ),
            TableColumn::f64(
                "predict_ms_per_class",
                m.iter().map(|t| 1e3 * t.predict_s_per_class).collect(),
                4,
            ),
            TableColumn::int(
                "memory_bytes",
                m.iter().map(|t| t.memory_bytes as i64).collect(),
            ),
        ],
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::gp::Hyper;
    use super::super::{Descriptor, Prediction};
    use super::*;

    /// A model that predicts one value everywhere.
    struct Constant(f64);

    impl CostModel for Constant {
        fn kind(&self) -> ModelKind {
            ModelKind::Linear
        }
        fn fit(&mut self, _: &[Observation]) -> Result<()> {
            Ok(())
        }
        fn update(&mut self, _: &[Observation]) -> Result<()> {
            Ok(())
        }
        fn predict(&self, _: &Descriptor) -> Prediction {
            Prediction {
                mean: self.0,
                sd: 0.0,
            }
        }
        fn memory_bytes(&self) -> usize {
            0
        }
    }

    /// Eq. 3 by hand on a reference GP of one sample (cost 0.6 at slope 0, prior mean 0.4,
    /// amplitude 0.04, noise 0.01): at the sample the mean is 0.4 + 0.04/0.05 · 0.2 = 0.56, the
    /// latent variance 0.04 − 0.04²/0.05 = 0.008 and the full one 0.008 + 0.01 = 0.018, so
    /// 2σ = 0.268328 (latent alone: 0.178885). A prediction of 0.80 (0.24 off) is correct only
    /// with the noise in σ, as the paper's GPy `predict` has it; 0.84 (0.28 off) is not; 0.30
    /// (0.26 below) is. R counts the correct descriptors over all of them: 2 of 3. A prediction
    /// exactly 2σ off is not correct (Eq. 3 is strict), one a float closer is.
    #[test]
    fn the_correctness_ratio_by_hand() {
        let x = Descriptor {
            land_cover: 0,
            slope_deg: 0.0,
        };
        let obs = [Observation {
            x,
            cost: 0.6,
            elapsed_s: 0.0,
        }];
        let hyper = Hyper {
            kernel: Kernel::Rbf,
            amplitude: 0.04,
            length_scale: 1.0,
            noise: 0.01,
            slope_unit_deg: 10.0,
        };
        let reference = Gp::fit(&obs, hyper, 0.4).unwrap();
        let r = reference.predict(&x);
        assert!((r.mean - 0.56).abs() < 1e-12, "{r:?}");
        assert!((r.sd * r.sd - 0.008).abs() < 1e-12, "{r:?}");
        let verdicts: Vec<bool> = [0.80, 0.84, 0.30]
            .iter()
            .map(|&p| correct(&Constant(p), &reference, &obs[0]))
            .collect();
        assert_eq!(verdicts, [true, false, true]);
        let ratio = verdicts.iter().filter(|v| **v).count() as f64 / verdicts.len() as f64;
        assert!((ratio - 2.0 / 3.0).abs() < 1e-12);
        // Eq. 3 is strict: a prediction exactly 2σ off is not correct. Among the floats next
        // to 0.56 ± 2σ, one whose distance to the mean is 2σ to the last bit.
        let two_sd = 2.0 * (r.sd * r.sd + hyper.noise).sqrt();
        let tie = [r.mean + two_sd, r.mean - two_sd]
            .into_iter()
            .flat_map(|p| [p, p.next_up(), p.next_down()])
            .find(|p| (p - r.mean).abs() == two_sd)
            .expect("a float exactly 2σ off");
        assert!(!correct(&Constant(tie), &reference, &obs[0]), "{tie}");
        let closer = if tie > r.mean {
            tie.next_down()
        } else {
            tie.next_up()
        };
        assert!(correct(&Constant(closer), &reference, &obs[0]), "{closer}");
    }
}
