//! `auto` never chooses a scheme that fails where another works, on random single-surface
//! models: star-shaped polygons (3–8 vertices, any angles) and rectilinear L shapes with
//! straight vertices and an optional square hole, each curve soft or hard-set (1–6), some
//! `even`. Every model is compiled once per fixed scheme (map, submap, triangle, pave) and once
//! with `auto`; whenever some fixed scheme solves it, `auto` solves it too, with a scheme that
//! solves it alone.

use meshc::source::Source;
use meshc::syntax::ast::Scheme;
use meshc::{compile, Options, Stage};
use proptest::prelude::*;

/// A curve's interval data in the generated text.
#[derive(Debug, Clone)]
enum Firmness {
    Soft,
    Hard(u32),
    Even,
}

fn attrs(f: &Firmness) -> String {
    match f {
        Firmness::Soft => String::new(),
        Firmness::Hard(n) => format!(" hard {n}"),
        Firmness::Even => " even".to_string(),
    }
}

fn firmness() -> impl Strategy<Value = Firmness> {
    prop_oneof![
        5 => Just(Firmness::Soft),
        4 => (1u32..=6).prop_map(Firmness::Hard),
        1 => Just(Firmness::Even),
    ]
}

/// A closed polygon as `.mesh` text: vertices `p{i}`, curves `c{i}` from `p{i}` to
/// `p{i+1}`, a loop over them, and an optional square hole of hard or soft curves.
fn model(points: &[(f64, f64)], firm: &[Firmness], hole: Option<(f64, f64, f64)>) -> String {
    let n = points.len();
    let mut text = String::new();
    for (i, (x, y)) in points.iter().enumerate() {
        text += &format!("vertex p{i} ({x}, {y})\n");
    }
    for i in 0..n {
        text += &format!(
            "curve c{i} p{i} -> p{}{}\n",
            (i + 1) % n,
            attrs(&firm[i % firm.len()])
        );
    }
    let names: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
    let mut surface = format!("loop {}", names.join(" "));
    if let Some((x, y, s)) = hole {
        let corners = [(x, y), (x + s, y), (x + s, y + s), (x, y + s)];
        for (k, (hx, hy)) in corners.iter().enumerate() {
            text += &format!("vertex q{k} ({hx}, {hy})\n");
        }
        for k in 0..4 {
            let f = &firm[(n + k) % firm.len()];
            text += &format!("curve h{k} q{k} -> q{}{}\n", (k + 1) % 4, attrs(f));
        }
        surface += " hole h0 h1 h2 h3";
    }
    format!("{text}surface s SCHEME {{ {surface} }}\n")
}

/// Whether the model solves with `scheme`, and the scheme the corner stage used.
fn solve(text: &str, scheme: &str) -> (bool, Option<Scheme>) {
    let source = Source::new("random.mesh", text.replace("SCHEME", scheme));
    let out = compile(&source, &Options::default(), Stage::Intervals);
    let used = out.corners.as_ref().map(|c| c.layouts[0].scheme);
    let solved = out.assignment.is_some() && !out.diagnostics.iter().any(|d| d.is_error());
    (solved, used)
}

/// Star-shaped polygons: sorted angles, radii 1–3.
fn star() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((0.0f64..1.0, 1.0f64..3.0), 3..=8).prop_filter_map(
        "distinct angles",
        |mut v| {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let spread = v.windows(2).all(|w| w[1].0 - w[0].0 > 0.03)
                && v[0].0 + 1.0 - v[v.len() - 1].0 > 0.03;
            spread.then(|| {
                v.iter()
                    .map(|&(t, r)| {
                        let a = t * std::f64::consts::TAU;
                        (
                            (r * a.cos() * 100.0).round() / 100.0,
                            (r * a.sin() * 100.0).round() / 100.0,
                        )
                    })
                    .collect()
            })
        },
    )
}

/// An L shape, `w` by `h` with the top-right `cw` by `ch` cut away, some sides split by a
/// straight vertex.
fn l_shape() -> impl Strategy<Value = Vec<(f64, f64)>> {
    (
        2u32..=6,
        2u32..=6,
        1u32..=5,
        1u32..=5,
        prop::collection::vec(any::<bool>(), 6),
    )
        .prop_map(|(w, h, cw, ch, split)| {
            let (w, h) = (f64::from(w + 1), f64::from(h + 1));
            let (cw, ch) = (f64::from(cw).min(w - 1.0), f64::from(ch).min(h - 1.0));
            let corners = [
                (0.0, 0.0),
                (w, 0.0),
                (w, h - ch),
                (w - cw, h - ch),
                (w - cw, h),
                (0.0, h),
            ];
            let mut out = Vec::new();
            for k in 0..6 {
                let (a, b) = (corners[k], corners[(k + 1) % 6]);
                out.push(a);
                if split[k] {
                    out.push(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0));
                }
            }
            out
        })
}

fn check(
    points: &[(f64, f64)],
    firm: &[Firmness],
    hole: Option<(f64, f64, f64)>,
) -> Result<(), TestCaseError> {
    let text = model(points, firm, hole);
    let fixed: Vec<(&str, bool)> = ["map", "submap", "triangle", "pave"]
        .iter()
        .map(|&s| (s, solve(&text, s).0))
        .collect();
    let (auto_solved, used) = solve(&text, "auto");
    if fixed.iter().any(|&(_, ok)| ok) {
        prop_assert!(
            auto_solved,
            "auto fails where {fixed:?} on\n{}",
            text.replace("SCHEME", "auto")
        );
        let used = used.expect("solved, so it has corners").as_str();
        prop_assert!(
            fixed.iter().any(|&(s, ok)| ok && s == used),
            "auto used {used}, which fails alone ({fixed:?})"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn auto_solves_star_polygons_whenever_a_fixed_scheme_does(
        points in star(),
        firm in prop::collection::vec(firmness(), 8),
    ) {
        check(&points, &firm, None)?;
    }

    #[test]
    fn auto_solves_l_shapes_whenever_a_fixed_scheme_does(
        points in l_shape(),
        firm in prop::collection::vec(firmness(), 16),
        with_hole in any::<bool>(),
    ) {
        // The hole sits in the L's bottom-left unit square, which every L contains.
        let hole = with_hole.then_some((0.25, 0.25, 0.5));
        check(&points, &firm, hole)?;
    }
}
