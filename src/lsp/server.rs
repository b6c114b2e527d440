//! The stdio loop: receive, keep documents, run analyses, send.
//!
//! In: messages from the editor (through lsp-server's reader thread) and finished analyses
//! (from one analysis thread per document at a time). Out: responses and notifications. A
//! change is applied to the document's text and to its syntax ([`Parsed::edit`]: only the
//! statements the edit touches are parsed again), which replaces the document's snapshot at
//! once ([`Snapshot::syntax`]); its syntax errors are published right away (and so is their
//! clearing). Without syntax errors, the whole pipeline runs on a thread, cancelled between
//! stages when the text changes again; its result is kept only if the document has not changed
//! since (otherwise the newest version is analysed next). That thread, and the threads the
//! pipeline starts from it, run at a lower priority than the main loop, make the full snapshot
//! and its published diagnostics themselves, and old snapshots are freed on a thread too: the
//! main loop's work for a keystroke never waits behind a whole check. Hover, inlay hints and code actions
//! wait for that result, up to the time budget and a second; a change answers waiting requests
//! from the version they were asked about.

use super::handlers;
use super::snapshot::{analyse, Snapshot, Unfinished};
use crate::codes::ExitCode;
use crate::syntax::Parsed;
use crate::{Compiled, Options};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types as lsp;
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What the server is started with.
#[derive(Debug, Clone)]
pub struct Config {
    /// Options of the pipeline; `intervals.time_limit` bounds each analysis.
    pub options: Options,
    /// How long a request that needs the whole pipeline may wait for it.
    pub budget: Duration,
}

/// Run the server on standard input and output until the editor says `exit`. Returns the
/// process exit code: 0 after `shutdown` then `exit`, 1 for `exit` without `shutdown` (as the
/// protocol asks), 2 if the connection failed.
pub fn run(config: Config) -> ExitCode {
    let (connection, io_threads) = Connection::stdio();
    let code = match serve(&connection, &config) {
        Ok(true) => ExitCode::Success,
        // The client broke the protocol: an error in meshc's input.
        Ok(false) => ExitCode::Input,
        Err(e) => {
            eprintln!("meshc lsp: {e}");
            ExitCode::Usage
        }
    };
    drop(connection);
    if let Err(e) = io_threads.join() {
        eprintln!("meshc lsp: {e}");
    }
    code
}

pub fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Options(
            lsp::TextDocumentSyncOptions {
                open_close: Some(true),
                // Ranged changes: a keystroke in a large file sends one character, not the file.
                change: Some(lsp::TextDocumentSyncKind::INCREMENTAL),
                save: Some(lsp::TextDocumentSyncSaveOptions::Supported(true)),
                ..lsp::TextDocumentSyncOptions::default()
            },
        )),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        references_provider: Some(lsp::OneOf::Left(true)),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        rename_provider: Some(lsp::OneOf::Right(lsp::RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: lsp::WorkDoneProgressOptions::default(),
        })),
        completion_provider: Some(lsp::CompletionOptions::default()),
        inlay_hint_provider: Some(lsp::OneOf::Left(true)),
        code_action_provider: Some(lsp::CodeActionProviderCapability::Options(
            lsp::CodeActionOptions {
                code_action_kinds: Some(vec![lsp::CodeActionKind::QUICKFIX]),
                ..lsp::CodeActionOptions::default()
            },
        )),
        document_formatting_provider: Some(lsp::OneOf::Left(true)),
        ..lsp::ServerCapabilities::default()
    }
}

enum Event {
    Message(Message),
    Analysed {
        uri: String,
        /// The snapshot that was analysed (the result is kept only if it is still current).
        snapshot: Arc<Snapshot>,
        result: Result<Analysis, Unfinished>,
    },
    Disconnected,
}

/// What an analysis thread hands back: the snapshot with the whole pipeline's result and its
/// diagnostics as they are published, both made on that thread (an 11 MB text is copied, and
/// every diagnostic's range computed) so that the main loop only swaps and sends.
struct Analysis {
    full: Arc<Snapshot>,
    published: lsp::PublishDiagnosticsParams,
}

struct Document {
    snapshot: Arc<Snapshot>,
    /// The syntax of the snapshot's text, edited along with it.
    syntax: Parsed,
    /// The cancel flag of the analysis thread running for this document (of this or an older
    /// version), if one is.
    running: Option<Arc<AtomicBool>>,
    /// Requests waiting for the whole pipeline, with the time they stop waiting.
    waiting: Vec<(Request, Instant)>,
    /// The diagnostics last published are syntax errors (a change that removes them
    /// publishes at once).
    shows_syntax_errors: bool,
    /// When the analysis of the current text is to start (if it has not).
    analyse_at: Option<Instant>,
}

