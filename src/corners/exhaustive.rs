//! Exhaustive search over choices of four corners.
//!
//! In: a [`LoopView`], [`Pins`] and a budget of choices to examine. Out: the choice with the best
//! full quality ([`map_quality`]) among those examined, and whether every choice was examined.
//!
//! Two uses: the paper's exhaustive search for loops of fewer than [`EXHAUSTIVE_BELOW`] curves
//! (at most C(8, 4) = 70 choices), and the bounded fallback when the heuristic finds nothing
//! feasible ([`FALLBACK_BUDGET`] choices, so it is exact for loops up to about 85 curves
//! without pins, and stays well under a second beyond). Choices are visited in lexicographic
//! order of their sorted positions; only the unpinned corners are enumerated, so pins shrink the
//! search to C(n − p, 4 − p).

use super::heuristic::{corner_costs, Require};
use super::quality::{better, map_feasible, map_quality};
use super::view::{LoopView, Pins};
use super::Quality;

/// The paper's threshold: loops with fewer curves than this are searched exhaustively.
pub const EXHAUSTIVE_BELOW: usize = 9;

/// How many choices the fallback search examines at most.
pub const FALLBACK_BUDGET: u64 = 2_000_000;

/// How many choices `--corners exhaustive` examines at most before it gives up on a surface.
pub const EXHAUSTIVE_LIMIT: u64 = 20_000_000;

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// The best choice examined (positions sorted) and its quality.
    pub best: Option<([usize; 4], Quality)>,
    /// How many choices were examined.
    pub examined: u64,
    /// True when every choice was examined.
    pub complete: bool,
}

/// How many choices of four corners the pins leave: C(n − p, 4 − p).
pub fn choice_count(n: usize, pins: usize) -> u64 {
    if pins > 4 || n < 4 {
        return 0;
    }
    let (m, r) = ((n - pins) as u128, (4 - pins) as u128);
    if m < r {
        return 0;
    }
    let count = (0..r).fold(1u128, |acc, i| acc * (m - i) / (i + 1));
    u64::try_from(count).unwrap_or(u64::MAX)
}

/// Examine up to `budget` choices and keep the best (first in order among equals).
pub fn search(view: &LoopView, pins: &Pins, require: Require, budget: u64) -> Search {
    let n = view.len();
    let mut out = Search {
        best: None,
        examined: 0,
        complete: true,
    };
    if n < 4 || pins.len() > 4 {
        return out;
    }
    let costs = corner_costs(view);
    let free: Vec<usize> = (0..n).filter(|&p| !pins.contains(p)).collect();
    let r = 4 - pins.len();
    let mut pick: Vec<usize> = (0..r).collect();
    if free.len() < r {
        return out;
    }
    let mut best_total = f64::INFINITY;
    loop {
        if out.examined == budget {
            out.complete = false;
            return out;
        }
        out.examined += 1;
        let mut corners = [0usize; 4];
        for (slot, &p) in corners.iter_mut().zip(
            pins.positions()
                .iter()
                .chain(pick.iter().map(|&i| &free[i])),
        ) {
            *slot = p;
        }
        corners.sort_unstable();
        let lower: f64 = corners.iter().map(|&p| costs[p]).sum();
        if lower <= best_total && (require == Require::Anything || map_feasible(view, corners)) {
            let quality = map_quality(view, corners);
            if better(quality.total(), best_total) {
                best_total = quality.total();
                out.best = Some((corners, quality));
            }
        }
        // Next combination of r indices into `free`, lexicographically.
        let mut i = r;
        loop {
            if i == 0 {
                return out;
            }
            i -= 1;
            if pick[i] < free.len() - r + i {
                break;
            }
        }
        pick[i] += 1;
        for j in i + 1..r {
            pick[j] = pick[j - 1] + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;
    use std::f64::consts::PI;

    fn octagon() -> LoopView {
        let pts: Vec<[f64; 2]> = (0..8)
            .map(|k| {
                let t = PI / 8.0 + f64::from(k) * PI / 4.0;
                [t.cos(), t.sin()]
            })
            .collect();
        LoopView::polygon(&pts, &[Count::soft(2.0)])
    }

    #[test]
    fn counts_choices_left_by_pins() {
        assert_eq!(choice_count(8, 0), 70);
        assert_eq!(choice_count(10, 0), 210);
        assert_eq!(choice_count(10, 2), 28);
        assert_eq!(choice_count(10, 4), 1);
        assert_eq!(choice_count(3, 0), 0);
        assert_eq!(choice_count(100_000, 0), 4_166_416_671_249_975_000);
        assert_eq!(
            choice_count(1_000_000, 0),
            u64::MAX,
            "saturates instead of overflowing"
        );
    }

    #[test]
    fn examines_every_choice_once() {
        let v = octagon();
        let s = search(&v, &Pins::none(8), Require::Feasible, u64::MAX);
        assert_eq!(s.examined, 70);
        assert!(s.complete);
        let pinned = search(&v, &Pins::new(8, &[3, 6]), Require::Feasible, u64::MAX);
        assert_eq!(pinned.examined, 15);
        let (c, _) = pinned.best.unwrap();
        assert!(c.contains(&3) && c.contains(&6));
    }

    #[test]
    fn the_octagon_gets_two_curves_per_side() {
        let s = search(&octagon(), &Pins::none(8), Require::Feasible, u64::MAX);
        assert_eq!(s.best.unwrap().0, [0, 2, 4, 6]);
    }

    #[test]
    fn a_budget_stops_the_search_and_says_so() {
        let s = search(&octagon(), &Pins::none(8), Require::Feasible, 10);
        assert_eq!(s.examined, 10);
        assert!(!s.complete);
        assert!(s.best.is_some());
    }

    #[test]
    fn infeasible_choices_are_skipped_unless_asked_for() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let counts = [
            Count::hard(3),
            Count::hard(3),
            Count::hard(1),
            Count::hard(1),
        ];
        let v = LoopView::polygon(&pts, &counts);
        assert_eq!(
            search(&v, &Pins::none(4), Require::Feasible, u64::MAX).best,
            None
        );
        assert!(search(&v, &Pins::none(4), Require::Anything, u64::MAX)
            .best
            .is_some());
    }
}
