//! `locomap plan --routes FILE`: many routes on one map (issue 34 §3). The map is read once,
//! the queries are planned in parallel (as many at a time as memory allows for their search
//! state), and one GeoJSON (a feature per route found) and one summary CSV (a row per query,
//! in the file's order) are written. Each query is planned as `locomap plan` plans one
//! (`plan_cells`): the same route, cost and properties; except that a batch of 32 queries or
//! more (`LANDMARK_STEPS`) first chooses landmarks (`plan::landmarks`) whose bound prunes
//! every leg's search: then each route costs the same, but among routes of equal cost a leg
//! may take another, and its `expanded_nodes` are fewer.

use super::plan::{add_risk, load_map, map_name, planned_properties, turn_costs_of};
use crate::error::{Argument, Error, Result};
use crate::plan::query::{Planned, plan_cells};
use crate::plan::{self, LayeredMap, PlanOptions};
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// One start/goal pair of a routes file.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteQuery {
    /// The route's name (unique in the file).
    pub name: String,
    /// Start, in the file's CRS (or `--crs`).
    pub from: (f64, f64),
    /// Goal.
    pub to: (f64, f64),
}

/// The inputs of `locomap plan --routes`.
pub struct BatchJob<'a> {
    /// Layered map.
    pub map: &'a Path,
    /// The routes file: CSV/Parquet `name,from_x,from_y,to_x,to_y`, or a vector file GDAL reads
    /// whose line features (with a `name`) run from start to goal.
    pub routes: &'a Path,
    /// CRS of a CSV's coordinates (default: the map's); a vector file declares its own.
    pub crs: Option<&'a str>,
    /// Planner settings.
    pub options: PlanOptions,
    /// What never-driven cells cost.
    pub unknown: crate::config::UnknownCost,
    /// Memory limit for the map and the searches.
    pub max_memory: Option<u64>,
    /// Move endpoints on impassable ground to the nearest passable cell.
    pub snap: bool,
    /// UInt8 costs.
    pub quantise: bool,
    /// Turn costs, as in `locomap plan`.
    pub turn_cost: plan::turns::TurnCostArg,
    /// cost + K · sd.
    pub risk: Option<f64>,
    /// Pull every route taut.
    pub any_angle: bool,
    /// Landmarks to choose for the batch: `None` as `landmark_count` decides, `Some(0)` none.
    pub landmarks: Option<usize>,
    /// The routes' GeoJSON; the summary CSV goes beside it ([`summary_path`]).
    pub out: &'a Path,
}

/// What one query came to.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchRow {
    /// The query.
    pub query: RouteQuery,
    /// The route's properties when one was found; else why not.
    pub outcome: std::result::Result<Vec<(&'static str, serde_json::Value)>, String>,
}

/// The batch's rows, the summary's path, and how the work split (seconds; not written to any
/// file, so outputs stay byte-identical).
pub struct BatchReport {
    /// A row per query, in the file's order.
    pub rows: Vec<BatchRow>,
    /// The summary CSV written.
    pub summary: PathBuf,
    /// Reading the map (and its extra bands).
    pub read_s: f64,
    /// Planning every query.
    pub plan_s: f64,
    /// Queries planned at a time.
    pub parallel: usize,
    /// Landmarks chosen (0: none), the seconds choosing them and their surfaces took, and the
    /// cells those searches expanded.
    pub landmarks: (usize, f64, usize),
}

/// Landmarks a batch chooses unless told ([`landmark_count`]): `(queries, landmarks)`, the
/// count from that many queries on. Each step is past the break-even measured on the demo's
/// tracked map at 1 000² and 4 000² (docs/performance.md, "Many routes on one map"): 2
/// landmarks paid for their preprocessing from 28 and 15 queries; going from 2 to 4 paid from
/// ~100 and 46 more; from 4 to 8 only from ~320 and ~650, so no default takes 8.
pub(crate) const LANDMARK_STEPS: [(usize, usize); 2] = [(32, 2), (100, 4)];

