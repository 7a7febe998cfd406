//! The survey loop on the demo (the paper's §3.3 closed): for every platform that finds no
//! route, or whose route crosses classes it never measured, plan a survey from the route's
//! start (`locomap survey`), drive it with the simulated platform, and run the demo again with
//! that recording added: table, map and routes rebuilt, the report comparing before and after.
//!
//! The survey files and recordings go under the first run's output folder
//! (`<output>/survey/<platform>/`), the new run config beside that folder
//! (`<output>_surveyed.toml`), the second run into `<output>_surveyed/`; nothing is written
//! into the committed `recordings/` or `cost_tables/`.

use crate::{DriveJob, SimOptions, drive_routes};
use locomap::config::{RecordingEntry, RunConfig};
use locomap::error::{Error, Result};
use locomap::ops::survey::{SurveyJob, run_platform_files, survey_files, unmeasured_m};
use locomap::run::RunOptions;
use locomap::summary::{RunSummary, SurveyLoop, SurveyRecord};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Length budget of each survey [m]: a day's driving.
pub const BUDGET_M: f64 = 8_000.0;

/// Why a platform of `first` needs a survey, if it does: a route it cannot plan, or metres of
/// its planned route on classes it never measured.
fn reason(
    run_path: &Path,
    run_out: Option<&Path>,
    first: &RunSummary,
    platform: usize,
) -> Result<Option<String>> {
    let p = &first.platforms[platform];
    if let Some(r) = p.routes.iter().find(|r| r.planned.is_none()) {
        return Ok(Some(format!("no route for {}", r.name)));
    }
    let files = run_platform_files(run_path, &p.name, run_out)?;
    let mut unmeasured = 0.0;
    for r in &p.routes {
        let file = p.output_dir.join(format!("route_{}.geojson", r.name));
        let line = locomap::io::vector::read_line_on(&file, &files_grid(&files)?)?;
        unmeasured += unmeasured_m(&files, &line.points)?;
    }
    Ok((unmeasured >= 1.0)
        .then(|| format!("its routes drive {unmeasured:.0} m on classes it never measured")))
}

fn files_grid(
    f: &locomap::ops::survey::RunPlatformFiles,
) -> Result<locomap::io::geotiff::GridSpec> {
    Ok(locomap::io::geotiff::open_projected(&f.site.dem_path())?.1)
}

/// Surveys every platform of the demo run at `run_path` (already run: `first`) that needs it,
/// drives the surveys on the world of `seed`, and runs the demo again with them. `None` when
/// no platform needs a survey, or no survey drives a target class.
///
/// Long: survey, drive, rerun: the steps of the loop in order, each a call and its log line; the work is in `locomap::ops::survey` and the simulator.
pub fn close_the_loop(
    run_path: &Path,
    seed: u64,
    first: &RunSummary,
    opts: &RunOptions,
    progress: &dyn locomap::progress::RunProgress,
) -> Result<Option<RunSummary>> {
    let run = RunConfig::load(run_path)?;
    let mut chosen = Vec::new();
    for (k, p) in first.platforms.iter().enumerate() {
        if let Some(why) = reason(run_path, opts.out.as_deref(), first, k)? {
            chosen.push((p.name.clone(), why));
        }
    }
    if chosen.is_empty() {
        return Ok(None);
    }
    let survey_dir = first.output_dir.join("survey");
    let planned: Vec<Result<(SurveyRecord, DriveJob)>> = chosen
        .par_iter()
        .map(|(name, why)| {
            let rp = run.platforms.iter().find(|p| &p.name == name);
            let Some(from) = rp
                .and_then(|p| p.routes.first())
                .map(|r| (r.from[0], r.from[1]))
            else {
                return Err(Error::Invalid(format!(
                    "platform {name} has no route to start from"
                )));
            };
            let dir = survey_dir.join(name);
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
            let route_file = dir.join("survey.geojson");
            let plan = survey_files(&SurveyJob {
                config: run_path,
                platform: name,
                run_out: opts.out.as_deref(),
                from,
                to: None,
                crs: None,
                budget_m: BUDGET_M,
                min_samples: None,
                out: &route_file,
            })?;
            Ok((
                SurveyRecord {
                    platform: name.clone(),
                    reason: why.clone(),
                    length_m: plan.length_m,
                    budget_m: plan.budget_m,
                    targets: plan.targets.len(),
                    targets_driven: plan.covered().len(),
                    weight_driven_pct: 100.0 * plan.covered_share(),
                    drive_m: 0.0,
                    attempts: 0,
                    classes_csv: dir.join("survey_classes.csv"),
                    figure: dir.join("survey.png"),
                    route_file: route_file.clone(),
                },
                DriveJob {
                    platform: name.clone(),
                    route: route_file,
                    name: "survey1".into(),
                    dir,
                },
            ))
        })
        .collect();
    // A survey that drives no target (every class it lacks is out of reach or excluded) has
    // nothing to record: its plan is written, it is not driven.
    let (mut records, jobs): (Vec<SurveyRecord>, Vec<DriveJob>) = planned
        .into_iter()
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .filter(|(r, _)| r.targets_driven > 0)
        .unzip();
    if jobs.is_empty() {
        return Ok(None);
    }
    let drives = drive_routes(
        &SimOptions {
            seed,
            full_recordings: true,
            gnss_noise: crate::GnssNoise::Correlated,
        },
        &jobs,
    )?;
    for (r, d) in records.iter_mut().zip(&drives) {
        r.drive_m = d.length_m;
        r.attempts = d.attempts;
    }
    let config = write_surveyed_config(&run, &first.output_dir, &jobs, &drives)?;
    let second = locomap::run::run(
        &config,
        &RunOptions {
            out: None,
            survey_loop: Some(SurveyLoop {
                before: Box::new(first.clone()),
                surveys: records,
            }),
            ..opts.clone()
        },
        progress,
    )?;
    Ok(Some(second))
}

