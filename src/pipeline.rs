//! One platform through the stages, and the pieces the CLI subcommands share. Files are read
//! here and in `recording`; every stage below works on typed data.

use crate::clean::{self, SensorFilter};
use crate::config::{FeatureName, PlatformConfig, SmoothnessMethod};
use crate::error::Result;
use crate::features::{self, Track};
use crate::io::table::{TableColumn, write_table};
use crate::recording::bag::{BagReport, BagTopics};
use crate::recording::{self, ReadOptions, StreamStats};
use crate::sample::{DropReason, Sample, drop_counts};
use std::path::Path;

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
pub fn platform_bytes(run: &crate::config::RunConfig, p: &crate::config::RunPlatform) -> u64 {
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
pub struct RecordingFiles<'a> {
    /// The GNSS and IMU streams.
    pub streams: Streams<'a>,
    /// Operator-intervention file.
    pub interventions: Option<&'a Path>,
    /// Units and column names (of tables).
    pub options: ReadOptions,
}

/// Reads a recording's GNSS and IMU streams, with what a bag's reader noticed (None for tables).
pub fn read_streams(
    files: &RecordingFiles,
    gap_periods: f64,
) -> Result<(recording::Gnss, recording::Imu, Option<BagReport>)> {
    match &files.streams {
        Streams::Tables { gnss, imu } => Ok((
            recording::read_gnss(gnss, &files.options, gap_periods)?,
            recording::read_imu(imu, &files.options, gap_periods)?,
            None,
        )),
        Streams::Bag { path, topics } => {
            let bag = recording::bag::Bag::open(path)?;
            let s = recording::bag::read(&bag, topics, gap_periods)?;
            Ok((s.gnss, s.imu, Some(s.report)))
        }
    }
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
/// is left. Only when smoothness is computed by SAL (SPARC picks its own cut-off).
pub fn check_imu_rate(imu: &recording::Imu, cfg: &crate::config::FeatureConfig) -> Result<()> {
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
                 {lo}–{hi} Hz: it needs at least {:.0} Hz (twice the band's upper edge). Record \
                 faster, or set features.sal_band_hz below {:.1} Hz in the platform config",
                imu.stats.period_s,
                2.0 * hi,
                rate / 2.0
            ),
        ));
    }
    Ok(())
}

/// Reads one recording, projects it into `epsg` (without one: the UTM zone of its first fix),
/// extracts features and masks interventions.
pub fn recording_samples(
    files: &RecordingFiles,
    platform: &PlatformConfig,
    epsg: Option<u32>,
    recording: usize,
) -> Result<RecordingSamples> {
    let gap = platform.window.gap_periods;
    let (gnss, imu, bag) = read_streams(files, gap)?;
    check_imu_rate(&imu, &platform.features)?;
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

/// The GMM filter over pooled samples (all recordings of a platform).
pub fn filter_outliers(
    samples: &mut [Sample],
    platform: &PlatformConfig,
) -> Result<Vec<SensorFilter>> {
    clean::gmm_filter(samples, &platform.features.enabled, &platform.gmm)
}

/// Writes samples (`t, x, y, heading_deg, turn_deg, speed_mps, sal|sparc, stability, dropped`, plus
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
        TableColumn::f64("turn_deg", col(|s| s.turn_deg), 2),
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

/// A platform's pooled samples after cleaning and terrain classification.
pub struct PlatformSamples {
    /// The platform config.
    pub platform: PlatformConfig,
    /// Every recording's samples, pooled, cleaned and classified.
    pub samples: Vec<Sample>,
    /// Per recording: its name and samples before pooling.
    pub recordings: Vec<(String, RecordingSamples)>,
    /// The fitted GMM filter of each sensor.
    pub filters: Vec<SensorFilter>,
    /// How many samples were classified, off the rasters or on nodata.
    pub classify: crate::terrain::raster::ClassifyReport,
    /// Classes marked "attempted but not traversable" (land-cover code, slope class).
    pub attempted: std::collections::BTreeSet<(u8, i32)>,
    /// SHA-256 of the platform and site configs and the recording names.
    pub config_hash: String,
    /// The platform and site config files, as read.
    pub files: ConfigFiles,
    /// The cleaning of an earlier table, when the samples were cleaned by it.
    pub frozen: Option<crate::table::state::FrozenCleaning>,
    /// CRS of the sample positions (the site's).
    pub epsg: u32,
    /// Land cover under each `stationary` sample that turned (sample index → code): the
    /// turn-in-place windows the turn-cost estimator uses (they have no heading, so no class).
    pub in_place_land_covers: std::collections::BTreeMap<usize, u8>,
}

/// The platform `name` of a run config, or an error listing the ones it has.
pub fn find_platform<'a>(
    run: &'a crate::config::RunConfig,
    name: &str,
) -> Result<&'a crate::config::RunPlatform> {
    run.platforms
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| crate::Error::Flag {
            flag: "--platform".into(),
            message: format!(
                "`{name}` is not in the run config (have: {})",
                run.platforms
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })
}

