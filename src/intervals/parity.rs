//! The exact fast path for a block of parity rows: paved surfaces (and hexable evenness)
//! sharing curves, with no map or `constrain` equalities among them.
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out ([`settle`]): `None` when the
//! block is not of this class, otherwise its values in `block.variables` order (or "no integer
//! point"), whether they are proven optimal, and the optimum's worst deviation among the curves
//! that move.
//!
//! # The class
//! Every row is `Σ c·x − k even` (terms with even `c` only shift `k`), or a `≥` row with
//! positive coefficients that the lower bounds already meet (a pave loop's minimum); every
//! variable has an odd coefficient in at most two parity rows. Rows are the nodes of a graph
//! and each variable is an edge between its rows (to a node `FREE`, whose parity is free, when it
//! is in one row).
//!
//! # The method (a T-join under the ranked cost)
//! Start from the *ideal point* `x*`: each soft curve at the smaller of its best counts, every
//! other variable at its lower bound; `T` is the set of rows whose sum is odd there. Changing a
//! variable by ±1 flips its two rows, by 2 flips none and costs more, so an optimum moves each
//! variable by at most one step, in its cheaper direction, and the moved variables form a
//! **T-join**: an edge set with odd degree exactly at `T` (and anything at `FREE`).
//!
//! The order of `docs/solver.md` (sorted deviation vector, then the smallest values in variable
//! order) is the order of one cost, `Σ W^rank(dev) + Σ ε^i x_i` for a large `W` and a tiny `ε`,
//! and a step's cost is the change it makes: a signed pair of levels (the new deviation in,
//! the old one out) and `±ε^i`. Every step costs more than nothing (`x*` is each variable's own
//! best), so the optimum is the least-cost T-join, found level by level from the top:
//!
//! 1. **Bottleneck.** Add edges in increasing cost; the first level `L` at which every
//!    connected component holds an even number of `T` nodes (or `FREE`) is the highest level
//!    any optimum uses, since one edge at `L` outweighs every cheaper edge together.
//! 2. **Fewest at `L`.** Contract the components of the cheaper edges; an optimum's edges at
//!    `L` form a `T'`-join of the contracted graph (`T'`: contracted nodes with odd `T`), and as
//!    few as possible. Of parallel edges between the same two rows only the cheapest can be in an
//!    optimum (parallel edges through different rows of a contracted node count as a cycle:
//!    each leaves a different row odd below `L`). When the remaining level-`L` edges form a
//!    forest wherever a `T'` node is, the `T'`-join is unique: it is forced, applied, and the
//!    method goes on below `L` with the new `T`. If they close a cycle there, several joins tie
//!    on the count, and the lower levels decide between them: each connected component of the
//!    steps at `L` and below that holds such a cycle is settled whole, at every level left, by
//!    the exact matching of [`super::tjoin`]. Only a component its work budget or the deadline
//!    leaves keeps the join of a minimum spanning forest, and then the result is not proven.
//! 3. **Free steps** (a tie: a goal halfway between two counts, or a don't-care curve) cost
//!    only `ε^i`, distinct and each larger than all later ones together, so a minimum spanning
//!    forest in cost order holds the unique optimal join (the cycle argument).
//!
//! Each level costs one union-find pass over the edges: near-linear per level.

use super::tjoin;
use crate::intervals::objective::{cmp_unit_steps, FastLevel, Level, ObjectiveKind};
use crate::intervals::problem::{Block, Problem, RowRelation, UnionFind};
use std::cmp::Ordering;
use std::collections::HashMap;

/// A step of one variable from the ideal point: its cost and the rows it flips.
#[derive(Debug, Clone)]
struct Step<'a> {
    /// Local index of the variable.
    var: usize,
    /// +1 or −1.
    delta: i64,
    /// The new deviation (in) and the old one (out); empty for a free step.
    levels: Option<(FastLevel<'a>, FastLevel<'a>)>,
    /// Row nodes (the second may be `FREE`).
    ends: (usize, usize),
}

/// The new deviation of a step, `None` for a free step.
fn top<'s, 'a>(s: &'s Step<'a>) -> Option<&'s FastLevel<'a>> {
    s.levels.as_ref().map(|l| &l.0)
}

