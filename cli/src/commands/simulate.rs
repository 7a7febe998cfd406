//! `locomap simulate`: write the simulated demo world.

use super::Global;
use locomap::Error;
use locomap_sim::WorldSummary;
use std::path::{Path, PathBuf};

/// Flags of `locomap simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created if missing; existing files are replaced atomically).
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random choice; the same seed gives byte-identical files.
    #[arg(long, default_value_t = 42)]
    seed: u64,
    /// Skip the full-length Parquet recordings (rasters, samples, truth and experts only).
    #[arg(long)]
    no_recordings: bool,
    /// GNSS position noise: `correlated` (RTK-like, AR(1) τ = 3 s, the demo's) or `white`
    /// (σ = 2 cm per fix, which inflates a path-length velocity).
    #[arg(long, value_enum, default_value = "correlated")]
    gnss_noise: NoiseArg,
    /// Instead of the world: drive this route file (e.g. from `locomap survey`; its
    /// LineStrings in order, in the site's CRS) with --platform and write only that recording
    /// into --out: <name>_gnss.parquet, <name>_imu.parquet, <name>_interventions.csv,
    /// <name>_attempts.csv.
    #[arg(long, requires = "platform")]
    drive: Option<PathBuf>,
    /// The simulated platform that drives --drive (tracked, wheeled, legged, ackermann).
    #[arg(long, requires = "drive")]
    platform: Option<String>,
    /// Name of the recording --drive writes.
    #[arg(long, default_value = "survey1", requires = "drive")]
    name: String,
}

/// `--gnss-noise`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum NoiseArg {
    Correlated,
    White,
}

/// Writes the world and prints what it holds.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    let opts = locomap_sim::SimOptions {
        seed: a.seed,
        full_recordings: !a.no_recordings,
        gnss_noise: match a.gnss_noise {
            NoiseArg::Correlated => locomap_sim::GnssNoise::Correlated,
            NoiseArg::White => locomap_sim::GnssNoise::White,
        },
    };
    if let (Some(route), Some(platform)) = (&a.drive, &a.platform) {
        let job = locomap_sim::DriveJob {
            platform: platform.clone(),
            route: route.clone(),
            name: a.name.clone(),
            dir: a.out.clone(),
        };
        for r in locomap_sim::drive_routes(&opts, &[job])? {
            if !g.quiet {
                print_recording(&r);
            }
        }
        return Ok(());
    }
    let s = locomap_sim::simulate_with(&a.out, &opts)?;
    if !g.quiet {
        print_world(&a.out, &s);
    }
    Ok(())
}

/// The world's site statistics and one line per recording.
pub fn print_world(out: &Path, s: &WorldSummary) {
    println!("world written to {}", out.display());
    println!(
        "  site: {} x {} cells of {} m, EPSG:{}, mean slope {:.1} deg, {:.0} % steeper than 15 deg, max {:.1} deg",
        s.grid.cols,
        s.grid.rows,
        s.grid.cell_m,
        s.grid.epsg,
        s.mean_slope_deg,
        100.0 * s.share_steeper_15,
        s.max_slope_deg
    );
    let shares: Vec<String> = s
        .land_cover_share
        .iter()
        .map(|(a, f)| format!("{a} {:.1}%", 100.0 * f))
        .collect();
    println!("  land cover: {}", shares.join(", "));
    for r in &s.recordings {
        print_recording(r);
    }
}

/// One line per recording.
pub fn print_recording(r: &locomap_sim::RecordingSummary) {
    println!(
        "  {:<10} {}: {:>6.0} m in {:>5.0} s, {} GNSS / {} IMU rows, {} interventions, {} attempts, {} backtracks{}",
        r.platform,
        r.route,
        r.length_m,
        r.duration_s,
        r.gnss_rows,
        r.imu_rows,
        r.interventions,
        r.attempts,
        r.backtracks,
        if r.cut_short { ", cut short" } else { "" }
    );
}
