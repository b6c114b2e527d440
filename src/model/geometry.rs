//! Curve geometry: shapes, lengths, tangents, turning; loop angles and surface normals.
//!
//! In: coordinates from the AST. Out: [`Geometry`] for each curve and the per-use angles and
//! turning stored in [`crate::model::CurveUse`]. All angles are radians here; the language's
//! degrees are converted at the boundary.
//!
//! Everything here is plain math on [`Vec3`]s: the constructors return a [`GeometryError`] that
//! the resolver turns into a diagnostic with the user's spans.
//!
//! Conventions:
//! - An arc or circle turns counter-clockwise about its unit `axis` (right-hand rule).
//! - An arc whose start, end and centre share one z value lies in a plane z = const and turns
//!   about +z unless `normal` says otherwise; any other arc (or circle) needs `normal`
//!   ([`GeometryError::NeedsNormal`]). Points written in 2D have z = 0 (a model is 2D or 3D
//!   throughout; the resolver reports a mix, E0306).
//! - Turning and angles are measured about a surface normal `n`, positive to the left
//!   (counter-clockwise seen from the tip of `n`).

use crate::syntax::ast::Sense;
use std::f64::consts::{PI, TAU};

pub type Vec3 = [f64; 3];

/// Relative tolerance for "the two ends are equally far from the centre".
pub const RADIUS_TOLERANCE: f64 = 1e-6;
/// How close to half a turn an arc may be before its way round is ambiguous (radians).
pub const HALF_TURN_TOLERANCE: f64 = 1e-9;
/// Arcs are sampled with at least this many points per full turn (normals, planarity, extent).
const SAMPLES_PER_TURN: f64 = 64.0;

#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Line,
    /// A circular arc (a full circle when `sweep` is 2π). Boxed: every curve's geometry is
    /// sized by its largest shape, and an inline arc made each of a large (mostly straight)
    /// model's curves 48 bytes longer.
    Arc(Box<ArcShape>),
    /// A polyline through `points` (both ends included). Boxed for the same reason as an
    /// arc: a line's shape is then 16 bytes, not 24.
    Polyline {
        points: Box<Vec<Vec3>>,
    },
}

/// A circular arc: it starts at the curve's start and turns by `sweep` (> 0)
/// counter-clockwise about the unit `axis`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcShape {
    pub center: Vec3,
    pub axis: Vec3,
    pub radius: f64,
    pub sweep: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    pub shape: Shape,
    pub start: Vec3,
    pub end: Vec3,
    pub length: f64,
    // The unit tangents are not stored: [`Geometry::start_tangent`] and
    // [`Geometry::end_tangent`] compute them from the shape exactly as the constructors did
    // (48 bytes less on every curve of the model).
}

/// Why a curve has no usable geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum GeometryError {
    /// Start and end coincide (a line or an arc), or the whole polyline has no length.
    ZeroLength,
    /// Coordinates so large that distances overflow.
    TooLarge,
    /// A circle (or arc) whose vertex sits on its centre.
    ZeroRadius,
    /// The arc's ends are at different distances from the centre.
    RadiiDiffer { start: f64, end: f64 },
    /// Exactly half a turn with neither `ccw` nor `cw`.
    HalfTurn,
    /// The arc's points do not lie in a plane z = const and no `normal` was given.
    NeedsNormal,
    /// `normal (0, 0, 0)`.
    ZeroNormal,
    /// The given normal is not perpendicular to the arc's radii.
    NormalNotPerpendicular,
    /// Polyline points `index` and `index + 1` coincide (0 = the start vertex).
    RepeatedPoint { index: usize },
    /// The polyline turns straight back at point `index` (0 = the start vertex).
    DoublesBack { index: usize },
}

// --- small vector helpers (three-component arrays keep the model types plain data) ---

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}
/// `p` rotated by `angle` about the unit `axis` through `center` (Rodrigues' formula).
pub fn rotate(p: Vec3, center: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let v = sub(p, center);
    let (s, c) = angle.sin_cos();
    let r = add(
        add(scale(v, c), scale(cross(axis, v), s)),
        scale(axis, dot(axis, v) * (1.0 - c)),
    );
    add(center, r)
}

pub fn distance(a: Vec3, b: Vec3) -> f64 {
    norm(sub(a, b))
}
/// `a` scaled by the inverse of its norm, unchecked (what [`normalize`] returns when it
/// returns a vector).
fn unit(a: Vec3) -> Vec3 {
    scale(a, 1.0 / norm(a))
}

