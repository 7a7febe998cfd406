//! Platform, site and run configs: TOML files read with serde and validated on load.
//!
//! Unknown keys and wrong types are rejected by serde (`deny_unknown_fields`) with the line and
//! column; out-of-range values are rejected by `validate` naming the key and what is allowed.
//! Paths inside a config are relative to the config file's folder.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Reads and parses a TOML file into `T`, with errors naming the file, line and key.
fn read_toml<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    toml::from_str(&text).map_err(|e| {
        let place = e
            .span()
            .map(|s| {
                let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                format!("line {line}: ")
            })
            .unwrap_or_default();
        Error::config(path, format!("{place}{}", e.message()))
    })
}

/// Collects range violations as "key = value: must be ..." messages.
struct Checks<'a> {
    path: &'a Path,
    problems: Vec<String>,
}

impl<'a> Checks<'a> {
    fn new(path: &'a Path) -> Self {
        Self {
            path,
            problems: Vec::new(),
        }
    }
    fn range(&mut self, key: &str, value: f64, lo: f64, hi: f64) {
        if !(value.is_finite() && value >= lo && value <= hi) {
            self.problems
                .push(format!("{key} = {value}: must be in [{lo}, {hi}]"));
        }
    }
    fn positive(&mut self, key: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.problems
                .push(format!("{key} = {value}: must be a positive number"));
        }
    }
    fn fail(&mut self, msg: String) {
        self.problems.push(msg);
    }
    fn finish(self) -> Result<()> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(Error::config(self.path, self.problems.join("; ")))
        }
    }
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

fn parent_of(path: &Path) -> PathBuf {
    path.parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

// ---------------------------------------------------------------------------------------------
// Platform
// ---------------------------------------------------------------------------------------------

/// How a platform moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Locomotion {
    Tracked,
    SkidSteer,
    Legged,
    DoubleAckermann,
    Ackermann,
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
    pub locomotion: Locomotion,
    pub mass_kg: f64,
    pub length_m: f64,
    pub width_m: f64,
    #[serde(default)]
    pub height_m: Option<f64>,
    /// Speed limit during recording [m/s]; faster samples are flagged as implausible.
    pub max_speed_mps: f64,
}

/// The common time grid of the features: samples every `period_s` over `[t − before_s, t + after_s]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowConfig {
    /// T [s], default 1.
    #[serde(default = "d_one")]
    pub period_s: f64,
    /// a [s], default T/2.
    #[serde(default = "d_half")]
    pub before_s: f64,
    /// b [s], default T/2.
    #[serde(default = "d_half")]
    pub after_s: f64,
    /// A gap is a time step longer than this many nominal sensor periods (default 3).
    #[serde(default = "d_gap")]
    pub gap_periods: f64,
    /// A sample whose net displacement over its window, divided by the window's duration, is
    /// below this [m/s] is standing still and dropped as `stationary` (default 0.1).
    #[serde(default = "d_min_speed")]
    pub min_speed_mps: f64,
}

fn d_min_speed() -> f64 {
    0.1
}

impl Default for WindowConfig {
    fn default() -> Self {
        Self {
            period_s: 1.0,
            before_s: 0.5,
            after_s: 0.5,
            gap_periods: 3.0,
            min_speed_mps: 0.1,
        }
    }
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
#[serde(deny_unknown_fields)]
pub struct FeatureConfig {
    /// Features computed for this platform.
    #[serde(default = "d_features")]
    pub enabled: Vec<FeatureName>,
    #[serde(default = "d_sal")]
    pub smoothness_method: SmoothnessMethod,
    /// SAL band [Hz], default [20, 35].
    #[serde(default = "d_band")]
    pub sal_band_hz: [f64; 2],
    /// SPARC low-pass cut-off [Hz], default 10.
    #[serde(default = "d_fc")]
    pub sparc_cutoff_hz: f64,
    /// SPARC amplitude threshold, default 0.05.
    #[serde(default = "d_amp")]
    pub sparc_amplitude_threshold: f64,
    /// Zero padding: FFT length 2^(ceil(log2 N) + padlevel), default 4.
    #[serde(default = "d_pad")]
    pub padlevel: u32,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self {
            enabled: d_features(),
            smoothness_method: SmoothnessMethod::Sal,
            sal_band_hz: d_band(),
            sparc_cutoff_hz: d_fc(),
            sparc_amplitude_threshold: d_amp(),
            padlevel: d_pad(),
        }
    }
}