/// `<output>_surveyed`: the name of the second run's folder and config.
fn after_name(output: &Path) -> String {
    format!(
        "{}_surveyed",
        output
            .file_name()
            .map_or("out".into(), |n| n.to_string_lossy())
    )
}

/// The demo's run config with each survey recording added, written beside the first run's
/// output folder (`<output>_surveyed.toml`, paths relative to it), outputs into
/// `<output>_surveyed/`.
fn write_surveyed_config(
    run: &RunConfig,
    output: &Path,
    jobs: &[DriveJob],
    drives: &[crate::RecordingSummary],
) -> Result<PathBuf> {
    let abs = |p: &Path| std::path::absolute(p).map_err(|e| Error::io(p, e));
    // Beside the first run's output folder, so the second run's paths read plainly.
    let config_dir = output.parent().unwrap_or(Path::new("."));
    let here = abs(config_dir)?;
    let rel = |p: &Path| -> Result<PathBuf> {
        let a = abs(p)?;
        Ok(pathdiff::diff_paths(&a, &here).unwrap_or(a))
    };
    let mut out = run.clone();
    let after = output.with_file_name(after_name(output));
    out.site = rel(&run.resolve(&run.site))?;
    out.output = rel(&after)?;
    out.cost_tables = rel(&after.join("cost_tables"))?;
    for p in &mut out.platforms {
        p.config = rel(&run.resolve(&p.config))?;
        if let Some(t) = &p.truth {
            p.truth = Some(rel(&run.resolve(t))?);
        }
        for r in &mut p.recordings {
            for f in [
                &mut r.gnss,
                &mut r.imu,
                &mut r.bag,
                &mut r.interventions,
                &mut r.attempts,
            ]
            .into_iter()
            .flatten()
            {
                *f = rel(&run.resolve(f))?;
            }
        }
        for r in &mut p.routes {
            for e in &mut r.experts {
                *e = rel(&run.resolve(e))?;
            }
        }
        if let Some((j, d)) = jobs.iter().zip(drives).find(|(j, _)| j.platform == p.name) {
            let f = |suffix: &str| rel(&j.dir.join(format!("{}_{suffix}", j.name)));
            // A drive without interventions or attempts has header-only files: leave them out.
            let events = |n: usize, suffix: &str| (n > 0).then(|| f(suffix)).transpose();
            p.recordings.push(RecordingEntry {
                name: j.name.clone(),
                gnss: Some(f("gnss.parquet")?),
                imu: Some(f("imu.parquet")?),
                bag: None,
                gnss_topic: None,
                imu_topic: None,
                velocity_topic: None,
                interventions: events(d.interventions, "interventions.csv")?,
                attempts: events(d.attempts, "attempts.csv")?,
                time_unit: Default::default(),
                gyro_unit: Default::default(),
                columns: Default::default(),
                imu_axes: Default::default(),
            });
        }
    }
    let text = toml::to_string(&out)
        .map_err(|e| Error::Invalid(format!("the surveyed run config: {e}")))?;
    let path = config_dir.join(format!("{}.toml", after_name(output)));
    locomap::io::write_atomic(
        &path,
        format!(
            "# The demo run config with each platform's survey recording added (written by \
             `locomap demo`).\n{text}"
        )
        .as_bytes(),
    )?;
    Ok(path)
}
