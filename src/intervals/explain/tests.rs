//! Explanations of hand-built infeasible problems: the subset, the certificate, the words; and a
//! property test on random infeasible problems (the certificate checks in integers, the subset
//! is irreducible).

use super::*;
use crate::intervals::assemble::assemble;
use crate::intervals::general::Settings;
use crate::intervals::problem::{
    Bound, Cause, Goal, Origin, Problem, Row, RowRelation, VarKind, Variable,
};
use crate::intervals::testing::{Builder, Rng};
use crate::intervals::{Backend, ObjectiveKind};
use crate::model::CurveId;
use crate::source::Span;
use crate::syntax::ast::Relation;
use num_bigint::BigInt;
use num_traits::Zero;

fn settings() -> Settings {
    Settings {
        objective: ObjectiveKind::Relative,
        backend: Backend::default(),
        // microlp's branch and bound may not end on integer-only problems: stop it.
        deadline: Some(std::time::Instant::now() + std::time::Duration::from_secs(20)),
        general_only: false,
    }
}

/// Explain the only infeasible block of a built model; returns the problem too.
fn explain_built(
    b: Builder,
) -> (
    crate::model::Model,
    crate::corners::Corners,
    Problem,
    Explanation,
) {
    let (model, corners) = b.finish();
    let problem = assemble(&model, &corners);
    let blocks = problem.blocks();
    let mut found = None;
    for block in &blocks {
        if let Some(e) = explain(&problem, block, settings()).expect("no backend failure") {
            found = Some((block.clone(), e));
            break;
        }
    }
    let (block, e) = found.expect("some block is infeasible");
    assert!(verify(&problem, &e), "{e:?}");
    let d = render::diagnostic(&model, &corners, &problem, &block, &e, &[]);
    eprintln!("{d:#?}");
    (model, corners, problem, e)
}

#[test]
fn figure_1_right_reduces_to_a_plus_b_equals_a() {
    let mut b = Builder::new();
    let [a, bb, d, c, e, f, g] = ["a", "b", "d", "c", "e", "f", "g"].map(|n| b.soft(n, 2.0));
    // upper: a b | d | c | e ; lower: c | f | a | g
    b.map("upper", &[a, bb, d, c, e], [0, 2, 3, 4]);
    b.map("lower", &[c, f, a, g], [0, 1, 2, 3]);
    let (model, corners, problem, ex) = explain_built(b);
    assert!(ex.irreducible);
    assert!(matches!(ex.certificate, Certificate::Farkas { .. }));
    // a + b = c, c = a, b ≥ 1
    assert_eq!(ex.items.len(), 3, "{:?}", ex.items);
    assert!(ex.items.contains(&Item::Lower(VarId(bb.0))));
    let blocks = problem.blocks();
    let block = blocks
        .iter()
        .find(|bl| bl.variables.contains(&VarId(a.0)))
        .unwrap();
    let d = render::diagnostic(&model, &corners, &problem, block, &ex, &[]);
    assert_eq!(d.code, crate::codes::Code::E0503);
    assert_eq!(d.message, "`b` must be 0, but needs at least 1 interval");
    assert_eq!(d.primary.span, model.curves[bb.0].name_span);
    let note = d.notes.join("\n");
    assert!(note.contains("together: a + b = a, so b = 0"), "{note}");
}

