//! Surface geometry: normals, loop orientation, hexable cuts, interior angles and turning.
//!
//! In: a [`Surface`] whose loops have been walked, and the model's curves with geometry. Out:
//! the surface's unit normal and planarity, its loops reoriented (outer counter-clockwise about
//! the normal, holes clockwise, so the surface is always on the left), each [`CurveUse`]'s
//! interior angle at its start and its turning, or E0305 / W0301 diagnostics.
//!
//! The normal is +z when every point of the model has z = 0 (a 2D model; loops are then
//! reversed as needed). Otherwise it is the Newell normal of the outer loop as written,
//! computed from points sampled along its curves (so a one-circle loop has one), and the outer
//! loop is counter-clockwise about it by construction.
//!
//! Interior angle at a vertex = π − the signed turn from the incoming tangent (previous use's
//! end, as walked) to the outgoing one (this use's start), measured about the normal after
//! projecting both onto the surface's plane. So, around an outer loop,
//! Σ(π − angle) + Σ turning = 2π, and −2π around a hole.

use super::geometry::{self, interior_angle, normalize, signed_angle, Bounds, NewellSum, Vec3};
use super::{Curve, CurveUse, Surface, Vertex, VertexId};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// A loop is out of plane when a point is farther than this times its extent from the plane.
pub const PLANARITY_TOLERANCE: f64 = 1e-6;

fn geometry_of<'a>(curves: &'a [Curve], u: &CurveUse) -> &'a geometry::Geometry {
    curves[u.curve.0]
        .geometry
        .as_ref()
        .expect("loops hold only curves with geometry")
}

/// Points along a loop in walking order, each vertex once.
fn samples(uses: &[CurveUse], curves: &[Curve]) -> Vec<Vec3> {
    uses.iter()
        .flat_map(|u| geometry_of(curves, u).samples(u.reversed))
        .collect()
}

/// Twice the area vector of a loop, and its bounds.
fn loop_area(uses: &[CurveUse], curves: &[Curve]) -> NewellSum {
    let mut sum = NewellSum::default();
    for u in uses {
        geometry_of(curves, u).for_each_sample(u.reversed, |p| sum.add(p));
    }
    sum
}

/// Walk a loop the other way: the first use stays first, every use is flipped.
pub fn reverse(uses: &mut Vec<CurveUse>) {
    let n = uses.len();
    let old = std::mem::take(uses);
    for k in 0..n {
        let i = (n - k) % n;
        let mut u = old[i].clone();
        u.reversed = !u.reversed;
        // It now starts where it used to end: at the next use's start.
        u.start = old[(i + 1) % n].start;
        uses.push(u);
    }
}

/// Set the surface normal and orient its loops. Returns false (with E0305) when a loop
/// encloses no area.
pub fn orient(
    surface: &mut Surface,
    curves: &[Curve],
    model_is_2d: bool,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    let outer = loop_area(&surface.outer.uses, curves);
    let extent = outer.bounds.diagonal();
    let area = outer.area();
    let tiny = 1e-12 * extent * extent;
    let no_area = |span: Span, what: &str| {
        Diagnostic::at(
            Code::E0305,
            format!("{what} of surface `{}` encloses no area", surface.name),
            span,
            "this loop has no inside",
        )
        .with_help("a loop must go around a region; check the curves' positions and order")
    };
    let normal = if model_is_2d {
        if area[2].abs() <= tiny {
            diags.push(no_area(surface.outer.span, "the loop"));
            return false;
        }
        if area[2] < 0.0 {
            reverse(&mut surface.outer.uses);
        }
        [0.0, 0.0, 1.0]
    } else {
        match normalize(area).filter(|_| geometry::norm(area) > tiny) {
            Some(n) => n,
            None => {
                diags.push(no_area(surface.outer.span, "the loop"));
                return false;
            }
        }
    };
    surface.normal = normal;
    let mut ok = true;
    for hole in &mut surface.holes {
        let a = geometry::dot(loop_area(&hole.uses, curves).area(), normal);
        if a.abs() <= tiny {
            diags.push(no_area(hole.span, "a hole"));
            ok = false;
        } else if a > 0.0 {
            reverse(&mut hole.uses);
        }
    }
    ok
}

/// The direction a loop leaves and enters the start of use `i` (incoming, outgoing).
fn tangents_at(uses: &[CurveUse], i: usize, curves: &[Curve]) -> (Vec3, Vec3) {
    let n = uses.len();
    let prev = &uses[(i + n - 1) % n];
    let (_, incoming) = geometry_of(curves, prev).tangents(prev.reversed);
    let (outgoing, _) = geometry_of(curves, &uses[i]).tangents(uses[i].reversed);
    (incoming, outgoing)
}

