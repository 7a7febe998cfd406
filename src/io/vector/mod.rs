//! Paths from vector files, onto a map: GeoJSON (read by [`geojson`], with its legacy `crs`
//! member and RFC 7946's lon/lat) or any format GDAL's vector drivers read (GPX tracks and
//! routes, KML, GeoPackage, Shapefile, FlatGeobuf, …; the CRS from the layer). A file may hold
//! several paths. A MultiLineString whose parts join end to end is one path; otherwise each part
//! is a path of its own, and the path says so. Routes are written by the output's extension
//! (`.geojson`/`.json`, `.gpkg`, `.gpx`).

mod geojson;
mod ogr;

pub use geojson::write_line;

use crate::error::{Error, Result};
use crate::grid::GridSpec;
use std::path::Path;

/// A polyline's vertices.
type Line = Vec<(f64, f64)>;

/// One feature's line parts as read, in the file's CRS.
#[derive(Debug, Clone, PartialEq)]
pub struct RawFeature {
    /// The feature's `name` attribute, or where it is in the file.
    pub name: String,
    /// Its LineString (one part) or MultiLineString parts.
    pub parts: Vec<Vec<(f64, f64)>>,
    /// The value of the attribute asked for (see [`read_lines`]), when it has one.
    pub attribute: Option<String>,
}

/// Every line feature of a file, before any CRS handling.
#[derive(Debug, Clone, PartialEq)]
pub struct RawPaths {
    /// The features with line geometry, in file order.
    pub features: Vec<RawFeature>,
    /// The file's CRS, if it declares one.
    pub epsg: Option<u32>,
    /// A geometry type that was skipped (to name it if no line was found).
    pub other_geometry: Option<String>,
}

/// A path read onto a map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPath {
    /// The file's stem, and the feature's name when the file holds several paths.
    pub name: String,
    /// The vertices in the map's CRS.
    pub points: Vec<(f64, f64)>,
    /// The file's CRS (EPSG) when it was not the map's and the points were reprojected.
    pub reprojected_from: Option<u32>,
    /// How a MultiLineString was read ("3 parts joined end to end", "part 2 of 3").
    pub note: Option<String>,
}

/// The first path of a file, onto the map (see [`read_paths_on`]).
pub fn read_line_on(path: &Path, map: &GridSpec) -> Result<MapPath> {
    Ok(read_paths_on(path, map)?.swap_remove(0))
}

