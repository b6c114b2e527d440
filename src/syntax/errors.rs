//! Syntax errors in words, and where to resume after one.
//!
//! In: the text, where the failed statement starts, where pest gave up and the rules it tried
//! there. Out: one [`Diagnostic`] (E0101 syntax error, or E0104 for a block that is never closed)
//! that says what was expected in the user's words, points at the offending token and gives a
//! help line; and [`resync`], the next place a statement can start.

use super::grammar::{is_keyword, Rule, STATEMENT_KEYWORDS};
use super::scan::{is_ident_char, is_ident_start, is_statement, skip_trivia, starts_line, word_at};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;

/// What a rule pest tried means to the user.
#[derive(Debug, PartialEq, Eq)]
struct Expectation {
    /// Completes "expected ...".
    phrase: &'static str,
    help: &'static str,
    /// Keywords this expectation accepts, for "did you mean" on a misspelt one.
    keywords: &'static [&'static str],
    /// True when a name would do here (so a keyword in its place deserves a note).
    name: bool,
    /// Lower is more specific: the most specific expectation supplies the help line.
    rank: u8,
}

const fn expect(phrase: &'static str, help: &'static str, rank: u8) -> Expectation {
    Expectation {
        phrase,
        help,
        keywords: &[],
        name: false,
        rank,
    }
}

const fn expect_name(phrase: &'static str, help: &'static str, rank: u8) -> Expectation {
    Expectation {
        phrase,
        help,
        keywords: &[],
        name: true,
        rank,
    }
}

const fn expect_keywords(
    phrase: &'static str,
    help: &'static str,
    keywords: &'static [&'static str],
    rank: u8,
) -> Expectation {
    Expectation {
        phrase,
        help,
        keywords,
        name: false,
        rank,
    }
}

const COORDINATES_HELP: &str = "coordinates are written `(x, y)` or `(x, y, z)`";
const CURVE_GEOMETRY_HELP: &str =
    "a curve with geometry is written `curve NAME FROM -> TO`, e.g. `curve bottom a -> b`";
const STATEMENT_HELP: &str =
    "every statement starts with a keyword: `vertex`, `curve`, `surface`, \
                              `volume`, `constrain` or `default`";
const DEFAULT_HELP: &str = "write `default size 0.5` or `default scheme map`";
const ARC_HELP: &str =
    "`ccw` or `cw` chooses the way round; `normal (x, y, z)` gives the axis in 3D";
const VOLUME_HELP: &str = "a volume lists its surfaces: `volume box hexable { surfaces a b c }`";
const CONSTRAINT_HELP: &str = "a constraint compares sums of curves with integer coefficients, \
                               e.g. `constrain top + 2 left = 10`, or ends in `even`";
const LOOP_HELP: &str = "list the curves by name; `-name` runs a curve backwards";

const END_OF_FILE: Expectation = expect(
    "the end of the file",
    "remove the text after the last statement",
    10,
);
const STATEMENT: Expectation = expect_keywords(
    "a statement (`vertex`, `curve`, `surface`, `volume`, `constrain` or `default`)",
    STATEMENT_HELP,
    STATEMENT_KEYWORDS,
    8,
);
const NEW_STATEMENT: Expectation =
    expect_keywords("a new statement", STATEMENT_HELP, STATEMENT_KEYWORDS, 9);
