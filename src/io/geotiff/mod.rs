//! GeoTIFF output and input through GDAL: tiled, DEFLATE-compressed, georeferenced rasters.
//!
//! The site's rasters and (later) the layered cost maps go through here so they share one set of
//! creation options and one way of naming bands.

mod cog;
mod gdal_error;
mod read;
mod write;

pub use cog::{cog_source_beside, copy_to_cog, mosaic};
pub use read::{
    Raster, RasterData, band_descriptions, check_exists, is_gdal_virtual, metadata_item,
    metadata_items, nodata_of, open_projected, open_raster, read_band, read_window,
};
pub use write::{Band, Compression, TiledWriter, WriteOptions, write_band_strips, write_bands};

/// A north-up grid: top-left corner, square cells, size and CRS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// x of the grid's west edge (CRS units, metres).
    pub min_x: f64,
    /// y of the grid's north edge (CRS units, metres).
    pub max_y: f64,
    /// Cell size (metres).
    pub cell_m: f64,
    /// Number of columns.
    pub cols: usize,
    /// Number of rows.
    pub rows: usize,
    /// EPSG code of the CRS.
    pub epsg: u32,
}

impl GridSpec {
    /// The GDAL geotransform of this grid.
    pub fn geo_transform(&self) -> [f64; 6] {
        [self.min_x, self.cell_m, 0.0, self.max_y, 0.0, -self.cell_m]
    }

    /// Centre of cell (col, row) in CRS coordinates.
    pub fn cell_centre(&self, col: usize, row: usize) -> (f64, f64) {
        (
            self.min_x + (col as f64 + 0.5) * self.cell_m,
            self.max_y - (row as f64 + 0.5) * self.cell_m,
        )
    }

    /// The grid's extent: (min x, min y, max x, max y).
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        (
            self.min_x,
            self.max_y - self.rows as f64 * self.cell_m,
            self.min_x + self.cols as f64 * self.cell_m,
            self.max_y,
        )
    }

    /// The cell containing (x, y), or `None` outside the grid.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let c = ((x - self.min_x) / self.cell_m).floor();
        let r = ((self.max_y - y) / self.cell_m).floor();
        if c < 0.0 || r < 0.0 || c >= self.cols as f64 || r >= self.rows as f64 {
            None
        } else {
            Some((c as usize, r as usize))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn georeferencing_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.tif");
        let grid = GridSpec {
            min_x: 470_000.0,
            max_y: 5_218_000.0,
            cell_m: 2.0,
            cols: 300,
            rows: 200,
            epsg: 32633,
        };
        let values: Vec<f32> = (0..grid.cols * grid.rows).map(|i| i as f32 * 0.5).collect();
        write_bands(
            &path,
            &grid,
            &[Band {
                description: "elevation_m",
                values: &values,
            }],
            &WriteOptions {
                nodata: Some(-9999.0),
                ..Default::default()
            },
        )
        .unwrap();
        let back = read_band::<f32>(&path, 1).unwrap();
        assert_eq!(back.grid, grid);
        assert_eq!(back.values, values);
        assert_eq!(back.nodata, Some(-9999.0));
        assert_eq!(
            band_descriptions(&path).unwrap(),
            vec!["elevation_m".to_string()]
        );
        assert_eq!(grid.cell_of(470_001.0, 5_217_999.0), Some((0, 0)));
        assert_eq!(grid.cell_of(469_999.0, 5_217_999.0), None);
    }
}
