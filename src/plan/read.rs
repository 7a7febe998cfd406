//! Reading a map for planning: a `locomap map` GeoTIFF (its heading bands by name, its header,
//! its reserved values) or any cost raster, through one open [`Raster`], checked cell by cell,
//! held as Float32 or quantised costs; and the memory check before it.

use super::costs::{NODATA_CODE, code_table, quantise};
use super::{Costs, LayeredMap, Precision};
use crate::config::UnknownCost;
use crate::error::{Error, Result};
use crate::io::geotiff::Raster;
use std::path::Path;

impl LayeredMap {
    /// Reads a `locomap map` GeoTIFF (its heading bands by name, `max_uphill` skipped) or any
    /// single-band cost raster (used for every heading), as Float32.
    pub fn read(path: &Path, unknown: UnknownCost) -> Result<Self> {
        Self::read_as(path, unknown, Precision::Float32)
    }

    /// Reads a map (see [`LayeredMap::read`]) holding its costs at `precision`, band by band in
    /// strips of rows, so only the interleaved costs are held whole. Every cell must be a finite
    /// cost ≥ 0 or nodata (the band's nodata value, or NaN): A* with negative or infinite steps
    /// is neither admissible nor optimal, so such a map is refused with the band, the cell and
    /// the value, as is a map without any cost at all.
    ///
    /// In a locomap map (metadata `LAYOUT`), costs lie in [0, 1] (others are refused),
    /// impassable values ([`crate::costmap::reserved`]) become +∞ here and never-driven ones
    /// take `unknown`: impassable, or a cost. Any other raster's values are all costs.
    ///
    /// Quantised, the code step is the largest cost / 253: for a locomap map the largest of 1
    /// and the unknown cost; for another raster the largest value found by a first pass.
    pub fn read_as(path: &Path, unknown: UnknownCost, precision: Precision) -> Result<Self> {
        Self::read_raster(&Raster::open(path)?, unknown, precision)
    }

    /// [`LayeredMap::read_as`] of a map already open (names, metadata and bands read from the
    /// one dataset).
    pub(crate) fn read_raster(
        raster: &Raster,
        unknown: UnknownCost,
        precision: Precision,
    ) -> Result<Self> {
        let (path, grid) = (raster.path.as_path(), raster.grid);
        let names = raster.band_names()?;
        let header = crate::costmap::MapHeader::of_raster(raster)?;
        let bands = heading_bands(path, &names)?;
        let cells = CostCells {
            path,
            grid,
            strip_cells: STRIP_CELLS,
            nodata: band_nodata(raster, &bands)?,
            bands,
            layout: header.as_ref().map(|h| h.layout).filter(|l| {
                matches!(
                    l,
                    crate::costmap::header::Layout::Float32
                        | crate::costmap::header::Layout::Float32Layout2
                )
            }),
            unknown_cost: match unknown {
                UnknownCost::Impassable => f32::INFINITY,
                UnknownCost::Cost(c) => c as f32,
            },
        };
        let (n, h) = (grid.cols * grid.rows, cells.bands.len());
        if h == 0 {
            return Err(Error::input(path, "bands", "no cost band"));
        }
        let any_cost;
        let costs = match precision {
            Precision::Float32 => {
                let mut costs = vec![f32::NAN; n * h];
                any_cost = cells.fill(&mut costs, |c| c)?;
                Costs::Float32(costs)
            }
            Precision::Quantised => {
                let max = if cells.layout.is_some() {
                    let unknown = cells.unknown_cost;
                    1f32.max(if unknown.is_finite() { unknown } else { 0.0 })
                } else {
                    cells.max_finite()?
                };
                let step = max / 253.0;
                let mut codes = vec![NODATA_CODE; n * h];
                any_cost = cells.fill(&mut codes, |c| quantise(c, step))?;
                Costs::Quantised {
                    codes,
                    step,
                    lut: Box::new(code_table(step)),
                }
            }
        };
        if !any_cost {
            return Err(Error::input(
                path,
                "every band",
                "no cell holds a cost: every cell is nodata or NaN (is this the right file, or \
                 does it need a nodata value declared?)",
            ));
        }
        Ok(Self {
            grid,
            headings: h,
            costs,
        })
    }

