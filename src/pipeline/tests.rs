//! The `auto` rounds of [`super::compile`] on small models: which surfaces choose again comes
//! from the causes of the interval stage's reason for no assignment
//! (`intervals::Answer::infeasible_surfaces`), never from where its diagnostic points.

use crate::corners::revisit::core;
use crate::intervals::{self, IntervalOptions, Observer};
use crate::model::SurfaceId;
use crate::source::{Source, Span};
use crate::syntax::ast::Scheme;

/// Each surface maps alone, the mix does not (the case
/// `tests/cases/solve/auto-revisits-infeasible-mix.mesh`): `lower` makes a3 = a1 = 4 and
/// `upper` makes a3 + b1 = b3 = 4, so b1 would be 0; `right` is not in the reason. `SCHEME` is
/// the scheme of `lower`.
const MIX: &str = "vertex p00 (0, 0)
vertex p20 (2, 0)
vertex p30 (3, 0)
vertex p01 (0, 1)
vertex p21 (2, 1)
vertex p31 (3, 1)
vertex p02 (0, 2)
vertex p32 (3, 2)
curve a1 p00 -> p20 hard 4
curve a2 p20 -> p21
curve a3 p21 -> p01
curve a4 p01 -> p00
curve b1 p31 -> p21
curve b2 p31 -> p32
curve b3 p32 -> p02 hard 4
curve b4 p02 -> p01
curve c1 p20 -> p30
curve c2 p30 -> p31
surface lower SCHEME { loop a1 a2 a3 a4 }
surface upper auto { loop -a3 -b1 b2 b3 b4 }
surface right auto { loop c1 c2 b1 -a2 }
";

/// The model's corners as picked, and the interval stage's answer for them.
fn first_answer(lower: &str) -> (crate::Compiled, intervals::Answer) {
    let source = Source::new("mix.mesh", MIX.replace("SCHEME", lower));
    let compiled = crate::compile(&source, &crate::Options::default(), crate::Stage::Corners);
    let (Some(model), Some(corners)) = (&compiled.model, &compiled.corners) else {
        panic!(
            "the mix resolves and gets corners: {:?}",
            compiled.diagnostics
        );
    };
    let answer = intervals::assign_answering(
        model,
        corners,
        &IntervalOptions::default(),
        &mut |_| {},
        None,
        &Observer::default(),
    );
    (compiled, answer)
}

fn names(compiled: &crate::Compiled, surfaces: &[SurfaceId]) -> Vec<String> {
    let model = compiled.model.as_ref().expect("resolved");
    surfaces
        .iter()
        .map(|&s| model.surface(s).name.to_string())
        .collect()
}

#[test]
fn the_surfaces_to_choose_again_are_those_whose_rows_are_in_the_reason() {
    let (compiled, answer) = first_answer("auto");
    assert!(answer.assignment.is_none());
    // The two maps' rows are the contradiction; `right`'s are not.
    assert_eq!(
        names(&compiled, &answer.infeasible_surfaces),
        ["lower", "upper"]
    );
    let corners = compiled.corners.as_ref().expect("picked");
    let revisit = core(corners, &answer.infeasible_surfaces);
    assert_eq!(names(&compiled, &revisit), ["lower", "upper"]);
}

#[test]
fn the_revisit_does_not_depend_on_where_the_labels_point() {
    // Statements that enclose none of the explanation's labels (as for surfaces made by a
    // tool rather than written): mapping the labels' spans back to statements found no
    // surface to choose again, and the model had no assignment. The causes still name
    // `lower`, which is paved, and the model solves (as in the snapshot of the mix).
    let source = Source::new("mix.mesh", MIX.replace("SCHEME", "auto"));
    let options = crate::Options::default();
    let mut compiled = crate::compile(&source, &options, crate::Stage::Corners);
    let model = compiled.model.as_mut().expect("resolved");
    for surface in &mut model.surfaces {
        surface.span = Span::new(0, 0);
    }
    crate::assign_intervals(&mut compiled, &options, &mut |_| {});
    assert!(compiled.assignment.is_some(), "{:?}", compiled.diagnostics);
    let corners = compiled.corners.as_ref().expect("picked");
    let schemes: Vec<Scheme> = corners.layouts.iter().map(|l| l.scheme).collect();
    assert_eq!(schemes, [Scheme::Pave, Scheme::Map, Scheme::Map]);
}

#[test]
fn a_surface_with_its_own_scheme_is_in_the_reason_but_never_chosen_again() {
    let (compiled, answer) = first_answer("map");
    assert!(answer.assignment.is_none());
    assert_eq!(
        names(&compiled, &answer.infeasible_surfaces),
        ["lower", "upper"]
    );
    let corners = compiled.corners.as_ref().expect("picked");
    assert_eq!(
        names(&compiled, &core(corners, &answer.infeasible_surfaces)),
        ["upper"]
    );
}

#[test]
fn without_a_contradiction_no_surface_is_named() {
    let source = Source::new(
        "one.mesh",
        MIX.replace("SCHEME", "auto").replace(" hard 4", ""),
    );
    let compiled = crate::compile(&source, &crate::Options::default(), crate::Stage::Corners);
    let (Some(model), Some(corners)) = (&compiled.model, &compiled.corners) else {
        panic!("resolves: {:?}", compiled.diagnostics);
    };
    let answer = intervals::assign_answering(
        model,
        corners,
        &IntervalOptions::default(),
        &mut |_| {},
        None,
        &Observer::default(),
    );
    assert!(answer.assignment.is_some());
    assert!(answer.infeasible_surfaces.is_empty());
}
