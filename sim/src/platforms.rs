//! Behaviour models of the four simulated platforms (after the paper's Table 1, generic names):
//! expected speed and vibration per land cover × directional slope, uphill/downhill asymmetry,
//! hard limits, within-class variability, and each platform's vibration signature.

use super::site::code;
use locomap::config::Locomotion;

/// A platform's behaviour model.
#[derive(Debug, Clone)]
pub struct Behaviour {
    pub name: &'static str,
    pub description: &'static str,
    pub locomotion: Locomotion,
    pub mass_kg: f64,
    pub length_m: f64,
    pub width_m: f64,
    pub height_m: f64,
    /// Speed limit during recording (all platforms: 2 m/s, as in the paper).
    pub max_speed_mps: f64,
    /// Flat-ground speed per land cover code (index = code), m/s; 0 for blocked codes.
    pub base_speed: [f64; 18],
    /// In-band (20–35 Hz) vibration amplitude per land cover at 1 m/s, rad/s.
    pub roughness: [f64; 18],
    /// Low-frequency roll sway amplitude per land cover, rad (drives the stability feature).
    pub sway: [f64; 18],
    /// Slope [deg] at which uphill speed halves.
    pub uphill_half_deg: f64,
    /// Slope [deg] at which downhill speed halves.
    pub downhill_half_deg: f64,
    /// Steepest uphill / downhill slope [deg] the platform can do.
    pub max_uphill_deg: f64,
    pub max_downhill_deg: f64,
    /// Land covers the platform cannot traverse at all (the operator must intervene).
    pub cannot: &'static [u8],
    /// Within-class variability: sd of log speed and of log vibration (AR(1), ~3 s memory).
    pub speed_log_sd: f64,
    pub vibration_log_sd: f64,
    /// Signature: legged gait frequency [Hz] at 1 m/s, tracked link pitch [m], wheel motor tone [Hz].
    pub gait_hz: Option<f64>,
    pub track_link_m: Option<f64>,
    pub motor_hz: Option<f64>,
    /// On a failure the operator intervenes, drives back to the leg start and re-plans around
    /// terrain the platform cannot do; after this many failures the recording ends.
    pub max_failures: usize,
    /// Mean time between spontaneous operator interventions (stuck, snagged), s.
    pub intervention_every_s: f64,
}

/// Builds a per-code table from (code, value) pairs.
fn table(pairs: &[(u8, f64)]) -> [f64; 18] {
    let mut t = [0.0; 18];
    for &(c, v) in pairs {
        t[c as usize] = v;
    }
    t
}

use code::*;

/// The four demo platforms.
pub fn all() -> Vec<Behaviour> {
    vec![tracked(), wheeled(), legged(), ackermann()]
}

/// Tracked skid-steer (after Rovo3): heavy, robust, slow in forest, steady on slopes;
/// the track links shake it on hard surfaces.
pub fn tracked() -> Behaviour {
    Behaviour {
        name: "tracked",
        description: "Tracked skid-steer platform, 295 kg, 1.2 × 1.2 m (after the paper's Rovo3)",
        locomotion: Locomotion::Tracked,
        mass_kg: 295.0,
        length_m: 1.2,
        width_m: 1.2,
        height_m: 0.5,
        max_speed_mps: 2.0,
        base_speed: table(&[
            (RO, 1.85),
            (DR, 1.75),
            (P, 1.5),
            (LV, 1.55),
            (AM, 1.35),
            (DV, 1.4),
            (MV, 1.2),
            (SL, 1.0),
            (HV, 0.85),
            (NF, 0.7),
        ]),
        roughness: table(&[
            (RO, 0.35),
            (DR, 0.3),
            (P, 0.32),
            (LV, 0.22),
            (AM, 0.26),
            (DV, 0.3),
            (MV, 0.34),
            (SL, 0.45),
            (HV, 0.5),
            (NF, 0.6),
        ]),
        sway: table(&[
            (RO, 0.004),
            (DR, 0.008),
            (P, 0.01),
            (LV, 0.01),
            (AM, 0.012),
            (DV, 0.014),
            (MV, 0.014),
            (SL, 0.018),
            (HV, 0.02),
            (NF, 0.025),
        ]),
        uphill_half_deg: 26.0,
        downhill_half_deg: 34.0,
        max_uphill_deg: 36.0,
        max_downhill_deg: 38.0,
        cannot: &[],
        speed_log_sd: 0.14,
        vibration_log_sd: 0.3,
        gait_hz: None,
        track_link_m: Some(0.14),
        motor_hz: None,
        max_failures: 14,
        intervention_every_s: 900.0,
    }
}

