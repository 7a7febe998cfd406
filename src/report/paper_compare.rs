//! The run against the paper (issue 32 §5): for every platform, each quantity the paper reports
//! that a run can be compared on, this run's value beside the paper's for the robot the
//! platform is modelled on, with the definition both use. The paper's values are transcribed
//! from Eder et al. 2023, Tables 5–9 (`../shared/papers/eder2023-…`); the paper reports no
//! drop shares, and class counts for Husky only (Tables 5 and 6).

use super::doc::Doc;
use crate::summary::{PlatformSummary, RunSummary};
use crate::table::Provenance;

/// What the paper reports for one robot.
pub(crate) struct Reported {
    /// The robot.
    pub robot: &'static str,
    /// The demo platform modelled on it.
    pub platform: &'static str,
    /// Table 7, "All samples combined": length [m], C_a, C_p, e [%].
    pub combined: (f64, f64, f64, f64),
    /// Table 7: rows with a segment (of nine).
    pub rows: usize,
    /// Tables 5–6 (Husky only): measured and filled classes.
    pub classes: Option<(usize, usize)>,
    /// Table 8: the computed path's length [m]; each expert's length and Fréchet distance [m].
    pub route_length_m: f64,
    pub experts_m: [(f64, f64); 3],
    /// Table 9: the computed path's cost; each expert's cost and APE [%].
    pub route_cost: f64,
    pub experts_cost: [(f64, f64); 3],
}

/// Tables 5–9 as printed.
pub(crate) const REPORTED: [Reported; 4] = [
    Reported {
        robot: "Rovo3",
        platform: "tracked",
        combined: (117.39, 77.19, 93.17, 20.24),
        rows: 8,
        classes: None,
        route_length_m: 765.03,
        experts_m: [(624.01, 213.67), (636.18, 235.84), (750.68, 204.63)],
        route_cost: 516.76,
        experts_cost: [(545.08, 5.48), (554.19, 7.24), (561.83, 8.72)],
    },
    Reported {
        robot: "Husky",
        platform: "wheeled",
        combined: (131.85, 90.43, 73.74, 24.47),
        rows: 9,
        classes: Some((55, 15)),
        route_length_m: 612.94,
        experts_m: [(642.80, 31.54), (767.00, 89.21), (623.79, 52.06)],
        route_cost: 331.76,
        experts_cost: [(347.93, 4.87), (365.64, 10.21), (349.74, 5.42)],
    },
    Reported {
        robot: "Spot",
        platform: "legged",
        combined: (83.71, 57.9, 62.38, 19.46),
        rows: 7,
        classes: None,
        route_length_m: 1152.80,
        experts_m: [(1185.90, 9.73), (1184.04, 12.49), (1164.56, 12.19)],
        route_cost: 571.63,
        experts_cost: [(574.44, 0.49), (581.39, 1.71), (575.02, 0.59)],
    },
    Reported {
        robot: "Mercator",
        platform: "ackermann",
        combined: (86.77, 61.7, 67.99, 21.90),
        rows: 8,
        classes: None,
        route_length_m: 955.01,
        experts_m: [(1179.43, 106.64), (962.74, 194.59), (1170.49, 184.19)],
        route_cost: 689.01,
        experts_cost: [(716.81, 4.03), (761.61, 10.54), (741.24, 7.58)],
    },
];

/// Table 7's overall error [%] (all robots).
pub(crate) const OVERALL_ERROR_PCT: f64 = 21.75;

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".into()
    }
}

fn classes(p: &PlatformSummary, kinds: &[Provenance]) -> usize {
    p.classes
        .iter()
        .filter(|c| kinds.iter().any(|k| k.as_str() == c.what))
        .map(|c| c.n)
        .sum()
}

