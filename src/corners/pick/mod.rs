//! Corner picking for a whole model: strategy, pins and schemes per surface, and diagnostics.
//!
//! In: a [`Model`] and [`CornerOptions`]. Out: [`Corners`] (one [`Layout`] per surface, in model
//! order) or, when some surface cannot be laid out, `None` and diagnostics saying why.
//!
//! Per scheme:
//! - `map`: [`pick_map`] with the chosen [`Strategy`]; infeasible pins or no feasible choice is an
//!   error of class infeasible (exit 3) naming the sides that cannot match and why.
//! - `pave`: no corners.
//! - `triangle`: [`pick_triangle`](super::triangle::pick_triangle) (every choice, best quality among those the triangle rules
//!   allow); none is an error of class infeasible.
//! - `submap`: [`type_loops`](super::submap::type_loops): vertex types, logical directions, equal-sum pairs; a loop whose
//!   rule no types can meet is E0404, a self-overlapping logical shape W0403.
//! - `auto`: each candidate scheme is checked on its own rules first; the first good enough
//!   one that can work is taken (`auto.rs`). [`AutoChoice::why`] says why, in one line.
//! - Still provisional: a map or triangle loop with too few vertices for its corners (a disk
//!   bounded by one circle) is paved until corners on mesh nodes exist (silently, so the
//!   examples still check clean; `meshc corners` says so).
//!
//! Each stand-in marks its layout with a [`Provisional`] value.
//!
//! This file holds the entry points and the map search paths; each scheme's layout is in its own
//! file (`pins.rs`, `map.rs`, `triangle.rs`, `submap.rs`, `auto.rs` with `auto`'s thresholds),
//! the wording of the infeasibility errors in `infeasible.rs` and their checked fixes in
//! `surface_fixes.rs`. All of them are methods of one `SurfaceCtx` (the surface being laid out,
//! its loop view and where its diagnostics go).

use super::exhaustive::{self, choice_count, EXHAUSTIVE_BELOW, EXHAUSTIVE_LIMIT, FALLBACK_BUDGET};
use super::heuristic::{self, Require};
use super::provable::{self, Why};
use super::quality::{better, map_feasible, map_quality};
use super::shift;
use super::view::{LoopView, Pins};
use super::{
    smallest_angle, AutoChoice, CornerOptions, Corners, Excluded, Layout, LayoutKind, Method,
    Origin, Provisional, Quality, ShiftGain, Strategy,
};
use crate::diagnostic::Diagnostic;
use crate::model::{Model, Surface, SurfaceId};
use crate::syntax::ast::Scheme;

mod auto;
mod conflict;
mod infeasible;
mod map;
mod pins;
mod submap;
mod surface_fixes;
#[cfg(test)]
mod tests;
mod triangle;

pub use auto::{
    AUTO_MAP_THRESHOLD, AUTO_MIN_SINE, AUTO_TRIANGLE_THRESHOLD, MAX_CORNER_SETS, MAX_ROUNDS,
    STRAIGHT_TOLERANCE,
};

/// A vertex whose interior angle exceeds 180° by more than this is reflex (radians, 1°).
const REFLEX_TOLERANCE: f64 = std::f64::consts::PI / 180.0;

/// What [`pick_map`] found for one loop with fixed pins.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPick {
    /// Corner positions (sorted) and the full quality.
    pub choice: Option<([usize; 4], Quality)>,
    pub method: Method,
    /// With no choice: true when no choice exists (every choice was examined, or the provable
    /// path proved it).
    pub proven: bool,
    /// Choices examined by a search (0 for the heuristic alone).
    pub examined: u64,
    /// `--corners exhaustive` was asked for but the loop has too many choices.
    pub exhaustive_too_large: bool,
    /// With no choice from the provable path: why none exists.
    pub why: Option<Why>,
}

impl MapPick {
    fn found(corners: [usize; 4], view: &LoopView, method: Method) -> Self {
        MapPick {
            choice: Some((corners, map_quality(view, corners))),
            method,
            proven: false,
            examined: 0,
            exhaustive_too_large: false,
            why: None,
        }
    }

