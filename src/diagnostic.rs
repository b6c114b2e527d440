//! The one diagnostic type and its three renderers.
//!
//! In: [`Diagnostic`]s produced by any stage, plus the [`Source`] they point into. Out: text for a
//! terminal (ariadne, byte-indexed spans), JSON (stable field names, line/column and byte
//! offsets) or one `file:line:col: severity[CODE]: message` line each. The language server
//! converts the same values to LSP ranges. Each message is written once, where it is raised.
//!
//! A diagnostic may carry [`Fix`]es: machine-applicable edits of the source, each of which makes
//! this diagnostic go away (like rustc's suggestions; the language server turns them into code
//! actions). Where a diagnostic has fixes, its help line is written from their descriptions.

use crate::codes::{Class, Code, ExitCode};
use crate::source::{Source, Span};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
    Note,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: Option<String>,
}

impl Label {
    pub fn new(span: Span, message: impl Into<String>) -> Self {
        Label {
            span,
            message: Some(message.into()),
        }
    }

    pub fn bare(span: Span) -> Self {
        Label {
            span,
            message: None,
        }
    }
}

/// One replacement of source text: `span` (byte offsets) becomes `replacement`. An empty
/// replacement deletes; an empty span inserts.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Edit {
    pub span: Span,
    pub replacement: String,
}

/// A concrete fix: edits that, applied together, remove the cause of a diagnostic (`make `top`
/// soft`: `hard` becomes `soft`). Most fixes are one edit; a fix for a surface with two
/// conflicts (`hard-set `top` to 4 and `left` to 3`) has one per place to change. The edits
/// of one fix never overlap.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fix {
    /// What the help line says, in the user's words: "make `top` soft".
    pub description: String,
    pub edits: Vec<Edit>,
}

impl Fix {
    /// A fix of one edit: replace `span` with `replacement`.
    pub fn replace(
        span: Span,
        replacement: impl Into<String>,
        description: impl Into<String>,
    ) -> Self {
        Fix {
            description: description.into(),
            edits: vec![Edit {
                span,
                replacement: replacement.into(),
            }],
        }
    }

    /// A fix of one edit that deletes `span`.
    pub fn delete(span: Span, description: impl Into<String>) -> Self {
        Fix::replace(span, "", description)
    }

    /// Several fixes applied together, as one (their descriptions joined with "and"); `None`
    /// when two of their edits overlap.
    pub fn all(fixes: &[Fix]) -> Option<Fix> {
        let mut edits: Vec<Edit> = fixes.iter().flat_map(|f| f.edits.clone()).collect();
        edits.sort();
        edits.dedup();
        if edits
            .windows(2)
            .any(|w| w[1].span.start() < w[0].span.end())
        {
            return None;
        }
        // "hard-set `a` to 4 and `b` to 3": a verb said once for a run of fixes that share it.
        let mut words: Vec<&str> = Vec::new();
        let mut verb = "";
        for f in fixes {
            let d = f.description.as_str();
            let (first, rest) = d.split_once(' ').unwrap_or((d, ""));
            words.push(if first == verb && !rest.is_empty() {
                rest
            } else {
                d
            });
            verb = first;
        }
        Some(Fix {
            description: words.join(" and "),
            edits,
        })
    }

    /// The text with this fix applied (edits that do not fit the text are skipped).
    pub fn apply(&self, text: &str) -> String {
        apply_edits(text, self.edits.iter())
    }
}

/// Apply non-overlapping edits to a text, last first so earlier offsets stay valid. An edit
/// whose span does not fit the text (or splits a character) is skipped.
pub fn apply_edits<'a>(text: &str, edits: impl Iterator<Item = &'a Edit>) -> String {
    let mut sorted: Vec<&Edit> = edits.collect();
    sorted.sort_by_key(|e| std::cmp::Reverse((e.span.start(), e.span.end())));
    let mut out = text.to_string();
    for e in sorted {
        if out.get(e.span.range()).is_some() {
            out.replace_range(e.span.range(), &e.replacement);
        }
    }
    out
}

