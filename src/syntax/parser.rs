//! Parsing with the pest grammar ([`grammar`](super::grammar)), error recovery and lowering to
//! the AST.
//!
//! In: a [`Source`]. Out: an [`Ast`] whose nodes carry byte spans, or every syntax diagnostic
//! found (E01xx). Text is parsed in chunks of whole statements (large files on several threads);
//! a chunk that fails is parsed again statement by statement with the grammar's `next` rule,
//! resynchronising after each error at the next line that starts with a statement keyword, so
//! every syntax error is reported once. The work is linear in the size of the input.
//!
//! pest reports a failure as the set of rules it tried at the furthest position;
//! `errors::expectation` turns each rule into the words a user would use, in one place.

use super::ast::*;
use super::errors::syntax_error;
use super::grammar::{is_keyword, MeshParser, Rule};
use super::scan::{chunk_end, resync, skip_trivia, starts_statement, without_trailing_trivia};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::limits::{abbreviate, MAX_NAME_BYTES, MAX_NUMBER_CHARS};
use crate::source::{Source, Span};
use pest::iterators::Pair;
use pest::Parser as _;

/// How much text the parser hands pest at once when it expects no errors (see [`parse`]).
const CHUNK_BYTES: usize = 32 * 1024;

/// The text pest is first given to parse one statement after an error (see `parse_window`).
const WINDOW_BYTES: usize = 256;

/// Below this size a file is parsed on the calling thread alone.
const PARALLEL_BYTES: usize = 512 * 1024;

/// Parse a whole file: every statement, or every syntax error.
///
/// Most files have no errors, so the text is parsed a chunk at a time (about [`CHUNK_BYTES`],
/// cut before a line that starts with a statement keyword), one pest call per chunk. Only a
/// chunk that fails is parsed again one statement at a time, which finds the same statements
/// (in a chunk that parses, no statement can reach past its end: nothing but a declared name can
/// be a statement keyword) and resynchronises after each error.
///
/// On large files one thread per core takes the next unparsed chunk until none is left; the
/// results are joined in order by the same rules, so the answer does not depend on the number
/// of threads or on which thread parsed what.
pub fn parse(source: &Source) -> Result<Ast, Vec<Diagnostic>> {
    let threads = if source.text.len() >= PARALLEL_BYTES {
        std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
    } else {
        1
    };
    parse_in_chunks(source, Some(CHUNK_BYTES), threads)
}

/// Parse a whole file and keep what parsed: every statement that parsed (in order) and every
/// syntax error. The language server reads names from the statements of a half-typed file.
pub fn parse_recovering(source: &Source) -> (Ast, Vec<Diagnostic>) {
    let threads = if source.text.len() >= PARALLEL_BYTES {
        std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
    } else {
        1
    };
    let parser = parse_statements(&source.text, Some(CHUNK_BYTES), threads, false);
    (
        Ast {
            statements: parser.statements,
        },
        parser.lower.diagnostics,
    )
}

/// What a parse that keeps its [`Step`]s found: the statements and diagnostics of
/// [`parse_recovering`], in the same order, and the turns that produced them.
pub(super) struct Stepped {
    pub statements: Vec<Statement>,
    pub diagnostics: Vec<Diagnostic>,
    pub steps: Vec<Step>,
    /// Where [`reparse`] stopped because the caller's old steps take over (a turn's first
    /// token), or `None` if it parsed to the end of the text.
    pub resumed: Option<usize>,
}

/// [`parse_recovering`] of a whole text, keeping its steps (chunks that parse whole are one
/// step each).
pub(super) fn parse_stepping(text: &str) -> Stepped {
    let threads = if text.len() >= PARALLEL_BYTES {
        std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
    } else {
        1
    };
    let parser = parse_statements(text, Some(CHUNK_BYTES), threads, true);
    Stepped {
        statements: parser.statements,
        diagnostics: parser.lower.diagnostics,
        steps: parser.steps.unwrap_or_default(),
        resumed: None,
    }
}

/// Where the statement loop starts on `text`: after a byte-order mark, if there is one.
pub(super) fn first_position(text: &str) -> usize {
    if text.starts_with('\u{feff}') {
        3
    } else {
        0
    }
}

/// The statement loop from `from` (the start of a turn of a parse of `text`, or
/// [`first_position`]), one turn at a time, until the end of the text or until `resume` says
/// yes to the first token of the next turn (never asked of the turn at `from`): the turns from
/// there on are known to the caller.
pub(super) fn reparse(text: &str, from: usize, mut resume: impl FnMut(usize) -> bool) -> Stepped {
    let mut parser = StatementParser::new(text, WINDOW_BYTES, Vec::new(), Some(Vec::new()));
    let mut pos = from;
    let mut resumed = None;
    loop {
        let start = skip_trivia(text, pos);
        if start >= text.len() {
            break;
        }
        if pos != from && resume(start) {
            resumed = Some(start);
            break;
        }
        match parser.turn(pos, start) {
            Some(next) => pos = next,
            None => break,
        }
    }
    Stepped {
        statements: parser.statements,
        diagnostics: parser.lower.diagnostics,
        steps: parser.steps.unwrap_or_default(),
        resumed,
    }
}

/// What a worker thread found in one chunk: `None` if the chunk does not parse.
struct ChunkResult {
    start: usize,
    end: usize,
    parsed: Option<(Vec<Statement>, Vec<Diagnostic>)>,
}

/// [`parse`] with a given chunk size, or statement by statement throughout (`None`), on up to
/// `threads` threads; the tests check that every choice gives the same answer.
fn parse_in_chunks(
    source: &Source,
    chunk_bytes: Option<usize>,
    threads: usize,
) -> Result<Ast, Vec<Diagnostic>> {
    parse_statements(&source.text, chunk_bytes, threads, false).finish()
}

/// The statement loop behind [`parse_in_chunks`], [`parse_recovering`] and [`parse_stepping`];
/// with `record`, every turn of the loop is kept as a [`Step`].
fn parse_statements(
    text: &str,
    chunk_bytes: Option<usize>,
    threads: usize,
    record: bool,
) -> StatementParser<'_> {
    let mut parser = StatementParser {
        // Statement by statement throughout, the windows start as the whole text: the plain
        // algorithm the chunked one is tested against.
        window: chunk_bytes.map_or(usize::MAX / 4, |bytes| bytes.min(WINDOW_BYTES)),
        // Room for one statement a line, the usual layout: growing a vector of 200,000
        // statements by doubling would copy it several times over.
        ..StatementParser::new(
            text,
            WINDOW_BYTES,
            Vec::with_capacity(line_count(text)),
            record.then(Vec::new),
        )
    };
    // A byte-order mark, which some editors write, is not part of the text.
    let start = first_position(text);
    let Some(bytes) = chunk_bytes else {
        parser.one_by_one(start, text.len());
        return parser;
    };

    // The chunks are handed out one at a time to whichever thread is free, so that a thread
    // the system holds back does not hold up the others: the calling thread takes them from the
    // front and parses them straight into the statement list, the workers (none for a small
    // file) take them from the back, and when the two meet the workers' chunks are joined on in
    // order. A chunk that did not parse, or that an error's recovery entered, is read one
    // statement at a time from where the text before it ended.
    let mut bounds = Vec::new();
    let mut pos = start;
    while pos < text.len() {
        let end = chunk_end(text, pos + bytes);
        bounds.push((pos, end));
        pos = end;
    }
    // (next chunk from the front, end of the chunks not yet taken from the back)
    let claims = std::sync::Mutex::new((0usize, bounds.len()));
    let claim = |from_front: bool| {
        let mut c = claims.lock().unwrap_or_else(|e| e.into_inner());
        if c.0 >= c.1 {
            return None;
        }
        Some(if from_front {
            c.0 += 1;
            c.0 - 1
        } else {
            c.1 -= 1;
            c.1
        })
    };
    let mut pos = start;
    let mut taken: Vec<(usize, ChunkResult)> = Vec::new();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (1..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    while let Some(k) = claim(false) {
                        let (from, to) = bounds[k];
                        done.push((k, parse_chunk(text, from, to)));
                    }
                    done
                })
            })
            .collect();
        while let Some(k) = claim(true) {
            let (from, to) = bounds[k];
            if pos >= to {
                continue; // an error's recovery already read past this chunk
            }
            let before = (parser.statements.len(), parser.lower.diagnostics.len());
            pos = if pos == from && parser.chunk(from, to) {
                parser.record(from, to, before);
                to
            } else {
                parser.one_by_one(pos, to)
            };
        }
        for worker in workers {
            taken.extend(
                worker
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            );
        }
    });
    taken.sort_by_key(|(k, _)| *k);
    for (_, chunk) in taken {
        if pos >= chunk.end {
            continue;
        }
        match chunk.parsed {
            Some((statements, diagnostics)) if pos == chunk.start => {
                let before = (parser.statements.len(), parser.lower.diagnostics.len());
                parser.statements.extend(statements);
                parser.lower.diagnostics.extend(diagnostics);
                parser.record(chunk.start, chunk.end, before);
                pos = chunk.end;
            }
            _ => pos = parser.one_by_one(pos, chunk.end),
        }
    }
    parser
}

