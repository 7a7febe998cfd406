//! Choosing which target stretches a survey drives, and in which order: an orienteering
//! problem with groups. Each target (a class) has one or more candidate stretches, each driven
//! in its own direction (its class depends on the heading); a tour starts at the start, drives
//! a sequence of stretches and ends at the end. It **maximises the summed weight of the targets
//! covered** (each at most once) subject to the tour's length — the legs between stretches plus
//! the stretches — being at most the budget.
//!
//! Heuristic: greedy insertion (the stretch and position with the best weight / (added
//! length)^α, until nothing fits), then local improvement until none applies: or-opt (move one
//! stretch to its best position) and swapping a stretch for another candidate of its target,
//! which shorten the tour; replacing a stretch by a heavier uncovered target's (then shortened
//! until it fits); dropping one stretch to refill the room with others. After each
//! improvement the insertion runs again. Started from four scores (α = 1, 0.5, 2, 0), the heaviest tour wins.
//! 2-opt is left out on purpose: reversing a part of the tour would drive its stretches the
//! wrong way round. Ties go to the lower index, so the result is deterministic.

/// An instance: stretches with their targets and lengths, legs between them, a budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// Weight of each target.
    pub weight: Vec<f64>,
    /// Target of each stretch.
    pub stretch_target: Vec<usize>,
    /// Length of each stretch [m].
    pub stretch_len: Vec<f64>,
    /// `legs[a · (n + 1) + b]`: length from the end of stretch `a` (a = n: the start) to the
    /// beginning of stretch `b` (b = n: the end), n = number of stretches; +∞ if unreachable.
    pub legs: Vec<f64>,
    /// Largest tour length [m].
    pub budget: f64,
}

impl Instance {
    fn n(&self) -> usize {
        self.stretch_len.len()
    }

    /// Length of the leg from `a` (None: the start) to `b` (None: the end).
    pub fn leg(&self, a: Option<usize>, b: Option<usize>) -> f64 {
        let n = self.n();
        self.legs[a.unwrap_or(n) * (n + 1) + b.unwrap_or(n)]
    }

    /// Length of a tour (stretch indices in order).
    pub(crate) fn tour_length(&self, tour: &[usize]) -> f64 {
        let mut len = 0.0;
        let mut prev = None;
        for &s in tour {
            len += self.leg(prev, Some(s)) + self.stretch_len[s];
            prev = Some(s);
        }
        len + self.leg(prev, None)
    }

    /// Summed weight of the targets a tour covers (each once).
    pub(crate) fn covered_weight(&self, tour: &[usize]) -> f64 {
        let mut seen = vec![false; self.weight.len()];
        let mut w = 0.0;
        for &s in tour {
            let t = self.stretch_target[s];
            if !seen[t] {
                seen[t] = true;
                w += self.weight[t];
            }
        }
        w
    }

    /// Added length of inserting `s` at position `p` of `tour`.
    fn insertion(&self, tour: &[usize], s: usize, p: usize) -> f64 {
        let prev = p.checked_sub(1).map(|q| tour[q]);
        let next = tour.get(p).copied();
        self.leg(prev, Some(s)) + self.stretch_len[s] + self.leg(Some(s), next)
            - self.leg(prev, next)
    }
}

/// Exponents of the insertion score weight / (added length)^α the heuristic starts from: 1 is
/// weight per metre; smaller ones favour heavy targets, larger ones short detours.
const SCORE_EXPONENTS: [f64; 4] = [1.0, 0.5, 2.0, 0.0];

/// The tour [`Instance`]'s heuristic chooses (see the module header): the heaviest of the
/// tours grown from each insertion score of [`SCORE_EXPONENTS`] (the shorter on ties, then the
/// first).
pub fn select(inst: &Instance) -> Vec<usize> {
    if !inst.leg(None, None).is_finite() || inst.leg(None, None) > inst.budget {
        return Vec::new();
    }
    let mut best: Option<(f64, f64, Vec<usize>)> = None;
    for alpha in SCORE_EXPONENTS {
        let mut tour = Vec::new();
        loop {
            insert_greedily(inst, &mut tour, alpha, None);
            if !improve(inst, &mut tour) {
                break;
            }
        }
        let (w, len) = (inst.covered_weight(&tour), inst.tour_length(&tour));
        if best
            .as_ref()
            .is_none_or(|(bw, bl, _)| w > bw + 1e-12 || (w > bw - 1e-12 && len < bl - 1e-9))
        {
            best = Some((w, len, tour));
        }
    }
    best.map(|b| b.2).unwrap_or_default()
}

