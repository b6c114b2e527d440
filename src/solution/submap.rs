//! A solved submapped surface cut into mapped patches: its logical (i, j) layout, the cuts from
//! its reflex vertices, and the rectangles they leave, each with four corners and four sides of
//! known counts; then where the cuts' nodes go in space.
//!
//! In: the model, a surface with a submap layout (vertex types and a logical direction per use)
//! and the assignment's values. Out: a [`SubmapLayout`] ([`submap_layout`]): the [`Cut`]s and
//! the [`SubmapPatch`]es, every side a run of [`PatchPiece`]s (stretches of boundary curves in
//! their own node numbering, or of cuts); or why there is none ([`NoLayout`]). And its
//! [`SubmapGeometry`] ([`submap_geometry`]): the boundary nodes of every patch where gmsh puts
//! them, in the outer loop's plane, with the patch's corners, and the cuts' nodes in space.
//!
//! - **Lattice.** Walking each loop, every mesh node of the boundary gets an integer point
//!   (i, j): the outer loop starts at (0, 0), each use steps its count in its direction. A hole
//!   is placed where an affine fit of the outer loop's vertices (logical to plane) puts its
//!   vertices, rounded (or, when that touches the boundary or an earlier hole, at the nearest
//!   offset within two steps that does not). The layout exists only when the loops close and make a simple
//!   rectilinear region: every boundary segment walked once with the region on its left, no two
//!   loops touching, the winding number 0 or 1 everywhere (a reversal vertex, a slit, or counts
//!   that make the logical polygon touch itself (W0403) give none).
//! - **Cuts.** From every reflex vertex (a right turn: type `corner`) in loop order, one cut
//!   along a grid line into the region, either straight on from the incoming use or back along
//!   the outgoing one, whichever is shorter (ties straight on), until it meets the boundary or
//!   an earlier cut. A region with no reflex vertex left is a union of rectangles.
//! - **Patches.** The cells between walls (boundary and cuts), on the grid of the vertices'
//!   distinct coordinates, joined into connected regions; each is a rectangle [i0, i1] ×
//!   [j0, j1], walked counter-clockwise from (i0, j0): side 0 runs +i, side 1 +j, side 2 −i,
//!   side 3 −j, so opposite sides have equal counts by construction.
//! - **Geometry.** Boundary nodes sit where gmsh puts them (fraction k / n of a curve's length).
//!   A cut's nodes interpolate the boundary over the layout ([`blend`]: along the node's row
//!   and column to the boundary nodes first met, weighted to the nearer pair; exact where the
//!   boundary is an affine image of the lattice), its ends exact (a boundary node, or the node
//!   of an earlier cut it stops on). Those points are the polyline the cut's curves follow;
//!   its nodes are then spaced evenly by arc length between the cut's split points
//!   ([`SubmapLayout::cut_splits`]), as gmsh spaces a transfinite curve's. Each patch is then
//!   one transfinite patch ([`tfi`](crate::corners::tfi)), like a map.

use super::sides::{CornerAt, Piece};
use crate::corners::submap::Direction;
use crate::corners::tfi::{boundary_nodes, Plane};
use crate::corners::{Layout, LayoutKind};
use crate::model::geometry::{dot, Vec3};
use crate::model::{Model, Surface};
use std::collections::HashMap;

/// A point of the logical lattice.
pub type Lattice = (i64, i64);

/// At most this many distinct coordinates per axis (the grid of cells is their product).
const MAX_COORDINATES: usize = 2048;

/// How far (in lattice steps, each axis) a hole may move from where the affine fit puts it.
const HOLE_SEARCH: i64 = 2;

/// At most this many boundary nodes, and as many cut nodes, per surface (each is held in a
/// map from its lattice point).
const MAX_NODES: i64 = 4_000_000;

/// A node of a patch: on the boundary (a vertex or a curve's node), or on a cut.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PatchNode {
    Boundary(CornerAt),
    /// Node `node` of cut `cut` (0 at its start), strictly between its ends.
    Cut {
        cut: usize,
        node: i64,
    },
}

/// A cut from a reflex vertex into the surface.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cut {
    pub from: Lattice,
    pub to: Lattice,
    pub direction: Direction,
    pub intervals: i64,
    /// The reflex vertex it starts at.
    pub start: PatchNode,
    /// Where it stops: the boundary, or a node of an earlier cut.
    pub end: PatchNode,
}

/// A stretch of a patch side.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PatchPiece {
    /// A stretch of a boundary curve, in the curve's node numbering.
    Boundary(Piece),
    /// A stretch of a cut, in the cut's node numbering (0 at its start).
    Cut {
        cut: usize,
        from_node: i64,
        to_node: i64,
    },
}

impl PatchPiece {
    pub fn intervals(&self) -> i64 {
        match self {
            PatchPiece::Boundary(p) => (p.to_node - p.from_node).abs(),
            PatchPiece::Cut {
                from_node, to_node, ..
            } => (to_node - from_node).abs(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PatchSide {
    pub intervals: i64,
    pub pieces: Vec<PatchPiece>,
}

/// One rectangle of the layout: `[lo.0, hi.0] × [lo.1, hi.1]` in (i, j).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmapPatch {
    pub lo: Lattice,
    pub hi: Lattice,
    /// Counter-clockwise from `lo`: (i0, j0), (i1, j0), (i1, j1), (i0, j1).
    pub corners: [PatchNode; 4],
    /// Side k from corner k to corner k + 1 (+i, +j, −i, −j).
    pub sides: [PatchSide; 4],
}

impl SubmapLayout {
    /// Per cut, the nodes where its curves in gmsh end: its two ends, where a later cut stops
    /// on it, and every patch corner on it.
    pub fn cut_splits(&self) -> Vec<std::collections::BTreeSet<i64>> {
        let mut out: Vec<std::collections::BTreeSet<i64>> = self
            .cuts
            .iter()
            .map(|c| [0, c.intervals].into_iter().collect())
            .collect();
        let on_cuts = self
            .patches
            .iter()
            .flat_map(|p| p.corners.iter())
            .chain(self.cuts.iter().map(|c| &c.end));
        for n in on_cuts {
            if let PatchNode::Cut { cut, node } = *n {
                if let Some(s) = out.get_mut(cut) {
                    s.insert(node);
                }
            }
        }
        out
    }
}

impl SubmapPatch {
    /// Intervals along i (sides 0 and 2) and along j (sides 1 and 3).
    pub fn size(&self) -> (i64, i64) {
        (self.hi.0 - self.lo.0, self.hi.1 - self.lo.1)
    }
}

/// A submapped surface as mapped patches.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmapLayout {
    /// Per loop (outer first), the lattice point of each boundary node, node x of the loop (x
    /// intervals after the start vertex of its first use) at index x.
    pub loop_points: Vec<Vec<Lattice>>,
    pub cuts: Vec<Cut>,
    /// In order of their lower-left corner, j then i.
    pub patches: Vec<SubmapPatch>,
}

/// Why a submapped surface has no patches, in a few words for reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoLayout {
    NotSubmap,
    /// A use without intervals, a curve without geometry or no plane.
    Degenerate,
    /// A loop does not close in (i, j) on its own.
    Open,
    /// The loops' logical polygons are not one simple region (touching, crossing, a slit).
    NotSimple,
    /// More distinct coordinates than [`MAX_COORDINATES`], or more nodes than [`MAX_NODES`].
    TooLarge,
}

impl NoLayout {
    pub fn as_str(self) -> &'static str {
        match self {
            NoLayout::NotSubmap => "not submapped",
            NoLayout::Degenerate => "submapped, but a curve has no intervals or no geometry",
            NoLayout::Open => "submapped, but a loop does not close in (i, j)",
            NoLayout::NotSimple => {
                "submapped, but its logical polygon touches itself: gmsh meshes it unstructured"
            }
            NoLayout::TooLarge => "submapped, but too many vertices to cut into patches",
        }
    }
}

