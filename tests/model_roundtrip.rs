//! A resolved model printed back to `.mesh` text resolves to the same model: the same vertices
//! and positions, curves with their ends, shapes, firmness, goals, counts and bounds, surfaces
//! with their schemes, loops, holes and pins, volumes and constraints (compared as a summary
//! of what they mean, since the printed text writes every goal as `soft G`, where the original
//! may have said `size` or `default size`). On random valid models and on every example (but
//! those where meshc adds cutting curves of its own).

#[path = "support/random_model.rs"]
mod random_model;

use meshc::model::geometry::{ArcShape, Shape};
use meshc::model::{Firmness, Model};
use meshc::source::Source;
use meshc::syntax::ast::Relation;
use proptest::prelude::*;
use std::fmt::Write;

fn resolve(text: &str) -> Model {
    let source = Source::new("m.mesh", text);
    let ast = meshc::syntax::parse(&source).unwrap_or_else(|d| panic!("{text}\n{d:#?}"));
    let (model, diagnostics) = meshc::model::resolve(&ast, &source);
    model.unwrap_or_else(|| panic!("{text}\n{diagnostics:#?}"))
}

fn point(p: &[f64; 3], three_d: bool) -> String {
    if three_d {
        format!("({:?}, {:?}, {:?})", p[0], p[1], p[2])
    } else {
        format!("({:?}, {:?})", p[0], p[1])
    }
}

/// The model as `.mesh` text.
fn print(m: &Model) -> String {
    let three_d = m.vertices.iter().any(|v| v.position[2] != 0.0)
        || m.curves
            .iter()
            .any(|c| match c.geometry.as_ref().map(|g| &g.shape) {
                Some(Shape::Arc(arc)) => arc.axis[0] != 0.0 || arc.axis[1] != 0.0,
                _ => false,
            });
    let mut t = String::new();
    if !m.size_is_automatic {
        let _ = writeln!(t, "default size {:?}", m.size);
    }
    for v in &m.vertices {
        let _ = writeln!(t, "vertex {} {}", v.name, point(&v.position, three_d));
    }
    for c in m.curves.iter().filter(|c| !c.generated) {
        let _ = write!(t, "curve {}", c.name);
        if let Some((a, b)) = c.ends {
            let _ = write!(t, " {} -> {}", m.vertex(a).name, m.vertex(b).name);
            match c.geometry.as_ref().map(|g| &g.shape) {
                Some(Shape::Arc(arc)) => {
                    let ArcShape {
                        center,
                        axis,
                        sweep,
                        ..
                    } = &**arc;
                    let full = (*sweep - std::f64::consts::TAU).abs() < 1e-12;
                    let _ = write!(
                        t,
                        " {} center {}",
                        if full { "circle" } else { "arc" },
                        point(center, three_d)
                    );
                    if three_d {
                        let _ = write!(t, " ccw normal {}", point(axis, true));
                    } else {
                        let _ = write!(t, " {}", if axis[2] > 0.0 { "ccw" } else { "cw" });
                    }
                }
                Some(Shape::Polyline { points }) => {
                    let _ = write!(t, " via");
                    for p in &points[1..points.len() - 1] {
                        let _ = write!(t, " {}", point(p, three_d));
                    }
                }
                _ => {}
            }
        }
        match (c.firmness, c.hard, c.goal) {
            (Firmness::Hard, Some(n), _) => {
                let _ = write!(t, " hard {n}");
            }
            (Firmness::Soft, _, Some(g)) => {
                let _ = write!(t, " soft {g:?}");
            }
            _ => {}
        }
        if c.even {
            t.push_str(" even");
        }
        if c.attrs.min.is_some() {
            let _ = write!(t, " min {}", c.min);
        }
        if let Some(max) = c.max {
            let _ = write!(t, " max {max}");
        }
        t.push('\n');
    }
    for s in &m.surfaces {
        let _ = write!(t, "surface {} {} {{", s.name, s.scheme.as_str());
        for (k, l) in s.loops().enumerate() {
            t.push_str(if k == 0 { " loop" } else { " hole" });
            for u in &l.uses {
                let _ = write!(
                    t,
                    " {}{}",
                    if u.reversed { "-" } else { "" },
                    m.curve(u.curve).name
                );
            }
        }
        if !s.pins.is_empty() {
            t.push_str(" corners");
            for p in &s.pins {
                let _ = write!(t, " {}", m.vertex(p.vertex).name);
            }
        }
        t.push_str(" }\n");
    }
    for v in &m.volumes {
        let _ = write!(
            t,
            "volume {}{} {{ surfaces",
            v.name,
            if v.hexable.is_some() { " hexable" } else { "" }
        );
        for s in &v.surfaces {
            let _ = write!(t, " {}", m.surface(*s).name);
        }
        t.push_str(" }\n");
    }
    for c in &m.constraints {
        t.push_str("constrain");
        for (k, &(coefficient, curve)) in c.terms.iter().enumerate() {
            let sign = match (k, coefficient < 0) {
                (0, false) => "",
                (_, true) => " -",
                (_, false) => " +",
            };
            let _ = write!(
                t,
                "{sign} {} {}",
                coefficient.unsigned_abs(),
                m.curve(curve).name
            );
        }
        let _ = match c.relation {
            Relation::Even if c.constant == 0 => writeln!(t, " even"),
            Relation::Even => writeln!(t, " - {} even", c.constant),
            Relation::Eq => writeln!(t, " = {}", c.constant),
            Relation::Le => writeln!(t, " <= {}", c.constant),
            Relation::Ge => writeln!(t, " >= {}", c.constant),
        };
    }
    t
}

