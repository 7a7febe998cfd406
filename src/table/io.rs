//! Cost-table files: `features.csv` (the paper's Table 5), `cost_table.csv` (long format),
//! `cost_table.json` (everything, for reuse), `cost_table.md` (Table 6 for reading), and the
//! reader of hand-edited partial tables for `locomap table fill`.

use super::{Bin, Bins, CostTable, LandCover, Provenance};
use crate::error::{Error, Result};
use crate::io::table::{TableColumn, write_table};
use crate::io::write_atomic;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

fn abbr_of(lcs: &[LandCover], code: u8) -> String {
    lcs.iter()
        .find(|l| l.code == code)
        .map(|l| l.abbr.clone())
        .unwrap_or_else(|| code.to_string())
}

/// `features.csv`: per class and marginal, the count and for every feature the aggregated L,
/// its σ and the mean raw value.
pub(crate) fn write_features_csv(path: &Path, table: &CostTable, bins: &Bins) -> Result<()> {
    write_table(path, &features_columns(table, bins))
}

/// The columns of `features.csv` (the report's Table 5 takes the same).
pub(crate) fn features_columns(table: &CostTable, bins: &Bins) -> Vec<TableColumn> {
    let mut rows: Vec<(String, String, &Bin)> = Vec::new();
    for lc in &table.land_covers {
        for &c in &table.slope_classes {
            if let Some(b) = bins.cells.get(&(lc.code, c)) {
                rows.push((lc.abbr.clone(), c.to_string(), b));
            }
        }
        if let Some(b) = bins.by_land_cover.get(&lc.code) {
            rows.push((lc.abbr.clone(), "all".into(), b));
        }
    }
    for &c in &table.slope_classes {
        if let Some(b) = bins.by_slope_class.get(&c) {
            rows.push(("all".into(), c.to_string(), b));
        }
    }
    rows.push(("all".into(), "all".into(), &bins.overall));
    let mut cols = vec![
        TableColumn::text("land_cover", rows.iter().map(|r| r.0.clone()).collect()),
        TableColumn::text("slope_class", rows.iter().map(|r| r.1.clone()).collect()),
        TableColumn::int("n", rows.iter().map(|r| r.2.n as i64).collect()),
    ];
    for (j, f) in table.features.iter().enumerate() {
        let name = f.as_str();
        cols.push(TableColumn::f64(
            &format!("{name}_L"),
            rows.iter().map(|r| r.2.l[j]).collect(),
            4,
        ));
        cols.push(TableColumn::f64(
            &format!("{name}_sd"),
            rows.iter().map(|r| r.2.sd[j]).collect(),
            4,
        ));
        cols.push(TableColumn::f64(
            &format!("{name}_raw"),
            rows.iter().map(|r| r.2.raw[j]).collect(),
            5,
        ));
    }
    cols
}

/// The columns that name a table's classes, one row per class in table order: `land_cover`,
/// `code`, `slope_class`, `slope_min_deg`, `slope_max_deg` (shared by `cost_table.csv`,
/// `coverage.csv` and a survey's `<stem>_classes.csv`).
pub(crate) fn class_columns(table: &CostTable) -> Vec<TableColumn> {
    let edges = &table.slope_edges_deg;
    let k_of = |c: i32| {
        table
            .slope_classes
            .iter()
            .position(|&x| x == c)
            .unwrap_or(0)
    };
    let cells = &table.cells;
    vec![
        TableColumn::text(
            "land_cover",
            cells
                .iter()
                .map(|c| abbr_of(&table.land_covers, c.land_cover))
                .collect(),
        ),
        TableColumn::int("code", cells.iter().map(|c| c.land_cover as i64).collect()),
        TableColumn::int(
            "slope_class",
            cells.iter().map(|c| c.slope_class as i64).collect(),
        ),
        TableColumn::f64(
            "slope_min_deg",
            cells.iter().map(|c| edges[k_of(c.slope_class)]).collect(),
            1,
        ),
        TableColumn::f64(
            "slope_max_deg",
            cells
                .iter()
                .map(|c| edges[k_of(c.slope_class) + 1])
                .collect(),
            1,
        ),
    ]
}