    /// Refuses planning on a map (already open) that would not fit in memory
    /// (`crate::memory::plan_bytes` for `searches` search states held at once and `written`
    /// bytes per cell of results, costs at `precision`) against `max` bytes or, without it,
    /// the memory available: exit 3 with the estimate and the way out, instead of an
    /// allocation failure halfway.
    pub(crate) fn check_memory_of(
        raster: &Raster,
        max: Option<u64>,
        precision: Precision,
        searches: u64,
        written: u64,
    ) -> Result<()> {
        let path = raster.path.as_path();
        let (cols, rows) = (raster.grid.cols, raster.grid.rows);
        let names = raster.band_names()?;
        let headings = heading_bands(path, &names)?.len().max(1);
        let cells = (cols * rows) as u64;
        let bytes_per_cost = match precision {
            Precision::Float32 => 4,
            Precision::Quantised => 1,
        };
        crate::memory::check(
            format!(
                "planning on {} ({cols} × {rows} cells, {headings} heading layers{})",
                path.display(),
                if precision == Precision::Quantised {
                    ", quantised"
                } else {
                    ""
                }
            ),
            crate::memory::plan_bytes(cells, headings as u64, bytes_per_cost, searches, written),
            max,
            if precision == Precision::Float32 {
                "hold the costs as UInt8 (--quantise: a quarter of the memory, the route optimal \
                 for costs rounded to 254 levels), plan on a window of the map (gdal_translate \
                 -srcwin COL ROW WIDTH HEIGHT), or on a map with fewer headings (locomap map \
                 --headings 4)"
            } else {
                "plan on a window of the map (gdal_translate -srcwin COL ROW WIDTH HEIGHT), or on \
                 a map with fewer headings (locomap map --headings 4)"
            },
        )
    }
}

/// Each heading band's nodata value, from the open raster.
fn band_nodata(raster: &Raster, bands: &[(usize, &String)]) -> Result<Vec<Option<f32>>> {
    bands
        .iter()
        .map(|(index, _)| {
            Ok(
                crate::io::geotiff::nodata_of(&raster.ds, &raster.path, index + 1)?
                    .map(|v| v as f32),
            )
        })
        .collect()
}

/// Cells of a strip of rows read at once (4 Mi: 16 MiB of Float32 per band and thread).
const STRIP_CELLS: usize = 1 << 22;

/// The cost bands of a map, read in strips of rows, every cell checked and mapped.
struct CostCells<'a> {
    /// The file (each reading thread opens its own GDAL handle of it).
    path: &'a Path,
    /// Its grid.
    grid: crate::grid::GridSpec,
    /// Cells per strip read at once ([`STRIP_CELLS`]), rounded up to whole 256-row block rows.
    strip_cells: usize,
    /// (band index from 0, name) of each heading band, in heading order.
    bands: Vec<(usize, &'a String)>,
    /// Each heading band's nodata value.
    nodata: Vec<Option<f32>>,
    /// The layout of a locomap Float32 map, whose reserved values apply; `None` for any
    /// other raster.
    layout: Option<crate::costmap::header::Layout>,
    /// The cost of a never-driven cell (+∞ when impassable).
    unknown_cost: f32,
}

