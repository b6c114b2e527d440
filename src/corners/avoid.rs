//! `meshc solve --avoid-map` and `--avoid-scheme`: map corner sets, whole maps, triangles and
//! submaps that `auto` surfaces give up from the start, for a tool that measured them on
//! geometry meshc does not have (the gmsh bridge, on the CAD face). Map sets are counted as
//! `revisit::unfold` counts folding maps.
//!
//! In: the model and the `--avoid-map`/`--avoid-scheme` values ([`Avoid`]). Out: per surface the schemes and
//! corner sets it may not choose ([`avoided`]), or why a value names nothing in the model
//! ([`resolve_avoid`]). Used by corner picking (the first choice) and by `revisit` (later
//! rounds keep them given up), so it imports neither.

use super::{Avoid, Excluded, MAX_CORNER_SETS};
use crate::model::{Model, SurfaceId};
use crate::syntax::ast::Scheme;
use std::collections::BTreeMap;

/// `excluded` and triangle: map, submap, then pave. A triangle is `auto`'s choice only where
/// it is the shape's own (it would put a corner of the primitive inside a side of a map-like
/// surface).
pub fn with_triangle_excluded(excluded: &[Excluded]) -> Vec<Excluded> {
    let mut out = excluded.to_vec();
    out.push(Excluded {
        scheme: Scheme::Triangle,
        corners: None,
        why: "triangle is taken only as the first choice".to_string(),
    });
    out
}

/// One `--avoid-map` or `--avoid-scheme` entry on `model`: the `auto` surface it names and its
/// map corners as outer-loop positions (sorted; `None`: the whole scheme), or why it names
/// nothing there.
pub fn resolve_avoid(
    model: &Model,
    avoid: &Avoid,
) -> Result<(SurfaceId, Option<[usize; 4]>), String> {
    let s = model
        .surface_named(&avoid.surface)
        .ok_or_else(|| format!("there is no surface `{}`", avoid.surface))?;
    if model.surface(s).scheme != Scheme::Auto {
        return Err(format!(
            "`{}` is not an `auto` surface: only `auto` chooses its scheme and corners",
            avoid.surface
        ));
    }
    if avoid.corners.is_empty() {
        return Ok((s, None));
    }
    let uses = &model.surface(s).outer.uses;
    let mut at = Vec::with_capacity(avoid.corners.len());
    for name in &avoid.corners {
        let p = uses
            .iter()
            .position(|u| model.vertex(u.start).name.as_str() == name.as_str())
            .ok_or_else(|| {
                format!(
                    "`{name}` is not a vertex of the outer loop of `{}`",
                    avoid.surface
                )
            })?;
        at.push(p);
    }
    at.sort_unstable();
    at.dedup();
    match <[usize; 4]>::try_from(at) {
        Ok(at) => Ok((s, Some(at))),
        Err(_) => Err(format!(
            "a map of `{}` has four distinct corners, not {}",
            avoid.surface,
            avoid.corners.len()
        )),
    }
}

/// The schemes `--avoid-map` and `--avoid-scheme` give up, per surface. Maps as
/// `revisit::unfold` gives up folding ones: the first [`MAX_CORNER_SETS`] − 1 sets named for a
/// surface are each given up alone, the next (or an entry without corners) gives up map.
/// Entries that [`resolve_avoid`] rejects are left out (the command line reports them).
pub fn avoided(model: &Model, avoid: &[Avoid]) -> BTreeMap<SurfaceId, Vec<Excluded>> {
    let mut out: BTreeMap<SurfaceId, Vec<Excluded>> = BTreeMap::new();
    for entry in avoid {
        let Ok((s, at)) = resolve_avoid(model, entry) else {
            continue;
        };
        let tried = out.entry(s).or_default();
        if entry.scheme != Scheme::Map {
            if !tried.iter().any(|e| e.scheme == entry.scheme) {
                tried.push(Excluded {
                    scheme: entry.scheme,
                    corners: None,
                    why: format!("{} is given up by --avoid-scheme", entry.scheme.as_str()),
                });
            }
            continue;
        }
        let maps = || tried.iter().filter(|e| e.scheme == Scheme::Map);
        if maps().any(|e| e.corners.is_none()) {
            continue;
        }
        let sets = maps().count();
        let why = match at {
            Some(_) => format!(
                "the map on {} (corner set {} of at most {MAX_CORNER_SETS}) is given up by --avoid-map",
                entry.corners.join(" "),
                sets + 1
            ),
            None => "map is given up by --avoid-map".to_string(),
        };
        tried.push(Excluded {
            scheme: Scheme::Map,
            corners: at.filter(|_| sets + 1 < MAX_CORNER_SETS),
            why,
        });
    }
    out
}
