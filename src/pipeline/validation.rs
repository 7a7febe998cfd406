//! Validation of a platform's table on its held-out segments and repeated hold-outs, and its
//! files (validation.csv, validation_repeats.csv).

use super::*;

/// The primary split's segment scores and the repeated hold-outs.
pub struct Validation {
    /// The primary split's segment scores.
    pub scores: Vec<crate::validate::SegmentScore>,
    /// Descriptions no stretch of the drive satisfied (primary split).
    pub unmatched: Vec<String>,
    /// One entry per hold-out; the first is the primary split.
    pub repeats: Vec<RepeatScore>,
}

/// One hold-out of the repeated validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepeatScore {
    /// Seed of the segment selection.
    pub seed: u64,
    /// Segments found.
    pub segments: usize,
    /// Combined error relative to C_a (fraction; the paper's length-weighted mean).
    pub error_vs_actual: f64,
    /// Combined error relative to C_p (fraction).
    pub error_vs_predicted: f64,
    /// Ratio of summed costs relative to C_p (fraction; an extra, not the paper's).
    pub sums_error_vs_predicted: f64,
}

/// Scores the published table on its hold-out, then repeats the hold-out with R seeds;
/// `tick` is called once per hold-out scored (for progress bars).
pub fn validate_platform(
    t: &PlatformTable,
    site: &crate::config::SiteConfig,
    tick: &(dyn Fn() + Sync),
) -> Result<Validation> {
    use crate::validate::*;
    use rayon::prelude::*;
    let cfg = &t.data.platform.validation;
    let scores = score(&t.samples, &t.holdout, &t.table, cfg);
    let c = combined(&scores);
    let mut repeats = vec![RepeatScore {
        seed: cfg.seed,
        segments: scores.len(),
        error_vs_actual: c.vs_actual,
        error_vs_predicted: c.vs_predicted,
        sums_error_vs_predicted: c.sums_vs_predicted,
    }];
    tick();
    let more: Vec<Result<RepeatScore>> = (1..cfg.repeats.max(1) as u64)
        .into_par_iter()
        .map(|r| {
            let seed = cfg.seed.wrapping_add(r);
            let h = select_segments(
                &t.data.samples,
                cfg,
                site,
                t.data.platform.window.period_s,
                seed,
            );
            let mut samples = t.data.samples.clone();
            hold_out(&mut samples, &h);
            let (_, table) = table_from_samples(&samples, &t.data, site)?;
            let s = score(&samples, &h, &table, cfg);
            let c = combined(&s);
            tick();
            Ok(RepeatScore {
                seed,
                segments: s.len(),
                error_vs_actual: c.vs_actual,
                error_vs_predicted: c.vs_predicted,
                sums_error_vs_predicted: c.sums_vs_predicted,
            })
        })
        .collect();
    for r in more {
        repeats.push(r?);
    }
    Ok(Validation {
        scores,
        unmatched: t
            .holdout
            .unmatched
            .iter()
            .map(|&k| cfg.segments[k].description.clone())
            .collect(),
        repeats,
    })
}

/// Writes `validation.csv` (one row per segment, the paper's combined row, then the
/// descriptions no stretch matched) and `validation_repeats.csv` (the figures are `report`'s).
pub(crate) fn write_validation_files(dir: &Path, v: &Validation) -> Result<()> {
    write_table(&dir.join("validation.csv"), &validation_columns(v))?;
    let pct = |x: f64| 100.0 * x;
    let r = &v.repeats;
    write_table(
        &dir.join("validation_repeats.csv"),
        &[
            TableColumn::int("repeat", (0..r.len() as i64).collect()),
            TableColumn::int("seed", r.iter().map(|x| x.seed as i64).collect()),
            TableColumn::int("segments", r.iter().map(|x| x.segments as i64).collect()),
            TableColumn::f64(
                "error_vs_actual_pct",
                r.iter().map(|x| pct(x.error_vs_actual)).collect(),
                2,
            ),
            TableColumn::f64(
                "error_vs_predicted_pct",
                r.iter().map(|x| pct(x.error_vs_predicted)).collect(),
                2,
            ),
            TableColumn::f64(
                "sums_error_vs_predicted_pct",
                r.iter().map(|x| pct(x.sums_error_vs_predicted)).collect(),
                2,
            ),
        ],
    )
}

