//! An optimality certificate for network blocks, independent of every solver: is a given
//! point the optimum of `docs/solver.md` (sorted deviation vector, then the smallest values in
//! variable order), or is there a better one, and which?
//!
//! In: a [`Problem`], one of its [`Block`]s, the objective and the block's values (in
//! `block.variables` order). Out: [`Verdict::Optimal`], [`Verdict::Improvable`] with a move
//! that gives a strictly better point meeting every row, or [`Verdict::NotNetwork`] when the
//! block is not of the class.
//!
//! # The class
//! Every row is an equality whose coefficients are ±1, every variable is in at most two rows,
//! and the rows can be signed so that a variable in two rows has +1 in one and −1 in the other:
//! a circulation (the rows are nodes, the curves arcs, a curve in one row an arc to a ground
//! node). Maps, split sides and pieces of curves give exactly this (see
//! `../shared/design/intervals-at-scale.md`).
//!
//! # The argument
//! The order of `docs/solver.md` is the order of one separable cost, `Σ W^rank(dev_i(x_i)) +
//! Σ ε^i·x_i` with `W` larger than the number of curves and `ε` tiny, and each term is convex in
//! its count. For a separable convex cost on the integer points of a circulation, a point is
//! optimal exactly when no cycle of unit steps in its residual graph (each arc a curve's step of
//! ±1 that stays in its bounds) has a negative cost (conformal decomposition). Costs are kept
//! exact, as a count per deviation level and a signed step per variable, and compared from the
//! highest level down, then from the first variable: Bellman–Ford over that ordered group finds
//! a negative cycle if there is one. `O(rows · curves)` label updates: for checking, not for
//! solving.

use crate::intervals::objective::{deviation, Level, ObjectiveKind};
use crate::intervals::problem::{network_incidence, network_signs, Block, Problem};
use std::cmp::Ordering;
use std::collections::BTreeMap;

/// What [`certify`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// No better point exists.
    Optimal,
    /// Adding these steps (local variable index, ±1) gives a strictly better point that meets
    /// every row and bound.
    Improvable(Vec<(usize, i64)>),
    /// The block is not a network (see the module doc).
    NotNetwork,
}

/// The exact cost of a set of unit steps: a count per deviation level, and a net step per
/// variable for the tie-break.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Cost {
    levels: BTreeMap<Level, i64>,
    steps: BTreeMap<usize, i64>,
}

impl Cost {
    /// The cost of stepping variable `k` (with `goal`, if soft) from `now` to `now + delta`.
    pub(crate) fn unit_step(
        objective: ObjectiveKind,
        goal: Option<&num_rational::BigRational>,
        k: usize,
        now: i64,
        delta: i64,
    ) -> Cost {
        let mut cost = Cost::default();
        if let Some(g) = goal {
            let (from, to) = (
                deviation(objective, g, now),
                deviation(objective, g, now + delta),
            );
            if from != to {
                *cost.levels.entry(to).or_default() += 1;
                *cost.levels.entry(from).or_default() -= 1;
            }
        }
        cost.steps.insert(k, delta);
        cost
    }

    pub(crate) fn add(&self, other: &Cost) -> Cost {
        let mut sum = self.clone();
        for (level, n) in &other.levels {
            *sum.levels.entry(level.clone()).or_default() += n;
        }
        for (var, n) in &other.steps {
            *sum.steps.entry(*var).or_default() += n;
        }
        sum.levels.retain(|_, n| *n != 0);
        sum.steps.retain(|_, n| *n != 0);
        sum
    }

    /// The sign of the cost: the highest level that does not cancel decides, then the first
    /// variable whose steps do not cancel.
    pub(crate) fn sign(&self) -> Ordering {
        if let Some((_, n)) = self.levels.iter().next_back() {
            return n.cmp(&0);
        }
        self.steps
            .values()
            .next()
            .map_or(Ordering::Equal, |n| n.cmp(&0))
    }

    fn cmp_to(&self, other: &Cost) -> Ordering {
        let mut difference = other.clone();
        difference.levels.values_mut().for_each(|n| *n = -*n);
        difference.steps.values_mut().for_each(|n| *n = -*n);
        self.add(&difference).sign()
    }
}