/// How long after a change the whole check of a document starts, if no other change came.
const SETTLE: Duration = Duration::from_millis(150);

struct Server<'c> {
    connection: &'c Connection,
    config: &'c Config,
    documents: HashMap<String, Document>,
    events: mpsc::Sender<Event>,
    shutdown: bool,
}

/// Initialize, then handle events until `exit`; true if `shutdown` came first.
fn serve(connection: &Connection, config: &Config) -> Result<bool, String> {
    let caps = serde_json::to_value(capabilities()).map_err(|e| e.to_string())?;
    connection.initialize(caps).map_err(|e| e.to_string())?;
    let (events, inbox) = mpsc::channel();
    // lsp-server's receiver and the analysis threads feed one queue.
    let forward = events.clone();
    let receiver = connection.receiver.clone();
    std::thread::spawn(move || {
        for message in receiver {
            if forward.send(Event::Message(message)).is_err() {
                return;
            }
        }
        let _ = forward.send(Event::Disconnected);
    });
    let mut server = Server {
        connection,
        config,
        documents: HashMap::new(),
        events,
        shutdown: false,
    };
    loop {
        let next_deadline = server
            .documents
            .values()
            .flat_map(|d| {
                // An analysis due while one is running starts when that one ends.
                let start = d.analyse_at.filter(|_| d.running.is_none());
                d.waiting.iter().map(|(_, t)| *t).chain(start)
            })
            .min();
        let event = match next_deadline {
            Some(t) => match inbox.recv_timeout(t.saturating_duration_since(Instant::now())) {
                Ok(e) => e,
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    server.answer_overdue();
                    server.start_due_analyses();
                    continue;
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => return Ok(server.shutdown),
            },
            None => match inbox.recv() {
                Ok(e) => e,
                Err(_) => return Ok(server.shutdown),
            },
        };
        match event {
            Event::Message(Message::Request(req)) => server.request(req),
            Event::Message(Message::Notification(n)) => {
                if n.method == lsp::notification::Exit::METHOD {
                    return Ok(server.shutdown);
                }
                server.notification(n);
            }
            Event::Message(Message::Response(_)) => {}
            Event::Analysed {
                uri,
                snapshot,
                result,
            } => server.analysed(&uri, &snapshot, result),
            Event::Disconnected => return Ok(server.shutdown),
        }
    }
}

/// Requests answered only once the whole pipeline has run (or the budget is spent).
fn needs_analysis(method: &str) -> bool {
    method == lsp::request::HoverRequest::METHOD
        || method == lsp::request::InlayHintRequest::METHOD
        || method == lsp::request::CodeActionRequest::METHOD
}

/// The document a request is about.
fn request_uri(req: &Request) -> Option<String> {
    let p = &req.params;
    p.pointer("/textDocument/uri")
        .and_then(|u| u.as_str())
        .map(str::to_string)
}

