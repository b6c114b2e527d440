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

use crate::corners::{Corners, LayoutKind};
use crate::intervals::problem::{Cause, Problem, RowRelation, VarKind};
use crate::model::Model;
use crate::source::Source;
use compact_str::CompactString;
use std::fmt;
use std::hash::BuildHasher;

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
    // Names are inline up to 24 bytes (no allocation): a large model has hundreds of thousands.
    pub name: CompactString,
    pub integer: bool,
    /// `None` is −∞.
    pub lower: Option<Num>,
    /// `None` is +∞.
    pub upper: Option<Num>,
    /// What the column stands for, in the user's words ([`Formulation::comment`]).
    pub comment: Comment,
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
    pub name: CompactString,
    /// Coefficient and column index; may be empty (a row that fails as written, `0 = 3`).
    pub terms: Vec<(Num, usize)>,
    pub sense: Sense,
    pub rhs: Num,
    /// Why the row exists, in the user's words ([`Formulation::comment`]).
    pub comment: Comment,
}

/// A row's or column's comment, written out only as the file is (a large model has hundreds
/// of thousands: as text they were a quarter of the formulation). The indices are into the
/// [`Problem`] the formulation was built from, or into its own rows and columns.
#[derive(Debug, Clone, PartialEq)]
pub enum Comment {
    Text(Box<str>),
    Static(&'static str),
    /// Problem variable `i`: what it counts and its goal.
    Variable(u32),
    /// Problem row `i`: its origin.
    Row(u32),
    /// The slack of the even row `i` of the formulation.
    Slack(u32),
    /// The deviation column of problem variable `i`.
    Deviation(u32),
    /// The deviation rows of problem variable `i`.
    Over(u32),
    Under(u32),
    WithinMax(u32),
}

/// What the comments are written from.
#[derive(Debug, Clone, Copy)]
pub struct Context<'a> {
    pub model: &'a Model,
    pub source: &'a Source,
    pub problem: &'a Problem,
}

impl PartialEq for Context<'_> {
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.model, other.model)
            && std::ptr::eq(self.source, other.source)
            && std::ptr::eq(self.problem, other.problem)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Formulation<'a> {
    /// Lines that open the file (what it is, the objective, how to solve it).
    pub header: Vec<String>,
    pub columns: Vec<Column>,
    pub rows: Vec<LinearRow>,
    /// Minimised.
    pub objective: Vec<(Num, usize)>,
    /// The column of each problem variable, in problem order.
    pub variable_columns: Vec<usize>,
    /// What the comments other than [`Comment::Text`] and [`Comment::Static`] are written from
    /// (`None` for a formulation made by hand, which has no others).
    pub context: Option<Context<'a>>,
}

impl Formulation<'_> {
    /// The text of a comment.
    pub fn comment<'c>(&'c self, comment: &'c Comment) -> std::borrow::Cow<'c, str> {
        use std::borrow::Cow;
        let (Some(cx), false) = (
            self.context,
            matches!(comment, Comment::Text(_) | Comment::Static(_)),
        ) else {
            return match comment {
                Comment::Text(t) => Cow::Borrowed(t),
                Comment::Static(t) => Cow::Borrowed(t),
                _ => Cow::Borrowed(""),
            };
        };
        let curve_name = |c: crate::model::CurveId| {
            cx.model
                .curves
                .get(c.0)
                .map_or("?".to_string(), |c| c.name.to_string())
        };
        let variable = |i: u32| &cx.problem.variables[i as usize];
        let user = |i: u32| match variable(i).kind {
            VarKind::Curve(c) => format!("curve `{}`", curve_name(c)),
            VarKind::Piece { curve, index } => {
                format!("piece {index} of curve `{}`", curve_name(curve))
            }
        };
        let goal = |i: u32| Num::Real(variable(i).goal.as_ref().map_or(0.0, |g| g.value));
        Cow::Owned(match *comment {
            Comment::Text(_) | Comment::Static(_) => String::new(),
            Comment::Variable(i) => {
                let v = variable(i);
                let what = match v.kind {
                    VarKind::Curve(c) => format!("intervals of curve `{}`", curve_name(c)),
                    VarKind::Piece { curve, index } => format!(
                        "intervals of piece {index} of curve `{}`",
                        curve_name(curve)
                    ),
                };
                match &v.goal {
                    Some(g) => format!("{what}, soft goal {}", Num::Real(g.value)),
                    None if v.upper.as_ref().is_some_and(|u| u.value == v.lower.value) => {
                        format!("{what}, hard {}", v.lower.value)
                    }
                    None => format!("{what}, no goal"),
                }
            }
            Comment::Row(i) => {
                describe(
                    cx.model,
                    cx.source,
                    &cx.problem.rows[i as usize].origin.cause,
                )
                .1
            }
            Comment::Slack(r) => {
                format!("half of the even sum of row {}", self.rows[r as usize].name)
            }
            Comment::Deviation(i) => format!(
                "relative deviation of {} from its goal {}",
                self.columns[self.variable_columns[i as usize]].name,
                goal(i)
            ),
            Comment::Over(i) => format!("{}: g*d >= x - g, goal g = {}", user(i), goal(i)),
            Comment::Under(i) => format!("{}: g*d >= g - x", user(i)),
            Comment::WithinMax(i) => format!("{}: max_dev >= d", user(i)),
        })
    }

    /// The column name of each problem variable (what a solver's solution is keyed by).
    pub fn variable_names(&self) -> Vec<&str> {
        self.variable_columns
            .iter()
            .map(|&c| self.columns[c].name.as_str())
            .collect()
    }
}