/// The columns of `validation.csv` (the report's Table 7 takes the same): one row per
/// segment, the paper's combined row, then the descriptions no stretch matched.
///
/// Long: the rows and then the columns of one file, documented in docs/formats.md in this order.
pub(crate) fn validation_columns(v: &Validation) -> Vec<TableColumn> {
    let pct = |x: f64| 100.0 * x;
    let nan = f64::NAN;
    let mut rows: Vec<ValidationRow> = v
        .scores
        .iter()
        .map(|s| ValidationRow {
            description: s.description.clone(),
            samples: s.n as i64,
            length_m: s.length_m,
            actual: s.actual,
            predicted: s.predicted,
            vs_actual_pct: pct(s.error_vs_actual()),
            vs_predicted_pct: pct(s.error_vs_predicted()),
            sums_vs_actual_pct: nan,
            sums_vs_predicted_pct: nan,
            both_cost_1: s.both_cost_1() as i64,
        })
        .collect();
    let c = crate::validate::combined(&v.scores);
    rows.push(ValidationRow {
        description: "all segments combined (length-weighted mean, paper Table 7)".into(),
        samples: v.scores.iter().map(|s| s.n as i64).sum(),
        length_m: v.scores.iter().map(|s| s.length_m).sum(),
        actual: v.scores.iter().map(|s| s.actual).sum(),
        predicted: v.scores.iter().map(|s| s.predicted).sum(),
        vs_actual_pct: pct(c.vs_actual),
        vs_predicted_pct: pct(c.vs_predicted),
        sums_vs_actual_pct: pct(c.sums_vs_actual),
        sums_vs_predicted_pct: pct(c.sums_vs_predicted),
        both_cost_1: c.both_cost_1 as i64,
    });
    for u in &v.unmatched {
        rows.push(ValidationRow {
            description: format!("{u} (no stretch matched)"),
            samples: 0,
            length_m: nan,
            actual: nan,
            predicted: nan,
            vs_actual_pct: nan,
            vs_predicted_pct: nan,
            sums_vs_actual_pct: nan,
            sums_vs_predicted_pct: nan,
            both_cost_1: 0,
        });
    }
    let f = |get: fn(&ValidationRow) -> f64| rows.iter().map(get).collect::<Vec<f64>>();
    let i = |get: fn(&ValidationRow) -> i64| rows.iter().map(get).collect::<Vec<i64>>();
    vec![
        TableColumn::text(
            "description",
            rows.iter().map(|r| r.description.clone()).collect(),
        ),
        TableColumn::int("samples", i(|r| r.samples)),
        TableColumn::f64("length_m", f(|r| r.length_m), 1),
        TableColumn::f64("cost_actual", f(|r| r.actual), 3),
        TableColumn::f64("cost_predicted", f(|r| r.predicted), 3),
        TableColumn::f64("error_vs_actual_pct", f(|r| r.vs_actual_pct), 2),
        TableColumn::f64("error_vs_predicted_pct", f(|r| r.vs_predicted_pct), 2),
        TableColumn::f64("sums_error_vs_actual_pct", f(|r| r.sums_vs_actual_pct), 2),
        TableColumn::f64(
            "sums_error_vs_predicted_pct",
            f(|r| r.sums_vs_predicted_pct),
            2,
        ),
        TableColumn::int("both_cost_1", i(|r| r.both_cost_1)),
    ]
}

/// One row of `validation.csv`.
struct ValidationRow {
    description: String,
    samples: i64,
    length_m: f64,
    actual: f64,
    predicted: f64,
    vs_actual_pct: f64,
    vs_predicted_pct: f64,
    sums_vs_actual_pct: f64,
    sums_vs_predicted_pct: f64,
    both_cost_1: i64,
}