/// GMM outlier filter settings (per sensor).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GmmConfig {
    /// Mixture components G, default 1.
    #[serde(default = "d_one_usize")]
    pub components: usize,
    /// Density threshold λ, default 0.01.
    #[serde(default = "d_lambda")]
    pub density_threshold: f64,
    /// z-score each feature before fitting, default true.
    #[serde(default = "d_true")]
    pub zscore: bool,
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// Turn the filter off.
    #[serde(default = "d_true")]
    pub enabled: bool,
}

impl Default for GmmConfig {
    fn default() -> Self {
        Self {
            components: 1,
            density_threshold: 0.01,
            zscore: true,
            seed: d_seed(),
            enabled: true,
        }
    }
}

/// How bins are aggregated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    Mean,
    Median,
}

/// How features are scaled into [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// Min–max over the platform's training samples (the paper's "feature scaling").
    MinMax,
}

/// Cost table settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableConfig {
    /// ε: a bin with fewer samples is "insufficient", default 6.
    #[serde(default = "d_eps")]
    pub min_samples: usize,
    #[serde(default = "d_mean")]
    pub aggregate: Aggregate,
    #[serde(default = "d_minmax")]
    pub normalisation: Normalisation,
    /// Slope-class edges [deg], increasing; classes are numbered so that the class containing 0° is 0.
    #[serde(default = "d_edges")]
    pub slope_edges_deg: Vec<f64>,
    /// Extrapolate along the slope axis past the last known class, default true.
    #[serde(default = "d_true")]
    pub extrapolate: bool,
    /// Cost of a class that stays unknown after filling, default 1.
    #[serde(default = "d_one")]
    pub fallback_cost: f64,
    /// Drop samples whose window starts or ends on another land cover than its centre
    /// (boundary windows mix two classes), default true.
    #[serde(default = "d_true")]
    pub drop_mixed_land_cover: bool,
}

impl Default for TableConfig {
    fn default() -> Self {
        Self {
            min_samples: 6,
            aggregate: Aggregate::Mean,
            normalisation: Normalisation::MinMax,
            slope_edges_deg: d_edges(),
            extrapolate: true,
            fallback_cost: 1.0,
            drop_mixed_land_cover: true,
        }
    }
}

/// Cost function settings (Eq. 6–7).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostConfig {
    /// Which entry of `profiles` is used.
    #[serde(default = "d_profile")]
    pub profile: String,
    /// Safety limit ρ per feature: a class with any L ≥ ρ costs 1. Default 0.95 each.
    #[serde(default = "d_limits")]
    pub limits: BTreeMap<FeatureName, f64>,
    /// Weight profiles: name → feature → weight.
    #[serde(default = "d_profiles")]
    pub profiles: BTreeMap<String, BTreeMap<FeatureName, f64>>,
}

impl Default for CostConfig {
    fn default() -> Self {
        Self {
            profile: d_profile(),
            limits: d_limits(),
            profiles: d_profiles(),
        }
    }
}

impl CostConfig {
    /// The weights of the selected profile (missing features weigh 0).
    pub fn weights(&self) -> BTreeMap<FeatureName, f64> {
        self.profiles
            .get(&self.profile)
            .cloned()
            .unwrap_or_default()
    }
}

/// Layered cost-map settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapConfig {
    /// Number of heading layers: 4, 8 or 16, default 8.
    #[serde(default = "d_headings")]
    pub headings: usize,
    /// Cells at or above this cost are never entered by the planner, default 1.
    #[serde(default = "d_one")]
    pub impassable_threshold: f64,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            headings: 8,
            impassable_threshold: 1.0,
        }
    }
}

/// Slope sign a validation segment must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlopeSign {
    Positive,
    Negative,
    None,
    Any,
}

