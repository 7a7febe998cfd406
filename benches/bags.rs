//! Throughput of reading IMU messages from ROS 2 bags: one MCAP of 500 000 `sensor_msgs/Imu`
//! messages (≈ 83 min at 100 Hz) and 10 000 fixes, uncompressed and with zstd chunks (rosbag2's
//! default), through `recording::bag::read` end to end (map, decompress, decode, check), and the
//! CDR decoder alone. Run: cargo bench --bench bags. Figures go into docs/performance.md.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use locomap::recording::bag::{Bag, BagTopics, messages, read};
use std::collections::BTreeMap;
use std::hint::black_box;

const IMU_MESSAGES: usize = 500_000;
const FIXES: usize = 10_000;

/// A CDR little-endian message: header (stamp, frame id) then `f64`s aligned to 8.
fn cdr(sec: i32, nsec: u32, frame: &str, head: &[u8], values: &[f64]) -> Vec<u8> {
    let mut b = vec![0u8, 1, 0, 0];
    b.extend(sec.to_le_bytes());
    b.extend(nsec.to_le_bytes());
    b.extend((frame.len() as u32 + 1).to_le_bytes());
    b.extend(frame.as_bytes());
    b.push(0);
    b.extend(head);
    while (b.len() - 4) % 8 != 0 {
        b.push(0);
    }
    for v in values {
        b.extend(v.to_le_bytes());
    }
    b
}

fn write_bag(path: &std::path::Path, compression: Option<mcap::Compression>) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .profile("ros2")
        .create(file)
        .unwrap();
    let none = BTreeMap::new();
    let imu_schema = w.add_schema("sensor_msgs/msg/Imu", "ros2msg", b"").unwrap();
    let fix_schema = w
        .add_schema("sensor_msgs/msg/NavSatFix", "ros2msg", b"")
        .unwrap();
    let imu = w
        .add_channel(imu_schema, "/imu/data", "cdr", &none)
        .unwrap();
    let fix = w.add_channel(fix_schema, "/fix", "cdr", &none).unwrap();
    let per_fix = IMU_MESSAGES / FIXES;
    for k in 0..IMU_MESSAGES {
        let ns = k as u64 * 10_000_000;
        let (sec, nsec) = (
            (1_690_000_000 + ns / 1_000_000_000) as i32,
            (ns % 1_000_000_000) as u32,
        );
        let s = (k as f64 * 0.37).sin();
        let mut values = vec![0.0, 0.0, 0.0, 1.0, 0.01];
        values.extend([0.0; 8]);
        values.extend([0.05 * s, 0.04 * s, 0.03 * s]);
        values.extend([0.0; 9]);
        values.extend([0.1 * s, 0.2, 9.81]);
        values.extend([0.0; 9]);
        let header = mcap::records::MessageHeader {
            channel_id: imu,
            sequence: k as u32,
            log_time: 1_690_000_000_000_000_000 + ns,
            publish_time: 1_690_000_000_000_000_000 + ns,
        };
        w.write_to_known_channel(&header, &cdr(sec, nsec, "imu_link", &[], &values))
            .unwrap();
        if k % per_fix == 0 {
            let mut values = vec![47.1 + k as f64 * 1e-9, 14.6, 1100.0];
            values.extend([0.0; 9]);
            let mut m = cdr(sec, nsec, "gps", &[0, 0, 1, 0], &values);
            m.push(2);
            let header = mcap::records::MessageHeader {
                channel_id: fix,
                ..header
            };
            w.write_to_known_channel(&header, &m).unwrap();
        }
    }
    w.finish().unwrap();
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("bags");
    g.sample_size(10);
    g.throughput(Throughput::Elements(IMU_MESSAGES as u64));
    for (name, compression) in [
        ("mcap_none", None),
        ("mcap_zstd", Some(mcap::Compression::Zstd)),
    ] {
        let path = dir.path().join(format!("{name}.mcap"));
        write_bag(&path, compression);
        eprintln!(
            "{name}: {} MB",
            std::fs::metadata(&path).unwrap().len() / 1_000_000
        );
        let bag = Bag::open(&path).unwrap();
        g.bench_function(format!("read {name} (500 000 IMU messages)"), |b| {
            b.iter(|| black_box(read(&bag, &BagTopics::default(), 5.0).unwrap()))
        });
    }
    let one = {
        let mut values = vec![0.0, 0.0, 0.0, 1.0, 0.01];
        values.extend([0.0; 35]);
        cdr(1_690_000_000, 0, "imu_link", &[], &values[..37])
    };
    g.throughput(Throughput::Elements(1));
    g.bench_function("decode one CDR Imu", |b| {
        b.iter(|| black_box(messages::imu(black_box(&one), messages::Encoding::Cdr).unwrap()))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need system fonts this tool does not assume.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
