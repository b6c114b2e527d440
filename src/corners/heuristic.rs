//! The paper's two-pass heuristic (§2.1): O(n²) in the number of curves.
//!
//! In: a [`LoopView`] and [`Pins`]. Out: four corner positions in cyclic order, or `None` when
//! neither pass finds a feasible choice (the caller then falls back to a search).
//!
//! Pass 1 picks opposite corners 1 and 3 over all pairs `(a, b)`, `a < b`. Its quality is
//! `corner(a) + corner(b) + turn(a→b, π/2) + turn(b→a, π/2) + ratio(goal a→b, goal b→a)`: the
//! tangent should turn by π/2 strictly between them (room for one more corner) and the two halves
//! should carry equal intervals. Walking `b` forward updates the chain `a→b` in O(1): one use's
//! goal and turning plus the exterior turn at the vertex passed; the other half is the loop
//! total minus it. A pair is excluded when the two halves cannot carry equal counts (a necessary
//! condition for opposite sides to match; their tallies come from prefix sums, also O(1)), or
//! when the pins cannot all be corners with it. Bounds skip the powers for most pairs: the
//! corner costs, the ratio, and (by convexity) a floor under the two turn terms that depends on
//! `a` only.
//!
//! Pass 2 picks corner 2 in `(a, b)` and corner 4 in `(b, a)`. Its quality is
//! `corner(c) + corner(d)` + turning inside each of the four sides (ideally 0) + the ratios of
//! both pairs of opposite sides. The terms that depend on `c` alone or `d` alone are tabulated in
//! O(n) (again incrementally), so the O(n²) loop over `(c, d)` only adds two ratios and checks
//! that both pairs of opposite sides can match; bounds on the corner costs and on the first
//! ratio cut that loop short on most loops (see `pass_two`).
//!
//! Pass 2 runs on pass 1's [`PAIRS_TRIED`] best pairs, not just the best, and the result with the
//! best full quality wins: the best pair may admit no feasible corners 2 and 4 (the halves
//! matching is necessary, not sufficient), or only bad ones.

use super::quality::map_quality;
use super::quality::{better, corner_angle_function, interval_ratio_function, turn_angle_function};
use super::view::{compatible, Achievable, LoopView, Pins, Tally};
use std::f64::consts::PI;

/// How many of pass 1's best pairs pass 2 runs on (the best full result wins). One is the paper's
/// literal reading; eight found the exhaustive optimum on 98.6% of random loops of up to 12
/// curves with random hard sets (`tests/corners_properties.rs`), against 71% for one, which also
/// found nothing feasible on 6% of the feasible loops (four: 95%, 0.2%).
pub const PAIRS_TRIED: usize = 8;

/// A candidate with its pass quality; ties go to the first in loop order.
#[derive(Debug, Clone, Copy)]
struct Ranked<T> {
    quality: f64,
    item: T,
}

/// The best `k` by quality, earliest first among equals.
struct Best<T> {
    k: usize,
    items: Vec<Ranked<T>>,
}

impl<T: Copy> Best<T> {
    fn new(k: usize) -> Self {
        Best {
            k,
            items: Vec::with_capacity(k + 1),
        }
    }

    /// Anything worse than this cannot get in.
    #[inline]
    fn bar(&self) -> f64 {
        if self.items.len() < self.k {
            f64::INFINITY
        } else {
            self.items[self.k - 1].quality
        }
    }

    #[inline]
    fn offer(&mut self, quality: f64, item: T) {
        if self.items.len() >= self.k && !better(quality, self.bar()) {
            return;
        }
        let at = self.items.partition_point(|r| !better(quality, r.quality));
        self.items.insert(at, Ranked { quality, item });
        self.items.truncate(self.k);
    }
}

/// Per-vertex corner cost at the right-angle target.
pub(crate) fn corner_costs(view: &LoopView) -> Vec<f64> {
    view.uses
        .iter()
        .map(|u| corner_angle_function(u.angle, PI / 2.0))
        .collect()
}

/// Whether `feasible` filtering applies: the caller may ask for the best shape regardless of
/// counts (to explain why it fails).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Require {
    Feasible,
    Anything,
}

