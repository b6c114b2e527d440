//! Topology: walking loops, the vertex–curve graph, and coupled components.
//!
//! In: curve references of a `loop`/`hole` (already bound to curves with ends), the model's
//! curves and vertices. Out: the loop as [`CurveUse`]s in walking order, or E0203 labelling the
//! gap; the petgraph graph (vertices are nodes, curves with geometry are edges); and the
//! [`Component`]s of curves whose interval counts are coupled.
//!
//! Walking rule (the language's): the first curve runs forward unless written `-name`, or unless
//! only its backward direction connects to the second curve (then it runs backwards); each
//! next curve runs in whichever direction continues from where the previous one ended (`-name`
//! forces backwards); the last must end where the first started.

use super::{Component, Curve, CurveId, CurveUse, LoopKind, Model, SurfaceId, Vertex, VertexId};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;
use petgraph::graph::UnGraph;
use petgraph::unionfind::UnionFind;

/// A curve named in a loop, bound to its curve.
#[derive(Debug, Clone, Copy)]
pub struct BoundRef {
    pub curve: CurveId,
    /// Written `-name`.
    pub forced_reverse: bool,
    pub span: Span,
}

fn loop_word(kind: LoopKind) -> &'static str {
    match kind {
        LoopKind::Outer => "loop",
        LoopKind::Hole => "hole",
    }
}

/// Walk one loop. Every referenced curve must have ends (the caller reports E0206 first).
/// `ends[i]` is curve i's ends: a compact copy of the curves' `ends`, since the walk of a large
/// model is bound by memory traffic; `curves` is read only for messages. With `search_all`, a
/// loop that fails to close gets a help naming a curve of the model that would close it (a
/// scan of every curve, so the caller limits how often it asks).
pub fn walk(
    surface: &str,
    kind: LoopKind,
    refs: &[BoundRef],
    ends_of: &[Option<(VertexId, VertexId)>],
    curves: &[Curve],
    vertices: &[Vertex],
    search_all: bool,
) -> Result<Vec<CurveUse>, Box<Diagnostic>> {
    let ends = |r: &BoundRef| ends_of[r.curve.0].expect("caller checked the ends");
    let vname = |v: VertexId| vertices[v.0].name.as_str();
    let cname = |r: &BoundRef| curves[r.curve.0].name.as_str();
    let gap = |message_span: Span, label: String| {
        Diagnostic::at(
            Code::E0203,
            format!("{} of surface `{surface}` does not close", loop_word(kind)),
            message_span,
            label,
        )
    };
    let Some(first) = refs.first() else {
        return Ok(Vec::new());
    };
    let (f0, t0) = ends(first);
    let first_reversed = first.forced_reverse
        || refs.get(1).is_some_and(|second| {
            let leaves = |v: VertexId| {
                let (f, t) = ends(second);
                t == v || (!second.forced_reverse && f == v)
            };
            !leaves(t0) && leaves(f0)
        });
    let start = if first_reversed { t0 } else { f0 };
    let mut at = if first_reversed { f0 } else { t0 };
    let new_use = |r: &BoundRef, reversed: bool, start: VertexId| CurveUse {
        curve: r.curve,
        reversed,
        span: r.span,
        start,
        angle: 0.0,
        angle_span: None,
        turning: 0.0,
    };
    let mut uses = Vec::with_capacity(refs.len());
    uses.push(new_use(first, first_reversed, start));
    for (i, r) in refs.iter().enumerate().skip(1) {
        let (f, t) = ends(r);
        let reversed = if r.forced_reverse {
            (t == at).then_some(true)
        } else if f == at {
            Some(false)
        } else if t == at {
            Some(true)
        } else {
            None
        };
        let Some(reversed) = reversed else {
            let prev = &refs[i - 1];
            let name = cname(r);
            let (label, help) = if r.forced_reverse && f == at {
                (
                    format!("`-{name}` walks `{name}` backwards, from `{}`", vname(t)),
                    format!("remove the `-`: `{name}` already starts at `{}`", vname(at)),
                )
            } else {
                let label = format!(
                    "`{name}` runs between `{}` and `{}`, not from `{}`",
                    vname(f),
                    vname(t),
                    vname(at)
                );
                let continues = refs[i + 1..].iter().find(|r| {
                    let (a, b) = ends(r);
                    a == at || b == at
                });
                let help = if let Some(next) = continues {
                    format!(
                        "`{}` continues from `{}`: list the curves in order around the loop",
                        cname(next),
                        vname(at)
                    )
                } else {
                    "list the curves in order around the loop, each starting where the previous one ends"
                        .to_string()
                };
                (label, help)
            };
            return Err(Box::new(
                gap(r.span, label)
                    .with_secondary(prev.span, format!("ends at vertex `{}`", vname(at)))
                    .with_help(help),
            ));
        };
        uses.push(new_use(r, reversed, at));
        at = if reversed { f } else { t };
    }
    if at != start {
        let last = refs.last().expect("not empty");
        let closing = search_all
            .then(|| {
                // A curve between the loose ends that the loop does not already use.
                (0..ends_of.len()).find(|&c| {
                    let e = ends_of[c];
                    (e == Some((at, start)) || e == Some((start, at)))
                        && !refs.iter().any(|r| r.curve.0 == c)
                })
            })
            .flatten();
        let help = if let Some(c) = closing {
            format!(
                "add `{}` to the {}: it runs between `{}` and `{}`",
                curves[c].name,
                loop_word(kind),
                vname(at),
                vname(start)
            )
        } else if refs.len() == 1 {
            "a loop of one curve needs a closed curve: a `circle`, or `via` points back to its start"
                .to_string()
        } else {
            format!(
                "add a curve from `{}` to `{}`, or reorder the curves",
                vname(at),
                vname(start)
            )
        };
        let d = gap(last.span, format!("ends at vertex `{}`", vname(at)));
        let d = if refs.len() > 1 {
            d.with_secondary(
                first.span,
                format!(
                    "the {} starts at vertex `{}`",
                    loop_word(kind),
                    vname(start)
                ),
            )
        } else {
            d
        };
        return Err(Box::new(d.with_help(help)));
    }
    Ok(uses)
}