/// One held-out segment description, e.g. "DR, negative slope".
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentDescription {
    pub description: String,
    /// Land-cover abbreviations the segment's samples must all belong to.
    pub land_covers: Vec<String>,
    pub slope: SlopeSign,
    /// Minimum number of distinct land covers of the set in the segment, default 1.
    #[serde(default = "d_one_usize")]
    pub min_classes: usize,
}

/// Validation settings (§4.4).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationConfig {
    /// K: at most this many held-out segments, default 9.
    #[serde(default = "d_k")]
    pub max_segments: usize,
    /// Maximum segment length [m], default 40.
    #[serde(default = "d_forty")]
    pub max_length_m: f64,
    /// Repeated hold-outs R, default 20.
    #[serde(default = "d_repeats")]
    pub repeats: usize,
    #[serde(default = "d_seed")]
    pub seed: u64,
    #[serde(default, rename = "segment")]
    pub segments: Vec<SegmentDescription>,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        Self {
            max_segments: 9,
            max_length_m: 40.0,
            repeats: 20,
            seed: d_seed(),
            segments: Vec::new(),
        }
    }
}

/// `platforms/<name>.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    pub platform: PlatformInfo,
    #[serde(default)]
    pub window: WindowConfig,
    #[serde(default)]
    pub features: FeatureConfig,
    #[serde(default)]
    pub gmm: GmmConfig,
    #[serde(default)]
    pub table: TableConfig,
    #[serde(default)]
    pub cost: CostConfig,
    #[serde(default)]
    pub map: MapConfig,
    #[serde(default)]
    pub validation: ValidationConfig,
}

