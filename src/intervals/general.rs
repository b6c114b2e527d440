//! The general path: the integer lexicographic optimum of one independent block by MILP queries.
//!
//! In: a [`Problem`], one of its [`Block`]s, the objective and an optional deadline. Out: the
//! block's values (in `block.variables` order) whose deviation vector — the soft curves'
//! deviations sorted from worst to best — is lexicographically smallest among all integer
//! solutions, or "infeasible". Every point a backend returns is re-checked here in integers.
//!
//! # The method
//! Deviations only take values from a curve's integer range, and "deviation ≤ v" is a box on
//! the count ([`counts_within`]). Level by level, with `A` the curves whose place in the
//! vector is not settled yet and `c` how many of them may stay above the level being sought:
//!
//! 1. **Least level.** Find the least `t` such that some solution has at most `c` curves of
//!    `A` above `t`. The candidates are the deviation values of `A`'s curves inside their
//!    boxes; a weighted median of them is tested each step, and a feasible test jumps straight
//!    down to the level its solution reached, so each step drops at least a quarter of them.
//! 2. **Fewest at the level.** Minimise `k`, the number of curves of `A` at `t` or above
//!    (binary indicators, big-M from the curves' own boxes), keeping "at most `c` above `t`".
//!    No point has fewer than `c + 1` there, nor fewer than the curves that propagation
//!    through the rows keeps at `t` or above: when step 1's point has just that many, no
//!    query. On a bidirected block, when the bound is the curves kept there, the graph's
//!    walks look for a point with just those ([`Lex::just`]) before the minimisation runs.
//! 3. **Held or not.** Two optimal solutions may each put a different curve at `t` with no
//!    solution putting neither there, so "the curves at `t`" is not a fact of the problem. Each
//!    curve at `t` in one optimal solution is tested: can it go below `t` while at most `k`
//!    curves stay at `t` or above? If none can, exactly those curves are held at `t` in every
//!    optimal solution: they leave `A`, the rest of `A` gets the strict box "below `t`", and no
//!    counting constraint survives. Otherwise the counting constraint "at most `k` of `A` at
//!    `t` or above" is kept for good and `c = k`.
//!
//! The loop ends when every curve of `A` is at its level. Every point satisfying the
//! constraints then in force has an element-wise no-worse sorted vector than the optimum,
//! hence the same one; among those the tie-break takes the smallest values in variable order
//! (one minimisation per variable that is not already at the least value its bounds and the
//! rows allow, `tighten`). The tests of
//! `dispatch` check the whole method against brute force, tie-break included.
//!
//! # Size
//! Each level costs a logarithmic number of MILP queries plus one per curve held at it, so the
//! work grows with the square of the number of soft curves in a block times the MILP cost. See
//! `docs/solver.md` for measured sizes; beyond them this path still runs (with a warning from
//! [`super::assign`]), only slowly.

use super::bidirected;
use super::milp::{self, Backend, Base, CountLimit, Failure, LocalRow};
use super::network::Budget;
use super::objective::{counts_within, deviation, Level, ObjectiveKind};
use super::problem::{Block, Bound, Problem};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::ToPrimitive;
use std::time::Instant;

pub use super::problem::EXACT_COMFORT;

#[derive(Debug, Clone, Copy)]
pub struct Settings {
    pub objective: ObjectiveKind,
    pub backend: Backend,
    pub deadline: Option<Instant>,
    /// Skip the direct methods: the MILP method on every block (for comparisons).
    pub general_only: bool,
}

struct Lex<'a> {
    settings: Settings,
    base: Base,
    goals: Vec<Option<BigRational>>,
    /// The counting constraints in force, each member's box computed once: a box is a
    /// big-number division per member, and every query passes every count.
    counts: Vec<CountLimit>,
    best: Option<(Vec<Level>, Vec<i64>)>,
    report: &'a mut dyn FnMut(&[i64]),
    /// The block alone (variables in the block's order), when it is of the bidirected class:
    /// its feasibility queries without counting constraints go to the graph's walks first
    /// ([`bidirected::feasibility`]).
    graph: Option<(Problem, Block)>,
}

/// The MILP method for one block, whatever its class. `report` is called with every strictly
/// better solution found on the way (the first feasible one included), so a caller with a
/// deadline has an answer.
pub(crate) fn solve(
    problem: &Problem,
    block: &Block,
    settings: Settings,
    report: &mut dyn FnMut(&[i64]),
) -> Result<Option<Vec<i64>>, Failure> {
    // No integer point at all: say so before a MILP backend searches forever for one.
    if super::contradiction::integer_contradiction(problem, block).is_some() {
        return Ok(None);
    }
    let mut lex = Lex::new(problem, block, settings, report);
    // The reference of the comparisons (`general_only`) keeps to the MILP alone.
    if !settings.general_only && bidirected::in_class(problem, block, settings.objective) {
        lex.graph = problem.restrict(block, block.rows.iter().copied());
    }
    lex.run()
}

