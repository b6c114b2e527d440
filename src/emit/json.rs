//! The `meshc solve --format json` document (shape in `docs/language.md`, fields in
//! `docs/json.md`).
//!
//! In: model, corners, assignment and the run's diagnostics already in JSON form. Out: a
//! pretty-printed JSON string with fields in a fixed order, so output is byte-identical
//! across runs.

use crate::corners::submap::Direction;
use crate::corners::{Corners, LayoutKind};
use crate::diagnostic::JsonDiagnostic;
use crate::intervals::Assignment;
use crate::model::Model;
use crate::solution::{
    layouts, preview, submap_sides, submap_vertex_types, surface_sides, CornerAt, SideOut,
};
use serde::{Serialize, Serializer};
use std::io::{self, Write};

#[derive(Serialize)]
struct Document<'a> {
    version: u32,
    status: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    curves: Option<Curves<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    surfaces: Option<Surfaces<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    volumes: Option<Vec<VolumeJson<'a>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    objective: Option<ObjectiveJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    solver: Option<SolverJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    diagnostics: Vec<JsonDiagnostic>,
}

/// Every curve with its count, serialized one at a time as the document is written.
struct Curves<'a> {
    model: &'a Model,
    assignment: &'a Assignment,
}

impl Serialize for Curves<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(
            self.model
                .curves
                .iter()
                .enumerate()
                .map(|(i, c)| CurveJson {
                    name: &c.name,
                    goal: c.goal,
                    firmness: c.firmness.as_str(),
                    intervals: self.assignment.intervals[i],
                }),
        )
    }
}

/// Every surface with a layout, each built and serialized in turn as the document is written
/// (never all at once: with their sides and pieces they are most of a large document).
struct Surfaces<'a> {
    model: &'a Model,
    corners: &'a Corners,
    assignment: &'a Assignment,
}

impl Serialize for Surfaces<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (model, corners, assignment) = (self.model, self.corners, self.assignment);
        serializer.collect_seq(
            layouts(model, corners).map(|at| surface_json(model, corners, assignment, at)),
        )
    }
}

/// How the interval stage settled the model's independent blocks.
#[derive(Serialize)]
struct SolverJson {
    blocks: usize,
    exact_blocks: usize,
    methods: Vec<MethodJson>,
}

#[derive(Serialize)]
struct MethodJson {
    method: &'static str,
    blocks: usize,
    exact: bool,
    exact_blocks: usize,
}

#[derive(Serialize)]
struct CurveJson<'a> {
    name: &'a str,
    goal: Option<f64>,
    firmness: &'a str,
    intervals: i64,
}

#[derive(Serialize)]
#[serde(untagged)]
enum CornerJson<'a> {
    Vertex { vertex: &'a str },
    Node { curve: &'a str, node: i64 },
}

#[derive(Serialize)]
struct PieceJson<'a> {
    curve: &'a str,
    reversed: bool,
    from_node: i64,
    to_node: i64,
}

#[derive(Serialize)]
struct SideJson<'a> {
    /// Submap only: the loop (0 outer, then the holes) and the logical direction.
    #[serde(rename = "loop", skip_serializing_if = "Option::is_none")]
    loop_index: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    direction: Option<&'static str>,
    intervals: i64,
    pieces: Vec<PieceJson<'a>>,
}

#[derive(Serialize)]
struct SurfaceJson<'a> {
    name: &'a str,
    scheme: &'a str,
    /// Why `auto` chose the scheme (surfaces written `auto` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    auto: Option<&'a str>,
    corners: Vec<CornerJson<'a>>,
    sides: Vec<SideJson<'a>>,
    /// Submap only: per loop, the type of each vertex in walking order.
    #[serde(skip_serializing_if = "Option::is_none")]
    vertex_types: Option<Vec<Vec<VertexTypeJson<'a>>>>,
    /// For surfaces with preview grids.
    #[serde(skip_serializing_if = "Option::is_none")]
    quality: Option<QualityJson>,
}

#[derive(Serialize)]
struct VertexTypeJson<'a> {
    vertex: &'a str,
    #[serde(rename = "type")]
    kind: &'static str,
}

#[derive(Serialize)]
struct QualityJson {
    min_scaled_jacobian: f64,
    mean_scaled_jacobian: f64,
    inverted: usize,
    cells: usize,
}

#[derive(Serialize)]
struct VolumeJson<'a> {
    name: &'a str,
    hexable: bool,
    surfaces: Vec<&'a str>,
    cuts: Vec<&'a str>,
    theorem1: bool,
    reasons: Vec<String>,
    notes: Vec<String>,
}

#[derive(Serialize)]
struct ObjectiveJson {
    max_relative_deviation: f64,
    max_ratio: f64,
    /// Every block's values are its exact optimum.
    exact: bool,
    /// A proven lower bound on the optimum's worst deviation under the chosen objective.
    lower_bound: f64,
}

/// One side: its sum and pieces, and for a submap its loop and direction.
fn side_json<'a>(
    model: &'a Model,
    submap: Option<(usize, Direction)>,
    side: &SideOut,
) -> SideJson<'a> {
    SideJson {
        loop_index: submap.map(|(l, _)| l),
        direction: submap.map(|(_, d)| d.as_str()),
        intervals: side.intervals,
        pieces: side
            .pieces
            .iter()
            .map(|p| PieceJson {
                curve: &model.curve(p.curve).name,
                reversed: p.reversed,
                from_node: p.from_node,
                to_node: p.to_node,
            })
            .collect(),
    }
}

