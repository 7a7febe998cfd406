//! Recordings in: GNSS, IMU and operator-intervention files (CSV or Parquet through polars),
//! checked row by row so bad data never passes silently.
//!
//! Rules (documented in `docs/formats.md`): every cell of a used column must be a finite number;
//! time must not run backwards (an unsorted file is refused, not re-sorted); a row whose time
//! equals the previous row's is dropped and counted (the first one is kept); latitudes and
//! longitudes must be in range; GNSS and IMU must share a clock (their time spans overlap).
//! Gaps are not errors: they are counted here and honoured by the feature windows.

use crate::config::{AngleUnit, RecordingEntry, TimeUnit};
use crate::error::{Error, Result};
use crate::io::columns::{self as table, read_numeric_columns};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub mod bag;

/// Where a stream's rows come from, for error messages: a table's time column (row numbers as
/// the file counts them) or a bag topic (message numbers on that topic, 1-based).
#[derive(Debug, Clone, Copy)]
pub enum Place<'a> {
    /// A CSV or Parquet file.
    Table {
        /// The file.
        path: &'a Path,
    },
    /// A topic of a bag; `index[r]` is row r's message number on the topic (0-based).
    Topic {
        /// The topic.
        topic: &'a str,
        /// Message number of each row.
        index: &'a [usize],
    },
}

impl Place<'_> {
    /// Row `r`, field `column`.
    fn at(&self, r: usize, column: &str) -> String {
        match self {
            Place::Table { path } => format!("{}, column `{column}`", table::row_place(path, r)),
            Place::Topic { topic, index } => format!(
                "topic `{topic}`, message {}, field `{column}`",
                index.get(r).map_or(r, |i| *i) + 1
            ),
        }
    }

    /// The whole column `column`.
    fn column(&self, column: &str) -> String {
        match self {
            Place::Table { .. } => format!("column `{column}`"),
            Place::Topic { topic, .. } => format!("topic `{topic}`, field `{column}`"),
        }
    }
}

/// How a recording's files are laid out: units and column names.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// Unit of the time columns.
    pub time_unit: TimeUnit,
    /// Unit of the gyro (and roll) columns.
    pub gyro_unit: AngleUnit,
    /// Canonical column name → the name in the file.
    pub columns: BTreeMap<String, String>,
    /// How the IMU's axes lie in the body frame (applied on reading, to tables and bags alike).
    pub imu_axes: crate::config::ImuAxes,
}

pub use crate::config::{RENAMABLE_COLUMNS, unknown_column};

impl ReadOptions {
    /// The options a run config gives one recording.
    pub(crate) fn from_entry(e: &RecordingEntry) -> Self {
        Self {
            time_unit: e.time_unit,
            gyro_unit: e.gyro_unit,
            columns: e.columns.clone(),
            imu_axes: e.imu_axes,
        }
    }

    fn file_name<'a>(&'a self, canonical: &'a str) -> &'a str {
        self.columns
            .get(canonical)
            .map(String::as_str)
            .unwrap_or(canonical)
    }

    fn seconds(&self) -> f64 {
        match self.time_unit {
            TimeUnit::S => 1.0,
            TimeUnit::Ns => 1e-9,
        }
    }
}

/// A GNSS stream: time [s], WGS84 latitude and longitude [deg], altitude [m].
#[derive(Debug, Clone)]
pub struct Gnss {
    /// The file read.
    pub path: PathBuf,
    /// Times [s].
    pub t: Vec<f64>,
    /// Latitudes [deg, WGS84].
    pub lat: Vec<f64>,
    /// Longitudes [deg, WGS84].
    pub lon: Vec<f64>,
    /// Altitudes [m].
    pub alt: Vec<f64>,
    /// The receiver's own speed over ground [m/s] (optional column `speed_mps`), when recorded.
    pub speed_mps: Option<Vec<f64>>,
    /// The wheels' speed [m/s] (optional column `wheel_speed_mps`, or a bag's
    /// `nav_msgs/Odometry`): not ground speed, as slipping wheels overstate it; only the `wheel`
    /// velocity estimator reads it.
    pub wheel_speed_mps: Option<Vec<f64>>,
    /// Rows, duplicates and gaps.
    pub stats: StreamStats,
}

