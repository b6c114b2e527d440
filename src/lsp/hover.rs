//! What hovering a name shows: what meshc decided about it.
//!
//! In: a [`Snapshot`] and the name under the cursor. Out: Markdown. A curve shows its goal,
//! firmness, bounds, assigned intervals and the surfaces it bounds with the side (or direction)
//! it lies on; a surface its scheme (and why, for `auto`), corners, side sums and quality; a
//! vertex its position and, in each surface, its interior angle and whether it is a corner.
//! Before the corner and interval stages have run (or when they cannot), it says so.

use super::snapshot::Snapshot;
use super::symbols::{NameKind, Occurrence};
use crate::corners::{Layout, LayoutKind, Quality};
use crate::model::{CurveId, Model, SurfaceId, VertexId};
use crate::solution::{layout_of_surface, number, surface_sides, CornerAt};
use std::fmt::Write;

/// The Markdown for the name `at`, or `None` if meshc knows nothing about it.
pub fn describe(s: &Snapshot, at: &Occurrence) -> Option<String> {
    let Some(model) = &s.model else {
        let decl = s.index().declaration(at.kind, &at.name)?;
        let line = s.source.line_col(decl.span.start()).line;
        return Some(format!(
            "**{} `{}`** (line {line})\n\nFix the errors above to see what meshc decides.",
            at.kind.as_str(),
            at.name
        ));
    };
    let text = match at.kind {
        NameKind::Curve => curve(s, model, model.curve_named(&at.name)?),
        NameKind::Surface => surface(s, model, model.surface_named(&at.name)?),
        NameKind::Vertex => vertex(s, model, model.vertex_named(&at.name)?),
        NameKind::Volume => {
            let v = model.volumes.iter().find(|v| v.name == at.name)?;
            let names: Vec<String> = v
                .surfaces
                .iter()
                .map(|&id| format!("`{}`", model.surface(id).name))
                .collect();
            format!(
                "**volume `{}`**{}\n\nsurfaces: {}",
                v.name,
                if v.hexable.is_some() {
                    " (hexable: every curve even)"
                } else {
                    ""
                },
                names.join(", ")
            )
        }
    };
    Some(text)
}

fn pending(s: &Snapshot) -> &'static str {
    if s.complete {
        "not available (see the diagnostics)"
    } else {
        "not computed yet"
    }
}

fn layout<'a>(s: &'a Snapshot, model: &Model, id: SurfaceId) -> Option<&'a Layout> {
    let corners = s.corners.as_ref()?;
    layout_of_surface(model, corners)
        .get(id.0)
        .copied()
        .flatten()
}

fn curve(s: &Snapshot, model: &Model, id: CurveId) -> String {
    let c = model.curve(id);
    let mut out = format!("**curve `{}`**", c.name);
    match c.goal {
        Some(g) => {
            let _ = write!(out, ": {}, goal {}", c.firmness.as_str(), number(g));
        }
        None => {
            let _ = write!(out, ": {} (no goal)", c.firmness.as_str());
        }
    }
    out.push_str("\n\n");
    let mut bounds = vec![format!("min {}", c.min)];
    bounds.push(c.max.map_or("no max".to_string(), |m| format!("max {m}")));
    if c.even {
        bounds.push("even".to_string());
    }
    let _ = writeln!(out, "- bounds: {}", bounds.join(", "));
    match &s.assignment {
        Some(a) => {
            let _ = writeln!(out, "- intervals: **{}**", a.intervals[id.0]);
        }
        None => {
            let _ = writeln!(out, "- intervals: {}", pending(s));
        }
    }
    let places = places(s, model, id);
    if places.is_empty() {
        out.push_str("- surfaces: none\n");
    } else {
        let _ = writeln!(out, "- surfaces: {}", places.join("; "));
    }
    out
}

