//! How good a choice of corners is: the paper's three functions and the full quality of a choice.
//!
//! In: angles, turning and chain [`Tally`]s from a [`LoopView`]. Out: numbers, smaller is better.
//!
//! The three functions follow the pseudo-code of §2.1 (Mitchell 1997):
//!
//! - [`turn_angle_function`]: `|turn − target|^1.7 / 2`.
//! - [`corner_angle_function`]: `2 · |ratio|^1.7` with `ratio = (angle − target) / target`. The
//!   pseudo-code writes `ratio^1.7`, undefined for angles below the target, so we take |ratio|.
//!   "Smoothly blow up ratio as corner_angle goes from 3π/4 to π": with
//!   `s = (angle − 3π/4) / (π/4)` the ratio is multiplied by `1 + s² / (1 − s)`. The factor is 1
//!   with slope 0 at 3π/4 (so the function stays C¹ there) and grows without bound towards π. To
//!   keep sums finite and ordered, `s` is capped at `1 − 2⁻¹⁰` (factor ≈ 1024, reached 0.04°
//!   short of π); beyond that the ratio itself still grows with the angle, so a reflex vertex
//!   always costs more than a flat one.
//! - [`interval_ratio_function`]: `max(g, h) / min(g, h) − 1` for the goal sums of two sides.
//!
//! Weights: the paper leaves them open; the factors inside the functions (1/2 for turning, 2 for
//! corner angles, 1 for ratios) already weigh them, so [`WEIGHTS`] are all 1. The tests below and
//! the fixtures (Figure 2's octagons, the long slab) pin down what that trades off.
//!
//! The full quality of a map choice ([`map_quality`], what meshc reports and what exhaustive
//! search minimises) adds, over the four corners, the corner-angle cost at π/2, over the four
//! sides the turn-angle cost of the turning strictly inside the side (ideally 0), and over the two
//! pairs of opposite sides [`interval_spread`]: the needed change spread over each side's soft
//! curves only (§2.1, exhaustive search), so a side whose curves are mostly hard-set pays more for
//! the same difference.

use super::view::{LoopView, Tally};
use super::Quality;
use std::f64::consts::PI;

/// Weights of the three terms in every quality this module computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub corner_angle: f64,
    pub turn_angle: f64,
    pub interval_ratio: f64,
}

/// The weights meshc uses (see the module docs for why they are all 1).
pub const WEIGHTS: Weights = Weights {
    corner_angle: 1.0,
    turn_angle: 1.0,
    interval_ratio: 1.0,
};

/// The exponent the paper uses for its super-linear terms.
pub const EXPONENT: f64 = 1.7;

/// The cap on the blow-up parameter `s` (see the module docs).
const BLOW_UP_CAP: f64 = 1.0 - 1.0 / 1024.0;

/// Stands in for "impossible" in a ratio with an empty side; finite so sums stay ordered.
pub const UNREACHABLE: f64 = 1e12;

/// Whether quality `q` beats `best` by more than rounding noise. Qualities closer than that are
/// ties, and every search keeps the first it met (loop order), so a symmetric shape whose
/// computed angles differ in the last bits still picks the same corners on every machine.
#[inline]
pub fn better(q: f64, best: f64) -> bool {
    if best.is_finite() {
        q < best - 1e-9 * (1.0 + best.abs())
    } else {
        q < best
    }
}

/// `|turn − target|^1.7 / 2`.
#[inline]
pub fn turn_angle_function(turn: f64, target: f64) -> f64 {
    (turn - target).abs().powf(EXPONENT) / 2.0
}

/// The factor by which the ratio blows up for angles above 3π/4 (1 at and below 3π/4).
#[inline]
pub fn blow_up(angle: f64) -> f64 {
    let s = (angle - 0.75 * PI) / (0.25 * PI);
    if s <= 0.0 {
        return 1.0;
    }
    let s = s.min(BLOW_UP_CAP);
    1.0 + s * s / (1.0 - s)
}

/// `2 · |ratio · blow_up|^1.7` with `ratio = (angle − target) / target`.
#[inline]
pub fn corner_angle_function(angle: f64, target: f64) -> f64 {
    let ratio = (angle - target) / target * blow_up(angle);
    2.0 * ratio.abs().powf(EXPONENT)
}

