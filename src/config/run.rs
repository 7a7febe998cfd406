//! Run configs (`demo.toml`): a site, its platforms, their recordings, routes and expert paths.

use super::{Checks, parent_of, read_toml, resolve};
use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Units of a recording's time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TimeUnit {
    /// Seconds.
    #[default]
    S,
    /// Nanoseconds (ROS time stamps).
    Ns,
}

/// Units of angular columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    /// Radians (per second for rates).
    #[default]
    Rad,
    /// Degrees (per second for rates).
    Deg,
}

/// The canonical columns a recording's files may name otherwise (`--column CANONICAL=NAME`,
/// a run config's `columns`): GNSS, then IMU.
pub const RENAMABLE_COLUMNS: [&str; 13] = [
    "t",
    "lat",
    "lon",
    "alt",
    "speed_mps",
    "wheel_speed_mps",
    "gx",
    "gy",
    "gz",
    "ax",
    "ay",
    "az",
    "roll",
];

/// Why `canonical` cannot be renamed (it is no column locomap reads), or `None`.
pub fn unknown_column(canonical: &str) -> Option<String> {
    (!RENAMABLE_COLUMNS.contains(&canonical)).then(|| {
        format!(
            "`{canonical}` is not a column locomap reads; the columns that can be renamed are {}",
            RENAMABLE_COLUMNS.join(", ")
        )
    })
}

/// How an IMU's axes lie in the body frame locomap reads (ROS REP 103: x forward, y left, z
/// up): for each body axis x, y, z, the sensor axis it is and its sign. `flu` (the default, ROS)
/// is `x,y,z`; `frd` (automotive, aerospace, PX4: x forward, y right, z down) is `x,-y,-z`; any
/// other mount is written as such a list, e.g. `y,-x,z` for a sensor turned 90° to the left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImuAxes {
    /// For body axis x, y, z: (sensor axis 0–2, sign ±1).
    pub axes: [(usize, i8); 3],
}

impl Default for ImuAxes {
    fn default() -> Self {
        Self {
            axes: [(0, 1), (1, 1), (2, 1)],
        }
    }
}

impl ImuAxes {
    /// Whether this is the body frame itself (nothing to change).
    pub(crate) fn is_identity(&self) -> bool {
        *self == Self::default()
    }
}

impl std::fmt::Display for ImuAxes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self
            .axes
            .iter()
            .map(|&(a, s)| format!("{}{}", if s < 0 { "-" } else { "" }, ["x", "y", "z"][a]))
            .collect();
        f.write_str(&parts.join(","))
    }
}

impl std::str::FromStr for ImuAxes {
    type Err = String;

    /// `flu`, `frd`, or three signed axes such as `x,-y,-z` (each sensor axis once).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let t = s.trim().to_ascii_lowercase();
        let list = match t.as_str() {
            "flu" => "x,y,z",
            "frd" => "x,-y,-z",
            other => other,
        };
        let bad = || {
            format!(
                "`{s}`: expected `flu` (ROS: x forward, y left, z up), `frd` (x forward, y right, \
                 z down) or the sensor axis of body x, y, z with signs, e.g. `x,-y,-z`"
            )
        };
        let parts: Vec<&str> = list.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(bad());
        }
        let mut axes = [(0usize, 1i8); 3];
        for (k, part) in parts.iter().enumerate() {
            let (sign, name) = match part.strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, part.strip_prefix('+').unwrap_or(part)),
            };
            let axis = ["x", "y", "z"]
                .iter()
                .position(|a| *a == name)
                .ok_or_else(bad)?;
            axes[k] = (axis, sign);
        }
        let mut seen = [false; 3];
        for &(a, _) in &axes {
            if std::mem::replace(&mut seen[a], true) {
                return Err(bad());
            }
        }
        Ok(Self { axes })
    }
}

