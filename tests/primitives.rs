//! Corner picking for the other primitives on the examples: triangle and scheme `auto`.
//!
//! The `.mesh` text of an example is rewritten (hard counts, scheme) and compiled up to corner
//! picking; the tests assert what a user relies on: the triangle rules hold for the counts the
//! chosen corners allow, and `auto` picks the scheme an engineer would.

use meshc::corners::{Layout, LayoutKind};
use meshc::source::Source;
use meshc::syntax::ast::Scheme;
use meshc::{compile, Compiled, Options, Stage};
use std::path::Path;

fn example(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    std::fs::read_to_string(&path).expect("example exists")
}

fn corners_of(text: &str) -> Compiled {
    let source = Source::new("test.mesh", text.to_string());
    compile(&source, &Options::default(), Stage::Corners)
}

fn solved(text: &str) -> Compiled {
    let source = Source::new("test.mesh", text.to_string());
    compile(&source, &Options::default(), Stage::Intervals)
}

/// Every triple of side counts up to `bound` that the triangle rules accept, for sides whose
/// curves are `hard` (Some) or free soft curves (None, at least 1).
fn rule_abiding(sides: &[Vec<Option<u32>>; 3], bound: u32) -> Vec<[u32; 3]> {
    let values = |side: &Vec<Option<u32>>| -> Vec<u32> {
        let fixed: u32 = side.iter().flatten().sum();
        let soft = side.iter().filter(|c| c.is_none()).count() as u32;
        if soft == 0 {
            vec![fixed]
        } else {
            (fixed + soft..=bound).collect()
        }
    };
    let (a, b, c) = (values(&sides[0]), values(&sides[1]), values(&sides[2]));
    let mut out = Vec::new();
    for &x in &a {
        for &y in &b {
            for &z in &c {
                if (x + y + z) % 2 == 0 && x + 2 <= y + z && y + 2 <= x + z && z + 2 <= x + y {
                    out.push([x, y, z]);
                }
            }
        }
    }
    out
}

#[test]
fn the_triangle_example_obeys_the_triangle_rules_under_every_hard_setting() {
    let base = example("triangle.mesh");
    let curves = ["base", "slope", "edge"];
    let settings = [None, Some(1), Some(2), Some(3), Some(4), Some(7), Some(10)];
    let mut feasible_runs = 0;
    for &a in &settings {
        for &b in &settings {
            for &c in &settings {
                let mut text = base.clone();
                let hard = [a, b, c];
                for (name, h) in curves.iter().zip(hard) {
                    if let Some(n) = h {
                        let from = format!("curve {name} ");
                        let line = text
                            .lines()
                            .find(|l| l.starts_with(&from))
                            .expect("curve line")
                            .to_string();
                        text = text.replace(&line, &format!("{line} hard {n}"));
                    }
                }
                let out = corners_of(&text);
                // The gusset has three vertices, so every side is one curve in loop order.
                let sides = [vec![a], vec![b], vec![c]];
                let abiding = rule_abiding(&sides, 40);
                match out.corners {
                    Some(corners) => {
                        let l: &Layout = &corners.layouts[0];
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
                        assert!(!abiding.is_empty(), "{hard:?}: corners but no valid counts");
                        // The interval stage's answer obeys the rules and the hard counts.
                        let s = solved(&text);
                        let got = s
                            .assignment
                            .unwrap_or_else(|| panic!("{hard:?}: {:?}", s.diagnostics));
                        let [x, y, z] = [0, 1, 2].map(|k| got.intervals[k] as u32);
                        assert!(abiding.contains(&[x, y, z]), "{hard:?}: {x} {y} {z}");
                        for (k, h) in hard.iter().enumerate() {
                            if let Some(n) = h {
                                assert_eq!(got.intervals[k], i64::from(*n));
                            }
                        }
                        feasible_runs += 1;
                    }
                    None => {
                        assert!(
                            abiding.is_empty(),
                            "{hard:?}: refused but {:?} works",
                            abiding[0]
                        );
                        let d = &out.diagnostics[0];
                        assert_eq!(d.code.as_str(), "E0403", "{hard:?}");
                        assert!(d.message.contains("`gusset`"), "{}", d.message);
                    }
                }
            }
        }
    }
    // Both outcomes occur (e.g. 10, 1, 1 is refused; all soft is fine).
    assert!(feasible_runs > 0 && feasible_runs < settings.len().pow(3));
}