fn step(d: Direction) -> Lattice {
    match d {
        Direction::PlusI => (1, 0),
        Direction::PlusJ => (0, 1),
        Direction::MinusI => (-1, 0),
        Direction::MinusJ => (0, -1),
    }
}

fn reverse(d: Direction) -> Direction {
    Direction::from_quarters(d.quarters() + 2)
}

/// One loop: its uses' counts, directions and lattice start.
struct LoopWalk {
    counts: Vec<i64>,
    directions: Vec<Direction>,
    /// Loop position of each use's start.
    starts: Vec<i64>,
    total: i64,
}

impl LoopWalk {
    /// The use holding loop position `x` (its start included) and the offset into it.
    fn use_at(&self, x: i64) -> (usize, i64) {
        let u = self.starts.partition_point(|&s| s <= x).saturating_sub(1);
        (u, x - self.starts[u])
    }
}

/// The lattice of the cells between the distinct coordinates, with its walls.
struct Cells {
    xs: Vec<i64>,
    ys: Vec<i64>,
    inside: Vec<bool>,
    /// Horizontal segment (a, b): y = ys[b], x in [xs[a], xs[a + 1]]; index b · nx + a.
    hwall: Vec<bool>,
    /// Vertical segment (a, b): x = xs[a], y in [ys[b], ys[b + 1]]; index b · (nx + 1) + a.
    vwall: Vec<bool>,
}

impl Cells {
    fn nx(&self) -> usize {
        self.xs.len() - 1
    }
    fn ny(&self) -> usize {
        self.ys.len() - 1
    }
    fn cell(&self, a: i64, b: i64) -> bool {
        a >= 0
            && b >= 0
            && (a as usize) < self.nx()
            && (b as usize) < self.ny()
            && self.inside[b as usize * self.nx() + a as usize]
    }
    fn h(&self, a: i64, b: i64) -> bool {
        a >= 0
            && b >= 0
            && (a as usize) < self.nx()
            && (b as usize) <= self.ny()
            && self.hwall[b as usize * self.nx() + a as usize]
    }
    fn v(&self, a: i64, b: i64) -> bool {
        a >= 0
            && b >= 0
            && (a as usize) <= self.nx()
            && (b as usize) < self.ny()
            && self.vwall[b as usize * (self.nx() + 1) + a as usize]
    }
    /// Whether any wall ends at or passes through grid point (a, b).
    fn touched(&self, a: i64, b: i64) -> bool {
        self.h(a - 1, b) || self.h(a, b) || self.v(a, b - 1) || self.v(a, b)
    }
    fn index(&self, p: Lattice) -> (i64, i64) {
        (
            self.xs.binary_search(&p.0).map_or(-1, |a| a as i64),
            self.ys.binary_search(&p.1).map_or(-1, |b| b as i64),
        )
    }
    /// The segment from grid point (a, b) one step in `d`: whether it lies between two inside
    /// cells and is no wall yet.
    fn open(&self, (a, b): (i64, i64), d: Direction) -> bool {
        match d {
            Direction::PlusI => self.cell(a, b - 1) && self.cell(a, b) && !self.h(a, b),
            Direction::MinusI => {
                self.cell(a - 1, b - 1) && self.cell(a - 1, b) && !self.h(a - 1, b)
            }
            Direction::PlusJ => self.cell(a - 1, b) && self.cell(a, b) && !self.v(a, b),
            Direction::MinusJ => {
                self.cell(a - 1, b - 1) && self.cell(a, b - 1) && !self.v(a, b - 1)
            }
        }
    }
    fn set(&mut self, (a, b): (i64, i64), d: Direction) {
        let nx = self.nx();
        match d {
            Direction::PlusI => self.hwall[b as usize * nx + a as usize] = true,
            Direction::MinusI => self.hwall[b as usize * nx + a as usize - 1] = true,
            Direction::PlusJ => self.vwall[b as usize * (nx + 1) + a as usize] = true,
            Direction::MinusJ => self.vwall[(b as usize - 1) * (nx + 1) + a as usize] = true,
        }
    }
    /// The grid point where a cut from `from` in `d` stops (the boundary or an earlier cut),
    /// or `None` when it cannot start.
    fn trace(&self, from: (i64, i64), d: Direction) -> Option<(i64, i64)> {
        let (da, db) = step(d);
        let mut at = from;
        if !self.open(at, d) {
            return None;
        }
        loop {
            at = (at.0 + da, at.1 + db);
            if self.touched(at.0, at.1) || !self.open(at, d) {
                return Some(at);
            }
        }
    }
}

/// The loops of a submapped surface walked in (i, j), or why not.
fn walks(surface: &Surface, layout: &Layout, values: &[i64]) -> Result<Vec<LoopWalk>, NoLayout> {
    let LayoutKind::Submap { typing } = &layout.kind else {
        return Err(NoLayout::NotSubmap);
    };
    let mut out = Vec::new();
    for (lp, directions) in surface.loops().zip(&typing.directions) {
        if lp.uses.len() != directions.len() || lp.uses.is_empty() {
            return Err(NoLayout::Degenerate);
        }
        let counts: Vec<i64> = lp
            .uses
            .iter()
            .map(|u| values.get(u.curve.0).copied().unwrap_or(0))
            .collect();
        if counts.iter().any(|&n| n < 1) {
            return Err(NoLayout::Degenerate);
        }
        let mut starts = Vec::with_capacity(counts.len());
        let mut total = 0;
        let mut end = (0i64, 0i64);
        for (n, &d) in counts.iter().zip(directions) {
            starts.push(total);
            total += n;
            let (di, dj) = step(d);
            end = (end.0 + di * n, end.1 + dj * n);
        }
        if end != (0, 0) {
            return Err(NoLayout::Open);
        }
        out.push(LoopWalk {
            counts,
            directions: directions.clone(),
            starts,
            total,
        });
    }
    if out.len() != surface.holes.len() + 1 {
        return Err(NoLayout::Degenerate);
    }
    if out.iter().map(|w| w.total).sum::<i64>() > MAX_NODES {
        return Err(NoLayout::TooLarge);
    }
    Ok(out)
}

/// The vertices of a walk from `origin`, one per use start.
fn vertices(walk: &LoopWalk, origin: Lattice) -> Vec<Lattice> {
    let mut at = origin;
    let mut out = Vec::with_capacity(walk.counts.len());
    for (n, &d) in walk.counts.iter().zip(&walk.directions) {
        out.push(at);
        let (di, dj) = step(d);
        at = (at.0 + di * n, at.1 + dj * n);
    }
    out
}

