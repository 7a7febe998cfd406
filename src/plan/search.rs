//! The one search loop behind `plan`, `costdist` and `corridor`: Dijkstra or A* over the cells
//! of a layered map, forwards from sources (the cost of reaching each cell) or backwards to
//! them (the cost of reaching a source from each cell, on reversed moves, since a step's cost
//! depends on its heading). The step a → b with heading k costs
//! `dist · (C_k(a) + C_k(b)) / 2 + dist · distance_weight`; a knight move is charged, and must be
//! passable, over the two cells it crosses as well (see [`super::step_cost`], the reference).
//!
//! Search state is 8 bytes per cell, [`Node`]: g as f32 and the parent as u32 whose top bit
//! marks the cell closed, side by side so a neighbour's check and relaxation touch one cache
//! line; a 20 000² map's state is 3.2 GB. g accumulates in f32 (each step's cost is
//! computed in f64 and added, the sum rounded to f32): a route is optimal up to that rounding
//! (≈ 6e-8 relative per step). Route costs are recomputed in f64 along the path found.

use super::{LayeredMap, MOVES16, PlanOptions};

/// The parent field's top bit: the cell is closed (its g is final).
pub(crate) const CLOSED: u32 = 1 << 31;
/// Parent of a source or of a cell never reached.
pub(crate) const NO_PARENT: u32 = !CLOSED;

/// A move of the search, precomputed once per search: the grid offset, the index offset of the
/// target cell, the heading layer, the length, and for a knight move the index offsets (from
/// the move's start) of the two cells it crosses.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Move {
    pub dc: i32,
    pub dr: i32,
    pub off: isize,
    pub k: usize,
    pub dist: f64,
    pub crossed: Option<(isize, isize)>,
}

/// The 8 or 16 moves on a map, in [`MOVES16`] order.
pub(crate) fn moves(map: &LayeredMap, neighbours: usize) -> Vec<Move> {
    let cols = map.grid.cols as isize;
    MOVES16[..if neighbours == 16 { 16 } else { 8 }]
        .iter()
        .map(|&(dc, dr)| {
            let at = |c: i32, r: i32| r as isize * cols + c as isize;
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
                dist: ((dc * dc + dr * dr) as f64).sqrt() * map.grid.cell_m,
                crossed,
            }
        })
        .collect()
}

/// Per-cell costs as the search reads them: `get(cell · headings + k)`, +∞ impassable, NaN
/// nodata. Implemented for Float32 layers and for quantised UInt8 ones.
pub(crate) trait CellCosts {
    fn get(&self, j: usize) -> f32;
}

impl CellCosts for [f32] {
    #[inline(always)]
    fn get(&self, j: usize) -> f32 {
        self[j]
    }
}

/// UInt8 codes and the cost each code stands for.
pub(crate) struct Coded<'a> {
    pub codes: &'a [u8],
    pub lut: &'a [f32; 256],
}

impl CellCosts for Coded<'_> {
    #[inline(always)]
    fn get(&self, j: usize) -> f32 {
        self.lut[self.codes[j] as usize]
    }
}

/// The cost of the step `a` → `a + m` (cell indices; `a + m` on the grid), or `None` when a
/// cell it enters or crosses is impassable in its heading, nodata, or costs ≥ `impassable`.
#[inline(always)]
pub(crate) fn edge<C: CellCosts + ?Sized>(
    costs: &C,
    headings: usize,
    a: usize,
    m: &Move,
    impassable: f64,
    distance_weight: f64,
) -> Option<f64> {
    let enter = |i: usize| -> Option<f64> {
        let v = costs.get(i * headings + m.k) as f64;
        // NaN (nodata) fails the comparison too.
        (v < impassable).then_some(v)
    };
    let b = (a as isize + m.off) as usize;
    let ca = enter(a)?;
    let cb = enter(b)?;
    let mean = match m.crossed {
        None => (ca + cb) / 2.0,
        Some((o1, o2)) => {
            let c1 = enter((a as isize + o1) as usize)?;
            let c2 = enter((a as isize + o2) as usize)?;
            (ca + c1 + c2 + cb) / 4.0
        }
    };
    Some(m.dist * (mean + distance_weight))
}

/// Where a search stops.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stop {
    /// Stop once this cell is closed.
    pub goal: Option<usize>,
    /// Stop once the smallest open g exceeds this (cells beyond stay open: not reached).
    pub max_cost: f64,
}

