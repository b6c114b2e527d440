//! Fixes for the corner stage's infeasibility errors, each checked on the surface first.
//!
//! In: a surface that has no feasible corners (its loop view, the placements of its pins, the
//! strategy) and, for map, the conflicts of the corners the error explains with. Out: [`Fix`]es,
//! best first. A candidate changes what some curves allow (another hard count, `soft` instead of
//! `hard`, no `even`, `max` or `min`) or the surface itself (no pins, pave). It is offered only
//! when the corner stage, rerun on the changed loop with the same strategy, finds corners (for
//! pave: when the loop can take an even count of at least 4), so each help line says an edit
//! that works for this surface. With two conflicts, a curve fix is one edit per conflict.

use super::conflict::Conflict;
use super::pick_map;
use super::SurfaceCtx;
use crate::corners::triangle::pick_triangle;
use crate::corners::view::{compatible, Achievable, Count, LoopView, Pins, Step, Tally};
use crate::corners::Strategy;
use crate::diagnostic::{Fix, MAX_FIXES};
use crate::model::fixes;
use crate::model::{CurveId, Firmness, MAX_INTERVALS};

/// New counts for some curves.
type Changes = Vec<(CurveId, Count)>;

/// Whether some new counts settle what a candidate is for.
type Settles<'f> = &'f dyn Fn(&[(CurveId, Count)]) -> bool;

/// One edit and what it changes.
#[derive(Debug, Clone)]
struct Candidate {
    fix: Fix,
    changes: Changes,
}

/// What the surface must be meshable as after a fix.
pub(super) enum Shape<'p> {
    Map {
        placements: &'p [Pins],
        strategy: Strategy,
    },
    Triangle {
        placements: &'p [Pins],
    },
}

/// How far from its hard count a curve's new count is searched.
const HARD_SEARCH: u32 = 64;

/// Of the combinations of per-conflict candidates, at most this many are tried.
const COMBINATIONS: usize = 16;

/// At most this many curves of each conflict (in loop order) are tried for a fix, so an error
/// on a long loop stays quick.
const CURVES_PER_CONFLICT: usize = 8;

/// Triangle loops up to this many curves get curve fixes (each candidate reruns the search
/// over all choices of three corners).
const TRIANGLE_CURVE_FIX_LIMIT: usize = 12;