#[test]
fn the_triangle_example_keeps_its_three_vertices() {
    let out = corners_of(&example("triangle.mesh"));
    let corners = out.corners.expect("laid out");
    let l = &corners.layouts[0];
    assert_eq!(l.scheme, Scheme::Triangle);
    assert!(l.provisional.is_none());
    assert!(matches!(
        l.kind,
        LayoutKind::Triangle {
            corners: [0, 1, 2],
            ..
        }
    ));
}

/// The example with every surface's scheme rewritten to `auto`.
fn as_auto(name: &str) -> String {
    let mut out = String::new();
    for line in example(name).lines() {
        let mut words: Vec<&str> = line.split(' ').collect();
        if words.first() == Some(&"surface") && words.len() > 2 {
            words[2] = "auto";
        }
        out.push_str(&words.join(" "));
        out.push('\n');
    }
    out
}

#[test]
fn auto_chooses_the_scheme_an_engineer_would_on_every_example() {
    let expected = [
        ("plate.mesh", Scheme::Map),
        ("long-slab.mesh", Scheme::Map),
        ("octagon.mesh", Scheme::Map),
        ("l-bracket.mesh", Scheme::Map),
        ("heat-sink.mesh", Scheme::Submap),
        ("plate-with-hole.mesh", Scheme::Pave),
    ];
    for (name, scheme) in expected {
        let text = as_auto(name);
        assert!(text.contains(" auto"), "{name} was not rewritten");
        let out = corners_of(&text);
        let corners = out
            .corners
            .unwrap_or_else(|| panic!("{name}: {:?}", out.diagnostics));
        let l = &corners.layouts[0];
        assert_eq!(l.scheme, scheme, "{name}: {:?}", l.auto);
        let why = &l.auto.as_ref().expect("auto recorded").why;
        assert!(!why.is_empty() && !why.contains('\n'), "{name}: {why:?}");
    }
}

#[test]
fn auto_says_why_in_one_line_per_surface() {
    let out = corners_of(&as_auto("heat-sink.mesh"));
    let l = &out.corners.expect("laid out").layouts[0];
    assert_eq!(
        l.auto.as_ref().map(|a| a.why.as_str()),
        Some("map sides would pass 6 reflex vertices; angles near multiples of 90 degrees: submap")
    );
    let out = corners_of(&as_auto("plate-with-hole.mesh"));
    let l = &out.corners.expect("laid out").layouts[0];
    assert_eq!(
        l.auto.as_ref().map(|a| a.why.as_str()),
        Some("map cannot have holes; submap cannot type hole 1 (ends - corners - 2 x reversals is 0, needs -4); triangle cannot have holes: pave")
    );
}

#[test]
fn the_heat_sink_vertex_types_and_directions() {
    use meshc::corners::submap::{Direction::*, VertexType::*};
    let out = corners_of(&example("heat-sink.mesh"));
    let corners = out.corners.expect("laid out");
    let l = &corners.layouts[0];
    let LayoutKind::Submap { typing } = &l.kind else {
        panic!("{l:?}")
    };
    // base_sw base_se base_ne f3_root_e f3_tip_e f3_tip_w f3_root_w f2_root_e f2_tip_e
    // f2_tip_w f2_root_w f1_root_e f1_tip_e f1_tip_w f1_root_w base_nw
    assert_eq!(
        typing.vertex_types[0],
        vec![
            End, End, End, Corner, End, End, Corner, Corner, End, End, Corner, Corner, End, End,
            Corner, End
        ]
    );
    assert!(typing.repaired.is_empty());
    assert_eq!(
        typing.directions[0],
        vec![
            PlusI, PlusJ, MinusI, PlusJ, MinusI, MinusJ, MinusI, PlusJ, MinusI, MinusJ, MinusI,
            PlusJ, MinusI, MinusJ, MinusI, MinusJ
        ]
    );
    // +i: bottom; −i: shoulder_e, f3_tip, gap_32, f2_tip, gap_21, f1_tip, shoulder_w.
    let pairs = l.equal_sums();
    assert_eq!(pairs[0].0, vec![(0, 0)]);
    assert_eq!(
        pairs[0].1,
        vec![(0, 2), (0, 4), (0, 6), (0, 8), (0, 10), (0, 12), (0, 14)]
    );
    // +j: east and the fins' east walls; −j: the fins' west walls and west.
    assert_eq!(pairs[1].0, vec![(0, 1), (0, 3), (0, 7), (0, 11)]);
    assert_eq!(pairs[1].1, vec![(0, 5), (0, 9), (0, 13), (0, 15)]);
    // The real shape is simple: no overlap warning.
    assert!(out.diagnostics.is_empty(), "{:?}", out.diagnostics);
}

