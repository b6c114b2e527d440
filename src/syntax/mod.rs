//! Syntax: `.mesh` text to [`ast::Ast`].
//!
//! In: a [`Source`]. Out: the AST with byte spans, or diagnostics (E01xx) that say in words what
//! was expected. The grammar is `grammar/mesh.pest`; `docs/language.md` is its reference.

pub mod ast;
mod errors;
pub mod format;
mod parser;

use crate::diagnostic::Diagnostic;
use crate::source::Source;

pub use parser::{is_keyword, KEYWORDS, STATEMENT_KEYWORDS};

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