/// `max / min − 1` of two sides' interval goals (0 when equal).
#[inline]
pub fn interval_ratio_function(side: f64, opposite: f64) -> f64 {
    let (small, large) = if side < opposite {
        (side, opposite)
    } else {
        (opposite, side)
    };
    if small <= 0.0 {
        return if large <= 0.0 { 0.0 } else { UNREACHABLE };
    }
    large / small - 1.0
}

/// The cost of making two opposite sides equal when only their soft curves may change.
///
/// Both sides move to a common count `t`; side `p` changes by `|t − goal_p|`, spread over its
/// soft goal `σ_p`, i.e. a relative change of `|t − goal_p| / σ_p` per soft curve. `t` minimises
/// the larger of the two (`t = (g_p σ_q + g_q σ_p) / (σ_p + σ_q)`, kept inside the counts both
/// sides can reach). The result is twice that relative change, so that for two all-soft sides
/// with goals `g` and `g(1 + ε)` it is ≈ ε, like [`interval_ratio_function`]. A fully hard side
/// cannot move at all: the other side takes the whole change.
pub fn interval_spread(p: &Tally, q: &Tally) -> f64 {
    let (gp, gq, sp, sq) = (p.goal, q.goal, p.soft_goal, q.soft_goal);
    let mut t = match (sp > 0.0, sq > 0.0) {
        (false, false) => {
            return if (gp - gq).abs() < 1e-9 {
                0.0
            } else {
                UNREACHABLE
            }
        }
        (false, true) => gp,
        (true, false) => gq,
        (true, true) => (gp * sq + gq * sp) / (sp + sq),
    };
    if let (Some(a), Some(b)) = (p.achievable(), q.achievable()) {
        let low = a.lo.max(b.lo) as f64;
        let high = match (a.hi, b.hi) {
            (Some(x), Some(y)) => x.min(y) as f64,
            (x, y) => x.or(y).map_or(f64::INFINITY, |h| h as f64),
        };
        if low <= high {
            t = t.clamp(low, high);
        }
    }
    let change = |g: f64, s: f64| {
        if s > 0.0 {
            (t - g).abs() / s
        } else if (t - g).abs() < 1e-9 {
            0.0
        } else {
            UNREACHABLE
        }
    };
    2.0 * change(gp, sp).max(change(gq, sq))
}

/// The full quality of four corners (positions in cyclic loop order).
pub fn map_quality(view: &LoopView, corners: [usize; 4]) -> Quality {
    let mut q = Quality::default();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        q.corner_angle += corner_angle_function(view.uses[a].angle, PI / 2.0);
        q.turn_angle += turn_angle_function(view.turn_between(a, b), 0.0);
    }
    for k in 0..2 {
        let side = view.chain(corners[k], corners[k + 1]);
        let opposite = view.chain(corners[k + 2], corners[(k + 3) % 4]);
        q.interval_ratio += interval_spread(&side, &opposite);
    }
    weigh(q)
}

fn weigh(q: Quality) -> Quality {
    Quality {
        corner_angle: q.corner_angle * WEIGHTS.corner_angle,
        turn_angle: q.turn_angle * WEIGHTS.turn_angle,
        interval_ratio: q.interval_ratio * WEIGHTS.interval_ratio,
    }
}

