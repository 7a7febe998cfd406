//! `cost_table.png`: the paper's Table 6 as a coloured grid (green = 0 → red = 1). Measured
//! cells are solid; filled cells are paler with a letter (i interpolated, e extrapolated,
//! f fallback); blocked land covers are grey (B), attempted-but-not-traversable cells dark (NT).

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::table::io::marker;
use crate::table::{CostTable, Provenance};
use plotters::prelude::*;
use std::path::Path;

/// Green → yellow → red for a cost in [0, 1].
pub fn cost_colour(c: f64) -> RGBColor {
    let c = c.clamp(0.0, 1.0);
    let (r, g) = if c < 0.5 {
        (2.0 * c, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - c))
    };
    RGBColor((40.0 + 215.0 * r) as u8, (60.0 + 150.0 * g) as u8, 50)
}

/// Colour of a layered-map value: a cost on the green → red ramp, never driven (the map layout's
/// unknown values) violet, impassable (and +∞, the planner's impassable) near black.
pub fn map_value_colour(v: f32) -> RGBColor {
    if matches!(
        crate::costmap::reserved(v),
        Some((crate::costmap::Reserved::Unknown, _))
    ) {
        UNKNOWN_COLOUR
    } else if v > 1.0 {
        IMPASSABLE_COLOUR
    } else {
        cost_colour(v as f64)
    }
}

/// See [`map_value_colour`].
pub const UNKNOWN_COLOUR: RGBColor = RGBColor(150, 110, 190);
/// See [`map_value_colour`].
pub const IMPASSABLE_COLOUR: RGBColor = RGBColor(45, 45, 55);

/// `c` mixed 45 : 55 with white (filled cells, map backgrounds under routes).
pub(crate) fn pale(c: RGBColor) -> RGBColor {
    let m = |v: u8| (v as f64 * 0.45 + 255.0 * 0.55) as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// Draws the table into a PNG.
///
/// Long: one figure drawn top to bottom; splitting it would scatter its layout.
pub(crate) fn write_cost_table_png(path: &Path, table: &CostTable) -> Result<()> {
    super::register_fonts();
    let (cw, ch) = (64i32, 40i32);
    let (left, top) = (150i32, 70i32);
    let ncol = table.land_covers.len() as i32;
    let nrow = table.slope_classes.len() as i32;
    let width = (left + ncol * cw + 30) as u32;
    let height = (top + nrow * ch + 110) as u32;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let title = ("sans-serif", 20).into_font();
        let body = ("sans-serif", 14).into_font();
        let small = ("sans-serif", 11).into_font();
        root.draw_text(
            &format!("Cost table: {}", table.platform),
            &title.color(&BLACK),
            (10, 12),
        )
        .map_err(|e| err(path, e))?;
        root.draw_text("slope class [deg]", &small.color(&BLACK), (10, top - 18))
            .map_err(|e| err(path, e))?;
        for (j, lc) in table.land_covers.iter().enumerate() {
            let x = left + j as i32 * cw;
            root.draw_text(&lc.abbr, &body.color(&BLACK), (x + cw / 2 - 10, top - 22))
                .map_err(|e| err(path, e))?;
        }
        for (row, (k, &c)) in table.slope_classes.iter().enumerate().rev().enumerate() {
            let y = top + row as i32 * ch;
            let label = format!(
                "{c:+} [{}, {})",
                table.slope_edges_deg[k],
                table.slope_edges_deg[k + 1]
            );
            root.draw_text(&label, &body.color(&BLACK), (10, y + ch / 2 - 8))
                .map_err(|e| err(path, e))?;
            for (j, lc) in table.land_covers.iter().enumerate() {
                let x = left + j as i32 * cw;
                let Some(cell) = table.cell(lc.code, c) else {
                    continue;
                };
                let (fill, text, colour) = match cell.provenance {
                    Provenance::Blocked => (RGBColor(170, 170, 170), "B".to_string(), BLACK),
                    Provenance::NotTraversable => (RGBColor(90, 20, 20), "NT".to_string(), WHITE),
                    Provenance::OverLimit => (RGBColor(90, 20, 20), "L".to_string(), WHITE),
                    Provenance::Measured => {
                        (cost_colour(cell.cost), format!("{:.2}", cell.cost), BLACK)
                    }
                    Provenance::Saturated => (
                        cost_colour(cell.cost),
                        format!("{:.2}{}", cell.cost, marker(Provenance::Saturated)),
                        BLACK,
                    ),
                    p => (
                        pale(cost_colour(cell.cost)),
                        format!("{:.2}{}", cell.cost, marker(p)),
                        RGBColor(60, 60, 60),
                    ),
                };
                root.draw(&Rectangle::new(
                    [(x, y), (x + cw - 2, y + ch - 2)],
                    fill.filled(),
                ))
                .map_err(|e| err(path, e))?;
                root.draw_text(&text, &body.color(&colour), (x + 8, y + ch / 2 - 8))
                    .map_err(|e| err(path, e))?;
            }
        }
        let y = top + nrow * ch + 16;
        let legend = "solid: measured (≥ ε samples; s: F ≥ 1 capped, drivable at 1);  pale + i / e / f: interpolated / extrapolated / fallback (never driven)";
        root.draw_text(legend, &small.color(&BLACK), (10, y))
            .map_err(|e| err(path, e))?;
        root.draw_text(
            "impassable on the map: B blocked land cover, NT attempted but not traversable, L over a safety limit ρ; f unless map.unknown gives a cost",
            &small.color(&BLACK),
            (10, y + 18),
        )
        .map_err(|e| err(path, e))?;
        for k in 0..=200 {
            let c = k as f64 / 200.0;
            root.draw(&Rectangle::new(
                [(10 + k, y + 44), (11 + k, y + 60)],
                cost_colour(c).filled(),
            ))
            .map_err(|e| err(path, e))?;
        }
        root.draw_text("0", &small.color(&BLACK), (6, y + 64))
            .map_err(|e| err(path, e))?;
        root.draw_text("cost 1", &small.color(&BLACK), (196, y + 64))
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