/// Where a curve lies: `plate` side 2 of 4 (map), for each surface that uses it.
fn places(s: &Snapshot, model: &Model, id: CurveId) -> Vec<String> {
    let mut out = Vec::new();
    for (si, surface) in model.surfaces.iter().enumerate() {
        for (li, l) in surface.loops().enumerate() {
            for (ui, u) in l.uses.iter().enumerate() {
                if u.curve != id {
                    continue;
                }
                let mut place = format!("`{}`", surface.name);
                if li > 0 {
                    let _ = write!(place, " hole {li}");
                }
                if let Some(layout) = layout(s, model, SurfaceId(si)) {
                    let scheme = layout.scheme.as_str();
                    match &layout.kind {
                        LayoutKind::Map { .. } | LayoutKind::Triangle { .. } if li == 0 => {
                            let sides = layout.sides(l.uses.len());
                            if let Some(k) = sides.iter().position(|side| {
                                (ui + l.uses.len() - side.first) % l.uses.len() < side.len
                            }) {
                                let _ =
                                    write!(place, " side {} of {} ({scheme})", k + 1, sides.len());
                            }
                        }
                        LayoutKind::Submap { typing } => {
                            if let Some(d) = typing.directions.get(li).and_then(|d| d.get(ui)) {
                                let _ = write!(place, " direction {} ({scheme})", d.as_str());
                            }
                        }
                        LayoutKind::NodeMap { .. } => {
                            let sides = node_sides_of(s, model, SurfaceId(si), id);
                            if sides.is_empty() {
                                let _ = write!(place, " ({scheme}, corners on mesh nodes)");
                            } else {
                                let _ = write!(
                                    place,
                                    " side {} of 4 ({scheme}, corners on mesh nodes)",
                                    sides.join(", ")
                                );
                            }
                        }
                        _ => {
                            let _ = write!(place, " ({scheme})");
                        }
                    }
                }
                if u.reversed {
                    place.push_str(", walked backwards");
                }
                out.push(place);
            }
        }
    }
    out
}

/// The sides (1-based) of a node-mapped surface that run over a curve.
fn node_sides_of(s: &Snapshot, model: &Model, surface: SurfaceId, id: CurveId) -> Vec<String> {
    let (Some(_), Some(a), Some(layout)) = (&s.corners, &s.assignment, layout(s, model, surface))
    else {
        return Vec::new();
    };
    let (_, sides) = surface_sides(model, model.surface(surface), layout, a);
    sides
        .iter()
        .enumerate()
        .filter(|(_, side)| side.pieces.iter().any(|p| p.curve == id))
        .map(|(k, _)| (k + 1).to_string())
        .collect()
}

fn corner_name(model: &Model, c: &CornerAt) -> String {
    match *c {
        CornerAt::Vertex(v) => model.vertex(v).name.to_string(),
        CornerAt::Node { curve, node } => format!("{}@{node}", model.curve(curve).name),
    }
}

/// The corners of a layout by name: vertices, or `curve@node` for corners on mesh nodes
/// (known only once intervals are assigned). `None` for schemes without corners.
pub fn corner_names(s: &Snapshot, model: &Model, layout: &Layout) -> Option<Vec<String>> {
    let surface = model.surface(layout.surface);
    let uses = &surface.outer.uses;
    match &layout.kind {
        LayoutKind::Map { corners, .. } => Some(
            corners
                .iter()
                .filter_map(|&k| uses.get(k))
                .map(|u| model.vertex(u.start).name.to_string())
                .collect(),
        ),
        LayoutKind::Triangle { corners, .. } => Some(
            corners
                .iter()
                .filter_map(|&k| uses.get(k))
                .map(|u| model.vertex(u.start).name.to_string())
                .collect(),
        ),
        LayoutKind::NodeMap { .. } => {
            let a = s.assignment.as_ref()?;
            let (at, _) = surface_sides(model, surface, layout, a);
            Some(at.iter().map(|c| corner_name(model, c)).collect())
        }
        LayoutKind::Submap { typing } => Some(
            surface
                .loops()
                .zip(&typing.vertex_types)
                .flat_map(|(l, types)| l.uses.iter().zip(types))
                .filter(|(_, t)| t.as_str() == "end")
                .map(|(u, _)| model.vertex(u.start).name.to_string())
                .collect(),
        ),
        LayoutKind::Pave => None,
    }
}

fn quality(layout: &Layout) -> Option<Quality> {
    match &layout.kind {
        LayoutKind::Map { quality, .. } | LayoutKind::Triangle { quality, .. } => Some(*quality),
        _ => None,
    }
}

