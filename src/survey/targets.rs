//! The classes a survey should drive and where they can be driven: targets are the classes
//! (land cover × directional slope class) with fewer than N samples that the platform may
//! attempt, weighted by the share of the map they cover; candidate stretches are straight runs
//! of one target class in one of the eight headings, long enough to collect the windows the
//! class still lacks.

use super::classes::{ClassGrid, NO_CLASS};
use crate::heading::Headings;
use crate::table::{CostTable, Provenance};

/// Windows a stretch is lengthened by beyond those needed: the first and last window of a
/// stretch start or end on another class, and the GMM filter drops a few.
pub(crate) const MARGIN_WINDOWS: usize = 3;

/// What makes a class a target and a stretch long enough.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetRules {
    /// A class with fewer samples than this is a target (default: the table's ε).
    pub min_samples: usize,
    /// The platform's declared steepest slope [deg] (`platform.max_slope_deg`): stretches
    /// only cross cells whose directional slope is within it, so classes beyond it are never
    /// targets.
    pub max_slope_deg: Option<f64>,
    /// Window period T [s].
    pub window_s: f64,
    /// The speed a stretch is planned for [m/s]: the platform's `max_speed_mps`, the fastest
    /// it records at, so a slower drive collects more windows, never fewer.
    pub speed_mps: f64,
    /// Candidate stretches kept per target.
    pub candidates: usize,
    /// Least distance between two candidates of one target [m].
    pub spacing_m: f64,
}

/// A class to drive.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Index into the table's cells.
    pub class: usize,
    /// Land-cover abbreviation and slope class, for files.
    pub abbr: String,
    /// Slope class.
    pub slope_class: i32,
    /// Samples it has.
    pub n: usize,
    /// Windows it still needs.
    pub needed: usize,
    /// Share of the map's cell-headings it covers (the weight the survey maximises).
    pub weight: f64,
}

/// A class that is not a target, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Excluded {
    /// Index into the table's cells.
    pub class: usize,
    /// Why.
    pub reason: String,
}

/// A straight run of cells of one target in one heading.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Stretch {
    /// Index into the targets.
    pub target: usize,
    /// Heading (of eight).
    pub heading: usize,
    /// Cells in driving order.
    pub cells: Vec<usize>,
    /// Length from the first to the last cell centre [m].
    pub length_m: f64,
}

/// The grid step of heading `k` of eight: (columns, rows), rows growing southwards.
pub(crate) fn step_of(k: usize) -> (i32, i32) {
    let (e, n) = Headings::new(8).unit_vector(k);
    (e.round() as i32, -(n.round() as i32))
}

/// Targets and the classes left out, from the table and the class grid (eight headings).
pub(crate) fn choose_targets(
    table: &CostTable,
    classes: &ClassGrid,
    rules: &TargetRules,
) -> (Vec<Target>, Vec<Excluded>) {
    let mut counts = vec![0u64; table.cells.len()];
    let mut total = 0u64;
    for &c in &classes.classes {
        if c != NO_CLASS {
            counts[c as usize] += 1;
        }
    }
    for i in 0..classes.gradients.len() {
        total += classes.has_data(i) as u64;
    }
    let total = (total * classes.headings as u64).max(1) as f64;
    let n_classes = table.slope_classes.len();
    let edges = &table.slope_edges_deg;
    let (mut targets, mut excluded) = (Vec::new(), Vec::new());
    for (i, cell) in table.cells.iter().enumerate() {
        let lc = table.land_covers.iter().find(|l| l.code == cell.land_cover);
        if cell.provenance == Provenance::Blocked || lc.is_none_or(|l| l.blocked) {
            continue;
        }
        if cell.n >= rules.min_samples {
            continue;
        }
        let k = i % n_classes;
        let (lo, hi) = (edges[k], edges[k + 1]);
        // The gentlest slope of the class: 0 when it holds 0°.
        let gentlest = if lo <= 0.0 && hi >= 0.0 {
            0.0
        } else {
            lo.abs().min(hi.abs())
        };
        let reason = match cell.provenance {
            Provenance::NotTraversable => Some("attempted and not traversable".to_string()),
            Provenance::OverLimit => Some("a feature reached its safety limit".to_string()),
            _ if counts[i] == 0 => Some("not on this site's map".to_string()),
            _ => match rules.max_slope_deg {
                Some(m) if gentlest >= m => {
                    Some(format!("steeper than the platform's max_slope_deg = {m}"))
                }
                _ => None,
            },
        };
        if let Some(reason) = reason {
            excluded.push(Excluded { class: i, reason });
            continue;
        }
        targets.push(Target {
            class: i,
            abbr: lc.map_or_else(String::new, |l| l.abbr.clone()),
            slope_class: cell.slope_class,
            n: cell.n,
            needed: rules.min_samples - cell.n,
            weight: counts[i] as f64 / total,
        });
    }
    (targets, excluded)
}

