//! `locomap costdist`, `drain` and `corridor`: cost-distance surfaces on a layered map, the
//! paths drained from them, and corridors of near-optimal routes.

use super::Global;
use locomap::ops::costdist::{self, CorridorJob, CostDistJob, DrainJob, MapSettings};
use locomap::plan::PlanOptions;
use locomap::plan::costdist::Towards;
use locomap::{Argument, Error};
use std::path::PathBuf;

/// How the map is read and searched (shared by costdist and corridor).
#[derive(clap::Args)]
pub struct MapFlags {
    /// Layered map from `locomap map` (or any single-band cost raster).
    #[arg(long)]
    map: PathBuf,
    /// CRS of the points, e.g. EPSG:4326 (then X = lon, Y = lat).
    #[arg(long)]
    crs: Option<String>,
    /// 8 or 16 neighbours (16 adds knight moves).
    #[arg(long, default_value_t = locomap::plan::PlanOptions::default().neighbours)]
    neighbours: usize,
    /// Also never enter cells at or above this cost.
    #[arg(long)]
    impassable: Option<f64>,
    /// Never-driven (unknown) cells of a locomap map: `impassable`, or the cost to plan them at.
    #[arg(long, default_value_t = locomap::config::UnknownCost::default())]
    unknown: locomap::config::UnknownCost,
    /// Extra cost per metre.
    #[arg(long, default_value_t = locomap::plan::PlanOptions::default().distance_weight)]
    distance_weight: f64,
    /// Hold the costs as UInt8 codes in 254 levels (a quarter of the memory).
    #[arg(long)]
    quantise: bool,
    /// Refuse (exit 3) when the search would need more memory than this, e.g. 8G.
    #[arg(long, value_parser = super::parse_memory)]
    max_memory: Option<u64>,
    /// Move a point on an impassable cell to the nearest passable one within 50 cells.
    #[arg(long)]
    snap: bool,
}

impl MapFlags {
    fn settings(&self) -> MapSettings<'_> {
        MapSettings {
            map: &self.map,
            crs: self.crs.as_deref(),
            options: PlanOptions {
                neighbours: self.neighbours,
                impassable: self.impassable.unwrap_or(f64::INFINITY),
                distance_weight: self.distance_weight,
                ..PlanOptions::default()
            },
            unknown: self.unknown,
            quantise: self.quantise,
            max_memory: self.max_memory,
            snap: self.snap,
        }
    }
}

/// Flags of `locomap costdist`.
#[derive(clap::Args)]
pub struct CostDistArgs {
    #[command(flatten)]
    map: MapFlags,
    /// A source X,Y: the surface holds the cost of reaching each cell from the nearest source
    /// (repeat for several).
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "to",
        conflicts_with = "to"
    )]
    from: Vec<String>,
    /// A target X,Y: the surface holds the cost of reaching the target from each cell
    /// (on reversed moves; repeat for several).
    #[arg(long, allow_hyphen_values = true)]
    to: Vec<String>,
    /// Stop where the accumulated cost exceeds this (cells beyond stay nodata).
    #[arg(long, allow_negative_numbers = true)]
    max_cost: Option<f64>,
    /// Also write the backlink raster (the move to the next cell towards the sources) for
    /// `locomap drain`.
    #[arg(long)]
    backlink: Option<PathBuf>,
    /// The accumulated-cost raster (Float32 GeoTIFF, nodata -9999).
    #[arg(long)]
    out: PathBuf,
}

