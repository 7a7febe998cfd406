//! Velocity: horizontal path length of the GNSS positions in the window over its duration
//! (METHOD.md §2). Lower is worse; the table inverts it at normalisation.

use super::{Feature, Sensor, Window};
use crate::config::FeatureName;

/// Speed over ground [m/s].
pub struct Velocity;

impl Feature for Velocity {
    fn name(&self) -> FeatureName {
        FeatureName::Velocity
    }
    fn sensor(&self) -> Sensor {
        Sensor::Gnss
    }
    fn compute(&mut self, w: &Window) -> f64 {
        let (t, x, y) = (w.gnss_t, w.x, w.y);
        let duration = t[t.len() - 1] - t[0];
        if duration <= 0.0 {
            return f64::NAN;
        }
        let length: f64 = (1..t.len())
            .map(|k| (x[k] - x[k - 1]).hypot(y[k] - y[k - 1]))
            .sum();
        length / duration
    }
}
