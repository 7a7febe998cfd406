//! Comparing routes on a layered map (METHOD.md §10, the paper's Tables 8–9): the cost of any
//! polyline (`Σ C(t_i) d_i`, heading-aware, sampled at half-cell spacing: the paper's), the
//! same cost integrated exactly over the cells each segment crosses (a named extra column: the
//! planner's own measure, which the samples miss on zigzags), the discrete Fréchet distance
//! after resampling both paths to equal spacing, lengths, and the cost APE.

use super::LayeredMap;
use geo::line_measures::FrechetDistance;
use geo::{Euclidean, LineString};

/// Points at exactly `spacing` metres of arc length along `line` (and its last point).
pub fn resample(line: &[(f64, f64)], spacing: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let Some(&first) = line.first() else {
        return out;
    };
    out.push(first);
    let mut next = spacing;
    let mut walked = 0.0;
    for w in line.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let seg = (x1 - x0).hypot(y1 - y0);
        while seg > 0.0 && next <= walked + seg {
            let u = (next - walked) / seg;
            out.push((x0 + u * (x1 - x0), y0 + u * (y1 - y0)));
            next += spacing;
        }
        walked += seg;
    }
    let last = line[line.len() - 1];
    if out
        .last()
        .is_some_and(|p| (p.0 - last.0).hypot(p.1 - last.1) > 1e-9)
    {
        out.push(last);
    }
    out
}

/// Polyline length [m].
pub fn length_m(line: &[(f64, f64)]) -> f64 {
    line.windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .sum()
}

/// A named polyline (an expert path, or the planned route) in the map's CRS.
pub(crate) type NamedLine = (String, Vec<(f64, f64)>);

/// What a polyline costs on a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathCost {
    /// Σ C(t_i) d_i.
    pub cost: f64,
    /// ∫ C ds over the polyline, exactly ([`exact_cost`]).
    pub exact: f64,
    /// Samples on nodata or off the map (counted as cost 1).
    pub off_map: usize,
    /// Samples on cells impassable in the path's heading (counted as cost 1, the paper's "not
    /// traversable").
    pub impassable: usize,
}

/// Cost of a polyline on the map, with how many of its samples fell off the map, on nodata or
/// on impassable cells (those count as cost 1).
pub(crate) fn path_cost(map: &LayeredMap, line: &[(f64, f64)]) -> PathCost {
    let pts = resample(line, map.grid.cell_m / 2.0);
    let headings = crate::heading::Headings::new(map.headings);
    let (mut bad, mut blocked) = (0, 0);
    let mut cost_at = |k: usize, (x, y): (f64, f64)| -> f64 {
        match map.grid.cell_of(x, y) {
            Some((c, r)) => {
                let v = map.cost(k, r * map.grid.cols + c) as f64;
                if v.is_finite() {
                    v
                } else {
                    if v.is_nan() {
                        bad += 1;
                    } else {
                        blocked += 1;
                    }
                    1.0
                }
            }
            None => {
                bad += 1;
                1.0
            }
        }
    };
    let mut total = 0.0;
    for w in pts.windows(2) {
        let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        let d = dx.hypot(dy);
        if d == 0.0 {
            continue;
        }
        let k = headings.layer_of(dx, dy);
        total += d * (cost_at(k, w[0]) + cost_at(k, w[1])) / 2.0;
    }
    PathCost {
        cost: total,
        exact: exact_cost(map, line),
        off_map: bad,
        impassable: blocked,
    }
}

/// The cost of a polyline integrated exactly: for each segment, the length of it inside each
/// cell times that cell's cost in the segment's heading layer (the nearest of the map's
/// headings, as the planner's steps and segments take), with a cell off the map, on nodata or
/// impassable in that heading at cost 1 (as [`path_cost`] counts its samples there). For a
/// route of cell-centre vertices this is the planner's cost (`any_angle::segment_cost`, grid
/// steps included) without its distance weight.
///
/// The pieces are found by their parameters: every t in (0, 1) where the segment crosses a
/// column or row boundary, sorted; the cell of a piece is the one holding its midpoint, so a
/// corner passed exactly gives a piece of length 0 to neither side cell.
pub(crate) fn exact_cost(map: &LayeredMap, line: &[(f64, f64)]) -> f64 {
    let g = &map.grid;
    let headings = crate::heading::Headings::new(map.headings);
    let mut ts = Vec::new();
    let mut total = 0.0;
    for w in line.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let length = (x1 - x0).hypot(y1 - y0);
        if length == 0.0 {
            continue;
        }
        let k = headings.layer_of(x1 - x0, y1 - y0);
        // Grid units: u east from the west edge, v south from the north edge.
        let (u0, v0) = ((x0 - g.min_x) / g.cell_m, (g.max_y - y0) / g.cell_m);
        let (u1, v1) = ((x1 - g.min_x) / g.cell_m, (g.max_y - y1) / g.cell_m);
        ts.clear();
        ts.push(0.0);
        // Off the grid every piece costs 1: only the grid's own boundaries cut the segment.
        for (a, b, n) in [(u0, u1, g.cols), (v0, v1, g.rows)] {
            let (lo, hi) = (a.min(b), a.max(b));
            let mut edge = (lo.floor() + 1.0).max(0.0);
            while edge < hi && edge <= n as f64 {
                ts.push((edge - a) / (b - a));
                edge += 1.0;
            }
        }
        ts.push(1.0);
        ts.sort_by(f64::total_cmp);
        for p in ts.windows(2) {
            let (t_in, t_out) = (p[0], p[1]);
            if t_out <= t_in {
                continue;
            }
            let t = (t_in + t_out) / 2.0;
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            let v = g
                .cell_of(x, y)
                .map_or(f64::NAN, |(c, r)| map.cost(k, r * g.cols + c) as f64);
            total += (t_out - t_in) * length * if v.is_finite() { v } else { 1.0 };
        }
    }
    total
}