/// The rows (quantity, this run, the paper, definition) of one platform.
///
/// Long: the comparison's rows, one per quantity with the paper's number and its definition, in the report's order.
pub(crate) fn rows(p: &PlatformSummary, r: &Reported) -> Vec<Vec<String>> {
    let v = &p.validation;
    let route = p.routes.first();
    let planned = route.and_then(|r| r.planned.as_ref());
    let experts = route.map(|r| r.experts.as_slice()).unwrap_or(&[]);
    let dropped: usize = p.dropped.iter().map(|c| c.n).sum();
    let measured = classes(
        p,
        &[
            Provenance::Measured,
            Provenance::Saturated,
            Provenance::OverLimit,
        ],
    );
    let filled = p.classes.iter().filter(|c| {
        ["interpolated", "extrapolated", "fallback"].contains(&c.what.as_str())
            || c.what.starts_with("predicted")
    });
    let filled: usize = filled.map(|c| c.n).sum();
    let row = |q: &str, ours: String, paper: String, def: &str| {
        vec![q.to_string(), ours, paper, def.to_string()]
    };
    let (husky_measured, husky_filled) = match r.classes {
        Some((m, f)) => (m.to_string(), f.to_string()),
        None => ("not reported".into(), "not reported".into()),
    };
    vec![
        row(
            "samples dropped by cleaning [%]",
            num(100.0 * dropped as f64 / p.samples.max(1) as f64, 1),
            "not reported".into(),
            "windows removed (interventions, GMM outliers, gaps, and locomap's extra rules \
             under method locomap) over all windows",
        ),
        row(
            "measured classes",
            measured.to_string(),
            husky_measured,
            "land cover × slope bins with ≥ ε samples (Table 5)",
        ),
        row(
            "filled classes",
            filled.to_string(),
            husky_filled,
            "classes without ε samples given a cost (Table 6's cells not in Table 5)",
        ),
        row(
            "held-out segments",
            v.segments.to_string(),
            format!("{} of 9", r.rows),
            "segments of ≤ 40 m matching Table 7's descriptions",
        ),
        row(
            "validation error e [%]",
            num(v.error_vs_actual_pct, 2),
            num(r.combined.3, 2),
            "length-weighted mean over the segments of |C_a − C_p| / C_a (Eq. 10; Table 7, all \
             samples combined)",
        ),
        row(
            "planned route length [m]",
            planned.map_or("no route".into(), |p| num(p.length_m, 1)),
            num(r.route_length_m, 2),
            "A* on the platform's map between the route's start and goal (the paper's site and \
             endpoints are its own; Table 8)",
        ),
        row(
            "planned route cost",
            planned.map_or("no route".into(), |p| num(p.cost, 1)),
            num(r.route_cost, 2),
            "Σ C d along the planned route (Table 9)",
        ),
        row(
            "mean Fréchet distance to the experts [m]",
            num(mean(experts.iter().map(|e| e.frechet_m)), 1),
            num(mean(r.experts_m.iter().map(|e| e.1)), 1),
            "discrete Fréchet distance between the planned route and each expert path, \
             averaged over the experts (Table 8)",
        ),
        row(
            "mean APE of the experts' costs [%]",
            num(mean(experts.iter().map(|e| e.ape_pct)), 1),
            num(mean(r.experts_cost.iter().map(|e| e.1)), 1),
            "|C_expert − C_planned| / C_planned on the platform's map, averaged over the \
             experts (Table 9)",
        ),
    ]
}

/// The section: a table per platform modelled on one of the paper's robots.
pub(super) fn paper_section(doc: &mut Doc, summary: &RunSummary) {
    doc.heading(2, "Against the paper", "paper");
    doc.para(&format!(
        "Each platform beside the paper's robot it is modelled on (Eder et al. 2023, Tables \
         5–9), quantity by quantity, with the definition both use. The paper's numbers come from \
         its own field trial and site; differences show where this world and its drives differ \
         from that trial as much as where the method does. The paper's overall validation error, \
         over all four robots, is {OVERALL_ERROR_PCT} %. Run `locomap demo --paper` (or `run \
         --paper`) for the paper's configuration."
    ));
    let header = ["quantity", "this run", "the paper", "definition"]
        .map(String::from)
        .to_vec();
    let mut any = false;
    for p in &summary.platforms {
        let Some(r) = REPORTED.iter().find(|r| r.platform == p.name) else {
            continue;
        };
        any = true;
        doc.table(
            &format!(
                "{} (method {}) beside the paper's {}",
                p.name, p.method, r.robot
            ),
            &header,
            &rows(p, r),
        );
    }
    if !any {
        doc.para(
            "No platform of this run is one of the demo's four (tracked, wheeled, legged, \
             ackermann), which are modelled on the paper's Rovo3, Husky, Spot and Mercator.",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The transcription against the tables' own arithmetic: every APE of Table 9 from its
    /// costs, and Table 7's overall error as the length-weighted mean of the robots' combined
    /// rows.
    #[test]
    fn the_transcribed_tables_agree_with_their_own_arithmetic() {
        for r in &REPORTED {
            for (cost, ape) in r.experts_cost {
                let recomputed = 100.0 * (cost - r.route_cost).abs() / r.route_cost;
                assert!(
                    (recomputed - ape).abs() < 0.006,
                    "{}: {recomputed} vs {ape}",
                    r.robot
                );
            }
        }
        let len: f64 = REPORTED.iter().map(|r| r.combined.0).sum();
        let overall: f64 = REPORTED
            .iter()
            .map(|r| r.combined.0 * r.combined.3)
            .sum::<f64>()
            / len;
        assert!((overall - OVERALL_ERROR_PCT).abs() < 0.01, "{overall}");
    }
}