/// Parse one chunk on its own (on any thread).
fn parse_chunk(text: &str, start: usize, end: usize) -> ChunkResult {
    let statements = Vec::with_capacity(line_count(&text[start..end]));
    let mut parser = StatementParser::new(text, WINDOW_BYTES, statements, None);
    let parsed = parser
        .chunk(start, end)
        .then_some((parser.statements, parser.lower.diagnostics));
    ChunkResult { start, end, parsed }
}

fn line_count(text: &str) -> usize {
    text.bytes().filter(|&b| b == b'\n').count() + 1
}

struct StatementParser<'t> {
    text: &'t str,
    /// The first window `parse_window` tries.
    window: usize,
    lower: Lower,
    statements: Vec<Statement>,
    /// Every turn of the loop, when kept (for [`reparse`]).
    steps: Option<Vec<Step>>,
}

impl<'t> StatementParser<'t> {
    fn new(
        text: &'t str,
        window: usize,
        statements: Vec<Statement>,
        steps: Option<Vec<Step>>,
    ) -> Self {
        StatementParser {
            text,
            window,
            lower: Lower {
                base: 0,
                diagnostics: Vec::new(),
            },
            statements,
            steps,
        }
    }
}

/// One turn of the statement loop (or one chunk that parsed whole), as [`reparse`] needs it:
/// where it started, what it produced (the statements and diagnostics it appended, in order)
/// and how far its result depends on the text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Step {
    /// The first token of the turn (or the start of a chunk that parsed whole). The result of
    /// a turn depends on where it starts only through this token: from the end of the statement
    /// before it or from the token itself, pest skips the same whitespace and comments.
    pub start: usize,
    /// The furthest offset the turn read forwards, up to which its result may depend on the
    /// text: the end of its last pest window, the statement its error resynchronised at, the end
    /// of its chunk, or the end of the text. Every read stays on the line of `reach` (a window
    /// ends before a statement keyword, which is read to its end) or before it; backwards, no
    /// read goes before the line on which `start` lies.
    pub reach: usize,
    pub statements: u32,
    pub diagnostics: u32,
}

impl StatementParser<'_> {
    /// Keep a step that started at `start`, read up to `reach`, and appended everything past
    /// `before` (the lengths of the statement and diagnostic lists when it began).
    fn record(&mut self, start: usize, reach: usize, before: (usize, usize)) {
        let produced = (
            self.statements.len() - before.0,
            self.lower.diagnostics.len() - before.1,
        );
        if let Some(steps) = &mut self.steps {
            steps.push(Step {
                start,
                reach,
                statements: u32::try_from(produced.0).unwrap_or(u32::MAX),
                diagnostics: u32::try_from(produced.1).unwrap_or(u32::MAX),
            });
        }
    }

    fn finish(self) -> Result<Ast, Vec<Diagnostic>> {
        if self.lower.diagnostics.is_empty() {
            Ok(Ast {
                statements: self.statements,
            })
        } else {
            Err(self.lower.diagnostics)
        }
    }

    /// Parse `start..end` in one go; false (and nothing kept) if it does not parse.
    fn chunk(&mut self, start: usize, end: usize) -> bool {
        let Ok(pairs) = MeshParser::parse(Rule::chunk, &self.text[start..end]) else {
            return false;
        };
        self.lower.base = start;
        for pair in pairs {
            if pair.as_rule() != Rule::EOI {
                let statement = self.lower.statement(pair);
                self.statements.push(statement);
            }
        }
        true
    }

    /// Parse statement by statement from `pos` until the next one would start at or after
    /// `until`, reporting each syntax error and resynchronising after it. Returns where it
    /// stopped.
    fn one_by_one(&mut self, mut pos: usize, until: usize) -> usize {
        let text = self.text;
        loop {
            let start = skip_trivia(text, pos);
            if start >= until || start >= text.len() {
                return start;
            }
            match self.turn(pos, start) {
                Some(next) => pos = next,
                None => return text.len(),
            }
        }
    }

    /// One turn of the statement loop at `pos` (whose first token is at `start`, before the end
    /// of the text): a statement, or a syntax error and the resynchronisation after it, or the
    /// whitespace up to a window's end; kept as a [`Step`] when steps are kept. Returns where the
    /// next turn starts, or `None` if the text is done.
    fn turn(&mut self, pos: usize, start: usize) -> Option<usize> {
        let before = (self.statements.len(), self.lower.diagnostics.len());
        let (next, reach) = self.turn_inner(pos, start);
        self.record(start, reach, before);
        next
    }

    /// [`turn`](Self::turn) without the record; also returns the turn's reach.
    fn turn_inner(&mut self, pos: usize, start: usize) -> (Option<usize>, usize) {
        let text = self.text;
        let (result, window_end) = parse_window(text, Rule::next, pos, self.window);
        let mut reach = window_end;
        let error = match result {
            Ok(mut pairs) => match pairs.next() {
                Some(pair) if pair.as_rule() != Rule::EOI => {
                    let end = pos + pair.as_span().end();
                    // When something that cannot start a statement follows, parse again
                    // with the lookahead so that pest reports all that could have come
                    // instead.
                    let checked = if can_follow_a_statement(text, end) {
                        Ok(())
                    } else {
                        let (checked, checked_end) =
                            parse_window(text, Rule::next_checked, pos, self.window);
                        reach = reach.max(checked_end);
                        checked.map(|_| ())
                    };
                    match checked {
                        Ok(()) => {
                            self.lower.base = pos;
                            let statement = self.lower.statement(pair);
                            self.statements.push(statement);
                            return (Some(end), reach);
                        }
                        Err(error) => error,
                    }
                }
                // Only whitespace and comments up to the window's end.
                _ if window_end < text.len() => return (Some(window_end), reach),
                _ => return (None, text.len()),
            },
            Err(error) => error,
        };
        let at = (pos + error_offset(&error)).min(text.len());
        let positives = match &error.variant {
            pest::error::ErrorVariant::ParsingError { positives, .. } => positives.as_slice(),
            pest::error::ErrorVariant::CustomError { .. } => &[],
        };
        let diagnostic = syntax_error(text, start, at, positives);
        self.lower.diagnostics.push(diagnostic);
        match resync(text, start, at) {
            Some(next) => (Some(next), reach.max(next)),
            None => (None, text.len()),
        }
    }
}

/// pest's `rule` at `pos`, given as little of the text as yields the answer the whole rest
/// would. (pest's error constructor scans its input from the end, so handing it the rest of
/// a large file at every error would make a file full of errors quadratic.) The window ends
/// before a line that starts with a statement keyword, and grows until the answer does not
/// depend on what lies past it: a success (no statement reaches past such a line), or an
/// error before the window's end (pest would have tried, and failed, at the end otherwise).
/// Also returns where the window ended.
fn parse_window(
    text: &str,
    rule: Rule,
    pos: usize,
    first_window: usize,
) -> (
    Result<pest::iterators::Pairs<'_, Rule>, pest::error::Error<Rule>>,
    usize,
) {
    let mut size = first_window.max(1);
    loop {
        let end = chunk_end(text, pos.saturating_add(size));
        let result = MeshParser::parse(rule, &text[pos..end]);
        let decided = end >= text.len()
            || match &result {
                Ok(_) => true,
                Err(error) => pos + error_offset(error) < end,
            };
        if decided {
            return (result, end);
        }
        size *= 2;
    }
}

/// Where, from the start of the text pest was given, it gave up.
fn error_offset(error: &pest::error::Error<Rule>) -> usize {
    match error.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((p, _)) => p,
    }
}

/// True at the end of the text or before a statement keyword (after whitespace and comments):
/// the same test as the grammar's `&(statement_start | EOI)`, without a second parse.
fn can_follow_a_statement(text: &str, end: usize) -> bool {
    let next = skip_trivia(text, end);
    next >= text.len() || starts_statement(text, next)
}

// ---------------------------------------------------------------------------------------------
// Lowering: pest pairs to AST nodes. The grammar guarantees the shape of each pair, so the
// accessors below only skip punctuation and keywords; values are checked where they are read.

struct Lower {
    /// Offset of the text pest was given within the whole source.
    base: usize,
    diagnostics: Vec<Diagnostic>,
}

