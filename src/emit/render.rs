//! `meshc render`: a picture of what meshc decided, as SVG (or PNG through resvg).
//!
//! In: the model, each surface's layout where corner picking found one, the assignment if there
//! is one, and the run's error diagnostics. Out: one SVG document. A 2D model is drawn as it
//! is; in a 3D model each surface is drawn in its own plane, the surfaces side by side.
//!
//! What is drawn, per surface: its area, lightly filled; each side's stretch of the boundary in
//! the side's colour as a band along the curve on the surface's side (so a curve two
//! surfaces share shows both surfaces' sides); for a mapped surface the structured grid of exactly the assigned intervals (for a
//! triangle its three, [`preview::surface_grids`], the patches gmsh builds) with the smallest
//! scaled Jacobian; for a
//! submapped one its vertex types (E, S, C, R) and its sides coloured by direction; chosen
//! corners as squares; every curve's mesh nodes as dots; surfaces that failed outlined in red
//! with the diagnostic's message. A legend on the right explains every mark; all sizes are in
//! the document's own units, so it reads the same at any zoom.

use crate::corners::submap::{Direction, VertexType};
use crate::corners::{Layout, LayoutKind};
use crate::diagnostic::Diagnostic;
use crate::intervals::Assignment;
use crate::model::geometry::{cross, dot, normalize, ArcShape, Shape, Vec3};
use crate::model::{Model, Surface};
use crate::solution::preview;
use std::fmt::Write;

/// What to draw.
pub struct Picture<'a> {
    pub model: &'a Model,
    /// Per surface (in surface order), its layout if corner picking found one.
    pub layouts: Vec<Option<&'a Layout>>,
    /// The corners the assignment was made for, when there is one.
    pub solved: Option<(&'a crate::corners::Corners, &'a Assignment)>,
    /// Error diagnostics: a surface whose span holds one's primary span is drawn as failed
    /// with its message; the others are listed under the legend.
    pub errors: Vec<&'a Diagnostic>,
    /// The title (the file's name).
    pub title: &'a str,
}

/// Width of the drawing area, in document units (pixels at scale 1).
const DRAWING: f64 = 1000.0;
/// Width of the legend column.
const LEGEND: f64 = 340.0;
const MARGIN: f64 = 30.0;
/// Samples per full turn of an arc.
const ARC_SAMPLES_PER_TURN: f64 = 96.0;
/// Grids with more cells than this are drawn with every k-th line only.
const MAX_GRID_LINES: usize = 400;

const MAP_SIDES: [&str; 4] = ["#1f77b4", "#e6550d", "#6baed6", "#fdae6b"];
const TRIANGLE_SIDES: [&str; 3] = ["#1f77b4", "#e6550d", "#31a354"];
const FAILED: &str = "#d62728";
const GRID: &str = "#8c8c8c";
const CORNER: &str = "#222222";

fn direction_colour(d: Direction) -> &'static str {
    match d {
        Direction::PlusI => MAP_SIDES[0],
        Direction::PlusJ => MAP_SIDES[1],
        Direction::MinusI => MAP_SIDES[2],
        Direction::MinusJ => MAP_SIDES[3],
    }
}

fn type_letter(t: VertexType) -> &'static str {
    match t {
        VertexType::End => "E",
        VertexType::Side => "S",
        VertexType::Corner => "C",
        VertexType::Reversal => "R",
    }
}

/// Text for XML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A coordinate in the document: two decimals, so output is stable and small.
fn c(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" {
        "0.00".to_string()
    } else {
        s
    }
}

/// Where one panel's plane goes in the document: plane point `(u, v)` to
/// `(x0 + s (u − u0), y0 + s (v0 − v))`.
#[derive(Clone, Copy)]
struct Panel {
    e1: Vec3,
    e2: Vec3,
    u0: f64,
    v0: f64,
    x0: f64,
    y0: f64,
    s: f64,
}

impl Panel {
    fn at(&self, p: Vec3) -> [f64; 2] {
        let (u, v) = (dot(p, self.e1), dot(p, self.e2));
        [
            self.x0 + self.s * (u - self.u0),
            self.y0 + self.s * (self.v0 - v),
        ]
    }
}

/// The points along a curve from fraction `from` to `to` of its length, enough for a smooth
/// line.
fn samples(g: &crate::model::geometry::Geometry, from: f64, to: f64) -> Vec<Vec3> {
    let point = |t: f64| g.point_at(t);
    match &g.shape {
        Shape::Line => vec![point(from), point(to)],
        Shape::Arc(arc) => {
            let ArcShape { sweep, .. } = &**arc;

            let n = ((sweep.abs() * (to - from).abs() / std::f64::consts::TAU)
                * ARC_SAMPLES_PER_TURN)
                .ceil()
                .max(2.0) as usize;
            (0..=n)
                .map(|k| point(from + (to - from) * k as f64 / n as f64))
                .collect()
        }
        Shape::Polyline { points } => {
            // The bends between the two fractions, and both ends.
            let mut out = vec![point(from)];
            let (lo, hi) = (from.min(to), from.max(to));
            let mut at = 0.0;
            let mut inside = Vec::new();
            for w in points.windows(2).take(points.len().saturating_sub(2)) {
                at += crate::model::geometry::distance(w[0], w[1]);
                let t = at / g.length;
                if lo < t && t < hi {
                    inside.push(w[1]);
                }
            }
            if to < from {
                inside.reverse();
            }
            out.extend(inside);
            out.push(point(to));
            out
        }
    }
}

