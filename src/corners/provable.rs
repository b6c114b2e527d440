//! Provable corner picking (§2.2 of Mitchell 1997): a feasible choice of four map corners
//! whenever one exists, decided by the number of soft curves.
//!
//! In: a [`LoopView`] and [`Pins`]. Out: a [`Provable`]: a feasible choice (positions sorted),
//! or none together with whether that is proven and, when it is, why ([`Why`]). The caller
//! ([`pick_map`](super::pick_map)) then improves a found choice by incremental shifting
//! ([`super::shift`]).
//!
//! The cases hold when every curve is either *fixed* (hard-set, or bounds that leave one count)
//! or *simple soft* (`min` 1, no `max`, not `even`): a side with a soft curve can then take any
//! count from its least one (hard counts plus one per soft curve) up, and a side without one
//! exactly its sum. Opposite sides match when both are soft, when the soft one's least count is
//! at most the fixed one's sum, or when both are fixed with equal sums. With `k` soft curves
//! and `n` curves:
//!
//! - **k ≥ 3, O(n)**: a choice always exists. With four or more soft curves every side gets
//!   one. With three, one soft curve alone on a side, opposite a run of hard curves between the
//!   other two (its sum is at least 1), and the other two on the remaining opposite sides; of
//!   the (at most three) runs, the one giving the best quality.
//! - **k = 0, O(n)** (the paper states O(n log n) and left it unimplemented): opposite sides
//!   are equal exactly when both pairs of opposite corners halve the loop's total `W`. Walking
//!   two corners in lock-step over the prefix sums of the hard counts finds every halving pair
//!   (a *diameter*); any two distinct diameters cross, so a choice exists exactly when `W` is
//!   even and there are at least two. Among them the choice keeps, for each of the eight
//!   diameters with the cheapest corner angles, the partner diameter of best full quality
//!   (O(n) more).
//! - **k = 1, O(n² log n)**: the soft curve `S` lies on side R; its opposite T and the other
//!   pair H1, H2 are hard, with H1 = H2 = A and R's least count at most T. Unrolled from just
//!   after `S` (prefix sums Q, total of the hard curves W), with H1 = [i, j) and H2 = [k, l)
//!   that condition is `2 (Q[k] − Q[i]) ≥ W + 1`: it depends on the first corner of each only,
//!   so for each sum A the earliest candidate side H1 and the latest H2 decide (the paper's
//!   "h1 and h2 closest to S"). The candidate sides come in order of A from a k-way merge of the
//!   n runs of sums that start at each vertex (a binary heap of n cursors, O(n) memory); the
//!   search stops at the first A that works. Sums above (W − 1) / 2 cannot be H1 or H2 and are
//!   never generated.
//! - **k = 2, O(n² log n)**: soft curves on adjacent sides are found in O(n log n): sliding the
//!   two outer corners towards the soft curves keeps a choice feasible, so those corners sit just
//!   before the first soft curve and just after the second, and for each position of the shared
//!   corner a binary search over the prefix sums of the hard arc finds the fourth (the paper
//!   checks all pairs, O(n²)). Solutions with both on one side, or on opposite sides, survive
//!   when one of the two (for opposite sides: the one whose side is longer) is hard-set to 1, so
//!   they are found by the one-soft case run once for each soft curve.
//!
//! Other bounds (`max`, `even`, `min` other than 1) and, except in the no-soft case, pinned
//! corners break the arguments above; then the search over every choice containing the pins
//! decides ([`exhaustive::search`]: C(n − p, 4 − p) choices for p pins, O(n⁴) without pins, each
//! checked exactly in O(1)), up to [`FALLBACK_BUDGET`] choices. It is exact up to about 85 curves
//! without pins; beyond the budget it reports that it stopped, never a wrong "infeasible". A
//! curve whose own bounds admit no count makes every choice infeasible.

use super::exhaustive::{self, FALLBACK_BUDGET};
use super::heuristic::{corner_costs, Require};
use super::quality::{better, map_feasible, map_quality};
use super::view::{LoopView, Pins};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Which argument decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// Every curve fixed.
    NoSoft,
    OneSoft,
    TwoSoft,
    ThreeOrMore,
    /// Bounds other than `min` 1 without `max` or `even`: the search over every choice.
    SearchForBounds,
    /// Pinned corners with soft curves: the search over every choice containing the pins.
    SearchForPins,
}

