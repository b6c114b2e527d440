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

use crate::intervals::objective::{FastLevel, ObjectiveKind};
use crate::intervals::problem::{Block, Problem};

/// The ideal point of the block, if it is feasible and unique (see the module doc).
pub(super) fn solve(
    problem: &Problem,
    block: &Block,
    objective: ObjectiveKind,
) -> Option<Vec<i64>> {
    let mut values = Vec::with_capacity(block.variables.len());
    for &id in &block.variables {
        let var = problem.variable(id);
        let (lo, hi) = var.range();
        let Some(goal) = &var.goal else {
            values.push(lo);
            continue;
        };
        // Deviations fall up to the goal and rise after it: the best count in [lo, hi] is the
        // floor or the ceiling of the goal, clamped.
        let floor = i64::try_from(goal.exact.floor().to_integer()).ok()?;
        let ceil = i64::try_from(goal.exact.ceil().to_integer()).ok()?;
        let (a, b) = (floor.clamp(lo, hi), ceil.clamp(lo, hi));
        let best = if a == b {
            a
        } else {
            let level = |x: i64| FastLevel::new(objective, &goal.exact, goal.value, x);
            match level(a).cmp(&level(b)) {
                std::cmp::Ordering::Less => a,
                std::cmp::Ordering::Greater => b,
                // Two counts deviate equally: the tie-break takes the smaller.
                std::cmp::Ordering::Equal => a,
            }
        };
        values.push(best);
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
