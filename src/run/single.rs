//! The single-stage subcommands as library calls (`features`, `terrain`, `table`, `validate`,
//! `map`, `plan`, `compare`, `table fill`): each takes its inputs and options, runs its stage
//! and writes its files. The CLI only turns flags into these options and prints the result.

use crate::config::{PlatformConfig, RunConfig, SiteConfig, paper};
use crate::costmap::MapSummary;
use crate::error::{Error, Result};
use crate::io::geotiff::GridSpec;
use crate::pipeline::{self, PlatformTable, RecordingSamples, Validation};
use crate::plan::{self, LayeredMap, PlanOptions, Route, compare};
use crate::recording::ReadOptions;
use crate::table::{self, CostTable, FillRules, LandCover};
use indicatif::ProgressBar;
use std::path::{Path, PathBuf};

/// The inputs of `locomap features`.
pub struct FeaturesJob<'a> {
    /// The GNSS and IMU streams (two tables or a bag).
    pub streams: pipeline::Streams<'a>,
    /// Operator interventions.
    pub interventions: Option<&'a Path>,
    /// Platform config (the method's defaults without one).
    pub platform: Option<&'a Path>,
    /// Site config whose CRS the positions are projected into (else the first fix's UTM zone).
    pub site: Option<&'a Path>,
    /// Units and column names.
    pub options: ReadOptions,
    /// Output samples (.csv or .parquet).
    pub out: &'a Path,
    /// Refuse recordings expected to need more bytes than this (default: what is available).
    pub max_memory: Option<u64>,
}

/// Reads, extracts, masks and GMM-filters one recording and writes its samples; `step` is told
/// what is being done (for a spinner). A recording expected to need more memory than there is
/// is refused first (exit 3), not read until an allocation fails.
pub fn features(job: FeaturesJob, step: &dyn Fn(&str)) -> Result<RecordingSamples> {
    crate::memory::check(
        "reading the recording".into(),
        pipeline::streams_bytes(&job.streams),
        job.max_memory,
        "split the recording into shorter files (by time), or run where more memory is free",
    )?;
    let platform = match job.platform {
        Some(p) => PlatformConfig::load(p)?,
        None => PlatformConfig::generic(),
    };
    let epsg = match job.site {
        Some(s) => {
            let site = SiteConfig::load(s)?;
            Some(crate::io::geotiff::open_projected(&site.dem_path())?.1.epsg)
        }
        None => None,
    };
    let files = pipeline::RecordingFiles {
        streams: job.streams,
        interventions: job.interventions,
        options: job.options,
    };
    step("features: reading the recording");
    let mut rec = pipeline::recording_samples(&files, &platform, epsg, 0)?;
    step("features: cleaning");
    pipeline::filter_outliers(&mut rec.samples, &platform)?;
    pipeline::write_samples(job.out, &rec.samples, &platform)?;
    Ok(rec)
}

/// What `locomap ingest` wrote.
#[derive(Debug, Clone)]
pub struct Ingested {
    /// The GNSS recording written (`gnss.parquet`).
    pub gnss: PathBuf,
    /// The IMU recording written (`imu.parquet`).
    pub imu: PathBuf,
    /// The streams read.
    pub streams: crate::recording::bag::BagStreams,
}

