//! Terrain: DEM gradients and slope classes. Raster I/O lives in `crate::io::geotiff`.

pub mod blocks;
pub mod dem;
pub mod export;
pub mod raster;
pub mod slope;

pub use slope::{Gradient, directional_slope_deg, hillshade, horn_gradient};

/// The slope class of a directional slope, given increasing edges (degrees).
/// Classes are numbered so the class containing 0° is 0, negative downhill; values beyond the
/// outer edges fall in the outer classes. Intervals are closed-open, the last one closed.
///
/// ```
/// use locomap::terrain::slope_class;
/// // The paper's edges: classes −3 … +3.
/// let edges = [-45.0, -15.0, -10.0, -3.0, 3.0, 10.0, 15.0, 45.0];
/// assert_eq!(slope_class(0.0, &edges), 0);
/// assert_eq!(slope_class(3.0, &edges), 1); // closed-open: 3° starts class +1
/// assert_eq!(slope_class(-3.5, &edges), -1);
/// assert_eq!(slope_class(45.0, &edges), 3); // the last interval is closed
/// assert_eq!(slope_class(80.0, &edges), 3); // beyond the edges: the outer class
/// assert_eq!(slope_class(-60.0, &edges), -3);
/// ```
pub fn slope_class(slope_deg: f64, edges: &[f64]) -> i32 {
    let zero = zero_class_index(edges) as i32;
    let n = edges.len() - 1;
    // Index of the interval [edges[k], edges[k+1]) containing the value.
    let k = edges[1..n].partition_point(|&e| e <= slope_deg);
    k as i32 - zero
}

/// Index (0-based, from the lowest interval) of the interval that contains 0°.
pub(crate) fn zero_class_index(edges: &[f64]) -> usize {
    let n = edges.len() - 1;
    edges[1..n].partition_point(|&e| e <= 0.0)
}

/// All slope class numbers for these edges, lowest first (e.g. −3..=3).
pub fn slope_classes(edges: &[f64]) -> Vec<i32> {
    let zero = zero_class_index(edges) as i32;
    (0..(edges.len() - 1) as i32).map(|k| k - zero).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_classes() {
        let e = crate::config::paper::slope_edges_deg();
        assert_eq!(slope_classes(&e), vec![-3, -2, -1, 0, 1, 2, 3]);
        assert_eq!(slope_class(-50.0, &e), -3);
        assert_eq!(slope_class(-15.0, &e), -2);
        assert_eq!(slope_class(-15.0001, &e), -3);
        assert_eq!(slope_class(-3.0, &e), 0);
        assert_eq!(slope_class(2.999, &e), 0);
        assert_eq!(slope_class(3.0, &e), 1);
        assert_eq!(slope_class(15.0, &e), 3);
        assert_eq!(slope_class(45.0, &e), 3);
        assert_eq!(slope_class(80.0, &e), 3);
    }
}