/// `cost_table.csv`: one row per class.
pub(crate) fn write_cost_table_csv(path: &Path, table: &CostTable) -> Result<()> {
    let cells = &table.cells;
    let mut cols = class_columns(table);
    cols.extend([
        TableColumn::f64("cost", cells.iter().map(|c| c.cost).collect(), 4),
        TableColumn::text(
            "provenance",
            cells
                .iter()
                .map(|c| c.provenance.as_str().to_string())
                .collect(),
        ),
        TableColumn::int("n", cells.iter().map(|c| c.n as i64).collect()),
    ]);
    // A learned model's sd (the ordinal filling has none, and the file keeps its columns).
    if cells.iter().any(|c| c.cost_sd.is_some()) {
        cols.push(TableColumn::f64(
            "cost_sd",
            cells
                .iter()
                .map(|c| c.cost_sd.unwrap_or(f64::NAN))
                .collect(),
            4,
        ));
    }
    for (j, f) in table.features.iter().enumerate() {
        cols.push(TableColumn::f64(
            &format!("{}_L", f.as_str()),
            cells
                .iter()
                .map(|c| c.l.as_ref().map(|l| l[j]).unwrap_or(f64::NAN))
                .collect(),
            4,
        ));
    }
    write_table(path, &cols)
}

/// `turn_costs.csv`: one row per land cover ([`super::turns`]); nothing when the table has no
/// turn costs.
pub(crate) fn write_turn_costs_csv(path: &Path, table: &CostTable) -> Result<()> {
    match turn_costs_columns(table) {
        Some(cols) => write_table(path, &cols),
        None => Ok(()),
    }
}

/// The columns of `turn_costs.csv`, none when the table has no turn costs (the report takes
/// the same).
pub(crate) fn turn_costs_columns(table: &CostTable) -> Option<Vec<TableColumn>> {
    let t = &table.turn_costs;
    if t.is_empty() {
        return None;
    }
    let opt = |f: fn(&super::turns::TurnCost) -> Option<f64>| -> Vec<f64> {
        t.iter().map(|x| f(x).unwrap_or(f64::NAN)).collect()
    };
    let count = |f: fn(&super::turns::TurnCost) -> usize| -> Vec<i64> {
        t.iter().map(|x| f(x) as i64).collect()
    };
    let name = |code: u8| {
        table
            .land_covers
            .iter()
            .find(|l| l.code == code)
            .map(|l| l.name.clone())
            .unwrap_or_default()
    };
    let cols = vec![
        TableColumn::text("land_cover", t.iter().map(|x| name(x.land_cover)).collect()),
        TableColumn::int("code", t.iter().map(|x| x.land_cover as i64).collect()),
        TableColumn::f64(
            "turn_cost_per_45deg",
            t.iter().map(|x| x.turn_cost).collect(),
            4,
        ),
        TableColumn::f64("estimate", opt(|x| x.estimate), 4),
        TableColumn::f64("se", opt(|x| x.se), 4),
        TableColumn::int("turning_windows", count(|x| x.turning_windows)),
        TableColumn::int("in_place_windows", count(|x| x.in_place_windows)),
        TableColumn::int("straight_windows", count(|x| x.straight_windows)),
        TableColumn::f64("straight_speed_mps", opt(|x| x.straight_speed_mps), 3),
        TableColumn::f64("turned_deg", t.iter().map(|x| x.turned_deg).collect(), 1),
        TableColumn::text(
            "provenance",
            t.iter()
                .map(|x| x.provenance.as_str().to_string())
                .collect(),
        ),
    ];
    Some(cols)
}

