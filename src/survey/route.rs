//! The survey route (`locomap survey`): targets and their candidate stretches (`targets`),
//! legs between them estimated on a coarse copy of the platform's map, the stretches chosen
//! within the budget (`select`), then connected on the full map by the planner's own query
//! (`plan::query`, the grid route `plan --grid` plans: a leg's cells are counted step by step
//! into metres per class, so the connections stay on the grid); whatever the real legs make
//! longer than the budget is dropped again, cheapest weight per metre first.
//!
//! Unmeasured classes are priced by a prior: the map is read with never-driven classes at the
//! table's fallback cost (1 by default, the dearest passable cost), so a connection crosses
//! unmeasured ground only where measured ground is much longer. Impassable cells (blocked land
//! cover, attempted-but-not-traversable or over-limit classes, nodata) are never entered, by
//! the connections nor by the stretches.

use super::classes::{ClassGrid, NO_CLASS};
use super::select::{Instance, select};
use super::targets::{self, Excluded, Stretch, Target, TargetRules};
use crate::config::SiteConfig;
use crate::error::{Argument, Error, Result};
use crate::grid::GridSpec;
use crate::heading::Headings;
use crate::plan::{self, LayeredMap, PlanOptions};
use crate::table::CostTable;
use std::collections::HashMap;

/// What to survey.
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyOptions {
    /// Start [x, y] in the site CRS.
    pub from: (f64, f64),
    /// End (default: back to the start).
    pub to: Option<(f64, f64)>,
    /// Largest route length [m].
    pub budget_m: f64,
    /// Targets and stretches.
    pub rules: TargetRules,
}

/// One leg of the survey route.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    /// The target it drives (index into [`SurveyPlan::targets`]), or `None` for a connection.
    pub target: Option<usize>,
    /// Heading (of eight) of a target stretch.
    pub heading: Option<usize>,
    /// Cells in driving order.
    pub cells: Vec<usize>,
    /// Length [m].
    pub length_m: f64,
}

/// A planned survey.
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyPlan {
    /// The map's grid.
    pub grid: GridSpec,
    /// The classes that are targets.
    pub targets: Vec<Target>,
    /// The classes below N samples that are not (why).
    pub excluded: Vec<Excluded>,
    /// Targets without any stretch long enough on this site.
    pub without_stretch: Vec<usize>,
    /// Targets chosen but dropped because the full map has no way to or from their stretch.
    pub unreachable: Vec<usize>,
    /// The route, leg by leg.
    pub legs: Vec<Leg>,
    /// Route length [m].
    pub length_m: f64,
    /// The budget [m].
    pub budget_m: f64,
    /// Metres driven per table class along the whole route (connections included), in table
    /// order.
    pub route_m: Vec<f64>,
    /// Expected windows per metre (1 / (T × planning speed)).
    pub windows_per_m: f64,
    /// The coarse grid's factor used for the selection's leg estimates.
    pub coarse_factor: usize,
}

impl SurveyPlan {
    /// Targets the route drives.
    pub fn covered(&self) -> Vec<usize> {
        let mut t: Vec<usize> = self.legs.iter().filter_map(|l| l.target).collect();
        t.sort_unstable();
        t.dedup();
        t
    }

    /// Share of the targets' weight the route covers (fraction).
    pub fn covered_share(&self) -> f64 {
        let total: f64 = self.targets.iter().map(|t| t.weight).sum();
        let got: f64 = self.covered().iter().map(|&t| self.targets[t].weight).sum();
        if total > 0.0 { got / total } else { 1.0 }
    }

    /// The route's vertices (cell centres) in the site CRS.
    pub fn line(&self, leg: &Leg) -> Vec<(f64, f64)> {
        leg.cells
            .iter()
            .map(|&i| {
                self.grid
                    .cell_centre(i % self.grid.cols, i / self.grid.cols)
            })
            .collect()
    }
}

