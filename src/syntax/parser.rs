//! pest binding and lowering to the AST (placeholder until the syntax stage lands).
use super::ast::Ast;
use crate::diagnostic::Diagnostic;
use crate::source::Source;

pub fn parse(_source: &Source) -> Result<Ast, Vec<Diagnostic>> {
    Ok(Ast { statements: vec![] })
}
