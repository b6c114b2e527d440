//! The sides of every laid-out surface under an assignment: corners (on vertices or on mesh
//! nodes), each side's pieces of curves and its interval sum, submap sides and vertex types.
//! The report, the JSON, the picture, the `.geo` export and the language server all read these,
//! so the side sums they show always agree.
//!
//! In: the model, its corners and the assignment's values. Out: [`CornerAt`]s and [`SideOut`]s.

use crate::corners::nodes::PiecePlan;
use crate::corners::submap::{Direction, VertexType};
use crate::corners::{Corners, Layout, LayoutKind};
use crate::intervals::Assignment;
use crate::model::{CurveId, Model, Surface, VertexId};

/// A corner as the JSON and the report name it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CornerAt {
    Vertex(VertexId),
    /// A corner on mesh node `node` of `curve` (counted in the curve's direction).
    Node {
        curve: CurveId,
        node: i64,
    },
}

/// A stretch of one curve along a side.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piece {
    pub curve: CurveId,
    pub reversed: bool,
    /// Nodes in the curve's own numbering (0 at its first vertex), where the side enters and
    /// leaves the piece: `from_node > to_node` when the side walks the curve backwards.
    pub from_node: i64,
    pub to_node: i64,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SideOut {
    pub intervals: i64,
    pub pieces: Vec<Piece>,
}

/// The corners and sides of one surface under an assignment (none for pave). A node map reads
/// its pieces in [`Assignment::values`] (curves first, then pieces), from its
/// [`Assignment::piece_base`].
pub fn surface_sides(
    model: &Model,
    surface: &Surface,
    layout: &Layout,
    assignment: &Assignment,
) -> (Vec<CornerAt>, Vec<SideOut>) {
    let values = &assignment.values;
    let uses = &surface.outer.uses;
    if let LayoutKind::NodeMap { plan } = &layout.kind {
        return match assignment.piece_base(layout.surface) {
            Some(base) => node_sides(model, surface, plan, values, base),
            None => (Vec::new(), Vec::new()),
        };
    }
    let corner_uses: &[usize] = match &layout.kind {
        LayoutKind::Map { corners, .. } => corners,
        LayoutKind::Triangle { corners, .. } => corners,
        LayoutKind::Pave | LayoutKind::Submap { .. } | LayoutKind::NodeMap { .. } => &[],
    };
    let corners = corner_uses
        .iter()
        .filter_map(|&u| uses.get(u).map(|u| CornerAt::Vertex(u.start)))
        .collect();
    let sides = if uses.is_empty() {
        Vec::new()
    } else {
        layout
            .sides(uses.len())
            .into_iter()
            .map(|side| {
                let pieces: Vec<Piece> = (0..side.len)
                    .map(|k| {
                        let u = &uses[(side.first + k) % uses.len()];
                        let n = values.get(u.curve.0).copied().unwrap_or(0);
                        let (from_node, to_node) = if u.reversed { (n, 0) } else { (0, n) };
                        Piece {
                            curve: u.curve,
                            reversed: u.reversed,
                            from_node,
                            to_node,
                        }
                    })
                    .collect();
                side_out(pieces)
            })
            .collect()
    };
    (corners, sides)
}

/// A side of a submapped surface: a maximal run of uses of one loop that run in one logical
/// direction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmapSide {
    /// The loop: 0 for the outer one, then the holes in order.
    pub loop_index: usize,
    pub direction: Direction,
    pub side: SideOut,
}

/// The sides of a submapped surface, loop by loop in walking order (each loop's first side
/// starts where its direction changes, so a run is never split across the loop's start), or
/// none for another scheme. Per axis the +i sides sum to the −i sides, and +j to −j: those are
/// the rows interval assembly wrote.
pub fn submap_sides(surface: &Surface, layout: &Layout, values: &[i64]) -> Vec<SubmapSide> {
    let LayoutKind::Submap { typing } = &layout.kind else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (l, (lp, directions)) in surface.loops().zip(&typing.directions).enumerate() {
        let n = lp.uses.len().min(directions.len());
        if n == 0 {
            continue;
        }
        let first = (0..n)
            .find(|&i| directions[i] != directions[(i + n - 1) % n])
            .unwrap_or(0);
        let mut run: Vec<Piece> = Vec::new();
        for k in 0..n {
            let i = (first + k) % n;
            let u = &lp.uses[i];
            let count = values.get(u.curve.0).copied().unwrap_or(0);
            let (from_node, to_node) = if u.reversed { (count, 0) } else { (0, count) };
            run.push(Piece {
                curve: u.curve,
                reversed: u.reversed,
                from_node,
                to_node,
            });
            let next = (i + 1) % n;
            if k + 1 == n || directions[next] != directions[i] {
                out.push(SubmapSide {
                    loop_index: l,
                    direction: directions[i],
                    side: side_out(std::mem::take(&mut run)),
                });
            }
        }
    }
    out
}

/// The type of every vertex of a submapped surface, per loop (outer first) in walking order
/// (the start vertex of each use), or none for another scheme.
pub fn submap_vertex_types(surface: &Surface, layout: &Layout) -> Vec<Vec<(VertexId, VertexType)>> {
    let LayoutKind::Submap { typing } = &layout.kind else {
        return Vec::new();
    };
    surface
        .loops()
        .zip(&typing.vertex_types)
        .map(|(lp, types)| {
            lp.uses
                .iter()
                .zip(types)
                .map(|(u, &t)| (u.start, t))
                .collect()
        })
        .collect()
}

