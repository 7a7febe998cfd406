//! Reading one recording: its streams (tables or a bag), what they take in memory, features,
//! interventions, and the classes of its "attempted" marks.

use super::*;

/// Where a recording's GNSS and IMU streams are.
#[derive(Debug, Clone)]
pub enum Streams<'a> {
    /// A GNSS and an IMU table (CSV or Parquet).
    Tables {
        /// GNSS file.
        gnss: &'a Path,
        /// IMU file.
        imu: &'a Path,
    },
    /// A ROS bag and its topics.
    Bag {
        /// The bag (file or ROS 2 bag folder).
        path: &'a Path,
        /// Which topics.
        topics: BagTopics,
    },
}

/// Bytes a recording's streams are expected to take in memory at their peak while read and
/// featurised, from the files' sizes: decoded f64 columns take about 1.9 × a CSV file, 3.5 × a
/// Parquet file (zstd) and 2 × a bag (docs/performance.md, "Large inputs"). Sizes that cannot
/// be read count 0 (the reader names the file).
pub fn streams_bytes(s: &Streams) -> u64 {
    match s {
        Streams::Tables { gnss, imu } => table_bytes(gnss) + table_bytes(imu),
        Streams::Bag { path, .. } => 2 * file_bytes(path),
    }
}

/// Bytes one platform of a run is expected to hold while it runs: its recordings' streams plus
/// 16 MiB for the samples, the table and the map's blocks (the demo run, two platforms in
/// flight: 327 MiB estimated with the run's base, 244 MiB measured; docs/performance.md,
/// "Many platforms").
pub(crate) fn platform_bytes(
    run: &crate::config::RunConfig,
    p: &crate::config::RunPlatform,
) -> u64 {
    let streams: u64 = p
        .recordings
        .iter()
        .map(|r| match (&r.bag, &r.gnss, &r.imu) {
            (Some(b), _, _) => 2 * file_bytes(&run.resolve(b)),
            (None, Some(g), Some(i)) => table_bytes(&run.resolve(g)) + table_bytes(&run.resolve(i)),
            _ => 0,
        })
        .sum();
    streams + (16 << 20)
}

/// Size of a file, or of every file in a folder (a ROS 2 bag); 0 when unreadable.
fn file_bytes(p: &Path) -> u64 {
    match std::fs::metadata(p) {
        Ok(m) if m.is_dir() => std::fs::read_dir(p)
            .map(|d| d.flatten().map(|e| file_bytes(&e.path())).sum())
            .unwrap_or(0),
        Ok(m) => m.len(),
        Err(_) => 0,
    }
}

/// What a CSV or Parquet table's decoded columns take (see [`streams_bytes`]).
fn table_bytes(p: &Path) -> u64 {
    let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
    let factor = if matches!(ext, "parquet" | "pq") {
        3.5
    } else {
        1.8
    };
    (file_bytes(p) as f64 * factor) as u64
}

/// The files of one recording.
#[derive(Debug, Clone)]
pub(crate) struct RecordingFiles<'a> {
    /// The GNSS and IMU streams.
    pub streams: Streams<'a>,
    /// Operator-intervention file.
    pub interventions: Option<&'a Path>,
    /// Units and column names (of tables).
    pub options: ReadOptions,
}

/// Reads a recording's GNSS and IMU streams, with what a bag's reader noticed (None for tables).
pub(crate) fn read_streams(
    files: &RecordingFiles,
    gap_periods: f64,
) -> Result<(recording::Gnss, recording::Imu, Option<BagReport>)> {
    let (gnss, mut imu, report) = match &files.streams {
        Streams::Tables { gnss, imu } => (
            recording::read_gnss(gnss, &files.options, gap_periods)?,
            recording::read_imu(imu, &files.options, gap_periods)?,
            None,
        ),
        Streams::Bag { path, topics } => {
            let bag = recording::bag::Bag::open(path)?;
            let s = recording::bag::read(&bag, topics, gap_periods)?;
            (s.gnss, s.imu, Some(s.report))
        }
    };
    imu.to_body(files.options.imu_axes)?;
    Ok((gnss, imu, report))
}

/// Samples of one recording before the GMM filter (gaps and interventions marked).
#[derive(Debug, Clone)]
pub struct RecordingSamples {
    /// One sample per grid time.
    pub samples: Vec<Sample>,
    /// What the GNSS reader saw.
    pub gnss: StreamStats,
    /// What the IMU reader saw.
    pub imu: StreamStats,
    /// What the bag reader noticed (recordings from a bag).
    pub bag: Option<BagReport>,
    /// Intervention intervals read.
    pub interventions: usize,
    /// CRS of the sample positions.
    pub epsg: u32,
}

