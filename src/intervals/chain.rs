//! The exact fast path for a block that is one equality class.
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the block is
//! not a chain (or its candidate window is too wide), otherwise what
//! [`super::solve_block`] would return: `Some(None)` when it has no integer point, or
//! `Some(Some(values))` in `block.variables` order.
//!
//! A chain is a connected block whose rows are all `c·x_a − c·x_b = 0` or one-term `even`
//! rows (strips of map surfaces tied only by opposite single-curve sides: plates, slabs).
//! Every variable then takes one common value `v`, so the block is a single integer variable
//! with the intersection of the bounds and a parity. Each deviation falls up to its goal and
//! rises after it, so below `⌊min goal⌋` (above `⌈max goal⌉`) a value is strictly worse than
//! the nearest feasible value towards the goals: only the values between, plus the nearest
//! feasible one on each side, are evaluated — exactly, with the same deviation vector and the
//! same tie-break (the smallest values in variable order, here the smaller `v`) as the general
//! path.

use crate::intervals::objective::{FastLevel, ObjectiveKind};
use crate::intervals::problem::{Block, Problem, RowRelation, UnionFind};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive};

/// Wider candidate windows go to the general path: evaluating them would not be fast.
const MAX_CANDIDATES: i128 = 100_000;

/// The common value of a chain: bounds, parity and the goals of its soft curves.
#[derive(Debug)]
struct Chain {
    lo: i64,
    hi: i64,
    /// `Some(r)`: `v ≡ r (mod 2)`.
    parity: Option<i64>,
    /// An `even` row that no value can meet (an even coefficient with an odd constant, or two
    /// opposite parities).
    contradictory: bool,
    /// The distinct goals of the soft curves (exact, and as a float), each with how many curves
    /// have it (a strip of equal cells has one goal many times over: each is evaluated once).
    goals: Vec<(BigRational, f64, usize)>,
}

/// The block as a chain, or `None` if some row is not one of the two chain forms or the rows
/// do not connect every variable.
fn chain_of(problem: &Problem, block: &Block) -> Option<Chain> {
    let n = block.variables.len();
    let local_of = |v: usize| block.variables.binary_search_by_key(&v, |id| id.0).ok();
    let mut sets = UnionFind::new(n);
    let mut parity: Option<i64> = None;
    let mut contradictory = false;
    for &r in &block.rows {
        let row = &problem.rows[r];
        match (row.relation, row.terms.as_slice()) {
            (RowRelation::Eq, &[(c, a), (d, b)]) if row.constant == 0 && c == -d && c != 0 => {
                let (a, b) = (local_of(a.0)?, local_of(b.0)?);
                sets.union(a, b);
            }
            (RowRelation::Even, &[(c, a)]) => {
                local_of(a.0)?;
                if c.rem_euclid(2) == 0 {
                    contradictory |= row.constant.rem_euclid(2) != 0;
                } else {
                    let r = row.constant.rem_euclid(2);
                    contradictory |= parity.is_some_and(|p| p != r);
                    parity = Some(r);
                }
            }
            _ => return None,
        }
    }
    if (0..n).any(|i| sets.find(i) != 0) {
        return None;
    }
    let (mut lo, mut hi) = (i64::MIN, i64::MAX);
    let mut goals: Vec<(&BigRational, f64)> = Vec::new();
    for &id in &block.variables {
        let var = problem.variable(id);
        let (a, b) = var.range();
        lo = lo.max(a);
        hi = hi.min(b);
        if let Some(g) = &var.goal {
            goals.push((&g.exact, g.value));
        }
    }
    goals.sort_by(|a, b| a.0.cmp(b.0));
    let mut runs: Vec<(BigRational, f64, usize)> = Vec::new();
    for (g, value) in goals {
        match runs.last_mut() {
            Some((last, _, count)) if last == g => *count += 1,
            _ => runs.push((g.clone(), value, 1)),
        }
    }
    Some(Chain {
        lo,
        hi,
        parity,
        contradictory,
        goals: runs,
    })
}

