//! Driving a platform along a planned route: the operator's leg-by-leg routing, the platform's
//! speed response to land cover and slope, stops, spontaneous interventions, and failures at
//! terrain it cannot do (attempt marked, intervention, backtrack, re-plan, or give up).

use super::grid_search::astar;
use super::platforms::Behaviour;
use super::site::{CELL_M, Site, code};
use super::ways::{densify, smooth_line};
use locomap::terrain::Gradient;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// IMU rate of the simulation [Hz]; GNSS is sampled from it at 20 Hz.
pub const RATE_HZ: f64 = 100.0;
const DT: f64 = 1.0 / RATE_HZ;

/// The platform's true state at one 100 Hz tick.
#[derive(Debug, Clone, Copy)]
pub struct State {
    pub t: f64,
    /// Local metres (east, north) from the site's south-west corner.
    pub u: f64,
    pub v: f64,
    /// Direction of travel [deg clockwise from north].
    pub heading_deg: f64,
    pub speed_mps: f64,
    pub land_cover: u8,
    /// Terrain pitch (positive nose up) and roll (positive right side down) [rad].
    pub pitch: f64,
    pub roll: f64,
    /// Inside an operator intervention.
    pub intervention: bool,
}

/// An operator-intervention interval.
#[derive(Debug, Clone)]
pub struct Intervention {
    pub t_start: f64,
    pub t_end: f64,
    pub reason: &'static str,
}

/// An "attempted but not traversable" mark.
#[derive(Debug, Clone)]
pub struct Attempt {
    pub t: f64,
    pub u: f64,
    pub v: f64,
    pub heading_deg: f64,
    pub note: String,
}

/// One simulated drive.
pub struct Drive {
    pub states: Vec<State>,
    pub interventions: Vec<Intervention>,
    pub attempts: Vec<Attempt>,
    pub backtracks: usize,
    pub cut_short: bool,
}

/// Cell index of local point (u, v), if inside.
pub fn cell_index(site: &Site, u: f64, v: f64) -> Option<usize> {
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    let c = (u / CELL_M).floor();
    let r = rows as f64 - 1.0 - (v / CELL_M).floor();
    if c < 0.0 || r < 0.0 || c >= cols as f64 || r >= rows as f64 {
        None
    } else {
        Some(r as usize * cols + c as usize)
    }
}

/// Local coordinates of a cell centre.
pub fn cell_uv(site: &Site, i: usize) -> (f64, f64) {
    let (cols, rows) = (site.grid.cols, site.grid.rows);
    (
        ((i % cols) as f64 + 0.5) * CELL_M,
        ((rows - 1 - i / cols) as f64 + 0.5) * CELL_M,
    )
}

/// Whether a land cover is blocked on the simulated site.
pub fn blocked(lc: u8) -> bool {
    matches!(
        lc,
        code::RI | code::L | code::B | code::WR | code::S | code::C | code::F
    )
}

/// The operator's route between two points: avoids blocked land cover; with `platform` also
/// terrain the platform cannot do in any direction (after a failure), with a safety margin.
pub fn operator_route(
    site: &Site,
    grad: &Gradient,
    from: (f64, f64),
    to: (f64, f64),
    platform: Option<&Behaviour>,
) -> Option<Vec<(f64, f64)>> {
    // The operator first avoids ground steeper than 34°, and accepts up to 42° if there is no other way.
    match platform {
        Some(_) => route_with_limit(site, grad, from, to, platform, 0.0),
        None => route_with_limit(site, grad, from, to, None, 34.0)
            .or_else(|| route_with_limit(site, grad, from, to, None, 42.0)),
    }
}