/// The length [m] a stretch of `target` must have.
pub(crate) fn needed_length_m(target: &Target, rules: &TargetRules) -> f64 {
    (target.needed + MARGIN_WINDOWS) as f64 * rules.window_s * rules.speed_mps
}

/// Candidate stretches per target: every maximal straight run of the target's class in one
/// heading (cells within the slope limit, each step `allowed`) that is long enough gives one
/// candidate, its middle part of the needed length; per target the candidates nearest to
/// `near` (a cell), at least `spacing_m` apart, are kept. Deterministic: ties go to the lower
/// cell index and heading.
///
/// Long: the scan over cells and headings and the per-target spacing filter share the candidate order the result's determinism depends on.
pub(crate) fn find_stretches(
    classes: &ClassGrid,
    targets: &[Target],
    rules: &TargetRules,
    near: usize,
    allowed: impl Fn(usize, i32, i32) -> bool,
) -> Vec<Vec<Stretch>> {
    let g = &classes.grid;
    let (cols, rows) = (g.cols as i32, g.rows as i32);
    let mut target_of = vec![usize::MAX; u16::MAX as usize + 1];
    for (t, tg) in targets.iter().enumerate() {
        target_of[tg.class] = t;
    }
    let mut runs: Vec<Vec<Stretch>> = vec![Vec::new(); targets.len()];
    for k in 0..8 {
        let (dc, dr) = step_of(k);
        let step_m = ((dc * dc + dr * dr) as f64).sqrt() * g.cell_m;
        let ok = |i: usize| -> Option<usize> {
            let c = classes.class(i, k);
            if c == NO_CLASS || target_of[c as usize] == usize::MAX {
                return None;
            }
            let within = rules
                .max_slope_deg
                .is_none_or(|m| classes.slope_deg(i, k).abs() <= m);
            within.then_some(target_of[c as usize])
        };
        for r0 in 0..rows {
            for c0 in 0..cols {
                let (pc, pr) = (c0 - dc, r0 - dr);
                if pc >= 0 && pr >= 0 && pc < cols && pr < rows {
                    continue; // not the first cell of a line in this heading
                }
                let (mut c, mut r) = (c0, r0);
                let mut run: Vec<usize> = Vec::new();
                let mut run_target = usize::MAX;
                loop {
                    let inside = c >= 0 && r >= 0 && c < cols && r < rows;
                    let i = (r * cols + c) as usize;
                    let t = if inside { ok(i) } else { None };
                    let joins =
                        t == Some(run_target) && run.last().is_some_and(|&p| allowed(p, dc, dr));
                    if !joins {
                        if run_target != usize::MAX {
                            keep_run(
                                &mut runs[run_target],
                                &run,
                                run_target,
                                k,
                                step_m,
                                rules,
                                targets,
                            );
                        }
                        run.clear();
                        run_target = t.unwrap_or(usize::MAX);
                    }
                    if !inside {
                        break;
                    }
                    if t.is_some() {
                        run.push(i);
                    }
                    c += dc;
                    r += dr;
                }
            }
        }
    }
    let (nc, nr) = ((near % g.cols) as f64, (near / g.cols) as f64);
    runs.into_iter()
        .map(|mut cands| {
            let dist = |s: &Stretch| {
                let i = s.cells[0];
                ((i % g.cols) as f64 - nc).hypot((i / g.cols) as f64 - nr) * g.cell_m
            };
            cands.sort_by(|a, b| {
                dist(a)
                    .total_cmp(&dist(b))
                    .then(a.cells[0].cmp(&b.cells[0]))
                    .then(a.heading.cmp(&b.heading))
            });
            let mut kept: Vec<Stretch> = Vec::new();
            for s in cands {
                if kept.len() == rules.candidates {
                    break;
                }
                let (sc, sr) = ((s.cells[0] % g.cols) as f64, (s.cells[0] / g.cols) as f64);
                let apart = kept.iter().all(|k| {
                    let (kc, kr) = ((k.cells[0] % g.cols) as f64, (k.cells[0] / g.cols) as f64);
                    (sc - kc).hypot(sr - kr) * g.cell_m >= rules.spacing_m
                });
                if apart {
                    kept.push(s);
                }
            }
            kept
        })
        .collect()
}

/// A run long enough for its target becomes a candidate: its middle, of the needed length.
fn keep_run(
    out: &mut Vec<Stretch>,
    run: &[usize],
    target: usize,
    heading: usize,
    step_m: f64,
    rules: &TargetRules,
    targets: &[Target],
) {
    let need = needed_length_m(&targets[target], rules);
    let steps = (need / step_m).ceil() as usize;
    if run.len() < steps + 1 {
        return;
    }
    let skip = (run.len() - (steps + 1)) / 2;
    out.push(Stretch {
        target,
        heading,
        cells: run[skip..skip + steps + 1].to_vec(),
        length_m: steps as f64 * step_m,
    });
}
