//! `meshc check`: every stage, diagnostics only, each file within a time budget.
//!
//! In: [`CheckArgs`]. Out: diagnostics (stderr, or JSON on stdout) and an exit code.

use super::args::{AssignArgs, CommonArgs, Format};
use super::io::{out, print_diagnostics, read_source};
use super::progress::ProgressLine;
use crate::codes::{Code, ExitCode};
use crate::diagnostic::{self, Diagnostic};
use crate::{compile, Compiled, Options, Stage};
use clap::Args;

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// `.mesh` files to check; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub assign: AssignArgs,
}

/// The time budget of `meshc check` and `meshc render` for each file when `--time-limit` is not
/// given, so that an editor's check always returns: reading, corners, the interval stage and
/// every round of `auto` choosing again share it. Running out is a warning (W0503), or W0501
/// when an assignment was found.
pub const CHECK_TIME_BUDGET: std::time::Duration = std::time::Duration::from_secs(10);

/// `check` and `render` have a budget, not a limit: when it runs out before the interval stage
/// has an answer (E0502), they say so with a warning (W0503, exit 0 when nothing else is wrong):
/// nothing is known to be wrong with the model, and an editor checking on save should not show
/// an error for it.
pub(super) fn budget_warnings(
    diagnostics: &mut [Diagnostic],
    command: &str,
    budget: std::time::Duration,
) {
    for d in diagnostics.iter_mut().filter(|d| d.code == Code::E0502) {
        let mut warning = Diagnostic::new(
            Code::W0503,
            format!(
                "`meshc {command}` ran out of its budget of {} s: whether every curve can get an interval count is not known yet",
                budget.as_secs_f64()
            ),
            d.primary.clone(),
        )
        .with_help(format!(
            "run `meshc solve` on the file (no time limit) to decide, or give `{command}` longer with `--time-limit SECONDS`"
        ));
        warning.notes = d.notes.clone();
        *d = warning;
    }
}

/// `meshc check`: run every stage, print diagnostics only. Those of the stages before interval
/// assignment, and the interval stage's warnings known before its search (W0502), are printed
/// before the search starts; each file has a time budget ([`CHECK_TIME_BUDGET`]).
pub fn check(args: &CheckArgs) -> ExitCode {
    let mut options = Options {
        intervals: args.assign.options(),
        // Only diagnostics are printed: a stage that runs out of time need not hand back
        // (copy) the model its abandoned worker holds.
        drop_model_past_deadline: true,
        ..args.common.options()
    };
    let budget = options.intervals.time_limit.unwrap_or(CHECK_TIME_BUDGET);
    options.intervals.time_limit = Some(budget);
    let progress = ProgressLine::start(&args.common, &mut options);
    let mut exit = ExitCode::Success;
    let mut json = Vec::new();
    let mut results = Vec::with_capacity(args.files.len());
    for path in &args.files {
        options.intervals.deadline = Some(std::time::Instant::now() + budget);
        ProgressLine::say(
            &progress,
            format!("{path}: reading the model and picking corners"),
        );
        let (source, compiled) = match read_source(path) {
            Ok(source) => {
                let mut compiled = compile(&source, &options, Stage::Corners);
                budget_warnings(&mut compiled.diagnostics, "check", budget);
                ProgressLine::suspend(&progress, || {
                    print_diagnostics(&source, &compiled.diagnostics, &args.common)
                });
                let printed = compiled.diagnostics.len();
                let early = crate::assign_intervals(&mut compiled, &options, &mut |d| {
                    ProgressLine::suspend(&progress, || {
                        print_diagnostics(&source, std::slice::from_ref(d), &args.common)
                    });
                });
                let mut late = compiled.diagnostics.split_off(printed + early);
                budget_warnings(&mut late, "check", budget);
                diagnostic::sort(&mut late);
                ProgressLine::suspend(&progress, || {
                    print_diagnostics(&source, &late, &args.common)
                });
                compiled.diagnostics.extend(late);
                (source, compiled)
            }
            Err((source, d)) => {
                let compiled = Compiled {
                    diagnostics: vec![d],
                    ..Compiled::default()
                };
                print_diagnostics(&source, &compiled.diagnostics, &args.common);
                (source, compiled)
            }
        };
        json.extend(
            compiled
                .diagnostics
                .iter()
                .map(|d| diagnostic::to_json(&source, d)),
        );
        exit = exit.most_urgent(compiled.exit_code());
        results.push((source, compiled));
    }
    drop(progress);
    if args.common.format == Format::Json {
        let doc = serde_json::json!({ "version": 1, "diagnostics": json });
        out(&(serde_json::to_string_pretty(&doc).expect("diagnostics serialize") + "\n"));
    }
    // The process exits next: freeing a large model piece by piece would only cost time.
    std::mem::forget(results);
    exit
}
