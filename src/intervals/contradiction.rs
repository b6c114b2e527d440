//! The contradiction checks that need no MILP: what an explanation is made of and what the
//! solvers ask before any search.
//!
//! In: a [`Problem`] and one of its [`Block`]s, or a set of its rows and bounds ([`Item`]s).
//! Out: a small infeasible set found without a search (a fixed row that cannot hold, two rows
//! with no whole number between them, a contradiction of the lattice mod a few primes), or a
//! [`Certificate`] that proves a set infeasible in exact integer arithmetic, re-checked before
//! anyone relies on it. The exact methods ([`super::general`], [`super::relax`]) ask
//! [`integer_contradiction`] before a MILP backend searches for a point that does not exist;
//! [`super::explain`] builds its explanations from the rest. Neither depends on the other
//! through this module.

use super::problem::{Block, Problem, RowRelation, VarId};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

/// One row or one bound of the problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Item {
    /// Index into [`Problem::rows`].
    Row(usize),
    /// The variable's lower bound.
    Lower(VarId),
    /// The variable's upper bound.
    Upper(VarId),
}

/// The proof that the items have no common integer point.
#[derive(Debug, Clone, PartialEq)]
pub enum Certificate {
    /// `multipliers[i]` times the linear form of `items[i]` (see [`linear_form`]) sum to `0 ≥ total`
    /// (or `0 = total` when every item with a nonzero multiplier is an equality), `total > 0`
    /// (`≠ 0` for equalities).
    Farkas {
        multipliers: Vec<BigInt>,
        total: BigInt,
    },
    /// The same combination has every coefficient divisible by `modulus` and a constant `total`
    /// that is not. Only equalities and (for `modulus` 2) parity rows take part.
    Modular {
        multipliers: Vec<BigInt>,
        modulus: BigInt,
        total: BigInt,
    },
    /// Two items bound one combination `P` of curves (coprime integer coefficients) from both
    /// sides, `m·P ≥ k` and `n·P ≤ l`, and no whole number lies between `k/m` and `l/n`
    /// (`1 ≤ 3 a − 3 b ≤ 2` puts `a − b` between 1/3 and 2/3). Indices into the items.
    Rounding { lower: usize, upper: usize },
    /// The linear relaxation is feasible, and no integer point exists.
    IntegerOnly,
}

/// The factor `m ≠ 0` with which a form's terms are `m·P` for a combination `P` (sorted by
/// curve); `None` when they are not a multiple of `P`.
pub(crate) fn multiple_of(form: &LinearForm, p: &[(i64, VarId)]) -> Option<i64> {
    let mut terms = form.terms.clone();
    terms.sort_by_key(|t| t.1);
    let (&(c0, v0), &(p0, w0)) = (terms.first()?, p.first()?);
    if terms.len() != p.len() || v0 != w0 || c0 % p0 != 0 {
        return None;
    }
    let m = c0 / p0;
    terms
        .iter()
        .zip(p)
        .all(|(&(c, v), &(q, w))| v == w && c == m * q)
        .then_some(m)
}

/// The coprime combination of a form's terms, sorted by variable, first coefficient positive.
fn primitive_terms(form: &LinearForm) -> Vec<(i64, VarId)> {
    let mut terms = form.terms.clone();
    terms.sort_by_key(|t| t.1);
    let g = terms
        .iter()
        .fold(0i64, |acc, &(c, _)| gcd_i64(acc, c))
        .max(1);
    let sign = if terms.first().is_some_and(|t| t.0 < 0) {
        -1
    } else {
        1
    };
    terms.iter().map(|&(c, v)| (c / g * sign, v)).collect()
}

/// The whole-number range a form gives `P` (`lo`, `hi`; `None` for no limit), if its terms are
/// a multiple of `P`.
fn range_of(form: &LinearForm, p: &[(i64, VarId)]) -> Option<(Option<BigInt>, Option<BigInt>)> {
    let m = multiple_of(form, p)?;
    let k = BigRational::new(BigInt::from(form.constant), BigInt::from(m));
    let (ceil, floor) = (k.ceil().to_integer(), k.floor().to_integer());
    match (form.relation, m > 0) {
        (RowRelation::Eq, _) => Some((Some(ceil), Some(floor))),
        (RowRelation::Ge, true) => Some((Some(ceil), None)),
        (RowRelation::Ge, false) => Some((None, Some(floor))),
        _ => None,
    }
}

