//! Map headings, written once: a layered map has `n` layers (4, 8 or 16; 1 for a cost raster
//! that is the same in every direction), layer `k` is the compass bearing `360 · k / n` degrees
//! clockwise from north (map up), named N, NNE, NE, … A step or segment with an east/north
//! offset belongs to the layer of the nearest bearing.

/// The heading layers of a map.
///
/// ```
/// use locomap::heading::Headings;
/// let h = Headings::new(8);
/// assert_eq!((h.name(0), h.name(1), h.name(6)), ("N".into(), "NE".into(), "W".into()));
/// assert_eq!(h.bearing_deg(2), 90.0);
/// let (east, north) = h.unit_vector(2);
/// assert!((east - 1.0).abs() < 1e-12 && north.abs() < 1e-12);
/// assert_eq!(Headings::new(16).name(1), "NNE");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Headings {
    n: usize,
}

impl Headings {
    /// `n` layers (at least 1).
    pub fn new(n: usize) -> Self {
        Self { n: n.max(1) }
    }

    /// Number of layers.
    pub fn count(self) -> usize {
        self.n
    }

    /// Bearing of layer `k` [deg clockwise from north].
    pub fn bearing_deg(self, k: usize) -> f64 {
        360.0 * k as f64 / self.n as f64
    }

    /// Unit vector (east, north) of layer `k`.
    pub fn unit_vector(self, k: usize) -> (f64, f64) {
        let h = self.bearing_deg(k).to_radians();
        (h.sin(), h.cos())
    }

    /// Compass name of layer `k` (N, NNE, NE, … for 16; N, NE, E, … for 8; N, E, S, W for 4).
    pub fn name(self, k: usize) -> String {
        const SIXTEEN: [&str; 16] = [
            "N", "NNE", "NE", "ENE", "E", "ESE", "SE", "SSE", "S", "SSW", "SW", "WSW", "W", "WNW",
            "NW", "NNW",
        ];
        SIXTEEN[(k * 16 / self.n) % 16].to_string()
    }

    /// The layer of a direction given as an (east, north) offset: the nearest bearing.
    #[inline]
    pub(crate) fn layer_of(self, east: f64, north: f64) -> usize {
        if self.n == 1 {
            return 0;
        }
        let bearing = east.atan2(north).to_degrees().rem_euclid(360.0);
        ((bearing / (360.0 / self.n as f64)).round() as usize) % self.n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_bearings_and_layers_agree() {
        let h = Headings::new(8);
        let names: Vec<String> = (0..8).map(|k| h.name(k)).collect();
        assert_eq!(names, ["N", "NE", "E", "SE", "S", "SW", "W", "NW"]);
        assert_eq!(h.bearing_deg(3), 135.0);
        for k in 0..8 {
            let (e, n) = h.unit_vector(k);
            assert_eq!(h.layer_of(e, n), k, "layer {k}");
        }
        // A step 20° east of north is still N with 8 layers, NNE with 16.
        let (e, n) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
        assert_eq!(h.layer_of(e, n), 0);
        assert_eq!(Headings::new(16).layer_of(e, n), 1);
        assert_eq!(Headings::new(4).name(3), "W");
        assert_eq!(Headings::new(1).layer_of(-1.0, 0.0), 0);
    }
}
