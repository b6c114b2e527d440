//! What `meshc corners` prints: per surface the corners, each side's curves in order with
//! direction, and the quality broken into its three terms.
//!
//! In: the [`Model`] and its [`Corners`]. Out: text (one block per surface) or a JSON value
//! (`{"surfaces": [...]}`, the same `corners`/`sides` shape as `solve --format json`, without
//! interval counts). Numbers are rounded (text 3 decimals, JSON 6) so output is stable. When the
//! provable path chose the corners its case is named (`provable: one soft curve`); when
//! incremental shifting moved them, a `shifted` line (JSON: object) gives the moves and the
//! quality before and after.

use super::{Corners, Layout, LayoutKind, Quality};
use crate::model::Model;
use serde::{Serialize, Serializer};
use serde_json::Value;
use std::fmt::Write;

/// One side: its corner vertices and its curves as `(name, reversed)`.
struct SideText {
    from: String,
    to: String,
    curves: Vec<(String, bool)>,
}

fn sides(model: &Model, layout: &Layout) -> Vec<SideText> {
    let surface = model.surface(layout.surface);
    let uses = &surface.outer.uses;
    let n = uses.len();
    layout
        .sides(n)
        .iter()
        .map(|side| {
            let vertex = |p: usize| model.vertex(uses[p % n].start).name.to_string();
            SideText {
                from: vertex(side.first),
                to: vertex(side.first + side.len),
                curves: (0..side.len)
                    .map(|k| {
                        let u = &uses[(side.first + k) % n];
                        (model.curve(u.curve).name.to_string(), u.reversed)
                    })
                    .collect(),
            }
        })
        .collect()
}

fn corner_positions(layout: &Layout) -> &[usize] {
    match &layout.kind {
        LayoutKind::Map { corners, .. } => corners,
        LayoutKind::Triangle { corners, .. } => corners,
        LayoutKind::Pave | LayoutKind::Submap { .. } | LayoutKind::NodeMap { .. } => &[],
    }
}

fn quality(layout: &Layout) -> Option<Quality> {
    match &layout.kind {
        LayoutKind::Map { quality, .. } | LayoutKind::Triangle { quality, .. } => Some(*quality),
        LayoutKind::Pave | LayoutKind::Submap { .. } | LayoutKind::NodeMap { .. } => None,
    }
}

/// How the scheme and corners came about, in words: `map (exhaustive)`.
fn how(layout: &Layout) -> String {
    let mut parts = Vec::new();
    if let Some(auto) = &layout.auto {
        parts.push(format!("auto: {}", auto.why));
    }
    if let Some(m) = layout.method {
        match m.provable_case() {
            Some(case) => parts.push(format!("{}: {}", m.as_str(), case.as_str())),
            None => parts.push(m.as_str().to_string()),
        }
    }
    if parts.is_empty() {
        layout.scheme.as_str().to_string()
    } else {
        format!("{} ({})", layout.scheme.as_str(), parts.join("; "))
    }
}

/// The text report.
pub fn text(model: &Model, corners: &Corners) -> String {
    let mut out = String::new();
    for layout in &corners.layouts {
        let surface = model.surface(layout.surface);
        let _ = writeln!(out, "surface {}: {}", surface.name, how(layout));
        let positions = corner_positions(layout);
        if let Some(p) = layout.provisional {
            let _ = writeln!(out, "  {}", p.describe());
        }
        if let LayoutKind::Submap { typing } = &layout.kind {
            for (l, lp) in surface.loops().enumerate() {
                let words: Vec<String> = lp
                    .uses
                    .iter()
                    .enumerate()
                    .map(|(i, u)| {
                        format!(
                            "{} {} {}{} {}",
                            model.vertex(u.start).name,
                            typing.vertex_types[l][i].as_str(),
                            if u.reversed { "-" } else { "" },
                            model.curve(u.curve).name,
                            typing.directions[l][i].as_str()
                        )
                    })
                    .collect();
                let what = if l == 0 {
                    "loop".to_string()
                } else {
                    format!("hole {l}")
                };
                let _ = writeln!(out, "  {what}  {}", words.join(", "));
            }
            continue;
        }
        if positions.is_empty() {
            let _ = writeln!(out, "  no corners");
            continue;
        }
        let names: Vec<&str> = positions
            .iter()
            .map(|&p| model.vertex(surface.outer.uses[p].start).name.as_str())
            .collect();
        let _ = writeln!(out, "  corners  {}", names.join(" "));
        for (k, side) in sides(model, layout).iter().enumerate() {
            let curves: Vec<String> = side
                .curves
                .iter()
                .map(|(name, rev)| {
                    if *rev {
                        format!("-{name}")
                    } else {
                        name.clone()
                    }
                })
                .collect();
            let _ = writeln!(
                out,
                "  side {}   {} -> {}: {}",
                k + 1,
                side.from,
                side.to,
                curves.join(" ")
            );
        }
        if let Some(q) = quality(layout) {
            let _ = writeln!(
                out,
                "  quality  {:.3} = corner angle {:.3} + turn angle {:.3} + interval ratio {:.3}",
                q.total(),
                q.corner_angle,
                q.turn_angle,
                q.interval_ratio
            );
            if let Some(shift) = layout.method.and_then(|m| m.shift()) {
                let _ = writeln!(
                    out,
                    "  shifted  {}: quality {:.3} -> {:.3}, {:.3} better",
                    if shift.moves == 1 {
                        "1 move".to_string()
                    } else {
                        format!("{} moves", shift.moves)
                    },
                    shift.before,
                    q.total(),
                    shift.before - q.total()
                );
            }
        }
    }
    out
}

