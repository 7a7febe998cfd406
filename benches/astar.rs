//! A* corner to corner on a 4 000 × 4 000 map with 8 heading layers (random costs in [0, 0.9),
//! a few impassable cells). Reports expanded nodes per second. Run: cargo bench --bench astar.

use criterion::{Criterion, criterion_group, criterion_main};
use locomap::io::geotiff::GridSpec;
use locomap::plan::{LayeredMap, PlanOptions, astar};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn bench(c: &mut Criterion) {
    let (cols, rows) = (4000usize, 4000usize);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    // Smooth-ish costs: a base per 16 × 16 block plus noise, 2 % impassable.
    let base: Vec<f32> = (0..(cols / 16) * (rows / 16))
        .map(|_| rng.gen_range(0.1..0.8))
        .collect();
    let layers: Vec<Vec<f32>> = (0..8)
        .map(|k| {
            (0..cols * rows)
                .map(|i| {
                    let b = base[(i / cols / 16) * (cols / 16) + (i % cols) / 16];
                    if (i * 2654435761usize + k).is_multiple_of(50) {
                        1.0
                    } else {
                        (b + 0.05 * k as f32).min(0.95)
                    }
                })
                .collect()
        })
        .collect();
    let map = LayeredMap::from_layers(
        GridSpec {
            min_x: 0.0,
            max_y: 8000.0,
            cell_m: 2.0,
            cols,
            rows,
            epsg: 32633,
        },
        layers,
    );
    let (start, goal) = (cols + 1, (rows - 2) * cols + cols - 2);
    let opts = PlanOptions::default();
    let r = astar(&map, start, goal, &opts).unwrap();
    println!(
        "corner to corner: {:.0} m, cost {:.1}, {} nodes expanded",
        r.length_m, r.cost, r.expanded
    );
    let mut g = c.benchmark_group("astar");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(r.expanded as u64));
    g.bench_function("corner to corner, 4000 x 4000, 8 layers", |b| {
        b.iter(|| astar(&map, start, goal, &opts).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
