//! The method for a block whose rows come from surfaces of every scheme at once (maps, split
//! sides, submaps, paved cells, triangle primitives, pieces of curves) — a *bidirected* block,
//! as `../shared/design/intervals-at-scale.md` ("Every surface row is bidirected") describes it.
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the block is not
//! of the class below, else an [`Outcome`]: `Optimal(values)` (proven: the optimum of
//! `docs/solver.md`), `Feasible(values)` (every row and bound met, not proven optimal),
//! `Infeasible` (proven: no integer point), or `Unproven` (no point found within the work
//! bound; other methods still run).
//!
//! # The class, as a bidirected graph
//! Every row becomes a node and every variable an edge with at most two ends, coefficient ±1 at
//! each (a variable in a single row ends at a ground node, which takes anything):
//! - an equality row with coefficients ±1 is a node as it stands (maps, split sides, submaps,
//!   pieces, `constrain` equalities);
//! - a parity row `Σ x even` is a node `Σ x − 2s = c` with a slack `s` of coefficient 2 (a loop
//!   edge); a pave's "at least 4 in all" is a lower bound on `s`, and "loop `k` at least 3" a
//!   node `Σ loop − t_k = 0` with `t_k ≥ 3` whose `t_k` replace the loop's curves in the parity
//!   node;
//! - a triangle primitive with sides a, b, c is three nodes `a = y + z`, `b = z + x`, `c = x + y`
//!   with spokes `x, y, z ≥ 1`: exactly "a + b + c even and each side at most the other two
//!   minus 2".
//!
//! The added variables (slacks, loop totals, spokes) are fixed by the curves, so they cost
//! nothing and take no part in the tie-break. Any other row (an inequality of `constrain`, a
//! curve's own `even`, a coefficient other than ±1, a variable in three rows) puts the block
//! outside the class.
//!
//! # The method
//! Doubling every node into "one unit too much" and "one unit too little" makes the bidirected
//! graph a directed one, `D`: a walk in `D` steps one variable per arc, and a closed walk keeps
//! every row (a slack's arc turns "too much" into "too little" at its node by 2).
//! 1. **Start** with every soft curve at its best count, the added variables as close as they
//!    come to balancing their nodes.
//! 2. **Feasible first**: walks in `D` carry each node's imbalance to a node short of the
//!    opposite sign, to an odd parity node, or to the ground: first each within a few cells
//!    (Dijkstra with potentials under the stand-in cost of [`super::network`]), then the units
//!    left over by the fewest steps to the nearest taker (the polish prices them). When one can be carried nowhere, the block has no
//!    point (`Infeasible`): every way from here to a point meeting the rows would begin with
//!    such a walk, each step within bounds. The rows the search reached are infeasible on
//!    their own ([`infeasible_core`]), where the explanation starts. A walk that steps a
//!    variable twice past its bound is undone and searched again without that arc; after a few
//!    such tries, or past the work bound or the deadline, nothing is claimed (`Unproven`).
//! 3. **Exact polish**: negative cycles under the exact cost (a count per deviation level, then
//!    the tie-break). Every integer improvement is a conformal sum of primitive ones (Graver),
//!    each a closed walk of `D` that steps a variable at most twice; by convexity it improves
//!    only if a primitive one does. `D` prices a walk at its first units, so a walk that steps
//!    a variable twice is priced low. The search therefore runs on `D` refined at its *turns*
//!    (a parity node's slack, the ground), where a walk remembers the variable it came in by
//!    and leaving by it again costs the second unit ([`Refined`]); the one walk this prices
//!    high, a variable turning at both ends (a *bounce*), is checked alone
//!    ([`Graph::bounces`]). So a point with no improving bounce and no negative cycle of the
//!    refined graph is optimal: that last search is the proof. A cycle that steps a variable
//!    twice away from a turn (around a triangle's spokes, a loop of a holed pave, an odd ring
//!    of paved cells) is still priced low; each cycle found is re-costed exactly and applied
//!    only if it improves, and when none does (or after a bounded number of searches, or at
//!    the deadline) the point is returned as `Feasible`: it meets every row, and the caller
//!    states the bound that is proven. Deciding those cycles exactly needs a minimum-cost
//!    perfect matching (Bi-MDF's refinement): [`super::matching`] is one, used so far only by
//!    the parity method's T-joins; the refinement on top of it is not built.

use super::certificate;
use super::network::{
    negative_cycle_arcs, ranks, stand_in, Budget, CostedArc, Ranks, Reached, StepCost, Walks, CAP,
};
use super::objective::{FastLevel, ObjectiveKind};
use super::problem::{Block, Cause, Problem, RowRelation, EXACT_COMFORT};
use std::cmp::Ordering;
use std::collections::HashMap;

/// What [`solve`] found.
pub(crate) enum Outcome {
    /// No integer point: an imbalance reaches nothing that could take it.
    Infeasible,
    /// The exact optimum, proven by the last cycle search.
    Optimal(Vec<i64>),
    /// A point meeting every row and bound of the block, not proven optimal.
    Feasible(Vec<i64>),
    /// No point within the work bound: nothing is claimed.
    Unproven,
}

/// How many states the first pass of [`Graph::feasible`] settles per unit before it leaves the
/// unit to the unbounded pass: a few cells around the imbalance.
const LOCAL_REACH: usize = 256;

/// The dearer searches of [`polish`] stop once they have done this many times the work (arc
/// visits) done before them (at least [`DEARER_LEAST`]): they only improve the lower ranks of
/// a point whose proof failed, and on 2,000–5,000-curve grids with goals of hundreds of
/// intervals they had taken 15–60 s for that.
const DEARER_SHARE: usize = 2;

/// See [`DEARER_SHARE`].
const DEARER_LEAST: usize = 4_000_000;

/// How many times [`polish`] applies one cycle found, while each time still improves.
const CYCLE_REPEATS: usize = 1 << 16;

/// [`Graph::mend_worst`] tries one curve in this many (at least 64).
const MEND_SHARE: usize = 64;

/// A walk of [`Graph::carry`]: per step the variable, its step and the state it left.
type Walk = Vec<(usize, i64, usize)>;

/// Why the walks stopped before every node was balanced.
enum Stop {
    /// The nodes the failed search reached: their rows and bounds have no point on their own.
    Infeasible(Vec<usize>),
    GaveUp,
}

/// Where a variable's edge ends.
#[derive(Clone, Copy, Debug)]
enum Ends {
    /// In no node (only its bounds hold it).
    Loose,
    /// One node with coefficient ±1; the other end is the ground.
    One(usize, i64),
    /// Two nodes, coefficient ±1 at each.
    Two((usize, i64), (usize, i64)),
    /// A parity slack: coefficient −2 in one node.
    Slack(usize),
}

/// The block as a bidirected graph. Variables `0..real` are the block's, in block order; the
/// rest are added (slacks, loop totals, spokes).
struct Graph {
    nodes: usize,
    constant: Vec<i64>,
    ends: Vec<Ends>,
    lo: Vec<i64>,
    hi: Vec<i64>,
    goals: Vec<Option<(num_rational::BigRational, f64)>>,
    real: usize,
    /// Per node: the block's rows it stands for.
    rows: Vec<Vec<usize>>,
    /// Per added variable (index − `real`): how it starts.
    start: Vec<Start>,
    /// Per node: `(variable, coefficient)` of every edge end there (a slack: −2).
    at: Vec<Vec<(usize, i64)>>,
    /// Variables with one end: the ground's arcs.
    grounded: Vec<usize>,
    /// Curves whose pieces only a surface of their own holds; the pieces are loose in the
    /// graph and follow from their curve ([`Pieces::fill`]).
    pieces: Vec<Pieces>,
    /// Per real variable: whether it is one of those pieces (never stepped by a cycle).
    is_piece: Vec<bool>,
    /// The bound on the work (arc visits) and the clock, past which nothing more is claimed.
    budget: Budget,
}

/// One node under construction: its terms over real (`Ok`) or added (`Err`) variables.
struct NodeRows {
    terms: Vec<Vec<(i64, usize)>>,
    constant: Vec<i64>,
    /// Per node: the block's rows it stands for (with their companions), for explanations.
    rows: Vec<Vec<usize>>,
    /// The rows the nodes pushed next stand for.
    origin: Vec<usize>,
}

impl NodeRows {
    fn push(&mut self, terms: Vec<(i64, usize)>, constant: i64) -> usize {
        self.terms.push(terms);
        self.constant.push(constant);
        self.rows.push(self.origin.clone());
        self.terms.len() - 1
    }
}

/// Added variables: per variable its bounds, filled in as the gadgets are built.
struct Added {
    lo: Vec<i64>,
    slack_of: Vec<Option<usize>>,
    start: Vec<Start>,
}

/// How an added variable starts: the value that balances the rows it stands for.
#[derive(Clone, Copy)]
enum Start {
    /// A parity slack: half the node's sum, rounded down.
    Slack,
    /// A loop's total: the loop's sum.
    Total,
    /// Spoke `k` of the triangle whose first spoke is variable `first`: half of the two other
    /// sides' sum minus side `k`.
    Spoke { first: usize, k: usize },
}

