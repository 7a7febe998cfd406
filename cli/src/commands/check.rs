//! `locomap check`: load configs the way the commands that use them do, without running.

use super::Global;
use locomap::Error;
use std::path::PathBuf;

/// Flags of `locomap check`.
#[derive(clap::Args)]
pub struct Args {
    /// Config files to check; the kind is told by the file name (site.toml, platforms/*.toml, else run).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// Checks each file, stopping at the first bad one.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    for f in &a.files {
        locomap::config::check_file(f)?;
        if !g.quiet {
            println!("{}: ok", f.display());
        }
    }
    Ok(())
}
