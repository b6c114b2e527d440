//! The exact method for a *network block*: every row an equality with coefficients ±1, every
//! variable in at most two rows, and the rows signable into a circulation (maps of any shape,
//! split sides, pieces of curves at mesh-node corners, hard curves as bounds).
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `None` when the block is not
//! a network, else an [`Outcome`]: `Infeasible` (proven: no flow meets the bounds),
//! `Optimal(values)` in `block.variables` order, the optimum of `docs/solver.md` (sorted
//! deviation vector, then the smallest values in variable order), or `Unproven` past the work
//! bound.
//!
//! # The method
//! The rows are nodes (with one ground node for curves in a single row), the variables arcs,
//! and the order of `docs/solver.md` is one separable convex cost (see
//! [`super::certificate`]). So:
//! 1. **Start.** Every soft curve at its own best count, every other variable at its lower
//!    bound: each arc is at its own minimum, so every residual arc costs at least 0.
//! 2. **Feasible first: successive shortest paths** carry the rows' imbalances from where
//!    there is too much to where there is too little, one unit at a time along a cheapest
//!    path (Dijkstra with potentials) under a floating-point stand-in for the ranked cost
//!    (`exp(K·dev)`, steep enough that a larger deviation outweighs many smaller ones). When a
//!    row cannot be balanced, no point exists: the search is a max-flow, and what it cannot
//!    reach is a cut that no flow crosses (the proof of infeasibility).
//! 3. **Exact polish: negative cycles.** With the exact cost (a count per deviation level,
//!    then a step per variable, compared from the highest level down), a point is optimal
//!    exactly when its residual graph has no negative cycle. A queue-based Bellman–Ford finds
//!    one if there is one (a cycle in its parent graph is negative); its unit steps are
//!    applied and the search repeats. The stand-in of step 2 makes the start nearly optimal,
//!    so few cycles remain; the last search, which finds none, is the proof.
//!
//! A block that is still improving after its share of [`WORK`] in cycles is handed back as
//! [`Outcome::Unproven`], with no point: nothing unproven is presented as the optimum, and the
//! other methods (the relaxation, the general path) still run.

use crate::intervals::objective::{FastLevel, ObjectiveKind};
use crate::intervals::problem::{network_incidence, network_signs, Block, Problem};
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// A bound on the work of one block, in arc visits: each shortest path and each cycle search
/// visits every arc about once, so the method gives up (and the block goes on to the other
/// methods, as before it existed) past about this many. Measured on brick walls of mapped
/// cells (`BENCHMARKS.md`): a block of about 670,000 arcs stays within it (57.7 s).
pub(crate) const WORK: usize = 400_000_000;

/// What a method may spend on one block: [`WORK`] (or a share of it) in arc visits, and the
/// interval stage's deadline if it has one. Past either, the method stops and claims only what
/// it has proven (a point found so far is kept, never presented as the optimum).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Budget {
    pub limit: usize,
    pub deadline: Option<std::time::Instant>,
}

impl Budget {
    /// [`WORK`] and no deadline.
    pub(crate) fn work() -> Budget {
        Budget {
            limit: WORK,
            deadline: None,
        }
    }

    /// Whether a step that took `last` the time before still ends before the deadline (the
    /// steps that cannot be interrupted: a search's set-up, say).
    pub(crate) fn affords(&self, last: std::time::Duration) -> bool {
        self.deadline
            .is_none_or(|d| std::time::Instant::now() + last < d)
    }

    /// Whether `work` arc visits, or the clock, are past the budget.
    pub(crate) fn spent(&self, work: usize) -> bool {
        work > self.limit
            || self
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
    }
}

/// How many negative cycles the exact polish may cancel for a block of `arcs` arcs.
fn polish_rounds(arcs: usize) -> usize {
    (WORK / arcs.max(1) / 8).max(50)
}

/// Steepness of the floating-point stand-in `exp(K·dev)`: a step to a deviation larger by
/// 0.01 weighs e² ≈ 7 times more, so the shortest paths already come close to the
/// lexicographic order and few exact cycles are left to cancel (on the 100k brick wall, K = 30
/// left 75 searches and 16.9 s, K = 200 about 2 s in all).
const STEEPNESS: f64 = 200.0;

/// Deviations above this are all one to the stand-in (`exp(200 · 3.4) ≈ 10²⁹⁵` stays finite,
/// with room for sums); only the start's quality depends on it, never the answer.
const MAX_DEVIATION: f64 = 3.4;

/// What [`solve`] returns for a network block.
pub(crate) enum Outcome {
    /// No integer point: no flow meets the bounds.
    Infeasible,
    /// The exact optimum, proven by the last cycle search.
    Optimal(Vec<i64>),
    /// The work bound ran out: nothing is claimed (the caller tries other methods).
    Unproven,
}

/// An arc of the network: variable `var` flowing from row node `tail` to row node `head`.
#[derive(Clone, Copy)]
struct Arc {
    tail: usize,
    head: usize,
}

