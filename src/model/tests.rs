//! Model tests written as `.mesh` text: angles, turning, orientation, goals, components, and
//! every diagnostic's message and span.

use super::*;
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Source;
use std::f64::consts::{PI, TAU};

fn resolve_text(text: &str) -> (Option<Model>, Vec<Diagnostic>) {
    let source = Source::new("test.mesh", text);
    let ast = crate::syntax::parse(&source)
        .unwrap_or_else(|d| panic!("test text does not parse: {d:#?}"));
    resolve(&ast, &source)
}

/// The model of text that must resolve without errors (warnings allowed).
fn model(text: &str) -> Model {
    let (m, d) = resolve_text(text);
    let errors: Vec<_> = d.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "unexpected errors: {errors:#?}");
    m.expect("a model")
}

/// All diagnostics of text that must fail.
fn diagnostics(text: &str) -> Vec<Diagnostic> {
    let (m, d) = resolve_text(text);
    assert!(m.is_none() || d.iter().all(|d| !d.is_error()));
    d
}

/// The one diagnostic with `code`.
fn only(text: &str, code: Code) -> Diagnostic {
    let d = diagnostics(text);
    let found: Vec<_> = d.iter().filter(|d| d.code == code).collect();
    assert_eq!(found.len(), 1, "expected one {code}, got {d:#?}");
    found[0].clone()
}

/// The text under a span.
fn under(text: &str, span: crate::source::Span) -> &str {
    &text[span.range()]
}

fn degrees(l: &Loop) -> Vec<f64> {
    l.uses
        .iter()
        .map(|u| (u.angle.to_degrees() * 1e9).round() / 1e9)
        .collect()
}

fn starts(m: &Model, l: &Loop) -> Vec<String> {
    l.uses
        .iter()
        .map(|u| m.vertex(u.start).name.to_string())
        .collect()
}

/// Σ(π − angle) + Σ turning, which is 2π for an outer loop and −2π for a hole.
fn loop_sum(l: &Loop) -> f64 {
    l.uses.iter().map(|u| PI - u.angle + u.turning).sum()
}

const L_BRACKET: &str = "
vertex a (0, 0)
vertex b (2, 0)
vertex c (2, 1)
vertex d (1, 1)
vertex e (1, 2)
vertex f (0, 2)
curve c1 a -> b
curve c2 b -> c
curve c3 c -> d
curve c4 d -> e
curve c5 e -> f
curve c6 f -> a
surface bracket map { loop c1 c2 c3 c4 c5 c6 }
";

#[test]
fn l_bracket_has_five_right_angles_and_one_reflex() {
    let m = model(L_BRACKET);
    let s = &m.surfaces[0];
    assert_eq!(s.normal, [0.0, 0.0, 1.0]);
    assert!(s.planar);
    assert_eq!(starts(&m, &s.outer), ["a", "b", "c", "d", "e", "f"]);
    assert_eq!(degrees(&s.outer), [90.0, 90.0, 90.0, 270.0, 90.0, 90.0]);
    assert!(s.outer.uses.iter().all(|u| u.turning == 0.0 && !u.reversed));
    assert!((loop_sum(&s.outer) - TAU).abs() < 1e-12);
}

#[test]
fn clockwise_loop_is_reoriented_counter_clockwise() {
    // The bracket walked the other way round, starting with `c6` backwards.
    let text = L_BRACKET.replace("loop c1 c2 c3 c4 c5 c6", "loop -c1 c6 c5 c4 c3 c2");
    let m = model(&text);
    let l = &m.surfaces[0].outer;
    // Reversed: the first curve written stays first, now walked forwards.
    let names: Vec<_> = l
        .uses
        .iter()
        .map(|u| m.curve(u.curve).name.clone())
        .collect();
    assert_eq!(names, ["c1", "c2", "c3", "c4", "c5", "c6"]);
    assert!(l.uses.iter().all(|u| !u.reversed));
    assert_eq!(starts(&m, l), ["a", "b", "c", "d", "e", "f"]);
    assert_eq!(degrees(l), [90.0, 90.0, 90.0, 270.0, 90.0, 90.0]);
    // Spans still point at what was written.
    assert_eq!(under(&text, l.uses[0].span), "-c1");
}

#[test]
fn regular_octagon_has_135_degrees_everywhere() {
    let mut text = String::new();
    for k in 0..8 {
        let t = (k as f64) * PI / 4.0;
        text += &format!("vertex v{k} ({}, {})\n", t.cos(), t.sin());
    }
    for k in 0..8 {
        text += &format!("curve s{k} v{k} -> v{}\n", (k + 1) % 8);
    }
    text += "surface oct { loop s0 s1 s2 s3 s4 s5 s6 s7 }\n";
    let m = model(&text);
    assert_eq!(degrees(&m.surfaces[0].outer), [135.0; 8]);
}

const BOX: &str = "
vertex a (0, 0, 0)
vertex b (1, 0, 0)
vertex c (1, 1, 0)
vertex d (0, 1, 0)
vertex e (0, 0, 2)
vertex f (1, 0, 2)
vertex g (1, 1, 2)
vertex h (0, 1, 2)
curve ab a -> b
curve bc b -> c
curve cd c -> d
curve da d -> a
curve ef e -> f
curve fg f -> g
curve gh g -> h
curve he h -> e
curve ae a -> e
curve bf b -> f
curve cg c -> g
curve dh d -> h
surface bottom { loop -da -cd -bc -ab }
surface top { loop ef fg gh he }
surface front { loop ab bf ef ae }
surface right { loop bc cg fg bf }
surface back { loop cd dh gh cg }
surface left { loop da ae he dh }
volume box hexable { surfaces bottom top front right back left }
";

#[test]
fn box_faces_have_right_angles_in_their_own_planes() {
    let m = model(BOX);
    let front = &m.surfaces[m.surface_named("front").unwrap().0];
    // The front face (y = 0) is walked a → b → f → e: its normal is −y.
    let n = front.normal;
    assert!(
        (n[0]).abs() < 1e-12 && (n[1] + 1.0).abs() < 1e-12 && n[2].abs() < 1e-12,
        "{n:?}"
    );
    for s in &m.surfaces {
        assert!(s.planar, "{}", s.name);
        assert_eq!(degrees(&s.outer), [90.0; 4], "{}", s.name);
        assert!((loop_sum(&s.outer) - TAU).abs() < 1e-12);
    }
    assert_eq!(m.volumes[0].surfaces.len(), 6);
    assert!(m.surfaces.iter().all(|s| s.volumes == [VolumeId(0)]));
    // Every curve is coupled through the volume.
    assert_eq!(m.components.len(), 1);
    assert_eq!(m.components[0].curves.len(), 12);
    assert_eq!(m.components[0].surfaces.len(), 6);
}

#[test]
fn circle_loop_has_one_vertex_at_180_degrees() {
    let m = model(
        "vertex p (1, 0)\ncurve rim p -> p circle center (0, 0)\nsurface disk { loop rim }\n",
    );
    let l = &m.surfaces[0].outer;
    assert_eq!(l.uses.len(), 1);
    assert_eq!(degrees(l), [180.0]);
    assert!((l.uses[0].turning - TAU).abs() < 1e-12);
    assert!((loop_sum(l) - TAU).abs() < 1e-12);
    assert!(m.curve(CurveId(0)).is_closed());
    // A clockwise circle is walked backwards so the disk is on the left.
    let m = model(
        "vertex p (1, 0)\ncurve rim p -> p circle center (0, 0) cw\nsurface disk { loop rim }\n",
    );
    let u = &m.surfaces[0].outer.uses[0];
    assert!(u.reversed);
    assert!((u.turning - TAU).abs() < 1e-12);
}

