//! One version of one open document and everything meshc found out about it.
//!
//! In: a document's URI, version, text and its syntax ([`Parsed`], kept up to date edit by edit
//! by the server). Out: a [`Snapshot`]: the source, the name index (from the statements that
//! parse, so a half-typed file still has names), and diagnostics. It is built in two steps:
//! [`Snapshot::syntax`] takes the syntax diagnostics (fast, done as each change arrives);
//! [`analyse`] runs the whole pipeline (resolve, corners and intervals, bounded by the interval
//! time limit and cancelled when the text changes) on another thread, and
//! [`Snapshot::with_full`] takes its result. Handlers only read snapshots.

use super::symbols::Index;
use crate::corners::Corners;
use crate::diagnostic::{self, Diagnostic};
use crate::intervals::Assignment;
use crate::model::Model;
use crate::source::Source;
use crate::syntax::Parsed;
use crate::{compile_unless, Compiled, Options, Stage};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

#[derive(Debug)]
pub struct Snapshot {
    pub uri: lsp_types::Uri,
    pub version: i32,
    pub source: Source,
    /// The names, built when a request first needs them ([`index`](Self::index)): a keystroke
    /// in a large file is not slowed down by it.
    pub names: OnceLock<Index>,
    /// Sorted; the syntax errors, or the whole pipeline's once [`complete`](Self::complete).
    pub diagnostics: Vec<Diagnostic>,
    pub model: Option<Model>,
    pub corners: Option<Corners>,
    pub assignment: Option<Assignment>,
    /// True when nothing more will be computed for this version: the whole pipeline ran, or
    /// parsing failed (later stages never run on errors).
    pub complete: bool,
}

impl Snapshot {
    /// The syntax of `text` (`parsed`, a parse of exactly this text): its statements' names and
    /// its syntax errors. With no syntax error, the rest comes from [`analyse`].
    pub fn syntax(uri: lsp_types::Uri, version: i32, text: String, parsed: &Parsed) -> Snapshot {
        let snapshot = Snapshot::without_names(uri, version, text, parsed);
        snapshot.names_from(parsed);
        snapshot
    }

    /// [`syntax`](Self::syntax) without the names: [`names_from`](Self::names_from) the same
    /// parse adds them.
    pub fn without_names(
        uri: lsp_types::Uri,
        version: i32,
        text: String,
        parsed: &Parsed,
    ) -> Snapshot {
        let source = Source::new(uri.as_str(), text);
        let mut diagnostics = parsed.diagnostics().to_vec();
        diagnostic::sort(&mut diagnostics);
        let complete = !diagnostics.is_empty();
        Snapshot {
            uri,
            version,
            source,
            names: OnceLock::new(),
            diagnostics,
            model: None,
            corners: None,
            assignment: None,
            complete,
        }
    }

    /// [`syntax`](Self::syntax) of a text parsed whole here.
    pub fn quick(uri: lsp_types::Uri, version: i32, text: String) -> Snapshot {
        let parsed = Parsed::new(&text);
        Snapshot::syntax(uri, version, text, &parsed)
    }

    /// The names of the text, from `parsed` (a parse of exactly this text) if they are not
    /// there yet.
    pub fn names_from(&self, parsed: &Parsed) {
        self.names.get_or_init(|| Index::build(parsed.statements()));
    }

    /// Every name in the text (none until [`names_from`](Self::names_from) has run).
    pub fn index(&self) -> &Index {
        static NONE: Index = Index {
            occurrences: Vec::new(),
        };
        self.names.get().unwrap_or(&NONE)
    }

    /// This snapshot with the whole pipeline's result for the same text.
    pub fn with_full(&self, compiled: Compiled) -> Snapshot {
        Snapshot {
            uri: self.uri.clone(),
            version: self.version,
            source: self.source.clone(),
            names: self.names.clone(),
            diagnostics: compiled.diagnostics,
            model: compiled.model.or_else(|| self.model.clone()),
            corners: compiled.corners,
            assignment: compiled.assignment,
            complete: true,
        }
    }
}

/// Why [`analyse`] has no result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unfinished {
    /// `cancel` was set: the text has changed since.
    Cancelled,
    /// The pipeline panicked (a bug; the message has gone to stderr, the client's log).
    Failed,
}

/// The whole pipeline on a copy of the text, as `meshc check` runs it, stopped between stages
/// once `cancel` is set.
pub fn analyse(
    source: &Source,
    options: &Options,
    cancel: &AtomicBool,
) -> Result<Compiled, Unfinished> {
    let cancelled = || cancel.load(Ordering::Relaxed);
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        compile_unless(source, options, Stage::Intervals, &cancelled)
    }))
    .map_err(|_| Unfinished::Failed)?
    .ok_or(Unfinished::Cancelled)
}