/// Any point of the block by one MILP feasibility query, or `None` if it has none.
pub(crate) fn feasible_point(
    problem: &Problem,
    block: &Block,
    settings: Settings,
) -> Result<Option<Vec<i64>>, Failure> {
    let mut ignore = |_: &[i64]| {};
    let mut lex = Lex::new(problem, block, settings, &mut ignore);
    // Most trials of an explanation are cones whose relaxation, scaled to whole numbers, is a
    // point (see `milp::relaxation`): then neither the contradiction checks nor a MILP run.
    match milp::relaxation(settings.backend, &lex.base, settings.deadline)? {
        milp::Relaxation::Scaled(point) => return Ok(Some(point)),
        milp::Relaxation::Infeasible => return Ok(None),
        milp::Relaxation::Unused => {}
    }
    if super::contradiction::integer_contradiction(problem, block).is_some() {
        return Ok(None);
    }
    lex.query(&[], &[], &milp::Goal::Feasible)
}

impl<'a> Lex<'a> {
    fn new(
        problem: &Problem,
        block: &Block,
        settings: Settings,
        report: &'a mut dyn FnMut(&[i64]),
    ) -> Lex<'a> {
        let local_of = |v: usize| {
            block
                .variables
                .binary_search_by_key(&v, |id| id.0)
                .expect("block rows only use block variables")
        };
        let mut lo = Vec::with_capacity(block.variables.len());
        let mut hi = Vec::with_capacity(block.variables.len());
        let mut goals = Vec::with_capacity(block.variables.len());
        for &id in &block.variables {
            let var = problem.variable(id);
            let (a, b) = var.range();
            lo.push(a);
            hi.push(b);
            goals.push(var.goal.as_ref().map(|g| g.exact.clone()));
        }
        let rows = block
            .rows
            .iter()
            .map(|&r| {
                let row = &problem.rows[r];
                LocalRow {
                    terms: row.terms.iter().map(|&(c, v)| (c, local_of(v.0))).collect(),
                    relation: row.relation,
                    constant: row.constant,
                }
            })
            .collect();
        Lex {
            settings,
            base: Base { lo, hi, rows },
            goals,
            counts: Vec::new(),
            best: None,
            report,
            graph: None,
        }
    }
}

