//! One mixed-integer feasibility or optimisation query, handed to a MILP backend via good_lp.
//!
//! In: integer variables with bounds, the rows of a block (parity rows become `Σ − c = 2k`),
//! extra boxes and "at most K of these are outside their ranges" limits (binary indicators with
//! big-M taken from the variables' own bounds), and an objective. Out: integer values that the
//! caller re-verifies exactly, or "infeasible". Backends: microlp (pure Rust, the default) and
//! HiGHS behind the `highs` cargo feature. Nothing here is trusted: the solver in
//! [`super::general`] checks every returned point in integers before using it.

use super::problem::RowRelation;
use good_lp::{variable, Expression, ProblemVariables, ResolutionError, Solution, SolverModel};
use std::time::Instant;

/// No MILP variable goes above this (MILP backends work in 32-bit integers or doubles).
pub const VALUE_CAP: i64 = 1 << 30;

/// A row over local variable indices.
#[derive(Debug, Clone)]
pub struct LocalRow {
    pub terms: Vec<(i64, usize)>,
    pub relation: RowRelation,
    pub constant: i64,
}

impl LocalRow {
    /// Whether the values `x` (indexed by local variable) meet this row, in integers.
    pub fn holds(&self, x: &[i64]) -> bool {
        let sum: i128 = self
            .terms
            .iter()
            .map(|&(c, v)| c as i128 * x[v] as i128)
            .sum();
        self.relation.admits(sum, self.constant)
    }
}

/// At most `max` of `members` lie outside their range `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CountLimit {
    pub members: Vec<(usize, i64, i64)>,
    pub max: usize,
}

/// What to optimise among feasible points.
#[derive(Debug, Clone)]
pub enum Goal {
    /// Any feasible point.
    Feasible,
    /// As few members of `counts[index]` outside their ranges as possible.
    FewestOutside(usize),
    /// Σ weight·|x − target| (ties among equally good assignments, for a tidy answer).
    Closest(Vec<(usize, f64, f64)>),
}

/// Which MILP backend runs the queries: HiGHS when built with the `highs` feature, else microlp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    #[cfg_attr(not(feature = "highs"), default)]
    Microlp,
    #[cfg(feature = "highs")]
    #[default]
    Highs,
}

/// The base system: variable bounds and rows.
#[derive(Debug, Clone)]
pub struct Base {
    pub lo: Vec<i64>,
    pub hi: Vec<i64>,
    pub rows: Vec<LocalRow>,
}

/// Why a query gave no answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The deadline passed.
    TimeLimit,
    /// No deadline was given, and a query with unbounded variables ran past
    /// [`UNBOUNDED_QUERY_BUDGET`] (branch and bound on it need not end), or one over bounded
    /// variables past [`BOUNDED_QUERY_BUDGET`].
    Undecided,
    /// The backend failed (reported as an internal error).
    Backend(String),
}

/// How far above the largest number of a feasibility query its unbounded variables are capped
/// for the first try (see [`solve`]).
pub const FEASIBILITY_CAP_MARGIN: i64 = 1024;

