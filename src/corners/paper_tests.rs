//! The paper's figures, on loop views (the `.mesh` fixtures under `tests/cases/corners/` repeat
//! them end to end).

use super::exhaustive::{self, EXHAUSTIVE_BELOW};
use super::heuristic::{self, Require};
use super::provable::Case;
use super::quality::{map_feasible, map_quality};
use super::view::{Count, LoopView, Pins};
use super::{pick_map, Method, Strategy};
use std::f64::consts::PI;

fn regular(n: usize, count: Count) -> LoopView {
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = PI / n as f64 + k as f64 * 2.0 * PI / n as f64;
            [t.cos(), t.sin()]
        })
        .collect();
    LoopView::polygon(&pts, &[count])
}

fn sorted(mut c: [usize; 4]) -> [usize; 4] {
    c.sort_unstable();
    c
}

/// Figure 2, right: both octagon choices have corner angles of 3π/4 and equal opposite sides;
/// only the turn_angle term tells them apart, and it prefers two curves per side.
#[test]
fn figure_2_octagons_are_decided_by_the_turn_angle_term() {
    let v = regular(8, Count::soft(2.0));
    let regular_choice = [0, 2, 4, 6];
    let lopsided = [0, 1, 4, 5];
    let (r, l) = (map_quality(&v, regular_choice), map_quality(&v, lopsided));
    assert!(
        (r.corner_angle - l.corner_angle).abs() < 1e-9,
        "{r:?} {l:?}"
    );
    assert!((r.corner_angle - 4.0 * 2.0 * 0.5f64.powf(1.7)).abs() < 1e-9);
    assert_eq!(r.interval_ratio, 0.0);
    assert_eq!(l.interval_ratio, 0.0);
    // Regular: four sides turning π/4 each; lopsided: two sides turning π/2, two not at all.
    let expected_regular = 4.0 * (PI / 4.0).powf(1.7) / 2.0;
    let expected_lopsided = 2.0 * (PI / 2.0).powf(1.7) / 2.0;
    assert!((r.turn_angle - expected_regular).abs() < 1e-9);
    assert!((l.turn_angle - expected_lopsided).abs() < 1e-9);
    assert!(r.total() < l.total());
    // Every strategy picks two curves per side.
    let none = Pins::none(8);
    let two_per_side = |c: [usize; 4]| (0..4).all(|k| (c[(k + 1) % 4] + 8 - c[k]) % 8 == 2);
    let picked = pick_map(&v, &none, Strategy::Auto);
    assert_eq!(picked.method, Method::Exhaustive);
    assert!(two_per_side(picked.choice.unwrap().0));
    let heuristic = heuristic::pick(&v, &none, Require::Feasible).unwrap();
    assert!(two_per_side(sorted(heuristic)), "{heuristic:?}");
}

/// Figure 1, left: with its corners, right (hard 3) faces left (hard 2), and the bottom's four
/// soft curves face a top hard-set to 3. Neither pair can match.
#[test]
fn figure_1_left_fails_on_both_pairs() {
    let pts = [
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [3.0, 0.0],
        [4.0, 0.0],
        [4.0, 2.0],
        [0.0, 2.0],
    ];
    let counts = [
        Count::soft(1.0),
        Count::soft(1.0),
        Count::soft(1.0),
        Count::soft(1.0),
        Count::hard(3),
        Count::hard(3),
        Count::hard(2),
    ];
    let v = LoopView::polygon(&pts, &counts);
    let corners = [0, 4, 5, 6];
    assert!(!super::view::compatible(&v.chain(0, 4), &v.chain(5, 6)));
    assert!(!super::view::compatible(&v.chain(4, 5), &v.chain(6, 0)));
    assert!(!map_feasible(&v, corners));
    let pinned = pick_map(&v, &Pins::new(7, &corners), Strategy::Auto);
    assert_eq!(pinned.choice, None);
    assert!(pinned.proven);
    // Unpinned, corners exist: e.g. moving a corner onto the bottom splits it into 1 + 3 curves.
    let free = pick_map(&v, &Pins::none(7), Strategy::Auto);
    assert!(map_feasible(&v, free.choice.unwrap().0));
}

