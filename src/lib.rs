//! locomap: terrain cost maps from a robot's own driving experience and earth-observation
//! rasters (after Eder et al. 2023, "Traversability analysis for off-road environments using
//! locomotion experiments and earth observation data").
//!
//! Stages (see `docs/method.md`): recordings → features → cleaning → terrain classes →
//! hold-out → bins and cost table → filling → validation → layered cost maps → planning →
//! comparison with expert paths → report. Each stage is a module taking typed data.
//!
//! # The public surface
//!
//! What the `locomap` CLI, the simulator (`locomap-sim`) and the benches call; every other item
//! is `pub(crate)` (docs/architecture.md, "What is public"). A new command's library side goes
//! into [`ops`]; a new item starts `pub(crate)`.
//!
//! - Entry points: [`ops`] (one function per subcommand, its options struct validated, the
//!   same functions the batch run calls), [`run`] (`locomap run`/`demo`), [`pipeline`] (one
//!   platform through the stages), with [`config`] (the TOML configs and the options' enums),
//!   [`error`] ([`Error`], [`Argument`] and the exit codes) and [`progress`] (the trait a caller
//!   draws progress through).
//! - What they take and give: [`recording`], [`features`], [`sample`], [`table`], [`models`],
//!   [`validate`], [`costmap`], [`plan`], [`survey`], [`site`], [`summary`] and [`report`] (the
//!   simulator draws its site previews with it).
//! - Small kernels both packages share: [`grid`], [`heading`], [`terrain`] (gradients, slope
//!   classes), [`io`] (rasters, tables, paths), [`geo_crs`], [`stats`], [`bytes`].
//!
//! Cleaning and memory budgets are internal (`clean`, `memory`): the stages call them.

#![warn(missing_docs)]

pub mod bytes;
pub(crate) mod clean;
pub mod config;
pub mod costmap;
pub mod error;
pub mod features;
pub mod geo_crs;
pub mod grid;
pub mod heading;
pub mod io;
pub(crate) mod memory;
pub mod models;
pub mod ops;
pub mod pipeline;
pub mod plan;
pub mod progress;
pub mod recording;
pub mod report;
pub mod run;
pub mod sample;
pub mod site;
pub mod stats;
pub mod summary;
pub mod survey;
pub mod table;
pub mod terrain;
pub mod validate;

pub use error::{Argument, Error, Result};