/// Hands out names that are unique, bounded and safe for LP readers.
///
/// The names given are held only where they are used (the columns and rows): this table keeps
/// their ids (column `i` is `i`, row `i` is `ROW | i`) and finds a name through the caller's
/// `name_of`, since a second copy of every name was a tenth of the LP export's peak memory
/// (600,000 names, 25 MB, at 100,000 curves).
struct Names {
    table: hashbrown::HashTable<u32>,
    hasher: foldhash::fast::FixedState,
}

/// The id of row `i` in [`Names`].
const ROW: u32 = 1 << 31;

fn hash(hasher: &foldhash::fast::FixedState, name: &str) -> u64 {
    hasher.hash_one(name)
}

/// The name of a [`Names`] id among the columns and rows built so far.
fn name_of<'n>(columns: &'n [Column], rows: &'n [LinearRow]) -> impl Fn(u32) -> &'n str + 'n {
    move |id| {
        if id & ROW != 0 {
            rows[(id & !ROW) as usize].name.as_str()
        } else {
            columns[id as usize].name.as_str()
        }
    }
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
    fn new(capacity: usize) -> Names {
        Names {
            table: hashbrown::HashTable::with_capacity(capacity),
            hasher: foldhash::fast::FixedState::default(),
        }
    }

    /// A unique name from `wanted`: characters outside `[A-Za-z0-9_]` become `_`, a name a
    /// reader could misread gets `fallback_prefix`, a long one is cut, a taken one (or `obj`,
    /// `max_dev`) numbered. `id` is where the caller puts the name before asking for another;
    /// `name_of` gives the names of the ids given so far.
    fn give<'n>(
        &mut self,
        wanted: &str,
        fallback_prefix: &str,
        id: u32,
        name_of: impl Fn(u32) -> &'n str,
    ) -> CompactString {
        let mut base: CompactString = wanted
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
            base = compact_str::format_compact!("{fallback_prefix}{base}");
        }
        // Leave room for a `_NNNNNN` suffix.
        let cut = MAX_NAME - 8;
        if base.len() > cut {
            base.truncate(cut);
        }
        let taken = |name: &str| {
            name == OBJECTIVE
                || name == MAX_DEVIATION
                || self
                    .table
                    .find(hash(&self.hasher, name), |&id| name_of(id) == name)
                    .is_some()
        };
        let mut name = base.clone();
        let mut k = 2;
        while taken(&name) {
            name = compact_str::format_compact!("{base}_{k}");
            k += 1;
        }
        let hasher = &self.hasher;
        self.table
            .insert_unique(hash(hasher, &name), id, |&id| hash(hasher, name_of(id)));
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
            .map_or("?".to_string(), |c| c.name.to_string())
    };
    let surface = |s: crate::model::SurfaceId| {
        model
            .surfaces
            .get(s.0)
            .map_or("?".to_string(), |s| s.name.to_string())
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
        Cause::SubmapOpposite { surface: s, axis } => {
            let axis = if *axis == 0 { "i" } else { "j" };
            (
                format!("{}_submap_{axis}", surface(*s)),
                format!(
                    "submapped surface `{}`: curves running +{axis} sum to those running -{axis}",
                    surface(*s)
                ),
            )
        }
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
                .map_or(0, |c| source.line_col(c.span.start()).line);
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
                .map_or("?".to_string(), |v| v.name.to_string());
            (
                format!("{v}_{}_even", curve(*c)),
                format!(
                    "hexable volume `{v}`: curve `{}` of surface `{}` is even",
                    curve(*c),
                    surface(*s)
                ),
            )
        }
        Cause::PieceSum { curve: c, .. } => (
            format!("{}_pieces", curve(*c)),
            format!("the pieces of curve `{}` add up to it", curve(*c)),
        ),
    }
}

