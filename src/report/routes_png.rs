//! Routes on the cost map (the paper's Figs. 9–10): the mean cost over the heading layers in
//! green → red, cropped to the routes' extent, the planned route in black and the expert paths
//! in colours, with a legend and a scale bar.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::plan::LayeredMap;
use crate::report::table_png::{IMPASSABLE_COLOUR, cost_colour, pale};
use plotters::prelude::*;
use std::path::Path;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

const COLOURS: [RGBColor; 5] = [
    RGBColor(0, 90, 255),
    RGBColor(230, 0, 200),
    RGBColor(0, 190, 220),
    RGBColor(140, 60, 0),
    RGBColor(120, 120, 120),
];

/// Draws `lines` (name, map-CRS vertices; the first is the planned route) over the map.
pub(crate) fn write_routes_png(
    path: &Path,
    map: &LayeredMap,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    draw_routes(path, map, title, lines, None)
}

/// The survey figure: the route (`lines[0]`) over the map with its target stretches drawn
/// thick in magenta and named once in the legend as `label`.
pub(crate) fn write_survey_png(
    path: &Path,
    map: &LayeredMap,
    title: &str,
    route: &[(f64, f64)],
    stretches: &[Vec<(f64, f64)>],
    label: &str,
) -> Result<()> {
    draw_routes(
        path,
        map,
        title,
        &[("survey route".to_string(), route.to_vec())],
        Some((label, stretches)),
    )
}

/// Marked stretches, drawn over the lines.
const MARKED: RGBColor = RGBColor(220, 0, 160);

/// Stretches drawn thick over the lines, and their one legend label.
type Marked<'a> = (&'a str, &'a [Vec<(f64, f64)>]);

/// Long: one figure drawn top to bottom (background, paths, legend, colour and scale bars); splitting it would scatter its layout.
fn draw_routes(
    path: &Path,
    map: &LayeredMap,
    title: &str,
    lines: &[(String, Vec<(f64, f64)>)],
    marked: Option<Marked>,
) -> Result<()> {
    super::register_fonts();
    let legend_rows = lines.len() + marked.is_some() as usize;
    let g = map.grid;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, l) in lines {
        for &(x, y) in l {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let pad = 0.08 * (x1 - x0).max(y1 - y0).max(50.0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let side = 800.0;
    let scale = side / (x1 - x0).max(y1 - y0);
    let (w, h) = (((x1 - x0) * scale) as u32, ((y1 - y0) * scale) as u32);
    let panel = 250u32;
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(
            pending.path(),
            (
                w + panel,
                h.max(96 + 22 * legend_rows as u32 + 44 + 24 + 130 + 30),
            ),
        )
        .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        for py in 0..h {
            for px in 0..w {
                let (x, y) = (
                    x0 + (px as f64 + 0.5) / scale,
                    y1 - (py as f64 + 0.5) / scale,
                );
                let Some((c, r)) = g.cell_of(x, y) else {
                    continue;
                };
                let i = r * g.cols + c;
                let all: Vec<f32> = (0..map.headings).map(|k| map.cost(k, i)).collect();
                let vals: Vec<f32> = all.iter().copied().filter(|v| v.is_finite()).collect();
                let base = if !vals.is_empty() {
                    cost_colour((vals.iter().sum::<f32>() / vals.len() as f32) as f64)
                } else if all.contains(&f32::INFINITY) {
                    IMPASSABLE_COLOUR
                } else {
                    continue;
                };
                root.draw_pixel((px as i32, py as i32), &pale(base))
                    .map_err(|e| err(path, e))?;
            }
        }
        let to_px = |&(x, y): &(f64, f64)| (((x - x0) * scale) as i32, ((y1 - y) * scale) as i32);
        for (k, (_, l)) in lines.iter().enumerate().rev() {
            let colour = if k == 0 {
                BLACK
            } else {
                COLOURS[(k - 1) % COLOURS.len()]
            };
            let width = if k == 0 { 3 } else { 2 };
            root.draw(&PathElement::new(
                l.iter().map(to_px).collect::<Vec<_>>(),
                colour.stroke_width(width),
            ))
            .map_err(|e| err(path, e))?;
        }
        if let Some((_, stretches)) = marked {
            for l in stretches {
                root.draw(&PathElement::new(
                    l.iter().map(to_px).collect::<Vec<_>>(),
                    MARKED.stroke_width(6),
                ))
                .map_err(|e| err(path, e))?;
            }
        }
        let x = w as i32 + 16;
        let body = ("sans-serif", 14).into_font();
        // Title on up to two lines ("platform: route").
        let (t1, t2) = title.split_once(": ").unwrap_or((title, ""));
        root.draw_text(t1, &("sans-serif", 18).into_font().color(&BLACK), (x, 10))
            .map_err(|e| err(path, e))?;
        root.draw_text(t2, &body.color(&BLACK), (x, 32))
            .map_err(|e| err(path, e))?;
        root.draw_text("mean cost over headings", &body.color(&BLACK), (x, 50))
            .map_err(|e| err(path, e))?;
        for (k, (name, _)) in lines.iter().enumerate() {
            let colour = if k == 0 {
                BLACK
            } else {
                COLOURS[(k - 1) % COLOURS.len()]
            };
            let y = 76 + 22 * k as i32;
            root.draw(&PathElement::new(
                vec![(x, y + 7), (x + 26, y + 7)],
                colour.stroke_width(3),
            ))
            .map_err(|e| err(path, e))?;
            root.draw_text(name, &body.color(&BLACK), (x + 34, y))
                .map_err(|e| err(path, e))?;
        }
        if let Some((label, _)) = marked {
            let y = 76 + 22 * lines.len() as i32;
            root.draw(&PathElement::new(
                vec![(x, y + 7), (x + 26, y + 7)],
                MARKED.stroke_width(6),
            ))
            .map_err(|e| err(path, e))?;
            root.draw_text(label, &body.color(&BLACK), (x + 34, y))
                .map_err(|e| err(path, e))?;
        }
        let bar_m = [50.0, 100.0, 200.0, 500.0]
            .into_iter()
            .rev()
            .find(|m| m * scale <= 180.0)
            .unwrap_or(50.0);
        let y = 96 + 22 * legend_rows as i32;
        root.draw(&Rectangle::new(
            [(x, y), (x + (bar_m * scale) as i32, y + 6)],
            BLACK.filled(),
        ))
        .map_err(|e| err(path, e))?;
        root.draw_text(&format!("{bar_m:.0} m"), &body.color(&BLACK), (x, y + 12))
            .map_err(|e| err(path, e))?;
        let y = y + 44;
        root.draw_text("cost (background)", &body.color(&BLACK), (x, y))
            .map_err(|e| err(path, e))?;
        super::draw_cost_bar(&root, (x, y + 24), 120, true, path)?;
        let y = y + 24 + 120 + 12;
        root.draw(&Rectangle::new(
            [(x, y), (x + 24, y + 14)],
            pale(IMPASSABLE_COLOUR).filled(),
        ))
        .map_err(|e| err(path, e))?;
        root.draw_text("impassable", &body.color(&BLACK), (x + 32, y))
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