/// Reads a bag's GNSS and IMU topics and writes them as the canonical Parquet recordings
/// `gnss.parquet` (t, lat, lon, alt [, speed_mps]) and `imu.parquet` (t, gx, gy, gz, ax, ay, az
/// [, roll]) in `out`, both or neither (written beside, then moved in).
pub fn ingest(
    bag: &Path,
    topics: &crate::recording::bag::BagTopics,
    gap_periods: f64,
    out: &Path,
) -> Result<Ingested> {
    use crate::io::table::{TableColumn, write_table};
    use crate::recording::bag;
    let opened = bag::Bag::open(bag)?;
    let streams = bag::read(&opened, topics, gap_periods)?;
    let f = |name: &str, v: &[f64]| TableColumn::f64(name, v.to_vec(), 9);
    let g = &streams.gnss;
    let mut gnss_cols = vec![
        f("t", &g.t),
        f("lat", &g.lat),
        f("lon", &g.lon),
        f("alt", &g.alt),
    ];
    if let Some(s) = &g.speed_mps {
        gnss_cols.push(f("speed_mps", s));
    }
    let i = &streams.imu;
    let mut imu_cols = vec![
        f("t", &i.t),
        f("gx", &i.gx),
        f("gy", &i.gy),
        f("gz", &i.gz),
        f("ax", &i.ax),
        f("ay", &i.ay),
        f("az", &i.az),
    ];
    if let Some(r) = &i.roll {
        imu_cols.push(f("roll", r));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let staging = tempfile::Builder::new()
        .prefix(".locomap-ingest-")
        .tempdir_in(out)
        .map_err(|e| Error::io(out, e))?;
    let names = ["gnss.parquet", "imu.parquet"];
    write_table(&staging.path().join(names[0]), &gnss_cols)?;
    write_table(&staging.path().join(names[1]), &imu_cols)?;
    for n in names {
        let target = out.join(n);
        std::fs::rename(staging.path().join(n), &target).map_err(|e| Error::io(&target, e))?;
    }
    Ok(Ingested {
        gnss: out.join(names[0]),
        imu: out.join(names[1]),
        streams,
    })
}

/// Horn slope, aspect and gradient bands of a DEM (`locomap terrain`), warped to its UTM zone
/// first when `reproject` is set, computed and compressed by `threads` threads (all cores by
/// default; the bytes are the same whatever the number). Returns the grid written.
pub fn terrain(
    dem: &Path,
    reproject: bool,
    out: &Path,
    progress: Option<&ProgressBar>,
    compress: crate::io::geotiff::Compression,
    threads: Option<usize>,
) -> Result<GridSpec> {
    let warped;
    let src = if reproject {
        warped = crate::terrain::raster::warp_to_utm(dem)?;
        warped.path()
    } else {
        dem
    };
    let threads = threads.unwrap_or_else(rayon::current_num_threads).max(1);
    thread_pool(threads)?.install(|| {
        crate::terrain::raster::write_terrain(src, out, progress, compress, Some(threads))
    })
}

/// A rayon pool of `threads` workers (the stages that take `--threads`).
fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("a pool of {threads} threads: {e}")))
}

/// What `table` and `validate` write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableOutputs {
    /// The cost-table files and their figures.
    Table,
    /// The validation files and their figures.
    Validation,
}

/// What [`table_or_validation`] built.
pub struct TableReport {
    /// The folder written.
    pub dir: PathBuf,
    /// The platform's table and what it was built from.
    pub table: PlatformTable,
    /// The validation, when it was asked for.
    pub validation: Option<Validation>,
}

/// The run config at `config`, its site, and the table of its platform `platform` (recordings
/// read, cleaned and classified once, the validation segments held out).
pub fn platform_table_of(
    config: &Path,
    platform: &str,
) -> Result<(RunConfig, SiteConfig, PlatformTable)> {
    platform_table_frozen(config, platform, None)
}

/// [`platform_table_of`], cleaned by the frozen cleaning of the table in `frozen` (its
/// `table_state.json`: GMM mixtures and hold-out) when given.
pub fn platform_table_frozen(
    config: &Path,
    platform: &str,
    frozen: Option<&Path>,
) -> Result<(RunConfig, SiteConfig, PlatformTable)> {
    let state = frozen.map(super::update::read_state).transpose()?;
    let run = RunConfig::load(config)?;
    pipeline::find_platform(&run, platform)?;
    let site = SiteConfig::load(&run.resolve(&run.site))?;
    let mut rasters = crate::terrain::raster::SiteRasters::open(&site)?;
    let data =
        pipeline::platform_samples_with(&run, &site, &mut rasters, platform, state.as_ref())?;
    let t = pipeline::platform_table(data, &site)?;
    Ok((run, site, t))
}

/// Reads, cleans and classifies a platform's recordings once, builds its table, and writes the
/// table files or the validation files into `out` (default: the run config's
/// `cost_tables/<platform>`).
pub fn table_or_validation(
    config: &Path,
    platform: &str,
    out: Option<&Path>,
    what: TableOutputs,
    frozen: Option<&Path>,
) -> Result<TableReport> {
    let (run, site, t) = platform_table_frozen(config, platform, frozen)?;
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => run.resolve(&run.cost_tables).join(platform),
    };
    let validation = match what {
        TableOutputs::Table => {
            pipeline::write_table_files(&dir, &t)?;
            crate::report::figures::write_table_figures(
                &dir,
                &t.table,
                &t.data.samples,
                t.data.epsg,
            )?;
            None
        }
        TableOutputs::Validation => {
            let v = pipeline::validate_platform(&t, &site, &|| {})?;
            pipeline::write_validation_files(&dir, &v)?;
            crate::report::figures::write_validation_figures(&dir, &t.table.platform, &v.scores)?;
            Some(v)
        }
    };
    Ok(TableReport {
        dir,
        table: t,
        validation,
    })
}