/// Build the MILP for a problem.
pub fn build<'a>(model: &'a Model, source: &'a Source, problem: &'a Problem) -> Formulation<'a> {
    // Sized in advance: every variable, one slack per even row, max_dev and one deviation per
    // soft curve; every problem row and three per soft curve.
    let soft_curves = problem
        .variables
        .iter()
        .filter(|v| v.goal.is_some())
        .count();
    let even_rows = problem
        .rows
        .iter()
        .filter(|r| r.relation == RowRelation::Even)
        .count();
    let mut columns: Vec<Column> =
        Vec::with_capacity(problem.variables.len() + even_rows + 1 + soft_curves);
    let row_count = problem.rows.len() + 3 * soft_curves;
    let mut names = Names::new(columns.capacity() + row_count);
    let curve_name = |c: crate::model::CurveId| {
        model
            .curves
            .get(c.0)
            .map_or("?".to_string(), |c| c.name.to_string())
    };
    // Columns of the problem's variables first, in problem order.
    let mut variable_columns = Vec::with_capacity(problem.variables.len());
    for (i, v) in problem.variables.iter().enumerate() {
        let wanted = match v.kind {
            VarKind::Curve(c) => format!("c_{}", curve_name(c)),
            VarKind::Piece { curve, index } => format!("p_{}_{index}", curve_name(curve)),
        };
        let comment = Comment::Variable(i as u32);
        variable_columns.push(columns.len());
        let name = names.give(&wanted, "c_", columns.len() as u32, name_of(&columns, &[]));
        columns.push(Column {
            name,
            integer: true,
            lower: Some(Num::Int(v.lower.value)),
            upper: v.upper.as_ref().map(|b| Num::Int(b.value)),
            comment,
        });
    }
    let mut rows: Vec<LinearRow> = Vec::with_capacity(row_count);
    for (i, row) in problem.rows.iter().enumerate() {
        let (wanted, _) = describe(model, source, &row.origin.cause);
        let r = rows.len();
        let name = names.give(&wanted, "r_", ROW | r as u32, name_of(&columns, &rows));
        let terms: Vec<(Num, usize)> = row
            .terms
            .iter()
            .map(|&(c, v)| (Num::Int(c), variable_columns[v.0]))
            .collect();
        let sense = match row.relation {
            RowRelation::Eq | RowRelation::Even => Sense::Eq,
            RowRelation::Le => Sense::Le,
            RowRelation::Ge => Sense::Ge,
        };
        rows.push(LinearRow {
            name,
            terms,
            sense,
            rhs: Num::Int(row.constant),
            comment: Comment::Row(i as u32),
        });
        if row.relation == RowRelation::Even {
            let slack = columns.len();
            let wanted = format!("k_{}", rows[r].name);
            let name = names.give(&wanted, "k_", slack as u32, name_of(&columns, &rows));
            columns.push(Column {
                name,
                integer: true,
                lower: None,
                upper: None,
                comment: Comment::Slack(r as u32),
            });
            rows[r].terms.push((Num::Int(-2), slack));
        }
    }
    // The objective: max_dev + ε Σ d.
    let soft: Vec<usize> = (0..problem.variables.len())
        .filter(|&i| problem.variables[i].goal.is_some())
        .collect();
    let max_dev = columns.len();
    columns.push(Column {
        name: CompactString::const_new(MAX_DEVIATION),
        integer: false,
        lower: Some(Num::Int(0)),
        upper: None,
        comment: Comment::Static("the largest relative deviation |x - g| / g of any soft curve"),
    });
    let weight = max_weight(soft.len());
    let mut objective = vec![(Num::Int(weight), max_dev)];
    for &i in &soft {
        let v = &problem.variables[i];
        let Some(goal) = &v.goal else { continue };
        let x = variable_columns[i];
        let d = add_deviation(
            &mut names,
            &mut columns,
            &mut rows,
            i,
            x,
            goal.value,
            max_dev,
        );
        objective.push((Num::Int(1), d));
    }
    let header = vec![
        "meshc interval assignment as a mixed-integer linear program".to_string(),
        format!("source: {}", source.name),
        "integer columns c_<curve>: intervals per curve; k_<row>: half of an even sum".to_string(),
        "continuous d_<curve> >= |x - g| / g for each soft curve, max_dev >= every d".to_string(),
        format!(
            "objective: minimise {weight} max_dev + (sum of d), the relative measure over {} soft curve{}",
            soft.len(),
            if soft.len() == 1 { "" } else { "s" }
        ),
        "any optimum is a valid assignment; solve with a relative MIP gap of 0 for meshc's largest deviation".to_string(),
    ];
    Formulation {
        header,
        columns,
        rows,
        objective,
        variable_columns,
        context: Some(Context {
            model,
            source,
            problem,
        }),
    }
}