/// A curve split by mesh-node corners whose pieces lie on one mapped or submapped surface and
/// nowhere else (a disk on one circle, the commonest case in real parts): each row of that
/// surface sets one group of pieces equal to another, every piece in one such row. The
/// curve's count is then exactly any even number from `2 · min_half` up, so the pieces and
/// their rows become one parity node `curve − 2s = 0`, `s ≥ min_half`, and the pieces are
/// loose in the graph. This is what makes the method exact here: the pieces' rows are odd
/// cycles of the bidirected graph (`p₁ − p₃ = 0` with both in the sum), which the refined
/// graph only knows as turns at a parity node.
struct Pieces {
    /// The curve (local index).
    curve: usize,
    /// Per row of the surface: the pieces on its `+1` side and on its `−1` side (local
    /// indices), each with its lower bound.
    rows: Vec<(Vec<Piece>, Vec<Piece>)>,
    /// The rows this stands for: the piece sum first.
    origin: Vec<usize>,
}

/// A piece (local index) and its lower bound.
type Piece = (usize, i64);

impl Pieces {
    /// Per real variable: whether it is a piece of one of `pieces`.
    fn flags(pieces: &[Pieces], real: usize) -> Vec<bool> {
        let mut is_piece = vec![false; real];
        for (k, _) in pieces
            .iter()
            .flat_map(|p| p.rows.iter().flat_map(|(a, b)| a.iter().chain(b)))
        {
            is_piece[*k] = true;
        }
        is_piece
    }

    /// The least half count: every row's two sides at least their pieces' lower bounds.
    fn min_half(&self) -> i64 {
        let least = |side: &[Piece]| side.iter().map(|p| p.1).sum::<i64>();
        self.rows
            .iter()
            .map(|(plus, minus)| least(plus).max(least(minus)))
            .sum()
    }

    /// The pieces for the curve's count in `x`: in variable order, each the least value that
    /// still lets the rest meet every row (the tie-break of `docs/solver.md`, which reads
    /// pieces after every curve, so their choice never changes a curve's).
    fn fill(&self, x: &mut [i64]) {
        let half = x[self.curve].div_euclid(2);
        let mut order: Vec<usize> = self
            .rows
            .iter()
            .flat_map(|(a, b)| a.iter().chain(b).map(|p| p.0))
            .collect();
        order.sort_unstable();
        let mut set: HashMap<usize, i64> = HashMap::new();
        for &k in &order {
            let lo = self.lower(k);
            let value = (lo..=half.max(lo))
                .find(|&v| {
                    set.insert(k, v);
                    let ok = self.completes(&set, half);
                    set.remove(&k);
                    ok
                })
                .unwrap_or(lo);
            set.insert(k, value);
        }
        for (k, v) in set {
            x[k] = v;
        }
    }

    fn lower(&self, k: usize) -> i64 {
        self.rows
            .iter()
            .flat_map(|(a, b)| a.iter().chain(b))
            .find(|p| p.0 == k)
            .map_or(1, |p| p.1)
    }

    /// Whether the pieces not in `set` can be chosen so that every row holds and the row
    /// sums add up to `half`: a row side with a free piece can take any sum from its least
    /// up, a side without one has its sum.
    fn completes(&self, set: &HashMap<usize, i64>, half: i64) -> bool {
        let side = |pieces: &[Piece]| {
            let least: i64 = pieces
                .iter()
                .map(|p| set.get(&p.0).copied().unwrap_or(p.1))
                .sum();
            (least, pieces.iter().any(|p| !set.contains_key(&p.0)))
        };
        let (mut least, mut open) = (0i64, false);
        for (plus, minus) in &self.rows {
            let ((a, free_a), (b, free_b)) = (side(plus), side(minus));
            let row_least = match (free_a, free_b) {
                (false, false) if a != b => return false,
                (false, true) if b > a => return false,
                (true, false) if a > b => return false,
                (false, _) => a,
                (_, false) => b,
                (true, true) => a.max(b),
            };
            least += row_least;
            open |= free_a && free_b;
        }
        least == half || (open && least <= half)
    }
}

