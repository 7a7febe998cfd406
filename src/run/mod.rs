//! The batch run (`locomap run`, `locomap demo`): every platform of a run config through every
//! stage — recordings, cleaning, classes, hold-out, table, fill, validation, layered map,
//! planning, comparison — platforms in parallel, then the report across platforms.
//!
//! Outputs are written into hidden staging folders next to their final places and moved there
//! only when every platform has succeeded, so a failed or interrupted run leaves the previous
//! outputs as they were.

pub mod lock;
mod platform;
mod staging;

use crate::config::{RunConfig, RunPlatform};
use crate::error::{Error, Result};
use crate::summary::{PlatformRun, REPORT_TABLES, RunSummary};
use platform::{PlatformDirs, run_platform};
use staging::Staging;
use std::path::{Path, PathBuf};

/// How a run is carried out and reported.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Write everything under this folder (`<out>/<platform>/`, `<out>/cost_tables/`) instead
    /// of the run config's `output` and `cost_tables`.
    pub out: Option<PathBuf>,
    /// Build every platform's table by this method, overriding the configs (`--paper`).
    pub method: Option<crate::config::Method>,
    /// Run at most this many platforms at a time (default: all; at most one per thread runs at
    /// once anyway; each holds its recordings in memory, about 90 MiB per demo platform:
    /// docs/performance.md, "Many platforms").
    pub jobs: Option<usize>,
    /// This run closes a survey loop: the run before and the surveys (in the report and
    /// `summary.json`).
    pub survey_loop: Option<crate::summary::SurveyLoop>,
    /// Refuse runs expected to need more bytes than this (default: what is available).
    pub max_memory: Option<u64>,
    /// Run only this platform (its table and output folders, and `platform_summary.json`; no
    /// report), so platforms can run as separate jobs.
    pub platform: Option<String>,
    /// Run no platform: assemble the report and `summary.json` from the finished platform
    /// folders (`platform_summary.json`, `cost_table.json` and the files beside them).
    pub report_only: bool,
    /// Also benchmark the learned cost models on every platform (`<platform>/models/`, as
    /// `locomap models`; the report shows them).
    pub models: bool,
}

/// The file in each platform's output folder that `run --report-only` reads back.
pub(crate) const PLATFORM_SUMMARY: &str = "platform_summary.json";

/// Bytes of a run besides its platforms: the process, GDAL's block cache (256 MB cap, partly
/// used), the report being assembled (measured about 120 MiB; docs/performance.md).
const RUN_BASE_BYTES: u64 = 120 << 20;

/// Runs every platform of the run config at `run_path`, writes the report and `summary.json`
/// into the output folder, and moves everything into place; each platform reports to its
/// [`crate::progress::Progress`] from `progress`.
///
/// Long: staging, the parallel platform loop and the commit are the steps of one all-or-nothing run.
pub fn run(
    run_path: &Path,
    opts: &RunOptions,
    progress: &dyn crate::progress::RunProgress,
) -> Result<RunSummary> {
    use rayon::prelude::*;
    let (mut run, site) = RunConfig::load_with_configs(run_path)?;
    if opts.method.is_some() {
        run.method = opts.method;
    }
    if let Some(name) = &opts.platform {
        let p = crate::pipeline::find_platform(&run, name)?.clone();
        run.platforms = vec![p];
    }
    let (output_dir, cost_tables_dir) = run.output_dirs(opts.out.as_deref());
    if opts.report_only {
        return report_only(run_path, &run, &site, &output_dir, &cost_tables_dir);
    }
    let with_report = opts.platform.is_none();
    // One run at a time per folder written (released when the run returns); one platform's
    // run does not write (nor lock) the report folder.
    let mut locks = Vec::new();
    if with_report {
        locks.push(lock::lock_folder(&output_dir)?);
    }
    for p in &run.platforms {
        locks.push(lock::lock_folder(&cost_tables_dir.join(&p.name))?);
        locks.push(lock::lock_folder(&output_dir.join(&p.name))?);
    }
    // Staging folders a killed run left beside the folders locked above.
    if with_report {
        staging::remove_stale(&output_dir)?;
    }
    for p in &run.platforms {
        staging::remove_stale(&cost_tables_dir.join(&p.name))?;
        staging::remove_stale(&output_dir.join(&p.name))?;
    }
    let mut staging = Staging::default();
    let report_stage = if with_report {
        Some(staging.stage(&output_dir)?)
    } else {
        None
    };
    let mut stages = Vec::new();
    for p in &run.platforms {
        let table_dir = cost_tables_dir.join(&p.name);
        let out_dir = output_dir.join(&p.name);
        stages.push(PlatformDirs {
            table_stage: staging.stage(&table_dir)?,
            out_stage: staging.stage(&out_dir)?,
            table_dir,
            out_dir,
        });
    }
    // Asked before any platform runs, so a display can lay them out in the run's order.
    let bars: Vec<Box<dyn crate::progress::Progress>> = run
        .platforms
        .iter()
        .map(|p| progress.platform(&p.name))
        .collect();
    // At most `jobs` platforms at a time, each holding its recordings in memory.
    let jobs = opts.jobs.unwrap_or(run.platforms.len()).max(1);
    let in_flight = jobs.min(rayon::current_num_threads()).max(1);
    let mut per_platform: Vec<u64> = run
        .platforms
        .iter()
        .map(|p| crate::pipeline::platform_bytes(&run, p))
        .collect();
    per_platform.sort_unstable_by(|a, b| b.cmp(a));
    crate::memory::check(
        format!(
            "running {} platform(s), {in_flight} at a time",
            run.platforms.len()
        ),
        RUN_BASE_BYTES + per_platform.iter().take(in_flight).sum::<u64>(),
        opts.max_memory,
        "run one platform at a time (--jobs 1), or split long recordings into shorter ones",
    )?;
    let work: Vec<(
        &RunPlatform,
        (&PlatformDirs, &dyn crate::progress::Progress),
    )> = run
        .platforms
        .iter()
        .zip(stages.iter().zip(bars.iter().map(|b| b.as_ref())))
        .collect();
    let mut results: Vec<Result<PlatformRun>> = Vec::new();
    for chunk in work.chunks(jobs) {
        results.par_extend(chunk.par_iter().map(|&(p, (dirs, bar))| {
            let r = run_platform(&run, &site, p, dirs, bar, opts.models);
            bar.finish(if r.is_ok() { "done" } else { "failed" });
            r
        }));
    }
    let mut platforms = Vec::new();
    let mut failures = Vec::new();
    for (p, r) in run.platforms.iter().zip(results) {
        match r {
            Ok(done) => platforms.push(done),
            Err(e) => failures.push((p.name.clone(), e)),
        }
    }
    // Every failure is reported, and nothing is committed (the staging folders go on drop).
    match failures.len() {
        0 => {}
        1 => return Err(failures.remove(0).1),
        _ => return Err(Error::Platforms(failures)),
    }
    progress.done();
    let summary = RunSummary {
        config: run_path.to_path_buf(),
        report_html: output_dir.join("report.html"),
        report_md: output_dir.join("report.md"),
        output_dir,
        cost_tables_dir,
        platforms: platforms.iter().map(|p| p.summary.clone()).collect(),
        survey_loop: opts.survey_loop.clone(),
        report_written: with_report,
    };
    for (p, d) in platforms.iter().zip(&stages) {
        write_json(&d.out_stage.join(PLATFORM_SUMMARY), &p.summary)?;
        write_json(&d.out_stage.join(REPORT_TABLES), &p.tables)?;
    }
    if let Some(report_stage) = &report_stage {
        let staged: Vec<(PathBuf, PathBuf)> = stages
            .iter()
            .map(|d| (d.table_stage.clone(), d.out_stage.clone()))
            .collect();
        crate::report::html::write_report(report_stage, &summary, &platforms, &site, &staged)?;
        write_json(&report_stage.join("summary.json"), &summary)?;
    }
    staging.commit()?;
    drop(locks);
    Ok(summary)
}

