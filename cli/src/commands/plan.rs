//! `locomap plan`: an A* route on a layered cost map.

use super::Global;
use locomap::Error;
use locomap::ops::plan::{PlanJob, plan};
use locomap::plan::PlanOptions;
use std::path::PathBuf;

/// Flags of `locomap plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Layered map from `locomap map` (or any single-band cost raster).
    #[arg(long)]
    map: PathBuf,
    /// Start X,Y (in the map's CRS, or in --crs).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "routes")]
    from: Option<String>,
    /// Goal X,Y.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "routes")]
    to: Option<String>,
    /// Many routes on the map read once, instead of --from/--to: a CSV (or Parquet) with
    /// columns name,from_x,from_y,to_x,to_y (in the map's CRS, or in --crs), or a vector file
    /// GDAL reads whose line features run from start to goal, each with a `name`. Writes one
    /// GeoJSON (a feature per route found) and a summary CSV beside it
    /// (<out stem>_summary.csv).
    #[arg(long, conflicts_with_all = ["from", "to", "png", "wgs84"])]
    routes: Option<PathBuf>,
    /// CRS of --from/--to, e.g. EPSG:4326 (then X = lon, Y = lat).
    #[arg(long)]
    crs: Option<String>,
    /// 8 or 16 neighbours (16 adds knight moves).
    #[arg(long, default_value_t = locomap::plan::PlanOptions::default().neighbours)]
    neighbours: usize,
    /// Also never enter cells at or above this cost (for foreign cost rasters that mark
    /// impassable ground by a value; a locomap map marks it itself).
    #[arg(long)]
    impassable: Option<f64>,
    /// Never-driven (unknown) cells of a locomap map: `impassable`, or the cost to plan them at.
    #[arg(long, default_value_t = locomap::config::UnknownCost::default())]
    unknown: locomap::config::UnknownCost,
    /// Refuse (exit 3) when planning would need more memory than this, e.g. 8G or 500M
    /// (default: the memory available).
    #[arg(long, value_parser = super::parse_memory)]
    max_memory: Option<u64>,
    /// Extra cost per metre, preferring shorter routes.
    #[arg(long, default_value_t = locomap::plan::PlanOptions::default().distance_weight)]
    distance_weight: f64,
    /// Move a start or goal on an impassable cell to the nearest passable one within 50 cells
    /// (and say so).
    #[arg(long)]
    snap: bool,
    /// Hold the costs as UInt8 codes in 254 levels (a quarter of the memory, for maps too
    /// large for Float32); the route is then optimal for the quantised costs, and says so.
    #[arg(long)]
    quantise: bool,
    /// Plan over (cell, heading) with a cost per 45° of heading change (cost·m; the first move
    /// is free of turning): `table` (the map's `turn_cost` band, each land cover's turn cost
    /// estimated from the drives), a number such as 2 (everywhere), or `none`.
    #[arg(long, allow_negative_numbers = true, default_value = "none")]
    turn_cost: locomap::plan::turns::TurnCostArg,
    /// Plan on cost + K · sd, the map's `cost_sd` band (maps of tables a learned model filled:
    /// `[table] fill_model`), so less certain terrain weighs more.
    #[arg(long, allow_negative_numbers = true)]
    risk: Option<f64>,
    /// Search forward only, on one thread, with one search state instead of two (8 B per
    /// cell less). By default A* runs from both ends at once on two threads on maps of 4 Mi
    /// to 256 Mi cells (forward only on smaller and larger ones); the route's cost is the same
    /// (with --turn-cost the search is always forward only).
    #[arg(long)]
    one_way: bool,
    /// Keep the search's grid route, cell by cell on the grid's 8 (16) bearings, instead of
    /// pulling it taut (the default).
    #[arg(long, conflicts_with = "any_angle")]
    grid: bool,
    /// The paper's A* (its §4.5): the grid route, searched forward only (--grid --one-way),
    /// without turn costs or risk.
    #[arg(long, conflicts_with_all = ["any_angle", "turn_cost", "risk"])]
    paper: bool,
    /// With --routes: landmarks to choose before the routes are planned (0: none), each a
    /// Dijkstra search over the whole map in both directions, whose bound then prunes every
    /// route's search (8 B per cell and landmark). Default: none below 32 routes, 2 from 32,
    /// 4 from 100.
    #[arg(long, requires = "routes")]
    landmarks: Option<usize>,
    /// Pull the grid route taut (the default; --grid keeps the grid route): straight segments
    /// at any bearing between cell centres, each charged by the cells it crosses in its own
    /// heading, never costlier than the grid route (greedy, not the optimum among any-angle
    /// routes: docs/method.md).
    #[arg(long)]
    any_angle: bool,
    /// Draw the route on the map (with --turn-cost, beside the route without turn costs).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Also write the route in WGS84 lon/lat here.
    #[arg(long)]
    wgs84: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Output route by extension: .geojson (LineString in the map's CRS), .gpkg (layer
    /// `route`), .gpx (a route in WGS84).
    #[arg(long)]
    out: PathBuf,
}

