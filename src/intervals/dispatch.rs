//! Which method settles a block: the direct methods in turn, then the general path.
//!
//! In: a [`Problem`], one of its [`Block`]s, the objective and an optional deadline. Out: a
//! [`Settlement`] — the block's optimum proven by one of the direct methods (`chain`, `ideal`,
//! `parity`, `star`, `network`, `bidirected`, `relax`, each for its class of blocks, whatever
//! its size; a bidirected point they leave unproven on a block of up to 150 soft curves is
//! proven within two steps of it by the general path, [`proximity`]), or a point that meets
//! every row with a proven bound on the optimum's worst deviation, or nothing, when no direct
//! method applies. [`solve_block`] and [`feasible_point`] fall back on the general MILP method
//! ([`general`]) for what the direct methods leave; `docs/solver.md` says which method takes
//! which block and what each proves.

use super::general::{self, Settings, EXACT_COMFORT};
use super::milp::{Backend, Failure};
use super::objective::{Level, ObjectiveKind};
use super::problem::{Block, Problem};
use super::{bidirected, chain, ideal, network, parity, proximity, relax, star};
use std::time::Instant;

/// Solve one block exactly. `report` is called with every strictly better solution found on
/// the way (the first feasible one included), so a caller with a deadline has an answer.
pub fn solve_block(
    problem: &Problem,
    block: &Block,
    settings: Settings,
    report: &mut dyn FnMut(&[i64]),
) -> Result<Option<Vec<i64>>, Failure> {
    if !settings.general_only {
        if let Some(answer) = direct_solution(problem, block, settings.objective) {
            answer.iter().for_each(|x| report(x));
            return Ok(answer);
        }
    }
    general::solve(problem, block, settings, report)
}

/// Which method settled a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// One equality class ([`chain`]).
    Chain,
    /// The ideal point is feasible ([`ideal`]).
    Ideal,
    /// Parity rows only, a T-join ([`parity`]).
    Parity,
    /// One cycle of bundles ([`star`]).
    Necklace,
    /// A network of any shape: shortest paths, then negative cycles ([`network`]).
    Network,
    /// Surfaces of every scheme as one bidirected graph: walks, then negative cycles of its
    /// doubled graph ([`bidirected`]).
    Bidirected,
    /// The network relaxation, whose optimum meets the other rows too ([`relax`]).
    Relaxation,
    /// The MILP method ([`general`]).
    General,
}

impl Method {
    pub const ALL: [Method; 8] = [
        Method::Chain,
        Method::Ideal,
        Method::Parity,
        Method::Necklace,
        Method::Network,
        Method::Bidirected,
        Method::Relaxation,
        Method::General,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Method::Chain => "chain",
            Method::Ideal => "ideal",
            Method::Parity => "parity",
            Method::Necklace => "necklace",
            Method::Network => "network",
            Method::Bidirected => "bidirected",
            Method::Relaxation => "relaxation",
            Method::General => "general",
        }
    }
}

/// What the direct methods make of a block.
#[derive(Debug, Clone)]
pub enum Settlement {
    /// Proven: the block's optimum (`None`: it has no integer point).
    Exact(Method, Option<Vec<i64>>),
    /// A point that meets every row, not proven optimal, with a proven lower bound on the
    /// optimum's worst deviation.
    Unproven(Method, Vec<i64>, Level),
}

/// How many components of the problem's parity blocks tie at some level and so go to the
/// matching of [`super::tjoin`] (for tests that must know the matching ran).
pub fn parity_ties(problem: &Problem, objective: ObjectiveKind) -> usize {
    problem
        .blocks()
        .iter()
        .filter_map(|block| parity::settle(problem, block, objective))
        .map(|s| s.tied)
        .sum()
}

/// The direct methods in turn, whatever the block's size: one equality class ([`chain`]), a
/// feasible ideal point ([`ideal`]), parity rows ([`parity`]: exact, or a join not proven
/// least with the optimum's worst deviation exact), one cycle of bundles or one equality
/// ([`star`]), the network relaxation ([`relax`]: exact when it fits, else a repair bounded by
/// the relaxation's worst deviation). `None` when none applies (the general path must run).
pub fn settle(problem: &Problem, block: &Block, objective: ObjectiveKind) -> Option<Settlement> {
    settle_until(problem, block, objective, None)
}

/// [`settle`] that stops the walks and cycles of [`bidirected`] at `deadline`: a point they have
/// by then is kept (not proven, [`Settlement::Unproven`]), and what would only tighten the bound
/// or repair another method's point is skipped once the deadline has passed. So a block too
/// large to polish in the time given still gets the point that meets every row.
pub fn settle_until(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    deadline: Option<Instant>,
) -> Option<Settlement> {
    settle_for(problem, block, objective, deadline, Want::Optimum)
}

/// What a caller of [`settle_for`] needs: the optimum, or any point (then a point not proven
/// optimal is not taken further).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Want {
    Optimum,
    AnyPoint,
}

