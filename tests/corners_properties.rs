//! Properties of corner picking on random loops, checked against brute force.
//!
//! - Feasibility of two sides agrees with an independent oracle that enumerates the counts each
//!   side can reach (subset-sum style), so hard counts, bounds and `even` are covered.
//! - With exhaustive search switched off (`--corners heuristic`), whenever any feasible choice
//!   of four corners exists, the heuristic path (heuristic, then fallback search) returns one,
//!   and whatever it returns is feasible.
//! - On near-rectangular loops without hard curves the heuristic's choice is the exhaustive
//!   optimum.
//! - The provable path (`--corners provable`, §2.2) finds a feasible choice exactly when brute
//!   force over every choice finds one, on loops of up to 14 curves with random hard counts and
//!   0–4 soft curves, some with `max`, `even` or another `min` (those take its search fallback).
//! - Incremental shifting never loses feasibility and never raises the quality, from any
//!   feasible start, pins or not.
//! - `heuristic_quality_distribution` measures how far the heuristic is from the optimum on
//!   random loops with hard sets and prints percentiles (run with `--nocapture` to see them).

use meshc::corners::exhaustive;
use meshc::corners::heuristic::{self, Require};
use meshc::corners::provable::{self, Case};
use meshc::corners::quality::{map_feasible, map_quality};
use meshc::corners::shift::shift;
use meshc::corners::view::{Count, LoopView, Pins};
use meshc::corners::{pick_map, Strategy as Corners};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Sums above this are never needed by the oracle: hard counts ≤ 6, bounds ≤ 8, ≤ 16 curves.
const ORACLE_LIMIT: usize = 200;

/// Every count `curves` can reach together, up to [`ORACLE_LIMIT`], by enumeration.
fn reachable(curves: &[Count]) -> Vec<bool> {
    let mut sums = vec![false; ORACLE_LIMIT + 1];
    sums[0] = true;
    for c in curves {
        let values: Vec<usize> = match c.hard {
            Some(h) => vec![h as usize],
            None => {
                let hi = c.max.map_or(ORACLE_LIMIT, |m| m as usize);
                (c.min as usize..=hi.min(ORACLE_LIMIT)).collect()
            }
        }
        .into_iter()
        .filter(|v| !c.even || v % 2 == 0)
        .collect();
        let mut next = vec![false; ORACLE_LIMIT + 1];
        for (s, _) in sums.iter().enumerate().filter(|(_, &r)| r) {
            for v in &values {
                if s + v <= ORACLE_LIMIT {
                    next[s + v] = true;
                }
            }
        }
        sums = next;
    }
    sums
}

fn oracle_compatible(p: &[Count], q: &[Count]) -> bool {
    let (a, b) = (reachable(p), reachable(q));
    a.iter().zip(&b).any(|(x, y)| *x && *y)
}

/// The curves of side `from..to` (cyclic).
fn side(counts: &[Count], from: usize, to: usize) -> Vec<Count> {
    let n = counts.len();
    let len = (to + n - from) % n;
    (0..len).map(|k| counts[(from + k) % n]).collect()
}

fn oracle_feasible(counts: &[Count], c: [usize; 4]) -> bool {
    oracle_compatible(&side(counts, c[0], c[1]), &side(counts, c[2], c[3]))
        && oracle_compatible(&side(counts, c[1], c[2]), &side(counts, c[3], c[0]))
}

fn quadruples(n: usize) -> impl Iterator<Item = [usize; 4]> {
    (0..n).flat_map(move |a| {
        (a + 1..n)
            .flat_map(move |b| (b + 1..n).flat_map(move |c| (c + 1..n).map(move |d| [a, b, c, d])))
    })
}

fn soft_curve() -> impl Strategy<Value = Count> {
    prop_oneof![
        4 => (1.0f64..10.0).prop_map(Count::soft),
        1 => (2.0f64..10.0).prop_map(|g| Count::soft(g).with_even()),
        1 => (1u32..=3, 0u32..=5, 1.0f64..8.0)
            .prop_map(|(min, extra, g)| Count::soft(g).with_bounds(min, Some(min + extra))),
    ]
}

/// A curve that is hard-set with probability `hard`.
fn curve_with(hard: f64) -> impl Strategy<Value = Count> {
    (0.0f64..1.0, soft_curve(), 1u32..=6).prop_map(
        move |(u, soft, n)| {
            if u < hard {
                Count::hard(n)
            } else {
                soft
            }
        },
    )
}

fn curve() -> impl Strategy<Value = Count> {
    curve_with(0.4)
}

