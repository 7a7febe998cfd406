//! `<route>_blocked.png`: why `plan` found no route: the enclosed side (pale green), the rest of
//! the passable map (light grey), nodata (white), and the blocking front coloured by what blocks
//! it (impassable near black, never driven violet, nodata orange, over the threshold dark red),
//! start and goal marked; the front's classes with their shares in the legend.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use plotters::prelude::*;
use std::path::Path;

/// What blocks a front cell-heading (its colour in the figure).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum BlockKind {
    /// Impassable (a reserved value, or +∞).
    Impassable,
    /// Never driven.
    Unknown,
    /// Nodata.
    Nodata,
    /// A cost at or above `--impassable`.
    Threshold,
}

/// Colour of a blocking kind.
pub(crate) fn block_colour(k: BlockKind) -> RGBColor {
    match k {
        BlockKind::Impassable => super::table_png::IMPASSABLE_COLOUR,
        BlockKind::Unknown => super::table_png::UNKNOWN_COLOUR,
        BlockKind::Nodata => RGBColor(240, 140, 30),
        BlockKind::Threshold => RGBColor(150, 20, 30),
    }
}

/// What to draw.
pub(crate) struct BlockingFigure<'a> {
    /// Grid size (cols, rows) and cell size [m].
    pub size: (usize, usize, f64),
    /// Per cell: 0 nodata, 1 passable, 2 inside the enclosure.
    pub base: &'a [u8],
    /// The front cells and what blocks each.
    pub front: &'a [(usize, BlockKind)],
    /// Start and goal cells.
    pub ends: (usize, usize),
    /// Title line and legend lines (label, kind, share %).
    pub title: &'a str,
    /// The front's classes.
    pub legend: &'a [(String, BlockKind, f64)],
}

/// Draws the figure (≤ 700 px on the long side of the map, the legend below it, so it reads at
/// the report's figure width).
///
/// Long: one figure drawn top to bottom (map, front, legend, scale bar); splitting it would scatter its layout.
pub(crate) fn write_blocking_png(path: &Path, f: &BlockingFigure) -> Result<()> {
    super::register_fonts();
    let (cols, rows, cell_m) = f.size;
    let stride = cols.max(rows).div_ceil(700).max(1);
    let (w, h) = (cols.div_ceil(stride), rows.div_ceil(stride));
    let err = |e: &dyn std::fmt::Display| -> Error { super::drawing_error(path, e) };
    let mut px = vec![RGBColor(255, 255, 255); w * h];
    for r in 0..rows {
        for c in 0..cols {
            let colour = match f.base[r * cols + c] {
                2 => RGBColor(200, 230, 190),
                1 => RGBColor(225, 225, 225),
                _ => continue,
            };
            // A pixel shows its block's most telling cell: inside beats passable.
            let p = &mut px[(r / stride) * w + c / stride];
            if *p != RGBColor(200, 230, 190) {
                *p = colour;
            }
        }
    }
    // The front drawn 2 px wide so one-cell walls show at any stride.
    let mut front_px: Vec<Option<BlockKind>> = vec![None; w * h];
    for &(cell, kind) in f.front {
        let (c, r) = ((cell % cols) / stride, (cell / cols) / stride);
        front_px[r * w + c] = Some(front_px[r * w + c].map_or(kind, |k| k.min(kind)));
    }
    let legend_h = 230 + 24 * f.legend.len().min(11) as u32;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (w.max(700) as u32, h as u32 + legend_h))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        for r in 0..h {
            for c in 0..w {
                root.draw_pixel((c as i32, r as i32), &px[r * w + c])
                    .map_err(|e| err(&e))?;
            }
        }
        for r in 0..h {
            for c in 0..w {
                if let Some(k) = front_px[r * w + c] {
                    root.draw(&Rectangle::new(
                        [(c as i32, r as i32), (c as i32 + 1, r as i32 + 1)],
                        block_colour(k).filled(),
                    ))
                    .map_err(|e| err(&e))?;
                }
            }
        }
        let pt = |i: usize| (((i % cols) / stride) as i32, ((i / cols) / stride) as i32);
        super::draw_ends(&root, pt(f.ends.0), pt(f.ends.1), path)?;
        let (x, top) = (16, h as i32 + 12);
        let body = ("sans-serif", 16).into_font();
        root.draw_text(
            "No route",
            &("sans-serif", 22).into_font().color(&BLACK),
            (x, top),
        )
        .map_err(|e| err(&e))?;
        for (k, line) in f.title.split('\n').enumerate() {
            root.draw_text(line, &body.color(&BLACK), (x, top + 30 + 20 * k as i32))
                .map_err(|e| err(&e))?;
        }
        let mut y = top + 78;
        for (label, kind, share) in f.legend.iter().take(10) {
            root.draw(&Rectangle::new(
                [(x, y), (x + 20, y + 14)],
                block_colour(*kind).filled(),
            ))
            .map_err(|e| err(&e))?;
            root.draw_text(
                &format!("{share:.0} %  {label}"),
                &body.color(&BLACK),
                (x + 28, y),
            )
            .map_err(|e| err(&e))?;
            y += 24;
        }
        if f.legend.len() > 10 {
            root.draw_text(
                &format!("… and {} more classes", f.legend.len() - 10),
                &body.color(&BLACK),
                (x, y),
            )
            .map_err(|e| err(&e))?;
            y += 24;
        }
        let areas = [
            (RGBColor(200, 230, 190), "the enclosed side"),
            (RGBColor(225, 225, 225), "passable beyond it"),
            (
                WHITE,
                "impassable or never driven in every heading, or nodata",
            ),
        ];
        for (k, (colour, label)) in areas.into_iter().enumerate() {
            let yy = y + 8 + 22 * k as i32;
            root.draw(&Rectangle::new(
                [(x, yy), (x + 20, yy + 14)],
                colour.filled(),
            ))
            .map_err(|e| err(&e))?;
            root.draw(&Rectangle::new(
                [(x, yy), (x + 20, yy + 14)],
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
            root.draw_text(label, &body.color(&BLACK), (x + 28, yy))
                .map_err(|e| err(&e))?;
        }
        super::draw_scale_bar(&root, (x, y + 90), cell_m * stride as f64, 14, path)?;
        root.present().map_err(|e| err(&e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
