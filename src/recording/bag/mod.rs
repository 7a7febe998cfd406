//! Robot logs in: ROS 1 bags (`rosbag`, uncompressed, bz2 and lz4 chunks), ROS 2 MCAP (`mcap`,
//! uncompressed, zstd and lz4 chunks) and ROS 2 SQLite `.db3` (`rusqlite`), a ROS 2 bag given as
//! its folder (with `metadata.yaml`) or as one storage file. The storage is recognised by its
//! magic bytes, not its name.
//!
//! [`read`] turns the chosen topics into the same [`Gnss`] and [`Imu`] streams a CSV pair gives,
//! through the same checks (time order, ranges, duplicates). Rules (docs/formats.md "ROS bags"):
//! times are the header stamps (`sec + nsec · 1e-9`); a fix with `status < 0` or a non-finite
//! position is dropped and counted; the IMU's roll comes from its orientation unless
//! `orientation_covariance[0] == −1`; a velocity topic becomes `speed_mps` when every fix has a
//! velocity message within half a GNSS period, else it is left out with a warning.

mod mcap_file;
pub mod messages;
mod ros1;
mod sqlite;

use crate::error::{Error, Result};
use crate::recording::{Gnss, Imu, Place, gnss_from_columns, imu_from_columns};
use messages::{DecodeError, Encoding};
use std::path::{Path, PathBuf};

/// The three storage kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// ROS 1 bag (`#ROSBAG V2.0`).
    Ros1,
    /// MCAP (ROS 2's default storage since Iron).
    Mcap,
    /// SQLite 3 (rosbag2's `.db3`, the default before Iron).
    Sqlite,
}

impl Storage {
    /// Its name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Storage::Ros1 => "ROS 1 bag",
            Storage::Mcap => "MCAP",
            Storage::Sqlite => "rosbag2 SQLite",
        }
    }
}

/// One topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// Topic name, e.g. `/fix`.
    pub name: String,
    /// Message type as the bag writes it (`sensor_msgs/NavSatFix`, `sensor_msgs/msg/NavSatFix`).
    pub msg_type: String,
    /// Messages on it.
    pub count: u64,
    /// How its messages are serialised.
    pub encoding: Encoding,
}

impl TopicInfo {
    /// The type without ROS 2's `/msg/` (`sensor_msgs/NavSatFix`).
    pub fn short_type(&self) -> String {
        self.msg_type.replacen("/msg/", "/", 1)
    }
}

/// A bag on disk: its storage files in order.
#[derive(Debug, Clone)]
pub struct Bag {
    /// What the user named (a file or a ROS 2 bag folder).
    pub path: PathBuf,
    /// The storage kind.
    pub storage: Storage,
    /// Its storage files, in recording order (several for a split ROS 2 bag); for a bag
    /// compressed file by file, their decompressed copies.
    pub files: Vec<PathBuf>,
    /// rosbag2's own compression (`compression_mode` in metadata.yaml).
    pub compression: Rosbag2Compression,
    /// Holds the decompressed copies of a file-compressed bag while the bag is open.
    _decompressed: Option<std::sync::Arc<tempfile::TempDir>>,
}

/// rosbag2's own compression, over the storage's (zstd is the only format rosbag2 ships).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rosbag2Compression {
    /// None.
    None,
    /// Every message's bytes are a zstd frame.
    Message,
    /// Every storage file is one zstd stream (`*.db3.zstd`, `*.mcap.zstd`).
    File,
}

/// Which topics to read.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BagTopics {
    /// The `sensor_msgs/NavSatFix` topic (None: the only one in the bag).
    pub gnss: Option<String>,
    /// The `sensor_msgs/Imu` topic (None: the only one in the bag).
    pub imu: Option<String>,
    /// A `geometry_msgs/TwistWithCovarianceStamped` or `TwistStamped` topic for the receiver's
    /// speed (None: the only one with covariance, else the only one without; else none).
    pub velocity: Option<String>,
}

/// What reading a bag noticed, beyond the streams' own statistics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BagReport {
    /// Topics read: (role, topic, type).
    pub topics: Vec<(String, String, String)>,
    /// Fixes dropped for `status < 0` (no fix).
    pub fixes_without_fix: usize,
    /// Fixes dropped for a non-finite latitude, longitude or altitude.
    pub fixes_not_finite: usize,
    /// Largest |header stamp − bag time| per topic [s].
    pub max_stamp_lag_s: Vec<(String, f64)>,
    /// Warnings for the user (stamp lags over the threshold, a velocity topic not used).
    pub warnings: Vec<String>,
}