/// A star-shaped (so simple) counter-clockwise polygon of `n` vertices.
fn star(gaps: &[f64], radii: &[f64]) -> Vec<[f64; 2]> {
    let total: f64 = gaps.iter().sum();
    let mut angle: f64 = 0.0;
    gaps.iter()
        .zip(radii)
        .map(|(g, r)| {
            let p = [r * angle.cos(), r * angle.sin()];
            angle += 2.0 * PI * g / total;
            p
        })
        .collect()
}

fn random_loop(max: usize) -> impl Strategy<Value = (Vec<[f64; 2]>, Vec<Count>)> {
    // Each loop draws its own share of hard curves, from none to all.
    (4..=max, 0.0f64..=1.0).prop_flat_map(|(n, hard)| {
        (
            proptest::collection::vec(0.2f64..1.0, n),
            proptest::collection::vec(0.6f64..1.4, n),
            proptest::collection::vec(curve_with(hard), n),
        )
            .prop_map(|(gaps, radii, counts)| (star(&gaps, &radii), counts))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn side_feasibility_matches_enumeration(
        p in proptest::collection::vec(curve(), 1..6),
        q in proptest::collection::vec(curve(), 1..6),
    ) {
        let tally = |cs: &[Count]| cs.iter().fold(Default::default(), |t, c| t + c.tally());
        prop_assert_eq!(
            meshc::corners::view::compatible(&tally(&p), &tally(&q)),
            oracle_compatible(&p, &q)
        );
    }

    #[test]
    fn the_heuristic_path_finds_a_feasible_choice_whenever_one_exists(
        (points, counts) in random_loop(12),
        pin_seed in 0usize..1000,
        pin_count in 0usize..3,
    ) {
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let pins: Vec<usize> = (0..pin_count).map(|k| (pin_seed + 5 * k) % n).collect();
        let pins = Pins::new(n, &pins);
        let any = quadruples(n)
            .filter(|q| pins.positions().iter().all(|p| q.contains(p)))
            .any(|q| oracle_feasible(&counts, q));
        let got = pick_map(&view, &pins, Corners::Heuristic);
        match got.choice {
            Some((c, _)) => {
                prop_assert!(oracle_feasible(&counts, c), "infeasible choice {:?}", c);
                prop_assert!(pins.positions().iter().all(|p| c.contains(p)));
            }
            None => {
                prop_assert!(!any, "a feasible choice exists but none was found");
                prop_assert!(got.proven);
            }
        }
    }

    #[test]
    fn on_near_rectangles_the_heuristic_finds_the_exhaustive_optimum(
        width in 1.0f64..10.0,
        height in 1.0f64..10.0,
        splits in proptest::collection::vec(1usize..=4, 4),
        cuts in proptest::collection::vec(0.15f64..0.85, 16),
        wobble in proptest::collection::vec(-0.02f64..0.02, 16),
        goal_noise in proptest::collection::vec(0.9f64..1.1, 16),
        size in 0.2f64..1.0,
    ) {
        let (points, counts) = near_rectangle(width, height, &splits, &cuts, &wobble, &goal_noise, size);
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let optimum = exhaustive::search(&view, &Pins::none(n), Require::Feasible, u64::MAX)
            .best
            .unwrap();
        let got = pick_map(&view, &Pins::none(n), Corners::Heuristic).choice.unwrap();
        prop_assert_eq!(got.0, optimum.0, "heuristic {:?} vs optimum {:?}", got.1, optimum.1);
    }
}

/// A loop of `n` curves of which `soft` (0–4) are soft, the rest hard-set to 1–`top`; with
/// `bounded`, soft curves may carry `max`, `even` or a `min` above 1.
fn provable_loop() -> impl Strategy<Value = (Vec<[f64; 2]>, Vec<Count>, bool)> {
    (4usize..=14, 0usize..=4, 1u32..=9, any::<bool>()).prop_flat_map(|(n, soft, top, bounded)| {
        let soft = soft.min(n);
        let curve = if bounded {
            prop_oneof![
                5 => soft_curve(),
                1 => (2u32..=3, 1.0f64..8.0)
                    .prop_map(|(min, g)| Count::soft(g).with_bounds(min, None)),
            ]
            .boxed()
        } else {
            (1.0f64..10.0).prop_map(Count::soft).boxed()
        };
        (
            proptest::collection::vec(0.2f64..1.0, n),
            proptest::collection::vec(0.6f64..1.4, n),
            proptest::collection::vec(1u32..=top, n),
            proptest::sample::subsequence((0..n).collect::<Vec<_>>(), soft),
            proptest::collection::vec(curve, soft),
        )
            .prop_map(move |(gaps, radii, hard, at, softs)| {
                let mut counts: Vec<Count> = hard.into_iter().map(Count::hard).collect();
                for (&p, c) in at.iter().zip(softs) {
                    counts[p] = c;
                }
                (star(&gaps, &radii), counts, bounded)
            })
    })
}

/// A feasible choice, if any, by brute force (the oracle's own side arithmetic).
fn brute_force(counts: &[Count], pins: &Pins) -> Option<[usize; 4]> {
    quadruples(counts.len())
        .filter(|q| pins.positions().iter().all(|p| q.contains(p)))
        .find(|&q| oracle_feasible(counts, q))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn the_provable_path_finds_a_choice_exactly_when_one_exists(
        (points, counts, bounded) in provable_loop(),
    ) {
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let none = Pins::none(n);
        let exists = brute_force(&counts, &none);
        let got = provable::pick(&view, &none);
        let simple = counts.iter().all(|c| c.hard.is_some() || (c.min == 1 && c.max.is_none() && !c.even));
        if !bounded {
            prop_assert!(simple);
        }
        if simple {
            prop_assert!(!matches!(got.case, Case::SearchForBounds | Case::SearchForPins), "{:?}", got.case);
        }
        match got.choice {
            Some(c) => prop_assert!(oracle_feasible(&counts, c), "infeasible {:?} in case {:?}", c, got.case),
            None => {
                prop_assert!(exists.is_none(), "case {:?} missed {:?}", got.case, exists);
                prop_assert!(got.why.is_some(), "not proven in case {:?}", got.case);
            }
        }
        prop_assert_eq!(got.choice.is_some(), exists.is_some());
        // The whole `--corners provable` path, shifting included, agrees.
        let whole = pick_map(&view, &none, Corners::Provable);
        prop_assert_eq!(whole.choice.is_some(), exists.is_some());
        if let Some((c, _)) = whole.choice {
            prop_assert!(oracle_feasible(&counts, c));
        } else {
            prop_assert!(whole.proven);
        }
    }

    #[test]
    fn the_provable_path_respects_pins(
        (points, counts, _) in provable_loop(),
        pin_seed in 0usize..1000,
        pin_count in 1usize..=3,
    ) {
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let pins: Vec<usize> = (0..pin_count).map(|k| (pin_seed + 3 * k) % n).collect();
        let pins = Pins::new(n, &pins);
        let exists = brute_force(&counts, &pins);
        let got = pick_map(&view, &pins, Corners::Provable);
        prop_assert_eq!(got.choice.is_some(), exists.is_some());
        match got.choice {
            Some((c, _)) => {
                prop_assert!(oracle_feasible(&counts, c));
                prop_assert!(pins.positions().iter().all(|p| c.contains(p)), "{:?} lost a pin", c);
            }
            None => prop_assert!(got.proven),
        }
    }

    #[test]
    fn shifting_keeps_feasibility_and_never_raises_the_quality(
        (points, counts) in random_loop(14),
        start_seed in 0usize..10_000,
        pin_count in 0usize..3,
    ) {
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        // Starts from the exact O(1) test (checked against the oracle above); the result is
        // checked with the oracle.
        let feasible: Vec<[usize; 4]> = quadruples(n).filter(|&q| map_feasible(&view, q)).collect();
        prop_assume!(!feasible.is_empty());
        let start = feasible[start_seed % feasible.len()];
        let pins = Pins::new(n, &start[..pin_count]);
        let got = shift(&view, &pins, start);
        prop_assert!(oracle_feasible(&counts, got.corners), "{:?} → {:?}", start, got.corners);
        prop_assert!(got.quality.total() <= got.before.total());
        prop_assert_eq!(got.before, map_quality(&view, start));
        prop_assert_eq!(got.quality, map_quality(&view, got.corners));
        prop_assert!(pins.positions().iter().all(|p| got.corners.contains(p)));
        prop_assert_eq!(got.moves == 0, got.corners == start);
    }
}

/// A `width × height` rectangle, side k split into `splits[k]` curves at sorted cut points, inner
/// vertices pushed off the side by `wobble` (relative to the side's length), goals length/size
/// times noise.
fn near_rectangle(
    width: f64,
    height: f64,
    splits: &[usize],
    cuts: &[f64],
    wobble: &[f64],
    goal_noise: &[f64],
    size: f64,
) -> (Vec<[f64; 2]>, Vec<Count>) {
    let corners = [[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]];
    let mut points = Vec::new();
    let mut used = 0;
    for k in 0..4 {
        let (p, q) = (corners[k], corners[(k + 1) % 4]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let len = dx.hypot(dy);
        let mut ts: Vec<f64> = (1..splits[k])
            .map(|i| cuts[(used + i) % cuts.len()])
            .collect();
        ts.sort_by(f64::total_cmp);
        ts.dedup_by(|a, b| (*a - *b).abs() < 0.05);
        points.push(p);
        for t in ts {
            used += 1;
            let off = wobble[used % wobble.len()] * len;
            // Inward normal of a counter-clockwise side is (−dy, dx)/len.
            points.push([
                p[0] + t * dx - off * dy / len,
                p[1] + t * dy + off * dx / len,
            ]);
        }
    }
    let n = points.len();
    let counts = (0..n)
        .map(|i| {
            let (p, q) = (points[i], points[(i + 1) % n]);
            let len = (q[0] - p[0]).hypot(q[1] - p[1]);
            Count::soft((len / size * goal_noise[i % goal_noise.len()]).max(1.0))
        })
        .collect();
    (points, counts)
}

/// Ratio of the heuristic path's quality to the exhaustive optimum on random loops with hard
/// sets (both feasible), and how often the heuristic alone (no fallback) succeeds.
#[test]
fn heuristic_quality_distribution() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = random_loop(12);
    let (mut ratios, mut feasible, mut heuristic_alone, mut fallback) = (Vec::new(), 0, 0, 0);
    let mut exact = 0;
    let cases = 3000;
    for _ in 0..cases {
        let (points, counts) = strategy.new_tree(&mut runner).unwrap().current();
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let none = Pins::none(n);
        let Some((best, best_q)) =
            exhaustive::search(&view, &none, Require::Feasible, u64::MAX).best
        else {
            continue;
        };
        feasible += 1;
        if heuristic::pick(&view, &none, Require::Feasible).is_some() {
            heuristic_alone += 1;
        } else {
            fallback += 1;
        }
        let (got, got_q) = pick_map(&view, &none, Corners::Heuristic).choice.unwrap();
        assert!(
            got_q.total() >= best_q.total() - 1e-9,
            "the optimum is not optimal: {best:?} {best_q:?} vs {got:?} {got_q:?}"
        );
        assert!((map_quality(&view, got).total() - got_q.total()).abs() < 1e-9);
        if got == best {
            exact += 1;
        }
        ratios.push((got_q.total() + 1e-3) / (best_q.total() + 1e-3));
    }
    ratios.sort_by(f64::total_cmp);
    let pct = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
    println!(
        "random loops of 4-12 curves with hard sets: {cases} cases, {feasible} feasible; \
         heuristic alone feasible in {heuristic_alone}, fallback needed in {fallback}; \
         heuristic = optimum in {exact}; quality ratio (heuristic+0.001)/(optimum+0.001): \
         p50 {:.3} p75 {:.3} p90 {:.3} p95 {:.3} p99 {:.3} max {:.3}",
        pct(0.5),
        pct(0.75),
        pct(0.9),
        pct(0.95),
        pct(0.99),
        pct(1.0)
    );
    assert!(
        feasible > cases / 4,
        "the generator should give many feasible loops"
    );
}

/// Larger loops (13–40 curves), mostly hard: the heuristic alone fails more often here and the
/// fallback search must find what exists.
#[test]
fn larger_mostly_hard_loops_need_the_fallback_sometimes() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let strategy = (13usize..=40, 0.7f64..=1.0).prop_flat_map(|(n, hard)| {
        (
            proptest::collection::vec(0.2f64..1.0, n),
            proptest::collection::vec(0.6f64..1.4, n),
            proptest::collection::vec(curve_with(hard), n),
        )
            .prop_map(|(gaps, radii, counts)| (star(&gaps, &radii), counts))
    });
    let (mut feasible, mut fallback, mut infeasible) = (0, 0, 0);
    let cases = 300;
    for _ in 0..cases {
        let (points, counts) = strategy.new_tree(&mut runner).unwrap().current();
        let n = points.len();
        let view = LoopView::polygon(&points, &counts);
        let none = Pins::none(n);
        let exists = exhaustive::search(&view, &none, Require::Feasible, u64::MAX)
            .best
            .is_some();
        let got = pick_map(&view, &none, Corners::Heuristic);
        if heuristic::pick(&view, &none, Require::Feasible).is_none() && exists {
            fallback += 1;
        }
        match (exists, &got.choice) {
            (true, Some(_)) => feasible += 1,
            (false, None) => {
                assert!(got.proven);
                infeasible += 1;
            }
            (true, None) => panic!("missed a feasible choice: {counts:?}"),
            (false, Some(c)) => panic!("infeasible choice returned: {c:?}"),
        }
    }
    println!(
        "loops of 13-40 curves, 70-100% hard: {cases} cases, {feasible} feasible \
         (fallback needed in {fallback}), {infeasible} proven infeasible"
    );
}
