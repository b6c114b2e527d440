//! The independent checker: does an assignment really let every surface be meshed?
//!
//! In: the [`Model`], its [`Corners`] and one interval count per curve. Out: every broken rule,
//! in words and with a span. It reads the rules straight from the model and the layouts — it
//! shares no code with [`super::assemble`] or the solvers — so a bug there shows up here as an
//! internal error instead of a wrong answer. [`Rules`] also lets the brute-force oracle in the
//! tests evaluate rules as soon as their curves have values.

use crate::corners::{Corners, Layout, LayoutKind};
use crate::model::{CurveId, Model, Surface};
use crate::name::Name;
use crate::source::Span;
use crate::syntax::ast::Relation;

/// A broken rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    pub message: String,
    pub span: Span,
}

#[derive(Debug, Clone)]
enum Test {
    AtLeast(CurveId, i64),
    AtMost(CurveId, i64),
    Exactly(CurveId, i64),
    /// The sum of these curve uses is even (a curve may appear twice).
    EvenSum(Vec<CurveId>),
    /// Opposite map sides.
    EqualSums(Vec<CurveId>, Vec<CurveId>),
    /// Each side at most the other two minus 2.
    TriangleSides([Vec<CurveId>; 3]),
    SumAtLeast(Vec<CurveId>, i64),
    /// Corners on mesh nodes: the loop's uses in order, each with how many corners sit on its
    /// interior nodes; some node positions must split the loop into sides a, b, a, b.
    NodeCorners(Vec<(CurveId, usize)>),
    Linear(Vec<(i64, CurveId)>, Relation, i64),
}

/// What a rule is about, for its message: `mapped surface `plate` (sides 0 and 2)`. Kept in
/// parts and written out only for a broken rule, since a large model has hundreds of thousands
/// of rules and almost all of them hold.
#[derive(Debug, Clone)]
enum What {
    Named {
        before: &'static str,
        kind: &'static str,
        name: Name,
        after: &'static str,
    },
    Text(String),
}

impl What {
    fn curve(name: &Name) -> What {
        What::named("", "curve", name, "")
    }

    fn named(before: &'static str, kind: &'static str, name: &Name, after: &'static str) -> What {
        What::Named {
            before,
            kind,
            name: name.clone(),
            after,
        }
    }
}

impl std::fmt::Display for What {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            What::Named {
                before,
                kind,
                name,
                after,
            } => write!(f, "{before}{kind} `{name}`{after}"),
            What::Text(t) => f.write_str(t),
        }
    }
}

/// One rule, what it is about (for the message) and where it comes from.
#[derive(Debug, Clone)]
pub struct Rule {
    test: Test,
    what: What,
    span: Span,
}

impl Rule {
    fn new(test: Test, what: What, span: Span) -> Rule {
        Rule { test, what, span }
    }

    /// The curves whose values the rule reads, sorted and without repeats.
    pub fn curves(&self) -> Vec<CurveId> {
        let mut curves: Vec<CurveId> = match &self.test {
            Test::AtLeast(c, _) | Test::AtMost(c, _) | Test::Exactly(c, _) => vec![*c],
            Test::EvenSum(cs) | Test::SumAtLeast(cs, _) => cs.clone(),
            Test::EqualSums(a, b) => a.iter().chain(b).copied().collect(),
            Test::TriangleSides(s) => s.iter().flatten().copied().collect(),
            Test::Linear(terms, _, _) => terms.iter().map(|t| t.1).collect(),
            Test::NodeCorners(uses) => uses.iter().map(|u| u.0).collect(),
        };
        curves.sort();
        curves.dedup();
        curves
    }

    /// Whether the rule holds (what [`Rule::broken`] says, without building a message).
    pub fn holds(&self, x: &[i64]) -> bool {
        let sum = |cs: &[CurveId]| -> i128 { cs.iter().map(|c| x[c.0] as i128).sum() };
        match &self.test {
            Test::AtLeast(c, n) => x[c.0] >= *n,
            Test::AtMost(c, n) => x[c.0] <= *n,
            Test::Exactly(c, n) => x[c.0] == *n,
            Test::EvenSum(cs) => sum(cs) % 2 == 0,
            Test::EqualSums(a, b) => sum(a) == sum(b),
            Test::TriangleSides(sides) => {
                let s = [sum(&sides[0]), sum(&sides[1]), sum(&sides[2])];
                (0..3).all(|k| s[k] <= s[(k + 1) % 3] + s[(k + 2) % 3] - 2)
            }
            Test::SumAtLeast(cs, n) => sum(cs) >= *n as i128,
            Test::NodeCorners(uses) => node_corners_fit(uses, x),
            Test::Linear(..) => self.broken(x).is_none(),
        }
    }

