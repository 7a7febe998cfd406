//! QGIS styles (`.qml`) beside the maps, so a map opens in QGIS coloured like its preview: the
//! display band on the preview's green → yellow → red ramp over costs 0–1, never-driven values
//! violet, impassable ones near black, nodata transparent (QGIS loads `<name>.qml` beside
//! `<name>.tif` by itself).

use crate::error::Result;
use std::path::Path;

/// One colour stop: value, label, `#rrggbb`.
type Stop = (f64, &'static str, &'static str);

/// The preview's colours (`report::table_png::cost_colour`) at costs 0, 0.25, 0.5, 0.75, 1.
const COST_STOPS: [(f64, &str); 5] = [
    (0.0, "#28d232"),
    (0.25, "#93d232"),
    (0.5, "#ffd232"),
    (0.75, "#ff8732"),
    (1.0, "#ff3c32"),
];
/// `report::table_png::UNKNOWN_COLOUR`.
const UNKNOWN: &str = "#966ebe";
/// `report::table_png::IMPASSABLE_COLOUR`.
const IMPASSABLE: &str = "#2d2d37";

/// The style of a Float32 map (layout `locomap-layers-3`) showing band `band` (1-based, the
/// display band): costs on the ramp, [1.5, 2) unknown, [2, 3) impassable.
pub(crate) fn float_map_style(band: usize) -> String {
    let mut stops: Vec<Stop> = COST_STOPS
        .iter()
        .map(|&(v, c)| (v, cost_label(v), c))
        .collect();
    stops.extend([
        (1.4999, "", COST_STOPS[4].1),
        (1.5, "never driven (unknown)", UNKNOWN),
        (1.9999, "", UNKNOWN),
        (2.0, "impassable", IMPASSABLE),
        (3.0, "", IMPASSABLE),
    ]);
    style(band, &stops, 3.0)
}

/// The style of the UInt8 copy: codes 0–253 (cost × 253) on the ramp, 254 impassable or
/// unknown, 255 nodata.
pub(crate) fn uint8_map_style(band: usize) -> String {
    let mut stops: Vec<Stop> = COST_STOPS
        .iter()
        .map(|&(v, c)| ((v * 253.0).round(), cost_label(v), c))
        .collect();
    stops.extend([
        (253.5, "", COST_STOPS[4].1),
        (254.0, "impassable or unknown", IMPASSABLE),
    ]);
    style(band, &stops, 254.0)
}

fn cost_label(v: f64) -> &'static str {
    match v {
        0.0 => "cost 0",
        0.5 => "cost 0.5",
        1.0 => "cost 1",
        _ => "",
    }
}

fn style(band: usize, stops: &[Stop], max: f64) -> String {
    let items: String = stops
        .iter()
        .map(|(v, label, c)| {
            format!(
                "          <item value=\"{v}\" label=\"{label}\" color=\"{c}\" alpha=\"255\"/>\n"
            )
        })
        .collect();
    format!(
        "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>
<qgis version=\"3.28\" styleCategories=\"Symbology\">
  <pipe>
    <rasterrenderer type=\"singlebandpseudocolor\" band=\"{band}\" opacity=\"1\" alphaBand=\"-1\" classificationMin=\"0\" classificationMax=\"{max}\" nodataColor=\"\">
      <rastershader>
        <colorrampshader colorRampType=\"INTERPOLATED\" classificationMode=\"1\" clip=\"1\" minimumValue=\"0\" maximumValue=\"{max}\">
{items}        </colorrampshader>
      </rastershader>
    </rasterrenderer>
    <brightnesscontrast brightness=\"0\" contrast=\"0\"/>
  </pipe>
</qgis>
"
    )
}

/// Writes `style` as the QGIS style of `map` (`<map stem>.qml` beside it).
pub(crate) fn write_style(map: &Path, style: &str) -> Result<()> {
    crate::io::write_atomic(&map.with_extension("qml"), style.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ramp's stops are the preview's colours (`cost_colour`) at those costs.
    #[test]
    fn stops_are_the_preview_colours() {
        for (v, hex) in COST_STOPS {
            let c = crate::report::table_png::cost_colour(v);
            assert_eq!(
                format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2),
                hex,
                "cost {v}"
            );
        }
        let u = crate::report::table_png::UNKNOWN_COLOUR;
        assert_eq!(format!("#{:02x}{:02x}{:02x}", u.0, u.1, u.2), UNKNOWN);
        let i = crate::report::table_png::IMPASSABLE_COLOUR;
        assert_eq!(format!("#{:02x}{:02x}{:02x}", i.0, i.1, i.2), IMPASSABLE);
        let s = float_map_style(9);
        assert!(s.contains("band=\"9\"") && s.contains("value=\"2\" label=\"impassable\""));
    }
}
