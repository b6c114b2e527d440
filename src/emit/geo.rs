//! The gmsh `.geo` export (`meshc solve --emit geo`), for gmsh's built-in geometry kernel.
//!
//! In: the model, its corners and an assignment. Out: a `.geo` script that meshes every curve
//! with exactly its assigned intervals and every surface as its scheme says: mapped surfaces as
//! structured (transfinite) quad grids on their corners, the others as unstructured quads with
//! the same boundary counts. The mapping, and why each choice was made, is in `docs/gmsh.md`:
//!
//! * vertices are `Point`s (tag = vertex index + 1); arc centres and the extra points below
//!   follow them;
//! * lines are `Line`s; arcs are `Circle`s, which gmsh only draws below half a turn, so an arc
//!   of more than [`MAX_PIECE_SWEEP`] is split into pieces whose ends sit on the curve's own mesh
//!   nodes (piece counts add up to the curve's and the nodes stay where one curve would put
//!   them); an arc with too few intervals for that becomes one `Spline` through points sampled
//!   on it; a polyline is one `BSpline` whose interior control points are tripled, which makes
//!   a cubic B-spline exactly the polyline (one curve, one transfinite count);
//! * every curve piece gets `Transfinite Curve {..} = n + 1` (nodes = intervals + 1);
//! * each surface is a `Plane Surface` of its loops (outer first, holes after); a curve walked
//!   twice by one surface (a cut that meshc inserted for a hexable volume) is left out of the
//!   loops and embedded with `Curve {..} In Surface {..}`;
//! * mapped surfaces get `Transfinite Surface {..} = {corners}`; every surface gets
//!   `Recombine Surface`; unstructured ones are meshed with Delaunay (`Mesh.Algorithm = 5`) and
//!   blossom recombination, with sizes taken from the boundary only;
//! * `Physical Curve("name")` and `Physical Surface("name")` name every curve and surface.

use crate::corners::{Corners, LayoutKind};
use crate::intervals::Assignment;
use crate::model::geometry::{Shape, Vec3};
use crate::model::{CurveId, Model, Surface};
use std::f64::consts::PI;
use std::fmt::Write;

/// The largest sweep one gmsh `Circle` gets (gmsh needs less than half a turn; a margin keeps
/// its three-point construction well conditioned).
pub const MAX_PIECE_SWEEP: f64 = 0.9 * PI;

