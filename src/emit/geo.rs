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
//! * a map whose corners sit on mesh nodes (a disk bounded by one circle, a union of circles)
//!   gets a point on each corner node, where gmsh's uniform spacing puts that node (fraction
//!   k / n of the curve's length; on a `Circle` that is the angle at k / n); its curves are cut
//!   there into pieces whose counts add up to the curve's (a curve two surfaces share is cut at
//!   both surfaces' corners, and both loops list the same pieces), and those points are the
//!   corners of its `Transfinite Surface`;
//! * mapped surfaces get `Transfinite Surface {..} = {corners}`; every surface gets
//!   `Recombine Surface`; unstructured ones are meshed with Delaunay (`Mesh.Algorithm = 5`) and
//!   blossom recombination, with sizes taken from the boundary only; blossom can leave a few
//!   triangles there, so the header says the file cannot guarantee all quads on those
//!   surfaces and that `meshc-gmsh` (which removes them, every count kept) does;
//! * a triangle primitive that is one disk for gmsh is written as three transfinite quads that
//!   meet at a centre point (the primitive's own decomposition, [`TriangleSplit`]): its sides
//!   are cut on the nodes where the quads meet, like corners on mesh nodes, and its
//!   `Physical Surface` (and any `Surface Loop`) lists the three; blossom left triangles on
//!   such surfaces;
//! * a submapped surface whose (i, j) layout cuts into rectangles
//!   ([`solution::submap`](crate::solution::submap)) is written as one transfinite
//!   `Plane Surface` per rectangle: each cut a `Line`, or a `BSpline` through the points the
//!   boundary interpolates (tripled, so exactly that polyline), cut again where another cut
//!   ends on it or a rectangle has a corner, its boundary curves cut at the rectangles' corners like
//!   corners on mesh nodes, and its `Physical Surface` lists them all;
//! * `Physical Curve("name")` and `Physical Surface("name")` name every curve and surface.
//!
//! gmsh meshes a `Transfinite Surface` by transfinite (Coons) interpolation of its four sides
//! with no smoothing, so a map whose side runs over a reflex vertex (an L-shape) folds.
//! [`fold_warnings`](crate::solution::folds::fold_warnings) builds the same patch on the same nodes and warns (`W0601`) for every
//! mapped surface whose patch has a folded or non-convex cell; the file is written anyway. The
//! patch is [`solution::preview`](crate::solution::preview)'s, on [`corners::tfi`](crate::corners::tfi).

use crate::corners::{Corners, Layout, LayoutKind};
use crate::intervals::Assignment;
use crate::model::geometry::{add, distance, rotate, scale, Shape, Vec3};
use crate::model::{CurveId, Model, Surface};
use crate::solution::preview::{one_disk_for_gmsh, triangle_split, TriangleSplit};
use crate::solution::submap::{
    submap_geometry, submap_layout, PatchNode, PatchPiece, SubmapGeometry, SubmapLayout,
};
use crate::solution::{layout_of_surface, surface_sides, CornerAt};
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::PI;
use std::fmt::Write;

/// The largest sweep one gmsh `Circle` gets (gmsh needs less than half a turn; a margin keeps
/// its three-point construction well conditioned).
pub const MAX_PIECE_SWEEP: f64 = 0.9 * PI;

/// Samples per full turn when an arc has to be written as a spline.
const SPLINE_SAMPLES_PER_TURN: f64 = 64.0;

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

/// Where the script goes: `write!` into any `io::Write` as the script is produced (a large
/// model's script is never held whole). The first error is kept and later writes are skipped.
struct Sink<'w> {
    out: &'w mut dyn std::io::Write,
    error: Option<std::io::Error>,
}

impl std::fmt::Write for Sink<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        if self.error.is_some() {
            return Err(std::fmt::Error);
        }
        self.out.write_all(s.as_bytes()).map_err(|e| {
            self.error = Some(e);
            std::fmt::Error
        })
    }
}

impl Sink<'_> {
    fn push_str(&mut self, s: &str) {
        let _ = self.write_str(s);
    }

    fn push(&mut self, c: char) {
        self.push_str(c.encode_utf8(&mut [0; 4]));
    }
}

/// The script being written, and the tags handed out so far.
struct Geo<'w> {
    out: Sink<'w>,
    next_point: usize,
    next_curve: usize,
    next_loop: usize,
    size: f64,
}

impl Geo<'_> {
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

/// One model curve as written: its pieces, and the point at every node where a piece ends
/// (node 0 and n are the curve's vertices).
struct Written {
    pieces: Pieces,
    points: BTreeMap<i64, usize>,
}

/// Where node `k` of `n` sits on the curve: at fraction `k / n` of its length. gmsh spaces a
/// transfinite curve's nodes uniformly in arc length (for a `Circle` that is uniform in angle),
/// so cutting a curve at these points keeps every node where one curve would put it.
fn fraction_of(k: i64, n: i64) -> f64 {
    if n > 0 {
        k as f64 / n as f64
    } else {
        0.0
    }
}

/// A polyline's interior points strictly between fractions `from` and `to` of its length
/// (a point within a billionth of the length of a cut is the cut itself).
fn polyline_between(points: &[Vec3], length: f64, from: f64, to: f64) -> Vec<Vec3> {
    let tolerance = 1e-9 * length;
    let mut at = 0.0;
    let mut inside = Vec::new();
    for w in points.windows(2).take(points.len().saturating_sub(2)) {
        at += distance(w[0], w[1]);
        if length * from + tolerance < at && at < length * to - tolerance {
            inside.push(w[1]);
        }
    }
    inside
}

