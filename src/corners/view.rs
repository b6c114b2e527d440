//! The per-loop view that every corner-picking algorithm works on.
//!
//! In: a surface's outer loop (from the [`Model`]), or hand-built uses in tests and benches. Out:
//! a [`LoopView`]: per use the interior angle at its start vertex, the tangent's turning along the
//! curve, and the curve's interval data as a [`Count`]; plus prefix sums so that any chain of
//! consecutive uses (a would-be side) can be summarised in O(1) as a [`Tally`].
//!
//! Corner algorithms never look at the model: they see angles, turning and counts only. That keeps
//! them testable on synthetic loops and lets triangle, submap and node-corner picking reuse them.

use crate::model::{Curve, Firmness, Model, Surface};
use std::f64::consts::PI;
use std::ops::{Add, Sub};

/// What one curve allows for its interval count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count {
    /// `hard n`: exactly n.
    pub hard: Option<u32>,
    /// Lower bound for soft curves (default 1).
    pub min: u32,
    /// Upper bound for soft curves, if any.
    pub max: Option<u32>,
    /// The count must be even.
    pub even: bool,
    /// The interval goal (the hard count for hard curves). Only ratios of goals matter.
    pub goal: f64,
}

impl Count {
    /// A soft curve with the default bounds [1, ∞).
    pub fn soft(goal: f64) -> Self {
        Count {
            hard: None,
            min: 1,
            max: None,
            even: false,
            goal,
        }
    }

    /// One count per entry: hard-set to it, or soft with goal `soft_goal` where it is 0 (the
    /// short way tests and benchmarks write a loop's hard counts).
    pub fn hard_or_soft(hard: &[u32], soft_goal: f64) -> Vec<Self> {
        hard.iter()
            .map(|&h| {
                if h == 0 {
                    Count::soft(soft_goal)
                } else {
                    Count::hard(h)
                }
            })
            .collect()
    }

    /// A hard-set curve.
    pub fn hard(n: u32) -> Self {
        Count {
            hard: Some(n),
            min: n,
            max: Some(n),
            even: false,
            goal: f64::from(n),
        }
    }

    pub fn with_bounds(mut self, min: u32, max: Option<u32>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    pub fn with_even(mut self) -> Self {
        self.even = true;
        self
    }

    /// The interval data of a model curve.
    pub fn of_curve(curve: &Curve) -> Self {
        if let (Firmness::Hard, Some(n)) = (curve.firmness, curve.hard) {
            return Count {
                even: curve.even,
                ..Count::hard(n)
            };
        }
        Count {
            hard: None,
            min: curve.min,
            max: curve.max,
            even: curve.even,
            // Curves in a loop always have a goal; a goal-less one counts as its least value.
            goal: curve.goal.unwrap_or(f64::from(curve.min.max(1))),
        }
    }

    /// This curve's contribution to a side.
    pub fn tally(&self) -> Tally {
        let mut t = Tally {
            curves: 1,
            goal: self.goal,
            ..Tally::default()
        };
        if let Some(n) = self.hard {
            t.hard_curves = 1;
            t.hard_sum = u64::from(n);
            t.lo = u64::from(n);
            t.hi = u64::from(n);
            t.empty = u32::from(self.even && n % 2 == 1);
            return t;
        }
        let (mut lo, mut hi) = (u64::from(self.min), self.max.map(u64::from));
        if self.even {
            lo += lo % 2;
            hi = hi.map(|h| h - h % 2);
        }
        t.lo = lo;
        // A goal outside the curve's own range counts as the nearest value it can take.
        t.goal = self.goal.max(lo as f64);
        if let Some(h) = hi {
            t.goal = t.goal.min(h as f64);
        }
        match hi {
            Some(h) if h < lo => t.empty = 1,
            Some(h) if h == lo => t.hi = h,
            _ => {
                t.hi = hi.unwrap_or(lo);
                t.unbounded = u32::from(hi.is_none());
                t.soft_goal = self.goal;
                if self.even {
                    t.even_steps = 1;
                } else {
                    t.unit_steps = 1;
                }
            }
        }
        t
    }
}

/// The interval data of a chain of curves, summed. Additive, so chains come from prefix sums.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tally {
    pub curves: u32,
    pub hard_curves: u32,
    /// Sum of hard counts.
    pub hard_sum: u64,
    /// The least count the chain can take (hard counts plus soft minimums, rounded up to even for
    /// even curves).
    pub lo: u64,
    /// The greatest count over the bounded curves (meaningless alone when `unbounded > 0`).
    pub hi: u64,
    /// Curves with no upper bound.
    pub unbounded: u32,
    /// Curves that can move in steps of one (soft, not even, with room to move).
    pub unit_steps: u32,
    /// Even curves with room to move (steps of two).
    pub even_steps: u32,
    /// Curves whose own bounds admit no count at all (e.g. even with min 3 max 3).
    pub empty: u32,
    /// Sum of goals (hard counts for hard curves; a goal outside a curve's bounds is clamped).
    pub goal: f64,
    /// Sum of goals of the curves that can move: the ones that absorb a needed change.
    pub soft_goal: f64,
}

