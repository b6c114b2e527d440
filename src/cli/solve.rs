//! `meshc solve`: the assignment as a report, the solve JSON, or an export (LP, MPS, `.geo`).
//!
//! In: [`SolveArgs`]. Out: the document on stdout or atomically in `-o FILE`, diagnostics, notes
//! about the export, and an exit code.

use super::args::{AssignArgs, CommonArgs, Format};
use super::io::{compile_files, out, out_with, print_diagnostics, write_atomically};
use super::progress::ProgressLine;
use super::watchdog::Watchdog;
use super::Cli;
use crate::codes::ExitCode;
use crate::diagnostic::{self, Diagnostic};
use crate::source::Source;
use crate::syntax::ast::Scheme;
use crate::{corners, emit, intervals, Compiled, Options, Stage};
use clap::{Args, ValueEnum};
use std::io::Write;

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
    /// Give up the map of an `auto` surface on these four corners (vertex names), or without
    /// corners its map altogether, as if gmsh's grid of it folded: it takes its next corner set
    /// (a third set named gives up map: then submap, then pave). Repeatable; for tools that
    /// measured the map on geometry meshc does not have (the gmsh bridge on CAD faces).
    #[arg(long, value_name = "SURFACE[=V1,V2,V3,V4]", value_parser = parse_avoid)]
    pub avoid_map: Vec<corners::Avoid>,
    /// Give up `triangle` or `submap` for an `auto` surface, as if gmsh's mesh of its patches
    /// were too poor: it takes the next scheme `auto` can (a three-vertex face: pave).
    /// Repeatable; for tools that measured the patches on geometry meshc does not have (the
    /// gmsh bridge on CAD faces).
    #[arg(long, value_name = "SURFACE=SCHEME", value_parser = parse_avoid_scheme)]
    pub avoid_scheme: Vec<corners::Avoid>,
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

