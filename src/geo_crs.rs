//! Coordinate transforms between WGS84 lon/lat and projected CRSs through GDAL's OSR (PROJ).
//! Axis order is set to traditional GIS order (x = lon / easting, y = lat / northing) on both
//! sides, so callers never meet EPSG:4326's authority lat/lon order.

use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};

fn srs(epsg: u32) -> Result<SpatialRef, gdal::errors::GdalError> {
    let mut s = SpatialRef::from_epsg(epsg)?;
    s.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    Ok(s)
}

/// The EPSG code of a CRS: its authority code when the authority is EPSG, else the code GDAL
/// identifies (a GeoTIFF or layer whose WKT lacks the code, or names another authority).
pub fn epsg_of(srs: &gdal::spatial_ref::SpatialRef) -> Option<u32> {
    let code = |s: &gdal::spatial_ref::SpatialRef| {
        (s.auth_name().as_deref() == Some("EPSG"))
            .then(|| s.auth_code().ok())
            .flatten()
            .and_then(|c| u32::try_from(c).ok())
    };
    code(srs).or_else(|| {
        let mut s = srs.clone();
        s.auto_identify_epsg().ok()?;
        code(&s)
    })
}

/// Points from EPSG `from` to EPSG `to` (traditional GIS axis order on both sides).
pub fn transform(
    from: u32,
    to: u32,
    pts: &[(f64, f64)],
) -> Result<Vec<(f64, f64)>, gdal::errors::GdalError> {
    let t = CoordTransform::new(&srs(from)?, &srs(to)?)?;
    let mut x: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let mut y: Vec<f64> = pts.iter().map(|p| p.1).collect();
    t.transform_coords(&mut x, &mut y, &mut [])?;
    Ok(x.into_iter().zip(y).collect())
}

/// (lon, lat) in degrees → (x, y) in `epsg`.
pub fn wgs84_to(
    epsg: u32,
    lon_lat: &[(f64, f64)],
) -> Result<Vec<(f64, f64)>, gdal::errors::GdalError> {
    transform(4326, epsg, lon_lat)
}

/// (x, y) in `epsg` → (lon, lat) in degrees.
pub fn to_wgs84(epsg: u32, xy: &[(f64, f64)]) -> Result<Vec<(f64, f64)>, gdal::errors::GdalError> {
    transform(epsg, 4326, xy)
}

/// UTM zone EPSG code (WGS84) for a longitude/latitude.
pub fn utm_epsg(lon: f64, lat: f64) -> u32 {
    let zone = (((lon + 180.0) / 6.0).floor() as i64).clamp(0, 59) as u32 + 1;
    if lat >= 0.0 {
        32600 + zone
    } else {
        32700 + zone
    }
}

/// The code of an `EPSG:<code>` string (case and surrounding spaces ignored), e.g. `EPSG:32633`.
pub fn parse_epsg(s: &str) -> Option<u32> {
    s.trim()
        .to_ascii_uppercase()
        .strip_prefix("EPSG:")?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_through_utm() {
        let p = wgs84_to(32633, &[(14.6, 47.1)]).unwrap()[0];
        // `echo "14.6 47.1" | gdaltransform -s_srs EPSG:4326 -t_srs EPSG:32633 -output_xy`
        // gives 469646.573022039 5216354.46100938; observed equal to 1e-9 m, tolerance 1 mm.
        assert!(
            (p.0 - 469_646.573_022_039).abs() < 1e-3 && (p.1 - 5_216_354.461_009_38).abs() < 1e-3,
            "{p:?}"
        );
        let back = to_wgs84(32633, &[p]).unwrap()[0];
        assert!((back.0 - 14.6).abs() < 1e-9 && (back.1 - 47.1).abs() < 1e-9);
        assert_eq!(utm_epsg(14.6, 47.1), 32633);
    }

    #[test]
    fn epsg_strings() {
        assert_eq!(parse_epsg("EPSG:32633"), Some(32633));
        assert_eq!(parse_epsg(" epsg:4326 "), Some(4326));
        assert_eq!(parse_epsg("32633"), None);
        assert_eq!(parse_epsg("EPSG:x"), None);
    }
}
