//! The bag readers against fixtures written by `scripts/ros_bags.py` with Python's `rosbags`
//! and `mcap` packages: every storage kind and compression reads back, bit for bit, the CSV pair
//! the script wrote beside it (the first 0.5 s of the drive in every container but one, the
//! whole 15 s in `drive_mcap_zstd`).

use super::*;
use crate::recording::{ReadOptions, read_gnss, read_imu};

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/bags");

fn fixture(name: &str) -> PathBuf {
    Path::new(FIXTURES).join(name)
}

/// Every bag of the drive, with its storage kind, and the stem of its CSV pair and its count of
/// fixes and IMU messages.
const DRIVE_BAGS: [(&str, Storage, &str, usize, usize); 9] = [
    ("drive.bag", Storage::Ros1, "drive_short", 10, 50),
    ("drive_bz2.bag", Storage::Ros1, "drive_short", 10, 50),
    ("drive_lz4.bag", Storage::Ros1, "drive_short", 10, 50),
    ("drive_db3", Storage::Sqlite, "drive_short", 10, 50),
    ("drive_mcap", Storage::Mcap, "drive_short", 10, 50),
    (
        "drive_mcap_zstd/drive_mcap_zstd.mcap",
        Storage::Mcap,
        "drive",
        300,
        1500,
    ),
    ("drive_lz4.mcap", Storage::Mcap, "drive_short", 10, 50),
    (
        "drive_db3_message_zstd",
        Storage::Sqlite,
        "drive_short",
        10,
        50,
    ),
    ("drive_mcap_file_zstd", Storage::Mcap, "drive_short", 10, 50),
];

/// Panics at the first value whose bits differ.
fn same_bits(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    if let Some(i) = (0..a.len()).find(|&i| a[i].to_bits() != b[i].to_bits()) {
        panic!("{what}: row {i}: {:?} (bag) vs {:?} (CSV)", a[i], b[i]);
    }
}

#[test]
fn every_storage_and_compression_reads_the_csv_pair_bit_for_bit() {
    let opts = ReadOptions::default();
    for (name, storage, stem, fixes, imus) in DRIVE_BAGS {
        let gnss = read_gnss(&fixture(&format!("{stem}_gnss.csv")), &opts, 5.0).unwrap();
        let imu = read_imu(&fixture(&format!("{stem}_imu.csv")), &opts, 5.0).unwrap();
        assert_eq!((gnss.t.len(), imu.t.len()), (fixes, imus), "{stem}");
        let bag = Bag::open(&fixture(name)).unwrap();
        assert_eq!(bag.storage, storage, "{name}");
        let s = read(&bag, &BagTopics::default(), 5.0).unwrap();
        same_bits(&s.gnss.t, &gnss.t, &format!("{name}: gnss t"));
        same_bits(&s.gnss.lat, &gnss.lat, &format!("{name}: lat"));
        same_bits(&s.gnss.lon, &gnss.lon, &format!("{name}: lon"));
        same_bits(&s.gnss.alt, &gnss.alt, &format!("{name}: alt"));
        same_bits(
            s.gnss.speed_mps.as_deref().unwrap(),
            gnss.speed_mps.as_deref().unwrap(),
            &format!("{name}: speed"),
        );
        for (a, b, what) in [
            (&s.imu.t, &imu.t, "t"),
            (&s.imu.gx, &imu.gx, "gx"),
            (&s.imu.gy, &imu.gy, "gy"),
            (&s.imu.gz, &imu.gz, "gz"),
            (&s.imu.ax, &imu.ax, "ax"),
            (&s.imu.ay, &imu.ay, "ay"),
            (&s.imu.az, &imu.az, "az"),
        ] {
            same_bits(a, b, &format!("{name}: imu {what}"));
        }
        same_bits(
            s.imu.roll.as_deref().unwrap(),
            imu.roll.as_deref().unwrap(),
            &format!("{name}: roll"),
        );
        assert_eq!(s.gnss.stats.period_s, gnss.stats.period_s);
        // Two fixes without a fix and one with a NaN latitude are dropped and counted.
        assert_eq!(
            (s.report.fixes_without_fix, s.report.fixes_not_finite),
            (2, 1),
            "{name}"
        );
        // The velocity topic is received 0.8 s late: the stamps are used, with a warning.
        assert_eq!(
            s.report.warnings.len(),
            1,
            "{name}: {:?}",
            s.report.warnings
        );
        assert!(s.report.warnings[0].contains("/fix_velocity"));
    }
}

