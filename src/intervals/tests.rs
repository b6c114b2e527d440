//! The whole stage on models built in code: the brute-force oracle over Model + Corners (so
//! assembly is covered too), the acceptance cases, the checker and the time limit.

use super::check::Rules;
use super::testing::{Builder, Rng};
use super::*;
use crate::corners::LayoutKind;
use crate::syntax::ast::Relation;

fn options(objective: ObjectiveKind) -> IntervalOptions {
    IntervalOptions {
        objective,
        ..IntervalOptions::default()
    }
}

/// A compact description of a model for failure messages.
fn describe(model: &Model, corners: &Corners) -> String {
    let mut s = String::new();
    for c in &model.curves {
        s += &format!(
            "curve {} {} goal={:?} min={} max={:?}{}\n",
            c.name,
            c.firmness.as_str(),
            c.goal,
            c.min,
            c.max,
            if c.even { " even" } else { "" }
        );
    }
    for (surface, layout) in model.surfaces.iter().zip(&corners.layouts) {
        let loops: Vec<Vec<&str>> = surface
            .loops()
            .map(|l| {
                l.uses
                    .iter()
                    .map(|u| model.curves[u.curve.0].name.as_str())
                    .collect()
            })
            .collect();
        s += &format!("surface {} {:?} {:?}\n", surface.name, loops, layout.kind);
    }
    for c in &model.constraints {
        s += &format!("constrain {:?} {:?} {}\n", c.terms, c.relation, c.constant);
    }
    for v in &model.volumes {
        s += &format!("volume {} {:?}\n", v.name, v.surfaces);
    }
    s
}