/// The block as a network: per variable its arc, per node its demand (inflow − outflow).
struct Net {
    nodes: usize,
    arcs: Vec<Arc>,
    demand: Vec<i64>,
    lo: Vec<i64>,
    hi: Vec<i64>,
    /// Per variable: exact goal, its float and the variable's global index (tie-break order).
    goals: Vec<Option<(num_rational::BigRational, f64)>>,
    /// Arcs out of and into each node.
    out_of: Vec<Vec<usize>>,
    into: Vec<Vec<usize>>,
}

/// Bounds beyond this are treated as unbounded (no count meshc accepts comes near).
pub(crate) const CAP: i64 = i64::MAX / 8;

fn network(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Net> {
    let n = block.variables.len();
    let rows = block.rows.len();
    let incidence = network_incidence(problem, block)?;
    let sign = network_signs(rows, &incidence)?;
    let ground = rows;
    let nodes = rows + 1;
    // Signed row r: Σ s·c·x = s·k. An arc enters the row where its signed coefficient is +1
    // and leaves the one where it is −1, so each row reads inflow − outflow = s·k.
    let mut demand = vec![0i64; nodes];
    for (node, &r) in block.rows.iter().enumerate() {
        demand[node] = sign[node] * problem.rows[r].constant;
    }
    demand[ground] = -demand[..rows].iter().sum::<i64>();
    let mut arcs = Vec::with_capacity(n);
    for inc in &incidence {
        let arc = match inc[..] {
            [] => Arc {
                tail: ground,
                head: ground,
            },
            [(a, ca)] => {
                if sign[a] * ca > 0 {
                    Arc {
                        tail: ground,
                        head: a,
                    }
                } else {
                    Arc {
                        tail: a,
                        head: ground,
                    }
                }
            }
            [(a, ca), (b, _)] => {
                if sign[a] * ca > 0 {
                    Arc { tail: b, head: a }
                } else {
                    Arc { tail: a, head: b }
                }
            }
            _ => unreachable!("at most two rows"),
        };
        arcs.push(arc);
    }
    let mut lo = Vec::with_capacity(n);
    let mut hi = Vec::with_capacity(n);
    let mut goals = Vec::with_capacity(n);
    for &id in &block.variables {
        let var = problem.variable(id);
        let (a, b) = var.range();
        // The ratio is infinite at every count below 1, so its ranked cost is convex only
        // from 1 up: a soft curve that may go lower is outside the method's argument.
        if objective == ObjectiveKind::Ratio && var.goal.is_some() && a < 1 {
            return None;
        }
        lo.push(a.max(-CAP));
        hi.push(b.min(CAP));
        goals.push(var.goal.as_ref().map(|g| (g.exact.clone(), g.value)));
    }
    let mut out_of = vec![Vec::new(); nodes];
    let mut into = vec![Vec::new(); nodes];
    for (k, a) in arcs.iter().enumerate() {
        if a.tail != a.head {
            out_of[a.tail].push(k);
            into[a.head].push(k);
        }
    }
    Some(Net {
        nodes,
        arcs,
        demand,
        lo,
        hi,
        goals,
        out_of,
        into,
    })
}

impl Net {
    /// The stand-in cost of variable `k` at count `x`.
    fn approx(&self, objective: ObjectiveKind, k: usize, x: i64) -> f64 {
        stand_in(
            objective,
            self.goals[k].as_ref().map(|g| g.1),
            self.lo[k],
            x,
        )
    }

    /// Inflow − outflow at every node for values `x`.
    fn balance(&self, x: &[i64]) -> Vec<i64> {
        let mut b = vec![0i64; self.nodes];
        for (k, a) in self.arcs.iter().enumerate() {
            if a.tail != a.head {
                b[a.head] += x[k];
                b[a.tail] -= x[k];
            }
        }
        b
    }

    /// Step 2: successive shortest paths from the start to a point meeting every row.
    /// [`Stop::Infeasible`] when a row cannot be balanced (no point exists), [`Stop::GaveUp`]
    /// past the work bound.
    fn feasible(&self, objective: ObjectiveKind, x: &mut [i64]) -> Result<(), Stop> {
        let nodes = self.nodes;
        // excess[v] > 0: the row receives too much and must send it on.
        let balance = self.balance(x);
        let mut excess: Vec<i64> = (0..nodes).map(|v| balance[v] - self.demand[v]).collect();
        // Potentials keep every residual arc's reduced cost at least 0 ([`Walks`]).
        let mut walks: Walks<(usize, i64)> = Walks::new(nodes);
        let mut work = 0usize;
        let sources: Vec<usize> = (0..nodes).filter(|&v| excess[v] > 0).collect();
        for source in sources {
            while excess[source] > 0 {
                // Residual arcs out of u: an arc leaving u stepped up, an arc entering u
                // stepped down.
                let arcs = |u: usize, relax: &mut dyn FnMut(usize, f64, (usize, i64))| {
                    work += self.out_of[u].len() + self.into[u].len() + 1;
                    let ways = self.out_of[u].iter().map(|&k| (k, 1, self.arcs[k].head));
                    let back = self.into[u].iter().map(|&k| (k, -1, self.arcs[k].tail));
                    for (k, delta, to) in ways.chain(back) {
                        let next = x[k] + delta;
                        if next < self.lo[k] || next > self.hi[k] {
                            continue;
                        }
                        let step =
                            self.approx(objective, k, next) - self.approx(objective, k, x[k]);
                        relax(to, step, (k, delta));
                    }
                };
                // Nothing with a deficit can be reached: what the search reached receives more
                // than it may and no residual arc leaves it, a cut no point can cross.
                let Reached::Taker(t) = walks.search(source, None, true, |u| excess[u] < 0, arcs)
                else {
                    return Err(Stop::Infeasible);
                };
                // Walk back from t, stepping each variable on the path.
                let mut v = t;
                while let Some((k, delta)) = walks.via[v] {
                    x[k] += delta;
                    let a = self.arcs[k];
                    v = if delta > 0 { a.tail } else { a.head };
                }
                excess[v] -= 1;
                excess[t] += 1;
                if work > WORK {
                    return Err(Stop::GaveUp);
                }
            }
        }
        debug_assert!(excess.iter().all(|&e| e == 0), "every excess was sent on");
        Ok(())
    }
}

/// The scratch of successive shortest-path searches from one unit of imbalance to the nearest
/// state that takes it (Dijkstra), kept across units: the potentials carry over (Johnson:
/// after a search that reached `t`, `π += min(d, d_t)` changes only the states it settled, up
/// to a constant shared by all, which cancels in every reduced cost, so each search costs only
/// what it visits), the rest is reset over the states the last search touched. `L` labels the
/// arc a state was reached by. Used by the walks of this module and of `bidirected`.
pub(crate) struct Walks<L> {
    pub(crate) potential: Vec<f64>,
    dist: Vec<f64>,
    pub(crate) via: Vec<Option<L>>,
    done: Vec<bool>,
    touched: Vec<usize>,
    /// The states the last search settled, in order.
    pub(crate) settled: Vec<usize>,
}

/// How a search of [`Walks`] ended.
pub(crate) enum Reached {
    /// This state takes the unit.
    Taker(usize),
    /// `reach` states were settled first.
    OutOfReach,
    /// Every state the search could reach was settled: none takes the unit.
    Nothing,
}

impl<L: Copy> Walks<L> {
    pub(crate) fn new(states: usize) -> Walks<L> {
        Walks {
            potential: vec![0.0; states],
            dist: vec![f64::INFINITY; states],
            via: vec![None; states],
            done: vec![false; states],
            touched: Vec::new(),
            settled: Vec::new(),
        }
    }

    /// One search from `source` to the nearest state (other than `source`) that `takes`,
    /// settling at most `reach` states. `arcs(u, relax)` offers every residual arc out of `u`
    /// as `relax(to, cost, label)`. With `potentials`, `cost` is the step's stand-in cost,
    /// made a reduced cost by the potentials; without, every step costs 1 (the fewest steps)
    /// and the potentials are left alone.
    pub(crate) fn search(
        &mut self,
        source: usize,
        reach: Option<usize>,
        potentials: bool,
        takes: impl Fn(usize) -> bool,
        mut arcs: impl FnMut(usize, &mut dyn FnMut(usize, f64, L)),
    ) -> Reached {
        for &s in &self.touched {
            self.dist[s] = f64::INFINITY;
            self.via[s] = None;
            self.done[s] = false;
        }
        self.touched.clear();
        self.settled.clear();
        let Walks {
            potential,
            dist,
            via,
            done,
            touched,
            settled,
        } = self;
        let mut heap = BinaryHeap::new();
        dist[source] = 0.0;
        touched.push(source);
        heap.push(Reverse((Ordered(0.0), source)));
        while let Some(Reverse((Ordered(d), u))) = heap.pop() {
            if done[u] || d > dist[u] {
                continue;
            }
            if reach.is_some_and(|r| settled.len() >= r) {
                return Reached::OutOfReach;
            }
            done[u] = true;
            settled.push(u);
            if u != source && takes(u) {
                if potentials {
                    let reached = dist[u];
                    for &s in settled.iter() {
                        potential[s] =
                            (potential[s] + (dist[s] - reached)).clamp(-f64::MAX, f64::MAX);
                    }
                }
                return Reached::Taker(u);
            }
            let mut relax = |to: usize, cost: f64, label: L| {
                if done[to] {
                    return;
                }
                // `max` also maps a NaN from overflowing potentials to 0, and the sum is kept
                // finite: whether a state is reached never depends on the floats.
                let reduced = if potentials {
                    (cost + potential[u] - potential[to]).max(0.0)
                } else {
                    1.0
                };
                let candidate = (d + reduced).min(f64::MAX);
                if candidate < dist[to] {
                    if dist[to] == f64::INFINITY {
                        touched.push(to);
                    }
                    dist[to] = candidate;
                    via[to] = Some(label);
                    heap.push(Reverse((Ordered(candidate), to)));
                }
            };
            arcs(u, &mut relax);
        }
        Reached::Nothing
    }
}

/// The floating-point stand-in for the ranked cost of a variable with goal `goal` (`None`:
/// hard or don't-care) and lower bound `lo` at count `x`.
pub(crate) fn stand_in(objective: ObjectiveKind, goal: Option<f64>, lo: i64, x: i64) -> f64 {
    let Some(g) = goal else {
        // Don't-care and hard variables: only the tie-break pulls them down.
        return 1e-9 * (x - lo) as f64;
    };
    let xf = x as f64;
    let dev = match objective {
        ObjectiveKind::Relative => (xf - g).abs() / g,
        ObjectiveKind::Ratio if x <= 0 => 1e3,
        ObjectiveKind::Ratio => (xf / g).max(g / xf) - 1.0,
    };
    (STEEPNESS * dev.min(MAX_DEVIATION)).exp()
}

/// Why the shortest paths stopped before every row was balanced.
enum Stop {
    Infeasible,
    GaveUp,
}

/// An f64 with a total order, for the heap.
#[derive(Clone, Copy, PartialEq)]
pub(crate) struct Ordered(pub f64);
impl Eq for Ordered {}
impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// An exact cost: a count per deviation level (by rank, highest first) and a net step per
/// variable (lowest index first), both sorted and without zeros.
#[derive(Clone, Default, PartialEq, Eq, Debug)]
pub(crate) struct Cost {
    pub levels: Vec<(u32, i32)>,
    pub steps: Vec<(u32, i32)>,
}

/// The exact cost of one residual arc, inline: a unit step of one variable moves it between
/// two levels, so at most two level entries and one step (the same order as [`Cost`]; an
/// added variable's step costs nothing). The searches hold millions of these; a [`Cost`]
/// would be two heap lists each.
#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
pub(crate) struct StepCost {
    levels: [(u32, i32); 2],
    steps: [(u32, i32); 1],
    lens: [u8; 2],
}

impl StepCost {
    fn levels(&self) -> &[(u32, i32)] {
        &self.levels[..usize::from(self.lens[0])]
    }

    fn steps(&self) -> &[(u32, i32)] {
        &self.steps[..usize::from(self.lens[1])]
    }

    /// Variable `k` stepped by `delta` from rank `now` to rank `then` (`None`: no goal).
    fn unit(k: usize, delta: i64, ranks: Option<(u32, u32)>) -> StepCost {
        let mut cost = StepCost {
            steps: [(k as u32, delta as i32)],
            lens: [0, 1],
            ..StepCost::default()
        };
        if let Some((now, then)) = ranks.filter(|(now, then)| now != then) {
            cost.levels = if then > now {
                [(then, 1), (now, -1)]
            } else {
                [(now, -1), (then, 1)]
            };
            cost.lens[0] = 2;
        }
        cost
    }

    pub(crate) fn sign(&self) -> Ordering {
        if let Some(&(_, n)) = self.levels().first() {
            return n.cmp(&0);
        }
        self.steps()
            .first()
            .map_or(Ordering::Equal, |&(_, n)| n.cmp(&0))
    }
}

/// Merge two sorted sparse vectors, adding counts; `desc` for levels (highest rank first).
pub(crate) fn merge(a: &[(u32, i32)], b: &[(u32, i32)], desc: bool) -> Vec<(u32, i32)> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    merge_into(a, b, desc, &mut out);
    out
}

