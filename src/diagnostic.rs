//! The one diagnostic type and its three renderers.
//!
//! In: [`Diagnostic`]s produced by any stage, plus the [`Source`] they point into. Out: text for a
//! terminal (ariadne, byte-indexed spans), JSON (stable field names, line/column and byte
//! offsets) or one `file:line:col: severity[CODE]: message` line each. The language server
//! converts the same values to LSP ranges. Each message is written once, where it is raised.

use crate::codes::{Class, Code};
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
    pub help: Option<String>,
}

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
        }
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

    pub fn with_severity(mut self, severity: Severity) -> Self {
        self.severity = severity;
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// The exit status a set of diagnostics calls for (0 when there are only warnings).
pub fn exit_code(diagnostics: &[Diagnostic]) -> i32 {
    diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| match d.code.class() {
            Class::Internal => 101,
            Class::Io => 2,
            Class::Input => 1,
            Class::Infeasible => 3,
            Class::TimeLimit => 4,
            Class::Advice => 0,
        })
        .fold(0, most_urgent)
}

/// Of two exit codes, the one to report: internal > input > I/O > infeasible > time limit > 0.
pub fn most_urgent(a: i32, b: i32) -> i32 {
    let rank = |c: i32| match c {
        101 => 5,
        1 => 4,
        2 => 3,
        3 => 2,
        4 => 1,
        _ => 0,
    };
    if rank(b) > rank(a) {
        b
    } else {
        a
    }
}

/// Sort diagnostics by position, then code, so output does not depend on stage order.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by(|a, b| {
        (a.primary.span.start, a.primary.span.end, a.code, &a.message).cmp(&(
            b.primary.span.start,
            b.primary.span.end,
            b.code,
            &b.message,
        ))
    });
}

/// Terminal rendering through ariadne, byte-indexed.
pub fn render_text(source: &Source, diagnostic: &Diagnostic, color: bool) -> String {
    use ariadne::{Config, IndexType, Report, ReportKind};
    let name = source.name.as_str();
    if source.text.is_empty() && diagnostic.code.class() == Class::Io {
        // Nothing was read (a missing file): there is no excerpt to show.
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
        if let Some(help) = &diagnostic.help {
            out.push_str(&format!("    Help: {help}\n"));
        }
        return out;
    }
    let clamp = |span: Span| {
        let len = source.text.len();
        let start = span.start.min(len);
        start..span.end.clamp(start, len)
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
    let order = |span: Span| i32::try_from(span.start).unwrap_or(i32::MAX);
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
    let cache = (name, ariadne::Source::from(source.text.as_str()));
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

/// `file:line:col: error[E0102]: message`, for editors' problem matchers.
pub fn render_short(source: &Source, diagnostic: &Diagnostic) -> String {
    let at = source.line_col(diagnostic.primary.span.start);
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
}

fn json_label(source: &Source, label: &Label) -> JsonLabel {
    let pos = |offset: usize| {
        let lc = source.line_col(offset);
        JsonPosition {
            line: lc.line,
            column: lc.column,
            offset: offset.min(source.text.len()),
        }
    };
    JsonLabel {
        start: pos(label.span.start),
        end: pos(label.span.end),
        message: label.message.clone(),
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn exit_code_prefers_input_errors_over_infeasibility() {
        let (_, d) = sample();
        assert_eq!(exit_code(&[]), 0);
        assert_eq!(exit_code(std::slice::from_ref(&d)), 1);
        let w = Diagnostic::at(Code::W0201, "unused", Span::new(0, 1), "x");
        assert_eq!(exit_code(&[w]), 0);
    }
}
