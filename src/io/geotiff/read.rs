//! Reading rasters: opening (a missing file named), the georeferencing checks of a projected, metric, north-up grid, bands, windows, nodata and metadata.

use super::GridSpec;
use crate::error::{Error, Result};
use gdal::raster::GdalType;
use gdal::{Dataset, Metadata};
use std::path::Path;

/// Reads a `w × h` window of band `index` (1-based) at (`col`, `row`).
pub fn read_window<T: GdalType + Copy>(
    ds: &Dataset,
    path: &Path,
    index: usize,
    col: usize,
    row: usize,
    w: usize,
    h: usize,
) -> Result<Vec<T>> {
    let g = |e| Error::gdal(path, e);
    let band = ds.rasterband(index).map_err(g)?;
    let buf = band
        .read_as::<T>((col as isize, row as isize), (w, h), (w, h), None)
        .map_err(g)?;
    Ok(buf.into_shape_and_vec().1)
}

/// Nodata value of band `index` (1-based).
pub fn nodata_of(ds: &Dataset, path: &Path, index: usize) -> Result<Option<f64>> {
    Ok(ds
        .rasterband(index)
        .map_err(|e| Error::gdal(path, e))?
        .no_data_value())
}

/// A raster band read whole into memory, with its grid and nodata value.
pub struct RasterData<T> {
    /// The band's grid.
    pub grid: GridSpec,
    /// Row-major values.
    pub values: Vec<T>,
    /// The band's nodata value, if it declares one.
    pub nodata: Option<f64>,
}

/// Opens a raster with GDAL; a missing file is an I/O error naming it (GDAL's own message for
/// that is empty), a file GDAL cannot read says so.
pub fn open_raster(path: &Path) -> Result<Dataset> {
    check_exists(path)?;
    Dataset::open(path).map_err(|e| match e {
        gdal::errors::GdalError::NullPointer { .. } => Error::input(
            path,
            "file",
            "GDAL cannot read it as a raster (not a GeoTIFF or another format GDAL knows, or truncated)",
        ),
        e => Error::gdal(path, e),
    })
}

/// Whether `path` names a file on one of GDAL's virtual file systems (`/vsizip/`, `/vsis3/`,
/// `/vsicurl/`, `/vsimem/`, …), which only GDAL can see.
pub fn is_gdal_virtual(path: &Path) -> bool {
    path.to_str().is_some_and(|s| s.starts_with("/vsi"))
}

/// Fails with an error naming `path` when there is no such file: the operating system's stat
/// for ordinary paths, GDAL's (`VSIStatExL`) for its virtual file systems, where a missing
/// object, an unreachable server or refused credentials all look alike to the caller.
pub fn check_exists(path: &Path) -> Result<()> {
    if !is_gdal_virtual(path) {
        return std::fs::metadata(path)
            .map(|_| ())
            .map_err(|e| Error::io(path, e));
    }
    let c_path = std::ffi::CString::new(path.to_string_lossy().as_bytes())
        .map_err(|_| Error::input(path, "path", "contains a NUL byte"))?;
    // The bindings declare VSIStatBufL (C's struct stat64) opaque and zero-sized, so GDAL
    // writes into a buffer of our own: 512 bytes, 8-aligned, over three times the 144 bytes
    // of struct stat64 on x86_64 and aarch64 Linux.
    let mut stat = [0u64; 64];
    // SAFETY: the buffer is larger and as aligned as struct stat64; GDAL reads only the
    // NUL-terminated path and writes only the struct.
    // 1 = VSI_STAT_EXISTS_FLAG (a #define the bindings do not carry): existence only.
    let found = unsafe {
        gdal_sys::VSIStatExL(
            c_path.as_ptr(),
            stat.as_mut_ptr().cast::<gdal_sys::VSIStatBufL>(),
            1,
        ) == 0
    };
    if found {
        Ok(())
    } else {
        Err(Error::input(
            path,
            "file",
            "GDAL finds no such file on its virtual file system (a wrong path inside the \
             archive or bucket, a server that does not answer, or refused credentials: for \
             /vsis3/ the AWS_* variables, for /vsicurl/ the URL; `gdalinfo PATH` tells which)",
        ))
    }
}

