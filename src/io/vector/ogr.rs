//! Vector files through GDAL's drivers (GPX, KML, GeoPackage, Shapefile, FlatGeobuf, …): line
//! features read with their layer's CRS, and one route written as a LineString feature.

use super::{RawFeature, RawPaths};
use crate::error::{Error, Result};
use std::path::Path;

/// Line features of every layer of a file GDAL's vector drivers read, with the CRS of the
/// first layer that has lines (every such layer must share it) and each feature's `field`.
///
/// Long: the OGR walk (layer, feature, geometry, part) with the refusal each level can raise; GDAL's iterators borrow the dataset, so the walk stays in one scope.
pub(super) fn read_ogr(path: &Path, field: &str) -> Result<RawPaths> {
    use gdal::vector::{LayerAccess, OGRwkbGeometryType, geometry_type_flatten};
    crate::io::geotiff::check_exists(path)?;
    let ds = gdal::Dataset::open_ex(
        path,
        gdal::DatasetOptions {
            open_flags: gdal::GdalOpenFlags::GDAL_OF_VECTOR,
            ..Default::default()
        },
    )
    .map_err(|e| Error::input(path, "file", format!("not a vector file GDAL reads: {e}")))?;
    let mut features = Vec::new();
    let (mut epsg, mut other): (Option<(u32, String)>, Option<String>) = (None, None);
    for mut layer in ds.layers() {
        let lname = layer.name();
        let layer_srs = layer.spatial_ref();
        let mut found = false;
        for f in layer.features() {
            let Some(g) = f.geometry() else { continue };
            let parts: Vec<Vec<(f64, f64)>> = match geometry_type_flatten(g.geometry_type()) {
                OGRwkbGeometryType::wkbLineString => vec![points_of(g)],
                OGRwkbGeometryType::wkbMultiLineString => (0..g.geometry_count())
                    .map(|k| points_of(&g.get_geometry(k)))
                    .collect(),
                _ => {
                    other.get_or_insert(g.geometry_name());
                    continue;
                }
            };
            found = true;
            let name = f
                .field_index("name")
                .ok()
                .and_then(|i| f.field_as_string(i).ok().flatten())
                .filter(|n| !n.is_empty())
                .unwrap_or_else(|| format!("{lname} #{}", f.fid().unwrap_or(0)));
            let attribute = f
                .field_index(field)
                .ok()
                .and_then(|i| f.field_as_string(i).ok().flatten())
                .filter(|v| !v.is_empty());
            features.push(RawFeature {
                name,
                parts,
                attribute,
            });
        }
        if found {
            let code = match &layer_srs {
                Some(srs) => crate::geo_crs::epsg_of(srs).ok_or_else(|| {
                    Error::input(
                        path,
                        format!("layer {lname}"),
                        format!(
                            "its CRS has no EPSG code locomap can use ({}); reproject the file, \
                             e.g. ogr2ogr -t_srs EPSG:<code>",
                            srs.name().unwrap_or_default()
                        ),
                    )
                })?,
                None => {
                    return Err(Error::input(
                        path,
                        format!("layer {lname}"),
                        "declares no CRS; assign the one its coordinates are in, e.g. ogr2ogr -a_srs EPSG:<code>",
                    ));
                }
            };
            match &epsg {
                Some((e, first)) if *e != code => {
                    return Err(Error::input(
                        path,
                        format!("layer {lname}"),
                        format!("is in EPSG:{code}, layer {first} in EPSG:{e}: one CRS per file"),
                    ));
                }
                Some(_) => {}
                None => epsg = Some((code, lname)),
            }
        }
    }
    Ok(RawPaths {
        features,
        epsg: epsg.map(|e| e.0),
        other_geometry: other,
    })
}

/// x, y of a line geometry's points.
fn points_of(g: &gdal::vector::Geometry) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    g.get_points(&mut pts);
    pts.into_iter().map(|(x, y, _)| (x, y)).collect()
}

/// One LineString feature with `props` as fields, through GDAL driver `driver`, atomically.
pub(super) fn write_ogr(
    path: &Path,
    driver: &str,
    epsg: u32,
    points: &[(f64, f64)],
    props: &[(&str, serde_json::Value)],
    dataset_options: &[&str],
) -> Result<()> {
    use gdal::vector::{Geometry, LayerAccess, LayerOptions, OGRFieldType, OGRwkbGeometryType};
    let g = |e| Error::gdal(path, e);
    let pending = crate::io::PendingFile::new(path)?;
    {
        let drv = gdal::DriverManager::get_driver_by_name(driver).map_err(g)?;
        let mut opts = gdal::cpl::CslStringList::new();
        for o in dataset_options {
            opts.add_string(o).map_err(g)?;
        }
        let mut ds = drv
            .create_with_band_type_with_options::<u8, _>(pending.path(), 0, 0, 0, &opts)
            .map_err(g)?;
        let srs = gdal::spatial_ref::SpatialRef::from_epsg(epsg).map_err(g)?;
        let layer = ds
            .create_layer(LayerOptions {
                name: if driver == "GPX" { "routes" } else { "route" },
                srs: Some(&srs),
                ty: OGRwkbGeometryType::wkbLineString,
                options: None,
            })
            .map_err(g)?;
        let fields: Vec<(&str, u32)> = props
            .iter()
            .map(|(k, v)| {
                let ty = if v.is_number() {
                    OGRFieldType::OFTReal
                } else {
                    OGRFieldType::OFTString
                };
                (*k, ty)
            })
            .collect();
        layer.create_defn_fields(&fields).map_err(g)?;
        let mut line = Geometry::empty(OGRwkbGeometryType::wkbLineString).map_err(g)?;
        for &p in points {
            line.add_point_2d(p);
        }
        let mut feature = gdal::vector::Feature::new(layer.defn()).map_err(g)?;
        feature.set_geometry(line).map_err(g)?;
        for (k, (_, v)) in props.iter().enumerate() {
            match v {
                serde_json::Value::Number(n) => {
                    feature.set_field_double(k, n.as_f64().unwrap_or(f64::NAN))
                }
                other => feature.set_field_string(k, other.as_str().unwrap_or(&other.to_string())),
            }
            .map_err(g)?;
        }
        feature.create(&layer).map_err(g)?;
    }
    pending.commit()
}
