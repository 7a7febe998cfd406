//! Expert paths: three plausibly imperfect human routes per platform for its start/goal pair,
//! drawn on a provisional cost from the platform's truth table plus a human bias, then
//! simplified to coarse vertices and jittered like a hand-drawn line.

use super::drive::{blocked, cell_index, cell_uv};
use super::grid_search::astar;
use super::site::{CELL_M, Site, code};
use super::truth::TruthRow;
use geo::{LineString, Simplify};
use locomap::terrain::slope_class;
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// How an expert deviates from the true cost.
#[derive(Clone, Copy, Debug)]
pub enum Bias {
    /// Keeps to roads, tracks and paths.
    Ways,
    /// Prefers open ground, avoids forest and tall vegetation.
    OpenGround,
    /// Draws a fairly direct line, giving distance much weight.
    Direct,
}

impl Bias {
    pub const ALL: [Bias; 3] = [Bias::Ways, Bias::OpenGround, Bias::Direct];
    pub fn describe(self) -> &'static str {
        match self {
            Bias::Ways => "keeps to roads, tracks and paths",
            Bias::OpenGround => "prefers open ground, avoids forest and tall vegetation",
            Bias::Direct => "draws a fairly direct line",
        }
    }
}

/// Provisional true cost per (code, slope class) from truth rows: min–max over the table,
/// velocity inverted and SAL negated, weights 1.0 / 0.5; not traversable → None.
pub fn provisional_costs(truth: &[TruthRow]) -> impl Fn(u8, i32) -> Option<f64> + '_ {
    let ok: Vec<&TruthRow> = truth.iter().filter(|r| r.traversable).collect();
    let (vmin, vmax) = ok.iter().fold((f64::MAX, f64::MIN), |a, r| {
        (a.0.min(r.speed_mps), a.1.max(r.speed_mps))
    });
    let (smin, smax) = ok.iter().fold((f64::MAX, f64::MIN), |a, r| {
        (a.0.min(r.sal), a.1.max(r.sal))
    });
    move |c: u8, k: i32| {
        let r = truth.iter().find(|r| r.code == c && r.slope_class == k)?;
        if !r.traversable {
            return None;
        }
        let lv = (vmax - r.speed_mps) / (vmax - vmin).max(1e-9);
        let ls = (smax - r.sal) / (smax - smin).max(1e-9);
        Some((lv + 0.5 * ls).min(1.0))
    }
}

/// One expert's path (local metres) from `from` to `to`, or None if the expert finds none.
pub fn draw(
    site: &Site,
    cost: &dyn Fn(u8, i32) -> Option<f64>,
    edges: &[f64],
    bias: Bias,
    from: (f64, f64),
    to: (f64, f64),
    rng: &mut Xoshiro256PlusPlus,
) -> Option<Vec<(f64, f64)>> {
    let (a, b) = (
        cell_index(site, from.0, from.1)?,
        cell_index(site, to.0, to.1)?,
    );
    let (lc, z) = (&site.land_cover, &site.dem);
    let path = astar(
        site.grid.cols,
        site.grid.rows,
        CELL_M,
        a,
        b,
        false,
        0.05,
        |p, q, dist| {
            if blocked(lc[q]) {
                return None;
            }
            let slope = ((z[q] - z[p]) as f64 / dist).atan().to_degrees();
            let c = cost(lc[q], slope_class(slope, edges))?;
            let way = matches!(lc[q], code::RO | code::DR | code::P);
            let extra = match bias {
                Bias::Ways => {
                    if way {
                        0.0
                    } else {
                        0.35
                    }
                }
                Bias::OpenGround => {
                    if matches!(lc[q], code::NF | code::HV | code::SL | code::MV) {
                        0.5
                    } else {
                        0.0
                    }
                }
                Bias::Direct => 0.0,
            };
            let c = match bias {
                Bias::Direct => 0.4 * c + 0.6,
                _ => c + extra + 0.05,
            };
            Some(dist * c)
        },
    )?;
    let line: LineString<f64> = path
        .iter()
        .map(|&i| cell_uv(site, i))
        .collect::<Vec<_>>()
        .into();
    let coarse = line.simplify(8.0);
    let mut pts: Vec<(f64, f64)> = coarse.points().map(|p| (p.x(), p.y())).collect();
    let n = pts.len();
    for (k, p) in pts.iter_mut().enumerate() {
        if k > 0 && k + 1 < n {
            p.0 += 1.5 * (rng.gen_range(0.0..1.0) - 0.5) * 2.0;
            p.1 += 1.5 * (rng.gen_range(0.0..1.0) - 0.5) * 2.0;
        }
    }
    Some(pts)
}
