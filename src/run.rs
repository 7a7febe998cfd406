//! The batch run (`locomap run`, `locomap demo`): every platform of a run config through every
//! stage — recordings, cleaning, classes, hold-out, table, fill, validation, layered map,
//! planning, comparison — platforms in parallel, then the report across platforms.
//!
//! Outputs are written into hidden staging folders next to their final places and moved there
//! only when every platform has succeeded, so a failed or interrupted run leaves the previous
//! outputs as they were.

use crate::config::{PlatformConfig, RunConfig, RunPlatform, SiteConfig};
use crate::error::{Error, Result};
use crate::pipeline;
use crate::plan::{self, LayeredMap, PlanOptions, compare, geojson_io};
use crate::table::CostTable;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How a run is carried out and reported.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Write everything under this folder (`<out>/<platform>/`, `<out>/cost_tables/`) instead
    /// of the run config's `output` and `cost_tables`.
    pub out: Option<PathBuf>,
    /// Draw progress bars on stderr (they stay hidden when stderr is not a terminal).
    pub progress: bool,
    /// Print a line per stage and platform as it finishes.
    pub verbose: bool,
    /// Run at most this many platforms at a time (default: all; each holds its recordings in
    /// memory, about 60 MB per demo platform).
    pub jobs: Option<usize>,
}

/// What a run produced, per platform: the numbers of the end-of-run table, the report and
/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub config: PathBuf,
    pub output_dir: PathBuf,
    pub cost_tables_dir: PathBuf,
    pub report_html: PathBuf,
    pub report_md: PathBuf,
    pub platforms: Vec<PlatformSummary>,
}

/// One platform's results.
#[derive(Debug, Clone, Serialize)]
pub struct PlatformSummary {
    pub name: String,
    /// Samples before cleaning, kept ones, and the dropped ones by reason.
    pub samples: usize,
    pub kept: usize,
    pub dropped: Vec<Count>,
    /// Table cells by provenance (measured, interpolated, ..., blocked).
    pub classes: Vec<Count>,
    pub validation: ValidationSummary,
    pub map: MapSummary,
    pub routes: Vec<RouteSummary>,
    /// Recovery error against the simulator's truth, when the run config names one.
    pub truth: Option<TruthSummary>,
    /// Where this platform's files are (final places).
    pub table_dir: PathBuf,
    pub output_dir: PathBuf,
}

#[derive(Debug, Clone, Serialize)]
pub struct Count {
    pub what: String,
    pub n: usize,
}

/// "gap 142, intervention 229", or "none".
pub fn join_counts(counts: &[Count]) -> String {
    if counts.is_empty() {
        return "none".into();
    }
    counts
        .iter()
        .map(|c| format!("{} {}", c.what, c.n))
        .collect::<Vec<_>>()
        .join(", ")
}

