//! Routes as GeoJSON: one LineString (the first in a FeatureCollection, Feature or bare
//! geometry) in the map's CRS, with properties.

use crate::error::{Error, Result};
use geojson::{GeoJson, GeometryValue};
use std::path::Path;

/// The vertices of the first LineString in a GeoJSON file.
pub fn read_line(path: &Path) -> Result<Vec<(f64, f64)>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let gj: GeoJson = text
        .parse()
        .map_err(|e| Error::input(path, "GeoJSON", format!("{e}")))?;
    let geometry = match &gj {
        GeoJson::FeatureCollection(fc) => fc.features.iter().find_map(|f| f.geometry.clone()),
        GeoJson::Feature(f) => f.geometry.clone(),
        GeoJson::Geometry(g) => Some(g.clone()),
    };
    match geometry.map(|g| g.value) {
        Some(GeometryValue::LineString { coordinates }) if coordinates.len() >= 2 => {
            Ok(coordinates.iter().map(|p| (p[0], p[1])).collect())
        }
        _ => Err(Error::input(
            path,
            "geometry",
            "expected a LineString with at least two positions",
        )),
    }
}

/// Writes one LineString with string/number properties (legacy `crs` member naming the EPSG).
pub fn write_line(
    path: &Path,
    epsg: u32,
    pts: &[(f64, f64)],
    props: &[(&str, serde_json::Value)],
) -> Result<()> {
    let coords: Vec<serde_json::Value> = pts
        .iter()
        .map(|p| serde_json::json!([(p.0 * 100.0).round() / 100.0, (p.1 * 100.0).round() / 100.0]))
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