/// Every path of a vector file, in the map's CRS. A file declaring another CRS is
/// reprojected; a GeoJSON file without one is in the map's CRS unless every position is a
/// plausible lon/lat while the map is projected (then WGS84, RFC 7946); another format without a
/// CRS is refused. Refused, naming the file: no line geometry, a part of fewer than two
/// positions, non-finite coordinates, and a path of which no vertex lies on the map.
///
/// Long: one refusal per way a path file can be wrong, in the order they are checked (geometry, CRS, lon/lat guess, finite, on the map), each naming the file and the feature.
pub fn read_paths_on(path: &Path, map: &GridSpec) -> Result<Vec<MapPath>> {
    let ext = extension(path);
    let raw = if ext == "geojson" || ext == "json" {
        geojson::read_raw(path)?
    } else {
        ogr::read_ogr(path, "name")?
    };
    if raw.features.is_empty() {
        return Err(Error::input(
            path,
            "geometry",
            match &raw.other_geometry {
                Some(g) => format!(
                    "no line geometry (found a {g}): expected a LineString or MultiLineString"
                ),
                None => "no line geometry: expected a LineString or MultiLineString".to_string(),
            },
        ));
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    // (feature name, vertices, how its parts were read)
    let mut lines: Vec<(String, Line, Option<String>)> = Vec::new();
    for f in &raw.features {
        for (k, (points, note)) in split_parts(&f.parts).into_iter().enumerate() {
            if points.len() < 2 {
                return Err(Error::input(
                    path,
                    format!("{}, part {}", f.name, k + 1),
                    "has fewer than two positions: a path needs at least two",
                ));
            }
            if let Some(j) = points
                .iter()
                .position(|p| !p.0.is_finite() || !p.1.is_finite())
            {
                return Err(Error::input(
                    path,
                    format!("{}, position {}", f.name, j + 1),
                    "coordinates must be finite numbers",
                ));
            }
            lines.push((f.name.clone(), points, note));
        }
    }
    let all = || lines.iter().flat_map(|l| l.1.iter());
    let lon_lat = all().all(|p| p.0.abs() <= 180.0 && p.1.abs() <= 90.0);
    let epsg = match raw.epsg {
        Some(e) => e,
        None if lon_lat && map.epsg != 4326 => 4326,
        None => map.epsg,
    };
    if epsg == 4326 && !lon_lat {
        let p = all()
            .find(|p| p.0.abs() > 180.0 || p.1.abs() > 90.0)
            .copied()
            .unwrap_or_default();
        return Err(Error::input(
            path,
            "crs",
            format!(
                "declares WGS84 lon/lat but has position ({}, {}); set its CRS to the one its coordinates are in",
                p.0, p.1
            ),
        ));
    }
    let several = lines.len() > 1;
    let mut out = Vec::with_capacity(lines.len());
    for (name, points, note) in lines {
        let (points, reprojected_from) = if epsg == map.epsg {
            (points, None)
        } else {
            let moved = crate::geo_crs::transform(epsg, map.epsg, &points)
                .map_err(|e| Error::gdal(path, e))?;
            (moved, Some(epsg))
        };
        if !points.iter().any(|&(x, y)| map.cell_of(x, y).is_some()) {
            return Err(off_map(path, &name, &points, map, raw.epsg.is_none()));
        }
        let name = if several {
            format!(
                "{stem}: {name}{}",
                note.as_deref()
                    .map(|n| format!(" ({n})"))
                    .unwrap_or_default()
            )
        } else {
            stem.clone()
        };
        out.push(MapPath {
            name,
            points,
            reprojected_from,
            note,
        });
    }
    Ok(out)
}

/// The parts of one feature as paths: all joined into one when each part starts where the
/// previous ended (a GPX track split into segments by a pause), else each part alone.
fn split_parts(parts: &[Line]) -> Vec<(Line, Option<String>)> {
    let parts: Vec<&Vec<(f64, f64)>> = parts.iter().filter(|p| !p.is_empty()).collect();
    match parts.len() {
        // Nothing but empty parts: one empty path, which the caller refuses.
        0 => return vec![(Vec::new(), None)],
        1 => return vec![(parts[0].clone(), None)],
        _ => {}
    }
    let same = |a: (f64, f64), b: (f64, f64)| {
        let tol = 1e-9 * (1.0 + a.0.abs().max(a.1.abs()));
        (a.0 - b.0).abs() <= tol && (a.1 - b.1).abs() <= tol
    };
    let joined = parts
        .windows(2)
        .all(|w| same(*w[0].last().unwrap_or(&(f64::NAN, 0.0)), w[1][0]));
    if joined {
        let mut line = parts[0].clone();
        for p in &parts[1..] {
            line.extend_from_slice(&p[1..]);
        }
        let note = format!("{} parts joined end to end", parts.len());
        return vec![(line, Some(note))];
    }
    let n = parts.len();
    parts
        .into_iter()
        .enumerate()
        .map(|(k, p)| {
            (
                p.clone(),
                Some(format!("part {} of {n}: the parts do not join", k + 1)),
            )
        })
        .collect()
}

/// The error for a path that misses the map, with the map's extent and the first vertex.
fn off_map(path: &Path, name: &str, points: &[(f64, f64)], map: &GridSpec, no_crs: bool) -> Error {
    Error::input(
        path,
        format!("{name}, coordinates"),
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
            if no_crs {
                ". The file declares no CRS; add one if it is not the map's"
            } else {
                ""
            }
        ),
    )
}

/// The lower-case extension of `path`.
fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default()
}

/// Line features of every layer of a vector file GDAL reads (GeoJSON without a `crs` member is
/// WGS84 there, as RFC 7946 says), each with the text of its attribute `field`.
pub fn read_lines(path: &Path, field: &str) -> Result<RawPaths> {
    ogr::read_ogr(path, field)
}

/// Writes a route by the extension of `path`: GeoJSON (`.geojson`, `.json`) and GeoPackage
/// (`.gpkg`, layer `route`) in the map's CRS, GPX (`.gpx`, a `<rte>` in WGS84, the properties as
/// extensions). Properties are numbers or strings.
pub(crate) fn write_route(
    path: &Path,
    epsg: u32,
    points: &[(f64, f64)],
    props: &[(&str, serde_json::Value)],
) -> Result<()> {
    match extension(path).as_str() {
        "geojson" | "json" => geojson::write_line(path, epsg, points, props),
        "gpkg" => ogr::write_ogr(path, "GPKG", epsg, points, props, &[]),
        "gpx" => {
            let ll = crate::geo_crs::to_wgs84(epsg, points).map_err(|e| Error::gdal(path, e))?;
            ogr::write_ogr(path, "GPX", 4326, &ll, props, &["GPX_USE_EXTENSIONS=YES"])
        }
        other => Err(Error::input(
            path,
            "extension",
            format!("`.{other}`: routes are written as .geojson, .gpkg or .gpx"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_join_only_end_to_end() {
        let a = vec![(0.0, 0.0), (1.0, 0.0)];
        let b = vec![(1.0, 0.0), (2.0, 1.0)];
        let c = vec![(5.0, 5.0), (6.0, 5.0)];
        let one = split_parts(&[a.clone(), b.clone()]);
        assert_eq!(one.len(), 1);
        assert_eq!(one[0].0, [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0)]);
        let two = split_parts(&[a.clone(), c.clone()]);
        assert_eq!(two.len(), 2);
        assert_eq!(two[1].0, c);
        assert!(two[0].1.as_deref().unwrap().contains("do not join"));
        assert_eq!(split_parts(std::slice::from_ref(&a)), [(a, None)]);
        assert_eq!(
            split_parts(&[vec![], vec![]]),
            [(vec![], None)],
            "no points: one empty path"
        );
    }
}
