//! Cloud-Optimised GeoTIFFs copied from a tiled GeoTIFF, and the mosaic of tiles.

use super::gdal_error::{gdal_failure, gdal_failure_reset};
use super::write::creation_options;
use super::{Compression, open_raster};
use crate::error::{Error, Result};
use crate::io::PendingFile;
use gdal::raster::RasterCreationOptions;
use gdal::{Dataset, DriverManager};
use std::path::Path;

/// A temporary file beside `out` for the tiled GeoTIFF a COG is copied from (removed when
/// dropped, also on failure).
pub fn cog_source_beside(out: &Path) -> Result<tempfile::TempPath> {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    Ok(tempfile::Builder::new()
        .prefix(".locomap-cog-source-")
        .suffix(".tif")
        .tempfile_in(parent)
        .map_err(|e| Error::io(parent, e))?
        .into_temp_path())
}

/// Copies a finished tiled GeoTIFF to `out` as a Cloud-Optimised GeoTIFF (GDAL's COG driver:
/// 256 × 256 tiles, overviews by nearest neighbour, so a reserved value is never averaged into a
/// cost), atomically, with each band's statistics computed first (they travel in the band
/// metadata). `src` is opened for update to store the statistics.
pub fn copy_to_cog(
    src: &Path,
    out: &Path,
    compress: Compression,
    threads: Option<usize>,
) -> Result<()> {
    let g = |e| Error::gdal(src, e);
    let is_float;
    {
        let ds = Dataset::open_ex(
            src,
            gdal::DatasetOptions {
                open_flags: gdal::GdalOpenFlags::GDAL_OF_UPDATE
                    | gdal::GdalOpenFlags::GDAL_OF_RASTER,
                ..Default::default()
            },
        )
        .map_err(g)?;
        is_float = matches!(
            ds.rasterband(1).map_err(g)?.band_type(),
            gdal::raster::GdalDataType::Float32 | gdal::raster::GdalDataType::Float64
        );
        for b in ds.rasterbands() {
            b.map_err(g)?.get_statistics(true, false).map_err(g)?;
        }
        ds.close().map_err(g)?;
    }
    let ds = open_raster(src)?;
    let pending = PendingFile::new(out)?;
    let driver = DriverManager::get_driver_by_name("COG").map_err(|e| Error::gdal(out, e))?;
    let creation = creation_options(
        &[
            "BLOCKSIZE=256",
            "OVERVIEWS=AUTO",
            "RESAMPLING=NEAREST",
            "BIGTIFF=IF_SAFER",
        ],
        compress,
        is_float,
        true,
        threads,
    );
    let creation: RasterCreationOptions = creation.iter().map(String::as_str).collect();
    gdal_failure_reset();
    let cog = ds
        .create_copy(&driver, pending.path(), &creation)
        .map_err(|e| Error::gdal(out, e))?;
    cog.close().map_err(|e| Error::gdal(out, e))?;
    gdal_failure(out)?;
    pending.commit()
}

/// Joins rasters that tile one grid (same bands, CRS and cell size) into a tiled GeoTIFF at
/// `out`, atomically, through an in-memory GDAL VRT (`gdalbuildvrt`'s engine): the dataset
/// metadata items `metadata`, the first tile's band descriptions and nodata on the result,
/// blocks of 256 × 256 with `compress` and `threads`.
pub fn mosaic(
    tiles: &[std::path::PathBuf],
    out: &Path,
    metadata: &[(String, String)],
    compress: Compression,
    threads: Option<usize>,
) -> Result<()> {
    use gdal::Metadata;
    let datasets: Vec<Dataset> = tiles
        .iter()
        .map(|t| open_raster(t))
        .collect::<Result<_>>()?;
    let first = &datasets[0];
    let g = |e| Error::gdal(out, e);
    let mut vrt = gdal::programs::raster::build_vrt(None, &datasets, None).map_err(g)?;
    for (k, v) in metadata {
        vrt.set_metadata_item(k, v, "").map_err(g)?;
    }
    let is_float = matches!(
        first.rasterband(1).map_err(g)?.band_type(),
        gdal::raster::GdalDataType::Float32 | gdal::raster::GdalDataType::Float64
    );
    for i in 1..=first.raster_count() {
        let src = first.rasterband(i).map_err(g)?;
        let mut b = vrt.rasterband(i).map_err(g)?;
        b.set_description(&src.description().unwrap_or_default())
            .map_err(g)?;
        if let Some(nd) = src.no_data_value() {
            b.set_no_data_value(Some(nd)).map_err(g)?;
        }
    }
    let creation = creation_options(
        &[
            "TILED=YES",
            "BLOCKXSIZE=256",
            "BLOCKYSIZE=256",
            "BIGTIFF=IF_SAFER",
            "INTERLEAVE=BAND",
        ],
        compress,
        is_float,
        false,
        threads,
    );
    let creation: RasterCreationOptions = creation.iter().map(String::as_str).collect();
    let pending = PendingFile::new(out)?;
    let driver = DriverManager::get_driver_by_name("GTiff").map_err(g)?;
    gdal_failure_reset();
    let ds = vrt
        .create_copy(&driver, pending.path(), &creation)
        .map_err(g)?;
    ds.close().map_err(g)?;
    gdal_failure(out)?;
    pending.commit()
}