/// The curves of the block whose pieces make a [`Pieces`].
fn piece_gadgets(problem: &Problem, block: &Block) -> Vec<Pieces> {
    let is_sum = |&r: &usize| matches!(problem.rows[r].origin.cause, Cause::PieceSum { .. });
    if !block.rows.iter().any(is_sum) {
        return Vec::new(); // no pieces: no index of every row's variables to build
    }
    let local = |v: super::problem::VarId| block.variables.binary_search(&v).ok();
    let mut rows_of: HashMap<usize, Vec<usize>> = HashMap::new();
    for &r in &block.rows {
        for &(_, v) in &problem.rows[r].terms {
            if let Some(k) = local(v) {
                rows_of.entry(k).or_default().push(r);
            }
        }
    }
    let mut found = Vec::new();
    'sums: for &r in &block.rows {
        let row = &problem.rows[r];
        let Cause::PieceSum { .. } = row.origin.cause else {
            continue;
        };
        let mut curve = None;
        let mut pieces = Vec::new();
        for &(c, v) in &row.terms {
            let Some(k) = local(v) else { continue 'sums };
            match c {
                -1 if curve.is_none() => curve = Some(k),
                1 => pieces.push(k),
                _ => continue 'sums,
            }
        }
        let Some(curve) = curve else { continue };
        if row.relation != RowRelation::Eq || row.constant != 0 || pieces.is_empty() {
            continue;
        }
        let mut surface_rows: Vec<usize> = Vec::new();
        for &k in &pieces {
            let var = problem.variable(block.variables[k]);
            let (_, hi) = var.range();
            if var.goal.is_some() || hi < CAP {
                continue 'sums; // a piece with a cost or a ceiling of its own
            }
            let others: Vec<usize> = rows_of[&k].iter().copied().filter(|&o| o != r).collect();
            let [other] = others[..] else { continue 'sums };
            surface_rows.push(other);
        }
        surface_rows.sort_unstable();
        surface_rows.dedup();
        let mut rows = Vec::new();
        let mut count = 0;
        for &o in &surface_rows {
            let orow = &problem.rows[o];
            let opposite = matches!(
                orow.origin.cause,
                Cause::MapOpposite { .. } | Cause::SubmapOpposite { .. }
            );
            if !opposite || orow.relation != RowRelation::Eq || orow.constant != 0 {
                continue 'sums;
            }
            let (mut plus, mut minus) = (Vec::new(), Vec::new());
            for &(c, v) in &orow.terms {
                let Some(k) = local(v).filter(|k| pieces.contains(k)) else {
                    continue 'sums; // the surface's row holds another curve
                };
                let lo = problem.variable(v).range().0;
                match c {
                    1 => plus.push((k, lo)),
                    -1 => minus.push((k, lo)),
                    _ => continue 'sums,
                }
            }
            if plus.is_empty() || minus.is_empty() {
                continue 'sums;
            }
            count += plus.len() + minus.len();
            rows.push((plus, minus));
        }
        if count != pieces.len() {
            continue; // a piece twice in the surface's rows
        }
        let mut origin = vec![r];
        origin.extend(surface_rows);
        found.push(Pieces {
            curve,
            rows,
            origin,
        });
    }
    found
}

fn graph(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Graph> {
    let real = block.variables.len();
    let local = |v: super::problem::VarId| block.variables.binary_search(&v).ok();
    let mut nodes = NodeRows {
        terms: Vec::new(),
        constant: Vec::new(),
        rows: Vec::new(),
        origin: Vec::new(),
    };
    let mut added = Added {
        lo: Vec::new(),
        slack_of: Vec::new(),
        start: Vec::new(),
    };
    let mut new_var = |added: &mut Added, lo: i64, start: Start| {
        added.lo.push(lo);
        added.slack_of.push(None);
        added.start.push(start);
        real + added.lo.len() - 1
    };
    // Rows by role: parity rows of paves and triangles gather their companions by surface.
    let mut pave_minima: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut triangle_sides: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut parity_rows = Vec::new();
    let pieces = piece_gadgets(problem, block);
    let gadget_rows: std::collections::HashSet<usize> = pieces
        .iter()
        .flat_map(|p| p.origin.iter().copied())
        .collect();
    for p in &pieces {
        nodes.origin = p.origin.clone();
        parity_node(
            &mut nodes,
            &mut added,
            &mut new_var,
            vec![(1, p.curve)],
            0,
            p.min_half(),
        );
    }
    for &r in &block.rows {
        let row = &problem.rows[r];
        if gadget_rows.contains(&r) {
            continue;
        }
        if row.terms.iter().any(|&(c, _)| c.abs() != 1) {
            return None;
        }
        match (row.relation, &row.origin.cause) {
            (RowRelation::Eq, _) => {
                let terms = row
                    .terms
                    .iter()
                    .map(|&(c, v)| Some((c, local(v)?)))
                    .collect::<Option<Vec<_>>>()?;
                nodes.origin = vec![r];
                nodes.push(terms, row.constant);
            }
            (RowRelation::Even, _) => parity_rows.push(r),
            (
                RowRelation::Ge,
                Cause::PaveLoopMinimum { surface, .. } | Cause::PaveDiskMinimum { surface },
            ) => pave_minima.entry(surface.0).or_default().push(r),
            (RowRelation::Le, Cause::TriangleInequality { surface, .. }) => {
                triangle_sides.entry(surface.0).or_default().push(r)
            }
            _ => return None,
        }
    }
    let local_terms = |r: usize| -> Option<Vec<(i64, usize)>> {
        problem.rows[r]
            .terms
            .iter()
            .map(|&(c, v)| Some((c, local(v)?)))
            .collect()
    };
    for r in parity_rows {
        let row = &problem.rows[r];
        let terms = local_terms(r)?;
        nodes.origin = vec![r];
        match row.origin.cause {
            Cause::TriangleParity { surface } => {
                let sides = triangle_sides.remove(&surface.0)?;
                nodes.origin.extend(&sides);
                triangle(
                    &mut nodes,
                    &mut added,
                    &mut new_var,
                    problem,
                    block,
                    &sides,
                    &terms,
                )?;
                if row.constant != 0 {
                    return None;
                }
                continue;
            }
            Cause::PaveParity { surface } => {
                let minima = pave_minima.remove(&surface.0).unwrap_or_default();
                nodes.origin.extend(&minima);
                let pave = PaveRows {
                    parity: r,
                    minima: &minima,
                };
                pave.node(
                    problem,
                    block,
                    &local_terms,
                    &mut nodes,
                    &mut added,
                    &mut new_var,
                    terms,
                )?;
            }
            _ => parity_node(
                &mut nodes,
                &mut added,
                &mut new_var,
                terms,
                row.constant,
                -CAP,
            ),
        }
    }
    if !pave_minima.is_empty() || !triangle_sides.is_empty() {
        return None; // minima or inequalities without their parity row: not a scheme's rows
    }
    let ends = edge_ends(&nodes, &added, real)?;
    let (lo, hi, goals) = variable_ranges(problem, block, objective, &added)?;
    let is_piece = Pieces::flags(&pieces, real);
    let node_count = nodes.terms.len();
    let (at, grounded) = ends_at_nodes(&ends, node_count);
    Some(Graph {
        nodes: node_count,
        constant: nodes.constant,
        ends,
        lo,
        hi,
        goals,
        real,
        rows: nodes.rows,
        start: added.start,
        at,
        grounded,
        is_piece,
        pieces,
        budget: Budget::work(),
    })
}

/// Every variable's ends in the graph: the nodes whose rows hold it (a slack: its own node's
/// loop). `None` when a variable is in three rows, or a slack elsewhere than its node.
fn edge_ends(nodes: &NodeRows, added: &Added, real: usize) -> Option<Vec<Ends>> {
    let total = real + added.lo.len();
    let mut incidence: Vec<Vec<(usize, i64)>> = vec![Vec::new(); total];
    for (node, terms) in nodes.terms.iter().enumerate() {
        for &(c, k) in terms {
            if added.slack_of.get(k.wrapping_sub(real)).copied().flatten() == Some(node) {
                continue; // the slack's loop, below
            }
            if incidence[k].len() == 2 {
                return None; // a variable in three rows
            }
            incidence[k].push((node, c));
        }
    }
    let mut ends = Vec::with_capacity(total);
    for (k, inc) in incidence.iter().enumerate() {
        let slack = (k >= real).then(|| added.slack_of[k - real]).flatten();
        ends.push(match (slack, &inc[..]) {
            (Some(node), []) => Ends::Slack(node),
            (Some(_), _) => return None,
            (None, []) => Ends::Loose,
            (None, &[(a, ca)]) => Ends::One(a, ca),
            (None, &[a, b]) => Ends::Two(a, b),
            _ => return None,
        });
    }
    Some(ends)
}

/// Per node, the `(variable, coefficient)` of every edge end there (a slack: −2), and the
/// variables with one end (the ground's arcs).
#[allow(clippy::type_complexity)] // the graph's two adjacency lists, named by the caller
fn ends_at_nodes(ends: &[Ends], nodes: usize) -> (Vec<Vec<(usize, i64)>>, Vec<usize>) {
    let mut at = vec![Vec::new(); nodes];
    let mut grounded = Vec::new();
    for (k, e) in ends.iter().enumerate() {
        match *e {
            Ends::Loose => {}
            Ends::One(a, c) => {
                at[a].push((k, c));
                grounded.push(k);
            }
            Ends::Two((a, ca), (b, cb)) => {
                at[a].push((k, ca));
                at[b].push((k, cb));
            }
            Ends::Slack(a) => at[a].push((k, -2)),
        }
    }
    (at, grounded)
}

/// Per-unit bounds and goals of the block's variables, then the added ones (free above their
/// least value, no goal). `None` when the ratio objective meets a soft curve that may be 0.
#[allow(clippy::type_complexity)] // three parallel columns, named where they are used
fn variable_ranges(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    added: &Added,
) -> Option<(
    Vec<i64>,
    Vec<i64>,
    Vec<Option<(num_rational::BigRational, f64)>>,
)> {
    let total = block.variables.len() + added.lo.len();
    let mut lo = Vec::with_capacity(total);
    let mut hi = Vec::with_capacity(total);
    let mut goals = Vec::with_capacity(total);
    for &id in &block.variables {
        let var = problem.variable(id);
        let (a, b) = var.range();
        // As for networks: the ratio's ranked cost is convex only from 1 up.
        if objective == ObjectiveKind::Ratio && var.goal.is_some() && a < 1 {
            return None;
        }
        lo.push(a.max(-CAP));
        hi.push(b.min(CAP));
        goals.push(var.goal.as_ref().map(|g| (g.exact.clone(), g.value)));
    }
    for &a in &added.lo {
        lo.push(a);
        hi.push(CAP);
        goals.push(None);
    }
    Some((lo, hi, goals))
}

/// A pave's parity row and its minima ("at least 4 in all", "loop k at least 3").
struct PaveRows<'a> {
    parity: usize,
    minima: &'a [usize],
}

impl PaveRows<'_> {
    /// The pave's parity node over `terms` (the parity row's, local), with its minima: a
    /// minimum over all of it bounds the slack, one over a loop of several curves takes them
    /// out for a loop total `t ≥ m` of its own, one the curves' lower bounds already meet adds
    /// nothing. `None` when a minimum is not of those shapes.
    #[allow(clippy::too_many_arguments)] // the graph under construction, passed through once
    fn node(
        &self,
        problem: &Problem,
        block: &Block,
        local_terms: &dyn Fn(usize) -> Option<Vec<(i64, usize)>>,
        nodes: &mut NodeRows,
        added: &mut Added,
        new_var: &mut impl FnMut(&mut Added, i64, Start) -> usize,
        mut terms: Vec<(i64, usize)>,
    ) -> Option<()> {
        let row = &problem.rows[self.parity];
        let mut min_s = -CAP;
        for &m in self.minima {
            let mrow = &problem.rows[m];
            let mterms = local_terms(m)?;
            if mterms.iter().any(|&(c, _)| c != 1) {
                return None;
            }
            let least: i64 = mterms
                .iter()
                .map(|&(_, k)| problem.variable(block.variables[k]).range().0)
                .sum();
            if least >= mrow.constant {
                // Met by the curves' own lower bounds (a hole of three or more curves): no
                // node, so a walk from the hole's curve reaches the parity node's turn in one
                // step, where the refined graph prices it exactly.
                continue;
            }
            if mterms == terms {
                // Σ = c + 2s ≥ m  ⇔  s ≥ ⌈(m − c) / 2⌉.
                min_s = min_s.max((mrow.constant - row.constant + 1).div_euclid(2));
                continue;
            }
            // A loop of several: its curves leave the parity node for a total t ≥ m.
            let before = terms.len();
            terms.retain(|t| !mterms.contains(t));
            if before - terms.len() != mterms.len() {
                return None;
            }
            let t = new_var(added, mrow.constant, Start::Total);
            let mut loop_terms = mterms;
            loop_terms.push((-1, t));
            nodes.push(loop_terms, 0);
            terms.push((1, t));
        }
        parity_node(nodes, added, new_var, terms, row.constant, min_s);
        Some(())
    }
}

/// A parity node `Σ terms − 2s = constant`, `s ≥ min_s`.
fn parity_node(
    nodes: &mut NodeRows,
    added: &mut Added,
    new_var: &mut impl FnMut(&mut Added, i64, Start) -> usize,
    mut terms: Vec<(i64, usize)>,
    constant: i64,
    min_s: i64,
) {
    let s = new_var(added, min_s, Start::Slack);
    terms.push((-2, s));
    let node = nodes.push(terms, constant);
    if let Some(last) = added.slack_of.last_mut() {
        *last = Some(node);
    }
}

/// The three side nodes and spokes of a triangle primitive whose parity row has `all` terms and
/// whose inequality rows are `sides` (`side k − the other two ≤ −2`).
fn triangle(
    nodes: &mut NodeRows,
    added: &mut Added,
    new_var: &mut impl FnMut(&mut Added, i64, Start) -> usize,
    problem: &Problem,
    block: &Block,
    sides: &[usize],
    all: &[(i64, usize)],
) -> Option<()> {
    let [a, b, c] = sides else { return None };
    if all.iter().any(|&(coef, _)| coef != 1) {
        return None;
    }
    let mut side_terms = Vec::new();
    let mut count = 0;
    for &r in [a, b, c] {
        let row = &problem.rows[r];
        if row.constant != -2 || row.terms.len() != all.len() {
            return None; // not the three sides of `all` (a curve on two sides, say)
        }
        let plus = row
            .terms
            .iter()
            .filter(|t| t.0 == 1)
            .map(|t| block.variables.binary_search(&t.1).ok())
            .collect::<Option<Vec<usize>>>()?;
        count += plus.len();
        side_terms.push(plus);
    }
    if count != all.len() {
        return None;
    }
    let first = new_var(added, 1, Start::Spoke { first: 0, k: 0 });
    let spokes = [
        first,
        new_var(added, 1, Start::Spoke { first, k: 1 }),
        new_var(added, 1, Start::Spoke { first, k: 2 }),
    ];
    let at = added.start.len() - 3;
    added.start[at] = Start::Spoke { first, k: 0 };
    for (k, plus) in side_terms.into_iter().enumerate() {
        let mut terms: Vec<(i64, usize)> = plus.into_iter().map(|v| (1, v)).collect();
        // Side k is the sum of the two spokes not opposite it.
        for (j, &s) in spokes.iter().enumerate() {
            if j != k {
                terms.push((-1, s));
            }
        }
        nodes.push(terms, 0);
    }
    Some(())
}

