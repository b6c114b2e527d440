//! meshc: a compiler for `.mesh` files.
//!
//! The pipeline, one typed stage at a time (see `ARCHITECTURE.md`):
//!
//! ```text
//! Source ──syntax::parse──▶ Ast ──model::resolve──▶ Model ──corners::pick──▶ Corners
//!        ──intervals::assign──▶ Assignment ──emit::*──▶ text / JSON / LP / MPS / .geo
//! ```
//!
//! Each stage returns what it could build plus every diagnostic it found, so one run reports as
//! many problems as possible. [`compile`] (in `pipeline.rs`) chains the stages; the CLI, the language server
//! (`lsp`) and the tests call it. [`syntax::format`] is the formatter of `meshc fmt`.
//!
//! The command line (`cli`) and the language server (`lsp`) are behind the default features
//! `cli` and `lsp` (and PNG output behind `png`), so that a library user who turns default
//! features off builds neither clap, lsp-server nor resvg.

// No function over 150 lines (clippy.toml): a reader wants a name for the parts.
#![warn(clippy::too_many_lines)]

#[cfg(feature = "cli")]
pub mod cli;
pub mod codes;
pub mod corners;
pub mod diagnostic;
pub mod emit;
pub mod intervals;
pub mod limits;
#[cfg(feature = "lsp")]
pub mod lsp;
pub mod model;
pub mod name;
mod pipeline;
pub mod solution;
pub mod source;
pub mod syntax;

pub use pipeline::{
    assign_intervals, compile, compile_unless, Compiled, Options, Stage, DEADLINE_GRACE,
};
