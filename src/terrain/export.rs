//! `locomap terrain`: the slope, aspect and gradient bands of a DEM written block by block, and
//! a DEM in degrees or feet warped to its UTM zone first.

use super::raster::HaloBlock;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, TiledWriter, WriteOptions};
use std::path::{Path, PathBuf};

/// Writes slope_deg, aspect_deg, dz_dx, dz_dy of a DEM as a tiled GeoTIFF, block by block
/// (each block read with a one-cell halo so the result equals the whole-raster computation).
pub(crate) fn write_terrain(
    dem_path: &Path,
    out: &Path,
    progress: Option<&dyn crate::progress::Progress>,
    compress: crate::io::geotiff::Compression,
    threads: Option<usize>,
) -> Result<GridSpec> {
    use rayon::prelude::*;
    let dem = super::dem::open_dem_raster(dem_path)?;
    let blocks = super::blocks::SiteBlocks::new(&dem, None)?;
    let grid = blocks.grid();
    let names = ["slope_deg", "aspect_deg", "dz_dx", "dz_dy"];
    let nd_out = -9999.0f32;
    let mut w = TiledWriter::<f32>::create(
        out,
        &grid,
        &names,
        &WriteOptions {
            nodata: Some(nd_out as f64),
            metadata: &[
                ("SOURCE_DEM", dem_path.display().to_string()),
                ("METHOD", "Horn (1981) 3x3".into()),
            ],
            compress,
            threads,
            ..Default::default()
        },
    )?;
    blocks.for_each(progress, |site_block| {
        let (block, g) = (&site_block.block, &site_block.gradient);
        let HaloBlock {
            c0,
            r0,
            w: bw,
            h: bh,
            ..
        } = *block;
        // Rows in parallel (rayon), each cell's four values interleaved, then split by band.
        let mut cells = vec![nd_out; bw * bh * 4];
        cells
            .par_chunks_mut(bw * 4)
            .enumerate()
            .for_each(|(r, row)| {
                for c in 0..bw {
                    let i = block.halo_index(c, r);
                    let v = [g.slope_deg(i), g.aspect_deg(i), g.dz_dx[i], g.dz_dy[i]];
                    for (o, x) in row[c * 4..c * 4 + 4].iter_mut().zip(v) {
                        // Like gdaldem: a flat cell has no aspect, so its aspect is nodata too.
                        *o = if x.is_nan() { nd_out } else { x };
                    }
                }
            });
        let mut bands: Vec<Vec<f32>> = (0..4).map(|_| Vec::with_capacity(bw * bh)).collect();
        for cell in cells.chunks_exact(4) {
            for (b, &v) in bands.iter_mut().zip(cell) {
                b.push(v);
            }
        }
        for (k, b) in bands.into_iter().enumerate() {
            w.write_window(k, c0, r0, bw, bh, b)?;
        }
        Ok(())
    })?;
    w.finish()?;
    Ok(grid)
}

/// A DEM warped into its UTM zone (a temporary file, removed when dropped).
pub(crate) struct WarpedDem {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl WarpedDem {
    /// The warped DEM's path (a temporary file).
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Warps a DEM in geographic coordinates, or in a projected CRS measured in feet, to the UTM
/// zone of its centre with `gdalwarp` (bilinear), so the Horn slope is computed in metres.
/// Elevations keep their unit (a DEM in feet is refused when it is read).
pub(crate) fn warp_to_utm(dem: &Path) -> Result<WarpedDem> {
    use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};
    let ds = crate::io::geotiff::open_raster(dem)?;
    let gt = ds
        .geo_transform()
        .map_err(|_| Error::input(dem, "georeferencing", "the raster has no geotransform"))?;
    let (cols, rows) = ds.raster_size();
    let mut x = [gt[0] + gt[1] * cols as f64 / 2.0];
    let mut y = [gt[3] + gt[5] * rows as f64 / 2.0];
    let mut srs = ds
        .spatial_ref()
        .map_err(|_| Error::input(dem, "CRS", "the raster declares no CRS"))?;
    if !srs.is_geographic() {
        let g = |e| Error::gdal(dem, e);
        let mut wgs84 = SpatialRef::from_epsg(4326).map_err(g)?;
        srs.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
        wgs84.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
        CoordTransform::new(&srs, &wgs84)
            .and_then(|t| t.transform_coords(&mut x, &mut y, &mut []))
            .map_err(g)?;
    }
    let epsg = crate::geo_crs::utm_epsg(x[0], y[0]);
    let dir = tempfile::tempdir().map_err(|e| Error::io(dem, e))?;
    let path = dir.path().join("dem_utm.tif");
    let status = std::process::Command::new("gdalwarp")
        .args(["-q", "-r", "bilinear", "-t_srs", &format!("EPSG:{epsg}")])
        .arg(dem)
        .arg(&path)
        .status()
        .map_err(|e| Error::io(Path::new("gdalwarp"), e))?;
    if !status.success() {
        return Err(Error::input(
            dem,
            "reprojection",
            format!("gdalwarp to EPSG:{epsg} failed"),
        ));
    }
    Ok(WarpedDem { _dir: dir, path })
}