impl Add for Tally {
    type Output = Tally;
    fn add(self, o: Tally) -> Tally {
        Tally {
            curves: self.curves + o.curves,
            hard_curves: self.hard_curves + o.hard_curves,
            hard_sum: self.hard_sum + o.hard_sum,
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
            unbounded: self.unbounded + o.unbounded,
            unit_steps: self.unit_steps + o.unit_steps,
            even_steps: self.even_steps + o.even_steps,
            empty: self.empty + o.empty,
            goal: self.goal + o.goal,
            soft_goal: self.soft_goal + o.soft_goal,
        }
    }
}

impl Sub for Tally {
    type Output = Tally;
    /// Only meaningful when `o` is a prefix of `self` (prefix-sum differences).
    fn sub(self, o: Tally) -> Tally {
        Tally {
            curves: self.curves - o.curves,
            hard_curves: self.hard_curves - o.hard_curves,
            hard_sum: self.hard_sum - o.hard_sum,
            lo: self.lo - o.lo,
            hi: self.hi - o.hi,
            unbounded: self.unbounded - o.unbounded,
            unit_steps: self.unit_steps - o.unit_steps,
            even_steps: self.even_steps - o.even_steps,
            empty: self.empty - o.empty,
            goal: self.goal - o.goal,
            soft_goal: (self.soft_goal - o.soft_goal).max(0.0),
        }
    }
}

impl Tally {
    /// True when every curve of the chain is hard-set (or pinned to one value by its bounds).
    pub fn is_fixed(&self) -> bool {
        self.unit_steps == 0 && self.even_steps == 0
    }

    /// The set of counts the chain can take, or `None` when some curve admits none.
    pub fn achievable(&self) -> Option<Achievable> {
        if self.empty > 0 {
            return None;
        }
        let hi = (self.unbounded == 0).then_some(self.hi);
        let step = if self.unit_steps > 0 {
            // A curve that moves by one fills the gaps any even curve leaves.
            Step::Unit
        } else if self.even_steps > 0 {
            Step::Even
        } else {
            Step::Fixed
        };
        Some(Achievable {
            lo: self.lo,
            hi,
            step,
        })
    }
}

/// How the achievable counts of a chain are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// One value only: `lo`.
    Fixed,
    /// Every other integer: `lo, lo + 2, ...` (only even curves can move; the parity is that of
    /// the hard counts plus the fixed curves).
    Even,
    /// Every integer from `lo`.
    Unit,
}

/// The counts a chain can take: `{lo, lo + s, ..} ∩ [lo, hi]` with `s` from [`Step`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Achievable {
    pub lo: u64,
    /// `None`: unbounded above.
    pub hi: Option<u64>,
    pub step: Step,
}

impl Achievable {
    /// The parity every value has, if it is forced.
    pub fn parity(&self) -> Option<u64> {
        match self.step {
            Step::Unit => None,
            Step::Even | Step::Fixed => Some(self.lo % 2),
        }
    }

    /// The least count both can take, if any.
    pub fn common(&self, other: &Achievable) -> Option<u64> {
        let low = self.lo.max(other.lo);
        let high = match (self.hi, other.hi) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let parity = match (self.parity(), other.parity()) {
            (Some(p), Some(q)) if p != q => return None,
            (p, q) => p.or(q),
        };
        let value = match parity {
            Some(p) if low % 2 != p => low + 1,
            _ => low,
        };
        match high {
            Some(h) if value > h => None,
            _ => Some(value),
        }
    }
}