impl Lex<'_> {
    fn kind(&self) -> ObjectiveKind {
        self.settings.objective
    }

    fn goal(&self, i: usize) -> &BigRational {
        self.goals[i].as_ref().expect("only soft curves are ranked")
    }

    fn dev(&self, i: usize, x: &[i64]) -> Level {
        deviation(self.kind(), self.goal(i), x[i])
    }

    /// The box of counts of curve `i` within `level`.
    fn within(&self, i: usize, level: &Level, strict: bool) -> Option<(i64, i64)> {
        counts_within(self.kind(), self.goal(i), level, strict)
    }

    /// "At most `max` of `members` have a deviation outside `≤ level`" (`< level` when
    /// `strict`), with each member's box of counts.
    fn count(&self, level: &Level, strict: bool, max: usize, members: &[usize]) -> CountLimit {
        CountLimit {
            members: members
                .iter()
                .map(|&i| {
                    let (a, b) = self
                        .within(i, level, strict)
                        .unwrap_or((i64::MAX, i64::MIN));
                    (i, a, b)
                })
                .collect(),
            max,
        }
    }

    /// One MILP query under everything in force plus `boxes` and `extra` counts; the answer is
    /// verified in integers and offered as an incumbent.
    fn query(
        &mut self,
        boxes: &[(usize, i64, i64)],
        extra: &[CountLimit],
        goal: &milp::Goal,
    ) -> Result<Option<Vec<i64>>, Failure> {
        let limits: Vec<CountLimit> = self.counts.iter().chain(extra).cloned().collect();
        if limits.is_empty() && matches!(goal, milp::Goal::Feasible) {
            match self.by_graph(boxes) {
                Some(None) => return Ok(None),
                Some(Some(x)) if self.violation(&x, boxes, &limits).is_none() => {
                    self.offer(&x);
                    return Ok(Some(x));
                }
                // Not decided (or, never expected, a point that misses something): the MILP.
                _ => {}
            }
        }
        let goal = match goal {
            milp::Goal::FewestOutside(i) => milp::Goal::FewestOutside(self.counts.len() + i),
            g => g.clone(),
        };
        let answer = milp::solve(
            self.settings.backend,
            &self.base,
            boxes,
            &limits,
            &goal,
            self.settings.deadline,
        )?;
        let Some(x) = answer else { return Ok(None) };
        if let Some(problem) = self.violation(&x, boxes, &limits) {
            return Err(Failure::Backend(format!(
                "the MILP backend returned a point that violates {problem}"
            )));
        }
        self.offer(&x);
        Ok(Some(x))
    }

    /// A feasibility query under the bounds in force and `boxes` (no counting constraint)
    /// answered by the bidirected graph's walks: `Some(None)` proven without a point,
    /// `Some(Some(point))`, `None` when not decided (not of the class, or past its budget).
    fn by_graph(&self, boxes: &[(usize, i64, i64)]) -> Option<Option<Vec<i64>>> {
        let (problem, block) = self.graph.as_ref()?;
        let mut problem = problem.clone();
        let (mut lo, mut hi) = (self.base.lo.clone(), self.base.hi.clone());
        for &(i, a, b) in boxes {
            (lo[i], hi[i]) = (lo[i].max(a), hi[i].min(b));
        }
        for (i, var) in problem.variables.iter_mut().enumerate() {
            if lo[i] > hi[i] {
                return Some(None);
            }
            var.lower.value = lo[i];
            if hi[i] < i64::MAX {
                let origin = var.upper.as_ref().unwrap_or(&var.lower).origin.clone();
                var.upper = Some(Bound {
                    value: hi[i],
                    origin,
                });
            }
        }
        let budget = Budget {
            deadline: self.settings.deadline,
            ..Budget::work()
        };
        match bidirected::feasibility(&problem, block, self.settings.objective, budget)? {
            bidirected::Outcome::Infeasible => Some(None),
            bidirected::Outcome::Feasible(x) | bidirected::Outcome::Optimal(x) => Some(Some(x)),
            bidirected::Outcome::Unproven => None,
        }
    }

    fn violation(
        &self,
        x: &[i64],
        boxes: &[(usize, i64, i64)],
        limits: &[CountLimit],
    ) -> Option<String> {
        for (i, &xi) in x.iter().enumerate() {
            if xi < self.base.lo[i] || xi > self.base.hi[i] {
                return Some(format!("the bounds of variable {i}"));
            }
        }
        for &(i, a, b) in boxes {
            if x[i] < a || x[i] > b {
                return Some(format!("a level box on variable {i}"));
            }
        }
        for (r, row) in self.base.rows.iter().enumerate() {
            if !row.holds(x) {
                return Some(format!("row {r}"));
            }
        }
        for limit in limits {
            let outside = limit
                .members
                .iter()
                .filter(|&&(i, a, b)| x[i] < a || x[i] > b)
                .count();
            if outside > limit.max {
                return Some("a counting constraint".to_string());
            }
        }
        None
    }

    /// The curves of `active` whose deviation at `x` is `level` or above.
    fn reaching(&self, active: &[usize], x: &[i64], level: &Level) -> Vec<usize> {
        active
            .iter()
            .copied()
            .filter(|&i| self.dev(i, x) >= *level)
            .collect()
    }

    /// The soft curves' deviations at `x`, worst first.
    fn vector(&self, x: &[i64]) -> Vec<Level> {
        let mut v: Vec<Level> = (0..x.len())
            .filter(|&i| self.goals[i].is_some())
            .map(|i| self.dev(i, x))
            .collect();
        v.sort_by(|a, b| b.cmp(a));
        v
    }

    fn offer(&mut self, x: &[i64]) {
        let v = self.vector(x);
        if self.best.as_ref().is_none_or(|(b, _)| v < *b) {
            (self.report)(x);
            self.best = Some((v, x.to_vec()));
        }
    }

    /// The deviation of rank `rank` (0 = worst) among `active` at `x`.
    fn ranked(&self, active: &[usize], x: &[i64], rank: usize) -> Level {
        let mut v: Vec<Level> = active.iter().map(|&i| self.dev(i, x)).collect();
        v.sort_by(|a, b| b.cmp(a));
        v.swap_remove(rank)
    }

    /// Is there a point with at most `carry` curves of `active` outside `level`?
    fn test(
        &mut self,
        active: &[usize],
        carry: usize,
        level: &Level,
        strict: bool,
    ) -> Result<Option<Vec<i64>>, Failure> {
        if carry == 0 {
            let mut boxes = Vec::with_capacity(active.len());
            for &i in active {
                match self.within(i, level, strict) {
                    Some((a, b)) => boxes.push((i, a, b)),
                    None => return Ok(None),
                }
            }
            // Bounds propagated through the rows often show at once that a level is out of
            // reach (a chain of equal sides whose boxes do not meet): no MILP then.
            if !self.propagates(&boxes) {
                return Ok(None);
            }
            self.query(&boxes, &[], &milp::Goal::Feasible)
        } else {
            // More than `carry` curves that the rows' bounds each keep outside the level: no
            // point has at most `carry` there.
            if self.can_propagate(active.len()) {
                let outside = active
                    .iter()
                    .filter(|&&i| self.never_within(i, level, strict))
                    .count();
                if outside > carry {
                    return Ok(None);
                }
            }
            let count = self.count(level, strict, carry, active);
            self.query(&[], &[count], &milp::Goal::Feasible)
        }
    }

    /// Step 1: the least level `t` with at most `carry` of `active` above it, and a point there.
    fn least_level(
        &mut self,
        active: &[usize],
        carry: usize,
        start: Vec<i64>,
    ) -> Result<(Level, Vec<i64>), Failure> {
        let mut hi = self.ranked(active, &start, carry);
        let mut point = start;
        let mut lo: Option<Level> = None;
        loop {
            if hi == Level::Infinite {
                match self.test(active, carry, &Level::Infinite, true)? {
                    Some(x) => {
                        hi = self.ranked(active, &x, carry);
                        point = x;
                        continue;
                    }
                    None => return Ok((hi, point)),
                }
            }
            let Some(pivot) = self.pivot(active, lo.as_ref(), &hi) else {
                return Ok((hi, point));
            };
            match self.test(active, carry, &pivot, false)? {
                Some(x) => {
                    hi = self.ranked(active, &x, carry);
                    point = x;
                }
                None => lo = Some(pivot),
            }
        }
    }

    /// A weighted median of the deviation values strictly between `lo` and `hi` that the
    /// curves of `active` can take within their boxes; `None` when there is none.
    fn pivot(&self, active: &[usize], lo: Option<&Level>, hi: &Level) -> Option<Level> {
        let mut runs: Vec<(Level, u128)> = Vec::new();
        for &i in active {
            let Some((a, b)) = self.within(i, hi, true) else {
                continue;
            };
            let (a, b) = (a.max(self.base.lo[i]), b.min(self.base.hi[i]));
            if a > b {
                continue;
            }
            let excluded = lo.and_then(|l| self.within(i, l, false));
            let split = floor(self.goal(i));
            // Deviation falls on x ≤ ⌊g⌋ and rises after it, so within each side the counts at
            // or below `lo` are one end of the side.
            let mut low_end = b.min(split);
            let mut high_start = a.max(split.saturating_add(1));
            if let Some((ea, eb)) = excluded {
                if ea <= split {
                    low_end = low_end.min(ea.saturating_sub(1));
                }
                if eb > split {
                    high_start = high_start.max(eb.saturating_add(1));
                }
            }
            for (s, e) in [(a, low_end), (high_start, b)] {
                if s <= e {
                    let len = (e as i128 - s as i128 + 1) as u128;
                    let mid = s + ((e as i128 - s as i128) / 2) as i64;
                    runs.push((deviation(self.kind(), self.goal(i), mid), len));
                }
            }
        }
        let total: u128 = runs.iter().map(|r| r.1).sum();
        if total == 0 {
            return None;
        }
        runs.sort();
        let mut seen = 0u128;
        for (level, len) in runs {
            seen += len;
            if 2 * seen >= total {
                return Some(level);
            }
        }
        None
    }

    fn run(&mut self) -> Result<Option<Vec<i64>>, Failure> {
        let Some(mut current) = self.query(&[], &[], &milp::Goal::Feasible)? else {
            return Ok(None);
        };
        let mut active: Vec<usize> = (0..self.goals.len())
            .filter(|&i| self.goals[i].is_some())
            .collect();
        let mut carry = 0usize;
        while !active.is_empty() {
            let (t, at_t) = self.least_level(&active, carry, current)?;
            // Keep "at most `carry` of `active` above t".
            if carry == 0 {
                for &i in &active {
                    let (a, b) = self
                        .within(i, &t, false)
                        .expect("a point within the level exists");
                    self.base.lo[i] = self.base.lo[i].max(a);
                    self.base.hi[i] = self.base.hi[i].min(b);
                }
                self.tighten_base();
            } else {
                let count = self.count(&t, false, carry, &active);
                self.counts.push(count);
            }
            // Step 2: as few as possible at t or above. Every point has more than `carry` of
            // `active` at t or above (t is the least level with at most `carry` above it, and
            // no curve can take a value between t and the level below, which failed), so a
            // point at the level with just `carry + 1` there needs no query.
            // Likewise when every curve at t or above there is one the rows' bounds keep there
            // in every point.
            let at_or_above_t = self.reaching(&active, &at_t, &t);
            let reached = at_or_above_t.len();
            // The curves the rows' bounds keep at t or above in every point (all of them are
            // among those of `at_t`): no point has fewer than `least` there.
            let kept: Vec<usize> = match self.can_propagate(reached) {
                true => at_or_above_t
                    .iter()
                    .copied()
                    .filter(|&i| self.never_within(i, &t, true))
                    .collect(),
                false => Vec::new(),
            };
            let least = kept.len().max(carry + 1);
            let fewest = if reached == least {
                at_t
            } else if let Some(found) = self.just(least, &kept, &active, &t) {
                match found {
                    Some(x) => x,
                    // None has just `least` there: step 1's point, with one more, has fewest.
                    None if reached == least + 1 => at_t,
                    None => self.fewest_at(&active, &t, &at_t)?,
                }
            } else {
                self.fewest_at(&active, &t, &at_t)?
            };
            let held = self.reaching(&active, &fewest, &t);
            let k = held.len();
            if k == active.len() {
                current = fewest;
                break;
            }
            // Step 3: is each of them held at t in every solution?
            let limit = self.count(&t, true, k, &active);
            // Whether some of them can go below t is one question, not one per curve: a
            // point with at least one of `free` below t and at most `k` at t or above. Most
            // levels hold all of theirs, and one proof of that replaces `k` of them.
            let free: Vec<(usize, i64, i64)> = held
                .iter()
                .filter_map(|&i| self.within(i, &t, true).map(|(a, b)| (i, a, b)))
                .collect();
            let escaped = match free.as_slice() {
                [] => None,
                // Curves the rows' bounds already keep at t or above, each of them, cannot go
                // below it.
                _ if self.can_propagate(k)
                    && held.iter().all(|&i| self.never_within(i, &t, true)) =>
                {
                    None
                }
                &[single] => self.query(
                    &[single],
                    std::slice::from_ref(&limit),
                    &milp::Goal::Feasible,
                )?,
                _ => {
                    let one_below = CountLimit {
                        members: free.clone(),
                        max: free.len() - 1,
                    };
                    self.query(&[], &[limit.clone(), one_below], &milp::Goal::Feasible)?
                }
            };
            match escaped {
                None => {
                    let rest: Vec<usize> = active
                        .iter()
                        .copied()
                        .filter(|i| !held.contains(i))
                        .collect();
                    for &j in &rest {
                        let (a, b) = self
                            .within(j, &t, true)
                            .expect("the point with fewest at t has j below t");
                        self.base.lo[j] = self.base.lo[j].max(a);
                        self.base.hi[j] = self.base.hi[j].min(b);
                    }
                    self.tighten_base();
                    // The rest can no longer reach any earlier level: drop them from counts.
                    for count in &mut self.counts {
                        count.members.retain(|m| !rest.contains(&m.0));
                    }
                    self.counts.retain(|c| c.members.len() > c.max);
                    active = rest;
                    carry = 0;
                    current = fewest;
                }
                Some(x) => {
                    self.counts.push(limit);
                    carry = k;
                    current = x;
                }
            }
        }
        Ok(Some(self.polish(current)?))
    }

    /// A point with as few of `active` at `t` or above as any: the minimisation over an
    /// indicator per curve. `at_t` is a point there (so there is an answer).
    fn fewest_at(
        &mut self,
        active: &[usize],
        t: &Level,
        at_t: &[i64],
    ) -> Result<Vec<i64>, Failure> {
        let at_or_above = self.count(t, true, active.len(), active);
        match self.query(&[], &[at_or_above], &milp::Goal::FewestOutside(0))? {
            Some(x) => Ok(x),
            None => Err(Failure::Backend(format!(
                "the MILP backend found no point although one exists ({at_t:?})"
            ))),
        }
    }

    /// Whether a point has just `least` of `active` at `t` or above, where no point has fewer
    /// and `kept` are at `t` or above in every point: `Some(Some(point))`, `Some(None)` when
    /// none has (so every point has more), `None` when not asked. Asked only when `least` is
    /// the number kept, so every other curve of `active` is boxed below `t`, and only of the
    /// bidirected graph's walks ([`Lex::by_graph`]), which decide such a box in about a
    /// millisecond: on gmsh's `boolean/fragment_numbering` the minimisation (25 indicators
    /// over eleven parity rows) and the same box as a MILP each ran microlp's branch and
    /// bound into its 5 s budget. A count or a MILP here would only add a query as hard as
    /// the minimisation (measured: 1.6 s more on `simple_geo/machine`).
    fn just(
        &mut self,
        least: usize,
        kept: &[usize],
        active: &[usize],
        t: &Level,
    ) -> Option<Option<Vec<i64>>> {
        if least != kept.len() || self.graph.is_none() {
            return None;
        }
        let mut boxes = Vec::with_capacity(active.len());
        for &j in active.iter().filter(|j| !kept.contains(j)) {
            // A curve that cannot be below t would be at t or above in every point.
            let (a, b) = self.within(j, t, true)?;
            boxes.push((j, a, b));
        }
        match self.by_graph(&boxes)? {
            None => Some(None),
            Some(x) if self.violation(&x, &boxes, &self.counts).is_none() => {
                self.offer(&x);
                Some(Some(x))
            }
            Some(_) => None,
        }
    }

    /// Among points with the optimal vector, the one with the smallest values in variable order
    /// (the tie-break of `docs/solver.md`): each variable in turn is minimised and fixed. A
    /// variable already at its lower bound in the best point so far needs no query.
    fn polish(&mut self, current: Vec<i64>) -> Result<Vec<i64>, Failure> {
        let target = self.vector(&current);
        let mut point = current;
        // What the rows force on the bounds, the variables fixed so far included (the counting
        // constraints left out, so these bounds hold for the points that meet them too): a
        // value already at its least possible needs no query. Fixing only narrows, so the
        // bounds carry over from one variable to the next.
        let (mut floor, mut ceiling) = (self.base.lo.clone(), self.base.hi.clone());
        let mut propagated = true;
        for i in 0..point.len() {
            propagated = propagated && tighten(&self.base.rows, &mut floor, &mut ceiling);
            // Propagation only narrows, so this is at least the variable's lower bound.
            let least = if propagated {
                floor[i]
            } else {
                self.base.lo[i]
            };
            if point[i] > least {
                let lo = self.base.lo[i];
                let goal = milp::Goal::Closest(vec![(i, lo as f64, 1.0)]);
                match self.query(&[], &[], &goal)? {
                    Some(x) if self.vector(&x) == target && x[i] <= point[i] => point = x,
                    Some(_) | None => {
                        return Err(Failure::Backend(
                            "the tie-break query lost the optimal vector".to_string(),
                        ))
                    }
                }
            }
            self.base.lo[i] = point[i];
            self.base.hi[i] = point[i];
            (floor[i], ceiling[i]) = (point[i], point[i]);
        }
        Ok(point)
    }
}

