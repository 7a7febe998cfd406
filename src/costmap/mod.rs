//! Layered, direction-dependent cost maps (METHOD.md §9, the paper's §4.3 and Fig. 6).
//!
//! One Float32 band per heading (N, NE, … for 8): per cell the directional slope of the Horn
//! gradient along that heading gives the slope class, the table gives the cost in [0, 1], or
//! one of two reserved values: [`IMPASSABLE`] (blocked land cover, not traversable, over a
//! safety limit) and [`UNKNOWN`] (a never-driven class, unless `map.unknown` gives a cost);
//! nodata stays nodata (docs/formats.md, "Layered cost map"). A last band, `max_uphill`, is the
//! largest value over the headings that climb (all headings on flat cells): the paper's display
//! layer. The map is
//! computed and written block by block (256 × 256 with a one-cell halo), so memory stays flat in
//! the raster size. Classes are found by comparing the directional *tangent* with the tangents
//! of the class edges (precomputed), so no cell-heading needs an `atan`.

pub mod header;
pub mod qml;
mod values;

pub use header::{LAYOUT, LAYOUT_2, MapHeader};
pub use values::{
    IMPASSABLE, IMPASSABLE_U8, MAX_COST_U8, NODATA, NODATA_U8, Reserved, UNKNOWN, impassable_value,
    reserved, unknown_value,
};

use crate::config::UnknownCost;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, Raster, TiledWriter, WriteOptions};
use crate::table::{CostTable, Passability};
use crate::terrain::blocks::{SiteBlock, SiteBlocks};
use crate::terrain::raster::HaloBlock;
use rayon::prelude::*;
use std::path::Path;

/// Name of the display band (the paper's Fig. 6 layer); every band but it, [`TURN_BAND`] and
/// [`SD_BAND`] is a heading.
pub(crate) const DISPLAY_BAND: &str = "max_uphill";
/// Name of the optional last band: the turn cost of the cell's land cover [cost·m per 45° of
/// heading change] (`plan --turn-cost table`), when the table has turn costs.
pub const TURN_BAND: &str = "turn_cost";
/// Name of the optional confidence band, after the turn costs: the largest over the cell's
/// headings of the standard deviation of the class the heading falls in (`cost_sd` of
/// `cost_table.csv`), when a learned model filled the table (`[table] fill_model`); nodata where
/// no heading's class has one. `plan --risk K` plans on cost + K · this band.
pub const SD_BAND: &str = "cost_sd";
/// Cost lookup for one cell: land cover × slope class → map value, by tangent thresholds.
pub struct CostLookup {
    /// tan of the inner class edges, increasing.
    edge_tangents: Vec<f64>,
    /// Slope class of each interval between the edges (lowest first).
    classes: Vec<i32>,
    /// values[code][interval]: a cost, [`IMPASSABLE`] or [`UNKNOWN`]; impassable for codes the
    /// table does not know.
    costs: Vec<Vec<f32>>,
    /// Whether the table has a column for the code.
    known: Vec<bool>,
}

impl CostLookup {
    /// The lookup of a cost table: passable classes at their cost, impassable ones (and codes
    /// the table lacks) [`IMPASSABLE`], never-driven ones [`UNKNOWN`] or the `unknown` cost.
    pub fn new(table: &CostTable, unknown: UnknownCost) -> Self {
        let e = &table.slope_edges_deg;
        let edge_tangents = e[1..e.len() - 1]
            .iter()
            .map(|d| d.to_radians().tan())
            .collect();
        let classes = crate::terrain::slope_classes(e);
        let mut costs: Vec<Vec<f32>> = (0..=255u8)
            .map(|code| {
                (0..classes.len())
                    .map(|k| impassable_value(code, k))
                    .collect()
            })
            .collect();
        let mut known = vec![false; 256];
        for lc in &table.land_covers {
            known[lc.code as usize] = true;
            for (k, &c) in classes.iter().enumerate() {
                costs[lc.code as usize][k] = match (table.passability(lc.code, c), unknown) {
                    (Passability::Passable, _) => table.cost(lc.code, c) as f32,
                    (Passability::Impassable, _) => impassable_value(lc.code, k),
                    (Passability::Unknown, UnknownCost::Impassable) => unknown_value(lc.code, k),
                    (Passability::Unknown, UnknownCost::Cost(v)) => v as f32,
                };
            }
        }
        Self {
            edge_tangents,
            classes,
            costs,
            known,
        }
    }

