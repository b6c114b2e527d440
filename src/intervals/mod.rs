//! Interval assignment: how many mesh edges each curve gets (paper §3).
//!
//! In: the [`Model`], its [`Corners`] and [`IntervalOptions`]. Out: an [`Assignment`] (one count
//! per curve, every scheme rule, bound and `constrain` satisfied, the soft curves' deviation
//! vector lexicographically least) or diagnostics: E0501 when a group of coupled curves has no
//! assignment (exit 3), E0502/W0501 for the time limit, E0901/E0902 for internal failures.
//!
//! The stage: [`assemble`] turns model and layouts into a [`problem::Problem`] (rows with
//! origins), [`problem::Problem::blocks`] splits it into independent groups, [`dispatch`] solves
//! each one in a fixed order (first the direct methods, each its own module here: `chain`,
//! `ideal`, `parity` with `tjoin`, `star`, `network`, `bidirected`, `relax`; then the MILP
//! method of [`general`]) (no thread pool: the answer cannot depend on the number of
//! threads), and [`check`] re-evaluates every rule from the model before anything is printed.
//! With a time limit the solve runs on a worker thread that is abandoned at the deadline (a MILP
//! call cannot always be interrupted); the best complete assignment found so far is then
//! reported with a warning.
//!
//! Size: the exact path is the default for blocks of up to [`EXACT_COMFORT`] soft curves (see
//! `docs/solver.md` for the measurements); larger blocks are still solved exactly, with a
//! warning that it may take long.

pub mod assemble;
mod bidirected;
pub mod certificate;
mod chain;
pub mod check;
pub mod contradiction;
pub mod dispatch;
pub mod explain;
pub mod general;
mod ideal;
mod matching;
pub mod milp;
mod network;
pub mod objective;
mod parity;
pub mod problem;
mod proximity;
mod relax;
mod star;
#[cfg(test)]
pub(crate) mod testing;
#[cfg(test)]
mod tests;
mod tjoin;

use crate::codes::Code;
use crate::corners::Corners;
use crate::diagnostic::{Diagnostic, Label};
use crate::model::{CurveId, Firmness, Model, SurfaceId};
use crate::source::Span;
pub use milp::Backend;
use num_traits::ToPrimitive;
pub use objective::{Level, ObjectiveKind};
use problem::{Block, Cause, Goal, Problem, RowRelation, VarKind};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub use general::EXACT_COMFORT;

/// At most this many seconds go into explaining each infeasible block.
pub const EXPLAIN_SECONDS: u64 = 10;

/// Everything that changes what the stage computes.
#[derive(Debug, Clone, Copy, Default)]
pub struct IntervalOptions {
    pub objective: ObjectiveKind,
    /// `--time-limit`: wall-clock time for the whole stage (what its messages say).
    pub time_limit: Option<Duration>,
    /// When the stage must end: the command's start plus its budget, shared by every round of
    /// `auto` choosing again (`crate::assign_intervals`). Without it, the stage's own start
    /// plus `time_limit`.
    pub deadline: Option<Instant>,
    pub backend: Backend,
    /// Run the exact general path on every block, none of the direct methods: for comparing
    /// them with it (tests, benchmarks); the answer is the same, only slower.
    pub general_only: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The lexicographic optimum.
    Solved,
    /// Feasible, but the time limit stopped the search for the optimum.
    TimeLimit,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Solved => "solved",
            Status::TimeLimit => "time_limit",
        }
    }
}

/// What the stage is doing, for a progress display. Blocks are numbered from 1.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// The direct methods on block `block` of `blocks` independent blocks.
    Direct { block: usize, blocks: usize },
    /// The general search on block `block` of `blocks` (`curves` soft curves); `worst` is the
    /// worst deviation of its best point so far.
    Search {
        block: usize,
        blocks: usize,
        curves: usize,
        worst: Option<Level>,
    },
    /// Explaining infeasible block `block` of `blocks`.
    Explain { block: usize, blocks: usize },
    /// The checker re-evaluates every rule.
    Check,
    /// `auto` chooses again (round `round`, from 1) and the model is solved again.
    Round { round: usize },
}

/// Someone told what the stage is doing ([`Step`]): the CLI's progress bar. The stage calls it
/// from its worker threads and never waits for it, so it must be cheap.
pub trait Observe: Send + Sync {
    fn step(&self, step: Step);
}

/// An [`Observe`] to tell, or nobody (the default): what `Options` carries.
#[derive(Clone, Default)]
pub struct Observer(Option<Arc<dyn Observe>>);

impl Observer {
    pub fn new(observe: Arc<dyn Observe>) -> Observer {
        Observer(Some(observe))
    }

    pub fn step(&self, step: Step) {
        if let Some(o) = &self.0 {
            o.step(step);
        }
    }
}

impl std::fmt::Debug for Observer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Observer(Some)"
        } else {
            "Observer(None)"
        })
    }
}

/// What the stage answers: the assignment, or the diagnostics that say why there is none and,
/// when the rules contradict, which surfaces' layouts wrote rules of the contradiction.
#[derive(Debug, Default)]
pub struct Answer {
    pub assignment: Option<Assignment>,
    pub diagnostics: Vec<Diagnostic>,
    /// The surfaces whose scheme rows ([`problem::Cause::scheme_surface`]) are in a reason for
    /// no assignment: a constant rule that can never hold, an explanation's rows, or every row
    /// of a block no explanation was found for. In source order, each once; empty when the
    /// stage did not find the rules contradictory. `auto` chooses again among these
    /// (`corners::revisit`); the diagnostics' spans are only for showing the reason.
    pub infeasible_surfaces: Vec<SurfaceId>,
}

impl Answer {
    /// No assignment, for a reason that is not a contradiction of the rules (a deadline, an
    /// internal failure).
    fn none(diagnostics: Vec<Diagnostic>) -> Answer {
        Answer {
            assignment: None,
            diagnostics,
            infeasible_surfaces: Vec::new(),
        }
    }

    /// The assignment and the diagnostics, as [`assign`] returns them.
    pub fn into_pair(self) -> (Option<Assignment>, Vec<Diagnostic>) {
        (self.assignment, self.diagnostics)
    }
}

/// The surfaces whose layouts wrote any of `rows`, in source order, each once.
fn scheme_surfaces(problem: &Problem, rows: impl IntoIterator<Item = usize>) -> Vec<SurfaceId> {
    let mut surfaces: Vec<SurfaceId> = rows
        .into_iter()
        .filter_map(|r| problem.rows.get(r)?.origin.cause.scheme_surface())
        .collect();
    surfaces.sort_unstable();
    surfaces.dedup();
    surfaces
}

/// The stage's output.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    pub status: Status,
    pub objective: ObjectiveKind,
    /// One count per curve, in curve order.
    pub intervals: Vec<i64>,
    /// One value per problem variable (curves first, then any pieces).
    pub values: Vec<i64>,
    /// What is proven about the assignment.
    pub proof: Proof,
    /// Where each node-map surface's pieces start in `values`, sorted by surface
    /// ([`assemble::piece_bases`]; see [`Assignment::piece_base`]).
    pub piece_bases: Vec<(SurfaceId, usize)>,
}

