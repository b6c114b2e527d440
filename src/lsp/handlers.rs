//! The language server's answers: pure functions of a [`Snapshot`] and the request's
//! parameters.
//!
//! In: a snapshot (the document's text, name index, diagnostics and whatever stages have run)
//! and LSP parameters. Out: LSP results. Nothing here reads or writes the connection, so each
//! handler is tested by calling it. Every byte span leaves through [`position::range`].

use super::position::{self, offset, range};
use super::snapshot::Snapshot;
use super::symbols::{NameKind, Occurrence};
use crate::diagnostic::{Diagnostic, Severity};
use crate::syntax::ast::Statement;
use lsp_types as lsp;
use std::collections::HashMap;

/// A meshc diagnostic as the protocol carries it: the primary label's range, the message with
/// the label, notes and help under it, secondary labels as related information.
pub fn diagnostic(s: &Snapshot, d: &Diagnostic) -> lsp::Diagnostic {
    let mut message = d.message.clone();
    if let Some(label) = &d.primary.message {
        message.push('\n');
        message.push_str(label);
    }
    for n in &d.notes {
        message.push_str("\nnote: ");
        message.push_str(n);
    }
    if let Some(h) = &d.help {
        message.push_str("\nhelp: ");
        message.push_str(h);
    }
    let related: Vec<lsp::DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .map(|l| lsp::DiagnosticRelatedInformation {
            location: lsp::Location::new(s.uri.clone(), range(&s.source, l.span)),
            message: l.message.clone().unwrap_or_default(),
        })
        .collect();
    lsp::Diagnostic {
        range: range(&s.source, d.primary.span),
        severity: Some(match d.severity {
            Severity::Error => lsp::DiagnosticSeverity::ERROR,
            Severity::Warning => lsp::DiagnosticSeverity::WARNING,
            Severity::Note => lsp::DiagnosticSeverity::INFORMATION,
        }),
        code: Some(lsp::NumberOrString::String(d.code.to_string())),
        source: Some("meshc".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..lsp::Diagnostic::default()
    }
}

/// `textDocument/publishDiagnostics` for the snapshot.
pub fn publish(s: &Snapshot) -> lsp::PublishDiagnosticsParams {
    lsp::PublishDiagnosticsParams {
        uri: s.uri.clone(),
        diagnostics: s.diagnostics.iter().map(|d| diagnostic(s, d)).collect(),
        version: Some(s.version),
    }
}

fn name_at(s: &Snapshot, p: lsp::Position) -> Option<&Occurrence> {
    s.index().at(offset(&s.source, p))
}

fn location(s: &Snapshot, o: &Occurrence) -> lsp::Location {
    lsp::Location::new(s.uri.clone(), range(&s.source, o.span))
}

pub fn hover(s: &Snapshot, p: &lsp::HoverParams) -> Option<lsp::Hover> {
    let at = name_at(s, p.text_document_position_params.position)?;
    let text = super::hover::describe(s, at)?;
    Some(lsp::Hover {
        contents: lsp::HoverContents::Markup(lsp::MarkupContent {
            kind: lsp::MarkupKind::Markdown,
            value: text,
        }),
        range: Some(range(&s.source, at.span)),
    })
}

pub fn definition(
    s: &Snapshot,
    p: &lsp::GotoDefinitionParams,
) -> Option<lsp::GotoDefinitionResponse> {
    let at = name_at(s, p.text_document_position_params.position)?;
    let decl = s.index().declaration(at.kind, &at.name)?;
    Some(lsp::GotoDefinitionResponse::Scalar(location(s, decl)))
}

pub fn references(s: &Snapshot, p: &lsp::ReferenceParams) -> Option<Vec<lsp::Location>> {
    let at = name_at(s, p.text_document_position.position)?;
    Some(
        s.index()
            .uses(at.kind, &at.name)
            .filter(|o| p.context.include_declaration || !o.declaration)
            .map(|o| location(s, o))
            .collect(),
    )
}

pub fn prepare_rename(
    s: &Snapshot,
    p: &lsp::TextDocumentPositionParams,
) -> Option<lsp::PrepareRenameResponse> {
    let at = name_at(s, p.position)?;
    Some(lsp::PrepareRenameResponse::Range(range(&s.source, at.span)))
}

/// Rename every use of a name; refused (with the reason) for a name that is not an
/// identifier, a keyword, or one that the same kind already uses.
pub fn rename(s: &Snapshot, p: &lsp::RenameParams) -> Result<Option<lsp::WorkspaceEdit>, String> {
    let Some(at) = name_at(s, p.text_document_position.position) else {
        return Ok(None);
    };
    let new = p.new_name.as_str();
    let mut chars = new.chars();
    let identifier = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !identifier {
        return Err(format!(
            "`{new}` is not a name: names are letters, digits and `_`, not starting with a digit"
        ));
    }
    if crate::syntax::is_keyword(new) {
        return Err(format!("`{new}` is a keyword and cannot be a name"));
    }
    if new != at.name && s.index().declaration(at.kind, new).is_some() {
        return Err(format!(
            "a {} named `{new}` exists already",
            at.kind.as_str()
        ));
    }
    let edits: Vec<lsp::TextEdit> = s
        .index()
        .uses(at.kind, &at.name)
        .map(|o| lsp::TextEdit::new(range(&s.source, o.span), new.to_string()))
        .collect();
    Ok(Some(lsp::WorkspaceEdit {
        changes: Some(HashMap::from([(s.uri.clone(), edits)])),
        ..lsp::WorkspaceEdit::default()
    }))
}

/// Each declaration, with its statement's range.
#[allow(deprecated)] // `DocumentSymbol::deprecated` must still be written
pub fn document_symbols(s: &Snapshot) -> Vec<lsp::DocumentSymbol> {
    let (ast, _) = crate::syntax::parse_recovering(&s.source);
    let text = |span| s.source.slice(span).to_string();
    ast.statements
        .iter()
        .filter_map(|st| {
            let (kind, name, detail, symbol) = match st {
                Statement::Vertex(v) => (
                    NameKind::Vertex,
                    &v.name,
                    text(v.position.span),
                    lsp::SymbolKind::CONSTANT,
                ),
                Statement::Curve(c) => (
                    NameKind::Curve,
                    &c.name,
                    c.ends.as_ref().map_or("no geometry".to_string(), |(a, b)| {
                        format!("{} -> {}", a.name, b.name)
                    }),
                    lsp::SymbolKind::FUNCTION,
                ),
                Statement::Surface(f) => (
                    NameKind::Surface,
                    &f.name,
                    f.scheme.map_or("default scheme".to_string(), |(sch, _)| {
                        sch.as_str().to_string()
                    }),
                    lsp::SymbolKind::STRUCT,
                ),
                Statement::Volume(v) => (
                    NameKind::Volume,
                    &v.name,
                    if v.hexable.is_some() { "hexable" } else { "" }.to_string(),
                    lsp::SymbolKind::MODULE,
                ),
                _ => return None,
            };
            let _ = kind;
            Some(lsp::DocumentSymbol {
                name: name.name.to_string(),
                detail: Some(detail),
                kind: symbol,
                tags: None,
                deprecated: None,
                range: range(&s.source, st.span()),
                selection_range: range(&s.source, name.span),
                children: None,
            })
        })
        .collect()
}

pub fn completion(s: &Snapshot, p: &lsp::CompletionParams) -> Vec<lsp::CompletionItem> {
    let at = offset(&s.source, p.text_document_position.position);
    super::completion::complete(s.index(), &s.source.text[..at])
}

/// Each curve's assigned count after its declaration, each surface's corners after its scheme.
pub fn inlay_hints(s: &Snapshot, p: &lsp::InlayHintParams) -> Vec<lsp::InlayHint> {
    let (Some(model), Some(corners)) = (&s.model, &s.corners) else {
        return Vec::new();
    };
    let wanted = position::span(&s.source, p.range);
    let inside = |at: usize| wanted.start() <= at && at <= wanted.end();
    let hint = |at: usize, label: String| lsp::InlayHint {
        position: position::position(&s.source, at),
        label: lsp::InlayHintLabel::String(label),
        kind: None,
        text_edits: None,
        tooltip: None,
        padding_left: Some(true),
        padding_right: None,
        data: None,
    };
    let mut hints = Vec::new();
    if let Some(a) = &s.assignment {
        for (i, c) in model.curves.iter().enumerate() {
            if !c.generated && inside(c.span.end()) {
                let n = a.intervals[i];
                let unit = if n == 1 { "interval" } else { "intervals" };
                hints.push(hint(c.span.end(), format!("{n} {unit}")));
            }
        }
    }
    let layouts = crate::solution::layout_of_surface(model, corners);
    for (surface, layout) in model.surfaces.iter().zip(layouts) {
        let Some(layout) = layout else { continue };
        // After the surface's own scheme keyword, or after its name.
        let at = surface
            .scheme_span
            .filter(|sp| surface.span.start() <= sp.start() && sp.end() <= surface.span.end())
            .unwrap_or(surface.name_span)
            .end();
        if !inside(at) {
            continue;
        }
        let chosen = if layout.auto.is_some() || surface.scheme != layout.scheme {
            format!("{}: ", layout.scheme.as_str())
        } else {
            String::new()
        };
        let label = match super::hover::corner_names(s, model, layout) {
            Some(names) if names.is_empty() => continue,
            Some(names) if matches!(layout.kind, crate::corners::LayoutKind::Submap { .. }) => {
                format!("{chosen}ends {}", names.join(" "))
            }
            Some(names) => format!("{chosen}corners {}", names.join(" ")),
            None if !chosen.is_empty() => layout.scheme.as_str().to_string(),
            None => continue,
        };
        hints.push(hint(at, label));
    }
    hints.sort_by_key(|h| (h.position.line, h.position.character));
    hints
}

/// The fixes of the diagnostics at the range, as quick fixes.
pub fn code_actions(s: &Snapshot, p: &lsp::CodeActionParams) -> Vec<lsp::CodeActionOrCommand> {
    let wanted = position::span(&s.source, p.range);
    let mut out = Vec::new();
    for d in &s.diagnostics {
        let span = d.primary.span;
        if span.start() > wanted.end() || wanted.start() > span.end() {
            continue;
        }
        for (k, fix) in d.fixes.iter().enumerate() {
            let edits: Vec<lsp::TextEdit> = fix
                .edits
                .iter()
                .map(|e| lsp::TextEdit::new(range(&s.source, e.span), e.replacement.clone()))
                .collect();
            out.push(lsp::CodeActionOrCommand::CodeAction(lsp::CodeAction {
                title: fix.description.clone(),
                kind: Some(lsp::CodeActionKind::QUICKFIX),
                diagnostics: Some(vec![diagnostic(s, d)]),
                edit: Some(lsp::WorkspaceEdit {
                    changes: Some(HashMap::from([(s.uri.clone(), edits)])),
                    ..lsp::WorkspaceEdit::default()
                }),
                is_preferred: Some(k == 0),
                ..lsp::CodeAction::default()
            }));
        }
    }
    out
}

/// The whole document in the canonical layout (`meshc fmt`): one edit, none when it is
/// formatted already, `None` when it does not parse.
pub fn formatting(s: &Snapshot) -> Option<Vec<lsp::TextEdit>> {
    let formatted = crate::syntax::format::format(&s.source).ok()?;
    if formatted == s.source.text {
        return Some(Vec::new());
    }
    let whole = crate::source::Span::new(0, s.source.text.len());
    Some(vec![lsp::TextEdit::new(range(&s.source, whole), formatted)])
}
