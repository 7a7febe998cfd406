//! `locomap ingest`: a bag's GNSS and IMU topics as the canonical Parquet recordings.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// What `locomap ingest` wrote.
#[derive(Debug, Clone)]
pub struct Ingested {
    /// The GNSS recording written (`gnss.parquet`).
    pub gnss: PathBuf,
    /// The IMU recording written (`imu.parquet`).
    pub imu: PathBuf,
    /// The streams read.
    pub streams: crate::recording::bag::BagStreams,
}

/// Reads a bag's GNSS and IMU topics and writes them as the canonical Parquet recordings
/// `gnss.parquet` (t, lat, lon, alt [, speed_mps] [, wheel_speed_mps]) and `imu.parquet` (t, gx, gy, gz, ax, ay, az
/// [, roll]) in `out`, both or neither (written beside, then moved in); the IMU turned into the
/// body frame by `imu_axes` first.
pub fn ingest(
    bag: &Path,
    topics: &crate::recording::bag::BagTopics,
    imu_axes: crate::config::ImuAxes,
    gap_periods: f64,
    out: &Path,
) -> Result<Ingested> {
    use crate::io::table::{TableColumn, write_table};
    use crate::recording::bag;
    let opened = bag::Bag::open(bag)?;
    let mut streams = bag::read(&opened, topics, gap_periods)?;
    streams.imu.to_body(imu_axes)?;
    let f = |name: &str, v: &[f64]| TableColumn::f64(name, v.to_vec(), 9);
    let g = &streams.gnss;
    let mut gnss_cols = vec![
        f("t", &g.t),
        f("lat", &g.lat),
        f("lon", &g.lon),
        f("alt", &g.alt),
    ];
    if let Some(s) = &g.speed_mps {
        gnss_cols.push(f("speed_mps", s));
    }
    if let Some(s) = &g.wheel_speed_mps {
        gnss_cols.push(f("wheel_speed_mps", s));
    }
    let i = &streams.imu;
    let mut imu_cols = vec![
        f("t", &i.t),
        f("gx", &i.gx),
        f("gy", &i.gy),
        f("gz", &i.gz),
        f("ax", &i.ax),
        f("ay", &i.ay),
        f("az", &i.az),
    ];
    if let Some(r) = &i.roll {
        imu_cols.push(f("roll", r));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let staging = tempfile::Builder::new()
        .prefix(".locomap-ingest-")
        .tempdir_in(out)
        .map_err(|e| Error::io(out, e))?;
    let names = ["gnss.parquet", "imu.parquet"];
    write_table(&staging.path().join(names[0]), &gnss_cols)?;
    write_table(&staging.path().join(names[1]), &imu_cols)?;
    for n in names {
        let target = out.join(n);
        std::fs::rename(staging.path().join(n), &target).map_err(|e| Error::io(&target, e))?;
    }
    Ok(Ingested {
        gnss: out.join(names[0]),
        imu: out.join(names[1]),
        streams,
    })
}
