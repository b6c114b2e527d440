//! `submap`: the surface's loops as submapping sees them, whether its angles allow it, vertex
//! typing and the layout (E0404, W0403).
//!
//! In: the surface context. Out: its submap [`Layout`] or the diagnostics.

use super::auto::SUBMAP_ANGLE_TOLERANCE;
use super::SurfaceCtx;
use crate::codes::Code;
use crate::corners::submap::{
    self_touching_vertices, type_loops, SubmapError, SubmapLoop, SubmapTyping,
};
use crate::corners::view::{Count, Pins};
use crate::corners::{AutoChoice, Layout, LayoutKind};
use crate::diagnostic::Diagnostic;
use crate::model::geometry::signed_angle;
use crate::model::{fixes, LoopKind};
use crate::syntax::ast::Scheme;

impl SurfaceCtx<'_> {
    /// The loops of the surface as submapping sees them.
    pub(super) fn submap_loops(&self) -> Vec<SubmapLoop> {
        let first_tangent = |l: &crate::model::Loop| -> Option<[f64; 3]> {
            let u = l.uses.first()?;
            let g = self.model.curve(u.curve).geometry.as_ref()?;
            Some(g.tangents(u.reversed).0)
        };
        let reference = first_tangent(&self.surface.outer);
        self.surface
            .loops()
            .map(|l| SubmapLoop {
                angles: l.uses.iter().map(|u| u.angle).collect(),
                turning: l.uses.iter().map(|u| u.turning).collect(),
                start_angle: match (reference, first_tangent(l)) {
                    (Some(a), Some(b)) => signed_angle(a, b, self.surface.normal),
                    _ => 0.0,
                },
                goals: l
                    .uses
                    .iter()
                    .map(|u| Count::of_curve(self.model.curve(u.curve)).goal)
                    .collect(),
                hole: l.kind == LoopKind::Hole,
            })
            .collect()
    }

    /// Why `auto` cannot submap this surface: a vertex or curve far from the 90° grid.
    pub(super) fn not_submappable(&self) -> Option<String> {
        let off = |radians: f64| {
            let d = radians.to_degrees();
            (d - 90.0 * (d / 90.0).round()).abs() > SUBMAP_ANGLE_TOLERANCE
        };
        for l in self.surface.loops() {
            for u in &l.uses {
                if off(u.angle) {
                    return Some(format!(
                        "vertex `{}` is {:.0} degrees, not near a multiple of 90",
                        self.model.vertex(u.start).name,
                        u.angle.to_degrees()
                    ));
                }
                if u.turning.to_degrees().abs() > SUBMAP_ANGLE_TOLERANCE {
                    return Some(format!(
                        "curve `{}` turns {:.0} degrees",
                        self.model.curve(u.curve).name,
                        u.turning.to_degrees().abs()
                    ));
                }
            }
        }
        None
    }

    /// The submap loops and their vertex types, with the first placement of the pins (none
    /// when nothing is pinned).
    pub(super) fn submap_typing(
        &self,
        placements: &[Pins],
    ) -> (Vec<SubmapLoop>, Result<SubmapTyping, SubmapError>) {
        let pins = placements
            .first()
            .cloned()
            .unwrap_or_else(|| Pins::none(self.view.len()));
        let loops = self.submap_loops();
        let typing = type_loops(&loops, pins.positions());
        (loops, typing)
    }

    pub(super) fn submap(&mut self, auto: Option<AutoChoice>) -> Option<Layout> {
        let capacity = self.surface.pins.len();
        let placements = self.pins(capacity, "submap")?;
        let (loops, typing) = self.submap_typing(&placements);
        let typing = match typing {
            Ok(t) => t,
            Err(SubmapError::RuleUnreachable {
                loop_index,
                sum,
                needed,
            }) => {
                let l = self
                    .surface
                    .loops()
                    .nth(loop_index)
                    .unwrap_or(&self.surface.outer);
                let which = if loop_index == 0 {
                    "outer loop".to_string()
                } else {
                    format!("hole {loop_index}")
                };
                let error = Diagnostic::at(
                    Code::E0404,
                    format!("the {which} of `{}` cannot be submapped", self.name()),
                    l.span,
                    format!("ends - corners - 2 x reversals is {sum}, needs {needed}"),
                )
                .with_note(format!("each vertex counts 1 as an end (90 degrees), 0 as a side (180), -1 as a corner (270) or -2 as a reversal (360); no choice of types sums to {needed} on this loop"));
                // Pave is offered as an edit only where it works; splitting a curve needs a
                // position for the new vertex, which only the user can choose.
                let error = if self.pave_works() {
                    error
                        .with_fix(fixes::mesh_with(self.surface, "pave"))
                        .with_note("splitting a curve of the loop with a vertex also works: the new vertex can be an end or a corner")
                } else {
                    error.with_help("split a curve of the loop with a vertex, so that it can serve as an end or a corner")
                };
                self.diagnostics.push(error);
                return None;
            }
        };
        self.warn_if_overlapping(&typing, &loops[0]);
        Some(Layout {
            surface: self.id,
            scheme: Scheme::Submap,
            kind: LayoutKind::Submap { typing },
            method: None,
            auto,
            provisional: None,
        })
    }

    pub(super) fn warn_if_overlapping(&mut self, typing: &SubmapTyping, outer: &SubmapLoop) {
        let at = self_touching_vertices(&typing.directions[0], &outer.goals);
        if at.is_empty() {
            return;
        }
        let uses = &self.surface.outer.uses;
        let names: Vec<String> = at
            .iter()
            .map(|&i| format!("`{}`", self.model.vertex(uses[i].start).name))
            .collect();
        let mut d = Diagnostic::at(
            Code::W0403,
            format!("the submap shape of `{}` overlaps itself", self.name()),
            uses[at[0]].span,
            "runs into an earlier side",
        )
        .with_note(format!(
            "with each curve as long as its interval goal, the logical polygon meets itself after {}",
            names.join(", ")
        ));
        for &i in &at[1..] {
            d = d.with_secondary(uses[i].span, "also runs into an earlier side");
        }
        self.diagnostics.push(d.with_help(format!(
            "make the goals of the notch sides shorter than the sides beside them, or mesh `{}` with pave",
            self.name()
        )));
    }
}
