//! The kernel `amplitude · k(r)` (r = distance / length scale) and its hyper-parameters, with the
//! descriptor distance of [`super`]'s header (one-hot land cover, slope in units).

use crate::models::Descriptor;

/// The kernel's shape k(r), r = distance / length scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// Squared exponential, exp(−r²/2).
    Rbf,
    /// Exponential (Matérn ½), exp(−r).
    Exponential,
}

/// Kernel hyper-parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hyper {
    /// The kernel's shape.
    pub kernel: Kernel,
    /// Signal variance (scikit-learn's `ConstantKernel` value).
    pub amplitude: f64,
    /// Length scale, in descriptor units.
    pub length_scale: f64,
    /// Observation-noise variance (scikit-learn's `WhiteKernel` noise level).
    pub noise: f64,
    /// Degrees of slope per descriptor unit.
    pub slope_unit_deg: f64,
}

impl Hyper {
    /// The covariance of two descriptors (without noise).
    pub fn k(&self, a: &Descriptor, b: &Descriptor) -> f64 {
        let ds = (a.slope_deg - b.slope_deg) / self.slope_unit_deg;
        let d2 = if a.land_cover == b.land_cover {
            0.0
        } else {
            2.0
        } + ds * ds;
        let r2 = d2 / (self.length_scale * self.length_scale);
        self.amplitude
            * match self.kernel {
                Kernel::Rbf => (-0.5 * r2).exp(),
                Kernel::Exponential => (-r2.sqrt()).exp(),
            }
    }
}
