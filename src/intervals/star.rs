//! The exact fast path for a block of map equalities that is one chain of equal sides with
//! split sides hanging off it (a column of mapped cells in which some sides are two curves).
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the block is not
//! of this form, otherwise what [`super::solve_block`] returns: `Some(None)` when infeasible,
//! `Some(Some(values))` in `block.variables` order, the optimum of `docs/solver.md` (sorted
//! deviation vector, then the smallest values in variable order).
//!
//! # The form
//! Every row is an equality with coefficients ±1. Two-term rows `x ± y = k` tie one variable
//! to another (`x = ∓y + k`): they are merged into *classes*, each variable an affine image
//! `s·r + b` (`s = ±1`) of its class's value `r`. What is left must be rows of three classes
//! each: one *hub* class in every row and two *leaf* classes that appear in no other row
//! (`F = p + q`: a side split in two facing a side that is not).
//!
//! # Why scanning is exact
//! The rows are a network matrix (every variable in at most two rows, signable into a
//! circulation), so with the ranked cost of `docs/solver.md` (a separable convex function; the
//! tie-break adds `ε^i·x_i`) the best cost of the rest given the hub's value `F` is a convex
//! function of `F`, and for each leaf row given `F` the cost is convex in `p`. A walk downhill
//! from any feasible start therefore stops at the unique minimum: first over `p` for each leaf
//! (`q` follows), then over `F`. The feasible `F` are an interval computed exactly from the
//! leaves' bounds. Each comparison is exact (deviations as fractions, then values).

use crate::intervals::objective::{deviation, Level, ObjectiveKind};
use crate::intervals::problem::{Block, Problem, RowRelation, VarId};
use num_rational::BigRational;
use std::cmp::Ordering;

/// A variable as `s·r + b` of its class value `r`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    class: usize,
    s: i64,
    b: i64,
}

/// One class: its members and the bounds on its value.
#[derive(Debug, Default, Clone)]
struct Class {
    members: Vec<usize>,
    lo: i64,
    hi: i64,
}

/// Merge `x = s·y + b` chains; `None` if a merge would tie a class to itself.
fn classes(n: usize, ties: &[(usize, usize, i64, i64)]) -> Option<Vec<Affine>> {
    // Union-find with offsets: var = s·parent + b.
    let mut parent: Vec<(usize, i64, i64)> = (0..n).map(|i| (i, 1, 0)).collect();
    fn find(parent: &mut [(usize, i64, i64)], i: usize) -> (usize, i64, i64) {
        let (p, s, b) = parent[i];
        if p == i {
            return (i, 1, 0);
        }
        let (root, s2, b2) = find(parent, p);
        // i = s·p + b, p = s2·root + b2
        let composed = (root, s * s2, s * b2 + b);
        parent[i] = composed;
        composed
    }
    for &(x, y, s, b) in ties {
        // x = s·y + b
        let (rx, sx, bx) = find(&mut parent, x);
        let (ry, sy, by) = find(&mut parent, y);
        if rx == ry {
            // Consistent ties are redundant; any other makes the class a fixed value or empty.
            if sx == s * sy && bx == s * by + b {
                continue;
            }
            return None;
        }
        // sx·rx + bx = s·(sy·ry + by) + b  ⇒  rx = (s·sy)/sx·ry + (s·by + b − bx)/sx
        let s_new = s * sy * sx;
        let b_new = (s * by + b - bx) * sx;
        parent[rx] = (ry, s_new, b_new);
    }
    let mut index = vec![usize::MAX; n];
    let mut out = Vec::with_capacity(n);
    let mut count = 0;
    for i in 0..n {
        let (root, s, b) = find(&mut parent, i);
        if index[root] == usize::MAX {
            index[root] = count;
            count += 1;
        }
        out.push(Affine {
            class: index[root],
            s,
            b,
        });
    }
    Some(out)
}

struct Star<'a> {
    objective: ObjectiveKind,
    goals: Vec<Option<&'a BigRational>>,
    map: Vec<Affine>,
    classes: Vec<Class>,
}

