//! The crash guard: a panic anywhere in a command (a bug in meshc) becomes an E0903 diagnostic
//! in the format the command was asked for, and exit 101.
//!
//! In: a command. Out: its exit code, or 101 with the report.

use super::args::Format;
use super::io::out;
use crate::codes::{Code, ExitCode};
use crate::diagnostic::{self, Diagnostic, Label};
use crate::emit;
use crate::source::{Source, Span};
use std::io::Write;

/// Where the panic hook leaves the message and location of the last panic on this process.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// How a crash is reported: in the format the command was asked for, so that a script reading
/// `--format json` gets a JSON document here too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crash {
    /// The terminal rendering, on stderr.
    Text,
    /// One line, on stderr.
    Short,
    /// `{"version": 1, "diagnostics": [...]}` on stdout (`check`, `corners`, `render`).
    Json,
    /// The solve document with `"status": "error"` on stdout (`docs/json.md`).
    SolveJson,
}

impl Crash {
    pub(super) fn of(format: Format, solve: bool) -> Crash {
        match format {
            Format::Text => Crash::Text,
            Format::Short => Crash::Short,
            Format::Json if solve => Crash::SolveJson,
            Format::Json => Crash::Json,
        }
    }

    /// The text reporting the E0903 diagnostic `d`, and whether it goes to stdout (JSON) or to
    /// stderr.
    fn rendered(self, d: &Diagnostic) -> (bool, String) {
        let empty = Source::new("meshc", "");
        match self {
            Crash::Text => (false, diagnostic::render_text(&empty, d, false)),
            Crash::Short => (false, diagnostic::render_short(&empty, d) + "\n"),
            Crash::Json => {
                let doc = serde_json::json!({
                    "version": 1,
                    "diagnostics": [diagnostic::to_json(&empty, d)],
                });
                let text = serde_json::to_string_pretty(&doc).expect("diagnostics serialize");
                (true, text + "\n")
            }
            Crash::SolveJson => (
                true,
                emit::json::unsolved("error", vec![diagnostic::to_json(&empty, d)]),
            ),
        }
    }

    fn report(self, d: &Diagnostic) {
        match self.rendered(d) {
            (true, text) => out(&text),
            (false, text) => {
                let _ = std::io::stderr().write_all(text.as_bytes());
            }
        }
    }
}

/// Run a command so that a panic anywhere in it (a bug in meshc) ends in an E0903 diagnostic,
/// reported as `crash` says, and exit 101, never a raw backtrace. Output files are written
/// atomically, so a panic before the rename leaves an existing file as it was.
pub fn guarded(crash: Crash, command: impl FnOnce() -> ExitCode) -> ExitCode {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<&str>()
            .copied()
            .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
            .unwrap_or("(no message)");
        let mut what = message.to_string();
        if let Some(at) = info.location() {
            what = format!("{what} (at {}:{})", at.file(), at.line());
        }
        if std::env::var_os("RUST_BACKTRACE").is_some_and(|v| v != "0") {
            what = format!("{what}\n{}", std::backtrace::Backtrace::force_capture());
        }
        let mut last = LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner());
        // The first panic is the cause; a panic in another thread that follows is an echo.
        last.get_or_insert(what);
    }));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(command));
    std::panic::set_hook(previous);
    match result {
        Ok(code) => code,
        Err(_) => {
            let what = LAST_PANIC
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .take()
                .unwrap_or_else(|| "(no message)".to_string());
            crash.report(&internal_error(&what));
            ExitCode::Internal
        }
    }
}

/// The E0903 diagnostic for a panic whose message (and location) is `what`.
fn internal_error(what: &str) -> Diagnostic {
    Diagnostic::new(
        Code::E0903,
        format!("internal error: meshc crashed: {what}"),
        Label::bare(Span::new(0, 0)),
    )
    .with_note(format!(
        "meshc {} on {}; set RUST_BACKTRACE=1 for a backtrace",
        env!("CARGO_PKG_VERSION"),
        std::env::consts::OS
    ))
    .with_help(
        "this is a bug in meshc: please report it with the input file and the command line; no output file was changed",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_exit_101_and_the_previous_hook_is_restored() {
        assert_eq!(guarded(Crash::Text, || ExitCode::Infeasible), 3);
        let code = guarded(Crash::Text, || panic!("index 9 out of range"));
        assert_eq!(code, 101);
        // The message went into the diagnostic, not into the slot for the next panic.
        assert!(LAST_PANIC.lock().unwrap().is_none());
        assert_eq!(guarded(Crash::Short, || ExitCode::Success), 0);
    }

    #[test]
    fn a_crash_is_reported_in_the_format_asked_for() {
        let d = internal_error("index 9 out of range (at src/x.rs:3)");
        let (to_stdout, text) = Crash::Text.rendered(&d);
        assert!(
            !to_stdout && text.starts_with("[E0903] Error: internal error"),
            "{text}"
        );
        let (to_stdout, short) = Crash::Short.rendered(&d);
        assert!(
            !to_stdout && short.contains("E0903") && short.ends_with('\n'),
            "{short}"
        );
        assert_eq!(short.lines().count(), 1, "{short}");
        for (crash, status) in [(Crash::Json, None), (Crash::SolveJson, Some("error"))] {
            let (to_stdout, json) = crash.rendered(&d);
            assert!(to_stdout);
            let doc: serde_json::Value = serde_json::from_str(&json).expect("JSON");
            assert_eq!(doc["version"], 1);
            assert_eq!(doc["status"].as_str(), status, "{json}");
            assert_eq!(doc["diagnostics"][0]["code"], "E0903", "{json}");
            assert!(doc["diagnostics"][0]["message"]
                .as_str()
                .unwrap()
                .contains("index 9 out of range"));
        }
    }

    #[test]
    fn the_internal_error_names_the_cause_and_asks_for_a_report() {
        let d = internal_error("index 9 out of range (at src/x.rs:3)");
        assert_eq!(d.code, Code::E0903);
        assert_eq!(d.code.class(), crate::codes::Class::Internal);
        let text = diagnostic::render_text(&Source::new("meshc", ""), &d, false);
        assert!(
            text.starts_with(
                "[E0903] Error: internal error: meshc crashed: index 9 out of range (at src/x.rs:3)\n"
            ),
            "{text}"
        );
        assert!(
            text.contains("Help: this is a bug in meshc: please report it"),
            "{text}"
        );
        assert!(text.contains("RUST_BACKTRACE=1"), "{text}");
    }
}
