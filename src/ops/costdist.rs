//! `locomap costdist`, `drain` and `corridor` on files: read the map, place the points, run
//! [`crate::plan::costdist`], write the rasters (tiled GeoTIFF, atomically) or the path.

use super::plan::{load_map, resolve_points};
use crate::config::UnknownCost;
use crate::error::{Argument, Error, Result};
use crate::io::geotiff::{self, GridSpec, WriteOptions};
use crate::plan::costdist::{self, DrainError, Towards};
use crate::plan::{LayeredMap, PlanOptions};
use std::path::Path;

/// Nodata of the Float32 surfaces and corridors (the map layout's).
const NODATA: f32 = crate::costmap::NODATA;

/// What a map is read as, and how far the search may reach.
pub struct MapSettings<'a> {
    /// The layered map (or a single-band cost raster).
    pub map: &'a Path,
    /// CRS of the points (default: the map's).
    pub crs: Option<&'a str>,
    /// Neighbours, impassable threshold, distance weight.
    pub options: PlanOptions,
    /// What never-driven cells of a locomap map cost.
    pub unknown: UnknownCost,
    /// Hold the costs as UInt8 codes.
    pub quantise: bool,
    /// Refuse when the search would need more bytes than this.
    pub max_memory: Option<u64>,
    /// Move points on impassable cells to the nearest passable one.
    pub snap: bool,
}

impl MapSettings<'_> {
    /// The metadata every output of these settings carries.
    fn metadata(&self, map: &LayeredMap) -> Vec<(&'static str, String)> {
        let mut m = vec![
            ("MAP", self.map.display().to_string()),
            ("NEIGHBOURS", self.options.neighbours.to_string()),
            ("DISTANCE_WEIGHT", self.options.distance_weight.to_string()),
        ];
        if let Some(step) = map.costs.quantised_step() {
            m.push(("COSTS", format!("quantised to 254 levels of {step}")));
        }
        m
    }

    /// Checks the search options (neighbours, impassable, distance weight).
    fn check_options(&self) -> Result<()> {
        self.options.validate()
    }
}

/// A `locomap costdist` job.
pub struct CostDistJob<'a> {
    /// Map and search settings.
    pub settings: MapSettings<'a>,
    /// The sources (X, Y).
    pub points: Vec<(f64, f64)>,
    /// Cost from the sources (`--from`) or to them (`--to`).
    pub towards: Towards,
    /// Stop where the accumulated cost exceeds this.
    pub max_cost: Option<f64>,
    /// The accumulated-cost raster to write.
    pub out: &'a Path,
    /// The backlink raster to write, if asked.
    pub backlink: Option<&'a Path>,
}

/// What `costdist` did.
pub struct CostDistReport {
    /// Cells reached.
    pub reached: usize,
    /// Cells of the map.
    pub cells: usize,
    /// Nodes the search expanded.
    pub expanded: usize,
    /// The largest accumulated cost written.
    pub max_reached: f64,
    /// Notes on points moved by `--snap`.
    pub snapped: Vec<super::plan::SnapNote>,
}