impl Server<'_> {
    fn send(&self, message: Message) {
        // The writer only fails when the editor has gone; the loop ends on the next read.
        let _ = self.connection.sender.send(message);
    }

    fn request(&mut self, req: Request) {
        if req.method == lsp::request::Shutdown::METHOD {
            self.shutdown = true;
            self.send(Response::new_ok(req.id, ()).into());
            return;
        }
        let Some(uri) = request_uri(&req) else {
            let message = format!("meshc lsp does not handle `{}`", req.method);
            self.send(Response::new_err(req.id, ErrorCode::MethodNotFound as i32, message).into());
            return;
        };
        let Some(doc) = self.documents.get_mut(&uri) else {
            let message = format!("`{uri}` is not open");
            self.send(Response::new_err(req.id, ErrorCode::InvalidParams as i32, message).into());
            return;
        };
        if needs_analysis(&req.method) && !doc.snapshot.complete {
            let deadline = Instant::now() + self.config.budget + Duration::from_secs(1);
            doc.waiting.push((req, deadline));
            return;
        }
        doc.snapshot.names_from(&doc.syntax);
        let snapshot = Arc::clone(&doc.snapshot);
        self.send(answer(&snapshot, req).into());
    }

    fn notification(&mut self, n: Notification) {
        use lsp::notification::*;
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    self.update(d.uri, d.version, d.text);
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params)
                {
                    // Each change in order: one without a range is the whole text (what the
                    // advertised full synchronisation sends); one with a range edits the text
                    // so far, its positions clamped as everywhere ([`position::apply_change`]).
                    let key = p.text_document.uri.as_str();
                    let mut text = self
                        .documents
                        .get(key)
                        .map(|d| d.snapshot.source.text.clone())
                        .unwrap_or_default();
                    for change in p.content_changes {
                        super::position::apply_change(&mut text, change.range, &change.text);
                    }
                    self.update(p.text_document.uri, p.text_document.version, text);
                }
            }
            DidSaveTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp::DidSaveTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    let current = self.documents.get(&key).map(|d| Arc::clone(&d.snapshot));
                    let text = p
                        .text
                        .or_else(|| current.as_ref().map(|s| s.source.text.clone()));
                    if let (Some(text), Some(s)) = (text, current) {
                        self.update(p.text_document.uri, s.version, text);
                    }
                }
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) {
                    let key = p.text_document.uri.as_str().to_string();
                    if let Some(doc) = self.documents.remove(&key) {
                        if let Some(cancel) = &doc.running {
                            cancel.store(true, Ordering::Relaxed);
                        }
                        if !doc.waiting.is_empty() {
                            doc.snapshot.names_from(&doc.syntax);
                        }
                        for (req, _) in doc.waiting {
                            self.send(answer(&doc.snapshot, req).into());
                        }
                    }
                    let clear =
                        lsp::PublishDiagnosticsParams::new(p.text_document.uri, Vec::new(), None);
                    self.send(
                        lsp_server::Notification::new(
                            PublishDiagnostics::METHOD.to_string(),
                            clear,
                        )
                        .into(),
                    );
                }
            }
            _ => {}
        }
    }

    /// A new text for a document: its syntax (parsed again where it changed), a snapshot,
    /// its syntax errors published, the analysis of the last text cancelled and this one's
    /// started.
    fn update(&mut self, uri: lsp::Uri, version: i32, text: String) {
        let key = uri.as_str().to_string();
        if let Some(doc) = self.documents.get(&key) {
            if doc.snapshot.version == version && doc.snapshot.source.text == text {
                // A save of the text as it is: what is known, again; an analysis under way
                // goes on and is kept.
                let snapshot = Arc::clone(&doc.snapshot);
                self.publish(&snapshot);
                return;
            }
        }
        let mut previous = self.documents.remove(&key);
        if let Some(doc) = previous.as_ref().filter(|d| !d.waiting.is_empty()) {
            // Its waiting requests are answered from the old text, with its names.
            doc.snapshot.names_from(&doc.syntax);
        }
        let mut syntax = previous.as_mut().map(|d| std::mem::take(&mut d.syntax));
        let old_text = previous.as_ref().map(|d| d.snapshot.source.text.as_str());
        let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let parsed = match (syntax.take(), old_text) {
                (Some(mut parsed), Some(old)) => {
                    parsed.edit(old, &text);
                    parsed
                }
                _ => Parsed::new(&text),
            };
            let snapshot = Snapshot::without_names(uri.clone(), version, text, &parsed);
            (parsed, snapshot)
        }));
        let Ok((syntax, snapshot)) = built else {
            eprintln!("meshc lsp: analysing {key} failed (a bug in meshc)");
            // The old text stays, with no syntax kept: the next change parses it whole.
            if let Some(doc) = previous {
                self.documents.insert(key, doc);
            }
            return;
        };
        let opened = previous.is_none();
        let has_syntax_errors = !snapshot.diagnostics.is_empty();
        let (mut running, mut showed) = (None, true);
        if let Some(doc) = previous {
            if let Some(cancel) = &doc.running {
                cancel.store(true, Ordering::Relaxed);
            }
            running = doc.running;
            showed = doc.shows_syntax_errors;
            // Requests asked about the old text are answered from it.
            for (req, _) in doc.waiting {
                self.send(answer(&doc.snapshot, req).into());
            }
            // The old text's snapshot may be the last holder of a whole check's result.
            drop_elsewhere(doc.snapshot);
        }
        // Syntax errors at once, and their clearing; other diagnostics stay until the
        // analysis of the new text replaces them. The names wait for a request that needs them.
        if has_syntax_errors || showed {
            self.publish(&snapshot);
        }
        // A change waits a moment before the whole check starts: a typist's next keystroke
        // comes sooner, and a check started now would only be cancelled.
        let analyse_at = Instant::now() + if opened { Duration::ZERO } else { SETTLE };
        self.documents.insert(
            key.clone(),
            Document {
                snapshot: Arc::new(snapshot),
                syntax,
                running,
                waiting: Vec::new(),
                shows_syntax_errors: has_syntax_errors,
                analyse_at: Some(analyse_at),
            },
        );
        self.start_due_analyses();
    }

    fn publish(&self, snapshot: &Snapshot) {
        let params = handlers::publish(snapshot);
        self.send(
            Notification::new(
                lsp::notification::PublishDiagnostics::METHOD.to_string(),
                params,
            )
            .into(),
        );
    }

    /// Start the analyses whose time has come.
    fn start_due_analyses(&mut self) {
        let now = Instant::now();
        let due: Vec<String> = self
            .documents
            .iter()
            .filter(|(_, d)| d.analyse_at.is_some_and(|t| t <= now))
            .map(|(k, _)| k.clone())
            .collect();
        for key in due {
            self.start_analysis(&key);
        }
    }

    /// Start the whole pipeline on the document's current text once its time has come, unless
    /// it has run already or a thread is still busy with an older text (cancelled: its end
    /// starts the next one).
    fn start_analysis(&mut self, key: &str) {
        let Some(doc) = self.documents.get_mut(key) else {
            return;
        };
        if doc.snapshot.complete {
            doc.analyse_at = None;
        }
        let due = doc.analyse_at.is_some_and(|t| t <= Instant::now());
        if doc.running.is_some() || !due {
            return;
        }
        doc.analyse_at = None;
        let cancel = Arc::new(AtomicBool::new(false));
        doc.running = Some(Arc::clone(&cancel));
        let snapshot = Arc::clone(&doc.snapshot);
        let options = self.config.options.clone();
        let events = self.events.clone();
        let uri = key.to_string();
        std::thread::spawn(move || {
            // This thread and every thread the pipeline starts from it (the parser's, the
            // interval stage's) yield the cores to the main loop: a keystroke's syntax
            // diagnostics must not wait behind the whole check of the text before it.
            lower_priority();
            let result = analyse(&snapshot.source, &options, &cancel).and_then(|compiled| {
                if cancel.load(Ordering::Relaxed) {
                    // Stale already: dropped here, not on the main loop.
                    return Err(Unfinished::Cancelled);
                }
                Ok(full_analysis(&snapshot, compiled))
            });
            let _ = events.send(Event::Analysed {
                uri,
                snapshot,
                result,
            });
        });
    }

    fn analysed(
        &mut self,
        key: &str,
        analysed: &Arc<Snapshot>,
        result: Result<Analysis, Unfinished>,
    ) {
        let Some(doc) = self.documents.get_mut(key) else {
            drop_elsewhere(result);
            return;
        };
        doc.running = None;
        if !Arc::ptr_eq(&doc.snapshot, analysed) || doc.snapshot.complete {
            // The editor has moved on: this result is stale; analyse the newest text.
            drop_elsewhere(result);
            self.start_analysis(key);
            return;
        }
        let Analysis { full, published } = match result {
            Ok(analysis) => analysis,
            Err(Unfinished::Cancelled) => {
                // Only a stale run is cancelled; should a current one ever be, run it again.
                doc.analyse_at = Some(Instant::now());
                self.start_analysis(key);
                return;
            }
            Err(Unfinished::Failed) => {
                eprintln!("meshc lsp: the pipeline failed on {key} (a bug in meshc)");
                // Nothing more will come for this version: keep what parsing found.
                let compiled = Compiled {
                    diagnostics: doc.snapshot.diagnostics.clone(),
                    ..Compiled::default()
                };
                full_analysis(&doc.snapshot, compiled)
            }
        };
        if !doc.waiting.is_empty() {
            full.names_from(&doc.syntax);
        }
        let replaced = std::mem::replace(&mut doc.snapshot, Arc::clone(&full));
        doc.shows_syntax_errors = false;
        let waiting = std::mem::take(&mut doc.waiting);
        self.send(
            Notification::new(
                lsp::notification::PublishDiagnostics::METHOD.to_string(),
                published,
            )
            .into(),
        );
        for (req, _) in waiting {
            self.send(answer(&full, req).into());
        }
        drop_elsewhere(replaced);
    }

    /// Answer requests that have waited out the budget with what is known.
    fn answer_overdue(&mut self) {
        let now = Instant::now();
        let mut due = Vec::new();
        for doc in self.documents.values_mut() {
            let (late, keep): (Vec<_>, Vec<_>) = std::mem::take(&mut doc.waiting)
                .into_iter()
                .partition(|(_, t)| *t <= now);
            doc.waiting = keep;
            if !late.is_empty() {
                doc.snapshot.names_from(&doc.syntax);
            }
            due.extend(
                late.into_iter()
                    .map(|(r, _)| (Arc::clone(&doc.snapshot), r)),
            );
        }
        for (snapshot, req) in due {
            self.send(answer(&snapshot, req).into());
        }
    }
}