    /// Whether the table knows land cover `code`.
    #[inline]
    pub fn knows(&self, code: u8) -> bool {
        self.known[code as usize]
    }

    /// Cost of travelling with directional tangent `tan` over land cover `code`.
    #[inline]
    pub fn cost(&self, code: u8, tan: f64) -> f32 {
        self.costs[code as usize][self.class_index(tan)]
    }

    /// Index (into [`CostLookup::classes`]) of the slope class of directional tangent `tan`.
    #[inline]
    pub(crate) fn class_index(&self, tan: f64) -> usize {
        self.edge_tangents.partition_point(|&e| e <= tan)
    }

    /// The slope classes, lowest first.
    pub fn classes(&self) -> &[i32] {
        &self.classes
    }
}

/// What `write_layers` produced.
#[derive(Debug, Clone)]
pub struct MapSummary {
    /// The map's grid (the DEM's).
    pub grid: GridSpec,
    /// Heading layers written.
    pub headings: usize,
    /// Cells of the grid.
    pub cells: usize,
    /// Cells without data (DEM or land-cover nodata).
    pub nodata_cells: usize,
    /// Mean of the display band over the data cells where it is a cost (not impassable or
    /// unknown).
    pub mean_max_uphill: f64,
    /// Cell-headings written as [`IMPASSABLE`] and as [`UNKNOWN`] (data cells only).
    pub impassable_cell_headings: usize,
    /// See `impassable_cell_headings`.
    pub unknown_cell_headings: usize,
    /// The display band and hillshade, decimated, when [`MapOptions::preview`] asked for it.
    pub preview: Option<Preview>,
}

/// A decimated copy of the display band with the hillshade under it, for `report` to draw.
#[derive(Debug, Clone)]
pub struct Preview {
    /// Row-major (display cost or NaN for nodata, hillshade in [0, 1]).
    pub cells: Vec<(f32, f32)>,
    /// Preview columns.
    pub cols: usize,
    /// Preview rows.
    pub rows: usize,
    /// Size of a preview cell [m].
    pub cell_m: f64,
    /// The `cost_sd` band at the same cells (NaN: none), when the map has it; else empty.
    pub sd: Vec<f32>,
}

/// Options of [`write_layers`].
pub struct MapOptions<'a> {
    /// Heading layers: 4, 8 or 16.
    pub headings: usize,
    /// Also write a UInt8 copy (cost × 253, 254 = impassable or unknown, 255 = nodata) here.
    pub uint8: Option<&'a Path>,
    /// What never-driven classes are on the map (`map.unknown`).
    pub unknown: UnknownCost,
    /// Also return a decimated display band with hillshade ([`MapSummary::preview`]).
    pub preview: bool,
    /// Advanced by one per block written (its length is set here).
    pub progress: Option<&'a dyn crate::progress::Progress>,
    /// Block compression and GDAL's compression threads of the written files.
    pub compress: crate::io::geotiff::Compression,
    /// `NUM_THREADS` for GDAL's compression (`None`: one thread).
    pub threads: Option<usize>,
    /// Write only tile I of N (1-based): a strip of whole block rows ([`tile_rows`]).
    pub tile: Option<(usize, usize)>,
}

/// The rows of tile `i` of `n` (1-based) of a raster of `rows` rows: strips of
/// ⌊B / n⌋ block rows of 256 (B the raster's block rows), the last taking the remainder; an
/// error when `i` is not in 1..=n or the tile would be empty (n > B).
pub fn tile_rows(i: usize, n: usize, rows: usize) -> Result<std::ops::Range<usize>> {
    use crate::terrain::raster::BLOCK;
    let block_rows = rows.div_ceil(BLOCK);
    if n == 0 || i == 0 || i > n {
        return Err(Error::Option {
            field: "tile",
            message: format!("{i}/{n}: expected I/N with 1 ≤ I ≤ N"),
        });
    }
    if n > block_rows {
        return Err(Error::Option {
            field: "tile",
            message: format!(
                "{i}/{n}: the raster has {rows} rows, {block_rows} block rows of {BLOCK}, so at \
                 most {block_rows} tiles"
            ),
        });
    }
    let per = block_rows / n;
    let start = (i - 1) * per * BLOCK;
    let end = if i == n { rows } else { i * per * BLOCK };
    Ok(start..end)
}

