//! The command line: one small function per subcommand.
//!
//! In: arguments. Out: text on stdout/stderr and an exit code (see `docs/language.md`): 0 success
//! (warnings allowed), 1 errors in the input, 2 usage or I/O error, 3 infeasible, 4 time limit
//! with no assignment, 101 internal error. Diagnostics go to stderr in text/short form and to
//! stdout in JSON form, so scripts can parse stdout alone.

use crate::codes::Code;
use crate::diagnostic::{self, Diagnostic, Label};
use crate::limits::MAX_FILE_BYTES;
use crate::source::{Source, Span};
use crate::{compile, corners, emit, intervals, Compiled, Options, Stage};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::{IsTerminal, Read, Write};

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

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The `.mesh` file to draw; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// Where to write the picture (atomically): PNG when it ends in `.png`, else SVG.
    #[arg(short, long, value_name = "FILE")]
    pub output: String,
    /// Pixels per SVG unit in a PNG (the SVG is 1,370 units wide).
    #[arg(long, value_name = "FACTOR", default_value = "1", value_parser = parse_zoom)]
    pub zoom: f32,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub assign: AssignArgs,
}

fn parse_zoom(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(z) if z.is_finite() && (0.1..=8.0).contains(&z) => Ok(z),
        _ => Err(format!("`{text}` is not a zoom between 0.1 and 8")),
    }
}

#[derive(Args, Debug)]
pub struct LspArgs {
    /// Time limit for the interval stage of each analysis; requests that need it (hover,
    /// inlay hints, code actions) wait at most this long plus a second.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, default_value = "5")]
    pub time_budget: std::time::Duration,
}

#[derive(Args, Debug, Clone)]
pub struct CommonArgs {
    /// How to print diagnostics (text and short go to stderr, json to stdout).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// When to colour text output.
    #[arg(long, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
    /// How corners of mapped surfaces are chosen.
    #[arg(long, value_enum, default_value_t = CornerStrategy::Auto)]
    pub corners: CornerStrategy,
}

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

/// Options of the interval assignment stage.
#[derive(Args, Debug, Clone)]
pub struct AssignArgs {
    /// What "close to the goals" means.
    #[arg(long, value_enum, default_value_t = Objective::Relative)]
    pub objective: Objective,
    /// Stop after this many seconds from the command's start, corner picking and every round of
    /// `auto` choosing again included (the best assignment found is kept, with a proven bound).
    /// Default: none for `solve`, 10 seconds per file for `check` and `render`, whose running
    /// out is a warning (W0503). `solve` ends within a second of it whatever stage it is in
    /// (E0502, exit 4).
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    pub time_limit: Option<std::time::Duration>,
}

#[derive(Args, Debug)]
pub struct SolveArgs {
    /// The `.mesh` file to solve; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// Write the result here instead of standard output (atomically: an existing file is only
    /// replaced by a complete result).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<String>,
    /// Add to the report the quality of each mapped or triangle surface's preview grids
    /// (transfinite interpolation with the assigned intervals, as gmsh meshes them from `--emit
    /// geo`): cells, min and mean scaled Jacobian (gmsh's minSJ), inverted cells. The solve JSON
    /// always has them (`"quality"`).
    #[arg(long)]
    pub quality: bool,
    /// What to write instead of the report: the solve JSON, the interval problem as a MILP
    /// (CPLEX LP or free MPS, also for infeasible models), or a gmsh `.geo` script.
    #[arg(long, value_enum, value_name = "KIND")]
    pub emit: Option<Emit>,
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub assign: AssignArgs,
}

/// `solve --emit`.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emit {
    /// The solve JSON document (`docs/json.md`).
    Json,
    /// The interval problem as a CPLEX LP file (`docs/lp.md`).
    Lp,
    /// The interval problem as a free-format MPS file (`docs/lp.md`).
    Mps,
    /// A gmsh `.geo` script that meshes every curve with its intervals (`docs/gmsh.md`); warns
    /// (W0601) where gmsh's transfinite mesh of a mapped surface would fold
    Geo,
}

