//! `meshc render`: the picture of what every stage decided (`emit::render`), SVG or PNG.
//!
//! In: [`RenderArgs`]. Out: the picture file, diagnostics and an exit code.

use super::args::{AssignArgs, CommonArgs, Format};
use super::check::{budget_warnings, CHECK_TIME_BUDGET};
use super::io::{compile_files, out, print_diagnostics, write_atomically};
use super::progress::ProgressLine;
use crate::codes::{Code, ExitCode};
use crate::diagnostic::{self, Diagnostic, Label};
use crate::source::{Source, Span};
use crate::{corners, emit, Options, Stage};
use clap::Args;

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

/// `meshc render`: draw what every stage decided ([`emit::render`]) and write it atomically to
/// `-o` as SVG or PNG. Corners are picked surface by surface, so a surface that fails is drawn
/// (in red, with its diagnostic) beside the others; without an assignment there are no mesh
/// nodes or grids. The run has a budget ([`CHECK_TIME_BUDGET`] or `--time-limit`): when it runs
/// out the picture has what is known, with W0503. Diagnostics are printed as `--format` says
/// (JSON on stdout).
pub fn render(args: &RenderArgs) -> ExitCode {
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
        return ExitCode::Usage;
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
            Some(corners) => crate::solution::layout_of_surface(model, corners),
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
            exit = exit.most_urgent(ExitCode::Usage);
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