impl Lex<'_> {
    /// The bounds in force narrowed to what the rows imply ([`tighten`]): the same integer
    /// points, smaller boxes for the queries (their big-M comes from the bounds) and for the
    /// propagations after. Left as they are if propagation found no point (a query says so).
    /// A count without an upper bound keeps none: a query over such counts gets a budget
    /// ([`milp::solve`]), and branch and bound over the bounds propagation gives it need not
    /// end sooner (one of the family test's models ran past 60 s, against 3 s with the budget).
    fn tighten_base(&mut self) {
        let (mut lo, mut hi) = (self.base.lo.clone(), self.base.hi.clone());
        if tighten(&self.base.rows, &mut lo, &mut hi) {
            for (h, &old) in hi.iter_mut().zip(&self.base.hi) {
                if old >= milp::VALUE_CAP {
                    *h = old;
                }
            }
            (self.base.lo, self.base.hi) = (lo, hi);
        }
    }

    /// Whether `calls` propagations fit in [`PROPAGATION_WORK`]: each is a few passes over the
    /// block's rows, so on a block of thousands of curves one per curve would cost more than
    /// the query it saves, and nothing checks the deadline inside them.
    fn can_propagate(&self, calls: usize) -> bool {
        let terms: usize = self.base.rows.iter().map(|r| r.terms.len()).sum();
        let one = PROPAGATION_PASSES * (terms + self.base.lo.len());
        calls.saturating_mul(one) <= PROPAGATION_WORK
    }

    /// Whether curve `i` is outside `level` (at or above it when `strict`) in every point: no
    /// count within the level, or none that survives propagation through the rows.
    fn never_within(&self, i: usize, level: &Level, strict: bool) -> bool {
        match self.within(i, level, strict) {
            None => true,
            Some((a, b)) => !self.propagates(&[(i, a, b)]),
        }
    }

    /// Whether the bounds in force, narrowed by `boxes`, survive propagation through the rows
    /// ([`tighten`]); false proves that no point lies within the boxes (the counting
    /// constraints left out: they only take points away).
    fn propagates(&self, boxes: &[(usize, i64, i64)]) -> bool {
        let (mut lo, mut hi) = (self.base.lo.clone(), self.base.hi.clone());
        for &(i, a, b) in boxes {
            (lo[i], hi[i]) = (lo[i].max(a), hi[i].min(b));
        }
        lo.iter().zip(&hi).all(|(l, h)| l <= h) && tighten(&self.base.rows, &mut lo, &mut hi)
    }
}

