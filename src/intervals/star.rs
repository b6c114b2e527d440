//! The exact fast path for a *necklace*: a block of map equalities whose rows, as a network,
//! are one cycle of bundles (a column of mapped cells, some of whose sides are split into two
//! curves; a ring of mapped cells).
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the block is not
//! a necklace, otherwise what [`super::solve_block`] returns: `Some(None)` when infeasible,
//! `Some(Some(values))` in `block.variables` order, the optimum of `docs/solver.md` (sorted
//! deviation vector, then the smallest values in variable order).
//!
//! # The form
//! Every row is `Σ ±x = 0` and every variable is in at most two rows; a variable in one row
//! joins it to an outside node. Rows (and the outside node) are nodes, variables are edges, and
//! the edges between the same two nodes are a *bundle*. The block is a necklace when every row
//! node meets exactly two bundles and the bundles form one cycle: walking round it, each
//! row says "what comes in goes out", so every bundle carries the same signed sum `F`
//! (`Σ d·x = F`, `d = ±1` the edge's direction along the walk). Bundles of one or two edges are
//! handled (a side, or a side split in two).
//!
//! # Why scanning is exact
//! The rows are a network matrix, so with the ranked cost of `docs/solver.md` (separable
//! convex; the tie-break adds `ε^i·x_i`) the best cost given `F` is convex in `F`, and within a
//! two-edge bundle the cost is convex in its first edge. Distinct points never tie (their
//! values differ), so a walk downhill from any feasible start stops at the unique minimum:
//! over the first edge of each two-edge bundle for a given `F`, then over `F`. The feasible `F`
//! are an interval, computed exactly from the bundles' bounds.

use crate::intervals::objective::{cmp_unit_steps, FastLevel, ObjectiveKind};
use crate::intervals::problem::{network_signs, Block, Problem, RowRelation, VarId};
use num_rational::BigRational;
use std::cmp::Ordering;

/// Edges of one bundle with their directions along the walk: `Σ d·x = F`.
type Bundle = Vec<(usize, i64)>;

/// An edge: the variable and its coefficients at the bundle's lower and higher node.
type Edge = (usize, i64, i64);

/// The bundles of a necklace, or `None` if the block is not one.
fn necklace(problem: &Problem, block: &Block) -> Option<Vec<Bundle>> {
    let n = block.variables.len();
    let rows = block.rows.len();
    if rows < 1 {
        return None;
    }
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let outside = rows;
    // Each variable's rows with its coefficient there.
    let mut ends: Vec<Vec<(usize, i64)>> = vec![Vec::new(); n];
    for (k, &r) in block.rows.iter().enumerate() {
        let row = &problem.rows[r];
        if row.relation != RowRelation::Eq || row.constant != 0 {
            return None;
        }
        for &(c, v) in &row.terms {
            if c.abs() != 1 {
                return None;
            }
            let i = local(v)?;
            ends[i].push((k, c));
            if ends[i].len() > 2 {
                return None;
            }
        }
    }
    // Sign the rows so that every edge between two rows has opposite signs there: then each
    // row reads "what enters = what leaves". A conflict means the rows are not a network.
    let sign = network_signs(rows, &ends)?;
    for e in &mut ends {
        for t in e.iter_mut() {
            t.1 *= sign[t.0];
        }
    }
    // Bundles by node pair, each edge with its coefficients at the two ends.
    let mut bundles: std::collections::BTreeMap<(usize, usize), Vec<Edge>> = Default::default();
    for (i, e) in ends.iter().enumerate() {
        let (a, ca, b, cb) = match e.as_slice() {
            [] => return None,
            &[(a, ca)] => (a, ca, outside, 0),
            &[(a, ca), (b, cb)] => (a, ca, b, cb),
            _ => return None,
        };
        let key = (a.min(b), a.max(b));
        let (ca, cb) = if a <= b { (ca, cb) } else { (cb, ca) };
        bundles.entry(key).or_default().push((i, ca, cb));
    }
    // Every row node meets exactly two bundles; the outside node two or none.
    let mut at_node: Vec<Vec<(usize, usize)>> = vec![Vec::new(); rows + 1];
    for &(a, b) in bundles.keys() {
        if a == b {
            return None;
        }
        at_node[a].push((a, b));
        at_node[b].push((a, b));
    }
    if at_node[..rows].iter().any(|k| k.len() != 2)
        || !(at_node[outside].is_empty() || at_node[outside].len() == 2)
    {
        return None;
    }
    // Walk the cycle from row 0. Leaving row `at` through a bundle, an edge's direction is
    // minus its coefficient at `at`; leaving the outside node, it is its coefficient at the
    // row it enters. Then each row says: Σ d·x entering = Σ d·x leaving.
    let mut walk: Vec<Bundle> = Vec::with_capacity(bundles.len());
    let (mut at, mut came) = (0usize, None::<(usize, usize)>);
    loop {
        let key = *at_node[at].iter().find(|&&k| Some(k) != came)?;
        let next = if key.0 == at { key.1 } else { key.0 };
        let bundle: Bundle = bundles[&key]
            .iter()
            .map(|&(i, ca, cb)| {
                let (c_at, c_next) = if key.0 == at { (ca, cb) } else { (cb, ca) };
                (i, if at == outside { c_next } else { -c_at })
            })
            .collect();
        walk.push(bundle);
        if walk.len() > bundles.len() {
            return None;
        }
        came = Some(key);
        at = next;
        if at == 0 {
            break;
        }
    }
    // One cycle through every bundle, or the block is something else.
    (walk.len() == bundles.len()).then_some(walk)
}