/// How many landmarks a batch of `queries` chooses: `requested` if given, else as
/// [`LANDMARK_STEPS`] says; none with turn costs (their search is over (cell,
/// heading)). A request of landmarks with turn costs, or of more than 64, is refused.
pub(crate) fn landmark_count(
    requested: Option<usize>,
    queries: usize,
    turn_costs: bool,
) -> Result<usize> {
    match requested {
        Some(n) if n > 0 && turn_costs => Err(Error::option(
            "landmarks",
            format!(
                "{n}: landmarks bound searches over cells, not the (cell, heading) \
                     search of --turn-cost; give 0 or leave them out"
            ),
        )),
        Some(n) if n > 64 => Err(Error::option(
            "landmarks",
            format!("{n}: at most 64 (each holds 8 B per cell; a few dozen prune as well)"),
        )),
        Some(n) => Ok(n),
        None if turn_costs => Ok(0),
        None => Ok(LANDMARK_STEPS
            .iter()
            .rev()
            .find(|&&(from, _)| queries >= from)
            .map(|&(_, count)| count)
            .unwrap_or(0)),
    }
}

/// Reads the queries of a routes file (see [`BatchJob::routes`]).
pub(crate) fn read_queries(path: &Path) -> Result<(Vec<RouteQuery>, Option<u32>)> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let (queries, epsg) = if ext == "csv" || ext == "parquet" {
        let cols = crate::io::columns::read_columns_with_text(
            path,
            &["from_x", "from_y", "to_x", "to_y"],
            "name",
        )?;
        let n = cols.text.len();
        let q = (0..n)
            .map(|i| RouteQuery {
                name: cols.text[i].trim().to_string(),
                from: (cols.numbers[0][i], cols.numbers[1][i]),
                to: (cols.numbers[2][i], cols.numbers[3][i]),
            })
            .collect::<Vec<_>>();
        (q, None)
    } else {
        let raw = crate::io::vector::read_lines(path, "name")?;
        let q = raw
            .features
            .iter()
            .filter_map(|f| {
                let line: Vec<_> = f.parts.iter().flatten().copied().collect();
                Some(RouteQuery {
                    name: f.attribute.clone().unwrap_or_else(|| f.name.clone()),
                    from: *line.first()?,
                    to: *line.last()?,
                })
            })
            .collect::<Vec<_>>();
        (q, raw.epsg)
    };
    check_queries(path, &queries)?;
    Ok((queries, epsg))
}

/// At least one query; every name non-empty and unique; every coordinate finite.
fn check_queries(path: &Path, queries: &[RouteQuery]) -> Result<()> {
    if queries.is_empty() {
        return Err(Error::input(
            path,
            "routes",
            "no routes (CSV: columns name,from_x,from_y,to_x,to_y; vector: line features from \
             start to goal, with a `name`)",
        ));
    }
    let mut seen = BTreeSet::new();
    for (i, q) in queries.iter().enumerate() {
        let place = format!("route {} (`{}`)", i + 1, q.name);
        if q.name.is_empty() {
            return Err(Error::input(path, place, "has no name"));
        }
        if !seen.insert(q.name.as_str()) {
            return Err(Error::input(path, place, "the name is given twice"));
        }
        let c = [q.from.0, q.from.1, q.to.0, q.to.1];
        if c.iter().any(|v| !v.is_finite()) {
            return Err(Error::input(
                path,
                place,
                format!("coordinates {c:?} are not all numbers"),
            ));
        }
    }
    Ok(())
}

