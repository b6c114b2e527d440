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
use crate::solution::submap::{submap_geometry, submap_layout, PatchNode, PatchPiece, SubmapPatch};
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
        serializer
            .collect_seq(layouts(model, corners).map(|at| surface_json(model, assignment, at)))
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
    /// Submap only: the rectangles its cuts leave (`solution::submap`).
    #[serde(skip_serializing_if = "Option::is_none")]
    patches: Option<Vec<PatchJson<'a>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cuts: Option<Vec<CutJson<'a>>>,
    /// Submap only, when it has no patches: why.
    #[serde(skip_serializing_if = "Option::is_none")]
    no_patches: Option<&'static str>,
    /// Triangle only, when it is one disk: its three quads around a centre.
    #[serde(skip_serializing_if = "Option::is_none")]
    triangle_quads: Option<TriangleQuadsJson<'a>>,
    /// For surfaces with preview grids.
    #[serde(skip_serializing_if = "Option::is_none")]
    quality: Option<QualityJson>,
}

/// A triangle primitive's three quads ([`crate::solution::preview::TriangleSplit`]): side k
/// is split at `splits[k]`, and the spoke from there to the centre has `spokes[k]` intervals.
#[derive(Serialize)]
struct TriangleQuadsJson<'a> {
    splits: Vec<CornerJson<'a>>,
    spokes: [i64; 3],
}

fn corner_json<'a>(model: &'a Model, corner: &CornerAt) -> CornerJson<'a> {
    match *corner {
        CornerAt::Vertex(v) => CornerJson::Vertex {
            vertex: &model.vertex(v).name,
        },
        CornerAt::Node { curve, node } => CornerJson::Node {
            curve: &model.curve(curve).name,
            node,
        },
    }
}

/// A node of a submap patch: a vertex, a curve's mesh node, or a cut's.
#[derive(Serialize)]
#[serde(untagged)]
enum NodeJson<'a> {
    Vertex { vertex: &'a str },
    Node { curve: &'a str, node: i64 },
    Cut { cut: usize, node: i64 },
}

#[derive(Serialize)]
#[serde(untagged)]
enum PatchPieceJson<'a> {
    Curve(PieceJson<'a>),
    Cut {
        cut: usize,
        from_node: i64,
        to_node: i64,
    },
}

#[derive(Serialize)]
struct PatchSideJson<'a> {
    intervals: i64,
    pieces: Vec<PatchPieceJson<'a>>,
}

#[derive(Serialize)]
struct PatchJson<'a> {
    i: [i64; 2],
    j: [i64; 2],
    corners: Vec<NodeJson<'a>>,
    sides: Vec<PatchSideJson<'a>>,
    /// The patch's own grid, as `quality` for a map.
    #[serde(skip_serializing_if = "Option::is_none")]
    quality: Option<QualityJson>,
}

#[derive(Serialize)]
struct CutJson<'a> {
    from: NodeJson<'a>,
    to: NodeJson<'a>,
    direction: &'static str,
    intervals: i64,
    /// The end points in (i, j).
    ij: [[i64; 2]; 2],
    /// The end points in space (absent when a curve of the surface has no geometry).
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<[[f64; 3]; 2]>,
    /// Every node in space from `from` to `to` (`intervals + 1` points), as `render` and the
    /// `.geo` export place them (absent with `points`).
    #[serde(skip_serializing_if = "Option::is_none")]
    nodes: Option<Vec<[f64; 3]>>,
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

fn quality_json(q: crate::corners::tfi::CellQuality) -> QualityJson {
    QualityJson {
        min_scaled_jacobian: q.min_scaled_jacobian,
        mean_scaled_jacobian: q.mean_scaled_jacobian,
        inverted: q.inverted,
        cells: q.cells,
    }
}

fn node_json<'a>(model: &'a Model, node: &PatchNode) -> NodeJson<'a> {
    match *node {
        PatchNode::Boundary(CornerAt::Vertex(v)) => NodeJson::Vertex {
            vertex: &model.vertex(v).name,
        },
        PatchNode::Boundary(CornerAt::Node { curve, node }) => NodeJson::Node {
            curve: &model.curve(curve).name,
            node,
        },
        PatchNode::Cut { cut, node } => NodeJson::Cut { cut, node },
    }
}

fn patch_json<'a>(
    model: &'a Model,
    p: &SubmapPatch,
    quality: Option<crate::corners::tfi::CellQuality>,
) -> PatchJson<'a> {
    PatchJson {
        quality: quality.map(quality_json),
        i: [p.lo.0, p.hi.0],
        j: [p.lo.1, p.hi.1],
        corners: p.corners.iter().map(|c| node_json(model, c)).collect(),
        sides: p
            .sides
            .iter()
            .map(|s| PatchSideJson {
                intervals: s.intervals,
                pieces: s
                    .pieces
                    .iter()
                    .map(|piece| match piece {
                        PatchPiece::Boundary(b) => PatchPieceJson::Curve(PieceJson {
                            curve: &model.curve(b.curve).name,
                            reversed: b.reversed,
                            from_node: b.from_node,
                            to_node: b.to_node,
                        }),
                        &PatchPiece::Cut {
                            cut,
                            from_node,
                            to_node,
                        } => PatchPieceJson::Cut {
                            cut,
                            from_node,
                            to_node,
                        },
                    })
                    .collect(),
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
    assignment: &'a Assignment,
    (surface, layout): (&'a crate::model::Surface, &'a crate::corners::Layout),
) -> SurfaceJson<'a> {
    let (corner_list, sides) = surface_sides(model, surface, layout, assignment);
    let values = &assignment.values;
    let (submap, no_patches) = match &layout.kind {
        LayoutKind::Submap { .. } => match submap_layout(model, surface, layout, values) {
            Ok(l) => {
                let g = submap_geometry(model, surface, &l, values);
                (Some((l, g)), None)
            }
            Err(why) => (None, Some(why.as_str())),
        },
        _ => (None, None),
    };
    SurfaceJson {
        name: &surface.name,
        scheme: layout.scheme.as_str(),
        auto: layout.auto.as_ref().map(|a| a.why.as_str()),
        corners: corner_list.iter().map(|c| corner_json(model, c)).collect(),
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
        patches: submap.as_ref().map(|(l, g)| {
            l.patches
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let quality = g
                        .as_ref()
                        .and_then(|g| g.patches.get(k))
                        .and_then(|n| crate::corners::tfi::quality(&n.nodes, n.corners));
                    patch_json(model, p, quality)
                })
                .collect()
        }),
        cuts: submap.as_ref().map(|(l, g)| {
            l.cuts
                .iter()
                .enumerate()
                .map(|(k, c)| CutJson {
                    from: node_json(model, &c.start),
                    to: node_json(model, &c.end),
                    direction: c.direction.as_str(),
                    intervals: c.intervals,
                    ij: [[c.from.0, c.from.1], [c.to.0, c.to.1]],
                    points: g
                        .as_ref()
                        .and_then(|g| g.cut_points.get(k))
                        .and_then(|p| Some([*p.first()?, *p.last()?])),
                    nodes: g.as_ref().and_then(|g| g.cut_points.get(k)).cloned(),
                })
                .collect()
        }),
        no_patches,
        triangle_quads: preview::triangle_split(model, (surface, layout), assignment).map(|t| {
            TriangleQuadsJson {
                splits: t.splits.iter().map(|c| corner_json(model, c)).collect(),
                spokes: t.ks,
            }
        }),
        quality: preview::surface_quality(model, (surface, layout), assignment).map(quality_json),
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