impl PlatformConfig {
    /// The paper's defaults for a platform nobody described (used when `--platform` is omitted).
    pub fn generic() -> Self {
        Self {
            platform: PlatformInfo {
                name: "generic".into(),
                description: "defaults of the method (no platform config given)".into(),
                locomotion: Locomotion::Other,
                mass_kg: 0.0,
                length_m: 0.0,
                width_m: 0.0,
                height_m: None,
                max_speed_mps: 0.0, // unknown: no implausible-speed check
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

    /// Checks every value against its allowed range.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        let p = &self.platform;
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
        let w = &self.window;
        c.range("window.period_s", w.period_s, 0.05, 60.0);
        c.range("window.before_s", w.before_s, 0.0, 60.0);
        c.range("window.after_s", w.after_s, 0.0, 60.0);
        if w.before_s + w.after_s <= 0.0 {
            c.fail("window.before_s + window.after_s must be > 0".into());
        }
        c.range("window.gap_periods", w.gap_periods, 1.0, 1000.0);
        c.range("window.min_speed_mps", w.min_speed_mps, 0.0, 10.0);
        let f = &self.features;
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
        let g = &self.gmm;
        if g.components == 0 || g.components > 16 {
            c.fail(format!(
                "gmm.components = {}: must be in [1, 16]",
                g.components
            ));
        }
        c.range("gmm.density_threshold", g.density_threshold, 0.0, 1.0);
        let t = &self.table;
        if t.min_samples == 0 {
            c.fail("table.min_samples = 0: must be at least 1".into());
        }
        let e = &t.slope_edges_deg;
        if e.len() < 3 {
            c.fail(format!(
                "table.slope_edges_deg has {} edges: at least 3 are needed (two classes)",
                e.len()
            ));
        } else if !e.windows(2).all(|p| p[0] < p[1]) || e.iter().any(|v| !v.is_finite()) {
            c.fail(format!(
                "table.slope_edges_deg = {e:?}: edges must be finite and strictly increasing"
            ));
        } else if !(e[0] < 0.0 && e[e.len() - 1] > 0.0) || e[0] < -90.0 || e[e.len() - 1] > 90.0 {
            c.fail(format!(
                "table.slope_edges_deg = {e:?}: must span 0° and lie within [−90, 90]"
            ));
        }
        c.range("table.fallback_cost", t.fallback_cost, 0.0, 1.0);
        let k = &self.cost;
        if !k.profiles.contains_key(&k.profile) {
            c.fail(format!(
                "cost.profile = {:?}: no such profile; defined are {:?}",
                k.profile,
                k.profiles.keys().collect::<Vec<_>>()
            ));
        }
        for (name, weights) in &k.profiles {
            for (feat, wv) in weights {
                c.range(
                    &format!("cost.profiles.{name}.{}", feat.as_str()),
                    *wv,
                    0.0,
                    10.0,
                );
                if !f.enabled.contains(feat) && *wv > 0.0 && *name == k.profile {
                    c.fail(format!(
                        "cost.profiles.{name}.{} has weight {wv} but the feature is not in features.enabled",
                        feat.as_str()
                    ));
                }
            }
        }
        for (feat, lim) in &k.limits {
            c.range(&format!("cost.limits.{}", feat.as_str()), *lim, 0.0, 1.0);
        }
        if ![4, 8, 16].contains(&self.map.headings) {
            c.fail(format!(
                "map.headings = {}: must be 4, 8 or 16",
                self.map.headings
            ));
        }
        c.range(
            "map.impassable_threshold",
            self.map.impassable_threshold,
            0.0,
            1.0,
        );
        let v = &self.validation;
        c.range("validation.max_length_m", v.max_length_m, 1.0, 10_000.0);
        if v.repeats == 0 {
            c.fail("validation.repeats = 0: must be at least 1".into());
        }
        for (i, s) in v.segments.iter().enumerate() {
            if s.land_covers.is_empty() {
                c.fail(format!(
                    "validation.segment[{i}] ({:?}): land_covers is empty",
                    s.description
                ));
            }
            if s.min_classes == 0 || s.min_classes > s.land_covers.len() {
                c.fail(format!(
                    "validation.segment[{i}] ({:?}): min_classes = {} must be in [1, {}]",
                    s.description,
                    s.min_classes,
                    s.land_covers.len()
                ));
            }
        }
        c.finish()
    }

    /// Number of slope classes.
    pub fn slope_class_count(&self) -> usize {
        self.table.slope_edges_deg.len() - 1
    }
}

// ---------------------------------------------------------------------------------------------
// Site
// ---------------------------------------------------------------------------------------------

/// One land-cover code of the legend.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LegendEntry {
    /// Integer code in the land-cover raster (1–254; 0 and 255 are reserved for nodata).
    pub code: u8,
    /// Short abbreviation used in tables (NF, SL, ...).
    pub abbr: String,
    pub name: String,
    /// Blocked classes are never traversable and always cost 1.
    #[serde(default)]
    pub blocked: bool,
    /// Display colour, "#rrggbb".
    pub color: String,
}

impl LegendEntry {
    /// The display colour as RGB.
    pub fn rgb(&self) -> Option<(u8, u8, u8)> {
        parse_hex_colour(&self.color)
    }
}

/// Parses "#rrggbb".
pub fn parse_hex_colour(s: &str) -> Option<(u8, u8, u8)> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 {
        return None;
    }
    let v = u32::from_str_radix(h, 16).ok()?;
    Some(((v >> 16) as u8, (v >> 8) as u8, v as u8))
}

/// The `[site]` table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteInfo {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// DEM raster (metres), relative to site.toml.
    pub dem: PathBuf,
    /// Land-cover raster (integer codes of the legend), relative to site.toml.
    pub land_cover: PathBuf,
    /// Expected CRS of both rasters, e.g. "EPSG:32633".
    pub crs: String,
}