/// [`merge`] into `out` (cleared first), reusing its allocation.
fn merge_into(a: &[(u32, i32)], b: &[(u32, i32)], desc: bool, out: &mut Vec<(u32, i32)>) {
    out.clear();
    out.reserve(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    let before = |p: u32, q: u32| if desc { p > q } else { p < q };
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && before(a[i].0, b[j].0)) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || before(b[j].0, a[i].0) {
            out.push(b[j]);
            j += 1;
        } else {
            let n = a[i].1 + b[j].1;
            if n != 0 {
                out.push((a[i].0, n));
            }
            i += 1;
            j += 1;
        }
    }
}

/// The sign of `a + c − b` at the first key (in order: descending when `desc`) where it is not
/// zero; all three sorted by key in that order, without zeros.
pub(crate) fn first_difference(
    a: &[(u32, i32)],
    c: &[(u32, i32)],
    b: &[(u32, i32)],
    desc: bool,
) -> Ordering {
    let (mut i, mut j, mut k) = (0, 0, 0);
    let first = |p: u32, q: u32| if desc { p.max(q) } else { p.min(q) };
    loop {
        let mut key: Option<u32> = None;
        for head in [a.get(i), c.get(j), b.get(k)].into_iter().flatten() {
            key = Some(key.map_or(head.0, |q| first(q, head.0)));
        }
        let Some(key) = key else {
            return Ordering::Equal;
        };
        let mut net = 0i64;
        if a.get(i).is_some_and(|e| e.0 == key) {
            net += i64::from(a[i].1);
            i += 1;
        }
        if c.get(j).is_some_and(|e| e.0 == key) {
            net += i64::from(c[j].1);
            j += 1;
        }
        if b.get(k).is_some_and(|e| e.0 == key) {
            net -= i64::from(b[k].1);
            k += 1;
        }
        if net != 0 {
            return net.cmp(&0);
        }
    }
}