/// How one independent block was settled.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSummary {
    pub method: dispatch::Method,
    /// The method finished: the block's values are its exact optimum.
    pub exact: bool,
    pub variables: usize,
    pub soft_curves: usize,
    /// For a block settled without proof: a proven lower bound on its optimum's worst deviation.
    pub bound: Option<Level>,
}

/// What is proven about an assignment: whether it is the exact optimum of `docs/solver.md`, a
/// proven lower bound on the optimum's worst deviation (under the chosen objective), and how
/// each block was settled (in block order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Proof {
    pub exact: bool,
    pub lower_bound: Option<Level>,
    pub blocks: Vec<BlockSummary>,
}

impl Proof {
    /// How many blocks each method settled, and how many of those are exact.
    pub fn by_method(&self) -> Vec<(dispatch::Method, usize, usize)> {
        dispatch::Method::ALL
            .iter()
            .map(|&m| {
                let of = self.blocks.iter().filter(|b| b.method == m);
                let exact = of.clone().filter(|b| b.exact).count();
                (m, of.count(), exact)
            })
            .filter(|&(_, n, _)| n > 0)
            .collect()
    }
}

/// How far one soft curve is from its goal, both ways of measuring.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveDeviation {
    pub curve: CurveId,
    pub goal: f64,
    pub intervals: i64,
    pub relative: Level,
    pub ratio: Level,
}

impl Assignment {
    /// The index in [`Assignment::values`] of the first piece of `surface`'s node map; `None`
    /// unless the surface has one.
    pub fn piece_base(&self, surface: SurfaceId) -> Option<usize> {
        let i = self
            .piece_bases
            .binary_search_by_key(&surface, |&(s, _)| s)
            .ok()?;
        Some(self.piece_bases[i].1)
    }

    /// The soft curves' deviations, in curve order (hard and don't-care curves have none).
    pub fn deviations(&self, model: &Model) -> Vec<CurveDeviation> {
        (0..model.curves.len())
            .filter(|&i| model.curves[i].firmness == Firmness::Soft)
            .filter_map(|i| self.deviation_of(model, i))
            .collect()
    }

    /// Curve `i`'s deviations, exactly (`None` without a goal).
    fn deviation_of(&self, model: &Model, i: usize) -> Option<CurveDeviation> {
        let goal = Goal::from_f64(model.curves[i].goal?)?;
        let x = *self.intervals.get(i)?;
        Some(CurveDeviation {
            curve: CurveId(i),
            goal: goal.value,
            intervals: x,
            relative: objective::deviation(ObjectiveKind::Relative, &goal.exact, x),
            ratio: objective::deviation(ObjectiveKind::Ratio, &goal.exact, x),
        })
    }

    /// The largest relative deviation (0 with no soft curve) and the largest ratio (1).
    pub fn maxima(&self, model: &Model) -> (Level, Level) {
        (
            self.largest(model, ObjectiveKind::Relative)
                .unwrap_or_else(|| Level::best(ObjectiveKind::Relative)),
            self.largest(model, ObjectiveKind::Ratio)
                .unwrap_or_else(|| Level::best(ObjectiveKind::Ratio)),
        )
    }

    /// The largest deviation under `kind`, exactly: floats pick the few curves that can be the
    /// largest (within a billionth of the float maximum), fractions decide among them.
    fn largest(&self, model: &Model, kind: ObjectiveKind) -> Option<Level> {
        let approx = self.approximate(model, kind);
        let top = approx.iter().map(|a| a.1).fold(f64::NEG_INFINITY, f64::max);
        approx
            .iter()
            .filter(|a| near_or_above(a.1, top))
            .filter_map(|a| self.exact_deviation(model, a.0, kind))
            .max()
    }

    /// Each soft curve's deviation under `kind` as a float (infinite for a ratio at 0).
    fn approximate(&self, model: &Model, kind: ObjectiveKind) -> Vec<(usize, f64)> {
        model
            .curves
            .iter()
            .enumerate()
            .filter(|(_, c)| c.firmness == Firmness::Soft)
            .filter_map(|(i, c)| {
                let g = c.goal.filter(|g| g.is_finite() && *g > 0.0)?;
                let x = *self.intervals.get(i)? as f64;
                Some((
                    i,
                    match kind {
                        ObjectiveKind::Relative => (x - g).abs() / g,
                        ObjectiveKind::Ratio if x <= 0.0 => f64::INFINITY,
                        ObjectiveKind::Ratio => (x / g).max(g / x),
                    },
                ))
            })
            .collect()
    }

    fn exact_deviation(&self, model: &Model, i: usize, kind: ObjectiveKind) -> Option<Level> {
        let goal = Goal::from_f64(model.curves[i].goal?)?;
        Some(objective::deviation(kind, &goal.exact, self.intervals[i]))
    }

    /// The `n` soft curves furthest from their goals under the chosen objective (ties in curve
    /// order).
    pub fn worst(&self, model: &Model, n: usize) -> Vec<CurveDeviation> {
        let mut approx = self.approximate(model, self.objective);
        approx.sort_by(|a, b| b.1.total_cmp(&a.1));
        // Every curve that could be among the first n exactly: down to the n-th float, less a
        // billionth.
        let Some(&(_, nth)) = approx.get(n.saturating_sub(1)).or(approx.last()) else {
            return Vec::new();
        };
        let mut d: Vec<CurveDeviation> = approx
            .iter()
            .filter(|a| near_or_above(a.1, nth))
            .filter_map(|a| self.deviation_of(model, a.0))
            .collect();
        let key = |c: &CurveDeviation| match self.objective {
            ObjectiveKind::Relative => c.relative.clone(),
            ObjectiveKind::Ratio => c.ratio.clone(),
        };
        d.sort_by(|a, b| key(b).cmp(&key(a)).then(a.curve.cmp(&b.curve)));
        d.truncate(n);
        d
    }
}

/// Whether a float deviation may equal or exceed `reference` once computed exactly.
fn near_or_above(value: f64, reference: f64) -> bool {
    value >= reference || (reference - value) <= 1e-9 * reference.abs().max(1e-12)
}

/// What the worker has found so far.
#[derive(Debug)]
struct Progress {
    best: Vec<Option<Vec<i64>>>,
    /// Blocks whose optimum (not only a point) is in `best`.
    optimal: Vec<bool>,
    infeasible: Vec<usize>,
    failure: Option<String>,
    /// A block whose search was given up without a deadline ([`milp::Failure::Undecided`])
    /// before it had any point.
    undecided: Option<usize>,
    /// Blocks whose search for the optimum was given up so, each with the fast method whose
    /// point is kept in `best` and the proven lower bound on its worst deviation.
    gave_up: Vec<(usize, dispatch::Method, Level)>,
    finished: bool,
}

impl Progress {
    /// Block `b` stopped the worker with `failure` (the deadline leaves nothing to record).
    /// Blocks run in parallel, so of two undecided blocks the first in block order is named.
    fn stopped(&mut self, b: usize, failure: &milp::Failure) {
        match failure {
            milp::Failure::TimeLimit => {}
            milp::Failure::Undecided => {
                self.undecided = Some(self.undecided.map_or(b, |u| u.min(b)))
            }
            milp::Failure::Backend(m) => self.failure = Some(m.clone()),
        }
    }
}

