//! The exact solver against brute force on small random problems, and the cases that make
//! "which curves are held" subtle.

use super::*;
use crate::intervals::objective::sorted_descending;
use crate::intervals::problem::{
    Bound, Cause, Goal, Origin, Row, RowRelation, VarId, VarKind, Variable,
};
use crate::intervals::testing::Rng;
use crate::model::CurveId;

pub(super) fn origin() -> Origin {
    Origin::new(Cause::Constrain { index: 0 }, vec![])
}

fn var(p: &mut Problem, lo: i64, hi: i64, goal: Option<&str>) -> VarId {
    let id = p.variables.len();
    p.add_variable(Variable {
        name: compact_str::format_compact!("v{id}"),
        kind: VarKind::Curve(CurveId(id)),
        lower: Bound {
            value: lo,
            origin: origin(),
        },
        upper: Some(Bound {
            value: hi,
            origin: origin(),
        }),
        goal: goal.map(|g| Goal::from_f64(g.parse().unwrap()).unwrap()),
    })
}

pub(super) fn row(p: &mut Problem, terms: &[(i64, VarId)], relation: RowRelation, constant: i64) {
    p.rows.push(Row::new(
        terms.iter().copied(),
        relation,
        constant,
        origin(),
    ));
}

pub(super) fn settings(objective: ObjectiveKind) -> Settings {
    Settings {
        objective,
        backend: Backend::default(),
        deadline: None,
    }
}

/// Solve every block and put the values back in problem order.
fn solve_all(p: &Problem, objective: ObjectiveKind) -> Option<Vec<i64>> {
    if !p.failing_constant_rows().is_empty() {
        return None;
    }
    let mut values = vec![0; p.variables.len()];
    for block in p.blocks() {
        let x = solve_block(p, &block, settings(objective), &mut |_| {}).unwrap()?;
        for (k, id) in block.variables.iter().enumerate() {
            values[id.0] = x[k];
        }
    }
    Some(values)
}

fn vector(p: &Problem, objective: ObjectiveKind, x: &[i64]) -> Vec<Level> {
    sorted_descending(
        p.variables
            .iter()
            .zip(x)
            .filter_map(|(v, &xi)| v.goal.as_ref().map(|g| deviation(objective, &g.exact, xi)))
            .collect(),
    )
}

/// The lexicographically least sorted deviation vector over every integer point in the bounds.
fn brute_force(p: &Problem, objective: ObjectiveKind) -> Option<Vec<Level>> {
    // Deviations tabulated once per variable and count: exact fractions are slow to build.
    let table: Vec<Option<Vec<Level>>> = p
        .variables
        .iter()
        .map(|v| {
            let (lo, hi) = v.range();
            v.goal.as_ref().map(|g| {
                (lo..=hi)
                    .map(|x| deviation(objective, &g.exact, x))
                    .collect()
            })
        })
        .collect();
    let mut x: Vec<i64> = p.variables.iter().map(|v| v.range().0).collect();
    let mut best: Option<Vec<Level>> = None;
    loop {
        if p.is_satisfied_by(&x) {
            let mut v: Vec<&Level> = table
                .iter()
                .enumerate()
                .filter_map(|(i, t)| {
                    t.as_ref()
                        .map(|t| &t[(x[i] - p.variables[i].range().0) as usize])
                })
                .collect();
            v.sort_by(|a, b| b.cmp(a));
            if best.as_ref().is_none_or(|b| v.iter().copied().lt(b.iter())) {
                best = Some(v.into_iter().cloned().collect());
            }
        }
        let mut i = 0;
        loop {
            if i == x.len() {
                return best;
            }
            if x[i] < p.variables[i].range().1 {
                x[i] += 1;
                break;
            }
            x[i] = p.variables[i].range().0;
            i += 1;
        }
    }
}

fn check_against_brute_force(p: &Problem) {
    for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
        let expected = brute_force(p, objective);
        let got = solve_all(p, objective);
        match (&expected, &got) {
            (None, None) => {}
            (Some(e), Some(x)) => {
                assert!(p.is_satisfied_by(x), "{p:#?}\n{x:?}");
                assert_eq!(&vector(p, objective, x), e, "{objective:?} {p:#?}\n{x:?}");
            }
            _ => panic!("{objective:?}: brute force {expected:?}, solver {got:?}\n{p:#?}"),
        }
    }
}

/// a + b = 5 with both goals 2: either curve may take the 3, never neither.
#[test]
fn one_of_two_curves_must_take_the_worst_level() {
    let mut p = Problem::default();
    let a = var(&mut p, 1, 10, Some("2"));
    let b = var(&mut p, 1, 10, Some("2"));
    row(&mut p, &[(1, a), (1, b)], RowRelation::Eq, 5);
    check_against_brute_force(&p);
    let x = solve_all(&p, ObjectiveKind::Relative).unwrap();
    assert_eq!(
        vector(&p, ObjectiveKind::Relative, &x)[1],
        Level::best(ObjectiveKind::Relative)
    );
}

/// The subtle case with a third curve: whoever takes the worst level, the others must still be
/// placed as well as possible given that choice.
#[test]
fn ambiguous_levels_keep_their_counting_constraint() {
    let mut p = Problem::default();
    let a = var(&mut p, 1, 10, Some("2"));
    let b = var(&mut p, 1, 10, Some("2"));
    let c = var(&mut p, 1, 10, Some("3"));
    row(&mut p, &[(1, a), (1, b)], RowRelation::Eq, 5);
    row(&mut p, &[(1, a), (1, c)], RowRelation::Ge, 6);
    row(&mut p, &[(1, a), (1, b), (1, c)], RowRelation::Even, 0);
    check_against_brute_force(&p);
}

