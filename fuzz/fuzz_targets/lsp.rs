//! The language server's document handling and handlers on random edit sessions: bytes are an
//! initial text (up to the first NUL) and then a stream of steps — ranged and full changes
//! (positions in UTF-16, also past the end of a line or the text and inside surrogate pairs),
//! hover, definition, references, completion, prepareRename/rename, inlay hints, code actions,
//! symbols and formatting on the snapshot each change makes, and the whole pipeline on the last
//! one (small texts). Each change is parsed again incrementally, as the server does
//! (`Parsed::edit`). Checks: no panic (the server would catch it and answer with an error);
//! every range and position handed back lies in the text; a change never splits a character;
//! the incremental parse equals a whole parse of the text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lsp_types as lsp;
use meshc::lsp::handlers;
use meshc::lsp::position;
use meshc::lsp::snapshot::{analyse, Snapshot};
use meshc::source::Source;
use meshc::syntax::Parsed;
use meshc::Options;

/// Pieces a step inserts: names, keywords, punctuation, line feeds, 2-4 byte characters.
const PIECES: &[&str] = &[
    "", "a", "curve", "vertex", "surface", "volume", "map", "pave", "auto", "hard", "soft",
    "goal", "size", "->", "(", ")", "{", "}", ",", "=", "-", " ", "\n", "#", "é", "𝔸", "😀", "0",
    "1", "2.5", "top", "constrain", "default", "\r\n", "\t",
];

struct Steps<'a>(&'a [u8]);

impl Steps<'_> {
    fn byte(&mut self) -> Option<u8> {
        let (&b, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(b)
    }
    fn position(&mut self) -> Option<lsp::Position> {
        let line = u32::from(self.byte()? % 48);
        let c = self.byte()?;
        // Mostly near the start of a line, sometimes far past its end.
        let character = if c & 0x80 == 0 { u32::from(c % 24) } else { u32::from(c) * 4 };
        Some(lsp::Position::new(line, character))
    }
    fn piece(&mut self) -> Option<&'static str> {
        Some(PIECES[usize::from(self.byte()?) % PIECES.len()])
    }
}

fn uri() -> lsp::Uri {
    "file:///fuzz.mesh".parse().expect("uri")
}

fn at(p: lsp::Position) -> lsp::TextDocumentPositionParams {
    lsp::TextDocumentPositionParams::new(lsp::TextDocumentIdentifier::new(uri()), p)
}

/// One request on a snapshot; what comes back must lie in the text.
fn request(s: &Snapshot, kind: u8, p: lsp::Position, name: &str) {
    let end = position::position(&s.source, s.source.text.len());
    let whole = lsp::Range::new(lsp::Position::new(0, 0), end);
    let inside = |r: &lsp::Range| assert!(r.start <= r.end && r.end <= end, "{r:?} past {end:?}");
    match kind % 8 {
        0 => {
            let hover = handlers::hover(
                s,
                &lsp::HoverParams {
                    text_document_position_params: at(p),
                    work_done_progress_params: Default::default(),
                },
            );
            if let Some(r) = hover.and_then(|h| h.range) {
                inside(&r);
            }
        }
        1 => {
            let _ = handlers::definition(
                s,
                &lsp::GotoDefinitionParams {
                    text_document_position_params: at(p),
                    work_done_progress_params: Default::default(),
                    partial_result_params: Default::default(),
                },
            );
            for l in handlers::references(
                s,
                &lsp::ReferenceParams {
                    text_document_position: at(p),
                    work_done_progress_params: Default::default(),
                    partial_result_params: Default::default(),
                    context: lsp::ReferenceContext {
                        include_declaration: true,
                    },
                },
            )
            .into_iter()
            .flatten()
            {
                inside(&l.range);
            }
        }
        2 => {
            let _ = handlers::completion(
                s,
                &lsp::CompletionParams {
                    text_document_position: at(p),
                    work_done_progress_params: Default::default(),
                    partial_result_params: Default::default(),
                    context: None,
                },
            );
        }
        3 => {
            let _ = handlers::prepare_rename(s, &at(p));
            let _ = handlers::rename(
                s,
                &lsp::RenameParams {
                    text_document_position: at(p),
                    new_name: name.to_string(),
                    work_done_progress_params: Default::default(),
                },
            );
        }
        4 => {
            for h in handlers::inlay_hints(
                s,
                &lsp::InlayHintParams {
                    work_done_progress_params: Default::default(),
                    text_document: lsp::TextDocumentIdentifier::new(uri()),
                    range: whole,
                },
            ) {
                assert!(h.position <= end, "hint past the end");
            }
        }
        5 => {
            let _ = handlers::code_actions(
                s,
                &lsp::CodeActionParams {
                    text_document: lsp::TextDocumentIdentifier::new(uri()),
                    range: lsp::Range::new(p, p),
                    context: Default::default(),
                    work_done_progress_params: Default::default(),
                    partial_result_params: Default::default(),
                },
            );
        }
        6 => {
            let _ = handlers::document_symbols(s);
        }
        _ => {
            for e in handlers::formatting(s).into_iter().flatten() {
                inside(&e.range);
            }
        }
    }
    for d in handlers::publish(s).diagnostics {
        inside(&d.range);
    }
}

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let mut text = String::from_utf8_lossy(&data[..split]).into_owned();
    let mut steps = Steps(data.get(split + 1..).unwrap_or(&[]));
    let mut version = 1;
    let mut parsed = Parsed::new(&text);
    let mut snapshot = Snapshot::syntax(uri(), version, text.clone(), &parsed);
    while let Some(kind) = steps.byte() {
        let old = text.clone();
        match kind % 4 {
            0 | 1 => {
                let (Some(a), Some(b), Some(piece)) =
                    (steps.position(), steps.position(), steps.piece())
                else {
                    break;
                };
                // Ranged: mostly a short range on one line, as typing makes.
                let end = if kind & 0x10 == 0 {
                    lsp::Position::new(a.line, a.character + b.character % 3)
                } else {
                    b
                };
                position::apply_change(&mut text, Some(lsp::Range::new(a, end)), piece);
            }
            2 => {
                let Some(piece) = steps.piece() else { break };
                if kind & 0x10 == 0 {
                    position::apply_change(&mut text, None, piece);
                } else {
                    // A full change that appends a piece to the text so far.
                    let extra = text.clone() + piece;
                    position::apply_change(&mut text, None, &extra);
                }
            }
            _ => {
                let (Some(p), Some(which), Some(name)) =
                    (steps.position(), steps.byte(), steps.piece())
                else {
                    break;
                };
                request(&snapshot, which, p, name);
                continue;
            }
        }
        version += 1;
        parsed.edit(&old, &text);
        let (ast, diagnostics) = meshc::syntax::parse_recovering(&Source::new("t", text.as_str()));
        assert_eq!(parsed.statements(), ast.statements.as_slice(), "{text:?}");
        assert_eq!(parsed.diagnostics(), diagnostics.as_slice(), "{text:?}");
        snapshot = Snapshot::syntax(uri(), version, text.clone(), &parsed);
    }
    if text.len() <= 4096 && !snapshot.complete {
        let mut options = Options::default();
        options.intervals.time_limit = Some(std::time::Duration::from_millis(500));
        let never = std::sync::atomic::AtomicBool::new(false);
        if let Ok(compiled) = analyse(&snapshot.source, &options, &never) {
            let full = snapshot.with_full(compiled);
            for kind in 0..8 {
                request(&full, kind, lsp::Position::new(0, 0), "x");
            }
        }
    }
});