    fn none(method: Method, proven: bool) -> Self {
        MapPick {
            choice: None,
            method,
            proven,
            examined: 0,
            exhaustive_too_large: false,
            why: None,
        }
    }
}

/// Pick four corners of one loop with the given strategy, then shift them
/// ([`shift::shift`]) when the heuristic, the fallback search or the provable path chose them.
///
/// Auto: exhaustive below nine curves, else the heuristic, and if it finds nothing feasible the
/// provable path ([`provable::pick`]). `Heuristic` skips the exhaustive step and falls back on a
/// search of at most [`FALLBACK_BUDGET`] choices; `Provable` runs the provable path alone.
pub fn pick_map(view: &LoopView, pins: &Pins, strategy: Strategy) -> MapPick {
    let got = pick_map_unshifted(view, pins, strategy);
    let origin = match got.method {
        Method::Heuristic => Origin::Heuristic,
        Method::FallbackSearch => Origin::FallbackSearch,
        Method::Provable(case) => Origin::Provable(case),
        _ => return got,
    };
    let Some((corners, _)) = got.choice else {
        return got;
    };
    let shifted = shift::shift(view, pins, corners);
    if shifted.moves == 0 {
        return got;
    }
    MapPick {
        choice: Some((shifted.corners, shifted.quality)),
        method: Method::Shifted {
            from: origin,
            shift: ShiftGain {
                moves: shifted.moves,
                before: shifted.before.total(),
            },
        },
        ..got
    }
}

/// [`pick_map`] without the shifting step (what the strategy alone chooses).
pub fn pick_map_unshifted(view: &LoopView, pins: &Pins, strategy: Strategy) -> MapPick {
    let n = view.len();
    if n < 4 || pins.len() > 4 {
        return MapPick::none(Method::Exhaustive, true);
    }
    if pins.len() == 4 {
        let corners = [0, 1, 2, 3].map(|k| pins.positions()[k]);
        return if map_feasible(view, corners) {
            MapPick::found(corners, view, Method::Pinned)
        } else {
            MapPick::none(Method::Pinned, true)
        };
    }
    let exhaustive = |budget: u64, method: Method| {
        let search = exhaustive::search(view, pins, Require::Feasible, budget);
        MapPick {
            choice: search.best,
            method,
            proven: search.complete,
            examined: search.examined,
            exhaustive_too_large: false,
            why: None,
        }
    };
    match strategy {
        Strategy::SmallestAngle => match smallest_angle::pick(view, pins) {
            Some(c) if map_feasible(view, c) => MapPick::found(c, view, Method::SmallestAngle),
            _ => MapPick::none(Method::SmallestAngle, false),
        },
        Strategy::Exhaustive if choice_count(n, pins.len()) <= EXHAUSTIVE_LIMIT => {
            exhaustive(u64::MAX, Method::Exhaustive)
        }
        Strategy::Exhaustive => MapPick {
            exhaustive_too_large: true,
            ..heuristic_path(view, pins)
        },
        Strategy::Auto if n < EXHAUSTIVE_BELOW => exhaustive(u64::MAX, Method::Exhaustive),
        Strategy::Auto => match heuristic_only(view, pins) {
            Some(got) => got,
            None => provable_path(view, pins),
        },
        Strategy::Heuristic => heuristic_path(view, pins),
        Strategy::Provable => provable_path(view, pins),
    }
}

/// The heuristic's choice, if it found a feasible one.
fn heuristic_only(view: &LoopView, pins: &Pins) -> Option<MapPick> {
    let mut c = heuristic::pick(view, pins, Require::Feasible)?;
    c.sort_unstable();
    Some(MapPick::found(c, view, Method::Heuristic))
}

/// The heuristic, then the bounded fallback search.
fn heuristic_path(view: &LoopView, pins: &Pins) -> MapPick {
    if let Some(got) = heuristic_only(view, pins) {
        return got;
    }
    let search = exhaustive::search(view, pins, Require::Feasible, FALLBACK_BUDGET);
    MapPick {
        choice: search.best,
        method: Method::FallbackSearch,
        proven: search.complete,
        examined: search.examined,
        exhaustive_too_large: false,
        why: None,
    }
}