/// The deviation column `d_<curve>` of soft curve `i` (its column `x`, its goal `goal`) and
/// its three rows: `x - goal·d <= goal` (over), `x + goal·d >= goal` (under) and
/// `max_dev - d >= 0` (within max). Returns the deviation's column.
fn add_deviation(
    names: &mut Names,
    columns: &mut Vec<Column>,
    rows: &mut Vec<LinearRow>,
    i: usize,
    x: usize,
    goal: f64,
    max_dev: usize,
) -> usize {
    let g = Num::Real(goal);
    let base = columns[x].name.trim_start_matches("c_").to_string();
    let d = columns.len();
    let name = names.give(&format!("d_{base}"), "d_", d as u32, name_of(columns, rows));
    columns.push(Column {
        name,
        integer: false,
        lower: Some(Num::Int(0)),
        upper: None,
        comment: Comment::Deviation(i as u32),
    });
    let over = names.give(
        &format!("{base}_over"),
        "r_",
        ROW | rows.len() as u32,
        name_of(columns, rows),
    );
    rows.push(LinearRow {
        name: over,
        terms: vec![(Num::Int(1), x), (Num::Real(-goal), d)],
        sense: Sense::Le,
        rhs: g,
        comment: Comment::Over(i as u32),
    });
    let under = names.give(
        &format!("{base}_under"),
        "r_",
        ROW | rows.len() as u32,
        name_of(columns, rows),
    );
    rows.push(LinearRow {
        name: under,
        terms: vec![(Num::Int(1), x), (g, d)],
        sense: Sense::Ge,
        rhs: g,
        comment: Comment::Under(i as u32),
    });
    let bound = names.give(
        &format!("{base}_within_max"),
        "r_",
        ROW | rows.len() as u32,
        name_of(columns, rows),
    );
    rows.push(LinearRow {
        name: bound,
        terms: vec![(Num::Int(1), max_dev), (Num::Int(-1), d)],
        sense: Sense::Ge,
        rhs: Num::Int(0),
        comment: Comment::WithinMax(i as u32),
    });
    d
}