    /// Whether some values of the curves not yet `assigned`, each within its `(lo, hi)`
    /// range, could still make the rule hold (a sound relaxation: `false` only when no values
    /// can). The brute-force oracle uses it to cut dead branches early.
    pub fn may_hold(
        &self,
        x: &[i64],
        assigned: impl Fn(CurveId) -> bool,
        ranges: &[(i64, i64)],
    ) -> bool {
        if self.curves().iter().all(|&c| assigned(c)) {
            return self.holds(x);
        }
        // The range of Σ c·x over the unassigned curves' boxes.
        let span = |terms: &mut dyn Iterator<Item = (i128, CurveId)>| -> (i128, i128) {
            let (mut lo, mut hi) = (0i128, 0i128);
            for (c, v) in terms {
                if assigned(v) {
                    lo += c * x[v.0] as i128;
                    hi += c * x[v.0] as i128;
                } else {
                    let (a, b) = (c * ranges[v.0].0 as i128, c * ranges[v.0].1 as i128);
                    lo += a.min(b);
                    hi += a.max(b);
                }
            }
            (lo, hi)
        };
        match &self.test {
            Test::EqualSums(a, b) => {
                let (lo, hi) =
                    span(&mut a.iter().map(|&c| (1, c)).chain(b.iter().map(|&c| (-1, c))));
                lo <= 0 && 0 <= hi
            }
            Test::SumAtLeast(cs, n) => span(&mut cs.iter().map(|&c| (1, c))).1 >= *n as i128,
            Test::Linear(terms, relation, k) => {
                let (lo, hi) = span(&mut terms.iter().map(|&(c, v)| (c as i128, v)));
                let k = *k as i128;
                match relation {
                    Relation::Eq => lo <= k && k <= hi,
                    Relation::Le => lo <= k,
                    Relation::Ge => hi >= k,
                    Relation::Even => true,
                }
            }
            _ => true,
        }
    }

    /// `None` if the rule holds, else what is wrong.
    pub fn broken(&self, x: &[i64]) -> Option<String> {
        let sum = |cs: &[CurveId]| -> i128 { cs.iter().map(|c| x[c.0] as i128).sum() };
        match &self.test {
            Test::AtLeast(c, n) => {
                (x[c.0] < *n).then(|| format!("has {} intervals, fewer than {n}", x[c.0]))
            }
            Test::AtMost(c, n) => {
                (x[c.0] > *n).then(|| format!("has {} intervals, more than {n}", x[c.0]))
            }
            Test::Exactly(c, n) => {
                (x[c.0] != *n).then(|| format!("has {} intervals, not {n}", x[c.0]))
            }
            Test::EvenSum(cs) => {
                let s = sum(cs);
                (s % 2 != 0).then(|| format!("adds up to {s}, which is odd"))
            }
            Test::EqualSums(a, b) => {
                let (sa, sb) = (sum(a), sum(b));
                (sa != sb).then(|| format!("has sides of {sa} and {sb} intervals"))
            }
            Test::TriangleSides(sides) => {
                let s: Vec<i128> = sides.iter().map(|cs| sum(cs)).collect();
                (0..3)
                    .find(|&k| s[k] > s[(k + 1) % 3] + s[(k + 2) % 3] - 2)
                    .map(|k| {
                        format!(
                            "has side {k} of {} intervals, more than the other two minus 2",
                            s[k]
                        )
                    })
            }
            Test::SumAtLeast(cs, n) => {
                let s = sum(cs);
                (s < *n as i128).then(|| format!("adds up to {s}, fewer than {n}"))
            }
            Test::NodeCorners(uses) => (!node_corners_fit(uses, x)).then(|| {
                let total: i128 = uses.iter().map(|u| x[u.0 .0] as i128).sum();
                format!(
                    "has no four mesh nodes making opposite sides equal on its {total} intervals"
                )
            }),
            Test::Linear(terms, relation, k) => {
                let lhs: i128 = terms.iter().map(|&(c, v)| c as i128 * x[v.0] as i128).sum();
                let k = *k as i128;
                let ok = match relation {
                    Relation::Eq => lhs == k,
                    Relation::Le => lhs <= k,
                    Relation::Ge => lhs >= k,
                    Relation::Even => (lhs - k) % 2 == 0,
                };
                (!ok).then(|| format!("evaluates to {lhs} against {k}"))
            }
        }
    }