/// The two passes; corners in cyclic order starting at corner 1.
///
/// Pass 2 runs on each of pass 1's [`PAIRS_TRIED`] best pairs and the result with the best full
/// quality ([`map_quality`]) wins: pass 1 cannot see that its favourite pair leaves only a flat
/// or reflex vertex for corner 2 or 4 once the hard counts are taken into account.
pub fn pick(view: &LoopView, pins: &Pins, require: Require) -> Option<[usize; 4]> {
    if view.len() < 4 || pins.len() > 4 {
        return None;
    }
    let costs = corner_costs(view);
    let pairs = pass_one(view, pins, &costs, require, PAIRS_TRIED);
    let mut best: Option<(f64, [usize; 4])> = None;
    for (a, b) in pairs {
        let Some(corners) = pass_two(view, pins, &costs, a, b, require) else {
            continue;
        };
        let quality = map_quality(view, corners).total();
        if best.is_none_or(|(q, _)| better(quality, q)) {
            best = Some((quality, corners));
        }
    }
    best.map(|(_, c)| c)
}

/// Pass 1: the best `k` pairs of opposite corners.
fn pass_one(
    view: &LoopView,
    pins: &Pins,
    costs: &[f64],
    require: Require,
    k: usize,
) -> Vec<(usize, usize)> {
    let n = view.len();
    let total = view.total();
    let total_turn = view.total_turn();
    let least_cost = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let (least_ext, most_ext) = view
        .exterior
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &e| {
            (lo.min(e), hi.max(e))
        });
    let mut best = Best::new(k);
    for a in 0..n - 2 {
        // The two turn terms have t1 + t2 = total − ext(a) − ext(b); being convex, their sum is at
        // least twice the term at the mean. Its least value over every b bounds all pairs of a
        // from below without a power per pair.
        let floor = turn_floor(
            total_turn - view.exterior[a] - most_ext,
            total_turn - view.exterior[a] - least_ext,
        );
        if costs[a] + least_cost + floor > best.bar() {
            continue;
        }
        // Walking b forward updates the goal and turning of the chain a→b in O(1); the full
        // tally (for the feasibility test) comes from prefix sums, also O(1), for the few pairs
        // that survive the bounds.
        let mut goal = view.tallies[a].goal;
        let mut turn = view.uses[a].turning;
        let last = if a == 0 { n - 2 } else { n - 1 };
        for b in a + 2..=last {
            // (a, b−1) → (a, b): pass vertex b−1 and walk use b−1.
            goal += view.tallies[b - 1].goal;
            turn += view.exterior[b - 1] + view.uses[b - 1].turning;
            let lower = costs[a] + costs[b] + floor;
            if lower > best.bar() {
                continue;
            }
            if !pins.is_empty() && !pins_fit_pair(pins, a, b) {
                continue;
            }
            let ratio = interval_ratio_function(goal, total.goal - goal);
            if lower + ratio > best.bar() {
                continue;
            }
            if require == Require::Feasible {
                let run = view.chain(a, b);
                if !compatible(&run, &(total - run)) {
                    continue;
                }
            }
            let other_turn = total_turn - turn - view.exterior[a] - view.exterior[b];
            let quality = costs[a]
                + costs[b]
                + ratio
                + turn_angle_function(turn, PI / 2.0)
                + turn_angle_function(other_turn, PI / 2.0);
            best.offer(quality, (a, b));
        }
    }
    best.items.into_iter().map(|r| r.item).collect()
}

/// The least of `2 · turn_angle_function(s / 2, π/2)` for `s` in `[low, high]`: a lower bound on
/// pass 1's two turn terms when their turns add up to `s`.
fn turn_floor(low: f64, high: f64) -> f64 {
    let s = PI.clamp(low.min(high), high.max(low));
    // Shaved a little so rounding in the incremental sums can never make it exceed the truth.
    (2.0 * turn_angle_function(s / 2.0, PI / 2.0) - 1e-9).max(0.0)
}

/// Whether every pin can be a corner when `a` and `b` are opposite corners: pins other than `a`
/// and `b` must be at most one on each half.
#[inline]
fn pins_fit_pair(pins: &Pins, a: usize, b: usize) -> bool {
    pins.between(a, b) <= 1 && pins.between(b, a) <= 1
}

/// What pass 2 needs about one candidate for corner 2 (or 4).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    position: usize,
    /// Corner cost plus the turning costs of the two sides it splits its half into.
    cost: f64,
    /// Goals of the first and second side.
    goals: (f64, f64),
    /// Counts the first and second side can take.
    sets: (Option<Achievable>, Option<Achievable>),
}