impl Case {
    pub fn as_str(self) -> &'static str {
        match self {
            Case::NoSoft => "no soft curves",
            Case::OneSoft => "one soft curve",
            Case::TwoSoft => "two soft curves",
            Case::ThreeOrMore => "three or more soft curves",
            Case::SearchForBounds => "search for bounds",
            Case::SearchForPins => "search for pins",
        }
    }
}

/// Why no choice exists, when the provable path proves it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Why {
    /// No soft curves and an odd total: opposite sides equal means the loop is even.
    OddTotal { total: u64 },
    /// No soft curves: fewer than two pairs of vertices halve the loop (the pairs, as
    /// positions; with pins, only the pairs through them count).
    TooFewHalvings {
        total: u64,
        pairs: Vec<(usize, usize)>,
    },
    /// One or two soft curves (positions): no two opposite hard sides with equal sums leave the
    /// soft side short enough (and, with two, no adjacent placement works either).
    NoEqualSides { soft: Vec<usize> },
    /// A curve (position) whose bounds admit no count.
    EmptyCurve { position: usize },
    /// The exhaustive search examined every choice.
    Searched,
}

/// What the provable path found.
#[derive(Debug, Clone, PartialEq)]
pub struct Provable {
    /// A feasible choice, positions sorted.
    pub choice: Option<[usize; 4]>,
    pub case: Case,
    /// With no choice: why none exists (`None`: the search stopped at its budget).
    pub why: Option<Why>,
    /// Choices examined by the search (0 for the cases).
    pub examined: u64,
}

/// The loop as the cases see it: per use its least count and whether it is simple soft.
struct Simple {
    weight: Vec<u64>,
    soft: Vec<usize>,
}

enum Kind {
    Simple(Simple),
    Bounds,
    Empty(usize),
}

fn classify(view: &LoopView) -> Kind {
    let mut weight = Vec::with_capacity(view.len());
    let mut soft = Vec::new();
    let mut bounds = false;
    for (i, t) in view.tallies.iter().enumerate() {
        if t.empty > 0 {
            return Kind::Empty(i);
        }
        if t.is_fixed() && t.lo >= 1 {
            weight.push(t.lo);
        } else if t.unit_steps == 1 && t.unbounded == 1 && t.even_steps == 0 && t.lo == 1 {
            weight.push(1);
            soft.push(i);
        } else {
            bounds = true;
            weight.push(t.lo);
        }
    }
    if bounds {
        Kind::Bounds
    } else {
        Kind::Simple(Simple { weight, soft })
    }
}

/// A feasible choice of four corners if one exists; see the module docs.
pub fn pick(view: &LoopView, pins: &Pins) -> Provable {
    let n = view.len();
    let none = |case, why| Provable {
        choice: None,
        case,
        why,
        examined: 0,
    };
    if n < 4 || pins.len() > 4 {
        return none(Case::SearchForPins, Some(Why::Searched));
    }
    let simple = match classify(view) {
        Kind::Empty(position) => {
            return none(Case::SearchForBounds, Some(Why::EmptyCurve { position }))
        }
        Kind::Bounds => return search(view, pins, Case::SearchForBounds),
        Kind::Simple(s) => s,
    };
    let k = simple.soft.len();
    if k == 0 {
        return match no_soft(view, &simple.weight, pins) {
            Ok(c) => found(c, Case::NoSoft),
            Err(why) => none(Case::NoSoft, Some(why)),
        };
    }
    if !pins.is_empty() {
        return search(view, pins, Case::SearchForPins);
    }
    let (case, got) = match k {
        1 => (Case::OneSoft, one_soft(&simple.weight, simple.soft[0])),
        2 => (
            Case::TwoSoft,
            two_soft(&simple.weight, simple.soft[0], simple.soft[1]),
        ),
        _ => (Case::ThreeOrMore, Some(three_or_more(view, &simple.soft))),
    };
    match got {
        // The arguments guarantee feasibility; the check guards the implementation.
        Some(c) if map_feasible(view, c) => found(c, case),
        Some(_) => {
            debug_assert!(
                false,
                "the {} case returned an infeasible choice",
                case.as_str()
            );
            search(view, pins, case)
        }
        None => none(
            case,
            Some(Why::NoEqualSides {
                soft: simple.soft.clone(),
            }),
        ),
    }
}