/// Reads, cleans and classifies every recording of `name` in a run config.
pub fn platform_samples(
    run: &crate::config::RunConfig,
    site: &crate::config::SiteConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    name: &str,
) -> Result<PlatformSamples> {
    platform_samples_with(run, site, rasters, name, None)
}

/// [`platform_samples`], with the cleaning of an earlier table (`frozen`: its GMM mixtures
/// instead of a fresh fit; [`platform_table`] then holds out its segments) when given.
pub fn platform_samples_with(
    run: &crate::config::RunConfig,
    site: &crate::config::SiteConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    name: &str,
    frozen: Option<&crate::table::state::TableState>,
) -> Result<PlatformSamples> {
    let entry = find_platform(run, name)?;
    let config_path = run.resolve(&entry.config);
    let loaded = PlatformConfig::load(&config_path)?;
    let method = run.method.unwrap_or(loaded.method);
    let platform = loaded.with_method(method);
    let epsg = rasters.dem.grid.epsg;
    let files = ConfigFiles::read(&config_path, &run.resolve(&run.site))?;
    let mut samples = Vec::new();
    let mut recordings = Vec::new();
    let mut attempted = std::collections::BTreeSet::new();
    for (i, rec) in entry.recordings.iter().enumerate() {
        let (r, marks) = read_recording(run, rec, i, &platform, rasters, site)?;
        samples.extend(r.samples.iter().cloned());
        attempted.extend(marks);
        recordings.push((rec.name.clone(), r));
    }
    let filters = match frozen {
        Some(state) => {
            let f = frozen_mixtures(state, &platform)?;
            clean::apply_mixtures(&mut samples, f, platform.gmm.density_threshold)
        }
        None => filter_outliers(&mut samples, &platform)?,
    };
    let classify = classify(&mut samples, &platform, rasters, site)?;
    let in_place_land_covers = in_place_land_covers(&samples, rasters, site)?;
    let names: Vec<&str> = recordings.iter().map(|(n, _)| n.as_str()).collect();
    Ok(PlatformSamples {
        config_hash: files.table_hash(method, &names),
        files,
        frozen: frozen.map(|s| s.cleaning.clone()),
        platform,
        in_place_land_covers,
        samples,
        recordings,
        filters,
        classify,
        attempted,
        epsg,
    })
}

/// The platform and site config files a table is built from, as read.
#[derive(Debug, Clone)]
pub struct ConfigFiles {
    /// The platform config's bytes.
    platform: Vec<u8>,
    /// The site config's bytes.
    site: Vec<u8>,
}

impl ConfigFiles {
    /// Reads both files.
    pub fn read(platform: &Path, site: &Path) -> Result<Self> {
        let read = |p: &Path| std::fs::read(p).map_err(|e| crate::Error::io(p, e));
        Ok(Self {
            platform: read(platform)?,
            site: read(site)?,
        })
    }