struct Costs<'a> {
    objective: ObjectiveKind,
    goals: Vec<Option<(&'a BigRational, f64)>>,
}

impl Costs<'_> {
    /// Compare two assignments of the same variables: sorted deviations (worst first), then the
    /// values in variable order.
    fn cmp(&self, vars: &[usize], a: &[i64], b: &[i64]) -> Ordering {
        let devs = |x: &[i64]| {
            let mut d: Vec<FastLevel> = vars
                .iter()
                .zip(x)
                .filter_map(|(&i, &v)| {
                    self.goals[i].map(|(g, gf)| FastLevel::new(self.objective, g, gf, v))
                })
                .collect();
            d.sort_by(|p, q| q.cmp(p));
            d
        };
        devs(a).cmp(&devs(b)).then_with(|| {
            let mut order: Vec<usize> = (0..vars.len()).collect();
            order.sort_by_key(|&k| vars[k]);
            order.iter().map(|&k| a[k]).cmp(order.iter().map(|&k| b[k]))
        })
    }
}

/// Walk downhill over `lo..=hi` from `start` under `cmp`; exact for a convex cost whose
/// distinct points never tie (see the module doc).
fn walk(lo: i64, hi: i64, start: i64, mut cmp: impl FnMut(i64, i64) -> Ordering) -> i64 {
    let mut at = start.clamp(lo, hi);
    for dir in [1i64, -1] {
        loop {
            let next = at.saturating_add(dir);
            if next < lo || next > hi || cmp(next, at) != Ordering::Less {
                break;
            }
            at = next;
        }
    }
    at
}

/// A start for `d·x`: the variable's goal rounded (or its lower bound), as a value of `d·x`.
fn start(problem: &Problem, id: VarId, d: i64) -> i64 {
    let var = problem.variable(id);
    let x = var
        .goal
        .as_ref()
        .and_then(|g| i64::try_from(g.exact.round().to_integer()).ok())
        .unwrap_or(var.lower.value);
    d * x
}