/// The provable path of §2.2.
fn provable_path(view: &LoopView, pins: &Pins) -> MapPick {
    let got = provable::pick(view, pins);
    let method = Method::Provable(got.case);
    match got.choice {
        Some(c) => MapPick {
            examined: got.examined,
            ..MapPick::found(c, view, method)
        },
        None => MapPick {
            examined: got.examined,
            why: got.why.clone(),
            ..MapPick::none(method, got.why.is_some())
        },
    }
}

/// The corners of every surface, or diagnostics saying why some surface has none.
pub fn pick(model: &Model, options: &CornerOptions) -> (Option<Corners>, Vec<Diagnostic>) {
    let (layouts, diagnostics) = pick_each(model, options);
    if layouts.iter().any(Option::is_none) || diagnostics.iter().any(Diagnostic::is_error) {
        return (None, diagnostics);
    }
    // Allocated at its size: collecting a `flatten` grows the list by doubling (it cannot
    // tell how many are `Some`), up to 4 MB too long at 100,000 curves.
    let mut picked = Vec::with_capacity(layouts.len());
    picked.extend(layouts.into_iter().flatten());
    (Some(Corners { layouts: picked }), diagnostics)
}

/// [`pick`] surface by surface: the layout of every surface that has one (`None` where the
/// surface failed), even when another failed, for tools that show what could be decided
/// (`meshc render`).
pub fn pick_each(model: &Model, options: &CornerOptions) -> (Vec<Option<Layout>>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut layouts = Vec::with_capacity(model.surfaces.len());
    let avoided = crate::corners::avoid::avoided(model, &options.avoid);
    for i in 0..model.surfaces.len() {
        let excluded = avoided
            .get(&SurfaceId(i))
            .map(|e| crate::corners::avoid::with_triangle_excluded(e.as_slice()))
            .unwrap_or_default();
        layouts.push(pick_surface(
            model,
            SurfaceId(i),
            options,
            &excluded,
            &mut diagnostics,
        ));
    }
    (layouts, diagnostics)
}

/// The layout of one surface; an `auto` surface does not choose the schemes in `excluded`
/// (those it chose before and the rest of the model could not take, `corners::revisit`).
pub fn pick_surface(
    model: &Model,
    id: SurfaceId,
    options: &CornerOptions,
    excluded: &[Excluded],
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Layout> {
    let surface = model.surface(id);
    let mut ctx = SurfaceCtx {
        model,
        surface,
        id,
        view: LoopView::of_surface(model, surface),
        excluded,
        diagnostics,
    };
    ctx.layout(options.strategy)
}

struct SurfaceCtx<'a> {
    model: &'a Model,
    surface: &'a Surface,
    id: SurfaceId,
    view: LoopView,
    /// Schemes `auto` may not choose for this surface.
    excluded: &'a [Excluded],
    diagnostics: &'a mut Vec<Diagnostic>,
}

impl SurfaceCtx<'_> {
    fn layout(&mut self, strategy: Strategy) -> Option<Layout> {
        match self.surface.scheme {
            Scheme::Pave => {
                self.warn_pins_unused("a paved surface has no corners");
                Some(self.pave(None, None))
            }
            Scheme::Submap => self.submap(None),
            Scheme::Triangle => self.triangle(),
            Scheme::Map => self.map(strategy),
            Scheme::Auto => self.auto(strategy),
        }
    }

    fn name(&self) -> &str {
        &self.surface.name
    }

    fn pave(&self, auto: Option<AutoChoice>, provisional: Option<Provisional>) -> Layout {
        Layout {
            surface: self.id,
            scheme: Scheme::Pave,
            kind: LayoutKind::Pave,
            method: None,
            auto,
            provisional,
        }
    }
}

/// Whether a pick of quality `got` (`None`: it found no choice) replaces the one kept so far
/// (`kept`: `None` when nothing is kept yet, `Some(None)` when the kept pick found no choice),
/// over the placements of the pins.
fn replaces(kept: Option<Option<f64>>, got: Option<f64>) -> bool {
    match (kept, got) {
        (None, _) => true,
        (Some(kept), Some(q)) => kept.is_none_or(|k| better(q, k)),
        (Some(_), None) => false,
    }
}
