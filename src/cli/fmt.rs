//! `meshc fmt`: files in the canonical layout (`syntax::format`), printed, rewritten or checked.
//!
//! In: [`FmtArgs`]. Out: formatted text, rewritten files or the names of unformatted ones.

use super::args::{ColorChoice, CommonArgs, CornerStrategy, Format};
use super::io::{out, print_diagnostics, read_source, write_atomically};
use super::Cli;
use crate::codes::ExitCode;
use crate::source::Source;
use clap::Args;

#[derive(Args, Debug)]
pub struct FmtArgs {
    /// `.mesh` files to format; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Rewrite each file that changes (atomically) instead of printing it.
    #[arg(long, conflicts_with = "check")]
    pub write: bool,
    /// Print nothing but the names of files that would change; exit 1 if there are any.
    #[arg(long)]
    pub check: bool,
}

/// `meshc fmt`: each file in the canonical layout, printed, rewritten or checked.
pub fn fmt(args: &FmtArgs) -> ExitCode {
    if args.write && args.files.iter().any(|f| f == "-") {
        let mut cmd = <Cli as clap::CommandFactory>::command();
        let _ = cmd
            .error(
                clap::error::ErrorKind::ArgumentConflict,
                "`--write` cannot rewrite standard input; leave out `--write` to print the result",
            )
            .print();
        return ExitCode::Usage;
    }
    let text_diagnostics = CommonArgs {
        format: Format::Text,
        color: ColorChoice::Auto,
        corners: CornerStrategy::Auto,
    };
    let mut exit = ExitCode::Success;
    for path in &args.files {
        let source = match read_source(path) {
            Ok(source) => source,
            Err((source, d)) => {
                print_diagnostics(&source, std::slice::from_ref(&d), &text_diagnostics);
                exit = exit.most_urgent(ExitCode::Usage);
                continue;
            }
        };
        let formatted = match crate::syntax::format::format(&source) {
            Ok(text) => text,
            Err(diags) => {
                print_diagnostics(&source, &diags, &text_diagnostics);
                exit = exit.most_urgent(ExitCode::Input);
                continue;
            }
        };
        let changes = formatted != source.text;
        if args.check {
            if changes {
                out(&format!("{path}\n"));
                exit = exit.most_urgent(ExitCode::Input);
            }
        } else if args.write {
            if changes {
                if let Err(d) = write_atomically(path, |w| w.write_all(formatted.as_bytes())) {
                    let empty = Source::new(path.clone(), "");
                    print_diagnostics(&empty, std::slice::from_ref(&*d), &text_diagnostics);
                    exit = exit.most_urgent(ExitCode::Usage);
                }
            }
        } else {
            out(&formatted);
        }
    }
    exit
}