/// Plans, writes the route and prints its length, cost and search effort.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let options = PlanOptions {
        neighbours: a.neighbours,
        impassable: a.impassable.unwrap_or(f64::INFINITY),
        distance_weight: a.distance_weight,
        two_way: !(a.one_way || a.paper),
    };
    if let Some(routes) = &a.routes {
        return batch(&a, routes, options, g);
    }
    let r = plan(PlanJob {
        map: &a.map,
        from: super::parse_xy("--from", a.from.as_deref().unwrap_or_default())?,
        to: super::parse_xy("--to", a.to.as_deref().unwrap_or_default())?,
        crs: a.crs.as_deref(),
        options,
        unknown: a.unknown,
        max_memory: a.max_memory,
        snap: a.snap,
        quantise: a.quantise,
        turn_cost: a.turn_cost,
        risk: a.risk,
        any_angle: !(a.grid || a.paper),
        png: a.png.as_deref(),
        wgs84: a.wgs84.as_deref(),
        out: &a.out,
    })?;
    if !g.quiet {
        for s in &r.snapped {
            eprintln!("locomap plan: {}", super::snap_note(s));
        }
        if let Some((_, note)) = r.properties.iter().find(|(k, _)| *k == "costs") {
            eprintln!("locomap plan: costs {}", note.as_str().unwrap_or_default());
        }
    }
    if a.json {
        let summary: serde_json::Map<String, serde_json::Value> = r
            .properties
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        println!("{}", serde_json::Value::Object(summary));
    } else if !g.quiet {
        println!(
            "{}: route of {:.0} m, cost {:.2}, {} nodes expanded ({} neighbours)",
            a.out.display(),
            r.route.length_m,
            r.route.cost,
            r.route.expanded,
            a.neighbours
        );
    }
    Ok(())
}

/// `plan --routes`: every route of the file, then a line per route (or the summary as JSON).
///
/// Long: maps the flags to the batch job's fields and prints one line (or JSON object) per route; the planning is `ops::plan_batch`'s.
fn batch(
    a: &Args,
    routes: &std::path::Path,
    options: PlanOptions,
    g: &Global,
) -> Result<(), Error> {
    let r = locomap::ops::plan_batch::plan_batch(locomap::ops::plan_batch::BatchJob {
        map: &a.map,
        routes,
        crs: a.crs.as_deref(),
        options,
        unknown: a.unknown,
        max_memory: a.max_memory,
        snap: a.snap,
        quantise: a.quantise,
        turn_cost: a.turn_cost,
        risk: a.risk,
        any_angle: !(a.grid || a.paper),
        landmarks: a.landmarks,
        out: &a.out,
    })?;
    let found = r.rows.iter().filter(|row| row.outcome.is_ok()).count();
    if a.json {
        let rows: Vec<serde_json::Value> = r
            .rows
            .iter()
            .map(|row| match &row.outcome {
                Ok(p) => serde_json::Value::Object(
                    p.iter()
                        .filter(|(k, _)| *k != "coordinates")
                        .map(|(k, v)| (k.to_string(), v.clone()))
                        .collect(),
                ),
                Err(why) => serde_json::json!({"name": row.query.name, "error": why}),
            })
            .collect();
        println!("{}", serde_json::Value::Array(rows));
    } else if !g.quiet {
        for row in &r.rows {
            match &row.outcome {
                Ok(p) => {
                    let get = |k: &str| {
                        p.iter()
                            .find(|(n, _)| *n == k)
                            .and_then(|(_, v)| v.as_f64())
                            .unwrap_or(f64::NAN)
                    };
                    println!(
                        "  {}: {:.0} m, cost {:.2}, {} nodes expanded",
                        row.query.name,
                        get("length_m"),
                        get("cost"),
                        get("expanded_nodes")
                    );
                }
                Err(why) => println!("  {}: {why}", row.query.name),
            }
        }
        println!(
            "{}: {found} of {} routes; {} (summary)",
            a.out.display(),
            r.rows.len(),
            r.summary.display()
        );
    }
    if !g.quiet {
        let (landmarks, landmarks_s, expanded) = r.landmarks;
        let chosen = if landmarks > 0 {
            format!(
                ", {landmarks} landmarks chosen in {landmarks_s:.2} s ({expanded} nodes expanded)"
            )
        } else {
            String::new()
        };
        eprintln!(
            "locomap plan: map read in {:.2} s{chosen}, {} routes planned in {:.2} s ({} at a time)",
            r.read_s,
            r.rows.len(),
            r.plan_s,
            r.parallel
        );
    }
    if found < r.rows.len() {
        return Err(Error::NoResult(format!(
            "{} of {} routes not found (the others are in {}; why, in {})",
            r.rows.len() - found,
            r.rows.len(),
            a.out.display(),
            r.summary.display()
        )));
    }
    Ok(())
}
