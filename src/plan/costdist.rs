//! Cost-distance surfaces on a layered map, the paths drained from them, and corridors.
//!
//! A surface holds, for every cell, the least accumulated cost from the sources to the cell
//! (`Towards::FromSources`, like GRASS `r.cost`) or from the cell to the sources
//! (`Towards::ToSources`, on reversed moves): costs depend on the heading, so the two differ.
//! Each step is charged like a planned route's (the heading's layer, [`super::step_cost`]), so
//! the surface at a goal equals `plan`'s route cost. A backlink per cell names the move to the
//! next cell towards the sources (codes in [`BACKLINK_CODES`]); following it from any cell gives
//! an optimal path (`drain`), continuous with knight moves too, since each link is a move.
//!
//! A corridor is the set of cells whose best path from `from` to `to` through them costs at
//! most (1 + slack) × the optimum: F(v) + B(v) ≤ (1 + slack) · F(to), with F the surface from
//! `from` and B the surface to `to`, both stopped at that bound.

use super::search::{self, CLOSED};
use super::{LayeredMap, MOVES16, PlanOptions};

/// Which way a surface accumulates cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Towards {
    /// Cost of the best path from a source to each cell.
    FromSources,
    /// Cost of the best path from each cell to a source.
    ToSources,
}

impl Towards {
    /// The word written into a surface's metadata (`COSTDIST_DIRECTION`).
    pub fn word(self) -> &'static str {
        match self {
            Towards::FromSources => "from",
            Towards::ToSources => "to",
        }
    }
}

/// Backlink code of a source cell.
pub(crate) const SOURCE: u8 = 0;
/// Backlink code of a cell not reached (and the backlink band's nodata).
pub(crate) const UNREACHED: u8 = 255;
/// What the backlink codes mean, as written into the file's metadata: code c ≥ 1 is the move
/// `MOVES16[c − 1]` from the cell to the next one towards the sources.
pub const BACKLINK_CODES: &str = "0 source, 1 N, 2 NE, 3 E, 4 SE, 5 S, 6 SW, 7 W, 8 NW, 9 NNE, \
     10 ENE, 11 ESE, 12 SSE, 13 SSW, 14 WSW, 15 WNW, 16 NNW (the move to the next cell towards \
     the sources), 255 not reached";

/// A cost-distance surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// Accumulated cost per cell (row-major); NaN where not reached.
    pub cost: Vec<f32>,
    /// Backlink code per cell (see [`BACKLINK_CODES`]).
    pub backlink: Vec<u8>,
    /// Which way the cost accumulates.
    pub towards: Towards,
    /// Cells closed by the search.
    pub expanded: usize,
}

/// The backlink code of the move (dc, dr), if it is one of the 16 moves.
pub fn code_of(dc: i32, dr: i32) -> Option<u8> {
    MOVES16
        .iter()
        .position(|&m| m == (dc, dr))
        .map(|k| k as u8 + 1)
}

/// The move of backlink code `c` (1–16).
pub(crate) fn move_of(c: u8) -> Option<(i32, i32)> {
    MOVES16.get((c as usize).wrapping_sub(1)).copied()
}

/// The surface from (or to) `sources` (cell indices), stopped where the accumulated cost
/// exceeds `max_cost` (cells beyond are not reached). `None` if a source is off the grid.
pub fn surface(
    map: &LayeredMap,
    sources: &[usize],
    opts: &PlanOptions,
    max_cost: f64,
    towards: Towards,
) -> Option<Surface> {
    let stop = search::Stop {
        goal: None,
        max_cost,
    };
    let s = match towards {
        Towards::FromSources => map.search::<true>(sources, opts, |_, _| 0.0, stop)?,
        Towards::ToSources => map.search::<false>(sources, opts, |_, _| 0.0, stop)?,
    };
    let cols = map.grid.cols as i32;
    let n = s.node.len();
    let mut backlink = vec![UNREACHED; n];
    for (i, link) in backlink.iter_mut().enumerate() {
        if !s.closed(i) {
            continue;
        }
        *link = match s.parent_of(i) {
            None => SOURCE,
            Some(p) => {
                let (dc, dr) = (
                    (p as i32 % cols) - (i as i32 % cols),
                    (p as i32 / cols) - (i as i32 / cols),
                );
                code_of(dc, dr).expect("a parent is one move away")
            }
        };
    }
    let expanded = s.expanded;
    let cost: Vec<f32> = s
        .node
        .iter()
        .map(|nd| {
            if nd.parent & CLOSED != 0 {
                nd.g
            } else {
                f32::NAN
            }
        })
        .collect();
    Some(Surface {
        cost,
        backlink,
        towards,
        expanded,
    })
}