/// The candidates for the corner between `from` and `to` (cyclic), with their own costs.
fn candidates(
    view: &LoopView,
    pins: &Pins,
    costs: &[f64],
    from: usize,
    to: usize,
) -> Vec<Candidate> {
    let half = view.chain(from, to);
    let half_turn = view.turn_between(from, to);
    let forced = pins.first_between(from, to);
    let mut out = Vec::new();
    let mut side: Tally = view.tallies[from];
    let mut turn = view.uses[from].turning;
    let mut c = view.next(from);
    while c != to {
        if forced.is_none_or(|f| f == c) {
            let rest = half - side;
            let rest_turn = half_turn - turn - view.exterior[c];
            out.push(Candidate {
                position: c,
                cost: costs[c]
                    + turn_angle_function(turn, 0.0)
                    + turn_angle_function(rest_turn, 0.0),
                goals: (side.goal, rest.goal),
                sets: (side.achievable(), rest.achievable()),
            });
        }
        side = side + view.tallies[c];
        turn += view.exterior[c] + view.uses[c].turning;
        c = view.next(c);
    }
    out
}

#[inline]
fn meet(p: &Option<Achievable>, q: &Option<Achievable>) -> bool {
    match (p, q) {
        (Some(a), Some(b)) => a.common(b).is_some(),
        _ => false,
    }
}

/// Offer corners 2 = `c` and 4 = `d` (with their ranks in loop order) to `best`.
#[inline]
fn consider(
    best: &mut Option<Ranked<(usize, usize)>>,
    require: Require,
    (ci, c): (usize, &Candidate),
    (di, d): (usize, &Candidate),
    first_ratio: f64,
) {
    let lower = c.cost + d.cost;
    if best.is_some_and(|r| better(r.quality, lower)) {
        return;
    }
    // Sides: a→c (c.goals.0) opposite b→d (d.goals.0); c→b opposite d→a.
    let quality = lower + first_ratio + interval_ratio_function(c.goals.1, d.goals.1);
    let key = (ci, di);
    let wins = match best {
        None => true,
        Some(r) => better(quality, r.quality) || (!better(r.quality, quality) && key < r.item),
    };
    if !wins {
        return;
    }
    if require == Require::Feasible && !(meet(&c.sets.0, &d.sets.0) && meet(&c.sets.1, &d.sets.1)) {
        return;
    }
    *best = Some(Ranked { quality, item: key });
}

