//! Source text and byte spans.
//!
//! In: a file's path and its UTF-8 text. Out: [`Source`], which every later stage borrows, and
//! [`Span`], the byte range that every AST node, model item and diagnostic label carries.
//! Line/column conversion lives here so that the terminal, JSON and LSP renderers agree.

use serde::Serialize;
use std::num::NonZeroU32;

/// A half-open byte range `start..end` into one [`Source`]'s text.
///
/// Stored as two `u32`s: every syntax node, model item and diagnostic label carries one, and a
/// 100,000-curve model holds about two million of them, so 8 bytes instead of 16 is a tenth of
/// `meshc check`'s peak memory. Files are at most [`MAX_FILE_BYTES`] (128 MiB) long, far below
/// `u32::MAX`; an offset past it (a text the language server was sent, which has no limit) is
/// clamped to `u32::MAX` (a start to `u32::MAX - 1`), where slicing finds nothing.
///
/// The start is kept as its bitwise complement, which is never zero: `Option<Span>` (seven of
/// them on every curve of the model) is 8 bytes, not 12. Equality, order (start, then end),
/// hashing, `Debug` and the serialized form are those of the plain `{ start, end }` pair.
///
/// [`MAX_FILE_BYTES`]: crate::limits::MAX_FILE_BYTES
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// `!start`.
    start_complement: NonZeroU32,
    end: u32,
}

/// A byte offset as a span stores it (clamped, see [`Span`]).
const fn offset(at: usize) -> u32 {
    if at > u32::MAX as usize {
        u32::MAX
    } else {
        at as u32
    }
}

/// A span's start as it stores it: clamped below `u32::MAX`, complemented.
const fn start_complement(at: usize) -> NonZeroU32 {
    let start = if at >= u32::MAX as usize {
        u32::MAX - 1
    } else {
        at as u32
    };
    match NonZeroU32::new(!start) {
        Some(c) => c,
        None => NonZeroU32::MAX,
    }
}

impl Span {
    pub const fn new(start: usize, end: usize) -> Self {
        Span {
            start_complement: start_complement(start),
            end: offset(end),
        }
    }

    const fn start_u32(self) -> u32 {
        !self.start_complement.get()
    }

    /// The first byte.
    pub const fn start(self) -> usize {
        self.start_u32() as usize
    }

    /// One past the last byte.
    pub const fn end(self) -> usize {
        self.end as usize
    }

    /// The same span with its start moved to `start`.
    pub fn with_start(self, start: usize) -> Span {
        Span {
            start_complement: start_complement(start),
            ..self
        }
    }

    /// The same span with its end moved to `end`.
    pub fn with_end(self, end: usize) -> Span {
        Span {
            end: offset(end),
            ..self
        }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span {
            start_complement: start_complement(self.start().min(other.start())),
            end: self.end.max(other.end),
        }
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start()..self.end()
    }

    pub fn is_empty(self) -> bool {
        self.start_u32() >= self.end
    }
}

impl Default for Span {
    fn default() -> Self {
        Span::new(0, 0)
    }
}

impl Ord for Span {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (self.start_u32(), self.end).cmp(&(other.start_u32(), other.end))
    }
}

impl PartialOrd for Span {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl std::hash::Hash for Span {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.start_u32().hash(state);
        self.end.hash(state);
    }
}

impl std::fmt::Debug for Span {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Span")
            .field("start", &self.start_u32())
            .field("end", &self.end)
            .finish()
    }
}

impl Serialize for Span {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("Span", 2)?;
        s.serialize_field("start", &self.start_u32())?;
        s.serialize_field("end", &self.end)?;
        s.end()
    }
}

/// One input file: where it came from (as the user named it) and its text.
#[derive(Debug, Clone)]
pub struct Source {
    /// The name shown in diagnostics: the path as given, or `<stdin>`.
    pub name: String,
    pub text: String,
    /// The byte offset of each line's first byte, as [`Span`] stores offsets (files are far
    /// below 4 GiB; see there).
    line_starts: Vec<u32>,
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
        // Counted first: one allocation of the final size (a million lines by doubling would
        // end with up to twice the slots).
        // memchr's vectorised search: the language server builds this index again on every
        // keystroke, and on an 11 MB file a byte-at-a-time scan was its largest cost.
        let newlines = || memchr::memchr_iter(b'\n', text.as_bytes());
        let mut line_starts = Vec::with_capacity(1 + newlines().count());
        line_starts.push(0);
        line_starts.extend(newlines().map(|i| offset(i + 1)));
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
        let line = match self.line_starts.binary_search(&self::offset(offset)) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let prefix = &self.text[self.line_starts[line] as usize..offset];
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
        let (start, end) = (span.start(), span.end());
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[end..].find('\n').map_or(text.len(), |i| end + i);
        if text[line_start..start].chars().all(blank) && text[end..line_end].chars().all(blank) {
            let end = if line_end < text.len() {
                line_end + 1
            } else {
                line_end
            };
            Span::new(line_start, end)
        } else {
            let before = text[line_start..start].trim_end_matches(blank).len();
            Span::new(line_start + before, end)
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
    fn a_span_is_its_start_and_end_and_an_optional_one_is_no_larger() {
        assert_eq!(std::mem::size_of::<Option<Span>>(), 8);
        let s = Span::new(3, 9);
        assert_eq!((s.start(), s.end()), (3, 9));
        assert_eq!(format!("{s:?}"), "Span { start: 3, end: 9 }");
        assert_eq!(serde_json::to_string(&s).unwrap(), r#"{"start":3,"end":9}"#);
        assert_eq!(Span::default(), Span::new(0, 0));
        // Ordered by start, then end, as the pair is.
        let mut v = [
            Span::new(4, 5),
            Span::new(0, 7),
            Span::new(4, 4),
            Span::new(1, 1),
        ];
        v.sort();
        let pairs: Vec<_> = v.iter().map(|s| (s.start(), s.end())).collect();
        assert_eq!(pairs, [(0, 7), (1, 1), (4, 4), (4, 5)]);
        assert_eq!(s.to(Span::new(1, 4)), Span::new(1, 9));
        assert_eq!(s.with_start(5), Span::new(5, 9));
        // Offsets past u32 are clamped where slicing finds nothing.
        let far = Span::new(usize::MAX, usize::MAX);
        assert_eq!(
            (far.start(), far.end()),
            (u32::MAX as usize - 1, u32::MAX as usize)
        );
        assert!(Span::new(5, 5).is_empty() && !s.is_empty());
    }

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
