//! `locomap terrain`: Horn slope, aspect and gradient bands of a DEM.

use super::Global;
use locomap::Error;
use std::path::PathBuf;

/// Flags of `locomap terrain`.
#[derive(clap::Args)]
pub struct Args {
    /// DEM (any raster GDAL reads) in a projected CRS.
    #[arg(long)]
    dem: PathBuf,
    /// Warp a DEM in geographic coordinates to its UTM zone first (runs gdalwarp).
    #[arg(long)]
    reproject: bool,
    /// Output GeoTIFF.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    write: super::RasterWriteArgs,
}

/// Writes the bands and prints the grid.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let bar = crate::progress::block_bar(g.quiet, "terrain");
    let grid = locomap::ops::terrain::terrain(
        &a.dem,
        a.reproject,
        &a.out,
        Some(&bar),
        a.write.compress,
        a.write.threads,
    )?;
    bar.finish_and_clear();
    if !g.quiet {
        println!(
            "{}: slope_deg, aspect_deg, dz_dx, dz_dy of {} ({} x {} cells of {} m, EPSG:{})",
            a.out.display(),
            a.dem.display(),
            grid.cols,
            grid.rows,
            grid.cell_m,
            grid.epsg
        );
    }
    Ok(())
}
