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
//!    deviation the move creates) repairs them.
//! 4. **Local repair.** Rows that still fail (triangle inequalities, `constrain` rows, parity
//!    the join could not reach) are repaired one neighbourhood at a time: the sub-blocks of
//!    the failing row's curves are freed, every other curve keeps its value, and one MILP finds
//!    the point of the freed curves, under every row that meets them, closest to the relaxed
//!    values (least total change relative to the goals). Where there is none, the
//!    neighbourhood grows by the sub-blocks those rows meet, up to [`LOCAL_VARIABLES`] curves.
//!    Each repair keeps every row it touches, so one pass over the failing rows repairs them
//!    all or gives up.
//!
//! The result of 3 and 4 is checked against every row; it is not proven optimal, and the bound
//! of step 1 says how far it can be.

use crate::intervals::milp::{self, Backend, Base, Goal, LocalRow};
use crate::intervals::objective::{deviation, Level, ObjectiveKind};
use crate::intervals::problem::{Block, Problem, Row, RowRelation, UnionFind, VarId, Variable};

/// The most curves one local repair frees: its MILP grows quickly with size.
pub(crate) const LOCAL_VARIABLES: usize = 160;

/// A safety net for one neighbourhood's MILP. The neighbourhoods are small and finish in
/// milliseconds; a pathological one gives up here (the block then goes to the general path)
/// instead of stalling the whole model.
const LOCAL_SECONDS: u64 = 5;

/// What [`solve`] found.
pub(crate) struct Relaxed {
    pub values: Vec<i64>,
    pub exact: bool,
    pub bound: Level,
}

/// Step 1 alone: the relaxation, its sub-blocks, its optimum, the rows it dropped and its
/// worst deviation (a proven lower bound on the block's). `None` when nothing is dropped or
/// a sub-block is not settled by a direct method.
struct Relaxation {
    relaxed: Problem,
    subs: Vec<Block>,
    x: Vec<i64>,
    dropped: Vec<usize>,
    bound: Level,
}

/// How the relaxation's sub-blocks are settled: the direct methods of [`super::dispatch`] (`Some`
/// of their answer, `None` when none proves it), passed in by the caller so that this file and
/// the dispatcher that calls it do not import each other.
pub(crate) type SubBlocks<'a> = &'a dyn Fn(&Problem, &Block) -> Option<Option<Vec<i64>>>;

fn relaxation(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    settle: SubBlocks,
) -> Option<Relaxation> {
    let n = block.variables.len();
    // The relaxation: the block's variables with only its equality rows.
    let (equalities, dropped): (Vec<usize>, Vec<usize>) = block
        .rows
        .iter()
        .partition(|&&r| problem.rows[r].relation == RowRelation::Eq);
    let (relaxed, _) = problem.restrict(block, equalities)?;
    if dropped.is_empty() {
        return None; // nothing relaxed: the direct methods already said no
    }
    let subs = relaxed.blocks();
    let mut x = vec![0i64; n];
    for sub in &subs {
        let answer = settle(&relaxed, sub)?;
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
    Some(Relaxation {
        relaxed,
        subs,
        x,
        dropped,
        bound,
    })
}

/// The relaxation's optimum when it meets every row of the block (then it is the block's
/// optimum, step 2), else its proven bound on the optimum's worst deviation.
pub(crate) fn optimum_or_bound(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    settle: SubBlocks,
) -> Option<Result<Vec<i64>, Level>> {
    let r = relaxation(problem, block, objective, settle)?;
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let holds = |r_: usize| problem.rows[r_].holds_with(|v| local(v).map_or(0, |k| r.x[k]));
    Some(match r.dropped.iter().all(|&d| holds(d)) {
        true => Ok(r.x),
        false => Err(r.bound),
    })
}

pub(crate) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    settle: SubBlocks,
) -> Option<Relaxed> {
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let Relaxation {
        relaxed,
        subs,
        mut x,
        dropped,
        bound,
    } = relaxation(problem, block, objective, settle)?;

    let holds = |x: &[i64], r: usize| problem.rows[r].holds_with(|v| local(v).map_or(0, |k| x[k]));
    let failing: Vec<usize> = dropped.iter().copied().filter(|&r| !holds(&x, r)).collect();
    if failing.is_empty() {
        return Some(Relaxed {
            values: x,
            exact: true,
            bound,
        });
    }
    let holds_all = |x: &[i64]| {
        block.rows.iter().all(|&r| holds(x, r))
            && relaxed.variables.iter().zip(x).all(|(v, &xi)| {
                let (lo, hi) = v.range();
                lo <= xi && xi <= hi
            })
    };
    // 3. The parity join, kept where it leaves fewer rows failing.
    let failing_at = |x: &[i64]| dropped.iter().filter(|&&r| !holds(x, r)).count();
    let odd: Vec<usize> = failing
        .iter()
        .copied()
        .filter(|&r| problem.rows[r].relation == RowRelation::Even)
        .collect();
    if !odd.is_empty() {
        let joined = repair_parity(
            problem, block, &relaxed, &subs, &x, &dropped, &odd, objective,
        );
        if let Some(y) = joined.filter(|y| failing_at(y) < failing.len()) {
            if holds_all(&y) {
                return Some(Relaxed {
                    values: y,
                    exact: false,
                    bound,
                });
            }
            x = y;
        }
    }
    // 4. Local repair of whatever fails.
    let y = repair_locally(problem, block, &relaxed, &subs, x, &dropped)?;
    holds_all(&y).then_some(Relaxed {
        values: y,
        exact: false,
        bound,
    })
}