/// Brute force straight from the checker's rules: depth-first over curves in order, each rule
/// tested once all its curves have values, cut off only where no values of the remaining
/// curves can make a rule hold ([`check::Rule::may_hold`]) or even their best conceivable
/// deviations could not beat the best vector found. Deviations are replaced by
/// their rank among all deviations that occur, so comparing vectors is cheap.
fn brute_force(model: &Model, corners: &Corners, objective: ObjectiveKind) -> Option<Vec<Level>> {
    let rules = Rules::new(model, corners);
    assert!(rules.structural.is_empty(), "{:?}", rules.structural);
    let n = model.curves.len();
    // The rules reading each curve.
    let mut by_curve: Vec<Vec<&check::Rule>> = vec![Vec::new(); n];
    for r in &rules.rules {
        if r.curves().is_empty() && !r.holds(&vec![0; n]) {
            return None;
        }
        for c in r.curves() {
            by_curve[c.0].push(r);
        }
    }
    let ranges: Vec<(i64, i64)> = model
        .curves
        .iter()
        .map(|c| match c.hard {
            Some(h) => (h as i64, h as i64),
            None => (
                c.min as i64,
                c.max.expect("every oracle curve has a max") as i64,
            ),
        })
        .collect();
    let goals: Vec<Option<Goal>> = model
        .curves
        .iter()
        .map(|c| {
            if c.firmness == Firmness::Soft {
                c.goal.and_then(Goal::from_f64)
            } else {
                None
            }
        })
        .collect();
    let mut all_levels: Vec<Level> = Vec::new();
    for (i, g) in goals.iter().enumerate() {
        if let Some(g) = g {
            for x in ranges[i].0..=ranges[i].1 {
                all_levels.push(objective::deviation(objective, &g.exact, x));
            }
        }
    }
    all_levels.sort();
    all_levels.dedup();
    let rank: Vec<Option<Vec<usize>>> = goals
        .iter()
        .enumerate()
        .map(|(i, g)| {
            g.as_ref().map(|g| {
                (ranges[i].0..=ranges[i].1)
                    .map(|x| {
                        all_levels
                            .binary_search(&objective::deviation(objective, &g.exact, x))
                            .unwrap()
                    })
                    .collect()
            })
        })
        .collect();
    // Each soft curve's best conceivable rank, for the bound below.
    let least: Vec<Option<usize>> = rank
        .iter()
        .map(|r| r.as_ref().map(|r| *r.iter().min().unwrap()))
        .collect();
    // Hard curves first: they do not branch, and rules among them fail at once.
    let mut order: Vec<usize> = (0..n).filter(|&c| model.curves[c].hard.is_some()).collect();
    order.extend((0..n).filter(|&c| model.curves[c].hard.is_none()));
    let mut position = vec![0; n];
    for (k, &c) in order.iter().enumerate() {
        position[c] = k;
    }
    struct Search<'a> {
        by_curve: Vec<Vec<&'a check::Rule>>,
        ranges: Vec<(i64, i64)>,
        rank: Vec<Option<Vec<usize>>>,
        least: Vec<Option<usize>>,
        order: Vec<usize>,
        position: Vec<usize>,
        x: Vec<i64>,
        best: Option<Vec<usize>>,
    }
    impl Search<'_> {
        /// Ranks of the curves assigned before depth `d` as they are, the rest at their best,
        /// worst first: no completion of the current values can do better than this.
        fn bound(&self, d: usize) -> Vec<usize> {
            let mut v: Vec<usize> = (0..self.x.len())
                .filter_map(|i| match &self.rank[i] {
                    Some(r) if self.position[i] < d => {
                        Some(r[(self.x[i] - self.ranges[i].0) as usize])
                    }
                    Some(_) => self.least[i],
                    None => None,
                })
                .collect();
            v.sort_by(|a, b| b.cmp(a));
            v
        }

        fn go(&mut self, d: usize) {
            let bound = self.bound(d);
            if self.best.as_ref().is_some_and(|b| bound >= *b) {
                return;
            }
            if d == self.x.len() {
                self.best = Some(bound);
                return;
            }
            let c = self.order[d];
            // Best values first, so good vectors are found early and the bound cuts more.
            let mut values: Vec<i64> = (self.ranges[c].0..=self.ranges[c].1).collect();
            if let Some(r) = &self.rank[c] {
                let lo = self.ranges[c].0;
                values.sort_by_key(|&v| r[(v - lo) as usize]);
            }
            for value in values {
                self.x[c] = value;
                let ok = self.by_curve[c]
                    .iter()
                    .all(|r| r.may_hold(&self.x, |k| self.position[k.0] <= d, &self.ranges));
                if ok {
                    self.go(d + 1);
                }
            }
        }
    }
    let mut search = Search {
        by_curve,
        ranges,
        rank,
        least,
        order,
        position,
        x: vec![0; n],
        best: None,
    };
    search.go(0);
    search
        .best
        .map(|v| v.into_iter().map(|r| all_levels[r].clone()).collect())
}

fn solved_vector(model: &Model, a: &Assignment, objective: ObjectiveKind) -> Vec<Level> {
    objective::sorted_descending(
        a.deviations(model)
            .into_iter()
            .map(|d| match objective {
                ObjectiveKind::Relative => d.relative,
                ObjectiveKind::Ratio => d.ratio,
            })
            .collect(),
    )
}