impl SurfaceCtx<'_> {
    /// The loop with some curves' counts changed.
    fn view_with(&self, changes: &[(CurveId, Count)]) -> LoopView {
        let mut uses = self.view.uses.clone();
        for (u, view) in self.surface.outer.uses.iter().zip(uses.iter_mut()) {
            if let Some((_, c)) = changes.iter().find(|(id, _)| *id == u.curve) {
                view.count = *c;
            }
        }
        LoopView::new(uses)
    }

    /// Whether the corner stage finds corners for the surface after `changes` (`unpinned`:
    /// with its pins removed).
    fn meshable(&self, shape: &Shape, changes: &[(CurveId, Count)], unpinned: bool) -> bool {
        let view = self.view_with(changes);
        let none = [Pins::none(view.len())];
        match shape {
            Shape::Map {
                placements,
                strategy,
            } => {
                let placements = if unpinned { &none[..] } else { placements };
                placements
                    .iter()
                    .any(|p| pick_map(&view, p, *strategy).choice.is_some())
            }
            Shape::Triangle { placements } => {
                let placements = if unpinned { &none[..] } else { placements };
                placements
                    .iter()
                    .any(|p| pick_triangle(&view, p).choice.is_some())
            }
        }
    }

    /// Whether the surface could be paved: one loop whose count can be even and at least 4.
    pub(super) fn pave_works(&self) -> bool {
        self.surface.holes.is_empty() && self.pave_feasible()
    }

    /// Whether pave's rules can hold on this surface alone: every loop at least 3 intervals,
    /// a disk at least 4, the total even (loops share no curves, so each loop's counts are
    /// independent of the others').
    pub(super) fn pave_feasible(&self) -> bool {
        let least = if self.surface.holes.is_empty() { 4 } else { 3 };
        let mut forced_parity = 0;
        let mut free_parity = false;
        for l in self.surface.loops() {
            let tally = l
                .uses
                .iter()
                .map(|u| Count::of_curve(self.model.curve(u.curve)).tally())
                .fold(Tally::default(), |a, b| a + b);
            let Some(reach) = tally.achievable() else {
                return false;
            };
            let at_least = Achievable {
                lo: least,
                hi: None,
                step: Step::Unit,
            };
            let Some(low) = reach.common(&at_least) else {
                return false;
            };
            // Both parities are reachable when a unit step fits above the least value.
            let next = Achievable {
                lo: low + 1,
                hi: None,
                step: Step::Unit,
            };
            if reach.step == Step::Unit && reach.common(&next).is_some() {
                free_parity = true;
            } else {
                forced_parity += low % 2;
            }
        }
        free_parity || forced_parity % 2 == 0
    }

    /// Fixes that change one curve, each settling what `settles` checks: the nearest hard
    /// count that does, `soft` instead of `hard`, no `even`, no `max`, no `min`.
    fn curve_candidates(&self, id: CurveId, settles: Settles) -> Vec<Candidate> {
        let curve = self.model.curve(id);
        if curve.generated {
            return Vec::new();
        }
        let own = Count::of_curve(curve);
        let mut out = Vec::new();
        let mut offer = |fix: Option<Fix>, count: Count| {
            if let Some(fix) = fix {
                let changes = vec![(id, count)];
                if settles(&changes) {
                    out.push(Candidate { fix, changes });
                }
            }
        };
        if let (Firmness::Hard, Some(n)) = (curve.firmness, curve.hard) {
            // Only the bounds the user wrote bind a new count (the model may mirror the hard
            // count in `min`/`max`).
            let min = if curve.attrs.min.is_some() {
                curve.min
            } else {
                1
            };
            let max = curve.max.filter(|_| curve.attrs.max.is_some());
            let allowed = |v: u32| {
                v >= min.max(1)
                    && max.is_none_or(|m| v <= m)
                    && (!curve.even || v % 2 == 0)
                    && v <= MAX_INTERVALS
            };
            let nearest = (1..=HARD_SEARCH)
                .flat_map(|d| [n.checked_add(d), n.checked_sub(d)])
                .flatten()
                .filter(|&v| allowed(v))
                .find(|&v| {
                    settles(&[(
                        id,
                        Count {
                            even: curve.even,
                            ..Count::hard(v)
                        },
                    )])
                });
            if let Some(v) = nearest {
                offer(
                    fixes::set_hard(curve, v),
                    Count {
                        even: curve.even,
                        ..Count::hard(v)
                    },
                );
            }
            if curve.attrs.soft.is_none() && curve.attrs.size.is_none() {
                offer(
                    fixes::make_soft(curve),
                    Count {
                        hard: None,
                        min,
                        max,
                        even: curve.even,
                        goal: f64::from(n),
                    },
                );
            }
        }
        if curve.even {
            offer(fixes::drop_even(curve), Count { even: false, ..own });
        }
        if own.hard.is_none() {
            offer(fixes::drop_max(curve), Count { max: None, ..own });
            if curve.min > 1 {
                offer(fixes::drop_min(curve), Count { min: 1, ..own });
            }
        }
        out
    }

    /// The curves of some sides, each once, in loop order.
    fn curves_of(&self, sides: &[(usize, usize)]) -> Vec<CurveId> {
        let n = self.view.len();
        let mut ids: Vec<CurveId> = Vec::new();
        for &(first, len) in sides {
            for k in 0..len {
                let id = self.surface.outer.uses[(first + k) % n].curve;
                if !ids.contains(&id) {
                    ids.push(id);
                }
            }
        }
        ids
    }

    /// Whether a conflict's sides can match after `changes`.
    fn conflict_settled(&self, conflict: &Conflict, changes: &[(CurveId, Count)]) -> bool {
        let view = self.view_with(changes);
        let n = view.len();
        let tally = |(first, len): (usize, usize)| view.chain(first, (first + len) % n);
        match conflict.sides().as_slice() {
            [side] => tally(*side).achievable().is_some(),
            [p, q] => compatible(&tally(*p), &tally(*q)),
            _ => false,
        }
    }

    /// Fixes for a map surface whose example corners have these conflicts, checked.
    pub(super) fn map_fixes(&self, conflicts: &[Conflict], shape: &Shape) -> Vec<Fix> {
        // Per conflict, the curve fixes that settle it, one kind at a time across its curves
        // (hard counts first: they keep what the user meant), so different curves show up.
        let per_conflict: Vec<Vec<Candidate>> = conflicts
            .iter()
            .map(|c| {
                // The side that cannot reach the other's count first: raising it is the
                // likelier intent.
                let mut sides = c.sides();
                if matches!(c, Conflict::Disjoint { .. }) {
                    sides.reverse();
                }
                let lists: Vec<Vec<Candidate>> = self
                    .curves_of(&sides)
                    .into_iter()
                    .filter(|&id| self.may_change(id))
                    .take(CURVES_PER_CONFLICT)
                    .map(|id| self.curve_candidates(id, &|ch| self.conflict_settled(c, ch)))
                    .collect();
                interleave(lists)
            })
            .collect();
        let curve_level = if per_conflict.is_empty() || per_conflict.iter().any(Vec::is_empty) {
            Vec::new()
        } else {
            combinations(&per_conflict, COMBINATIONS)
        };
        self.checked(curve_level, shape)
    }

    /// Whether a curve has something a fix could change (a hard count, `even`, `max`, `min`).
    fn may_change(&self, id: CurveId) -> bool {
        let c = self.model.curve(id);
        !c.generated && (c.hard.is_some() || c.even || c.max.is_some() || c.min > 1)
    }

    /// Fixes for a triangle surface: any one curve whose change makes it meshable.
    pub(super) fn triangle_fixes(&self, shape: &Shape) -> Vec<Fix> {
        let n = self.view.len();
        if n > TRIANGLE_CURVE_FIX_LIMIT {
            return self.checked(Vec::new(), shape);
        }
        let lists: Vec<Vec<Candidate>> = self
            .curves_of(&[(0, n)])
            .into_iter()
            .filter(|&id| self.may_change(id))
            .map(|id| self.curve_candidates(id, &|ch| self.meshable(shape, ch, false)))
            .collect();
        self.checked(interleave(lists), shape)
    }

    /// The candidates that make the surface meshable, then "no pins" and "pave" where they
    /// work; at most [`MAX_FIXES`], keeping room for the surface-wide ones.
    fn checked(&self, candidates: Vec<Candidate>, shape: &Shape) -> Vec<Fix> {
        let mut surface_wide = Vec::new();
        if let Some(unpin) = fixes::unpin(self.surface) {
            if self.meshable(shape, &[], true) {
                surface_wide.push(unpin);
            }
        }
        if self.pave_works() {
            surface_wide.push(fixes::mesh_with(self.surface, "pave"));
        }
        let room = MAX_FIXES.saturating_sub(surface_wide.len()).max(1);
        let mut out: Vec<Fix> = candidates
            .into_iter()
            .filter(|c| self.meshable(shape, &c.changes, false))
            .map(|c| c.fix)
            .take(room)
            .collect();
        out.extend(surface_wide);
        out
    }
}