/// Solve the block directly if it is a chain (see the module doc for the return value).
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    let chain = chain_of(problem, block)?;
    let n = block.variables.len();
    if chain.contradictory {
        return Some(None);
    }
    // The feasible values: [first, last] stepping by `step`.
    let (step, first, last) = match chain.parity {
        None => (1i128, chain.lo as i128, chain.hi as i128),
        Some(r) => {
            let up = |x: i128| x + (x - r as i128).rem_euclid(2);
            let down = |x: i128| x - (x - r as i128).rem_euclid(2);
            (2, up(chain.lo as i128), down(chain.hi as i128))
        }
    };
    if first > last {
        return Some(None);
    }
    // The window the optimum lies in: goals, or with no soft curve the tie-break's smallest
    // feasible value.
    let (want_lo, want_hi): (i128, i128) = if chain.goals.is_empty() {
        (first, first)
    } else {
        // The goals are sorted: the first one's floor and the last one's ceiling.
        let least = chain.goals.first().map(|g| g.0.floor().to_integer());
        let most = chain.goals.last().map(|g| g.0.ceil().to_integer());
        (
            to_i128(&least.unwrap_or_default()),
            to_i128(&most.unwrap_or_default()),
        )
    };
    let (a, b) = (want_lo.clamp(first, last), want_hi.clamp(first, last));
    // Largest feasible value ≤ a and smallest feasible value ≥ b (both exist: a, b ∈ [first,
    // last] and `first`, `last` are feasible).
    let from = first + (a - first) / step * step;
    let to = last - (last - b) / step * step;
    if (to - from) / step + 1 > MAX_CANDIDATES {
        return None;
    }
    let mut best: Option<(Vec<(FastLevel, usize)>, i64)> = None;
    let mut v = from;
    while v <= to {
        let x = i64::try_from(v).ok()?;
        // The sorted deviation vector, as runs of equal entries.
        let mut vector: Vec<(FastLevel, usize)> = chain
            .goals
            .iter()
            .map(|(g, value, count)| (FastLevel::new(objective, g, *value, x), *count))
            .collect();
        vector.sort_by(|p, q| q.0.cmp(&p.0));
        // Values rise with `v`: on a tie the earlier (smaller) value stays, the tie-break.
        let better = match &best {
            None => true,
            Some((bv, _)) => cmp_runs(&vector, bv).is_lt(),
        };
        if better {
            best = Some((vector, x));
        }
        v += step;
    }
    let (_, x) = best?;
    Some(Some(vec![x; n]))
}

/// Compare two sorted vectors of the same length given as runs `(entry, repeats)`, as the
/// vectors themselves would compare (lexicographically).
fn cmp_runs<L: Ord>(a: &[(L, usize)], b: &[(L, usize)]) -> std::cmp::Ordering {
    let (mut i, mut j) = (0, 0);
    let (mut left_a, mut left_b) = (a.first().map_or(0, |r| r.1), b.first().map_or(0, |r| r.1));
    while i < a.len() && j < b.len() {
        let order = a[i].0.cmp(&b[j].0);
        if order.is_ne() {
            return order;
        }
        let step = left_a.min(left_b);
        left_a -= step;
        left_b -= step;
        if left_a == 0 {
            i += 1;
            left_a = a.get(i).map_or(0, |r| r.1);
        }
        if left_b == 0 {
            j += 1;
            left_b = b.get(j).map_or(0, |r| r.1);
        }
    }
    // Equal on the common part: the longer vector is the larger, as for slices.
    (i < a.len()).cmp(&(j < b.len()))
}