#[test]
fn the_heat_sink_assignment_has_equal_opposite_sums_even_when_a_fin_is_hard_set() {
    for text in [
        example("heat-sink.mesh"),
        example("heat-sink.mesh").replace(
            "curve f2_tip     f2_tip_e -> f2_tip_w",
            "curve f2_tip     f2_tip_e -> f2_tip_w hard 7",
        ),
    ] {
        let out = solved(&text);
        let model = out.model.as_ref().expect("model");
        let got = out
            .assignment
            .as_ref()
            .unwrap_or_else(|| panic!("{:?}", out.diagnostics));
        let layout = &out.corners.as_ref().expect("corners").layouts[0];
        let uses = &model.surfaces[0].outer.uses;
        let sum = |list: &[(usize, usize)]| -> i64 {
            list.iter()
                .map(|&(_, i)| got.intervals[uses[i].curve.0])
                .sum()
        };
        for (plus, minus) in layout.equal_sums() {
            assert_eq!(sum(&plus), sum(&minus));
        }
        if text.contains("hard 7") {
            let f2_tip = model.curve_named("f2_tip").expect("curve");
            assert_eq!(got.intervals[f2_tip.0], 7);
        }
    }
}

#[test]
fn a_u_whose_notch_is_deeper_than_its_arms_is_warned_about() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases/corners/w0403-deep-notch.mesh");
    let text = std::fs::read_to_string(path).expect("fixture");
    let out = corners_of(&text);
    assert!(out.corners.is_some());
    let d: Vec<_> = out
        .diagnostics
        .iter()
        .filter(|d| d.code.as_str() == "W0403")
        .collect();
    assert_eq!(d.len(), 1, "{:?}", out.diagnostics);
    assert!(
        d[0].notes.iter().any(|n| n.contains("`d`, `f`")),
        "{:?}",
        d[0].notes
    );
    // The same U with uniform sizes is simple.
    let uniform = text.replace(" size 0.25", "");
    assert!(corners_of(&uniform).diagnostics.is_empty());
}

#[test]
fn a_square_hole_is_typed_corners_with_directions_from_its_own_tangent() {
    use meshc::corners::submap::{Direction::*, VertexType::*};
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cases/corners/submap-square-hole.mesh");
    let text = std::fs::read_to_string(path).expect("fixture");
    let out = solved(&text.replace("curve h1 p -> q", "curve h1 p -> q hard 3"));
    let layout = &out.corners.as_ref().expect("corners").layouts[0];
    let LayoutKind::Submap { typing } = &layout.kind else {
        panic!("{layout:?}")
    };
    assert_eq!(typing.vertex_types[1], vec![Corner; 4]);
    // Walked clockwise from q: -h1 runs -i, -h4 +j, -h3 +i, -h2 -j.
    assert_eq!(typing.directions[1], vec![MinusI, PlusJ, PlusI, MinusJ]);
    let model = out.model.as_ref().expect("model");
    let got = out
        .assignment
        .as_ref()
        .unwrap_or_else(|| panic!("{:?}", out.diagnostics));
    let n = |name: &str| got.intervals[model.curve_named(name).expect("curve").0];
    // +i: bottom and h3; -i: top and h1 (hard 3).
    assert_eq!(n("h1"), 3);
    assert_eq!(n("bottom") + n("h3"), n("top") + n("h1"));
    assert_eq!(n("right") + n("h4"), n("left") + n("h2"));
}
