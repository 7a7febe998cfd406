//! Locomotion features on a common time grid (METHOD.md §2): every sensor is evaluated over the
//! same windows `[t_i − a, t_i + b]`, `t_i = k·T`, so alignment is exact by construction.
//!
//! Each feature is one file implementing [`Feature`]: velocity (GNSS), smoothness (SAL/SPARC,
//! IMU), stability (IMU). A window that spans a gap of either sensor yields no feature values and
//! the sample is dropped with reason `gap`. Windows run in parallel (rayon); each worker owns its
//! features, so FFT plans and buffers are reused and no window allocates.

pub mod sal;
pub mod smoothness;
pub mod stability;
pub mod velocity;

pub use sal::SpectralArcLength;
pub use stability::roll_stability;

use crate::config::{FeatureConfig, FeatureName, WindowConfig};
use crate::recording::{Imu, StreamStats};
use crate::sample::{DropReason, Sample};
use rayon::prelude::*;

/// Which stream a feature is computed from (the GMM filter runs per sensor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensor {
    /// GNSS-derived features (velocity).
    Gnss,
    /// IMU-derived features (smoothness, stability).
    Imu,
}

/// One window's data: slices into the streams, no copies.
pub struct Window<'a> {
    /// GNSS fix times of the window [s].
    pub gnss_t: &'a [f64],
    /// GNSS positions in the output CRS [m].
    pub x: &'a [f64],
    /// Northings of the fixes [m].
    pub y: &'a [f64],
    /// The receiver's speed at the fixes [m/s], when recorded.
    pub receiver_speed: Option<&'a [f64]>,
    /// The wheels' speed at the fixes [m/s], when recorded.
    pub wheel_speed: Option<&'a [f64]>,
    /// IMU times of the window [s].
    pub imu_t: &'a [f64],
    /// Roll, pitch and yaw rates [rad/s].
    pub gyro: [&'a [f64]; 3],
    /// Roll angle [rad], if the IMU file has attitude.
    pub roll: Option<&'a [f64]>,
    /// Nominal IMU rate [Hz].
    pub imu_rate_hz: f64,
}

/// A per-window locomotion feature.
pub trait Feature: Send {
    /// Which feature this is.
    fn name(&self) -> FeatureName;
    /// Which sensor it comes from (the GMM filter is per sensor).
    fn sensor(&self) -> Sensor;
    /// The feature's raw value for one window (never called on a window with a gap).
    fn compute(&mut self, w: &Window) -> f64;
}

/// The feature implementations a config enables.
pub(crate) fn make_features(cfg: &FeatureConfig) -> Vec<Box<dyn Feature>> {
    cfg.enabled
        .iter()
        .map(|f| -> Box<dyn Feature> {
            match f {
                FeatureName::Velocity => Box::new(velocity::Velocity(cfg.velocity_estimator)),
                FeatureName::Smoothness => Box::new(smoothness::Smoothness::new(cfg)),
                FeatureName::Stability => Box::new(stability::Stability),
            }
        })
        .collect()
}

/// The sensor a feature comes from.
pub(crate) fn sensor_of(f: FeatureName) -> Sensor {
    match f {
        FeatureName::Velocity => Sensor::Gnss,
        FeatureName::Smoothness | FeatureName::Stability => Sensor::Imu,
    }
}

/// A GNSS track projected into the output CRS.
#[derive(Debug, Clone)]
pub struct Track {
    /// Fix times [s].
    pub t: Vec<f64>,
    /// Eastings in the site CRS [m].
    pub x: Vec<f64>,
    /// Northings in the site CRS [m].
    pub y: Vec<f64>,
    /// The receiver's speed over ground [m/s], when the recording carries it.
    pub speed_mps: Option<Vec<f64>>,
    /// The wheels' speed [m/s] (wheel odometry), when the recording carries it.
    pub wheel_speed_mps: Option<Vec<f64>>,
    /// Rows, duplicates and gaps of the GNSS stream.
    pub stats: StreamStats,
}

/// Index helpers for one stream: window bounds and "does a gap fall inside".
struct StreamIndex<'a> {
    t: &'a [f64],
    /// gaps_before[k]: number of steps j < k with t[j+1] − t[j] > limit.
    gaps_before: Vec<u32>,
    limit_s: f64,
}

impl<'a> StreamIndex<'a> {
    fn new(t: &'a [f64], period_s: f64, gap_periods: f64) -> Self {
        let limit_s = gap_periods * period_s;
        let mut gaps_before = Vec::with_capacity(t.len());
        let mut n = 0u32;
        gaps_before.push(0);
        for w in t.windows(2) {
            if w[1] - w[0] > limit_s {
                n += 1;
            }
            gaps_before.push(n);
        }
        Self {
            t,
            gaps_before,
            limit_s,
        }
    }

    /// Rows inside [lo, hi], or `None` if the window lacks data or spans a gap.
    fn window(&self, lo: f64, hi: f64) -> Option<(usize, usize)> {
        let a = self.t.partition_point(|&v| v < lo);
        let b = self.t.partition_point(|&v| v <= hi);
        if b < a + 2 {
            return None;
        }
        let starts_late = self.t[a] - lo > self.limit_s;
        let ends_early = hi - self.t[b - 1] > self.limit_s;
        let inner_gap = self.gaps_before[b - 1] != self.gaps_before[a];
        (!(starts_late || ends_early || inner_gap)).then_some((a, b))
    }
}

