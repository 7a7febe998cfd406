//! `locomap plan`: a route between two points of a map, its GeoJSON (and GPKG, GPX, WGS84
//! copy, figure). The batch run plans its routes through [`route_properties`] too.

use crate::error::{Argument, Error, Result};
use crate::plan::query::{Planned, plan_cells};
use crate::plan::{self, LayeredMap, PlanOptions, Route};
use std::path::Path;

/// The inputs of `locomap plan`.
pub struct PlanJob<'a> {
    /// Layered map (or any single-band cost raster).
    pub map: &'a Path,
    /// Start and goal, in the map's CRS or in `crs`.
    pub from: (f64, f64),
    /// Goal.
    pub to: (f64, f64),
    /// CRS of `from`/`to`, e.g. "EPSG:4326".
    pub crs: Option<&'a str>,
    /// Planner settings.
    pub options: PlanOptions,
    /// What the map's never-driven cells cost (impassable, or a cost).
    pub unknown: crate::config::UnknownCost,
    /// Refuse maps whose planning would need more bytes than this (default: what is available).
    pub max_memory: Option<u64>,
    /// Move an endpoint on impassable ground to the nearest passable cell.
    pub snap: bool,
    /// Hold the costs as UInt8 codes (a quarter of the memory; the route is optimal for the
    /// quantised costs, and says so).
    pub quantise: bool,
    /// Plan over (cell, heading) with this cost per 45° of heading change [cost·m], or the
    /// map's turn costs (`table`).
    pub turn_cost: plan::turns::TurnCostArg,
    /// Plan on cost + K · the map's `cost_sd` band (the confidence of a learned model's table).
    pub risk: Option<f64>,
    /// Pull the grid route taut into straight segments at any bearing (`plan::any_angle`),
    /// never costlier than the grid route.
    pub any_angle: bool,
    /// Draw the route on the map here (with a turn cost, beside the route without one).
    pub png: Option<&'a Path>,
    /// Also write the route in WGS84 here.
    pub wgs84: Option<&'a Path>,
    /// Output GeoJSON.
    pub out: &'a Path,
}

impl PlanJob<'_> {
    /// Checks every option before anything is read; errors name the field.
    pub fn validate(&self) -> Result<()> {
        validate_settings(&self.options, self.turn_cost, self.risk, self.quantise)
    }
}

/// The checks `plan` and `plan --routes` share: the planner's options, a turn cost ≥ 0, a risk
/// factor ≥ 0 and not with quantised costs. Errors name the field.
pub(crate) fn validate_settings(
    options: &PlanOptions,
    turn_cost: plan::turns::TurnCostArg,
    risk: Option<f64>,
    quantise: bool,
) -> Result<()> {
    options.validate()?;
    if let plan::turns::TurnCostArg::Cost(t) = turn_cost
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(Error::option(
            "turn_cost",
            format!("{t}: expected a cost ≥ 0 per 45° of heading change, `table` or `none`"),
        ));
    }
    if let Some(k) = risk {
        if !(k.is_finite() && k >= 0.0) {
            return Err(Error::option(
                "risk",
                format!("{k}: expected a factor K ≥ 0 of the cost's sd"),
            ));
        }
        if quantise {
            return Err(Error::option(
                "risk",
                "cannot be combined with --quantise (the risk raises costs above the \
                 quantised range)",
            ));
        }
    }
    Ok(())
}