    /// SHA-256 of the platform config and of the site config, hex.
    pub fn sha256(&self) -> (String, String) {
        use sha2::Digest;
        (
            hex(&sha2::Sha256::digest(&self.platform)),
            hex(&sha2::Sha256::digest(&self.site)),
        )
    }

    /// A table's `config_hash`: SHA-256 of both files, the method (the same config file under
    /// another method is another table) and the recordings' names in order.
    pub fn table_hash(&self, method: crate::config::Method, names: &[&str]) -> String {
        use sha2::Digest;
        let mut hasher = sha2::Sha256::new();
        hasher.update(&self.platform);
        hasher.update(&self.site);
        hasher.update(method.as_str().as_bytes());
        for n in names {
            hasher.update(n.as_bytes());
        }
        hex(&hasher.finalize())
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Reads recording `i` of a run config's platform entry (features, interventions masked) and
/// the classes of its "attempted but not traversable" marks.
pub fn read_recording(
    run: &crate::config::RunConfig,
    rec: &crate::config::RecordingEntry,
    i: usize,
    platform: &PlatformConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    site: &crate::config::SiteConfig,
) -> Result<(RecordingSamples, Vec<(u8, i32)>)> {
    let epsg = rasters.dem.grid.epsg;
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

/// Terrain classes of the samples still kept (off the rasters, nodata and, with the extra
/// cleaning, mixed land cover dropped).
pub fn classify(
    samples: &mut [Sample],
    platform: &PlatformConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    site: &crate::config::SiteConfig,
) -> Result<crate::terrain::raster::ClassifyReport> {
    let classes = crate::terrain::raster::SlopeClassing {
        edges: &platform.table.slope_edges_deg,
        mode: platform.table.slope_mode,
    };
    crate::terrain::raster::classify_samples(
        samples,
        site,
        rasters,
        &classes,
        platform.extra_cleaning() && platform.table.drop_mixed_land_cover,
    )
}

/// A table state's GMM mixtures, checked against the platform's enabled features.
pub fn frozen_mixtures(
    state: &crate::table::state::TableState,
    platform: &PlatformConfig,
) -> Result<
    Vec<(
        crate::features::Sensor,
        Vec<FeatureName>,
        clean::GaussianMixture,
    )>,
> {
    let invalid =
        |m: String| crate::Error::Invalid(format!("{}: {m}", crate::table::state::STATE_FILE));
    if platform.gmm.enabled == state.cleaning.gmm.is_empty() {
        return Err(invalid(format!(
            "the frozen cleaning has {} GMM mixture(s) but the platform config has the GMM \
             filter {}",
            state.cleaning.gmm.len(),
            if platform.gmm.enabled { "on" } else { "off" }
        )));
    }
    state
        .cleaning
        .gmm
        .iter()
        .map(|f| {
            let bad = !f
                .features
                .iter()
                .all(|x| platform.features.enabled.contains(x));
            if bad || f.features.len() != f.mixture.scaling.len() {
                return Err(invalid(format!(
                    "the {:?} mixture is over {:?}, not the platform's enabled features",
                    f.sensor, f.features
                )));
            }
            let m = clean::GaussianMixture::from_parts(&f.mixture).map_err(invalid)?;
            Ok((f.sensor, f.features.clone(), m))
        })
        .collect()
}

/// The land cover under every `stationary` sample that turned at least
/// [`crate::table::turns::TURNING_DEG`] (a turn in place), by sample index; off the rasters, on
/// nodata or outside the legend it has none.
pub fn in_place_land_covers(
    samples: &[Sample],
    rasters: &mut crate::terrain::raster::SiteRasters,
    site: &crate::config::SiteConfig,
) -> Result<std::collections::BTreeMap<usize, u8>> {
    let mut out = std::collections::BTreeMap::new();
    for (i, s) in samples.iter().enumerate() {
        if s.dropped != Some(DropReason::Stationary)
            || s.turn_deg.is_nan()
            || s.turn_deg.abs() < crate::table::turns::TURNING_DEG
        {
            continue;
        }
        let Some((c, r)) = rasters.land_cover.grid.cell_of(s.x, s.y) else {
            continue;
        };
        if let Some(code) = rasters
            .land_cover
            .get(c, r)?
            .filter(|&c| site.by_code(c).is_some())
        {
            out.insert(i, code);
        }
    }
    Ok(out)
}

/// The windows the turn-cost estimator sees: the table's samples (kept or held out, classified)
/// and the turn-in-place ones, each with its own cost (Eq. 6 on its normalised features).
pub fn turn_windows(
    samples: &[Sample],
    data: &PlatformSamples,
    table: &crate::table::CostTable,
) -> Vec<crate::table::turns::TurnWindow> {
    use crate::table::state::TurnRecord;
    let (Some(scaling), Some(model)) = (&table.scaling, &table.model) else {
        return Vec::new();
    };
    let window = &data.platform.window;
    let duration_s = window.before_s() + window.after_s();
    samples
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let in_place = data.in_place_land_covers.get(&i).copied();
            TurnRecord::of(s, in_place, &table.features)
        })
        .map(|r| r.window(scaling, model, table, duration_s))
        .collect()
}

/// Terrain classes of "attempted but not traversable" marks (CSV: t, lat, lon, heading_deg
/// [, note]); marks off the rasters are skipped.
pub fn attempted_classes(
    path: &Path,
    epsg: u32,
    rasters: &mut crate::terrain::raster::SiteRasters,
    classes: &crate::terrain::raster::SlopeClassing,
    site: &crate::config::SiteConfig,
) -> Result<Vec<(u8, i32)>> {
    let cols = crate::io::columns::read_numeric_columns(path, &["lat", "lon", "heading_deg"], &[])?
        .required;
    let lon_lat: Vec<(f64, f64)> = cols[1]
        .iter()
        .copied()
        .zip(cols[0].iter().copied())
        .collect();
    let xy = crate::geo_crs::wgs84_to(epsg, &lon_lat).map_err(|e| crate::Error::gdal(path, e))?;
    let mut out = Vec::new();
    for (k, &(x, y)) in xy.iter().enumerate() {
        if let Ok(t) = rasters.class_at(x, y, cols[2][k], classes, site)? {
            out.push((t.land_cover, t.slope_class));
        }
    }
    Ok(out)
}

/// A platform's cost table and what it was built from.
pub struct PlatformTable {
    /// The samples and configs the table was built from.
    pub data: PlatformSamples,
    /// The samples with the primary hold-out marked (`held_out`): what the table saw.
    pub samples: Vec<Sample>,
    /// The primary hold-out (seed `validation.seed`), scored by `locomap validate`.
    pub holdout: crate::validate::HoldOut,
    /// The bins of the training samples.
    pub bins: crate::table::Bins,
    /// The filled cost table.
    pub table: crate::table::CostTable,
}

/// What a table of platform `p` is built from besides its bins.
fn table_inputs<'a>(
    p: &'a PlatformConfig,
    land_covers: &'a [crate::table::LandCover],
    attempted: &'a std::collections::BTreeSet<(u8, i32)>,
    config_hash: String,
) -> crate::table::TableInputs<'a> {
    crate::table::TableInputs {
        platform: &p.platform.name,
        land_covers,
        slope_edges_deg: &p.table.slope_edges_deg,
        min_samples: p.table.min_samples,
        aggregate: p.table.aggregate,
        rules: crate::table::FillRules {
            extrapolate: p.table.extrapolate,
            fallback_cost: p.table.fallback_cost,
        },
        attempted,
        config_hash,
        slope_mode: p.table.slope_mode,
        method: p.method,
    }
}

