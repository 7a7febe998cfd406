//! GeoTIFF output and input through GDAL: tiled, DEFLATE-compressed, georeferenced rasters.
//!
//! The site's rasters and (later) the layered cost maps go through here so they share one set of
//! creation options and one way of naming bands.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use gdal::raster::{
    Buffer, ColorEntry, ColorTable, GdalType, PaletteInterpretation, RasterCreationOptions,
};
use gdal::spatial_ref::SpatialRef;
use gdal::{Dataset, DriverManager, Metadata};
use std::path::Path;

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

/// One band to write: its description and row-major values.
pub struct Band<'a, T> {
    /// Band description (e.g. a heading name).
    pub description: &'a str,
    /// Row-major values of the whole grid.
    pub values: &'a [T],
}

/// Extra per-file settings for [`write_bands`].
#[derive(Default)]
pub struct WriteOptions<'a> {
    /// Nodata value declared on every band.
    pub nodata: Option<f64>,
    /// Block compression (DEFLATE unless asked otherwise; ZSTD is faster, but older readers
    /// lack it).
    pub compress: Compression,
    /// GDAL's worker threads for compressing blocks (`NUM_THREADS`; 1 when `None`). The file
    /// is the same whatever the number: each block is compressed on its own.
    pub threads: Option<usize>,
    /// Palette for a single-band UInt8 raster: (code, r, g, b).
    pub palette: Option<&'a [(u8, u8, u8, u8)]>,
    /// Dataset-level metadata items (key, value), e.g. which tool made the file.
    pub metadata: &'a [(&'a str, String)],
}

/// How the blocks of a written GeoTIFF are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// DEFLATE (level 6) with the predictor of the type: what every reader knows.
    #[default]
    Deflate,
    /// ZSTD (level 9) with the predictor: faster, GDAL ≥ 2.3 and QGIS builds with it.
    Zstd,
    /// Uncompressed.
    None,
}

impl Compression {
    /// `deflate`, `zstd` or `none`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "deflate" => Some(Self::Deflate),
            "zstd" => Some(Self::Zstd),
            "none" => Some(Self::None),
            _ => None,
        }
    }

    /// The creation options of GDAL's GTiff or COG driver for it (`predictor`: GTiff's 2 or 3).
    fn options(self, predictor: &str, cog: bool) -> Vec<String> {
        let predictor = match (cog, predictor) {
            (false, p) => p.to_string(),
            (true, "3") => "FLOATING_POINT".into(),
            (true, _) => "STANDARD".into(),
        };
        match self {
            Self::Deflate => vec![
                "COMPRESS=DEFLATE".into(),
                format!("{}=6", if cog { "LEVEL" } else { "ZLEVEL" }),
                format!("PREDICTOR={predictor}"),
            ],
            Self::Zstd => vec![
                "COMPRESS=ZSTD".into(),
                format!("{}=9", if cog { "LEVEL" } else { "ZSTD_LEVEL" }),
                format!("PREDICTOR={predictor}"),
            ],
            Self::None => vec!["COMPRESS=NONE".into()],
        }
    }
}

/// GDAL creation options: `base`, then the compression of `compress` (with the predictor of
/// the data type, in the GTiff or the COG driver's spelling), then `NUM_THREADS` when
/// `threads` > 1.
fn creation_options(
    base: &[&str],
    compress: Compression,
    is_float: bool,
    cog: bool,
    threads: Option<usize>,
) -> Vec<String> {
    let mut o: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    o.extend(compress.options(if is_float { "3" } else { "2" }, cog));
    if let Some(n) = threads.filter(|&n| n > 1) {
        o.push(format!("NUM_THREADS={n}"));
    }
    o
}

