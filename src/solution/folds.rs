//! Whether gmsh's transfinite mesh of a mapped surface folds: the worst cell angle of the patch
//! gmsh builds from the assigned counts ([`gmsh_worst_sine`], which `auto`'s revisits read) and
//! the W0601 warning of the `.geo` export ([`fold_warnings`]).
//!
//! In: the model, its corners and an assignment. Out: sines and [`Diagnostic`]s.

use super::preview::{mapped_patch, MappedPatch};
use super::sides::layouts;
use crate::codes::Code;
use crate::corners::tfi;
use crate::corners::{Corners, Layout, LayoutKind};
use crate::diagnostic::Diagnostic;
use crate::intervals::Assignment;
use crate::model::{Model, Surface};
use std::f64::consts::PI;

/// Below this sine a cell angle counts as folded or not convex (0 up to rounding: a cell angle
/// of exactly π, a corner inside a straight stretch, is degenerate).
const FOLDED_SINE: f64 = 1e-9;

/// The smallest sine of any cell angle of gmsh's transfinite mesh of a surface with its layout
/// (the patch's own four corners included, as gmsh's elements have them), or `None` when gmsh
/// does not map it ([`mapped_patch`]). Negative where a cell is folded, at most 0 where one is
/// not convex.
pub fn gmsh_worst_sine(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<f64> {
    worst_cell(model, surface, assignment).map(|(sine, _)| sine)
}

/// [`gmsh_worst_sine`], and the use of the outer loop whose nodes lie nearest to that angle.
fn worst_cell(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<(f64, usize)> {
    let MappedPatch {
        nodes,
        lengths,
        corners: p,
        ..
    } = mapped_patch(model, surface, assignment)?;
    let total = nodes.len() as i64;
    let inside = tfi::worst_interior_corner(&nodes, p)?;
    // The corner cells' angles at the patch corners are the boundary's own.
    let at = |x: i64| nodes[x.rem_euclid(total) as usize];
    let (sine, point) = p
        .iter()
        .map(|&x| {
            let o = at(x);
            (tfi::corner_sine(o, at(x + 1), at(x - 1)), o)
        })
        .fold(inside, |w, c| if c.0 < w.0 { c } else { w });
    let far = |q: &[f64; 2]| (q[0] - point[0]).hypot(q[1] - point[1]);
    let nearest = (0..nodes.len()).min_by(|&a, &b| far(&nodes[a]).total_cmp(&far(&nodes[b])))?;
    // The use holding loop node `nearest` (node 0 of a use is its start vertex).
    let mut start = 0;
    let mut near_use = 0;
    for (u, n) in lengths.iter().enumerate() {
        if (start..start + n).contains(&(nearest as i64)) {
            near_use = u;
            break;
        }
        start += n;
    }
    Some((sine, near_use))
}

/// `W0601` for every surface that gmsh will map (`Transfinite Surface`) into a grid with a
/// folded or non-convex cell, on the surface's name; it names the sharpest reflex vertex
/// inside a side, where such a patch folds, when there is one.
pub fn fold_warnings(model: &Model, corners: &Corners, assignment: &Assignment) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (surface, layout) in layouts(model, corners) {
        let Some((worst, near_use)) = worst_cell(model, (surface, layout), assignment) else {
            continue;
        };
        if worst > FOLDED_SINE {
            continue;
        }
        // Reflex vertices that are not corners (a node map has none on vertices).
        let corner_vertices: &[usize] = match &layout.kind {
            LayoutKind::Map { corners, .. } => corners,
            _ => &[],
        };
        let reflex = surface
            .outer
            .uses
            .iter()
            .enumerate()
            .filter(|(k, u)| !corner_vertices.contains(k) && u.angle > PI + 1e-6)
            .map(|(_, u)| u)
            .fold(None::<&crate::model::CurveUse>, |best, u| match best {
                Some(b) if b.angle >= u.angle => Some(b),
                _ => Some(u),
            })
            .and_then(|u| model.vertices.get(u.start.0));
        let name = &surface.name;
        let d = match reflex {
            Some(v) => Diagnostic::at(
                Code::W0601,
                format!(
                    "gmsh's transfinite mesh of `{name}` folds near `{}`",
                    v.name
                ),
                surface.name_span,
                "gmsh maps this surface by pure transfinite interpolation",
            )
            .with_secondary(
                v.name_span,
                "this reflex vertex lies inside a side of the map",
            ),
            None => {
                // No reflex vertex to blame: name the curve nearest the worst cell angle.
                let d = Diagnostic::at(
                    Code::W0601,
                    format!("gmsh's transfinite mesh of `{name}` folds"),
                    surface.name_span,
                    "gmsh maps this surface by pure transfinite interpolation",
                );
                match surface.outer.uses.get(near_use) {
                    Some(u) => {
                        let curve = &model.curve(u.curve).name;
                        Diagnostic {
                            message: format!(
                                "gmsh's transfinite mesh of `{name}` folds near curve `{curve}`"
                            ),
                            ..d
                        }
                        .with_secondary(u.span, "the worst cell of the grid is next to this curve")
                    }
                    None => d,
                }
            }
        };
        let help = match layout.kind {
            LayoutKind::NodeMap { .. } => format!(
                "mesh `{name}` with `pave` instead of `map`: the export writes it as \
                 unstructured quads with the same curve counts"
            ),
            _ => format!(
                "mesh `{name}` with `submap` or `pave` instead of `map`: the export writes a \
                 submap as structured patches between cuts from its reflex vertices, a pave as \
                 unstructured quads, with the same curve counts"
            ),
        };
        out.push(
            d.with_note(format!(
                "its worst cell angle has a sine of {} (at most 0: folded or not convex); \
                 the file is written as asked",
                super::number(worst)
            ))
            .with_help(help),
        );
    }
    out
}
