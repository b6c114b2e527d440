//! What "close to the goals" means: per-curve deviation, exactly.
//!
//! In: a goal (an exact fraction, see [`super::problem::Goal`]) and an interval count. Out: the
//! curve's deviation as a [`Level`] — an exact fraction, or infinity for the ratio of a curve
//! with 0 intervals — and the inverse: the integer range of counts whose deviation stays within
//! a level. The solver only ever compares levels exactly; floats appear only when printing.
//!
//! * `relative` (the default, the paper's weighting): `|x − g| / g`, so `dev ≤ v` exactly when
//!   `⌈g(1 − v)⌉ ≤ x ≤ ⌊g(1 + v)⌋`.
//! * `ratio` (what Cubit minimises): `max(x / g, g / x)`, so `dev ≤ v` exactly when
//!   `⌈g / v⌉ ≤ x ≤ ⌊g · v⌋`.
//!
//! Both are quasi-convex in `x` (falling up to the goal, rising after it), which is what lets
//! the solver describe "deviation at most v" as a box on `x`.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;

/// `--objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObjectiveKind {
    /// `|x − g| / g`.
    #[default]
    Relative,
    /// `max(x / g, g / x)`.
    Ratio,
}

impl ObjectiveKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ObjectiveKind::Relative => "relative",
            ObjectiveKind::Ratio => "ratio",
        }
    }
}

/// A deviation value. `Finite` levels compare as exact fractions; `Infinite` (the ratio of a
/// curve with no intervals) is above all of them.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    Finite(BigRational),
    Infinite,
}

impl Level {
    pub fn to_f64(&self) -> f64 {
        match self {
            Level::Finite(r) => r.to_f64().unwrap_or(f64::INFINITY),
            Level::Infinite => f64::INFINITY,
        }
    }

    /// The smallest deviation any count can have under `kind` (0, or 1 for the ratio).
    pub fn best(kind: ObjectiveKind) -> Level {
        match kind {
            ObjectiveKind::Relative => Level::Finite(BigRational::zero()),
            ObjectiveKind::Ratio => Level::Finite(BigRational::one()),
        }
    }
}

/// As meshc prints a deviation: three decimals, or `inf`.
impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Level::Infinite => f.write_str("inf"),
            l => write!(f, "{:.3}", l.to_f64()),
        }
    }
}

/// The deviation of `x` intervals from `goal`.
pub fn deviation(kind: ObjectiveKind, goal: &BigRational, x: i64) -> Level {
    let x = BigRational::from_integer(BigInt::from(x));
    match kind {
        ObjectiveKind::Relative => Level::Finite((&x - goal).abs() / goal),
        ObjectiveKind::Ratio => {
            if !x.is_positive() {
                Level::Infinite
            } else {
                let up = &x / goal;
                let down = goal / &x;
                Level::Finite(if up >= down { up } else { down })
            }
        }
    }
}

/// The counts `x` with `deviation(x) ≤ level` (or `< level` when `strict`), as a closed range
/// `(lo, hi)` clamped to `i64`; `None` when no count qualifies. Every such set is an interval
/// because both deviations fall and then rise.
pub fn counts_within(
    kind: ObjectiveKind,
    goal: &BigRational,
    level: &Level,
    strict: bool,
) -> Option<(i64, i64)> {
    let v = match level {
        Level::Infinite => {
            return match (kind, strict) {
                (_, false) | (ObjectiveKind::Relative, true) => Some((i64::MIN, i64::MAX)),
                // every positive count has a finite ratio
                (ObjectiveKind::Ratio, true) => Some((1, i64::MAX)),
            };
        }
        Level::Finite(v) => v,
    };
    counts_within_small(kind, goal, v, strict)
        .unwrap_or_else(|| counts_within_big(kind, goal, v, strict))
}

