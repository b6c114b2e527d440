//! Constraint assembly: a Model and its Corners become a [`Problem`].
//!
//! In: the resolved [`Model`] and the corner stage's [`Corners`]. Out: one variable per curve
//! (in curve order, so `VarId(i)` is `CurveId(i)`) and one row per rule, each with its
//! [`Origin`]: bounds from `hard`/`min`/`max`, `even`, every surface's scheme rule (map: opposite
//! sides equal; triangle: even total, each side at most the other two − 2; pave: even total,
//! every loop ≥ 3, a disk ≥ 4), `constrain` statements and hexable volumes (every curve of their
//! surfaces even). Mesh-node corners (pieces) and submap add their rows in [`side_terms`] and
//! [`scheme_rows`] when the corner stage produces them.

use super::problem::{
    Bound, Cause, Goal, Origin, Problem, Row, RowRelation, VarId, VarKind, Variable,
};
use crate::corners::{Corners, Layout, LayoutKind, Side};
use crate::model::{CurveId, Firmness, Model, Surface, SurfaceId};
use crate::source::Span;
use crate::syntax::ast::Relation;

/// Build the problem. Every curve gets a variable, even one no rule mentions.
pub fn assemble(model: &Model, corners: &Corners) -> Problem {
    // Sized up front: one variable per curve, and about two rows per surface (a map's
    // opposite sides) and one per constraint. Grown by doubling, the two lists of a
    // 100,000-curve model ended with 10 MB of unused slots.
    let mut problem = Problem {
        variables: Vec::with_capacity(model.curves.len()),
        rows: Vec::with_capacity(2 * corners.layouts.len() + model.constraints.len()),
    };
    for (i, curve) in model.curves.iter().enumerate() {
        let id = CurveId(i);
        let bound = |value: i64, cause: Cause, span: Option<Span>| Bound {
            value,
            origin: Origin::new(cause, vec![span.unwrap_or(curve.name_span)]),
        };
        let (lower, upper) = match curve.hard {
            Some(n) => {
                let b = bound(n as i64, Cause::Hard { curve: id }, curve.attrs.hard);
                (b.clone(), Some(b))
            }
            None => {
                let lower = match curve.attrs.min {
                    Some(span) => bound(curve.min as i64, Cause::Min { curve: id }, Some(span)),
                    None => bound(curve.min as i64, Cause::DefaultMin { curve: id }, None),
                };
                let upper = curve
                    .max
                    .map(|m| bound(m as i64, Cause::Max { curve: id }, curve.attrs.max));
                (lower, upper)
            }
        };
        let goal = match curve.firmness {
            Firmness::Soft => curve.goal.and_then(Goal::from_f64),
            Firmness::Hard | Firmness::Free => None,
        };
        problem.add_variable(Variable {
            name: curve.name.clone(),
            kind: VarKind::Curve(id),
            lower,
            upper,
            goal,
        });
        if let Some(n) = curve.hard {
            // `hard` beside `min`/`max` that contradict it: keep both so the conflict is seen.
            let x = VarId(i);
            if curve.attrs.min.is_some() && curve.min > n {
                problem.rows.push(Row::new(
                    [(1, x)],
                    RowRelation::Ge,
                    curve.min as i64,
                    Origin::new(Cause::Min { curve: id }, spans(&[curve.attrs.min])),
                ));
            }
            if let Some(m) = curve.max.filter(|&m| m < n) {
                problem.rows.push(Row::new(
                    [(1, x)],
                    RowRelation::Le,
                    m as i64,
                    Origin::new(Cause::Max { curve: id }, spans(&[curve.attrs.max])),
                ));
            }
        }
        if curve.even {
            problem.rows.push(Row::new(
                [(1, VarId(i))],
                RowRelation::Even,
                0,
                Origin::new(
                    Cause::Even { curve: id },
                    vec![curve.attrs.even.unwrap_or(curve.name_span)],
                ),
            ));
        }
    }
    let mut pieces_so_far = vec![0usize; model.curves.len()];
    for layout in &corners.layouts {
        if let Some(surface) = model.surfaces.get(layout.surface.0) {
            scheme_rows(&mut problem, surface, layout, &mut pieces_so_far);
        }
    }
    for (index, c) in model.constraints.iter().enumerate() {
        let relation = match c.relation {
            Relation::Eq => RowRelation::Eq,
            Relation::Le => RowRelation::Le,
            Relation::Ge => RowRelation::Ge,
            Relation::Even => RowRelation::Even,
        };
        problem.rows.push(Row::new(
            c.terms.iter().map(|&(k, curve)| (k, VarId(curve.0))),
            relation,
            c.constant,
            Origin::new(Cause::Constrain { index }, vec![c.span]),
        ));
    }
    for (v, volume) in model.volumes.iter().enumerate() {
        let Some(hexable) = volume.hexable else {
            continue;
        };
        let mut seen: Vec<CurveId> = Vec::new();
        for &s in &volume.surfaces {
            let Some(surface) = model.surfaces.get(s.0) else {
                continue;
            };
            for u in surface.loops().flat_map(|l| &l.uses) {
                if seen.contains(&u.curve) {
                    continue;
                }
                seen.push(u.curve);
                problem.rows.push(Row::new(
                    [(1, VarId(u.curve.0))],
                    RowRelation::Even,
                    0,
                    Origin::new(
                        Cause::HexableEven {
                            volume: crate::model::VolumeId(v),
                            surface: s,
                            curve: u.curve,
                        },
                        vec![hexable, u.span, volume.name_span],
                    ),
                ));
            }
        }
    }
    problem
}