fn side_out(pieces: Vec<Piece>) -> SideOut {
    SideOut {
        intervals: pieces.iter().map(|p| (p.to_node - p.from_node).abs()).sum(),
        pieces,
    }
}

/// The outer loop's mesh nodes where gmsh puts them, in the loop's plane with the loop
/// counter-clockwise: node x of the loop at index x ([`tfi::boundary_nodes`]). Shared by corner
/// placement ([`node_sides`]), the fold check ([`fold_warnings`](super::folds::fold_warnings)) and the
/// preview ([`preview`](super::preview)), so all see the nodes gmsh will mesh.
///
/// [`tfi::boundary_nodes`]: crate::corners::tfi::boundary_nodes
pub(crate) fn loop_nodes(
    model: &Model,
    surface: &Surface,
    lengths: &[i64],
) -> Option<Vec<[f64; 2]>> {
    crate::corners::tfi::boundary_nodes(model, surface, lengths).map(|(nodes, _)| nodes)
}

/// Node map: the corners go where [`nodes::place`](crate::corners::nodes::place) puts them on
/// the assigned curve counts (the solver's pieces are one exact division; placement picks the
/// one whose Coons patch does not fold, on the nodes [`loop_nodes`] puts where gmsh does,
/// falling back to the solver's pieces); piece nodes
/// are prefix sums along each use, counted in the curve's direction; corner k is where side
/// k's first piece starts.
fn node_sides(
    model: &Model,
    surface: &Surface,
    plan: &PiecePlan,
    values: &[i64],
    base: usize,
) -> (Vec<CornerAt>, Vec<SideOut>) {
    let uses = &surface.outer.uses;
    let value = |i: usize| values.get(i).copied().unwrap_or(0);
    let lengths: Vec<i64> = uses.iter().map(|u| value(u.curve.0)).collect();
    let turning: Vec<f64> = uses.iter().map(|u| u.turning).collect();
    let exterior: Vec<f64> = uses
        .iter()
        .map(|u| std::f64::consts::PI - u.angle)
        .collect();
    let arc_lengths: Vec<f64> = uses
        .iter()
        .map(|u| {
            model
                .curve(u.curve)
                .geometry
                .as_ref()
                .map_or(0.0, |g| g.length)
        })
        .collect();
    let nodes = loop_nodes(model, surface, &lengths);
    let placed = crate::corners::nodes::place(&crate::corners::nodes::LoopShape {
        lengths: &lengths,
        corners_per_use: &plan.corners_per_use,
        turning: &turning,
        exterior: &exterior,
        arc_lengths: &arc_lengths,
        nodes: nodes.as_deref(),
    })
    .map(|at| crate::corners::nodes::piece_lengths(&lengths, &at));
    let pieces: Vec<Vec<i64>> = placed.unwrap_or_else(|| {
        let mut next = base;
        (0..uses.len())
            .map(|u| {
                let k = plan.pieces_of(u);
                next += k;
                (next - k..next).map(value).collect()
            })
            .collect()
    });
    // Walking piece j of use u as curve nodes (from, to).
    let piece = |u: usize, j: usize| -> Piece {
        let cu = &uses[u];
        let n = lengths[u];
        let of_use = pieces.get(u).map_or(&[][..], |p| p.as_slice());
        let before: i64 = of_use.iter().take(j).sum();
        let after = before + of_use.get(j).copied().unwrap_or(0);
        let (from_node, to_node) = if cu.reversed {
            (n - before, n - after)
        } else {
            (before, after)
        };
        Piece {
            curve: cu.curve,
            reversed: cu.reversed,
            from_node,
            to_node,
        }
    };
    let sides: Vec<SideOut> = plan
        .sides
        .iter()
        .map(|side| side_out(side.iter().map(|&(u, j)| piece(u, j)).collect()))
        .collect();
    let corners = sides
        .iter()
        .filter_map(|s| s.pieces.first())
        .map(|p| CornerAt::Node {
            curve: p.curve,
            node: p.from_node,
        })
        .collect();
    (corners, sides)
}

/// Each surface with its layout, in surface order (surfaces without a layout are skipped).
pub fn layouts<'a>(
    model: &'a Model,
    corners: &'a Corners,
) -> impl Iterator<Item = (&'a Surface, &'a Layout)> + 'a {
    model
        .surfaces
        .iter()
        .zip(layout_of_surface(model, corners))
        .filter_map(|(s, l)| l.map(|l| (s, l)))
}

/// Each surface's layout, indexed by surface (the first if there were several). Built once:
/// a search of the layouts per surface was quadratic (50,000 surfaces: seconds).
pub fn layout_of_surface<'a>(model: &Model, corners: &'a Corners) -> Vec<Option<&'a Layout>> {
    let mut of_surface: Vec<Option<&Layout>> = vec![None; model.surfaces.len()];
    for l in &corners.layouts {
        if let Some(slot) = of_surface.get_mut(l.surface.0) {
            slot.get_or_insert(l);
        }
    }
    of_surface
}
