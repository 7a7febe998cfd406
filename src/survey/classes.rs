//! Every cell-heading's class of a cost table on a site: the land cover and the slope class the
//! layered map gives that cell in that heading (the same Horn gradient, slope mode and tangent
//! thresholds as `costmap`), computed block by block.

use crate::config::SiteConfig;
use crate::costmap::CostLookup;
use crate::error::{Error, Result};
use crate::heading::Headings;
use crate::io::geotiff::{GridSpec, Raster, nodata_of, open_projected, read_window};
use crate::table::CostTable;
use crate::terrain::raster::{HaloBlock, block_gradient, halo_blocks};

/// No class: a nodata cell, or a blocked land cover the table has no column for.
pub const NO_CLASS: u16 = u16::MAX;

/// A site's DEM and land cover already open (a run's: [`crate::terrain::raster::SiteRasters`]).
pub type SiteHandles<'a> = (&'a Raster, &'a Raster);

/// Calls `visit(block, classes, gradients)` for every block of the site (its rasters `open`,
/// or opened here): `classes[o · h + k]`
/// is the index into `table.cells` of block cell `o` (row-major in the block) in heading `k`,
/// or [`NO_CLASS`]; `gradients[o]` the cell's Horn gradient (dz/dx, dz/dy; NaN on nodata).
pub fn visit_classes(
    site: &SiteConfig,
    open: Option<SiteHandles>,
    table: &CostTable,
    headings: usize,
    mut visit: impl FnMut(&HaloBlock, &[u16], &[(f32, f32)]) -> Result<()>,
) -> Result<GridSpec> {
    let opened;
    let (dem_raster, lc_raster) = match open {
        Some(handles) => handles,
        None => {
            opened =
                crate::terrain::dem::open_site_rasters(&site.dem_path(), &site.land_cover_path())?;
            (&opened.0, &opened.1)
        }
    };
    let (dem_path, lc_path) = (&dem_raster.path, &lc_raster.path);
    let (dem, grid) = (&dem_raster.ds, dem_raster.grid);
    let (lc, lc_grid) = (&lc_raster.ds, lc_raster.grid);
    if lc_grid != grid {
        return Err(Error::Invalid(format!(
            "{} and {} are on different grids; resample the land cover onto the DEM grid first",
            lc_path.display(),
            dem_path.display()
        )));
    }
    let dem_nd = nodata_of(dem, dem_path, 1)?;
    let lc_nd = nodata_of(lc, lc_path, 1)?.map(|v| v as u8);
    let lookup = CostLookup::new(table, crate::config::UnknownCost::Impassable);
    let n_classes = table.slope_classes.len();
    let mut column = [None::<usize>; 256];
    for (j, l) in table.land_covers.iter().enumerate() {
        column[l.code as usize] = Some(j);
    }
    let blocked = site.blocked_codes();
    let h = Headings::new(headings);
    let dirs: Vec<(f64, f64)> = (0..headings).map(|k| h.unit_vector(k)).collect();
    let (mut classes, mut gradients) = (Vec::new(), Vec::new());
    for block in halo_blocks(&grid, None) {
        let HaloBlock {
            c0,
            r0,
            w: bw,
            h: bh,
            ..
        } = block;
        let g = block_gradient(dem, dem_path, dem_nd, &block, grid.cell_m)?;
        let codes = read_window::<u8>(lc, lc_path, 1, c0, r0, bw, bh)?;
        classes.clear();
        classes.resize(bw * bh * headings, NO_CLASS);
        gradients.clear();
        gradients.resize(bw * bh, (f32::NAN, f32::NAN));
        for r in 0..bh {
            for c in 0..bw {
                let o = r * bw + c;
                let i = block.halo_index(c, r);
                let code = codes[o];
                let (gx, gy) = (g.dz_dx[i] as f64, g.dz_dy[i] as f64);
                if gx.is_nan() || lc_nd == Some(code) {
                    continue;
                }
                let col = column[code as usize];
                if col.is_none() && !blocked.contains(&code) {
                    return Err(Error::input(
                        lc_path,
                        format!("cell (col {}, row {})", c0 + c, r0 + r),
                        format!(
                            "land-cover code {code} is not in the legend of the site config \
                             (nor in the cost table)"
                        ),
                    ));
                }
                gradients[o] = (gx as f32, gy as f32);
                for (k, &dir) in dirs.iter().enumerate() {
                    let tan = table.slope_mode.tangent((gx, gy), dir);
                    if let Some(j) = col {
                        classes[o * headings + k] =
                            (j * n_classes + lookup.class_index(tan)) as u16;
                    }
                }
            }
        }
        visit(&block, &classes, &gradients)?;
    }
    Ok(grid)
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
    pub fn has_data(&self, i: usize) -> bool {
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