fn random_model(rng: &mut Rng) -> (Model, Corners) {
    const GOALS: [f64; 14] = [
        1.0, 1.5, 2.0, 2.5, 3.0, 3.3, 4.0, 4.5, 5.0, 6.0, 7.5, 8.0, 9.0, 0.7,
    ];
    let mut b = Builder::new();
    let movable = rng.range(1, 6);
    let hard = [0, 0, 1, 1, 2, 3][rng.range(0, 5) as usize];
    let mut curves = Vec::new();
    for i in 0..movable {
        let c = if rng.range(0, 7) == 0 {
            b.curve(&format!("f{i}"), None, None)
        } else {
            b.soft(
                &format!("s{i}"),
                GOALS[rng.range(0, GOALS.len() as u64 - 1) as usize],
            )
        };
        if rng.range(0, 9) == 0 {
            b.set_even(c);
        }
        if rng.range(0, 9) == 0 {
            b.set_min(c, 0);
        } else if rng.range(0, 9) == 0 {
            b.set_min(c, 2);
        }
        curves.push(c);
    }
    for i in 0..hard {
        curves.push(b.hard(&format!("h{i}"), rng.range(1, 8) as u32));
    }
    for &c in &curves {
        b.set_max(c, 10);
    }
    // Shuffle so hard curves are not always last in loops.
    for i in (1..curves.len()).rev() {
        let j = rng.range(0, i as u64) as usize;
        curves.swap(i, j);
    }
    let pick = |rng: &mut Rng, k: usize| -> Vec<CurveId> {
        let mut pool = curves.clone();
        let mut out = Vec::new();
        for _ in 0..k.min(pool.len()) {
            let j = rng.range(0, pool.len() as u64 - 1) as usize;
            out.push(pool.swap_remove(j));
        }
        out
    };
    let mut surfaces = Vec::new();
    for s in 0..[1, 1, 2, 2, 3][rng.range(0, 4) as usize] {
        let name = format!("p{s}");
        match rng.range(0, 3) {
            0 | 1 if curves.len() >= 4 => {
                let k = rng.range(4, 6) as usize;
                let outer = pick(rng, k);
                let mut corners: Vec<usize> = (0..outer.len()).collect();
                while corners.len() > 4 {
                    let j = rng.range(0, corners.len() as u64 - 1) as usize;
                    corners.remove(j);
                }
                surfaces.push(b.map(
                    &name,
                    &outer,
                    [corners[0], corners[1], corners[2], corners[3]],
                ));
            }
            2 if curves.len() >= 3 => {
                let k = rng.range(3, 5) as usize;
                let outer = pick(rng, k);
                let mut corners: Vec<usize> = (0..outer.len()).collect();
                while corners.len() > 3 {
                    let j = rng.range(0, corners.len() as u64 - 1) as usize;
                    corners.remove(j);
                }
                surfaces.push(b.triangle(&name, &outer, [corners[0], corners[1], corners[2]]));
            }
            _ => {
                let k = rng.range(2, 6) as usize;
                let all = pick(rng, k);
                let split = if all.len() > 2 && rng.range(0, 2) == 0 {
                    rng.range(1, all.len() as u64 - 1) as usize
                } else {
                    all.len()
                };
                let (outer, hole) = all.split_at(split);
                let holes: Vec<Vec<CurveId>> = if hole.is_empty() {
                    vec![]
                } else {
                    vec![hole.to_vec()]
                };
                surfaces.push(b.pave(&name, outer, &holes));
            }
        }
    }
    for _ in 0..[0, 0, 1, 1, 2][rng.range(0, 4) as usize] {
        // `lhs relation rhs + k`, as a user would write it, then normalised.
        let k = rng.range(2, 3) as usize;
        let chosen = pick(rng, k);
        let split = if chosen.len() > 1 {
            rng.range(1, chosen.len() as u64 - 1) as usize
        } else {
            1
        };
        let mut terms: Vec<(i64, CurveId)> = Vec::new();
        for (j, &c) in chosen.iter().enumerate() {
            let coefficient = [1, 1, 1, 2][rng.range(0, 3) as usize];
            terms.push((if j < split { coefficient } else { -coefficient }, c));
        }
        let relation =
            [Relation::Eq, Relation::Le, Relation::Ge, Relation::Even][rng.range(0, 3) as usize];
        b.constrain(&terms, relation, rng.range(0, 3) as i64 - 1);
    }
    if rng.range(0, 7) == 0 {
        let s = surfaces[rng.range(0, surfaces.len() as u64 - 1) as usize];
        b.hexable("v", &[s]);
    }
    b.finish()
}