fn covered(inst: &Instance, tour: &[usize]) -> Vec<bool> {
    let mut c = vec![false; inst.weight.len()];
    for &s in tour {
        c[inst.stretch_target[s]] = true;
    }
    c
}

/// Best position for `s` in `tour`: (added length, position), lowest position on ties.
fn best_position(inst: &Instance, tour: &[usize], s: usize) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for p in 0..=tour.len() {
        let d = inst.insertion(tour, s, p);
        if d < best.0 {
            best = (d, p);
        }
    }
    best
}

/// Inserts stretches of uncovered targets (not `banned`) while one fits, best score first.
fn insert_greedily(inst: &Instance, tour: &mut Vec<usize>, alpha: f64, banned: Option<usize>) {
    loop {
        let len = inst.tour_length(tour);
        let cov = covered(inst, tour);
        let mut best: Option<(f64, usize, usize)> = None;
        for s in 0..inst.n() {
            let t = inst.stretch_target[s];
            if cov[t] || inst.weight[t] <= 0.0 || banned == Some(t) {
                continue;
            }
            let (d, p) = best_position(inst, tour, s);
            if !d.is_finite() || len + d > inst.budget + 1e-9 {
                continue;
            }
            let ratio = inst.weight[t] / d.max(1e-9).powf(alpha);
            if best.is_none_or(|(r, _, _)| ratio > r) {
                best = Some((ratio, s, p));
            }
        }
        match best {
            Some((_, s, p)) => tour.insert(p, s),
            None => return,
        }
    }
}

/// One move that makes the tour shorter at the same weight (or-opt: a stretch moved to its
/// best position, or swapped for another candidate of its target); false when none does.
fn shorten_once(inst: &Instance, tour: &mut Vec<usize>) -> bool {
    let len = inst.tour_length(tour);
    for i in 0..tour.len() {
        let s = tour[i];
        let mut rest = tour.clone();
        rest.remove(i);
        let rest_len = inst.tour_length(&rest);
        for c in 0..inst.n() {
            if inst.stretch_target[c] != inst.stretch_target[s] {
                continue;
            }
            let (d, p) = best_position(inst, &rest, c);
            if rest_len + d < len - 1e-6 {
                rest.insert(p, c);
                *tour = rest;
                return true;
            }
        }
    }
    false
}