/// Why [`drain`] could not follow the backlinks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DrainError {
    /// The start cell was not reached by the surface.
    NotReached,
    /// A code is not a move (col, row of the cell, its code).
    BadCode(usize, usize, u8),
    /// A link leaves the grid or the links loop (col, row where it happened).
    Broken(usize, usize),
}

/// The cells from `start` along the backlinks to a source (both included).
pub fn drain(
    backlink: &[u8],
    cols: usize,
    rows: usize,
    start: usize,
) -> Result<Vec<usize>, DrainError> {
    let mut cells = vec![start];
    let mut c = start;
    loop {
        let code = backlink[c];
        let (col, row) = (c % cols, c / cols);
        if code == SOURCE {
            return Ok(cells);
        }
        if code == UNREACHED {
            return Err(if c == start {
                DrainError::NotReached
            } else {
                DrainError::Broken(col, row)
            });
        }
        let (dc, dr) = move_of(code).ok_or(DrainError::BadCode(col, row, code))?;
        let (nc, nr) = (col as i64 + dc as i64, row as i64 + dr as i64);
        if nc < 0 || nr < 0 || nc >= cols as i64 || nr >= rows as i64 || cells.len() > cols * rows {
            return Err(DrainError::Broken(col, row));
        }
        c = nr as usize * cols + nc as usize;
        cells.push(c);
    }
}

/// A corridor between two cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    /// Per cell, how much dearer the best path through it is than the optimum, relative
    /// ((F + B) / optimum − 1, 0 on an optimal route); NaN outside the corridor.
    pub excess: Vec<f32>,
    /// The optimal route's cost.
    pub optimum: f64,
    /// Cells in the corridor.
    pub cells: usize,
    /// Cells closed by the two searches (and the A* that found the optimum).
    pub expanded: usize,
    /// The optimal route's cells.
    pub route: Vec<usize>,
}

/// The cells whose best path from `from` to `to` through them costs at most (1 + `slack`) ×
/// the optimum. `None` when no route exists.
pub fn corridor(
    map: &LayeredMap,
    from: usize,
    to: usize,
    slack: f64,
    opts: &PlanOptions,
) -> Option<Corridor> {
    let route = super::astar(map, from, to, opts)?;
    let optimum = route.cost;
    let bound = (1.0 + slack) * optimum;
    // f32 sums: allow their rounding so the optimal route's cells stay in.
    let tolerance = 1e-5 * bound.max(1e-9);
    let forward = surface(map, &[from], opts, bound + tolerance, Towards::FromSources)?;
    let backward = surface(map, &[to], opts, bound + tolerance, Towards::ToSources)?;
    let excess: Vec<f32> = forward
        .cost
        .iter()
        .zip(&backward.cost)
        .map(|(&f, &b)| {
            let through = f as f64 + b as f64;
            if through <= bound + tolerance {
                if optimum > 0.0 {
                    (through / optimum - 1.0).max(0.0) as f32
                } else {
                    0.0
                }
            } else {
                f32::NAN
            }
        })
        .collect();
    Some(Corridor {
        cells: excess.iter().filter(|v| !v.is_nan()).count(),
        excess,
        optimum,
        expanded: route.expanded + forward.expanded + backward.expanded,
        route: route.cells,
    })
}

#[cfg(test)]
mod tests;