/// An IMU stream: time [s], angular rates [rad/s] (roll, pitch, yaw), accelerations [m/s²],
/// and optionally a roll-angle column [rad] from the platform's own attitude estimate.
#[derive(Debug, Clone)]
pub struct Imu {
    /// The file read.
    pub path: PathBuf,
    /// Times [s].
    pub t: Vec<f64>,
    /// Roll rate [rad/s].
    pub gx: Vec<f64>,
    /// Pitch rate [rad/s].
    pub gy: Vec<f64>,
    /// Yaw rate [rad/s].
    pub gz: Vec<f64>,
    /// Acceleration x [m/s²].
    pub ax: Vec<f64>,
    /// Acceleration y [m/s²].
    pub ay: Vec<f64>,
    /// Acceleration z [m/s²].
    pub az: Vec<f64>,
    /// Roll angle [rad], when recorded.
    pub roll: Option<Vec<f64>>,
    /// Rows, duplicates and gaps.
    pub stats: StreamStats,
}

impl Imu {
    /// Turns the sensor's axes into the body frame locomap reads (x forward, y left, z up):
    /// each body axis takes its sensor axis with its sign, for the rates and the accelerations.
    /// A recorded roll angle is about the sensor's x axis: it follows body x when that is the
    /// sensor's x (with its sign); under another mount it is refused, as it is no roll.
    pub fn to_body(&mut self, axes: crate::config::ImuAxes) -> Result<()> {
        if axes.is_identity() {
            return Ok(());
        }
        let pick = |cols: [&Vec<f64>; 3]| -> [Vec<f64>; 3] {
            axes.axes
                .map(|(a, s)| cols[a].iter().map(|v| f64::from(s) * v).collect())
        };
        let [gx, gy, gz] = pick([&self.gx, &self.gy, &self.gz]);
        let [ax, ay, az] = pick([&self.ax, &self.ay, &self.az]);
        (self.gx, self.gy, self.gz, self.ax, self.ay, self.az) = (gx, gy, gz, ax, ay, az);
        if let Some(roll) = &mut self.roll {
            match axes.axes[0] {
                (0, s) => roll.iter_mut().for_each(|v| *v *= f64::from(s)),
                _ => {
                    return Err(Error::input(
                        &self.path,
                        "column `roll`",
                        format!(
                            "is the roll about the sensor's x axis, which imu_axes = \"{axes}\" \
                             does not make the body's x (forward); drop the column or give the \
                             roll about the forward axis"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What ingest noticed about one stream.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamStats {
    /// Rows read from the file.
    pub rows: usize,
    /// Rows dropped because their time equals the previous row's.
    pub duplicate_times: usize,
    /// Median time step [s] (the nominal period).
    pub period_s: f64,
    /// Time steps longer than `gap_periods` nominal periods, as (start, end) times.
    pub gaps: Vec<(f64, f64)>,
}

/// One operator intervention: samples whose window overlaps it are dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Intervention {
    /// Start [s].
    pub t_start: f64,
    /// End [s].
    pub t_end: f64,
    /// Why the operator stepped in (free text).
    pub reason: String,
}

/// Reads a GNSS file (columns `t, lat, lon, alt`, optional `speed_mps` and `wheel_speed_mps`,
/// renamable). A speed must be finite and ≥ 0 on every row.
pub fn read_gnss(path: &Path, opts: &ReadOptions, gap_periods: f64) -> Result<Gnss> {
    let names = ["t", "lat", "lon", "alt"];
    let file_names: Vec<&str> = names.iter().map(|n| opts.file_name(n)).collect();
    let speed_names = [
        opts.file_name("speed_mps"),
        opts.file_name("wheel_speed_mps"),
    ];
    let read = read_numeric_columns(path, &file_names, &speed_names)?;
    let mut cols = read.required;
    let mut optional = read.optional.into_iter();
    let speeds = [optional.next().flatten(), optional.next().flatten()];
    for (name, speed) in speed_names.iter().zip(&speeds) {
        if let Some(r) = speed.as_ref().and_then(|s| s.iter().position(|v| *v < 0.0)) {
            return Err(Error::input(
                path,
                format!("{}, column `{name}`", table::row_place(path, r)),
                format!(
                    "{} is a negative speed (a speed over ground is ≥ 0)",
                    speed.as_ref().map_or(0.0, |s| s[r])
                ),
            ));
        }
    }
    scale(&mut cols[0], opts.seconds());
    let cols: [Vec<f64>; 4] = cols.try_into().expect("four required columns");
    let names = [file_names[0], file_names[1], file_names[2], file_names[3]];
    let place = Place::Table { path };
    gnss_streams(path, &place, names, cols, speeds, gap_periods)
}

/// A GNSS stream from columns already in canonical units (`t` [s], `lat`, `lon`, `alt`; the
/// receiver's and the wheels' speeds [m/s] when there are), with the
/// checks every source gets: latitudes and longitudes in range, time sorted, repeated times
/// dropped and counted.
pub fn gnss_from_columns(
    path: &Path,
    place: &Place,
    cols: [Vec<f64>; 4],
    speeds: [Option<Vec<f64>>; 2],
    gap_periods: f64,
) -> Result<Gnss> {
    gnss_streams(
        path,
        place,
        ["t", "lat", "lon", "alt"],
        cols,
        speeds,
        gap_periods,
    )
}

fn gnss_streams(
    path: &Path,
    place: &Place,
    names: [&str; 4],
    cols: [Vec<f64>; 4],
    [speed, wheel]: [Option<Vec<f64>>; 2],
    gap_periods: f64,
) -> Result<Gnss> {
    let rows = cols[0].len();
    for (k, (lo, hi)) in [(1usize, (-90.0, 90.0)), (2, (-180.0, 180.0))] {
        if let Some(r) = cols[k].iter().position(|v| *v < lo || *v > hi) {
            return Err(Error::input(
                path,
                place.at(r, names[k]),
                format!("{} is outside [{lo}, {hi}] degrees", cols[k][r]),
            ));
        }
    }
    let keep = check_time(path, place, names[0], &cols[0])?;
    let duplicate_times = rows - keep.len();
    let mut cols: Vec<Vec<f64>> = cols.into_iter().map(|c| select(c, &keep)).collect();
    let alt = cols.pop().unwrap_or_default();
    let lon = cols.pop().unwrap_or_default();
    let lat = cols.pop().unwrap_or_default();
    let t = cols.pop().unwrap_or_default();
    let stats = stream_stats(&t, rows, duplicate_times, gap_periods);
    Ok(Gnss {
        path: path.to_path_buf(),
        t,
        lat,
        lon,
        alt,
        speed_mps: speed.map(|s| select(s, &keep)),
        wheel_speed_mps: wheel.map(|s| select(s, &keep)),
        stats,
    })
}

/// Reads an IMU file (columns `t, gx, gy, gz, ax, ay, az`, optional `roll`, renamable).
pub fn read_imu(path: &Path, opts: &ReadOptions, gap_periods: f64) -> Result<Imu> {
    let names = ["t", "gx", "gy", "gz", "ax", "ay", "az"];
    let file_names: Vec<&str> = names.iter().map(|n| opts.file_name(n)).collect();
    let read = read_numeric_columns(path, &file_names, &[opts.file_name("roll")])?;
    let mut cols = read.required;
    let mut roll = read.optional.into_iter().next().flatten();
    scale(&mut cols[0], opts.seconds());
    if opts.gyro_unit == AngleUnit::Deg {
        for c in &mut cols[1..4] {
            scale(c, std::f64::consts::PI / 180.0);
        }
        if let Some(r) = &mut roll {
            scale(r, std::f64::consts::PI / 180.0);
        }
    }
    let cols: [Vec<f64>; 7] = cols.try_into().expect("seven required columns");
    let mut names = ["t"; 7];
    names.copy_from_slice(&file_names);
    imu_streams(path, &Place::Table { path }, names, cols, roll, gap_periods)
}

/// An IMU stream from columns already in canonical units (`t` [s], `gx, gy, gz` [rad/s],
/// `ax, ay, az` [m/s²], optional `roll` [rad]): time sorted, repeated times dropped and counted.
pub fn imu_from_columns(
    path: &Path,
    place: &Place,
    cols: [Vec<f64>; 7],
    roll: Option<Vec<f64>>,
    gap_periods: f64,
) -> Result<Imu> {
    let names = ["t", "gx", "gy", "gz", "ax", "ay", "az"];
    imu_streams(path, place, names, cols, roll, gap_periods)
}

fn imu_streams(
    path: &Path,
    place: &Place,
    names: [&str; 7],
    cols: [Vec<f64>; 7],
    roll: Option<Vec<f64>>,
    gap_periods: f64,
) -> Result<Imu> {
    let rows = cols[0].len();
    let keep = check_time(path, place, names[0], &cols[0])?;
    let duplicate_times = rows - keep.len();
    let mut cols: Vec<Vec<f64>> = cols.into_iter().map(|c| select(c, &keep)).collect();
    let roll = roll.map(|r| select(r, &keep));
    let mut take = || cols.pop().unwrap_or_default();
    let (az, ay, ax, gz, gy, gx, t) = (take(), take(), take(), take(), take(), take(), take());
    let stats = stream_stats(&t, rows, duplicate_times, gap_periods);
    Ok(Imu {
        path: path.to_path_buf(),
        t,
        gx,
        gy,
        gz,
        ax,
        ay,
        az,
        roll,
        stats,
    })
}

/// Reads operator interventions (CSV or Parquet: `t_start, t_end`, optional `reason`), in the
/// recording's time unit.
pub(crate) fn read_interventions(path: &Path, opts: &ReadOptions) -> Result<Vec<Intervention>> {
    let read = table::read_columns_with_text(path, &["t_start", "t_end"], "reason")?;
    let s = opts.seconds();
    let mut out = Vec::with_capacity(read.numbers[0].len());
    for r in 0..read.numbers[0].len() {
        let (a, b) = (read.numbers[0][r] * s, read.numbers[1][r] * s);
        if b < a {
            return Err(Error::input(
                path,
                format!("{}, column `t_end`", table::row_place(path, r)),
                format!("t_end {b} is before t_start {a}"),
            ));
        }
        out.push(Intervention {
            t_start: a,
            t_end: b,
            reason: read.text[r].clone(),
        });
    }
    Ok(out)
}

/// Refuses a GNSS and an IMU stream that do not share a clock (no overlap in time).
pub(crate) fn check_overlap(gnss: &Gnss, imu: &Imu) -> Result<(f64, f64)> {
    let (g0, g1) = span(&gnss.t);
    let (i0, i1) = span(&imu.t);
    let (a, b) = (g0.max(i0), g1.min(i1));
    if b - a <= 0.0 {
        return Err(Error::Invalid(format!(
            "{} and {} do not overlap in time: GNSS covers [{g0:.3}, {g1:.3}] s, IMU [{i0:.3}, \
             {i1:.3}] s. They must be recorded on one clock (check time_unit and the time \
             columns).",
            gnss.path.display(),
            imu.path.display()
        )));
    }
    Ok((a, b))
}

fn span(t: &[f64]) -> (f64, f64) {
    (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    )
}

fn scale(v: &mut [f64], k: f64) {
    if k != 1.0 {
        v.iter_mut().for_each(|x| *x *= k);
    }
}

fn select(v: Vec<f64>, keep: &[usize]) -> Vec<f64> {
    if keep.len() == v.len() {
        return v;
    }
    keep.iter().map(|&i| v[i]).collect()
}

/// Rows to keep: refuses time running backwards; drops rows repeating the previous time.
fn check_time(path: &Path, place: &Place, column: &str, t: &[f64]) -> Result<Vec<usize>> {
    if t.len() < 2 {
        return Err(Error::input(
            path,
            place.column(column),
            format!("{} row(s); a recording needs at least 2", t.len()),
        ));
    }
    let mut keep = Vec::with_capacity(t.len());
    keep.push(0);
    for r in 1..t.len() {
        if t[r] < t[r - 1] {
            return Err(Error::input(
                path,
                place.at(r, column),
                format!(
                    "time {} is earlier than the previous row's {}; the rows must be sorted by time (locomap does not re-sort them)",
                    t[r],
                    t[r - 1]
                ),
            ));
        }
        if t[r] > t[r - 1] {
            keep.push(r);
        }
    }
    if keep.len() < 2 {
        return Err(Error::input(
            path,
            place.column(column),
            "every row has the same time".to_string(),
        ));
    }
    Ok(keep)
}

/// Median period and gaps of a sorted, strictly increasing time column.
pub fn stream_stats(
    t: &[f64],
    rows: usize,
    duplicate_times: usize,
    gap_periods: f64,
) -> StreamStats {
    let mut dt: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let period_s = if dt.is_empty() {
        0.0
    } else {
        let mid = dt.len() / 2;
        *dt.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let limit = gap_periods * period_s;
    let gaps = t
        .windows(2)
        .filter(|w| w[1] - w[0] > limit)
        .map(|w| (w[0], w[1]))
        .collect();
    StreamStats {
        rows,
        duplicate_times,
        period_s,
        gaps,
    }
}

#[cfg(test)]
mod tests;
