//! An [`Explanation`] in the user's words: one diagnostic per contradiction.
//!
//! In: the [`Model`], its [`Corners`], the [`Problem`] and an explanation of one infeasible
//! block. Out: a [`Diagnostic`] — E0503 (the counts contradict: a linear certificate), E0504
//! (parity or divisibility: a modular or rounding certificate) or E0505 (no integer point, no
//! certificate) —
//! whose primary label sits on the decisive curve or rule, with a secondary label on every
//! surface side, hard set and `constrain` line involved, a note with the derivation in curve
//! names (`a + b = c` and `c = a` give `a + b = a`, so `b = 0`) and help built from [`Fix`]es:
//! concrete edits of the source that each remove one item of the contradiction.

use super::{combine, linear_form, Certificate, Explanation, Item, LinearForm};
use crate::codes::Code;
use crate::corners::Corners;
use crate::diagnostic::{Diagnostic, Fix};
use crate::intervals::name_list;
use crate::intervals::problem::{Block, Cause, Problem, RowRelation, VarId};
use crate::model::fixes;
use crate::model::Model;
use crate::source::Span;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

/// `3 a`, `a`, `-2 b` for one term (the sign handled by the caller).
fn term(c: &BigInt, name: &str) -> String {
    if c.is_one() {
        name.to_string()
    } else {
        format!("{c} {name}")
    }
}

/// `Σ c·x  relation  k` written with positive terms on the left, the rest on the right:
/// `a + b = c`, `a ≤ b + c - 2`, `a + b + c is odd`.
pub fn relation_text(
    names: &dyn Fn(VarId) -> String,
    terms: &[(BigInt, VarId)],
    relation: RowRelation,
    constant: &BigInt,
) -> String {
    let side = |ts: Vec<String>| ts.join(" + ");
    let left: Vec<String> = terms
        .iter()
        .filter(|(c, _)| c.is_positive())
        .map(|(c, v)| term(c, &names(*v)))
        .collect();
    let right: Vec<String> = terms
        .iter()
        .filter(|(c, _)| c.is_negative())
        .map(|(c, v)| term(&-c, &names(*v)))
        .collect();
    if relation == RowRelation::Even {
        let all: Vec<String> = terms
            .iter()
            .map(|(c, v)| term(&c.abs(), &names(*v)))
            .collect();
        let parity = if (constant % BigInt::from(2)).is_zero() {
            "even"
        } else {
            "odd"
        };
        return format!("{} is {parity}", side(all));
    }
    let l = if left.is_empty() {
        "0".to_string()
    } else {
        side(left)
    };
    let r = if right.is_empty() {
        constant.to_string()
    } else if constant.is_zero() {
        side(right)
    } else if constant.is_positive() {
        format!("{} + {constant}", side(right))
    } else {
        format!("{} - {}", side(right), -constant)
    };
    let symbol = match relation {
        RowRelation::Eq => "=",
        RowRelation::Ge => "≥",
        RowRelation::Le => "≤",
        RowRelation::Even => unreachable!("handled above"),
    };
    format!("{l} {symbol} {r}")
}

struct Ctx<'a> {
    model: &'a Model,
    corners: &'a Corners,
    problem: &'a Problem,
    /// Hard-set curves' counts that make the block solvable ([`super::hard_counts`]).
    counts: &'a [(VarId, i64)],
}

