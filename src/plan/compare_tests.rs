//! Oracles of the exact path cost: the planner's integer supercover walk on segments between
//! cell centres (another algorithm over the same integral), a hand-computed case, and fine
//! sampling on segments between arbitrary points, some off the map.

use super::*;
use crate::grid::GridSpec;
use crate::plan::PlanOptions;
use crate::plan::any_angle::segment_cost;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A `cols` × `rows` map of 2 m cells, every layer random in [0.05, 1), a share `blocked` of
/// the cell-headings impassable (∞) or nodata (NaN).
fn random_map(rng: &mut Xoshiro256PlusPlus, layers: usize, blocked: f64) -> LayeredMap {
    let (cols, rows) = (rng.gen_range(4..12), rng.gen_range(4..10));
    let grid = GridSpec {
        min_x: 500.0,
        max_y: 7000.0,
        cell_m: 2.0,
        cols,
        rows,
        epsg: 32633,
    };
    let layers = (0..layers)
        .map(|_| {
            (0..cols * rows)
                .map(|_| match rng.gen_range(0.0..1.0) {
                    u if u < blocked / 2.0 => f32::NAN,
                    u if u < blocked => f32::INFINITY,
                    _ => rng.gen_range(0.05..1.0) as f32,
                })
                .collect()
        })
        .collect();
    LayeredMap::from_layers(grid, layers)
}

fn centre(map: &LayeredMap, cell: usize) -> (f64, f64) {
    let g = &map.grid;
    let (c, r) = ((cell % g.cols) as f64, (cell / g.cols) as f64);
    (
        g.min_x + (c + 0.5) * g.cell_m,
        g.max_y - (r + 0.5) * g.cell_m,
    )
}

#[test]
fn between_cell_centres_the_exact_cost_is_the_planners_segment_cost() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let opts = PlanOptions::default();
    let mut checked = 0;
    for case in 0..400 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3], 0.1);
        let n = map.grid.cols * map.grid.rows;
        // A polyline of three cell centres: each segment the planner allows is costed alike.
        let cells: Vec<usize> = (0..3).map(|_| rng.gen_range(0..n)).collect();
        let planner: Option<f64> = cells
            .windows(2)
            .map(|w| segment_cost(&map, w[0], w[1], &opts).map(|s| s.0))
            .sum();
        let Some(planner) = planner else { continue };
        let line: Vec<_> = cells.iter().map(|&c| centre(&map, c)).collect();
        let ours = exact_cost(&map, &line);
        assert!(
            (ours - planner).abs() <= 1e-12 * planner.max(1.0),
            "case {case} {cells:?}: {ours} vs the planner's {planner}"
        );
        checked += 1;
    }
    assert!(checked > 150, "{checked} checked");
}

#[test]
fn a_hand_computed_path_and_its_part_off_the_map() {
    // One row of four 1 m cells costing 0.2, 0.4, 0.6, ∞ (impassable: cost 1 on a path).
    let grid = GridSpec {
        min_x: 0.0,
        max_y: 1.0,
        cell_m: 1.0,
        cols: 4,
        rows: 1,
        epsg: 32633,
    };
    let map = LayeredMap::from_layers(grid, vec![vec![0.2, 0.4, 0.6, f32::INFINITY]]);
    // The map's costs as stored (f32: 0.6 is 0.600000024).
    let [c0, c1, c2] = [0.2f32, 0.4, 0.6].map(f64::from);
    // 0.75 m in the first cell, 1 m in the second, 0.75 m in the third.
    let c = exact_cost(&map, &[(0.25, 0.5), (2.75, 0.5)]);
    assert!((c - (0.75 * c0 + c1 + 0.75 * c2)).abs() < 1e-15, "{c}");
    // From 2.5 east to 6.0: 0.5 m at 0.6, 1 m impassable and 2 m off the map at cost 1.
    let c = exact_cost(&map, &[(2.5, 0.5), (6.0, 0.5)]);
    assert!((c - (0.5 * c2 + 3.0)).abs() < 1e-15, "{c}");
    // A polyline: there and back (one layer), the cost twice.
    let c = exact_cost(&map, &[(0.25, 0.5), (2.75, 0.5), (0.25, 0.5)]);
    assert!(
        (c - 2.0 * (0.75 * c0 + c1 + 0.75 * c2)).abs() < 1e-15,
        "{c}"
    );
}

#[test]
fn between_any_points_the_exact_cost_is_fine_sampling_within_its_error_bound() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let samples = 200_000;
    let mut worst: f64 = 0.0;
    for case in 0..60 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3], 0.1);
        let g = map.grid;
        // Points up to 3 cells beyond the map on every side.
        let mut point = || {
            (
                g.min_x + rng.gen_range(-3.0..g.cols as f64 + 3.0) * g.cell_m,
                g.max_y - rng.gen_range(-3.0..g.rows as f64 + 3.0) * g.cell_m,
            )
        };
        let (p, q) = (point(), point());
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let length = dx.hypot(dy);
        // The test's own layer: the bearing clockwise from north, nearest of h sectors.
        let h = map.headings;
        let k = ((dx.atan2(dy).to_degrees().rem_euclid(360.0) / (360.0 / h as f64)).round()
            as usize)
            % h;
        let cost_at = |x: f64, y: f64| {
            let (c, r) = ((x - g.min_x) / g.cell_m, (g.max_y - y) / g.cell_m);
            if c < 0.0 || r < 0.0 || c >= g.cols as f64 || r >= g.rows as f64 {
                return 1.0;
            }
            let v = map.cost(k, r as usize * g.cols + c as usize) as f64;
            if v.is_finite() { v } else { 1.0 }
        };
        let sampled: f64 = (0..samples)
            .map(|s| {
                let t = (s as f64 + 0.5) / samples as f64;
                cost_at(p.0 + t * dx, p.1 + t * dy)
            })
            .sum::<f64>()
            * length
            / samples as f64;
        let ours = exact_cost(&map, &[p, q]);
        // Midpoint sampling of a step function errs by at most one sample's length times the
        // jump (≤ 1) at each boundary the segment crosses.
        let crossings = (dx.abs() + dy.abs()) / g.cell_m + 2.0;
        let bound = crossings * length / samples as f64;
        assert!(
            (ours - sampled).abs() <= bound,
            "case {case}: exact {ours}, sampled {sampled}, bound {bound}"
        );
        worst = worst.max((ours - sampled).abs() / bound);
    }
    // The bound is not loose by orders of magnitude (observed: the error reaches a good part
    // of it).
    assert!(worst > 0.01, "worst error / bound {worst}");
}
