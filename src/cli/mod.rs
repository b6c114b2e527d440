//! The command line: one small file per subcommand, sharing the argument groups (`args`), the
//! reading and writing of files (`io`), the crash guard (`crash`) and the progress line
//! (`progress`).
//!
//! In: arguments. Out: text on stdout/stderr and an [`ExitCode`] (see `docs/language.md`): 0
//! success (warnings allowed), 1 errors in the input, 2 usage or I/O error, 3 infeasible, 4 time
//! limit with no assignment, 101 internal error. Diagnostics go to stderr in text/short form and
//! to stdout in JSON form, so scripts can parse stdout alone.

mod args;
mod check;
mod corners;
mod crash;
mod fmt;
mod io;
mod lsp;
mod progress;
mod render;
mod solve;
mod watchdog;

pub use crate::codes::ExitCode;
pub use args::{AssignArgs, ColorChoice, CommonArgs, CornerStrategy, Format, Objective};
pub use check::{check, CheckArgs, CHECK_TIME_BUDGET};
pub use corners::{corners_command, CornersArgs};
pub use crash::{guarded, Crash};
pub use fmt::{fmt, FmtArgs};
pub use io::read_source;
pub use lsp::{lsp, LspArgs};
pub use render::{render, RenderArgs};
pub use solve::{solve, Emit, SolveArgs};

use clap::{Parser, Subcommand};

const AFTER_HELP: &str = "\
Exit codes: 0 success (warnings allowed), 1 errors in the input, 2 usage or I/O error,
3 well-formed but infeasible, 4 time limit with no assignment, 101 internal error.