#[test]
fn arc_turning_has_the_sign_of_its_direction() {
    // A quarter disk: two radii and a quarter arc (counter-clockwise when walked b → c).
    let text = "
vertex o (0, 0)
vertex b (1, 0)
vertex c (0, 1)
curve r1 o -> b
curve q b -> c arc center (0, 0)
curve r2 c -> o
surface quarter { loop r1 q r2 }
";
    let m = model(text);
    let l = &m.surfaces[0].outer;
    assert!((l.uses[1].turning - PI / 2.0).abs() < 1e-12);
    assert_eq!(degrees(l), [90.0, 90.0, 90.0]);
    assert!((loop_sum(l) - TAU).abs() < 1e-12);
    // Written the other way round, meshc reverses the loop and the arc still turns left.
    let m = model(&text.replace("loop r1 q r2", "loop -r2 q r1"));
    let l = &m.surfaces[0].outer;
    let q = l
        .uses
        .iter()
        .find(|u| m.curve(u.curve).name == "q")
        .unwrap();
    assert!(!q.reversed);
    assert!((q.turning - PI / 2.0).abs() < 1e-12);
    // As a hole the arc is walked clockwise: the turning is negative.
    let hole = "
vertex a (-3, -3)
vertex b2 (3, -3)
vertex c2 (3, 3)
vertex d (-3, 3)
curve s1 a -> b2
curve s2 b2 -> c2
curve s3 c2 -> d
curve s4 d -> a
vertex o (0, 0)
vertex b (1, 0)
vertex c (0, 1)
curve r1 o -> b
curve q b -> c arc center (0, 0)
curve r2 c -> o
surface plate pave { loop s1 s2 s3 s4 hole r1 q r2 }
";
    let m = model(hole);
    let h = &m.surfaces[0].holes[0];
    let q = h
        .uses
        .iter()
        .find(|u| m.curve(u.curve).name == "q")
        .unwrap();
    assert!(q.reversed);
    assert!((q.turning + PI / 2.0).abs() < 1e-12);
    // Seen from inside the plate, the hole's corners are reflex: 270° at each.
    assert_eq!(degrees(h), [270.0; 3]);
    assert!((loop_sum(h) + TAU).abs() < 1e-12);
    assert!((loop_sum(&m.surfaces[0].outer) - TAU).abs() < 1e-12);
}

#[test]
fn loop_sum_invariant_holds_for_mixed_curves() {
    // A slot: two half circles (with explicit sense) and a wiggly polyline side.
    let text = "
vertex a (0, 0)
vertex b (4, 0)
vertex c (4, 2)
vertex d (0, 2)
curve bottom a -> b via (1, -0.5) (2, 0.3) (3, -0.2)
curve right b -> c arc center (4, 1) ccw
curve top c -> d
curve left d -> a arc center (0, 1) ccw
surface slot pave { loop bottom right top left }
";
    let m = model(text);
    let l = &m.surfaces[0].outer;
    assert!((l.uses[1].turning - PI).abs() < 1e-12);
    assert!((loop_sum(l) - TAU).abs() < 1e-12, "{}", loop_sum(l));
    // Tangent-continuous joins: the half circles meet the straight top at 180°.
    assert_eq!(degrees(l)[2], 180.0);
    assert_eq!(degrees(l)[3], 180.0);
}

#[test]
fn angle_overrides_and_non_planar_warning() {
    // A quad with one vertex lifted out of the plane.
    let text = "
vertex a (0, 0, 0)
vertex b (1, 0, 0)
vertex c (1, 1, 0.5)
vertex d (0, 1, 0)
curve ab a -> b
curve bc b -> c
curve cd c -> d
curve da d -> a
surface warped { loop ab bc cd da angle c 80 }
";
    let (m, d) = resolve_text(text);
    let m = m.expect("warnings only");
    assert!(!m.surfaces[0].planar);
    let w: Vec<_> = d.iter().filter(|d| d.code == Code::W0301).collect();
    assert_eq!(w.len(), 1);
    assert_eq!(
        w[0].message,
        "surface `warped` is not planar, so its angles are estimates"
    );
    assert_eq!(under(text, w[0].primary.span), "warped");
    assert!(
        w[0].notes[0].ends_with("no `angle` at `a`, `b`, `d`"),
        "{:?}",
        w[0].notes
    );
    let c = &m.surfaces[0].outer.uses[2];
    assert!((c.angle - 80f64.to_radians()).abs() < 1e-12);
    assert_eq!(under(text, c.angle_span.unwrap()), "angle c 80");
    // With every angle given, no warning.
    let all = text.replace("angle c 80", "angle a 90 angle b 90 angle c 90 angle d 90");
    let (_, d) = resolve_text(&all);
    assert!(d.iter().all(|d| d.code != Code::W0301), "{d:#?}");
}

#[test]
fn goals_follow_hard_soft_size_default_and_automatic_rules() {
    let text = "
vertex a (0, 0)
vertex b (10, 0)
vertex c (10, 5)
vertex d (0, 5)
curve bottom a -> b hard 8 min 2 max 10
curve right b -> c soft 3.5
curve top c -> d size 2
curve left d -> a
curve slack min 0
curve knob soft 2
surface plate { loop bottom right top left }
constrain slack + knob = bottom
";
    let m = model(text);
    let c = |n: &str| m.curve(m.curve_named(n).unwrap()).clone();
    assert!(m.size_is_automatic);
    // Automatic size: the 10 × 5 box's diagonal / 20.
    let size = (125f64).sqrt() / 20.0;
    assert!((m.size - size).abs() < 1e-12);
    assert_eq!(
        (c("bottom").firmness, c("bottom").goal),
        (Firmness::Hard, Some(8.0))
    );
    assert_eq!(
        (c("bottom").min, c("bottom").max, c("bottom").hard),
        (2, Some(10), Some(8))
    );
    assert_eq!(under(text, c("bottom").attrs.hard.unwrap()), "hard 8");
    assert_eq!(
        (c("right").firmness, c("right").goal),
        (Firmness::Soft, Some(3.5))
    );
    assert_eq!(c("top").goal, Some(5.0));
    assert!((c("left").goal.unwrap() - 5.0 / size).abs() < 1e-12);
    assert_eq!(
        (c("slack").firmness, c("slack").goal, c("slack").min),
        (Firmness::Free, None, 0)
    );
    assert_eq!(c("knob").firmness, Firmness::Soft);
    // With a default size, it replaces the automatic one; goals are at least 1.
    let m = model(&format!("default size 4\n{text}"));
    assert!(!m.size_is_automatic);
    assert_eq!(m.size, 4.0);
    let left = m.curve(m.curve_named("left").unwrap());
    assert_eq!(left.goal, Some(1.25));
    let m = model(&format!("default size 100\n{text}"));
    assert_eq!(m.curve(m.curve_named("left").unwrap()).goal, Some(1.0));
    // The constraint, normalised: slack + knob − bottom = 0.
    let uc = &model(text).constraints[0];
    let ids = |n: &str| m.curve_named(n).unwrap();
    assert_eq!(
        uc.terms,
        vec![(-1, ids("bottom")), (1, ids("slack")), (1, ids("knob"))]
    );
    assert_eq!(uc.constant, 0);
}

#[test]
fn components_couple_curves_through_surfaces_and_constraints() {
    let text = "
vertex a (0, 0)
vertex b (1, 0)
vertex c (1, 1)
vertex d (0, 1)
vertex e (5, 0)
vertex f (6, 0)
vertex g (5, 1)
curve ab a -> b
curve bc b -> c
curve cd c -> d
curve da d -> a
curve ef e -> f
curve fg f -> g
curve ge g -> e
curve lonely soft 3
curve x soft 2
surface sq { loop ab bc cd da }
surface tri { loop ef fg ge }
constrain x = 2 ef
";
    let (m, d) = resolve_text(text);
    let m = m.unwrap();
    let comps: Vec<Vec<&str>> = m
        .components
        .iter()
        .map(|c| {
            c.curves
                .iter()
                .map(|&id| m.curve(id).name.as_str())
                .collect()
        })
        .collect();
    assert_eq!(
        comps,
        vec![
            vec!["ab", "bc", "cd", "da"],
            vec!["ef", "fg", "ge", "x"],
            vec!["lonely"]
        ]
    );
    assert_eq!(m.components[0].surfaces, [SurfaceId(0)]);
    assert_eq!(m.components[1].surfaces, [SurfaceId(1)]);
    assert_eq!(m.topology.node_count(), 7);
    assert_eq!(m.topology.edge_count(), 7);
    let w = d.iter().find(|d| d.code == Code::W0202).unwrap();
    assert_eq!(w.message, "curve `lonely` is not used");
    assert_eq!(under(text, w.primary.span), "lonely");
}