/// Plans a survey of `table`'s missing classes on `map` (the platform's layered map, read
/// with never-driven classes at the prior cost).
pub fn plan_survey(
    site: &SiteConfig,
    table: &CostTable,
    map: &LayeredMap,
    opts: &SurveyOptions,
) -> Result<SurveyPlan> {
    let classes = ClassGrid::compute(site, table, 8)?;
    if classes.grid != map.grid {
        return Err(Error::Invalid(format!(
            "the map is not on the site's grid ({}×{} cells vs {}×{}); survey with the map \
             `locomap run` made for this site",
            map.grid.cols, map.grid.rows, classes.grid.cols, classes.grid.rows
        )));
    }
    let (targets, excluded) = targets::choose_targets(table, &classes, &opts.rules);
    // The platform's declared limit holds on the connections too.
    let limited;
    let map = match opts.rules.max_slope_deg {
        Some(max) => {
            limited = beyond_slope_impassable(site, table, map, &classes, max)?;
            &limited
        }
        None => map,
    };
    let popts = PlanOptions::default();
    let endpoint = |argument: Argument, xy: (f64, f64)| {
        plan::resolve_endpoint(map, xy, popts.impassable, true)
            .map(|e| e.cell)
            .map_err(|message| Error::Argument { argument, message })
    };
    let start = endpoint(Argument::From, opts.from)?;
    let end = match opts.to {
        Some(xy) => endpoint(Argument::To, xy)?,
        None => start,
    };
    let allowed = |p: usize, dc: i32, dr: i32| plan::step_cost(map, p, dc, dr, &popts).is_some();
    let per_target = targets::find_stretches(&classes, &targets, &opts.rules, start, allowed);
    let without_stretch: Vec<usize> = (0..targets.len())
        .filter(|&t| per_target[t].is_empty())
        .collect();
    let stretches: Vec<Stretch> = per_target.into_iter().flatten().collect();
    let coarse = CoarseMap::new(map);
    let inst = Instance {
        weight: targets.iter().map(|t| t.weight).collect(),
        stretch_target: stretches.iter().map(|s| s.target).collect(),
        stretch_len: stretches.iter().map(|s| s.length_m).collect(),
        legs: coarse.legs(map, start, end, &stretches),
        budget: opts.budget_m,
    };
    let tour = select(&inst);
    let (legs, unreachable) = connect(map, start, end, &stretches, &inst, tour, opts.budget_m)?;
    let length_m = legs.iter().map(|l| l.length_m).sum();
    let route_m = metres_per_class(
        &classes,
        table.cells.len(),
        legs.iter().flat_map(|l| l.cells.iter().copied()),
    );
    Ok(SurveyPlan {
        grid: map.grid,
        targets,
        excluded,
        without_stretch,
        unreachable,
        legs,
        length_m,
        budget_m: opts.budget_m,
        route_m,
        windows_per_m: 1.0 / (opts.rules.window_s * opts.rules.speed_mps),
        coarse_factor: coarse.factor,
    })
}

/// `map` with every cell-heading steeper than `max_deg` (its directional slope, up or down)
/// impassable.
fn beyond_slope_impassable(
    site: &SiteConfig,
    table: &CostTable,
    map: &LayeredMap,
    eight: &ClassGrid,
    max_deg: f64,
) -> Result<LayeredMap> {
    let own;
    let slopes = if map.headings == eight.headings {
        eight
    } else {
        own = ClassGrid::compute(site, table, map.headings)?;
        &own
    };
    let mut out = map.clone();
    let h = map.headings;
    let costs = out.costs.as_f32_mut().ok_or_else(|| {
        Error::Invalid("the survey planner needs Float32 costs, not quantised ones".into())
    })?;
    for i in 0..map.grid.cols * map.grid.rows {
        for k in 0..h {
            if slopes.slope_deg(i, k).abs() > max_deg {
                costs[i * h + k] = f32::INFINITY;
            }
        }
    }
    Ok(out)
}

