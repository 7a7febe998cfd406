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

/// The grid type lives in [`crate::grid`] (no GDAL there); re-exported for the readers here.
pub use crate::grid::GridSpec;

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
