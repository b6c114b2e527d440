//! Corner picking for a whole model: strategy, pins and schemes per surface, and diagnostics.
//!
//! In: a [`Model`] and [`CornerOptions`]. Out: [`Corners`] (one [`Layout`] per surface, in model
//! order) or, when some surface cannot be laid out, `None` and diagnostics saying why.
//!
//! Per scheme:
//! - `map`: [`pick_map`] with the chosen [`Strategy`]; infeasible pins or no feasible choice is an
//!   error of class infeasible (exit 3) naming the sides that cannot match and why.
//! - `pave`: no corners.
//! - `triangle`: [`pick_triangle`] (every choice, best quality among those the triangle rules
//!   allow); none is an error of class infeasible.
//! - `submap`: [`type_loops`]: vertex types, logical directions, equal-sum pairs; a loop whose
//!   rule no types can meet is E0404, a self-overlapping logical shape W0403.
//! - `auto`: each candidate scheme is checked on its own rules first; the first good enough
//!   one that can work is taken (`auto.rs`). [`AutoChoice::why`] says why, in one line.
//! - Still provisional: a map or triangle loop with too few vertices for its corners (a disk
//!   bounded by one circle) is paved until corners on mesh nodes exist (silently, so the
//!   examples still check clean; `meshc corners` says so).
//!
//! Each stand-in marks its layout with a [`Provisional`] value.

use super::exhaustive::{self, choice_count, EXHAUSTIVE_BELOW, EXHAUSTIVE_LIMIT, FALLBACK_BUDGET};
use super::heuristic::{self, Require};
use super::provable::{self, Why};
use super::quality::{better, map_feasible, map_quality};
use super::shift;
use super::submap::{self_touching_vertices, type_loops, SubmapError, SubmapLoop, SubmapTyping};
use super::triangle::{pick_triangle, TrianglePick};
use super::view::{Achievable, Count, LoopView, Pins, Step, Tally};
use super::{
    smallest_angle, AutoChoice, CornerOptions, Corners, Excluded, Layout, LayoutKind, Method,
    Origin, Provisional, Quality, ShiftGain, Strategy,
};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::model::fixes;
use crate::model::geometry::signed_angle;
use crate::model::{CurveId, LoopKind, Model, Surface, SurfaceId, VertexId};
use crate::source::Span;
use crate::syntax::ast::Scheme;
use std::collections::BTreeMap;
use surface_fixes::Shape;

#[path = "auto.rs"]
mod auto;
pub use auto::AUTO_TRIANGLE_THRESHOLD;
#[path = "pick_fixes.rs"]
mod surface_fixes;

/// `auto` maps a surface when its best feasible map choice has at most this total quality.
/// Four corners of 150° alone cost 4 · 2 · (2/3 · 7/6)^1.7 ≈ 5.2, so 5.0 maps the octagon of
/// Figure 2 (3.79: corners of 135° plus turning) and rejects coarse circles (a 12-gon: 7.38).
pub const AUTO_MAP_THRESHOLD: f64 = 5.0;

/// `auto` does not map a surface whose map sides would pass more than one vertex above this
/// angle (degrees): an L bends its side around one reflex vertex well, a comb of fins does not.
pub const AUTO_REFLEX_DEGREES: f64 = 225.0;

/// `auto` submaps only when every vertex angle is within this many degrees of a multiple of
/// 90 and no curve turns by more.
pub const SUBMAP_ANGLE_TOLERANCE: f64 = 20.0;

/// At most this many ways of placing pins on repeated vertices are tried.
/// A vertex whose interior angle exceeds 180° by more than this is reflex (radians, 1°).
const REFLEX_TOLERANCE: f64 = std::f64::consts::PI / 180.0;

const PIN_ASSIGNMENTS: usize = 64;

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
    (
        Some(Corners {
            layouts: layouts.into_iter().flatten().collect(),
        }),
        diagnostics,
    )
}