/// `lo`/`hi` narrowed by `rows` (each row's other terms at their extremes) until nothing moves,
/// at most [`PROPAGATION_PASSES`] times over the rows: bounds that every integer point of the
/// rows within the old bounds keeps. False when they leave some variable no value.
fn tighten(rows: &[LocalRow], lo: &mut [i64], hi: &mut [i64]) -> bool {
    for _ in 0..PROPAGATION_PASSES {
        let mut changed = false;
        for row in rows {
            match narrow(row, lo, hi) {
                Narrowed::Empty => return false,
                Narrowed::Moved => changed = true,
                Narrowed::Same => {}
            }
        }
        if !changed {
            break;
        }
    }
    true
}

/// How often [`tighten`] goes over the rows at most.
const PROPAGATION_PASSES: usize = 8;

/// The term visits the per-curve propagations of one step of [`Lex::run`] may take (tens of
/// milliseconds): t20's 128 curves need about a million.
const PROPAGATION_WORK: usize = 50_000_000;

/// What [`narrow`] did to the bounds.
#[derive(Debug, PartialEq, Eq)]
enum Narrowed {
    Same,
    Moved,
    /// A variable has no value left.
    Empty,
}

/// Narrow `lo`/`hi` by one row: each term's bounds from the row's constant and the extremes of
/// its other terms (`Σ c·x` on `[min, max]`). Parity rows narrow nothing.
fn narrow(row: &LocalRow, lo: &mut [i64], hi: &mut [i64]) -> Narrowed {
    use super::problem::RowRelation;
    let k = row.constant as i128;
    // What the left-hand side may reach: for `=` both sides, for `≤` only the top, `≥` the
    // bottom.
    let (upper, lower) = match row.relation {
        RowRelation::Eq => (Some(k), Some(k)),
        RowRelation::Le => (Some(k), None),
        RowRelation::Ge => (None, Some(k)),
        RowRelation::Even => return Narrowed::Same,
    };
    let term_range = |c: i64, v: usize, lo: &[i64], hi: &[i64]| -> (i128, i128) {
        let (a, b) = (c as i128 * lo[v] as i128, c as i128 * hi[v] as i128);
        (a.min(b), a.max(b))
    };
    let (mut min, mut max) = (0i128, 0i128);
    for &(c, v) in &row.terms {
        let (a, b) = term_range(c, v, lo, hi);
        min += a;
        max += b;
    }
    let mut changed = false;
    for &(c, v) in &row.terms {
        if c == 0 {
            continue;
        }
        let (a, b) = term_range(c, v, lo, hi);
        // c·x ≤ upper − (min of the others), c·x ≥ lower − (max of the others).
        let top = upper.map(|u| u - (min - a));
        let bottom = lower.map(|l| l - (max - b));
        let (new_lo, new_hi) = match c {
            // Surface rows: no division (a wide one is most of the cost here).
            1 => (bottom, top),
            -1 => (top.map(|m| -m), bottom.map(|m| -m)),
            _ => {
                let c = c as i128;
                if c > 0 {
                    (bottom.map(|m| div_ceil(m, c)), top.map(|m| m.div_euclid(c)))
                } else {
                    (
                        top.map(|m| div_ceil(-m, -c)),
                        bottom.map(|m| (-m).div_euclid(-c)),
                    )
                }
            }
        };
        let mut moved = false;
        if let Some(l) = new_lo.filter(|&l| l > lo[v] as i128) {
            lo[v] = l.min(i64::MAX as i128) as i64;
            moved = true;
        }
        if let Some(h) = new_hi.filter(|&h| h < hi[v] as i128) {
            hi[v] = h.max(i64::MIN as i128) as i64;
            moved = true;
        }
        if moved {
            if lo[v] > hi[v] {
                return Narrowed::Empty;
            }
            // The extremes of the left-hand side move with this term's range.
            let (na, nb) = term_range(c, v, lo, hi);
            min += na - a;
            max += nb - b;
            changed = true;
        }
    }
    if changed {
        Narrowed::Moved
    } else {
        Narrowed::Same
    }
}

