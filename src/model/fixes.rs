//! Source edits that change one thing about a model item, for diagnostics' fixes.
//!
//! In: a model item ([`Curve`], [`Surface`], [`UserConstraint`], [`Volume`]) with the spans the
//! resolver recorded. Out: a [`Fix`] that edits exactly the tokens concerned (`hard` becomes
//! `soft`, the `4` of `hard 4` becomes `5`, a `corners` line goes whole), or `None` when the
//! item was not written that way (a generated curve, a surface without pins). Every stage that
//! explains a failure builds its fixes here, so the edits and their wording agree.

use super::{Curve, Model, Surface, UserConstraint, Volume};
use crate::diagnostic::Fix;
use crate::source::Span;
use crate::syntax::ast::Relation;

/// `hard 4` → `soft 4`: the count becomes a goal.
pub fn make_soft(curve: &Curve) -> Option<Fix> {
    let hard = curve.attrs.hard?;
    // The attribute starts with its keyword, so the keyword is its first four bytes.
    let keyword = Span::new(hard.start(), hard.start() + "hard".len());
    Some(Fix::replace(
        keyword,
        "soft",
        format!("make `{}` soft", curve.name),
    ))
}

/// `hard 4` → `hard n`.
pub fn set_hard(curve: &Curve, n: u32) -> Option<Fix> {
    let value = curve.attrs.hard_value?;
    Some(Fix::replace(
        value,
        n.to_string(),
        format!("hard-set `{}` to {n}", curve.name),
    ))
}

/// Delete `even`.
pub fn drop_even(curve: &Curve) -> Option<Fix> {
    let even = curve.attrs.even?;
    Some(Fix::delete(
        curve.attrs.removal(even),
        format!("drop `even` from `{}`", curve.name),
    ))
}

/// Delete `min N`.
pub fn drop_min(curve: &Curve) -> Option<Fix> {
    let min = curve.attrs.min?;
    Some(Fix::delete(
        curve.attrs.removal(min),
        format!("drop the `min` of `{}`", curve.name),
    ))
}

/// Delete `max N`.
pub fn drop_max(curve: &Curve) -> Option<Fix> {
    let max = curve.attrs.max?;
    Some(Fix::delete(
        curve.attrs.removal(max),
        format!("drop the `max` of `{}`", curve.name),
    ))
}

/// Give the surface its own scheme keyword: replace the one it wrote, or (when the scheme came
/// from `default scheme` or was left to `auto`) write one after its name.
pub fn mesh_with(surface: &Surface, scheme: &str) -> Fix {
    let description = format!("mesh `{}` with {scheme}", surface.name);
    match surface.scheme_span {
        Some(span) if span.start() >= surface.span.start() && span.end() <= surface.span.end() => {
            Fix::replace(span, scheme, description)
        }
        _ => Fix::replace(
            Span::new(surface.name_span.end(), surface.name_span.end()),
            format!(" {scheme}"),
            description,
        ),
    }
}

/// Delete every `corners` item (whole lines): the corner stage picks the corners.
pub fn unpin(surface: &Surface) -> Option<Fix> {
    if surface.corners_items.is_empty() {
        return None;
    }
    Some(Fix {
        description: format!("remove the `corners` line of `{}`", surface.name),
        edits: surface
            .corners_items
            .iter()
            .map(|&span| crate::diagnostic::Edit {
                span,
                replacement: String::new(),
            })
            .collect(),
    })
}

/// Delete the `constrain` statement (its whole line).
pub fn remove_constraint(model: &Model, constraint: &UserConstraint) -> Fix {
    Fix::delete(
        constraint.removal,
        format!("remove `constrain {}`", constraint_text(model, constraint)),
    )
}

/// A constraint as it reads after merging like terms: positive terms on the left, the rest and
/// the constant on the right (`top = bottom + 2`, `a + b even`).
pub fn constraint_text(model: &Model, c: &UserConstraint) -> String {
    let term = |k: i64, id: super::CurveId| {
        let name = &model.curve(id).name;
        if k.unsigned_abs() == 1 {
            name.to_string()
        } else {
            format!("{} {name}", k.unsigned_abs())
        }
    };
    let join = |ts: Vec<String>| ts.join(" + ");
    if c.relation == Relation::Even {
        let all: Vec<String> = c.terms.iter().map(|&(k, id)| term(k, id)).collect();
        return match c.constant {
            0 => format!("{} even", join(all)),
            k if k > 0 => format!("{} - {k} even", join(all)),
            k => format!("{} + {} even", join(all), k.unsigned_abs()),
        };
    }
    let left: Vec<String> = c
        .terms
        .iter()
        .filter(|t| t.0 > 0)
        .map(|&(k, id)| term(k, id))
        .collect();
    let right: Vec<String> = c
        .terms
        .iter()
        .filter(|t| t.0 < 0)
        .map(|&(k, id)| term(k, id))
        .collect();
    let left = if left.is_empty() {
        "0".to_string()
    } else {
        join(left)
    };
    let right = match (right.is_empty(), c.constant) {
        (true, k) => k.to_string(),
        (false, 0) => join(right),
        (false, k) if k > 0 => format!("{} + {k}", join(right)),
        (false, k) => format!("{} - {}", join(right), k.unsigned_abs()),
    };
    let symbol = match c.relation {
        Relation::Eq => "=",
        Relation::Le => "<=",
        _ => ">=",
    };
    format!("{left} {symbol} {right}")
}

/// Delete `hexable`.
pub fn drop_hexable(volume: &Volume) -> Option<Fix> {
    let span = volume.hexable_removal.or(volume.hexable)?;
    Some(Fix::delete(
        span,
        format!("drop `hexable` from `{}`", volume.name),
    ))
}