/// The 3 × 3 plate with a 1 × 1 hole of the cut tests (outer `a b c d`, hole `p q r s`, plane
/// coordinates placed in space by `place(x, y, height)`), made a closed hexable slab one unit
/// thick: `plate_statement` (a surface on the curves `ab`..`da`, `pq`..`sp`), a top copy and a
/// wall on every curve, each facing into the slab as the plate's loop as written does.
fn slab(place: impl Fn(f64, f64, f64) -> [f64; 3], plate: &str, plate_statement: &str) -> String {
    let points = [
        ("a", 0.0, 0.0),
        ("b", 3.0, 0.0),
        ("c", 3.0, 3.0),
        ("d", 0.0, 3.0),
        ("p", 1.0, 1.0),
        ("q", 2.0, 1.0),
        ("r", 2.0, 2.0),
        ("s", 1.0, 2.0),
    ];
    let mut t = String::from("\n");
    for (h, suffix) in [(0.0, ""), (1.0, "_t")] {
        for (n, x, y) in points {
            let [x, y, z] = place(x, y, h);
            t += &format!("vertex {n}{suffix} ({x}, {y}, {z})\n");
        }
    }
    let rings = [["a", "b", "c", "d"], ["p", "q", "r", "s"]];
    for ring in rings {
        for k in 0..4 {
            let (x, y) = (ring[k], ring[(k + 1) % 4]);
            t += &format!("curve {x}{y} {x} -> {y}\ncurve t_{x}{y} {x}_t -> {y}_t\n");
        }
        for v in ring {
            t += &format!("curve v_{v} {v} -> {v}_t\n");
        }
    }
    t += plate_statement;
    t += "\nsurface top pave { loop -t_da -t_cd -t_bc -t_ab hole t_pq t_qr t_rs t_sp }\n";
    let mut walls = Vec::new();
    for (i, ring) in rings.iter().enumerate() {
        for k in 0..4 {
            let (x, y) = (ring[k], ring[(k + 1) % 4]);
            // The plate walks the outer ring forwards and the hole backwards.
            t += &if i == 0 {
                format!("surface w_{x}{y} map {{ loop -{x}{y} v_{x} t_{x}{y} -v_{y} }}\n")
            } else {
                format!("surface w_{x}{y} map {{ loop {x}{y} v_{y} -t_{x}{y} -v_{x} }}\n")
            };
            walls.push(format!("w_{x}{y}"));
        }
    }
    t += &format!(
        "volume slab hexable {{ surfaces {plate} top {} }}\n",
        walls.join(" ")
    );
    t
}

#[test]
fn hexable_volume_cuts_holes_into_the_outer_loop() {
    let text = slab(
        |x, y, h| [x, y, h],
        "plate",
        "surface plate pave { loop ab bc cd da hole pq qr rs sp }",
    );
    let text = text.as_str();
    let m = model(text);
    let s = &m.surfaces[0];
    assert!(s.holes.is_empty());
    let cut = m.curve_named("plate_cut1").expect("a cut");
    let cc = m.curve(cut);
    assert!(cc.generated);
    assert_eq!(
        cc.ends,
        Some((m.vertex_named("a").unwrap(), m.vertex_named("p").unwrap()))
    );
    assert!((cc.geometry.as_ref().unwrap().length - 2f64.sqrt()).abs() < 1e-12);
    assert_eq!(cc.firmness, Firmness::Soft);
    assert!(cc.goal.unwrap() >= 1.0);
    let uses: Vec<(String, bool)> = s
        .outer
        .uses
        .iter()
        .map(|u| (m.curve(u.curve).name.to_string(), u.reversed))
        .collect();
    let expect = [
        ("plate_cut1", false),
        ("sp", true),
        ("rs", true),
        ("qr", true),
        ("pq", true),
        ("plate_cut1", true),
        ("ab", false),
        ("bc", false),
        ("cd", false),
        ("da", false),
    ];
    let expect: Vec<(String, bool)> = expect.iter().map(|(n, r)| (n.to_string(), *r)).collect();
    assert_eq!(uses, expect);
    // 90° at `a` split in two by the cut; the hole's reflex 270° at `p` too.
    assert_eq!(
        degrees(&s.outer),
        [45.0, 135.0, 270.0, 270.0, 270.0, 135.0, 45.0, 90.0, 90.0, 90.0]
    );
    assert!((loop_sum(&s.outer) - TAU).abs() < 1e-12);
    // The volume couples all 24 curves and both cuts (the plate's and the top's).
    assert_eq!(m.components.len(), 1);
    assert_eq!(m.components[0].curves.len(), 26);
    assert!(m.curve_named("top_cut1").is_some());
    // An angle at `a`, visited twice, is shared in proportion to the measured 45° + 45°.
    let m = model(&text.replace("hole pq", "angle a 60 hole pq"));
    let at_a: Vec<f64> = m.surfaces[0]
        .outer
        .uses
        .iter()
        .filter(|u| m.vertex(u.start).name == "a")
        .map(|u| (u.angle.to_degrees() * 1e9).round() / 1e9)
        .collect();
    assert_eq!(at_a, [30.0, 30.0]);
    // Constraints may name a cut.
    let m = model(&format!("{text}constrain plate_cut1 = 2\n"));
    let cut = m.curve_named("plate_cut1").unwrap();
    assert_eq!(m.constraints[0].terms, vec![(1, cut)]);
    assert_eq!(m.constraints[0].constant, 2);
}

#[test]
fn empty_file_warns_at_the_start() {
    let (m, d) = resolve_text("# nothing here\n");
    assert!(m.is_some());
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].code, Code::W0001);
    assert_eq!(d[0].primary.span, crate::source::Span::new(0, 0));
    assert!(d[0].help.is_some());
}

// --- diagnostics: message and span of each code ---

const SQUARE: &str = "
vertex a (0, 0)
vertex b (1, 0)
vertex c (1, 1)
vertex d (0, 1)
curve bottom a -> b
curve right b -> c
curve top c -> d
curve left d -> a
";

#[test]
fn e0201_duplicate_labels_both() {
    let text = format!("{SQUARE}vertex b (5, 5)\nsurface s {{ loop bottom right top left }}\n");
    let d = only(&text, Code::E0201);
    assert_eq!(d.message, "vertex `b` is defined twice");
    assert_eq!(d.primary.span.start(), text.rfind("vertex b").unwrap() + 7);
    assert_eq!(
        d.secondary[0].span.start(),
        text.find("vertex b").unwrap() + 7
    );
}

#[test]
fn e0202_unknown_names_are_all_reported_with_suggestions() {
    let text = format!(
        "{SQUARE}curve extra a -> zz\nsurface s {{ loop botom right top left corners a q }}\n"
    );
    let d = diagnostics(&text);
    let unknown: Vec<_> = d.iter().filter(|d| d.code == Code::E0202).collect();
    assert_eq!(unknown.len(), 3, "{d:#?}");
    assert_eq!(unknown[0].message, "unknown vertex `zz`");
    assert_eq!(under(&text, unknown[0].primary.span), "zz");
    assert_eq!(unknown[1].message, "unknown curve `botom`");
    assert_eq!(
        unknown[1].primary.message.as_deref(),
        Some("did you mean `bottom`?")
    );
    assert_eq!(
        unknown[1].help.as_deref(),
        Some("define it with `curve botom FROM -> TO`")
    );
    assert_eq!(unknown[2].message, "unknown vertex `q`");
    assert_eq!(
        unknown[2].help.as_deref(),
        Some("define it with `vertex q (x, y)`")
    );
}