impl Serialize for ImuAxes {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for ImuAxes {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// One recording of a platform.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingEntry {
    /// Recording name (unique within the platform).
    pub name: String,
    /// GNSS file (CSV or Parquet): t, lat, lon, alt (or give a `bag`).
    #[serde(default)]
    pub gnss: Option<PathBuf>,
    /// IMU file (CSV or Parquet): t, gx, gy, gz, ax, ay, az (or give a `bag`).
    #[serde(default)]
    pub imu: Option<PathBuf>,
    /// A ROS 1 bag, an MCAP or .db3 file, or a ROS 2 bag folder, instead of `gnss` and `imu`.
    #[serde(default)]
    pub bag: Option<PathBuf>,
    /// The bag's `sensor_msgs/NavSatFix` topic (default: the only one).
    #[serde(default)]
    pub gnss_topic: Option<String>,
    /// The bag's `sensor_msgs/Imu` topic (default: the only one).
    #[serde(default)]
    pub imu_topic: Option<String>,
    /// The bag's velocity topic (`geometry_msgs/TwistWithCovarianceStamped` or `TwistStamped`)
    /// for the receiver's speed (default: the only one, if any).
    #[serde(default)]
    pub velocity_topic: Option<String>,
    /// Operator-intervention intervals (CSV: t_start, t_end, reason).
    #[serde(default)]
    pub interventions: Option<PathBuf>,
    /// "Attempted but not traversable" marks (CSV: t, lat, lon, heading_deg, note).
    #[serde(default)]
    pub attempts: Option<PathBuf>,
    /// Unit of the time columns.
    #[serde(default)]
    pub time_unit: TimeUnit,
    /// Unit of the gyro columns.
    #[serde(default)]
    pub gyro_unit: AngleUnit,
    /// Column renames: canonical name → name in the file.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub columns: BTreeMap<String, String>,
    /// How the IMU's axes lie in the body frame (default `flu`, ROS REP 103; `frd` for
    /// automotive/aerospace/PX4 IMUs; or e.g. `y,-x,z`).
    #[serde(default, skip_serializing_if = "ImuAxes::is_identity")]
    pub imu_axes: ImuAxes,
}

/// One start/goal pair and the expert paths drawn for it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteEntry {
    /// Route name (names its files).
    pub name: String,
    /// Start [x, y] in the site CRS.
    pub from: [f64; 2],
    /// Goal [x, y] in the site CRS.
    pub to: [f64; 2],
    /// Expert paths (GeoJSON LineString in the site CRS).
    #[serde(default)]
    pub experts: Vec<PathBuf>,
}

/// One platform of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunPlatform {
    /// Platform name (names its folders).
    pub name: String,
    /// The platform config.
    pub config: PathBuf,
    /// Its recordings (`[[platform.recording]]`).
    #[serde(default, rename = "recording")]
    pub recordings: Vec<RecordingEntry>,
    /// Its routes (`[[platform.route]]`).
    #[serde(default, rename = "route")]
    pub routes: Vec<RouteEntry>,
    /// Simulator ground truth (expected raw features per class), if the data is simulated.
    #[serde(default)]
    pub truth: Option<PathBuf>,
}

