//! Corner picking: which loop vertices become the corners of each surface's primitive.
//!
//! In: a [`Model`](crate::model::Model) and [`CornerOptions`]. Out: [`Corners`], one
//! [`Layout`] per surface (same order as `model.surfaces`), or diagnostics (exit 3 when a pinned
//! or forced choice is infeasible). Interval assignment turns each layout into constraints.
//!
//! The algorithms work on a [`view::LoopView`] (angles, turning and interval data of one loop),
//! never on the model: [`pick()`] builds the views, runs the chosen strategy per surface and turns
//! failures into diagnostics.
//!
//! | file | what |
//! |---|---|
//! | `view.rs` | loop view, per-curve [`view::Count`], additive [`view::Tally`], feasibility of two sides |
//! | `quality.rs` | the paper's three functions, the full quality of a choice |
//! | `heuristic.rs` | the two O(n²) passes of §2.1 |
//! | `exhaustive.rs` | exhaustive search below nine curves; the bounded fallback search |
//! | `provable.rs` | §2.2: a feasible choice whenever one exists, by the number of soft curves |
//! | `shift.rs` | incremental shifting: one or two corners at a time while the quality improves |
//! | `smallest_angle.rs` | the baseline the paper replaced |
//! | `submap.rs` | submap vertex types, logical directions, equal-sum pairs |
//! | `triangle.rs` | triangle corners: quality, the triangle rules, search |
//! | `nodes.rs` | corners on mesh nodes: the piece plan before assignment, node positions after |
//! | `tfi.rs` | the transfinite (Coons) patch of a mapped surface as gmsh builds it; cell quality |
//! | `pick/mod.rs` | per-model and per-surface picking: strategy, the map search paths |
//! | `pick/pins.rs`, `pick/map.rs`, `pick/triangle.rs`, `pick/submap.rs` | per scheme: pins, the layout |
//! | `pick/auto.rs` | `auto`: each candidate scheme checked on its own rules, the choice and why; its thresholds |
//! | `pick/infeasible.rs` | the wording of the corner stage's infeasibility errors (E0402, E0403) |
//! | `pick/surface_fixes.rs` | the fixes those errors offer, each checked on the surface first |
//! | `report.rs` | `meshc corners` output (text and JSON) |
//! | `revisit.rs` | whole-model feasibility: `auto` surfaces of an infeasible explanation choose again |
//! | `avoid.rs` | `solve --avoid-map`: maps `auto` gives up from the start, measured by another tool |

pub mod avoid;
pub mod exhaustive;
pub mod heuristic;
pub mod nodes;
#[cfg(test)]
mod paper_tests;
mod pick;
pub mod provable;
pub mod quality;
pub mod report;
pub mod revisit;
pub mod shift;
pub mod smallest_angle;
pub mod submap;
pub mod tfi;
pub mod triangle;
pub mod view;

pub use pick::{
    pick, pick_each, pick_map, pick_map_unshifted, pick_surface, MapPick, AUTO_MAP_THRESHOLD,
    AUTO_MIN_SINE, AUTO_TRIANGLE_THRESHOLD, MAX_CORNER_SETS, MAX_ROUNDS, STRAIGHT_TOLERANCE,
};

use crate::model::SurfaceId;
use crate::syntax::ast::Scheme;

/// `--corners`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Strategy {
    /// Exhaustive below nine curves, else the heuristic, else (nothing feasible) the provable
    /// path of §2.2; then incremental shifting.
    #[default]
    Auto,
    /// The heuristic, then the bounded fallback search, at any size; then shifting.
    Heuristic,
    /// Every choice (up to `exhaustive::EXHAUSTIVE_LIMIT`, else the heuristic with a warning).
    Exhaustive,
    /// The provable path of §2.2 ([`provable`]) at any size, then shifting.
    Provable,
    /// The four smallest interior angles, ties in loop order.
    SmallestAngle,
}