/// Computes and writes a cost-distance surface (and its backlinks).
pub fn costdist(job: CostDistJob) -> Result<CostDistReport> {
    let st = &job.settings;
    st.check_options()?;
    if let Some(c) = job.max_cost
        && (c.is_nan() || c < 0.0)
    {
        return Err(Error::Option {
            field: "max_cost",
            message: format!("{c}: must be ≥ 0"),
        });
    }
    let sources = match job.towards {
        Towards::FromSources => Argument::From,
        Towards::ToSources => Argument::To,
    };
    let named: Vec<(Argument, (f64, f64))> =
        job.points.iter().map(|&p| (sources.clone(), p)).collect();
    let (map, pts) = load_map(
        st.map,
        st.unknown,
        st.quantise,
        st.max_memory,
        (1, 5, false),
        &named,
        st.crs,
    )?;
    let named: Vec<(Argument, (f64, f64))> = pts.iter().map(|&p| (sources.clone(), p)).collect();
    let (cells, snapped) = resolve_points(&map, &named, st.options.impassable, st.snap)?;
    let max_cost = job.max_cost.unwrap_or(f64::INFINITY);
    let s = costdist::surface(&map, &cells, &st.options, max_cost, job.towards)
        .ok_or_else(|| Error::Invalid("a source is off the map".into()))?;
    let mut metadata = st.metadata(&map);
    metadata.extend([
        ("COSTDIST_DIRECTION", job.towards.word().to_string()),
        (
            "COSTDIST_SOURCES",
            job.points
                .iter()
                .map(|p| format!("{} {}", p.0, p.1))
                .collect::<Vec<_>>()
                .join("; "),
        ),
    ]);
    if let Some(c) = job.max_cost {
        metadata.push(("MAX_COST", c.to_string()));
    }
    let reached = s.cost.iter().filter(|v| !v.is_nan()).count();
    let max_reached = s
        .cost
        .iter()
        .filter(|v| !v.is_nan())
        .fold(0f32, |a, &b| a.max(b)) as f64;
    if let Some(bl) = job.backlink {
        let mut m = metadata.clone();
        m.push(("BACKLINK_CODES", costdist::BACKLINK_CODES.to_string()));
        write_u8(bl, &map.grid, "backlink", &s.backlink, &m)?;
    }
    let expanded = s.expanded;
    let mut cost = s.cost;
    for v in cost.iter_mut().filter(|v| v.is_nan()) {
        *v = NODATA;
    }
    write_f32(job.out, &map.grid, "cost_distance", &cost, &metadata)?;
    Ok(CostDistReport {
        reached,
        cells: cost.len(),
        expanded,
        max_reached,
        snapped,
    })
}

fn write_f32(
    path: &Path,
    grid: &GridSpec,
    band: &str,
    values: &[f32],
    metadata: &[(&str, String)],
) -> Result<()> {
    let options = WriteOptions {
        nodata: Some(NODATA as f64),
        palette: None,
        metadata,
        ..Default::default()
    };
    geotiff::write_band_strips(path, grid, band, values, &options)
}

fn write_u8(
    path: &Path,
    grid: &GridSpec,
    band: &str,
    values: &[u8],
    metadata: &[(&str, String)],
) -> Result<()> {
    let options = WriteOptions {
        nodata: Some(costdist::UNREACHED as f64),
        palette: None,
        metadata,
        ..Default::default()
    };
    geotiff::write_band_strips(path, grid, band, values, &options)
}

/// A `locomap drain` job.
pub struct DrainJob<'a> {
    /// The surface from `costdist`.
    pub cum: &'a Path,
    /// Its backlink raster.
    pub backlink: &'a Path,
    /// The point to drain from: the route's end ([`Argument::To`]) on a surface from the
    /// sources, its start ([`Argument::From`]) on a surface towards them; and its X, Y.
    pub point: (Argument, (f64, f64)),
    /// CRS of the point (default: the rasters').
    pub crs: Option<&'a str>,
    /// The route to write (.geojson, .gpkg, .gpx).
    pub out: &'a Path,
}

/// What `drain` wrote.
pub struct DrainReport {
    /// Route length [m].
    pub length_m: f64,
    /// Its cost (the surface at the point).
    pub cost: f64,
    /// Cells on it.
    pub cells: usize,
}

/// Which way the backlinks run (metadata `COSTDIST_DIRECTION`); the point must be given as
/// the end the route does not share with the sources (`--to` for a surface from them).
fn drain_direction(job: &DrainJob) -> Result<Towards> {
    let direction = geotiff::metadata_item(job.backlink, "COSTDIST_DIRECTION")?;
    let towards = match direction.as_deref() {
        Some("from") => Towards::FromSources,
        Some("to") => Towards::ToSources,
        _ => {
            return Err(Error::input(
                job.backlink,
                "metadata COSTDIST_DIRECTION",
                "missing: not a backlink raster written by `locomap costdist --backlink`",
            ));
        }
    };
    let (expected, flag, ends) = match towards {
        Towards::FromSources => (Argument::To, "--to", "ends"),
        Towards::ToSources => (Argument::From, "--from", "starts"),
    };
    if job.point.0 != expected {
        return Err(Error::Argument {
            argument: job.point.0.clone(),
            message: format!(
                "{} holds the cost {} its sources, so drain takes {flag} (where the route {ends})",
                job.backlink.display(),
                towards.word(),
            ),
        });
    }
    Ok(towards)
}