/// One stretch of the arc that starts at `first`, from angle `from` to `to` with `count`
/// intervals, between points `start` and `end`: `Circle`s cut on the arc's own nodes
/// ([`arc_pieces`]), or one `Spline` when its intervals are too few for that. `center_tag` is
/// the centre's point, written on first use.
fn write_arc(
    geo: &mut Geo,
    (first, center, axis): (Vec3, Vec3, Vec3),
    (from, to): (f64, f64),
    count: i64,
    (start, end): (usize, usize),
    center_tag: &mut Option<usize>,
    pieces: &mut Pieces,
) {
    let stretch = to - from;
    match arc_pieces(stretch, count) {
        Some(counts) => {
            let c = *center_tag.get_or_insert_with(|| geo.point(center));
            let mut at = start;
            let mut done = 0;
            for (k, &n) in counts.iter().enumerate() {
                done += n;
                let next = if k + 1 == counts.len() {
                    end
                } else {
                    let angle = from + stretch * done as f64 / count as f64;
                    geo.point(rotate(first, center, axis, angle))
                };
                let t = geo.curve();
                let _ = writeln!(geo.out, "Circle({t}) = {{{at}, {c}, {next}}};");
                pieces.push((t, n));
                at = next;
            }
        }
        None => {
            let _ = writeln!(
                geo.out,
                "// too few intervals to cut this arc on its nodes: a spline through points on it"
            );
            let samples = ((stretch / (2.0 * PI)) * SPLINE_SAMPLES_PER_TURN).ceil() as usize;
            let samples = samples.max(4);
            let mut tags = vec![start];
            for k in 1..samples {
                let angle = from + stretch * k as f64 / samples as f64;
                tags.push(geo.point(rotate(first, center, axis, angle)));
            }
            tags.push(end);
            let t = geo.curve();
            let _ = writeln!(geo.out, "Spline({t}) = {{{}}};", list(&tags));
            pieces.push((t, count));
        }
    }
}