/// Whether direction `d` leaves the start of use `i` into the surface (the wedge on the left).
fn points_inside(uses: &[CurveUse], i: usize, d: Vec3, normal: Vec3, curves: &[Curve]) -> bool {
    let (incoming, outgoing) = tangents_at(uses, i, curves);
    let Some(wedge) = interior_angle(incoming, outgoing, normal) else {
        return false;
    };
    let a = signed_angle(outgoing, d, normal).rem_euclid(TAU);
    a > 0.0 && a < wedge
}

/// Which occurrence of `v` in `uses` (as a use's start) to splice at: the first whose wedge
/// contains `d`, else the first.
fn occurrence(
    uses: &[CurveUse],
    v: VertexId,
    d: Vec3,
    normal: Vec3,
    curves: &[Curve],
) -> Option<usize> {
    let mut first = None;
    for (i, _) in uses.iter().enumerate().filter(|(_, u)| u.start == v) {
        if points_inside(uses, i, d, normal, curves) {
            return Some(i);
        }
        first.get_or_insert(i);
    }
    first
}

/// A generated cutting curve, before it gets an id.
pub struct Cut {
    pub name: String,
    pub from: VertexId,
    pub to: VertexId,
    pub geometry: geometry::Geometry,
    pub span: Span,
}

/// Cut every hole of `surface` to its outer loop so the surface becomes a disk: a straight
/// curve between the closest pair of vertices of the (growing) outer loop and the hole, walked
/// in and back out, with the hole spliced between. `make_cut` registers the curve (name, goal)
/// and returns its id and the model's curves after the push. Holes are removed.
pub fn cut_holes(
    surface: &mut Surface,
    curves: &mut Vec<Curve>,
    vertices: &[Vertex],
    mut make_cut: impl FnMut(&mut Vec<Curve>, Cut) -> super::CurveId,
    mut cut_name: impl FnMut() -> String,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    let normal = surface.normal;
    let holes = std::mem::take(&mut surface.holes);
    let pos = |v: VertexId| vertices[v.0].position;
    for hole in holes {
        let outer = &surface.outer.uses;
        // Closest pair; ties go to the first in loop order.
        let mut best: Option<(f64, VertexId, VertexId)> = None;
        for u in outer {
            for h in &hole.uses {
                let d = geometry::distance(pos(u.start), pos(h.start));
                if best.is_none_or(|(b, _, _)| d < b) {
                    best = Some((d, u.start, h.start));
                }
            }
        }
        let Some((_, p, q)) = best else { continue };
        let d = geometry::sub(pos(q), pos(p));
        let (Some(i), Some(j)) = (
            occurrence(outer, p, d, normal, curves),
            occurrence(&hole.uses, q, geometry::scale(d, -1.0), normal, curves),
        ) else {
            continue;
        };
        let mut spliced: Vec<CurveUse> = Vec::with_capacity(outer.len() + hole.uses.len() + 2);
        spliced.extend_from_slice(&outer[..i]);
        let mut cut_uses = None;
        if p != q {
            let geometry = match geometry::Geometry::line(pos(p), pos(q)) {
                Ok(g) => g,
                Err(_) => {
                    diags.push(
                        Diagnostic::at(
                            Code::E0305,
                            format!(
                                "a hole of surface `{}` touches its outer loop",
                                surface.name
                            ),
                            hole.span,
                            format!(
                                "`{}` is at the same position as `{}`",
                                vertices[q.0].name, vertices[p.0].name
                            ),
                        )
                        .with_help("share one vertex between the loops, or move the hole"),
                    );
                    return false;
                }
            };
            let id = make_cut(
                curves,
                Cut {
                    name: cut_name(),
                    from: p,
                    to: q,
                    geometry,
                    span: hole.span,
                },
            );
            let cut_use = |reversed: bool, start: VertexId| CurveUse {
                curve: id,
                reversed,
                span: hole.span,
                start,
                angle: 0.0,
                angle_span: None,
                turning: 0.0,
            };
            cut_uses = Some((cut_use(false, p), cut_use(true, q)));
        }
        let outer = &surface.outer.uses;
        if let Some((go, _)) = &cut_uses {
            spliced.push(go.clone());
        }
        spliced.extend_from_slice(&hole.uses[j..]);
        spliced.extend_from_slice(&hole.uses[..j]);
        if let Some((_, back)) = cut_uses {
            spliced.push(back);
        }
        spliced.extend_from_slice(&outer[i..]);
        surface.outer.uses = spliced;
    }
    true
}

/// The interior angle at the start of use `i`, from the tangents, or from the chords to the
/// neighbouring sample points when a tangent is along the normal (a curved 3D face). `None` at
/// a cusp.
fn measured_angle(
    uses: &[CurveUse],
    i: usize,
    normal: Vec3,
    curves: &[Curve],
    vertices: &[Vertex],
) -> Option<f64> {
    let (incoming, outgoing) = tangents_at(uses, i, curves);
    interior_angle(incoming, outgoing, normal).or_else(|| {
        let n = uses.len();
        let prev = &uses[(i + n - 1) % n];
        let before = *samples(std::slice::from_ref(prev), curves).last()?;
        let here = vertices[uses[i].start.0].position;
        let next = &uses[i];
        let g = geometry_of(curves, next);
        let after = g
            .samples(next.reversed)
            .get(1)
            .copied()
            .unwrap_or(if next.reversed { g.start } else { g.end });
        interior_angle(
            geometry::sub(here, before),
            geometry::sub(after, here),
            normal,
        )
    })
}