/// A planned route and what was written with it.
pub struct PlanReport {
    /// The route.
    pub route: Route,
    /// The GeoJSON properties written.
    pub properties: Vec<(&'static str, serde_json::Value)>,
    /// "--from (…) is on an impassable cell; moved to …" for each endpoint that moved.
    pub snapped: Vec<SnapNote>,
}

/// Reads a map for planning (Float32, or quantised to UInt8) after checking that `searches`
/// searches (each of two states where `two_way` and the map's size make it two-way:
/// [`plan::two_way_applies`]) and `written` bytes per cell of results
/// (`crate::memory::plan_bytes`) fit in memory
/// and that every point (`(flag, (x, y))`, in the map's CRS or in
/// `crs`) lies on it, so a mistyped point fails before a large map is read. Returns the map and
/// the points in its CRS.
pub(crate) fn load_map(
    path: &Path,
    unknown: crate::config::UnknownCost,
    quantise: bool,
    max_memory: Option<u64>,
    (searches, written, two_way): (u64, u64, bool),
    points: &[(Argument, (f64, f64))],
    crs: Option<&str>,
) -> Result<(LayeredMap, Vec<(f64, f64)>)> {
    let precision = if quantise {
        plan::Precision::Quantised
    } else {
        plan::Precision::Float32
    };
    let raster = crate::io::geotiff::Raster::open(path)?;
    let grid = raster.grid;
    let raw: Vec<(f64, f64)> = points.iter().map(|p| p.1).collect();
    let pts = points_in(grid.epsg, &raw, crs)?;
    for ((point, _), &p) in points.iter().zip(&pts) {
        plan::cell_on_grid(&grid, p).map_err(|message| Error::Argument {
            argument: point.clone(),
            message,
        })?;
    }
    let ways = search_states(two_way, grid.cols * grid.rows);
    LayeredMap::check_memory_of(&raster, max_memory, precision, searches * ways, written)
        .map_err(|e| one_way_hint(e, ways))?;
    Ok((LayeredMap::read_raster(&raster, unknown, precision)?, pts))
}

/// A note on a point `--snap` moved, with the point it moved.
pub type SnapNote = (Argument, String);

/// The search states one route on a map of `cells` cells holds at once: two for the two-way
/// search, one forward only.
pub(crate) fn search_states(two_way: bool, cells: usize) -> u64 {
    if plan::two_way_applies(two_way, cells) {
        2
    } else {
        1
    }
}

/// A refusal for memory names the one-way search too when each search holds `ways` = two
/// states.
pub(crate) fn one_way_hint(e: Error, ways: u64) -> Error {
    match e {
        Error::TooBig {
            what,
            estimate,
            limit,
            limit_source,
            way_out,
        } if ways == 2 => Error::TooBig {
            what,
            estimate,
            limit,
            limit_source,
            way_out: format!(
                "search forward only (--one-way: one search state where the two-way search of a \
                 map of 4–256 Mi cells holds two), {way_out}"
            ),
        },
        e => e,
    }
}

/// `points` given in `crs` (`--crs`, e.g. "EPSG:4326"; `None`: already in `epsg`) in EPSG
/// `epsg`.
pub(crate) fn points_in(
    epsg: u32,
    points: &[(f64, f64)],
    crs: Option<&str>,
) -> Result<Vec<(f64, f64)>> {
    let Some(c) = crs else {
        return Ok(points.to_vec());
    };
    let from = crate::geo_crs::parse_epsg(c).ok_or_else(|| Error::Option {
        field: "crs",
        message: format!("`{c}`: expected EPSG:<code>"),
    })?;
    crate::geo_crs::transform(from, epsg, points).map_err(|e| Error::Option {
        field: "crs",
        message: e.to_string(),
    })
}

/// The cells of points (`(argument, (x, y))` in the map's CRS), each on a passable cell or,
/// with `snap`, moved to the nearest one; with a note per moved point.
pub(crate) fn resolve_points(
    map: &LayeredMap,
    points: &[(Argument, (f64, f64))],
    impassable: f64,
    snap: bool,
) -> Result<(Vec<usize>, Vec<SnapNote>)> {
    let mut cells = Vec::new();
    let mut snapped = Vec::new();
    for (point, p) in points {
        let e = plan::resolve_endpoint(map, *p, impassable, snap).map_err(|message| {
            Error::Argument {
                argument: point.clone(),
                message,
            }
        })?;
        if let Some(note) = e.snap_note() {
            snapped.push((point.clone(), note));
        }
        cells.push(e.cell);
    }
    Ok((cells, snapped))
}

/// The properties of a planned route's file (`locomap plan`, and every route of `locomap run`):
/// length, cost, nodes expanded, neighbours, the map (as [`map_name`] names it) and, on a
/// quantised map, what that means for the route.
pub fn route_properties(
    route: &Route,
    opts: &PlanOptions,
    map: &LayeredMap,
    map_name: &str,
) -> Vec<(&'static str, serde_json::Value)> {
    let mut properties = route.properties();
    properties.extend([
        ("expanded_nodes", serde_json::json!(route.expanded)),
        ("neighbours", serde_json::json!(opts.neighbours)),
        ("map", serde_json::json!(map_name)),
    ]);
    if let Some(step) = map.costs.quantised_step() {
        properties.push((
            "costs",
            serde_json::json!(format!(
                "quantised to 254 levels of {step:.6}: the route is optimal for the quantised costs"
            )),
        ));
    }
    properties
}

/// How a route file names its map: by file name when the map lies in the route file's folder
/// (so a run's routes say `layers.tif` wherever the run was written), else by the path as given.
pub fn map_name(map: &Path, route_file: &Path) -> String {
    let folder = |p: &Path| {
        let parent = p.parent().filter(|d| !d.as_os_str().is_empty());
        std::fs::canonicalize(parent.unwrap_or(Path::new("."))).ok()
    };
    match (folder(map), folder(route_file), map.file_name()) {
        (Some(a), Some(b), Some(name)) if a == b => name.to_string_lossy().into_owned(),
        _ => map.display().to_string(),
    }
}

/// Plans an A* route between two points of a map and writes it as GeoJSON.
pub fn plan(job: PlanJob) -> Result<PlanReport> {
    job.validate()?;
    let opts = &job.options;
    let (mut map, pts) = load_map(
        job.map,
        job.unknown,
        job.quantise,
        job.max_memory,
        (1, 0, opts.two_way),
        &[(Argument::From, job.from), (Argument::To, job.to)],
        job.crs,
    )?;
    if let Some(k) = job.risk {
        add_risk(job.map, &mut map, k)?;
    }
    let g = map.grid;
    let (cells, snapped) = resolve_points(
        &map,
        &[(Argument::From, pts[0]), (Argument::To, pts[1])],
        opts.impassable,
        job.snap,
    )?;
    let turn_costs = turn_costs_of(job.map, job.turn_cost)?;
    let planned = plan_cells(
        &map,
        (cells[0], cells[1]),
        opts,
        (turn_costs.as_ref(), None),
        job.any_angle,
    );
    let Some(planned) = planned else {
        return Err(no_route(&job, &map, (cells[0], cells[1]))?);
    };
    let route = &planned.route;
    let line = route.line(&g);
    let properties = planned_properties(
        &planned,
        &map,
        opts,
        &map_name(job.map, job.out),
        (turn_costs.as_ref(), job.risk, job.any_angle),
    );
    if let Some(png) = job.png {
        write_png(
            png,
            &job,
            &map,
            &planned,
            turn_costs.as_ref(),
            (cells[0], cells[1]),
        )?;
    }
    crate::io::vector::write_route(job.out, g.epsg, &line, &properties)?;
    if let Some(w) = job.wgs84 {
        let ll = crate::geo_crs::to_wgs84(g.epsg, &line).map_err(|e| Error::gdal(w, e))?;
        crate::io::vector::write_route(w, 4326, &ll, &properties)?;
    }
    Ok(PlanReport {
        route: planned.route,
        properties,
        snapped,
    })
}

/// The error when no route joins the ends, with the classes that close it off and the figure
/// of the blocking cells (`super::no_route::explain`).
fn no_route(job: &PlanJob, map: &LayeredMap, ends: (usize, usize)) -> Result<Error> {
    let why = super::no_route::explain(job.map, map, ends, &job.options, job.out)?;
    let between = format!(
        "no route from ({:.1}, {:.1}) to ({:.1}, {:.1}) on {}",
        job.from.0,
        job.from.1,
        job.to.0,
        job.to.1,
        job.map.display()
    );
    Ok(Error::NoResult(match why {
        Some((sentence, png)) => {
            format!(
                "{between}: {sentence}. The blocking cells: {}",
                png.display()
            )
        }
        // The surfaces reach the goal where A* did not: cannot happen; say what is known.
        None => between,
    }))
}

/// The route's figure (`--png`): the route over the map, beside the grid route it was pulled
/// from (`--any-angle`) or the route without turn costs (`--turn-cost`).
fn write_png(
    png: &Path,
    job: &PlanJob,
    map: &LayeredMap,
    planned: &Planned,
    turn_costs: Option<&plan::turns::TurnCosts>,
    (from, to): (usize, usize),
) -> Result<()> {
    let (g, turning) = (map.grid, planned.turning);
    let mut lines = vec![(
        match (turn_costs, turning) {
            (Some(t), Some((units, _))) => format!("{}: {units:.0} × 45°", t.describe()),
            _ if job.any_angle => "any-angle route".to_string(),
            _ => "planned route".to_string(),
        },
        planned.route.line(&g),
    )];
    if job.any_angle {
        lines.push(("grid route".to_string(), planned.grid_route.line(&g)));
    } else if turning.is_some() {
        let plain = plan::turns::astar_turns(
            map,
            from,
            to,
            &job.options,
            &plan::turns::TurnCosts::Uniform(0.0),
        )
        .expect("a route with turn costs is a route without");
        lines.push((
            format!("no turn cost: {:.0} × 45°", plain.turn_units),
            plain.route.line(&g),
        ));
    }
    crate::report::routes_png::write_routes_png(
        png,
        map,
        &format!(
            "{}: cost {:.1}",
            job.map
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
            planned.route.cost
        ),
        &lines,
    )
}

/// Adds K · the map's `cost_sd` band to its costs (`--risk K`), or says the map has none.
pub(crate) fn add_risk(path: &Path, map: &mut LayeredMap, k: f64) -> Result<()> {
    let sd =
        plan::turns::read_extra_band(path, crate::costmap::SD_BAND, "cost sd", "a finite sd ≥ 0")?
            .ok_or_else(|| Error::Option {
                field: "risk",
                message: format!(
                    "{} has no `{}` band (`locomap map` writes it when a learned cost model \
                     filled the table: `[table] fill_model`)",
                    path.display(),
                    crate::costmap::SD_BAND
                ),
            })?;
    map.add_risk(&sd, k as f32);
    Ok(())
}

/// The turn costs `--turn-cost` asks for: none, a number, or the map's `turn_cost` band.
pub(crate) fn turn_costs_of(
    path: &Path,
    arg: plan::turns::TurnCostArg,
) -> Result<Option<plan::turns::TurnCosts>> {
    use plan::turns::{TurnCostArg, TurnCosts};
    Ok(match arg {
        TurnCostArg::None => None,
        TurnCostArg::Cost(t) => Some(TurnCosts::Uniform(t)),
        TurnCostArg::Table => Some(TurnCosts::PerCell(
            plan::turns::read_turn_band(path)?.ok_or_else(|| Error::Option {
                field: "turn_cost",
                message: format!(
                    "`table`: {} has no `{}` band (`locomap map` writes it when the cost table \
                     has turn costs, as tables estimated from drives do); give a cost per 45° \
                     instead",
                    path.display(),
                    crate::costmap::TURN_BAND
                ),
            })?,
        )),
    })
}

/// The properties of a planned route's file: [`route_properties`], then the risk factor, the
/// turning (with turn costs) and the grid route's figures (with `--any-angle`).
pub(crate) fn planned_properties(
    p: &Planned,
    map: &LayeredMap,
    opts: &PlanOptions,
    map_name: &str,
    (turn_costs, risk, any_angle): (Option<&plan::turns::TurnCosts>, Option<f64>, bool),
) -> Vec<(&'static str, serde_json::Value)> {
    use plan::turns::TurnCosts;
    let round = |v: f64, scale: f64| serde_json::json!((v * scale).round() / scale);
    let mut properties = route_properties(&p.route, opts, map, map_name);
    if any_angle {
        let (changes, _) = plan::any_angle::bearing_changes(map, &p.route.cells);
        let (grid_changes, _) = plan::any_angle::bearing_changes(map, &p.grid_route.cells);
        properties.extend([
            ("any_angle", serde_json::json!(true)),
            ("bearing_changes", serde_json::json!(changes)),
            ("grid_length_m", round(p.grid_route.length_m, 100.0)),
            ("grid_cost", round(p.grid_route.cost, 1000.0)),
            ("grid_bearing_changes", serde_json::json!(grid_changes)),
        ]);
    }
    if let Some(k) = risk {
        properties.push(("risk_sd_factor", serde_json::json!(k)));
    }
    if let (Some(t), Some((units, penalty))) = (turn_costs, p.turning) {
        properties.extend([
            (
                "turn_cost_per_45deg",
                match t {
                    TurnCosts::Uniform(c) => serde_json::json!(c),
                    TurnCosts::PerCell(_) => serde_json::json!("table"),
                },
            ),
            ("turns_45deg", round(units, 1000.0)),
            ("turn_penalty", round(penalty, 1000.0)),
        ]);
    }
    properties
}