impl Ctx<'_> {
    fn name(&self, v: VarId) -> String {
        self.problem.variable(v).name.to_string()
    }

    fn text(&self, terms: &[(BigInt, VarId)], relation: RowRelation, k: &BigInt) -> String {
        relation_text(&|v| self.name(v), terms, relation, k)
    }

    fn row_text(&self, r: usize) -> String {
        let row = &self.problem.rows[r];
        let terms: Vec<(BigInt, VarId)> = row
            .terms
            .iter()
            .map(|&(c, v)| (BigInt::from(c), v))
            .collect();
        self.text(&terms, row.relation, &BigInt::from(row.constant))
    }

    fn surface_name(&self, s: crate::model::SurfaceId) -> &str {
        &self.model.surfaces[s.0].name
    }

    /// Where a row comes from, in words: "`upper` is mapped, opposite sides equal".
    fn row_reason(&self, r: usize) -> String {
        match &self.problem.rows[r].origin.cause {
            Cause::MapOpposite { surface, .. } => {
                format!(
                    "`{}` is mapped: opposite sides are equal",
                    self.surface_name(*surface)
                )
            }
            Cause::SubmapOpposite { surface, .. } => format!(
                "`{}` is submapped: opposite interval sums are equal in each direction",
                self.surface_name(*surface)
            ),
            Cause::TriangleParity { surface } => format!(
                "`{}` is a triangle: its sides add up to an even number",
                self.surface_name(*surface)
            ),
            Cause::TriangleInequality { surface, side } => format!(
                "`{}` is a triangle: side {} is at most the other two minus 2",
                self.surface_name(*surface),
                side + 1
            ),
            Cause::PaveParity { surface } => format!(
                "`{}` is paved: its boundary has an even number of intervals",
                self.surface_name(*surface)
            ),
            Cause::PaveLoopMinimum { surface, .. } => format!(
                "`{}` is paved: each loop has at least 3 intervals",
                self.surface_name(*surface)
            ),
            Cause::PaveDiskMinimum { surface } => format!(
                "`{}` is paved without holes: at least 4 intervals",
                self.surface_name(*surface)
            ),
            Cause::Constrain { .. } => "a `constrain` line".to_string(),
            Cause::Even { curve } => format!("`{}` is `even`", self.model.curves[curve.0].name),
            Cause::HexableEven { volume, curve, .. } => format!(
                "`{}` is hexable, so `{}` is even",
                self.model.volumes[volume.0].name, self.model.curves[curve.0].name
            ),
            Cause::Hard { curve } => format!("`{}` is hard-set", self.model.curves[curve.0].name),
            Cause::Min { curve } => format!("the `min` of `{}`", self.model.curves[curve.0].name),
            Cause::Max { curve } => format!("the `max` of `{}`", self.model.curves[curve.0].name),
            Cause::DefaultMin { curve } => {
                format!(
                    "`{}` needs at least 1 interval",
                    self.model.curves[curve.0].name
                )
            }
            Cause::PieceSum { curve, .. } => format!(
                "the pieces of `{}` add up to the curve",
                self.model.curves[curve.0].name
            ),
        }
    }

    /// A bound in words: "`b` needs at least 1 interval", "`top` is hard-set to 3".
    fn bound_reason(&self, item: Item) -> String {
        let (v, lower) = match item {
            Item::Lower(v) => (v, true),
            Item::Upper(v) => (v, false),
            Item::Row(r) => return self.row_reason(r),
        };
        let var = self.problem.variable(v);
        let name = &var.name;
        let bound = if lower {
            Some(&var.lower)
        } else {
            var.upper.as_ref()
        };
        let Some(bound) = bound else {
            return format!("`{name}` has no bound");
        };
        let n = bound.value;
        let intervals = if n == 1 { "interval" } else { "intervals" };
        match bound.origin.cause {
            Cause::Hard { .. } => format!("`{name}` is hard-set to {n}"),
            Cause::DefaultMin { .. } => format!("`{name}` needs at least {n} {intervals}"),
            Cause::Min { .. } => format!("`{name}` has `min {n}`"),
            Cause::Max { .. } => format!("`{name}` has `max {n}`"),
            _ if lower => format!("`{name}` is at least {n}"),
            _ => format!("`{name}` is at most {n}"),
        }
    }

    fn item_span(&self, item: Item) -> Span {
        super::origin(self.problem, item)
            .and_then(|o| o.spans.first().copied())
            .unwrap_or_default()
    }

    /// The labels of one row: the surface (or line) with the relation, and each side of a map.
    fn row_labels(&self, r: usize, labels: &mut Labels) {
        let row = &self.problem.rows[r];
        let spans = &row.origin.spans;
        let relation = self.row_text(r);
        match &row.origin.cause {
            Cause::MapOpposite { surface, sides } => {
                let s = &self.model.surfaces[surface.0];
                labels.add(s.name_span, format!("mapped: {relation}"));
                let n = s.outer.uses.len();
                let layout = self.corners.layouts.iter().find(|l| l.surface == *surface);
                if let Some(layout) = layout {
                    let all = layout.sides(n);
                    for (k, which) in [(sides.0, "side"), (sides.1, "opposite side")] {
                        let Some(side) = all.get(k) else { continue };
                        let names: Vec<String> = (0..side.len)
                            .map(|j| {
                                let u = &s.outer.uses[(side.first + j) % n];
                                self.model.curves[u.curve.0].name.to_string()
                            })
                            .collect();
                        // A side of a long strip has thousands of curves: ten are named.
                        let max = crate::diagnostic::MAX_NAMED;
                        let text = if names.len() > max {
                            format!(
                                "{which} `{}` … and {} more",
                                names[..max].join(" "),
                                crate::diagnostic::thousands(names.len() - max)
                            )
                        } else {
                            format!("{which} `{}`", names.join(" "))
                        };
                        for span in contiguous(
                            (0..side.len).map(|j| s.outer.uses[(side.first + j) % n].span),
                        ) {
                            labels.add(span, text.clone());
                        }
                    }
                }
            }
            Cause::Constrain { .. } => {
                if let Some(&span) = spans.first() {
                    labels.add(span, format!("says {relation}"));
                }
            }
            _ => {
                if let Some(&span) = spans.first() {
                    labels.add(span, self.row_reason(r));
                }
            }
        }
    }

    /// The concrete edits that each remove one item.
    fn fixes(&self, items: &[Item]) -> Vec<Fix> {
        let mut counts_first: Vec<Fix> = Vec::new();
        let mut out: Vec<Fix> = Vec::new();
        for &item in items {
            let fix = match item {
                Item::Lower(v) | Item::Upper(v) => {
                    let var = self.problem.variable(v);
                    let bound = match item {
                        Item::Lower(_) => Some(&var.lower),
                        _ => var.upper.as_ref(),
                    };
                    let Some(bound) = bound else { continue };
                    match bound.origin.cause {
                        Cause::Hard { curve } => {
                            let c = &self.model.curves[curve.0];
                            let set = self
                                .counts
                                .iter()
                                .find(|&&(w, _)| w == v)
                                .and_then(|&(_, x)| u32::try_from(x).ok())
                                .and_then(|x| fixes::set_hard(c, x));
                            // A count that works keeps what the user meant: offered first.
                            if let Some(f) = set {
                                if !counts_first.iter().any(|g| g.edits == f.edits) {
                                    counts_first.push(f);
                                }
                            }
                            fixes::make_soft(c)
                        }
                        Cause::Min { curve } => fixes::drop_min(&self.model.curves[curve.0]),
                        Cause::Max { curve } => fixes::drop_max(&self.model.curves[curve.0]),
                        _ => None,
                    }
                }
                Item::Row(r) => match &self.problem.rows[r].origin.cause {
                    Cause::MapOpposite { surface, .. }
                    | Cause::SubmapOpposite { surface, .. }
                    | Cause::TriangleInequality { surface, .. }
                    | Cause::TriangleParity { surface } => {
                        let surface = &self.model.surfaces[surface.0];
                        pave_could_work(self.model, surface)
                            .then(|| fixes::mesh_with(surface, "pave"))
                    }
                    Cause::Even { curve } => fixes::drop_even(&self.model.curves[curve.0]),
                    Cause::Constrain { index } => self
                        .model
                        .constraints
                        .get(*index)
                        .map(|c| fixes::remove_constraint(self.model, c)),
                    Cause::HexableEven { volume, .. } => {
                        fixes::drop_hexable(&self.model.volumes[volume.0])
                    }
                    _ => None,
                },
            };
            if let Some(f) = fix {
                if !out.iter().any(|g| g.edits == f.edits) {
                    out.push(f);
                }
            }
        }
        counts_first.extend(out);
        counts_first
    }
}