/// Compare two steps' costs exactly (see [`cmp_unit_steps`]).
fn cmp_steps(a: &Step<'_>, b: &Step<'_>) -> Ordering {
    cmp_unit_steps(&(a.levels, a.delta, a.var), &(b.levels, b.delta, b.var))
}

/// The block's proven optimum if it is of the parity class (see the module doc for the return
/// value; a join that ties is `None`).
#[cfg(test)]
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    settle(problem, block, objective)
        .filter(|s| s.proven)
        .map(|s| s.values)
}

/// What [`settle`] found.
pub(crate) struct Settled {
    /// `None`: the block has no integer point.
    pub values: Option<Vec<i64>>,
    /// The optimum's worst deviation among the curves that move (the first bottleneck level),
    /// which the values reach: `None` when no curve needs to move or a free step suffices.
    pub worst_moved: Option<Level>,
    /// The values are the block's optimum (every level's join was forced, or its tie settled
    /// by the matching).
    pub proven: bool,
    /// How many components tied and went to the matching.
    pub tied: usize,
}

/// A parity block's best join, `None` if the block is not of the class. Where a level's join is
/// not unique, that level takes the join of a minimum spanning forest of its steps (a valid
/// join, not proven least: `proven` is false), and everything above it stays exact: the first
/// bottleneck level, and so the optimum's worst deviation, is exact either way.
pub(crate) fn settle(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Settled> {
    settle_until(problem, block, objective, None)
}

/// [`settle`], its matchings stopped at `deadline` (a component they leave keeps its join,
/// not proven).
pub(crate) fn settle_until(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    deadline: Option<std::time::Instant>,
) -> Option<Settled> {
    let mut budget = tjoin::Budget {
        left: tjoin::MATCHING_BUDGET,
        deadline,
    };
    settle_within(problem, block, objective, &mut budget)
}

/// [`settle`], its tied components' matchings within `budget` (see
/// [`tjoin::MATCHING_BUDGET`]; 0: tied components are not settled exactly at all).
#[cfg(test)]
pub(crate) fn settle_with(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    budget: u64,
) -> Option<Settled> {
    let mut budget = tjoin::Budget {
        left: budget,
        deadline: None,
    };
    settle_within(problem, block, objective, &mut budget)
}

fn settle_within(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    budget: &mut tjoin::Budget,
) -> Option<Settled> {
    let local = |v: usize| block.variables.binary_search_by_key(&v, |id| id.0).ok();
    let (x, ranges) = ideal_point(problem, block, objective)?;
    let (incidence, odd_rows) = parity_graph(problem, block, &x, &ranges)?;
    let free = odd_rows.len();
    let steps = cheapest_steps(problem, block, objective, &x, &ranges, &incidence, free);
    let mut t = odd_rows;
    t.push(false);
    let mut join = Join {
        x,
        t,
        proven: true,
        tied: 0,
    };
    let mut worst_moved: Option<Level> = None;
    // Steps still allowed: a prefix of `steps` (everything at the levels already done is gone).
    let mut allowed = steps.len();
    while join.t.iter().any(|&b| b) {
        let Some(i) = bottleneck(&steps[..allowed], &join.t, free) else {
            // Some component has an odd number of odd rows: no point.
            return Some(Settled {
                values: None,
                worst_moved: None,
                proven: true,
                tied: join.tied,
            });
        };
        let level = steps[i].levels.as_ref().map(|l| l.0);
        if worst_moved.is_none() {
            worst_moved = level.map(|l| l.exact());
        }
        let (first, last) = level_bounds(&steps[..allowed], level.as_ref());
        if budget.late() {
            // Past the deadline the levels left (one pass over the steps each, hundreds of
            // them on a pave-only grid) are not walked: one minimum spanning forest of the
            // steps left, in cost order, and its join. Its steps at this level and below
            // connect every component of the steps up to this level, each even, so the join
            // takes no step above it: the worst deviation stays the proven first bottleneck.
            let chosen = free_join(&steps, 0..allowed, &join.t, free)?;
            for j in chosen {
                let s = &steps[j];
                join.x[s.var] += s.delta;
            }
            join.proven = false;
            break;
        }
        let chosen = if level.is_none() {
            free_join(&steps, first..last, &join.t, free)?
        } else {
            level_join(&steps, first..last, &mut join, free, budget)?
        };
        for j in chosen {
            let s = &steps[j];
            join.x[s.var] += s.delta;
            join.t[s.ends.0] ^= true;
            join.t[s.ends.1] ^= true;
        }
        join.t[free] = false;
        if level.is_none() {
            break;
        }
        allowed = first;
    }
    // The join is checked: every row of the block holds.
    let x = join.x;
    let value = |v: crate::intervals::problem::VarId| local(v.0).map_or(0, |k| x[k]);
    block
        .rows
        .iter()
        .all(|&r| problem.rows[r].holds_with(value))
        .then_some(Settled {
            values: Some(x),
            worst_moved,
            proven: join.proven,
            tied: join.tied,
        })
}

/// The join being built: the values (`x`, in `block.variables` order), the rows still odd
/// (`t`, the last node `FREE`), whether every level so far was settled exactly, and how many
/// tied components went to the matching.
struct Join {
    x: Vec<i64>,
    t: Vec<bool>,
    proven: bool,
    tied: usize,
}

/// Each variable's `(lower, upper)` range, in `block.variables` order.
type Ranges = Vec<(i64, i64)>;

/// The ideal point `x*` of the block's variables (in `block.variables` order) and their
/// ranges; `None` when a variable has no ideal count.
fn ideal_point(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<(Vec<i64>, Ranges)> {
    let n = block.variables.len();
    let mut x = Vec::with_capacity(n);
    let mut ranges = Vec::with_capacity(n);
    for &id in &block.variables {
        let var = problem.variable(id);
        x.push(var.ideal_count(objective)?);
        ranges.push(var.range());
    }
    Some((x, ranges))
}

/// The graph of the class: for each variable the parity rows (nodes) where its coefficient is
/// odd, and for each parity row whether its sum is odd at `x`. `None` when the block is not of
/// the class: a row neither parity nor an implied `≥`, a variable odd in three rows, a term on
/// a variable outside the block.
fn parity_graph(
    problem: &Problem,
    block: &Block,
    x: &[i64],
    ranges: &[(i64, i64)],
) -> Option<(Vec<Vec<usize>>, Vec<bool>)> {
    let local = |v: usize| block.variables.binary_search_by_key(&v, |id| id.0).ok();
    let mut incidence: Vec<Vec<usize>> = vec![Vec::new(); x.len()];
    let mut odd_rows: Vec<bool> = Vec::new();
    for &r in &block.rows {
        let row = &problem.rows[r];
        match row.relation {
            RowRelation::Even => {
                let node = odd_rows.len();
                let mut sum: i128 = -(row.constant as i128);
                for &(c, v) in &row.terms {
                    let k = local(v.0)?;
                    sum += c as i128 * x[k] as i128;
                    if c.rem_euclid(2) == 1 {
                        incidence[k].push(node);
                        if incidence[k].len() > 2 {
                            return None;
                        }
                    }
                }
                odd_rows.push(sum.rem_euclid(2) == 1);
            }
            // Implied by the lower bounds (a pave loop's minimum): dropped.
            RowRelation::Ge => {
                let mut least: i128 = 0;
                for &(c, v) in &row.terms {
                    let k = local(v.0)?;
                    if c <= 0 {
                        return None;
                    }
                    least += c as i128 * ranges[k].0 as i128;
                }
                if least < row.constant as i128 {
                    return None;
                }
            }
            _ => return None,
        }
    }
    (!odd_rows.is_empty()).then_some((incidence, odd_rows))
}

/// Each variable's cheaper step of ±1 from `x` within its range, as an edge between the rows
/// it flips (`free` for a variable in one row), sorted by cost. A variable twice in one row
/// never changes its parity and has no step.
fn cheapest_steps<'a>(
    problem: &'a Problem,
    block: &Block,
    objective: ObjectiveKind,
    x: &[i64],
    ranges: &[(i64, i64)],
    incidence: &[Vec<usize>],
    free: usize,
) -> Vec<Step<'a>> {
    let mut steps: Vec<Step> = Vec::new();
    for (k, rows) in incidence.iter().enumerate() {
        let ends = match rows.as_slice() {
            [a] => (*a, free),
            [a, b] if a != b => (*a, *b),
            // None, twice in one row, or (never: `parity_graph` refuses it) more than two.
            _ => continue,
        };
        let goal = problem.variable(block.variables[k]).goal.as_ref();
        let mut best: Option<Step> = None;
        for delta in [-1i64, 1] {
            let to = x[k] + delta;
            if to < ranges[k].0 || to > ranges[k].1 {
                continue;
            }
            let levels = goal.and_then(|g| {
                let now = FastLevel::new(objective, &g.exact, g.value, x[k]);
                let then = FastLevel::new(objective, &g.exact, g.value, to);
                (now != then).then_some((then, now))
            });
            let step = Step {
                var: k,
                delta,
                levels,
                ends,
            };
            if best.as_ref().is_none_or(|b| cmp_steps(&step, b).is_lt()) {
                best = Some(step);
            }
        }
        steps.extend(best);
    }
    steps.sort_by(cmp_steps);
    steps
}

