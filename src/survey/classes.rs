//! Every cell-heading's class of a cost table on a site: the land cover and the slope class the
//! layered map gives that cell in that heading (the same Horn gradient, slope mode and tangent
//! thresholds as `costmap`), computed block by block.

use crate::config::SiteConfig;
use crate::costmap::CostLookup;
use crate::error::{Error, Result};
use crate::heading::Headings;
use crate::io::geotiff::{GridSpec, Raster, open_projected};
use crate::table::CostTable;
use crate::terrain::blocks::{SiteBlock, SiteBlocks};
use crate::terrain::raster::HaloBlock;

/// No class: a nodata cell, or a blocked land cover the table has no column for.
pub const NO_CLASS: u16 = u16::MAX;

/// A site's DEM and land cover already open (a run's: [`crate::terrain::raster::SiteRasters`]).
pub(crate) type SiteHandles<'a> = (&'a Raster, &'a Raster);

/// The handles given, or the site's rasters opened here and held in `opened`.
pub(crate) fn given_or_open<'a>(
    given: Option<SiteHandles<'a>>,
    site: &SiteConfig,
    opened: &'a mut Option<(Raster, Raster)>,
) -> Result<SiteHandles<'a>> {
    Ok(match given {
        Some(handles) => handles,
        None => {
            let pair = opened.insert(crate::terrain::dem::open_site_rasters(
                &site.dem_path(),
                &site.land_cover_path(),
            )?);
            (&pair.0, &pair.1)
        }
    })
}

/// Calls `visit(block, classes, gradients)` for every block of the site (its rasters `open`,
/// or opened here): `classes[o · h + k]` is the index into `table.cells` of block cell `o`
/// (row-major in the block) in heading `k`, or [`NO_CLASS`]; `gradients[o]` the cell's Horn
/// gradient (dz/dx, dz/dy; NaN on nodata).
pub fn visit_classes(
    site: &SiteConfig,
    open: Option<SiteHandles>,
    table: &CostTable,
    headings: usize,
    mut visit: impl FnMut(&HaloBlock, &[u16], &[(f32, f32)]) -> Result<()>,
) -> Result<GridSpec> {
    let mut opened = None;
    let (dem, land_cover) = given_or_open(open, site, &mut opened)?;
    let blocks = SiteBlocks::new(dem, Some(land_cover))?;
    let mut classes = BlockClasses::new(site, table, headings, &blocks);
    blocks.for_each(None, |b| {
        classes.of(b)?;
        visit(&b.block, &classes.classes, &classes.gradients)
    })?;
    Ok(blocks.grid())
}

/// How a site block's cells become classes of a table in every heading (the land cover's
/// column, the slope class of the map's tangent), and the last block's classes.
pub struct BlockClasses<'t> {
    table: &'t CostTable,
    lookup: CostLookup,
    /// The table's column of each land-cover code.
    column: [Option<usize>; 256],
    blocked: Vec<u8>,
    /// Unit vectors of the headings.
    dirs: Vec<(f64, f64)>,
    land_cover_nodata: Option<u8>,
    land_cover_path: std::path::PathBuf,
    /// The last block's classes, `classes[o · headings + k]` (see [`visit_classes`]).
    pub classes: Vec<u16>,
    /// The last block's gradients, per cell.
    pub gradients: Vec<(f32, f32)>,
}

impl<'t> BlockClasses<'t> {
    /// The classes of `table` with `headings` headings on the blocks of `blocks`.
    pub fn new(
        site: &SiteConfig,
        table: &'t CostTable,
        headings: usize,
        blocks: &SiteBlocks,
    ) -> Self {
        let mut column = [None::<usize>; 256];
        for (j, l) in table.land_covers.iter().enumerate() {
            column[l.code as usize] = Some(j);
        }
        let h = Headings::new(headings);
        BlockClasses {
            table,
            lookup: CostLookup::new(table, crate::config::UnknownCost::Impassable),
            column,
            blocked: site.blocked_codes(),
            dirs: (0..headings).map(|k| h.unit_vector(k)).collect(),
            land_cover_nodata: blocks.land_cover_nodata(),
            land_cover_path: blocks.land_cover_path().to_path_buf(),
            classes: Vec::new(),
            gradients: Vec::new(),
        }
    }