#[test]
fn hard_odd_pave_is_a_parity_certificate() {
    let mut b = Builder::new();
    let x = b.hard("x", 3);
    let y = b.hard("y", 2);
    let z = b.hard("z", 2);
    b.pave("p", &[x, y, z], &[]);
    let (model, corners, problem, ex) = explain_built(b);
    match &ex.certificate {
        Certificate::Modular { modulus, .. } => assert_eq!(*modulus, BigInt::from(2)),
        c => panic!("{c:?}"),
    }
    let block = problem.blocks().into_iter().next().unwrap();
    // x = 3 → 4 makes the boundary even; so do y = 2 → 3 and z = 2 → 3.
    let counts = hard_counts(&model, &problem, &block, &ex, settings());
    assert_eq!(
        counts,
        vec![(VarId(x.0), 4), (VarId(y.0), 3), (VarId(z.0), 3)]
    );
    let with_counts = render::diagnostic(&model, &corners, &problem, &block, &ex, &counts);
    assert_eq!(
        with_counts.help.as_deref(),
        Some("hard-set `x` to 4, or hard-set `y` to 3, or hard-set `z` to 3, or make `x` soft")
    );
    let d = render::diagnostic(&model, &corners, &problem, &block, &ex, &[]);
    assert_eq!(d.code, crate::codes::Code::E0504);
    assert!(d.message.contains("must be even"), "{}", d.message);
    assert!(
        d.help.as_deref().unwrap().contains("make `x` soft"),
        "{:?}",
        d.help
    );
}

#[test]
fn three_a_equals_three_b_plus_one_has_a_gcd_certificate() {
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    let c = b.soft("c", 2.0);
    // Bounded: microlp's branch and bound does not end on an unbounded integer-only problem.
    b.set_max(a, 20);
    b.set_max(c, 20);
    b.constrain(&[(3, a), (-3, c)], Relation::Eq, 1);
    let (_, _, _, ex) = explain_built(b);
    match &ex.certificate {
        Certificate::Modular { modulus, .. } => assert_eq!(*modulus, BigInt::from(3)),
        c => panic!("{c:?}"),
    }
    assert!(ex.items.contains(&Item::Row(0)), "{:?}", ex.items);
}

#[test]
fn unbounded_three_a_equals_three_b_plus_one_is_settled_without_a_milp_query() {
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    let c = b.soft("c", 2.0);
    let other = b.soft("other", 2.0);
    // No `max`: microlp's branch and bound alone would never end on this.
    b.constrain(&[(3, a), (-3, c)], Relation::Eq, 1);
    b.constrain(&[(1, a), (1, other)], Relation::Ge, 2);
    let (model, corners) = b.finish();
    let problem = assemble(&model, &corners);
    let block = problem
        .blocks()
        .into_iter()
        .find(|bl| bl.variables.contains(&VarId(a.0)))
        .unwrap();
    let (support, certificate) =
        lattice_contradiction(&problem, &block).expect("a gcd certificate");
    assert_eq!(support, vec![Item::Row(0)]);
    match &certificate {
        Certificate::Modular { modulus, .. } => assert_eq!(*modulus, BigInt::from(3)),
        c => panic!("{c:?}"),
    }
    // No deadline at all: the answer must not depend on one.
    let no_deadline = Settings {
        deadline: None,
        ..settings()
    };
    assert_eq!(
        crate::intervals::dispatch::feasible_point(&problem, &block, no_deadline),
        Ok(None)
    );
    let e = explain(&problem, &block, no_deadline).unwrap().unwrap();
    assert!(e.irreducible);
    assert_eq!(e.items, vec![Item::Row(0)]);
    assert!(verify(&problem, &e));
    assert!(matches!(e.certificate, Certificate::Modular { .. }));
    // A feasible block with the same shape has no lattice contradiction.
    let mut fine = Builder::new();
    let x = fine.soft("x", 2.0);
    let y = fine.soft("y", 2.0);
    fine.constrain(&[(3, x), (-3, y)], Relation::Eq, 3);
    let (model, corners) = fine.finish();
    let problem = assemble(&model, &corners);
    let block = problem.blocks().into_iter().next().unwrap();
    assert!(lattice_contradiction(&problem, &block).is_none());
}

