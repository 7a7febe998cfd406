use super::*;
use crate::config::{SegmentDescription, SiteConfig, SlopeSign, ValidationConfig};
use crate::sample::{DropReason, Sample, TerrainClass};

#[test]
fn errors_reproduce_the_paper_table_7() {
    // Husky "DR, negative slope": C_a 4.09, C_p 1.76 → 132.39 % relative to C_p.
    assert!((100.0 * relative(4.09, 1.76, 1.76) - 132.39).abs() < 0.01);
    // Rovo3 "NF, no slope": 3.23 vs 5.08 → 36.42 %.
    assert!((100.0 * relative(3.23, 5.08, 5.08) - 36.42).abs() < 0.01);
    // Eq. 10 as written divides by C_a instead: 56.97 % for the Husky segment.
    assert!((100.0 * relative(4.09, 1.76, 4.09) - 56.97).abs() < 0.01);
    assert!(relative(1.0, 1.0, 0.0).is_nan());
}

/// A scored segment with only a length and its two costs (as the paper's Table 7 gives them).
fn row(length_m: f64, actual: f64, predicted: f64) -> SegmentScore {
    SegmentScore {
        description: String::new(),
        n: 1,
        length_m,
        actual,
        predicted,
        profile: vec![ProfilePoint {
            along_m: length_m,
            actual: 0.5,
            predicted: 0.5,
        }],
    }
}

#[test]
fn combined_row_is_the_length_weighted_mean_of_the_paper() {
    // The paper's Table 7 segment rows (length, C_a, C_p) per robot, and its combined row.
    let rovo3 = [
        (5.08, 3.23, 5.08),
        (6.87, 5.01, 4.28),
        (6.94, 5.96, 5.31),
        (18.31, 9.72, 13.41),
        (10.74, 8.84, 8.86),
        (13.57, 9.61, 11.21),
        (20.63, 15.70, 17.57),
        (35.25, 19.12, 27.45),
    ];
    let husky = [
        (5.08, 3.65, 3.34),
        (5.56, 4.09, 1.76),
        (5.43, 2.86, 2.66),
        (5.46, 2.04, 1.80),
        (19.65, 15.08, 12.52),
        (12.25, 9.20, 6.45),
        (27.62, 15.41, 13.73),
        (11.63, 8.31, 6.89),
        (39.17, 29.79, 24.59),
    ];
    let mercator = [
        (7.45, 3.28, 6.31),
        (5.53, 5.31, 4.86),
        (6.21, 4.10, 5.47),
        (10.29, 7.69, 8.02),
        (9.76, 6.71, 8.47),
        (15.57, 11.51, 13.65),
        (13.80, 9.06, 10.68),
        (18.16, 14.04, 10.53),
    ];
    let spot = [
        (5.16, 3.42, 5.16),
        (5.61, 3.93, 4.00),
        (6.93, 3.04, 3.16),
        (10.78, 7.96, 5.46),
        (20.47, 9.84, 17.03),
        (19.71, 15.49, 12.14),
        (15.05, 10.99, 10.35),
    ];
    let pct = |rows: &[(f64, f64, f64)]| {
        let s: Vec<SegmentScore> = rows.iter().map(|&(l, a, p)| row(l, a, p)).collect();
        100.0 * combined(&s).vs_predicted
    };
    // Printed: Rovo3 20.24 %, Husky 24.47 %, Mercator 21.90 %.
    assert!((pct(&rovo3) - 20.24).abs() < 0.01, "{}", pct(&rovo3));
    assert!((pct(&husky) - 24.47).abs() < 0.01, "{}", pct(&husky));
    // Mercator's rows give 21.53 % (printed 21.90 %), Spot's 26.34 % (printed 19.46 %): the
    // paper's own inconsistencies (docs/method.md).
    assert!((pct(&mercator) - 21.90).abs() < 0.4, "{}", pct(&mercator));
    assert!((pct(&spot) - 26.34).abs() < 0.01, "{}", pct(&spot));
    // The overall 21.75 % is the printed combined rows weighted by each robot's held-out length
    // (21.756 %, printed truncated), not their plain mean (21.52 %).
    let length = |rows: &[(f64, f64, f64)]| rows.iter().map(|r| r.0).sum::<f64>();
    let weighted = [
        (length(&rovo3), 20.24),
        (length(&husky), 24.47),
        (length(&mercator), 21.90),
        (length(&spot), 19.46),
    ];
    let overall = weighted.iter().map(|(l, e)| l * e).sum::<f64>()
        / weighted.iter().map(|(l, _)| l).sum::<f64>();
    assert!((overall - 21.756).abs() < 5e-4, "{overall}");
    assert_eq!((overall * 100.0).trunc() / 100.0, 21.75);
    // The ratio of sums is a different number: for Husky |90.43 − 73.74| / 73.74 = 22.63 %
    // from the rows (the paper's Σ row prints these sums).
    let s: Vec<SegmentScore> = husky.iter().map(|&(l, a, p)| row(l, a, p)).collect();
    let c = combined(&s);
    assert!(
        (100.0 * c.sums_vs_predicted - 22.63).abs() < 0.02,
        "{}",
        c.sums_vs_predicted
    );
    assert!(
        c.vs_actual < c.vs_predicted,
        "under-prediction: e vs C_a is smaller"
    );
    assert_eq!(c.both_cost_1, 0);
    assert_eq!(c.predicted_zero, 0);
    // A segment predicted at cost 0 has no error relative to C_p: it is left out of the row,
    // and counted.
    let c = combined(&[row(10.0, 2.0, 0.0), row(5.0, 2.0, 4.0)]);
    assert_eq!(c.predicted_zero, 1);
    assert!((c.vs_predicted - 0.5).abs() < 1e-12);
}