/// Skid-steer wheeled (after Husky): light, small wheels; fast on ways, slow and shaken off them.
pub fn wheeled() -> Behaviour {
    Behaviour {
        name: "wheeled",
        description: "Skid-steer wheeled platform, 50 kg, 1.0 × 0.7 m (after the paper's Husky)",
        locomotion: Locomotion::SkidSteer,
        mass_kg: 50.0,
        length_m: 1.0,
        width_m: 0.7,
        height_m: 0.4,
        max_speed_mps: 2.0,
        base_speed: table(&[
            (RO, 1.0),
            (DR, 0.95),
            (P, 0.9),
            (LV, 0.85),
            (AM, 0.6),
            (DV, 0.7),
            (MV, 0.55),
            (SL, 0.5),
            (HV, 0.42),
            (NF, 0.32),
        ]),
        roughness: table(&[
            (RO, 0.08),
            (DR, 0.35),
            (P, 0.4),
            (LV, 0.42),
            (AM, 0.5),
            (DV, 0.55),
            (MV, 0.6),
            (SL, 0.7),
            (HV, 0.75),
            (NF, 0.85),
        ]),
        sway: table(&[
            (RO, 0.005),
            (DR, 0.012),
            (P, 0.014),
            (LV, 0.015),
            (AM, 0.02),
            (DV, 0.022),
            (MV, 0.025),
            (SL, 0.03),
            (HV, 0.032),
            (NF, 0.04),
        ]),
        uphill_half_deg: 18.0,
        downhill_half_deg: 28.0,
        max_uphill_deg: 27.0,
        max_downhill_deg: 32.0,
        cannot: &[],
        speed_log_sd: 0.2,
        vibration_log_sd: 0.3,
        gait_hz: None,
        track_link_m: None,
        motor_hz: Some(44.0),
        max_failures: 14,
        intervention_every_s: 700.0,
    }
}

/// Legged (after Spot): fast and steady on ways, trips in high vegetation, cautious downhill.
pub fn legged() -> Behaviour {
    Behaviour {
        name: "legged",
        description: "Legged platform, 32 kg, 1.1 × 0.5 m (after the paper's Spot)",
        locomotion: Locomotion::Legged,
        mass_kg: 32.0,
        length_m: 1.1,
        width_m: 0.5,
        height_m: 0.7,
        max_speed_mps: 2.0,
        base_speed: table(&[
            (RO, 1.5),
            (DR, 1.45),
            (P, 1.4),
            (LV, 1.3),
            (AM, 1.1),
            (DV, 1.2),
            (MV, 0.9),
            (SL, 0.75),
            (HV, 0.4),
            (NF, 0.6),
        ]),
        roughness: table(&[
            (RO, 0.3),
            (DR, 0.25),
            (P, 0.24),
            (LV, 0.18),
            (AM, 0.22),
            (DV, 0.25),
            (MV, 0.3),
            (SL, 0.38),
            (HV, 0.45),
            (NF, 0.4),
        ]),
        sway: table(&[
            (RO, 0.012),
            (DR, 0.014),
            (P, 0.016),
            (LV, 0.016),
            (AM, 0.02),
            (DV, 0.02),
            (MV, 0.024),
            (SL, 0.03),
            (HV, 0.04),
            (NF, 0.03),
        ]),
        uphill_half_deg: 24.0,
        downhill_half_deg: 17.0,
        max_uphill_deg: 30.0,
        max_downhill_deg: 24.0,
        cannot: &[HV],
        speed_log_sd: 0.12,
        vibration_log_sd: 0.25,
        gait_hz: Some(1.7),
        track_link_m: None,
        motor_hz: None,
        max_failures: 12,
        intervention_every_s: 800.0,
    }
}

