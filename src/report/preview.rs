//! PNG previews of a site: hillshaded DEM with a hypsometric tint, the land-cover map with its
//! legend and shares, and the recorded tracks over the hillshade.

use crate::config::LegendEntry;
use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::terrain::Gradient;
use plotters::prelude::*;
use std::path::Path;

fn tint(t: f64) -> (f64, f64, f64) {
    // Valley green → brown → grey-white at the top.
    let stops = [
        (0.0, (0.45, 0.62, 0.38)),
        (0.45, (0.62, 0.58, 0.38)),
        (0.75, (0.62, 0.5, 0.4)),
        (1.0, (0.93, 0.93, 0.93)),
    ];
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let f = ((t - a) / (b - a)).clamp(0.0, 1.0);
            return (
                ca.0 + f * (cb.0 - ca.0),
                ca.1 + f * (cb.1 - ca.1),
                ca.2 + f * (cb.2 - ca.2),
            );
        }
    }
    stops[stops.len() - 1].1
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

const TRACK_COLOURS: [RGBColor; 8] = [
    RGBColor(230, 25, 75),
    RGBColor(255, 140, 0),
    RGBColor(0, 130, 200),
    RGBColor(0, 200, 220),
    RGBColor(145, 30, 180),
    RGBColor(240, 50, 230),
    RGBColor(20, 20, 20),
    RGBColor(120, 120, 120),
];

/// A site's rasters in memory, row-major on one grid.
pub struct SiteRasters<'a> {
    /// The grid of both rasters.
    pub grid: crate::grid::GridSpec,
    /// Elevations [m].
    pub dem: &'a [f32],
    /// Land-cover codes.
    pub land_cover: &'a [u8],
}

/// Writes `hillshade.png`, `land_cover.png` and `tracks.png` into `dir`: one figure each,
/// sharing the hillshade and the side panel's width.
pub fn site_previews(
    dir: &Path,
    site: &SiteRasters,
    grad: &Gradient,
    legend: &[LegendEntry],
    tracks: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    super::register_fonts();
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    let shade: Vec<f64> = (0..cols * rows)
        .map(|i| crate::terrain::hillshade(grad, i))
        .collect();
    hillshade_png(&dir.join("hillshade.png"), site, &shade)?;
    land_cover_png(&dir.join("land_cover.png"), site, &shade, legend)?;
    tracks_png(&dir.join("tracks.png"), site, &shade, tracks)
}

/// The side panel beside each map [px].
const PANEL_PX: u32 = 330;

