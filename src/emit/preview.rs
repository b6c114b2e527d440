//! The structured preview of every mapped surface under an assignment, and its quality.
//!
//! In: the model, its corners and an assignment. Out: per mapped surface the boundary nodes
//! gmsh meshes and the corners on them ([`MappedPatch`]), the transfinite grid of exactly the
//! assigned intervals ([`tfi::grid`], lifted back into space) and the grid's
//! [`CellQuality`] (min and mean scaled Jacobian, inverted cells). `meshc render` draws the
//! grids, `meshc solve --quality` and the solve JSON print the qualities, and the `.geo` export
//! checks the same patch for folds (`geo::fold_warnings`): all see the mesh gmsh will make.
//!
//! A surface is previewed when gmsh maps it from the `.geo` export: scheme `map` (corners on
//! vertices or on mesh nodes), one loop and no curve walked twice ([`geo::one_disk_for_gmsh`]).

use super::geo;
use crate::corners::tfi::{self, CellQuality};
use crate::corners::{Corners, Layout, LayoutKind};
use crate::emit::{loop_nodes_in_plane, surface_sides, Plane};
use crate::intervals::Assignment;
use crate::model::geometry::Vec3;
use crate::model::{Model, Surface};

/// The boundary of a mapped surface as its patch sees it.
#[derive(Debug, Clone)]
pub struct MappedPatch {
    /// The outer loop's nodes where gmsh puts them, in the loop's plane, counter-clockwise:
    /// node x at index x.
    pub nodes: Vec<[f64; 2]>,
    /// Intervals of each use of the outer loop (their sum is the number of nodes).
    pub lengths: Vec<i64>,
    /// The four corners as loop positions (sides a, b, a, b).
    pub corners: [i64; 4],
    /// The plane of `nodes`.
    pub plane: Plane,
}

/// The [`MappedPatch`] of a surface, or `None` when gmsh does not map it (holes, cuts, a
/// scheme other than map, corners that could not be placed) or the patch cannot be built.
pub fn mapped_patch(
    model: &Model,
    corners: &Corners,
    (surface, layout): (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<MappedPatch> {
    if !matches!(
        layout.kind,
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. }
    ) || !geo::one_disk_for_gmsh(surface)
    {
        return None;
    }
    let uses = &surface.outer.uses;
    let values = &assignment.values;
    let lengths: Vec<i64> = uses
        .iter()
        .map(|u| values.get(u.curve.0).copied().unwrap_or(0))
        .collect();
    if lengths.iter().any(|&n| n < 1) {
        return None;
    }
    let total: i64 = lengths.iter().sum();
    let (_, sides) = surface_sides(model, corners, surface, layout, values);
    if sides.len() != 4 || sides.iter().any(|s| s.intervals < 1) {
        return None;
    }
    // Corner 0 is where side 0's first piece starts; the others follow by side sums.
    let first = sides[0].pieces.first()?;
    let mut start = 0;
    let mut p0 = None;
    for (u, n) in uses.iter().zip(&lengths) {
        if u.curve == first.curve && u.reversed == first.reversed {
            p0 = Some(
                start
                    + if u.reversed {
                        n - first.from_node
                    } else {
                        first.from_node
                    },
            );
            break;
        }
        start += n;
    }
    let p0 = p0?;
    let s: Vec<i64> = sides.iter().map(|s| s.intervals).collect();
    if s[0] != s[2] || s[1] != s[3] || 2 * (s[0] + s[1]) != total {
        return None;
    }
    let p = [p0, p0 + s[0], p0 + s[0] + s[1], p0 + s[0] + s[1] + s[2]];
    let (nodes, plane) = loop_nodes_in_plane(model, surface, &lengths)?;
    (nodes.len() as i64 == total).then_some(MappedPatch {
        nodes,
        lengths,
        corners: p,
        plane,
    })
}

/// Why a surface has no preview grid, in a few words for reports.
pub fn no_grid_reason(surface: &Surface, layout: &Layout) -> &'static str {
    match layout.kind {
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. } if !geo::one_disk_for_gmsh(surface) => {
            "mapped, but holes or cuts: gmsh meshes it unstructured"
        }
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. } => "its corners make no grid",
        LayoutKind::Submap { .. } => "submapped: no single grid",
        LayoutKind::Triangle { .. } => "triangle primitive: no single grid",
        LayoutKind::Pave => "paved: unstructured",
    }
}

