//! Turn costs per land cover from the drives (issue 18 §1, after the motion-characterisation
//! paper's straight and turn actions and its rotation feature m₂ = atan(|Δφ| / |Δ(x, y, z)|),
//! Eq. 8), in the planner's own units: cost·metres per 45° of heading change
//! (docs/method.md, "Turn costs from the drives", with a worked example).
//!
//! Every window is one motion action of duration T. Straight windows (m₂ below
//! [`STRAIGHT_M2_DEG`]) give the land cover's straight speed v̄; a window of that land cover
//! occupies, in the planner's units, the c·v̄·T cost·metres a straight window of its cost c
//! covers in the same time. The planner charges a turning window (|Δφ| ≥ [`TURNING_DEG`],
//! turn-in-place ones included) the table's cost of its class over the length it made good,
//! c_k·L, plus β per 45°; β is the least-squares fit through the origin of the excess
//! e = c·v̄·T − c_k·L on the turn units t = |Δφ| / 45°: β = Σ e·t / Σ t².

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A window turning at least this much [deg] is a turning window (half a planner heading step).
pub const TURNING_DEG: f64 = 22.5;
/// A window whose m₂ is below this [deg] (about 1° of heading per metre) is a straight window.
pub const STRAIGHT_M2_DEG: f64 = 1.0;

/// One window as the turn-cost estimator sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnWindow {
    /// Land-cover code under the window.
    pub land_cover: u8,
    /// The table's cost of the window's class (land cover × slope class) per metre; `None` for
    /// a turn-in-place window (no heading, so no slope class) or an unpriced class.
    pub class_cost: Option<f64>,
    /// The window's own cost (Eq. 6 on its normalised features).
    pub cost: f64,
    /// Speed over ground [m/s] (the velocity feature).
    pub speed_mps: f64,
    /// The window's duration T [s].
    pub duration_s: f64,
    /// Net heading change [deg] (sign ignored).
    pub turn_deg: f64,
    /// Whether the platform stood still while turning (a `stationary` window).
    pub in_place: bool,
}

impl TurnWindow {
    /// The paper's m₂ = atan(|Δφ| / |Δ(x, y)|) [deg] with |Δφ| in radians and the length made
    /// good L = v·T (90° when the window did not move).
    pub(crate) fn m2_deg(&self) -> f64 {
        let length = self.speed_mps * self.duration_s;
        if length <= 0.0 {
            return 90.0;
        }
        (self.turn_deg.abs().to_radians() / length)
            .atan()
            .to_degrees()
    }

    /// Whether the window turned enough to estimate a turn cost from.
    pub(crate) fn is_turning(&self) -> bool {
        self.turn_deg.abs() >= TURNING_DEG
    }

    /// Whether the window drove straight (not in place, m₂ below [`STRAIGHT_M2_DEG`]).
    pub(crate) fn is_straight(&self) -> bool {
        !self.in_place && self.m2_deg() < STRAIGHT_M2_DEG
    }
}

/// Where a land cover's turn cost comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnProvenance {
    /// Fitted from at least ε turning windows of the land cover.
    Measured,
    /// Fewer than ε turning windows (or no straight ones): the mean of the measured land
    /// covers' turn costs, weighted by their turning windows.
    Filled,
    /// No land cover has enough turning windows: 0 (plans as without turn costs).
    NoData,
}

impl TurnProvenance {
    /// The name written in `turn_costs.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            TurnProvenance::Measured => "measured",
            TurnProvenance::Filled => "filled",
            TurnProvenance::NoData => "no_data",
        }
    }
}

impl std::str::FromStr for TurnProvenance {
    type Err = String;

    /// The provenance of a name ([`TurnProvenance::as_str`]).
    fn from_str(s: &str) -> Result<Self, String> {
        [
            TurnProvenance::Measured,
            TurnProvenance::Filled,
            TurnProvenance::NoData,
        ]
        .into_iter()
        .find(|p| p.as_str() == s)
        .ok_or_else(|| format!("`{s}`: expected `measured`, `filled` or `no_data`"))
    }
}

/// One land cover's turn cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurnCost {
    /// Land-cover code.
    pub land_cover: u8,
    /// The cost the planner charges per 45° of heading change [cost·m], ≥ 0.
    pub turn_cost: f64,
    /// The least-squares estimate β (may be negative; `None` without turning windows or a
    /// straight speed).
    pub estimate: Option<f64>,
    /// Its standard error (regression through the origin; `None` below two windows).
    pub se: Option<f64>,
    /// Turning windows the estimate is fitted on (moving and in place).
    pub turning_windows: usize,
    /// Of them, turn-in-place windows.
    pub in_place_windows: usize,
    /// Straight windows (the straight speed's sample).
    pub straight_windows: usize,
    /// Mean speed of the straight windows v̄ [m/s].
    pub straight_speed_mps: Option<f64>,
    /// Σ |Δφ| over the turning windows [deg].
    pub turned_deg: f64,
    /// Where the value comes from.
    pub provenance: TurnProvenance,
}

