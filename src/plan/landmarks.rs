//! Landmarks for many queries on one map (ALT: A*, landmarks and the triangle inequality;
//! Goldberg & Harrelson 2005), used by `plan --routes` when the batch is large enough to pay
//! for them (`ops::plan_batch::landmark_count`).
//!
//! For a landmark ℓ two full Dijkstra surfaces are kept: d(ℓ, v) (forward from ℓ) and
//! d(v, ℓ) (backward to ℓ, on reversed moves: costs depend on the heading, so the two differ).
//! For a query to the goal t, the triangle inequality bounds the cost left from any cell v:
//! d(v, t) ≥ d(v, ℓ) − d(t, ℓ) and d(v, t) ≥ d(ℓ, t) − d(ℓ, v). The heuristic is the largest of
//! these over the landmarks and the module's distance bound; each is consistent (its change over
//! a step is at most the step's cost, by the triangle inequality on the surfaces), so their
//! maximum is, and A* closes every cell once and returns an optimal route.
//!
//! The surfaces are f32 sums, which costs two allowances. *Admissible*: a rounded surface must
//! not make a bound overestimate, so the larger distance of each term loses 2ε of itself,
//! ε = [`ROUNDING`] (the accumulated rounding of 256 steps in the worst case, of millions in the
//! usual random walk of roundings). *Consistent*: an f32 surface obeys the triangle inequality
//! only up to its last bit, d(a, ℓ) ≤ d(b, ℓ) + c(a, b) + ulp, and an ulp of a surface of
//! thousands is a good part of a cheap step's cost; A* closing every cell once then returned
//! routes up to 4e-5 dearer on a 4 000² map. So each term is multiplied by s = 1 − 2^-23 · D / c,
//! D the largest surface value and c the cheapest step (docs/method.md): its change over a step
//! is then at most s · (c(a, b) + ulp(D)) ≤ c(a, b). Cells that one surface reached and another
//! did not give +∞ where that proves the goal out of reach from them (v cannot reach ℓ but t
//! can), and no bound where it proves nothing.
//!
//! Landmarks are chosen farthest-first: the first is the cell farthest (by cost) from a seed
//! (the batch's first start), each next the cell whose least cost from the landmarks chosen is
//! largest; ties to the lower cell index. Memory: 8 B per cell and landmark (the two f32
//! surfaces, interleaved per cell so a cell's bounds share a cache line), and two search states
//! while they are built.

use super::search::Stop;
use super::{LayeredMap, PlanOptions, Route, distance_bound};

/// The relative rounding a landmark bound allows for (2^-16; see the module header).
pub(crate) const ROUNDING: f64 = 1.0 / 65536.0;

/// Landmarks and their surfaces on one map.
pub(crate) struct Landmarks {
    /// The landmark cells, in the order chosen.
    pub(crate) cells: Vec<usize>,
    /// Per cell, per landmark j: d(ℓ_j, cell) at `cell · 2L + 2j`, d(cell, ℓ_j) at `+ 1`;
    /// +∞ where not reached.
    pub(crate) dist: Vec<f32>,
    /// Cells the searches that built them expanded.
    pub(crate) expanded: usize,
    /// The factor s of the module header that keeps the bound consistent.
    pub(crate) shrink: f64,
}

