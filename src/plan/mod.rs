//! Planning on layered cost maps (METHOD.md §10): A* over cells, 8-connected (16 optional), the
//! step a → b with heading d costing `dist · (C_d(a) + C_d(b)) / 2` (+ a distance weight), cells at
//! or above the impassable threshold in that heading, or nodata, never entered.
//!
//! The heuristic is the straight-line distance times the cheapest cost per metre any step can
//! have (the map's minimum cost plus the distance weight). Every step costs at least that per
//! metre and no path is shorter than the straight line, so it never overestimates: A* returns an
//! optimal route. When the cheapest cost is 0 and there is no distance weight the heuristic is 0
//! and the search is Dijkstra's: still optimal, only slower.

pub mod compare;
pub mod geojson_io;

use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, band_descriptions, read_band};
use std::collections::BinaryHeap;
use std::path::Path;

/// A map loaded for planning: one layer per heading (or one for every heading).
///
/// Costs are stored interleaved, `costs[cell · headings + k]`, so a cell's costs for every
/// heading share a cache line: the search touches one line per neighbour instead of one per
/// layer array.
#[derive(Debug, Clone)]
pub struct LayeredMap {
    pub grid: GridSpec,
    /// Number of heading layers (1: the same cost in every direction).
    pub headings: usize,
    /// Costs, cell-major and heading-minor; NaN for nodata.
    pub costs: Vec<f32>,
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
            costs,
        }
    }

    /// Reads a `locomap map` GeoTIFF (its `max_uphill` band is skipped) or any single-band cost
    /// raster (used for every heading).
    pub fn read(path: &Path) -> Result<Self> {
        let names = band_descriptions(path)?;
        let mut layers = Vec::new();
        let mut grid = None;
        for (k, name) in names.iter().enumerate() {
            if name == "max_uphill" {
                continue;
            }
            let b = read_band::<f32>(path, k + 1)?;
            let nd = b.nodata.map(|v| v as f32);
            grid = Some(b.grid);
            layers.push(
                b.values
                    .into_iter()
                    .map(|v| {
                        if nd == Some(v) || v.is_nan() {
                            f32::NAN
                        } else {
                            v
                        }
                    })
                    .collect(),
            );
        }
        let grid = grid.ok_or_else(|| Error::input(path, "bands", "no cost band"))?;
        Ok(Self::from_layers(grid, layers))
    }

    /// The layer index for a step (dc, dr) in grid units (row grows southwards).
    #[inline]
    pub fn layer_of(&self, dc: i32, dr: i32) -> usize {
        let n = self.headings;
        if n == 1 {
            return 0;
        }
        let bearing = (dc as f64).atan2(-dr as f64).to_degrees().rem_euclid(360.0);
        ((bearing / (360.0 / n as f64)).round() as usize) % n
    }

    /// Cost of cell `i` in layer `k` (NaN for nodata).
    #[inline]
    pub fn cost(&self, k: usize, i: usize) -> f32 {
        self.costs[i * self.headings + k]
    }

    /// Smallest cost over all layers and cells with data.
    pub fn min_cost(&self) -> f64 {
        self.costs
            .iter()
            .filter(|v| v.is_finite())
            .fold(f32::INFINITY, |a, &b| a.min(b))
            .max(0.0) as f64
    }
}

/// Planner settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// 8 or 16 neighbours.
    pub neighbours: usize,
    /// Cells at or above this cost (in the step's heading) are never entered.
    pub impassable: f64,
    /// Added to every step per metre (prefers shorter routes).
    pub distance_weight: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            neighbours: 8,
            impassable: 1.0,
            distance_weight: 0.0,
        }
    }
}

/// A planned route.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Cell indices from start to goal.
    pub cells: Vec<usize>,
    pub cost: f64,
    pub length_m: f64,
    pub expanded: usize,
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

/// An open-list entry packed into one integer: the f-value's f32 bits (non-negative floats
/// order like their bits) above the cell index, so the heap compares plain integers and an
/// entry takes 8 bytes. The f32 key only orders the search; g-values stay f64, and a key
/// rounded by at most 6e-8 relative can make the route at most that much costlier than optimal.
#[inline]
fn open_key(f: f64, cell: usize) -> std::cmp::Reverse<u64> {
    std::cmp::Reverse(((f as f32).to_bits() as u64) << 32 | cell as u64)
}

