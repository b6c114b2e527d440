//! Corner picking for a whole model: strategy, pins and schemes per surface, and diagnostics.
//!
//! In: a [`Model`] and [`CornerOptions`]. Out: [`Corners`] (one [`Layout`] per surface, in model
//! order) or, when some surface cannot be laid out, `None` and diagnostics saying why.
//!
//! Per scheme:
//! - `map`: [`pick_map`] with the chosen [`Strategy`]; infeasible pins or no feasible choice is an
//!   error of class infeasible (exit 3) naming the sides that cannot match and why.
//! - `pave`: no corners.
//! - Provisional until issue 4 (triangle, submap, node corners, auto) replaces them:
//!   - `triangle`: the three vertices whose angles are closest to 60°, ties in loop order
//!     (no interval feasibility check yet);
//!   - `submap`: laid out as pave;
//!   - `auto`: map when a feasible choice has total quality at most [`AUTO_MAP_THRESHOLD`],
//!     else pave;
//!   - a map or triangle loop with too few vertices for its corners (a disk bounded by one
//!     circle) is paved until corners on mesh nodes exist (silently, so the examples still
//!     check clean; `meshc corners` says so).
//!
//! Each stand-in marks its layout with a [`Provisional`] value.

use super::exhaustive::{self, choice_count, EXHAUSTIVE_BELOW, EXHAUSTIVE_LIMIT, FALLBACK_BUDGET};
use super::heuristic::{self, Require};
use super::quality::{better, map_feasible, map_quality, triangle_quality};
use super::view::{Achievable, LoopView, Pins, Step, Tally};
use super::{
    smallest_angle, AutoChoice, CornerOptions, Corners, Layout, LayoutKind, Method, Provisional,
    Quality, Strategy,
};
use crate::codes::Code;
use crate::diagnostic::{Diagnostic, Label};
use crate::model::{Model, Surface, SurfaceId, VertexId};
use crate::source::Span;
use crate::syntax::ast::Scheme;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// `auto` maps a surface when its best feasible map choice has at most this total quality
/// (provisional). 2.5 is about four corners of 135° (4 · 2 · 0.5^1.7 ≈ 2.46): a surface whose
/// corners are on average worse than that is paved.
pub const AUTO_MAP_THRESHOLD: f64 = 2.5;

/// At most this many ways of placing pins on repeated vertices are tried.
const PIN_ASSIGNMENTS: usize = 64;

/// What [`pick_map`] found for one loop with fixed pins.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPick {
    /// Corner positions (sorted) and the full quality.
    pub choice: Option<([usize; 4], Quality)>,
    pub method: Method,
    /// With no choice: true when every choice was examined (so none exists).
    pub proven: bool,
    /// Choices examined by a search (0 for the heuristic alone).
    pub examined: u64,
    /// `--corners exhaustive` was asked for but the loop has too many choices.
    pub exhaustive_too_large: bool,
}

impl MapPick {
    fn found(corners: [usize; 4], view: &LoopView, method: Method) -> Self {
        MapPick {
            choice: Some((corners, map_quality(view, corners))),
            method,
            proven: false,
            examined: 0,
            exhaustive_too_large: false,
        }
    }

    fn none(method: Method, proven: bool) -> Self {
        MapPick {
            choice: None,
            method,
            proven,
            examined: 0,
            exhaustive_too_large: false,
        }
    }
}

/// Pick four corners of one loop with the given strategy. Auto: exhaustive below nine curves,
/// else the heuristic, and if it finds nothing feasible a fallback search of at most
/// [`FALLBACK_BUDGET`] choices. `Heuristic` skips the exhaustive step; `Provable` is not
/// available yet and behaves like `Heuristic` here ([`pick`] refuses it earlier).
pub fn pick_map(view: &LoopView, pins: &Pins, strategy: Strategy) -> MapPick {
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
        Strategy::Auto | Strategy::Heuristic | Strategy::Provable => heuristic_path(view, pins),
    }
}

/// The heuristic, then the bounded fallback search.
fn heuristic_path(view: &LoopView, pins: &Pins) -> MapPick {
    if let Some(mut c) = heuristic::pick(view, pins, Require::Feasible) {
        c.sort_unstable();
        return MapPick::found(c, view, Method::Heuristic);
    }
    let search = exhaustive::search(view, pins, Require::Feasible, FALLBACK_BUDGET);
    MapPick {
        choice: search.best,
        method: Method::FallbackSearch,
        proven: search.complete,
        examined: search.examined,
        exhaustive_too_large: false,
    }
}

/// The corners of every surface, or diagnostics saying why some surface has none.
pub fn pick(model: &Model, options: &CornerOptions) -> (Option<Corners>, Vec<Diagnostic>) {
    if options.strategy == Strategy::Provable {
        let d = Diagnostic::new(
            Code::E0003,
            "`--corners provable` is not available yet",
            Label::new(Span::new(0, 0), "while picking corners for this file"),
        )
        .with_note("provable corner picking (§2.2 of the paper) arrives with a later release")
        .with_help("use `--corners auto`: exhaustive below nine curves, else the heuristic with a fallback search");
        return (None, vec![d]);
    }
    let mut diagnostics = Vec::new();
    let mut layouts = Vec::with_capacity(model.surfaces.len());
    let mut failed = false;
    for (i, surface) in model.surfaces.iter().enumerate() {
        let mut ctx = SurfaceCtx {
            model,
            surface,
            id: SurfaceId(i),
            view: LoopView::of_surface(model, surface),
            diagnostics: &mut diagnostics,
        };
        match ctx.layout(options.strategy) {
            Some(layout) => layouts.push(layout),
            None => failed = true,
        }
    }
    if failed || diagnostics.iter().any(Diagnostic::is_error) {
        return (None, diagnostics);
    }
    (Some(Corners { layouts }), diagnostics)
}

