//! Parsing again after an edit, only where the edit can change the answer.
//!
//! In: the [`Parsed`] result of a text, that text and the text after an edit (any edit: the
//! two texts are compared to find the bytes that changed). Out: the same [`Parsed`] as
//! [`Parsed::new`] of the new text gives, that is every statement that parses and every syntax
//! diagnostic of [`parse_recovering`](super::parse_recovering), in the same order.
//!
//! A parse is a sequence of turns of the parser's statement loop (a statement, a syntax error
//! and its resynchronisation, or a chunk of statements that parsed in one go), each kept as a
//! [`Step`]: where it started, how many statements and diagnostics it produced, and how far its
//! result depends on the text. After an edit:
//! - every turn that read nothing on or after the edit's line is kept as it is: the parse of
//!   the new text starts the same way;
//! - from the first turn that did, the loop runs again on the new text, one turn at a time;
//! - it stops at the first turn that starts on a token the old parse also started a turn on
//!   (the same token, after the edit, with a line break between the edit and it, since a
//!   turn can look back to the start of its line): from there on both parses read the same
//!   text and do the same, so the old turns are kept with their spans shifted by the length
//!   the edit added or removed.
//!
//! An edit of one statement parses that statement (or the chunk of about 32 KB it was parsed in
//! the first time) and the one after it; the rest is a move and a shift of the spans in the
//! lists.

use super::ast::*;
use super::parser::{first_position, parse_stepping, reparse, Step};
use crate::diagnostic::Diagnostic;
use crate::source::Span;

/// The statements and syntax diagnostics of one text, with what is needed to parse it again
/// after an edit.
/// `Parsed::default()` is the parse of the empty text.
#[derive(Debug, Clone, Default)]
pub struct Parsed {
    statements: Vec<Statement>,
    diagnostics: Vec<Diagnostic>,
    /// The turns of the parse, in order; their starts increase.
    steps: Vec<Step>,
}

/// What one [`Parsed::edit`] did, for measurements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Reparsed {
    /// The bytes of the new text that were parsed again.
    pub bytes: usize,
    /// The statements parsed again.
    pub statements: usize,
}

/// An edit larger than this share of the text is parsed whole (with the parser's threads)
/// rather than turn by turn.
const WHOLE_SHARE: usize = 4;

impl Parsed {
    /// Parse a whole text (as [`parse_recovering`](super::parse_recovering) does).
    pub fn new(text: &str) -> Parsed {
        let stepped = parse_stepping(text);
        Parsed {
            statements: stepped.statements,
            diagnostics: stepped.diagnostics,
            steps: stepped.steps,
        }
    }

    /// Every statement that parsed, in order.
    pub fn statements(&self) -> &[Statement] {
        &self.statements
    }

    /// Every syntax diagnostic, in the order the parser found them.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// The result for `new`, a text that was `old` when this was parsed.
    pub fn edit(&mut self, old: &str, new: &str) -> Reparsed {
        let (a, b) = (old.as_bytes(), new.as_bytes());
        let prefix = common_prefix(a, b);
        if prefix == a.len() && prefix == b.len() {
            return Reparsed::default();
        }
        let room = a.len().min(b.len()) - prefix;
        let suffix = common_suffix(&a[a.len() - room..], &b[b.len() - room..]);
        // The edit: old[prefix..old_end] became new[prefix..new_end].
        let (old_end, new_end) = (a.len() - suffix, b.len() - suffix);
        if (new_end - prefix) * WHOLE_SHARE > b.len() || self.steps.is_empty() {
            *self = Parsed::new(new);
            return Reparsed {
                bytes: new.len(),
                statements: self.statements.len(),
            };
        }
        let first = self.first_touched(b, prefix);
        let from = if first == 0 {
            first_position(new)
        } else {
            self.steps[first].start
        };
        // The old turns after the edit, found by their first token in the new text.
        let steps = &self.steps;
        let resume = |token: usize| {
            if token < new_end || !b[new_end..token].contains(&b'\n') {
                return false;
            }
            let old_token = token - new_end + old_end;
            steps.binary_search_by_key(&old_token, |s| s.start).is_ok()
        };
        let fresh = reparse(new, from, resume);
        let last = match fresh.resumed {
            Some(token) => {
                let old_token = token - new_end + old_end;
                self.steps
                    .binary_search_by_key(&old_token, |s| s.start)
                    .unwrap_or(self.steps.len())
            }
            None => self.steps.len(),
        };
        let done = Reparsed {
            bytes: fresh.resumed.unwrap_or(new.len()) - from,
            statements: fresh.statements.len(),
        };
        self.splice(first..last, fresh, Shift::new(old_end, new_end));
        done
    }

