//! `validation_<k>.png`: actual against predicted cost along one held-out segment (the paper's
//! Figs. 7–8), with both integrated costs and errors in the title.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::validate::SegmentScore;
use plotters::prelude::*;
use std::path::Path;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// Draws one segment's cost profile.
pub(crate) fn write_segment_png(path: &Path, platform: &str, s: &SegmentScore) -> Result<()> {
    super::register_fonts();
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let len = s.profile.last().map(|p| p.along_m).unwrap_or(1.0).max(1.0);
        let caption = format!(
            "{platform}: {} — C_a {:.2}, C_p {:.2}, |ΔC|/C_p {:.1} %",
            s.description,
            s.actual,
            s.predicted,
            100.0 * s.error_vs_predicted()
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..len, 0.0..1.05)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("distance along the segment [m]")
            .y_desc("cost")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(path, e))?;
        let actual = RGBColor(200, 40, 40);
        let predicted = RGBColor(30, 90, 200);
        chart
            .draw_series(LineSeries::new(
                s.profile.iter().map(|p| (p.along_m, p.actual)),
                actual.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?
            .label("actual (sample's own features)")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], actual.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                s.profile.iter().map(|p| (p.along_m, p.predicted)),
                predicted.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?
            .label("predicted (cost table)")
            .legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], predicted.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    super::compress_png(pending.path(), path)?;
    pending.commit()
}
