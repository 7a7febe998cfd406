//! `locomap survey`: a drive that measures what a platform has not measured yet.

use super::Global;
use locomap::Error;
use locomap::ops::survey::{SurveyJob, survey_files};
use std::path::PathBuf;

/// Flags of `locomap survey`.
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
    /// Start X,Y (in the site's CRS, or in --crs).
    #[arg(long, allow_hyphen_values = true)]
    from: String,
    /// End X,Y (default: back to the start).
    #[arg(long, allow_hyphen_values = true)]
    to: Option<String>,
    /// CRS of --from/--to, e.g. EPSG:4326 (then X = lon, Y = lat); default the site's.
    #[arg(long)]
    crs: Option<String>,
    /// Largest route length [m].
    #[arg(long, allow_hyphen_values = true)]
    budget_m: f64,
    /// A class with fewer samples is a target (default: the table's min_samples, ε).
    #[arg(long)]
    min_samples: Option<usize>,
    /// Output route (.geojson).
    #[arg(long)]
    out: PathBuf,
}

/// Plans the survey, writes its files and prints what it covers.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let plan = survey_files(&SurveyJob {
        config: &a.config,
        platform: &a.platform,
        run_out: a.run_out.as_deref(),
        from: super::parse_xy("--from", &a.from)?,
        to: a
            .to
            .as_deref()
            .map(|t| super::parse_xy("--to", t))
            .transpose()?,
        crs: a.crs.as_deref(),
        budget_m: a.budget_m,
        min_samples: a.min_samples,
        out: &a.out,
    })?;
    if !g.quiet {
        let covered = plan.covered();
        println!(
            "survey of {}: {:.0} m of {:.0} m, {} of {} target classes ({:.0} % of their map \
             weight); {} without a stretch long enough, {} with no way there, {} classes excluded",
            a.platform,
            plan.length_m,
            plan.budget_m,
            covered.len(),
            plan.targets.len(),
            100.0 * plan.covered_share(),
            plan.without_stretch.len(),
            plan.unreachable.len(),
            plan.excluded.len()
        );
        for t in covered {
            let tg = &plan.targets[t];
            println!(
                "  {:<4} slope class {:>2}: {} samples, {} more needed, {:.2} % of the map",
                tg.abbr,
                tg.slope_class,
                tg.n,
                tg.needed,
                100.0 * tg.weight
            );
        }
        println!("  wrote {}", a.out.display());
    }
    Ok(())
}
