//! `corridor --png`: the corridor's cells coloured by how much dearer the best route through
//! them is than the optimum (green 0 → red at the slack), the rest of the passable map light
//! grey, impassable white, the optimal route black, start and goal marked; legend below.

use crate::error::Result;
use crate::io::PendingFile;
use crate::report::table_png::cost_colour;
use plotters::prelude::*;
use std::path::Path;

/// What to draw.
pub(crate) struct CorridorFigure<'a> {
    /// Grid size (cols, rows) and cell size [m].
    pub size: (usize, usize, f64),
    /// Per cell the excess ((F + B) / optimum − 1), NaN outside the corridor.
    pub excess: &'a [f32],
    /// Per cell whether it can be entered at all.
    pub passable: &'a [bool],
    /// The optimal route's cells.
    pub route: &'a [usize],
    /// The slack (top of the colour ramp).
    pub slack: f64,
    /// Title line.
    pub title: &'a str,
}

/// Draws the figure (≤ 700 px on the long side of the map).
pub(crate) fn write_corridor_png(path: &Path, f: &CorridorFigure) -> Result<()> {
    super::register_fonts();
    let (cols, rows, cell_m) = f.size;
    let stride = cols.max(rows).div_ceil(700).max(1);
    let (w, h) = (cols.div_ceil(stride), rows.div_ceil(stride));
    let err = |e: &dyn std::fmt::Display| super::drawing_error(path, e);
    // Per pixel the smallest excess of its cells, else grey if any cell is passable.
    let mut best = vec![f32::NAN; w * h];
    let mut any = vec![false; w * h];
    for i in 0..cols * rows {
        let p = ((i / cols) / stride) * w + (i % cols) / stride;
        any[p] |= f.passable[i];
        let e = f.excess[i];
        if !e.is_nan() && (best[p].is_nan() || e < best[p]) {
            best[p] = e;
        }
    }
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (w.max(600) as u32, h as u32 + 150))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        for p in 0..w * h {
            let colour = if !best[p].is_nan() {
                cost_colour(best[p] as f64 / f.slack.max(1e-9))
            } else if any[p] {
                RGBColor(225, 225, 225)
            } else {
                continue;
            };
            root.draw_pixel(((p % w) as i32, (p / w) as i32), &colour)
                .map_err(|e| err(&e))?;
        }
        let pt = |i: usize| (((i % cols) / stride) as i32, ((i / cols) / stride) as i32);
        root.draw(&PathElement::new(
            f.route.iter().map(|&i| pt(i)).collect::<Vec<_>>(),
            BLACK.stroke_width(2),
        ))
        .map_err(|e| err(&e))?;
        let (start, goal) = (f.route[0], *f.route.last().unwrap_or(&0));
        super::draw_ends(&root, pt(start), pt(goal), path)?;
        let (x, top) = (16, h as i32 + 10);
        let body = ("sans-serif", 16).into_font();
        root.draw_text(f.title, &body.color(&BLACK), (x, top))
            .map_err(|e| err(&e))?;
        // Colour ramp of the excess, 0 … slack.
        for k in 0..200 {
            let c = cost_colour(k as f64 / 199.0);
            root.draw(&Rectangle::new(
                [(x + k, top + 30), (x + k + 1, top + 46)],
                c.filled(),
            ))
            .map_err(|e| err(&e))?;
        }
        root.draw_text(
            &format!("0 … {:.0} % dearer than the optimum", f.slack * 100.0),
            &body.color(&BLACK),
            (x + 210, top + 30),
        )
        .map_err(|e| err(&e))?;
        root.draw_text(
            "black: the optimal route",
            &body.color(&BLACK),
            (x, top + 56),
        )
        .map_err(|e| err(&e))?;
        super::draw_scale_bar(&root, (x, top + 86), cell_m * stride as f64, 14, path)?;
        root.present().map_err(|e| err(&e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