/// The document for a solved model (status `solved` or `time_limit`), with the quality of
/// every surface that has preview grids ([`preview::surface_quality`]).
pub fn solved(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    diagnostics: Vec<JsonDiagnostic>,
) -> String {
    let mut out = Vec::new();
    write_solved(model, corners, assignment, diagnostics, &mut out)
        .expect("writing to memory cannot fail");
    String::from_utf8(out).expect("JSON is UTF-8")
}

/// One surface's object.
fn surface_json<'a>(
    model: &'a Model,
    corners: &'a Corners,
    assignment: &'a Assignment,
    (surface, layout): (&'a crate::model::Surface, &'a crate::corners::Layout),
) -> SurfaceJson<'a> {
    let (corner_list, sides) = surface_sides(model, corners, surface, layout, &assignment.values);
    SurfaceJson {
        name: &surface.name,
        scheme: layout.scheme.as_str(),
        auto: layout.auto.as_ref().map(|a| a.why.as_str()),
        corners: corner_list
            .iter()
            .map(|c| match *c {
                CornerAt::Vertex(v) => CornerJson::Vertex {
                    vertex: &model.vertex(v).name,
                },
                CornerAt::Node { curve, node } => CornerJson::Node {
                    curve: &model.curve(curve).name,
                    node,
                },
            })
            .collect(),
        sides: sides
            .iter()
            .map(|s| side_json(model, None, s))
            .chain(
                submap_sides(surface, layout, &assignment.values)
                    .iter()
                    .map(|s| side_json(model, Some((s.loop_index, s.direction)), &s.side)),
            )
            .collect(),
        vertex_types: matches!(layout.kind, LayoutKind::Submap { .. }).then(|| {
            submap_vertex_types(surface, layout)
                .into_iter()
                .map(|types| {
                    types
                        .into_iter()
                        .map(|(v, t)| VertexTypeJson {
                            vertex: &model.vertex(v).name,
                            kind: t.as_str(),
                        })
                        .collect()
                })
                .collect()
        }),
        quality: preview::surface_quality(model, corners, (surface, layout), assignment).map(|q| {
            QualityJson {
                min_scaled_jacobian: q.min_scaled_jacobian,
                mean_scaled_jacobian: q.mean_scaled_jacobian,
                inverted: q.inverted,
                cells: q.cells,
            }
        }),
    }
}

/// [`solved`], written to `out` as it is produced.
pub fn write_solved(
    model: &Model,
    corners: &Corners,
    assignment: &Assignment,
    diagnostics: Vec<JsonDiagnostic>,
    out: &mut dyn Write,
) -> io::Result<()> {
    let volumes: Vec<VolumeJson> = super::volumes::statements(model, corners, assignment)
        .into_iter()
        .map(|st| VolumeJson {
            name: &model.volumes[st.volume.0].name,
            hexable: st.hexable,
            surfaces: st
                .surfaces
                .iter()
                .map(|&s| model.surface(s).name.as_str())
                .collect(),
            cuts: st
                .cuts
                .iter()
                .map(|&c| model.curve(c).name.as_str())
                .collect(),
            theorem1: st.theorem1,
            reasons: st.reasons,
            notes: st.notes,
        })
        .collect();
    let (relative, ratio) = assignment.maxima(model);
    write(
        &Document {
            version: 1,
            status: assignment.status.as_str(),
            curves: Some(Curves { model, assignment }),
            surfaces: Some(Surfaces {
                model,
                corners,
                assignment,
            }),
            volumes: (!volumes.is_empty()).then_some(volumes),
            objective: Some(ObjectiveJson {
                max_relative_deviation: relative.to_f64(),
                max_ratio: ratio.to_f64(),
                exact: assignment.proof.exact,
                lower_bound: assignment
                    .proof
                    .lower_bound
                    .as_ref()
                    .map_or(0.0, |l| l.to_f64()),
            }),
            solver: Some(SolverJson {
                blocks: assignment.proof.blocks.len(),
                exact_blocks: assignment.proof.blocks.iter().filter(|b| b.exact).count(),
                methods: assignment
                    .proof
                    .by_method()
                    .into_iter()
                    .map(|(m, blocks, exact_blocks)| MethodJson {
                        method: m.as_str(),
                        blocks,
                        exact: exact_blocks == blocks,
                        exact_blocks,
                    })
                    .collect(),
            }),
            diagnostics,
        },
        out,
    )
}

/// The document when there is no assignment: `status` is `infeasible`, `time_limit` or
/// `error`, and `diagnostics` says why.
pub fn unsolved(status: &str, diagnostics: Vec<JsonDiagnostic>) -> String {
    let mut out = Vec::new();
    write_unsolved(status, diagnostics, &mut out).expect("writing to memory cannot fail");
    String::from_utf8(out).expect("JSON is UTF-8")
}

/// [`unsolved`], written to `out`.
pub fn write_unsolved(
    status: &str,
    diagnostics: Vec<JsonDiagnostic>,
    out: &mut dyn Write,
) -> io::Result<()> {
    write(
        &Document {
            version: 1,
            status,
            curves: None,
            surfaces: None,
            volumes: None,
            objective: None,
            solver: None,
            diagnostics,
        },
        out,
    )
}

/// Pretty-printed, as it is serialized, and a final line feed.
fn write(doc: &Document, out: &mut dyn Write) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut *out, doc)?;
    out.write_all(b"\n")
}