#[test]
fn opposite_sides_with_goals_2_and_8() {
    for (objective, expected) in [(ObjectiveKind::Relative, 3), (ObjectiveKind::Ratio, 4)] {
        let mut p = Problem::default();
        let a = var(&mut p, 1, 100, Some("2"));
        let b = var(&mut p, 1, 100, Some("8"));
        row(&mut p, &[(1, a), (-1, b)], RowRelation::Eq, 0);
        let x = solve_all(&p, objective).unwrap();
        assert_eq!(x, vec![expected, expected], "{objective:?}");
    }
}

#[test]
fn a_plus_b_equals_a_is_infeasible() {
    let mut p = Problem::default();
    let a = var(&mut p, 1, 100, Some("2"));
    let b = var(&mut p, 1, 100, Some("3"));
    row(&mut p, &[(1, a), (1, b), (-1, a)], RowRelation::Eq, 0);
    assert_eq!(solve_all(&p, ObjectiveKind::Relative), None);
}

#[test]
fn ratio_objective_handles_a_curve_forced_to_zero() {
    let mut p = Problem::default();
    let a = var(&mut p, 0, 10, Some("2"));
    let b = var(&mut p, 0, 10, Some("3"));
    let c = var(&mut p, 0, 10, Some("3"));
    row(&mut p, &[(1, a), (1, b)], RowRelation::Eq, 3);
    row(&mut p, &[(1, b), (1, c)], RowRelation::Le, 3);
    check_against_brute_force(&p);
}

#[test]
fn unbounded_curves_are_searched_beyond_their_goals() {
    let mut p = Problem::default();
    let a = var(&mut p, 1, i64::MAX, Some("2"));
    let b = var(&mut p, 1, i64::MAX, Some("3"));
    p.variables[a.0].upper = None;
    p.variables[b.0].upper = None;
    row(&mut p, &[(1, a)], RowRelation::Ge, 40);
    row(&mut p, &[(1, a), (-2, b)], RowRelation::Eq, 0);
    let x = solve_all(&p, ObjectiveKind::Relative).unwrap();
    assert_eq!(x, vec![40, 20]);
}

fn random_problem(rng: &mut Rng) -> Problem {
    const GOALS: [&str; 12] = [
        "1", "1.5", "2", "2.5", "3", "3.3", "4", "5", "6.5", "7", "8", "0.5",
    ];
    let mut p = Problem::default();
    let n = rng.range(1, 5) as usize;
    for _ in 0..n {
        let lo = rng.range(0, 2) as i64;
        let hi = rng.range(5, 9) as i64;
        match rng.range(0, 9) {
            0 => {
                let v = rng.range(lo as u64, hi as u64) as i64;
                var(&mut p, v, v, None);
            }
            1 => {
                var(&mut p, lo, hi, None);
            }
            _ => {
                var(
                    &mut p,
                    lo,
                    hi,
                    Some(GOALS[rng.range(0, GOALS.len() as u64 - 1) as usize]),
                );
            }
        };
    }
    if n >= 2 && rng.range(0, 2) == 0 {
        // Two curves sharing an odd total: one of them must take the worse level.
        let (a, b) = (VarId(0), VarId(1));
        row(
            &mut p,
            &[(1, a), (1, b)],
            RowRelation::Eq,
            2 * rng.range(1, 3) as i64 + 1,
        );
    }
    for _ in 0..rng.range(0, 3) {
        let mut terms = Vec::new();
        for v in 0..n {
            if rng.range(0, 2) == 0 {
                let c = [1, 1, 1, -1, -1, 2][rng.range(0, 5) as usize];
                terms.push((c, VarId(v)));
            }
        }
        let relation = [
            RowRelation::Eq,
            RowRelation::Eq,
            RowRelation::Le,
            RowRelation::Ge,
            RowRelation::Even,
        ][rng.range(0, 4) as usize];
        let constant = rng.range(0, 6) as i64 - 1;
        row(&mut p, &terms, relation, constant);
    }
    p
}

#[test]
fn random_problems_match_brute_force() {
    let mut rng = Rng::new(0x5eed);
    for _ in 0..400 {
        let p = random_problem(&mut rng);
        check_against_brute_force(&p);
    }
}

/// Where the ideal point settles a block, the general path returns the very same values (not
/// only the same deviation vector), for both objectives: the fast path changes no answer.
#[test]
fn the_ideal_point_is_what_the_general_path_returns() {
    let mut rng = Rng::new(0x1dea);
    let mut settled = 0;
    for case in 0..600 {
        let p = random_problem(&mut rng);
        if !p.failing_constant_rows().is_empty() {
            continue;
        }
        for block in p.blocks() {
            for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
                let Some(x) = ideal::solve(&p, &block, objective) else {
                    continue;
                };
                let general =
                    solve_block_general(&p, &block, settings(objective), &mut |_| {}).unwrap();
                assert_eq!(
                    Some(&x),
                    general.as_ref(),
                    "case {case} {objective:?}: {p:#?}"
                );
                settled += 1;
            }
        }
    }
    assert!(
        settled >= 100,
        "only {settled} blocks had a feasible ideal point"
    );
}