#[test]
fn topics_are_listed_with_types_and_counts() {
    for (name, _, _, fixes, imus) in DRIVE_BAGS {
        let t = Bag::open(&fixture(name)).unwrap().topics().unwrap();
        let got: Vec<(&str, String, u64)> = t
            .iter()
            .map(|t| (t.name.as_str(), t.short_type(), t.count))
            .collect();
        assert_eq!(
            got,
            [
                (
                    "/fix",
                    "sensor_msgs/NavSatFix".to_string(),
                    fixes as u64 + 3
                ),
                (
                    "/fix_velocity",
                    "geometry_msgs/TwistWithCovarianceStamped".to_string(),
                    fixes as u64
                ),
                ("/imu/data", "sensor_msgs/Imu".to_string(), imus as u64),
            ],
            "{name}"
        );
    }
}

#[test]
fn an_imu_without_orientation_has_no_roll_and_empty_or_wrong_topics_are_named() {
    let bag = Bag::open(&fixture("edge_cases.mcap")).unwrap();
    // Two NavSatFix topics (one empty): the user must choose.
    let e = read(&bag, &BagTopics::default(), 5.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 topics carry sensor_msgs/NavSatFix"), "{e}");
    assert!(
        e.contains("--gnss-topic") && e.contains("edge_cases.mcap"),
        "{e}"
    );
    let topics = BagTopics {
        gnss: Some("/fix".into()),
        ..Default::default()
    };
    let s = read(&bag, &topics, 5.0).unwrap();
    assert!(s.imu.roll.is_none());
    // The only velocity topic is a TwistStamped (/vel): its speeds are the CSV pair's.
    let csv = read_gnss(&fixture("drive_gnss.csv"), &ReadOptions::default(), 5.0).unwrap();
    let speed = s.gnss.speed_mps.as_deref().unwrap();
    assert!(speed.len() >= 20, "{} speeds", speed.len());
    same_bits(
        speed,
        &csv.speed_mps.unwrap()[..speed.len()],
        "edge_cases: /vel speed",
    );
    assert_eq!(s.report.topics[2].1, "/vel");
    let empty = BagTopics {
        gnss: Some("/empty_fix".into()),
        ..Default::default()
    };
    let e = read(&bag, &empty, 5.0).unwrap_err().to_string();
    assert!(e.contains("topic `/empty_fix`: has no messages"), "{e}");
    let wrong = BagTopics {
        gnss: Some("/fix".into()),
        imu: Some("/fix".into()),
        ..Default::default()
    };
    let e = read(&bag, &wrong, 5.0).unwrap_err().to_string();
    assert!(
        e.contains("topic `/fix`: carries sensor_msgs/msg/NavSatFix, not sensor_msgs/Imu"),
        "{e}"
    );
    let missing = BagTopics {
        gnss: Some("/gps".into()),
        ..Default::default()
    };
    let e = read(&bag, &missing, 5.0).unwrap_err().to_string();
    assert!(e.contains("topic `/gps`: is not in the bag"), "{e}");
}

/// A truncated copy of each storage kind is refused with the file named, never a panic.
#[test]
fn truncated_bags_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "drive_lz4.bag",
        "drive_mcap/drive_mcap.mcap",
        "drive_db3/drive_db3.db3",
    ] {
        let bytes = std::fs::read(fixture(name)).unwrap();
        let cut = dir
            .path()
            .join(Path::new(name).file_name().unwrap().to_str().unwrap());
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let result = Bag::open(&cut).and_then(|b| read(&b, &BagTopics::default(), 5.0));
        let e = result.unwrap_err().to_string();
        assert!(e.contains(&cut.display().to_string()), "{name}: {e}");
    }
}

#[test]
fn a_file_that_is_no_bag_is_named() {
    let e = Bag::open(&fixture("drive_gnss.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("drive_gnss.csv: the file header: is not a ROS bag"),
        "{e}"
    );
}

/// Damaged bags (bytes overwritten at pseudo-random places, one copy per place) are read or
/// refused, never a panic: the storage crates' own parsers meet them first.
#[test]
fn damaged_bags_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for name in [
        "drive_lz4.bag",
        "drive_bz2.bag",
        "drive.bag",
        "drive_mcap_zstd/drive_mcap_zstd.mcap",
        "drive_lz4.mcap",
        "edge_cases.mcap",
    ] {
        let bytes = std::fs::read(fixture(name)).unwrap();
        for k in 0..60 {
            let mut b = bytes.clone();
            // Early bytes (headers, the first chunk's records) are the fragile part: half the
            // damage lands in the first 4 KiB.
            let span = if k % 2 == 0 { 4096 } else { b.len() };
            let at = (next() as usize) % span.min(b.len());
            for j in 0..4 {
                if at + j < b.len() {
                    b[at + j] = next() as u8;
                }
            }
            let path = dir.path().join(format!("damaged_{k}"));
            std::fs::write(&path, &b).unwrap();
            let result = std::panic::catch_unwind(|| {
                let _ = Bag::open(&path).and_then(|bag| read(&bag, &BagTopics::default(), 5.0));
            });
            assert!(result.is_ok(), "{name}: damage at byte {at} panicked");
        }
    }
}