/// The acceptance oracle: 500 random models with at most 6 movable curves, every curve
/// `max 10`; the sorted deviation vector equals brute force for both objectives.
#[test]
fn random_models_match_brute_force() {
    let mut rng = Rng::new(20240611);
    let (mut feasible, mut infeasible) = (0, 0);
    for case in 0..500 {
        let (model, corners) = random_model(&mut rng);
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let expected = brute_force(&model, &corners, objective);
            let (assignment, diags) = assign(&model, &corners, &options(objective));
            match (&expected, &assignment) {
                (Some(e), Some(a)) => {
                    feasible += 1;
                    assert!(check::check(&model, &corners, &a.intervals).is_empty());
                    assert_eq!(
                        &solved_vector(&model, a, objective),
                        e,
                        "case {case} {objective:?}\n{}\n{:?}",
                        describe(&model, &corners),
                        a.intervals
                    );
                }
                (None, None) => {
                    infeasible += 1;
                    assert!(
                        diags
                            .iter()
                            .any(|d| d.code.class() == crate::codes::Class::Infeasible),
                        "case {case}: {diags:?}"
                    );
                    assert_eq!(crate::diagnostic::exit_code(&diags), 3);
                }
                _ => panic!(
                    "case {case} {objective:?}: brute force {expected:?}, meshc {assignment:?} {diags:?}\n{}",
                    describe(&model, &corners)
                ),
            }
        }
    }
    // The generator must exercise both outcomes.
    assert!(
        feasible > 500 && infeasible > 50,
        "{feasible} feasible, {infeasible} infeasible"
    );
}

/// The bound a block settled without proof is reported with never exceeds the optimum: on the
/// random models of [`random_models_match_brute_force`], every block's [`block_bound`] is at
/// most the worst deviation of brute force's optimum (both objectives), and the rows raise it
/// above the curves' own bounds on some of them.
#[test]
fn block_bounds_never_exceed_brute_forces_optimum() {
    let mut rng = Rng::new(20241224);
    let (mut compared, mut raised) = (0, 0);
    for case in 0..500 {
        let (model, corners) = random_model(&mut rng);
        let problem = assemble::assemble(&model, &corners);
        if !problem.failing_constant_rows().is_empty() {
            continue;
        }
        let blocks = problem.blocks();
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let Some(optimum) = brute_force(&model, &corners, objective) else {
                continue;
            };
            let worst = optimum
                .first()
                .cloned()
                .unwrap_or_else(|| Level::best(objective));
            for block in &blocks {
                let bound = block_bound(&problem, block, objective);
                assert!(
                    bound <= worst,
                    "case {case} {objective:?}: bound {bound:?} above the optimum's worst {worst:?}\n{}",
                    describe(&model, &corners)
                );
                compared += 1;
                raised += usize::from(bound > curves_bound(&problem, block, objective));
            }
        }
    }
    assert!(
        compared > 500 && raised > 20,
        "{compared} compared, {raised} raised by a row"
    );
}

/// A triangle whose third side (two curves, goals 72 and 61.2) is far longer than the other two
/// (45 and 48): its rule moves some curve by at least 18%, which the bound shows and the
/// curves' own bounds (each goal within a count) do not.
#[test]
fn a_triangles_rule_bounds_the_worst_deviation() {
    let mut b = Builder::new();
    let sides = [
        b.soft("a", 45.0),
        b.soft("b", 48.0),
        b.soft("c1", 72.0),
        b.soft("c2", 61.2),
    ];
    b.triangle("t", &sides, [0, 1, 2]);
    let (model, corners) = b.finish();
    let problem = assemble::assemble(&model, &corners);
    let blocks = problem.blocks();
    assert_eq!(blocks.len(), 1);
    let bound = block_bound(&problem, &blocks[0], ObjectiveKind::Relative).to_f64();
    let own = curves_bound(&problem, &blocks[0], ObjectiveKind::Relative).to_f64();
    assert!(own < 0.01, "{own}");
    let (assignment, _) = assign(&model, &corners, &options(ObjectiveKind::Relative));
    let worst = solved_vector(
        &model,
        &assignment.expect("a point"),
        ObjectiveKind::Relative,
    )[0]
    .to_f64();
    // (133.2 − 93) / 226.2 = 0.178 for real counts; the optimum's integers do a little worse.
    assert!(
        bound > 0.177 && bound <= worst,
        "bound {bound}, optimum's worst {worst}"
    );
}

/// Two curves on opposite sides of a map, the other sides hard: goals 2 and 8.
fn two_and_eight() -> (Model, Corners) {
    let mut b = Builder::new();
    let bottom = b.soft("bottom", 2.0);
    let right = b.hard("right", 5);
    let top = b.soft("top", 8.0);
    let left = b.hard("left", 5);
    b.map("plate", &[bottom, right, top, left], [0, 1, 2, 3]);
    b.finish()
}

