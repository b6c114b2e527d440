//! What can be typed at the cursor: names of the right kind, and keywords.
//!
//! In: the text before the cursor and the document's name [`Index`]. Out: completion items.
//! The context is read from tokens, not from the syntax tree, because the statement being typed
//! does not parse yet: every statement starts with its keyword, so the last statement keyword
//! before the cursor says which statement it is, and the last item keyword inside an open
//! `{ ... }` which list.

use super::symbols::{Index, NameKind};
use crate::syntax::STATEMENT_KEYWORDS;
use lsp_types::{CompletionItem, CompletionItemKind};

const SCHEMES: &[&str] = &["map", "submap", "triangle", "pave", "auto"];
const ATTRIBUTES: &[&str] = &["soft", "hard", "size", "even", "min", "max"];
const SHAPES: &[&str] = &["arc", "circle", "via"];
const SHAPE_OPTIONS: &[&str] = &["ccw", "cw", "normal"];
const ITEMS: &[&str] = &["loop", "hole", "corners", "angle"];

/// Words and punctuation before the cursor, comments skipped.
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'#' {
            i = text[i..].find('\n').map_or(bytes.len(), |j| i + j);
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphanumeric() || c == b'_' || c == b'.' {
            let start = i;
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.')
            {
                i += 1;
            }
            out.push(&text[start..i]);
        } else if text[i..].starts_with("->") {
            out.push("->");
            i += 2;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push(&text[i..i + len]);
            i += len;
        }
    }
    out
}

enum Want {
    Names(NameKind),
    Keywords(&'static [&'static str]),
}

/// What fits at the end of `before` (the document up to the cursor).
fn wants(before: &str) -> Vec<Want> {
    // The word being typed is the prefix the client filters by, not context.
    let context = before.trim_end_matches(|c: char| c.is_ascii_alphanumeric() || c == '_');
    let line = &context[context.rfind('\n').map_or(0, |i| i + 1)..];
    let at_line_start = line.trim().is_empty();
    let toks = tokens(context);
    let start = toks
        .iter()
        .rposition(|t| STATEMENT_KEYWORDS.contains(t))
        .unwrap_or(toks.len());
    let st = &toks[start..];
    let mut out = Vec::new();
    let Some(&keyword) = st.first() else {
        out.push(Want::Keywords(STATEMENT_KEYWORDS));
        return out;
    };
    let open = st.iter().position(|t| *t == "{");
    let closed = st.contains(&"}");
    let last = st.last().copied().unwrap_or("");
    match (keyword, open) {
        ("default", _) => match st {
            [_] => out.push(Want::Keywords(&["size", "scheme"])),
            [_, "scheme"] => out.push(Want::Keywords(SCHEMES)),
            _ => {}
        },
        ("curve", _) => match st.len() {
            1 => {}
            2 => {
                out.push(Want::Names(NameKind::Vertex));
                out.push(Want::Keywords(ATTRIBUTES));
            }
            _ if last == "->" => out.push(Want::Names(NameKind::Vertex)),
            _ if st.get(st.len().wrapping_sub(2)) == Some(&"->") => {
                out.push(Want::Keywords(SHAPES));
                out.push(Want::Keywords(ATTRIBUTES));
            }
            _ if last == "arc" || last == "circle" => out.push(Want::Keywords(&["center"])),
            _ if last == ")" && st.iter().any(|t| *t == "arc" || *t == "circle") => {
                out.push(Want::Keywords(SHAPE_OPTIONS));
                out.push(Want::Keywords(ATTRIBUTES));
            }
            _ if st.contains(&"->") && !ATTRIBUTES.contains(&last) => {
                out.push(Want::Keywords(ATTRIBUTES))
            }
            _ => {}
        },
        ("surface", None) if st.len() == 2 => out.push(Want::Keywords(SCHEMES)),
        ("surface", Some(brace)) if !closed => {
            let item = st[brace..]
                .iter()
                .rev()
                .find(|t| ITEMS.contains(t))
                .copied();
            match item {
                Some("loop" | "hole") => out.push(Want::Names(NameKind::Curve)),
                Some("corners") => out.push(Want::Names(NameKind::Vertex)),
                Some("angle") if last == "angle" => out.push(Want::Names(NameKind::Vertex)),
                _ => {}
            }
            if at_line_start || item.is_none() {
                out.push(Want::Keywords(ITEMS));
            }
            return out;
        }
        ("volume", None) if st.len() == 2 => out.push(Want::Keywords(&["hexable"])),
        ("volume", Some(brace)) if !closed => {
            if st[brace..].contains(&"surfaces") {
                out.push(Want::Names(NameKind::Surface));
            } else {
                out.push(Want::Keywords(&["surfaces"]));
            }
            return out;
        }
        ("constrain", _) => {
            out.push(Want::Names(NameKind::Curve));
            if st.len() > 1 {
                out.push(Want::Keywords(&["even"]));
            }
        }
        _ => {}
    }
    if at_line_start {
        out.push(Want::Keywords(STATEMENT_KEYWORDS));
    }
    out
}

/// The completion items for a cursor after `before`.
pub fn complete(index: &Index, before: &str) -> Vec<CompletionItem> {
    let mut items = Vec::new();
    for want in wants(before) {
        match want {
            Want::Names(kind) => {
                for name in index.names(kind) {
                    items.push(CompletionItem {
                        label: name.to_string(),
                        kind: Some(match kind {
                            NameKind::Vertex => CompletionItemKind::CONSTANT,
                            NameKind::Curve => CompletionItemKind::FUNCTION,
                            NameKind::Surface => CompletionItemKind::STRUCT,
                            NameKind::Volume => CompletionItemKind::MODULE,
                        }),
                        detail: Some(kind.as_str().to_string()),
                        ..CompletionItem::default()
                    });
                }
            }
            Want::Keywords(words) => {
                for w in words {
                    if !items.iter().any(|i: &CompletionItem| i.label == *w) {
                        items.push(CompletionItem {
                            label: (*w).to_string(),
                            kind: Some(CompletionItemKind::KEYWORD),
                            ..CompletionItem::default()
                        });
                    }
                }
            }
        }
    }
    items
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Source;

    fn labels(before: &str) -> Vec<String> {
        let text = "vertex a (0, 0)\nvertex b (1, 0)\ncurve c1 a -> b\ncurve c2 b -> a\nsurface s pave { loop c1 c2 }\n";
        let (ast, _) = crate::syntax::parse_recovering(&Source::new("t", text));
        let index = Index::build(&ast.statements);
        complete(&index, &format!("{text}{before}"))
            .into_iter()
            .map(|i| i.label)
            .collect()
    }

    #[test]
    fn names_of_the_kind_the_place_wants() {
        assert_eq!(labels("surface t map {\n    loop c1 "), ["c1", "c2"]);
        assert_eq!(labels("surface t map { loop c1 c"), ["c1", "c2"]);
        assert_eq!(labels("surface t map { corners "), ["a", "b"]);
        assert_eq!(labels("curve d a -> "), ["a", "b"]);
        assert_eq!(labels("volume v { surfaces "), ["s"]);
        assert_eq!(labels("surface t "), SCHEMES);
        assert_eq!(labels("constrain c1 + "), ["c1", "c2", "even"]);
        assert_eq!(labels("surface t map {\n    "), ITEMS);
        assert_eq!(labels("cu"), STATEMENT_KEYWORDS);
        assert_eq!(labels("curve d a -> b # a comment -> \n  "), {
            let mut w: Vec<&str> = SHAPES.to_vec();
            w.extend(ATTRIBUTES);
            w.extend(STATEMENT_KEYWORDS);
            w
        });
    }
}
