//! The wording of the corner stage's infeasibility errors: a map, triangle or node-corner
//! surface with no feasible corners (E0402, E0403), each side named with what it needs, the
//! conflicts between opposite sides, and the fixes of [`surface_fixes`](super::surface_fixes).
//!
//! In: the surface context and what the search found. Out: [`Diagnostic`]s.

use super::{MapPick, SurfaceCtx};
use crate::codes::Code;
use crate::corners::exhaustive::{choice_count, EXHAUSTIVE_BELOW};
use crate::corners::heuristic::Require;
use crate::corners::provable::Why;
use crate::corners::view::{Pins, Tally};
use crate::corners::{exhaustive, heuristic, provable, smallest_angle, Method, Strategy};
use crate::diagnostic::Diagnostic;
use crate::model::{fixes, CurveId};

use super::conflict::{Conflict, Which};
use super::surface_fixes::Shape;

impl SurfaceCtx<'_> {
    /// The error for a triangle surface whose every choice of corners breaks the rules.
    pub(super) fn triangle_infeasible(&self, pins: &Pins, placements: &[Pins]) -> Diagnostic {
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

    /// `d` with a secondary label on the hard count of each of `curves` not yet `labelled`
    /// ("`top` hard-set to 4"), once per curve.
    pub(super) fn with_hard_labels(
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
    pub(super) fn node_corners_cannot_fit(
        &self,
        plan: &crate::corners::nodes::PiecePlan,
        all_reflex: bool,
    ) -> Option<Diagnostic> {
        let uses = &self.surface.outer.uses;
        let lengths: Vec<i64> = uses
            .iter()
            .map(|u| self.model.curve(u.curve).hard.map(i64::from))
            .collect::<Option<_>>()?;
        let shares = &plan.corners_per_use;
        if crate::corners::nodes::corners_fit(&lengths, shares) {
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
                crate::corners::nodes::corners_fit(&changed, shares)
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

    /// The error for a map surface with no feasible corners.
    pub(super) fn infeasible(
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
    pub(super) fn why_words(&self, why: &Why) -> Option<String> {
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

    pub(super) fn vertex_name(&self, position: usize) -> &str {
        &self
            .model
            .vertex(self.surface.outer.uses[position].start)
            .name
    }

    /// The sides of four corners as (first use, number of uses).
    pub(super) fn sides(&self, corners: [usize; 4]) -> [(usize, usize); 4] {
        let n = self.view.len();
        [0, 1, 2, 3].map(|k| {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            (a, (b + n - a) % n)
        })
    }

    /// Why each pair of opposite sides of a choice cannot match (empty when they can).
    pub(super) fn conflicts(&self, corners: [usize; 4]) -> Vec<Conflict> {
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
    pub(super) fn side_words(&self, (first, len): (usize, usize)) -> String {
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

    pub(super) fn side_uses(&self, (first, len): (usize, usize)) -> Vec<&crate::model::CurveUse> {
        let n = self.view.len();
        (0..len)
            .map(|k| &self.surface.outer.uses[(first + k) % n])
            .collect()
    }

    pub(super) fn curve_names(&self, (first, len): (usize, usize)) -> Vec<String> {
        let n = self.view.len();
        (0..len)
            .map(|k| {
                let u = &self.surface.outer.uses[(first + k) % n];
                format!("`{}`", self.model.curve(u.curve).name)
            })
            .collect()
    }

    pub(super) fn conflict_note(&self, c: &Conflict) -> String {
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

    pub(super) fn conflict_fix(&self, c: &Conflict) -> String {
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
pub(super) fn one_of(names: &[String]) -> String {
    match names {
        [one] => one.clone(),
        many => format!("one of {}", many.join(", ")),
    }
}

pub(super) fn all_hard(t: &Tally) -> bool {
    t.hard_curves == t.curves
}

pub(super) fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Why a side cannot go below its least count.
pub(super) fn floor_words(t: &Tally) -> String {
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
pub(super) fn ceiling_words(t: &Tally) -> String {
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

pub(super) fn parity_word(t: &Tally) -> &'static str {
    if t.lo % 2 == 0 {
        "even"
    } else {
        "odd"
    }
}

pub(super) fn parity_reason(t: &Tally) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn floor_words_say_why_a_side_cannot_shrink() {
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