/// `cost_table.json`: the whole table with weights, limits, scaling and config hash.
pub(crate) fn write_cost_table_json(path: &Path, table: &CostTable) -> Result<()> {
    let text = serde_json::to_string_pretty(table)
        .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    write_atomic(path, format!("{text}\n").as_bytes())
}

/// Reads a `cost_table.json`.
pub fn read_cost_table_json(path: &Path) -> Result<CostTable> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let table: CostTable = serde_json::from_str(&text).map_err(|e| {
        Error::input(
            path,
            format!("line {}, column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    table
        .check()
        .map_err(|(place, message)| Error::input(path, place, message))?;
    Ok(table)
}

/// The marker a filled or ruled cell carries in the Markdown and PNG renderings.
pub fn marker(p: Provenance) -> &'static str {
    match p {
        Provenance::Measured => "",
        Provenance::Saturated => "s",
        Provenance::OverLimit => "L",
        Provenance::Interpolated => "i",
        Provenance::Extrapolated => "e",
        Provenance::Fallback => "f",
        Provenance::Blocked => "B",
        Provenance::NotTraversable => "NT",
        Provenance::Predicted(_) => "p",
    }
}

/// `cost_table.md`: slope classes as rows (steepest uphill first), land covers as columns.
pub(crate) fn cost_table_markdown(table: &CostTable) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Cost table: {}\n", table.platform);
    if let Some(m) = &table.model {
        let w: Vec<String> = m
            .features
            .iter()
            .zip(&m.weights)
            .map(|(f, w)| format!("{} {w}", f.as_str()))
            .collect();
        let _ = writeln!(
            s,
            "Profile `{}` (weights: {}); ε = {} samples.\n",
            m.profile,
            w.join(", "),
            table.min_samples
        );
    }
    s.push_str("| slope class | range [deg] |");
    for lc in &table.land_covers {
        let _ = write!(s, " {} |", lc.abbr);
    }
    s.push_str("\n|---|---|");
    for _ in &table.land_covers {
        s.push_str("---:|");
    }
    s.push('\n');
    for (k, &c) in table.slope_classes.iter().enumerate().rev() {
        let _ = write!(
            s,
            "| {c} | [{}, {}) |",
            table.slope_edges_deg[k],
            table.slope_edges_deg[k + 1]
        );
        for lc in &table.land_covers {
            let cell = table.cell(lc.code, c);
            let text = match cell {
                Some(cell) => match cell.provenance {
                    Provenance::Blocked => "B".to_string(),
                    Provenance::NotTraversable => "NT".to_string(),
                    Provenance::OverLimit => "L".to_string(),
                    Provenance::Measured => format!("{:.2}", cell.cost),
                    p => format!("{:.2} {}", cell.cost, marker(p)),
                },
                None => String::new(),
            };
            let _ = write!(s, " {text} |");
        }
        s.push('\n');
    }
    s.push_str(
        "\nPlain: measured (≥ ε samples). s: saturated (measured, F ≥ 1 capped to 1; \
         drivable), i: interpolated, e: extrapolated, f: fallback (never driven; impassable on \
         the map unless `map.unknown` gives a cost). Impassable: B blocked land cover, NT \
         attempted but not traversable, L a feature at or above its safety limit ρ.\n",
    );
    if let Some(m) = table.cells.iter().find_map(|c| match c.provenance {
        Provenance::Predicted(m) => Some(m),
        _ => None,
    }) {
        let _ = writeln!(
            s,
            "p: predicted by the `{m}` cost model (`[table] fill_model`), its sd in \
             cost_table.csv."
        );
    }
    s
}

/// A partial table read for filling: known costs and "not traversable" marks.
#[derive(Debug, Clone, Default)]
pub struct PartialTable {
    /// Known costs by (land-cover code, slope class), with their provenance: measured,
    /// saturated or over-limit (a row saying so; plain costs are measured).
    pub known: BTreeMap<(u8, i32), (f64, Provenance)>,
    /// Classes marked "attempted but not traversable".
    pub attempted: BTreeSet<(u8, i32)>,
    /// Land covers named in the file (codes), in first-seen order.
    pub land_covers: Vec<LandCover>,
    /// Slope-class edges [deg]: from the file's `slope_min_deg`/`slope_max_deg` columns, or
    /// the `default_edges` given to [`read_partial`] when it has none.
    pub slope_edges_deg: Vec<f64>,
}

/// Reads a cost table: a `cost_table.json` as written, or a long CSV/Parquet (`land_cover`,
/// `slope_class`, `cost` [, `provenance`, `slope_min_deg`, `slope_max_deg`]) whose unknown
/// cells are filled by the table rules (extrapolation on, fallback 1). The slope edges come
/// from the table (JSON, or the CSV's min/max columns); a CSV without them is read with
/// `default_edges`. `platform` names the table where the file does not.
pub(crate) fn load_table(
    path: &Path,
    legend: &[LandCover],
    default_edges: &[f64],
    platform: &str,
) -> Result<CostTable> {
    if path.extension().is_some_and(|e| e == "json") {
        return read_cost_table_json(path);
    }
    let partial = read_partial(path, Some(legend), default_edges)?;
    let rules = super::FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };
    let mut t = super::fill_partial(
        legend,
        &partial.slope_edges_deg,
        &partial.known,
        &partial.attempted,
        rules,
    );
    t.platform = platform.to_string();
    Ok(t)
}