#[test]
fn segments_at_cost_1_on_both_sides_are_counted() {
    let mut s = row(10.0, 10.0, 10.0);
    let at_1 = |along_m| ProfilePoint {
        along_m,
        actual: 1.0,
        predicted: 1.0,
    };
    s.profile = vec![at_1(0.0), at_1(10.0)];
    let c = combined(&[s.clone(), row(5.0, 2.0, 4.0)]);
    assert_eq!(c.both_cost_1, 1);
    // The length-weighted mean counts the trivial 0 % of the saturated segment: (10·0 + 5·0.5) / 15.
    assert!((c.vs_predicted - 2.5 / 15.0).abs() < 1e-12);
    assert!(combined(&[]).vs_predicted.is_nan());
}

/// Eq. 9 on a hand-computed segment: three samples 0, 3 and 7 m along a line, velocity 1.0,
/// 0.5 and 1.5 m/s scaled over [0, 2] (inverted: L = 0.5, 0.75, 0.25), cost = L (w = 1), the
/// table's class at 0.6. C_a = 0·0.5 + 3·0.75 + 4·0.25 = 3.25, C_p = 0.6·7 = 4.2, errors
/// 0.95 / 4.2 = 22.619 % vs C_p and 0.95 / 3.25 = 29.231 % vs C_a.
/// One segment of samples at `points` with velocities `v` (scaled over [0, 2], inverted, cost = L)
/// on a meadow class of cost 0.6, scored.
fn hand_scored(points: &[(f64, f64)], v: &[f64]) -> SegmentScore {
    use crate::config::{FeatureName, ValidationConfig};
    use crate::sample::{Sample, TerrainClass};
    use crate::table::{CostFunction, FeatureScale, FillRules, LandCover, Provenance, Scaling};
    let sample = |(x, y): (f64, f64), t: f64, v: f64| Sample {
        recording: 0,
        t,
        x,
        y,
        heading_deg: 90.0,
        turn_deg: 0.0,
        values: [v, f64::NAN, f64::NAN],
        dropped: None,
        terrain: Some(TerrainClass {
            land_cover: 1,
            slope_deg: 0.0,
            slope_class: 0,
        }),
        ends: [(x, y); 2],
    };
    let samples: Vec<Sample> = points
        .iter()
        .zip(v)
        .enumerate()
        .map(|(k, (&p, &v))| sample(p, k as f64, v))
        .collect();
    let lcs = [LandCover {
        code: 1,
        abbr: "M".into(),
        name: "meadow".into(),
        blocked: false,
    }];
    let known = [((1u8, 0i32), (0.6, Provenance::Measured))]
        .into_iter()
        .collect();
    let mut table = crate::table::fill_partial(
        &lcs,
        &crate::config::paper::slope_edges_deg(),
        &known,
        &Default::default(),
        FillRules {
            extrapolate: false,
            fallback_cost: 1.0,
        },
    );
    table.scaling = Some(Scaling {
        features: vec![FeatureScale {
            feature: FeatureName::Velocity,
            min: 0.0,
            max: 2.0,
            inverted: true,
        }],
    });
    table.model = Some(CostFunction {
        profile: "v".into(),
        features: vec![FeatureName::Velocity],
        weights: vec![1.0],
        limits: vec![None],
    });
    let h = HoldOut {
        segments: vec![Segment {
            description: 0,
            samples: (0..points.len()).collect(),
            length_m: 0.0,
        }],
        unmatched: Vec::new(),
    };
    let cfg = ValidationConfig {
        segments: vec![crate::config::SegmentDescription {
            description: "M, no slope".into(),
            land_covers: vec!["M".into()],
            slope: crate::config::SlopeSign::None,
            min_classes: 1,
        }],
        ..Default::default()
    };
    score(&samples, &h, &table, &cfg).swap_remove(0)
}