/// Writes the surface and prints what it reached.
pub fn exec_costdist(a: CostDistArgs, g: &Global) -> Result<(), Error> {
    let (towards, raw, flag) = if a.from.is_empty() {
        (Towards::ToSources, &a.to, "--to")
    } else {
        (Towards::FromSources, &a.from, "--from")
    };
    let points = raw
        .iter()
        .map(|p| super::parse_xy(flag, p))
        .collect::<Result<Vec<_>, _>>()?;
    let r = costdist::costdist(CostDistJob {
        settings: a.map.settings(),
        points,
        towards,
        max_cost: a.max_cost,
        out: &a.out,
        backlink: a.backlink.as_deref(),
    })?;
    if !g.quiet {
        for s in &r.snapped {
            eprintln!("locomap costdist: {}", super::snap_note(s));
        }
        println!(
            "{}: {} of {} cells reached (cost up to {:.2}), {} nodes expanded",
            a.out.display(),
            r.reached,
            r.cells,
            r.max_reached,
            r.expanded
        );
    }
    Ok(())
}

/// Flags of `locomap drain`.
#[derive(clap::Args)]
pub struct DrainArgs {
    /// Accumulated-cost raster from `locomap costdist`.
    #[arg(long)]
    cum: PathBuf,
    /// Its backlink raster (`costdist --backlink`).
    #[arg(long)]
    backlink: PathBuf,
    /// Where the route ends, on a surface made with `costdist --from`.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "from",
        conflicts_with = "from"
    )]
    to: Option<String>,
    /// Where the route starts, on a surface made with `costdist --to`.
    #[arg(long, allow_hyphen_values = true)]
    from: Option<String>,
    /// CRS of the point, e.g. EPSG:4326.
    #[arg(long)]
    crs: Option<String>,
    /// Output route by extension: .geojson, .gpkg, .gpx.
    #[arg(long)]
    out: PathBuf,
}

/// Writes the drained route and prints its length and cost.
pub fn exec_drain(a: DrainArgs, g: &Global) -> Result<(), Error> {
    let (point, flag, raw) = match (&a.to, &a.from) {
        (Some(t), _) => (Argument::To, "--to", t),
        (None, Some(f)) => (Argument::From, "--from", f),
        (None, None) => unreachable!("clap requires --to or --from"),
    };
    let r = costdist::drain(DrainJob {
        cum: &a.cum,
        backlink: &a.backlink,
        point: (point, super::parse_xy(flag, raw)?),
        crs: a.crs.as_deref(),
        out: &a.out,
    })?;
    if !g.quiet {
        println!(
            "{}: route of {:.0} m ({} cells), cost {:.2}",
            a.out.display(),
            r.length_m,
            r.cells,
            r.cost
        );
    }
    Ok(())
}

/// Flags of `locomap corridor`.
#[derive(clap::Args)]
pub struct CorridorArgs {
    #[command(flatten)]
    map: MapFlags,
    /// Start X,Y.
    #[arg(long, allow_hyphen_values = true)]
    from: String,
    /// Goal X,Y.
    #[arg(long, allow_hyphen_values = true)]
    to: String,
    /// How much dearer than the optimal route a path through a corridor cell may be
    /// (0.05 = 5 %).
    #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
    slack: f64,
    /// The corridor raster: band `excess` = (best cost through the cell) / optimum − 1, in
    /// [0, slack]; nodata -9999 outside.
    #[arg(long)]
    out: PathBuf,
    /// Also draw the corridor and the optimal route here.
    #[arg(long)]
    png: Option<PathBuf>,
}

/// Writes the corridor and prints its size.
pub fn exec_corridor(a: CorridorArgs, g: &Global) -> Result<(), Error> {
    let r = costdist::corridor(CorridorJob {
        settings: a.map.settings(),
        from: super::parse_xy("--from", &a.from)?,
        to: super::parse_xy("--to", &a.to)?,
        slack: a.slack,
        out: &a.out,
        png: a.png.as_deref(),
    })?;
    if !g.quiet {
        for s in &r.snapped {
            eprintln!("locomap corridor: {}", super::snap_note(s));
        }
        println!(
            "{}: {} cells within {:.1} % of the optimum {:.2}, {} nodes expanded",
            a.out.display(),
            r.cells,
            a.slack * 100.0,
            r.optimum,
            r.expanded
        );
    }
    Ok(())
}
