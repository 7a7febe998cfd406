//! `locomap validate`: a platform's table scored on held-out path segments (paper Table 7).

use super::Global;
use locomap::Error;
use locomap::ops::table::{TableOutputs, table_or_validation};
use std::path::PathBuf;

/// Flags of `locomap validate`.
#[derive(clap::Args)]
pub struct Args {
    /// Run config naming the site, the platform config and its recordings.
    #[arg(long)]
    config: PathBuf,
    /// Platform name in the run config.
    #[arg(long)]
    platform: String,
    /// Output folder (default: the run config's cost_tables/<platform>).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Validates, writes the files and prints the combined errors.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let r = table_or_validation(
        &a.config,
        &a.platform,
        a.out.as_deref(),
        TableOutputs::Validation,
        None,
    )?;
    let Some(v) = r.validation else {
        return Ok(());
    };
    if !g.quiet {
        let platform = &a.platform;
        let c = locomap::validate::combined(&v.scores);
        let (m, sd) = locomap::stats::finite_mean_and_sample_sd(
            v.repeats.iter().map(|r| r.error_vs_predicted),
        );
        println!(
            "{platform}: {} held-out segments, combined error (length-weighted, paper) {:.1} % of \
             C_p ({:.1} % of C_a; ratio of sums {:.1} %); over {} hold-outs {:.1} ± {:.1} % of C_p; \
             {} segments at cost 1 throughout; written to {}",
            v.scores.len(),
            100.0 * c.vs_predicted,
            100.0 * c.vs_actual,
            100.0 * c.sums_vs_predicted,
            v.repeats.len(),
            100.0 * m,
            100.0 * sd,
            c.both_cost_1,
            r.dir.display()
        );
        for u in &v.unmatched {
            println!("{platform}: no stretch of the drive matches \"{u}\"");
        }
    }
    Ok(())
}