/// The snapshot `analysed` with the pipeline's result, and its diagnostics as published.
fn full_analysis(analysed: &Snapshot, compiled: Compiled) -> Analysis {
    let full = Arc::new(analysed.with_full(compiled));
    let published = handlers::publish(&full);
    Analysis { full, published }
}

/// Lower the calling thread's scheduling priority (nice 10; threads it starts inherit it), so
/// that the main loop, at the normal priority, gets a core whenever it has work. On Linux the
/// nice value is a thread's own (`setpriority(PRIO_PROCESS, 0, ..)` sets the caller's);
/// elsewhere nothing is done.
fn lower_priority() {
    #[cfg(target_os = "linux")]
    {
        extern "C" {
            fn setpriority(
                which: std::os::raw::c_int,
                who: u32,
                prio: std::os::raw::c_int,
            ) -> std::os::raw::c_int;
        }
        const PRIO_PROCESS: std::os::raw::c_int = 0;
        // SAFETY: `setpriority` only changes the calling thread's nice value; a failure (it
        // cannot fail for raising one's own nice value) leaves it as it was.
        unsafe {
            setpriority(PRIO_PROCESS, 0, 10);
        }
    }
}

/// Drop `value` on a thread of its own (at the analyses' priority): an old snapshot of a large
/// file holds its model, corners and assignment, hundreds of thousands of allocations whose
/// freeing would hold up the next keystroke's answer.
fn drop_elsewhere<T: Send + 'static>(value: T) {
    let spawned = std::thread::Builder::new().spawn(move || {
        lower_priority();
        drop(value);
    });
    // Without a thread (the system is out of them), the value has been dropped here.
    if let Err(e) = spawned {
        eprintln!("meshc lsp: {e}");
    }
}

