use super::*;
use crate::grid::GridSpec;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn grid(cols: usize, rows: usize, cell_m: f64) -> GridSpec {
    GridSpec {
        min_x: 0.0,
        max_y: rows as f64 * cell_m,
        cell_m,
        cols,
        rows,
        epsg: 32633,
    }
}

#[test]
fn surfaces_equal_scikit_image_mcp_geometric_on_isotropic_maps() {
    // Fixtures written by scripts/costdist_fixtures.py (skimage.graph.MCP_Geometric).
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/costdist/mcp.json"
    ))
    .unwrap();
    let fixtures: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = fixtures["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for (k, case) in cases.iter().enumerate() {
        let cols = case["cols"].as_u64().unwrap() as usize;
        let rows = case["rows"].as_u64().unwrap() as usize;
        let cell_m = case["cell_m"].as_f64().unwrap();
        let costs: Vec<f32> = case["costs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().map_or(f32::INFINITY, |c| c as f32))
            .collect();
        let map = LayeredMap::from_layers(grid(cols, rows, cell_m), vec![costs]);
        let sources: Vec<usize> = case["sources"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| (s[1].as_u64().unwrap() as usize) * cols + s[0].as_u64().unwrap() as usize)
            .collect();
        let s = surface(
            &map,
            &sources,
            &PlanOptions::default(),
            f64::INFINITY,
            Towards::FromSources,
        )
        .unwrap();
        let mut reached = 0;
        for (i, expected) in case["cost_distance"].as_array().unwrap().iter().enumerate() {
            match expected.as_f64() {
                None => assert!(s.cost[i].is_nan(), "case {k} cell {i}: reached"),
                Some(e) => {
                    let got = s.cost[i] as f64;
                    assert!(
                        (got - e).abs() <= 1e-5 * e.max(1.0),
                        "case {k} cell {i}: {got} vs MCP {e}"
                    );
                    reached += 1;
                }
            }
        }
        assert!(
            reached > cols * rows / 2,
            "case {k}: {reached} cells reached"
        );
        for &src in &sources {
            assert_eq!((s.cost[src], s.backlink[src]), (0.0, SOURCE));
        }
    }
}

/// A strip where going east costs 0.2 per metre and west 0.6 (8 heading layers).
fn east_west_strip(cols: usize) -> LayeredMap {
    let layers = (0..8)
        .map(|k| {
            let c = match k {
                2 => 0.2, // E
                6 => 0.6, // W
                _ => 0.9,
            };
            vec![c; cols]
        })
        .collect();
    LayeredMap::from_layers(grid(cols, 1, 2.0), layers)
}

#[test]
fn from_and_to_surfaces_differ_as_the_layers_say() {
    let map = east_west_strip(11);
    let opts = PlanOptions::default();
    // From cell 0: every cell east of it costs 2 m × 0.2 per cell; to cell 0: 2 m × 0.6 per cell.
    let from = surface(&map, &[0], &opts, f64::INFINITY, Towards::FromSources).unwrap();
    let to = surface(&map, &[0], &opts, f64::INFINITY, Towards::ToSources).unwrap();
    for c in 0..11 {
        assert!((from.cost[c] as f64 - 0.4 * c as f64).abs() < 1e-5, "{c}");
        assert!((to.cost[c] as f64 - 1.2 * c as f64).abs() < 1e-5, "{c}");
        if c > 0 {
            // Both point west, towards the source.
            assert_eq!(from.backlink[c], code_of(-1, 0).unwrap());
            assert_eq!(to.backlink[c], code_of(-1, 0).unwrap());
        }
    }
    // Drained from cell 10: the forward path runs 10 → 0 (reverse it to travel), the backward
    // one is the travel itself, and both cost what the surface says.
    for s in [&from, &to] {
        let cells = drain(&s.backlink, 11, 1, 10).unwrap();
        assert_eq!(cells, (0..=10).rev().collect::<Vec<_>>());
    }
    // --max-cost stops the surface.
    let short = surface(&map, &[0], &opts, 1.0, Towards::FromSources).unwrap();
    assert_eq!(short.cost.iter().filter(|v| !v.is_nan()).count(), 3);
    assert_eq!(
        drain(&short.backlink, 11, 1, 5),
        Err(DrainError::NotReached)
    );
}

fn random_map(rng: &mut Xoshiro256PlusPlus, layers: usize) -> LayeredMap {
    let (cols, rows) = (rng.gen_range(3..12), rng.gen_range(3..10));
    let layers = (0..layers)
        .map(|_| {
            (0..cols * rows)
                .map(|_| {
                    let u: f64 = rng.gen_range(0.0..1.0);
                    if u < 0.06 {
                        f32::NAN
                    } else if u < 0.15 {
                        f32::INFINITY
                    } else {
                        rng.gen_range(0.0..1.0) as f32
                    }
                })
                .collect()
        })
        .collect();
    LayeredMap::from_layers(grid(cols, rows, 2.0), layers)
}