/// Computes the layers of `table` on the site's DEM and land cover and writes them to `out`.
pub fn write_layers(
    dem_path: &Path,
    land_cover_path: &Path,
    blocked: &[u8],
    table: &CostTable,
    out: &Path,
    opts: &MapOptions,
) -> Result<MapSummary> {
    check_headings(opts.headings)?;
    let (dem, land_cover) = crate::terrain::dem::open_site_rasters(dem_path, land_cover_path)?;
    write_layers_on(&dem, &land_cover, blocked, table, out, opts, None)
}

/// `--headings` is 4, 8 or 16.
pub(crate) fn check_headings(n: usize) -> Result<()> {
    if ![4, 8, 16].contains(&n) {
        return Err(Error::Option {
            field: "headings",
            message: format!("{n}: expected 4, 8 or 16"),
        });
    }
    Ok(())
}

/// [`write_layers`] on a DEM and land cover already open (a run's, opened once); `also`, when
/// given, visits every block after the map has taken it (a run's coverage, from the same pass).
///
/// Long: the block loop keeps the per-block buffers, the running sums and the preview sampling in view together; the per-cell work is in `cell_costs`.
pub fn write_layers_on(
    dem_raster: &Raster,
    land_cover_raster: &Raster,
    blocked: &[u8],
    table: &CostTable,
    out: &Path,
    opts: &MapOptions,
    mut also: Option<crate::terrain::blocks::BlockVisit>,
) -> Result<MapSummary> {
    let n = opts.headings;
    check_headings(n)?;
    let site = SiteBlocks::new(dem_raster, Some(land_cover_raster))?;
    let land_cover_path = land_cover_raster.path.as_path();
    let full = site.grid();
    if also.is_some() && opts.tile.is_some() {
        return Err(Error::Invalid(
            "a tile of the map cannot feed a stage that reads the whole site".into(),
        ));
    }
    // A tile: its rows of the whole grid, written as a raster of its own.
    let rows = match opts.tile {
        Some((i, t)) => tile_rows(i, t, full.rows)?,
        None => 0..full.rows,
    };
    let grid = GridSpec {
        max_y: full.max_y - rows.start as f64 * full.cell_m,
        rows: rows.len(),
        ..full
    };
    let lc_nd = site.land_cover_nodata();
    let lookup = CostLookup::new(table, opts.unknown);
    let mut turn_of = [NODATA; 256];
    for t in &table.turn_costs {
        turn_of[t.land_cover as usize] = t.turn_cost as f32;
    }
    let turn_band = !table.turn_costs.is_empty();
    // The classes' sds by land-cover code and class index (NaN: none), when the table has any.
    let sd_of = class_sds(table);
    let sd_band = sd_of.is_some();
    let headings = crate::heading::Headings::new(n);
    let dirs: Vec<(f64, f64)> = (0..n).map(|k| headings.unit_vector(k)).collect();
    let tile = opts.tile.map(|(index, of)| header::Tile {
        index,
        of,
        rows: (rows.start, rows.end),
        full_rows: full.rows,
    });
    let (mut w, mut w8) = create_writers(out, opts, &grid, headings, table, tile)?;
    // Preview: every `stride`-th cell, at most ~1000 px on the long side.
    let stride = grid.cols.max(grid.rows).div_ceil(1000).max(1);
    let (pw, ph) = (grid.cols.div_ceil(stride), grid.rows.div_ceil(stride));
    let mut preview = vec![(f32::NAN, 0.5f32); if opts.preview { pw * ph } else { 0 }];
    let mut preview_sd = vec![f32::NAN; if opts.preview && sd_band { pw * ph } else { 0 }];
    let (mut nodata_cells, mut sum, mut costed_cells) = (0usize, 0.0f64, 0usize);
    let (mut impassable, mut unknown) = (0usize, 0usize);
    site.for_each_in(rows.clone(), opts.progress, |site_block| {
        let SiteBlock {
            block,
            gradient: g,
            codes,
        } = site_block;
        let HaloBlock {
            c0,
            r0,
            w: bw,
            h: bh,
            ..
        } = *block;
        // The block's first row in the written raster.
        let wr0 = r0 - rows.start;
        // The cells' values, band-interleaved, computed row by row in parallel (rayon); the
        // counts are integers, so their sums do not depend on the threads, and the mean is
        // summed below in cell order as before.
        let nb = n + 1 + turn_band as usize + sd_band as usize;
        let mut cells = vec![NODATA; bw * bh * nb];
        let counts: Vec<Result<[usize; 3]>> = cells
            .par_chunks_mut(bw * nb)
            .enumerate()
            .map(|(r, row)| {
                // nodata cells, impassable and unknown cell-headings of the row.
                let mut counts = [0usize; 3];
                for c in 0..bw {
                    let o = r * bw + c;
                    let i = block.halo_index(c, r);
                    let code = codes[o];
                    let (gx, gy) = (g.dz_dx[i] as f64, g.dz_dy[i] as f64);
                    if gx.is_nan() || lc_nd == Some(code) {
                        counts[0] += 1;
                        continue;
                    }
                    let is_blocked = blocked.contains(&code);
                    if !is_blocked && !lookup.knows(code) {
                        return Err(Error::input(
                            land_cover_path,
                            format!("cell (col {}, row {})", c0 + c, r0 + r),
                            format!(
                                "land-cover code {code} is not in the legend of the site config \
                                 (nor in the cost table)"
                            ),
                        ));
                    }
                    let cell = &mut row[c * nb..(c + 1) * nb];
                    let display = cell_costs(
                        &lookup,
                        &dirs,
                        table.slope_mode,
                        code,
                        is_blocked,
                        (gx, gy),
                        |k, cost| {
                            cell[k] = cost;
                            match reserved(cost) {
                                Some((Reserved::Impassable, _)) => counts[1] += 1,
                                Some((Reserved::Unknown, _)) => counts[2] += 1,
                                None => {}
                            }
                        },
                    );
                    cell[n] = display;
                    if turn_band {
                        cell[n + 1] = turn_of[code as usize];
                    }
                    if let Some(sds) = &sd_of {
                        let largest = dirs
                            .iter()
                            .map(|&dir| {
                                let tan = table.slope_mode.tangent((gx, gy), dir);
                                sds[code as usize][lookup.class_index(tan)]
                            })
                            .filter(|v| !v.is_nan())
                            .fold(f32::NAN, f32::max);
                        cell[nb - 1] = if largest.is_nan() { NODATA } else { largest };
                    }
                }
                Ok(counts)
            })
            .collect();
        for row in counts {
            let [nd, imp, unk] = row?;
            nodata_cells += nd;
            impassable += imp;
            unknown += unk;
        }
        let mut bands: Vec<Vec<f32>> = (0..nb).map(|_| Vec::with_capacity(bw * bh)).collect();
        for cell in cells.chunks_exact(nb) {
            for (b, &v) in bands.iter_mut().zip(cell) {
                b.push(v);
            }
        }
        for r in 0..bh {
            for c in 0..bw {
                let o = r * bw + c;
                let display = bands[n][o];
                if display == NODATA {
                    continue;
                }
                if display <= 1.0 {
                    sum += display as f64;
                    costed_cells += 1;
                }
                let (gr, gc) = (wr0 + r, c0 + c);
                if !preview.is_empty() && gr % stride == 0 && gc % stride == 0 {
                    preview[(gr / stride) * pw + gc / stride] = (
                        display,
                        crate::terrain::hillshade(g, block.halo_index(c, r)) as f32,
                    );
                    if sd_band {
                        let v = bands[nb - 1][o];
                        preview_sd[(gr / stride) * pw + gc / stride] =
                            if v == NODATA { f32::NAN } else { v };
                    }
                }
            }
        }
        if let Some(w8) = w8.as_mut() {
            for (k, b) in bands.iter().take(n + 1).enumerate() {
                w8.write_window(k, c0, wr0, bw, bh, to_uint8(b))?;
            }
        }
        for (k, b) in bands.into_iter().enumerate() {
            w.write_window(k, c0, wr0, bw, bh, b)?;
        }
        match also.as_mut() {
            Some(visit) => visit(site_block),
            None => Ok(()),
        }
    })?;
    w.finish()?;
    if let Some(w8) = w8 {
        w8.finish()?;
    }
    Ok(MapSummary {
        grid,
        headings: n,
        cells: grid.cols * grid.rows,
        nodata_cells,
        mean_max_uphill: if costed_cells > 0 {
            sum / costed_cells as f64
        } else {
            f64::NAN
        },
        impassable_cell_headings: impassable,
        unknown_cell_headings: unknown,
        preview: opts.preview.then_some(Preview {
            cells: preview,
            cols: pw,
            rows: ph,
            cell_m: stride as f64 * grid.cell_m,
            sd: preview_sd,
        }),
    })
}

