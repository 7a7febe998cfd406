//! One block source for every stage that reads the site block by block (the layered map, the
//! coverage, the class visitor, `locomap terrain`): each block with its halo window's Horn
//! gradient and its land-cover codes, read once. In `locomap run` the map and the coverage
//! are fed from the same pass.

use super::Gradient;
use super::raster::{HaloBlock, block_gradient, halo_blocks_in};
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, Raster, nodata_of, read_window};
use std::path::Path;

/// A block of the site as the block stages read it.
pub struct SiteBlock {
    /// Where it lies, and its halo window.
    pub block: HaloBlock,
    /// The Horn gradient over the halo window (index with [`HaloBlock::halo_index`]).
    pub gradient: Gradient,
    /// The block's land-cover codes, row-major in the block (empty without a land cover).
    pub codes: Vec<u8>,
}

/// A stage fed with every block of the site as another stage reads it (a run's coverage,
/// beside the map).
pub(crate) type BlockVisit<'a> = &'a mut dyn FnMut(&SiteBlock) -> Result<()>;

/// A site's DEM and (optionally) its land cover on the same grid, read block by block.
pub struct SiteBlocks<'a> {
    dem: &'a Raster,
    dem_nodata: Option<f64>,
    land_cover: Option<&'a Raster>,
    land_cover_nodata: Option<u8>,
}

impl<'a> SiteBlocks<'a> {
    /// The blocks of `dem` (and `land_cover`, which must lie on the DEM's grid).
    pub fn new(dem: &'a Raster, land_cover: Option<&'a Raster>) -> Result<Self> {
        let dem_nodata = nodata_of(&dem.ds, &dem.path, 1)?;
        let land_cover_nodata = match land_cover {
            Some(lc) => {
                if lc.grid != dem.grid {
                    return Err(grid_mismatch(&lc.path, &dem.path, &lc.grid, &dem.grid));
                }
                nodata_of(&lc.ds, &lc.path, 1)?.map(|v| v as u8)
            }
            None => None,
        };
        Ok(SiteBlocks {
            dem,
            dem_nodata,
            land_cover,
            land_cover_nodata,
        })
    }

    /// The DEM's grid (the land cover's too).
    pub fn grid(&self) -> GridSpec {
        self.dem.grid
    }

    /// The land cover's nodata code.
    pub(crate) fn land_cover_nodata(&self) -> Option<u8> {
        self.land_cover_nodata
    }

    /// The land cover's path (the DEM's without one), for messages about its cells.
    pub fn land_cover_path(&self) -> &Path {
        self.land_cover.map_or(&self.dem.path, |lc| &lc.path)
    }

    /// Calls `visit` with every block whose rows lie in `rows` (which starts on a block row),
    /// row of blocks by row of blocks; `progress` (if any) counts the blocks.
    pub fn for_each_in(
        &self,
        rows: std::ops::Range<usize>,
        progress: Option<&dyn crate::progress::Progress>,
        mut visit: impl FnMut(&SiteBlock) -> Result<()>,
    ) -> Result<()> {
        let grid = self.dem.grid;
        for block in halo_blocks_in(&grid, rows, progress) {
            let gradient = block_gradient(
                &self.dem.ds,
                &self.dem.path,
                self.dem_nodata,
                &block,
                grid.cell_m,
            )?;
            let codes = match self.land_cover {
                Some(lc) => {
                    read_window::<u8>(&lc.ds, &lc.path, 1, block.c0, block.r0, block.w, block.h)?
                }
                None => Vec::new(),
            };
            visit(&SiteBlock {
                block,
                gradient,
                codes,
            })?;
        }
        Ok(())
    }

    /// [`SiteBlocks::for_each_in`] over every row.
    pub fn for_each(
        &self,
        progress: Option<&dyn crate::progress::Progress>,
        visit: impl FnMut(&SiteBlock) -> Result<()>,
    ) -> Result<()> {
        self.for_each_in(0..self.dem.grid.rows, progress, visit)
    }
}

