//! Layered cost map: the per-cell-heading computation (tangent → class → cost) and the whole
//! `write_layers` on the demo site (read, Horn, 8 layers + display band, DEFLATE GeoTIFF).
//! Run: cargo bench --bench costmap. Figures go into docs/performance.md.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use locomap::costmap::{CostLookup, MapOptions, write_layers};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let table =
        locomap::table::io::read_cost_table_json(&root.join("cost_tables/tracked/cost_table.json"))
            .unwrap();
    let lookup = CostLookup::new(&table, locomap::config::UnknownCost::Impassable);
    let n = 1_000_000usize;
    let gx: Vec<f64> = (0..n)
        .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    let gy: Vec<f64> = (0..n)
        .map(|i| ((i * 104729) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    let codes: Vec<u8> = (0..n).map(|i| (i % 10) as u8 + 1).collect();
    let dirs: Vec<(f64, f64)> = (0..8)
        .map(|k| {
            let h = (45.0 * k as f64).to_radians();
            (h.sin(), h.cos())
        })
        .collect();
    let mut out = vec![0.0f32; n];
    let mut g = c.benchmark_group("costmap");
    g.sample_size(10);
    g.throughput(Throughput::Elements((n * 8) as u64));
    g.bench_function("cell-headings (1 M cells × 8 headings, 1 thread)", |b| {
        b.iter(|| {
            for (k, &(s, co)) in dirs.iter().enumerate() {
                for i in 0..n {
                    out[i] = lookup.cost(codes[i], gx[i] * s + gy[i] * co) + k as f32 * 0.0;
                }
            }
            black_box(&out);
        })
    });
    let site = locomap::config::SiteConfig::load(&root.join("rasters/seetal/site.toml")).unwrap();
    let blocked = site.blocked_codes();
    let dir = tempfile::tempdir().unwrap();
    g.throughput(Throughput::Elements(1_000_000));
    g.bench_function("write_layers, demo site (1000 × 1000, 8 headings)", |b| {
        b.iter(|| {
            write_layers(
                &site.dem_path(),
                &site.land_cover_path(),
                &blocked,
                &table,
                &dir.path().join("m.tif"),
                &MapOptions {
                    headings: 8,
                    uint8: None,
                    unknown: locomap::config::UnknownCost::Impassable,
                    preview: false,
                    progress: None,
                    compress: Default::default(),
                    threads: None,
                    tile: None,
                },
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