/// The states of `D`: node `v` with one unit too much (`2v`) or too little (`2v + 1`), and the
/// ground (`2 · nodes`), which takes anything.
impl Graph {
    fn state(v: usize, sigma: i64) -> usize {
        2 * v + usize::from(sigma < 0)
    }

    fn ground(&self) -> usize {
        2 * self.nodes
    }

    fn states(&self) -> usize {
        2 * self.nodes + 1
    }

    /// Σ coefficient · value − constant at every node.
    fn excess(&self, x: &[i64]) -> Vec<i64> {
        (0..self.nodes)
            .map(|v| self.at[v].iter().map(|&(k, c)| c * x[k]).sum::<i64>() - self.constant[v])
            .collect()
    }

    fn within(&self, k: usize, value: i64) -> bool {
        self.lo[k] <= value && value <= self.hi[k]
    }

    /// Every arc of `D` out of state `s` at point `x`: `(variable, step, next state)`.
    fn arcs(&self, s: usize, x: &[i64], mut arc: impl FnMut(usize, i64, usize)) {
        if s == self.ground() {
            for &k in &self.grounded {
                if let Ends::One(w, b) = self.ends[k] {
                    for delta in [1, -1] {
                        if self.within(k, x[k] + delta) {
                            arc(k, delta, Self::state(w, b * delta));
                        }
                    }
                }
            }
            return;
        }
        let v = s / 2;
        let sigma = if s % 2 == 0 { 1 } else { -1 };
        for &(k, a) in &self.at[v] {
            // The step that cancels the unit at v, and where it leaves one.
            let (delta, to) = match self.ends[k] {
                Ends::Slack(_) => (sigma, Self::state(v, -sigma)),
                Ends::One(..) => (-sigma * a, self.ground()),
                Ends::Two((p, _), (q, cq)) if p == v => {
                    (-sigma * a, Self::state(q, -sigma * a * cq))
                }
                Ends::Two((p, cp), _) => (-sigma * a, Self::state(p, -sigma * a * cp)),
                Ends::Loose => continue,
            };
            if self.within(k, x[k] + delta) {
                arc(k, delta, to);
            }
        }
    }

    /// Step 1: the block's soft curves at their best counts, the others at their lower bounds,
    /// the added variables balancing what they stand for. `None` for a goal beyond `i64`.
    fn start(
        &self,
        problem: &Problem,
        block: &Block,
        objective: ObjectiveKind,
    ) -> Option<Vec<i64>> {
        let mut x: Vec<i64> = block
            .variables
            .iter()
            .map(|&id| problem.variable(id).ideal_count(objective))
            .collect::<Option<Vec<i64>>>()?;
        if (0..self.real).any(|k| !self.within(k, x[k])) {
            return None;
        }
        x.extend((self.real..self.ends.len()).map(|k| self.lo[k].max(0)));
        let real_sum = |x: &[i64], v: usize| -> i64 {
            self.at[v]
                .iter()
                .filter(|&&(k, _)| k < self.real)
                .map(|&(k, c)| c * x[k])
                .sum()
        };
        let ends_of = |k: usize| match self.ends[k] {
            Ends::Two((p, cp), (q, cq)) => Some(((p, cp), (q, cq))),
            _ => None,
        };
        for k in self.real..self.ends.len() {
            match self.start[k - self.real] {
                Start::Total => {
                    let ((p, cp), (q, _)) = ends_of(k)?;
                    let loop_node = if cp < 0 { p } else { q };
                    x[k] = real_sum(&x, loop_node).max(self.lo[k]);
                }
                Start::Spoke { first, k: side } => {
                    // Side j's node is the end of spoke j + 1 that spoke j does not reach.
                    let node_of_side = |j: usize| -> Option<usize> {
                        let ((a, _), (b, _)) = ends_of(first + j)?;
                        let ((c, _), (d, _)) = ends_of(first + (j + 1) % 3)?;
                        [c, d].into_iter().find(|&n| n != a && n != b)
                    };
                    let sums =
                        [0, 1, 2].map(|j| node_of_side(j).map(|n| real_sum(&x, n)).unwrap_or(0));
                    let others = sums.iter().sum::<i64>() - 2 * sums[side];
                    x[k] = others.div_euclid(2).max(self.lo[k]);
                }
                Start::Slack => {}
            }
        }
        for k in self.real..self.ends.len() {
            if let (Start::Slack, Ends::Slack(v)) = (self.start[k - self.real], self.ends[k]) {
                let rest: i64 = self.at[v]
                    .iter()
                    .filter(|&&(j, _)| j != k)
                    .map(|&(j, c)| c * x[j])
                    .sum();
                x[k] = (rest - self.constant[v]).div_euclid(2).max(self.lo[k]);
            }
        }
        Some(x)
    }

    /// The stand-in cost of stepping variable `k` by `delta` from `x`.
    fn step_approx(&self, objective: ObjectiveKind, k: usize, x: i64, delta: i64) -> f64 {
        if k >= self.real {
            return 0.0;
        }
        let goal = self.goals[k].as_ref().map(|g| g.1);
        stand_in(objective, goal, self.lo[k], x + delta) - stand_in(objective, goal, self.lo[k], x)
    }

    /// Step 2: walks in `D` until every node is balanced. [`Stop::Infeasible`] when an
    /// imbalance can be carried nowhere (no point exists), [`Stop::GaveUp`] past the budget or
    /// when a walk kept stepping a variable past its bound.
    ///
    /// Two passes. The first carries each unit only as far as a search of [`LOCAL_REACH`]
    /// states goes, and leaves the units it cannot carry so for the second, whose searches are
    /// unbounded: rounding every curve to its goal leaves small imbalances everywhere, mostly
    /// next to one another, and unbounded searches from each of them (the potentials flatten as
    /// the walks go) grew faster than the block (17M arc visits at 100k curves, past 400M at
    /// 1M). Infeasibility is claimed only from a search that reached everything it could: a
    /// first-pass search that ends below its reach without a taker is such a search too.
    fn feasible(
        &self,
        objective: ObjectiveKind,
        x: &mut [i64],
        work: &mut usize,
    ) -> Result<(), Stop> {
        let mut search = Walks::new(self.states());
        let mut excess = self.excess(x);
        for reach in [Some(LOCAL_REACH), None] {
            for v in 0..self.nodes {
                while excess[v] != 0 {
                    let sigma = excess[v].signum();
                    excess[v] -= sigma;
                    let unit = (Self::state(v, sigma), reach);
                    match self.carry(objective, x, &excess, &mut search, unit, work) {
                        Ok(Some((t, _))) => {
                            if t != self.ground() {
                                excess[t / 2] += if t % 2 == 0 { 1 } else { -1 };
                            }
                        }
                        Ok(None) => {
                            excess[v] += sigma; // left for the unbounded pass
                            break;
                        }
                        Err(stop) => return Err(stop),
                    }
                    if self.budget.spent(*work) {
                        return Err(Stop::GaveUp);
                    }
                }
            }
        }
        Ok(())
    }

