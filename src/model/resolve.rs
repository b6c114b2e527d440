//! Name resolution, topology and loop building (placeholder until the model stage lands).
use super::Model;
use crate::diagnostic::Diagnostic;
use crate::source::Source;
use crate::syntax::ast::Ast;

pub fn resolve(_ast: &Ast, _source: &Source) -> (Option<Model>, Vec<Diagnostic>) {
    (None, vec![])
}