/// Run a request's handler on a snapshot (a panic becomes an error response).
fn answer(s: &Snapshot, req: Request) -> Response {
    let id = req.id.clone();
    let method = req.method.clone();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(s, req))) {
        Ok(response) => response,
        Err(_) => Response::new_err(
            id,
            ErrorCode::InternalError as i32,
            format!("meshc lsp failed on `{method}` (a bug in meshc)"),
        ),
    }
}

fn ok<T: serde::Serialize>(id: RequestId, value: T) -> Response {
    Response::new_ok(id, value)
}

fn dispatch(s: &Snapshot, req: Request) -> Response {
    use lsp::request::*;
    fn params<R: lsp::request::Request>(
        req: lsp_server::Request,
    ) -> Result<(RequestId, R::Params), Response> {
        let id = req.id.clone();
        req.extract::<R::Params>(R::METHOD)
            .map_err(|e| Response::new_err(id, ErrorCode::InvalidParams as i32, format!("{e:?}")))
    }
    let result = match req.method.as_str() {
        HoverRequest::METHOD => {
            params::<HoverRequest>(req).map(|(id, p)| ok(id, handlers::hover(s, &p)))
        }
        GotoDefinition::METHOD => {
            params::<GotoDefinition>(req).map(|(id, p)| ok(id, handlers::definition(s, &p)))
        }
        References::METHOD => {
            params::<References>(req).map(|(id, p)| ok(id, handlers::references(s, &p)))
        }
        PrepareRenameRequest::METHOD => params::<PrepareRenameRequest>(req)
            .map(|(id, p)| ok(id, handlers::prepare_rename(s, &p))),
        Rename::METHOD => params::<Rename>(req).map(|(id, p)| match handlers::rename(s, &p) {
            Ok(edit) => ok(id, edit),
            Err(why) => Response::new_err(id, ErrorCode::RequestFailed as i32, why),
        }),
        DocumentSymbolRequest::METHOD => params::<DocumentSymbolRequest>(req).map(|(id, _)| {
            ok(
                id,
                lsp::DocumentSymbolResponse::Nested(handlers::document_symbols(s)),
            )
        }),
        Completion::METHOD => {
            params::<Completion>(req).map(|(id, p)| ok(id, handlers::completion(s, &p)))
        }
        InlayHintRequest::METHOD => {
            params::<InlayHintRequest>(req).map(|(id, p)| ok(id, handlers::inlay_hints(s, &p)))
        }
        CodeActionRequest::METHOD => {
            params::<CodeActionRequest>(req).map(|(id, p)| ok(id, handlers::code_actions(s, &p)))
        }
        Formatting::METHOD => {
            params::<Formatting>(req).map(|(id, _)| ok(id, handlers::formatting(s)))
        }
        _ => Err(Response::new_err(
            req.id,
            ErrorCode::MethodNotFound as i32,
            format!("meshc lsp does not handle `{}`", req.method),
        )),
    };
    result.unwrap_or_else(|e| e)
}