/// Scaling → bins → cost → filled table from samples whose held-out ones are already marked.
pub fn table_from_samples(
    samples: &[Sample],
    data: &PlatformSamples,
    site: &crate::config::SiteConfig,
) -> Result<(crate::table::Bins, crate::table::CostTable)> {
    use crate::table::*;
    let p = &data.platform;
    let features = p.features.enabled.clone();
    let scaling = Scaling::fit(samples, &features)?;
    let model = CostFunction::from_config(&p.cost, &features)?;
    let bins = bin_samples(samples, &scaling, p.table.aggregate);
    let land_covers: Vec<LandCover> = site.legend.iter().map(LandCover::from).collect();
    let mut table = build_table(
        &bins,
        &scaling,
        &model,
        &table_inputs(p, &land_covers, &data.attempted, data.config_hash.clone()),
    );
    let codes: Vec<u8> = land_covers.iter().map(|l| l.code).collect();
    if p.table.fill_model != crate::models::ModelKind::Linear {
        let obs = crate::models::observations(samples, &codes, &scaling, &model);
        crate::models::fill::fill_with_model(&mut table, p.table.fill_model, &obs)?;
    }
    table.turn_costs = crate::table::turns::estimate(
        &turn_windows(samples, data, &table),
        &codes,
        p.table.min_samples,
    );
    Ok((bins, table))
}