fn path_of(points: &[[f64; 2]]) -> String {
    let mut d = String::with_capacity(points.len() * 14);
    for (k, p) in points.iter().enumerate() {
        let _ = write!(
            d,
            "{}{} {}",
            if k == 0 { "M" } else { "L" },
            c(p[0]),
            c(p[1])
        );
    }
    d
}

/// Width of a side's band along the boundary, in document units.
const SIDE_WIDTH: f64 = 6.0;

/// A polyline of the document moved by `by` towards the surface it bounds. The surface is on
/// the left of a loop's walking direction in its plane, and the document's y axis points down,
/// so it is on the right here: direction (dx, dy) moves along (dy, −dx). Each point moves
/// along the mean of its two segments' normals.
fn inside(points: &[[f64; 2]], by: f64) -> Vec<[f64; 2]> {
    let normal = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = dx.hypot(dy);
        if l > 0.0 {
            [dy / l, -dx / l]
        } else {
            [0.0, 0.0]
        }
    };
    let n = points.len();
    (0..n)
        .map(|k| {
            let before = (k > 0).then(|| normal(points[k - 1], points[k]));
            let after = (k + 1 < n).then(|| normal(points[k], points[k + 1]));
            let m = match (before, after) {
                (Some(a), Some(b)) => {
                    let m = [a[0] + b[0], a[1] + b[1]];
                    let l = m[0].hypot(m[1]);
                    if l > 1e-9 {
                        [m[0] / l, m[1] / l]
                    } else {
                        a
                    }
                }
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => [0.0, 0.0],
            };
            [points[k][0] + by * m[0], points[k][1] + by * m[1]]
        })
        .collect()
}

/// The points of a surface's loop in walking order.
fn loop_points(model: &Model, l: &crate::model::Loop) -> Vec<Vec3> {
    let mut out = Vec::new();
    for u in &l.uses {
        let Some(g) = &model.curve(u.curve).geometry else {
            continue;
        };
        let mut s = if u.reversed {
            samples(g, 1.0, 0.0)
        } else {
            samples(g, 0.0, 1.0)
        };
        s.pop();
        out.extend(s);
    }
    out
}