/// The turn cost of every land cover in `land_covers` from `windows`; a land cover is measured
/// from at least `min_windows` turning windows (the table's ε).
pub fn estimate(windows: &[TurnWindow], land_covers: &[u8], min_windows: usize) -> Vec<TurnCost> {
    estimate_from(&straight_speeds(windows), windows, land_covers, min_windows)
}

/// Per land cover, the straight windows' count and summed speed (in window order).
pub(crate) fn straight_speeds(windows: &[TurnWindow]) -> BTreeMap<u8, (usize, f64)> {
    let mut out: BTreeMap<u8, (usize, f64)> = BTreeMap::new();
    for w in windows.iter().filter(|w| w.is_straight()) {
        let e = out.entry(w.land_cover).or_insert((0, 0.0));
        e.0 += 1;
        e.1 += w.speed_mps;
    }
    out
}

/// [`estimate`] from the straight windows' speeds (`straight`, by land cover) and the turning
/// windows (`windows`; others are ignored): what a table's state keeps (`table update`).
pub(crate) fn estimate_from(
    straight: &BTreeMap<u8, (usize, f64)>,
    windows: &[TurnWindow],
    land_covers: &[u8],
    min_windows: usize,
) -> Vec<TurnCost> {
    let mut out: Vec<TurnCost> = land_covers
        .iter()
        .map(|&code| one_land_cover(straight, windows, code, min_windows))
        .collect();
    let measured: Vec<&TurnCost> = out
        .iter()
        .filter(|t| t.provenance == TurnProvenance::Measured)
        .collect();
    let weight: usize = measured.iter().map(|t| t.turning_windows).sum();
    let fill = (weight > 0).then(|| {
        measured
            .iter()
            .map(|t| t.turn_cost * t.turning_windows as f64)
            .sum::<f64>()
            / weight as f64
    });
    for t in out.iter_mut() {
        if t.provenance != TurnProvenance::Measured {
            (t.turn_cost, t.provenance) = match fill {
                Some(f) => (f, TurnProvenance::Filled),
                None => (0.0, TurnProvenance::NoData),
            };
        }
    }
    out
}

