//! The CPLEX LP export (`meshc solve --emit lp`).
//!
//! In: a [`Formulation`]. Out: the text of an LP file: `\` comment lines (the header, then one
//! before each row and bound saying why it exists), `Minimize`, `Subject To`, `Bounds`,
//! `General` and `End`. Bounds are written in full (`-inf <= x <= 5`, `x free`), since a lone
//! `x <= 5` would leave readers a lower bound of 0; numbers never use exponent notation; long
//! expressions are wrapped well below the readers' line limits.

use super::formulation::{Formulation, Num};
use std::fmt::Write;

/// Wrap expressions before a line grows past this many bytes.
const WRAP: usize = 100;

/// `+ 3 x`, `- y`, `2.5 z` (the first term has no leading `+`).
fn push_term(out: &mut String, line_start: &mut usize, first: bool, coefficient: Num, name: &str) {
    let mut term = String::new();
    let magnitude = coefficient.abs();
    if coefficient.is_negative() {
        term.push_str(if first { "-" } else { " - " });
    } else if !first {
        term.push_str(" + ");
    }
    if !magnitude.is_one() {
        let _ = write!(term, "{magnitude} ");
    }
    term.push_str(name);
    if out.len() - *line_start + term.len() > WRAP {
        out.push_str("\n   ");
        *line_start = out.len() - 3;
    }
    out.push_str(&term);
}

fn expression(out: &mut String, terms: &[(Num, usize)], f: &Formulation) {
    let mut line_start = out.rfind('\n').map_or(0, |i| i + 1);
    if terms.is_empty() {
        // A row without variables still needs one; max_dev is always there.
        let _ = write!(out, "0 {}", super::formulation::MAX_DEVIATION);
        return;
    }
    for (k, &(c, col)) in terms.iter().enumerate() {
        push_term(out, &mut line_start, k == 0, c, &f.columns[col].name);
    }
}

/// Render the LP file.
pub fn render(f: &Formulation) -> String {
    let mut out = String::new();
    for line in &f.header {
        let _ = writeln!(out, "\\ {line}");
    }
    out.push_str("Minimize\n");
    let _ = write!(out, " {}: ", super::formulation::OBJECTIVE);
    // Columns that appear nowhere else get a zero cost, so every reader creates them.
    let mut used = vec![false; f.columns.len()];
    for r in &f.rows {
        for &(_, c) in &r.terms {
            used[c] = true;
        }
    }
    let mut objective = f.objective.clone();
    for &(_, c) in &f.objective {
        used[c] = true;
    }
    objective.extend(
        (0..f.columns.len())
            .filter(|&c| !used[c])
            .map(|c| (Num::Int(0), c)),
    );
    expression(&mut out, &objective, f);
    out.push_str("\nSubject To\n");
    for r in &f.rows {
        let _ = writeln!(out, "\\ {}", r.comment);
        let _ = write!(out, " {}: ", r.name);
        expression(&mut out, &r.terms, f);
        let _ = writeln!(out, " {} {}", r.sense.lp(), r.rhs);
    }
    out.push_str("Bounds\n");
    for c in &f.columns {
        let _ = writeln!(out, "\\ {}", c.comment);
        let line = match (c.lower, c.upper) {
            (Some(lo), Some(hi)) if lo == hi => format!(" {} = {lo}", c.name),
            (Some(lo), Some(hi)) => format!(" {lo} <= {} <= {hi}", c.name),
            (Some(lo), None) => format!(" {} >= {lo}", c.name),
            (None, Some(hi)) => format!(" -inf <= {} <= {hi}", c.name),
            (None, None) => format!(" {} free", c.name),
        };
        out.push_str(&line);
        out.push('\n');
    }
    let integers: Vec<&str> = f
        .columns
        .iter()
        .filter(|c| c.integer)
        .map(|c| c.name.as_str())
        .collect();
    if !integers.is_empty() {
        out.push_str("General\n");
        let mut line = String::new();
        for name in integers {
            if !line.is_empty() && line.len() + name.len() + 1 > WRAP {
                let _ = writeln!(out, "{line}");
                line.clear();
            }
            line.push(' ');
            line.push_str(name);
        }
        let _ = writeln!(out, "{line}");
    }
    out.push_str("End\n");
    out
}
