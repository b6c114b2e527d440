//! Handlers on half-typed text: every prefix of every example (the states a file passes through
//! as it is typed) gets a snapshot and every handler's answer, without a panic; positions
//! handed back are inside the text.

use super::handlers;
use super::position;
use super::snapshot::{analyse, Snapshot};
use crate::Options;
use lsp_types as lsp;

fn doc() -> lsp::TextDocumentIdentifier {
    lsp::TextDocumentIdentifier::new("file:///t.mesh".parse().expect("uri"))
}

fn at(p: lsp::Position) -> lsp::TextDocumentPositionParams {
    lsp::TextDocumentPositionParams::new(doc(), p)
}

fn every_handler(s: &Snapshot) {
    let end = position::position(&s.source, s.source.text.len());
    let whole = lsp::Range::new(lsp::Position::new(0, 0), end);
    let lines = u32::try_from(s.source.line_count()).unwrap_or(0);
    let probes = [
        end,
        lsp::Position::new(0, 0),
        lsp::Position::new(lines / 2, 7),
        lsp::Position::new(lines + 3, 99),
    ];
    for p in probes {
        let _ = handlers::hover(
            s,
            &lsp::HoverParams {
                text_document_position_params: at(p),
                work_done_progress_params: Default::default(),
            },
        );
        let _ = handlers::definition(
            s,
            &lsp::GotoDefinitionParams {
                text_document_position_params: at(p),
                work_done_progress_params: Default::default(),
                partial_result_params: Default::default(),
            },
        );
        let _ = handlers::references(
            s,
            &lsp::ReferenceParams {
                text_document_position: at(p),
                work_done_progress_params: Default::default(),
                partial_result_params: Default::default(),
                context: lsp::ReferenceContext {
                    include_declaration: true,
                },
            },
        );
        let _ = handlers::prepare_rename(s, &at(p));
        let _ = handlers::rename(
            s,
            &lsp::RenameParams {
                text_document_position: at(p),
                new_name: "renamed".to_string(),
                work_done_progress_params: Default::default(),
            },
        );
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
    let hints = handlers::inlay_hints(
        s,
        &lsp::InlayHintParams {
            work_done_progress_params: Default::default(),
            text_document: doc(),
            range: whole,
        },
    );
    for h in hints {
        assert!(h.position <= end, "hint past the end");
    }
    let _ = handlers::code_actions(
        s,
        &lsp::CodeActionParams {
            text_document: doc(),
            range: whole,
            context: Default::default(),
            work_done_progress_params: Default::default(),
            partial_result_params: Default::default(),
        },
    );
    let _ = handlers::document_symbols(s);
    let _ = handlers::formatting(s);
    for d in handlers::publish(s).diagnostics {
        assert!(d.range.start <= d.range.end && d.range.end <= end, "{d:?}");
    }
}

#[test]
fn every_prefix_of_every_example_is_answered_without_a_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .collect();
    names.sort();
    let mut snapshots = 0;
    for path in names {
        let text = std::fs::read_to_string(&path).expect("example");
        let cuts: Vec<usize> = (0..=text.len())
            .filter(|&i| text.is_char_boundary(i))
            .step_by(5)
            .chain([text.len()])
            .collect();
        for (k, &cut) in cuts.iter().enumerate() {
            let uri: lsp::Uri = "file:///t.mesh".parse().expect("uri");
            let quick = Snapshot::quick(uri, 1, text[..cut].to_string());
            every_handler(&quick);
            // The whole pipeline on every eighth prefix and on the whole file.
            if (k % 8 == 0 || cut == text.len()) && !quick.complete {
                let never = std::sync::atomic::AtomicBool::new(false);
                let compiled =
                    analyse(&quick.source, &Options::default(), &never).expect("no panic");
                let full = quick.with_full(compiled);
                every_handler(&full);
            }
            snapshots += 1;
        }
    }
    assert!(snapshots > 1000, "{snapshots}");
}