/// The plane of a surface: two unit vectors with e1 × e2 = its normal.
fn plane_of(surface: &Surface) -> (Vec3, Vec3) {
    let n = normalize(surface.normal).unwrap_or([0.0, 0.0, 1.0]);
    let axis = if n[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = normalize(cross(axis, n)).unwrap_or([1.0, 0.0, 0.0]);
    (e1, cross(n, e1))
}

/// The document.
pub fn svg(picture: &Picture) -> String {
    let model = picture.model;
    let (panels, panel_of, drawing_height) = lay_out_panels(model);
    let (failure, unplaced) = failures(picture);
    let mut layers = Layers::default();
    for (s, surface) in model.surfaces.iter().enumerate() {
        draw_surface(
            picture,
            surface,
            s,
            panels[panel_of[s]],
            failure[s],
            &mut layers,
        );
    }
    draw_curves(picture, &panels, &panel_of, &mut layers);
    draw_vertices_and_corners(picture, &panels, &panel_of, &failure, &mut layers);
    document(picture, drawing_height, &layers, &unplaced)
}

/// The document's layers, drawn in this order (each on top of the ones before it).
#[derive(Default)]
struct Layers {
    /// Per surface: its area, grid, sides and failure outline.
    body: String,
    curves: String,
    nodes: String,
    vertices: String,
    corner_marks: String,
    /// Surface labels and submap vertex types.
    labels: String,
}

/// One panel per surface of a 3D model (each in its own plane), or one for a 2D model, laid
/// out in rows: the panels, each surface's panel, and the height of the drawing.
fn lay_out_panels(model: &Model) -> (Vec<Panel>, Vec<usize>, f64) {
    // Without surfaces there is nothing to lay out in planes: the curves as seen from +z.
    let flat =
        model.surfaces.is_empty() || model.vertices.iter().all(|v| v.position[2].abs() < 1e-12);
    // Panels: one for a 2D model, one per surface otherwise.
    let groups: Vec<(Vec<usize>, Vec3, Vec3)> = if flat {
        vec![(
            (0..model.surfaces.len()).collect(),
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        )]
    } else {
        model
            .surfaces
            .iter()
            .enumerate()
            .map(|(s, surface)| {
                let (e1, e2) = plane_of(surface);
                (vec![s], e1, e2)
            })
            .collect()
    };
    // Each panel's extent in its plane.
    let extents: Vec<[f64; 4]> = groups
        .iter()
        .map(|group| extent(model, group, groups.len() == 1))
        .collect();
    let columns = (groups.len() as f64).sqrt().ceil().max(1.0) as usize;
    let rows = groups.len().div_ceil(columns).max(1);
    let widest = extents
        .iter()
        .map(|b| (b[2] - b[0]).max(b[3] - b[1]))
        .fold(0.0, f64::max)
        .max(1e-12);
    let cell = DRAWING / columns as f64;
    let gap = if groups.len() > 1 { 0.12 * cell } else { 0.0 };
    let scale = (cell - gap) / widest;
    let heights: Vec<f64> = extents.iter().map(|b| (b[3] - b[1]) * scale).collect();
    let row_height: Vec<f64> = (0..rows)
        .map(|r| {
            heights
                .iter()
                .skip(r * columns)
                .take(columns)
                .fold(0.0, |a: f64, &h| a.max(h))
                + gap
        })
        .collect();
    let mut panels = Vec::with_capacity(groups.len());
    let mut y = MARGIN + 40.0;
    for (r, height) in row_height.iter().enumerate() {
        for k in 0..columns {
            let g = r * columns + k;
            if g >= groups.len() {
                break;
            }
            let b = extents[g];
            panels.push(Panel {
                e1: groups[g].1,
                e2: groups[g].2,
                u0: b[0],
                v0: b[3],
                x0: MARGIN + k as f64 * cell + gap / 2.0,
                y0: y + gap / 2.0,
                s: scale,
            });
        }
        y += height;
    }
    let drawing_height = y - (MARGIN + 40.0);
    let mut panel_of = vec![0usize; model.surfaces.len()];
    for (g, (surfaces, _, _)) in groups.iter().enumerate() {
        for &s in surfaces {
            panel_of[s] = g;
        }
    }
    (panels, panel_of, drawing_height)
}

/// A panel's extent in its plane: its surfaces' loops, and for a 2D model (`single` panel or
/// no surfaces) every curve and vertex.
fn extent(model: &Model, (surfaces, e1, e2): &(Vec<usize>, Vec3, Vec3), single: bool) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut add = |p: Vec3| {
        let (u, v) = (dot(p, *e1), dot(p, *e2));
        b = [b[0].min(u), b[1].min(v), b[2].max(u), b[3].max(v)];
    };
    for &s in surfaces {
        for l in model.surfaces[s].loops() {
            loop_points(model, l).into_iter().for_each(&mut add);
        }
    }
    if surfaces.is_empty() || single {
        // A 2D model: every curve and vertex, surfaces or not.
        for v in &model.vertices {
            add(v.position);
        }
        for curve in &model.curves {
            if let Some(g) = &curve.geometry {
                samples(g, 0.0, 1.0).into_iter().for_each(&mut add);
            }
        }
    }
    if !b[0].is_finite() {
        b = [0.0, 0.0, 1.0, 1.0];
    }
    b
}

/// Errors on a surface: per surface the first whose primary span lies in it; and those that
/// lie in no surface (listed under the legend).
fn failures<'a>(picture: &Picture<'a>) -> (Vec<Option<&'a Diagnostic>>, Vec<&'a Diagnostic>) {
    let model = picture.model;
    let mut failure: Vec<Option<&Diagnostic>> = vec![None; model.surfaces.len()];
    let mut unplaced: Vec<&Diagnostic> = Vec::new();
    for d in &picture.errors {
        let at = model.surfaces.iter().position(|s| {
            s.span.start() <= d.primary.span.start() && d.primary.span.end() <= s.span.end()
        });
        match at {
            Some(s) if failure[s].is_none() => failure[s] = Some(d),
            Some(_) => {}
            None => unplaced.push(d),
        }
    }
    (failure, unplaced)
}