fn spans(list: &[Option<Span>]) -> Vec<Span> {
    list.iter().flatten().copied().collect()
}

/// The terms a side contributes: each curve use on it, once per use (a cutting curve walked
/// both ways counts twice). With mesh-node corners this is where pieces come in.
pub fn side_terms(surface: &Surface, side: Side) -> Vec<(i64, VarId)> {
    let uses = &surface.outer.uses;
    (0..side.len)
        .map(|k| (1, VarId(uses[(side.first + k) % uses.len()].curve.0)))
        .collect()
}

fn side_spans(surface: &Surface, side: Side) -> Vec<Span> {
    let uses = &surface.outer.uses;
    (0..side.len)
        .map(|k| uses[(side.first + k) % uses.len()].span)
        .collect()
}

/// The rows of one surface's scheme.
///
/// `pieces_so_far` counts, per curve, the pieces earlier node maps cut it into (their numbers
/// continue past them).
pub fn scheme_rows(
    problem: &mut Problem,
    surface: &Surface,
    layout: &Layout,
    pieces_so_far: &mut [usize],
) {
    let id: SurfaceId = layout.surface;
    let n = surface.outer.uses.len();
    let sides = if n == 0 { Vec::new() } else { layout.sides(n) };
    let negate = |terms: Vec<(i64, VarId)>| terms.into_iter().map(|(c, v)| (-c, v));
    match &layout.kind {
        LayoutKind::Map { .. } if sides.len() == 4 => {
            for (a, b) in [(0, 2), (1, 3)] {
                let mut spans = vec![surface.name_span];
                spans.extend(side_spans(surface, sides[a]));
                spans.extend(side_spans(surface, sides[b]));
                let terms = side_terms(surface, sides[a])
                    .into_iter()
                    .chain(negate(side_terms(surface, sides[b])));
                problem
                    .rows
                    .push(opposite_sides_equal(id, (a, b), terms, spans));
            }
        }
        LayoutKind::Triangle { .. } if sides.len() == 3 => {
            let all: Vec<(i64, VarId)> =
                sides.iter().flat_map(|&s| side_terms(surface, s)).collect();
            problem.rows.push(Row::new(
                all,
                RowRelation::Even,
                0,
                Origin::new(
                    Cause::TriangleParity { surface: id },
                    vec![surface.name_span],
                ),
            ));
            for k in 0..3 {
                // side k − (the other two) ≤ −2
                let mut terms = side_terms(surface, sides[k]);
                for j in (0..3).filter(|&j| j != k) {
                    terms.extend(negate(side_terms(surface, sides[j])));
                }
                let mut spans = vec![surface.name_span];
                spans.extend(side_spans(surface, sides[k]));
                problem.rows.push(Row::new(
                    terms,
                    RowRelation::Le,
                    -2,
                    Origin::new(
                        Cause::TriangleInequality {
                            surface: id,
                            side: k,
                        },
                        spans,
                    ),
                ));
            }
        }
        LayoutKind::Pave => {
            let loop_terms = |l: &crate::model::Loop| -> Vec<(i64, VarId)> {
                l.uses.iter().map(|u| (1, VarId(u.curve.0))).collect()
            };
            let all: Vec<(i64, VarId)> = surface.loops().flat_map(loop_terms).collect();
            problem.rows.push(Row::new(
                all,
                RowRelation::Even,
                0,
                Origin::new(Cause::PaveParity { surface: id }, vec![surface.name_span]),
            ));
            for (index, l) in surface.loops().enumerate() {
                problem.rows.push(Row::new(
                    loop_terms(l),
                    RowRelation::Ge,
                    3,
                    Origin::new(
                        Cause::PaveLoopMinimum { surface: id, index },
                        vec![l.span, surface.name_span],
                    ),
                ));
            }
            if surface.holes.is_empty() {
                problem.rows.push(Row::new(
                    loop_terms(&surface.outer),
                    RowRelation::Ge,
                    4,
                    Origin::new(
                        Cause::PaveDiskMinimum { surface: id },
                        vec![surface.outer.span, surface.name_span],
                    ),
                ));
            }
        }
        LayoutKind::NodeMap { plan } => node_map_rows(problem, surface, id, plan, pieces_so_far),
        LayoutKind::Submap { .. } => {
            let loops: Vec<&crate::model::Loop> = surface.loops().collect();
            let uses = |list: &[(usize, usize)]| -> Vec<&crate::model::CurveUse> {
                list.iter()
                    .filter_map(|&(l, i)| loops.get(l)?.uses.get(i))
                    .collect()
            };
            for (axis, (plus, minus)) in layout.equal_sums().iter().enumerate() {
                let (plus, minus) = (uses(plus), uses(minus));
                let terms = plus
                    .iter()
                    .map(|u| (1, VarId(u.curve.0)))
                    .chain(minus.iter().map(|u| (-1, VarId(u.curve.0))));
                let mut spans = vec![surface.name_span];
                spans.extend(plus.iter().chain(&minus).map(|u| u.span));
                problem.rows.push(Row::new(
                    terms,
                    RowRelation::Eq,
                    0,
                    Origin::new(Cause::SubmapOpposite { surface: id, axis }, spans),
                ));
            }
        }
        // A layout whose corners do not make its sides: the checker reports it.
        LayoutKind::Map { .. } | LayoutKind::Triangle { .. } => {}
    }
}

