//! The library side of each subcommand, one file per command (`cli/src/commands/<name>.rs`
//! maps its flags onto the options here): each takes its inputs and options, runs its stage and
//! writes its files. The batch run (`crate::run`) calls the same functions for the same files
//! (maps through [`map::write_map`], routes with [`plan::route_properties`]), so a command and
//! the run cannot drift apart.

pub mod compare;
pub mod costdist;
pub mod features;
pub mod ingest;
pub mod map;
pub mod models;
pub mod mosaic;
pub mod no_route;
pub mod plan;
pub mod plan_batch;
pub mod survey;
pub mod table;
pub mod terrain;
pub mod update;

use crate::error::{Error, Result};

/// A rayon pool of `threads` workers (the stages that take `--threads`).
pub(crate) fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("a pool of {threads} threads: {e}")))
}