/// One surface: its area, preview grid, sides and failure outline into `layers.body`, its
/// label and submap vertex types into `layers.labels`.
fn draw_surface(
    picture: &Picture,
    surface: &Surface,
    s: usize,
    panel: Panel,
    failed: Option<&Diagnostic>,
    layers: &mut Layers,
) {
    let model = picture.model;
    let body = &mut layers.body;
    let layout = picture.layouts.get(s).copied().flatten();
    let outline: Vec<Vec<[f64; 2]>> = surface
        .loops()
        .map(|l| {
            loop_points(model, l)
                .into_iter()
                .map(|p| panel.at(p))
                .collect()
        })
        .collect();
    let d: String = outline.iter().map(|l| path_of(l) + "Z").collect();
    let _ = writeln!(
        body,
        "<g class=\"surface\" id=\"surface-{}\">",
        escape(&surface.name)
    );
    let _ = writeln!(
        body,
        "<path d=\"{d}\" fill=\"{}\" fill-rule=\"evenodd\" stroke=\"none\"/>",
        if failed.is_some() {
            "#fbe3e3"
        } else {
            "#f4f4f0"
        }
    );
    // The grid.
    let grids = match (layout, picture.solved) {
        (Some(layout), Some((_, assignment))) => {
            preview::surface_grids(model, (surface, layout), assignment)
        }
        _ => None,
    };
    for g in grids.iter().flat_map(|(g, _)| g) {
        let at = |i: usize, j: usize| panel.at(g.points[j * (g.columns + 1) + i]);
        let step = |n: usize| n.div_ceil(MAX_GRID_LINES).max(1);
        let mut d = String::new();
        // Every grid line, the grid's own boundary too: where grids meet inside a surface
        // (a triangle's three quads) it is no curve.
        for j in (0..=g.rows).step_by(step(g.rows)) {
            d.push_str(&path_of(
                &(0..=g.columns).map(|i| at(i, j)).collect::<Vec<_>>(),
            ));
        }
        for i in (0..=g.columns).step_by(step(g.columns)) {
            d.push_str(&path_of(
                &(0..=g.rows).map(|j| at(i, j)).collect::<Vec<_>>(),
            ));
        }
        let _ = writeln!(
            body,
            "<path d=\"{d}\" fill=\"none\" stroke=\"{GRID}\" stroke-width=\"0.6\"/>"
        );
    }
    // Sides, in their colours, on the inside of the boundary.
    let mut strokes = String::new();
    if let (Some(layout), None) = (layout, failed) {
        for (colour, stretch) in side_stretches(model, surface, layout, picture.solved) {
            let mut points = Vec::new();
            for (curve, from, to) in stretch {
                if let Some(g) = &model.curve(curve).geometry {
                    points.extend(samples(g, from, to).into_iter().map(|p| panel.at(p)));
                }
            }
            points.dedup();
            let _ = writeln!(
                strokes,
                "<path d=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{SIDE_WIDTH}\"/>",
                path_of(&inside(&points, SIDE_WIDTH / 2.0))
            );
        }
    }
    body.push_str(&strokes);
    if failed.is_some() {
        let _ = writeln!(
            body,
            "<path d=\"{d}\" fill=\"none\" stroke=\"{FAILED}\" stroke-width=\"3\"/>"
        );
    }
    let _ = writeln!(body, "</g>");
    let centre = centroid(outline.first().map_or(&[][..], |l| l.as_slice()));
    draw_label(
        surface,
        layout,
        failed,
        grids.as_ref(),
        centre,
        &mut layers.labels,
    );
    if let Some(layout) = layout.filter(|_| failed.is_none()) {
        draw_vertex_types(model, surface, layout, panel, &mut layers.labels);
    }
}

/// The label of a surface at `centre` (its outline's centre): name and scheme, then the
/// failure or the preview grid's size and quality.
fn draw_label(
    surface: &Surface,
    layout: Option<&Layout>,
    failed: Option<&Diagnostic>,
    grids: Option<&(Vec<preview::SpaceGrid>, crate::corners::tfi::CellQuality)>,
    centre: [f64; 2],
    labels: &mut String,
) {
    let mut lines = vec![match layout {
        Some(l) => format!("{} ({})", surface.name, l.scheme.as_str()),
        None => surface.name.to_string(),
    }];
    if let Some(d) = failed {
        lines.extend(wrap(&d.message, 44));
    } else if let Some((grids, quality)) = grids {
        let size = match grids.as_slice() {
            [g] => format!("{}×{}", g.columns, g.rows),
            _ => format!("{} quads in {} grids", quality.cells, grids.len()),
        };
        lines.push(format!(
            "{size}, min SJ {:.3}{}",
            quality.min_scaled_jacobian,
            if quality.inverted > 0 {
                format!(", {} inverted", quality.inverted)
            } else {
                String::new()
            }
        ));
    }
    let colour = if failed.is_some() { FAILED } else { "#111111" };
    for (k, line) in lines.iter().enumerate() {
        let dy = (k as f64 - (lines.len() as f64 - 1.0) / 2.0) * 15.0;
        let _ = writeln!(
            labels,
            "<text x=\"{}\" y=\"{}\" fill=\"{colour}\" font-size=\"{}\" text-anchor=\"middle\" class=\"label\">{}</text>",
            c(centre[0]),
            c(centre[1] + dy + 4.0),
            if k == 0 { 13 } else { 11 },
            escape(line)
        );
    }
}