#[test]
fn e0203_loop_gap_labels_the_curve_and_the_previous_end() {
    let text = format!("{SQUARE}surface s {{ loop bottom top right left }}\n");
    let d = only(&text, Code::E0203);
    assert_eq!(d.message, "loop of surface `s` does not close");
    assert_eq!(d.primary.span.start(), text.find("top right").unwrap());
    assert_eq!(under(&text, d.primary.span), "top");
    assert_eq!(
        d.primary.message.as_deref(),
        Some("`top` runs between `c` and `d`, not from `b`")
    );
    assert_eq!(under(&text, d.secondary[0].span), "bottom");
    assert_eq!(
        d.secondary[0].message.as_deref(),
        Some("ends at vertex `b`")
    );
    assert_eq!(
        d.help.as_deref(),
        Some("`right` continues from `b`: list the curves in order around the loop")
    );
    // An open chain: the closure gap is on the last curve.
    let text = format!("{SQUARE}surface s {{ loop bottom right top }}\n");
    let d = only(&text, Code::E0203);
    assert_eq!(under(&text, d.primary.span), "top");
    assert_eq!(d.primary.message.as_deref(), Some("ends at vertex `d`"));
    assert_eq!(
        d.secondary[0].message.as_deref(),
        Some("the loop starts at vertex `a`")
    );
    assert_eq!(
        d.help.as_deref(),
        Some("add `left` to the loop: it runs between `d` and `a`")
    );
    // One open curve alone: no other curve closes it.
    let text = format!("{SQUARE}surface s {{ loop bottom }}\n");
    let d = only(&text, Code::E0203);
    assert_eq!(
        d.help.as_deref(),
        Some("a loop of one curve needs a closed curve: a `circle`, or `via` points back to its start")
    );
    // The first curve written the wrong way round: the second curve meets only its start, so
    // it is walked backwards, exactly as `-right` would walk it.
    let text = format!("{SQUARE}surface s {{ loop right bottom left top }}\n");
    let inferred = model(&text);
    let forced = model(&text.replace("loop right", "loop -right"));
    let walk = |m: &Model| -> Vec<(String, bool)> {
        m.surfaces[0]
            .outer
            .uses
            .iter()
            .map(|u| (m.curve(u.curve).name.to_string(), u.reversed))
            .collect()
    };
    assert_eq!(walk(&inferred), walk(&forced));
}

#[test]
fn first_curve_runs_forward_when_both_directions_connect() {
    // A lens in the plane z = 1: both ends of `upper` meet `lower`. In 3D the normal follows
    // the loop as written, so the walking direction shows: forward (over the top from a to b,
    // back along the bottom) is clockwise seen from +z, `-upper` counter-clockwise.
    let text = "vertex a (0, 0, 1)\nvertex b (4, 0, 1)\ncurve lower a -> b\n\
                curve upper a -> b via (2, 2, 1)\n\
                surface s pave { loop upper lower }\nsurface t pave { loop -upper lower }\n";
    let m = model(text);
    assert!(
        m.surfaces[0].normal[2] < -0.99,
        "{:?}",
        m.surfaces[0].normal
    );
    assert!(m.surfaces[1].normal[2] > 0.99, "{:?}", m.surfaces[1].normal);
}

#[test]
fn e0204_curve_listed_twice() {
    let text = format!("{SQUARE}surface s pave {{ loop bottom right top left bottom }}\n");
    let d = diagnostics(&text);
    assert_eq!(d.len(), 1, "only the repeat, not a gap: {d:#?}");
    assert_eq!(d[0].code, Code::E0204);
    assert_eq!(d[0].message, "curve `bottom` is used twice in surface `s`");
    assert_eq!(d[0].primary.span.start(), text.rfind("bottom").unwrap());
    assert_eq!(
        d[0].secondary[0].span.start(),
        text.find("bottom right top").unwrap()
    );
}

/// A seam walked once each way closes as written but not without its repeats: the repeats are
/// the error (E0204 each), not a gap. A loop that closes neither way still gets its E0203.
#[test]
fn e0204_a_seam_walked_both_ways_is_not_also_a_gap() {
    let text = format!("{SQUARE}surface s pave {{ loop bottom right -right -bottom }}\n");
    // (`top` and `left` are unused: W0202 each.)
    let errors = |text: &str| -> Vec<Diagnostic> {
        diagnostics(text)
            .into_iter()
            .filter(|d| d.severity == crate::diagnostic::Severity::Error)
            .collect()
    };
    let d = errors(&text);
    let codes: Vec<Code> = d.iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::E0204, Code::E0204], "{d:#?}");
    assert_eq!(d[0].message, "curve `right` is used twice in surface `s`");
    assert_eq!(d[1].message, "curve `bottom` is used twice in surface `s`");
    let open = format!("{SQUARE}surface s pave {{ loop bottom right -right top }}\n");
    let codes: Vec<Code> = errors(&open).iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::E0204, Code::E0203]);
}

#[test]
fn e0205_hole_in_a_map_points_at_the_scheme() {
    let text = format!("default scheme map\n{SQUARE}vertex p (0.5, 0.5)\ncurve o p -> p circle center (0.5, 0.4)\nsurface s {{ loop bottom right top left hole o }}\n");
    let d = only(&text, Code::E0205);
    assert_eq!(d.message, "surface `s` has a hole, but `map` allows none");
    assert_eq!(under(&text, d.primary.span), "hole o");
    assert_eq!(under(&text, d.secondary[0].span), "map");
}

#[test]
fn e0206_geometry_less_curve_in_a_loop() {
    let text =
        format!("{SQUARE}curve ghost soft 2\nsurface s {{ loop bottom right top left ghost }}\n");
    let d = only(&text, Code::E0206);
    assert_eq!(
        d.message,
        "curve `ghost` has no geometry, so it cannot bound a surface"
    );
    assert_eq!(d.primary.span.start(), text.rfind("ghost").unwrap());
    assert_eq!(d.secondary[0].span.start(), text.find("ghost").unwrap());
}

#[test]
fn e0207_pin_and_angle_off_the_surface() {
    let text = format!("{SQUARE}vertex far (9, 9)\ncurve stick far -> a\nsurface s {{ loop bottom right top left corners a far angle far 90 }}\n");
    let d = diagnostics(&text);
    let e: Vec<_> = d.iter().filter(|d| d.code == Code::E0207).collect();
    assert_eq!(e.len(), 2, "{d:#?}");
    assert_eq!(
        e[0].message,
        "corner `far` is not on the outer loop of surface `s`"
    );
    assert_eq!(e[0].primary.span.start(), text.find("far angle").unwrap());
    assert_eq!(e[1].message, "angle vertex `far` is not on surface `s`");
}

#[test]
fn e0208_bounds_in_conflict() {
    let d = only("curve x min 5 max 3\nconstrain x >= 1\n", Code::E0208);
    assert_eq!(d.message, "curve `x` has `max 3` below its minimum 5");
    assert_eq!(d.primary.span, crate::source::Span::new(14, 19));
    assert_eq!(d.secondary[0].span, crate::source::Span::new(8, 13));
    let text = "curve x hard 3 even\nconstrain x >= 1\n";
    let d = only(text, Code::E0208);
    assert_eq!(
        d.message,
        "curve `x` is hard-set to an odd count but must be even"
    );
    assert_eq!(under(text, d.primary.span), "hard 3");
    assert_eq!(under(text, d.secondary[0].span), "even");
    let d = only("curve x hard 12 max 10\nconstrain x >= 1\n", Code::E0208);
    assert_eq!(d.message, "curve `x` is hard-set to 12, above its `max 10`");
    let d = only("curve x even min 3 max 3\nconstrain x >= 1\n", Code::E0208);
    assert_eq!(
        d.message,
        "curve `x` must be even, but no even count lies between 3 and 3"
    );
}

#[test]
fn e0209_surface_twice_in_a_volume() {
    let text = format!(
        "{SQUARE}surface s {{ loop bottom right top left }}\nvolume v {{ surfaces s s }}\n"
    );
    let d = only(&text, Code::E0209);
    assert_eq!(d.message, "surface `s` is listed twice in volume `v`");
    assert_eq!(d.primary.span.start(), text.rfind('s').unwrap());
}

