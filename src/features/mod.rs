//! Locomotion features computed per window: smoothness (SAL / SPARC) and stability.
//! Velocity and heading come from the GNSS track (issue 3 wires the full extraction).

pub mod sal;
pub mod stability;

pub use sal::SpectralArcLength;
pub use stability::roll_stability;
