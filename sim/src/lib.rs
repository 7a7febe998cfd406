//! The embedded demo world: `locomap simulate --out DIR --seed N` writes a simulated alpine
//! site, four simulated platforms' recordings, expert paths and ground truth, deterministically.
//!
//! See `docs/demo.md` for how the world is built and why it is a fair test of the method.

#![warn(missing_docs)]

mod drive;
mod experts;
mod grid_search;
mod layout;
mod noise;
mod platforms;
mod sensors;
mod site;
pub mod survey_loop;
mod truth;
mod ways;
mod write;
mod write_site;

use locomap::error::{Error, Result};
use locomap::io::geotiff::GridSpec;
use locomap::terrain::horn_gradient;
use locomap::terrain::slope::Gradient;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::path::Path;

pub use write::{expected_files, write_world};
pub use write_site::DEMO_SITE;

/// Standard normal draw shared by the synthesisers.
pub(crate) fn sensors_gauss(rng: &mut Xoshiro256PlusPlus) -> f64 {
    use rand_distr::Distribution;
    rand_distr::StandardNormal.sample(rng)
}

/// Latitude of the simulated site's centre (WGS84): the Seetal Alps, like the paper's test area.
pub const CENTRE_LAT: f64 = 47.1;
/// Longitude of the simulated site's centre (WGS84).
pub const CENTRE_LON: f64 = 14.6;
/// UTM 33N.
pub const EPSG: u32 = 32633;

/// What `simulate` produced, for the summary line and the tests.
#[derive(Debug, Clone)]
pub struct WorldSummary {
    /// The site's grid.
    pub grid: GridSpec,
    /// Mean Horn slope over the site [deg].
    pub mean_slope_deg: f64,
    /// Share of cells steeper than 15° (fraction).
    pub share_steeper_15: f64,
    /// Steepest cell [deg].
    pub max_slope_deg: f64,
    /// Share of the site per land cover (abbreviation, fraction).
    pub land_cover_share: Vec<(String, f64)>,
    /// One entry per recording written.
    pub recordings: Vec<RecordingSummary>,
}

/// One recording's key numbers.
#[derive(Debug, Clone)]
pub struct RecordingSummary {
    /// Platform name.
    pub platform: String,
    /// Route name.
    pub route: String,
    /// Distance driven [m].
    pub length_m: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// GNSS fixes written.
    pub gnss_rows: usize,
    /// IMU rows written.
    pub imu_rows: usize,
    /// Operator interventions recorded.
    pub interventions: usize,
    /// "Attempted but not traversable" marks recorded.
    pub attempts: usize,
    /// Times the platform backed off an impassable stretch and re-planned.
    pub backtracks: usize,
    /// Whether the drive ended before reaching its goal.
    pub cut_short: bool,
}

/// The grid of the demo site: 1000 × 1000 cells of 2 m centred on (47.1° N, 14.6° E) in UTM 33N.
pub fn demo_grid() -> Result<GridSpec> {
    let (x, y) = locomap::geo_crs::wgs84_to(EPSG, &[(CENTRE_LON, CENTRE_LAT)])
        .map_err(|e| Error::Invalid(format!("PROJ could not place the demo site: {e}")))?[0];
    let half = site::SIZE as f64 * site::CELL_M / 2.0;
    Ok(GridSpec {
        min_x: ((x - half) / 10.0).round() * 10.0,
        max_y: ((y + half) / 10.0).round() * 10.0,
        cell_m: site::CELL_M,
        cols: site::SIZE,
        rows: site::SIZE,
        epsg: EPSG,
    })
}

/// How the simulated GNSS position noise behaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GnssNoise {
    /// RTK-like noise correlated in time: AR(1), τ = 3 s, σ = 2 cm (the demo's).
    #[default]
    Correlated,
    /// White noise, σ = 2 cm per fix: what inflates a path-length velocity (+7 % at 1.5 m/s).
    White,
}

/// What to simulate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Seed of every random choice.
    pub seed: u64,
    /// Also write the full-length Parquet recordings.
    pub full_recordings: bool,
    /// The GNSS noise model.
    pub gnss_noise: GnssNoise,
}

/// Builds the world for `seed` and writes it under `out` (see `write::write_world` for the layout).
pub fn simulate(out: &Path, seed: u64, full_recordings: bool) -> Result<WorldSummary> {
    simulate_with(
        out,
        &SimOptions {
            seed,
            full_recordings,
            gnss_noise: GnssNoise::Correlated,
        },
    )
}