fn found(mut c: [usize; 4], case: Case) -> Provable {
    c.sort_unstable();
    Provable {
        choice: Some(c),
        case,
        why: None,
        examined: 0,
    }
}

fn search(view: &LoopView, pins: &Pins, case: Case) -> Provable {
    let s = exhaustive::search(view, pins, Require::Feasible, FALLBACK_BUDGET);
    Provable {
        choice: s.best.map(|b| b.0),
        case,
        why: (s.best.is_none() && s.complete).then_some(Why::Searched),
        examined: s.examined,
    }
}

/// Prefix sums: `p[i]` = Σ `w[0..i]`.
fn prefix(w: impl Iterator<Item = u64>) -> Vec<u64> {
    let mut p = vec![0];
    let mut s = 0;
    for x in w {
        s += x;
        p.push(s);
    }
    p
}

/// No soft curves: two distinct halving pairs (diameters), chosen for quality.
fn no_soft(view: &LoopView, w: &[u64], pins: &Pins) -> Result<[usize; 4], Why> {
    let n = w.len();
    let p = prefix(w.iter().copied());
    let total = p[n];
    if total % 2 == 1 {
        return Err(Why::OddTotal { total });
    }
    let half = total / 2;
    // Lock-step walk: `j` only moves forward as `i` does.
    let mut diameters: Vec<(usize, usize)> = Vec::new();
    let mut j = 0;
    for i in 0..n {
        if p[i] >= half {
            break;
        }
        let target = p[i] + half;
        while p[j] < target {
            j += 1;
        }
        if p[j] == target {
            diameters.push((i, j));
        }
    }
    let on = |d: &(usize, usize), x: usize| d.0 == x || d.1 == x;
    // Pins restrict the diameters: each pin must be an end of a chosen one.
    let mut required: Vec<usize> = Vec::new();
    for &pin in pins.positions() {
        match diameters.iter().position(|d| on(d, pin)) {
            Some(at) if !required.contains(&at) => required.push(at),
            Some(_) => {}
            None => {
                return Err(Why::TooFewHalvings {
                    total,
                    pairs: Vec::new(),
                })
            }
        }
    }
    if diameters.len() < 2 || required.len() > 2 {
        let pairs = if required.len() > 2 {
            required.iter().map(|&r| diameters[r]).collect()
        } else {
            diameters
        };
        return Err(Why::TooFewHalvings { total, pairs });
    }
    let choice = |a: (usize, usize), b: (usize, usize)| {
        let mut c = [a.0, a.1, b.0, b.1];
        c.sort_unstable();
        c
    };
    if required.len() == 2 {
        return Ok(choice(diameters[required[0]], diameters[required[1]]));
    }
    let firsts: Vec<usize> = if let Some(&r) = required.first() {
        vec![r]
    } else {
        let costs = corner_costs(view);
        let mut order: Vec<usize> = (0..diameters.len()).collect();
        let cost = |d: (usize, usize)| costs[d.0] + costs[d.1];
        order.sort_by(|&x, &y| {
            cost(diameters[x])
                .total_cmp(&cost(diameters[y]))
                .then(x.cmp(&y))
        });
        order.truncate(FIRST_DIAMETERS);
        order
    };
    let mut best: Option<(f64, [usize; 4])> = None;
    for &f in &firsts {
        for (g, &d) in diameters.iter().enumerate() {
            if g == f {
                continue;
            }
            let c = choice(diameters[f], d);
            let q = map_quality(view, c).total();
            if best.is_none_or(|(b, _)| better(q, b)) {
                best = Some((q, c));
            }
        }
    }
    best.map(|(_, c)| c).ok_or(Why::TooFewHalvings {
        total,
        pairs: diameters,
    })
}

/// How many diameters the no-soft case pairs with every other (cheapest corner angles first).
const FIRST_DIAMETERS: usize = 8;