impl Cost {
    pub(crate) fn add(&self, step: &StepCost) -> Cost {
        Cost {
            levels: merge(&self.levels, step.levels(), true),
            steps: merge(&self.steps, step.steps(), false),
        }
    }

    /// `self + step`, written into `out`'s lists: the searches replace millions of labels, and
    /// a fresh pair of lists each was a tenth of their time in the allocator.
    /// How many entries the label holds (what [`negative_cycle_arcs`] counts).
    fn entries(&self) -> usize {
        self.levels.len() + self.steps.len()
    }

    fn add_into(&self, step: &StepCost, out: &mut Cost) {
        merge_into(&self.levels, step.levels(), true, &mut out.levels);
        merge_into(&self.steps, step.steps(), false, &mut out.steps);
    }

    /// `self + step < other` in the order of `docs/solver.md`, without building the sum: the
    /// first key (highest level, then lowest variable) where the three do not cancel decides.
    pub(crate) fn sum_less(&self, step: &StepCost, other: &Cost) -> bool {
        match first_difference(&self.levels, step.levels(), &other.levels, true) {
            Ordering::Equal => {
                first_difference(&self.steps, step.steps(), &other.steps, false) == Ordering::Less
            }
            o => o == Ordering::Less,
        }
    }
}

/// The deviation levels every variable can reach in `W / 2` steps from `x`, ranked (`W` odd:
/// 3 for one step each way, 5 for two).
pub(crate) struct Ranks<const W: usize = 3> {
    /// Per variable: the ranks of its deviation at x − W/2 ..= x + W/2 (`None` without a goal).
    pub at: Vec<Option<[u32; W]>>,
}