/// Opens `path` and checks it is a north-up raster in a projected CRS with square cells.
pub fn open_projected(path: &Path) -> Result<(Dataset, GridSpec)> {
    let ds = open_raster(path)?;
    let gt = ds
        .geo_transform()
        .map_err(|_| Error::input(path, "georeferencing", "the raster has no geotransform"))?;
    if gt[2] != 0.0 || gt[4] != 0.0 {
        return Err(Error::input(
            path,
            "georeferencing",
            "rotated rasters are not supported; warp it north-up first (gdalwarp)",
        ));
    }
    let srs = ds
        .spatial_ref()
        .map_err(|_| Error::input(path, "CRS", "the raster declares no CRS"))?;
    if !srs.is_projected() {
        return Err(Error::input(
            path,
            "CRS",
            "the raster is in geographic coordinates (degrees), not in a projected CRS (metres); warp it first (`locomap terrain --reproject`, or gdalwarp -t_srs EPSG:<UTM zone>)",
        ));
    }
    let unit = srs.linear_units();
    if (unit - 1.0).abs() > 1e-9 {
        return Err(Error::input(
            path,
            "CRS",
            format!(
                "the CRS ({}) measures x and y in {} ({unit} m), not in metres: cells of {} {} \
                 would be read as {} m; reproject it to a metric CRS (`locomap site init \
                 --reproject` or `locomap terrain --reproject` warp a DEM to its UTM zone; or \
                 gdalwarp -t_srs EPSG:<UTM zone> {} out.tif)",
                srs.name().unwrap_or_default(),
                srs.linear_units_name()
                    .unwrap_or_else(|| "another unit".into()),
                gt[1],
                srs.linear_units_name().unwrap_or_default(),
                gt[1],
                path.display()
            ),
        ));
    }
    if (gt[1] + gt[5]).abs() > 1e-9 * gt[1].abs() {
        return Err(Error::input(
            path,
            "georeferencing",
            format!("cells must be square, got {} × {}", gt[1], -gt[5]),
        ));
    }
    let epsg = crate::geo_crs::epsg_of(&srs).ok_or_else(|| {
        Error::input(
            path,
            "CRS",
            format!(
                "the CRS ({}) matches no EPSG code (PROJ's best match against the EPSG database \
                 is below {} % confidence: `gdalsrsinfo -e {}` lists them); assign the right one \
                 (gdal_edit.py -a_srs EPSG:<code>)",
                srs.name().unwrap_or_default(),
                crate::geo_crs::MIN_MATCH_CONFIDENCE,
                path.display()
            ),
        )
    })?;
    let (cols, rows) = ds.raster_size();
    Ok((
        ds,
        GridSpec {
            min_x: gt[0],
            max_y: gt[3],
            cell_m: gt[1],
            cols,
            rows,
            epsg,
        },
    ))
}

/// Reads band `index` (1-based) of `path` whole.
pub fn read_band<T: GdalType + Copy>(path: &Path, index: usize) -> Result<RasterData<T>> {
    let (ds, grid) = open_projected(path)?;
    let g = |e| Error::gdal(path, e);
    let band = ds.rasterband(index).map_err(g)?;
    let buf = band.read_band_as::<T>().map_err(g)?;
    let (_, values) = buf.into_shape_and_vec();
    Ok(RasterData {
        grid,
        values,
        nodata: band.no_data_value(),
    })
}

/// A dataset-level metadata item of `path` (default domain), if set.
pub fn metadata_item(path: &Path, key: &str) -> Result<Option<String>> {
    use gdal::Metadata;
    Ok(open_raster(path)?.metadata_item(key, ""))
}

/// Every dataset-level metadata item of `path` (default domain), as (key, value) in the file's
/// order.
pub fn metadata_items(path: &Path) -> Result<Vec<(String, String)>> {
    Ok(metadata_of(&open_raster(path)?))
}

/// The dataset-level metadata items of an open dataset (default domain).
fn metadata_of(ds: &Dataset) -> Vec<(String, String)> {
    use gdal::Metadata;
    ds.metadata_domain("")
        .unwrap_or_default()
        .into_iter()
        .map(|kv| match kv.split_once('=') {
            Some((k, v)) => (k.to_string(), v.to_string()),
            None => (kv, String::new()),
        })
        .collect()
}

/// Band descriptions of `path`, in order.
pub fn band_descriptions(path: &Path) -> Result<Vec<String>> {
    band_names_of(&open_raster(path)?, path)
}

/// The band descriptions of an open dataset (`path` names it in errors).
fn band_names_of(ds: &Dataset, path: &Path) -> Result<Vec<String>> {
    ds.rasterbands()
        .map(|b| {
            b.map(|b| b.description().unwrap_or_default())
                .map_err(|e| Error::gdal(path, e))
        })
        .collect()
}

/// A raster opened once, for a reader that needs several of its facts: the dataset, its grid
/// (the checks of [`open_projected`] passed), band names and dataset metadata.
pub struct Raster {
    /// The file.
    pub path: std::path::PathBuf,
    /// The open dataset.
    pub ds: Dataset,
    /// Its grid.
    pub grid: GridSpec,
}

impl Raster {
    /// Opens a north-up raster in a metric projected CRS ([`open_projected`]).
    pub fn open(path: &Path) -> Result<Self> {
        let (ds, grid) = open_projected(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            ds,
            grid,
        })
    }

    /// The band descriptions, band 1 first.
    pub(crate) fn band_names(&self) -> Result<Vec<String>> {
        band_names_of(&self.ds, &self.path)
    }

    /// Every dataset-level metadata item (default domain).
    pub fn metadata_items(&self) -> Vec<(String, String)> {
        metadata_of(&self.ds)
    }
}