/// `rasters/<site>/site.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteConfig {
    pub site: SiteInfo,
    pub legend: Vec<LegendEntry>,
    /// Folder of site.toml; paths in the config are relative to it. Not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl SiteConfig {
    /// Reads and validates a site config.
    pub fn load(path: &Path) -> Result<Self> {
        let mut cfg: Self = read_toml(path)?;
        cfg.base_dir = parent_of(path);
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Checks the legend and the CRS string.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        if self.epsg().is_none() {
            c.fail(format!(
                "site.crs = {:?}: must be \"EPSG:<code>\"",
                self.site.crs
            ));
        }
        if self.legend.is_empty() {
            c.fail("legend: at least one [[legend]] entry is needed".into());
        }
        let mut codes = std::collections::BTreeSet::new();
        let mut abbrs = std::collections::BTreeSet::new();
        for (i, l) in self.legend.iter().enumerate() {
            if l.code == 0 || l.code == 255 {
                c.fail(format!(
                    "legend[{i}].code = {}: 0 and 255 are reserved for nodata",
                    l.code
                ));
            }
            if !codes.insert(l.code) {
                c.fail(format!("legend[{i}].code = {}: duplicate code", l.code));
            }
            if l.abbr.is_empty() || !abbrs.insert(l.abbr.clone()) {
                c.fail(format!(
                    "legend[{i}].abbr = {:?}: must be non-empty and unique",
                    l.abbr
                ));
            }
            if l.rgb().is_none() {
                c.fail(format!(
                    "legend[{i}].color = {:?}: must be \"#rrggbb\"",
                    l.color
                ));
            }
        }
        c.finish()
    }

    /// EPSG code of `site.crs`.
    pub fn epsg(&self) -> Option<u32> {
        self.site.crs.strip_prefix("EPSG:")?.parse().ok()
    }

    /// Absolute-or-relative path of the DEM.
    pub fn dem_path(&self) -> PathBuf {
        resolve(&self.base_dir, &self.site.dem)
    }

    /// Absolute-or-relative path of the land-cover raster.
    pub fn land_cover_path(&self) -> PathBuf {
        resolve(&self.base_dir, &self.site.land_cover)
    }

    /// The legend entry of an abbreviation.
    pub fn by_abbr(&self, abbr: &str) -> Option<&LegendEntry> {
        self.legend.iter().find(|l| l.abbr == abbr)
    }

    /// Codes of the blocked land covers.
    pub fn blocked_codes(&self) -> Vec<u8> {
        self.legend
            .iter()
            .filter(|l| l.blocked)
            .map(|l| l.code)
            .collect()
    }

    /// The legend entry of a code.
    pub fn by_code(&self, code: u8) -> Option<&LegendEntry> {
        self.legend.iter().find(|l| l.code == code)
    }
}

// ---------------------------------------------------------------------------------------------
// Run
// ---------------------------------------------------------------------------------------------

/// Units of a recording's time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TimeUnit {
    #[default]
    S,
    Ns,
}

/// Units of angular columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum AngleUnit {
    #[default]
    Rad,
    Deg,
}

/// One recording of a platform.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingEntry {
    pub name: String,
    /// GNSS file (CSV or Parquet): t, lat, lon, alt.
    pub gnss: PathBuf,
    /// IMU file (CSV or Parquet): t, gx, gy, gz, ax, ay, az.
    pub imu: PathBuf,
    /// Operator-intervention intervals (CSV: t_start, t_end, reason).
    #[serde(default)]
    pub interventions: Option<PathBuf>,
    /// "Attempted but not traversable" marks (CSV: t, lat, lon, heading_deg, note).
    #[serde(default)]
    pub attempts: Option<PathBuf>,
    #[serde(default)]
    pub time_unit: TimeUnit,
    /// Unit of the gyro columns.
    #[serde(default)]
    pub gyro_unit: AngleUnit,
    /// Column renames: canonical name → name in the file.
    #[serde(default)]
    pub columns: BTreeMap<String, String>,
}

/// One start/goal pair and the expert paths drawn for it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteEntry {
    pub name: String,
    /// Start [x, y] in the site CRS.
    pub from: [f64; 2],
    /// Goal [x, y] in the site CRS.
    pub to: [f64; 2],
    /// Expert paths (GeoJSON LineString in the site CRS).
    #[serde(default)]
    pub experts: Vec<PathBuf>,
}

/// One platform of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunPlatform {
    pub name: String,
    /// The platform config.
    pub config: PathBuf,
    #[serde(default, rename = "recording")]
    pub recordings: Vec<RecordingEntry>,
    #[serde(default, rename = "route")]
    pub routes: Vec<RouteEntry>,
    /// Simulator ground truth (expected raw features per class), if the data is simulated.
    #[serde(default)]
    pub truth: Option<PathBuf>,
}