/// The unit tangent of `arc` at `point` on it, in its direction of turning: the radius at
/// `point` turned a quarter about the axis, over its own length.
fn arc_tangent(arc: &ArcShape, point: Vec3) -> Vec3 {
    let u = sub(point, arc.center);
    scale(cross(arc.axis, u), 1.0 / norm(u))
}

/// `a / |a|`, or `None` for a zero (or non-finite) vector.
pub fn normalize(a: Vec3) -> Option<Vec3> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| scale(a, 1.0 / n))
}
/// The component of `a` perpendicular to the unit vector `n`.
pub fn project(a: Vec3, n: Vec3) -> Vec3 {
    sub(a, scale(n, dot(a, n)))
}

/// Signed angle from `a` to `b` about the unit vector `n`, in (−π, π], after projecting both
/// onto the plane perpendicular to `n`.
pub fn signed_angle(a: Vec3, b: Vec3, n: Vec3) -> f64 {
    let (a, b) = (project(a, n), project(b, n));
    dot(n, cross(a, b)).atan2(dot(a, b))
}

/// Interior angle at a loop vertex, on the left of the walking direction: π minus the signed
/// turn from the incoming tangent to the outgoing one, in [0, 2π). `None` at a cusp (the loop
/// turns straight back, so which side is inside is undefined) or when a tangent is parallel
/// to `n`.
pub fn interior_angle(incoming: Vec3, outgoing: Vec3, n: Vec3) -> Option<f64> {
    let a = normalize(project(incoming, n))?;
    let b = normalize(project(outgoing, n))?;
    let turn = signed_angle(a, b, n);
    if PI - turn.abs() < 1e-9 {
        return None;
    }
    Some(PI - turn)
}

/// Twice the area vector of a closed polygon (Newell's method, about the centroid for accuracy).
/// Its direction is the polygon's normal by the right-hand rule.
pub fn newell(points: &[Vec3]) -> Vec3 {
    if points.len() < 3 {
        return [0.0; 3];
    }
    let n = points.len() as f64;
    let c = points
        .iter()
        .fold([0.0; 3], |acc, p| add(acc, scale(*p, 1.0 / n)));
    let mut sum = [0.0; 3];
    for (i, p) in points.iter().enumerate() {
        let q = points[(i + 1) % points.len()];
        sum = add(sum, cross(sub(*p, c), sub(q, c)));
    }
    sum
}

/// Newell's sum over a closed polygon given one point at a time (no allocation): twice the
/// area vector, about the first point for accuracy, plus the polygon's bounds.
#[derive(Debug, Clone, Copy)]
pub struct NewellSum {
    first: Option<Vec3>,
    prev: Vec3,
    sum: Vec3,
    pub bounds: Bounds,
}

impl Default for NewellSum {
    fn default() -> Self {
        NewellSum {
            first: None,
            prev: [0.0; 3],
            sum: [0.0; 3],
            bounds: Bounds::empty(),
        }
    }
}

impl NewellSum {
    pub fn add(&mut self, p: Vec3) {
        self.bounds.include(p);
        match self.first {
            None => self.first = Some(p),
            Some(o) => self.sum = add(self.sum, cross(sub(self.prev, o), sub(p, o))),
        }
        self.prev = p;
    }
    /// The area vector (×2) of the polygon closed back to its first point.
    pub fn area(&self) -> Vec3 {
        // The closing edge (prev → first) contributes (prev − o) × (o − o) = 0.
        self.sum
    }
}

/// An axis-aligned bounding box, for the model's extent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: Vec3,
    pub max: Vec3,
}

impl Bounds {
    pub fn empty() -> Bounds {
        Bounds {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
        }
    }
    pub fn include(&mut self, p: Vec3) {
        for (i, x) in p.into_iter().enumerate() {
            self.min[i] = self.min[i].min(x);
            self.max[i] = self.max[i].max(x);
        }
    }
    pub fn is_empty(&self) -> bool {
        self.min[0] > self.max[0]
    }
    /// Length of the diagonal (0 when empty or a single point).
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            distance(self.max, self.min)
        }
    }
}