/// Plans every query of the routes file on the map read once, and writes the routes and the
/// summary.
pub fn plan_batch(job: BatchJob) -> Result<BatchReport> {
    super::plan::validate_settings(&job.options, job.turn_cost, job.risk, job.quantise)?;
    let summary = check_outputs(&job)?;
    let (queries, file_epsg) = read_queries(job.routes)?;
    let crs = match (file_epsg, job.crs) {
        (Some(e), _) => Some(format!("EPSG:{e}")),
        (None, c) => c.map(str::to_string),
    };
    let labelled: Vec<(Argument, (f64, f64))> = queries
        .iter()
        .flat_map(|q| {
            let end = |start| Argument::QueryEnd {
                query: q.name.clone(),
                start,
            };
            [(end(true), q.from), (end(false), q.to)]
        })
        .collect();
    let count = landmark_count(
        job.landmarks,
        queries.len(),
        job.turn_cost != plan::turns::TurnCostArg::None,
    )?;
    let started = std::time::Instant::now();
    let (mut map, pts, parallel) =
        read_map_for(&job, (queries.len(), count), &labelled, crs.as_deref())?;
    if let Some(k) = job.risk {
        add_risk(job.map, &mut map, k)?;
    }
    let turn_costs = turn_costs_of(job.map, job.turn_cost)?;
    let read_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let landmarks = choose_landmarks(&job, &map, &labelled, &pts, count);
    let landmarks_s = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let leg = Leg {
        job: &job,
        map: &map,
        name: map_name(job.map, job.out),
        turn_costs: turn_costs.as_ref(),
        landmarks: landmarks.as_ref(),
    };
    let plan_one = |i: usize| -> BatchRow {
        let ends = [
            (labelled[2 * i].0.clone(), pts[2 * i]),
            (labelled[2 * i + 1].0.clone(), pts[2 * i + 1]),
        ];
        let query = queries[i].clone();
        let outcome = leg.plan(&query, &ends);
        BatchRow { query, outcome }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(parallel)
        .build()
        .map_err(|e| Error::Invalid(e.to_string()))?;
    let rows: Vec<BatchRow> =
        pool.install(|| (0..queries.len()).into_par_iter().map(plan_one).collect());
    let plan_s = started.elapsed().as_secs_f64();
    write_routes(job.out, map.grid.epsg, &rows)?;
    write_summary(&summary, &rows)?;
    Ok(BatchReport {
        rows,
        summary,
        read_s,
        plan_s,
        parallel,
        landmarks: landmarks.map_or((0, landmarks_s, 0), |l| {
            (l.cells.len(), landmarks_s, l.expanded)
        }),
    })
}

/// `count` landmarks for the batch, seeded at the first start that resolves (none when no
/// start does, or `count` is 0).
fn choose_landmarks(
    job: &BatchJob,
    map: &LayeredMap,
    labelled: &[(Argument, (f64, f64))],
    pts: &[Point],
    count: usize,
) -> Option<plan::landmarks::Landmarks> {
    if count == 0 {
        return None;
    }
    let seed = (0..pts.len()).step_by(2).find_map(|i| {
        let start = [(labelled[i].0.clone(), pts[i])];
        super::plan::resolve_points(map, &start, job.options.impassable, job.snap)
            .ok()
            .map(|(cells, _)| cells[0])
    })?;
    plan::landmarks::Landmarks::choose(map, &job.options, count, seed)
}

/// The summary's path; a routes file other than GeoJSON, or outputs that would overwrite the
/// routes file, are refused.
fn check_outputs(job: &BatchJob) -> Result<PathBuf> {
    if !matches!(
        job.out.extension().and_then(|e| e.to_str()),
        Some("geojson" | "json")
    ) {
        return Err(Error::option(
            "out",
            format!(
                "{}: the routes of a batch are written as one .geojson",
                job.out.display()
            ),
        ));
    }
    let summary = summary_path(job.out);
    for written in [job.out, summary.as_path()] {
        if same_file(written, job.routes) {
            return Err(Error::option(
                "out",
                format!(
                    "{} would overwrite the routes file {}",
                    written.display(),
                    job.routes.display()
                ),
            ));
        }
    }
    Ok(summary)
}

/// A point in the map's CRS.
type Point = (f64, f64);

/// The map read once, the points in its CRS, and how many searches may run at a time: one per
/// thread (at most one per query), halved until they fit in memory, down to one. With
/// `landmarks`, legs search forward only, and the landmarks' surfaces (and the two searches
/// that build each landmark's) are counted too.
fn read_map_for(
    job: &BatchJob,
    (queries, landmarks): (usize, usize),
    labelled: &[(Argument, (f64, f64))],
    crs: Option<&str>,
) -> Result<(LayeredMap, Vec<Point>, usize)> {
    let precision = if job.quantise {
        plan::Precision::Quantised
    } else {
        plan::Precision::Float32
    };
    // A two-way leg runs on two threads and holds two search states.
    let raster = crate::io::geotiff::Raster::open(job.map)?;
    let cells = raster.grid.cols * raster.grid.rows;
    let states = match landmarks {
        0 => super::plan::search_states(job.options.two_way, cells),
        _ => 1,
    };
    let threads = (rayon::current_num_threads() as u64 / states).max(1) as usize;
    let mut parallel = threads.min(queries).max(1);
    // Per cell: the surfaces, and the least cost from the landmarks while they are chosen.
    let written = match landmarks {
        0 => 0,
        l => plan::landmarks::Landmarks::bytes_per_cell(l) + 4,
    };
    loop {
        let held = (parallel as u64 * states).max(if landmarks > 0 { 2 } else { 0 });
        match LayeredMap::check_memory_of(&raster, job.max_memory, precision, held, written) {
            Ok(()) => {
                let (map, pts) = load_map(
                    job.map,
                    job.unknown,
                    job.quantise,
                    job.max_memory,
                    (1, 0, false),
                    labelled,
                    crs,
                )?;
                return Ok((map, pts, parallel));
            }
            Err(e) if parallel == 1 => return Err(super::plan::one_way_hint(e, states)),
            Err(_) => parallel = (parallel / 2).max(1),
        }
    }
}

/// What every leg of a batch is planned with.
struct Leg<'a> {
    job: &'a BatchJob<'a>,
    map: &'a LayeredMap,
    /// How the routes' `map` property names the map.
    name: String,
    turn_costs: Option<&'a plan::turns::TurnCosts>,
    landmarks: Option<&'a plan::landmarks::Landmarks>,
}

