//! `map`: the best pick over every placement of the pins, corners on mesh nodes for a loop
//! with too few vertices or only reflex ones, and the layout.
//!
//! In: the surface context and the [`Strategy`]. Out: its map [`Layout`], or the error of
//! [`infeasible`](super::infeasible).

use super::{pick_map, replaces, MapPick, SurfaceCtx, REFLEX_TOLERANCE};
use crate::codes::Code;
use crate::corners::exhaustive::EXHAUSTIVE_LIMIT;
use crate::corners::view::Pins;
use crate::corners::{Layout, LayoutKind, Method, Provisional, Strategy};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::Scheme;

impl SurfaceCtx<'_> {
    /// The best map pick over every placement of the pins.
    pub(super) fn best_map(&mut self, placements: &[Pins], strategy: Strategy) -> (MapPick, Pins) {
        let mut best: Option<(MapPick, Pins)> = None;
        for pins in placements {
            let got = pick_map(&self.view, pins, strategy);
            let kept = best
                .as_ref()
                .map(|(b, _)| b.choice.as_ref().map(|(_, q)| q.total()));
            if replaces(kept, got.choice.as_ref().map(|(_, q)| q.total())) {
                best = Some((got, pins.clone()));
            }
        }
        let (got, pins) = best.unwrap_or_else(|| {
            (
                MapPick::none(Method::Exhaustive, true),
                Pins::none(self.view.len()),
            )
        });
        if got.exhaustive_too_large {
            self.diagnostics.push(
                Diagnostic::at(
                    Code::W0402,
                    format!(
                        "`{}` has too many choices of corners to try them all",
                        self.name()
                    ),
                    self.surface.name_span,
                    format!("{} curves", self.view.len()),
                )
                .with_note(format!(
                    "`--corners exhaustive` tries at most {EXHAUSTIVE_LIMIT} choices; the heuristic picked these corners"
                ))
                .with_help("use `--corners auto` to silence this, or pin some corners to shrink the search"),
            );
        }
        (got, pins)
    }

    pub(super) fn map(&mut self, strategy: Strategy) -> Option<Layout> {
        let placements = self.pins(4, "map")?;
        // Reflex vertices cannot hold a map corner; with fewer than four vertices, or none but
        // reflex ones, the corners go on mesh nodes along the curves.
        let all_reflex = self
            .view
            .uses
            .iter()
            .all(|u| u.angle > std::f64::consts::PI + REFLEX_TOLERANCE);
        if self.view.len() < 4 || all_reflex {
            let turning: Vec<f64> = self.view.uses.iter().map(|u| u.turning).collect();
            if let Some(plan) = crate::corners::nodes::plan(&turning) {
                if let Some(error) = self.node_corners_cannot_fit(&plan, all_reflex) {
                    self.diagnostics.push(error);
                    return None;
                }
                self.warn_pins_unused(
                    "the corners of this map sit on mesh nodes, spread by the turning of its curves",
                );
                return Some(Layout {
                    surface: self.id,
                    scheme: Scheme::Map,
                    kind: LayoutKind::NodeMap { plan },
                    method: Some(Method::MeshNodes),
                    auto: None,
                    provisional: None,
                });
            }
            self.warn_pins_unused("corners on mesh nodes need curves that turn, so it is paved");
            return Some(self.pave(None, Some(Provisional::TooFewVertices)));
        }
        let (got, pins) = self.best_map(&placements, strategy);
        match got.choice {
            Some((corners, quality)) => Some(Layout {
                surface: self.id,
                scheme: Scheme::Map,
                kind: LayoutKind::Map { corners, quality },
                method: Some(got.method),
                auto: None,
                provisional: None,
            }),
            None => {
                let d = self.infeasible(&got, &pins, &placements, strategy);
                self.diagnostics.push(d);
                None
            }
        }
    }
}