/// `meshc solve`: run every stage and print the assignment (report, JSON or an export), to
/// stdout or atomically to `-o FILE`. With `--format json` and an export, stdout carries the
/// JSON document and the export needs `-o`.
pub fn solve(args: &SolveArgs) -> ExitCode {
    let json_format = args.common.format == Format::Json;
    let export = args.emit.filter(|e| *e != Emit::Json);
    if json_format && export.is_some() && args.output.is_none() {
        return json_export_needs_output(export);
    }
    // An LP or MPS file is the problem, not its answer: it is written without solving.
    let formulation_only = matches!(export, Some(Emit::Lp | Emit::Mps));
    let Some((source, compiled, options)) = run_stages(args, formulation_only) else {
        return ExitCode::Usage;
    };
    if let Some(model) = &compiled.model {
        if let Some(why) = options
            .corners
            .avoid
            .iter()
            .find_map(|a| corners::avoid::resolve_avoid(model, a).err())
        {
            return usage_error(&format!("--avoid-map/--avoid-scheme: {why}"));
        }
    }
    let mut exit = compiled.exit_code();
    let solved = match (&compiled.model, &compiled.corners, &compiled.assignment) {
        (Some(model), Some(corners), Some(assignment)) if exit == ExitCode::Success => {
            Some((model, corners, assignment))
        }
        _ => None,
    };
    // Warnings about what the export's reader will make of it (only for that export; they
    // never change the exit status).
    let export_warnings = match (args.emit, solved) {
        (Some(Emit::Geo), Some((model, corners, assignment))) => {
            crate::solution::folds::fold_warnings(model, corners, assignment)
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
        ExitCode::Success if formulation_only => "not_solved",
        ExitCode::Infeasible => "infeasible",
        ExitCode::TimeLimit => "time_limit",
        _ => "error",
    };
    // Written as it is produced, never held whole.
    let json_document = |w: &mut dyn Write| match solved {
        Some((model, corners, assignment)) => {
            emit::json::write_solved(model, corners, assignment, json_diagnostics(), w)
        }
        None => emit::json::write_unsolved(status, json_diagnostics(), w),
    };
    let mut notes = Vec::new();
    // The LP and MPS comments are written from the problem, so it outlives the match.
    let problem;
    let text: Option<Document> = match args.emit {
        None if json_format => solved.map(|_| Document::Json(&json_document)),
        None => {
            solved.map(|(m, c, a)| Document::Text(emit::text::report_with(m, c, a, args.quality)))
        }
        Some(Emit::Json) => Some(Document::Json(&json_document)),
        Some(kind @ (Emit::Lp | Emit::Mps)) => match (&compiled.model, &compiled.corners) {
            (Some(model), Some(corners))
                if matches!(
                    exit,
                    ExitCode::Success | ExitCode::Infeasible | ExitCode::TimeLimit
                ) =>
            {
                problem = intervals::assemble::assemble(model, corners);
                let objective = options.intervals.objective;
                Some(formulation(
                    kind, model, corners, &source, &problem, objective, &mut notes,
                ))
            }
            _ => {
                notes.push(format!(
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
                notes.push("no geo file was written: it needs an interval assignment".to_string());
                None
            }
        },
    };
    if !json_format {
        for note in &notes {
            eprintln!("note: {note}");
        }
    }
    let written = match text {
        Some(text) => write_document(&text, args),
        None => {
            if json_format && export.is_none() {
                out_with(json_document);
            }
            true
        }
    };
    if !written {
        exit = exit.most_urgent(ExitCode::Usage);
    }
    // With `--format json` and an export, the JSON document still goes to stdout.
    if json_format && export.is_some() && written {
        out_with(json_document);
    }
    exit
}

/// `--format json` with an export but no `-o`: the usage error, as clap reports its own.
fn json_export_needs_output(export: Option<Emit>) -> ExitCode {
    usage_error(&format!(
        "`--format json` prints the result on standard output, so `--emit {}` needs `-o FILE`",
        export.map_or("", Emit::as_str)
    ))
}

/// A usage error (exit 2), printed as clap prints its own.
fn usage_error(message: &str) -> ExitCode {
    let mut cmd = <Cli as clap::CommandFactory>::command();
    let _ = cmd
        .error(clap::error::ErrorKind::ArgumentConflict, message)
        .print();
    ExitCode::Usage
}

/// `--avoid-map SURFACE[=V1,V2,V3,V4]`.
fn parse_avoid(text: &str) -> Result<corners::Avoid, String> {
    let (surface, corners) = match text.split_once('=') {
        Some((s, list)) => (s, list.split(',').map(|v| v.trim().to_string()).collect()),
        None => (text, Vec::new()),
    };
    let surface = surface.trim().to_string();
    if surface.is_empty() {
        return Err(format!("`{text}` names no surface"));
    }
    let corners: Vec<String> = corners;
    if !corners.is_empty() && (corners.len() != 4 || corners.iter().any(String::is_empty)) {
        return Err(format!(
            "`{text}`: a map's corners are four vertex names separated by commas"
        ));
    }
    Ok(corners::Avoid {
        surface,
        scheme: Scheme::Map,
        corners,
    })
}

/// `--avoid-scheme SURFACE=SCHEME` (`triangle` or `submap`).
fn parse_avoid_scheme(text: &str) -> Result<corners::Avoid, String> {
    let Some((surface, scheme)) = text.split_once('=') else {
        return Err(format!(
            "`{text}`: write SURFACE=triangle or SURFACE=submap (maps: --avoid-map)"
        ));
    };
    let surface = surface.trim().to_string();
    if surface.is_empty() {
        return Err(format!("`{text}` names no surface"));
    }
    let scheme = match scheme.trim() {
        "triangle" => Scheme::Triangle,
        "submap" => Scheme::Submap,
        other => {
            return Err(format!(
                "`{other}` cannot be given up here: triangle or submap (maps: --avoid-map; \
                 pave is what every surface can take)"
            ))
        }
    };
    Ok(corners::Avoid {
        surface,
        scheme,
        corners: Vec::new(),
    })
}

/// The pipeline up to corners (`formulation_only`) or intervals, under the command's time limit
/// (its watchdog included) and with the progress line; with the options it ran with.
fn run_stages(args: &SolveArgs, formulation_only: bool) -> Option<(Source, Compiled, Options)> {
    let started = std::time::Instant::now();
    let mut options = Options {
        intervals: args.assign.options(),
        ..args.common.options()
    };
    options.corners.avoid = args.avoid_map.clone();
    options
        .corners
        .avoid
        .extend(args.avoid_scheme.iter().cloned());
    // The limit is the whole command's: `auto`'s rounds share it.
    options.intervals.deadline = args.assign.time_limit.map(|t| started + t);
    let watchdog = args
        .assign
        .time_limit
        .map(|limit| Watchdog::start(limit, &args.file, args.common.format));
    let until = if formulation_only {
        Stage::Corners
    } else {
        Stage::Intervals
    };
    let progress = ProgressLine::start(&args.common, &mut options);
    let compiled = compile_files(std::slice::from_ref(&args.file), &options, until).pop();
    drop(progress);
    let (source, compiled) = compiled?;
    if let Some(w) = &watchdog {
        w.finish();
    }
    Some((source, compiled, options))
}

/// The LP or MPS document of `problem`, with `auto`'s first choices in its header; `notes` gets
/// what the reader of the file should know: that those choices were not solved, and that the
/// file minimises the relative deviation whatever `--objective` says. Both can apply at once.
fn formulation<'a>(
    kind: Emit,
    model: &'a crate::model::Model,
    corners: &corners::Corners,
    source: &'a Source,
    problem: &'a intervals::problem::Problem,
    objective: intervals::ObjectiveKind,
    notes: &mut Vec<String>,
) -> Document<'a> {
    let mut formulation = emit::formulation::build(model, source, problem);
    let auto = emit::formulation::auto_choices(model, corners);
    if !auto.is_empty() {
        notes.push(format!(
            "the {} file is written for `auto`'s first choices of scheme and corners on {} surface{} (listed in its header), without solving",
            kind.as_str(),
            auto.len() - 1,
            if auto.len() == 2 { "" } else { "s" }
        ));
    }
    formulation.header.extend(auto);
    if objective != intervals::ObjectiveKind::Relative {
        notes.push(format!(
            "the {} file minimises the relative deviation: the ratio measure is not linear",
            kind.as_str()
        ));
    }
    Document::Formulation(kind, formulation)
}

/// Write `text` to `-o` (atomically) or stdout; false when the file could not be written (the
/// E0004 diagnostic is printed, and with `--format json` a JSON error document on stdout).
fn write_document(text: &Document, args: &SolveArgs) -> bool {
    let Some(path) = &args.output else {
        // As with `out`: a reader that closed the pipe early is not an error.
        let stdout = std::io::stdout();
        let mut w = std::io::BufWriter::new(stdout.lock());
        let _ = text.write_to(&mut w).and_then(|()| w.flush());
        return true;
    };
    let Err(d) = write_atomically(path, |w| text.write_to(w)) else {
        return true;
    };
    let empty = Source::new(path.clone(), "");
    print_diagnostics(&empty, std::slice::from_ref(&*d), &args.common);
    if args.common.format == Format::Json {
        out(&emit::json::unsolved(
            "error",
            vec![diagnostic::to_json(&empty, &d)],
        ));
    }
    false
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