/// The header lines of a file written for `auto`'s first choices (`--emit lp|mps` writes the
/// problem without solving it, so `auto` has not chosen again yet): which scheme, and for a map
/// or triangle which corners, each `auto` surface was written with. Empty without `auto`.
pub fn auto_choices(model: &Model, corners: &Corners) -> Vec<String> {
    let mut lines = Vec::new();
    for layout in corners.layouts.iter().filter(|l| l.auto.is_some()) {
        let surface = model.surface(layout.surface);
        let named = |at: &[usize]| {
            at.iter()
                .map(|&p| model.vertex(surface.outer.uses[p].start).name.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        };
        let choice = match &layout.kind {
            LayoutKind::Map { corners: at, .. } => format!("map, corners {}", named(at)),
            LayoutKind::Triangle { corners: at, .. } => format!("triangle, corners {}", named(at)),
            LayoutKind::NodeMap { .. } => "map, corners on mesh nodes".to_string(),
            LayoutKind::Submap { .. } => "submap".to_string(),
            LayoutKind::Pave => "pave".to_string(),
        };
        lines.push(format!("  {}: {choice}", surface.name));
    }
    if !lines.is_empty() {
        lines.insert(
            0,
            "written without solving, for `auto`'s first choices below; `meshc solve` chooses again for an `auto` surface that leaves the model without an assignment, or whose map folds with the assigned counts:".to_string(),
        );
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intervals::assemble::assemble;
    use crate::intervals::testing::Builder;
    use crate::syntax::ast::Relation;

    /// The formulation of a built model (which it borrows, so the model is leaked: tests only).
    fn formulation(b: Builder) -> Formulation<'static> {
        let (model, corners) = b.finish();
        let problem = Box::leak(Box::new(assemble(&model, &corners)));
        let model = Box::leak(Box::new(model));
        build(
            model,
            Box::leak(Box::new(Source::new("t.mesh", ""))),
            problem,
        )
    }

    fn row<'a>(f: &'a Formulation, name: &str) -> &'a LinearRow {
        f.rows
            .iter()
            .find(|r| r.name == name)
            .unwrap_or_else(|| panic!("no row {name} in {:?}", names(f)))
    }

    fn names<'a>(f: &'a Formulation) -> Vec<&'a str> {
        f.rows.iter().map(|r| r.name.as_str()).collect()
    }

    #[test]
    fn columns_are_prefixed_and_rows_named_after_their_origin() {
        let mut b = Builder::new();
        let e1 = b.soft("e1", 4.0);
        let free = b.soft("free", 2.5);
        let inf = b.hard("inf", 4);
        let st = b.soft("st", 2.5);
        b.map("e2", &[e1, free, inf, st], [0, 1, 2, 3]);
        b.constrain(&[(1, e1), (-2, st)], Relation::Ge, -3);
        let f = formulation(b);
        assert_eq!(f.variable_names(), ["c_e1", "c_free", "c_inf", "c_st"]);
        // `e2_...` could read as a number: prefixed.
        let side = row(&f, "r_e2_side0_eq_side2");
        assert_eq!(side.sense, Sense::Eq);
        assert_eq!(side.terms, [(Num::Int(1), 0), (Num::Int(-1), 2)]);
        let con = row(&f, "con_line1");
        assert_eq!(con.sense, Sense::Ge);
        assert_eq!(con.rhs, Num::Int(-3));
        assert_eq!(f.comment(&con.comment), "`constrain` on line 1");
        // The hard curve is fixed by its bounds and has no deviation.
        let c_inf = &f.columns[2];
        assert_eq!(
            (c_inf.lower, c_inf.upper),
            (Some(Num::Int(4)), Some(Num::Int(4)))
        );
        assert!(f.columns.iter().all(|c| c.name != "d_inf"));
        assert!(f.columns.iter().any(|c| c.name == "d_free"));
    }

    #[test]
    fn even_rows_get_a_free_integer_half() {
        let mut b = Builder::new();
        let a = b.soft("a", 3.0);
        let c = b.soft("c", 2.0);
        b.pave("plate", &[a, c], &[]);
        let f = formulation(b);
        let even = row(&f, "plate_pave_even");
        let (k, half) = *even.terms.last().unwrap();
        assert_eq!(k, Num::Int(-2));
        let half = &f.columns[half];
        assert_eq!(half.name, "k_plate_pave_even");
        assert!(half.integer && half.lower.is_none() && half.upper.is_none());
        assert_eq!(even.rhs, Num::Int(0));
    }

    #[test]
    fn clashing_names_are_numbered() {
        let mut b = Builder::new();
        let a = b.soft("a", 1.0);
        let slab_c = b.soft("slab_c", 1.0);
        let c = b.soft("c", 1.0);
        let d = b.soft("d", 1.0);
        b.set_even(slab_c);
        let s = b.map("s", &[a, slab_c, c, d], [0, 1, 2, 3]);
        b.hexable("slab", &[s]);
        b.constrain(&[(1, a)], Relation::Le, 9);
        b.constrain(&[(1, d)], Relation::Le, 9);
        let f = formulation(b);
        let all = names(&f);
        // curve `slab_c` even and volume `slab` making curve `c` even
        assert!(all.contains(&"slab_c_even") && all.contains(&"slab_c_even_2"));
        // two constraints on one line
        assert!(all.contains(&"con_line1") && all.contains(&"con_line1_2"));
        let mut unique: Vec<&str> = f.columns.iter().map(|c| c.name.as_str()).collect();
        unique.extend(all.iter());
        unique.push(OBJECTIVE);
        let n = unique.len();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), n, "every column and row name is unique");
    }

    #[test]
    fn special_names_are_recognised() {
        for name in [
            "free", "INF", "Infinity", "st", "end", "bounds", "e1", "E2x", "1a", "e+",
        ] {
            assert!(looks_special(name), "{name}");
        }
        for name in ["c_free", "e", "ex1", "plate_side0_eq_side2", "con_line3"] {
            assert!(!looks_special(name), "{name}");
        }
        let mut names = Names::new(0);
        let mut given: Vec<CompactString> = Vec::new();
        let mut give = |wanted: &str, prefix: &str| {
            let id = given.len() as u32;
            let name = names.give(wanted, prefix, id, |i| given[i as usize].as_str());
            given.push(name.clone());
            name
        };
        let long = "x".repeat(400);
        let first = give(&long, "r_");
        let second = give(&long, "r_");
        assert!(first.len() <= MAX_NAME && second.len() <= MAX_NAME);
        assert_ne!(first, second);
        assert_eq!(give("a[2]", "p_"), "a_2_");
        assert_eq!(give("obj", "r_"), "obj_2");
        assert_eq!(give("max_dev", "r_"), "max_dev_2");
        // Enough names to make the table grow: every one stays unique.
        let many: Vec<CompactString> = (0..100).map(|_| give("a[2]", "p_")).collect();
        assert_eq!(many[0], "a_2__2");
        assert_eq!(many[99], "a_2__101");
    }

    #[test]
    fn the_maximum_outweighs_the_sum() {
        assert_eq!(max_weight(0), 10_000_000);
        assert_eq!(max_weight(9), 10_000_000);
        assert_eq!(max_weight(10), 100_000_000);
        assert_eq!(max_weight(12_345), 100_000_000_000);
        // plain positional decimals, never exponents
        assert_eq!(Num::Real(1e-7).to_string(), "0.0000001");
        assert_eq!(Num::Real(1e21).to_string(), "1000000000000000000000");
        assert_eq!(
            Num::Real(37.69911184307752).to_string(),
            "37.69911184307752"
        );
    }

    /// Both renderers write negative and one-sided bounds in full, and a row without terms.
    #[test]
    fn bounds_and_empty_rows_render_in_both_formats() {
        let column = |name: &str, lower, upper| Column {
            name: name.into(),
            integer: true,
            lower,
            upper,
            comment: Comment::Static(""),
        };
        let f = Formulation {
            header: vec!["test".to_string()],
            columns: vec![
                column("c_a", Some(Num::Int(-3)), Some(Num::Int(5))),
                column("c_b", None, Some(Num::Int(5))),
                column("c_c", Some(Num::Int(-2)), None),
                column("c_d", None, None),
                column("c_e", Some(Num::Int(4)), Some(Num::Int(4))),
                Column {
                    integer: false,
                    ..column(MAX_DEVIATION, Some(Num::Int(0)), None)
                },
            ],
            rows: vec![
                LinearRow {
                    name: "never".into(),
                    terms: Vec::new(),
                    sense: Sense::Ge,
                    rhs: Num::Int(3),
                    comment: Comment::Text("0 >= 3".into()),
                },
                LinearRow {
                    name: "mixed".into(),
                    terms: vec![(Num::Int(-1), 0), (Num::Real(2.5), 1), (Num::Int(1), 2)],
                    sense: Sense::Le,
                    rhs: Num::Int(-7),
                    comment: Comment::Static(""),
                },
            ],
            objective: vec![(Num::Int(1), 5)],
            variable_columns: vec![0, 1, 2, 3, 4],
            context: None,
        };
        let lp = super::super::lp::render(&f);
        for line in [
            " -3 <= c_a <= 5",
            " -inf <= c_b <= 5",
            " c_c >= -2",
            " c_d free",
            " c_e = 4",
            " never: 0 max_dev >= 3",
            " mixed: -c_a + 2.5 c_b + c_c <= -7",
            // c_d and c_e are in no row: zero costs declare them
            " obj: max_dev + 0 c_d + 0 c_e",
        ] {
            assert!(lp.lines().any(|l| l == line), "LP lacks `{line}`:\n{lp}");
        }
        let mps = super::super::mps::render(&f);
        for line in [
            " LO BND c_a -3",
            " UP BND c_a 5",
            " MI BND c_b",
            " UP BND c_b 5",
            " LO BND c_c -2",
            " PL BND c_c",
            " FR BND c_d",
            " FX BND c_e 4",
            "    c_d obj 0",
            "    RHS mixed -7",
            "    RHS never 3",
            " G never",
        ] {
            assert!(mps.lines().any(|l| l == line), "MPS lacks `{line}`:\n{mps}");
        }
        let markers: Vec<&str> = mps.lines().filter(|l| l.contains("'MARKER'")).collect();
        assert_eq!(
            markers,
            ["    M0 'MARKER' 'INTORG'", "    M1 'MARKER' 'INTEND'"]
        );
    }
}