    pub fn violation(&self, x: &[i64]) -> Option<Violation> {
        self.broken(x).map(|why| Violation {
            message: format!("{} {why}", self.what),
            span: self.span,
        })
    }
}

/// Every rule of a model and its layouts, plus what is wrong with the layouts themselves.
#[derive(Debug, Clone)]
pub struct Rules {
    pub rules: Vec<Rule>,
    pub structural: Vec<Violation>,
}

impl Rules {
    pub fn new(model: &Model, corners: &Corners) -> Rules {
        let mut rules = Vec::new();
        let structural = each_rule(model, corners, &mut |r| rules.push(r));
        Rules { rules, structural }
    }

    /// Every broken rule for these interval counts (one per curve).
    pub fn violations(&self, intervals: &[i64]) -> Vec<Violation> {
        let mut out = self.structural.clone();
        out.extend(self.rules.iter().filter_map(|r| r.violation(intervals)));
        out
    }
}

/// Hand every rule of the model and its layouts to `emit`, in a fixed order (curves, surfaces,
/// `constrain`, hexable volumes); returns what is wrong with the layouts themselves.
fn each_rule(model: &Model, corners: &Corners, emit: &mut dyn FnMut(Rule)) -> Vec<Violation> {
    let mut structural = Vec::new();
    curve_rules(model, emit);
    // Group the layouts by surface once (a scan per surface would be quadratic).
    let mut layouts_of: Vec<Vec<&Layout>> = vec![Vec::new(); model.surfaces.len()];
    for l in &corners.layouts {
        if let Some(list) = layouts_of.get_mut(l.surface.0) {
            list.push(l);
        }
    }
    for (surface, layouts) in model.surfaces.iter().zip(&layouts_of) {
        let [layout] = layouts.as_slice() else {
            structural.push(Violation {
                message: format!(
                    "{} has {} layouts instead of one",
                    What::named("", "surface", &surface.name, ""),
                    layouts.len()
                ),
                span: surface.name_span,
            });
            continue;
        };
        if let Err(wrong) = surface_rules(surface, layout, emit) {
            structural.push(wrong);
        }
    }
    for c in &model.constraints {
        emit(Rule::new(
            Test::Linear(c.terms.clone(), c.relation, c.constant),
            What::Text("constraint".to_string()),
            c.span,
        ));
    }
    hexable_rules(model, emit);
    structural
}

/// Each curve's own rules: `hard`, `min` (written or the built-in 1), `max`, `even`.
fn curve_rules(model: &Model, emit: &mut dyn FnMut(Rule)) {
    for (i, c) in model.curves.iter().enumerate() {
        let id = CurveId(i);
        let what = What::curve(&c.name);
        if let Some(n) = c.hard {
            emit(Rule::new(
                Test::Exactly(id, n as i64),
                what.clone(),
                c.attrs.hard.unwrap_or(c.name_span),
            ));
        }
        emit(Rule::new(
            Test::AtLeast(id, c.min as i64),
            what.clone(),
            c.attrs.min.unwrap_or(c.name_span),
        ));
        if let Some(m) = c.max {
            emit(Rule::new(
                Test::AtMost(id, m as i64),
                what.clone(),
                c.attrs.max.unwrap_or(c.name_span),
            ));
        }
        if c.even {
            emit(Rule::new(
                Test::EvenSum(vec![id]),
                what,
                c.attrs.even.unwrap_or(c.name_span),
            ));
        }
    }
}

