//! `locomap demo`: generate the demo world if it is missing, run its run config, then close
//! the survey loop (survey, simulated drive, second run; `locomap_sim::survey_loop`).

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
    /// Skip the survey loop (survey, simulated drive, second run) after the first run.
    #[arg(long)]
    no_survey: bool,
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
    let opts = a.run.options();
    let bars = crate::progress::RunBars::new(g.quiet, g.verbose);
    let s = locomap::run::run(&run_path, &opts, &bars)?;
    if a.no_survey {
        print_summary(&s, json, quiet && !json);
        return Ok(());
    }
    print_summary(&s, false, quiet);
    if !quiet {
        println!(
            "locomap demo: surveying what the platforms have not measured, driving the surveys, \
             running again ..."
        );
    }
    match locomap_sim::survey_loop::close_the_loop(&run_path, a.seed, &s, &opts, &bars)? {
        Some(after) => {
            if !quiet {
                for r in after.survey_loop.iter().flat_map(|l| &l.surveys) {
                    println!(
                        "  {:<10} survey: {} ({:.0} m planned, {} of {} target classes; driven \
                         {:.0} m, {} attempts marked)",
                        r.platform,
                        r.reason,
                        r.length_m,
                        r.targets_driven,
                        r.targets,
                        r.drive_m,
                        r.attempts
                    );
                }
            }
            print_summary(&after, json, quiet && !json);
        }
        None => {
            if !quiet {
                println!("locomap demo: every platform plans its routes on measured classes");
            }
            if json {
                print_summary(&s, json, false);
            }
        }
    }
    Ok(())
}
