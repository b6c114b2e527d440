//! Curve attributes, goals and geometry diagnostics.
//!
//! In: a curve's attributes and shape as written, its end positions, and the model size.
//! Out: checked attributes ([`Attrs`]), the firmness and goal ([`goal`]), the curve's
//! [`Geometry`], or diagnostics (E0105–E0107, E0208 for attributes; E0301–E0304, E0307 for
//! geometry) pointing at the offending value.
//!
//! Goals: `hard N` → N; `soft G` → G; `size H` → length / H; otherwise a curve with geometry
//! gets length / model size, at least 1 (see [`model_size`]); a curve with neither geometry
//! nor goal is free (no goal).

use super::geometry::{Bounds, Geometry, GeometryError, Vec3};
use super::{AttrSpans, Firmness, MAX_INTERVALS};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;
use crate::syntax::ast::{CurveAttr, CurveAttrKind, CurveShape, Number, Point, RoundShape};

/// The automatic size is the model's bounding-box diagonal divided by this.
pub const AUTOMATIC_SIZE_DIVISOR: f64 = 20.0;

/// The size for curves without a goal of their own: `default size` if given, else the
/// automatic size = the diagonal of the bounding box of all geometry (vertices, polyline
/// points, and the exact extreme points of arcs and circles) divided by
/// [`AUTOMATIC_SIZE_DIVISOR`], or 1 when the model has no extent (at most one point).
/// Returns the size and whether it was computed.
pub fn model_size(default_size: Option<f64>, bounds: &Bounds) -> (f64, bool) {
    match default_size {
        Some(s) => (s, false),
        None => {
            let d = bounds.diagonal();
            if d > 0.0 && d.is_finite() {
                (d / AUTOMATIC_SIZE_DIVISOR, true)
            } else {
                (1.0, true)
            }
        }
    }
}

/// A curve's attributes after checking: each value is valid, or absent (and reported).
#[derive(Debug, Clone, Default)]
pub struct Attrs {
    pub hard: Option<u32>,
    pub soft: Option<f64>,
    pub size: Option<(f64, Span)>,
    pub even: bool,
    pub min: u32,
    pub max: Option<u32>,
    pub spans: AttrSpans,
}

/// The attributes a goal is computed from (a compact copy kept until the model size is known).
#[derive(Debug, Clone, Copy, Default)]
pub struct GoalSource {
    pub hard: Option<u32>,
    pub soft: Option<f64>,
    /// The size and the span of its value.
    pub size: Option<(f64, Span)>,
}

impl Attrs {
    pub fn goal_source(&self) -> GoalSource {
        GoalSource {
            hard: self.hard,
            soft: self.soft,
            size: self.size,
        }
    }
}

impl GoalSource {
    /// Whether the curve gives a goal (or count) of its own.
    pub fn is_own(&self) -> bool {
        self.hard.is_some() || self.soft.is_some() || self.size.is_some()
    }
}

fn keyword(kind: &CurveAttrKind) -> &'static str {
    match kind {
        CurveAttrKind::Soft(_) => "soft",
        CurveAttrKind::Hard(_) => "hard",
        CurveAttrKind::Size(_) => "size",
        CurveAttrKind::Even => "even",
        CurveAttrKind::Min(_) => "min",
        CurveAttrKind::Max(_) => "max",
    }
}

/// An interval count: a whole number in `lowest..=MAX_INTERVALS`, or E0105 on the value.
fn count(n: &Number, what: &str, lowest: u32, curve: &str) -> Result<u32, Box<Diagnostic>> {
    let problem = match n.as_integer() {
        None => format!(
            "`{what}` needs a whole number of intervals, not `{}`",
            n.text
        ),
        Some(v) if v < i64::from(lowest) => {
            if lowest == 1 {
                format!("`{what} {}`: a curve needs at least 1 interval", n.text)
            } else {
                format!("`{what} {}`: an interval count cannot be negative", n.text)
            }
        }
        Some(v) if v > i64::from(MAX_INTERVALS) => format!(
            "`{what} {}` is more than the {MAX_INTERVALS} intervals meshc allows on one curve",
            n.text
        ),
        Some(v) => return Ok(v as u32),
    };
    Err(Box::new(
        Diagnostic::at(
            Code::E0105,
            format!("invalid interval count for curve `{curve}`"),
            n.span,
            problem,
        )
        .with_help(format!(
            "write a whole number from {lowest} to {MAX_INTERVALS}, e.g. `{what} 4`"
        )),
    ))
}