/// A problem found in the input, with where it is and what to do about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub code: Code,
    /// Lower case, no trailing period.
    pub message: String,
    pub primary: Label,
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
    /// One line saying what to do. With [`fixes`](Self::fixes), their descriptions joined
    /// with ", or " (set by [`with_fix`](Self::with_fix)).
    pub help: Option<String>,
    /// Machine-applicable alternatives, best first: applying any one removes this diagnostic.
    pub fixes: Vec<Fix>,
    /// Every curve of a list the message or a note names, in full: the text names at most
    /// [`MAX_NAMED`] of a list ([`name_list`]); the JSON keeps them all (`curves`).
    pub curves: Vec<String>,
    /// The same for a list of surfaces (`surfaces` in the JSON).
    pub surfaces: Vec<String>,
}

/// A diagnostic's text names at most this many of a list of curves or surfaces, then says how
/// many more there are.
pub const MAX_NAMED: usize = 10;

/// "`a`, `b` and `c`"; past [`MAX_NAMED`] names, the first of them and how many more:
/// "`a`, `b`, …, `j`, … and 9,793 more".
pub fn name_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let mut names = names.into_iter();
    let shown: Vec<String> = names
        .by_ref()
        .take(MAX_NAMED)
        .map(|n| format!("`{n}`"))
        .collect();
    let more = names.count();
    if more > 0 {
        return format!("{}, … and {} more", shown.join(", "), thousands(more));
    }
    match shown.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `9793` as "9,793".
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// At most this many fixes are offered per diagnostic (the help line stays one line).
pub const MAX_FIXES: usize = 4;

impl Diagnostic {
    /// An error, or a warning/note if the code's class says so.
    pub fn new(code: Code, message: impl Into<String>, primary: Label) -> Self {
        let severity = if code.class() == Class::Advice {
            Severity::Warning
        } else {
            Severity::Error
        };
        Diagnostic {
            severity,
            code,
            message: message.into(),
            primary,
            secondary: Vec::new(),
            notes: Vec::new(),
            help: None,
            fixes: Vec::new(),
            curves: Vec::new(),
            surfaces: Vec::new(),
        }
    }

    /// Keep every curve of a list the text names (perhaps only in part) for the JSON.
    pub fn with_curves(mut self, curves: impl IntoIterator<Item = impl Into<String>>) -> Self {
        self.curves = curves.into_iter().map(Into::into).collect();
        self
    }

    /// [`with_curves`](Self::with_curves) for surfaces.
    pub fn with_surfaces(mut self, surfaces: impl IntoIterator<Item = impl Into<String>>) -> Self {
        self.surfaces = surfaces.into_iter().map(Into::into).collect();
        self
    }

    /// Shorthand: a diagnostic whose primary label carries `label`.
    pub fn at(
        code: Code,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic::new(code, message, Label::new(span, label))
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label::new(span, message));
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// Offer one more fix (ignored beyond [`MAX_FIXES`], or when a fix with the same edits is
    /// offered already); the help line becomes the fixes' descriptions.
    pub fn with_fix(mut self, fix: Fix) -> Self {
        if self.fixes.len() < MAX_FIXES && !self.fixes.iter().any(|f| f.edits == fix.edits) {
            self.fixes.push(fix);
            let ways: Vec<&str> = self.fixes.iter().map(|f| f.description.as_str()).collect();
            self.help = Some(ways.join(", or "));
        }
        self
    }

    /// [`with_fix`](Self::with_fix) for each fix in turn.
    pub fn with_fixes(self, fixes: impl IntoIterator<Item = Fix>) -> Self {
        fixes.into_iter().fold(self, Diagnostic::with_fix)
    }

    pub fn with_severity(mut self, severity: Severity) -> Self {
        self.severity = severity;
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The exit status a set of diagnostics calls for (success when there are only warnings).
pub fn exit_code(diagnostics: &[Diagnostic]) -> ExitCode {
    diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code.class().exit_code())
        .fold(ExitCode::Success, ExitCode::most_urgent)
}

/// Sort diagnostics by position, then code, so output does not depend on stage order.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by(|a, b| {
        (
            a.primary.span.start(),
            a.primary.span.end(),
            a.code,
            &a.message,
        )
            .cmp(&(
                b.primary.span.start(),
                b.primary.span.end(),
                b.code,
                &b.message,
            ))
    });
}

