//! Comparing a recovered table with a simulator's ground truth (`truth.csv`: expected raw
//! features per class): the truth is normalised with the table's own scaling and costed with its
//! own model, so the difference is the estimation error alone.

use super::{CostTable, Provenance};
use crate::config::FeatureName;
use crate::error::{Error, Result};
use std::path::Path;

/// One class: recovered and true cost.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthCell {
    /// Land-cover code.
    pub land_cover: u8,
    /// Slope class.
    pub slope_class: i32,
    /// Provenance in the recovered table.
    pub provenance: Provenance,
    /// Recovered cost.
    pub cost: f64,
    /// True cost (1 where the platform cannot traverse the class).
    pub true_cost: f64,
    /// Whether the simulator lets the platform cross this class.
    pub traversable: bool,
}

/// Mean absolute errors by kind of cell.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthComparison {
    /// Every class present in both.
    pub cells: Vec<TruthCell>,
    /// Over measured classes the platform can traverse.
    pub measured_mae: f64,
    /// Measured classes compared.
    pub measured_n: usize,
    /// Over interpolated and extrapolated classes it can traverse.
    pub filled_mae: f64,
    /// Filled classes compared.
    pub filled_n: usize,
}

/// Reads `truth.csv` and compares it with `table`.
///
/// Long: reading the truth file and matching it cell by cell share the per-row messages.
pub fn compare_with_truth(table: &CostTable, truth: &Path) -> Result<TruthComparison> {
    let (scaling, model) = match (&table.scaling, &table.model) {
        (Some(s), Some(m)) => (s, m),
        _ => {
            return Err(Error::Invalid(
                "a filled hand-made table has no scaling to compare with truth".into(),
            ));
        }
    };
    let raw_cols = table.features.iter().map(|f| match f {
        FeatureName::Velocity => "speed_mps",
        FeatureName::Smoothness => "sal",
        FeatureName::Stability => "stability",
    });
    let names: Vec<&str> = ["land_cover", "slope_class", "traversable"]
        .into_iter()
        .chain(raw_cols)
        .collect();
    // One read: the raw feature columns follow the three key columns.
    let (text, _) = crate::io::columns::read_text_columns(truth, &names, &[])?;
    let raw_text = &text[3..];
    let mut cells = Vec::new();
    for r in 0..text[0].len() {
        let Some(lc) = table.land_covers.iter().find(|l| l.abbr == text[0][r]) else {
            continue;
        };
        let Ok(class) = text[1][r].parse::<i32>() else {
            return Err(Error::input(
                truth,
                format!("row {} (line {}), column `slope_class`", r + 1, r + 2),
                format!("`{}` is not an integer slope class", text[1][r]),
            ));
        };
        let Some(cell) = table.cell(lc.code, class) else {
            continue;
        };
        let traversable = text[2][r] == "true";
        let true_cost = if traversable {
            let mut l = Vec::with_capacity(table.features.len());
            for ((f, col), name) in table.features.iter().zip(raw_text).zip(&names[3..]) {
                let v = col[r].parse::<f64>().ok().filter(|v| v.is_finite());
                let Some(v) = v else {
                    return Err(Error::input(
                        truth,
                        format!("row {} (line {}), column `{name}`", r + 1, r + 2),
                        format!(
                            "`{}` is not a number (a traversable class needs its raw features)",
                            col[r]
                        ),
                    ));
                };
                l.push(scaling.normalise(*f, v));
            }
            model.cost(&l)
        } else {
            1.0
        };
        cells.push(TruthCell {
            land_cover: lc.code,
            slope_class: class,
            provenance: cell.provenance,
            cost: cell.cost,
            true_cost,
            traversable,
        });
    }
    let mae = |pred: &dyn Fn(&TruthCell) -> bool| {
        let e: Vec<f64> = cells
            .iter()
            .filter(|c| c.traversable && pred(c))
            .map(|c| (c.cost - c.true_cost).abs())
            .collect();
        (
            if e.is_empty() {
                f64::NAN
            } else {
                e.iter().sum::<f64>() / e.len() as f64
            },
            e.len(),
        )
    };
    let (measured_mae, measured_n) = mae(&|c| c.provenance.is_measured());
    let (filled_mae, filled_n) = mae(&|c| {
        matches!(
            c.provenance,
            Provenance::Interpolated | Provenance::Extrapolated
        )
    });
    Ok(TruthComparison {
        cells,
        measured_mae,
        measured_n,
        filled_mae,
        filled_n,
    })
}