/// Solve `base` with the given extra boxes (intersected with the bounds) and count limits.
/// `Ok(None)` means infeasible.
///
/// A plain feasibility query (no boxes, no count limits: "any point") with unbounded variables
/// is first tried with them capped a little above every number of the query: a point found
/// there is a point, and microlp's branch and bound can run without end (and into gigabytes)
/// on the unbounded form even when a small point exists (`3 a − 3 b ≥ 1` alone). Only when the
/// capped query finds nothing is the query asked as it is. The level queries of the exact
/// method (with boxes or limits) are asked once, as before, so they cost no second query.
///
/// Without a deadline, a query that still has unbounded variables runs for at most
/// [`UNBOUNDED_QUERY_BUDGET`] and then fails with [`Failure::Undecided`]: branch and bound on
/// `3 a ≥ 3 c + 1, c ≥ b, 3 a ≤ 3 b + 2` (no whole-number point, but none of its rows alone
/// shows it) never ends and grows by hundreds of megabytes a second. Queries whose variables are
/// all bounded are finite, but not small: they run for at most [`BOUNDED_QUERY_BUDGET`] (t20
/// with twelve of its faces paved asked level queries of 3, 4 and 12 s, each slower than the
/// one before, and ran for minutes).
pub fn solve(
    backend: Backend,
    base: &Base,
    boxes: &[(usize, i64, i64)],
    counts: &[CountLimit],
    goal: &Goal,
    deadline: Option<Instant>,
) -> Result<Option<Vec<i64>>, Failure> {
    let capped_base = capped(base, boxes);
    if matches!(goal, Goal::Feasible) && boxes.is_empty() && counts.is_empty() {
        match relaxation(backend, base, deadline)? {
            Relaxation::Infeasible => return Ok(None),
            Relaxation::Scaled(point) => return Ok(Some(point)),
            Relaxation::Unused => {}
        }
        if let Some(capped) = &capped_base {
            if let Some(point) = solve_once(backend, capped, boxes, counts, goal, deadline)? {
                return Ok(Some(point));
            }
        }
    }
    match deadline {
        None => {
            let budget = match capped_base {
                Some(_) => UNBOUNDED_QUERY_BUDGET,
                None => BOUNDED_QUERY_BUDGET,
            };
            match solve_once(
                backend,
                base,
                boxes,
                counts,
                goal,
                Some(Instant::now() + budget),
            ) {
                Err(Failure::TimeLimit) => Err(Failure::Undecided),
                other => other,
            }
        }
        Some(_) => solve_once(backend, base, boxes, counts, goal, deadline),
    }
}

/// What the linear relaxation of a feasibility query says, before branch and bound.
pub(crate) enum Relaxation {
    /// No real point: no integer point either.
    Infeasible,
    /// An integer point, checked against every row and bound.
    Scaled(Vec<i64>),
    /// Neither: ask the MILP.
    Unused,
}

/// Largest denominator [`small_fraction`] reads off the relaxation's vertex.
const RELAXATION_DENOMINATOR: i64 = 64;

/// The linear relaxation of `base` (least sum of values), read as exact fractions and scaled
/// by the least common denominator, or twice it, to a whole-number point. Most surface rows
/// are cones: equalities with constant 0, `≤` with constant ≤ 0, `≥` with constant ≥ 0,
/// `even` with an even constant, curves with no upper bound. There a real point scaled up by
/// an even whole number meets every row, `even` included, and branch and bound (which can
/// take a second on 86 curves with such rows, a trial of the explanation's deletion filter)
/// is not needed. Anywhere else the scaled point fails the exact check below and the MILP is
/// asked as before; nothing is claimed from floating point except infeasibility, which the
/// MILP's own first relaxation would report the same way.
pub(crate) fn relaxation(
    backend: Backend,
    base: &Base,
    deadline: Option<Instant>,
) -> Result<Relaxation, Failure> {
    if base.lo.is_empty() {
        return Ok(Relaxation::Unused);
    }
    let Some((lo, hi)) = boxed_bounds(base, &[]) else {
        return Ok(Relaxation::Infeasible);
    };
    let mut formulation = Formulation::relaxed(&lo, &hi);
    if !formulation.add_rows(&base.rows, &lo, &hi) {
        return Ok(Relaxation::Infeasible);
    }
    let objective: Expression = formulation.x.iter().copied().sum();
    let seconds = seconds_left(deadline)?;
    let values = match formulation.solve(backend, objective, seconds)? {
        Ok(values) => values,
        Err(ResolutionError::Infeasible) => return Ok(Relaxation::Infeasible),
        Err(_) => return Ok(Relaxation::Unused),
    };
    let mut fractions = Vec::with_capacity(values.len());
    let mut denominator: i64 = 1;
    for &v in &values {
        let Some((n, d)) = small_fraction(v) else {
            return Ok(Relaxation::Unused);
        };
        denominator = lcm(denominator, d);
        if denominator > RELAXATION_DENOMINATOR * RELAXATION_DENOMINATOR {
            return Ok(Relaxation::Unused);
        }
        fractions.push((n, d));
    }
    for scale in [denominator, 2 * denominator] {
        let point: Option<Vec<i64>> = fractions
            .iter()
            .map(|&(n, d)| n.checked_mul(scale / d).filter(|x| x.abs() < VALUE_CAP))
            .collect();
        if let Some(point) = point.filter(|p| meets(base, p)) {
            return Ok(Relaxation::Scaled(point));
        }
    }
    Ok(Relaxation::Unused)
}

