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
mod search;
pub mod turns;

pub use costs::{Costs, Precision};
use costs::{IMPASSABLE_CODE, NODATA_CODE, code_table, quantise};
pub use endpoint::{Endpoint, SNAP_RADIUS_CELLS, cell_on_grid, resolve_endpoint};

use crate::config::UnknownCost;
use crate::error::{Error, Result};
use crate::io::geotiff::{GridSpec, Raster};
use std::path::Path;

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
    pub fn add_risk(&mut self, sd: &[f32], k: f32) {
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

    /// Reads a `locomap map` GeoTIFF (its heading bands by name, `max_uphill` skipped) or any
    /// single-band cost raster (used for every heading), as Float32.
    pub fn read(path: &Path, unknown: UnknownCost) -> Result<Self> {
        Self::read_as(path, unknown, Precision::Float32)
    }

    /// Reads a map (see [`LayeredMap::read`]) holding its costs at `precision`, band by band in
    /// strips of rows, so only the interleaved costs are held whole. Every cell must be a finite
    /// cost ≥ 0 or nodata (the band's nodata value, or NaN): A* with negative or infinite steps
    /// is neither admissible nor optimal, so such a map is refused with the band, the cell and
    /// the value, as is a map without any cost at all.
    ///
    /// In a locomap map (metadata `LAYOUT`), costs lie in [0, 1] (others are refused),
    /// impassable values ([`crate::costmap::reserved`]) become +∞ here and never-driven ones
    /// take `unknown`: impassable, or a cost. Any other raster's values are all costs.
    ///
    /// Quantised, the code step is the largest cost / 253: for a locomap map the largest of 1
    /// and the unknown cost; for another raster the largest value found by a first pass.
    pub fn read_as(path: &Path, unknown: UnknownCost, precision: Precision) -> Result<Self> {
        Self::read_raster(&Raster::open(path)?, unknown, precision)
    }

    /// [`LayeredMap::read_as`] of a map already open (names, metadata and bands read from the
    /// one dataset).
    pub fn read_raster(
        raster: &Raster,
        unknown: UnknownCost,
        precision: Precision,
    ) -> Result<Self> {
        let (path, ds, grid) = (raster.path.as_path(), &raster.ds, raster.grid);
        let names = raster.band_names()?;
        let header = crate::costmap::MapHeader::of_raster(raster)?;
        let ours = header.as_ref().is_some_and(|h| {
            matches!(
                h.layout,
                crate::costmap::header::Layout::Float32
                    | crate::costmap::header::Layout::Float32Layout2
            )
        });
        let unknown_cost = match unknown {
            UnknownCost::Impassable => f32::INFINITY,
            UnknownCost::Cost(c) => c as f32,
        };
        let bands = heading_bands(path, &names)?;
        let (cols, n, h) = (grid.cols, grid.cols * grid.rows, bands.len());
        if h == 0 {
            return Err(Error::input(path, "bands", "no cost band"));
        }
        // Strips of whole 256-row block rows (~4 M cells), so each tile is decoded once.
        let strip_rows = ((1usize << 22) / cols.max(1)).div_ceil(256).max(1) * 256;
        // Calls `put(interleaved index, cost)` for every cell of every band, checked and mapped
        // (nodata → NaN, a locomap map's impassable → +∞ and unknown → `unknown_cost`).
        let each = |put: &mut dyn FnMut(usize, f32)| -> Result<()> {
            for (k, (index, name)) in bands.iter().enumerate() {
                let nd = crate::io::geotiff::nodata_of(ds, path, index + 1)?.map(|v| v as f32);
                for row0 in (0..grid.rows).step_by(strip_rows) {
                    let rows = strip_rows.min(grid.rows - row0);
                    let values = crate::io::geotiff::read_window::<f32>(
                        ds,
                        path,
                        index + 1,
                        0,
                        row0,
                        cols,
                        rows,
                    )?;
                    for (j, &v) in values.iter().enumerate() {
                        let i = row0 * cols + j;
                        let nodata = nd == Some(v) || v.is_nan();
                        let special = if ours {
                            crate::costmap::reserved(v)
                        } else {
                            None
                        };
                        let fits = v.is_finite() && v >= 0.0 && (!ours || v <= 1.0);
                        if !nodata && special.is_none() && !fits {
                            return Err(Error::input(
                                path,
                                format!(
                                    "band {} ({name}), cell (col {}, row {})",
                                    index + 1,
                                    i % cols,
                                    i / cols
                                ),
                                if ours {
                                    format!(
                                        "cost {v} is outside the map layout {} (costs in [0, 1], \
                                         [2, 3) impassable, [1.5, 2) never driven, {} nodata)",
                                        header
                                            .as_ref()
                                            .map(|h| h.layout.as_str())
                                            .unwrap_or_default(),
                                        crate::costmap::NODATA
                                    )
                                } else {
                                    format!(
                                        "cost {v} is not a finite value ≥ 0 (nor the band's \
                                         nodata, {}); a cost map for planning needs costs ≥ 0",
                                        nd.map_or("none declared".to_string(), |v| v.to_string())
                                    )
                                },
                            ));
                        }
                        use crate::costmap::Reserved;
                        let c = match (nodata, special) {
                            (true, _) => f32::NAN,
                            (_, Some((Reserved::Impassable, _))) => f32::INFINITY,
                            (_, Some((Reserved::Unknown, _))) => unknown_cost,
                            (_, None) => v,
                        };
                        put(i * h + k, c);
                    }
                }
            }
            Ok(())
        };
        let mut any_cost = false;
        let costs = match precision {
            Precision::Float32 => {
                let mut costs = vec![f32::NAN; n * h];
                each(&mut |j, c| {
                    any_cost |= !c.is_nan();
                    costs[j] = c;
                })?;
                Costs::Float32(costs)
            }
            Precision::Quantised => {
                let max = if ours {
                    1f32.max(if unknown_cost.is_finite() {
                        unknown_cost
                    } else {
                        0.0
                    })
                } else {
                    let mut max = 0f32;
                    each(&mut |_, c| {
                        if c.is_finite() {
                            max = max.max(c);
                        }
                    })?;
                    max
                };
                let step = max / 253.0;
                let mut codes = vec![NODATA_CODE; n * h];
                each(&mut |j, c| {
                    any_cost |= !c.is_nan();
                    codes[j] = quantise(c, step);
                })?;
                Costs::Quantised {
                    codes,
                    step,
                    lut: Box::new(code_table(step)),
                }
            }
        };
        if !any_cost {
            return Err(Error::input(
                path,
                "every band",
                "no cell holds a cost: every cell is nodata or NaN (is this the right file, or \
                 does it need a nodata value declared?)",
            ));
        }
        Ok(Self {
            grid,
            headings: h,
            costs,
        })
    }

    /// Refuses planning on a map that would not fit in memory (`crate::memory::plan_bytes`
    /// for `searches` searches held at once and `written` bytes per cell of results, costs at
    /// `precision`) against `max` bytes or,
    /// without it, the memory available: exit 3 with the estimate and the way out, instead of an
    /// allocation failure halfway.
    pub fn check_memory(
        path: &Path,
        max: Option<u64>,
        precision: Precision,
        searches: u64,
        written: u64,
    ) -> Result<()> {
        Self::check_memory_of(&Raster::open(path)?, max, precision, searches, written)
    }

    /// [`LayeredMap::check_memory`] of a map already open.
    pub fn check_memory_of(
        raster: &Raster,
        max: Option<u64>,
        precision: Precision,
        searches: u64,
        written: u64,
    ) -> Result<()> {
        let path = raster.path.as_path();
        let (cols, rows) = (raster.grid.cols, raster.grid.rows);
        let names = raster.band_names()?;
        let headings = heading_bands(path, &names)?.len().max(1);
        let cells = (cols * rows) as u64;
        let bytes_per_cost = match precision {
            Precision::Float32 => 4,
            Precision::Quantised => 1,
        };
        crate::memory::check(
            format!(
                "planning on {} ({cols} × {rows} cells, {headings} heading layers{})",
                path.display(),
                if precision == Precision::Quantised {
                    ", quantised"
                } else {
                    ""
                }
            ),
            crate::memory::plan_bytes(cells, headings as u64, bytes_per_cost, searches, written),
            max,
            if precision == Precision::Float32 {
                "hold the costs as UInt8 (--quantise: a quarter of the memory, the route optimal \
                 for costs rounded to 254 levels), plan on a window of the map (gdal_translate \
                 -srcwin COL ROW WIDTH HEIGHT), or on a map with fewer headings (locomap map \
                 --headings 4)"
            } else {
                "plan on a window of the map (gdal_translate -srcwin COL ROW WIDTH HEIGHT), or on \
                 a map with fewer headings (locomap map --headings 4)"
            },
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
        self.costs.get(i * self.headings + k)
    }

    /// Smallest cost over all layers and cells with data.
    pub fn min_cost(&self) -> f64 {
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

/// The cost bands of a map as (0-based band index, name), in heading order: the display band
/// is skipped, bands named by compass point (`N`, `NE`, …) are put in bearing order whatever
/// their order in the file; a single band, or bands without heading names, are taken in file
/// order (one band: the same cost in every direction).
pub(crate) fn heading_bands<'a>(
    path: &Path,
    names: &'a [String],
) -> Result<Vec<(usize, &'a String)>> {
    let bands: Vec<(usize, &String)> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            ![
                crate::costmap::DISPLAY_BAND,
                crate::costmap::TURN_BAND,
                crate::costmap::SD_BAND,
            ]
            .contains(&n.as_str())
        })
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
/// cell once. The route's cost is summed in f64 along the path found.
pub fn astar(map: &LayeredMap, start: usize, goal: usize, opts: &PlanOptions) -> Option<Route> {
    let cols = map.grid.cols;
    if goal >= cols * map.grid.rows {
        return None;
    }
    let h = distance_bound(map, goal, opts);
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
pub fn cells_cost(map: &LayeredMap, cells: &[usize], opts: &PlanOptions) -> Option<(f64, f64)> {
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