/// The cost of the step a → b (cells offset by (dc, dr)), or `None` if it is not allowed.
/// A knight move is charged, and must be passable, over the two cells it crosses as well.
pub fn step_cost(map: &LayeredMap, a: usize, dc: i32, dr: i32, opts: &PlanOptions) -> Option<f64> {
    let dist = ((dc * dc + dr * dr) as f64).sqrt() * map.grid.cell_m;
    step_cost_in(map, a, dc, dr, map.layer_of(dc, dr), dist, opts)
}

/// [`step_cost`] with the step's layer and length already known (the search precomputes them
/// per move, so no `atan2` or `sqrt` runs per expansion).
#[inline]
fn step_cost_in(
    map: &LayeredMap,
    a: usize,
    dc: i32,
    dr: i32,
    k: usize,
    dist: f64,
    opts: &PlanOptions,
) -> Option<f64> {
    let cols = map.grid.cols as i32;
    let (ac, ar) = ((a % map.grid.cols) as i32, (a / map.grid.cols) as i32);
    let (bc, br) = (ac + dc, ar + dr);
    if bc < 0 || br < 0 || bc >= cols || br >= map.grid.rows as i32 {
        return None;
    }
    let h = map.headings;
    let at = |c: i32, r: i32| -> Option<f64> {
        let v = map.costs[(r * cols + c) as usize * h + k] as f64;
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
pub fn astar(map: &LayeredMap, start: usize, goal: usize, opts: &PlanOptions) -> Option<Route> {
    let (cols, n) = (map.grid.cols, map.grid.cols * map.grid.rows);
    let per_m = map.min_cost() + opts.distance_weight;
    let (gc, gr) = ((goal % cols) as f64, (goal / cols) as f64);
    let cell_m = map.grid.cell_m;
    let h = |i: usize| ((i % cols) as f64 - gc).hypot((i / cols) as f64 - gr) * cell_m * per_m;
    // Search state: 8 (g) + 4 (parent) + 1 (closed) bytes per cell, plus the open heap.
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut closed = vec![false; n];
    let mut heap: BinaryHeap<std::cmp::Reverse<u64>> = BinaryHeap::new();
    let moves = if opts.neighbours == 16 {
        &MOVES16[..]
    } else {
        &MOVES16[..8]
    };
    g[start] = 0.0;
    heap.push(open_key(h(start), start));
    let mut expanded = 0;
    while let Some(std::cmp::Reverse(key)) = heap.pop() {
        let a = (key & 0xffff_ffff) as usize;
        if closed[a] {
            continue;
        }
        closed[a] = true;
        expanded += 1;
        if a == goal {
            let mut cells = vec![goal];
            let mut c = goal;
            while c != start {
                c = parent[c] as usize;
                cells.push(c);
            }
            cells.reverse();
            let length_m = cells
                .windows(2)
                .map(|w| {
                    let (dc, dr) = (
                        (w[1] % cols) as f64 - (w[0] % cols) as f64,
                        (w[1] / cols) as f64 - (w[0] / cols) as f64,
                    );
                    dc.hypot(dr) * cell_m
                })
                .sum();
            return Some(Route {
                cells,
                cost: g[goal],
                length_m,
                expanded,
            });
        }
        for &(dc, dr) in moves {
            let Some(sc) = step_cost(map, a, dc, dr, opts) else {
                continue;
            };
            let b = ((a / cols) as i32 + dr) as usize * cols + ((a % cols) as i32 + dc) as usize;
            if closed[b] {
                continue;
            }
            let ng = g[a] + sc;
            if ng < g[b] {
                g[b] = ng;
                parent[b] = a as u32;
                heap.push(open_key(ng + h(b), b));
            }
        }
    }
    None
}

/// Whether a cell can be entered from some direction.
pub fn passable(map: &LayeredMap, i: usize, impassable: f64) -> bool {
    map.costs[i * map.headings..(i + 1) * map.headings]
        .iter()
        .any(|&v| v.is_finite() && (v as f64) < impassable)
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
