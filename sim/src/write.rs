//! Writing the simulated world to disk: rasters + site.toml, recordings (Parquet in full, a
//! short CSV + Parquet sample), interventions, attempts, truth tables, expert paths, platform
//! configs, the demo run config and PNG previews. Every file is written atomically.

use super::drive::{Drive, cell_index};
use super::experts::{self, Bias};
use super::platforms::Behaviour;
use super::site::{self, Site, code};
use super::truth::{self, TruthRow};
use super::write_site::{DEMO_SITE, write_site};
use super::{RecordingSummary, WorldSummary};
use locomap::config::LegendEntry;
use locomap::error::{Error, Result};
use locomap::io::write_atomic;
use locomap::terrain::Gradient;
use polars::prelude::*;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The platform configs shipped with the demo (the repository's `platforms/*.toml`).
pub const PLATFORM_CONFIGS: [(&str, &str); 4] = [
    ("tracked", include_str!("../../platforms/tracked.toml")),
    ("wheeled", include_str!("../../platforms/wheeled.toml")),
    ("legged", include_str!("../../platforms/legged.toml")),
    ("ackermann", include_str!("../../platforms/ackermann.toml")),
];

fn round(v: f64, decimals: i32) -> f64 {
    let m = 10f64.powi(decimals);
    (v * m).round() / m
}

/// Writes a table of f64 columns as CSV with fixed decimals per column.
fn csv_f64(path: &Path, names: &[&str], decimals: &[usize], rows: &[Vec<f64>]) -> Result<()> {
    let mut s = String::with_capacity(rows.len() * 16 * names.len());
    s.push_str(&names.join(","));
    s.push('\n');
    for r in rows {
        for (k, v) in r.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(s, "{:.*}", decimals[k], v);
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Writes a table of f64 columns as Parquet (zstd).
fn parquet_f64(path: &Path, names: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let cols: Vec<Column> = names
        .iter()
        .enumerate()
        .map(|(k, n)| Column::new((*n).into(), rows.iter().map(|r| r[k]).collect::<Vec<f64>>()))
        .collect();
    let mut df = DataFrame::new(rows.len(), cols)
        .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    let pending = locomap::io::PendingFile::new(path)?;
    let f = std::fs::File::create(pending.path()).map_err(|e| Error::io(path, e))?;
    ParquetWriter::new(f)
        .with_compression(ParquetCompression::Zstd(None))
        .finish(&mut df)
        .map_err(|e| Error::Invalid(format!("{}: writing Parquet: {e}", path.display())))?;
    pending.commit()
}

const GNSS_COLS: [&str; 4] = ["t", "lat", "lon", "alt"];
const GNSS_DEC: [usize; 4] = [3, 9, 9, 3];
const IMU_COLS: [&str; 7] = ["t", "gx", "gy", "gz", "ax", "ay", "az"];
const IMU_DEC: [usize; 7] = [3, 6, 6, 6, 5, 5, 5];

fn rounded(rows: impl Iterator<Item = Vec<f64>>, dec: &[usize]) -> Vec<Vec<f64>> {
    rows.map(|r| {
        r.iter()
            .zip(dec)
            .map(|(v, d)| round(*v, *d as i32))
            .collect()
    })
    .collect()
}

/// A GeoJSON FeatureCollection with one LineString in `epsg` (legacy named CRS member, which
/// QGIS and GDAL read) and string properties.
pub fn geojson_line(epsg: u32, pts: &[(f64, f64)], props: &[(&str, String)]) -> String {
    let coords: Vec<String> = pts
        .iter()
        .map(|p| format!("[{:.2}, {:.2}]", p.0, p.1))
        .collect();
    let props: Vec<String> = props
        .iter()
        .map(|(k, v)| format!("{:?}: {}", k, serde_json::Value::String(v.clone())))
        .collect();
    format!(
        "{{\n  \"type\": \"FeatureCollection\",\n  \"crs\": {{\"type\": \"name\", \"properties\": {{\"name\": \"urn:ogc:def:crs:EPSG::{epsg}\"}}}},\n  \"features\": [\n    {{\n      \"type\": \"Feature\",\n      \"properties\": {{{}}},\n      \"geometry\": {{\"type\": \"LineString\", \"coordinates\": [{}]}}\n    }}\n  ]\n}}\n",
        props.join(", "),
        coords.join(", ")
    )
}

/// Writes everything under `out`.
pub fn write_world(
    out: &Path,
    opts: &super::SimOptions,
    site: &Site,
    grad: &Gradient,
    behaviours: &[Behaviour],
    routes: &[Vec<(f64, f64)>],
    drives: &[Vec<Drive>],
) -> Result<WorldSummary> {
    let seed = opts.seed;
    let legend = site::legend();
    write_site(out, seed, site, &legend)?;
    for (name, text) in PLATFORM_CONFIGS {
        write_atomic(
            &out.join("platforms").join(format!("{name}.toml")),
            text.as_bytes(),
        )?;
    }
    let w = World {
        out,
        seed,
        site,
        edges: locomap::config::paper::slope_edges_deg(),
        task_from: super::find_near(site, grad, code::RO, site.places.village, 100.0)
            .unwrap_or(site.places.village),
        task_to: super::find_near(site, grad, code::DR, site.places.alpine_pasture, 100.0)
            .unwrap_or(site.places.alpine_pasture),
        full_recordings: opts.full_recordings,
        white_gnss_noise: opts.gnss_noise == super::GnssNoise::White,
    };
    let traversable: Vec<(u8, &str)> = legend
        .iter()
        .filter(|l| !l.blocked)
        .map(|l| (l.code, l.abbr.as_str()))
        .collect();
    let per_platform: Vec<Result<Vec<RecordingSummary>>> = behaviours
        .par_iter()
        .zip(drives.par_iter())
        .enumerate()
        .map(|(pi, (b, ds))| w.write_platform(pi, b, ds, &traversable))
        .collect();
    let mut recordings = Vec::new();
    for r in per_platform {
        recordings.extend(r?);
    }
    w.write_planned_routes(routes)?;
    w.write_run_config(behaviours, routes)?;
    world_summary(out, site, grad, &legend, behaviours, drives, recordings)
}

/// Writes one drive as recording `name` into `dir`: `<name>_gnss.parquet`,
/// `<name>_imu.parquet`, `<name>_interventions.csv`, `<name>_attempts.csv`. `(pi, ri)`, the
/// platform's index and a recording number, seed its sensor noise (distinct from the world's
/// own recordings' when ri ≥ 2).
pub fn write_drive(
    dir: &Path,
    opts: &super::SimOptions,
    site: &Site,
    (pi, ri): (usize, usize),
    name: &str,
    b: &Behaviour,
    d: &Drive,
) -> Result<RecordingSummary> {
    let w = World {
        out: dir,
        seed: opts.seed,
        site,
        edges: locomap::config::paper::slope_edges_deg(),
        task_from: site.places.village,
        task_to: site.places.alpine_pasture,
        full_recordings: true,
        white_gnss_noise: opts.gnss_noise == super::GnssNoise::White,
    };
    w.write_recording(dir, pi, ri, name, b, d)
}

/// What writing a platform's files needs: where, the seed, the site and the expert task.
struct World<'a> {
    out: &'a Path,
    seed: u64,
    site: &'a Site,
    edges: Vec<f64>,
    task_from: (f64, f64),
    task_to: (f64, f64),
    full_recordings: bool,
    white_gnss_noise: bool,
}

impl World<'_> {
    /// Site-CRS coordinates of local metres (u east, v north of the south-west corner).
    fn to_xy(&self, u: f64, v: f64) -> (f64, f64) {
        let grid = self.site.grid;
        let min_y = grid.max_y - grid.rows as f64 * grid.cell_m;
        (grid.min_x + u, min_y + v)
    }

    /// One platform's recordings, ground truth and expert paths.
    fn write_platform(
        &self,
        pi: usize,
        b: &Behaviour,
        ds: &[Drive],
        traversable: &[(u8, &str)],
    ) -> Result<Vec<RecordingSummary>> {
        let pdir = self.out.join("recordings").join(b.name);
        let mut summaries = Vec::new();
        for (ri, d) in ds.iter().enumerate() {
            summaries.push(self.write_recording(
                &pdir,
                pi,
                ri,
                &format!("route{}", ri + 1),
                b,
                d,
            )?);
        }
        let rows = truth::truth(
            b,
            traversable,
            &self.edges,
            [20.0, 35.0],
            self.seed ^ ((pi as u64 + 1) * 0x9E37),
        );
        write_truth(&pdir, &rows)?;
        self.write_experts(&pdir, pi, b, &rows)?;
        Ok(summaries)
    }

    /// One drive's GNSS and IMU streams, interventions and attempts (and, for the first drive,
    /// the committed two-minute sample).
    ///
    /// Long: one recording's files in the order they are drawn from its seeded generator.
    fn write_recording(
        &self,
        pdir: &Path,
        pi: usize,
        ri: usize,
        route: &str,
        b: &Behaviour,
        d: &Drive,
    ) -> Result<RecordingSummary> {
        let (out, seed, site, full_recordings) =
            (self.out, self.seed, self.site, self.full_recordings);
        let grid = site.grid;
        let to_xy = |u: f64, v: f64| self.to_xy(u, v);
        let height = |u: f64, v: f64| {
            cell_index(site, u, v)
                .map(|i| site.dem[i] as f64)
                .unwrap_or(0.0)
        };
        let route = route.to_string();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(super::noise::mix64(
            seed ^ 0xABCD ^ ((pi as u64) << 20) ^ ri as u64,
        ));
        let imu = super::sensors::imu(&d.states, b, &mut rng);
        let (fixes, _dropouts) =
            super::sensors::gnss(&d.states, height, self.white_gnss_noise, &mut rng);
        let xy: Vec<(f64, f64)> = fixes.iter().map(|f| to_xy(f[1], f[2])).collect();
        let ll = locomap::geo_crs::to_wgs84(grid.epsg, &xy).map_err(|e| Error::gdal(pdir, e))?;
        let mut gnss_rows: Vec<Vec<f64>> = fixes
            .iter()
            .zip(&ll)
            .map(|(f, p)| vec![f[0], p.1, p.0, f[3]])
            .collect();
        // Two exact duplicate rows, as loggers sometimes write them.
        for k in [gnss_rows.len() / 3, 2 * gnss_rows.len() / 3] {
            if k < gnss_rows.len() {
                let dup = gnss_rows[k].clone();
                gnss_rows.insert(k, dup);
            }
        }
        let gnss_rows = rounded(gnss_rows.into_iter(), &GNSS_DEC);
        let imu_rows = rounded(imu.iter().map(|r| r.to_vec()), &IMU_DEC);
        if full_recordings {
            parquet_f64(
                &pdir.join(format!("{route}_gnss.parquet")),
                &GNSS_COLS,
                &gnss_rows,
            )?;
            parquet_f64(
                &pdir.join(format!("{route}_imu.parquet")),
                &IMU_COLS,
                &imu_rows,
            )?;
        }
        let mut iv = String::from("t_start,t_end,reason\n");
        for i in &d.interventions {
            let _ = writeln!(iv, "{:.3},{:.3},{}", i.t_start, i.t_end, i.reason);
        }
        write_atomic(
            &pdir.join(format!("{route}_interventions.csv")),
            iv.as_bytes(),
        )?;
        let mut at = String::from("t,lat,lon,heading_deg,note\n");
        let axy: Vec<(f64, f64)> = d.attempts.iter().map(|a| to_xy(a.u, a.v)).collect();
        let all = locomap::geo_crs::to_wgs84(grid.epsg, &axy).map_err(|e| Error::gdal(pdir, e))?;
        for (a, p) in d.attempts.iter().zip(&all) {
            let _ = writeln!(
                at,
                "{:.3},{:.9},{:.9},{:.1},{}",
                a.t, p.1, p.0, a.heading_deg, a.note
            );
        }
        write_atomic(&pdir.join(format!("{route}_attempts.csv")), at.as_bytes())?;
        if pi == 0 && ri == 0 {
            // The committed sample: the first two minutes of the tracked platform's route 1.
            let sdir = out.join("recordings").join("sample");
            let t_end = d.states.first().map(|s| s.t + 120.0).unwrap_or(0.0);
            let g: Vec<Vec<f64>> = gnss_rows.iter().filter(|r| r[0] < t_end).cloned().collect();
            let m: Vec<Vec<f64>> = imu_rows.iter().filter(|r| r[0] < t_end).cloned().collect();
            csv_f64(&sdir.join("gnss.csv"), &GNSS_COLS, &GNSS_DEC, &g)?;
            csv_f64(&sdir.join("imu.csv"), &IMU_COLS, &IMU_DEC, &m)?;
            parquet_f64(&sdir.join("gnss.parquet"), &GNSS_COLS, &g)?;
            parquet_f64(&sdir.join("imu.parquet"), &IMU_COLS, &m)?;
        }
        let length_m: f64 = d
            .states
            .windows(2)
            .map(|w| (w[1].u - w[0].u).hypot(w[1].v - w[0].v))
            .sum();
        Ok(RecordingSummary {
            platform: b.name.to_string(),
            route,
            length_m,
            duration_s: d.states.last().map(|s| s.t).unwrap_or(0.0)
                - d.states.first().map(|s| s.t).unwrap_or(0.0),
            gnss_rows: gnss_rows.len(),
            imu_rows: imu_rows.len(),
            interventions: d.interventions.len(),
            attempts: d.attempts.len(),
            backtracks: d.backtracks,
            cut_short: d.cut_short,
        })
    }

    /// The three expert paths of the platform (GeoJSON in the site CRS).
    fn write_experts(
        &self,
        pdir: &Path,
        pi: usize,
        b: &Behaviour,
        rows: &[TruthRow],
    ) -> Result<()> {
        let (seed, site, grid) = (self.seed, self.site, self.site.grid);
        let to_xy = |u: f64, v: f64| self.to_xy(u, v);
        let cost = experts::provisional_costs(rows);
        for (ei, bias) in Bias::ALL.iter().enumerate() {
            let mut rng =
                Xoshiro256PlusPlus::seed_from_u64(seed ^ 0xE0 ^ ((pi as u64) << 12) ^ ei as u64);
            let Some(line) = experts::draw(
                site,
                &cost,
                &self.edges,
                *bias,
                self.task_from,
                self.task_to,
                &mut rng,
            ) else {
                return Err(Error::NoResult(format!(
                    "expert {} found no path for {}",
                    ei + 1,
                    b.name
                )));
            };
            let xy: Vec<(f64, f64)> = line.iter().map(|p| to_xy(p.0, p.1)).collect();
            let text = geojson_line(
                grid.epsg,
                &xy,
                &[
                    ("platform", b.name.to_string()),
                    ("expert", format!("{}", ei + 1)),
                    ("bias", bias.describe().to_string()),
                ],
            );
            write_atomic(
                &pdir
                    .join("experts")
                    .join(format!("expert_{}.geojson", ei + 1)),
                text.as_bytes(),
            )?;
        }
        Ok(())
    }

    /// `recordings/planned_route<k>.geojson`: the waypoints the drives followed.
    fn write_planned_routes(&self, routes: &[Vec<(f64, f64)>]) -> Result<()> {
        let (out, grid) = (self.out, self.site.grid);
        let to_xy = |u: f64, v: f64| self.to_xy(u, v);
        for (ri, wps) in routes.iter().enumerate() {
            let xy: Vec<(f64, f64)> = wps.iter().map(|p| to_xy(p.0, p.1)).collect();
            let text = geojson_line(
                grid.epsg,
                &xy,
                &[
                    ("route", format!("route{}", ri + 1)),
                    ("kind", "planned waypoints".into()),
                ],
            );
            write_atomic(
                &out.join("recordings")
                    .join(format!("planned_route{}.geojson", ri + 1)),
                text.as_bytes(),
            )?;
        }
        Ok(())
    }

    /// `demo.toml`: the run config tying the site, platforms, recordings and routes together.
    fn write_run_config(&self, behaviours: &[Behaviour], routes: &[Vec<(f64, f64)>]) -> Result<()> {
        let out = self.out;
        let (task_from, task_to) = (self.task_from, self.task_to);
        let to_xy = |u: f64, v: f64| self.to_xy(u, v);
        let (fx, fy) = to_xy(task_from.0, task_from.1);
        let (tx, ty) = to_xy(task_to.0, task_to.1);
        let mut run = String::from(
            "# The locomap demo: the simulated site and its four platforms (written by `locomap simulate`).\n",
        );
        let _ = writeln!(
            run,
            "site = \"rasters/{DEMO_SITE}/site.toml\"\noutput = \"out/demo\"\ncost_tables = \"cost_tables\"\n"
        );
        for b in behaviours {
            let _ = writeln!(
                run,
                "[[platform]]\nname = \"{0}\"\nconfig = \"platforms/{0}.toml\"\ntruth = \"recordings/{0}/truth.csv\"\n",
                b.name
            );
            for ri in 1..=routes.len() {
                let _ = writeln!(
                    run,
                    "[[platform.recording]]\nname = \"route{ri}\"\ngnss = \"recordings/{0}/route{ri}_gnss.parquet\"\nimu = \"recordings/{0}/route{ri}_imu.parquet\"\ninterventions = \"recordings/{0}/route{ri}_interventions.csv\"\nattempts = \"recordings/{0}/route{ri}_attempts.csv\"\n",
                    b.name
                );
            }
            let _ = writeln!(
                run,
                "[[platform.route]]\nname = \"village-to-alpine-pasture\"\nfrom = [{fx:.1}, {fy:.1}]\nto = [{tx:.1}, {ty:.1}]\nexperts = [{}]\n",
                (1..=3)
                    .map(|e| format!("\"recordings/{}/experts/expert_{e}.geojson\"", b.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        write_atomic(&out.join("demo.toml"), run.as_bytes())?;
        Ok(())
    }
}

/// `recordings/<platform>/truth.csv`: the simulator's expected raw features per class.
fn write_truth(pdir: &Path, rows: &[TruthRow]) -> Result<()> {
    let mut t =
        String::from("land_cover,slope_class,traversable,speed_mps,sal,stability,windows\n");
    for r in rows {
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{}",
            r.land_cover,
            r.slope_class,
            r.traversable,
            if r.traversable {
                format!("{:.4}", r.speed_mps)
            } else {
                String::new()
            },
            if r.traversable {
                format!("{:.4}", r.sal)
            } else {
                String::new()
            },
            if r.traversable {
                format!("{:.5}", r.stability)
            } else {
                String::new()
            },
            r.windows
        );
    }
    write_atomic(&pdir.join("truth.csv"), t.as_bytes())?;
    Ok(())
}

/// The site statistics and the preview figures (`previews/`), and the world's summary.
fn world_summary(
    out: &Path,
    site: &Site,
    grad: &Gradient,
    legend: &[LegendEntry],
    behaviours: &[Behaviour],
    drives: &[Vec<Drive>],
    recordings: Vec<RecordingSummary>,
) -> Result<WorldSummary> {
    let n = site.dem.len();
    let slopes: Vec<f64> = (0..n).map(|i| grad.slope_deg(i) as f64).collect();
    let mean_slope_deg = slopes.iter().sum::<f64>() / n as f64;
    let share_steeper_15 = slopes.iter().filter(|&&s| s > 15.0).count() as f64 / n as f64;
    let max_slope_deg = slopes.iter().cloned().fold(0.0, f64::max);
    let land_cover_share = legend
        .iter()
        .map(|l| {
            (
                l.abbr.clone(),
                site.land_cover.iter().filter(|&&c| c == l.code).count() as f64 / n as f64,
            )
        })
        .collect();
    let tracks: Vec<(String, Vec<(f64, f64)>)> = behaviours
        .iter()
        .zip(drives)
        .flat_map(|(b, ds)| {
            ds.iter().enumerate().map(move |(ri, d)| {
                (
                    format!("{} route{}", b.name, ri + 1),
                    d.states.iter().step_by(100).map(|s| (s.u, s.v)).collect(),
                )
            })
        })
        .collect();
    let rasters = locomap::report::preview::SiteRasters {
        grid: site.grid,
        dem: &site.dem,
        land_cover: &site.land_cover,
    };
    locomap::report::preview::site_previews(
        &out.join("previews"),
        &rasters,
        grad,
        legend,
        &tracks,
    )?;
    Ok(WorldSummary {
        grid: site.grid,
        mean_slope_deg,
        share_steeper_15,
        max_slope_deg,
        land_cover_share,
        recordings,
    })
}

/// Paths of the recordings a run config expects, to tell whether the world must be generated.
pub fn expected_files(root: &Path) -> Vec<PathBuf> {
    let mut v = vec![
        root.join("rasters").join(DEMO_SITE).join("dem.tif"),
        root.join("demo.toml"),
    ];
    for (name, _) in PLATFORM_CONFIGS {
        for r in 1..=2 {
            v.push(
                root.join("recordings")
                    .join(name)
                    .join(format!("route{r}_imu.parquet")),
            );
            v.push(
                root.join("recordings")
                    .join(name)
                    .join(format!("route{r}_gnss.parquet")),
            );
        }
    }
    v
}
