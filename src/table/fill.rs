//! Filling the table along the ordinal slope axis of each land-cover column (METHOD.md §7).
//!
//! Rules, in order, for one column (classes lowest first):
//! 1. a blocked land cover costs 1 in every class (`blocked`), measured or not;
//! 2. measured classes keep their cost (`measured`; `saturated` when F reached 1, `over_limit`
//!    when a feature reached its safety limit ρ: see [`Provenance::passability`]);
//! 3. an unmeasured class marked "attempted but not traversable" costs 1, and so does every
//!    unmeasured class beyond it on the same side of 0° (steeper) (`not_traversable`);
//! 4. an unknown class between two known ones (measured or not-traversable) is interpolated
//!    linearly in class index (`interpolated`);
//! 5. past the last known class, if extrapolation is on, the line through the two nearest known
//!    classes on that side is extended and clamped to [0, 1] (`extrapolated`);
//! 6. whatever is still unknown gets the fallback cost (`fallback`).
//!
//! Filling needs a measurement: a class whose two anchors (for 4 or 5) are both
//! not-traversable marks is not filled from them but falls back (6), so it stays unknown to the
//! map rather than becoming drivable at the marks' cost 1 (docs/method.md, "What cost 1 means").

use crate::config::ModelKind;
use serde::{Deserialize, Serialize};

/// Where a cell's cost came from (in files by [`Provenance::as_str`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Provenance {
    /// At least ε samples.
    Measured,
    /// Measured, with F ≥ 1 capped to cost 1 (Eq. 6's third case): traversable at cost 1.
    Saturated,
    /// Measured, with a feature at or above its safety limit ρ (Eq. 6's first case): impassable.
    OverLimit,
    /// Between two known classes of its column.
    Interpolated,
    /// Past the last known class, from the two nearest.
    Extrapolated,
    /// Blocked land cover (cost 1).
    Blocked,
    /// Attempted but not traversable (cost 1).
    NotTraversable,
    /// Nothing else filled it (the fallback cost).
    Fallback,
    /// Predicted by a learned cost model (`[table] fill_model`, [`crate::models`]).
    Predicted(ModelKind),
}

impl Serialize for Provenance {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Provenance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse::<Provenance>()
            .ok()
            .ok_or_else(|| serde::de::Error::custom(format!("unknown provenance `{s}`")))
    }
}

impl Provenance {
    /// Every provenance of the ordinal filling, in table order (the predicted ones follow in
    /// [`Provenance::all`]).
    pub const ALL: [Provenance; 8] = [
        Provenance::Measured,
        Provenance::Saturated,
        Provenance::OverLimit,
        Provenance::Interpolated,
        Provenance::Extrapolated,
        Provenance::Blocked,
        Provenance::NotTraversable,
        Provenance::Fallback,
    ];

    /// Every provenance: [`Provenance::ALL`], then one per learned model.
    pub fn all() -> impl Iterator<Item = Provenance> {
        Self::ALL
            .into_iter()
            .chain(ModelKind::ALL.into_iter().map(Provenance::Predicted))
    }

    /// The name used in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Provenance::Measured => "measured",
            Provenance::Saturated => "saturated",
            Provenance::OverLimit => "over_limit",
            Provenance::Interpolated => "interpolated",
            Provenance::Extrapolated => "extrapolated",
            Provenance::Blocked => "blocked",
            Provenance::NotTraversable => "not_traversable",
            Provenance::Fallback => "fallback",
            Provenance::Predicted(m) => m.provenance_str(),
        }
    }

    /// Whether a class of this provenance can be driven (METHOD.md §6): blocked land cover,
    /// attempted-but-not-traversable and over-limit classes are impassable, never-driven
    /// (fallback) classes unknown (impassable unless the map's `unknown` gives them a cost),
    /// everything else passable at its cost (a saturated class at cost 1).
    pub fn passability(self) -> Passability {
        match self {
            Provenance::Blocked | Provenance::NotTraversable | Provenance::OverLimit => {
                Passability::Impassable
            }
            Provenance::Fallback => Passability::Unknown,
            Provenance::Measured
            | Provenance::Saturated
            | Provenance::Interpolated
            | Provenance::Extrapolated
            | Provenance::Predicted(_) => Passability::Passable,
        }
    }

    /// Whether the cost comes from enough samples of the class itself.
    pub fn is_measured(self) -> bool {
        matches!(
            self,
            Provenance::Measured | Provenance::Saturated | Provenance::OverLimit
        )
    }

    /// Whether the cost was filled in rather than measured or given by a rule of the site.
    pub(crate) fn is_filled(self) -> bool {
        matches!(
            self,
            Provenance::Interpolated
                | Provenance::Extrapolated
                | Provenance::Fallback
                | Provenance::Predicted(_)
        )
    }
}

