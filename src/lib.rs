//! locomap: terrain cost maps from a robot's own driving experience and earth-observation
//! rasters (after Eder et al. 2023, "Traversability analysis for off-road environments using
//! locomotion experiments and earth observation data").
//!
//! Stages (see `docs/method.md`): recordings → features → cleaning → terrain classes →
//! hold-out → bins and cost table → filling → validation → layered cost maps → planning →
//! comparison with expert paths → report. Each stage is a module taking typed data.

#![warn(missing_docs)]

pub mod bytes;
pub mod clean;
pub mod config;
pub mod costmap;
pub mod error;
pub mod features;
pub mod geo_crs;
pub mod grid;
pub mod heading;
pub mod io;
pub mod memory;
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

pub use error::{Error, Result};