/// A bag's GNSS and IMU streams.
#[derive(Debug, Clone)]
pub struct BagStreams {
    /// The GNSS stream (`speed_mps` from the velocity topic when used).
    pub gnss: Gnss,
    /// The IMU stream.
    pub imu: Imu,
    /// What was noticed.
    pub report: BagReport,
}

/// Receives each message of a wanted topic: (the topic's index in the wanted list, bag time
/// [ns], the serialised message).
pub(crate) type MessageSink<'s> = dyn FnMut(usize, u64, &[u8]) -> Result<()> + 's;

/// Header stamps further than this from the bag's receive time get a warning [s].
pub const STAMP_LAG_WARN_S: f64 = 0.5;

const NAV_SAT_FIX: &str = "sensor_msgs/NavSatFix";
const IMU: &str = "sensor_msgs/Imu";
const TWIST_COV: &str = "geometry_msgs/TwistWithCovarianceStamped";
const TWIST: &str = "geometry_msgs/TwistStamped";

impl Bag {
    /// Opens a bag: a ROS 1 `.bag`, an `.mcap` or `.db3` file, or a ROS 2 bag folder.
    pub fn open(path: &Path) -> Result<Self> {
        if path.is_dir() {
            return Self::open_folder(path);
        }
        let storage = sniff(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            storage,
            files: vec![path.to_path_buf()],
            compression: Rosbag2Compression::None,
            _decompressed: None,
        })
    }

    fn open_folder(dir: &Path) -> Result<Self> {
        let meta_path = dir.join("metadata.yaml");
        let text = std::fs::read_to_string(&meta_path).map_err(|e| {
            Error::input(
                dir,
                "the folder",
                format!(
                    "a ROS 2 bag folder holds a metadata.yaml ({}); give the bag's folder or one \
                     of its .mcap/.db3 files",
                    e
                ),
            )
        })?;
        let meta: Metadata = serde_yaml_ng::from_str(&text).map_err(|e| Error::Config {
            path: meta_path.clone(),
            message: format!("not a rosbag2 metadata file: {e}"),
        })?;
        let info = meta.rosbag2_bagfile_information;
        let compression = match info.compression_mode.to_ascii_lowercase().as_str() {
            "" | "none" => Rosbag2Compression::None,
            mode @ ("message" | "file") if info.compression_format == "zstd" => {
                if mode == "message" {
                    Rosbag2Compression::Message
                } else {
                    Rosbag2Compression::File
                }
            }
            _ => {
                return Err(Error::input(
                    &meta_path,
                    "key `compression_mode`",
                    format!(
                        "{:?} compression in format {:?} is not read (rosbag2's zstd, by message \
                         or by file, is); convert the bag with `ros2 bag convert`",
                        info.compression_mode, info.compression_format
                    ),
                ));
            }
        };
        if info.relative_file_paths.is_empty() {
            return Err(Error::input(
                &meta_path,
                "key `relative_file_paths`",
                "lists no storage file".to_string(),
            ));
        }
        let mut files: Vec<PathBuf> = info
            .relative_file_paths
            .iter()
            .map(|f| dir.join(f))
            .collect();
        let mut decompressed = None;
        if compression == Rosbag2Compression::File {
            let tmp = tempfile::tempdir().map_err(|e| Error::io(dir, e))?;
            for (k, f) in files.iter_mut().enumerate() {
                let copy = tmp.path().join(format!("{k}_{}", file_stem_of(f)));
                decompress_file(f, &copy)?;
                *f = copy;
            }
            decompressed = Some(std::sync::Arc::new(tmp));
        }
        let storage = sniff(&files[0])?;
        for f in &files[1..] {
            if sniff(f)? != storage {
                return Err(Error::input(
                    f,
                    "the file",
                    format!("is not {} like the bag's first file", storage.name()),
                ));
            }
        }
        Ok(Self {
            path: dir.to_path_buf(),
            storage,
            files,
            compression,
            _decompressed: decompressed,
        })
    }

    /// The bag's topics with their types and message counts, by name.
    pub fn topics(&self) -> Result<Vec<TopicInfo>> {
        let mut all: Vec<TopicInfo> = Vec::new();
        for f in &self.files {
            let part = match self.storage {
                Storage::Ros1 => ros1::topics(f)?,
                Storage::Mcap => mcap_file::topics(f)?,
                Storage::Sqlite => sqlite::topics(f)?,
            };
            for t in part {
                match all.iter_mut().find(|a| a.name == t.name) {
                    Some(a) => a.count += t.count,
                    None => all.push(t),
                }
            }
        }
        all.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(all)
    }

    /// Calls `sink(k, bag_time_ns, bytes)` for every message on `wanted[k]`, in storage order
    /// (decompressed first in a bag compressed message by message).
    fn for_each(&self, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
        if self.compression == Rosbag2Compression::Message {
            let mut inner = |k: usize, t: u64, bytes: &[u8]| -> Result<()> {
                let plain = zstd::stream::decode_all(bytes).map_err(|e| {
                    Error::input(
                        &self.path,
                        format!("topic `{}`", wanted[k]),
                        format!("a message is not the zstd frame metadata.yaml promises: {e}"),
                    )
                })?;
                sink(k, t, &plain)
            };
            return self.for_each_stored(wanted, &mut inner);
        }
        self.for_each_stored(wanted, sink)
    }

    /// [`Self::for_each`] on the stored bytes.
    fn for_each_stored(&self, wanted: &[&str], sink: &mut MessageSink) -> Result<()> {
        for f in &self.files {
            match self.storage {
                Storage::Ros1 => ros1::for_each(f, wanted, sink)?,
                Storage::Mcap => mcap_file::for_each(f, wanted, sink)?,
                Storage::Sqlite => sqlite::for_each(f, wanted, sink)?,
            }
        }
        Ok(())
    }
}

