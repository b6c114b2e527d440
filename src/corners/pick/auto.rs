//! `auto`: the scheme of a surface, chosen among candidates each checked on its own rules.
//!
//! In: one surface's context (loop view, pins, strategy). Out: its [`Layout`], with an
//! [`AutoChoice`] listing every candidate examined, whether its rules can hold on this surface
//! alone (corner ranges for map, the vertex-type sum and equal sums for submap, the triangle
//! rules, pave's loop minimums and even total — hard counts, bounds and `even` included), and in
//! one line why the chosen one was taken.
//!
//! Preferred, in order: map when its best feasible corners score at most
//! [`AUTO_MAP_THRESHOLD`] and its sides pass at most one vertex above [`AUTO_REFLEX_DEGREES`];
//! submap when every angle is within [`SUBMAP_ANGLE_TOLERANCE`] of a multiple of 90°, no curve
//! turns more, and its rules hold; triangle when its best feasible corners score at most
//! [`AUTO_TRIANGLE_THRESHOLD`]; pave when its rules hold. When none of these can work, the first
//! scheme whose rules hold at all (map, submap, triangle, in that order) is taken, so `auto`
//! never chooses a scheme that fails where another would not. When no scheme can work, the
//! surface is paved and the interval stage explains why that fails.
//!
//! Every threshold `auto` uses is here, each with its reason: the four above for the choice on
//! one surface, and [`MAX_ROUNDS`], [`AUTO_MIN_SINE`], [`MAX_CORNER_SETS`],
//! [`NEXT_MAP_LIMIT`] and [`STRAIGHT_TOLERANCE`] for choosing again over the whole model
//! (`corners::revisit`).
//!
//! The checks are exact for one surface; rules that couple surfaces (shared curves,
//! `constrain`) are the interval stage's.

use super::infeasible::plural;
use super::SurfaceCtx;
use crate::corners::quality::{better, map_feasible, map_quality};
use crate::corners::submap::{SubmapError, UseRef};
use crate::corners::view::{compatible, Count, LoopView, Pins, Tally};
use crate::corners::MapPick;
use crate::corners::{AutoCandidate, AutoChoice, Layout, LayoutKind, Method, Strategy};
use crate::syntax::ast::Scheme;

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

/// `auto` takes a triangle when its best feasible corners score at most this (the map's
/// threshold: a corner between 60° and 90° costs nothing, a sliver's 10° tip about 1.5).
pub const AUTO_TRIANGLE_THRESHOLD: f64 = 5.0;

/// `auto` chooses again at most this many rounds (each changes one surface's scheme), so a
/// model whose `auto` surfaces keep failing ends in bounded time (`corners::revisit`).
pub const MAX_ROUNDS: usize = 64;

/// `auto` maps a surface only if every cell of the grid gmsh builds from its assigned counts
/// (transfinite interpolation, no smoothing) has corner angles whose sine is at least this:
/// below it a cell is folded (negative), not convex (0) or a sliver.
pub const AUTO_MIN_SINE: f64 = 0.1;

/// A folding map tries at most this many corner sets before map is given up as a whole.
pub const MAX_CORNER_SETS: usize = 3;

/// Radians: a vertex within this of 180° lies on a straight side, and a curve that turns by
/// less is straight. Only an `auto` map with a side that bends (at a vertex or along a curve)
/// can have a grid that folds, so only those grids are measured after solving; this is well
/// below a degree (0.017) and well above the rounding of computed angles.
pub const STRAIGHT_TOLERANCE: f64 = 1e-6;

/// What one candidate would give, before it is chosen.
struct Trial {
    candidate: AutoCandidate,
    /// Good enough to take when no earlier candidate was.
    preferred: bool,
    /// For map and triangle: the corners found, with how they were found.
    corners: Option<(LayoutKind, Method)>,
}

impl Trial {
    fn infeasible(scheme: Scheme, note: String) -> Self {
        Trial {
            candidate: AutoCandidate {
                scheme,
                feasible: false,
                note,
            },
            preferred: false,
            corners: None,
        }
    }

