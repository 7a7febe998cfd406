//! `locomap models`: the learned cost models benchmarked on one platform's samples
//! (leave-one-class-out error, the correctness ratio R, R as the drives are added).

use super::Global;
use locomap::Error;
use locomap::models::ModelKind;
use std::path::PathBuf;

/// Flags of `locomap models`.
#[derive(clap::Args)]
pub struct Args {
    /// Run config naming the site, the platform config and its recordings.
    #[arg(long)]
    config: PathBuf,
    /// Platform name in the run config.
    #[arg(long)]
    platform: String,
    /// Output folder (default: <output>/<platform>/models of the run config).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Models to benchmark, comma-separated (default: all: linear,gp,bcm).
    #[arg(long, value_delimiter = ',')]
    models: Vec<ModelKind>,
}

/// Runs the benchmark, writes its files and prints one line per model.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let kinds = if a.models.is_empty() {
        ModelKind::ALL.to_vec()
    } else {
        a.models
    };
    let r = locomap::ops::models::models(&a.config, &a.platform, a.out.as_deref(), &kinds)?;
    if !g.quiet {
        let b = &r.benchmark;
        println!(
            "{}: {} training samples, {} measured classes held out one at a time ({} descriptors)",
            a.platform,
            r.observations,
            b.scores.first().map_or(0, |s| s.classes),
            b.scores.first().map_or(0, |s| s.descriptors)
        );
        for (s, t) in b.scores.iter().zip(&b.timings) {
            println!(
                "  {:<7} leave-one-class-out MAE {:.3}, RMSE {:.3}; R {:.3}; fit {:.2} s, update \
                 {:.3} ms/sample, {:.1} MiB",
                s.model.as_str(),
                s.mae,
                s.rmse,
                s.correctness_ratio,
                t.fit_s,
                1e3 * t.update_s_per_sample,
                t.memory_bytes as f64 / (1 << 20) as f64
            );
        }
        println!("{}: written to {}", a.platform, r.dir.display());
    }
    Ok(())
}
