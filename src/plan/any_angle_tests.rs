//! Oracles of the any-angle pass: the segment integral against an integral the test computes
//! from the sorted boundary crossings (its own layer choice, its own cell lookup) and against
//! fine sampling; the taut route against the grid optimum (≤) and the optimum over every
//! straight segment between cell centres (≥, by brute-force Dijkstra).

use super::*;
use crate::grid::GridSpec;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn grid(cols: usize, rows: usize) -> GridSpec {
    GridSpec {
        min_x: 0.0,
        max_y: rows as f64 * 2.0,
        cell_m: 2.0,
        cols,
        rows,
        epsg: 32633,
    }
}

fn random_map(rng: &mut Xoshiro256PlusPlus, layers: usize, blocked: f64) -> LayeredMap {
    let (cols, rows) = (rng.gen_range(4..12), rng.gen_range(4..10));
    let layers = (0..layers)
        .map(|_| {
            (0..cols * rows)
                .map(|_| {
                    let u: f64 = rng.gen_range(0.0..1.0);
                    if u < blocked / 2.0 {
                        f32::NAN
                    } else if u < blocked {
                        f32::INFINITY
                    } else {
                        rng.gen_range(0.05..1.0) as f32
                    }
                })
                .collect()
        })
        .collect();
    LayeredMap::from_layers(grid(cols, rows), layers)
}

/// The layer of a direction by the test's own reckoning: the bearing clockwise from north
/// (rows grow southwards), rounded to the nearest of `h` equal sectors.
fn nearest_layer(h: usize, dc: f64, dr: f64) -> usize {
    let bearing = dc.atan2(-dr).to_degrees().rem_euclid(360.0);
    ((bearing / (360.0 / h as f64)).round() as usize) % h
}

/// ∫ C along the segment between the centres of a and b, from the sorted t where it crosses a
/// cell boundary (x or y at a half-integer); each piece charged the cost of the cell holding
/// its midpoint. `None` where a piece of positive length lies in a blocked cell.
fn crossing_integral(map: &LayeredMap, a: usize, b: usize, w: f64) -> Option<f64> {
    let cols = map.grid.cols;
    let (ax, ay) = ((a % cols) as f64, (a / cols) as f64);
    let (dx, dy) = ((b % cols) as f64 - ax, (b / cols) as f64 - ay);
    let len = dx.hypot(dy) * map.grid.cell_m;
    if len == 0.0 {
        return Some(0.0);
    }
    let k = if map.headings == 1 {
        0
    } else {
        nearest_layer(map.headings, dx, dy)
    };
    let mut ts = vec![0.0, 1.0];
    for (p, d) in [(ax, dx), (ay, dy)] {
        if d != 0.0 {
            for m in -40..40 {
                let t = (p.floor() + 0.5 + m as f64 - p) / d;
                if t > 0.0 && t < 1.0 {
                    ts.push(t);
                }
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.dedup();
    let mut sum = 0.0;
    for w2 in ts.windows(2) {
        let t = (w2[0] + w2[1]) / 2.0;
        let (x, y) = (
            (ax + t * dx).round() as usize,
            (ay + t * dy).round() as usize,
        );
        let c = map.cost(k, y * cols + x) as f64;
        if !c.is_finite() {
            return None;
        }
        sum += (w2[1] - w2[0]) * c;
    }
    Some(len * (sum + w))
}

#[test]
fn the_segment_integral_equals_the_crossings_and_fine_sampling() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let opts = PlanOptions {
        distance_weight: 0.1,
        ..Default::default()
    };
    let (mut checked, mut refused) = (0, 0);
    for case in 0..400 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3], 0.1);
        let n = map.grid.cols * map.grid.rows;
        let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let ours = segment_cost(&map, a, b, &opts).map(|s| s.0);
        let theirs = crossing_integral(&map, a, b, opts.distance_weight);
        match (ours, theirs) {
            (Some(x), Some(y)) => {
                assert!(
                    (x - y).abs() <= 1e-12 * y.max(1.0),
                    "case {case}: {x} vs {y}"
                );
                checked += 1;
            }
            (None, None) => refused += 1,
            other => panic!("case {case} ({a} → {b}): {other:?}"),
        }
    }
    assert!(
        checked > 150 && refused > 50,
        "{checked} checked, {refused} refused"
    );

    // Fine sampling: 10⁷ midpoints of one long segment at an odd bearing, every cell passable.
    let mut map = random_map(&mut rng, 8, 0.0);
    map.grid = grid(map.grid.cols, map.grid.rows);
    let cols = map.grid.cols;
    let (a, b) = (0, (map.grid.rows - 1) * cols + cols - 2);
    let (x, _) = segment_cost(&map, a, b, &PlanOptions::default()).unwrap();
    let (dx, dy) = ((b % cols) as f64, (b / cols) as f64);
    let k = nearest_layer(8, dx, dy);
    let samples = 10_000_000;
    let sum: f64 = (0..samples)
        .map(|s| {
            let t = (s as f64 + 0.5) / samples as f64;
            let (cx, cy) = ((t * dx).round() as usize, (t * dy).round() as usize);
            map.cost(k, cy * cols + cx) as f64
        })
        .sum();
    let sampled = sum / samples as f64 * dx.hypot(dy) * map.grid.cell_m;
    assert!((x - sampled).abs() <= 1e-6 * sampled, "{x} vs {sampled}");
}