/// The graph of the model: node i is vertex i, each curve with ends is an edge.
pub fn graph(vertices: &[Vertex], curves: &[Curve]) -> UnGraph<VertexId, CurveId> {
    let mut g = UnGraph::with_capacity(vertices.len(), curves.len());
    for i in 0..vertices.len() {
        g.add_node(VertexId(i));
    }
    for (i, c) in curves.iter().enumerate() {
        if let Some((a, b)) = c.ends {
            g.add_edge(
                petgraph::graph::NodeIndex::new(a.0),
                petgraph::graph::NodeIndex::new(b.0),
                CurveId(i),
            );
        }
    }
    g
}

/// Curves coupled through a surface (all curves of its loops), a volume (all curves of its
/// surfaces) or a `constrain`. Every curve is in exactly one component; components are sorted
/// by their first curve, curves and surfaces ascending.
pub fn components(model: &Model) -> Vec<Component> {
    let n = model.curves.len();
    let mut uf: UnionFind<usize> = UnionFind::new(n);
    let mut join = |ids: &mut dyn Iterator<Item = CurveId>| {
        if let Some(first) = ids.next() {
            for c in ids {
                uf.union(first.0, c.0);
            }
        }
    };
    for s in &model.surfaces {
        join(&mut s.loops().flat_map(|l| l.uses.iter().map(|u| u.curve)));
    }
    for v in &model.volumes {
        join(&mut v.surfaces.iter().flat_map(|&s| {
            model.surfaces[s.0]
                .loops()
                .flat_map(|l| l.uses.iter().map(|u| u.curve))
        }));
    }
    for c in &model.constraints {
        join(&mut c.terms.iter().map(|&(_, id)| id));
    }
    let labels = uf.into_labeling();
    // Component index per label, in order of first curve.
    let mut index_of = vec![usize::MAX; n];
    let mut out: Vec<Component> = Vec::new();
    for (curve, &label) in labels.iter().enumerate() {
        if index_of[label] == usize::MAX {
            index_of[label] = out.len();
            out.push(Component::default());
        }
        out[index_of[label]].curves.push(CurveId(curve));
    }
    for (i, s) in model.surfaces.iter().enumerate() {
        if let Some(u) = s.outer.uses.first() {
            out[index_of[labels[u.curve.0]]].surfaces.push(SurfaceId(i));
        }
    }
    out
}