    /// The first step whose result may depend on the text at `at` or after (an edit starts
    /// there): the first one that read on the line of `at` or past it. At most the last step,
    /// so that the parse starts again at a known turn.
    fn first_touched(&self, text: &[u8], at: usize) -> usize {
        let safe = |s: &Step| s.reach < at && text[s.reach..at].contains(&b'\n');
        self.steps
            .iter()
            .position(|s| !safe(s))
            .unwrap_or(self.steps.len())
            .min(self.steps.len().saturating_sub(1))
    }

    /// Replace the steps `old` (and what they produced) with `fresh`, and shift what follows.
    fn splice(&mut self, old: std::ops::Range<usize>, fresh: super::parser::Stepped, by: Shift) {
        let produced = |steps: &[Step]| {
            steps.iter().fold((0, 0), |(s, d), step| {
                (s + step.statements as usize, d + step.diagnostics as usize)
            })
        };
        let before = produced(&self.steps[..old.start]);
        let within = produced(&self.steps[old.clone()]);
        let statements = before.0..before.0 + within.0;
        let diagnostics = before.1..before.1 + within.1;
        let fresh_statements = fresh.statements.len();
        let fresh_diagnostics = fresh.diagnostics.len();
        let fresh_steps = fresh.steps.len();
        self.statements.splice(statements.clone(), fresh.statements);
        self.diagnostics
            .splice(diagnostics.clone(), fresh.diagnostics);
        self.steps.splice(old.clone(), fresh.steps);
        if by.is_none() {
            return;
        }
        for s in &mut self.statements[statements.start + fresh_statements..] {
            shift_statement(s, by);
        }
        for d in &mut self.diagnostics[diagnostics.start + fresh_diagnostics..] {
            shift_diagnostic(d, by);
        }
        for step in &mut self.steps[old.start + fresh_steps..] {
            step.start = by.apply(step.start);
            step.reach = by.apply(step.reach);
        }
    }
}

/// How many bytes `a` and `b` have in common at their start (compared a block at a time:
/// a keystroke in an 11 MB file compares 11 MB).
fn common_prefix(a: &[u8], b: &[u8]) -> usize {
    const BLOCK: usize = 4096;
    let len = a.len().min(b.len());
    let mut i = 0;
    while i + BLOCK <= len && a[i..i + BLOCK] == b[i..i + BLOCK] {
        i += BLOCK;
    }
    i + a[i..len]
        .iter()
        .zip(&b[i..len])
        .take_while(|(x, y)| x == y)
        .count()
}

/// How many bytes `a` and `b` (of the same length) have in common at their end.
fn common_suffix(a: &[u8], b: &[u8]) -> usize {
    const BLOCK: usize = 4096;
    let len = a.len();
    let mut n = 0;
    while n + BLOCK <= len && a[len - n - BLOCK..len - n] == b[len - n - BLOCK..len - n] {
        n += BLOCK;
    }
    n + a[..len - n]
        .iter()
        .rev()
        .zip(b[..len - n].iter().rev())
        .take_while(|(x, y)| x == y)
        .count()
}

/// Offsets after an edit move by what it added (or back by what it removed).
#[derive(Debug, Clone, Copy)]
struct Shift {
    old_end: usize,
    new_end: usize,
}

impl Shift {
    fn new(old_end: usize, new_end: usize) -> Shift {
        Shift { old_end, new_end }
    }

    fn is_none(self) -> bool {
        self.old_end == self.new_end
    }

    /// An offset at or after the edit's end in the old text, in the new one.
    fn apply(self, offset: usize) -> usize {
        (offset + self.new_end).saturating_sub(self.old_end)
    }

    fn span(self, span: &mut Span) {
        *span = Span::new(self.apply(span.start()), self.apply(span.end()));
    }
}

