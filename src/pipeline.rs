//! One platform through the stages, and the pieces the CLI subcommands share. Files are read
//! here and in `recording`; every stage below works on typed data. `pipeline/reading.rs` reads one
//! recording, `state.rs` builds and rebuilds a table's state for `table update`,
//! `validation.rs` scores a table on its hold-outs.

mod reading;
mod state;
mod validation;

use crate::clean::{self, SensorFilter};
use crate::config::{FeatureName, PlatformConfig, SmoothnessMethod};
use crate::error::Result;
use crate::features::{self, Track};
use crate::io::table::{TableColumn, write_table};
use crate::recording::bag::{BagReport, BagTopics};
use crate::recording::{self, ReadOptions, StreamStats};
use crate::sample::{DropReason, Sample, drop_counts};
use std::path::Path;

pub use reading::*;
pub use state::*;
pub use validation::*;

/// The GMM filter over pooled samples (all recordings of a platform).
pub(crate) fn filter_outliers(
    samples: &mut [Sample],
    platform: &PlatformConfig,
) -> Result<Vec<SensorFilter>> {
    clean::gmm_filter(samples, &platform.features.enabled, &platform.gmm)
}

/// Writes samples (`t, x, y, heading_deg, turn_deg, speed_mps, sal|sparc, stability, dropped`, plus
/// `recording` when there are several) as CSV or Parquet.
pub(crate) fn write_samples(
    path: &Path,
    samples: &[Sample],
    platform: &PlatformConfig,
) -> Result<()> {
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
pub(crate) fn find_platform<'a>(
    run: &'a crate::config::RunConfig,
    name: &str,
) -> Result<&'a crate::config::RunPlatform> {
    run.platforms
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| crate::Error::Option {
            field: "platform",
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
pub(crate) fn platform_samples_with(
    run: &crate::config::RunConfig,
    site: &crate::config::SiteConfig,
    rasters: &mut crate::terrain::raster::SiteRasters,
    name: &str,
    frozen: Option<&crate::table::state::TableState>,
) -> Result<PlatformSamples> {
    let entry = find_platform(run, name)?;
    let config_path = run.resolve(&entry.config);
    let platform = PlatformConfig::effective(&config_path, run.method)?;
    let method = platform.method;
    let epsg = rasters.dem.raster.grid.epsg;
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
    pub(crate) fn sha256(&self) -> (String, String) {
        use sha2::Digest;
        (
            hex(&sha2::Sha256::digest(&self.platform)),
            hex(&sha2::Sha256::digest(&self.site)),
        )
    }

    /// A table's `config_hash`: SHA-256 of both files, the method (the same config file under
    /// another method is another table) and the recordings' names in order.
    pub(crate) fn table_hash(&self, method: crate::config::Method, names: &[&str]) -> String {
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

/// The land cover under every `stationary` sample that turned at least
/// [`crate::table::turns::TURNING_DEG`] (a turn in place), by sample index; off the rasters, on
/// nodata or outside the legend it has none.
pub(crate) fn in_place_land_covers(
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
        let Some((c, r)) = rasters.land_cover.raster.grid.cell_of(s.x, s.y) else {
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
pub(crate) fn turn_windows(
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
pub(crate) fn attempted_classes(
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

/// Holds out the primary validation segments, then builds the table from the rest.
pub fn platform_table(
    data: PlatformSamples,
    site: &crate::config::SiteConfig,
) -> Result<PlatformTable> {
    let p = &data.platform;
    let holdout = match &data.frozen {
        Some(f) => {
            let names: Vec<String> = data.recordings.iter().map(|(n, _)| n.clone()).collect();
            crate::validate::HoldOut::from_frozen(f, &data.samples, &names).map_err(|m| {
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

/// Writes a platform's table files and the state `table update` continues from into `dir`
/// (the figures are `report`'s).
pub fn write_table_files(dir: &Path, t: &PlatformTable) -> Result<()> {
    write_table_and_state(dir, &t.table, &t.bins, &table_state(t))
}

/// Writes a table's files (features.csv, cost_table.csv/.json/.md, turn_costs.csv) and its
/// state (table_state.json) into `dir`.
pub(crate) fn write_table_and_state(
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