#[derive(serde::Deserialize)]
struct Metadata {
    rosbag2_bagfile_information: BagInfo,
}

#[derive(serde::Deserialize)]
struct BagInfo {
    #[serde(default)]
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_mode: String,
    #[serde(default)]
    compression_format: String,
}

fn file_stem_of(f: &Path) -> String {
    f.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "storage".into())
}

/// Decompresses one zstd-compressed storage file of a rosbag2 bag.
fn decompress_file(from: &Path, to: &Path) -> Result<()> {
    let input = std::fs::File::open(from).map_err(|e| Error::io(from, e))?;
    let output = std::fs::File::create(to).map_err(|e| Error::io(to, e))?;
    zstd::stream::copy_decode(input, output).map_err(|e| {
        Error::input(
            from,
            "the file",
            format!("is not the zstd stream metadata.yaml promises (compression_mode: file): {e}"),
        )
    })
}

/// The storage kind from a file's first bytes.
fn sniff(path: &Path) -> Result<Storage> {
    use std::io::Read;
    let mut head = [0u8; 16];
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let n = f.read(&mut head).map_err(|e| Error::io(path, e))?;
    let head = &head[..n];
    if head.starts_with(b"#ROSBAG V2.0\n") {
        Ok(Storage::Ros1)
    } else if head.starts_with(b"\x89MCAP0\r\n") {
        Ok(Storage::Mcap)
    } else if head.starts_with(b"SQLite format 3\0") {
        Ok(Storage::Sqlite)
    } else if head.starts_with(b"#ROSBAG V") {
        Err(Error::input(
            path,
            "the file header",
            "is a ROS 1 bag of an old version; only version 2.0 is read (`rosbag fix` upgrades \
             it)",
        ))
    } else {
        Err(Error::input(
            path,
            "the file header",
            "is not a ROS bag: expected a ROS 1 bag (#ROSBAG V2.0), an MCAP file or a rosbag2 \
             SQLite (.db3) file, or a ROS 2 bag folder",
        ))
    }
}

