//! Writing GeoTIFFs: one set of creation options (tiles, compression, threads), bands written whole, in strips or block by block (`TiledWriter`), atomically.

use super::GridSpec;
use super::gdal_error::{gdal_failure, gdal_failure_reset};
use crate::error::{Error, Result};
use crate::io::PendingFile;
use gdal::raster::{
    Buffer, ColorEntry, ColorTable, GdalType, PaletteInterpretation, RasterCreationOptions,
};
use gdal::spatial_ref::SpatialRef;
use gdal::{Dataset, DriverManager, Metadata};
use std::path::Path;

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
    /// The name [`Compression::parse`] reads.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Deflate => "deflate",
            Self::Zstd => "zstd",
            Self::None => "none",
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

impl std::str::FromStr for Compression {
    type Err = String;

    /// `deflate`, `zstd` or `none`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "deflate" => Ok(Self::Deflate),
            "zstd" => Ok(Self::Zstd),
            "none" => Ok(Self::None),
            _ => Err(format!("`{s}`: expected `deflate`, `zstd` or `none`")),
        }
    }
}

/// GDAL creation options: `base`, then the compression of `compress` (with the predictor of
/// the data type, in the GTiff or the COG driver's spelling), then `NUM_THREADS` when
/// `threads` > 1.
pub(super) fn creation_options(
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
    pub(crate) fn write_window(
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
