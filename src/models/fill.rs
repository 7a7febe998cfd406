//! Filling a table's classes without ε samples with a learned model (`[table] fill_model`):
//! every class the ordinal filling interpolated, extrapolated or left to the fallback gets the
//! model's prediction at the middle of the class's slope range ([`super::class_slope_deg`]),
//! clamped to [0, 1], with provenance `predicted:<model>` and the model's sd; measured classes
//! keep their cost and get the standard error of their samples' mean cost. Blocked land covers,
//! "attempted but not traversable" marks and land covers without any measured class are left
//! as they are: a model that never saw a land cover can only return its prior there.

use super::{CostModel, Descriptor, ModelKind, Observation};
use crate::error::Result;
use crate::table::{CostTable, Provenance};

/// Fills `table` with `kind` fitted on `obs` (the table's own training observations). The
/// `linear` model is the table's own filling and changes nothing.
pub(crate) fn fill_with_model(
    table: &mut CostTable,
    kind: ModelKind,
    obs: &[Observation],
) -> Result<()> {
    if kind == ModelKind::Linear {
        return Ok(());
    }
    let mut model = kind.build(
        table.land_covers.len(),
        &table.slope_edges_deg,
        table.min_samples,
    );
    model.fit(obs)?;
    fill_from(table, model.as_ref(), obs);
    Ok(())
}

/// Fills `table` from a fitted `model` (see the module header).
pub(crate) fn fill_from(table: &mut CostTable, model: &dyn CostModel, obs: &[Observation]) {
    let k = table.slope_classes.len();
    for (lc_index, lc) in table.land_covers.iter().enumerate() {
        let column = &mut table.cells[lc_index * k..(lc_index + 1) * k];
        let has_measured = column.iter().any(|c| c.provenance.is_measured());
        for cell in column.iter_mut() {
            if cell.provenance.is_measured() {
                cell.cost_sd = Some(standard_error(
                    obs,
                    lc_index,
                    cell.slope_class,
                    &table.slope_edges_deg,
                ));
            } else if cell.provenance.is_filled() && has_measured && !lc.blocked {
                let p = model.predict(&Descriptor {
                    land_cover: lc_index,
                    slope_deg: super::class_slope_deg(&table.slope_edges_deg, cell.slope_class),
                });
                if p.mean.is_finite() {
                    cell.cost = p.mean.clamp(0.0, 1.0);
                    cell.provenance = Provenance::Predicted(model.kind());
                    cell.cost_sd = Some(p.sd);
                }
            }
        }
    }
}

/// Sample sd of the costs of one class's observations / √n (0 below two samples).
pub(crate) fn standard_error(
    obs: &[Observation],
    land_cover: usize,
    slope_class: i32,
    edges: &[f64],
) -> f64 {
    let costs: Vec<f64> = obs
        .iter()
        .filter(|o| {
            o.x.land_cover == land_cover
                && crate::terrain::slope_class(o.x.slope_deg, edges) == slope_class
        })
        .map(|o| o.cost)
        .collect();
    if costs.len() < 2 {
        return 0.0;
    }
    let (_, sd) = crate::stats::finite_mean_and_sample_sd(costs.iter().copied());
    sd / (costs.len() as f64).sqrt()
}