/// Follows the backlinks from a point to the sources and writes the route in travel order.
pub fn drain(job: DrainJob) -> Result<DrainReport> {
    let cum = geotiff::read_band::<f32>(job.cum, 1)?;
    let links = geotiff::read_band::<u8>(job.backlink, 1)?;
    let g = cum.grid;
    if links.grid != g {
        return Err(Error::input(
            job.backlink,
            "grid",
            format!(
                "is not the grid of {} ({} × {} cells vs {} × {}, or another origin, cell or CRS)",
                job.cum.display(),
                links.grid.cols,
                links.grid.rows,
                g.cols,
                g.rows
            ),
        ));
    }
    same_costdist_run(job.cum, job.backlink)?;
    let towards = drain_direction(&job)?;
    let (point, xy) = job.point;
    let p = super::plan::points_in(g.epsg, &[xy], job.crs)?;
    let (col, row) = g.cell_of(p[0].0, p[0].1).ok_or_else(|| Error::Argument {
        argument: point.clone(),
        message: format!("({}, {}) is off the surface's grid", xy.0, xy.1),
    })?;
    let start = row * g.cols + col;
    let mut cells = costdist::drain(&links.values, g.cols, g.rows, start).map_err(|e| match e {
        DrainError::NotReached => Error::Argument {
            argument: point,
            message: format!(
                "({}, {}) was not reached by the surface (beyond its --max-cost, or cut off by \
                 impassable cells and nodata)",
                xy.0, xy.1
            ),
        },
        DrainError::BadCode(c, r, code) => Error::input(
            job.backlink,
            format!("cell (col {c}, row {r})"),
            format!(
                "backlink code {code} is not a move (codes: {})",
                costdist::BACKLINK_CODES
            ),
        ),
        DrainError::Broken(c, r) => Error::input(
            job.backlink,
            format!("cell (col {c}, row {r})"),
            "its backlink leaves the grid, loops, or leads to a cell not reached",
        ),
    })?;
    if towards == Towards::FromSources {
        cells.reverse();
    }
    let cost = cum.values[start] as f64;
    let line: Vec<(f64, f64)> = cells
        .iter()
        .map(|&i| g.cell_centre(i % g.cols, i / g.cols))
        .collect();
    let length_m: f64 = line
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .sum();
    let properties = [
        (
            "length_m",
            serde_json::json!((length_m * 100.0).round() / 100.0),
        ),
        ("cost", serde_json::json!((cost * 1000.0).round() / 1000.0)),
        (
            "cost_distance",
            serde_json::json!(job.cum.display().to_string()),
        ),
    ];
    crate::io::vector::write_route(job.out, g.epsg, &line, &properties)?;
    Ok(DrainReport {
        length_m,
        cost,
        cells: cells.len(),
    })
}

/// The metadata items that say which `costdist` run wrote a surface or its backlinks.
const RUN_KEYS: [&str; 7] = [
    "MAP",
    "NEIGHBOURS",
    "DISTANCE_WEIGHT",
    "COSTS",
    "COSTDIST_DIRECTION",
    "COSTDIST_SOURCES",
    "MAX_COST",
];

/// Refuses a surface and a backlink raster that two different `costdist` runs wrote (another
/// map, sources, direction, neighbours, distance weight, quantisation or cost limit): draining
/// one by the other's links gives a route whose cost belongs to neither.
fn same_costdist_run(cum: &Path, backlink: &Path) -> Result<()> {
    let (ma, mb) = (
        geotiff::metadata_items(cum)?,
        geotiff::metadata_items(backlink)?,
    );
    let value = |m: &[(String, String)], key: &str| {
        m.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    };
    for key in RUN_KEYS {
        let (a, b) = (value(&ma, key), value(&mb, key));
        if a != b {
            let show = |v: &Option<String>| match v {
                Some(v) => format!("`{v}`"),
                None => "none".to_string(),
            };
            return Err(Error::input(
                backlink,
                format!("metadata {key}"),
                format!(
                    "{} where the surface {} has {}: the two rasters come from different \
                     `locomap costdist` runs; give the --backlink file of the run that wrote \
                     the surface",
                    show(&b),
                    cum.display(),
                    show(&a)
                ),
            ));
        }
    }
    Ok(())
}