#[derive(Debug, Clone, Default)]
pub struct CornerOptions {
    pub strategy: Strategy,
    /// `meshc solve --avoid-map` and `--avoid-scheme`: map corner sets, whole maps and other
    /// schemes that `auto` surfaces give up from the start, as if gmsh's mesh of them had
    /// failed (`avoid::avoided`).
    pub avoid: Vec<Avoid>,
}

/// One `--avoid-map SURFACE[=V1,V2,V3,V4]`: the map of `surface` on those four corners (by
/// vertex name), or with no corners the whole map, is not `auto`'s choice; or one
/// `--avoid-scheme SURFACE=SCHEME`: that scheme (`triangle` or `submap`, no corners) is not. A
/// tool that measured the mesh on geometry meshc does not have (the gmsh bridge, on the CAD
/// face) passes it back.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Avoid {
    pub surface: String,
    pub scheme: Scheme,
    pub corners: Vec<String>,
}

/// The quality of a corner choice, broken into the paper's three terms (smaller is better).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Quality {
    pub corner_angle: f64,
    pub turn_angle: f64,
    pub interval_ratio: f64,
}

impl Quality {
    pub fn total(&self) -> f64 {
        self.corner_angle + self.turn_angle + self.interval_ratio
    }
}

/// A side of a primitive: consecutive uses of the outer loop, `first..first+len` (cyclic).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Side {
    pub first: usize,
    pub len: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub enum LayoutKind {
    /// Corner k sits at the start vertex of outer-loop use `corners[k]`; side k runs from
    /// corner k to corner k+1. Opposite sides (0,2) and (1,3) must have equal sums.
    Map {
        corners: [usize; 4],
        quality: Quality,
    },
    /// Three corners; sides a, b, c with a + b + c even and each ≤ the other two − 2.
    Triangle {
        corners: [usize; 3],
        quality: Quality,
    },
    /// Submap: every vertex of every loop typed, every use given a logical direction; per
    /// axis the uses running one way sum to the uses running the other ([`Layout::equal_sums`]).
    Submap { typing: submap::SubmapTyping },
    /// Map with its corners on mesh nodes (fewer than four usable vertices): each outer-loop
    /// use is split into pieces, the pieces make the four sides ([`nodes::PiecePlan`]); the
    /// node indices follow from the piece counts after assignment.
    NodeMap { plan: nodes::PiecePlan },
    /// Unstructured: every loop ≥ 3, total even, a disk ≥ 4.
    Pave,
}

/// How the corners of a layout were chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Every corner was pinned with `corners`.
    Pinned,
    /// Every choice was tried (fewer than nine curves, or `--corners exhaustive`).
    Exhaustive,
    /// The two-pass heuristic of §2.1.
    Heuristic,
    /// The heuristic found nothing feasible; a bounded search over all choices did.
    FallbackSearch,
    /// The provable path of §2.2, in the case named (`--corners provable`, or `auto` after the
    /// heuristic found nothing feasible).
    Provable(provable::Case),
    /// `from` found a feasible choice and incremental shifting ([`shift`]) improved it.
    Shifted { from: Origin, shift: ShiftGain },
    /// The smallest interior angles (`--corners smallest-angle`).
    SmallestAngle,
    /// Too many choices to try all: only the vertices with the best corner costs were combined
    /// (triangle, see `triangle::CANDIDATES`).
    BestCandidates,
    /// Too few usable vertices: four corners on mesh nodes, spread by turning
    /// ([`nodes::plan`]).
    MeshNodes,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Pinned => "pinned",
            Method::Exhaustive => "exhaustive",
            Method::Heuristic => "heuristic",
            Method::FallbackSearch => "fallback-search",
            Method::Provable(_) => "provable",
            Method::Shifted { from, .. } => from.method().as_str(),
            Method::SmallestAngle => "smallest-angle",
            Method::BestCandidates => "best-candidates",
            Method::MeshNodes => "mesh-nodes",
        }
    }
}

impl Method {
    /// The case of the provable path, if it chose the corners.
    pub fn provable_case(self) -> Option<provable::Case> {
        match self {
            Method::Provable(c) => Some(c),
            Method::Shifted { from, .. } => from.method().provable_case(),
            _ => None,
        }
    }