/// One cell's search state: best cost so far and the parent, whose top bit marks the cell
/// closed (cell indices stay below 2^31).
#[derive(Clone, Copy)]
pub(crate) struct Node {
    pub g: f32,
    pub parent: u32,
}

/// The search's result: per cell its [`Node`], and the nodes expanded.
pub(crate) struct Searched {
    pub node: Vec<Node>,
    pub expanded: usize,
}

impl Searched {
    /// Whether cell `i` was closed (its g is the optimum).
    #[inline]
    pub fn closed(&self, i: usize) -> bool {
        self.node[i].parent & CLOSED != 0
    }

    /// The parent of cell `i`, `None` for a source or a cell not reached.
    #[inline]
    pub(crate) fn parent_of(&self, i: usize) -> Option<usize> {
        let p = self.node[i].parent & !CLOSED;
        (p != NO_PARENT).then_some(p as usize)
    }
}

/// Searches from `sources` (g = 0) forwards (`FORWARD`: g(b) = cost of the best path source →
/// b) or backwards (g(a) = cost of the best path a → source, each step charged in its own
/// heading). `h(col, row)` is the A* heuristic (a consistent lower bound on what is left to the
/// goal; 0 for Dijkstra). `None` when a source is off the grid or the grid has 2^31 cells.
pub(crate) fn search<C: CellCosts + ?Sized, const FORWARD: bool>(
    map: &LayeredMap,
    costs: &C,
    sources: &[usize],
    opts: &PlanOptions,
    h: impl Fn(usize, usize) -> f64,
    stop: Stop,
) -> Option<Searched> {
    let mut f = Frontier::<C, _, FORWARD>::new(map, costs, sources, opts, h, stop)?;
    f.run::<false>(usize::MAX, &mut Vec::new());
    Some(Searched {
        node: f.node,
        expanded: f.expanded,
    })
}

/// Why [`Frontier::run`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Halt {
    /// The goal of its [`Stop`] is closed.
    Goal,
    /// Nothing left to expand (the open list is empty, or its least f is beyond the
    /// [`Stop`]'s cost).
    Done,
    /// The budget of expansions is spent; `run` again to go on.
    Budget,
}

/// A search in progress: its per-cell state, its open list and how it moves. [`search`] runs
/// one to the end; the two-way search (`super::two_way`) runs two in rounds.
///
/// The open list is a radix heap (`radix-heap`) keyed by the f-value's f32 bits (non-negative
/// floats order like their bits): pushes are O(1) and pops touch few buckets, where a binary heap
/// of 16 M entries missed the cache at every level. A search with a consistent heuristic pops
/// f-values in non-decreasing order, which a radix heap needs; a key rounded below the last
/// popped one is raised to it.
pub(crate) struct Frontier<'a, C: ?Sized, H, const FORWARD: bool> {
    costs: &'a C,
    moves: Vec<Move>,
    cols: usize,
    rows: usize,
    headings: usize,
    opts: PlanOptions,
    h: H,
    stop: Stop,
    /// Per cell: g and parent (with the closed bit).
    pub node: Vec<Node>,
    open: radix_heap::RadixHeapMap<std::cmp::Reverse<u32>, u32>,
    /// Cells expanded so far.
    pub expanded: usize,
    /// Per cell, whether it was ever reached (a finite g): kept only when `run` records.
    pub reached: Vec<u64>,
    /// The f of the last cell expanded: no open cell has a smaller one.
    pub last_f: f64,
}