/// A residual arc: variable `var` stepping by `delta`, from row node `from` to `to`.
struct Arc {
    var: usize,
    delta: i64,
    from: usize,
    to: usize,
    cost: Cost,
}

/// Certify `values` for `block` (see the module doc).
pub fn certify(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    values: &[i64],
) -> Verdict {
    // Each variable's (row, coefficient) pairs, then the rows' signs.
    let rows = &block.rows;
    let Some(incidence) = network_incidence(problem, block) else {
        return Verdict::NotNetwork;
    };
    // Sign the rows (a 2-colouring): a variable in two rows has opposite signed coefficients.
    let Some(sign) = network_signs(rows.len(), &incidence) else {
        return Verdict::NotNetwork;
    };
    // The cost of stepping variable k by `delta`, `None` when that leaves its bounds.
    let step = |k: usize, delta: i64| -> Option<Cost> {
        let var = problem.variable(block.variables[k]);
        let (lo, hi) = var.range();
        let to = values[k] + delta;
        if to < lo || to > hi {
            return None;
        }
        let goal = var.goal.as_ref().map(|g| &g.exact);
        Some(Cost::unit_step(objective, goal, k, values[k], delta))
    };
    // Residual arcs. Stepping variable k by `delta` adds `delta · s·c` to each of its signed
    // rows; a traversal from `p` to `q` takes −1 from `p` and gives +1 to `q`. A variable in no
    // row is optimal alone exactly when no single step improves it.
    let ground = rows.len();
    let mut arcs = Vec::new();
    for (k, inc) in incidence.iter().enumerate() {
        let ends: [(usize, i64); 2] = match inc[..] {
            [] => {
                for delta in [-1i64, 1] {
                    if step(k, delta).is_some_and(|c| c.sign().is_lt()) {
                        return Verdict::Improvable(vec![(k, delta)]);
                    }
                }
                continue;
            }
            [(a, ca)] => [(a, sign[a] * ca), (ground, -sign[a] * ca)],
            [(a, ca), (b, cb)] => [(a, sign[a] * ca), (b, sign[b] * cb)],
            _ => unreachable!("at most two rows"),
        };
        for delta in [-1i64, 1] {
            let Some(cost) = step(k, delta) else { continue };
            // The signed row that loses one is the tail.
            let (from, into) = if ends[0].1 * delta < 0 {
                (ends[0].0, ends[1].0)
            } else {
                (ends[1].0, ends[0].0)
            };
            arcs.push(Arc {
                var: k,
                delta,
                from,
                to: into,
                cost,
            });
        }
    }
    // Bellman–Ford from a virtual source at cost 0 to every node.
    let nodes = ground + 1;
    let mut distance = vec![Cost::default(); nodes];
    let mut via: Vec<Option<usize>> = vec![None; nodes];
    let mut changed_last = None;
    for _ in 0..nodes {
        changed_last = None;
        for (i, arc) in arcs.iter().enumerate() {
            let candidate = distance[arc.from].add(&arc.cost);
            if candidate.cmp_to(&distance[arc.to]).is_lt() {
                distance[arc.to] = candidate;
                via[arc.to] = Some(i);
                changed_last = Some(arc.to);
            }
        }
        if changed_last.is_none() {
            return Verdict::Optimal;
        }
    }
    // Still improving after |nodes| rounds: walk back |nodes| arcs to land on the cycle.
    let mut node = changed_last.expect("a change in the last round");
    for _ in 0..nodes {
        node = arcs[via[node].expect("reached through an arc")].from;
    }
    let mut cycle = Vec::new();
    let start = node;
    loop {
        let arc = &arcs[via[node].expect("on the cycle")];
        cycle.push((arc.var, arc.delta));
        node = arc.from;
        if node == start {
            break;
        }
    }
    cycle.reverse();
    Verdict::Improvable(cycle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::dispatch::solve_block;
    use crate::intervals::dispatch::tests::{row, var};
    use crate::intervals::general::Settings;
    use crate::intervals::problem::{RowRelation, VarId};
    use crate::intervals::testing::Rng;

    fn equal_sums(p: &mut Problem, plus: &[VarId], minus: &[VarId]) {
        let mut terms: Vec<(i64, VarId)> = plus
            .iter()
            .map(|&v| (1, v))
            .chain(minus.iter().map(|&v| (-1, v)))
            .collect();
        terms.sort_by_key(|t| t.1);
        row(p, &terms, RowRelation::Eq, 0);
    }

    /// A column of mapped cells with split sides: side k is one curve or two, and each cell
    /// says side k = side k + 1; random goals and hard sets. Returns the sides too.
    fn column(rng: &mut Rng, cells: usize) -> (Problem, Vec<Vec<VarId>>) {
        let mut p = Problem::default();
        let mut sides: Vec<Vec<VarId>> = Vec::new();
        for _ in 0..=cells {
            let pieces = 1 + usize::from(rng.range(0, 3) == 0);
            let side = (0..pieces)
                .map(|_| {
                    let goal = format!("{}", rng.range(10, 80) as f64 / 10.0);
                    match rng.range(0, 9) {
                        0 => {
                            let n = rng.range(2, 6) as i64;
                            var(&mut p, n, n, None)
                        }
                        _ => var(&mut p, 1, 12, Some(&goal)),
                    }
                })
                .collect();
            sides.push(side);
        }
        for k in 0..cells {
            let (a, b) = (sides[k].clone(), sides[k + 1].clone());
            equal_sums(&mut p, &a, &b);
        }
        (p, sides)
    }

    /// The sorted deviation vector, then the values: the order of `docs/solver.md`.
    fn key(p: &Problem, objective: ObjectiveKind, x: &[i64]) -> (Vec<Level>, Vec<i64>) {
        let mut v: Vec<Level> = p
            .variables
            .iter()
            .zip(x)
            .filter_map(|(var, &xi)| {
                var.goal
                    .as_ref()
                    .map(|g| deviation(objective, &g.exact, xi))
            })
            .collect();
        v.sort_by(|a, b| b.cmp(a));
        (v, x.to_vec())
    }

    /// The exact path's optimum is certified; every side moved by one (another valid point,
    /// so a worse one) is rejected, and the certificate's move gives a strictly better valid
    /// point.
    #[test]
    fn the_certificate_accepts_the_optimum_and_rejects_a_worse_point() {
        let mut rng = Rng::new(3);
        let (mut accepted, mut rejected) = (0, 0);
        for _ in 0..150 {
            let cells = rng.range(1, 6) as usize;
            let (p, sides) = column(&mut rng, cells);
            let block = &p.blocks()[0];
            assert_eq!(block.variables.len(), p.variables.len(), "one block");
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let settings = Settings {
                    objective,
                    backend: Default::default(),
                    deadline: None,
                    general_only: true,
                };
                let Some(best) = solve_block(&p, block, settings, &mut |_| {}).unwrap() else {
                    continue;
                };
                assert_eq!(certify(&p, block, objective, &best), Verdict::Optimal);
                accepted += 1;
                for delta in [-1i64, 1] {
                    // Each side's first curve that can move by `delta`.
                    let mut worse = best.clone();
                    let movable = sides.iter().all(|side| {
                        side.iter().any(|&v| {
                            let (lo, hi) = p.variable(v).range();
                            let to = worse[v.0] + delta;
                            let fits = lo <= to && to <= hi;
                            if fits {
                                worse[v.0] = to;
                            }
                            fits
                        })
                    });
                    if !movable {
                        continue;
                    }
                    assert!(p.is_satisfied_by(&worse));
                    match certify(&p, block, objective, &worse) {
                        Verdict::Improvable(steps) => {
                            let mut fixed = worse.clone();
                            for (k, d) in steps {
                                fixed[k] += d;
                            }
                            assert!(p.is_satisfied_by(&fixed), "{fixed:?}");
                            assert!(key(&p, objective, &fixed) < key(&p, objective, &worse));
                            rejected += 1;
                        }
                        v => panic!("a point other than the optimum certified: {v:?}"),
                    }
                }
            }
        }
        assert!(accepted >= 200 && rejected >= 100, "{accepted} {rejected}");
    }
}
