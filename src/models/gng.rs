//! Growing neural gas (Fritzke 1995, "A Growing Neural Gas Network Learns Topologies", the
//! algorithm's steps 1–9), as the GNG paper deploys it for traversal cost (Prágr et al.,
//! "Incremental Traversability Assessment Learning using Growing Neural Gas Algorithm", §2–3):
//! units live in the joint space of the descriptor and the cost, d = (one-hot land cover,
//! slope / 10°, cost); the paper's one change, "adding a new node if the current winning unit
//! is not close enough [Marsland et al. 2002] instead of growing every fixed number of
//! adaptations", is read as Marsland's grow-when-required insertion: a sample farther than 0.15
//! from its winner s1 inserts a unit halfway between s1 and the sample, linked to s1 and the
//! second nearest s2 in place of their edge (the paper does not say where the unit goes);
//! otherwise s1 and its neighbours adapt (Fritzke's steps 5–6). The paper's ε_b = 0.2,
//! ε_n = 0.1, a_max = 10, α = 0.5 (the errors of s1 and s2 at an insertion), d = 0.995.
//!
//! Prediction: the unit nearest to the query in the descriptor dimensions (the cost dimension
//! left out, as the paper infers c from d_sa) gives its cost component. GNG has no predictive
//! variance; the sd reported is locomap's addition: the running sd of the costs of the samples
//! the unit won (Welford), 0 before it won two.

use super::{CostModel, Descriptor, ModelKind, Observation, Prediction};
use crate::error::Result;

/// The paper's parameters.
const EPS_B: f64 = 0.2;
const EPS_N: f64 = 0.1;
const A_MAX: u32 = 10;
const ALPHA: f64 = 0.5;
const DECAY: f64 = 0.995;
/// A sample farther than this from its winner inserts a unit.
const INSERT_DISTANCE: f64 = 0.15;
/// Degrees of slope per unit of the joint space.
const SLOPE_UNIT_DEG: f64 = 10.0;

#[derive(Debug, Clone)]
struct Unit {
    /// Joint vector: one-hot land cover, slope / 10°, cost.
    w: Vec<f64>,
    error: f64,
    /// Welford count, mean and M2 of the costs of the samples it won.
    won: (usize, f64, f64),
}

/// The `gng` model.
pub struct Gng {
    land_covers: usize,
    units: Vec<Unit>,
    /// Edge ages, `edges[i][j]` for i < j (None: no edge).
    edges: Vec<Vec<Option<u32>>>,
}