/// The first piece variable of each node-map surface, sorted by surface: piece variables
/// follow the curves, one block per node-map layout in layout order, each use's pieces in
/// walking order (the order [`assemble`] adds them in). One pass over the layouts.
pub fn piece_bases(model: &Model, corners: &Corners) -> Vec<(SurfaceId, usize)> {
    let mut base = model.curves.len();
    let mut bases = Vec::new();
    for layout in &corners.layouts {
        if let LayoutKind::NodeMap { plan } = &layout.kind {
            bases.push((layout.surface, base));
            let surface = model.surfaces.get(layout.surface.0);
            if surface.is_some_and(|s| s.outer.uses.len() == plan.corners_per_use.len()) {
                base += plan.corners_per_use.iter().map(|k| k + 1).sum::<usize>();
            }
        }
    }
    // A surface's first node map is the one its sides are read from (the sort is stable).
    bases.sort_by_key(|&(s, _)| s);
    bases.dedup_by_key(|&mut (s, _)| s);
    bases
}

/// Node map: a variable per piece (≥ 1), the pieces of a use add up to its curve, and the
/// opposite sides made of pieces have equal sums (which also makes the total even).
fn node_map_rows(
    problem: &mut Problem,
    surface: &Surface,
    id: SurfaceId,
    plan: &crate::corners::nodes::PiecePlan,
    pieces_so_far: &mut [usize],
) {
    let uses = &surface.outer.uses;
    if plan.corners_per_use.len() != uses.len() {
        return; // a plan for another loop: the checker reports it
    }
    let mut first_of_use: Vec<usize> = Vec::with_capacity(uses.len());
    for (u, curve_use) in uses.iter().enumerate() {
        let pieces = plan.pieces_of(u);
        let curve = curve_use.curve;
        // Piece numbers per curve continue past earlier splits of the same curve.
        let earlier = pieces_so_far.get(curve.0).copied().unwrap_or(0);
        if let Some(n) = pieces_so_far.get_mut(curve.0) {
            *n += pieces;
        }
        let name = problem.variables[curve.0].name.clone();
        first_of_use.push(problem.variables.len());
        for j in 0..pieces {
            let along_curve = if curve_use.reversed {
                pieces - 1 - j
            } else {
                j
            };
            let index = earlier + along_curve;
            problem.add_variable(Variable {
                name: crate::name::Name::from(format!("{name}[{index}]")),
                kind: VarKind::Piece { curve, index },
                lower: Bound {
                    value: 1,
                    origin: Origin::new(Cause::DefaultMin { curve }, vec![curve_use.span]),
                },
                upper: None,
                goal: None,
            });
        }
        let terms = (0..pieces)
            .map(|j| (1, VarId(first_of_use[u] + j)))
            .chain([(-1, VarId(curve.0))]);
        problem.rows.push(Row::new(
            terms,
            RowRelation::Eq,
            0,
            Origin::new(
                Cause::PieceSum { curve, surface: id },
                vec![curve_use.span, surface.name_span],
            ),
        ));
    }
    for (a, b) in [(0, 2), (1, 3)] {
        let side = |k: usize| {
            plan.sides[k]
                .iter()
                .map(|&(u, j)| VarId(first_of_use[u] + j))
        };
        let terms = side(a).map(|v| (1, v)).chain(side(b).map(|v| (-1, v)));
        let mut spans = vec![surface.name_span];
        for &(u, _) in plan.sides[a].iter().chain(&plan.sides[b]) {
            if !spans.contains(&uses[u].span) {
                spans.push(uses[u].span);
            }
        }
        problem
            .rows
            .push(opposite_sides_equal(id, (a, b), terms, spans));
    }
}

/// The map rule on one pair of opposite sides of surface `id`: `terms` (one side's minus the
/// other's) sum to 0.
fn opposite_sides_equal(
    id: SurfaceId,
    sides: (usize, usize),
    terms: impl IntoIterator<Item = (i64, VarId)>,
    spans: Vec<Span>,
) -> Row {
    Row::new(
        terms,
        RowRelation::Eq,
        0,
        Origin::new(Cause::MapOpposite { surface: id, sides }, spans),
    )
}