/// Slope edges from a long table's `slope_min_deg`/`slope_max_deg` columns: each class's
/// interval, classes contiguous and numbered as [`crate::terrain::slope_classes`] numbers them.
fn edges_from_columns(
    path: &Path,
    classes: &[String],
    lo: &[String],
    hi: &[String],
) -> Result<Vec<f64>> {
    let mut by_class: BTreeMap<i32, (f64, f64)> = BTreeMap::new();
    for r in 0..classes.len() {
        let place = |col: &str| format!("row {} (line {}), column `{col}`", r + 1, r + 2);
        let num = |col: &str, s: &str| -> Result<f64> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::input(path, place(col), format!("`{s}` is not a number")))
        };
        let sc: i32 = classes[r].parse().map_err(|_| {
            Error::input(
                path,
                place("slope_class"),
                format!("`{}` is not an integer slope class", classes[r]),
            )
        })?;
        let iv = (num("slope_min_deg", &lo[r])?, num("slope_max_deg", &hi[r])?);
        if *by_class.entry(sc).or_insert(iv) != iv {
            return Err(Error::input(
                path,
                place("slope_min_deg"),
                format!("slope class {sc} has two different intervals"),
            ));
        }
    }
    let mut edges: Vec<f64> = by_class
        .values()
        .next()
        .map(|v| vec![v.0])
        .unwrap_or_default();
    for (&(a, b), &(c, _)) in by_class.values().zip(by_class.values().skip(1)) {
        if b != c || a >= b {
            return Err(Error::input(
                path,
                "columns `slope_min_deg`, `slope_max_deg`",
                format!(
                    "slope classes must be contiguous increasing intervals; [{a}, {b}) is followed by one starting at {c}"
                ),
            ));
        }
    }
    edges.extend(by_class.values().map(|v| v.1));
    let numbered = crate::terrain::slope_classes(&edges);
    if edges.len() < 3 || numbered != by_class.keys().copied().collect::<Vec<_>>() {
        return Err(Error::input(
            path,
            "column `slope_class`",
            format!(
                "classes {:?} do not match their intervals (edges {edges:?} number the classes {numbered:?}; class 0 holds 0°)",
                by_class.keys().collect::<Vec<_>>()
            ),
        ));
    }
    Ok(edges)
}

