//! Throughput of ingest and feature extraction for one hour of recording (100 Hz IMU, 20 Hz
//! GNSS). Run: cargo bench --bench features. Figures go into docs/performance.md.

use criterion::{Criterion, criterion_group, criterion_main};
use locomap::config::{FeatureConfig, WindowConfig};
use locomap::features::{Track, extract};
use locomap::io::table::{TableColumn, write_table};
use locomap::recording::{ReadOptions, read_gnss, read_imu, stream_stats};
use std::hint::black_box;

const SECONDS: usize = 3600;

fn synthetic(dir: &std::path::Path) {
    let n_imu = SECONDS * 100;
    let t: Vec<f64> = (0..n_imu).map(|k| 1.69e9 + k as f64 * 0.01).collect();
    let wave = |f: f64, k: usize| (f * k as f64 * 0.01 * std::f64::consts::TAU).sin();
    let imu = [
        TableColumn::f64("t", t.clone(), 3),
        TableColumn::f64(
            "gx",
            (0..n_imu)
                .map(|k| 0.05 * wave(27.0, k) + 0.01 * wave(1.3, k))
                .collect(),
            6,
        ),
        TableColumn::f64(
            "gy",
            (0..n_imu)
                .map(|k| 0.04 * wave(26.0, k) + 0.02 * wave(1.7, k))
                .collect(),
            6,
        ),
        TableColumn::f64(
            "gz",
            (0..n_imu)
                .map(|k| 0.03 * wave(28.0, k) + 0.02 * wave(0.9, k))
                .collect(),
            6,
        ),
        TableColumn::f64("ax", vec![0.1; n_imu], 5),
        TableColumn::f64("ay", vec![0.0; n_imu], 5),
        TableColumn::f64("az", vec![9.81; n_imu], 5),
    ];
    let n_gnss = SECONDS * 20;
    let g = [
        TableColumn::f64(
            "t",
            (0..n_gnss).map(|k| 1.69e9 + k as f64 * 0.05).collect(),
            3,
        ),
        TableColumn::f64(
            "lat",
            (0..n_gnss).map(|k| 47.1 + k as f64 * 4e-7).collect(),
            9,
        ),
        TableColumn::f64(
            "lon",
            (0..n_gnss).map(|k| 14.6 + k as f64 * 2e-7).collect(),
            9,
        ),
        TableColumn::f64("alt", vec![1200.0; n_gnss], 3),
    ];
    for ext in ["csv", "parquet"] {
        write_table(&dir.join(format!("imu.{ext}")), &imu).unwrap();
        write_table(&dir.join(format!("gnss.{ext}")), &g).unwrap();
    }
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    synthetic(dir.path());
    let o = ReadOptions::default();
    let mut group = c.benchmark_group("one hour");
    group.sample_size(10);
    for ext in ["csv", "parquet"] {
        let imu_path = dir.path().join(format!("imu.{ext}"));
        group.bench_function(format!("parse IMU {ext} (360 000 rows)"), |b| {
            b.iter(|| black_box(read_imu(&imu_path, &o, 3.0).unwrap()))
        });
        let gnss_path = dir.path().join(format!("gnss.{ext}"));
        group.bench_function(format!("parse GNSS {ext} (72 000 rows)"), |b| {
            b.iter(|| black_box(read_gnss(&gnss_path, &o, 3.0).unwrap()))
        });
    }
    let imu = read_imu(&dir.path().join("imu.parquet"), &o, 3.0).unwrap();
    let gnss = read_gnss(&dir.path().join("gnss.parquet"), &o, 3.0).unwrap();
    let track = Track::from_gnss(&gnss, 32633).unwrap();
    let t = track.t.clone();
    let track = Track {
        stats: stream_stats(&t, t.len(), 0, 3.0),
        ..track
    };
    let (w, f) = (WindowConfig::default(), FeatureConfig::default());
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    group.bench_function("features, 1 thread (3 600 windows)", |b| {
        b.iter(|| one.install(|| black_box(extract(&track, &imu, &w, &f, 0))))
    });
    group.bench_function("features, all threads (3 600 windows)", |b| {
        b.iter(|| black_box(extract(&track, &imu, &w, &f, 0)))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need system fonts this tool does not assume.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