    fn feasible(scheme: Scheme, note: String, preferred: bool) -> Self {
        Trial {
            candidate: AutoCandidate {
                scheme,
                feasible: true,
                note,
            },
            preferred,
            corners: None,
        }
    }

    fn with_corners(mut self, kind: LayoutKind, method: Method) -> Self {
        self.corners = Some((kind, method));
        self
    }
}

impl SurfaceCtx<'_> {
    /// `auto`: see the module documentation.
    pub(super) fn auto(&mut self, strategy: Strategy) -> Option<Layout> {
        let mappable = self.surface.holes.is_empty() && self.view.len() >= 4;
        let placements = if mappable {
            self.pins(4, "map")?
        } else {
            self.pins(self.surface.pins.len(), "submap")?
        };
        let mut auto = AutoChoice {
            map_quality: None,
            threshold: AUTO_MAP_THRESHOLD,
            why: String::new(),
            candidates: Vec::new(),
        };
        let map = self.map_trial(mappable, &placements, strategy, &mut auto);
        let mut trials = vec![self.unless_excluded(map)];
        // Later candidates are examined only when no earlier one is preferred.
        let next: [&dyn Fn(&Self) -> Trial; 3] = [
            &|ctx| ctx.submap_trial(&placements),
            &|ctx| ctx.triangle_trial(&placements),
            &|ctx| ctx.pave_trial(),
        ];
        for trial in next {
            if trials.last().is_some_and(|t| t.preferred) {
                break;
            }
            let t = trial(self);
            trials.push(self.unless_excluded(t));
        }
        let chosen = trials
            .iter()
            .position(|t| t.preferred)
            .or_else(|| trials.iter().position(|t| t.candidate.feasible));
        let scheme = chosen.map_or(Scheme::Pave, |i| trials[i].candidate.scheme);
        let corners = chosen.and_then(|i| trials[i].corners.take());
        self.record(
            &trials,
            scheme,
            chosen.is_some_and(|i| trials[i].preferred),
            &mut auto,
        );
        auto.candidates = trials.into_iter().map(|t| t.candidate).collect();
        match (scheme, corners) {
            (Scheme::Submap, _) => self.submap(Some(auto)),
            (Scheme::Map | Scheme::Triangle, Some((kind, method))) => Some(Layout {
                surface: self.id,
                scheme,
                kind,
                method: Some(method),
                auto: Some(auto),
                provisional: None,
            }),
            _ => {
                self.warn_pins_unused(&format!("`auto` paves `{}`: {}", self.name(), auto.why));
                Some(self.pave(Some(auto), None))
            }
        }
    }

    /// A candidate `auto` chose before for this surface and that the whole model could not take
    /// (no interval assignment, or a folded grid: `corners::revisit`) is not chosen again.
    fn unless_excluded(&self, trial: Trial) -> Trial {
        let scheme = trial.candidate.scheme;
        match self
            .excluded
            .iter()
            .find(|e| e.scheme == scheme && e.corners.is_none())
        {
            Some(e) if trial.candidate.feasible => Trial::infeasible(scheme, e.why.clone()),
            _ => trial,
        }
    }

    /// Map: the best feasible corners, their score and how many reflex vertices the sides pass.
    fn map_trial(
        &mut self,
        mappable: bool,
        placements: &[Pins],
        strategy: Strategy,
        auto: &mut AutoChoice,
    ) -> Trial {
        if !self.surface.holes.is_empty() {
            return Trial::infeasible(Scheme::Map, "map cannot have holes".to_string());
        }
        if !mappable {
            return Trial::infeasible(
                Scheme::Map,
                format!(
                    "{} cannot hold four map corners",
                    plural(self.view.len(), "vertex", "vertices")
                ),
            );
        }
        let banned: Vec<[usize; 4]> = self.excluded.iter().filter_map(|e| e.corners).collect();
        let got = if banned.is_empty() {
            self.best_map(placements, strategy).0
        } else {
            let pins = placements
                .first()
                .cloned()
                .unwrap_or_else(|| Pins::none(self.view.len()));
            next_map(&self.view, &pins, &banned)
        };
        let Some((corners, quality)) = got.choice else {
            let why = match self.excluded.iter().rev().find(|e| e.corners.is_some()) {
                Some(e) => format!("{}; no other map corners", e.why),
                None => "no feasible map corners".to_string(),
            };
            return Trial::infeasible(Scheme::Map, why);
        };
        let q = quality.total();
        auto.map_quality = Some(q);
        let kind = LayoutKind::Map { corners, quality };
        let reflex = (0..self.view.len())
            .filter(|i| !corners.contains(i))
            .filter(|&i| self.view.uses[i].angle.to_degrees() > AUTO_REFLEX_DEGREES)
            .count();
        let other = match banned.len() {
            0 => String::new(),
            _ => format!(
                "{}; other ",
                self.excluded
                    .iter()
                    .rev()
                    .find(|e| e.corners.is_some())
                    .map_or("", |e| e.why.as_str())
            ),
        };
        if q > AUTO_MAP_THRESHOLD {
            Trial::feasible(
                Scheme::Map,
                format!("{other}map corners score {q:.3} > {AUTO_MAP_THRESHOLD}"),
                false,
            )
            .with_corners(kind, got.method)
        } else if reflex > 1 {
            Trial::feasible(
                Scheme::Map,
                format!("{other}map sides would pass {reflex} reflex vertices"),
                false,
            )
            .with_corners(kind, got.method)
        } else {
            Trial::feasible(
                Scheme::Map,
                format!("{other}map corners score {q:.3} <= {AUTO_MAP_THRESHOLD}"),
                true,
            )
            .with_corners(kind, got.method)
        }
    }

    /// Submap: vertex types meeting each loop's rule, then equal sums the counts can reach.
    fn submap_trial(&self, placements: &[Pins]) -> Trial {
        let typing = match self.submap_typing(placements).1 {
            Ok(t) => t,
            Err(SubmapError::RuleUnreachable {
                loop_index,
                sum,
                needed,
            }) => {
                let which = if loop_index == 0 {
                    "the outer loop".to_string()
                } else {
                    format!("hole {loop_index}")
                };
                return Trial::infeasible(
                    Scheme::Submap,
                    format!("submap cannot type {which} (ends - corners - 2 x reversals is {sum}, needs {needed})"),
                );
            }
        };
        for ((plus, minus), axis) in typing.equal_sums().iter().zip(["i", "j"]) {
            if !compatible(&self.use_tally(plus), &self.use_tally(minus)) {
                return Trial::infeasible(
                    Scheme::Submap,
                    format!("the submap's +{axis} and -{axis} curves cannot have equal sums"),
                );
            }
        }
        match self.not_submappable() {
            None => Trial::feasible(
                Scheme::Submap,
                "angles near multiples of 90 degrees".to_string(),
                true,
            ),
            Some(reason) => Trial::feasible(Scheme::Submap, reason, false),
        }
    }

    /// The interval data of some uses, summed.
    fn use_tally(&self, uses: &[UseRef]) -> Tally {
        let loops: Vec<_> = self.surface.loops().collect();
        uses.iter()
            .filter_map(|&(l, i)| loops.get(l)?.uses.get(i))
            .map(|u| Count::of_curve(self.model.curve(u.curve)).tally())
            .fold(Tally::default(), |a, b| a + b)
    }

    /// Triangle: the best corners the triangle rules allow, and their score.
    fn triangle_trial(&self, placements: &[Pins]) -> Trial {
        if !self.surface.holes.is_empty() {
            return Trial::infeasible(Scheme::Triangle, "triangle cannot have holes".to_string());
        }
        if self.view.len() < 3 || self.surface.pins.len() > 3 {
            let why = if self.view.len() < 3 {
                format!(
                    "{} cannot hold three triangle corners",
                    plural(self.view.len(), "vertex", "vertices")
                )
            } else {
                "a triangle has at most three pinned corners".to_string()
            };
            return Trial::infeasible(Scheme::Triangle, why);
        }
        let Some(layout) = self
            .best_triangle(placements)
            .and_then(|(got, pins)| self.triangle_layout(&got, &pins, None))
        else {
            return Trial::infeasible(Scheme::Triangle, "no feasible triangle corners".to_string());
        };
        let (LayoutKind::Triangle { quality, .. }, Some(method)) = (&layout.kind, layout.method)
        else {
            return Trial::infeasible(Scheme::Triangle, "no feasible triangle corners".to_string());
        };
        let q = quality.total();
        let preferred = q <= AUTO_TRIANGLE_THRESHOLD;
        let note = if preferred {
            format!("triangle corners score {q:.3} <= {AUTO_TRIANGLE_THRESHOLD}")
        } else {
            format!("triangle corners score {q:.3} > {AUTO_TRIANGLE_THRESHOLD}")
        };
        Trial::feasible(Scheme::Triangle, note, preferred).with_corners(layout.kind, method)
    }

    /// Pave: every loop at least 3, a disk at least 4, the total even.
    fn pave_trial(&self) -> Trial {
        if self.pave_feasible() {
            Trial::feasible(Scheme::Pave, "pave".to_string(), true)
        } else {
            Trial::infeasible(
                Scheme::Pave,
                "pave needs every loop at least 3, a disk at least 4 and an even total, which the counts cannot reach".to_string(),
            )
        }
    }

    /// The why line once `scheme` is decided: the notes of the candidates examined (pave's
    /// only when it cannot work), then the scheme.
    fn record(&self, trials: &[Trial], scheme: Scheme, preferred: bool, auto: &mut AutoChoice) {
        let notes: Vec<&str> = trials
            .iter()
            .filter(|t| !(t.candidate.scheme == Scheme::Pave && t.candidate.feasible))
            .map(|t| t.candidate.note.as_str())
            .collect();
        let tail = if !trials.iter().any(|t| t.candidate.feasible) {
            "no scheme's rules can hold: pave".to_string()
        } else if preferred {
            scheme.as_str().to_string()
        } else {
            format!("only {} can work", scheme.as_str())
        };
        auto.why = if scheme == Scheme::Map && preferred {
            notes.join("; ")
        } else {
            format!("{}: {tail}", notes.join("; "))
        };
    }
}

