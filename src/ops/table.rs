//! `locomap table` and `locomap table fill`: a platform's cost table built from a run config's
//! recordings (or, for `validate`, its validation), and a hand-edited long table filled.

use crate::config::{RunConfig, SiteConfig, paper};
use crate::error::{Error, Result};
use crate::pipeline::{self, PlatformTable, Validation};
use crate::table::{self, CostTable, FillRules, LandCover};
use std::path::{Path, PathBuf};

/// What `table` and `validate` write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableOutputs {
    /// The cost-table files and their figures.
    Table,
    /// The validation files and their figures.
    Validation,
}

/// What [`table_or_validation`] built.
pub struct TableReport {
    /// The folder written.
    pub dir: PathBuf,
    /// The platform's table and what it was built from.
    pub table: PlatformTable,
    /// The validation, when it was asked for.
    pub validation: Option<Validation>,
}

/// The run config at `config`, its site, and the table of its platform `platform` (recordings
/// read, cleaned and classified once, the validation segments held out).
pub fn platform_table_of(
    config: &Path,
    platform: &str,
) -> Result<(RunConfig, SiteConfig, PlatformTable)> {
    platform_table_frozen(config, platform, None)
}

/// [`platform_table_of`], cleaned by the frozen cleaning of the table in `frozen` (its
/// `table_state.json`: GMM mixtures and hold-out) when given.
pub(crate) fn platform_table_frozen(
    config: &Path,
    platform: &str,
    frozen: Option<&Path>,
) -> Result<(RunConfig, SiteConfig, PlatformTable)> {
    let state = frozen.map(super::update::read_state).transpose()?;
    let run = RunConfig::load(config)?;
    pipeline::find_platform(&run, platform)?;
    let site = SiteConfig::load(&run.resolve(&run.site))?;
    let mut rasters = crate::terrain::raster::SiteRasters::open(&site)?;
    let data =
        pipeline::platform_samples_with(&run, &site, &mut rasters, platform, state.as_ref())?;
    let t = pipeline::platform_table(data, &site)?;
    Ok((run, site, t))
}

/// Reads, cleans and classifies a platform's recordings once, builds its table, and writes the
/// table files or the validation files into `out` (default: the run config's
/// `cost_tables/<platform>`).
pub fn table_or_validation(
    config: &Path,
    platform: &str,
    out: Option<&Path>,
    what: TableOutputs,
    frozen: Option<&Path>,
) -> Result<TableReport> {
    let (run, site, t) = platform_table_frozen(config, platform, frozen)?;
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => run.resolve(&run.cost_tables).join(platform),
    };
    let validation = match what {
        TableOutputs::Table => {
            pipeline::write_table_files(&dir, &t)?;
            crate::report::figures::write_table_figures(
                &dir,
                &t.table,
                &t.data.samples,
                t.data.epsg,
            )?;
            None
        }
        TableOutputs::Validation => {
            let v = pipeline::validate_platform(&t, &site, &|| {})?;
            pipeline::write_validation_files(&dir, &v)?;
            crate::report::figures::write_validation_figures(&dir, &t.table.platform, &v.scores)?;
            Some(v)
        }
    };
    Ok(TableReport {
        dir,
        table: t,
        validation,
    })
}

/// Fills the unknown cells of a hand-edited long table by the table rules and writes it as
/// `cost_table.csv` columns. Land covers come from the site's legend (blocked ones cost 1) or,
/// without a site, from the file; slope edges from the file's min/max columns or the paper's.
pub fn fill_table(
    input: &Path,
    out: &Path,
    site: Option<&Path>,
    rules: FillRules,
) -> Result<CostTable> {
    if !(0.0..=1.0).contains(&rules.fallback_cost) {
        return Err(Error::Option {
            field: "fallback",
            message: format!("{} is outside [0, 1]", rules.fallback_cost),
        });
    }
    let legend: Option<Vec<LandCover>> = match site {
        Some(s) => Some(
            SiteConfig::load(s)?
                .legend
                .iter()
                .map(LandCover::from)
                .collect(),
        ),
        None => None,
    };
    let partial = table::io::read_partial(input, legend.as_deref(), &paper::SLOPE_EDGES_DEG)?;
    let land_covers = legend.unwrap_or_else(|| partial.land_covers.clone());
    let filled = table::fill_partial(
        &land_covers,
        &partial.slope_edges_deg,
        &partial.known,
        &partial.attempted,
        rules,
    );
    table::io::write_cost_table_csv(out, &filled)?;
    Ok(filled)
}