#[test]
fn an_unbounded_range_without_a_whole_value_is_settled_without_a_milp_query() {
    // 1 ≤ 3 a − 3 b ≤ 2: a − b would lie between 1/3 and 2/3; no curve has a `max`.
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    let c = b.soft("c", 2.0);
    b.constrain(&[(3, a), (-3, c)], Relation::Ge, 1);
    b.constrain(&[(-3, a), (3, c)], Relation::Ge, -2);
    let (model, corners) = b.finish();
    let problem = assemble(&model, &corners);
    let block = problem.blocks().into_iter().next().unwrap();
    assert_eq!(
        rounding_gap(&problem, &block),
        Some(vec![Item::Row(0), Item::Row(1)])
    );
    let no_deadline = Settings {
        deadline: None,
        ..settings()
    };
    assert_eq!(
        crate::intervals::dispatch::feasible_point(&problem, &block, no_deadline),
        Ok(None)
    );
    let started = std::time::Instant::now();
    let e = explain(&problem, &block, settings()).unwrap().unwrap();
    eprintln!("explained in {:?}", started.elapsed());
    assert!(e.irreducible, "{e:?}");
    assert_eq!(e.items, vec![Item::Row(0), Item::Row(1)]);
    assert_eq!(e.certificate, Certificate::Rounding { lower: 0, upper: 1 });
    // Either row alone is feasible, and found without a deadline (microlp alone did not end on
    // `3 a − 3 b ≥ 1` with unbounded curves).
    for kept in [0usize, 1] {
        let (sub, sub_block) = subproblem(&problem, &block, &[Item::Row(kept)]);
        let point = crate::intervals::dispatch::feasible_point(&sub, &sub_block, no_deadline)
            .unwrap()
            .expect("one row alone has a point");
        assert!(sub.rows.iter().all(|r| r.holds(&point)), "{point:?}");
    }
    use crate::source::Source;
    let text = "curve a soft 4\ncurve b soft 4\nconstrain 3 a >= 3 b + 1\n";
    let out = crate::compile(
        &Source::new("t.mesh", text),
        &crate::Options::default(),
        crate::Stage::Intervals,
    );
    assert_eq!(out.exit_code(), 0, "{:#?}", out.diagnostics);
}

#[test]
fn bounds_only_integer_gap_says_so_plainly() {
    // 3a ≥ 1 and 3a ≤ 2 with a ≥ 0 free: fractional a = 1/2 fits, no integer does.
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    b.set_min(a, 0);
    b.constrain(&[(3, a)], Relation::Ge, 1);
    b.constrain(&[(3, a)], Relation::Le, 2);
    let (model, corners, problem, ex) = explain_built(b);
    assert_eq!(ex.certificate, Certificate::Rounding { lower: 0, upper: 1 });
    assert_eq!(ex.items, vec![Item::Row(0), Item::Row(1)]);
    let block = problem.blocks().into_iter().next().unwrap();
    let d = render::diagnostic(&model, &corners, &problem, &block, &ex, &[]);
    assert_eq!(d.code, crate::codes::Code::E0504);
    assert_eq!(
        d.message,
        "`a` must be a whole number, but these rules put it between 1/3 and 2/3"
    );
    assert!(
        d.notes[0].ends_with("as a whole number it would be at least 1 and at most 0"),
        "{:?}",
        d.notes
    );
}

#[test]
fn a_lattice_free_triangle_says_plainly_that_no_whole_numbers_fit() {
    // a + 3 b ≤ 2 and 3 b ≥ 2 a + 1 with a, b ≥ 0: (0, 1/2) fits, no whole point does, and no
    // two rules bound one combination from both sides.
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    let c = b.soft("c", 2.0);
    b.set_min(a, 0);
    b.set_min(c, 0);
    b.constrain(&[(1, a), (3, c)], Relation::Le, 2);
    b.constrain(&[(-2, a), (3, c)], Relation::Ge, 1);
    let (model, corners, problem, ex) = explain_built(b);
    assert_eq!(ex.certificate, Certificate::IntegerOnly);
    assert!(ex.irreducible);
    assert!(ex.items.contains(&Item::Row(0)) && ex.items.contains(&Item::Row(1)));
    let block = problem.blocks().into_iter().next().unwrap();
    let d = render::diagnostic(&model, &corners, &problem, &block, &ex, &[]);
    assert_eq!(d.code, crate::codes::Code::E0505);
}