/// Terminal rendering through ariadne, byte-indexed.
pub fn render_text(source: &Source, diagnostic: &Diagnostic, color: bool) -> String {
    TextRenderer::new(source).render(diagnostic, color)
}

/// Renders the diagnostics of one source through ariadne, which indexes the lines of the text
/// it is given: once here, for every diagnostic of the file. (Indexed per diagnostic, the 2,054
/// warnings of a 110 MB model took over ten minutes to print.)
pub struct TextRenderer<'a> {
    source: &'a Source,
    lines: std::cell::OnceCell<ariadne::Source<&'a str>>,
}

impl<'a> TextRenderer<'a> {
    pub fn new(source: &'a Source) -> Self {
        TextRenderer {
            source,
            lines: std::cell::OnceCell::new(),
        }
    }

    /// [`render_text`] of `diagnostic`.
    pub fn render(&self, diagnostic: &Diagnostic, color: bool) -> String {
        use ariadne::{Config, IndexType, Report, ReportKind};
        let source = self.source;
        let name = source.name.as_str();
        if source.text.is_empty()
            && matches!(
                diagnostic.code.class(),
                Class::Io | Class::Internal | Class::TimeLimit
            )
        {
            // Nothing was read (a missing file) or nothing in it is to blame (a crash, the time
            // limit of the whole run): no excerpt.
            let mut out = format!(
                "[{}] {}: {}\n",
                diagnostic.code,
                if diagnostic.is_error() {
                    "Error"
                } else {
                    "Warning"
                },
                diagnostic.message
            );
            for note in &diagnostic.notes {
                out.push_str(&format!("    Note: {note}\n"));
            }
            if let Some(help) = &diagnostic.help {
                out.push_str(&format!("    Help: {help}\n"));
            }
            return out;
        }
        let clamp = |span: Span| {
            let len = source.text.len();
            let start = span.start().min(len);
            start..span.end().clamp(start, len)
        };
        let kind = match diagnostic.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
            Severity::Note => ReportKind::Advice,
        };
        let config = Config::default()
            .with_index_type(IndexType::Byte)
            .with_color(color);
        let mut report = Report::build(kind, (name, clamp(diagnostic.primary.span)))
            .with_config(config)
            .with_code(diagnostic.code)
            .with_message(&diagnostic.message);
        let primary_color = match diagnostic.severity {
            Severity::Error => ariadne::Color::Red,
            Severity::Warning => ariadne::Color::Yellow,
            Severity::Note => ariadne::Color::Cyan,
        };
        // ariadne starts a new excerpt whenever a label sits on an earlier line than the one before
        // it, so order labels by position rather than primary first.
        let order = |span: Span| i32::try_from(span.start()).unwrap_or(i32::MAX);
        let mut label = ariadne::Label::new((name, clamp(diagnostic.primary.span)))
            .with_order(order(diagnostic.primary.span));
        if color {
            label = label.with_color(primary_color);
        }
        if let Some(m) = &diagnostic.primary.message {
            label = label.with_message(m);
        }
        report = report.with_label(label);
        for l in &diagnostic.secondary {
            let mut label = ariadne::Label::new((name, clamp(l.span))).with_order(order(l.span));
            if color {
                label = label.with_color(ariadne::Color::Blue);
            }
            if let Some(m) = &l.message {
                label = label.with_message(m);
            }
            report = report.with_label(label);
        }
        for n in &diagnostic.notes {
            report = report.with_note(n);
        }
        if let Some(h) = &diagnostic.help {
            report = report.with_help(h);
        }
        let mut out = Vec::new();
        let lines = self
            .lines
            .get_or_init(|| ariadne::Source::from(source.text.as_str()));
        let cache = (name, lines);
        if report.finish().write(cache, &mut out).is_err() {
            // ariadne only fails on I/O to `out`, which is a Vec: fall back to the short form.
            return render_short(source, diagnostic) + "\n";
        }
        let text = String::from_utf8_lossy(&out).into_owned();
        // ariadne pads some lines with trailing spaces; strip them so snapshots and terminals agree.
        let mut cleaned: String = text
            .lines()
            .map(|l| l.trim_end())
            .collect::<Vec<_>>()
            .join("\n");
        cleaned.push('\n');
        cleaned
    }
}

