//! `locomap features`: one recording read, its features extracted, masked and GMM-filtered,
//! its samples written.

use crate::config::{PlatformConfig, SiteConfig};
use crate::error::Result;
use crate::pipeline::{self, RecordingSamples};
use crate::recording::ReadOptions;
use std::path::Path;

/// The inputs of `locomap features`.
pub struct FeaturesJob<'a> {
    /// The GNSS and IMU streams (two tables or a bag).
    pub streams: pipeline::Streams<'a>,
    /// Operator interventions.
    pub interventions: Option<&'a Path>,
    /// Platform config (the method's defaults without one).
    pub platform: Option<&'a Path>,
    /// Site config whose CRS the positions are projected into (else the first fix's UTM zone).
    pub site: Option<&'a Path>,
    /// Units and column names.
    pub options: ReadOptions,
    /// Output samples (.csv or .parquet).
    pub out: &'a Path,
    /// Refuse recordings expected to need more bytes than this (default: what is available).
    pub max_memory: Option<u64>,
}

/// Reads, extracts, masks and GMM-filters one recording and writes its samples; `step` is told
/// what is being done (for a spinner). A recording expected to need more memory than there is
/// is refused first (exit 3), not read until an allocation fails.
pub fn features(job: FeaturesJob, step: &dyn Fn(&str)) -> Result<RecordingSamples> {
    crate::memory::check(
        "reading the recording".into(),
        pipeline::streams_bytes(&job.streams),
        job.max_memory,
        "split the recording into shorter files (by time), or run where more memory is free",
    )?;
    let platform = match job.platform {
        Some(p) => PlatformConfig::effective(p, None)?,
        None => PlatformConfig::generic(),
    };
    let epsg = match job.site {
        Some(s) => {
            let site = SiteConfig::load(s)?;
            Some(crate::io::geotiff::open_projected(&site.dem_path())?.1.epsg)
        }
        None => None,
    };
    let files = pipeline::RecordingFiles {
        streams: job.streams,
        interventions: job.interventions,
        options: job.options,
    };
    step("features: reading the recording");
    let mut rec = pipeline::recording_samples(&files, &platform, epsg, 0)?;
    step("features: cleaning");
    pipeline::filter_outliers(&mut rec.samples, &platform)?;
    pipeline::write_samples(job.out, &rec.samples, &platform)?;
    Ok(rec)
}