impl Leg<'_> {
    /// One leg: its ends resolved (snapped if asked), planned, and its properties as
    /// `locomap plan` writes them, after its `name`; or why it failed.
    fn plan(
        &self,
        query: &RouteQuery,
        ends: &[(Argument, (f64, f64)); 2],
    ) -> std::result::Result<Vec<(&'static str, serde_json::Value)>, String> {
        let (job, map) = (self.job, self.map);
        super::plan::resolve_points(map, ends, job.options.impassable, job.snap)
            .map_err(|e| match e {
                // The row names the query; the reason names its end by the file's columns.
                Error::Argument {
                    argument: Argument::QueryEnd { start, .. },
                    message,
                } => format!("{}: {message}", if start { "from" } else { "to" }),
                e => e.to_string(),
            })
            .and_then(|(cells, _)| {
                plan_cells(
                    map,
                    (cells[0], cells[1]),
                    &job.options,
                    (self.turn_costs, self.landmarks),
                    job.any_angle,
                )
                .ok_or_else(|| "no route".to_string())
            })
            .map(|p: Planned| {
                let mut props = vec![("name", serde_json::json!(query.name))];
                props.extend(planned_properties(
                    &p,
                    map,
                    &job.options,
                    &self.name,
                    (self.turn_costs, job.risk, job.any_angle),
                ));
                props.push(("coordinates", serde_json::json!(p.route.line(&map.grid))));
                props
            })
    }
}