#[test]
fn goals_two_and_eight_meet_at_three_relative_and_four_ratio() {
    let (model, corners) = two_and_eight();
    for (objective, expected) in [(ObjectiveKind::Relative, 3), (ObjectiveKind::Ratio, 4)] {
        let (a, diags) = assign(&model, &corners, &options(objective));
        assert!(diags.is_empty(), "{diags:?}");
        let a = a.unwrap();
        assert_eq!(a.intervals, vec![expected, 5, expected, 5], "{objective:?}");
        assert_eq!(a.status, Status::Solved);
    }
}

/// Figure 1 right: a + b = c on one surface and c = a on another reduce to b = 0.
fn figure_one_right() -> (Model, Corners) {
    let mut b = Builder::new();
    let a = b.soft("a", 4.0);
    let bb = b.soft("b", 2.0);
    let c = b.soft("c", 6.0);
    let d = b.soft("d", 3.0);
    let e = b.soft("e", 3.0);
    let f = b.soft("f", 3.0);
    let g = b.soft("g", 3.0);
    // upper: sides (a b) | d | c | e
    b.map("upper", &[a, bb, d, c, e], [0, 2, 3, 4]);
    // lower: sides c | f | a | g
    b.map("lower", &[c, f, a, g], [0, 1, 2, 3]);
    b.finish()
}

#[test]
fn figure_one_right_is_infeasible_and_names_the_group() {
    let (model, corners) = figure_one_right();
    let (a, diags) = assign(&model, &corners, &IntervalOptions::default());
    assert!(a.is_none());
    assert_eq!(crate::diagnostic::exit_code(&diags), 3);
    assert_eq!(diags.len(), 1, "{diags:?}");
    // The explanation narrows the group to a + b = c, c = a and b ≥ 1.
    let d = &diags[0];
    assert_eq!(d.code, Code::E0503);
    assert_eq!(d.message, "`b` must be 0, but needs at least 1 interval");
    assert_eq!(d.primary.span, model.curves[1].name_span);
    assert!(d
        .secondary
        .iter()
        .any(|l| l.span == model.surfaces[0].name_span));
    assert!(d
        .secondary
        .iter()
        .any(|l| l.span == model.surfaces[1].name_span));
    assert!(
        d.notes[0].contains("together: a + b = a, so b = 0"),
        "{:?}",
        d.notes
    );
}

#[test]
fn independent_groups_are_solved_and_named_separately() {
    let mut b = Builder::new();
    let x = b.hard("x", 3);
    let y = b.hard("y", 4);
    let p = b.soft("p", 2.0);
    let q = b.soft("q", 2.0);
    b.map("bad", &[x, p, y, q], [0, 1, 2, 3]);
    let r = b.soft("r", 5.0);
    let s = b.soft("s", 7.0);
    b.constrain(&[(1, r), (-1, s)], Relation::Eq, 0);
    let (model, corners) = b.finish();
    let (a, diags) = assign(&model, &corners, &IntervalOptions::default());
    assert!(a.is_none());
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(
        diags[0].message,
        "these rules need x = y, but `x` is hard-set to 3 and `y` is hard-set to 4"
    );
    assert!(diags[0]
        .secondary
        .iter()
        .any(|l| Some(l.span) == model.curves[0].attrs.hard));
}

#[test]
fn pave_triangle_and_hexable_rules_are_enforced() {
    let mut b = Builder::new();
    let o1 = b.soft("o1", 3.0);
    let o2 = b.soft("o2", 3.0);
    let h = b.soft("h", 1.0);
    let t1 = b.soft("t1", 1.0);
    let t2 = b.soft("t2", 1.0);
    b.pave("ring", &[o1, o2], &[vec![h]]);
    let tri = b.triangle("tri", &[o1, t1, t2], [0, 1, 2]);
    b.hexable("block", &[tri]);
    let (model, corners) = b.finish();
    let (a, diags) = assign(&model, &corners, &IntervalOptions::default());
    assert!(diags.is_empty(), "{diags:?}");
    let a = a.unwrap();
    let x = &a.intervals;
    assert!(x[2] >= 3, "hole loop ≥ 3: {x:?}");
    assert_eq!((x[0] + x[1] + x[2]) % 2, 0);
    assert!(
        x[0] % 2 == 0 && x[3] % 2 == 0 && x[4] % 2 == 0,
        "hexable: {x:?}"
    );
    assert!(x[0] <= x[3] + x[4] - 2 && x[3] <= x[0] + x[4] - 2 && x[4] <= x[0] + x[3] - 2);
}