/// The vertex types (E, S, C, R) of a submapped surface, inside each loop.
fn draw_vertex_types(
    model: &Model,
    surface: &Surface,
    layout: &Layout,
    panel: Panel,
    labels: &mut String,
) {
    for (l, types) in crate::solution::submap_vertex_types(surface, layout)
        .iter()
        .enumerate()
    {
        let outline = loop_points(model, surface.loops().nth(l).expect("loop"));
        let inner = centroid(&outline.iter().map(|&p| panel.at(p)).collect::<Vec<_>>());
        for &(v, t) in types {
            let p = panel.at(model.vertex(v).position);
            // Towards the loop's centre for the outer loop, away from it for a hole.
            let (dx, dy) = (inner[0] - p[0], inner[1] - p[1]);
            let len = dx.hypot(dy).max(1e-9);
            let sign = if l == 0 { 1.0 } else { -1.0 };
            let q = [p[0] + sign * 16.0 * dx / len, p[1] + sign * 16.0 * dy / len];
            let _ = writeln!(
                labels,
                "<text x=\"{}\" y=\"{}\" font-size=\"11\" font-weight=\"bold\" text-anchor=\"middle\" fill=\"#333\" class=\"label\">{}</text>",
                c(q[0]),
                c(q[1] + 4.0),
                type_letter(t)
            );
        }
    }
}

/// Every curve with its mesh nodes, in the panel of every surface that uses it (or the first).
fn draw_curves(picture: &Picture, panels: &[Panel], panel_of: &[usize], layers: &mut Layers) {
    // Curves, their mesh nodes, vertices and corners on top of every surface.
    let model = picture.model;
    let counts = |curve: crate::model::CurveId| -> Option<i64> {
        picture
            .solved
            .and_then(|(_, a)| a.intervals.get(curve.0).copied())
    };
    let (curves, nodes) = (&mut layers.curves, &mut layers.nodes);
    let mut panels_of_curve: Vec<Vec<usize>> = vec![Vec::new(); model.curves.len()];
    for (s, surface) in model.surfaces.iter().enumerate() {
        for u in surface.loops().flat_map(|l| &l.uses) {
            let list = &mut panels_of_curve[u.curve.0];
            if !list.contains(&panel_of[s]) {
                list.push(panel_of[s]);
            }
        }
    }
    for (i, curve) in model.curves.iter().enumerate() {
        let Some(g) = &curve.geometry else { continue };
        // A curve is drawn in the panel of every surface that uses it (or the first panel).
        let in_panels = match panels_of_curve[i].as_slice() {
            [] => &[0][..],
            list => list,
        };
        for &p in in_panels {
            let panel = panels[p];
            let points: Vec<[f64; 2]> = samples(g, 0.0, 1.0)
                .into_iter()
                .map(|q| panel.at(q))
                .collect();
            let _ = writeln!(
                curves,
                "<path d=\"{}\" fill=\"none\" stroke=\"#333\" stroke-width=\"1.2\"/>",
                path_of(&points)
            );
            if let Some(n) = counts(crate::model::CurveId(i)) {
                for k in 1..n {
                    let q = panel.at(g.point_at(k as f64 / n as f64));
                    let _ = write!(
                        nodes,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"1.8\"/>",
                        c(q[0]),
                        c(q[1])
                    );
                }
            }
        }
    }
}

/// Every loop's vertices and each laid-out surface's chosen corners.
fn draw_vertices_and_corners(
    picture: &Picture,
    panels: &[Panel],
    panel_of: &[usize],
    failure: &[Option<&Diagnostic>],
    layers: &mut Layers,
) {
    let model = picture.model;
    let (vertices, corner_marks) = (&mut layers.vertices, &mut layers.corner_marks);
    for (s, surface) in model.surfaces.iter().enumerate() {
        let panel = panels[panel_of[s]];
        for l in surface.loops() {
            for u in &l.uses {
                let p = panel.at(model.vertex(u.start).position);
                let _ = write!(
                    vertices,
                    "<circle cx=\"{}\" cy=\"{}\" r=\"3.2\"/>",
                    c(p[0]),
                    c(p[1])
                );
            }
        }
        let Some(layout) = picture.layouts.get(s).copied().flatten() else {
            continue;
        };
        if failure[s].is_some() {
            continue;
        }
        for p in corner_points(model, surface, layout, picture.solved) {
            let q = panel.at(p);
            let _ = write!(
                corner_marks,
                "<rect x=\"{}\" y=\"{}\" width=\"10\" height=\"10\"/>",
                c(q[0] - 5.0),
                c(q[1] - 5.0)
            );
        }
    }
}

