//! Triangle primitive corners: which three loop vertices become the corners, and whether the
//! three sides they make can take counts the primitive accepts.
//!
//! In: a [`LoopView`] and [`Pins`]. Out: the best feasible choice of three corners with its
//! [`Quality`], or `None` when no choice of three corners has feasible sides.
//!
//! The triangle primitive splits the surface into three quadrilaterals that meet at an interior
//! point; each chosen corner keeps its angle as one quad's corner, each side's middle node gets
//! a 180° split into two 90° angles, and the centre gets three angles of about 120°. A corner
//! angle between 60° and 90° therefore gives quads whose angles all lie in [60°, 120°], the
//! range a meshing engineer accepts. So the target is a band, not a single angle:
//!
//! - corner angle term: 0 for angles in [π/3, π/2]; below π/3 the map's
//!   [`corner_angle_function`] against π/3, above π/2 the same function against π/2 (with its
//!   blow-up towards π, so a straight or reflex vertex is never preferred as a corner). A right
//!   angled gusset (90°, 45°, 45°) costs only its two 45° corners, an equilateral one nothing.
//! - turn angle term: the turning strictly inside each side against 0, as for map.
//! - interval term: for each side `k` with goal `g_k` and the others' goals `g_j + g_l`, the
//!   relative excess `max(0, g_k − (g_j + g_l − 2)) / (g_j + g_l)`, doubled like the map's ratio
//!   term: a side that is longer than the other two allow must shrink.
//!
//! Feasibility (the primitive's rules): counts a, b, c with a + b + c even and each side at most
//! the sum of the other two minus 2. Sides with hard-set curves can rule a choice out; this is
//! decided exactly from each side's achievable set ([`triangle_feasible`]).
//!
//! Search: every choice of three vertices (with the pins), best quality first among the
//! feasible ones; ties keep loop order. O(n³) choices, fine for the loop sizes triangle surfaces
//! have; above [`TRIANGLE_SEARCH_LIMIT`] choices only the vertices with the [`CANDIDATES`] best
//! corner costs are combined.

use super::quality::{better, corner_angle_function, turn_angle_function, WEIGHTS};
use super::view::{Achievable, LoopView, Pins, Step, Tally};
use super::Quality;
use std::f64::consts::PI;

/// At most this many choices of three corners are scored.
pub const TRIANGLE_SEARCH_LIMIT: u64 = 200_000;

/// Above the limit, the vertices with this many lowest corner costs are combined.
pub const CANDIDATES: usize = 40;

/// The corner-angle cost of one triangle corner (zero inside [π/3, π/2]).
pub fn triangle_corner_cost(angle: f64) -> f64 {
    if angle < PI / 3.0 {
        corner_angle_function(angle, PI / 3.0)
    } else if angle > PI / 2.0 {
        corner_angle_function(angle, PI / 2.0)
    } else {
        0.0
    }
}

/// The full quality of three corners (positions in cyclic loop order).
pub fn triangle_quality(view: &LoopView, corners: [usize; 3]) -> Quality {
    let mut q = Quality::default();
    let mut goals = [0.0; 3];
    for k in 0..3 {
        let (a, b) = (corners[k], corners[(k + 1) % 3]);
        q.corner_angle += triangle_corner_cost(view.uses[a].angle);
        q.turn_angle += turn_angle_function(view.turn_between(a, b), 0.0);
        goals[k] = view.chain(a, b).goal;
    }
    for k in 0..3 {
        let others = goals[(k + 1) % 3] + goals[(k + 2) % 3];
        let excess = goals[k] - (others - 2.0);
        if excess > 0.0 {
            q.interval_ratio += 2.0 * excess / others.max(1.0);
        }
    }
    Quality {
        corner_angle: q.corner_angle * WEIGHTS.corner_angle,
        turn_angle: q.turn_angle * WEIGHTS.turn_angle,
        interval_ratio: q.interval_ratio * WEIGHTS.interval_ratio,
    }
}

