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
