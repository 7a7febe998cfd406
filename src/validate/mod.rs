//! Validation on held-out path segments (METHOD.md §8, the paper's §4.4 and Table 7).
//!
//! Before binning, up to K segments of consecutive kept samples (each at most `max_length_m`,
//! each matching one configured description) are held out: their samples never reach a bin or
//! the scaling. Each segment is then scored: the actual cost of a sample is the cost function
//! applied to its own normalised features, the predicted cost is the table's cost of its class,
//! and `C_x = Σ C_x(t_i) · d_i` with `d_i` the distance to the previous sample. Errors are
//! reported both ways: `e_actual = |C_a − C_p| / C_a` (Eq. 10) and `e_pred = |C_a − C_p| / C_p`
//! (what every number of the paper's Table 7 uses).

use crate::config::{SegmentDescription, SiteConfig, SlopeSign, ValidationConfig};
use crate::sample::{DropReason, Sample};
use crate::table::CostTable;
use crate::table::state::FrozenCleaning;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// One held-out segment: indices of consecutive samples of one recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Index into the configured descriptions.
    pub description: usize,
    /// Sample indices, consecutive.
    pub samples: Vec<usize>,
    /// Length along the samples [m].
    pub length_m: f64,
}

/// Held-out segments of one split, and the descriptions no stretch of the drive satisfied.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldOut {
    /// The held-out segments.
    pub segments: Vec<Segment>,
    /// Indices of descriptions no stretch satisfied.
    pub unmatched: Vec<usize>,
}

impl HoldOut {
    /// The hold-out a table froze ([`FrozenCleaning`]), found again in `samples` (pooled, recordings numbered by `names`' order): each segment
    /// found by its recording and first sample time, checked against its last.
    pub(crate) fn from_frozen(
        frozen: &FrozenCleaning,
        samples: &[Sample],
        names: &[String],
    ) -> std::result::Result<HoldOut, String> {
        let mut segments = Vec::with_capacity(frozen.holdout.len());
        for h in &frozen.holdout {
            let r = names
                .iter()
                .position(|n| *n == h.recording)
                .ok_or_else(|| {
                    format!(
                        "the frozen hold-out has a segment in recording `{}`, which the run config \
                     does not list for this platform",
                        h.recording
                    )
                })?;
            let same = |s: &Sample, t: f64| s.recording == r && (s.t - t).abs() < 1e-6;
            let first = samples.iter().position(|s| same(s, h.t_first));
            let ok = first.filter(|&i| {
                h.samples > 0
                    && i + h.samples <= samples.len()
                    && same(&samples[i + h.samples - 1], h.t_last)
            });
            let Some(i) = ok else {
                return Err(format!(
                    "the frozen hold-out segment of recording `{}` at t = {}–{} s does not match \
                     its samples: the recording changed since the table was built",
                    h.recording, h.t_first, h.t_last
                ));
            };
            segments.push(Segment {
                description: h.description,
                samples: (i..i + h.samples).collect(),
                length_m: h.length_m,
            });
        }
        Ok(HoldOut {
            segments,
            unmatched: frozen.unmatched.clone(),
        })
    }
}

/// Fewest samples a segment may have.
pub(crate) const MIN_SEGMENT_SAMPLES: usize = 5;
/// Draws tried per description before it is reported as unmatched.
const ATTEMPTS: usize = 400;

fn matches(s: &Sample, d: &SegmentDescription, codes: &[u8]) -> bool {
    let Some(t) = s.terrain else { return false };
    // Boundary samples (dropped from the bins as mixed) may lie inside a segment: real
    // stretches of a drive cross land covers.
    let usable = s.kept() || s.dropped == Some(DropReason::MixedLandCover);
    if !usable || !codes.contains(&t.land_cover) {
        return false;
    }
    match d.slope {
        SlopeSign::Positive => t.slope_class > 0,
        SlopeSign::Negative => t.slope_class < 0,
        SlopeSign::None => t.slope_class == 0,
        SlopeSign::Any => true,
    }
}

fn step_m(a: &Sample, b: &Sample) -> f64 {
    (b.x - a.x).hypot(b.y - a.y)
}

/// Whether samples `i` and `i + 1` are consecutive grid times of one recording.
fn consecutive(samples: &[Sample], i: usize, period_s: f64) -> bool {
    let (a, b) = (&samples[i], &samples[i + 1]);
    a.recording == b.recording && (b.t - a.t - period_s).abs() < 1e-6
}

