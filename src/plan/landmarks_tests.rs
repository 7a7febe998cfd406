//! Landmarks (ALT) against an independent Dijkstra (`pathfinding`) over the reference step cost
//! ([`step_cost`]): routes as cheap as the optimum, bounds never above the true cost left,
//! consistent over every step, and farthest-first choices in closed form.

use super::landmarks::{Landmarks, ROUNDING, astar_landmarks};
use super::two_way_tests::{bumpy_map, dijkstra};
use super::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

#[test]
fn landmark_routes_are_as_cheap_as_dijkstra() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3434);
    let mut solved = 0;
    for case in 0..24 {
        let layers = [1, 8, 16][case % 3];
        let (cols, rows) = (rng.gen_range(20..50), rng.gen_range(15..40));
        let map = bumpy_map(&mut rng, cols, rows, layers);
        let map = if case % 4 == 3 { map.quantised() } else { map };
        let n = cols * rows;
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            distance_weight: [0.0, 0.0, 0.3][case % 3],
            two_way: false,
            ..Default::default()
        };
        let count = [1, 2, 4, 8][case % 4];
        let lm = Landmarks::choose(&map, &opts, count, rng.gen_range(0..n)).unwrap();
        for query in 0..6 {
            let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
            let oracle = dijkstra(&map, s, g, &opts);
            let route = astar_landmarks(&map, (s, g), &opts, &lm);
            match (oracle, &route) {
                (None, None) => {}
                (Some(c), Some(r)) => {
                    assert!(
                        (r.cost - c).abs() <= 1e-6 * c.max(1.0),
                        "case {case} query {query}: landmarks {} vs Dijkstra {c}",
                        r.cost
                    );
                    solved += 1;
                }
                (o, r) => panic!(
                    "case {case} query {query}: Dijkstra {o:?}, landmarks {:?}",
                    r.as_ref().map(|r| r.cost)
                ),
            }
        }
    }
    assert!(solved >= 60, "only {solved} queries had a route");
}

/// Dijkstra's cost from every cell to `goal`, over the reference step costs (nano-units):
/// one search per cell, so nothing is shared with the surfaces under test.
fn cost_left(map: &LayeredMap, goal: usize, opts: &PlanOptions) -> Vec<Option<f64>> {
    (0..map.grid.cols * map.grid.rows)
        .map(|v| dijkstra(map, v, goal, opts))
        .collect()
}

#[test]
fn bounds_never_exceed_the_cost_left_and_change_by_at_most_a_step() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(77);
    for case in 0..6 {
        let (cols, rows) = (rng.gen_range(12..22), rng.gen_range(10..16));
        let map = bumpy_map(&mut rng, cols, rows, [8, 16, 1][case % 3]);
        let n = cols * rows;
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            two_way: false,
            ..Default::default()
        };
        let lm = Landmarks::choose(&map, &opts, 3, rng.gen_range(0..n)).unwrap();
        let goal = rng.gen_range(0..n);
        let h = lm.bound(&map, goal, &opts);
        let left = cost_left(&map, goal, &opts);
        for (v, left) in left.iter().enumerate() {
            let hv = h(v % cols, v / cols);
            if let Some(d) = *left {
                assert!(
                    hv <= d + 1e-9,
                    "case {case} cell {v}: bound {hv} > cost left {d}"
                );
            }
            for &(dc, dr) in &MOVES16[..opts.neighbours] {
                let Some(c) = step_cost(&map, v, dc, dr, &opts) else {
                    continue;
                };
                let b =
                    ((v / cols) as i32 + dr) as usize * cols + ((v % cols) as i32 + dc) as usize;
                let hb = h(b % cols, b / cols);
                assert!(
                    hv <= c + hb + 1e-12 * hv.max(1.0),
                    "case {case}: {v} → {b} costs {c}, the bound drops {hv} → {hb}"
                );
            }
        }
    }
}

#[test]
fn a_bound_to_a_landmark_is_the_cost_left_to_it() {
    // With the goal a landmark, d(v, ℓ) − d(ℓ, ℓ) is the exact cost left (less the rounding
    // allowance): the bound uses the surface *to* the landmark, which on a direction-dependent
    // map is not the one from it.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let map = bumpy_map(&mut rng, 18, 14, 8);
    let opts = PlanOptions {
        two_way: false,
        ..Default::default()
    };
    let lm = Landmarks::choose(&map, &opts, 2, 0).unwrap();
    for &goal in &lm.cells {
        let h = lm.bound(&map, goal, &opts);
        let left = cost_left(&map, goal, &opts);
        let mut exact = 0;
        for (v, d) in left.iter().enumerate() {
            if let Some(d) = d {
                let hv = h(v % 18, v / 18);
                assert!(
                    hv >= d * (1.0 - 2.0 * ROUNDING) * lm.shrink - 1e-4 && hv <= d + 1e-9,
                    "cell {v}: bound {hv}, cost left {d}"
                );
                exact += 1;
            }
        }
        assert!(exact > 100, "only {exact} cells reach landmark {goal}");
    }
}