fn route_with_limit(
    site: &Site,
    grad: &Gradient,
    from: (f64, f64),
    to: (f64, f64),
    platform: Option<&Behaviour>,
    generic_limit_deg: f64,
) -> Option<Vec<(f64, f64)>> {
    let (a, b) = (
        cell_index(site, from.0, from.1)?,
        cell_index(site, to.0, to.1)?,
    );
    let lc = &site.land_cover;
    let path = astar(
        site.grid.cols,
        site.grid.rows,
        CELL_M,
        a,
        b,
        false,
        1.0,
        |_, q, dist| {
            if blocked(lc[q]) && q != b {
                return None;
            }
            let s = grad.slope_deg(q) as f64;
            let limit = match platform {
                Some(p) if p.cannot.contains(&lc[q]) => return None,
                Some(p) => p.max_uphill_deg.min(p.max_downhill_deg) - 3.0,
                None => generic_limit_deg,
            };
            if s > limit {
                return None;
            }
            // Operators keep to ways a little where they can and avoid steep ground.
            let pref = if matches!(lc[q], code::RO | code::DR | code::P) {
                0.85
            } else {
                1.0
            };
            Some(dist * pref * (1.0 + (s / 24.0).powi(4)))
        },
    )?;
    let pts: Vec<(f64, f64)> = path.iter().map(|&i| cell_uv(site, i)).collect();
    Some(densify(&smooth_line(&pts, 3), 0.5))
}

/// The headings a path of grid steps (resampled) is steered at around point `j`: the
/// direction of the segment from `j`, or, where that segment cuts a corner between two steps,
/// the directions of the steps on either side (the platform turns at the corner).
fn grid_headings_at(path: &[(f64, f64)], j: usize) -> Vec<f64> {
    let dir = |a: usize| -> Option<f64> {
        let (p0, p1) = (*path.get(a)?, *path.get(a + 1)?);
        ((p1.0 - p0.0).abs() + (p1.1 - p0.1).abs() > 1e-9)
            .then(|| (p1.0 - p0.0).atan2(p1.1 - p0.1).to_degrees())
    };
    let on_grid = |h: f64| (h / 45.0 - (h / 45.0).round()).abs() < 0.01;
    match dir(j).or_else(|| j.checked_sub(1).and_then(dir)) {
        Some(h) if on_grid(h) => vec![h],
        Some(_) => [j.checked_sub(1).and_then(dir), dir(j + 1)]
            .into_iter()
            .flatten()
            .filter(|&h| on_grid(h))
            .collect(),
        None => Vec::new(),
    }
}

/// The operator's way round after a failure on a survey: only cells the platform can do in the
/// direction of the step (land cover, directional slope within its limits), none of the cells
/// where it already failed (`avoid`), the cell centres as they come (no smoothing, which could
/// cut a corner into what it cannot do), steep ground avoided where there is a choice.
pub fn detour_route(
    site: &Site,
    grad: &Gradient,
    from: (f64, f64),
    to: (f64, f64),
    p: &Behaviour,
    avoid: &std::collections::HashSet<usize>,
) -> Option<Vec<(f64, f64)>> {
    let (a, b) = (
        cell_index(site, from.0, from.1)?,
        cell_index(site, to.0, to.1)?,
    );
    let (lc, cols) = (&site.land_cover, site.grid.cols);
    let path = astar(
        cols,
        site.grid.rows,
        CELL_M,
        a,
        b,
        false,
        1.0,
        |from, q, dist| {
            let (dc, dr) = (
                (q % cols) as f64 - (from % cols) as f64,
                (q / cols) as f64 - (from / cols) as f64,
            );
            if avoid.contains(&q) {
                return None;
            }
            let s = grad.directional_slope_deg(q, dc.atan2(-dr).to_degrees());
            p.can(lc[q], s).then_some(dist * (1.0 + (s / 24.0).powi(4)))
        },
    )?;
    let pts: Vec<(f64, f64)> = path.iter().map(|&i| cell_uv(site, i)).collect();
    Some(densify(&pts, 0.5))
}

struct Ar1 {
    x: f64,
    rho: f64,
    sd: f64,
}

impl Ar1 {
    fn new(tau_s: f64, sd: f64) -> Self {
        Self {
            x: 0.0,
            rho: (-DT / tau_s).exp(),
            sd,
        }
    }
    fn step(&mut self, rng: &mut Xoshiro256PlusPlus) -> f64 {
        let e: f64 = Normal::new(0.0, 1.0).map(|n| n.sample(rng)).unwrap_or(0.0);
        self.x = self.rho * self.x + (1.0 - self.rho * self.rho).sqrt() * self.sd * e;
        self.x
    }
}

/// Longest recording [m]; beyond it the operator ends the run.
pub const MAX_ROUTE_M: f64 = 3_800.0;

