//! Robot logs in: ROS 1 bags (`rosbag`, uncompressed, bz2 and lz4 chunks), ROS 2 MCAP (`mcap`,
//! uncompressed, zstd and lz4 chunks) and ROS 2 SQLite `.db3` (`rusqlite`), a ROS 2 bag given as
//! its folder (with `metadata.yaml`) or as one storage file. The storage is recognised by its
//! magic bytes, not its name.
//!
//! [`read`] (`streams.rs`) turns the chosen topics into the same [`Gnss`] and [`Imu`] streams a CSV pair gives,
//! through the same checks (time order, ranges, duplicates). Rules (docs/formats.md "ROS bags"):
//! times are the header stamps (`sec + nsec · 1e-9`); a fix with `status < 0` or a non-finite
//! position is dropped and counted; the IMU's roll comes from its orientation unless
//! `orientation_covariance[0] == −1`; a velocity topic becomes `speed_mps` when every fix has a
//! velocity message within half a GNSS period, else it is left out with a warning.

mod mcap_file;
pub mod messages;
mod ros1;
mod sqlite;
mod streams;

pub use streams::{STAMP_LAG_WARN_S, read};

use crate::error::{Error, Result};
use crate::recording::{Gnss, Imu};
use messages::Encoding;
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
    pub(crate) fn short_type(&self) -> String {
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

#[cfg(test)]
mod tests;