/// The state `table update` continues from: the table's frozen cleaning and the sufficient
/// statistics of its training samples ([`crate::table::state`]).
pub fn table_state(t: &PlatformTable) -> crate::table::state::TableState {
    use crate::table::state::*;
    let data = &t.data;
    let (platform_sha, site_sha) = data.files.sha256();
    let names: Vec<String> = data.recordings.iter().map(|(n, _)| n.clone()).collect();
    let window = &data.platform.window;
    let mut state = TableState {
        version: STATE_VERSION,
        platform: t.table.platform.clone(),
        method: data.platform.method,
        platform_config_sha256: platform_sha,
        site_config_sha256: site_sha,
        epsg: data.epsg,
        window_s: window.before_s() + window.after_s(),
        features: t.table.features.clone(),
        cleaning: FrozenCleaning {
            gmm: data
                .filters
                .iter()
                .map(|f| FrozenFilter {
                    sensor: f.sensor,
                    features: f.features.clone(),
                    mixture: f.mixture.to_parts(),
                })
                .collect(),
            holdout: t
                .holdout
                .segments
                .iter()
                .map(|seg| {
                    let (first, last) = (
                        &data.samples[seg.samples[0]],
                        &data.samples[seg.samples[seg.samples.len() - 1]],
                    );
                    HeldOutSegment {
                        recording: names[first.recording].clone(),
                        description: seg.description,
                        t_first: first.t,
                        t_last: last.t,
                        samples: seg.samples.len(),
                        length_m: seg.length_m,
                    }
                })
                .collect(),
            unmatched: t.holdout.unmatched.clone(),
        },
        recordings: names,
        classes: Vec::new(),
        attempted: data.attempted.iter().copied().collect(),
        straight: Vec::new(),
        turning: Vec::new(),
    };
    state.add_samples(&t.samples, &data.in_place_land_covers);
    state
}

/// Why a platform's table cannot be updated from its state, if it cannot: median aggregation
/// and a learned `fill_model` need every sample (the message names the key).
pub fn updatable(p: &PlatformConfig) -> std::result::Result<(), String> {
    if p.table.aggregate == crate::config::Aggregate::Median {
        return Err(
            "[table] aggregate = \"median\": a median cannot be updated from the kept statistics \
             (count, mean, spread); rebuild the table from every recording with `locomap table`"
                .into(),
        );
    }
    if p.table.fill_model != crate::models::ModelKind::Linear {
        return Err(format!(
            "[table] fill_model = \"{}\": a learned model is fitted on every sample's cost, \
             which new drives rescale; rebuild the table from every recording with `locomap table`",
            p.table.fill_model.as_str()
        ));
    }
    Ok(())
}