/// Writes `bands` as one tiled, DEFLATE-compressed GeoTIFF, atomically.
pub fn write_bands<T: GdalType + Copy>(
    path: &Path,
    grid: &GridSpec,
    bands: &[Band<'_, T>],
    options: &WriteOptions<'_>,
) -> Result<()> {
    let n = grid.cols * grid.rows;
    for b in bands {
        if b.values.len() != n {
            return Err(Error::Invalid(format!(
                "{}: band '{}' has {} values, the grid {}",
                path.display(),
                b.description,
                b.values.len(),
                n
            )));
        }
    }
    let descriptions: Vec<&str> = bands.iter().map(|b| b.description).collect();
    let mut w = TiledWriter::<T>::create(path, grid, &descriptions, options)?;
    for (i, b) in bands.iter().enumerate() {
        w.write_window(i, 0, 0, grid.cols, grid.rows, b.values.to_vec())?;
    }
    w.finish()
}

/// Writes one band as a tiled, DEFLATE-compressed GeoTIFF, atomically, in strips of 256 rows
/// (so no second copy of a large band is made).
pub fn write_band_strips<T: GdalType + Copy>(
    path: &Path,
    grid: &GridSpec,
    description: &str,
    values: &[T],
    options: &WriteOptions<'_>,
) -> Result<()> {
    let mut w = TiledWriter::<T>::create(path, grid, &[description], options)?;
    for row in (0..grid.rows).step_by(256) {
        let h = 256.min(grid.rows - row);
        let strip = values[row * grid.cols..(row + h) * grid.cols].to_vec();
        w.write_window(0, 0, row, grid.cols, h, strip)?;
    }
    w.finish()
}

/// A tiled GeoTIFF written window by window (so a large raster never sits in memory whole),
/// committed atomically by [`TiledWriter::finish`].
///
/// Windows are written block row by block row, bands in order; once the last band's window
/// reaches the grid's last column, the block row is handed to GDAL (its dirty blocks flushed to
/// the compressor). So the file's block order does not depend on the size of GDAL's block cache
/// (as long as it holds one block row) and at most a block row of output waits in memory.
pub struct TiledWriter<T: GdalType + Copy> {
    pending: PendingFile,
    target: std::path::PathBuf,
    ds: Option<Dataset>,
    /// The grid's columns and the file's bands (when a block row is complete).
    cols: usize,
    bands: usize,
    _values: std::marker::PhantomData<T>,
}

impl<T: GdalType + Copy> TiledWriter<T> {
    /// Creates the file (bands named by `descriptions`) in a temporary sibling of `path`.
    pub fn create(
        path: &Path,
        grid: &GridSpec,
        descriptions: &[&str],
        options: &WriteOptions<'_>,
    ) -> Result<Self> {
        let pending = PendingFile::new(path)?;
        let g = |e| Error::gdal(path, e);
        let driver = DriverManager::get_driver_by_name("GTiff").map_err(g)?;
        let is_float = matches!(
            T::datatype(),
            gdal::raster::GdalDataType::Float32 | gdal::raster::GdalDataType::Float64
        );
        let interleave = if descriptions.len() > 1 {
            "INTERLEAVE=BAND"
        } else {
            "INTERLEAVE=PIXEL"
        };
        let creation = creation_options(
            &["TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", interleave],
            options.compress,
            is_float,
            false,
            options.threads,
        );
        let creation: RasterCreationOptions = creation.iter().map(String::as_str).collect();
        let mut ds = driver
            .create_with_band_type_with_options::<T, _>(
                pending.path(),
                grid.cols,
                grid.rows,
                descriptions.len(),
                &creation,
            )
            .map_err(g)?;
        ds.set_geo_transform(&grid.geo_transform()).map_err(g)?;
        let srs = SpatialRef::from_epsg(grid.epsg).map_err(g)?;
        ds.set_spatial_ref(&srs).map_err(g)?;
        for (k, v) in options.metadata {
            ds.set_metadata_item(k, v, "").map_err(g)?;
        }
        for (i, d) in descriptions.iter().enumerate() {
            let mut band = ds.rasterband(i + 1).map_err(g)?;
            band.set_description(d).map_err(g)?;
            if let Some(nd) = options.nodata {
                band.set_no_data_value(Some(nd)).map_err(g)?;
            }
            if let Some(pal) = options.palette {
                let mut table = ColorTable::new(PaletteInterpretation::Rgba);
                for &(code, r, gg, bb) in pal {
                    table.set_color_entry(
                        code as u16,
                        &ColorEntry::rgba(r as i16, gg as i16, bb as i16, 255),
                    );
                }
                band.set_color_table(&table);
            }
        }
        Ok(Self {
            pending,
            target: path.to_path_buf(),
            ds: Some(ds),
            cols: grid.cols,
            bands: descriptions.len(),
            _values: std::marker::PhantomData,
        })
    }

    /// Writes a `w × h` window of band `band` (0-based) at (`col`, `row`), row-major values.
    pub fn write_window(
        &mut self,
        band: usize,
        col: usize,
        row: usize,
        w: usize,
        h: usize,
        values: Vec<T>,
    ) -> Result<()> {
        let path = self.target.clone();
        let g = |e| Error::gdal(&path, e);
        let ds = self
            .ds
            .as_mut()
            .ok_or_else(|| Error::Invalid("GeoTIFF writer already finished".into()))?;
        let mut b = ds.rasterband(band + 1).map_err(g)?;
        let mut buf = Buffer::new((w, h), values);
        gdal_failure_reset();
        b.write((col as isize, row as isize), (w, h), &mut buf)
            .map_err(g)?;
        if band + 1 == self.bands && col + w == self.cols {
            ds.flush_cache().map_err(g)?;
        }
        // A block evicted from GDAL's cache is written now: a full disk shows here or at close.
        gdal_failure(&path)
    }

    /// Flushes, closes and moves the file into place; a failure to write it (a full disk, a
    /// read-only folder) is an error and nothing is moved.
    pub fn finish(mut self) -> Result<()> {
        if let Some(ds) = self.ds.take() {
            gdal_failure_reset();
            ds.close().map_err(|e| Error::gdal(&self.target, e))?;
            gdal_failure(&self.target)?;
        }
        let Self { pending, .. } = self;
        pending.commit()
    }
}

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
/// `out`, atomically, through an in-memory GDAL VRT (`gdalbuildvrt`'s engine): the first tile's
/// dataset metadata (but `drop_keys`), band descriptions and nodata on the result, blocks of
/// 256 × 256 with `compress` and `threads`.
pub fn mosaic(
    tiles: &[std::path::PathBuf],
    out: &Path,
    drop_keys: &[&str],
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
    for item in first.metadata_domain("").unwrap_or_default() {
        if let Some((k, v)) = item.split_once('=')
            && !drop_keys.contains(&k)
        {
            vrt.set_metadata_item(k, v, "").map_err(g)?;
        }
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

/// Clears GDAL's last error on this thread (see [`gdal_failure`]).
fn gdal_failure_reset() {
    // SAFETY: CPLErrorReset only clears this thread's error state.
    unsafe { gdal_sys::CPLErrorReset() }
}

/// GDAL's last error on this thread as an error when it was a failure. Before GDAL 3.7,
/// writing blocks and closing a dataset report a failed write (ENOSPC, EROFS) only there, not in
/// their return values, so a truncated file would otherwise pass as written.
fn gdal_failure(path: &Path) -> Result<()> {
    // SAFETY: these read this thread's error state; the message pointer is valid until the next
    // GDAL call on this thread and is copied at once.
    let (class, number, msg) = unsafe {
        let class = gdal_sys::CPLGetLastErrorType();
        let msg = std::ffi::CStr::from_ptr(gdal_sys::CPLGetLastErrorMsg())
            .to_string_lossy()
            .into_owned();
        (class, gdal_sys::CPLGetLastErrorNo(), msg)
    };
    if class >= gdal_sys::CPLErr::CE_Failure {
        gdal_failure_reset();
        return Err(Error::gdal(
            path,
            gdal::errors::GdalError::CplError { class, number, msg },
        ));
    }
    Ok(())
}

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
    std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    Dataset::open(path).map_err(|e| match e {
        gdal::errors::GdalError::NullPointer { .. } => Error::input(
            path,
            "file",
            "GDAL cannot read it as a raster (not a GeoTIFF or another format GDAL knows, or truncated)",
        ),
        e => Error::gdal(path, e),
    })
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
    use gdal::Metadata;
    Ok(open_raster(path)?
        .metadata_domain("")
        .unwrap_or_default()
        .into_iter()
        .map(|kv| match kv.split_once('=') {
            Some((k, v)) => (k.to_string(), v.to_string()),
            None => (kv, String::new()),
        })
        .collect())
}

/// Band descriptions of `path`, in order.
pub fn band_descriptions(path: &Path) -> Result<Vec<String>> {
    let ds = open_raster(path)?;
    ds.rasterbands()
        .map(|b| {
            b.map(|b| b.description().unwrap_or_default())
                .map_err(|e| Error::gdal(path, e))
        })
        .collect()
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
