use super::compare::*;
use super::*;
use crate::config::UnknownCost;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub(super) fn grid(cols: usize, rows: usize) -> GridSpec {
    GridSpec {
        min_x: 0.0,
        max_y: rows as f64 * 2.0,
        cell_m: 2.0,
        cols,
        rows,
        epsg: 32633,
    }
}

fn random_map(rng: &mut Xoshiro256PlusPlus, layers: usize) -> LayeredMap {
    let (cols, rows) = (rng.gen_range(4..14), rng.gen_range(4..12));
    let layers = (0..layers)
        .map(|_| {
            (0..cols * rows)
                .map(|_| {
                    let u: f64 = rng.gen_range(0.0..1.0);
                    if u < 0.08 {
                        f32::NAN
                    } else if u < 0.2 {
                        f32::INFINITY
                    } else if u < 0.25 {
                        1.0 // saturated: passable at cost 1
                    } else {
                        rng.gen_range(0.0..0.99) as f32
                    }
                })
                .collect()
        })
        .collect();
    LayeredMap::from_layers(grid(cols, rows), layers)
}

#[test]
fn astar_cost_equals_a_dijkstra_oracle() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
    let mut solved = 0;
    for case in 0..300 {
        let layers = [1, 8, 16][case % 3];
        let map = random_map(&mut rng, layers);
        let n = map.grid.cols * map.grid.rows;
        let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            distance_weight: [0.0, 0.3][case % 2],
            ..Default::default()
        };
        let moves: Vec<(i32, i32)> = MOVES16[..opts.neighbours].to_vec();
        let cols = map.grid.cols;
        let oracle = pathfinding::prelude::dijkstra(
            &s,
            |&a| {
                moves
                    .iter()
                    .filter_map(|&(dc, dr)| {
                        let c = step_cost(&map, a, dc, dr, &opts)?;
                        let b = ((a / cols) as i32 + dr) as usize * cols
                            + ((a % cols) as i32 + dc) as usize;
                        Some((b, (c * 1e9).round() as u64))
                    })
                    .collect::<Vec<_>>()
            },
            |&a| a == g,
        );
        let route = astar(&map, s, g, &opts);
        match (oracle, route) {
            (None, None) => {}
            (Some((_, c)), Some(r)) => {
                assert!(
                    (r.cost - c as f64 / 1e9).abs() < 1e-6,
                    "case {case}: A* {} vs Dijkstra {}",
                    r.cost,
                    c as f64 / 1e9
                );
                assert_eq!((r.cells[0], *r.cells.last().unwrap()), (s, g));
                solved += 1;
            }
            (o, r) => panic!(
                "case {case}: oracle {:?} vs A* {:?}",
                o.map(|x| x.1),
                r.map(|x| x.cost)
            ),
        }
    }
    assert!(solved > 100, "{solved} solvable cases");
}

#[test]
fn never_enters_impassable_or_nodata_cells() {
    // A wall of impassable cells with one nodata gap: the route goes around the end.
    let (cols, rows) = (10, 8);
    let mut cost = vec![0.2f32; cols * rows];
    for r in 0..7 {
        cost[r * cols + 5] = if r == 3 { f32::NAN } else { f32::INFINITY };
    }
    let map = LayeredMap::from_layers(grid(cols, rows), vec![cost.clone()]);
    let route = astar(&map, 3 * cols + 1, 3 * cols + 8, &PlanOptions::default()).unwrap();
    assert!(route.cells.iter().all(|&i| cost[i].is_finite()));
    assert!(
        route.cells.iter().any(|&i| i / cols == 7),
        "around the end of the wall"
    );
    // A knight move may not cut the wall's corner either.
    let r16 = astar(
        &map,
        3 * cols + 1,
        3 * cols + 8,
        &PlanOptions {
            neighbours: 16,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r16.cost <= route.cost + 1e-9);
    for w in r16.cells.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dc, dr) = (
            (b % cols) as i32 - (a % cols) as i32,
            (b / cols) as i32 - (a / cols) as i32,
        );
        assert!(step_cost(&map, a, dc, dr, &PlanOptions::default()).is_some());
    }
}