/// Whether paving `surface` could work as far as its own curves go: the boundary's total can
/// be even and each loop can reach 3 intervals (4 without holes). Hard curves fix their count
/// and `even` curves their parity; any other curve can move the total by one.
fn pave_could_work(model: &Model, surface: &crate::model::Surface) -> bool {
    let mut parity_free = false;
    let mut fixed_total: u64 = 0;
    for l in surface.loops() {
        let mut loop_fixed: u64 = 0;
        let mut loop_free = false;
        for u in &l.uses {
            let c = &model.curves[u.curve.0];
            match c.hard {
                Some(n) => {
                    fixed_total += u64::from(n);
                    loop_fixed += u64::from(n);
                }
                None => {
                    parity_free |= !c.even;
                    loop_free = true;
                }
            }
        }
        let least = if surface.holes.is_empty() { 4 } else { 3 };
        if !loop_free && loop_fixed < least {
            return false;
        }
    }
    parity_free || fixed_total % 2 == 0
}

/// Spans of consecutive uses merged when they follow each other in order in the text.
fn contiguous(spans: impl Iterator<Item = Span>) -> Vec<Span> {
    let mut out: Vec<Span> = Vec::new();
    for s in spans {
        match out.last_mut() {
            Some(last) if s.start() >= last.end() && s.start() <= last.end() + 8 => {
                *last = last.with_end(s.end())
            }
            _ => out.push(s),
        }
    }
    out
}