impl Gng {
    /// An empty network over `land_covers` land covers.
    pub fn new(land_covers: usize) -> Self {
        Self {
            land_covers,
            units: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// Units in the network.
    pub fn units(&self) -> usize {
        self.units.len()
    }

    fn joint(&self, o: &Observation) -> Vec<f64> {
        let mut v = vec![0.0; self.land_covers + 2];
        if o.x.land_cover < self.land_covers {
            v[o.x.land_cover] = 1.0;
        }
        v[self.land_covers] = o.x.slope_deg / SLOPE_UNIT_DEG;
        v[self.land_covers + 1] = o.cost;
        v
    }

    fn edge(&mut self, a: usize, b: usize) -> &mut Option<u32> {
        let (i, j) = if a < b { (a, b) } else { (b, a) };
        &mut self.edges[i][j]
    }

    fn neighbours(&self, a: usize) -> Vec<usize> {
        (0..self.units.len())
            .filter(|&b| b != a && self.edges[a.min(b)][a.max(b)].is_some())
            .collect()
    }

    fn add_unit(&mut self, w: Vec<f64>, error: f64) -> usize {
        for row in &mut self.edges {
            row.push(None);
        }
        self.units.push(Unit {
            w,
            error,
            won: (0, 0.0, 0.0),
        });
        self.edges.push(vec![None; self.units.len()]);
        self.units.len() - 1
    }

    fn remove_unit(&mut self, k: usize) {
        self.units.remove(k);
        self.edges.remove(k);
        for row in &mut self.edges {
            row.remove(k);
        }
    }

    /// One adaptation step (Fritzke's steps 2–9 with the distance-based insertion).
    fn learn(&mut self, o: &Observation) {
        let x = self.joint(o);
        if self.units.len() < 2 {
            self.add_unit(x, 0.0);
            return;
        }
        // Step 2: the nearest unit s1 and the second nearest s2.
        let d2: Vec<f64> = self.units.iter().map(|u| sq_dist(&u.w, &x)).collect();
        let mut order: Vec<usize> = (0..self.units.len()).collect();
        order.sort_by(|&a, &b| d2[a].total_cmp(&d2[b]).then(a.cmp(&b)));
        let (s1, s2) = (order[0], order[1]);
        // Step 3: age the winner's edges; step 4: its error.
        for n in self.neighbours(s1) {
            if let Some(age) = self.edge(s1, n) {
                *age += 1;
            }
        }
        self.units[s1].error += d2[s1];
        if d2[s1].sqrt() > INSERT_DISTANCE {
            // The paper's insertion (grow when required): a unit halfway between the winner and
            // the sample, linked to s1 and s2 instead of their edge; errors as Fritzke's step 8.
            let w: Vec<f64> = self.units[s1]
                .w
                .iter()
                .zip(&x)
                .map(|(a, b)| 0.5 * (a + b))
                .collect();
            *self.edge(s1, s2) = None;
            self.units[s1].error *= ALPHA;
            self.units[s2].error *= ALPHA;
            let e = self.units[s1].error;
            let r = self.add_unit(w, e);
            *self.edge(s1, r) = Some(0);
            *self.edge(s2, r) = Some(0);
            welford(&mut self.units[r].won, o.cost);
        } else {
            welford(&mut self.units[s1].won, o.cost);
            // Step 5: move the winner and its neighbours towards the sample.
            for (k, v) in self.units[s1].w.iter_mut().enumerate() {
                *v += EPS_B * (x[k] - *v);
            }
            for n in self.neighbours(s1) {
                for (k, v) in self.units[n].w.iter_mut().enumerate() {
                    *v += EPS_N * (x[k] - *v);
                }
            }
            // Step 6: connect s1 and s2 (age 0).
            *self.edge(s1, s2) = Some(0);
        }
        // Step 7: drop edges older than a_max, then units left without edges. Only the winner's
        // edges aged, so only they can be too old, and only the units at their other end (or
        // the winner) can be left without an edge.
        let mut dropped = Vec::new();
        for n in self.neighbours(s1) {
            if self.edge(s1, n).is_some_and(|a| a > A_MAX) {
                *self.edge(s1, n) = None;
                dropped.push(n);
            }
        }
        dropped.push(s1);
        dropped.sort_unstable();
        for &k in dropped.iter().rev() {
            if self.units.len() > 2 && self.neighbours(k).is_empty() {
                self.remove_unit(k);
            }
        }
        // Step 9: decay every error.
        for u in &mut self.units {
            u.error *= DECAY;
        }
    }
}

/// Adds a cost to a unit's Welford count, mean and M2.
fn welford(won: &mut (usize, f64, f64), cost: f64) {
    won.0 += 1;
    let delta = cost - won.1;
    won.1 += delta / won.0 as f64;
    won.2 += delta * (cost - won.1);
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl CostModel for Gng {
    fn kind(&self) -> ModelKind {
        ModelKind::Gng
    }

    fn fit(&mut self, obs: &[Observation]) -> Result<()> {
        if obs.is_empty() {
            return Err(super::no_data(ModelKind::Gng));
        }
        self.units.clear();
        self.edges.clear();
        self.update(obs)
    }

    fn update(&mut self, obs: &[Observation]) -> Result<()> {
        for o in obs {
            self.learn(o);
        }
        Ok(())
    }

    fn predict(&self, x: &Descriptor) -> Prediction {
        let n = self.land_covers;
        let q = self.joint(&Observation {
            x: *x,
            cost: 0.0,
            elapsed_s: 0.0,
        });
        let nearest = self
            .units
            .iter()
            .min_by(|a, b| sq_dist(&a.w[..=n], &q[..=n]).total_cmp(&sq_dist(&b.w[..=n], &q[..=n])));
        match nearest {
            Some(u) => Prediction {
                mean: u.w[n + 1],
                sd: if u.won.0 >= 2 {
                    (u.won.2 / (u.won.0 - 1) as f64).sqrt()
                } else {
                    0.0
                },
            },
            None => Prediction {
                mean: f64::NAN,
                sd: f64::NAN,
            },
        }
    }

    fn memory_bytes(&self) -> usize {
        self.units.len() * ((self.land_covers + 2) * 8 + 40)
            + self.units.len() * self.units.len() * 8
    }
}