/// The long slab: a 10 × 1 rectangle whose long sides are chains of five curves. All 180°
/// vertices blow up, so the four right angles win under every strategy.
#[test]
fn the_long_slab_picks_its_four_right_angles() {
    let mut pts = Vec::new();
    for i in 0..5 {
        pts.push([2.0 * f64::from(i), 0.0]);
    }
    pts.push([10.0, 0.0]);
    for i in 0..5 {
        pts.push([10.0 - 2.0 * f64::from(i), 1.0]);
    }
    pts.push([0.0, 1.0]);
    let v = LoopView::polygon(&pts, &[Count::soft(2.0)]);
    assert_eq!(v.len(), 12);
    assert!(v.len() >= EXHAUSTIVE_BELOW, "exercise the heuristic");
    let right_angles = [0, 5, 6, 11];
    for strategy in [
        Strategy::Auto,
        Strategy::Heuristic,
        Strategy::Exhaustive,
        Strategy::SmallestAngle,
    ] {
        let got = pick_map(&v, &Pins::none(12), strategy);
        assert_eq!(got.choice.unwrap().0, right_angles, "{strategy:?}");
    }
    let best = exhaustive::search(&v, &Pins::none(12), Require::Feasible, u64::MAX);
    assert!(best.best.unwrap().1.total() < 1e-9);
}

/// Smallest-angle is the baseline the paper improved on: a plate with a sharp spike on its top
/// side lures it to the spike's tip (37°); the quality function sees that the spike turns the
/// tangent both ways along the side and keeps the four right angles.
#[test]
fn smallest_angle_is_fooled_where_the_quality_function_is_not() {
    let pts: [[f64; 2]; 7] = [
        [0.0, 0.0],
        [6.0, 0.0],
        [6.0, 2.0],
        [3.5, 2.0],
        [3.0, 3.5],
        [2.5, 2.0],
        [0.0, 2.0],
    ];
    // Goals from lengths at size 0.5, as a `default size` would give.
    let counts: Vec<Count> = (0..pts.len())
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
            Count::soft(((q[0] - p[0]).hypot(q[1] - p[1]) / 0.5).max(1.0))
        })
        .collect();
    let v = LoopView::polygon(&pts, &counts);
    assert!(v.uses[4].angle < 0.7, "{}", v.uses[4].angle);
    let baseline = pick_map(&v, &Pins::none(7), Strategy::SmallestAngle)
        .choice
        .unwrap()
        .0;
    assert_eq!(baseline, [0, 1, 2, 4]);
    for strategy in [Strategy::Auto, Strategy::Heuristic] {
        let chosen = pick_map(&v, &Pins::none(7), strategy).choice.unwrap().0;
        assert_eq!(chosen, [0, 1, 2, 6], "{strategy:?}");
    }
}

/// A loop where the heuristic's best pairs all admit no feasible corners 2 and 4 (found by a
/// random search: about 1 loop in 20,000 of this kind), so the provable path (one soft curve,
/// under `auto`) or the fallback search (`--corners heuristic`) has to find the one choice that
/// works.
#[test]
fn the_provable_path_and_the_fallback_search_find_what_the_heuristic_misses() {
    let pts = [
        [0.848, 0.0],
        [0.786, 0.571],
        [0.282, 0.867],
        [-0.302, 0.928],
        [-0.663, 0.482],
        [-1.116, 0.0],
        [-0.890, -0.647],
        [-0.297, -0.913],
        [0.297, -0.913],
        [0.741, -0.538],
    ];
    let hard = [6, 6, 2, 2, 6, 4, 0, 4, 5, 2];
    let counts = Count::hard_or_soft(&hard, 3.0);
    let v = LoopView::polygon(&pts, &counts);
    let none = Pins::none(v.len());
    assert_eq!(heuristic::pick(&v, &none, Require::Feasible), None);
    let got = pick_map(&v, &none, Strategy::Auto);
    assert_eq!(got.method, Method::Provable(Case::OneSoft));
    assert_eq!(got.examined, 0);
    let (corners, _) = got.choice.unwrap();
    assert!(map_feasible(&v, corners));
    assert_eq!(corners, [5, 6, 7, 8]);
    let searched = pick_map(&v, &none, Strategy::Heuristic);
    assert_eq!(searched.method, Method::FallbackSearch);
    assert_eq!(searched.choice.unwrap().0, corners);
    assert_eq!(searched.examined, 210);
}

