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

pub mod compare;
mod endpoint;
pub mod geojson_io;
pub mod paths;

pub use endpoint::{Endpoint, SNAP_RADIUS_CELLS, resolve_endpoint};

use crate::config::UnknownCost;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, band_descriptions, metadata_item, read_band};
use std::path::Path;

/// A map loaded for planning: one layer per heading (or one for every heading).
///
/// Costs are stored interleaved, `costs[cell · headings + k]`, so a cell's costs for every
/// heading share a cache line: the search touches one line per neighbour instead of one per
/// layer array.
#[derive(Debug, Clone)]
pub struct LayeredMap {
    /// The map's grid.
    pub grid: GridSpec,
    /// Number of heading layers (1: the same cost in every direction).
    pub headings: usize,
    /// Costs, cell-major and heading-minor; +∞ for impassable, NaN for nodata.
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

    /// Reads a `locomap map` GeoTIFF (its heading bands by name, `max_uphill` skipped) or any
    /// single-band cost raster (used for every heading). Every cell must be a finite cost ≥ 0
    /// or nodata (the band's nodata value, or NaN): A* with negative or infinite steps is
    /// neither admissible nor optimal, so such a map is refused with the band, the cell and the
    /// value, as is a map without any cost at all.
    ///
    /// In a locomap map (metadata `LAYOUT`), [`crate::costmap::IMPASSABLE`] cells become
    /// impassable (+∞ here) and [`crate::costmap::UNKNOWN`] ones (never-driven classes) take
    /// `unknown`: impassable, or a cost. Any other raster's values are all costs.
    pub fn read(path: &Path, unknown: UnknownCost) -> Result<Self> {
        let names = band_descriptions(path)?;
        let ours = metadata_item(path, "LAYOUT")?.is_some_and(|l| l == crate::costmap::LAYOUT);
        let mut layers = Vec::new();
        let mut grid = None;
        let unknown_cost = match unknown {
            UnknownCost::Impassable => f32::INFINITY,
            UnknownCost::Cost(c) => c as f32,
        };
        for (k, name) in heading_bands(path, &names)? {
            let b = read_band::<f32>(path, k + 1)?;
            let nd = b.nodata.map(|v| v as f32);
            let bad = b
                .values
                .iter()
                .position(|&v| nd != Some(v) && !v.is_nan() && !(v.is_finite() && v >= 0.0));
            if let Some(i) = bad {
                return Err(Error::input(
                    path,
                    format!(
                        "band {} ({name}), cell (col {}, row {})",
                        k + 1,
                        i % b.grid.cols,
                        i / b.grid.cols
                    ),
                    format!(
                        "cost {} is not a finite value ≥ 0 (nor the band's nodata, {}); a cost \
                         map for planning needs costs ≥ 0",
                        b.values[i],
                        nd.map_or("none declared".to_string(), |v| v.to_string())
                    ),
                ));
            }
            grid = Some(b.grid);
            layers.push(
                b.values
                    .into_iter()
                    .map(|v| {
                        if nd == Some(v) || v.is_nan() {
                            f32::NAN
                        } else if ours && v == crate::costmap::IMPASSABLE {
                            f32::INFINITY
                        } else if ours && v == crate::costmap::UNKNOWN {
                            unknown_cost
                        } else {
                            v
                        }
                    })
                    .collect(),
            );
        }
        let grid = grid.ok_or_else(|| Error::input(path, "bands", "no cost band"))?;
        if layers
            .iter()
            .all(|l: &Vec<f32>| l.iter().all(|v| v.is_nan()))
        {
            return Err(Error::input(
                path,
                "every band",
                "no cell holds a cost: every cell is nodata or NaN (is this the right file, or \
                 does it need a nodata value declared?)",
            ));
        }
        Ok(Self::from_layers(grid, layers))
    }

    /// Refuses a map whose planning would not fit in memory (`crate::memory::plan_bytes`)
    /// against `max` bytes or, without it, the memory available: exit 3 with the estimate and
    /// the way out, instead of an allocation failure halfway.
    pub fn check_memory(path: &Path, max: Option<u64>) -> Result<()> {
        let ds = crate::io::geotiff::open_raster(path)?;
        let (cols, rows) = ds.raster_size();
        let names = band_descriptions(path)?;
        let headings = heading_bands(path, &names)?.len().max(1);
        let cells = (cols * rows) as u64;
        crate::memory::check(
            format!(
                "planning on {} ({cols} × {rows} cells, {headings} heading layers)",
                path.display()
            ),
            crate::memory::plan_bytes(cells, headings as u64),
            max,
            "plan on a window of the map (gdal_translate -srcwin COL ROW WIDTH HEIGHT), or on a \
             map with fewer headings (locomap map --headings 4)",
        )
    }