/// [`pick`] surface by surface: the layout of every surface that has one (`None` where the
/// surface failed), even when another failed, for tools that show what could be decided
/// (`meshc render`).
pub fn pick_each(model: &Model, options: &CornerOptions) -> (Vec<Option<Layout>>, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let mut layouts = Vec::with_capacity(model.surfaces.len());
    for i in 0..model.surfaces.len() {
        layouts.push(pick_surface(
            model,
            SurfaceId(i),
            options,
            &[],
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

    fn warn_pins_unused(&mut self, why: &str) {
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
    fn pins(&mut self, capacity: usize, scheme: &str) -> Option<Vec<Pins>> {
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

    fn triangle(&mut self) -> Option<Layout> {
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
    fn best_triangle(&self, placements: &[Pins]) -> Option<(TrianglePick, Pins)> {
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
    fn triangle_layout(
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

    /// The error for a triangle surface whose every choice of corners breaks the rules.
    fn triangle_infeasible(&self, pins: &Pins, placements: &[Pins]) -> Diagnostic {
        let name = self.name();
        let (code, message) = if pins.is_empty() {
            (
                Code::E0403,
                format!("no choice of three corners lets `{name}` be meshed as a triangle"),
            )
        } else {
            let pinned: Vec<String> = pins
                .positions()
                .iter()
                .map(|&p| format!("`{}`", self.vertex_name(p)))
                .collect();
            (
                Code::E0402,
                format!(
                    "no choice of three corners lets `{name}` be meshed as a triangle with {} pinned",
                    pinned.join(", ")
                ),
            )
        };
        let mut d = Diagnostic::at(code, message, self.surface.name_span, "no feasible corners")
            .with_note(
                "a triangle needs sides a, b, c with a + b + c even and each side at most the other two minus 2",
            );
        for pin in &self.surface.pins {
            d = d.with_secondary(pin.span, "pinned corner");
        }
        let uses = self.surface.outer.uses.iter().map(|u| u.curve);
        d = self.with_hard_labels(d, uses, &mut Vec::new());
        let fixes = self.triangle_fixes(&Shape::Triangle { placements });
        if !fixes.is_empty() {
            return d.with_fixes(fixes);
        }
        let also = if pins.is_empty() {
            format!("or mesh `{name}` with pave")
        } else {
            "or remove some pins".to_string()
        };
        d.with_help(format!(
            "change the hard counts so that no side needs more intervals than the other two minus 2, {also}"
        ))
    }

    /// The best map pick over every placement of the pins.
    fn best_map(&mut self, placements: &[Pins], strategy: Strategy) -> (MapPick, Pins) {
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

    /// `d` with a secondary label on the hard count of each of `curves` not yet `labelled`
    /// ("`top` hard-set to 4"), once per curve.
    fn with_hard_labels(
        &self,
        mut d: Diagnostic,
        curves: impl IntoIterator<Item = CurveId>,
        labelled: &mut Vec<CurveId>,
    ) -> Diagnostic {
        for id in curves {
            let curve = self.model.curve(id);
            if let (Some(n), false) = (curve.hard, labelled.contains(&id)) {
                labelled.push(id);
                d = d.with_secondary(
                    curve.attrs.hard.unwrap_or(curve.name_span),
                    format!("`{}` hard-set to {n}", curve.name),
                );
            }
        }
        d
    }

    /// How far a curve's count is searched for a fit before "make it soft" is offered.
    const SOFT_FIT_SEARCH: i64 = 4096;

    /// A map with its corners on mesh nodes whose curves are all hard-set either fits its four
    /// corners or never will: say so here, in the loop's own terms, before any global solve,
    /// with the hard counts that would fit.
    fn node_corners_cannot_fit(
        &self,
        plan: &super::nodes::PiecePlan,
        all_reflex: bool,
    ) -> Option<Diagnostic> {
        let uses = &self.surface.outer.uses;
        let lengths: Vec<i64> = uses
            .iter()
            .map(|u| self.model.curve(u.curve).hard.map(i64::from))
            .collect::<Option<_>>()?;
        let shares = &plan.corners_per_use;
        if super::nodes::corners_fit(&lengths, shares) {
            return None;
        }
        let total: i64 = lengths.iter().sum();
        let why = if all_reflex {
            "its vertices are all reflex"
        } else {
            "it has fewer than four vertices"
        };
        let error = Diagnostic::at(
            Code::E0403,
            format!("`{}` cannot be mapped with its corners on mesh nodes", self.name()),
            self.surface.name_span,
            "every curve of its loop is hard-set",
        )
        .with_note(format!(
            "{why}, so its four corners sit on mesh nodes strictly inside its curves and cut the loop into sides a, b, a, b: {}",
            if total % 2 != 0 {
                format!("the loop needs an even number of intervals, but these hard counts add up to {total}")
            } else {
                "these hard counts leave no nodes where the four corners make opposite sides equal (a curve holding k corners needs at least k + 1 intervals)".to_string()
            }
        ));
        let error = self.with_hard_labels(error, uses.iter().map(|u| u.curve), &mut Vec::new());
        let mut seen: Vec<CurveId> = Vec::new();
        let (mut fixes, mut soft) = (Vec::new(), Vec::new());
        for u in uses {
            if seen.contains(&u.curve) {
                continue;
            }
            seen.push(u.curve);
            let c = self.model.curve(u.curve);
            let Some(n) = c.hard else { continue };
            // The nearest count of this curve that fits, the others as they are.
            let fits_with = |m: i64| {
                let changed: Vec<i64> = uses
                    .iter()
                    .zip(&lengths)
                    .map(|(w, &l)| if w.curve == u.curve { m } else { l })
                    .collect();
                super::nodes::corners_fit(&changed, shares)
            };
            let n = i64::from(n);
            let nearest = (1..=64i64)
                .flat_map(|d| [n + d, n - d])
                .find(|&m| m >= 1 && m <= i64::from(crate::model::MAX_INTERVALS) && fits_with(m));
            if let Some(m) = nearest.and_then(|m| u32::try_from(m).ok()) {
                fixes.extend(fixes::set_hard(c, m));
            }
            // A soft curve takes whatever count fits, if some count does (searched up to a
            // bound: each test is linear in the loop, and an error must stay quick).
            if (1..=(2 * total + 64).min(Self::SOFT_FIT_SEARCH)).any(fits_with) {
                soft.extend(fixes::make_soft(c));
            }
        }
        fixes.extend(soft);
        if self.pave_works() {
            fixes.push(fixes::mesh_with(self.surface, "pave"));
        }
        Some(error.with_fixes(fixes))
    }

    fn map(&mut self, strategy: Strategy) -> Option<Layout> {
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
            if let Some(plan) = super::nodes::plan(&turning) {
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

    /// The loops of the surface as submapping sees them.
    fn submap_loops(&self) -> Vec<SubmapLoop> {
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
    fn not_submappable(&self) -> Option<String> {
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

    fn submap(&mut self, auto: Option<AutoChoice>) -> Option<Layout> {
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

    fn warn_if_overlapping(&mut self, typing: &SubmapTyping, outer: &SubmapLoop) {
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

    /// The error for a map surface with no feasible corners.
    fn infeasible(
        &self,
        got: &MapPick,
        pins: &Pins,
        placements: &[Pins],
        strategy: Strategy,
    ) -> Diagnostic {
        let name = self.name();
        let pinned_names: Vec<String> = pins
            .positions()
            .iter()
            .map(|&p| format!("`{}`", self.vertex_name(p)))
            .collect();
        // Explain with the choice whose shape is best, counts aside: the corners the user would
        // expect, and why they fail.
        let example = if pins.len() == 4 {
            Some([0, 1, 2, 3].map(|k| pins.positions()[k]))
        } else if got.method == Method::SmallestAngle {
            smallest_angle::pick(&self.view, pins)
        } else if self.view.len() < EXHAUSTIVE_BELOW {
            exhaustive::search(&self.view, pins, Require::Anything, u64::MAX)
                .best
                .map(|b| b.0)
        } else {
            heuristic::pick(&self.view, pins, Require::Anything).map(|mut c| {
                c.sort_unstable();
                c
            })
        };
        let (code, message, label) = match (got.method, pins.len()) {
            (_, 4) => (
                Code::E0402,
                format!("`{name}` cannot be mapped with its pinned corners"),
                "opposite sides cannot match",
            ),
            (Method::SmallestAngle, _) => (
                Code::E0403,
                format!("`{name}` cannot be mapped with its smallest-angle corners"),
                "opposite sides cannot match",
            ),
            (_, 0) if got.proven => (
                Code::E0403,
                format!("no choice of corners lets `{name}` be mapped"),
                "no feasible corners",
            ),
            (_, _) if got.proven => (
                Code::E0402,
                format!(
                    "no choice of corners lets `{name}` be mapped with {} pinned",
                    pinned_names.join(", ")
                ),
                "no feasible corners",
            ),
            (_, _) => (
                Code::E0403,
                format!("found no feasible corners for `{name}`"),
                "no feasible corners found",
            ),
        };
        let mut d = Diagnostic::at(code, message, self.surface.name_span, label);
        for pin in &self.surface.pins {
            d = d.with_secondary(pin.span, "pinned corner");
        }
        if got.method == Method::SmallestAngle && pins.len() < 4 {
            d = d.with_note("`--corners smallest-angle` tries only the four smallest angles");
        } else if pins.len() < 4 && got.proven {
            d = d.with_note(
                "opposite sides need equal interval counts, and every choice of corners leaves a pair that cannot have them",
            );
        } else if pins.len() < 4 {
            let searched = format!(
                "stopped after {} of {} choices",
                got.examined,
                choice_count(self.view.len(), pins.len())
            );
            d = d.with_note(match got.method.provable_case() {
                Some(provable::Case::SearchForBounds) => format!(
                    "the provable cases need soft curves with `min` 1 and no `max` or `even`; the search for other bounds {searched}"
                ),
                Some(_) => format!("the search over every choice containing the pins {searched}"),
                None => format!("the heuristic found none, and the fallback search {searched}"),
            });
        }
        if let Some(why) = got.why.as_ref().and_then(|w| self.why_words(w)) {
            d = d.with_note(why);
        }
        let mut fixes = Vec::new();
        let mut all_conflicts = Vec::new();
        if let Some(corners) = example {
            let conflicts = self.conflicts(corners);
            let lead = if pins.len() == 4 || got.method == Method::SmallestAngle {
                String::new()
            } else {
                let names: Vec<String> = corners
                    .iter()
                    .map(|&p| format!("`{}`", self.vertex_name(p)))
                    .collect();
                format!("with corners {}: ", names.join(", "))
            };
            let mut labelled = Vec::new();
            for c in &conflicts {
                d = d.with_note(format!("{lead}{}", self.conflict_note(c)));
                fixes.push(self.conflict_fix(c));
                for &(first, len) in &c.sides() {
                    let uses = &self.surface.outer.uses;
                    let side = (0..len).map(|k| uses[(first + k) % self.view.len()].curve);
                    d = self.with_hard_labels(d, side, &mut labelled);
                }
            }
            all_conflicts = conflicts;
        }
        let checked = self.map_fixes(
            &all_conflicts,
            &Shape::Map {
                placements,
                strategy,
            },
        );
        if !checked.is_empty() {
            return d.with_fixes(checked);
        }
        let also = match (got.method, pins.len()) {
            (_, 4) => "pin other corners".to_string(),
            (Method::SmallestAngle, _) => {
                "use `--corners auto`, which searches for feasible corners".to_string()
            }
            (_, p) if p > 0 => "remove some pins".to_string(),
            _ => format!("mesh `{name}` with pave"),
        };
        fixes.push(format!("or {also}"));
        d.with_help(fixes.join("; "))
    }

    /// The provable path's reason why no choice exists, in the loop's words.
    fn why_words(&self, why: &Why) -> Option<String> {
        let curve = |p: usize| {
            format!(
                "`{}`",
                self.model.curve(self.surface.outer.uses[p].curve).name
            )
        };
        let vertex = |p: usize| format!("`{}`", self.vertex_name(p));
        Some(match why {
            Why::OddTotal { total } => format!(
                "every curve is hard-set, so opposite sides are equal only if both pairs of opposite corners halve the loop, and its hard counts add up to {total}, which is odd"
            ),
            Why::TooFewHalvings { total, pairs } => {
                let lead = format!(
                    "every curve is hard-set, so both pairs of opposite corners must halve the loop's {total} intervals"
                );
                let pinned = if self.surface.pins.is_empty() {
                    ""
                } else {
                    " through the pinned corners"
                };
                match pairs.as_slice() {
                    [] => format!("{lead}, and no pair of vertices{pinned} does"),
                    [(a, b)] => format!(
                        "{lead}, and only {} and {} do",
                        vertex(*a),
                        vertex(*b)
                    ),
                    many => {
                        let list: Vec<String> = many
                            .iter()
                            .map(|&(a, b)| format!("{} and {}", vertex(a), vertex(b)))
                            .collect();
                        format!("{lead}; the pairs that do ({}) cannot all be corners with the pins", list.join(", "))
                    }
                }
            }
            Why::NoEqualSides { soft } => match soft.as_slice() {
                [s] => format!(
                    "only {} is soft, so three sides are hard-set: two opposite ones need equal sums, and the side with {} needs at most the intervals of the side opposite it; no choice of corners does both",
                    curve(*s),
                    curve(*s)
                ),
                [s, t] => format!(
                    "only {} and {} are soft: no choice puts them on adjacent sides that each need at most the intervals of the hard-set side opposite, and none puts them on one side or on opposite sides with the other two sides hard-set to equal sums",
                    curve(*s),
                    curve(*t)
                ),
                _ => return None,
            },
            Why::EmptyCurve { .. } | Why::Searched => return None,
        })
    }

    fn vertex_name(&self, position: usize) -> &str {
        &self
            .model
            .vertex(self.surface.outer.uses[position].start)
            .name
    }

    /// The sides of four corners as (first use, number of uses).
    fn sides(&self, corners: [usize; 4]) -> [(usize, usize); 4] {
        let n = self.view.len();
        [0, 1, 2, 3].map(|k| {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            (a, (b + n - a) % n)
        })
    }

    /// Why each pair of opposite sides of a choice cannot match (empty when they can).
    fn conflicts(&self, corners: [usize; 4]) -> Vec<Conflict> {
        let sides = self.sides(corners);
        let tally =
            |(first, len): (usize, usize)| self.view.chain(first, (first + len) % self.view.len());
        let mut out = Vec::new();
        for k in 0..2 {
            let (p, q) = (sides[k], sides[k + 2]);
            if let Some(c) = Conflict::between(p, tally(p), q, tally(q)) {
                out.push(c);
            }
        }
        out
    }

    /// `side `b1 b2 b3 b4``, in the loop's words.
    fn side_words(&self, (first, len): (usize, usize)) -> String {
        let n = self.view.len();
        let names: Vec<&str> = (0..len)
            .map(|k| {
                let u = &self.surface.outer.uses[(first + k) % n];
                self.model.curve(u.curve).name.as_str()
            })
            .collect();
        match names.len() {
            0..=4 => format!("side `{}`", names.join(" ")),
            k => format!("side `{}` … `{}` ({k} curves)", names[0], names[k - 1]),
        }
    }

    fn side_uses(&self, (first, len): (usize, usize)) -> Vec<&crate::model::CurveUse> {
        let n = self.view.len();
        (0..len)
            .map(|k| &self.surface.outer.uses[(first + k) % n])
            .collect()
    }

    fn curve_names(&self, (first, len): (usize, usize)) -> Vec<String> {
        let n = self.view.len();
        (0..len)
            .map(|k| {
                let u = &self.surface.outer.uses[(first + k) % n];
                format!("`{}`", self.model.curve(u.curve).name)
            })
            .collect()
    }

    fn conflict_note(&self, c: &Conflict) -> String {
        match c {
            Conflict::Empty { side } => format!(
                "{} has a curve whose bounds allow no interval count",
                self.side_words(*side)
            ),
            Conflict::Disjoint { big, small } => {
                let (bw, sw) = (self.side_words(big.0), self.side_words(small.0));
                if big.1.is_fixed() && small.1.is_fixed() && all_hard(&big.1) && all_hard(&small.1)
                {
                    format!(
                        "{bw} is hard-set to {} but the opposite {sw} to {}",
                        big.1.lo, small.1.lo
                    )
                } else {
                    format!(
                        "{bw} {}, but the opposite {sw} {}",
                        floor_words(&big.1),
                        ceiling_words(&small.1)
                    )
                }
            }
            Conflict::Parity { p, q, only } => {
                let (pw, qw) = (self.side_words(p.0), self.side_words(q.0));
                match only {
                    Some((value, forced)) => {
                        let fw = if *forced == Which::P { &pw } else { &qw };
                        let ft = if *forced == Which::P { &p.1 } else { &q.1 };
                        format!(
                            "the only count both {pw} and the opposite {qw} can reach is {value}, but {fw} is always {} ({})",
                            parity_word(ft),
                            parity_reason(ft)
                        )
                    }
                    None => format!(
                        "{pw} is always {} ({}) but the opposite {qw} always {} ({})",
                        parity_word(&p.1),
                        parity_reason(&p.1),
                        parity_word(&q.1),
                        parity_reason(&q.1)
                    ),
                }
            }
        }
    }

    fn conflict_fix(&self, c: &Conflict) -> String {
        match c {
            Conflict::Empty { side } => format!(
                "fix the `min`/`max`/`even` of the curves on {}",
                self.side_words(*side)
            ),
            Conflict::Disjoint { big, small } => {
                let small_names = self.curve_names(small.0);
                let big_names = self.curve_names(big.0);
                let target = big.1.lo;
                let or_more = if big.1.is_fixed() { "" } else { " or more" };
                if small.1.is_fixed() && all_hard(&small.1) && small_names.len() == 1 {
                    if big.1.is_fixed() && all_hard(&big.1) && big_names.len() == 1 {
                        format!(
                            "hard-set {} to {target} like {}, or make one of them soft",
                            small_names[0], big_names[0]
                        )
                    } else {
                        format!(
                            "hard-set {} to {target}{or_more}, or make it soft",
                            small_names[0]
                        )
                    }
                } else if small.1.is_fixed() && all_hard(&small.1) {
                    format!(
                        "make one of {} soft, or raise their hard counts to {target}{or_more} in all",
                        small_names.join(", ")
                    )
                } else {
                    format!(
                        "let {} reach {target} (raise a `max` or a hard count), or let {} come down to {}",
                        self.side_words(small.0),
                        self.side_words(big.0),
                        small.1.achievable().and_then(|a| a.hi).unwrap_or(target)
                    )
                }
            }
            Conflict::Parity { p, q, .. } => {
                let (mut hard, mut even) = (Vec::new(), Vec::new());
                for side in [p.0, q.0] {
                    for u in self.side_uses(side) {
                        let curve = self.model.curve(u.curve);
                        let name = format!("`{}`", curve.name);
                        if curve.hard.is_some() {
                            hard.push(name);
                        } else if curve.even {
                            even.push(name);
                        }
                    }
                }
                let mut ways = Vec::new();
                if !hard.is_empty() {
                    ways.push(format!("change the hard count of {} by one", one_of(&hard)));
                }
                if !even.is_empty() {
                    ways.push(format!("drop `even` from {}", one_of(&even)));
                }
                if ways.is_empty() {
                    ways.push("make a curve of either side soft and not even".to_string());
                }
                ways.join(", or ")
            }
        }
    }
}

/// `` `a` `` or "one of `a`, `b`".
fn one_of(names: &[String]) -> String {
    match names {
        [one] => one.clone(),
        many => format!("one of {}", many.join(", ")),
    }
}

fn all_hard(t: &Tally) -> bool {
    t.hard_curves == t.curves
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Why a side cannot go below its least count.
fn floor_words(t: &Tally) -> String {
    let lo = t.lo;
    if t.is_fixed() {
        return if all_hard(t) {
            format!("is hard-set to {lo}")
        } else {
            format!("can only have {lo} intervals")
        };
    }
    if t.hard_curves == 0 && lo == u64::from(t.curves) {
        return format!(
            "has {}, so at least {}",
            plural(t.curves as usize, "curve", "curves"),
            plural(lo as usize, "interval", "intervals")
        );
    }
    if t.hard_sum > 0 {
        format!(
            "needs at least {lo} intervals (hard-set {} plus at least {} on its other curves)",
            t.hard_sum,
            lo - t.hard_sum
        )
    } else {
        format!("needs at least {lo} intervals (its curves' `min` bounds)")
    }
}

/// Why a side cannot go above its greatest count.
fn ceiling_words(t: &Tally) -> String {
    if t.is_fixed() {
        return if all_hard(t) {
            format!("is hard-set to {}", t.lo)
        } else {
            format!("can only have {} intervals", t.lo)
        };
    }
    match t.achievable().and_then(|a| a.hi) {
        Some(hi) => format!("can have at most {hi} intervals (its curves' `max` bounds)"),
        None => "has no upper limit".to_string(),
    }
}

fn parity_word(t: &Tally) -> &'static str {
    if t.lo % 2 == 0 {
        "even"
    } else {
        "odd"
    }
}

fn parity_reason(t: &Tally) -> String {
    if t.is_fixed() {
        if all_hard(t) {
            format!("hard-set to {}", t.lo)
        } else {
            format!("fixed at {}", t.lo)
        }
    } else if t.hard_sum > 0 {
        format!(
            "hard-set {} plus even curves, which change in steps of 2",
            t.hard_sum
        )
    } else {
        "its curves are even or fixed".to_string()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    P,
    Q,
}

/// A side: (first use, number of uses) and its tally.
type SideData = ((usize, usize), Tally);

/// Why two opposite sides cannot be given the same count.
#[derive(Debug, Clone)]
enum Conflict {
    /// A curve on the side admits no count at all.
    Empty { side: (usize, usize) },
    /// `big` cannot go as low as `small` can go high.
    Disjoint { big: SideData, small: SideData },
    /// The ranges overlap but the parities never agree; `only` is the single shared value and
    /// the side whose parity rules it out, when the overlap is one value.
    Parity {
        p: SideData,
        q: SideData,
        only: Option<(u64, Which)>,
    },
}

impl Conflict {
    fn between(ps: (usize, usize), pt: Tally, qs: (usize, usize), qt: Tally) -> Option<Conflict> {
        let (pa, qa) = match (pt.achievable(), qt.achievable()) {
            (Some(a), Some(b)) => (a, b),
            (None, _) => return Some(Conflict::Empty { side: ps }),
            (_, None) => return Some(Conflict::Empty { side: qs }),
        };
        if pa.common(&qa).is_some() {
            return None;
        }
        let above = |x: &Achievable, y: &Achievable| y.hi.is_some_and(|h| x.lo > h);
        if above(&pa, &qa) {
            return Some(Conflict::Disjoint {
                big: (ps, pt),
                small: (qs, qt),
            });
        }
        if above(&qa, &pa) {
            return Some(Conflict::Disjoint {
                big: (qs, qt),
                small: (ps, pt),
            });
        }
        let low = pa.lo.max(qa.lo);
        let high = match (pa.hi, qa.hi) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let only = match high {
            Some(h) if h == low => {
                let forced = if pa.step != Step::Unit && pa.lo % 2 != low % 2 {
                    Which::P
                } else {
                    Which::Q
                };
                // When both force a parity, describe it as two parities instead.
                if pa.step != Step::Unit && qa.step != Step::Unit {
                    None
                } else {
                    Some((low, forced))
                }
            }
            _ => None,
        };
        Some(Conflict::Parity {
            p: (ps, pt),
            q: (qs, qt),
            only,
        })
    }

    fn sides(&self) -> Vec<(usize, usize)> {
        match self {
            Conflict::Empty { side } => vec![*side],
            Conflict::Disjoint { big, small } => vec![big.0, small.0],
            Conflict::Parity { p, q, .. } => vec![p.0, q.0],
        }
    }
}

/// Every way of choosing `k` of `items`, in lexicographic order.
fn combinations(items: &[usize], k: usize) -> Vec<Vec<usize>> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_lexicographic() {
        assert_eq!(
            combinations(&[1, 4, 7], 2),
            vec![vec![1, 4], vec![1, 7], vec![4, 7]]
        );
        assert_eq!(combinations(&[3], 1), vec![vec![3]]);
    }

    #[test]
    fn floor_words_say_why_a_side_cannot_shrink() {
        use crate::corners::view::Count;
        let four = (0..4).fold(Tally::default(), |t, _| t + Count::soft(1.0).tally());
        assert_eq!(floor_words(&four), "has 4 curves, so at least 4 intervals");
        assert_eq!(floor_words(&Count::hard(3).tally()), "is hard-set to 3");
        let mixed = Count::hard(3).tally() + Count::soft(2.0).with_bounds(2, None).tally();
        assert_eq!(
            floor_words(&mixed),
            "needs at least 5 intervals (hard-set 3 plus at least 2 on its other curves)"
        );
        let capped = Count::soft(2.0).with_bounds(1, Some(4)).tally();
        assert_eq!(
            ceiling_words(&capped),
            "can have at most 4 intervals (its curves' `max` bounds)"
        );
    }
}
