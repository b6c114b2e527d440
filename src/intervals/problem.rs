//! The interval-assignment problem as plain data: integer variables with bounds, goals and
//! linear rows, each row and bound remembering where it came from.
//!
//! In: nothing (built by [`super::assemble`] from a Model and its Corners, or by hand in tests).
//! Out: a [`Problem`] that the solvers, the explanation of infeasibility and the LP/MPS exports
//! read. Nothing here interprets the model: an [`Origin`] is carried along untouched so that a
//! later stage can say "side 1 of surface `plate`" and point at the spans it lists.

use crate::model::{CurveId, SurfaceId, VolumeId};
use crate::source::Span;
use num_rational::BigRational;

/// Blocks with more soft curves than this get a warning that the general path (MILP queries,
/// [`super::general`]) may be slow; a direct method's point not proven optimal is kept for
/// them instead of handed to it. Here, below both, because the direct methods and the
/// general path each ask it.
pub const EXACT_COMFORT: usize = 150;

/// Index of a variable in [`Problem::variables`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub usize);

/// Why a bound or a row exists, for explanations; the solver never looks inside.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cause {
    /// `hard N` fixes both bounds of the curve.
    Hard { curve: CurveId },
    /// `min N` as written.
    Min { curve: CurveId },
    /// The built-in lower bound of one interval.
    DefaultMin { curve: CurveId },
    /// `max N`.
    Max { curve: CurveId },
    /// `even` on the curve.
    Even { curve: CurveId },
    /// Map: side `sides.0` and the opposite side `sides.1` have equal sums.
    MapOpposite {
        surface: SurfaceId,
        sides: (usize, usize),
    },
    /// Triangle: the three sides sum to an even number.
    TriangleParity { surface: SurfaceId },
    /// Triangle: side `side` is at most the sum of the other two minus 2.
    TriangleInequality { surface: SurfaceId, side: usize },
    /// Pave: the sum over all loops is even.
    PaveParity { surface: SurfaceId },
    /// Pave: loop `index` (0 = outer) has at least 3 intervals.
    PaveLoopMinimum { surface: SurfaceId, index: usize },
    /// Pave: a surface without holes has at least 4 intervals.
    PaveDiskMinimum { surface: SurfaceId },
    /// A `constrain` statement (index into `Model::constraints`).
    Constrain { index: usize },
    /// A hexable volume makes a curve of one of its surfaces even.
    HexableEven {
        volume: VolumeId,
        surface: SurfaceId,
        curve: CurveId,
    },
    /// The pieces of a curve split by the mesh-node corners of `surface`'s layout add up to the
    /// curve.
    PieceSum { curve: CurveId, surface: SurfaceId },
    /// Submap: the curves running +i (axis 0) or +j (axis 1) sum to those running the other way.
    SubmapOpposite { surface: SurfaceId, axis: usize },
}

impl Cause {
    /// The surface whose layout (its scheme and corners) wrote this row: choosing another
    /// scheme or other corners for it changes or drops the row. `None` for rows the user wrote
    /// on curves or in `constrain`, and for a hexable volume's `even`, which holds whatever
    /// the surface's scheme (it names the surface only to say where the curve was met).
    pub fn scheme_surface(&self) -> Option<SurfaceId> {
        match *self {
            Cause::MapOpposite { surface, .. }
            | Cause::TriangleParity { surface }
            | Cause::TriangleInequality { surface, .. }
            | Cause::PaveParity { surface }
            | Cause::PaveLoopMinimum { surface, .. }
            | Cause::PaveDiskMinimum { surface }
            | Cause::SubmapOpposite { surface, .. }
            | Cause::PieceSum { surface, .. } => Some(surface),
            Cause::Hard { .. }
            | Cause::Min { .. }
            | Cause::DefaultMin { .. }
            | Cause::Max { .. }
            | Cause::Even { .. }
            | Cause::Constrain { .. }
            | Cause::HexableEven { .. } => None,
        }
    }
}

/// A cause and the source spans an explanation should point at (most relevant first).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Origin {
    pub cause: Cause,
    pub spans: OriginSpans,
}

impl Origin {
    pub fn new(cause: Cause, spans: Vec<Span>) -> Self {
        Origin {
            cause,
            spans: spans.into(),
        }
    }
}