/// Horizontal length driven so far [m] (sampled at 1 Hz).
fn driven_m(states: &[State]) -> f64 {
    let pts: Vec<&State> = states.iter().step_by(RATE_HZ as usize).collect();
    pts.windows(2)
        .map(|w| (w[1].u - w[0].u).hypot(w[1].v - w[0].v))
        .sum()
}

/// Drives `platform` through `waypoints` starting at time `t0`.
pub fn drive(
    site: &Site,
    grad: &Gradient,
    platform: &Behaviour,
    waypoints: &[(f64, f64)],
    t0: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Drive {
    let mut d = Driver::new(site, grad, platform, t0);
    let mut here = waypoints[0];
    'legs: for &goal in &waypoints[1..] {
        // The battery (and the operator) last about 3.8 km: then the recording ends.
        if driven_m(&d.out.states) > MAX_ROUTE_M {
            d.out.cut_short = true;
            break;
        }
        let Some(path) = operator_route(site, grad, here, goal, None) else {
            continue;
        };
        match d.follow(&path, true, rng) {
            Ok(end) => here = end,
            Err(fail_at) => {
                if d.fail(&path, fail_at, rng) {
                    d.out.cut_short = true;
                    break 'legs;
                }
                // Back to the leg start along the way it came, then around.
                let back: Vec<(f64, f64)> = path[..=fail_at].iter().rev().cloned().collect();
                let _ = d.follow(&back, false, rng);
                d.out.backtracks += 1;
                here = path[0];
                let Some(around) = operator_route(site, grad, here, goal, Some(platform)) else {
                    continue;
                };
                match d.follow(&around, true, rng) {
                    Ok(end) => here = end,
                    Err(k) => {
                        if d.fail(&around, k, rng) {
                            d.out.cut_short = true;
                            break 'legs;
                        }
                        // Give up on this waypoint: back to the leg start, on to the next one.
                        let back: Vec<(f64, f64)> = around[..=k].iter().rev().cloned().collect();
                        let _ = d.follow(&back, false, rng);
                        d.out.backtracks += 1;
                        here = around[0];
                    }
                }
            }
        }
        d.stop(2.0 + 2.0 * rng.gen_range(0.0..1.0), false, rng);
    }
    d.out
}

struct Driver<'a> {
    site: &'a Site,
    grad: &'a Gradient,
    p: &'a Behaviour,
    out: Drive,
    t: f64,
    speed: f64,
    speed_ar: Ar1,
    lateral: Ar1,
    lateral_smooth: f64,
    failures: usize,
    /// Beyond this length [m] a leg being followed ends where it is (the battery).
    max_route_m: f64,
    /// Whether the platform's limits are checked along the path's own segment ahead (a
    /// survey's grid steps, each of one heading) or along the smoothed heading (an operator's
    /// own smoothed route).
    steer_by_segment: bool,
}

/// Drives `platform` along `legs` (polylines in local metres, in order, each starting where the
/// last ended), as an operator drives a survey plan: every leg as drawn, with no battery limit
/// (the plan has its own budget). Where the platform cannot go on, the operator marks the
/// attempt, drives back to the leg's start (known good ground) and from there around
/// ([`detour_route`]) to the start of the next leg it can reach; a detour that fails is marked
/// and driven back the same way. With no leg left, the recording ends.
pub fn drive_legs(
    site: &Site,
    grad: &Gradient,
    platform: &Behaviour,
    legs: &[Vec<(f64, f64)>],
    t0: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Drive {
    let mut d = Driver::new(site, grad, platform, t0);
    d.max_route_m = f64::INFINITY;
    d.steer_by_segment = true;
    let mut avoid = std::collections::HashSet::new();
    let mut k = 0;
    while k < legs.len() {
        let path = densify(&legs[k], 0.5);
        let fail_at = match d.follow(&path, true, rng) {
            Ok(_) => {
                k += 1;
                continue;
            }
            Err(at) => at,
        };
        avoid.extend(d.failed_cells(&path, fail_at));
        d.back_off(&path, fail_at, rng);
        k += 1;
        'detour: while let Some(leg) = legs.get(k) {
            let here = d.out.states.last().map(|s| (s.u, s.v)).unwrap_or(leg[0]);
            if let Some(around) = detour_route(site, grad, here, leg[0], platform, &avoid) {
                match d.follow(&around, true, rng) {
                    Ok(_) => break 'detour,
                    Err(at) => {
                        avoid.extend(d.failed_cells(&around, at));
                        d.back_off(&around, at, rng);
                    }
                }
            }
            k += 1;
        }
    }
    d.out
}