impl<const W: usize> Ranks<W> {
    /// The exact cost of stepping variable `k` by `delta` (±1) from the point ranked.
    pub(crate) fn step(&self, k: usize, delta: i64) -> StepCost {
        self.step_from(k, 0, delta)
    }

    /// The exact cost of stepping variable `k` by `delta` (±1) from `offset` away from the
    /// point ranked (`|offset + delta| ≤ W / 2`).
    pub(crate) fn step_from(&self, k: usize, offset: i64, delta: i64) -> StepCost {
        let c = (W / 2) as i64;
        let ranks = self.at[k]
            .as_ref()
            .map(|r| (r[(c + offset) as usize], r[(c + offset + delta) as usize]));
        StepCost::unit(k, delta, ranks)
    }
}

/// The goals of a block's variables: exact, and as a float.
pub(crate) type Goals = [Option<(num_rational::BigRational, f64)>];

pub(crate) fn ranks<const W: usize>(
    goals: &Goals,
    objective: ObjectiveKind,
    x: &[i64],
) -> Ranks<W> {
    let mut all: Vec<(FastLevel<'_>, usize, usize)> = Vec::new();
    let half = (W / 2) as i64;
    for (k, g) in goals.iter().enumerate() {
        if let Some((goal, value)) = g {
            for d in 0..W {
                all.push((
                    FastLevel::new(objective, goal, *value, x[k] + d as i64 - half),
                    k,
                    d,
                ));
            }
        }
    }
    all.sort_by(|a, b| a.0.cmp(&b.0));
    let mut at: Vec<Option<[u32; W]>> = goals.iter().map(|g| g.as_ref().map(|_| [0; W])).collect();
    let mut rank = 0u32;
    for i in 0..all.len() {
        if i > 0 && all[i].0 != all[i - 1].0 {
            rank += 1;
        }
        let (_, k, d) = &all[i];
        if let Some(r) = at[*k].as_mut() {
            r[*d] = rank;
        }
    }
    Ranks { at }
}

/// A residual arc of the polish: variable `var` stepped by `delta`, from node `from` to `to`.
struct Step {
    var: usize,
    delta: i64,
    from: usize,
    to: usize,
    cost: StepCost,
}

/// One search for negative cycles: every cycle of the parent graph when one appears (they
/// share no variable), empty when there is none (the point is optimal).
fn negative_cycles(net: &Net, objective: ObjectiveKind, x: &[i64]) -> Vec<Vec<(usize, i64)>> {
    let ranks: Ranks = ranks(&net.goals, objective, x);
    let mut steps = Vec::with_capacity(2 * net.arcs.len());
    for (k, a) in net.arcs.iter().enumerate() {
        for delta in [-1i64, 1] {
            let next = x[k] + delta;
            if next < net.lo[k] || next > net.hi[k] {
                continue;
            }
            let cost = ranks.step(k, delta);
            if a.tail == a.head {
                // A variable in no row (or whose two rows are the ground): a one-step cycle.
                if cost.sign() == Ordering::Less {
                    return vec![vec![(k, delta)]];
                }
                continue;
            }
            let (from, to) = if delta > 0 {
                (a.tail, a.head)
            } else {
                (a.head, a.tail)
            };
            steps.push(Step {
                var: k,
                delta,
                from,
                to,
                cost,
            });
        }
    }
    let cycles = negative_cycle_arcs(
        net.nodes,
        &steps,
        &mut 0,
        &Budget {
            limit: usize::MAX,
            deadline: None,
        },
    );
    cycles
        .into_iter()
        .map(|c| {
            c.into_iter()
                .map(|s| (steps[s].var, steps[s].delta))
                .collect()
        })
        .collect()
}

impl CostedArc for Step {
    fn from(&self) -> usize {
        self.from
    }
    fn to(&self) -> usize {
        self.to
    }
    fn cost(&self) -> &StepCost {
        &self.cost
    }
}

/// An arc of a residual graph with its exact cost, for [`negative_cycle_arcs`].
pub(crate) trait CostedArc {
    fn from(&self) -> usize;
    fn to(&self) -> usize;
    fn cost(&self) -> &StepCost;
}

/// How many label entries (a rank's count or a step, 8 bytes each) [`negative_cycle_arcs`]
/// may hold per arc of its graph, beside [`LABEL_ENTRIES_LEAST`]. A label is the exact cost of
/// a path, so it grows with the path: on a pave-only strip of 100,000 curves one search's
/// labels took 5 GB (a graph of about 90 MB).
const LABEL_ENTRIES_PER_ARC: usize = 16;

/// See [`LABEL_ENTRIES_PER_ARC`]: 8 MB of labels, whatever the graph.
const LABEL_ENTRIES_LEAST: usize = 1 << 20;

/// Queue-based Bellman–Ford over `nodes` nodes from a virtual source at cost 0 to every node:
/// every `nodes` label changes, the parent graph is searched for a cycle (any cycle there is
/// negative). Returns the parent graph's cycles as arc indices in walking order (each node has
/// one parent, so they share no node), or nothing when there is no negative cycle — or when
/// `work` (arc visits, added to) or the clock passes `budget`, which the caller checks. Under a
/// bounded budget, labels that outgrow [`LABEL_ENTRIES_PER_ARC`] stop the search the same way:
/// `work` is then set past the budget, so that the caller never reads the empty answer as a
/// proof.
pub(crate) fn negative_cycle_arcs<A: CostedArc>(
    nodes: usize,
    arcs: &[A],
    work: &mut usize,
    budget: &Budget,
) -> Vec<Vec<usize>> {
    let label_cap = LABEL_ENTRIES_LEAST.max(arcs.len().saturating_mul(LABEL_ENTRIES_PER_ARC));
    negative_cycles_within(nodes, arcs, work, budget, label_cap)
}

/// [`negative_cycle_arcs`] with labels of at most `label_cap` entries in all.
fn negative_cycles_within<A: CostedArc>(
    nodes: usize,
    arcs: &[A],
    work: &mut usize,
    budget: &Budget,
    label_cap: usize,
) -> Vec<Vec<usize>> {
    let mut by_node: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (i, a) in arcs.iter().enumerate() {
        by_node[a.from()].push(i);
    }
    let mut dist = vec![Cost::default(); nodes];
    let mut via: Vec<Option<usize>> = vec![None; nodes];
    let mut queued = vec![true; nodes];
    let mut queue: std::collections::VecDeque<usize> = (0..nodes).collect();
    let (mut changes, mut taken) = (0usize, 0usize);
    let mut label_entries = 0usize;
    while let Some(u) = queue.pop_front() {
        queued[u] = false;
        taken += 1;
        *work += by_node[u].len();
        for &i in &by_node[u] {
            let (to, cost) = (arcs[i].to(), arcs[i].cost());
            if dist[u].sum_less(cost, &dist[to]) {
                label_entries -= dist[to].entries();
                if to == u {
                    dist[to] = dist[u].add(cost);
                } else {
                    let mut label = std::mem::take(&mut dist[to]);
                    dist[u].add_into(cost, &mut label);
                    dist[to] = label;
                }
                label_entries += dist[to].entries();
                via[to] = Some(i);
                if !queued[to] {
                    queued[to] = true;
                    queue.push_back(to);
                }
                changes += 1;
                if changes % nodes == 0 {
                    let cycles = parent_cycles(arcs, &via);
                    if !cycles.is_empty() {
                        return cycles;
                    }
                }
            }
        }
        if label_entries > label_cap && budget.limit < usize::MAX {
            *work = (*work).max(budget.limit + 1);
            break;
        }
        // The clock is read once per thousand nodes taken from the queue, not per arc.
        if *work > budget.limit || (taken % 1024 == 0 && budget.spent(*work)) {
            break;
        }
    }
    Vec::new()
}

/// Every cycle of the parent graph `via` (per node, the arc that last lowered its label), as
/// arc indices in walking order; empty when there is none.
fn parent_cycles<A: CostedArc>(arcs: &[A], via: &[Option<usize>]) -> Vec<Vec<usize>> {
    let nodes = via.len();
    // 0 unseen, 1 on the current walk, 2 finished.
    let mut state = vec![0u8; nodes];
    let mut cycles = Vec::new();
    let mut walk = Vec::new();
    for start in 0..nodes {
        if state[start] != 0 {
            continue;
        }
        walk.clear();
        let mut v = start;
        loop {
            if state[v] == 2 {
                break;
            }
            if state[v] == 1 {
                // v is on this walk: the cycle runs from v back to v.
                let mut cycle = Vec::new();
                let mut w = v;
                loop {
                    let i = via[w].expect("on the walk");
                    cycle.push(i);
                    w = arcs[i].from();
                    if w == v {
                        break;
                    }
                }
                cycle.reverse();
                cycles.push(cycle);
                break;
            }
            state[v] = 1;
            walk.push(v);
            match via[v] {
                Some(i) => v = arcs[i].from(),
                None => break,
            }
        }
        for &w in &walk {
            state[w] = 2;
        }
    }
    cycles
}

/// The network method (see the module doc); `None` when the block is not a network.
pub(crate) fn solve(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Outcome> {
    let net = network(problem, block, objective)?;
    let mut x = block
        .variables
        .iter()
        .map(|&id| problem.variable(id).ideal_count(objective))
        .collect::<Option<Vec<i64>>>()?;
    if (0..x.len()).any(|k| x[k] < net.lo[k] || x[k] > net.hi[k]) {
        return None; // a goal beyond the counts the method handles
    }
    match net.feasible(objective, &mut x) {
        Ok(()) => {}
        Err(Stop::Infeasible) => return Some(Outcome::Infeasible),
        Err(Stop::GaveUp) => return Some(Outcome::Unproven),
    }
    debug_assert_eq!(
        net.balance(&x)
            .iter()
            .zip(&net.demand)
            .filter(|(b, d)| b != d)
            .count(),
        0
    );
    for _ in 0..polish_rounds(net.arcs.len()) {
        let cycles = negative_cycles(&net, objective, &x);
        if cycles.is_empty() {
            return Some(Outcome::Optimal(x));
        }
        for cycle in cycles {
            if !improves(&net, objective, &x, &cycle) {
                // Cannot happen (a parent-graph cycle is negative, and these share no
                // variable); never claim more than what was shown.
                return Some(Outcome::Unproven);
            }
            for (k, delta) in cycle {
                x[k] += delta;
            }
        }
    }
    Some(Outcome::Unproven)
}

/// Whether applying the unit steps of `cycle` to `x` gives a strictly better point: the sum of
/// the steps' exact costs ([`super::certificate`]'s, independent of the ranks used in the
/// search) is negative.
fn improves(net: &Net, objective: ObjectiveKind, x: &[i64], cycle: &[(usize, i64)]) -> bool {
    let mut seen = std::collections::HashSet::new();
    let mut total = super::certificate::Cost::default();
    for &(k, delta) in cycle {
        if !seen.insert(k) {
            // One unit step per variable is what the costs below assume.
            return false;
        }
        let goal = net.goals[k].as_ref().map(|(g, _)| g);
        total = total.add(&super::certificate::Cost::unit_step(
            objective, goal, k, x[k], delta,
        ));
    }
    total.sign() == Ordering::Less
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::dispatch::tests::{brute_force_point, random_var, row, settings, var};

    struct TestArc(usize, usize, StepCost);

    impl CostedArc for TestArc {
        fn from(&self) -> usize {
            self.0
        }
        fn to(&self) -> usize {
            self.1
        }
        fn cost(&self) -> &StepCost {
            &self.2
        }
    }

    /// A search whose labels outgrow their cap stops as if out of work (so its empty answer
    /// is never read as "no negative cycle"), and only under a bounded budget.
    #[test]
    fn labels_past_their_cap_end_the_search_as_spent() {
        // One cycle of 300 arcs, each a different variable stepped from rank 1 down to 0:
        // negative, and a label along it holds a step per arc.
        let n = 300;
        let arcs: Vec<TestArc> = (0..n)
            .map(|k| TestArc(k, (k + 1) % n, StepCost::unit(k, -1, Some((1, 0)))))
            .collect();
        let bounded = Budget {
            limit: 1 << 40,
            deadline: None,
        };
        let unbounded = Budget {
            limit: usize::MAX,
            deadline: None,
        };
        let mut work = 0;
        let found = negative_cycles_within(n, &arcs, &mut work, &bounded, usize::MAX);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].len(), n);
        assert!(!bounded.spent(work));
        let mut work = 0;
        assert!(negative_cycles_within(n, &arcs, &mut work, &bounded, 1_000).is_empty());
        assert!(bounded.spent(work), "a capped search must read as spent");
        let mut work = 0;
        let found = negative_cycles_within(n, &arcs, &mut work, &unbounded, 1_000);
        assert_eq!(found.len(), 1, "no cap under an unbounded budget");
    }
    use crate::intervals::general::solve as solve_block_general;
    use crate::intervals::problem::{RowRelation, VarId};
    use crate::intervals::testing::Rng;

    /// A random network: rows with hidden signs, each variable in one row or two (with
    /// coefficients that are opposite once signed), random constants, bounds, goals and hard
    /// counts. `big` makes more and wider variables (compared with the general path, not
    /// brute force).
    fn random_network(rng: &mut Rng, big: bool) -> Problem {
        const GOALS: [&str; 10] = ["1", "1.5", "2", "2.5", "3", "3.3", "4", "5", "0.5", "7.25"];
        let mut p = Problem::default();
        let rows = rng.range(1, if big { 6 } else { 3 }) as usize;
        let count = rng.range(2, if big { 12 } else { 5 }) as usize;
        let hidden: Vec<i64> = (0..rows)
            .map(|_| if rng.range(0, 1) == 0 { 1 } else { -1 })
            .collect();
        let mut terms: Vec<Vec<(i64, VarId)>> = vec![Vec::new(); rows];
        for _ in 0..count {
            let v = if big {
                random_var(&mut p, rng, (0, 2), (6, 14), Some((1, 6)), &GOALS)
            } else {
                random_var(&mut p, rng, (0, 1), (4, 6), Some((1, 4)), &GOALS)
            };
            let a = rng.range(0, rows as u64 - 1) as usize;
            let s = if rng.range(0, 1) == 0 { 1 } else { -1 };
            terms[a].push((s * hidden[a], v));
            if rows > 1 && rng.range(0, 3) > 0 {
                let mut b = rng.range(0, rows as u64 - 2) as usize;
                if b >= a {
                    b += 1;
                }
                // Opposite once signed: hidden[b]·c_b = −s.
                terms[b].push((-s * hidden[b], v));
            }
        }
        for t in terms {
            let constant = if rng.range(0, 4) == 0 {
                rng.range(0, 4) as i64 - 2
            } else {
                0
            };
            row(&mut p, &t, RowRelation::Eq, constant);
        }
        p
    }

    fn network_answer(
        p: &Problem,
        block: &Block,
        objective: ObjectiveKind,
    ) -> Option<Option<Vec<i64>>> {
        match solve(p, block, objective)? {
            Outcome::Infeasible => Some(None),
            Outcome::Optimal(x) => Some(Some(x)),
            Outcome::Unproven => panic!("small blocks are always proven"),
        }
    }

    /// Wherever the network method claims a block, it returns exactly the brute-force optimum
    /// (vector and tie-break), infeasibility included.
    #[test]
    fn network_blocks_match_brute_force() {
        let mut rng = Rng::new(0x9e7);
        let (mut claimed, mut feasible) = (0, 0);
        for case in 0..1500 {
            let p = random_network(&mut rng, false);
            let blocks = p.blocks();
            if blocks.len() != 1 || !p.failing_constant_rows().is_empty() {
                continue;
            }
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let Some(got) = network_answer(&p, &blocks[0], objective) else {
                    continue;
                };
                claimed += 1;
                feasible += usize::from(got.is_some());
                let expected = brute_force_point(&p, objective).map(|(_, x)| x);
                assert_eq!(got, expected, "case {case} {objective:?}: {p:#?}");
            }
        }
        assert!(
            claimed >= 1500 && feasible >= 600,
            "{claimed} claimed, {feasible} feasible"
        );
    }

    /// On larger networks (up to 12 variables of range up to 14), the same point as the general
    /// MILP path.
    #[test]
    fn network_blocks_match_the_general_path() {
        let mut rng = Rng::new(0x4e7);
        let mut compared = 0;
        for case in 0..500 {
            let p = random_network(&mut rng, true);
            let blocks = p.blocks();
            if !p.failing_constant_rows().is_empty() {
                continue;
            }
            for block in &blocks {
                for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                    let Some(got) = network_answer(&p, block, objective) else {
                        continue;
                    };
                    let general =
                        solve_block_general(&p, block, settings(objective), &mut |_| {}).unwrap();
                    assert_eq!(got, general, "case {case} {objective:?}: {p:#?}");
                    compared += 1;
                }
            }
        }
        assert!(compared >= 600, "{compared}");
    }

    /// `a + b = a` with `b ≥ 1`: no flow meets the bounds.
    #[test]
    fn a_plus_b_equals_a_is_infeasible() {
        let mut p = Problem::default();
        let a = var(&mut p, 1, 10, Some("3"));
        let b = var(&mut p, 1, 10, Some("2"));
        let a2 = var(&mut p, 1, 10, Some("3"));
        row(&mut p, &[(1, a), (1, b), (-1, a2)], RowRelation::Eq, 0);
        row(&mut p, &[(1, a), (-1, a2)], RowRelation::Eq, 0);
        let blocks = p.blocks();
        assert!(matches!(
            solve(&p, &blocks[0], ObjectiveKind::Relative),
            Some(Outcome::Infeasible)
        ));
    }
}