#[test]
fn e0105_hard_counts_point_at_the_value() {
    for (value, problem) in [
        ("0", "`hard 0`: a curve needs at least 1 interval"),
        ("-3", "`hard -3`: a curve needs at least 1 interval"),
        ("2.5", "`hard` needs a whole number of intervals, not `2.5`"),
        (
            "2000000",
            "`hard 2000000` is more than the 1000000 intervals meshc allows on one curve",
        ),
    ] {
        let text = format!("curve x hard {value}\nconstrain x >= 1\n");
        let d = only(&text, Code::E0105);
        assert_eq!(d.message, "invalid interval count for curve `x`");
        assert_eq!(under(&text, d.primary.span), value);
        assert_eq!(d.primary.message.as_deref(), Some(problem));
        assert!(d.help.is_some());
    }
    let d = only("curve x min -1\nconstrain x >= 1\n", Code::E0105);
    assert_eq!(
        d.primary.message.as_deref(),
        Some("`min -1`: an interval count cannot be negative")
    );
}

#[test]
fn e0106_goals_must_be_positive_and_bounded() {
    for (value, problem) in [
        ("0", "`soft 0`: must be greater than 0"),
        (
            "1e30",
            "`soft 1e30` is more than the 1000000 intervals meshc allows on one curve",
        ),
        ("-2", "`soft -2`: must be greater than 0"),
    ] {
        let text = format!("curve x soft {value}\nconstrain x >= 1\n");
        let d = only(&text, Code::E0106);
        assert_eq!(under(&text, d.primary.span), value);
        assert_eq!(d.primary.message.as_deref(), Some(problem));
    }
    let text = format!("{SQUARE}curve far a -> c size 1e-9\nconstrain far >= 1\n");
    let d = only(&text, Code::E0106);
    assert_eq!(under(&text, d.primary.span), "1e-9");
    let d = only("default size 0\n", Code::E0106);
    assert_eq!(d.message, "invalid default size");
}

#[test]
fn e0107_conflicting_or_repeated_attributes() {
    let text = "curve x hard 2 soft 3\nconstrain x >= 1\n";
    let d = only(text, Code::E0107);
    assert_eq!(d.message, "curve `x` has both `hard` and `soft`");
    assert_eq!(under(text, d.primary.span), "soft 3");
    assert_eq!(under(text, d.secondary[0].span), "hard 2");
    let text = "curve x min 1 min 2\nconstrain x >= 1\n";
    let d = only(text, Code::E0107);
    assert_eq!(d.message, "`min` is given twice for curve `x`");
    assert_eq!(under(text, d.primary.span), "min 2");
}

#[test]
fn e0108_constraint_that_cancels() {
    let text = "curve x soft 2\nconstrain x + 1 = x\n";
    let d = only(text, Code::E0108);
    assert_eq!(d.message, "constraint has no curves left");
    assert_eq!(under(text, d.primary.span), "constrain x + 1 = x");
}

#[test]
fn e0109_angle_out_of_range() {
    let text = format!("{SQUARE}surface s {{ loop bottom right top left angle a 400 }}\n");
    let d = only(&text, Code::E0109);
    assert_eq!(under(&text, d.primary.span), "400");
    assert_eq!(d.message, "invalid angle at vertex `a`");
}

#[test]
fn e0301_half_circle_needs_a_sense() {
    let text = "vertex a (0, 0)\nvertex b (2, 0)\ncurve top a -> b arc center (1, 0)\ncurve base b -> a\nsurface s { loop top base }\n";
    let d = only(text, Code::E0301);
    assert_eq!(
        d.message,
        "arc `top` is exactly half a circle, so its way round is ambiguous"
    );
    assert_eq!(under(text, d.primary.span), "arc center (1, 0)");
    model(&text.replace("(1, 0)\n", "(1, 0) cw\n"));
}

#[test]
fn e0302_tilted_arc_needs_a_normal() {
    let text = "vertex a (1, 0, 0)\nvertex b (0, 0, 1)\ncurve q a -> b arc center (0, 0, 0)\nconstrain q >= 1\n";
    let d = only(text, Code::E0302);
    assert_eq!(
        d.message,
        "arc `q` is not in a plane z = const, so it needs a normal"
    );
    assert_eq!(under(text, d.primary.span), "arc center (0, 0, 0)");
    model(&text.replace("(0, 0, 0)\n", "(0, 0, 0) normal (0, -1, 0)\n"));
}

#[test]
fn e0303_arc_radii_differ() {
    let text =
        "vertex a (1, 0)\nvertex b (0, 2)\ncurve q a -> b arc center (0, 0)\nconstrain q >= 1\n";
    let d = only(text, Code::E0303);
    assert_eq!(d.message, "the ends of arc `q` are not on one circle");
    assert_eq!(under(text, d.primary.span), "(0, 0)");
    assert_eq!(
        d.primary.message.as_deref(),
        Some("`a` is 1 from this centre but `b` is 2")
    );
    assert_eq!(under(text, d.secondary[0].span), "a");
    assert_eq!(d.secondary[1].message.as_deref(), Some("radius 2"));
}

#[test]
fn e0304_degenerate_curves() {
    let text = "vertex a (1, 0)\nvertex b (1, 0)\ncurve z a -> b\nconstrain z >= 1\n";
    let d = only(text, Code::E0304);
    assert_eq!(d.message, "line `z` has zero length");
    assert_eq!(d.primary.span.start(), text.find("-> b").unwrap() + 3);
    let text = "vertex a (0, 0)\nvertex b (1, 0)\ncurve z a -> b via (2, 0)\nconstrain z >= 1\n";
    let d = only(text, Code::E0304);
    assert_eq!(d.message, "polyline `z` turns straight back on itself");
    assert_eq!(under(text, d.primary.span), "(2, 0)");
    let d = only(
        "vertex a (0, 0)\ncurve r a -> a circle center (0, 0)\nconstrain r >= 1\n",
        Code::E0304,
    );
    assert_eq!(d.message, "circle `r` has radius 0");
}

#[test]
fn e0304_coordinates_too_large_to_measure() {
    let text =
        "vertex a (-1e200, 0)\nvertex b (1e200, 1e200)\ncurve huge a -> b\nconstrain huge >= 1\n";
    let d = only(text, Code::E0304);
    assert_eq!(d.message, "curve `huge` is too large to measure");
    assert_eq!(under(text, d.primary.span), "b");
}

#[test]
fn e0305_loop_without_area() {
    let text = "vertex a (0, 0)\nvertex b (1, 0)\ncurve p a -> b\ncurve q b -> a via (0.5, 0)\nsurface flat { loop p q }\n";
    let d = only(text, Code::E0305);
    assert_eq!(d.message, "the loop of surface `flat` encloses no area");
    assert_eq!(under(text, d.primary.span), "loop p q");
}

#[test]
fn e0307_circle_must_close() {
    let text =
        "vertex a (1, 0)\nvertex b (0, 1)\ncurve c a -> b circle center (0, 0)\nconstrain c >= 1\n";
    let d = only(text, Code::E0307);
    assert_eq!(d.message, "circle `c` must start and end at one vertex");
    assert_eq!(d.primary.span.start(), text.find("-> b").unwrap() + 3);
}

#[test]
fn w0201_unused_vertex() {
    let text = format!("{SQUARE}vertex lost (7, 7)\nsurface s {{ loop bottom right top left }}\n");
    let (m, d) = resolve_text(&text);
    assert!(m.is_some());
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].code, Code::W0201);
    assert_eq!(d[0].message, "vertex `lost` is not used");
    assert_eq!(under(&text, d[0].primary.span), "lost");
}

