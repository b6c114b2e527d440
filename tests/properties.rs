//! Property tests on random, structurally valid models (`tests/support/random_model.rs`).
//!
//! - Solving ends in an assignment that the independent checker accepts, or in infeasibility
//!   whose every infeasible block has an explanation that verifies (a certificate re-checked in
//!   exact arithmetic), or in the time limit; never in an internal error or an input error.
//! - Every writer (solve JSON, `.geo`, previews, submap layouts) handles every solved model.
//! - `meshc fmt`: the model written with random spacing, line breaks and comments formats to
//!   text that parses to the same statements (spans aside), is a fixed point of formatting, and
//!   compiles to the same diagnostics and assignment.

#[path = "support/random_model.rs"]
mod random_model;
#[path = "support/spans.rs"]
mod spans;

use meshc::codes::Class;
use meshc::intervals::{assemble, check, dispatch, explain, general};
use meshc::source::Source;
use meshc::{compile, Options, Stage};
use proptest::prelude::*;
use std::time::{Duration, Instant};

/// The model that a list of choices gives (each choice taken modulo the range asked for).
fn model_text(choices: &[u32]) -> String {
    let mut next = choices.iter().copied().cycle();
    let mut choose = |n: u32| next.next().map_or(0, |c| c % n.max(1));
    random_model::random_model(&mut choose)
}

fn choices() -> impl Strategy<Value = Vec<u32>> {
    prop::collection::vec(any::<u32>(), 1..120)
}

fn options() -> Options {
    let mut options = Options::default();
    options.intervals.time_limit = Some(Duration::from_secs(10));
    options
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn solving_ends_checked_or_explained(choices in choices()) {
        let text = model_text(&choices);
        let source = Source::new("random.mesh", text.as_str());
        let compiled = compile(&source, &options(), Stage::Intervals);
        for d in &compiled.diagnostics {
            prop_assert!(
                !matches!(d.code.class(), Class::Internal | Class::Input),
                "{}\n{:#?}", text, d
            );
        }
        let exit = compiled.exit_code().code();
        prop_assert!(matches!(exit, 0 | 3 | 4), "exit {} for\n{}", exit, text);
        let (Some(model), Some(corners)) = (&compiled.model, &compiled.corners) else {
            // No corners: an E04xx says which surface, at its name.
            prop_assert_eq!(exit, 3);
            prop_assert!(compiled.diagnostics.iter().any(|d| d.is_error() && !d.primary.span.is_empty()));
            return Ok(());
        };
        if let Some(a) = &compiled.assignment {
            let broken = check::check(model, corners, &a.intervals);
            prop_assert!(broken.is_empty(), "{}\n{:?}", text, broken);
            return Ok(());
        }
        if exit != 3 {
            return Ok(());
        }
        let problem = assemble::assemble(model, corners);
        let settings = general::Settings {
            objective: options().intervals.objective,
            backend: Default::default(),
            deadline: Some(Instant::now() + Duration::from_secs(10)),
            general_only: false,
        };
        let mut infeasible = 0;
        for block in problem.blocks() {
            if dispatch::feasible_point(&problem, &block, settings).expect("no failure").is_some() {
                continue;
            }
            infeasible += 1;
            let e = explain::explain(&problem, &block, settings)
                .expect("no failure")
                .expect("an infeasible block is explained");
            prop_assert!(explain::verify(&problem, &e), "{}\n{:?}", text, e.items);
        }
        prop_assert!(infeasible > 0, "exit 3 but every block is feasible:\n{}", text);
    }

    /// The writers that read the solution layer (the solve JSON, the `.geo` script, the
    /// previews and their qualities, the submap layouts) handle every solved random model
    /// without a panic, and a submap's layout, when it has one, tiles with rectangles whose
    /// opposite sides are equal.
    #[test]
    fn every_writer_handles_every_solved_model(choices in choices()) {
        let text = model_text(&choices);
        let source = Source::new("random.mesh", text.as_str());
        let compiled = compile(&source, &options(), Stage::Intervals);
        let (Some(model), Some(corners), Some(a)) =
            (&compiled.model, &compiled.corners, &compiled.assignment)
        else {
            return Ok(());
        };
        let json = meshc::emit::json::solved(model, corners, a, Vec::new());
        prop_assert!(serde_json::from_str::<serde_json::Value>(&json).is_ok(), "{}", text);
        let geo = meshc::emit::geo::render(model, corners, a, "random.mesh");
        prop_assert!(geo.contains("Physical"), "{}", text);
        for (surface, layout) in meshc::solution::layouts(model, corners) {
            let _ = meshc::solution::preview::surface_quality(model, (surface, layout), a);
            let Ok(l) = meshc::solution::submap::submap_layout(model, surface, layout, &a.values)
            else {
                continue;
            };
            prop_assert!(!l.patches.is_empty(), "{}", text);
            for p in &l.patches {
                let (i, j) = p.size();
                let sides: Vec<i64> = p.sides.iter().map(|s| s.intervals).collect();
                prop_assert_eq!(sides, vec![i, j, i, j], "{}", text);
            }
            let g = meshc::solution::submap::submap_geometry(model, surface, &l, &a.values);
            prop_assert!(g.is_some_and(|g| g.patches.len() == l.patches.len()), "{}", text);
        }
    }

    #[test]
    fn formatting_keeps_the_model(choices in choices(), spacing in prop::collection::vec(0u8..6, 1..64)) {
        let text = model_text(&choices);
        // The same tokens with other blanks between them: more spaces, a tab, a comment that
        // runs to the end of the line, blank lines before a statement.
        let mut gaps = spacing.iter().cycle();
        let mut messy = String::new();
        for line in text.lines() {
            if *gaps.next().unwrap() == 0 {
                messy.push('\n');
            }
            for (k, token) in line.split(' ').enumerate() {
                if k > 0 {
                    messy.push_str(match gaps.next().unwrap() {
                        0 => "  ",
                        1 => "\t",
                        2 => " # a comment\n    ",
                        _ => " ",
                    });
                }
                messy.push_str(token);
            }
            messy.push_str(if *gaps.next().unwrap() == 1 { "   # trailing\n" } else { "\n" });
        }
        let source = Source::new("random.mesh", messy.as_str());
        let formatted = meshc::syntax::format::format(&source).expect("the model parses");
        let again = Source::new("random.mesh", formatted.as_str());
        prop_assert_eq!(
            meshc::syntax::format::format(&again).expect("formatted text parses"),
            formatted.clone()
        );
        let tree = |s: &Source| spans::without_spans(&format!("{:?}", meshc::syntax::parse(s).expect("parses").statements));
        prop_assert_eq!(tree(&again), tree(&source));
        let plain = Source::new("random.mesh", text.as_str());
        prop_assert_eq!(outcome(&again), outcome(&plain));
    }
}

