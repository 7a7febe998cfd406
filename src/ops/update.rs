//! `locomap table update`: adds drives to a table from the state written beside it
//! (`table_state.json`, [`crate::table::state`]) without re-reading the drives it holds. The
//! new drives are read, cleaned by the table's frozen GMM mixtures (they hold nothing out),
//! classified, and added to the kept statistics; the table is rebuilt from those.
//!
//! Files are written state last: if writing fails part-way, the state still describes the
//! table before the update and the same command can be run again.

use crate::config::{PlatformConfig, RunConfig, SiteConfig};
use crate::error::{Error, Result};
use crate::pipeline::{self, ConfigFiles};
use crate::table::CostTable;
use crate::table::state::{STATE_FILE, STATE_VERSION, TableState};
use std::path::{Path, PathBuf};

/// What to update.
pub struct UpdateJob<'a> {
    /// The table folder (with `table_state.json`).
    pub table: &'a Path,
    /// Run config naming the site, the platform config and the recordings.
    pub config: &'a Path,
    /// Platform name in the run config.
    pub platform: &'a str,
    /// Names of the recordings to add (run-config entries the table does not hold yet).
    pub recordings: &'a [String],
    /// Output folder (default: the table folder).
    pub out: Option<&'a Path>,
}

/// What an update did.
pub struct UpdateReport {
    /// The folder written.
    pub dir: PathBuf,
    /// The updated table.
    pub table: CostTable,
    /// The new recordings' samples, cleaned and classified.
    pub samples: Vec<crate::sample::Sample>,
    /// How the new samples were classified.
    pub classify: crate::terrain::raster::ClassifyReport,
    /// Files of the table folder removed because they described the table before the update.
    pub removed: Vec<String>,
}

/// Reads a table folder's state.
pub(crate) fn read_state(dir: &Path) -> Result<TableState> {
    let path = dir.join(STATE_FILE);
    let bytes = std::fs::read(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::input(
            &path,
            "file",
            "not found: the table was written before `table update` existed or by hand; \
             rebuild it with `locomap table` (which writes the state) and update that",
        ),
        _ => Error::io(&path, e),
    })?;
    let state: TableState = serde_json::from_slice(&bytes).map_err(|e| {
        Error::input(
            &path,
            format!("line {} column {}", e.line(), e.column()),
            format!("not a table state: {e}"),
        )
    })?;
    state
        .check()
        .map_err(|(place, message)| Error::input(&path, place, message))?;
    if state.version != STATE_VERSION {
        return Err(Error::input(
            &path,
            "version",
            format!(
                "layout version {} (this locomap reads {STATE_VERSION}); rebuild the table",
                state.version
            ),
        ));
    }
    Ok(state)
}