fn settle_for(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
    deadline: Option<Instant>,
    want: Want,
) -> Option<Settlement> {
    use Settlement::{Exact, Unproven};
    let budget = |limit| network::Budget { limit, deadline };
    let late = || deadline.is_some_and(|d| Instant::now() >= d);
    // A point of a bidirected block not proven optimal: the optimum is within two steps of it
    // ([`proximity`]), which the general path finds quickly on a block this small (on a larger
    // one its MILP queries take seconds each, so the point keeps its bound there).
    let near_optimum = |x: &[i64]| {
        let small = want == Want::Optimum && problem.soft_curves(block) <= EXACT_COMFORT;
        let settings = Settings {
            objective,
            backend: Backend::default(),
            deadline,
            general_only: false,
        };
        small.then(|| proximity::optimum_near(problem, block, x, settings))?
    };
    // The relaxation's sub-blocks are settled the same way, under the same deadline.
    let sub_blocks = |p: &Problem, b: &Block| match settle_for(p, b, objective, deadline, want)? {
        Exact(_, answer) => Some(answer),
        Unproven(..) => None,
    };
    if let Some(a) = chain::solve(problem, block, objective) {
        return Some(Exact(Method::Chain, a));
    }
    if let Some(x) = ideal::solve(problem, block, objective) {
        return Some(Exact(Method::Ideal, Some(x)));
    }
    if let Some(s) = parity::settle_until(problem, block, objective, deadline) {
        return Some(match s.values {
            Some(x) if !s.proven => {
                // A join not proven least: the cycles of the bidirected graph may prove one.
                // (With a smaller share of the work: the join is already a point.)
                if let Some(bidirected::Outcome::Optimal(y)) =
                    bidirected::solve_within(problem, block, objective, budget(network::WORK / 16))
                {
                    return Some(Exact(Method::Bidirected, Some(y)));
                }
                if let Some(y) = near_optimum(&x) {
                    return Some(Exact(Method::Parity, Some(y)));
                }
                let worst = s.worst_moved.unwrap_or_else(|| Level::best(objective));
                Unproven(Method::Parity, x, worst)
            }
            values => Exact(Method::Parity, values),
        });
    }
    if let Some(a) = star::solve(problem, block, objective) {
        return Some(Exact(Method::Necklace, a));
    }
    if let Some(a) = star::single_row(problem, block, objective) {
        return Some(Exact(Method::Necklace, a));
    }
    match network::solve(problem, block, objective) {
        Some(network::Outcome::Infeasible) => return Some(Exact(Method::Network, None)),
        Some(network::Outcome::Optimal(x)) => return Some(Exact(Method::Network, Some(x))),
        // Not proven: the methods below (and the general path) still may settle it.
        Some(network::Outcome::Unproven) | None => {}
    }
    match bidirected::solve_within(problem, block, objective, budget(network::WORK)) {
        Some(bidirected::Outcome::Infeasible) => return Some(Exact(Method::Bidirected, None)),
        Some(bidirected::Outcome::Optimal(x)) => return Some(Exact(Method::Bidirected, Some(x))),
        Some(bidirected::Outcome::Feasible(x)) => {
            // Not proven by the cycles; the relaxation may still prove it, or bounds it (when
            // there is time left for it: else the point goes with the bound that holds anyway).
            if late() {
                return Some(Unproven(Method::Bidirected, x, Level::best(objective)));
            }
            if let Some(y) = near_optimum(&x) {
                return Some(Exact(Method::Bidirected, Some(y)));
            }
            return Some(
                match relax::optimum_or_bound(problem, block, objective, &sub_blocks) {
                    Some(Ok(y)) => Exact(Method::Relaxation, Some(y)),
                    Some(Err(bound)) => Unproven(Method::Bidirected, x, bound),
                    None => Unproven(Method::Bidirected, x, Level::best(objective)),
                },
            );
        }
        Some(bidirected::Outcome::Unproven) | None => {}
    }
    if late() || want == Want::AnyPoint {
        // Past the deadline the general path, under the same deadline, says what it finds.
        // For any point, one query of the general path costs less than the relaxation's
        // optimum and its repair (most trials of an explanation are cones it answers at once).
        return None;
    }
    relax::solve(problem, block, objective, &sub_blocks).map(|r| match r.exact {
        true => Exact(Method::Relaxation, Some(r.values)),
        false => Unproven(Method::Relaxation, r.values, r.bound),
    })
}

/// The block's exact optimum when a direct method proves it ([`settle`]), with the method.
/// `Some((_, None))` when infeasible, `None` when no direct method proves it.
pub fn direct_method(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<(Method, Option<Vec<i64>>)> {
    match settle(problem, block, objective)? {
        Settlement::Exact(m, a) => Some((m, a)),
        Settlement::Unproven(..) => None,
    }
}

/// [`direct_method`] without the method.
pub fn direct_solution(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Option<Vec<i64>>> {
    direct_method(problem, block, objective).map(|(_, a)| a)
}

/// Any point of the block (values in `block.variables` order), or `None` if it has none.
pub fn feasible_point(
    problem: &Problem,
    block: &Block,
    settings: Settings,
) -> Result<Option<Vec<i64>>, Failure> {
    if !settings.general_only {
        // Any point will do here, proven optimal or not.
        match settle_for(problem, block, settings.objective, None, Want::AnyPoint) {
            Some(Settlement::Exact(_, answer)) => return Ok(answer),
            Some(Settlement::Unproven(_, x, _)) => return Ok(Some(x)),
            None => {}
        }
    }
    general::feasible_point(problem, block, settings)
}

#[cfg(test)]
pub(crate) mod tests;