/// One of the JSON files a finished platform run leaves for `run --report-only` (`what` it
/// holds, for the message); a missing one says which command writes it.
fn read_finished<T: serde::de::DeserializeOwned>(
    path: &Path,
    what: &str,
    run_path: &Path,
    platform: &str,
) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            Error::Invalid(format!(
                "platform `{platform}` has no finished outputs: {} is missing; run `locomap run \
                 --config {} --platform {platform}` first",
                path.display(),
                run_path.display(),
            ))
        } else {
            Error::io(path, e)
        }
    })?;
    serde_json::from_str(&text)
        .map_err(|e| Error::input(path, "file", format!("not a {what}: {e}")))
}

/// `value` as pretty JSON, atomically.
fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    crate::io::write_atomic(path, json.as_bytes())
}

/// `run --report-only`: the report and `summary.json` of the run config's platforms from their
/// finished folders (each platform's `platform_summary.json` and `cost_table.json`, and the
/// figures and tables beside them), committed like a run's report folder.
fn report_only(
    run_path: &Path,
    run: &RunConfig,
    site: &crate::config::SiteConfig,
    output_dir: &Path,
    cost_tables_dir: &Path,
) -> Result<RunSummary> {
    let mut locks = vec![lock::lock_folder(output_dir)?];
    for p in &run.platforms {
        locks.push(lock::lock_folder(&cost_tables_dir.join(&p.name))?);
        locks.push(lock::lock_folder(&output_dir.join(&p.name))?);
    }
    staging::remove_stale(output_dir)?;
    let mut platforms = Vec::new();
    let mut dirs = Vec::new();
    for p in &run.platforms {
        let (table_dir, out_dir) = (cost_tables_dir.join(&p.name), output_dir.join(&p.name));
        let summary: crate::summary::PlatformSummary = read_finished(
            &out_dir.join(PLATFORM_SUMMARY),
            "platform summary",
            run_path,
            &p.name,
        )?;
        let tables: crate::summary::ReportTables = read_finished(
            &out_dir.join(REPORT_TABLES),
            "platform's report tables",
            run_path,
            &p.name,
        )?;
        let table = crate::table::io::read_cost_table_json(&table_dir.join("cost_table.json"))?;
        platforms.push(PlatformRun {
            summary,
            table,
            tables,
        });
        dirs.push((table_dir, out_dir));
    }
    let summary = RunSummary {
        config: run_path.to_path_buf(),
        report_html: output_dir.join("report.html"),
        report_md: output_dir.join("report.md"),
        output_dir: output_dir.to_path_buf(),
        cost_tables_dir: cost_tables_dir.to_path_buf(),
        platforms: platforms.iter().map(|p| p.summary.clone()).collect(),
        survey_loop: None,
        report_written: true,
    };
    let mut staging = Staging::default();
    let report_stage = staging.stage(output_dir)?;
    crate::report::html::write_report(&report_stage, &summary, &platforms, site, &dirs)?;
    write_json(&report_stage.join("summary.json"), &summary)?;
    staging.commit()?;
    drop(locks);
    Ok(summary)
}
