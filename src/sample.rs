//! The per-time-step sample every stage after feature extraction works on, and why a sample
//! was dropped (every dropped sample keeps its reason; nothing disappears silently).

use crate::config::FeatureName;

/// Why a sample takes no part in the cost table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DropReason {
    /// Its window spans a gap of a sensor (or lacks samples of one).
    Gap,
    /// Its window overlaps an operator intervention.
    Intervention,
    /// Faster than the platform can go (1.25 × its `max_speed_mps`): a GNSS jump, not driving.
    ImplausibleSpeed,
    /// The platform stood still (net speed over the window below `window.min_speed_mps`): its
    /// heading is GNSS noise and its features say nothing about the terrain.
    Stationary,
    /// The GNSS features' mixture density is below λ.
    GmmGnss,
    /// The IMU features' mixture density is below λ.
    GmmImu,
    /// Its position is outside the DEM or the land-cover raster.
    OffRaster,
    /// The DEM (or its 3×3 neighbourhood) or the land cover is nodata under it.
    Nodata,
    /// Its window starts or ends on another land cover than its centre (a boundary sample).
    MixedLandCover,
    /// Kept out of the table to validate it (a held-out segment); still scored.
    HeldOut,
}

impl DropReason {
    /// All reasons in precedence order (a sample keeps the first that applies).
    pub const ALL: [DropReason; 10] = [
        DropReason::Gap,
        DropReason::Intervention,
        DropReason::ImplausibleSpeed,
        DropReason::Stationary,
        DropReason::GmmGnss,
        DropReason::GmmImu,
        DropReason::OffRaster,
        DropReason::Nodata,
        DropReason::MixedLandCover,
        DropReason::HeldOut,
    ];

    /// The name written in the `dropped` column.
    pub fn as_str(self) -> &'static str {
        match self {
            DropReason::Gap => "gap",
            DropReason::Intervention => "intervention",
            DropReason::ImplausibleSpeed => "implausible_speed",
            DropReason::GmmGnss => "gmm_gnss",
            DropReason::GmmImu => "gmm_imu",
            DropReason::OffRaster => "off_raster",
            DropReason::Nodata => "nodata",
            DropReason::Stationary => "stationary",
            DropReason::MixedLandCover => "mixed_land_cover",
            DropReason::HeldOut => "held_out",
        }
    }
}

/// One grid time of one recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Index of the recording it came from (0 for a single recording).
    pub recording: usize,
    /// Grid time [s] (window centre).
    pub t: f64,
    /// Position at `t` in the output CRS [m].
    pub x: f64,
    /// Northing in the site CRS [m].
    pub y: f64,
    /// Direction of the net displacement over the window [deg clockwise from grid north].
    pub heading_deg: f64,
    /// Net heading change over the window [deg, counter-clockwise positive]: the IMU's yaw rate
    /// integrated (trapezoid rule), so it is known also when the platform turns in place; NaN
    /// where the window has no IMU samples.
    pub turn_deg: f64,
    /// Raw feature values, indexed like [`FeatureName::ALL`]; NaN where not computed.
    pub values: [f64; 3],
    /// Why the sample was dropped, if it was.
    pub dropped: Option<DropReason>,
    /// Terrain class under the sample, once classified.
    pub terrain: Option<TerrainClass>,
    /// Positions at the window's start and end (t − a, t + b).
    pub ends: [(f64, f64); 2],
}

/// The terrain class of a sample: land cover under it and directional slope along its heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainClass {
    /// Land-cover code (legend).
    pub land_cover: u8,
    /// Directional slope `atan(∇z · ĥ)` [deg], positive uphill.
    pub slope_deg: f64,
    /// Slope class (−3…3 with the paper's edges).
    pub slope_class: i32,
}

impl Sample {
    /// The raw value of one feature.
    pub fn value(&self, f: FeatureName) -> f64 {
        self.values[f as usize]
    }

    /// Speed over ground [m/s] (the velocity feature).
    pub fn speed_mps(&self) -> f64 {
        self.value(FeatureName::Velocity)
    }

    /// Marks the sample dropped unless an earlier reason already applies.
    pub(crate) fn drop_for(&mut self, reason: DropReason) {
        if self.dropped.is_none_or(|r| reason < r) {
            self.dropped = Some(reason);
        }
    }

    /// Whether no rule dropped the sample.
    pub fn kept(&self) -> bool {
        self.dropped.is_none()
    }
}

/// Kept and dropped counts by reason, for the summary line.
pub(crate) fn drop_counts(samples: &[Sample]) -> (usize, Vec<(DropReason, usize)>) {
    let kept = samples.iter().filter(|s| s.kept()).count();
    let by = DropReason::ALL
        .iter()
        .map(|&r| (r, samples.iter().filter(|s| s.dropped == Some(r)).count()))
        .filter(|&(_, n)| n > 0)
        .collect();
    (kept, by)
}