/// The lattice origin of each hole: where the least-squares affine map from the outer loop's
/// lattice vertices to their plane positions puts the hole's vertices, rounded.
fn hole_origins(
    model: &Model,
    surface: &Surface,
    walks: &[LoopWalk],
    plane: &Plane,
) -> Option<Vec<Lattice>> {
    let flat = |v: crate::model::VertexId| {
        let p = model.vertex(v).position;
        [dot(p, plane.e1), dot(p, plane.e2)]
    };
    let outer = vertices(&walks[0], (0, 0));
    // Normal equations of p ≈ A (i, j, 1) for both plane coordinates.
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [[0.0f64; 3]; 2];
    for (u, q) in surface.outer.uses.iter().zip(&outer) {
        let x = [q.0 as f64, q.1 as f64, 1.0];
        let p = flat(u.start);
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += x[a] * x[b];
            }
            r[0][a] += x[a] * p[0];
            r[1][a] += x[a] * p[1];
        }
    }
    let coefficients = [solve3(m, r[0])?, solve3(m, r[1])?];
    // A = [[c0[0], c0[1]], [c1[0], c1[1]]], offset (c0[2], c1[2]).
    let (a, b, c, d) = (
        coefficients[0][0],
        coefficients[0][1],
        coefficients[1][0],
        coefficients[1][1],
    );
    let det = a * d - b * c;
    if det.abs() < 1e-12 {
        return None;
    }
    let mut origins = Vec::new();
    for (hole, walk) in surface.holes.iter().zip(&walks[1..]) {
        let relative = vertices(walk, (0, 0));
        let n = relative.len() as f64;
        let (mut pi, mut pj, mut qi, mut qj) = (0.0, 0.0, 0.0, 0.0);
        for (u, q) in hole.uses.iter().zip(&relative) {
            let p = flat(u.start);
            pi += (p[0] - coefficients[0][2]) / n;
            pj += (p[1] - coefficients[1][2]) / n;
            qi += q.0 as f64 / n;
            qj += q.1 as f64 / n;
        }
        // A⁻¹ (mean p − offset) − mean q.
        let li = (d * pi - b * pj) / det - qi;
        let lj = (-c * pi + a * pj) / det - qj;
        if !li.is_finite() || !lj.is_finite() || li.abs() > 1e15 || lj.abs() > 1e15 {
            return None;
        }
        origins.push((li.round() as i64, lj.round() as i64));
    }
    Some(origins)
}

/// Solve a 3 × 3 system by Cramer's rule, or `None` when it is singular.
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let det = det3(m);
    if det.abs() < 1e-12 {
        return None;
    }
    let mut out = [0.0; 3];
    for (k, slot) in out.iter_mut().enumerate() {
        let mut mk = m;
        for row in 0..3 {
            mk[row][k] = r[row];
        }
        *slot = det3(mk) / det;
    }
    Some(out)
}

/// The cells of the loops' region with the boundary as walls, or why the loops make no simple
/// region.
fn region(walks: &[LoopWalk], origins: &[Lattice]) -> Result<Cells, NoLayout> {
    let corners: Vec<Vec<Lattice>> = walks
        .iter()
        .zip(origins)
        .map(|(w, &o)| vertices(w, o))
        .collect();
    let mut xs: Vec<i64> = corners.iter().flatten().map(|p| p.0).collect();
    let mut ys: Vec<i64> = corners.iter().flatten().map(|p| p.1).collect();
    xs.sort_unstable();
    xs.dedup();
    ys.sort_unstable();
    ys.dedup();
    if xs.len() > MAX_COORDINATES || ys.len() > MAX_COORDINATES {
        return Err(NoLayout::TooLarge);
    }
    if xs.len() < 2 || ys.len() < 2 {
        return Err(NoLayout::NotSimple);
    }
    let (nx, ny) = (xs.len() - 1, ys.len() - 1);
    let mut cells = Cells {
        inside: vec![false; nx * ny],
        hwall: vec![false; nx * (ny + 1)],
        vwall: vec![false; (nx + 1) * ny],
        xs,
        ys,
    };
    // Per segment: times walked, and for horizontal ones the direction (+1 for +i).
    let mut hcount = vec![0u8; nx * (ny + 1)];
    let mut hsign = vec![0i8; nx * (ny + 1)];
    let mut vcount = vec![0u8; (nx + 1) * ny];
    let mut vsign = vec![0i8; (nx + 1) * ny];
    for (w, vs) in walks.iter().zip(&corners) {
        for (k, &p) in vs.iter().enumerate() {
            let q = vs[(k + 1) % vs.len()];
            let (a0, b0) = cells.index(p);
            let (a1, b1) = cells.index(q);
            let d = w.directions[k];
            let (lo_a, hi_a, lo_b, hi_b) = (a0.min(a1), a0.max(a1), b0.min(b1), b0.max(b1));
            let sign = if matches!(d, Direction::PlusI | Direction::PlusJ) {
                1
            } else {
                -1
            };
            if b0 == b1 {
                for a in lo_a..hi_a {
                    let i = b0 as usize * nx + a as usize;
                    hcount[i] = hcount[i].saturating_add(1);
                    hsign[i] = sign;
                }
            } else {
                for b in lo_b..hi_b {
                    let i = b as usize * (nx + 1) + a0 as usize;
                    vcount[i] = vcount[i].saturating_add(1);
                    vsign[i] = sign;
                }
            }
        }
    }
    if hcount.iter().chain(&vcount).any(|&c| c > 1) {
        return Err(NoLayout::NotSimple);
    }
    // Winding number of each cell: the −i segments above it minus the +i ones.
    for a in 0..nx {
        let mut winding = 0i32;
        for b in (0..ny).rev() {
            winding -= i32::from(hsign[(b + 1) * nx + a]);
            match winding {
                0 => {}
                1 => cells.inside[b * nx + a] = true,
                _ => return Err(NoLayout::NotSimple),
            }
        }
        if winding - i32::from(hsign[a]) != 0 {
            return Err(NoLayout::NotSimple);
        }
    }
    cells.hwall = hcount.iter().map(|&c| c == 1).collect();
    cells.vwall = vcount.iter().map(|&c| c == 1).collect();
    // The region on the left of every segment, outside on its right.
    let (nx, ny) = (nx as i64, ny as i64);
    for b in 0..=ny {
        for a in 0..nx {
            let s = hsign[(b * nx + a) as usize];
            if s != 0 && (cells.cell(a, b) != (s > 0) || cells.cell(a, b - 1) != (s < 0)) {
                return Err(NoLayout::NotSimple);
            }
        }
    }
    for b in 0..ny {
        for a in 0..=nx {
            let s = vsign[(b * (nx + 1) + a) as usize];
            if s != 0 && (cells.cell(a - 1, b) != (s > 0) || cells.cell(a, b) != (s < 0)) {
                return Err(NoLayout::NotSimple);
            }
        }
    }
    // No two loops (or two stretches of one) touch at a point.
    for b in 0..=ny {
        for a in 0..=nx {
            let degree = [
                cells.h(a - 1, b),
                cells.h(a, b),
                cells.v(a, b - 1),
                cells.v(a, b),
            ]
            .iter()
            .filter(|&&w| w)
            .count();
            if degree != 0 && degree != 2 {
                return Err(NoLayout::NotSimple);
            }
        }
    }
    Ok(cells)
}

/// Where each lattice node of a patch's boundary is: a boundary node, or a cut's.
struct Nodes<'a> {
    walks: &'a [LoopWalk],
    surface: &'a Surface,
    boundary: HashMap<Lattice, (usize, i64)>,
    cut_nodes: HashMap<Lattice, (usize, i64)>,
    cut_steps: HashMap<(Lattice, Lattice), usize>,
}

