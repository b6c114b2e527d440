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
use serde_json::{json, Value};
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

/// The JSON report: `[{"name", "scheme", "method", "corners", "sides", "quality", "auto"}]`.
pub fn json(model: &Model, corners: &Corners) -> Value {
    let surfaces: Vec<Value> = corners
        .layouts
        .iter()
        .map(|layout| {
            let surface = model.surface(layout.surface);
            let corners: Vec<Value> = corner_positions(layout)
                .iter()
                .map(|&p| json!({"vertex": model.vertex(surface.outer.uses[p].start).name}))
                .collect();
            let sides: Vec<Value> = sides(model, layout)
                .iter()
                .map(|s| {
                    let pieces: Vec<Value> = s
                        .curves
                        .iter()
                        .map(|(name, rev)| json!({"curve": name, "reversed": rev}))
                        .collect();
                    json!({"from": s.from, "to": s.to, "pieces": pieces})
                })
                .collect();
            let total = quality(layout).map(|q| q.total());
            let quality = quality(layout).map(|q| {
                json!({
                    "total": round(q.total()),
                    "corner_angle": round(q.corner_angle),
                    "turn_angle": round(q.turn_angle),
                    "interval_ratio": round(q.interval_ratio),
                })
            });
            let mut v = json!({
                "name": surface.name,
                "scheme": layout.scheme.as_str(),
                "method": layout.method.map(|m| m.as_str()),
                "corners": corners,
                "sides": sides,
                "quality": quality,
            });
            if let Some(p) = layout.provisional {
                v["provisional"] = json!(p.describe());
            }
            if let Some(case) = layout.method.and_then(|m| m.provable_case()) {
                v["provable_case"] = json!(case.as_str());
            }
            if let (Some(shift), Some(total)) = (layout.method.and_then(|m| m.shift()), total) {
                v["shifted"] = json!({
                    "moves": shift.moves,
                    "quality_before": round(shift.before),
                    "improvement": round(shift.before - total),
                });
            }
            if let LayoutKind::Submap { typing } = &layout.kind {
                let loops: Vec<Value> = surface
                    .loops()
                    .enumerate()
                    .map(|(l, lp)| {
                        let uses: Vec<Value> = lp
                            .uses
                            .iter()
                            .enumerate()
                            .map(|(i, u)| {
                                json!({
                                    "vertex": model.vertex(u.start).name,
                                    "type": typing.vertex_types[l][i].as_str(),
                                    "curve": model.curve(u.curve).name,
                                    "reversed": u.reversed,
                                    "direction": typing.directions[l][i].as_str(),
                                })
                            })
                            .collect();
                        Value::Array(uses)
                    })
                    .collect();
                v["loops"] = Value::Array(loops);
            }
            if let Some(auto) = &layout.auto {
                let candidates: Vec<Value> = auto
                    .candidates
                    .iter()
                    .map(|c| json!({"scheme": c.scheme.as_str(), "feasible": c.feasible, "note": c.note}))
                    .collect();
                v["auto"] = json!({
                    "why": auto.why,
                    "map_quality": auto.map_quality.map(round),
                    "threshold": auto.threshold,
                    "candidates": candidates,
                });
            }
            v
        })
        .collect();
    Value::Array(surfaces)
}