/// The spans of an [`Origin`], read as a slice: a single span is kept in place (every curve's
/// bound has one: a list of its own was an allocation per variable, 3 MB at 100,000 curves),
/// more in one boxed slice. The same size as a `Vec`.
#[derive(Clone, PartialEq, Eq)]
pub enum OriginSpans {
    One(Span),
    Many(Box<[Span]>),
}

impl From<Vec<Span>> for OriginSpans {
    fn from(spans: Vec<Span>) -> Self {
        match spans[..] {
            [one] => OriginSpans::One(one),
            _ => OriginSpans::Many(spans.into_boxed_slice()),
        }
    }
}

impl std::ops::Deref for OriginSpans {
    type Target = [Span];
    fn deref(&self) -> &[Span] {
        match self {
            OriginSpans::One(one) => std::slice::from_ref(one),
            OriginSpans::Many(spans) => spans,
        }
    }
}

impl std::fmt::Debug for OriginSpans {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        <[Span] as std::fmt::Debug>::fmt(self, f)
    }
}

/// A bound on one variable and why it holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bound {
    pub value: i64,
    pub origin: Origin,
}

/// What a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// The interval count of a whole curve.
    Curve(CurveId),
    /// Piece `index` of a curve split by mesh-node corners (counted in the curve's direction).
    Piece { curve: CurveId, index: usize },
}

/// A soft goal, exactly: the decimal the goal prints as, read as a fraction (`7.5` is 15/2).
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    pub exact: BigRational,
    pub value: f64,
}

impl Goal {
    /// The goal from its floating-point value: the shortest decimal that reads back as the same
    /// `f64` (so a goal written `0.1` is exactly 1/10). `None` unless finite and > 0.
    pub fn from_f64(value: f64) -> Option<Goal> {
        if !(value.is_finite() && value > 0.0) {
            return None;
        }
        let exact = super::objective::decimal_to_rational(&format!("{value}"))?;
        Some(Goal { exact, value })
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The curve's name (pieces: `name[k]`), for messages and exports.
    pub name: crate::name::Name,
    pub kind: VarKind,
    pub lower: Bound,
    pub upper: Option<Bound>,
    /// `None` for hard and don't-care curves: they add nothing to the objective.
    pub goal: Option<Goal>,
}

impl Variable {
    /// The count this variable would take alone: for a soft curve the best count within its
    /// bounds (deviations fall up to the goal and rise after it, so the floor or the ceiling
    /// of the goal, clamped; the smaller when both deviate equally), else the lower bound.
    /// `None` for a goal beyond `i64`.
    pub fn ideal_count(&self, objective: super::objective::ObjectiveKind) -> Option<i64> {
        let (lo, hi) = self.range();
        let Some(g) = &self.goal else { return Some(lo) };
        let floor = i64::try_from(g.exact.floor().to_integer()).ok()?;
        let ceil = i64::try_from(g.exact.ceil().to_integer()).ok()?;
        let (a, b) = (floor.clamp(lo, hi), ceil.clamp(lo, hi));
        let level = |x: i64| super::objective::FastLevel::new(objective, &g.exact, g.value, x);
        Some(if level(b) < level(a) { b } else { a })
    }

    /// The bounds as a closed range (`i64::MAX` when there is no upper bound).
    pub fn range(&self) -> (i64, i64) {
        (
            self.lower.value,
            self.upper.as_ref().map_or(i64::MAX, |b| b.value),
        )
    }
}

/// `Σ c·x  relation  constant`; for [`RowRelation::Even`], `Σ c·x − constant` is even.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowRelation {
    Eq,
    Le,
    Ge,
    Even,
}

