//! Byte offsets to LSP positions and back.
//!
//! In: a [`Source`] and byte [`Span`]s (what every stage produces), or LSP [`Position`]s from the
//! client. Out: LSP positions and ranges, whose columns count UTF-16 code units (the protocol's
//! default encoding), and byte offsets. [`range`] is the one conversion every diagnostic, hint
//! and edit goes through; it uses [`Source::line_col`], the same line index as the terminal and
//! JSON renderers.

use crate::source::{Source, Span};
use lsp_types::{Position, Range};

/// The LSP position of a byte offset (clamped to the text, snapped back to a character).
pub fn position(source: &Source, offset: usize) -> Position {
    let at = source.line_col(offset);
    Position::new(
        u32::try_from(at.line - 1).unwrap_or(u32::MAX),
        u32::try_from(at.column_utf16 - 1).unwrap_or(u32::MAX),
    )
}

/// The LSP range of a byte span.
pub fn range(source: &Source, span: Span) -> Range {
    Range::new(position(source, span.start), position(source, span.end))
}

/// The byte offset of an LSP position. A line past the end is the end of the text; a column
/// past the end of its line is the end of the line; a column inside a surrogate pair is the
/// start of its character.
pub fn offset(source: &Source, position: Position) -> usize {
    let text = source.text.as_str();
    let mut line_start = 0;
    for _ in 0..position.line {
        match text[line_start..].find('\n') {
            Some(i) => line_start += i + 1,
            None => return text.len(),
        }
    }
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |i| line_start + i);
    let mut units = 0u32;
    for (i, c) in text[line_start..line_end].char_indices() {
        let width = u32::try_from(c.len_utf16()).unwrap_or(2);
        if units + width > position.character {
            return line_start + i;
        }
        units += width;
    }
    line_end
}

/// A byte span of an LSP range (start and end each through [`offset`]).
pub fn span(source: &Source, range: Range) -> Span {
    let start = offset(source, range.start);
    Span::new(start, offset(source, range.end).max(start))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units_after_non_ascii_comments() {
        // `é` is 2 bytes and 1 UTF-16 unit; `𝔸` is 4 bytes and 2 units.
        let s = Source::new("t", "# é𝔸\ncurve rigth a -> b # 𝔸\nx");
        let line = "# é𝔸\n".len();
        assert_eq!(position(&s, line + 6), Position::new(1, 6));
        let after = s.text.find("b #").unwrap() + 4; // the `𝔸` on line 2
        assert_eq!(position(&s, after), Position::new(1, 21));
        assert_eq!(position(&s, after + 4), Position::new(1, 23));
        assert_eq!(offset(&s, Position::new(1, 23)), after + 4);
        assert_eq!(
            offset(&s, Position::new(1, 22)),
            after,
            "inside a pair: its start"
        );
        assert_eq!(offset(&s, Position::new(0, 3)), "# é".len());
        assert_eq!(offset(&s, Position::new(0, 99)), "# é𝔸".len());
        assert_eq!(offset(&s, Position::new(9, 0)), s.text.len());
        for at in 0..=s.text.len() {
            if s.text.is_char_boundary(at) {
                assert_eq!(offset(&s, position(&s, at)), at, "round trip at {at}");
            }
        }
    }
}
