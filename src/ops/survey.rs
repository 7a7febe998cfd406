//! `locomap coverage` and `locomap survey` as library calls, and the coverage step of a run:
//! a platform's table and map from a finished run, through `survey`, into files and figures.

use crate::config::{PlatformConfig, RunConfig, SiteConfig, UnknownCost};
use crate::error::{Error, Result};
use crate::plan::LayeredMap;
use crate::survey::targets::TargetRules;
use crate::survey::{self, Coverage, SurveyOptions, SurveyPlan};
use crate::table::CostTable;
use std::path::{Path, PathBuf};

/// Candidate stretches kept per target, and their least spacing [m].
const CANDIDATES: usize = 4;
const SPACING_M: f64 = 150.0;

/// Writes `coverage.csv`, `coverage.tif` and `coverage.png` of `table` into `dir`.
pub fn write_coverage(
    site: &SiteConfig,
    open: Option<crate::survey::classes::SiteHandles>,
    table: &CostTable,
    headings: usize,
    dir: &Path,
) -> Result<Coverage> {
    let cov = survey::coverage(site, open, table, headings, Some(&dir.join("coverage.tif")))?;
    write_coverage_files(&cov, table, dir)?;
    Ok(cov)
}

/// `coverage.csv` and `coverage.png` of a coverage into `dir` (its `coverage.tif` is written
/// as it is counted).
pub(crate) fn write_coverage_files(cov: &Coverage, table: &CostTable, dir: &Path) -> Result<()> {
    survey::coverage::write_coverage_csv(&dir.join("coverage.csv"), cov, table)?;
    crate::report::coverage_png::write_coverage_png(&dir.join("coverage.png"), cov)
}

/// A platform of a finished run: its configs, its table and its map's path.
pub struct RunPlatformFiles {
    /// The site.
    pub site: SiteConfig,
    /// The platform config.
    pub platform: PlatformConfig,
    /// Its cost table (`<cost_tables>/<platform>/cost_table.json`).
    pub table: CostTable,
    /// Its layered map (`<output>/<platform>/layers.tif`).
    pub map: PathBuf,
    /// Its output folder.
    pub out_dir: PathBuf,
}

/// Reads what `locomap run` left for `platform` (in the run config's folders, or under
/// `run_out` when the run was given `--out`); a missing table or map is an error that says which
/// command makes it.
pub fn run_platform_files(
    config: &Path,
    platform: &str,
    run_out: Option<&Path>,
) -> Result<RunPlatformFiles> {
    let run = RunConfig::load(config)?;
    let p = crate::pipeline::find_platform(&run, platform)?;
    let site = SiteConfig::load(&run.resolve(&run.site))?;
    let pc = PlatformConfig::effective(&run.resolve(&p.config), run.method)?;
    let (out, tables) = run.output_dirs(run_out);
    let table_path = tables.join(platform).join("cost_table.json");
    let map = out.join(platform).join("layers.tif");
    for f in [&table_path, &map] {
        if !f.is_file() {
            return Err(Error::Invalid(format!(
                "{}: no such file; run `locomap run --config {}{}` first (it writes the table \
                 and the map of every platform)",
                f.display(),
                config.display(),
                run_out.map_or(String::new(), |o| format!(" --out {}", o.display()))
            )));
        }
    }
    Ok(RunPlatformFiles {
        site,
        platform: pc,
        table: crate::table::io::read_cost_table_json(&table_path)?,
        map,
        out_dir: out.join(platform),
    })
}

/// The inputs of `locomap survey`.
pub struct SurveyJob<'a> {
    /// The run config of a finished run.
    pub config: &'a Path,
    /// The platform in it.
    pub platform: &'a str,
    /// The folder the run wrote into when it was given `--out` (default: the config's).
    pub run_out: Option<&'a Path>,
    /// Start [x, y] in the site CRS.
    pub from: (f64, f64),
    /// End (default: back to the start).
    pub to: Option<(f64, f64)>,
    /// CRS of `from`/`to`, e.g. "EPSG:4326" (lon, lat); default the site's.
    pub crs: Option<&'a str>,
    /// Largest route length [m].
    pub budget_m: f64,
    /// A class with fewer samples is a target (default: the table's ε).
    pub min_samples: Option<usize>,
    /// The route (GeoJSON); `<stem>_classes.csv` and `<stem>.png` are written beside it.
    pub out: &'a Path,
}