/// Step 3 of the module doc: the relaxed point `x` with a join of the odd parity rows applied
/// (`None` when the join cannot reach them). The caller checks every row.
#[allow(clippy::too_many_arguments)] // the relaxation's pieces, computed once by `solve`
fn repair_parity(
    problem: &Problem,
    block: &Block,
    relaxed: &Problem,
    subs: &[Block],
    x: &[i64],
    dropped: &[usize],
    failing: &[usize],
    objective: ObjectiveKind,
) -> Option<Vec<i64>> {
    let n = block.variables.len();
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let mut x = x.to_vec();
    // Parity rows are nodes (FREE last), one-class sub-blocks that flip at most two of them
    // are edges.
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
    for &r in failing {
        odd[node_of_row[&r]] = true;
    }
    struct Move {
        vars: Vec<usize>,
        delta: i64,
        ends: (usize, usize),
        cost: f64,
    }
    let mut moves: Vec<Move> = Vec::new();
    for sub in subs {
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
    let mut sets = UnionFind::new(nodes);
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes];
    for (m, mv) in moves.iter().enumerate() {
        if sets.union(mv.ends.0, mv.ends.1).is_some() {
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
    Some(x)
}

/// Step 4 of the module doc: every dropped row that fails at `x` repaired in a neighbourhood
/// of freed sub-blocks, in row order. `None` when a neighbourhood outgrows
/// [`LOCAL_VARIABLES`], has no point however far it grows, or the general path gives up.
fn repair_locally(
    problem: &Problem,
    block: &Block,
    relaxed: &Problem,
    subs: &[Block],
    mut x: Vec<i64>,
    dropped: &[usize],
) -> Option<Vec<i64>> {
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let mut sub_of = vec![0usize; block.variables.len()];
    for (s, sub) in subs.iter().enumerate() {
        for v in &sub.variables {
            sub_of[v.0] = s;
        }
    }
    // The dropped rows in local numbering, and the dropped rows each sub-block meets.
    let rows: Vec<Row> = dropped
        .iter()
        .map(|&r| {
            let mut row = problem.rows[r].clone();
            for t in &mut row.terms {
                t.1 = VarId(local(t.1)?);
            }
            Some(row)
        })
        .collect::<Option<_>>()?;
    let mut rows_of_sub: Vec<Vec<usize>> = vec![Vec::new(); subs.len()];
    for (k, row) in rows.iter().enumerate() {
        for &(_, v) in &row.terms {
            let list = &mut rows_of_sub[sub_of[v.0]];
            if list.last() != Some(&k) {
                list.push(k);
            }
        }
    }
    for k in 0..rows.len() {
        if rows[k].holds(&x) {
            continue;
        }
        let mut free: Vec<usize> = rows[k].terms.iter().map(|&(_, v)| sub_of[v.0]).collect();
        free.sort_unstable();
        free.dedup();
        loop {
            let (sub_problem, variables) =
                neighbourhood(relaxed, subs, &rows, &rows_of_sub, &free, &x);
            if variables.len() > LOCAL_VARIABLES {
                return None;
            }
            // Each neighbourhood gets its own safety net (a model has thousands of them).
            let deadline =
                std::time::Instant::now() + std::time::Duration::from_secs(LOCAL_SECONDS);
            match closest(&sub_problem, &variables, &x, deadline) {
                Ok(Some(values)) => {
                    for (i, &v) in variables.iter().enumerate() {
                        x[v] = values[i];
                    }
                    break;
                }
                Ok(None) => {
                    // Free the sub-blocks the neighbourhood's rows meet, if any are left.
                    let mut grown = free.clone();
                    for &s in &free {
                        for &r in &rows_of_sub[s] {
                            grown.extend(rows[r].terms.iter().map(|&(_, v)| sub_of[v.0]));
                        }
                    }
                    grown.sort_unstable();
                    grown.dedup();
                    if grown == free {
                        return None;
                    }
                    free = grown;
                }
                Err(_) => return None,
            }
        }
    }
    Some(x)
}

/// The point of a neighbourhood closest to the relaxed values `x` (Σ |change| / goal, one MILP),
/// in the order of `variables`; `Ok(None)` if it has none.
fn closest(
    sub_problem: &Problem,
    variables: &[usize],
    x: &[i64],
    deadline: std::time::Instant,
) -> Result<Option<Vec<i64>>, super::milp::Failure> {
    let (lo, hi) = sub_problem.variables.iter().map(Variable::range).unzip();
    let rows = sub_problem
        .rows
        .iter()
        .map(|row| LocalRow {
            terms: row.terms.iter().map(|&(c, v)| (c, v.0)).collect(),
            relation: row.relation,
            constant: row.constant,
        })
        .collect();
    // Relative change on soft curves; the others (hard sets are fixed anyway, don't-care
    // curves) count a little, so they move only when that helps.
    let targets = variables
        .iter()
        .zip(&sub_problem.variables)
        .enumerate()
        .map(|(i, (&v, var))| {
            let weight = var.goal.as_ref().map_or(0.01, |g| 1.0 / g.value.max(0.01));
            (i, x[v] as f64, weight)
        })
        .collect();
    let all = Block {
        variables: (0..variables.len()).map(VarId).collect(),
        rows: (0..sub_problem.rows.len()).collect(),
    };
    if super::contradiction::integer_contradiction(sub_problem, &all).is_some() {
        return Ok(None);
    }
    let base = Base { lo, hi, rows };
    // Feasibility first: it caps unbounded counts, so "no point" is found quickly, where the
    // closest-point search could branch on without end.
    let solve =
        |goal: &Goal| milp::solve(Backend::default(), &base, &[], &[], goal, Some(deadline));
    if solve(&Goal::Feasible)?.is_none() {
        return Ok(None);
    }
    solve(&Goal::Closest(targets))
}

/// The problem of the curves of the `free` sub-blocks (numbered `0..`, in the order of the
/// returned local indices) under their own equality rows and every dropped row that meets
/// them, the other curves fixed at `x` (moved into the rows' constants).
fn neighbourhood(
    relaxed: &Problem,
    subs: &[Block],
    rows: &[Row],
    rows_of_sub: &[Vec<usize>],
    free: &[usize],
    x: &[i64],
) -> (Problem, Vec<usize>) {
    let mut variables: Vec<usize> = free
        .iter()
        .flat_map(|&s| subs[s].variables.iter().map(|v| v.0))
        .collect();
    variables.sort_unstable();
    let index = |v: usize| variables.binary_search(&v).ok();
    let mut met: Vec<usize> = free
        .iter()
        .flat_map(|&s| rows_of_sub[s].iter().copied())
        .collect();
    met.sort_unstable();
    met.dedup();
    let own = free
        .iter()
        .flat_map(|&s| subs[s].rows.iter().map(|&r| &relaxed.rows[r]));
    let mut sub_rows = Vec::new();
    for row in own.chain(met.iter().map(|&r| &rows[r])) {
        let mut kept = row.clone();
        kept.terms.clear();
        for &(c, v) in &row.terms {
            match index(v.0) {
                Some(i) => kept.terms.push((c, VarId(i))),
                None => kept.constant -= c * x[v.0],
            }
        }
        sub_rows.push(kept);
    }
    let sub_problem = Problem {
        variables: variables
            .iter()
            .map(|&v| relaxed.variables[v].clone())
            .collect(),
        rows: sub_rows,
    };
    (sub_problem, variables)
}