/// The rules of one surface's layout, or what is wrong with the layout itself (node corners
/// that do not fit the loop, corners that do not go round it): then it has no rules to check.
fn surface_rules(
    surface: &Surface,
    layout: &Layout,
    emit: &mut dyn FnMut(Rule),
) -> Result<(), Violation> {
    let what = What::named("", "surface", &surface.name, "");
    let about = |before, after| What::named(before, "surface", &surface.name, after);
    let uses: Vec<CurveId> = surface.outer.uses.iter().map(|u| u.curve).collect();
    let corner_list: &[usize] = match &layout.kind {
        LayoutKind::Map { corners, .. } => corners,
        LayoutKind::Triangle { corners, .. } => corners,
        LayoutKind::NodeMap { plan } => {
            let per_use = &plan.corners_per_use;
            if per_use.len() != uses.len() || per_use.iter().sum::<usize>() != 4 {
                return Err(Violation {
                    message: format!(
                        "{what} has node corners {per_use:?} that do not fit its loop of {} curves",
                        uses.len()
                    ),
                    span: surface.name_span,
                });
            }
            emit(Rule::new(
                Test::NodeCorners(uses.iter().copied().zip(per_use.iter().copied()).collect()),
                about("mapped ", " (corners on mesh nodes)"),
                surface.name_span,
            ));
            return Ok(());
        }
        LayoutKind::Pave => {
            pave_rules(surface, emit);
            return Ok(());
        }
        LayoutKind::Submap { .. } => {
            submap_rules(surface, layout, emit);
            return Ok(());
        }
    };
    let Some(sides) = sides_between(&uses, corner_list) else {
        return Err(Violation {
            message: format!(
                "{what} has corners {corner_list:?} that do not go round its loop of {} curves",
                uses.len()
            ),
            span: surface.name_span,
        });
    };
    if let LayoutKind::Map { .. } = layout.kind {
        for (a, b) in [(0, 2), (1, 3)] {
            emit(Rule::new(
                Test::EqualSums(sides[a].clone(), sides[b].clone()),
                about("mapped ", [" (sides 0 and 2)", " (sides 1 and 3)"][a]),
                surface.name_span,
            ));
        }
    } else {
        emit(Rule::new(
            Test::EvenSum(sides.concat()),
            about("triangle ", ""),
            surface.name_span,
        ));
        emit(Rule::new(
            Test::TriangleSides([sides[0].clone(), sides[1].clone(), sides[2].clone()]),
            about("triangle ", ""),
            surface.name_span,
        ));
    }
    Ok(())
}

/// The curves of each side between consecutive corners (indices into `uses`), or `None` when
/// the corners are not distinct and increasing around the loop (exactly one wrap-around).
fn sides_between(uses: &[CurveId], corner_list: &[usize]) -> Option<Vec<Vec<CurveId>>> {
    let n = corner_list.len();
    let wraps = (0..n)
        .filter(|&k| corner_list[k] >= corner_list[(k + 1) % n])
        .count();
    let in_order = corner_list.iter().all(|&c| c < uses.len()) && (n == 0 || wraps == 1);
    if !in_order {
        return None;
    }
    // The uses from corner `a` up to (not including) corner `b`, walking the loop.
    let walk = |a: usize, b: usize| -> Vec<CurveId> {
        let mut out = vec![uses[a]];
        let mut k = (a + 1) % uses.len();
        while k != b {
            out.push(uses[k]);
            k = (k + 1) % uses.len();
        }
        out
    };
    Some(
        (0..n)
            .map(|k| walk(corner_list[k], corner_list[(k + 1) % n]))
            .collect(),
    )
}

/// Submap: along each axis, the curves running one way sum to those running the other.
fn submap_rules(surface: &Surface, layout: &Layout, emit: &mut dyn FnMut(Rule)) {
    let about = |before, after| What::named(before, "surface", &surface.name, after);
    let loops: Vec<&crate::model::Loop> = surface.loops().collect();
    let curves = |list: &[(usize, usize)]| -> Vec<CurveId> {
        list.iter()
            .filter_map(|&(l, i)| loops.get(l)?.uses.get(i).map(|u| u.curve))
            .collect()
    };
    for (axis, (plus, minus)) in layout.equal_sums().iter().enumerate() {
        emit(Rule::new(
            Test::EqualSums(curves(plus), curves(minus)),
            about("submapped ", [" (axis i)", " (axis j)"][axis]),
            surface.name_span,
        ));
    }
}

/// Pave: an even total over all loops, at least 3 on each loop, and at least 4 on a disk.
fn pave_rules(surface: &Surface, emit: &mut dyn FnMut(Rule)) {
    let what = What::named("", "surface", &surface.name, "");
    let about = |before, after| What::named(before, "surface", &surface.name, after);
    let all: Vec<CurveId> = surface
        .loops()
        .flat_map(|l| l.uses.iter().map(|u| u.curve))
        .collect();
    emit(Rule::new(
        Test::EvenSum(all),
        about("paved ", ""),
        surface.name_span,
    ));
    for (k, l) in surface.loops().enumerate() {
        let cs: Vec<CurveId> = l.uses.iter().map(|u| u.curve).collect();
        emit(Rule::new(
            Test::SumAtLeast(cs.clone(), 3),
            What::Text(format!("loop {k} of paved {what}")),
            l.span,
        ));
        if surface.holes.is_empty() {
            emit(Rule::new(
                Test::SumAtLeast(cs, 4),
                about("paved ", ""),
                l.span,
            ));
        }
    }
}

