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

/// The panel's title and the line under it, at column `x`.
fn draw_titles(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    x: i32,
    title: &str,
    subtitle: &str,
    path: &Path,
) -> Result<()> {
    let t = ("sans-serif", 20).into_font();
    let body = ("sans-serif", 14).into_font();
    root.draw_text(title, &t.color(&BLACK), (x, 16))
        .map_err(|e| err(path, e))?;
    root.draw_text(subtitle, &body.color(&BLACK), (x, 46))
        .map_err(|e| err(path, e))?;
    Ok(())
}

/// Draws every preview cell that has data in `colour(cell index)`, darkened or lightened by
/// its hillshade.
fn draw_shaded(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    preview: &Preview,
    path: &Path,
    colour: impl Fn(usize) -> (u8, u8, u8),
) -> Result<()> {
    let w = preview.cols;
    for r in 0..preview.rows {
        for c in 0..w {
            let (cost, shade) = preview.cells[r * w + c];
            if cost.is_nan() {
                continue;
            }
            let base = colour(r * w + c);
            let s = 0.55 + 0.6 * shade as f64;
            let m = |v: u8| ((v as f64 * s).clamp(0.0, 255.0)) as u8;
            root.draw_pixel(
                (c as i32, r as i32),
                &RGBColor(m(base.0), m(base.1), m(base.2)),
            )
            .map_err(|e| err(path, e))?;
        }
    }
    Ok(())
}

/// Draws the decimated display band of [`Preview`] (nodata white) with its colour and scale bars.
pub(crate) fn write_costmap_png(path: &Path, preview: &Preview, platform: &str) -> Result<()> {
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
        draw_shaded(&root, preview, path, |i| {
            let c = map_value_colour(cells[i].0);
            (c.0, c.1, c.2)
        })?;
        let x = w as i32 + 20;
        let body = ("sans-serif", 14).into_font();
        draw_titles(
            &root,
            x,
            &format!("Cost map: {platform}"),
            "max cost over uphill headings",
            path,
        )?;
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

/// The largest sd the confidence figure's ramp shows (larger ones take its darkest colour), so
/// the figures of several platforms compare.
pub(crate) const SD_RAMP_MAX: f32 = 0.2;

/// The confidence ramp: pale yellow (sure) to dark purple (unsure), t in [0, 1].
fn sd_colour(t: f64) -> (u8, u8, u8) {
    let stops = [
        (0.0, (255.0, 247.0, 188.0)),
        (0.35, (254.0, 178.0, 76.0)),
        (0.7, (197.0, 27.0, 138.0)),
        (1.0, (73.0, 0.0, 106.0)),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let u = (t - a) / (b - a);
            let mix = |x: f64, y: f64| (x + u * (y - x)) as u8;
            return (mix(ca.0, cb.0), mix(ca.1, cb.1), mix(ca.2, cb.2));
        }
    }
    (73, 0, 106)
}

/// `<map>_sd.png`: the map's confidence layer (`cost_sd`) over the hillshade, next to the cost
/// map in the report: how sure the table is of each cell's cost.
pub(crate) fn write_confidence_png(path: &Path, preview: &Preview, platform: &str) -> Result<()> {
    let (w, h, px_m) = (preview.cols, preview.rows, preview.cell_m);
    super::register_fonts();
    let panel = 240;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), ((w + panel) as u32, h.max(420) as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        draw_shaded(&root, preview, path, |i| {
            let sd = preview.sd.get(i).copied().unwrap_or(f32::NAN);
            if sd.is_nan() {
                (200, 200, 200)
            } else {
                sd_colour((sd / SD_RAMP_MAX) as f64)
            }
        })?;
        let x = w as i32 + 20;
        let body = ("sans-serif", 14).into_font();
        draw_titles(
            &root,
            x,
            &format!("Confidence: {platform}"),
            "sd of the cost (largest heading)",
            path,
        )?;
        let (y0, len) = (74, 200);
        for k in 0..len {
            let c = sd_colour(1.0 - k as f64 / (len - 1) as f64);
            root.draw(&Rectangle::new(
                [(x, y0 + k), (x + 24, y0 + k + 1)],
                RGBColor(c.0, c.1, c.2).filled(),
            ))
            .map_err(|e| err(path, e))?;
        }
        for k in 0..=4 {
            let v = SD_RAMP_MAX as f64 * (1.0 - k as f64 / 4.0);
            let label = if k == 0 {
                format!("≥ {v:.2}")
            } else {
                format!("{v:.2}")
            };
            root.draw_text(
                &label,
                &body.color(&BLACK),
                (x + 32, y0 - 6 + k * (len - 1) / 4),
            )
            .map_err(|e| err(path, e))?;
        }
        let y = 294;
        root.draw(&Rectangle::new(
            [(x, y), (x + 24, y + 16)],
            RGBColor(200, 200, 200).filled(),
        ))
        .map_err(|e| err(path, e))?;
        root.draw_text("no sd (blocked, marked)", &body.color(&BLACK), (x + 32, y))
            .map_err(|e| err(path, e))?;
        super::draw_scale_bar(&root, (x, 360), px_m, 14, path)?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}

/// Where the confidence figure of a map preview goes: `<preview stem>_sd.png` beside it.
pub(crate) fn confidence_path(preview: &Path) -> std::path::PathBuf {
    let stem = preview
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    preview.with_file_name(format!("{stem}_sd.png"))
}
