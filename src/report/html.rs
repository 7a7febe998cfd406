//! The run report: `report.html` (one self-contained file, figures embedded as PNG data) and
//! `report.md` (the same content, figures linked relative to the report). Across platforms the
//! summary and the figures side by side; per platform the paper's Tables 5–9 and Figs. 5–10.
//!
//! One [`Doc`] builder writes both formats, so they cannot drift apart. The report has no
//! timestamp: the same run gives the same bytes.

use super::doc::{Doc, Figure, columns_text, esc};
use crate::config::SiteConfig;
use crate::error::{Error, Result};
use crate::summary::{PlatformRun, PlatformSummary, RunSummary};
use crate::table::{CostTable, Provenance};
use std::fmt::Write;
use std::path::{Path, PathBuf};

const STYLE: &str = "body{font-family:'DejaVu Sans',Arial,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #aaa;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}caption{text-align:left;font-weight:bold;padding:0.3em 0}\
th,td{border:1px solid #bbb;padding:0.2em 0.5em}th{background:#eee}td.num{text-align:right;font-variant-numeric:tabular-nums}\
td.cost{text-align:center;min-width:3em}\
details{margin:1em 0}summary{cursor:pointer;font-weight:bold}\
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(560px,1fr));gap:1em;align-items:start}\
figure{margin:0}figure img{width:100%;border:1px solid #ddd}figcaption{font-size:0.85em;color:#555}\
nav a{margin-right:1em}.note{color:#555;font-size:0.9em}";

fn classes_of(p: &PlatformSummary, kinds: &[Provenance]) -> usize {
    p.classes
        .iter()
        .filter(|c| kinds.iter().any(|k| k.as_str() == c.what))
        .map(|c| c.n)
        .sum()
}

fn f1(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "–".into()
    }
}

/// The cost table (paper Table 6) as HTML with coloured cells; Markdown gets `cost_table.md`'s
/// table.
fn cost_table(doc: &mut Doc, t: &CostTable) {
    let _ = writeln!(
        doc.html,
        "<table><caption>Table 6: cost table (0 = easiest, 1 = dearest; B, NT, L impassable; s saturated, drivable at 1)</caption><tr><th>slope class</th><th>range [deg]</th>"
    );
    for lc in &t.land_covers {
        let _ = write!(
            doc.html,
            "<th title=\"{}\">{}</th>",
            esc(&lc.name),
            esc(&lc.abbr)
        );
    }
    doc.html.push_str("</tr>\n");
    for (k, &c) in t.slope_classes.iter().enumerate().rev() {
        let _ = write!(
            doc.html,
            "<tr><td class=\"num\">{c}</td><td>[{}, {})</td>",
            t.slope_edges_deg[k],
            t.slope_edges_deg[k + 1]
        );
        for lc in &t.land_covers {
            let Some(cell) = t.cell(lc.code, c) else {
                doc.html.push_str("<td></td>");
                continue;
            };
            let (text, bg) = match cell.provenance {
                Provenance::Blocked => ("B".to_string(), "#bbbbbb".to_string()),
                Provenance::NotTraversable => ("NT".to_string(), "#555555".to_string()),
                Provenance::OverLimit => ("L".to_string(), "#555555".to_string()),
                p => {
                    let col = crate::report::table_png::cost_colour(cell.cost);
                    let mix = |v: u8| {
                        if p.is_measured() {
                            v
                        } else {
                            (v as f64 * 0.45 + 255.0 * 0.55) as u8
                        }
                    };
                    (
                        format!("{:.2} {}", cell.cost, crate::table::io::marker(p))
                            .trim()
                            .to_string(),
                        format!("#{:02x}{:02x}{:02x}", mix(col.0), mix(col.1), mix(col.2)),
                    )
                }
            };
            let fg = if matches!(
                cell.provenance,
                Provenance::NotTraversable | Provenance::OverLimit
            ) {
                "#fff"
            } else {
                "#000"
            };
            let _ = write!(
                doc.html,
                "<td class=\"cost\" style=\"background:{bg};color:{fg}\" title=\"n = {}\">{}</td>",
                cell.n,
                esc(&text)
            );
        }
        doc.html.push_str("</tr>\n");
    }
    doc.html.push_str("</table>\n");
    let md = crate::table::io::cost_table_markdown(t);
    let body: String = md
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .collect::<Vec<_>>()
        .join("\n");
    let _ = writeln!(
        doc.md,
        "**Table 6: cost table (0 = easiest, 1 = dearest; B, NT, L impassable; s saturated, drivable at 1)**\n\n{body}\n"
    );
    doc.para(
        "Plain: measured (at least ε samples). i: interpolated, e: extrapolated, f: fallback (paler in the HTML), \
         B: blocked land cover (cost 1), NT: attempted but not traversable (cost 1). Hover a cell for its sample count.",
    );
}