/// Discrete Fréchet distance between two paths after resampling both to `spacing` metres.
pub fn frechet_m(a: &[(f64, f64)], b: &[(f64, f64)], spacing: f64) -> f64 {
    let ls = |p: &[(f64, f64)]| LineString::from(resample(p, spacing));
    Euclidean.frechet_distance(&ls(a), &ls(b))
}

/// |C_expert − C_planned| / C_planned · 100.
pub fn ape_pct(expert: f64, planned: f64) -> f64 {
    (expert - planned).abs() / planned * 100.0
}

/// One row of the paper's Tables 8–9.
#[derive(Debug, Clone, PartialEq)]
pub struct PathRow {
    /// "planned" or the expert file's stem.
    pub name: String,
    /// Length [m].
    pub length_m: f64,
    /// Σ C(t_i) d_i along the path on the map (the paper's, sampled).
    pub cost: f64,
    /// ∫ C ds along the path, exactly over the cells it crosses ([`exact_cost`]).
    pub cost_exact: f64,
    /// Fréchet distance to the planned route [m] (0 for the planned route itself).
    pub frechet_m: f64,
    /// |C − C_planned| / C_planned · 100.
    pub ape_pct: f64,
    /// Samples of the path on nodata or off the map (counted as cost 1).
    pub off_map_samples: usize,
    /// Samples of the path on impassable cells (counted as cost 1).
    pub impassable_samples: usize,
}

/// The planned route (first row) and every expert path, on the same map.
pub(crate) fn compare_paths(
    map: &LayeredMap,
    planned: &[(f64, f64)],
    experts: &[(String, Vec<(f64, f64)>)],
    spacing: f64,
) -> Vec<PathRow> {
    let p = path_cost(map, planned);
    let mut rows = vec![PathRow {
        name: "planned".into(),
        length_m: length_m(planned),
        cost: p.cost,
        cost_exact: p.exact,
        frechet_m: 0.0,
        ape_pct: 0.0,
        off_map_samples: p.off_map,
        impassable_samples: p.impassable,
    }];
    for (name, line) in experts {
        let e = path_cost(map, line);
        rows.push(PathRow {
            name: name.clone(),
            length_m: length_m(line),
            cost: e.cost,
            cost_exact: e.exact,
            frechet_m: frechet_m(planned, line, spacing),
            ape_pct: ape_pct(e.cost, p.cost),
            off_map_samples: e.off_map,
            impassable_samples: e.impassable,
        });
    }
    rows
}

/// Writes the rows as CSV (`path, length_m, cost, frechet_m, ape_pct, off_map_samples,
/// impassable_samples, cost_exact`: the paper's columns, then ours).
pub fn write_rows(path: &std::path::Path, rows: &[PathRow]) -> crate::Result<()> {
    crate::io::table::write_table(path, &row_columns(rows))
}

/// The columns [`write_rows`] writes (the report's Tables 8–9 take the same).
pub(crate) fn row_columns(rows: &[PathRow]) -> Vec<crate::io::table::TableColumn> {
    use crate::io::table::TableColumn;
    vec![
        TableColumn::text("path", rows.iter().map(|r| r.name.clone()).collect()),
        TableColumn::f64("length_m", rows.iter().map(|r| r.length_m).collect(), 1),
        TableColumn::f64("cost", rows.iter().map(|r| r.cost).collect(), 2),
        TableColumn::f64("frechet_m", rows.iter().map(|r| r.frechet_m).collect(), 1),
        TableColumn::f64("ape_pct", rows.iter().map(|r| r.ape_pct).collect(), 2),
        TableColumn::int(
            "off_map_samples",
            rows.iter().map(|r| r.off_map_samples as i64).collect(),
        ),
        TableColumn::int(
            "impassable_samples",
            rows.iter().map(|r| r.impassable_samples as i64).collect(),
        ),
        TableColumn::f64("cost_exact", rows.iter().map(|r| r.cost_exact).collect(), 2),
    ]
}

#[cfg(test)]
#[path = "compare_tests.rs"]
mod tests;
