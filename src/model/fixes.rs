//! Source edits that change one thing about a model item, for diagnostics' fixes.
//!
//! In: a model item ([`Curve`], [`Surface`], [`UserConstraint`], [`Volume`]) with the spans the
//! resolver recorded. Out: a [`Fix`] that edits exactly the tokens concerned (`hard` becomes
//! `soft`, the `4` of `hard 4` becomes `5`, a `corners` line goes whole), or `None` when the
//! item was not written that way (a generated curve, a surface without pins). Every stage that
//! explains a failure builds its fixes here, so the edits and their wording agree.

use super::{Curve, Surface, UserConstraint, Volume};
use crate::diagnostic::Fix;
use crate::source::Span;

/// `hard 4` → `soft 4`: the count becomes a goal.
pub fn make_soft(curve: &Curve) -> Option<Fix> {
    let hard = curve.attrs.hard?;
    // The attribute starts with its keyword, so the keyword is its first four bytes.
    let keyword = Span::new(hard.start, hard.start + "hard".len());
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
        Some(span) if span.start >= surface.span.start && span.end <= surface.span.end => {
            Fix::replace(span, scheme, description)
        }
        _ => Fix::replace(
            Span::new(surface.name_span.end, surface.name_span.end),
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
pub fn remove_constraint(constraint: &UserConstraint) -> Fix {
    Fix::delete(constraint.removal, "remove this `constrain` line")
}

/// Delete `hexable`.
pub fn drop_hexable(volume: &Volume) -> Option<Fix> {
    let span = volume.hexable_removal.or(volume.hexable)?;
    Some(Fix::delete(
        span,
        format!("drop `hexable` from `{}`", volume.name),
    ))
}
