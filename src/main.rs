//! The `locomap` command line: parse, call the library, print the error chain once, exit with
//! a documented code (0 ok, 1 bad input, 2 no result, 4 I/O).

use clap::{Parser, Subcommand};
use locomap::error::exit_code;
use locomap::recording::ReadOptions;
use locomap::{Error, config, pipeline, simulate};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Terrain cost maps from a robot's own driving experience and earth-observation rasters.
#[derive(Parser)]
#[command(name = "locomap", version, about, long_about = None)]
struct Cli {
    /// Print less (errors only), no progress bars.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Print more: a line per stage and platform as it finishes (run, demo).
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write the simulated demo world (site, recordings, expert paths, ground truth).
    ///
    /// Example: locomap simulate --out /tmp/world --seed 42
    Simulate {
        /// Output folder (created if missing; existing files are replaced atomically).
        #[arg(long)]
        out: PathBuf,
        /// Seed of every random choice; the same seed gives byte-identical files.
        #[arg(long, default_value_t = 42)]
        seed: u64,
        /// Skip the full-length Parquet recordings (rasters, samples, truth and experts only).
        #[arg(long)]
        no_recordings: bool,
    },
    /// Generate the demo world if it is missing, then run the demo run config.
    Demo {
        /// Folder holding the demo world (the repository root by default).
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Seed of the world if it has to be generated.
        #[arg(long, default_value_t = 42)]
        seed: u64,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Locomotion features from a GNSS + IMU recording: one row per grid time.
    ///
    /// Writes t, x, y, heading_deg, speed_mps, sal (or sparc), stability, dropped (empty, or
    /// gap / intervention / gmm_gnss / gmm_imu).
    ///
    /// Example: locomap features --gnss recordings/sample/gnss.csv --imu recordings/sample/imu.csv
    /// --platform platforms/tracked.toml --site rasters/seetal/site.toml --out /tmp/samples.csv
    Features {
        /// GNSS file (CSV or Parquet): t, lat, lon, alt.
        #[arg(long)]
        gnss: PathBuf,
        /// IMU file (CSV or Parquet): t, gx, gy, gz, ax, ay, az [, roll].
        #[arg(long)]
        imu: PathBuf,
        /// Operator interventions (CSV or Parquet: t_start, t_end [, reason]).
        #[arg(long)]
        interventions: Option<PathBuf>,
        /// Platform config (window, features, GMM); the method's defaults without it.
        #[arg(long)]
        platform: Option<PathBuf>,
        /// Site config: positions in its CRS. Without it: UTM of the first fix's zone.
        #[arg(long)]
        site: Option<PathBuf>,
        /// Unit of the time columns.
        #[arg(long, value_enum, default_value = "s")]
        time_unit: TimeUnitArg,
        /// Unit of the gyro (and roll) columns.
        #[arg(long, value_enum, default_value = "rad")]
        gyro_unit: GyroUnitArg,
        /// A column with another name: CANONICAL=NAME, e.g. --column t=time --column gx=wx.
        #[arg(long = "column", value_name = "CANONICAL=NAME")]
        columns: Vec<String>,
        /// Output samples (.csv or .parquet).
        #[arg(long)]
        out: PathBuf,
    },
    /// Horn slope, aspect and gradient bands of a DEM (for inspection in QGIS).
    ///
    /// Writes a tiled GeoTIFF with bands slope_deg, aspect_deg, dz_dx, dz_dy.
    ///
    /// Example: locomap terrain --dem rasters/seetal/dem.tif --out /tmp/terrain.tif
    Terrain {
        /// DEM (any raster GDAL reads) in a projected CRS.
        #[arg(long)]
        dem: PathBuf,
        /// Warp a DEM in geographic coordinates to its UTM zone first (runs gdalwarp).
        #[arg(long)]
        reproject: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// Build a platform's cost table from its recordings (or fill a hand-edited one).
    ///
    /// Example: locomap table --config demo.toml --platform tracked --out cost_tables/tracked
    #[command(args_conflicts_with_subcommands = true)]
    Table {
        #[command(subcommand)]
        action: Option<TableAction>,
        /// Run config naming the site, the platform config and its recordings.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Platform name in the run config.
        #[arg(long)]
        platform: Option<String>,
        /// Output folder (default: the run config's cost_tables/<platform>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Validate a platform's cost table on held-out path segments (paper Table 7), with
    /// repeated hold-outs.
    ///
    /// Writes validation.csv, validation_repeats.csv and validation_<k>.png.
    ///
    /// Example: locomap validate --config demo.toml --platform tracked
    Validate {
        /// Run config naming the site, the platform config and its recordings.
        #[arg(long)]
        config: PathBuf,
        /// Platform name in the run config.
        #[arg(long)]
        platform: String,
        /// Output folder (default: the run config's cost_tables/<platform>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Layered, direction-dependent cost map: one Float32 band per heading plus max_uphill.
    ///
    /// Example: locomap map --site rasters/seetal/site.toml --table cost_tables/tracked/cost_table.json
    /// --out /tmp/tracked_layers.tif
    Map {
        /// Site config (DEM and land cover on one grid).
        #[arg(long)]
        site: PathBuf,
        /// Cost table: cost_table.json, or a long CSV (land_cover, slope_class, cost).
        #[arg(long)]
        table: PathBuf,
        /// Output GeoTIFF.
        #[arg(long)]
        out: PathBuf,
        /// Heading layers: 4, 8 or 16.
        #[arg(long, default_value_t = 8)]
        headings: usize,
        /// Also write a UInt8 copy (cost × 254, 255 = nodata) for costmap-style consumers.
        #[arg(long)]
        uint8: Option<PathBuf>,
        /// Preview PNG (default: the output name with .png).
        #[arg(long)]
        preview: Option<PathBuf>,
    },
    /// A* route on a layered cost map.
    ///
    /// Example: locomap plan --map out/demo/tracked/layers.tif --from 469163,5215971
    /// --to 470105,5216601 --out /tmp/route.geojson
    Plan {
        /// Layered map from `locomap map` (or any single-band cost raster).
        #[arg(long)]
        map: PathBuf,
        /// Start X,Y (in the map's CRS, or in --crs).
        #[arg(long, allow_hyphen_values = true)]
        from: String,
        /// Goal X,Y.
        #[arg(long, allow_hyphen_values = true)]
        to: String,
        /// CRS of --from/--to, e.g. EPSG:4326 (then X = lon, Y = lat).
        #[arg(long)]
        crs: Option<String>,
        /// 8 or 16 neighbours (16 adds knight moves).
        #[arg(long, default_value_t = 8)]
        neighbours: usize,
        /// Cells at or above this cost are never entered.
        #[arg(long, default_value_t = 1.0)]
        impassable: f64,
        /// Extra cost per metre, preferring shorter routes.
        #[arg(long, default_value_t = 0.0)]
        distance_weight: f64,
        /// Move a start or goal on an impassable cell to the nearest passable one (and say so).
        #[arg(long)]
        snap: bool,
        /// Also write the route in WGS84 lon/lat here.
        #[arg(long)]
        wgs84: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Output GeoJSON (LineString in the map's CRS).
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare a planned route with expert paths: lengths, costs, Fréchet distance, cost APE.
    ///
    /// Example: locomap compare --map out/demo/tracked/layers.tif --planned /tmp/route.geojson
    /// --experts recordings/tracked/experts/expert_1.geojson --out /tmp/routes.csv
    Compare {
        #[arg(long)]
        map: PathBuf,
        #[arg(long)]
        planned: PathBuf,
        #[arg(long, num_args = 1.., required = true)]
        experts: Vec<PathBuf>,
        /// Resampling spacing for the Fréchet distance [m].
        #[arg(long, default_value_t = 1.0)]
        spacing: f64,
        /// Also draw the routes on the map (the paper's Figs. 9–10) into this PNG.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Output CSV (the paper's Tables 8–9).
        #[arg(long)]
        out: PathBuf,
    },
    /// Run every platform of a run config through every stage (cost table, validation, layered
    /// map, planned routes, expert comparison), platforms in parallel, and write the report.
    ///
    /// Outputs appear only when every platform succeeded: <output>/<platform>/,
    /// <cost_tables>/<platform>/, <output>/report.html, report.md and summary.json.
    ///
    /// Example: locomap run --config demo.toml --out /tmp/run
    Run {
        /// Run config (see docs/formats.md).
        #[arg(long)]
        config: PathBuf,
        #[command(flatten)]
        run: RunArgs,
    },
    /// Check configs without running anything (platform, site or run config).
    Check {
        /// Config files to check; the kind is told by the file name (site.toml, platforms/*.toml, else run).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// The flags `run` and `demo` share.
#[derive(clap::Args)]
struct RunArgs {
    /// Write every output under this folder (<out>/<platform>/, <out>/cost_tables/) instead of
    /// the run config's output and cost_tables.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the run summary as JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Run at most N platforms at a time (default: all; lower it when memory is short).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
}

impl RunArgs {
    fn options(self, quiet: bool, verbose: bool) -> locomap::run::RunOptions {
        locomap::run::RunOptions {
            out: self.out,
            progress: !quiet,
            verbose,
            jobs: self.jobs.map(usize::from),
        }
    }
}

#[derive(Subcommand)]
enum TableAction {
    /// Fill the unknown cells of a hand-edited table by the same rules and provenance.
    ///
    /// Input: long CSV with land_cover (abbreviation or code), slope_class, cost (empty =
    /// unknown) and optionally provenance.
    ///
    /// Example: locomap table fill --in partial.csv --out filled.csv --site rasters/seetal/site.toml
    Fill {
        #[arg(long = "in")]
        input: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Site config: its legend names the land covers, blocked ones become 1.
        #[arg(long)]
        site: Option<PathBuf>,
        /// Never extrapolate; classes past the last known one get the fallback cost.
        #[arg(long)]
        no_extrapolate: bool,
        /// Cost of classes nothing else fills.
        #[arg(long, default_value_t = 1.0)]
        fallback: f64,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum TimeUnitArg {
    S,
    Ns,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum GyroUnitArg {
    Rad,
    Deg,
}

fn main() -> ExitCode {
    // GDAL caches up to 5 % of RAM of raster blocks by default; locomap reads and writes block
    // by block, so a small cache keeps memory flat on large rasters (GDAL_CACHEMAX overrides).
    if std::env::var_os("GDAL_CACHEMAX").is_none() {
        let _ = gdal::config::set_config_option("GDAL_CACHEMAX", "256");
    }
    // Usage errors exit 1 like every other bad input (clap's own code, 2, is "no result" here);
    // --help and --version print and exit 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                exit_code::BAD_INPUT as u8
            } else {
                exit_code::OK as u8
            });
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::from(exit_code::OK as u8),
        Err(e) => {
            let message = e.to_string();
            eprintln!("locomap: error: {message}");
            // Causes add what the message does not already say.
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                let cause = s.to_string();
                if !message.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                }
                src = s.source();
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Simulate {
            out,
            seed,
            no_recordings,
        } => {
            let s = simulate::simulate(&out, seed, !no_recordings)?;
            if !cli.quiet {
                print_world(&out, &s);
            }
            Ok(())
        }
        Command::Demo { root, seed, run } => {
            let json = run.json;
            let opts = run.options(cli.quiet, cli.verbose);
            demo(&root, seed, &opts, json, cli.quiet || json)
        }
        Command::Check { files } => {
            for f in &files {
                check(f)?;
                if !cli.quiet {
                    println!("{}: ok", f.display());
                }
            }
            Ok(())
        }
        Command::Features {
            gnss,
            imu,
            interventions,
            platform,
            site,
            time_unit,
            gyro_unit,
            columns,
            out,
        } => {
            let mut options = ReadOptions {
                time_unit: match time_unit {
                    TimeUnitArg::S => config::TimeUnit::S,
                    TimeUnitArg::Ns => config::TimeUnit::Ns,
                },
                gyro_unit: match gyro_unit {
                    GyroUnitArg::Rad => config::AngleUnit::Rad,
                    GyroUnitArg::Deg => config::AngleUnit::Deg,
                },
                ..Default::default()
            };
            for c in &columns {
                let Some((canonical, name)) = c.split_once('=') else {
                    return Err(Error::Flag {
                        flag: "--column".into(),
                        message: format!("`{c}`: expected CANONICAL=NAME, e.g. t=time"),
                    });
                };
                options
                    .columns
                    .insert(canonical.trim().into(), name.trim().into());
            }
            let platform = match &platform {
                Some(p) => config::PlatformConfig::load(p)?,
                None => config::PlatformConfig::generic(),
            };
            let epsg = match &site {
                Some(s) => {
                    let site = config::SiteConfig::load(s)?;
                    Some(
                        locomap::io::geotiff::open_projected(&site.dem_path())?
                            .1
                            .epsg,
                    )
                }
                None => None,
            };
            let files = pipeline::RecordingFiles {
                gnss: &gnss,
                imu: &imu,
                interventions: interventions.as_deref(),
                options,
            };
            let spinner = spinner(cli.quiet, "features: reading the recording");
            let mut rec = pipeline::recording_samples(&files, &platform, epsg, 0)?;
            let epsg = rec.epsg;
            spinner.set_message("features: cleaning");
            pipeline::filter_outliers(&mut rec.samples, &platform)?;
            pipeline::write_samples(&out, &rec.samples, &platform)?;
            spinner.finish_and_clear();
            if !cli.quiet {
                println!(
                    "{}: {} (EPSG:{epsg}; GNSS {} rows, {} repeated times, {} gaps; IMU {} rows, {} repeated times, {} gaps; {} interventions)",
                    out.display(),
                    pipeline::summary_line(&rec.samples),
                    rec.gnss.rows,
                    rec.gnss.duplicate_times,
                    rec.gnss.gaps.len(),
                    rec.imu.rows,
                    rec.imu.duplicate_times,
                    rec.imu.gaps.len(),
                    rec.interventions
                );
            }
            Ok(())
        }
        Command::Terrain {
            dem,
            reproject,
            out,
        } => terrain(&dem, reproject, &out, cli.quiet),
        Command::Table {
            action:
                Some(TableAction::Fill {
                    input,
                    out,
                    site,
                    no_extrapolate,
                    fallback,
                }),
            ..
        } => table_fill(
            &input,
            &out,
            site.as_deref(),
            !no_extrapolate,
            fallback,
            cli.quiet,
        ),
        Command::Table {
            action: None,
            config,
            platform,
            out,
        } => {
            let (Some(config), Some(platform)) = (config, platform) else {
                return Err(Error::Flag {
                    flag: "--config/--platform".into(),
                    message: "`locomap table` needs --config RUN.toml and --platform NAME (or the `fill` subcommand)".into(),
                });
            };
            table(&config, &platform, out.as_deref(), cli.quiet)
        }
        Command::Validate {
            config,
            platform,
            out,
        } => validate(&config, &platform, out.as_deref(), cli.quiet),
        Command::Map {
            site,
            table,
            out,
            headings,
            uint8,
            preview,
        } => map(
            &site,
            &table,
            &out,
            headings,
            uint8.as_deref(),
            preview.as_deref(),
            cli.quiet,
        ),
        Command::Plan {
            map,
            from,
            to,
            crs,
            neighbours,
            impassable,
            distance_weight,
            snap,
            wgs84,
            json,
            out,
        } => {
            let opts = locomap::plan::PlanOptions {
                neighbours,
                impassable,
                distance_weight,
            };
            plan_cmd(
                &map,
                &from,
                &to,
                crs.as_deref(),
                opts,
                snap,
                wgs84.as_deref(),
                json,
                &out,
                cli.quiet,
            )
        }
        Command::Compare {
            map,
            planned,
            experts,
            spacing,
            png,
            out,
        } => compare_cmd(
            &map,
            &planned,
            &experts,
            spacing,
            png.as_deref(),
            &out,
            cli.quiet,
        ),
        Command::Run { config, run } => {
            let json = run.json;
            let opts = run.options(cli.quiet, cli.verbose);
            let s = locomap::run::run(&config, &opts)?;
            print_summary(&s, json, cli.quiet);
            Ok(())
        }
    }
}

/// A spinner with a message on stderr for a step of unknown length (hidden like the bars).
fn spinner(quiet: bool, message: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let s = indicatif::ProgressBar::new_spinner();
    s.set_message(message.to_string());
    s.enable_steady_tick(std::time::Duration::from_millis(120));
    s
}

/// A progress bar over raster blocks on stderr (drawn only on a terminal, never with -q).
fn block_bar(quiet: bool, what: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:40}] {pos}/{len} blocks, {eta} left",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(what.to_string());
    bar
}

fn terrain(dem: &Path, reproject: bool, out: &Path, quiet: bool) -> Result<(), Error> {
    let warped;
    let src = if reproject {
        warped = locomap::terrain::raster::warp_to_utm(dem)?;
        warped.path()
    } else {
        dem
    };
    let bar = block_bar(quiet, "terrain");
    let grid = locomap::terrain::raster::write_terrain(src, out, Some(&bar))?;
    bar.finish_and_clear();
    if !quiet {
        println!(
            "{}: slope_deg, aspect_deg, dz_dx, dz_dy of {} ({} x {} cells of {} m, EPSG:{})",
            out.display(),
            dem.display(),
            grid.cols,
            grid.rows,
            grid.cell_m,
            grid.epsg
        );
    }
    Ok(())
}

/// What `table` and `validate` write.
#[derive(Clone, Copy, PartialEq)]
enum TableOutputs {
    Table,
    Validation,
}

fn table(config_path: &Path, platform: &str, out: Option<&Path>, quiet: bool) -> Result<(), Error> {
    table_and_validation(config_path, platform, out, TableOutputs::Table, quiet)
}

fn validate(
    config_path: &Path,
    platform: &str,
    out: Option<&Path>,
    quiet: bool,
) -> Result<(), Error> {
    table_and_validation(config_path, platform, out, TableOutputs::Validation, quiet)
}

/// Reads, cleans and classifies a platform's recordings once, builds its table, and writes the
/// table files, the validation files or both.
fn table_and_validation(
    config_path: &Path,
    platform: &str,
    out: Option<&Path>,
    what: TableOutputs,
    quiet: bool,
) -> Result<(), Error> {
    let run = config::RunConfig::load(config_path)?;
    pipeline::find_platform(&run, platform)?;
    let site = config::SiteConfig::load(&run.resolve(&run.site))?;
    let mut rasters = locomap::terrain::raster::SiteRasters::open(&site)?;
    let data = pipeline::platform_samples(&run, &site, &mut rasters, platform)?;
    let t = pipeline::platform_table(data, &site)?;
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => run.resolve(&run.cost_tables).join(platform),
    };
    if what != TableOutputs::Validation {
        pipeline::write_table_files(&dir, &t)?;
        if !quiet {
            let c = &t.data.classify;
            println!(
                "{platform}: {}; classified {}, off the rasters {}, on nodata {}",
                pipeline::summary_line(&t.data.samples),
                c.classified,
                c.off_raster,
                c.nodata
            );
            let counts: Vec<String> = t
                .table
                .provenance_counts()
                .iter()
                .filter(|(_, n)| *n > 0)
                .map(|(p, n)| format!("{} {n}", p.as_str()))
                .collect();
            println!(
                "{platform}: cost table written to {} ({})",
                dir.display(),
                counts.join(", ")
            );
        }
    }
    if what != TableOutputs::Table {
        let v = pipeline::validate_platform(&t, &site, &|| {})?;
        pipeline::write_validation_files(&dir, &t, &v)?;
        if !quiet {
            let (ea, ep) = locomap::validate::combined(&v.scores);
            let (m, sd) = pipeline::mean_sd(v.repeats.iter().map(|r| r.3));
            println!(
                "{platform}: {} held-out segments, combined error {:.1} % of C_p ({:.1} % of C_a); \
                 over {} hold-outs {:.1} ± {:.1} % of C_p; written to {}",
                v.scores.len(),
                100.0 * ep,
                100.0 * ea,
                v.repeats.len(),
                100.0 * m,
                100.0 * sd,
                dir.display()
            );
            for u in &v.unmatched {
                println!("{platform}: no stretch of the drive matches \"{u}\"");
            }
        }
    }
    Ok(())
}

/// Reads a cost table from cost_table.json or a long CSV (costs by land cover and slope class).
fn load_table(path: &Path, site: &config::SiteConfig) -> Result<locomap::table::CostTable, Error> {
    use locomap::table::{self, FillRules, LandCover};
    if path.extension().is_some_and(|e| e == "json") {
        return table::io::read_cost_table_json(path);
    }
    let legend: Vec<LandCover> = site.legend.iter().map(LandCover::from).collect();
    let edges = config::d_edges();
    let classes = locomap::terrain::slope_classes(&edges);
    let partial = table::io::read_partial(path, Some(&legend), &classes)?;
    let rules = FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };
    let mut t = table::fill_partial(&legend, &edges, &partial.known, &partial.attempted, rules);
    t.platform = path
        .parent()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(t)
}

fn map(
    site_path: &Path,
    table_path: &Path,
    out: &Path,
    headings: usize,
    uint8: Option<&Path>,
    preview: Option<&Path>,
    quiet: bool,
) -> Result<(), Error> {
    let site = config::SiteConfig::load(site_path)?;
    let table = load_table(table_path, &site)?;
    let blocked = site.blocked_codes();
    let preview = preview
        .map(Path::to_path_buf)
        .unwrap_or_else(|| out.with_extension("png"));
    let bar = block_bar(quiet, "map");
    let s = locomap::costmap::write_layers(
        &site.dem_path(),
        &site.land_cover_path(),
        &blocked,
        &table,
        out,
        &locomap::costmap::MapOptions {
            headings,
            uint8,
            preview: Some(&preview),
            progress: Some(&bar),
        },
    )?;
    bar.finish_and_clear();
    if !quiet {
        println!(
            "{}: {} heading layers + max_uphill, {} x {} cells of {} m (EPSG:{}), {} nodata cells, mean max_uphill cost {:.3}; preview {}",
            out.display(),
            s.headings,
            s.grid.cols,
            s.grid.rows,
            s.grid.cell_m,
            s.grid.epsg,
            s.nodata_cells,
            s.mean_max_uphill,
            preview.display()
        );
    }
    Ok(())
}

fn parse_xy(flag: &str, s: &str) -> Result<(f64, f64), Error> {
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

#[allow(clippy::too_many_arguments)]
fn plan_cmd(
    map_path: &Path,
    from: &str,
    to: &str,
    crs: Option<&str>,
    opts: locomap::plan::PlanOptions,
    snap: bool,
    wgs84: Option<&Path>,
    json: bool,
    out: &Path,
    quiet: bool,
) -> Result<(), Error> {
    use locomap::plan::{self, LayeredMap};
    if ![8, 16].contains(&opts.neighbours) {
        return Err(Error::Flag {
            flag: "--neighbours".into(),
            message: format!("{}: expected 8 or 16", opts.neighbours),
        });
    }
    let map = LayeredMap::read(map_path)?;
    let g = map.grid;
    let mut pts = [parse_xy("--from", from)?, parse_xy("--to", to)?];
    if let Some(c) = crs {
        let epsg: u32 = c
            .trim()
            .to_ascii_uppercase()
            .strip_prefix("EPSG:")
            .and_then(|n| n.parse().ok())
            .ok_or_else(|| Error::Flag {
                flag: "--crs".into(),
                message: format!("`{c}`: expected EPSG:<code>"),
            })?;
        let t = locomap::geo_crs::transform(epsg, g.epsg, &pts).map_err(|e| Error::Flag {
            flag: "--crs".into(),
            message: e.to_string(),
        })?;
        pts = [t[0], t[1]];
    }
    let mut cells = [0usize; 2];
    for (k, (flag, p)) in [("--from", pts[0]), ("--to", pts[1])]
        .into_iter()
        .enumerate()
    {
        let Some((c, r)) = g.cell_of(p.0, p.1) else {
            return Err(Error::Flag {
                flag: flag.into(),
                message: format!(
                    "({:.1}, {:.1}) is outside the map (x {:.0}…{:.0}, y {:.0}…{:.0}, EPSG:{})",
                    p.0,
                    p.1,
                    g.min_x,
                    g.min_x + g.cols as f64 * g.cell_m,
                    g.max_y - g.rows as f64 * g.cell_m,
                    g.max_y,
                    g.epsg
                ),
            });
        };
        let i = r * g.cols + c;
        cells[k] = i;
        if !plan::passable(&map, i, opts.impassable) {
            let near = plan::nearest_passable(&map, i, opts.impassable, 500);
            let where_ = near.map(|j| {
                let (x, y) = g.cell_centre(j % g.cols, j / g.cols);
                format!("the nearest passable cell is at ({x:.1}, {y:.1})")
            });
            match (snap, near) {
                (true, Some(j)) => {
                    if !quiet {
                        eprintln!(
                            "locomap plan: {flag} is on an impassable cell; snapped: {}",
                            where_.unwrap_or_default()
                        );
                    }
                    cells[k] = j;
                }
                _ => {
                    return Err(Error::Flag {
                        flag: flag.into(),
                        message: format!(
                            "({:.1}, {:.1}) is on an impassable or nodata cell; {} (or pass --snap)",
                            p.0,
                            p.1,
                            where_.unwrap_or_else(|| "no passable cell within 500 cells".into())
                        ),
                    });
                }
            }
        }
    }
    let route = plan::astar(&map, cells[0], cells[1], &opts).ok_or_else(|| {
        Error::NoResult(format!(
            "no route from {from} to {to} on {}: every way is blocked by cells at or above cost {} or nodata",
            map_path.display(),
            opts.impassable
        ))
    })?;
    let line: Vec<(f64, f64)> = route
        .cells
        .iter()
        .map(|&i| g.cell_centre(i % g.cols, i / g.cols))
        .collect();
    let props = [
        (
            "length_m",
            serde_json::json!((route.length_m * 100.0).round() / 100.0),
        ),
        (
            "cost",
            serde_json::json!((route.cost * 1000.0).round() / 1000.0),
        ),
        ("expanded_nodes", serde_json::json!(route.expanded)),
        ("neighbours", serde_json::json!(opts.neighbours)),
        ("map", serde_json::json!(map_path.display().to_string())),
    ];
    plan::geojson_io::write_line(out, g.epsg, &line, &props)?;
    if let Some(w) = wgs84 {
        let ll = locomap::geo_crs::to_wgs84(g.epsg, &line).map_err(|e| Error::gdal(w, e))?;
        plan::geojson_io::write_line(w, 4326, &ll, &props)?;
    }
    if json {
        let summary: serde_json::Map<String, serde_json::Value> = props
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        println!("{}", serde_json::Value::Object(summary));
    } else if !quiet {
        println!(
            "{}: route of {:.0} m, cost {:.2}, {} nodes expanded ({} neighbours)",
            out.display(),
            route.length_m,
            route.cost,
            route.expanded,
            opts.neighbours
        );
    }
    Ok(())
}

fn compare_cmd(
    map_path: &Path,
    planned: &Path,
    experts: &[PathBuf],
    spacing: f64,
    png: Option<&Path>,
    out: &Path,
    quiet: bool,
) -> Result<(), Error> {
    use locomap::plan::{LayeredMap, compare, geojson_io};
    if spacing.is_nan() || spacing <= 0.0 {
        return Err(Error::Flag {
            flag: "--spacing".into(),
            message: format!("{spacing}: must be > 0"),
        });
    }
    let map = LayeredMap::read(map_path)?;
    let read = |path: &Path| -> Result<Vec<(f64, f64)>, Error> {
        let line = geojson_io::read_line_on(path, &map.grid)?;
        if let (Some(from), false) = (line.reprojected_from, quiet) {
            println!(
                "{}: reprojected from EPSG:{from} to the map's EPSG:{}",
                path.display(),
                map.grid.epsg
            );
        }
        Ok(line.points)
    };
    let p = read(planned)?;
    let mut lines = Vec::new();
    for e in experts {
        let name = e
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        lines.push((name, read(e)?));
    }
    let rows = compare::compare_paths(&map, &p, &lines, spacing);
    compare::write_rows(out, &rows)?;
    if let Some(png) = png {
        let title = map_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut drawn = vec![("planned".to_string(), p.clone())];
        drawn.extend(lines);
        locomap::report::routes_png::write_routes_png(png, &map, &title, &drawn)?;
    }
    if !quiet {
        print_rows(&rows);
        println!("{}: written", out.display());
    }
    Ok(())
}

fn print_rows(rows: &[locomap::plan::compare::PathRow]) {
    for r in rows {
        println!(
            "  {:<12} {:>7.0} m  cost {:>8.2}  Fréchet {:>6.1} m  APE {:>6.2} %",
            r.name, r.length_m, r.cost, r.frechet_m, r.ape_pct
        );
    }
}

fn table_fill(
    input: &Path,
    out: &Path,
    site: Option<&Path>,
    extrapolate: bool,
    fallback: f64,
    quiet: bool,
) -> Result<(), Error> {
    use locomap::table::{self, FillRules, LandCover};
    if !(0.0..=1.0).contains(&fallback) {
        return Err(Error::Flag {
            flag: "--fallback".into(),
            message: format!("{fallback} is outside [0, 1]"),
        });
    }
    let legend: Option<Vec<LandCover>> = match site {
        Some(s) => Some(
            config::SiteConfig::load(s)?
                .legend
                .iter()
                .map(LandCover::from)
                .collect(),
        ),
        None => None,
    };
    let edges = config::d_edges();
    let classes = locomap::terrain::slope_classes(&edges);
    let partial = table::io::read_partial(input, legend.as_deref(), &classes)?;
    let land_covers = legend.unwrap_or_else(|| partial.land_covers.clone());
    let filled = table::fill_partial(
        &land_covers,
        &edges,
        &partial.known,
        &partial.attempted,
        FillRules {
            extrapolate,
            fallback_cost: fallback,
        },
    );
    table::io::write_cost_table_csv(out, &filled)?;
    if !quiet {
        let counts: Vec<String> = filled
            .provenance_counts()
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(p, n)| format!("{} {n}", p.as_str()))
            .collect();
        println!("{}: {}", out.display(), counts.join(", "));
    }
    Ok(())
}

/// Loads a config of the kind its name says, so `check` validates it.
fn check(path: &Path) -> Result<(), Error> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let in_platforms = path
        .parent()
        .and_then(|p| p.file_name())
        .is_some_and(|n| n == "platforms");
    if name == "site.toml" {
        config::SiteConfig::load(path).map(|_| ())
    } else if in_platforms {
        config::PlatformConfig::load(path).map(|_| ())
    } else {
        let run = config::RunConfig::load(path)?;
        config::SiteConfig::load(&run.resolve(&run.site))?;
        for p in &run.platforms {
            config::PlatformConfig::load(&run.resolve(&p.config))?;
        }
        Ok(())
    }
}

fn print_summary(s: &locomap::run::RunSummary, json: bool, quiet: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(s).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
        );
    } else if !quiet {
        print!("{}", locomap::run::summary_table(s));
    }
}

fn demo(
    root: &Path,
    seed: u64,
    opts: &locomap::run::RunOptions,
    json: bool,
    quiet: bool,
) -> Result<(), Error> {
    let missing: Vec<PathBuf> = simulate::write::expected_files(root)
        .into_iter()
        .filter(|p| !p.is_file())
        .collect();
    if !missing.is_empty() {
        if !quiet {
            println!(
                "locomap demo: generating the demo world in {} (seed {seed}) ...",
                root.display()
            );
        }
        let s = simulate::simulate(root, seed, true)?;
        if !quiet {
            print_world(root, &s);
        }
    } else if !quiet {
        println!(
            "locomap demo: the demo world in {} is complete",
            root.display()
        );
    }
    let run_path = root.join("demo.toml");
    if !quiet {
        println!("locomap demo: running {} ...", run_path.display());
    }
    let s = locomap::run::run(&run_path, opts)?;
    print_summary(&s, json, quiet && !json);
    Ok(())
}

fn print_world(out: &Path, s: &simulate::WorldSummary) {
    println!("world written to {}", out.display());
    println!(
        "  site: {} x {} cells of {} m, EPSG:{}, mean slope {:.1} deg, {:.0} % steeper than 15 deg, max {:.1} deg",
        s.grid.cols,
        s.grid.rows,
        s.grid.cell_m,
        s.grid.epsg,
        s.mean_slope_deg,
        100.0 * s.share_steeper_15,
        s.max_slope_deg
    );
    let shares: Vec<String> = s
        .land_cover_share
        .iter()
        .map(|(a, f)| format!("{a} {:.1}%", 100.0 * f))
        .collect();
    println!("  land cover: {}", shares.join(", "));
    for r in &s.recordings {
        println!(
            "  {:<10} {}: {:>6.0} m in {:>5.0} s, {} GNSS / {} IMU rows, {} interventions, {} attempts, {} backtracks{}",
            r.platform,
            r.route,
            r.length_m,
            r.duration_s,
            r.gnss_rows,
            r.imu_rows,
            r.interventions,
            r.attempts,
            r.backtracks,
            if r.cut_short { ", cut short" } else { "" }
        );
    }
}