fn to_i128(n: &BigInt) -> i128 {
    n.to_i128().unwrap_or(if n.is_negative() {
        i128::MIN / 4
    } else {
        i128::MAX / 4
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    // The exact solver's test helpers: the same problems are built the same way.
    use crate::intervals::dispatch::solve_block;
    use crate::intervals::dispatch::tests::{origin, row, settings};
    use crate::intervals::general::solve as solve_block_general;
    use crate::intervals::objective::{deviation, sorted_descending, Level};
    use crate::intervals::problem::{Bound, Goal, VarId, VarKind, Variable};
    use crate::intervals::testing::Rng;
    use crate::model::CurveId;

    fn var(p: &mut Problem, lo: i64, hi: Option<i64>, goal: Option<f64>) -> VarId {
        let id = p.variables.len();
        p.add_variable(Variable {
            name: crate::name::Name::from(format!("v{id}")),
            kind: VarKind::Curve(CurveId(id)),
            lower: Bound {
                value: lo,
                origin: origin(),
            },
            upper: hi.map(|value| Bound {
                value,
                origin: origin(),
            }),
            goal: goal.map(|g| Goal::from_f64(g).unwrap()),
        })
    }

    fn vector(p: &Problem, block: &Block, kind: ObjectiveKind, x: &[i64]) -> Vec<Level> {
        sorted_descending(
            block
                .variables
                .iter()
                .zip(x)
                .filter_map(|(id, &xi)| {
                    let g = p.variable(*id).goal.as_ref()?;
                    Some(deviation(kind, &g.exact, xi))
                })
                .collect(),
        )
    }

    /// The least sorted vector over every common value in 0..=60 meeting every row and bound.
    fn brute_force(p: &Problem, block: &Block, kind: ObjectiveKind) -> Option<Vec<Level>> {
        (0..=60)
            .filter_map(|v| {
                let mut values = vec![0; p.variables.len()];
                for id in &block.variables {
                    values[id.0] = v;
                }
                p.is_satisfied_by(&values)
                    .then(|| vector(p, block, kind, &vec![v; block.variables.len()]))
            })
            .min()
    }

    /// A random chain of 1–8 curves: random goals (some fractional), hard, `max`, `min`,
    /// don't-care and even curves, tied by `c·x_a − c·x_b = 0` rows in a random tree.
    fn random_chain(rng: &mut Rng) -> Problem {
        let mut p = Problem::default();
        let n = rng.range(1, 8) as usize;
        // Strips of equal cells repeat one goal: a third of the soft curves reuse the last one.
        let mut last_goal: Option<f64> = None;
        for _ in 0..n {
            let lo = rng.range(1, 6) as i64;
            let kind = rng.range(0, 9);
            let id = match kind {
                0 => {
                    let h = rng.range(1, 12) as i64;
                    var(&mut p, h, Some(h), None)
                }
                1 => var(&mut p, lo, None, None),
                _ => {
                    let hi = (kind <= 4).then(|| lo + rng.range(0, 14) as i64);
                    let fresh =
                        rng.range(2, 60) as f64 / [1.0, 2.0, 4.0, 10.0][rng.range(0, 3) as usize];
                    let goal = match last_goal {
                        Some(g) if rng.range(0, 2) == 0 => g,
                        _ => fresh,
                    };
                    last_goal = Some(goal);
                    var(&mut p, lo, hi, Some(goal))
                }
            };
            if rng.range(0, 5) == 0 {
                row(&mut p, &[(1, id)], RowRelation::Even, 0);
            }
        }
        for i in 1..n {
            let j = rng.range(0, i as u64 - 1) as usize;
            let c = [1, 2, -3][rng.range(0, 2) as usize];
            row(&mut p, &[(c, VarId(i)), (-c, VarId(j))], RowRelation::Eq, 0);
        }
        p
    }

    /// The fast path's vector equals brute force and the general exact path's, for both
    /// objectives, on many random chains; infeasible chains agree too.
    #[test]
    fn chains_match_brute_force_and_the_general_path() {
        let mut rng = Rng::new(0xC4A1);
        let (mut solved, mut infeasible) = (0, 0);
        for case in 0..300 {
            let p = random_chain(&mut rng);
            let blocks = p.blocks();
            assert_eq!(blocks.len(), 1, "case {case}: a chain is one block");
            let block = &blocks[0];
            for kind in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let fast = solve(&p, block, kind).expect("a chain takes the fast path");
                let general = solve_block_general(&p, block, settings(kind), &mut |_| {}).unwrap();
                let expected = brute_force(&p, block, kind);
                match (&fast, &general) {
                    (Some(x), Some(y)) => {
                        let mut values = vec![0; p.variables.len()];
                        for (k, id) in block.variables.iter().enumerate() {
                            values[id.0] = x[k];
                        }
                        assert!(p.is_satisfied_by(&values), "case {case}: {x:?}");
                        let vx = vector(&p, block, kind, x);
                        assert_eq!(Some(&vx), expected.as_ref(), "case {case} {kind:?}");
                        assert_eq!(vx, vector(&p, block, kind, y), "case {case} {kind:?}");
                        solved += 1;
                    }
                    (None, None) => {
                        assert_eq!(expected, None, "case {case}");
                        infeasible += 1;
                    }
                    _ => panic!("case {case} {kind:?}: fast {fast:?}, general {general:?}"),
                }
            }
        }
        assert!(
            solved > 300 && infeasible > 10,
            "{solved} solved, {infeasible} infeasible"
        );
    }

    /// Runs compare as the vectors they stand for, however the same vector is cut into runs.
    #[test]
    fn runs_compare_like_the_expanded_vectors() {
        let mut rng = Rng::new(0x5EED);
        let level = |k: u64| Level::Finite(BigRational::from_integer(BigInt::from(k)));
        let expand = |runs: &[(Level, usize)]| -> Vec<Level> {
            runs.iter()
                .flat_map(|(l, n)| std::iter::repeat_n(l.clone(), *n))
                .collect()
        };
        for _ in 0..2000 {
            let len = rng.range(0, 6) as usize;
            let draw = |rng: &mut Rng| -> Vec<Level> {
                let mut v: Vec<Level> = (0..len).map(|_| level(rng.range(0, 3))).collect();
                v.sort_by(|p, q| q.cmp(p));
                v
            };
            // Cut a vector into runs at random places (equal neighbours may stay apart).
            let cut = |rng: &mut Rng, v: &[Level]| -> Vec<(Level, usize)> {
                let mut runs: Vec<(Level, usize)> = Vec::new();
                for l in v {
                    match runs.last_mut() {
                        Some((last, n)) if last == l && rng.range(0, 1) == 0 => *n += 1,
                        _ => runs.push((l.clone(), 1)),
                    }
                }
                runs
            };
            let (a, b) = (draw(&mut rng), draw(&mut rng));
            let (ra, rb) = (cut(&mut rng, &a), cut(&mut rng, &b));
            assert_eq!(expand(&ra), a);
            assert_eq!(cmp_runs(&ra, &rb), a.cmp(&b), "{a:?} {b:?}");
        }
    }

    /// Ties in the vector go to the smaller value (the smallest values in variable order).
    #[test]
    fn ties_are_broken_by_the_smaller_value() {
        // One curve with goal 5: 4 and 6 both deviate by 0.2 (relative); equal sums, take 4.
        let mut p = Problem::default();
        var(&mut p, 1, None, Some(5.0));
        row(&mut p, &[(1, VarId(0))], RowRelation::Even, 0);
        let block = &p.blocks()[0];
        assert_eq!(
            solve(&p, block, ObjectiveKind::Relative),
            Some(Some(vec![4]))
        );
        // Goals 2 and 4, relative: 2 gives (1/2, 0), 3 gives (1/2, 1/4), 4 gives (1, 0).
        let mut p = Problem::default();
        let a = var(&mut p, 1, None, Some(2.0));
        let b = var(&mut p, 1, None, Some(4.0));
        row(&mut p, &[(1, a), (-1, b)], RowRelation::Eq, 0);
        let block = &p.blocks()[0];
        assert_eq!(
            solve(&p, block, ObjectiveKind::Relative),
            Some(Some(vec![2, 2]))
        );
    }

    /// Empty bounds, clashing parities and hard counts off parity are infeasible, exactly as
    /// the general path says, and `solve_block` reports nothing for them.
    #[test]
    fn infeasible_chains_return_none() {
        let mut p = Problem::default();
        let a = var(&mut p, 7, Some(7), None);
        let b = var(&mut p, 1, None, Some(6.0));
        row(&mut p, &[(2, a), (-2, b)], RowRelation::Eq, 0);
        row(&mut p, &[(1, b)], RowRelation::Even, 0);
        let block = &p.blocks()[0];
        assert_eq!(solve(&p, block, ObjectiveKind::Relative), Some(None));
        let general =
            solve_block_general(&p, block, settings(ObjectiveKind::Relative), &mut |_| {});
        assert_eq!(general.unwrap(), None);
        let mut reported = 0;
        let answer = solve_block(&p, block, settings(ObjectiveKind::Relative), &mut |_| {
            reported += 1
        });
        assert_eq!((answer.unwrap(), reported), (None, 0));
    }

    /// `solve_block` takes the fast path for a chain and reports its answer.
    #[test]
    fn solve_block_reports_the_chain_optimum() {
        let mut p = Problem::default();
        let a = var(&mut p, 1, None, Some(7.5));
        let b = var(&mut p, 1, Some(9), Some(10.0));
        let c = var(&mut p, 2, None, None);
        row(&mut p, &[(1, a), (-1, b)], RowRelation::Eq, 0);
        row(&mut p, &[(-1, b), (1, c)], RowRelation::Eq, 0);
        let block = &p.blocks()[0];
        let mut reported = Vec::new();
        let answer = solve_block(&p, block, settings(ObjectiveKind::Relative), &mut |x| {
            reported.push(x.to_vec())
        })
        .unwrap();
        // v ≤ 9 (the `max`); sorted vectors: 8 → (0.2, 1/15), 9 → (0.2, 0.1), 7 → (0.3, 1/15).
        assert_eq!(answer, Some(vec![8, 8, 8]));
        assert_eq!(reported.last(), Some(&vec![8, 8, 8]));
    }

    /// Blocks with any other row are not chains: an inequality, a sum, a nonzero constant.
    #[test]
    fn other_blocks_do_not_take_the_fast_path() {
        for (terms, relation, constant) in [
            (vec![(1, 0), (-1, 1)], RowRelation::Le, 0),
            (vec![(1, 0), (1, 1)], RowRelation::Eq, 10),
            (vec![(1, 0), (-1, 1)], RowRelation::Eq, 2),
            (vec![(1, 0), (-2, 1)], RowRelation::Eq, 0),
            (vec![(1, 0), (1, 1)], RowRelation::Even, 0),
        ] {
            let mut p = Problem::default();
            var(&mut p, 1, None, Some(4.0));
            var(&mut p, 1, None, Some(6.0));
            let terms: Vec<(i64, VarId)> = terms.iter().map(|&(c, v)| (c, VarId(v))).collect();
            row(&mut p, &terms, relation, constant);
            let block = &p.blocks()[0];
            assert_eq!(block.variables.len(), 2);
            assert!(
                solve(&p, block, ObjectiveKind::Relative).is_none(),
                "{terms:?}"
            );
        }
    }
}