/// Whether three counts satisfy the triangle rules.
pub fn triangle_rules_hold(a: u64, b: u64, c: u64) -> bool {
    (a + b + c) % 2 == 0 && a + 2 <= b + c && b + 2 <= a + c && c + 2 <= a + b
}

/// A side's achievable counts as a finite progression `lo, lo + step, .., hi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Progression {
    lo: u64,
    hi: u64,
    /// 0 for a single value.
    step: u64,
}

impl Progression {
    fn of(a: &Achievable, cap: u64) -> Option<Self> {
        let hi = a.hi.unwrap_or(cap).min(cap.max(a.lo));
        let step = match a.step {
            Step::Fixed => 0,
            Step::Even => 2,
            Step::Unit => 1,
        };
        let hi = if step == 2 { hi - (hi - a.lo) % 2 } else { hi };
        let hi = if step == 0 { a.lo } else { hi };
        Some(Progression { lo: a.lo, hi, step })
    }

    /// The values at most `limit`, if any.
    fn at_most(self, limit: u64) -> Option<Self> {
        if self.lo > limit {
            return None;
        }
        let hi = self.hi.min(limit);
        let hi = if self.step == 2 {
            hi - (hi - self.lo) % 2
        } else {
            hi
        };
        let step = if hi == self.lo { 0 } else { self.step };
        Some(Progression {
            lo: self.lo,
            hi,
            step,
        })
    }

    /// The sumset, which is again a progression (a unit range of two or more values fills the
    /// gaps of an even one).
    fn plus(self, o: Progression) -> Progression {
        let step = match (self.step, o.step) {
            (0, s) | (s, 0) => s,
            (1, _) | (_, 1) => 1,
            _ => 2,
        };
        Progression {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
            step,
        }
    }

    fn contains(self, v: u64) -> bool {
        v >= self.lo
            && v <= self.hi
            && match self.step {
                0 => v == self.lo,
                s => (v - self.lo) % s == 0,
            }
    }
}

/// Whether three sides can take counts a, b, c with a + b + c even and each at most the other
/// two minus 2.
///
/// Each rule is `2x ≤ S − 2` for the total `S`, so for every even `S` the sides may take values
/// up to `S/2 − 1` and the question is whether `S` lies in the sum of those sets (sums of
/// progressions are progressions). Unbounded sides are capped at `Σ lo + Σ finite hi + 4`: a
/// solution with a larger value stays a solution when the largest values shrink together
/// (by 1 or 2 to keep each side's spacing), until they are within that cap.
pub fn triangle_feasible(sides: [&Tally; 3]) -> bool {
    let mut ach = Vec::with_capacity(3);
    for s in sides {
        match s.achievable() {
            Some(a) => ach.push(a),
            None => return false,
        }
    }
    let cap = ach.iter().map(|a| a.lo + a.hi.unwrap_or(0)).sum::<u64>() + 4;
    let mut prog = Vec::with_capacity(3);
    for a in &ach {
        match Progression::of(a, cap) {
            Some(p) => prog.push(p),
            None => return false,
        }
    }
    let lo_sum: u64 = prog.iter().map(|p| p.lo).sum();
    let hi_sum: u64 = prog.iter().map(|p| p.hi).sum();
    let mut total = lo_sum + lo_sum % 2;
    while total <= hi_sum {
        let limit = total / 2 - 1;
        let clipped: Option<Vec<Progression>> = if total >= 2 {
            prog.iter().map(|p| p.at_most(limit)).collect()
        } else {
            None
        };
        if let Some(c) = clipped {
            if c[0].plus(c[1]).plus(c[2]).contains(total) {
                return true;
            }
        }
        total += 2;
    }
    false
}

/// The three sides of a choice.
fn sides(view: &LoopView, c: [usize; 3]) -> [Tally; 3] {
    [
        view.chain(c[0], c[1]),
        view.chain(c[1], c[2]),
        view.chain(c[2], c[0]),
    ]
}

/// Whether three corners (cyclic order) give sides the primitive accepts.
pub fn corners_feasible(view: &LoopView, c: [usize; 3]) -> bool {
    let [a, b, s] = sides(view, c);
    triangle_feasible([&a, &b, &s])
}