/// The meaningful children of a pair: punctuation and keyword tokens dropped.
fn parts(pair: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> + Clone {
    pair.into_inner().filter(|p| !is_token(p.as_rule()))
}

/// `items` mapped by `lower` into a vector of exactly their number. A growing vector ends with
/// up to twice the slots it needs (a surface's two items got four, a loop of five curves
/// eight), and a large model's syntax tree holds hundreds of thousands of these lists; counting
/// the pest pairs first is cheap (they are indexes into one token queue).
fn lower_exact<'i, T>(
    items: impl Iterator<Item = Pair<'i, Rule>> + Clone,
    lower: impl FnMut(Pair<'i, Rule>) -> T,
) -> Vec<T> {
    let mut out = Vec::with_capacity(items.clone().count());
    out.extend(items.map(lower));
    out
}

fn is_token(rule: Rule) -> bool {
    use Rule::*;
    matches!(
        rule,
        lparen
            | rparen
            | comma
            | arrow
            | lbrace
            | rbrace
            | kw_size
            | kw_scheme
            | kw_arc
            | kw_circle
            | kw_via
            | kw_center
            | kw_normal
            | kw_loop
            | kw_hole
            | kw_corners
            | kw_angle
            | kw_surfaces
    )
}

impl Lower {
    /// The pair's span in the whole source, without trailing whitespace and comments (pest
    /// includes the whitespace it skipped before an empty trailing repetition).
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        let start = self.base + s.start();
        Span::new(start, start + without_trailing_trivia(s.as_str()).len())
    }

    /// The span of an atomic pair (a name, a number, a keyword): pest skips no whitespace
    /// inside those, so its span needs no trimming.
    fn span_exact(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        Span::new(self.base + s.start(), self.base + s.end())
    }

    fn statement(&mut self, inner: Pair<'_, Rule>) -> Statement {
        let span = self.span(&inner);
        match inner.as_rule() {
            Rule::default_stmt => {
                let setting = first_part(inner);
                match setting.as_rule() {
                    Rule::default_size => Statement::DefaultSize {
                        size: self.number(first_part(setting)),
                        span,
                    },
                    _ => {
                        let (scheme, scheme_span) = self.scheme(first_part(setting));
                        Statement::DefaultScheme {
                            scheme,
                            scheme_span,
                            span,
                        }
                    }
                }
            }
            Rule::vertex_stmt => {
                let mut it = parts(inner);
                let name = self.name(next_pair(&mut it), "vertex");
                let position = self.point(next_pair(&mut it));
                Statement::Vertex(VertexDecl {
                    name,
                    position,
                    span,
                })
            }
            Rule::curve_stmt => Statement::Curve(self.curve(inner, span)),
            Rule::surface_stmt => Statement::Surface(self.surface(inner, span)),
            Rule::volume_stmt => Statement::Volume(self.volume(inner, span)),
            _ => Statement::Constrain(self.constrain(inner, span)),
        }
    }

    fn curve(&mut self, pair: Pair<'_, Rule>, span: Span) -> CurveDecl {
        let mut name = None;
        let mut from = None;
        let mut to = None;
        let mut shape = CurveShape::Line;
        // Exact capacity: the AST of a large model should not hold unused slots.
        let count = pair.clone().into_inner();
        let mut attrs =
            Vec::with_capacity(count.filter(|p| p.as_rule() == Rule::curve_attr).count());
        for part in parts(pair) {
            match part.as_rule() {
                Rule::curve_decl_name => name = Some(self.name(part, "curve")),
                Rule::start_vertex => from = Some(self.name(part, "vertex")),
                Rule::end_vertex => to = Some(self.name(part, "vertex")),
                Rule::curve_shape => shape = self.shape(first(part)),
                _ => attrs.push(self.curve_attr(part)),
            }
        }
        CurveDecl {
            name: name.unwrap_or_else(|| missing(span)),
            ends: from.zip(to),
            shape,
            attrs,
            span,
        }
    }

    fn shape(&mut self, pair: Pair<'_, Rule>) -> CurveShape {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut points = Vec::new();
        let mut sense = None;
        let mut normal = None;
        for part in parts(pair) {
            match part.as_rule() {
                Rule::point => points.push(self.point(part)),
                Rule::sense => {
                    let kw = first(part);
                    let s = if kw.as_rule() == Rule::kw_ccw {
                        Sense::Ccw
                    } else {
                        Sense::Cw
                    };
                    sense = Some((s, self.span(&kw)));
                }
                _ => normal = Some(self.point(first_part(part))),
            }
        }
        match rule {
            Rule::via => CurveShape::Via(Box::new(ViaShape { points, span })),
            _ => {
                let center = points.into_iter().next().unwrap_or(Point {
                    coords: Vec::new(),
                    span,
                });
                let round = Box::new(RoundShape {
                    center,
                    sense,
                    normal,
                    span,
                });
                if rule == Rule::arc {
                    CurveShape::Arc(round)
                } else {
                    CurveShape::Circle(round)
                }
            }
        }
    }

    fn curve_attr(&mut self, pair: Pair<'_, Rule>) -> CurveAttr {
        let span = self.span(&pair);
        // The attribute's keyword is a plain string in the grammar: read it from the text.
        let keyword = pair.as_str().get(..4).unwrap_or("even");
        let kind = match pair.into_inner().next() {
            None => CurveAttrKind::Even,
            Some(value) => {
                let n = self.number(value);
                match keyword {
                    "soft" => CurveAttrKind::Soft(n),
                    "hard" => CurveAttrKind::Hard(n),
                    "size" => CurveAttrKind::Size(n),
                    k if k.starts_with("min") => CurveAttrKind::Min(n),
                    _ => CurveAttrKind::Max(n),
                }
            }
        };
        CurveAttr { kind, span }
    }

    fn surface(&mut self, pair: Pair<'_, Rule>, span: Span) -> SurfaceDecl {
        let mut name = None;
        let mut scheme = None;
        let item_count = parts(pair.clone())
            .filter(|p| !matches!(p.as_rule(), Rule::surface_decl_name | Rule::scheme))
            .count();
        let mut items = Vec::with_capacity(item_count);
        for part in parts(pair) {
            match part.as_rule() {
                Rule::surface_decl_name => name = Some(self.name(part, "surface")),
                Rule::scheme => scheme = Some(self.scheme(part)),
                _ => items.push(self.surface_item(first(part))),
            }
        }
        SurfaceDecl {
            name: name.unwrap_or_else(|| missing(span)),
            scheme,
            items,
            span,
        }
    }

    fn surface_item(&mut self, pair: Pair<'_, Rule>) -> SurfaceItem {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        match rule {
            Rule::loop_item | Rule::hole_item => {
                let curves = lower_exact(parts(pair), |r| self.curve_ref(r));
                if rule == Rule::loop_item {
                    SurfaceItem::Loop { curves, span }
                } else {
                    SurfaceItem::Hole { curves, span }
                }
            }
            Rule::corners_item => SurfaceItem::Corners {
                vertices: lower_exact(parts(pair), |v| self.name(v, "vertex")),
                span,
            },
            _ => {
                let mut it = parts(pair);
                let vertex = self.name(next_pair(&mut it), "vertex");
                let degrees = self.number(next_pair(&mut it));
                SurfaceItem::Angle {
                    vertex,
                    degrees,
                    span,
                }
            }
        }
    }

    fn curve_ref(&mut self, pair: Pair<'_, Rule>) -> CurveRef {
        let span = self.span(&pair);
        let mut reversed = false;
        let mut name = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::minus => reversed = true,
                _ => name = Some(self.name(part, "curve")),
            }
        }
        CurveRef {
            name: name.unwrap_or_else(|| missing(span)),
            reversed,
            span,
        }
    }

    fn volume(&mut self, pair: Pair<'_, Rule>, span: Span) -> VolumeDecl {
        let mut name = None;
        let mut hexable = None;
        let mut surfaces = Vec::new();
        for part in parts(pair) {
            match part.as_rule() {
                Rule::volume_decl_name => name = Some(self.name(part, "volume")),
                Rule::kw_hexable => hexable = Some(self.span(&part)),
                _ => {
                    for s in parts(part) {
                        surfaces.push(self.name(s, "surface"));
                    }
                }
            }
        }
        VolumeDecl {
            name: name.unwrap_or_else(|| missing(span)),
            hexable,
            surfaces,
            span,
        }
    }

    fn constrain(&mut self, pair: Pair<'_, Rule>, span: Span) -> ConstrainDecl {
        let mut sums = Vec::new();
        let mut relation = (Relation::Even, span);
        for part in parts(pair) {
            match part.as_rule() {
                Rule::sum => sums.push(self.sum(part)),
                Rule::kw_even => relation = (Relation::Even, self.span(&part)),
                _ => {
                    let op = first(part);
                    let r = match op.as_rule() {
                        Rule::le => Relation::Le,
                        Rule::ge => Relation::Ge,
                        _ => Relation::Eq,
                    };
                    relation = (r, self.span(&op));
                }
            }
        }
        let mut sums = sums.into_iter();
        ConstrainDecl {
            lhs: sums.next().unwrap_or_default(),
            relation: relation.0,
            relation_span: relation.1,
            rhs: sums.next().unwrap_or_default(),
            span,
        }
    }

    fn sum(&mut self, pair: Pair<'_, Rule>) -> Vec<Term> {
        let mut terms = Vec::new();
        let mut sign: Option<(bool, Span)> = None;
        for part in pair.into_inner() {
            if part.as_rule() == Rule::sign {
                sign = Some((part.as_str() == "-", self.span(&part)));
                continue;
            }
            let mut span = self.span(&part);
            let negative = match sign.take() {
                Some((negative, sign_span)) => {
                    span = sign_span.to(span);
                    negative
                }
                None => false,
            };
            let mut coefficient = if negative { -1 } else { 1 };
            let mut curve = None;
            for piece in part.into_inner() {
                if piece.as_rule() == Rule::coefficient {
                    coefficient = self.coefficient(&piece, negative);
                } else {
                    curve = Some(self.name(piece, "curve"));
                }
            }
            terms.push(Term {
                coefficient,
                curve,
                span,
            });
        }
        terms
    }

    /// An integer coefficient or constant, sign applied; E0108 when it is not an integer
    /// written in digits or does not fit in an `i64`.
    fn coefficient(&mut self, pair: &Pair<'_, Rule>, negative: bool) -> i64 {
        let text = pair.as_str();
        let span = self.span(pair);
        if text.len() > MAX_NUMBER_CHARS {
            self.diagnostics
                .push(too_many_digits(Code::E0108, text, span));
            return 0;
        }
        if !text.bytes().all(|b| b.is_ascii_digit()) {
            self.diagnostics.push(
                Diagnostic::at(
                    Code::E0108,
                    format!("constraint coefficient `{text}` is not an integer"),
                    span,
                    "coefficients and constants are whole numbers",
                )
                .with_help("write a whole number in digits, e.g. `2 top` or `+ 10`"),
            );
            return 0;
        }
        let magnitude: i128 = text.parse().unwrap_or(i128::MAX);
        let value = if negative { -magnitude } else { magnitude };
        match i64::try_from(value) {
            Ok(v) => v,
            Err(_) => {
                self.diagnostics.push(
                    Diagnostic::at(
                        Code::E0108,
                        format!("constraint coefficient `{text}` is too large"),
                        span,
                        "does not fit in a 64-bit integer",
                    )
                    .with_help(format!(
                        "use a whole number between {} and {}",
                        i64::MIN,
                        i64::MAX
                    )),
                );
                0
            }
        }
    }

    fn scheme(&self, pair: Pair<'_, Rule>) -> (Scheme, Span) {
        let span = self.span(&pair);
        let scheme = match first(pair).as_rule() {
            Rule::kw_map => Scheme::Map,
            Rule::kw_submap => Scheme::Submap,
            Rule::kw_triangle => Scheme::Triangle,
            Rule::kw_pave => Scheme::Pave,
            _ => Scheme::Auto,
        };
        (scheme, span)
    }

    fn point(&mut self, pair: Pair<'_, Rule>) -> Point {
        let span = self.span(&pair);
        // `(`, then a number and a `,` or `)` for each coordinate.
        let mut coords = Vec::with_capacity(pair.clone().into_inner().len() / 2);
        coords.extend(parts(pair).map(|n| self.number(n)));
        Point { coords, span }
    }

    /// A numeric literal; E0102 when it does not fit in a 64-bit float (`1e400`) or is so small
    /// that it would silently become zero (`1e-400`).
    fn number(&mut self, pair: Pair<'_, Rule>) -> Number {
        let text = pair.as_str();
        let span = self.span_exact(&pair);
        if text.len() > MAX_NUMBER_CHARS {
            self.diagnostics
                .push(too_many_digits(Code::E0102, text, span));
            return Number {
                value: f64::NAN,
                text: abbreviate(text).into(),
                span,
            };
        }
        // The grammar only admits literals Rust's float parser accepts; NaN marks the impossible.
        let value: f64 = text.parse().unwrap_or(f64::NAN);
        let mantissa = text.split(['e', 'E']).next().unwrap_or("");
        let underflow = value == 0.0 && mantissa.bytes().any(|b| matches!(b, b'1'..=b'9'));
        if !value.is_finite() || underflow {
            let (message, label, help) = if underflow {
                (
                    format!("number `{text}` is too small to represent"),
                    "would round to zero",
                    "write 0, or a number above 1e-300 in magnitude",
                )
            } else {
                (
                    format!("number `{text}` is out of range"),
                    "too large for a 64-bit float",
                    "write a number below 1e308 in magnitude",
                )
            };
            let d = Diagnostic::at(Code::E0102, message, span, label).with_help(help);
            self.diagnostics.push(d);
        }
        Number {
            value,
            text: text.into(),
            span,
        }
    }

    /// A name; E0103 when it is a keyword (the grammar lets keywords through where nothing
    /// else could follow, so that this gets its own message).
    fn name(&mut self, pair: Pair<'_, Rule>, kind: &str) -> Ident {
        let name = pair.as_str();
        let span = self.span_exact(&pair);
        if name.len() > MAX_NAME_BYTES {
            self.diagnostics.push(
                Diagnostic::at(
                    Code::E0110,
                    format!(
                        "{kind} name `{}` is {} bytes long, more than the {MAX_NAME_BYTES} meshc allows",
                        abbreviate(name),
                        name.len()
                    ),
                    span,
                    "name too long",
                )
                .with_help(format!("use a name of at most {MAX_NAME_BYTES} letters, digits and `_`")),
            );
            return Ident {
                name: abbreviate(name).into(),
                span,
            };
        }
        if is_keyword(name) {
            self.diagnostics.push(
                Diagnostic::at(
                    Code::E0103,
                    format!("keyword `{name}` used as a {kind} name"),
                    span,
                    format!("`{name}` is a keyword"),
                )
                .with_help(format!("rename it, e.g. `{name}_1`")),
            );
        }
        Ident {
            name: name.into(),
            span,
        }
    }
}