    /// Fills [`BlockClasses::classes`] and [`BlockClasses::gradients`] for block `b`; a
    /// land-cover code outside the legend and the table is refused, naming the cell.
    pub fn of(&mut self, b: &SiteBlock) -> Result<()> {
        let (bw, bh, headings) = (b.block.w, b.block.h, self.dirs.len());
        let n_classes = self.table.slope_classes.len();
        self.classes.clear();
        self.classes.resize(bw * bh * headings, NO_CLASS);
        self.gradients.clear();
        self.gradients.resize(bw * bh, (f32::NAN, f32::NAN));
        for r in 0..bh {
            for c in 0..bw {
                let o = r * bw + c;
                let i = b.block.halo_index(c, r);
                let code = b.codes[o];
                let (gx, gy) = (b.gradient.dz_dx[i] as f64, b.gradient.dz_dy[i] as f64);
                if gx.is_nan() || self.land_cover_nodata == Some(code) {
                    continue;
                }
                let col = self.column[code as usize];
                if col.is_none() && !self.blocked.contains(&code) {
                    return Err(Error::input(
                        &self.land_cover_path,
                        format!("cell (col {}, row {})", b.block.c0 + c, b.block.r0 + r),
                        format!(
                            "land-cover code {code} is not in the legend of the site config \
                             (nor in the cost table)"
                        ),
                    ));
                }
                self.gradients[o] = (gx as f32, gy as f32);
                let Some(j) = col else { continue };
                for (k, &dir) in self.dirs.iter().enumerate() {
                    let tan = self.table.slope_mode.tangent((gx, gy), dir);
                    self.classes[o * headings + k] =
                        (j * n_classes + self.lookup.class_index(tan)) as u16;
                }
            }
        }
        Ok(())
    }
}

/// The classes of every cell-heading of a site, held whole (for the survey's stretch search).
#[derive(Debug, Clone)]
pub struct ClassGrid {
    /// The site's grid.
    pub grid: GridSpec,
    /// Headings per cell.
    pub headings: usize,
    /// `classes[cell · headings + k]`: index into the table's cells, or [`NO_CLASS`].
    pub classes: Vec<u16>,
    /// Horn gradient (dz/dx, dz/dy) of each cell (NaN on nodata).
    pub gradients: Vec<(f32, f32)>,
    /// Which slope the classes mean.
    pub slope_mode: crate::config::SlopeMode,
}

impl ClassGrid {
    /// Bytes [`ClassGrid::compute`] holds for a grid.
    pub fn bytes(grid: &GridSpec, headings: usize) -> u64 {
        (grid.cols * grid.rows) as u64 * (2 * headings as u64 + 8)
    }

    /// Classes of `table` on the site, `headings` per cell; refused (exit 3) when they would
    /// not fit in memory.
    pub fn compute(site: &SiteConfig, table: &CostTable, headings: usize) -> Result<Self> {
        let (_, grid) = open_projected(&site.dem_path())?;
        crate::memory::check(
            format!(
                "the classes of {} ({} × {} cells, {headings} headings)",
                site.dem_path().display(),
                grid.cols,
                grid.rows
            ),
            Self::bytes(&grid, headings),
            None,
            "survey a window of the site (a smaller DEM and land cover)",
        )?;
        let n = grid.cols * grid.rows;
        let mut classes = vec![NO_CLASS; n * headings];
        let mut gradients = vec![(f32::NAN, f32::NAN); n];
        visit_classes(site, None, table, headings, |b, cl, gr| {
            for r in 0..b.h {
                let row = (b.r0 + r) * grid.cols + b.c0;
                let (src, len) = (r * b.w, b.w);
                classes[row * headings..(row + len) * headings]
                    .copy_from_slice(&cl[src * headings..(src + len) * headings]);
                gradients[row..row + len].copy_from_slice(&gr[src..src + len]);
            }
            Ok(())
        })?;
        Ok(Self {
            grid,
            headings,
            classes,
            gradients,
            slope_mode: table.slope_mode,
        })
    }

    /// Class of cell `i` in heading `k`.
    #[inline]
    pub fn class(&self, i: usize, k: usize) -> u16 {
        self.classes[i * self.headings + k]
    }

    /// Whether cell `i` has data.
    #[inline]
    pub(crate) fn has_data(&self, i: usize) -> bool {
        !self.gradients[i].0.is_nan()
    }

    /// Bearing [deg] of heading `k`.
    pub fn bearing_deg(&self, k: usize) -> f64 {
        Headings::new(self.headings).bearing_deg(k)
    }

    /// The slope [deg] cell `i` is classed by in heading `k` (NaN on nodata).
    pub fn slope_deg(&self, i: usize, k: usize) -> f64 {
        let (gx, gy) = self.gradients[i];
        self.slope_mode
            .slope_deg((gx as f64, gy as f64), self.bearing_deg(k))
    }
}