/// One soft curve at position `s` (its weight 1; every other weight fixed).
fn one_soft(w: &[u64], s: usize) -> Option<[usize; 4]> {
    let n = w.len();
    let len = n - 1;
    // Linear index t is the vertex at the start of use s + 1 + t; t = len is the start of `s`.
    let q = prefix((0..len).map(|t| w[(s + 1 + t) % n]));
    let hard = q[len];
    let m = w[s];
    if hard < m + 2 {
        return None;
    }
    // 2A + T + R = hard + m with T ≥ R ≥ m.
    let cap = (hard - m) / 2;
    let mut heap: BinaryHeap<Reverse<(u64, usize, usize)>> = BinaryHeap::with_capacity(len);
    for i in 0..len {
        let a = q[i + 1] - q[i];
        if a <= cap {
            heap.push(Reverse((a, i, i + 1)));
        }
    }
    let advance = |heap: &mut BinaryHeap<_>, i: usize, j: usize| {
        if j < len {
            let a = q[j + 1] - q[i];
            if a <= cap {
                heap.push(Reverse((a, i, j + 1)));
            }
        }
    };
    while let Some(Reverse((a, i, j))) = heap.pop() {
        let (first, mut last) = ((i, j), (i, j));
        advance(&mut heap, i, j);
        while let Some(&Reverse((b, k, l))) = heap.peek() {
            if b != a {
                break;
            }
            heap.pop();
            last = (k, l);
            advance(&mut heap, k, l);
        }
        if first.1 < last.0 && 2 * (q[last.0] - q[first.0]) >= hard + m {
            let at = |t: usize| (s + 1 + t) % n;
            return Some([at(first.0), at(first.1), at(last.0), at(last.1)]);
        }
    }
    None
}

/// Two soft curves at positions `p < r`.
fn two_soft(w: &[u64], p: usize, r: usize) -> Option<[usize; 4]> {
    adjacent(w, p, r)
        .or_else(|| adjacent(w, r, p))
        .or_else(|| one_soft(w, p))
        .or_else(|| one_soft(w, r))
}

/// Soft curves `a` and `b` on adjacent sides X ∋ a, Y ∋ b (X just before Y), in the canonical
/// form: X starts at `a`, Y ends just after `b`.
fn adjacent(w: &[u64], a: usize, b: usize) -> Option<[usize; 4]> {
    let n = w.len();
    let d = (b + n - a) % n;
    // Relative prefix sums from a: rp[t] = Σ w[a .. a + t].
    let rp = prefix((0..n).map(|t| w[(a + t) % n]));
    // Corner 4 at relative t in d + 2 ..= n − 1 (both hard sides non-empty).
    if d + 2 > n - 1 {
        return None;
    }
    let (after_y, total) = (rp[d + 1], rp[n]);
    let fours = &rp[d + 2..n];
    for (c, &x) in rp.iter().enumerate().take(d + 1).skip(1) {
        // X = [0, c): least count x = rp[c]; Y = [c, d + 1): rp[d + 1] − x.
        // X' = [d + 1, t) ≥ X and Y' = [t, n) ≥ Y.
        let low = x + after_y;
        let high = total - after_y + x;
        let at = fours.partition_point(|&x| x < low);
        if at < fours.len() && fours[at] <= high {
            let t = d + 2 + at;
            return Some([a, (a + c) % n, (b + 1) % n, (a + t) % n]);
        }
    }
    None
}

