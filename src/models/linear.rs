//! The baseline: the table's own ordinal filling (METHOD.md §7, [`crate::table::fill_column`])
//! over the samples' own costs. Samples are binned by land cover × slope class; a class with at
//! least ε samples predicts its mean cost with the standard error of that mean (sample sd / √n);
//! other classes are interpolated or extrapolated linearly in class index along their land
//! cover's column, or get the fallback cost 1, with no sd (NaN). A slope predicts its class's
//! value (piecewise constant, as the table).
//!
//! Difference from the table: the table costs a class by Eq. 6 on its mean normalised features,
//! this by the mean of the samples' Eq. 6 costs; the two agree unless a sample is capped at 1 or
//! over a safety limit.

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;
use crate::table::{FillRules, fill_column};

/// Count, sum and sum of squares of the costs of one class.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    n: usize,
    sum: f64,
    sum_sq: f64,
}

/// The `linear` model.
pub struct Linear {
    slope_edges_deg: Vec<f64>,
    classes: Vec<i32>,
    min_samples: usize,
    /// Land cover × class moments.
    moments: Vec<Vec<Moments>>,
    /// Land cover × class prediction.
    filled: Vec<Vec<Prediction>>,
}

impl Linear {
    /// An unfitted model over `land_covers` land covers, these slope-class edges and ε.
    pub fn new(land_covers: usize, slope_edges_deg: &[f64], min_samples: usize) -> Self {
        let classes = crate::terrain::slope_classes(slope_edges_deg);
        Self {
            slope_edges_deg: slope_edges_deg.to_vec(),
            moments: vec![vec![Moments::default(); classes.len()]; land_covers],
            filled: Vec::new(),
            classes,
            min_samples: min_samples.max(1),
        }
    }

    fn add(&mut self, obs: &[Observation]) {
        let zero = crate::terrain::zero_class_index(&self.slope_edges_deg) as i32;
        for o in obs {
            let c = crate::terrain::slope_class(o.x.slope_deg, &self.slope_edges_deg);
            let Some(m) = self
                .moments
                .get_mut(o.x.land_cover)
                .and_then(|col| col.get_mut((c + zero) as usize))
            else {
                continue;
            };
            m.n += 1;
            m.sum += o.cost;
            m.sum_sq += o.cost * o.cost;
        }
        let rules = FillRules {
            extrapolate: true,
            fallback_cost: 1.0,
        };
        let none = vec![false; self.classes.len()];
        self.filled = self
            .moments
            .iter()
            .map(|col| {
                let known: Vec<Option<f64>> = col
                    .iter()
                    .map(|m| (m.n >= self.min_samples).then(|| m.sum / m.n as f64))
                    .collect();
                let filled = fill_column(&self.classes, &known, &none, false, rules);
                col.iter()
                    .zip(filled)
                    .map(|(m, (cost, _))| Prediction {
                        mean: cost,
                        sd: if m.n >= self.min_samples {
                            standard_error(m)
                        } else {
                            f64::NAN
                        },
                    })
                    .collect()
            })
            .collect();
    }
}

/// Sample sd of the costs / √n (0 for a single sample).
fn standard_error(m: &Moments) -> f64 {
    if m.n < 2 {
        return 0.0;
    }
    let n = m.n as f64;
    let mean = m.sum / n;
    let var = ((m.sum_sq - n * mean * mean) / (n - 1.0)).max(0.0);
    (var / n).sqrt()
}

impl CostModel for Linear {
    fn kind(&self) -> ModelKind {
        ModelKind::Linear
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        for col in &mut self.moments {
            col.fill(Moments::default());
        }
        self.add(obs);
        Ok(())
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        self.add(obs);
        Ok(())
    }

    fn memory_bytes(&self) -> usize {
        self.moments.iter().map(|c| c.len()).sum::<usize>()
            * (std::mem::size_of::<Moments>() + std::mem::size_of::<Prediction>())
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        let zero = crate::terrain::zero_class_index(&self.slope_edges_deg) as i32;
        let c = crate::terrain::slope_class(x.slope_deg, &self.slope_edges_deg);
        self.filled
            .get(x.land_cover)
            .and_then(|col| col.get((c + zero) as usize))
            .copied()
            .unwrap_or(Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            })
    }
}