/// Reads a long-format table (`land_cover`, `slope_class`, `cost`, optional `provenance`).
/// `land_cover` is a legend abbreviation or code; an empty `cost` is unknown. Cells whose
/// provenance says they were filled are read as unknown and filled again; `not_traversable`
/// (with or without a cost) marks the class as attempted; `saturated` and `over_limit` keep
/// their cost and provenance (drivable at 1, impassable); `blocked` rows are read as unknown
/// (blocking is the legend's, and refills the whole column).
///
/// Long: one pass over the rows with a message per column that can be wrong.
pub fn read_partial(
    path: &Path,
    legend: Option<&[LandCover]>,
    default_edges: &[f64],
) -> Result<PartialTable> {
    let (req, opt) = crate::io::columns::read_text_columns(
        path,
        &["land_cover", "slope_class", "cost"],
        &["provenance", "slope_min_deg", "slope_max_deg"],
    )?;
    let (lcs, scs, costs) = (&req[0], &req[1], &req[2]);
    let prov = &opt[0];
    let slope_edges_deg = match (&opt[1], &opt[2]) {
        (Some(lo), Some(hi)) => edges_from_columns(path, scs, lo, hi)?,
        _ => default_edges.to_vec(),
    };
    let classes = crate::terrain::slope_classes(&slope_edges_deg);
    let mut out = PartialTable {
        slope_edges_deg,
        ..Default::default()
    };
    for r in 0..lcs.len() {
        let place = |col: &str| format!("row {} (line {}), column `{col}`", r + 1, r + 2);
        let name = &lcs[r];
        let lc = match legend {
            Some(legend) => legend
                .iter()
                .find(|l| &l.abbr == name || l.code.to_string() == *name)
                .cloned()
                .ok_or_else(|| {
                    Error::input(
                        path,
                        place("land_cover"),
                        format!("`{name}` is not in the site legend"),
                    )
                })?,
            None => {
                let code = match name.parse::<u8>() {
                    Ok(c) => c,
                    Err(_) => match out.land_covers.iter().find(|l| &l.abbr == name) {
                        Some(l) => l.code,
                        None => (1..=254u8)
                            .find(|c| !out.land_covers.iter().any(|l| l.code == *c))
                            .ok_or_else(|| {
                                Error::input(path, place("land_cover"), "more than 254 land covers")
                            })?,
                    },
                };
                LandCover {
                    code,
                    abbr: name.clone(),
                    name: name.clone(),
                    blocked: false,
                }
            }
        };
        if !out.land_covers.iter().any(|l| l.code == lc.code) {
            out.land_covers.push(lc.clone());
        }
        let sc: i32 = scs[r].parse().map_err(|_| {
            Error::input(
                path,
                place("slope_class"),
                format!("`{}` is not an integer slope class", scs[r]),
            )
        })?;
        if !classes.contains(&sc) {
            return Err(Error::input(
                path,
                place("slope_class"),
                format!("{sc} is not a slope class (have {:?})", classes),
            ));
        }
        let p = prov.as_ref().map(|p| p[r].as_str()).unwrap_or("");
        let given = p.parse::<Provenance>().ok();
        if given == Some(Provenance::NotTraversable) {
            out.attempted.insert((lc.code, sc));
            continue;
        }
        let read_again = given.is_some_and(|p| p.is_filled() || p == Provenance::Blocked);
        if costs[r].is_empty() || read_again {
            continue;
        }
        let c: f64 = costs[r].parse().map_err(|_| {
            Error::input(
                path,
                place("cost"),
                format!("`{}` is not a number", costs[r]),
            )
        })?;
        if !(0.0..=1.0).contains(&c) {
            return Err(Error::input(
                path,
                place("cost"),
                format!("{c} is outside [0, 1]"),
            ));
        }
        let kind = match given {
            Some(k @ (Provenance::Saturated | Provenance::OverLimit)) => k,
            _ => Provenance::Measured,
        };
        if out.known.insert((lc.code, sc), (c, kind)).is_some() {
            return Err(Error::input(
                path,
                place("slope_class"),
                format!("class ({name}, {sc}) appears twice"),
            ));
        }
    }
    Ok(out)
}