    /// Between the walks and the cycles: each of the worst curves (at most [`MEND_SHARE`] of
    /// them, by the stand-in cost of their deviation) stepped once toward its goal, the
    /// imbalance at its ends carried within [`LOCAL_REACH`] states, and the whole kept only if
    /// its exact cost is lower. The walks of fewest steps leave a few curves far from their
    /// goals (at 1M curves the cycle searches, 20–40 s each there, ran out before reaching
    /// them); this reaches each of those directly, in a search of its own.
    fn mend_worst(&self, objective: ObjectiveKind, x: &mut [i64], work: &mut usize) {
        let mut worst: Vec<(f64, usize)> = (0..self.real)
            .filter(|&k| !self.is_piece[k] && !matches!(self.ends[k], Ends::Loose))
            .filter_map(|k| {
                let (_, goal) = self.goals[k].as_ref()?;
                Some((stand_in(objective, Some(*goal), self.lo[k], x[k]), k))
            })
            .collect();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        worst.truncate((self.real / MEND_SHARE).max(64));
        let mut excess = vec![0i64; self.nodes];
        let mut search = Walks::new(self.states());
        for (_, k) in worst {
            let goal = self.goals[k].as_ref().map_or(0.0, |g| g.1);
            let delta = if (x[k] as f64) > goal { -1 } else { 1 };
            if !self.within(k, x[k] + delta) || self.budget.spent(*work) {
                continue;
            }
            let mut steps = vec![(k, delta)];
            x[k] += delta;
            let ends: Vec<(usize, i64)> = match self.ends[k] {
                Ends::One(v, c) => vec![(v, c)],
                Ends::Two(a, b) => vec![a, b],
                _ => Vec::new(),
            };
            for &(v, c) in &ends {
                excess[v] += c * delta;
            }
            let mut carried = true;
            'ends: for &(v, _) in &ends {
                while excess[v] != 0 {
                    let sigma = excess[v].signum();
                    excess[v] -= sigma;
                    let source = Self::state(v, sigma);
                    let unit = (source, Some(LOCAL_REACH));
                    let Ok(Some((t, walk))) =
                        self.carry(objective, x, &excess, &mut search, unit, work)
                    else {
                        excess[v] += sigma;
                        carried = false;
                        break 'ends;
                    };
                    if t != self.ground() {
                        excess[t / 2] += if t % 2 == 0 { 1 } else { -1 };
                    }
                    steps.extend(walk.iter().map(|&(j, d, _)| (j, d)));
                }
            }
            // Undone first, so that the exact cost is taken from the point before.
            for &(j, d) in steps.iter().rev() {
                x[j] -= d;
            }
            let balanced = carried && ends.iter().all(|&(v, _)| excess[v] == 0);
            if balanced && self.improves(objective, x, &steps) {
                for &(j, d) in &steps {
                    x[j] += d;
                }
            }
            for &(v, _) in &ends {
                excess[v] = 0; // the point before (or the one kept) balances every node
            }
        }
    }

    /// Carry one unit from `source` (a node's "too much" or "too little" state) along the
    /// cheapest walk in `D` to a state that takes it (the opposite imbalance, or the ground),
    /// stepping `x` along it; the state reached. With `reach`, a search that settles that many
    /// states without a taker (or whose walks keep overstepping a bound) gives up and changes
    /// nothing: `Ok(None)`. Without, the walk of fewest steps ([`Walks::search`]). With the
    /// state, the walk it stepped (from the state back to `source`).
    fn carry(
        &self,
        objective: ObjectiveKind,
        x: &mut [i64],
        excess: &[i64],
        search: &mut Walks<(usize, i64, usize)>,
        (source, reach): (usize, Option<usize>),
        work: &mut usize,
    ) -> Result<Option<(usize, Walk)>, Stop> {
        // Arcs `(variable, from state)` this unit may not take: a walk that stepped a variable
        // past its bound by taking it twice is undone and searched again.
        let mut banned: Vec<(usize, usize)> = Vec::new();
        let takes = |u: usize| {
            u == self.ground() || {
                let tau = if u % 2 == 0 { 1 } else { -1 };
                excess[u / 2] * tau < 0
            }
        };
        loop {
            let arcs = |u: usize, relax: &mut dyn FnMut(usize, f64, (usize, i64, usize))| {
                self.arcs(u, x, |k, delta, to| {
                    *work += 1;
                    if banned.contains(&(k, u)) {
                        return;
                    }
                    // The unbounded pass counts steps (the search ignores this cost): the
                    // nearest taker, not the cheapest, so that a search ends where the next
                    // taker is instead of spreading over every cheap step first (the polish
                    // takes care of the cost).
                    let step = match reach {
                        Some(_) => self.step_approx(objective, k, x[k], delta),
                        None => 1.0,
                    };
                    relax(to, step, (k, delta, u));
                });
            };
            let t = match search.search(source, reach, reach.is_some(), takes, arcs) {
                Reached::Taker(t) => t,
                Reached::OutOfReach => return Ok(None),
                // Every improvement from here to a point meeting the rows would start with a
                // walk from this source to such a state, each step within bounds: the search
                // reached every state it could (in either pass) and found none, so there is no
                // point (unless arcs were banned: then the unbounded pass, or nothing, decides).
                Reached::Nothing if !banned.is_empty() => {
                    return match reach {
                        Some(_) => Ok(None),
                        None => Err(Stop::GaveUp),
                    };
                }
                Reached::Nothing => {
                    let mut reached: Vec<usize> = (search.settled.iter())
                        .filter(|&&u| u < 2 * self.nodes)
                        .map(|&u| u / 2)
                        .collect();
                    reached.sort_unstable();
                    reached.dedup();
                    return Err(Stop::Infeasible(reached));
                }
            };
            let mut s = t;
            let mut moved: Walk = Vec::new();
            while let Some((k, delta, from)) = search.via[s] {
                x[k] += delta;
                moved.push((k, delta, from));
                s = from;
                if s == source {
                    break;
                }
            }
            // A walk may step one variable twice: each step alone was within bounds.
            if let Some(&(k, _, from)) = moved.iter().find(|m| !self.within(m.0, x[m.0])) {
                for &(k, delta, _) in &moved {
                    x[k] -= delta;
                }
                banned.push((k, from));
                if banned.len() > 16 {
                    return match reach {
                        Some(_) => Ok(None),
                        None => Err(Stop::GaveUp),
                    };
                }
                continue;
            }
            return Ok(Some((t, moved)));
        }
    }

    /// The number of soft variables (curves with a goal).
    fn soft(&self) -> usize {
        self.goals.iter().filter(|g| g.is_some()).count()
    }

    /// Whether stepping `steps` from `x` keeps every bound and lowers the exact cost.
    fn improves(&self, objective: ObjectiveKind, x: &[i64], steps: &[(usize, i64)]) -> bool {
        self.exact_cost(objective, x, steps)
            .is_some_and(|c| c.sign() == Ordering::Less)
    }

    fn exact_cost(
        &self,
        objective: ObjectiveKind,
        x: &[i64],
        steps: &[(usize, i64)],
    ) -> Option<certificate::Cost> {
        let mut now: HashMap<usize, i64> = HashMap::new();
        let mut total = certificate::Cost::default();
        for &(k, delta) in steps {
            let value = now.entry(k).or_insert(x[k]);
            if !self.within(k, *value + delta) {
                return None;
            }
            if k < self.real {
                let goal = self.goals[k].as_ref().map(|(g, _)| g);
                total = total.add(&certificate::Cost::unit_step(
                    objective, goal, k, *value, delta,
                ));
            }
            *value += delta;
        }
        Some(total)
    }

    /// One search for negative cycles: the cycles of the parent graph when one appears, empty
    /// when there is none (the point is optimal). The search runs on `D` refined at every place
    /// where a walk can turn ("one unit too much" into "too little"): a parity node's slack and
    /// the ground. There a turn remembers the variable it came in by, so that leaving by the
    /// same variable again (the same step twice) is priced at its true cost, the second unit's
    /// (see [`Refined`]); the one walk this prices too high, a variable turning at both ends,
    /// is checked alone first ([`Graph::bounces`]).
    fn negative_cycles(
        &self,
        objective: ObjectiveKind,
        x: &[i64],
        work: &mut usize,
        pricing: Pricing,
    ) -> Vec<Vec<(usize, i64)>> {
        // A variable in no row: its own cycle (not a piece: its curve sets it).
        let loose: Vec<usize> = (0..self.real)
            .filter(|&k| matches!(self.ends[k], Ends::Loose) && !self.is_piece[k])
            .collect();
        if !loose.is_empty() {
            let ranks: Ranks = ranks(&self.goals, objective, x);
            for k in loose {
                for delta in [1, -1] {
                    if self.within(k, x[k] + delta) && ranks.step(k, delta).sign() == Ordering::Less
                    {
                        return vec![vec![(k, delta)]];
                    }
                }
            }
        }
        let refined = Refined::new(self, objective, x, pricing);
        let cycles = negative_cycle_arcs(refined.states, &refined.arcs, work, &self.budget);
        cycles
            .into_iter()
            .map(|c| {
                c.into_iter()
                    .flat_map(|i| refined.arcs[i].steps())
                    .collect()
            })
            .collect()
    }
}

impl Graph {
    /// The improving *bounces*: a variable whose two ends can both turn (a parity node's slack,
    /// or the ground) stepped twice the same way, each slack taking its end's change of 2. The
    /// one closed walk of `D` that the refined graph prices above its cost (two turns by one
    /// variable), so it is checked exactly, one variable at a time.
    /// [`Graph::improves`] for a bounce (`k` twice, then slacks, which cost nothing), without
    /// the big-number deviations: every bound, then `k`'s deviation at `x + 2δ` against at `x`
    /// (exact, [`FastLevel`]), the tie-break (`δ < 0`) when they are equal. Every variable is
    /// tried each round, so this is most of a round's cost otherwise.
    fn bounce_improves(&self, objective: ObjectiveKind, x: &[i64], steps: &[(usize, i64)]) -> bool {
        let mut now: Vec<(usize, i64)> = Vec::with_capacity(steps.len());
        for &(j, d) in steps {
            let value = match now.iter_mut().find(|(i, _)| *i == j) {
                Some((_, v)) => {
                    *v += d;
                    *v
                }
                None => {
                    now.push((j, x[j] + d));
                    x[j] + d
                }
            };
            if !self.within(j, value) {
                return false;
            }
        }
        let (k, delta) = steps[0];
        let Some((goal, goal_f64)) = self.goals[k].as_ref() else {
            return delta < 0;
        };
        let at = |v: i64| FastLevel::new(objective, goal, *goal_f64, v);
        match at(x[k] + 2 * delta).cmp(&at(x[k])) {
            Ordering::Less => true,
            Ordering::Greater => false,
            Ordering::Equal => delta < 0,
        }
    }