/// `v` as `n / d` with `d` at most [`RELAXATION_DENOMINATOR`], if it is one within 1e-7.
fn small_fraction(v: f64) -> Option<(i64, i64)> {
    if !v.is_finite() || v.abs() >= VALUE_CAP as f64 {
        return None;
    }
    (1..=RELAXATION_DENOMINATOR).find_map(|d| {
        let n = (v * d as f64).round();
        ((v - n / d as f64).abs() < 1e-7).then_some((n as i64, d))
    })
}

fn lcm(a: i64, b: i64) -> i64 {
    let gcd = |mut x: i64, mut y: i64| {
        while y != 0 {
            (x, y) = (y, x % y);
        }
        x
    };
    a / gcd(a, b) * b
}

/// Whether `x` meets every bound and row of `base`, in integers.
fn meets(base: &Base, x: &[i64]) -> bool {
    let bounded = x
        .iter()
        .zip(base.lo.iter().zip(&base.hi))
        .all(|(v, (l, h))| l <= v && v <= h);
    bounded && base.rows.iter().all(|row| row.holds(x))
}

/// The seconds left until `deadline` (`None`: no deadline), or the time limit if none is.
fn seconds_left(deadline: Option<Instant>) -> Result<Option<f64>, Failure> {
    let Some(d) = deadline else { return Ok(None) };
    let left = d.saturating_duration_since(Instant::now()).as_secs_f64();
    if left <= 0.0 {
        return Err(Failure::TimeLimit);
    }
    Ok(Some(left))
}

/// How long a query with unbounded variables may run when the caller set no deadline (see
/// [`solve`]); up to about a gigabyte of branch and bound at the rate measured on microlp (0.9 GB/s).
pub const UNBOUNDED_QUERY_BUDGET: std::time::Duration = std::time::Duration::from_secs(1);

/// How long a query whose variables are all bounded may run when the caller set no deadline
/// (see [`solve`]). On the real models of `BENCHMARKS.md` no query takes a tenth of it.
pub const BOUNDED_QUERY_BUDGET: std::time::Duration = std::time::Duration::from_secs(5);

/// `base` with every variable that has no upper bound (and no box giving one) capped at the
/// largest number of the query plus [`FEASIBILITY_CAP_MARGIN`]; `None` if there is none.
fn capped(base: &Base, boxes: &[(usize, i64, i64)]) -> Option<Base> {
    let unbounded = |i: usize| {
        base.hi[i] >= VALUE_CAP && !boxes.iter().any(|&(j, _, b)| j == i && b < VALUE_CAP)
    };
    if !(0..base.hi.len()).any(unbounded) {
        return None;
    }
    let finite = |v: i64| v.abs() < VALUE_CAP;
    let largest = base
        .lo
        .iter()
        .chain(&base.hi)
        .copied()
        .chain(boxes.iter().flat_map(|&(_, a, b)| [a, b]))
        .chain(base.rows.iter().map(|r| r.constant))
        .filter(|&v| finite(v))
        .map(i64::abs)
        .max()
        .unwrap_or(0);
    let cap = largest
        .saturating_add(FEASIBILITY_CAP_MARGIN)
        .min(VALUE_CAP);
    let mut capped = base.clone();
    for i in 0..capped.hi.len() {
        if unbounded(i) {
            capped.hi[i] = cap.max(capped.lo[i]);
        }
    }
    Some(capped)
}

