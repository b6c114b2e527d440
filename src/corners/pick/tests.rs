//! [`pick`] on hand-built models: schemes, pins and the diagnostics users see. (The `.mesh`
//! fixtures under `tests/cases/corners/` run the same through the whole pipeline.)

use crate::codes::Code;
use crate::corners::{pick, CornerOptions, LayoutKind, Method, Provisional, Strategy};
use crate::diagnostic::Diagnostic;
use crate::model::{
    AttrSpans, Curve, CurveId, CurveUse, Firmness, Loop, LoopKind, Model, Pin, Surface, Vertex,
    VertexId,
};
use crate::source::Span;
use crate::syntax::ast::Scheme;
use std::f64::consts::PI;

/// A curve of the test loop: name, `hard n` or a soft goal, and `even`.
struct C(String, Option<u32>, f64, bool);

fn soft(name: &str, goal: f64) -> C {
    C(name.to_string(), None, goal, false)
}

fn hard(name: &str, n: u32) -> C {
    C(name.to_string(), Some(n), f64::from(n), false)
}

/// Spans are fake but distinct: vertex i at 1000 + 10 i, curve i at 2000 + 10 i (its `hard`
/// attribute 5 further), pin i at 3000 + 10 i, the surface name at 4000.
fn vertex_span(i: usize) -> Span {
    Span::new(1000 + 10 * i, 1003 + 10 * i)
}
fn curve_span(i: usize) -> Span {
    Span::new(2000 + 10 * i, 2003 + 10 * i)
}
fn hard_span(i: usize) -> Span {
    Span::new(2005 + 10 * i, 2008 + 10 * i)
}
fn pin_span(i: usize) -> Span {
    Span::new(3000 + 10 * i, 3001 + 10 * i)
}
const SURFACE_NAME: Span = Span::new(4000, 4005);

/// One surface whose outer loop is the counter-clockwise polygon `points`, curve i running from
/// point i to point i + 1.
fn model(points: &[(&str, [f64; 2])], curves: &[C], scheme: Scheme, pins: &[&str]) -> Model {
    let n = points.len();
    let vertices = points
        .iter()
        .enumerate()
        .map(|(i, (name, p))| Vertex {
            name: (*name).into(),
            name_span: vertex_span(i),
            span: vertex_span(i),
            position: [p[0], p[1], 0.0],
        })
        .collect();
    let curves: Vec<Curve> = curves
        .iter()
        .enumerate()
        .map(|(i, C(name, h, goal, even))| Curve {
            name: name.into(),
            name_span: curve_span(i),
            span: curve_span(i),
            ends: Some((VertexId(i), VertexId((i + 1) % n))),
            geometry: None,
            firmness: if h.is_some() {
                Firmness::Hard
            } else {
                Firmness::Soft
            },
            goal: Some(*goal),
            hard: *h,
            even: *even,
            min: h.unwrap_or(1),
            max: *h,
            attrs: AttrSpans {
                hard: h.map(|_| hard_span(i)),
                hard_value: h.map(|_| hard_span(i)),
                ..AttrSpans::default()
            },
            generated: false,
        })
        .collect();
    let uses = (0..n)
        .map(|i| {
            let prev = points[(i + n - 1) % n].1;
            let here = points[i].1;
            let next = points[(i + 1) % n].1;
            let turn = (next[1] - here[1]).atan2(next[0] - here[0])
                - (here[1] - prev[1]).atan2(here[0] - prev[0]);
            let turn = (turn + 3.0 * PI).rem_euclid(2.0 * PI) - PI;
            CurveUse {
                curve: CurveId(i),
                reversed: false,
                span: curve_span(i),
                start: VertexId(i),
                angle: PI - turn,
                angle_span: None,
                turning: 0.0,
            }
        })
        .collect();
    let pins = pins
        .iter()
        .enumerate()
        .map(|(k, name)| Pin {
            vertex: VertexId(
                points
                    .iter()
                    .position(|(v, _)| v == name)
                    .expect("pin on loop"),
            ),
            span: pin_span(k),
        })
        .collect();
    Model {
        vertices,
        curves,
        surfaces: vec![Surface {
            name: "plate".into(),
            name_span: SURFACE_NAME,
            span: Span::new(4000, 4100),
            scheme,
            scheme_span: None,
            corners_items: Vec::new(),
            outer: Loop {
                kind: LoopKind::Outer,
                uses,
                span: Span::new(4010, 4050),
            },
            holes: Vec::new(),
            pins,
            normal: [0.0, 0.0, 1.0],
            planar: true,
            volumes: Vec::new(),
        }],
        volumes: Vec::new(),
        constraints: Vec::new(),
        topology: Default::default(),
        components: Vec::new(),
        size: 1.0,
        size_is_automatic: false,
    }
}

