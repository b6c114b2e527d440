//! `meshc lsp`: the language server (`crate::lsp`) on stdio.
//!
//! In: [`LspArgs`]. Out: the server's exit code.

use super::args::parse_seconds;
use crate::codes::ExitCode;
use crate::Options;
use clap::Args;

#[derive(Args, Debug)]
pub struct LspArgs {
    /// Time limit for the interval stage of each analysis; requests that need it (hover,
    /// inlay hints, code actions) wait at most this long plus a second.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, default_value = "5")]
    pub time_budget: std::time::Duration,
}

/// `meshc lsp`: the language server on stdio until the editor exits it.
pub fn lsp(args: &LspArgs) -> ExitCode {
    let mut options = Options::default();
    options.intervals.time_limit = Some(args.time_budget);
    crate::lsp::run(crate::lsp::Config {
        options,
        budget: args.time_budget,
    })
}