/// One query: the base problem within `boxes`, at most `count.max` members of each of
/// `counts` outside their ranges, towards `goal`, by `deadline`. `Ok(None)` when it has no
/// integer point (some of it is seen before the backend is asked).
fn solve_once(
    backend: Backend,
    base: &Base,
    boxes: &[(usize, i64, i64)],
    counts: &[CountLimit],
    goal: &Goal,
    deadline: Option<Instant>,
) -> Result<Option<Vec<i64>>, Failure> {
    let Some((lo, hi)) = boxed_bounds(base, boxes) else {
        return Ok(None);
    };
    let mut formulation = Formulation::new(&lo, &hi);
    if !formulation.add_rows(&base.rows, &lo, &hi) {
        return Ok(None);
    }
    let Some(indicator_sets) = formulation.add_count_limits(counts, &lo, &hi) else {
        return Ok(None);
    };
    let objective = formulation.objective(goal, &indicator_sets);
    let seconds = seconds_left(deadline)?;
    match formulation.solve(backend, objective, seconds)? {
        Ok(values) => Ok(Some(values.iter().map(|v| v.round() as i64).collect())),
        Err(ResolutionError::Infeasible) => Ok(None),
        Err(ResolutionError::Other(m)) if m.contains("Time limit") => Err(Failure::TimeLimit),
        Err(e) => {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                Err(Failure::TimeLimit)
            } else {
                Err(Failure::Backend(e.to_string()))
            }
        }
    }
}

/// Each variable's bounds, capped at [`VALUE_CAP`] and narrowed by `boxes`; `None` when a box
/// leaves a variable no value.
fn boxed_bounds(base: &Base, boxes: &[(usize, i64, i64)]) -> Option<(Vec<i64>, Vec<i64>)> {
    let capped = |bounds: &[i64]| -> Vec<i64> {
        bounds
            .iter()
            .map(|&v| v.clamp(-VALUE_CAP, VALUE_CAP))
            .collect()
    };
    let (mut lo, mut hi) = (capped(&base.lo), capped(&base.hi));
    for &(i, a, b) in boxes {
        lo[i] = lo[i].max(a);
        hi[i] = hi[i].min(b);
    }
    let empty = lo.iter().zip(&hi).any(|(l, h)| l > h);
    (!empty).then_some((lo, hi))
}

/// `v`, an integer variable when `integer`.
fn whole(v: good_lp::VariableDefinition, integer: bool) -> good_lp::VariableDefinition {
    if integer {
        v.integer()
    } else {
        v
    }
}

/// The query as good_lp builds it: one integer variable per problem variable (`x`), the
/// helper variables added on the way, and the constraints.
struct Formulation {
    vars: ProblemVariables,
    x: Vec<good_lp::Variable>,
    constraints: Vec<good_lp::Constraint>,
    /// False for the linear relaxation: every variable, parity halves included, real.
    integer: bool,
}

impl Formulation {
    fn new(lo: &[i64], hi: &[i64]) -> Formulation {
        Formulation::with(lo, hi, true)
    }

    fn relaxed(lo: &[i64], hi: &[i64]) -> Formulation {
        Formulation::with(lo, hi, false)
    }

    fn with(lo: &[i64], hi: &[i64], integer: bool) -> Formulation {
        let mut vars = ProblemVariables::new();
        let x = lo
            .iter()
            .zip(hi)
            .map(|(&l, &h)| vars.add(whole(variable().min(l as f64).max(h as f64), integer)))
            .collect();
        Formulation {
            vars,
            x,
            constraints: Vec::new(),
            integer,
        }
    }