/// Secondary labels without two on one span (texts on one span are joined).
#[derive(Default)]
struct Labels(Vec<(Span, String)>);

impl Labels {
    fn add(&mut self, span: Span, text: String) {
        if let Some((_, t)) = self.0.iter_mut().find(|(s, _)| *s == span) {
            if !t.split("; ").any(|x| x == text) {
                t.push_str("; ");
                t.push_str(&text);
            }
        } else {
            self.0.push((span, text));
        }
    }
}

/// A relation kept as written: left terms, right terms, relation, constant on the right.
type Sided = (
    Vec<(BigInt, VarId)>,
    Vec<(BigInt, VarId)>,
    RowRelation,
    BigInt,
);

/// Rename variables that two-term equalities `x = y` identify, so a chain reads as one relation:
/// `a + b = c` with `c = a` becomes `a + b = a`. Returns the remaining row (uncancelled terms,
/// left and right) when exactly one is left.
fn substituted(problem: &Problem, rows: &[(usize, BigInt)]) -> Option<Sided> {
    let is_rename = |r: usize| {
        let row = &problem.rows[r];
        row.relation == RowRelation::Eq
            && row.constant == 0
            && row.terms.len() == 2
            && row.terms[0].0 == -row.terms[1].0
            && row.terms[0].0.abs() == 1
    };
    let renames: Vec<(VarId, VarId)> = rows
        .iter()
        .filter(|(r, _)| is_rename(*r))
        .map(|(r, _)| (problem.rows[*r].terms[0].1, problem.rows[*r].terms[1].1))
        .collect();
    let rest: Vec<&(usize, BigInt)> = rows.iter().filter(|(r, _)| !is_rename(*r)).collect();
    let [(r, y)] = rest.as_slice() else {
        return None;
    };
    if renames.is_empty() {
        return None;
    }
    let row = &problem.rows[*r];
    // Each rename maps the later-appearing variable to the earlier one (a chain is followed).
    let order: Vec<VarId> = row.terms.iter().map(|t| t.1).collect();
    let position = |v: VarId| order.iter().position(|&w| w == v).unwrap_or(usize::MAX);
    let resolve = |mut v: VarId| {
        for _ in 0..renames.len() {
            let Some(&(a, b)) = renames.iter().find(|&&(a, b)| a == v || b == v) else {
                break;
            };
            let other = if a == v { b } else { a };
            if position(other) < position(v) {
                v = other;
            } else {
                break;
            }
        }
        v
    };
    let sign = if y.is_negative() { -1 } else { 1 };
    let mut left = Vec::new();
    let mut right = Vec::new();
    for &(c, v) in &row.terms {
        let c = BigInt::from(c * sign);
        if c.is_positive() {
            left.push((c, resolve(v)));
        } else {
            right.push((-c, resolve(v)));
        }
    }
    let relation = match (row.relation, sign) {
        (RowRelation::Le, -1) => RowRelation::Ge,
        (RowRelation::Ge, -1) => RowRelation::Le,
        (r, _) => r,
    };
    let constant = BigInt::from(row.constant * sign);
    if right.len() > left.len() {
        // `left = right + k` reads as `right = left − k`: the longer side first.
        let flipped = match relation {
            RowRelation::Le => RowRelation::Ge,
            RowRelation::Ge => RowRelation::Le,
            r => r,
        };
        return Some((right, left, flipped, -constant));
    }
    Some((left, right, relation, constant))
}