/// Refuses an IMU whose nominal rate cannot resolve the SAL band: below twice the band's upper
/// edge (Nyquist), the band's upper part is not in the spectrum at all and SAL measures whatever
/// is left. Only when smoothness is computed by SAL (SPARC picks its own cut-off). Under the
/// paper's method the band is the paper's (20–35 Hz, so ≥ 70 Hz): the way out of a lower band
/// is not offered there, as it would no longer be the paper's feature.
pub fn check_imu_rate(imu: &recording::Imu, platform: &PlatformConfig) -> Result<()> {
    let cfg = &platform.features;
    let rate = 1.0 / imu.stats.period_s;
    let [lo, hi] = cfg.sal_band_hz;
    let sal = cfg.enabled.contains(&FeatureName::Smoothness)
        && cfg.smoothness_method == SmoothnessMethod::Sal;
    if sal && rate < 2.0 * hi {
        return Err(crate::Error::input(
            &imu.path,
            "column `t`",
            format!(
                "the IMU runs at {rate:.1} Hz (median step {:.4} s), too slow for the SAL band \
                 {lo}–{hi} Hz: it needs at least {:.0} Hz (twice the band's upper edge). {}",
                imu.stats.period_s,
                2.0 * hi,
                if platform.method == crate::config::Method::Paper {
                    "The paper's band needs this rate: record faster; a lower band \
                     (features.sal_band_hz) is only possible without the paper's method \
                     (--paper, method = \"paper\"), and is then a deviation from the paper"
                        .to_string()
                } else {
                    format!(
                        "Record faster, or set features.sal_band_hz below {:.1} Hz in the \
                         platform config (a deviation from the paper's band, shown in the \
                         report and summary.json)",
                        rate / 2.0
                    )
                }
            ),
        ));
    }
    Ok(())
}

/// Reads one recording, projects it into `epsg` (without one: the UTM zone of its first fix),
/// extracts features and masks interventions.
pub(crate) fn recording_samples(
    files: &RecordingFiles,
    platform: &PlatformConfig,
    epsg: Option<u32>,
    recording: usize,
) -> Result<RecordingSamples> {
    let gap = platform.window.gap_periods;
    let (gnss, imu, bag) = read_streams(files, gap)?;
    check_imu_rate(&imu, platform)?;
    if platform.features.velocity_estimator == crate::config::VelocityEstimator::Wheel
        && gnss.wheel_speed_mps.is_none()
    {
        return Err(crate::Error::input(
            &gnss.path,
            "wheel speed",
            "features.velocity_estimator = \"wheel\" needs the wheels' speed: a \
             `wheel_speed_mps` column, or a bag's nav_msgs/Odometry topic named as \
             velocity_topic (--velocity-topic); this recording has none",
        ));
    }
    recording::check_overlap(&gnss, &imu)?;
    let epsg = epsg.unwrap_or_else(|| crate::geo_crs::utm_epsg(gnss.lon[0], gnss.lat[0]));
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
        platform.window.before_s(),
        platform.window.after_s(),
    );
    if platform.extra_cleaning()
        && platform.table.drop_implausible_speed
        && platform.platform.max_speed_mps > 0.0
    {
        clean::mask_implausible_speed(&mut samples, platform.platform.max_speed_mps);
    }
    Ok(RecordingSamples {
        samples,
        gnss: gnss.stats,
        imu: imu.stats,
        bag,
        interventions: interventions.len(),
        epsg,
    })
}

/// Reads recording `i` of a run config's platform entry (features, interventions masked) and
/// the classes of its "attempted but not traversable" marks.
pub(crate) fn read_recording(
    run: &crate::config::RunConfig,
    rec: &crate::config::RecordingEntry,
    i: usize,
    platform: &PlatformConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    site: &crate::config::SiteConfig,
) -> Result<(RecordingSamples, Vec<(u8, i32)>)> {
    let epsg = rasters.dem.raster.grid.epsg;
    let resolved = |p: &Option<std::path::PathBuf>| p.as_ref().map(|p| run.resolve(p));
    let (gnss, imu, bag) = (resolved(&rec.gnss), resolved(&rec.imu), resolved(&rec.bag));
    let interventions = rec.interventions.as_ref().map(|p| run.resolve(p));
    let streams = match (&bag, &gnss, &imu) {
        (Some(path), _, _) => Streams::Bag {
            path,
            topics: BagTopics {
                gnss: rec.gnss_topic.clone(),
                imu: rec.imu_topic.clone(),
                velocity: rec.velocity_topic.clone(),
            },
        },
        (None, Some(gnss), Some(imu)) => Streams::Tables { gnss, imu },
        _ => {
            return Err(crate::Error::Invalid(format!(
                "recording {:?}: needs a bag or gnss and imu files",
                rec.name
            )));
        }
    };
    let files = RecordingFiles {
        streams,
        interventions: interventions.as_deref(),
        options: ReadOptions::from_entry(rec),
    };
    let r = recording_samples(&files, platform, Some(epsg), i)?;
    let marks = match &rec.attempts {
        Some(a) => {
            let edges = &platform.table.slope_edges_deg;
            let classes = crate::terrain::raster::SlopeClassing {
                edges,
                mode: platform.table.slope_mode,
            };
            attempted_classes(&run.resolve(a), epsg, rasters, &classes, site)?
        }
        None => Vec::new(),
    };
    Ok((r, marks))
}