    /// The block's rows; a parity row becomes `Σ c·x − constant = 2·half`. False when a parity
    /// row's sum cannot reach an allowed value within the bounds (no point then).
    fn add_rows(&mut self, rows: &[LocalRow], lo: &[i64], hi: &[i64]) -> bool {
        for row in rows {
            let mut e = Expression::with_capacity(row.terms.len() + 1);
            for &(c, v) in &row.terms {
                e.add_mul(c as f64, self.x[v]);
            }
            let k = row.constant as f64;
            let constraint = match row.relation {
                RowRelation::Eq => e.eq(k),
                RowRelation::Le => e.leq(k),
                RowRelation::Ge => e.geq(k),
                RowRelation::Even => {
                    // Σ c·x − constant = 2·half, half an integer within what the bounds allow.
                    let (min, max) = sum_range(&row.terms, lo, hi);
                    let c = row.constant as i128;
                    let cap = VALUE_CAP as i128;
                    // ⌈(min − c)/2⌉ ≤ half ≤ ⌊(max − c)/2⌋
                    let half_lo = min.map_or(-cap, |m| (m - c + 1).div_euclid(2)).max(-cap) as f64;
                    let half_hi = max.map_or(cap, |m| (m - c).div_euclid(2)).min(cap) as f64;
                    if half_lo > half_hi {
                        return false;
                    }
                    let half = self
                        .vars
                        .add(whole(variable().min(half_lo).max(half_hi), self.integer));
                    e.add_mul(-2.0, half);
                    e.eq(k)
                }
            };
            self.constraints.push(constraint);
        }
        true
    }

    /// Each limit's binary indicators (1: the member may leave its range), at most `max` of
    /// them set, big-M from the member's own bounds. `None` when more members than allowed
    /// cannot be inside their ranges at all.
    fn add_count_limits(
        &mut self,
        counts: &[CountLimit],
        lo: &[i64],
        hi: &[i64],
    ) -> Option<Vec<Vec<good_lp::Variable>>> {
        let mut indicator_sets = Vec::with_capacity(counts.len());
        for count in counts {
            let mut indicators = Vec::new();
            let mut forced_outside = 0usize;
            for &(i, a, b) in &count.members {
                let (a, b) = (a.max(lo[i]), b.min(hi[i]));
                if a > b {
                    forced_outside += 1;
                    continue;
                }
                if a <= lo[i] && b >= hi[i] {
                    continue; // always inside
                }
                let y = self.vars.add(variable().binary());
                let x = self.x[i];
                // y = 0 ⇒ a ≤ x ≤ b; y = 1 leaves x anywhere within its bounds.
                if a > lo[i] {
                    self.constraints
                        .push((x + (a - lo[i]) as f64 * y).geq(a as f64));
                }
                if b < hi[i] {
                    self.constraints
                        .push((x - (hi[i] - b) as f64 * y).leq(b as f64));
                }
                indicators.push(y);
            }
            if forced_outside > count.max {
                return None;
            }
            let room = (count.max - forced_outside) as f64;
            if !indicators.is_empty() {
                let total: Expression = indicators.iter().copied().sum();
                self.constraints.push(total.leq(room));
            }
            indicator_sets.push(indicators);
        }
        Some(indicator_sets)
    }

    /// What to minimise: nothing, the members of one count limit outside their ranges, or the
    /// weighted distances to targets (each `d ≥ |x − target|`).
    fn objective(&mut self, goal: &Goal, indicator_sets: &[Vec<good_lp::Variable>]) -> Expression {
        match goal {
            Goal::Feasible => Expression::from(0.0),
            Goal::FewestOutside(index) => indicator_sets
                .get(*index)
                .map(|ys| ys.iter().copied().sum())
                .unwrap_or_else(|| Expression::from(0.0)),
            Goal::Closest(targets) => {
                let mut e = Expression::from(0.0);
                for &(i, target, weight) in targets {
                    let d = self.vars.add(variable().min(0.0));
                    self.constraints.push((d - self.x[i]).geq(-target));
                    self.constraints.push((d + self.x[i]).geq(target));
                    e.add_mul(weight, d);
                }
                e
            }
        }
    }