/// Every cell's best cost from `s` by Dijkstra (the `pathfinding` crate) over the step costs of
/// the reference `step_cost`; `rev` walks the moves backwards (cost of the best path to `s`).
fn oracle(map: &LayeredMap, s: usize, opts: &PlanOptions, rev: bool) -> Vec<Option<f64>> {
    let cols = map.grid.cols as i32;
    let n = map.grid.cols * map.grid.rows;
    let moves = &crate::plan::MOVES16[..opts.neighbours];
    let succ = |&a: &usize| -> Vec<(usize, u64)> {
        let (ac, ar) = (a as i32 % cols, a as i32 / cols);
        moves
            .iter()
            .filter_map(|&(dc, dr)| {
                let (bc, br) = if rev {
                    (ac - dc, ar - dr)
                } else {
                    (ac + dc, ar + dr)
                };
                if bc < 0 || br < 0 || bc >= cols || br >= map.grid.rows as i32 {
                    return None;
                }
                let b = (br * cols + bc) as usize;
                let c = if rev {
                    crate::plan::step_cost(map, b, dc, dr, opts)?
                } else {
                    crate::plan::step_cost(map, a, dc, dr, opts)?
                };
                Some((b, (c * 1e9).round() as u64))
            })
            .collect()
    };
    let all = pathfinding::prelude::dijkstra_all(&s, succ);
    (0..n)
        .map(|i| {
            if i == s {
                Some(0.0)
            } else {
                all.get(&i).map(|(_, c)| *c as f64 / 1e9)
            }
        })
        .collect()
}

#[test]
fn surfaces_both_ways_equal_a_dijkstra_oracle_and_drain_to_optimal_paths() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for case in 0..150 {
        let map = random_map(&mut rng, [1, 8, 16][case % 3]);
        let n = map.grid.cols * map.grid.rows;
        let s = rng.gen_range(0..n);
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            distance_weight: [0.0, 0.25][case % 2],
            ..Default::default()
        };
        for towards in [Towards::FromSources, Towards::ToSources] {
            let got = surface(&map, &[s], &opts, f64::INFINITY, towards).unwrap();
            let want = oracle(&map, s, &opts, towards == Towards::ToSources);
            for (i, want_i) in want.iter().enumerate() {
                match *want_i {
                    None => assert!(got.cost[i].is_nan(), "case {case} {towards:?} cell {i}"),
                    Some(w) => {
                        let g = got.cost[i] as f64;
                        assert!(
                            (g - w).abs() <= 1e-5 * w.max(1.0),
                            "case {case} {towards:?} cell {i}: {g} vs oracle {w}"
                        );
                        // The drained path is made of allowed moves and costs the surface's value.
                        let mut cells = drain(&got.backlink, map.grid.cols, map.grid.rows, i)
                            .unwrap_or_else(|e| panic!("case {case} cell {i}: {e:?}"));
                        assert_eq!(*cells.last().unwrap(), s);
                        if towards == Towards::FromSources {
                            cells.reverse();
                        }
                        let (c, _) = crate::plan::cells_cost(&map, &cells, &opts).unwrap();
                        assert!(
                            (c - w).abs() <= 1e-5 * w.max(1.0),
                            "case {case}: {c} vs {w}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn corridor_equals_brute_force_through_costs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut tested = 0;
    for case in 0..120 {
        let map = random_map(&mut rng, [1, 8][case % 2]);
        let n = map.grid.cols * map.grid.rows;
        let (a, b) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions::default();
        let slack = [0.0, 0.05, 0.3][case % 3];
        let from_a = oracle(&map, a, &opts, false);
        let to_b = oracle(&map, b, &opts, true);
        let got = corridor(&map, a, b, slack, &opts);
        let Some(opt) = from_a[b] else {
            assert!(got.is_none(), "case {case}: corridor without a route");
            continue;
        };
        let got = got.unwrap();
        assert!((got.optimum - opt).abs() <= 1e-6 * opt.max(1.0));
        for v in 0..n {
            let through = from_a[v].zip(to_b[v]).map(|(f, t)| f + t);
            let inside = through.is_some_and(|t| t <= (1.0 + slack) * opt + 1e-9);
            // Cells within f32 rounding of the bound may go either way.
            let borderline = through.is_some_and(|t| (t - (1.0 + slack) * opt).abs() < 1e-4);
            if !borderline {
                assert_eq!(!got.excess[v].is_nan(), inside, "case {case} cell {v}");
            }
        }
        tested += 1;
    }
    assert!(tested > 50, "{tested} cases with a route");
}
