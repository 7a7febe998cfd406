//! Figures and reports. Only this module draws; the bundled DejaVu Sans font (assets/fonts,
//! with its licence) makes figures identical on every machine, with no system fonts needed.

pub mod blocking_png;
pub mod corridor_png;
pub mod costmap_png;
pub mod coverage_png;
mod doc;
pub mod figures;
pub mod html;
pub mod models_png;
mod paper_compare;
mod paper_section;
pub mod preview;
pub mod routes_png;
mod survey_section;
pub mod table_png;
pub mod validation_png;
pub mod velocity_png;

use std::sync::Once;

static FONT: Once = Once::new();

/// Registers the bundled font as "sans-serif" for plotters (once per process).
pub(crate) fn register_fonts() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes);
    });
}

/// A figure that could not be drawn: an I/O error (exit 4: the disk is full, the folder is
/// read-only) when the drawing backend failed writing the file, otherwise a drawing error.
pub(crate) fn drawing_error(path: &std::path::Path, e: impl std::fmt::Display) -> crate::Error {
    let msg = e.to_string();
    if msg.contains("os error") || msg.contains("IoError") {
        crate::Error::io(
            path,
            std::io::Error::other(format!("drawing failed: {msg}")),
        )
    } else {
        crate::Error::Invalid(format!("{}: drawing failed: {msg}", path.display()))
    }
}

/// Re-encodes a PNG that plotters wrote (fast deflate, one filter) with adaptive filters and
/// the default deflate level, before it is moved into place: figures shrink 3–6×, the report
/// with them. (The best level saves another 3–4 % at 3.7× the time: 0.76 s instead of 0.21 s
/// for a map preview, half of `locomap map` on the demo.)
pub(crate) fn compress_png(
    path: &std::path::Path,
    shown_as: &std::path::Path,
) -> crate::Result<()> {
    use crate::Error;
    let bad =
        |e: &dyn std::fmt::Display| Error::Invalid(format!("{}: PNG: {e}", shown_as.display()));
    let file = std::fs::File::open(path).map_err(|e| Error::io(shown_as, e))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| bad(&e))?;
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).map_err(|e| bad(&e))?;
    let mut out = Vec::with_capacity(pixels.len() / 4);
    {
        let mut enc = png::Encoder::new(&mut out, info.width, info.height);
        enc.set_color(info.color_type);
        enc.set_depth(info.bit_depth);
        enc.set_compression(png::Compression::Default);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut w = enc.write_header().map_err(|e| bad(&e))?;
        w.write_image_data(&pixels[..info.buffer_size()])
            .map_err(|e| bad(&e))?;
    }
    std::fs::write(path, out).map_err(|e| Error::io(shown_as, e))
}

/// A scale bar at (x, y) for a map drawn at `px_m` metres per pixel: the longest round length
/// (100 m … 5 km) up to 180 pixels, labelled in `font_px`.
pub(crate) fn draw_scale_bar(
    root: &plotters::drawing::DrawingArea<
        plotters::backend::BitMapBackend<'_>,
        plotters::coord::Shift,
    >,
    (x, y): (i32, i32),
    px_m: f64,
    font_px: u32,
    path: &std::path::Path,
) -> crate::Result<()> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| {
        crate::Error::Invalid(format!("{}: drawing failed: {e}", path.display()))
    };
    let bar_m = [100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0]
        .into_iter()
        .rev()
        .find(|m| m / px_m <= 180.0)
        .unwrap_or(100.0);
    let len = (bar_m / px_m) as i32;
    root.draw(&Rectangle::new([(x, y), (x + len, y + 6)], BLACK.filled()))
        .map_err(|e| err(&e))?;
    root.draw_text(
        &format!("{bar_m:.0} m"),
        &("sans-serif", font_px).into_font().color(&BLACK),
        (x, y + 14),
    )
    .map_err(|e| err(&e))
}

/// Start and goal marked at pixel positions: a black ring each, labelled.
pub(crate) fn draw_ends(
    root: &plotters::drawing::DrawingArea<
        plotters::backend::BitMapBackend<'_>,
        plotters::coord::Shift,
    >,
    start: (i32, i32),
    goal: (i32, i32),
    path: &std::path::Path,
) -> crate::Result<()> {
    use plotters::prelude::*;
    for ((x, y), label) in [(start, "start"), (goal, "goal")] {
        root.draw(&Circle::new((x, y), 6, BLACK.stroke_width(2)))
            .map_err(|e| drawing_error(path, e))?;
        root.draw_text(
            label,
            &("sans-serif", 16).into_font().color(&BLACK),
            (x + 9, y - 8),
        )
        .map_err(|e| drawing_error(path, e))?;
    }
    Ok(())
}

/// A vertical colour bar of costs 1 (top) to 0 (bottom) at (x, y), `len` pixels tall, labelled
/// every quarter; `pale` mixes the colours with white as the route figures do.
pub(crate) fn draw_cost_bar(
    root: &plotters::drawing::DrawingArea<
        plotters::backend::BitMapBackend<'_>,
        plotters::coord::Shift,
    >,
    (x, y): (i32, i32),
    len: i32,
    pale: bool,
    path: &std::path::Path,
) -> crate::Result<()> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| {
        crate::Error::Invalid(format!("{}: drawing failed: {e}", path.display()))
    };
    let body = ("sans-serif", 14).into_font();
    for k in 0..len {
        let c = table_png::cost_colour(1.0 - k as f64 / (len - 1) as f64);
        let m = |v: u8| {
            if pale {
                (v as f64 * 0.45 + 255.0 * 0.55) as u8
            } else {
                v
            }
        };
        root.draw(&Rectangle::new(
            [(x, y + k), (x + 24, y + k + 1)],
            RGBColor(m(c.0), m(c.1), m(c.2)).filled(),
        ))
        .map_err(|e| err(&e))?;
    }
    for k in 0..=4 {
        root.draw_text(
            &format!("{:.2}", 1.0 - k as f64 / 4.0),
            &body.color(&BLACK),
            (x + 32, y - 6 + k * (len - 1) / 4),
        )
        .map_err(|e| err(&e))?;
    }
    Ok(())
}