/// Double-Ackermann wheeled (after Mercator): big and fast on ways, cannot enter forest or
/// high vegetation, limited on slopes.
pub fn ackermann() -> Behaviour {
    Behaviour {
        name: "ackermann",
        description: "Double-Ackermann wheeled platform, 550 kg, 1.8 × 1.2 m (after the paper's Mercator)",
        locomotion: Locomotion::DoubleAckermann,
        mass_kg: 550.0,
        length_m: 1.8,
        width_m: 1.2,
        height_m: 1.2,
        max_speed_mps: 2.0,
        base_speed: table(&[
            (RO, 1.95),
            (DR, 1.8),
            (P, 1.2),
            (LV, 1.45),
            (AM, 1.05),
            (DV, 1.15),
            (MV, 0.75),
            (SL, 0.6),
            (HV, 0.3),
            (NF, 0.3),
        ]),
        roughness: table(&[
            (RO, 0.06),
            (DR, 0.22),
            (P, 0.3),
            (LV, 0.28),
            (AM, 0.34),
            (DV, 0.36),
            (MV, 0.45),
            (SL, 0.55),
            (HV, 0.6),
            (NF, 0.6),
        ]),
        sway: table(&[
            (RO, 0.003),
            (DR, 0.008),
            (P, 0.012),
            (LV, 0.01),
            (AM, 0.013),
            (DV, 0.014),
            (MV, 0.018),
            (SL, 0.022),
            (HV, 0.03),
            (NF, 0.03),
        ]),
        uphill_half_deg: 16.0,
        downhill_half_deg: 20.0,
        max_uphill_deg: 21.0,
        max_downhill_deg: 22.0,
        cannot: &[NF, HV],
        speed_log_sd: 0.16,
        vibration_log_sd: 0.3,
        gait_hz: None,
        track_link_m: None,
        motor_hz: Some(46.0),
        max_failures: 14,
        intervention_every_s: 1000.0,
    }
}

impl Behaviour {
    /// Expected speed [m/s] on land cover `lc` at directional slope `slope_deg` (before variability).
    pub fn speed(&self, lc: u8, slope_deg: f64) -> f64 {
        let base = self.base_speed[lc as usize];
        let half = if slope_deg >= 0.0 {
            self.uphill_half_deg
        } else {
            self.downhill_half_deg
        };
        // A mild downhill is a little faster; steeper slopes slow down either way.
        let bonus = if slope_deg < 0.0 {
            1.0 + 0.08 * (-slope_deg / 6.0).min(1.0)
        } else {
            1.0
        };
        (base * bonus / (1.0 + (slope_deg / half).powi(2))).min(self.max_speed_mps)
    }

    /// Whether the platform can traverse land cover `lc` at directional slope `slope_deg`.
    pub fn can(&self, lc: u8, slope_deg: f64) -> bool {
        self.base_speed[lc as usize] > 0.0
            && !self.cannot.contains(&lc)
            && slope_deg <= self.max_uphill_deg
            && slope_deg >= -self.max_downhill_deg
    }

    /// Vibration amplitude [rad/s] in the 20–35 Hz band at speed `v` on `lc`
    /// (the roughness table scaled by 0.25: amplitudes of 0.02–0.2 rad/s at 1 m/s).
    pub fn vibration(&self, lc: u8, v: f64) -> f64 {
        0.25 * self.roughness[lc as usize] * (0.25 + 0.75 * (v.max(0.0) / 1.0).powf(0.8))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uphill_and_downhill_slow_down_asymmetrically() {
        for b in all() {
            let flat = b.speed(RO, 0.0);
            assert!(b.speed(RO, 12.0) < flat);
            assert!(b.speed(RO, -12.0) < b.speed(RO, -2.0) * 1.01);
            assert!(
                (b.speed(RO, 12.0) - b.speed(RO, -12.0)).abs() > 1e-3,
                "{}",
                b.name
            );
            assert!(flat <= 2.0);
        }
    }

    #[test]
    fn hard_limits() {
        assert!(!ackermann().can(NF, 0.0));
        assert!(!legged().can(HV, 0.0));
        assert!(tracked().can(NF, 30.0));
        assert!(!wheeled().can(RO, 30.0));
        assert!(!tracked().can(code::L, 0.0));
    }
}