/// Whether four corners (cyclic order) give opposite sides that can be made equal.
pub fn map_feasible(view: &LoopView, corners: [usize; 4]) -> bool {
    let side = |k: usize| view.chain(corners[k], corners[(k + 1) % 4]);
    super::view::compatible(&side(0), &side(2)) && super::view::compatible(&side(1), &side(3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn corner_angle_function_is_zero_at_the_target_and_symmetric_below_the_blow_up() {
        let t = PI / 2.0;
        assert_eq!(corner_angle_function(t, t), 0.0);
        // π/4 and 3π/4 are both half the target away: 2 · 0.5^1.7.
        let half = 2.0 * 0.5f64.powf(1.7);
        assert!(close(corner_angle_function(PI / 4.0, t), half));
        assert!(close(corner_angle_function(0.75 * PI, t), half));
        assert!(close(corner_angle_function(0.0, t), 2.0));
    }

    #[test]
    fn the_blow_up_is_smooth_at_three_quarters_pi_and_huge_but_finite_at_pi() {
        let h = 1e-6;
        let at = 0.75 * PI;
        assert_eq!(blow_up(at), 1.0);
        // One-sided slopes of the factor agree (both 0) at 3π/4.
        let right_slope = (blow_up(at + h) - blow_up(at)) / h;
        assert!(right_slope.abs() < 1e-5, "{right_slope}");
        // Strictly increasing through (3π/4, π), and a reflex angle costs more than a flat one.
        let mut last = corner_angle_function(at, PI / 2.0);
        for i in 1..=100 {
            let angle = at + 0.25 * PI * f64::from(i) / 100.0;
            let v = corner_angle_function(angle, PI / 2.0);
            assert!(v > last, "not increasing at {angle}");
            last = v;
        }
        let flat = corner_angle_function(PI, PI / 2.0);
        assert!(flat.is_finite() && flat > 1e5, "{flat}");
        assert!(corner_angle_function(1.25 * PI, PI / 2.0) > flat);
        // Between: 7π/8 has s = 1/2, factor 1.5, ratio 0.75 · 1.5.
        assert!(close(
            corner_angle_function(0.875 * PI, PI / 2.0),
            2.0 * (0.75f64 * 1.5).powf(1.7)
        ));
    }

    #[test]
    fn turn_and_ratio_functions_match_the_pseudo_code() {
        assert!(close(
            turn_angle_function(PI / 4.0, 0.0),
            (PI / 4.0).powf(1.7) / 2.0
        ));
        assert!(close(
            turn_angle_function(0.0, PI / 2.0),
            (PI / 2.0).powf(1.7) / 2.0
        ));
        assert_eq!(interval_ratio_function(4.0, 4.0), 0.0);
        assert_eq!(interval_ratio_function(2.0, 6.0), 2.0);
        assert_eq!(interval_ratio_function(6.0, 2.0), 2.0);
    }

    #[test]
    fn spread_matches_the_ratio_for_soft_sides_and_charges_hard_sides_more() {
        let soft = |g: f64| Count::soft(g).tally();
        let eps = 0.01;
        let s = interval_spread(&soft(10.0), &soft(10.0 * (1.0 + eps)));
        assert!((s - eps).abs() < 1e-4, "{s}");
        // 10 soft against 12 soft: meet at 11, each changes by 1/10 or 1/12 → 2 · 1/11.
        assert!(close(interval_spread(&soft(10.0), &soft(12.0)), 2.0 / 11.0));
        // The same 10 vs 12, but the 12 side is hard 10 + soft 2: only that soft curve moves on
        // its side, so the change is spread over 10 + 2 soft goals: 2 · 2 / 12.
        let mixed = Count::hard(10).tally() + soft(2.0);
        assert!(close(
            interval_spread(&soft(10.0), &mixed),
            2.0 * 2.0 / 12.0
        ));
        // Against a fully hard 12, the soft side takes the whole change of 2 on a goal of 10.
        assert!(close(
            interval_spread(&soft(10.0), &Count::hard(12).tally()),
            0.4
        ));
        assert_eq!(
            interval_spread(&Count::hard(3).tally(), &Count::hard(3).tally()),
            0.0
        );
    }

    #[test]
    fn spread_keeps_the_meeting_count_inside_both_sides_ranges() {
        // Goals 10 and 20 would meet near 15, but the first side cannot exceed 12.
        let capped = Count::soft(10.0).with_bounds(1, Some(12)).tally();
        let free = Count::soft(20.0).tally();
        // t = 12: changes 2/10 and 8/20 → 2 · 0.4.
        assert!(close(interval_spread(&capped, &free), 0.8));
    }

    #[test]
    fn a_unit_square_scores_zero() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let v = LoopView::polygon(&pts, &[Count::soft(4.0)]);
        let q = map_quality(&v, [0, 1, 2, 3]);
        assert!(q.total() < 1e-12, "{q:?}");
        assert!(map_feasible(&v, [0, 1, 2, 3]));
    }
}
