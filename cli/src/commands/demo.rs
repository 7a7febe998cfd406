//! `locomap demo`: generate the demo world if it is missing, then run its run config.

use super::Global;
use super::run::{RunArgs, print_summary};
use locomap::Error;
use std::path::PathBuf;

/// Flags of `locomap demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder holding the demo world (the repository root by default).
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Seed of the world if it has to be generated.
    #[arg(long, default_value_t = 42)]
    seed: u64,
    #[command(flatten)]
    run: RunArgs,
}

/// Completes the world, runs `demo.toml` and prints the summary.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let json = a.run.json;
    let quiet = g.quiet || json;
    let root = &a.root;
    let missing = locomap_sim::expected_files(root)
        .iter()
        .any(|p| !p.is_file());
    if missing {
        if !quiet {
            println!(
                "locomap demo: generating the demo world in {} (seed {}) ...",
                root.display(),
                a.seed
            );
        }
        let s = locomap_sim::simulate(root, a.seed, true)?;
        if !quiet {
            super::simulate::print_world(root, &s);
        }
    } else if !quiet {
        println!(
            "locomap demo: the demo world in {} is complete",
            root.display()
        );
    }
    let run_path = root.join("demo.toml");
    if !quiet {
        println!("locomap demo: running {} ...", run_path.display());
    }
    let s = locomap::run::run(&run_path, &a.run.options(g))?;
    print_summary(&s, json, quiet && !json);
    Ok(())
}
