//! Emitters: what `meshc solve` prints and exports.
//!
//! In: the model, its corners and an [`Assignment`](crate::intervals::Assignment). Out: the
//! solve JSON of `docs/language.md` ([`json`]) or a text report ([`text`]). Both walk the same
//! [`surface_sides`] so the side sums they print always agree. The exports for other tools:
//! the interval problem as a MILP ([`formulation`], rendered by [`lp`] and [`mps`]) and the
//! gmsh geometry ([`geo`]).

pub mod formulation;
pub mod geo;
pub mod json;
pub mod lp;
pub mod mps;
pub mod text;

use crate::corners::{Corners, Layout, LayoutKind};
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

/// The corners and sides of one surface under an assignment (none for pave).
pub fn surface_sides(
    surface: &Surface,
    layout: &Layout,
    intervals: &[i64],
) -> (Vec<CornerAt>, Vec<SideOut>) {
    let uses = &surface.outer.uses;
    let corner_uses: &[usize] = match &layout.kind {
        LayoutKind::Map { corners, .. } => corners,
        LayoutKind::Triangle { corners, .. } => corners,
        LayoutKind::Pave | LayoutKind::Submap { .. } => &[],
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
                        let n = intervals.get(u.curve.0).copied().unwrap_or(0);
                        let (from_node, to_node) = if u.reversed { (n, 0) } else { (0, n) };
                        Piece {
                            curve: u.curve,
                            reversed: u.reversed,
                            from_node,
                            to_node,
                        }
                    })
                    .collect();
                SideOut {
                    intervals: pieces.iter().map(|p| (p.to_node - p.from_node).abs()).sum(),
                    pieces,
                }
            })
            .collect()
    };
    (corners, sides)
}

/// Each surface with its layout, in surface order (surfaces without a layout are skipped).
pub fn layouts<'a>(
    model: &'a Model,
    corners: &'a Corners,
) -> impl Iterator<Item = (&'a Surface, &'a Layout)> + 'a {
    model.surfaces.iter().enumerate().filter_map(move |(i, s)| {
        corners
            .layouts
            .iter()
            .find(|l| l.surface.0 == i)
            .map(|l| (s, l))
    })
}

/// A goal for people: at most three decimals, no trailing zeros (`8`, `7.5`, `5.657`).
pub fn number(value: f64) -> String {
    let s = format!("{value:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}