#[derive(Debug, Clone, Serialize)]
pub struct ValidationSummary {
    pub segments: usize,
    /// Combined error of the published table, relative to C_p and to C_a [%].
    pub error_vs_predicted_pct: f64,
    pub error_vs_actual_pct: f64,
    /// Repeated hold-outs: how many, mean and sd of the error vs C_p [%].
    pub repeats: usize,
    pub repeat_mean_pct: f64,
    pub repeat_sd_pct: f64,
    /// Segment descriptions no stretch of the drive matched.
    pub unmatched: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct MapSummary {
    pub headings: usize,
    pub cols: usize,
    pub rows: usize,
    pub nodata_cells: usize,
    pub mean_max_uphill: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct RouteSummary {
    pub name: String,
    /// Planned route, or why there is none.
    pub planned: Option<PlannedRoute>,
    pub problem: Option<String>,
    pub experts: Vec<ExpertRow>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PlannedRoute {
    pub length_m: f64,
    pub cost: f64,
    pub expanded: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct ExpertRow {
    pub name: String,
    pub length_m: f64,
    pub cost: f64,
    pub frechet_m: f64,
    pub ape_pct: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TruthSummary {
    pub measured_mae: f64,
    pub measured_n: usize,
    pub filled_mae: f64,
    pub filled_n: usize,
}

/// A platform's summary plus what the report draws from memory.
pub struct PlatformRun {
    pub summary: PlatformSummary,
    pub table: CostTable,
}

/// Output folders filled in staging folders beside them and moved into place by [`commit`].
/// Dropped without a commit, it removes the staging folders and any parent it created.
///
/// [`commit`]: Staging::commit
#[derive(Default)]
pub struct Staging {
    dirs: Vec<(tempfile::TempDir, PathBuf)>,
    created: Vec<PathBuf>,
}

impl Staging {
    /// A fresh staging folder whose files will end up in `final_dir`.
    pub fn stage(&mut self, final_dir: &Path) -> Result<PathBuf> {
        let parent = match final_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut missing = Vec::new();
        let mut p = parent.as_path();
        while !p.exists() {
            missing.push(p.to_path_buf());
            match p.parent() {
                Some(q) if !q.as_os_str().is_empty() => p = q,
                _ => break,
            }
        }
        for m in missing.into_iter().rev() {
            std::fs::create_dir(&m).map_err(|e| Error::io(&m, e))?;
            self.created.push(m);
        }
        let name = final_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let dir = tempfile::Builder::new()
            .prefix(&format!(".{name}.partial-"))
            .tempdir_in(&parent)
            .map_err(|e| Error::io(&parent, e))?;
        let path = dir.path().to_path_buf();
        self.dirs.push((dir, final_dir.to_path_buf()));
        Ok(path)
    }

    /// Moves every staged file into its final folder (each move atomic; files of earlier runs
    /// that this run did not produce stay).
    pub fn commit(mut self) -> Result<()> {
        for (dir, final_dir) in &self.dirs {
            std::fs::create_dir_all(final_dir).map_err(|e| Error::io(final_dir, e))?;
            let entries = std::fs::read_dir(dir.path()).map_err(|e| Error::io(dir.path(), e))?;
            let mut names: Vec<_> = entries
                .map(|e| e.map(|e| e.file_name()))
                .collect::<std::io::Result<_>>()
                .map_err(|e| Error::io(dir.path(), e))?;
            names.sort();
            for n in names {
                let to = final_dir.join(&n);
                std::fs::rename(dir.path().join(&n), &to).map_err(|e| Error::io(&to, e))?;
            }
        }
        self.created.clear();
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        self.dirs.clear();
        for d in self.created.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Where a run writes: the output folder and the cost-table folder.
pub fn output_dirs(run: &RunConfig, out: Option<&Path>) -> (PathBuf, PathBuf) {
    match out {
        Some(o) => (o.to_path_buf(), o.join("cost_tables")),
        None => (run.resolve(&run.output), run.resolve(&run.cost_tables)),
    }
}

/// Loads and checks a run config and every config it names.
pub fn load_run(path: &Path) -> Result<(RunConfig, SiteConfig)> {
    let run = RunConfig::load(path)?;
    let site = SiteConfig::load(&run.resolve(&run.site))?;
    for p in &run.platforms {
        PlatformConfig::load(&run.resolve(&p.config))?;
    }
    Ok((run, site))
}

/// Runs every platform of the run config at `run_path`, writes the report and `summary.json`
/// into the output folder, and moves everything into place.
pub fn run(run_path: &Path, opts: &RunOptions) -> Result<RunSummary> {
    use rayon::prelude::*;
    let (run, site) = load_run(run_path)?;
    let (output_dir, cost_tables_dir) = output_dirs(&run, opts.out.as_deref());
    let mut staging = Staging::default();
    let report_stage = staging.stage(&output_dir)?;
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
    let multi = MultiProgress::with_draw_target(if opts.progress {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let style = ProgressStyle::with_template("{prefix:>10} [{bar:30}] {pos}/{len} {wide_msg}")
        .expect("a valid progress template")
        .progress_chars("=> ");
    let bars: Vec<ProgressBar> = run
        .platforms
        .iter()
        .map(|p| {
            // The length is set once the platform config is read (run_platform).
            let b = multi.add(ProgressBar::new(0));
            b.set_style(style.clone());
            b.set_prefix(p.name.clone());
            b
        })
        .collect();
    let log = |platform: &str, line: String| {
        if opts.verbose {
            multi.suspend(|| println!("{platform}: {line}"));
        }
    };
    // At most `jobs` platforms at a time, each holding its recordings in memory.
    let jobs = opts.jobs.unwrap_or(run.platforms.len()).max(1);
    let work: Vec<(&RunPlatform, (&PlatformDirs, &ProgressBar))> =
        run.platforms.iter().zip(stages.iter().zip(&bars)).collect();
    let mut results: Vec<Result<PlatformRun>> = Vec::new();
    for chunk in work.chunks(jobs) {
        results.par_extend(chunk.par_iter().map(|&(p, (dirs, bar))| {
            let r = run_platform(&run, &site, p, dirs, bar, &|l| log(&p.name, l));
            bar.finish_with_message(if r.is_ok() { "done" } else { "failed" });
            r
        }));
    }
    let mut platforms = Vec::new();
    for r in results {
        platforms.push(r?);
    }
    multi.clear().ok();
    let summary = RunSummary {
        config: run_path.to_path_buf(),
        report_html: output_dir.join("report.html"),
        report_md: output_dir.join("report.md"),
        output_dir,
        cost_tables_dir,
        platforms: platforms.iter().map(|p| p.summary.clone()).collect(),
    };
    let staged: Vec<(PathBuf, PathBuf)> = stages
        .iter()
        .map(|d| (d.table_stage.clone(), d.out_stage.clone()))
        .collect();
    crate::report::html::write_report(&report_stage, &summary, &platforms, &site, &staged)?;
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Invalid(format!("summary.json: {e}")))?;
    crate::io::write_atomic(&report_stage.join("summary.json"), json.as_bytes())?;
    staging.commit()?;
    Ok(summary)
}

/// Staging and final folders of one platform.
pub struct PlatformDirs {
    pub table_stage: PathBuf,
    pub out_stage: PathBuf,
    pub table_dir: PathBuf,
    pub out_dir: PathBuf,
}

fn counts<T: AsRef<str>>(v: impl IntoIterator<Item = (T, usize)>) -> Vec<Count> {
    v.into_iter()
        .filter(|(_, n)| *n > 0)
        .map(|(w, n)| Count {
            what: w.as_ref().to_string(),
            n,
        })
        .collect()
}

/// Wall time since the last lap (stage timings for `-v`; never written into a file).
struct Lap(std::time::Instant);

impl Lap {
    fn take(&mut self) -> f64 {
        let now = std::time::Instant::now();
        let s = (now - self.0).as_secs_f64();
        self.0 = now;
        s
    }
}

/// One platform through every stage, files into its staging folders.
pub fn run_platform(
    run: &RunConfig,
    site: &SiteConfig,
    p: &RunPlatform,
    dirs: &PlatformDirs,
    bar: &ProgressBar,
    log: &(dyn Fn(String) + Sync),
) -> Result<PlatformRun> {
    let mut lap = Lap(std::time::Instant::now());
    bar.set_message("reading recordings");
    let mut rasters = crate::terrain::raster::SiteRasters::open(site)?;
    let data = pipeline::platform_samples(run, site, &mut rasters, &p.name)?;
    // Steps: each recording, the table, each hold-out, the map, each route, the figures.
    let repeats = data.platform.validation.repeats.max(1);
    bar.set_length((p.recordings.len() + 1 + repeats + 1 + p.routes.len() + 1) as u64);
    bar.inc(p.recordings.len() as u64);
    let (kept, dropped) = crate::sample::drop_counts(&data.samples);
    let total = data.samples.len();
    let c = &data.classify;
    log(format!(
        "recordings: {}; classified {}, off the rasters {}, on nodata {} [{:.2} s]",
        pipeline::summary_line(&data.samples),
        c.classified,
        c.off_raster,
        c.nodata,
        lap.take()
    ));
    let dropped = counts(dropped.iter().map(|(r, n)| (r.as_str(), *n)));

    bar.set_message("cost table");
    let t = pipeline::platform_table(data, site)?;
    pipeline::write_table_files(&dirs.table_stage, &t)?;
    let classes = counts(
        t.table
            .provenance_counts()
            .into_iter()
            .map(|(p, n)| (p.as_str(), n)),
    );
    log(format!(
        "cost table: {} [{:.2} s]",
        join_counts(&classes),
        lap.take()
    ));
    bar.inc(1);

    bar.set_message("validation");
    let v = pipeline::validate_platform(&t, site, &|| bar.inc(1))?;
    pipeline::write_validation_files(&dirs.table_stage, &t, &v)?;
    let (ea, ep) = crate::validate::combined(&v.scores);
    let (m, sd) = pipeline::mean_sd(v.repeats.iter().map(|r| r.3));
    let validation = ValidationSummary {
        segments: v.scores.len(),
        error_vs_predicted_pct: 100.0 * ep,
        error_vs_actual_pct: 100.0 * ea,
        repeats: v.repeats.len(),
        repeat_mean_pct: 100.0 * m,
        repeat_sd_pct: 100.0 * sd,
        unmatched: v.unmatched.clone(),
    };
    log(format!(
        "validation: {} held-out segments, combined error {:.1} % of C_p; over {} hold-outs {:.1} ± {:.1} % [{:.2} s]",
        validation.segments,
        validation.error_vs_predicted_pct,
        validation.repeats,
        validation.repeat_mean_pct,
        validation.repeat_sd_pct,
        lap.take()
    ));

    let truth = match &p.truth {
        Some(path) => {
            let c = crate::table::truth::compare_with_truth(&t.table, &run.resolve(path))?;
            Some(TruthSummary {
                measured_mae: c.measured_mae,
                measured_n: c.measured_n,
                filled_mae: c.filled_mae,
                filled_n: c.filled_n,
            })
        }
        None => None,
    };

    bar.set_message("layered map");
    let layers = dirs.out_stage.join("layers.tif");
    let m = crate::costmap::write_layers(
        &site.dem_path(),
        &site.land_cover_path(),
        &site.blocked_codes(),
        &t.table,
        &layers,
        &crate::costmap::MapOptions {
            headings: t.data.platform.map.headings,
            uint8: None,
            preview: Some(&dirs.out_stage.join("layers.png")),
            progress: None,
        },
    )?;
    let map = MapSummary {
        headings: m.headings,
        cols: m.grid.cols,
        rows: m.grid.rows,
        nodata_cells: m.nodata_cells,
        mean_max_uphill: m.mean_max_uphill,
    };
    log(format!(
        "layered map: {} headings, mean max_uphill cost {:.3} [{:.2} s]",
        map.headings,
        map.mean_max_uphill,
        lap.take()
    ));
    bar.inc(1);

    bar.set_message("planning");
    let unsampled = t
        .table
        .cells
        .iter()
        .filter(|c| c.provenance == crate::table::Provenance::Fallback && c.cost >= 1.0)
        .count();
    let no_route = format!(
        "no route: every way crosses cells of cost ≥ {} (impassable) for this platform; {unsampled} of its \
         classes were never driven and have the fallback cost 1",
        t.data.platform.map.impassable_threshold
    );
    let plan = PlanOptions {
        impassable: t.data.platform.map.impassable_threshold,
        ..PlanOptions::default()
    };
    let routes = plan_routes(run, p, &dirs.out_stage, &layers, &plan, &no_route, bar, log)?;
    log(format!("planning and comparison [{:.2} s]", lap.take()));
    bar.inc(1);
    Ok(PlatformRun {
        summary: PlatformSummary {
            name: p.name.clone(),
            samples: total,
            kept,
            dropped,
            classes,
            validation,
            map,
            routes,
            truth,
            table_dir: dirs.table_dir.clone(),
            output_dir: dirs.out_dir.clone(),
        },
        table: t.table,
    })
}

/// Each route of a platform planned on its map, compared with the experts and drawn (paper
/// Figs. 9–10). A start or goal on impassable ground moves to the nearest passable cell within
/// 50 cells; a platform that cannot reach the goal is reported, not failed.
#[allow(clippy::too_many_arguments)]
fn plan_routes(
    run: &RunConfig,
    p: &RunPlatform,
    dir: &Path,
    layers: &Path,
    opts: &PlanOptions,
    no_route: &str,
    bar: &ProgressBar,
    log: &(dyn Fn(String) + Sync),
) -> Result<Vec<RouteSummary>> {
    let map = LayeredMap::read(layers)?;
    let g = map.grid;
    let mut out = Vec::new();
    for r in &p.routes {
        let mut experts = Vec::new();
        for e in &r.experts {
            let path = run.resolve(e);
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let line = geojson_io::read_line_on(&path, &g)?;
            if let Some(from) = line.reprojected_from {
                log(format!(
                    "{}: reprojected from EPSG:{from} to EPSG:{}",
                    path.display(),
                    g.epsg
                ));
            }
            experts.push((name, line.points));
        }
        let cell = |xy: [f64; 2]| {
            g.cell_of(xy[0], xy[1])
                .map(|(c, rr)| rr * g.cols + c)
                .and_then(|i| {
                    if plan::passable(&map, i, opts.impassable) {
                        Some(i)
                    } else {
                        plan::nearest_passable(&map, i, opts.impassable, 50)
                    }
                })
        };
        let route = match (cell(r.from), cell(r.to)) {
            (Some(a), Some(b)) => plan::astar(&map, a, b, opts).ok_or_else(|| no_route.to_string()),
            _ => Err("start or goal not within 50 cells of passable ground".to_string()),
        };
        bar.inc(1);
        let route = match route {
            Ok(route) => route,
            Err(problem) => {
                log(format!("route {}: {problem}", r.name));
                out.push(RouteSummary {
                    name: r.name.clone(),
                    planned: None,
                    problem: Some(problem),
                    experts: Vec::new(),
                });
                continue;
            }
        };
        let line: Vec<(f64, f64)> = route
            .cells
            .iter()
            .map(|&i| g.cell_centre(i % g.cols, i / g.cols))
            .collect();
        geojson_io::write_line(
            &dir.join(format!("route_{}.geojson", r.name)),
            g.epsg,
            &line,
            &[
                (
                    "length_m",
                    serde_json::json!((route.length_m * 100.0).round() / 100.0),
                ),
                (
                    "cost",
                    serde_json::json!((route.cost * 1000.0).round() / 1000.0),
                ),
            ],
        )?;
        let rows = compare::compare_paths(&map, &line, &experts, 1.0);
        compare::write_rows(&dir.join(format!("routes_{}.csv", r.name)), &rows)?;
        let mut drawn = vec![("planned".to_string(), line)];
        drawn.extend(experts);
        crate::report::routes_png::write_routes_png(
            &dir.join(format!("routes_{}.png", r.name)),
            &map,
            &format!("{}: {}", p.name, r.name),
            &drawn,
        )?;
        log(format!(
            "route {}: {:.0} m, cost {:.1}, {} nodes expanded",
            r.name, route.length_m, route.cost, route.expanded
        ));
        out.push(RouteSummary {
            name: r.name.clone(),
            planned: Some(PlannedRoute {
                length_m: rows[0].length_m,
                cost: rows[0].cost,
                expanded: route.expanded,
            }),
            problem: None,
            experts: rows[1..]
                .iter()
                .map(|r| ExpertRow {
                    name: r.name.clone(),
                    length_m: r.length_m,
                    cost: r.cost,
                    frechet_m: r.frechet_m,
                    ape_pct: r.ape_pct,
                })
                .collect(),
        });
    }
    Ok(out)
}

/// The end-of-run table for the terminal: one block per platform.
pub fn summary_table(s: &RunSummary) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    for p in &s.platforms {
        let _ = writeln!(o, "{}", p.name);
        let _ = writeln!(
            o,
            "  samples      {} kept of {} (dropped: {})",
            p.kept,
            p.samples,
            join_counts(&p.dropped)
        );
        let _ = writeln!(o, "  classes      {}", join_counts(&p.classes));
        let v = &p.validation;
        if v.segments == 0 {
            let _ = writeln!(
                o,
                "  validation   no stretch of the drive matched a segment description"
            );
        } else {
            let _ = writeln!(
                o,
                "  validation   {:.1} % of C_p on {} segment{}; {} hold-outs {:.1} ± {:.1} %",
                v.error_vs_predicted_pct,
                v.segments,
                if v.segments == 1 { "" } else { "s" },
                v.repeats,
                v.repeat_mean_pct,
                v.repeat_sd_pct
            );
        }
        if let Some(t) = &p.truth {
            let _ = writeln!(
                o,
                "  vs truth     MAE {:.3} over {} measured classes, {:.3} over {} filled",
                t.measured_mae, t.measured_n, t.filled_mae, t.filled_n
            );
        }
        for r in &p.routes {
            match &r.planned {
                Some(pl) => {
                    let _ = writeln!(
                        o,
                        "  route        {}: {:.0} m, cost {:.1}",
                        r.name, pl.length_m, pl.cost
                    );
                    for e in &r.experts {
                        let _ = writeln!(
                            o,
                            "    {:<10} {:>6.0} m  cost {:>7.1}  Fréchet {:>6.1} m  APE {:>6.1} %",
                            e.name, e.length_m, e.cost, e.frechet_m, e.ape_pct
                        );
                    }
                }
                None => {
                    let _ = writeln!(
                        o,
                        "  route        {}: {}",
                        r.name,
                        r.problem.as_deref().unwrap_or("")
                    );
                }
            }
        }
    }
    let _ = writeln!(o, "report: {}", s.report_html.display());
    o
}
