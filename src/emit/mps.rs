//! The free-format MPS export (`meshc solve --emit mps`).
//!
//! In: a [`Formulation`]. Out: the text of a free MPS file, written to any `io::Write` as it is
//! produced (a large model's file is never held in memory whole): `*` comment lines (the header, and
//! one per row and column saying what it is), `NAME`, `ROWS` (the objective row `N obj` first),
//! `COLUMNS` with integer columns between `MARKER` lines, `RHS`, `BOUNDS` and `ENDATA`. Every
//! column's bounds are written explicitly (`LO`/`UP`, `FX`, `FR`, `MI`, `PL`), since readers
//! disagree on the default bounds of integer columns.

use super::formulation::{Formulation, Num, Sense, OBJECTIVE};
use std::io::{self, Write};

/// The MPS file as text (for tests and small models; the CLI streams with [`write`]).
pub fn render(f: &Formulation) -> String {
    let mut out = Vec::new();
    write(f, &mut out).expect("writing to memory cannot fail");
    String::from_utf8(out).expect("the MPS file is ASCII and UTF-8")
}

/// Write the MPS file to `out`.
pub fn write(f: &Formulation, out: &mut dyn Write) -> io::Result<()> {
    for line in &f.header {
        writeln!(out, "* {line}")?;
    }
    out.write_all(b"NAME meshc\n")?;
    out.write_all(b"ROWS\n")?;
    writeln!(out, " N {OBJECTIVE}")?;
    for r in &f.rows {
        writeln!(out, "* {}", f.comment(&r.comment))?;
        let kind = match r.sense {
            Sense::Eq => "E",
            Sense::Le => "L",
            Sense::Ge => "G",
        };
        writeln!(out, " {kind} {}", r.name)?;
    }
    // Column-major entries, the objective first, then the rows in order: one flat list
    // grouped by column (`entries[starts[col]..starts[col + 1]]`), not a list per column. An
    // entry is where the term is, (row, term), 8 bytes (the objective's row is `u32::MAX`).
    const OBJECTIVE_ROW: u32 = u32::MAX;
    let cells = || {
        let objective = f
            .objective
            .iter()
            .enumerate()
            .map(|(k, &(_, col))| (col, OBJECTIVE_ROW, k as u32));
        let rows = f.rows.iter().enumerate().flat_map(|(r, row)| {
            row.terms
                .iter()
                .enumerate()
                .map(move |(k, &(_, col))| (col, r as u32, k as u32))
        });
        objective.chain(rows)
    };
    let mut starts = vec![0usize; f.columns.len() + 1];
    for (col, _, _) in cells() {
        starts[col + 1] += 1;
    }
    for col in 0..f.columns.len() {
        starts[col + 1] += starts[col];
    }
    let mut filled = starts.clone();
    let mut entries: Vec<(u32, u32)> = vec![(0, 0); starts[f.columns.len()]];
    for (col, row, k) in cells() {
        entries[filled[col]] = (row, k);
        filled[col] += 1;
    }
    drop(filled);
    let entry = |(row, k): (u32, u32)| -> (&str, Num) {
        if row == OBJECTIVE_ROW {
            (OBJECTIVE, f.objective[k as usize].0)
        } else {
            let row = &f.rows[row as usize];
            (row.name.as_str(), row.terms[k as usize].0)
        }
    };
    out.write_all(b"COLUMNS\n")?;
    let mut in_integers = false;
    let mut marker = 0;
    for (col, column) in f.columns.iter().enumerate() {
        if column.integer != in_integers {
            let which = if column.integer { "INTORG" } else { "INTEND" };
            writeln!(out, "    M{marker} 'MARKER' '{which}'")?;
            marker += 1;
            in_integers = column.integer;
        }
        writeln!(out, "* {}", f.comment(&column.comment))?;
        let column_entries = &entries[starts[col]..starts[col + 1]];
        if column_entries.is_empty() {
            // A column in no row still has to be declared.
            writeln!(out, "    {} {OBJECTIVE} 0", column.name)?;
        }
        for &at in column_entries {
            let (row, c) = entry(at);
            writeln!(out, "    {} {row} {c}", column.name)?;
        }
    }
    if in_integers {
        writeln!(out, "    M{marker} 'MARKER' 'INTEND'")?;
    }
    out.write_all(b"RHS\n")?;
    for r in &f.rows {
        let zero = matches!(r.rhs, Num::Int(0)) || matches!(r.rhs, Num::Real(v) if v == 0.0);
        if !zero {
            writeln!(out, "    RHS {} {}", r.name, r.rhs)?;
        }
    }
    out.write_all(b"BOUNDS\n")?;
    for c in &f.columns {
        match (c.lower, c.upper) {
            (Some(lo), Some(hi)) if lo == hi => {
                writeln!(out, " FX BND {} {lo}", c.name)?;
            }
            (None, None) => {
                writeln!(out, " FR BND {}", c.name)?;
            }
            (lo, hi) => {
                match lo {
                    Some(lo) => {
                        writeln!(out, " LO BND {} {lo}", c.name)?;
                    }
                    None => {
                        writeln!(out, " MI BND {}", c.name)?;
                    }
                }
                match hi {
                    Some(hi) => {
                        writeln!(out, " UP BND {} {hi}", c.name)?;
                    }
                    None => {
                        writeln!(out, " PL BND {}", c.name)?;
                    }
                }
            }
        }
    }
    out.write_all(b"ENDATA\n")
}
