//! What a run produced, as data: the numbers of the end-of-run table, `summary.json` and the
//! report. Filled by `run`, read by `report` and the CLI (so neither imports the other).

use crate::table::CostTable;
use serde::Serialize;
use std::path::PathBuf;

/// What a run produced, per platform: the numbers of the end-of-run table, the report and
/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// The run config.
    pub config: PathBuf,
    /// Where the map, routes and report went.
    pub output_dir: PathBuf,
    /// Where the cost tables went.
    pub cost_tables_dir: PathBuf,
    /// The HTML report.
    pub report_html: PathBuf,
    /// The Markdown report.
    pub report_md: PathBuf,
    /// One entry per platform, in config order.
    pub platforms: Vec<PlatformSummary>,
}

/// One platform's results.
#[derive(Debug, Clone, Serialize)]
pub struct PlatformSummary {
    /// Platform name.
    pub name: String,
    /// The method its table was built by (`locomap` or `paper`).
    pub method: String,
    /// Samples before cleaning, kept ones, and the dropped ones by reason.
    pub samples: usize,
    /// Samples kept after every cleaning rule.
    pub kept: usize,
    /// Dropped samples by reason.
    pub dropped: Vec<Count>,
    /// Table cells by provenance (measured, interpolated, ..., blocked).
    pub classes: Vec<Count>,
    /// Validation on held-out segments.
    pub validation: ValidationSummary,
    /// The layered map.
    pub map: MapSummary,
    /// One entry per route.
    pub routes: Vec<RouteSummary>,
    /// Recovery error against the simulator's truth, when the run config names one.
    pub truth: Option<TruthSummary>,
    /// Where this platform's files are (final places).
    pub table_dir: PathBuf,
    /// Final folder of the map and routes.
    pub output_dir: PathBuf,
    /// What the readers warned about (a bag's stamps far from its receive times, a velocity
    /// topic left out), per recording; absent when there is nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// A count with its name.
#[derive(Debug, Clone, Serialize)]
pub struct Count {
    /// What was counted (a drop reason, a provenance).
    pub what: String,
    /// How many.
    pub n: usize,
}

/// Counts with a name, the zero ones left out.
pub fn counts<T: AsRef<str>>(v: impl IntoIterator<Item = (T, usize)>) -> Vec<Count> {
    v.into_iter()
        .filter(|(_, n)| *n > 0)
        .map(|(w, n)| Count {
            what: w.as_ref().to_string(),
            n,
        })
        .collect()
}

/// A table's cells by provenance (measured, interpolated, …), the empty ones left out.
pub fn provenance_counts(table: &CostTable) -> Vec<Count> {
    counts(
        table
            .provenance_counts()
            .into_iter()
            .map(|(p, n)| (p.as_str(), n)),
    )
}

/// "gap 142, intervention 229", or "none".
pub fn join_counts(counts: &[Count]) -> String {
    if counts.is_empty() {
        return "none".into();
    }
    counts
        .iter()
        .map(|c| format!("{} {}", c.what, c.n))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A platform's validation.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationSummary {
    /// Held-out segments of the primary split.
    pub segments: usize,
    /// Combined error of the published table in the paper's definition (length-weighted mean of
    /// the segment errors, Table 7 "All samples combined"), relative to C_p [%].
    pub error_vs_predicted_pct: f64,
    /// The same relative to C_a (Eq. 10) [%].
    pub error_vs_actual_pct: f64,
    /// |ΣC_a − ΣC_p| / ΣC_p [%]: the ratio of summed costs, where errors cancel (an extra).
    pub sums_error_vs_predicted_pct: f64,
    /// Segments whose actual and predicted costs are 1 throughout (0 % trivially).
    pub segments_both_cost_1: usize,
    /// Repeated hold-outs: how many, mean and sd of the error vs C_p [%].
    pub repeats: usize,
    /// Mean over the hold-outs of the combined error vs C_p (paper's definition) [%].
    pub repeat_mean_pct: f64,
    /// Sample sd over the hold-outs of the error vs C_p [%].
    pub repeat_sd_pct: f64,
    /// Segment descriptions no stretch of the drive matched.
    pub unmatched: Vec<String>,
}

/// A platform's layered map.
#[derive(Debug, Clone, Serialize)]
pub struct MapSummary {
    /// Heading layers.
    pub headings: usize,
    /// Columns.
    pub cols: usize,
    /// Rows.
    pub rows: usize,
    /// Cells without data.
    pub nodata_cells: usize,
    /// Mean of the max_uphill display band where it is a cost.
    pub mean_max_uphill: f64,
    /// Cell-headings (of cells with data) that are impassable [%].
    pub impassable_pct: f64,
    /// Cell-headings (of cells with data) whose class was never driven and that the map marks
    /// unknown [%].
    pub unknown_pct: f64,
}

/// One route of a platform.
#[derive(Debug, Clone, Serialize)]
pub struct RouteSummary {
    /// Route name.
    pub name: String,
    /// Planned route, or why there is none.
    pub planned: Option<PlannedRoute>,
    /// Why there is no planned route.
    pub problem: Option<String>,
    /// The experts' rows (Tables 8–9).
    pub experts: Vec<ExpertRow>,
}

/// A planned route.
#[derive(Debug, Clone, Serialize)]
pub struct PlannedRoute {
    /// Length [m].
    pub length_m: f64,
    /// Cost on the map (Σ C d).
    pub cost: f64,
    /// Nodes A* expanded.
    pub expanded: usize,
}

/// One expert path against the planned route.
#[derive(Debug, Clone, Serialize)]
pub struct ExpertRow {
    /// Expert file stem.
    pub name: String,
    /// Length [m].
    pub length_m: f64,
    /// Cost on the map (Σ C d).
    pub cost: f64,
    /// Discrete Fréchet distance to the planned route [m].
    pub frechet_m: f64,
    /// |C_expert − C_planned| / C_planned [%].
    pub ape_pct: f64,
}

/// The table against the simulator's truth.
#[derive(Debug, Clone, Serialize)]
pub struct TruthSummary {
    /// Mean absolute cost error over the measured classes.
    pub measured_mae: f64,
    /// Measured classes compared.
    pub measured_n: usize,
    /// Mean absolute cost error over the filled classes.
    pub filled_mae: f64,
    /// Filled classes compared.
    pub filled_n: usize,
}

/// A platform's summary plus what the report draws from memory.
pub struct PlatformRun {
    /// The numbers.
    pub summary: PlatformSummary,
    /// The table, for the report's Table 6.
    pub table: CostTable,
}

/// The end-of-run table for the terminal: one block per platform.
pub fn summary_table(s: &RunSummary) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    for p in &s.platforms {
        let _ = writeln!(o, "{} (method {})", p.name, p.method);
        let _ = writeln!(
            o,
            "  samples      {} kept of {} (dropped: {})",
            p.kept,
            p.samples,
            join_counts(&p.dropped)
        );
        let _ = writeln!(o, "  classes      {}", join_counts(&p.classes));
        for w in &p.warnings {
            let _ = writeln!(o, "  warning      {w}");
        }
        let v = &p.validation;
        if v.segments == 0 {
            let _ = writeln!(
                o,
                "  validation   no stretch of the drive matched a segment description"
            );
        } else {
            let _ = writeln!(
                o,
                "  validation   {:.1} % of C_p on {} segment{}{}; {} hold-outs {:.1} ± {:.1} %",
                v.error_vs_predicted_pct,
                v.segments,
                if v.segments == 1 { "" } else { "s" },
                match v.segments_both_cost_1 {
                    0 => String::new(),
                    k => format!(" ({k} at cost 1 throughout)"),
                },
                v.repeats,
                v.repeat_mean_pct,
                v.repeat_sd_pct
            );
        }
        if let Some(t) = &p.truth {
            let _ = writeln!(
                o,
                "  vs truth     MAE {:.3} over {} measured classes, {:.3} over {} filled",
                t.measured_mae, t.measured_n, t.filled_mae, t.filled_n
            );
        }
        for r in &p.routes {
            match &r.planned {
                Some(pl) => {
                    let _ = writeln!(
                        o,
                        "  route        {}: {:.0} m, cost {:.1}",
                        r.name, pl.length_m, pl.cost
                    );
                    for e in &r.experts {
                        let _ = writeln!(
                            o,
                            "    {:<10} {:>6.0} m  cost {:>7.1}  Fréchet {:>6.1} m  APE {:>6.1} %",
                            e.name, e.length_m, e.cost, e.frechet_m, e.ape_pct
                        );
                    }
                }
                None => {
                    let _ = writeln!(
                        o,
                        "  route        {}: {}",
                        r.name,
                        r.problem.as_deref().unwrap_or("")
                    );
                }
            }
        }
    }
    let _ = writeln!(o, "report: {}", s.report_html.display());
    o
}
