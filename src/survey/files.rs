//! The survey's files: the route as GeoJSON (one feature per leg, in driving order; target
//! stretches carry their class, heading and expected windows) and `survey_classes.csv`, the
//! expected samples per class for the planned route (the paper's Tables 2–3 for a plan).

use super::route::SurveyPlan;
use crate::error::{Error, Result};
use crate::heading::Headings;
use crate::io::table::{TableColumn, write_table};
use crate::table::CostTable;
use std::path::Path;

/// Writes the route: a FeatureCollection of LineStrings in the site CRS, properties `leg`,
/// `kind` (`connection` or `target`), `length_m`, and for targets `land_cover`, `slope_class`,
/// `slope_deg`, `heading`, `windows_needed`, `expected_windows`, `weight_pct`.
pub(crate) fn write_survey_geojson(
    path: &Path,
    plan: &SurveyPlan,
    table: &CostTable,
) -> Result<()> {
    let h8 = Headings::new(8);
    let n_classes = table.slope_classes.len();
    let features: Vec<serde_json::Value> = plan
        .legs
        .iter()
        .enumerate()
        .map(|(i, leg)| {
            let coords: Vec<serde_json::Value> = plan
                .line(leg)
                .iter()
                .map(|p| {
                    serde_json::json!([
                        (p.0 * 100.0).round() / 100.0,
                        (p.1 * 100.0).round() / 100.0
                    ])
                })
                .collect();
            let mut props = serde_json::Map::new();
            props.insert("leg".into(), serde_json::json!(i));
            props.insert(
                "kind".into(),
                serde_json::json!(if leg.target.is_some() {
                    "target"
                } else {
                    "connection"
                }),
            );
            props.insert(
                "length_m".into(),
                serde_json::json!((leg.length_m * 100.0).round() / 100.0),
            );
            if let (Some(t), Some(k)) = (leg.target, leg.heading) {
                let tg = &plan.targets[t];
                let e = &table.slope_edges_deg;
                let ki = tg.class % n_classes;
                props.insert("land_cover".into(), serde_json::json!(tg.abbr));
                props.insert("slope_class".into(), serde_json::json!(tg.slope_class));
                props.insert("slope_deg".into(), serde_json::json!([e[ki], e[ki + 1]]));
                props.insert("heading".into(), serde_json::json!(h8.name(k)));
                props.insert("windows_needed".into(), serde_json::json!(tg.needed));
                props.insert(
                    "expected_windows".into(),
                    serde_json::json!((leg.length_m * plan.windows_per_m).floor()),
                );
                props.insert(
                    "weight_pct".into(),
                    serde_json::json!((tg.weight * 1e5).round() / 1e3),
                );
            }
            serde_json::json!({
                "type": "Feature",
                "properties": props,
                "geometry": {"type": "LineString", "coordinates": coords}
            })
        })
        .collect();
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": format!("urn:ogc:def:crs:EPSG::{}", plan.grid.epsg)}},
        "features": features
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| Error::Invalid(e.to_string()))?;
    crate::io::write_atomic(path, format!("{text}\n").as_bytes())
}

/// What the survey does with a class, for `survey_classes.csv`.
pub(crate) fn class_status(plan: &SurveyPlan, class: usize) -> String {
    if let Some(e) = plan.excluded.iter().find(|e| e.class == class) {
        return format!("excluded: {}", e.reason);
    }
    let Some(t) = plan.targets.iter().position(|t| t.class == class) else {
        return String::new();
    };
    if plan.covered().contains(&t) {
        "target: driven".into()
    } else if plan.without_stretch.contains(&t) {
        "target: no stretch long enough".into()
    } else if plan.unreachable.contains(&t) {
        "target: no way there on the map".into()
    } else {
        "target: not within the budget".into()
    }
}

/// `survey_classes.csv`: per class its samples, what the survey does with it, the metres the
/// route drives in it and the windows expected from them (at the planning speed, so a lower
/// bound), and the samples it would then have.
pub(crate) fn write_survey_classes_csv(
    path: &Path,
    plan: &SurveyPlan,
    table: &CostTable,
) -> Result<()> {
    let cells = &table.cells;
    let expected: Vec<f64> = plan
        .route_m
        .iter()
        .map(|m| (m * plan.windows_per_m).floor())
        .collect();
    let mut cols = crate::table::io::class_columns(table);
    cols.extend([
        TableColumn::text(
            "provenance",
            cells
                .iter()
                .map(|c| c.provenance.as_str().to_string())
                .collect(),
        ),
        TableColumn::int("n", cells.iter().map(|c| c.n as i64).collect()),
        TableColumn::text(
            "survey",
            (0..cells.len()).map(|i| class_status(plan, i)).collect(),
        ),
        TableColumn::f64("route_m", plan.route_m.clone(), 1),
        TableColumn::int(
            "expected_windows",
            expected.iter().map(|&x| x as i64).collect(),
        ),
        TableColumn::int(
            "n_after",
            cells
                .iter()
                .zip(&expected)
                .map(|(c, &x)| c.n as i64 + x as i64)
                .collect(),
        ),
    ]);
    write_table(path, &cols)
}