/// Three or more soft curves (positions sorted): always feasible. With three, each hard gap
/// gives a construction; the one of best quality is kept.
fn three_or_more(view: &LoopView, soft: &[usize]) -> [usize; 4] {
    let n = view.len();
    if soft.len() >= 4 {
        return [soft[0], soft[1], soft[2], soft[3]];
    }
    // A gap of hard curves after soft curve c and before a; b is the third. Then b alone, the
    // side from b + 1 through c, the gap, and the side from a up to b.
    let next = |k: usize| soft[(k + 1) % 3];
    let mut best: Option<(f64, [usize; 4])> = None;
    for g in (0..3).filter(|&k| (soft[k] + 1) % n != next(k)) {
        let (c, a, b) = (soft[g], next(g), soft[(g + 2) % 3]);
        let mut choice = [b, (b + 1) % n, (c + 1) % n, a];
        choice.sort_unstable();
        let q = map_quality(view, choice).total();
        if best.is_none_or(|(x, _)| better(q, x)) {
            best = Some((q, choice));
        }
    }
    best.expect("three soft curves and at least four curves leave a hard gap")
        .1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::view::Count;
    use std::f64::consts::PI;

    fn circle(counts: &[Count]) -> LoopView {
        let n = counts.len();
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [t.cos(), t.sin()]
            })
            .collect();
        LoopView::polygon(&pts, counts)
    }

    /// Hard counts, 0 for a soft curve.
    fn counts(hard: &[u32]) -> Vec<Count> {
        hard.iter()
            .map(|&h| {
                if h == 0 {
                    Count::soft(2.0)
                } else {
                    Count::hard(h)
                }
            })
            .collect()
    }

    fn run(hard: &[u32]) -> Provable {
        let v = circle(&counts(hard));
        pick(&v, &Pins::none(v.len()))
    }

    #[test]
    fn no_soft_curves_need_two_halving_pairs() {
        // 2 3 1 2 3 1: total 12, halves at every vertex: (0,3), (1,4), (2,5).
        let got = run(&[2, 3, 1, 2, 3, 1]);
        assert_eq!(got.case, Case::NoSoft);
        let c = got.choice.unwrap();
        let v = circle(&counts(&[2, 3, 1, 2, 3, 1]));
        assert!(map_feasible(&v, c), "{c:?}");
        // Odd total.
        assert_eq!(
            run(&[2, 3, 1, 2, 3, 2]).why,
            Some(Why::OddTotal { total: 13 })
        );
        // 4 1 1 2: total 8; only vertices 0 and 1 (prefix sums 0 and 4) halve it.
        let got = run(&[4, 1, 1, 2]);
        assert_eq!(
            got.why,
            Some(Why::TooFewHalvings {
                total: 8,
                pairs: vec![(0, 1)]
            })
        );
    }

    #[test]
    fn pins_must_be_ends_of_halving_pairs() {
        let v = circle(&counts(&[2, 3, 1, 2, 3, 1]));
        let got = pick(&v, &Pins::new(6, &[1]));
        let c = got.choice.unwrap();
        assert!(c.contains(&1) && c.contains(&4), "{c:?}");
        let got = pick(&v, &Pins::new(6, &[0, 1, 2]));
        assert_eq!(got.choice, None);
        assert_eq!(
            got.why,
            Some(Why::TooFewHalvings {
                total: 12,
                pairs: vec![(0, 3), (1, 4), (2, 5)]
            })
        );
    }

    #[test]
    fn one_soft_curve_finds_equal_hard_sides_around_it() {
        // S, then 5 | 2 | 5 | 1: H1 = 5, T = 2, H2 = 5, R = 1 + S = 2 ≤ 2.
        let got = run(&[0, 5, 2, 5, 1]);
        assert_eq!(got.case, Case::OneSoft);
        assert_eq!(got.choice, Some([1, 2, 3, 4]));
        // T = 1 < R = 2: no choice.
        let got = run(&[0, 5, 1, 5, 1]);
        assert_eq!(got.choice, None);
        assert_eq!(got.why, Some(Why::NoEqualSides { soft: vec![0] }));
    }

    #[test]
    fn two_soft_curves_on_adjacent_sides() {
        // S0 S1 then 1 1: X = S0, Y = S1, X' = 1, Y' = 1.
        let got = run(&[0, 0, 1, 1]);
        assert_eq!(got.case, Case::TwoSoft);
        assert_eq!(got.choice, Some([0, 1, 2, 3]));
        // S0 3 S1 3 1: adjacent X = S0 3 (4) vs X' ≤ 4.
        let v = circle(&counts(&[0, 3, 0, 3, 1]));
        let c = pick(&v, &Pins::none(5)).choice.unwrap();
        assert!(map_feasible(&v, c));
    }

    #[test]
    fn three_soft_curves_always_fit() {
        let hard = [0, 9, 9, 0, 7, 0, 1];
        let v = circle(&counts(&hard));
        let got = pick(&v, &Pins::none(hard.len()));
        assert_eq!(got.case, Case::ThreeOrMore);
        assert!(map_feasible(&v, got.choice.unwrap()));
    }

    #[test]
    fn other_bounds_fall_back_to_the_search() {
        let mut c = counts(&[0, 5, 1, 5, 1]);
        c[0] = Count::soft(2.0).with_bounds(1, Some(9));
        let v = circle(&c);
        let got = pick(&v, &Pins::none(5));
        assert_eq!(got.case, Case::SearchForBounds);
        assert_eq!(got.examined, 5);
        assert_eq!(got.why, Some(Why::Searched));
    }
}
