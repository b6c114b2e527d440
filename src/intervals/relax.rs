//! A block with every kind of rule (maps, split sides, paved cells, triangles, `constrain`):
//! its network relaxation, which bounds the optimum and is often the optimum, and a repair of
//! the parity rows when it is not.
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the method does
//! not apply, else a [`Relaxed`] outcome: values that meet every row of the block, whether they
//! are proven optimal, and a proven lower bound on the optimum's worst deviation.
//!
//! # The method
//! 1. **Relax.** Keep only the equality rows (maps, split sides, equalities of `constrain`) and
//!    drop the rest (parity of paved cells and triangles, triangle inequalities, `constrain`
//!    inequalities). The kept rows fall apart into sub-blocks, each settled exactly by a
//!    direct method ([`super::direct_method`]); if one is not, the method does not apply.
//!    The relaxation's optimum is no worse than the block's, so its worst deviation is a
//!    proven lower bound.
//! 2. **Exact when it fits.** If the relaxed point meets the dropped rows too, it is the block's
//!    optimum, tie-break included: every optimum of the block is an optimum of the relaxation,
//!    and this point is the smallest of those.
//! 3. **Repair.** Otherwise, when only parity rows fail: moving a sub-block that is one class
//!    (every variable equal, or a single variable) by one flips the parity rows it meets an odd
//!    number of times. Such moves that flip at most two rows are the edges of a graph on the
//!    parity rows; a join of the odd rows in a minimum spanning forest (costs: the largest
//!    deviation the move creates) repairs them. The result is checked against every row; it is
//!    not proven optimal, and the bound of step 1 says how far it can be.

use crate::intervals::objective::{deviation, Level, ObjectiveKind};
use crate::intervals::problem::{Block, Problem, RowRelation, VarId};

/// What [`solve`] found.
pub(crate) struct Relaxed {
    pub values: Vec<i64>,
    pub exact: bool,
    pub bound: Level,
}