/// Eq. 9 on a hand-computed segment: three samples 0, 3 and 7 m along a line, velocity 1.0,
/// 0.5 and 1.5 m/s scaled over [0, 2] (inverted: L = 0.5, 0.75, 0.25), cost = L (w = 1), the
/// table's class at 0.6. C_a = 0·0.5 + 3·0.75 + 4·0.25 = 3.25, C_p = 0.6·7 = 4.2, errors
/// 0.95 / 4.2 = 22.619 % vs C_p and 0.95 / 3.25 = 29.231 % vs C_a.
#[test]
fn scoring_matches_a_hand_computed_segment() {
    let s = hand_scored(&[(0.0, 0.0), (3.0, 0.0), (7.0, 0.0)], &[1.0, 0.5, 1.5]);
    assert_eq!(s.description, "M, no slope");
    assert!((s.actual - 3.25).abs() < 1e-12, "C_a {}", s.actual);
    assert!((s.predicted - 4.2).abs() < 1e-12, "C_p {}", s.predicted);
    assert!((100.0 * s.error_vs_predicted() - 22.619).abs() < 1e-3);
    assert!((100.0 * s.error_vs_actual() - 29.231).abs() < 1e-3);
    let along: Vec<f64> = s.profile.iter().map(|p| p.along_m).collect();
    assert_eq!(along, [0.0, 3.0, 7.0]);
}

/// Eq. 9's d_i = |p_{i−1} − p_i| on diagonal and turning steps: (0, 0) → (3, 4) → (9, 12) →
/// (14, 12), steps of 5, 10 and 5 m, velocities 1.0, 0.5, 1.5, 1.0 (L = 0.5, 0.75, 0.25, 0.5).
/// By hand C_a = 5·0.75 + 10·0.25 + 5·0.5 = 8.75 and C_p = 0.6·20 = 12. The near misses give
/// other numbers: |dx| + |dy| (7, 14, 5) 11.25; max(|dx|, |dy|) (4, 8, 5) 7.5; the step to the
/// next sample instead of the previous one 11.25; the distance from the first sample
/// (5, 15, 18.44) 13.86.
#[test]
fn scoring_takes_the_euclidean_step_from_the_previous_sample() {
    let s = hand_scored(
        &[(0.0, 0.0), (3.0, 4.0), (9.0, 12.0), (14.0, 12.0)],
        &[1.0, 0.5, 1.5, 1.0],
    );
    assert!((s.actual - 8.75).abs() < 1e-12, "C_a {}", s.actual);
    assert!((s.predicted - 12.0).abs() < 1e-12, "C_p {}", s.predicted);
    let along: Vec<f64> = s.profile.iter().map(|p| p.along_m).collect();
    assert_eq!(along, [0.0, 5.0, 15.0, 20.0]);
}

