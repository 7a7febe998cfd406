//! `locomap mosaic`: the tiles of `locomap map --tile I/N` joined into one map (a tiled GeoTIFF
//! or a COG), after checking they are the N tiles of one map: each index once, the same N,
//! rows that follow each other from the first to the last row, the same bands and layout.

use super::map::MapFormat;
use crate::costmap::MapHeader;
use crate::costmap::header::Tile;
use crate::error::{Error, Result};
use crate::io::geotiff::{self, Compression};
use std::path::{Path, PathBuf};

/// What `locomap mosaic` joins and writes.
pub struct MosaicJob<'a> {
    /// The tiles, in any order.
    pub tiles: &'a [PathBuf],
    /// The joined map.
    pub out: &'a Path,
    /// A tiled GeoTIFF or a COG.
    pub format: MapFormat,
    /// Block compression.
    pub compress: Compression,
    /// GDAL's compression threads (`None`: all cores).
    pub threads: Option<usize>,
}

/// What the checks read of one tile, from one open of it.
struct TileFacts<'a> {
    place: Tile,
    header: MapHeader,
    grid: geotiff::GridSpec,
    bands: Vec<String>,
    path: &'a PathBuf,
}

/// A tile's place ([`MapHeader::tile`]), header, grid and band names, refused when it has no
/// place.
fn facts_of(tile: &PathBuf) -> Result<TileFacts<'_>> {
    let missing = || {
        Error::input(
            tile,
            "metadata `TILE`",
            "missing: not a tile of `locomap map --tile I/N`",
        )
    };
    let raster = geotiff::Raster::open(tile)?;
    let header = MapHeader::of_raster(&raster)?.ok_or_else(missing)?;
    let place = header.tile.ok_or_else(missing)?;
    Ok(TileFacts {
        place,
        header,
        grid: raster.grid,
        bands: raster.band_names()?,
        path: tile,
    })
}

/// Why a tile whose first row is `row` is not of the map the first tile is of (its path, grid
/// and own metadata, read once; it starts at row 0, as the checks before ask): another grid
/// (CRS, cell size, columns, or a top `row` cells below the first tile's), or another build
/// (any metadata item but the tile's own: platform, table, layout, headings).
fn same_map(
    (first, a, ma): (&Path, &geotiff::GridSpec, &MapHeader),
    (b, mb): (&geotiff::GridSpec, &MapHeader),
    row: usize,
) -> Option<String> {
    let expected_top = a.max_y - row as f64 * a.cell_m;
    if a.epsg != b.epsg
        || a.cell_m != b.cell_m
        || a.cols != b.cols
        || a.min_x != b.min_x
        || (b.max_y - expected_top).abs() > 1e-6 * a.cell_m
    {
        return Some(format!(
            "is not on the grid of {}: EPSG:{} cells of {} m, {} columns from x {}, top y {} \
             where that grid puts its row {row} at EPSG:{} {} m, {} columns from x {}, top y {}",
            first.display(),
            b.epsg,
            b.cell_m,
            b.cols,
            b.min_x,
            b.max_y,
            a.epsg,
            a.cell_m,
            a.cols,
            a.min_x,
            expected_top
        ));
    }
    let (ma, mb) = (ma.without_tile(), mb.without_tile());
    if ma == mb {
        return None;
    }
    let (ia, ib) = (ma.items(), mb.items());
    let value = |m: &[(String, String)], k: &str| {
        m.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone())
    };
    let differs = ia
        .iter()
        .chain(&ib)
        .map(|(k, _)| k)
        .find(|k| value(&ia, k) != value(&ib, k))
        .cloned()
        .unwrap_or_else(|| "(the order of items)".into());
    Some(format!(
        "is a tile of another map than {}: metadata `{differs}` differs (every tile must come \
         from one `locomap map` of one table on one site, with the same --tile N)",
        first.display()
    ))
}

/// Checks the tiles, joins them (through a temporary tiled GeoTIFF for a COG) and writes the
/// map's QGIS style beside it.
///
/// Long: the command's steps in order (check every tile, join, COG, style), each a call with its message; the checks are `TileFacts`'.
pub fn mosaic(job: MosaicJob) -> Result<()> {
    if job.tiles.is_empty() {
        return Err(Error::Argument {
            argument: crate::error::Argument::Tiles,
            message: "no tiles given".into(),
        });
    }
    let mut places: Vec<TileFacts> = job.tiles.iter().map(facts_of).collect::<Result<_>>()?;
    places.sort_by_key(|f| f.place.index);
    let first = &places[0];
    let (n, full) = (first.place.of, first.place.full_rows);
    let mut next_row = 0;
    for (k, f) in places.iter().enumerate() {
        let (p, t) = (&f.place, f.path);
        let problem = if p.of != n || p.full_rows != full {
            Some(format!(
                "tile {}/{} of a map of {} rows, the others are of {n} tiles and {full} rows",
                p.index, p.of, p.full_rows
            ))
        } else if p.index != k + 1 {
            Some(format!(
                "tile {}/{n} where tile {}/{n} was expected (each of the {n} tiles once)",
                p.index,
                k + 1
            ))
        } else if p.rows.0 != next_row {
            Some(format!(
                "starts at row {} where the tile before ended at {next_row}",
                p.rows.0
            ))
        } else if f.bands != first.bands {
            Some("has other bands than the first tile".into())
        } else {
            same_map(
                (first.path, &first.grid, &first.header),
                (&f.grid, &f.header),
                p.rows.0,
            )
        };
        if let Some(problem) = problem {
            return Err(Error::input(t, "tile", problem));
        }
        next_row = p.rows.1;
    }
    if places.len() != n || next_row != full {
        return Err(Error::Argument {
            argument: crate::error::Argument::Tiles,
            message: format!(
                "{} of {n} tiles given, covering rows 0–{next_row} of {full}: the map needs all \
                 {n}",
                places.len()
            ),
        });
    }
    let threads = job
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    let tiles: Vec<PathBuf> = places.iter().map(|f| f.path.clone()).collect();
    let metadata = places[0].header.without_tile().items();
    match job.format {
        MapFormat::GTiff => {
            geotiff::mosaic(&tiles, job.out, &metadata, job.compress, Some(threads))?;
        }
        MapFormat::Cog => {
            let source = geotiff::cog_source_beside(job.out)?;
            geotiff::mosaic(&tiles, &source, &metadata, job.compress, Some(threads))?;
            geotiff::copy_to_cog(&source, job.out, job.compress, Some(threads))?;
        }
    }
    if let Some(display) = places[0]
        .bands
        .iter()
        .position(|b| b == crate::costmap::DISPLAY_BAND)
    {
        use crate::costmap::qml;
        qml::write_style(job.out, &qml::float_map_style(display + 1))?;
    }
    Ok(())
}

#[cfg(test)]
#[path = "mosaic_tests.rs"]
mod tests;