struct SurfaceCtx<'a> {
    model: &'a Model,
    surface: &'a Surface,
    id: SurfaceId,
    view: LoopView,
    diagnostics: &'a mut Vec<Diagnostic>,
}

impl SurfaceCtx<'_> {
    fn layout(&mut self, strategy: Strategy) -> Option<Layout> {
        match self.surface.scheme {
            Scheme::Pave => {
                self.warn_pins_unused("a paved surface has no corners");
                Some(self.pave(None, None))
            }
            Scheme::Submap => {
                self.warn_pins_unused("submap surfaces are meshed as pave for now");
                Some(self.pave(None, Some(Provisional::SubmapAsPave)))
            }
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
        let key = |angle: f64| (angle - PI / 3.0).abs();
        let chosen = placements
            .iter()
            .filter_map(|pins| smallest_angle::pick_by(&self.view, pins, 3, key))
            .map(|c| {
                let c: [usize; 3] = [c[0], c[1], c[2]];
                (c, triangle_quality(&self.view, c))
            })
            .min_by(|x, y| x.1.total().total_cmp(&y.1.total()))?;
        Some(Layout {
            surface: self.id,
            scheme: Scheme::Triangle,
            kind: LayoutKind::Triangle {
                corners: chosen.0,
                quality: chosen.1,
            },
            method: Some(Method::ClosestTo60),
            auto: None,
            provisional: Some(Provisional::TriangleByAngle),
        })
    }

    /// The best map pick over every placement of the pins.
    fn best_map(&mut self, placements: &[Pins], strategy: Strategy) -> (MapPick, Pins) {
        let mut best: Option<(MapPick, Pins)> = None;
        for pins in placements {
            let got = pick_map(&self.view, pins, strategy);
            let better = match (&best, &got.choice) {
                (None, _) => true,
                (Some((b, _)), Some((_, q))) => b
                    .choice
                    .as_ref()
                    .is_none_or(|(_, bq)| better(q.total(), bq.total())),
                (Some(_), None) => false,
            };
            if better {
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

    fn map(&mut self, strategy: Strategy) -> Option<Layout> {
        let placements = self.pins(4, "map")?;
        if self.view.len() < 4 {
            self.warn_pins_unused("corners on mesh nodes are not supported yet, so it is paved");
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
                let d = self.infeasible(&got, &pins);
                self.diagnostics.push(d);
                None
            }
        }
    }

    fn auto(&mut self, strategy: Strategy) -> Option<Layout> {
        if !self.surface.holes.is_empty() {
            let auto = AutoChoice {
                map_quality: None,
                threshold: AUTO_MAP_THRESHOLD,
            };
            self.warn_pins_unused("`auto` paves a surface with holes");
            return Some(self.pave(Some(auto), Some(Provisional::AutoThreshold)));
        }
        if self.view.len() < 4 {
            let auto = AutoChoice {
                map_quality: None,
                threshold: AUTO_MAP_THRESHOLD,
            };
            self.warn_pins_unused("`auto` paves a surface with fewer than four vertices");
            return Some(self.pave(Some(auto), Some(Provisional::AutoThreshold)));
        }
        let placements = self.pins(4, "map")?;
        let (got, _) = self.best_map(&placements, strategy);
        let auto = AutoChoice {
            map_quality: got.choice.as_ref().map(|(_, q)| q.total()),
            threshold: AUTO_MAP_THRESHOLD,
        };
        match got.choice {
            Some((corners, quality)) if quality.total() <= AUTO_MAP_THRESHOLD => Some(Layout {
                surface: self.id,
                scheme: Scheme::Map,
                kind: LayoutKind::Map { corners, quality },
                method: Some(got.method),
                auto: Some(auto),
                provisional: Some(Provisional::AutoThreshold),
            }),
            _ => {
                self.warn_pins_unused(&match auto.map_quality {
                    Some(q) => format!(
                        "`auto` paves `{}`: its best map corners score {q:.2}, above {AUTO_MAP_THRESHOLD}",
                        self.name()
                    ),
                    None => format!("`auto` paves `{}`: no choice of map corners is feasible", self.name()),
                });
                Some(self.pave(Some(auto), Some(Provisional::AutoThreshold)))
            }
        }
    }

    /// The error for a map surface with no feasible corners.
    fn infeasible(&self, got: &MapPick, pins: &Pins) -> Diagnostic {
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
            d = d.with_note(format!(
                "the heuristic found none, and the fallback search stopped after {} of {} choices",
                got.examined,
                choice_count(self.view.len(), pins.len())
            ));
        }
        let mut fixes = Vec::new();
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
                    for k in 0..len {
                        let u = &self.surface.outer.uses[(first + k) % self.view.len()];
                        let curve = self.model.curve(u.curve);
                        if let (Some(n), false) = (curve.hard, labelled.contains(&u.curve)) {
                            labelled.push(u.curve);
                            d = d.with_secondary(
                                curve.attrs.hard.unwrap_or(curve.name_span),
                                format!("`{}` hard-set to {n}", curve.name),
                            );
                        }
                    }
                }
            }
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