fn side_text(names: &dyn Fn(VarId) -> String, terms: &[(BigInt, VarId)]) -> String {
    if terms.is_empty() {
        return "0".to_string();
    }
    terms
        .iter()
        .map(|(c, v)| term(c, &names(*v)))
        .collect::<Vec<_>>()
        .join(" + ")
}

/// The diagnostic for one infeasible block. `counts`: hard-set curves' counts known to make the
/// block solvable ([`super::hard_counts`]), offered first among the fixes.
pub fn diagnostic(
    model: &Model,
    corners: &Corners,
    problem: &Problem,
    block: &Block,
    explanation: &Explanation,
    counts: &[(VarId, i64)],
) -> Diagnostic {
    let ctx = Ctx {
        model,
        corners,
        problem,
        counts,
    };
    let items = &explanation.items;
    let forms: Vec<LinearForm> = items.iter().map(|&i| linear_form(problem, i)).collect();
    let mut labels = Labels::default();
    let mut notes = Vec::new();
    // The curves a note lists in full, for the JSON (the text names at most ten).
    let mut listed: Vec<String> = Vec::new();
    let (code, message, primary, primary_text) = match &explanation.certificate {
        Certificate::Farkas { multipliers, .. } => {
            farkas_text(&ctx, items, &forms, multipliers, &mut notes)
        }
        Certificate::Modular {
            multipliers,
            modulus,
            ..
        } => modular_text(&ctx, items, &forms, multipliers, modulus, &mut notes),
        Certificate::Rounding { lower, upper } => {
            rounding_text(&ctx, items, &forms, *lower, *upper, &mut notes)
        }
        Certificate::IntegerOnly => {
            listed = block
                .variables
                .iter()
                .map(|&v| problem.variable(v).name.to_string())
                .collect();
            let curves = name_list(listed.iter().map(String::as_str));
            notes.push(format!(
                "the rules below have a fractional solution but no whole-number one; the curves involved: {curves}"
            ));
            let first = items.first().copied().unwrap_or(Item::Row(0));
            (
                Code::E0505,
                "these rules have no solution in whole numbers".to_string(),
                ctx.item_span(first),
                "no whole-number interval counts meet these rules".to_string(),
            )
        }
    };
    for &item in items {
        match item {
            Item::Row(r) => ctx.row_labels(r, &mut labels),
            Item::Lower(_) | Item::Upper(_) => {
                let span = ctx.item_span(item);
                if span != primary {
                    labels.add(span, ctx.bound_reason(item));
                }
            }
        }
    }
    if !explanation.irreducible {
        notes.push("the search for the smallest set of rules stopped early; some of these may not be needed".to_string());
    }
    let mut d = Diagnostic::at(code, message, primary, primary_text).with_curves(listed);
    for (span, text) in labels.0.into_iter().filter(|(s, _)| *s != primary) {
        d = d.with_secondary(span, text);
    }
    for n in notes {
        d = d.with_note(n);
    }
    let fixes = ctx.fixes(items);
    if fixes.is_empty() {
        d.with_help("change one of the rules pointed at above")
    } else {
        d.with_fixes(fixes)
    }
}

