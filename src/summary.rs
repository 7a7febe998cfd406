//! What a run produced, as data: the numbers of the end-of-run table, `summary.json` and the
//! report. Filled by `run`, read by `report` and the CLI (so neither imports the other).

use crate::io::table::TableColumn;
use crate::table::CostTable;
use serde::Serialize;
use std::path::PathBuf;

/// What a run produced, per platform: the numbers of the end-of-run table, the report and
/// `summary.json`.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
    /// When this run closed a survey loop: the run before and the surveys driven since.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survey_loop: Option<SurveyLoop>,
    /// Whether the run wrote the report (not `run --platform`, which leaves it to `run
    /// --report-only`).
    #[serde(skip)]
    pub report_written: bool,
}

/// A survey loop: the run before the surveys, and what each survey did.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct SurveyLoop {
    /// The run the surveys were planned from.
    pub before: Box<RunSummary>,
    /// One entry per platform surveyed.
    pub surveys: Vec<SurveyRecord>,
}

/// One platform's survey: the plan and the drive.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct SurveyRecord {
    /// Platform name.
    pub platform: String,
    /// Why it was surveyed.
    pub reason: String,
    /// Planned length and budget [m].
    pub length_m: f64,
    /// The budget [m].
    pub budget_m: f64,
    /// Target classes, and how many the route drives.
    pub targets: usize,
    /// Targets the route drives.
    pub targets_driven: usize,
    /// Share of the targets' map weight driven [%].
    pub weight_driven_pct: f64,
    /// Length driven [m] (detours included) and attempts marked on the drive.
    pub drive_m: f64,
    /// Attempts marked.
    pub attempts: usize,
    /// The route (GeoJSON), its expected samples per class (CSV) and its figure (PNG).
    pub route_file: PathBuf,
    /// See `route_file`.
    pub classes_csv: PathBuf,
    /// See `route_file`.
    pub figure: PathBuf,
}

/// One platform's results.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
    /// On what the map's costs rest (`coverage.csv`, `coverage.png`).
    pub coverage: CoverageSummary,
    /// One entry per route.
    pub routes: Vec<RouteSummary>,
    /// Recovery error against the simulator's truth, when the run config names one.
    pub truth: Option<TruthSummary>,
    /// Where this platform's files are (final places).
    pub table_dir: PathBuf,
    /// Final folder of the map and routes.
    pub output_dir: PathBuf,
    /// What the readers warned about (a bag's stamps far from its receive times, a velocity
    /// topic left out), per recording, and each key `method = "paper"` overrode; absent when
    /// there is nothing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Under `method = "locomap"`: the settings the paper fixes where this platform's table
    /// differs from the paper's configuration (a lower SAL band for a slow IMU, the receiver's
    /// speed, the stationary rule, …), so its numbers are not set beside the paper's unawares.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deviations_from_paper: Vec<crate::config::PaperDifference>,
    /// Under `method = "paper"`: the keys the platform's config sets otherwise, overridden by
    /// the paper's value.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overridden_by_paper: Vec<crate::config::PaperDifference>,
}

/// A count with its name.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
    /// Segments left out of the error vs C_p because their predicted cost is 0 (the relative
    /// error is undefined); absent when none.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub segments_predicted_zero: usize,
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
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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

/// On what a platform's map rests: shares of the map's cell-headings [%] per basis, and the
/// classes with fewer than ε samples.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct CoverageSummary {
    /// Measured (at least ε samples).
    pub measured_pct: f64,
    /// Interpolated or extrapolated.
    pub filled_pct: f64,
    /// Never driven and not filled.
    pub unknown_pct: f64,
    /// Attempted and not traversable.
    pub marked_pct: f64,
    /// Blocked land cover.
    pub blocked_pct: f64,
    /// Classes (of land covers that are not blocked) with fewer than ε samples.
    pub classes_below_min: usize,
}

impl CoverageSummary {
    /// The summary of a coverage.
    pub fn of(c: &crate::survey::Coverage) -> Self {
        use crate::survey::Basis;
        Self {
            measured_pct: c.pct(Basis::Measured),
            filled_pct: c.pct(Basis::Filled),
            unknown_pct: c.pct(Basis::Unknown),
            marked_pct: c.pct(Basis::Marked),
            blocked_pct: c.pct(Basis::Blocked),
            classes_below_min: c
                .classes
                .iter()
                .filter(|k| k.basis != Basis::Blocked && k.n < c.min_samples)
                .count(),
        }
    }
}