/// Picks the hold-out segments (seeded). `samples` must be cleaned and classified, in time order
/// per recording. For each description: the maximal runs of consecutive samples that match it
/// are found, one is drawn with probability proportional to its usable length, and inside it a
/// window of at most `max_length_m` starting at a random sample. Segments never overlap or touch.
///
/// Long: the seeded candidate search and its acceptance rules must stay in one order to stay deterministic.
pub fn select_segments(
    samples: &[Sample],
    cfg: &ValidationConfig,
    site: &SiteConfig,
    period_s: f64,
    seed: u64,
) -> HoldOut {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut taken = vec![false; samples.len()];
    let mut out = HoldOut {
        segments: Vec::new(),
        unmatched: Vec::new(),
    };
    for (k, d) in cfg.segments.iter().enumerate().take(cfg.max_segments) {
        let codes: Vec<u8> = d
            .land_covers
            .iter()
            .filter_map(|a| site.by_abbr(a).map(|l| l.code))
            .collect();
        // A sample is free if it matches and neither it nor a neighbour is held out already.
        let free = |i: usize, taken: &[bool]| {
            let near_taken =
                taken[i] || (i > 0 && taken[i - 1]) || (i + 1 < taken.len() && taken[i + 1]);
            !near_taken && matches(&samples[i], d, &codes)
        };
        let mut runs: Vec<(usize, usize, f64)> = Vec::new(); // first, last, length
        let mut i = 0;
        while i < samples.len() {
            if !free(i, &taken) {
                i += 1;
                continue;
            }
            let (start, mut len) = (i, 0.0);
            while i + 1 < samples.len() && consecutive(samples, i, period_s) && free(i + 1, &taken)
            {
                len += step_m(&samples[i], &samples[i + 1]);
                i += 1;
            }
            if i + 1 - start >= MIN_SEGMENT_SAMPLES {
                runs.push((start, i, len));
            }
            i += 1;
        }
        let mut found = None;
        let total: f64 = runs.iter().map(|r| r.2.min(cfg.max_length_m) + 1e-3).sum();
        for _ in 0..ATTEMPTS.min(runs.len() * 20) {
            // A run, by its usable length.
            let mut pick = rng.gen_range(0.0..total);
            let run = runs
                .iter()
                .find(|r| {
                    pick -= r.2.min(cfg.max_length_m) + 1e-3;
                    pick < 0.0
                })
                .unwrap_or(&runs[runs.len() - 1]);
            // A start inside it from which a full-length window still fits, when it is long.
            let mut last_start = run.0;
            let mut tail = 0.0;
            for j in (run.0..run.1).rev() {
                tail += step_m(&samples[j], &samples[j + 1]);
                if tail >= cfg.max_length_m {
                    last_start = j;
                    break;
                }
            }
            let start = rng.gen_range(run.0..=last_start);
            let (mut idx, mut length, mut j) = (vec![start], 0.0, start);
            while j < run.1 {
                let step = step_m(&samples[j], &samples[j + 1]);
                if length + step > cfg.max_length_m {
                    break;
                }
                length += step;
                j += 1;
                idx.push(j);
            }
            let mut distinct: Vec<u8> = idx
                .iter()
                .filter_map(|&j| samples[j].terrain.map(|t| t.land_cover))
                .collect();
            distinct.sort_unstable();
            distinct.dedup();
            if idx.len() >= MIN_SEGMENT_SAMPLES && distinct.len() >= d.min_classes {
                found = Some(Segment {
                    description: k,
                    samples: idx,
                    length_m: length,
                });
                break;
            }
        }
        match found {
            Some(seg) => {
                for &j in &seg.samples {
                    taken[j] = true;
                }
                out.segments.push(seg);
            }
            None => out.unmatched.push(k),
        }
    }
    out
}

/// Marks the held-out samples so scaling and binning skip them.
pub(crate) fn hold_out(samples: &mut [Sample], h: &HoldOut) {
    for seg in &h.segments {
        for &j in &seg.samples {
            samples[j].drop_for(DropReason::HeldOut);
        }
    }
}

/// One scored segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentScore {
    /// The description it matched.
    pub description: String,
    /// Samples in the segment.
    pub n: usize,
    /// Length [m].
    pub length_m: f64,
    /// Σ C_a(t_i) d_i.
    pub actual: f64,
    /// Σ C_p(t_i) d_i.
    pub predicted: f64,
    /// Per sample: distance along the segment, actual and predicted cost.
    pub profile: Vec<ProfilePoint>,
}

/// One sample of a scored segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Distance along the segment [m].
    pub along_m: f64,
    /// C_a: the cost function of the sample's own normalised features.
    pub actual: f64,
    /// C_p: the table's cost of the sample's class.
    pub predicted: f64,
}