/// A combination of curves (coprime coefficients, sorted by curve) with the least and the
/// greatest whole value two items allow it.
pub type Rounded = (Vec<(i64, VarId)>, BigInt, BigInt);

/// The combination, least whole value from `lower` and greatest from `upper`, when the
/// certificate holds (least > greatest).
pub fn rounding_bounds(forms: &[LinearForm], lower: usize, upper: usize) -> Option<Rounded> {
    let (f, g) = (forms.get(lower)?, forms.get(upper)?);
    if lower == upper || f.terms.is_empty() {
        return None;
    }
    let p = primitive_terms(f);
    let lo = range_of(f, &p)?.0?;
    let hi = range_of(g, &p)?.1?;
    (lo > hi).then_some((p, lo, hi))
}

/// How an item reads as `Σ c·x  relation  constant`, with `≤` turned into `≥`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinearForm {
    pub terms: Vec<(i64, VarId)>,
    /// `Eq`, `Ge` or `Even`.
    pub relation: RowRelation,
    pub constant: i64,
}

/// The linear form of an item.
pub fn linear_form(problem: &Problem, item: Item) -> LinearForm {
    match item {
        Item::Row(r) => {
            let row = &problem.rows[r];
            match row.relation {
                RowRelation::Le => LinearForm {
                    terms: row.terms.iter().map(|&(c, v)| (-c, v)).collect(),
                    relation: RowRelation::Ge,
                    constant: -row.constant,
                },
                relation => LinearForm {
                    terms: row.terms.clone(),
                    relation,
                    constant: row.constant,
                },
            }
        }
        Item::Lower(v) => LinearForm {
            terms: vec![(1, v)],
            relation: RowRelation::Ge,
            constant: problem.variable(v).lower.value,
        },
        Item::Upper(v) => LinearForm {
            terms: vec![(-1, v)],
            relation: RowRelation::Ge,
            constant: -problem
                .variable(v)
                .upper
                .as_ref()
                .map_or(i64::MAX, |b| b.value),
        },
    }
}

/// Blocks with at most this many variables get the lattice check ([`lattice_contradiction`])
/// before any MILP query: dense elimination mod a few primes, cheap at this size.
pub const LATTICE_CHECK_LIMIT: usize = 64;

/// A modular certificate built from the block's equalities, parity rows and fixed variables
/// alone, bounds aside: then no integer point exists at all (`3 a = 3 b + 1`), whatever the
/// bounds. Asking a MILP backend instead can take forever: with unbounded variables microlp's
/// branch and bound never ends on such a block (and grows to gigabytes). Returns the items with
/// a nonzero multiplier and the verified certificate over them; `None` for blocks above
/// [`LATTICE_CHECK_LIMIT`] variables or without such a certificate.
pub fn lattice_contradiction(problem: &Problem, block: &Block) -> Option<(Vec<Item>, Certificate)> {
    if block.variables.len() > LATTICE_CHECK_LIMIT {
        return None;
    }
    let mut items: Vec<Item> = block
        .rows
        .iter()
        .filter(|&&r| {
            matches!(
                problem.rows[r].relation,
                RowRelation::Eq | RowRelation::Even
            )
        })
        .map(|&r| Item::Row(r))
        .collect();
    for &v in &block.variables {
        let var = problem.variable(v);
        if var
            .upper
            .as_ref()
            .is_some_and(|u| u.value == var.lower.value)
        {
            items.push(Item::Lower(v));
            items.push(Item::Upper(v));
        }
    }
    if items.is_empty() {
        return None;
    }
    let forms: Vec<LinearForm> = items.iter().map(|&i| linear_form(problem, i)).collect();
    let Certificate::Modular {
        multipliers,
        modulus,
        total,
    } = modular(&forms)?
    else {
        return None;
    };
    // Keep the items the certificate uses; a fixed variable keeps both of its bounds.
    let used = |k: usize| {
        !multipliers[k].is_zero()
            || match items[k] {
                Item::Upper(v) => items
                    .iter()
                    .zip(&multipliers)
                    .any(|(i, y)| *i == Item::Lower(v) && !y.is_zero()),
                _ => false,
            }
    };
    let keep: Vec<usize> = (0..items.len()).filter(|&k| used(k)).collect();
    let support: Vec<Item> = keep.iter().map(|&k| items[k]).collect();
    let certificate = Certificate::Modular {
        multipliers: keep.iter().map(|&k| multipliers[k].clone()).collect(),
        modulus,
        total,
    };
    let support_forms: Vec<LinearForm> = support.iter().map(|&i| linear_form(problem, i)).collect();
    verify_forms(&support_forms, &certificate).then_some((support, certificate))
}

