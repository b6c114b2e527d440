//! The limits meshc enforces on its input, in one place (`docs/language.md`, "Limits", lists
//! them for users).
//!
//! In: nothing (constants). Out: the numbers the stages check against, each with its own error:
//! the file size when reading (E0003), names and number literals when parsing (E0110, E0102,
//! E0108), and curves per loop and surfaces per model when resolving (E0110). Each limit is far
//! above what a real model needs and low enough that what passes it runs in bounded memory.

/// The largest file meshc reads: 128 MiB (a model of a million curves is about 40 MB).
pub const MAX_FILE_BYTES: u64 = 128 << 20;

/// The longest name, in bytes.
pub const MAX_NAME_BYTES: usize = 128;

/// The longest number literal, in characters (sign, digits, point and exponent).
pub const MAX_NUMBER_CHARS: usize = 64;

/// The most curves one loop (outer or hole) may list.
pub const MAX_CURVES_PER_LOOP: usize = 1_000_000;

/// The most surfaces one model may declare.
pub const MAX_SURFACES: usize = 1_000_000;

/// `text` cut to a few characters for a message about a text too long to show whole.
pub fn abbreviate(text: &str) -> String {
    const SHOWN: usize = 24;
    match text.char_indices().nth(SHOWN) {
        Some((at, _)) => format!("{}…", &text[..at]),
        None => text.to_string(),
    }
}