/// Diagnostic codes and assignment of a text (messages may name line numbers, which move).
fn outcome(source: &Source) -> (Vec<String>, Option<Vec<i64>>) {
    let compiled = compile(source, &options(), Stage::Intervals);
    let diagnostics = compiled
        .diagnostics
        .iter()
        .map(|d| d.code.to_string())
        .collect();
    (diagnostics, compiled.assignment.map(|a| a.intervals))
}

/// The generator reaches every outcome the property above distinguishes, so the property is
/// not vacuous: solved models, infeasible corners and infeasible interval rows.
#[test]
fn random_models_cover_solved_and_infeasible_outcomes() {
    let mut seen = std::collections::BTreeMap::new();
    for seed in 0u32..150 {
        let choices: Vec<u32> = (0..120u32)
            .map(|k| {
                seed.wrapping_mul(2_654_435_761)
                    .wrapping_add(k.wrapping_mul(40_503))
                    .rotate_left(k % 31)
            })
            .collect();
        let text = model_text(&choices);
        let compiled = compile(
            &Source::new("random.mesh", text.as_str()),
            &options(),
            Stage::Intervals,
        );
        let kind = match (compiled.corners.is_some(), compiled.exit_code().code()) {
            (_, 0) => "solved",
            (false, 3) => "no corners",
            (true, 3) => "no intervals",
            _ => "other",
        };
        *seen.entry(kind).or_insert(0) += 1;
    }
    for kind in ["solved", "no corners", "no intervals"] {
        assert!(seen.get(kind).is_some_and(|&n| n >= 3), "{seen:?}");
    }
}