#[test]
fn uphill_and_downhill_cost_differently() {
    // 8 layers; heading north (rows decreasing) climbs: 0.8, south descends: 0.1, others 0.4.
    let (cols, rows) = (5, 30);
    let layers: Vec<Vec<f32>> = (0..8)
        .map(|k| {
            vec![
                match k {
                    0 => 0.8,
                    4 => 0.1,
                    _ => 0.4,
                };
                cols * rows
            ]
        })
        .collect();
    let map = LayeredMap::from_layers(grid(cols, rows), layers);
    let (south, north) = (29 * cols + 2, 2);
    let up = astar(&map, south, north, &PlanOptions::default()).unwrap();
    let down = astar(&map, north, south, &PlanOptions::default()).unwrap();
    assert!(
        (down.cost - 29.0 * 2.0 * 0.1).abs() < 1e-5,
        "straight down: {}",
        down.cost
    );
    assert!(
        up.cost > 2.0 * down.cost,
        "up {} down {}",
        up.cost,
        down.cost
    );
    let c_up = path_cost(&map, &[(5.0, 1.0), (5.0, 59.0)]).cost;
    assert!(
        (c_up - 58.0 * 0.8).abs() < 1e-4,
        "polyline cost uses the heading's layer: {c_up}"
    );
}

#[test]
fn frechet_and_ape_known_answers() {
    let a = vec![(0.0, 0.0), (50.0, 0.0), (50.0, 40.0)];
    assert!(frechet_m(&a, &a, 1.0) < 1e-12);
    let b: Vec<(f64, f64)> = vec![(0.0, 3.0), (100.0, 3.0)];
    let c: Vec<(f64, f64)> = vec![(0.0, 0.0), (100.0, 0.0)];
    assert!(
        (frechet_m(&b, &c, 1.0) - 3.0).abs() < 1e-9,
        "parallel lines 3 m apart"
    );
    let r = resample(&c, 1.0);
    assert_eq!(r.len(), 101);
    assert!((length_m(&a) - 90.0).abs() < 1e-12);
    // The paper's Table 9, Rovo3, Expert 1: 545.08 against the planned 516.76.
    assert!((ape_pct(545.08, 516.76) - 5.48).abs() < 0.005);
}

/// Bands are read by name: a map whose heading bands come in another order plans the same.
#[test]
fn heading_bands_are_read_by_name() {
    use crate::io::geotiff::{Band, write_bands};
    let dir = tempfile::tempdir().unwrap();
    let g = GridSpec {
        epsg: 32633,
        ..grid(3, 3)
    };
    let value = |v: f32| vec![v; 9];
    let (e, n, w, s, up) = (value(0.3), value(0.1), value(0.4), value(0.2), value(0.9));
    let path = dir.path().join("m.tif");
    let bands = [
        ("E", &e),
        ("max_uphill", &up),
        ("N", &n),
        ("W", &w),
        ("S", &s),
    ];
    let bands: Vec<Band<f32>> = bands
        .iter()
        .map(|(d, v)| Band {
            description: d,
            values: v,
        })
        .collect();
    write_bands(&path, &g, &bands, &Default::default()).unwrap();
    let map = LayeredMap::read(&path, UnknownCost::Impassable).unwrap();
    assert_eq!(map.headings, 4);
    let got: Vec<f32> = (0..4).map(|k| map.cost(k, 4)).collect();
    assert_eq!(
        got,
        [0.1, 0.3, 0.2, 0.4],
        "N, E, S, W whatever the file order"
    );
    // A band that is not a heading of the map is refused, naming it.
    let odd = dir.path().join("odd.tif");
    let bands: Vec<Band<f32>> = [("N", &n), ("E", &e), ("uphill", &s), ("W", &w)]
        .iter()
        .map(|(d, v)| Band {
            description: d,
            values: v,
        })
        .collect();
    write_bands(&odd, &g, &bands, &Default::default()).unwrap();
    let err = LayeredMap::read(&odd, UnknownCost::Impassable)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("band 3 (uphill)") && err.contains("N, E, S, W"),
        "{err}"
    );
}