/// A run config: a site, its platforms, their recordings, routes and expert paths.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// site.toml.
    pub site: PathBuf,
    /// Output folder (one sub-folder per platform and the report).
    pub output: PathBuf,
    /// Where cost tables go, default "cost_tables".
    #[serde(default = "default_cost_tables")]
    pub cost_tables: PathBuf,
    /// The method every platform's table is built by, overriding the platform configs'.
    #[serde(default)]
    pub method: Option<super::Method>,
    /// The platforms (`[[platform]]`).
    #[serde(rename = "platform")]
    pub platforms: Vec<RunPlatform>,
    /// Folder of the run config; paths in it are relative to it. Not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl RunConfig {
    /// Where a run writes: the output folder and the cost-table folder (`out` and
    /// `out/cost_tables` when given, else the config's `output` and `cost_tables`).
    pub(crate) fn output_dirs(&self, out: Option<&Path>) -> (PathBuf, PathBuf) {
        match out {
            Some(o) => (o.to_path_buf(), o.join("cost_tables")),
            None => (self.resolve(&self.output), self.resolve(&self.cost_tables)),
        }
    }

    /// Reads and validates a run config (file existence included).
    pub fn load(path: &Path) -> Result<Self> {
        let mut cfg: Self = read_toml(path)?;
        cfg.base_dir = parent_of(path);
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Reads a run config together with its site config and every platform config it names,
    /// each checked.
    pub(crate) fn load_with_configs(path: &Path) -> Result<(Self, super::SiteConfig)> {
        let run = Self::load(path)?;
        let site = super::SiteConfig::load(&run.resolve(&run.site))?;
        for p in &run.platforms {
            super::PlatformConfig::load(&run.resolve(&p.config))?;
        }
        Ok((run, site))
    }

    /// Resolves a path of the config against its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        resolve(&self.base_dir, p)
    }

    /// Checks names are unique and the referenced config files exist.
    ///
    /// Long: one check per kind of entry (names, files, recordings, experts, segments), each with its message naming the key; splitting would scatter the list of what a run config must hold.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        if self.platforms.is_empty() {
            c.fail("platform: at least one [[platform]] is needed".into());
        }
        let site = self.resolve(&self.site);
        if !site.is_file() {
            c.fail(format!(
                "site = {:?}: no such file ({})",
                self.site,
                site.display()
            ));
        }
        // Platform and route names become folder and file names.
        let file_safe = |n: &str| {
            !n.is_empty()
                && !n.starts_with('.')
                && n.chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
        };
        let mut names = std::collections::BTreeSet::new();
        for (i, p) in self.platforms.iter().enumerate() {
            if !names.insert(&p.name) {
                c.fail(format!("platform[{i}].name = {:?}: duplicate", p.name));
            }
            if !file_safe(&p.name) || p.name == "cost_tables" {
                c.fail(format!(
                    "platform[{i}].name = {:?}: must be letters, digits, '-', '_' or '.' (not \
                     leading) and not \"cost_tables\": it names the platform's output folder",
                    p.name
                ));
            }
            let pc = self.resolve(&p.config);
            if !pc.is_file() {
                c.fail(format!(
                    "platform[{i}].config = {:?}: no such file ({})",
                    p.config,
                    pc.display()
                ));
            }
            let mut rec_names = std::collections::BTreeSet::new();
            for (j, r) in p.recordings.iter().enumerate() {
                if !rec_names.insert(&r.name) {
                    c.fail(format!(
                        "platform[{i}].recording[{j}].name = {:?}: duplicate",
                        r.name
                    ));
                }
                for canonical in r.columns.keys() {
                    if let Some(m) = unknown_column(canonical) {
                        c.fail(format!("platform[{i}].recording[{j}].columns: {m}"));
                    }
                }
                let topics =
                    r.gnss_topic.is_some() || r.imu_topic.is_some() || r.velocity_topic.is_some();
                match (&r.bag, &r.gnss, &r.imu) {
                    (Some(_), None, None) => {}
                    (None, Some(_), Some(_)) if !topics => {}
                    (None, Some(_), Some(_)) => c.fail(format!(
                        "platform[{i}].recording[{j}]: gnss_topic, imu_topic and velocity_topic \
                         choose topics of a `bag`; this recording has gnss and imu files"
                    )),
                    (Some(_), _, _) => c.fail(format!(
                        "platform[{i}].recording[{j}]: give either a `bag` or the `gnss` and \
                         `imu` files, not both"
                    )),
                    (None, _, _) => c.fail(format!(
                        "platform[{i}].recording[{j}]: needs a `bag`, or both a `gnss` and an \
                         `imu` file"
                    )),
                }
            }
            let mut route_names = std::collections::BTreeSet::new();
            for (j, r) in p.routes.iter().enumerate() {
                if !route_names.insert(&r.name) {
                    c.fail(format!(
                        "platform[{i}].route[{j}].name = {:?}: duplicate (route names name the \
                         route's files, so a second one would overwrite the first)",
                        r.name
                    ));
                }
                if !file_safe(&r.name) {
                    c.fail(format!(
                        "platform[{i}].route[{j}].name = {:?}: must be letters, digits, '-', '_' \
                         or '.' (not leading): it names the route's files",
                        r.name
                    ));
                }
                if r.from.iter().chain(r.to.iter()).any(|v| !v.is_finite()) {
                    c.fail(format!(
                        "platform[{i}].route[{j}]: from/to must be finite coordinates"
                    ));
                }
            }
        }
        c.finish()
    }
}

fn default_cost_tables() -> PathBuf {
    PathBuf::from("cost_tables")
}