/// A site of meadow (M, code 1), forest (F, 2) and water (W, 3).
fn three_class_site() -> SiteConfig {
    toml::from_str(
        r##"
        [site]
        name = "t"
        dem = "dem.tif"
        land_cover = "lc.tif"
        crs = "EPSG:32633"
        [[legend]]
        code = 1
        abbr = "M"
        name = "meadow"
        color = "#00ff00"
        [[legend]]
        code = 2
        abbr = "F"
        name = "forest"
        color = "#006600"
        [[legend]]
        code = 3
        abbr = "W"
        name = "water"
        color = "#0000ff"
        "##,
    )
    .unwrap()
}

/// Kept sample `i` of recording 0 at t = i s, x = i m, on a land cover and a slope class.
fn on(i: usize, land_cover: u8, slope_class: i32) -> Sample {
    Sample {
        recording: 0,
        t: i as f64,
        x: i as f64,
        y: 0.0,
        heading_deg: 90.0,
        turn_deg: 0.0,
        values: [1.0, -2.0, 0.01],
        dropped: None,
        terrain: Some(TerrainClass {
            land_cover,
            slope_deg: 6.0 * slope_class as f64,
            slope_class,
        }),
        ends: [(i as f64, 0.0); 2],
    }
}

fn description(name: &str, land_covers: &[&str], slope: SlopeSign) -> SegmentDescription {
    SegmentDescription {
        description: name.into(),
        land_covers: land_covers.iter().map(|a| a.to_string()).collect(),
        slope,
        min_classes: 1,
    }
}

/// Which samples may lie in a segment, by hand: its land cover among the description's, its
/// slope class of the description's sign (−1, 0, 1 against each sign), and kept or dropped only
/// as a boundary sample (mixed land cover); any other drop, or no terrain, never.
#[test]
fn a_sample_matches_a_description_by_land_cover_slope_sign_and_drop_reason() {
    use SlopeSign::{Any, Negative, None as Level, Positive};
    let codes = [1u8, 3];
    // (slope class, sign, matches)
    let signs = [
        (-1, Negative, true),
        (0, Negative, false),
        (1, Negative, false),
        (-1, Level, false),
        (0, Level, true),
        (1, Level, false),
        (-1, Positive, false),
        (0, Positive, false),
        (1, Positive, true),
        (-1, Any, true),
        (0, Any, true),
        (1, Any, true),
    ];
    for (class, sign, expected) in signs {
        let d = description("d", &["M", "W"], sign);
        for lc in [1, 3] {
            assert_eq!(
                matches(&on(0, lc, class), &d, &codes),
                expected,
                "{lc} {class} {sign:?}"
            );
        }
        // Forest is not among the description's land covers, whatever its slope.
        assert!(!matches(&on(0, 2, class), &d, &codes), "F {class} {sign:?}");
    }
    let d = description("d", &["M", "W"], Any);
    for reason in DropReason::ALL {
        let mut s = on(0, 1, 0);
        s.dropped = Some(reason);
        let expected = reason == DropReason::MixedLandCover;
        assert_eq!(matches(&s, &d, &codes), expected, "dropped as {reason:?}");
    }
    let mut unclassified = on(0, 1, 0);
    unclassified.terrain = None;
    assert!(!matches(&unclassified, &d, &codes));
}