impl Star<'_> {
    fn value(&self, i: usize, class_value: i64) -> i64 {
        let a = self.map[i];
        a.s * class_value + a.b
    }

    /// Compare two assignments of the given classes' members: sorted deviations (worst first),
    /// then the values in variable order.
    fn cmp(&self, class_ids: &[usize], a: &[i64], b: &[i64]) -> Ordering {
        let mut members: Vec<(usize, i64, i64)> = Vec::new();
        for (k, &c) in class_ids.iter().enumerate() {
            for &i in &self.classes[c].members {
                members.push((i, self.value(i, a[k]), self.value(i, b[k])));
            }
        }
        let devs = |pick: fn(&(usize, i64, i64)) -> i64| {
            let mut d: Vec<Level> = members
                .iter()
                .filter_map(|m| self.goals[m.0].map(|g| deviation(self.objective, g, pick(m))))
                .collect();
            d.sort_by(|x, y| y.cmp(x));
            d
        };
        devs(|m| m.1).cmp(&devs(|m| m.2)).then_with(|| {
            members.sort_by_key(|m| m.0);
            members.iter().map(|m| m.1).cmp(members.iter().map(|m| m.2))
        })
    }

    /// A start for a class: its first soft member's best count, clamped to `[lo, hi]`.
    fn start(&self, c: usize, lo: i64, hi: i64) -> i64 {
        let guess = self.classes[c]
            .members
            .iter()
            .find_map(|&i| {
                self.goals[i].map(|g| {
                    let x = g.round().to_integer();
                    let x = i64::try_from(x).unwrap_or(i64::MAX / 4);
                    let a = self.map[i];
                    // x = s·r + b  ⇒  r = s·(x − b)
                    a.s * (x - a.b)
                })
            })
            .unwrap_or(lo);
        guess.clamp(lo, hi)
    }
}

/// Walk downhill over `lo..=hi` from `start` under `better(a, b)` (a strictly better than b);
/// exact for a convex cost (see the module doc).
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

