//! The two-way search against an independent Dijkstra (`pathfinding`) over the reference step
//! cost ([`step_cost`]), on maps large enough for many rounds and with rounds of a few
//! expansions, so the exchange and the stop rule run hundreds of times per query.

use super::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A `cols` × `rows` map of `layers` heading layers: costs 0–0.99 with blocks of impassable
/// and nodata cells, so routes bend.
pub(super) fn bumpy_map(
    rng: &mut Xoshiro256PlusPlus,
    cols: usize,
    rows: usize,
    layers: usize,
) -> LayeredMap {
    let walls: Vec<(usize, usize)> = (0..cols * rows / 40)
        .map(|_| (rng.gen_range(0..cols), rng.gen_range(0..rows)))
        .collect();
    let layers = (0..layers)
        .map(|_| {
            (0..cols * rows)
                .map(|i| {
                    let (c, r) = (i % cols, i / cols);
                    let u: f64 = rng.gen_range(0.0..1.0);
                    if walls
                        .iter()
                        .any(|&(wc, wr)| c.abs_diff(wc) + r.abs_diff(wr) < 2)
                    {
                        if u < 0.5 { f32::INFINITY } else { f32::NAN }
                    } else {
                        rng.gen_range(0.05..0.99) as f32
                    }
                })
                .collect()
        })
        .collect();
    LayeredMap::from_layers(super::tests::grid(cols, rows), layers)
}

/// Dijkstra over the reference step costs, in nano-units.
pub(super) fn dijkstra(map: &LayeredMap, s: usize, g: usize, opts: &PlanOptions) -> Option<f64> {
    let cols = map.grid.cols;
    let moves = MOVES16[..opts.neighbours].to_vec();
    let (_, c) = pathfinding::prelude::dijkstra(
        &s,
        |&a| {
            moves
                .iter()
                .filter_map(|&(dc, dr)| {
                    let c = step_cost(map, a, dc, dr, opts)?;
                    let b = ((a / cols) as i32 + dr) as usize * cols
                        + ((a % cols) as i32 + dc) as usize;
                    Some((b, (c * 1e9).round() as u64))
                })
                .collect::<Vec<_>>()
        },
        |&a| a == g,
    )?;
    Some(c as f64 / 1e9)
}

#[test]
fn two_way_routes_are_optimal_over_many_rounds() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(34);
    let mut solved = 0;
    for case in 0..40 {
        let layers = [1, 8, 16][case % 3];
        let (cols, rows) = (rng.gen_range(30..70), rng.gen_range(20..50));
        let map = bumpy_map(&mut rng, cols, rows, layers);
        let map = if case % 4 == 3 { map.quantised() } else { map };
        let n = map.grid.cols * map.grid.rows;
        let (s, g) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let opts = PlanOptions {
            neighbours: if case % 2 == 0 { 8 } else { 16 },
            distance_weight: [0.0, 0.0, 0.3][case % 3],
            ..Default::default()
        };
        let round = [1, 3, 17, 4096][case % 4];
        let oracle = dijkstra(&map, s, g, &opts);
        let two = astar_two_way(&map, (s, g), &opts, round);
        match (oracle, &two) {
            (None, None) => {}
            (Some(c), Some(r)) => {
                assert!(
                    (r.cost - c).abs() <= 1e-6 * c.max(1.0),
                    "case {case}: two-way {} vs Dijkstra {c}",
                    r.cost
                );
                assert_eq!(
                    (r.cells[0], *r.cells.last().unwrap()),
                    (s, g),
                    "case {case}"
                );
                // Every step is a move the map allows, and the route's cost is its steps'.
                let (cost, _) = cells_cost(&map, &r.cells, &opts).expect("a route of moves");
                assert_eq!(cost, r.cost);
                solved += 1;
            }
            (o, r) => panic!(
                "case {case}: Dijkstra {o:?} vs two-way {:?}",
                r.as_ref().map(|r| r.cost)
            ),
        }
        // The same route, the same effort, whatever the threads' timing.
        for _ in 0..3 {
            assert_eq!(
                astar_two_way(&map, (s, g), &opts, round),
                two,
                "case {case}"
            );
        }
    }
    assert!(solved > 20, "{solved} solvable cases");
}

/// Start and goal the same cell, next to each other, or walled apart.
#[test]
fn two_way_edge_cases() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let map = bumpy_map(&mut rng, 20, 10, 8);
    let opts = PlanOptions::default();
    let open = (0..200)
        .find(|&i| passable(&map, i, f64::INFINITY))
        .unwrap();
    let same = astar(&map, open, open, &opts).unwrap();
    assert_eq!((same.cells, same.cost), (vec![open], 0.0));
    // A wall across the whole map: no route, both ways agree.
    let mut layers = vec![vec![0.5f32; 200]; 8];
    for l in &mut layers {
        for r in 0..10 {
            l[r * 20 + 10] = f32::INFINITY;
        }
    }
    let walled = LayeredMap::from_layers(map.grid, layers);
    let one_way = PlanOptions {
        two_way: false,
        ..opts
    };
    for round in [1, 5, 4096] {
        assert!(astar_two_way(&walled, (21, 38), &opts, round).is_none());
    }
    assert!(astar(&walled, 21, 38, &one_way).is_none());
    // Neighbours: one step.
    let near = astar_two_way(&walled, (21, 22), &opts, 1).unwrap();
    assert_eq!(near.cells, [21, 22]);
}

/// Times one-way and two-way on a map named by `LOCOMAP_TWO_WAY_MAP` (not a check: run with
/// `--ignored --nocapture` to measure; docs/performance.md).
#[test]
#[ignore]
fn time_two_way_on_a_map() {
    let Ok(path) = std::env::var("LOCOMAP_TWO_WAY_MAP") else {
        return;
    };
    let raster = crate::io::geotiff::Raster::open(std::path::Path::new(&path)).unwrap();
    let map = LayeredMap::read_raster(
        &raster,
        crate::config::UnknownCost::Impassable,
        Precision::Float32,
    )
    .unwrap();
    let (cols, rows) = (map.grid.cols, map.grid.rows);
    let near =
        |c: usize, r: usize| nearest_passable(&map, r * cols + c, f64::INFINITY, 50).unwrap();
    let (s, g) = (
        near(cols / 10, rows / 10),
        near(cols - cols / 10, rows - rows / 10),
    );
    // How the machine scales: two one-way searches at once on two threads.
    let one_way = PlanOptions {
        two_way: false,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    std::thread::scope(|sc| {
        let other = sc.spawn(|| astar(&map, g, s, &one_way).unwrap().expanded);
        let mine = astar(&map, s, g, &one_way).unwrap().expanded;
        let t = t.elapsed().as_secs_f64();
        println!(
            "two one-way at once: {t:.3} s, {mine} + {}",
            other.join().unwrap()
        );
    });
    for two_way in [false, true, false, true] {
        let opts = PlanOptions {
            two_way,
            ..Default::default()
        };
        let t = std::time::Instant::now();
        let r = astar(&map, s, g, &opts).unwrap();
        println!(
            "two_way {two_way}: {:.3} s, {} expanded, cost {:.3}",
            t.elapsed().as_secs_f64(),
            r.expanded,
            r.cost
        );
    }
}