/// Whether two chains can be given the same count (opposite sides of a map).
#[inline]
pub fn compatible(p: &Tally, q: &Tally) -> bool {
    match (p.achievable(), q.achievable()) {
        (Some(a), Some(b)) => a.common(&b).is_some(),
        _ => false,
    }
}

/// One use of a curve by the loop, as corner picking sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UseView {
    /// Interior angle at the use's start vertex, radians.
    pub angle: f64,
    /// Signed turning of the tangent along the curve, radians (left positive).
    pub turning: f64,
    pub count: Count,
}

/// A loop as corner picking sees it, with prefix sums for O(1) chains.
///
/// Position `i` is both use `i` and its start vertex. A chain `(a, b)` is the uses `a..b`
/// (cyclic, `a != b`); its vertices strictly inside are `a+1..b`.
#[derive(Debug, Clone)]
pub struct LoopView {
    pub uses: Vec<UseView>,
    /// Each use's own [`Tally`].
    pub tallies: Vec<Tally>,
    /// `tally_prefix[i]` = Σ tallies of uses `0..i`.
    tally_prefix: Vec<Tally>,
    /// `turn_prefix[i]` = Σ (turning of use k + exterior turn at vertex k) for k < i.
    turn_prefix: Vec<f64>,
    /// Exterior turn π − angle at each vertex.
    pub exterior: Vec<f64>,
}

impl LoopView {
    pub fn new(uses: Vec<UseView>) -> Self {
        let n = uses.len();
        let exterior: Vec<f64> = uses.iter().map(|u| PI - u.angle).collect();
        let mut tally_prefix = Vec::with_capacity(n + 1);
        let mut turn_prefix = Vec::with_capacity(n + 1);
        let (mut t, mut turn) = (Tally::default(), 0.0);
        tally_prefix.push(t);
        turn_prefix.push(turn);
        let tallies: Vec<Tally> = uses.iter().map(|u| u.count.tally()).collect();
        for ((u, ext), tally) in uses.iter().zip(&exterior).zip(&tallies) {
            t = t + *tally;
            turn += u.turning + ext;
            tally_prefix.push(t);
            turn_prefix.push(turn);
        }
        LoopView {
            uses,
            tallies,
            tally_prefix,
            turn_prefix,
            exterior,
        }
    }

    /// The outer loop of a model surface.
    pub fn of_surface(model: &Model, surface: &Surface) -> Self {
        LoopView::new(
            surface
                .outer
                .uses
                .iter()
                .map(|u| UseView {
                    angle: u.angle,
                    turning: u.turning,
                    count: Count::of_curve(model.curve(u.curve)),
                })
                .collect(),
        )
    }

    /// A straight-sided loop through `points` (counter-clockwise), use `i` running from point `i`
    /// to point `i + 1`. For tests, benches and tools that have no model.
    pub fn polygon(points: &[[f64; 2]], counts: &[Count]) -> Self {
        let n = points.len();
        let uses = (0..n)
            .map(|i| {
                let prev = points[(i + n - 1) % n];
                let here = points[i];
                let next = points[(i + 1) % n];
                let incoming = (here[1] - prev[1]).atan2(here[0] - prev[0]);
                let outgoing = (next[1] - here[1]).atan2(next[0] - here[0]);
                let mut turn = outgoing - incoming;
                while turn <= -PI {
                    turn += 2.0 * PI;
                }
                while turn > PI {
                    turn -= 2.0 * PI;
                }
                UseView {
                    angle: PI - turn,
                    turning: 0.0,
                    count: counts[i % counts.len()],
                }
            })
            .collect();
        LoopView::new(uses)
    }

    pub fn len(&self) -> usize {
        self.uses.len()
    }

    pub fn is_empty(&self) -> bool {
        self.uses.is_empty()
    }

    /// The whole loop.
    pub fn total(&self) -> Tally {
        self.tally_prefix[self.len()]
    }

    /// Total turning: Σ turning + Σ exterior turns (2π for a simple counter-clockwise loop).
    pub fn total_turn(&self) -> f64 {
        self.turn_prefix[self.len()]
    }

