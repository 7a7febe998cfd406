//! `locomap map`: the layered, direction-dependent cost map of a table on a site.

use super::Global;
use locomap::Error;
use locomap::run::single::{MapJob, map};
use std::path::{Path, PathBuf};

/// Flags of `locomap map`.
#[derive(clap::Args)]
pub struct Args {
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
}

/// Writes the map and its preview and prints the grid and the mean display cost.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let preview = a.preview.unwrap_or_else(|| a.out.with_extension("png"));
    let bar = crate::progress::block_bar(g.quiet, "map");
    let s = map(MapJob {
        site: &a.site,
        table: &a.table,
        out: &a.out,
        headings: a.headings,
        uint8: a.uint8.as_deref(),
        preview: &preview,
        progress: Some(&bar),
    })?;
    bar.finish_and_clear();
    if !g.quiet {
        print(&a.out, &s, &preview);
    }
    Ok(())
}

fn print(out: &Path, s: &locomap::costmap::MapSummary, preview: &Path) {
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
