//! `coverage.png`: on what each cell's cost rests (the weakest basis over its headings):
//! measured green, filled yellow, unknown red, marked not traversable dark, blocked land cover
//! grey, nodata white; the share of the map per basis in the legend, and a scale bar.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::survey::{Basis, Coverage};
use plotters::prelude::*;
use std::path::Path;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// Colour of a basis in the coverage figures.
pub(crate) fn basis_colour(b: Basis) -> RGBColor {
    match b {
        Basis::Blocked => RGBColor(175, 175, 180),
        Basis::Measured => RGBColor(40, 150, 80),
        Basis::Marked => RGBColor(70, 50, 80),
        Basis::Filled => RGBColor(240, 200, 60),
        Basis::Unknown => RGBColor(215, 50, 40),
    }
}

/// Draws the coverage preview with its legend.
pub(crate) fn write_coverage_png(path: &Path, cov: &Coverage) -> Result<()> {
    super::register_fonts();
    let (w, h, px_m) = cov.preview_size;
    let panel = 330;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), ((w + panel) as u32, h.max(400) as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        for r in 0..h {
            for c in 0..w {
                let v = cov.preview[r * w + c];
                if let Some(&b) = Basis::ALL.iter().find(|b| b.code() == v) {
                    root.draw_pixel((c as i32, r as i32), &basis_colour(b))
                        .map_err(|e| err(path, e))?;
                }
            }
        }
        let x = w as i32 + 20;
        let title = ("sans-serif", 22).into_font();
        let body = ("sans-serif", 16).into_font();
        root.draw_text(
            &format!("Coverage: {}", cov.platform),
            &title.color(&BLACK),
            (x, 16),
        )
        .map_err(|e| err(path, e))?;
        root.draw_text(
            "what each cell's cost rests on",
            &body.color(&BLACK),
            (x, 46),
        )
        .map_err(|e| err(path, e))?;
        root.draw_text(
            "(the weakest of its headings)",
            &body.color(&BLACK),
            (x, 64),
        )
        .map_err(|e| err(path, e))?;
        let labels = [
            (Basis::Measured, "measured"),
            (Basis::Filled, "filled (interpolated)"),
            (Basis::Unknown, "unknown (never driven)"),
            (Basis::Marked, "not traversable (marked)"),
            (Basis::Blocked, "blocked land cover"),
        ];
        for (k, (b, label)) in labels.into_iter().enumerate() {
            let y = 96 + 26 * k as i32;
            root.draw(&Rectangle::new(
                [(x, y), (x + 24, y + 16)],
                basis_colour(b).filled(),
            ))
            .map_err(|e| err(path, e))?;
            root.draw_text(
                &format!("{label}: {:.1} %", cov.pct(b)),
                &body.color(&BLACK),
                (x + 32, y),
            )
            .map_err(|e| err(path, e))?;
        }
        root.draw_text(
            "% of the map's cell-headings",
            &body.color(&BLACK),
            (x, 96 + 26 * 5 + 4),
        )
        .map_err(|e| err(path, e))?;
        super::draw_scale_bar(&root, (x, 280), px_m, 16, path)?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
