//! Planning on layered cost maps (METHOD.md §10): A* over cells, 8-connected (16 optional), the
//! step a → b with heading d costing `dist · (C_d(a) + C_d(b)) / 2` (+ a distance weight), cells
//! impassable in that heading (the map's own mark, or an optional threshold), or nodata, never
//! entered.
//!
//! The heuristic is a lower bound on the path length to the goal (octile distance with 8
//! neighbours, the straight line with 16) times the cheapest cost per metre any step can have
//! (the map's minimum cost plus the distance weight). Every step costs at least that per metre and
//! no path is shorter than that bound, so it never overestimates: A* returns an optimal route. It
//! is also consistent (the bound obeys the triangle inequality for every move), so f never
//! decreases along the search. When the cheapest cost is 0 and there is no distance weight the
//! heuristic is 0 and the search is Dijkstra's: still optimal, only slower.

pub mod any_angle;
pub mod blocking;
pub mod compare;
pub mod costdist;
mod costs;
mod endpoint;
pub(crate) mod landmarks;
#[cfg(test)]
mod landmarks_tests;
pub(crate) mod query;
mod read;
mod search;
pub mod turns;
mod two_way;
#[cfg(test)]
mod two_way_tests;

pub use costs::{Costs, Precision};
use costs::{IMPASSABLE_CODE, code_table, quantise};
pub use endpoint::{Endpoint, SNAP_RADIUS_CELLS, cell_on_grid, resolve_endpoint};
pub(crate) use read::heading_bands;

use crate::grid::GridSpec;

/// A map loaded for planning: one layer per heading (or one for every heading).
///
/// Costs are stored interleaved, `cell · headings + k`, so a cell's costs for every heading
/// share a cache line: the search touches one line per neighbour instead of one per layer array.
#[derive(Debug, Clone)]
pub struct LayeredMap {
    /// The map's grid.
    pub grid: GridSpec,
    /// Number of heading layers (1: the same cost in every direction).
    pub headings: usize,
    /// Costs, cell-major and heading-minor; +∞ for impassable, NaN for nodata.
    pub costs: Costs,
}

impl LayeredMap {
    /// A map from row-major layers (one per heading, all of the grid's size).
    pub fn from_layers(grid: GridSpec, layers: Vec<Vec<f32>>) -> Self {
        let (n, h) = (grid.cols * grid.rows, layers.len());
        let mut costs = vec![f32::NAN; n * h];
        for (k, l) in layers.iter().enumerate() {
            for (i, &v) in l.iter().enumerate().take(n) {
                costs[i * h + k] = v;
            }
        }
        Self {
            grid,
            headings: h,
            costs: Costs::Float32(costs),
        }
    }

    /// Adds `k` · `sd[cell]` to every finite cost of every heading (`plan --risk K`: a cost
    /// the table is less sure of weighs more). Float32 costs only; quantised ones are left.
    pub(crate) fn add_risk(&mut self, sd: &[f32], k: f32) {
        let h = self.headings;
        if let Costs::Float32(costs) = &mut self.costs {
            for (i, &s) in sd.iter().enumerate() {
                for c in &mut costs[i * h..(i + 1) * h] {
                    if c.is_finite() {
                        *c += k * s;
                    }
                }
            }
        }
    }

    /// The same map with its costs quantised to UInt8 codes in 254 steps from 0 to the largest
    /// finite cost.
    pub fn quantised(&self) -> Self {
        let n = self.costs.len();
        let max = (0..n)
            .map(|j| self.costs.get(j))
            .filter(|v| v.is_finite())
            .fold(0.0f32, f32::max);
        let step = max / 253.0;
        Self {
            grid: self.grid,
            headings: self.headings,
            costs: Costs::Quantised {
                codes: (0..n).map(|j| quantise(self.costs.get(j), step)).collect(),
                step,
                lut: Box::new(code_table(step)),
            },
        }
    }

    /// The layer index for a step (dc, dr) in grid units (row grows southwards).
    #[inline]
    pub(crate) fn layer_of(&self, dc: i32, dr: i32) -> usize {
        crate::heading::Headings::new(self.headings).layer_of(dc as f64, -dr as f64)
    }

    /// Cost of cell `i` in layer `k` (NaN for nodata).
    #[inline]
    pub fn cost(&self, k: usize, i: usize) -> f32 {
        self.costs.get(i * self.headings + k)
    }

