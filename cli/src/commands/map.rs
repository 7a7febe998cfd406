//! `locomap map`: the layered, direction-dependent cost map of a table on a site.

use super::Global;
use locomap::Error;
use locomap::ops::map::{MapFormat, MapJob, MapWrite, map};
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
    #[arg(long, default_value_t = locomap::config::MapConfig::default().headings)]
    headings: usize,
    /// Also write a UInt8 copy (cost × 253, 254 = impassable, 255 = nodata) for costmap-style
    /// consumers.
    #[arg(long)]
    uint8: Option<PathBuf>,
    /// Never-driven classes: `impassable` (marked unknown on the map, priced by `plan
    /// --unknown`) or a cost in [0, 1] written for them.
    #[arg(long, default_value_t = locomap::config::UnknownCost::default())]
    unknown: locomap::config::UnknownCost,
    /// Preview PNG (default: the output name with .png).
    #[arg(long)]
    preview: Option<PathBuf>,
    /// `gtiff` (a tiled GeoTIFF) or `cog` (a Cloud-Optimised GeoTIFF with overviews and
    /// statistics, for serving).
    #[arg(long, default_value = locomap::ops::map::MapFormat::default().as_str())]
    format: MapFormat,
    #[command(flatten)]
    write: super::RasterWriteArgs,
    /// Write only tile I of N: a strip of whole 256-row block rows (the last takes the
    /// remainder), each computed with the rows around it, to be joined by `locomap mosaic`.
    #[arg(long, value_parser = parse_tile)]
    tile: Option<(usize, usize)>,
}

fn parse_tile(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}`: expected I/N, e.g. 3/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    Ok((
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}

/// Writes the map and its preview and prints the grid and the mean display cost.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let preview = a.preview.unwrap_or_else(|| a.out.with_extension("png"));
    let bar = crate::progress::block_bar(g.quiet, "map");
    let s = map(MapJob {
        site: &a.site,
        table: &a.table,
        out: &a.out,
        write: MapWrite {
            headings: a.headings,
            uint8: a.uint8.as_deref(),
            unknown: a.unknown,
            preview: &preview,
            progress: Some(&bar),
            format: a.format,
            compress: a.write.compress,
            threads: a.write.threads,
            tile: a.tile,
        },
    })?;
    bar.finish_and_clear();
    if !g.quiet {
        print(&a.out, &s, &preview);
    }
    Ok(())
}

fn print(out: &Path, s: &locomap::costmap::MapSummary, preview: &Path) {
    println!(
        "{}: {} heading layers + max_uphill, {} x {} cells of {} m (EPSG:{}), {} nodata cells, mean max_uphill cost {:.3}, cell-headings impassable {:.1} %, unknown {:.1} %; preview {}",
        out.display(),
        s.headings,
        s.grid.cols,
        s.grid.rows,
        s.grid.cell_m,
        s.grid.epsg,
        s.nodata_cells,
        s.mean_max_uphill,
        share(s, s.impassable_cell_headings),
        share(s, s.unknown_cell_headings),
        preview.display()
    );
}

/// `n` as a percentage of the map's cell-headings with data.
fn share(s: &locomap::costmap::MapSummary, n: usize) -> f64 {
    100.0 * n as f64 / ((s.cells - s.nodata_cells) * s.headings).max(1) as f64
}

/// Flags of `locomap mosaic`.
#[derive(clap::Args)]
pub struct MosaicArgs {
    /// The joined map (a `.cog` name, or `--format cog`, writes a Cloud-Optimised GeoTIFF).
    #[arg(long)]
    out: PathBuf,
    /// `gtiff` or `cog` (default: `cog` for a `.cog` name, else `gtiff`).
    #[arg(long)]
    format: Option<MapFormat>,
    #[command(flatten)]
    write: super::RasterWriteArgs,
    /// The tiles of `locomap map --tile I/N`, in any order.
    #[arg(required = true)]
    tiles: Vec<PathBuf>,
}

/// Joins the tiles and prints what was written.
pub fn exec_mosaic(a: MosaicArgs, g: &Global) -> Result<(), Error> {
    let format = a.format.unwrap_or(
        if a.out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("cog"))
        {
            MapFormat::Cog
        } else {
            MapFormat::GTiff
        },
    );
    locomap::ops::mosaic::mosaic(locomap::ops::mosaic::MosaicJob {
        tiles: &a.tiles,
        out: &a.out,
        format,
        compress: a.write.compress,
        threads: a.write.threads,
    })?;
    if !g.quiet {
        println!("{}: {} tiles joined", a.out.display(), a.tiles.len());
    }
    Ok(())
}