/// The quality of a surface's preview grid, or `None` when it has none ([`mapped_patch`]).
pub fn surface_quality(
    model: &Model,
    corners: &Corners,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<CellQuality> {
    let patch = mapped_patch(model, corners, surface, assignment)?;
    tfi::quality(&patch.nodes, patch.corners)
}

/// A surface's preview grid in space: `(columns + 1) × (rows + 1)` points, row by row, with
/// its quality.
#[derive(Debug, Clone)]
pub struct SpaceGrid {
    pub columns: usize,
    pub rows: usize,
    pub points: Vec<Vec3>,
    pub quality: CellQuality,
}

/// The preview grid of a surface, or `None` when it has none ([`mapped_patch`]).
pub fn surface_grid(
    model: &Model,
    corners: &Corners,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<SpaceGrid> {
    let patch = mapped_patch(model, corners, surface, assignment)?;
    let grid = tfi::grid(&patch.nodes, patch.corners)?;
    Some(SpaceGrid {
        columns: grid.columns,
        rows: grid.rows,
        quality: tfi::grid_quality(&grid),
        points: grid.points().iter().map(|&p| patch.plane.lift(p)).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solved(example: &str, strategy: crate::corners::Strategy) -> (Model, Corners, Assignment) {
        let text = super::super::tests::example(example);
        let source = crate::source::Source::new(format!("{example}.mesh"), text);
        let mut options = crate::Options::default();
        options.corners.strategy = strategy;
        let c = crate::compile(&source, &options, crate::Stage::Intervals);
        (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap())
    }

    fn quality_of(example: &str, strategy: crate::corners::Strategy) -> CellQuality {
        let (m, c, a) = solved(example, strategy);
        let (s, l) = crate::emit::layouts(&m, &c).next().unwrap();
        surface_quality(&m, &c, (s, l), &a).unwrap()
    }

    #[test]
    fn the_plate_previews_as_its_exact_grid_in_its_own_coordinates() {
        let (m, c, a) = solved("plate", crate::corners::Strategy::Auto);
        let (s, l) = crate::emit::layouts(&m, &c).next().unwrap();
        let g = surface_grid(&m, &c, (s, l), &a).unwrap();
        let (_, sides) = surface_sides(&m, &c, s, l, &a.values);
        assert_eq!(
            (g.columns as i64, g.rows as i64),
            (sides[0].intervals, sides[1].intervals)
        );
        // Corner 0 of the grid is the first corner vertex, lifted back to where it is.
        let LayoutKind::Map { corners: at, .. } = l.kind else {
            panic!("mapped")
        };
        let first = m.vertex(s.outer.uses[at[0]].start).position;
        let p = g.points[0];
        assert!(
            (0..3).all(|d| (p[d] - first[d]).abs() < 1e-9),
            "{p:?} {first:?}"
        );
        assert_eq!(g.quality.inverted, 0);
        assert!((g.quality.min_scaled_jacobian - 1.0).abs() < 1e-9);
    }

    #[test]
    fn meshcs_corners_beat_the_smallest_angles() {
        use crate::corners::Strategy::{Auto, SmallestAngle};
        // The octagon: strictly better; the L-bracket: at least as good.
        let (ours, theirs) = (
            quality_of("octagon", Auto),
            quality_of("octagon", SmallestAngle),
        );
        assert!(
            ours.min_scaled_jacobian > theirs.min_scaled_jacobian + 1e-9,
            "{ours:?} {theirs:?}"
        );
        let (ours, theirs) = (
            quality_of("l-bracket", Auto),
            quality_of("l-bracket", SmallestAngle),
        );
        assert!(
            ours.min_scaled_jacobian >= theirs.min_scaled_jacobian - 1e-12,
            "{ours:?} {theirs:?}"
        );
    }
}
