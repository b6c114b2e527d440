//! Why two opposite sides of a map cannot be given the same count: a curve that admits no
//! count, ranges that do not meet, or parities that never agree. The wording of the errors
//! (`infeasible.rs`) and their fixes (`surface_fixes.rs`) both start from a [`Conflict`].
//!
//! In: the [`Tally`] of each side. Out: the [`Conflict`] between two of them, if any.

use crate::corners::view::{Achievable, Step, Tally};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Which {
    P,
    Q,
}

/// A side: (first use, number of uses) and its tally.
pub(super) type SideData = ((usize, usize), Tally);

/// Why two opposite sides cannot be given the same count.
#[derive(Debug, Clone)]
pub(super) enum Conflict {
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
    pub(super) fn between(
        ps: (usize, usize),
        pt: Tally,
        qs: (usize, usize),
        qt: Tally,
    ) -> Option<Conflict> {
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

    pub(super) fn sides(&self) -> Vec<(usize, usize)> {
        match self {
            Conflict::Empty { side } => vec![*side],
            Conflict::Disjoint { big, small } => vec![big.0, small.0],
            Conflict::Parity { p, q, .. } => vec![p.0, q.0],
        }
    }
}