#[test]
fn a_wrong_certificate_fails_verification() {
    let mut b = Builder::new();
    let a = b.soft("a", 2.0);
    let c = b.soft("c", 2.0);
    b.constrain(&[(1, a), (-1, c)], Relation::Eq, 1);
    b.constrain(&[(1, a), (-1, c)], Relation::Eq, 0);
    let (_, _, problem, ex) = explain_built(b);
    let Certificate::Farkas { multipliers, total } = ex.certificate.clone() else {
        panic!("{:?}", ex.certificate)
    };
    let mut bad = multipliers.clone();
    bad[0] *= 2;
    let wrong = Explanation {
        certificate: Certificate::Farkas {
            multipliers: bad,
            total,
        },
        ..ex.clone()
    };
    assert!(!verify(&problem, &wrong));
}

/// A random small problem over `n` curves (bounds 0..=6 or hard), with equalities,
/// inequalities and parity rows; returned only if infeasible.
fn random_problem(rng: &mut Rng) -> Problem {
    let n = rng.range(2, 3) as usize;
    let mut p = Problem::default();
    let origin = |cause| Origin::new(cause, vec![Span::new(0, 1)]);
    for i in 0..n {
        let curve = CurveId(i);
        let (lo, hi) = if rng.range(0, 3) == 0 {
            let h = rng.range(1, 5) as i64;
            (h, Some(h))
        } else {
            (rng.range(0, 2) as i64, Some(rng.range(3, 6) as i64))
        };
        let cause = if hi == Some(lo) {
            Cause::Hard { curve }
        } else {
            Cause::Min { curve }
        };
        p.add_variable(Variable {
            name: crate::name::Name::from(format!("x{i}")),
            kind: VarKind::Curve(curve),
            lower: Bound {
                value: lo,
                origin: origin(cause.clone()),
            },
            upper: hi.map(|h| Bound {
                value: h,
                origin: origin(if h == lo {
                    cause.clone()
                } else {
                    Cause::Max { curve }
                }),
            }),
            goal: Goal::from_f64(2.0),
        });
    }
    for r in 0..rng.range(1, 4) {
        let mut terms: Vec<(i64, VarId)> = Vec::new();
        for i in 0..n {
            if rng.range(0, 2) > 0 {
                terms.push((rng.range(0, 4) as i64 - 2, VarId(i)));
            }
        }
        let relation = match rng.range(0, 3) {
            0 => RowRelation::Eq,
            1 => RowRelation::Le,
            2 => RowRelation::Ge,
            _ => RowRelation::Even,
        };
        let constant = rng.range(0, 8) as i64 - 3;
        p.rows.push(Row::new(
            terms,
            relation,
            constant,
            origin(Cause::Constrain { index: r as usize }),
        ));
    }
    p
}

fn brute_force_feasible(p: &Problem, block: &Block, kept: &[Item]) -> bool {
    let (sub, _) = subproblem(p, block, kept);
    // Dropped bounds become the cap; for a brute force, a dropped bound widens to −20..=20.
    let ranges: Vec<(i64, i64)> = sub
        .variables
        .iter()
        .map(|v| {
            let (lo, hi) = v.range();
            (lo.max(-20), hi.min(20))
        })
        .collect();
    let mut x: Vec<i64> = ranges.iter().map(|r| r.0).collect();
    loop {
        if ranges.iter().zip(&x).all(|(r, &v)| r.0 <= v && v <= r.1)
            && sub.rows.iter().all(|r| r.holds(&x))
        {
            return true;
        }
        let mut i = 0;
        loop {
            if i == x.len() {
                return false;
            }
            x[i] += 1;
            if x[i] <= ranges[i].1 {
                break;
            }
            x[i] = ranges[i].0;
            i += 1;
        }
    }
}

#[test]