#[test]
fn the_checker_catches_every_kind_of_broken_rule() {
    let (model, corners) = two_and_eight();
    assert!(check::check(&model, &corners, &[3, 5, 3, 5]).is_empty());
    let v = check::check(&model, &corners, &[3, 5, 4, 5]);
    assert_eq!(v.len(), 1);
    assert_eq!(
        v[0].message,
        "mapped surface `plate` (sides 0 and 2) has sides of 3 and 4 intervals"
    );
    let v = check::check(&model, &corners, &[3, 4, 3, 4]);
    assert_eq!(v.len(), 2);
    assert_eq!(v[0].message, "curve `right` has 4 intervals, not 5");
    assert_eq!(v[0].span, model.curves[1].attrs.hard.unwrap());
    let v = check::check(&model, &corners, &[0, 5, 0, 5]);
    assert_eq!(v[0].message, "curve `bottom` has 0 intervals, fewer than 1");
    let mut broken = corners.clone();
    broken.layouts[0].kind = LayoutKind::Map {
        corners: [0, 2, 1, 3],
        quality: Default::default(),
    };
    let v = check::check(&model, &broken, &[3, 5, 3, 5]);
    assert!(v[0].message.contains("do not go round its loop"), "{v:?}");
}

#[test]
fn a_model_with_only_hard_and_free_curves_solves() {
    let mut b = Builder::new();
    let a = b.hard("a", 4);
    let f = b.curve("f", None, None);
    b.constrain(&[(1, a), (-1, f)], Relation::Le, 0);
    let lonely = b.curve("lonely", None, None);
    b.set_min(lonely, 0);
    let (model, corners) = b.finish();
    let (a, diags) = assign(&model, &corners, &IntervalOptions::default());
    assert!(diags.is_empty(), "{diags:?}");
    // don't-care curves go as low as their rules allow
    assert_eq!(a.unwrap().intervals, vec![4, 4, 0]);
}

#[test]
fn a_constant_constraint_that_fails_is_infeasible() {
    let mut b = Builder::new();
    b.soft("a", 2.0);
    b.constrain(&[], Relation::Eq, 3);
    let (model, corners) = b.finish();
    let (a, diags) = assign(&model, &corners, &IntervalOptions::default());
    assert!(a.is_none());
    assert_eq!(diags[0].code, Code::E0501);
    assert_eq!(diags[0].primary.span, model.constraints[0].span);
}

#[test]
fn a_deadline_in_the_past_gives_no_assignment_and_exit_4() {
    // The general path, which the deadline stops (the network method settles this model at
    // once, deadline or not).
    let (model, corners) = figure_one_right();
    let opts = IntervalOptions {
        time_limit: Some(Duration::from_nanos(1)),
        general_only: true,
        ..IntervalOptions::default()
    };
    let (a, diags) = assign(&model, &corners, &opts);
    assert!(a.is_none());
    assert_eq!(diags[0].code, Code::E0502);
    assert_eq!(crate::diagnostic::exit_code(&diags), 4);
}

#[test]
fn a_generous_time_limit_gives_the_same_answer_through_the_worker_thread() {
    let (model, corners) = two_and_eight();
    let opts = IntervalOptions {
        time_limit: Some(Duration::from_secs(60)),
        ..IntervalOptions::default()
    };
    let (a, diags) = assign(&model, &corners, &opts);
    assert!(diags.is_empty());
    let a = a.unwrap();
    assert_eq!(a.status, Status::Solved);
    assert_eq!(a.intervals, vec![3, 5, 3, 5]);
}

