//! Source text and byte spans.
//!
//! In: a file's path and its UTF-8 text. Out: [`Source`], which every later stage borrows, and
//! [`Span`], the byte range that every AST node, model item and diagnostic label carries.
//! Line/column conversion lives here so that the terminal, JSON and LSP renderers agree.

use serde::Serialize;

/// A half-open byte range `start..end` into one [`Source`]'s text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub const fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start..self.end
    }

    pub fn is_empty(self) -> bool {
        self.start >= self.end
    }
}

/// One input file: where it came from (as the user named it) and its text.
#[derive(Debug, Clone)]
pub struct Source {
    /// The name shown in diagnostics: the path as given, or `<stdin>`.
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
}

/// A 1-based line and column; `column` counts Unicode scalar values, `column_utf16` UTF-16 units
/// (what the LSP wants).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct LineCol {
    pub line: usize,
    pub column: usize,
    #[serde(skip)]
    pub column_utf16: usize,
}

impl Source {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// The text a span covers (empty if the span is out of range or splits a character).
    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.range()).unwrap_or("")
    }

    /// Line and column of a byte offset (clamped to the text, snapped back to a char boundary).
    pub fn line_col(&self, offset: usize) -> LineCol {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let prefix = &self.text[self.line_starts[line]..offset];
        LineCol {
            line: line + 1,
            column: prefix.chars().count() + 1,
            column_utf16: prefix.encode_utf16().count() + 1,
        }
    }

    /// What deleting `span` should remove: its whole line, indentation and line break included,
    /// when only blanks share the line with it; otherwise the span with the blanks before it.
    pub fn line_removal(&self, span: Span) -> Span {
        let text = self.text.as_str();
        if text.get(span.range()).is_none() {
            return span;
        }
        let blank = |c: char| c == ' ' || c == '\t' || c == '\r';
        let line_start = text[..span.start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[span.end..]
            .find('\n')
            .map_or(text.len(), |i| span.end + i);
        if text[line_start..span.start].chars().all(blank)
            && text[span.end..line_end].chars().all(blank)
        {
            let end = if line_end < text.len() {
                line_end + 1
            } else {
                line_end
            };
            Span::new(line_start, end)
        } else {
            let before = text[line_start..span.start].trim_end_matches(blank).len();
            Span::new(line_start + before, span.end)
        }
    }

    /// Number of lines (a trailing newline does not start a new line).
    pub fn line_count(&self) -> usize {
        if self.text.ends_with('\n') {
            self.line_starts.len() - 1
        } else {
            self.line_starts.len()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one_and_handles_multibyte() {
        let s = Source::new("t", "ab\nçd\n");
        assert_eq!(
            s.line_col(0),
            LineCol {
                line: 1,
                column: 1,
                column_utf16: 1
            }
        );
        assert_eq!(s.line_col(3).line, 2);
        // `d` is after a two-byte `ç`
        assert_eq!(s.line_col(5).column, 2);
        assert_eq!(s.line_col(4).column, 1, "inside a char snaps back");
        assert_eq!(s.line_col(100).line, 3);
        assert_eq!(s.line_count(), 2);
    }

    #[test]
    fn line_removal_takes_a_line_of_its_own_whole() {
        let s = Source::new("t", "a {\n    corners a b\n}\nx y\n");
        let corners = Span::new(8, 19);
        assert_eq!(s.slice(corners), "corners a b");
        assert_eq!(s.slice(s.line_removal(corners)), "    corners a b\n");
        let y = Span::new(24, 25);
        assert_eq!(s.line_removal(y), Span::new(23, 25), "`x` shares the line");
    }
}