/// ⌈a / b⌉ for b > 0.
fn div_ceil(a: i128, b: i128) -> i128 {
    -((-a).div_euclid(b))
}

fn floor(q: &BigRational) -> i64 {
    let f: BigInt = q.floor().to_integer();
    f.to_i64().unwrap_or(i64::MAX)
}

#[cfg(test)]
mod tests {
    use super::{bidirected, narrow, Lex, LocalRow, Narrowed, Settings};
    use crate::intervals::bidirected::tests::random_blocks;
    use crate::intervals::dispatch::tests::brute_force_point;
    use crate::intervals::objective::ObjectiveKind;
    use crate::intervals::problem::{Bound, RowRelation};
    use crate::intervals::testing::Rng;

    /// A feasibility query on a bidirected block answered by the graph's walks: "no point" only
    /// where brute force finds none in the box, and a point only one that meets every row and
    /// the box; on random blocks of every scheme with random boxes, both verdicts come often.
    #[test]
    fn the_graphs_verdict_on_a_box_is_brute_forces() {
        let mut rng = Rng::new(0x6a09e667);
        let mut next = |n: i64| rng.range(0, n as u64 - 1) as i64;
        let (mut empty, mut points, mut undecided) = (0, 0, 0);
        for (case, p, block) in random_blocks(0x51ce, 1500) {
            let objective = ObjectiveKind::Relative;
            if block.variables.len() != p.variables.len()
                || !bidirected::in_class(&p, &block, objective)
            {
                continue;
            }
            let settings = Settings {
                objective,
                backend: Default::default(),
                deadline: None,
                general_only: false,
            };
            let mut ignore = |_: &[i64]| {};
            let mut lex = Lex::new(&p, &block, settings, &mut ignore);
            lex.graph = p.restrict(&block, block.rows.iter().copied());
            let mut boxed = p.clone();
            let mut boxes = Vec::new();
            for (i, var) in boxed.variables.iter_mut().enumerate() {
                let (lo, hi) = var.range();
                if next(2) == 0 || hi - lo < 1 {
                    continue;
                }
                let a = lo + next(hi - lo + 1);
                let b = (a + next(3)).min(hi);
                boxes.push((i, a, b));
                var.lower.value = a;
                let origin = var.lower.origin.clone();
                var.upper = Some(Bound { value: b, origin });
            }
            let expected = brute_force_point(&boxed, objective).is_some();
            match lex.by_graph(&boxes) {
                Some(None) => {
                    assert!(
                        !expected,
                        "case {case}: no point claimed in {boxes:?}: {p:#?}"
                    );
                    empty += 1;
                }
                Some(Some(x)) => {
                    assert!(
                        boxed.is_satisfied_by(&x),
                        "case {case}: {x:?} misses {boxes:?}"
                    );
                    points += 1;
                }
                None => undecided += 1,
            }
        }
        eprintln!("{empty} without a point, {points} with one, {undecided} undecided");
        assert!(
            empty >= 50 && points >= 50,
            "{empty} without a point, {points} with one, {undecided} undecided"
        );
    }