#[test]
fn many_errors_in_one_run() {
    let text = "vertex a (0, 0)\nvertex a (1, 1)\ncurve x a -> nowhere hard 0\ncurve y soft 0\nsurface s { loop x y }\n";
    let d = diagnostics(text);
    let codes: Vec<Code> = d.iter().map(|d| d.code).collect();
    for c in [
        Code::E0201,
        Code::E0202,
        Code::E0105,
        Code::E0106,
        Code::E0206,
    ] {
        assert!(codes.contains(&c), "{c} missing from {codes:?}");
    }
}

#[test]
fn e0306_mixed_dimensions() {
    let text =
        "vertex a (0, 0, 0)\nvertex b (1, 0)\ncurve q a -> b via (0.5, 1, 0)\nconstrain q >= 1\n";
    let d = only(text, Code::E0306);
    assert_eq!(d.message, "a 2D point in a 3D model");
    assert_eq!(under(text, d.primary.span), "(1, 0)");
    assert_eq!(under(text, d.secondary[0].span), "(0, 0, 0)");
    // A normal is a direction: (x, y, z) in a 2D model is fine.
    model("vertex a (1, 0)\nvertex b (0, 1)\ncurve q a -> b arc center (0, 0) normal (0, 0, -1)\nconstrain q >= 1\n");
}

/// Random small models from a tiny vocabulary (so names often resolve and positions often
/// coincide): resolution never panics, labels stay inside the text, and a model without errors
/// is consistent.
mod properties {
    use super::*;
    use proptest::prelude::*;

    fn coord() -> impl Strategy<Value = String> {
        (-2i32..=2).prop_map(|v| v.to_string())
    }

    fn point(three: bool) -> impl Strategy<Value = String> {
        (coord(), coord(), coord()).prop_map(move |(x, y, z)| {
            if three {
                format!("({x}, {y}, {z})")
            } else {
                format!("({x}, {y})")
            }
        })
    }

    fn name(prefix: &'static str) -> impl Strategy<Value = String> {
        (0..4u8).prop_map(move |i| format!("{prefix}{i}"))
    }

