//! The syntax tree of one `.mesh` file, exactly as written.
//!
//! In: nothing (these are plain data types built by `syntax::parse`). Out: [`Ast`], consumed by
//! `model::resolve`. Every node carries the byte [`Span`] of its text so that any later stage can
//! point at it. No name is resolved and no value is range-checked here, beyond what parsing a
//! number needs: the model stage does that and reports it.

use crate::name::Name;
use crate::source::Span;

#[derive(Debug, Clone, PartialEq)]
pub struct Ast {
    pub statements: Vec<Statement>,
}

/// A name as written, with its span.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ident {
    /// Inline up to 14 bytes: names in generated files cost no allocation.
    pub name: Name,
    pub span: Span,
}

/// A numeric literal. `value` is finite (out-of-range literals are rejected by the parser).
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    pub value: f64,
    /// The literal as written, for messages (`1.5e-3`).
    pub text: Name,
    pub span: Span,
}

impl Number {
    /// The value as an integer, if the literal is one (`3`, `-3`, `4.0` is not).
    pub fn as_integer(&self) -> Option<i64> {
        let t = self.text.trim_start_matches('+');
        t.parse::<i64>().ok()
    }
}

/// A coordinate tuple `(x, y)` or `(x, y, z)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub coords: Vec<Number>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scheme {
    Map,
    Submap,
    Triangle,
    Pave,
    Auto,
}

impl Scheme {
    pub fn as_str(self) -> &'static str {
        match self {
            Scheme::Map => "map",
            Scheme::Submap => "submap",
            Scheme::Triangle => "triangle",
            Scheme::Pave => "pave",
            Scheme::Auto => "auto",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Statement {
    DefaultSize {
        size: Number,
        span: Span,
    },
    DefaultScheme {
        scheme: Scheme,
        scheme_span: Span,
        span: Span,
    },
    // Not boxed on purpose: the statement list is one large allocation that goes back to the
    // system when the tree is dropped, while 200,000 boxes would stay in the parser threads'
    // malloc arenas (measured: 238 MB against 266 MB peak RSS on 100,000 curves).
    Vertex(VertexDecl),
    Curve(CurveDecl),
    Surface(SurfaceDecl),
    Volume(VolumeDecl),
    Constrain(ConstrainDecl),
}

impl Statement {
    pub fn span(&self) -> Span {
        match self {
            Statement::DefaultSize { span, .. } | Statement::DefaultScheme { span, .. } => *span,
            Statement::Vertex(v) => v.span,
            Statement::Curve(c) => c.span,
            Statement::Surface(s) => s.span,
            Statement::Volume(v) => v.span,
            Statement::Constrain(c) => c.span,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct VertexDecl {
    pub name: Ident,
    pub position: Point,
    pub span: Span,
}

/// `cw` or `ccw`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    Ccw,
    Cw,
}

/// The shape after `from -> to`. Anything but a line is boxed: the statement list is sized by
/// its largest statement, and an inline arc made every statement of a large (mostly straight)
/// model 72 bytes longer.
#[derive(Debug, Clone, PartialEq)]
pub enum CurveShape {
    /// `a -> b` with no shape keyword: a straight line.
    Line,
    /// `arc center (..) [ccw|cw] [normal (..)]`.
    Arc(Box<RoundShape>),
    /// `circle center (..) [cw] [normal (..)]`.
    Circle(Box<RoundShape>),
    /// `via (..) (..)`: a polyline through the given interior points.
    Via(Box<ViaShape>),
}

/// What an `arc` or a `circle` says.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundShape {
    pub center: Point,
    pub sense: Option<(Sense, Span)>,
    pub normal: Option<Point>,
    /// From the keyword to the end of the shape.
    pub span: Span,
}

/// What a `via` says.
#[derive(Debug, Clone, PartialEq)]
pub struct ViaShape {
    pub points: Vec<Point>,
    /// From the keyword to the end of the shape.
    pub span: Span,
}

impl CurveShape {
    /// The shape as written, keyword included; `None` for a line (nothing is written).
    pub fn span(&self) -> Option<Span> {
        match self {
            CurveShape::Line => None,
            CurveShape::Arc(round) | CurveShape::Circle(round) => Some(round.span),
            CurveShape::Via(via) => Some(via.span),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum CurveAttrKind {
    Soft(Number),
    Hard(Number),
    Size(Number),
    Even,
    Min(Number),
    Max(Number),
}

#[derive(Debug, Clone, PartialEq)]
pub struct CurveAttr {
    pub kind: CurveAttrKind,
    /// The whole attribute, keyword included (`hard 2`).
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CurveDecl {
    pub name: Ident,
    /// `from -> to`; `None` for a curve with no geometry (only usable in constraints).
    pub ends: Option<(Ident, Ident)>,
    /// Meaningful only when `ends` is present.
    pub shape: CurveShape,
    pub attrs: Vec<CurveAttr>,
    pub span: Span,
}

/// A curve named in a loop or hole, possibly forced backwards with `-name`.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveRef {
    pub name: Ident,
    pub reversed: bool,
    /// Includes the `-` when present.
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceItem {
    Loop {
        curves: Vec<CurveRef>,
        span: Span,
    },
    Hole {
        curves: Vec<CurveRef>,
        span: Span,
    },
    Corners {
        vertices: Vec<Ident>,
        span: Span,
    },
    Angle {
        vertex: Ident,
        degrees: Number,
        span: Span,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceDecl {
    pub name: Ident,
    pub scheme: Option<(Scheme, Span)>,
    pub items: Vec<SurfaceItem>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct VolumeDecl {
    pub name: Ident,
    /// Span of the `hexable` keyword, if present.
    pub hexable: Option<Span>,
    pub surfaces: Vec<Ident>,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    Eq,
    Le,
    Ge,
    /// `... even`: the left side must be even; the right side is empty.
    Even,
}

/// `3 top`, `top`, `- 2 left` or a constant `4`.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Integer coefficient, sign included (`1` when none is written; the parser rejects
    /// fractional or overflowing coefficients with E0108).
    pub coefficient: i64,
    /// `None` for a constant term.
    pub curve: Option<Ident>,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainDecl {
    pub lhs: Vec<Term>,
    pub relation: Relation,
    pub relation_span: Span,
    pub rhs: Vec<Term>,
    pub span: Span,
}
