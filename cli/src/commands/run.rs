//! `locomap run`: every platform of a run config through every stage, and the report.

use super::Global;
use locomap::Error;
use locomap::summary::RunSummary;
use std::path::PathBuf;

/// Flags of `locomap run`.
#[derive(clap::Args)]
pub struct Args {
    /// Run config (see docs/formats.md).
    #[arg(long)]
    config: PathBuf,
    /// Run only this platform: its cost-table and output folders (with platform_summary.json),
    /// no report; platforms run as separate jobs this way, then `--report-only` joins them.
    #[arg(long, conflicts_with_all = ["report_only", "list_platforms"])]
    platform: Option<String>,
    /// Run nothing: print the names of the run config's platforms, one per line, in the
    /// config's order (array task K of deploy/slurm-platforms.sbatch runs line K).
    #[arg(long, conflicts_with = "report_only")]
    list_platforms: bool,
    /// Run no platform: write the report and summary.json from the finished platform folders.
    #[arg(long)]
    report_only: bool,
    #[command(flatten)]
    run: RunArgs,
}

/// The flags `run` and `demo` share.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Write every output under this folder (<out>/<platform>/, <out>/cost_tables/) instead of
    /// the run config's output and cost_tables.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the run summary as JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Run at most N platforms at a time (default: all; lower it when memory is short).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
    /// Refuse (exit 3) when the run is expected to need more memory than this, e.g. 8G or 500M
    /// (default: the memory available).
    #[arg(long, value_parser = super::parse_memory)]
    max_memory: Option<u64>,
    /// Build every table by the paper's configuration exactly (two features, w = (1, 0.5),
    /// ρ = 0.95, G = 1, λ = 0.01, ε = 6, T = 1 s, no extra cleaning), whatever the configs say.
    #[arg(long)]
    paper: bool,
    /// Also benchmark the learned cost models on every platform (<platform>/models/, as
    /// `locomap models`; minutes per platform), shown in the report.
    #[arg(long)]
    models: bool,
}

impl RunArgs {
    /// The library's run options from these flags.
    pub fn options(self) -> locomap::run::RunOptions {
        locomap::run::RunOptions {
            out: self.out,
            jobs: self.jobs.map(usize::from),
            method: self.paper.then_some(locomap::config::Method::Paper),
            survey_loop: None,
            max_memory: self.max_memory,
            platform: None,
            report_only: false,
            models: self.models,
        }
    }
}

/// Runs the config and prints the summary.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    if a.list_platforms {
        let cfg = locomap::config::RunConfig::load(&a.config)?;
        for p in &cfg.platforms {
            println!("{}", p.name);
        }
        return Ok(());
    }
    let json = a.run.json;
    let opts = locomap::run::RunOptions {
        platform: a.platform,
        report_only: a.report_only,
        ..a.run.options()
    };
    let bars = crate::progress::RunBars::new(g.quiet, g.verbose);
    let s = locomap::run::run(&a.config, &opts, &bars)?;
    print_summary(&s, json, g.quiet);
    Ok(())
}

/// The summary as JSON, or as the end-of-run table unless quiet.
pub fn print_summary(s: &RunSummary, json: bool, quiet: bool) {
    if !quiet {
        for p in &s.platforms {
            for w in &p.warnings {
                eprintln!("locomap: warning: {}: {w}", p.name);
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(s).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
        );
    } else if !quiet {
        print!("{}", locomap::summary::summary_table(s));
    }
}