impl Emit {
    fn as_str(self) -> &'static str {
        match self {
            Emit::Json => "json",
            Emit::Lp => "lp",
            Emit::Mps => "mps",
            Emit::Geo => "geo",
        }
    }
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// |x − g| / g, the paper's weighting.
    Relative,
    /// max(x / g, g / x), what Cubit minimises.
    Ratio,
}

fn parse_seconds(text: &str) -> Result<std::time::Duration, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s < 1e9 => Ok(std::time::Duration::from_secs_f64(s)),
        _ => Err(format!("`{text}` is not a positive number of seconds")),
    }
}

impl AssignArgs {
    pub fn options(&self) -> intervals::IntervalOptions {
        intervals::IntervalOptions {
            objective: match self.objective {
                Objective::Relative => intervals::ObjectiveKind::Relative,
                Objective::Ratio => intervals::ObjectiveKind::Ratio,
            },
            time_limit: self.time_limit,
            ..Default::default()
        }
    }
}

#[derive(Args, Debug)]
pub struct CornersArgs {
    /// The `.mesh` file; `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Human-readable reports with source excerpts.
    Text,
    /// JSON on stdout.
    Json,
    /// `file:line:col: severity[CODE]: message`, one per line.
    Short,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum CornerStrategy {
    /// Every choice below nine curves, else the heuristic, then the provable algorithm if it
    /// finds nothing feasible; then incremental shifting.
    Auto,
    /// The paper's two-pass O(n²) heuristic (then a bounded search), whatever the size; then
    /// shifting.
    Heuristic,
    /// Try every choice of corners (up to 20 million per surface).
    Exhaustive,
    /// The provable algorithm of §2.2 (finds a feasible choice whenever one exists), then
    /// shifting.
    Provable,
    /// The smallest interior angles, ties in loop order (the method the paper replaced).
    SmallestAngle,
}

impl CommonArgs {
    pub fn options(&self) -> Options {
        let strategy = match self.corners {
            CornerStrategy::Auto => corners::Strategy::Auto,
            CornerStrategy::Heuristic => corners::Strategy::Heuristic,
            CornerStrategy::Exhaustive => corners::Strategy::Exhaustive,
            CornerStrategy::Provable => corners::Strategy::Provable,
            CornerStrategy::SmallestAngle => corners::Strategy::SmallestAngle,
        };
        Options {
            corners: corners::CornerOptions { strategy },
            ..Options::default()
        }
    }

