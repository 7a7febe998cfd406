//! A small A* over grid cells used by the simulator to lay out roads, operator routes and
//! expert paths. (The planner proper, with layered maps, lives in `locomap::plan`.)

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Neighbour offsets (dc, dr): 8 king moves, then 8 knight moves.
pub const OFFSETS16: [(i32, i32); 16] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
    (1, -2),
    (2, -1),
];

#[derive(PartialEq)]
struct Entry {
    f: f64,
    cell: usize,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f).then_with(|| o.cell.cmp(&self.cell))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Cheapest path from `start` to `goal` (cell indices, row-major) or `None`.
///
/// `step_cost(a, b, dist_m)` returns the cost of moving a → b or `None` when forbidden;
/// it must be ≥ `min_cost_per_m · dist_m` for the heuristic to stay admissible.
#[allow(clippy::too_many_arguments)]
pub fn astar(
    cols: usize,
    rows: usize,
    cell_m: f64,
    start: usize,
    goal: usize,
    knight_moves: bool,
    min_cost_per_m: f64,
    step_cost: impl Fn(usize, usize, f64) -> Option<f64>,
) -> Option<Vec<usize>> {
    let n = cols * rows;
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let (gc, gr) = ((goal % cols) as f64, (goal / cols) as f64);
    let h = |i: usize| {
        let (c, r) = ((i % cols) as f64, (i / cols) as f64);
        (c - gc).hypot(r - gr) * cell_m * min_cost_per_m
    };
    let mut heap = BinaryHeap::new();
    g[start] = 0.0;
    heap.push(Entry {
        f: h(start),
        cell: start,
    });
    let moves = if knight_moves {
        &OFFSETS16[..]
    } else {
        &OFFSETS16[..8]
    };
    while let Some(Entry { cell, .. }) = heap.pop() {
        if closed[cell] {
            continue;
        }
        if cell == goal {
            let mut path = vec![goal];
            let mut c = goal;
            while c != start {
                c = parent[c];
                path.push(c);
            }
            path.reverse();
            return Some(path);
        }
        closed[cell] = true;
        let (c, r) = ((cell % cols) as i32, (cell / cols) as i32);
        for &(dc, dr) in moves {
            let (nc, nr) = (c + dc, r + dr);
            if nc < 0 || nr < 0 || nc >= cols as i32 || nr >= rows as i32 {
                continue;
            }
            let nb = nr as usize * cols + nc as usize;
            if closed[nb] {
                continue;
            }
            let dist = ((dc * dc + dr * dr) as f64).sqrt() * cell_m;
            if let Some(sc) = step_cost(cell, nb, dist) {
                let ng = g[cell] + sc;
                if ng < g[nb] {
                    g[nb] = ng;
                    parent[nb] = cell;
                    heap.push(Entry {
                        f: ng + h(nb),
                        cell: nb,
                    });
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goes_around_a_wall() {
        let (cols, rows) = (10, 10);
        let wall = |i: usize| i % cols == 5 && i / cols < 8;
        let path = astar(cols, rows, 1.0, 0, 9, false, 1.0, |_, b, d| {
            if wall(b) { None } else { Some(d) }
        })
        .unwrap();
        assert!(path.iter().all(|&i| !wall(i)));
        assert_eq!(*path.last().unwrap(), 9);
        assert!(path.iter().any(|&i| i / cols >= 8));
    }
}
