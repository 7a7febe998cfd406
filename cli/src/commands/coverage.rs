//! `locomap coverage`: what a platform's drives measured, and where its map rests on nothing.

use super::Global;
use locomap::Error;
use locomap::survey::Basis;
use std::path::PathBuf;

/// Flags of `locomap coverage`.
#[derive(clap::Args)]
pub struct Args {
    /// Run config (its `locomap run` must have finished: the table and the map are read).
    #[arg(long)]
    config: PathBuf,
    /// Platform name in the run config.
    #[arg(long)]
    platform: String,
    /// The folder the run wrote into, when it was given `run --out DIR` (default: the run
    /// config's `output` and `cost_tables`).
    #[arg(long)]
    run_out: Option<PathBuf>,
    /// Output folder (default: the platform's output folder).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Computes the coverage, writes its files and prints the shares.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let f = locomap::ops::survey::run_platform_files(&a.config, &a.platform, a.run_out.as_deref())?;
    let dir = a.out.unwrap_or_else(|| f.out_dir.clone());
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let cov = locomap::ops::survey::write_coverage(
        &f.site,
        None,
        &f.table,
        f.platform.map.headings,
        &dir,
    )?;
    if !g.quiet {
        let below = cov
            .classes
            .iter()
            .filter(|c| c.basis != Basis::Blocked && c.n < cov.min_samples)
            .count();
        println!(
            "coverage of {}: {} classes, {below} with fewer than {} samples",
            cov.platform,
            cov.classes.len(),
            cov.min_samples
        );
        let shares: Vec<String> = Basis::ALL
            .iter()
            .map(|&b| format!("{} {:.1} %", b.as_str(), cov.pct(b)))
            .collect();
        println!("  the map's cell-headings rest on: {}", shares.join(", "));
        println!(
            "  wrote coverage.csv, coverage.tif, coverage.png in {}",
            dir.display()
        );
    }
    Ok(())
}
