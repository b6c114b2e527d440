//! Syntax: `.mesh` text to [`ast::Ast`].
//!
//! In: a [`Source`]. Out: the AST with byte spans, or diagnostics (E01xx) that say in words what
//! was expected. The grammar is `grammar/mesh.pest`; `docs/language.md` is its reference.
//!
//! | file | what |
//! |---|---|
//! | `grammar.rs` | the pest parser, its `Rule`s, the one keyword list (checked against the grammar) |
//! | `scan.rs` | text scanning both recovery and lowering need: trivia, lines, statement starts |
//! | `errors.rs` | syntax errors in words: what each rule means to a user, recovery points |
//! | `parser.rs` | chunking (in parallel for large files), recovery, lowering to the AST |
//! | `incremental.rs` | parsing again after an edit: only the statements it can change |
//! | `ast.rs` | the syntax tree with byte spans |
//! | `format.rs` | `meshc fmt`: the canonical layout |
//!
//! Each file imports only those above it in this order: grammar, scan, errors, parser,
//! incremental.

pub mod ast;
mod errors;
pub mod format;
mod grammar;
mod incremental;
mod parser;
mod scan;

use crate::diagnostic::Diagnostic;
use crate::source::Source;

pub use grammar::{is_keyword, KEYWORDS, STATEMENT_KEYWORDS};
pub use incremental::{Parsed, Reparsed};

/// Parse a whole file. On failure, every syntax error found is returned (the parser
/// resynchronises at the next statement after each one).
pub fn parse(source: &Source) -> Result<ast::Ast, Vec<Diagnostic>> {
    parser::parse(source)
}

/// Parse a whole file, keeping every statement that parsed next to every syntax error (for
/// tools that work on half-typed files, such as the language server).
pub fn parse_recovering(source: &Source) -> (ast::Ast, Vec<Diagnostic>) {
    parser::parse_recovering(source)
}
