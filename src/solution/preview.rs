//! The structured preview of every mapped surface under an assignment, and its quality.
//!
//! In: the model, its corners and an assignment. Out: per mapped surface the boundary nodes
//! gmsh meshes and the corners on them ([`MappedPatch`]), the transfinite grid of exactly the
//! assigned intervals ([`tfi::grid`], lifted back into space) and the grid's
//! [`CellQuality`] (min and mean scaled Jacobian, inverted cells). `meshc render` draws the
//! grids, `meshc solve --quality` and the solve JSON print the qualities, and the `.geo` export
//! checks the same patch for folds ([`fold_warnings`](super::folds::fold_warnings)): all see the mesh gmsh will make.
//!
//! A surface is previewed when gmsh maps it from the `.geo` export: scheme `map` (corners on
//! vertices or on mesh nodes) or `triangle` (three quads meeting at a centre), one loop and no
//! curve walked twice ([`one_disk_for_gmsh`]); or `submap` when its logical layout cuts into
//! rectangles ([`submap_patches`]), holes included.

use super::sides::{surface_sides, CornerAt};
use super::submap::{submap_geometry, submap_layout};
use crate::corners::tfi::{self, CellQuality};
use crate::corners::tfi::{boundary_nodes, Plane};
use crate::corners::{Layout, LayoutKind};
use crate::intervals::Assignment;
use crate::model::geometry::Vec3;
use crate::model::{Model, Surface};

/// Whether gmsh sees the surface as one disk it can map: no holes and no curve walked twice
/// (a cut), so its `Plane Surface` has one curve loop.
pub fn one_disk_for_gmsh(surface: &Surface) -> bool {
    let uses = &surface.outer.uses;
    let walked_twice = uses
        .iter()
        .enumerate()
        .any(|(k, u)| uses[..k].iter().any(|v| v.curve == u.curve));
    !uses.is_empty() && surface.holes.is_empty() && !walked_twice
}

