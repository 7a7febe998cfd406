//! Means and standard deviations, written once. Each name says whether it divides by n
//! (population) or by n − 1 (sample). Sums run left to right, so results are reproducible.

/// Arithmetic mean (NaN for no values).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Population variance Σ(x − mean)² / n around a given mean.
pub(crate) fn population_variance_about(x: impl Iterator<Item = f64>, mean: f64, n: usize) -> f64 {
    x.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64
}

/// Population standard deviation sqrt(Σ(x − mean)² / n); 0 for fewer than two values.
pub(crate) fn population_sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    let m = mean(x);
    population_variance_about(x.iter().copied(), m, x.len()).sqrt()
}

/// Mean and population standard deviation (NaN for no values).
pub(crate) fn mean_and_population_sd(x: &[f64]) -> (f64, f64) {
    let m = mean(x);
    (
        m,
        population_variance_about(x.iter().copied(), m, x.len()).sqrt(),
    )
}

/// Mean and sample standard deviation sqrt(Σ(x − mean)² / (n − 1)) of the finite values;
/// NaN for none, sd 0 for one.
pub fn finite_mean_and_sample_sd(x: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = x.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = mean(&v);
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    (m, sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn population_and_sample_differ_by_bessel() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, population sd 2, sample sd sqrt(32/7).
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_eq!(mean(&x), 5.0);
        assert_eq!(population_sd(&x), 2.0);
        assert_eq!(mean_and_population_sd(&x), (5.0, 2.0));
        let (m, sd) = finite_mean_and_sample_sd(x.iter().copied().chain([f64::NAN]));
        assert_eq!(m, 5.0);
        assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-15, "{sd}");
        assert_eq!(population_sd(&[3.0]), 0.0);
        assert!(finite_mean_and_sample_sd([f64::NAN].into_iter()).0.is_nan());
    }
}