/// The whole document: title, the layers, the legend with the errors of no surface.
fn document(
    picture: &Picture,
    drawing_height: f64,
    layers: &Layers,
    unplaced: &[&Diagnostic],
) -> String {
    let height = (MARGIN + 40.0 + drawing_height).max(560.0) + MARGIN;
    let width = MARGIN + DRAWING + LEGEND;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" font-family=\"DejaVu Sans, Verdana, sans-serif\">",
        c(width),
        c(height),
        c(width),
        c(height)
    );
    let _ = writeln!(
        out,
        "<style>.label {{ paint-order: stroke; stroke: #ffffff; stroke-width: 3px; stroke-linejoin: round; }}</style>"
    );

    let _ = writeln!(
        out,
        "<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        c(width),
        c(height)
    );
    let _ = writeln!(
        out,
        "<text x=\"{MARGIN}\" y=\"{}\" font-size=\"18\" font-weight=\"bold\">{}</text>",
        MARGIN + 8.0,
        escape(picture.title)
    );
    out.push_str(&layers.body);
    let _ = writeln!(out, "<g class=\"curves\">\n{}</g>", layers.curves);
    let _ = writeln!(out, "<g class=\"nodes\" fill=\"#333\">{}</g>", layers.nodes);
    let _ = writeln!(
        out,
        "<g class=\"vertices\" fill=\"#000\">{}</g>",
        layers.vertices
    );
    let _ = writeln!(
        out,
        "<g class=\"corners\" fill=\"#ffd92f\" stroke=\"{CORNER}\" stroke-width=\"2\">{}</g>",
        layers.corner_marks
    );
    let _ = writeln!(out, "<g class=\"labels\">\n{}</g>", layers.labels);
    out.push_str(&legend(
        MARGIN + DRAWING,
        MARGIN,
        picture.solved.is_none(),
        unplaced,
    ));
    out.push_str("</svg>\n");
    out
}

/// A stretch of one curve: from one fraction of its length to another.
type Stretch = (crate::model::CurveId, f64, f64);

/// The stretches of a surface's boundary by side, with their colours: each a list of
/// (curve, from fraction, to fraction) in walking order.
fn side_stretches(
    model: &Model,
    surface: &Surface,
    layout: &Layout,
    solved: Option<(&crate::corners::Corners, &Assignment)>,
) -> Vec<(&'static str, Vec<Stretch>)> {
    let whole = |u: &crate::model::CurveUse| {
        if u.reversed {
            (u.curve, 1.0, 0.0)
        } else {
            (u.curve, 0.0, 1.0)
        }
    };
    let uses = &surface.outer.uses;
    match &layout.kind {
        LayoutKind::Pave => Vec::new(),
        LayoutKind::Submap { .. } => {
            let values: &[i64] = solved.map_or(&[], |(_, a)| &a.values);
            crate::solution::submap_sides(surface, layout, values)
                .into_iter()
                .map(|s| {
                    let lp = surface.loops().nth(s.loop_index).expect("loop");
                    let stretch = s
                        .side
                        .pieces
                        .iter()
                        .filter_map(|p| {
                            lp.uses
                                .iter()
                                .find(|u| u.curve == p.curve && u.reversed == p.reversed)
                        })
                        .map(whole)
                        .collect();
                    (direction_colour(s.direction), stretch)
                })
                .collect()
        }
        LayoutKind::NodeMap { .. } => {
            let Some((_, assignment)) = solved else {
                return Vec::new();
            };
            let (_, sides) = crate::solution::surface_sides(model, surface, layout, assignment);
            sides
                .iter()
                .enumerate()
                .map(|(k, side)| {
                    let stretch = side
                        .pieces
                        .iter()
                        .map(|p| {
                            let n = assignment.intervals[p.curve.0].max(1) as f64;
                            (p.curve, p.from_node as f64 / n, p.to_node as f64 / n)
                        })
                        .collect();
                    (MAP_SIDES[k % 4], stretch)
                })
                .collect()
        }
        LayoutKind::Map { .. } | LayoutKind::Triangle { .. } => {
            let colours: &[&'static str] = if matches!(layout.kind, LayoutKind::Map { .. }) {
                &MAP_SIDES
            } else {
                &TRIANGLE_SIDES
            };
            layout
                .sides(uses.len())
                .iter()
                .enumerate()
                .map(|(k, side)| {
                    let stretch = (0..side.len)
                        .map(|j| whole(&uses[(side.first + j) % uses.len()]))
                        .collect();
                    (colours[k % colours.len()], stretch)
                })
                .collect()
        }
    }
}

/// Where a surface's corners are, in space.
fn corner_points(
    model: &Model,
    surface: &Surface,
    layout: &Layout,
    solved: Option<(&crate::corners::Corners, &Assignment)>,
) -> Vec<Vec3> {
    let uses = &surface.outer.uses;
    let at_uses = |corners: &[usize]| -> Vec<Vec3> {
        corners
            .iter()
            .filter_map(|&k| uses.get(k))
            .map(|u| model.vertex(u.start).position)
            .collect()
    };
    match &layout.kind {
        LayoutKind::Map { corners, .. } => at_uses(corners),
        LayoutKind::Triangle { corners, .. } => at_uses(corners),
        LayoutKind::NodeMap { .. } => {
            let Some((_, assignment)) = solved else {
                return Vec::new();
            };
            let (at, _) = crate::solution::surface_sides(model, surface, layout, assignment);
            at.iter()
                .filter_map(|c| match *c {
                    crate::solution::CornerAt::Vertex(v) => Some(model.vertex(v).position),
                    crate::solution::CornerAt::Node { curve, node } => {
                        let g = model.curve(curve).geometry.as_ref()?;
                        let n = assignment.intervals[curve.0].max(1) as f64;
                        Some(g.point_at(node as f64 / n))
                    }
                })
                .collect()
        }
        LayoutKind::Submap { .. } | LayoutKind::Pave => Vec::new(),
    }
}

