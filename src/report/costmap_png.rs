//! The cost map preview: the `max_uphill` display band in green → red over a hillshade,
//! impassable near black, never-driven (unknown) violet, nodata white, with a colour bar and a
//! scale bar (the paper's Fig. 6).

use crate::costmap::Preview;
use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::report::table_png::{IMPASSABLE_COLOUR, UNKNOWN_COLOUR, map_value_colour};
use plotters::prelude::*;
use std::path::Path;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// Draws the decimated display band of [`Preview`] (nodata white) with its colour and scale bars.
pub fn write_costmap_png(path: &Path, preview: &Preview, platform: &str) -> Result<()> {
    let (cells, w, h, px_m) = (
        &preview.cells[..],
        preview.cols,
        preview.rows,
        preview.cell_m,
    );
    super::register_fonts();
    let panel = 240;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), ((w + panel) as u32, h.max(420) as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        for r in 0..h {
            for c in 0..w {
                let (cost, shade) = cells[r * w + c];
                if cost.is_nan() {
                    continue;
                }
                let base = map_value_colour(cost);
                let s = 0.55 + 0.6 * shade as f64;
                let m = |v: u8| ((v as f64 * s).clamp(0.0, 255.0)) as u8;
                root.draw_pixel(
                    (c as i32, r as i32),
                    &RGBColor(m(base.0), m(base.1), m(base.2)),
                )
                .map_err(|e| err(path, e))?;
            }
        }
        let x = w as i32 + 20;
        let title = ("sans-serif", 20).into_font();
        let body = ("sans-serif", 14).into_font();
        root.draw_text(
            &format!("Cost map: {platform}"),
            &title.color(&BLACK),
            (x, 16),
        )
        .map_err(|e| err(path, e))?;
        root.draw_text(
            "max cost over uphill headings",
            &body.color(&BLACK),
            (x, 46),
        )
        .map_err(|e| err(path, e))?;
        super::draw_cost_bar(&root, (x, 74), 200, false, path)?;
        for (k, (colour, label)) in [
            (IMPASSABLE_COLOUR, "impassable"),
            (UNKNOWN_COLOUR, "never driven (unknown)"),
        ]
        .into_iter()
        .enumerate()
        {
            let y = 294 + 24 * k as i32;
            root.draw(&Rectangle::new([(x, y), (x + 24, y + 16)], colour.filled()))
                .map_err(|e| err(path, e))?;
            root.draw_text(label, &body.color(&BLACK), (x + 32, y))
                .map_err(|e| err(path, e))?;
        }
        super::draw_scale_bar(&root, (x, 360), px_m, 14, path)?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
