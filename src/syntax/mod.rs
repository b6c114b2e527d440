//! Syntax: `.mesh` text to [`ast::Ast`].
//!
//! In: a [`Source`]. Out: the AST with byte spans, or diagnostics (E01xx) that say in words what
//! was expected. The grammar is `grammar/mesh.pest`.

pub mod ast;
mod parser;

use crate::diagnostic::Diagnostic;
use crate::source::Source;

/// Parse a whole file. On failure, every syntax error found is returned.
pub fn parse(source: &Source) -> Result<ast::Ast, Vec<Diagnostic>> {
    parser::parse(source)
}