fn figure_1(pins: &[&str]) -> Model {
    model(
        &[
            ("a", [0.0, 0.0]),
            ("p", [1.0, 0.0]),
            ("q", [2.0, 0.0]),
            ("r", [3.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            soft("b1", 1.0),
            soft("b2", 1.0),
            soft("b3", 1.0),
            soft("b4", 1.0),
            hard("right", 3),
            hard("top", 3),
            hard("left", 2),
        ],
        Scheme::Map,
        pins,
    )
}

fn square(scheme: Scheme, pins: &[&str]) -> Model {
    model(
        &[
            ("a", [0.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            soft("bottom", 4.0),
            soft("right", 2.0),
            soft("top", 4.0),
            soft("left", 2.0),
        ],
        scheme,
        pins,
    )
}

fn auto() -> CornerOptions {
    CornerOptions::default()
}

fn only(diagnostics: &[Diagnostic]) -> &Diagnostic {
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    &diagnostics[0]
}

#[test]
fn figure_1_pinned_names_both_reasons_the_pins_and_the_hard_curves() {
    let (corners, diags) = pick(&figure_1(&["a", "b", "c", "d"]), &auto());
    assert!(corners.is_none());
    let d = only(&diags);
    assert_eq!(d.code, Code::E0402);
    assert_eq!(crate::diagnostic::exit_code(&diags), 3);
    assert_eq!(
        d.message,
        "`plate` cannot be mapped with its pinned corners"
    );
    assert_eq!(d.primary.span, SURFACE_NAME);
    assert_eq!(
        d.notes,
        [
            "side `b1 b2 b3 b4` has 4 curves, so at least 4 intervals, but the opposite side `top` is hard-set to 3",
            "side `right` is hard-set to 3 but the opposite side `left` to 2",
        ]
    );
    let labels: Vec<(Span, &str)> = d
        .secondary
        .iter()
        .map(|l| (l.span, l.message.as_deref().unwrap_or("")))
        .collect();
    for k in 0..4 {
        assert!(
            labels.contains(&(pin_span(k), "pinned corner")),
            "{labels:?}"
        );
    }
    assert!(labels.contains(&(hard_span(5), "`top` hard-set to 3")));
    assert!(labels.contains(&(hard_span(4), "`right` hard-set to 3")));
    assert!(labels.contains(&(hard_span(6), "`left` hard-set to 2")));
    assert_eq!(labels.len(), 7, "soft curves get no label: {labels:?}");
    assert_eq!(
        d.help.as_deref(),
        Some(
            "hard-set `top` to 4 and `left` to 3, or hard-set `top` to 4 and `right` to 2, \
             or hard-set `top` to 4 and make `left` soft, or mesh `plate` with pave"
        )
    );
}

#[test]
fn figure_1_unpinned_finds_the_only_kind_of_choice_that_works() {
    let m = figure_1(&[]);
    let (corners, diags) = pick(&m, &auto());
    assert!(diags.is_empty(), "{diags:#?}");
    let layout = &corners.unwrap().layouts[0];
    assert_eq!(layout.method, Some(Method::Exhaustive));
    let LayoutKind::Map { corners, quality } = layout.kind else {
        panic!("{layout:?}")
    };
    // A corner has to sit on a straight vertex of the bottom (p, q or r), which the quality
    // punishes hard: it is the best the hard counts allow.
    assert!(corners.iter().any(|&c| (1..=3).contains(&c)), "{corners:?}");
    assert!(quality.corner_angle > 1e5);
    assert!(crate::corners::quality::map_feasible(
        &crate::corners::view::LoopView::of_surface(&m, &m.surfaces[0]),
        corners
    ));
}

#[test]
fn five_pins_on_a_map_are_an_input_error_at_the_fifth() {
    let m = model(
        &[
            ("a", [0.0, 0.0]),
            ("m", [2.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            soft("bw", 2.0),
            soft("be", 2.0),
            soft("right", 2.0),
            soft("top", 4.0),
            soft("left", 2.0),
        ],
        Scheme::Map,
        &["a", "m", "b", "c", "d"],
    );
    let (corners, diags) = pick(&m, &auto());
    assert!(corners.is_none());
    let d = only(&diags);
    assert_eq!(d.code, Code::E0401);
    assert_eq!(crate::diagnostic::exit_code(&diags), 1);
    assert_eq!(d.primary.span, pin_span(4));
    assert_eq!(d.message, "`plate` pins 5 corners but a map surface has 4");
}

#[test]
fn partial_pins_with_no_feasible_completion_are_infeasible() {
    let m = model(
        &[
            ("a", [0.0, 0.0]),
            ("m", [2.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("n", [2.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            hard("bw", 1),
            hard("be", 1),
            hard("right", 1),
            hard("te", 3),
            hard("tw", 3),
            hard("left", 1),
        ],
        Scheme::Map,
        &["a", "c"],
    );
    let (_, diags) = pick(&m, &auto());
    let d = only(&diags);
    assert_eq!(d.code, Code::E0402);
    assert_eq!(
        d.message,
        "no choice of corners lets `plate` be mapped with `a`, `c` pinned"
    );
    assert!(
        d.notes[0].contains("every choice of corners leaves a pair"),
        "{:?}",
        d.notes
    );
}

#[test]
fn an_odd_total_of_hard_counts_has_no_feasible_corners() {
    let m = model(
        &[
            ("a", [0.0, 0.0]),
            ("m", [3.0, 0.0]),
            ("b", [6.0, 0.0]),
            ("c", [6.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            hard("bw", 3),
            hard("be", 3),
            hard("right", 2),
            hard("top", 5),
            hard("left", 2),
        ],
        Scheme::Map,
        &[],
    );
    for strategy in [Strategy::Auto, Strategy::Heuristic, Strategy::Exhaustive] {
        let (_, diags) = pick(
            &m,
            &CornerOptions {
                strategy,
                ..Default::default()
            },
        );
        let d = only(&diags);
        assert_eq!(d.code, Code::E0403, "{strategy:?}");
        assert_eq!(d.message, "no choice of corners lets `plate` be mapped");
        assert_eq!(
            d.notes[1],
            "with corners `a`, `b`, `c`, `d`: side `bw be` is hard-set to 6 but the opposite side `top` to 5"
        );
        assert_eq!(
            d.help.as_deref(),
            // An odd total of hard counts: pave would not work either, so it is not offered.
            Some("hard-set `top` to 6, or hard-set `bw` to 2, or hard-set `be` to 2, or make `top` soft")
        );
    }
}

#[test]
fn parity_conflicts_say_which_side_is_odd_and_how_to_fix_it() {
    let m = model(
        &[
            ("a", [0.0, 0.0]),
            ("m", [2.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            hard("bw", 3),
            C("be".to_string(), None, 2.0, true),
            soft("right", 2.0),
            hard("top", 6),
            soft("left", 2.0),
        ],
        Scheme::Map,
        &["a", "b", "c", "d"],
    );
    let (_, diags) = pick(&m, &auto());
    let d = only(&diags);
    assert_eq!(
        d.notes,
        [
            "side `bw be` is always odd (hard-set 3 plus even curves, which change in steps of 2) \
          but the opposite side `top` always even (hard-set to 6)"
        ]
    );
    assert_eq!(
        d.help.as_deref(),
        Some(
            "hard-set `bw` to 4, or hard-set `top` to 7, or make `bw` soft, or mesh `plate` with pave"
        )
    );
}

#[test]
fn pins_on_a_paved_surface_warn_and_are_ignored() {
    let (corners, diags) = pick(&square(Scheme::Pave, &["a", "c"]), &auto());
    let d = only(&diags);
    assert_eq!(d.code, Code::W0401);
    assert_eq!(crate::diagnostic::exit_code(&diags), 0);
    assert_eq!(d.primary.span, pin_span(0));
    assert_eq!(corners.unwrap().layouts[0].kind, LayoutKind::Pave);
}

#[test]
fn pins_choose_among_equally_good_corners() {
    // A 4 × 2 rectangle with a vertex in the middle of the bottom: pinning it makes it a corner.
    let m = model(
        &[
            ("a", [0.0, 0.0]),
            ("m", [2.0, 0.0]),
            ("b", [4.0, 0.0]),
            ("c", [4.0, 2.0]),
            ("d", [0.0, 2.0]),
        ],
        &[
            soft("bw", 2.0),
            soft("be", 2.0),
            soft("right", 2.0),
            soft("top", 4.0),
            soft("left", 2.0),
        ],
        Scheme::Map,
        &["m"],
    );
    let (corners, diags) = pick(&m, &auto());
    assert!(diags.is_empty());
    let LayoutKind::Map { corners, .. } = corners.unwrap().layouts[0].kind else {
        panic!()
    };
    assert!(corners.contains(&1), "{corners:?}");
}

#[test]
fn provisional_schemes_are_marked() {
    let (c, d) = pick(&square(Scheme::Submap, &[]), &auto());
    assert!(d.is_empty());
    let l = &c.unwrap().layouts[0];
    assert!(matches!(l.kind, LayoutKind::Submap { .. }), "{l:?}");
    assert_eq!(l.provisional, None);

    let (c, _) = pick(&square(Scheme::Auto, &[]), &auto());
    let l = &c.unwrap().layouts[0];
    assert!(matches!(l.kind, LayoutKind::Map { .. }));
    assert_eq!(l.provisional, None);
    assert_eq!(l.auto.as_ref().unwrap().map_quality, Some(0.0));

    let tri = model(
        &[("l", [0.0, 0.0]), ("r", [6.0, 0.0]), ("x", [2.0, 4.0])],
        &[soft("base", 12.0), soft("slope", 11.0), soft("edge", 9.0)],
        Scheme::Triangle,
        &[],
    );
    let (c, _) = pick(&tri, &auto());
    let l = &c.unwrap().layouts[0];
    assert!(
        matches!(
            l.kind,
            LayoutKind::Triangle {
                corners: [0, 1, 2],
                ..
            }
        ),
        "{l:?}"
    );
    assert_eq!((l.provisional, l.method), (None, Some(Method::Exhaustive)));

    // Three vertices cannot hold four map corners: paved, silently, until node corners exist.
    let three = model(
        &[("l", [0.0, 0.0]), ("r", [6.0, 0.0]), ("x", [2.0, 4.0])],
        &[soft("base", 12.0), soft("slope", 11.0), soft("edge", 9.0)],
        Scheme::Map,
        &[],
    );
    let (c, d) = pick(&three, &auto());
    assert!(d.is_empty());
    assert_eq!(
        c.unwrap().layouts[0].provisional,
        Some(Provisional::TooFewVertices)
    );
}

#[test]
fn auto_paves_a_coarse_circle() {
    let pts: Vec<(&str, [f64; 2])> = [
        "g0", "g1", "g2", "g3", "g4", "g5", "g6", "g7", "g8", "g9", "g10", "g11",
    ]
    .iter()
    .enumerate()
    .map(|(k, &name)| {
        let t = 2.0 * PI * k as f64 / 12.0;
        (name, [3.0 * t.cos(), 3.0 * t.sin()])
    })
    .collect();
    let names = [
        "r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11",
    ];
    let curves: Vec<C> = names.iter().map(|&n| soft(n, 2.0)).collect();
    let (c, d) = pick(&model(&pts, &curves, Scheme::Auto, &[]), &auto());
    assert!(d.is_empty());
    let l = &c.unwrap().layouts[0];
    assert_eq!(l.kind, LayoutKind::Pave);
    assert!(l.auto.as_ref().unwrap().map_quality.unwrap() > super::AUTO_MAP_THRESHOLD);
}

#[test]
fn the_report_lists_corners_sides_and_quality_terms() {
    let mut m = square(Scheme::Map, &[]);
    // Walk `left` backwards to see the direction marker.
    m.surfaces[0].outer.uses[3].reversed = true;
    let (c, _) = pick(&m, &auto());
    let c = c.unwrap();
    assert_eq!(
        crate::corners::report::text(&m, &c),
        "surface plate: map (exhaustive)\n  corners  a b c d\n  side 1   a -> b: bottom\n  \
         side 2   b -> c: right\n  side 3   c -> d: top\n  side 4   d -> a: -left\n  \
         quality  0.000 = corner angle 0.000 + turn angle 0.000 + interval ratio 0.000\n"
    );
    let json = crate::corners::report::json(&m, &c);
    assert_eq!(json[0]["method"], "exhaustive");
    assert_eq!(json[0]["corners"][3]["vertex"], "d");
    assert_eq!(json[0]["sides"][3]["pieces"][0]["curve"], "left");
    assert_eq!(json[0]["sides"][3]["pieces"][0]["reversed"], true);
    assert_eq!(json[0]["quality"]["total"], 0.0);
    assert!(json[0].get("provisional").is_none());
}

#[test]
fn exhaustive_on_a_huge_loop_warns_and_uses_the_heuristic() {
    let names: Vec<String> = (0..200).map(|k| format!("v{k}")).collect();
    let pts: Vec<(&str, [f64; 2])> = names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let t = 2.0 * PI * k as f64 / 200.0;
            (n.as_str(), [t.cos(), t.sin()])
        })
        .collect();
    let curves: Vec<C> = (0..200).map(|k| soft(&format!("c{k}"), 1.0)).collect();
    let (c, d) = pick(
        &model(&pts, &curves, Scheme::Map, &[]),
        &CornerOptions {
            strategy: Strategy::Exhaustive,
            ..Default::default()
        },
    );
    assert_eq!(only(&d).code, Code::W0402);
    assert_eq!(c.unwrap().layouts[0].method, Some(Method::Heuristic));
}

/// The whole pipeline on `.mesh` text, up to corners.
fn compile(text: &str, strategy: Strategy) -> (crate::source::Source, crate::Compiled) {
    let source = crate::source::Source::new("t.mesh", text);
    let options = crate::Options {
        corners: CornerOptions {
            strategy,
            ..Default::default()
        },
        ..crate::Options::default()
    };
    let compiled = crate::compile(&source, &options, crate::Stage::Corners);
    (source, compiled)
}

fn corner_names(compiled: &crate::Compiled, surface: usize) -> Vec<String> {
    let model = compiled.model.as_ref().expect("resolved");
    let layout = &compiled.corners.as_ref().expect("corners").layouts[surface];
    let uses = &model.surfaces[surface].outer.uses;
    let positions: &[usize] = match &layout.kind {
        LayoutKind::Map { corners, .. } => corners,
        LayoutKind::Triangle { corners, .. } => corners,
        LayoutKind::Pave | LayoutKind::Submap { .. } | LayoutKind::NodeMap { .. } => &[],
    };
    positions
        .iter()
        .map(|&p| model.vertex(uses[p].start).name.to_string())
        .collect()
}

#[test]
fn from_text_the_examples_get_the_corners_the_paper_expects() {
    let read = |name: &str| {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(root.join("examples").join(name)).expect("example")
    };
    for strategy in [Strategy::Auto, Strategy::Heuristic] {
        let (_, c) = compile(&read("octagon.mesh"), strategy);
        assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
        let names = corner_names(&c, 0);
        assert!(
            names == ["p0", "p2", "p4", "p6"] || names == ["p1", "p3", "p5", "p7"],
            "{strategy:?}: {names:?}"
        );
        let (_, c) = compile(&read("long-slab.mesh"), strategy);
        assert_eq!(
            corner_names(&c, 0),
            ["b0", "b5", "t5", "t0"],
            "{strategy:?}"
        );
        let (_, c) = compile(&read("l-bracket.mesh"), strategy);
        let names = corner_names(&c, 0);
        assert!(!names.contains(&"inner".to_string()), "{names:?}");
    }
}

#[test]
fn from_text_figure_1_labels_sit_on_the_pins_and_the_hard_counts() {
    let text = "\
vertex a (0, 0)
vertex p (1, 0)
vertex q (2, 0)
vertex r (3, 0)
vertex b (4, 0)
vertex c (4, 2)
vertex d (0, 2)
curve b1 a -> p
curve b2 p -> q
curve b3 q -> r
curve b4 r -> b
curve right b -> c hard 3
curve top   c -> d hard 3
curve left  d -> a hard 2
surface plate map {
    loop b1 b2 b3 b4 right top left
    corners a b c d
}
";
    let (source, c) = compile(text, Strategy::Auto);
    assert_eq!(c.exit_code(), 3);
    let d = only(&c.diagnostics);
    let at = |span: Span| &source.text[span.range()];
    assert_eq!(at(d.primary.span), "plate");
    let labelled: Vec<(&str, &str)> = d
        .secondary
        .iter()
        .map(|l| (at(l.span), l.message.as_deref().unwrap_or("")))
        .collect();
    assert_eq!(
        labelled,
        [
            ("a", "pinned corner"),
            ("b", "pinned corner"),
            ("c", "pinned corner"),
            ("d", "pinned corner"),
            ("hard 3", "`top` hard-set to 3"),
            ("hard 3", "`right` hard-set to 3"),
            ("hard 2", "`left` hard-set to 2"),
        ]
    );
    // The pins' labels point into the `corners` line, not at the vertex declarations.
    let pins_line = text.find("corners a b c d").unwrap();
    assert!(d.secondary[..4].iter().all(|l| l.span.start() > pins_line));
}
