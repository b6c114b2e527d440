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
    Range::new(position(source, span.start()), position(source, span.end()))
}

/// The byte offset of an LSP position. A line past the end is the end of the text; a column
/// past the end of its line is the end of the line; a column inside a surrogate pair is the
/// start of its character.
pub fn offset(source: &Source, position: Position) -> usize {
    text_offset(&source.text, position)
}

/// [`offset`] in a bare text (no line index needed: a change applies to the old text).
pub fn text_offset(text: &str, position: Position) -> usize {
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

/// The text after one `didChange` content change: with a range, the range (through
/// [`text_offset`], so a position past the end of a line or inside a surrogate pair is clamped
/// as there, and a reversed range is empty at its start) replaced by the change's text;
/// without one, the change's text whole.
pub fn apply_change(text: &mut String, range: Option<Range>, new_text: &str) {
    match range {
        Some(r) => {
            let start = text_offset(text, r.start);
            let end = text_offset(text, r.end).max(start);
            text.replace_range(start..end, new_text);
        }
        None => new_text.clone_into(text),
    }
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
    fn changes_apply_in_utf16_with_clamped_positions() {
        let mut t = String::from("ab𝔸c\nxyz");
        // Inside the pair: from the start of `𝔸`.
        apply_change(
            &mut t,
            Some(Range::new(Position::new(0, 3), Position::new(0, 4))),
            "-",
        );
        assert_eq!(t, "ab-c\nxyz");
        // Past the end of the line: its end (the line feed stays).
        apply_change(
            &mut t,
            Some(Range::new(Position::new(0, 2), Position::new(0, 99))),
            "!",
        );
        assert_eq!(t, "ab!\nxyz");
        // Past the last line: the end of the text; a reversed range inserts at its start.
        apply_change(
            &mut t,
            Some(Range::new(Position::new(7, 0), Position::new(1, 1))),
            "?",
        );
        assert_eq!(t, "ab!\nxyz?");
        apply_change(&mut t, None, "whole");
        assert_eq!(t, "whole");
    }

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