type Headline = (Code, String, Span, String);

fn steps(ctx: &Ctx, items: &[Item], multipliers: &[BigInt]) -> Vec<String> {
    items
        .iter()
        .zip(multipliers)
        .filter_map(|(&item, y)| match item {
            Item::Row(r) if !y.is_zero() => {
                let times = if y.abs().is_one() {
                    String::new()
                } else {
                    format!(" (taken {} times)", y.abs())
                };
                Some(format!("{}: {}{times}", ctx.row_reason(r), ctx.row_text(r)))
            }
            _ => None,
        })
        .collect()
}

fn farkas_text(
    ctx: &Ctx,
    items: &[Item],
    forms: &[LinearForm],
    multipliers: &[BigInt],
    notes: &mut Vec<String>,
) -> Headline {
    let names = |v: VarId| ctx.name(v);
    let is_row = |i: &Item| matches!(i, Item::Row(_));
    // The rows alone, combined: a relation on the curves that have bounds here.
    let row_y: Vec<BigInt> = items
        .iter()
        .zip(multipliers)
        .map(|(i, y)| if is_row(i) { y.clone() } else { BigInt::zero() })
        .collect();
    let (terms, constant) = combine(forms, &row_y);
    let any_ge = items
        .iter()
        .zip(forms)
        .zip(&row_y)
        .any(|((_, f), y)| !y.is_zero() && f.relation == RowRelation::Ge);
    let relation = if any_ge {
        RowRelation::Ge
    } else {
        RowRelation::Eq
    };
    // Print with the first curve's coefficient positive when the relation allows it.
    let (terms, constant, relation) = if terms.first().is_some_and(|(c, _)| c.is_negative()) {
        let flipped = if relation == RowRelation::Ge {
            RowRelation::Le
        } else {
            relation
        };
        (
            terms.iter().map(|(c, v)| (-c, *v)).collect::<Vec<_>>(),
            -constant,
            flipped,
        )
    } else {
        (terms, constant, relation)
    };
    let derived = ctx.text(&terms, relation, &constant);
    let mut lines = steps(ctx, items, multipliers);
    let rows: Vec<(usize, BigInt)> = items
        .iter()
        .zip(multipliers)
        .filter_map(|(&i, y)| match i {
            Item::Row(r) if !y.is_zero() => Some((r, y.clone())),
            _ => None,
        })
        .collect();
    if let Some((left, right, rel, k)) = substituted(ctx.problem, &rows) {
        let mut r = side_text(&names, &right);
        if !k.is_zero() || right.is_empty() {
            r = if right.is_empty() {
                k.to_string()
            } else if k.is_positive() {
                format!("{r} + {k}")
            } else {
                format!("{r} - {}", -&k)
            };
        }
        let symbol = match rel {
            RowRelation::Le => "≤",
            RowRelation::Ge => "≥",
            _ => "=",
        };
        lines.push(format!(
            "together: {} {symbol} {r}, so {derived}",
            side_text(&names, &left)
        ));
    } else if rows.len() > 1 {
        lines.push(format!("together: {derived}"));
    }
    let bounds: Vec<Item> = items
        .iter()
        .zip(multipliers)
        .filter(|(i, y)| !is_row(i) && !y.is_zero())
        .map(|(i, _)| *i)
        .collect();
    // Hard-set curves count once, not as two bounds.
    let mut reasons: Vec<String> = Vec::new();
    for &b in &bounds {
        let r = ctx.bound_reason(b);
        if !reasons.contains(&r) {
            reasons.push(r);
        }
    }
    if !reasons.is_empty() {
        lines.push(format!("but {}", reasons.join(" and ")));
    }
    notes.push(lines.join("\n"));
    let decisive = bounds
        .last()
        .copied()
        .or_else(|| rows.last().map(|(r, _)| Item::Row(*r)));
    let span = decisive.map(|i| ctx.item_span(i)).unwrap_or_default();
    let label = decisive.map(|i| ctx.bound_reason(i)).unwrap_or_default();
    let message = match terms.as_slice() {
        [] => format!("these rules contradict each other: together they say {derived}"),
        [(c, v)] => {
            let value = BigRational::new(constant.clone(), c.clone());
            let value = if value.is_integer() {
                value.to_integer().to_string()
            } else {
                format!("{value}")
            };
            let what = match relation {
                RowRelation::Eq => format!("must be {value}"),
                RowRelation::Ge => format!("must be at least {value}"),
                _ => format!("must be at most {value}"),
            };
            format!(
                "`{}` {what}, but {}",
                ctx.name(*v),
                reasons
                    .iter()
                    .map(|r| r.replacen(&format!("`{}` ", ctx.name(*v)), "", 1))
                    .collect::<Vec<_>>()
                    .join(" and ")
            )
        }
        _ => format!("these rules need {derived}, but {}", reasons.join(" and ")),
    };
    (Code::E0503, message, span, label)
}

