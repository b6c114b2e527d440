//! Incremental shifting (§2.1, §2.2): improve a feasible choice of four map corners by moving
//! corners to neighbouring vertices.
//!
//! In: a [`LoopView`], [`Pins`] and a feasible choice (positions sorted). Out: a [`Shifted`]:
//! the final choice, its quality, the quality it started from and how many moves were made.
//!
//! A move takes one unpinned corner, or two, one vertex forwards or backwards each (8 single
//! moves and 24 double moves). Every round evaluates all of them (feasibility and the full
//! quality, [`map_quality`], both O(1) from prefix sums) and makes the best one that keeps the
//! choice feasible and improves the quality by more than rounding noise ([`better`]); it stops
//! when none does. Moving two corners at once matters where opposite sides must stay equal: with
//! every curve hard-set no single move keeps a choice feasible. The quality strictly decreases,
//! so the walk ends; each round costs O(1), and a walk is at most a few rounds per vertex a
//! corner travels. Ties go to the first move in the order above, so the result is deterministic.

use super::quality::{better, map_feasible, map_quality};
use super::view::{LoopView, Pins};
use super::Quality;

/// The result of shifting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifted {
    /// The final choice, positions sorted.
    pub corners: [usize; 4],
    pub quality: Quality,
    /// The quality of the choice shifting started from.
    pub before: Quality,
    pub moves: u32,
}

impl Shifted {
    /// How much the total quality went down (0 when nothing moved).
    pub fn gain(&self) -> f64 {
        self.before.total() - self.quality.total()
    }
}

/// Shift `start` (feasible, sorted) until no move improves it.
pub fn shift(view: &LoopView, pins: &Pins, start: [usize; 4]) -> Shifted {
    let n = view.len();
    let before = map_quality(view, start);
    let mut out = Shifted {
        corners: start,
        quality: before,
        before,
        moves: 0,
    };
    if n <= 4 || !map_feasible(view, start) {
        return out;
    }
    // Each round strictly lowers the quality; the bound only guards against a float surprise.
    let rounds = 64 * n + 1024;
    for _ in 0..rounds {
        // Sorting after a move across position 0 reorders the corners: which indices are
        // pinned is recomputed every round.
        let moves = moves(pins, out.corners);
        let mut best: Option<([usize; 4], Quality)> = None;
        for m in &moves {
            let mut c = out.corners;
            for &(k, d) in m {
                c[k] = (c[k] as isize + d).rem_euclid(n as isize) as usize;
            }
            let mut sorted = c;
            sorted.sort_unstable();
            if sorted.windows(2).any(|w| w[0] == w[1]) || sorted == out.corners {
                continue;
            }
            if !map_feasible(view, sorted) {
                continue;
            }
            let q = map_quality(view, sorted);
            let bar = best.map_or(out.quality.total(), |(_, b)| b.total());
            if better(q.total(), bar) {
                best = Some((sorted, q));
            }
        }
        let Some((c, q)) = best else { break };
        out.corners = c;
        out.quality = q;
        out.moves += 1;
    }
    out
}

/// Every single and double move of the unpinned corners, in a fixed order.
fn moves(pins: &Pins, corners: [usize; 4]) -> Vec<Vec<(usize, isize)>> {
    let free: Vec<usize> = (0..4).filter(|&k| !pins.contains(corners[k])).collect();
    let mut out: Vec<Vec<(usize, isize)>> = Vec::new();
    for &k in &free {
        for d in [1, -1] {
            out.push(vec![(k, d)]);
        }
    }
    for (x, &k) in free.iter().enumerate() {
        for &l in &free[x + 1..] {
            for d in [1, -1] {
                for e in [1, -1] {
                    out.push(vec![(k, d), (l, e)]);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;

    /// A 4 × 1 rectangle with three vertices on the bottom and top.
    fn slab(counts: &[Count]) -> LoopView {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0],
            [4.0, 0.0],
            [4.0, 1.0],
            [3.0, 1.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        LoopView::polygon(&pts, counts)
    }

    #[test]
    fn shifting_walks_corners_to_the_right_angles() {
        let v = slab(&[Count::soft(1.0)]);
        let none = Pins::none(10);
        let start = [1, 4, 5, 8];
        let got = shift(&v, &none, start);
        assert_eq!(got.corners, [0, 4, 5, 9]);
        assert!(got.quality.total() < 1e-9, "{:?}", got.quality);
        assert!(got.gain() > 1.0);
        assert_eq!(got.moves, 1, "one double move takes corners 1 and 8 home");
    }

    #[test]
    fn pinned_corners_stay() {
        let v = slab(&[Count::soft(1.0)]);
        let got = shift(&v, &Pins::new(10, &[1]), [1, 4, 5, 8]);
        // The flat pinned vertex stays a corner; the right angle beside it takes another, and
        // that beats keeping the three other right angles.
        assert_eq!(got.corners, [0, 1, 4, 5]);
        let three_right_angles = map_quality(&v, [1, 4, 5, 9]).total();
        assert!(got.quality.total() < three_right_angles);
        assert!(got.quality.total() < got.before.total());
    }

    #[test]
    fn all_hard_loops_move_in_pairs() {
        // Every curve hard 1: opposite sides must stay equal, so only double moves are feasible.
        let v = slab(&[Count::hard(1)]);
        let got = shift(&v, &Pins::none(10), [1, 4, 6, 9]);
        assert!(map_feasible(&v, got.corners));
        assert_eq!(got.corners, [0, 4, 5, 9]);
        assert!(got.moves >= 1);
    }

    #[test]
    fn a_pin_stays_when_a_corner_moves_across_position_zero() {
        // Corner 0 moving back to 9 re-sorts the corners; the pinned 4 must stay.
        let v = slab(&[Count::soft(1.0)]);
        let got = shift(&v, &Pins::new(10, &[4]), [0, 3, 4, 8]);
        assert!(got.corners.contains(&4), "{:?}", got.corners);
        assert!(got.quality.total() <= got.before.total());
    }

    #[test]
    fn no_move_means_no_change() {
        let v = slab(&[Count::soft(1.0)]);
        let got = shift(&v, &Pins::none(10), [0, 4, 5, 9]);
        assert_eq!(got.moves, 0);
        assert_eq!(got.gain(), 0.0);
    }
}
