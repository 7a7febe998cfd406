//! A platform's settings against the paper's in the report: where its table deviates from the
//! paper's configuration, or which keys the paper's method overrode, and what cost 1 means there.

use super::doc::Doc;
use crate::summary::PlatformSummary;

/// The rows (setting, value, the paper's) of a list of differences.
fn rows(d: &[crate::config::PaperDifference]) -> Vec<Vec<String>> {
    d.iter()
        .map(|d| vec![d.key.clone(), d.value.clone(), d.paper.clone()])
        .collect()
}

/// The settings the paper fixes where this platform's table differs (under `locomap`), or that
/// the paper's method overrode (under `paper`), what cost 1 means under the paper, and the
/// readers' other warnings.
pub(super) fn paper_settings(doc: &mut Doc, p: &PlatformSummary) {
    let header = ["setting", "this table", "the paper"]
        .map(String::from)
        .to_vec();
    if !p.deviations_from_paper.is_empty() {
        doc.table(
            "Settings where this table deviates from the paper's configuration (method \
             locomap; --paper builds the paper's): numbers set beside the paper's differ by \
             these",
            &header,
            &rows(&p.deviations_from_paper),
        );
    }
    if !p.overridden_by_paper.is_empty() {
        let header = ["setting", "configured", "the paper (used)"]
            .map(String::from)
            .to_vec();
        doc.table(
            "Settings of the platform config that the paper's method overrode",
            &header,
            &rows(&p.overridden_by_paper),
        );
    }
    if p.method == "paper" {
        doc.para(&format!(
            "Under the paper's method cost 1 is not traversable (§3.4): every class at cost 1, \
             saturated and never-driven ones included, is impassable on the map and in planning, \
             {:.1} % of this map's cell-headings. locomap's reading (the default) keeps a \
             saturated class drivable at cost 1, so its routes may cross terrain the paper's \
             would go around.",
            p.map.impassable_pct
        ));
    }
    // The overridden keys are in the table above; the readers' warnings follow.
    let others: Vec<&str> = p
        .warnings
        .iter()
        .map(String::as_str)
        .filter(|w| !w.starts_with("method = \"paper\" overrides "))
        .collect();
    if !others.is_empty() {
        doc.para(&format!("Warnings: {}.", others.join("; ")));
    }
}
