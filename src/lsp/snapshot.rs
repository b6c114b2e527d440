//! One version of one open document and everything meshc found out about it.
//!
//! In: a document's URI, version and text. Out: a [`Snapshot`]: the source, the name index (from
//! the statements that parse, so a half-typed file still has names), and diagnostics. It is
//! built in two steps: [`Snapshot::quick`] parses and resolves (fast, done as each change
//! arrives); [`analyse`] runs the whole pipeline (corners and intervals, bounded by the interval
//! time limit) on another thread, and [`Snapshot::with_full`] takes its result. Handlers only
//! read snapshots.

use super::symbols::Index;
use crate::corners::Corners;
use crate::diagnostic::{self, Diagnostic};
use crate::intervals::Assignment;
use crate::model::Model;
use crate::source::Source;
use crate::{compile, Compiled, Options, Stage};

#[derive(Debug)]
pub struct Snapshot {
    pub uri: lsp_types::Uri,
    pub version: i32,
    pub source: Source,
    pub index: Index,
    /// Sorted; from parse and resolve, or from the whole pipeline once [`complete`](Self::complete).
    pub diagnostics: Vec<Diagnostic>,
    pub model: Option<Model>,
    pub corners: Option<Corners>,
    pub assignment: Option<Assignment>,
    /// True when nothing more will be computed for this version: the whole pipeline ran, or
    /// parse or resolve failed (later stages never run on errors).
    pub complete: bool,
}

impl Snapshot {
    /// Parse (keeping the statements that parse) and, if there is no syntax error, resolve.
    pub fn quick(uri: lsp_types::Uri, version: i32, text: String) -> Snapshot {
        let source = Source::new(uri.as_str(), text);
        let (ast, syntax_errors) = crate::syntax::parse_recovering(&source);
        let index = Index::build(&ast);
        let (model, mut diagnostics) = if syntax_errors.is_empty() {
            crate::model::resolve(&ast, &source)
        } else {
            (None, syntax_errors)
        };
        diagnostic::sort(&mut diagnostics);
        let complete = model.is_none() || diagnostics.iter().any(Diagnostic::is_error);
        Snapshot {
            uri,
            version,
            source,
            index,
            diagnostics,
            model,
            corners: None,
            assignment: None,
            complete,
        }
    }

    /// This snapshot with the whole pipeline's result for the same text.
    pub fn with_full(&self, compiled: Compiled) -> Snapshot {
        Snapshot {
            uri: self.uri.clone(),
            version: self.version,
            source: self.source.clone(),
            index: self.index.clone(),
            diagnostics: compiled.diagnostics,
            model: compiled.model.or_else(|| self.model.clone()),
            corners: compiled.corners,
            assignment: compiled.assignment,
            complete: true,
        }
    }
}

/// The whole pipeline on a copy of the text, as `meshc check` runs it (`None` if it panicked;
/// the panic message has gone to stderr, the client's log).
pub fn analyse(source: &Source, options: &Options) -> Option<Compiled> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        compile(source, options, Stage::Intervals)
    }))
    .ok()
}