/// Compute every use's interior angle and turning, apply `angle` overrides, and decide
/// planarity (W0301). Returns false with E0305 at a cusp of a planar surface.
pub fn measure(
    surface: &mut Surface,
    curves: &[Curve],
    vertices: &[Vertex],
    overrides: &[(VertexId, f64, Span)],
    model_is_2d: bool,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    let normal = surface.normal;
    // Planarity: every sampled point within tolerance of the outer loop's plane.
    surface.planar = model_is_2d || {
        let outer = samples(&surface.outer.uses, curves);
        let all: Vec<Vec3> = surface
            .loops()
            .flat_map(|l| samples(&l.uses, curves))
            .collect();
        let mut bounds = Bounds::empty();
        all.iter().for_each(|p| bounds.include(*p));
        let c = outer.iter().fold([0.0; 3], |acc, p| {
            geometry::add(acc, geometry::scale(*p, 1.0 / outer.len() as f64))
        });
        let limit = PLANARITY_TOLERANCE * bounds.diagonal();
        all.iter()
            .all(|p| geometry::dot(geometry::sub(*p, c), normal).abs() <= limit)
    };
    let planar = surface.planar;
    let mut ok = true;
    // Disjoint borrows: the name for messages, the loops to fill in.
    let Surface {
        name, outer, holes, ..
    } = surface;
    for l in std::iter::once(outer).chain(holes.iter_mut()) {
        let n = l.uses.len();
        for i in 0..n {
            let angle = match measured_angle(&l.uses, i, normal, curves, vertices) {
                Some(a) => a,
                None if !planar => PI,
                None => {
                    let v = &vertices[l.uses[i].start.0].name;
                    diags.push(
                        Diagnostic::at(
                            Code::E0305,
                            format!("surface `{name}` has a cusp at vertex `{v}`"),
                            l.uses[i].span,
                            "the boundary turns straight back here",
                        )
                        .with_help(format!(
                            "an angle of 0° or 360° cannot be meshed; change the curves that meet at `{v}`"
                        )),
                    );
                    ok = false;
                    PI
                }
            };
            let u = &mut l.uses[i];
            u.angle = angle;
            u.turning = geometry_of(curves, u).turning(normal, u.reversed);
        }
    }
    let name = surface.name.as_str();
    // Overrides: a vertex visited k times (a cut end, a pinch) keeps the proportions of its
    // computed angles, scaled so they sum to the given angle. One pass to total, one to scale.
    if !overrides.is_empty() {
        // vertex → (given angle, its span, sum of measured angles, visits)
        let mut given: HashMap<VertexId, (f64, Span, f64, usize)> = overrides
            .iter()
            .map(|&(v, angle, span)| (v, (angle, span, 0.0, 0)))
            .collect();
        for u in surface.loops().flat_map(|l| l.uses.iter()) {
            if let Some(g) = given.get_mut(&u.start) {
                g.2 += u.angle;
                g.3 += 1;
            }
        }
        let loops = std::iter::once(&mut surface.outer).chain(surface.holes.iter_mut());
        for u in loops.flat_map(|l| l.uses.iter_mut()) {
            if let Some(&(angle, span, total, count)) = given.get(&u.start) {
                u.angle = if total > 0.0 {
                    u.angle * angle / total
                } else {
                    angle / count as f64
                };
                u.angle_span = Some(span);
            }
        }
    }
    if !planar {
        let all_given = surface
            .loops()
            .flat_map(|l| l.uses.iter())
            .all(|u| u.angle_span.is_some());
        if !all_given {
            let missing: Vec<&str> = {
                let mut m: Vec<VertexId> = surface
                    .loops()
                    .flat_map(|l| l.uses.iter())
                    .filter(|u| u.angle_span.is_none())
                    .map(|u| u.start)
                    .collect();
                m.sort();
                m.dedup();
                m.iter().map(|v| vertices[v.0].name.as_str()).collect()
            };
            diags.push(
                Diagnostic::at(
                    Code::W0301,
                    format!("surface `{name}` is not planar, so its angles are estimates"),
                    surface.name_span,
                    "its boundary leaves the plane of its loop",
                )
                .with_note(format!(
                    "angles are measured in the plane of the outer loop's Newell normal; no `angle` at {}",
                    missing
                        .iter()
                        .map(|m| format!("`{m}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
                .with_help(format!(
                    "give the interior angle at each vertex, e.g. `angle {} 90`",
                    missing.first().copied().unwrap_or("v")
                )),
            );
        }
    }
    ok
}
