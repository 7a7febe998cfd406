//! The `locomap` command line: parse, dispatch to the subcommand, print the error chain once,
//! exit with a documented code (0 ok, 1 bad input, 2 no result, 3 too big, 4 I/O). Each
//! subcommand lives in `commands/` with its flags and an `exec` that calls one library function.

#![warn(missing_docs)]

mod commands;
mod progress;

use clap::Parser;
use locomap::error::exit_code;
use std::process::ExitCode;

/// Terrain cost maps from a robot's own driving experience and earth-observation rasters.
#[derive(Parser)]
#[command(name = "locomap", version, about, long_about = None)]
struct Cli {
    #[command(flatten)]
    global: commands::Global,
    #[command(subcommand)]
    command: commands::Command,
}

fn main() -> ExitCode {
    // GDAL caches up to 5 % of RAM of raster blocks by default; locomap reads and writes block
    // by block, so a small cache keeps memory flat on large rasters (GDAL_CACHEMAX overrides).
    if std::env::var_os("GDAL_CACHEMAX").is_none() {
        let _ = gdal::config::set_config_option("GDAL_CACHEMAX", "256");
    }
    // Usage errors exit 1 like every other bad input (clap's own code, 2, is "no result" here);
    // --help and --version print and exit 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit_code::BAD_INPUT as u8
            } else {
                exit_code::OK as u8
            });
        }
    };
    match cli.command.exec(&cli.global) {
        Ok(()) => ExitCode::from(exit_code::OK as u8),
        Err(e) => {
            print_error(&e);
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// The error, then each cause that adds something the message does not already say. An option
/// the library names by its field is named by its flag: the field with `-` for `_` (every
/// command's flags are its options' fields).
fn print_error(e: &locomap::Error) {
    let message = message_of(e);
    eprintln!("locomap: error: {message}");
    let mut src = std::error::Error::source(e);
    while let Some(s) = src {
        let cause = s.to_string();
        if !message.contains(&cause) {
            eprintln!("  caused by: {cause}");
        }
        src = s.source();
    }
}

/// The error's message with what the library names by a field or role named by its flag (in
/// each failed platform of a batch too).
fn message_of(e: &locomap::Error) -> String {
    match e {
        locomap::Error::Option { field, message } => {
            format!("--{}: {message}", field.replace('_', "-"))
        }
        locomap::Error::Argument { argument, message } => {
            format!("{}: {message}", commands::flag_of(argument))
        }
        locomap::Error::Platforms(failures) => {
            let lines: String = failures
                .iter()
                .map(|(name, e)| format!("\n  {name}: {}", message_of(e)))
                .collect();
            format!("{} platforms failed:{lines}", failures.len())
        }
        e => e.to_string(),
    }
}