/// The table of a state (after `table update` added drives to it): scaling, bins and turn
/// costs from the sufficient statistics, costed and filled by the same rules as
/// [`table_from_samples`]. Refuses what the statistics cannot give: median aggregation and a
/// learned `fill_model` (both need every sample).
pub fn table_from_state(
    state: &crate::table::state::TableState,
    p: &PlatformConfig,
    site: &crate::config::SiteConfig,
    config_hash: String,
) -> Result<(crate::table::Bins, crate::table::CostTable)> {
    use crate::table::*;
    updatable(p).map_err(crate::Error::Invalid)?;
    let features = p.features.enabled.clone();
    if features != state.features {
        return Err(crate::Error::Invalid(format!(
            "{}: the table has features {:?}, the platform config enables {:?}",
            state::STATE_FILE,
            state.features,
            features
        )));
    }
    let scaling = state.scaling()?;
    let model = CostFunction::from_config(&p.cost, &features)?;
    let bins = state.bins(&scaling);
    let land_covers: Vec<LandCover> = site.legend.iter().map(LandCover::from).collect();
    let attempted: std::collections::BTreeSet<(u8, i32)> =
        state.attempted.iter().copied().collect();
    let mut table = build_table(
        &bins,
        &scaling,
        &model,
        &table_inputs(p, &land_covers, &attempted, config_hash),
    );
    let windows: Vec<turns::TurnWindow> = state
        .turning
        .iter()
        .map(|r| r.window(&scaling, &model, &table, state.window_s))
        .collect();
    let codes: Vec<u8> = land_covers.iter().map(|l| l.code).collect();
    table.turn_costs = turns::estimate_from(
        &state.straight_speeds(),
        &windows,
        &codes,
        p.table.min_samples,
    );
    Ok((bins, table))
}

/// Holds out the primary validation segments, then builds the table from the rest.
pub fn platform_table(
    data: PlatformSamples,
    site: &crate::config::SiteConfig,
) -> Result<PlatformTable> {
    let p = &data.platform;
    let holdout = match &data.frozen {
        Some(f) => {
            let names: Vec<String> = data.recordings.iter().map(|(n, _)| n.clone()).collect();
            f.holdout_in(&data.samples, &names).map_err(|m| {
                crate::Error::Invalid(format!("{}: {m}", crate::table::state::STATE_FILE))
            })?
        }
        None => crate::validate::select_segments(
            &data.samples,
            &p.validation,
            site,
            p.window.period_s,
            p.validation.seed,
        ),
    };
    let mut samples = data.samples.clone();
    crate::validate::hold_out(&mut samples, &holdout);
    let (bins, table) = table_from_samples(&samples, &data, site)?;
    Ok(PlatformTable {
        data,
        samples,
        holdout,
        bins,
        table,
    })
}

/// The primary split's segment scores and the repeated hold-outs.
pub struct Validation {
    /// The primary split's segment scores.
    pub scores: Vec<crate::validate::SegmentScore>,
    /// Descriptions no stretch of the drive satisfied (primary split).
    pub unmatched: Vec<String>,
    /// One entry per hold-out; the first is the primary split.
    pub repeats: Vec<RepeatScore>,
}

/// One hold-out of the repeated validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepeatScore {
    /// Seed of the segment selection.
    pub seed: u64,
    /// Segments found.
    pub segments: usize,
    /// Combined error relative to C_a (fraction; the paper's length-weighted mean).
    pub error_vs_actual: f64,
    /// Combined error relative to C_p (fraction).
    pub error_vs_predicted: f64,
    /// Ratio of summed costs relative to C_p (fraction; an extra, not the paper's).
    pub sums_error_vs_predicted: f64,
}