/// `file:line:col: error[E0102]: message`, for editors' problem matchers.
pub fn render_short(source: &Source, diagnostic: &Diagnostic) -> String {
    let at = source.line_col(diagnostic.primary.span.start());
    format!(
        "{}:{}:{}: {}[{}]: {}",
        source.name,
        at.line,
        at.column,
        diagnostic.severity.as_str(),
        diagnostic.code,
        diagnostic.message
    )
}

#[derive(Serialize)]
pub struct JsonPosition {
    pub line: usize,
    pub column: usize,
    pub offset: usize,
}

#[derive(Serialize)]
pub struct JsonLabel {
    pub start: JsonPosition,
    pub end: JsonPosition,
    pub message: Option<String>,
}

/// One edit of a fix: the text from `start` to `end` becomes `replacement`.
#[derive(Serialize)]
pub struct JsonEdit {
    pub start: JsonPosition,
    pub end: JsonPosition,
    pub replacement: String,
}

#[derive(Serialize)]
pub struct JsonFix {
    pub description: String,
    pub edits: Vec<JsonEdit>,
}

/// The JSON shape of one diagnostic (documented in `docs/json.md`).
#[derive(Serialize)]
pub struct JsonDiagnostic {
    pub file: String,
    pub severity: Severity,
    pub code: Code,
    pub message: String,
    pub primary: JsonLabel,
    pub secondary: Vec<JsonLabel>,
    pub notes: Vec<String>,
    pub help: Option<String>,
    pub fixes: Vec<JsonFix>,
    /// Every curve of the list the text names, when it names one (the text shows at most 10).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub curves: Vec<String>,
    /// Every surface of such a list.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub surfaces: Vec<String>,
}

fn json_position(source: &Source, offset: usize) -> JsonPosition {
    let lc = source.line_col(offset);
    JsonPosition {
        line: lc.line,
        column: lc.column,
        offset: offset.min(source.text.len()),
    }
}

fn json_label(source: &Source, label: &Label) -> JsonLabel {
    JsonLabel {
        start: json_position(source, label.span.start()),
        end: json_position(source, label.span.end()),
        message: label.message.clone(),
    }
}

fn json_fix(source: &Source, fix: &Fix) -> JsonFix {
    JsonFix {
        description: fix.description.clone(),
        edits: fix
            .edits
            .iter()
            .map(|e| JsonEdit {
                start: json_position(source, e.span.start()),
                end: json_position(source, e.span.end()),
                replacement: e.replacement.clone(),
            })
            .collect(),
    }
}