/// What the model means, without positions in the text or how a goal was written.
fn summary(m: &Model) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "size {:.9}", m.size);
    for v in &m.vertices {
        let _ = writeln!(t, "vertex {} {:.9?}", v.name, v.position);
    }
    for c in &m.curves {
        let ends = c
            .ends
            .map(|(a, b)| (m.vertex(a).name.clone(), m.vertex(b).name.clone()));
        let shape = c
            .geometry
            .as_ref()
            .map(|g| format!("{:.9?} length {:.9}", g.shape, g.length));
        let _ = writeln!(
            t,
            "curve {} {ends:?} {shape:?} {:?} goal {:.9?} hard {:?} even {} min {} max {:?}",
            c.name, c.firmness, c.goal, c.hard, c.even, c.min, c.max
        );
    }
    for s in &m.surfaces {
        let loops: Vec<Vec<(String, bool)>> = s
            .loops()
            .map(|l| {
                l.uses
                    .iter()
                    .map(|u| (m.curve(u.curve).name.to_string(), u.reversed))
                    .collect()
            })
            .collect();
        let pins: Vec<&str> = s
            .pins
            .iter()
            .map(|p| m.vertex(p.vertex).name.as_str())
            .collect();
        let _ = writeln!(
            t,
            "surface {} {:?} {loops:?} pins {pins:?}",
            s.name, s.scheme
        );
    }
    for v in &m.volumes {
        let _ = writeln!(
            t,
            "volume {} {} {:?}",
            v.name,
            v.hexable.is_some(),
            v.surfaces
        );
    }
    for c in &m.constraints {
        let _ = writeln!(t, "constrain {:?} {:?} {}", c.terms, c.relation, c.constant);
    }
    t
}

fn round_trip(text: &str) {
    let model = resolve(text);
    let printed = print(&model);
    let again = resolve(&printed);
    assert_eq!(summary(&again), summary(&model), "printed as\n{printed}");
}

#[test]
fn every_example_prints_back_to_the_same_model() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut paths: Vec<_> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    let mut printed = 0;
    for path in paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "mesh"))
    {
        let text = std::fs::read_to_string(path).unwrap();
        // A hexable volume with a hole gets cutting curves from meshc, written into its
        // surfaces' loops: that model is not the text's, so it has no text to print.
        if resolve(&text).curves.iter().any(|c| c.generated) {
            continue;
        }
        round_trip(&text);
        printed += 1;
    }
    assert!(printed >= 10, "only {printed} examples printed");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_models_print_back_to_the_same_model(choices in prop::collection::vec(any::<u32>(), 1..120)) {
        let mut next = choices.iter().copied().cycle();
        let text = random_model::random_model(&mut |n| next.next().map_or(0, |c| c % n.max(1)));
        round_trip(&text);
    }
}