/// A run config: a site, its platforms, their recordings, routes and expert paths.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// site.toml.
    pub site: PathBuf,
    /// Output folder (one sub-folder per platform and the report).
    pub output: PathBuf,
    /// Where cost tables go, default "cost_tables".
    #[serde(default = "d_cost_tables")]
    pub cost_tables: PathBuf,
    #[serde(rename = "platform")]
    pub platforms: Vec<RunPlatform>,
    /// Folder of the run config; paths in it are relative to it. Not part of the file.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl RunConfig {
    /// Reads and validates a run config (file existence included).
    pub fn load(path: &Path) -> Result<Self> {
        let mut cfg: Self = read_toml(path)?;
        cfg.base_dir = parent_of(path);
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Resolves a path of the config against its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        resolve(&self.base_dir, p)
    }

    /// Checks names are unique and the referenced config files exist.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let mut c = Checks::new(path);
        if self.platforms.is_empty() {
            c.fail("platform: at least one [[platform]] is needed".into());
        }
        let site = self.resolve(&self.site);
        if !site.is_file() {
            c.fail(format!(
                "site = {:?}: no such file ({})",
                self.site,
                site.display()
            ));
        }
        // Platform and route names become folder and file names.
        let file_safe = |n: &str| {
            !n.is_empty()
                && !n.starts_with('.')
                && n.chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
        };
        let mut names = std::collections::BTreeSet::new();
        for (i, p) in self.platforms.iter().enumerate() {
            if !names.insert(&p.name) {
                c.fail(format!("platform[{i}].name = {:?}: duplicate", p.name));
            }
            if !file_safe(&p.name) || p.name == "cost_tables" {
                c.fail(format!(
                    "platform[{i}].name = {:?}: must be letters, digits, '-', '_' or '.' (not \
                     leading) and not \"cost_tables\": it names the platform's output folder",
                    p.name
                ));
            }
            let pc = self.resolve(&p.config);
            if !pc.is_file() {
                c.fail(format!(
                    "platform[{i}].config = {:?}: no such file ({})",
                    p.config,
                    pc.display()
                ));
            }
            let mut rec_names = std::collections::BTreeSet::new();
            for (j, r) in p.recordings.iter().enumerate() {
                if !rec_names.insert(&r.name) {
                    c.fail(format!(
                        "platform[{i}].recording[{j}].name = {:?}: duplicate",
                        r.name
                    ));
                }
            }
            for (j, r) in p.routes.iter().enumerate() {
                if !file_safe(&r.name) {
                    c.fail(format!(
                        "platform[{i}].route[{j}].name = {:?}: must be letters, digits, '-', '_' \
                         or '.' (not leading): it names the route's files",
                        r.name
                    ));
                }
                if r.from.iter().chain(r.to.iter()).any(|v| !v.is_finite()) {
                    c.fail(format!(
                        "platform[{i}].route[{j}]: from/to must be finite coordinates"
                    ));
                }
            }
        }
        c.finish()
    }
}

// ---------------------------------------------------------------------------------------------
// Defaults
// ---------------------------------------------------------------------------------------------