/// β of one land cover (provenance `Measured`, or `NoData` until [`estimate`] fills it).
fn one_land_cover(
    straight: &BTreeMap<u8, (usize, f64)>,
    windows: &[TurnWindow],
    code: u8,
    min_windows: usize,
) -> TurnCost {
    let here = || windows.iter().filter(move |w| w.land_cover == code);
    let (straight_windows, speed_sum) = straight.get(&code).copied().unwrap_or((0, 0.0));
    let v_bar = (straight_windows > 0).then(|| speed_sum / straight_windows as f64);
    // The usable turning windows (none without a straight speed), and their (excess e, turn
    // units t).
    let turning: Vec<&TurnWindow> = match v_bar {
        Some(_) => here()
            .filter(|w| w.is_turning() && (w.in_place || w.class_cost.is_some()))
            .collect(),
        None => Vec::new(),
    };
    let v = v_bar.unwrap_or(0.0);
    let points: Vec<(f64, f64)> = turning
        .iter()
        .map(|w| {
            let progress = w.class_cost.unwrap_or(0.0) * w.speed_mps * w.duration_s;
            let progress = if w.in_place { 0.0 } else { progress };
            (
                w.cost * v * w.duration_s - progress,
                w.turn_deg.abs() / 45.0,
            )
        })
        .collect();
    let stt: f64 = points.iter().map(|p| p.1 * p.1).sum();
    let estimate = (stt > 0.0).then(|| points.iter().map(|p| p.0 * p.1).sum::<f64>() / stt);
    let se = estimate.filter(|_| points.len() >= 2).map(|b| {
        let rss: f64 = points.iter().map(|p| (p.0 - b * p.1).powi(2)).sum();
        (rss / (points.len() - 1) as f64 / stt).sqrt()
    });
    let in_place = turning.iter().filter(|w| w.in_place).count();
    let turned_deg = turning.iter().map(|w| w.turn_deg.abs()).sum::<f64>() + 0.0; // −0 when empty
    let measured = points.len() >= min_windows.max(1) && estimate.is_some();
    TurnCost {
        land_cover: code,
        turn_cost: if measured {
            estimate.unwrap_or(0.0).max(0.0)
        } else {
            0.0
        },
        estimate,
        se,
        turning_windows: points.len(),
        in_place_windows: in_place,
        straight_windows,
        straight_speed_mps: v_bar,
        turned_deg,
        provenance: if measured {
            TurnProvenance::Measured
        } else {
            TurnProvenance::NoData
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(lc: u8, cost: f64, speed: f64, turn: f64, class_cost: Option<f64>) -> TurnWindow {
        TurnWindow {
            land_cover: lc,
            class_cost,
            cost,
            speed_mps: speed,
            duration_s: 2.0,
            turn_deg: turn,
            in_place: speed < 0.1,
        }
    }

    /// The straight test is strict (m₂ below 1°): a window whose m₂ is 1° to the last bit is
    /// not straight, the next turn below it is. L = 0.5 m/s · 2 s = 1 m, so m₂ = atan(|Δφ|) with
    /// |Δφ| searched bit by bit around tan 1°.
    #[test]
    fn a_window_at_exactly_one_degree_of_m2_is_not_straight() {
        let at = |turn: f64| window(1, 0.3, 0.5, turn, Some(0.3));
        let guess = 1f64.to_radians().tan().to_degrees();
        let exact = (-4000i64..=4000)
            .map(|k| f64::from_bits(guess.to_bits().wrapping_add_signed(k)))
            .find(|&t| at(t).m2_deg() == STRAIGHT_M2_DEG)
            .expect("a turn whose m₂ is 1° exactly");
        assert!(!at(exact).is_straight(), "turn {exact}°");
        let below = f64::from_bits(exact.to_bits() - 1);
        assert!(at(below).m2_deg() < STRAIGHT_M2_DEG);
        assert!(at(below).is_straight(), "turn {below}°");
    }

    /// The worked example of docs/method.md, by hand: v̄ = 1.5 m/s from two straight windows;
    /// a 90° turn at 1 m/s with cost 0.45 on a class of cost 0.3 has excess
    /// 0.45·1.5·2 − 0.3·1·2 = 0.75 over 2 units; a 90° turn in place with cost 1 has
    /// 1·1.5·2 = 3 over 2 units. β = (0.75·2 + 3·2) / (2² + 2²) = 0.9375.
    #[test]
    fn the_worked_example_by_hand() {
        let w = [
            window(1, 0.3, 1.4, 0.5, Some(0.3)),
            window(1, 0.3, 1.6, -0.5, Some(0.3)),
            window(1, 0.45, 1.0, 90.0, Some(0.3)),
            window(1, 1.0, 0.0, -90.0, None),
            // Neither straight nor turning: ignored.
            window(1, 0.9, 1.0, 10.0, Some(0.3)),
            // Another land cover.
            window(2, 0.2, 2.0, 0.0, Some(0.2)),
            // Turns without a straight window: no v̄ to price them by, so no points.
            window(4, 0.6, 1.0, 90.0, Some(0.3)),
            window(4, 0.6, 1.0, -45.0, Some(0.3)),
        ];
        let t = estimate(&w, &[1, 2, 3, 4], 2);
        assert!(
            (t[0].estimate.unwrap() - 0.9375).abs() < 1e-12,
            "{:?}",
            t[0]
        );
        assert_eq!(t[0].turn_cost, t[0].estimate.unwrap());
        assert_eq!(t[0].provenance, TurnProvenance::Measured);
        assert_eq!(
            (
                t[0].turning_windows,
                t[0].in_place_windows,
                t[0].straight_windows
            ),
            (2, 1, 2)
        );
        assert_eq!(t[0].turned_deg, 180.0);
        // Residuals 0.75 − 1.875 and 3 − 1.875: se = sqrt((1.125² · 2) / 1 / 8).
        let se = (2.0 * 1.125f64.powi(2) / 8.0).sqrt();
        assert!((t[0].se.unwrap() - se).abs() < 1e-12);
        // Land cover 2 has a straight window but no turns, 3 no windows, 4 turns but no straight
        // window: all filled with the measured mean, and none has an estimate of its own (no
        // turn to fit, not 0/0) or a straight speed it did not measure (not 0/0 either).
        let straight_speeds = [Some(2.0), None, None];
        for k in [1, 2, 3] {
            assert_eq!(
                t[k].straight_speed_mps,
                straight_speeds[k - 1],
                "{:?}",
                t[k]
            );
            assert_eq!(t[k].provenance, TurnProvenance::Filled);
            assert_eq!(t[k].turn_cost, t[0].turn_cost);
            assert_eq!(
                (t[k].estimate, t[k].se, t[k].turning_windows),
                (None, None, 0)
            );
            // 0°, written as 0 (an empty f64 sum is −0, which the table would print as -0).
            assert!(t[k].turned_deg == 0.0 && t[k].turned_deg.is_sign_positive());
        }
    }

    /// Synthetic drives with a known β per land cover are recovered exactly when the excess is
    /// proportional to the turn, and a negative estimate plans as 0.
    #[test]
    fn a_known_turn_cost_is_recovered_and_negative_ones_plan_as_zero() {
        for beta in [0.0, 0.2, 1.7] {
            let (v, c_k, dur) = (1.2, 0.4, 2.0);
            let mut w = vec![window(5, c_k, v, 0.0, Some(c_k)); 3];
            for (k, turn) in [30.0, 45.0, 90.0, 135.0, 180.0].iter().enumerate() {
                let units = turn / 45.0;
                let speed = 0.3 + 0.1 * k as f64;
                // Choose the window's cost so that c·v̄·T − c_k·L = β·units exactly.
                let cost = (beta * units + c_k * speed * dur) / (v * dur);
                w.push(window(
                    5,
                    cost,
                    speed,
                    if k % 2 == 0 { *turn } else { -turn },
                    Some(c_k),
                ));
            }
            let t = estimate(&w, &[5], 3);
            assert!((t[0].estimate.unwrap() - beta).abs() < 1e-12);
            assert!(t[0].se.unwrap() < 1e-9);
        }
        // Turning windows cheaper than straight ones: the estimate is negative, the planning
        // value 0.
        let w = [
            window(5, 0.5, 1.0, 0.0, Some(0.5)),
            window(5, 0.1, 1.0, 90.0, Some(0.5)),
            window(5, 0.1, 1.0, 45.0, Some(0.5)),
        ];
        let t = estimate(&w, &[5], 2);
        assert!(t[0].estimate.unwrap() < 0.0);
        assert_eq!(t[0].turn_cost, 0.0);
    }

    /// Turns of different sizes (1, 2, 3, 4 units of 45°) with noisy excesses e = 0.6, 0.8,
    /// 1.55, 2.1 (0.5·t plus 0.1, −0.2, 0.05, 0.1): least squares through the origin, by hand
    /// Σ e·t / Σ t² = 15.25 / 30 = 61/120. A ratio of sums (5.05 / 10 = 0.505) or the mean of
    /// e/t (0.5104) would differ. Residuals 0.091667, −0.216667, 0.025, 0.066667: RSS
    /// 0.0604167, se = sqrt(RSS / 3 / 30) = 0.0259094.
    #[test]
    fn turns_of_different_sizes_with_noise_give_the_least_squares_slope() {
        let (v_bar, c_k, dur) = (1.2, 0.4, 2.0);
        let mut w = vec![
            window(7, c_k, 1.0, 0.2, Some(c_k)),
            window(7, c_k, 1.4, -0.3, Some(c_k)),
        ];
        for (k, (turn, e)) in [(45.0, 0.6), (-90.0, 0.8), (135.0, 1.55), (-180.0, 2.1)]
            .into_iter()
            .enumerate()
        {
            let speed = 0.5 + 0.1 * k as f64;
            // c·v̄·T − c_k·s·T = e.
            let cost = (e + c_k * speed * dur) / (v_bar * dur);
            w.push(window(7, cost, speed, turn, Some(c_k)));
        }
        let t = &estimate(&w, &[7], 3)[0];
        assert_eq!(t.straight_speed_mps, Some(1.2));
        assert!((t.estimate.unwrap() - 61.0 / 120.0).abs() < 1e-12, "{t:?}");
        assert!((t.se.unwrap() - 0.025_909_4).abs() < 1e-7, "{t:?}");
        assert_eq!(t.turning_windows, 4);
        assert_eq!(t.turned_deg, 450.0);
    }

    #[test]
    fn without_enough_turning_windows_nothing_is_measured() {
        let w = [
            window(1, 0.3, 1.5, 0.0, Some(0.3)),
            window(1, 0.5, 1.0, 90.0, Some(0.3)),
        ];
        let t = estimate(&w, &[1], 5);
        assert_eq!(t[0].provenance, TurnProvenance::NoData);
        assert_eq!(t[0].turn_cost, 0.0);
        assert!(t[0].estimate.is_some());
    }

    #[test]
    fn m2_follows_eq_8() {
        // 45° over 2 m: atan(π/4 / 2) = 21.4°.
        let w = window(1, 0.3, 1.0, 45.0, Some(0.3));
        assert!(
            (w.m2_deg() - (std::f64::consts::FRAC_PI_4 / 2.0).atan().to_degrees()).abs() < 1e-12
        );
        assert_eq!(window(1, 0.3, 0.0, 45.0, None).m2_deg(), 90.0);
    }
}