/// Map corner sets examined for a surface whose best ones were given up: every choice
/// containing the pins, up to this many (beyond it the map is given up as a whole).
pub const NEXT_MAP_LIMIT: u64 = 50_000;

/// The best feasible map corners containing the pins, other than the `banned` sets (the map
/// `auto` gave up because gmsh's grid of it folds): the next corner set.
fn next_map(view: &LoopView, pins: &Pins, banned: &[[usize; 4]]) -> MapPick {
    let n = view.len();
    let mut pick = MapPick {
        choice: None,
        method: Method::Exhaustive,
        proven: true,
        examined: 0,
        exhaustive_too_large: false,
        why: None,
    };
    if crate::corners::exhaustive::choice_count(n, pins.len()) > NEXT_MAP_LIMIT {
        return pick;
    }
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    let corners = [a, b, c, d];
                    if pins.positions().iter().any(|p| !corners.contains(p))
                        || banned.contains(&corners)
                    {
                        continue;
                    }
                    pick.examined += 1;
                    if !map_feasible(view, corners) {
                        continue;
                    }
                    let q = map_quality(view, corners);
                    if pick
                        .choice
                        .as_ref()
                        .is_none_or(|(_, b)| better(q.total(), b.total()))
                    {
                        pick.choice = Some((corners, q));
                    }
                }
            }
        }
    }
    pick
}