    fn statement(three: bool) -> impl Strategy<Value = String> {
        let shape = prop_oneof![
            Just(String::new()),
            (
                point(three),
                prop_oneof![Just(""), Just(" ccw"), Just(" cw")]
            )
                .prop_map(|(p, s)| format!(" arc center {p}{s}")),
            point(three).prop_map(|p| format!(" circle center {p}")),
            proptest::collection::vec(point(three), 1..3)
                .prop_map(|ps| format!(" via {}", ps.join(" "))),
        ];
        let attr = prop_oneof![
            Just(""),
            Just(" hard 2"),
            Just(" soft 3.5"),
            Just(" size 0.5"),
            Just(" even"),
            Just(" min 0 max 4"),
            Just(" hard 0"),
        ];
        let refs = || {
            let reference =
                (any::<bool>(), name("c")).prop_map(
                    |(neg, n)| {
                        if neg {
                            format!("-{n}")
                        } else {
                            n
                        }
                    },
                );
            proptest::collection::vec(reference, 1..5).prop_map(|r| r.join(" "))
        };
        let scheme = prop_oneof![Just(""), Just(" map"), Just(" pave"), Just(" submap")];
        prop_oneof![
            (name("v"), point(three)).prop_map(|(n, p)| format!("vertex {n} {p}")),
            (name("c"), name("v"), name("v"), shape, attr.clone())
                .prop_map(|(c, a, b, s, t)| format!("curve {c} {a} -> {b}{s}{t}")),
            (name("c"), attr).prop_map(|(c, t)| format!("curve {c}{t}")),
            (
                name("s"),
                scheme,
                refs(),
                proptest::option::of(refs()),
                proptest::option::of(name("v"))
            )
                .prop_map(|(s, sc, l, h, pin)| {
                    let hole = h.map(|h| format!(" hole {h}")).unwrap_or_default();
                    let pin = pin
                        .map(|v| format!(" corners {v} angle {v} 90"))
                        .unwrap_or_default();
                    format!("surface {s}{sc} {{ loop {l}{hole}{pin} }}")
                }),
            (any::<bool>(), name("s"), name("s")).prop_map(|(hex, a, b)| {
                let h = if hex { " hexable" } else { "" };
                format!("volume w{h} {{ surfaces {a} {b} }}")
            }),
            (name("c"), name("c")).prop_map(|(a, b)| format!("constrain {a} + 2 {b} = 3")),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn resolution_never_panics_and_models_are_consistent(
            three in any::<bool>(),
            statements in proptest::collection::vec(statement(false), 0..14),
            statements3 in proptest::collection::vec(statement(true), 0..14),
        ) {
            let text = if three { statements3.join("\n") } else { statements.join("\n") };
            let source = Source::new("random.mesh", text.as_str());
            let Ok(ast) = crate::syntax::parse(&source) else { return Ok(()); };
            let (model, diags) = resolve(&ast, &source);
            for d in &diags {
                for l in std::iter::once(&d.primary).chain(&d.secondary) {
                    prop_assert!(l.span.end() <= text.len() && l.span.start() <= l.span.end(), "{d:?}");
                }
                prop_assert!(d.help.is_some(), "no help: {d:?}");
            }
            let errors = diags.iter().any(Diagnostic::is_error);
            prop_assert_eq!(model.is_some(), !errors);
            let Some(m) = model else { return Ok(()); };
            for c in &m.curves {
                if c.firmness != Firmness::Free {
                    prop_assert!(c.goal.is_some_and(|g| g > 0.0 && g.is_finite()), "{c:?}");
                }
            }
            for s in &m.surfaces {
                prop_assert!((geometry::norm(s.normal) - 1.0).abs() < 1e-9);
                for l in s.loops() {
                    for (i, u) in l.uses.iter().enumerate() {
                        let next = &l.uses[(i + 1) % l.uses.len()];
                        let (a, b) = m.curve(u.curve).ends.unwrap();
                        let (from, to) = if u.reversed { (b, a) } else { (a, b) };
                        prop_assert_eq!(from, u.start);
                        prop_assert_eq!(to, next.start);
                        prop_assert!(u.angle > 0.0 && u.angle < TAU && u.turning.is_finite());
                    }
                }
            }
            let mut all: Vec<CurveId> = m.components.iter().flat_map(|c| c.curves.clone()).collect();
            all.sort();
            prop_assert_eq!(all, (0..m.curves.len()).map(CurveId).collect::<Vec<_>>());
        }
    }

    /// The flat outline `polygon_text` writes: each corner, then its side's `via` point if bent.
    fn outline(corners: &[(f64, f64)], bends: &[f64]) -> Vec<(f64, f64)> {
        let n = corners.len();
        let mut points = Vec::new();
        for k in 0..n {
            let (a, b) = (corners[k], corners[(k + 1) % n]);
            points.push(a);
            if bends[k] != 0.0 {
                let (mx, my) = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
                points.push((mx - bends[k] * (b.1 - a.1), my + bends[k] * (b.0 - a.0)));
            }
        }
        points
    }

    /// Whether a closed polyline is simple: no two non-adjacent segments touch.
    fn is_simple(points: &[(f64, f64)]) -> bool {
        let n = points.len();
        let orient = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
            (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
        };
        for i in 0..n {
            for j in i + 1..n {
                if j == i + 1 || (i == 0 && j == n - 1) {
                    continue;
                }
                let (a, b) = (points[i], points[(i + 1) % n]);
                let (c, d) = (points[j], points[(j + 1) % n]);
                let crosses = orient(a, b, c) * orient(a, b, d) <= 0.0
                    && orient(c, d, a) * orient(c, d, b) <= 0.0;
                if crosses {
                    return false;
                }
            }
        }
        true
    }

    /// A random star-shaped polygon, some sides bent by a `via` point (which can make it
    /// self-intersecting: callers check [`is_simple`]), written in either direction from any
    /// curve; optionally rotated into 3D.
    fn polygon_text(
        corners: &[(f64, f64)],
        bends: &[f64],
        reverse: bool,
        first: usize,
        rotation: Option<(f64, f64)>,
    ) -> String {
        let n = corners.len();
        let place = |x: f64, y: f64| -> String {
            match rotation {
                None => format!("({x}, {y})"),
                Some((a, b)) => {
                    // Rotate about x by a, then about z by b.
                    let (y1, z1) = (y * a.cos(), y * a.sin());
                    let (x2, y2) = (x * b.cos() - y1 * b.sin(), x * b.sin() + y1 * b.cos());
                    format!("({x2}, {y2}, {z1})")
                }
            }
        };
        let mut text = String::new();
        for (k, &(x, y)) in corners.iter().enumerate() {
            text += &format!("vertex v{k} {}\n", place(x, y));
        }
        for k in 0..n {
            let (a, b) = (corners[k], corners[(k + 1) % n]);
            let bend = bends[k];
            let shape = if bend == 0.0 {
                String::new()
            } else {
                // Offset the midpoint along the side's normal by a small fraction of it.
                let (mx, my) = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
                let (nx, ny) = (-(b.1 - a.1), b.0 - a.0);
                format!(" via {}", place(mx + bend * nx, my + bend * ny))
            };
            text += &format!("curve c{k} v{k} -> v{}{shape}\n", (k + 1) % n);
        }
        let order: Vec<String> = (0..n)
            .map(|i| {
                if reverse {
                    let k = (first + n - i) % n;
                    if i == 0 {
                        format!("-c{k}")
                    } else {
                        format!("c{k}")
                    }
                } else {
                    format!("c{}", (first + i) % n)
                }
            })
            .collect();
        text += &format!("surface p {{ loop {} }}\n", order.join(" "));
        text
    }

    fn angles_by_vertex(m: &Model) -> Vec<(String, f64)> {
        let mut v: Vec<(String, f64)> = m.surfaces[0]
            .outer
            .uses
            .iter()
            .map(|u| (m.vertex(u.start).name.to_string(), u.angle))
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn simple_polygons_sum_to_one_turn_in_any_plane_and_direction(
            n in 3usize..9,
            radii in proptest::collection::vec(1.0f64..3.0, 9),
            jitter in proptest::collection::vec(-0.3f64..0.3, 9),
            bends in proptest::collection::vec(prop_oneof![Just(0.0), -0.15f64..0.15], 9),
            reverse in any::<bool>(),
            first in 0usize..9,
            a in 0.1f64..3.0,
            b in 0.0f64..6.2,
        ) {
            let corners: Vec<(f64, f64)> = (0..n)
                .map(|k| {
                    let t = (k as f64 + jitter[k]) * TAU / n as f64;
                    (radii[k] * t.cos(), radii[k] * t.sin())
                })
                .collect();
            // The property holds for simple polygons; a bend can fold a sharp corner over.
            prop_assume!(is_simple(&outline(&corners, &bends[..n])));
            let flat = model(&polygon_text(&corners, &bends, reverse, first % n, None));
            let tilted = model(&polygon_text(&corners, &bends, reverse, first % n, Some((a, b))));
            for m in [&flat, &tilted] {
                let s = &m.surfaces[0];
                prop_assert!(s.planar);
                prop_assert!((loop_sum(&s.outer) - TAU).abs() < 1e-9, "{}", loop_sum(&s.outer));
            }
            // A rigid rotation changes no angle.
            for ((va, x), (vb, y)) in angles_by_vertex(&flat).iter().zip(angles_by_vertex(&tilted)) {
                prop_assert_eq!(va, &vb);
                prop_assert!((x - y).abs() < 1e-9, "{va}: {x} vs {y}");
            }
            // Interior angles of a polygon with bent sides: (n − 2)·π minus the bends' turning.
            let s = &flat.surfaces[0];
            let total: f64 = s.outer.uses.iter().map(|u| u.angle).sum();
            let turning: f64 = s.outer.uses.iter().map(|u| u.turning).sum();
            prop_assert!((total - ((n as f64 - 2.0) * PI + turning)).abs() < 1e-9);
        }
    }
}

#[test]
fn hexable_cut_in_a_tilted_face() {
    // The plate-with-hole of the 2D test, stood up in the plane x = 0.
    let text = slab(
        |x, y, h| [h, x, y],
        "wall",
        "surface wall pave { loop ab bc cd da hole pq qr rs sp }",
    );
    let text = text.as_str();
    let m = model(text);
    let s = &m.surfaces[0];
    assert_eq!(s.normal, [1.0, 0.0, 0.0]);
    assert!(s.holes.is_empty() && s.planar);
    assert_eq!(s.outer.uses.len(), 10);
    assert!(m.curve_named("wall_cut1").is_some());
    assert_eq!(
        degrees(&s.outer),
        [45.0, 135.0, 270.0, 270.0, 270.0, 135.0, 45.0, 90.0, 90.0, 90.0]
    );
    assert!((loop_sum(&s.outer) - TAU).abs() < 1e-12);
}

/// The fixes the model's spans support edit exactly the tokens concerned, and deletions take
/// the blanks before an attribute or a whole line of its own.
#[test]
fn fixes_edit_exactly_the_tokens_they_name() {
    let text = "default scheme map\n\
vertex a (0, 0)\nvertex b (4, 0)\nvertex c (4, 2)\nvertex d (0, 2)\n\
curve bottom a -> b hard 4 even\n\
curve right b -> c  min 2   max 9\n\
curve top c -> d arc center (2, 1) ccw even\n\
curve left d -> a hard 4\n\
surface plate {\n    loop bottom right top left\n    corners a b c d\n}\n\
surface other pave { loop bottom right top left corners a b }\n\
constrain top = bottom + 2\n";
    let m = model(text);
    let edit = |f: crate::diagnostic::Fix| f.apply(text);
    let curve = |name: &str| &m.curves[m.curve_named(name).unwrap().0];
    let line_of = |t: &str, k: usize| t.lines().nth(k).unwrap().to_string();
    let bottom = curve("bottom");
    let soft = fixes::make_soft(bottom).unwrap();
    assert_eq!(soft.description, "make `bottom` soft");
    assert_eq!(line_of(&edit(soft), 5), "curve bottom a -> b soft 4 even");
    let six = fixes::set_hard(bottom, 6).unwrap();
    assert_eq!(six.description, "hard-set `bottom` to 6");
    assert_eq!(line_of(&edit(six), 5), "curve bottom a -> b hard 6 even");
    assert_eq!(
        line_of(&edit(fixes::drop_even(bottom).unwrap()), 5),
        "curve bottom a -> b hard 4"
    );
    let right = curve("right");
    assert_eq!(
        line_of(&edit(fixes::drop_min(right).unwrap()), 6),
        "curve right b -> c   max 9"
    );
    assert_eq!(
        line_of(&edit(fixes::drop_max(right).unwrap()), 6),
        "curve right b -> c  min 2"
    );
    assert_eq!(
        line_of(&edit(fixes::drop_even(curve("top")).unwrap()), 7),
        "curve top c -> d arc center (2, 1) ccw"
    );
    // The scheme came from `default scheme`: the surface gets its own keyword.
    let plate = &m.surfaces[m.surface_named("plate").unwrap().0];
    assert_eq!(
        line_of(&edit(fixes::mesh_with(plate, "pave")), 9),
        "surface plate pave {"
    );
    let unpinned = edit(fixes::unpin(plate).unwrap());
    assert_eq!(line_of(&unpinned, 10), "    loop bottom right top left");
    assert_eq!(line_of(&unpinned, 11), "}", "the whole `corners` line goes");
    // `corners` sharing a line with the loop: only the item goes.
    let other = &m.surfaces[m.surface_named("other").unwrap().0];
    assert_eq!(
        line_of(&edit(fixes::unpin(other).unwrap()), 13),
        "surface other pave { loop bottom right top left }"
    );
    let removed = fixes::remove_constraint(&m, &m.constraints[0]);
    assert_eq!(removed.description, "remove `constrain top = bottom + 2`");
    assert!(edit(removed).ends_with("corners a b }\n"));
    // `hexable` goes with the blank before it.
    let m = model(BOX);
    let dropped = fixes::drop_hexable(&m.volumes[0]).unwrap().apply(BOX);
    assert_eq!(
        dropped.lines().last().unwrap(),
        "volume box { surfaces bottom top front right back left }"
    );
}

/// The box of `BOX` without its top face.
fn open_box() -> String {
    BOX.replace("surface top { loop ef fg gh he }\n", "")
        .replace("surfaces bottom top front", "surfaces bottom front")
}

#[test]
fn e0210_an_open_hexable_shell_names_its_open_curves() {
    let text = open_box();
    let d = only(&text, Code::E0210);
    assert_eq!(
        d.message,
        "the surfaces of hexable volume `box` do not close"
    );
    assert_eq!(under(&text, d.primary.span), "box");
    assert_eq!(d.primary.message.as_deref(), Some("open along 4 curves"));
    let labels: Vec<(&str, &str)> = d
        .secondary
        .iter()
        .map(|l| (under(&text, l.span), l.message.as_deref().unwrap()))
        .collect();
    assert_eq!(
        labels,
        [
            ("ef", "`ef` lies only on `front`"),
            ("fg", "`fg` lies only on `right`"),
            ("gh", "`gh` lies only on `back`"),
            ("he", "`he` lies only on `left`"),
        ]
    );
    // Each label is in the loop of the surface it names.
    let front = text.find("surface front").unwrap();
    assert!(d.secondary[0].span.start() > front);
    assert_eq!(d.notes[1], "open curves: `ef`, `fg`, `gh` and `he`");
    assert!(d.help.as_deref().unwrap().contains("drop `hexable`"));
}

#[test]
fn w0203_a_plain_volume_may_be_open() {
    let text = open_box().replace("volume box hexable", "volume box");
    let (m, d) = resolve_text(&text);
    assert!(m.is_some());
    let w: Vec<_> = d.iter().filter(|d| d.code == Code::W0203).collect();
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].message, "the surfaces of volume `box` do not close");
    assert!(!w[0].is_error());
    let shell = shell::analyze(m.as_ref().unwrap(), VolumeId(0));
    assert!(!shell.closed() && shell.oriented());
    assert_eq!(shell.open.len(), 4);
}