#[test]
fn report_lists_surfaces_curves_and_the_worst_curves() {
    let (model, corners) = two_and_eight();
    let (a, _) = assign(&model, &corners, &IntervalOptions::default());
    let text = crate::emit::text::report(&model, &corners, &a.unwrap());
    assert_eq!(
        text,
        "\
surfaces
  name   scheme  corners                          sides
  plate  map     plate_0 plate_1 plate_2 plate_3  3 5 3 5

curves
  name    firmness  goal  intervals
  bottom  soft      2     3
  right   hard      5     5
  top     soft      8     3
  left    hard      5     5

objective relative: max relative deviation 0.625, max ratio 2.667
optimum: exact, 2 blocks (chain 2)

furthest from their goals
  name    goal  intervals  relative deviation
  top     8     3          0.625
  bottom  2     3          0.500
"
    );
}

#[test]
fn json_has_the_documented_shape() {
    let (model, corners) = two_and_eight();
    let (a, _) = assign(&model, &corners, &IntervalOptions::default());
    let text = crate::emit::json::solved(&model, &corners, &a.unwrap(), Vec::new());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["status"], "solved");
    assert_eq!(
        v["curves"][1],
        serde_json::json!({"name": "right", "goal": 5.0, "firmness": "hard", "intervals": 5})
    );
    let plate = &v["surfaces"][0];
    assert_eq!(plate["scheme"], "map");
    assert_eq!(
        plate["corners"][0],
        serde_json::json!({"vertex": "plate_0"})
    );
    // the builder walks every second use backwards
    assert_eq!(
        plate["sides"][1],
        serde_json::json!({"intervals": 5, "pieces": [
            {"curve": "right", "reversed": true, "from_node": 5, "to_node": 0}]})
    );
    assert_eq!(v["objective"]["max_relative_deviation"], 0.625);
    assert_eq!(v["objective"]["exact"], true);
    assert_eq!(v["objective"]["lower_bound"], 0.625);
    assert_eq!(
        v["solver"],
        serde_json::json!({"blocks": 2, "exact_blocks": 2, "methods": [
            {"method": "chain", "blocks": 2, "exact": true, "exact_blocks": 2}]})
    );
    assert_eq!(
        v.as_object().unwrap().len(),
        6,
        "no diagnostics key without diagnostics"
    );
    // the fields come out in the documented order, not alphabetically
    let at = |key: &str| text.find(&format!("\"{key}\"")).unwrap();
    assert!(at("version") < at("status") && at("status") < at("curves"));
    assert!(at("curves") < at("surfaces") && at("surfaces") < at("objective"));
    assert!(at("objective") < at("solver"));
}

/// A deadline that passes after every block has a point but before the optimum is proven:
/// the point is kept (after the checker), with status `time_limit` and a warning, exit 0.
#[test]
fn a_deadline_after_a_feasible_point_keeps_it_with_a_warning() {
    let (model, corners) = two_and_eight();
    let problem = assemble::assemble(&model, &corners);
    let blocks = problem.blocks();
    let opts = IntervalOptions {
        time_limit: Some(Duration::from_secs(2)),
        ..IntervalOptions::default()
    };
    let feasible_not_optimal = |x: i64| Progress {
        best: blocks
            .iter()
            .map(|b| {
                Some(
                    b.variables
                        .iter()
                        .map(|v| if v.0 % 2 == 0 { x } else { 5 })
                        .collect(),
                )
            })
            .collect(),
        optimal: vec![false; blocks.len()],
        infeasible: Vec::new(),
        failure: None,
        undecided: None,
        gave_up: Vec::new(),
        finished: false,
    };
    let general = || {
        blocks
            .iter()
            .map(|b| BlockSummary {
                method: dispatch::Method::General,
                exact: false,
                variables: b.variables.len(),
                soft_curves: b.variables.len(),
                bound: None,
            })
            .collect::<Vec<_>>()
    };
    let (answer, before_check) = conclude(
        &model,
        &corners,
        &opts,
        None,
        &problem,
        &blocks,
        feasible_not_optimal(6),
        general(),
        Vec::new(),
        &Observer::default(),
    );
    let (a, diags) =
        checked(&model, &corners, answer, before_check, &Observer::default()).into_pair();
    let a = a.expect("the feasible point is kept");
    assert_eq!(a.status, Status::TimeLimit);
    // Not proven: the bound is what the map's row forces by itself (goals 2 and 8 on opposite
    // sides: some curve moves by 5/8 at least; each curve alone could reach its goal): exactly
    // the optimum's 0.625, which the kept point (6, 6) does not reach.
    assert!(!a.proof.exact);
    let bound = a.proof.lower_bound.as_ref().expect("a bound");
    assert_eq!(
        bound,
        &Level::Finite(num_rational::BigRational::new(5.into(), 8.into()))
    );
    assert_eq!(a.intervals, vec![6, 5, 6, 5]);
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].code, Code::W0501);
    assert_eq!(crate::diagnostic::exit_code(&diags), 0);
    // A point that breaks a rule never gets out, deadline or not: internal error, exit 101.
    let mut broken = feasible_not_optimal(6);
    broken.best[0].as_mut().unwrap()[0] = 7;
    let (answer, before_check) = conclude(
        &model,
        &corners,
        &opts,
        None,
        &problem,
        &blocks,
        broken,
        general(),
        Vec::new(),
        &Observer::default(),
    );
    let (a, diags) =
        checked(&model, &corners, answer, before_check, &Observer::default()).into_pair();
    assert!(a.is_none());
    assert_eq!(diags[0].code, Code::E0901);
    assert_eq!(crate::diagnostic::exit_code(&diags), 101);
}