/// One route of a platform.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct PlannedRoute {
    /// Length [m].
    pub length_m: f64,
    /// Cost on the map (Σ C(t_i) d_i, the paper's, sampled every half cell).
    pub cost: f64,
    /// The same cost integrated exactly over the cells the route crosses.
    pub cost_exact: f64,
    /// Nodes A* expanded.
    pub expanded: usize,
}

/// One expert path against the planned route.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct ExpertRow {
    /// Expert file stem.
    pub name: String,
    /// Length [m].
    pub length_m: f64,
    /// Cost on the map (Σ C(t_i) d_i, the paper's, sampled every half cell).
    pub cost: f64,
    /// The same cost integrated exactly over the cells the path crosses.
    pub cost_exact: f64,
    /// Discrete Fréchet distance to the planned route [m].
    pub frechet_m: f64,
    /// |C_expert − C_planned| / C_planned [%].
    pub ape_pct: f64,
}

/// The table against the simulator's truth.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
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
pub(crate) struct PlatformRun {
    /// The numbers.
    pub summary: PlatformSummary,
    /// The table, for the report's Table 6.
    pub table: CostTable,
    /// The report's other tables, the values the platform's CSV files were written from.
    pub tables: ReportTables,
}

/// The tables of a platform the report shows, as typed columns: the same values its CSV files
/// were written from (`io::table::write_table`), kept with the run's result and saved as
/// [`REPORT_TABLES`] so `run --report-only` reads them back instead of parsing the CSVs.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
pub struct ReportTables {
    /// `features.csv` (the paper's Table 5).
    pub features: Vec<TableColumn>,
    /// `turn_costs.csv`, when the table has turn costs.
    pub turn_costs: Option<Vec<TableColumn>>,
    /// `validation.csv` (Table 7).
    pub validation: Vec<TableColumn>,
    /// `models/models.csv` (with `run --models`).
    pub models: Option<Vec<TableColumn>>,
    /// `routes_<name>.csv` (Tables 8–9) of every route planned, by route name.
    pub routes: Vec<(String, Vec<TableColumn>)>,
}

/// The file in each platform's output folder that holds its [`ReportTables`].
pub const REPORT_TABLES: &str = "report_tables.json";

/// The end-of-run table for the terminal: one block per platform.
///
/// Long: the terminal table, a block of rows per platform, columns in the order the summary documents.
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
        let c = &p.coverage;
        let _ = writeln!(
            o,
            "  coverage     the map rests on measurement {:.1} %, filling {:.1} %, nothing {:.1} % \
             (marked {:.1} %, blocked {:.1} %); {} classes below ε",
            c.measured_pct,
            c.filled_pct,
            c.unknown_pct,
            c.marked_pct,
            c.blocked_pct,
            c.classes_below_min
        );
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
                match (v.segments_both_cost_1, v.segments_predicted_zero) {
                    (0, 0) => String::new(),
                    (k, 0) => format!(" ({k} at cost 1 throughout)"),
                    (0, z) => format!(" ({z} with C_p = 0 left out)"),
                    (k, z) => format!(" ({k} at cost 1 throughout, {z} with C_p = 0 left out)"),
                },
                v.repeats,
                v.repeat_mean_pct,
                v.repeat_sd_pct
            );
        }
        if let Some(t) = &p.truth {
            let filled = if t.filled_n > 0 {
                format!("{:.3} over {} filled", t.filled_mae, t.filled_n)
            } else {
                "no filled classes".into()
            };
            let _ = writeln!(
                o,
                "  vs truth     MAE {:.3} over {} measured classes, {filled}",
                t.measured_mae, t.measured_n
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
    if s.report_written {
        let _ = writeln!(o, "report: {}", s.report_html.display());
    } else {
        let _ = writeln!(
            o,
            "report: not written (one platform; `locomap run --report-only` assembles it from the \
             finished platform folders)"
        );
    }
    o
}

/// Whether a count is 0 (for `skip_serializing_if`).
fn is_zero(n: &usize) -> bool {
    *n == 0
}