fn shift_diagnostic(d: &mut Diagnostic, by: Shift) {
    by.span(&mut d.primary.span);
    for label in &mut d.secondary {
        by.span(&mut label.span);
    }
    for edit in d.fixes.iter_mut().flat_map(|f| f.edits.iter_mut()) {
        by.span(&mut edit.span);
    }
}

fn shift_statement(statement: &mut Statement, by: Shift) {
    let ident = |i: &mut Ident| by.span(&mut i.span);
    let number = |n: &mut Number| by.span(&mut n.span);
    let point = |p: &mut Point| {
        p.coords.iter_mut().for_each(number);
        by.span(&mut p.span);
    };
    match statement {
        Statement::DefaultSize { size, span } => {
            number(size);
            by.span(span);
        }
        Statement::DefaultScheme {
            scheme_span, span, ..
        } => {
            by.span(scheme_span);
            by.span(span);
        }
        Statement::Vertex(v) => {
            ident(&mut v.name);
            point(&mut v.position);
            by.span(&mut v.span);
        }
        Statement::Curve(c) => {
            ident(&mut c.name);
            if let Some((from, to)) = &mut c.ends {
                ident(from);
                ident(to);
            }
            match &mut c.shape {
                CurveShape::Line => {}
                CurveShape::Arc(round) | CurveShape::Circle(round) => {
                    let RoundShape {
                        center,
                        sense,
                        normal,
                        span,
                    } = &mut **round;
                    point(center);
                    if let Some((_, s)) = sense {
                        by.span(s);
                    }
                    if let Some(n) = normal {
                        point(n);
                    }
                    by.span(span);
                }
                CurveShape::Via(via) => {
                    via.points.iter_mut().for_each(point);
                    by.span(&mut via.span);
                }
            }
            for attr in &mut c.attrs {
                match &mut attr.kind {
                    CurveAttrKind::Soft(n)
                    | CurveAttrKind::Hard(n)
                    | CurveAttrKind::Size(n)
                    | CurveAttrKind::Min(n)
                    | CurveAttrKind::Max(n) => number(n),
                    CurveAttrKind::Even => {}
                }
                by.span(&mut attr.span);
            }
            by.span(&mut c.span);
        }
        Statement::Surface(s) => shift_surface(s, by),
        Statement::Volume(v) => {
            ident(&mut v.name);
            if let Some(h) = &mut v.hexable {
                by.span(h);
            }
            v.surfaces.iter_mut().for_each(ident);
            by.span(&mut v.span);
        }
        Statement::Constrain(c) => {
            for term in c.lhs.iter_mut().chain(c.rhs.iter_mut()) {
                if let Some(curve) = &mut term.curve {
                    ident(curve);
                }
                by.span(&mut term.span);
            }
            by.span(&mut c.relation_span);
            by.span(&mut c.span);
        }
    }
}

