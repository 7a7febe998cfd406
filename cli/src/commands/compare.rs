//! `locomap compare`: a planned route against expert paths (the paper's Tables 8–9).

use super::Global;
use locomap::Error;
use std::path::PathBuf;

/// Flags of `locomap compare`.
#[derive(clap::Args)]
pub struct Args {
    /// Layered map the costs are read from.
    #[arg(long)]
    map: PathBuf,
    /// Planned route (its first path; GeoJSON, GeoPackage, GPX, … as `plan` writes them).
    #[arg(long)]
    planned: PathBuf,
    /// Expert paths in any vector format GDAL reads (GeoJSON, GPX, KML, GeoPackage,
    /// Shapefile, …); a file may hold several.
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
}

/// Compares, writes the CSV (and figure) and prints one row per path.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let r = locomap::ops::compare::compare(
        &a.map,
        &a.planned,
        &a.experts,
        a.spacing,
        a.png.as_deref(),
        &a.out,
    )?;
    if !g.quiet {
        for (path, from) in &r.reprojected {
            println!(
                "{}: reprojected from EPSG:{from} to the map's EPSG:{}",
                path.display(),
                r.map_epsg
            );
        }
        for (path, what) in &r.notes {
            println!("{}: {what}", path.display());
        }
        for row in &r.rows {
            println!(
                "  {:<12} {:>7.0} m  cost {:>8.2} (exact {:>8.2})  Fréchet {:>6.1} m  APE {:>6.2} %",
                row.name, row.length_m, row.cost, row.cost_exact, row.frechet_m, row.ape_pct
            );
        }
        println!("{}: written", a.out.display());
    }
    Ok(())
}
