//! `locomap models`: every learned cost model benchmarked on one platform's training samples
//! ([`crate::models::benchmark`]), written beside the platform's outputs.

use crate::error::Result;
use crate::models::{ModelKind, benchmark};
use crate::pipeline;
use std::path::{Path, PathBuf};

/// What [`models`] computed and where it wrote it.
pub struct ModelsReport {
    /// The folder written.
    pub dir: PathBuf,
    /// The scores.
    pub benchmark: benchmark::Benchmark,
    /// Training observations the models learned from.
    pub observations: usize,
}

/// Builds the platform's table as `locomap table` does, then benchmarks `kinds` on its training
/// samples (held-out validation segments excluded) and writes `models*.csv` and `models.png`
/// into `out` (default `<output>/<platform>/models`).
pub fn models(
    config: &Path,
    platform: &str,
    out: Option<&Path>,
    kinds: &[ModelKind],
) -> Result<ModelsReport> {
    let (run, _, t) = super::table::platform_table_of(config, platform)?;
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => run.output_dirs(None).0.join(platform).join("models"),
    };
    let (benchmark, observations) = benchmark_table(&t, &dir, kinds)?;
    Ok(ModelsReport {
        dir,
        benchmark,
        observations,
    })
}

/// Benchmarks `kinds` on a built table's training samples and writes the files and figure
/// into `dir`; returns the scores and the number of observations.
pub(crate) fn benchmark_table(
    t: &pipeline::PlatformTable,
    dir: &Path,
    kinds: &[ModelKind],
) -> Result<(benchmark::Benchmark, usize)> {
    let platform = &t.table.platform;
    let (Some(scaling), Some(cost_fn)) = (&t.table.scaling, &t.table.model) else {
        return Err(crate::Error::Invalid(format!(
            "{platform}: the table has no feature scaling or cost function to cost samples with"
        )));
    };
    let codes: Vec<u8> = t.table.land_covers.iter().map(|l| l.code).collect();
    let obs = crate::models::observations(&t.samples, &codes, scaling, cost_fn);
    let b = benchmark::run(&t.table, &obs, kinds)?;
    benchmark::write_files(dir, &b, &t.table)?;
    crate::report::models_png::write_models_png(&dir.join("models.png"), platform, &b)?;
    Ok((b, obs.len()))
}