/// [`simulate`] with every option.
pub fn simulate_with(out: &Path, opts: &SimOptions) -> Result<WorldSummary> {
    let seed = opts.seed;
    let grid = demo_grid()?;
    let site = site::build(seed, grid);
    let grad = horn_gradient(&site.dem, grid.cols, grid.rows, grid.cell_m, None);
    let routes = planned_routes(&site, &grad);
    let behaviours = platforms::all();
    let drives: Vec<Vec<drive::Drive>> = behaviours
        .par_iter()
        .enumerate()
        .map(|(pi, b)| {
            routes
                .iter()
                .enumerate()
                .map(|(ri, wps)| {
                    let mut rng = Xoshiro256PlusPlus::seed_from_u64(noise::mix64(
                        seed ^ ((pi as u64) << 16) ^ ri as u64,
                    ));
                    let t0 = 1_690_000_000.0 + 86_400.0 * pi as f64 + 7_200.0 * ri as f64;
                    drive::drive(&site, &grad, b, wps, t0, &mut rng)
                })
                .collect()
        })
        .collect();
    write_world(out, opts, &site, &grad, &behaviours, &routes, &drives)
}

/// A route for a simulated platform to drive (see [`drive_routes`]).
#[derive(Debug, Clone)]
pub struct DriveJob {
    /// The simulated platform (tracked, wheeled, legged, ackermann).
    pub platform: String,
    /// The route file: LineStrings in order, in the site's CRS (as `locomap survey` writes).
    pub route: std::path::PathBuf,
    /// Name of the recording.
    pub name: String,
    /// Folder the recording is written into.
    pub dir: std::path::PathBuf,
}