/// Scores the published table on its hold-out, then repeats the hold-out with R seeds;
/// `tick` is called once per hold-out scored (for progress bars).
pub fn validate_platform(
    t: &PlatformTable,
    site: &crate::config::SiteConfig,
    tick: &(dyn Fn() + Sync),
) -> Result<Validation> {
    use crate::validate::*;
    use rayon::prelude::*;
    let cfg = &t.data.platform.validation;
    let scores = score(&t.samples, &t.holdout, &t.table, cfg);
    let c = combined(&scores);
    let mut repeats = vec![RepeatScore {
        seed: cfg.seed,
        segments: scores.len(),
        error_vs_actual: c.vs_actual,
        error_vs_predicted: c.vs_predicted,
        sums_error_vs_predicted: c.sums_vs_predicted,
    }];
    tick();
    let more: Vec<Result<RepeatScore>> = (1..cfg.repeats.max(1) as u64)
        .into_par_iter()
        .map(|r| {
            let seed = cfg.seed.wrapping_add(r);
            let h = select_segments(
                &t.data.samples,
                cfg,
                site,
                t.data.platform.window.period_s,
                seed,
            );
            let mut samples = t.data.samples.clone();
            hold_out(&mut samples, &h);
            let (_, table) = table_from_samples(&samples, &t.data, site)?;
            let s = score(&samples, &h, &table, cfg);
            let c = combined(&s);
            tick();
            Ok(RepeatScore {
                seed,
                segments: s.len(),
                error_vs_actual: c.vs_actual,
                error_vs_predicted: c.vs_predicted,
                sums_error_vs_predicted: c.sums_vs_predicted,
            })
        })
        .collect();
    for r in more {
        repeats.push(r?);
    }
    Ok(Validation {
        scores,
        unmatched: t
            .holdout
            .unmatched
            .iter()
            .map(|&k| cfg.segments[k].description.clone())
            .collect(),
        repeats,
    })
}