/// E0102 (a number) or E0108 (a coefficient) for a literal longer than [`MAX_NUMBER_CHARS`]:
/// no float or integer meshc can use needs that many characters.
fn too_many_digits(code: Code, text: &str, span: Span) -> Diagnostic {
    Diagnostic::at(
        code,
        format!(
            "number `{}` has {} characters, more than the {MAX_NUMBER_CHARS} meshc reads",
            abbreviate(text),
            text.len()
        ),
        span,
        "number literal too long",
    )
    .with_help("write the number with fewer digits, e.g. `1.5e30` instead of 1 and thirty zeros")
}

// Pair accessors. The grammar fixes how many children each rule has, so a missing child would be
// a mismatch between the grammar and this file (a bug, caught by the tests), never bad input.

fn first(pair: Pair<'_, Rule>) -> Pair<'_, Rule> {
    pair.into_inner()
        .next()
        .expect("the grammar gives this rule a child")
}

fn first_part(pair: Pair<'_, Rule>) -> Pair<'_, Rule> {
    parts(pair)
        .next()
        .expect("the grammar gives this rule a child")
}

fn next_pair<'i>(it: &mut impl Iterator<Item = Pair<'i, Rule>>) -> Pair<'i, Rule> {
    it.next()
        .expect("the grammar gives this rule a fixed number of children")
}

