//! The learned cost models (issue 19 §3) on synthetic demo-sized data: 17 land covers, slopes in
//! [−40°, 40°], a smooth cost per land cover plus noise. Fit of the exact GP on 2 000 samples,
//! of every model on 6 000 (the size of a demo platform's training set), an update with one
//! more drive (600 samples, ten minutes), and the prediction of every class of a table (17 land
//! covers × 7 slope classes: what a map needs, as it looks the classes up per cell).
//! Run: cargo bench --bench models.

use criterion::{Criterion, criterion_group, criterion_main};
use locomap::models::{Descriptor, ModelKind, Observation};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const LAND_COVERS: usize = 17;

fn samples(n: usize, seed: u64) -> Vec<Observation> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let lc = rng.gen_range(0..LAND_COVERS);
            let s: f64 = rng.gen_range(-40.0..40.0);
            let cost =
                (0.2 + 0.03 * lc as f64 + 0.004 * s + 0.0002 * s * s + rng.gen_range(-0.05..0.05))
                    .clamp(0.0, 1.0);
            Observation {
                x: Descriptor {
                    land_cover: lc,
                    slope_deg: s,
                },
                cost,
                elapsed_s: i as f64,
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let edges = locomap::config::paper::slope_edges_deg();
    let classes = locomap::terrain::slope_classes(&edges);
    let two = samples(2000, 1);
    let six = samples(6000, 2);
    let drive = samples(600, 3);
    let mut g = c.benchmark_group("models");
    g.sample_size(10);
    g.bench_function("gp: exact fit on 2000 samples", |b| {
        b.iter(|| {
            let mut m = ModelKind::Gp.build(LAND_COVERS, &edges, 6);
            m.fit(&two).unwrap();
            m
        })
    });
    for kind in ModelKind::ALL {
        g.bench_function(format!("{kind}: fit on 6000 samples"), |b| {
            b.iter(|| {
                let mut m = kind.build(LAND_COVERS, &edges, 6);
                m.fit(&six).unwrap();
                m
            })
        });
        let mut fitted = kind.build(LAND_COVERS, &edges, 6);
        fitted.fit(&six).unwrap();
        g.bench_function(format!("{kind}: predict every class of a table"), |b| {
            b.iter(|| {
                let mut s = 0.0;
                for lc in 0..LAND_COVERS {
                    for &sc in &classes {
                        let x = Descriptor {
                            land_cover: lc,
                            slope_deg: locomap::models::class_slope_deg(&edges, sc),
                        };
                        s += fitted.predict(&x).mean;
                    }
                }
                s
            })
        });
        // The update changes the model, so each iteration updates a fresh copy of the fit.
        g.bench_function(
            format!("{kind}: update with one drive (600 samples)"),
            |b| {
                b.iter_batched(
                    || {
                        let mut m = kind.build(LAND_COVERS, &edges, 6);
                        m.fit(&six).unwrap();
                        m
                    },
                    |mut m| {
                        m.update(&drive).unwrap();
                        m
                    },
                    criterion::BatchSize::LargeInput,
                )
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