/// Items of the block that have no integer point on their own, found without a MILP query:
/// a [`fixed_row_contradiction`], a [`lattice_contradiction`], or a [`rounding_gap`]. `None`
/// does not mean feasible.
pub fn integer_contradiction(problem: &Problem, block: &Block) -> Option<Vec<Item>> {
    fixed_row_contradiction(problem, block)
        .or_else(|| lattice_contradiction(problem, block).map(|(support, _)| support))
        .or_else(|| rounding_gap(problem, block))
}

/// The most direct contradiction: one row of the block all of whose curves are fixed (hard-set)
/// and which fails at those counts (`x` hard-set to 5 against "`x` is even"), with the bounds
/// that fix them. Preferred to a [`lattice_contradiction`], whose certificate may route the
/// same parity through other rows (a mapped side, then another curve's `even`), so that a
/// fix of one of those rows would leave the direct contradiction standing.
pub fn fixed_row_contradiction(problem: &Problem, block: &Block) -> Option<Vec<Item>> {
    let fixed = |v: VarId| {
        let var = problem.variable(v);
        var.upper
            .as_ref()
            .filter(|u| u.value == var.lower.value)
            .map(|_| var.lower.value)
    };
    block.rows.iter().find_map(|&r| {
        let row = &problem.rows[r];
        if row.terms.is_empty() || !row.terms.iter().all(|&(_, v)| fixed(v).is_some()) {
            return None;
        }
        if row.holds_with(|v| fixed(v).unwrap_or(0)) {
            return None;
        }
        // The row, then each variable's bounds in variable order (as the other searches list
        // them, so explanations name the curves in the same order).
        let mut vars: Vec<VarId> = row.terms.iter().map(|&(_, v)| v).collect();
        vars.sort();
        vars.dedup();
        let mut items = vec![Item::Row(r)];
        for v in vars {
            items.extend([Item::Lower(v), Item::Upper(v)]);
        }
        Some(items)
    })
}