fn surface(s: &Snapshot, model: &Model, id: SurfaceId) -> String {
    let surface = model.surface(id);
    let mut out = format!("**surface `{}`**", surface.name);
    let Some(layout) = layout(s, model, id) else {
        let _ = write!(
            out,
            ": {}\n\n- corners: {}\n",
            surface.scheme.as_str(),
            pending(s)
        );
        return out;
    };
    let _ = write!(out, ": {}", layout.scheme.as_str());
    if let Some(m) = layout.method {
        let _ = write!(out, " ({})", m.as_str());
    }
    out.push_str("\n\n");
    if let Some(auto) = &layout.auto {
        let _ = writeln!(out, "- auto chose {}: {}", layout.scheme.as_str(), auto.why);
    }
    if let Some(p) = layout.provisional {
        let _ = writeln!(out, "- {}", p.describe());
    }
    match corner_names(s, model, layout) {
        Some(names) if matches!(layout.kind, LayoutKind::Submap { .. }) => {
            let _ = writeln!(out, "- ends (type end): {}", names.join(" "));
        }
        Some(names) if !names.is_empty() => {
            let _ = writeln!(out, "- corners: {}", names.join(" "));
        }
        Some(_) => {
            let _ = writeln!(out, "- corners: on mesh nodes, {}", pending(s));
        }
        None => {}
    }
    match (&s.corners, &s.assignment) {
        (Some(_), Some(a)) => match layout.kind {
            LayoutKind::Pave | LayoutKind::Submap { .. } => {
                let sums: Vec<String> = surface
                    .loops()
                    .map(|l| {
                        let n: i64 = l.uses.iter().map(|u| a.intervals[u.curve.0]).sum();
                        n.to_string()
                    })
                    .collect();
                let _ = writeln!(out, "- loop sums: {}", sums.join(" "));
            }
            _ => {
                let (_, sides) = surface_sides(model, surface, layout, a);
                let sums: Vec<String> = sides.iter().map(|s| s.intervals.to_string()).collect();
                let _ = writeln!(out, "- side sums: {}", sums.join(" "));
            }
        },
        _ => {
            let _ = writeln!(out, "- side sums: {}", pending(s));
        }
    }
    if let Some(q) = quality(layout) {
        let _ = writeln!(
            out,
            "- quality {:.3} = corner angle {:.3} + turn angle {:.3} + interval ratio {:.3}",
            q.total(),
            q.corner_angle,
            q.turn_angle,
            q.interval_ratio
        );
    }
    out
}

fn vertex(s: &Snapshot, model: &Model, id: VertexId) -> String {
    let v = model.vertex(id);
    let p = v.position;
    let mut out = format!(
        "**vertex `{}`** at ({}, {}, {})\n\n",
        v.name,
        number(p[0]),
        number(p[1]),
        number(p[2])
    );
    let mut any = false;
    for (si, surface) in model.surfaces.iter().enumerate() {
        for (li, l) in surface.loops().enumerate() {
            for (ui, u) in l.uses.iter().enumerate() {
                if u.start != id {
                    continue;
                }
                any = true;
                let role = match layout(s, model, SurfaceId(si)).map(|l| &l.kind) {
                    Some(LayoutKind::Map { corners, .. }) if li == 0 => if corners.contains(&ui) {
                        "a corner"
                    } else {
                        "not a corner"
                    }
                    .to_string(),
                    Some(LayoutKind::Triangle { corners, .. }) if li == 0 => {
                        if corners.contains(&ui) {
                            "a corner"
                        } else {
                            "not a corner"
                        }
                        .to_string()
                    }
                    Some(LayoutKind::Submap { typing }) => typing
                        .vertex_types
                        .get(li)
                        .and_then(|t| t.get(ui))
                        .map_or("untyped".to_string(), |t| format!("type {}", t.as_str())),
                    Some(LayoutKind::NodeMap { .. }) => {
                        "not a corner (corners on mesh nodes)".to_string()
                    }
                    Some(LayoutKind::Pave) => "no corners (pave)".to_string(),
                    Some(_) => "not a corner".to_string(),
                    None => format!("corner: {}", pending(s)),
                };
                let _ = writeln!(
                    out,
                    "- in `{}`: angle {}°{}, {role}",
                    surface.name,
                    number(u.angle.to_degrees()),
                    if u.angle_span.is_some() { " (set)" } else { "" }
                );
            }
        }
    }
    if !any {
        out.push_str("- on no surface\n");
    }
    out
}
