//! Text scanning that recovery and lowering share: trivia, blanks, lines, words, and where a
//! statement starts (a statement keyword first on its line), so that chunking the file for
//! parsing and resynchronising after an error agree on it.
//!
//! In: the source text and byte offsets. Out: byte offsets and words; nothing here allocates.

use super::grammar::STATEMENT_KEYWORDS;

/// Skip whitespace and comments from `pos`.
pub(super) fn skip_trivia(text: &str, mut pos: usize) -> usize {
    let bytes = text.as_bytes();
    loop {
        let rest = &text[pos..];
        let trimmed = rest.trim_start_matches([' ', '\t', '\r', '\n']);
        pos += rest.len() - trimmed.len();
        if bytes.get(pos) == Some(&b'#') {
            pos = text[pos..].find('\n').map_or(text.len(), |i| pos + i);
        } else {
            return pos;
        }
    }
}

/// Skip spaces and tabs (not newlines) from `pos`.
pub(super) fn skip_blanks(text: &str, pos: usize) -> usize {
    pos + text.as_bytes()[pos..]
        .iter()
        .take_while(|&&b| b == b' ' || b == b'\t')
        .count()
}

/// True if a statement keyword, as a whole word, starts at `pos`.
pub(super) fn starts_statement(text: &str, pos: usize) -> bool {
    let rest = &text.as_bytes()[pos.min(text.len())..];
    let len = rest
        .iter()
        .take_while(|b| b.is_ascii_alphanumeric() || **b == b'_')
        .count();
    std::str::from_utf8(&rest[..len]).is_ok_and(is_statement)
}

/// The first position from `from` on where a line starts with a statement keyword (the
/// keyword's offset), or the end of the text.
pub(super) fn chunk_end(text: &str, from: usize) -> usize {
    if from >= text.len() {
        return text.len();
    }
    let mut line = match text.as_bytes()[from..].iter().position(|&b| b == b'\n') {
        Some(i) => from + i + 1,
        None => return text.len(),
    };
    while line < text.len() {
        let first = skip_blanks(text, line);
        if starts_statement(text, first) {
            return first;
        }
        line = match text.as_bytes()[line..].iter().position(|&b| b == b'\n') {
            Some(i) => line + i + 1,
            None => return text.len(),
        };
    }
    text.len()
}

/// Where to resume after an error in the statement at `start` detected at `at`: the first
/// statement keyword at or after `at` (and after `start`) that is the first token on its line.
/// `None` when there is none left. Never before `at`, so no text is read twice and each error
/// is reported once.
pub(super) fn resync(text: &str, start: usize, at: usize) -> Option<usize> {
    let at = at.min(text.len());
    let mut line = line_start(text, at);
    loop {
        let first = skip_blanks(text, line);
        if first >= at && first > start && starts_statement(text, first) {
            return Some(first);
        }
        line = next_line(text, line)?;
    }
}

/// `text` without the whitespace and comments at its end. The language has no strings, so a
/// `#` always starts a comment.
pub(super) fn without_trailing_trivia(text: &str) -> &str {
    let mut text = text;
    loop {
        text = text.trim_end_matches([' ', '\t', '\r', '\n', '\u{feff}']);
        let line = text.rfind('\n').map_or(0, |i| i + 1);
        match text[line..].find('#') {
            Some(hash) => text = &text[..line + hash],
            None => return text,
        }
    }
}

pub(super) fn line_start(text: &str, pos: usize) -> usize {
    text[..pos].rfind('\n').map_or(0, |i| i + 1)
}

pub(super) fn next_line(text: &str, pos: usize) -> Option<usize> {
    text[pos..].find('\n').map(|i| pos + i + 1)
}

pub(super) fn starts_line(text: &str, pos: usize) -> bool {
    text[line_start(text, pos)..pos]
        .chars()
        .all(|c| c == ' ' || c == '\t' || c == '\u{feff}')
}

pub(super) fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

pub(super) fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The word (`[A-Za-z_][A-Za-z0-9_]*`) at `pos`, if one starts there.
pub(super) fn word_at(text: &str, pos: usize) -> Option<&str> {
    let rest = text.get(pos..)?;
    if !rest.starts_with(is_ident_start) {
        return None;
    }
    let len = rest.find(|c| !is_ident_char(c)).unwrap_or(rest.len());
    Some(&rest[..len])
}

/// Whether `word` is one of the [`STATEMENT_KEYWORDS`].
pub(super) fn is_statement(word: &str) -> bool {
    STATEMENT_KEYWORDS.contains(&word)
}