/// On a 500 × 500 map (250 000 cells, so the radix heap's f32 keys are exercised), A*'s cost
/// equals an independent Dijkstra (pathfinding) over the same step costs, and the returned path
/// re-costed here step by step from the stored cell costs (not through `step_cost`) equals
/// `route.cost` to 1e-9 relative.
#[test]
fn astar_on_a_large_map_is_optimal_and_its_cost_adds_up() {
    let (cols, rows) = (500usize, 500usize);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let layers: Vec<Vec<f32>> = (0..8)
        .map(|_| {
            (0..cols * rows)
                .map(|_| {
                    let u: f64 = rng.gen_range(0.0..1.0);
                    if u < 0.05 {
                        f32::INFINITY
                    } else if u < 0.07 {
                        f32::NAN
                    } else {
                        // Close to the minimum, so the heuristic is tight and an
                        // inadmissible one (e.g. × 1.5) shows.
                        rng.gen_range(0.5..1.0) as f32
                    }
                })
                .collect()
        })
        .collect();
    let map = LayeredMap::from_layers(grid(cols, rows), layers);
    let opts = PlanOptions::default();
    let (s, g) = (3 * cols + 4, (rows - 5) * cols + cols - 7);
    let route = astar(&map, s, g, &opts).expect("a route across the map");
    // Re-cost: step a → b in the layer of its heading, dist · (C(a) + C(b)) / 2.
    let mut total = 0.0;
    for w in route.cells.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dc, dr) = (
            (b % cols) as i32 - (a % cols) as i32,
            (b / cols) as i32 - (a / cols) as i32,
        );
        assert!(
            dc.abs() <= 1 && dr.abs() <= 1 && (dc, dr) != (0, 0),
            "a king move"
        );
        let k = crate::heading::Headings::new(8).layer_of(dc as f64, -dr as f64);
        let (ca, cb) = (map.cost(k, a) as f64, map.cost(k, b) as f64);
        assert!(
            ca.is_finite() && cb.is_finite(),
            "never through impassable or nodata"
        );
        total += ((dc * dc + dr * dr) as f64).sqrt() * map.grid.cell_m * (ca + cb) / 2.0;
    }
    assert!(
        (total / route.cost - 1.0).abs() < 1e-9,
        "re-costed {total} vs route.cost {}",
        route.cost
    );
    let oracle = pathfinding::prelude::dijkstra(
        &s,
        |&a| {
            MOVES16[..8]
                .iter()
                .filter_map(|&(dc, dr)| {
                    let c = step_cost(&map, a, dc, dr, &opts)?;
                    let b = ((a / cols) as i32 + dr) as usize * cols
                        + ((a % cols) as i32 + dc) as usize;
                    Some((b, (c * 1e9).round() as u64))
                })
                .collect::<Vec<_>>()
        },
        |&a| a == g,
    )
    .expect("Dijkstra finds it too");
    let best = oracle.1 as f64 / 1e9;
    // The f32 keys order the search only: A* may be at most their rounding (6e-8) above optimal;
    // observed equal to 1e-12.
    assert!(
        route.cost >= best - 1e-6 && route.cost <= best * (1.0 + 1e-7),
        "A* {} vs Dijkstra {best}",
        route.cost
    );
}

/// The discrete Fréchet distance by the textbook dynamic programme (Eiter & Mannila 1994),
/// written out here: ca[i][j] = max(d(a_i, b_j), min(ca[i−1][j], ca[i−1][j−1], ca[i][j−1])).
fn frechet_dp(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let d = |i: usize, j: usize| (a[i].0 - b[j].0).hypot(a[i].1 - b[j].1);
    let mut ca = vec![vec![0.0f64; b.len()]; a.len()];
    for i in 0..a.len() {
        for j in 0..b.len() {
            let prev = match (i, j) {
                (0, 0) => 0.0,
                (0, _) => ca[0][j - 1],
                (_, 0) => ca[i - 1][0],
                _ => ca[i - 1][j].min(ca[i - 1][j - 1]).min(ca[i][j - 1]),
            };
            ca[i][j] = d(i, j).max(prev);
        }
    }
    ca[a.len() - 1][b.len() - 1]
}

