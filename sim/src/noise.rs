//! Seeded, deterministic 2-D value noise and fractal sums of it, for the simulated site.
//!
//! Hand-written because it is 40 lines and must be bit-for-bit reproducible across machines
//! and crate versions (the committed rasters are golden files).

/// splitmix64: a well-mixed 64-bit hash.
pub fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Lattice value in [−1, 1] for integer point (ix, iy) of layer `seed`.
fn lattice(seed: u64, ix: i64, iy: i64) -> f64 {
    let h = mix64(seed ^ mix64((ix as u64).wrapping_mul(0x632B_E59B_D9B4_E019) ^ (iy as u64)));
    (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn smooth(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise at (x, y) with feature size `scale` (same units as x, y); values in [−1, 1].
pub fn value(seed: u64, x: f64, y: f64, scale: f64) -> f64 {
    let (u, v) = (x / scale, y / scale);
    let (x0, y0) = (u.floor(), v.floor());
    let (fx, fy) = (smooth(u - x0), smooth(v - y0));
    let (ix, iy) = (x0 as i64, y0 as i64);
    let a = lattice(seed, ix, iy);
    let b = lattice(seed, ix + 1, iy);
    let c = lattice(seed, ix, iy + 1);
    let d = lattice(seed, ix + 1, iy + 1);
    let top = a + (b - a) * fx;
    let bottom = c + (d - c) * fx;
    top + (bottom - top) * fy
}

/// Fractal sum of `octaves` value-noise layers, halving scale and amplitude each time;
/// normalised to roughly [−1, 1].
pub fn fbm(seed: u64, x: f64, y: f64, scale: f64, octaves: u32) -> f64 {
    let (mut sum, mut amp, mut norm, mut s) = (0.0, 1.0, 0.0, scale);
    for o in 0..octaves {
        sum += amp * value(seed.wrapping_add(o as u64 * 7919), x, y, s);
        norm += amp;
        amp *= 0.5;
        s *= 0.5;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_deterministic_bounded_and_continuous() {
        let a = fbm(3, 123.4, 567.8, 100.0, 4);
        assert_eq!(a, fbm(3, 123.4, 567.8, 100.0, 4));
        assert_ne!(a, fbm(4, 123.4, 567.8, 100.0, 4));
        for i in 0..1000 {
            let v = value(1, i as f64 * 3.7, i as f64 * 1.3, 50.0);
            assert!((-1.0..=1.0).contains(&v));
        }
        let d = (value(1, 10.0, 10.0, 50.0) - value(1, 10.01, 10.0, 50.0)).abs();
        assert!(d < 1e-3);
    }
}