/// Segments never touch, on either side, and a drop other than a boundary one splits a run:
/// water samples 5–9 are the only run the first description (W) has, so for every seed its
/// segment is exactly 5–9 (4 m, under the 6 m cap). The second (M or W, any slope) then has
/// 0–3 and 11–14 free, 4 samples each, one short of a segment: unmatched, while with sample 4
/// or sample 10 free (a neighbour test broken on either side) it would find 5. With a 16th
/// sample, 11–15 is a segment. A sample dropped as stationary in a 9-sample meadow run leaves
/// two runs of 4 (unmatched); dropped as a boundary sample, it leaves a run of 9.
#[test]
fn a_segment_s_neighbours_and_dropped_samples_are_never_in_the_next_segment() {
    let site = three_class_site();
    let cfg = ValidationConfig {
        max_length_m: 6.0,
        segments: vec![
            description("W", &["W"], SlopeSign::Any),
            description("M or W", &["M", "W"], SlopeSign::Any),
        ],
        ..Default::default()
    };
    let drive = |n: usize| -> Vec<Sample> {
        (0..n)
            .map(|i| on(i, if (5..=9).contains(&i) { 3 } else { 1 }, 0))
            .collect()
    };
    for seed in 0..20 {
        let h = select_segments(&drive(15), &cfg, &site, 1.0, seed);
        assert_eq!(h.segments.len(), 1, "seed {seed}: {h:?}");
        assert_eq!(h.segments[0].samples, (5..=9).collect::<Vec<_>>());
        assert_eq!(h.segments[0].length_m, 4.0);
        assert_eq!(h.unmatched, [1], "seed {seed}");
        let h = select_segments(&drive(16), &cfg, &site, 1.0, seed);
        assert_eq!(h.segments[1].samples, (11..=15).collect::<Vec<_>>());
        assert!(h.unmatched.is_empty());
    }
    let cfg = ValidationConfig {
        max_length_m: 6.0,
        segments: vec![description("M", &["M"], SlopeSign::None)],
        ..Default::default()
    };
    for (reason, matched) in [
        (DropReason::Stationary, false),
        (DropReason::MixedLandCover, true),
    ] {
        let mut samples: Vec<Sample> = (0..9).map(|i| on(i, 1, 0)).collect();
        samples[4].dropped = Some(reason);
        for seed in 0..20 {
            let h = select_segments(&samples, &cfg, &site, 1.0, seed);
            assert_eq!(
                h.segments.len() == 1,
                matched,
                "{reason:?}, seed {seed}: {h:?}"
            );
        }
    }
}

/// Segment selection on a hand-made drive: 30 samples 1 m apart, the first 15 on meadow (M) on
/// the level with a time gap after sample 6, the last 15 on forest (F) uphill. "M, no slope"
/// must come from one of the two meadow runs (the gap splits them), "F, positive slope" from the
/// forest without touching the meadow segment, and "F, negative slope" has no stretch.
#[test]
fn segments_are_drawn_from_matching_runs_and_never_touch() {
    let site = three_class_site();
    let samples: Vec<Sample> = (0..30)
        .map(|i| {
            let meadow = i < 15;
            let mut s = on(i, if meadow { 1 } else { 2 }, if meadow { 0 } else { 1 });
            // A 5 s gap between samples 6 and 7.
            s.t += if i >= 7 { 5.0 } else { 0.0 };
            s
        })
        .collect();
    let cfg = ValidationConfig {
        max_length_m: 6.0,
        segments: vec![
            description("M, no slope", &["M"], SlopeSign::None),
            description("F, positive slope", &["F"], SlopeSign::Positive),
            description("F, negative slope", &["F"], SlopeSign::Negative),
        ],
        ..Default::default()
    };
    for seed in 0..50 {
        let h = select_segments(&samples, &cfg, &site, 1.0, seed);
        assert_eq!(h.unmatched, [2], "seed {seed}");
        let (m, f) = (&h.segments[0], &h.segments[1]);
        let inside =
            |s: &Segment, lo: usize, hi: usize| s.samples.iter().all(|&i| (lo..=hi).contains(&i));
        assert!(
            inside(m, 0, 6) || inside(m, 7, 14),
            "seed {seed}: {:?} crosses the gap",
            m.samples
        );
        assert!(inside(f, 15, 29), "seed {seed}: {:?}", f.samples);
        for s in [m, f] {
            assert!(
                s.samples.windows(2).all(|w| w[1] == w[0] + 1),
                "consecutive"
            );
            assert!(s.samples.len() >= MIN_SEGMENT_SAMPLES && s.length_m <= 6.0 + 1e-9);
            assert!(
                (s.length_m - (s.samples.len() - 1) as f64).abs() < 1e-9,
                "1 m apart"
            );
        }
        assert!(
            f.samples[0] > m.samples[m.samples.len() - 1] + 1,
            "seed {seed}: segments touch"
        );
    }
}