/// A positive, finite real; `goal` also caps it at [`MAX_INTERVALS`]. E0106 on the value.
fn positive(n: &Number, what: &str, is_goal: bool, curve: &str) -> Result<f64, Box<Diagnostic>> {
    let v = n.value;
    let problem = if !v.is_finite() || v <= 0.0 {
        format!("`{what} {}`: must be greater than 0", n.text)
    } else if is_goal && v > f64::from(MAX_INTERVALS) {
        format!(
            "`{what} {}` is more than the {MAX_INTERVALS} intervals meshc allows on one curve",
            n.text
        )
    } else {
        return Ok(v);
    };
    let help = if is_goal {
        format!("give a goal greater than 0 and at most {MAX_INTERVALS}, e.g. `soft 4`")
    } else {
        "give the wanted mesh edge length, a positive number such as `size 0.5`".to_string()
    };
    Err(Box::new(
        Diagnostic::at(
            Code::E0106,
            format!(
                "invalid {} for curve `{curve}`",
                if is_goal { "goal" } else { "size" }
            ),
            n.span,
            problem,
        )
        .with_help(help),
    ))
}

/// Check every attribute of curve `name`, reporting each problem.
pub fn check_attrs(name: &str, attrs: &[CurveAttr], diags: &mut Vec<Diagnostic>) -> Attrs {
    let mut out = Attrs {
        min: 1,
        ..Attrs::default()
    };
    // First occurrence of each keyword, for "given twice" and conflicts.
    let mut seen: Vec<(&'static str, Span)> = Vec::new();
    let mut min_span = None;
    for attr in attrs {
        let kw = keyword(&attr.kind);
        if let Some(&(_, first)) = seen.iter().find(|(k, _)| *k == kw) {
            diags.push(
                Diagnostic::at(
                    Code::E0107,
                    format!("`{kw}` is given twice for curve `{name}`"),
                    attr.span,
                    "given again here",
                )
                .with_secondary(first, "first given here")
                .with_help(format!("keep one `{kw}`")),
            );
            continue;
        }
        let conflict = match kw {
            "hard" => seen.iter().find(|(k, _)| *k == "soft" || *k == "size"),
            "soft" | "size" => seen
                .iter()
                .find(|(k, _)| *k == "hard" || *k == "soft" || *k == "size"),
            _ => None,
        };
        if let Some(&(other, first)) = conflict {
            let help = if kw == "hard" || other == "hard" {
                "`hard` fixes the count, so drop the goal; or keep the goal and drop `hard`"
            } else {
                "give one goal: `soft` for a count, or `size` for an edge length"
            };
            diags.push(
                Diagnostic::at(
                    Code::E0107,
                    format!("curve `{name}` has both `{other}` and `{kw}`"),
                    attr.span,
                    format!("`{kw}` conflicts with `{other}`"),
                )
                .with_secondary(first, format!("`{other}` given here"))
                .with_help(help),
            );
            continue;
        }
        seen.push((kw, attr.span));
        let result = match &attr.kind {
            CurveAttrKind::Hard(n) => count(n, "hard", 1, name).map(|v| {
                out.hard = Some(v);
                out.spans.hard = Some(attr.span);
                out.spans.hard_value = Some(n.span);
            }),
            CurveAttrKind::Soft(n) => positive(n, "soft", true, name).map(|v| {
                out.soft = Some(v);
                out.spans.soft = Some(attr.span);
            }),
            CurveAttrKind::Size(n) => positive(n, "size", false, name).map(|v| {
                out.size = Some((v, n.span));
                out.spans.size = Some(attr.span);
            }),
            CurveAttrKind::Even => {
                out.even = true;
                out.spans.even = Some(attr.span);
                Ok(())
            }
            CurveAttrKind::Min(n) => count(n, "min", 0, name).map(|v| {
                out.min = v;
                out.spans.min = Some(attr.span);
                min_span = Some(attr.span);
            }),
            CurveAttrKind::Max(n) => count(n, "max", 0, name).map(|v| {
                out.max = Some(v);
                out.spans.max = Some(attr.span);
            }),
        };
        if let Err(d) = result {
            diags.push(*d);
        }
    }
    check_bounds(name, &out, diags);
    out
}

/// min ≤ max, hard within them, hard even when `even`, some even count in range (E0208).
fn check_bounds(name: &str, a: &Attrs, diags: &mut Vec<Diagnostic>) {
    let s = &a.spans;
    let bounds_conflict = |message: String, primary: Span, label: String| {
        Diagnostic::at(Code::E0208, message, primary, label)
    };
    if let (Some(max), Some(max_span)) = (a.max, s.max) {
        if a.min > max {
            let mut d = bounds_conflict(
                format!("curve `{name}` has `max {max}` below its minimum {}", a.min),
                max_span,
                format!("at most {max}"),
            );
            d = match s.min {
                Some(min_span) => d.with_secondary(min_span, format!("at least {}", a.min)),
                None => d.with_note("a curve has at least 1 interval unless it says `min 0`"),
            };
            diags.push(d.with_help("raise `max` or lower `min`"));
            return;
        }
    }
    if let (Some(hard), Some(hard_span)) = (a.hard, s.hard) {
        if hard < a.min {
            if let Some(min_span) = s.min {
                diags.push(
                    bounds_conflict(
                        format!(
                            "curve `{name}` is hard-set to {hard}, below its `min {}`",
                            a.min
                        ),
                        hard_span,
                        format!("exactly {hard}"),
                    )
                    .with_secondary(min_span, format!("at least {}", a.min))
                    .with_help("change the hard count or the bound"),
                );
            }
        }
        if let (Some(max), Some(max_span)) = (a.max, s.max) {
            if hard > max {
                diags.push(
                    bounds_conflict(
                        format!("curve `{name}` is hard-set to {hard}, above its `max {max}`"),
                        hard_span,
                        format!("exactly {hard}"),
                    )
                    .with_secondary(max_span, format!("at most {max}"))
                    .with_help("change the hard count or the bound"),
                );
            }
        }
        if let (true, Some(even_span)) = (hard % 2 == 1, s.even) {
            diags.push(
                bounds_conflict(
                    format!("curve `{name}` is hard-set to an odd count but must be even"),
                    hard_span,
                    format!("{hard} is odd"),
                )
                .with_secondary(even_span, "required to be even here")
                .with_help(format!("use `hard {}` or drop `even`", hard + 1)),
            );
        }
        return;
    }
    if let (true, Some(max), Some(max_span), Some(even_span)) = (a.even, a.max, s.max, s.even) {
        let lowest_even = a.min + a.min % 2;
        if lowest_even > max {
            diags.push(
                bounds_conflict(
                    format!(
                        "curve `{name}` must be even, but no even count lies between {} and {max}",
                        a.min
                    ),
                    even_span,
                    "must be even".to_string(),
                )
                .with_secondary(max_span, format!("at most {max}"))
                .with_help(format!("raise `max` to {}", lowest_even)),
            );
        }
    }
}

/// Firmness and goal of a curve (see the module docs). `length` is `None` for a curve with no
/// (valid) geometry. A `size` whose goal leaves the allowed range is reported (E0106).
pub fn goal(
    name: &str,
    a: &GoalSource,
    length: Option<f64>,
    size: f64,
    has_geometry: bool,
    diags: &mut Vec<Diagnostic>,
) -> (Firmness, Option<f64>) {
    if let Some(h) = a.hard {
        return (Firmness::Hard, Some(f64::from(h)));
    }
    if let Some(g) = a.soft {
        return (Firmness::Soft, Some(g));
    }
    if let Some((h, span)) = a.size {
        return match length {
            Some(len) => {
                let g = len / h;
                if g > f64::from(MAX_INTERVALS) || !g.is_finite() {
                    diags.push(
                        Diagnostic::at(
                            Code::E0106,
                            format!("invalid size for curve `{name}`"),
                            span,
                            format!(
                                "gives a goal of {g:.3e} intervals, more than the {MAX_INTERVALS} allowed"
                            ),
                        )
                        .with_help(format!("use a size of at least {:.3e}", len / f64::from(MAX_INTERVALS))),
                    );
                }
                (Firmness::Soft, Some(g.max(f64::MIN_POSITIVE)))
            }
            None if has_geometry => (Firmness::Soft, None),
            None => {
                diags.push(
                    Diagnostic::at(
                        Code::E0106,
                        format!("curve `{name}` has `size` but no geometry"),
                        span,
                        "a size needs a length to divide",
                    )
                    .with_help(format!(
                        "give the curve ends (`curve {name} FROM -> TO`), or a count with `soft`"
                    )),
                );
                (Firmness::Soft, None)
            }
        };
    }
    match length {
        Some(len) => (
            Firmness::Soft,
            Some((len / size).clamp(1.0, f64::from(MAX_INTERVALS))),
        ),
        None if has_geometry => (Firmness::Soft, None),
        None => (Firmness::Free, None),
    }
}

/// Read a point as a position (2D points get z = 0). E0101 if it has not 2 or 3 coordinates
/// (the grammar already prevents that; this keeps bad input from ever panicking).
pub fn position(p: &Point, diags: &mut Vec<Diagnostic>) -> Option<Vec3> {
    match p.coords.as_slice() {
        [x, y] => Some([x.value, y.value, 0.0]),
        [x, y, z] => Some([x.value, y.value, z.value]),
        _ => {
            diags.push(
                Diagnostic::at(
                    Code::E0101,
                    "a point needs 2 or 3 coordinates",
                    p.span,
                    format!("{} coordinates", p.coords.len()),
                )
                .with_help("write `(x, y)` or `(x, y, z)`"),
            );
            None
        }
    }
}

/// Where a curve's shape and ends were written, for geometry diagnostics.
pub struct ShapeSite<'a> {
    pub name: &'a str,
    pub from: (&'a str, Span),
    pub to: (&'a str, Span),
    pub same_vertex: bool,
}

/// A number for messages: up to 6 significant digits, no trailing zeros.
pub fn show(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        return format!("{v:.5e}");
    }
    let digits = (5 - v.abs().log10().floor() as i32).clamp(0, 10) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The geometry of a curve with ends, or a diagnostic (and `None`).
pub fn build(
    site: &ShapeSite<'_>,
    shape: &CurveShape,
    start: Vec3,
    end: Vec3,
    diags: &mut Vec<Diagnostic>,
) -> Option<Geometry> {
    let g = build_shape(site, shape, start, end, diags)?;
    let finite = |v: Vec3| v.iter().all(|x| x.is_finite());
    if g.length.is_finite() && finite(g.start_tangent()) && finite(g.end_tangent()) {
        return Some(g);
    }
    diags.push(too_large(site));
    None
}

/// E0304 for coordinates near the float limit (1e200 and beyond), whose distances overflow.
fn too_large(site: &ShapeSite<'_>) -> Diagnostic {
    Diagnostic::at(
        Code::E0304,
        format!("curve `{}` is too large to measure", site.name),
        site.to.1,
        "its length overflows",
    )
    .with_secondary(site.from.1, "starts here")
    .with_help("scale the model's coordinates down")
}

fn build_shape(
    site: &ShapeSite<'_>,
    shape: &CurveShape,
    start: Vec3,
    end: Vec3,
    diags: &mut Vec<Diagnostic>,
) -> Option<Geometry> {
    let name = site.name;
    match shape {
        CurveShape::Line => line_shape(site, start, end, diags),
        CurveShape::Arc(round) => {
            let RoundShape {
                center,
                sense,
                normal,
                span,
            } = &**round;
            let c = position(center, diags)?;
            let n = match normal {
                Some(p) => Some(position(p, diags)?),
                None => None,
            };
            if site.same_vertex {
                diags.push(
                    Diagnostic::at(
                        Code::E0304,
                        format!("arc `{name}` starts and ends at the same vertex"),
                        site.to.1,
                        "an arc needs two different ends",
                    )
                    .with_secondary(site.from.1, "starts here")
                    .with_help(format!(
                        "for a full circle write `curve {name} {0} -> {0} circle center (x, y)`",
                        site.from.0
                    )),
                );
                return None;
            }
            let parts = ArcParts {
                kind: "arc",
                span: *span,
                center: center.span,
                normal: normal.as_ref().map(|p| p.span),
            };
            Geometry::arc(start, end, c, sense.map(|s| s.0), n)
                .map_err(|e| diags.push(arc_error(site, &parts, e)))
                .ok()
        }
        CurveShape::Circle(round) => {
            let RoundShape {
                center,
                sense,
                normal,
                span,
            } = &**round;
            let c = position(center, diags)?;
            let n = match normal {
                Some(p) => Some(position(p, diags)?),
                None => None,
            };
            if !site.same_vertex {
                diags.push(
                    Diagnostic::at(
                        Code::E0307,
                        format!("circle `{name}` must start and end at one vertex"),
                        site.to.1,
                        format!("ends at `{}`, not at `{}`", site.to.0, site.from.0),
                    )
                    .with_secondary(site.from.1, "starts here")
                    .with_help(format!(
                        "write `curve {name} {0} -> {0} circle ...`, or use `arc` for part of a circle",
                        site.from.0
                    )),
                );
                return None;
            }
            let parts = ArcParts {
                kind: "circle",
                span: *span,
                center: center.span,
                normal: normal.as_ref().map(|p| p.span),
            };
            Geometry::circle(start, c, sense.map(|s| s.0), n)
                .map_err(|e| diags.push(arc_error(site, &parts, e)))
                .ok()
        }
        CurveShape::Via(via) => polyline_shape(site, &via.points, via.span, start, end, diags),
    }
}

/// A straight `curve a -> b`: E0304 when it starts and ends at one vertex or has no length.
fn line_shape(
    site: &ShapeSite<'_>,
    start: Vec3,
    end: Vec3,
    diags: &mut Vec<Diagnostic>,
) -> Option<Geometry> {
    let name = site.name;
    if site.same_vertex {
        diags.push(
            Diagnostic::at(
                Code::E0304,
                format!("line `{name}` starts and ends at the same vertex"),
                site.to.1,
                format!("`{}` is also the start", site.to.0),
            )
            .with_secondary(site.from.1, "starts here")
            .with_help("a closed curve needs a shape: use `circle center (x, y)` or `via` points"),
        );
        return None;
    }
    match Geometry::line(start, end) {
        Ok(g) => Some(g),
        Err(GeometryError::TooLarge) => {
            diags.push(too_large(site));
            None
        }
        Err(_) => {
            diags.push(
                Diagnostic::at(
                    Code::E0304,
                    format!("line `{name}` has zero length"),
                    site.to.1,
                    format!(
                        "`{}` is at the same position as `{}`",
                        site.to.0, site.from.0
                    ),
                )
                .with_secondary(site.from.1, "starts here")
                .with_help("move one of the vertices, or use one vertex for both"),
            );
            None
        }
    }
}

/// `via` points: the polyline from the start vertex through `points` to the end; E0304 for a
/// zero-length piece, a piece that turns straight back, or no length at all.
fn polyline_shape(
    site: &ShapeSite<'_>,
    points: &[Point],
    span: Span,
    start: Vec3,
    end: Vec3,
    diags: &mut Vec<Diagnostic>,
) -> Option<Geometry> {
    let name = site.name;
    let mut pts = Vec::with_capacity(points.len() + 2);
    pts.push(start);
    for p in points {
        pts.push(position(p, diags)?);
    }
    pts.push(end);
    // Point k of the polyline (0 = start vertex) as written.
    let point_span = |k: usize| match k {
        0 => site.from.1,
        k if k <= points.len() => points[k - 1].span,
        _ => site.to.1,
    };
    match Geometry::polyline(pts) {
        Ok(g) => Some(g),
        Err(GeometryError::TooLarge) => {
            diags.push(too_large(site));
            None
        }
        Err(GeometryError::RepeatedPoint { index }) => {
            diags.push(
                Diagnostic::at(
                    Code::E0304,
                    format!("polyline `{name}` has a zero-length piece"),
                    point_span(index + 1),
                    "same position as the point before it",
                )
                .with_secondary(point_span(index), "the point before")
                .with_help("remove the repeated point"),
            );
            None
        }
        Err(GeometryError::DoublesBack { index }) => {
            diags.push(
                Diagnostic::at(
                    Code::E0304,
                    format!("polyline `{name}` turns straight back on itself"),
                    point_span(index),
                    "the polyline reverses here",
                )
                .with_help("remove the point, or move it off the line"),
            );
            None
        }
        Err(_) => {
            diags.push(
                Diagnostic::at(
                    Code::E0304,
                    format!("polyline `{name}` has zero length"),
                    span,
                    "no length",
                )
                .with_help("give points that are apart from each other"),
            );
            None
        }
    }
}

/// Where an arc's or circle's parts were written.
struct ArcParts {
    /// "arc" or "circle".
    kind: &'static str,
    /// `arc center (..) ...`.
    span: Span,
    center: Span,
    normal: Option<Span>,
}

fn arc_error(site: &ShapeSite<'_>, parts: &ArcParts, e: GeometryError) -> Diagnostic {
    let (name, kind) = (site.name, parts.kind);
    let (from, to) = (site.from.0, site.to.0);
    match e {
        GeometryError::TooLarge => too_large(site),
        GeometryError::ZeroRadius => Diagnostic::at(
            Code::E0304,
            format!("{kind} `{name}` has radius 0"),
            parts.center,
            format!("the centre is at vertex `{from}`"),
        )
        .with_help("move the centre off the curve's vertices"),
        GeometryError::RadiiDiffer { start, end } => Diagnostic::at(
            Code::E0303,
            format!("the ends of arc `{name}` are not on one circle"),
            parts.center,
            format!(
                "`{from}` is {} from this centre but `{to}` is {}",
                show(start),
                show(end)
            ),
        )
        .with_secondary(site.from.1, format!("radius {}", show(start)))
        .with_secondary(site.to.1, format!("radius {}", show(end)))
        .with_help(format!(
            "put the centre equally far from `{from}` and `{to}`, or move one of them"
        )),
        GeometryError::HalfTurn => Diagnostic::at(
            Code::E0301,
            format!("arc `{name}` is exactly half a circle, so its way round is ambiguous"),
            parts.span,
            format!("180° from `{from}` to `{to}`"),
        )
        .with_help("add `ccw` or `cw` after the centre to say which way it turns"),
        GeometryError::NeedsNormal => Diagnostic::at(
            Code::E0302,
            format!("{kind} `{name}` is not in a plane z = const, so it needs a normal"),
            parts.span,
            "its way round is undefined without an axis",
        )
        .with_help("add `normal (x, y, z)`: the axis it turns counter-clockwise about"),
        GeometryError::ZeroNormal => Diagnostic::at(
            Code::E0302,
            format!("the normal of {kind} `{name}` is zero"),
            parts.normal.unwrap_or(parts.span),
            "a zero vector has no direction",
        )
        .with_help("give the axis the curve turns about, e.g. `normal (0, 0, 1)`"),
        GeometryError::NormalNotPerpendicular => Diagnostic::at(
            Code::E0302,
            format!("the normal of {kind} `{name}` is not perpendicular to its plane"),
            parts.normal.unwrap_or(parts.span),
            "not perpendicular to the radius",
        )
        .with_help("give a normal perpendicular to the lines from the centre to the ends"),
        GeometryError::ZeroLength
        | GeometryError::RepeatedPoint { .. }
        | GeometryError::DoublesBack { .. } => Diagnostic::at(
            Code::E0304,
            format!("{kind} `{name}` has zero length"),
            parts.span,
            format!("`{from}` and `{to}` are at the same position"),
        )
        .with_help("move one of the vertices"),
    }
}