impl<'a, C: CellCosts + ?Sized, H: Fn(usize, usize) -> f64, const FORWARD: bool>
    Frontier<'a, C, H, FORWARD>
{
    /// A search from `sources` (see [`search`]); `None` when a source is off the grid or the
    /// grid has 2^31 cells.
    pub fn new(
        map: &LayeredMap,
        costs: &'a C,
        sources: &[usize],
        opts: &PlanOptions,
        h: H,
        stop: Stop,
    ) -> Option<Self> {
        let (cols, rows) = (map.grid.cols, map.grid.rows);
        let n = cols * rows;
        if n >= NO_PARENT as usize || sources.iter().any(|&s| s >= n) {
            return None;
        }
        let mut f = Frontier {
            costs,
            moves: moves(map, opts.neighbours),
            cols,
            rows,
            headings: map.headings,
            opts: *opts,
            h,
            stop,
            node: vec![
                Node {
                    g: f32::INFINITY,
                    parent: NO_PARENT,
                };
                n
            ],
            open: radix_heap::RadixHeapMap::new(),
            expanded: 0,
            reached: Vec::new(),
            last_f: 0.0,
        };
        for &s in sources {
            f.node[s].g = 0.0;
            // A potential may round a hair below 0: keys are the bits of non-negative floats.
            let key = (f.h)(s % cols, s / cols).max(0.0) as f32;
            f.open.push(std::cmp::Reverse(key.to_bits()), s as u32);
        }
        Some(f)
    }

    /// Marks in [`Frontier::reached`] which cells have a g (from now on, `run::<true>` keeps it).
    pub fn keep_reached(&mut self) {
        let mut reached = vec![0u64; self.node.len().div_ceil(64)];
        for (i, n) in self.node.iter().enumerate() {
            if n.g.is_finite() {
                reached[i / 64] |= 1 << (i % 64);
            }
        }
        self.reached = reached;
    }

    /// Whether cell `i` was reached (needs [`Frontier::keep_reached`]).
    #[inline]
    pub fn was_reached(&self, i: usize) -> bool {
        self.reached[i / 64] & (1 << (i % 64)) != 0
    }

    /// Expands up to `budget` cells. With `RECORD`, each expanded cell and its g go to
    /// `closed`, and the cells reached are marked in [`Frontier::reached`].
    ///
    /// Long: the loop is one function so its hot state (heap, g, parents, moves) stays in
    /// locals; see benches/astar.rs.
    pub fn run<const RECORD: bool>(&mut self, budget: usize, closed: &mut Vec<(u32, f32)>) -> Halt {
        use std::cmp::Reverse;
        let (cols, rows, hl) = (self.cols, self.rows, self.headings);
        let (impassable, distance_weight) = (self.opts.impassable, self.opts.distance_weight);
        let (costs, moves, h, stop) = (self.costs, &self.moves[..], &self.h, self.stop);
        let (node, open, reached) = (&mut self.node, &mut self.open, &mut self.reached);
        // A potential may round a hair below 0: keys are the bits of non-negative floats.
        let key = |f: f64| (f.max(0.0) as f32).to_bits();
        let mut left = budget;
        while let Some((Reverse(f), a)) = open.pop() {
            let a = a as usize;
            if node[a].parent & CLOSED != 0 {
                continue;
            }
            let fa = f32::from_bits(f) as f64;
            if fa > stop.max_cost {
                return Halt::Done;
            }
            self.last_f = fa;
            node[a].parent |= CLOSED;
            self.expanded += 1;
            if RECORD {
                closed.push((a as u32, node[a].g));
            }
            if stop.goal == Some(a) {
                return Halt::Goal;
            }
            let (ac, ar) = (a % cols, a / cols);
            let ga = node[a].g as f64;
            // Two cells from every edge, no move can leave the grid.
            let interior = ac >= 2 && ar >= 2 && ac + 2 < cols && ar + 2 < rows;
            for m in moves {
                let (bc, br) = if FORWARD {
                    (ac as i32 + m.dc, ar as i32 + m.dr)
                } else {
                    (ac as i32 - m.dc, ar as i32 - m.dr)
                };
                if !interior && (bc < 0 || br < 0 || bc >= cols as i32 || br >= rows as i32) {
                    continue;
                }
                let b = if FORWARD {
                    (a as isize + m.off) as usize
                } else {
                    (a as isize - m.off) as usize
                };
                if node[b].parent & CLOSED != 0 {
                    continue;
                }
                // The step runs a → b forwards, b → a backwards.
                let from = if FORWARD { a } else { b };
                let Some(step) = edge(costs, hl, from, m, impassable, distance_weight) else {
                    continue;
                };
                let ng = (ga + step) as f32;
                if ng < node[b].g {
                    node[b] = Node {
                        g: ng,
                        parent: a as u32,
                    };
                    if RECORD {
                        reached[b / 64] |= 1 << (b % 64);
                    }
                    let top = open.top().map_or(0, |t| t.0);
                    let f = key(ng as f64 + h(bc as usize, br as usize)).max(top);
                    open.push(Reverse(f), b as u32);
                }
            }
            left -= 1;
            if left == 0 {
                return Halt::Budget;
            }
        }
        Halt::Done
    }
}
