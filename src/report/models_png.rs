//! `models.png`: the correctness ratio R of every cost model as the drives are added in time
//! order (the benchmark paper's Figs. 2–5), each model's leave-one-class-out MAE and final R in
//! the legend.

use crate::error::{Error, Result};
use crate::io::PendingFile;
use crate::models::benchmark::Benchmark;
use plotters::prelude::*;
use std::path::Path;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    super::drawing_error(path, e)
}

/// A colour per model, in benchmark order.
const COLOURS: [RGBColor; 7] = [
    RGBColor(90, 90, 90),
    RGBColor(30, 90, 200),
    RGBColor(200, 40, 40),
    RGBColor(30, 150, 60),
    RGBColor(150, 60, 170),
    RGBColor(220, 130, 0),
    RGBColor(0, 150, 160),
];

/// Draws R over driving time for every model of `b`.
pub(crate) fn write_models_png(path: &Path, platform: &str, b: &Benchmark) -> Result<()> {
    super::register_fonts();
    let pending = PendingFile::new(path)?;
    {
        let root = BitMapBackend::new(pending.path(), (760, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let t_max = b
            .over_time
            .last()
            .map(|o| o.minutes)
            .unwrap_or(1.0)
            .max(1.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{platform}: R over the measured classes as the drives are added"),
                ("sans-serif", 17),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t_max * 1.02, 0.0..1.02)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("driving time learned from [min]")
            .y_desc("R (within 2σ of the class's reference GP)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(path, e))?;
        for (j, s) in b.scores.iter().enumerate() {
            let colour = COLOURS[j % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    b.over_time.iter().map(|o| (o.minutes, o.r[j])),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(path, e))?
                .label(format!(
                    "{}: held-out classes MAE {:.3}, R {:.2}",
                    s.model, s.mae, s.correctness_ratio
                ))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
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