fn shift_surface(s: &mut SurfaceDecl, by: Shift) {
    by.span(&mut s.name.span);
    if let Some((_, span)) = &mut s.scheme {
        by.span(span);
    }
    for item in &mut s.items {
        match item {
            SurfaceItem::Loop { curves, span } | SurfaceItem::Hole { curves, span } => {
                for r in curves {
                    by.span(&mut r.name.span);
                    by.span(&mut r.span);
                }
                by.span(span);
            }
            SurfaceItem::Corners { vertices, span } => {
                for v in vertices {
                    by.span(&mut v.span);
                }
                by.span(span);
            }
            SurfaceItem::Angle {
                vertex,
                degrees,
                span,
            } => {
                by.span(&mut vertex.span);
                by.span(&mut degrees.span);
                by.span(span);
            }
        }
    }
    by.span(&mut s.span);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::Source;
    use proptest::prelude::*;

    /// What a full parse of `text` gives.
    fn full(text: &str) -> (Vec<Statement>, Vec<Diagnostic>) {
        let (ast, diagnostics) = super::super::parse_recovering(&Source::new("t.mesh", text));
        (ast.statements, diagnostics)
    }

    fn check(parsed: &Parsed, text: &str) -> Result<(), TestCaseError> {
        let (statements, diagnostics) = full(text);
        prop_assert_eq!(
            parsed.statements(),
            statements.as_slice(),
            "text: {:?}",
            text
        );
        prop_assert_eq!(
            parsed.diagnostics(),
            diagnostics.as_slice(),
            "text: {:?}",
            text
        );
        Ok(())
    }

    /// Lines of a model, some of them broken, to build texts from.
    const LINES: &[&str] = &[
        "vertex a (0, 0)",
        "vertex b (1, 0.5e1)",
        "curve c a -> b soft 3",
        "curve d b -> a arc center (0, 0) ccw",
        "curve e a -> b via (1, 1) (2, 2)",
        "surface s map {\n  loop c d\n  corners a b\n}",
        "surface t {\n  loop c -d\n",
        "volume v hexable {\n  surfaces s t\n}",
        "constrain c + 2 d = 4",
        "constrain c even",
        "default size 0.5",
        "default scheme pave",
        "# a comment with { braces",
        "",
        "   ",
        "vertex\ncurve (0, 0)",
        "curve x a ->",
        "surface u mapp { loop c }",
        "vertex q (1 2)",
        "@@@ garbage",
        "\tcurve f a -> b hard 99999999999999999999",
        "surface w { angle\nvertex 90 }",
    ];

    /// What an edit inserts.
    const INSERTS: &[&str] = &[
        "",
        " ",
        "\n",
        "x",
        "1",
        "(",
        ")",
        "{",
        "}",
        "-",
        "->",
        "#",
        "curve",
        "vertex ",
        "\nsurface",
        "loop",
        "é",
        "\u{feff}",
        "9",
        ",",
        "\ncurve g a -> b\n",
        "constrain ",
    ];

    fn text_of(lines: &[usize], repeat: usize) -> String {
        let mut text = String::new();
        for _ in 0..repeat {
            for &l in lines {
                text.push_str(LINES[l % LINES.len()]);
                text.push('\n');
            }
        }
        text
    }

    /// The nearest character boundary at or before `at`.
    fn boundary(text: &str, at: usize) -> usize {
        let mut at = at.min(text.len());
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        at
    }

    /// 200 cases, or `PROPTEST_CASES`.
    fn cases() -> u32 {
        std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|n| n.parse().ok())
            .unwrap_or(200)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(cases()))]

        /// After any sequence of edits, the result is what a full parse of the text gives:
        /// the same statements (spans included) and the same diagnostics, in the same order.
        #[test]
        fn edits_give_what_a_full_parse_gives(
            lines in proptest::collection::vec(0usize..100, 1..30),
            repeat in prop_oneof![3 => Just(1usize), 3 => Just(2), 1 => Just(150)],
            edits in proptest::collection::vec(
                (any::<proptest::sample::Index>(), 0usize..12, 0usize..INSERTS.len()), 1..8),
        ) {
            let mut text = text_of(&lines, repeat);
            let mut parsed = Parsed::new(&text);
            check(&parsed, &text)?;
            for (at, removed, insert) in edits {
                let old = text.clone();
                let start = boundary(&text, at.index(text.len() + 1));
                let end = boundary(&text, start + removed).max(start);
                text.replace_range(start..end, INSERTS[insert]);
                parsed.edit(&old, &text);
                check(&parsed, &text)?;
            }
        }
    }

    #[test]
    fn a_one_character_edit_parses_a_few_statements_again() {
        let mut text = String::new();
        for i in 0..20_000 {
            text.push_str(&format!(
                "vertex v{i} ({i}, 0)\ncurve c{i} v{i} -> v{} soft 3\n",
                i + 1
            ));
        }
        assert!(
            text.len() > 512 * 1024,
            "large enough to be parsed on threads"
        );
        let mut parsed = Parsed::new(&text);
        let at = text.find("vertex v10000 (").unwrap() + "vertex v10000 (".len();
        for (k, insert) in ["x", "", "1", "(", ")"].iter().enumerate() {
            let old = text.clone();
            let end = if k == 0 { at } else { at + 1 };
            text.replace_range(at..end, insert);
            let done = parsed.edit(&old, &text);
            let (statements, diagnostics) = full(&text);
            assert_eq!(parsed.statements(), statements.as_slice());
            assert_eq!(parsed.diagnostics(), diagnostics.as_slice());
            // The first edit parses the chunk of about 32 KB it lies in; later ones, the
            // statement and its neighbours.
            assert!(done.bytes <= 40 * 1024, "{done:?}");
        }
        assert_eq!(
            parsed.diagnostics().len(),
            1,
            "`vertex v10000 ()0, 0)` is an error"
        );
    }
}