    fn bounces(&self, objective: ObjectiveKind, x: &[i64]) -> Vec<Vec<(usize, i64)>> {
        let mut slack_at = vec![None; self.nodes];
        for (k, e) in self.ends.iter().enumerate() {
            if let Ends::Slack(v) = *e {
                slack_at[v] = Some(k);
            }
        }
        let mut found: Vec<Vec<(usize, i64)>> = Vec::new();
        let mut used = vec![false; self.ends.len()];
        for k in 0..self.real {
            let turns: Option<Vec<(usize, i64)>> = match self.ends[k] {
                Ends::One(p, a) => slack_at[p].map(|s| vec![(s, a)]),
                Ends::Two((p, a), (q, b)) => match (slack_at[p], slack_at[q]) {
                    (Some(s), Some(t)) => Some(vec![(s, a), (t, b)]),
                    _ => None,
                },
                _ => None,
            };
            let Some(turns) = turns else { continue };
            for delta in [1, -1] {
                let mut steps = vec![(k, delta), (k, delta)];
                // The slack of a node with coefficient a takes a·δ per unit of k.
                steps.extend(turns.iter().map(|&(s, a)| (s, a * delta)));
                if steps.iter().any(|&(j, _)| used[j]) {
                    continue;
                }
                if self.bounce_improves(objective, x, &steps) {
                    steps.iter().for_each(|&(j, _)| used[j] = true);
                    found.push(steps);
                    break;
                }
            }
        }
        found
    }
}

impl CostedArc for RefinedArc {
    fn from(&self) -> usize {
        self.from as usize
    }
    fn to(&self) -> usize {
        self.to as usize
    }
    fn cost(&self) -> &StepCost {
        &self.cost
    }
}

impl RefinedArc {
    /// An arc from state `from` to `to` taking `steps` (variable, ±1) at `cost`.
    fn new(from: usize, to: usize, cost: StepCost, steps: [Option<(usize, i64)>; 2]) -> RefinedArc {
        let narrow = |s: Option<(usize, i64)>| s.map(|(k, d)| (k as u32, d as i32));
        RefinedArc {
            from: from as u32,
            to: to as u32,
            cost,
            steps: steps.map(narrow),
        }
    }

    /// The unit steps it takes, in order.
    fn steps(&self) -> impl Iterator<Item = (usize, i64)> + '_ {
        self.steps
            .iter()
            .flatten()
            .map(|&(k, d)| (k as usize, i64::from(d)))
    }
}

/// An arc of the refined graph: the unit steps it takes (none, one or two) and their exact
/// cost.
struct RefinedArc {
    from: u32,
    to: u32,
    cost: StepCost,
    steps: [Option<(u32, i32)>; 2],
}

/// `D` refined at its turns. States: those of `D` (the ground's is not used), then per parity
/// node and sign a block of `3d` states (`d` the node's ends) and for the ground one of `3p`
/// (`p` the grounded variables' steps): *arrived by end `i`, turning* (`F`), and two chains
/// over the ends, `P` (ends `0..=j`) and `S` (ends `j..`). An arc into a node's state also has
/// a twin into the turn state of the end it arrives by; a turn by end `i` goes on to `P(i − 1)`
/// and `S(i + 1)`, whose arcs leave by any other end at its first unit's cost, or leaves by end
/// `i` again at its second unit's cost. So every closed walk of `D` is here, priced at most at
/// its true cost (the optimality argument holds), and a walk that steps a variable twice around
/// one turn is priced exactly.
/// How [`Refined`] prices a variable's first unit: at its own cost (a walk that steps the
/// variable twice away from a turn is then priced too low, so a negative cycle may not
/// improve), or, where a second unit exists, at the second's (never lower than the truth, so
/// every negative cycle improves, but a walk stepping it once is priced too high).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pricing {
    Exact,
    Dearer,
}

struct Refined {
    states: usize,
    arcs: Vec<RefinedArc>,
}

/// The arcs of parity node `v`'s turns (its slack `slack` stepped, both signs): from the turn
/// state of each end into the chains of the other sign, out by the same end again at its
/// second unit, and the chains' arcs out by every other end (see [`Refined`]). `turn(v, sign,
/// part, end)` numbers the states; `into` adds an arc into a state of `D` with its twin.
#[allow(clippy::type_complexity)] // the two numbering and arc-adding rules of `Refined::new`
fn parity_turns(
    g: &Graph,
    x: &[i64],
    (v, slack): (usize, usize),
    turn: &dyn Fn(usize, usize, usize, usize) -> usize,
    into: &dyn Fn(&mut Vec<RefinedArc>, usize, usize, usize, i64, i64, Option<(usize, i64)>),
    arcs: &mut Vec<RefinedArc>,
) {
    let d = g.at[v].len();
    for t in 0..2 {
        let tau: i64 = if t == 0 { 1 } else { -1 };
        // Turning (v, τ) into (v, −τ) steps the slack by τ.
        if !g.within(slack, x[slack] + tau) {
            continue;
        }
        // Leaving (v, −τ) by end j: its step and the state it leads to.
        let leave = |j: usize| -> Option<(usize, i64, usize)> {
            let (k, a) = g.at[v][j];
            if k == slack {
                return None;
            }
            let delta = tau * a; // cancels −τ at v
            let to = match g.ends[k] {
                Ends::One(..) => g.ground(),
                Ends::Two((p, _), (q, cq)) if p == v => Graph::state(q, cq * delta),
                Ends::Two((p, cp), _) => Graph::state(p, cp * delta),
                _ => return None,
            };
            Some((k, delta, to))
        };
        for i in 0..d {
            let f = turn(v, t, 0, i);
            let slack_step = Some((slack, tau));
            for (j, part) in [(i.wrapping_sub(1), 1), (i + 1, 2)] {
                if j < d {
                    arcs.push(RefinedArc::new(
                        f,
                        turn(v, t ^ 1, part, j),
                        StepCost::default(),
                        [slack_step, None],
                    ));
                }
            }
            // Out by the end it came in by: the second unit of the same step.
            if let Some((k, delta, to)) = leave(i) {
                if g.within(k, x[k] + 2 * delta) {
                    into(arcs, f, to, k, delta, delta, slack_step);
                }
            }
        }
        // The chains of (v, −τ): states of sign t ^ 1 hold the ends to leave by.
        for j in 0..d {
            let (p, q) = (turn(v, t ^ 1, 1, j), turn(v, t ^ 1, 2, j));
            if j > 0 {
                arcs.push(RefinedArc::new(
                    p,
                    turn(v, t ^ 1, 1, j - 1),
                    StepCost::default(),
                    [None, None],
                ));
            }
            if j + 1 < d {
                arcs.push(RefinedArc::new(
                    q,
                    turn(v, t ^ 1, 2, j + 1),
                    StepCost::default(),
                    [None, None],
                ));
            }
            if let Some((k, delta, to)) = leave(j) {
                if g.within(k, x[k] + delta) {
                    into(arcs, p, to, k, delta, 0, None);
                    into(arcs, q, to, k, delta, 0, None);
                }
            }
        }
    }
}

impl Refined {
    fn new(g: &Graph, objective: ObjectiveKind, x: &[i64], pricing: Pricing) -> Refined {
        let ranks: Ranks<5> = ranks(&g.goals, objective, x);
        let cost = |k: usize, offset: i64, delta: i64| {
            if k < g.real {
                let second =
                    pricing == Pricing::Dearer && offset == 0 && g.within(k, x[k] + 2 * delta);
                if second {
                    ranks.step_from(k, delta, delta)
                } else {
                    ranks.step_from(k, offset, delta)
                }
            } else {
                StepCost::default()
            }
        };
        let mut slack_at = vec![None; g.nodes];
        for (k, e) in g.ends.iter().enumerate() {
            if let Ends::Slack(v) = *e {
                slack_at[v] = Some(k);
            }
        }
        // Block starts: per parity node (both signs), then the ground.
        let mut next = g.states();
        let mut turn_base = vec![usize::MAX; g.nodes];
        for v in 0..g.nodes {
            if slack_at[v].is_some() {
                turn_base[v] = next;
                next += 6 * g.at[v].len();
            }
        }
        let ports: Vec<(usize, i64)> = g.grounded.iter().flat_map(|&k| [(k, 1), (k, -1)]).collect();
        let ground_base = next;
        next += 3 * ports.len();
        let port_of_ground = |k: usize, delta: i64| -> usize {
            let i = g.grounded.binary_search(&k).expect("grounded");
            2 * i + usize::from(delta < 0)
        };
        // Block of node v, sign t (0: +, 1: −), part (0 F, 1 P, 2 S), end i.
        let turn = |v: usize, t: usize, part: usize, i: usize| {
            let d = g.at[v].len();
            turn_base[v] + t * 3 * d + part * d + i
        };
        let ground_turn = |part: usize, p: usize| ground_base + part * ports.len() + p;
        let mut arcs: Vec<RefinedArc> = Vec::new();
        // Arcs into `to` (a state of D) by variable k stepped by delta from `offset`: the plain
        // arc and its twin into the turn, or for the ground only the turn.
        let into = |arcs: &mut Vec<RefinedArc>,
                    from: usize,
                    to: usize,
                    k: usize,
                    delta: i64,
                    offset: i64,
                    first: Option<(usize, i64)>| {
            let c = cost(k, offset, delta);
            let steps = match first {
                Some(f) => [Some(f), Some((k, delta))],
                None => [Some((k, delta)), None],
            };
            if to == g.ground() {
                let p = port_of_ground(k, delta);
                arcs.push(RefinedArc::new(from, ground_turn(0, p), c, steps));
                return;
            }
            let (w, t) = (to / 2, to % 2);
            if slack_at[w].is_some() {
                let i = g.at[w]
                    .iter()
                    .position(|&(j, _)| j == k)
                    .expect("an end at w");
                arcs.push(RefinedArc::new(from, turn(w, t, 0, i), c, steps));
            }
            arcs.push(RefinedArc::new(from, to, c, steps));
        };
        // Plain arcs of D out of every node state (no slack arcs: turns go through F).
        for s in 0..2 * g.nodes {
            g.arcs(s, x, |k, delta, to| {
                if !matches!(g.ends[k], Ends::Slack(_)) {
                    into(&mut arcs, s, to, k, delta, 0, None);
                }
            });
        }
        // Turns at parity nodes.
        for (v, slack) in slack_at.iter().enumerate() {
            if let Some(slack) = *slack {
                parity_turns(g, x, (v, slack), &turn, &into, &mut arcs);
            }
        }
        // Turns at the ground: in by one step, out by any other, or by the same step again.
        for (p, &(k, delta)) in ports.iter().enumerate() {
            let Ends::One(w, b) = g.ends[k] else { continue };
            let out = Graph::state(w, b * delta);
            let f = ground_turn(0, p);
            if p > 0 {
                arcs.push(RefinedArc::new(
                    f,
                    ground_turn(1, p - 1),
                    StepCost::default(),
                    [None, None],
                ));
                arcs.push(RefinedArc::new(
                    ground_turn(1, p),
                    ground_turn(1, p - 1),
                    StepCost::default(),
                    [None, None],
                ));
            }
            if p + 1 < ports.len() {
                arcs.push(RefinedArc::new(
                    f,
                    ground_turn(2, p + 1),
                    StepCost::default(),
                    [None, None],
                ));
                arcs.push(RefinedArc::new(
                    ground_turn(2, p),
                    ground_turn(2, p + 1),
                    StepCost::default(),
                    [None, None],
                ));
            }
            if g.within(k, x[k] + delta) {
                into(&mut arcs, ground_turn(1, p), out, k, delta, 0, None);
                into(&mut arcs, ground_turn(2, p), out, k, delta, 0, None);
            }
            if g.within(k, x[k] + 2 * delta) {
                into(&mut arcs, f, out, k, delta, delta, None);
            }
        }
        Refined { states: next, arcs }
    }
}

