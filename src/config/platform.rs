//! `platforms/<name>.toml`: what a platform is and how its recordings become a cost table
//! (window, features, GMM filter here; table, cost and map in `table.rs`; validation in
//! `validation.rs`). Each section has one `Default` (the paper's values from [`super::paper`])
//! and checks its own ranges.

use super::{Checks, CostConfig, MapConfig, TableConfig, ValidationConfig, paper, read_toml};
use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a platform moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Locomotion {
    /// Tracks (e.g. a tracked carrier).
    Tracked,
    /// Skid-steered wheels.
    SkidSteer,
    /// Legs.
    Legged,
    /// Steered front and rear axles.
    DoubleAckermann,
    /// Steered front axle.
    Ackermann,
    /// Anything else.
    Other,
}

/// The features a cost can be built from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureName {
    /// Speed over ground [m/s]; lower is worse, so it is inverted at normalisation.
    Velocity,
    /// Spectral arc length of the gyro signal; more negative is worse, so it is negated.
    Smoothness,
    /// sqrt of the roll-angle variance over the window [rad]; higher is worse.
    Stability,
}

impl FeatureName {
    /// All features, in table order.
    pub const ALL: [FeatureName; 3] = [
        FeatureName::Velocity,
        FeatureName::Smoothness,
        FeatureName::Stability,
    ];

    /// The name used in configs and file columns.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureName::Velocity => "velocity",
            FeatureName::Smoothness => "smoothness",
            FeatureName::Stability => "stability",
        }
    }
}

/// The platform itself: what it is, for the report and for sanity checks on the data.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformInfo {
    /// Short name used for folders and report headings.
    pub name: String,
    /// One line a reader understands.
    #[serde(default)]
    pub description: String,
    /// How it moves.
    pub locomotion: Locomotion,
    /// Mass [kg].
    pub mass_kg: f64,
    /// Length [m].
    pub length_m: f64,
    /// Width [m].
    pub width_m: f64,
    /// Height [m], if known.
    #[serde(default)]
    pub height_m: Option<f64>,
    /// Speed limit during recording [m/s]; faster samples are flagged as implausible.
    pub max_speed_mps: f64,
    /// Steepest directional slope [deg] the platform may be driven on, as its maker or its
    /// operators declare it (optional; the survey planner never sends it steeper).
    #[serde(default)]
    pub max_slope_deg: Option<f64>,
}

/// The common time grid of the features: samples every `period_s` over `[t − before_s, t + after_s]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindowConfig {
    /// T [s], default 1.
    pub period_s: f64,
    /// a [s]; T/2 when not given (read it with [`WindowConfig::before_s`]).
    #[serde(rename = "before_s")]
    pub before: Option<f64>,
    /// b [s]; T/2 when not given (read it with [`WindowConfig::after_s`]).
    #[serde(rename = "after_s")]
    pub after: Option<f64>,
    /// A gap is a time step longer than this many nominal sensor periods (default 3).
    pub gap_periods: f64,
    /// A sample whose net displacement over its window, divided by the window's duration, is
    /// below this [m/s] is standing still and dropped as `stationary` (default 0.1; 0 turns the
    /// rule off, docs/method.md). A window without any displacement has no heading and is
    /// dropped whatever this is.
    pub min_speed_mps: f64,
}

impl Default for WindowConfig {
    fn default() -> Self {
        Self {
            period_s: paper::PERIOD_S,
            before: None,
            after: None,
            gap_periods: 3.0,
            min_speed_mps: 0.1,
        }
    }
}

impl WindowConfig {
    /// a [s]: the window's reach before its grid time (T/2 unless the config sets it).
    pub fn before_s(&self) -> f64 {
        self.before.unwrap_or(self.period_s / 2.0)
    }

    /// b [s]: the window's reach after its grid time (T/2 unless the config sets it).
    pub fn after_s(&self) -> f64 {
        self.after.unwrap_or(self.period_s / 2.0)
    }
}