impl RowRelation {
    /// Whether a row's left-hand side `lhs` stands in this relation to its `constant`.
    pub fn admits(self, lhs: i128, constant: i64) -> bool {
        let k = constant as i128;
        match self {
            RowRelation::Eq => lhs == k,
            RowRelation::Le => lhs <= k,
            RowRelation::Ge => lhs >= k,
            RowRelation::Even => (lhs - k).rem_euclid(2) == 0,
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            RowRelation::Eq => "=",
            RowRelation::Le => "<=",
            RowRelation::Ge => ">=",
            RowRelation::Even => "even",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    /// Like terms merged, zero coefficients dropped, sorted by variable.
    pub terms: Vec<(i64, VarId)>,
    pub relation: RowRelation,
    pub constant: i64,
    pub origin: Origin,
}

impl Row {
    /// A row with its terms normalised (merged, sorted, zeros dropped).
    pub fn new(
        terms: impl IntoIterator<Item = (i64, VarId)>,
        relation: RowRelation,
        constant: i64,
        origin: Origin,
    ) -> Row {
        let mut merged: Vec<(i64, VarId)> = Vec::new();
        let mut all: Vec<(i64, VarId)> = terms.into_iter().collect();
        all.sort_by_key(|&(_, v)| v);
        for (c, v) in all {
            match merged.last_mut() {
                Some((mc, mv)) if *mv == v => *mc += c,
                _ => merged.push((c, v)),
            }
        }
        merged.retain(|&(c, _)| c != 0);
        Row {
            terms: merged,
            relation,
            constant,
            origin,
        }
    }

    /// Whether integer values satisfy the row (computed in i128, so it cannot overflow for any
    /// values meshc accepts).
    pub fn holds(&self, values: &[i64]) -> bool {
        self.holds_with(|v| values[v.0])
    }

    /// [`Row::holds`] with the values given by a function (a block's local values).
    pub fn holds_with(&self, value: impl Fn(VarId) -> i64) -> bool {
        let lhs: i128 = self
            .terms
            .iter()
            .map(|&(c, v)| c as i128 * value(v) as i128)
            .sum();
        self.relation.admits(lhs, self.constant)
    }
}

/// Variables and rows. Variables of curves come first, in curve order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Problem {
    pub variables: Vec<Variable>,
    pub rows: Vec<Row>,
}

/// A set of variables and the rows among them that share no variable with any other block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    /// Sorted.
    pub variables: Vec<VarId>,
    /// Indices into [`Problem::rows`], sorted.
    pub rows: Vec<usize>,
}

impl Problem {
    /// The block as a problem of its own: its variables renumbered `0..k` in block order and
    /// the given rows (indices into [`Problem::rows`]) over them, terms still sorted (block order
    /// is variable order); the returned block is all of it. `None` when a row uses a variable
    /// outside the block. (The relaxation, the subsets of an explanation and the tests all
    /// restrict a problem this one way.)
    pub fn restrict(
        &self,
        block: &Block,
        rows: impl IntoIterator<Item = usize>,
    ) -> Option<(Problem, Block)> {
        let local = |v: VarId| block.variables.binary_search(&v).ok().map(VarId);
        let rows = rows
            .into_iter()
            .map(|r| {
                let mut row = self.rows[r].clone();
                for term in &mut row.terms {
                    term.1 = local(term.1)?;
                }
                Some(row)
            })
            .collect::<Option<Vec<Row>>>()?;
        let variables = block
            .variables
            .iter()
            .map(|&id| self.variable(id).clone())
            .collect();
        let restricted = Block {
            variables: (0..block.variables.len()).map(VarId).collect(),
            rows: (0..rows.len()).collect(),
        };
        Some((Problem { variables, rows }, restricted))
    }

    /// How many of the block's variables have a soft goal (its soft curves).
    pub fn soft_curves(&self, block: &Block) -> usize {
        block
            .variables
            .iter()
            .filter(|&&v| self.variable(v).goal.is_some())
            .count()
    }

    pub fn add_variable(&mut self, variable: Variable) -> VarId {
        self.variables.push(variable);
        VarId(self.variables.len() - 1)
    }

    pub fn variable(&self, id: VarId) -> &Variable {
        &self.variables[id.0]
    }

    /// Whether integer values meet every bound and row.
    pub fn is_satisfied_by(&self, values: &[i64]) -> bool {
        values.len() == self.variables.len()
            && self.variables.iter().zip(values).all(|(v, &x)| {
                let (lo, hi) = v.range();
                lo <= x && x <= hi
            })
            && self.rows.iter().all(|r| r.holds(values))
    }

    /// Rows without variables that fail as written (`0 = 3`): no block holds them, and any one
    /// makes the whole problem infeasible.
    pub fn failing_constant_rows(&self) -> Vec<usize> {
        (0..self.rows.len())
            .filter(|&r| self.rows[r].terms.is_empty() && !self.rows[r].holds(&[]))
            .collect()
    }