impl CostCells<'_> {
    /// Rows per strip: whole 256-row block rows of ~`strip_cells` cells, so each tile is
    /// decoded once.
    fn strip_rows(&self) -> usize {
        let cols = self.grid.cols.max(1);
        (self.strip_cells / cols).div_ceil(256).max(1) * 256
    }

    /// Writes `convert(cost)` of every cell of every band into `out` (interleaved: cell i's
    /// heading k at i · h + k), each cost checked and mapped ([`CostCells::strip`]); whether
    /// any cell holds a cost (is not nodata). Strips are read in parallel, each worker on its
    /// own GDAL handle of the file (a handle is not shared between threads), into disjoint
    /// ranges of `out`; of several refused cells the first strip's is reported, so the error
    /// does not depend on the threads.
    fn fill<T: Send>(&self, out: &mut [T], convert: impl Fn(f32) -> T + Sync) -> Result<bool> {
        use rayon::prelude::*;
        let (cols, h) = (self.grid.cols, self.bands.len());
        let strip_rows = self.strip_rows();
        let strips: Vec<Result<bool>> = out
            .par_chunks_mut(strip_rows * cols * h)
            .enumerate()
            .map_init(
                || crate::io::geotiff::open_raster(self.path),
                |ds, (s, chunk)| {
                    let ds = ds
                        .as_ref()
                        .map_err(|e| Error::input(self.path, "file", e.to_string()))?;
                    let mut any = false;
                    self.strip(ds, s * strip_rows, |j, k, c| {
                        any |= !c.is_nan();
                        chunk[j * h + k] = convert(c);
                    })?;
                    Ok(any)
                },
            )
            .collect();
        strips
            .into_iter()
            .try_fold(false, |any, strip| Ok(any | strip?))
    }

    /// The largest finite cost of any band (0 when there is none), strips read as in
    /// [`CostCells::fill`].
    fn max_finite(&self) -> Result<f32> {
        use rayon::prelude::*;
        let strip_rows = self.strip_rows();
        let strips: Vec<Result<f32>> = (0..self.grid.rows.div_ceil(strip_rows))
            .into_par_iter()
            .map_init(
                || crate::io::geotiff::open_raster(self.path),
                |ds, s| {
                    let ds = ds
                        .as_ref()
                        .map_err(|e| Error::input(self.path, "file", e.to_string()))?;
                    let mut max = 0f32;
                    self.strip(ds, s * strip_rows, |_, _, c| {
                        if c.is_finite() {
                            max = max.max(c);
                        }
                    })?;
                    Ok(max)
                },
            )
            .collect();
        strips
            .into_iter()
            .try_fold(0f32, |max, strip| Ok(max.max(strip?)))
    }

    /// Calls `put(cell index within the strip, heading k, cost)` for every cell of every band
    /// in the strip of rows from `row0`, band by band, checked and mapped (nodata → NaN, a
    /// locomap map's impassable → +∞ and unknown → `unknown_cost`); a value that is none of
    /// these is refused with its band, cell and value.
    fn strip(
        &self,
        ds: &gdal::Dataset,
        row0: usize,
        mut put: impl FnMut(usize, usize, f32),
    ) -> Result<()> {
        use crate::costmap::Reserved;
        let (path, grid) = (self.path, self.grid);
        let cols = grid.cols;
        let rows = self.strip_rows().min(grid.rows - row0);
        let ours = self.layout.is_some();
        for (k, (index, name)) in self.bands.iter().enumerate() {
            let nd = self.nodata[k];
            let values =
                crate::io::geotiff::read_window::<f32>(ds, path, index + 1, 0, row0, cols, rows)?;
            for (j, &v) in values.iter().enumerate() {
                let nodata = nd == Some(v) || v.is_nan();
                let special = if ours {
                    crate::costmap::reserved(v)
                } else {
                    None
                };
                let fits = v.is_finite() && v >= 0.0 && (!ours || v <= 1.0);
                if !nodata && special.is_none() && !fits {
                    let i = row0 * cols + j;
                    return Err(self.refuse(*index, name, (i % cols, i / cols), v, nd));
                }
                let c = match (nodata, special) {
                    (true, _) => f32::NAN,
                    (_, Some((Reserved::Impassable, _))) => f32::INFINITY,
                    (_, Some((Reserved::Unknown, _))) => self.unknown_cost,
                    (_, None) => v,
                };
                put(j, k, c);
            }
        }
        Ok(())
    }

    /// The error for a value that is neither a cost, nodata nor (in our layout) reserved.
    fn refuse(
        &self,
        index: usize,
        name: &str,
        (col, row): (usize, usize),
        v: f32,
        nodata: Option<f32>,
    ) -> Error {
        Error::input(
            self.path,
            format!("band {} ({name}), cell (col {col}, row {row})", index + 1),
            match self.layout {
                Some(layout) => format!(
                    "cost {v} is outside the map layout {} (costs in [0, 1], [2, 3) impassable, \
                     [1.5, 2) never driven, {} nodata)",
                    layout.as_str(),
                    crate::costmap::NODATA
                ),
                None => format!(
                    "cost {v} is not a finite value ≥ 0 (nor the band's nodata, {}); a cost map \
                     for planning needs costs ≥ 0",
                    nodata.map_or("none declared".to_string(), |v| v.to_string())
                ),
            },
        )
    }
}

/// The cost bands of a map as (0-based band index, name), in heading order: the display band
/// is skipped, bands named by compass point (`N`, `NE`, …) are put in bearing order whatever
/// their order in the file; a single band, or bands without heading names, are taken in file
/// order (one band: the same cost in every direction).
pub(crate) fn heading_bands<'a>(
    path: &Path,
    names: &'a [String],
) -> Result<Vec<(usize, &'a String)>> {
    let bands: Vec<(usize, &String)> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            ![
                crate::costmap::DISPLAY_BAND,
                crate::costmap::TURN_BAND,
                crate::costmap::SD_BAND,
            ]
            .contains(&n.as_str())
        })
        .collect();
    let headings = crate::heading::Headings::new(bands.len());
    let order: Vec<Option<usize>> = bands
        .iter()
        .map(|(_, n)| (0..bands.len()).find(|&k| headings.name(k) == **n))
        .collect();
    if bands.len() > 1 && order.iter().any(Option::is_some) {
        if let Some(j) = order.iter().position(Option::is_none) {
            return Err(Error::input(
                path,
                format!("band {} ({})", bands[j].0 + 1, bands[j].1),
                format!(
                    "is not a heading of a {}-heading map (expected the names {})",
                    bands.len(),
                    (0..bands.len())
                        .map(|k| headings.name(k))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let mut sorted: Vec<(usize, (usize, &String))> =
            order.iter().map(|k| k.unwrap_or(0)).zip(bands).collect();
        sorted.sort_by_key(|(k, _)| *k);
        if sorted.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(Error::input(path, "band names", "a heading appears twice"));
        }
        return Ok(sorted.into_iter().map(|(_, b)| b).collect());
    }
    Ok(bands)
}

#[cfg(test)]
#[path = "read_tests.rs"]
mod tests;