impl Landmarks {
    /// `count` landmarks chosen farthest-first from `seed` (see the module header), with their
    /// surfaces under `opts` (one-way Dijkstra searches, the two of a landmark on two threads).
    /// `None` if the seed is off the grid; fewer landmarks than asked when the seed's reach
    /// has fewer cells.
    pub(crate) fn choose(
        map: &LayeredMap,
        opts: &PlanOptions,
        count: usize,
        seed: usize,
    ) -> Option<Self> {
        let n = map.grid.cols * map.grid.rows;
        let full = Stop {
            goal: None,
            max_cost: f64::INFINITY,
        };
        let search = |cell: usize, forward: bool| {
            if forward {
                map.search::<true>(&[cell], opts, |_, _| 0.0, full)
            } else {
                map.search::<false>(&[cell], opts, |_, _| 0.0, full)
            }
        };
        let seeded = search(seed, true)?;
        let mut expanded = seeded.expanded;
        // Per cell, the least cost from the landmarks chosen so far (from the seed at first).
        let mut nearest: Vec<f32> = seeded.node.iter().map(|n| n.g).collect();
        drop(seeded);
        let stride = 2 * count;
        let mut dist = vec![f32::INFINITY; n * stride];
        let mut cells = Vec::new();
        while cells.len() < count {
            let Some(next) = farthest(&nearest, &cells) else {
                break;
            };
            let (from, to) = rayon::join(|| search(next, true), || search(next, false));
            let (from, to) = (from?, to?);
            expanded += from.expanded + to.expanded;
            let j = cells.len();
            for (v, (f, t)) in from.node.iter().zip(&to.node).enumerate() {
                dist[v * stride + 2 * j] = f.g;
                dist[v * stride + 2 * j + 1] = t.g;
                // The seed only picks the first landmark.
                nearest[v] = if j == 0 { f.g } else { nearest[v].min(f.g) };
            }
            cells.push(next);
        }
        if cells.len() < count {
            // Fewer cells than landmarks asked for: pack the surfaces found.
            let l = 2 * cells.len();
            dist = (0..n * l).map(|i| dist[i / l * stride + i % l]).collect();
        }
        let largest = dist
            .iter()
            .filter(|d| d.is_finite())
            .fold(0.0f32, |a, &d| a.max(d));
        let cheapest_step = map.grid.cell_m * (map.min_cost() + opts.distance_weight);
        let shrink = if cheapest_step > 0.0 {
            (1.0 - largest as f64 / cheapest_step / 8_388_608.0).max(0.0)
        } else {
            0.0
        };
        Some(Landmarks {
            cells,
            dist,
            expanded,
            shrink,
        })
    }

    /// The heuristic for queries to `goal`: a consistent lower bound on d(v, goal) for cell
    /// v = (col, row), the largest of the landmark bounds and [`distance_bound`].
    pub(crate) fn bound(
        &self,
        map: &LayeredMap,
        goal: usize,
        opts: &PlanOptions,
    ) -> impl Fn(usize, usize) -> f64 + use<'_> {
        let (cols, l) = (map.grid.cols, self.cells.len());
        let octile = distance_bound(map, goal, opts);
        let at_goal: Vec<f64> = self.dist[goal * 2 * l..(goal + 1) * 2 * l]
            .iter()
            .map(|&d| d as f64)
            .collect();
        let (keep, s) = (1.0 - 2.0 * ROUNDING, self.shrink);
        move |c: usize, r: usize| {
            let v = r * cols + c;
            let here = &self.dist[v * 2 * l..(v + 1) * 2 * l];
            let mut h = octile(c, r);
            for j in 0..l {
                let (from_l_v, v_to_l) = (here[2 * j] as f64, here[2 * j + 1] as f64);
                let (from_l_t, t_to_l) = (at_goal[2 * j], at_goal[2 * j + 1]);
                // d(v, t) ≥ d(v, ℓ) − d(t, ℓ) and ≥ d(ℓ, t) − d(ℓ, v); NaN (∞ − ∞) is no
                // bound, and f64::max ignores it.
                h = h.max(s * (v_to_l * keep - t_to_l));
                h = h.max(s * (from_l_t * keep - from_l_v));
            }
            h
        }
    }

    /// Bytes `count` landmarks hold per cell of the map.
    pub(crate) fn bytes_per_cell(count: usize) -> u64 {
        8 * count as u64
    }
}

/// The cell with the largest finite value of `nearest` that is not a landmark yet (ties to the
/// lower index); `None` when no cell is left.
fn farthest(nearest: &[f32], chosen: &[usize]) -> Option<usize> {
    let mut best: Option<(f32, usize)> = None;
    for (i, &d) in nearest.iter().enumerate() {
        if d.is_finite() && !chosen.contains(&i) && best.is_none_or(|(b, _)| d > b) {
            best = Some((d, i));
        }
    }
    best.map(|b| b.1)
}

/// A* from `start` to `goal` forward only, with the landmarks' bound: the same optimum as
/// [`super::astar`] (among routes of equal cost it may pick another).
pub(crate) fn astar_landmarks(
    map: &LayeredMap,
    (start, goal): (usize, usize),
    opts: &PlanOptions,
    landmarks: &Landmarks,
) -> Option<Route> {
    if goal >= map.grid.cols * map.grid.rows {
        return None;
    }
    super::astar_bounded(map, (start, goal), opts, landmarks.bound(map, goal, opts))
}