    /// Independent blocks (connected through rows), ordered by their first variable, so each
    /// can be solved alone and the answer does not depend on any hash order.
    pub fn blocks(&self) -> Vec<Block> {
        let n = self.variables.len();
        let mut sets = UnionFind::new(n);
        for row in &self.rows {
            if let Some(&(_, first)) = row.terms.first() {
                for &(_, v) in &row.terms[1..] {
                    sets.union(first.0, v.0);
                }
            }
        }
        let mut index_of_root = vec![usize::MAX; n];
        let mut blocks: Vec<Block> = Vec::new();
        for v in 0..n {
            let root = sets.find(v);
            if index_of_root[root] == usize::MAX {
                index_of_root[root] = blocks.len();
                blocks.push(Block {
                    variables: Vec::new(),
                    rows: Vec::new(),
                });
            }
            blocks[index_of_root[root]].variables.push(VarId(v));
        }
        for (r, row) in self.rows.iter().enumerate() {
            if let Some(&(_, first)) = row.terms.first() {
                let root = sets.find(first.0);
                blocks[index_of_root[root]].rows.push(r);
            }
        }
        blocks
    }
}

/// Each of the block's variables' `(row, coefficient)` pairs, rows numbered in `block.rows`
/// order, when the block has the shape of a network: every row an equality, every coefficient
/// ±1, every variable in at most two rows. `None` otherwise. (Whether the rows also sign into a
/// circulation is [`network_signs`].)
pub(crate) fn network_incidence(
    problem: &Problem,
    block: &Block,
) -> Option<Vec<Vec<(usize, i64)>>> {
    let mut incidence: Vec<Vec<(usize, i64)>> = vec![Vec::new(); block.variables.len()];
    for (node, &r) in block.rows.iter().enumerate() {
        let row = &problem.rows[r];
        if row.relation != RowRelation::Eq {
            return None;
        }
        for &(c, v) in &row.terms {
            let k = block.variables.binary_search(&v).ok()?;
            if c.abs() != 1 || incidence[k].len() == 2 {
                return None;
            }
            incidence[k].push((node, c));
        }
    }
    Some(incidence)
}

/// Signs for `rows` rows (each ±1; a row times −1 says the same) such that every variable in
/// two rows has opposite signed coefficients there: then each row reads "what enters = what
/// leaves", a circulation. `incidence[k]` holds variable `k`'s `(row, coefficient)` pairs (at
/// most two). `None` when no such signs exist: the rows are not a network.
pub(crate) fn network_signs(rows: usize, incidence: &[Vec<(usize, i64)>]) -> Option<Vec<i64>> {
    let mut sign = vec![0i64; rows];
    let mut by_row: Vec<Vec<usize>> = vec![Vec::new(); rows];
    for (k, pairs) in incidence.iter().enumerate() {
        for &(r, _) in pairs {
            by_row[r].push(k);
        }
    }
    for root in 0..rows {
        if sign[root] != 0 {
            continue;
        }
        sign[root] = 1;
        let mut stack = vec![root];
        while let Some(r) = stack.pop() {
            for &k in &by_row[r] {
                if let [(a, ca), (b, cb)] = incidence[k][..] {
                    let (here, c_here, there, c_there) = if a == r {
                        (a, ca, b, cb)
                    } else {
                        (b, cb, a, ca)
                    };
                    let wanted = -sign[here] * c_here * c_there;
                    if sign[there] == 0 {
                        sign[there] = wanted;
                        stack.push(there);
                    } else if sign[there] != wanted {
                        return None;
                    }
                }
            }
        }
    }
    Some(sign)
}

/// Disjoint sets over `0..n` (path halving; the smaller root is kept, so roots do not depend
/// on the order of the unions).
pub(crate) struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n).collect(),
        }
    }
    pub(crate) fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
    /// Joins the two sets; returns the new root and the absorbed one, or `None` if they were
    /// one set already.
    pub(crate) fn union(&mut self, a: usize, b: usize) -> Option<(usize, usize)> {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return None;
        }
        let (keep, gone) = (ra.min(rb), ra.max(rb));
        self.parent[gone] = keep;
        Some((keep, gone))
    }
}