/// Adds `job.recordings` to the table in `job.table` and writes the result.
///
/// Long: the steps of an update in order (read the table and its frozen cleaning, read the drives, refit, write), each a call with its message naming the file.
pub fn update(job: UpdateJob) -> Result<UpdateReport> {
    let mut state = read_state(job.table)?;
    let state_path = job.table.join(STATE_FILE);
    let run = RunConfig::load(job.config)?;
    let entry = pipeline::find_platform(&run, job.platform)?;
    let config_path = run.resolve(&entry.config);
    let platform = PlatformConfig::effective(&config_path, run.method)?;
    let method = platform.method;
    pipeline::updatable(&platform).map_err(|m| Error::config(&config_path, m))?;
    let site_path = run.resolve(&run.site);
    let site = SiteConfig::load(&site_path)?;
    let files = ConfigFiles::read(&config_path, &site_path)?;
    if state.platform != platform.platform.name || state.method != method {
        return Err(Error::input(
            &state_path,
            "platform",
            format!(
                "the table is platform `{}` by the {} method; the run config's `{}` is `{}` by \
                 the {} method",
                state.platform,
                state.method.as_str(),
                job.platform,
                platform.platform.name,
                method.as_str()
            ),
        ));
    }
    let (platform_sha, site_sha) = files.sha256();
    for (path, now, then) in [
        (&config_path, &platform_sha, &state.platform_config_sha256),
        (&site_path, &site_sha, &state.site_config_sha256),
    ] {
        if now != then {
            return Err(Error::input(
                path,
                "contents",
                format!(
                    "changed since the table in {} was built (SHA-256 {then}, now {now}): an \
                     update would mix two configurations; rebuild with `locomap table`",
                    job.table.display()
                ),
            ));
        }
    }
    let new = new_recordings(entry, &state, job.recordings)?;
    let mut rasters = crate::terrain::raster::SiteRasters::open(&site)?;
    if rasters.dem.raster.grid.epsg != state.epsg {
        return Err(Error::input(
            &state_path,
            "epsg",
            format!(
                "the table's samples are in EPSG:{}, the site's rasters in EPSG:{}",
                state.epsg, rasters.dem.raster.grid.epsg
            ),
        ));
    }
    let mixtures = pipeline::frozen_mixtures(&state, &platform)?;
    let mut samples = Vec::new();
    let mut attempted: std::collections::BTreeSet<(u8, i32)> =
        state.attempted.iter().copied().collect();
    for (k, rec) in new.iter().enumerate() {
        let index = state.recordings.len() + k;
        let (r, marks) =
            pipeline::read_recording(&run, rec, index, &platform, &mut rasters, &site)?;
        samples.extend(r.samples);
        attempted.extend(marks);
    }
    crate::clean::apply_mixtures(&mut samples, mixtures, platform.gmm.density_threshold);
    let classify = pipeline::classify(&mut samples, &platform, &mut rasters, &site)?;
    let in_place = pipeline::in_place_land_covers(&samples, &mut rasters, &site)?;
    state.add_samples(&samples, &in_place);
    state.attempted = attempted.into_iter().collect();
    state.recordings.extend(new.iter().map(|r| r.name.clone()));
    let names: Vec<&str> = state.recordings.iter().map(String::as_str).collect();
    let hash = files.table_hash(method, &names);
    let (bins, table) = pipeline::table_from_state(&state, &platform, &site, hash)?;
    let dir = job.out.unwrap_or(job.table).to_path_buf();
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    crate::report::table_png::write_cost_table_png(&dir.join("cost_table.png"), &table)?;
    pipeline::write_table_and_state(&dir, &table, &bins, &state)?;
    let removed = if dir == job.table {
        remove_outdated(&dir)?
    } else {
        Vec::new()
    };
    Ok(UpdateReport {
        dir,
        table,
        samples,
        classify,
        removed,
    })
}

/// The run-config entries of `names`, each one the table does not hold yet, in the order given.
fn new_recordings<'a>(
    entry: &'a crate::config::RunPlatform,
    state: &TableState,
    names: &[String],
) -> Result<Vec<&'a crate::config::RecordingEntry>> {
    let flag = |message: String| Error::Option {
        field: "recordings",
        message,
    };
    if names.is_empty() {
        return Err(flag(
            "name at least one recording of the run config to add".into(),
        ));
    }
    let mut out: Vec<&crate::config::RecordingEntry> = Vec::new();
    for n in names {
        if state.recordings.contains(n) {
            return Err(flag(format!(
                "`{n}` is already in the table (it holds {})",
                state.recordings.join(", ")
            )));
        }
        if out.iter().any(|r| r.name == *n) {
            return Err(flag(format!("`{n}` is named twice")));
        }
        let rec = entry
            .recordings
            .iter()
            .find(|r| r.name == *n)
            .ok_or_else(|| {
                flag(format!(
                    "`{n}` is not a recording of platform `{}` in the run config (have: {})",
                    entry.name,
                    entry
                        .recordings
                        .iter()
                        .map(|r| r.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
        out.push(rec);
    }
    Ok(out)
}

/// Removes the files of a table folder that describe the table before an update and are not
/// rewritten by it: the velocity figure (it needs every sample) and the validation files
/// (`locomap validate` scores a table built with a hold-out). Returns their names.
fn remove_outdated(dir: &Path) -> Result<Vec<String>> {
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(removed);
    };
    let mut names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n == "velocity.png"
                || n == "validation.csv"
                || n == "validation_repeats.csv"
                || (n.starts_with("validation_") && n.ends_with(".png"))
        })
        .collect();
    names.sort();
    for n in names {
        let p = dir.join(&n);
        std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
        removed.push(n);
    }
    Ok(removed)
}