/// The land cover is not on the DEM's grid: both grids, and how to resample.
fn grid_mismatch(
    land_cover_path: &Path,
    dem_path: &Path,
    lc_grid: &GridSpec,
    grid: &GridSpec,
) -> Error {
    Error::Invalid(format!(
        "{} and {} are on different grids ({}×{} cells of {} m at ({}, {}) EPSG:{} vs {}×{} of {} m \
         at ({}, {}) EPSG:{}); resample the land cover onto the DEM grid first, e.g. gdalwarp \
         -r near -te … -tr {} {}",
        land_cover_path.display(),
        dem_path.display(),
        lc_grid.cols,
        lc_grid.rows,
        lc_grid.cell_m,
        lc_grid.min_x,
        lc_grid.max_y,
        lc_grid.epsg,
        grid.cols,
        grid.rows,
        grid.cell_m,
        grid.min_x,
        grid.max_y,
        grid.epsg,
        grid.cell_m,
        grid.cell_m
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::geotiff::{Band, WriteOptions, write_bands};

    /// On a tilted plane z = 0.5·x + 0.25·y (x east, y north) across two blocks, every cell off
    /// the grid's edge has the plane's gradient, at the block seam too (the halo); the land
    /// cover's own nodata (255 here, not 0) is read, and each block's codes are its cells'.
    #[test]
    fn blocks_carry_the_plane_gradient_and_the_land_covers_nodata() {
        let dir = tempfile::tempdir().unwrap();
        let grid = GridSpec {
            min_x: 470_000.0,
            max_y: 5_216_000.0,
            cell_m: 2.0,
            cols: 300,
            rows: 6,
            epsg: 32633,
        };
        let z: Vec<f32> = (0..grid.cols * grid.rows)
            .map(|i| {
                let (x, y) = grid.cell_centre(i % grid.cols, i / grid.cols);
                (0.5 * (x - grid.min_x) + 0.25 * (y - 5_215_000.0)) as f32
            })
            .collect();
        let mut codes = vec![3u8; grid.cols * grid.rows];
        codes[2 * grid.cols + 270] = 255;
        let (dem_path, lc_path) = (dir.path().join("dem.tif"), dir.path().join("lc.tif"));
        let write = |nodata: f64| WriteOptions {
            nodata: Some(nodata),
            ..Default::default()
        };
        let dem_band = [Band {
            description: "z",
            values: &z,
        }];
        write_bands(&dem_path, &grid, &dem_band, &write(-9999.0)).unwrap();
        let lc_band = [Band {
            description: "lc",
            values: &codes,
        }];
        write_bands(&lc_path, &grid, &lc_band, &write(255.0)).unwrap();
        let (dem, lc) = (
            Raster::open(&dem_path).unwrap(),
            Raster::open(&lc_path).unwrap(),
        );
        let blocks = SiteBlocks::new(&dem, Some(&lc)).unwrap();
        assert_eq!(blocks.land_cover_nodata(), Some(255));
        assert_eq!(blocks.land_cover_path(), lc_path.as_path());
        let mut seen = Vec::new();
        blocks
            .for_each(None, |b| {
                for r in 0..b.block.h {
                    for c in 0..b.block.w {
                        let (gc, gr) = (b.block.c0 + c, b.block.r0 + r);
                        assert_eq!(b.codes[r * b.block.w + c], codes[gr * grid.cols + gc]);
                        if gc == 0 || gr == 0 || gc + 1 == grid.cols || gr + 1 == grid.rows {
                            continue;
                        }
                        let i = b.block.halo_index(c, r);
                        let g = (b.gradient.dz_dx[i], b.gradient.dz_dy[i]);
                        assert!(
                            (g.0 - 0.5).abs() < 1e-4 && (g.1 - 0.25).abs() < 1e-4,
                            "cell ({gc}, {gr}): {g:?}"
                        );
                    }
                }
                seen.push((b.block.c0, b.block.w));
                Ok(())
            })
            .unwrap();
        assert_eq!(seen, [(0, 256), (256, 44)]);
    }
}