/// Step 1 of the method, the bottleneck: the index of the step that ends the first prefix of
/// `steps` after which no component holds an odd number of odd rows (`t`) without `free`.
/// `None`: no prefix does, and the block has no point.
fn bottleneck(steps: &[Step<'_>], t: &[bool], free: usize) -> Option<usize> {
    let nodes = t.len();
    let mut uf = UnionFind::new(nodes);
    let mut odd: Vec<bool> = t.to_vec();
    let mut has_free = vec![false; nodes];
    has_free[free] = true;
    let mut bad = t.iter().filter(|&&b| b).count();
    for (i, s) in steps.iter().enumerate() {
        if let Some((keep, gone)) = uf.union(s.ends.0, s.ends.1) {
            let was_bad = |o: bool, f: bool| usize::from(o && !f);
            bad -= was_bad(odd[keep], has_free[keep]) + was_bad(odd[gone], has_free[gone]);
            odd[keep] ^= odd[gone];
            has_free[keep] |= has_free[gone];
            bad += was_bad(odd[keep], has_free[keep]);
        }
        if bad == 0 {
            return Some(i);
        }
    }
    None
}

/// The steps of `level` among the sorted `steps`: `[first, last)` (`None`: the free steps).
fn level_bounds(steps: &[Step<'_>], level: Option<&FastLevel<'_>>) -> (usize, usize) {
    let first = steps.partition_point(|s| match (top(s), level) {
        (_, None) => false,
        (None, Some(_)) => true,
        (Some(a), Some(l)) => a < l,
    });
    let last = match level {
        None => steps.partition_point(|s| s.levels.is_none()),
        Some(_) => steps.partition_point(|s| top(s) <= level),
    };
    (first, last)
}

/// Step 3 of the method, free steps only: Kruskal in cost order, then the forest's unique join.
fn free_join(
    steps: &[Step<'_>],
    level: std::ops::Range<usize>,
    t: &[bool],
    free: usize,
) -> Option<Vec<usize>> {
    let nodes = t.len();
    let mut forest_uf = UnionFind::new(nodes);
    let forest: Vec<usize> = level
        .filter(|&j| forest_uf.union(steps[j].ends.0, steps[j].ends.1).is_some())
        .collect();
    forest_join(steps, &forest, (0..nodes).collect(), t, free)
}

/// Step 2 of the method, the join at a level with a cost: contract the cheaper steps, keep the
/// cheapest of parallel steps, settle the components where a cycle ties
/// ([`join_tied_exactly`]), and take the forest's join of the rest.
fn level_join(
    steps: &[Step<'_>],
    level: std::ops::Range<usize>,
    join: &mut Join,
    free: usize,
    budget: &mut tjoin::Budget,
) -> Option<Vec<usize>> {
    let nodes = join.t.len();
    let (first, last) = (level.start, level.end);
    let mut below = UnionFind::new(nodes);
    for s in &steps[..first] {
        below.union(s.ends.0, s.ends.1);
    }
    let comp: Vec<usize> = (0..nodes).map(|v| below.find(v)).collect();
    let (candidates, parallel) = level_candidates(steps, level, &comp);
    // A cycle among the candidates where it matters: not proven, leave it.
    let mut cycle_uf = UnionFind::new(nodes);
    let mut cyclic = parallel;
    for &j in &candidates {
        if cycle_uf
            .union(comp[steps[j].ends.0], comp[steps[j].ends.1])
            .is_none()
        {
            cyclic.push(j);
        }
    }
    if !cyclic.is_empty() {
        // Harmless only where the cycle's component needs no step of this level: no
        // contracted node in it (other than the one holding FREE) is odd.
        let mut odd_contracted = vec![false; nodes];
        for v in 0..nodes {
            odd_contracted[comp[v]] ^= join.t[v];
        }
        let mut needs = vec![false; nodes];
        for v in 0..nodes {
            if comp[v] == v && v != comp[free] && odd_contracted[v] {
                needs[cycle_uf.find(v)] = true;
            }
        }
        let tied: Vec<usize> = cyclic
            .iter()
            .copied()
            .filter(|&j| needs[cycle_uf.find(comp[steps[j].ends.0])])
            .collect();
        if !tied.is_empty() {
            // The connected components of the steps at this level and below: the cheaper
            // ones are contracted in `comp`, this level's join them.
            let component: Vec<usize> = (0..nodes).map(|v| cycle_uf.find(comp[v])).collect();
            let (all, count) = join_tied_exactly(
                &steps[..last],
                &component,
                &tied,
                &mut join.x,
                &mut join.t,
                budget,
            );
            join.proven &= all;
            join.tied += count;
        }
    }
    // (A set, not a search of the list: there can be hundreds of thousands.)
    let closes: std::collections::HashSet<usize> = cyclic.iter().copied().collect();
    let forest: Vec<usize> = candidates
        .iter()
        .copied()
        .filter(|j| !closes.contains(j))
        .collect();
    forest_join(steps, &forest, comp, &join.t, free)
}

/// The level's steps between different contracted nodes (`comp`): the first of each pair of
/// contracted nodes (the candidates), and the later ones that join other rows of the same
/// pair (parallel: a cycle for what follows).
fn level_candidates(
    steps: &[Step<'_>],
    level: std::ops::Range<usize>,
    comp: &[usize],
) -> (Vec<usize>, Vec<usize>) {
    // Of steps joining the same two contracted nodes, the cheapest is enough only when they
    // join the same two rows: otherwise each leaves a different row of a contracted node odd,
    // and the levels below may prefer either. Such a pair is a cycle for what follows.
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    let mut candidates = Vec::new();
    let mut parallel = Vec::new();
    let rows_of = |j: usize| {
        let (a, b) = steps[j].ends;
        (a.min(b), a.max(b))
    };
    for j in level {
        let (a, b) = (comp[steps[j].ends.0], comp[steps[j].ends.1]);
        if a == b {
            continue;
        }
        match seen.entry((a.min(b), a.max(b))) {
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(j);
                candidates.push(j);
            }
            std::collections::hash_map::Entry::Occupied(e) => {
                if rows_of(*e.get()) != rows_of(j) {
                    parallel.push(j);
                }
            }
        }
    }
    (candidates, parallel)
}

/// Settles the components of `steps` (every step at the tied level or below; `root_of` names
/// each node's component) that hold a tied step exactly, with [`tjoin::solve`]: everything they
/// still need, at every level left. Their rows are even afterwards, so the forest join and the
/// lower levels leave them alone. Returns whether every such component was settled, and how
/// many there were (a component beyond the budget or the deadline is left as it was).
fn join_tied_exactly(
    steps: &[Step<'_>],
    root_of: &[usize],
    tied: &[usize],
    x: &mut [i64],
    t: &mut [bool],
    budget: &mut tjoin::Budget,
) -> (bool, usize) {
    if budget.left == 0 {
        return (false, 0);
    }
    let nodes = t.len();
    let mut roots: Vec<usize> = tied.iter().map(|&j| root_of[steps[j].ends.0]).collect();
    roots.sort_unstable();
    roots.dedup();
    let count = roots.len();
    let mut all = true;
    // Members and steps of each tied component, in one pass over the nodes and the steps.
    let slot: HashMap<usize, usize> = roots.iter().enumerate().map(|(i, &r)| (r, i)).collect();
    let mut member_lists: Vec<Vec<usize>> = vec![Vec::new(); roots.len()];
    for (v, r) in root_of.iter().enumerate() {
        if let Some(&i) = slot.get(r) {
            member_lists[i].push(v);
        }
    }
    let mut step_lists: Vec<Vec<usize>> = vec![Vec::new(); roots.len()];
    for (j, s) in steps.iter().enumerate() {
        if let Some(&i) = slot.get(&root_of[s.ends.0]) {
            step_lists[i].push(j);
        }
    }
    let mut local = vec![usize::MAX; nodes];
    for (members, mine) in member_lists.into_iter().zip(step_lists) {
        // Past the budget or the deadline a component is not even prepared (its ranks take a
        // sort of its levels): it keeps the forest's join.
        if budget.left == 0 || budget.late() {
            all = false;
            continue;
        }
        for (i, &v) in members.iter().enumerate() {
            local[v] = i;
        }
        let mut levels: Vec<FastLevel<'_>> = mine
            .iter()
            .filter_map(|&j| steps[j].levels)
            .flat_map(|(to, from)| [to, from])
            .collect();
        levels.sort();
        levels.dedup();
        let rank = |l: &FastLevel<'_>| levels.binary_search(l).unwrap_or_else(|i| i);
        let arcs: Vec<tjoin::Arc> = mine
            .iter()
            .map(|&j| {
                let s = &steps[j];
                tjoin::Arc {
                    a: local[s.ends.0],
                    b: local[s.ends.1],
                    levels: s
                        .levels
                        .map(|(to, from)| vec![(rank(&to), 1), (rank(&from), -1)])
                        .unwrap_or_default(),
                    var: s.var,
                    delta: s.delta,
                }
            })
            .collect();
        let mut odd: Vec<bool> = members.iter().map(|&v| t[v]).collect();
        // FREE, when in the component, takes whatever parity makes the count even.
        if let Some(f) = members.iter().position(|&v| v == nodes - 1) {
            odd[f] = false;
            odd[f] = odd.iter().filter(|&&b| b).count() % 2 == 1;
        }
        match tjoin::solve(members.len(), &arcs, &odd, levels.len(), budget) {
            Some(join) => {
                for i in join {
                    let s = &steps[mine[i]];
                    x[s.var] += s.delta;
                    t[s.ends.0] ^= true;
                    t[s.ends.1] ^= true;
                }
                t[nodes - 1] = false;
            }
            None => all = false,
        }
    }
    (all, count)
}

/// The unique join of a forest of steps over contracted nodes (`comp[v]`: the node `v` is
/// contracted into): a step is taken when the subtree it leads to holds an odd number of `T`
/// nodes. A tree with `FREE` in it absorbs any parity; one without must be even (the
/// bottleneck search guarantees it), else `None`.
fn forest_join(
    steps: &[Step<'_>],
    forest: &[usize],
    comp: Vec<usize>,
    t: &[bool],
    free: usize,
) -> Option<Vec<usize>> {
    let nodes = comp.len();
    let mut odd = vec![false; nodes];
    for v in 0..nodes {
        odd[comp[v]] ^= t[v];
    }
    let free_node = comp[free];
    let mut adjacency: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nodes];
    for &j in forest {
        let (a, b) = (comp[steps[j].ends.0], comp[steps[j].ends.1]);
        adjacency[a].push((b, j));
        adjacency[b].push((a, j));
    }
    let mut visited = vec![false; nodes];
    let mut chosen = Vec::new();
    // Root each tree at FREE when it holds it, so the root is the one node that may stay odd.
    let roots = std::iter::once(free_node).chain((0..nodes).filter(|&v| comp[v] == v));
    for root in roots {
        if visited[root] || adjacency[root].is_empty() && !odd[root] {
            continue;
        }
        // Iterative DFS: order of discovery with parents, then parities bottom-up.
        let mut order = Vec::new();
        let mut parent_step = Vec::new();
        let mut stack = vec![(root, usize::MAX)];
        visited[root] = true;
        while let Some((v, via)) = stack.pop() {
            order.push(v);
            parent_step.push(via);
            for &(w, j) in &adjacency[v] {
                if !visited[w] {
                    visited[w] = true;
                    stack.push((w, j));
                }
            }
        }
        let mut parity = vec![false; order.len()];
        let position: std::collections::HashMap<usize, usize> =
            order.iter().enumerate().map(|(i, &v)| (v, i)).collect();
        for i in (0..order.len()).rev() {
            parity[i] ^= odd[order[i]];
            if parent_step[i] == usize::MAX {
                if parity[i] && order[i] != free_node {
                    return None;
                }
                continue;
            }
            if parity[i] {
                let j = parent_step[i];
                chosen.push(j);
                let (a, b) = (comp[steps[j].ends.0], comp[steps[j].ends.1]);
                let up = if a == order[i] { b } else { a };
                parity[position[&up]] ^= true;
            }
        }
    }
    Some(chosen)
}
