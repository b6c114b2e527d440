//! The self-contained MILP that the LP and MPS exports write.
//!
//! In: the interval [`Problem`] (every rule meshc enforces, with origins), the [`Model`] (names
//! for columns, rows and comments) and the [`Source`] (line numbers). Out: a [`Formulation`] —
//! named columns with bounds, named rows with comments, one linear objective — that
//! [`super::lp`] and [`super::mps`] only render. Any MILP solver's optimum of it is a valid
//! interval assignment; `docs/lp.md` documents the model.
//!
//! * Every problem variable is an integer column `c_<curve>` (pieces of a curve split by
//!   mesh-node corners: `p_<curve>_<k>`) with the problem's bounds; hard counts fix both.
//! * Each row `Σ c·x REL k` is written as it is; an even row becomes `Σ c·x − 2·k_<row> = k`
//!   with a free integer `k_<row>`.
//! * The objective is the relative measure: each soft curve gets a continuous `d_<curve>` with
//!   `g·d ≥ x − g` and `g·d ≥ g − x` (so `d ≥ |x − g| / g`), `max_dev ≥ d` for every one, and
//!   the file minimises `W·max_dev + Σ d` with `W = 10^(6 + digits(n))` for `n` soft curves
//!   (the same as `max_dev + ε·Σ d` with `ε = 1/W`). Since `n/W ≤ 10⁻⁶`, the optimum's largest
//!   deviation is meshc's unless another achievable largest deviation lies within a factor
//!   `1 + 10⁻⁶` of it; the sum only pulls the other curves towards their goals.
//!
//! Names: columns carry a prefix per kind (`c_`, `p_`, `k_`, `d_`) followed by the user's name,
//! so they never read as a number (`e1`), a keyword (`free`, `inf`, `st`) or each other; rows
//! are named after their origin (`plate_side0_eq_side2`, `plate_pave_even`, `con_line12`) and
//! get an `r_` prefix when such a name would look like a number or a keyword. Every name is
//! checked against all names given before it; a clash gets `_2`, `_3`, ... . Names are at most
//! [`MAX_NAME`] bytes (the CPLEX LP limit).

use crate::intervals::problem::{Cause, Problem, RowRelation, VarKind};
use crate::model::Model;
use crate::source::Source;
use std::collections::BTreeSet;
use std::fmt;

/// The longest name any LP reader must accept.
pub const MAX_NAME: usize = 255;

/// The name of the largest-deviation column.
pub const MAX_DEVIATION: &str = "max_dev";
/// The name of the objective row.
pub const OBJECTIVE: &str = "obj";

/// A coefficient or bound: an exact integer or a decimal goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Num {
    Int(i64),
    /// Printed as the shortest decimal that reads back as the same `f64` (never with an
    /// exponent: some LP readers take `1e5` for a name).
    Real(f64),
}

impl Num {
    pub fn is_negative(self) -> bool {
        match self {
            Num::Int(i) => i < 0,
            Num::Real(r) => r < 0.0,
        }
    }

    pub fn abs(self) -> Num {
        match self {
            Num::Int(i) => Num::Int(i.saturating_abs()),
            Num::Real(r) => Num::Real(r.abs()),
        }
    }