/// [`counts_within`] for a finite level, in big numbers (whatever the fractions' size).
fn counts_within_big(
    kind: ObjectiveKind,
    goal: &BigRational,
    v: &BigRational,
    strict: bool,
) -> Option<(i64, i64)> {
    // The real interval [a, b] where the deviation is ≤ v; the integer range is [⌈a⌉, ⌊b⌋],
    // or with `strict` the open (a, b): [⌊a⌋ + 1, ⌈b⌉ − 1].
    let (a, b) = match kind {
        ObjectiveKind::Relative => {
            if v.is_negative() || (strict && v.is_zero()) {
                return None;
            }
            let one = BigRational::one();
            (goal * (&one - v), goal * (&one + v))
        }
        ObjectiveKind::Ratio => {
            let one = BigRational::one();
            match v.cmp(&one) {
                Ordering::Less => return None,
                Ordering::Equal if strict => return None,
                _ => {}
            }
            (goal / v, goal * v)
        }
    };
    let (lo, hi) = if strict {
        (a.floor().to_integer() + 1, b.ceil().to_integer() - 1)
    } else {
        (a.ceil().to_integer(), b.floor().to_integer())
    };
    let (lo, hi) = (saturate(&lo), saturate(&hi));
    (lo <= hi).then_some((lo, hi))
}

/// [`counts_within`] for a finite level in machine integers, when the goal's and the level's
/// fractions fit in `i64` (decimal goals and the deviations of counts from them do): the same
/// interval ends as exact fractions `N / D` of `i128`, without a big-number division. `None`
/// when a fraction does not fit or a product would overflow.
fn counts_within_small(
    kind: ObjectiveKind,
    goal: &BigRational,
    v: &BigRational,
    strict: bool,
) -> Option<Option<(i64, i64)>> {
    let small = |r: &BigRational| Some((r.numer().to_i64()? as i128, r.denom().to_i64()? as i128));
    let ((n, d), (p, q)) = (small(goal)?, small(v)?);
    // Ends a = an / ad and b = bn / bd, denominators positive.
    let ((an, ad), (bn, bd)) = match kind {
        ObjectiveKind::Relative => {
            if p < 0 || (strict && p == 0) {
                return Some(None);
            }
            let den = d.checked_mul(q)?;
            ((n.checked_mul(q - p)?, den), (n.checked_mul(q + p)?, den))
        }
        ObjectiveKind::Ratio => {
            if p < q || (strict && p == q) {
                return Some(None);
            }
            (
                (n.checked_mul(q)?, d.checked_mul(p)?),
                (n.checked_mul(p)?, d.checked_mul(q)?),
            )
        }
    };
    let floor = |num: i128, den: i128| num.div_euclid(den);
    let ceil = |num: i128, den: i128| -(-num).div_euclid(den);
    let (lo, hi) = if strict {
        (floor(an, ad) + 1, ceil(bn, bd) - 1)
    } else {
        (ceil(an, ad), floor(bn, bd))
    };
    let clamp = |x: i128| x.clamp(i64::MIN as i128, i64::MAX as i128) as i64;
    let (lo, hi) = (clamp(lo), clamp(hi));
    Some((lo <= hi).then_some((lo, hi)))
}

fn saturate(n: &BigInt) -> i64 {
    n.to_i64()
        .unwrap_or(if n.is_negative() { i64::MIN } else { i64::MAX })
}

/// A deviation compared exactly but cheaply: by its floating-point value when two values are
/// clearly apart (more than a billionth relative, far above the rounding of one division),
/// and otherwise by the exact fractions, built only then. The fast paths sort and compare
/// millions of deviations; this keeps them exact without a big-number division each time.
#[derive(Debug, Clone, Copy)]
pub struct FastLevel<'a> {
    approx: f64,
    kind: ObjectiveKind,
    goal: &'a BigRational,
    x: i64,
}

impl<'a> FastLevel<'a> {
    /// The deviation of `x` intervals from `goal`, whose value as a float is `goal_f64`.
    pub fn new(kind: ObjectiveKind, goal: &'a BigRational, goal_f64: f64, x: i64) -> Self {
        let xf = x as f64;
        let approx = match kind {
            ObjectiveKind::Relative => (xf - goal_f64).abs() / goal_f64,
            ObjectiveKind::Ratio if x <= 0 => f64::INFINITY,
            ObjectiveKind::Ratio => (xf / goal_f64).max(goal_f64 / xf),
        };
        FastLevel {
            approx,
            kind,
            goal,
            x,
        }
    }

    pub fn exact(&self) -> Level {
        deviation(self.kind, self.goal, self.x)
    }

