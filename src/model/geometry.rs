//! Curve geometry: shapes, lengths, tangents, turning; loop angles and surface normals.
//!
//! In: coordinates from the AST. Out: [`Geometry`] for each curve and the per-use angles and
//! turning stored in [`crate::model::CurveUse`]. All angles are radians here; the language's
//! degrees are converted at the boundary.

pub type Vec3 = [f64; 3];

#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Line,
    /// A circular arc (a full circle when `sweep` is 2π): it starts at the curve's start and
    /// turns by `sweep` (> 0) counter-clockwise about the unit `axis`.
    Arc {
        center: Vec3,
        axis: Vec3,
        radius: f64,
        sweep: f64,
    },
    /// A polyline through `points` (both ends included).
    Polyline {
        points: Vec<Vec3>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    pub shape: Shape,
    pub start: Vec3,
    pub end: Vec3,
    pub length: f64,
    /// Unit tangents in the curve's own direction.
    pub start_tangent: Vec3,
    pub end_tangent: Vec3,
}
