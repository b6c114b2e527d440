//! The exact solver against brute force on small random problems, and the cases that make
//! "which curves are held" subtle.

use super::*;
use crate::intervals::general::solve as solve_block_general;
use crate::intervals::milp::Backend;
use crate::intervals::objective::deviation;
use crate::intervals::objective::sorted_descending;
use crate::intervals::problem::{
    Bound, Cause, Goal, Origin, Row, RowRelation, VarId, VarKind, Variable,
};
use crate::intervals::testing::Rng;
use crate::model::CurveId;

pub(crate) fn origin() -> Origin {
    Origin::new(Cause::Constrain { index: 0 }, vec![])
}

pub(crate) fn var(p: &mut Problem, lo: i64, hi: i64, goal: Option<&str>) -> VarId {
    let id = p.variables.len();
    p.add_variable(Variable {
        name: crate::name::Name::from(format!("v{id}")),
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

/// A random variable: one in nine hard-set (to a value in `hard`, else in its bounds), one in
/// nine don't-care, the rest soft with a goal from `goals`; `lo` drawn from `lo_range`, `hi`
/// from `hi_range`.
pub(crate) fn random_var(
    p: &mut Problem,
    rng: &mut Rng,
    lo_range: (u64, u64),
    hi_range: (u64, u64),
    hard: Option<(u64, u64)>,
    goals: &[&str],
) -> VarId {
    let lo = rng.range(lo_range.0, lo_range.1) as i64;
    let hi = rng.range(hi_range.0, hi_range.1) as i64;
    match rng.range(0, 9) {
        0 => {
            let (a, b) = hard.unwrap_or((lo as u64, hi as u64));
            let v = rng.range(a, b) as i64;
            var(p, v, v, None)
        }
        1 => var(p, lo, hi, None),
        _ => var(
            p,
            lo,
            hi,
            Some(goals[rng.range(0, goals.len() as u64 - 1) as usize]),
        ),
    }
}

pub(crate) fn row(p: &mut Problem, terms: &[(i64, VarId)], relation: RowRelation, constant: i64) {
    p.rows.push(Row::new(
        terms.iter().copied(),
        relation,
        constant,
        origin(),
    ));
}

pub(crate) fn settings(objective: ObjectiveKind) -> Settings {
    Settings {
        objective,
        backend: Backend::default(),
        deadline: None,
        general_only: false,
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

/// The optimum of `docs/solver.md` by enumeration: the least sorted deviation vector and,
/// among the points that have it, the smallest values in variable order (the tie-break).
pub(crate) fn brute_force_point(
    p: &Problem,
    objective: ObjectiveKind,
) -> Option<(Vec<Level>, Vec<i64>)> {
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
    let mut best: Option<(Vec<Level>, Vec<i64>)> = None;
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
            let better = best.as_ref().is_none_or(|(b, bx)| {
                v.iter()
                    .copied()
                    .cmp(b.iter())
                    .then_with(|| x.cmp(bx))
                    .is_lt()
            });
            if better {
                best = Some((v.into_iter().cloned().collect(), x.clone()));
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
        let expected = brute_force_point(p, objective);
        let got = solve_all(p, objective);
        match (&expected, &got) {
            (None, None) => {}
            (Some((e, ex)), Some(x)) => {
                assert!(p.is_satisfied_by(x), "{p:#?}\n{x:?}");
                assert_eq!(&vector(p, objective, x), e, "{objective:?} {p:#?}\n{x:?}");
                assert_eq!(x, ex, "tie-break, {objective:?} {p:#?}");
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
        random_var(&mut p, rng, (0, 2), (5, 9), None, &GOALS);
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

/// A random parity block: paved cells sharing curves (every curve in at most two `even` rows,
/// some with one), pave minimums the lower bounds meet, goals below and above 1 and halfway
/// between counts, some hard and don't-care curves.
fn random_parity_problem(rng: &mut Rng) -> Problem {
    const GOALS: [&str; 10] = ["0.5", "0.7", "1.3", "2", "2.5", "3", "3.5", "4", "1", "5.5"];
    let mut p = Problem::default();
    let n = rng.range(2, 5) as usize;
    for _ in 0..n {
        random_var(&mut p, rng, (0, 1), (3, 5), None, &GOALS);
    }
    let rows = rng.range(1, 4) as usize;
    let mut uses = vec![0; n];
    for _ in 0..rows {
        let mut terms = Vec::new();
        for (v, used) in uses.iter_mut().enumerate() {
            if *used < 2 && rng.range(0, 2) == 0 {
                *used += 1;
                terms.push(([1, 1, 1, 3, -1, 2][rng.range(0, 5) as usize], VarId(v)));
            }
        }
        let k = rng.range(0, 3) as i64;
        row(&mut p, &terms, RowRelation::Even, k);
        if rng.range(0, 3) == 0 && !terms.is_empty() {
            // A pave minimum the lower bounds may or may not meet.
            let ones: Vec<(i64, VarId)> = terms.iter().map(|&(_, v)| (1, v)).collect();
            row(&mut p, &ones, RowRelation::Ge, rng.range(0, 3) as i64);
        }
    }
    p
}

/// The parity path, wherever it claims a block, returns exactly the brute-force optimum
/// (vector and tie-break), and it claims most of them; the general path agrees too.
#[test]
fn parity_blocks_match_brute_force() {
    let mut rng = Rng::new(0x9a71);
    let (mut claimed, mut blocks) = (0, 0);
    for case in 0..1500 {
        let p = random_parity_problem(&mut rng);
        if !p.failing_constant_rows().is_empty() {
            continue;
        }
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            // Blocks are independent: the optimum's restriction to a block is its optimum.
            let expected = brute_force_point(&p, objective).map(|(_, x)| x);
            for block in p.blocks() {
                let parity_rows = block
                    .rows
                    .iter()
                    .all(|&r| p.rows[r].relation == RowRelation::Even);
                if block.rows.is_empty() || !parity_rows {
                    continue;
                }
                blocks += 1;
                let want = expected
                    .as_ref()
                    .map(|x| block.variables.iter().map(|v| x[v.0]).collect::<Vec<_>>());
                let Some(got) = parity::solve(&p, &block, objective) else {
                    continue;
                };
                claimed += 1;
                if expected.is_some() {
                    assert_eq!(got, want, "case {case} {objective:?}: {p:#?}");
                } else {
                    // Some block is infeasible; this one may or may not be.
                    assert!(got.is_none() || p.blocks().len() > 1, "case {case}: {p:#?}");
                }
                if case % 5 == 0 {
                    let general =
                        solve_block_general(&p, &block, settings(objective), &mut |_| {}).unwrap();
                    assert_eq!(general, got, "general, case {case} {objective:?}: {p:#?}");
                }
            }
        }
    }
    assert!(
        claimed * 10 >= blocks * 8 && blocks >= 1000,
        "the parity path claimed only {claimed} of {blocks} blocks"
    );
}

/// A random column of map cells: bundles of one or two curves (a side, or a side split in
/// two), each cell's row "bottom = top", sometimes closed into a ring, some curves written
/// reversed, random bounds, goals and hard counts.
fn random_star_problem(rng: &mut Rng) -> Problem {
    const GOALS: [&str; 9] = ["1", "1.5", "2", "2.5", "3", "3.3", "4", "5", "0.5"];
    let mut p = Problem::default();
    let fresh =
        |p: &mut Problem, rng: &mut Rng| random_var(p, rng, (0, 1), (4, 6), Some((2, 4)), &GOALS);
    // At most five curves, so that brute force stays quick.
    let count = rng.range(3, 4) as usize;
    let mut curves = 0;
    let bundles: Vec<Vec<VarId>> = (0..count)
        .map(|b| {
            let room = 5 - curves - (count - b - 1);
            let k = if room >= 2 && rng.range(0, 1) == 0 {
                2
            } else {
                1
            };
            curves += k;
            (0..k).map(|_| fresh(&mut p, rng)).collect()
        })
        .collect();
    let ring = count >= 3 && rng.range(0, 3) == 0;
    let cells = if ring { count } else { count - 1 };
    for c in 0..cells {
        let (bottom, top) = (&bundles[c], &bundles[(c + 1) % count]);
        let flip = if rng.range(0, 3) == 0 { -1 } else { 1 };
        let mut terms: Vec<(i64, VarId)> = bottom.iter().map(|&v| (flip, v)).collect();
        terms.extend(top.iter().map(|&v| (-flip, v)));
        row(&mut p, &terms, RowRelation::Eq, 0);
    }
    p
}

/// The star path, wherever it claims a block, returns exactly the brute-force optimum (vector
/// and tie-break); the general path agrees on a sample.
#[test]
fn star_blocks_match_brute_force() {
    let mut rng = Rng::new(0x57a2);
    let (mut claimed, mut cases) = (0, 0);
    for case in 0..700 {
        let p = random_star_problem(&mut rng);
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            cases += 1;
            let expected = brute_force_point(&p, objective).map(|(_, x)| x);
            let blocks = p.blocks();
            if blocks.len() != 1 {
                continue;
            }
            let Some(got) = star::solve(&p, &blocks[0], objective) else {
                continue;
            };
            claimed += 1;
            assert_eq!(got, expected, "case {case} {objective:?}: {p:#?}");
            if case % 5 == 0 {
                let general =
                    solve_block_general(&p, &blocks[0], settings(objective), &mut |_| {}).unwrap();
                assert_eq!(general, got, "general, case {case} {objective:?}");
            }
        }
    }
    assert!(
        claimed * 10 >= cases * 9,
        "the star path claimed only {claimed} of {cases} cases"
    );
}

/// Six paved cells in a ring, every curve at goal 3, two cells opposite each other odd: the two
/// ways round tie on the number of curves moved. The matching settles the tie exactly (the
/// brute-force point, tie-break included). Without it (a component too large for the matching)
/// the level method proves nothing; its point still meets every row, and its worst deviation is
/// the optimum's (brute force), which is what it claims.
#[test]
fn tied_parity_joins_are_matched_exactly_and_the_fallback_keeps_the_worst_deviation() {
    let mut p = Problem::default();
    let curves: Vec<VarId> = (0..6).map(|_| var(&mut p, 1, 5, Some("3"))).collect();
    for r in 0..6 {
        let (a, b) = (curves[r], curves[(r + 1) % 6]);
        let odd = i64::from(r == 0 || r == 3);
        row(&mut p, &[(1, a), (1, b)], RowRelation::Even, odd);
    }
    let block = &p.blocks()[0];
    for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
        let (best, point) = brute_force_point(&p, objective).expect("feasible");
        assert_eq!(
            parity::solve(&p, block, objective),
            Some(Some(point.clone()))
        );
        // The level method alone, as for a component beyond the matching's size.
        let settled = parity::settle_with(&p, block, objective, 0).expect("a parity block");
        assert!(!settled.proven);
        let x = settled.values.expect("feasible");
        assert!(p.is_satisfied_by(&x), "{x:?}");
        assert_eq!(vector(&p, objective, &x)[0], best[0]);
        assert_eq!(settled.worst_moved.as_ref(), Some(&best[0]));
        assert_eq!(
            solve_block(&p, block, settings(objective), &mut |_| {}).unwrap(),
            Some(point)
        );
    }
}

/// The level method past its deadline (a deadline already gone when it starts): on random
/// rings of paved cells with chords, every curve in two cells, it walks no level after the
/// first bottleneck and takes one minimum spanning forest's join of the steps left. Its point
/// meets every row, claims no proof, its worst deviation is the optimum's (brute force), and
/// the bound it states holds.
#[test]
fn the_parity_join_past_its_deadline_meets_every_row_at_the_optimums_worst_deviation() {
    let mut rng = Rng::new(23);
    let goals = ["1.5", "2", "2.5", "3", "3.4", "4.5", "5"];
    let past = Some(std::time::Instant::now());
    let mut late = 0;
    for case in 0..300 {
        let mut p = Problem::default();
        let cells = rng.range(3, 5) as usize;
        // The ring's curves: curve r between cells r and r + 1; a chord between two cells.
        let ring: Vec<VarId> = (0..cells)
            .map(|_| {
                let goal = goals[rng.range(0, goals.len() as u64 - 1) as usize];
                var(&mut p, 1, 6, Some(goal))
            })
            .collect();
        let chord = var(&mut p, 1, 6, Some(goals[rng.range(0, 6) as usize]));
        let far = 1 + rng.range(0, cells as u64 - 2) as usize;
        for r in 0..cells {
            let mut terms = vec![(1, ring[r]), (1, ring[(r + cells - 1) % cells])];
            if r == 0 || r == far {
                terms.push((1, chord));
            }
            row(&mut p, &terms, RowRelation::Even, rng.range(0, 1) as i64);
        }
        let blocks = p.blocks();
        if blocks.len() != 1 {
            continue;
        }
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let settled =
                parity::settle_until(&p, &blocks[0], objective, past).expect("a parity block");
            let Some((best, _)) = brute_force_point(&p, objective) else {
                assert!(
                    settled.values.is_none(),
                    "case {case}: a point where none is"
                );
                continue;
            };
            let x = settled.values.expect("a point");
            assert!(p.is_satisfied_by(&x), "case {case}: {x:?}");
            assert_eq!(vector(&p, objective, &x)[0], best[0], "case {case}");
            // The bound stated (the worst deviation among the curves that move) holds.
            if let Some(worst) = &settled.worst_moved {
                assert!(worst <= &best[0], "case {case}: {worst:?} {:?}", best[0]);
            }
            late += usize::from(!settled.proven);
        }
    }
    assert!(late >= 100, "the late join ran in only {late} cases");
}

/// A paved cell next to a chain of equal sides: the network relaxation (the chain alone) puts
/// the cell's sum odd; the repair moves the cell's free side, meets every row, and its bound
/// (the relaxation's worst deviation) is below the optimum's, which is below the point's.
#[test]
fn the_relaxation_repair_meets_every_row_within_its_bound() {
    let mut p = Problem::default();
    let a = var(&mut p, 1, 9, Some("3"));
    let b = var(&mut p, 1, 9, Some("2.2"));
    let c = var(&mut p, 1, 9, Some("4"));
    let d = var(&mut p, 1, 9, Some("3.4"));
    // a = b (a map cell), a + c + d even (a paved cell), c + d ≥ 4.
    row(&mut p, &[(1, a), (-1, b)], RowRelation::Eq, 0);
    row(&mut p, &[(1, a), (1, c), (1, d)], RowRelation::Even, 0);
    row(&mut p, &[(1, c), (1, d)], RowRelation::Ge, 4);
    let block = &p.blocks()[0];
    let mut repaired = 0;
    for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
        let (best, best_x) = brute_force_point(&p, objective).expect("feasible");
        let r = relax::solve(&p, block, objective, &|p, b| {
            super::direct_solution(p, b, objective)
        })
        .expect("the relaxation applies");
        assert!(p.is_satisfied_by(&r.values), "{:?}", r.values);
        assert!(r.bound <= best[0] && best[0] <= vector(&p, objective, &r.values)[0]);
        if r.exact {
            assert_eq!(r.values, best_x);
        } else {
            repaired += 1;
        }
    }
    assert!(repaired >= 1, "the repair was not exercised");
}

/// Two triangles sharing a diagonal `d`, each beside a map chain (`a = b`, `c = e`): the
/// relaxation sets every curve alone, so with random goals it often breaks a triangle's
/// inequality or parity. Whatever the relaxation settles meets every row: exact (then it is
/// brute force's point), or repaired (parity join or local repair) within its bound, never
/// presented as exact when it is not.
#[test]
fn the_relaxation_repairs_triangle_rules_within_its_bound() {
    const GOALS: [&str; 8] = ["1.5", "2", "2.5", "3", "4.2", "5", "6.5", "7"];
    let mut rng = Rng::new(7);
    let (mut repaired, mut exact) = (0, 0);
    for _ in 0..300 {
        let mut p = Problem::default();
        let v: Vec<VarId> = (0..5)
            .map(|_| random_var(&mut p, &mut rng, (1, 2), (6, 9), Some((1, 6)), &GOALS))
            .collect();
        let [a, b, c, e, d] = [v[0], v[1], v[2], v[3], v[4]];
        row(&mut p, &[(1, a), (-1, b)], RowRelation::Eq, 0);
        row(&mut p, &[(1, c), (-1, e)], RowRelation::Eq, 0);
        // Triangle (a, c, d) and triangle (b, e, d): even sums, each side ≤ the others − 2.
        for (s, t) in [(a, c), (b, e)] {
            let mut sides = [(1, s), (1, t), (1, d)];
            sides.sort_by_key(|&(_, v)| v);
            row(&mut p, &sides, RowRelation::Even, 0);
            for k in 0..3 {
                let mut terms: Vec<(i64, VarId)> = sides
                    .iter()
                    .enumerate()
                    .map(|(j, &(_, v))| (if j == k { 1 } else { -1 }, v))
                    .collect();
                terms.sort_by_key(|&(_, v)| v);
                row(&mut p, &terms, RowRelation::Le, -2);
            }
        }
        let block = &p.blocks()[0];
        for objective in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let best = brute_force_point(&p, objective);
            let Some(r) = relax::solve(&p, block, objective, &|p, b| {
                super::direct_solution(p, b, objective)
            }) else {
                continue;
            };
            let (best, best_x) = best.expect("the relaxation found a point, so one exists");
            assert!(p.is_satisfied_by(&r.values), "{:?}", r.values);
            if best[0] > Level::best(objective) {
                assert!(r.bound <= best[0], "{:?} {:?}", r.bound, best[0]);
            }
            assert!(best <= vector(&p, objective, &r.values));
            if r.exact {
                assert_eq!(r.values, best_x);
                exact += 1;
            } else {
                repaired += 1;
            }
        }
    }
    assert!(
        repaired >= 100 && exact >= 20,
        "{repaired} repaired, {exact} exact"
    );
}