    /// Smallest cost over all layers and cells with data.
    pub(crate) fn min_cost(&self) -> f64 {
        let min = match &self.costs {
            Costs::Float32(v) => v
                .iter()
                .filter(|v| v.is_finite())
                .fold(f32::INFINITY, |a, &b| a.min(b)),
            Costs::Quantised { codes, lut, .. } => codes
                .iter()
                .filter(|&&c| c < IMPASSABLE_CODE)
                .fold(f32::INFINITY, |a, &c| a.min(lut[c as usize])),
        };
        min.max(0.0) as f64
    }

    /// The two-way search (`two_way::two_way`, exchanging every `round` expansions) on this
    /// map's costs, whichever way they are held.
    fn search_two_way(
        &self,
        ends: (usize, usize),
        opts: &PlanOptions,
        round: usize,
    ) -> Option<(Vec<usize>, usize)> {
        match &self.costs {
            Costs::Float32(v) => two_way::two_way(self, v.as_slice(), ends, opts, round),
            Costs::Quantised { codes, lut, .. } => {
                two_way::two_way(self, &search::Coded { codes, lut }, ends, opts, round)
            }
        }
    }

    /// Runs the search on this map's costs, whichever way they are held.
    fn search<const FORWARD: bool>(
        &self,
        sources: &[usize],
        opts: &PlanOptions,
        h: impl Fn(usize, usize) -> f64,
        stop: search::Stop,
    ) -> Option<search::Searched> {
        match &self.costs {
            Costs::Float32(v) => {
                search::search::<_, FORWARD>(self, v.as_slice(), sources, opts, h, stop)
            }
            Costs::Quantised { codes, lut, .. } => {
                let coded = search::Coded { codes, lut };
                search::search::<_, FORWARD>(self, &coded, sources, opts, h, stop)
            }
        }
    }

    /// The cost of the step from cell `a` by move `m` (f64, as the search computes it).
    fn step(&self, a: usize, m: &search::Move, opts: &PlanOptions) -> Option<f64> {
        let (hl, imp, dw) = (self.headings, opts.impassable, opts.distance_weight);
        match &self.costs {
            Costs::Float32(v) => search::edge(v.as_slice(), hl, a, m, imp, dw),
            Costs::Quantised { codes, lut, .. } => {
                search::edge(&search::Coded { codes, lut }, hl, a, m, imp, dw)
            }
        }
    }
}

/// Planner settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// 8 or 16 neighbours.
    pub neighbours: usize,
    /// Cells at or above this cost (in the step's heading) are never entered; +∞ (the
    /// default) enters every finite cost. A locomap map marks its impassable cells itself.
    pub impassable: f64,
    /// Added to every step per metre (prefers shorter routes).
    pub distance_weight: f64,
    /// Search from both ends at once, on two threads, on maps of [`TWO_WAY_CELLS`] cells
    /// ([`astar`]; `false`: forward only, one search state instead of two). The route's cost
    /// is the same either way.
    pub two_way: bool,
}

impl PlanOptions {
    /// Checks each option's range (errors name the field): 8 or 16 neighbours, an impassable
    /// threshold that is a number (+∞: none), a finite distance weight ≥ 0 (a negative one makes
    /// longer routes cheaper, without bound on a map with cheap cells).
    pub fn validate(&self) -> crate::error::Result<()> {
        use crate::error::Error;
        if ![8, 16].contains(&self.neighbours) {
            return Err(Error::option(
                "neighbours",
                format!("{}: expected 8 or 16", self.neighbours),
            ));
        }
        if self.impassable.is_nan() {
            return Err(Error::option("impassable", "NaN: expected a cost"));
        }
        if !(self.distance_weight.is_finite() && self.distance_weight >= 0.0) {
            return Err(Error::option(
                "distance_weight",
                format!(
                    "{}: expected a finite cost per metre ≥ 0 (a negative weight rewards \
                     longer routes)",
                    self.distance_weight
                ),
            ));
        }
        Ok(())
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            neighbours: 8,
            impassable: f64::INFINITY,
            distance_weight: 0.0,
            two_way: true,
        }
    }
}

/// A planned route.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Cell indices from start to goal.
    pub cells: Vec<usize>,
    /// Σ step costs (cost × metres).
    pub cost: f64,
    /// Length along the cell centres [m].
    pub length_m: f64,
    /// Nodes the search expanded.
    pub expanded: usize,
}