/// The first of each list, then the second of each, and so on.
fn interleave(lists: Vec<Vec<Candidate>>) -> Vec<Candidate> {
    let longest = lists.iter().map(Vec::len).max().unwrap_or(0);
    let mut out = Vec::new();
    for k in 0..longest {
        for list in &lists {
            if let Some(c) = list.get(k) {
                out.push(c.clone());
            }
        }
    }
    out
}

/// One candidate per conflict, combined into one fix: the first of each first, then varying
/// the last conflict's choice fastest; at most `limit`. Combinations that change one curve
/// twice (or whose edits overlap) are left out.
fn combinations(per_conflict: &[Vec<Candidate>], limit: usize) -> Vec<Candidate> {
    if let [only] = per_conflict {
        return only.iter().take(limit).cloned().collect();
    }
    let mut out = Vec::new();
    let mut index = vec![0usize; per_conflict.len()];
    'outer: loop {
        let chosen: Vec<&Candidate> = per_conflict
            .iter()
            .zip(&index)
            .map(|(list, &i)| &list[i])
            .collect();
        let mut changes: Changes = Vec::new();
        let mut clash = false;
        for c in &chosen {
            for &(id, count) in &c.changes {
                match changes.iter().find(|(other, _)| *other == id) {
                    Some((_, existing)) if *existing != count => clash = true,
                    Some(_) => {}
                    None => changes.push((id, count)),
                }
            }
        }
        let fixes: Vec<Fix> = chosen.iter().map(|c| c.fix.clone()).collect();
        if let (false, Some(fix)) = (clash, Fix::all(&fixes)) {
            out.push(Candidate { fix, changes });
            if out.len() == limit {
                break;
            }
        }
        // Next index, the last conflict fastest.
        for k in (0..index.len()).rev() {
            index[k] += 1;
            if index[k] < per_conflict[k].len() {
                continue 'outer;
            }
            index[k] = 0;
        }
        break;
    }
    out
}
