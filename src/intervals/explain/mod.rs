//! Why a block has no interval assignment: a small contradiction and its exact certificate.
//!
//! In: a [`Problem`] and one of its [`Block`]s that the exact solver found infeasible. Out: an
//! [`Explanation`]: a set of rows and bounds ([`Item`]s) that is infeasible on its own and, when
//! the search finished, irreducible (dropping any one item makes the rest feasible), plus a
//! [`Certificate`] that proves it in integers:
//!
//! - [`Certificate::Farkas`]: integer multipliers whose combination of the items cancels every
//!   curve and leaves `0 ≥ k` with `k > 0` (or `0 = k`, `k ≠ 0`) — the linear relaxation is
//!   already infeasible (`a + b = c`, `c = a`, `b ≥ 1`).
//! - [`Certificate::Modular`]: integer multipliers whose combination has every coefficient
//!   divisible by `m` but a constant that is not: parity with `m = 2` (an `even` rule against an
//!   odd hard sum), a gcd with `m = 3` for `3 a = 3 b + 1`.
//! - [`Certificate::Rounding`]: two items bound one combination of curves from both sides with
//!   no whole number in between (`1 ≤ 3 a − 3 b ≤ 2`: `a − b` between 1/3 and 2/3).
//! - [`Certificate::IntegerOnly`]: the relaxation has a point but no integer point exists, and no
//!   certificate of the kinds above was found.
//!
//! The subset comes from deletion filtering: each item in turn is dropped if the rest stay
//! infeasible (runs of items at once where they can all go, with the same result), asked of the exact MILP feasibility query ([`super::dispatch::feasible_point`]). A
//! dropped lower bound becomes [`RELAXED_LOWER`], a dropped upper bound moves up by [`RELAXED_MARGIN`]. Certificates are found in exact
//! rational arithmetic (the null space of the subset's coefficients; Gaussian elimination mod
//! small primes) and every one is re-checked in integers by [`verify`] before anyone prints it.
//! [`render`] turns an explanation into a diagnostic in the user's words.

pub mod render;
#[cfg(test)]
mod tests;

use super::dispatch;
use super::general::Settings;
use super::milp::Failure;

/// What a dropped lower bound becomes: far below any count (not the MILP cap, which makes
/// parity queries blow up in microlp).
pub const RELAXED_LOWER: i64 = -64;

/// How far a dropped upper bound moves up.
pub const RELAXED_MARGIN: i64 = 64;
pub use super::contradiction::{
    certify, combine, fixed_row_contradiction, integer_contradiction, lattice_contradiction,
    linear_form, rounding_bounds, rounding_gap, Certificate, Item, LinearForm, Rounded,
    LATTICE_CHECK_LIMIT,
};
pub(crate) use super::contradiction::{multiple_of, verify_forms};
use super::problem::{Block, Cause, Origin, Problem, VarId};
use crate::model::Model;

#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The contradicting items, rows first (in problem order), then bounds.
    pub items: Vec<Item>,
    /// Whether dropping any one item was checked to make the rest feasible.
    pub irreducible: bool,
    pub certificate: Certificate,
}

/// The origin of an item (a bound's origin, or a row's).
pub fn origin(problem: &Problem, item: Item) -> Option<&Origin> {
    match item {
        Item::Row(r) => Some(&problem.rows[r].origin),
        Item::Lower(v) => Some(&problem.variable(v).lower.origin),
        Item::Upper(v) => problem.variable(v).upper.as_ref().map(|b| &b.origin),
    }
}

/// The items of `rows` and of the bounds of `vars` (the upper one where there is one).
fn rows_and_bounds(problem: &Problem, rows: &[usize], vars: &[VarId]) -> Vec<Item> {
    let mut items: Vec<Item> = rows.iter().map(|&r| Item::Row(r)).collect();
    for &v in vars {
        items.push(Item::Lower(v));
        if problem.variable(v).upper.is_some() {
            items.push(Item::Upper(v));
        }
    }
    items
}