    /// The exact deviation as a fraction `(p, q)` of machine integers, when the goal's own
    /// fraction fits: `|x·d − n| / n` (relative) or the larger of `x·d / n` and `n / (x·d)`
    /// (ratio) for the goal `n / d`. Comparing two of these by cross-multiplication is exact
    /// and needs no big-number division.
    fn fraction(&self) -> Option<(i128, i128)> {
        let n = i128::from(self.goal.numer().to_i64()?);
        let d = i128::from(self.goal.denom().to_i64()?);
        let xd = i128::from(self.x).checked_mul(d)?;
        match self.kind {
            ObjectiveKind::Relative => Some(((xd - n).abs(), n)),
            ObjectiveKind::Ratio if self.x <= 0 => None,
            ObjectiveKind::Ratio => Some(if xd >= n { (xd, n) } else { (n, xd) }),
        }
    }
}

impl Ord for FastLevel<'_> {
    fn cmp(&self, other: &Self) -> Ordering {
        let (a, b) = (self.approx, other.approx);
        if a.is_finite() && b.is_finite() {
            let scale = a.abs().max(b.abs());
            if (a - b).abs() > 1e-9 * scale && scale > 1e-12 {
                return a.partial_cmp(&b).unwrap_or(Ordering::Equal);
            }
        }
        if self.goal == other.goal && self.x == other.x {
            return Ordering::Equal;
        }
        if let (Some((p1, q1)), Some((p2, q2))) = (self.fraction(), other.fraction()) {
            if let (Some(a), Some(b)) = (p1.checked_mul(q2), p2.checked_mul(q1)) {
                return a.cmp(&b);
            }
        }
        self.exact().cmp(&other.exact())
    }
}

impl PartialOrd for FastLevel<'_> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for FastLevel<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for FastLevel<'_> {}

/// A unit step of one variable under the ranked cost of `docs/solver.md`: the deviation it
/// moves to and the one it leaves (`None` when it has no goal or the deviation stays), its
/// direction (±1) and the variable's index.
pub type UnitStep<'a> = (Option<(FastLevel<'a>, FastLevel<'a>)>, i64, usize);

/// Compare the costs of two unit steps exactly: `W^to − W^from` (a larger deviation weighs more
/// than any number of smaller ones), then the tie-break's `delta·ε^index` (a smaller index
/// weighs more).
pub fn cmp_unit_steps(a: &UnitStep<'_>, b: &UnitStep<'_>) -> Ordering {
    let mut terms: Vec<(&FastLevel<'_>, i32)> = Vec::with_capacity(4);
    if let Some((to, from)) = &a.0 {
        terms.push((to, 1));
        terms.push((from, -1));
    }
    if let Some((to, from)) = &b.0 {
        terms.push((to, -1));
        terms.push((from, 1));
    }
    terms.sort_by(|x, y| y.0.cmp(x.0));
    let mut k = 0;
    while k < terms.len() {
        let mut net = 0;
        let mut j = k;
        while j < terms.len() && terms[j].0 == terms[k].0 {
            net += terms[j].1;
            j += 1;
        }
        if net != 0 {
            return net.cmp(&0);
        }
        k = j;
    }
    match (a.1 > 0, b.1 > 0) {
        (false, true) => Ordering::Less,
        (true, false) => Ordering::Greater,
        (true, true) => b.2.cmp(&a.2),
        (false, false) => a.2.cmp(&b.2),
    }
}

/// An exact fraction from a decimal such as `7.5`, `-0.125` or `1e-3`.
pub fn decimal_to_rational(text: &str) -> Option<BigRational> {
    let text = text.trim();
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
        None => (text, 0),
    };
    let (negative, digits) = match mantissa.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, mantissa.strip_prefix('+').unwrap_or(mantissa)),
    };
    let (whole, fraction) = match digits.split_once('.') {
        Some((w, f)) => (w, f),
        None => (digits, ""),
    };
    if whole.is_empty() && fraction.is_empty()
        || !whole
            .bytes()
            .chain(fraction.bytes())
            .all(|b| b.is_ascii_digit())
    {
        return None;
    }
    let all: String = format!("{whole}{fraction}");
    let mut numerator: BigInt = all.parse().ok()?;
    if negative {
        numerator = -numerator;
    }
    let scale = exponent.checked_sub(i32::try_from(fraction.len()).ok()?)?;
    let ten = BigInt::from(10);
    let power = num_traits::pow(ten, scale.unsigned_abs() as usize);
    Some(if scale >= 0 {
        BigRational::from_integer(numerator * power)
    } else {
        BigRational::new(numerator, power)
    })
}