/// Two rows or bounds on the same combination of curves, up to a factor, that leave it no whole
/// value: `3 a − 3 b ≥ 1` and `3 a − 3 b ≤ 2` put `a − b` between 1/3 and 2/3. The LP
/// relaxation is feasible, and with unbounded curves a MILP backend would branch forever.
/// Linear in the block's rows.
pub fn rounding_gap(problem: &Problem, block: &Block) -> Option<Vec<Item>> {
    // Per primitive combination (sorted terms, coprime, first coefficient positive): the
    // greatest lower and least upper bound on its value, with the item that gives each.
    type Range = (Option<(i128, Item)>, Option<(i128, Item)>);
    let mut ranges: std::collections::BTreeMap<Vec<(i64, VarId)>, Range> = Default::default();
    let mut tighten = |key: Vec<(i64, VarId)>, lo: Option<i128>, hi: Option<i128>, item: Item| {
        let range = ranges.entry(key).or_insert((None, None));
        if let Some(lo) = lo {
            if range.0.is_none_or(|(l, _)| lo > l) {
                range.0 = Some((lo, item));
            }
        }
        if let Some(hi) = hi {
            if range.1.is_none_or(|(h, _)| hi < h) {
                range.1 = Some((hi, item));
            }
        }
    };
    let floor_div = |a: i128, b: i128| a.div_euclid(b);
    let ceil_div = |a: i128, b: i128| -(-a).div_euclid(b);
    for &r in &block.rows {
        let row = &problem.rows[r];
        if row.relation == RowRelation::Even || row.terms.is_empty() {
            continue;
        }
        let mut terms = row.terms.clone();
        terms.sort_by_key(|t| t.1);
        let g = terms
            .iter()
            .fold(0i64, |acc, &(c, _)| gcd_i64(acc, c))
            .max(1);
        let sign = if terms[0].0 < 0 { -1 } else { 1 };
        let key: Vec<(i64, VarId)> = terms.iter().map(|&(c, v)| (c / g * sign, v)).collect();
        // The row bounds sign·L/g, with L = Σ c·x.
        let k = i128::from(row.constant) * i128::from(sign);
        let g = i128::from(g);
        let (at_least, at_most) = match (row.relation, sign) {
            (RowRelation::Eq, _) => (true, true),
            (RowRelation::Ge, 1) | (RowRelation::Le, -1) => (true, false),
            _ => (false, true),
        };
        tighten(
            key,
            at_least.then(|| ceil_div(k, g)),
            at_most.then(|| floor_div(k, g)),
            Item::Row(r),
        );
    }
    for &v in &block.variables {
        let var = problem.variable(v);
        tighten(
            vec![(1, v)],
            Some(i128::from(var.lower.value)),
            None,
            Item::Lower(v),
        );
        if let Some(upper) = &var.upper {
            tighten(
                vec![(1, v)],
                None,
                Some(i128::from(upper.value)),
                Item::Upper(v),
            );
        }
    }
    ranges.into_values().find_map(|range| match range {
        (Some((lo, a)), Some((hi, b))) if lo > hi => {
            let mut items = vec![a];
            if b != a {
                items.push(b);
            }
            items.sort();
            Some(items)
        }
        _ => None,
    })
}

fn gcd_i64(a: i64, b: i64) -> i64 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    i64::try_from(a).unwrap_or(i64::MAX)
}

/// A certificate for the items, verified; [`Certificate::IntegerOnly`] when none is found.
pub fn certify(problem: &Problem, items: &[Item]) -> Certificate {
    let forms: Vec<LinearForm> = items.iter().map(|&i| linear_form(problem, i)).collect();
    if let Some(c) = farkas(&forms) {
        if verify_forms(&forms, &c) {
            return c;
        }
    }
    if let Some(c) = modular(&forms) {
        if verify_forms(&forms, &c) {
            return c;
        }
    }
    for lower in 0..forms.len() {
        for upper in 0..forms.len() {
            let c = Certificate::Rounding { lower, upper };
            if verify_forms(&forms, &c) {
                return c;
            }
        }
    }
    Certificate::IntegerOnly
}

/// The combination `Σ y_i·form_i`: coefficients per variable (sorted, zeros dropped) and the
/// constant.
pub fn combine(forms: &[LinearForm], multipliers: &[BigInt]) -> (Vec<(BigInt, VarId)>, BigInt) {
    let mut coefficients: std::collections::BTreeMap<VarId, BigInt> = Default::default();
    let mut constant = BigInt::zero();
    for (form, y) in forms.iter().zip(multipliers) {
        if y.is_zero() {
            continue;
        }
        for &(c, v) in &form.terms {
            *coefficients.entry(v).or_insert_with(BigInt::zero) += y * BigInt::from(c);
        }
        constant += y * BigInt::from(form.constant);
    }
    let terms = coefficients
        .into_iter()
        .filter(|(_, c)| !c.is_zero())
        .map(|(v, c)| (c, v))
        .collect();
    (terms, constant)
}

