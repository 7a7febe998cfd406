//! Ground truth of a behaviour model: the expected raw features (speed, SAL, stability) of
//! every land cover × slope class, by Monte Carlo through the same IMU synthesiser and the same
//! feature code the pipeline uses. Normalised with the pipeline's scaling they give the true
//! cost table, so recovery error can be measured.

use super::drive::RATE_HZ;
use super::platforms::Behaviour;
use super::sensors::{ImuInput, ImuSynth};
use locomap::features::{SpectralArcLength, roll_stability};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Expected raw features of one class.
#[derive(Debug, Clone)]
pub struct TruthRow {
    pub land_cover: String,
    pub code: u8,
    pub slope_class: i32,
    pub traversable: bool,
    pub speed_mps: f64,
    pub sal: f64,
    pub stability: f64,
    pub windows: usize,
}

/// Monte-Carlo windows per class.
pub const WINDOWS: usize = 60;

/// Truth for every traversable land cover (code, abbreviation) and slope class of `edges`.
/// Slopes are drawn uniformly within each class; the outer classes are truncated to ±30°.
pub fn truth(
    p: &Behaviour,
    land_covers: &[(u8, &str)],
    edges: &[f64],
    band_hz: [f64; 2],
    seed: u64,
) -> Vec<TruthRow> {
    let classes = locomap::terrain::slope_classes(edges);
    let mut sal = SpectralArcLength::new(4);
    let mut rows = Vec::new();
    for &(code, abbr) in land_covers {
        for (k, &class) in classes.iter().enumerate() {
            let (lo, hi) = (edges[k].max(-30.0), edges[k + 1].min(30.0));
            let mut rng =
                Xoshiro256PlusPlus::seed_from_u64(seed ^ ((code as u64) << 8) ^ (k as u64));
            let (mut n, mut sv, mut ss, mut st) = (0usize, 0.0, 0.0, 0.0);
            for _ in 0..WINDOWS * 4 {
                if n == WINDOWS {
                    break;
                }
                let slope = lo + (hi - lo) * rng.gen_range(0.0..1.0);
                if !p.can(code, slope) {
                    continue;
                }
                let (v, s, stab) = window(p, code, slope, band_hz, &mut sal, &mut rng);
                sv += v;
                ss += s;
                st += stab;
                n += 1;
            }
            let traversable = n >= WINDOWS / 4;
            let d = n.max(1) as f64;
            rows.push(TruthRow {
                land_cover: abbr.to_string(),
                code,
                slope_class: class,
                traversable,
                speed_mps: if traversable { sv / d } else { f64::NAN },
                sal: if traversable { ss / d } else { f64::NAN },
                stability: if traversable { st / d } else { f64::NAN },
                windows: n,
            });
        }
    }
    rows
}

/// One steady 1 s window after 3 s of settling: mean speed, SAL (mean of three axes), stability.
fn window(
    p: &Behaviour,
    code: u8,
    slope_deg: f64,
    band: [f64; 2],
    sal: &mut SpectralArcLength,
    rng: &mut Xoshiro256PlusPlus,
) -> (f64, f64, f64) {
    let mut synth = ImuSynth::new(rng);
    let n = RATE_HZ as usize;
    let rho = (-1.0 / RATE_HZ / 3.0f64).exp();
    let mut ar = p.speed_log_sd * crate::sensors_gauss(rng);
    let mut speed = p.speed(code, slope_deg) * ar.exp();
    let cross = 0.08 * crate::sensors_gauss(rng);
    let mut axes = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut vsum = 0.0;
    for k in 0..4 * n {
        ar = rho * ar + (1.0 - rho * rho).sqrt() * p.speed_log_sd * crate::sensors_gauss(rng);
        let target = (p.speed(code, slope_deg) * ar.exp()).clamp(0.05, p.max_speed_mps);
        let prev = speed;
        speed += (target - speed) * (1.0 / RATE_HZ / 0.8);
        let input = ImuInput {
            speed_mps: speed,
            accel_mps2: (speed - prev) * RATE_HZ,
            yaw_rate: 0.0,
            pitch: slope_deg.to_radians(),
            roll: cross,
            land_cover: code,
            intervention: false,
        };
        let r = synth.step(p, &input, rng);
        if k >= 3 * n {
            let j = k - 3 * n;
            for a in 0..3 {
                axes[a][j] = r[a];
            }
            vsum += speed;
        }
    }
    let s = axes.iter().map(|x| sal.sal(x, RATE_HZ, band)).sum::<f64>() / 3.0;
    (vsum / n as f64, s, roll_stability(&axes[0], RATE_HZ))
}