/// How the velocity feature is estimated from a window's GNSS fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityEstimator {
    /// Path length of the fixes over the window's duration (the paper's distance over time):
    /// position noise adds length (+7 % at 1.5 m/s with 2 cm white noise at 20 Hz).
    PathLength,
    /// The speed of a least-squares straight line through the window's fixes (x and y against
    /// t): white noise averages out instead of adding length.
    LineFit,
    /// The receiver's own speed (GNSS column `speed_mps`, Doppler-based on most receivers),
    /// averaged over the window, where the recording carries it; else the line fit
    /// (locomap's default).
    Receiver,
    /// The wheels' speed (wheel odometry: GNSS column `wheel_speed_mps`, or a bag's
    /// `nav_msgs/Odometry` on `velocity_topic`), averaged over the window. Wheel speed is not
    /// ground speed: where wheels slip it is higher than the robot moves, so slip shows as
    /// speed, not as the loss of it the velocity feature measures. Never under `--paper`; a
    /// recording without wheel speeds is refused.
    Wheel,
}

/// Which smoothness measure to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothnessMethod {
    /// Spectral arc length over a fixed band (the paper's choice).
    Sal,
    /// The reference SPARC (adaptive cut-off by amplitude threshold).
    Sparc,
}

/// Feature extraction settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureConfig {
    /// Features computed for this platform.
    pub enabled: Vec<FeatureName>,
    /// How speed over ground is estimated from the window's fixes.
    pub velocity_estimator: VelocityEstimator,
    /// SAL over a fixed band (the paper) or the reference SPARC.
    pub smoothness_method: SmoothnessMethod,
    /// SAL band [Hz], default [20, 35].
    pub sal_band_hz: [f64; 2],
    /// SPARC low-pass cut-off [Hz], default 10.
    pub sparc_cutoff_hz: f64,
    /// SPARC amplitude threshold, default 0.05.
    pub sparc_amplitude_threshold: f64,
    /// Zero padding: FFT length 2^(ceil(log2 N) + padlevel), default 4.
    pub padlevel: u32,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self {
            // The paper's two features; stability (beyond the paper) when a platform enables it.
            enabled: vec![FeatureName::Velocity, FeatureName::Smoothness],
            velocity_estimator: VelocityEstimator::Receiver,
            smoothness_method: SmoothnessMethod::Sal,
            sal_band_hz: paper::SAL_BAND_HZ,
            sparc_cutoff_hz: 10.0,
            sparc_amplitude_threshold: 0.05,
            padlevel: 4,
        }
    }
}

/// GMM outlier filter settings (per sensor).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GmmConfig {
    /// Mixture components G, default 1.
    pub components: usize,
    /// Density threshold λ, default 0.01.
    pub density_threshold: f64,
    /// z-score each feature before fitting, default true.
    pub zscore: bool,
    /// Seed of the mixture fit.
    pub seed: u64,
    /// Turn the filter off.
    pub enabled: bool,
}

impl Default for GmmConfig {
    fn default() -> Self {
        Self {
            components: paper::GMM_COMPONENTS,
            density_threshold: paper::GMM_DENSITY_THRESHOLD,
            zscore: true,
            seed: DEFAULT_SEED,
            enabled: true,
        }
    }
}

/// `platforms/<name>.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    /// The method its table is built by (`method = "paper"` for the paper's configuration).
    #[serde(default)]
    pub method: super::Method,
    /// What the platform is (`[platform]`).
    pub platform: PlatformInfo,
    /// The feature grid (`[window]`).
    #[serde(default)]
    pub window: WindowConfig,
    /// Feature extraction (`[features]`).
    #[serde(default)]
    pub features: FeatureConfig,
    /// The outlier filter (`[gmm]`).
    #[serde(default)]
    pub gmm: GmmConfig,
    /// Binning and filling (`[table]`).
    #[serde(default)]
    pub table: TableConfig,
    /// The cost function (`[cost]`).
    #[serde(default)]
    pub cost: CostConfig,
    /// The layered map (`[map]`).
    #[serde(default)]
    pub map: MapConfig,
    /// Held-out validation (`[validation]`).
    #[serde(default)]
    pub validation: ValidationConfig,
}

impl PlatformConfig {
    /// The paper's defaults for a platform nobody described (used when `--platform` is omitted).
    pub fn generic() -> Self {
        Self {
            method: super::Method::default(),
            platform: PlatformInfo {
                name: "generic".into(),
                description: "defaults of the method (no platform config given)".into(),
                locomotion: Locomotion::Other,
                mass_kg: 0.0,
                length_m: 0.0,
                width_m: 0.0,
                height_m: None,
                max_speed_mps: 0.0, // unknown: no implausible-speed check
                max_slope_deg: None,
            },
            window: WindowConfig::default(),
            features: FeatureConfig::default(),
            gmm: GmmConfig::default(),
            table: TableConfig::default(),
            cost: CostConfig::default(),
            map: MapConfig::default(),
            validation: ValidationConfig::default(),
        }
    }