/// Drives every job's platform along its route on the world of `opts.seed` (built once;
/// drives in parallel) and writes each recording (see [`drive::drive_legs`] for how the
/// operator drives a route, [`write::write_drive`] for the files).
pub fn drive_routes(opts: &SimOptions, jobs: &[DriveJob]) -> Result<Vec<RecordingSummary>> {
    let grid = demo_grid()?;
    let behaviours = platforms::all();
    let mut work = Vec::new();
    for j in jobs {
        let Some(pi) = behaviours.iter().position(|b| b.name == j.platform) else {
            return Err(Error::Option {
                field: "platform",
                message: format!(
                    "`{}` is not a simulated platform (have: {})",
                    j.platform,
                    behaviours
                        .iter()
                        .map(|b| b.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        };
        let lines = locomap::io::vector::read_paths_on(&j.route, &grid)?;
        let min_y = grid.max_y - grid.rows as f64 * grid.cell_m;
        let legs: Vec<Vec<(f64, f64)>> = lines
            .iter()
            .map(|l| {
                l.points
                    .iter()
                    .map(|&(x, y)| (x - grid.min_x, y - min_y))
                    .collect()
            })
            .collect();
        work.push((pi, legs, j));
    }
    let site = site::build(opts.seed, grid);
    let grad = horn_gradient(&site.dem, grid.cols, grid.rows, grid.cell_m, None);
    work.par_iter()
        .map(|(pi, legs, j)| {
            let pi = *pi;
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(noise::mix64(
                opts.seed ^ ((pi as u64) << 16) ^ 0x5E_u64,
            ));
            let t0 = 1_690_000_000.0 + 86_400.0 * pi as f64 + 30_000.0;
            let d = drive::drive_legs(&site, &grad, &behaviours[pi], legs, t0, &mut rng);
            write::write_drive(&j.dir, opts, &site, (pi, 2), &j.name, &behaviours[pi], &d)
        })
        .collect()
}

/// The length [m] of a way the simulated `platform` can drive from `from` to `to` (site CRS)
/// on the world of `seed`, by its true limits ([`drive::detour_route`], as its operator
/// detours), or `None` when it has none. For tests only: locomap never reads the truth.
pub fn truth_route_m(
    seed: u64,
    platform: &str,
    from: (f64, f64),
    to: (f64, f64),
) -> Result<Option<f64>> {
    let grid = demo_grid()?;
    let b = platforms::all()
        .into_iter()
        .find(|b| b.name == platform)
        .ok_or_else(|| Error::Invalid(format!("{platform}: not a simulated platform")))?;
    let site = site::build(seed, grid);
    let grad = horn_gradient(&site.dem, grid.cols, grid.rows, grid.cell_m, None);
    let min_y = grid.max_y - grid.rows as f64 * grid.cell_m;
    let local = |(x, y): (f64, f64)| (x - grid.min_x, y - min_y);
    let path = drive::detour_route(
        &site,
        &grad,
        local(from),
        local(to),
        &b,
        &Default::default(),
    );
    Ok(path.map(|p| 0.5 * (p.len().saturating_sub(1)) as f64))
}

/// The two planned recording routes (local metres), shared by all platforms like the paper's
/// Route 1 (forest, pasture, roads) and Route 2 (alpine: high vegetation, meadows, shrubs).
pub fn planned_routes(s: &site::Site, grad: &Gradient) -> Vec<Vec<(f64, f64)>> {
    use site::code::*;
    let p = s.places;
    let near =
        |class: u8, (u, v): (f64, f64)| find_near(s, grad, class, (u, v), 160.0).unwrap_or((u, v));
    let (vil, hut, alp) = (p.village, p.hut, p.alpine_pasture);
    let route1 = vec![
        near(RO, (vil.0, vil.1 - 260.0)),
        near(NF, (vil.0 + 230.0, vil.1 - 200.0)),
        near(NF, (vil.0 + 420.0, vil.1 - 60.0)),
        near(LV, (vil.0 + 300.0, vil.1 + 120.0)),
        near(NF, (vil.0 + 520.0, vil.1 + 180.0)),
        near(RO, (hut.0 - 150.0, hut.1 - 40.0)),
        near(LV, (vil.0 + 260.0, vil.1 + 420.0)),
        near(NF, (vil.0 + 120.0, vil.1 + 250.0)),
        near(RO, (vil.0, vil.1 + 120.0)),
        near(RO, (vil.0, vil.1 - 200.0)),
    ];
    let route2 = vec![
        near(DR, (alp.0 - 40.0, alp.1 - 10.0)),
        near(HV, (hut.0 + 160.0, hut.1 + 90.0)),
        near(AM, (alp.0 - 120.0, alp.1 - 80.0)),
        near(MV, (alp.0 + 60.0, alp.1 - 160.0)),
        near(DV, (alp.0 + 200.0, alp.1 - 40.0)),
        near(SL, (alp.0 + 150.0, alp.1 + 150.0)),
        near(AM, (alp.0 + 40.0, alp.1 + 260.0)),
        near(HV, (alp.0 - 160.0, alp.1 + 150.0)),
        near(P, (alp.0 + 100.0, alp.1 + 60.0)),
        near(DR, (alp.0 - 40.0, alp.1 - 10.0)),
    ];
    vec![route1, route2]
}

/// Steepest ground [deg] a planner puts a waypoint on: never on an embankment or a crag.
pub const MAX_WAYPOINT_SLOPE_DEG: f32 = 20.0;

/// The cell of `class` nearest to `at` within `radius` metres whose slope is at most
/// [`MAX_WAYPOINT_SLOPE_DEG`] (ties broken by index).
pub fn find_near(
    s: &site::Site,
    grad: &Gradient,
    class: u8,
    at: (f64, f64),
    radius: f64,
) -> Option<(f64, f64)> {
    let mut best: Option<(f64, usize)> = None;
    let r = (radius / site::CELL_M) as i64;
    let c0 = drive::cell_index(s, at.0.clamp(1.0, 1999.0), at.1.clamp(1.0, 1999.0))?;
    let (cc, rr) = ((c0 % s.grid.cols) as i64, (c0 / s.grid.cols) as i64);
    for dr in -r..=r {
        for dc in -r..=r {
            let (c, rw) = (cc + dc, rr + dr);
            if c < 0 || rw < 0 || c >= s.grid.cols as i64 || rw >= s.grid.rows as i64 {
                continue;
            }
            let i = rw as usize * s.grid.cols + c as usize;
            if s.land_cover[i] != class || grad.slope_deg(i) > MAX_WAYPOINT_SLOPE_DEG {
                continue;
            }
            let d = (dc * dc + dr * dr) as f64;
            if best.is_none_or(|(bd, bi)| d < bd || (d == bd && i < bi)) {
                best = Some((d, i));
            }
        }
    }
    best.map(|(_, i)| drive::cell_uv(s, i))
}
