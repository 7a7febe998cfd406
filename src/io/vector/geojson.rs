//! GeoJSON lines: the raw LineStrings and MultiLineStrings of a file with its legacy `crs`
//! member (for [`super`], which turns them into paths on a map), and a route written as
//! one LineString in the map's CRS with its properties.

use super::{RawFeature, RawPaths};
use crate::error::{Error, Result};
use geojson::{GeoJson, GeometryValue};
use std::path::Path;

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

/// Every LineString and MultiLineString of a GeoJSON file (FeatureCollection, Feature or bare
/// geometry), with the legacy `crs` member's EPSG if it has one. Features of other geometry
/// types are skipped (and named if nothing else is there); a position with fewer than two
/// numbers is refused.
pub(crate) fn read_raw(path: &Path) -> Result<RawPaths> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let gj: GeoJson = text
        .parse()
        .map_err(|e| Error::input(path, "GeoJSON", format!("{e}")))?;
    let crs_of = |m: &Option<geojson::JsonObject>| m.as_ref().and_then(|m| m.get("crs").cloned());
    let name_of = |f: &geojson::Feature| {
        f.property("name")
            .and_then(|v| v.as_str())
            .map(str::to_string)
    };
    type Named = (Option<String>, Option<geojson::Geometry>);
    let (features, crs): (Vec<Named>, _) = match gj {
        GeoJson::FeatureCollection(fc) => {
            let crs = crs_of(&fc.foreign_members);
            let f = fc
                .features
                .into_iter()
                .map(|f| (name_of(&f), f.geometry))
                .collect();
            (f, crs)
        }
        GeoJson::Feature(f) => {
            let crs = crs_of(&f.foreign_members);
            (vec![(name_of(&f), f.geometry)], crs)
        }
        GeoJson::Geometry(g) => {
            let crs = crs_of(&g.foreign_members);
            (vec![(None, Some(g))], crs)
        }
    };
    let mut out = Vec::new();
    let mut other = None;
    for (k, (name, geometry)) in features.into_iter().enumerate() {
        let parts: Vec<&Vec<geojson::Position>> = match geometry.as_ref().map(|g| &g.value) {
            Some(GeometryValue::LineString { coordinates }) => vec![coordinates],
            Some(GeometryValue::MultiLineString { coordinates }) => coordinates.iter().collect(),
            Some(g) => {
                other.get_or_insert(g.type_name().to_string());
                continue;
            }
            None => continue,
        };
        let mut lines = Vec::new();
        for part in parts {
            if let Some(j) = part.iter().position(|p| p.len() < 2) {
                return Err(Error::input(
                    path,
                    format!("feature {}, position {}", k + 1, j + 1),
                    format!(
                        "{:?} has {} number(s); a position needs x and y",
                        part[j],
                        part[j].len()
                    ),
                ));
            }
            lines.push(part.iter().map(|p| (p[0], p[1])).collect());
        }
        out.push(RawFeature {
            name: name.unwrap_or_else(|| format!("feature {}", k + 1)),
            parts: lines,
            attribute: None,
        });
    }
    Ok(RawPaths {
        features: out,
        epsg: crs.map(|c| declared_epsg(path, &c)).transpose()?,
        other_geometry: other,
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