/// One improving move (shorter at the same weight, or heavier within the budget); false when
/// none exists.
fn improve(inst: &Instance, tour: &mut Vec<usize>) -> bool {
    if shorten_once(inst, tour) {
        return true;
    }
    let weight = inst.covered_weight(tour);
    let fits = |t: &mut Vec<usize>| {
        while inst.tour_length(t) > inst.budget + 1e-9 && shorten_once(inst, t) {}
        inst.tour_length(t) <= inst.budget + 1e-9
    };
    for i in 0..tour.len() {
        let s = tour[i];
        let mut rest = tour.clone();
        rest.remove(i);
        // Replacing it by a heavier uncovered target's stretch (shortened until it fits).
        let cov = covered(inst, &rest);
        for c in 0..inst.n() {
            let t = inst.stretch_target[c];
            if cov[t] || inst.weight[t] <= inst.weight[inst.stretch_target[s]] + 1e-12 {
                continue;
            }
            let (d, p) = best_position(inst, &rest, c);
            if !d.is_finite() {
                continue;
            }
            let mut next = rest.clone();
            next.insert(p, c);
            if inst.covered_weight(&next) > weight + 1e-12 && fits(&mut next) {
                *tour = next;
                return true;
            }
        }
        // Dropping it to make room for others: refill without its target.
        let mut next = rest;
        insert_greedily(inst, &mut next, 1.0, Some(inst.stretch_target[s]));
        if inst.covered_weight(&next) > weight + 1e-12 {
            *tour = next;
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Points in a 1 km square; stretches of 20–60 m between two points; legs Euclidean.
    fn instance(seed: u64, targets: usize, per_target: usize, budget: f64) -> Instance {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut p = || (rng.gen_range(0.0..1000.0), rng.gen_range(0.0..1000.0));
        let (start, end) = (p(), p());
        let mut ends = Vec::new();
        let mut st = Vec::new();
        for t in 0..targets {
            for _ in 0..per_target {
                let a = p();
                let ang: f64 = (a.0 * 7.0) % std::f64::consts::TAU;
                let l = 20.0 + (a.1 % 40.0);
                ends.push((a, (a.0 + l * ang.cos(), a.1 + l * ang.sin())));
                st.push((t, l));
            }
        }
        let n = ends.len();
        let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
        let mut legs = vec![0.0; (n + 1) * (n + 1)];
        for a in 0..=n {
            for b in 0..=n {
                let from = if a == n { start } else { ends[a].1 };
                let to = if b == n { end } else { ends[b].0 };
                legs[a * (n + 1) + b] = d(from, to);
            }
        }
        let mut wr = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed ^ 99);
        Instance {
            weight: (0..targets).map(|_| wr.gen_range(0.01..1.0)).collect(),
            stretch_target: st.iter().map(|s| s.0).collect(),
            stretch_len: st.iter().map(|s| s.1).collect(),
            legs,
            budget,
        }
    }

    /// The optimum by exhaustive search over every ordered choice of stretches (distinct
    /// targets); written without the heuristic's helpers.
    fn brute_force(inst: &Instance) -> f64 {
        fn go(inst: &Instance, tour: &mut Vec<usize>, used: &mut Vec<bool>, best: &mut f64) {
            let n = inst.stretch_len.len();
            let mut len = 0.0;
            let mut at = n;
            let mut w = 0.0;
            for &s in tour.iter() {
                len += inst.legs[at * (n + 1) + s] + inst.stretch_len[s];
                at = s;
                w += inst.weight[inst.stretch_target[s]];
            }
            // Legs obey the triangle inequality: going home now is the shortest any extension gets.
            if len + inst.legs[at * (n + 1) + n] > inst.budget {
                return;
            }
            if w > *best {
                *best = w;
            }
            for s in 0..n {
                let t = inst.stretch_target[s];
                if used[t] {
                    continue;
                }
                used[t] = true;
                tour.push(s);
                go(inst, tour, used, best);
                tour.pop();
                used[t] = false;
            }
        }
        let mut best = 0.0;
        go(
            inst,
            &mut Vec::new(),
            &mut vec![false; inst.weight.len()],
            &mut best,
        );
        best
    }

    #[test]
    fn reaches_ninety_percent_of_the_brute_force_optimum_with_up_to_eight_targets() {
        let mut worst = 1.0f64;
        for seed in 0..40 {
            let (targets, per) = if seed % 2 == 0 { (8, 1) } else { (6, 2) };
            let inst = instance(seed, targets, per, 1500.0 + 40.0 * seed as f64);
            let tour = select(&inst);
            assert!(inst.tour_length(&tour) <= inst.budget + 1e-6, "seed {seed}");
            let opt = brute_force(&inst);
            let got = inst.covered_weight(&tour);
            assert!(got <= opt + 1e-9, "seed {seed}: {got} > optimum {opt}");
            worst = worst.min(if opt > 0.0 { got / opt } else { 1.0 });
        }
        eprintln!("worst ratio {worst:.3}");
        assert!(worst >= 0.9, "worst ratio to the optimum {worst:.3}");
    }

    #[test]
    fn an_ample_budget_covers_every_target() {
        let inst = instance(7, 12, 2, 1e9);
        let tour = select(&inst);
        let all: f64 = inst.weight.iter().sum();
        assert!((inst.covered_weight(&tour) - all).abs() < 1e-9);
        assert_eq!(tour.len(), 12);
    }

    #[test]
    fn unreachable_stretches_are_never_chosen() {
        let mut inst = instance(3, 5, 1, 1e9);
        let n = inst.stretch_len.len();
        for a in 0..=n {
            inst.legs[a * (n + 1) + 2] = f64::INFINITY;
        }
        let tour = select(&inst);
        assert!(!tour.contains(&2));
        assert_eq!(tour.len(), 4);
    }
}
