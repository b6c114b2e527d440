//! Whole-model feasibility for `auto`: each surface's choice can work alone while the mix does
//! not (shared curves tie the maps together). When the interval stage finds no assignment, the
//! first `auto` surface its explanation touches chooses again without the scheme it had (map,
//! then submap, then pave), and the model is solved again, one surface per round, until it
//! solves or no surface in the explanation has a scheme left.
//!
//! In: the model, its corners and the interval stage's diagnostics. Out: which surfaces to
//! revisit ([`core`]), their new layouts ([`choose_again`]), and the note for an explanation
//! that still fails ([`Revisits::note`]). Surfaces with an explicit scheme never change; the
//! order is the model's, so the result is deterministic.

use super::pick::pick_surface;
use super::{CornerOptions, Corners};
use crate::codes::Class;
use crate::diagnostic::Diagnostic;
use crate::model::{Model, SurfaceId};
use crate::syntax::ast::Scheme;
use std::collections::BTreeMap;

/// At most this many rounds of choosing again (each changes one surface's scheme).
pub const MAX_ROUNDS: usize = 64;

/// The schemes each revisited surface had, in order.
#[derive(Debug, Default)]
pub struct Revisits {
    pub tried: BTreeMap<SurfaceId, Vec<Scheme>>,
}

impl Revisits {
    /// A note for a failing explanation: which `auto` surfaces were tried with what.
    pub fn note(&self, model: &Model, corners: &Corners) -> Option<String> {
        if self.tried.is_empty() {
            return None;
        }
        let words: Vec<String> = self
            .tried
            .iter()
            .map(|(&s, schemes)| {
                let mut all: Vec<&str> = schemes.iter().map(|x| x.as_str()).collect();
                all.push(corners.layouts[s.0].scheme.as_str());
                format!("`{}` ({})", model.surface(s).name, all.join(", then "))
            })
            .collect();
        Some(format!(
            "`auto` tried other schemes for the surfaces of this explanation, and none gave an assignment: {}",
            words.join(", ")
        ))
    }
}

/// The `auto` surfaces, not paved yet, whose statement holds a label of an infeasibility
/// diagnostic.
pub fn core(model: &Model, corners: &Corners, diagnostics: &[Diagnostic]) -> Vec<SurfaceId> {
    let mut out = Vec::new();
    // Surfaces are in source order, so each label's surface is found by binary search.
    let starts: Vec<usize> = model.surfaces.iter().map(|s| s.span.start).collect();
    let infeasible = diagnostics
        .iter()
        .filter(|d| d.is_error() && d.code.class() == Class::Infeasible);
    for d in infeasible {
        for label in std::iter::once(&d.primary).chain(&d.secondary) {
            let span = label.span;
            let i = starts.partition_point(|&s| s <= span.start);
            let Some(i) = i.checked_sub(1) else { continue };
            let surface = &model.surfaces[i];
            let layout = &corners.layouts[i];
            let inside = span.end <= surface.span.end;
            if inside && layout.auto.is_some() && layout.scheme != Scheme::Pave {
                out.push(SurfaceId(i));
            }
        }
    }
    out.sort_unstable_by_key(|s| s.0);
    out.dedup();
    out
}

/// Lay out the first surface of `core` (in source order) again without the schemes it had,
/// so as few surfaces as possible change: one per round, until the model solves. Returns false
/// when it could not change.
pub fn choose_again(
    model: &Model,
    options: &CornerOptions,
    corners: &mut Corners,
    core: &[SurfaceId],
    revisits: &mut Revisits,
) -> bool {
    let Some(&s) = core.first() else {
        return false;
    };
    let before = corners.layouts[s.0].scheme;
    let tried = revisits.tried.entry(s).or_default();
    tried.push(before);
    // Map, submap, then pave: a triangle is `auto`'s choice only where it is the shape's own
    // (it would put a corner of the primitive inside a side of a map-like surface).
    let mut excluded = tried.clone();
    excluded.push(Scheme::Triangle);
    // The diagnostics are the first choice's, already reported, or not errors of its own.
    let mut ignored = Vec::new();
    match pick_surface(model, s, options, &excluded, &mut ignored) {
        Some(layout) if layout.scheme != before => {
            corners.layouts[s.0] = layout;
            true
        }
        _ => false,
    }
}