/// The Float32 writer of the layers (band names = headings, then `max_uphill`; metadata: the
/// layout and its reserved values, platform, method, table hash, heading bearings) and the
/// optional UInt8 writer with the same bands and its own reserved values.
fn create_writers(
    out: &Path,
    opts: &MapOptions,
    grid: &GridSpec,
    headings: crate::heading::Headings,
    table: &CostTable,
    tile: Option<header::Tile>,
) -> Result<(TiledWriter<f32>, Option<TiledWriter<u8>>)> {
    let uint8 = opts.uint8;
    let n = headings.count();
    let mut names: Vec<String> = (0..n).map(|k| headings.name(k)).collect();
    names.push(DISPLAY_BAND.into());
    // The UInt8 copy holds costs only; the Float32 map also the turn costs, when there are.
    let name_refs8: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut name_refs = name_refs8.clone();
    if !table.turn_costs.is_empty() {
        name_refs.push(TURN_BAND);
    }
    if class_sds(table).is_some() {
        name_refs.push(SD_BAND);
    }
    let header = MapHeader::of_table(table, opts.unknown, headings, tile);
    let items = header.items();
    let meta: Vec<(&str, String)> = items.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
    let w = TiledWriter::<f32>::create(
        out,
        grid,
        &name_refs,
        &WriteOptions {
            nodata: Some(NODATA as f64),
            metadata: &meta,
            compress: opts.compress,
            threads: opts.threads,
            ..Default::default()
        },
    )?;
    let w8 = match uint8 {
        Some(p) => {
            let items8 = header.uint8().items();
            let meta8: Vec<(&str, String)> = items8
                .iter()
                .map(|(k, v)| (k.as_str(), v.clone()))
                .collect();
            Some(TiledWriter::<u8>::create(
                p,
                grid,
                &name_refs8,
                &WriteOptions {
                    nodata: Some(NODATA_U8 as f64),
                    metadata: &meta8,
                    compress: opts.compress,
                    threads: opts.threads,
                    ..Default::default()
                },
            )?)
        }
        None => None,
    };
    Ok((w, w8))
}