/// Samples per full turn when an arc has to be written as a spline.
const SPLINE_SAMPLES_PER_TURN: f64 = 64.0;

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `p` rotated by `angle` about the unit `axis` through `center` (Rodrigues' formula).
fn rotate(p: Vec3, center: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let v = sub(p, center);
    let (s, c) = angle.sin_cos();
    let r = add(
        add(scale(v, c), scale(cross(axis, v), s)),
        scale(axis, dot(axis, v) * (1.0 - c)),
    );
    add(center, r)
}

/// A coordinate as gmsh reads it: plain decimal, rounding noise below 1e-12 shown as 0.
fn coordinate(v: f64) -> String {
    if v.abs() < 1e-12 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}

/// How an arc of `sweep` radians with `intervals` intervals is cut into gmsh `Circle`s: the
/// interval count of each piece (they add up to `intervals`, each piece sweeps
/// `sweep · count / intervals ≤ MAX_PIECE_SWEEP`), or `None` when even one interval per piece
/// sweeps too far.
pub fn arc_pieces(sweep: f64, intervals: i64) -> Option<Vec<i64>> {
    if sweep <= MAX_PIECE_SWEEP {
        return Some(vec![intervals]);
    }
    if intervals < 1 {
        return None;
    }
    // The most intervals one piece may hold.
    let per_piece = ((MAX_PIECE_SWEEP * intervals as f64 / sweep) + 1e-9).floor() as i64;
    if per_piece < 1 {
        return None;
    }
    let pieces = (intervals + per_piece - 1) / per_piece;
    let (q, r) = (intervals / pieces, intervals % pieces);
    Some((0..pieces).map(|k| q + i64::from(k < r)).collect())
}

/// The script being written, and the tags handed out so far.
struct Geo {
    out: String,
    next_point: usize,
    next_curve: usize,
    next_loop: usize,
    size: f64,
}

impl Geo {
    fn point(&mut self, p: Vec3) -> usize {
        let tag = self.next_point;
        self.next_point += 1;
        let _ = writeln!(
            self.out,
            "Point({tag}) = {{{}, {}, {}, {}}};",
            coordinate(p[0]),
            coordinate(p[1]),
            coordinate(p[2]),
            self.size
        );
        tag
    }

    fn curve(&mut self) -> usize {
        let tag = self.next_curve;
        self.next_curve += 1;
        tag
    }
}

fn list(tags: impl IntoIterator<Item = impl std::fmt::Display>) -> String {
    tags.into_iter()
        .map(|t| t.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The gmsh curves of one model curve, in the curve's own direction, with their intervals.
type Pieces = Vec<(usize, i64)>;

/// Write the curves; returns each model curve's pieces (empty for curves without geometry).
fn write_curves(geo: &mut Geo, model: &Model, intervals: &[i64]) -> Vec<Pieces> {
    let vertex_tag = |v: crate::model::VertexId| v.0 + 1;
    let mut all = Vec::with_capacity(model.curves.len());
    for (i, curve) in model.curves.iter().enumerate() {
        let n = intervals.get(i).copied().unwrap_or(0);
        let (Some(g), Some((from, to))) = (&curve.geometry, curve.ends) else {
            let _ = writeln!(geo.out, "// curve {} has no geometry", curve.name);
            all.push(Vec::new());
            continue;
        };
        let (a, b) = (vertex_tag(from), vertex_tag(to));
        let _ = writeln!(geo.out, "// curve {}: {n} intervals", curve.name);
        let mut pieces: Pieces = Vec::new();
        match &g.shape {
            Shape::Line => {
                let t = geo.curve();
                let _ = writeln!(geo.out, "Line({t}) = {{{a}, {b}}};");
                pieces.push((t, n));
            }
            Shape::Arc {
                center,
                axis,
                sweep,
                ..
            } => match arc_pieces(*sweep, n) {
                Some(counts) => {
                    let c = geo.point(*center);
                    let mut start = a;
                    let mut done = 0;
                    for (k, &count) in counts.iter().enumerate() {
                        done += count;
                        let end = if k + 1 == counts.len() {
                            b
                        } else {
                            let angle = sweep * done as f64 / n as f64;
                            geo.point(rotate(g.start, *center, *axis, angle))
                        };
                        let t = geo.curve();
                        let _ = writeln!(geo.out, "Circle({t}) = {{{start}, {c}, {end}}};");
                        pieces.push((t, count));
                        start = end;
                    }
                }
                None => {
                    let _ = writeln!(
                        geo.out,
                        "// too few intervals to cut this arc on its nodes: a spline through points on it"
                    );
                    let samples = ((sweep / (2.0 * PI)) * SPLINE_SAMPLES_PER_TURN).ceil() as usize;
                    let samples = samples.max(4);
                    let mut tags = vec![a];
                    for k in 1..samples {
                        let angle = sweep * k as f64 / samples as f64;
                        tags.push(geo.point(rotate(g.start, *center, *axis, angle)));
                    }
                    tags.push(b);
                    let t = geo.curve();
                    let _ = writeln!(geo.out, "Spline({t}) = {{{}}};", list(&tags));
                    pieces.push((t, n));
                }
            },
            Shape::Polyline { points } => {
                let mut tags = vec![a];
                let inner = points.len().saturating_sub(2);
                for p in points.iter().skip(1).take(inner) {
                    let tag = geo.point(*p);
                    // Tripled: the cubic B-spline passes through it with straight spans.
                    tags.extend([tag, tag, tag]);
                }
                tags.push(b);
                let t = geo.curve();
                let _ = writeln!(geo.out, "BSpline({t}) = {{{}}};", list(&tags));
                pieces.push((t, n));
            }
        }
        for &(t, count) in &pieces {
            if count >= 1 {
                let _ = writeln!(geo.out, "Transfinite Curve {{{t}}} = {};", count + 1);
            } else {
                let _ = writeln!(
                    geo.out,
                    "// curve {} has {count} intervals: gmsh cannot mesh it so",
                    curve.name
                );
            }
        }
        all.push(pieces);
    }
    all
}

/// The loops of a surface as gmsh needs them: closed cycles of signed curve tags (the first is
/// the outer boundary), and the curves walked twice (cuts), to be embedded instead.
fn surface_loops(surface: &Surface, pieces: &[Pieces]) -> (Vec<Vec<i64>>, Vec<CurveId>) {
    let mut count = std::collections::BTreeMap::<CurveId, usize>::new();
    for u in surface.loops().flat_map(|l| &l.uses) {
        *count.entry(u.curve).or_default() += 1;
    }
    let slits: Vec<CurveId> = count
        .iter()
        .filter(|(_, &n)| n > 1)
        .map(|(&c, _)| c)
        .collect();
    let signed = |u: &crate::model::CurveUse| -> Vec<i64> {
        let p = pieces.get(u.curve.0).map_or(&[][..], Vec::as_slice);
        if u.reversed {
            p.iter().rev().map(|&(t, _)| -(t as i64)).collect()
        } else {
            p.iter().map(|&(t, _)| t as i64).collect()
        }
    };
    let mut loops: Vec<Vec<i64>> = Vec::new();
    for l in surface.loops() {
        // A cut opens a nested loop (the hole it reaches) and its way back closes it.
        let mut stack: Vec<(Option<CurveId>, Vec<i64>)> = vec![(None, Vec::new())];
        for u in &l.uses {
            if slits.contains(&u.curve) {
                if stack.len() > 1 && stack.last().is_some_and(|(c, _)| *c == Some(u.curve)) {
                    let (_, closed) = stack.pop().expect("nested loop");
                    if !closed.is_empty() {
                        loops.push(closed);
                    }
                } else {
                    stack.push((Some(u.curve), Vec::new()));
                }
                continue;
            }
            if let Some((_, current)) = stack.last_mut() {
                current.extend(signed(u));
            }
        }
        // Whatever is left (an unbalanced cut would be a model bug) joins the base loop.
        let mut base = Vec::new();
        for (_, part) in stack {
            base.extend(part);
        }
        if !base.is_empty() {
            // The outer loop's base goes first.
            let at = if l.kind == crate::model::LoopKind::Outer {
                0
            } else {
                loops.len()
            };
            loops.insert(at.min(loops.len()), base);
        }
    }
    (loops, slits)
}

/// Render the `.geo` script.
pub fn render(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    source_name: &str,
) -> String {
    let mut geo = Geo {
        out: String::new(),
        next_point: model.vertices.len() + 1,
        next_curve: 1,
        next_loop: 1,
        size: model.size,
    };
    let _ = writeln!(
        geo.out,
        "// gmsh geometry written by meshc from {source_name} (see docs/gmsh.md)"
    );
    geo.out.push_str(
        "// Sizes come from the fixed boundary counts only; unstructured surfaces are meshed\n\
         // with Delaunay and blossom recombination, which keeps every curve's count.\n\
         Mesh.MeshSizeFromPoints = 0;\n\
         Mesh.MeshSizeExtendFromBoundary = 1;\n\
         Mesh.Algorithm = 5;\n\
         Mesh.RecombinationAlgorithm = 1;\n\n",
    );
    let mut used_vertex = vec![false; model.vertices.len()];
    for c in &model.curves {
        if let (Some(_), Some((a, b))) = (&c.geometry, c.ends) {
            used_vertex[a.0] = true;
            used_vertex[b.0] = true;
        }
    }
    for (i, v) in model.vertices.iter().enumerate() {
        if used_vertex[i] {
            let _ = writeln!(
                geo.out,
                "Point({}) = {{{}, {}, {}, {}}}; // {}",
                i + 1,
                coordinate(v.position[0]),
                coordinate(v.position[1]),
                coordinate(v.position[2]),
                geo.size,
                v.name
            );
        }
    }
    geo.out.push('\n');
    let pieces = write_curves(&mut geo, model, &assignment.intervals);
    geo.out.push('\n');
    for (s, surface) in model.surfaces.iter().enumerate() {
        let tag = s + 1;
        let Some(layout) = corners.layouts.iter().find(|l| l.surface.0 == s) else {
            let _ = writeln!(geo.out, "// surface {} has no layout", surface.name);
            continue;
        };
        let (loops, slits) = surface_loops(surface, &pieces);
        let _ = writeln!(
            geo.out,
            "// surface {}: {}",
            surface.name,
            layout.scheme.as_str()
        );
        let mut loop_tags = Vec::new();
        for l in &loops {
            let t = geo.next_loop;
            geo.next_loop += 1;
            let _ = writeln!(geo.out, "Curve Loop({t}) = {{{}}};", list(l));
            loop_tags.push(t);
        }
        let _ = writeln!(geo.out, "Plane Surface({tag}) = {{{}}};", list(&loop_tags));
        if !slits.is_empty() {
            let tags: Vec<usize> = slits
                .iter()
                .flat_map(|c| pieces[c.0].iter().map(|&(t, _)| t))
                .collect();
            let _ = writeln!(geo.out, "Curve {{{}}} In Surface {{{tag}}};", list(tags));
        }
        match &layout.kind {
            LayoutKind::Map { corners, .. } if loops.len() == 1 && slits.is_empty() => {
                let uses = &surface.outer.uses;
                let points: Vec<usize> = corners
                    .iter()
                    .filter_map(|&k| uses.get(k).map(|u| u.start.0 + 1))
                    .collect();
                let _ = writeln!(
                    geo.out,
                    "Transfinite Surface {{{tag}}} = {{{}}};",
                    list(points)
                );
            }
            LayoutKind::Map { .. } => {
                let _ = writeln!(
                    geo.out,
                    "// not a disk for gmsh (holes or cuts): meshed unstructured with the same counts"
                );
            }
            LayoutKind::NodeMap { .. } => {
                let _ = writeln!(
                    geo.out,
                    "// corners on mesh nodes in meshc: gmsh meshes it unstructured with the same counts"
                );
            }
            LayoutKind::Submap { .. } => {
                let _ = writeln!(
                    geo.out,
                    "// submapped in meshc: gmsh meshes it unstructured with the same counts"
                );
            }
            LayoutKind::Triangle { .. } | LayoutKind::Pave => {}
        }
        let _ = writeln!(geo.out, "Recombine Surface {{{tag}}};");
    }
    geo.out.push('\n');
    for (i, curve) in model.curves.iter().enumerate() {
        if !pieces[i].is_empty() {
            let _ = writeln!(
                geo.out,
                "Physical Curve(\"{}\") = {{{}}};",
                curve.name,
                list(pieces[i].iter().map(|&(t, _)| t))
            );
        }
    }
    for (s, surface) in model.surfaces.iter().enumerate() {
        if corners.layouts.iter().any(|l| l.surface.0 == s) {
            let _ = writeln!(
                geo.out,
                "Physical Surface(\"{}\") = {{{}}};",
                surface.name,
                s + 1
            );
        }
    }
    geo.out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_arcs_stay_whole() {
        assert_eq!(arc_pieces(PI / 2.0, 7), Some(vec![7]));
        assert_eq!(arc_pieces(MAX_PIECE_SWEEP, 1), Some(vec![1]));
    }

    #[test]
    fn long_arcs_are_cut_on_their_nodes() {
        // A full circle of 3: three 120° pieces of one interval.
        assert_eq!(arc_pieces(2.0 * PI, 3), Some(vec![1, 1, 1]));
        // Of 4: two intervals would sweep 180°, so four pieces.
        assert_eq!(arc_pieces(2.0 * PI, 4), Some(vec![1, 1, 1, 1]));
        // Of 38: pieces of at most 17 intervals (161°), as even as possible.
        let p = arc_pieces(2.0 * PI, 38).unwrap();
        assert_eq!(p, vec![13, 13, 12]);
        for count in 1..200 {
            for sweep in [1.0, PI, 1.5 * PI, 2.0 * PI - 0.1, 2.0 * PI] {
                let Some(p) = arc_pieces(sweep, count) else {
                    assert!(sweep / count as f64 > MAX_PIECE_SWEEP);
                    continue;
                };
                assert_eq!(p.iter().sum::<i64>(), count);
                assert!(p.iter().all(|&c| c >= 1));
                for &c in &p {
                    assert!(sweep * c as f64 / count as f64 <= MAX_PIECE_SWEEP + 1e-9);
                }
            }
        }
    }

    #[test]
    fn arcs_with_too_few_intervals_are_not_cut() {
        assert_eq!(arc_pieces(2.0 * PI, 2), None);
        assert_eq!(arc_pieces(1.2 * PI, 1), None);
        assert_eq!(arc_pieces(1.2 * PI, 0), None);
    }

    #[test]
    fn rotation_follows_the_right_hand_rule() {
        let p = rotate([1.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], PI / 2.0);
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12);
        assert_eq!(coordinate(1e-17), "0");
        assert_eq!(coordinate(2.5), "2.5");
    }
}