/// Features of one recording on the grid `t_i = k·T` covering the span both sensors share.
pub fn extract(
    track: &Track,
    imu: &Imu,
    window: &WindowConfig,
    cfg: &FeatureConfig,
    recording: usize,
) -> Vec<Sample> {
    let (a, b, period) = (window.before_s(), window.after_s(), window.period_s);
    let start = track.t[0].max(imu.t[0]);
    let end = track.t[track.t.len() - 1].min(imu.t[imu.t.len() - 1]);
    let k0 = ((start + a) / period).ceil() as i64;
    let k1 = ((end - b) / period).floor() as i64;
    if k1 < k0 {
        return Vec::new();
    }
    let gnss_index = StreamIndex::new(&track.t, track.stats.period_s, window.gap_periods);
    let imu_index = StreamIndex::new(&imu.t, imu.stats.period_s, window.gap_periods);
    let imu_rate_hz = 1.0 / imu.stats.period_s;
    let samples: Vec<Sample> = (k0..=k1)
        .into_par_iter()
        .map_init(
            || make_features(cfg),
            |features, k| {
                let t = k as f64 * period;
                let (x, y) = position_at(track, t);
                let ends = [position_at(track, t - a), position_at(track, t + b)];
                let mut s = Sample {
                    recording,
                    t,
                    x,
                    y,
                    heading_deg: f64::NAN,
                    turn_deg: f64::NAN,
                    values: [f64::NAN; 3],
                    dropped: None,
                    terrain: None,
                    ends,
                };
                let (Some((g0, g1)), Some((i0, i1))) = (
                    gnss_index.window(t - a, t + b),
                    imu_index.window(t - a, t + b),
                ) else {
                    s.dropped = Some(DropReason::Gap);
                    return s;
                };
                let w = Window {
                    gnss_t: &track.t[g0..g1],
                    x: &track.x[g0..g1],
                    y: &track.y[g0..g1],
                    receiver_speed: track.speed_mps.as_ref().map(|s| &s[g0..g1]),
                    wheel_speed: track.wheel_speed_mps.as_ref().map(|s| &s[g0..g1]),
                    imu_t: &imu.t[i0..i1],
                    gyro: [&imu.gx[i0..i1], &imu.gy[i0..i1], &imu.gz[i0..i1]],
                    roll: imu.roll.as_ref().map(|r| &r[i0..i1]),
                    imu_rate_hz,
                };
                s.turn_deg = net_turn_deg(w.imu_t, w.gyro[2]);
                let (dx, dy) = (track.x[g1 - 1] - track.x[g0], track.y[g1 - 1] - track.y[g0]);
                let duration = track.t[g1 - 1] - track.t[g0];
                if dx.hypot(dy) >= window.min_speed_mps * duration && dx.hypot(dy) > 0.0 {
                    s.heading_deg = dx.atan2(dy).to_degrees().rem_euclid(360.0);
                } else {
                    s.dropped = Some(DropReason::Stationary);
                }
                for f in features.iter_mut() {
                    s.values[f.name() as usize] = f.compute(&w);
                }
                s
            },
        )
        .collect();
    samples
}

/// The net heading change [deg] over a window: the yaw rate [rad/s] integrated by the
/// trapezoid rule (counter-clockwise positive, as the IMU's z axis points up).
pub(crate) fn net_turn_deg(t: &[f64], yaw_rate: &[f64]) -> f64 {
    let radians: f64 = t
        .windows(2)
        .zip(yaw_rate.windows(2))
        .map(|(t, w)| 0.5 * (w[0] + w[1]) * (t[1] - t[0]))
        .sum();
    radians.to_degrees()
}

/// Linear interpolation of the track at `t` (clamped to its ends).
fn position_at(track: &Track, t: f64) -> (f64, f64) {
    let k = track.t.partition_point(|&v| v < t);
    if k == 0 {
        return (track.x[0], track.y[0]);
    }
    if k >= track.t.len() {
        let l = track.t.len() - 1;
        return (track.x[l], track.y[l]);
    }
    let (t0, t1) = (track.t[k - 1], track.t[k]);
    let u = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    (
        track.x[k - 1] + u * (track.x[k] - track.x[k - 1]),
        track.y[k - 1] + u * (track.y[k] - track.y[k - 1]),
    )
}

#[cfg(test)]
mod tests;

impl Track {
    /// Projects a GNSS stream into `epsg` (PROJ through GDAL, lon/lat axis order explicit).
    pub fn from_gnss(gnss: &crate::recording::Gnss, epsg: u32) -> crate::Result<Self> {
        let lon_lat: Vec<(f64, f64)> = gnss
            .lon
            .iter()
            .copied()
            .zip(gnss.lat.iter().copied())
            .collect();
        let xy = crate::geo_crs::wgs84_to(epsg, &lon_lat)
            .map_err(|e| crate::Error::gdal(&gnss.path, e))?;
        Ok(Self {
            t: gnss.t.clone(),
            x: xy.iter().map(|p| p.0).collect(),
            y: xy.iter().map(|p| p.1).collect(),
            speed_mps: gnss.speed_mps.clone(),
            wheel_speed_mps: gnss.wheel_speed_mps.clone(),
            stats: gnss.stats.clone(),
        })
    }
}