pub(crate) fn verify_forms(forms: &[LinearForm], certificate: &Certificate) -> bool {
    match certificate {
        Certificate::IntegerOnly => true,
        Certificate::Rounding { lower, upper } => rounding_bounds(forms, *lower, *upper).is_some(),
        Certificate::Farkas { multipliers, total } => {
            if multipliers.len() != forms.len() || multipliers.iter().all(Zero::is_zero) {
                return false;
            }
            let mut all_equal = true;
            for (form, y) in forms.iter().zip(multipliers) {
                match form.relation {
                    RowRelation::Ge if y.is_negative() => return false,
                    RowRelation::Ge if y.is_positive() => all_equal = false,
                    RowRelation::Even if !y.is_zero() => return false,
                    _ => {}
                }
            }
            let (terms, constant) = combine(forms, multipliers);
            terms.is_empty()
                && &constant == total
                && if all_equal {
                    !constant.is_zero()
                } else {
                    constant.is_positive()
                }
        }
        Certificate::Modular {
            multipliers,
            modulus,
            total,
        } => {
            if multipliers.len() != forms.len() || *modulus < BigInt::from(2) {
                return false;
            }
            for (i, (form, y)) in forms.iter().zip(multipliers).enumerate() {
                match form.relation {
                    RowRelation::Ge if !y.is_zero() && !fixes_variable(forms, i) => return false,
                    // y·(Σ c·x − k) is a multiple of 2y, so it is 0 mod `modulus` only if
                    // `modulus` divides 2y.
                    RowRelation::Even if !(BigInt::from(2) * y % modulus).is_zero() => {
                        return false
                    }
                    _ => {}
                }
            }
            let (terms, constant) = combine(forms, multipliers);
            terms.iter().all(|(c, _)| (c % modulus).is_zero())
                && &constant == total
                && !(constant % modulus).is_zero()
        }
    }
}

/// The variables the forms mention, sorted.
fn variables(forms: &[LinearForm]) -> Vec<VarId> {
    let mut vars: Vec<VarId> = forms
        .iter()
        .flat_map(|f| f.terms.iter().map(|&(_, v)| v))
        .collect();
    vars.sort();
    vars.dedup();
    vars
}

/// A Farkas certificate from the null space of the items' coefficients (parity rows left out):
/// for an irreducible infeasible linear system it is one-dimensional.
fn farkas(forms: &[LinearForm]) -> Option<Certificate> {
    let linear: Vec<usize> = (0..forms.len())
        .filter(|&i| forms[i].relation != RowRelation::Even)
        .collect();
    let vars = variables(forms);
    // Matrix: one row per variable, one column per linear item.
    let matrix: Vec<Vec<BigRational>> = vars
        .iter()
        .map(|&v| {
            linear
                .iter()
                .map(|&i| {
                    let c = forms[i]
                        .terms
                        .iter()
                        .find(|&&(_, w)| w == v)
                        .map_or(0, |&(c, _)| c);
                    BigRational::from_integer(BigInt::from(c))
                })
                .collect()
        })
        .collect();
    let basis = null_space(matrix, linear.len());
    for y in &basis {
        let y = primitive(y);
        for sign in [BigInt::one(), -BigInt::one()] {
            let mut multipliers = vec![BigInt::zero(); forms.len()];
            for (k, &i) in linear.iter().enumerate() {
                multipliers[i] = &y[k] * &sign;
            }
            let (terms, total) = combine(forms, &multipliers);
            let c = Certificate::Farkas {
                multipliers,
                total: total.clone(),
            };
            if terms.is_empty() && verify_forms(forms, &c) {
                return Some(c);
            }
        }
    }
    None
}

