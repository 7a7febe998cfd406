//! `locomap features`: locomotion features of one recording, one row per grid time.

use super::Global;
use locomap::Error;
use locomap::config::{AngleUnit, TimeUnit};
use locomap::ops::features::{FeaturesJob, features};
use locomap::pipeline::Streams;
use locomap::recording::ReadOptions;
use locomap::recording::bag::BagTopics;
use std::path::PathBuf;

/// Flags of `locomap features`.
#[derive(clap::Args)]
pub struct Args {
    /// GNSS file (CSV or Parquet): t, lat, lon, alt [, speed_mps].
    #[arg(
        long,
        required_unless_present = "bag",
        conflicts_with = "bag",
        requires = "imu"
    )]
    gnss: Option<PathBuf>,
    /// IMU file (CSV or Parquet): t, gx, gy, gz, ax, ay, az [, roll].
    #[arg(
        long,
        required_unless_present = "bag",
        conflicts_with = "bag",
        requires = "gnss"
    )]
    imu: Option<PathBuf>,
    /// A ROS bag instead of --gnss/--imu (ROS 1 .bag, .mcap, .db3 or a ROS 2 bag folder), e.g.
    /// --bag tests/fixtures/bags/drive.bag.
    #[arg(long)]
    bag: Option<PathBuf>,
    /// The bag's sensor_msgs/NavSatFix topic, e.g. --gnss-topic /fix (default: the only one).
    #[arg(long, requires = "bag")]
    gnss_topic: Option<String>,
    /// The bag's sensor_msgs/Imu topic, e.g. --imu-topic /imu/data (default: the only one).
    #[arg(long, requires = "bag")]
    imu_topic: Option<String>,
    /// The bag's velocity topic, TwistWithCovarianceStamped or TwistStamped, e.g.
    /// --velocity-topic /vel (default: the only one, if any).
    #[arg(long, requires = "bag")]
    velocity_topic: Option<String>,
    /// Operator interventions (CSV or Parquet: t_start, t_end [, reason]).
    #[arg(long)]
    interventions: Option<PathBuf>,
    /// Platform config (window, features, GMM); the method's defaults without it.
    #[arg(long)]
    platform: Option<PathBuf>,
    /// Site config: positions in its CRS. Without it: UTM of the first fix's zone.
    #[arg(long)]
    site: Option<PathBuf>,
    /// Unit of the time columns.
    #[arg(long, value_enum, default_value = "s")]
    time_unit: TimeUnitArg,
    /// Unit of the gyro (and roll) columns.
    #[arg(long, value_enum, default_value = "rad")]
    gyro_unit: GyroUnitArg,
    /// How the IMU's axes lie in the body frame: `flu` (ROS REP 103: x forward, y left, z up),
    /// `frd` (automotive, aerospace, PX4: x forward, y right, z down), or the sensor axis of body
    /// x, y, z with signs, e.g. `y,-x,z`.
    #[arg(long, default_value = "flu", allow_hyphen_values = true)]
    imu_axes: locomap::config::ImuAxes,
    /// A column with another name: CANONICAL=NAME, e.g. --column t=time --column gx=wx.
    #[arg(long = "column", value_name = "CANONICAL=NAME")]
    columns: Vec<String>,
    /// Refuse (exit 3) when reading the recording is expected to need more memory than this,
    /// e.g. 8G or 500M (default: the memory available).
    #[arg(long, value_parser = super::parse_memory)]
    max_memory: Option<u64>,
    /// Output samples (.csv or .parquet).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum TimeUnitArg {
    S,
    Ns,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum GyroUnitArg {
    Rad,
    Deg,
}

/// Extracts, cleans and writes the samples, then prints what was read and kept.
///
/// Long: maps every flag to its field of the library's options in one place (the CLI seam), then prints the counts; no computation of its own.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let mut options = ReadOptions {
        time_unit: match a.time_unit {
            TimeUnitArg::S => TimeUnit::S,
            TimeUnitArg::Ns => TimeUnit::Ns,
        },
        gyro_unit: match a.gyro_unit {
            GyroUnitArg::Rad => AngleUnit::Rad,
            GyroUnitArg::Deg => AngleUnit::Deg,
        },
        imu_axes: a.imu_axes,
        ..Default::default()
    };
    for c in &a.columns {
        let Some((canonical, name)) = c.split_once('=') else {
            return Err(Error::Flag {
                flag: "--column".into(),
                message: format!("`{c}`: expected CANONICAL=NAME, e.g. t=time"),
            });
        };
        if let Some(message) = locomap::recording::unknown_column(canonical.trim()) {
            return Err(Error::Flag {
                flag: "--column".into(),
                message: format!("`{c}`: {message}"),
            });
        }
        options
            .columns
            .insert(canonical.trim().into(), name.trim().into());
    }
    let spinner = crate::progress::spinner(g.quiet, "features");
    let streams = match (&a.bag, &a.gnss, &a.imu) {
        (Some(path), _, _) => Streams::Bag {
            path,
            topics: BagTopics {
                gnss: a.gnss_topic.clone(),
                imu: a.imu_topic.clone(),
                velocity: a.velocity_topic.clone(),
            },
        },
        (None, Some(gnss), Some(imu)) => Streams::Tables { gnss, imu },
        _ => {
            return Err(Error::Flag {
                flag: "--gnss/--imu".into(),
                message: "give --gnss and --imu, or --bag".into(),
            });
        }
    };
    let rec = features(
        FeaturesJob {
            streams,
            interventions: a.interventions.as_deref(),
            platform: a.platform.as_deref(),
            site: a.site.as_deref(),
            options,
            out: &a.out,
            max_memory: a.max_memory,
        },
        &|step| spinner.set_message(step.to_string()),
    )?;
    spinner.finish_and_clear();
    for w in rec.bag.iter().flat_map(|b| &b.warnings) {
        eprintln!("locomap: warning: {w}");
    }
    if !g.quiet {
        println!(
            "{}: {} (EPSG:{}; GNSS {} rows, {} repeated times, {} gaps; IMU {} rows, {} repeated times, {} gaps; {} interventions)",
            a.out.display(),
            locomap::pipeline::summary_line(&rec.samples),
            rec.epsg,
            rec.gnss.rows,
            rec.gnss.duplicate_times,
            rec.gnss.gaps.len(),
            rec.imu.rows,
            rec.imu.duplicate_times,
            rec.imu.gaps.len(),
            rec.interventions
        );
    }
    Ok(())
}
