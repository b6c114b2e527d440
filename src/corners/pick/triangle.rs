//! `triangle`: the best corners over every placement of the pins, and the layout.
//!
//! In: the surface context. Out: its triangle [`Layout`], or the error of
//! [`infeasible`](super::infeasible).

use super::{replaces, SurfaceCtx};
use crate::corners::triangle::{pick_triangle, TrianglePick};
use crate::corners::view::Pins;
use crate::corners::{AutoChoice, Layout, LayoutKind, Method, Provisional};
use crate::syntax::ast::Scheme;

impl SurfaceCtx<'_> {
    pub(super) fn triangle(&mut self) -> Option<Layout> {
        let placements = self.pins(3, "triangle")?;
        if self.view.len() < 3 {
            self.warn_pins_unused("corners on mesh nodes are not supported yet, so it is paved");
            return Some(self.pave(None, Some(Provisional::TooFewVertices)));
        }
        let (got, pins) = self.best_triangle(&placements)?;
        let layout = self.triangle_layout(&got, &pins, None);
        if layout.is_none() {
            let d = self.triangle_infeasible(&pins, &placements);
            self.diagnostics.push(d);
        }
        layout
    }

    /// The best triangle pick over every placement of the pins.
    pub(super) fn best_triangle(&self, placements: &[Pins]) -> Option<(TrianglePick, Pins)> {
        let mut best: Option<(TrianglePick, Pins)> = None;
        for pins in placements {
            let got = pick_triangle(&self.view, pins);
            let kept = best
                .as_ref()
                .map(|(b, _)| b.choice.as_ref().map(|(_, q)| q.total()));
            if replaces(kept, got.choice.as_ref().map(|(_, q)| q.total())) {
                best = Some((got, pins.clone()));
            }
        }
        best
    }

    /// The triangle layout of a pick, if it found corners.
    pub(super) fn triangle_layout(
        &self,
        got: &TrianglePick,
        pins: &Pins,
        auto: Option<AutoChoice>,
    ) -> Option<Layout> {
        let (corners, quality) = got.choice?;
        let method = if pins.len() == 3 {
            Method::Pinned
        } else if got.narrowed {
            Method::BestCandidates
        } else {
            Method::Exhaustive
        };
        Some(Layout {
            surface: self.id,
            scheme: Scheme::Triangle,
            kind: LayoutKind::Triangle { corners, quality },
            method: Some(method),
            auto,
            provisional: None,
        })
    }
}