    /// Narrowing never cuts off a point of the rows: on random rows over three variables with
    /// small bounds, every integer point meeting all rows stays within the narrowed bounds, and
    /// the narrowing does tighten some bounds (so the test is not vacuous).
    #[test]
    fn narrowing_keeps_every_point_of_the_rows() {
        let mut seed = 12345u64;
        let mut next = |n: i64| -> i64 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) % n as u64) as i64
        };
        let mut tightened = 0;
        for _ in 0..3000 {
            let lo: Vec<i64> = (0..3).map(|_| next(3)).collect();
            let hi: Vec<i64> = lo.iter().map(|&l| l + next(4)).collect();
            let rows: Vec<LocalRow> = (0..1 + next(3))
                .map(|_| LocalRow {
                    terms: (0..3)
                        .filter_map(|v| {
                            let c = next(5) - 2;
                            (c != 0).then_some((c, v as usize))
                        })
                        .collect(),
                    relation: [
                        RowRelation::Eq,
                        RowRelation::Le,
                        RowRelation::Ge,
                        RowRelation::Even,
                    ][next(4) as usize],
                    constant: next(9) - 3,
                })
                .collect();
            let (mut nlo, mut nhi) = (lo.clone(), hi.clone());
            let mut empty = false;
            for _ in 0..8 {
                let mut changed = false;
                for row in &rows {
                    match narrow(row, &mut nlo, &mut nhi) {
                        Narrowed::Moved => changed = true,
                        Narrowed::Same => {}
                        // No point left: every point must then fail some row.
                        Narrowed::Empty => empty = true,
                    }
                }
                if empty {
                    break;
                }
                if !changed {
                    break;
                }
            }
            tightened += usize::from(nlo != lo || nhi != hi);
            for a in lo[0]..=hi[0] {
                for b in lo[1]..=hi[1] {
                    for c in lo[2]..=hi[2] {
                        let x = [a, b, c];
                        if rows.iter().all(|r| r.holds(&x)) {
                            assert!(!empty, "{x:?} meets {rows:?}, said to have no point");
                            for v in 0..3 {
                                assert!(
                                    nlo[v] <= x[v] && x[v] <= nhi[v],
                                    "{x:?} meets {rows:?} but was cut off: {nlo:?}..{nhi:?}"
                                );
                            }
                        }
                    }
                }
            }
        }
        assert!(
            tightened > 500,
            "narrowing tightened only {tightened} cases"
        );
    }
}
