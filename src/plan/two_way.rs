//! A* from both ends at once (issue 34 §2): forward from the start and backward to the goal
//! (the reversed moves `costdist --to` uses: g is the cost of reaching the goal), each on its
//! own thread, with the average of the two distance bounds as potentials (Ikeda et al. 1994;
//! Goldberg & Harrelson 2005): p(v) = (h_goal(v) − h_start(v)) / 2 forward, −p(v) backward,
//! h the module's consistent bounds (distance to that end × the cheapest cost per metre). Both
//! sides then search the same reduced step costs c(u, v) − p(u) + p(v) ≥ 0, so the stop rule of
//! bidirectional Dijkstra holds: stop when the least open keys of the two sides sum to ≥ μ.
//!
//! The two run in rounds of [`ROUND`] expansions. After each round each side hands the other
//! the cells it closed and their g; each side looks them up in its own state (a bitset of the
//! cells it reached, so a cell it never reached costs no cache miss), and a cell closed by one
//! side and reached by the other is a route of cost g_forward + g_backward. μ is the least such
//! cost (ties to the lower cell index). Why μ = C* at the stop: on an optimal route every cell
//! has reduced distance below one side's least key (the two sum to ≥ μ ≥ C*), so is closed by
//! that side; where the route passes from the forward-closed cells to the backward-closed ones,
//! the later of the two closings relaxed the other cell with its optimal g, and the round's
//! exchange sees it. (The weaker rule, "either side's least f ≥ μ" with each side's own
//! heuristic, expanded as many cells per side as the one-way search on the demo.)
//!
//! Deterministic: within a round each side reads only its own state, the exchanged lists are
//! what each side closed, and both sides take the same decision from the same numbers, so
//! the route, its meeting cell and the nodes expanded do not depend on thread timing.
//!
//! Memory: two search states (8 B per cell each) and two bitsets (1 bit per cell each).

use super::search::{CellCosts, Frontier, Halt, Stop};
use super::{LayeredMap, PlanOptions};
use std::sync::{Barrier, Mutex};

/// Expansions per side between two exchanges: small enough that a side overshoots the stop
/// by little, large enough that the two barriers per round cost nothing measurable.
pub(crate) const ROUND: usize = 4096;

/// What the two sides share: the barrier, the cells each closed in the last round, and per
/// round each side's least open f (by round parity: a side may publish round r + 1's while the
/// other still reads round r's) and best meeting.
struct Exchange {
    barrier: Barrier,
    closed: [Mutex<Vec<(u32, f32)>>; 2],
    least_f: [[Mutex<f64>; 2]; 2],
    best: [Mutex<(f64, u32)>; 2],
}

/// A route found from both ends, exchanging every `round` expansions ([`ROUND`]; tests take
/// fewer): its cells from start to goal, and the cells both sides expanded. `None` when the
/// goal cannot be reached (or a cell is off the grid).
pub(crate) fn two_way<C: CellCosts + Sync + ?Sized>(
    map: &LayeredMap,
    costs: &C,
    (start, goal): (usize, usize),
    opts: &PlanOptions,
    round: usize,
) -> Option<(Vec<usize>, usize)> {
    if start == goal {
        let n = map.grid.cols * map.grid.rows;
        return (start < n).then(|| (vec![start], 1));
    }
    // The average of the two bounds (Ikeda et al. 1994; Goldberg & Harrelson 2005): both
    // sides then search the same reduced costs, which the stop rule needs.
    let (to_goal, from_start) = (
        super::distance_bound(map, goal, opts),
        super::distance_bound(map, start, opts),
    );
    let forward_p = |c, r| (to_goal(c, r) - from_start(c, r)) / 2.0;
    let backward_p = |c, r| (from_start(c, r) - to_goal(c, r)) / 2.0;
    let stop = Stop {
        goal: None,
        max_cost: f64::INFINITY,
    };
    let forward = Frontier::<C, _, true>::new(map, costs, &[start], opts, forward_p, stop)?;
    let backward = Frontier::<C, _, false>::new(map, costs, &[goal], opts, backward_p, stop)?;
    let ex = Exchange {
        barrier: Barrier::new(2),
        closed: [Mutex::new(Vec::new()), Mutex::new(Vec::new())],
        least_f: [
            [Mutex::new(0.0), Mutex::new(0.0)],
            [Mutex::new(0.0), Mutex::new(0.0)],
        ],
        best: [Mutex::new(NONE), Mutex::new(NONE)],
    };
    let (forward, backward) = std::thread::scope(|s| {
        let f = s.spawn(|| side(forward, 0, &ex, round));
        let b = side(backward, 1, &ex, round);
        (f.join().expect("the forward search panicked"), b)
    });
    // Both sides took the same μ.
    let (mu, meet) = forward.1;
    if !mu.is_finite() {
        return None;
    }
    let (forward, backward, expanded) = (forward.0, backward.0, forward.2 + backward.2);
    let m = meet as usize;
    let parent = |node: &[super::search::Node], i: usize| {
        let p = node[i].parent & !super::search::CLOSED;
        (p != super::search::NO_PARENT).then_some(p as usize)
    };
    let mut cells = vec![m];
    while let Some(p) = parent(&forward, *cells.last().unwrap()) {
        cells.push(p);
    }
    cells.reverse();
    let mut at = m;
    while let Some(p) = parent(&backward, at) {
        cells.push(p);
        at = p;
    }
    Some((cells, expanded))
}

/// No meeting yet.
const NONE: (f64, u32) = (f64::INFINITY, u32::MAX);

/// One side's rounds (`me` 0 forward, 1 backward) until the stop rule holds or neither side
/// has anything left: its final state, the meeting (μ, cell) and the cells it expanded.
fn side<C: CellCosts + ?Sized, H: Fn(usize, usize) -> f64, const FORWARD: bool>(
    mut frontier: Frontier<C, H, FORWARD>,
    me: usize,
    ex: &Exchange,
    round_size: usize,
) -> (Vec<super::search::Node>, (f64, u32), usize) {
    let other = 1 - me;
    frontier.keep_reached();
    let mut mine: Vec<(u32, f32)> = Vec::with_capacity(round_size);
    let mut theirs: Vec<(u32, f32)> = Vec::with_capacity(round_size);
    let mut mu = NONE;
    for round in 0.. {
        mine.clear();
        let least = match frontier.run::<true>(round_size, &mut mine) {
            Halt::Budget => frontier.last_f,
            Halt::Done | Halt::Goal => f64::INFINITY,
        };
        std::mem::swap(&mut *ex.closed[me].lock().unwrap(), &mut mine);
        *ex.least_f[round % 2][me].lock().unwrap() = least;
        ex.barrier.wait();
        std::mem::swap(&mut *ex.closed[other].lock().unwrap(), &mut theirs);
        let mut best = NONE;
        for &(cell, g) in &theirs {
            let c = cell as usize;
            if frontier.was_reached(c) {
                let cost = g as f64 + frontier.node[c].g as f64;
                if (cost, cell) < best {
                    best = (cost, cell);
                }
            }
        }
        *ex.best[me].lock().unwrap() = best;
        ex.barrier.wait();
        for b in [&ex.best[0], &ex.best[1]] {
            let b = *b.lock().unwrap();
            if b < mu {
                mu = b;
            }
        }
        let least = [0, 1].map(|s| *ex.least_f[round % 2][s].lock().unwrap());
        if least[0] + least[1] >= mu.0 {
            break;
        }
    }
    let expanded = frontier.expanded;
    (frontier.node, mu, expanded)
}