/// `frechet_m` equals the DP oracle on random polylines (resampled alike), a path against its
/// reverse included, and resampling keeps the spacing and both ends.
#[test]
fn frechet_matches_a_dynamic_programming_oracle() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(31);
    let mut line = |n: usize| -> Vec<(f64, f64)> {
        let (mut x, mut y) = (rng.gen_range(0.0..50.0), rng.gen_range(0.0..50.0));
        (0..n)
            .map(|_| {
                x += rng.gen_range(-8.0..12.0);
                y += rng.gen_range(-8.0..12.0);
                (x, y)
            })
            .collect()
    };
    for case in 0..40 {
        let a = line(2 + case % 7);
        let b = if case % 5 == 0 {
            a.iter().rev().copied().collect()
        } else {
            line(2 + (case * 3) % 9)
        };
        let spacing = [1.0, 2.5, 0.7][case % 3];
        let (ra, rb) = (resample(&a, spacing), resample(&b, spacing));
        let (got, want) = (frechet_m(&a, &b, spacing), frechet_dp(&ra, &rb));
        assert!((got - want).abs() < 1e-9, "case {case}: {got} vs DP {want}");
        if case % 5 == 0 {
            // Walking a path against its reverse, both ends must be held apart at some moment.
            let ends = (a[0].0 - a[a.len() - 1].0).hypot(a[0].1 - a[a.len() - 1].1);
            assert!(got >= ends - 1e-9, "case {case}: {got} < end gap {ends}");
        }
        for w in ra.windows(2).take(ra.len().saturating_sub(2)) {
            let step = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
            // Along a straight piece the step is the spacing; across a vertex the chord is
            // shorter, never longer.
            assert!(step <= spacing + 1e-9, "case {case}: resampled step {step}");
        }
        assert_eq!((ra[0], *ra.last().unwrap()), (a[0], *a.last().unwrap()));
    }
}

#[test]
fn quantised_maps_plan_optimally_for_their_rounded_costs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let mut solved = 0;
    for case in 0..100 {
        let map = random_map(&mut rng, [1, 8][case % 2]);
        let q = map.quantised();
        let step = q.costs.quantised_step().unwrap();
        // Each code stands for its cost rounded to the step; impassable and nodata keep theirs.
        for j in 0..map.costs.len() {
            let (v, c) = (map.costs.get(j), q.costs.get(j));
            if v.is_nan() {
                assert!(c.is_nan());
            } else if v.is_infinite() {
                assert!(c.is_infinite());
            } else {
                assert!(
                    (v - c).abs() <= step / 2.0 + 1e-6,
                    "{v} → {c} (step {step})"
                );
            }
        }
        // The same map with the rounded costs as Float32: A* on the codes gives its optimum.
        let n = map.grid.cols * map.grid.rows;
        let rounded = LayeredMap::from_layers(
            map.grid,
            (0..map.headings)
                .map(|k| (0..n).map(|i| q.cost(k, i)).collect())
                .collect(),
        );
        let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions::default();
        match (astar(&q, s, g, &opts), astar(&rounded, s, g, &opts)) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                assert!(
                    (a.cost - b.cost).abs() < 1e-9 * b.cost.max(1.0),
                    "case {case}"
                );
                solved += 1;
            }
            (a, b) => panic!(
                "case {case}: {:?} vs {:?}",
                a.map(|r| r.cost),
                b.map(|r| r.cost)
            ),
        }
    }
    assert!(solved > 30, "{solved}");
}

/// Dijkstra (the `pathfinding` crate) over the expanded state graph: states (cell, heading of
/// the move that entered it) plus one start state; each move costs the reference `step_cost`
/// plus `turn` per 45° between the two headings (bearings from atan2, the smaller angle).
fn turn_oracle(
    map: &LayeredMap,
    s: usize,
    g: usize,
    opts: &PlanOptions,
    turn: &dyn Fn(usize) -> f64,
) -> Option<f64> {
    let cols = map.grid.cols as i32;
    let moves: Vec<(i32, i32)> = MOVES16[..opts.neighbours].to_vec();
    let bearing = |(dc, dr): (i32, i32)| (dc as f64).atan2(-(dr as f64)).to_degrees();
    // State: (cell, heading index or usize::MAX at the start).
    let succ = |&(a, ha): &(usize, usize)| -> Vec<((usize, usize), u64)> {
        let (ac, ar) = (a as i32 % cols, a as i32 / cols);
        moves
            .iter()
            .enumerate()
            .filter_map(|(k, &(dc, dr))| {
                let c = step_cost(map, a, dc, dr, opts)?;
                let b = ((ar + dr) * cols + ac + dc) as usize;
                let t = if ha == usize::MAX {
                    0.0
                } else {
                    let d = (bearing((dc, dr)) - bearing(moves[ha])).rem_euclid(360.0);
                    turn(a) * d.min(360.0 - d) / 45.0
                };
                Some(((b, k), ((c + t) * 1e9).round() as u64))
            })
            .collect()
    };
    pathfinding::prelude::dijkstra(&(s, usize::MAX), succ, |&(c, _)| c == g)
        .map(|(_, c)| c as f64 / 1e9)
}