pub(crate) fn solve(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Relaxed> {
    let n = block.variables.len();
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    // The relaxation: the block's variables with only its equality rows.
    let mut relaxed = Problem {
        variables: block
            .variables
            .iter()
            .map(|&id| problem.variable(id).clone())
            .collect(),
        rows: Vec::new(),
    };
    let mut dropped = Vec::new();
    for &r in &block.rows {
        let row = &problem.rows[r];
        if row.relation == RowRelation::Eq {
            let mut kept = row.clone();
            for t in &mut kept.terms {
                t.1 = VarId(local(t.1)?);
            }
            relaxed.rows.push(kept);
        } else {
            dropped.push(r);
        }
    }
    if dropped.is_empty() {
        return None; // nothing relaxed: the direct methods already said no
    }
    let subs = relaxed.blocks();
    let mut x = vec![0i64; n];
    for sub in &subs {
        let (_, answer) = super::direct_method(&relaxed, sub, objective)?;
        let values = answer?; // an infeasible relaxation: leave it to the general path
        for (k, id) in sub.variables.iter().enumerate() {
            x[id.0] = values[k];
        }
    }
    let worst = |x: &[i64]| {
        relaxed
            .variables
            .iter()
            .zip(x)
            .filter_map(|(v, &xi)| v.goal.as_ref().map(|g| deviation(objective, &g.exact, xi)))
            .max()
            .unwrap_or_else(|| Level::best(objective))
    };
    let bound = worst(&x);
    let holds = |x: &[i64], r: usize| problem.rows[r].holds_with(|v| local(v).map_or(0, |k| x[k]));
    let failing: Vec<usize> = dropped.iter().copied().filter(|&r| !holds(&x, r)).collect();
    if failing.is_empty() {
        return Some(Relaxed {
            values: x,
            exact: true,
            bound,
        });
    }
    if failing
        .iter()
        .any(|&r| problem.rows[r].relation != RowRelation::Even)
    {
        return None;
    }
    // Repair: parity rows are nodes (FREE last), one-class sub-blocks that flip at most two
    // of them are edges.
    let parity: Vec<usize> = dropped
        .iter()
        .copied()
        .filter(|&r| problem.rows[r].relation == RowRelation::Even)
        .collect();
    let node_of_row: std::collections::HashMap<usize, usize> =
        parity.iter().enumerate().map(|(k, &r)| (r, k)).collect();
    let free = parity.len();
    // Odd coefficient of each variable in each parity row.
    let mut rows_of_var: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, &r) in parity.iter().enumerate() {
        for &(c, v) in &problem.rows[r].terms {
            if c.rem_euclid(2) == 1 {
                rows_of_var[local(v)?].push(k);
            }
        }
    }
    let mut odd = vec![false; free + 1];
    for &r in &failing {
        odd[node_of_row[&r]] = true;
    }
    struct Move {
        vars: Vec<usize>,
        delta: i64,
        ends: (usize, usize),
        cost: f64,
    }
    let mut moves: Vec<Move> = Vec::new();
    for sub in &subs {
        let vars: Vec<usize> = sub.variables.iter().map(|v| v.0).collect();
        // One class: no rows, or all values equal with every row `x − y = 0`.
        let one_class = sub.rows.is_empty()
            || sub.rows.iter().all(|&r| {
                let row = &relaxed.rows[r];
                row.constant == 0
                    && matches!(row.terms.as_slice(), &[(c, _), (d, _)] if c == -d && c.abs() == 1)
            });
        if !one_class {
            continue;
        }
        // The rows met an odd number of times (sparse: a sub-block meets few rows).
        let mut met: Vec<usize> = vars
            .iter()
            .flat_map(|&i| rows_of_var[i].iter().copied())
            .collect();
        met.sort_unstable();
        let mut flipped: Vec<usize> = Vec::new();
        let mut k = 0;
        while k < met.len() {
            let mut j = k;
            while j < met.len() && met[j] == met[k] {
                j += 1;
            }
            if (j - k) % 2 == 1 {
                flipped.push(met[k]);
            }
            k = j;
        }
        let ends = match flipped.as_slice() {
            [a] => (*a, free),
            [a, b] => (*a, *b),
            _ => continue,
        };
        let mut best: Option<Move> = None;
        for delta in [-1i64, 1] {
            let fits = vars.iter().all(|&i| {
                let (lo, hi) = relaxed.variables[i].range();
                let to = x[i] + delta;
                lo <= to && to <= hi
            });
            if !fits {
                continue;
            }
            let cost = vars
                .iter()
                .filter_map(|&i| {
                    let g = relaxed.variables[i].goal.as_ref()?;
                    Some(deviation(objective, &g.exact, x[i] + delta).to_f64())
                })
                .fold(0.0f64, f64::max);
            if best.as_ref().is_none_or(|b| cost < b.cost) {
                best = Some(Move {
                    vars: vars.clone(),
                    delta,
                    ends,
                    cost,
                });
            }
        }
        moves.extend(best);
    }
    moves.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    // Kruskal, then the forest's join (rooted at FREE where it is in a tree).
    let nodes = free + 1;
    let mut parent: Vec<usize> = (0..nodes).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes];
    for (m, mv) in moves.iter().enumerate() {
        let (a, b) = (find(&mut parent, mv.ends.0), find(&mut parent, mv.ends.1));
        if a != b {
            parent[a.max(b)] = a.min(b);
            adjacency[mv.ends.0].push((mv.ends.1, m));
            adjacency[mv.ends.1].push((mv.ends.0, m));
        }
    }
    let mut visited = vec![false; nodes];
    let mut chosen = Vec::new();
    for root in std::iter::once(free).chain(0..free) {
        if visited[root] {
            continue;
        }
        let mut order = vec![(root, usize::MAX, usize::MAX)];
        visited[root] = true;
        let mut k = 0;
        while k < order.len() {
            let v = order[k].0;
            for &(w, m) in &adjacency[v] {
                if !visited[w] {
                    visited[w] = true;
                    order.push((w, v, m));
                }
            }
            k += 1;
        }
        let position: std::collections::HashMap<usize, usize> =
            order.iter().enumerate().map(|(i, o)| (o.0, i)).collect();
        let mut parity_of: Vec<bool> = order.iter().map(|o| odd[o.0]).collect();
        for i in (1..order.len()).rev() {
            if parity_of[i] {
                chosen.push(order[i].2);
                parity_of[position[&order[i].1]] ^= true;
            }
        }
        if parity_of[0] && root != free {
            return None; // an odd number of odd rows with no way out: repair fails
        }
    }
    for m in chosen {
        for &i in &moves[m].vars {
            x[i] += moves[m].delta;
        }
    }
    let all_hold = block.rows.iter().all(|&r| holds(&x, r))
        && relaxed.variables.iter().zip(&x).all(|(v, &xi)| {
            let (lo, hi) = v.range();
            lo <= xi && xi <= hi
        });
    all_hold.then_some(Relaxed {
        values: x,
        exact: false,
        bound,
    })
}