/// Solve the block if it is a necklace (see the module doc for the return value).
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    let bundles = necklace(problem, block)?;
    if bundles.iter().any(|b| b.len() > 2) {
        return None;
    }
    let n = block.variables.len();
    let cap = i64::MAX / 8;
    let range = |i: usize| {
        let (lo, hi) = problem.variable(block.variables[i]).range();
        (lo.max(-cap), hi.min(cap))
    };
    // d·x over [lo, hi] as a range.
    let signed = |i: usize, d: i64| {
        let (lo, hi) = range(i);
        if d == 1 {
            (lo, hi)
        } else {
            (-hi, -lo)
        }
    };
    let (mut flo, mut fhi) = (-cap, cap);
    for b in &bundles {
        let (mut lo, mut hi) = (0i64, 0i64);
        for &(i, d) in b {
            let (a, c) = signed(i, d);
            lo += a;
            hi += c;
        }
        flo = flo.max(lo);
        fhi = fhi.min(hi);
    }
    if flo > fhi {
        return Some(None);
    }
    let costs = Costs {
        objective,
        goals: block
            .variables
            .iter()
            .map(|&id| {
                let goal = problem.variable(id).goal.as_ref();
                goal.map(|g| (&g.exact, g.value))
            })
            .collect(),
    };
    // Given F, each bundle's values.
    let fill = |f: i64, values: &mut [i64]| {
        for b in &bundles {
            match *b.as_slice() {
                [(i, d)] => values[i] = d * f,
                [(i, di), (j, dj)] => {
                    // di·xi + dj·xj = F: xj = dj·(F − di·xi)
                    let (jlo, jhi) = signed(j, dj);
                    let (ilo, ihi) = signed(i, di);
                    // di·xi ∈ [F − jhi, F − jlo] ∩ [ilo, ihi]
                    let (lo, hi) = (ilo.max(f - jhi), ihi.min(f - jlo));
                    let pair = [i, j];
                    let both = |u: i64| [di * u, dj * (f - u)];
                    let u = walk(lo, hi, start(problem, block.variables[i], di), |a, b| {
                        costs.cmp(&pair, &both(a), &both(b))
                    });
                    let [xi, xj] = both(u);
                    values[i] = xi;
                    values[j] = xj;
                }
                _ => unreachable!("bundles of one or two edges"),
            }
        }
    };
    let all: Vec<usize> = (0..n).collect();
    let (mut here, mut there) = (vec![0i64; n], vec![0i64; n]);
    let first = bundles[0][0];
    let f = walk(
        flo,
        fhi,
        start(problem, block.variables[first.0], first.1),
        |a, b| {
            fill(a, &mut here);
            fill(b, &mut there);
            costs.cmp(&all, &here, &there)
        },
    );
    let mut values = vec![0i64; n];
    fill(f, &mut values);
    let value = |v: VarId| block.variables.binary_search(&v).map_or(0, |k| values[k]);
    let bounds_hold = block.variables.iter().zip(&values).all(|(&id, &x)| {
        let (lo, hi) = problem.variable(id).range();
        lo <= x && x <= hi
    });
    (bounds_hold
        && block
            .rows
            .iter()
            .all(|&r| problem.rows[r].holds_with(value)))
    .then_some(Some(values))
}

/// The exact optimum of a block that is one equality `Σ ±x = k` over all its variables (a side
/// split in two at the edge of the model, facing a paved cell): from each variable's own best
/// count, the missing units are added one at a time where the next step costs least. Each
/// variable's cost is convex along its direction, so the greedy choice is the optimum of a
/// separable convex allocation; steps are compared exactly (the new deviation in, the old one
/// out, then `±ε^i` for the tie-break). `None` when the block is not of this form.
pub(super) fn single_row(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    let [r] = block.rows.as_slice() else {
        return None;
    };
    let row = &problem.rows[*r];
    if row.relation != RowRelation::Eq
        || row.terms.len() != block.variables.len()
        || row.terms.iter().any(|t| t.0.abs() != 1)
    {
        return None;
    }
    let n = block.variables.len();
    let vars: Vec<&crate::intervals::problem::Variable> = block
        .variables
        .iter()
        .map(|&id| problem.variable(id))
        .collect();
    let mut x: Vec<i64> = Vec::with_capacity(n);
    for v in &vars {
        x.push(v.ideal_count(objective)?);
    }
    // Terms are sorted by variable, as the block's variables are.
    let coefficient: Vec<i64> = row.terms.iter().map(|t| t.0).collect();
    let sum: i128 = (0..n).map(|i| coefficient[i] as i128 * x[i] as i128).sum();
    let missing = row.constant as i128 - sum;
    if missing.abs() > 1_000_000 {
        return None;
    }
    let unit = missing.signum() as i64;
    // The step of variable i: Δx = unit·c_i, so that c_i·Δx = unit.
    let step_cost = |i: usize, at: i64| {
        let delta = unit * coefficient[i];
        let to = at + delta;
        let (lo, hi) = vars[i].range();
        if to < lo || to > hi {
            return None;
        }
        let levels = vars[i].goal.as_ref().map(|g| {
            (
                FastLevel::new(objective, &g.exact, g.value, to),
                FastLevel::new(objective, &g.exact, g.value, at),
            )
        });
        Some((levels, delta, i))
    };
    for _ in 0..missing.unsigned_abs() {
        let best = (0..n)
            .filter_map(|i| step_cost(i, x[i]))
            .min_by(cmp_unit_steps)?;
        x[best.2] += best.1;
    }
    Some(Some(x))
}