/// Reads the GNSS and IMU streams (and the receiver's speed) of a bag.
pub fn read(bag: &Bag, topics: &BagTopics, gap_periods: f64) -> Result<BagStreams> {
    let list = bag.topics()?;
    let gnss_topic = choose(
        bag,
        &list,
        topics.gnss.as_deref(),
        &[NAV_SAT_FIX],
        "--gnss-topic",
    )?;
    let imu_topic = choose(bag, &list, topics.imu.as_deref(), &[IMU], "--imu-topic")?;
    let velocity_topic = match &topics.velocity {
        Some(v) => Some(choose(
            bag,
            &list,
            Some(v),
            &[TWIST_COV, TWIST],
            "--velocity-topic",
        )?),
        // The only velocity topic with covariance, else the only one without.
        None => [TWIST_COV, TWIST].iter().find_map(|ty| {
            let of_type: Vec<&TopicInfo> = list.iter().filter(|t| t.short_type() == *ty).collect();
            (of_type.len() == 1).then(|| of_type[0].clone())
        }),
    };
    for t in [&gnss_topic, &imu_topic].into_iter().chain(&velocity_topic) {
        if t.count == 0 {
            return Err(Error::input(
                &bag.path,
                format!("topic `{}`", t.name),
                "has no messages".to_string(),
            ));
        }
    }
    let mut wanted = vec![gnss_topic.name.as_str(), imu_topic.name.as_str()];
    if let Some(v) = &velocity_topic {
        wanted.push(v.name.as_str());
    }
    let encodings: Vec<Encoding> = [&gnss_topic, &imu_topic]
        .into_iter()
        .chain(&velocity_topic)
        .map(|t| t.encoding)
        .collect();

    let velocity_stamped_only = velocity_topic
        .as_ref()
        .is_some_and(|v| v.short_type() == TWIST);
    let mut fixes = Vec::with_capacity(gnss_topic.count as usize);
    let mut imus = Vec::with_capacity(imu_topic.count as usize);
    let mut velocities = Vec::new();
    let mut counts = [0usize; 3];
    let mut lags = [0.0f64; 3];
    bag.for_each(&wanted, &mut |k, bag_ns, bytes| {
        let index = counts[k];
        counts[k] += 1;
        let fail = |e: DecodeError| {
            Error::input(
                &bag.path,
                format!("topic `{}`, message {}", wanted[k], index + 1),
                e.to_string(),
            )
        };
        let stamp = match k {
            0 => {
                let m = messages::nav_sat_fix(bytes, encodings[0]).map_err(fail)?;
                fixes.push((index, m));
                m.stamp
            }
            1 => {
                let m = messages::imu(bytes, encodings[1]).map_err(fail)?;
                imus.push((index, m));
                m.stamp
            }
            _ => {
                let m = if velocity_stamped_only {
                    messages::twist_stamped(bytes, encodings[2])
                } else {
                    messages::twist_with_covariance_stamped(bytes, encodings[2])
                }
                .map_err(fail)?;
                velocities.push(m);
                m.stamp
            }
        };
        let lag = (stamp.nanos() - bag_ns as i128).unsigned_abs() as f64 * 1e-9;
        lags[k] = lags[k].max(lag);
        Ok(())
    })?;

    let mut report = BagReport::default();
    for (role, t) in [("gnss", &gnss_topic), ("imu", &imu_topic)]
        .into_iter()
        .chain(velocity_topic.iter().map(|v| ("velocity", v)))
    {
        report
            .topics
            .push((role.to_string(), t.name.clone(), t.msg_type.clone()));
    }
    for (k, name) in wanted.iter().enumerate() {
        report.max_stamp_lag_s.push((name.to_string(), lags[k]));
        if lags[k] > STAMP_LAG_WARN_S {
            report.warnings.push(format!(
                "topic `{name}`: header stamps differ from the bag's receive times by up to \
                 {:.3} s (more than {STAMP_LAG_WARN_S} s); locomap uses the header stamps",
                lags[k]
            ));
        }
    }

    // GNSS: drop fixes without a fix or without a finite position, keep the message numbers.
    let mut index = Vec::with_capacity(fixes.len());
    let (mut t, mut lat, mut lon, mut alt) = (vec![], vec![], vec![], vec![]);
    let mut fix_stamps = Vec::with_capacity(fixes.len());
    for (i, m) in &fixes {
        if m.status < 0 {
            report.fixes_without_fix += 1;
            continue;
        }
        if !(m.latitude.is_finite() && m.longitude.is_finite() && m.altitude.is_finite()) {
            report.fixes_not_finite += 1;
            continue;
        }
        index.push(*i);
        fix_stamps.push(m.stamp);
        t.push(m.stamp.seconds());
        lat.push(m.latitude);
        lon.push(m.longitude);
        alt.push(m.altitude);
    }
    let speed = velocity_topic.as_ref().and_then(|v| {
        let s = speeds_at(&fix_stamps, &velocities);
        if s.is_none() {
            report.warnings.push(format!(
                "topic `{}`: not every fix has a velocity message within half a GNSS period, so \
                 the receiver's speed is left out (speeds come from the positions)",
                v.name
            ));
        }
        s
    });
    let gnss_place = Place::Topic {
        topic: &gnss_topic.name,
        index: &index,
    };
    let gnss = gnss_from_columns(
        &bag.path,
        &gnss_place,
        [t, lat, lon, alt],
        speed,
        gap_periods,
    )?;

    let imu_index: Vec<usize> = imus.iter().map(|(i, _)| *i).collect();
    let mut cols: [Vec<f64>; 7] = Default::default();
    for c in &mut cols {
        c.reserve_exact(imus.len());
    }
    let with_roll = imus.iter().all(|(_, m)| m.roll().is_some());
    let mut roll = Vec::with_capacity(if with_roll { imus.len() } else { 0 });
    for (_, m) in &imus {
        let [gx, gy, gz] = m.angular_velocity;
        let [ax, ay, az] = m.linear_acceleration;
        for (c, v) in cols
            .iter_mut()
            .zip([m.stamp.seconds(), gx, gy, gz, ax, ay, az])
        {
            c.push(v);
        }
        if let (true, Some(r)) = (with_roll, m.roll()) {
            roll.push(r);
        }
    }
    let imu_place = Place::Topic {
        topic: &imu_topic.name,
        index: &imu_index,
    };
    let imu = imu_from_columns(
        &bag.path,
        &imu_place,
        cols,
        with_roll.then_some(roll),
        gap_periods,
    )?;
    Ok(BagStreams { gnss, imu, report })
}

