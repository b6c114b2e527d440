//! Whole-model feasibility for `auto`: each surface's choice can work alone while the mix does
//! not (shared curves tie the maps together). When the interval stage finds no assignment, the
//! first `auto` surface whose rules are in its reason chooses again without the scheme it had
//! (map, then submap, then pave), and the model is solved again, one surface per round, until
//! it solves or no surface in the reason has a scheme left. Once it solves, an `auto` map whose
//! grid gmsh would fold (the caller measures it) takes its next corner set, up to
//! [`MAX_CORNER_SETS`], then submap, then pave ([`unfold`]).
//!
//! In: the model, its corners, and the surfaces whose layouts wrote rules of the interval
//! stage's reason for no assignment (`intervals::Answer::infeasible_surfaces`, read from the
//! rows' causes, never from the diagnostics' spans). Out: which surfaces to revisit
//! ([`core`]), their new layouts ([`choose_again`]), and the note for a reason that still
//! holds ([`Revisits::note`]). Surfaces with an explicit scheme never change; the order is the
//! model's, so the result is deterministic.

use super::avoid::with_triangle_excluded;
use super::pick::pick_surface;
use super::{
    CornerOptions, Corners, Excluded, LayoutKind, AUTO_MIN_SINE, MAX_CORNER_SETS,
    STRAIGHT_TOLERANCE,
};
use crate::model::{Model, SurfaceId};
use crate::syntax::ast::Scheme;
use std::collections::BTreeMap;

/// The schemes each revisited surface had, in order, and why each was given up.
#[derive(Debug, Default)]
pub struct Revisits {
    pub tried: BTreeMap<SurfaceId, Vec<Excluded>>,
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
                let mut all: Vec<&str> = schemes.iter().map(|x| x.scheme.as_str()).collect();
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

/// The `auto` surfaces, not paved yet, among `infeasible` (the surfaces whose layouts wrote
/// rules of the interval stage's reason for no assignment,
/// [`crate::intervals::Answer::infeasible_surfaces`]), in source order: the ones that may
/// choose again. Taken from the rows' causes, not from where the diagnostic points, so the
/// wording and the spans of an explanation never change which surface is re-chosen.
pub fn core(corners: &Corners, infeasible: &[SurfaceId]) -> Vec<SurfaceId> {
    let mut out: Vec<SurfaceId> = infeasible
        .iter()
        .copied()
        .filter(|s| {
            corners
                .layouts
                .get(s.0)
                .is_some_and(|layout| layout.auto.is_some() && layout.scheme != Scheme::Pave)
        })
        .collect();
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
    let why = format!(
        "{} left the model without an interval assignment",
        before.as_str()
    );
    give_up(
        model,
        options,
        corners,
        s,
        Excluded {
            scheme: before,
            corners: None,
            why,
        },
        revisits,
    )
}

/// The `auto` surfaces mapped on vertex corners whose map is at risk of folding (a vertex
/// inside a side that is not straight, or a curve that turns, by more than
/// [`STRAIGHT_TOLERANCE`]): only their grids are checked.
pub fn maps_at_risk(model: &Model, corners: &Corners) -> Vec<SurfaceId> {
    let straight = |angle: f64| (angle - std::f64::consts::PI).abs() < STRAIGHT_TOLERANCE;
    corners
        .layouts
        .iter()
        .filter(|l| l.auto.is_some())
        .filter_map(|l| match &l.kind {
            LayoutKind::Map { corners: c, .. } => {
                let uses = &model.surface(l.surface).outer.uses;
                let risky = uses.iter().enumerate().any(|(i, u)| {
                    (!c.contains(&i) && !straight(u.angle)) || u.turning.abs() > STRAIGHT_TOLERANCE
                });
                risky.then_some(l.surface)
            }
            _ => None,
        })
        .collect()
}

/// Give up the maps of `folds` (surface and its grid's worst sine, below [`AUTO_MIN_SINE`]):
/// each tries its next corner set, and after [`MAX_CORNER_SETS`] chooses again without map.
/// Returns false when none changed.
pub fn unfold(
    model: &Model,
    options: &CornerOptions,
    corners: &mut Corners,
    folds: &[(SurfaceId, f64)],
    revisits: &mut Revisits,
) -> bool {
    let mut changed = false;
    for &(s, sine) in folds {
        let LayoutKind::Map { corners: at, .. } = corners.layouts[s.0].kind else {
            continue;
        };
        let uses = &model.surface(s).outer.uses;
        let names: Vec<&str> = at
            .iter()
            .map(|&p| model.vertex(uses[p].start).name.as_str())
            .collect();
        let sets = revisits
            .tried
            .get(&s)
            .map_or(0, |t| t.iter().filter(|e| e.scheme == Scheme::Map).count());
        let why = format!(
            "the map on {} (corner set {} of at most {MAX_CORNER_SETS}) has a grid cell angle of sine {sine:.3} < {AUTO_MIN_SINE} with the assigned counts",
            names.join(" "),
            sets + 1
        );
        let scheme = Excluded {
            scheme: Scheme::Map,
            corners: (sets + 1 < MAX_CORNER_SETS).then_some(at),
            why,
        };
        changed |= give_up(model, options, corners, s, scheme, revisits);
    }
    changed
}

/// Lay out `s` again without `scheme` (and without the schemes it gave up before).
fn give_up(
    model: &Model,
    options: &CornerOptions,
    corners: &mut Corners,
    s: SurfaceId,
    scheme: Excluded,
    revisits: &mut Revisits,
) -> bool {
    let before = corners.layouts[s.0].kind.clone();
    let tried = revisits.tried.entry(s).or_default();
    tried.push(scheme);
    let excluded = with_triangle_excluded(tried);
    // The diagnostics are the first choice's, already reported, or not errors of its own.
    let mut ignored = Vec::new();
    match pick_surface(model, s, options, &excluded, &mut ignored) {
        Some(layout) if layout.kind != before => {
            corners.layouts[s.0] = layout;
            true
        }
        _ => false,
    }
}