Examples:
  meshc check examples/plate.mesh
  meshc check --format short models/*.mesh
  meshc corners examples/l-bracket.mesh
  meshc solve examples/plate.mesh --format json -o plate.json
  meshc render examples/l-bracket.mesh -o bracket.svg
  meshc fmt --check examples/*.mesh
  meshc lsp                                   # started by an editor, see editors/README.md";

#[derive(Parser, Debug)]
#[command(
    name = "meshc",
    version,
    about = "Compile .mesh models: pick the corners of mapped surfaces and assign intervals to curves",
    after_help = AFTER_HELP
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run every stage and print only diagnostics.
    #[command(after_help = "Examples:
  meshc check examples/plate.mesh
  meshc check a.mesh b.mesh --format short      # one line per problem, for editors
  cat model.mesh | meshc check -                # read standard input
  meshc check model.mesh --format json          # machine-readable diagnostics on stdout")]
    Check(CheckArgs),
    /// Assign intervals to every curve and print the result.
    #[command(after_help = "Examples:
  meshc solve examples/plate.mesh                        # report: surfaces, curves, worst curves
  meshc solve plate.mesh --format json -o plate.json     # the JSON result, written atomically
  meshc solve plate.mesh --objective ratio               # minimise max(x/g, g/x) instead
  meshc solve big.mesh --time-limit 30                   # best assignment found in 30 s
  meshc solve plate.mesh --emit lp -o plate.lp           # the MILP, for any MILP solver
  meshc solve plate.mesh --emit mps -o plate.mps         # the same in free MPS
  meshc solve plate.mesh --emit geo -o plate.geo         # gmsh geometry with the counts

`--emit lp|mps` writes the problem as soon as corners are picked, without solving it (exit 0,
also for a model without any assignment: the solver will report it infeasible); `auto` surfaces
are written with their first choice of scheme and corners, listed in the file's header.
`--emit geo` needs an assignment.

Exit codes: 0 solved (also when the time limit stopped the search after an assignment was
found: status `time_limit` and a warning), 1 errors in the input, 2 usage or I/O error,
3 no assignment exists, 4 the time limit ran out before any assignment, 101 internal error.")]
    Solve(SolveArgs),
    /// Pick the corners of every surface and print them, side by side, with their quality.
    #[command(
        after_help = "Prints per surface its scheme and how the corners were chosen, the corner
vertices, each side's curves in loop order (`-name`: walked against the curve's own direction),
and the quality (smaller is better) as corner angle + turn angle + interval ratio.

Examples:
  meshc corners examples/plate.mesh
  meshc corners plate.mesh --corners smallest-angle   # the baseline the paper replaced
  meshc corners plate.mesh --format json              # surfaces and diagnostics on stdout"
    )]
    Corners(CornersArgs),
    /// Draw the model with its corners, sides, mesh nodes and preview grids (SVG or PNG).
    #[command(
        after_help = "Draws every surface (a 3D model: each in its own plane, side by side): the
sides of each surface in colour on its side of the curves, the chosen corners, every curve's
mesh nodes at its assigned intervals, for every mapped surface the transfinite grid gmsh makes
of exactly those intervals (a triangle: its three quads) with its smallest scaled Jacobian (as
`solve --quality`), submapped
surfaces with their vertex types (E end, S side, C corner, R reversal) and sides coloured by
direction, and surfaces whose corners or intervals fail in red with the reason. The picture is
written also when the model is infeasible (exit 3); input errors leave nothing to draw (exit 1).
Like `check`, it has a budget of 10 s (`--time-limit`): when it runs out the picture is drawn
with what is known (corners, no interval counts) and a warning (W0503).
`-o` ending in `.png` writes PNG (text drawn with the system's fonts), anything else SVG.

Examples:
  meshc render examples/l-bracket.mesh -o bracket.svg
  meshc render examples/octagon.mesh -o octagon.png
  meshc render examples/octagon.mesh --corners smallest-angle -o baseline.svg"
    )]
    Render(RenderArgs),
    /// Print files in the canonical layout (or rewrite them, or check them).
    #[command(
        after_help = "One canonical layout: one statement per line; runs of vertices, curves and
one-line surfaces aligned on their names; surfaces and volumes as blocks with one item per line
(a surface written on one line that fits in 100 columns stays on one line); `loop`, `hole`,
`corners` and `surfaces` lists keep their line breaks and wrap at 100 columns; comments and
single blank lines kept. The result parses to the same model. Files with syntax errors are
reported and left alone.

Exit codes: 0 done (with --check: every file is formatted), 1 a file has syntax errors (with
--check: or would change; each such file is named on stdout), 2 usage or I/O error.

Examples:
  meshc fmt model.mesh                  # print the formatted text
  meshc fmt --write examples/*.mesh     # rewrite files in place (atomically)
  meshc fmt --check models/*.mesh       # CI: list files that are not formatted"
    )]
    Fmt(FmtArgs),
    /// Run the language server on standard input and output (for editors).
    #[command(
        after_help = "Speaks the Language Server Protocol over stdin/stdout: diagnostics on open,
change and save (parse and resolve at once, corners and intervals when they are ready, within
--time-budget), hover (what meshc decided about a curve, surface or vertex), go to definition,
references, rename, document symbols, completion, inlay hints (interval counts, chosen
corners), quick fixes from meshc's `Help:` edits, and formatting (`meshc fmt`).

Editors start it themselves: see editors/README.md for VS Code and (Neo)Vim.

Exit codes: 0 after the editor's shutdown and exit, 1 on exit without shutdown, 2 if the
connection failed."
    )]
    Lsp(LspArgs),
}

/// Parse arguments and run; returns the process exit code.
pub fn run(args: impl IntoIterator<Item = std::ffi::OsString>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::Usage
            } else {
                ExitCode::Success
            };
        }
    };
    crate::pipeline::fix_allocator_thresholds();
    match cli.command {
        Command::Check(args) => guarded(Crash::of(args.common.format, false), || check(&args)),
        Command::Solve(args) => guarded(Crash::of(args.common.format, true), || solve(&args)),
        Command::Corners(args) => guarded(Crash::of(args.common.format, false), || {
            corners_command(&args)
        }),
        Command::Render(args) => guarded(Crash::of(args.common.format, false), || render(&args)),
        Command::Fmt(args) => guarded(Crash::Text, || fmt(&args)),
        // The server catches panics per request and logs them to the client (stderr).
        Command::Lsp(args) => lsp(&args),
    }
}