/// The hillshaded DEM with a hypsometric tint and its colour bar.
fn hillshade_png(path: &Path, site: &SiteRasters, shade: &[f64]) -> Result<()> {
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    let (zmin, zmax) = site
        .dem
        .iter()
        .fold((f32::MAX, f32::MIN), |a, &z| (a.0.min(z), a.1.max(z)));
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (cols as u32 + PANEL_PX, rows as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        for r in 0..rows {
            for c in 0..cols {
                let i = r * cols + c;
                let t = ((site.dem[i] - zmin) / (zmax - zmin).max(1.0)) as f64;
                let (cr, cg, cb) = tint(t);
                let s = 0.35 + 0.75 * shade[i];
                let px = |v: f64| ((v * s).clamp(0.0, 1.0) * 255.0) as u8;
                root.draw_pixel((c as i32, r as i32), &RGBColor(px(cr), px(cg), px(cb)))
                    .map_err(|e| err(path, e))?;
            }
        }
        let x0 = cols as i32 + 20;
        let title = ("sans-serif", 22).into_font();
        root.draw_text("Simulated DEM", &title.color(&BLACK), (x0, 20))
            .map_err(|e| err(path, e))?;
        let body = ("sans-serif", 16).into_font();
        root.draw_text("hillshade, sun from NW", &body.color(&BLACK), (x0, 50))
            .map_err(|e| err(path, e))?;
        // Colour bar.
        for k in 0..400 {
            let t = 1.0 - k as f64 / 399.0;
            let (cr, cg, cb) = tint(t);
            root.draw(&Rectangle::new(
                [(x0, 90 + k), (x0 + 30, 91 + k)],
                RGBColor((cr * 255.0) as u8, (cg * 255.0) as u8, (cb * 255.0) as u8).filled(),
            ))
            .map_err(|e| err(path, e))?;
        }
        for k in 0..=4 {
            let z = zmax as f64 - (zmax - zmin) as f64 * k as f64 / 4.0;
            root.draw_text(
                &format!("{z:.0} m"),
                &body.color(&BLACK),
                (x0 + 40, 84 + k * 100),
            )
            .map_err(|e| err(path, e))?;
        }
        scale_bar(&root, x0, 540, (500.0 / site.grid.cell_m) as i32, &body)
            .map_err(|e| err(path, e))?;
        root.draw_text(
            &format!("EPSG:{}, {} m cells", site.grid.epsg, site.grid.cell_m),
            &body.color(&BLACK),
            (x0, 590),
        )
        .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    pending.commit()
}

/// The land-cover map over the hillshade with its legend and each class's share.
fn land_cover_png(
    path: &Path,
    site: &SiteRasters,
    shade: &[f64],
    legend: &[LegendEntry],
) -> Result<()> {
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (cols as u32 + PANEL_PX, rows as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let mut lut = [(0u8, 0u8, 0u8); 256];
        for l in legend {
            lut[l.code as usize] = l.rgb().unwrap_or((0, 0, 0));
        }
        for r in 0..rows {
            for c in 0..cols {
                let i = r * cols + c;
                let (cr, cg, cb) = lut[site.land_cover[i] as usize];
                let s = 0.8 + 0.3 * shade[i];
                let px = |v: u8| ((v as f64 * s).clamp(0.0, 255.0)) as u8;
                root.draw_pixel((c as i32, r as i32), &RGBColor(px(cr), px(cg), px(cb)))
                    .map_err(|e| err(path, e))?;
            }
        }
        let x0 = cols as i32 + 20;
        let title = ("sans-serif", 22).into_font();
        root.draw_text("Land cover", &title.color(&BLACK), (x0, 20))
            .map_err(|e| err(path, e))?;
        let body = ("sans-serif", 15).into_font();
        let n = site.land_cover.len() as f64;
        for (k, l) in legend.iter().enumerate() {
            let y = 60 + 26 * k as i32;
            let (cr, cg, cb) = l.rgb().unwrap_or((0, 0, 0));
            root.draw(&Rectangle::new(
                [(x0, y), (x0 + 20, y + 18)],
                RGBColor(cr, cg, cb).filled(),
            ))
            .map_err(|e| err(path, e))?;
            let share = site.land_cover.iter().filter(|&&c| c == l.code).count() as f64 / n * 100.0;
            let label = format!(
                "{:<3} {} {:.1} %{}",
                l.abbr,
                l.name,
                share,
                if l.blocked { " (blocked)" } else { "" }
            );
            root.draw_text(&label, &body.color(&BLACK), (x0 + 28, y + 2))
                .map_err(|e| err(path, e))?;
        }
        scale_bar(&root, x0, 540, (500.0 / site.grid.cell_m) as i32, &body)
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    pending.commit()
}

/// The recorded tracks over the grey hillshade, one colour each.
fn tracks_png(
    path: &Path,
    site: &SiteRasters,
    shade: &[f64],
    tracks: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (cols as u32 + PANEL_PX, rows as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        for r in 0..rows {
            for c in 0..cols {
                let g = (60.0 + 180.0 * shade[r * cols + c]) as u8;
                root.draw_pixel((c as i32, r as i32), &RGBColor(g, g, g))
                    .map_err(|e| err(path, e))?;
            }
        }
        let to_px = |(u, v): (f64, f64)| {
            (
                (u / site.grid.cell_m) as i32,
                (rows as f64 - v / site.grid.cell_m) as i32,
            )
        };
        let x0 = cols as i32 + 20;
        let title = ("sans-serif", 22).into_font();
        root.draw_text("Recorded tracks", &title.color(&BLACK), (x0, 20))
            .map_err(|e| err(path, e))?;
        let body = ("sans-serif", 15).into_font();
        for (k, (label, pts)) in tracks.iter().enumerate() {
            let colour = TRACK_COLOURS[k % TRACK_COLOURS.len()];
            let px: Vec<(i32, i32)> = pts.iter().map(|&p| to_px(p)).collect();
            root.draw(&PathElement::new(px, colour.stroke_width(2)))
                .map_err(|e| err(path, e))?;
            let y = 60 + 24 * k as i32;
            root.draw(&Rectangle::new(
                [(x0, y + 6), (x0 + 24, y + 10)],
                colour.filled(),
            ))
            .map_err(|e| err(path, e))?;
            root.draw_text(label, &body.color(&BLACK), (x0 + 32, y))
                .map_err(|e| err(path, e))?;
        }
        scale_bar(&root, x0, 540, (500.0 / site.grid.cell_m) as i32, &body)
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    pending.commit()
}

fn scale_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    x: i32,
    y: i32,
    len: i32,
    font: &FontDesc,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.draw(&Rectangle::new([(x, y), (x + len, y + 6)], BLACK.filled()))?;
    root.draw_text("500 m", &font.color(&BLACK), (x, y + 12))?;
    root.draw_text("N ↑", &font.color(&BLACK), (x + len + 20, y - 6))
}