fn modular_text(
    ctx: &Ctx,
    items: &[Item],
    forms: &[LinearForm],
    multipliers: &[BigInt],
    modulus: &BigInt,
    notes: &mut Vec<String>,
) -> Headline {
    let two = BigInt::from(2);
    // The linear part (equalities and fixed bounds) combined: a relation whose coefficients are
    // all multiples of the modulus, with a constant that is not.
    let linear_y: Vec<BigInt> = items
        .iter()
        .zip(forms)
        .zip(multipliers)
        .map(|((_, f), y)| {
            if f.relation == RowRelation::Even {
                BigInt::zero()
            } else {
                y.clone()
            }
        })
        .collect();
    let (terms, constant) = combine(forms, &linear_y);
    let mut lines = steps(ctx, items, &linear_y);
    let mut reasons: Vec<String> = Vec::new();
    for (&i, y) in items.iter().zip(&linear_y) {
        if !y.is_zero() && !matches!(i, Item::Row(_)) {
            let r = ctx.bound_reason(i);
            if !reasons.contains(&r) {
                reasons.push(r);
            }
        }
    }
    if !reasons.is_empty() {
        let with: Vec<String> = reasons
            .iter()
            .map(|r| r.replacen(" is hard-set", " hard-set", 1))
            .collect();
        lines.push(format!("with {}", with.join(", ")));
    }
    let derived = if terms.first().is_some_and(|(c, _)| c.is_negative()) {
        let t: Vec<(BigInt, VarId)> = terms.iter().map(|(c, v)| (-c, *v)).collect();
        ctx.text(&t, RowRelation::Eq, &-&constant)
    } else {
        ctx.text(&terms, RowRelation::Eq, &constant)
    };
    let parity_rows: Vec<usize> = items
        .iter()
        .zip(forms)
        .zip(multipliers)
        .filter_map(|((i, f), y)| match i {
            Item::Row(r) if f.relation == RowRelation::Even && !y.is_zero() => Some(*r),
            _ => None,
        })
        .collect();
    // Without an `even` rule in it, a contradiction mod 2 is one of divisibility: the
    // equalities add up to even coefficients and an odd constant (`2 x + 2 y = 7`).
    if *modulus == two && !parity_rows.is_empty() {
        let parity_reasons: Vec<String> = parity_rows.iter().map(|&r| ctx.row_reason(r)).collect();
        let sum_names: Vec<String> = terms.iter().map(|(_, v)| ctx.name(*v)).collect();
        let parity_of_constant = if (&constant % &two).is_zero() {
            "even"
        } else {
            "odd"
        };
        if !lines.is_empty() && !terms.is_empty() {
            lines.push(format!("together: {derived}"));
        } else if !lines.is_empty() {
            lines.push(format!("together: {constant}"));
        }
        lines.push(format!("but {}", parity_reasons.join(" and ")));
        notes.push(lines.join("\n"));
        let decisive = parity_rows.last().copied();
        let span = decisive
            .map(|r| ctx.item_span(Item::Row(r)))
            .unwrap_or_default();
        let label = decisive.map(|r| ctx.row_reason(r)).unwrap_or_default();
        let message = if sum_names.is_empty() {
            format!(
                "this must be even, but it adds up to {constant}, which is {parity_of_constant}"
            )
        } else {
            format!(
                "`{}` must be even, but equals {}",
                sum_names.join(" + "),
                derived
                    .split_once(" = ")
                    .map_or(derived.clone(), |(_, r)| r.to_string())
            )
        };
        (Code::E0504, message, span, label)
    } else {
        // Every term on the left: `3 a - 3 b`, always a multiple of the modulus.
        let mut lhs = String::new();
        for (k, (c, v)) in terms.iter().enumerate() {
            let t = term(&c.abs(), &ctx.name(*v));
            lhs += &match (k, c.is_negative()) {
                (0, false) => t,
                (0, true) => format!("-{t}"),
                (_, false) => format!(" + {t}"),
                (_, true) => format!(" - {t}"),
            };
        }
        lines.push(format!(
            "together: {lhs} = {constant}, but {lhs} is always a multiple of {modulus} and {constant} is not"
        ));
        notes.push(lines.join("\n"));
        let decisive = items
            .iter()
            .zip(multipliers)
            .filter(|(i, y)| matches!(i, Item::Row(_)) && !y.is_zero())
            .map(|(i, _)| *i)
            .next_back();
        let span = decisive.map(|i| ctx.item_span(i)).unwrap_or_default();
        (
            Code::E0504,
            format!("no whole numbers satisfy {derived}: both sides differ by a multiple of {modulus}, never by {}", constant.abs()),
            span,
            format!("a multiple of {modulus} cannot equal this"),
        )
    }
}

