//! One file per subcommand: its flags (a clap `Args` struct) and an `exec` that turns them
//! into the library's options, calls one library function and prints what it returned.

mod check;
mod compare;
mod costdist;
mod coverage;
mod demo;
mod features;
mod ingest;
mod map;
mod models;
mod plan;
mod run;
mod simulate;
mod site;
mod survey;
mod table;
mod terrain;
mod validate;

use clap::Subcommand;
use locomap::{Argument, Error};

/// Flags every subcommand takes.
#[derive(clap::Args)]
pub struct Global {
    /// Print less (errors only), no progress bars.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    pub quiet: bool,
    /// Print more: a line per stage and platform as it finishes (run, demo).
    #[arg(short, long, global = true)]
    pub verbose: bool,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Write the simulated demo world (site, recordings, expert paths, ground truth).
    ///
    /// Example: locomap simulate --out /tmp/world --seed 42
    Simulate(simulate::Args),
    /// Generate the demo world if it is missing, then run the demo run config.
    Demo(demo::Args),
    /// Locomotion features from a GNSS + IMU recording: one row per grid time.
    ///
    /// Writes t, x, y, heading_deg, speed_mps, sal (or sparc), stability, dropped (empty, or
    /// gap / intervention / gmm_gnss / gmm_imu).
    ///
    /// Example: locomap features --gnss recordings/sample/gnss.csv --imu recordings/sample/imu.csv
    /// --platform platforms/tracked.toml --site rasters/seetal/site.toml --out /tmp/samples.csv
    Features(features::Args),
    /// A ROS bag's GNSS and IMU topics as Parquet recordings (ROS 1 .bag, MCAP, .db3, or a ROS 2
    /// bag folder); lists the bag's topics first.
    ///
    /// Writes gnss.parquet (t, lat, lon, alt [, speed_mps]) and imu.parquet (t, gx, gy, gz, ax,
    /// ay, az [, roll]).
    ///
    /// Example: locomap ingest --bag tests/fixtures/bags/drive_mcap --out /tmp/drive
    Ingest(ingest::Args),
    /// Horn slope, aspect and gradient bands of a DEM (for inspection in QGIS).
    ///
    /// Writes a tiled GeoTIFF with bands slope_deg, aspect_deg, dz_dx, dz_dy.
    ///
    /// Example: locomap terrain --dem rasters/seetal/dem.tif --out /tmp/terrain.tif
    Terrain(terrain::Args),
    /// Build a platform's cost table from its recordings (or fill a hand-edited one).
    ///
    /// Example: locomap table --config demo.toml --platform tracked --out cost_tables/tracked
    #[command(args_conflicts_with_subcommands = true)]
    Table(table::Args),
    /// Validate a platform's cost table on held-out path segments (paper Table 7), with
    /// repeated hold-outs.
    ///
    /// Writes validation.csv, validation_repeats.csv and validation_<k>.png.
    ///
    /// Example: locomap validate --config demo.toml --platform tracked
    Validate(validate::Args),
    /// Benchmark the learned cost models (linear, gp, bcm) on a platform's samples:
    /// leave-one-class-out error, the correctness ratio R, and R as the drives are added.
    ///
    /// Writes models.csv, models_classes.csv, models_over_time.csv, models_timing.csv and
    /// models.png.
    ///
    /// Example: locomap models --config demo.toml --platform tracked
    Models(models::Args),
    /// Layered, direction-dependent cost map: one Float32 band per heading plus max_uphill.
    ///
    /// Example: locomap map --site rasters/seetal/site.toml --table cost_tables/tracked/cost_table.json
    /// --out /tmp/tracked_layers.tif
    Map(map::Args),
    /// Join the tiles of `locomap map --tile I/N` into one map (through a GDAL VRT), after
    /// checking they are all the tiles of one map.
    ///
    /// Example: locomap mosaic --out /tmp/layers.tif /tmp/tile_1.tif /tmp/tile_2.tif
    Mosaic(map::MosaicArgs),
    /// A* route on a layered cost map.
    ///
    /// Example: locomap plan --map out/demo/tracked/layers.tif --from 469163,5215971
    /// --to 470105,5216601 --out /tmp/route.geojson
    Plan(plan::Args),
    /// Cost-distance surface: the least accumulated cost from sources (--from) to every cell,
    /// or from every cell to targets (--to), on the layered map (each step in its heading's
    /// layer), like GRASS r.cost.
    ///
    /// Writes a Float32 GeoTIFF (band cost_distance, nodata -9999) and with --backlink the move
    /// towards the sources per cell, for `locomap drain`.
    ///
    /// Example: locomap costdist --map out/demo/tracked/layers.tif --from 469163,5215971
    /// --out /tmp/cum.tif --backlink /tmp/dir.tif
    Costdist(costdist::CostDistArgs),
    /// The optimal route from a cost-distance surface: follows the backlinks from a point to
    /// the surface's sources.
    ///
    /// Example: locomap drain --cum /tmp/cum.tif --backlink /tmp/dir.tif --to 470105,5216601
    /// --out /tmp/drained.geojson
    Drain(costdist::DrainArgs),
    /// Corridor of near-optimal routes: the cells whose best route from --from to --to through
    /// them costs at most (1 + slack) × the optimum.
    ///
    /// Writes a Float32 GeoTIFF, band excess = cost through the cell / optimum − 1.
    ///
    /// Example: locomap corridor --map out/demo/tracked/layers.tif --from 469163,5215971
    /// --to 470105,5216601 --slack 0.05 --out /tmp/corridor.tif
    Corridor(costdist::CorridorArgs),
    /// Compare a planned route with expert paths: lengths, costs, Fréchet distance, cost APE.
    ///
    /// Example: locomap compare --map out/demo/tracked/layers.tif --planned /tmp/route.geojson
    /// --experts recordings/tracked/experts/expert_1.geojson --out /tmp/routes.csv
    Compare(compare::Args),
    /// Run every platform of a run config through every stage (cost table, validation, layered
    /// map, planned routes, expert comparison), platforms in parallel, and write the report.
    ///
    /// Outputs appear only when every platform succeeded: <output>/<platform>/,
    /// <cost_tables>/<platform>/, <output>/report.html, report.md and summary.json.
    ///
    /// Example: locomap run --config demo.toml --out /tmp/run
    Run(run::Args),
    /// What a platform's drives measured: per class its samples, provenance and share of the
    /// map, and the share of the map whose cost rests on measurement, filling or nothing.
    ///
    /// Writes coverage.csv, coverage.tif (bands basis, measured_headings) and coverage.png into
    /// --out (default: the platform's output folder). Needs a finished `locomap run`.
    ///
    /// Example: locomap coverage --config demo.toml --platform ackermann
    Coverage(coverage::Args),
    /// Plan a survey drive: a route within a length budget that drives the classes a platform
    /// has not measured yet (fewer than --min-samples windows), weighted by the map area they
    /// cover.
    ///
    /// Writes the route (GeoJSON, one feature per leg; target stretches carry their class),
    /// <stem>_classes.csv (expected samples per class) and <stem>.png beside it.
    ///
    /// Example: locomap survey --config demo.toml --platform ackermann --from 469163,5215971
    /// --budget-m 3000 --out /tmp/survey.geojson
    Survey(survey::Args),
    /// Check configs without running anything (platform, site or run config).
    Check(check::Args),
    /// A site from off-the-shelf rasters: `locomap site init --dem DEM --land-cover LC
    /// --preset worldcover|corine [--ways ROADS] --out site.toml`.
    Site(site::Args),
}