impl SegmentScore {
    /// |C_a − C_p| / C_a (the paper's Eq. 10).
    pub(crate) fn error_vs_actual(&self) -> f64 {
        relative(self.actual, self.predicted, self.actual)
    }
    /// |C_a − C_p| / C_p (the paper's Table 7 numbers).
    pub fn error_vs_predicted(&self) -> f64 {
        relative(self.actual, self.predicted, self.predicted)
    }
    /// Whether every sample has actual and predicted cost 1: such a segment scores 0 %
    /// whatever the table says about the terrain below 1.
    pub fn both_cost_1(&self) -> bool {
        !self.profile.is_empty()
            && self
                .profile
                .iter()
                .all(|p| p.actual >= 1.0 && p.predicted >= 1.0)
    }
}

/// |a − p| / base (NaN when the base is 0).
pub fn relative(actual: f64, predicted: f64, base: f64) -> f64 {
    if base == 0.0 {
        f64::NAN
    } else {
        (actual - predicted).abs() / base
    }
}

/// Scores the segments against a table (whose scaling normalises the held-out samples).
pub fn score(
    samples: &[Sample],
    h: &HoldOut,
    table: &CostTable,
    cfg: &ValidationConfig,
) -> Vec<SegmentScore> {
    let (Some(scaling), Some(model)) = (&table.scaling, &table.model) else {
        return Vec::new();
    };
    h.segments
        .iter()
        .map(|seg| {
            let mut profile = Vec::with_capacity(seg.samples.len());
            let (mut along, mut actual, mut predicted) = (0.0, 0.0, 0.0);
            for (k, &j) in seg.samples.iter().enumerate() {
                let s = &samples[j];
                let d = if k == 0 {
                    0.0
                } else {
                    step_m(&samples[seg.samples[k - 1]], s)
                };
                along += d;
                let ca = model.cost(&scaling.normalise_sample(s));
                // Segment samples are classified by construction (`matches`).
                let cp = s
                    .terrain
                    .map(|t| table.cost(t.land_cover, t.slope_class))
                    .unwrap_or(1.0);
                actual += ca * d;
                predicted += cp * d;
                profile.push(ProfilePoint {
                    along_m: along,
                    actual: ca,
                    predicted: cp,
                });
            }
            SegmentScore {
                description: cfg.segments[seg.description].description.clone(),
                n: seg.samples.len(),
                length_m: seg.length_m,
                actual,
                predicted,
                profile,
            }
        })
        .collect()
}

/// The combined errors of a split's segments ("All samples combined" of the paper's Table 7).
pub fn combined(scores: &[SegmentScore]) -> CombinedError {
    let a: f64 = scores.iter().map(|s| s.actual).sum();
    let p: f64 = scores.iter().map(|s| s.predicted).sum();
    CombinedError {
        vs_actual: length_weighted(scores, SegmentScore::error_vs_actual),
        vs_predicted: length_weighted(scores, SegmentScore::error_vs_predicted),
        sums_vs_actual: relative(a, p, a),
        sums_vs_predicted: relative(a, p, p),
        both_cost_1: scores.iter().filter(|s| s.both_cost_1()).count(),
        predicted_zero: scores
            .iter()
            .filter(|s| !s.error_vs_predicted().is_finite())
            .count(),
    }
}

/// Σ lenᵢ·eᵢ / Σ lenᵢ over the segments whose error is defined (NaN when none is).
fn length_weighted(scores: &[SegmentScore], error: fn(&SegmentScore) -> f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for s in scores {
        let e = error(s);
        if e.is_finite() {
            num += s.length_m * e;
            den += s.length_m;
        }
    }
    if den > 0.0 { num / den } else { f64::NAN }
}

/// The combined error of a split, in the paper's definition and as a ratio of sums (fractions,
/// NaN without segments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CombinedError {
    /// The paper's combined row relative to C_a: Σ lenᵢ·eᵢ / Σ lenᵢ with eᵢ = |C_a − C_p| / C_a.
    pub vs_actual: f64,
    /// The paper's combined row relative to C_p (what Table 7 prints).
    pub vs_predicted: f64,
    /// |ΣC_a − ΣC_p| / ΣC_a: over- and under-predictions cancel (an extra, not the paper's).
    pub sums_vs_actual: f64,
    /// |ΣC_a − ΣC_p| / ΣC_p (an extra, not the paper's).
    pub sums_vs_predicted: f64,
    /// Segments whose every sample has actual and predicted cost 1 (they score 0 % trivially).
    pub both_cost_1: usize,
    /// Segments whose predicted cost C_p is 0: their error relative to C_p is undefined, so they
    /// drop out of `vs_predicted` (as out of the paper's row); counted so they are not lost.
    pub predicted_zero: usize,
}

#[cfg(test)]
mod tests;