fn random_infeasible_problems_get_checked_irreducible_explanations() {
    let mut rng = Rng::new(0x5eed_e4a1);
    let mut explained = (0, 0, 0);
    let mut tried = 0;
    while explained.0 + explained.1 + explained.2 < 40 && tried < 3000 {
        tried += 1;
        let p = random_problem(&mut rng);
        let block = Block {
            variables: (0..p.variables.len()).map(VarId).collect(),
            rows: (0..p.rows.len()).collect(),
        };
        let all: Vec<Item> = (0..p.rows.len())
            .map(Item::Row)
            .chain(
                block
                    .variables
                    .iter()
                    .flat_map(|&v| [Item::Lower(v), Item::Upper(v)]),
            )
            .collect();
        if brute_force_feasible(&p, &block, &all) {
            continue;
        }
        let e = explain(&p, &block, settings())
            .expect("no backend failure")
            .expect("brute force says infeasible");
        assert!(e.irreducible);
        assert!(verify(&p, &e), "{e:?} for {p:?}");
        // The printed combination really gives the contradiction, in integers.
        let forms: Vec<LinearForm> = e.items.iter().map(|&i| linear_form(&p, i)).collect();
        match &e.certificate {
            Certificate::Farkas { multipliers, total } => {
                let (terms, constant) = combine(&forms, multipliers);
                assert!(terms.is_empty());
                assert_eq!(&constant, total);
                assert!(!total.is_zero());
                explained.0 += 1;
            }
            Certificate::Modular {
                multipliers,
                modulus,
                total,
            } => {
                let (terms, constant) = combine(&forms, multipliers);
                assert!(terms.iter().all(|(c, _)| (c % modulus).is_zero()));
                assert!(!(constant.clone() % modulus).is_zero());
                assert_eq!(&constant, total);
                explained.1 += 1;
            }
            Certificate::Rounding { lower, upper } => {
                // One combination, bounded from both sides with no whole number between.
                let (_, lo, hi) = rounding_bounds(&forms, *lower, *upper).expect("verified");
                assert!(lo > hi);
                explained.2 += 1;
            }
            Certificate::IntegerOnly => explained.2 += 1,
        }
        // Still infeasible as a whole, and dropping any one item makes the rest feasible.
        assert!(!brute_force_feasible(&p, &block, &e.items));
        for k in 0..e.items.len() {
            let mut fewer = e.items.clone();
            fewer.remove(k);
            assert!(
                brute_force_feasible(&p, &block, &fewer),
                "dropping {:?} leaves {fewer:?} infeasible in {p:?}",
                e.items[k]
            );
        }
    }
    eprintln!("farkas, modular, integer-only: {explained:?} after {tried} problems");
    assert!(explained.0 >= 15 && explained.1 >= 3, "{explained:?}");
}

