//! `locomap map`: the layered, direction-dependent cost map of a table on a site, with its
//! QGIS styles and previews. The batch run writes its maps through [`write_map`] too.

use crate::config::{SiteConfig, paper};
use crate::costmap::MapSummary;
use crate::error::Result;
use crate::survey::classes::SiteHandles;
use crate::table::{self, CostTable, LandCover};
use std::path::Path;

/// The inputs of `locomap map`: the site and table files, the output, and how the map is
/// written (`write.threads`: blocks computed by that many rayon workers and compressed by as
/// many GDAL threads; `None`: all cores).
pub struct MapJob<'a> {
    /// Site config (DEM and land cover on one grid).
    pub site: &'a Path,
    /// Cost table (`cost_table.json` or a long CSV).
    pub table: &'a Path,
    /// Output GeoTIFF.
    pub out: &'a Path,
    /// Headings, copies, previews, format, compression, threads, tile.
    pub write: MapWrite<'a>,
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
    /// The name [`MapFormat::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::GTiff => "gtiff",
            Self::Cog => "cog",
        }
    }
}

impl std::str::FromStr for MapFormat {
    type Err = String;

    /// `gtiff` (or `tif`, `geotiff`) or `cog`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "gtiff" | "tif" | "geotiff" => Ok(Self::GTiff),
            "cog" => Ok(Self::Cog),
            _ => Err(format!("`{s}`: expected `gtiff` or `cog`")),
        }
    }
}

/// How [`write_map`] writes a map: everything of `locomap map` but the inputs' paths.
pub struct MapWrite<'a> {
    /// Heading layers: 4, 8 or 16.
    pub headings: usize,
    /// Also write a UInt8 copy here.
    pub uint8: Option<&'a Path>,
    /// What never-driven classes are on the map.
    pub unknown: crate::config::UnknownCost,
    /// Preview PNG (and, when the map has a confidence band, `<stem>_sd.png` beside it).
    pub preview: &'a Path,
    /// Advanced once per raster block.
    pub progress: Option<&'a dyn crate::progress::Progress>,
    /// A tiled GeoTIFF, or a Cloud-Optimised GeoTIFF.
    pub format: MapFormat,
    /// Block compression.
    pub compress: crate::io::geotiff::Compression,
    /// Threads compressing blocks (GDAL); `None`: GDAL's default. Blocks are computed on the
    /// caller's rayon pool.
    pub threads: Option<usize>,
    /// Write only tile I of N ([`crate::costmap::tile_rows`]), for `locomap mosaic`.
    pub tile: Option<(usize, usize)>,
}

/// Writes the layered map of a table on a site, its preview, and a QGIS style beside each map
/// file (`locomap map`, and every map of `locomap run`). As a COG the map is written to a
/// temporary tiled GeoTIFF beside `out` first (removed afterwards, also on failure).
pub fn write_map(
    site: &SiteConfig,
    table: &CostTable,
    out: &Path,
    w: &MapWrite,
) -> Result<MapSummary> {
    write_map_on(site, None, table, out, w, None)
}

/// [`write_map`] on the site's rasters already open (`open`; a run's, opened once), or
/// opened here; `also` visits every block after the map has taken it (one pass for both).
pub(crate) fn write_map_on(
    site: &SiteConfig,
    open: Option<SiteHandles>,
    table: &CostTable,
    out: &Path,
    w: &MapWrite,
    also: Option<crate::terrain::blocks::BlockVisit>,
) -> Result<MapSummary> {
    let source = match w.format {
        MapFormat::GTiff => None,
        MapFormat::Cog => Some(crate::io::geotiff::cog_source_beside(out)?),
    };
    let opts = crate::costmap::MapOptions {
        headings: w.headings,
        uint8: w.uint8,
        unknown: w.unknown,
        preview: true,
        progress: w.progress,
        compress: w.compress,
        threads: w.threads,
        tile: w.tile,
    };
    let target = source.as_deref().unwrap_or(out);
    let blocked = site.blocked_codes();
    // The layers asked for are checked before any raster is opened (as `write_layers` does).
    crate::costmap::check_headings(w.headings)?;
    let mut opened = None;
    let (dem, land_cover) = crate::survey::classes::given_or_open(open, site, &mut opened)?;
    let s = crate::costmap::write_layers_on(dem, land_cover, &blocked, table, target, &opts, also)?;

    if let Some(src) = &source {
        crate::io::geotiff::copy_to_cog(src, out, w.compress, w.threads)?;
    }
    use crate::costmap::qml;
    qml::write_style(out, &qml::float_map_style(w.headings + 1))?;
    if let Some(u8_path) = w.uint8 {
        qml::write_style(u8_path, &qml::uint8_map_style(w.headings + 1))?;
    }
    if let Some(p) = &s.preview {
        crate::report::costmap_png::write_costmap_png(w.preview, p, &table.platform)?;
        if !p.sd.is_empty() {
            crate::report::costmap_png::write_confidence_png(
                &crate::report::costmap_png::confidence_path(w.preview),
                p,
                &table.platform,
            )?;
        }
    }
    Ok(s)
}

/// `locomap map`: loads the site and the table, then [`write_map`] with blocks computed by
/// `threads` rayon workers and compressed by as many GDAL threads (all cores by default; the
/// bytes written are the same whatever the number). A long-CSV table is named after its folder
/// (`cost_tables/<platform>/…`).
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
    let threads = job
        .write
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    super::thread_pool(threads)?.install(|| {
        write_map(
            &site,
            &table,
            job.out,
            &MapWrite {
                threads: Some(threads),
                ..job.write
            },
        )
    })
}
