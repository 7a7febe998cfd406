//! The paper's constants (Eder et al. 2023), written once. Every config default that follows
//! the paper takes its value from here, so "the paper's configuration" has one definition.

/// Sampling period T of the common feature grid [s] (§4.3).
pub(crate) const PERIOD_S: f64 = 1.0;
/// The paper's slope classes [deg]: −3 [−45,−15) … 0 [−3,3) … 3 [15,45] (§4.2).
pub(crate) const SLOPE_EDGES_DEG: [f64; 8] = [-45.0, -15.0, -10.0, -3.0, 3.0, 10.0, 15.0, 45.0];
/// Weight of the (inverted) velocity feature in the cost function (Eq. 7).
pub(crate) const W_VELOCITY: f64 = 1.0;
/// Weight of the (negated) smoothness feature in the cost function (Eq. 7).
pub(crate) const W_SMOOTHNESS: f64 = 0.5;
/// Safety limit ρ: a class with a normalised feature at or above it costs 1 (Eq. 6).
pub(crate) const SAFETY_LIMIT: f64 = 0.95;
/// ε: a bin with fewer samples is "insufficient" (§3.2).
pub(crate) const MIN_SAMPLES: usize = 6;
/// G: Gaussian mixture components of the outlier filter (Eq. 5).
pub(crate) const GMM_COMPONENTS: usize = 1;
/// λ: samples whose mixture density is below it are outliers (Eq. 5).
pub(crate) const GMM_DENSITY_THRESHOLD: f64 = 0.01;
/// SAL frequency band [Hz] (§4.3).
pub(crate) const SAL_BAND_HZ: [f64; 2] = [20.0, 35.0];
/// K: at most this many held-out validation segments (§4.4).
pub(crate) const MAX_SEGMENTS: usize = 9;
/// Maximum length of a held-out segment [m] (§4.4).
pub(crate) const MAX_SEGMENT_LENGTH_M: f64 = 40.0;

/// The paper's slope edges as a vector (what configs hold).
pub fn slope_edges_deg() -> Vec<f64> {
    SLOPE_EDGES_DEG.to_vec()
}