/// The boundary of a mapped surface as its patch sees it.
#[derive(Debug, Clone)]
pub struct MappedPatch {
    /// The outer loop's nodes where gmsh puts them, in the loop's plane, counter-clockwise:
    /// node x at index x.
    pub nodes: Vec<[f64; 2]>,
    /// Intervals of each use of the outer loop (their sum is the number of nodes); empty for
    /// the quads of a triangle.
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
    (surface, layout): (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<MappedPatch> {
    if !matches!(
        layout.kind,
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. }
    ) || !one_disk_for_gmsh(surface)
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
    let (_, sides) = surface_sides(model, surface, layout, assignment);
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
    let (nodes, plane) = boundary_nodes(model, surface, &lengths)?;
    (nodes.len() as i64 == total).then_some(MappedPatch {
        nodes,
        lengths,
        corners: p,
        plane,
    })
}

/// A triangle primitive as gmsh can mesh it: three transfinite quads that meet at an interior
/// point, one at each corner (the primitive's own decomposition). Side k (corner k to k + 1)
/// is split where the quads meet: after `ks[(k + 2) % 3]` of its intervals. The interior edge
/// from side k's split point to the centre has `ks[k]` intervals, `ks[k] = s − side k` with `s`
/// half the boundary, so each quad's opposite sides are equal (and `ks[k] ≥ 1` is the triangle
/// rule).
pub(crate) struct TriangleSplit {
    /// Loop positions (intervals from the start of the outer loop) of the three corners.
    pub corners: [i64; 3],
    /// Where each side is split, as a corner on a mesh node (or a vertex).
    pub splits: [CornerAt; 3],
    /// Intervals of each interior edge.
    pub ks: [i64; 3],
}

/// The [`TriangleSplit`] of a triangle surface gmsh sees as one disk, or `None`.
pub(crate) fn triangle_split(
    model: &Model,
    (surface, layout): (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<TriangleSplit> {
    let LayoutKind::Triangle { corners: at, .. } = layout.kind else {
        return None;
    };
    if !one_disk_for_gmsh(surface) {
        return None;
    }
    let uses = &surface.outer.uses;
    let (_, sides) = surface_sides(model, surface, layout, assignment);
    let lengths: Vec<i64> = sides.iter().map(|s| s.intervals).collect();
    if lengths.len() != 3 {
        return None;
    }
    let half = lengths.iter().sum::<i64>() / 2;
    let ks = [half - lengths[0], half - lengths[1], half - lengths[2]];
    if 2 * half != lengths.iter().sum::<i64>() || ks.iter().any(|&k| k < 1) {
        return None;
    }
    let position = |k: usize| -> i64 {
        uses[..at[k]]
            .iter()
            .map(|u| assignment.intervals[u.curve.0])
            .sum()
    };
    let mut splits = Vec::with_capacity(3);
    for (k, side) in sides.iter().enumerate() {
        // The node `ks[(k + 2) % 3]` intervals into the side.
        let mut left = ks[(k + 2) % 3];
        let mut split = None;
        for p in &side.pieces {
            let n = (p.to_node - p.from_node).abs();
            if left < n {
                let node = if p.reversed {
                    p.from_node - left
                } else {
                    p.from_node + left
                };
                split = Some(if left == 0 {
                    CornerAt::Vertex(model.curve(p.curve).ends.map(|(a, b)| {
                        if p.reversed {
                            b
                        } else {
                            a
                        }
                    })?)
                } else {
                    CornerAt::Node {
                        curve: p.curve,
                        node,
                    }
                });
                break;
            }
            left -= n;
        }
        splits.push(split?);
    }
    Some(TriangleSplit {
        corners: [position(0), position(1), position(2)],
        splits: [splits[0].clone(), splits[1].clone(), splits[2].clone()],
        ks,
    })
}

/// Why a surface has no preview grid, in a few words for reports.
pub fn no_grid_reason(surface: &Surface, layout: &Layout) -> &'static str {
    match layout.kind {
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. } if !one_disk_for_gmsh(surface) => {
            "mapped, but holes or cuts: gmsh meshes it unstructured"
        }
        LayoutKind::Map { .. } | LayoutKind::NodeMap { .. } => "its corners make no grid",
        LayoutKind::Submap { .. } => "submapped, but its (i, j) layout cuts into no rectangles",
        LayoutKind::Triangle { .. } if !one_disk_for_gmsh(surface) => {
            "triangle, but holes or cuts: gmsh meshes it unstructured"
        }
        LayoutKind::Triangle { .. } => "its corners make no grid",
        LayoutKind::Pave => "paved: unstructured",
    }
}

/// The three quads of a triangle primitive as gmsh meshes them from the `.geo` export
/// ([`TriangleSplit`]): each quad's boundary is the loop from its corner to the split point of
/// the corner's side, the straight interior edge to the centre (the mean of the three split
/// points) and back to the split point of the side before, nodes evenly spaced on the interior
/// edges as on any `Line`. `None` when the export writes the surface unstructured.
pub fn triangle_patches(
    model: &Model,
    (surface, layout): (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<Vec<MappedPatch>> {
    let split = triangle_split(model, (surface, layout), assignment)?;
    let lengths: Vec<i64> = surface
        .outer
        .uses
        .iter()
        .map(|u| assignment.values.get(u.curve.0).copied().unwrap_or(0))
        .collect();
    let (nodes, plane) = boundary_nodes(model, surface, &lengths)?;
    let total = nodes.len() as i64;
    if total == 0 {
        return None;
    }
    let at = |x: i64| nodes[x.rem_euclid(total) as usize];
    let splits_at: [i64; 3] = [0, 1, 2].map(|k| split.corners[k] + split.ks[(k + 2) % 3]);
    let centre = splits_at
        .iter()
        .map(|&x| at(x))
        .fold([0.0, 0.0], |c, p| [c[0] + p[0] / 3.0, c[1] + p[1] / 3.0]);
    let lerp =
        |p: [f64; 2], q: [f64; 2], t: f64| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
    let mut patches = Vec::with_capacity(3);
    for k in 0..3 {
        let prev = (k + 2) % 3;
        let (a, b) = (split.ks[prev], split.ks[k]);
        let mut quad = Vec::with_capacity(2 * (a + b) as usize);
        quad.extend((0..a).map(|x| at(split.corners[k] + x)));
        let m = at(splits_at[k]);
        quad.extend((0..b).map(|t| lerp(m, centre, t as f64 / b as f64)));
        let m = at(splits_at[prev]);
        quad.extend((0..a).map(|t| lerp(centre, m, t as f64 / a as f64)));
        quad.extend((0..b).map(|x| at(splits_at[prev] + x)));
        patches.push(MappedPatch {
            nodes: quad,
            lengths: Vec::new(),
            corners: [0, a, a + b, 2 * a + b],
            plane,
        });
    }
    Some(patches)
}

/// The mapped patches of a submapped surface ([`submap_layout`], one per rectangle, their cut
/// sides' nodes where gmsh puts them on the cut curves of the `.geo` export), or `None` when
/// it has no layout.
pub fn submap_patches(
    model: &Model,
    (surface, layout): (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<Vec<MappedPatch>> {
    let values = &assignment.values;
    let rectangles = submap_layout(model, surface, layout, values).ok()?;
    let geometry = submap_geometry(model, surface, &rectangles, values)?;
    Some(
        geometry
            .patches
            .into_iter()
            .map(|p| MappedPatch {
                nodes: p.nodes,
                lengths: Vec::new(),
                corners: p.corners,
                plane: geometry.plane,
            })
            .collect(),
    )
}

/// The quality of each patch of a submapped surface ([`submap_patches`]), in the layout's
/// order, with its (i, j) size; empty when it has none.
pub fn submap_patch_qualities(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Vec<((i64, i64), CellQuality)> {
    submap_patches(model, surface, assignment)
        .unwrap_or_default()
        .iter()
        .filter_map(|p| {
            let a = p.corners[1] - p.corners[0];
            let b = p.corners[2] - p.corners[1];
            Some(((a, b), tfi::quality(&p.nodes, p.corners)?))
        })
        .collect()
}

/// Every structured patch gmsh meshes a surface with from the `.geo` export: one for a map
/// ([`mapped_patch`]), three for a triangle ([`triangle_patches`]), one per rectangle for a
/// submap ([`submap_patches`]), none for the others.
pub fn surface_patches(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Vec<MappedPatch> {
    match surface.1.kind {
        LayoutKind::Triangle { .. } => {
            triangle_patches(model, surface, assignment).unwrap_or_default()
        }
        LayoutKind::Submap { .. } => submap_patches(model, surface, assignment).unwrap_or_default(),
        _ => mapped_patch(model, surface, assignment)
            .into_iter()
            .collect(),
    }
}

/// The quality of a surface's preview grids together (the smallest scaled Jacobian of any
/// cell, the mean over all cells, every inverted cell), or `None` when it has none
/// ([`surface_patches`]).
pub fn surface_quality(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<CellQuality> {
    let qualities: Vec<CellQuality> = surface_patches(model, surface, assignment)
        .iter()
        .map(|p| tfi::quality(&p.nodes, p.corners))
        .collect::<Option<_>>()?;
    combine(&qualities)
}

/// Qualities of several grids as one.
fn combine(qualities: &[CellQuality]) -> Option<CellQuality> {
    let cells: usize = qualities.iter().map(|q| q.cells).sum();
    (cells > 0).then(|| CellQuality {
        min_scaled_jacobian: qualities
            .iter()
            .map(|q| q.min_scaled_jacobian)
            .fold(f64::INFINITY, f64::min),
        mean_scaled_jacobian: qualities
            .iter()
            .map(|q| q.mean_scaled_jacobian * q.cells as f64)
            .sum::<f64>()
            / cells as f64,
        inverted: qualities.iter().map(|q| q.inverted).sum(),
        cells,
    })
}

/// One preview grid in space: `(columns + 1) × (rows + 1)` points, row by row, with its
/// quality.
#[derive(Debug, Clone)]
pub struct SpaceGrid {
    pub columns: usize,
    pub rows: usize,
    pub points: Vec<Vec3>,
    pub quality: CellQuality,
}

/// A surface's preview grids (one for a map, three for a triangle, none for the others) and
/// their quality together.
pub fn surface_grids(
    model: &Model,
    surface: (&Surface, &Layout),
    assignment: &Assignment,
) -> Option<(Vec<SpaceGrid>, CellQuality)> {
    let grids: Vec<SpaceGrid> = surface_patches(model, surface, assignment)
        .iter()
        .map(|patch| {
            let grid = tfi::grid(&patch.nodes, patch.corners)?;
            Some(SpaceGrid {
                columns: grid.columns,
                rows: grid.rows,
                quality: tfi::grid_quality(&grid),
                points: grid.points().iter().map(|&p| patch.plane.lift(p)).collect(),
            })
        })
        .collect::<Option<_>>()?;
    let quality = combine(&grids.iter().map(|g| g.quality).collect::<Vec<_>>())?;
    Some((grids, quality))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solved(
        example: &str,
        strategy: crate::corners::Strategy,
    ) -> (Model, crate::corners::Corners, Assignment) {
        let text = crate::emit::tests::example(example);
        let source = crate::source::Source::new(format!("{example}.mesh"), text);
        let mut options = crate::Options::default();
        options.corners.strategy = strategy;
        let c = crate::compile(&source, &options, crate::Stage::Intervals);
        (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap())
    }

    fn quality_of(example: &str, strategy: crate::corners::Strategy) -> CellQuality {
        let (m, c, a) = solved(example, strategy);
        let (s, l) = crate::solution::layouts(&m, &c).next().unwrap();
        surface_quality(&m, (s, l), &a).unwrap()
    }

    #[test]
    fn the_plate_previews_as_its_exact_grid_in_its_own_coordinates() {
        let (m, c, a) = solved("plate", crate::corners::Strategy::Auto);
        let (s, l) = crate::solution::layouts(&m, &c).next().unwrap();
        let (grids, _) = surface_grids(&m, (s, l), &a).unwrap();
        let g = &grids[0];
        let (_, sides) = surface_sides(&m, s, l, &a);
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
