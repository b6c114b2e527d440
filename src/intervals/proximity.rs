//! Proving a bidirected block's point optimal, or finding the optimum, within two steps of it.
//!
//! In: a [`Problem`], one of its [`Block`]s of the bidirected class (see [`super::bidirected`]:
//! every row a node of a bidirected graph, every variable an edge with at most two ends,
//! coefficient ±1 at each, parity rows with one slack of coefficient 2, triangle primitives
//! with their spokes), a point `x` that meets every row and bound, and the [`Settings`] of the
//! general path. Out: the block's exact optimum (`docs/solver.md`), or `None` when the general
//! path does not finish (deadline, backend), in which case nothing is claimed.
//!
//! # Why two steps suffice
//! The order of `docs/solver.md` is a separable convex cost (a wide-integer weight per
//! deviation rank, and the tie-break as a linear term of tiny weights). For such a cost a
//! point is optimal exactly when no element of the row matrix's Graver basis improves it: any
//! better point differs from it by a conformal sum of Graver elements, and by convexity one of
//! them alone improves. The matrix of a bidirected block is the incidence matrix of a signed
//! graph (a slack is a loop, a variable in one row a half-edge); its Graver elements are its
//! circuits — balanced cycles and handcuffs (two unbalanced cycles joined by a path walked
//! twice) — so each changes a variable by at most 2. Hence: `x` is optimal if and only if it is
//! optimal among the points with every variable within `x ± 2`. The general path solves that
//! box exactly (its MILP queries are small there, whatever the goals); an answer other than
//! `x` is strictly better, and the box around it is solved again, until the box's optimum is
//! its centre.
//!
//! The argument is about the graph's own formulation, whose added variables (slacks, loop
//! totals, a triangle's spokes) follow from the curves and get no box. The pieces of a curve
//! that [`super::bidirected`] replaces by a parity node of the curve (every piece of a disk's
//! circle) are not in that formulation either: they follow from their curve by the
//! tie-break, so each gets the range of values it takes over its curve's box
//! ([`bidirected::proximity_box`]).

use super::bidirected;
use super::general::{self, Settings};
use super::milp::Failure;
use super::problem::{Block, Bound, Problem};

/// Each variable's box reaches this far from the point: the largest change of a Graver element.
const REACH: i64 = 2;

/// At most this many boxes: each one's optimum is strictly better than its centre, and in
/// practice the first or second box is the last.
const BOXES: usize = 8;

/// The exact optimum of `block`, from its point `x` (values in `block.variables` order, every
/// row and bound met). Only for a block of the bidirected class, where the module doc's
/// argument holds: the caller ([`super::dispatch`]) has that from [`super::bidirected`].
pub(crate) fn optimum_near(
    problem: &Problem,
    block: &Block,
    x: &[i64],
    settings: Settings,
) -> Option<Vec<i64>> {
    let (mut local, local_block) = problem.restrict(block, block.rows.iter().copied())?;
    let mut centre = x.to_vec();
    for _ in 0..BOXES {
        let boxes = bidirected::proximity_box(problem, block, settings.objective, &centre, REACH)?;
        for (var, (low, high)) in local.variables.iter_mut().zip(boxes) {
            let origin = var.lower.origin.clone();
            var.lower = Bound {
                value: low,
                origin: origin.clone(),
            };
            var.upper = Some(Bound {
                value: high,
                origin: var.upper.as_ref().map_or(origin, |b| b.origin.clone()),
            });
        }
        let mut ignore = |_: &[i64]| {};
        let best = match general::solve(&local, &local_block, settings, &mut ignore) {
            Ok(Some(best)) => best,
            // The centre is in the box, so "no point" is a backend's failure: claim nothing.
            Ok(None) | Err(Failure::TimeLimit | Failure::Undecided | Failure::Backend(_)) => {
                return None
            }
        };
        if best == centre {
            return Some(best);
        }
        centre = best;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::bidirected::tests::random_blocks;
    use crate::intervals::dispatch::tests::brute_force_point;
    use crate::intervals::objective::ObjectiveKind;

    /// From the bidirected method's point when it is not proven, and from the general path's
    /// first point (any point, often far from the optimum): an answer is always brute force's
    /// optimum (vector and tie-break), and from the method's points one always comes.
    #[test]
    fn the_optimum_near_a_point_is_the_optimum() {
        let (mut from_feasible, mut from_any, mut far) = (0, 0, 0);
        for (case, p, block) in random_blocks(0x9a2, 2500) {
            let block = &block;
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let Some(expected) = brute_force_point(&p, objective).map(|(_, x)| x) else {
                    continue;
                };
                let settings = Settings {
                    objective,
                    backend: Default::default(),
                    deadline: None,
                    general_only: false,
                };
                if let Some(bidirected::Outcome::Feasible(x)) =
                    bidirected::solve(&p, block, objective)
                {
                    let y = optimum_near(&p, block, &x, settings);
                    assert_eq!(
                        y.as_ref(),
                        Some(&expected),
                        "case {case} {objective:?} from {x:?}: {p:#?}"
                    );
                    from_feasible += 1;
                }
                let any = general::feasible_point(&p, block, settings).expect("no failure");
                let any = any.expect("brute force has a point");
                if let Some(y) = optimum_near(&p, block, &any, settings) {
                    assert_eq!(
                        y, expected,
                        "case {case} {objective:?} from {any:?}: {p:#?}"
                    );
                    from_any += 1;
                    far += usize::from(any.iter().zip(&y).any(|(a, b)| (a - b).abs() > REACH));
                }
            }
        }
        eprintln!(
            "{from_feasible} from the method's points, {from_any} from any point ({far} far)"
        );
        assert!(
            from_feasible >= 50 && from_any >= 1000 && far >= 20,
            "{from_feasible} from the method's points, {from_any} from any point ({far} far)"
        );
    }
}
