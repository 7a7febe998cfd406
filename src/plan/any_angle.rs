//! Any-angle routes (issue 34 §1): the grid route pulled taut. A segment between two cell
//! centres runs at any bearing and is charged exactly by the cells it crosses: the length of the
//! segment inside each cell times that cell's cost in the segment's heading layer (the nearest
//! of the map's headings, as a grid step's layer is: so every grid step is a segment costed
//! alike, and a taut route is never costlier than the grid route it came from). A segment may
//! not pass through the inside of a cell that is impassable or nodata in its heading; a cell it
//! touches only at a corner is not crossed (length 0), as a diagonal grid step does not cross
//! the two cells beside it.
//!
//! The pass is greedy: from each vertex it takes the farthest later vertex of the grid route
//! whose straight segment is allowed and costs no more than the grid steps it replaces, looking
//! ahead until [`LOOKAHEAD`] vertices in a row fail. So it never raises the cost, and is not
//! optimal among any-angle routes (Theta* would search them; docs/method.md says what this
//! leaves).
//!
//! Nearest layer, not interpolated between the two nearest: interpolation would cost a knight
//! move on an 8-heading map differently from the grid step the search charged, and the taut
//! route could then be costlier than its grid route under the grid's own costs.

use super::turns::TurnCosts;
use super::{LayeredMap, PlanOptions, Route};

/// Later vertices that may fail in a row before the search from a vertex stops.
pub const LOOKAHEAD: usize = 16;

/// Relative slack when comparing a segment's cost with the grid steps it replaces: the two are
/// the same sum in a different order where a segment retraces grid steps (e.g. three steps N).
const SLACK: f64 = 1e-12;

/// The cost and length [m] of the straight segment between the centres of cells `a` and `b`,
/// or `None` where it crosses a cell it may not (impassable, nodata, off the map).
///
/// The traversal (a supercover walk, Amanatides & Woo) decides which boundary comes next in
/// exact integer arithmetic: in cell units from the centre of `a`, the k-th column boundary
/// lies at t = (2k + 1) / (2 |dc|), the k-th row boundary at (2k + 1) / (2 |dr|); equal t is
/// a corner, passed diagonally.
pub(crate) fn segment_cost(
    map: &LayeredMap,
    a: usize,
    b: usize,
    opts: &PlanOptions,
) -> Option<(f64, f64)> {
    let cols = map.grid.cols as i64;
    let (ac, ar) = (a as i64 % cols, a as i64 / cols);
    let (bc, br) = (b as i64 % cols, b as i64 / cols);
    let (dc, dr) = (bc - ac, br - ar);
    let length = ((dc * dc + dr * dr) as f64).sqrt() * map.grid.cell_m;
    if dc == 0 && dr == 0 {
        return Some((0.0, 0.0));
    }
    let k = map.layer_of(dc as i32, dr as i32);
    let (nc, nr) = (dc.unsigned_abs() as i64, dr.unsigned_abs() as i64);
    let (sc, sr) = (dc.signum(), dr.signum());
    let (mut c, mut r) = (ac, ar);
    // Boundaries passed so far in each direction, and the t where the walk entered the cell.
    let (mut ic, mut ir) = (0i64, 0i64);
    let mut t_in = 0.0;
    let mut weighted = 0.0;
    loop {
        // The next column boundary at (2 ic + 1) / (2 nc), the next row one at (2 ir + 1) / (2 nr).
        let col_next = (ic < nc).then_some(2 * ic + 1);
        let row_next = (ir < nr).then_some(2 * ir + 1);
        let (step_c, step_r, t_out) = match (col_next, row_next) {
            (None, None) => (false, false, 1.0),
            (Some(x), None) => (true, false, x as f64 / (2 * nc) as f64),
            (None, Some(y)) => (false, true, y as f64 / (2 * nr) as f64),
            (Some(x), Some(y)) => {
                // x / (2 nc) against y / (2 nr), cross-multiplied.
                let (lhs, rhs) = (x * nr, y * nc);
                let t = if lhs <= rhs {
                    x as f64 / (2 * nc) as f64
                } else {
                    y as f64 / (2 * nr) as f64
                };
                (lhs <= rhs, rhs <= lhs, t)
            }
        };
        let cell = (r * cols + c) as usize;
        let cost = map.cost(k, cell) as f64;
        // NaN (nodata) is not below the threshold either.
        let allowed = cost < opts.impassable;
        if !allowed {
            return None;
        }
        weighted += (t_out - t_in) * cost;
        if !step_c && !step_r {
            break;
        }
        if step_c {
            c += sc;
            ic += 1;
        }
        if step_r {
            r += sr;
            ir += 1;
        }
        if c < 0 || r < 0 || c >= cols || r >= map.grid.rows as i64 {
            return None;
        }
        t_in = t_out;
    }
    Some((length * (weighted + opts.distance_weight), length))
}