/// The inputs of `locomap map`.
pub struct MapJob<'a> {
    /// Site config (DEM and land cover on one grid).
    pub site: &'a Path,
    /// Cost table (`cost_table.json` or a long CSV).
    pub table: &'a Path,
    /// Output GeoTIFF.
    pub out: &'a Path,
    /// Heading layers: 4, 8 or 16.
    pub headings: usize,
    /// Also write a UInt8 copy here.
    pub uint8: Option<&'a Path>,
    /// What never-driven classes are on the map.
    pub unknown: crate::config::UnknownCost,
    /// Preview PNG.
    pub preview: &'a Path,
    /// Advanced once per raster block.
    pub progress: Option<&'a ProgressBar>,
    /// A tiled GeoTIFF, or a Cloud-Optimised GeoTIFF (overviews, statistics).
    pub format: MapFormat,
    /// Block compression.
    pub compress: crate::io::geotiff::Compression,
    /// Threads computing blocks (rayon) and compressing them (GDAL); `None`: all cores.
    pub threads: Option<usize>,
    /// Write only tile I of N ([`crate::costmap::tile_rows`]), for `locomap mosaic`.
    pub tile: Option<(usize, usize)>,
}

/// The file format of `locomap map`'s output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapFormat {
    /// A tiled GeoTIFF (256 × 256 blocks).
    #[default]
    GTiff,
    /// A Cloud-Optimised GeoTIFF through GDAL's COG driver, written from a temporary tiled
    /// GeoTIFF beside it.
    Cog,
}

impl MapFormat {
    /// `gtiff` or `cog`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "gtiff" | "tif" | "geotiff" => Some(Self::GTiff),
            "cog" => Some(Self::Cog),
            _ => None,
        }
    }
}

/// Writes the layered map of a table on a site, its preview, and a QGIS style beside each map
/// file. As a COG the map is written to a temporary tiled GeoTIFF beside `out` first (removed
/// afterwards, also on failure). A long-CSV table is named
/// after its folder (`cost_tables/<platform>/…`).
pub fn map(job: MapJob) -> Result<MapSummary> {
    let site = SiteConfig::load(job.site)?;
    let legend: Vec<LandCover> = site.legend.iter().map(LandCover::from).collect();
    let platform = job
        .table
        .parent()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let table = table::io::load_table(job.table, &legend, &paper::SLOPE_EDGES_DEG, &platform)?;
    let source = match job.format {
        MapFormat::GTiff => None,
        MapFormat::Cog => Some(crate::io::geotiff::cog_source_beside(job.out)?),
    };
    // Blocks computed by `threads` rayon workers and compressed by as many GDAL threads (all
    // cores by default); the bytes written are the same whatever the number.
    let threads = job
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    let s = thread_pool(threads)?.install(|| {
        crate::costmap::write_layers(
            &site.dem_path(),
            &site.land_cover_path(),
            &site.blocked_codes(),
            &table,
            source.as_deref().unwrap_or(job.out),
            &crate::costmap::MapOptions {
                headings: job.headings,
                uint8: job.uint8,
                unknown: job.unknown,
                preview: true,
                progress: job.progress,
                compress: job.compress,
                threads: Some(threads),
                tile: job.tile,
            },
        )
    })?;
    if let Some(src) = &source {
        crate::io::geotiff::copy_to_cog(src, job.out, job.compress, Some(threads))?;
    }
    use crate::costmap::qml;
    qml::write_style(job.out, &qml::float_map_style(job.headings + 1))?;
    if let Some(u8_path) = job.uint8 {
        qml::write_style(u8_path, &qml::uint8_map_style(job.headings + 1))?;
    }
    if let Some(p) = &s.preview {
        crate::report::costmap_png::write_costmap_png(job.preview, p, &table.platform)?;
        if !p.sd.is_empty() {
            crate::report::costmap_png::write_confidence_png(
                &crate::report::costmap_png::confidence_path(job.preview),
                p,
                &table.platform,
            )?;
        }
    }
    Ok(s)
}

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
    /// Draw the route on the map here (with a turn cost, beside the route without one).
    pub png: Option<&'a Path>,
    /// Also write the route in WGS84 here.
    pub wgs84: Option<&'a Path>,
    /// Output GeoJSON.
    pub out: &'a Path,
}