/// Where the worker starts for one block.
#[derive(Debug, Clone)]
enum Start {
    /// Decided before the search (a direct method's answer, or the point of a large block no
    /// direct method proves): nothing to search.
    Done(Option<Vec<i64>>),
    /// A valid point no direct method proves optimal, the method that found it and the proven
    /// lower bound on the optimum's worst deviation: the general path looks for the optimum.
    From(Vec<i64>, dispatch::Method, Level),
    /// No direct method applies: the general path finds a point, then the optimum.
    Nothing,
}

/// Solve every block: first a feasible point for each (so a deadline still finds a complete
/// assignment), then each one's optimum. Blocks are solved on up to [`threads`] threads; each
/// block's answer goes to its own slot, so the result does not depend on their number.
fn solve_blocks(
    problem: &Problem,
    blocks: &[Block],
    start: &[Start],
    settings: general::Settings,
    improve_until: Option<Instant>,
    progress: &Mutex<Progress>,
    observer: &Observer,
) {
    let update = |f: &mut dyn FnMut(&mut Progress)| {
        let mut p = progress.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut p);
    };
    // The direct methods ran before: the general path alone from here.
    let settings = general::Settings {
        general_only: true,
        ..settings
    };
    // What the direct methods found is in `progress` already (see [`run`]).
    let open: Vec<usize> = (0..start.len())
        .filter(|&b| matches!(start[b], Start::From(..) | Start::Nothing))
        .collect();
    // A failure stops every thread; the deadline stops each at its next query.
    let stop = |b: usize, failure: milp::Failure| {
        update(&mut |p| p.stopped(b, &failure));
        false
    };
    let unseeded: Vec<usize> = open
        .iter()
        .copied()
        .filter(|&b| matches!(start[b], Start::Nothing))
        .collect();
    let soft = |b: usize| problem.soft_curves(&blocks[b]);
    let searching = |b: usize, worst: Option<Level>| {
        observer.step(Step::Search {
            block: b + 1,
            blocks: blocks.len(),
            curves: soft(b),
            worst,
        })
    };
    let seeded = in_parallel(&unseeded, |b| {
        searching(b, None);
        match dispatch::feasible_point(problem, &blocks[b], settings) {
            Ok(Some(x)) => update(&mut |p| p.best[b] = Some(x.clone())),
            Ok(None) => update(&mut |p| p.infeasible.push(b)),
            Err(f) => return stop(b, f),
        }
        true
    });
    let infeasible = progress
        .lock()
        .map(|p| !p.infeasible.is_empty())
        .unwrap_or(true);
    if !seeded || infeasible {
        if seeded {
            update(&mut |p| p.finished = true);
        }
        return;
    }
    let vector = |b: usize, x: &[i64]| {
        objective::sorted_descending(
            blocks[b]
                .variables
                .iter()
                .zip(x)
                .filter_map(|(v, &xi)| {
                    let g = problem.variable(*v).goal.as_ref()?;
                    Some(objective::deviation(settings.objective, &g.exact, xi))
                })
                .collect(),
        )
    };
    // A point for every block may take until the deadline; the search for the optimum stops
    // earlier, so that the checker and the output still fit before the deadline.
    let settings = general::Settings {
        deadline: improve_until.or(settings.deadline),
        ..settings
    };
    let solved = in_parallel(&open, |b| {
        searching(b, None);
        // The search's first points can be worse than a fast method's: keep the better.
        let mut report = |x: &[i64]| {
            let mut worst = None;
            update(&mut |p| {
                if p.best[b]
                    .as_ref()
                    .is_none_or(|y| vector(b, x) < vector(b, y))
                {
                    p.best[b] = Some(x.to_vec());
                }
                worst = p.best[b]
                    .as_ref()
                    .and_then(|y| vector(b, y).first().cloned());
            });
            searching(b, worst);
        };
        match (
            dispatch::solve_block(problem, &blocks[b], settings, &mut report),
            &start[b],
        ) {
            (Ok(Some(x)), _) => update(&mut |p| {
                p.best[b] = Some(x.clone());
                p.optimal[b] = true;
            }),
            (Ok(None), _) => update(&mut |p| p.infeasible.push(b)),
            // A search that gives up without a deadline does not undo the block's point (a
            // fast method's, or the general path's own first one): the block keeps the best
            // found, not proven, and the other blocks go on.
            (Err(milp::Failure::Undecided), Start::From(_, method, bound)) => {
                update(&mut |p| p.gave_up.push((b, *method, bound.clone())))
            }
            (Err(milp::Failure::Undecided), Start::Nothing) => update(&mut |p| {
                p.gave_up.push((
                    b,
                    dispatch::Method::General,
                    Level::best(settings.objective),
                ))
            }),
            (Err(f), _) => return stop(b, f),
        }
        true
    });
    if solved {
        update(&mut |p| p.finished = true);
    }
}

/// `work(item)` for each of `items`, on up to [`threads`] threads that take the next item from
/// a shared counter. Once `work` returns false no further item is started; the result says
/// whether every item was worked through.
fn in_parallel(items: &[usize], work: impl Fn(usize) -> bool + Sync) -> bool {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
    let workers = threads().min(items.len());
    if workers <= 1 {
        return items.iter().all(|&i| work(i));
    }
    let (next, stopped) = (AtomicUsize::new(0), AtomicBool::new(false));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while !stopped.load(Relaxed) {
                    let Some(&item) = items.get(next.fetch_add(1, Relaxed)) else {
                        return;
                    };
                    if !work(item) {
                        stopped.store(true, Relaxed);
                    }
                }
            });
        }
    });
    !stopped.load(Relaxed)
}

/// Run the worker, on this thread or (with a deadline) on one that is abandoned when time is
/// up; returns what it found and whether it finished.
fn run(
    problem: &Arc<Problem>,
    blocks: &[Block],
    direct: &[Start],
    settings: general::Settings,
    improve_until: Option<Instant>,
    observer: &Observer,
) -> Progress {
    // The direct methods' points are recorded before any worker starts: a deadline that has
    // passed while they ran (the worker then gets no time at all) still finds them.
    let fresh = || {
        let mut p = Progress {
            best: vec![None; blocks.len()],
            optimal: vec![false; blocks.len()],
            infeasible: Vec::new(),
            failure: None,
            undecided: None,
            gave_up: Vec::new(),
            finished: false,
        };
        for (b, how) in direct.iter().enumerate() {
            match how {
                Start::Done(Some(x)) | Start::From(x, ..) => p.best[b] = Some(x.clone()),
                Start::Done(None) => p.infeasible.push(b),
                Start::Nothing => {}
            }
        }
        p
    };
    let Some(deadline) = settings.deadline else {
        let progress = Mutex::new(fresh());
        solve_blocks(problem, blocks, direct, settings, None, &progress, observer);
        return progress.into_inner().unwrap_or_else(|e| e.into_inner());
    };
    // The worker may outlive this call (it is abandoned at the deadline), so it holds the
    // problem too (shared: a copy was 40 MB at 100,000 curves) and owns copies of the rest.
    let progress = Arc::new(Mutex::new(fresh()));
    let (done_tx, done_rx) = std::sync::mpsc::channel();
    let worker_progress = Arc::clone(&progress);
    let worker_problem = Arc::clone(problem);
    let worker_blocks = blocks.to_vec();
    let worker_direct = direct.to_vec();
    let worker_observer = observer.clone();
    let spawned = std::thread::Builder::new()
        .name("meshc-intervals".into())
        .spawn(move || {
            solve_blocks(
                &worker_problem,
                &worker_blocks,
                &worker_direct,
                settings,
                improve_until,
                &worker_progress,
                &worker_observer,
            );
            let _ = done_tx.send(());
        });
    if spawned.is_err() {
        solve_blocks(
            problem,
            blocks,
            direct,
            settings,
            improve_until,
            &progress,
            observer,
        );
    } else {
        let left = deadline.saturating_duration_since(Instant::now());
        let _ = done_rx.recv_timeout(left);
    }
    let p = progress.lock().unwrap_or_else(|e| e.into_inner());
    Progress {
        best: p.best.clone(),
        optimal: p.optimal.clone(),
        infeasible: p.infeasible.clone(),
        failure: p.failure.clone(),
        undecided: p.undecided,
        gave_up: p.gave_up.clone(),
        finished: p.finished,
    }
}

