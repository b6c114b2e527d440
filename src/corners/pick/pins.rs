//! Pinned corners: the loop positions of a surface's `corners` pins (every way of placing them
//! when a pinned vertex occurs twice), or the error saying why they cannot be corners; W0401
//! when a scheme has no use for them.
//!
//! In: the surface's pins and loop view. Out: [`Pins`] placements, diagnostics.

use super::SurfaceCtx;
use crate::codes::Code;
use crate::corners::view::Pins;
use crate::diagnostic::Diagnostic;
use crate::model::VertexId;
use crate::source::Span;
use std::collections::BTreeMap;

/// At most this many ways of placing pins on repeated vertices are tried.
const PIN_ASSIGNMENTS: usize = 64;

impl SurfaceCtx<'_> {
    pub(super) fn warn_pins_unused(&mut self, why: &str) {
        let Some(first) = self.surface.pins.first() else {
            return;
        };
        let mut d = Diagnostic::at(
            Code::W0401,
            format!("pinned corners of `{}` have no effect", self.name()),
            first.span,
            "ignored",
        )
        .with_note(why.to_string())
        .with_help(format!(
            "remove the `corners` line, or mesh `{}` with map",
            self.name()
        ));
        for p in &self.surface.pins[1..] {
            d = d.with_secondary(p.span, "ignored");
        }
        self.diagnostics.push(d);
    }

    /// Resolve pins to loop positions, or report why they cannot be corners. Each result is one
    /// way of placing the pins (more than one only when a pinned vertex occurs twice on the loop).
    pub(super) fn pins(&mut self, capacity: usize, scheme: &str) -> Option<Vec<Pins>> {
        let pins = &self.surface.pins;
        let uses = &self.surface.outer.uses;
        let mut ok = true;
        if pins.len() > capacity {
            let mut d = Diagnostic::at(
                Code::E0401,
                format!(
                    "`{}` pins {} corners but a {scheme} surface has {capacity}",
                    self.name(),
                    pins.len()
                ),
                pins[capacity].span,
                format!("corner {} of {capacity}", capacity + 1),
            )
            .with_help(format!(
                "keep at most {capacity} vertices in `corners`, or mesh `{}` with pave",
                self.name()
            ));
            for p in &pins[capacity + 1..] {
                d = d.with_secondary(p.span, "also too many");
            }
            self.diagnostics.push(d);
            ok = false;
        }
        let mut by_vertex: BTreeMap<VertexId, Vec<Span>> = BTreeMap::new();
        for p in pins {
            by_vertex.entry(p.vertex).or_default().push(p.span);
        }
        let mut choices: Vec<Vec<Vec<usize>>> = Vec::new();
        for (&vertex, spans) in &by_vertex {
            let occurs: Vec<usize> = (0..uses.len())
                .filter(|&i| uses[i].start == vertex)
                .collect();
            let vname = &self.model.vertex(vertex).name;
            if occurs.is_empty() {
                let on_loop: Vec<String> = uses
                    .iter()
                    .take(6)
                    .map(|u| format!("`{}`", self.model.vertex(u.start).name))
                    .collect();
                let more = if uses.len() > 6 { ", ..." } else { "" };
                self.diagnostics.push(
                    Diagnostic::at(
                        Code::E0207,
                        format!(
                            "vertex `{vname}` is not on the boundary of `{}`",
                            self.name()
                        ),
                        spans[0],
                        "cannot be a corner",
                    )
                    .with_help(format!(
                        "pin vertices of its loop: {}{more}",
                        on_loop.join(", ")
                    )),
                );
                ok = false;
                continue;
            }
            if spans.len() > occurs.len() {
                // The model reports repeated pins; this guards models built some other way.
                self.diagnostics.push(
                    Diagnostic::at(
                        Code::E0107,
                        format!(
                            "vertex `{vname}` is pinned twice in surface `{}`",
                            self.name()
                        ),
                        spans[occurs.len()],
                        "pinned again here",
                    )
                    .with_secondary(spans[0], "first pinned here")
                    .with_help("list each corner once"),
                );
                ok = false;
                continue;
            }
            choices.push(combinations(&occurs, spans.len()));
        }
        if !ok {
            return None;
        }
        let mut placements: Vec<Vec<usize>> = vec![Vec::new()];
        for options in &choices {
            let mut next = Vec::new();
            for done in &placements {
                for o in options {
                    if next.len() < PIN_ASSIGNMENTS {
                        next.push(done.iter().chain(o).copied().collect());
                    }
                }
            }
            placements = next;
        }
        Some(
            placements
                .iter()
                .map(|p| Pins::new(self.view.len(), p))
                .collect(),
        )
    }
}

/// Every way of choosing `k` of `items`, in lexicographic order.
pub(super) fn combinations(items: &[usize], k: usize) -> Vec<Vec<usize>> {
    if k == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for (i, &first) in items.iter().enumerate() {
        for mut rest in combinations(&items[i + 1..], k - 1) {
            rest.insert(0, first);
            out.push(rest);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn combinations_are_lexicographic() {
        assert_eq!(
            combinations(&[1, 4, 7], 2),
            vec![vec![1, 4], vec![1, 7], vec![4, 7]]
        );
        assert_eq!(combinations(&[3], 1), vec![vec![3]]);
    }
}