/// The topic of a type in `want` to read: the one named (which must have such a type) or the
/// only one of the first type.
fn choose(
    bag: &Bag,
    list: &[TopicInfo],
    named: Option<&str>,
    want: &[&str],
    flag: &str,
) -> Result<TopicInfo> {
    let want_type = want.join(" or ");
    if let Some(name) = named {
        let Some(t) = list.iter().find(|t| t.name == name) else {
            return Err(Error::input(
                &bag.path,
                format!("topic `{name}`"),
                format!("is not in the bag; its topics: {}", topic_names(list)),
            ));
        };
        if !want.contains(&t.short_type().as_str()) {
            return Err(Error::input(
                &bag.path,
                format!("topic `{name}`"),
                format!(
                    "carries {}, not {want_type}; choose the topic with {flag}",
                    t.msg_type
                ),
            ));
        }
        return Ok(t.clone());
    }
    let of_type: Vec<&TopicInfo> = list.iter().filter(|t| t.short_type() == want[0]).collect();
    match of_type.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(Error::input(
            &bag.path,
            "its topics",
            format!(
                "none carries {want_type}; its topics: {}",
                topic_names(list)
            ),
        )),
        many => Err(Error::input(
            &bag.path,
            "its topics",
            format!(
                "{} topics carry {want_type} ({}); choose one with {flag}",
                many.len(),
                many.iter()
                    .map(|t| format!("`{}`", t.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

fn topic_names(list: &[TopicInfo]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    list.iter()
        .map(|t| format!("`{}` ({})", t.name, t.msg_type))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The receiver speed at each fix: the velocity message with the nearest stamp, when it lies
/// within half the median fix period (None when a fix has none). Velocities are in bag order.
fn speeds_at(
    fix_stamps: &[messages::Stamp],
    velocities: &[messages::Velocity],
) -> Option<Vec<f64>> {
    if fix_stamps.len() < 2 || velocities.is_empty() {
        return None;
    }
    let mut v: Vec<(i128, f64)> = velocities
        .iter()
        .map(|m| (m.stamp.nanos(), m.speed()))
        .collect();
    v.sort_by_key(|(t, _)| *t);
    let mut steps: Vec<i128> = fix_stamps
        .windows(2)
        .map(|w| w[1].nanos() - w[0].nanos())
        .collect();
    let mid = steps.len() / 2;
    let half_period = *steps.select_nth_unstable(mid).1 / 2;
    fix_stamps
        .iter()
        .map(|s| {
            let t = s.nanos();
            let i = v.partition_point(|(tv, _)| *tv < t);
            [i.checked_sub(1), Some(i)]
                .into_iter()
                .flatten()
                .filter_map(|j| v.get(j))
                .min_by_key(|(tv, _)| (tv - t).abs())
                .filter(|(tv, _)| (tv - t).abs() <= half_period)
                .map(|(_, speed)| *speed)
        })
        .collect()
}

#[cfg(test)]
mod tests;