const NUMBER: Expectation = expect(
    "a number",
    "write a number such as `2`, `-0.5` or `1.5e-3`",
    0,
);
const POINT: Expectation = expect("coordinates such as `(0, 0)`", COORDINATES_HELP, 0);
const COMMA: Expectation = expect("`,` and the next coordinate", COORDINATES_HELP, 0);
const CLOSE_PAREN: Expectation = expect("`)`", COORDINATES_HELP, 1);
const ARROW: Expectation = expect("`->` and the end vertex", CURVE_GEOMETRY_HELP, 0);
const OPEN_BRACE: Expectation = expect(
    "`{`",
    "the items of a surface or volume go between `{` and `}`",
    1,
);
const CLOSE_BRACE: Expectation = expect("`}`", "close the block with `}`", 6);
const SIZE: Expectation = expect_keywords("`size`", DEFAULT_HELP, &["size"], 0);
const SCHEME_WORD: Expectation = expect_keywords("`scheme`", DEFAULT_HELP, &["scheme"], 0);
const CENTER: Expectation = expect_keywords(
    "`center (x, y)`",
    "an arc or a circle gives its centre: `arc center (x, y)`",
    &["center"],
    0,
);
const SENSE: Expectation = expect_keywords("`ccw` or `cw`", ARC_HELP, &["ccw", "cw"], 1);
const NORMAL: Expectation = expect_keywords("`normal (x, y, z)`", ARC_HELP, &["normal"], 2);
const HEXABLE: Expectation = expect_keywords("`hexable`", VOLUME_HELP, &["hexable"], 0);
const SURFACES: Expectation = expect_keywords(
    "`surfaces` and the surface names",
    VOLUME_HELP,
    &["surfaces"],
    1,
);
const EVEN: Expectation = expect_keywords("`even`", CONSTRAINT_HELP, &["even"], 2);
const RELATION: Expectation = expect("a comparison (`=`, `<=` or `>=`)", CONSTRAINT_HELP, 1);
// Written as the start of a list ("expected `+`, `-` or a new statement"): its rank puts it
// first among whatever else is expected after a term.
const SIGN: Expectation = expect("`+`, `-`", CONSTRAINT_HELP, 0);
const TERM: Expectation = expect_name("a term such as `top`, `2 top` or `4`", CONSTRAINT_HELP, 0);
const TERM_CURVE: Expectation = expect_name("a curve name", CONSTRAINT_HELP, 3);
const COEFFICIENT: Expectation = expect("an integer", CONSTRAINT_HELP, 0);
const VERTEX_NAME: Expectation = expect_name(
    "a vertex name",
    "name the vertex, e.g. `vertex a (0, 0)`; names are letters, digits and `_`, \
     not starting with a digit",
    0,
);
const CURVE_NAME: Expectation = expect_name(
    "a curve name",
    "name the curve, e.g. `curve bottom a -> b`; names are letters, digits and `_`, \
     not starting with a digit",
    0,
);
const SURFACE_NAME: Expectation = expect_name(
    "a surface name",
    "name the surface, e.g. `surface plate map { loop a b c d }`",
    0,
);
const VOLUME_NAME: Expectation = expect_name(
    "a volume name",
    "name the volume, e.g. `volume box { surfaces a b c }`",
    0,
);
const START_VERTEX: Expectation = expect_name("the start vertex", CURVE_GEOMETRY_HELP, 1);
const END_VERTEX: Expectation = expect_name(
    "the end vertex",
    "write the end vertex after `->`, e.g. `curve c a -> b`",
    0,
);
const SHAPE: Expectation = expect_keywords(
    "a shape (`arc`, `circle` or `via`)",
    "after `FROM -> TO` a curve may give a shape: `arc center (x, y)`, \
     `circle center (x, y)` or `via (x, y) ...`",
    &["arc", "circle", "via"],
    4,
);
const CURVE_ATTRIBUTE: Expectation = expect_keywords(
    "a curve attribute such as `soft 4`",
    "curve attributes are `soft G`, `hard N`, `size H`, `even`, `min N` and `max N`",
    &["soft", "hard", "size", "even", "min", "max"],
    5,
);
const SCHEME: Expectation = expect_keywords(
    "a scheme (`map`, `submap`, `triangle`, `pave` or `auto`)",
    "write `map`, `submap`, `triangle`, `pave` or `auto` after the surface name, \
     or none for the default scheme",
    &["map", "submap", "triangle", "pave", "auto"],
    0,
);
const SURFACE_ITEM: Expectation = expect_keywords(
    "a surface item (`loop`, `hole`, `corners` or `angle`)",
    "a surface holds `loop CURVES`, `hole CURVES`, `corners VERTICES` and `angle VERTEX DEGREES`",
    &["loop", "hole", "corners", "angle"],
    3,
);
const LOOP_CURVE: Expectation = expect_name("a curve name", LOOP_HELP, 1);
const MINUS: Expectation = expect("`-`", LOOP_HELP, 1);
const CORNER_VERTEX: Expectation = expect_name(
    "a vertex name",
    "`corners` lists vertex names, e.g. `corners a b c d`",
    1,
);
const ANGLE_VERTEX: Expectation = expect_name(
    "a vertex name",
    "write `angle VERTEX DEGREES`, e.g. `angle b 90`",
    0,
);
const VOLUME_SURFACE: Expectation = expect_name("a surface name", VOLUME_HELP, 1);