/// Pass 2: corners 2 and 4 for opposite corners `a < b`.
fn pass_two(
    view: &LoopView,
    pins: &Pins,
    costs: &[f64],
    a: usize,
    b: usize,
    require: Require,
) -> Option<[usize; 4]> {
    let twos = candidates(view, pins, costs, a, b);
    // Every choice that can win has both `cost(c) + cost(d)` and `cost(c) + least cost(d) +
    // ratio(a→c, b→d)` within the best so far. Two orders of the corner 4 candidates serve
    // these bounds: by cost (the scan stops at the first that loses), and in loop order from b,
    // along which the goal of side b→d only grows, so the ratio is least near one place and
    // grows away from it (the scan starts there and walks outwards). For each corner 2 the
    // shorter of the two scans runs. Ties go to the earliest choice in loop order, whatever
    // order they were met in.
    let fours = candidates(view, pins, costs, b, a);
    let rank = |d: &Candidate| (d.position + view.len() - b) % view.len();
    let mut by_cost: Vec<usize> = (0..fours.len()).collect();
    by_cost.sort_by(|&x, &y| fours[x].cost.total_cmp(&fours[y].cost).then(x.cmp(&y)));
    let least_four = by_cost.first().map_or(f64::INFINITY, |&i| fours[i].cost);
    let mut best: Option<Ranked<(usize, usize)>> = None;
    for (ci, c) in twos.iter().enumerate() {
        let floor = c.cost + least_four;
        let bar = best.map_or(f64::INFINITY, |r| r.quality);
        if better(bar, floor) {
            continue;
        }
        let start = fours.partition_point(|d| d.goals.0 < c.goals.0);
        // How many each scan would visit at the current bar.
        let cheap = by_cost.partition_point(|&i| !better(bar, c.cost + fours[i].cost));
        let slack = bar - floor;
        let g = c.goals.0;
        let window = if slack.is_finite() {
            let (low, high) = (g / (1.0 + slack), g * (1.0 + slack));
            fours.partition_point(|d| d.goals.0 <= high)
                - fours.partition_point(|d| d.goals.0 < low)
        } else {
            fours.len()
        };
        if cheap <= window {
            for &i in &by_cost {
                let d = &fours[i];
                if best.is_some_and(|r| better(r.quality, c.cost + d.cost)) {
                    break;
                }
                let first_ratio = interval_ratio_function(c.goals.0, d.goals.0);
                consider(&mut best, require, (ci, c), (rank(d), d), first_ratio);
            }
        } else {
            let walks: [&mut dyn Iterator<Item = &Candidate>; 2] =
                [&mut fours[start..].iter(), &mut fours[..start].iter().rev()];
            for walk in walks {
                for d in walk {
                    let first_ratio = interval_ratio_function(c.goals.0, d.goals.0);
                    if best.is_some_and(|r| better(r.quality, floor + first_ratio)) {
                        break;
                    }
                    consider(&mut best, require, (ci, c), (rank(d), d), first_ratio);
                }
            }
        }
    }
    let position_of_four = |rank: usize| (b + rank) % view.len();
    best.map(|r| {
        let (ci, rank) = r.item;
        [a, twos[ci].position, b, position_of_four(rank)]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::quality::map_feasible;
    use crate::corners::view::Count;

    fn sorted(mut c: [usize; 4]) -> [usize; 4] {
        c.sort_unstable();
        c
    }

    /// A rectangle `w × h` whose sides are split into `split[k]` equal straight curves.
    fn rectangle(
        w: f64,
        h: f64,
        split: [usize; 4],
        count: impl Fn(usize) -> Count,
    ) -> (LoopView, [usize; 4]) {
        let corners = [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]];
        let mut pts = Vec::new();
        let mut at = [0; 4];
        for k in 0..4 {
            at[k] = pts.len();
            let (p, q) = (corners[k], corners[(k + 1) % 4]);
            for i in 0..split[k] {
                let t = i as f64 / split[k] as f64;
                pts.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        let counts: Vec<Count> = (0..pts.len()).map(count).collect();
        (LoopView::polygon(&pts, &counts), at)
    }

    #[test]
    fn a_long_slab_gets_its_four_right_angles() {
        let (v, at) = rectangle(10.0, 1.0, [5, 1, 5, 1], |_| Count::soft(2.0));
        let got = pick(&v, &Pins::none(v.len()), Require::Feasible).unwrap();
        assert_eq!(sorted(got), at);
    }

    #[test]
    fn pass_one_excludes_pairs_whose_halves_cannot_match() {
        // A square of four curves; hard counts make {0, 2} impossible as opposite corners:
        // halves 0→2 = 3 + 3 and 2→0 = 1 + 1.
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let counts = [
            Count::hard(3),
            Count::hard(3),
            Count::hard(1),
            Count::hard(1),
        ];
        let v = LoopView::polygon(&pts, &counts);
        assert!(pick(&v, &Pins::none(4), Require::Feasible).is_none());
        // Without the feasibility test the shape alone picks the square's corners.
        assert_eq!(
            sorted(pick(&v, &Pins::none(4), Require::Anything).unwrap()),
            [0, 1, 2, 3]
        );
    }

    #[test]
    fn hard_counts_move_a_corner_to_where_the_sides_can_match() {
        // 2 × 1 rectangle, bottom and top split into two curves each; the bottom's are hard 3
        // and the top's hard 1, so the true corners give 6 against 2. Other corners can work.
        let (v, at) = rectangle(2.0, 1.0, [2, 1, 2, 1], |i| match i {
            0 | 1 => Count::hard(3),
            3 | 4 => Count::hard(1),
            _ => Count::soft(1.0),
        });
        assert!(!map_feasible(&v, at));
        let got = pick(&v, &Pins::none(v.len()), Require::Feasible).unwrap();
        assert!(map_feasible(&v, got), "{got:?}");
    }

    #[test]
    fn pins_are_always_among_the_corners() {
        let (v, _) = rectangle(4.0, 4.0, [2, 2, 2, 2], |_| Count::soft(1.0));
        for p in 0..v.len() {
            let got = pick(&v, &Pins::new(v.len(), &[p]), Require::Feasible).unwrap();
            assert!(got.contains(&p), "pin {p}: {got:?}");
        }
        let got = pick(&v, &Pins::new(v.len(), &[1, 5]), Require::Feasible).unwrap();
        assert!(got.contains(&1) && got.contains(&5), "{got:?}");
        let got = pick(&v, &Pins::new(v.len(), &[1, 2, 3]), Require::Feasible).unwrap();
        assert!(
            got.contains(&1) && got.contains(&2) && got.contains(&3),
            "{got:?}"
        );
    }

    #[test]
    fn best_keeps_the_earliest_of_equals() {
        let mut b = Best::new(2);
        b.offer(1.0, 'a');
        b.offer(1.0, 'b');
        b.offer(0.5, 'c');
        b.offer(1.0, 'd');
        let got: Vec<char> = b.items.iter().map(|r| r.item).collect();
        assert_eq!(got, ['c', 'a']);
    }
}
