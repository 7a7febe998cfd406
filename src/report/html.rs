//! The run report: `report.html` (one self-contained file, figures embedded as PNG data) and
//! `report.md` (the same content, figures linked relative to the report). Across platforms the
//! summary and the figures side by side; per platform the paper's Tables 5–9 and Figs. 5–10.
//!
//! One [`Doc`] builder writes both formats, so they cannot drift apart. The report has no
//! timestamp: the same run gives the same bytes.

use crate::config::SiteConfig;
use crate::error::{Error, Result};
use crate::run::{PlatformRun, PlatformSummary, RunSummary};
use crate::table::{CostTable, Provenance};
use base64::Engine;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A figure: where it is now (to embed it) and where it will be (to link it).
struct Figure {
    caption: String,
    staged: PathBuf,
    final_path: PathBuf,
}

/// HTML and Markdown written side by side.
struct Doc {
    html: String,
    md: String,
    /// The report's final folder, absolute: Markdown links are relative to it.
    base: PathBuf,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

impl Doc {
    fn heading(&mut self, level: usize, text: &str, id: &str) {
        let _ = writeln!(self.html, "<h{level} id=\"{id}\">{}</h{level}>", esc(text));
        let _ = writeln!(self.md, "\n{} {text}\n", "#".repeat(level));
    }

    fn para(&mut self, text: &str) {
        let _ = writeln!(self.html, "<p>{}</p>", esc(text));
        let _ = writeln!(self.md, "{text}\n");
    }

    /// A long table, folded in the HTML until the reader opens it.
    fn folded_table(&mut self, caption: &str, header: &[String], rows: &[Vec<String>]) {
        let _ = writeln!(
            self.html,
            "<details><summary>{} ({} rows)</summary>",
            esc(caption),
            rows.len()
        );
        self.table(caption, header, rows);
        self.html.push_str("</details>\n");
    }

