//! `locomap site init`: a site config from a DEM, a land-cover product and a road layer.

use super::Global;
use locomap::Error;
use locomap::site::presets::Preset;
use locomap::site::{SiteInit, init};
use std::path::PathBuf;

/// Flags of `locomap site`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Write a site config (site.toml) and the land cover on the DEM grid beside it.
    ///
    /// Writes, beside --out: land_cover.tif (the paper's classes, on the DEM grid),
    /// land_cover_mapping.csv (product code → class, editable), ways_mapping.csv (with --ways)
    /// and dem_utm.tif (with --reproject).
    ///
    /// Example: locomap site init --dem dem.tif --land-cover ESA_WorldCover_10m_2021_N45E012_Map.tif
    /// --preset worldcover --ways osm_highways.gpkg --out mysite/site.toml
    Init(InitArgs),
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PresetArg {
    Worldcover,
    Corine,
}

/// Flags of `locomap site init`.
#[derive(clap::Args)]
struct InitArgs {
    /// The DEM (projected CRS in metres; geographic with --reproject), e.g. --dem dem.tif.
    #[arg(long)]
    dem: PathBuf,
    /// The land-cover raster, any CRS and grid, e.g. --land-cover worldcover_tile.tif.
    #[arg(long)]
    land_cover: PathBuf,
    /// The product's class mapping: ESA WorldCover 2020/2021 or CORINE Land Cover (level-3 codes
    /// or the raster product's grid codes), e.g. --preset worldcover. Without it and --mapping,
    /// the raster's own category names and colours are the legend.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// An edited mapping instead of the preset's (CSV: code,name,abbr), e.g. --mapping
    /// mysite/land_cover_mapping.csv.
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// A line layer of ways to burn in as RO / DR / P (GeoPackage, GeoJSON, Shapefile, …; any
    /// CRS), e.g. --ways osm_highways.gpkg.
    #[arg(long)]
    ways: Option<PathBuf>,
    /// An edited way mapping (CSV: value,abbr,width_m), e.g. --ways-mapping mysite/ways_mapping.csv.
    #[arg(long, requires = "ways")]
    ways_mapping: Option<PathBuf>,
    /// The ways' attribute with the way type, e.g. --way-field fclass (default: OpenStreetMap's
    /// highway).
    #[arg(long, default_value = "highway")]
    way_field: String,
    /// Warp a geographic DEM to its UTM zone first (written as dem_utm.tif).
    #[arg(long)]
    reproject: bool,
    /// Site name for the report (default: the output folder's name), e.g. --name hochschwab.
    #[arg(long)]
    name: Option<String>,
    /// Replace an existing site config and the files beside it.
    #[arg(long)]
    force: bool,
    /// The site config to write, e.g. --out mysite/site.toml.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `site init` and says what it did.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let Action::Init(a) = a.action;
    let r = init(&SiteInit {
        dem: a.dem,
        land_cover: a.land_cover.clone(),
        preset: a.preset.map(|p| match p {
            PresetArg::Worldcover => Preset::WorldCover,
            PresetArg::Corine => Preset::Corine,
        }),
        mapping: a.mapping,
        ways: a.ways,
        ways_mapping: a.ways_mapping,
        way_field: a.way_field,
        reproject: a.reproject,
        name: a.name,
        out: a.out,
        force: a.force,
    })?;
    if g.quiet {
        return Ok(());
    }
    let gr = &r.grid;
    println!(
        "DEM grid: {} × {} cells of {} m, EPSG:{}",
        gr.cols, gr.rows, gr.cell_m, gr.epsg
    );
    if !r.dem_crs.declared {
        println!(
            "  the DEM's CRS carries no EPSG code: matched EPSG:{} against the EPSG database \
             (confidence {} %)",
            r.dem_crs.epsg, r.dem_crs.confidence
        );
    }
    println!(
        "{}: EPSG:{}, cells of {:.1} m on the DEM grid → {} ({})",
        a.land_cover.display(),
        r.land_cover_epsg,
        r.land_cover_cell_m,
        if r.resampling == "mode" {
            "mode of the finer cells"
        } else {
            "nearest neighbour"
        },
        r.resampling
    );
    let total = (gr.cols * gr.rows) as f64;
    for (code, n, class) in &r.codes {
        println!(
            "  code {code:>5} → {class:<8} {n:>10} cells ({:.1} %)",
            100.0 * *n as f64 / total
        );
    }
    if r.no_land_cover > 0 {
        eprintln!(
            "locomap site init: warning: {} of the DEM's cells ({:.1} %) have no land cover \
             (outside the land-cover raster or on its nodata); they are nodata on the site",
            r.no_land_cover,
            100.0 * r.no_land_cover as f64 / total
        );
    }
    for (class, features, cells) in &r.ways {
        println!("  ways {class}: {features} features burnt, {cells} cells set");
    }
    for (value, n) in &r.ways_skipped {
        println!("  ways skipped: {value} ({n} features; add it to ways_mapping.csv to burn it)");
    }
    for f in &r.written {
        println!("wrote {}", f.display());
    }
    Ok(())
}
