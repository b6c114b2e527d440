//! The watchdog of `meshc solve --time-limit`: past the limit and a grace period the command
//! ends with E0502 (exit 4) whatever stage it is in.
//!
//! In: the limit. Out: the E0502 report and the exit, unless the command claimed the output.

use super::args::Format;
use super::io::out;
use crate::codes::ExitCode;
use crate::source::Source;
use crate::{diagnostic, emit, intervals};
use std::io::Write;

/// After `--time-limit` seconds and [`Watchdog::GRACE`], `meshc solve` ends with E0502 (exit 4)
/// whatever stage it is in: the interval stage (its direct methods included) stops at its
/// deadline, but parsing on a huge model is not interrupted. Whichever comes first
/// claims the output, the watchdog or the command's result, so the two never mix.
pub(super) struct Watchdog {
    claimed: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Watchdog {
    /// Past the limit, time to print and exit.
    const GRACE: std::time::Duration = std::time::Duration::from_millis(700);

    pub(super) fn start(limit: std::time::Duration, file: &str, format: Format) -> Watchdog {
        let file = if file == "-" { "<stdin>" } else { file }.to_string();
        let claimed = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let mine = std::sync::Arc::clone(&claimed);
        let started = std::thread::Builder::new()
            .name("meshc-watchdog".into())
            .spawn(move || {
                std::thread::sleep(limit + Self::GRACE);
                if mine.swap(true, std::sync::atomic::Ordering::SeqCst) {
                    return;
                }
                let d = intervals::time_limit_ran_out(limit.as_secs_f64());
                let empty = Source::new(file, "");
                if format == Format::Json {
                    out(&emit::json::unsolved(
                        "time_limit",
                        vec![diagnostic::to_json(&empty, &d)],
                    ));
                } else {
                    let _ = std::io::stderr()
                        .write_all(diagnostic::render_text(&empty, &d, false).as_bytes());
                }
                std::process::exit(ExitCode::TimeLimit.code());
            });
        if started.is_err() {
            // No watchdog: the interval stage's own deadline still holds.
            claimed.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        Watchdog { claimed }
    }

    /// The command has its result and prints it; if the watchdog claimed the output first it
    /// is exiting, so wait for that.
    pub(super) fn finish(&self) {
        if self.claimed.swap(true, std::sync::atomic::Ordering::SeqCst) {
            loop {
                std::thread::park();
            }
        }
    }
}