/// Find a small contradiction in an infeasible block. `settings.deadline` bounds the search: when
/// it passes, the items found so far are returned with `irreducible: false`. `Ok(None)` if the
/// block is feasible after all.
pub fn explain(
    problem: &Problem,
    block: &Block,
    settings: Settings,
) -> Result<Option<Explanation>, Failure> {
    let mut items = rows_and_bounds(problem, &block.rows, &block.variables);
    let sub = |kept: &[Item]| subproblem(problem, block, kept);
    if let Some(core) = super::bidirected::infeasible_core(problem, block) {
        // The rows a failed walk reached, with their curves' bounds: infeasible on their own
        // (see `bidirected`), and small, so the filter below starts from them.
        let mut vars: Vec<VarId> = core
            .iter()
            .flat_map(|&r| problem.rows[r].terms.iter().map(|t| t.1))
            .collect();
        vars.sort_unstable();
        vars.dedup();
        items = rows_and_bounds(problem, &core, &vars);
    } else if let Some(support) = integer_contradiction(problem, block) {
        // These items alone have no integer point: search among them only, so every query
        // below is small (and those that keep the contradiction never reach a MILP backend).
        items = support;
    } else {
        let (p, b) = sub(&items);
        if trial_feasible(&p, &b, settings)?.is_some() {
            return Ok(None);
        }
    }
    // Deletion filtering in runs: dropping a run of items whose removal leaves the rest
    // infeasible is what dropping them one at a time would do (each of those trials keeps a
    // superset of this one's items, so it is infeasible too). A run that cannot go is halved
    // down to the single item, which is then tested as before, so the items kept are exactly
    // the one-at-a-time filter's, in fewer queries when most items are not in the core.
    let mut irreducible = true;
    let mut k = 0;
    let mut run = 1;
    while k < items.len() {
        let end = items.len().min(k + run);
        let mut trial = items.clone();
        trial.drain(k..end);
        let (p, b) = sub(&trial);
        match trial_feasible(&p, &b, settings) {
            Ok(None) => {
                items = trial;
                run *= 2;
            }
            Ok(Some(_)) if end - k > 1 => run = (end - k) / 2,
            Ok(Some(_)) => {
                k += 1;
                run = 1;
            }
            Err(Failure::TimeLimit) => {
                irreducible = false;
                break;
            }
            Err(e) => return Err(e),
        }
    }
    let certificate = certify(problem, &items);
    Ok(Some(Explanation {
        items,
        irreducible,
        certificate,
    }))
}

/// How far from its count a hard-set curve's new count is searched by [`hard_counts`].
pub const HARD_COUNT_SEARCH: i64 = 8;

/// For each hard-set curve whose count takes part in the contradiction, the nearest count (within
/// [`HARD_COUNT_SEARCH`], allowed by the curve's own `min`, `max` and `even`) with which the whole
/// block has a solution, every other rule unchanged: what "hard-set `top` to 5" offers. Each
/// value is an exact feasibility query on the block; the search stops at the deadline.
pub fn hard_counts(
    model: &Model,
    problem: &Problem,
    block: &Block,
    explanation: &Explanation,
    settings: Settings,
) -> Vec<(VarId, i64)> {
    let mut hard: Vec<(VarId, crate::model::CurveId)> = Vec::new();
    for &item in &explanation.items {
        if let Item::Lower(v) | Item::Upper(v) = item {
            if let Cause::Hard { curve } = problem.variable(v).lower.origin.cause {
                if !hard.iter().any(|&(w, _)| w == v) {
                    hard.push((v, curve));
                }
            }
        }
    }
    // The whole block, every rule kept, on the block's own variables.
    let mut every: Vec<Item> = block.rows.iter().map(|&r| Item::Row(r)).collect();
    for &v in &block.variables {
        every.extend([Item::Lower(v), Item::Upper(v)]);
    }
    let (mut trial, trial_block) = subproblem(problem, block, &every);
    let mut out = Vec::new();
    'curves: for (v, curve) in hard {
        let c = &model.curves[curve.0];
        let n = problem.variable(v).lower.value;
        // Only the bounds written on the curve bind its new count.
        let min = if c.attrs.min.is_some() { c.min } else { 1 };
        let max = c.max.filter(|_| c.attrs.max.is_some());
        let allowed = |x: i64| {
            x >= i64::from(min.max(1))
                && max.is_none_or(|m| x <= i64::from(m))
                && (!c.even || x % 2 == 0)
                && x <= i64::from(crate::model::MAX_INTERVALS)
        };
        let Ok(local) = block.variables.binary_search(&v) else {
            continue;
        };
        for d in 1..=HARD_COUNT_SEARCH {
            for x in [n + d, n - d] {
                if !allowed(x) {
                    continue;
                }
                let var = &mut trial.variables[local];
                var.lower.value = x;
                if let Some(u) = var.upper.as_mut() {
                    u.value = x;
                }
                let answer = trial_feasible(&trial, &trial_block, settings);
                let var = &mut trial.variables[local];
                var.lower.value = n;
                if let Some(u) = var.upper.as_mut() {
                    u.value = n;
                }
                match answer {
                    Ok(Some(_)) => {
                        out.push((v, x));
                        continue 'curves;
                    }
                    Ok(None) => {}
                    Err(_) => return out,
                }
            }
        }
    }
    out
}