/// Plans a survey and writes the route, the expected samples per class and the figure.
///
/// Long: the command's steps in order (classes, targets, route, expected samples, figure, GeoJSON), each a call into `survey`, then the files staged together.
pub fn survey_files(job: &SurveyJob) -> Result<SurveyPlan> {
    if !(job.budget_m.is_finite() && job.budget_m > 0.0) {
        return Err(Error::Option {
            field: "budget_m",
            message: format!("{}: expected a length in metres > 0", job.budget_m),
        });
    }
    if job.min_samples == Some(0) {
        return Err(Error::Option {
            field: "min_samples",
            message: "0: expected at least 1".into(),
        });
    }
    let files = run_platform_files(job.config, job.platform, job.run_out)?;
    let f = &files;
    let min_samples = job.min_samples.unwrap_or(f.table.min_samples);
    let prior = UnknownCost::Cost(f.table.fallback_cost.clamp(0.0, 1.0));
    let raster = crate::io::geotiff::Raster::open(&f.map)?;
    // The connections are planned by the default search (two states on a large map).
    let states = crate::ops::plan::search_states(true, raster.grid.cols * raster.grid.rows);
    LayeredMap::check_memory_of(&raster, None, crate::plan::Precision::Float32, states, 0)?;
    let map = LayeredMap::read_raster(&raster, prior, crate::plan::Precision::Float32)?;
    let (from, to) = match job.crs {
        None => (job.from, job.to),
        Some(c) => {
            let epsg = crate::geo_crs::parse_epsg(c).ok_or_else(|| Error::Option {
                field: "crs",
                message: format!("`{c}`: expected EPSG:<code>"),
            })?;
            let pts: Vec<(f64, f64)> = std::iter::once(job.from).chain(job.to).collect();
            let t = crate::geo_crs::transform(epsg, map.grid.epsg, &pts).map_err(|e| {
                Error::Option {
                    field: "crs",
                    message: e.to_string(),
                }
            })?;
            (t[0], job.to.map(|_| t[1]))
        }
    };
    let opts = SurveyOptions {
        from,
        to,
        budget_m: job.budget_m,
        rules: TargetRules {
            min_samples,
            max_slope_deg: f.platform.platform.max_slope_deg,
            window_s: f.platform.window.period_s,
            speed_mps: if f.platform.platform.max_speed_mps > 0.0 {
                f.platform.platform.max_speed_mps
            } else {
                2.0
            },
            candidates: CANDIDATES,
            spacing_m: SPACING_M,
        },
    };
    let plan = survey::plan_survey(&f.site, &f.table, &map, &opts)?;
    survey::files::write_survey_geojson(job.out, &plan, &f.table)?;
    let stem = job
        .out
        .file_stem()
        .map_or_else(|| "survey".into(), |s| s.to_string_lossy().to_string());
    let dir = job.out.parent().unwrap_or(Path::new("."));
    survey::files::write_survey_classes_csv(
        &dir.join(format!("{stem}_classes.csv")),
        &plan,
        &f.table,
    )?;
    let route: Vec<(f64, f64)> = plan.legs.iter().flat_map(|l| plan.line(l)).collect();
    let stretches: Vec<Vec<(f64, f64)>> = plan
        .legs
        .iter()
        .filter(|l| l.target.is_some())
        .map(|l| plan.line(l))
        .collect();
    crate::report::routes_png::write_survey_png(
        &dir.join(format!("{stem}.png")),
        &map,
        &format!(
            "{}: survey, {:.0} of {:.0} m",
            f.table.platform, plan.length_m, plan.budget_m
        ),
        &route,
        &stretches,
        &format!("target stretches ({})", stretches.len()),
    )?;
    Ok(plan)
}

/// Metres of `line` (vertices in the site's CRS, e.g. a planned route) driven through classes
/// whose cost was not measured (filled, or never driven), each step of the line (between
/// consecutive cells it passes) by its class in the step's heading.
pub fn unmeasured_m(files: &RunPlatformFiles, line: &[(f64, f64)]) -> Result<f64> {
    let classes = survey::ClassGrid::compute(&files.site, &files.table, 8)?;
    let g = classes.grid;
    let cells: Vec<usize> = line
        .iter()
        .filter_map(|&(x, y)| g.cell_of(x, y).map(|(c, r)| r * g.cols + c))
        .collect();
    let m = survey::route::metres_per_class(&classes, files.table.cells.len(), cells.into_iter());
    Ok(files
        .table
        .cells
        .iter()
        .zip(m)
        .filter(|(c, _)| {
            matches!(
                survey::Basis::of(c.provenance),
                survey::Basis::Filled | survey::Basis::Unknown
            )
        })
        .map(|(_, m)| m)
        .sum())
}