pub fn to_json(source: &Source, diagnostic: &Diagnostic) -> JsonDiagnostic {
    JsonDiagnostic {
        file: source.name.clone(),
        severity: diagnostic.severity,
        code: diagnostic.code,
        message: diagnostic.message.clone(),
        primary: json_label(source, &diagnostic.primary),
        secondary: diagnostic
            .secondary
            .iter()
            .map(|l| json_label(source, l))
            .collect(),
        notes: diagnostic.notes.clone(),
        help: diagnostic.help.clone(),
        fixes: diagnostic
            .fixes
            .iter()
            .map(|f| json_fix(source, f))
            .collect(),
        curves: diagnostic.curves.clone(),
        surfaces: diagnostic.surfaces.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_list_of_names_shows_ten_and_counts_the_rest() {
        assert_eq!(name_list([]), "");
        assert_eq!(name_list(["a"]), "`a`");
        assert_eq!(name_list(["a", "b", "c"]), "`a`, `b` and `c`");
        let ten: Vec<String> = (0..10).map(|i| format!("c{i}")).collect();
        let text = name_list(ten.iter().map(String::as_str));
        assert!(text.ends_with("`c8` and `c9`"), "{text}");
        let many: Vec<String> = (0..9_803).map(|i| format!("c{i}")).collect();
        let text = name_list(many.iter().map(String::as_str));
        assert_eq!(
            text,
            "`c0`, `c1`, `c2`, `c3`, `c4`, `c5`, `c6`, `c7`, `c8`, `c9`, … and 9,793 more"
        );
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1_000), "1,000");
        assert_eq!(thousands(1_234_567), "1,234,567");
    }

    fn sample() -> (Source, Diagnostic) {
        let src = Source::new("plate.mesh", "vertex a (0, 0)\ncurve c a -> b\n");
        let d = Diagnostic::at(
            Code::E0202,
            "unknown vertex `b`",
            Span::new(29, 30),
            "not defined",
        )
        .with_secondary(Span::new(7, 8), "did you mean this one?")
        .with_help("define it with `vertex b (x, y)`");
        (src, d)
    }

    #[test]
    fn short_form_names_file_line_and_column() {
        let (src, d) = sample();
        assert_eq!(
            render_short(&src, &d),
            "plate.mesh:2:14: error[E0202]: unknown vertex `b`"
        );
    }

    #[test]
    fn text_form_puts_the_caret_under_the_token() {
        let (src, d) = sample();
        let text = render_text(&src, &d, false);
        assert!(
            text.starts_with("[E0202] Error: unknown vertex `b`"),
            "{text}"
        );
        let line = text
            .lines()
            .position(|l| l.contains("curve c a -> b"))
            .unwrap();
        let caret_line = text.lines().nth(line + 1).unwrap();
        let code_col = text.lines().nth(line).unwrap().find("curve").unwrap();
        assert_eq!(caret_line.find('┬').unwrap() - code_col, 13, "{text}");
        assert!(text.contains("Help: define it"), "{text}");
    }

    #[test]
    fn empty_source_renders_without_panicking() {
        let src = Source::new("empty.mesh", "");
        let d = Diagnostic::at(
            Code::W0001,
            "file defines nothing",
            Span::new(0, 0),
            "empty",
        );
        let text = render_text(&src, &d, false);
        assert!(text.contains("W0001"));
    }

    #[test]
    fn fixes_write_the_help_line_and_apply_as_edits() {
        let (src, d) = sample();
        let d = d
            .with_fix(Fix::replace(Span::new(29, 30), "a", "use `a`"))
            .with_fix(Fix::replace(
                Span::new(29, 30),
                "a",
                "same edits, not offered twice",
            ))
            .with_fix(Fix::replace(
                Span::new(0, 0),
                "vertex b (1, 0)\n",
                "define `b`",
            ));
        assert_eq!(d.help.as_deref(), Some("use `a`, or define `b`"));
        assert_eq!(d.fixes.len(), 2);
        assert_eq!(
            d.fixes[0].apply(&src.text),
            "vertex a (0, 0)\ncurve c a -> a\n"
        );
        let both = Fix::all(&d.fixes).unwrap();
        assert_eq!(both.description, "use `a` and define `b`");
        let two = Fix::all(&[
            Fix::replace(Span::new(1, 2), "4", "hard-set `a` to 4"),
            Fix::replace(Span::new(5, 6), "3", "hard-set `b` to 3"),
        ])
        .unwrap();
        assert_eq!(two.description, "hard-set `a` to 4 and `b` to 3");
        assert_eq!(
            both.apply(&src.text),
            "vertex b (1, 0)\nvertex a (0, 0)\ncurve c a -> a\n"
        );
        let overlapping = [
            Fix::delete(Span::new(0, 6), "x"),
            Fix::delete(Span::new(3, 9), "y"),
        ];
        assert!(Fix::all(&overlapping).is_none());
        let json = serde_json::to_value(to_json(&src, &d)).unwrap();
        let edit = &json["fixes"][0]["edits"][0];
        assert_eq!(edit["replacement"], "a");
        assert_eq!(edit["start"]["line"], 2);
        assert_eq!(edit["start"]["column"], 14);
        assert_eq!(edit["end"]["offset"], 30);
        assert_eq!(json["fixes"][1]["description"], "define `b`");
    }

    #[test]
    fn exit_code_prefers_input_errors_over_infeasibility() {
        let (_, d) = sample();
        assert_eq!(exit_code(&[]), 0);
        assert_eq!(exit_code(std::slice::from_ref(&d)), 1);
        let w = Diagnostic::at(Code::W0201, "unused", Span::new(0, 1), "x");
        assert_eq!(exit_code(&[w]), 0);
    }
}