/// Writes `report.html` and `report.md` into `dir` (the output folder's staging folder).
/// `staged[k]` are platform k's staging folders (cost table, outputs).
pub(crate) fn write_report(
    dir: &Path,
    summary: &RunSummary,
    platforms: &[PlatformRun],
    site: &SiteConfig,
    staged: &[(PathBuf, PathBuf)],
) -> Result<()> {
    let base =
        std::path::absolute(&summary.output_dir).map_err(|e| Error::io(&summary.output_dir, e))?;
    let mut doc = Doc {
        html: String::new(),
        md: String::new(),
        base,
    };
    let title = format!("locomap report: {}", site.site.name);
    let _ = writeln!(
        doc.html,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>",
        esc(&title)
    );
    doc.heading(1, &title, "top");
    doc.para(&format!(
        "Run config {}, site {} ({}), locomap {}; tables built by {}. (Method \"paper\" is the paper's \
         configuration exactly, \"locomap\" the documented defaults.) Cost 0 is the easiest ground a \
         platform drove, 1 the dearest it drove; impassable ground (blocked land cover, attempted \
         but not traversable, over a safety limit) and, by default, never-driven classes are \
         never planned through; directions are map headings (N = up).",
        summary.config.display(),
        site.site.name,
        site.site.crs,
        env!("CARGO_PKG_VERSION"),
        methods_line(summary)
    ));
    let _ = write!(
        doc.html,
        "<nav><a href=\"#summary\">Summary</a>{}<a href=\"#side-by-side\">Side by side</a><a href=\"#paper\">Against the paper</a>",
        if summary.survey_loop.is_some() {
            "<a href=\"#survey-loop\">Survey loop</a>"
        } else {
            ""
        }
    );
    for p in &summary.platforms {
        let _ = write!(doc.html, "<a href=\"#p-{0}\">{0}</a>", esc(&p.name));
    }
    doc.html.push_str("</nav>\n");

    summary_section(&mut doc, summary);
    if let Some(lp) = &summary.survey_loop {
        super::survey_section::survey_loop_section(&mut doc, lp, summary, staged)?;
    }
    side_by_side_section(&mut doc, summary, staged)?;
    super::paper_compare::paper_section(&mut doc, summary);
    for ((p, run), (ts, os)) in summary.platforms.iter().zip(platforms).zip(staged) {
        platform_section(&mut doc, p, run, ts, os)?;
    }
    doc.html.push_str("</body></html>\n");
    crate::io::write_atomic(&dir.join("report.html"), doc.html.as_bytes())?;
    crate::io::write_atomic(&dir.join("report.md"), doc.md.as_bytes())?;
    Ok(())
}

