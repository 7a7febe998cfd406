//! Routes as GeoJSON: one LineString (the first in a FeatureCollection, Feature or bare
//! geometry) in the map's CRS, with properties.

use crate::error::{Error, Result};
use geojson::{GeoJson, GeometryValue};
use std::path::Path;

/// A path read for comparison: its vertices in the map's CRS and the CRS it was read in.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadLine {
    /// The line's vertices in the map's CRS.
    pub points: Vec<(f64, f64)>,
    /// The file's CRS (EPSG) when it was not the map's and the points were reprojected.
    pub reprojected_from: Option<u32>,
}

/// EPSG code of a legacy GeoJSON `crs` member (`urn:ogc:def:crs:EPSG::32633`, `EPSG:32633`,
/// or CRS84).
fn declared_epsg(path: &Path, crs: &serde_json::Value) -> Result<u32> {
    let name = crs
        .pointer("/properties/name")
        .and_then(|v| v.as_str())
        .unwrap_or_default();
    if name.ends_with("CRS84") {
        return Ok(4326);
    }
    name.rsplit(':')
        .next()
        .and_then(|c| c.parse::<u32>().ok())
        .filter(|_| name.contains("EPSG"))
        .ok_or_else(|| {
            Error::input(
                path,
                "crs",
                format!("`{crs}`: expected a named CRS such as urn:ogc:def:crs:EPSG::32633"),
            )
        })
}

/// Reads the first LineString of a GeoJSON file (FeatureCollection, Feature or bare geometry)
/// into the CRS of `map`. A file declaring another CRS (legacy `crs` member) is reprojected; a
/// file without one is in the map's CRS, unless every position is a plausible lon/lat while the
/// map is projected: then it is WGS84, as RFC 7946 says. A path of which no vertex lies on the
/// map is refused: its CRS is almost certainly not what it claims.
///
/// Long: each GeoJSON shape a user may bring (Feature, FeatureCollection, bare geometry; legacy `crs`) is a branch of one match, with its own message.
pub fn read_line_on(path: &Path, map: &crate::io::geotiff::GridSpec) -> Result<ReadLine> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let gj: GeoJson = text
        .parse()
        .map_err(|e| Error::input(path, "GeoJSON", format!("{e}")))?;
    let (geometry, crs) = match &gj {
        GeoJson::FeatureCollection(fc) => (
            fc.features.iter().find_map(|f| f.geometry.clone()),
            fc.foreign_members
                .as_ref()
                .and_then(|m| m.get("crs").cloned()),
        ),
        GeoJson::Feature(f) => (
            f.geometry.clone(),
            f.foreign_members
                .as_ref()
                .and_then(|m| m.get("crs").cloned()),
        ),
        GeoJson::Geometry(g) => (
            Some(g.clone()),
            g.foreign_members
                .as_ref()
                .and_then(|m| m.get("crs").cloned()),
        ),
    };
    let points: Vec<(f64, f64)> = match geometry.map(|g| g.value) {
        Some(GeometryValue::LineString { coordinates }) if coordinates.len() >= 2 => {
            if let Some(k) = coordinates.iter().position(|p| p.len() < 2) {
                return Err(Error::input(
                    path,
                    format!("position {}", k + 1),
                    format!(
                        "{:?} has {} number(s); a position needs x and y",
                        coordinates[k],
                        coordinates[k].len()
                    ),
                ));
            }
            coordinates.iter().map(|p| (p[0], p[1])).collect()
        }
        Some(other) => {
            return Err(Error::input(
                path,
                "geometry",
                format!(
                    "a {}: expected a LineString with at least two positions",
                    other.type_name()
                ),
            ));
        }
        None => {
            return Err(Error::input(
                path,
                "geometry",
                "no geometry: expected a LineString with at least two positions",
            ));
        }
    };
    if let Some(k) = points
        .iter()
        .position(|p| !p.0.is_finite() || !p.1.is_finite())
    {
        return Err(Error::input(
            path,
            format!("position {}", k + 1),
            "coordinates must be finite numbers",
        ));
    }
    let lon_lat = points
        .iter()
        .all(|p| p.0.abs() <= 180.0 && p.1.abs() <= 90.0);
    let epsg = match &crs {
        Some(c) => declared_epsg(path, c)?,
        None if lon_lat && map.epsg != 4326 => 4326,
        None => map.epsg,
    };
    if epsg == 4326 && !lon_lat {
        let p = points
            .iter()
            .find(|p| p.0.abs() > 180.0 || p.1.abs() > 90.0)
            .copied()
            .unwrap_or_default();
        return Err(Error::input(
            path,
            "crs",
            format!(
                "declares WGS84 lon/lat but has position ({}, {}); set its crs member to the CRS its coordinates are in",
                p.0, p.1
            ),
        ));
    }
    let (points, reprojected_from) = if epsg == map.epsg {
        (points, None)
    } else {
        let moved =
            crate::geo_crs::transform(epsg, map.epsg, &points).map_err(|e| Error::gdal(path, e))?;
        (moved, Some(epsg))
    };
    if !points.iter().any(|&(x, y)| map.cell_of(x, y).is_some()) {
        return Err(Error::input(
            path,
            "coordinates",
            format!(
                "no vertex lies on the map (x {:.0}…{:.0}, y {:.0}…{:.0}, EPSG:{}); the first is ({:.1}, {:.1}) in EPSG:{}{}",
                map.min_x,
                map.min_x + map.cols as f64 * map.cell_m,
                map.max_y - map.rows as f64 * map.cell_m,
                map.max_y,
                map.epsg,
                points[0].0,
                points[0].1,
                map.epsg,
                if crs.is_none() {
                    ". The file declares no CRS; add a crs member if it is not the map's"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(ReadLine {
        points,
        reprojected_from,
    })
}

/// Writes one LineString with string/number properties (legacy `crs` member naming the EPSG;
/// EPSG 4326 positions are lon, lat).
pub fn write_line(
    path: &Path,
    epsg: u32,
    pts: &[(f64, f64)],
    props: &[(&str, serde_json::Value)],
) -> Result<()> {
    // Centimetres in a projected CRS; 1e-7 degrees (about 1 cm) in lon/lat.
    let scale = if epsg == 4326 { 1e7 } else { 100.0 };
    let coords: Vec<serde_json::Value> = pts
        .iter()
        .map(|p| serde_json::json!([(p.0 * scale).round() / scale, (p.1 * scale).round() / scale]))
        .collect();
    let mut properties = serde_json::Map::new();
    for (k, v) in props {
        properties.insert((*k).to_string(), v.clone());
    }
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": format!("urn:ogc:def:crs:EPSG::{epsg}")}},
        "features": [{
            "type": "Feature",
            "properties": properties,
            "geometry": {"type": "LineString", "coordinates": coords}
        }]
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| Error::Invalid(e.to_string()))?;
    crate::io::write_atomic(path, format!("{text}\n").as_bytes())
}