/// Solve the block if it has the form (see the module doc for the return value).
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    let n = block.variables.len();
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let mut ties = Vec::new();
    let mut wide = Vec::new();
    for &r in &block.rows {
        let row = &problem.rows[r];
        if row.relation != RowRelation::Eq || row.terms.iter().any(|t| t.0.abs() != 1) {
            return None;
        }
        match row.terms.as_slice() {
            &[(c, x), (d, y)] => {
                // c·x + d·y = k  ⇒  x = −c·d·y + c·k
                ties.push((local(x)?, local(y)?, -c * d, c * row.constant));
            }
            t if t.len() == 3 => wide.push(r),
            _ => return None,
        }
    }
    if wide.is_empty() {
        // One class: the chain path's case (or an affine chain); leave it to the others unless
        // there are ties with offsets.
        if ties.iter().all(|t| t.2 == 1 && t.3 == 0) {
            return None;
        }
    }
    let map = classes(n, &ties)?;
    let count = map.iter().map(|a| a.class).max().map_or(0, |m| m + 1);
    let mut classes = vec![
        Class {
            members: Vec::new(),
            lo: i64::MIN / 4,
            hi: i64::MAX / 4,
        };
        count
    ];
    for (i, &id) in block.variables.iter().enumerate() {
        let (lo, hi) = problem.variable(id).range();
        let hi = hi.min(i64::MAX / 4);
        let a = map[i];
        let c = &mut classes[a.class];
        c.members.push(i);
        // lo ≤ s·r + b ≤ hi
        let (rlo, rhi) = if a.s == 1 {
            (lo - a.b, hi - a.b)
        } else {
            (a.b - hi, a.b - lo)
        };
        c.lo = c.lo.max(rlo);
        c.hi = c.hi.min(rhi);
    }
    if classes.iter().any(|c| c.lo > c.hi) {
        return Some(None);
    }
    // Wide rows over classes: hub + two leaves each.
    let mut rows: Vec<(Vec<(i64, usize)>, i64)> = Vec::new();
    let mut uses = vec![0usize; count];
    for &r in &wide {
        let row = &problem.rows[r];
        let mut terms: Vec<(i64, usize)> = Vec::new();
        let mut k = row.constant;
        for &(c, v) in &row.terms {
            let a = map[local(v)?];
            k -= c * a.b;
            match terms.iter_mut().find(|t| t.1 == a.class) {
                Some(t) => t.0 += c * a.s,
                None => terms.push((c * a.s, a.class)),
            }
        }
        terms.retain(|t| t.0 != 0);
        if terms.len() != 3 || terms.iter().any(|t| t.0.abs() != 1) {
            return None;
        }
        for t in &terms {
            uses[t.1] += 1;
        }
        rows.push((terms, k));
    }
    let goals: Vec<Option<&BigRational>> = block
        .variables
        .iter()
        .map(|&id| problem.variable(id).goal.as_ref().map(|g| &g.exact))
        .collect();
    let star = Star {
        objective,
        goals,
        map,
        classes,
    };
    if rows.is_empty() && count != 1 {
        return None;
    }
    let hub = if rows.is_empty() {
        0
    } else {
        (0..count).find(|&c| uses[c] == rows.len())?
    };
    if !rows.is_empty() && (0..count).any(|c| c != hub && uses[c] != 1) {
        return None;
    }
    // Leaves: (p, q, coefficient of F, of p, of q, constant): a·F + sp·p + sq·q = k.
    struct Leaf {
        p: usize,
        q: usize,
        a: i64,
        sp: i64,
        sq: i64,
        k: i64,
    }
    let leaves: Vec<Leaf> = rows
        .iter()
        .map(|(terms, k)| {
            let a = terms.iter().find(|t| t.1 == hub).map_or(0, |t| t.0);
            let others: Vec<&(i64, usize)> = terms.iter().filter(|t| t.1 != hub).collect();
            Leaf {
                p: others[0].1,
                q: others[1].1,
                a,
                sp: others[0].0,
                sq: others[1].0,
                k: *k,
            }
        })
        .collect();
    // The feasible F: for each leaf, sp·p + sq·q = k − a·F has a solution in the boxes.
    let (mut flo, mut fhi) = (star.classes[hub].lo, star.classes[hub].hi);
    for l in &leaves {
        let span = |s: i64, c: &Class| if s == 1 { (c.lo, c.hi) } else { (-c.hi, -c.lo) };
        let (a1, b1) = span(l.sp, &star.classes[l.p]);
        let (a2, b2) = span(l.sq, &star.classes[l.q]);
        // k − a·F ∈ [a1 + a2, b1 + b2]  ⇒  a·F ∈ [k − b1 − b2, k − a1 − a2]
        let (lo, hi) = (l.k - b1 - b2, l.k - a1 - a2);
        let (lo, hi) = if l.a == 1 { (lo, hi) } else { (-hi, -lo) };
        flo = flo.max(lo);
        fhi = fhi.min(hi);
    }
    if flo > fhi {
        return Some(None);
    }
    // Given F: each leaf's p, walking downhill; q follows.
    let q_of = |l: &Leaf, f: i64, p: i64| (l.k - l.a * f - l.sp * p) * l.sq;
    let leaf_best = |l: &Leaf, f: i64| -> i64 {
        let (cp, cq) = (&star.classes[l.p], &star.classes[l.q]);
        // q = (k − a·F − sp·p)·sq within [cq.lo, cq.hi]  ⇒  bounds on p
        let rest = l.k - l.a * f;
        // sq·q = rest − sp·p, q ∈ [lo, hi] ⇒ sp·p ∈ [rest − sq·hi', rest − sq·lo'] ordered
        let (qa, qb) = if l.sq == 1 {
            (cq.lo, cq.hi)
        } else {
            (-cq.hi, -cq.lo)
        };
        let (spa, spb) = (rest - qb, rest - qa);
        let (pa, pb) = if l.sp == 1 { (spa, spb) } else { (-spb, -spa) };
        let (lo, hi) = (cp.lo.max(pa), cp.hi.min(pb));
        let ids = [l.p, l.q];
        walk(lo, hi, star.start(l.p, lo, hi), |x, y| {
            star.cmp(&ids, &[x, q_of(l, f, x)], &[y, q_of(l, f, y)])
        })
    };
    let assemble = |f: i64| -> Vec<i64> {
        let mut class_values = vec![0i64; count];
        class_values[hub] = f;
        for l in &leaves {
            let p = leaf_best(l, f);
            class_values[l.p] = p;
            class_values[l.q] = q_of(l, f, p);
        }
        class_values
    };
    let all: Vec<usize> = (0..count).collect();
    let f = walk(flo, fhi, star.start(hub, flo, fhi), |x, y| {
        star.cmp(&all, &assemble(x), &assemble(y))
    });
    let class_values = assemble(f);
    let values: Vec<i64> = (0..n)
        .map(|i| star.value(i, class_values[star.map[i].class]))
        .collect();
    let value = |v: VarId| local(v).map_or(0, |k| values[k]);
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