fn round(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// The JSON report as a value (for tests; the CLI streams [`Surfaces`]).
pub fn json(model: &Model, corners: &Corners) -> Value {
    serde_json::to_value(Surfaces::new(Some((model, corners)))).expect("plain data serializes")
}

/// The JSON report, `[{"auto", "corners", "loops", "method", "name", ...}]`, serialized surface
/// by surface as it is written (never held whole: on a large model the document is much larger
/// than the corners). Keys are in alphabetical order, as the report has always printed them.
pub struct Surfaces<'a> {
    report: Option<(&'a Model, &'a Corners)>,
}

impl<'a> Surfaces<'a> {
    /// The surfaces of `corners` (an empty list without a model and its corners).
    pub fn new(report: Option<(&'a Model, &'a Corners)>) -> Surfaces<'a> {
        Surfaces { report }
    }
}

impl Serialize for Surfaces<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let Some((model, corners)) = self.report else {
            return serializer.collect_seq(std::iter::empty::<()>());
        };
        serializer.collect_seq(
            corners
                .layouts
                .iter()
                .map(|layout| SurfaceJson { model, layout }),
        )
    }
}

struct SurfaceJson<'a> {
    model: &'a Model,
    layout: &'a Layout,
}

#[derive(Serialize)]
struct VertexJson<'a> {
    vertex: &'a str,
}

#[derive(Serialize)]
struct PieceJson<'a> {
    curve: &'a str,
    reversed: bool,
}

#[derive(Serialize)]
struct SideJson<'a> {
    from: &'a str,
    pieces: Vec<PieceJson<'a>>,
    to: &'a str,
}

#[derive(Serialize)]
struct QualityJson {
    corner_angle: f64,
    interval_ratio: f64,
    total: f64,
    turn_angle: f64,
}

#[derive(Serialize)]
struct ShiftedJson {
    improvement: f64,
    moves: u32,
    quality_before: f64,
}

#[derive(Serialize)]
struct LoopUseJson<'a> {
    curve: &'a str,
    direction: &'a str,
    reversed: bool,
    #[serde(rename = "type")]
    kind: &'a str,
    vertex: &'a str,
}

#[derive(Serialize)]
struct CandidateJson<'a> {
    feasible: bool,
    note: &'a str,
    scheme: &'a str,
}

#[derive(Serialize)]
struct AutoJson<'a> {
    candidates: Vec<CandidateJson<'a>>,
    map_quality: Option<f64>,
    threshold: f64,
    why: &'a str,
}

/// One surface's object, keys in alphabetical order.
#[derive(Serialize)]
struct SurfaceFields<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    auto: Option<AutoJson<'a>>,
    corners: Vec<VertexJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    loops: Option<Vec<Vec<LoopUseJson<'a>>>>,
    method: Option<&'a str>,
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    provable_case: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    provisional: Option<&'a str>,
    quality: Option<QualityJson>,
    scheme: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    shifted: Option<ShiftedJson>,
    sides: Vec<SideJson<'a>>,
}

impl Serialize for SurfaceJson<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (model, layout) = (self.model, self.layout);
        let surface = model.surface(layout.surface);
        let vertex = |p: usize| model.vertex(surface.outer.uses[p].start).name.as_str();
        let uses = &surface.outer.uses;
        let n = uses.len();
        let sides = layout
            .sides(n)
            .iter()
            .map(|side| SideJson {
                from: vertex(side.first % n),
                pieces: (0..side.len)
                    .map(|k| {
                        let u = &uses[(side.first + k) % n];
                        PieceJson {
                            curve: model.curve(u.curve).name.as_str(),
                            reversed: u.reversed,
                        }
                    })
                    .collect(),
                to: vertex((side.first + side.len) % n),
            })
            .collect();
        let total = quality(layout).map(|q| q.total());
        let loops = match &layout.kind {
            LayoutKind::Submap { typing } => Some(
                surface
                    .loops()
                    .enumerate()
                    .map(|(l, lp)| {
                        lp.uses
                            .iter()
                            .enumerate()
                            .map(|(i, u)| LoopUseJson {
                                curve: model.curve(u.curve).name.as_str(),
                                direction: typing.directions[l][i].as_str(),
                                reversed: u.reversed,
                                kind: typing.vertex_types[l][i].as_str(),
                                vertex: model.vertex(u.start).name.as_str(),
                            })
                            .collect()
                    })
                    .collect(),
            ),
            _ => None,
        };
        SurfaceFields {
            auto: layout.auto.as_ref().map(|auto| AutoJson {
                candidates: auto
                    .candidates
                    .iter()
                    .map(|c| CandidateJson {
                        feasible: c.feasible,
                        note: &c.note,
                        scheme: c.scheme.as_str(),
                    })
                    .collect(),
                map_quality: auto.map_quality.map(round),
                threshold: auto.threshold,
                why: &auto.why,
            }),
            corners: corner_positions(layout)
                .iter()
                .map(|&p| VertexJson { vertex: vertex(p) })
                .collect(),
            loops,
            method: layout.method.map(|m| m.as_str()),
            name: &surface.name,
            provable_case: layout
                .method
                .and_then(|m| m.provable_case())
                .map(|c| c.as_str()),
            provisional: layout.provisional.map(|p| p.describe()),
            quality: quality(layout).map(|q| QualityJson {
                corner_angle: round(q.corner_angle),
                interval_ratio: round(q.interval_ratio),
                total: round(q.total()),
                turn_angle: round(q.turn_angle),
            }),
            scheme: layout.scheme.as_str(),
            shifted: layout
                .method
                .and_then(|m| m.shift())
                .zip(total)
                .map(|(shift, total)| ShiftedJson {
                    improvement: round(shift.before - total),
                    moves: shift.moves,
                    quality_before: round(shift.before),
                }),
            sides,
        }
        .serialize(serializer)
    }
}