/// E0501 for a large group names at most ten surfaces and hard-set curves (labels included)
/// and says how many more; the diagnostic keeps every name for the JSON.
#[test]
fn a_large_group_is_named_in_part_and_kept_whole() {
    use std::fmt::Write;
    let mut text = String::new();
    for i in 0..=12 {
        let _ = writeln!(text, "vertex a{i} ({i}, 0)\nvertex b{i} ({i}, 1)");
        let _ = writeln!(text, "curve w{i} a{i} -> b{i} soft 2");
    }
    for i in 0..12 {
        let j = i + 1;
        let _ = writeln!(
            text,
            "curve bot{i} a{i} -> a{j} hard 2\ncurve top{i} b{i} -> b{j} hard 2"
        );
        let _ = writeln!(
            text,
            "surface c{i} map {{ loop bot{i} w{j} -top{i} -w{i} corners a{i} a{j} b{j} b{i} }}"
        );
    }
    let source = crate::source::Source::new("strip.mesh", text);
    let compiled = crate::compile(&source, &crate::Options::default(), crate::Stage::Corners);
    let (model, corners) = (compiled.model.unwrap(), compiled.corners.unwrap());
    let problem = assemble::assemble(&model, &corners);
    let blocks = problem.blocks();
    let block = blocks
        .iter()
        .max_by_key(|b| b.variables.len())
        .expect("a block");
    let d = infeasible_group(&model, &problem, block);
    assert_eq!(
        d.message,
        "no interval assignment exists for surfaces `c0`, `c1`, `c2`, `c3`, `c4`, `c5`, `c6`, `c7`, `c8`, `c9`, … and 2 more"
    );
    let coupled = d
        .secondary
        .iter()
        .filter(|l| l.message.as_deref() == Some("coupled through shared curves"))
        .count();
    let hard = d
        .secondary
        .iter()
        .filter(|l| {
            l.message
                .as_deref()
                .is_some_and(|m| m.ends_with("is hard-set here"))
        })
        .count();
    assert_eq!((coupled, hard), (10, 10), "{:#?}", d.secondary);
    assert!(
        d.notes
            .iter()
            .any(|n| n == "the group has 14 more hard-set curves"),
        "{:#?}",
        d.notes
    );
    assert!(
        d.notes
            .iter()
            .any(|n| n.starts_with("the group's curves: `w0`,") && n.ends_with("… and 27 more")),
        "{:#?}",
        d.notes
    );
    assert_eq!(d.curves.len(), 37);
    assert_eq!(d.surfaces.len(), 12);
    assert_eq!(d.surfaces[11], "c11");
}