impl Nodes<'_> {
    /// Loop `l` of the surface: 0 the outer one, then the holes.
    fn loop_of(&self, l: usize) -> &crate::model::Loop {
        if l == 0 {
            &self.surface.outer
        } else {
            &self.surface.holes[l - 1]
        }
    }

    fn boundary_node(&self, l: usize, x: i64) -> CornerAt {
        let walk = &self.walks[l];
        let lp = self.loop_of(l);
        let (u, t) = walk.use_at(x);
        let cu = &lp.uses[u];
        if t == 0 {
            CornerAt::Vertex(cu.start)
        } else {
            let n = walk.counts[u];
            CornerAt::Node {
                curve: cu.curve,
                node: if cu.reversed { n - t } else { t },
            }
        }
    }

    fn node(&self, p: Lattice) -> Option<PatchNode> {
        if let Some(&(l, x)) = self.boundary.get(&p) {
            return Some(PatchNode::Boundary(self.boundary_node(l, x)));
        }
        self.cut_nodes
            .get(&p)
            .map(|&(cut, node)| PatchNode::Cut { cut, node })
    }

    /// The piece of one unit step `p → q` along a patch's boundary.
    fn piece(&self, p: Lattice, q: Lattice, cuts: &[Cut]) -> Option<PatchPiece> {
        if let (Some(&(l, x)), Some(&(l2, y))) = (self.boundary.get(&p), self.boundary.get(&q)) {
            let walk = &self.walks[l];
            if l == l2 && (x + 1) % walk.total == y {
                let lp = self.loop_of(l);
                let (u, t) = walk.use_at(x);
                let cu = &lp.uses[u];
                let n = walk.counts[u];
                let (from_node, to_node) = if cu.reversed {
                    (n - t, n - t - 1)
                } else {
                    (t, t + 1)
                };
                return Some(PatchPiece::Boundary(Piece {
                    curve: cu.curve,
                    reversed: cu.reversed,
                    from_node,
                    to_node,
                }));
            }
        }
        let key = if p <= q { (p, q) } else { (q, p) };
        let &cut = self.cut_steps.get(&key)?;
        let c = &cuts[cut];
        let along = |r: Lattice| (r.0 - c.from.0).abs() + (r.1 - c.from.1).abs();
        Some(PatchPiece::Cut {
            cut,
            from_node: along(p),
            to_node: along(q),
        })
    }
}

/// Join consecutive unit pieces of one curve use or one cut.
fn join(pieces: Vec<PatchPiece>) -> PatchSide {
    let mut out: Vec<PatchPiece> = Vec::new();
    for p in pieces {
        let merged = match (out.last_mut(), &p) {
            (Some(PatchPiece::Boundary(a)), PatchPiece::Boundary(b))
                if a.curve == b.curve && a.reversed == b.reversed && a.to_node == b.from_node =>
            {
                a.to_node = b.to_node;
                true
            }
            (
                Some(PatchPiece::Cut {
                    cut: c, to_node: t, ..
                }),
                PatchPiece::Cut {
                    cut: d,
                    from_node: f,
                    to_node: t2,
                },
            ) if c == d && t == f => {
                *t = *t2;
                true
            }
            _ => false,
        };
        if !merged {
            out.push(p);
        }
    }
    PatchSide {
        intervals: out.iter().map(PatchPiece::intervals).sum(),
        pieces: out,
    }
}

/// The patches of a solved submapped surface ([module docs](self)), or why it has none.
pub fn submap_layout(
    model: &Model,
    surface: &Surface,
    layout: &Layout,
    values: &[i64],
) -> Result<SubmapLayout, NoLayout> {
    let walks = walks(surface, layout, values)?;
    let mut origins = vec![(0, 0)];
    if !surface.holes.is_empty() {
        let outer_counts = &walks[0].counts;
        let (_, plane) =
            boundary_nodes(model, surface, outer_counts).ok_or(NoLayout::Degenerate)?;
        let fitted = hole_origins(model, surface, &walks, &plane).ok_or(NoLayout::Degenerate)?;
        // Each hole where the fit puts it, or, when that touches the boundary or an earlier
        // hole, the nearest lattice offset (within HOLE_SEARCH) that does not.
        for (h, &(oi, oj)) in fitted.iter().enumerate() {
            let mut candidates: Vec<Lattice> = (-HOLE_SEARCH..=HOLE_SEARCH)
                .flat_map(|di| (-HOLE_SEARCH..=HOLE_SEARCH).map(move |dj| (di, dj)))
                .collect();
            candidates.sort_by_key(|&(di, dj)| (di * di + dj * dj, di, dj));
            let placed = candidates.into_iter().find(|&(di, dj)| {
                let mut trial = origins.clone();
                trial.push((oi + di, oj + dj));
                region(&walks[..h + 2], &trial).is_ok()
            });
            origins.push(placed.map_or((oi, oj), |(di, dj)| (oi + di, oj + dj)));
        }
    }
    let mut cells = region(&walks, &origins)?;
    // Every boundary node's lattice point.
    let mut loop_points = Vec::with_capacity(walks.len());
    let mut boundary = HashMap::new();
    for (l, (w, &o)) in walks.iter().zip(&origins).enumerate() {
        let mut points = Vec::with_capacity(w.total as usize);
        let mut at = o;
        for (n, &d) in w.counts.iter().zip(&w.directions) {
            let (di, dj) = step(d);
            for _ in 0..*n {
                boundary.insert(at, (l, points.len() as i64));
                points.push(at);
                at = (at.0 + di, at.1 + dj);
            }
        }
        loop_points.push(points);
    }
    let mut nodes = Nodes {
        walks: &walks,
        surface,
        boundary,
        cut_nodes: HashMap::new(),
        cut_steps: HashMap::new(),
    };
    let cuts = trace_cuts(&mut cells, &mut nodes, &origins)?;
    let patches = rectangles(&cells)?
        .into_iter()
        .map(|(lo, hi)| patch(&nodes, &cuts, lo, hi))
        .collect::<Option<Vec<_>>>()
        .ok_or(NoLayout::NotSimple)?;
    Ok(SubmapLayout {
        loop_points,
        cuts,
        patches,
    })
}