/// What pest's rule means in words. Every rule is listed (no catch-all), so a new grammar rule
/// cannot reach a user as its internal name; rules pest never reports on their own (they always
/// fail on their first token) share the phrase of that token.
fn expectation(rule: Rule) -> Option<&'static Expectation> {
    use Rule::*;
    Some(match rule {
        // Silent rules: pest never reports them.
        WHITESPACE | ident_char | word | unsigned | sign_char | statement_word | attr_word
        | shape_word | item_word | next | next_checked | chunk | arc_options | curve_geometry => {
            return None
        }
        EOI => &END_OF_FILE,
        statement | statement_guard | default_stmt | vertex_stmt | curve_stmt | surface_stmt
        | volume_stmt | constrain_stmt => &STATEMENT,
        statement_start => &NEW_STATEMENT,
        number => &NUMBER,
        lparen | point => &POINT,
        comma => &COMMA,
        rparen => &CLOSE_PAREN,
        arrow => &ARROW,
        lbrace => &OPEN_BRACE,
        rbrace => &CLOSE_BRACE,
        kw_size | default_size => &SIZE,
        kw_scheme | default_scheme => &SCHEME_WORD,
        kw_center => &CENTER,
        sense | kw_ccw | kw_cw => &SENSE,
        normal | kw_normal => &NORMAL,
        kw_hexable => &HEXABLE,
        kw_surfaces | surfaces_item => &SURFACES,
        kw_even => &EVEN,
        relation | le | ge | eq => &RELATION,
        sign => &SIGN,
        sum | term => &TERM,
        term_curve => &TERM_CURVE,
        coefficient => &COEFFICIENT,
        vertex_decl_name => &VERTEX_NAME,
        curve_decl_name => &CURVE_NAME,
        surface_decl_name => &SURFACE_NAME,
        volume_decl_name => &VOLUME_NAME,
        start_vertex => &START_VERTEX,
        end_vertex => &END_VERTEX,
        curve_shape | shape_guard | arc | circle | via | kw_arc | kw_circle | kw_via => &SHAPE,
        curve_attr | attr_guard => &CURVE_ATTRIBUTE,
        scheme | kw_map | kw_submap | kw_triangle | kw_pave | kw_auto => &SCHEME,
        surface_item | item_guard | loop_item | hole_item | corners_item | angle_item | kw_loop
        | kw_hole | kw_corners | kw_angle => &SURFACE_ITEM,
        curve_ref | ref_name => &LOOP_CURVE,
        minus => &MINUS,
        corner_vertex => &CORNER_VERTEX,
        angle_vertex => &ANGLE_VERTEX,
        volume_surface => &VOLUME_SURFACE,
    })
}

