//! `meshc lsp`: a language server for `.mesh` files over standard input and output.
//!
//! In: LSP messages from an editor. Out: diagnostics as the document is opened, changed and
//! saved (syntax errors at once, parsing again only the statements a change touches; then the
//! whole pipeline's results when they are ready, on another thread, bounded by a time budget
//! and cancelled when the text changes; results for a version the editor has moved past are
//! dropped), and answers to hover, definition, references, rename, document symbols,
//! completion, inlay hints, code actions (meshc's fixes) and formatting.
//!
//! | file | what |
//! |---|---|
//! | `server.rs` | the stdio loop: documents, the analysis thread, dispatch (no logic of its own) |
//! | `snapshot.rs` | one version of a document and what meshc found out about it |
//! | `handlers.rs` | the answers, pure functions of a snapshot |
//! | `hover.rs` | what meshc decided about a curve, surface, vertex or volume |
//! | `completion.rs` | names and keywords that fit at the cursor |
//! | `symbols.rs` | every name, declared and used, by kind |
//! | `position.rs` | byte spans to UTF-16 LSP positions and back |

pub mod completion;
pub mod handlers;
pub mod hover;
pub mod position;
pub mod server;
pub mod snapshot;
pub mod symbols;
#[cfg(test)]
mod tests;

pub use server::{run, Config};