    /// Tally of the uses `a..b` (cyclic; `a == b` is the empty chain).
    pub fn chain(&self, a: usize, b: usize) -> Tally {
        if a <= b {
            self.tally_prefix[b] - self.tally_prefix[a]
        } else {
            self.total() - (self.tally_prefix[a] - self.tally_prefix[b])
        }
    }

    /// Turning strictly between corners at `a` and `b`: along uses `a..b` and at the vertices
    /// strictly inside (`a` ≠ `b`).
    pub fn turn_between(&self, a: usize, b: usize) -> f64 {
        let along_and_at = if a < b {
            self.turn_prefix[b] - self.turn_prefix[a]
        } else {
            self.total_turn() - (self.turn_prefix[a] - self.turn_prefix[b])
        };
        // The prefix counts the exterior turn at `a` itself; corners' own turns are excluded.
        along_and_at - self.exterior[a]
    }

    /// The next position after `i`, cyclically.
    pub fn next(&self, i: usize) -> usize {
        if i + 1 == self.len() {
            0
        } else {
            i + 1
        }
    }
}

/// Loop positions that must be corners (`corners a c`, resolved to positions).
#[derive(Debug, Clone, Default)]
pub struct Pins {
    /// Sorted, distinct.
    positions: Vec<usize>,
    /// `prefix[i]` = pinned positions below `i`.
    prefix: Vec<u32>,
}

impl Pins {
    /// Pins for a loop of `len` positions; duplicates and out-of-range positions are dropped
    /// (the caller has reported them).
    pub fn new(len: usize, positions: &[usize]) -> Self {
        let mut sorted: Vec<usize> = positions.iter().copied().filter(|&p| p < len).collect();
        sorted.sort_unstable();
        sorted.dedup();
        let mut prefix = vec![0u32; len + 1];
        for &p in &sorted {
            prefix[p + 1] = 1;
        }
        for i in 0..len {
            prefix[i + 1] += prefix[i];
        }
        Pins {
            positions: sorted,
            prefix,
        }
    }

    pub fn none(len: usize) -> Self {
        Pins::new(len, &[])
    }

