//! Coordinate transforms between WGS84 lon/lat and projected CRSs through GDAL's OSR (PROJ).
//! Axis order is set to traditional GIS order (x = lon / easting, y = lat / northing) on both
//! sides, so callers never meet EPSG:4326's authority lat/lon order.

use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};

fn srs(epsg: u32) -> Result<SpatialRef, gdal::errors::GdalError> {
    let mut s = SpatialRef::from_epsg(epsg)?;
    s.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    Ok(s)
}

/// How a CRS's EPSG code was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CrsMatch {
    /// The EPSG code.
    pub epsg: u32,
    /// PROJ's confidence that the CRS is this code's, in % (100: the file names the code, or
    /// an equivalent definition; 90: equivalent but for names; 70: same definition, other
    /// details), from `OSRFindMatches` (what `gdalsrsinfo -e` uses).
    pub confidence: i32,
    /// Whether the file itself carried the code (otherwise it was matched).
    pub declared: bool,
}

/// Lowest PROJ match confidence [%] accepted for a CRS without an EPSG code: 70 is "the same
/// definition, up to details such as names or the towgs84 terms"; 50 and 25 are partial
/// matches (another datum, another unit) that must not be taken for the CRS.
pub const MIN_MATCH_CONFIDENCE: i32 = 70;

/// The EPSG code of a CRS: its authority code when the authority is EPSG, else the code GDAL
/// identifies (a GeoTIFF or layer whose WKT lacks the code, or names another authority).
pub(crate) fn epsg_of(srs: &gdal::spatial_ref::SpatialRef) -> Option<u32> {
    identify(srs).map(|m| m.epsg)
}

/// The EPSG code of a CRS and how it was found: the code the CRS declares, else GDAL's
/// `AutoIdentifyEPSG` (UTM and a few others), else the best of PROJ's matches against the EPSG
/// database (`OSRFindMatches`, as `gdalsrsinfo -e`) at [`MIN_MATCH_CONFIDENCE`] or more, e.g.
/// an unnamed NAD27 / UTM zone 10 from an ESRI `.prj` is EPSG:26710. `None`: nothing matches.
pub(crate) fn identify(srs: &gdal::spatial_ref::SpatialRef) -> Option<CrsMatch> {
    let code = |s: &gdal::spatial_ref::SpatialRef| {
        (s.auth_name().as_deref() == Some("EPSG"))
            .then(|| s.auth_code().ok())
            .flatten()
            .and_then(|c| u32::try_from(c).ok())
    };
    if let Some(epsg) = code(srs) {
        return Some(CrsMatch {
            epsg,
            confidence: 100,
            declared: true,
        });
    }
    let mut s = srs.clone();
    if s.auto_identify_epsg().is_ok()
        && let Some(epsg) = code(&s)
    {
        return Some(CrsMatch {
            epsg,
            confidence: 100,
            declared: false,
        });
    }
    best_match(srs)
        .filter(|&(_, c)| c >= MIN_MATCH_CONFIDENCE)
        .map(|(epsg, confidence)| CrsMatch {
            epsg,
            confidence,
            declared: false,
        })
}

/// PROJ's best EPSG match for `srs` and its confidence (`OSRFindMatches`; the matches come
/// sorted by confidence, best first).
///
/// Hand-written FFI: the gdal crate (0.19) does not wrap `OSRFindMatches`.
fn best_match(srs: &gdal::spatial_ref::SpatialRef) -> Option<(u32, i32)> {
    use std::ffi::CStr;
    let mut n: std::ffi::c_int = 0;
    let mut confidence: *mut std::ffi::c_int = std::ptr::null_mut();
    // SAFETY: `srs` is a live handle; GDAL returns an array of `n` handles and `n` ints that
    // we free with the matching GDAL functions after copying the codes out.
    unsafe {
        let matches = gdal_sys::OSRFindMatches(
            srs.to_c_hsrs(),
            std::ptr::null_mut(),
            &mut n,
            &mut confidence,
        );
        if matches.is_null() {
            return None;
        }
        let mut best = None;
        for i in 0..usize::try_from(n).unwrap_or(0) {
            let h = *matches.add(i);
            let (auth, code) = (
                gdal_sys::OSRGetAuthorityName(h, std::ptr::null()),
                gdal_sys::OSRGetAuthorityCode(h, std::ptr::null()),
            );
            if auth.is_null() || code.is_null() {
                continue;
            }
            if CStr::from_ptr(auth).to_bytes() == b"EPSG"
                && let Ok(c) = CStr::from_ptr(code).to_string_lossy().parse::<u32>()
            {
                best = Some((c, *confidence.add(i)));
                break;
            }
        }
        gdal_sys::OSRFreeSRSArray(matches);
        gdal_sys::VSIFree(confidence.cast());
        best
    }
}

/// Points from EPSG `from` to EPSG `to` (traditional GIS axis order on both sides).
pub(crate) fn transform(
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
pub(crate) fn utm_epsg(lon: f64, lat: f64) -> u32 {
    let zone = (((lon + 180.0) / 6.0).floor() as i64).clamp(0, 59) as u32 + 1;
    if lat >= 0.0 {
        32600 + zone
    } else {
        32700 + zone
    }
}

/// The code of an `EPSG:<code>` string (case and surrounding spaces ignored), e.g. `EPSG:32633`.
pub(crate) fn parse_epsg(s: &str) -> Option<u32> {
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