/// Connects the chosen stretches with the planner's grid query on the full map; while the real
/// route is longer than the budget (or a stretch cannot be reached), the stretch whose removal
/// costs the least weight per metre saved (an unreachable one first) is dropped.
///
/// Long: the drop-and-replan loop keeps its state (stretches kept, legs planned, length) together so its deterministic drop order reads in one place.
fn connect(
    map: &LayeredMap,
    start: usize,
    end: usize,
    stretches: &[Stretch],
    inst: &Instance,
    mut tour: Vec<usize>,
    budget: f64,
) -> Result<(Vec<Leg>, Vec<usize>)> {
    let popts = PlanOptions::default();
    let mut cache: HashMap<(usize, usize), Option<plan::Route>> = HashMap::new();
    let mut unreachable_targets = Vec::new();
    let mut route = |a: usize, b: usize| -> Option<plan::Route> {
        cache
            .entry((a, b))
            .or_insert_with(|| {
                if a == b {
                    Some(plan::Route {
                        cells: vec![a],
                        cost: 0.0,
                        length_m: 0.0,
                        expanded: 0,
                    })
                } else {
                    plan::query::plan_cells(map, (a, b), &popts, (None, None), false)
                        .map(|p| p.route)
                }
            })
            .clone()
    };
    loop {
        let stops: Vec<(usize, usize)> = std::iter::once((start, start))
            .chain(tour.iter().map(|&s| {
                let c = &stretches[s].cells;
                (c[0], c[c.len() - 1])
            }))
            .chain(std::iter::once((end, end)))
            .collect();
        let mut legs = Vec::new();
        let mut unreachable = None;
        for w in 0..stops.len() - 1 {
            match route(stops[w].1, stops[w + 1].0) {
                // A stretch that starts where the last one ended needs no connection.
                Some(r) if r.cells.len() < 2 => {}
                Some(r) => legs.push(Leg {
                    target: None,
                    heading: None,
                    cells: r.cells,
                    length_m: r.length_m,
                }),
                None => {
                    unreachable = Some(w);
                    break;
                }
            }
            if w < tour.len() {
                let s = &stretches[tour[w]];
                legs.push(Leg {
                    target: Some(s.target),
                    heading: Some(s.heading),
                    cells: s.cells.clone(),
                    length_m: s.length_m,
                });
            }
        }
        if let Some(w) = unreachable {
            if w == tour.len() && tour.is_empty() {
                return Err(Error::Invalid(
                    "no route from the start to the end of the survey on this platform's map"
                        .into(),
                ));
            }
            // The stretch the failed leg leads to (or, for the last leg, the one it leaves).
            let s = tour.remove(w.min(tour.len() - 1));
            unreachable_targets.push(stretches[s].target);
            continue;
        }
        let length: f64 = legs.iter().map(|l| l.length_m).sum();
        if length <= budget + 1e-6 || tour.is_empty() {
            if length > budget + 1e-6 {
                return Err(Error::Invalid(format!(
                    "the shortest route from the start to the end of the survey is {length:.0} m, \
                     longer than the budget of {budget:.0} m"
                )));
            }
            unreachable_targets.sort_unstable();
            unreachable_targets.dedup();
            return Ok((legs, unreachable_targets));
        }
        // Drop the stretch with the least weight per metre its removal saves.
        let mut worst: Option<(f64, usize)> = None;
        for i in 0..tour.len() {
            // Around stretch i (stop i + 1): the legs in and out and the stretch itself.
            let (prev, next) = (stops[i].1, stops[i + 2].0);
            let mut leg = |a: usize, b: usize| route(a, b).map_or(f64::INFINITY, |r| r.length_m);
            let (into, out) = (leg(prev, stops[i + 1].0), leg(stops[i + 1].1, next));
            let bypass = leg(prev, next);
            let saved = into + stretches[tour[i]].length_m + out - bypass;
            let ratio = inst.weight[stretches[tour[i]].target] / saved.max(1e-9);
            if saved > 0.0 && worst.is_none_or(|(r, _)| ratio < r) {
                worst = Some((ratio, i));
            }
        }
        tour.remove(worst.map_or(tour.len() - 1, |(_, i)| i));
    }
}

/// Metres driven per table class (`n` classes) along a path of grid cells: each step counts
/// for the class of the cell it enters, in the step's heading (the nearest of the grid's).
pub(crate) fn metres_per_class(
    classes: &ClassGrid,
    n: usize,
    cells: impl Iterator<Item = usize>,
) -> Vec<f64> {
    let g = &classes.grid;
    let h = Headings::new(classes.headings);
    let mut m = vec![0.0; n];
    let mut prev: Option<usize> = None;
    for b in cells {
        if let Some(a) = prev.filter(|&a| a != b) {
            let (dc, dr) = (
                (b % g.cols) as f64 - (a % g.cols) as f64,
                (b / g.cols) as f64 - (a / g.cols) as f64,
            );
            let k = h.layer_of(dc, -dr);
            let c = classes.class(b, k);
            if c != NO_CLASS {
                m[c as usize] += dc.hypot(dr) * g.cell_m;
            }
        }
        prev = Some(b);
    }
    m
}

/// A coarse copy of a layered map for estimating leg lengths: blocks of `factor`² cells, each
/// heading's cost the mean of the block's passable cells in that heading (impassable when none
/// is), eight neighbours.
struct CoarseMap {
    factor: usize,
    cols: usize,
    rows: usize,
    /// `costs[cell · 8 + k]`, +∞ impassable.
    costs: Vec<f32>,
}

/// Cells of the coarse grid the estimates aim at (about 256²).
const COARSE_CELLS: usize = 65_536;