/// The diagnostic for a statement starting at `start` that pest could not match past `at`.
pub(super) fn syntax_error(text: &str, start: usize, at: usize, tried: &[Rule]) -> Diagnostic {
    // pest skips whitespace before it tries a token, so `at` is on a token already; snapping
    // forward keeps the caret off whitespace should a rule ever report from inside a token run.
    let at = skip_trivia(text, at);
    let found = token_at(text, at);

    // What was expected, most specific first, each phrase once; the end of the file only when
    // nothing else would do (it is always allowed after a complete statement).
    let mut expected: Vec<&Expectation> = Vec::new();
    for e in tried.iter().filter_map(|&r| expectation(r)) {
        if !expected.iter().any(|x| x.phrase == e.phrase) {
            expected.push(e);
        }
    }
    if expected.len() > 1 {
        expected.retain(|e| *e != &END_OF_FILE);
    }
    if expected.is_empty() {
        expected.push(&STATEMENT);
    }
    expected.sort_by_key(|e| e.rank);

    if expected.contains(&&CLOSE_BRACE) {
        let at_end = found.is_none();
        let next_statement =
            found.filter(|t| starts_line(text, t.span.start()) && is_statement(t.text));
        if at_end || next_statement.is_some() {
            if let Some(open) = unclosed_brace(text, start, at) {
                return unclosed_block(text, start, open, found);
            }
        }
    }

    let found_words = describe(found);
    let message = format!("expected {}, found {found_words}", join(&expected));
    let (span, label) = match found {
        Some(t) => (t.span, format!("unexpected {found_words}")),
        None => (end_of_file(text), "file ends here".to_string()),
    };
    let mut d = Diagnostic::at(Code::E0101, message, span, label);
    // An error at the start of a later line, where no new statement could start, means the
    // statement above is unfinished: show where it stopped too.
    if let Some(t) = found.filter(|_| !expected.contains(&&NEW_STATEMENT)) {
        let stopped = last_token_end(text, start, at);
        if stopped > start && text[stopped..t.span.start()].contains('\n') {
            let last = token_before(text, stopped);
            d = d.with_secondary(last, "the statement stops here");
        }
    }
    if let Some(t) = found.filter(|t| is_keyword(t.text)) {
        if expected.iter().any(|e| e.name) {
            d = d.with_note(format!(
                "`{}` is a keyword, so it cannot be used as a name",
                t.text
            ));
        }
    }
    let help = found
        .and_then(|t| did_you_mean(t.text, &expected))
        .map(|k| format!("did you mean `{k}`?"))
        .unwrap_or_else(|| expected[0].help.to_string());
    d.with_help(help)
}

/// E0104: a `{` with no `}` before the file ends or the next statement starts.
fn unclosed_block(text: &str, start: usize, open: usize, found: Option<Token<'_>>) -> Diagnostic {
    let kind = word_at(text, start).unwrap_or("block");
    let what = match word_at(text, skip_word_and_trivia(text, start)) {
        Some(name) if name != "{" => format!("{kind} `{name}`"),
        _ => format!("this {kind}"),
    };
    let d = Diagnostic::at(
        Code::E0104,
        format!("unclosed `{{` in {what}"),
        Span::new(open, open + 1),
        "this `{` is never closed",
    );
    let d = match found {
        None => d.with_secondary(end_of_file(text), "file ends here"),
        Some(t) => d.with_secondary(
            t.span,
            format!("the next statement starts here, inside the {kind}"),
        ),
    };
    d.with_help(format!("add `}}` to close {what}"))
}

/// The `{` of the statement `start..at` that no `}` closes yet, ignoring comments.
fn unclosed_brace(text: &str, start: usize, at: usize) -> Option<usize> {
    let mut open = None;
    let mut pos = start;
    while pos < at {
        pos = skip_trivia(text, pos);
        match text.as_bytes().get(pos) {
            Some(b'{') => open = Some(pos),
            Some(b'}') => open = None,
            _ => {}
        }
        pos += text[pos..].chars().next().map_or(1, char::len_utf8);
    }
    open
}

fn skip_word_and_trivia(text: &str, pos: usize) -> usize {
    let len = word_at(text, pos).map_or(0, str::len);
    skip_trivia(text, pos + len)
}

/// A token as the user sees it: a word, a number, `->`, `<=`, `>=` or one character.
#[derive(Debug, Clone, Copy)]
struct Token<'t> {
    text: &'t str,
    span: Span,
}

fn token_at(text: &str, at: usize) -> Option<Token<'_>> {
    let rest = text.get(at..).filter(|r| !r.is_empty())?;
    let first = rest.chars().next()?;
    let len = if is_ident_start(first) {
        rest.find(|c| !is_ident_char(c)).unwrap_or(rest.len())
    } else if first.is_ascii_digit()
        || (matches!(first, '+' | '-' | '.') && rest[1..].starts_with(|c: char| c.is_ascii_digit()))
    {
        // A number-like run, exponent sign included (`1.5e-3`, `2x`).
        let bytes = rest.as_bytes();
        let mut i = 1;
        while i < bytes.len() {
            let b = bytes[i];
            let exponent_sign =
                matches!(b, b'+' | b'-') && matches!(bytes[i - 1], b'e' | b'E') && i > 1;
            if b.is_ascii_alphanumeric() || b == b'_' || b == b'.' || exponent_sign {
                i += 1;
            } else {
                break;
            }
        }
        i
    } else if ["->", "<=", ">=", "=="].iter().any(|p| rest.starts_with(p)) {
        2
    } else {
        first.len_utf8()
    };
    Some(Token {
        text: &rest[..len],
        span: Span::new(at, at + len),
    })
}