#[test]
fn every_grid_step_is_a_segment_costed_alike() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for case in 0..300 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3], 0.2);
        let n = map.grid.cols * map.grid.rows;
        let a = rng.gen_range(0..n);
        let opts = PlanOptions {
            distance_weight: 0.2,
            ..Default::default()
        };
        for &(dc, dr) in &super::super::MOVES16 {
            let (c, r) = (
                (a % map.grid.cols) as i32 + dc,
                (a / map.grid.cols) as i32 + dr,
            );
            if c < 0 || r < 0 || c >= map.grid.cols as i32 || r >= map.grid.rows as i32 {
                continue;
            }
            let b = r as usize * map.grid.cols + c as usize;
            let step = super::super::step_cost(&map, a, dc, dr, &opts);
            let seg = segment_cost(&map, a, b, &opts).map(|s| s.0);
            match (step, seg) {
                (Some(x), Some(y)) => assert!((x - y).abs() <= 1e-12 * x.max(1.0), "{x} vs {y}"),
                (None, None) => {}
                other => panic!("case {case}, move ({dc}, {dr}): {other:?}"),
            }
        }
    }
}

/// A diagonal between two blocked cells is allowed (it touches them at a corner only, as the
/// grid's diagonal step), a segment through a blocked cell's inside is not.
#[test]
fn corners_are_not_crossed_insides_are() {
    let (f, x) = (0.5f32, f32::INFINITY);
    #[rustfmt::skip]
    let layer = vec![
        f, x, f, f,
        x, f, f, f,
        f, f, x, f,
    ];
    let map = LayeredMap::from_layers(grid(4, 3), vec![layer]);
    let opts = PlanOptions::default();
    // (0,0) → (1,1): touches (1,0) and (0,1) at their shared corner only.
    assert!(segment_cost(&map, 0, 5, &opts).is_some());
    // (1,1) → (3,0), a knight move: crosses (1,1), (2,1), (2,0), (3,0), all free.
    assert!(segment_cost(&map, 5, 3, &opts).is_some());
    // (1,1) → (3,2), a knight move: crosses (2,2).
    assert!(segment_cost(&map, 5, 11, &opts).is_none());
    // (0,0) → (3,2): its first boundary is a column one at t = 1/6, into (1,0).
    assert!(segment_cost(&map, 0, 11, &opts).is_none());
    assert!(
        crossing_integral(&map, 0, 5, 0.0).is_some()
            && crossing_integral(&map, 0, 11, 0.0).is_none()
    );
}

#[test]
fn a_taut_route_lies_between_the_any_angle_optimum_and_the_grid_optimum() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let (mut solved, mut shorter) = (0, 0);
    for case in 0..120 {
        let map = random_map(&mut rng, [1, 8][case % 2], 0.15);
        let n = map.grid.cols * map.grid.rows;
        let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions {
            distance_weight: [0.0, 0.3][case % 2],
            ..Default::default()
        };
        let Some(grid_route) = super::super::astar(&map, s, g, &opts) else {
            continue;
        };
        let taut = pull_taut(&map, &grid_route, &opts, None);
        let cost = taut.route.cost;
        assert!(
            cost <= grid_route.cost * (1.0 + 1e-9),
            "case {case}: {cost} > {}",
            grid_route.cost
        );
        // Every segment's cost by the test's own integral, and their sum.
        let sum: f64 = taut
            .route
            .cells
            .windows(2)
            .map(|w| crossing_integral(&map, w[0], w[1], opts.distance_weight).expect("allowed"))
            .sum();
        assert!(
            (sum - cost).abs() <= 1e-9 * cost.max(1.0),
            "case {case}: {sum} vs {cost}"
        );
        // The optimum over every straight segment between two cell centres.
        let best = pathfinding::prelude::dijkstra(
            &s,
            |&a| {
                (0..n)
                    .filter(|&b| b != a)
                    .filter_map(|b| {
                        let c = crossing_integral(&map, a, b, opts.distance_weight)?;
                        Some((b, (c * 1e9).round() as u64))
                    })
                    .collect::<Vec<_>>()
            },
            |&a| a == g,
        )
        .map(|(_, c)| c as f64 / 1e9)
        .expect("a grid route is an any-angle route");
        assert!(
            cost >= best - 1e-6,
            "case {case}: {cost} below the optimum {best}"
        );
        solved += 1;
        if taut.route.length_m < grid_route.length_m - 1e-9 {
            shorter += 1;
        }
    }
    assert!(
        solved > 60 && shorter > 20,
        "{solved} solved, {shorter} shorter"
    );
}