/// The bearing changes of a polyline of cell centres: the vertices where the direction of
/// travel changes, and the summed change in units of 45° (the smaller angle at each).
pub fn bearing_changes(map: &LayeredMap, cells: &[usize]) -> (usize, f64) {
    vertex_turns(map, cells)
        // Straight on: below 1e-9 rad of change.
        .filter(|&(_, units)| units > 1e-9f64.to_degrees() / 45.0)
        .fold((0, 0.0), |(n, sum), (_, units)| (n + 1, sum + units))
}

/// The turn penalty of a polyline: at every vertex, the turn cost there times the change of
/// bearing in units of 45° (as the grid search charges its 45° turns).
pub fn turn_penalty(map: &LayeredMap, cells: &[usize], turns: &TurnCosts) -> f64 {
    vertex_turns(map, cells)
        .map(|(cell, units)| turns.at(cell) * units)
        .sum()
}

/// Each inner vertex of a polyline of cells with its change of bearing in units of 45° (the
/// smaller angle between the segments in and out).
fn vertex_turns<'a>(
    map: &LayeredMap,
    cells: &'a [usize],
) -> impl Iterator<Item = (usize, f64)> + 'a {
    let cols = map.grid.cols as i64;
    let dir = move |a: usize, b: usize| {
        (
            (b as i64 % cols - a as i64 % cols) as f64,
            (b as i64 / cols - a as i64 / cols) as f64,
        )
    };
    cells.windows(3).map(move |w| {
        let (u, v) = (dir(w[0], w[1]), dir(w[1], w[2]));
        let angle = (u.0 * v.1 - u.1 * v.0).atan2(u.0 * v.0 + u.1 * v.1).abs();
        (w[1], angle.to_degrees() / 45.0)
    })
}

/// A taut route and what it saved.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Taut {
    /// The route through its vertices (`cells` are the vertices; `cost` the segments' sum,
    /// plus the turn penalty when planned with turn costs, as a grid route's).
    pub route: Route,
    /// The turn penalty of the vertices, when planned with turn costs.
    pub turn_penalty: Option<f64>,
    /// Whether the grid route was kept (the taut one, with its turns, was not cheaper).
    pub kept_grid: bool,
}

/// Pulls a grid route taut (the module header): vertices are cells of `grid`, each segment no
/// costlier than the grid steps it replaces. With turn costs (`turns`: the costs and the grid
/// route's penalty, which its `cost` includes) the taut route's segments plus its own turn
/// penalty must not exceed the grid route's cost, else the grid route is returned
/// (`kept_grid`).
pub(crate) fn pull_taut(
    map: &LayeredMap,
    grid: &Route,
    opts: &PlanOptions,
    turns: Option<(&TurnCosts, f64)>,
) -> Taut {
    let kept = || Taut {
        route: grid.clone(),
        turn_penalty: turns.map(|(_, p)| p),
        kept_grid: true,
    };
    let Some((vertices, cost, length_m)) = taut_vertices(map, &grid.cells, opts) else {
        return kept();
    };
    let penalty = turns.map(|(t, _)| turn_penalty(map, &vertices, t));
    let total = cost + penalty.unwrap_or(0.0);
    if turns.is_some() && total > grid.cost {
        return kept();
    }
    Taut {
        route: Route {
            cells: vertices,
            cost: total,
            length_m,
            expanded: grid.expanded,
        },
        turn_penalty: penalty,
        kept_grid: false,
    }
}

/// The greedy pass over a grid route's cells: the vertices, the segments' cost and length.
/// `None` where a grid step is not a segment the map allows (cannot happen for a route the
/// search found on the same map and options).
fn taut_vertices(
    map: &LayeredMap,
    cells: &[usize],
    opts: &PlanOptions,
) -> Option<(Vec<usize>, f64, f64)> {
    // prefix[j]: the grid route's cost from its start to vertex j, as segments (each grid
    // step is one).
    let mut prefix = vec![0.0; cells.len()];
    for j in 1..cells.len() {
        prefix[j] = prefix[j - 1] + segment_cost(map, cells[j - 1], cells[j], opts)?.0;
    }
    let mut vertices = cells[..cells.len().min(1)].to_vec();
    let (mut cost, mut length) = (0.0, 0.0);
    let mut i = 0;
    while i + 1 < cells.len() {
        let mut best = (i + 1, segment_cost(map, cells[i], cells[i + 1], opts)?);
        let mut misses = 0;
        for j in i + 2..cells.len() {
            let replaced = prefix[j] - prefix[i];
            match segment_cost(map, cells[i], cells[j], opts) {
                Some(s) if s.0 <= replaced * (1.0 + SLACK) => {
                    best = (j, s);
                    misses = 0;
                }
                _ => {
                    misses += 1;
                    if misses >= LOOKAHEAD {
                        break;
                    }
                }
            }
        }
        let (j, (c, l)) = best;
        vertices.push(cells[j]);
        cost += c;
        length += l;
        i = j;
    }
    Some((vertices, cost, length))
}

#[cfg(test)]
#[path = "any_angle_tests.rs"]
mod tests;
