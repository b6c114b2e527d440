//! The exact fast path for a block whose every curve can have its own best count at once.
//!
//! In: a [`Problem`], one of its [`Block`]s and the objective. Out: `Some(values)` (in
//! `block.variables` order) when the *ideal point* — every soft curve at the count closest to
//! its goal within its bounds, every other curve at its lower bound — meets every row of the
//! block and is the only point with those deviations; `None` otherwise (the caller goes on to
//! the general path).
//!
//! Why this is the exact optimum: every feasible point has, curve by curve, a deviation no
//! smaller than the ideal point's, so its sorted deviation vector is element-wise no smaller
//! and the ideal point's is the lexicographic minimum. When each soft curve's best count is
//! unique (no goal exactly between two counts that deviate equally), any point with the same
//! vector has each soft curve at that count; the general path's tie-break ("closest to the
//! goals in sum", with don't-care curves pulled to their lower bounds) is then minimised term
//! by term by the ideal point too, so both paths return the same values. A model meshed at its
//! goals — a paved ring whose goals add up to an even number, a grid of consistent cells — is
//! settled in one linear pass instead of one MILP per level.

use crate::intervals::objective::ObjectiveKind;
use crate::intervals::problem::{Block, Problem};

/// The ideal point of the block, if it is feasible and unique (see the module doc).
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Vec<i64>> {
    let mut values = Vec::with_capacity(block.variables.len());
    for &id in &block.variables {
        // Two counts that deviate equally: the tie-break takes the smaller.
        values.push(problem.variable(id).ideal_count(objective)?);
    }
    let local = |v: usize| block.variables.binary_search_by_key(&v, |id| id.0).ok();
    // A block's rows only name its own variables.
    let value = |v: crate::intervals::problem::VarId| local(v.0).map_or(0, |k| values[k]);
    block
        .rows
        .iter()
        .all(|&r| problem.rows[r].holds_with(value))
        .then_some(values)
}
