//! The `[validation]` section of a platform config: held-out segments (the paper's §4.4).

use super::{Checks, DEFAULT_SEED, paper};
use serde::{Deserialize, Serialize};

/// Slope sign a validation segment must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlopeSign {
    /// Uphill along the heading (directional slope ≥ 3°).
    Positive,
    /// Downhill along the heading (≤ −3°).
    Negative,
    /// Level (|slope| < 3°).
    None,
    /// Any slope.
    Any,
}

/// One held-out segment description, e.g. "DR, negative slope".
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentDescription {
    /// Label used in the report, e.g. "DR, negative slope".
    pub description: String,
    /// Land-cover abbreviations the segment's samples must all belong to.
    pub land_covers: Vec<String>,
    /// Slope sign every sample must have.
    pub slope: SlopeSign,
    /// Minimum number of distinct land covers of the set in the segment, default 1.
    #[serde(default = "one_class")]
    pub min_classes: usize,
}

/// Validation settings (§4.4).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ValidationConfig {
    /// K: at most this many held-out segments, default 9.
    pub max_segments: usize,
    /// Maximum segment length [m], default 40.
    pub max_length_m: f64,
    /// Repeated hold-outs R, default 20.
    pub repeats: usize,
    /// Seed of the primary hold-out (repeat r uses seed + r).
    pub seed: u64,
    /// The segment descriptions (`[[validation.segment]]`).
    #[serde(rename = "segment")]
    pub segments: Vec<SegmentDescription>,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        Self {
            max_segments: paper::MAX_SEGMENTS,
            max_length_m: paper::MAX_SEGMENT_LENGTH_M,
            repeats: 20,
            seed: DEFAULT_SEED,
            segments: Vec::new(),
        }
    }
}

impl ValidationConfig {
    pub(super) fn check(&self, c: &mut Checks) {
        let v = self;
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
    }
}

fn one_class() -> usize {
    1
}

/// The paper's nine held-out segment descriptions: the rows of Table 7 (§4.4), "Ways" being
/// RO, DR, P and "Vegetation" LV, MV, HV, a representative set traversing at least two of its
/// land covers ("consecutive recordings that traverse at least two land cover classes of paved
/// ways (RO, DR, P) or vegetation (LV, MV, HV)"); the two-cover rows AM, RO ask for both.
pub(crate) fn table7_segments() -> Vec<SegmentDescription> {
    let row = |description: &str, land_covers: &[&str], slope: SlopeSign, min_classes: usize| {
        SegmentDescription {
            description: description.into(),
            land_covers: land_covers.iter().map(|a| a.to_string()).collect(),
            slope,
            min_classes,
        }
    };
    use SlopeSign::{Any, Negative, None, Positive};
    vec![
        row("NF, no slope", &["NF"], None, 1),
        row("DR, negative slope", &["DR"], Negative, 1),
        row("RO, positive slope", &["RO"], Positive, 1),
        row("LV, various slopes", &["LV"], Any, 1),
        row("AM, RO, positive slope", &["AM", "RO"], Positive, 2),
        row("AM, RO, negative slope", &["AM", "RO"], Negative, 2),
        row("RO, SL, LV, various slopes", &["RO", "SL", "LV"], Any, 2),
        row(
            "Ways (RO, DR, P), various slopes",
            &["RO", "DR", "P"],
            Any,
            2,
        ),
        row(
            "Vegetation (LV, MV, HV), various slopes",
            &["LV", "MV", "HV"],
            Any,
            2,
        ),
    ]
}

impl SegmentDescription {
    /// The land covers of this description the site's legend lacks (their segments can then
    /// only be drawn on the others; none left: no stretch can match).
    pub(crate) fn missing_from(&self, site: &super::SiteConfig) -> Vec<&str> {
        self.land_covers
            .iter()
            .filter(|a| site.by_abbr(a).is_none())
            .map(String::as_str)
            .collect()
    }
}