/// A run is drawn with probability proportional to its usable length (capped at the maximum
/// segment length, plus 1 mm): a 5-sample run of 4 m and, after a time gap, a 100-sample run of
/// 99 m capped at 40 m, so the long one is drawn with p = 40.001 / 44.002 = 0.909. Over 400
/// seeds its share is within 0.06 of that (3.6 binomial σ of 0.0144; seen 0.9075), where equal
/// weights would give 0.5. Inside a run the window starts at a random sample from which the
/// full 40 m still fits, and is the full 40 m.
#[test]
fn a_run_is_drawn_in_proportion_to_its_usable_length() {
    let site = three_class_site();
    let samples: Vec<Sample> = (0..105)
        .map(|i| {
            let mut s = on(i, 1, 0);
            s.t += if i >= 5 { 10.0 } else { 0.0 };
            s
        })
        .collect();
    let cfg = ValidationConfig {
        max_length_m: 40.0,
        segments: vec![description("M", &["M"], SlopeSign::Any)],
        ..Default::default()
    };
    let seeds = 400;
    let (mut starts, mut long) = (std::collections::BTreeSet::new(), 0);
    for seed in 0..seeds {
        let seg = &select_segments(&samples, &cfg, &site, 1.0, seed).segments[0];
        let (first, last) = (seg.samples[0], seg.samples[seg.samples.len() - 1]);
        if first < 5 {
            // The short run whole.
            assert_eq!((first, last, seg.length_m), (0, 4, 4.0), "seed {seed}");
        } else {
            // A full 40 m window, from a start at which one still fits: 5 … 104 − 40 = 64.
            assert_eq!((last - first, seg.length_m), (40, 40.0), "seed {seed}");
            starts.insert(first);
            long += 1;
        }
    }
    let share = long as f64 / seeds as f64;
    assert!((share - 40.001 / 44.002).abs() < 0.06, "share {share}");
    // Starts spread over the whole range (59 of its 60 values seen), not one place.
    assert!(starts.len() >= 50, "{starts:?}");
    assert_eq!((starts.first(), starts.last()), (Some(&5), Some(&64)));
}

/// A description that asks for two land covers (`min_classes = 2`) gets a window that crosses
/// from one to the other: meadow 0–19 then water 20–29 at 1 m, windows of at most 6 m, so the
/// segment holds sample 19 and sample 20 (a window inside one land cover has 5 samples or more
/// but one class, and is drawn again).
#[test]
fn a_segment_asked_for_two_land_covers_crosses_a_boundary() {
    let site = three_class_site();
    let samples: Vec<Sample> = (0..30)
        .map(|i| on(i, if i < 20 { 1 } else { 3 }, 0))
        .collect();
    let mut d = description("M and W", &["M", "W"], SlopeSign::Any);
    d.min_classes = 2;
    let cfg = ValidationConfig {
        max_length_m: 6.0,
        segments: vec![d],
        ..Default::default()
    };
    let mut matched = 0;
    for seed in 0..50 {
        let h = select_segments(&samples, &cfg, &site, 1.0, seed);
        if let Some(seg) = h.segments.first() {
            assert!(
                seg.samples.contains(&19) && seg.samples.contains(&20),
                "seed {seed}: {:?}",
                seg.samples
            );
            matched += 1;
        }
    }
    // A crossing window is 1 in 4 of the draws, 20 draws per description: rarely unmatched.
    assert!(matched >= 45, "{matched} of 50 matched");
}

/// Holding out marks exactly the segments' samples, and a sample already dropped keeps the
/// earlier reason (a boundary sample in a segment stays a boundary sample).
#[test]
fn holding_out_drops_exactly_the_segments_samples() {
    let mut samples: Vec<Sample> = (0..12).map(|i| on(i, 1, 0)).collect();
    samples[3].dropped = Some(DropReason::MixedLandCover);
    let h = HoldOut {
        segments: vec![Segment {
            description: 0,
            samples: (2..=6).collect(),
            length_m: 4.0,
        }],
        unmatched: vec![],
    };
    hold_out(&mut samples, &h);
    let dropped: Vec<Option<DropReason>> = samples.iter().map(|s| s.dropped).collect();
    let mut expected = vec![None; 12];
    expected[2..=6].fill(Some(DropReason::HeldOut));
    expected[3] = Some(DropReason::MixedLandCover);
    assert_eq!(dropped, expected);
}