/// The method of the module doc; `None` when the block is not of the class.
#[cfg(test)]
pub(crate) fn solve(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Outcome> {
    solve_within(problem, block, objective, Budget::work())
}

/// Whether the block has a point, by step 2 of the module doc alone (walks that carry every
/// imbalance away, no polish): `Feasible(point)`, `Infeasible` (proven), `Unproven` (no verdict
/// within `budget`), `None` when the block is not of the class. The general path asks it
/// instead of a MILP feasibility query on a bidirected block ([`super::general`]): a box
/// that no integer point of the parity rows meets has points of their relaxation, and
/// branch and bound can search for its integer point for seconds.
pub(crate) fn feasibility(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    budget: Budget,
) -> Option<Outcome> {
    let (g, mut x, _) = match first_point(problem, block, objective, budget)? {
        Ok(found) => found,
        Err(verdict) => return Some(verdict),
    };
    g.pieces.iter().for_each(|p| p.fill(&mut x));
    x.truncate(g.real);
    Some(Outcome::Feasible(x))
}

/// The graph, a point meeting every node, and the work spent reaching it.
type FirstPoint = (Graph, Vec<i64>, usize);

/// Steps 1 and 2 of the module doc within `budget`: the graph, a point meeting every node and
/// the work spent, or the verdict without one (`Infeasible`, `Unproven`). `None` when the
/// block is not of the class.
fn first_point(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    budget: Budget,
) -> Option<Result<FirstPoint, Outcome>> {
    let mut g = graph(problem, block, objective)?;
    g.budget = budget;
    let mut x = g.start(problem, block, objective)?;
    let mut work = 0usize;
    Some(match g.feasible(objective, &mut x, &mut work) {
        Ok(()) => Ok((g, x, work)),
        Err(Stop::Infeasible(_)) => Err(Outcome::Infeasible),
        Err(Stop::GaveUp) => Err(Outcome::Unproven),
    })
}

/// Whether the block is of the class of the module doc.
pub(crate) fn in_class(problem: &Problem, block: &Block, objective: ObjectiveKind) -> bool {
    graph(problem, block, objective).is_some()
}

/// [`solve`] within `budget` (arc visits and the clock) instead of [`super::network::WORK`]. Past it, a
/// point already found is handed back as [`Outcome::Feasible`], none as [`Outcome::Unproven`].
pub(crate) fn solve_within(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    budget: Budget,
) -> Option<Outcome> {
    let (g, mut x, mut work) = match first_point(problem, block, objective, budget)? {
        Ok(found) => found,
        Err(verdict) => return Some(verdict),
    };
    g.mend_worst(objective, &mut x, &mut work);
    let fill = |x: &mut Vec<i64>| g.pieces.iter().for_each(|p| p.fill(x));
    fill(&mut x);
    let holds = |x: &[i64]| {
        g.excess(x).iter().all(|&e| e == 0)
            && (0..x.len()).all(|k| g.within(k, x[k]))
            && block.rows.iter().all(|&r| {
                problem.rows[r].holds_with(|v| x[block.variables.binary_search(&v).unwrap_or(0)])
            })
    };
    if !holds(&x) {
        return Some(Outcome::Unproven); // never claim what was not met
    }
    // Each search passes over the refined graph (about ten arcs per variable) a few times;
    // on large blocks the last searches mostly find cycles that do not improve, so their
    // number is bounded like the network's (at least 8, fewer for larger blocks).
    let rounds = (g.budget.limit / (32 * g.ends.len().max(1))).max(8);
    let proven = polish(&g, objective, &mut x, &mut work, rounds);
    fill(&mut x);
    debug_assert!(holds(&x));
    x.truncate(g.real);
    Some(if proven {
        Outcome::Optimal(x)
    } else {
        Outcome::Feasible(x)
    })
}

/// Step 3 of the module doc on a point meeting every row: improving cycles applied until a
/// search under [`Pricing::Exact`] finds none (true: the point is optimal) or the rounds or
/// the budget run out (false). When every cycle of the exact pricing fails to improve (it
/// stepped a variable twice away from a turn), a block of more than [`EXACT_COMFORT`] soft
/// curves, whose point is kept as it is, goes on under [`Pricing::Dearer`], whose cycles all
/// improve, until it finds none; then one more exact search may still prove the point.
fn polish(
    g: &Graph,
    objective: ObjectiveKind,
    x: &mut [i64],
    work: &mut usize,
    rounds: usize,
) -> bool {
    let mut pricing = Pricing::Exact;
    let mut last = std::time::Duration::ZERO;
    // The dearer searches prove nothing and their last ones take longest (their labels grow
    // with the paths): they get at most DEARER_SHARE times the work done before them (work,
    // not time, so that the point is the same on every machine).
    let mut dearer_until: Option<usize> = None;
    for _ in 0..rounds {
        // A round's graph is built whole: one that would end past the deadline is not begun,
        // so the point reaches the checker in time.
        if !g.budget.affords(last) {
            return false;
        }
        if dearer_until.is_some_and(|limit| *work > limit) {
            return false;
        }
        let began = std::time::Instant::now();
        let mut cycles = g.bounces(objective, x);
        if cycles.is_empty() {
            cycles = g.negative_cycles(objective, x, work, pricing);
        }
        last = began.elapsed();
        let found = !cycles.is_empty();
        let mut applied = false;
        for cycle in cycles {
            // As often as it still improves: with goals of hundreds of intervals the walks
            // leave curves many units off along one path, and a search per unit took
            // thousands of rounds (a 3,900-curve grid with goals ×50: 24 s).
            for _ in 0..CYCLE_REPEATS {
                if !g.improves(objective, x, &cycle) {
                    break;
                }
                for &(k, delta) in &cycle {
                    x[k] += delta;
                }
                applied = true;
            }
        }
        if g.budget.spent(*work) {
            return false;
        }
        match (found, applied, pricing) {
            (false, _, Pricing::Exact) => return true,
            (true, true, _) => {}
            // A block this small goes to the general path from here (`super::assign`), which
            // further searches would only delay.
            (true, false, Pricing::Exact) if g.soft() <= EXACT_COMFORT => return false,
            (true, false, Pricing::Exact) => {
                pricing = Pricing::Dearer;
                dearer_until = Some(*work + (*work).max(DEARER_LEAST) * DEARER_SHARE);
            }
            (_, _, Pricing::Dearer) => {
                // Nothing more under the dearer pricing; a last exact search may prove it.
                return g.budget.affords(last)
                    && g.bounces(objective, x).is_empty()
                    && g.negative_cycles(objective, x, work, Pricing::Exact)
                        .is_empty()
                    && !g.budget.spent(*work);
            }
        }
    }
    false
}

/// The box of [`super::proximity`] around `x` (values in block order, a point of the block):
/// per block variable the least and largest value it takes at any point whose curves are
/// within `reach` of `x`'s in the graph's formulation, clamped to its bounds. A curve and any
/// edge of the graph get `x ± reach`. A piece that [`Pieces`] makes loose follows from its
/// curve ([`Pieces::fill`], the tie-break's choice), so it gets the range of its fills over
/// its curve's counts within reach. `None` when the block is not of the class.
pub(crate) fn proximity_box(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    x: &[i64],
    reach: i64,
) -> Option<Vec<(i64, i64)>> {
    let g = graph(problem, block, objective)?;
    let mut boxes: Vec<(i64, i64)> = (0..g.real)
        .map(|k| {
            let (lo, hi) = (g.lo[k], g.hi[k]);
            (
                lo.max(x[k].saturating_sub(reach)),
                hi.min(x[k].saturating_add(reach)),
            )
        })
        .collect();
    for pieces in &g.pieces {
        let c = pieces.curve;
        let members: Vec<usize> = pieces
            .rows
            .iter()
            .flat_map(|(a, b)| a.iter().chain(b).map(|p| p.0))
            .collect();
        let mut range: Option<Vec<(i64, i64)>> = None;
        let least = 2 * pieces.min_half();
        for v in x[c].saturating_sub(reach)..=x[c].saturating_add(reach) {
            if v < least || v % 2 != 0 || !g.within(c, v) {
                continue;
            }
            let mut y = x.to_vec();
            y[c] = v;
            pieces.fill(&mut y);
            let r = range.get_or_insert_with(|| members.iter().map(|&k| (y[k], y[k])).collect());
            for (slot, &k) in r.iter_mut().zip(&members) {
                *slot = (slot.0.min(y[k]), slot.1.max(y[k]));
            }
        }
        for (&k, &(a, b)) in members.iter().zip(range.iter().flatten()) {
            boxes[k] = (a.max(g.lo[k]), b.min(g.hi[k]));
        }
    }
    Some(boxes)
}

/// When the walks of step 2 prove the block infeasible: the rows of what the failed search
/// reached, which have no common point with the bounds of their variables (the argument of
/// [`Graph::feasible`] holds for them alone). Small, so an explanation can start from it.
pub(crate) fn infeasible_core(problem: &Problem, block: &Block) -> Option<Vec<usize>> {
    let objective = ObjectiveKind::Relative;
    let g = graph(problem, block, objective)?;
    let mut x = g.start(problem, block, objective)?;
    match g.feasible(objective, &mut x, &mut 0) {
        Err(Stop::Infeasible(nodes)) => {
            let mut rows: Vec<usize> = nodes.iter().flat_map(|&v| g.rows[v].clone()).collect();
            rows.sort_unstable();
            rows.dedup();
            Some(rows)
        }
        _ => None,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::intervals::dispatch::tests::{brute_force_point, random_var};
    use crate::intervals::problem::{Origin, Row, VarId};
    use crate::intervals::testing::Rng;
    use crate::model::SurfaceId;

    /// A random block of surface rows: maps (`a − b = 0`, coefficients ±1 at random), paved
    /// cells (parity, "at least 4", and for some a loop of at least 3) and triangles (parity and
    /// the three inequalities), each curve in one or two of them.
    fn random_surfaces(rng: &mut Rng) -> Problem {
        const GOALS: [&str; 9] = ["1", "1.5", "2", "2.5", "3", "3.3", "4", "0.5", "5"];
        let mut p = Problem::default();
        let count = rng.range(2, 6) as usize;
        let vars: Vec<VarId> = (0..count)
            .map(|_| random_var(&mut p, rng, (0, 1), (4, 6), Some((1, 4)), &GOALS))
            .collect();
        let kinds = rng.range(1, 3) as usize;
        // Each variable joins one or two distinct surfaces.
        let mut members: Vec<Vec<VarId>> = vec![Vec::new(); kinds];
        for &v in &vars {
            let a = rng.range(0, kinds as u64 - 1) as usize;
            members[a].push(v);
            if kinds > 1 && rng.range(0, 2) > 0 {
                let b = (a + 1 + rng.range(0, kinds as u64 - 2) as usize) % kinds;
                members[b].push(v);
            }
        }
        let origin = |cause: Cause| Origin::new(cause, Vec::new());
        for (s, m) in members.into_iter().enumerate() {
            let surface = SurfaceId(s);
            let ones: Vec<(i64, VarId)> = m.iter().map(|&v| (1, v)).collect();
            match rng.range(0, 2) {
                0 => {
                    let terms: Vec<(i64, VarId)> = m
                        .iter()
                        .map(|&v| (if rng.range(0, 1) == 0 { 1 } else { -1 }, v))
                        .collect();
                    let cause = Cause::MapOpposite {
                        surface,
                        sides: (0, 2),
                    };
                    let constant = rng.range(0, 3) as i64 - 1;
                    p.rows
                        .push(Row::new(terms, RowRelation::Eq, constant, origin(cause)));
                }
                1 => {
                    p.rows.push(Row::new(
                        ones.clone(),
                        RowRelation::Even,
                        0,
                        origin(Cause::PaveParity { surface }),
                    ));
                    if rng.range(0, 1) == 0 || m.len() < 2 {
                        p.rows.push(Row::new(
                            ones,
                            RowRelation::Ge,
                            4,
                            origin(Cause::PaveDiskMinimum { surface }),
                        ));
                    } else {
                        // Two loops: the first curve alone, the rest.
                        for (index, part) in [&ones[..1], &ones[1..]].into_iter().enumerate() {
                            p.rows.push(Row::new(
                                part.to_vec(),
                                RowRelation::Ge,
                                3,
                                origin(Cause::PaveLoopMinimum { surface, index }),
                            ));
                        }
                    }
                }
                _ if m.len() >= 3 => {
                    p.rows.push(Row::new(
                        ones,
                        RowRelation::Even,
                        0,
                        origin(Cause::TriangleParity { surface }),
                    ));
                    // Sides: the first curve, the second, the rest.
                    let side_of = |i: usize| i.min(2);
                    for side in 0..3 {
                        let terms = m
                            .iter()
                            .enumerate()
                            .map(|(i, &v)| (if side_of(i) == side { 1 } else { -1 }, v));
                        p.rows.push(Row::new(
                            terms,
                            RowRelation::Le,
                            -2,
                            origin(Cause::TriangleInequality { surface, side }),
                        ));
                    }
                }
                _ => p.rows.push(Row::new(
                    ones,
                    RowRelation::Even,
                    1,
                    origin(Cause::PaveParity { surface }),
                )),
            }
        }
        p
    }

    /// The first `cases` draws of [`random_surfaces`] from `seed` that make one block and no
    /// failing constant row, each with its draw's number.
    pub(crate) fn random_blocks(seed: u64, cases: usize) -> Vec<(usize, Problem, Block)> {
        let mut rng = Rng::new(seed);
        (0..cases)
            .filter_map(|case| {
                let p = random_surfaces(&mut rng);
                let mut blocks = p.blocks();
                (blocks.len() == 1 && p.failing_constant_rows().is_empty())
                    .then(|| (case, p, blocks.remove(0)))
            })
            .collect()
    }

    /// Every claim checked against brute force: a proven optimum is the optimum (vector and
    /// tie-break), a point that is not proven meets every row, "infeasible" is, and so are the
    /// rows of its core on their own.
    #[test]
    fn bidirected_claims_hold_against_brute_force() {
        let (mut optimal, mut feasible, mut infeasible) = (0, 0, 0);
        for (case, p, block) in random_blocks(0xb1d, 2500) {
            let block = &block;
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let Some(outcome) = solve(&p, block, objective) else {
                    continue;
                };
                let expected = brute_force_point(&p, objective).map(|(_, x)| x);
                match outcome {
                    Outcome::Optimal(x) => {
                        optimal += 1;
                        assert_eq!(Some(x), expected, "case {case} {objective:?}: {p:#?}");
                    }
                    Outcome::Feasible(x) => {
                        feasible += 1;
                        assert!(p.is_satisfied_by(&x), "case {case}: {x:?} {p:#?}");
                        assert!(expected.is_some());
                    }
                    Outcome::Infeasible => {
                        infeasible += 1;
                        assert_eq!(expected, None, "case {case} {objective:?}: {p:#?}");
                        let core = infeasible_core(&p, block).expect("a core");
                        let only = Problem {
                            variables: p.variables.clone(),
                            rows: core.iter().map(|&r| p.rows[r].clone()).collect(),
                        };
                        assert_eq!(brute_force_point(&only, objective), None, "case {case}");
                    }
                    Outcome::Unproven => {}
                }
            }
        }
        assert!(
            optimal >= 1000 && feasible >= 50 && infeasible >= 100,
            "{optimal} optimal, {feasible} feasible, {infeasible} infeasible"
        );
    }
    /// Past its deadline the method proves nothing it has not proven: no optimum is claimed,
    /// and a point it hands back (the walks' point, when the start needed none) meets every row.
    #[test]
    fn past_its_deadline_it_keeps_its_point_and_claims_no_optimum() {
        let spent = Budget {
            limit: super::super::network::WORK,
            deadline: Some(std::time::Instant::now()),
        };
        let (mut kept, mut claimed_before) = (0, 0);
        for (case, p, block) in random_blocks(0xdead, 1500) {
            let block = &block;
            let objective = ObjectiveKind::Relative;
            if let Some(Outcome::Optimal(_)) = solve(&p, block, objective) {
                claimed_before += 1;
            }
            match solve_within(&p, block, objective, spent) {
                Some(Outcome::Optimal(x)) => panic!("case {case}: optimum {x:?} claimed late"),
                Some(Outcome::Feasible(x)) => {
                    kept += 1;
                    assert!(p.is_satisfied_by(&x), "case {case}: {x:?} {p:#?}");
                }
                Some(Outcome::Infeasible) => {
                    assert_eq!(brute_force_point(&p, objective), None, "case {case}");
                }
                Some(Outcome::Unproven) | None => {}
            }
        }
        assert!(
            kept >= 50 && claimed_before >= 100,
            "{kept} kept, {claimed_before} optimal in time"
        );
    }
}
