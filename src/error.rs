//! The library's error type and the process exit codes the CLI maps it to.
//!
//! Every error names the file it came from and, where there is one, the place in it (line, row,
//! key, cell) and what was expected, so a user can fix the input without reading the code.

use std::path::{Path, PathBuf};

/// Exit codes of the `locomap` binary (documented in the README).
pub mod exit_code {
    /// Success.
    pub const OK: i32 = 0;
    /// Bad input: a file, a config or a flag is wrong.
    pub const BAD_INPUT: i32 = 1;
    /// Nothing to do or no result: no route exists, nothing matched.
    pub(crate) const NO_RESULT: i32 = 2;
    /// The command would need more memory than is available (or than `--max-memory` allows).
    pub(crate) const TOO_BIG: i32 = 3;
    /// Reading or writing failed for a reason outside the input (disk, permissions, GDAL).
    pub(crate) const IO: i32 = 4;
}

/// Everything that can go wrong in locomap.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config file could not be parsed or failed validation.
    #[error("{path}: {message}")]
    Config {
        /// The config file.
        path: PathBuf,
        /// What is wrong, with the line or key.
        message: String,
    },
    /// A data file (recording, raster, table, GeoJSON) is malformed or inconsistent.
    #[error("{path}: {location}: {message}")]
    Input {
        /// The data file.
        path: PathBuf,
        /// Where in it: row and column, band, cell.
        location: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A command-line value is wrong (the CLI's own checks; the library names what it was given
    /// by [`Error::Option`] or [`Error::Argument`]).
    #[error("{flag}: {message}")]
    Flag {
        /// The flag, e.g. `--from`.
        flag: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A point or list of files a library call was given is wrong, named by its role; the CLI
    /// names it by its flag (`--from`, `--routes NAME from`, `TILE`).
    #[error("{argument}: {message}")]
    Argument {
        /// Which of the call's arguments.
        argument: Argument,
        /// The value given, what is wrong and what was expected.
        message: String,
    },
    /// An option of a library call is out of range. `field` is the option's name in its
    /// options struct (`distance_weight`); the CLI names it by its flag (`--distance-weight`,
    /// the field with `-` for `_`).
    #[error("option `{field}`: {message}")]
    Option {
        /// The options struct's field, e.g. `distance_weight`.
        field: &'static str,
        /// The value given, what is wrong and what was expected.
        message: String,
    },
    /// The work would allocate more memory than is available: refused before it starts.
    #[error(
        "{what} needs about {} of memory, more than the {} {limit_source}; {way_out}",
        crate::bytes::human(*estimate),
        crate::bytes::human(*limit)
    )]
    TooBig {
        /// What would be allocated, e.g. "planning on map.tif (20000 × 20000 cells, 8 headings)".
        what: String,
        /// Estimated peak allocation [bytes].
        estimate: u64,
        /// The limit [bytes].
        limit: u64,
        /// Where the limit comes from: "available" or "allowed by --max-memory".
        limit_source: String,
        /// How to make it fit.
        way_out: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// GDAL reported an error while handling a file.
    #[error("{path}: GDAL: {source}")]
    Gdal {
        /// The file GDAL was handling.
        path: PathBuf,
        /// GDAL's error.
        #[source]
        source: gdal::errors::GdalError,
    },
    /// A computation had no result (no route, no data to work on).
    #[error("{0}")]
    NoResult(String),
    /// Invalid data that did not come from a file (an internal consistency check).
    #[error("{0}")]
    Invalid(String),
    /// Several platforms of a batch run failed: each platform's name and error, in the run's
    /// order (one failure is returned as itself).
    #[error("{} platforms failed:{}", .0.len(), platform_lines(.0))]
    Platforms(Vec<(String, Error)>),
}

/// A point (or the tiles) a library call was given, by its role in the call: what
/// [`Error::Argument`] and the notes on snapped points name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Argument {
    /// Where a route starts, or the sources of a surface costed from them (`--from`).
    From,
    /// Where a route ends, or the sources of a surface costed towards them (`--to`).
    To,
    /// One end of a named query of a routes file (`--routes`).
    QueryEnd {
        /// The query's name in the file.
        query: String,
        /// Its start (`true`) or its end.
        start: bool,
    },
    /// The tiles of a mosaic.
    Tiles,
}

impl std::fmt::Display for Argument {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Argument::From => f.write_str("start"),
            Argument::To => f.write_str("end"),
            Argument::QueryEnd { query, start } => {
                write!(
                    f,
                    "route `{query}` {}",
                    if *start { "start" } else { "end" }
                )
            }
            Argument::Tiles => f.write_str("tiles"),
        }
    }
}

/// One line per failed platform, its name first.
fn platform_lines(failures: &[(String, Error)]) -> String {
    failures
        .iter()
        .map(|(name, e)| format!("\n  {name}: {e}"))
        .collect()
}

impl Error {
    /// The exit code the CLI returns for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Config { .. }
            | Error::Input { .. }
            | Error::Flag { .. }
            | Error::Argument { .. }
            | Error::Option { .. }
            | Error::Invalid(_) => exit_code::BAD_INPUT,
            Error::NoResult(_) => exit_code::NO_RESULT,
            Error::TooBig { .. } => exit_code::TOO_BIG,
            Error::Io { .. } | Error::Gdal { .. } => exit_code::IO,
            // The first failure's code, so a script sees the same code as for one failure.
            Error::Platforms(failures) => failures
                .first()
                .map_or(exit_code::BAD_INPUT, |(_, e)| e.exit_code()),
        }
    }

    /// An option error for the options struct's field `field`.
    pub fn option(field: &'static str, message: impl Into<String>) -> Self {
        Error::Option {
            field,
            message: message.into(),
        }
    }

    /// A config error for `path`.
    pub fn config(path: &Path, message: impl Into<String>) -> Self {
        Error::Config {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// An input error for `path` at `location` (a row, a cell, a key).
    pub fn input(path: &Path, location: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Input {
            path: path.to_path_buf(),
            location: location.into(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// A GDAL error on `path`.
    pub fn gdal(path: &Path, source: gdal::errors::GdalError) -> Self {
        Error::Gdal {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