/// A cut from every reflex vertex, in loop order, recorded in `nodes`.
fn trace_cuts(
    cells: &mut Cells,
    nodes: &mut Nodes,
    origins: &[Lattice],
) -> Result<Vec<Cut>, NoLayout> {
    let mut cuts: Vec<Cut> = Vec::new();
    let mut cut_nodes = 0;
    for (w, &o) in nodes.walks.iter().zip(origins) {
        let vs = vertices(w, o);
        for k in 0..vs.len() {
            let incoming = w.directions[(k + vs.len() - 1) % vs.len()];
            let outgoing = w.directions[k];
            if (outgoing.quarters() - incoming.quarters()).rem_euclid(4) != 3 {
                continue;
            }
            let from = cells.index(vs[k]);
            let (a, b) = from;
            let walls = [
                cells.h(a - 1, b),
                cells.h(a, b),
                cells.v(a, b - 1),
                cells.v(a, b),
            ];
            if walls.iter().filter(|&&w| w).count() > 2 {
                // An earlier cut ends here: it already splits the reflex angle.
                continue;
            }
            let length = |d: Direction| {
                cells.trace(from, d).map(|to| {
                    let (a, b) = (to.0 as usize, to.1 as usize);
                    let (fa, fb) = (from.0 as usize, from.1 as usize);
                    (
                        (cells.xs[a] - cells.xs[fa]).abs() + (cells.ys[b] - cells.ys[fb]).abs(),
                        to,
                    )
                })
            };
            let straight = length(incoming);
            let back = length(reverse(outgoing));
            let (direction, to) = match (straight, back) {
                (Some(s), Some(b)) if b.0 < s.0 => (reverse(outgoing), b.1),
                (Some(s), _) => (incoming, s.1),
                (None, Some(b)) => (reverse(outgoing), b.1),
                (None, None) => return Err(NoLayout::NotSimple),
            };
            let (da, db) = step(direction);
            let mut at = from;
            while at != to {
                cells.set(at, direction);
                at = (at.0 + da, at.1 + db);
            }
            let to_point = (cells.xs[to.0 as usize], cells.ys[to.1 as usize]);
            let id = cuts.len();
            let intervals = (to_point.0 - vs[k].0).abs() + (to_point.1 - vs[k].1).abs();
            cut_nodes += intervals;
            if cut_nodes > MAX_NODES {
                return Err(NoLayout::TooLarge);
            }
            let end = nodes.node(to_point).ok_or(NoLayout::NotSimple)?;
            let start = nodes.node(vs[k]).ok_or(NoLayout::NotSimple)?;
            let (di, dj) = step(direction);
            let mut p = vs[k];
            for t in 0..intervals {
                let q = (p.0 + di, p.1 + dj);
                nodes
                    .cut_steps
                    .insert(if p <= q { (p, q) } else { (q, p) }, id);
                if t + 1 < intervals {
                    nodes.cut_nodes.insert(q, (id, t + 1));
                }
                p = q;
            }
            cuts.push(Cut {
                from: vs[k],
                to: to_point,
                direction,
                intervals,
                start,
                end,
            });
        }
    }
    Ok(cuts)
}

/// The rectangles of cells between walls, as lattice corners (lower left, upper right).
fn rectangles(cells: &Cells) -> Result<Vec<(Lattice, Lattice)>, NoLayout> {
    let (nx, ny) = (cells.nx(), cells.ny());
    let mut label = vec![usize::MAX; nx * ny];
    let mut out = Vec::new();
    for start in 0..nx * ny {
        if !cells.inside[start] || label[start] != usize::MAX {
            continue;
        }
        let id = out.len();
        let mut stack = vec![start];
        label[start] = id;
        let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0, 0));
        let mut count = 0;
        while let Some(c) = stack.pop() {
            let (a, b) = (c % nx, c / nx);
            count += 1;
            lo = (lo.0.min(a), lo.1.min(b));
            hi = (hi.0.max(a), hi.1.max(b));
            let (ai, bi) = (a as i64, b as i64);
            let neighbours = [
                (a + 1 < nx && !cells.v(ai + 1, bi)).then(|| c + 1),
                (a > 0 && !cells.v(ai, bi)).then(|| c - 1),
                (b + 1 < ny && !cells.h(ai, bi + 1)).then(|| c + nx),
                (b > 0 && !cells.h(ai, bi)).then(|| c - nx),
            ];
            for n in neighbours.into_iter().flatten() {
                if cells.inside[n] && label[n] == usize::MAX {
                    label[n] = id;
                    stack.push(n);
                }
            }
        }
        if count != (hi.0 - lo.0 + 1) * (hi.1 - lo.1 + 1) {
            return Err(NoLayout::NotSimple);
        }
        out.push((
            (cells.xs[lo.0], cells.ys[lo.1]),
            (cells.xs[hi.0 + 1], cells.ys[hi.1 + 1]),
        ));
    }
    Ok(out)
}

/// The patch on the rectangle `lo`–`hi`: its corners and its four sides as pieces.
fn patch(nodes: &Nodes, cuts: &[Cut], lo: Lattice, hi: Lattice) -> Option<SubmapPatch> {
    let corners = [lo, (hi.0, lo.1), hi, (lo.0, hi.1)];
    let mut sides = Vec::with_capacity(4);
    for k in 0..4 {
        let (p, q) = (corners[k], corners[(k + 1) % 4]);
        let d = ((q.0 - p.0).signum(), (q.1 - p.1).signum());
        let n = (q.0 - p.0).abs() + (q.1 - p.1).abs();
        let pieces = (0..n)
            .map(|t| {
                let a = (p.0 + d.0 * t, p.1 + d.1 * t);
                nodes.piece(a, (a.0 + d.0, a.1 + d.1), cuts)
            })
            .collect::<Option<Vec<_>>>()?;
        sides.push(join(pieces));
    }
    let corner_nodes = [
        nodes.node(corners[0])?,
        nodes.node(corners[1])?,
        nodes.node(corners[2])?,
        nodes.node(corners[3])?,
    ];
    let sides: [PatchSide; 4] = sides.try_into().ok()?;
    Some(SubmapPatch {
        lo,
        hi,
        corners: corner_nodes,
        sides,
    })
}

/// The boundary of one patch as its transfinite patch sees it.
#[derive(Debug, Clone)]
pub struct PatchNodes {
    /// Counter-clockwise from the patch's corner 0, in the plane.
    pub nodes: Vec<[f64; 2]>,
    /// Loop positions of the four corners: 0, a, a + b, 2a + b.
    pub corners: [i64; 4],
}

/// Where a submap layout's nodes are.
#[derive(Debug, Clone)]
pub struct SubmapGeometry {
    /// The outer loop's plane.
    pub plane: Plane,
    /// Per patch of the layout, in order.
    pub patches: Vec<PatchNodes>,
    /// Per cut, its nodes in space from start to end (`intervals + 1` points): evenly spaced
    /// by arc length along `cut_controls` between its [`SubmapLayout::cut_splits`].
    pub cut_points: Vec<Vec<Vec3>>,
    /// Per cut, the points the boundary interpolates at its nodes ([`blend`]): the polyline
    /// its curves follow.
    pub cut_controls: Vec<Vec<Vec3>>,
}