impl Route {
    /// The route as cell centres in the map's CRS.
    pub fn line(&self, grid: &GridSpec) -> Vec<(f64, f64)> {
        self.cells
            .iter()
            .map(|&i| grid.cell_centre(i % grid.cols, i / grid.cols))
            .collect()
    }

    /// The GeoJSON properties every written route carries: length [m, 2 decimals] and cost
    /// [3 decimals].
    pub fn properties(&self) -> Vec<(&'static str, serde_json::Value)> {
        vec![
            (
                "length_m",
                serde_json::json!((self.length_m * 100.0).round() / 100.0),
            ),
            (
                "cost",
                serde_json::json!((self.cost * 1000.0).round() / 1000.0),
            ),
        ]
    }
}

const MOVES16: [(i32, i32); 16] = [
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (1, -2),
    (2, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
];

/// The cost of the step a → b (cells offset by (dc, dr)), or `None` if it is not allowed.
/// A knight move is charged, and must be passable, over the two cells it crosses as well.
///
/// The reference for one step (tests and the oracle use it); [`astar`] computes the same with
/// its moves precomputed once per search.
pub fn step_cost(map: &LayeredMap, a: usize, dc: i32, dr: i32, opts: &PlanOptions) -> Option<f64> {
    let dist = ((dc * dc + dr * dr) as f64).sqrt() * map.grid.cell_m;
    let k = map.layer_of(dc, dr);
    let cols = map.grid.cols as i32;
    let (ac, ar) = ((a % map.grid.cols) as i32, (a / map.grid.cols) as i32);
    let (bc, br) = (ac + dc, ar + dr);
    if bc < 0 || br < 0 || bc >= cols || br >= map.grid.rows as i32 {
        return None;
    }
    let at = |c: i32, r: i32| -> Option<f64> {
        let v = map.cost(k, (r * cols + c) as usize) as f64;
        // NaN (nodata) fails the comparison too.
        (v < opts.impassable).then_some(v)
    };
    let mean = if dc.abs() + dr.abs() == 3 {
        // Knight move: it crosses the orthogonal and the diagonal neighbour towards b.
        let (sc, sr) = (dc.signum(), dr.signum());
        let (oc, or) = if dc.abs() == 2 { (sc, 0) } else { (0, sr) };
        (at(ac, ar)? + at(ac + oc, ar + or)? + at(ac + sc, ar + sr)? + at(bc, br)?) / 4.0
    } else {
        (at(ac, ar)? + at(bc, br)?) / 2.0
    };
    Some(dist * (mean + opts.distance_weight))
}

/// A* from `start` to `goal` (cell indices). `None` when no route exists.
///
/// The heuristic is the lower bound of the module header (octile or straight-line distance ×
/// the cheapest cost per metre), consistent, so the search (`search::search`) closes every
/// cell once. With `opts.two_way` the search runs from both ends on two threads
/// (`two_way::two_way`), the same optimum. The route's cost is summed in f64 along the path
/// found.
pub fn astar(map: &LayeredMap, start: usize, goal: usize, opts: &PlanOptions) -> Option<Route> {
    let cols = map.grid.cols;
    if goal >= cols * map.grid.rows {
        return None;
    }
    if two_way_applies(opts.two_way, cols * map.grid.rows) {
        return astar_two_way(map, (start, goal), opts, two_way::ROUND);
    }
    astar_bounded(map, (start, goal), opts, distance_bound(map, goal, opts))
}

/// A* forward from `start` to `goal` with the heuristic `h(col, row)`, a consistent lower
/// bound on the cost left to the goal ([`distance_bound`], or with landmarks
/// [`landmarks::Landmarks::bound`]). The callers check that `goal` is on the grid, as they
/// must before building a bound for it.
fn astar_bounded(
    map: &LayeredMap,
    (start, goal): (usize, usize),
    opts: &PlanOptions,
    h: impl Fn(usize, usize) -> f64,
) -> Option<Route> {
    let stop = search::Stop {
        goal: Some(goal),
        max_cost: f64::INFINITY,
    };
    let s = map.search::<true>(&[start], opts, h, stop)?;
    if !s.closed(goal) {
        return None;
    }
    let mut cells = vec![goal];
    while let Some(p) = s.parent_of(*cells.last().unwrap()) {
        cells.push(p);
    }
    cells.reverse();
    let (cost, length_m) = cells_cost(map, &cells, opts)?;
    Some(Route {
        cells,
        cost,
        length_m,
        expanded: s.expanded,
    })
}

/// Maps on which [`astar`] searches from both ends (when `PlanOptions::two_way`): from 4 Mi
/// cells (2048²), where it pays — on the 1 000² demo maps the second state, the threads and
/// the rounds cost more than the search saves (docs/performance.md, "Two-way A*") —, to 256 Mi
/// cells (16 384²), above which a second 8 B/cell state (2 GiB and more) would push a
/// quantised map past 8 GB (the 20 000² map: 3.2 GB of costs, 3.2 GB per state). By size, so
/// the route does not depend on the machine.
pub const TWO_WAY_CELLS: std::ops::Range<usize> = (1 << 22)..(1 << 28);

/// Whether a query on a map of `cells` cells searches from both ends.
pub fn two_way_applies(two_way: bool, cells: usize) -> bool {
    two_way && TWO_WAY_CELLS.contains(&cells)
}

/// [`astar`] from both ends, exchanging every `round` expansions.
fn astar_two_way(
    map: &LayeredMap,
    ends: (usize, usize),
    opts: &PlanOptions,
    round: usize,
) -> Option<Route> {
    let (cells, expanded) = map.search_two_way(ends, opts, round)?;
    let (cost, length_m) = cells_cost(map, &cells, opts)?;
    Some(Route {
        cells,
        cost,
        length_m,
        expanded,
    })
}

/// The heuristic of the module header for `goal`: a lower bound on the path length from cell
/// (col, row) — octile distance for 8 neighbours (the shortest 8-connected path), the straight
/// line with knight moves (they beat octile) — times the cheapest cost per metre.
pub(crate) fn distance_bound(
    map: &LayeredMap,
    goal: usize,
    opts: &PlanOptions,
) -> impl Fn(usize, usize) -> f64 + use<> {
    let cols = map.grid.cols;
    let per_m = map.min_cost() + opts.distance_weight;
    let (gc, gr) = ((goal % cols) as f64, (goal / cols) as f64);
    let cell_m = map.grid.cell_m;
    let sixteen = opts.neighbours == 16;
    move |c: usize, r: usize| {
        let (dx, dy) = ((c as f64 - gc).abs(), (r as f64 - gr).abs());
        let len = if sixteen {
            dx.hypot(dy)
        } else {
            dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        len * cell_m * per_m
    }
}

/// The cost (Σ steps, f64, as the search charges them) and length [m] of a path of cells, each
/// step one of the 8 or 16 moves; `None` if a step is not a move or not allowed.
pub(crate) fn cells_cost(
    map: &LayeredMap,
    cells: &[usize],
    opts: &PlanOptions,
) -> Option<(f64, f64)> {
    let moves = search::moves(map, 16);
    let cols = map.grid.cols;
    let (mut cost, mut length) = (0.0, 0.0);
    for w in cells.windows(2) {
        let dc = (w[1] % cols) as i32 - (w[0] % cols) as i32;
        let dr = (w[1] / cols) as i32 - (w[0] / cols) as i32;
        let m = moves.iter().find(|m| (m.dc, m.dr) == (dc, dr))?;
        cost += map.step(w[0], m, opts)?;
        length += m.dist;
    }
    Some((cost, length))
}

/// Whether a cell can be entered from some direction.
pub fn passable(map: &LayeredMap, i: usize, impassable: f64) -> bool {
    (0..map.headings).any(|k| {
        let v = map.cost(k, i);
        v.is_finite() && (v as f64) < impassable
    })
}

/// The passable cell nearest to `i` (by distance, ties by index), within `radius` cells.
pub fn nearest_passable(
    map: &LayeredMap,
    i: usize,
    impassable: f64,
    radius: usize,
) -> Option<usize> {
    let (cols, rows) = (map.grid.cols as i64, map.grid.rows as i64);
    let (c0, r0) = ((i as i64) % cols, (i as i64) / cols);
    let r = radius as i64;
    let mut best: Option<(i64, usize)> = None;
    for dr in -r..=r {
        for dc in -r..=r {
            let (c, rr) = (c0 + dc, r0 + dr);
            if c < 0 || rr < 0 || c >= cols || rr >= rows {
                continue;
            }
            let j = (rr * cols + c) as usize;
            let d = dc * dc + dr * dr;
            if passable(map, j, impassable)
                && best.is_none_or(|(bd, bj)| d < bd || (d == bd && j < bj))
            {
                best = Some((d, j));
            }
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests;