    /// Hand the query to `backend`, with `seconds` to answer: the values of `x`, or what the
    /// backend said instead. `Err` only for what stops the query before an answer (the memory
    /// budget, a backend option refused).
    fn solve(
        self,
        backend: Backend,
        objective: Expression,
        seconds: Option<f64>,
    ) -> Result<Result<Vec<f64>, ResolutionError>, Failure> {
        let Formulation {
            vars,
            x,
            constraints,
            ..
        } = self;
        let unsolved = vars.minimise(objective);
        match backend {
            Backend::Microlp => {
                let mut model = unsolved.using(good_lp::microlp);
                if let Some(s) = seconds {
                    model = good_lp::WithTimeLimit::with_time_limit(model, s);
                }
                for c in constraints {
                    model.add_constraint(c);
                }
                let solve = move || {
                    model.solve().and_then(|s| {
                        time_limit_is_failure(&s).map(|()| x.iter().map(|&v| s.value(v)).collect())
                    })
                };
                within_memory_budget(solve)
            }
            #[cfg(feature = "highs")]
            Backend::Highs => {
                let mut model = unsolved
                    .using(good_lp::highs)
                    .set_threads(1)
                    .set_parallel(good_lp::solvers::highs::HighsParallelType::Off);
                if let Some(s) = seconds {
                    model = model.set_time_limit(s);
                }
                model = model
                    .set_mip_rel_gap(0.0)
                    .map_err(|e| Failure::Backend(e.to_string()))?;
                for c in constraints {
                    model.add_constraint(c);
                }
                Ok(model.solve().and_then(|s| {
                    time_limit_is_failure(&s).map(|()| x.iter().map(|&v| s.value(v)).collect())
                }))
            }
        }
    }
}

/// How much one microlp query may grow the process: its branch and bound keeps every open
/// node with a copy of its bound changes, so on a problem it cannot close it grows without end
/// (0.9 GB/s measured) even under a time limit.
pub const MEMORY_BUDGET_BYTES: u64 = 2 << 30;

/// Run `solve` on a thread of its own while this one watches the process's resident memory;
/// past [`MEMORY_BUDGET_BYTES`] of growth the query is abandoned ([`Failure::Undecided`]): the
/// thread runs on until its own time limit (every query that can grow without end has one, see
/// [`solve`]) or the process ends, and its memory is no longer used for anything new.
fn within_memory_budget<T: Send + 'static>(
    solve: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Failure> {
    let Some(start) = resident_bytes() else {
        return Ok(solve());
    };
    let (tx, rx) = std::sync::mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("meshc-milp".into())
        .spawn(move || {
            let _ = tx.send(solve());
        });
    if spawned.is_err() {
        return Err(Failure::Backend(
            "cannot start a thread for the MILP query".into(),
        ));
    }
    loop {
        match rx.recv_timeout(std::time::Duration::from_millis(20)) {
            Ok(answer) => return Ok(answer),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                // The query panicked; its message is already with the panic hook.
                return Err(Failure::Backend("the MILP backend crashed".into()));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if resident_bytes()
                    .is_some_and(|now| now.saturating_sub(start) > MEMORY_BUDGET_BYTES)
                {
                    return Err(Failure::Undecided);
                }
            }
        }
    }
}

/// The process's resident set in bytes (Linux; `None` elsewhere, where queries are unwatched).
fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// A solution stopped by the time limit may not be optimal: treat it as running out of time.
fn time_limit_is_failure(s: &impl Solution) -> Result<(), ResolutionError> {
    match s.status() {
        good_lp::solvers::SolutionStatus::Optimal => Ok(()),
        _ => Err(ResolutionError::Other("Time limit reached")),
    }
}

/// The least and greatest value of Σ c·x over the box, `None` where unbounded.
pub(crate) fn sum_range(
    terms: &[(i64, usize)],
    lo: &[i64],
    hi: &[i64],
) -> (Option<i128>, Option<i128>) {
    let mut min = Some(0i128);
    let mut max = Some(0i128);
    for &(c, v) in terms {
        let (a, b) = (lo[v] as i128 * c as i128, hi[v] as i128 * c as i128);
        let (small, large) = if c >= 0 { (a, b) } else { (b, a) };
        let unbounded_low = (c > 0 && lo[v] <= -VALUE_CAP) || (c < 0 && hi[v] >= VALUE_CAP);
        let unbounded_high = (c > 0 && hi[v] >= VALUE_CAP) || (c < 0 && lo[v] <= -VALUE_CAP);
        min = if unbounded_low {
            None
        } else {
            min.map(|m| m + small)
        };
        max = if unbounded_high {
            None
        } else {
            max.map(|m| m + large)
        };
    }
    (min, max)
}