    /// The layer index for a step (dc, dr) in grid units (row grows southwards).
    #[inline]
    pub fn layer_of(&self, dc: i32, dr: i32) -> usize {
        crate::heading::Headings::new(self.headings).layer_of(dc as f64, -dr as f64)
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

/// The cost bands of a map as (0-based band index, name), in heading order: the display band
/// is skipped, bands named by compass point (`N`, `NE`, …) are put in bearing order whatever
/// their order in the file; a single band, or bands without heading names, are taken in file
/// order (one band: the same cost in every direction).
fn heading_bands<'a>(path: &Path, names: &'a [String]) -> Result<Vec<(usize, &'a String)>> {
    let bands: Vec<(usize, &String)> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.as_str() != crate::costmap::DISPLAY_BAND)
        .collect();
    let headings = crate::heading::Headings::new(bands.len());
    let order: Vec<Option<usize>> = bands
        .iter()
        .map(|(_, n)| (0..bands.len()).find(|&k| headings.name(k) == **n))
        .collect();
    if bands.len() > 1 && order.iter().any(Option::is_some) {
        if let Some(j) = order.iter().position(Option::is_none) {
            return Err(Error::input(
                path,
                format!("band {} ({})", bands[j].0 + 1, bands[j].1),
                format!(
                    "is not a heading of a {}-heading map (expected the names {})",
                    bands.len(),
                    (0..bands.len())
                        .map(|k| headings.name(k))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let mut sorted: Vec<(usize, (usize, &String))> =
            order.iter().map(|k| k.unwrap_or(0)).zip(bands).collect();
        sorted.sort_by_key(|(k, _)| *k);
        if sorted.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(Error::input(path, "band names", "a heading appears twice"));
        }
        return Ok(sorted.into_iter().map(|(_, b)| b).collect());
    }
    Ok(bands)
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
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            neighbours: 8,
            impassable: f64::INFINITY,
            distance_weight: 0.0,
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

/// A move of the search, precomputed once per search: the index offset of the target cell,
/// the heading layer, the length, and for a knight move the offsets of the two cells it crosses.
#[derive(Clone, Copy)]
struct Move {
    dc: i32,
    dr: i32,
    off: isize,
    k: usize,
    dist: f64,
    crossed: Option<(isize, isize)>,
}

/// Search state of one cell: best cost so far and the parent, whose top bit marks the cell
/// closed (cell indices stay below 2^31).
#[derive(Clone, Copy)]
struct Node {
    g: f64,
    parent: u32,
}

const CLOSED: u32 = 1 << 31;

/// A* from `start` to `goal` (cell indices). `None` when no route exists.
///
/// The open list is a radix heap (`radix-heap`) keyed by the f-value's f32 bits (non-negative
/// floats order like their bits): pushes are O(1) and pops touch few buckets, where a binary heap
/// of 16 M entries missed the cache at every level. A* with a consistent heuristic pops f-values
/// in non-decreasing order, which a radix heap needs; a key rounded below the last popped one is
/// raised to it. The f32 key only orders the search (g stays f64): a route can be at most the
/// key's rounding (6e-8 relative) costlier than optimal.
///
/// Long: the search loop is one function so its hot state (heap, node table, neighbour offsets) stays in locals; see benches/astar.rs.
pub fn astar(map: &LayeredMap, start: usize, goal: usize, opts: &PlanOptions) -> Option<Route> {
    use radix_heap::RadixHeapMap;
    use std::cmp::Reverse;
    let (cols, rows) = (map.grid.cols, map.grid.rows);
    let n = cols * rows;
    if start >= n || goal >= n || n >= CLOSED as usize {
        return None;
    }
    let per_m = map.min_cost() + opts.distance_weight;
    let (gc, gr) = ((goal % cols) as f64, (goal / cols) as f64);
    let cell_m = map.grid.cell_m;
    let sixteen = opts.neighbours == 16;
    // Lower bound on the path length to the goal: octile distance for 8 neighbours (the
    // shortest 8-connected path), the straight line with knight moves (they beat octile).
    let h = |c: usize, r: usize| {
        let (dx, dy) = ((c as f64 - gc).abs(), (r as f64 - gr).abs());
        let len = if sixteen {
            dx.hypot(dy)
        } else {
            dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
        };
        len * cell_m * per_m
    };
    let moves: Vec<Move> = MOVES16[..if sixteen { 16 } else { 8 }]
        .iter()
        .map(|&(dc, dr)| {
            let at = |c: i32, r: i32| r as isize * cols as isize + c as isize;
            let crossed = (dc.abs() + dr.abs() == 3).then(|| {
                let (sc, sr) = (dc.signum(), dr.signum());
                let (oc, or) = if dc.abs() == 2 { (sc, 0) } else { (0, sr) };
                (at(oc, or), at(sc, sr))
            });
            Move {
                dc,
                dr,
                off: at(dc, dr),
                k: map.layer_of(dc, dr),
                dist: ((dc * dc + dr * dr) as f64).sqrt() * cell_m,
                crossed,
            }
        })
        .collect();
    let hl = map.headings;
    let costs = &map.costs[..];
    let impassable = opts.impassable;
    // Cost of cell i in layer k if it can be entered (NaN, nodata, fails the comparison too).
    let enter = |i: usize, k: usize| -> Option<f64> {
        let v = costs[i * hl + k] as f64;
        (v < impassable).then_some(v)
    };
    // Search state: 16 bytes per cell, plus 8 bytes per open-list entry.
    let mut node = vec![
        Node {
            g: f64::INFINITY,
            parent: !CLOSED,
        };
        n
    ];
    let mut open: RadixHeapMap<Reverse<u32>, u32> = RadixHeapMap::new();
    let key = |f: f64| (f as f32).to_bits();
    node[start].g = 0.0;
    open.push(Reverse(key(h(start % cols, start / cols))), start as u32);
    let mut expanded = 0;
    while let Some((_, a)) = open.pop() {
        let a = a as usize;
        if node[a].parent & CLOSED != 0 {
            continue;
        }
        node[a].parent |= CLOSED;
        expanded += 1;
        if a == goal {
            return Some(trace(&node, start, goal, cols, cell_m, expanded));
        }
        let (ac, ar) = (a % cols, a / cols);
        let ga = node[a].g;
        // Two cells from every edge, no move can leave the grid.
        let interior = ac >= 2 && ar >= 2 && ac + 2 < cols && ar + 2 < rows;
        for m in &moves {
            let (bc, br) = (ac as i32 + m.dc, ar as i32 + m.dr);
            if !interior && (bc < 0 || br < 0 || bc >= cols as i32 || br >= rows as i32) {
                continue;
            }
            let b = (a as isize + m.off) as usize;
            if node[b].parent & CLOSED != 0 {
                continue;
            }
            let Some(ca) = enter(a, m.k) else { continue };
            let Some(cb) = enter(b, m.k) else { continue };
            let mean = match m.crossed {
                None => (ca + cb) / 2.0,
                Some((o1, o2)) => {
                    let Some(c1) = enter((a as isize + o1) as usize, m.k) else {
                        continue;
                    };
                    let Some(c2) = enter((a as isize + o2) as usize, m.k) else {
                        continue;
                    };
                    (ca + c1 + c2 + cb) / 4.0
                }
            };
            let ng = ga + m.dist * (mean + opts.distance_weight);
            if ng < node[b].g {
                node[b] = Node {
                    g: ng,
                    parent: a as u32,
                };
                let top = open.top().map_or(0, |t| t.0);
                let f = key(ng + h(bc as usize, br as usize)).max(top);
                open.push(Reverse(f), b as u32);
            }
        }
    }
    None
}

/// The route from the parents, with its cost and length.
fn trace(
    node: &[Node],
    start: usize,
    goal: usize,
    cols: usize,
    cell_m: f64,
    expanded: usize,
) -> Route {
    let mut cells = vec![goal];
    let mut c = goal;
    while c != start {
        c = (node[c].parent & !CLOSED) as usize;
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
    Route {
        cells,
        cost: node[goal].g,
        length_m,
        expanded,
    }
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