/// The summary CSV of a batch written to `out`: `<out stem>_summary.csv` beside it.
pub fn summary_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}_summary.csv"))
}

/// Whether two paths name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// One GeoJSON FeatureCollection, a LineString per route found (its `coordinates` property
/// becomes the geometry), written atomically.
fn write_routes(path: &Path, epsg: u32, rows: &[BatchRow]) -> Result<()> {
    let features: Vec<serde_json::Value> = rows
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .map(|props| {
            let mut properties = serde_json::Map::new();
            let mut coords = serde_json::Value::Null;
            for (k, v) in props {
                if *k == "coordinates" {
                    coords = serde_json::json!(
                        v.as_array()
                            .into_iter()
                            .flatten()
                            .map(|p| {
                                let xy = p.as_array().unwrap();
                                let r = |v: &serde_json::Value| {
                                    (v.as_f64().unwrap() * 100.0).round() / 100.0
                                };
                                serde_json::json!([r(&xy[0]), r(&xy[1])])
                            })
                            .collect::<Vec<_>>()
                    );
                } else {
                    properties.insert((*k).to_string(), v.clone());
                }
            }
            serde_json::json!({"type": "Feature", "properties": properties,
                               "geometry": {"type": "LineString", "coordinates": coords}})
        })
        .collect();
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": format!("urn:ogc:def:crs:EPSG::{epsg}")}},
        "features": features,
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| Error::Invalid(e.to_string()))?;
    crate::io::write_atomic(path, format!("{text}\n").as_bytes())
}

/// The summary CSV: a row per query with its outcome.
fn write_summary(path: &Path, rows: &[BatchRow]) -> Result<()> {
    let mut csv = String::from(
        "name,status,reason,from_x,from_y,to_x,to_y,length_m,cost,expanded_nodes,bearing_changes\n",
    );
    let field = |props: &[(&str, serde_json::Value)], k: &str| {
        props
            .iter()
            .find(|(n, _)| *n == k)
            .map(|(_, v)| v.to_string())
            .unwrap_or_default()
    };
    for r in rows {
        let q = &r.query;
        let quoted = format!("\"{}\"", q.name.replace('"', "\"\""));
        let (status, rest) = match &r.outcome {
            Ok(p) => (
                "ok,".to_string(),
                [
                    field(p, "length_m"),
                    field(p, "cost"),
                    field(p, "expanded_nodes"),
                    field(p, "bearing_changes"),
                ]
                .join(","),
            ),
            Err(why) => (
                format!("failed,\"{}\"", why.replace('"', "\"\"")),
                ",,,".to_string(),
            ),
        };
        csv += &format!(
            "{quoted},{status},{},{},{},{},{rest}\n",
            q.from.0, q.from.1, q.to.0, q.to.1
        );
    }
    crate::io::write_atomic(path, csv.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::{LANDMARK_STEPS, landmark_count};

    #[test]
    fn a_batch_gets_landmarks_from_the_break_even_on_and_never_with_turn_costs() {
        assert_eq!(LANDMARK_STEPS, [(32, 2), (100, 4)]);
        assert_eq!(landmark_count(None, 31, false).unwrap(), 0);
        assert_eq!(landmark_count(None, 32, false).unwrap(), 2);
        assert_eq!(landmark_count(None, 99, false).unwrap(), 2);
        assert_eq!(landmark_count(None, 100, false).unwrap(), 4);
        assert_eq!(landmark_count(None, 100_000, false).unwrap(), 4);
        assert_eq!(landmark_count(None, 1000, true).unwrap(), 0);
        assert_eq!(landmark_count(Some(0), 1000, true).unwrap(), 0);
        assert_eq!(landmark_count(Some(3), 1, false).unwrap(), 3);
        assert_eq!(landmark_count(Some(64), 1, false).unwrap(), 64);
        assert!(landmark_count(Some(65), 1, false).is_err());
        assert!(landmark_count(Some(1), 1, true).is_err());
    }
}
