//! The report's "Survey loop" section: for each platform surveyed, why, the survey planned and
//! driven, and the table, coverage and route before and after (issue 17 §3).

use super::doc::{Doc, Figure, read_csv};
use crate::error::Result;
use crate::summary::{PlatformSummary, RouteSummary, RunSummary, SurveyLoop, SurveyRecord};

fn route_text(routes: &[RouteSummary]) -> String {
    routes
        .iter()
        .map(|r| match &r.planned {
            Some(p) => format!("{:.0} m, cost {:.1}", p.length_m, p.cost),
            None => "no route".into(),
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn measured_classes(p: &PlatformSummary) -> usize {
    p.classes
        .iter()
        .filter(|c| ["measured", "saturated", "over_limit"].contains(&c.what.as_str()))
        .map(|c| c.n)
        .sum()
}

/// Writes the section; `after` is this run's summary, `staged[k]` platform k's staging folders
/// (table, outputs): this run's figures are read there, before they are moved into place.
pub(super) fn survey_loop_section(
    doc: &mut Doc,
    lp: &SurveyLoop,
    after: &RunSummary,
    staged: &[(std::path::PathBuf, std::path::PathBuf)],
) -> Result<()> {
    doc.heading(2, "Survey loop", "survey-loop");
    doc.para(&format!(
        "The run before ({}) left platforms without a route, or with routes on classes they \
         never measured. For each, locomap survey planned a drive from the route's start that \
         measures the classes with fewer than ε samples (weighted by the map area they cover, \
         within a length budget), the simulator drove it, and this run rebuilt the table, map \
         and routes with that recording added.",
        lp.before.report_html.display()
    ));
    let (header, rows) = surveys_table(lp, after);
    doc.table("The surveys and what they changed", &header, &rows);
    for s in &lp.surveys {
        let (Some(b), Some(k)) = (
            lp.before.platforms.iter().find(|p| p.name == s.platform),
            after.platforms.iter().position(|p| p.name == s.platform),
        ) else {
            continue;
        };
        survey_figures(doc, s, b, &after.platforms[k], &staged[k])?;
    }
    Ok(())
}

/// The surveys' table: one row per platform surveyed, before → after.
fn surveys_table(lp: &SurveyLoop, after: &RunSummary) -> (Vec<String>, Vec<Vec<String>>) {
    let header: Vec<String> = [
        "platform",
        "why",
        "survey planned / budget [m]",
        "target classes driven / all",
        "driven [m], attempts marked",
        "measured classes before → after",
        "map on measurement [%] before → after",
        "map on nothing [%] before → after",
        "route before → after",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for s in &lp.surveys {
        let (Some(b), Some(a)) = (
            lp.before.platforms.iter().find(|p| p.name == s.platform),
            after.platforms.iter().find(|p| p.name == s.platform),
        ) else {
            continue;
        };
        rows.push(vec![
            s.platform.clone(),
            s.reason.clone(),
            format!("{:.0} / {:.0}", s.length_m, s.budget_m),
            format!(
                "{} / {} ({:.1} % of their weight)",
                s.targets_driven, s.targets, s.weight_driven_pct
            ),
            format!("{:.0}, {}", s.drive_m, s.attempts),
            format!("{} → {}", measured_classes(b), measured_classes(a)),
            format!(
                "{:.1} → {:.1}",
                b.coverage.measured_pct, a.coverage.measured_pct
            ),
            format!(
                "{:.1} → {:.1}",
                b.coverage.unknown_pct, a.coverage.unknown_pct
            ),
            format!("{} → {}", route_text(&b.routes), route_text(&a.routes)),
        ]);
    }
    (header, rows)
}

/// One platform's survey: its route, coverage and cost table before and after (`staged`: this
/// run's table and output staging folders), and the survey's classes.
fn survey_figures(
    doc: &mut Doc,
    s: &SurveyRecord,
    b: &PlatformSummary,
    a: &PlatformSummary,
    staged: &(std::path::PathBuf, std::path::PathBuf),
) -> Result<()> {
    doc.heading(
        3,
        &format!("Survey: {}", s.platform),
        &format!("survey-{}", s.platform),
    );
    let fig = |path: std::path::PathBuf, caption: String| Figure {
        caption,
        staged: path.clone(),
        final_path: path,
    };
    doc.figures(&[
        fig(
            s.figure.clone(),
            format!(
                "{}: the survey route, target stretches in magenta ({} of {} m)",
                s.platform,
                s.length_m.round(),
                s.budget_m
            ),
        ),
        fig(
            b.output_dir.join("coverage.png"),
            format!("{}: coverage before the survey", s.platform),
        ),
        Figure {
            caption: format!("{}: coverage after the survey", s.platform),
            staged: staged.1.join("coverage.png"),
            final_path: a.output_dir.join("coverage.png"),
        },
        fig(
            b.table_dir.join("cost_table.png"),
            format!("{}: cost table before the survey", s.platform),
        ),
        Figure {
            caption: format!("{}: cost table after the survey", s.platform),
            staged: staged.0.join("cost_table.png"),
            final_path: a.table_dir.join("cost_table.png"),
        },
    ])?;
    if s.classes_csv.is_file() {
        let (h, r) = read_csv(&s.classes_csv)?;
        let r: Vec<Vec<String>> = r
            .into_iter()
            .filter(|row| row.get(7).is_some_and(|c| !c.is_empty()))
            .collect();
        doc.folded_table(
            &format!(
                "{}: the survey's classes, their samples and the windows the plan expects (the paper's Tables 2–3 for the planned route)",
                s.platform
            ),
            &h,
            &r,
        );
    }
    Ok(())
}
