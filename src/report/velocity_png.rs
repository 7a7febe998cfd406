//! `velocity.png`: the paper's Fig. 5, the GNSS track coloured by speed (kept samples), with
//! dropped samples in grey, a colour bar and a scale bar.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::sample::Sample;
use plotters::prelude::*;
use std::path::Path;

/// Blue (slow) → green → yellow → red (fast) for t ∈ [0, 1].
fn ramp(t: f64) -> RGBColor {
    let stops = [
        (0.0, (40, 60, 200)),
        (0.35, (30, 170, 90)),
        (0.7, (240, 200, 30)),
        (1.0, (210, 30, 30)),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if t <= b {
            let f = (t - a) / (b - a);
            let m = |x: i32, y: i32| (x as f64 + f * (y - x) as f64) as u8;
            return RGBColor(m(ca.0, cb.0), m(ca.1, cb.1), m(ca.2, cb.2));
        }
    }
    RGBColor(210, 30, 30)
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// Draws the samples' track coloured by speed; `title` names the platform or recording.
///
/// Long: one figure drawn top to bottom; splitting it would scatter its layout.
pub(crate) fn write_velocity_png(
    path: &Path,
    samples: &[Sample],
    title: &str,
    epsg: u32,
) -> Result<()> {
    super::register_fonts();
    let pts: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.x.is_finite() && s.y.is_finite())
        .collect();
    if pts.is_empty() {
        return Err(Error::NoResult(format!(
            "{}: no samples to draw",
            path.display()
        )));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in &pts {
        x0 = x0.min(s.x);
        x1 = x1.max(s.x);
        y0 = y0.min(s.y);
        y1 = y1.max(s.y);
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(10.0);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let side = 800.0;
    let scale = side / (x1 - x0).max(y1 - y0);
    let (w, h) = (((x1 - x0) * scale) as i32, ((y1 - y0) * scale) as i32);
    let panel = 230;
    let vmax = pts
        .iter()
        .filter(|s| s.kept())
        .map(|s| s.speed_mps())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(0.1);
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), ((w + panel) as u32, (h.max(420)) as u32))
            .into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let px = |s: &Sample| (((s.x - x0) * scale) as i32, ((y1 - s.y) * scale) as i32);
        for s in pts.iter().filter(|s| !s.kept()) {
            root.draw(&Circle::new(px(s), 2, RGBColor(190, 190, 190).filled()))
                .map_err(|e| err(path, e))?;
        }
        for s in pts.iter().filter(|s| s.kept()) {
            root.draw(&Circle::new(px(s), 3, ramp(s.speed_mps() / vmax).filled()))
                .map_err(|e| err(path, e))?;
        }
        let x = w + 20;
        let title_font = ("sans-serif", 20).into_font();
        let body = ("sans-serif", 14).into_font();
        root.draw_text(title, &title_font.color(&BLACK), (x, 16))
            .map_err(|e| err(path, e))?;
        root.draw_text("speed over ground [m/s]", &body.color(&BLACK), (x, 48))
            .map_err(|e| err(path, e))?;
        for k in 0..240 {
            let t = 1.0 - k as f64 / 239.0;
            root.draw(&Rectangle::new(
                [(x, 76 + k), (x + 24, 77 + k)],
                ramp(t).filled(),
            ))
            .map_err(|e| err(path, e))?;
        }
        for k in 0..=4 {
            let v = vmax * (1.0 - k as f64 / 4.0);
            root.draw_text(
                &format!("{v:.2}"),
                &body.color(&BLACK),
                (x + 32, 70 + k * 60),
            )
            .map_err(|e| err(path, e))?;
        }
        root.draw(&Circle::new(
            (x + 8, 340),
            3,
            RGBColor(190, 190, 190).filled(),
        ))
        .map_err(|e| err(path, e))?;
        root.draw_text("dropped sample", &body.color(&BLACK), (x + 20, 332))
            .map_err(|e| err(path, e))?;
        let bar_m = [50.0, 100.0, 200.0, 500.0, 1000.0]
            .into_iter()
            .rev()
            .find(|m| m * scale <= 180.0)
            .unwrap_or(50.0);
        let len = (bar_m * scale) as i32;
        root.draw(&Rectangle::new([(x, 370), (x + len, 376)], BLACK.filled()))
            .map_err(|e| err(path, e))?;
        root.draw_text(
            &format!("{bar_m:.0} m   EPSG:{epsg}"),
            &body.color(&BLACK),
            (x, 384),
        )
        .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