    fn color(&self) -> bool {
        match self.color {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => {
                std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
            }
        }
    }
}

/// Parse arguments and run; returns the process exit code.
pub fn run(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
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
    fn of(format: Format, solve: bool) -> Crash {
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
pub fn guarded(crash: Crash, command: impl FnOnce() -> i32) -> i32 {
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
            101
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

/// `meshc fmt`: each file in the canonical layout, printed, rewritten or checked.
pub fn fmt(args: &FmtArgs) -> i32 {
    if args.write && args.files.iter().any(|f| f == "-") {
        let mut cmd = <Cli as clap::CommandFactory>::command();
        let _ = cmd
            .error(
                clap::error::ErrorKind::ArgumentConflict,
                "`--write` cannot rewrite standard input; leave out `--write` to print the result",
            )
            .print();
        return 2;
    }
    let text_diagnostics = CommonArgs {
        format: Format::Text,
        color: ColorChoice::Auto,
        corners: CornerStrategy::Auto,
    };
    let mut exit = 0;
    for path in &args.files {
        let source = match read_source(path) {
            Ok(source) => source,
            Err((source, d)) => {
                print_diagnostics(&source, std::slice::from_ref(&d), &text_diagnostics);
                exit = diagnostic::most_urgent(exit, 2);
                continue;
            }
        };
        let formatted = match crate::syntax::format::format(&source) {
            Ok(text) => text,
            Err(diags) => {
                print_diagnostics(&source, &diags, &text_diagnostics);
                exit = diagnostic::most_urgent(exit, 1);
                continue;
            }
        };
        let changes = formatted != source.text;
        if args.check {
            if changes {
                out(&format!("{path}\n"));
                exit = diagnostic::most_urgent(exit, 1);
            }
        } else if args.write {
            if changes {
                if let Err(d) = write_atomically(path, |w| w.write_all(formatted.as_bytes())) {
                    let empty = Source::new(path.clone(), "");
                    print_diagnostics(&empty, std::slice::from_ref(&*d), &text_diagnostics);
                    exit = diagnostic::most_urgent(exit, 2);
                }
            }
        } else {
            out(&formatted);
        }
    }
    exit
}

/// `meshc lsp`: the language server on stdio until the editor exits it.
pub fn lsp(args: &LspArgs) -> i32 {
    let mut options = Options::default();
    options.intervals.time_limit = Some(args.time_budget);
    crate::lsp::run(crate::lsp::Config {
        options,
        budget: args.time_budget,
    })
}

/// Read a file (or stdin for `-`) into a [`Source`], or explain why not.
// Called once per file, so the large error (it carries the source for rendering) costs nothing.
#[allow(clippy::result_large_err)]
pub fn read_source(path: &str) -> Result<Source, (Source, Diagnostic)> {
    // One byte past the limit is read, to tell a file of exactly the limit from a larger one
    // without reading (or holding) all of a huge one.
    let read_limited = |reader: &mut dyn Read| {
        let mut buf = Vec::new();
        reader
            .take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut buf)
            .map(|_| buf)
    };
    let (name, bytes) = if path == "-" {
        ("<stdin>".to_string(), read_limited(&mut std::io::stdin()))
    } else {
        let file = std::fs::File::open(path);
        (
            path.to_string(),
            file.and_then(|mut f| read_limited(&mut f)),
        )
    };
    let bytes = match bytes {
        Ok(b) => b,
        Err(e) => {
            let reason = match e.kind() {
                std::io::ErrorKind::NotFound => "no such file".to_string(),
                std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
                _ => e.to_string(),
            };
            let d = Diagnostic::new(
                Code::E0001,
                format!("cannot read `{name}`: {reason}"),
                Label::bare(Span::new(0, 0)),
            )
            .with_help("check the path; use `-` to read standard input");
            return Err((Source::new(name, ""), d));
        }
    };
    if bytes.len() as u64 > MAX_FILE_BYTES {
        let d = Diagnostic::new(
            Code::E0003,
            format!(
                "`{name}` is larger than the {} MiB meshc reads",
                MAX_FILE_BYTES >> 20
            ),
            Label::bare(Span::new(0, 0)),
        )
        .with_help("split the model into several files");
        return Err((Source::new(name, ""), d));
    }
    match String::from_utf8(bytes) {
        Ok(text) => Ok(Source::new(name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bad = e.utf8_error().error_len().unwrap_or(1);
            let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
            // In the lossy text, the first bad byte became U+FFFD (3 bytes) at the same offset.
            let _ = bad;
            let d = Diagnostic::at(
                Code::E0002,
                format!("`{name}` is not valid UTF-8"),
                Span::new(at, at + '\u{FFFD}'.len_utf8()),
                format!("invalid byte at offset {at}"),
            )
            .with_help("save the file as UTF-8; .mesh files are text");
            Err((Source::new(name, text), d))
        }
    }
}

/// Print diagnostics for one source in the chosen format. JSON is collected by the caller.
fn print_diagnostics(source: &Source, diagnostics: &[Diagnostic], common: &CommonArgs) {
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    match common.format {
        Format::Text => {
            let color = common.color();
            for d in diagnostics {
                let _ = err.write_all(diagnostic::render_text(source, d, color).as_bytes());
            }
        }
        Format::Short => {
            for d in diagnostics {
                let _ = writeln!(err, "{}", diagnostic::render_short(source, d));
            }
        }
        Format::Json => {}
    }
}

/// Run the pipeline on every file given, collecting each source with its result.
fn compile_files(files: &[String], options: &Options, until: Stage) -> Vec<(Source, Compiled)> {
    files
        .iter()
        .map(|path| match read_source(path) {
            Ok(source) => {
                let compiled = compile(&source, options, until);
                (source, compiled)
            }
            Err((source, d)) => (
                source,
                Compiled {
                    diagnostics: vec![d],
                    ..Compiled::default()
                },
            ),
        })
        .collect()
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
fn budget_warnings(diagnostics: &mut [Diagnostic], command: &str, budget: std::time::Duration) {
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
pub fn check(args: &CheckArgs) -> i32 {
    let mut options = Options {
        intervals: args.assign.options(),
        ..args.common.options()
    };
    let budget = options.intervals.time_limit.unwrap_or(CHECK_TIME_BUDGET);
    options.intervals.time_limit = Some(budget);
    let progress = ProgressLine::start(&args.common, &mut options);
    let mut exit = 0;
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
        exit = diagnostic::most_urgent(exit, compiled.exit_code());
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

/// `meshc solve`: run every stage and print the assignment (report, JSON or an export), to
/// stdout or atomically to `-o FILE`. With `--format json` and an export, stdout carries the
/// JSON document and the export needs `-o`.
pub fn solve(args: &SolveArgs) -> i32 {
    let json_format = args.common.format == Format::Json;
    let export = args.emit.filter(|e| *e != Emit::Json);
    if json_format && export.is_some() && args.output.is_none() {
        let mut cmd = <Cli as clap::CommandFactory>::command();
        let _ = cmd
            .error(
                clap::error::ErrorKind::ArgumentConflict,
                format!(
                    "`--format json` prints the result on standard output, so `--emit {}` needs `-o FILE`",
                    export.map_or("", Emit::as_str)
                ),
            )
            .print();
        return 2;
    }
    let started = std::time::Instant::now();
    let mut options = Options {
        intervals: args.assign.options(),
        ..args.common.options()
    };
    // The limit is the whole command's: `auto`'s rounds share it.
    options.intervals.deadline = args.assign.time_limit.map(|t| started + t);
    let watchdog = args
        .assign
        .time_limit
        .map(|limit| Watchdog::start(limit, &args.file, args.common.format));
    // An LP or MPS file is the problem, not its answer: it is written without solving.
    let formulation_only = matches!(export, Some(Emit::Lp | Emit::Mps));
    let until = if formulation_only {
        Stage::Corners
    } else {
        Stage::Intervals
    };
    let progress = ProgressLine::start(&args.common, &mut options);
    let compiled = compile_files(std::slice::from_ref(&args.file), &options, until).pop();
    drop(progress);
    let Some((source, compiled)) = compiled else {
        return 2;
    };
    if let Some(w) = &watchdog {
        w.finish();
    }
    let mut exit = compiled.exit_code();
    let solved = match (&compiled.model, &compiled.corners, &compiled.assignment) {
        (Some(model), Some(corners), Some(assignment)) if exit == 0 => {
            Some((model, corners, assignment))
        }
        _ => None,
    };
    // Warnings about what the export's reader will make of it (only for that export; they
    // never change the exit status).
    let export_warnings = match (args.emit, solved) {
        (Some(Emit::Geo), Some((model, corners, assignment))) => {
            emit::geo::fold_warnings(model, corners, assignment)
        }
        _ => Vec::new(),
    };
    let diagnostics: Vec<Diagnostic> = compiled
        .diagnostics
        .iter()
        .cloned()
        .chain(export_warnings)
        .collect();
    print_diagnostics(&source, &diagnostics, &args.common);
    let json_diagnostics = || {
        diagnostics
            .iter()
            .map(|d| diagnostic::to_json(&source, d))
            .collect::<Vec<_>>()
    };
    let status = match exit {
        0 if formulation_only => "not_solved",
        3 => "infeasible",
        4 => "time_limit",
        _ => "error",
    };
    // Written as it is produced, never held whole.
    let json_document = |w: &mut dyn Write| match solved {
        Some((model, corners, assignment)) => {
            emit::json::write_solved(model, corners, assignment, json_diagnostics(), w)
        }
        None => emit::json::write_unsolved(status, json_diagnostics(), w),
    };
    let mut note: Option<String> = None;
    // The LP and MPS comments are written from the problem, so it outlives the match.
    let problem;
    let text: Option<Document> = match args.emit {
        None if json_format => solved.map(|_| Document::Json(&json_document)),
        None => {
            solved.map(|(m, c, a)| Document::Text(emit::text::report_with(m, c, a, args.quality)))
        }
        Some(Emit::Json) => Some(Document::Json(&json_document)),
        Some(kind @ (Emit::Lp | Emit::Mps)) => match (&compiled.model, &compiled.corners) {
            (Some(model), Some(corners)) if matches!(exit, 0 | 3 | 4) => {
                problem = intervals::assemble::assemble(model, corners);
                let mut formulation = emit::formulation::build(model, &source, &problem);
                let auto = emit::formulation::auto_choices(model, corners);
                if !auto.is_empty() {
                    note = Some(format!(
                        "the {} file is written for `auto`'s first choices of scheme and corners on {} surface{} (listed in its header), without solving",
                        kind.as_str(),
                        auto.len() - 1,
                        if auto.len() == 2 { "" } else { "s" }
                    ));
                }
                formulation.header.extend(auto);
                if options.intervals.objective != intervals::ObjectiveKind::Relative {
                    note = Some(format!(
                        "the {} file minimises the relative deviation: the ratio measure is not linear",
                        kind.as_str()
                    ));
                }
                Some(Document::Formulation(kind, formulation))
            }
            _ => {
                note = Some(format!(
                    "no {} file was written: there is no interval problem before every surface has corners",
                    kind.as_str()
                ));
                None
            }
        },
        Some(Emit::Geo) => match solved {
            Some((model, corners, assignment)) => {
                Some(Document::Geo(model, corners, assignment, &source.name))
            }
            None => {
                note = Some("no geo file was written: it needs an interval assignment".to_string());
                None
            }
        },
    };
    if let Some(note) = &note {
        if !json_format {
            eprintln!("note: {note}");
        }
    }
    let mut write_failed = false;
    match text {
        Some(text) => match &args.output {
            Some(path) => {
                if let Err(d) = write_atomically(path, |w| text.write_to(w)) {
                    let empty = Source::new(path.clone(), "");
                    print_diagnostics(&empty, std::slice::from_ref(&*d), &args.common);
                    if json_format {
                        out(&emit::json::unsolved(
                            "error",
                            vec![diagnostic::to_json(&empty, &d)],
                        ));
                    }
                    write_failed = true;
                    exit = diagnostic::most_urgent(exit, 2);
                }
            }
            None => {
                // As with `out`: a reader that closed the pipe early is not an error.
                let stdout = std::io::stdout();
                let mut w = std::io::BufWriter::new(stdout.lock());
                let _ = text.write_to(&mut w).and_then(|()| w.flush());
            }
        },
        None => {
            if json_format && export.is_none() {
                out_with(json_document);
            }
        }
    }
    // With `--format json` and an export, the JSON document still goes to stdout.
    if json_format && export.is_some() && !write_failed {
        out_with(json_document);
    }
    exit
}

/// `meshc render`: draw what every stage decided ([`emit::render`]) and write it atomically to
/// `-o` as SVG or PNG. Corners are picked surface by surface, so a surface that fails is drawn
/// (in red, with its diagnostic) beside the others; without an assignment there are no mesh
/// nodes or grids. The run has a budget ([`CHECK_TIME_BUDGET`] or `--time-limit`): when it runs
/// out the picture has what is known, with W0503. Diagnostics are printed as `--format` says
/// (JSON on stdout).
pub fn render(args: &RenderArgs) -> i32 {
    let mut options = Options {
        intervals: args.assign.options(),
        ..args.common.options()
    };
    let budget = options.intervals.time_limit.unwrap_or(CHECK_TIME_BUDGET);
    options.intervals.time_limit = Some(budget);
    options.intervals.deadline = Some(std::time::Instant::now() + budget);
    let progress = ProgressLine::start(&args.common, &mut options);
    let compiled =
        compile_files(std::slice::from_ref(&args.file), &options, Stage::Intervals).pop();
    drop(progress);
    let Some((source, mut compiled)) = compiled else {
        return 2;
    };
    // Out of time: the picture has what is known (corners, no counts), with a warning.
    budget_warnings(&mut compiled.diagnostics, "render", budget);
    print_diagnostics(&source, &compiled.diagnostics, &args.common);
    let mut diagnostics: Vec<diagnostic::JsonDiagnostic> = compiled
        .diagnostics
        .iter()
        .map(|d| diagnostic::to_json(&source, d))
        .collect();
    let mut exit = compiled.exit_code();
    if let Some(model) = &compiled.model {
        let each;
        let out_of_time = compiled.diagnostics.iter().any(|d| d.code == Code::W0503);
        let layouts = match &compiled.corners {
            Some(corners) => emit::layout_of_surface(model, corners),
            // The budget ran out while corners were picked: the surfaces without them.
            None if out_of_time => vec![None; model.surfaces.len()],
            None => {
                each = corners::pick_each(model, &options.corners).0;
                each.iter().map(Option::as_ref).collect()
            }
        };
        let picture = emit::render::Picture {
            model,
            layouts,
            solved: compiled.corners.as_ref().zip(compiled.assignment.as_ref()),
            errors: compiled
                .diagnostics
                .iter()
                .filter(|d| d.is_error())
                .collect(),
            title: &source.name,
        };
        let svg = emit::render::svg(&picture);
        let bytes = if args.output.to_ascii_lowercase().ends_with(".png") {
            emit::render::png(&svg, args.zoom).map_err(|reason| {
                Box::new(
                    Diagnostic::new(
                        Code::E0005,
                        format!("cannot draw `{}` as PNG: {reason}", args.output),
                        Label::bare(Span::new(0, 0)),
                    )
                    .with_help("write SVG instead (`-o FILE.svg`), or lower `--zoom`"),
                )
            })
        } else {
            Ok(svg.into_bytes())
        };
        if let Err(d) = bytes.and_then(|b| write_atomically(&args.output, |w| w.write_all(&b))) {
            let empty = Source::new(args.output.clone(), "");
            print_diagnostics(&empty, std::slice::from_ref(&d), &args.common);
            diagnostics.push(diagnostic::to_json(&empty, &d));
            exit = diagnostic::most_urgent(exit, 2);
        }
    } else if args.common.format != Format::Json {
        eprintln!("note: nothing was drawn: the model has errors");
    }
    if args.common.format == Format::Json {
        let doc = serde_json::json!({ "version": 1, "diagnostics": diagnostics });
        out(&(serde_json::to_string_pretty(&doc).expect("diagnostics serialize") + "\n"));
    }
    exit
}

/// After `--time-limit` seconds and [`Watchdog::GRACE`], `meshc solve` ends with E0502 (exit 4)
/// whatever stage it is in: the interval stage stops at its deadline, but parsing and corner
/// picking on a huge model, and the direct methods, are not interrupted. Whichever comes first
/// claims the output, the watchdog or the command's result, so the two never mix.
struct Watchdog {
    claimed: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Watchdog {
    /// Past the limit, time to print and exit.
    const GRACE: std::time::Duration = std::time::Duration::from_millis(700);

    fn start(limit: std::time::Duration, file: &str, format: Format) -> Watchdog {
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
                std::process::exit(4);
            });
        if started.is_err() {
            // No watchdog: the interval stage's own deadline still holds.
            claimed.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        Watchdog { claimed }
    }

    /// The command has its result and prints it; if the watchdog claimed the output first it
    /// is exiting, so wait for that.
    fn finish(&self) {
        if self.claimed.swap(true, std::sync::atomic::Ordering::SeqCst) {
            loop {
                std::thread::park();
            }
        }
    }
}

/// The progress line of a long run on a terminal: what the interval stage is doing (stage,
/// block, worst deviation so far, `auto`'s round), on stderr, drawn only once the run has taken
/// [`ProgressLine::AFTER`] and only when stderr is a terminal and the format is not JSON (so
/// scripts, pipes and editors never see it). It is cleared before results are printed.
struct ProgressLine {
    bar: indicatif::ProgressBar,
    /// Set once the run is over: the timer that would show the line must not draw it then.
    over: std::sync::Arc<std::sync::Mutex<bool>>,
}

/// What the intervals stage tells the progress line, in words.
struct Bar(indicatif::ProgressBar);

impl intervals::Observe for Bar {
    fn step(&self, step: intervals::Step) {
        use intervals::Step;
        self.0.set_message(match step {
            Step::Direct { block, blocks } => {
                format!("intervals: direct methods, block {block} of {blocks}")
            }
            Step::Search {
                block,
                blocks,
                curves,
                worst,
            } => {
                let worst = worst.map_or(String::new(), |w| {
                    format!(", worst deviation so far {}", emit::text::level(&w))
                });
                format!(
                    "intervals: searching block {block} of {blocks} ({curves} soft curves){worst}"
                )
            }
            Step::Explain { block, blocks } => {
                format!("intervals: explaining why block {block} of {blocks} has no assignment")
            }
            Step::Check => "intervals: checking every rule".to_string(),
            Step::Round { round } => format!("auto: choosing again (round {round}), solving again"),
        });
    }
}

impl ProgressLine {
    /// A run shorter than this shows no progress.
    const AFTER: std::time::Duration = std::time::Duration::from_secs(1);

    /// A progress line for this run if it may have one, observing `options`' interval stage.
    fn start(common: &CommonArgs, options: &mut Options) -> Option<ProgressLine> {
        if common.format == Format::Json || !std::io::stderr().is_terminal() {
            return None;
        }
        let bar =
            indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::hidden());
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {elapsed:>3} {wide_msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        bar.set_message("reading the model and picking corners");
        let over = std::sync::Arc::new(std::sync::Mutex::new(false));
        let (timer_bar, timer_over) = (bar.clone(), std::sync::Arc::clone(&over));
        // Without a thread the run simply has no progress line.
        let _ = std::thread::Builder::new()
            .name("meshc-progress".into())
            .spawn(move || {
                std::thread::sleep(Self::AFTER);
                let over = timer_over.lock().unwrap_or_else(|e| e.into_inner());
                if !*over {
                    timer_bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    timer_bar.enable_steady_tick(std::time::Duration::from_millis(120));
                }
            });
        options.observer = intervals::Observer::new(std::sync::Arc::new(Bar(bar.clone())));
        Some(ProgressLine { bar, over })
    }

    /// Say what the command does now (the interval stage says the rest).
    fn say(line: &Option<ProgressLine>, what: String) {
        if let Some(l) = line {
            l.bar.set_message(what);
        }
    }

    /// Run `print` with the line (if any) out of the way.
    fn suspend<R>(line: &Option<ProgressLine>, print: impl FnOnce() -> R) -> R {
        match line {
            Some(l) => l.bar.suspend(print),
            None => print(),
        }
    }
}

impl Drop for ProgressLine {
    fn drop(&mut self) {
        let mut over = self.over.lock().unwrap_or_else(|e| e.into_inner());
        *over = true;
        self.bar.finish_and_clear();
    }
}

/// Write to stdout. A reader that stops early (`meshc solve m.mesh | head`) closes the pipe;
/// that is no reason to panic, so write errors are ignored here.
fn out(text: &str) {
    let mut stdout = std::io::stdout().lock();
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
}

/// Write to stdout as `write` produces it (buffered), ignoring write errors as [`out`] does.
fn out_with(write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) {
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let _ = write(&mut w).and_then(|()| w.flush());
}

/// What `meshc solve` writes, each written as it is produced (on the largest models the
/// document is larger than everything else meshc holds): the text report, the JSON document,
/// an LP or MPS file, or a `.geo` script.
enum Document<'a> {
    Text(String),
    Json(&'a dyn Fn(&mut dyn Write) -> std::io::Result<()>),
    Formulation(Emit, emit::formulation::Formulation<'a>),
    Geo(
        &'a crate::model::Model,
        &'a corners::Corners,
        &'a intervals::Assignment,
        &'a str,
    ),
}

impl Document<'_> {
    fn write_to(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self {
            Document::Text(text) => w.write_all(text.as_bytes()),
            Document::Json(write) => write(w),
            Document::Formulation(Emit::Lp, f) => emit::lp::write(f, w),
            Document::Formulation(_, f) => emit::mps::write(f, w),
            Document::Geo(model, corners, assignment, name) => {
                emit::geo::write(model, corners, assignment, name, w)
            }
        }
    }
}

/// Write to `path` through a temporary file in the same directory, so readers never see a
/// half-written file and an existing one survives any failure: `write` fills the temporary
/// file (buffered), which replaces `path` only once complete and synced.
fn write_atomically(
    path: &str,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Box<Diagnostic>> {
    let target = std::path::Path::new(path);
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let fail = |e: std::io::Error| {
        Diagnostic::new(
            Code::E0004,
            format!("cannot write `{path}`: {e}"),
            Label::bare(Span::new(0, 0)),
        )
        .with_help("check that the directory exists and is writable")
    };
    let mut file = tempfile::NamedTempFile::new_in(&dir).map_err(fail)?;
    {
        let mut buffered = std::io::BufWriter::with_capacity(1 << 16, file.as_file_mut());
        write(&mut buffered)
            .and_then(|()| buffered.flush())
            .map_err(fail)?;
    }
    file.as_file().sync_all().map_err(fail)?;
    // A temporary file is private (0600); give the result the permissions an ordinary new file
    // gets, or keep those of the file it replaces.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(target).map_or(0o644, |m| m.permissions().mode() & 0o777);
        file.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(fail)?;
    }
    file.persist(target).map_err(|e| fail(e.error))?;
    Ok(())
}

/// `meshc corners`: pick corners and print them (text on stdout, or JSON with the diagnostics).
pub fn corners_command(args: &CornersArgs) -> i32 {
    let options = args.common.options();
    let results = compile_files(std::slice::from_ref(&args.file), &options, Stage::Corners);
    let Some((source, compiled)) = results.first() else {
        return 2;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_exit_101_and_the_previous_hook_is_restored() {
        assert_eq!(guarded(Crash::Text, || 7), 7);
        let code = guarded(Crash::Text, || panic!("index 9 out of range"));
        assert_eq!(code, 101);
        // The message went into the diagnostic, not into the slot for the next panic.
        assert!(LAST_PANIC.lock().unwrap().is_none());
        assert_eq!(guarded(Crash::Short, || 0), 0);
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
