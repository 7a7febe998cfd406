//! Planning with turn costs (issue 18 §1, the motion-characterisation paper's straight and turn
//! actions): A* over (cell, heading) states, the heading being the move that entered the cell.
//! A move in heading h' from a state of heading h costs the step (as in [`super::astar`]) plus
//! `turn_cost · |h' − h| / 45°` (cost·m per 45° of heading change, the smaller angle); the
//! first move from the start is free of turning (the platform may start facing any way), and any
//! heading at the goal will do.
//!
//! State: g as f32 (4 B) and one byte holding the predecessor's heading and the closed bit, so
//! 5 B per state, 5 × neighbours B per cell (40 B with 8 neighbours: 40 MB on the 1 000² demo,
//! 16 GB on a 20 000² map, beyond the 8 GB of plain planning). The heuristic is plain planning's
//! (turn costs are ≥ 0, so it stays admissible and consistent).

use super::search::{self, Move};
use super::{LayeredMap, PlanOptions, Route};
use crate::error::{Error, Result};
use std::path::Path;

/// What a heading change costs, per 45° [cost·m], charged at the cell where the heading changes.
#[derive(Debug, Clone, PartialEq)]
pub enum TurnCosts {
    /// The same everywhere (`plan --turn-cost C`).
    Uniform(f64),
    /// Per cell, row-major: the map's `turn_cost` band (`plan --turn-cost table`, the turn cost
    /// of each cell's land cover estimated from the drives).
    PerCell(Vec<f32>),
}

impl TurnCosts {
    /// The cost per 45° at cell `i`.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            TurnCosts::Uniform(c) => *c,
            TurnCosts::PerCell(v) => v[i] as f64,
        }
    }

    /// The label of a route planned with these turn costs.
    pub fn describe(&self) -> String {
        match self {
            TurnCosts::Uniform(c) => format!("turn cost {c}/45°"),
            TurnCosts::PerCell(_) => "turn costs of the table".into(),
        }
    }
}

/// What `plan --turn-cost` asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TurnCostArg {
    /// No turn costs (plain planning over cells).
    None,
    /// The map's `turn_cost` band: each land cover's turn cost estimated from the drives.
    Table,
    /// This cost per 45° everywhere [cost·m].
    Cost(f64),
}

impl std::str::FromStr for TurnCostArg {
    type Err = String;

    /// `none`, `table` or a number (checked by the planner: finite and ≥ 0).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim() {
            "none" => Ok(Self::None),
            "table" => Ok(Self::Table),
            t => t.parse().map(Self::Cost).map_err(|_| {
                format!("`{s}`: expected `table`, `none` or a cost per 45° such as 2")
            }),
        }
    }
}

/// The `turn_cost` band of a locomap map ([`crate::costmap::TURN_BAND`]): `None` when the map
/// has none. Every cell must be a finite cost ≥ 0 or nodata (which costs 0: the cell's heading
/// bands are nodata too, so it is never entered).
pub(crate) fn read_turn_band(path: &Path) -> Result<Option<Vec<f32>>> {
    read_extra_band(
        path,
        crate::costmap::TURN_BAND,
        "turn cost",
        "a finite cost ≥ 0 per 45°",
    )
}

/// A map's band `name` (turn costs, cost sds) cell by cell: `None` when the map has none;
/// nodata cells read 0, every other cell must be finite and ≥ 0 (`what` and `expected` name the
/// value in the error).
pub(crate) fn read_extra_band(
    path: &Path,
    name: &str,
    what: &str,
    expected: &str,
) -> Result<Option<Vec<f32>>> {
    let names = crate::io::geotiff::band_descriptions(path)?;
    let Some(index) = names.iter().position(|n| n == name) else {
        return Ok(None);
    };
    let ds = crate::io::geotiff::open_raster(path)?;
    let (cols, rows) = ds.raster_size();
    let nodata = crate::io::geotiff::nodata_of(&ds, path, index + 1)?.map(|v| v as f32);
    let mut out = Vec::with_capacity(cols * rows);
    for row0 in (0..rows).step_by(256) {
        let h = 256.min(rows - row0);
        let values =
            crate::io::geotiff::read_window::<f32>(&ds, path, index + 1, 0, row0, cols, h)?;
        for (j, v) in values.into_iter().enumerate() {
            if nodata == Some(v) || v.is_nan() {
                out.push(0.0);
            } else if v.is_finite() && v >= 0.0 {
                out.push(v);
            } else {
                let i = row0 * cols + j;
                return Err(Error::input(
                    path,
                    format!(
                        "band {} ({name}), cell (col {}, row {})",
                        index + 1,
                        i % cols,
                        i / cols
                    ),
                    format!("{what} {v}: expected {expected}, or nodata"),
                ));
            }
        }
    }
    Ok(Some(out))
}

/// Closed bit of a state's byte; the low bits hold the predecessor's heading.
const CLOSED: u8 = 0x80;
/// The predecessor byte of a start state.
const START: u8 = 0x7f;