/// A `locomap corridor` job.
pub struct CorridorJob<'a> {
    /// Map and search settings.
    pub settings: MapSettings<'a>,
    /// Start X, Y.
    pub from: (f64, f64),
    /// Goal X, Y.
    pub to: (f64, f64),
    /// How much dearer than the optimum a path through a corridor cell may be (0.05 = 5 %).
    pub slack: f64,
    /// The corridor raster to write.
    pub out: &'a Path,
    /// Also draw it here.
    pub png: Option<&'a Path>,
}

/// What `corridor` wrote.
pub struct CorridorReport {
    /// The optimal route's cost.
    pub optimum: f64,
    /// Cells in the corridor.
    pub cells: usize,
    /// Nodes the three searches expanded.
    pub expanded: usize,
    /// Notes on points moved by `--snap`, each with the point it moved.
    pub snapped: Vec<super::plan::SnapNote>,
}

/// Computes and writes the corridor between two points.
pub fn corridor(job: CorridorJob) -> Result<CorridorReport> {
    let st = &job.settings;
    st.check_options()?;
    if !(job.slack >= 0.0 && job.slack.is_finite()) {
        return Err(Error::Option {
            field: "slack",
            message: format!("{}: must be a finite number ≥ 0", job.slack),
        });
    }
    let (map, pts) = load_map(
        st.map,
        st.unknown,
        st.quantise,
        st.max_memory,
        (2, 5, false),
        &[(Argument::From, job.from), (Argument::To, job.to)],
        st.crs,
    )?;
    let (cells, snapped) = resolve_points(
        &map,
        &[(Argument::From, pts[0]), (Argument::To, pts[1])],
        st.options.impassable,
        st.snap,
    )?;
    let c =
        costdist::corridor(&map, cells[0], cells[1], job.slack, &st.options).ok_or_else(|| {
            Error::NoResult(format!(
                "no route from ({}, {}) to ({}, {}) on {}, so no corridor",
                job.from.0,
                job.from.1,
                job.to.0,
                job.to.1,
                st.map.display()
            ))
        })?;
    let mut metadata = st.metadata(&map);
    metadata.extend([
        ("CORRIDOR_FROM", format!("{} {}", job.from.0, job.from.1)),
        ("CORRIDOR_TO", format!("{} {}", job.to.0, job.to.1)),
        ("CORRIDOR_SLACK", job.slack.to_string()),
        ("CORRIDOR_OPTIMUM", c.optimum.to_string()),
    ]);
    let report = CorridorReport {
        optimum: c.optimum,
        cells: c.cells,
        expanded: c.expanded,
        snapped,
    };
    if let Some(png) = job.png {
        let passable: Vec<bool> = (0..c.excess.len())
            .map(|i| crate::plan::passable(&map, i, st.options.impassable))
            .collect();
        crate::report::corridor_png::write_corridor_png(
            png,
            &crate::report::corridor_png::CorridorFigure {
                size: (map.grid.cols, map.grid.rows, map.grid.cell_m),
                excess: &c.excess,
                passable: &passable,
                route: &c.route,
                slack: job.slack,
                title: &format!(
                    "Corridor: {} cells within {:.0} % of the optimum ({:.1})",
                    c.cells,
                    job.slack * 100.0,
                    c.optimum
                ),
            },
        )?;
    }
    let mut excess = c.excess;
    for v in excess.iter_mut().filter(|v| v.is_nan()) {
        *v = NODATA;
    }
    write_f32(job.out, &map.grid, "excess", &excess, &metadata)?;
    Ok(report)
}