/// Whether a trial subset (a [`subproblem`], all of whose variables form `block`) has an
/// integer point: the checks without a MILP first
/// ([`integer_contradiction`]), then the exact query (which tries unbounded curves capped
/// first, see [`super::milp::solve`]).
fn trial_feasible(
    problem: &Problem,
    block: &Block,
    settings: Settings,
) -> Result<Option<Vec<i64>>, Failure> {
    if integer_contradiction(problem, block).is_some() {
        return Ok(None);
    }
    // A trial often falls apart into independent pieces (dropping one row of a chain of equal
    // curves cuts it in two): each piece is decided on its own, most of them by a direct path
    // instead of one MILP over the whole block. `problem` is a [`subproblem`], so its blocks
    // are the pieces of `block`; rows left with no curve belong to no piece and are checked
    // on their own.
    if !problem.failing_constant_rows().is_empty() {
        return Ok(None);
    }
    let parts = problem.blocks();
    if parts.len() <= 1 {
        return dispatch::feasible_point(problem, block, settings);
    }
    let mut point = vec![0; block.variables.len()];
    for part in &parts {
        let Some(x) = dispatch::feasible_point(problem, part, settings)? else {
            return Ok(None);
        };
        for (v, value) in part.variables.iter().zip(x) {
            if let Ok(k) = block.variables.binary_search(v) {
                point[k] = value;
            }
        }
    }
    Ok(Some(point))
}

/// The block restricted to `kept`: rows not kept are left out, lower bounds not kept become
/// [`RELAXED_LOWER`], upper bounds not kept move up by [`RELAXED_MARGIN`]. Only the block's
/// variables are copied, renumbered `0..k` in block order (the returned block is all of them),
/// because deletion filtering builds one subproblem per item: a copy of every variable of a
/// 100,000-curve model each time made explaining one contradiction take seconds.
pub fn subproblem(problem: &Problem, block: &Block, kept: &[Item]) -> (Problem, Block) {
    let local = |v: VarId| block.variables.binary_search(&v).ok();
    let rows = kept.iter().filter_map(|item| match *item {
        Item::Row(r) => Some(r),
        _ => None,
    });
    // The items are the block's own rows and bounds, so every variable is in the block.
    let (mut sub, b) = problem
        .restrict(block, rows)
        .expect("an explanation's rows are the block's");
    let (mut lower_kept, mut upper_kept) = (
        vec![false; b.variables.len()],
        vec![false; b.variables.len()],
    );
    for item in kept {
        match *item {
            Item::Lower(v) => local(v).into_iter().for_each(|i| lower_kept[i] = true),
            Item::Upper(v) => local(v).into_iter().for_each(|i| upper_kept[i] = true),
            Item::Row(_) => {}
        }
    }
    for (i, var) in sub.variables.iter_mut().enumerate() {
        if !lower_kept[i] {
            var.lower.value = RELAXED_LOWER;
        }
        if !upper_kept[i] {
            // Not "no bound": microlp's branch and bound can exhaust memory on an unbounded
            // integer-only subset, so a dropped upper bound moves RELAXED_MARGIN further out.
            if let Some(bound) = var.upper.as_mut() {
                bound.value = bound.value.saturating_add(RELAXED_MARGIN);
            }
        }
    }
    (sub, b)
}

/// Check an explanation's certificate exactly, in integers. `IntegerOnly` passes (it claims
/// nothing that can be checked this way).
pub fn verify(problem: &Problem, explanation: &Explanation) -> bool {
    let forms: Vec<LinearForm> = explanation
        .items
        .iter()
        .map(|&i| linear_form(problem, i))
        .collect();
    verify_forms(&forms, &explanation.certificate)
}
