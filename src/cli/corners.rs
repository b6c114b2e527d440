//! `meshc corners`: the corners of every surface, side by side, with their quality.
//!
//! In: [`CornersArgs`]. Out: the corner report (text, or JSON with the diagnostics) on stdout.

use super::args::{CommonArgs, Format};
use super::io::{compile_files, out, out_with, print_diagnostics};
use crate::codes::ExitCode;
use crate::{corners, diagnostic, Stage};
use clap::Args;

#[derive(Args, Debug)]
pub struct CornersArgs {
    /// The `.mesh` file; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    #[command(flatten)]
    pub common: CommonArgs,
}

/// `meshc corners`: pick corners and print them (text on stdout, or JSON with the diagnostics).
pub fn corners_command(args: &CornersArgs) -> ExitCode {
    let options = args.common.options();
    let results = compile_files(std::slice::from_ref(&args.file), &options, Stage::Corners);
    let Some((source, compiled)) = results.first() else {
        return ExitCode::Usage;
    };
    print_diagnostics(source, &compiled.diagnostics, &args.common);
    let report = compiled.model.as_ref().zip(compiled.corners.as_ref());
    if args.common.format == Format::Json {
        let diagnostics: Vec<_> = compiled
            .diagnostics
            .iter()
            .map(|d| diagnostic::to_json(source, d))
            .collect();
        // Streamed: the document is never held whole (on a large model it is far larger
        // than the corners it describes). Keys in alphabetical order, as always printed.
        #[derive(serde::Serialize)]
        struct Doc<'a> {
            diagnostics: Vec<serde_json::Value>,
            surfaces: corners::report::Surfaces<'a>,
            version: u32,
        }
        let doc = Doc {
            // As values, so their keys are sorted too.
            diagnostics: diagnostics
                .iter()
                .map(|d| serde_json::to_value(d).expect("diagnostics serialize"))
                .collect(),
            surfaces: corners::report::Surfaces::new(report),
            version: 1,
        };
        out_with(|w| {
            serde_json::to_writer_pretty(&mut *w, &doc)?;
            w.write_all(b"\n")
        });
    } else if let Some((model, corners)) = report {
        out(&corners::report::text(model, corners));
    }
    compiled.exit_code()
}