/// Writes `validation.csv` (one row per segment, the paper's combined row, then the
/// descriptions no stretch matched) and `validation_repeats.csv` (the figures are `report`'s).
pub fn write_validation_files(dir: &Path, v: &Validation) -> Result<()> {
    let pct = |x: f64| 100.0 * x;
    let nan = f64::NAN;
    let mut rows: Vec<ValidationRow> = v
        .scores
        .iter()
        .map(|s| ValidationRow {
            description: s.description.clone(),
            samples: s.n as i64,
            length_m: s.length_m,
            actual: s.actual,
            predicted: s.predicted,
            vs_actual_pct: pct(s.error_vs_actual()),
            vs_predicted_pct: pct(s.error_vs_predicted()),
            sums_vs_actual_pct: nan,
            sums_vs_predicted_pct: nan,
            both_cost_1: s.both_cost_1() as i64,
        })
        .collect();
    let c = crate::validate::combined(&v.scores);
    rows.push(ValidationRow {
        description: "all segments combined (length-weighted mean, paper Table 7)".into(),
        samples: v.scores.iter().map(|s| s.n as i64).sum(),
        length_m: v.scores.iter().map(|s| s.length_m).sum(),
        actual: v.scores.iter().map(|s| s.actual).sum(),
        predicted: v.scores.iter().map(|s| s.predicted).sum(),
        vs_actual_pct: pct(c.vs_actual),
        vs_predicted_pct: pct(c.vs_predicted),
        sums_vs_actual_pct: pct(c.sums_vs_actual),
        sums_vs_predicted_pct: pct(c.sums_vs_predicted),
        both_cost_1: c.both_cost_1 as i64,
    });
    for u in &v.unmatched {
        rows.push(ValidationRow {
            description: format!("{u} (no stretch matched)"),
            samples: 0,
            length_m: nan,
            actual: nan,
            predicted: nan,
            vs_actual_pct: nan,
            vs_predicted_pct: nan,
            sums_vs_actual_pct: nan,
            sums_vs_predicted_pct: nan,
            both_cost_1: 0,
        });
    }
    let f = |get: fn(&ValidationRow) -> f64| rows.iter().map(get).collect::<Vec<f64>>();
    let i = |get: fn(&ValidationRow) -> i64| rows.iter().map(get).collect::<Vec<i64>>();
    write_table(
        &dir.join("validation.csv"),
        &[
            TableColumn::text(
                "description",
                rows.iter().map(|r| r.description.clone()).collect(),
            ),
            TableColumn::int("samples", i(|r| r.samples)),
            TableColumn::f64("length_m", f(|r| r.length_m), 1),
            TableColumn::f64("cost_actual", f(|r| r.actual), 3),
            TableColumn::f64("cost_predicted", f(|r| r.predicted), 3),
            TableColumn::f64("error_vs_actual_pct", f(|r| r.vs_actual_pct), 2),
            TableColumn::f64("error_vs_predicted_pct", f(|r| r.vs_predicted_pct), 2),
            TableColumn::f64("sums_error_vs_actual_pct", f(|r| r.sums_vs_actual_pct), 2),
            TableColumn::f64(
                "sums_error_vs_predicted_pct",
                f(|r| r.sums_vs_predicted_pct),
                2,
            ),
            TableColumn::int("both_cost_1", i(|r| r.both_cost_1)),
        ],
    )?;
    let r = &v.repeats;
    write_table(
        &dir.join("validation_repeats.csv"),
        &[
            TableColumn::int("repeat", (0..r.len() as i64).collect()),
            TableColumn::int("seed", r.iter().map(|x| x.seed as i64).collect()),
            TableColumn::int("segments", r.iter().map(|x| x.segments as i64).collect()),
            TableColumn::f64(
                "error_vs_actual_pct",
                r.iter().map(|x| pct(x.error_vs_actual)).collect(),
                2,
            ),
            TableColumn::f64(
                "error_vs_predicted_pct",
                r.iter().map(|x| pct(x.error_vs_predicted)).collect(),
                2,
            ),
            TableColumn::f64(
                "sums_error_vs_predicted_pct",
                r.iter().map(|x| pct(x.sums_error_vs_predicted)).collect(),
                2,
            ),
        ],
    )?;
    Ok(())
}

/// One row of `validation.csv`.
struct ValidationRow {
    description: String,
    samples: i64,
    length_m: f64,
    actual: f64,
    predicted: f64,
    vs_actual_pct: f64,
    vs_predicted_pct: f64,
    sums_vs_actual_pct: f64,
    sums_vs_predicted_pct: f64,
    both_cost_1: i64,
}

/// Writes a platform's table files and the state `table update` continues from into `dir`
/// (the figures are `report`'s).
pub fn write_table_files(dir: &Path, t: &PlatformTable) -> Result<()> {
    write_table_and_state(dir, &t.table, &t.bins, &table_state(t))
}

/// Writes a table's files (features.csv, cost_table.csv/.json/.md, turn_costs.csv) and its
/// state (table_state.json) into `dir`.
pub fn write_table_and_state(
    dir: &Path,
    table: &crate::table::CostTable,
    bins: &crate::table::Bins,
    state: &crate::table::state::TableState,
) -> Result<()> {
    use crate::table::io::*;
    write_features_csv(&dir.join("features.csv"), table, bins)?;
    write_cost_table_csv(&dir.join("cost_table.csv"), table)?;
    write_cost_table_json(&dir.join("cost_table.json"), table)?;
    write_turn_costs_csv(&dir.join("turn_costs.csv"), table)?;
    crate::io::write_atomic(
        &dir.join("cost_table.md"),
        cost_table_markdown(table).as_bytes(),
    )?;
    let json = serde_json::to_vec(state)
        .map_err(|e| crate::Error::Invalid(format!("table state: {e}")))?;
    crate::io::write_atomic(&dir.join(crate::table::state::STATE_FILE), &json)
}
