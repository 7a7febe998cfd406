//! Bins by terrain class (METHOD.md §5): count, mean or median and σ of every normalised
//! feature, and the marginals (the "Overall" row and column of the paper's Table 5).

use crate::config::Aggregate;
use crate::sample::Sample;
use crate::table::Scaling;
use std::collections::BTreeMap;

/// Aggregate of one set of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Bin {
    /// Samples in the bin.
    pub n: usize,
    /// Mean (or median) of each normalised feature.
    pub l: Vec<f64>,
    /// Standard deviation of each normalised feature (population).
    pub sd: Vec<f64>,
    /// Mean raw value of each feature (for reading the table in physical units).
    pub raw: Vec<f64>,
}

/// All bins of a platform.
#[derive(Debug, Clone)]
pub struct Bins {
    /// (land-cover code, slope class) → bin.
    pub cells: BTreeMap<(u8, i32), Bin>,
    /// Per land cover over every slope class (the "Overall" column).
    pub by_land_cover: BTreeMap<u8, Bin>,
    /// Per slope class over every land cover (the "Overall" row).
    pub by_slope_class: BTreeMap<i32, Bin>,
    /// Every training sample.
    pub overall: Bin,
}

/// (normalised, raw) feature vectors of the samples of one bin.
type BinRows = Vec<(Vec<f64>, Vec<f64>)>;

fn aggregate(rows: &[(Vec<f64>, Vec<f64>)], how: Aggregate, dims: usize) -> Bin {
    let n = rows.len();
    let mut l = vec![f64::NAN; dims];
    let mut sd = vec![f64::NAN; dims];
    let mut raw = vec![f64::NAN; dims];
    if n > 0 {
        for j in 0..dims {
            let mut v: Vec<f64> = rows.iter().map(|r| r.0[j]).collect();
            let (mean, s) = crate::stats::mean_and_population_sd(&v);
            sd[j] = s;
            raw[j] = rows.iter().map(|r| r.1[j]).sum::<f64>() / n as f64;
            l[j] = match how {
                Aggregate::Mean => mean,
                Aggregate::Median => {
                    v.sort_by(f64::total_cmp);
                    if n % 2 == 1 {
                        v[n / 2]
                    } else {
                        0.5 * (v[n / 2 - 1] + v[n / 2])
                    }
                }
            };
        }
    }
    Bin { n, l, sd, raw }
}

/// Bins the kept, classified samples.
pub fn bin_samples(samples: &[Sample], scaling: &Scaling, how: Aggregate) -> Bins {
    let dims = scaling.features.len();
    let mut cells: BTreeMap<(u8, i32), BinRows> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.kept()) {
        let Some(t) = s.terrain else { continue };
        let l = scaling.normalise_sample(s);
        let raw = scaling
            .features
            .iter()
            .map(|f| s.value(f.feature))
            .collect();
        cells
            .entry((t.land_cover, t.slope_class))
            .or_default()
            .push((l, raw));
    }
    let mut by_lc: BTreeMap<u8, BinRows> = BTreeMap::new();
    let mut by_sc: BTreeMap<i32, BinRows> = BTreeMap::new();
    let mut all = Vec::new();
    for (&(lc, sc), rows) in &cells {
        by_lc.entry(lc).or_default().extend(rows.iter().cloned());
        by_sc.entry(sc).or_default().extend(rows.iter().cloned());
        all.extend(rows.iter().cloned());
    }
    Bins {
        cells: cells
            .iter()
            .map(|(k, r)| (*k, aggregate(r, how, dims)))
            .collect(),
        by_land_cover: by_lc
            .iter()
            .map(|(k, r)| (*k, aggregate(r, how, dims)))
            .collect(),
        by_slope_class: by_sc
            .iter()
            .map(|(k, r)| (*k, aggregate(r, how, dims)))
            .collect(),
        overall: aggregate(&all, how, dims),
    }
}