    /// What shifting changed, if it changed anything.
    pub fn shift(self) -> Option<ShiftGain> {
        match self {
            Method::Shifted { shift, .. } => Some(shift),
            _ => None,
        }
    }
}

/// The methods whose choice shifting improves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Origin {
    Heuristic,
    FallbackSearch,
    Provable(provable::Case),
}

impl Origin {
    pub fn method(self) -> Method {
        match self {
            Origin::Heuristic => Method::Heuristic,
            Origin::FallbackSearch => Method::FallbackSearch,
            Origin::Provable(c) => Method::Provable(c),
        }
    }
}

/// What shifting did to a choice: how many moves, and the total quality before them (the
/// quality after is the layout's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftGain {
    pub moves: u32,
    pub before: f64,
}

/// A stand-in used until the corner picking it stands for exists (issue 4 replaces each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Provisional {
    /// A `map` or `triangle` loop with too few vertices for its corners (a disk bounded by one
    /// circle) is paved until corners can sit on mesh nodes.
    TooFewVertices,
}

impl Provisional {
    /// What the stand-in does, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Provisional::TooFewVertices => {
                "paved for now: too few vertices, and corners on mesh nodes are not supported yet"
            }
        }
    }
}

/// Why `auto` chose the scheme it did (see `auto.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct AutoChoice {
    /// The total quality of the best feasible map choice, if there was one.
    pub map_quality: Option<f64>,
    /// Map was chosen when `map_quality <= threshold` (and its sides pass at most one reflex
    /// vertex).
    pub threshold: f64,
    /// Why this scheme, in one line for the report.
    pub why: String,
    /// The schemes examined, in the order they were: map, then submap, triangle and pave until
    /// one was good enough.
    pub candidates: Vec<AutoCandidate>,
}

/// A scheme, or one map corner set, that `auto` may no longer choose for a surface, and why
/// (`revisit.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct Excluded {
    pub scheme: Scheme,
    /// Only these map corners (outer-loop positions, sorted); `None`: the whole scheme.
    pub corners: Option<[usize; 4]>,
    pub why: String,
}

/// One scheme `auto` examined for a surface.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoCandidate {
    pub scheme: Scheme,
    /// Its rules can hold on this surface alone (hard counts, bounds and `even` included).
    pub feasible: bool,
    /// What was found, in words (`map corners score 7.380 > 5.0`).
    pub note: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub surface: SurfaceId,
    /// The scheme actually used (never `Auto`).
    pub scheme: Scheme,
    pub kind: LayoutKind,
    /// How the corners were chosen (`None` for pave).
    pub method: Option<Method>,
    /// Set when the surface's scheme was `auto`.
    pub auto: Option<AutoChoice>,
    /// Set when a stand-in produced this layout.
    pub provisional: Option<Provisional>,
}

impl Layout {
    /// The sides, in corner order (empty for pave, submap and node maps, whose sides are
    /// pieces).
    pub fn sides(&self, loop_len: usize) -> Vec<Side> {
        let corners: &[usize] = match &self.kind {
            LayoutKind::Map { corners, .. } => corners,
            LayoutKind::Triangle { corners, .. } => corners,
            LayoutKind::Pave | LayoutKind::Submap { .. } | LayoutKind::NodeMap { .. } => {
                return Vec::new()
            }
        };
        (0..corners.len())
            .map(|k| {
                let a = corners[k];
                let b = corners[(k + 1) % corners.len()];
                Side {
                    first: a,
                    len: (b + loop_len - a) % loop_len,
                }
            })
            .collect()
    }
}

impl Layout {
    /// For submap: the pairs of use lists whose interval sums must be equal (+i with −i, +j
    /// with −j); each use is (loop index, 0 = outer then the holes in order; position). Empty
    /// for the other kinds.
    pub fn equal_sums(&self) -> Vec<(Vec<submap::UseRef>, Vec<submap::UseRef>)> {
        match &self.kind {
            LayoutKind::Submap { typing } => typing.equal_sums(),
            _ => Vec::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Corners {
    pub layouts: Vec<Layout>,
}
