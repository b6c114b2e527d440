//! The argument groups several subcommands share: diagnostics format, colour, corner strategy
//! (`CommonArgs`) and the interval stage's options (`AssignArgs`).
//!
//! In: parsed arguments. Out: the pipeline's [`Options`].

use crate::{corners, intervals, Options};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;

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

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// |x − g| / g, the paper's weighting.
    Relative,
    /// max(x / g, g / x), what Cubit minimises.
    Ratio,
}

pub(super) fn parse_seconds(text: &str) -> Result<std::time::Duration, String> {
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
            corners: corners::CornerOptions {
                strategy,
                ..Default::default()
            },
            ..Options::default()
        }
    }

    pub(super) fn color(&self) -> bool {
        match self.color {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => {
                std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
            }
        }
    }
}
