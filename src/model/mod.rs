//! The resolved model: names bound, loops closed and oriented, geometry measured.
//!
//! In: an [`Ast`](crate::syntax::ast::Ast) and its source. Out: a [`Model`] (or diagnostics saying
//! why none exists). Every item keeps the spans of what the user wrote, so corner picking and
//! interval assignment can point at the text that caused a problem. Index types ([`VertexId`],
//! [`CurveId`], ...) index the model's vectors; nothing here is global.

mod curves;
pub mod fixes;
pub mod geometry;
mod loops;
mod names;
pub mod resolve;
pub mod shell;
#[cfg(test)]
mod tests;
mod topology;

use crate::name::Name;
use crate::source::Span;
use crate::syntax::ast::{Relation, Scheme};

pub use resolve::resolve;

macro_rules! id {
    ($name:ident) => {
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub usize);
    };
}
id!(VertexId);
id!(CurveId);
id!(SurfaceId);
id!(VolumeId);

/// The largest interval count meshc accepts for one curve (goals, hard counts and bounds).
pub const MAX_INTERVALS: u32 = 1_000_000;

#[derive(Debug, Clone)]
pub struct Model {
    pub vertices: Vec<Vertex>,
    pub curves: Vec<Curve>,
    pub surfaces: Vec<Surface>,
    pub volumes: Vec<Volume>,
    pub constraints: Vec<UserConstraint>,
    /// Vertices are nodes, curves with geometry are edges (weights are the ids).
    pub topology: petgraph::graph::UnGraph<VertexId, CurveId>,
    /// Groups of curves whose interval counts are coupled (through a surface, a volume or a
    /// `constrain`); each can be solved, and explained, on its own. Sorted by first curve.
    pub components: Vec<Component>,
    /// The size used for curves with no goal of their own: `default size`, or the automatic size.
    pub size: f64,
    /// True when `size` was computed (no `default size` given).
    pub size_is_automatic: bool,
}

#[derive(Debug, Clone)]
pub struct Vertex {
    pub name: Name,
    pub name_span: Span,
    pub span: Span,
    /// 2D vertices have z = 0.
    pub position: [f64; 3],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Firmness {
    /// `hard N`: exactly N intervals.
    Hard,
    /// A goal that may move (`soft`, `size`, `default size` or the automatic size).
    Soft,
    /// No geometry and no goal: obeys constraints, adds nothing to the objective.
    Free,
}

impl Firmness {
    pub fn as_str(self) -> &'static str {
        match self {
            Firmness::Hard => "hard",
            Firmness::Soft => "soft",
            Firmness::Free => "free",
        }
    }
}

/// Where the attributes of a curve were written, for explanations.
#[derive(Debug, Clone)]
pub struct AttrSpans {
    pub hard: Option<Span>,
    pub soft: Option<Span>,
    pub size: Option<Span>,
    pub even: Option<Span>,
    pub min: Option<Span>,
    pub max: Option<Span>,
    /// The number of `hard N` (what setting another count replaces).
    pub hard_value: Option<Span>,
    /// Where deleting `even`, `min` and `max` (in that order) starts: at the end of the token
    /// before the attribute, so deleting `even` from `curve c a -> b even` removes ` even`;
    /// [`AttrSpans::NO_REMOVAL`] when not known. See [`AttrSpans::removal`]. Three offsets
    /// inline, not a list of every attribute's removal span: only these three are ever
    /// deleted, and the list was an allocation of its own on every curve.
    pub removal_starts: [u32; 3],
}

impl Default for AttrSpans {
    fn default() -> Self {
        AttrSpans {
            hard: None,
            soft: None,
            size: None,
            even: None,
            min: None,
            max: None,
            hard_value: None,
            removal_starts: [AttrSpans::NO_REMOVAL; 3],
        }
    }
}

impl AttrSpans {
    /// A removal start that is not known (no span starts there: see [`Span`]).
    pub const NO_REMOVAL: u32 = u32::MAX;

    /// What deleting the attribute written at `attr` (the `even`, `min` or `max` of this
    /// curve) removes: the attribute with the blanks before it; `attr` itself when unknown.
    pub fn removal(&self, attr: Span) -> Span {
        [self.even, self.min, self.max]
            .into_iter()
            .zip(self.removal_starts)
            .find_map(|(kept, start)| {
                let start = (start != AttrSpans::NO_REMOVAL).then_some(start as usize)?;
                (kept?.end() == attr.end() && start <= attr.start())
                    .then(|| Span::new(start, attr.end()))
            })
            .unwrap_or(attr)
    }
}