/// For every infeasible fixture, through the whole pipeline: every error carries fixes, and
/// each fix, applied with the first fix of every other error of the file, makes it solve.
#[test]
fn every_help_fix_of_every_infeasible_fixture_makes_it_solve() {
    use crate::codes::Class;
    use crate::diagnostic::{apply_edits, Fix};
    use crate::source::Source;
    use crate::{compile, Options, Stage};
    // Every fixture: those in `infeasible/` must fail with infeasibility errors only; any
    // other fixture whose errors are all infeasibility (a corner-stage fixture) is held to
    // the same rule.
    fn fixtures(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("fixture directory").flatten() {
            let path = entry.path();
            if path.is_dir() {
                fixtures(&path, out);
            } else if path.extension().is_some_and(|x| x == "mesh") {
                out.push(path);
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases");
    let mut entries = Vec::new();
    fixtures(&root, &mut entries);
    entries.sort();
    let (mut checked, mut fixtures) = (0, 0);
    for path in entries {
        let name = path.display().to_string();
        // Fixtures of unreadable input (not UTF-8) have nothing to fix.
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let out = compile(
            &Source::new(name.clone(), text.clone()),
            &Options::default(),
            Stage::Intervals,
        );
        let errors: Vec<_> = out.diagnostics.iter().filter(|d| d.is_error()).collect();
        let in_infeasible = path.parent().is_some_and(|p| p.ends_with("infeasible"));
        if !in_infeasible
            && (errors.is_empty() || errors.iter().any(|d| d.code.class() != Class::Infeasible))
        {
            continue;
        }
        assert!(!errors.is_empty(), "{name} solves as written");
        for d in &errors {
            assert_eq!(d.code.class(), Class::Infeasible, "{name}: {d:#?}");
            assert!(!d.fixes.is_empty(), "{name}: no fix offered for {d:#?}");
            let words: Vec<&str> = d.fixes.iter().map(|f| f.description.as_str()).collect();
            assert_eq!(d.help.as_deref(), Some(words.join(", or ").as_str()));
        }
        fixtures += 1;
        for (e, d) in errors.iter().enumerate() {
            for fix in &d.fixes {
                // This fix, plus the first fix of every other error in the file.
                let mut chosen: Vec<&Fix> = vec![fix];
                for (o, other) in errors.iter().enumerate() {
                    if o != e {
                        chosen.push(&other.fixes[0]);
                    }
                }
                let edited = apply_edits(&text, chosen.iter().flat_map(|f| f.edits.iter()));
                let solved = compile(
                    &Source::new(name.clone(), edited.clone()),
                    &Options::default(),
                    Stage::Intervals,
                );
                assert!(
                    solved.assignment.is_some() && solved.exit_code() == 0,
                    "{name}: `{}` does not make it solve:\n{edited}\n{:#?}",
                    fix.description,
                    solved.diagnostics
                );
                checked += 1;
            }
        }
    }
    eprintln!("{checked} fixes checked on {fixtures} fixtures");
    assert!(fixtures >= 26, "only {fixtures} infeasible fixtures");
    assert!(checked >= 81, "only {checked} fixes checked");
}

/// A mapped side of many curves is named by its first ten and how many more.
#[test]
fn a_long_side_is_named_in_part() {
    use std::fmt::Write;
    // `lower`'s bottom (12 curves) equals `mid`, which `upper` makes equal to its top, hard 5.
    let mut text = String::from(
        "vertex a (0, 0)\nvertex b (12, 0)\nvertex c (12, 1)\nvertex d (0, 1)\n\
         vertex f (12, 2)\nvertex g (0, 2)\n",
    );
    for i in 1..12 {
        let _ = writeln!(text, "vertex m{i} ({i}, 0)");
    }
    let stop = |i: usize| match i {
        0 => "a".to_string(),
        12 => "b".to_string(),
        i => format!("m{i}"),
    };
    let mut bottom = Vec::new();
    for i in 0..12 {
        let _ = writeln!(text, "curve e{i} {} -> {} soft 1", stop(i), stop(i + 1));
        bottom.push(format!("e{i}"));
    }
    text += "curve r1 b -> c\ncurve mid c -> d\ncurve l1 d -> a\n\
             curve r2 c -> f\ncurve top f -> g hard 5\ncurve l2 g -> d\n";
    let _ = writeln!(
        text,
        "surface lower map {{ loop {} r1 mid l1 corners a b c d }}",
        bottom.join(" ")
    );
    text += "surface upper map { loop -mid r2 top l2 corners d c f g }\n";
    let source = crate::source::Source::new("long.mesh", text);
    let compiled = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
    let d = compiled
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("12 curves of at least 1 cannot add up to 5");
    let labels: Vec<&str> = std::iter::once(&d.primary)
        .chain(&d.secondary)
        .filter_map(|l| l.message.as_deref())
        .collect();
    assert!(
        labels.contains(&"side `e0 e1 e2 e3 e4 e5 e6 e7 e8 e9` … and 2 more"),
        "{}: {labels:#?}",
        d.message
    );
}