#[test]
fn turn_costs_plan_the_optimum_of_the_state_graph() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(29);
    let (mut solved, mut turned) = (0, 0);
    for case in 0..200 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3]);
        let n = map.grid.cols * map.grid.rows;
        let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            ..Default::default()
        };
        // Uniform turn costs, or one per cell (as a map's turn_cost band gives them).
        let per_cell: Vec<f32> = (0..n).map(|_| rng.gen_range(0.0..4.0)).collect();
        let (turn, costs): (Box<dyn Fn(usize) -> f64>, _) = match case % 4 {
            3 => {
                let v = per_cell.clone();
                (
                    Box::new(move |i| v[i] as f64),
                    turns::TurnCosts::PerCell(per_cell),
                )
            }
            k => {
                let t = [0.0, 0.5, 3.0][k];
                (Box::new(move |_| t), turns::TurnCosts::Uniform(t))
            }
        };
        let got = turns::astar_turns(&map, s, g, &opts, &costs);
        match (turn_oracle(&map, s, g, &opts, &turn), got) {
            (None, None) => {}
            (Some(w), Some(r)) => {
                assert!(
                    (r.route.cost - w).abs() <= 1e-5 * w.max(1.0),
                    "case {case}: {} vs oracle {w}",
                    r.route.cost
                );
                let (steps, _) = cells_cost(&map, &r.route.cells, &opts).unwrap();
                assert!((steps + r.turn_penalty - r.route.cost).abs() < 1e-9);
                if costs == turns::TurnCosts::Uniform(0.0) {
                    let plain = astar(&map, s, g, &opts).unwrap();
                    assert!((plain.cost - r.route.cost).abs() <= 1e-5 * w.max(1.0));
                }
                turned += (r.turn_units > 0.0) as usize;
                solved += 1;
            }
            (w, r) => panic!("case {case}: oracle {w:?} vs {:?}", r.map(|r| r.route.cost)),
        }
    }
    assert!(
        solved > 60 && turned > 20,
        "{solved} solved, {turned} with turns"
    );
}

#[test]
fn a_turn_cost_straightens_a_detour() {
    // Row 5 costs 0.5; row 6 is a cheap lane (0.1) from column 2 to 27. Without turn costs the
    // route drops into the lane and climbs back (4 turns of 45°); with a dear turn it stays on
    // row 5: 29 steps of 2 m at 0.5.
    let (cols, rows) = (30, 12);
    let costs: Vec<f32> = (0..cols * rows)
        .map(|i| {
            let (c, r) = (i % cols, i / cols);
            if r == 6 && (2..=27).contains(&c) {
                0.1
            } else {
                0.5
            }
        })
        .collect();
    let map = LayeredMap::from_layers(grid(cols, rows), vec![costs]);
    let opts = PlanOptions::default();
    let (s, g) = (cols * 5, cols * 5 + 29);
    let free = turns::astar_turns(&map, s, g, &opts, &turns::TurnCosts::Uniform(0.0)).unwrap();
    let dear = turns::astar_turns(&map, s, g, &opts, &turns::TurnCosts::Uniform(100.0)).unwrap();
    assert_eq!(free.turn_units, 4.0, "{:?}", free.route.cells);
    assert!(free.route.cost < 29.0 * 2.0 * 0.5);
    assert_eq!(dear.turn_units, 0.0, "a straight row costs no turning");
    assert!((dear.route.cost - 29.0 * 2.0 * 0.5).abs() < 1e-9);
}