/// The nodes of every patch of `layout` ([module docs](self)), or `None` when a curve has no
/// geometry or the loop no plane.
pub fn submap_geometry(
    model: &Model,
    surface: &Surface,
    layout: &SubmapLayout,
    values: &[i64],
) -> Option<SubmapGeometry> {
    let counts = |lp: &crate::model::Loop| -> Vec<i64> {
        lp.uses
            .iter()
            .map(|u| values.get(u.curve.0).copied().unwrap_or(0))
            .collect()
    };
    let (_, plane) = boundary_nodes(model, surface, &counts(&surface.outer))?;
    let flat = |p: Vec3| [dot(p, plane.e1), dot(p, plane.e2)];
    let mut at: HashMap<Lattice, [f64; 2]> = HashMap::new();
    for (lp, points) in surface.loops().zip(&layout.loop_points) {
        let mut k = 0;
        for (u, n) in lp.uses.iter().zip(counts(lp)) {
            let g = model.curve(u.curve).geometry.as_ref()?;
            for t in 0..n {
                let along = if u.reversed { n - t } else { t };
                at.insert(*points.get(k)?, flat(g.point_at(along as f64 / n as f64)));
                k += 1;
            }
        }
    }
    let boundary = at.clone();
    let extent = layout
        .loop_points
        .iter()
        .flatten()
        .fold((i64::MAX, i64::MIN), |(lo, hi), p| {
            (lo.min(p.0.min(p.1)), hi.max(p.0.max(p.1)))
        });
    let mut budget = BLEND_STEPS;
    let splits = layout.cut_splits();
    let mut cut_points = Vec::with_capacity(layout.cuts.len());
    let mut cut_controls = Vec::with_capacity(layout.cuts.len());
    for (c, cut) in layout.cuts.iter().enumerate() {
        let (p, q) = (*at.get(&cut.from)?, *at.get(&cut.to)?);
        let (di, dj) = step(cut.direction);
        let n = cut.intervals;
        let lattice = |t: i64| (cut.from.0 + di * t, cut.from.1 + dj * t);
        let blended: Vec<[f64; 2]> = (0..=n)
            .map(|t| {
                let s = t as f64 / n as f64;
                let straight = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])];
                match t {
                    0 => p,
                    _ if t == n => q,
                    _ => blend(&boundary, lattice(t), extent.1 - extent.0, &mut budget)
                        .unwrap_or(straight),
                }
            })
            .collect();
        // Evenly spaced by arc length between the points gmsh's curves of the cut end at.
        let mut points = blended.clone();
        let ks: Vec<i64> = splits.get(c)?.iter().copied().collect();
        for w in ks.windows(2) {
            let (k0, k1) = (w[0] as usize, w[1] as usize);
            let even = respace(&blended[k0..=k1]);
            points[k0..=k1].copy_from_slice(&even);
        }
        for (t, &x) in points.iter().enumerate() {
            at.entry(lattice(t as i64)).or_insert(x);
        }
        cut_points.push(points.iter().map(|&x| plane.lift(x)).collect());
        cut_controls.push(blended.iter().map(|&x| plane.lift(x)).collect());
    }
    let mut patches = Vec::with_capacity(layout.patches.len());
    for p in &layout.patches {
        let (a, b) = p.size();
        let corners = [p.lo, (p.hi.0, p.lo.1), p.hi, (p.lo.0, p.hi.1)];
        let mut nodes = Vec::with_capacity(2 * (a + b) as usize);
        for k in 0..4 {
            let (s, e) = (corners[k], corners[(k + 1) % 4]);
            let d = ((e.0 - s.0).signum(), (e.1 - s.1).signum());
            let n = (e.0 - s.0).abs() + (e.1 - s.1).abs();
            for t in 0..n {
                nodes.push(*at.get(&(s.0 + d.0 * t, s.1 + d.1 * t))?);
            }
        }
        patches.push(PatchNodes {
            nodes,
            corners: [0, a, a + b, 2 * a + b],
        });
    }
    Some(SubmapGeometry {
        plane,
        patches,
        cut_points,
        cut_controls,
    })
}

/// At most this many lattice steps in all for the rays of [`blend`] (past them, cuts are
/// straight).
const BLEND_STEPS: i64 = 50_000_000;

/// Where the boundary puts lattice point `at` inside the region: along its row, the boundary
/// nodes first met to the left and the right, interpolated by lattice distance; the same along
/// its column; the two averaged with weights 1 / span², so the nearer pair counts more. Exact
/// where the boundary is an affine image of its lattice. `None` when a ray runs past `extent`
/// steps or the budget is spent.
fn blend(
    boundary: &HashMap<Lattice, [f64; 2]>,
    at: Lattice,
    extent: i64,
    budget: &mut i64,
) -> Option<[f64; 2]> {
    let mut ray = |d: Lattice| -> Option<(i64, [f64; 2])> {
        for k in 1..=extent.max(1) {
            *budget -= 1;
            if *budget < 0 {
                return None;
            }
            if let Some(&x) = boundary.get(&(at.0 + d.0 * k, at.1 + d.1 * k)) {
                return Some((k, x));
            }
        }
        None
    };
    let mut pair = |a: Lattice, b: Lattice| -> Option<([f64; 2], f64)> {
        let ((ka, pa), (kb, pb)) = (ray(a)?, ray(b)?);
        let s = ka as f64 / (ka + kb) as f64;
        let span = (ka + kb) as f64;
        Some((
            [pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1])],
            1.0 / (span * span),
        ))
    };
    let (h, wh) = pair((-1, 0), (1, 0))?;
    let (v, wv) = pair((0, -1), (0, 1))?;
    let w = wh + wv;
    Some([(wh * h[0] + wv * v[0]) / w, (wh * h[1] + wv * v[1]) / w])
}

