//! The figures a platform's table and validation files come with, drawn from the stages' data:
//! `cost_table.png` (Table 6), `velocity.png` (Fig. 5) and `validation_<k>.png` (Figs. 7–8).

use crate::error::Result;
use crate::sample::Sample;
use crate::table::CostTable;
use crate::validate::SegmentScore;
use std::path::Path;

/// Writes `cost_table.png` and `velocity.png` into `dir`; `epsg` is the samples' CRS.
pub fn write_table_figures(
    dir: &Path,
    table: &CostTable,
    samples: &[Sample],
    epsg: u32,
) -> Result<()> {
    super::table_png::write_cost_table_png(&dir.join("cost_table.png"), table)?;
    super::velocity_png::write_velocity_png(
        &dir.join("velocity.png"),
        samples,
        &format!("{}: velocity", table.platform),
        epsg,
    )
}

/// Writes one `validation_<k>.png` per scored segment (k from 1) into `dir`.
pub(crate) fn write_validation_figures(
    dir: &Path,
    platform: &str,
    scores: &[SegmentScore],
) -> Result<()> {
    for (k, s) in scores.iter().enumerate() {
        super::validation_png::write_segment_png(
            &dir.join(format!("validation_{}.png", k + 1)),
            platform,
            s,
        )?;
    }
    Ok(())
}