impl std::str::FromStr for Provenance {
    type Err = String;

    /// The provenance of a file name ([`Provenance::as_str`]).
    fn from_str(s: &str) -> Result<Self, String> {
        Self::all().find(|p| p.as_str() == s).ok_or_else(|| {
            let names: Vec<&str> = Self::all().map(|p| p.as_str()).collect();
            format!("`{s}`: expected one of {}", names.join(", "))
        })
    }
}

/// Whether a class can be driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Passability {
    /// Drivable at the class's cost.
    Passable,
    /// Never entered.
    Impassable,
    /// Never driven and not filled: impassable unless the user gives such classes a cost.
    Unknown,
}

/// Filling settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FillRules {
    /// Extrapolate past the last known class.
    pub extrapolate: bool,
    /// Cost of a class nothing else fills.
    pub fallback_cost: f64,
}

/// Fills one land-cover column. `classes` are the slope classes lowest first (0 = flat);
/// `known` the measured costs; `attempted` the classes marked "attempted but not traversable".
pub fn fill_column(
    classes: &[i32],
    known: &[Option<f64>],
    attempted: &[bool],
    blocked: bool,
    rules: FillRules,
) -> Vec<(f64, Provenance)> {
    let n = classes.len();
    if blocked {
        return vec![(1.0, Provenance::Blocked); n];
    }
    let mut out: Vec<Option<(f64, Provenance)>> = known
        .iter()
        .map(|k| k.map(|c| (c, Provenance::Measured)))
        .collect();
    // Rule 3: not traversable, and everything steeper on the same side.
    for k in 0..n {
        if attempted[k] && out[k].is_none() {
            let side = classes[k].signum();
            for j in 0..n {
                let beyond = classes[j].signum() == side
                    && classes[j].abs() >= classes[k].abs()
                    && (side != 0 || j == k);
                if beyond && out[j].is_none() {
                    out[j] = Some((1.0, Provenance::NotTraversable));
                }
            }
        }
    }
    let anchors: Vec<(usize, f64)> = out
        .iter()
        .enumerate()
        .filter_map(|(k, v)| v.map(|(c, _)| (k, c)))
        .collect();
    let measured = |k: usize| out[k].is_some_and(|(_, p)| p == Provenance::Measured);
    let mut filled = out.clone();
    for k in 0..n {
        if out[k].is_some() {
            continue;
        }
        let left: Vec<&(usize, f64)> = anchors.iter().filter(|a| a.0 < k).collect();
        let right: Vec<&(usize, f64)> = anchors.iter().filter(|a| a.0 > k).collect();
        filled[k] = match (left.last(), right.first()) {
            (Some(&&(i, a)), Some(&&(j, b))) => (measured(i) || measured(j)).then(|| {
                let u = (k - i) as f64 / (j - i) as f64;
                (a + u * (b - a), Provenance::Interpolated)
            }),
            _ if rules.extrapolate => {
                // The two nearest known classes on the side towards the column's data.
                let two: Option<((usize, f64), (usize, f64))> = if left.len() >= 2 {
                    Some((*left[left.len() - 2], *left[left.len() - 1]))
                } else if right.len() >= 2 {
                    Some((*right[1], *right[0]))
                } else {
                    None
                };
                two.filter(|((i, _), (j, _))| measured(*i) || measured(*j))
                    .map(|((i, a), (j, b))| {
                        let slope = (b - a) / (j as f64 - i as f64);
                        let v = b + slope * (k as f64 - j as f64);
                        (v.clamp(0.0, 1.0), Provenance::Extrapolated)
                    })
            }
            _ => None,
        };
    }
    filled
        .into_iter()
        .map(|v| v.unwrap_or((rules.fallback_cost, Provenance::Fallback)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const CLASSES: [i32; 7] = [-3, -2, -1, 0, 1, 2, 3];
    const RULES: FillRules = FillRules {
        extrapolate: true,
        fallback_cost: 1.0,
    };

    fn col(known: [Option<f64>; 7]) -> Vec<(f64, Provenance)> {
        fill_column(&CLASSES, &known, &[false; 7], false, RULES)
    }

    /// Table 5's measured LV classes (−1, +1, +2: L = (0.05, 0.47), (0.18, 0.47), (0.25, 0.41),
    /// so by Eq. 7 with w = (1, 0.5) costs 0.285, 0.415, 0.455) filled by Eq. 8: class 0 lies
    /// between −1 and +1 and is interpolated, (0.285 + 0.415) / 2 = 0.35 (extrapolating from +1
    /// and +2 instead would give 0.375); +3 extrapolates from +1 and +2, 0.455 + 0.04 = 0.495;
    /// −2 and −3 extrapolate from −1 and the interpolated 0 (step 0.065): 0.22 and 0.155.
    /// Table 6 prints 0.13 / 0.00 / 0.28 / 0.42 / 0.47 / 0.51 / 0.56 for LV −3 … +3: not these
    /// (docs/method.md, "Table 6 against Table 5").
    #[test]
    fn the_lv_column_of_table_5_filled_by_eq_8() {
        let (m1, p1, p2) = (0.05 + 0.5 * 0.47, 0.18 + 0.5 * 0.47, 0.25 + 0.5 * 0.41);
        let f = col([None, None, Some(m1), None, Some(p1), Some(p2), None]);
        let expected = [0.155, 0.22, 0.285, 0.35, 0.415, 0.455, 0.495];
        for (k, (got, want)) in f.iter().zip(expected).enumerate() {
            assert!(
                (got.0 - want).abs() < 1e-12,
                "class {}: {got:?} vs {want}",
                k as i32 - 3
            );
        }
        assert_eq!(f[3].1, Provenance::Interpolated);
        assert!(
            [0, 1, 6]
                .iter()
                .all(|&k| f[k].1 == Provenance::Extrapolated)
        );
    }

    /// Extrapolation from two known classes on one side: 0.28 at −1 and 0.42 at 0 give 0.14 at
    /// −2, 0 at −3 (clamped) and 0.56 at +1. (Table 6 prints 0.13 at −2 and 0.47 at +1 for
    /// LV, whose class 0 is blank in Table 5: an example of the rule, not of the paper's table.)
    #[test]
    fn extrapolation_from_two_known_classes() {
        let f = col([None, None, Some(0.28), Some(0.42), None, None, None]);
        assert!((f[1].0 - 0.14).abs() < 1e-12 && f[1].1 == Provenance::Extrapolated);
        assert!(f[0].0.abs() < 1e-12 && f[0].1 == Provenance::Extrapolated);
        assert!((f[4].0 - 0.56).abs() < 1e-12);
        assert_eq!(f[2], (0.28, Provenance::Measured));
    }

    #[test]
    fn interpolates_between_and_falls_back_alone() {
        let f = col([None, Some(0.2), None, None, Some(0.5), None, None]);
        assert!((f[2].0 - 0.3).abs() < 1e-12 && f[2].1 == Provenance::Interpolated);
        assert!((f[3].0 - 0.4).abs() < 1e-12);
        let single = col([None, None, None, Some(0.3), None, None, None]);
        assert_eq!(single[0], (1.0, Provenance::Fallback));
        assert_eq!(single[3], (0.3, Provenance::Measured));
        let off = fill_column(
            &CLASSES,
            &[None, None, Some(0.28), Some(0.42), None, None, None],
            &[false; 7],
            false,
            FillRules {
                extrapolate: false,
                fallback_cost: 0.9,
            },
        );
        assert_eq!(off[0], (0.9, Provenance::Fallback));
    }

    #[test]
    fn attempted_classes_and_everything_steeper_are_not_traversable() {
        let mut attempted = [false; 7];
        attempted[5] = true; // class 2 failed
        let f = fill_column(
            &CLASSES,
            &[None, Some(0.3), Some(0.3), Some(0.3), None, None, None],
            &attempted,
            false,
            RULES,
        );
        assert_eq!(f[5], (1.0, Provenance::NotTraversable));
        assert_eq!(f[6], (1.0, Provenance::NotTraversable));
        // Class 1 lies between measured 0 (0.3) and not-traversable 2 (1.0).
        assert!((f[4].0 - 0.65).abs() < 1e-12 && f[4].1 == Provenance::Interpolated);
        // Downhill −3 extrapolates from −2 and −1 (flat line).
        assert!((f[0].0 - 0.3).abs() < 1e-12);
    }

    #[test]
    fn marks_alone_fill_nothing() {
        // Attempts failed steep up and steep down, the flat was never driven: unknown, not
        // drivable at the marks' cost 1.
        let mut attempted = [false; 7];
        attempted[0] = true;
        attempted[6] = true;
        let f = fill_column(&CLASSES, &[None; 7], &attempted, false, RULES);
        assert_eq!(f[0], (1.0, Provenance::NotTraversable));
        assert_eq!(f[3], (1.0, Provenance::Fallback));
        // Two marks on one side extrapolate nothing either.
        let mut up = [false; 7];
        up[5] = true;
        let g = fill_column(&CLASSES, &[None; 7], &up, false, RULES);
        assert_eq!(
            (g[5].1, g[6].1),
            (Provenance::NotTraversable, Provenance::NotTraversable)
        );
        assert_eq!(g[3], (1.0, Provenance::Fallback));
    }

    proptest! {
        #[test]
        fn linear_columns_are_reproduced(a in 0.0f64..0.3, b in -0.04f64..0.04,
                                          mask in proptest::collection::vec(any::<bool>(), 7)) {
            let truth: Vec<f64> = (0..7).map(|k| a + b * k as f64 + 0.25).collect();
            let mut known: Vec<Option<f64>> = truth.iter().zip(&mask).map(|(v, m)| m.then_some(*v)).collect();
            known[1] = Some(truth[1]);
            known[4] = Some(truth[4]);
            let f = fill_column(&CLASSES, &known, &[false; 7], false, RULES);
            for k in 0..7 {
                prop_assert!((f[k].0 - truth[k].clamp(0.0, 1.0)).abs() < 1e-9);
            }
        }

        #[test]
        fn measured_stay_blocked_are_one_all_in_unit_interval(
            known in proptest::collection::vec(proptest::option::of(0.0f64..=1.0), 7),
            attempted in proptest::collection::vec(any::<bool>(), 7),
            blocked in any::<bool>()) {
            let f = fill_column(&CLASSES, &known, &attempted, blocked, RULES);
            for k in 0..7 {
                prop_assert!((0.0..=1.0).contains(&f[k].0));
                if blocked {
                    prop_assert_eq!(f[k], (1.0, Provenance::Blocked));
                } else if let Some(v) = known[k] {
                    prop_assert_eq!(f[k], (v, Provenance::Measured));
                } else if attempted[k] {
                    prop_assert_eq!(f[k], (1.0, Provenance::NotTraversable));
                }
            }
        }
    }
}
