//! The free-format MPS export (`meshc solve --emit mps`).
//!
//! In: a [`Formulation`]. Out: the text of a free MPS file: `*` comment lines (the header, and
//! one per row and column saying what it is), `NAME`, `ROWS` (the objective row `N obj` first),
//! `COLUMNS` with integer columns between `MARKER` lines, `RHS`, `BOUNDS` and `ENDATA`. Every
//! column's bounds are written explicitly (`LO`/`UP`, `FX`, `FR`, `MI`, `PL`), since readers
//! disagree on the default bounds of integer columns.

use super::formulation::{Formulation, Num, Sense, OBJECTIVE};
use std::fmt::Write;

/// Render the MPS file.
pub fn render(f: &Formulation) -> String {
    let mut out = String::new();
    for line in &f.header {
        let _ = writeln!(out, "* {line}");
    }
    out.push_str("NAME meshc\n");
    out.push_str("ROWS\n");
    let _ = writeln!(out, " N {OBJECTIVE}");
    for r in &f.rows {
        let _ = writeln!(out, "* {}", r.comment);
        let kind = match r.sense {
            Sense::Eq => "E",
            Sense::Le => "L",
            Sense::Ge => "G",
        };
        let _ = writeln!(out, " {kind} {}", r.name);
    }
    // Column-major entries: the objective first, then the rows in order.
    let mut entries: Vec<Vec<(&str, Num)>> = vec![Vec::new(); f.columns.len()];
    for &(c, col) in &f.objective {
        entries[col].push((OBJECTIVE, c));
    }
    for r in &f.rows {
        for &(c, col) in &r.terms {
            entries[col].push((r.name.as_str(), c));
        }
    }
    out.push_str("COLUMNS\n");
    let mut in_integers = false;
    let mut marker = 0;
    for (col, column) in f.columns.iter().enumerate() {
        if column.integer != in_integers {
            let which = if column.integer { "INTORG" } else { "INTEND" };
            let _ = writeln!(out, "    M{marker} 'MARKER' '{which}'");
            marker += 1;
            in_integers = column.integer;
        }
        let _ = writeln!(out, "* {}", column.comment);
        if entries[col].is_empty() {
            // A column in no row still has to be declared.
            let _ = writeln!(out, "    {} {OBJECTIVE} 0", column.name);
        }
        for (row, c) in &entries[col] {
            let _ = writeln!(out, "    {} {row} {c}", column.name);
        }
    }
    if in_integers {
        let _ = writeln!(out, "    M{marker} 'MARKER' 'INTEND'");
    }
    out.push_str("RHS\n");
    for r in &f.rows {
        let zero = matches!(r.rhs, Num::Int(0)) || matches!(r.rhs, Num::Real(v) if v == 0.0);
        if !zero {
            let _ = writeln!(out, "    RHS {} {}", r.name, r.rhs);
        }
    }
    out.push_str("BOUNDS\n");
    for c in &f.columns {
        match (c.lower, c.upper) {
            (Some(lo), Some(hi)) if lo == hi => {
                let _ = writeln!(out, " FX BND {} {lo}", c.name);
            }
            (None, None) => {
                let _ = writeln!(out, " FR BND {}", c.name);
            }
            (lo, hi) => {
                match lo {
                    Some(lo) => {
                        let _ = writeln!(out, " LO BND {} {lo}", c.name);
                    }
                    None => {
                        let _ = writeln!(out, " MI BND {}", c.name);
                    }
                }
                match hi {
                    Some(hi) => {
                        let _ = writeln!(out, " UP BND {} {hi}", c.name);
                    }
                    None => {
                        let _ = writeln!(out, " PL BND {}", c.name);
                    }
                }
            }
        }
    }
    out.push_str("ENDATA\n");
    out
}