/// The loops of `tests/cases/corners/provable-{one,two}-soft.mesh` (Figures 3 and 5 of the
/// paper: few soft curves among hard ones): the heuristic finds nothing feasible, the provable
/// path does, in its one- and two-soft cases, and its choice is the best feasible one there is.
#[test]
fn the_provable_path_finds_what_the_heuristic_misses_with_one_and_two_soft_curves() {
    let one = (
        [3, 2, 0, 6, 6, 6, 5, 4, 2],
        vec![
            [0.846, 0.0],
            [0.743, 0.272],
            [0.658, 0.57],
            [-0.489, 0.644],
            [-1.024, 0.143],
            [-1.026, -0.724],
            [0.081, -0.888],
            [0.466, -0.442],
            [1.262, -0.495],
        ],
        Case::OneSoft,
    );
    let two = (
        [5, 5, 0, 6, 6, 6, 0, 1, 3],
        vec![
            [1.069, 0.0],
            [1.094, 0.504],
            [-0.069, 0.942],
            [-0.541, 0.649],
            [-1.129, 0.149],
            [-0.903, -0.124],
            [-0.857, -1.042],
            [0.372, -0.961],
            [1.304, -0.447],
        ],
        Case::TwoSoft,
    );
    for (hard, pts, case) in [one, two] {
        let counts = Count::hard_or_soft(&hard, 3.0);
        let v = LoopView::polygon(&pts, &counts);
        let none = Pins::none(v.len());
        assert!(v.len() >= EXHAUSTIVE_BELOW);
        assert_eq!(
            heuristic::pick(&v, &none, Require::Feasible),
            None,
            "{case:?}"
        );
        let got = pick_map(&v, &none, Strategy::Auto);
        assert_eq!(got.method.provable_case(), Some(case));
        let (corners, quality) = got.choice.unwrap();
        assert!(map_feasible(&v, corners));
        let best = exhaustive::search(&v, &none, Require::Feasible, u64::MAX)
            .best
            .unwrap();
        assert_eq!((corners, quality), best, "{case:?}");
    }
}

/// With no soft curves the heuristic cannot miss (pass 1 admits only pairs of vertices that
/// halve the loop, and pass 2 tries every second pair), as the paper says; the provable path
/// finds a choice as well, in O(n), and on a regular 12-gon of hard 2s any two of the six
/// halving pairs work: it takes the quarter points.
#[test]
fn with_no_soft_curves_any_two_halving_pairs_are_a_choice() {
    let v = regular(12, Count::hard(2));
    let none = Pins::none(12);
    let got = pick_map(&v, &none, Strategy::Provable);
    assert_eq!(got.method.provable_case(), Some(Case::NoSoft));
    let (c, _) = got.choice.unwrap();
    assert_eq!((c[1] - c[0], c[2] - c[1], c[3] - c[2]), (3, 3, 3), "{c:?}");
    assert!(heuristic::pick(&v, &none, Require::Feasible).is_some());
}

/// The loop of `tests/cases/corners/provable-three-soft-heuristic-misses.mesh` (found by a
/// random search: 2 in 250,000 loops of small hard counts and one large one): with three soft
/// curves a feasible choice always exists, yet the heuristic's best pairs of opposite corners
/// all leave the hard 14 facing a side it cannot match. The provable path's construction finds
/// one, and shifting improves it.
#[test]
fn the_provable_path_finds_what_the_heuristic_misses_with_three_soft_curves() {
    let hard = [1, 2, 1, 2, 2, 1, 1, 0, 14, 0, 0, 1];
    let pts = [
        [1.356, 0.0],
        [1.192, 0.425],
        [0.489, 0.888],
        [-0.336, 1.162],
        [-1.08, 0.4],
        [-1.295, -0.292],
        [-1.207, -0.631],
        [-0.372, -0.708],
        [0.602, -1.252],
        [0.548, -0.641],
        [0.581, -0.297],
        [1.153, -0.306],
    ];
    let counts = Count::hard_or_soft(&hard, 3.0);
    let v = LoopView::polygon(&pts, &counts);
    let none = Pins::none(v.len());
    assert_eq!(heuristic::pick(&v, &none, Require::Feasible), None);
    let got = pick_map(&v, &none, Strategy::Auto);
    assert_eq!(got.method.provable_case(), Some(Case::ThreeOrMore));
    let shift = got.method.shift().expect("shifting moved the corners");
    let (corners, quality) = got.choice.unwrap();
    assert!(map_feasible(&v, corners));
    assert_eq!(corners, [1, 8, 9, 10]);
    assert_eq!(shift.moves, 2);
    assert!(quality.total() < shift.before);
}