/// The area centroid of a polygon (its vertex mean when it has no area).
fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    if points.is_empty() {
        return [0.0, 0.0];
    }
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..points.len() {
        let (p, q) = (points[k], points[(k + 1) % points.len()]);
        let w = p[0] * q[1] - q[0] * p[1];
        a += w;
        cx += (p[0] + q[0]) * w;
        cy += (p[1] + q[1]) * w;
    }
    if a.abs() < 1e-9 {
        let n = points.len() as f64;
        return [
            points.iter().map(|p| p[0]).sum::<f64>() / n,
            points.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

/// Words of `text` in lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The legend column at `(x, y)`: every mark and colour, what is missing, and the errors that
/// belong to no surface.
fn legend(x: f64, y: f64, unsolved: bool, errors: &[&Diagnostic]) -> String {
    let mut out = String::from("<g class=\"legend\" font-size=\"13\">\n");
    let mut row = y + 20.0;
    let x0 = x + 20.0;
    let line = |out: &mut String, row: f64, mark: String, text: &str| {
        let _ = writeln!(out, "{mark}");
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\">{}</text>",
            c(x0 + 34.0),
            c(row + 4.5),
            escape(text)
        );
    };
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"15\" font-weight=\"bold\">legend</text>",
        c(x0),
        c(row)
    );
    row += 24.0;
    let swatch = |colour: &str, row: f64| {
        format!(
            "<rect x=\"{}\" y=\"{}\" width=\"26\" height=\"8\" fill=\"{colour}\"/>",
            c(x0),
            c(row - 4.0)
        )
    };
    for (k, text) in [
        "map side 0 · submap +i",
        "map side 1 · submap +j",
        "map side 2 · submap −i",
        "map side 3 · submap −j",
    ]
    .iter()
    .enumerate()
    {
        line(&mut out, row, swatch(MAP_SIDES[k], row), text);
        row += 20.0;
    }
    line(
        &mut out,
        row,
        swatch(TRIANGLE_SIDES[2], row),
        "triangle side 2",
    );
    row += 24.0;
    line(
        &mut out,
        row,
        format!(
            "<rect x=\"{}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"#ffd92f\" stroke=\"{CORNER}\" stroke-width=\"2\"/>",
            c(x0 + 8.0),
            c(row - 5.0)
        ),
        "chosen corner",
    );
    row += 20.0;
    line(
        &mut out,
        row,
        format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"3.2\"/>",
            c(x0 + 13.0),
            c(row)
        ),
        "vertex",
    );
    row += 20.0;
    line(
        &mut out,
        row,
        format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"1.8\" fill=\"#333\"/>",
            c(x0 + 13.0),
            c(row)
        ),
        "mesh node (assigned intervals)",
    );
    row += 20.0;
    line(
        &mut out,
        row,
        format!(
            "<path d=\"M{} {}H{}M{} {}V{}\" stroke=\"{GRID}\" stroke-width=\"0.8\"/>",
            c(x0),
            c(row),
            c(x0 + 26.0),
            c(x0 + 13.0),
            c(row - 8.0),
            c(row + 8.0)
        ),
        "transfinite preview grid",
    );
    row += 20.0;
    line(
        &mut out,
        row,
        format!(
            "<text x=\"{}\" y=\"{}\" font-weight=\"bold\" font-size=\"11\">E S C R</text>",
            c(x0 - 2.0),
            c(row + 4.0)
        ),
        "",
    );
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" font-size=\"11\">submap vertex: end, side, corner, reversal</text>",
        c(x0 + 50.0),
        c(row + 4.0)
    );
    row += 20.0;
    line(
        &mut out,
        row,
        format!(
            "<rect x=\"{}\" y=\"{}\" width=\"26\" height=\"14\" fill=\"#fbe3e3\" stroke=\"{FAILED}\" stroke-width=\"2\"/>",
            c(x0),
            c(row - 7.0)
        ),
        "failed (with the reason)",
    );
    row += 28.0;
    for text in [
        "min SJ: smallest scaled Jacobian of the",
        "preview's cells, as gmsh's minSJ (1 best)",
    ] {
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" font-size=\"11\">{text}</text>",
            c(x0),
            c(row)
        );
        row += 14.0;
    }
    legend_notes(&mut out, x0, row + 10.0, unsolved, errors);
    out.push_str("</g>\n");
    out
}

/// Under the legend's marks at `row`, in red: that there is no assignment, and the errors that
/// belong to no surface.
fn legend_notes(out: &mut String, x0: f64, mut row: f64, unsolved: bool, errors: &[&Diagnostic]) {
    let mut notes: Vec<String> = Vec::new();
    if unsolved {
        notes.push("no interval assignment: no mesh nodes or grids".to_string());
    }
    notes.extend(
        errors
            .iter()
            .map(|d| format!("{}: {}", d.code.as_str(), d.message)),
    );
    for note in notes {
        for text in wrap(&note, 40) {
            let _ = writeln!(
                out,
                "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"{FAILED}\">{}</text>",
                c(x0),
                c(row),
                escape(&text)
            );
            row += 14.0;
        }
        row += 4.0;
    }
}