#[test]
fn landmarks_are_chosen_farthest_first() {
    // A uniform 10 × 6 map of cost 1 per metre: costs are octile distances (in cells, × 2 m).
    // From the seed (0, 0) the farthest cell is (9, 5) (9 + 5(√2 − 1) cells); from it, (0, 0);
    // then the cells whose nearer landmark is farthest: (6, 0) and (3, 5), 6 cells from the
    // nearer one (6 + 3(√2 − 1) from the other); (6, 0) has the lower index.
    let map = LayeredMap::from_layers(super::tests::grid(10, 6), vec![vec![1.0; 60]]);
    let opts = PlanOptions {
        two_way: false,
        ..Default::default()
    };
    let lm = Landmarks::choose(&map, &opts, 3, 0).unwrap();
    assert_eq!(lm.cells, vec![59, 0, 6]);
    // Every search is a full one: the seed's and two per landmark, each closing all 60 cells.
    assert_eq!(lm.expanded, 7 * 60);
    // The memory estimate is what the surfaces hold: two f32 per cell and landmark.
    assert_eq!(Landmarks::bytes_per_cell(3), 24);
    assert_eq!(
        lm.dist.len() * std::mem::size_of::<f32>(),
        60 * Landmarks::bytes_per_cell(3) as usize
    );
}

#[test]
fn landmarks_prune_where_the_distance_bound_cannot() {
    // Ground of cost 1 with one cell of 0.01 in a corner: the distance bound is the distance
    // times the least cost, 0.01, and prunes next to nothing; the landmarks' bound is near the
    // cost left.
    let (cols, rows) = (60, 40);
    let mut layer = vec![1.0; cols * rows];
    layer[0] = 0.01;
    let map = LayeredMap::from_layers(super::tests::grid(cols, rows), vec![layer]);
    let opts = PlanOptions {
        two_way: false,
        ..Default::default()
    };
    let (s, g) = (20 * cols + 5, 20 * cols + 55);
    let plain = astar(&map, s, g, &opts).unwrap();
    let lm = Landmarks::choose(&map, &opts, 4, s).unwrap();
    let alt = astar_landmarks(&map, (s, g), &opts, &lm).unwrap();
    assert!((alt.cost - plain.cost).abs() < 1e-9);
    assert!(
        alt.expanded * 4 < plain.expanded,
        "landmarks expanded {} of the distance bound's {}",
        alt.expanded,
        plain.expanded
    );
}

#[test]
fn a_reach_of_fewer_cells_than_landmarks_gives_fewer() {
    // Three passable cells in a row of an impassable 6 × 4 map: from the seed (0) the farthest
    // is 2, from 2 it is 0, then 1; no fourth.
    let mut layer = vec![f32::INFINITY; 24];
    layer[..3].copy_from_slice(&[0.5, 1.0, 1.0]);
    let map = LayeredMap::from_layers(super::tests::grid(6, 4), vec![layer]);
    let opts = PlanOptions {
        two_way: false,
        ..Default::default()
    };
    let lm = Landmarks::choose(&map, &opts, 8, 0).unwrap();
    assert_eq!(lm.cells, vec![2, 0, 1]);
    let route = astar_landmarks(&map, (0, 2), &opts, &lm).unwrap();
    assert_eq!(route.cells, vec![0, 1, 2]);
    let h = lm.bound(&map, 2, &opts);
    // Two steps of 2 m (the test grid's cells) at mean costs 0.75 and 1: 3.5, above the
    // distance bound (4 m × 0.5).
    assert!((route.cost - 3.5).abs() < 1e-12);
    // s = 1 − 2^-23 · 3.5 / (2 m · 0.5): the largest surface value over the cheapest step.
    assert_eq!(lm.shrink, 1.0 - 3.5 / 8_388_608.0);
    assert!(
        (h(0, 0) - 3.5 * (1.0 - 2.0 * ROUNDING) * lm.shrink).abs() < 1e-12,
        "{}",
        h(0, 0)
    );
    // A cell no surface reached cannot reach the landmarks, which the goal reaches: it cannot
    // reach the goal.
    assert_eq!(h(5, 3), f64::INFINITY);
}
