//! What a DEM cell may hold: a finite elevation in [−11 000, 9 000] m (the deepest ocean trench
//! to above the highest summit), the band's nodata value, or NaN (nodata by the convention of
//! floating-point rasters; the Horn kernel treats it so). Anything else (inf, −32768 fill without
//! a nodata tag) would spread into its neighbours' gradients, so it is refused with the file, the
//! cell and the value.

use crate::error::{Error, Result};
use std::path::Path;

/// Metres per unit of the elevation units other than metres that DEMs are published in
/// (GDAL's band unit type, as USGS, county and State Plane products write it).
const FOOT_UNITS: [(&str, f64); 7] = [
    ("ft", 0.3048),
    ("foot", 0.3048),
    ("feet", 0.3048),
    ("international foot", 0.3048),
    ("us-ft", 1200.0 / 3937.0),
    ("ftus", 1200.0 / 3937.0),
    ("us survey foot", 1200.0 / 3937.0),
];

/// Checks that band 1 of the DEM `ds` (at `path`) holds metres: its unit type (`gdalinfo`'s
/// "Unit Type", `gdal_edit.py -units`) is empty or a metre; feet and any other unit are refused
/// with the command that converts the DEM, so elevations are never read in the wrong unit.
pub fn check_elevation_unit(ds: &gdal::Dataset, path: &Path) -> Result<()> {
    let band = ds.rasterband(1).map_err(|e| Error::gdal(path, e))?;
    let unit = band.unit();
    let u = unit.trim().to_ascii_lowercase();
    if ["", "m", "metre", "meter", "metres", "meters"].contains(&u.as_str()) {
        return Ok(());
    }
    let factor = FOOT_UNITS.iter().find(|(n, _)| *n == u).map(|(_, f)| *f);
    let nodata = band
        .no_data_value()
        .map_or(String::new(), |v| format!(" --NoDataValue={v}"));
    let way_out = match factor {
        Some(f) => format!(
            "convert it to metres: gdal_calc.py -A {p} --calc=\"A*{f}\" --type=Float32{nodata} \
             --outfile=dem_m.tif && gdal_edit.py -units m dem_m.tif",
            p = path.display()
        ),
        None => "convert it to metres and set its unit (gdal_calc.py, then gdal_edit.py -units m)"
            .to_string(),
    };
    Err(Error::input(
        path,
        "band 1 unit",
        format!("elevations are in `{unit}`, not metres; {way_out}"),
    ))
}

/// Opens a DEM: a north-up raster in a metric projected CRS (`open_projected`) whose
/// elevations are metres ([`check_elevation_unit`]).
pub fn open_dem(path: &Path) -> Result<(gdal::Dataset, crate::grid::GridSpec)> {
    let (ds, grid) = crate::io::geotiff::open_projected(path)?;
    check_elevation_unit(&ds, path)?;
    Ok((ds, grid))
}

/// A site's DEM ([`open_dem_raster`]) and land cover ([`crate::io::geotiff::Raster::open`]),
/// opened for a stage that is not given them open.
pub(crate) fn open_site_rasters(
    dem: &Path,
    land_cover: &Path,
) -> Result<(crate::io::geotiff::Raster, crate::io::geotiff::Raster)> {
    Ok((
        open_dem_raster(dem)?,
        crate::io::geotiff::Raster::open(land_cover)?,
    ))
}

/// [`open_dem`] as a [`crate::io::geotiff::Raster`] handle.
pub fn open_dem_raster(path: &Path) -> Result<crate::io::geotiff::Raster> {
    let (ds, grid) = open_dem(path)?;
    Ok(crate::io::geotiff::Raster {
        path: path.to_path_buf(),
        ds,
        grid,
    })
}

/// Lowest elevation accepted [m].
pub(crate) const MIN_ELEVATION_M: f64 = -11_000.0;
/// Highest elevation accepted [m].
pub(crate) const MAX_ELEVATION_M: f64 = 9_000.0;

/// Checks one elevation of `path` at (col, row); `nodata` is the band's declared nodata.
#[inline]
pub(crate) fn check_elevation(
    path: &Path,
    (col, row): (usize, usize),
    z: f64,
    nodata: Option<f64>,
) -> Result<()> {
    if z.is_nan() || nodata == Some(z) {
        return Ok(());
    }
    if z.is_finite() && (MIN_ELEVATION_M..=MAX_ELEVATION_M).contains(&z) {
        return Ok(());
    }
    Err(Error::input(
        path,
        format!("cell (col {col}, row {row})"),
        format!(
            "elevation {z} is not a finite value in [{MIN_ELEVATION_M}, {MAX_ELEVATION_M}] m \
             and not the band's nodata ({}); declare it as nodata (gdal_edit.py -a_nodata) or \
             fix the DEM",
            nodata.map_or("none declared".to_string(), |v| v.to_string())
        ),
    ))
}

/// Checks a window of `w` columns read at (c0, r0).
pub(crate) fn check_window(
    path: &Path,
    z: &[f32],
    (c0, r0): (usize, usize),
    w: usize,
    nodata: Option<f64>,
) -> Result<()> {
    let nd = nodata.map(|v| v as f32 as f64);
    for (i, &v) in z.iter().enumerate() {
        check_elevation(path, (c0 + i % w, r0 + i / w), v as f64, nd)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elevations_outside_the_earth_or_not_finite_are_refused() {
        let p = Path::new("dem.tif");
        assert!(check_window(p, &[100.0, -9999.0, 8848.0], (0, 0), 3, Some(-9999.0)).is_ok());
        let err = check_window(p, &[100.0, f32::INFINITY], (10, 5), 2, None)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("dem.tif") && err.contains("cell (col 11, row 5)"),
            "{err}"
        );
        assert!(err.contains("inf"), "{err}");
        assert!(check_window(p, &[-32768.0], (0, 0), 1, None).is_err());
        assert!(check_window(p, &[f32::NAN], (0, 0), 1, None).is_ok());
        assert!(check_window(p, &[9500.0], (0, 0), 1, None).is_err());
    }
}