/// The plane normal for an arc or circle: the given `normal` (checked to be perpendicular to
/// the radii), or +z when all the points share one z value.
fn arc_plane(radii: &[Vec3], normal: Option<Vec3>, scale: f64) -> Result<Vec3, GeometryError> {
    match normal {
        Some(given) => {
            let n = normalize(given).ok_or(GeometryError::ZeroNormal)?;
            for r in radii {
                if dot(n, *r).abs() > RADIUS_TOLERANCE * norm(*r) {
                    return Err(GeometryError::NormalNotPerpendicular);
                }
            }
            Ok(n)
        }
        None => {
            // Relative to the coordinates' size, so a plane z = 1000 is still a plane.
            if radii.iter().all(|r| r[2].abs() <= 1e-9 * scale) {
                Ok([0.0, 0.0, 1.0])
            } else {
                Err(GeometryError::NeedsNormal)
            }
        }
    }
}

impl Geometry {
    /// The point at `fraction` of the curve's length (0 at `start`, 1 at `end`): where a mesh
    /// node `k` of `n` evenly spaced ones sits for `fraction = k / n`, as gmsh spaces a
    /// transfinite curve's nodes.
    pub fn point_at(&self, fraction: f64) -> Vec3 {
        match &self.shape {
            Shape::Line => add(self.start, scale(sub(self.end, self.start), fraction)),
            Shape::Arc(arc) => {
                let (center, axis, sweep) = (arc.center, arc.axis, arc.sweep);
                rotate(self.start, center, axis, sweep * fraction)
            }
            Shape::Polyline { points } => {
                let mut left = self.length * fraction;
                for w in points.windows(2) {
                    let l = distance(w[0], w[1]);
                    if left <= l {
                        return add(w[0], scale(sub(w[1], w[0]), left / l));
                    }
                    left -= l;
                }
                self.end
            }
        }
    }

    /// A straight line.
    pub fn line(start: Vec3, end: Vec3) -> Result<Geometry, GeometryError> {
        let d = sub(end, start);
        if !norm(d).is_finite() {
            return Err(GeometryError::TooLarge);
        }
        normalize(d).ok_or(GeometryError::ZeroLength)?;
        Ok(Geometry {
            shape: Shape::Line,
            start,
            end,
            length: norm(d),
        })
    }

    /// An arc about `center` from `start` to `end`: the shorter way unless `sense` is given
    /// (counter-clockwise or clockwise about the plane normal).
    pub fn arc(
        start: Vec3,
        end: Vec3,
        center: Vec3,
        sense: Option<Sense>,
        normal: Option<Vec3>,
    ) -> Result<Geometry, GeometryError> {
        let (u, v) = (sub(start, center), sub(end, center));
        let (r1, r2) = (norm(u), norm(v));
        if !(r1.is_finite() && r2.is_finite() && norm(center).is_finite()) {
            return Err(GeometryError::TooLarge);
        }
        if r1 == 0.0 || r2 == 0.0 {
            return Err(GeometryError::ZeroRadius);
        }
        if (r1 - r2).abs() > RADIUS_TOLERANCE * r1.max(r2) {
            return Err(GeometryError::RadiiDiffer { start: r1, end: r2 });
        }
        if distance(start, end) <= 1e-12 * r1 {
            return Err(GeometryError::ZeroLength);
        }
        let n = arc_plane(&[u, v], normal, r1.max(norm(center)))?;
        let theta = signed_angle(u, v, n);
        let half_turn = PI - theta.abs() < HALF_TURN_TOLERANCE;
        let (axis, sweep) = match sense {
            None if half_turn => return Err(GeometryError::HalfTurn),
            None if theta > 0.0 => (n, theta),
            None => (scale(n, -1.0), -theta),
            Some(Sense::Ccw) => (n, if theta > 0.0 { theta } else { theta + TAU }),
            Some(Sense::Cw) => {
                let t = -theta;
                (scale(n, -1.0), if t > 0.0 { t } else { t + TAU })
            }
        };
        let radius = 0.5 * (r1 + r2);
        Ok(Geometry {
            shape: Shape::Arc(Box::new(ArcShape {
                center,
                axis,
                radius,
                sweep,
            })),
            start,
            end,
            length: radius * sweep,
        })
    }