/// Zero-width and format characters (U+200B, U+FEFF, U+2060 ...), which show as nothing.
fn is_invisible(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{2028}'..='\u{202E}' | '\u{2060}'..='\u{2064}' | '\u{FEFF}' | '\u{00AD}')
}

/// `` `b` ``, ``keyword `arc` `` or `end of file`.
fn describe(token: Option<Token<'_>>) -> String {
    match token {
        None => "end of file".to_string(),
        Some(t) if is_keyword(t.text) => format!("keyword `{}`", t.text),
        // A control character or an invisible one would print as nothing between the quotes.
        Some(t)
            if t.text
                .chars()
                .all(|c| c.is_control() || c.is_whitespace() || is_invisible(c)) =>
        {
            let codes: Vec<String> = t
                .text
                .chars()
                .map(|c| format!("U+{:04X}", c as u32))
                .collect();
            format!("invisible character {}", codes.join(" "))
        }
        Some(t) if t.text.chars().count() > 32 => {
            let short: String = t.text.chars().take(32).collect();
            format!("`{short}…`")
        }
        Some(t) => format!("`{}`", t.text),
    }
}

/// "a", "a or b", "a, b or c"; "a or b, or c" when a phrase is itself a choice.
fn join(expected: &[&Expectation]) -> String {
    match expected {
        [] => String::new(),
        [one] => one.phrase.to_string(),
        [init @ .., last] => {
            let init: Vec<&str> = init.iter().map(|e| e.phrase).collect();
            let comma = if expected.iter().any(|e| offers_choice(e.phrase)) {
                ","
            } else {
                ""
            };
            format!("{}{comma} or {}", init.join(", "), last.phrase)
        }
    }
}

/// True when a phrase says "x or y" outside parentheses (so joining it needs a comma).
fn offers_choice(phrase: &str) -> bool {
    let mut depth = 0i32;
    for (i, c) in phrase.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ' ' if depth == 0 && phrase[i..].starts_with(" or ") => return true,
            _ => {}
        }
    }
    false
}

/// The span of the word, number or character that ends at `end`.
fn token_before(text: &str, end: usize) -> Span {
    let before = &text[..end];
    let word = before.len()
        - before
            .trim_end_matches(|c: char| is_ident_char(c) || c == '.')
            .len();
    let len = if word > 0 {
        word
    } else {
        before.chars().next_back().map_or(0, char::len_utf8)
    };
    Span::new(end - len, end)
}

/// The end of the last token of the statement `start..at` before `at`.
fn last_token_end(text: &str, start: usize, at: usize) -> usize {
    let mut pos = start;
    let mut end = start;
    loop {
        pos = skip_trivia(text, pos);
        if pos >= at {
            return end;
        }
        pos += text[pos..].chars().next().map_or(1, char::len_utf8);
        end = pos;
    }
}

/// A keyword the user probably meant, if the offending word is a near miss of one expected
/// (edits and swapped neighbours count one each: `sfot` is one from `soft`).
fn did_you_mean(word: &str, expected: &[&Expectation]) -> Option<&'static str> {
    if !word.starts_with(is_ident_start) || is_keyword(word) {
        return None;
    }
    let limit = (word.chars().count() / 3).max(1);
    expected
        .iter()
        .flat_map(|e| e.keywords.iter().copied())
        .map(|k| (strsim::osa_distance(word, k), k))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// A zero-width span just after the last non-blank character, where "the file ends" for a
/// reader (a span past the final newline would point at an empty line).
fn end_of_file(text: &str) -> Span {
    let end = text.trim_end().len();
    Span::new(end, end)
}