impl Command {
    /// Runs the subcommand.
    pub fn exec(self, g: &Global) -> Result<(), Error> {
        match self {
            Command::Simulate(a) => simulate::exec(a, g),
            Command::Demo(a) => demo::exec(a, g),
            Command::Features(a) => features::exec(a, g),
            Command::Ingest(a) => ingest::exec(a, g),
            Command::Terrain(a) => terrain::exec(a, g),
            Command::Table(a) => table::exec(a, g),
            Command::Validate(a) => validate::exec(a, g),
            Command::Models(a) => models::exec(a, g),
            Command::Map(a) => map::exec(a, g),
            Command::Mosaic(a) => map::exec_mosaic(a, g),
            Command::Plan(a) => plan::exec(a, g),
            Command::Costdist(a) => costdist::exec_costdist(a, g),
            Command::Drain(a) => costdist::exec_drain(a, g),
            Command::Corridor(a) => costdist::exec_corridor(a, g),
            Command::Compare(a) => compare::exec(a, g),
            Command::Run(a) => run::exec(a, g),
            Command::Check(a) => check::exec(a, g),
            Command::Coverage(a) => coverage::exec(a, g),
            Command::Survey(a) => survey::exec(a, g),
            Command::Site(a) => site::exec(a, g),
        }
    }
}

/// `--max-memory`: a size such as 8G, 500M or a number of bytes.
/// The flag (or positional argument) a library call's [`Argument`] came from.
pub fn flag_of(argument: &Argument) -> String {
    match argument {
        Argument::From => "--from".into(),
        Argument::To => "--to".into(),
        Argument::QueryEnd { query, start } => {
            format!("--routes {query} {}", if *start { "from" } else { "to" })
        }
        Argument::Tiles => "TILE".into(),
    }
}

/// A note on a point that `--snap` moved, the point named by its flag.
pub fn snap_note((argument, note): &(Argument, String)) -> String {
    format!("{} {note}", flag_of(argument))
}

pub fn parse_memory(s: &str) -> Result<u64, String> {
    locomap::bytes::parse_size(s)
        .ok_or_else(|| format!("`{s}`: expected a size such as 8G, 500M or 123456"))
}

/// "X,Y" as two finite numbers.
pub fn parse_xy(flag: &str, s: &str) -> Result<(f64, f64), Error> {
    let bad = || Error::Flag {
        flag: flag.into(),
        message: format!("`{s}`: expected X,Y (two numbers separated by a comma)"),
    };
    let (x, y) = s.split_once(',').ok_or_else(bad)?;
    let (x, y): (f64, f64) = (
        x.trim().parse().map_err(|_| bad())?,
        y.trim().parse().map_err(|_| bad())?,
    );
    if !x.is_finite() || !y.is_finite() {
        return Err(bad());
    }
    Ok((x, y))
}

/// How a raster is written, shared by `map`, `mosaic` and `terrain`.
#[derive(clap::Args, Debug, Clone)]
pub struct RasterWriteArgs {
    /// Block compression: `deflate` (what every reader knows), `zstd` (faster; older readers
    /// lack it) or `none`.
    #[arg(long, default_value = locomap::io::geotiff::Compression::default().as_str())]
    pub compress: locomap::io::geotiff::Compression,
    /// Threads compressing blocks, and computing them for `map` and `terrain` (default: all
    /// cores); the file is the same whatever the number.
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
}

/// `--threads`: a number ≥ 1.
fn parse_threads(s: &str) -> Result<usize, String> {
    s.parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| format!("`{s}`: expected a number of threads ≥ 1"))
}