/// `a - b`, `3 a + b`: a combination with its signs, first term as is.
fn signed_text(ctx: &Ctx, terms: &[(i64, VarId)]) -> String {
    let mut out = String::new();
    for (k, &(c, v)) in terms.iter().enumerate() {
        let t = term(&BigInt::from(c.unsigned_abs()), &ctx.name(v));
        out += &match (k, c < 0) {
            (0, false) => t,
            (0, true) => format!("-{t}"),
            (_, false) => format!(" + {t}"),
            (_, true) => format!(" - {t}"),
        };
    }
    out
}

/// `k / m` as `1/3`, or `2` when whole.
fn fraction_text(k: i64, m: i64) -> String {
    let q = BigRational::new(BigInt::from(k), BigInt::from(m));
    if q.is_integer() {
        q.to_integer().to_string()
    } else {
        q.to_string()
    }
}

fn rounding_text(
    ctx: &Ctx,
    items: &[Item],
    forms: &[LinearForm],
    lower: usize,
    upper: usize,
    notes: &mut Vec<String>,
) -> Headline {
    let Some((p, lo, hi)) = super::rounding_bounds(forms, lower, upper) else {
        // Verified before rendering; keep a plain headline if it is not.
        return (
            Code::E0505,
            "these rules have no solution in whole numbers".to_string(),
            ctx.item_span(items[upper]),
            "no whole-number interval counts meet these rules".to_string(),
        );
    };
    let combination = signed_text(ctx, &p);
    // The fractional limits the two items put on the combination, as written.
    let limit = |i: usize| {
        let m = super::multiple_of(&forms[i], &p).unwrap_or(1);
        fraction_text(forms[i].constant, m)
    };
    let (low, high) = (limit(lower), limit(upper));
    let mut lines: Vec<String> = [items[lower], items[upper]]
        .iter()
        .map(|&i| match i {
            Item::Row(r) => format!("{}: {}", ctx.row_reason(r), ctx.row_text(r)),
            bound => ctx.bound_reason(bound),
        })
        .collect();
    lines.push(format!(
        "together: `{combination}` is at least {low} and at most {high}; as a whole number it would be at least {lo} and at most {hi}"
    ));
    notes.push(lines.join("\n"));
    (
        Code::E0504,
        format!("`{combination}` must be a whole number, but these rules put it between {low} and {high}"),
        ctx.item_span(items[upper]),
        format!("leaves `{combination}` no whole value"),
    )
}