/// Deviations sorted from worst to best: the vector the solver minimises lexicographically.
pub fn sorted_descending(mut levels: Vec<Level>) -> Vec<Level> {
    levels.sort_by(|a, b| b.cmp(a));
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(text: &str) -> BigRational {
        decimal_to_rational(text).unwrap()
    }

    fn fin(text: &str) -> Level {
        Level::Finite(q(text))
    }

    #[test]
    fn decimals_read_exactly() {
        assert_eq!(q("7.5"), BigRational::new(15.into(), 2.into()));
        assert_eq!(q("0.1"), BigRational::new(1.into(), 10.into()));
        assert_eq!(q("-1.5e-3"), BigRational::new((-3).into(), 2000.into()));
        assert_eq!(q("12"), BigRational::from_integer(12.into()));
        assert_eq!(q("2e3"), BigRational::from_integer(2000.into()));
        assert!(decimal_to_rational("1.2.3").is_none());
        assert!(decimal_to_rational("").is_none());
        assert!(decimal_to_rational("x").is_none());
    }

    #[test]
    fn relative_and_ratio_deviations_are_exact() {
        let g = q("2.5");
        assert_eq!(deviation(ObjectiveKind::Relative, &g, 3), fin("0.2"));
        assert_eq!(deviation(ObjectiveKind::Relative, &g, 2), fin("0.2"));
        assert_eq!(deviation(ObjectiveKind::Ratio, &g, 5), fin("2"));
        assert_eq!(deviation(ObjectiveKind::Ratio, &g, 2), fin("1.25"));
        assert_eq!(deviation(ObjectiveKind::Ratio, &g, 0), Level::Infinite);
        assert_eq!(deviation(ObjectiveKind::Relative, &g, 0), fin("1"));
    }

    /// The fast comparison orders deviations exactly as the fractions do, near ties included.
    #[test]
    fn fast_levels_compare_like_exact_ones() {
        let goals: Vec<BigRational> = [
            "2.5",
            "3",
            "7.3",
            "0.1",
            "0.30000000000000004",
            "10",
            "1e-3",
            "6.6",
        ]
        .iter()
        .map(|g| q(g))
        .collect();
        for kind in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            let mut all = Vec::new();
            for g in &goals {
                let gf = g.to_f64().unwrap();
                for x in 0..25 {
                    all.push(FastLevel::new(kind, g, gf, x));
                }
            }
            for a in &all {
                for b in &all {
                    assert_eq!(a.cmp(b), a.exact().cmp(&b.exact()), "{kind:?} {a:?} {b:?}");
                }
            }
        }
    }

    /// The ranges agree with the deviation, count by count, for both objectives.
    #[test]
    fn counts_within_matches_deviation_everywhere() {
        for kind in [ObjectiveKind::Relative, ObjectiveKind::Ratio] {
            for goal in ["1", "2", "2.5", "7.3", "0.4", "10"] {
                let g = q(goal);
                let mut levels: Vec<Level> = (0..30).map(|x| deviation(kind, &g, x)).collect();
                levels.push(fin("0.3333"));
                levels.push(fin("0"));
                levels.push(fin("1"));
                for level in &levels {
                    for strict in [false, true] {
                        let range = counts_within(kind, &g, level, strict);
                        if let Level::Finite(v) = level {
                            let big = counts_within_big(kind, &g, v, strict);
                            assert_eq!(range, big, "{kind:?} g={goal} {level:?} {strict}");
                        }
                        for x in 0..30 {
                            let d = deviation(kind, &g, x);
                            let inside = if strict { d < *level } else { d <= *level };
                            let in_range = range.is_some_and(|(lo, hi)| lo <= x && x <= hi);
                            assert_eq!(inside, in_range, "{kind:?} g={goal} x={x} {level:?}");
                        }
                    }
                }
            }
        }
    }
}