fn d_one() -> f64 {
    1.0
}
fn d_half() -> f64 {
    0.5
}
fn d_gap() -> f64 {
    3.0
}
fn d_one_usize() -> usize {
    1
}
fn d_true() -> bool {
    true
}
fn d_seed() -> u64 {
    42
}
fn d_features() -> Vec<FeatureName> {
    vec![
        FeatureName::Velocity,
        FeatureName::Smoothness,
        FeatureName::Stability,
    ]
}
fn d_sal() -> SmoothnessMethod {
    SmoothnessMethod::Sal
}
fn d_band() -> [f64; 2] {
    [20.0, 35.0]
}
fn d_fc() -> f64 {
    10.0
}
fn d_amp() -> f64 {
    0.05
}
fn d_pad() -> u32 {
    4
}
fn d_lambda() -> f64 {
    0.01
}
fn d_eps() -> usize {
    6
}
fn d_mean() -> Aggregate {
    Aggregate::Mean
}
fn d_minmax() -> Normalisation {
    Normalisation::MinMax
}
/// The paper's slope classes: −3 [−45,−15) … 3 [15,45].
pub fn d_edges() -> Vec<f64> {
    vec![-45.0, -15.0, -10.0, -3.0, 3.0, 10.0, 15.0, 45.0]
}
fn d_profile() -> String {
    "balanced".into()
}
fn d_limits() -> BTreeMap<FeatureName, f64> {
    FeatureName::ALL.iter().map(|f| (*f, 0.95)).collect()
}
fn d_profiles() -> BTreeMap<String, BTreeMap<FeatureName, f64>> {
    use FeatureName::*;
    let mk = |v: f64, s: f64, st: f64| {
        [(Velocity, v), (Smoothness, s), (Stability, st)]
            .into_iter()
            .collect()
    };
    [
        ("balanced".to_string(), mk(1.0, 0.5, 0.0)),
        ("fast".to_string(), mk(1.0, 0.1, 0.0)),
        ("smooth".to_string(), mk(0.3, 1.0, 0.2)),
    ]
    .into_iter()
    .collect()
}
fn d_headings() -> usize {
    8
}
fn d_k() -> usize {
    9
}
fn d_forty() -> f64 {
    40.0
}
fn d_repeats() -> usize {
    20
}
fn d_cost_tables() -> PathBuf {
    PathBuf::from("cost_tables")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    const MINIMAL: &str = r#"
[platform]
name = "tracked"
locomotion = "tracked"
mass_kg = 295
length_m = 1.2
width_m = 1.2
max_speed_mps = 2
"#;

    #[test]
    fn minimal_platform_gets_paper_defaults() {
        let d = tempfile::tempdir().unwrap();
        let cfg = PlatformConfig::load(&write(d.path(), "p.toml", MINIMAL)).unwrap();
        assert_eq!(cfg.table.min_samples, 6);
        assert_eq!(cfg.slope_class_count(), 7);
        assert_eq!(cfg.cost.weights()[&FeatureName::Velocity], 1.0);
        assert_eq!(cfg.cost.weights()[&FeatureName::Smoothness], 0.5);
        assert_eq!(cfg.gmm.density_threshold, 0.01);
    }

    #[test]
    fn unknown_key_names_line_and_key() {
        let d = tempfile::tempdir().unwrap();
        let text = format!("{MINIMAL}\n[table]\nmin_sample = 6\n");
        let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
            .unwrap_err()
            .to_string();
        assert!(err.contains("p.toml"), "{err}");
        assert!(err.contains("min_sample"), "{err}");
        assert!(err.contains("line 11"), "{err}");
    }

    #[test]
    fn out_of_range_weight_names_key_and_range() {
        let d = tempfile::tempdir().unwrap();
        let text = format!("{MINIMAL}\n[cost.profiles.balanced]\nvelocity = -1\n");
        let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("cost.profiles.balanced.velocity = -1: must be in [0, 10]"),
            "{err}"
        );
    }

    #[test]
    fn edges_must_increase() {
        let d = tempfile::tempdir().unwrap();
        let text = format!("{MINIMAL}\n[table]\nslope_edges_deg = [-45, 3, -3, 45]\n");
        let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
            .unwrap_err()
            .to_string();
        assert!(err.contains("strictly increasing"), "{err}");
    }

    #[test]
    fn wrong_type_is_reported() {
        let d = tempfile::tempdir().unwrap();
        let text = MINIMAL.replace("mass_kg = 295", "mass_kg = \"heavy\"");
        let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 5"), "{err}");
    }

    #[test]
    fn legend_rejects_duplicate_codes_and_bad_colours() {
        let d = tempfile::tempdir().unwrap();
        let text = r##"
[site]
name = "x"
dem = "dem.tif"
land_cover = "lc.tif"
crs = "EPSG:32633"
[[legend]]
code = 1
abbr = "NF"
name = "Natural forest"
color = "#00ff00"
[[legend]]
code = 1
abbr = "SL"
name = "Shrubland"
color = "green"
"##;
        let err = SiteConfig::load(&write(d.path(), "site.toml", text))
            .unwrap_err()
            .to_string();
        assert!(err.contains("legend[1].code = 1: duplicate code"), "{err}");
        assert!(err.contains("legend[1].color"), "{err}");
    }
}