/// Turn units (multiples of 45°) between every pair of move headings.
fn turn_units(moves: &[Move]) -> Vec<f64> {
    let bearing = |m: &Move| (m.dc as f64).atan2(-(m.dr as f64)).to_degrees();
    let mut units = Vec::with_capacity(moves.len() * moves.len());
    for a in moves {
        for b in moves {
            let d = (bearing(b) - bearing(a)).rem_euclid(360.0);
            units.push(d.min(360.0 - d) / 45.0);
        }
    }
    units
}

/// A planned route with its turning.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TurnRoute {
    /// The route; its `cost` includes the turn penalties.
    pub route: Route,
    /// Σ |heading change| over the route [multiples of 45°].
    pub turn_units: f64,
    /// The part of the cost that is turning (Σ turn cost at the cell × its turn units).
    pub turn_penalty: f64,
}

/// A* over (cell, heading) from `start` to `goal` with `turn_cost` per 45° of heading change at
/// the cell where the heading changes. `None` when no route exists or the state space has 2^32
/// states.
///
/// Long: the search loop is one function so its hot state stays in locals (as in
/// `search::search`).
pub(crate) fn astar_turns(
    map: &LayeredMap,
    start: usize,
    goal: usize,
    opts: &PlanOptions,
    turn_cost: &TurnCosts,
) -> Option<TurnRoute> {
    use radix_heap::RadixHeapMap;
    use std::cmp::Reverse;
    let (cols, rows) = (map.grid.cols, map.grid.rows);
    let n = cols * rows;
    let moves = search::moves(map, opts.neighbours);
    let hn = moves.len();
    if start >= n || goal >= n || (n as u64) * (hn as u64) >= u32::MAX as u64 {
        return None;
    }
    let units = turn_units(&moves);
    let h = super::distance_bound(map, goal, opts);
    let mut g = vec![f32::INFINITY; n * hn];
    let mut pred = vec![START; n * hn];
    let mut open: RadixHeapMap<Reverse<u32>, u32> = RadixHeapMap::new();
    let key = |f: f64| (f as f32).to_bits();
    for k in 0..hn {
        g[start * hn + k] = 0.0;
        open.push(
            Reverse(key(h(start % cols, start / cols))),
            (start * hn + k) as u32,
        );
    }
    let mut expanded = 0;
    let mut end = None;
    while let Some((_, s)) = open.pop() {
        let s = s as usize;
        if pred[s] & CLOSED != 0 {
            continue;
        }
        pred[s] |= CLOSED;
        expanded += 1;
        let (a, ha) = (s / hn, s % hn);
        if a == goal {
            end = Some(s);
            break;
        }
        let (ac, ar) = (a % cols, a / cols);
        let ga = g[s] as f64;
        let first = pred[s] & !CLOSED == START && a == start;
        let turn_here = turn_cost.at(a);
        let interior = ac >= 2 && ar >= 2 && ac + 2 < cols && ar + 2 < rows;
        for (k, m) in moves.iter().enumerate() {
            let (bc, br) = (ac as i32 + m.dc, ar as i32 + m.dr);
            if !interior && (bc < 0 || br < 0 || bc >= cols as i32 || br >= rows as i32) {
                continue;
            }
            let b = (a as isize + m.off) as usize;
            let t = b * hn + k;
            if pred[t] & CLOSED != 0 {
                continue;
            }
            let Some(step) = map.step(a, m, opts) else {
                continue;
            };
            let turn = if first {
                0.0
            } else {
                turn_here * units[ha * hn + k]
            };
            let ng = (ga + step + turn) as f32;
            if ng < g[t] {
                g[t] = ng;
                pred[t] = ha as u8;
                let top = open.top().map_or(0, |t| t.0);
                let f = key(ng as f64 + h(bc as usize, br as usize)).max(top);
                open.push(Reverse(f), t as u32);
            }
        }
    }
    let mut s = end?;
    // Walk back: the state's heading is the move that entered its cell.
    let mut states = vec![s];
    while !(s / hn == start && pred[s] & !CLOSED == START) {
        let (b, k) = (s / hn, s % hn);
        let a = (b as isize - moves[k].off) as usize;
        s = a * hn + (pred[s] & !CLOSED) as usize;
        states.push(s);
    }
    states.reverse();
    let cells: Vec<usize> = states.iter().map(|s| s / hn).collect();
    let (step_cost, length_m) = super::cells_cost(map, &cells, opts)?;
    // Headings of the moves taken (the start state's heading is not one); each turn is
    // charged at the cell where it happens.
    let (mut turn_units, mut turn_penalty) = (0.0, 0.0);
    for w in states[1..].windows(2) {
        let u = units[(w[0] % hn) * hn + w[1] % hn];
        turn_units += u;
        turn_penalty += turn_cost.at(w[0] / hn) * u;
    }
    Some(TurnRoute {
        route: Route {
            cells,
            cost: step_cost + turn_penalty,
            length_m,
            expanded,
        },
        turn_units,
        turn_penalty,
    })
}
