//! Figures and reports. Only this module draws; the bundled DejaVu Sans font (assets/fonts,
//! with its licence) makes figures identical on every machine, with no system fonts needed.

pub mod costmap_png;
pub mod preview;
pub mod routes_png;
pub mod table_png;
pub mod validation_png;
pub mod velocity_png;

use std::sync::Once;

static FONT: Once = Once::new();

/// Registers the bundled font as "sans-serif" for plotters (once per process).
pub fn register_fonts() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes);
    });
}
