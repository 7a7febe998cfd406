//! `locomap ingest`: a ROS bag's GNSS and IMU topics to the canonical Parquet recordings. With
//! no topic flags it lists the bag's topics and reads the only NavSatFix / Imu topic.

use super::Global;
use locomap::Error;
use locomap::config::PlatformConfig;
use locomap::ops::ingest::ingest;
use locomap::recording::bag::{Bag, BagTopics};
use std::path::PathBuf;

/// Flags of `locomap ingest`.
#[derive(clap::Args)]
pub struct Args {
    /// A ROS 1 bag (.bag), an MCAP (.mcap) or rosbag2 SQLite (.db3) file, or a ROS 2 bag folder
    /// (with metadata.yaml), e.g. --bag drive_2024-05-03/.
    #[arg(long)]
    bag: PathBuf,
    /// The sensor_msgs/NavSatFix topic, e.g. --gnss-topic /fix (default: the only one).
    #[arg(long)]
    gnss_topic: Option<String>,
    /// The sensor_msgs/Imu topic, e.g. --imu-topic /imu/data (default: the only one).
    #[arg(long)]
    imu_topic: Option<String>,
    /// The receiver's velocity topic (geometry_msgs/TwistWithCovarianceStamped or TwistStamped),
    /// e.g. --velocity-topic /fix_velocity (default: the only one, if any), written as speed_mps.
    #[arg(long)]
    velocity_topic: Option<String>,
    /// Platform config whose window.gap_periods and SAL band apply (the method's defaults
    /// without it), e.g. --platform platforms/tracked.toml.
    #[arg(long)]
    platform: Option<PathBuf>,
    /// Only list the bag's topics (types and message counts); write nothing.
    #[arg(long)]
    list: bool,
    /// How the IMU's axes lie in the body frame: `flu` (ROS REP 103: x forward, y left, z up),
    /// `frd` (automotive, aerospace, PX4: x forward, y right, z down), or the sensor axis of body
    /// x, y, z with signs, e.g. `y,-x,z`.
    #[arg(long, default_value = "flu", allow_hyphen_values = true)]
    imu_axes: locomap::config::ImuAxes,
    /// Output folder for gnss.parquet and imu.parquet, e.g. --out recordings/tracked/day1.
    #[arg(long, required_unless_present = "list")]
    out: Option<PathBuf>,
}

/// Lists the topics, reads the chosen ones, writes the two recordings and says what it did.
///
/// Long: the topic listing, the flag-to-field mapping and the printed report of one command in the order the user reads them; the reading is `recording::bag`'s.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let platform = match &a.platform {
        Some(p) => PlatformConfig::effective(p, None)?,
        None => PlatformConfig::generic(),
    };
    let bag = Bag::open(&a.bag)?;
    if !g.quiet || a.list {
        let topics = bag.topics()?;
        println!(
            "{}: {} ({} file{})",
            a.bag.display(),
            bag.storage.name(),
            bag.files.len(),
            if bag.files.len() == 1 { "" } else { "s" }
        );
        let width = topics
            .iter()
            .map(|t| t.name.len())
            .max()
            .unwrap_or(5)
            .max(5);
        println!("  {:width$}  {:>9}  type", "topic", "messages");
        for t in &topics {
            println!("  {:width$}  {:>9}  {}", t.name, t.count, t.msg_type);
        }
    }
    let Some(out) = a.out.as_deref().filter(|_| !a.list) else {
        return Ok(());
    };
    let topics = BagTopics {
        gnss: a.gnss_topic,
        imu: a.imu_topic,
        velocity: a.velocity_topic,
    };
    let done = ingest(
        &a.bag,
        &topics,
        a.imu_axes,
        platform.window.gap_periods,
        out,
    )?;
    let s = &done.streams;
    let r = &s.report;
    for w in &r.warnings {
        eprintln!("locomap: warning: {w}");
    }
    if let Err(e) = locomap::pipeline::check_imu_rate(&s.imu, &platform) {
        eprintln!("locomap: warning: {e} (the recording is written; runs will refuse it)");
    }
    if !g.quiet {
        for (role, topic, ty) in &r.topics {
            println!("  {role}: {topic} ({ty})");
        }
        println!(
            "{}: {} fixes ({} without a fix and {} without a finite position dropped, {} \
             repeated times){}",
            done.gnss.display(),
            s.gnss.t.len(),
            r.fixes_without_fix,
            r.fixes_not_finite,
            s.gnss.stats.duplicate_times,
            if s.gnss.speed_mps.is_some() {
                ", with the receiver's speed_mps"
            } else {
                ""
            }
        );
        println!(
            "{}: {} IMU messages at {:.1} Hz ({} repeated times, {} gaps){}",
            done.imu.display(),
            s.imu.t.len(),
            1.0 / s.imu.stats.period_s,
            s.imu.stats.duplicate_times,
            s.imu.stats.gaps.len(),
            if s.imu.roll.is_some() {
                ", with roll from the orientation"
            } else {
                ""
            }
        );
        println!(
            "Use them in a run config:\n  [[platform.recording]]\n  name = \"...\"\n  gnss = \
             {:?}\n  imu = {:?}\nor name the bag itself: bag = {:?}",
            done.gnss.display().to_string(),
            done.imu.display().to_string(),
            a.bag.display().to_string()
        );
    }
    Ok(())
}