    pub fn is_one(self) -> bool {
        matches!(self, Num::Int(1)) || matches!(self, Num::Real(r) if r == 1.0)
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Num::Int(i) => write!(f, "{i}"),
            // Rust prints f64 in plain positional notation, shortest round-trip digits.
            Num::Real(r) => write!(f, "{r}"),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    pub integer: bool,
    /// `None` is −∞.
    pub lower: Option<Num>,
    /// `None` is +∞.
    pub upper: Option<Num>,
    /// What the column stands for, in the user's words.
    pub comment: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    Eq,
    Le,
    Ge,
}

impl Sense {
    pub fn lp(self) -> &'static str {
        match self {
            Sense::Eq => "=",
            Sense::Le => "<=",
            Sense::Ge => ">=",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct LinearRow {
    pub name: String,
    /// Coefficient and column index; may be empty (a row that fails as written, `0 = 3`).
    pub terms: Vec<(Num, usize)>,
    pub sense: Sense,
    pub rhs: Num,
    /// Why the row exists, in the user's words.
    pub comment: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Formulation {
    /// Lines that open the file (what it is, the objective, how to solve it).
    pub header: Vec<String>,
    pub columns: Vec<Column>,
    pub rows: Vec<LinearRow>,
    /// Minimised.
    pub objective: Vec<(Num, usize)>,
    /// The column of each problem variable, in problem order.
    pub variable_columns: Vec<usize>,
}

impl Formulation {
    /// The column name of each problem variable (what a solver's solution is keyed by).
    pub fn variable_names(&self) -> Vec<&str> {
        self.variable_columns
            .iter()
            .map(|&c| self.columns[c].name.as_str())
            .collect()
    }
}

/// Hands out names that are unique, bounded and safe for LP readers.
struct Names {
    used: BTreeSet<String>,
}

/// Words that LP readers take as section keywords or infinities (compared case-insensitively).
const RESERVED: &[&str] = &[
    "bin", "binaries", "binary", "bound", "bounds", "end", "free", "gen", "general", "generals",
    "inf", "infinity", "integer", "integers", "max", "maximize", "maximum", "maximise", "min",
    "minimize", "minimum", "minimise", "nan", "s.t.", "semi", "semis", "st", "st.", "subject",
    "such", "sos",
];

/// Whether a reader could take `name` for something other than a name: a keyword, an
/// infinity, or (starting with `e`/`E` and a digit, or with a digit or `.`) part of a number.
pub fn looks_special(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    let b = lower.as_bytes();
    RESERVED.contains(&lower.as_str())
        || b.is_empty()
        || b[0].is_ascii_digit()
        || b[0] == b'.'
        || (b[0] == b'e'
            && b.get(1)
                .is_some_and(|c| c.is_ascii_digit() || *c == b'+' || *c == b'-'))
}

impl Names {
    fn new() -> Names {
        let mut used = BTreeSet::new();
        used.insert(OBJECTIVE.to_string());
        used.insert(MAX_DEVIATION.to_string());
        Names { used }
    }

    /// A unique name from `wanted`: characters outside `[A-Za-z0-9_]` become `_`, a name a
    /// reader could misread gets `fallback_prefix`, a long one is cut, a taken one numbered.
    fn give(&mut self, wanted: &str, fallback_prefix: &str) -> String {
        let mut base: String = wanted
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if looks_special(&base) {
            base = format!("{fallback_prefix}{base}");
        }
        // Leave room for a `_NNNNNN` suffix.
        let cut = MAX_NAME - 8;
        if base.len() > cut {
            base.truncate(cut);
        }
        let mut name = base.clone();
        let mut k = 2;
        while self.used.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        self.used.insert(name.clone());
        name
    }
}

/// How many decimal digits `n` has (1 for 0).
fn digits(mut n: usize) -> u32 {
    let mut d = 1;
    while n >= 10 {
        n /= 10;
        d += 1;
    }
    d
}

/// The weight of `max_dev` against the sum of deviations: `W = 10^(6 + digits(n))` for `n` soft
/// curves, so `n / W ≤ 10⁻⁶`. (Weighting the maximum up rather than the sum down keeps every
/// objective coefficient at least 1, well above solvers' dual tolerances, so the sum really
/// does pull the other curves to their goals.)
pub fn max_weight(soft_curves: usize) -> i64 {
    10i64.pow(6 + digits(soft_curves))
}

/// What a row is for and what it is called, from its origin.
fn describe(model: &Model, source: &Source, cause: &Cause) -> (String, String) {
    let curve = |c: crate::model::CurveId| {
        model
            .curves
            .get(c.0)
            .map_or("?".to_string(), |c| c.name.clone())
    };
    let surface = |s: crate::model::SurfaceId| {
        model
            .surfaces
            .get(s.0)
            .map_or("?".to_string(), |s| s.name.clone())
    };
    match cause {
        Cause::Hard { curve: c } => (
            format!("{}_hard", curve(*c)),
            format!("curve `{}` is hard-set", curve(*c)),
        ),
        Cause::Min { curve: c } | Cause::DefaultMin { curve: c } => (
            format!("{}_min", curve(*c)),
            format!("lower bound of curve `{}`", curve(*c)),
        ),
        Cause::Max { curve: c } => (
            format!("{}_max", curve(*c)),
            format!("upper bound of curve `{}`", curve(*c)),
        ),
        Cause::Even { curve: c } => (
            format!("{}_even", curve(*c)),
            format!("curve `{}` is even", curve(*c)),
        ),
        Cause::MapOpposite { surface: s, sides } => (
            format!("{}_side{}_eq_side{}", surface(*s), sides.0, sides.1),
            format!(
                "mapped surface `{}`: side {} equals side {}",
                surface(*s),
                sides.0,
                sides.1
            ),
        ),
        Cause::TriangleParity { surface: s } => (
            format!("{}_triangle_even", surface(*s)),
            format!(
                "triangle surface `{}`: the three sides sum to an even number",
                surface(*s)
            ),
        ),
        Cause::TriangleInequality { surface: s, side } => (
            format!("{}_side{side}_le_others", surface(*s)),
            format!(
                "triangle surface `{}`: side {side} is at most the other two minus 2",
                surface(*s)
            ),
        ),
        Cause::PaveParity { surface: s } => (
            format!("{}_pave_even", surface(*s)),
            format!(
                "paved surface `{}`: all loops together are even",
                surface(*s)
            ),
        ),
        Cause::PaveLoopMinimum { surface: s, index } => (
            format!("{}_loop{index}_min3", surface(*s)),
            format!(
                "paved surface `{}`: loop {index} has at least 3 intervals",
                surface(*s)
            ),
        ),
        Cause::PaveDiskMinimum { surface: s } => (
            format!("{}_min4", surface(*s)),
            format!(
                "paved surface `{}` without holes has at least 4 intervals",
                surface(*s)
            ),
        ),
        Cause::Constrain { index } => {
            let line = model
                .constraints
                .get(*index)
                .map_or(0, |c| source.line_col(c.span.start).line);
            (
                format!("con_line{line}"),
                format!("`constrain` on line {line}"),
            )
        }
        Cause::HexableEven {
            volume,
            surface: s,
            curve: c,
        } => {
            let v = model
                .volumes
                .get(volume.0)
                .map_or("?".to_string(), |v| v.name.clone());
            (
                format!("{v}_{}_even", curve(*c)),
                format!(
                    "hexable volume `{v}`: curve `{}` of surface `{}` is even",
                    curve(*c),
                    surface(*s)
                ),
            )
        }
        Cause::PieceSum { curve: c } => (
            format!("{}_pieces", curve(*c)),
            format!("the pieces of curve `{}` add up to it", curve(*c)),
        ),
    }
}

/// Build the MILP for a problem.
pub fn build(model: &Model, source: &Source, problem: &Problem) -> Formulation {
    let mut names = Names::new();
    let mut columns: Vec<Column> = Vec::new();
    let curve_name = |c: crate::model::CurveId| {
        model
            .curves
            .get(c.0)
            .map_or("?".to_string(), |c| c.name.clone())
    };
    // Columns of the problem's variables first, in problem order.
    let mut variable_columns = Vec::with_capacity(problem.variables.len());
    for v in &problem.variables {
        let (wanted, what) = match v.kind {
            VarKind::Curve(c) => (
                format!("c_{}", curve_name(c)),
                format!("intervals of curve `{}`", curve_name(c)),
            ),
            VarKind::Piece { curve, index } => (
                format!("p_{}_{index}", curve_name(curve)),
                format!(
                    "intervals of piece {index} of curve `{}`",
                    curve_name(curve)
                ),
            ),
        };
        let comment = match &v.goal {
            Some(g) => format!("{what}, soft goal {}", Num::Real(g.value)),
            None if v.upper.as_ref().is_some_and(|u| u.value == v.lower.value) => {
                format!("{what}, hard {}", v.lower.value)
            }
            None => format!("{what}, no goal"),
        };
        variable_columns.push(columns.len());
        columns.push(Column {
            name: names.give(&wanted, "c_"),
            integer: true,
            lower: Some(Num::Int(v.lower.value)),
            upper: v.upper.as_ref().map(|b| Num::Int(b.value)),
            comment,
        });
    }
    let mut rows: Vec<LinearRow> = Vec::new();
    for row in &problem.rows {
        let (wanted, what) = describe(model, source, &row.origin.cause);
        let name = names.give(&wanted, "r_");
        let mut terms: Vec<(Num, usize)> = row
            .terms
            .iter()
            .map(|&(c, v)| (Num::Int(c), variable_columns[v.0]))
            .collect();
        let sense = match row.relation {
            RowRelation::Eq | RowRelation::Even => Sense::Eq,
            RowRelation::Le => Sense::Le,
            RowRelation::Ge => Sense::Ge,
        };
        if row.relation == RowRelation::Even {
            let slack = columns.len();
            columns.push(Column {
                name: names.give(&format!("k_{name}"), "k_"),
                integer: true,
                lower: None,
                upper: None,
                comment: format!("half of the even sum of row {name}"),
            });
            terms.push((Num::Int(-2), slack));
        }
        rows.push(LinearRow {
            name,
            terms,
            sense,
            rhs: Num::Int(row.constant),
            comment: what,
        });
    }
    // The objective: max_dev + ε Σ d.
    let soft: Vec<usize> = (0..problem.variables.len())
        .filter(|&i| problem.variables[i].goal.is_some())
        .collect();
    let max_dev = columns.len();
    columns.push(Column {
        name: MAX_DEVIATION.to_string(),
        integer: false,
        lower: Some(Num::Int(0)),
        upper: None,
        comment: "the largest relative deviation |x - g| / g of any soft curve".to_string(),
    });
    let weight = max_weight(soft.len());
    let mut objective = vec![(Num::Int(weight), max_dev)];
    for &i in &soft {
        let v = &problem.variables[i];
        let Some(goal) = &v.goal else { continue };
        let g = Num::Real(goal.value);
        let x = variable_columns[i];
        let base = columns[x].name.trim_start_matches("c_").to_string();
        let d = columns.len();
        columns.push(Column {
            name: names.give(&format!("d_{base}"), "d_"),
            integer: false,
            lower: Some(Num::Int(0)),
            upper: None,
            comment: format!(
                "relative deviation of {} from its goal {g}",
                columns[x].name
            ),
        });
        let user = match v.kind {
            VarKind::Curve(c) => format!("curve `{}`", curve_name(c)),
            VarKind::Piece { curve, index } => {
                format!("piece {index} of curve `{}`", curve_name(curve))
            }
        };
        let over = names.give(&format!("{base}_over"), "r_");
        rows.push(LinearRow {
            name: over,
            terms: vec![(Num::Int(1), x), (Num::Real(-goal.value), d)],
            sense: Sense::Le,
            rhs: g,
            comment: format!("{user}: g*d >= x - g, goal g = {g}"),
        });
        let under = names.give(&format!("{base}_under"), "r_");
        rows.push(LinearRow {
            name: under,
            terms: vec![(Num::Int(1), x), (g, d)],
            sense: Sense::Ge,
            rhs: g,
            comment: format!("{user}: g*d >= g - x"),
        });
        let bound = names.give(&format!("{base}_within_max"), "r_");
        rows.push(LinearRow {
            name: bound,
            terms: vec![(Num::Int(1), max_dev), (Num::Int(-1), d)],
            sense: Sense::Ge,
            rhs: Num::Int(0),
            comment: format!("{user}: max_dev >= d"),
        });
        objective.push((Num::Int(1), d));
    }
    let header = vec![
        "meshc interval assignment as a mixed-integer linear program".to_string(),
        format!("source: {}", source.name),
        "integer columns c_<curve>: intervals per curve; k_<row>: half of an even sum".to_string(),
        "continuous d_<curve> >= |x - g| / g for each soft curve, max_dev >= every d".to_string(),
        format!(
            "objective: minimise {weight} max_dev + (sum of d) over {} soft curves (relative measure)",
            soft.len()
        ),
        "any optimum is a valid assignment; solve with a relative MIP gap of 0 for meshc's largest deviation".to_string(),
    ];
    Formulation {
        header,
        columns,
        rows,
        objective,
        variable_columns,
    }
}