/// "method locomap" when every platform shares one, else "method paper (tracked, legged),
/// method locomap (wheeled)".
fn methods_line(summary: &RunSummary) -> String {
    let mut by: Vec<(String, Vec<&str>)> = Vec::new();
    for p in &summary.platforms {
        match by.iter_mut().find(|(m, _)| *m == p.method) {
            Some((_, names)) => names.push(&p.name),
            None => by.push((p.method.clone(), vec![&p.name])),
        }
    }
    if by.len() == 1 {
        return format!("method {}", by[0].0);
    }
    by.iter()
        .map(|(m, names)| format!("method {m} ({})", names.join(", ")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The summary tables: per platform, and the routes against the experts (Tables 8–9).
///
/// Long: two tables built row by row (per platform, per route and expert).
fn summary_section(doc: &mut Doc, summary: &RunSummary) {
    doc.heading(2, "Summary", "summary");
    let header: Vec<String> = [
        "platform",
        "samples kept / total",
        "classes measured / filled / blocked or NT",
        "map impassable / unknown [% cell-headings]",
        "validation: combined error vs C_p [%] (paper's definition)",
        "hold-outs: mean ± sd [%]",
        "truth MAE (measured classes)",
    ]
    .map(String::from)
    .to_vec();
    let rows: Vec<Vec<String>> = summary
        .platforms
        .iter()
        .map(|p| {
            vec![
                p.name.clone(),
                format!("{} / {}", p.kept, p.samples),
                format!(
                    "{} / {} / {}",
                    classes_of(
                        p,
                        &[
                            Provenance::Measured,
                            Provenance::Saturated,
                            Provenance::OverLimit
                        ]
                    ),
                    classes_of(
                        p,
                        &[
                            Provenance::Interpolated,
                            Provenance::Extrapolated,
                            Provenance::Fallback
                        ]
                    ),
                    classes_of(p, &[Provenance::Blocked, Provenance::NotTraversable])
                ),
                format!("{} / {}", f1(p.map.impassable_pct), f1(p.map.unknown_pct)),
                f1(p.validation.error_vs_predicted_pct),
                format!(
                    "{} ± {} ({} hold-outs)",
                    f1(p.validation.repeat_mean_pct),
                    f1(p.validation.repeat_sd_pct),
                    p.validation.repeats
                ),
                p.truth
                    .as_ref()
                    .map(|t| format!("{:.3} over {}", t.measured_mae, t.measured_n))
                    .unwrap_or_else(|| "–".into()),
            ]
        })
        .collect();
    doc.table("Per platform", &header, &rows);
    let header: Vec<String> = [
        "platform",
        "route",
        "path",
        "length [m]",
        "cost",
        "Fréchet to planned [m]",
        "cost APE [%]",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for p in &summary.platforms {
        for r in &p.routes {
            match &r.planned {
                Some(pl) => {
                    rows.push(vec![
                        p.name.clone(),
                        r.name.clone(),
                        "planned".into(),
                        format!("{:.0}", pl.length_m),
                        format!("{:.1}", pl.cost),
                        String::new(),
                        String::new(),
                    ]);
                    for e in &r.experts {
                        rows.push(vec![
                            p.name.clone(),
                            r.name.clone(),
                            e.name.clone(),
                            format!("{:.0}", e.length_m),
                            format!("{:.1}", e.cost),
                            format!("{:.1}", e.frechet_m),
                            format!("{:.1}", e.ape_pct),
                        ]);
                    }
                }
                None => rows.push(vec![
                    p.name.clone(),
                    r.name.clone(),
                    // The first clause; the platform's section has the classes that block it.
                    format!(
                        "{} (see {})",
                        r.problem
                            .as_deref()
                            .unwrap_or_default()
                            .split("; ")
                            .next()
                            .unwrap_or_default(),
                        p.name
                    ),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                ]),
            }
        }
    }
    doc.table(
        "Routes: planned vs expert paths (paper Tables 8–9), costs on each platform's own map",
        &header,
        &rows,
    );
}

/// Every platform's cost map, routes and cost table next to each other (Figs. 6 and 9).
///
/// Long: one table of figures, a row per platform and a column per output, built cell by cell.
fn side_by_side_section(
    doc: &mut Doc,
    summary: &RunSummary,
    staged: &[(PathBuf, PathBuf)],
) -> Result<()> {
    doc.heading(2, "Side by side", "side-by-side");
    // One figure per platform: file `name` of its table or output folder.
    let each = |name: &str, table_dir: bool, caption: &dyn Fn(&PlatformSummary) -> String| {
        summary
            .platforms
            .iter()
            .zip(staged)
            .map(|(p, (ts, os))| {
                let (stage, fin) = if table_dir {
                    (ts, &p.table_dir)
                } else {
                    (os, &p.output_dir)
                };
                Figure {
                    caption: caption(p),
                    staged: stage.join(name),
                    final_path: fin.join(name),
                }
            })
            .collect::<Vec<Figure>>()
    };
    doc.heading(
        3,
        "Cost maps (Fig. 6): maximum cost over uphill headings",
        "sbs-maps",
    );
    doc.figures(&each("layers.png", false, &|p| {
        format!("{}: max cost over uphill headings", p.name)
    }))?;
    // The confidence layer of the maps whose tables a learned model filled.
    let sd = each("layers_sd.png", false, &|p| {
        format!(
            "{}: sd of the cost (confidence; the largest heading)",
            p.name
        )
    });
    if sd.iter().any(|f| f.staged.is_file()) {
        doc.heading(
            3,
            "Confidence: the cost's standard deviation (tables a learned model filled)",
            "sbs-confidence",
        );
        doc.figures(&sd)?;
    }
    let route_names: Vec<String> = summary
        .platforms
        .iter()
        .flat_map(|p| p.routes.iter().map(|r| r.name.clone()))
        .fold(Vec::new(), |mut v, n| {
            if !v.contains(&n) {
                v.push(n);
            }
            v
        });
    for rn in &route_names {
        doc.heading(3, &format!("Routes (Fig. 9): {rn}"), &format!("sbs-{rn}"));
        let figs = each(&format!("routes_{rn}.png"), false, &|p| {
            format!("{}: planned (black) and expert paths", p.name)
        });
        doc.figures(&figs)?;
        let missing: Vec<&str> = summary
            .platforms
            .iter()
            .filter(|p| {
                p.routes
                    .iter()
                    .any(|r| &r.name == rn && r.planned.is_none())
            })
            .map(|p| p.name.as_str())
            .collect();
        if !missing.is_empty() {
            doc.para(&format!("No route for: {}.", missing.join(", ")));
        }
    }
    doc.heading(3, "Cost tables (Table 6)", "sbs-tables");
    doc.figures(&each("cost_table.png", true, &|p| {
        format!("{}: cost table", p.name)
    }))?;
    Ok(())
}

/// One platform: Tables 5–9 and Figs. 5, 7–8 (its map and routes are under "Side by side").
/// `ts` and `os` are its staged table and output folders.
///
/// Long: the paper's per-platform tables and figures in the paper's order.
fn platform_section(
    doc: &mut Doc,
    p: &PlatformSummary,
    run: &PlatformRun,
    ts: &Path,
    os: &Path,
) -> Result<()> {
    let (table, tables) = (&run.table, &run.tables);
    let fig = |stage: &Path, fin: &Path, name: &str, caption: String| Figure {
        caption,
        staged: stage.join(name),
        final_path: fin.join(name),
    };
    doc.heading(
        2,
        &format!("Platform: {}", p.name),
        &format!("p-{}", p.name),
    );
    doc.para(&format!(
        "{} samples, {} kept; dropped: {}. Files: {} and {}.",
        p.samples,
        p.kept,
        crate::summary::join_counts(&p.dropped),
        p.table_dir.display(),
        p.output_dir.display()
    ));
    super::paper_section::paper_settings(doc, p);
    let (h, r) = columns_text(&tables.features);
    doc.folded_table(
        "Table 5: locomotion features per class (L: scaled, 1 = best; sd; raw mean in the feature's unit)",
        &h,
        &r,
    );
    cost_table(doc, table);
    if let Some(t) = &p.truth {
        doc.para(&format!(
            "Against the simulator's truth: mean absolute cost error {:.3} over {} measured classes, {:.3} over {} filled ones.",
            t.measured_mae, t.measured_n, t.filled_mae, t.filled_n
        ));
    }
    if let Some(turn_costs) = &tables.turn_costs {
        let (h, r) = columns_text(turn_costs);
        doc.folded_table(
            "Turn costs per land cover (cost·m per 45° of heading change, from the turning \
             windows of the drives, turns in place included; plan --turn-cost table uses them)",
            &h,
            &r,
        );
    }
    let (h, r) = columns_text(&tables.validation);
    doc.table(
        "Table 7: validation on held-out segments (cost actual vs predicted by the table)",
        &h,
        &r,
    );
    let v = &p.validation;
    doc.para(&format!(
        "Combined error (the paper's Table 7 definition: the length-weighted mean of the segment errors) \
         {:.1} % of C_p ({:.1} % of C_a); over {} repeated hold-outs {:.1} ± {:.1} % of C_p. \
         The ratio of the summed costs, where over- and under-predictions cancel, is {:.1} % of C_p. \
         {} of {} segments have actual and predicted cost 1 throughout and score 0 % trivially; \
         {} have a predicted cost of 0, so no error relative to C_p, and are left out of it.",
        v.error_vs_predicted_pct,
        v.error_vs_actual_pct,
        v.repeats,
        v.repeat_mean_pct,
        v.repeat_sd_pct,
        v.sums_error_vs_predicted_pct,
        v.segments_both_cost_1,
        v.segments,
        v.segments_predicted_zero
    ));
    let segs: Vec<Figure> = (1..=v.segments)
        .map(|k| {
            fig(
                ts,
                &p.table_dir,
                &format!("validation_{k}.png"),
                format!("Fig. 7–8: segment {k}, cost along it, actual vs predicted"),
            )
        })
        .collect();
    doc.figures(&segs)?;
    doc.figures(&[fig(
        ts,
        &p.table_dir,
        "velocity.png",
        format!("Fig. 5: {}: velocity along the tracks", p.name),
    )])?;
    let c = &p.coverage;
    doc.para(&format!(
        "Coverage: the map's costs (per cell and heading) rest on measurement for {:.1} %, on \
         filling for {:.1} %, on nothing (never driven, the fallback) for {:.1} %; {:.1} % are \
         marked not traversable and {:.1} % blocked land cover. {} classes have fewer than ε \
         samples (`locomap survey` plans a drive for them). Per class: {}.",
        c.measured_pct,
        c.filled_pct,
        c.unknown_pct,
        c.marked_pct,
        c.blocked_pct,
        c.classes_below_min,
        p.output_dir.join("coverage.csv").display()
    ));
    doc.figures(&[fig(
        os,
        &p.output_dir,
        "coverage.png",
        format!("{}: on what each cell's cost rests", p.name),
    )])?;
    let models = os.join("models");
    if let Some(scores) = &tables.models {
        let (h, r) = columns_text(scores);
        doc.table(
            "Learned cost models (run --models): leave-one-class-out error against the measured \
             classes' costs, and the correctness ratio R (the benchmark paper's Eq. 3–4) against \
             reference GPs of the held-out classes",
            &h,
            &r,
        );
        doc.figures(&[fig(
            &models,
            &p.output_dir.join("models"),
            "models.png",
            format!("{}: R as the drives are added in time order", p.name),
        )])?;
    }
    for r in &p.routes {
        let compared = tables.routes.iter().find(|(name, _)| *name == r.name);
        if let Some((_, columns)) = compared {
            let (h, rows) = columns_text(columns);
            doc.table(
                &format!("Tables 8–9: route {}: planned vs experts", r.name),
                &h,
                &rows,
            );
        } else if let Some(problem) = &r.problem {
            doc.para(&format!("Route {}: {problem}.", r.name));
            doc.figures(&[fig(
                os,
                &p.output_dir,
                &format!("route_{}_blocked.png", r.name),
                format!("{}: no route {}; what closes it off", p.name, r.name),
            )])?;
        }
    }
    // Each figure is embedded once: this platform's map and routes are in "Side by side".
    let _ = writeln!(
        doc.html,
        "<p class=\"note\">This platform's cost map (Fig. 6) and routes (Figs. 9–10) are under <a href=\"#side-by-side\">Side by side</a>.</p>"
    );
    let _ = writeln!(
        doc.md,
        "This platform's cost map (Fig. 6) and routes (Figs. 9–10) are under [Side by side](#side-by-side).\n"
    );
    Ok(())
}