/// The fonts the picture's text is drawn with: the system's faces for the document's families
/// (regular and bold), read into memory once. fontdb keeps a system font as its path and reads
/// the whole file again for every text that uses it (without memory maps): 2,000 labels made
/// a large picture take seconds. Without such a face, any one the system has; without fonts,
/// none (the picture without text).
#[cfg(feature = "png")]
fn fonts() -> resvg::usvg::fontdb::Database {
    use resvg::usvg::fontdb::{Database, Family, Query, Source, Weight};
    let mut system = Database::new();
    system.load_system_fonts();
    let families = [
        Family::Name("DejaVu Sans"),
        Family::Name("Verdana"),
        Family::SansSerif,
    ];
    let mut chosen = Vec::new();
    for weight in [Weight::NORMAL, Weight::BOLD] {
        let query = Query {
            families: &families,
            weight,
            ..Query::default()
        };
        if let Some(id) = system
            .query(&query)
            .or_else(|| system.faces().next().map(|f| f.id))
        {
            if !chosen.contains(&id) {
                chosen.push(id);
            }
        }
    }
    let mut db = Database::new();
    for id in chosen {
        match system.face_source(id) {
            Some((Source::File(path), _)) => {
                if let Ok(bytes) = std::fs::read(path) {
                    db.load_font_data(bytes);
                }
            }
            Some((source, _)) => {
                db.load_font_source(source);
            }
            None => {}
        }
    }
    let family = db
        .faces()
        .next()
        .and_then(|f| f.families.first())
        .map(|f| f.0.clone());
    if let Some(family) = family {
        db.set_sans_serif_family(family);
    }
    db
}

/// The most pixels a PNG may have (256 MB of pixmap).
#[cfg(feature = "png")]
pub const MAX_PIXELS: u64 = 64_000_000;

/// The document rasterised to PNG at `zoom` pixels per unit, with the system's fonts for its
/// text (none found: the picture without text).
#[cfg(feature = "png")]
pub fn png(svg: &str, zoom: f32) -> Result<Vec<u8>, String> {
    let options = resvg::usvg::Options {
        fontdb: std::sync::Arc::new(fonts()),
        ..Default::default()
    };
    let tree = resvg::usvg::Tree::from_str(svg, &options).map_err(|e| e.to_string())?;
    let size = tree.size();
    let (w, h) = (
        (size.width() * zoom).ceil() as u32,
        (size.height() * zoom).ceil() as u32,
    );
    let too_large = || format!("a picture of {w} × {h} pixels is too large (at most {MAX_PIXELS})");
    if u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(too_large());
    }
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(too_large)?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(zoom, zoom),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture_of(text: &str) -> String {
        let source = crate::source::Source::new("t.mesh", text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let model = c.model.expect("model");
        let layouts = match &c.corners {
            Some(corners) => crate::solution::layout_of_surface(&model, corners),
            None => vec![None; model.surfaces.len()],
        };
        svg(&Picture {
            model: &model,
            layouts,
            solved: c.corners.as_ref().zip(c.assignment.as_ref()),
            errors: Vec::new(),
            title: "t <&>",
        })
    }

    #[test]
    fn curves_in_space_without_surfaces_are_drawn_from_above() {
        let svg = picture_of("vertex a (0, 0, 0)\nvertex b (1, 2, 3)\ncurve ab a -> b soft 4\n");
        // The title is escaped; the curve and its three interior nodes are there.
        assert!(svg.contains(">t &lt;&amp;&gt;</text>"), "{svg}");
        assert_eq!(group(&svg, "nodes").matches("<circle").count(), 3);
        assert_eq!(group(&svg, "curves").matches("<path").count(), 1);
    }

    #[test]
    fn a_3d_model_gets_one_panel_per_surface() {
        let svg = picture_of(&super::super::tests::example("box"));
        // Six faces, each with its own four sides and its own grid with four corners.
        assert_eq!(svg.matches("stroke-width=\"6\"").count(), 24);
        assert_eq!(group(&svg, "corners").matches("<rect").count(), 24);
        assert_eq!(svg.matches(", min SJ 1.000").count(), 6);
    }

    fn group<'a>(svg: &'a str, class: &str) -> &'a str {
        let start = svg.find(&format!("<g class=\"{class}\"")).expect("group");
        let end = svg[start..].find("</g>").expect("closed");
        &svg[start..start + end]
    }

    #[test]
    fn long_messages_wrap_on_words() {
        assert_eq!(
            wrap("no choice of corners lets `plate` be mapped", 20),
            ["no choice of corners", "lets `plate` be", "mapped"]
        );
        assert_eq!(c(-0.001), "0.00");
        assert_eq!(
            centroid(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]),
            [1.0, 1.0]
        );
    }
}
