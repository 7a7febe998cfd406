//! One platform through the stages, and the pieces the CLI subcommands share. Files are read
//! here and in `recording`; every stage below works on typed data.

use crate::clean::{self, SensorFilter};
use crate::config::{FeatureName, PlatformConfig, SmoothnessMethod};
use crate::error::Result;
use crate::features::{self, Track};
use crate::io::table::{TableColumn, write_table};
use crate::recording::{self, ReadOptions, StreamStats};
use crate::sample::{DropReason, Sample, drop_counts};
use std::path::Path;

/// The files of one recording.
#[derive(Debug, Clone)]
pub struct RecordingFiles<'a> {
    pub gnss: &'a Path,
    pub imu: &'a Path,
    pub interventions: Option<&'a Path>,
    pub options: ReadOptions,
}

/// Samples of one recording before the GMM filter (gaps and interventions marked).
#[derive(Debug, Clone)]
pub struct RecordingSamples {
    pub samples: Vec<Sample>,
    pub gnss: StreamStats,
    pub imu: StreamStats,
    pub interventions: usize,
}

/// Reads one recording, projects it into `epsg`, extracts features and masks interventions.
pub fn recording_samples(
    files: &RecordingFiles,
    platform: &PlatformConfig,
    epsg: u32,
    recording: usize,
) -> Result<RecordingSamples> {
    let gap = platform.window.gap_periods;
    let gnss = recording::read_gnss(files.gnss, &files.options, gap)?;
    let imu = recording::read_imu(files.imu, &files.options, gap)?;
    recording::check_overlap(&gnss, &imu)?;
    let track = Track::from_gnss(&gnss, epsg)?;
    let mut samples = features::extract(
        &track,
        &imu,
        &platform.window,
        &platform.features,
        recording,
    );
    let interventions = match files.interventions {
        Some(p) => recording::read_interventions(p, &files.options)?,
        None => Vec::new(),
    };
    clean::mask_interventions(
        &mut samples,
        recording,
        &interventions,
        platform.window.before_s,
        platform.window.after_s,
    );
    Ok(RecordingSamples {
        samples,
        gnss: gnss.stats,
        imu: imu.stats,
        interventions: interventions.len(),
    })
}

/// The EPSG code of the UTM zone of a GNSS file's first fix.
pub fn utm_of_first_fix(gnss: &Path, options: &ReadOptions) -> Result<u32> {
    let cols = recording::read_numeric_columns(
        gnss,
        &[
            options
                .columns
                .get("lat")
                .map(String::as_str)
                .unwrap_or("lat"),
            options
                .columns
                .get("lon")
                .map(String::as_str)
                .unwrap_or("lon"),
        ],
        &[],
    )?;
    Ok(crate::geo_crs::utm_epsg(
        cols.required[1][0],
        cols.required[0][0],
    ))
}

/// The GMM filter over pooled samples (all recordings of a platform).
pub fn filter_outliers(
    samples: &mut [Sample],
    platform: &PlatformConfig,
) -> Result<Vec<SensorFilter>> {
    clean::gmm_filter(samples, &platform.features.enabled, &platform.gmm)
}

/// Writes samples (`t, x, y, heading_deg, speed_mps, sal|sparc, stability, dropped`, plus
/// `recording` when there are several) as CSV or Parquet.
pub fn write_samples(path: &Path, samples: &[Sample], platform: &PlatformConfig) -> Result<()> {
    let col = |f: fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let smooth_name = match platform.features.smoothness_method {
        SmoothnessMethod::Sal => "sal",
        SmoothnessMethod::Sparc => "sparc",
    };
    let mut cols = Vec::new();
    if samples.iter().any(|s| s.recording != 0) {
        cols.push(TableColumn::int(
            "recording",
            samples.iter().map(|s| s.recording as i64).collect(),
        ));
    }
    cols.extend([
        TableColumn::f64("t", col(|s| s.t), 3),
        TableColumn::f64("x", col(|s| s.x), 3),
        TableColumn::f64("y", col(|s| s.y), 3),
        TableColumn::f64("heading_deg", col(|s| s.heading_deg), 2),
        TableColumn::f64("speed_mps", col(|s| s.value(FeatureName::Velocity)), 4),
        TableColumn::f64(smooth_name, col(|s| s.value(FeatureName::Smoothness)), 5),
        TableColumn::f64("stability", col(|s| s.value(FeatureName::Stability)), 6),
        TableColumn::text(
            "dropped",
            samples
                .iter()
                .map(|s| s.dropped.map(DropReason::as_str).unwrap_or("").to_string())
                .collect(),
        ),
    ]);
    write_table(path, &cols)
}

/// "kept K of N samples; dropped: gap 3, intervention 12, ..." for summary lines.
pub fn summary_line(samples: &[Sample]) -> String {
    let (kept, by) = drop_counts(samples);
    let dropped: Vec<String> = by
        .iter()
        .map(|(r, n)| format!("{} {n}", r.as_str()))
        .collect();
    format!(
        "kept {kept} of {} samples; dropped: {}",
        samples.len(),
        if dropped.is_empty() {
            "none".to_string()
        } else {
            dropped.join(", ")
        }
    )
}