impl<'a> Driver<'a> {
    fn new(site: &'a Site, grad: &'a Gradient, platform: &'a Behaviour, t0: f64) -> Self {
        Driver {
            site,
            grad,
            p: platform,
            out: Drive {
                states: Vec::new(),
                interventions: Vec::new(),
                attempts: Vec::new(),
                backtracks: 0,
                cut_short: false,
            },
            t: t0,
            speed: 0.0,
            speed_ar: Ar1::new(3.0, platform.speed_log_sd),
            lateral: Ar1::new(8.0, 0.3),
            lateral_smooth: 0.0,
            failures: 0,
            max_route_m: MAX_ROUTE_M,
            steer_by_segment: false,
        }
    }
}

impl Driver<'_> {
    fn push(&mut self, u: f64, v: f64, heading_deg: f64, intervention: bool) {
        let i = cell_index(self.site, u, v).unwrap_or(0);
        let h = heading_deg.to_radians();
        let (gx, gy) = (self.grad.dz_dx[i] as f64, self.grad.dz_dy[i] as f64);
        let along = gx * h.sin() + gy * h.cos();
        let right = gx * h.cos() - gy * h.sin();
        self.out.states.push(State {
            t: self.t,
            u,
            v,
            heading_deg,
            speed_mps: self.speed,
            land_cover: self.site.land_cover[i],
            pitch: along.atan(),
            roll: -right.atan(),
            intervention,
        });
        self.t += DT;
    }

    /// Follows `path`; returns the end point, or the index where the platform could not go on.
    ///
    /// Long: the controller loop keeps its state (pose, speed, attempts) in locals and draws from the seeded generator in a fixed order that the committed demo data depends on.
    fn follow(
        &mut self,
        path: &[(f64, f64)],
        check: bool,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<(f64, f64), usize> {
        if path.len() < 2 {
            return Ok(path.first().copied().unwrap_or((0.0, 0.0)));
        }
        let step = 0.5; // path spacing (m)
        let mut s = 0.0f64;
        let total = step * (path.len() - 1) as f64;
        let mut heading = 0.0;
        while s < total {
            if check
                && self.out.states.len().is_multiple_of(1000)
                && driven_m(&self.out.states) > self.max_route_m + 200.0
            {
                return Ok(self
                    .out
                    .states
                    .last()
                    .map(|st| (st.u, st.v))
                    .unwrap_or(path[0]));
            }
            let k = ((s / step) as usize).min(path.len() - 2);
            let f = s / step - k as f64;
            let (a, b) = (path[k], path[k + 1]);
            let ahead = path[(k + 3).min(path.len() - 1)];
            let behind = path[k.saturating_sub(1)];
            if (ahead.0 - behind.0).abs() + (ahead.1 - behind.1).abs() > 1e-9 {
                heading = (ahead.0 - behind.0)
                    .atan2(ahead.1 - behind.1)
                    .to_degrees()
                    .rem_euclid(360.0);
            }
            // Steering wobble: a slow random offset, low-passed so the track stays smooth.
            let raw = self.lateral.step(rng);
            self.lateral_smooth += (raw - self.lateral_smooth) * (DT / 2.0);
            let off = self.lateral_smooth;
            let h = heading.to_radians();
            let (u, v) = (
                a.0 + f * (b.0 - a.0) + off * h.cos(),
                a.1 + f * (b.1 - a.1) - off * h.sin(),
            );
            let Some(i) = cell_index(self.site, u, v) else {
                return Err(k);
            };
            let lc = self.site.land_cover[i];
            let slope = self.grad.directional_slope_deg(i, heading);
            if check {
                let look = path[(k + 2).min(path.len() - 1)];
                if let Some(j) = cell_index(self.site, look.0, look.1) {
                    let lj = self.site.land_cover[j];
                    let cannot = if self.steer_by_segment {
                        grid_headings_at(path, (k + 2).min(path.len() - 1))
                            .iter()
                            .any(|&h| !self.p.can(lj, self.grad.directional_slope_deg(j, h)))
                    } else {
                        !self.p.can(lj, self.grad.directional_slope_deg(j, heading))
                    };
                    if cannot && !blocked(lj) {
                        return Err(k);
                    }
                }
            }
            // Spontaneous intervention: stuck on a root, a stone, a rut.
            if check && rng.gen_range(0.0..1.0) < (1.0 / RATE_HZ) / self.p.intervention_every_s {
                self.stop(4.0 + 6.0 * rng.gen_range(0.0..1.0), true, rng);
            }
            let target = if self.p.can(lc, slope) || blocked(lc) {
                self.p.speed(lc, slope) * self.speed_ar.step(rng).exp()
            } else {
                0.3 * self.p.speed(lc, 0.0).max(0.3)
            };
            let target = target.clamp(0.05, self.p.max_speed_mps);
            self.speed += (target - self.speed) * (DT / 0.8);
            self.push(u, v, heading, false);
            s += self.speed * DT;
        }
        Ok(*path.last().unwrap_or(&(0.0, 0.0)))
    }

    /// Stands still (or is handled by the operator during an intervention) for `secs`.
    fn stop(&mut self, secs: f64, intervention: bool, rng: &mut Xoshiro256PlusPlus) {
        let Some(last) = self.out.states.last().copied() else {
            return;
        };
        let t_start = self.t;
        let n = (secs * RATE_HZ) as usize;
        let (mut u, mut v, mut hd) = (last.u, last.v, last.heading_deg);
        for _ in 0..n {
            if intervention {
                // The operator lifts, pushes and turns the platform: small jerky motions.
                self.speed = (0.25 * rng.gen_range(0.0f64..1.0)).min(self.p.max_speed_mps);
                hd = (hd + 40.0 * (rng.gen_range(0.0..1.0) - 0.5) * DT * 10.0).rem_euclid(360.0);
                let h = hd.to_radians();
                u += 0.3 * self.speed * DT * h.sin();
                v += 0.3 * self.speed * DT * h.cos();
            } else {
                self.speed *= 1.0 - DT / 0.3;
            }
            self.push(u, v, hd, intervention);
        }
        if intervention {
            self.out.interventions.push(Intervention {
                t_start,
                t_end: self.t,
                reason: "operator",
            });
        }
    }

    /// The cell the platform failed to enter at `path[k]` (the look-ahead): where a detour
    /// should not try again.
    fn failed_cells(&self, path: &[(f64, f64)], k: usize) -> Option<usize> {
        let look = path[(k + 2).min(path.len() - 1)];
        cell_index(self.site, look.0, look.1)
    }

    /// A failure at `path[k]` marked, then back along the way it came to the path's start.
    fn back_off(&mut self, path: &[(f64, f64)], k: usize, rng: &mut Xoshiro256PlusPlus) {
        let _ = self.fail(path, k, rng);
        let back: Vec<(f64, f64)> = path[..=k].iter().rev().cloned().collect();
        let _ = self.follow(&back, false, rng);
        self.out.backtracks += 1;
    }

    /// Records a failure at `path[k]`: attempt mark and intervention. Returns true when the
    /// operator gives up on the recording.
    fn fail(&mut self, path: &[(f64, f64)], k: usize, rng: &mut Xoshiro256PlusPlus) -> bool {
        self.failures += 1;
        let heading = self.out.states.last().map(|s| s.heading_deg).unwrap_or(0.0);
        let look = path[(k + 2).min(path.len() - 1)];
        let note = match cell_index(self.site, look.0, look.1) {
            Some(j) => {
                let lc = self.site.land_cover[j];
                let s = self.grad.directional_slope_deg(j, heading);
                if self.p.cannot.contains(&lc) {
                    format!("cannot enter land cover code {lc}")
                } else {
                    format!("slope {s:.1} deg beyond limit")
                }
            }
            None => "left the site".to_string(),
        };
        self.out.attempts.push(Attempt {
            t: self.t,
            u: look.0,
            v: look.1,
            heading_deg: heading,
            note,
        });
        let t_start = self.t;
        self.stop(6.0 + 8.0 * rng.gen_range(0.0..1.0), true, rng);
        if let Some(last) = self.out.interventions.last_mut() {
            last.t_start = t_start;
            last.reason = "not traversable";
        }
        self.failures > self.p.max_failures
    }
}