impl CoarseMap {
    fn new(map: &LayeredMap) -> Self {
        let g = &map.grid;
        let factor = ((g.cols * g.rows) as f64 / COARSE_CELLS as f64)
            .sqrt()
            .ceil()
            .max(1.0) as usize;
        let (cols, rows) = (g.cols.div_ceil(factor), g.rows.div_ceil(factor));
        let layers: Vec<usize> = (0..8)
            .map(|k| {
                let (dc, dr) = targets::step_of(k);
                map.layer_of(dc, dr)
            })
            .collect();
        let mut sum = vec![0.0f64; cols * rows * 8];
        let mut count = vec![0u32; cols * rows * 8];
        for r in 0..g.rows {
            for c in 0..g.cols {
                let i = r * g.cols + c;
                let o = ((r / factor) * cols + c / factor) * 8;
                for (k, &layer) in layers.iter().enumerate() {
                    let v = map.cost(layer, i);
                    if v.is_finite() {
                        sum[o + k] += v as f64;
                        count[o + k] += 1;
                    }
                }
            }
        }
        let costs = sum
            .iter()
            .zip(&count)
            .map(|(&s, &n)| {
                if n > 0 {
                    (s / n as f64) as f32
                } else {
                    f32::INFINITY
                }
            })
            .collect();
        Self {
            factor,
            cols,
            rows,
            costs,
        }
    }

    fn coarse_of(&self, grid: &GridSpec, i: usize) -> usize {
        ((i / grid.cols) / self.factor) * self.cols + (i % grid.cols) / self.factor
    }

    /// The legs matrix of [`Instance`]: from each stretch's end (and the start) to each
    /// stretch's beginning (and the end), the length of the cheapest coarse path, at least
    /// the straight line; +∞ when the coarse map has none.
    fn legs(&self, map: &LayeredMap, start: usize, end: usize, s: &[Stretch]) -> Vec<f64> {
        use rayon::prelude::*;
        let g = &map.grid;
        let n = s.len();
        let froms: Vec<usize> = s
            .iter()
            .map(|x| x.cells[x.cells.len() - 1])
            .chain([start])
            .collect();
        let tos: Vec<usize> = s.iter().map(|x| x.cells[0]).chain([end]).collect();
        let xy = |i: usize| ((i % g.cols) as f64, (i / g.cols) as f64);
        let rows: Vec<Vec<f64>> = froms
            .par_iter()
            .map(|&a| {
                let lengths = self.dijkstra_lengths(self.coarse_of(g, a), g.cell_m);
                tos.iter()
                    .map(|&b| {
                        let l = lengths[self.coarse_of(g, b)];
                        let (pa, pb) = (xy(a), xy(b));
                        let straight = (pa.0 - pb.0).hypot(pa.1 - pb.1) * g.cell_m;
                        if l.is_finite() {
                            l.max(straight)
                        } else {
                            f64::INFINITY
                        }
                    })
                    .collect()
            })
            .collect();
        debug_assert_eq!(rows.len(), n + 1);
        rows.into_iter().flatten().collect()
    }

    /// Length [m] of the cheapest coarse path from `src` to every coarse cell.
    fn dijkstra_lengths(&self, src: usize, fine_cell_m: f64) -> Vec<f64> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let n = self.cols * self.rows;
        let cell_m = self.factor as f64 * fine_cell_m;
        let mut cost = vec![f64::INFINITY; n];
        let mut len = vec![f64::INFINITY; n];
        let mut heap = BinaryHeap::new();
        cost[src] = 0.0;
        len[src] = 0.0;
        heap.push(Reverse((0u64, src)));
        while let Some(Reverse((bits, a))) = heap.pop() {
            if f64::from_bits(bits) > cost[a] {
                continue;
            }
            let (ac, ar) = ((a % self.cols) as i64, (a / self.cols) as i64);
            for k in 0..8 {
                let (dc, dr) = targets::step_of(k);
                let (bc, br) = (ac + dc as i64, ar + dr as i64);
                if bc < 0 || br < 0 || bc >= self.cols as i64 || br >= self.rows as i64 {
                    continue;
                }
                let b = (br as usize) * self.cols + bc as usize;
                let (ca, cb) = (self.costs[a * 8 + k], self.costs[b * 8 + k]);
                if !ca.is_finite() || !cb.is_finite() {
                    continue;
                }
                let d = ((dc * dc + dr * dr) as f64).sqrt() * cell_m;
                let c = cost[a] + d * (ca as f64 + cb as f64) / 2.0;
                if c < cost[b] {
                    cost[b] = c;
                    len[b] = len[a] + d;
                    heap.push(Reverse((c.to_bits(), b)));
                }
            }
        }
        len
    }
}
