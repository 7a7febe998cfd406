//! One platform of a batch run through every stage, its files into its staging folders:
//! recordings → table → validation → truth → layered map → routes. Each step is a function
//! that returns what the summary needs; figures are drawn by `report` from the stages' data.

use crate::config::{RunConfig, RunPlatform, SiteConfig};
use crate::error::Result;
use crate::pipeline::{self, PlatformTable};
use crate::plan::{self, LayeredMap, PlanOptions, compare};
use crate::summary::{
    ExpertRow, MapSummary, PlannedRoute, PlatformRun, PlatformSummary, RouteSummary, TruthSummary,
    ValidationSummary, join_counts,
};
use std::path::{Path, PathBuf};

/// Staging and final folders of one platform.
pub(crate) struct PlatformDirs {
    /// Where the cost-table files are written during the run.
    pub table_stage: PathBuf,
    /// Where the map, routes and figures are written during the run.
    pub out_stage: PathBuf,
    /// Final cost-table folder.
    pub table_dir: PathBuf,
    /// Final output folder.
    pub out_dir: PathBuf,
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
///
/// Long: the stages in order, each a few lines of call, log and progress; the heavier steps are functions below.
pub(crate) fn run_platform(
    run: &RunConfig,
    site: &SiteConfig,
    p: &RunPlatform,
    dirs: &PlatformDirs,
    bar: &dyn crate::progress::Progress,
    benchmark_models: bool,
) -> Result<PlatformRun> {
    let log = |line: String| bar.log(&line);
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
    let warnings: Vec<String> = data
        .recordings
        .iter()
        .flat_map(|(name, r)| {
            r.bag
                .iter()
                .flat_map(|b| &b.warnings)
                .map(move |w| format!("recording {name}: {w}"))
        })
        .collect();
    for w in &warnings {
        log(format!("warning: {w}"));
    }
    let dropped = crate::summary::counts(dropped.iter().map(|(r, n)| (r.as_str(), *n)));
    // The config as written against the paper: deviations, or what `--paper` overrode.
    let differences =
        crate::config::PlatformConfig::load(&run.resolve(&p.config))?.paper_differences();
    let paper = data.platform.method == crate::config::Method::Paper;
    let (deviations_from_paper, overridden_by_paper) = if paper {
        (Vec::new(), differences)
    } else {
        (differences, Vec::new())
    };
    let mut warnings = warnings;
    for d in &overridden_by_paper {
        let w = format!(
            "method = \"paper\" overrides {} = {} with the paper's {}",
            d.key, d.value, d.paper
        );
        log(format!("warning: {w}"));
        warnings.push(w);
    }
    for seg in &data.platform.validation.segments {
        let missing = seg.missing_from(site);
        if missing.is_empty() {
            continue;
        }
        let w = format!(
            "validation segment `{}`: the site's legend has no {} ({})",
            seg.description,
            missing.join(", "),
            if missing.len() == seg.land_covers.len() {
                "no stretch can match it"
            } else {
                "it is drawn on the others"
            }
        );
        log(format!("warning: {w}"));
        warnings.push(w);
    }

    bar.set_message("cost table");
    let t = pipeline::platform_table(data, site)?;
    pipeline::write_table_files(&dirs.table_stage, &t)?;
    crate::report::figures::write_table_figures(
        &dirs.table_stage,
        &t.table,
        &t.data.samples,
        t.data.epsg,
    )?;
    let classes = crate::summary::provenance_counts(&t.table);
    log(format!(
        "cost table: {} [{:.2} s]",
        join_counts(&classes),
        lap.take()
    ));
    bar.inc(1);

    bar.set_message("validation");
    let (validation, validation_columns) = validation_step(&t, site, &dirs.table_stage, bar)?;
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

    let mut model_columns = None;
    if benchmark_models {
        bar.set_message("learned models");
        let dir = dirs.out_stage.join("models");
        let (b, n) = crate::ops::models::benchmark_table(&t, &dir, &crate::models::ModelKind::ALL)?;
        model_columns = Some(crate::models::benchmark::score_columns(&b));
        log(format!(
            "learned models: {} on {n} samples, {} classes held out [{:.2} s]",
            b.scores
                .iter()
                .map(|s| format!("{} MAE {:.3} R {:.2}", s.model, s.mae, s.correctness_ratio))
                .collect::<Vec<_>>()
                .join(", "),
            b.scores.first().map_or(0, |s| s.classes),
            lap.take()
        ));
    }

    bar.set_message("layered map");
    let layers = dirs.out_stage.join("layers.tif");
    // The map and the coverage read the rasters the samples were classified on, opened once,
    // in one pass over the site's blocks.
    let handles = (&rasters.dem.raster, &rasters.land_cover.raster);
    let blocks = crate::terrain::blocks::SiteBlocks::new(handles.0, Some(handles.1))?;
    let mut tally = crate::survey::coverage::CoverageTally::new(
        site,
        &t.table,
        t.data.platform.map.headings,
        Some(&dirs.out_stage.join("coverage.tif")),
        &blocks,
    )?;
    let map = map_step(
        site,
        handles,
        &t,
        (&layers, &dirs.out_stage.join("layers.png")),
        &mut |b| tally.add(b),
    )?;
    let cov = tally.finish()?;
    crate::ops::survey::write_coverage_files(&cov, &t.table, &dirs.out_stage)?;
    let coverage = crate::summary::CoverageSummary::of(&cov);
    log(format!(
        "layered map: {} headings, mean max_uphill cost {:.3}; coverage: measured {:.1} %, \
         filled {:.1} %, unknown {:.1} % of the map [{:.2} s]",
        map.headings,
        map.mean_max_uphill,
        coverage.measured_pct,
        coverage.filled_pct,
        coverage.unknown_pct,
        lap.take()
    ));
    bar.inc(1);

    bar.set_message("planning");
    let (routes, route_columns) = plan_routes(run, p, &t, &dirs.out_stage, &layers, bar)?;
    log(format!("planning and comparison [{:.2} s]", lap.take()));
    bar.inc(1);
    Ok(PlatformRun {
        summary: PlatformSummary {
            name: p.name.clone(),
            method: t.data.platform.method.as_str().into(),
            samples: total,
            kept,
            dropped,
            classes,
            validation,
            map,
            coverage,
            routes,
            truth,
            table_dir: dirs.table_dir.clone(),
            output_dir: dirs.out_dir.clone(),
            warnings,
            deviations_from_paper,
            overridden_by_paper,
        },
        tables: crate::summary::ReportTables {
            features: crate::table::io::features_columns(&t.table, &t.bins),
            turn_costs: crate::table::io::turn_costs_columns(&t.table),
            validation: validation_columns,
            models: model_columns,
            routes: route_columns,
        },
        table: t.table,
    })
}

/// Scores the table on its hold-outs, writes the validation files and figures, and sums up.
fn validation_step(
    t: &PlatformTable,
    site: &SiteConfig,
    dir: &Path,
    bar: &dyn crate::progress::Progress,
) -> Result<(ValidationSummary, Vec<crate::io::table::TableColumn>)> {
    let v = pipeline::validate_platform(t, site, &|| bar.inc(1))?;
    pipeline::write_validation_files(dir, &v)?;
    let columns = pipeline::validation_columns(&v);
    crate::report::figures::write_validation_figures(dir, &t.table.platform, &v.scores)?;
    let combined = crate::validate::combined(&v.scores);
    let (m, sd) =
        crate::stats::finite_mean_and_sample_sd(v.repeats.iter().map(|r| r.error_vs_predicted));
    let summary = ValidationSummary {
        segments: v.scores.len(),
        error_vs_predicted_pct: 100.0 * combined.vs_predicted,
        error_vs_actual_pct: 100.0 * combined.vs_actual,
        sums_error_vs_predicted_pct: 100.0 * combined.sums_vs_predicted,
        segments_both_cost_1: combined.both_cost_1,
        segments_predicted_zero: combined.predicted_zero,
        repeats: v.repeats.len(),
        repeat_mean_pct: 100.0 * m,
        repeat_sd_pct: 100.0 * sd,
        unmatched: v.unmatched.clone(),
    };
    Ok((summary, columns))
}

/// Writes the layered map, its QGIS style and its previews (as `locomap map` does), handing
/// every block of the site to `also` as it goes (the coverage, counted in the same pass).
fn map_step(
    site: &SiteConfig,
    handles: crate::survey::classes::SiteHandles,
    t: &PlatformTable,
    (layers, preview): (&Path, &Path),
    also: crate::terrain::blocks::BlockVisit,
) -> Result<MapSummary> {
    let m = crate::ops::map::write_map_on(
        site,
        Some(handles),
        &t.table,
        layers,
        &crate::ops::map::MapWrite {
            headings: t.data.platform.map.headings,
            uint8: None,
            unknown: t.data.platform.map.unknown,
            preview,
            progress: None,
            format: Default::default(),
            compress: Default::default(),
            threads: None,
            tile: None,
        },
        Some(also),
    )?;
    let data_cell_headings = (m.cells - m.nodata_cells) * m.headings;
    let share = |n: usize| 100.0 * n as f64 / data_cell_headings.max(1) as f64;
    Ok(MapSummary {
        headings: m.headings,
        cols: m.grid.cols,
        rows: m.grid.rows,
        nodata_cells: m.nodata_cells,
        mean_max_uphill: m.mean_max_uphill,
        impassable_pct: share(m.impassable_cell_headings),
        unknown_pct: share(m.unknown_cell_headings),
    })
}

/// Each route of a platform planned on its map, compared with the experts and drawn (paper
/// Figs. 9–10). A start or goal on impassable ground moves to the nearest passable cell within
/// [`plan::SNAP_RADIUS_CELLS`] (as `plan --snap` does); a platform that cannot reach the goal is
/// reported, not failed. With the summaries, each planned route's comparison rows (its
/// `routes_<name>.csv`) by route name.
fn plan_routes(
    run: &RunConfig,
    p: &RunPlatform,
    t: &PlatformTable,
    dir: &Path,
    layers: &Path,
    progress: &dyn crate::progress::Progress,
) -> Result<(Vec<RouteSummary>, RouteTables)> {
    // The paper's A* searches forward on the grid (its §4.5); locomap's from both ends (the
    // same optimum), its route then pulled taut (as `locomap plan` by default).
    let locomap = t.data.platform.method != crate::config::Method::Paper;
    let opts = PlanOptions {
        two_way: locomap,
        ..PlanOptions::default()
    };
    let unknown = t.data.platform.map.unknown;
    let no_route = no_route_sentence(t);
    // The map is opened once for its size, header, names and bands.
    let raster = crate::io::geotiff::Raster::open(layers)?;
    let states = crate::ops::plan::search_states(opts.two_way, raster.grid.cols * raster.grid.rows);
    LayeredMap::check_memory_of(&raster, None, plan::Precision::Float32, states, 0)?;
    let map = LayeredMap::read_raster(&raster, unknown, plan::Precision::Float32)?;
    drop(raster);
    let (mut out, mut columns) = (Vec::new(), Vec::new());
    for r in &p.routes {
        let experts = read_experts(run, &r.experts, &map, &|l| progress.log(&l))?;
        let ends = plan_one(&map, r, &opts, &|l| progress.log(&l));
        let route = match ends {
            Ok((a, b)) => {
                match plan::query::plan_cells(&map, (a, b), &opts, (None, None), locomap) {
                    Some(planned) => Ok(planned),
                    // Why, from the map: the classes of the blocking front, and their figure.
                    None => {
                        let file = dir.join(format!("route_{}.geojson", r.name));
                        Err(
                            match crate::ops::no_route::explain(layers, &map, (a, b), &opts, &file)?
                            {
                                Some((why, png)) => format!(
                                    "{no_route}; {why} ({})",
                                    png.file_name().unwrap_or_default().to_string_lossy()
                                ),
                                None => no_route.clone(),
                            },
                        )
                    }
                }
            }
            Err(problem) => Err(problem),
        };
        progress.inc(1);
        match route {
            Ok(planned) => {
                let (summary, rows) = route_outputs(
                    dir,
                    p,
                    r,
                    (&map, &opts, locomap),
                    &planned,
                    experts,
                    progress,
                )?;
                out.push(summary);
                columns.push((r.name.clone(), rows));
            }
            Err(problem) => {
                progress.log(&format!("route {}: {problem}", r.name));
                out.push(RouteSummary {
                    name: r.name.clone(),
                    planned: None,
                    problem: Some(problem),
                    experts: Vec::new(),
                });
            }
        }
    }
    Ok((out, columns))
}

/// What a run says when a platform has no route: every way crosses impassable cells, and how
/// many of its classes were never driven when those count as impassable.
fn no_route_sentence(t: &PlatformTable) -> String {
    let unsampled = t
        .table
        .cells
        .iter()
        .filter(|c| c.provenance == crate::table::Provenance::Fallback)
        .count();
    if t.data.platform.map.unknown == crate::config::UnknownCost::Impassable && unsampled > 0 {
        format!(
            "no route: every way crosses impassable cells for this platform; {unsampled} of its \
             classes were never driven and are impassable (map.unknown = \"impassable\")"
        )
    } else {
        "no route: every way crosses impassable cells for this platform".to_string()
    }
}

/// Each planned route's comparison columns, by route name.
type RouteTables = Vec<(String, Vec<crate::io::table::TableColumn>)>;

/// A route's start and goal cells, snapped to passable ground, or why there are none.
fn plan_one(
    map: &LayeredMap,
    r: &crate::config::RouteEntry,
    opts: &PlanOptions,
    log: &(dyn Fn(String) + Sync),
) -> std::result::Result<(usize, usize), String> {
    let mut cells = [0usize; 2];
    for (k, (what, xy)) in [("start", r.from), ("goal", r.to)].into_iter().enumerate() {
        let e = plan::resolve_endpoint(map, (xy[0], xy[1]), opts.impassable, true)
            .map_err(|m| format!("{what} {m}"))?;
        if let Some(note) = e.snap_note() {
            log(format!("route {}: {what} {note}", r.name));
        }
        cells[k] = e.cell;
    }
    Ok((cells[0], cells[1]))
}

/// The expert paths of a route, on the map's grid (reprojected if they come in another CRS).
fn read_experts(
    run: &RunConfig,
    paths: &[PathBuf],
    map: &LayeredMap,
    log: &(dyn Fn(String) + Sync),
) -> Result<Vec<compare::NamedLine>> {
    let mut experts = Vec::new();
    for e in paths {
        let path = run.resolve(e);
        let lines = crate::io::vector::read_paths_on(&path, &map.grid)?;
        if let Some(from) = lines[0].reprojected_from {
            log(format!(
                "{}: reprojected from EPSG:{from} to EPSG:{}",
                path.display(),
                map.grid.epsg
            ));
        }
        if lines.len() > 1 {
            log(format!("{}: {} paths", path.display(), lines.len()));
        } else if let Some(n) = &lines[0].note {
            log(format!("{}: {n}", path.display()));
        }
        experts.extend(lines.into_iter().map(|l| (l.name, l.points)));
    }
    Ok(experts)
}

/// Writes a planned route, its comparison with the experts and its figure; sums it up.
fn route_outputs(
    dir: &Path,
    p: &RunPlatform,
    r: &crate::config::RouteEntry,
    (map, opts, any_angle): (&LayeredMap, &PlanOptions, bool),
    planned: &plan::query::Planned,
    experts: Vec<compare::NamedLine>,
    progress: &dyn crate::progress::Progress,
) -> Result<(RouteSummary, Vec<crate::io::table::TableColumn>)> {
    let route = &planned.route;
    let line = route.line(&map.grid);
    let file = dir.join(format!("route_{}.geojson", r.name));
    let properties = crate::ops::plan::planned_properties(
        planned,
        map,
        opts,
        &crate::ops::plan::map_name(&dir.join("layers.tif"), &file),
        (None, None, any_angle),
    );
    crate::io::vector::write_line(&file, map.grid.epsg, &line, &properties)?;
    let rows = compare::compare_paths(map, &line, &experts, 1.0);
    let columns = compare::row_columns(&rows);
    crate::io::table::write_table(&dir.join(format!("routes_{}.csv", r.name)), &columns)?;
    let mut drawn = vec![("planned".to_string(), line)];
    drawn.extend(experts);
    crate::report::routes_png::write_routes_png(
        &dir.join(format!("routes_{}.png", r.name)),
        map,
        &format!("{}: {}", p.name, r.name),
        &drawn,
    )?;
    progress.log(&format!(
        "route {}: {:.0} m, cost {:.1}, {} nodes expanded",
        r.name, route.length_m, route.cost, route.expanded
    ));
    let summary = RouteSummary {
        name: r.name.clone(),
        planned: Some(PlannedRoute {
            length_m: rows[0].length_m,
            cost: rows[0].cost,
            cost_exact: rows[0].cost_exact,
            expanded: route.expanded,
        }),
        problem: None,
        experts: rows[1..]
            .iter()
            .map(|r| ExpertRow {
                name: r.name.clone(),
                length_m: r.length_m,
                cost: r.cost,
                cost_exact: r.cost_exact,
                frechet_m: r.frechet_m,
                ape_pct: r.ape_pct,
            })
            .collect(),
    };
    Ok((summary, columns))
}