/// A basis of `{y : M y = 0}` for an `m × n` rational matrix, by reduced row echelon form.
#[allow(clippy::needless_range_loop)] // row operations read one row while writing another
fn null_space(mut m: Vec<Vec<BigRational>>, n: usize) -> Vec<Vec<BigRational>> {
    let mut pivots: Vec<usize> = Vec::new();
    let mut row = 0;
    for col in 0..n {
        let Some(p) = (row..m.len()).find(|&r| !m[r][col].is_zero()) else {
            continue;
        };
        m.swap(row, p);
        let pivot = m[row][col].clone();
        for x in m[row].iter_mut() {
            *x = &*x / &pivot;
        }
        for r in 0..m.len() {
            if r != row && !m[r][col].is_zero() {
                let f = m[r][col].clone();
                for c in 0..n {
                    let sub = &f * &m[row][c];
                    m[r][c] = &m[r][c] - sub;
                }
            }
        }
        pivots.push(col);
        row += 1;
        if row == m.len() {
            break;
        }
    }
    let free: Vec<usize> = (0..n).filter(|c| !pivots.contains(c)).collect();
    free.iter()
        .map(|&f| {
            let mut y = vec![BigRational::zero(); n];
            y[f] = BigRational::one();
            for (r, &p) in pivots.iter().enumerate() {
                y[p] = -m[r][f].clone();
            }
            y
        })
        .collect()
}

/// The rational vector scaled to coprime integers.
fn primitive(y: &[BigRational]) -> Vec<BigInt> {
    let lcm = y.iter().fold(BigInt::one(), |acc, q| {
        let g = gcd(&acc, q.denom());
        &acc / g * q.denom()
    });
    let ints: Vec<BigInt> = y.iter().map(|q| (q * &lcm).to_integer()).collect();
    let g = ints.iter().fold(BigInt::zero(), |acc, x| gcd(&acc, x));
    if g.is_zero() {
        return ints;
    }
    ints.into_iter().map(|x| x / &g).collect()
}

/// The non-negative greatest common divisor (Euclid).
fn gcd(a: &BigInt, b: &BigInt) -> BigInt {
    let (mut a, mut b) = (a.abs(), b.abs());
    while !b.is_zero() {
        let r = &a % &b;
        a = b;
        b = r;
    }
    a
}

/// A modular certificate: multipliers mod a prime `p` that cancel every coefficient mod `p` and
/// leave a constant that is not `0 mod p`. Equalities take part for every `p`; parity rows only
/// for `p = 2`. A variable whose lower and upper bounds are both items and equal counts as the
/// equality `x = value` (its two bound items carry multipliers `y` and `−y`).
fn modular(forms: &[LinearForm]) -> Option<Certificate> {
    // Equalities usable mod p: (form indices with their signs, terms, constant).
    let mut equalities: Vec<Column> = Vec::new();
    let mut parities: Vec<usize> = Vec::new();
    for (i, f) in forms.iter().enumerate() {
        match f.relation {
            RowRelation::Eq => equalities.push((vec![(i, 1)], f.terms.clone(), f.constant)),
            RowRelation::Even => parities.push(i),
            _ => {}
        }
    }
    // Fixed variables: `x ≥ a` and `−x ≥ −a`.
    for (i, f) in forms.iter().enumerate() {
        if fixes_variable(forms, i) {
            // The multiplier goes on the lower bound, read as `x = a`.
            equalities.push((vec![(i, 1)], f.terms.clone(), f.constant));
        }
    }
    let mut candidates: Vec<u64> = vec![2];
    let mut push_factors = |mut x: u64| {
        let mut d = 2;
        while d * d <= x && d < 100_000 {
            while x % d == 0 {
                candidates.push(d);
                x /= d;
            }
            d += 1;
        }
        if x > 1 && x < 1 << 31 {
            candidates.push(x);
        }
    };
    for f in forms {
        for &(c, _) in &f.terms {
            push_factors(c.unsigned_abs());
        }
    }
    for p in [3u64, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47] {
        candidates.push(p);
    }
    candidates.sort();
    candidates.dedup();
    let vars = variables(forms);
    for p in candidates {
        // Unknowns: one multiplier per equality, plus one per parity row when p = 2.
        let mut columns: Vec<Column> = equalities.clone();
        if p == 2 {
            for &i in &parities {
                columns.push((vec![(i, 1)], forms[i].terms.clone(), forms[i].constant));
            }
        }
        if columns.is_empty() {
            continue;
        }
        // Equations mod p: for each variable Σ y_j c_jv ≡ 0, and Σ y_j k_j ≡ 1.
        let mut rows: Vec<Vec<u64>> = vars
            .iter()
            .map(|&v| {
                columns
                    .iter()
                    .map(|(_, terms, _)| {
                        let c = terms.iter().find(|&&(_, w)| w == v).map_or(0, |&(c, _)| c);
                        c.rem_euclid(p as i64) as u64
                    })
                    .collect()
            })
            .collect();
        let mut rhs = vec![0u64; rows.len()];
        rows.push(
            columns
                .iter()
                .map(|(_, _, k)| k.rem_euclid(p as i64) as u64)
                .collect(),
        );
        rhs.push(1);
        let Some(y) = solve_mod(rows, rhs, p) else {
            continue;
        };
        let mut multipliers = vec![BigInt::zero(); forms.len()];
        for (j, (uses, _, _)) in columns.iter().enumerate() {
            // Prefer small signed multipliers: y or y − p.
            let yj = y[j] as i64;
            let yj = if yj > p as i64 / 2 { yj - p as i64 } else { yj };
            for &(i, s) in uses {
                multipliers[i] += BigInt::from(yj * s);
            }
        }
        let (_, total) = combine(forms, &multipliers);
        let c = Certificate::Modular {
            multipliers,
            modulus: BigInt::from(p),
            total,
        };
        if verify_forms(forms, &c) {
            return Some(c);
        }
    }
    None
}