    /// Reads and validates a platform config.
    pub fn load(path: &Path) -> Result<Self> {
        let cfg: Self = read_toml(path)?;
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// The configuration a platform's table is built by: the file at `path`, then the method
    /// that applies to it (`run_method`, a run config's `method` or `--paper`, else the file's
    /// own `method`) through [`PlatformConfig::with_method`]. Every command that reads a
    /// platform config (`features`, `ingest`, `table`, `run`, `survey`, `table update`) takes it
    /// from here.
    pub fn effective(path: &Path, run_method: Option<super::Method>) -> Result<Self> {
        let loaded = Self::load(path)?;
        let method = run_method.unwrap_or(loaded.method);
        Ok(loaded.with_method(method))
    }

    /// Checks every value against its allowed range, section by section.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        self.platform.check(&mut c);
        self.window.check(&mut c);
        self.features.check(&mut c);
        self.gmm.check(&mut c);
        self.table.check(&mut c);
        self.cost.check(&mut c, &self.features.enabled);
        self.map.check(&mut c);
        self.validation.check(&mut c);
        c.finish()
    }

    /// Number of slope classes.
    pub fn slope_class_count(&self) -> usize {
        self.table.slope_edges_deg.len() - 1
    }
}

impl PlatformInfo {
    fn check(&self, c: &mut Checks) {
        let p = self;
        if p.name.is_empty()
            || !p
                .name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
        {
            c.fail(format!(
                "platform.name = {:?}: must be non-empty letters, digits, '_' or '-'",
                p.name
            ));
        }
        c.positive("platform.mass_kg", p.mass_kg);
        c.positive("platform.length_m", p.length_m);
        c.positive("platform.width_m", p.width_m);
        if let Some(h) = p.height_m {
            c.positive("platform.height_m", h);
        }
        c.range("platform.max_speed_mps", p.max_speed_mps, 0.01, 50.0);
        if let Some(m) = p.max_slope_deg {
            c.range("platform.max_slope_deg", m, 1.0, 90.0);
        }
    }
}

impl WindowConfig {
    fn check(&self, c: &mut Checks) {
        let w = self;
        c.range("window.period_s", w.period_s, 0.05, 60.0);
        c.range("window.before_s", w.before_s(), 0.0, 60.0);
        c.range("window.after_s", w.after_s(), 0.0, 60.0);
        if w.before_s() + w.after_s() <= 0.0 {
            c.fail("window.before_s + window.after_s must be > 0".into());
        }
        c.range("window.gap_periods", w.gap_periods, 1.0, 1000.0);
        c.range("window.min_speed_mps", w.min_speed_mps, 0.0, 10.0);
    }
}

impl FeatureConfig {
    fn check(&self, c: &mut Checks) {
        let f = self;
        if f.enabled.is_empty() {
            c.fail("features.enabled: at least one feature is needed".into());
        }
        let [lo, hi] = f.sal_band_hz;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
            c.fail(format!(
                "features.sal_band_hz = [{lo}, {hi}]: must be [low, high] with 0 ≤ low < high"
            ));
        }
        c.positive("features.sparc_cutoff_hz", f.sparc_cutoff_hz);
        c.range(
            "features.sparc_amplitude_threshold",
            f.sparc_amplitude_threshold,
            1e-6,
            1.0,
        );
        if f.padlevel > 8 {
            c.fail(format!(
                "features.padlevel = {}: must be in [0, 8]",
                f.padlevel
            ));
        }
    }
}

impl GmmConfig {
    fn check(&self, c: &mut Checks) {
        let g = self;
        if g.components == 0 || g.components > 16 {
            c.fail(format!(
                "gmm.components = {}: must be in [1, 16]",
                g.components
            ));
        }
        c.range("gmm.density_threshold", g.density_threshold, 0.0, 1.0);
    }
}

/// Seed of every random choice when a config gives none.
pub(crate) const DEFAULT_SEED: u64 = 42;