/// What [`pick_triangle`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct TrianglePick {
    pub choice: Option<([usize; 3], Quality)>,
    /// Choices scored.
    pub examined: u64,
    /// Only the best [`CANDIDATES`] vertices were combined (the loop had too many choices).
    pub narrowed: bool,
}

/// The best feasible choice of three corners containing every pin.
pub fn pick_triangle(view: &LoopView, pins: &Pins) -> TrianglePick {
    let n = view.len();
    let mut none = TrianglePick {
        choice: None,
        examined: 0,
        narrowed: false,
    };
    if n < 3 || pins.len() > 3 {
        return none;
    }
    let all = (n as u64) * (n as u64 - 1) * (n as u64 - 2) / 6;
    let mut pool: Vec<usize> = (0..n).collect();
    if all > TRIANGLE_SEARCH_LIMIT {
        pool.sort_by(|&x, &y| {
            triangle_corner_cost(view.uses[x].angle)
                .total_cmp(&triangle_corner_cost(view.uses[y].angle))
                .then(x.cmp(&y))
        });
        pool.truncate(CANDIDATES);
        pool.extend(pins.positions());
        pool.sort_unstable();
        pool.dedup();
        none.narrowed = true;
    }
    let mut best: Option<([usize; 3], Quality)> = None;
    let m = pool.len();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let c = [pool[i], pool[j], pool[k]];
                if pins.positions().iter().any(|p| !c.contains(p)) {
                    continue;
                }
                none.examined += 1;
                let q = triangle_quality(view, c);
                let improves = best
                    .as_ref()
                    .is_none_or(|(_, b)| better(q.total(), b.total()));
                if improves && corners_feasible(view, c) {
                    best = Some((c, q));
                }
            }
        }
    }
    none.choice = best;
    none
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;

    /// Every (a, b, c) with each side's counts enumerated up to `bound`.
    fn brute(sides: [&[Count]; 3], bound: u64) -> bool {
        let values = |counts: &[Count]| -> Vec<u64> {
            // All sums of per-curve values within bounds.
            let mut sums = vec![0u64];
            for c in counts {
                let (lo, hi) = match c.hard {
                    Some(h) => (u64::from(h), u64::from(h)),
                    None => (u64::from(c.min), c.max.map_or(bound, u64::from)),
                };
                let mut next = Vec::new();
                for s in &sums {
                    for v in lo..=hi {
                        if c.even && v % 2 == 1 {
                            continue;
                        }
                        if s + v <= 3 * bound {
                            next.push(s + v);
                        }
                    }
                }
                next.sort_unstable();
                next.dedup();
                sums = next;
            }
            sums
        };
        let (a, b, c) = (values(sides[0]), values(sides[1]), values(sides[2]));
        a.iter().any(|&x| {
            b.iter()
                .any(|&y| c.iter().any(|&z| triangle_rules_hold(x, y, z)))
        })
    }

    fn tally(counts: &[Count]) -> Tally {
        counts.iter().fold(Tally::default(), |t, c| t + c.tally())
    }

    #[test]
    fn feasibility_matches_brute_force_on_small_hard_and_even_sides() {
        let kinds = [
            Count::hard(1),
            Count::hard(2),
            Count::hard(3),
            Count::hard(6),
            Count::soft(3.0),
            Count::soft(3.0).with_even(),
            Count::soft(2.0).with_bounds(2, Some(3)),
            Count::soft(2.0).with_bounds(1, Some(1)),
            Count::soft(4.0).with_bounds(3, Some(3)).with_even(),
        ];
        let mut checked = 0;
        for a in &kinds {
            for b in &kinds {
                for c in &kinds {
                    for extra in [None, Some(Count::hard(1))] {
                        let side_a: Vec<Count> = std::iter::once(*a).chain(extra).collect();
                        let sides = [
                            side_a.as_slice(),
                            std::slice::from_ref(b),
                            std::slice::from_ref(c),
                        ];
                        let got = triangle_feasible([
                            &tally(sides[0]),
                            &tally(sides[1]),
                            &tally(sides[2]),
                        ]);
                        assert_eq!(got, brute(sides, 14), "{a:?} {b:?} {c:?} {extra:?}");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 9 * 9 * 9 * 2);
    }

    #[test]
    fn hard_sides_that_break_the_triangle_rules_are_infeasible() {
        let t = |n: u32| Count::hard(n).tally();
        assert!(triangle_feasible([&t(2), &t(2), &t(2)]));
        // 6 > 2 + 2 - 2.
        assert!(!triangle_feasible([&t(6), &t(2), &t(2)]));
        // Odd total.
        assert!(!triangle_feasible([&t(3), &t(3), &t(3)]));
        // A soft side adapts: 6, 2, x with 6 ≤ x, x ≤ 6 → x = 6, total 14 is even.
        assert!(triangle_feasible([&t(6), &t(2), &Count::soft(1.0).tally()]));
        // An even soft side against 6 and 3: x ≤ 7, x ≥ 5, x even, 9 + x even → none.
        assert!(!triangle_feasible([
            &t(6),
            &t(3),
            &Count::soft(1.0).with_even().tally()
        ]));
    }

    #[test]
    fn corner_cost_is_zero_between_sixty_and_ninety_degrees() {
        assert_eq!(triangle_corner_cost(PI / 3.0), 0.0);
        assert_eq!(triangle_corner_cost(PI / 2.0), 0.0);
        assert_eq!(triangle_corner_cost(0.4 * PI), 0.0);
        assert!(triangle_corner_cost(PI / 4.0) > 0.0);
        assert!(triangle_corner_cost(0.75 * PI) > 0.0);
        assert!(triangle_corner_cost(PI) > triangle_corner_cost(0.75 * PI));
    }

    #[test]
    fn a_right_gusset_with_a_split_hypotenuse_keeps_its_three_vertices() {
        // (0,0) (4,0) (2,2) (0,4): the midpoint of the hypotenuse is a flat vertex.
        let pts = [[0.0, 0.0], [4.0, 0.0], [2.0, 2.0], [0.0, 4.0]];
        let v = LoopView::polygon(
            &pts,
            &[
                Count::soft(4.0),
                Count::soft(2.0),
                Count::soft(2.0),
                Count::soft(4.0),
            ],
        );
        let got = pick_triangle(&v, &Pins::none(4));
        let (c, q) = got.choice.expect("feasible");
        assert_eq!(c, [0, 1, 3]);
        // Sides 4, 4, 4: no interval term; two 45° corners cost the same.
        assert_eq!(q.interval_ratio, 0.0);
        assert!((q.corner_angle - 2.0 * triangle_corner_cost(PI / 4.0)).abs() < 1e-9);
    }

    #[test]
    fn a_choice_whose_hard_sides_break_the_rules_is_skipped_for_a_feasible_one() {
        // A square: any three vertices; with the bottom hard 10 and the others hard 2, the
        // sides are (10, 2, 4) or similar for every choice that keeps the bottom in one side
        // with nothing else... only choices that split the loop 10 | 2+2 | 2 fail.
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let counts = [
            Count::hard(4),
            Count::hard(2),
            Count::hard(2),
            Count::hard(2),
        ];
        let v = LoopView::polygon(&pts, &counts);
        let got = pick_triangle(&v, &Pins::none(4));
        let (c, _) = got.choice.expect("feasible");
        let s = sides(&v, c);
        assert!(triangle_rules_hold(s[0].lo, s[1].lo, s[2].lo), "{c:?}");
        // Pinning the choice 0, 1, 2 gives sides 4, 2, 4: fine. Pinning 1, 2, 3 gives 2, 2, 6:
        // 6 > 2 + 2 - 2, so no choice with those pins exists.
        let pins = Pins::new(4, &[1, 2, 3]);
        assert!(pick_triangle(&v, &pins).choice.is_none());
    }
}