/// The cost of one cell in every heading (given to `set` as (layer, cost)), and its display
/// value: the largest cost over the headings that climb (over all headings on flat ground).
#[inline]
fn cell_costs(
    lookup: &CostLookup,
    dirs: &[(f64, f64)],
    mode: crate::config::SlopeMode,
    code: u8,
    is_blocked: bool,
    (gx, gy): (f64, f64),
    mut set: impl FnMut(usize, f32),
) -> f32 {
    let (mut max_up, mut max_all) = (f32::NAN, 0.0f32);
    for (k, &dir) in dirs.iter().enumerate() {
        let tan = mode.tangent((gx, gy), dir);
        let cost = if is_blocked {
            impassable_value(code, lookup.class_index(tan))
        } else {
            lookup.cost(code, tan)
        };
        set(k, cost);
        max_all = max_all.max(cost);
        if tan > 1e-9 {
            max_up = if max_up.is_nan() {
                cost
            } else {
                max_up.max(cost)
            };
        }
    }
    if max_up.is_nan() { max_all } else { max_up }
}

/// Each class's cost sd by land-cover code (256 rows) and slope class index, NaN where it has
/// none (blocked, not traversable, fallback); `None` when no cell of the table has one (the
/// ordinal filling).
fn class_sds(table: &CostTable) -> Option<Vec<Vec<f32>>> {
    if table.cells.iter().all(|c| c.cost_sd.is_none()) {
        return None;
    }
    let k = table.slope_classes.len();
    let mut sds = vec![vec![f32::NAN; k]; 256];
    for c in &table.cells {
        if let (Some(sd), Some(j)) = (
            c.cost_sd,
            table.slope_classes.iter().position(|&s| s == c.slope_class),
        ) {
            sds[c.land_cover as usize][j] = sd as f32;
        }
    }
    Some(sds)
}

/// A Float32 layer as UInt8: cost × 253, impassable and unknown 254, nodata 255.
fn to_uint8(band: &[f32]) -> Vec<u8> {
    band.iter()
        .map(|&x| {
            if x == NODATA {
                NODATA_U8
            } else if x > 1.0 {
                IMPASSABLE_U8
            } else {
                (x.clamp(0.0, 1.0) * MAX_COST_U8 as f32).round() as u8
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
