//! Why there is no route: the area the start reaches and the area that reaches the goal are
//! found (a surface each way); the smaller one is the enclosure, and every step out of it (into
//! it, for the goal's) is blocked by a cell it would enter or cross in the step's heading. Those
//! cell-headings are the blocking front; a locomap map's reserved values name their class
//! (`crate::costmap::reserved`), so the front is reported by class with its share.

use super::costdist::{Towards, surface};
use super::search::{self, Move};
use super::{LayeredMap, PlanOptions};

/// Which endpoint's side is closed off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The area reached from the start.
    Start,
    /// The area from which the goal is reached.
    Goal,
}

/// The enclosure and its blocking front.
#[derive(Debug, Clone, PartialEq)]
pub struct Enclosure {
    /// Whose side it is.
    pub side: Side,
    /// Per cell, whether it is inside.
    pub inside: Vec<bool>,
    /// Cells inside.
    pub cells: usize,
    /// The blocking cell-headings (cell, heading layer), sorted, each once.
    pub front: Vec<(usize, usize)>,
}

/// The enclosure of the smaller side between `start` and `goal` (which no route joins), or
/// `None` if a route exists after all.
pub fn enclosure(
    map: &LayeredMap,
    start: usize,
    goal: usize,
    opts: &PlanOptions,
) -> Option<Enclosure> {
    let from = surface(map, &[start], opts, f64::INFINITY, Towards::FromSources)?;
    if !from.cost[goal].is_nan() {
        return None;
    }
    let to = surface(map, &[goal], opts, f64::INFINITY, Towards::ToSources)?;
    let reached = |s: &[f32]| s.iter().filter(|v| !v.is_nan()).count();
    let (side, cost) = if reached(&from.cost) <= reached(&to.cost) {
        (Side::Start, from.cost)
    } else {
        (Side::Goal, to.cost)
    };
    let inside: Vec<bool> = cost.iter().map(|v| !v.is_nan()).collect();
    let (cols, rows) = (map.grid.cols as i64, map.grid.rows as i64);
    let moves = search::moves(map, opts.neighbours);
    let mut front = Vec::new();
    for (i, _) in inside.iter().enumerate().filter(|(_, v)| **v) {
        let (c, r) = ((i as i64) % cols, (i as i64) / cols);
        for m in &moves {
            // The step a → b leaves the start's area, or enters the goal's.
            let (dc, dr) = match side {
                Side::Start => (m.dc as i64, m.dr as i64),
                Side::Goal => (-(m.dc as i64), -(m.dr as i64)),
            };
            let (oc, or) = (c + dc, r + dr);
            if oc < 0 || or < 0 || oc >= cols || or >= rows {
                continue;
            }
            let other = (or * cols + oc) as usize;
            if inside[other] {
                continue;
            }
            let a = if side == Side::Start { i } else { other };
            if let Some(j) = first_blocked(map, a, m, opts) {
                front.push((j, m.k));
            }
        }
    }
    front.sort_unstable();
    front.dedup();
    Some(Enclosure {
        side,
        cells: inside.iter().filter(|v| **v).count(),
        inside,
        front,
    })
}

/// The first cell of the step from `a` by `m` (the start, the crossed cells, the target) that
/// cannot be entered in the step's heading.
fn first_blocked(map: &LayeredMap, a: usize, m: &Move, opts: &PlanOptions) -> Option<usize> {
    let at = |o: isize| (a as isize + o) as usize;
    let mut cells = vec![a];
    if let Some((o1, o2)) = m.crossed {
        cells.extend([at(o1), at(o2)]);
    }
    cells.push(at(m.off));
    cells.into_iter().find(|&j| {
        let v = map.cost(m.k, j) as f64;
        v.is_nan() || v >= opts.impassable
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    #[test]
    fn a_walled_start_is_the_enclosure_and_its_wall_the_front() {
        // 9 × 7 cells, a ring of impassable cells around (2, 3); the goal far east.
        let (cols, rows) = (9, 7);
        let mut cost = vec![0.3f32; cols * rows];
        for r in 1..=5 {
            for c in 0..=4 {
                if r == 1 || r == 5 || c == 0 || c == 4 {
                    cost[r * cols + c] = f32::INFINITY;
                }
            }
        }
        cost[cols + 2] = f32::NAN; // one nodata cell in the wall
        let grid = GridSpec {
            min_x: 0.0,
            max_y: 14.0,
            cell_m: 2.0,
            cols,
            rows,
            epsg: 32633,
        };
        let map = LayeredMap::from_layers(grid, vec![cost]);
        let (start, goal) = (3 * cols + 2, 3 * cols + 8);
        let opts = PlanOptions::default();
        assert!(super::super::astar(&map, start, goal, &opts).is_none());
        let e = enclosure(&map, start, goal, &opts).unwrap();
        assert_eq!(e.side, Side::Start);
        assert_eq!(e.cells, 9, "the 3 × 3 inside");
        // The front: the wall cells next to the inside, 8-connected: the 16 ring cells minus
        // the four outer corners that no step from inside touches... every ring cell except the
        // corners is adjacent; the corners are diagonal neighbours of the inner corners.
        let cells: Vec<usize> = e.front.iter().map(|f| f.0).collect();
        assert_eq!(cells.len(), 16, "{cells:?}");
        assert!(cells.contains(&(cols + 2)), "the nodata cell");
        assert!(cells.iter().all(|&j| !map.cost(0, j).is_finite()));
        // Goal side when the goal is the smaller area.
        let e = enclosure(&map, goal, start, &opts).unwrap();
        assert_eq!((e.side, e.cells), (Side::Goal, 9));
        // A route that exists has no enclosure.
        assert!(enclosure(&map, goal, 8, &opts).is_none());
    }
}