#[derive(Debug, Clone)]
pub struct Curve {
    pub name: Name,
    pub name_span: Span,
    pub span: Span,
    /// `(from, to)`; `None` for a curve without geometry.
    pub ends: Option<(VertexId, VertexId)>,
    pub geometry: Option<geometry::Geometry>,
    pub firmness: Firmness,
    /// The interval goal: the hard count for hard curves, `None` for free ones. Always > 0.
    pub goal: Option<f64>,
    /// `Some(n)` for `hard n`.
    pub hard: Option<u32>,
    pub even: bool,
    /// Lower bound on intervals (default 1; `min 0` allowed).
    pub min: u32,
    /// Upper bound, if any.
    pub max: Option<u32>,
    pub attrs: AttrSpans,
    /// Inserted by meshc (a cutting curve of a hexable volume), not written by the user.
    pub generated: bool,
}

impl Curve {
    pub fn is_closed(&self) -> bool {
        matches!(self.ends, Some((a, b)) if a == b)
    }
}

/// A curve as one loop walks it.
#[derive(Debug, Clone)]
pub struct CurveUse {
    pub curve: CurveId,
    /// True when the loop walks the curve from its `to` end to its `from` end.
    pub reversed: bool,
    /// The curve's name in the `loop`/`hole` statement (`-name` included).
    pub span: Span,
    /// The vertex where this use starts, in the loop's walking order.
    pub start: VertexId,
    /// Interior angle at `start` (radians, in (0, 2π)), between the previous use and this one,
    /// measured on the surface's side; `angle` statements override it.
    pub angle: f64,
    /// The `angle` statement that set `angle`, if any.
    pub angle_span: Option<Span>,
    /// Signed turning of the tangent along this use, in radians, about the surface normal
    /// (positive = left turn); 0 for a line.
    pub turning: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopKind {
    Outer,
    Hole,
}

/// A closed boundary loop, oriented by meshc: outer loops counter-clockwise about the surface
/// normal, holes clockwise (the surface is always on the left).
#[derive(Debug, Clone)]
pub struct Loop {
    pub kind: LoopKind,
    pub uses: Vec<CurveUse>,
    /// The whole `loop`/`hole` statement.
    pub span: Span,
}

#[derive(Debug, Clone)]
pub struct Pin {
    pub vertex: VertexId,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub struct Surface {
    pub name: Name,
    pub name_span: Span,
    pub span: Span,
    /// As written, or from `default scheme`, or `auto`.
    pub scheme: Scheme,
    /// Where the scheme was written (the surface's own keyword or the `default scheme` line).
    pub scheme_span: Option<Span>,
    pub outer: Loop,
    pub holes: Vec<Loop>,
    /// `corners` pins, in the order written.
    pub pins: Vec<Pin>,
    /// Each `corners` item as deleting it removes it (its whole line when it has one).
    pub corners_items: Vec<Span>,
    /// Unit Newell normal of the outer loop (+z for 2D models).
    pub normal: [f64; 3],
    /// False when the loop's vertices leave its plane (angles are then estimates unless every
    /// vertex has an `angle`).
    pub planar: bool,
    /// Volumes that list this surface.
    pub volumes: Vec<VolumeId>,
}

impl Surface {
    /// Outer loop first, then holes.
    pub fn loops(&self) -> impl Iterator<Item = &Loop> {
        std::iter::once(&self.outer).chain(self.holes.iter())
    }
}

#[derive(Debug, Clone)]
pub struct Volume {
    pub name: Name,
    pub name_span: Span,
    pub span: Span,
    /// Span of `hexable`, if given.
    pub hexable: Option<Span>,
    /// What deleting `hexable` removes (with the blanks before it).
    pub hexable_removal: Option<Span>,
    pub surfaces: Vec<SurfaceId>,
}

/// `Σ coefficient·curve  relation  constant`; for [`Relation::Even`], `Σ − constant` is even.
#[derive(Debug, Clone)]
pub struct UserConstraint {
    /// Like terms merged, zero coefficients dropped, sorted by curve.
    pub terms: Vec<(i64, CurveId)>,
    pub relation: Relation,
    pub constant: i64,
    pub span: Span,
    /// What deleting the `constrain` statement removes (its whole line when it has one).
    pub removal: Span,
}

#[derive(Debug, Clone, Default)]
pub struct Component {
    pub curves: Vec<CurveId>,
    pub surfaces: Vec<SurfaceId>,
}

impl Model {
    pub fn curve(&self, id: CurveId) -> &Curve {
        &self.curves[id.0]
    }
    pub fn vertex(&self, id: VertexId) -> &Vertex {
        &self.vertices[id.0]
    }
    pub fn surface(&self, id: SurfaceId) -> &Surface {
        &self.surfaces[id.0]
    }
    pub fn curve_named(&self, name: &str) -> Option<CurveId> {
        self.curves.iter().position(|c| c.name == name).map(CurveId)
    }
    pub fn vertex_named(&self, name: &str) -> Option<VertexId> {
        self.vertices
            .iter()
            .position(|v| v.name == name)
            .map(VertexId)
    }
    pub fn surface_named(&self, name: &str) -> Option<SurfaceId> {
        self.surfaces
            .iter()
            .position(|s| s.name == name)
            .map(SurfaceId)
    }
}