    /// A table; columns whose cells all parse as numbers are right-aligned.
    fn table(&mut self, caption: &str, header: &[String], rows: &[Vec<String>]) {
        let numeric: Vec<bool> = (0..header.len())
            .map(|j| {
                rows.iter().all(|r| {
                    r.get(j).is_none_or(|c| {
                        c.is_empty() || c.trim_end_matches(" %").parse::<f64>().is_ok()
                    })
                })
            })
            .collect();
        let _ = writeln!(self.html, "<table><caption>{}</caption><tr>", esc(caption));
        for h in header {
            let _ = write!(self.html, "<th>{}</th>", esc(h));
        }
        self.html.push_str("</tr>\n");
        for r in rows {
            self.html.push_str("<tr>");
            for (j, c) in r.iter().enumerate() {
                let class = if numeric.get(j).copied().unwrap_or(false) {
                    " class=\"num\""
                } else {
                    ""
                };
                let _ = write!(self.html, "<td{class}>{}</td>", esc(c));
            }
            self.html.push_str("</tr>\n");
        }
        self.html.push_str("</table>\n");
        let _ = writeln!(self.md, "**{caption}**\n");
        let _ = writeln!(
            self.md,
            "| {} |",
            header
                .iter()
                .map(|h| md_cell(h))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(
            self.md,
            "|{}",
            numeric
                .iter()
                .map(|&n| if n { "---:|" } else { "---|" })
                .collect::<String>()
        );
        for r in rows {
            let _ = writeln!(
                self.md,
                "| {} |",
                r.iter().map(|c| md_cell(c)).collect::<Vec<_>>().join(" | ")
            );
        }
        self.md.push('\n');
    }

    /// Figures in a grid (side by side where the page is wide enough).
    fn figures(&mut self, figs: &[Figure]) -> Result<()> {
        let figs: Vec<&Figure> = figs.iter().filter(|f| f.staged.is_file()).collect();
        if figs.is_empty() {
            return Ok(());
        }
        self.html.push_str("<div class=\"grid\">\n");
        for f in &figs {
            let bytes = std::fs::read(&f.staged).map_err(|e| Error::io(&f.staged, e))?;
            let data = base64::engine::general_purpose::STANDARD.encode(bytes);
            let _ = writeln!(
                self.html,
                "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{data}\"><figcaption>{0}</figcaption></figure>",
                esc(&f.caption)
            );
        }
        self.html.push_str("</div>\n");
        for f in &figs {
            let abs =
                std::path::absolute(&f.final_path).map_err(|e| Error::io(&f.final_path, e))?;
            let rel = pathdiff::diff_paths(&abs, &self.base).unwrap_or(abs);
            let link = rel.to_string_lossy().replace('\\', "/").replace(' ', "%20");
            let _ = writeln!(self.md, "![{}]({link})\n", f.caption);
        }
        Ok(())
    }
}

/// Reads one of our own CSV files (quoted fields allowed) as labelled header + rows.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines().filter(|l| !l.is_empty()).map(split_csv_line);
    let header = lines
        .next()
        .unwrap_or_default()
        .iter()
        .map(|h| label(h))
        .collect();
    Ok((header, lines.collect()))
}

/// A reader's label for a column of our CSV files (the file keeps its machine name; the label
/// gives the unit). Unknown names pass through.
fn label(column: &str) -> String {
    let fixed = match column {
        "land_cover" => "land cover",
        "slope_class" => "slope class",
        "length_m" => "length [m]",
        "cost_actual" => "C_a (actual)",
        "cost_predicted" => "C_p (predicted)",
        "error_vs_actual_pct" => "|C_a − C_p| / C_a [%]",
        "error_vs_predicted_pct" => "|C_a − C_p| / C_p [%]",
        "frechet_m" => "Fréchet to planned [m]",
        "ape_pct" => "cost APE [%]",
        "off_map_samples" => "samples off the map",
        "velocity_raw" => "velocity raw mean [m/s]",
        "smoothness_raw" => "smoothness raw mean (SAL/SPARC, no unit)",
        "stability_raw" => "stability raw mean (sd of roll) [rad]",
        _ => "",
    };
    if !fixed.is_empty() {
        return fixed.to_string();
    }
    // features.csv: <feature>_L, <feature>_sd, <feature>_raw.
    for (suffix, what) in [("_L", "L"), ("_sd", "sd"), ("_raw", "raw mean")] {
        if let Some(f) = column.strip_suffix(suffix) {
            return format!("{f} {what}");
        }
    }
    column.to_string()
}

fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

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
        "<table><caption>Table 6: cost table (0 = easiest, 1 = impassable)</caption><tr><th>slope class</th><th>range [deg]</th>"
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
                p => {
                    let col = crate::report::table_png::cost_colour(cell.cost);
                    let mix = |v: u8| {
                        if p == Provenance::Measured {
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
            let fg = if cell.provenance == Provenance::NotTraversable {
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
        "**Table 6: cost table (0 = easiest, 1 = impassable)**\n\n{body}\n"
    );
    doc.para(
        "Plain: measured (at least ε samples). i: interpolated, e: extrapolated, f: fallback (paler in the HTML), \
         B: blocked land cover (cost 1), NT: attempted but not traversable (cost 1). Hover a cell for its sample count.",
    );
}

/// Writes `report.html` and `report.md` into `dir` (the output folder's staging folder).
/// `staged[k]` are platform k's staging folders (cost table, outputs).
pub fn write_report(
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
        "Run config {}, site {} ({}), locomap {}. Cost 0 is the easiest ground a platform drove, 1 impassable; \
         directions are map headings (N = up).",
        summary.config.display(),
        site.site.name,
        site.site.crs,
        env!("CARGO_PKG_VERSION")
    ));
    let _ = write!(
        doc.html,
        "<nav><a href=\"#summary\">Summary</a><a href=\"#side-by-side\">Side by side</a>"
    );
    for p in &summary.platforms {
        let _ = write!(doc.html, "<a href=\"#p-{0}\">{0}</a>", esc(&p.name));
    }
    doc.html.push_str("</nav>\n");

    summary_section(&mut doc, summary);
    side_by_side_section(&mut doc, summary, staged)?;
    for ((p, run), (ts, os)) in summary.platforms.iter().zip(platforms).zip(staged) {
        platform_section(&mut doc, p, &run.table, ts, os)?;
    }
    doc.html.push_str("</body></html>\n");
    crate::io::write_atomic(&dir.join("report.html"), doc.html.as_bytes())?;
    crate::io::write_atomic(&dir.join("report.md"), doc.md.as_bytes())?;
    Ok(())
}

/// The summary tables: per platform, and the routes against the experts (Tables 8–9).
fn summary_section(doc: &mut Doc, summary: &RunSummary) {
    doc.heading(2, "Summary", "summary");
    let header: Vec<String> = [
        "platform",
        "samples kept / total",
        "classes measured / filled / blocked",
        "validation error vs C_p [%]",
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
                    classes_of(p, &[Provenance::Measured]),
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
                    r.problem.clone().unwrap_or_default(),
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
fn platform_section(
    doc: &mut Doc,
    p: &PlatformSummary,
    table: &CostTable,
    ts: &Path,
    os: &Path,
) -> Result<()> {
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
        crate::run::join_counts(&p.dropped),
        p.table_dir.display(),
        p.output_dir.display()
    ));
    let (h, r) = read_csv(&ts.join("features.csv"))?;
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
    let (h, r) = read_csv(&ts.join("validation.csv"))?;
    doc.table(
        "Table 7: validation on held-out segments (cost actual vs predicted by the table)",
        &h,
        &r,
    );
    let v = &p.validation;
    doc.para(&format!(
        "Combined error {:.1} % of C_p ({:.1} % of C_a); over {} repeated hold-outs {:.1} ± {:.1} % of C_p.",
        v.error_vs_predicted_pct, v.error_vs_actual_pct, v.repeats, v.repeat_mean_pct, v.repeat_sd_pct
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
    for r in &p.routes {
        let csv = os.join(format!("routes_{}.csv", r.name));
        if csv.is_file() {
            let (h, rows) = read_csv(&csv)?;
            doc.table(
                &format!("Tables 8–9: route {}: planned vs experts", r.name),
                &h,
                &rows,
            );
        } else if let Some(problem) = &r.problem {
            doc.para(&format!("Route {}: {problem}.", r.name));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_lines_with_quotes_split_into_fields() {
        assert_eq!(
            split_csv_line("\"Ways (RO, DR, P)\",3,\"say \"\"hi\"\"\","),
            vec!["Ways (RO, DR, P)", "3", "say \"hi\"", ""]
        );
    }

    #[test]
    fn html_escapes_markup() {
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
    }
}