/// Whether form `i` is `x ≥ a` and some other form is `−x ≥ −a`: together they fix `x = a`,
/// so a modular certificate may use the lower bound as that equality.
fn fixes_variable(forms: &[LinearForm], i: usize) -> bool {
    let f = &forms[i];
    f.relation == RowRelation::Ge
        && matches!(f.terms.as_slice(), [(1, _)])
        && forms.iter().any(|g| {
            g.relation == RowRelation::Ge
                && g.terms.as_slice() == [(-1, f.terms[0].1)]
                && g.constant == -f.constant
        })
}

/// One unknown of the modular system: the items it multiplies (with signs), its terms and its
/// constant.
type Column = (Vec<(usize, i64)>, Vec<(i64, VarId)>, i64);

/// Solve `A y = b` mod a prime `p` (any solution), or `None`.
#[allow(clippy::needless_range_loop)] // row operations read one row while writing another
fn solve_mod(mut a: Vec<Vec<u64>>, mut b: Vec<u64>, p: u64) -> Option<Vec<u64>> {
    let n = a.first().map_or(0, Vec::len);
    let mul = |x: u64, y: u64| ((x as u128 * y as u128) % p as u128) as u64;
    let inv = |x: u64| {
        // Fermat: x^(p−2) mod p.
        let (mut base, mut e, mut r) = (x % p, p - 2, 1u64);
        while e > 0 {
            if e & 1 == 1 {
                r = mul(r, base);
            }
            base = mul(base, base);
            e >>= 1;
        }
        r
    };
    let mut pivots = Vec::new();
    let mut row = 0;
    for col in 0..n {
        let Some(pr) = (row..a.len()).find(|&r| a[r][col] != 0) else {
            continue;
        };
        a.swap(row, pr);
        b.swap(row, pr);
        let iv = inv(a[row][col]);
        for x in a[row].iter_mut() {
            *x = mul(*x, iv);
        }
        b[row] = mul(b[row], iv);
        for r in 0..a.len() {
            if r != row && a[r][col] != 0 {
                let f = a[r][col];
                for c in 0..n {
                    a[r][c] = (a[r][c] + p - mul(f, a[row][c])) % p;
                }
                b[r] = (b[r] + p - mul(f, b[row])) % p;
            }
        }
        pivots.push(col);
        row += 1;
        if row == a.len() {
            break;
        }
    }
    if (row..a.len()).any(|r| b[r] != 0) {
        return None;
    }
    let mut y = vec![0u64; n];
    for (r, &col) in pivots.iter().enumerate() {
        y[col] = b[r];
    }
    Some(y)
}
