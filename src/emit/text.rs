//! The text report of `meshc solve`.
//!
//! In: model, corners and assignment. Out: a report for people: each surface's scheme, corners
//! and side sums (loop sums for pave), per volume what Theorem 1 says (with its cuts and the
//! §3.1 notes, [`super::volumes`]), each curve's firmness, goal and assigned count, both
//! maxima and the five curves furthest from their goals. Columns are padded to fixed widths
//! computed from the content, so the text is stable across runs.

use crate::corners::{Corners, LayoutKind};
use crate::intervals::{Assignment, Level, ObjectiveKind, Status};
use crate::model::Model;
use crate::solution::{layouts, number, preview, submap_sides, surface_sides, CornerAt};

/// A deviation for people: `0.125`, `1.333`, `inf`.
/// A deviation as printed (see `impl Display for Level`).
pub fn level(level: &Level) -> String {
    level.to_string()
}

fn table(rows: &[Vec<String>]) -> String {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for r in rows {
        let mut line = String::from("  ");
        for (c, cell) in r.iter().enumerate() {
            line.push_str(cell);
            if c + 1 < r.len() {
                line.push_str(&" ".repeat(widths[c] - cell.chars().count() + 2));
            }
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

pub fn report(model: &Model, corners: &Corners, assignment: &Assignment) -> String {
    report_with(model, corners, assignment, false)
}

/// [`report`]; `with_quality` adds the quality of each surface's preview grid
/// (`meshc solve --quality`, [`preview`]).
pub fn report_with(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    with_quality: bool,
) -> String {
    let mut out = String::new();
    if assignment.status == Status::TimeLimit {
        out.push_str(
            "status: time limit reached (every rule holds; the optimum is not proven)\n\n",
        );
    }
    out.push_str("surfaces\n");
    let mut rows = vec![vec![
        "name".to_string(),
        "scheme".into(),
        "corners".into(),
        "sides".into(),
    ]];
    for (surface, layout) in layouts(model, corners) {
        let (corner_list, sides) = surface_sides(model, surface, layout, assignment);
        let corner_text: Vec<String> = corner_list
            .iter()
            .map(|c| match *c {
                CornerAt::Vertex(v) => model.vertex(v).name.to_string(),
                CornerAt::Node { curve, node } => format!("{}@{node}", model.curve(curve).name),
            })
            .collect();
        let sums: Vec<String> = match layout.kind {
            LayoutKind::Pave => surface
                .loops()
                .map(|l| {
                    let s: i64 = l.uses.iter().map(|u| assignment.intervals[u.curve.0]).sum();
                    s.to_string()
                })
                .collect(),
            LayoutKind::Submap { .. } => {
                // Per direction, the sum of its sides (opposite directions are equal).
                use crate::corners::submap::Direction::*;
                let submap = submap_sides(surface, layout, &assignment.values);
                [PlusI, MinusI, PlusJ, MinusJ]
                    .iter()
                    .map(|&d| {
                        let sum: i64 = submap
                            .iter()
                            .filter(|s| s.direction == d)
                            .map(|s| s.side.intervals)
                            .sum();
                        format!("{}:{sum}", d.as_str())
                    })
                    .collect()
            }
            _ => sides.iter().map(|s| s.intervals.to_string()).collect(),
        };
        let sums = match layout.kind {
            LayoutKind::Pave => format!("loops {}", sums.join(" ")),
            _ => sums.join(" "),
        };
        rows.push(vec![
            surface.name.to_string(),
            layout.scheme.as_str().to_string(),
            if corner_text.is_empty() {
                "-".into()
            } else {
                corner_text.join(" ")
            },
            sums,
        ]);
    }
    out.push_str(&table(&rows));
    if with_quality {
        out.push_str(&quality_table(model, corners, assignment));
    }
    let statements = super::volumes::statements(model, corners, assignment);
    if !statements.is_empty() {
        out.push_str("\nvolumes\n");
        for st in &statements {
            let name = &model.volumes[st.volume.0].name;
            out.push_str(&format!("  {name}: {}\n", st.sentence()));
            if !st.cuts.is_empty() {
                let cuts: Vec<String> = st
                    .cuts
                    .iter()
                    .map(|&c| format!("`{}` ({})", model.curve(c).name, assignment.intervals[c.0]))
                    .collect();
                out.push_str(&format!("    holes cut by {}\n", cuts.join(", ")));
            }
            for note in &st.notes {
                out.push_str(&format!("    note: {note}\n"));
            }
        }
    }
    out.push_str("\ncurves\n");
    let mut rows = vec![vec![
        "name".to_string(),
        "firmness".into(),
        "goal".into(),
        "intervals".into(),
    ]];
    for (i, c) in model.curves.iter().enumerate() {
        rows.push(vec![
            c.name.to_string(),
            c.firmness.as_str().to_string(),
            c.goal.map_or("-".to_string(), number),
            assignment.intervals[i].to_string(),
        ]);
    }
    out.push_str(&table(&rows));
    let (relative, ratio) = assignment.maxima(model);
    out.push_str(&format!(
        "\nobjective {}: max relative deviation {}, max ratio {}\n",
        assignment.objective.as_str(),
        level(&relative),
        level(&ratio)
    ));
    out.push_str(&proof_line(assignment, &relative, &ratio));
    let worst = assignment.worst(model, 5);
    if !worst.is_empty() {
        let heading = match assignment.objective {
            ObjectiveKind::Relative => "relative deviation",
            ObjectiveKind::Ratio => "ratio",
        };
        out.push_str("\nfurthest from their goals\n");
        let mut rows = vec![vec![
            "name".to_string(),
            "goal".into(),
            "intervals".into(),
            heading.into(),
        ]];
        for d in worst {
            let shown = match assignment.objective {
                ObjectiveKind::Relative => &d.relative,
                ObjectiveKind::Ratio => &d.ratio,
            };
            rows.push(vec![
                model.curve(d.curve).name.to_string(),
                number(d.goal),
                d.intervals.to_string(),
                level(shown),
            ]);
        }
        out.push_str(&table(&rows));
    }
    out
}

/// The quality of every preview grid: cells, min and mean scaled Jacobian, inverted cells.
fn quality_table(model: &Model, corners: &Corners, assignment: &Assignment) -> String {
    let mut rows = vec![vec![
        "name".to_string(),
        "cells".into(),
        "min".into(),
        "mean".into(),
        "inverted".into(),
    ]];
    for (surface, layout) in layouts(model, corners) {
        let quality = preview::surface_quality(model, (surface, layout), assignment);
        let patches = preview::submap_patch_qualities(model, (surface, layout), assignment);
        rows.push(match quality {
            Some(q) => vec![
                surface.name.to_string(),
                q.cells.to_string(),
                format!("{:.3}", q.min_scaled_jacobian),
                format!("{:.3}", q.mean_scaled_jacobian),
                q.inverted.to_string(),
            ],
            None => vec![
                surface.name.to_string(),
                "-".into(),
                "-".into(),
                "-".into(),
                "-".into(),
                preview::no_grid_reason(surface, layout).to_string(),
            ],
        });
        // A submap's patches one by one, each measured like a map.
        for (k, ((a, b), q)) in patches.iter().enumerate() {
            rows.push(vec![
                format!("  patch {} ({a}×{b})", k + 1),
                q.cells.to_string(),
                format!("{:.3}", q.min_scaled_jacobian),
                format!("{:.3}", q.mean_scaled_jacobian),
                q.inverted.to_string(),
            ]);
        }
    }
    format!(
        "\nquality of the preview grids (scaled Jacobian of each cell as gmsh's minSJ)\n{}",
        table(&rows)
    )
}

/// "exact" or "within X of optimal", with how the blocks were settled.
fn proof_line(assignment: &Assignment, relative: &Level, ratio: &Level) -> String {
    let proof = &assignment.proof;
    let methods: Vec<String> = proof
        .by_method()
        .iter()
        .map(|(m, n, _)| format!("{} {n}", m.as_str()))
        .collect();
    let blocks = proof.blocks.len();
    let settled = format!(
        "{blocks} block{} ({})",
        if blocks == 1 { "" } else { "s" },
        methods.join(", ")
    );
    if proof.exact {
        return format!("optimum: exact, {settled}\n");
    }
    let worst = match assignment.objective {
        ObjectiveKind::Relative => relative,
        ObjectiveKind::Ratio => ratio,
    };
    let exact = proof.blocks.iter().filter(|b| b.exact).count();
    match &proof.lower_bound {
        // The bound is exact, and the point reaches it: its worst deviation is the optimum's,
        // only the order below it is not proven.
        Some(bound) if bound == worst => format!(
            "optimum: not proven; the worst deviation is optimal (it is the lower bound {}), {settled}, {exact} exact\n",
            level(bound)
        ),
        Some(bound) => format!(
            "optimum: not proven; the worst deviation is within {} of optimal (lower bound {}), {settled}, {exact} exact\n",
            level(&gap(worst, bound)),
            level(bound)
        ),
        None => format!("optimum: not proven, {settled}, {exact} exact\n"),
    }
}

fn gap(worst: &Level, bound: &Level) -> Level {
    match (worst, bound) {
        (Level::Finite(w), Level::Finite(b)) => Level::Finite(w - b),
        _ => Level::Infinite,
    }
}