    /// A full circle through `point`, counter-clockwise about the plane normal unless `cw`.
    pub fn circle(
        point: Vec3,
        center: Vec3,
        sense: Option<Sense>,
        normal: Option<Vec3>,
    ) -> Result<Geometry, GeometryError> {
        let u = sub(point, center);
        let r = norm(u);
        if !(r.is_finite() && norm(center).is_finite()) {
            return Err(GeometryError::TooLarge);
        }
        if r == 0.0 {
            return Err(GeometryError::ZeroRadius);
        }
        let n = arc_plane(&[u], normal, r.max(norm(center)))?;
        let axis = match sense {
            Some(Sense::Cw) => scale(n, -1.0),
            _ => n,
        };
        Ok(Geometry {
            shape: Shape::Arc(Box::new(ArcShape {
                center,
                axis,
                radius: r,
                sweep: TAU,
            })),
            start: point,
            end: point,
            length: r * TAU,
        })
    }

    /// A polyline through `points` (both ends included, at least two points).
    pub fn polyline(points: Vec<Vec3>) -> Result<Geometry, GeometryError> {
        if points.len() < 2 {
            return Err(GeometryError::ZeroLength);
        }
        let extent = points
            .iter()
            .flat_map(|p| p.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let mut dirs = Vec::with_capacity(points.len() - 1);
        let mut length = 0.0;
        for (index, w) in points.windows(2).enumerate() {
            let d = sub(w[1], w[0]);
            let l = norm(d);
            if !l.is_finite() {
                return Err(GeometryError::TooLarge);
            }
            if l <= f64::EPSILON * extent || l == 0.0 {
                return Err(GeometryError::RepeatedPoint { index });
            }
            length += l;
            dirs.push(scale(d, 1.0 / l));
        }
        for (i, w) in dirs.windows(2).enumerate() {
            if dot(w[0], w[1]) < 0.0 && norm(cross(w[0], w[1])) <= 1e-12 {
                return Err(GeometryError::DoublesBack { index: i + 1 });
            }
        }
        Ok(Geometry {
            start: points[0],
            end: points[points.len() - 1],
            shape: Shape::Polyline {
                points: Box::new(points),
            },
            length,
        })
    }

    /// The unit tangent at the start, in the curve's own direction: computed as the
    /// constructor computed it when it checked the shape, so always the same value.
    pub fn start_tangent(&self) -> Vec3 {
        match &self.shape {
            Shape::Line => unit(sub(self.end, self.start)),
            Shape::Arc(arc) => arc_tangent(arc, self.start),
            Shape::Polyline { points } => unit(sub(points[1], points[0])),
        }
    }

    /// The unit tangent at the end, in the curve's own direction (see
    /// [`Geometry::start_tangent`]).
    pub fn end_tangent(&self) -> Vec3 {
        match &self.shape {
            Shape::Line => unit(sub(self.end, self.start)),
            Shape::Arc(arc) => arc_tangent(arc, self.end),
            Shape::Polyline { points } => {
                let n = points.len();
                unit(sub(points[n - 1], points[n - 2]))
            }
        }
    }

    /// Start and end unit tangents in the walking direction.
    pub fn tangents(&self, reversed: bool) -> (Vec3, Vec3) {
        let (start, end) = (self.start_tangent(), self.end_tangent());
        if reversed {
            (scale(end, -1.0), scale(start, -1.0))
        } else {
            (start, end)
        }
    }

    /// The point at angle `t` along an arc (0 = start).
    fn arc_point(&self, center: Vec3, axis: Vec3, t: f64) -> Vec3 {
        let u = sub(self.start, center);
        let w = cross(axis, u);
        add(center, add(scale(u, t.cos()), scale(w, t.sin())))
    }

    /// Points along the curve in the walking direction, from its start (included) to its end
    /// (excluded): consecutive curves of a loop then list each vertex once.
    pub fn samples(&self, reversed: bool) -> Vec<Vec3> {
        let mut pts = Vec::new();
        self.for_each_sample(reversed, |p| pts.push(p));
        pts
    }

    /// [`Geometry::samples`] without the allocation.
    pub fn for_each_sample(&self, reversed: bool, mut f: impl FnMut(Vec3)) {
        match &self.shape {
            Shape::Line => f(if reversed { self.end } else { self.start }),
            Shape::Polyline { points } => {
                if reversed {
                    points
                        .iter()
                        .rev()
                        .take(points.len() - 1)
                        .for_each(|p| f(*p));
                } else {
                    points.iter().take(points.len() - 1).for_each(|p| f(*p));
                }
            }
            Shape::Arc(arc) => {
                let (center, axis, sweep) = (arc.center, arc.axis, arc.sweep);
                let n = ((sweep / TAU) * SAMPLES_PER_TURN).ceil().max(2.0) as usize;
                let at = |k: usize| self.arc_point(center, axis, sweep * k as f64 / n as f64);
                if reversed {
                    f(self.end);
                    (1..n).rev().for_each(|k| f(at(k)));
                } else {
                    (0..n).for_each(|k| f(at(k)));
                }
            }
        }
    }

    /// Extend `bounds` by the whole curve (arcs by their exact extreme points).
    pub fn extend_bounds(&self, bounds: &mut Bounds) {
        bounds.include(self.start);
        bounds.include(self.end);
        match &self.shape {
            Shape::Line => {}
            Shape::Polyline { points } => points.iter().for_each(|p| bounds.include(*p)),
            Shape::Arc(arc) => {
                let (center, axis, sweep) = (arc.center, arc.axis, arc.sweep);
                let u = sub(self.start, center);
                let w = cross(axis, u);
                for i in 0..3 {
                    // d/dt (u_i cos t + w_i sin t) = 0 at t = atan2(w_i, u_i) and t + π.
                    let t0 = w[i].atan2(u[i]);
                    for t in [t0, t0 + PI] {
                        let t = t.rem_euclid(TAU);
                        if t <= sweep {
                            bounds.include(self.arc_point(center, axis, t));
                        }
                    }
                }
            }
        }
    }

    /// Signed turning of the tangent along the curve, about the unit normal `n`, walking it
    /// forwards or backwards: ±sweep for an arc in the plane of `n`, the sum of the turns at
    /// the interior points for a polyline, 0 for a line. Curves that leave the plane are
    /// measured on their projection.
    pub fn turning(&self, n: Vec3, reversed: bool) -> f64 {
        let forward = match &self.shape {
            Shape::Line => 0.0,
            Shape::Polyline { points } => {
                let dirs: Vec<Vec3> = points
                    .windows(2)
                    .map(|w| project(sub(w[1], w[0]), n))
                    .filter(|d| norm(*d) > 1e-12 * norm(sub(points[0], self.end)).max(1e-300))
                    .collect();
                dirs.windows(2).map(|w| signed_angle(w[0], w[1], n)).sum()
            }
            Shape::Arc(arc) => {
                let (center, axis, sweep) = (arc.center, arc.axis, arc.sweep);
                let k = dot(axis, n);
                if k.abs() >= 1.0 - 1e-12 {
                    k.signum() * sweep
                } else {
                    // A tilted arc: sum the turns of its projected tangent at fine steps.
                    let steps = ((sweep / TAU) * 4.0 * SAMPLES_PER_TURN).ceil().max(8.0) as usize;
                    let tangent = |t: f64| {
                        let p = sub(self.arc_point(center, axis, t), center);
                        project(cross(axis, p), n)
                    };
                    (0..steps)
                        .map(|i| {
                            let a = tangent(sweep * i as f64 / steps as f64);
                            let b = tangent(sweep * (i + 1) as f64 / steps as f64);
                            if norm(a) == 0.0 || norm(b) == 0.0 {
                                0.0
                            } else {
                                signed_angle(a, b, n)
                            }
                        })
                        .sum()
                }
            }
        };
        if reversed {
            -forward
        } else {
            forward
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const Z: Vec3 = [0.0, 0.0, 1.0];

    fn assert_close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} != {b}");
    }
    fn assert_vec_close(a: Vec3, b: Vec3) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} != {b:?}");
        }
    }

    #[test]
    fn line_has_length_and_constant_tangent() {
        let g = Geometry::line([0.0, 0.0, 0.0], [3.0, 4.0, 0.0]).unwrap();
        assert_close(g.length, 5.0);
        assert_vec_close(g.start_tangent(), [0.6, 0.8, 0.0]);
        assert_vec_close(g.end_tangent(), [0.6, 0.8, 0.0]);
        assert_eq!(
            Geometry::line([1.0, 1.0, 0.0], [1.0, 1.0, 0.0]),
            Err(GeometryError::ZeroLength)
        );
        assert_eq!(
            Geometry::line([-1e200, 0.0, 0.0], [1e200, 1e200, 0.0]),
            Err(GeometryError::TooLarge)
        );
    }

    #[test]
    fn quarter_arc_takes_the_shorter_way_and_turns_a_quarter() {
        // (1,0) → (0,1) about the origin: counter-clockwise about +z.
        let g = Geometry::arc([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0; 3], None, None).unwrap();
        assert_close(g.length, PI / 2.0);
        assert_vec_close(g.start_tangent(), [0.0, 1.0, 0.0]);
        assert_vec_close(g.end_tangent(), [-1.0, 0.0, 0.0]);
        assert_close(g.turning(Z, false), PI / 2.0);
        assert_close(g.turning(Z, true), -PI / 2.0);
        assert_close(g.turning([0.0, 0.0, -1.0], false), -PI / 2.0);
        // The same ends walked clockwise: the long way round.
        let cw = Geometry::arc(
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0; 3],
            Some(Sense::Cw),
            None,
        )
        .unwrap();
        assert_close(cw.length, 1.5 * PI);
        assert_close(cw.turning(Z, false), -1.5 * PI);
        assert_vec_close(cw.start_tangent(), [0.0, -1.0, 0.0]);
    }

    #[test]
    fn clockwise_short_arc_turns_right() {
        // (0,1) → (1,0) about the origin, shorter way = clockwise.
        let g = Geometry::arc([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        assert_close(g.turning(Z, false), -PI / 2.0);
        let Shape::Arc(arc) = &g.shape else {
            panic!("not an arc")
        };
        let ArcShape { axis, sweep, .. } = **arc;
        assert_vec_close(axis, [0.0, 0.0, -1.0]);
        assert_close(sweep, PI / 2.0);
    }

    #[test]
    fn half_turn_needs_a_sense() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!(
            Geometry::arc(a, b, c, None, None),
            Err(GeometryError::HalfTurn)
        );
        let ccw = Geometry::arc(a, b, c, Some(Sense::Ccw), None).unwrap();
        assert_close(ccw.length, PI);
        // Counter-clockwise from (0,0) about (1,0) dips below the axis first.
        assert_vec_close(ccw.start_tangent(), [0.0, -1.0, 0.0]);
        let cw = Geometry::arc(a, b, c, Some(Sense::Cw), None).unwrap();
        assert_vec_close(cw.start_tangent(), [0.0, 1.0, 0.0]);
    }

    #[test]
    fn arc_ends_must_be_equidistant() {
        let e = Geometry::arc([1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0; 3], None, None);
        assert_eq!(
            e,
            Err(GeometryError::RadiiDiffer {
                start: 1.0,
                end: 2.0
            })
        );
        // Within the relative tolerance is fine.
        assert!(Geometry::arc(
            [1.0, 0.0, 0.0],
            [0.0, 1.0 + 1e-9, 0.0],
            [0.0; 3],
            None,
            None
        )
        .is_ok());
    }

    #[test]
    fn arc_out_of_a_z_plane_needs_a_normal() {
        let (a, b, c) = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0; 3]);
        assert_eq!(
            Geometry::arc(a, b, c, None, None),
            Err(GeometryError::NeedsNormal)
        );
        let g = Geometry::arc(a, b, c, Some(Sense::Ccw), Some([0.0, -2.0, 0.0])).unwrap();
        // About −y, x turns towards +z.
        assert_close(g.length, PI / 2.0);
        assert_vec_close(g.start_tangent(), [0.0, 0.0, 1.0]);
        assert_eq!(
            Geometry::arc(a, b, c, None, Some([0.0, 0.0, 1.0])),
            Err(GeometryError::NormalNotPerpendicular)
        );
        assert_eq!(
            Geometry::arc(a, b, c, None, Some([0.0; 3])),
            Err(GeometryError::ZeroNormal)
        );
        // In a plane z = 3 no normal is needed.
        assert!(Geometry::arc(
            [1.0, 0.0, 3.0],
            [0.0, 1.0, 3.0],
            [0.0, 0.0, 3.0],
            None,
            None
        )
        .is_ok());
    }

    #[test]
    fn circle_is_closed_with_equal_end_tangents() {
        let g = Geometry::circle([2.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        assert_close(g.length, 4.0 * PI);
        assert_vec_close(g.start_tangent(), [0.0, 1.0, 0.0]);
        assert_eq!(g.start_tangent(), g.end_tangent());
        assert_close(g.turning(Z, false), TAU);
        let cw = Geometry::circle([2.0, 0.0, 0.0], [0.0; 3], Some(Sense::Cw), None).unwrap();
        assert_close(cw.turning(Z, false), -TAU);
        assert_eq!(
            Geometry::circle([0.0; 3], [0.0; 3], None, None),
            Err(GeometryError::ZeroRadius)
        );
    }

    #[test]
    fn polyline_length_tangents_and_turning() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [2.0, 1.0, 0.0],
        ];
        let g = Geometry::polyline(pts).unwrap();
        assert_close(g.length, 3.0);
        assert_vec_close(g.start_tangent(), [1.0, 0.0, 0.0]);
        assert_vec_close(g.end_tangent(), [1.0, 0.0, 0.0]);
        // Left then right: no net turning.
        assert_close(g.turning(Z, false), 0.0);
        let g = Geometry::polyline(vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]).unwrap();
        assert_close(g.turning(Z, false), PI / 2.0);
        assert_close(g.turning(Z, true), -PI / 2.0);
        assert_eq!(
            Geometry::polyline(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]]),
            Err(GeometryError::DoublesBack { index: 1 })
        );
        assert_eq!(
            Geometry::polyline(vec![[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]]),
            Err(GeometryError::RepeatedPoint { index: 0 })
        );
    }

    #[test]
    fn samples_walk_the_curve_without_the_end() {
        let g = Geometry::line([0.0; 3], [1.0, 0.0, 0.0]).unwrap();
        assert_eq!(g.samples(false), vec![[0.0; 3]]);
        assert_eq!(g.samples(true), vec![[1.0, 0.0, 0.0]]);
        let c = Geometry::circle([1.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        let s = c.samples(false);
        assert_eq!(s.len(), 64);
        assert!(s.iter().all(|p| (norm(*p) - 1.0).abs() < 1e-12));
        // A circle's samples enclose its area: 2·area ≈ 2π.
        let area2 = newell(&s)[2];
        assert!((area2 - TAU).abs() < 0.02, "{area2}");
    }

    #[test]
    fn streamed_newell_sum_matches_the_centroid_form() {
        let pts = [
            [1.0, 1.0, 0.0],
            [4.0, 1.5, 0.5],
            [3.0, 5.0, 1.0],
            [0.5, 3.0, 0.2],
        ];
        let mut sum = NewellSum::default();
        pts.iter().for_each(|p| sum.add(*p));
        assert_vec_close(sum.area(), newell(&pts));
        let c = Geometry::circle([1.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        let mut sum = NewellSum::default();
        c.for_each_sample(true, |p| sum.add(p));
        assert_eq!(c.samples(true).len(), 64);
        assert_eq!(c.samples(true)[0], [1.0, 0.0, 0.0]);
        // Walked backwards the circle is clockwise.
        assert!((sum.area()[2] + newell(&c.samples(false))[2]).abs() < 1e-12);
    }

    #[test]
    fn arc_bounds_use_the_extreme_points() {
        let c = Geometry::circle([1.0, 0.0, 0.0], [0.0; 3], None, None).unwrap();
        let mut b = Bounds::empty();
        c.extend_bounds(&mut b);
        assert_vec_close(b.min, [-1.0, -1.0, 0.0]);
        assert_vec_close(b.max, [1.0, 1.0, 0.0]);
        let q = Geometry::arc([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0; 3], None, None).unwrap();
        let mut b = Bounds::empty();
        q.extend_bounds(&mut b);
        assert_vec_close(b.min, [0.0, 0.0, 0.0]);
        assert_vec_close(b.max, [1.0, 1.0, 0.0]);
    }

    #[test]
    fn interior_angle_is_on_the_left() {
        let x = [1.0, 0.0, 0.0];
        let y = [0.0, 1.0, 0.0];
        assert_close(interior_angle(x, y, Z).unwrap(), PI / 2.0);
        assert_close(interior_angle(y, x, Z).unwrap(), 1.5 * PI);
        assert_close(interior_angle(x, x, Z).unwrap(), PI);
        assert_eq!(interior_angle(x, scale(x, -1.0), Z), None);
    }

    #[test]
    fn tilted_arc_turning_is_measured_on_its_projection() {
        // A quarter circle in the plane x = 0, seen along x: its projection is the arc itself.
        let g = Geometry::arc(
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0; 3],
            None,
            Some([1.0, 0.0, 0.0]),
        )
        .unwrap();
        assert_close(g.turning([1.0, 0.0, 0.0], false), PI / 2.0);
        // Tilted by 45° about y, the projection is an ellipse arc that still turns a quarter.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let t = g.turning([h, 0.0, h], false);
        assert!((t - PI / 2.0).abs() < 1e-9, "{t}");
    }
}