/// A hexable volume: every curve of each of its surfaces is even.
fn hexable_rules(model: &Model, emit: &mut dyn FnMut(Rule)) {
    for volume in &model.volumes {
        let Some(hexable) = volume.hexable else {
            continue;
        };
        for &s in &volume.surfaces {
            for l in model.surfaces[s.0].loops() {
                for u in &l.uses {
                    emit(Rule::new(
                        Test::EvenSum(vec![u.curve]),
                        What::Text(format!(
                            "curve `{}` of hexable volume `{}`",
                            model.curves[u.curve.0].name, volume.name
                        )),
                        hexable,
                    ));
                }
            }
        }
    }
}

/// Check an assignment from scratch.
pub fn check(model: &Model, corners: &Corners, intervals: &[i64]) -> Vec<Violation> {
    if intervals.len() != model.curves.len() {
        return vec![Violation {
            message: format!(
                "{} interval counts for {} curves",
                intervals.len(),
                model.curves.len()
            ),
            span: Span::new(0, 0),
        }];
    }
    // Rules are tested as they are made: a large model's rules are never all in memory.
    let mut broken = Vec::new();
    let structural = each_rule(model, corners, &mut |r| {
        broken.extend(r.violation(intervals))
    });
    [structural, broken].concat()
}

/// Whether four corners fit on interior nodes of their uses so that the sides are a, b, a, b
/// ([`crate::corners::nodes::corners_fit`]: the rule itself, which the corner stage also uses
/// on hard-set loops).
fn node_corners_fit(uses: &[(CurveId, usize)], x: &[i64]) -> bool {
    let lengths: Vec<i64> = uses.iter().map(|u| x[u.0 .0]).collect();
    let shares: Vec<usize> = uses.iter().map(|u| u.1).collect();
    crate::corners::nodes::corners_fit(&lengths, &shares)
}

#[cfg(test)]
mod node_corner_tests {
    use super::*;

    #[test]
    fn node_corners_need_an_even_loop_with_room_inside_each_use() {
        let disk = [(CurveId(0), 4)];
        assert!(node_corners_fit(&disk, &[38]));
        assert!(node_corners_fit(&disk, &[6]));
        // Odd, or too short for four corners strictly inside the circle plus its vertex.
        assert!(!node_corners_fit(&disk, &[37]));
        assert!(!node_corners_fit(&disk, &[4]));
        let lens = [(CurveId(0), 2), (CurveId(1), 2)];
        assert!(node_corners_fit(&lens, &[35, 35]));
        // Two corners strictly inside an arc of 2 intervals have only node 1 to share.
        assert!(!node_corners_fit(&lens, &[2, 36]));
        assert!(node_corners_fit(&lens, &[3, 35]));
    }

    /// Every placement of the four corners tried one by one (the definition).
    fn brute_force(lengths: &[i64], shares: &[usize]) -> bool {
        let total: i64 = lengths.iter().sum();
        if lengths.iter().any(|&n| n < 1) || total % 2 != 0 || shares.iter().sum::<usize>() != 4 {
            return false;
        }
        let mut ranges = Vec::new();
        let mut start = 0;
        for (&n, &k) in lengths.iter().zip(shares) {
            ranges.extend(std::iter::repeat_n((start, start + n), k));
            start += n;
        }
        let half = total / 2;
        let inside = |p: i64, r: (i64, i64)| r.0 < p && p < r.1;
        (ranges[0].0 + 1..ranges[0].1).any(|c| {
            (1..half).any(|a| {
                let p = [c, c + a, c + half, c + half + a];
                (0..4).all(|k| inside(p[k], ranges[k]))
            })
        })
    }

    #[test]
    fn the_linear_fit_test_agrees_with_trying_every_placement() {
        let mut rng = crate::intervals::testing::Rng::new(0xF17);
        let mut fits = 0;
        for _ in 0..3000 {
            let uses = rng.range(1, 4) as usize;
            let lengths: Vec<i64> = (0..uses).map(|_| rng.range(1, 14) as i64).collect();
            // Four corners shared out over the uses at random.
            let mut shares = vec![0usize; uses];
            for _ in 0..4 {
                shares[rng.range(0, uses as u64 - 1) as usize] += 1;
            }
            let expected = brute_force(&lengths, &shares);
            assert_eq!(
                crate::corners::nodes::corners_fit(&lengths, &shares),
                expected,
                "{lengths:?} {shares:?}"
            );
            fits += usize::from(expected);
        }
        assert!(fits > 300, "only {fits} fitting cases");
    }
}