/// Write the curves, each cut at the interior nodes `cuts[curve]` (corners on mesh nodes);
/// returns each model curve as written (no pieces for curves without geometry).
fn write_curves(
    geo: &mut Geo,
    model: &Model,
    intervals: &[i64],
    cuts: &[BTreeSet<i64>],
) -> Vec<Written> {
    let vertex_tag = |v: crate::model::VertexId| v.0 + 1;
    let mut all = Vec::with_capacity(model.curves.len());
    for (i, curve) in model.curves.iter().enumerate() {
        let n = intervals.get(i).copied().unwrap_or(0);
        let (Some(g), Some((from, to))) = (&curve.geometry, curve.ends) else {
            let _ = writeln!(geo.out, "// curve {} has no geometry", curve.name);
            all.push(Written {
                pieces: Vec::new(),
                points: BTreeMap::new(),
            });
            continue;
        };
        let (a, b) = (vertex_tag(from), vertex_tag(to));
        let _ = writeln!(geo.out, "// curve {}: {n} intervals", curve.name);
        let mut bounds = vec![0];
        if let Some(cut) = cuts.get(i).filter(|c| !c.is_empty()) {
            bounds.extend(cut.iter().copied().filter(|&k| 0 < k && k < n));
            let _ = writeln!(
                geo.out,
                "// cut at nodes {} (corners on mesh nodes, or where a triangle's quads meet)",
                list(&bounds[1..])
            );
        }
        bounds.push(n);
        let mut points = BTreeMap::from([(0, a), (n, b)]);
        let mut pieces: Pieces = Vec::new();
        let mut center_tag = None;
        let mut start = a;
        for w in bounds.windows(2) {
            let (k0, k1) = (w[0], w[1]);
            let (f0, f1) = (
                fraction_of(k0, n),
                if k1 == n { 1.0 } else { fraction_of(k1, n) },
            );
            let end = if k1 == n {
                b
            } else {
                let t = geo.point(g.point_at(f1));
                points.insert(k1, t);
                t
            };
            match &g.shape {
                Shape::Line => {
                    let t = geo.curve();
                    let _ = writeln!(geo.out, "Line({t}) = {{{start}, {end}}};");
                    pieces.push((t, k1 - k0));
                }
                Shape::Arc(arc) => {
                    let (center, axis, sweep) = (arc.center, arc.axis, arc.sweep);
                    write_arc(
                        geo,
                        (g.start, center, axis),
                        (sweep * f0, sweep * f1),
                        k1 - k0,
                        (start, end),
                        &mut center_tag,
                        &mut pieces,
                    )
                }
                Shape::Polyline { points } => {
                    let inside = polyline_between(points, g.length, f0, f1);
                    let t = geo.curve();
                    if inside.is_empty() {
                        let _ = writeln!(geo.out, "Line({t}) = {{{start}, {end}}};");
                    } else {
                        let mut tags = vec![start];
                        for p in inside {
                            let tag = geo.point(p);
                            // Tripled: the cubic B-spline passes through it with straight spans.
                            tags.extend([tag, tag, tag]);
                        }
                        tags.push(end);
                        let _ = writeln!(geo.out, "BSpline({t}) = {{{}}};", list(&tags));
                    }
                    pieces.push((t, k1 - k0));
                }
            }
            start = end;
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
        all.push(Written { pieces, points });
    }
    all
}

/// The loops of a surface as gmsh needs them: closed cycles of signed curve tags (the first is
/// the outer boundary), and the curves walked twice (cuts), to be embedded instead.
fn surface_loops(surface: &Surface, curves: &[Written]) -> (Vec<Vec<i64>>, Vec<CurveId>) {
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
        let p = curves
            .get(u.curve.0)
            .map_or(&[][..], |c| c.pieces.as_slice());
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

/// Where the corners of each node-map surface sit, for the surfaces gmsh can map (one loop,
/// no curve walked twice): four corners in walking order, as the solve output names them
/// ([`surface_sides`], which places them with [`nodes::place`](crate::corners::nodes::place)).
/// `None` for every other surface, and when the corners cannot be placed.
fn corners_on_nodes(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
) -> Vec<Option<Vec<CornerAt>>> {
    let layouts = layout_of_surface(model, corners);
    model
        .surfaces
        .iter()
        .zip(layouts)
        .map(|(surface, layout)| {
            let layout = layout?;
            let LayoutKind::NodeMap { .. } = layout.kind else {
                return None;
            };
            if !one_disk_for_gmsh(surface) {
                return None;
            }
            let (at, _) = surface_sides(model, surface, layout, assignment);
            (at.len() == 4).then_some(at)
        })
        .collect()
}

/// Write a triangle surface as three transfinite quads ([`TriangleSplit`]) with gmsh surface
/// tags `tags` (the first is the model surface's own): the centre point, the three interior
/// lines and one `Plane Surface`, `Transfinite Surface` and `Recombine Surface` per quad.
fn write_triangle(
    geo: &mut Geo,
    model: &Model,
    surface: &Surface,
    curves: &[Written],
    split: &TriangleSplit,
    split_points: &[usize],
    tags: [usize; 3],
) {
    let _ = writeln!(
        geo.out,
        "// surface {}: triangle, as three transfinite quads meeting at a centre point",
        surface.name
    );
    // The outer loop's gmsh pieces with their loop positions.
    let mut pieces: Vec<(i64, i64, i64)> = Vec::new(); // (start, count, signed tag)
    let mut at = 0;
    for u in &surface.outer.uses {
        let p = curves
            .get(u.curve.0)
            .map_or(&[][..], |c| c.pieces.as_slice());
        let walk: Vec<(usize, i64)> = if u.reversed {
            p.iter().rev().copied().collect()
        } else {
            p.to_vec()
        };
        for (t, n) in walk {
            let signed = if u.reversed { -(t as i64) } else { t as i64 };
            pieces.push((at, n, signed));
            at += n;
        }
    }
    let total = at;
    // Pieces from loop position `from` to `to`, walking forward (wrapping).
    let stretch = |from: i64, to: i64| -> Vec<i64> {
        let length = (to - from).rem_euclid(total);
        let mut out = Vec::new();
        let start = pieces
            .iter()
            .position(|&(p, _, _)| p == from.rem_euclid(total));
        if let Some(start) = start {
            let mut walked = 0;
            let mut k = start;
            while walked < length {
                let (_, n, t) = pieces[k % pieces.len()];
                out.push(t);
                walked += n;
                k += 1;
            }
        }
        out
    };
    let splits_at: [i64; 3] = [0, 1, 2].map(|k| split.corners[k] + split.ks[(k + 2) % 3]);
    // The centre: the mean of the three split points (they lie on the boundary).
    let mut centre = [0.0; 3];
    for at in &split.splits {
        let q = match *at {
            CornerAt::Vertex(v) => model.vertex(v).position,
            CornerAt::Node { curve, node } => {
                let c = model.curve(curve);
                let n = curves
                    .get(curve.0)
                    .map_or(1, |w| w.pieces.iter().map(|&(_, n)| n).sum::<i64>());
                c.geometry
                    .as_ref()
                    .map_or([0.0; 3], |g| g.point_at(fraction_of(node, n)))
            }
        };
        centre = add(centre, scale(q, 1.0 / 3.0));
    }
    let o = geo.point(centre);
    let mut lines = [0usize; 3];
    for k in 0..3 {
        let t = geo.curve();
        let _ = writeln!(geo.out, "Line({t}) = {{{}, {o}}};", split_points[k]);
        let _ = writeln!(geo.out, "Transfinite Curve {{{t}}} = {};", split.ks[k] + 1);
        lines[k] = t;
    }
    let corner_point = |k: usize| {
        surface
            .outer
            .uses
            .iter()
            .scan(0i64, |acc, u| {
                let here = *acc;
                *acc += curves
                    .get(u.curve.0)
                    .map_or(0, |c| c.pieces.iter().map(|&(_, n)| n).sum::<i64>());
                Some((here, u.start.0 + 1))
            })
            .find(|&(p, _)| p == split.corners[k])
            .map_or(0, |(_, t)| t)
    };
    for k in 0..3 {
        // Quad at corner k: corner → split of side k → centre → split of side k − 1 → corner.
        let prev = (k + 2) % 3;
        let mut loop_tags = stretch(split.corners[k], splits_at[k]);
        loop_tags.push(lines[k] as i64);
        loop_tags.push(-(lines[prev] as i64));
        loop_tags.extend(stretch(splits_at[prev], split.corners[k]));
        let l = geo.next_loop;
        geo.next_loop += 1;
        let t = tags[k];
        let _ = writeln!(geo.out, "Curve Loop({l}) = {{{}}};", list(&loop_tags));
        let _ = writeln!(geo.out, "Plane Surface({t}) = {{{l}}};");
        let _ = writeln!(
            geo.out,
            "Transfinite Surface {{{t}}} = {{{}, {}, {o}, {}}};",
            corner_point(k),
            split_points[k],
            split_points[prev]
        );
        let _ = writeln!(geo.out, "Recombine Surface {{{t}}};");
    }
}

/// How a submapped surface's patches are written: per cut, the nodes it is cut at (its ends,
/// where another cut ends on it, a patch corner on it); per patch, its loop as (gmsh pieces of
/// boundary curves, signed) or (cut, from node, to node) stretches between those nodes.
struct SubmapPlan {
    cut_splits: Vec<BTreeSet<i64>>,
    loops: Vec<Vec<LoopPart>>,
}

enum LoopPart {
    Curve(i64),
    Cut { cut: usize, from: i64, to: i64 },
}

/// The gmsh pieces of `curve` from node `from` to node `to` (signed, in walking order), or
/// `None` when the curve is not cut at both.
fn curve_stretch(curves: &[Written], curve: CurveId, from: i64, to: i64) -> Option<Vec<i64>> {
    let w = curves.get(curve.0)?;
    let (lo, hi) = (from.min(to), from.max(to));
    let mut at = 0;
    let mut out = Vec::new();
    let (mut starts, mut ends) = (false, false);
    for &(t, n) in &w.pieces {
        if at >= lo && at + n <= hi {
            starts |= at == lo;
            ends |= at + n == hi;
            out.push(t as i64);
        }
        at += n;
    }
    if !starts || !ends {
        return None;
    }
    if from > to {
        out.reverse();
        out.iter_mut().for_each(|t| *t = -*t);
    }
    Some(out)
}

/// The [`SubmapPlan`] of a laid-out submap, or `None` when a patch side does not start and end
/// where the curves were cut (then the surface is written unstructured).
fn plan_submap(layout: &SubmapLayout, curves: &[Written]) -> Option<SubmapPlan> {
    if layout.patches.is_empty() {
        return None;
    }
    let cut_splits = layout.cut_splits();
    let mut loops = Vec::with_capacity(layout.patches.len());
    for p in &layout.patches {
        let mut parts = Vec::new();
        for piece in p.sides.iter().flat_map(|s| &s.pieces) {
            match *piece {
                PatchPiece::Boundary(ref b) => parts.extend(
                    curve_stretch(curves, b.curve, b.from_node, b.to_node)?
                        .into_iter()
                        .map(LoopPart::Curve),
                ),
                PatchPiece::Cut {
                    cut,
                    from_node,
                    to_node,
                } => {
                    let splits = cut_splits.get(cut)?;
                    if !splits.contains(&from_node) || !splits.contains(&to_node) {
                        return None;
                    }
                    parts.push(LoopPart::Cut {
                        cut,
                        from: from_node,
                        to: to_node,
                    });
                }
            }
        }
        loops.push(parts);
    }
    Some(SubmapPlan { cut_splits, loops })
}

/// Write a laid-out submap as one transfinite surface per patch with gmsh surface tags `tags`
/// (the first is the model surface's own): the cuts as `Line`s between their split points,
/// then per patch its `Curve Loop`, `Plane Surface`, `Transfinite Surface` on its four corners
/// and `Recombine Surface`.
fn write_submap(
    geo: &mut Geo,
    surface: &Surface,
    (layout, geometry): (&SubmapLayout, &SubmapGeometry),
    plan: &SubmapPlan,
    curves: &[Written],
    tags: &[usize],
) {
    let _ = writeln!(
        geo.out,
        "// surface {}: submap, as {} transfinite patches between {} cuts",
        surface.name,
        layout.patches.len(),
        layout.cuts.len()
    );
    let boundary_point = |at: &CornerAt| match *at {
        CornerAt::Vertex(v) => v.0 + 1,
        CornerAt::Node { curve, node } => curves
            .get(curve.0)
            .and_then(|w| w.points.get(&node).copied())
            .unwrap_or(0),
    };
    // Per cut, the point at each split node, and its lines (from node, to node, tag).
    let mut points: Vec<BTreeMap<i64, usize>> = Vec::with_capacity(layout.cuts.len());
    let mut lines: Vec<Vec<(i64, i64, usize)>> = Vec::with_capacity(layout.cuts.len());
    for (c, cut) in layout.cuts.iter().enumerate() {
        let mut at = BTreeMap::new();
        for &k in &plan.cut_splits[c] {
            let end = |n: &PatchNode, points: &[BTreeMap<i64, usize>]| match n {
                PatchNode::Boundary(b) => boundary_point(b),
                PatchNode::Cut { cut, node } => points
                    .get(*cut)
                    .and_then(|p| p.get(node).copied())
                    .unwrap_or(0),
            };
            let tag = if k == 0 {
                end(&cut.start, &points)
            } else if k == cut.intervals {
                end(&cut.end, &points)
            } else {
                geo.point(geometry.cut_points[c][k as usize])
            };
            at.insert(k, tag);
        }
        let splits: Vec<i64> = plan.cut_splits[c].iter().copied().collect();
        let mut own = Vec::new();
        for w in splits.windows(2) {
            let t = geo.curve();
            let (k0, k1) = (w[0] as usize, w[1] as usize);
            // Straight: a `Line`; else the polyline of the points the boundary interpolates,
            // one `BSpline` with each interior point tripled (exactly the polyline).
            let controls = &geometry.cut_controls[c][k0..=k1];
            let (a, b) = (controls[0], controls[controls.len() - 1]);
            let length = distance(a, b);
            let straight = controls[1..controls.len() - 1].iter().all(|&p| {
                let along = crate::model::geometry::sub(p, a);
                let chord = crate::model::geometry::sub(b, a);
                let off = crate::model::geometry::cross(along, chord);
                crate::model::geometry::dot(off, off).sqrt() <= 1e-9 * length * length
            });
            if straight {
                let _ = writeln!(geo.out, "Line({t}) = {{{}, {}}};", at[&w[0]], at[&w[1]]);
            } else {
                let mut tags = vec![at[&w[0]]];
                for &p in &controls[1..controls.len() - 1] {
                    let tag = geo.point(p);
                    tags.extend([tag, tag, tag]);
                }
                tags.push(at[&w[1]]);
                let _ = writeln!(geo.out, "BSpline({t}) = {{{}}};", list(&tags));
            }
            let _ = writeln!(geo.out, "Transfinite Curve {{{t}}} = {};", w[1] - w[0] + 1);
            own.push((w[0], w[1], t));
        }
        points.push(at);
        lines.push(own);
    }
    for ((patch, parts), &tag) in layout.patches.iter().zip(&plan.loops).zip(tags) {
        let mut loop_tags: Vec<i64> = Vec::new();
        for part in parts {
            match *part {
                LoopPart::Curve(t) => loop_tags.push(t),
                LoopPart::Cut { cut, from, to } => {
                    let (lo, hi) = (from.min(to), from.max(to));
                    let mut run: Vec<i64> = lines[cut]
                        .iter()
                        .filter(|&&(a, b, _)| a >= lo && b <= hi)
                        .map(|&(_, _, t)| t as i64)
                        .collect();
                    if from > to {
                        run.reverse();
                        run.iter_mut().for_each(|t| *t = -*t);
                    }
                    loop_tags.extend(run);
                }
            }
        }
        let corner_points: Vec<usize> = patch
            .corners
            .iter()
            .map(|c| match c {
                PatchNode::Boundary(b) => boundary_point(b),
                PatchNode::Cut { cut, node } => points[*cut].get(node).copied().unwrap_or(0),
            })
            .collect();
        let l = geo.next_loop;
        geo.next_loop += 1;
        let (a, b) = patch.size();
        let _ = writeln!(geo.out, "Curve Loop({l}) = {{{}}};", list(&loop_tags));
        let _ = writeln!(geo.out, "Plane Surface({tag}) = {{{l}}};");
        let _ = writeln!(
            geo.out,
            "Transfinite Surface {{{tag}}} = {{{}}}; // {a} x {b}",
            list(corner_points)
        );
        let _ = writeln!(geo.out, "Recombine Surface {{{tag}}};");
    }
}

/// The `.geo` script as text (for tests and small models; the CLI streams with [`write`]).
pub fn render(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    source_name: &str,
) -> String {
    let mut out = Vec::new();
    write(model, corners, assignment, source_name, &mut out)
        .expect("writing to memory cannot fail");
    String::from_utf8(out).expect("the script is UTF-8")
}

/// Write the `.geo` script to `out` as it is produced.
pub fn write(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    source_name: &str,
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    let mut geo = Geo {
        out: Sink { out, error: None },
        next_point: model.vertices.len() + 1,
        next_curve: 1,
        next_loop: 1,
        size: model.size,
    };
    write_header_and_points(&mut geo, model, source_name);
    let node_corners = corners_on_nodes(model, corners, assignment);
    let layouts = layout_of_surface(model, corners);
    let triangles: Vec<Option<TriangleSplit>> = model
        .surfaces
        .iter()
        .zip(&layouts)
        .map(|(surface, layout)| triangle_split(model, (surface, (*layout)?), assignment))
        .collect();
    let submaps: Vec<Option<(SubmapLayout, SubmapGeometry)>> = model
        .surfaces
        .iter()
        .zip(&layouts)
        .map(|(surface, layout)| {
            let l = submap_layout(model, surface, (*layout)?, &assignment.values).ok()?;
            let g = submap_geometry(model, surface, &l, &assignment.values)?;
            Some((l, g))
        })
        .collect();
    let mut cuts = vec![BTreeSet::new(); model.curves.len()];
    let split_points = triangles.iter().flatten().flat_map(|t| t.splits.iter());
    let patch_corners = submaps
        .iter()
        .flatten()
        .flat_map(|(l, _)| l.patches.iter().flat_map(|p| p.corners.iter()))
        .filter_map(|c| match c {
            PatchNode::Boundary(at) => Some(at),
            PatchNode::Cut { .. } => None,
        });
    for at in node_corners
        .iter()
        .flatten()
        .flatten()
        .chain(split_points)
        .chain(patch_corners)
    {
        if let CornerAt::Node { curve, node } = at {
            if let Some(cut) = cuts.get_mut(curve.0) {
                cut.insert(*node);
            }
        }
    }
    let curves = write_curves(&mut geo, model, &assignment.intervals, &cuts);
    geo.out.push('\n');
    // The gmsh surfaces of each model surface: its own tag, and for a triangle split into
    // three quads two more after every model surface's.
    let mut surface_tags: Vec<Vec<usize>> = (1..=model.surfaces.len()).map(|t| vec![t]).collect();
    let mut next_surface = model.surfaces.len() + 1;
    for (s, surface) in model.surfaces.iter().enumerate() {
        let tag = s + 1;
        let Some(layout) = layouts[s] else {
            let _ = writeln!(geo.out, "// surface {} has no layout", surface.name);
            continue;
        };
        if let Some(split) = &triangles[s] {
            let point = |at: &CornerAt| match at {
                CornerAt::Vertex(v) => Some(v.0 + 1),
                CornerAt::Node { curve, node } => curves.get(curve.0)?.points.get(node).copied(),
            };
            let points: Option<Vec<usize>> = split.splits.iter().map(point).collect();
            if let Some(points) = points {
                let extra = [next_surface, next_surface + 1];
                next_surface += 2;
                write_triangle(
                    &mut geo,
                    model,
                    surface,
                    &curves,
                    split,
                    &points,
                    [tag, extra[0], extra[1]],
                );
                surface_tags[s] = vec![tag, extra[0], extra[1]];
                continue;
            }
        }
        if let Some((l, g)) = &submaps[s] {
            if let Some(plan) = plan_submap(l, &curves) {
                let mut tags = vec![tag];
                tags.extend(next_surface..next_surface + l.patches.len() - 1);
                next_surface += l.patches.len() - 1;
                write_submap(&mut geo, surface, (l, g), &plan, &curves, &tags);
                surface_tags[s] = tags;
                continue;
            }
        }
        let (loops, slits) = surface_loops(surface, &curves);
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
                .flat_map(|c| curves[c.0].pieces.iter().map(|&(t, _)| t))
                .collect();
            let _ = writeln!(geo.out, "Curve {{{}}} In Surface {{{tag}}};", list(tags));
        }
        write_transfinite(
            &mut geo,
            tag,
            surface,
            layout,
            node_corners[s].as_deref(),
            &curves,
        );
        let _ = writeln!(geo.out, "Recombine Surface {{{tag}}};");
    }
    geo.out.push('\n');
    let written_volumes = write_volumes(&mut geo, model, &layouts, &surface_tags);
    write_physical_groups(
        &mut geo,
        model,
        &curves,
        &layouts,
        &surface_tags,
        &written_volumes,
    );
    geo.out.error.map_or(Ok(()), Err)
}

/// The script's header (where it comes from, the mesh options) and a `Point` for every vertex
/// a curve with geometry ends at.
fn write_header_and_points(geo: &mut Geo, model: &Model, source_name: &str) {
    let _ = writeln!(
        geo.out,
        "// gmsh geometry written by meshc from {source_name} (see docs/gmsh.md)"
    );
    geo.out.push_str(
        "// Sizes come from the fixed boundary counts only; unstructured surfaces are meshed\n\
         // with Delaunay and blossom recombination, which keeps every curve's count.\n\
         // Blossom cannot always pair every triangle, so this file cannot guarantee all quads\n\
         // on paved (unstructured) surfaces; `meshc-gmsh FILE.geo --keep` does (it removes the\n\
         // triangles left and keeps every count; docs/gmsh.md).\n\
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
}

/// How gmsh meshes the surface `tag` written as a `Plane Surface`: `Transfinite Surface` with
/// its four corners for a map that is one disk for gmsh (`node_corners`: where a node map's
/// corners were placed), else a comment saying why it is meshed unstructured.
fn write_transfinite(
    geo: &mut Geo,
    tag: usize,
    surface: &Surface,
    layout: &Layout,
    node_corners: Option<&[CornerAt]>,
    curves: &[Written],
) {
    // The same test the fold check uses (`mapped_patch`): only a disk gets a transfinite grid.
    let disk = one_disk_for_gmsh(surface);
    match &layout.kind {
        LayoutKind::Map { corners, .. } if disk => {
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
        LayoutKind::NodeMap { .. } if disk => {
            // The corners are the points written where the curves were cut on them.
            let points: Option<Vec<usize>> = node_corners.and_then(|at| {
                at.iter()
                    .map(|c| match c {
                        CornerAt::Vertex(v) => Some(v.0 + 1),
                        CornerAt::Node { curve, node } => {
                            curves.get(curve.0)?.points.get(node).copied()
                        }
                    })
                    .collect()
            });
            match points {
                Some(points) => {
                    let _ = writeln!(
                        geo.out,
                        "Transfinite Surface {{{tag}}} = {{{}}}; // corners on mesh nodes",
                        list(points)
                    );
                }
                None => {
                    let _ = writeln!(
                        geo.out,
                        "// its corners could not be placed on nodes: meshed unstructured with the same counts"
                    );
                }
            }
        }
        LayoutKind::NodeMap { .. } => {
            let _ = writeln!(
                geo.out,
                "// not a disk for gmsh (holes or cuts): meshed unstructured with the same counts"
            );
        }
        LayoutKind::Submap { .. } => {
            let _ = writeln!(
                geo.out,
                "// submapped in meshc, but its (i, j) layout cuts into no rectangles: gmsh meshes it unstructured with the same counts"
            );
        }
        LayoutKind::Triangle { .. } | LayoutKind::Pave => {}
    }
}

/// `Physical Curve`, `Physical Surface` and `Physical Volume`, named as in the model, for every
/// curve, laid-out surface and written volume.
fn write_physical_groups(
    geo: &mut Geo,
    model: &Model,
    curves: &[Written],
    layouts: &[Option<&Layout>],
    surface_tags: &[Vec<usize>],
    written_volumes: &[usize],
) {
    for (i, curve) in model.curves.iter().enumerate() {
        if !curves[i].pieces.is_empty() {
            let _ = writeln!(
                geo.out,
                "Physical Curve(\"{}\") = {{{}}};",
                curve.name,
                list(curves[i].pieces.iter().map(|&(t, _)| t))
            );
        }
    }
    for (s, surface) in model.surfaces.iter().enumerate() {
        if layouts[s].is_some() {
            let _ = writeln!(
                geo.out,
                "Physical Surface(\"{}\") = {{{}}};",
                surface.name,
                list(&surface_tags[s])
            );
        }
    }
    for &v in written_volumes {
        let _ = writeln!(
            geo.out,
            "Physical Volume(\"{}\") = {{{}}};",
            model.volumes[v].name,
            v + 1
        );
    }
}

/// Write each volume whose surfaces close into one shell as a `Surface Loop` (a surface that
/// faces against the rest is listed negated) and a `Volume` (tag = volume index + 1), and a
/// hexable volume of six mapped surfaces whose corners make a cube as a `Transfinite Volume`
/// ([`cube_corners`]). Returns the indices of the volumes written.
fn write_volumes(
    geo: &mut Geo,
    model: &Model,
    layouts: &[Option<&Layout>],
    surface_tags: &[Vec<usize>],
) -> Vec<usize> {
    let mut written = Vec::new();
    for (v, volume) in model.volumes.iter().enumerate() {
        let shell = crate::model::shell::analyze(model, crate::model::VolumeId(v));
        let hexable = volume.hexable.is_some();
        if volume.surfaces.is_empty() || !shell.closed() || shell.twisted.is_some() {
            let _ = writeln!(
                geo.out,
                "// volume {}: not written, its surfaces do not close into one shell\n",
                volume.name
            );
            continue;
        }
        let _ = writeln!(
            geo.out,
            "// volume {}{}: a closed shell of {} surfaces",
            volume.name,
            if hexable { " (hexable)" } else { "" },
            volume.surfaces.len()
        );
        let t = geo.next_loop;
        geo.next_loop += 1;
        let tags = volume
            .surfaces
            .iter()
            .zip(&shell.agrees)
            .flat_map(|(s, &agrees)| {
                let sign = if agrees { 1 } else { -1 };
                surface_tags[s.0].iter().map(move |&t| sign * t as i64)
            });
        let _ = writeln!(geo.out, "Surface Loop({t}) = {{{}}};", list(tags));
        let _ = writeln!(geo.out, "Volume({}) = {{{t}}};", v + 1);
        let cube = hexable
            .then(|| cube_corners(model, layouts, &volume.surfaces))
            .flatten();
        match cube {
            Some(points) => {
                let _ = writeln!(
                    geo.out,
                    "Transfinite Volume {{{}}} = {{{}}};",
                    v + 1,
                    list(points.iter().map(|p| p.0 + 1))
                );
            }
            None if hexable => {
                let _ = writeln!(
                    geo.out,
                    "// not six mapped faces on eight corners: gmsh meshes it with tetrahedra and pyramids, though a compatible hex mesh exists (Theorem 1)"
                );
            }
            None => {}
        }
        geo.out.push('\n');
        written.push(v);
    }
    written
}

/// The eight corners of a volume gmsh can mesh as a `Transfinite Volume`, in gmsh's order (the
/// first face's four corners, then the corner across the volume from each): six surfaces, each
/// mapped on four vertex corners with one loop, whose corners are eight vertices each on
/// three faces, joined like a cube's. `None` otherwise.
fn cube_corners(
    model: &Model,
    layouts: &[Option<&Layout>],
    surfaces: &[crate::model::SurfaceId],
) -> Option<Vec<crate::model::VertexId>> {
    use crate::model::VertexId;
    if surfaces.len() != 6 {
        return None;
    }
    let mut faces: Vec<[VertexId; 4]> = Vec::with_capacity(6);
    for &s in surfaces {
        let surface = model.surface(s);
        let LayoutKind::Map { corners: at, .. } = layouts.get(s.0).copied().flatten()?.kind else {
            return None;
        };
        if !one_disk_for_gmsh(surface) {
            return None;
        }
        let uses = &surface.outer.uses;
        faces.push(at.map(|k| uses[k].start));
    }
    // Corner edges: consecutive corners of each face; each must be on exactly two faces.
    let mut edges: BTreeMap<(VertexId, VertexId), usize> = BTreeMap::new();
    for f in &faces {
        for k in 0..4 {
            let (a, b) = (f[k], f[(k + 1) % 4]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    if edges.len() != 12 || edges.values().any(|&n| n != 2) {
        return None;
    }
    let mut neighbours: BTreeMap<VertexId, Vec<VertexId>> = BTreeMap::new();
    for &(a, b) in edges.keys() {
        neighbours.entry(a).or_default().push(b);
        neighbours.entry(b).or_default().push(a);
    }
    if neighbours.len() != 8 || neighbours.values().any(|n| n.len() != 3) {
        return None;
    }
    let bottom = faces[0];
    let mut top = Vec::with_capacity(4);
    for c in bottom {
        let up: Vec<VertexId> = neighbours[&c]
            .iter()
            .copied()
            .filter(|n| !bottom.contains(n))
            .collect();
        if up.len() != 1 {
            return None;
        }
        top.push(up[0]);
    }
    let mut sorted_top = top.clone();
    sorted_top.sort();
    sorted_top.dedup();
    let is_face = faces.iter().any(|f| {
        let mut g = f.to_vec();
        g.sort();
        g == sorted_top
    });
    if sorted_top.len() != 4 || !is_face {
        return None;
    }
    Some(bottom.iter().copied().chain(top).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codes::Code;
    use crate::diagnostic::Diagnostic;
    use crate::solution::folds::{fold_warnings, gmsh_worst_sine};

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
    fn nodes_sit_at_their_fraction_of_the_length() {
        use crate::model::geometry::Geometry;
        let line = Geometry::line([0.0; 3], [4.0, 0.0, 0.0]).unwrap();
        assert_eq!(line.point_at(fraction_of(3, 8)), [1.5, 0.0, 0.0]);
        // A circle: node 1 of 4 a quarter turn on, counter-clockwise.
        let circle = Geometry::circle([1.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        let p = circle.point_at(fraction_of(1, 4));
        assert!(p[0].abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12, "{p:?}");
        // A polyline of length 4: node 3 of 8 lies past its bend at length 1.
        let bent = vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 3.0, 0.0]];
        let polyline = Geometry::polyline(bent.clone()).unwrap();
        assert_eq!(polyline.point_at(fraction_of(3, 8)), [1.0, 0.5, 0.0]);
        assert_eq!(fraction_of(2, 0), 0.0);
        // Its bend is inside the first half, not the second; a cut on the bend keeps it out.
        assert_eq!(polyline_between(&bent, 4.0, 0.0, 0.5), vec![bent[1]]);
        assert!(polyline_between(&bent, 4.0, 0.5, 1.0).is_empty());
        assert!(polyline_between(&bent, 4.0, 0.25, 1.0).is_empty());
        assert!(polyline_between(&bent, 4.0, 0.0, 0.25).is_empty());
    }

    /// The warnings `--emit geo` adds for an example, and the worst sine of each mapped
    /// surface's patch.
    fn folds_of(example: &str) -> (Vec<Diagnostic>, Vec<(String, f64)>, crate::source::Source) {
        let path = format!("{}/examples/{example}.mesh", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("example readable");
        let source = crate::source::Source::new(path, text);
        let compiled = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let (model, corners, assignment) = (
            compiled.model.expect("model"),
            compiled.corners.expect("corners"),
            compiled.assignment.expect("assignment"),
        );
        let sines = crate::solution::layouts(&model, &corners)
            .filter_map(|(s, l)| {
                gmsh_worst_sine(&model, (s, l), &assignment).map(|w| (s.name.to_string(), w))
            })
            .collect();
        (fold_warnings(&model, &corners, &assignment), sines, source)
    }

    #[test]
    fn node_maps_and_the_plate_do_not_fold() {
        for (example, surface, kind) in [
            ("disk", "disk", "node map"),
            ("circle-union", "lens_union", "node map"),
            ("plate", "plate", "map"),
        ] {
            let (warnings, sines, _) = folds_of(example);
            assert!(warnings.is_empty(), "{example}: {warnings:?}");
            // The patch was built (a mapped disk for gmsh) and is well clear of folding.
            let worst = sines.iter().find(|(n, _)| n == surface).map(|(_, w)| *w);
            assert!(
                worst.is_some_and(|w| w > 0.1),
                "{example} ({kind}): worst sine {worst:?}"
            );
        }
    }

    #[test]
    fn the_l_bracket_folds_at_its_reflex_vertex() {
        let (warnings, sines, source) = folds_of("l-bracket");
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        let w = &warnings[0];
        assert_eq!(w.code, Code::W0601);
        assert_eq!(w.severity, crate::diagnostic::Severity::Warning);
        assert_eq!(
            w.message,
            "gmsh's transfinite mesh of `bracket` folds near `inner`"
        );
        assert_eq!(source.slice(w.primary.span), "bracket");
        assert_eq!(w.secondary.len(), 1);
        assert_eq!(source.slice(w.secondary[0].span), "inner");
        assert!(w.help.as_deref().is_some_and(|h| h.contains("`submap`")));
        // gmsh 4.15 measures the same worst corner sine on its mesh: -0.6247.
        let worst = sines[0].1;
        assert!((worst + 0.6247).abs() < 1e-3, "{worst}");
    }

    fn geo_of(text: &str) -> String {
        let source = crate::source::Source::new("test.mesh", text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let (m, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
        render(&m, &corners, &a, "test.mesh")
    }

    use super::super::tests::example;

    #[test]
    fn a_hexable_box_is_a_transfinite_volume_on_its_cube_corners() {
        let geo = geo_of(&example("box"));
        assert!(geo.contains("Surface Loop(7) = {1, 2, 3, 4, 5, 6};\nVolume(1) = {7};\n"));
        // The bottom face's corners in its loop order (v000 v010 v110 v100), then the vertex
        // above each (v001 v011 v111 v101).
        assert!(
            geo.contains("Transfinite Volume {1} = {1, 4, 3, 2, 5, 8, 7, 6};"),
            "{geo}"
        );
        assert!(geo.contains("Physical Volume(\"box\") = {1};"));
        // Not hexable: the volume, and no transfinite one.
        let plain = geo_of(&example("box").replace("volume box hexable", "volume box"));
        assert!(plain.contains("Volume(1) = {7};") && !plain.contains("Transfinite Volume"));
    }

    #[test]
    fn other_volumes_are_written_without_a_transfinite_volume_and_open_ones_not_at_all() {
        let geo = geo_of(&example("l-block"));
        // The two submapped faces are two patches each (gmsh surfaces 1 and 9, 2 and 10),
        // all in the shell and in their physical surfaces.
        assert!(
            geo.contains("Surface Loop(11) = {1, 9, 2, 10, 3, 4, 5, 6, 7, 8};"),
            "{geo}"
        );
        assert!(
            geo.contains("Physical Surface(\"front\") = {1, 9};"),
            "{geo}"
        );
        assert!(geo.contains("Transfinite Surface {9} = {13, 4, 5, 6}; // 2 x 4"));
        assert!(geo.contains("// not six mapped faces on eight corners"));
        assert!(!geo.contains("Transfinite Volume"));
        let open = example("box")
            .replace("volume box hexable", "volume box")
            .replace("surface top_face    map { loop tx0 ty1 tx1 ty0 }\n", "")
            .replace("surfaces bottom_face top_face", "surfaces bottom_face");
        let geo = geo_of(&open);
        assert!(
            geo.contains("// volume box: not written, its surfaces do not close into one shell")
        );
        assert!(!geo.contains("Volume(") && !geo.contains("Physical Volume"));
        // A face turned round in a plain volume is listed negated.
        let flipped = example("box")
            .replace("volume box hexable", "volume box")
            .replace("loop -by0 -bx1 -by1 -bx0", "loop bx0 by1 bx1 by0");
        assert!(geo_of(&flipped).contains("Surface Loop(7) = {-1, 2, 3, 4, 5, 6};"));
    }

    #[test]
    fn rotation_follows_the_right_hand_rule() {
        let p = rotate([1.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], PI / 2.0);
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12);
        assert_eq!(coordinate(1e-17), "0");
        assert_eq!(coordinate(2.5), "2.5");
    }
}