fn missing(span: Span) -> Ident {
    Ident {
        name: Default::default(),
        span,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Label;
    use crate::syntax::grammar::KEYWORDS;

    fn parse_ok(text: &str) -> Vec<Statement> {
        match parse(&Source::new("t.mesh", text)) {
            Ok(ast) => ast.statements,
            Err(d) => panic!("unexpected diagnostics for {text:?}: {d:#?}"),
        }
    }

    fn parse_err(text: &str) -> Vec<Diagnostic> {
        match parse(&Source::new("t.mesh", text)) {
            Ok(ast) => panic!("expected errors for {text:?}, got {ast:#?}"),
            Err(d) => d,
        }
    }

    fn only_error(text: &str) -> Diagnostic {
        let mut d = parse_err(text);
        assert_eq!(d.len(), 1, "{d:#?}");
        d.remove(0)
    }

    /// The span of the `nth` (0-based) occurrence of `needle` in `text`.
    fn span_of(text: &str, needle: &str, nth: usize) -> Span {
        let start = text
            .match_indices(needle)
            .nth(nth)
            .unwrap_or_else(|| panic!("`{needle}` #{nth} not in {text:?}"))
            .0;
        Span::new(start, start + needle.len())
    }

    /// The span of the `nth` (0-based) occurrence of `word` as a whole token (`a` is not found
    /// inside `map`).
    fn word_of(text: &str, word: &str, nth: usize) -> Span {
        let word_char = |c: Option<char>| c.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_');
        let start = text
            .match_indices(word)
            .map(|(i, _)| i)
            .filter(|&i| {
                !word_char(text[..i].chars().next_back())
                    && !word_char(text[i + word.len()..].chars().next())
            })
            .nth(nth)
            .unwrap_or_else(|| panic!("word `{word}` #{nth} not in {text:?}"));
        Span::new(start, start + word.len())
    }

    fn ident(text: &str, name: &str, nth: usize) -> Ident {
        Ident {
            name: name.into(),
            span: word_of(text, name, nth),
        }
    }

    fn num(text: &str, literal: &str, nth: usize, value: f64) -> Number {
        Number {
            value,
            text: literal.into(),
            span: word_of(text, literal, nth),
        }
    }

    // --- statements -------------------------------------------------------------------------

    #[test]
    fn empty_and_comment_only_files_parse_to_nothing() {
        assert!(parse_ok("").is_empty());
        assert!(parse_ok("  \n\t# just a comment\n# another").is_empty());
        assert!(parse_ok("\u{feff}# a byte-order mark is whitespace\n").is_empty());
    }

    #[test]
    fn default_statements() {
        let t = "default size 0.5\ndefault scheme pave # trailing comment\n";
        assert_eq!(
            parse_ok(t),
            vec![
                Statement::DefaultSize {
                    size: num(t, "0.5", 0, 0.5),
                    span: Span::new(0, 16),
                },
                Statement::DefaultScheme {
                    scheme: Scheme::Pave,
                    scheme_span: Span::new(32, 36),
                    span: Span::new(17, 36),
                },
            ]
        );
    }

    #[test]
    fn vertex_2d_and_3d_with_signed_and_exponent_numbers() {
        let t = "vertex a (0, -1.5e-3)\nvertex b_2 ( +4 ,0,1E2 )";
        let s = parse_ok(t);
        assert_eq!(
            s[0],
            Statement::Vertex(VertexDecl {
                name: Ident {
                    name: "a".into(),
                    span: Span::new(7, 8)
                },
                position: Point {
                    coords: vec![num(t, "0", 0, 0.0), num(t, "-1.5e-3", 0, -1.5e-3)],
                    span: Span::new(9, 21),
                },
                span: Span::new(0, 21),
            })
        );
        let Statement::Vertex(b) = &s[1] else {
            panic!("{s:?}")
        };
        assert_eq!(b.name, ident(t, "b_2", 0));
        let values: Vec<f64> = b.position.coords.iter().map(|n| n.value).collect();
        assert_eq!(values, vec![4.0, 0.0, 100.0]);
        assert_eq!(b.position.coords[0].text, "+4");
        assert_eq!(b.position.span, span_of(t, "( +4 ,0,1E2 )", 0));
        assert_eq!(b.span, Span::new(22, t.len()));
    }

    #[test]
    fn straight_curve_with_every_attribute_in_any_order() {
        let t = "curve seam e -> f max 40 even soft 7.5 min 0 size 0.1 hard 2";
        let s = parse_ok(t);
        let Statement::Curve(c) = &s[0] else {
            panic!("{s:?}")
        };
        assert_eq!(c.name, ident(t, "seam", 0));
        assert_eq!(c.ends, Some((ident(t, "e", 0), ident(t, "f", 0))));
        assert_eq!(c.shape, CurveShape::Line);
        assert_eq!(c.span, Span::new(0, t.len()));
        let attrs: Vec<(CurveAttrKind, Span)> =
            c.attrs.iter().map(|a| (a.kind.clone(), a.span)).collect();
        assert_eq!(
            attrs,
            vec![
                (
                    CurveAttrKind::Max(num(t, "40", 0, 40.0)),
                    span_of(t, "max 40", 0)
                ),
                (CurveAttrKind::Even, span_of(t, "even", 0)),
                (
                    CurveAttrKind::Soft(num(t, "7.5", 0, 7.5)),
                    span_of(t, "soft 7.5", 0)
                ),
                (
                    CurveAttrKind::Min(num(t, "0", 0, 0.0)),
                    span_of(t, "min 0", 0)
                ),
                (
                    CurveAttrKind::Size(num(t, "0.1", 0, 0.1)),
                    span_of(t, "size 0.1", 0)
                ),
                (
                    CurveAttrKind::Hard(num(t, "2", 0, 2.0)),
                    span_of(t, "hard 2", 0)
                ),
            ]
        );
    }

    #[test]
    fn curve_without_geometry() {
        let t = "curve free soft 3\ncurve bare";
        let s = parse_ok(t);
        let Statement::Curve(free) = &s[0] else {
            panic!("{s:?}")
        };
        assert_eq!(free.ends, None);
        assert_eq!(free.span, Span::new(0, 17));
        assert_eq!(free.attrs.len(), 1);
        let Statement::Curve(bare) = &s[1] else {
            panic!("{s:?}")
        };
        assert_eq!(bare.name, ident(t, "bare", 0));
        assert!(bare.ends.is_none() && bare.attrs.is_empty());
        assert_eq!(bare.span, span_of(t, "curve bare", 0));
    }

    #[test]
    fn arcs_with_sense_and_normal_in_either_order() {
        let t = "curve t c -> d arc center (2, 3)\n\
                 curve u c -> d arc center (2, 3) ccw normal (0, 0, 1) hard 4\n\
                 curve v c -> d arc center (2, 3) normal (0, 0, -1) cw";
        let s = parse_ok(t);
        let shapes: Vec<&CurveShape> = s
            .iter()
            .map(|st| match st {
                Statement::Curve(c) => &c.shape,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(
            *shapes[0],
            CurveShape::Arc(Box::new(RoundShape {
                center: Point {
                    coords: vec![num(t, "2", 0, 2.0), num(t, "3", 0, 3.0)],
                    span: span_of(t, "(2, 3)", 0),
                },
                sense: None,
                normal: None,
                span: span_of(t, "arc center (2, 3)", 0),
            }))
        );
        let CurveShape::Arc(round) = shapes[1] else {
            panic!()
        };
        let RoundShape {
            sense,
            normal,
            span,
            ..
        } = &**round;
        assert_eq!(*sense, Some((Sense::Ccw, span_of(t, "ccw", 0))));
        assert_eq!(
            normal.as_ref().map(|p| p.span),
            Some(span_of(t, "(0, 0, 1)", 0))
        );
        assert_eq!(
            *span,
            span_of(t, "arc center (2, 3) ccw normal (0, 0, 1)", 0)
        );
        let CurveShape::Arc(round) = shapes[2] else {
            panic!()
        };
        let RoundShape { sense, normal, .. } = &**round;
        assert_eq!(*sense, Some((Sense::Cw, span_of(t, "cw", 1))));
        let z: Vec<f64> = normal
            .as_ref()
            .map_or(vec![], |p| p.coords.iter().map(|n| n.value).collect());
        assert_eq!(z, vec![0.0, 0.0, -1.0]);
        let Statement::Curve(u) = &s[1] else { panic!() };
        assert_eq!(u.attrs[0].span, span_of(t, "hard 4", 0));
    }

    #[test]
    fn circle_and_via_polyline() {
        let t =
            "curve rim e -> e circle center (0, 0) cw\ncurve w d -> a via (1, 2) (0.5, 1) soft 2";
        let s = parse_ok(t);
        let Statement::Curve(rim) = &s[0] else {
            panic!()
        };
        assert_eq!(
            rim.shape,
            CurveShape::Circle(Box::new(RoundShape {
                center: Point {
                    coords: vec![num(t, "0", 0, 0.0), num(t, "0", 1, 0.0)],
                    span: span_of(t, "(0, 0)", 0),
                },
                sense: Some((Sense::Cw, span_of(t, "cw", 0))),
                normal: None,
                span: span_of(t, "circle center (0, 0) cw", 0),
            }))
        );
        assert_eq!(rim.ends, Some((ident(t, "e", 0), ident(t, "e", 1))));
        let Statement::Curve(w) = &s[1] else { panic!() };
        let CurveShape::Via(via) = &w.shape else {
            panic!("{w:?}")
        };
        let ViaShape { points, span } = &**via;
        assert_eq!(*span, span_of(t, "via (1, 2) (0.5, 1)", 0));
        let spans: Vec<Span> = points.iter().map(|p| p.span).collect();
        assert_eq!(
            spans,
            vec![span_of(t, "(1, 2)", 0), span_of(t, "(0.5, 1)", 0)]
        );
        assert_eq!(w.attrs.len(), 1);
    }

    #[test]
    fn surface_with_every_item() {
        let t = "surface plate submap {\n  loop bottom -right top\n  hole h1 h2\n  hole h3\n  \
                 corners a c\n  angle b 90 # reflex\n}";
        let s = parse_ok(t);
        let Statement::Surface(p) = &s[0] else {
            panic!()
        };
        assert_eq!(p.name, ident(t, "plate", 0));
        assert_eq!(p.scheme, Some((Scheme::Submap, span_of(t, "submap", 0))));
        assert_eq!(p.span, Span::new(0, t.len()));
        let r = |name: &str, reversed: bool, text: &str| CurveRef {
            name: ident(t, name, 0),
            reversed,
            span: span_of(t, text, 0),
        };
        assert_eq!(
            p.items,
            vec![
                SurfaceItem::Loop {
                    curves: vec![
                        r("bottom", false, "bottom"),
                        r("right", true, "-right"),
                        r("top", false, "top"),
                    ],
                    span: span_of(t, "loop bottom -right top", 0),
                },
                SurfaceItem::Hole {
                    curves: vec![r("h1", false, "h1"), r("h2", false, "h2")],
                    span: span_of(t, "hole h1 h2", 0),
                },
                SurfaceItem::Hole {
                    curves: vec![r("h3", false, "h3")],
                    span: span_of(t, "hole h3", 0),
                },
                SurfaceItem::Corners {
                    vertices: vec![ident(t, "a", 0), ident(t, "c", 0)],
                    span: span_of(t, "corners a c", 0),
                },
                SurfaceItem::Angle {
                    vertex: ident(t, "b", 0),
                    degrees: num(t, "90", 0, 90.0),
                    span: span_of(t, "angle b 90", 0),
                },
            ]
        );
    }

    #[test]
    fn surface_without_scheme_and_every_scheme_word() {
        let t = "surface d { loop rim }";
        let Statement::Surface(d) = &parse_ok(t)[0] else {
            panic!()
        };
        assert_eq!(d.scheme, None);
        for (word, scheme) in [
            ("map", Scheme::Map),
            ("submap", Scheme::Submap),
            ("triangle", Scheme::Triangle),
            ("pave", Scheme::Pave),
            ("auto", Scheme::Auto),
        ] {
            let t = format!("surface s {word} {{ loop a }}");
            let Statement::Surface(s) = &parse_ok(&t)[0] else {
                panic!()
            };
            assert_eq!(s.scheme, Some((scheme, Span::new(10, 10 + word.len()))));
            assert_eq!(scheme.as_str(), word);
        }
    }

    #[test]
    fn volume_hexable_and_plain() {
        let t = "volume box hexable { surfaces a b\n surfaces c }\nvolume v {surfaces s}";
        let s = parse_ok(t);
        assert_eq!(
            s[0],
            Statement::Volume(VolumeDecl {
                name: ident(t, "box", 0),
                hexable: Some(span_of(t, "hexable", 0)),
                surfaces: vec![ident(t, "a", 0), ident(t, "b", 0), ident(t, "c", 0)],
                span: span_of(t, "volume box hexable { surfaces a b\n surfaces c }", 0),
            })
        );
        let Statement::Volume(v) = &s[1] else {
            panic!()
        };
        assert_eq!(v.hexable, None);
        assert_eq!(v.surfaces, vec![ident(t, "s", 0)]);
    }

    fn term(
        t: &str,
        coefficient: i64,
        curve: Option<(&str, usize)>,
        text: &str,
        nth: usize,
    ) -> Term {
        Term {
            coefficient,
            curve: curve.map(|(name, n)| ident(t, name, n)),
            span: span_of(t, text, nth),
        }
    }

    #[test]
    fn constraints_with_coefficients_constants_and_signs() {
        let t = "constrain top + right = bottom + 2";
        assert_eq!(
            parse_ok(t)[0],
            Statement::Constrain(ConstrainDecl {
                lhs: vec![
                    term(t, 1, Some(("top", 0)), "top", 0),
                    term(t, 1, Some(("right", 0)), "+ right", 0),
                ],
                relation: Relation::Eq,
                relation_span: span_of(t, "=", 0),
                rhs: vec![
                    term(t, 1, Some(("bottom", 0)), "bottom", 0),
                    term(t, 2, None, "+ 2", 0),
                ],
                span: Span::new(0, t.len()),
            })
        );
        let t = "constrain -4 <= 3 a - 2 b -c";
        let Statement::Constrain(c) = &parse_ok(t)[0] else {
            panic!()
        };
        assert_eq!(c.lhs, vec![term(t, -4, None, "-4", 0)]);
        assert_eq!(
            (c.relation, c.relation_span),
            (Relation::Le, span_of(t, "<=", 0))
        );
        assert_eq!(
            c.rhs,
            vec![
                term(t, 3, Some(("a", 0)), "3 a", 0),
                term(t, -2, Some(("b", 0)), "- 2 b", 0),
                term(t, -1, Some(("c", 0)), "-c", 0),
            ]
        );
        let t = "constrain 2 top >= left";
        let Statement::Constrain(c) = &parse_ok(t)[0] else {
            panic!()
        };
        assert_eq!(c.relation, Relation::Ge);
        assert_eq!(c.lhs, vec![term(t, 2, Some(("top", 0)), "2 top", 0)]);
    }

    #[test]
    fn even_constraint_has_an_empty_right_side() {
        let t = "constrain a1 + a2 + a3 even";
        let Statement::Constrain(c) = &parse_ok(t)[0] else {
            panic!()
        };
        assert_eq!(c.relation, Relation::Even);
        assert_eq!(c.relation_span, span_of(t, "even", 0));
        assert_eq!(c.lhs.len(), 3);
        assert!(c.rhs.is_empty());
        assert_eq!(c.span, Span::new(0, t.len()));
    }

    #[test]
    fn extreme_coefficients_fit_exactly() {
        let t = "constrain -9223372036854775808 a + 9223372036854775807 b = 0";
        let Statement::Constrain(c) = &parse_ok(t)[0] else {
            panic!()
        };
        let k: Vec<i64> = c.lhs.iter().map(|t| t.coefficient).collect();
        assert_eq!(k, vec![i64::MIN, i64::MAX]);
    }

    #[test]
    fn statements_need_no_separators_and_names_may_contain_keywords() {
        let t = "vertex a(0,0)vertex softer (1,1) curve curve_1 a->softer curve mapped";
        let s = parse_ok(t);
        assert_eq!(s.len(), 4);
        let Statement::Curve(c) = &s[2] else { panic!() };
        assert_eq!(c.name, ident(t, "curve_1", 0));
        assert_eq!(c.ends, Some((ident(t, "a", 1), ident(t, "softer", 1))));
        let Statement::Curve(c) = &s[3] else { panic!() };
        assert_eq!(c.name.name, "mapped");
    }

    #[test]
    fn statement_spans_exclude_trailing_whitespace_and_comments() {
        let t = "  vertex a (0, 0)   # here\n\n";
        assert_eq!(parse_ok(t)[0].span(), Span::new(2, 17));
    }

    // --- errors -----------------------------------------------------------------------------

    #[test]
    fn e0102_number_out_of_range() {
        let t = "vertex a (1e400, 0)";
        let d = only_error(t);
        assert_eq!(d.code, Code::E0102);
        assert_eq!(d.message, "number `1e400` is out of range");
        assert_eq!(
            d.primary,
            Label::new(span_of(t, "1e400", 0), "too large for a 64-bit float")
        );
        assert_eq!(
            d.help.as_deref(),
            Some("write a number below 1e308 in magnitude")
        );
        let d = only_error("curve c soft -1E999");
        assert_eq!((d.code, d.primary.span), (Code::E0102, Span::new(13, 19)));
        let d = only_error("default size 1e-400");
        assert_eq!(d.message, "number `1e-400` is too small to represent");
        assert_eq!(d.primary.message.as_deref(), Some("would round to zero"));
        assert_eq!(d.primary.span, Span::new(13, 19));
        // zero written with an exponent is just zero
        parse_ok("vertex z (0e-400, 0.0e5)");
    }

    #[test]
    fn e0103_keyword_used_as_a_name() {
        let t = "vertex curve (0,0)";
        let d = only_error(t);
        assert_eq!(d.code, Code::E0103);
        assert_eq!(d.message, "keyword `curve` used as a vertex name");
        assert_eq!(
            d.primary,
            Label::new(Span::new(7, 12), "`curve` is a keyword")
        );
        assert_eq!(d.help.as_deref(), Some("rename it, e.g. `curve_1`"));

        let d = only_error("curve loop a -> b");
        assert_eq!(d.message, "keyword `loop` used as a curve name");
        assert_eq!(d.primary.span, Span::new(6, 10));
        assert_eq!(d.help.as_deref(), Some("rename it, e.g. `loop_1`"));

        // in every place a name goes, and the rest of the statement is still read
        let t = "curve c map -> hole\nsurface map { loop soft -max b corners auto angle cw 90 }\n\
                 volume hexable { surfaces min }\nconstrain size + 2 arc = 3";
        let d = parse_err(t);
        let got: Vec<(&str, &str)> = d
            .iter()
            .map(|d| {
                assert_eq!(d.code, Code::E0103, "{d:?}");
                (&t[d.primary.span.range()], d.message.as_str())
            })
            .collect();
        assert_eq!(
            got,
            vec![
                ("map", "keyword `map` used as a vertex name"),
                ("hole", "keyword `hole` used as a vertex name"),
                ("map", "keyword `map` used as a surface name"),
                ("soft", "keyword `soft` used as a curve name"),
                ("max", "keyword `max` used as a curve name"),
                ("auto", "keyword `auto` used as a vertex name"),
                ("cw", "keyword `cw` used as a vertex name"),
                ("hexable", "keyword `hexable` used as a volume name"),
                ("min", "keyword `min` used as a surface name"),
                ("size", "keyword `size` used as a curve name"),
                ("arc", "keyword `arc` used as a curve name"),
            ]
        );
    }

    #[test]
    fn every_keyword_is_rejected_as_a_name() {
        // That the list is the grammar's is `grammar`'s test.
        for kw in KEYWORDS {
            let d = only_error(&format!("vertex {kw} (0, 0)"));
            assert_eq!(d.code, Code::E0103, "{kw}");
            assert_eq!(d.primary.span, Span::new(7, 7 + kw.len()));
            parse_ok(&format!("vertex {kw}x (0, 0)"));
        }
    }

    #[test]
    fn e0104_unclosed_block_at_end_of_file() {
        let t = "surface s map { loop a b c\n";
        let d = only_error(t);
        assert_eq!(d.code, Code::E0104);
        assert_eq!(d.message, "unclosed `{` in surface `s`");
        assert_eq!(
            d.primary,
            Label::new(Span::new(14, 15), "this `{` is never closed")
        );
        assert_eq!(
            d.secondary,
            vec![Label::new(Span::new(26, 26), "file ends here")]
        );
        assert_eq!(d.help.as_deref(), Some("add `}` to close surface `s`"));
    }

    #[test]
    fn e0104_unclosed_block_before_the_next_statement_then_parsing_goes_on() {
        let t = "volume v { surfaces a b\n# note\nvertex x (0, 0)\nvertex y (1e400, 0)\n";
        let d = parse_err(t);
        assert_eq!(d.len(), 2, "{d:#?}");
        assert_eq!(d[0].code, Code::E0104);
        assert_eq!(d[0].message, "unclosed `{` in volume `v`");
        assert_eq!(d[0].primary.span, span_of(t, "{", 0));
        assert_eq!(
            d[0].secondary,
            vec![Label::new(
                span_of(t, "vertex", 0),
                "the next statement starts here, inside the volume"
            )]
        );
        assert_eq!(d[1].code, Code::E0102);
    }

    #[test]
    fn closed_blocks_and_comments_with_braces_are_not_unclosed() {
        let t = "surface s { # } not a brace\n loop a b\n";
        assert_eq!(only_error(t).code, Code::E0104);
        let d = only_error("surface s { loop a } }");
        assert_eq!(d.code, Code::E0101);
        assert_eq!(d.message, "expected a new statement, found `}`");
    }

    #[test]
    fn e0101_stray_token_points_at_the_token() {
        let t = "vertex a (0, 0)\n   @ vertex b (1, 1)\nvertex c (2, 2)";
        let d = only_error(t);
        assert_eq!(d.code, Code::E0101);
        assert_eq!(d.message, "expected a new statement, found `@`");
        assert_eq!(d.primary, Label::new(Span::new(19, 20), "unexpected `@`"));
        assert_eq!(
            d.help.as_deref(),
            Some(
                "every statement starts with a keyword: `vertex`, `curve`, `surface`, `volume`, \
                 `constrain` or `default`"
            )
        );
        let d = only_error("@");
        assert_eq!(
            d.message,
            "expected a statement (`vertex`, `curve`, `surface`, `volume`, `constrain` or \
             `default`), found `@`"
        );
    }

    #[test]
    fn e0101_missing_arrow() {
        let t = "curve c a   b";
        let d = only_error(t);
        assert_eq!(d.message, "expected `->` and the end vertex, found `b`");
        assert_eq!(
            d.primary.span,
            Span::new(12, 13),
            "caret on `b`, not the spaces"
        );
        assert_eq!(
            d.help.as_deref(),
            Some("a curve with geometry is written `curve NAME FROM -> TO`, e.g. `curve bottom a -> b`")
        );
    }

    #[test]
    fn e0101_bad_scheme_word_suggests_the_nearest() {
        let t = "surface s mapp { loop a }";
        let d = only_error(t);
        assert_eq!(
            d.message,
            "expected a scheme (`map`, `submap`, `triangle`, `pave` or `auto`) or `{`, found `mapp`"
        );
        assert_eq!(d.primary.span, span_of(t, "mapp", 0));
        assert_eq!(d.help.as_deref(), Some("did you mean `map`?"));
        let d = only_error("surface s quads { loop a }");
        assert_eq!(
            d.help.as_deref(),
            Some(
                "write `map`, `submap`, `triangle`, `pave` or `auto` after the surface name, \
                 or none for the default scheme"
            )
        );
    }

    #[test]
    fn e0101_curve_attribute_expected() {
        let t = "curve c a -> b sfot 4";
        let d = only_error(t);
        assert_eq!(
            d.message,
            "expected a shape (`arc`, `circle` or `via`), a curve attribute such as `soft 4` \
             or a new statement, found `sfot`"
        );
        assert_eq!(d.help.as_deref(), Some("did you mean `soft`?"));
        let d = only_error("curve c 4");
        assert_eq!(
            d.message,
            "expected the start vertex, a curve attribute such as `soft 4` or a new statement, \
             found `4`"
        );
    }

    #[test]
    fn e0101_keyword_where_a_name_must_be_gets_a_note() {
        let t = "curve c a -> arc center (0, 0)";
        let d = only_error(t);
        assert_eq!(d.message, "expected the end vertex, found keyword `arc`");
        assert_eq!(d.primary.span, span_of(t, "arc", 0));
        assert_eq!(
            d.notes,
            vec!["`arc` is a keyword, so it cannot be used as a name"]
        );
    }

    #[test]
    fn e0101_at_the_start_of_a_later_line_also_shows_where_the_statement_stopped() {
        let t = "vertex q (1, 2\n\n# c\nvertex r (1, 2)";
        let d = only_error(t);
        assert_eq!(
            d.message,
            "expected `,` and the next coordinate or `)`, found keyword `vertex`"
        );
        assert_eq!(d.primary.span, span_of(t, "vertex", 1));
        assert_eq!(
            d.secondary,
            vec![Label::new(Span::new(13, 14), "the statement stops here")]
        );
    }

    #[test]
    fn e0101_misspelt_statement_after_a_complete_one_is_not_called_unfinished() {
        let t = "curve c a -> b hard 2\nvertx d (4, 2)";
        let d = only_error(t);
        assert_eq!(
            d.message,
            "expected a curve attribute such as `soft 4` or a new statement, found `vertx`"
        );
        assert_eq!(d.primary.span, span_of(t, "vertx", 0));
        assert!(d.secondary.is_empty(), "{d:?}");
        assert_eq!(d.help.as_deref(), Some("did you mean `vertex`?"));
    }

    #[test]
    fn e0101_at_end_of_file() {
        let t = "constrain a + b  # no relation\n";
        let d = only_error(t);
        assert_eq!(
            d.message,
            "expected `+`, `-`, a comparison (`=`, `<=` or `>=`) or `even`, found end of file"
        );
        assert_eq!(d.primary, Label::new(Span::new(30, 30), "file ends here"));
    }

    #[test]
    fn e0101_messages_for_other_places() {
        let cases = [
            ("vertex a 0, 0)", "expected coordinates such as `(0, 0)`, found `0`"),
            ("vertex a (0)", "expected `,` and the next coordinate, found `)`"),
            ("vertex a (0, 0, 0, 0)", "expected `)`, found `,`"),
            ("vertex (0, 0)", "expected a vertex name, found `(`"),
            ("vertex 1a (0, 0)", "expected a vertex name, found `1a`"),
            ("default", "expected `size` or `scheme`, found end of file"),
            ("curve c a -> b arc (0, 0)", "expected `center (x, y)`, found `(`"),
            (
                "curve c a -> b arc center (0, 0) up",
                "expected `ccw` or `cw`, `normal (x, y, z)`, a curve attribute such as `soft 4`, \
                 or a new statement, found `up`",
            ),
            ("curve c a -> b via", "expected coordinates such as `(0, 0)`, found end of file"),
            ("curve c a -> b hard", "expected a number, found end of file"),
            ("curve c a -> b soft x", "expected a number, found `x`"),
            ("surface s map loop a }", "expected `{`, found keyword `loop`"),
            (
                "surface s { lop a }",
                "expected a surface item (`loop`, `hole`, `corners` or `angle`) or `}`, found `lop`",
            ),
            ("surface s { loop }", "expected a curve name, found `}`"),
            ("surface s { loop - }", "expected a curve name, found `}`"),
            ("surface s { loop -1 }", "expected a curve name, found `1`"),
            ("surface s { angle b }", "expected a number, found `}`"),
            ("volume v surfaces a", "expected `hexable` or `{`, found keyword `surfaces`"),
            ("volume v { }", "expected `surfaces` and the surface names, found `}`"),
            ("constrain = 2", "expected a term such as `top`, `2 top` or `4`, found `=`"),
            ("constrain a == b", "expected a term such as `top`, `2 top` or `4`, found `=`"),
            ("constrain a < b", "expected `+`, `-`, a comparison (`=`, `<=` or `>=`) or `even`, found `<`"),
            ("constrain a = b c", "expected `+`, `-` or a new statement, found `c`"),
            ("constrain a = 2x", "expected a term such as `top`, `2 top` or `4`, found `2x`"),
        ];
        for (text, message) in cases {
            let d = only_error(text);
            assert_eq!(d.code, Code::E0101, "{text}");
            assert_eq!(d.message, message, "{text}");
            assert!(d.help.is_some(), "{text}");
            let caret = &text[d.primary.span.range()];
            assert!(!caret.starts_with(' '), "{text}: caret on whitespace");
        }
    }

    #[test]
    fn e0108_fractional_and_overflowing_coefficients() {
        let t = "constrain 2.5 top + 99999999999999999999 b = 1e3";
        let d = parse_err(t);
        assert_eq!(d.len(), 3, "{d:#?}");
        assert!(d.iter().all(|d| d.code == Code::E0108));
        assert_eq!(
            d[0].message,
            "constraint coefficient `2.5` is not an integer"
        );
        assert_eq!(d[0].primary.span, span_of(t, "2.5", 0));
        assert_eq!(
            d[1].message,
            "constraint coefficient `99999999999999999999` is too large"
        );
        assert_eq!(d[1].primary.span, span_of(t, "99999999999999999999", 0));
        assert_eq!(d[2].primary.span, span_of(t, "1e3", 0));
        let d = only_error("constrain a = -9223372036854775809");
        assert_eq!(d.code, Code::E0108);
        assert_eq!(d.primary.span, Span::new(15, 34));
    }

    #[test]
    fn recovery_reports_each_error_once_and_keeps_going() {
        let t = "vertex a (0 0)\n\
                 curve c a b\n\
                 vertex ok (0, 0)\n\
                 surface s mapp {\n  loop a\n  vertex_like b\n}\n\
                 @@@\n\
                 curve loop a -> b\n\
                 constrain a = 2.5\n";
        let d = parse_err(t);
        let got: Vec<(Code, &str)> = d
            .iter()
            .map(|d| (d.code, &t[d.primary.span.range()]))
            .collect();
        assert_eq!(
            got,
            vec![
                (Code::E0101, "0"),
                (Code::E0101, "b"),
                (Code::E0101, "mapp"),
                (Code::E0103, "loop"),
                (Code::E0108, "2.5"),
            ]
        );
        assert_eq!(d[0].primary.span, span_of(t, "0", 1));
    }

    #[test]
    fn errors_far_into_a_large_file_are_found_with_their_spans() {
        let mut t = String::new();
        for i in 0..3000 {
            t.push_str(&format!("vertex v{i} ({i}, 0)\n"));
        }
        let bad = t.len();
        t.push_str("vertex broken (1 2)\ncurve loop a -> b\n");
        for i in 0..3000 {
            t.push_str(&format!("curve c{i} v{i} -> v{} soft 3\n", i + 1));
        }
        assert!(t.len() > 3 * CHUNK_BYTES);
        let d = parse_err(&t);
        let source = Source::new("t.mesh", t.as_str());
        for threads in 2..5 {
            assert_eq!(
                parse_in_chunks(&source, Some(CHUNK_BYTES), threads),
                Err(d.clone())
            );
        }
        let got: Vec<(Code, Span)> = d.iter().map(|d| (d.code, d.primary.span)).collect();
        let two = bad + "vertex broken (1 ".len();
        let keyword = bad + "vertex broken (1 2)\ncurve ".len();
        assert_eq!(
            got,
            vec![
                (Code::E0101, Span::new(two, two + 1)),
                (Code::E0103, Span::new(keyword, keyword + 4)),
            ]
        );
    }

    #[test]
    fn many_statements_parse_in_order() {
        let mut t = String::new();
        for i in 0..2000 {
            t.push_str(&format!("curve c{i} v{i} -> v{} soft 3\n", i + 1));
        }
        let s = parse_ok(&t);
        assert_eq!(s.len(), 2000);
        let Statement::Curve(last) = &s[1999] else {
            panic!()
        };
        assert_eq!(last.name.name, "c1999");
        assert_eq!(last.span.end(), t.len() - 1);
    }

    mod properties {
        use super::*;
        use proptest::prelude::*;

        const VOCABULARY: &[&str] = &[
            "vertex",
            "curve",
            "surface",
            "volume",
            "constrain",
            "default",
            "size",
            "scheme",
            "arc",
            "circle",
            "via",
            "center",
            "ccw",
            "cw",
            "normal",
            "soft",
            "hard",
            "even",
            "min",
            "max",
            "map",
            "submap",
            "triangle",
            "pave",
            "auto",
            "loop",
            "hole",
            "corners",
            "angle",
            "hexable",
            "surfaces",
            "a",
            "b",
            "top",
            "x_1",
            "0",
            "-1.5e-3",
            "1e400",
            "2.5",
            "99999999999999999999",
            "(",
            ")",
            ",",
            "->",
            "{",
            "}",
            "-",
            "+",
            "=",
            "<=",
            ">=",
            "# note\n",
            "\n",
            "@",
            ".",
            "ç",
            "\u{feff}",
            "-a",
            "2top",
        ];

        fn internal_name(text: &str) -> bool {
            [
                "kw_",
                "_stmt",
                "_attr",
                "_item",
                "_name",
                "Rule",
                "EOI",
                "curve_ref",
                "statement_start",
            ]
            .iter()
            .any(|n| text.contains(n))
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(400))]

            /// Any token soup gets diagnostics in words with valid spans, each reported once,
            /// and never a panic.
            #[test]
            fn token_soup_never_panics_and_errors_are_well_formed(
                tokens in proptest::collection::vec(proptest::sample::select(VOCABULARY), 0..40),
                newlines in proptest::collection::vec(any::<bool>(), 40),
            ) {
                let mut text = String::new();
                for (t, nl) in tokens.iter().zip(&newlines) {
                    text.push_str(t);
                    text.push(if *nl { '\n' } else { ' ' });
                }
                if let Err(diagnostics) = parse(&Source::new("t.mesh", text.as_str())) {
                    prop_assert!(!diagnostics.is_empty());
                    let mut seen = std::collections::BTreeSet::new();
                    for d in &diagnostics {
                        for label in std::iter::once(&d.primary).chain(&d.secondary) {
                            let sp = label.span;
                            prop_assert!(sp.start() <= sp.end() && sp.end() <= text.len(), "{sp:?} {text:?}");
                            prop_assert!(text.is_char_boundary(sp.start()) && text.is_char_boundary(sp.end()));
                            prop_assert!(!internal_name(label.message.as_deref().unwrap_or("")));
                        }
                        prop_assert!(d.help.is_some(), "{d:?}");
                        prop_assert!(!internal_name(&d.message), "{}", d.message);
                        prop_assert!(!internal_name(d.help.as_deref().unwrap_or("")));
                        prop_assert!(d.message.starts_with(|c: char| c.is_ascii_lowercase()));
                        prop_assert!(!d.message.ends_with('.'));
                        prop_assert!(seen.insert((d.code, d.primary.span)), "twice: {d:?}");
                        if d.code == Code::E0101 {
                            let caret = &text[d.primary.span.range()];
                            prop_assert!(!caret.starts_with(char::is_whitespace), "{d:?} in {text:?}");
                        }
                    }
                }
            }

            /// Parsing in chunks of any size gives exactly what parsing statement by statement
            /// gives, statements and diagnostics alike.
            #[test]
            fn chunked_parsing_equals_statement_by_statement(
                tokens in proptest::collection::vec(proptest::sample::select(VOCABULARY), 0..60),
                newlines in proptest::collection::vec(any::<bool>(), 60),
                chunk in 0usize..80,
                threads in 1usize..5,
            ) {
                let mut text = String::new();
                for (t, nl) in tokens.iter().zip(&newlines) {
                    text.push_str(t);
                    text.push(if *nl { '\n' } else { ' ' });
                }
                let source = Source::new("t.mesh", text.as_str());
                prop_assert_eq!(parse_in_chunks(&source, Some(chunk), threads), parse_in_chunks(&source, None, 1));
            }

            /// Valid statements, separated by any whitespace and comments, all parse.
            #[test]
            fn generated_valid_files_parse_statement_by_statement(
                picks in proptest::collection::vec((0usize..9, 0usize..4, any::<bool>()), 0..30),
            ) {
                let forms = [
                    "vertex v (1, -2.5e1)",
                    "vertex w (0, 0, 1)",
                    "curve c a -> b soft 2 even",
                    "curve d a -> b arc center (0, 1) cw normal (0, 0, 1)",
                    "curve e a -> a circle center (0, 0)",
                    "curve f a -> b via (1, 1) (2, 2) hard 3",
                    "surface s pave { loop a -b hole c corners a angle a 90 }",
                    "volume box hexable { surfaces s t }",
                    "constrain 2 a - b + 3 >= 4 - c",
                ];
                let separators = [" ", "\n", "\t# comment {\n", "\r\n\n"];
                let mut text = String::new();
                for (form, sep, _) in &picks {
                    text.push_str(forms[*form]);
                    text.push_str(separators[*sep]);
                }
                let statements = parse_ok(&text);
                prop_assert_eq!(statements.len(), picks.len());
                let source = Source::new("t.mesh", text.as_str());
                for chunk in [0, 1, 40, 200] {
                    prop_assert_eq!(
                        parse_in_chunks(&source, Some(chunk), 3).map(|a| a.statements),
                        Ok(statements.clone())
                    );
                }
                for (st, (form, _, _)) in statements.iter().zip(&picks) {
                    prop_assert_eq!(&text[st.span().range()], forms[*form]);
                }
            }
        }
    }
}