/// The points of a polyline moved along it to even arc length (the ends stay), as gmsh spaces
/// a transfinite curve's nodes.
fn respace(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let m = points.len().saturating_sub(1);
    let mut lengths = vec![0.0];
    for w in points.windows(2) {
        let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        lengths.push(lengths.last().copied().unwrap_or(0.0) + d);
    }
    let total = lengths.last().copied().unwrap_or(0.0);
    if m < 2 || total <= 0.0 {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(points.len());
    out.push(points[0]);
    let mut seg = 0;
    for t in 1..m {
        let target = total * t as f64 / m as f64;
        while seg + 1 < m && lengths[seg + 1] < target {
            seg += 1;
        }
        let span = lengths[seg + 1] - lengths[seg];
        let f = if span > 0.0 {
            (target - lengths[seg]) / span
        } else {
            0.0
        };
        let (a, b) = (points[seg], points[seg + 1]);
        out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
    }
    out.push(points[m]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corners::Corners;
    use crate::intervals::Assignment;
    use std::collections::BTreeMap;

    fn solve(path: &std::path::Path) -> Option<(Model, Corners, Assignment)> {
        let text = std::fs::read_to_string(path).ok()?;
        let source = crate::source::Source::new(path.display().to_string(), text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        Some((c.model?, c.corners?, c.assignment?))
    }

    /// Every `.mesh` file of the examples and the fixtures.
    fn files() -> Vec<std::path::PathBuf> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut out = Vec::new();
        let mut dirs = vec![root.join("examples"), root.join("tests/cases")];
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).expect("readable").flatten() {
                let p = e.path();
                if p.is_dir() {
                    dirs.push(p);
                } else if p.extension().is_some_and(|x| x == "mesh") {
                    out.push(p);
                }
            }
        }
        out.sort();
        out
    }

    /// Whether the centre of unit cell (i, j) is inside the loops (crossings of a ray to +i
    /// with the loops' vertical steps), computed from the lattice points alone.
    fn inside(loops: &[Vec<Lattice>], i: i64, j: i64) -> bool {
        let mut crossings = 0;
        for points in loops {
            for (k, &p) in points.iter().enumerate() {
                let q = points[(k + 1) % points.len()];
                if p.0 == q.0 && p.0 > i && p.1.min(q.1) == j && p.1 != q.1 {
                    crossings += 1;
                }
            }
        }
        crossings % 2 == 1
    }

    /// Checks one layout; returns its patches' (i, j) sizes.
    fn check(model: &Model, surface: &Surface, values: &[i64], l: &SubmapLayout, what: &str) {
        // 1. The patches tile the logical region exactly.
        let all: Vec<Lattice> = l.loop_points.iter().flatten().copied().collect();
        let (i0, i1) = (
            all.iter().map(|p| p.0).min().unwrap(),
            all.iter().map(|p| p.0).max().unwrap(),
        );
        let (j0, j1) = (
            all.iter().map(|p| p.1).min().unwrap(),
            all.iter().map(|p| p.1).max().unwrap(),
        );
        let mut cover: BTreeMap<Lattice, usize> = BTreeMap::new();
        for p in &l.patches {
            for i in p.lo.0..p.hi.0 {
                for j in p.lo.1..p.hi.1 {
                    *cover.entry((i, j)).or_default() += 1;
                }
            }
        }
        for i in i0..i1 {
            for j in j0..j1 {
                let expected = usize::from(inside(&l.loop_points, i, j));
                let got = cover.get(&(i, j)).copied().unwrap_or(0);
                assert_eq!(got, expected, "{what}: cell ({i}, {j}) covered {got} times");
            }
        }
        // 2. Opposite sides equal, pieces adding up to their sides, and continuous.
        for p in &l.patches {
            let (a, b) = p.size();
            assert!(a >= 1 && b >= 1, "{what}: {p:?}");
            let counts: Vec<i64> = p.sides.iter().map(|s| s.intervals).collect();
            assert_eq!(counts, vec![a, b, a, b], "{what}: {p:?}");
            for s in &p.sides {
                assert_eq!(
                    s.pieces.iter().map(PatchPiece::intervals).sum::<i64>(),
                    s.intervals
                );
            }
        }
        // 3. Every boundary interval in exactly one patch side, in the loop's own direction;
        //    every cut interval in exactly two, once each way.
        let mut boundary: BTreeMap<(usize, i64, i64), usize> = BTreeMap::new();
        let mut cut: BTreeMap<(usize, i64, i64), usize> = BTreeMap::new();
        for p in &l.patches {
            for piece in p.sides.iter().flat_map(|s| &s.pieces) {
                match piece {
                    PatchPiece::Boundary(b) => {
                        let step = (b.to_node - b.from_node).signum();
                        assert_eq!(step, if b.reversed { -1 } else { 1 }, "{what}: {b:?}");
                        let mut k = b.from_node;
                        while k != b.to_node {
                            *boundary
                                .entry((b.curve.0, k.min(k + step), step))
                                .or_default() += 1;
                            k += step;
                        }
                    }
                    &PatchPiece::Cut {
                        cut: c,
                        from_node,
                        to_node,
                    } => {
                        let step = (to_node - from_node).signum();
                        let mut k = from_node;
                        while k != to_node {
                            *cut.entry((c, k.min(k + step), step)).or_default() += 1;
                            k += step;
                        }
                    }
                }
            }
        }
        for lp in surface.loops() {
            for u in &lp.uses {
                let n = values[u.curve.0];
                let step = if u.reversed { -1 } else { 1 };
                for k in 0..n {
                    assert_eq!(
                        boundary.remove(&(u.curve.0, k, step)),
                        Some(1),
                        "{what}: interval {k} of `{}` not in exactly one patch",
                        model.curve(u.curve).name
                    );
                }
            }
        }
        assert!(boundary.is_empty(), "{what}: {boundary:?}");
        for (c, cu) in l.cuts.iter().enumerate() {
            assert!(cu.intervals >= 1);
            for k in 0..cu.intervals {
                assert_eq!(
                    cut.remove(&(c, k, 1)),
                    Some(1),
                    "{what}: cut {c} interval {k}"
                );
                assert_eq!(
                    cut.remove(&(c, k, -1)),
                    Some(1),
                    "{what}: cut {c} interval {k}"
                );
            }
        }
        assert!(cut.is_empty(), "{what}: {cut:?}");
        // 4. Corners name the nodes at the rectangle's corners.
        for p in &l.patches {
            for (k, c) in p.corners.iter().enumerate() {
                let first = match p.sides[k].pieces.first() {
                    Some(PatchPiece::Boundary(b)) => match c {
                        PatchNode::Boundary(CornerAt::Vertex(v)) => {
                            let (s, e) = model.curve(b.curve).ends.unwrap();
                            *v == if b.reversed { e } else { s }
                                && b.from_node == if b.reversed { values[b.curve.0] } else { 0 }
                        }
                        PatchNode::Boundary(CornerAt::Node { curve, node }) => {
                            *curve == b.curve && *node == b.from_node
                        }
                        PatchNode::Cut { .. } => false,
                    },
                    Some(&PatchPiece::Cut {
                        cut: c2, from_node, ..
                    }) => {
                        // On the cut itself, or at one of its ends (which names the node it
                        // starts or stops at: the boundary or an earlier cut).
                        let cut = &l.cuts[c2];
                        matches!(c, PatchNode::Cut { cut, node } if *cut == c2 && *node == from_node)
                            || (from_node == 0 && *c == cut.start)
                            || (from_node == cut.intervals && *c == cut.end)
                    }
                    None => false,
                };
                assert!(first, "{what}: corner {k} {c:?} of {p:?}");
            }
        }
    }

    /// Every submapped surface of every example and fixture that solves: the surfaces whose
    /// logical polygon is simple cut into rectangles that tile it, with equal opposite sides
    /// and every boundary count the solution's, and their grids do not fold.
    #[test]
    fn every_submap_cuts_into_rectangles_that_tile_it() {
        let mut laid_out = BTreeMap::new();
        let mut without = Vec::new();
        for path in files() {
            let Some((model, corners, assignment)) = solve(&path) else {
                continue;
            };
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            for (surface, layout) in crate::solution::layouts(&model, &corners) {
                if !matches!(layout.kind, LayoutKind::Submap { .. }) {
                    continue;
                }
                let what = format!("{name}: {}", surface.name);
                let values = &assignment.values;
                match submap_layout(&model, surface, layout, values) {
                    Ok(l) => {
                        check(&model, surface, values, &l, &what);
                        let g = submap_geometry(&model, surface, &l, values).expect("geometry");
                        let mut sizes = Vec::new();
                        for (p, n) in l.patches.iter().zip(&g.patches) {
                            let q = crate::corners::tfi::quality(&n.nodes, n.corners).unwrap();
                            assert_eq!(q.inverted, 0, "{what}: {p:?}");
                            assert_eq!(q.cells as i64, p.size().0 * p.size().1);
                            sizes.push(p.size());
                        }
                        laid_out.insert(what, (l.cuts.len(), sizes));
                    }
                    Err(e) => without.push(format!("{what}: {e:?}")),
                }
            }
        }
        eprintln!("{laid_out:#?}\nwithout: {without:#?}");
        // The examples and the fixtures the issue names: the heat sink, the L block's two
        // faces, the frame around a square hole.
        let cuts = |k: &str| laid_out.get(k).map(|(c, s)| (*c, s.len()));
        // One cut across each fin's root (the root's other reflex vertex is then split by it):
        // three fins on one base patch.
        assert_eq!(cuts("heat-sink: sink"), Some((3, 4)));
        assert_eq!(cuts("l-block: front"), Some((1, 2)));
        assert_eq!(cuts("l-block: back"), Some((1, 2)));
        assert_eq!(cuts("submap-square-hole: frame"), Some((4, 4)));
        assert_eq!(cuts("submap-sides-json: frame"), Some((4, 4)));
        // The U whose notch is deeper than the plate (W0403): its logical polygon crosses
        // itself, so it has no patches.
        assert_eq!(
            without,
            vec!["w0403-deep-notch: u_plate: NotSimple".to_string()]
        );
    }

    /// A `.mesh` text of a column polygon: column k spans `widths[k]` in x and `[bottom[k],
    /// top[k]]` in y (consecutive columns overlap in y), every curve hard-set to its length,
    /// and a rectangular hole one unit inside each column wide and tall enough when `holes`.
    fn columns(widths: &[i64], bottom: &[i64], top: &[i64], holes: bool) -> String {
        let mut points: Vec<(i64, i64)> = Vec::new();
        let mut x = 0;
        // Along the bottom, left to right, then the top right to left.
        for (k, &w) in widths.iter().enumerate() {
            points.push((x, bottom[k]));
            points.push((x + w, bottom[k]));
            x += w;
        }
        for k in (0..widths.len()).rev() {
            points.push((x, top[k]));
            points.push((x - widths[k], top[k]));
            x -= widths[k];
        }
        points.dedup();
        if points.first() == points.last() {
            points.pop();
        }
        let mut text = String::new();
        let loop_of = |name: &str, points: &[(i64, i64)], text: &mut String| -> String {
            let mut names = Vec::new();
            for (k, p) in points.iter().enumerate() {
                text.push_str(&format!(
                    "vertex {name}v{k} ({}, {})
",
                    p.0, p.1
                ));
            }
            for k in 0..points.len() {
                let (p, q) = (points[k], points[(k + 1) % points.len()]);
                let n = (q.0 - p.0).abs() + (q.1 - p.1).abs();
                let next = (k + 1) % points.len();
                text.push_str(&format!(
                    "curve {name}c{k} {name}v{k} -> {name}v{next} hard {n}
"
                ));
                names.push(format!("{name}c{k}"));
            }
            names.join(" ")
        };
        // Drop the vertices inside straight runs (a column as tall as the next).
        let straight = |ps: &[(i64, i64)]| -> Vec<(i64, i64)> {
            let n = ps.len();
            (0..n)
                .filter(|&k| {
                    let (a, b, c) = (ps[(k + n - 1) % n], ps[k], ps[(k + 1) % n]);
                    (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
                })
                .map(|k| ps[k])
                .collect()
        };
        let outer = loop_of("o", &straight(&points), &mut text);
        let mut hole_lines = String::new();
        if holes {
            let mut x = 0;
            for (k, &w) in widths.iter().enumerate() {
                if w >= 3 && top[k] - bottom[k] >= 3 {
                    let (x0, x1, y0, y1) = (x + 1, x + w - 1, bottom[k] + 1, top[k] - 1);
                    let ps = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
                    let names = loop_of(&format!("h{k}"), &ps, &mut text);
                    hole_lines.push_str(&format!("    hole {names}\n"));
                }
                x += w;
            }
        }
        text.push_str(&format!(
            "surface p submap {{\n    loop {outer}\n{hole_lines}}}\n"
        ));
        text
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Random column polygons, with and without holes, counts equal to their lengths: the
        /// layout exists, its patches tile the region with equal opposite sides and every
        /// boundary interval once, and every patch's grid is exact rectangles (minSJ 1).
        #[test]
        fn random_column_polygons_tile_exactly(
            shape in proptest::collection::vec((1i64..5, 0i64..4, 1i64..8), 1..7),
            holes in proptest::bool::ANY,
        ) {
            let widths: Vec<i64> = shape.iter().map(|s| s.0).collect();
            let bottom: Vec<i64> = shape.iter().map(|s| s.1).collect();
            let mut top: Vec<i64> = shape.iter().map(|s| s.1 + s.2).collect();
            // Consecutive columns overlap in y by at least one.
            for k in 1..top.len() {
                top[k] = top[k].max(bottom[k - 1] + 1);
                top[k - 1] = top[k - 1].max(bottom[k] + 1);
            }
            let text = columns(&widths, &bottom, &top, holes);
            let source = crate::source::Source::new("p.mesh", text.clone());
            let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
            let (m, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
            let (s, l) = crate::solution::layouts(&m, &corners).next().unwrap();
            let layout = submap_layout(&m, s, l, &a.values)
                .unwrap_or_else(|e| panic!("{e:?}\n{text}"));
            check(&m, s, &a.values, &layout, &text);
            let g = submap_geometry(&m, s, &layout, &a.values).expect("geometry");
            for n in &g.patches {
                let q = crate::corners::tfi::quality(&n.nodes, n.corners).unwrap();
                proptest::prop_assert!((q.min_scaled_jacobian - 1.0).abs() < 1e-9, "{q:?}\n{text}");
            }
        }
    }

    #[test]
    fn a_hole_the_fit_puts_on_the_boundary_moves_one_step_in() {
        // The hole's left side is 0.4 from the plate's: the affine fit rounds it onto the
        // plate's left side (i = 0), which would pinch the region; one step right it is free.
        let text = "vertex a (0, 0)\nvertex b (6, 0)\nvertex c (6, 4)\nvertex d (0, 4)\n\
                    vertex p (0.4, 1.5)\nvertex q (1.4, 1.5)\nvertex r (1.4, 2.5)\nvertex s (0.4, 2.5)\n\
                    curve s1 a -> b hard 6\ncurve s2 b -> c hard 4\ncurve s3 c -> d hard 6\n\
                    curve s4 d -> a hard 4\ncurve h1 p -> q hard 1\ncurve h2 q -> r hard 1\n\
                    curve h3 r -> s hard 1\ncurve h4 s -> p hard 1\n\
                    surface p submap { loop s1 s2 s3 s4 hole h1 h2 h3 h4 }\n";
        let source = crate::source::Source::new("p.mesh", text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let (m, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
        let (s, l) = crate::solution::layouts(&m, &corners).next().unwrap();
        let layout = submap_layout(&m, s, l, &a.values).unwrap();
        check(&m, s, &a.values, &layout, "moved hole");
        let hole_i = layout.loop_points[1].iter().map(|p| p.0).min();
        assert_eq!(hole_i, Some(1));
    }

    #[test]
    fn respacing_moves_nodes_to_even_arc_length_and_keeps_the_ends() {
        let even = respace(&[[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]]);
        assert_eq!(even, vec![[0.0, 0.0], [2.0, 0.0], [3.0, 1.0]]);
        let bent = respace(&[[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 3.0]]);
        let near = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).abs() + (p[1] - q[1]).abs() < 1e-12;
        assert!(near(bent[1], [1.0, 1.0 / 3.0]), "{bent:?}");
        assert!(near(bent[2], [1.0, 5.0 / 3.0]), "{bent:?}");
    }

    #[test]
    fn a_slit_or_an_open_loop_has_no_layout() {
        let text = "vertex a (0, 0)\nvertex b (4, 0)\nvertex c (4, 4)\nvertex d (0, 4)\n\
                    curve s a -> b\ncurve t b -> c\ncurve u c -> d\ncurve v d -> a\n\
                    surface p submap { loop s t u v }\n";
        let source = crate::source::Source::new("p.mesh", text);
        let c = crate::compile(&source, &crate::Options::default(), crate::Stage::Intervals);
        let (m, corners, a) = (c.model.unwrap(), c.corners.unwrap(), c.assignment.unwrap());
        let (s, l) = crate::solution::layouts(&m, &corners).next().unwrap();
        // A square: one patch, no cut.
        let layout = submap_layout(&m, s, l, &a.values).unwrap();
        assert_eq!((layout.cuts.len(), layout.patches.len()), (0, 1));
        assert_eq!(layout.patches[0].size(), (a.values[0], a.values[1]));
        // Counts whose loop does not close.
        let mut values = a.values.clone();
        values[0] += 1;
        assert_eq!(submap_layout(&m, s, l, &values), Err(NoLayout::Open));
        values[0] = 0;
        assert_eq!(submap_layout(&m, s, l, &values), Err(NoLayout::Degenerate));
    }
}