/// A planned route and what was written with it.
pub struct PlanReport {
    /// The route.
    pub route: Route,
    /// The GeoJSON properties written.
    pub properties: Vec<(&'static str, serde_json::Value)>,
    /// "--from (…) is on an impassable cell; moved to …" for each endpoint that moved.
    pub snapped: Vec<String>,
}

/// Reads a map for planning (Float32, or quantised to UInt8) after checking that `searches`
/// searches and `written` bytes per cell of results (`crate::memory::plan_bytes`) fit in memory
/// and that every point (`(flag, (x, y))`, in the map's CRS or in
/// `crs`) lies on it, so a mistyped point fails before a large map is read. Returns the map and
/// the points in its CRS.
pub(crate) fn load_map(
    path: &Path,
    unknown: crate::config::UnknownCost,
    quantise: bool,
    max_memory: Option<u64>,
    (searches, written): (u64, u64),
    points: &[(&str, (f64, f64))],
    crs: Option<&str>,
) -> Result<(LayeredMap, Vec<(f64, f64)>)> {
    let precision = if quantise {
        plan::Precision::Quantised
    } else {
        plan::Precision::Float32
    };
    let (_, grid) = crate::io::geotiff::open_projected(path)?;
    let raw: Vec<(f64, f64)> = points.iter().map(|p| p.1).collect();
    let pts = points_in(grid.epsg, &raw, crs)?;
    for (&(flag, _), &p) in points.iter().zip(&pts) {
        plan::cell_on_grid(&grid, p).map_err(|message| Error::Flag {
            flag: flag.into(),
            message,
        })?;
    }
    LayeredMap::check_memory(path, max_memory, precision, searches, written)?;
    Ok((LayeredMap::read_as(path, unknown, precision)?, pts))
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
    let from = crate::geo_crs::parse_epsg(c).ok_or_else(|| Error::Flag {
        flag: "--crs".into(),
        message: format!("`{c}`: expected EPSG:<code>"),
    })?;
    crate::geo_crs::transform(from, epsg, points).map_err(|e| Error::Flag {
        flag: "--crs".into(),
        message: e.to_string(),
    })
}

/// The cells of points (`(flag, (x, y))` in the map's CRS), each on a passable cell or, with
/// `snap`, moved to the nearest one; with a note per moved point.
pub(crate) fn resolve_points(
    map: &LayeredMap,
    points: &[(&str, (f64, f64))],
    impassable: f64,
    snap: bool,
) -> Result<(Vec<usize>, Vec<String>)> {
    let mut cells = Vec::new();
    let mut snapped = Vec::new();
    for &(flag, p) in points {
        let e =
            plan::resolve_endpoint(map, p, impassable, snap).map_err(|message| Error::Flag {
                flag: flag.into(),
                message,
            })?;
        if let Some(note) = e.snap_note() {
            snapped.push(format!("{flag} {note}"));
        }
        cells.push(e.cell);
    }
    Ok((cells, snapped))
}

/// Plans an A* route between two points of a map and writes it as GeoJSON.
pub fn plan(job: PlanJob) -> Result<PlanReport> {
    let opts = &job.options;
    if ![8, 16].contains(&opts.neighbours) {
        return Err(Error::Flag {
            flag: "--neighbours".into(),
            message: format!("{}: expected 8 or 16", opts.neighbours),
        });
    }
    use plan::turns::{TurnCostArg, TurnCosts};
    if let TurnCostArg::Cost(t) = job.turn_cost
        && !(t.is_finite() && t >= 0.0)
    {
        return Err(Error::Flag {
            flag: "--turn-cost".into(),
            message: format!(
                "{t}: expected a cost ≥ 0 per 45° of heading change, `table` or `none`"
            ),
        });
    }
    if let Some(k) = job.risk {
        if !(k.is_finite() && k >= 0.0) {
            return Err(Error::Flag {
                flag: "--risk".into(),
                message: format!("{k}: expected a factor K ≥ 0 of the cost's sd"),
            });
        }
        if job.quantise {
            return Err(Error::Flag {
                flag: "--risk".into(),
                message: "cannot be combined with --quantise (the risk raises costs above the \
                          quantised range)"
                    .into(),
            });
        }
    }
    let (mut map, pts) = load_map(
        job.map,
        job.unknown,
        job.quantise,
        job.max_memory,
        (1, 0),
        &[("--from", job.from), ("--to", job.to)],
        job.crs,
    )?;
    if let Some(k) = job.risk {
        let sd = plan::turns::read_extra_band(
            job.map,
            crate::costmap::SD_BAND,
            "cost sd",
            "a finite sd ≥ 0",
        )?
        .ok_or_else(|| Error::Flag {
            flag: "--risk".into(),
            message: format!(
                "{} has no `{}` band (`locomap map` writes it when a learned cost model filled \
                 the table: `[table] fill_model`)",
                job.map.display(),
                crate::costmap::SD_BAND
            ),
        })?;
        map.add_risk(&sd, k as f32);
    }
    let g = map.grid;
    let (cells, snapped) = resolve_points(
        &map,
        &[("--from", pts[0]), ("--to", pts[1])],
        opts.impassable,
        job.snap,
    )?;
    let turn_costs = match job.turn_cost {
        TurnCostArg::None => None,
        TurnCostArg::Cost(t) => Some(TurnCosts::Uniform(t)),
        TurnCostArg::Table => Some(TurnCosts::PerCell(
            plan::turns::read_turn_band(job.map)?.ok_or_else(|| Error::Flag {
                flag: "--turn-cost".into(),
                message: format!(
                    "`table`: {} has no `{}` band (`locomap map` writes it when the cost table \
                     has turn costs, as tables estimated from drives do); give a cost per 45° \
                     instead",
                    job.map.display(),
                    crate::costmap::TURN_BAND
                ),
            })?,
        )),
    };
    let planned = match &turn_costs {
        None => plan::astar(&map, cells[0], cells[1], opts).map(|r| (r, None)),
        Some(t) => plan::turns::astar_turns(&map, cells[0], cells[1], opts, t)
            .map(|r| (r.route, Some((r.turn_units, r.turn_penalty)))),
    };
    let Some((route, turning)) = planned else {
        let why = super::no_route::explain(job.map, &map, (cells[0], cells[1]), opts, job.out)?;
        return Err(Error::NoResult(match why {
            Some((sentence, png)) => format!(
                "no route from ({:.1}, {:.1}) to ({:.1}, {:.1}) on {}: {sentence}. The blocking \
                 cells: {}",
                job.from.0,
                job.from.1,
                job.to.0,
                job.to.1,
                job.map.display(),
                png.display()
            ),
            // The surfaces reach the goal where A* did not: cannot happen; say what is known.
            None => format!(
                "no route from ({:.1}, {:.1}) to ({:.1}, {:.1}) on {}",
                job.from.0,
                job.from.1,
                job.to.0,
                job.to.1,
                job.map.display()
            ),
        }));
    };
    let line = route.line(&g);
    let mut properties = route.properties();
    properties.extend([
        ("expanded_nodes", serde_json::json!(route.expanded)),
        ("neighbours", serde_json::json!(opts.neighbours)),
        ("map", serde_json::json!(job.map.display().to_string())),
    ]);
    if let Some(k) = job.risk {
        properties.push(("risk_sd_factor", serde_json::json!(k)));
    }
    if let Some(step) = map.costs.quantised_step() {
        properties.push((
            "costs",
            serde_json::json!(format!(
                "quantised to 254 levels of {step:.6}: the route is optimal for the quantised costs"
            )),
        ));
    }
    if let (Some(t), Some((units, penalty))) = (&turn_costs, turning) {
        properties.extend([
            (
                "turn_cost_per_45deg",
                match t {
                    TurnCosts::Uniform(c) => serde_json::json!(c),
                    TurnCosts::PerCell(_) => serde_json::json!("table"),
                },
            ),
            (
                "turns_45deg",
                serde_json::json!((units * 1000.0).round() / 1000.0),
            ),
            (
                "turn_penalty",
                serde_json::json!((penalty * 1000.0).round() / 1000.0),
            ),
        ]);
    }
    if let Some(png) = job.png {
        let mut lines = vec![(
            match (&turn_costs, turning) {
                (Some(t), Some((units, _))) => format!("{}: {units:.0} × 45°", t.describe()),
                _ => "planned route".to_string(),
            },
            line.clone(),
        )];
        if turning.is_some() {
            let plain =
                plan::turns::astar_turns(&map, cells[0], cells[1], opts, &TurnCosts::Uniform(0.0))
                    .expect("a route with turn costs is a route without");
            lines.push((
                format!("no turn cost: {:.0} × 45°", plain.turn_units),
                plain.route.line(&g),
            ));
        }
        crate::report::routes_png::write_routes_png(
            png,
            &map,
            &format!(
                "{}: cost {:.1}",
                job.map
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                route.cost
            ),
            &lines,
        )?;
    }
    plan::paths::write_route(job.out, g.epsg, &line, &properties)?;
    if let Some(w) = job.wgs84 {
        let ll = crate::geo_crs::to_wgs84(g.epsg, &line).map_err(|e| Error::gdal(w, e))?;
        plan::paths::write_route(w, 4326, &ll, &properties)?;
    }
    Ok(PlanReport {
        route,
        properties,
        snapped,
    })
}

/// What [`compare`] found.
pub struct CompareReport {
    /// The planned route's row, then one per expert (the paper's Tables 8–9).
    pub rows: Vec<compare::PathRow>,
    /// Paths that came in another CRS and were reprojected: (file, its EPSG).
    pub reprojected: Vec<(PathBuf, u32)>,
    /// How files were read: "holds 3 paths", "2 parts joined end to end" (file, what).
    pub notes: Vec<(PathBuf, String)>,
    /// The map's EPSG (what they were reprojected to).
    pub map_epsg: u32,
}

/// Compares a planned route with expert paths on a map, writes the CSV and, if asked, the
/// figure of the routes on the map.
pub fn compare(
    map_path: &Path,
    planned: &Path,
    experts: &[PathBuf],
    spacing: f64,
    png: Option<&Path>,
    out: &Path,
) -> Result<CompareReport> {
    use crate::config::UnknownCost;
    if spacing.is_nan() || spacing <= 0.0 {
        return Err(Error::Flag {
            flag: "--spacing".into(),
            message: format!("{spacing}: must be > 0"),
        });
    }
    // Never-driven cells count like impassable ones (cost 1, and counted) on the paths.
    let map = LayeredMap::read(map_path, UnknownCost::Impassable)?;
    let (mut reprojected, mut notes) = (Vec::new(), Vec::new());
    let mut read = |path: &Path| -> Result<Vec<plan::paths::MapPath>> {
        let paths = plan::paths::read_paths_on(path, &map.grid)?;
        if let Some(from) = paths[0].reprojected_from {
            reprojected.push((path.to_path_buf(), from));
        }
        if paths.len() > 1 {
            notes.push((path.to_path_buf(), format!("holds {} paths", paths.len())));
        } else if let Some(n) = &paths[0].note {
            notes.push((path.to_path_buf(), n.clone()));
        }
        Ok(paths)
    };
    let p = read(planned)?.swap_remove(0).points;
    let mut lines = Vec::new();
    for e in experts {
        lines.extend(read(e)?.into_iter().map(|m| (m.name, m.points)));
    }
    let rows = compare::compare_paths(&map, &p, &lines, spacing);
    compare::write_rows(out, &rows)?;
    if let Some(png) = png {
        let title = map_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut drawn = vec![("planned".to_string(), p)];
        drawn.extend(lines);
        crate::report::routes_png::write_routes_png(png, &map, &title, &drawn)?;
    }
    Ok(CompareReport {
        rows,
        reprojected,
        notes,
        map_epsg: map.grid.epsg,
    })
}

/// Fills the unknown cells of a hand-edited long table by the table rules and writes it as
/// `cost_table.csv` columns. Land covers come from the site's legend (blocked ones cost 1) or,
/// without a site, from the file; slope edges from the file's min/max columns or the paper's.
pub fn fill_table(
    input: &Path,
    out: &Path,
    site: Option<&Path>,
    rules: FillRules,
) -> Result<CostTable> {
    if !(0.0..=1.0).contains(&rules.fallback_cost) {
        return Err(Error::Flag {
            flag: "--fallback".into(),
            message: format!("{} is outside [0, 1]", rules.fallback_cost),
        });
    }
    let legend: Option<Vec<LandCover>> = match site {
        Some(s) => Some(
            SiteConfig::load(s)?
                .legend
                .iter()
                .map(LandCover::from)
                .collect(),
        ),
        None => None,
    };
    let partial = table::io::read_partial(input, legend.as_deref(), &paper::SLOPE_EDGES_DEG)?;
    let land_covers = legend.unwrap_or_else(|| partial.land_covers.clone());
    let filled = table::fill_partial(
        &land_covers,
        &partial.slope_edges_deg,
        &partial.known,
        &partial.attempted,
        rules,
    );
    table::io::write_cost_table_csv(out, &filled)?;
    Ok(filled)
}