#[test]
fn e0211_a_flipped_face_is_named_and_its_fix_turns_it_round() {
    let text = BOX.replace("loop -da -cd -bc -ab", "loop ab bc cd da");
    let d = only(&text, Code::E0211);
    assert_eq!(
        d.message,
        "surface `bottom` faces the other way from the rest of hexable volume `box`"
    );
    assert_eq!(under(&text, d.primary.span), "ab");
    assert_eq!(
        d.primary.message.as_deref(),
        Some("`bottom` walks `ab` from `a` to `b`")
    );
    assert_eq!(d.secondary[0].message.as_deref(), Some("so does `front`"));
    assert_eq!(
        d.help.as_deref(),
        Some("write the loop of `bottom` the other way round: `loop -da -cd -bc -ab`")
    );
    let fixed = d.fixes[0].apply(&text);
    assert!(fixed.contains("surface bottom { loop -da -cd -bc -ab }"));
    let (m, after) = resolve_text(&fixed);
    assert!(m.is_some() && after.is_empty(), "{after:#?}");
    // Every face turned inwards is one orientation too.
    let inwards = [
        ("-da -cd -bc -ab", "ab bc cd da"),
        ("ef fg gh he", "-he -gh -fg -ef"),
        ("ab bf ef ae", "ae ef -bf -ab"),
        ("bc cg fg bf", "bf fg -cg -bc"),
        ("cd dh gh cg", "cg gh -dh -cd"),
        ("da ae he dh", "dh he -ae -da"),
    ]
    .iter()
    .fold(fixed.clone(), |t, (from, to)| {
        t.replace(&format!("loop {from} }}"), &format!("loop {to} }}"))
    });
    assert!(inwards.contains("surface top { loop -he -gh -fg -ef }"));
    let (m, after) = resolve_text(&inwards);
    assert!(m.is_some() && after.is_empty(), "{after:#?}");
}

#[test]
fn e0210_three_surfaces_on_a_curve_and_two_shells() {
    // A fin along `ab`: a third surface on it.
    let fin = BOX.to_string()
        + "vertex x (0.5, -1, 0)\ncurve bx b -> x\ncurve xa x -> a\n\
           surface fin { loop ab bx xa }\n";
    let text = fin.replace("right back left }", "right back left fin }");
    let d = diagnostics(&text);
    let crowded = d
        .iter()
        .find(|d| d.message.starts_with("curve `ab`"))
        .expect("the crowded curve");
    assert_eq!(crowded.code, Code::E0210);
    assert_eq!(
        crowded.message,
        "curve `ab` lies on 3 surfaces of hexable volume `box`"
    );
    assert_eq!(crowded.secondary.len(), 3);
    // The box and a tetrahedron beside it listed as one volume: two shells.
    let text = BOX.replace(
        "right back left }",
        "right back left t_base t_y0 t_x0 t_slant }",
    ) + TETRAHEDRON.split("volume").next().unwrap();
    let d = only(&text, Code::E0210);
    assert_eq!(
        d.message,
        "the surfaces of hexable volume `box` form 2 separate shells"
    );
    let shells: Vec<&str> = d
        .secondary
        .iter()
        .map(|l| l.message.as_deref().unwrap())
        .collect();
    assert_eq!(
        shells,
        [
            "one shell: `bottom`, `top`, `front`, `right`, `back` and `left`",
            "one shell: `t_base`, `t_y0`, `t_x0` and `t_slant`"
        ]
    );
}

/// A tetrahedron of four triangles, every face facing out.
const TETRAHEDRON: &str = "
vertex t0 (10, 0, 0)
vertex t1 (11, 0, 0)
vertex t2 (10, 1, 0)
vertex t3 (10, 0, 1)
curve e01 t0 -> t1
curve e02 t0 -> t2
curve e03 t0 -> t3
curve e12 t1 -> t2
curve e13 t1 -> t3
curve e23 t2 -> t3
surface t_base triangle { loop e02 -e12 -e01 }
surface t_y0 triangle { loop e01 e13 -e03 }
surface t_x0 triangle { loop e03 -e23 -e02 }
surface t_slant triangle { loop e12 e23 -e13 }
volume tet hexable { surfaces t_base t_y0 t_x0 t_slant }
";

#[test]
fn a_closed_tetrahedron_is_one_oriented_shell() {
    let m = model(TETRAHEDRON);
    let shell = shell::analyze(&m, VolumeId(0));
    assert!(shell.closed() && shell.oriented());
    assert_eq!(shell.pieces.len(), 1);
    assert_eq!(shell.agrees, [true; 4]);
    assert!(shell.not_disks.is_empty() && shell.cuts.is_empty());
}

#[test]
fn e0212_a_hole_touching_the_outer_loop_is_not_a_disk() {
    let text = "
vertex a (0, 0)
vertex b (3, 0)
vertex c (3, 3)
vertex d (0, 3)
vertex p (2, 1)
vertex s (1, 2)
curve ab a -> b
curve bc b -> c
curve cd c -> d
curve da d -> a
curve ap a -> p
curve ps p -> s
curve sa s -> a
surface plate pave { loop ab bc cd da hole ap ps sa }
volume v hexable { surfaces plate }
";
    let d = only(text, Code::E0212);
    assert_eq!(
        d.message,
        "surface `plate` of hexable volume `v` is not a disk"
    );
    assert_eq!(
        d.primary.message.as_deref(),
        Some("its boundary comes back to `a` here")
    );
    assert_eq!(
        d.secondary[0].message.as_deref(),
        Some("and passes `a` here")
    );
    // Without `hexable` nothing is cut and nothing is reported about disks.
    let (m, d) = resolve_text(&text.replace(" hexable", ""));
    let m = m.expect("a plain volume resolves");
    assert!(d.iter().all(|d| d.code != Code::E0212));
    let shell = shell::analyze(&m, VolumeId(0));
    assert_eq!(
        shell.not_disks,
        [shell::NotDisk::Holes {
            surface: SurfaceId(0),
            count: 1
        }]
    );
}