    pub fn positions(&self) -> &[usize] {
        &self.positions
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    pub fn contains(&self, p: usize) -> bool {
        self.prefix[p + 1] > self.prefix[p]
    }

    /// Pinned positions strictly between `a` and `b` going forward (cyclic, `a != b`).
    pub fn between(&self, a: usize, b: usize) -> u32 {
        let n = self.prefix.len() - 1;
        let upto = |i: usize| self.prefix[i];
        if a < b {
            upto(b) - upto(a + 1)
        } else {
            (upto(n) - upto(a + 1)) + upto(b)
        }
    }

    /// The first pinned position strictly between `a` and `b` (cyclic), if any.
    pub fn first_between(&self, a: usize, b: usize) -> Option<usize> {
        if self.between(a, b) == 0 {
            return None;
        }
        let after = self.positions.iter().copied().find(|&p| p > a);
        match after {
            Some(p) if a > b || p < b => Some(p),
            _ => self.positions.first().copied(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(lo: u64, hi: Option<u64>, step: Step) -> Achievable {
        Achievable { lo, hi, step }
    }

    #[test]
    fn a_side_of_four_soft_curves_cannot_shrink_to_three() {
        let four: Tally = (0..4)
            .map(|_| Count::soft(1.0).tally())
            .fold(Tally::default(), |a, b| a + b);
        let three = Count::hard(3).tally();
        assert_eq!(four.achievable(), Some(set(4, None, Step::Unit)));
        assert!(!compatible(&four, &three));
        assert!(compatible(&four, &Count::hard(4).tally()));
    }

    #[test]
    fn unequal_hard_sides_are_incompatible() {
        assert!(!compatible(
            &Count::hard(3).tally(),
            &Count::hard(2).tally()
        ));
        assert!(compatible(&Count::hard(3).tally(), &Count::hard(3).tally()));
    }

    #[test]
    fn even_curves_fix_a_sides_parity_unless_a_plain_soft_curve_can_move() {
        // hard 3 + an even curve: 3 + {2, 4, ..} = {5, 7, ..}: always odd.
        let odd = Count::hard(3).tally() + Count::soft(4.0).with_even().tally();
        assert_eq!(odd.achievable(), Some(set(5, None, Step::Even)));
        assert!(!compatible(&odd, &Count::hard(6).tally()));
        assert!(compatible(&odd, &Count::hard(7).tally()));
        assert!(
            !compatible(&odd, &Count::hard(3).tally()),
            "the even curve needs at least 2"
        );
        // Add one plain soft curve and every count from 6 on is reachable.
        let any = odd + Count::soft(1.0).tally();
        assert_eq!(any.achievable(), Some(set(6, None, Step::Unit)));
        assert!(compatible(&any, &Count::hard(6).tally()));
        // Two even sides of different parity never meet, whatever their ranges.
        let even = Count::hard(2).tally() + Count::soft(4.0).with_even().tally();
        assert!(!compatible(&odd, &even));
    }

    #[test]
    fn bounds_narrow_the_range_and_even_rounds_them_inwards() {
        let c = Count::soft(5.0).with_bounds(3, Some(7)).with_even().tally();
        assert_eq!(c.achievable(), Some(set(4, Some(6), Step::Even)));
        let stuck = Count::soft(3.0).with_bounds(3, Some(3)).with_even().tally();
        assert_eq!(stuck.achievable(), None);
        let pinned = Count::soft(3.0).with_bounds(3, Some(3)).tally();
        assert_eq!(pinned.achievable(), Some(set(3, Some(3), Step::Fixed)));
        // [2, 5] and [6, ∞) do not meet; [2, 6] and [6, ∞) meet at 6 only.
        let low = Count::soft(3.0).with_bounds(2, Some(5)).tally();
        let high = Count::soft(9.0).with_bounds(6, None).tally();
        assert!(!compatible(&low, &high));
        let touching = Count::soft(3.0).with_bounds(2, Some(6)).tally();
        assert_eq!(
            touching
                .achievable()
                .unwrap()
                .common(&high.achievable().unwrap()),
            Some(6)
        );
        // A single shared value of the wrong parity is no match.
        let even_high = Count::soft(8.0).with_bounds(5, None).with_even().tally();
        let up_to_five = Count::soft(3.0).with_bounds(1, Some(5)).tally();
        assert!(!compatible(&up_to_five, &even_high));
    }

    #[test]
    fn pins_count_cyclically() {
        let pins = Pins::new(8, &[6, 1, 1, 3]);
        assert_eq!(pins.positions(), &[1, 3, 6]);
        assert_eq!(pins.between(0, 4), 2);
        assert_eq!(pins.between(1, 3), 0);
        assert_eq!(pins.between(5, 2), 2);
        assert_eq!(pins.first_between(5, 2), Some(6));
        assert_eq!(pins.first_between(7, 2), Some(1));
        assert_eq!(pins.first_between(2, 5), Some(3));
        assert_eq!(pins.first_between(3, 6), None);
        assert!(pins.contains(6) && !pins.contains(7));
    }

    #[test]
    fn chains_and_turning_come_from_prefix_sums_cyclically() {
        // A unit square with one extra vertex in the middle of the bottom side.
        let pts = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let counts = [
            Count::soft(1.0),
            Count::hard(2),
            Count::soft(3.0),
            Count::soft(4.0),
            Count::soft(5.0),
        ];
        let v = LoopView::polygon(&pts, &counts);
        assert!((v.uses[1].angle - PI).abs() < 1e-12);
        assert!((v.uses[2].angle - PI / 2.0).abs() < 1e-12);
        assert!((v.total_turn() - 2.0 * PI).abs() < 1e-12);
        assert_eq!(v.chain(0, 2).curves, 2);
        assert_eq!(v.chain(0, 2).hard_sum, 2);
        assert_eq!(v.chain(3, 1).curves, 3);
        assert_eq!(v.chain(3, 1).goal, 10.0);
        // From corner 0 to corner 2 the tangent turns only at the flat vertex 1 (by 0); from 2 to
        // 0 it turns at 3 and 4 (π/2 each).
        assert!(v.turn_between(0, 2).abs() < 1e-12);
        assert!((v.turn_between(2, 0) - PI).abs() < 1e-12);
        assert!((v.turn_between(4, 3) - (2.0 * PI - v.exterior[4] - v.exterior[3])).abs() < 1e-12);
    }
}
