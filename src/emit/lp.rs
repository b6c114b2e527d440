//! The CPLEX LP export (`meshc solve --emit lp`).
//!
//! In: a [`Formulation`]. Out: the text of an LP file, written to any `io::Write` as it is
//! produced (a large model's file is never held in memory whole): `\` comment lines (the header,
//! then one before each row and bound saying why it exists), `Minimize`, `Subject To`, `Bounds`,
//! `General` and `End`. Bounds are written in full (`-inf <= x <= 5`, `x free`), since a lone
//! `x <= 5` would leave readers a lower bound of 0; numbers never use exponent notation; long
//! expressions are wrapped well below the readers' line limits.

use super::formulation::{Formulation, Num};
use std::io::{self, Write};

/// Wrap expressions before a line grows past this many bytes.
const WRAP: usize = 100;

/// An expression's output and the length of the line it is on so far.
struct Line<'w> {
    out: &'w mut dyn Write,
    column: usize,
}

impl Line<'_> {
    /// `+ 3 x`, `- y`, `2.5 z` (the first term has no leading `+`), on a new line if this one
    /// would grow past [`WRAP`].
    fn term(&mut self, first: bool, coefficient: Num, name: &str) -> io::Result<()> {
        let sign = if coefficient.is_negative() {
            if first {
                "-"
            } else {
                " - "
            }
        } else if first {
            ""
        } else {
            " + "
        };
        let magnitude = coefficient.abs();
        let factor = if magnitude.is_one() {
            String::new()
        } else {
            format!("{magnitude} ")
        };
        let length = sign.len() + factor.len() + name.len();
        if self.column + length > WRAP {
            self.out.write_all(b"\n   ")?;
            self.column = 3;
        }
        write!(self.out, "{sign}{factor}{name}")?;
        self.column += length;
        Ok(())
    }
}

/// ` label: terms` (no line feed).
fn expression(
    out: &mut dyn Write,
    label: &str,
    terms: impl ExactSizeIterator<Item = (Num, usize)>,
    f: &Formulation,
) -> io::Result<()> {
    write!(out, " {label}: ")?;
    if terms.len() == 0 {
        // A row without variables still needs one; max_dev is always there.
        return write!(out, "0 {}", super::formulation::MAX_DEVIATION);
    }
    let mut line = Line {
        out,
        column: label.len() + 3,
    };
    for (k, (c, col)) in terms.enumerate() {
        line.term(k == 0, c, &f.columns[col].name)?;
    }
    Ok(())
}

/// The LP file as text (for tests and small models; the CLI streams with [`write`]).
pub fn render(f: &Formulation) -> String {
    let mut out = Vec::new();
    write(f, &mut out).expect("writing to memory cannot fail");
    String::from_utf8(out).expect("the LP file is ASCII and UTF-8")
}

/// Write the LP file to `out`.
pub fn write(f: &Formulation, out: &mut dyn Write) -> io::Result<()> {
    for line in &f.header {
        writeln!(out, "\\ {line}")?;
    }
    out.write_all(b"Minimize\n")?;
    // Columns that appear nowhere else get a zero cost, so every reader creates them.
    let mut used = vec![false; f.columns.len()];
    for r in &f.rows {
        for &(_, c) in &r.terms {
            used[c] = true;
        }
    }
    for &(_, c) in &f.objective {
        used[c] = true;
    }
    let unused: Vec<usize> = (0..f.columns.len()).filter(|&c| !used[c]).collect();
    let objective = f
        .objective
        .iter()
        .copied()
        .chain(unused.iter().map(|&c| (Num::Int(0), c)));
    let objective: Vec<(Num, usize)> = objective.collect();
    expression(
        out,
        super::formulation::OBJECTIVE,
        objective.iter().copied(),
        f,
    )?;
    out.write_all(b"\nSubject To\n")?;
    for r in &f.rows {
        writeln!(out, "\\ {}", f.comment(&r.comment))?;
        expression(out, &r.name, r.terms.iter().copied(), f)?;
        writeln!(out, " {} {}", r.sense.lp(), r.rhs)?;
    }
    out.write_all(b"Bounds\n")?;
    for c in &f.columns {
        writeln!(out, "\\ {}", f.comment(&c.comment))?;
        match (c.lower, c.upper) {
            (Some(lo), Some(hi)) if lo == hi => writeln!(out, " {} = {lo}", c.name),
            (Some(lo), Some(hi)) => writeln!(out, " {lo} <= {} <= {hi}", c.name),
            (Some(lo), None) => writeln!(out, " {} >= {lo}", c.name),
            (None, Some(hi)) => writeln!(out, " -inf <= {} <= {hi}", c.name),
            (None, None) => writeln!(out, " {} free", c.name),
        }?;
    }
    let mut integers = f.columns.iter().filter(|c| c.integer).peekable();
    if integers.peek().is_some() {
        out.write_all(b"General\n")?;
        let mut column = 0;
        for c in integers {
            let name = c.name.as_str();
            if column > 0 && column + name.len() + 1 > WRAP {
                out.write_all(b"\n")?;
                column = 0;
            }
            write!(out, " {name}")?;
            column += name.len() + 1;
        }
        out.write_all(b"\n")?;
    }
    out.write_all(b"End\n")
}
