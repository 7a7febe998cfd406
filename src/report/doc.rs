//! The report's document builder: HTML and Markdown written side by side, so they cannot drift
//! apart, and the CSV reader that turns our own files into labelled tables.

use crate::error::{Error, Result};
use base64::Engine;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A figure: where it is now (to embed it) and where it will be (to link it).
pub(super) struct Figure {
    pub(super) caption: String,
    pub(super) staged: PathBuf,
    pub(super) final_path: PathBuf,
}

/// HTML and Markdown written side by side.
pub(super) struct Doc {
    pub(super) html: String,
    pub(super) md: String,
    /// The report's final folder, absolute: Markdown links are relative to it.
    pub(super) base: PathBuf,
}

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

impl Doc {
    pub(super) fn heading(&mut self, level: usize, text: &str, id: &str) {
        let _ = writeln!(self.html, "<h{level} id=\"{id}\">{}</h{level}>", esc(text));
        let _ = writeln!(self.md, "\n{} {text}\n", "#".repeat(level));
    }

    pub(super) fn para(&mut self, text: &str) {
        let _ = writeln!(self.html, "<p>{}</p>", esc(text));
        let _ = writeln!(self.md, "{text}\n");
    }

    /// A long table, folded in the HTML until the reader opens it.
    pub(super) fn folded_table(&mut self, caption: &str, header: &[String], rows: &[Vec<String>]) {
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
    pub(super) fn table(&mut self, caption: &str, header: &[String], rows: &[Vec<String>]) {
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
    pub(super) fn figures(&mut self, figs: &[Figure]) -> Result<()> {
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

/// Reads one of our own CSV files as labelled header + rows (through the one table reader,
/// [`crate::io::columns::read_table_text`]).
pub(super) fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let (header, rows) = crate::io::columns::read_table_text(path)?;
    Ok((header.iter().map(|h| label(h)).collect(), rows))
}

/// A table's typed columns as labelled header + rows of text, each cell as its CSV file holds
/// it ([`crate::io::table::TableColumn::cell`]).
pub(super) fn columns_text(
    columns: &[crate::io::table::TableColumn],
) -> (Vec<String>, Vec<Vec<String>>) {
    let rows = columns.first().map_or(0, |c| c.len());
    (
        columns.iter().map(|c| label(&c.name)).collect(),
        (0..rows)
            .map(|r| columns.iter().map(|c| c.cell(r)).collect())
            .collect(),
    )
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
        "sums_error_vs_actual_pct" => "ratio of sums vs C_a [%]",
        "sums_error_vs_predicted_pct" => "ratio of sums vs C_p [%]",
        "both_cost_1" => "C_a = C_p = 1 throughout",
        "frechet_m" => "Fréchet to planned [m]",
        "cost_exact" => "cost, exact integral",
        "ape_pct" => "cost APE [%]",
        "off_map_samples" => "samples off the map",
        "impassable_samples" => "samples on impassable cells",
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_escapes_markup() {
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
    }
}