/// Assign intervals to every curve.
pub fn assign(
    model: &Model,
    corners: &Corners,
    options: &IntervalOptions,
) -> (Option<Assignment>, Vec<Diagnostic>) {
    assign_with(model, corners, options, &mut |_| {})
}

/// [`assign`], handing each diagnostic known before the search starts (W0502) to `early` as
/// soon as it is known; they are also the first of the diagnostics returned.
pub fn assign_with(
    model: &Model,
    corners: &Corners,
    options: &IntervalOptions,
    early: &mut dyn FnMut(&Diagnostic),
) -> (Option<Assignment>, Vec<Diagnostic>) {
    assign_reusing(model, corners, options, early, None, &Observer::default())
}

/// The direct methods' answers for blocks already seen, so that solving a model again after a
/// change to a few surfaces (`auto` choosing again, `corners::revisit`) settles only the blocks
/// the change touched. A block is found again only when everything that decides its answer is
/// the same: the objective, its variables with their bounds and goals, and its rows.
#[derive(Debug, Default)]
pub struct BlockCache {
    answers: Mutex<std::collections::HashMap<Vec<i64>, Direct>>,
}

impl BlockCache {
    /// The block's key: every number that decides its answer; `None` (not cached) when a goal's
    /// fraction does not fit in machine integers.
    fn key(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Vec<i64>> {
        let mut key = vec![objective as i64, block.variables.len() as i64];
        for &v in &block.variables {
            let var = problem.variable(v);
            let (lo, hi) = var.range();
            key.extend([v.0 as i64, lo, hi]);
            match &var.goal {
                Some(g) => key.extend([1, g.exact.numer().to_i64()?, g.exact.denom().to_i64()?]),
                None => key.push(0),
            }
        }
        for &r in &block.rows {
            let row = &problem.rows[r];
            key.extend([row.relation as i64, row.constant, row.terms.len() as i64]);
            for &(c, v) in &row.terms {
                key.extend([c, v.0 as i64]);
            }
        }
        Some(key)
    }

    /// How many blocks' answers are kept.
    pub fn len(&self) -> usize {
        self.answers.lock().map_or(0, |a| a.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The block's answer, from the cache or [`dispatch::settle_until`]; an answer cut short by the
    /// deadline is not kept (a later round with more time would settle it further).
    fn settle(
        &self,
        problem: &Problem,
        block: &Block,
        objective: ObjectiveKind,
        deadline: Option<Instant>,
    ) -> Direct {
        let key = BlockCache::key(problem, block, objective);
        if let Some(k) = &key {
            let answers = self.answers.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(answer) = answers.get(k) {
                return answer.clone();
            }
        }
        let answer = dispatch::settle_until(problem, block, objective, deadline);
        let cut_short = deadline.is_some_and(|d| Instant::now() >= d);
        if let Some(k) = key.filter(|_| !cut_short) {
            let mut answers = self.answers.lock().unwrap_or_else(|e| e.into_inner());
            answers.insert(k, answer.clone());
        }
        answer
    }
}

/// [`assign_with`], reusing (and filling) `cache` for the direct methods' answers, and telling
/// `observer` what it is doing.
pub fn assign_reusing(
    model: &Model,
    corners: &Corners,
    options: &IntervalOptions,
    early: &mut dyn FnMut(&Diagnostic),
    cache: Option<&BlockCache>,
    observer: &Observer,
) -> (Option<Assignment>, Vec<Diagnostic>) {
    assign_answering(model, corners, options, early, cache, observer).into_pair()
}

/// [`assign_reusing`], answering also which surfaces' rows are in the reason when there is no
/// assignment ([`Answer::infeasible_surfaces`]): what the pipeline's `auto` rounds need.
pub fn assign_answering(
    model: &Model,
    corners: &Corners,
    options: &IntervalOptions,
    early: &mut dyn FnMut(&Diagnostic),
    cache: Option<&BlockCache>,
    observer: &Observer,
) -> Answer {
    let started = Instant::now();
    // Shared with the search's worker thread, which may outlive this call.
    let problem = Arc::new(assemble::assemble(model, corners));
    let failing = problem.failing_constant_rows();
    if !failing.is_empty() {
        return constant_rows_fail(model, &problem, &failing);
    }
    let mut diagnostics = Vec::new();
    let blocks = problem.blocks();
    let soft_in = |b: &Block| problem.soft_curves(b);
    let deadline = options
        .deadline
        .or_else(|| options.time_limit.map(|t| started + t));
    // Under a deadline the searches (the direct methods, then the general path on what they
    // leave) stop in time for the checker and the output to follow by it.
    let searches_end = deadline.map(|d| searches_deadline(d, problem.variables.len()));
    // Direct answers first: they decide the large-block warning.
    let settled = if options.general_only {
        vec![None; blocks.len()]
    } else {
        settle_all(
            &problem,
            &blocks,
            options.objective,
            searches_end,
            cache,
            observer,
        )
    };
    let mut methods: Vec<Option<(dispatch::Method, Option<Vec<i64>>)>> = Vec::new();
    let mut unproven = Vec::new();
    for s in settled {
        let (exact, rest) = match s {
            Some(dispatch::Settlement::Exact(m, a)) => (Some((m, a)), None),
            Some(dispatch::Settlement::Unproven(m, x, bound)) => (None, Some((m, x, bound))),
            None => (None, None),
        };
        methods.push(exact);
        unproven.push(rest);
    }
    let mut direct: Vec<Start> = methods
        .iter()
        .zip(&unproven)
        .map(|(m, u)| match (m, u) {
            (Some((_, a)), _) => Start::Done(a.clone()),
            (None, Some((m, x, bound))) => Start::From(x.clone(), *m, bound.clone()),
            (None, None) => Start::Nothing,
        })
        .collect();
    // A block too large for the general path that a fast method settles without proving it
    // optimal: its point is used, with what is proven (the worst deviation, for parity).
    let mut approximated: Vec<Option<(dispatch::Method, Level)>> = vec![None; blocks.len()];
    for (b, block) in blocks.iter().enumerate() {
        if soft_in(block) <= EXACT_COMFORT {
            continue;
        }
        let Some((method, x, worst)) = unproven[b].take() else {
            continue;
        };
        let bound = block_bound(&problem, block, options.objective).max(worst);
        let names = group_names(model, &problem, block);
        let how = match method {
            dispatch::Method::Parity => "the fast parity method",
            dispatch::Method::Bidirected => "walks and cycles of its bidirected graph",
            _ => "a repair of its network relaxation",
        };
        diagnostics.push(
            Diagnostic::new(
                Code::W0502,
                format!(
                    "{} coupled soft curves settled by {how} without a proof of optimality: the optimum's worst deviation is at least {}",
                    soft_in(block),
                    bound,
                ),
                Label::new(names.span, "this group is solved as one"),
            )
            .with_help("the assignment meets every rule; `meshc solve` reports how far it can be from the optimum"),
        );
        direct[b] = Start::Done(Some(x));
        approximated[b] = Some((method, bound));
    }
    if let Some(largest) = blocks
        .iter()
        .zip(&direct)
        .filter(|(_, d)| !matches!(d, Start::Done(_)))
        .map(|(b, _)| b)
        .max_by_key(|b| soft_in(b))
        .filter(|b| soft_in(b) > EXACT_COMFORT)
    {
        let names = group_names(model, &problem, largest);
        diagnostics.push(
            Diagnostic::new(
                Code::W0502,
                format!(
                    "{} coupled soft curves that no fast method settles: the exact solver may take long beyond {EXACT_COMFORT}",
                    soft_in(largest)
                ),
                Label::new(names.span, "this group is solved as one"),
            )
            .with_help("use --time-limit to get the best assignment found in a given time, with a proven bound"),
        );
    }
    let settings = general::Settings {
        objective: options.objective,
        backend: options.backend,
        deadline,
        general_only: options.general_only,
    };
    diagnostics.iter().for_each(&mut *early);
    let outcome = run(&problem, &blocks, &direct, settings, searches_end, observer);
    let summaries: Vec<BlockSummary> = blocks
        .iter()
        .zip(&methods)
        .zip(approximated)
        .map(|((b, m), approx)| BlockSummary {
            method: match (m, &approx) {
                (Some((m, _)), _) => *m,
                (None, Some((m, _))) => *m,
                (None, None) => dispatch::Method::General,
            },
            exact: m.is_some(),
            variables: b.variables.len(),
            soft_curves: soft_in(b),
            bound: approx.map(|a| a.1),
        })
        .collect();
    let (answer, before_check) = conclude(
        model,
        corners,
        options,
        settings.deadline,
        &problem,
        &blocks,
        outcome,
        summaries,
        diagnostics,
        observer,
    );
    // The checker reads only the model and the corners: the problem (about 45 MB at 100,000
    // curves: variables, rows, their origins) goes first, so that it is not alive beside the
    // checker's own tables at the stage's end, where `check`'s peak was.
    drop(blocks);
    drop(problem);
    checked(model, corners, answer, before_check, observer)
}

/// `answer` once the independent checker agrees with its assignment; if it does not, no
/// assignment, with the first `before_check` diagnostics (those that came before the check)
/// and an internal error for each rule the assignment breaks.
fn checked(
    model: &Model,
    corners: &Corners,
    answer: Answer,
    before_check: usize,
    observer: &Observer,
) -> Answer {
    let Some(assignment) = &answer.assignment else {
        return answer;
    };
    observer.step(Step::Check);
    let violations = check::check(model, corners, &assignment.intervals);
    if violations.is_empty() {
        return answer;
    }
    let mut diagnostics = answer.diagnostics;
    diagnostics.truncate(before_check);
    for v in violations {
        diagnostics.push(
            Diagnostic::at(
                Code::E0901,
                format!(
                    "internal error: the assignment breaks a rule: {}",
                    v.message
                ),
                v.span,
                "rule broken here",
            )
            .with_help("this is a bug in meshc: please report it with this input file"),
        );
    }
    Answer::none(diagnostics)
}

/// No assignment because rows without variables left fail (`0 = 3`, a `constrain` whose
/// curves are all fixed): E0501 on each, with the surfaces whose layouts wrote them.
fn constant_rows_fail(model: &Model, problem: &Problem, failing: &[usize]) -> Answer {
    let mut diagnostics = Vec::new();
    for &r in failing {
        let span = problem.rows[r]
            .origin
            .spans
            .first()
            .copied()
            .unwrap_or_default();
        let d = Diagnostic::at(
            Code::E0501,
            "this constraint can never hold",
            span,
            "no curve values can change it",
        );
        let written = match problem.rows[r].origin.cause {
            problem::Cause::Constrain { index } => model.constraints.get(index),
            _ => None,
        };
        diagnostics.push(match written {
            Some(c) => d.with_fix(crate::model::fixes::remove_constraint(model, c)),
            None => d.with_help("remove the constraint or correct its constants"),
        });
    }
    Answer {
        assignment: None,
        diagnostics,
        infeasible_surfaces: scheme_surfaces(problem, failing.iter().copied()),
    }
}

/// What the direct methods make of one block (see [`dispatch::settle`]).
type Direct = Option<dispatch::Settlement>;

/// When the searches stop under the stage's `deadline` (the direct methods, then the general
/// path on the blocks they leave): early enough that checking and printing the answer for
/// `variables` variables still fits before it (`solve --time-limit` ends the command, not only
/// the stage, by the limit). The allowance is at most half the time left and 15 µs per
/// variable: 4 µs for the checker (an estimate; the stage abandons its worker 0.3 s past the
/// deadline) and 11 µs for the output, measured on e-every-1000000 (1.1M variables, 828 MB of
/// JSON) at load 3: the answer was ready by the limit and printed 12 s after it. (With only the
/// direct methods stopping early, the general path ran on to the deadline itself and the text
/// output ended 1.5 s past the limit.)
fn searches_deadline(deadline: Instant, variables: usize) -> Instant {
    let reserve = Duration::from_micros(15 * variables as u64);
    let left = deadline.saturating_duration_since(Instant::now());
    deadline - reserve.min(left / 2)
}

/// [`dispatch::settle_until`] for every block, on up to [`threads`] threads. Each thread takes
/// the next block from a shared counter and the answers are put back in block order, so the
/// result is the same for any number of threads.
fn settle_all(
    problem: &Problem,
    blocks: &[Block],
    objective: ObjectiveKind,
    deadline: Option<Instant>,
    cache: Option<&BlockCache>,
    observer: &Observer,
) -> Vec<Direct> {
    let settle = |b: usize| {
        observer.step(Step::Direct {
            block: b + 1,
            blocks: blocks.len(),
        });
        match cache {
            Some(c) => c.settle(problem, &blocks[b], objective, deadline),
            None => dispatch::settle_until(problem, &blocks[b], objective, deadline),
        }
    };
    let workers = threads().min(blocks.len().max(1));
    if workers <= 1 || problem.variables.len() < 2_000 {
        return (0..blocks.len()).map(settle).collect();
    }
    let answers = Mutex::new(vec![None; blocks.len()]);
    let items: Vec<usize> = (0..blocks.len()).collect();
    in_parallel(&items, |b| {
        let answer = settle(b);
        answers.lock().unwrap_or_else(|e| e.into_inner())[b] = answer;
        true
    });
    answers.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// Threads for the interval stage: `MESHC_THREADS` if set (at least 1), else the machine's.
pub fn threads() -> usize {
    std::env::var("MESHC_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .map(|n| n.max(1))
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

#[allow(clippy::too_many_arguments)] // the stage's pieces, passed through once
/// Turn what the worker found into the stage's answer: diagnostics for failure, infeasible
/// blocks or a deadline with nothing found; otherwise the assignment, still to be checked
/// ([`checked`]), and how many of the diagnostics came before the check.
fn conclude(
    model: &Model,
    corners: &Corners,
    options: &IntervalOptions,
    deadline: Option<Instant>,
    problem: &Problem,
    blocks: &[Block],
    outcome: Progress,
    mut summaries: Vec<BlockSummary>,
    mut diagnostics: Vec<Diagnostic>,
    observer: &Observer,
) -> (Answer, usize) {
    if let Some(message) = outcome.failure {
        diagnostics.push(
            Diagnostic::new(
                Code::E0902,
                format!("the interval solver failed: {message}"),
                Label::bare(Span::new(0, 0)),
            )
            .with_help("this is a bug in meshc: please report it with this input file"),
        );
        return (Answer::none(diagnostics), 0);
    }
    if let Some(b) = outcome.undecided {
        diagnostics.push(undecided_group(model, problem, &blocks[b]));
        return (Answer::none(diagnostics), 0);
    }
    if !outcome.infeasible.is_empty() {
        let mut infeasible = outcome.infeasible.clone();
        infeasible.sort();
        let mut infeasible_surfaces = Vec::new();
        // Explaining costs one feasibility query per rule of the block: give it its own budget
        // (EXPLAIN_SECONDS), within the time limit if there is one (what is left of it, so
        // that `--time-limit` bounds the whole stage; a proof cut short falls back to naming
        // the group).
        let explain_deadline = Instant::now() + Duration::from_secs(EXPLAIN_SECONDS);
        let explain_settings = general::Settings {
            objective: options.objective,
            backend: options.backend,
            deadline: Some(deadline.map_or(explain_deadline, |d| d.min(explain_deadline))),
            general_only: false,
        };
        for b in infeasible {
            observer.step(Step::Explain {
                block: b + 1,
                blocks: blocks.len(),
            });
            let block = &blocks[b];
            let explained = explain::explain(problem, block, explain_settings)
                .ok()
                .flatten()
                .filter(|e| explain::verify(problem, e));
            diagnostics.push(match explained {
                Some(e) => {
                    infeasible_surfaces.extend(scheme_surfaces(problem, explanation_rows(&e)));
                    let counts = explain::hard_counts(model, problem, block, &e, explain_settings);
                    explain::render::diagnostic(model, corners, problem, block, &e, &counts)
                }
                None => {
                    // No smaller reason was found: the whole block is the reason.
                    infeasible_surfaces
                        .extend(scheme_surfaces(problem, block.rows.iter().copied()));
                    infeasible_group(model, problem, block)
                }
            });
        }
        infeasible_surfaces.sort_unstable();
        infeasible_surfaces.dedup();
        let answer = Answer {
            assignment: None,
            diagnostics,
            infeasible_surfaces,
        };
        return (answer, 0);
    }
    if outcome.best.iter().any(Option::is_none) {
        let seconds = options.time_limit.map_or(0.0, |t| t.as_secs_f64());
        diagnostics.push(time_limit_ran_out(seconds));
        return (Answer::none(diagnostics), 0);
    }
    let mut values: Vec<i64> = problem.variables.iter().map(|v| v.lower.value).collect();
    for (block, best) in blocks.iter().zip(&outcome.best) {
        for (k, id) in block.variables.iter().enumerate() {
            values[id.0] = best.as_ref().expect("checked above")[k];
        }
    }
    let mut intervals = vec![0; model.curves.len()];
    for (variable, &value) in problem.variables.iter().zip(&values) {
        if let VarKind::Curve(c) = variable.kind {
            intervals[c.0] = value;
        }
    }
    let before_check = diagnostics.len();
    let status = if outcome.finished {
        Status::Solved
    } else {
        let seconds = options.time_limit.map_or(0.0, |t| t.as_secs_f64());
        diagnostics.push(
            Diagnostic::new(
                Code::W0501,
                format!("the time limit of {seconds} s ran out: this assignment meets every rule but may not be the closest to the goals"),
                Label::bare(Span::new(0, 0)),
            )
            .with_help("raise --time-limit for the optimum"),
        );
        Status::TimeLimit
    };
    for (b, method, bound) in &outcome.gave_up {
        let bound = block_bound(problem, &blocks[*b], options.objective).max(bound.clone());
        diagnostics.push(gave_up_group(model, problem, &blocks[*b], &bound));
        summaries[*b].method = *method;
        summaries[*b].bound = Some(bound);
    }
    // Blocks the general path finished are exact too; a block settled without proof never is.
    for (b, done) in summaries.iter_mut().zip(&outcome.optimal) {
        b.exact |= *done && b.bound.is_none();
    }
    let lower_bound = lower_bound(problem, blocks, &summaries, &values, options.objective);
    let proof = Proof {
        exact: summaries.iter().all(|b| b.exact),
        lower_bound: Some(lower_bound),
        blocks: summaries,
    };
    let answer = Answer {
        assignment: Some(Assignment {
            status,
            objective: options.objective,
            intervals,
            values,
            proof,
            piece_bases: assemble::piece_bases(model, corners),
        }),
        diagnostics,
        infeasible_surfaces: Vec::new(),
    };
    (answer, before_check)
}

/// The rows among an explanation's items. Its bounds add no surface: a bound is in a reason
/// only with a row on its variable, and the only rows on a node map's pieces are its surface's.
fn explanation_rows(explanation: &explain::Explanation) -> impl Iterator<Item = usize> + '_ {
    explanation.items.iter().filter_map(|item| match *item {
        explain::Item::Row(r) => Some(r),
        explain::Item::Lower(_) | explain::Item::Upper(_) => None,
    })
}

/// A proven lower bound on the optimum's worst deviation: an exact block contributes its own
/// worst deviation (it is the optimum's), any other block the least deviation each of its soft
/// curves can have within its bounds (no point does better).
fn lower_bound(
    problem: &Problem,
    blocks: &[Block],
    summaries: &[BlockSummary],
    values: &[i64],
    objective: ObjectiveKind,
) -> Level {
    let mut bound = Level::best(objective);
    for (block, summary) in blocks.iter().zip(summaries) {
        let level = if summary.exact {
            let mut worst: Option<objective::FastLevel> = None;
            for &id in &block.variables {
                let var = problem.variable(id);
                let Some(goal) = &var.goal else { continue };
                let at =
                    objective::FastLevel::new(objective, &goal.exact, goal.value, values[id.0]);
                if worst.is_none_or(|w| at > w) {
                    worst = Some(at);
                }
            }
            worst.map_or_else(|| Level::best(objective), |w| w.exact())
        } else {
            // A block settled without proof carries its bound (block_bound's included).
            match &summary.bound {
                Some(b) => b.clone(),
                None => block_bound(problem, block, objective),
            }
        };
        bound = bound.max(level);
    }
    bound
}

/// A level no point of the block does better than: the largest of the least deviation each
/// soft curve can have within its bounds ([`curves_bound`]) and the levels at which a row of
/// the block cannot hold by itself ([`rows_bound`]).
fn block_bound(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Level {
    rows_bound(
        problem,
        block,
        objective,
        curves_bound(problem, block, objective),
    )
}

/// Raises `bound` to a level at which some row of the block, alone with the bounds of its
/// curves, cannot hold with every soft curve of it within the level: every point meets that
/// row, so at some curve of it the optimum's worst deviation is above the level. This is what
/// a triangle's rule forces (a side of 133 against two of 45 and 48: every point moves a curve
/// of it by at least 18%), which no curve's own bounds show.
///
/// Only rows whose coefficients are all ±1 (every surface's rows): such a row's left-hand side
/// takes every integer between its least and its largest value over the curves' boxes, so
/// whether it can hold is exact from those two numbers. The level is found by bisection in
/// floats; only a level at which the row was checked (exactly) not to hold is returned.
fn rows_bound(problem: &Problem, block: &Block, objective: ObjectiveKind, bound: Level) -> Level {
    let mut bound = bound;
    let best = Level::best(objective).to_f64();
    let level_at = |t: f64| num_rational::BigRational::from_float(t).map(Level::Finite);
    for &r in &block.rows {
        let row = &problem.rows[r];
        let shaped = row.terms.iter().all(|&(c, _)| c.abs() == 1)
            && row
                .terms
                .iter()
                .any(|&(_, v)| problem.variable(v).goal.is_some());
        if !shaped || row_holds_within(problem, row, objective, &bound, false) {
            continue;
        }
        let mut fails = bound.to_f64();
        if !fails.is_finite() {
            continue;
        }
        // A level where the row holds (doubling the distance from the best level), then
        // bisection between the two.
        let mut holds = best + 2.0 * (fails - best).max(1e-3);
        let mut found = false;
        for _ in 0..64 {
            let Some(level) = level_at(holds) else { break };
            if row_holds_within(problem, row, objective, &level, false) {
                found = true;
                break;
            }
            fails = holds;
            holds = best + 2.0 * (holds - best);
        }
        if !found {
            // Not at any level: the row cannot hold at all, which the search reports itself.
            continue;
        }
        for _ in 0..48 {
            let mid = 0.5 * (fails + holds);
            let Some(level) = level_at(mid) else { break };
            if row_holds_within(problem, row, objective, &level, false) {
                holds = mid;
            } else {
                fails = mid;
            }
        }
        let (Some(failing), Some(holding)) = (level_at(fails), level_at(holds)) else {
            continue;
        };
        if failing <= bound || row_holds_within(problem, row, objective, &failing, false) {
            continue;
        }
        bound = exact_row_level(problem, row, objective, &failing, &holding).unwrap_or(failing);
    }
    bound
}

/// The exact level from which `row` can hold, found between `failing` (where it cannot) and
/// `holding` (where it can), when one of the deviations at the ends of its curves' boxes at
/// `holding` is it: the largest such deviation strictly below which the row cannot hold. Every
/// point reaches that level at some curve of the row, so it is a bound; the float bisection of
/// [`rows_bound`] only gets within a rounding of it.
fn exact_row_level(
    problem: &Problem,
    row: &problem::Row,
    objective: ObjectiveKind,
    failing: &Level,
    holding: &Level,
) -> Option<Level> {
    let mut candidates = Vec::new();
    for &(_, v) in &row.terms {
        let var = problem.variable(v);
        let Some(goal) = &var.goal else { continue };
        let Some((a, b)) = objective::counts_within(objective, &goal.exact, holding, false) else {
            continue;
        };
        let (lo, hi) = var.range();
        for x in [a.saturating_sub(1), a, b, b.saturating_add(1)] {
            if (lo..=hi).contains(&x) {
                candidates.push(objective::deviation(objective, &goal.exact, x));
            }
        }
    }
    candidates
        .into_iter()
        .filter(|d| d > failing && !row_holds_within(problem, row, objective, d, true))
        .max()
}

/// Whether `row` can hold with every soft curve of it within `level` (strictly below it when
/// `strict`), every variable in its own bounds, its coefficients all ±1 ([`rows_bound`]).
fn row_holds_within(
    problem: &Problem,
    row: &problem::Row,
    objective: ObjectiveKind,
    level: &Level,
    strict: bool,
) -> bool {
    // Each term's box (its bounds, within the level for a soft curve), by its place in the row.
    let (mut los, mut his) = (Vec::new(), Vec::new());
    for &(_, v) in &row.terms {
        let var = problem.variable(v);
        let (mut lo, mut hi) = var.range();
        if let Some(goal) = &var.goal {
            let Some((a, b)) = objective::counts_within(objective, &goal.exact, level, strict)
            else {
                return false;
            };
            (lo, hi) = (lo.max(a), hi.min(b));
        }
        if lo > hi {
            return false;
        }
        los.push(lo);
        his.push(hi);
    }
    let terms: Vec<(i64, usize)> = row
        .terms
        .iter()
        .enumerate()
        .map(|(k, &(c, _))| (c, k))
        .collect();
    // The left-hand side's least and largest values; `None` for no bound that way.
    let (least, most) = milp::sum_range(&terms, &los, &his);
    let k = i128::from(row.constant);
    let below = least.is_none_or(|l| l <= k);
    let above = most.is_none_or(|m| m >= k);
    match row.relation {
        RowRelation::Eq => below && above,
        RowRelation::Le => below,
        RowRelation::Ge => above,
        RowRelation::Even => match (least, most) {
            (Some(l), Some(m)) if l == m => (l - k).rem_euclid(2) == 0,
            _ => true,
        },
    }
}

/// The least deviation each soft curve of the block can have within its bounds, the largest of
/// them: no point of the block does better.
fn curves_bound(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Level {
    let mut bound: Option<objective::FastLevel> = None;
    for &id in &block.variables {
        let var = problem.variable(id);
        let Some(goal) = &var.goal else { continue };
        let at = |x: i64| objective::FastLevel::new(objective, &goal.exact, goal.value, x);
        let (lo, hi) = var.range();
        let floor = i64::try_from(goal.exact.floor().to_integer()).unwrap_or(i64::MAX / 2);
        let level = at(floor.clamp(lo, hi)).min(at(floor.saturating_add(1).clamp(lo, hi)));
        if bound.is_none_or(|b| level > b) {
            bound = Some(level);
        }
    }
    bound.map_or_else(|| Level::best(objective), |b| b.exact())
}

/// The surfaces and curves of the model component a block belongs to, and a span to point at.
struct GroupNames {
    surfaces: Vec<SurfaceId>,
    curves: Vec<CurveId>,
    span: Span,
}

fn group_names(model: &Model, problem: &Problem, block: &Block) -> GroupNames {
    let block_curves: Vec<CurveId> = block
        .variables
        .iter()
        .filter_map(|v| match problem.variable(*v).kind {
            VarKind::Curve(c) => Some(c),
            VarKind::Piece { .. } => None,
        })
        .collect();
    let component = block_curves
        .first()
        .and_then(|c| model.components.iter().find(|comp| comp.curves.contains(c)));
    let (surfaces, curves) = match component {
        Some(comp) => (comp.surfaces.clone(), comp.curves.clone()),
        None => {
            let mut surfaces: Vec<SurfaceId> = block
                .rows
                .iter()
                .filter_map(|&r| surface_of(&problem.rows[r].origin.cause))
                .collect();
            surfaces.sort();
            surfaces.dedup();
            (surfaces, block_curves)
        }
    };
    let span = surfaces
        .first()
        .map(|s| model.surfaces[s.0].name_span)
        .or_else(|| curves.first().map(|c| model.curves[c.0].name_span))
        .unwrap_or_default();
    GroupNames {
        surfaces,
        curves,
        span,
    }
}

fn surface_of(cause: &Cause) -> Option<SurfaceId> {
    match cause {
        // Not written by the surface's layout, but met there: the group includes it.
        Cause::HexableEven { surface, .. } => Some(*surface),
        _ => cause.scheme_surface(),
    }
}

pub use crate::diagnostic::name_list;

/// E0502: the time limit of `seconds` ran out with no assignment (also raised by `meshc solve`
/// when its whole run reaches the limit).
pub fn time_limit_ran_out(seconds: f64) -> Diagnostic {
    Diagnostic::new(
        Code::E0502,
        format!("the time limit of {seconds} s ran out before any interval assignment was found"),
        Label::bare(Span::new(0, 0)),
    )
    .with_help("raise --time-limit")
}

/// E0506 for a block whose search was given up ([`milp::Failure::Undecided`]).
fn undecided_group(model: &Model, problem: &Problem, block: &Block) -> Diagnostic {
    let group = group_names(model, problem, block);
    let unbounded: Vec<&str> = group
        .curves
        .iter()
        .map(|c| &model.curves[c.0])
        .filter(|c| c.max.is_none())
        .map(|c| c.name.as_str())
        .collect();
    if unbounded.is_empty() {
        // Every count bounded: a finite search, only longer than its budget.
        let all: Vec<String> = group
            .curves
            .iter()
            .map(|c| model.curves[c.0].name.to_string())
            .collect();
        return Diagnostic::at(
            Code::E0506,
            format!(
                "meshc cannot decide whether these {} curves have whole-number counts: a search over their counts did not end within its budget ({} s without `--time-limit`)",
                all.len(),
                milp::BOUNDED_QUERY_BUDGET.as_secs(),
            ),
            group.span,
            "the search gave up on this group",
        )
        .with_help("run with `--time-limit` to search longer")
        .with_curves(all);
    }
    let curve_names = name_list(unbounded.iter().copied());
    let all: Vec<String> = unbounded.iter().map(|n| n.to_string()).collect();
    Diagnostic::at(
        Code::E0506,
        format!(
            "meshc cannot decide whether curves {curve_names} have whole-number counts: the search over counts without `max` did not end within its budget ({} s without `--time-limit`, {} GiB of memory)",
            milp::UNBOUNDED_QUERY_BUDGET.as_secs(),
            milp::MEMORY_BUDGET_BYTES >> 30
        ),
        group.span,
        "the search gave up on this group",
    )
    .with_note("the counts' real-valued relaxation has points, and a branch and bound over unbounded whole numbers need not end")
    .with_help("give these curves a `max` (the search is then finite), or run with `--time-limit` to search longer")
    .with_curves(all)
}

/// W0502 for a block that keeps a fast method's point because the search for its optimum
/// gave up ([`Progress::gave_up`]).
fn gave_up_group(model: &Model, problem: &Problem, block: &Block, bound: &Level) -> Diagnostic {
    let group = group_names(model, problem, block);
    let soft = problem.soft_curves(block);
    Diagnostic::new(
        Code::W0502,
        format!(
            "{soft} coupled soft curves settled without a proof of optimality: the search for their optimum did not end within its budget without `--time-limit` ({} s per query over counts without `max`, {} s otherwise); the optimum's worst deviation is at least {bound}",
            milp::UNBOUNDED_QUERY_BUDGET.as_secs(),
            milp::BOUNDED_QUERY_BUDGET.as_secs(),
        ),
        Label::new(group.span, "this group is solved as one"),
    )
    .with_help("the assignment meets every rule; give these curves a `max` (the search is then finite), or run with `--time-limit` to search longer")
}

/// E0501 for one block: names its surfaces and curves and points at the hard sets and
/// `constrain` statements in it (the explanation issue narrows this to a minimal reason).
fn infeasible_group(model: &Model, problem: &Problem, block: &Block) -> Diagnostic {
    let group = group_names(model, problem, block);
    let surface_names = name_list(
        group
            .surfaces
            .iter()
            .map(|s| model.surfaces[s.0].name.as_str()),
    );
    let curve_names = name_list(group.curves.iter().map(|c| model.curves[c.0].name.as_str()));
    let message = if group.surfaces.is_empty() {
        format!("no interval assignment exists for curves {curve_names}")
    } else if group.surfaces.len() == 1 {
        format!("no interval assignment exists for surface {surface_names}")
    } else {
        format!("no interval assignment exists for surfaces {surface_names}")
    };
    let label = if group.surfaces.is_empty() {
        "these curves cannot meet every rule"
    } else {
        "cannot be meshed with the others in its group"
    };
    let mut d = Diagnostic::at(Code::E0501, message, group.span, label)
        .with_curves(
            group
                .curves
                .iter()
                .map(|c| model.curves[c.0].name.to_string()),
        )
        .with_surfaces(
            group
                .surfaces
                .iter()
                .map(|s| model.surfaces[s.0].name.to_string()),
        );
    // As many labels as names: at most MAX_NAMED of each kind, then how many more.
    let coupled = group.surfaces.iter().skip(1);
    for s in coupled.clone().take(crate::diagnostic::MAX_NAMED) {
        d = d.with_secondary(
            model.surfaces[s.0].name_span,
            "coupled through shared curves",
        );
    }
    let hard: Vec<&crate::model::Curve> = group
        .curves
        .iter()
        .map(|c| &model.curves[c.0])
        .filter(|c| c.attrs.hard.is_some())
        .collect();
    for curve in hard.iter().take(crate::diagnostic::MAX_NAMED) {
        if let Some(span) = curve.attrs.hard {
            d = d.with_secondary(span, format!("`{}` is hard-set here", curve.name));
        }
    }
    if hard.len() > crate::diagnostic::MAX_NAMED {
        d = d.with_note(format!(
            "the group has {} more hard-set curves",
            crate::diagnostic::thousands(hard.len() - crate::diagnostic::MAX_NAMED)
        ));
    }
    let mut constraint_spans: Vec<Span> = block
        .rows
        .iter()
        .filter_map(|&r| match problem.rows[r].origin.cause {
            Cause::Constrain { index } => model.constraints.get(index).map(|c| c.span),
            _ => None,
        })
        .collect();
    constraint_spans.dedup();
    for span in constraint_spans {
        d = d.with_secondary(span, "constraint in the same group");
    }
    d.with_note(format!("the group's curves: {curve_names}"))
        .with_help("make a hard-set curve soft, drop a constraint, or give one of these surfaces another scheme or other corners")
}
