//! Sensor synthesis from the true states: IMU at 100 Hz (terrain attitude, turning, sway,
//! band-limited vibration that grows with roughness, platform signatures, noise and bias) and
//! GNSS at 20 Hz (RTK noise, multi-metre jumps lasting seconds, dropouts).

use super::drive::{RATE_HZ, State};
use super::platforms::Behaviour;
use rand::Rng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::TAU;

const G: f64 = 9.81;
const DT: f64 = 1.0 / RATE_HZ;

fn gauss(rng: &mut Xoshiro256PlusPlus) -> f64 {
    Normal::new(0.0, 1.0).map(|n| n.sample(rng)).unwrap_or(0.0)
}

/// RBJ band-pass biquad (constant 0 dB peak gain).
#[derive(Clone)]
struct Biquad {
    b0: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    x1: f64,
    x2: f64,
    y1: f64,
    y2: f64,
}

impl Biquad {
    fn bandpass(f0: f64, q: f64, fs: f64) -> Self {
        let w0 = TAU * f0 / fs;
        let alpha = w0.sin() / (2.0 * q);
        let a0 = 1.0 + alpha;
        Self {
            b0: alpha / a0,
            b2: -alpha / a0,
            a1: -2.0 * w0.cos() / a0,
            a2: (1.0 - alpha) / a0,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }
    fn step(&mut self, x: f64) -> f64 {
        let y = self.b0 * x + self.b2 * self.x2 - self.a1 * self.y1 - self.a2 * self.y2;
        self.x2 = self.x1;
        self.x1 = x;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// First-order low-pass state.
#[derive(Clone, Copy, Default)]
struct Lag(f64);
impl Lag {
    fn step(&mut self, target: f64, tau: f64) -> f64 {
        self.0 += (target - self.0) * (DT / tau.max(DT));
        self.0
    }
}

/// Inputs of one IMU tick.
#[derive(Clone, Copy)]
pub struct ImuInput {
    pub speed_mps: f64,
    pub accel_mps2: f64,
    pub yaw_rate: f64,
    pub pitch: f64,
    pub roll: f64,
    pub land_cover: u8,
    pub intervention: bool,
}

/// Stateful IMU synthesiser for one platform.
pub struct ImuSynth {
    vib: [Biquad; 3],
    impact: [Biquad; 2],
    sway: [Biquad; 2],
    vib_mod: f64,
    /// Chassis attitude follows the terrain through two cascaded lags (a smooth, second-order
    /// response: the terrain's cell-to-cell steps must not put broadband energy into the rates).
    pitch: [Lag; 2],
    roll: [Lag; 2],
    /// Turning rate through the same smooth response (τ = 0.3 s): steering is not a step.
    yaw: [Lag; 2],
    prev_pitch: f64,
    prev_roll: f64,
    phase_gait: f64,
    phase_track: f64,
    phase_motor: f64,
    phase_body: [f64; 3],
    bias: [f64; 3],
    first: bool,
}

/// Gain that turns unit white noise through the band-pass into unit RMS.
fn bp_gain(q: f64) -> f64 {
    // Noise bandwidth of the RBJ band-pass ≈ π f0 / (2Q) of the fs/2 spectrum.
    let bw = std::f64::consts::PI * 27.0 / (2.0 * q);
    (RATE_HZ / 2.0 / bw).sqrt()
}

impl ImuSynth {
    pub fn new(rng: &mut Xoshiro256PlusPlus) -> Self {
        let fs = RATE_HZ;
        Self {
            vib: [
                Biquad::bandpass(27.0, 0.9, fs),
                Biquad::bandpass(26.0, 0.9, fs),
                Biquad::bandpass(28.0, 0.9, fs),
            ],
            impact: [
                Biquad::bandpass(31.0, 4.0, fs),
                Biquad::bandpass(29.0, 4.0, fs),
            ],
            sway: [
                Biquad::bandpass(1.4, 1.5, fs),
                Biquad::bandpass(1.1, 1.5, fs),
            ],
            vib_mod: 0.0,
            pitch: [Lag::default(), Lag::default()],
            roll: [Lag::default(), Lag::default()],
            yaw: [Lag::default(), Lag::default()],
            prev_pitch: 0.0,
            prev_roll: 0.0,
            phase_gait: 0.0,
            phase_track: 0.0,
            phase_motor: 0.0,
            phase_body: [
                rng.gen_range(0.0..1.0),
                rng.gen_range(0.0..1.0),
                rng.gen_range(0.0..1.0),
            ],
            bias: [0.003 * gauss(rng), 0.003 * gauss(rng), 0.002 * gauss(rng)],
            first: true,
        }
    }

    /// One tick: returns (gx, gy, gz) [rad/s] roll, pitch, yaw rates and (ax, ay, az) [m/s²].
    ///
    /// Long: one 100 Hz step of the IMU model, the terms in the order they are added; splitting it would hide that order, which the seeded output depends on.
    pub fn step(&mut self, p: &Behaviour, x: &ImuInput, rng: &mut Xoshiro256PlusPlus) -> [f64; 6] {
        let v = x.speed_mps.max(0.0);
        let tau = (p.length_m / v.max(0.2)).clamp(0.2, 3.0);
        if self.first {
            self.pitch = [Lag(x.pitch), Lag(x.pitch)];
            self.roll = [Lag(x.roll), Lag(x.roll)];
            self.yaw = [Lag(x.yaw_rate), Lag(x.yaw_rate)];
        }
        let y1 = self.yaw[0].step(x.yaw_rate, 0.15);
        let yaw_rate = self.yaw[1].step(y1, 0.15);
        let p1 = self.pitch[0].step(x.pitch, tau / 2.0);
        let pitch = self.pitch[1].step(p1, tau / 2.0);
        let r1 = self.roll[0].step(x.roll, tau / 2.0);
        let roll = self.roll[1].step(r1, tau / 2.0);
        if self.first {
            self.prev_pitch = pitch;
            self.prev_roll = roll;
            self.first = false;
        }
        let (dpitch, droll) = ((pitch - self.prev_pitch) / DT, (roll - self.prev_roll) / DT);
        self.prev_pitch = pitch;
        self.prev_roll = roll;

        // Vibration: AR(1) log-amplitude modulation, band-passed white noise.
        let rho = (-DT / 2.0f64).exp();
        self.vib_mod =
            rho * self.vib_mod + (1.0 - rho * rho).sqrt() * p.vibration_log_sd * gauss(rng);
        let amp = p.vibration(x.land_cover, v) * self.vib_mod.exp() * bp_gain(0.9);
        let mut vib = [0.0; 3];
        for (k, f) in self.vib.iter_mut().enumerate() {
            vib[k] = amp * f.step(gauss(rng));
        }
        // Sway: slow rocking on uneven ground, angle amplitude from the model; rate = d/dt.
        let sway_amp = p.sway[x.land_cover as usize] * (0.3 + 0.7 * v.min(1.5));
        let sway_roll = sway_amp * bp_gain(1.5) * 0.35 * TAU * 1.4 * self.sway[0].step(gauss(rng));
        let sway_pitch =
            0.6 * sway_amp * bp_gain(1.5) * 0.35 * TAU * 1.1 * self.sway[1].step(gauss(rng));

        let mut sig = [0.0; 3];
        // Body motion while driving: steering corrections and suspension pitching near 1–2 Hz.
        // It dominates the gyro spectrum, so SAL measures the in-band vibration against it.
        for (k, ph) in self.phase_body.iter_mut().enumerate() {
            let f = [1.3, 1.7, 0.9][k] * (1.0 + 0.1 * gauss(rng) * DT.sqrt());
            *ph = (*ph + f * DT).fract();
            sig[k] += [0.1, 0.3, 0.3][k] * (0.3 + 0.7 * v.min(1.5)) * (TAU * *ph).sin();
        }
        // Platform signatures.
        if let Some(gait) = p.gait_hz {
            let f = gait * (0.7 + 0.3 * v);
            self.phase_gait = (self.phase_gait + f * DT).fract();
            let ph = TAU * self.phase_gait;
            for h in 1..=6 {
                let a = 0.12 / (h * h) as f64;
                sig[0] += a * (h as f64 * ph).sin();
                sig[1] += 0.7 * a * (h as f64 * ph + 0.7).cos();
            }
            // Foot strikes twice per cycle excite a body resonance near 30 Hz; harder ground rings more.
            let strike = if (self.phase_gait * 2.0).fract() < f * DT * 2.0 {
                1.0
            } else {
                0.0
            };
            let hard = 0.3 + p.roughness[x.land_cover as usize];
            sig[0] += 0.45 * hard * self.impact[0].step(strike * 10.0);
            sig[1] += 0.45 * hard * self.impact[1].step(strike * 10.0);
        }
        if let Some(link) = p.track_link_m {
            let f = v / link;
            self.phase_track = (self.phase_track + f * DT).fract();
            let ph = TAU * self.phase_track;
            let hard = if matches!(x.land_cover, 3..=5) {
                1.0
            } else {
                0.4
            };
            sig[1] += hard * 0.05 * v * (ph.sin() + 0.5 * (2.0 * ph).sin());
        }
        if let Some(m) = p.motor_hz {
            self.phase_motor = (self.phase_motor + m * DT).fract();
            sig[2] += 0.01 * v * (TAU * self.phase_motor).sin();
        }
        // Operator handling during interventions: large, irregular rates.
        let handling = if x.intervention { 0.4 } else { 0.0 };
        let noise = 0.004;
        let gx = droll
            + sway_roll
            + vib[0]
            + sig[0]
            + handling * gauss(rng)
            + noise * gauss(rng)
            + self.bias[0];
        let gy = dpitch
            + sway_pitch
            + vib[1]
            + sig[1]
            + handling * gauss(rng)
            + noise * gauss(rng)
            + self.bias[1];
        let gz = yaw_rate
            + 0.5 * vib[2]
            + sig[2]
            + handling * gauss(rng)
            + noise * gauss(rng)
            + self.bias[2];
        let ax = x.accel_mps2 + G * pitch.sin() + 2.0 * vib[1] + 0.02 * gauss(rng);
        let ay = v * yaw_rate - G * roll.sin() * pitch.cos() + 2.0 * vib[0] + 0.02 * gauss(rng);
        let az = G * roll.cos() * pitch.cos() + 4.0 * (vib[0] + vib[1]) + 0.03 * gauss(rng);
        [gx, gy, gz, ax, ay, az]
    }
}

/// IMU rows (t, gx, gy, gz, ax, ay, az) for a drive.
pub fn imu(states: &[State], p: &Behaviour, rng: &mut Xoshiro256PlusPlus) -> Vec<[f64; 7]> {
    let mut synth = ImuSynth::new(rng);
    let mut out = Vec::with_capacity(states.len());
    for (k, s) in states.iter().enumerate() {
        let prev = if k > 0 { states[k - 1] } else { *s };
        let dh =
            ((s.heading_deg - prev.heading_deg + 540.0).rem_euclid(360.0) - 180.0).to_radians();
        let input = ImuInput {
            speed_mps: s.speed_mps,
            accel_mps2: (s.speed_mps - prev.speed_mps) / DT,
            yaw_rate: -dh / DT, // heading clockwise, yaw rate counter-clockwise positive (z up)
            pitch: s.pitch,
            roll: s.roll,
            land_cover: s.land_cover,
            intervention: s.intervention,
        };
        let r = synth.step(p, &input, rng);
        out.push([s.t, r[0], r[1], r[2], r[3], r[4], r[5]]);
    }
    out
}

/// GNSS fixes (t, u, v, z) in local metres at 20 Hz with noise, jumps and dropouts.
/// `height` gives the terrain elevation at (u, v); `white` makes the 2 cm position noise white
/// instead of correlated (the same random draws, so the rest of the world is unchanged).
/// Returns the fixes and the number of dropouts.
pub fn gnss(
    states: &[State],
    height: impl Fn(f64, f64) -> f64,
    white: bool,
    rng: &mut Xoshiro256PlusPlus,
) -> (Vec<[f64; 4]>, usize) {
    let mut out = Vec::with_capacity(states.len() / 5 + 1);
    let (mut jump_left, mut jump) = (0.0f64, (0.0, 0.0));
    let mut drop_left = 0.0f64;
    let mut dropouts = 0;
    let dt = 0.05;
    // RTK noise is correlated in time (multipath, atmosphere): AR(1) with τ = 3 s, sd 2 cm,
    // so it does not inflate the path length the way white noise at 20 Hz would.
    let rho = if white { 0.0 } else { (-dt / 3.0f64).exp() };
    let innov = 0.02 * (1.0 - rho * rho).sqrt();
    let (mut nu, mut nv) = (0.02 * gauss(rng), 0.02 * gauss(rng));
    for s in states.iter().step_by(5) {
        if drop_left > 0.0 {
            drop_left -= dt;
            continue;
        }
        if rng.gen_range(0.0..1.0) < dt / 500.0 {
            drop_left = 1.0 + 14.0 * rng.gen_range(0.0..1.0);
            dropouts += 1;
            continue;
        }
        if jump_left <= 0.0 && rng.gen_range(0.0..1.0) < dt / 300.0 {
            jump_left = 2.0 + 4.0 * rng.gen_range(0.0..1.0);
            let (a, m) = (
                TAU * rng.gen_range(0.0..1.0),
                2.0 + 6.0 * rng.gen_range(0.0..1.0),
            );
            jump = (m * a.cos(), m * a.sin());
        }
        let (ju, jv) = if jump_left > 0.0 {
            jump_left -= dt;
            jump
        } else {
            (0.0, 0.0)
        };
        nu = rho * nu + innov * gauss(rng);
        nv = rho * nv + innov * gauss(rng);
        let u = s.u + ju + nu;
        let v = s.v + jv + nv;
        let z = height(s.u, s.v) + 0.8 + 0.03 * gauss(rng);
        out.push([s.t, u, v, z]);
    }
    (out, dropouts)
}
